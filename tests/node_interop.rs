//! The live node against a real ROS 2 Jazzy rclpy peer: synthetic scenes in as
//! sensor_msgs/Image and CompressedImage, markers / particles / path / our ContourArray out,
//! checked against the same pipeline run in-process and against the scenes' truth; bad frames
//! skipped and counted while the next good frame is served.
//!
//! Each test has its own ROS domain and namespace, so the tests run in parallel.
#![cfg(feature = "ros")]

mod common;
mod node_util;

use contour_grouping::grouping::FrameResult;
use contour_grouping::interfaces::{MarkerStyle, walk_path};
use contour_grouping::ros::NodeParams;
use contour_grouping::{FrameInput, Params};
use node_util::*;
use serde_json::json;

fn style(p: &NodeParams) -> MarkerStyle {
    MarkerStyle {
        metres_per_pixel: p.marker_scale,
        line_width_px: p.marker_line_width_px,
        text_height_px: p.marker_text_height_px,
    }
}

/// Serves `frames` to a node in namespace `/t<domain>` that takes compressed images too
/// (`use_compressed`), through the rclpy peer listening to its markers: the peer's report and
/// the node's log.
fn serve_compressed(
    py: &std::path::Path,
    domain: u16,
    dir: &std::path::Path,
    frames: &[PeerFrame],
) -> (serde_json::Value, String) {
    let ns = format!("/t{domain}");
    let m = manifest(
        dir,
        frames,
        json!({
            "image_topic": format!("{ns}/image"),
            "compressed_topic": format!("{ns}/image/compressed"),
            "listen": {"markers": format!("{ns}/contour_grouping/markers")},
        }),
    );
    let ns_arg = format!("__ns:={ns}");
    let node = NodeProc::start(
        domain,
        dir,
        &["--ros-args", "-r", &ns_arg, "-p", "use_compressed:=true"],
    );
    let out = dir.join("out.json");
    run_peer(py, "node_peer.py", domain, &[&m, &out], &node);
    let log = node.stop();
    (read_json(&out), log)
}

#[test]
fn raw_images_give_markers_particles_and_path_with_the_image_stamp() {
    const D: u16 = 41;
    let Some(py) = common::python("node raw images") else {
        return;
    };
    let dir = common::tempdir();
    let scenes = working_scenes(3, 3);
    let mut frames: Vec<PeerFrame> = scenes
        .iter()
        .enumerate()
        .map(|(i, s)| PeerFrame::mono8(s, stamp(D, i as u32)))
        .collect();
    // The first scene once more as rgb8 and bgra8: gray (v, v, v) has luma v, the same input
    // to the engine, and the node has the colour image for the region contrast as well.
    let gray = &scenes[0].image;
    let (w, h) = gray.dimensions();
    let rgb: Vec<u8> = gray.as_raw().iter().flat_map(|&v| [v, v, v]).collect();
    frames.push(PeerFrame::raw("rgb8", w, h, 3 * w, rgb, stamp(D, 3)));
    let bgra: Vec<u8> = gray.as_raw().iter().flat_map(|&v| [v, v, v, 255]).collect();
    frames.push(PeerFrame::raw("bgra8", w, h, 4 * w, bgra, stamp(D, 4)));
    let ns = "/t41";
    let fqn = format!("{ns}/contour_grouping");
    let m = manifest(
        dir.path(),
        &frames,
        json!({
            "image_topic": format!("{ns}/image"),
            "listen": {"markers": format!("{fqn}/markers"), "particles": format!("{fqn}/particles"),
                       "path": format!("{fqn}/path")},
        }),
    );
    let node = NodeProc::start(
        D,
        dir.path(),
        &["--model", "bottle", "--ros-args", "-r", "__ns:=/t41"],
    );
    let out = dir.path().join("out.json");
    run_peer(&py, "node_peer.py", D, &[&m, &out], &node);
    let log = node.stop();
    let got = read_json(&out);
    assert_eq!(
        got["unanswered"],
        json!([]),
        "frames without markers; node log:\n{log}"
    );

    let params = Params::default();
    let np = NodeParams::default();
    let mut truth_checked = 0;
    let as_colour = image::DynamicImage::ImageLuma8(gray.clone()).to_rgb8();
    let (gray_only, _) = expected(&params, "bottle", gray);
    let (coloured, coloured_particles) =
        expected_coloured(&params, "bottle", FrameInput::Image(gray), Some(&as_colour));
    let score = |r: &FrameResult| r.detections.first().map(|d| d.score);
    assert_ne!(
        score(&gray_only),
        score(&coloured),
        "the region contrast must change the colour frames' scores, or this test shows nothing"
    );
    for (i, f) in frames.iter().enumerate() {
        let scene = if i < 3 { &scenes[i] } else { &scenes[0] };
        let (result, n_particles) = if i < 3 {
            expected(&params, "bottle", &scene.image)
        } else {
            (coloured.clone(), coloured_particles)
        };
        check_markers(&got, &f.header(), &result, &style(&np));
        truth_checked += usize::from(check_truth(scene, &result, 0.1));
        let want = json!([f.stamp.sec, f.stamp.nanosec]);
        let parts = got["particles"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["stamp"] == want);
        let parts = parts.unwrap_or_else(|| panic!("no particles for frame {i}"));
        assert_eq!(parts["frame_id"], json!(f.frame_id));
        assert_eq!(
            parts["poses"].as_array().unwrap().len(),
            n_particles,
            "particles of frame {i}"
        );
        let path = got["path"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["stamp"] == want)
            .unwrap();
        let walk = result
            .detections
            .first()
            .map(|d| d.skeleton.clone())
            .unwrap_or_default();
        let want_path = walk_path(&f.header(), &walk, np.marker_scale);
        let poses = path["poses"].as_array().unwrap();
        assert_eq!(poses.len(), want_path.poses.len(), "path of frame {i}");
        for (p, q) in poses.iter().zip(&want_path.poses) {
            assert!((p[0].as_f64().unwrap() - q.pose.position.x).abs() < 1e-9);
            assert!((p[6].as_f64().unwrap() - q.pose.orientation.w).abs() < 1e-9);
        }
    }
    eprintln!(
        "truth geometry compared on {truth_checked} of {} frames",
        frames.len()
    );
    let [received, processed, _dropped, errors] = final_counters(&log);
    assert!(
        received >= frames.len() as u64 && processed >= frames.len() as u64,
        "{log}"
    );
    assert_eq!(errors, 0, "{log}");
}

