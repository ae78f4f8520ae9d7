//! Region contrast (beyond the paper): how much the colours inside a grouped contour differ
//! from those just around it. An object's contour separates two regions; an outline pieced
//! together from clutter mostly runs through one (the colours differ little across it). The
//! detection's score is multiplied by `(χ² + 0.001)^detection.region_power` when the
//! frame's colour image is known ([`super::Pipeline::run_coloured`]). The same two
//! histograms, for the bent outline before its contour is grouped, tell the trace which
//! edges separate the region from its surround ([`ColourModel`]).

use image::{GrayImage, Luma, RgbImage};
use imageproc::distance_transform::euclidean_squared_distance_transform;

use crate::centers::round_i64;
use crate::segments::Segment;

/// The colour image the contrast reads from a decoded image: `None` for a gray one, which
/// leaves the contrast out (a gray camera's frames, or a gray photograph, have no colours to
/// tell regions by).
pub fn colour_of(image: &image::DynamicImage) -> Option<RgbImage> {
    image.color().has_color().then(|| image.to_rgb8())
}

/// Colour levels per channel of the histograms (8 levels: 512 bins).
const LEVELS: usize = 8;

/// The χ² distance, `½ Σ (a − b)² / (a + b)`, between two histograms normalised to sum 1:
/// 0 for equal ones, 1 for disjoint ones.
fn chi2(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .filter(|(x, y)| **x + **y > 0.0)
        .map(|(x, y)| (x - y) * (x - y) / (x + y))
        .sum::<f64>()
        * 0.5
}

/// The region contrast of a grouped contour: the χ² distance between the colour histogram
/// (8 levels a channel) of the region it encloses and that of its surround, the pixels
/// outside that region within `ring` times the diagonal of `bbox`. The region is the polygon
/// through the segments' end points in contour order (filled even-odd, so a concave
/// outline, a giraffe's neck and legs, keeps its shape). With `cells` > 0 the window (the
/// region's box grown by the ring) is measured on a grid of at most `cells` cells along its
/// longer side, each cell's centre pixel standing for it: the histograms are shares, and a
/// few thousand samples fix them as well as every pixel does. 0 when the polygon has fewer
/// than three corners or either region has no pixel.
pub fn contrast(
    colour: &RgbImage,
    segments: &[Segment],
    bbox: &[f64; 4],
    ring: f64,
    cells: usize,
) -> f64 {
    let mut corners: Vec<[f64; 2]> = segments
        .iter()
        .flat_map(|s| [s.a, s.b])
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    corners.dedup();
    while corners.len() > 1 && corners.first() == corners.last() {
        corners.pop();
    }
    let r = ring * (bbox[2] - bbox[0]).hypot(bbox[3] - bbox[1]);
    match histograms(colour, &corners, r, cells) {
        Some((hin, hout)) => chi2(&hin, &hout),
        None => 0.0,
    }
}

