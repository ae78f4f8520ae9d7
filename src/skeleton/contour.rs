//! Contour tracing of a binary shape: its largest part, small holes filled, outer border and
//! hole borders as ordered pixel chains (Suzuki-Abe border following, via `imageproc`).

use image::{GrayImage, Luma};
use imageproc::contours::{BorderType, find_contours};
use imageproc::region_labelling::{Connectivity, connected_components};

/// A pixel position `(x, y)`.
pub type Px = (i32, i32);

/// The traced borders of one 8-connected shape.
#[derive(Debug, Clone)]
pub struct Borders {
    /// Outer border, in the order the border follower visits it, turned if needed so that it
    /// runs clockwise on screen (positive [`oriented_area2`]).
    pub outer: Vec<Px>,
    /// Borders of the holes the shape keeps.
    pub holes: Vec<Vec<Px>>,
}

/// The largest 8-connected part of `mask` (nonzero = inside) as a 0/255 mask, with the number
/// of parts found and the pixel count of each dropped part.
pub fn largest_part(mask: &GrayImage) -> (GrayImage, Vec<usize>) {
    let labels = connected_components(mask, Connectivity::Eight, Luma([0u8]));
    let mut counts: Vec<usize> = Vec::new();
    for p in labels.pixels() {
        let l = p.0[0] as usize;
        if l > 0 {
            if counts.len() < l {
                counts.resize(l, 0);
            }
            counts[l - 1] += 1;
        }
    }
    let best = (0..counts.len()).max_by_key(|&i| (counts[i], std::cmp::Reverse(i)));
    let mut out = GrayImage::new(mask.width(), mask.height());
    if let Some(best) = best {
        for (o, l) in out.pixels_mut().zip(labels.pixels()) {
            if l.0[0] as usize == best + 1 {
                o.0[0] = 255;
            }
        }
    }
    let dropped = (0..counts.len())
        .filter(|&i| Some(i) != best)
        .map(|i| counts[i])
        .collect();
    (out, dropped)
}

/// Fills the holes (background parts not reaching the image border, 4-connected) of fewer
/// than `min_area` pixels; returns the areas of the filled and of the kept holes.
pub fn fill_small_holes(mask: &mut GrayImage, min_area: usize) -> (Vec<usize>, Vec<usize>) {
    let (w, h) = mask.dimensions();
    let mut inverted = mask.clone();
    for p in inverted.pixels_mut() {
        p.0[0] = if p.0[0] > 0 { 0 } else { 255 };
    }
    let labels = connected_components(&inverted, Connectivity::Four, Luma([0u8]));
    let mut counts: Vec<usize> = Vec::new();
    let mut touches: Vec<bool> = Vec::new();
    for (x, y, p) in labels.enumerate_pixels() {
        let l = p.0[0] as usize;
        if l == 0 {
            continue;
        }
        if counts.len() < l {
            counts.resize(l, 0);
            touches.resize(l, false);
        }
        counts[l - 1] += 1;
        if x == 0 || y == 0 || x + 1 == w || y + 1 == h {
            touches[l - 1] = true;
        }
    }
    let mut filled = Vec::new();
    let mut kept = Vec::new();
    for i in 0..counts.len() {
        if touches[i] {
            continue;
        }
        if counts[i] < min_area {
            filled.push(counts[i]);
        } else {
            kept.push(counts[i]);
        }
    }
    for (x, y, l) in labels.enumerate_pixels() {
        let l = l.0[0] as usize;
        if l > 0 && !touches[l - 1] && counts[l - 1] < min_area {
            mask.put_pixel(x, y, Luma([255]));
        }
    }
    (filled, kept)
}

/// Twice the oriented area of a closed pixel chain (shoelace); positive for a chain that runs
/// clockwise on screen (image coordinates, y down).
pub fn oriented_area2(pts: &[Px]) -> i64 {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            a.0 as i64 * b.1 as i64 - b.0 as i64 * a.1 as i64
        })
        .sum()
}

/// Traces the borders of a single-part mask whose pixels do not touch the image border.
/// The outer border is oriented to positive [`oriented_area2`]; holes keep their order.
pub fn trace(mask: &GrayImage) -> Option<Borders> {
    let contours = find_contours::<i32>(mask);
    let mut outer: Option<Vec<Px>> = None;
    let mut holes = Vec::new();
    for c in contours {
        let pts: Vec<Px> = dedup_closed(c.points.iter().map(|p| (p.x, p.y)).collect());
        match c.border_type {
            BorderType::Outer => {
                if outer.as_ref().is_none_or(|o| o.len() < pts.len()) {
                    outer = Some(pts);
                }
            }
            BorderType::Hole => holes.push(pts),
        }
    }
    let mut outer = outer?;
    if oriented_area2(&outer) < 0 {
        outer.reverse();
    }
    Some(Borders { outer, holes })
}

/// Drops consecutive repeats (and a last point equal to the first).
fn dedup_closed(mut pts: Vec<Px>) -> Vec<Px> {
    pts.dedup();
    while pts.len() > 1 && pts.first() == pts.last() {
        pts.pop();
    }
    pts
}

