//! From an image to a filled mask: a filled silhouette is taken as it is; a line drawing (like
//! the ETHZ hand-drawn models: thin dark outlines on white) has its open line ends joined and
//! the regions its lines enclose filled.

use image::{GrayImage, Luma};
use imageproc::drawing::draw_line_segment_mut;
use imageproc::region_labelling::{Connectivity, connected_components};

use super::{distance, graph, prune};
use crate::error::{Error, Result};
use crate::params::ModelParams;

fn shape_err(what: &str, reason: impl Into<String>) -> Error {
    Error::Shape {
        what: what.to_string(),
        reason: reason.into(),
    }
}

/// A shape image read as a mask, and as drawn lines when it is a line drawing.
#[derive(Debug, Clone)]
pub struct Drawing {
    /// 255 inside the shape.
    pub mask: GrayImage,
    /// What was done to the input.
    pub notes: Vec<String>,
    /// A line drawing's own lines, thinned and traced into open polylines (input pixel
    /// coordinates), without the joins added to close it; empty for a filled mask.
    pub lines: Vec<Vec<[f64; 2]>>,
    /// Free line ends (`[point, outward unit direction]`, input pixel coordinates): where
    /// the drawing stops short of closing the object (a giraffe's legs cut off), so its
    /// contour goes on beyond the model.
    pub open_ends: Vec<[[f64; 2]; 2]>,
}

/// Turns a gray image into a mask (255 inside), saying in the notes what was done.
///
/// The background is the value (dark or light, split at 128) most frequent on the image
/// border; the rest is ink. Ink nowhere farther than `line_max_width` from the background is
/// a line drawing.
pub fn to_mask(gray: &GrayImage, p: &ModelParams, what: &str) -> Result<(GrayImage, Vec<String>)> {
    read(gray, p, what).map(|d| (d.mask, d.notes))
}

/// Like [`to_mask`], also tracing a line drawing's lines.
pub fn read(gray: &GrayImage, p: &ModelParams, what: &str) -> Result<Drawing> {
    let (w, h) = gray.dimensions();
    if w == 0 || h == 0 {
        return Err(shape_err(what, "the image has no pixels"));
    }
    let dark: Vec<bool> = gray.pixels().map(|q| q.0[0] < 128).collect();
    let border: Vec<usize> = (0..(w * h) as usize)
        .filter(|&i| {
            let (x, y) = (i as u32 % w, i as u32 / w);
            x == 0 || y == 0 || x + 1 == w || y + 1 == h
        })
        .collect();
    let dark_border = border.iter().filter(|&&i| dark[i]).count();
    let background_dark = 2 * dark_border > border.len();
    let ink: Vec<bool> = dark.iter().map(|&d| d != background_dark).collect();
    let ink_count = ink.iter().filter(|&&b| b).count();
    if ink_count == 0 {
        return Err(shape_err(what, "the image is uniform: no shape in it"));
    }
    let tone = if background_dark { "light" } else { "dark" };
    let (wu, hu) = (w as usize, h as usize);
    let bg: Vec<bool> = ink.iter().map(|&b| !b).collect();
    let ft = distance::feature_transform(&bg, wu, hu);
    let thickest = (0..wu * hu)
        .filter(|&i| ink[i])
        .map(|i| ft.dist2[i])
        .max()
        .unwrap_or(0);
    let as_mask = |v: &[bool]| {
        GrayImage::from_fn(w, h, |x, y| {
            Luma([if v[(y * w + x) as usize] { 255 } else { 0 }])
        })
    };
    if (thickest as f64) > p.line_max_width * p.line_max_width {
        let note = format!("filled mask: {tone} pixels are inside");
        return Ok(Drawing {
            mask: as_mask(&ink),
            notes: vec![note],
            lines: Vec::new(),
            open_ends: Vec::new(),
        });
    }
    let mut notes = vec![format!(
        "line drawing: {tone} lines at most {:.1} px from their edge",
        (thickest as f64).sqrt()
    )];
    let mut lines = as_mask(&ink);
    let joined = join_ends(&ink, &ft, wu, hu, p.join_gap, &mut lines);
    if !joined.is_empty() {
        notes.push(format!(
            "joined {} pair(s) of open line ends, gaps {:?} px",
            joined.len(),
            joined
                .iter()
                .map(|g| (g * 10.0).round() / 10.0)
                .collect::<Vec<_>>()
        ));
    }
    let (filled, areas) = fill_enclosed(&lines);
    if areas.is_empty() {
        return Err(shape_err(
            what,
            format!(
                "the line drawing encloses no region (an open outline with gaps wider than \
                 model.join_gap = {} px?)",
                p.join_gap
            ),
        ));
    }
    notes.push(format!(
        "filled {} enclosed region(s) of {areas:?} px, lines included",
        areas.len()
    ));
    let lines = trace_lines(&ink, &ft, wu, hu, p.outline_tolerance);
    notes.push(format!("drawn lines: {} polyline(s)", lines.len()));
    let open_ends = open_ends(&lines);
    if !open_ends.is_empty() {
        notes.push(format!(
            "{} free line end(s): the contour goes on there",
            open_ends.len()
        ));
    }
    Ok(Drawing {
        mask: filled,
        notes,
        lines,
        open_ends,
    })
}

