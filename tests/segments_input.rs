//! Bad and unusual input to the front end: unreadable and empty files, empty edge maps,
//! 16-bit and colour images, and the `segments` subcommand end to end.

mod common;

use std::process::Command;

use contour_grouping::edges;
use contour_grouping::params::Params;
use contour_grouping::segments;
use image::{GrayImage, ImageBuffer, Luma, Rgb, RgbImage};

#[test]
fn unreadable_and_empty_files_are_errors_naming_the_file() {
    let dir = common::tempdir();
    let missing = dir.path().join("missing.png");
    let err = edges::load_gray(&missing).unwrap_err().to_string();
    assert!(err.contains("missing.png"), "{err}");
    let junk = dir.path().join("junk.png");
    std::fs::write(&junk, b"not an image at all").unwrap();
    let err = edges::load_gray(&junk).unwrap_err().to_string();
    assert!(err.contains("junk.png"), "{err}");
    // A PGM header announcing zero columns.
    let empty = dir.path().join("empty.pgm");
    std::fs::write(&empty, b"P5\n0 4\n255\n").unwrap();
    let err = edges::load_gray(&empty).unwrap_err().to_string();
    assert!(err.contains("empty.pgm"), "{err}");
}

#[test]
fn zero_size_images_are_errors() {
    let p = Params::default();
    assert!(edges::from_image(&GrayImage::new(0, 0), &p.edges).is_err());
    assert!(edges::from_edge_map(&GrayImage::new(7, 0), &p.edges).is_err());
}

#[test]
fn an_edge_map_without_edges_gives_no_segments() {
    let p = Params::default();
    let blank = GrayImage::from_pixel(64, 48, Luma([3]));
    let map = edges::from_edge_map(&blank, &p.edges).unwrap();
    assert_eq!(map.edge_pixels(), 0);
    assert!(segments::fit(&map, &p.segments).is_empty());
    let flat = edges::from_image(&GrayImage::from_pixel(64, 48, Luma([120])), &p.edges).unwrap();
    assert!(segments::fit(&flat, &p.segments).is_empty());
}

/// A bright rectangle on a dark ground, as 16-bit gray and as RGB.
fn rectangle_u16() -> ImageBuffer<Luma<u16>, Vec<u16>> {
    ImageBuffer::from_fn(80, 60, |x, y| {
        let inside = (20..60).contains(&x) && (15..45).contains(&y);
        Luma([if inside { 50_000 } else { 8_000 }])
    })
}

#[test]
fn sixteen_bit_and_colour_images_are_scaled_to_8_bit() {
    let dir = common::tempdir();
    let p16 = dir.path().join("rect16.png");
    rectangle_u16().save(&p16).unwrap();
    let g = edges::load_gray(&p16).unwrap();
    let scaled = |v: f64| (v * 255.0 / 65_535.0).round() as u8;
    assert_eq!(g.get_pixel(40, 30).0[0], scaled(50_000.0));
    assert_eq!(g.get_pixel(2, 2).0[0], scaled(8_000.0));
    let prgb = dir.path().join("rect.png");
    RgbImage::from_fn(80, 60, |x, y| {
        let v = if (20..60).contains(&x) && (15..45).contains(&y) {
            200
        } else {
            30
        };
        Rgb([v, v, v])
    })
    .save(&prgb)
    .unwrap();
    let c = edges::load_gray(&prgb).unwrap();
    assert_eq!(c.get_pixel(40, 30).0[0], 200);
    // Both give the rectangle's four sides.
    let p = Params::default();
    for img in [g, c] {
        let segs = segments::fit(&edges::from_image(&img, &p.edges).unwrap(), &p.segments);
        assert_eq!(segs.len(), 4, "{segs:?}");
    }
}

/// Runs `contour_grouping segments ARGS...`.
fn segments_cli(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(common::binary())
        .arg("segments")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn segments_cli_writes_json_and_preview() {
    let dir = common::tempdir();
    let img = dir.path().join("rect16.png");
    rectangle_u16().save(&img).unwrap();
    let json = dir.path().join("segs.json");
    let png = dir.path().join("preview.png");
    let out = segments_cli(&[
        "--image".as_ref(),
        img.as_ref(),
        "-o".as_ref(),
        json.as_ref(),
        "--preview".as_ref(),
        png.as_ref(),
        "--set".as_ref(),
        "segments.min_length=10".as_ref(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(v["width"], 80);
    assert_eq!(v["segments"].as_array().unwrap().len(), 4);
    let preview = image::open(&png).unwrap();
    assert_eq!((preview.width(), preview.height()), (80, 60));

    // Unreadable input: exit code 1 and the file named.
    let out = segments_cli(&[
        "--edges".as_ref(),
        "/nonexistent/x_edges.tif".as_ref(),
        "-o".as_ref(),
        json.as_ref(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("x_edges.tif"));
    // Neither input given.
    let out = segments_cli(&["-o".as_ref(), json.as_ref()]);
    assert!(!out.status.success());
    // An edge map of another size than the image: an error naming both files and sizes,
    // and no output written.
    let small = dir.path().join("small_edges.png");
    image::GrayImage::new(40, 30).save(&small).unwrap();
    let json2 = dir.path().join("segs2.json");
    let out = segments_cli(&[
        "--edges".as_ref(),
        small.as_ref(),
        "--image".as_ref(),
        img.as_ref(),
        "-o".as_ref(),
        json2.as_ref(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    for part in ["small_edges.png", "rect16.png", "40x30", "80x60"] {
        assert!(err.contains(part), "{part} not in: {err}");
    }
    assert!(!json2.exists());
}

#[test]
fn segments_cli_runs_canny_on_the_channels_with_edges_colour() {
    // A red rectangle on a green ground of the same gray level: its sides are in the
    // colours only.
    let dir = common::tempdir();
    let img = dir.path().join("hues.png");
    RgbImage::from_fn(80, 60, |x, y| {
        let inside = (15..65).contains(&x) && (12..48).contains(&y);
        if inside {
            Rgb([200, 100, 100])
        } else {
            Rgb([100, 130, 100])
        }
    })
    .save(&img)
    .unwrap();
    let count = |set: &str| {
        let json = dir.path().join(format!("{set}.json"));
        let out = segments_cli(&[
            "--image".as_ref(),
            img.as_ref(),
            "-o".as_ref(),
            json.as_ref(),
            "--set".as_ref(),
            set.as_ref(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        v["segments"].as_array().unwrap().len()
    };
    assert_eq!(count("edges.colour=false"), 0);
    assert_eq!(count("edges.colour=true"), 4);
}