/// Douglas-Peucker simplification of a closed curve (its first point not repeated at the
/// end) to `tolerance` pixels: split where farthest from `curve[0]`, and both halves
/// simplified as open chains (Douglas-Peucker needs distinct ends). The vertices, `curve[0]`
/// first and not repeated.
pub fn simplify_loop(
    curve: &[imageproc::point::Point<f64>],
    tolerance: f64,
) -> Vec<imageproc::point::Point<f64>> {
    if curve.len() < 3 {
        return curve.to_vec();
    }
    let far = (0..curve.len())
        .max_by(|&a, &b| {
            let d = |i: usize| (curve[i].x - curve[0].x).hypot(curve[i].y - curve[0].y);
            d(a).total_cmp(&d(b))
        })
        .expect("at least three points");
    let mut closed = curve.to_vec();
    closed.push(curve[0]);
    let eps = tolerance.max(1e-6);
    let mut simple = imageproc::geometry::approximate_polygon_dp(&closed[..=far], eps, false);
    simple.pop();
    simple.extend(imageproc::geometry::approximate_polygon_dp(
        &closed[far..],
        eps,
        false,
    ));
    simple.pop();
    simple
}

/// Douglas-Peucker simplification of a closed chain to `tolerance` pixels, each vertex then
/// moved `offset` pixels outward along its normal (border pixels' centers lie half a pixel
/// inside the shape's true boundary). `outer` must have positive [`oriented_area2`].
pub fn simplify_outline(outer: &[Px], tolerance: f64, offset: f64) -> Vec<[f64; 2]> {
    use imageproc::point::Point;
    if outer.len() < 3 {
        return outer.iter().map(|p| [p.0 as f64, p.1 as f64]).collect();
    }
    // Start at the point farthest from the centroid (a vertex of any simplification: the
    // ends of an open chain are always kept), split where farthest from there, and simplify
    // both halves as open chains.
    let n0 = outer.len() as f64;
    let cx = outer.iter().map(|p| p.0 as f64).sum::<f64>() / n0;
    let cy = outer.iter().map(|p| p.1 as f64).sum::<f64>() / n0;
    let start = (0..outer.len())
        .max_by(|&a, &b| {
            let d = |i: usize| (outer[i].0 as f64 - cx).hypot(outer[i].1 as f64 - cy);
            d(a).total_cmp(&d(b)).then(b.cmp(&a))
        })
        .expect("at least three points");
    let curve: Vec<Point<f64>> = outer[start..]
        .iter()
        .chain(&outer[..start])
        .map(|p| Point::new(p.0 as f64, p.1 as f64))
        .collect();
    let simple = simplify_loop(&curve, tolerance);
    let n = simple.len();
    if n < 3 {
        return simple.iter().map(|p| [p.x, p.y]).collect();
    }
    (0..n)
        .map(|i| {
            let (a, b, c) = (simple[(i + n - 1) % n], simple[i], simple[(i + 1) % n]);
            // Positive oriented area with y down: the outward normal of edge d is (d.y, -d.x).
            let nrm = |dx: f64, dy: f64| {
                let l = dx.hypot(dy).max(1e-12);
                (dy / l, -dx / l)
            };
            let n1 = nrm(b.x - a.x, b.y - a.y);
            let n2 = nrm(c.x - b.x, c.y - b.y);
            let (sx, sy) = (n1.0 + n2.0, n1.1 + n2.1);
            let l = sx.hypot(sy);
            if l < 1e-9 {
                return [b.x, b.y];
            }
            // Keep the offset of both edges equal to `offset` (miter), bounded at sharp tips.
            let cos_half = (l / 2.0).max(0.5);
            let k = offset / cos_half / l;
            [b.x + sx * k, b.y + sy * k]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect_mask(w: u32, h: u32, x0: u32, y0: u32, x1: u32, y1: u32) -> GrayImage {
        GrayImage::from_fn(w, h, |x, y| {
            Luma([if (x0..=x1).contains(&x) && (y0..=y1).contains(&y) {
                255
            } else {
                0
            }])
        })
    }

    #[test]
    fn traces_a_rectangle_border() {
        let m = rect_mask(12, 10, 2, 3, 8, 6);
        let b = trace(&m).unwrap();
        assert_eq!(b.outer.len(), 2 * (7 + 4) - 4);
        assert!(oriented_area2(&b.outer) > 0);
        assert!(b.holes.is_empty());
        let outline = simplify_outline(&b.outer, 1.0, 0.5);
        assert_eq!(outline.len(), 4);
        let xs: Vec<f64> = outline.iter().map(|p| p[0]).collect();
        let min = xs.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (min - 1.5).abs() < 1e-9 && (max - 8.5).abs() < 1e-9,
            "{outline:?}"
        );
    }

    #[test]
    fn keeps_largest_part_and_fills_small_holes() {
        let mut m = rect_mask(20, 20, 2, 2, 15, 15);
        m.put_pixel(18, 18, Luma([255]));
        m.put_pixel(5, 5, Luma([0]));
        for y in 9..13 {
            for x in 9..13 {
                m.put_pixel(x, y, Luma([0]));
            }
        }
        let (mut part, dropped) = largest_part(&m);
        assert_eq!(dropped, vec![1]);
        let (filled, kept) = fill_small_holes(&mut part, 4);
        assert_eq!(filled, vec![1]);
        assert_eq!(kept, vec![16]);
        assert_eq!(part.get_pixel(5, 5).0[0], 255);
        assert_eq!(trace(&part).unwrap().holes.len(), 1);
    }
}