#[test]
fn png_compressed_images_are_served_like_raw_ones() {
    const D: u16 = 42;
    let Some(py) = common::python("node compressed images") else {
        return;
    };
    let dir = common::tempdir();
    let scenes = working_scenes(5, 2);
    let frames: Vec<PeerFrame> = scenes
        .iter()
        .enumerate()
        .map(|(i, s)| {
            PeerFrame::compressed("mono8; png compressed", png(&s.image), stamp(D, i as u32))
        })
        .collect();
    let (got, log) = serve_compressed(&py, D, dir.path(), &frames);
    assert_eq!(got["unanswered"], json!([]), "{log}");
    for (f, scene) in frames.iter().zip(&scenes) {
        let (result, _) = expected(&Params::default(), "bottle", &scene.image);
        check_markers(&got, &f.header(), &result, &style(&NodeParams::default()));
        check_truth(scene, &result, 0.1);
    }
}

#[test]
fn edge_map_images_are_thresholded_when_input_is_edge_map() {
    const D: u16 = 50;
    let Some(py) = common::python("node edge-map input") else {
        return;
    };
    let dir = common::tempdir();
    // Each scene's outline (255 on the object's border, 0 elsewhere) as an edge map.
    let scenes = working_scenes(7, 2);
    let frames: Vec<PeerFrame> = scenes
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let o = &s.outlines[0];
            let (w, h) = o.dimensions();
            PeerFrame::raw("mono8", w, h, w, o.as_raw().clone(), stamp(D, i as u32))
        })
        .collect();
    let m = manifest(
        dir.path(),
        &frames,
        json!({
            "image_topic": "/t50/edges",
            "listen": {"markers": "/t50/contour_grouping/markers"},
        }),
    );
    let node = NodeProc::start(
        D,
        dir.path(),
        &[
            "--ros-args",
            "-r",
            "__ns:=/t50",
            "-p",
            "image_topic:=edges",
            "-p",
            "input_is_edge_map:=true",
        ],
    );
    let out = dir.path().join("out.json");
    run_peer(&py, "node_peer.py", D, &[&m, &out], &node);
    let log = node.stop();
    let got = read_json(&out);
    assert_eq!(got["unanswered"], json!([]), "{log}");
    let params = Params::default();
    for (f, scene) in frames.iter().zip(&scenes) {
        // The pipeline on the edge map itself, not on Canny's edges of it as a photograph.
        let input = contour_grouping::grouping::FrameInput::EdgeMap(&scene.outlines[0]);
        let (result, _) = expected_on(&params, "bottle", input);
        assert!(
            check_truth(scene, &result, 0.1),
            "the outline alone is found"
        );
        let (photo, _) = expected(&params, "bottle", &scene.outlines[0]);
        assert_ne!(
            photo.detections, result.detections,
            "Canny on the edge map groups the same: the test could not tell the inputs apart"
        );
        check_markers(&got, &f.header(), &result, &style(&NodeParams::default()));
    }
}