/// The colour histograms (8 levels a channel, each normalised to sum 1) of the region the
/// closed polygon `corners` encloses (even-odd) and of its surround, the pixels outside it
/// within `r` pixels, measured on a grid of at most `cells` cells along the window's longer
/// side (0: every pixel). `None` when the polygon has fewer than three corners or either
/// region has no pixel.
fn histograms(
    colour: &RgbImage,
    corners: &[[f64; 2]],
    r: f64,
    cells: usize,
) -> Option<(Vec<f64>, Vec<f64>)> {
    if corners.len() < 3 {
        return None;
    }
    let (w, h) = (colour.width() as f64, colour.height() as f64);
    // The window: the polygon's box grown by the ring, within the image.
    let [x0, y0, x1, y1] = super::verify::bbox_of(corners);
    let x0 = (x0 - r).floor().clamp(0.0, w) as u32;
    let y0 = (y0 - r).floor().clamp(0.0, h) as u32;
    let x1 = (x1 + r).ceil().clamp(0.0, w) as u32;
    let y1 = (y1 + r).ceil().clamp(0.0, h) as u32;
    if x1 <= x0 || y1 <= y0 {
        return None;
    }
    // Pixels per cell: cell (i, j) holds the pixels from (x0 + k i, y0 + k j) on and
    // stands for them by its centre pixel.
    let k = match cells {
        0 => 1,
        n => (x1 - x0).max(y1 - y0).div_ceil(n as u32).max(1),
    };
    let (gw, gh) = ((x1 - x0).div_ceil(k), (y1 - y0).div_ceil(k));
    let (kf, centre) = (f64::from(k), (k - 1) / 2);
    // The corners in cell units, cell centres at integers.
    let poly: Vec<[f64; 2]> = corners
        .iter()
        .map(|p| {
            let c = |v: f64, o: u32| (v - f64::from(o + centre)) / kf;
            [c(p[0], x0), c(p[1], y0)]
        })
        .collect();
    let inside = fill_even_odd(&poly, gw, gh);
    let d2 = euclidean_squared_distance_transform(&inside);
    let (mut hin, mut hout) = (vec![0.0; BINS], vec![0.0; BINS]);
    let r2 = (r / kf) * (r / kf);
    for (i, j, v) in inside.enumerate_pixels() {
        let c = colour.get_pixel(
            (x0 + k * i + centre).min(x1 - 1),
            (y0 + k * j + centre).min(y1 - 1),
        );
        if v[0] > 0 {
            hin[bin(c)] += 1.0;
        } else if d2.get_pixel(i, j)[0] <= r2 {
            hout[bin(c)] += 1.0;
        }
    }
    let (nin, nout): (f64, f64) = (hin.iter().sum(), hout.iter().sum());
    if nin == 0.0 || nout == 0.0 {
        return None;
    }
    hin.iter_mut().for_each(|v| *v /= nin);
    hout.iter_mut().for_each(|v| *v /= nout);
    Some((hin, hout))
}

/// Histogram bins: `LEVELS` a channel.
const BINS: usize = LEVELS * LEVELS * LEVELS;

/// The histogram bin of a colour.
fn bin(c: &image::Rgb<u8>) -> usize {
    let q = |v: u8| v as usize * LEVELS / 256;
    (q(c[0]) * LEVELS + q(c[1])) * LEVELS + q(c[2])
}

/// Which side of a boundary is the object's, by colour: the log-ratio of a region's colour
/// histogram to its surround's (each bin's share smoothed by `1 / BINS`), for one placed
/// outline. The trace ([`super::trace`]) weighs the edges it may follow by how well they
/// separate the two, and the grouped contour ([`super::contour`],
/// `detection.contour_colour_*`) drops pieces that separate nothing and takes in farther
/// ones that do: an edge beside the instance's boundary (a shadow, a neighbour's side) has
/// the surround's colours on both sides of it, a label's edge the region's.
pub struct ColourModel<'a> {
    colour: &'a RgbImage,
    log_ratio: Vec<f64>,
}

impl<'a> ColourModel<'a> {
    /// The model of the region the closed outline `pts` encloses against its surround within
    /// `r` pixels (8 levels a channel, on a grid of at most `cells` cells along the window's
    /// longer side, as [`contrast`] measures them); `None` when either region is empty.
    pub fn of(colour: &'a RgbImage, pts: &[[f64; 2]], r: f64, cells: usize) -> Option<Self> {
        let (hin, hout) = histograms(colour, pts, r, cells)?;
        let e = 1.0 / BINS as f64;
        let log_ratio = hin
            .iter()
            .zip(&hout)
            .map(|(a, b)| ((a + e) / (b + e)).ln())
            .collect();
        Some(ColourModel { colour, log_ratio })
    }