/// The free ends of the polylines (no other line end within 2.5 px: not at a junction, not
/// closing a loop), with the outward direction of their last piece.
fn open_ends(lines: &[Vec<[f64; 2]>]) -> Vec<[[f64; 2]; 2]> {
    let ends: Vec<([f64; 2], [f64; 2])> = lines
        .iter()
        .filter(|l| l.len() >= 2)
        .flat_map(|l| {
            let n = l.len();
            [(l[0], l[1]), (l[n - 1], l[n - 2])]
        })
        .collect();
    let mut out = Vec::new();
    for (i, &(end, prev)) in ends.iter().enumerate() {
        let shared = ends
            .iter()
            .enumerate()
            .any(|(j, &(e, _))| j != i && (e[0] - end[0]).hypot(e[1] - end[1]) < 2.5);
        let (dx, dy) = (end[0] - prev[0], end[1] - prev[1]);
        let len = dx.hypot(dy);
        if !shared && len > 0.0 {
            out.push([end, [dx / len, dy / len]]);
        }
    }
    out
}

/// The ink thinned to one pixel (end points kept), linked into chains at junctions and
/// simplified by Douglas-Peucker within `tolerance` pixels: open polylines, pixel centres.
fn trace_lines(
    ink: &[bool],
    ft: &distance::FeatureTransform,
    w: usize,
    h: usize,
    tolerance: f64,
) -> Vec<Vec<[f64; 2]>> {
    use imageproc::point::Point;
    let mut thin = ink.to_vec();
    prune::thin(&mut thin, w, h, ft, prune::Keep::Ends);
    let binary = GrayImage::from_fn(w as u32, h as u32, |x, y| {
        Luma([if thin[y as usize * w + x as usize] {
            255
        } else {
            0
        }])
    });
    let edges = crate::edges::EdgeMap::unit(binary);
    crate::segments::chains::link(&edges, 2)
        .into_iter()
        .map(|c| {
            let mut curve: Vec<Point<f64>> = c
                .pixels
                .iter()
                .map(|q| Point::new(q[0] as f64, q[1] as f64))
                .collect();
            // A chain from a junction back to itself is a loop too.
            let returns = curve.len() > 2 && curve[0] == curve[curve.len() - 1];
            if returns {
                curve.pop();
            }
            let simple = if (c.closed || returns) && curve.len() > 2 {
                // A loop: closed again after its start.
                let mut simple = super::contour::simplify_loop(&curve, tolerance);
                simple.push(curve[0]);
                simple
            } else {
                imageproc::geometry::approximate_polygon_dp(&curve, tolerance.max(1e-6), false)
            };
            simple.into_iter().map(|q| [q.x, q.y]).collect::<Vec<_>>()
        })
        .filter(|l| l.len() >= 2)
        .collect()
}