#[test]
fn our_contour_array_decodes_in_rclpy_field_by_field() {
    const D: u16 = 43;
    let Some(py) = common::python("node ContourArray") else {
        return;
    };
    if !have_msgs(&py, "node ContourArray") {
        return;
    }
    let dir = common::tempdir();
    let scene = working_scenes(8, 1).remove(0);
    let frames = [PeerFrame::mono8(&scene, stamp(D, 0))];
    let m = manifest(
        dir.path(),
        &frames,
        json!({
            "image_topic": "/t43/image",
            "listen": {"markers": "/t43/contour_grouping/markers",
                       "contours": "/t43/contour_grouping/contours"},
        }),
    );
    let node = NodeProc::start(D, dir.path(), &["--ros-args", "-r", "__ns:=/t43"]);
    let out = dir.path().join("out.json");
    run_peer(&py, "node_peer.py", D, &[&m, &out], &node);
    node.stop();
    let got = read_json(&out);
    let (result, _) = expected(&Params::default(), "bottle", &scene.image);
    let c = got["contours"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["stamp"] == json!([frames[0].stamp.sec, frames[0].stamp.nanosec]))
        .expect("ContourArray of the frame");
    assert_eq!(c["frame_id"], json!("test_camera"));
    assert_eq!(
        (c["width"].as_u64(), c["height"].as_u64()),
        (Some(320), Some(240))
    );
    assert!(c["processing_ms"].as_f64().unwrap() > 0.0);
    let dets = c["detections"].as_array().unwrap();
    assert_eq!(dets.len(), result.detections.len());
    for (d, w) in dets.iter().zip(&result.detections) {
        assert_eq!(d["model"], json!(w.model));
        close(w.score, &d["score"], "score");
        close_all(&w.bbox, &d["bbox"], "bbox");
        let segs = d["segments"].as_array().unwrap();
        assert_eq!(segs.len(), w.segments.len());
        for (s, t) in segs.iter().zip(&w.segments) {
            close_all(&t.a, &s["a"], "segment a");
            close_all(&t.b, &s["b"], "segment b");
            assert_eq!(s["support"].as_u64().unwrap() as usize, t.support);
            close(t.strength, &s["strength"], "strength");
        }
        let skel = d["skeleton"].as_array().unwrap();
        assert_eq!(skel.len(), w.skeleton.len());
        for (p, q) in skel.iter().zip(&w.skeleton) {
            close_all(q, p, "skeleton point");
        }
    }
    check_truth(&scene, &result, 0.1);
}

#[test]
fn bad_frames_are_skipped_counted_and_logged_once() {
    const D: u16 = 44;
    let Some(py) = common::python("node bad input") else {
        return;
    };
    let dir = common::tempdir();
    let scene = working_scenes(9, 1).remove(0);
    let (w, h) = scene.image.dimensions();
    let raw = scene.image.as_raw().clone();
    let mut corrupt = png(&scene.image);
    corrupt.truncate(corrupt.len() / 3);
    let bad = |mut f: PeerFrame| {
        f.expect_reply = false;
        f
    };
    let mut i = 0;
    let mut next = || {
        i += 1;
        stamp(D, i)
    };
    let frames = vec![
        PeerFrame::mono8(&scene, next()),
        bad(PeerFrame::raw(
            "yuv422",
            w,
            h,
            2 * w,
            vec![0; (2 * w * h) as usize],
            next(),
        )),
        PeerFrame::mono8(&scene, next()),
        bad(PeerFrame::raw("mono8", w, h, w + 1, raw.clone(), next())),
        PeerFrame::mono8(&scene, next()),
        bad(PeerFrame::raw("mono8", 0, 0, 0, Vec::new(), next())),
        PeerFrame::mono8(&scene, next()),
        bad(PeerFrame::compressed("png", corrupt, next())),
        PeerFrame::compressed("png", png(&scene.image), next()),
        bad(PeerFrame::raw(
            "yuv422",
            w,
            h,
            2 * w,
            vec![0; (2 * w * h) as usize],
            next(),
        )),
        PeerFrame::mono8(&scene, next()),
    ];
    let (got, log) = serve_compressed(&py, D, dir.path(), &frames);
    assert_eq!(
        got["unanswered"],
        json!([]),
        "a good frame after a bad one was not served:\n{log}"
    );
    let (result, _) = expected(&Params::default(), "bottle", &scene.image);
    for f in frames.iter().filter(|f| f.expect_reply) {
        check_markers(&got, &f.header(), &result, &style(&NodeParams::default()));
    }
    let [received, _, _, errors] = final_counters(&log);
    assert_eq!(errors, 5, "{log}");
    assert!(received >= frames.len() as u64, "{log}");
    for reason in [
        "unsupported encoding `yuv422`",
        "step 321 * height 240 = 77040 but data has 76800 bytes",
        "has zero size 0x0",
        "corrupt Png data",
    ] {
        let n = log.matches(reason).count();
        assert_eq!(n, 1, "`{reason}` logged {n} times (want once):\n{log}");
    }
}