    /// The log-ratio at pixel `p` (rounded; clamped into the image).
    pub fn at(&self, p: [f64; 2]) -> f64 {
        let (w, h) = (self.colour.width(), self.colour.height());
        // The nearest pixel, clamped to the image.
        let x = round_i64(p[0]).clamp(0, w as i64 - 1) as u32;
        let y = round_i64(p[1]).clamp(0, h as i64 - 1) as u32;
        self.log_ratio[bin(self.colour.get_pixel(x, y))]
    }

    /// How well a boundary at `p` with unit normal `n` separates the region from its
    /// surround: the difference of the mean log-ratios at `d` and `2d` on either side,
    /// over `full`, at most 1.
    pub fn separation(&self, p: [f64; 2], n: [f64; 2], d: f64, full: f64) -> f64 {
        let side = |s: f64| {
            (self.at([p[0] + s * d * n[0], p[1] + s * d * n[1]])
                + self.at([p[0] + 2.0 * s * d * n[0], p[1] + 2.0 * s * d * n[1]]))
                / 2.0
        };
        ((side(1.0) - side(-1.0)).abs() / full).min(1.0)
    }

    /// The mean [`ColourModel::separation`] along segment `s`, read every 2 px or so (at
    /// least at its two ends).
    pub fn mean_separation(&self, s: &Segment, d: f64, full: f64) -> f64 {
        let l = s.length();
        if l <= 0.0 {
            return 0.0;
        }
        let t = s.direction();
        let n = [-t[1], t[0]];
        let k = ((l / 2.0).ceil() as usize).max(2);
        (0..k)
            .map(|i| self.separation(s.at(i as f64 / (k - 1) as f64), n, d, full))
            .sum::<f64>()
            / k as f64
    }
}