/// Joins open line ends pairwise, closest pairs first, when closer than `gap`; draws the
/// joining segments into `lines` and returns their lengths.
fn join_ends(
    ink: &[bool],
    ft: &distance::FeatureTransform,
    w: usize,
    h: usize,
    gap: f64,
    lines: &mut GrayImage,
) -> Vec<f64> {
    let mut thin = ink.to_vec();
    // Every end point is kept: the lines are thinned, not shortened.
    prune::thin(&mut thin, w, h, ft, prune::Keep::Ends);
    let g = graph::build(&thin, w, h);
    let ends: Vec<(f64, f64)> = g
        .ends()
        .iter()
        .map(|&n| {
            let p = g.nodes[n].pixels[0];
            ((p % w) as f64, (p / w) as f64)
        })
        .collect();
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for i in 0..ends.len() {
        for j in i + 1..ends.len() {
            let d = (ends[i].0 - ends[j].0).hypot(ends[i].1 - ends[j].1);
            if d <= gap {
                pairs.push((d, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
    let mut used = vec![false; ends.len()];
    let mut out = Vec::new();
    for (d, i, j) in pairs {
        if used[i] || used[j] {
            continue;
        }
        used[i] = true;
        used[j] = true;
        let (a, b) = (ends[i], ends[j]);
        draw_line_segment_mut(
            lines,
            (a.0 as f32, a.1 as f32),
            (b.0 as f32, b.1 as f32),
            Luma([255]),
        );
        out.push(d);
    }
    out
}

/// Lines plus every background region (4-connected) that does not reach the image border.
fn fill_enclosed(lines: &GrayImage) -> (GrayImage, Vec<usize>) {
    let (w, h) = lines.dimensions();
    let mut bg = lines.clone();
    for q in bg.pixels_mut() {
        q.0[0] = if q.0[0] > 0 { 0 } else { 255 };
    }
    let labels = connected_components(&bg, Connectivity::Four, Luma([0u8]));
    let mut counts: Vec<usize> = Vec::new();
    let mut open: Vec<bool> = Vec::new();
    for (x, y, l) in labels.enumerate_pixels() {
        let l = l.0[0] as usize;
        if l == 0 {
            continue;
        }
        if counts.len() < l {
            counts.resize(l, 0);
            open.resize(l, false);
        }
        counts[l - 1] += 1;
        if x == 0 || y == 0 || x + 1 == w || y + 1 == h {
            open[l - 1] = true;
        }
    }
    let mut out = lines.clone();
    for (x, y, l) in labels.enumerate_pixels() {
        let l = l.0[0] as usize;
        if l > 0 && !open[l - 1] {
            out.put_pixel(x, y, Luma([255]));
        }
    }
    let areas = (0..counts.len())
        .filter(|&i| !open[i])
        .map(|i| counts[i])
        .collect();
    (out, areas)
}

#[cfg(test)]
mod tests {
    use super::*;
    use imageproc::drawing::draw_hollow_rect_mut;
    use imageproc::rect::Rect;

    #[test]
    fn a_drawn_rectangle_with_a_gap_is_closed_and_filled() {
        let mut img = GrayImage::from_pixel(60, 50, Luma([255]));
        draw_hollow_rect_mut(&mut img, Rect::at(10, 10).of_size(40, 30), Luma([0]));
        for x in 20..26 {
            img.put_pixel(x, 10, Luma([255])); // a 6 px gap in the top line
        }
        let (mask, notes) = to_mask(&img, &ModelParams::default(), "t").unwrap();
        assert_eq!(mask.get_pixel(30, 25).0[0], 255, "{notes:?}");
        assert_eq!(mask.get_pixel(5, 5).0[0], 0);
        assert!(notes.iter().any(|n| n.contains("joined 1")), "{notes:?}");
    }

    #[test]
    fn a_filled_blob_is_a_mask_and_a_blank_image_an_error() {
        let mut img = GrayImage::from_pixel(40, 40, Luma([0]));
        for y in 10..30 {
            for x in 12..28 {
                img.put_pixel(x, y, Luma([200]));
            }
        }
        let (mask, notes) = to_mask(&img, &ModelParams::default(), "t").unwrap();
        assert_eq!(mask.get_pixel(20, 20).0[0], 255);
        assert!(notes[0].contains("filled mask"), "{notes:?}");
        let blank = GrayImage::from_pixel(10, 10, Luma([255]));
        let err = to_mask(&blank, &ModelParams::default(), "t").unwrap_err();
        assert!(err.to_string().contains("uniform"), "{err}");
    }

    /// Sum of the polylines' lengths, and whether some polyline point is near `q`.
    fn length_and_near(lines: &[Vec<[f64; 2]>], q: [f64; 2]) -> (f64, bool) {
        let len = lines
            .iter()
            .flat_map(|l| l.windows(2))
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .sum();
        let near = lines
            .iter()
            .flatten()
            .any(|p| (p[0] - q[0]).hypot(p[1] - q[1]) < 2.5);
        (len, near)
    }

    #[test]
    fn drawn_lines_keep_every_part_and_leave_out_the_joins() {
        // A closed rectangle (perimeter 2 * (40 + 30) = 140) and, apart from it, a small
        // closed square (perimeter 32): both are drawn lines, though only the rectangle
        // becomes the mask's part with a skeleton.
        let mut img = GrayImage::from_pixel(80, 60, Luma([255]));
        draw_hollow_rect_mut(&mut img, Rect::at(10, 20).of_size(41, 31), Luma([0]));
        draw_hollow_rect_mut(&mut img, Rect::at(60, 2).of_size(9, 9), Luma([0]));
        let d = read(&img, &ModelParams::default(), "t").unwrap();
        // Thinning and Douglas-Peucker cut each corner by a pixel or two.
        let (len, near_small) = length_and_near(&d.lines, [60.0, 2.0]);
        assert!((len - 172.0).abs() < 10.0, "length {len}, {:?}", d.lines);
        assert!(near_small, "{:?}", d.lines);
        assert!(d.open_ends.is_empty(), "{:?}", d.open_ends);
        // The same rectangle with a 6 px gap: the join closes the mask, not the lines.
        let mut open = GrayImage::from_pixel(60, 50, Luma([255]));
        draw_hollow_rect_mut(&mut open, Rect::at(10, 10).of_size(41, 31), Luma([0]));
        for x in 20..26 {
            open.put_pixel(x, 10, Luma([255]));
        }
        let d = read(&open, &ModelParams::default(), "t").unwrap();
        assert_eq!(d.mask.get_pixel(30, 25).0[0], 255);
        let (len, near_gap) = length_and_near(&d.lines, [22.5, 10.0]);
        assert!((len - 134.0).abs() < 10.0, "length {len}, {:?}", d.lines);
        assert!(!near_gap, "{:?}", d.lines);
        // The gap's two sides are the free ends, each pointing into the gap.
        let mut ends = d.open_ends.clone();
        ends.sort_by(|a, b| a[0][0].total_cmp(&b[0][0]));
        assert_eq!(ends.len(), 2, "{ends:?}");
        assert!(
            (ends[0][0][0] - 19.0).abs() <= 1.0 && ends[0][1][0] > 0.9,
            "{ends:?}"
        );
        assert!(
            (ends[1][0][0] - 26.0).abs() <= 1.0 && ends[1][1][0] < -0.9,
            "{ends:?}"
        );
        // A filled mask has no drawn lines.
        let blob = GrayImage::from_fn(40, 40, |x, y| {
            Luma([if (10..30).contains(&x) && (10..30).contains(&y) {
                0
            } else {
                255
            }])
        });
        assert!(
            read(&blob, &ModelParams::default(), "t")
                .unwrap()
                .lines
                .is_empty()
        );
    }
}