/// The cells of a `gw` x `gh` grid whose centres (the integer points) lie inside the closed
/// polygon `poly` by the even-odd rule, as 255 (the others 0). Unlike `imageproc`'s polygon
/// drawing, which also sets every cell the outline passes through, a cell on the outline
/// counts by where its centre lies: on a coarse grid the outline's cells would otherwise
/// take a good share of the inside.
fn fill_even_odd(poly: &[[f64; 2]], gw: u32, gh: u32) -> GrayImage {
    let mut grid = GrayImage::new(gw, gh);
    let mut crossings = Vec::new();
    for j in 0..gh {
        let v = f64::from(j);
        crossings.clear();
        for (a, b) in poly.iter().zip(poly.iter().cycle().skip(1)) {
            // Half-open in v, so a corner on the scan line counts once.
            if (a[1] <= v) != (b[1] <= v) {
                crossings.push(a[0] + (v - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
            }
        }
        crossings.sort_by(f64::total_cmp);
        for pair in crossings.chunks_exact(2) {
            let from = pair[0].ceil().max(0.0) as u32;
            let to = (pair[1].ceil().max(0.0) as u32).min(gw);
            for i in from..to {
                grid.put_pixel(i, j, Luma([255]));
            }
        }
    }
    grid
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The four sides of the square `[40, 80] x [40, 80]` as segments.
    fn square() -> Vec<Segment> {
        let c = [[40.0, 40.0], [80.0, 40.0], [80.0, 80.0], [40.0, 80.0]];
        (0..4).map(|i| Segment::new(c[i], c[(i + 1) % 4])).collect()
    }

    #[test]
    fn a_contour_around_a_coloured_patch_contrasts_and_one_in_a_plain_region_does_not() {
        let segs = square();
        let bbox = [40.0, 40.0, 80.0, 80.0];
        let plain = RgbImage::from_pixel(120, 120, image::Rgb([30, 60, 200]));
        let mut patch = plain.clone();
        for y in 40..80 {
            for x in 40..80 {
                patch.put_pixel(x, y, image::Rgb([220, 40, 20]));
            }
        }
        let on_patch = contrast(&patch, &segs, &bbox, 0.15, 0);
        let on_plain = contrast(&plain, &segs, &bbox, 0.15, 0);
        assert!(on_patch > 0.9, "{on_patch}");
        assert!(on_plain < 1e-12, "{on_plain}");
        // Half the patch: the contour straddles two regions, and contrasts less.
        let mut half = plain.clone();
        for y in 40..80 {
            for x in 0..60 {
                half.put_pixel(x, y, image::Rgb([220, 40, 20]));
            }
        }
        let straddling = contrast(&half, &segs, &bbox, 0.15, 0);
        assert!(
            straddling > 0.05 && straddling < on_patch - 0.3,
            "{straddling}"
        );
        // Measured on a coarser grid (the window is 58 px a side: 3 px a cell at 20 cells),
        // the contrasts stay about where they were.
        for (img, full) in [(&patch, on_patch), (&half, straddling)] {
            let coarse = contrast(img, &segs, &bbox, 0.15, 20);
            assert!((coarse - full).abs() < 0.1, "{coarse} against {full}");
        }
        assert!(contrast(&plain, &segs, &bbox, 0.15, 20) < 1e-12);
    }

    #[test]
    fn a_concave_contour_leaves_its_notch_to_the_surround() {
        // An L of red on blue: the notch at the L's corner is blue, outside the contour.
        let c = [
            [40.0, 40.0],
            [80.0, 40.0],
            [80.0, 60.0],
            [60.0, 60.0],
            [60.0, 80.0],
            [40.0, 80.0],
        ];
        let segs: Vec<Segment> = (0..6).map(|i| Segment::new(c[i], c[(i + 1) % 6])).collect();
        let mut img = RgbImage::from_pixel(120, 120, image::Rgb([30, 60, 200]));
        for y in 40..80 {
            for x in 40..80 {
                if x < 60 || y < 60 {
                    img.put_pixel(x, y, image::Rgb([220, 40, 20]));
                }
            }
        }
        // Its convex hull would hold the notch, a quarter of blue inside: about 0.6.
        let chi = contrast(&img, &segs, &[40.0, 40.0, 80.0, 80.0], 0.15, 0);
        assert!(chi > 0.95, "{chi}");
    }

    #[test]
    fn the_fill_takes_the_cells_whose_centres_are_inside() {
        // A square from 1.5 to 4.5: the centres 2, 3 and 4 of each row and column.
        let sq = [[1.5, 1.5], [4.5, 1.5], [4.5, 4.5], [1.5, 4.5]];
        let g = fill_even_odd(&sq, 8, 8);
        let set: Vec<(u32, u32)> = g
            .enumerate_pixels()
            .filter(|(_, _, v)| v[0] > 0)
            .map(|(x, y, _)| (x, y))
            .collect();
        let want: Vec<(u32, u32)> = (2..5).flat_map(|y| (2..5).map(move |x| (x, y))).collect();
        assert_eq!(set, want);
        // A bow tie crossing itself: even-odd, each triangle once, nothing counted twice.
        let tie = [[0.0, 0.0], [6.0, 6.0], [6.0, 0.0], [0.0, 6.0]];
        let g = fill_even_odd(&tie, 7, 7);
        assert_eq!(g.get_pixel(3, 1)[0], 0, "above the crossing");
        assert_eq!(g.get_pixel(1, 3)[0], 255, "left triangle");
        assert_eq!(g.get_pixel(5, 3)[0], 255, "right triangle");
        // Partly off the grid: clipped, no panic.
        let off = [[-5.0, -5.0], [20.0, -5.0], [-5.0, 2.5]];
        assert!(fill_even_odd(&off, 4, 4).pixels().any(|v| v[0] > 0));
    }

    #[test]
    fn a_degenerate_contour_has_no_contrast() {
        let img = RgbImage::from_pixel(50, 50, image::Rgb([10, 10, 10]));
        let one = [Segment::new([5.0, 5.0], [30.0, 30.0])];
        assert_eq!(contrast(&img, &one, &[5.0, 5.0, 30.0, 30.0], 0.15, 0), 0.0);
        assert_eq!(contrast(&img, &[], &[0.0; 4], 0.15, 0), 0.0);
        // Wholly off the image.
        let off: Vec<Segment> = square()
            .iter()
            .map(|s| Segment::new([s.a[0] + 500.0, s.a[1]], [s.b[0] + 500.0, s.b[1]]))
            .collect();
        assert_eq!(
            contrast(&img, &off, &[540.0, 40.0, 580.0, 80.0], 0.15, 0),
            0.0
        );
    }

    #[test]
    fn the_colour_model_separates_across_the_region_boundary_only() {
        // A red square [40, 80]^2 on blue; a shadow edge's both sides are blue.
        let mut img = RgbImage::from_pixel(120, 120, image::Rgb([30, 60, 200]));
        for y in 40..80 {
            for x in 40..80 {
                img.put_pixel(x, y, image::Rgb([220, 40, 20]));
            }
        }
        let outline = [[40.0, 40.0], [80.0, 40.0], [80.0, 80.0], [40.0, 80.0]];
        let m = ColourModel::of(&img, &outline, 15.0, 0).expect("both regions have pixels");
        assert!(m.at([60.0, 60.0]) > 3.0, "inside: {}", m.at([60.0, 60.0]));
        assert!(
            m.at([100.0, 60.0]) < -3.0,
            "outside: {}",
            m.at([100.0, 60.0])
        );
        let right = [1.0, 0.0];
        // On the square's right side, either way round the normal.
        assert_eq!(m.separation([80.0, 60.0], right, 2.0, 3.0), 1.0);
        assert_eq!(m.separation([80.0, 60.0], [-1.0, 0.0], 2.0, 3.0), 1.0);
        // A parallel edge 8 px outside it, and one 8 px inside: one colour on both sides.
        assert!(m.separation([88.0, 60.0], right, 2.0, 3.0) < 1e-9);
        assert!(m.separation([72.0, 60.0], right, 2.0, 3.0) < 1e-9);
        // Unsaturated (a large `full`): 3 px inside the side, one of the two samples on the
        // outer side crosses it, and the separation is half that on the side.
        let on = m.separation([80.0, 60.0], right, 2.0, 20.0);
        let half = m.separation([77.0, 60.0], right, 2.0, 20.0);
        assert!(on > 0.5 && on < 1.0, "{on}");
        assert!((half - on / 2.0).abs() < 1e-9, "{half} against {on}");
        // Along a segment: all of it on the side, or half of it (the rest 8 px inside).
        let along = |a: [f64; 2], b: [f64; 2]| m.mean_separation(&Segment::new(a, b), 2.0, 3.0);
        assert_eq!(along([80.0, 45.0], [80.0, 75.0]), 1.0);
        let bent = along([80.0, 45.0], [80.0, 60.0]) + along([72.0, 60.0], [72.0, 75.0]);
        assert!((bent / 2.0 - 0.5).abs() < 1e-9, "{bent}");
        assert_eq!(
            along([80.0, 45.0], [80.0, 45.0]),
            0.0,
            "a point separates nothing"
        );
        // Reading off the image clamps to its border, without panicking.
        assert!(m.separation([0.0, 0.0], right, 5.0, 3.0) < 1e-9);
        // No pixels around the region: no model.
        let whole = [[0.0, 0.0], [120.0, 0.0], [120.0, 120.0], [0.0, 120.0]];
        assert!(ColourModel::of(&img, &whole, 15.0, 0).is_none());
    }

    #[test]
    fn chi2_is_zero_for_equal_and_one_for_disjoint_histograms() {
        assert_eq!(chi2(&[0.5, 0.5, 0.0], &[0.5, 0.5, 0.0]), 0.0);
        assert!((chi2(&[1.0, 0.0], &[0.0, 1.0]) - 1.0).abs() < 1e-12);
    }
}
