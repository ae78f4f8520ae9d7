//! The gray-level edge image of Sect. 1: Canny edges of a photograph (its gray image, or its
//! colour channels with `edges.colour`), or a given edge-strength map (the Berkeley boundary
//! maps shipped with ETHZ, `*_edges.tif`) thresholded and thinned.
//!
//! Both paths end in the same [`EdgeMap`]: a one-pixel-thin binary edge image plus a strength
//! in `0..1` per pixel, which is all the line fitting of [`crate::segments`] reads.

use std::path::Path;

use image::GrayImage;

use crate::error::{Error, Result};
use crate::params::EdgeParams;

mod canny;
pub mod thin;

use canny::{canny_thresholds, gaussian_blur, median_filter, non_maximum_suppression, sobel};

/// Sobel response of a unit step of 255 gray levels: the strength of a Canny edge is its
/// gradient magnitude divided by this, i.e. roughly its contrast as a fraction of full range.
const SOBEL_FULL_STEP: f32 = 4.0 * 255.0;

/// A one-pixel-thin edge image with a strength per pixel.
///
/// `binary` is 255 on edge pixels and 0 elsewhere; edges are thin in the 8-connected sense (no
/// pixel can be removed without breaking a line). `strength` is row-major (`y * width + x`),
/// `0..1`, and defined for every pixel (also off the edges): for Canny it is the Sobel gradient
/// magnitude over the response of a full-range step, for a given map the map's value over 255.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeMap {
    pub binary: GrayImage,
    pub strength: Vec<f32>,
}

impl EdgeMap {
    /// An edge map of the non-zero pixels of `binary`, each of strength 1 (a drawing's lines,
    /// a test's pixels).
    pub fn unit(binary: GrayImage) -> Self {
        let strength = vec![1.0; binary.as_raw().len()];
        EdgeMap { binary, strength }
    }

    /// A `w` x `h` edge map of strength 1 at `pixels` (for tests).
    #[cfg(test)]
    pub(crate) fn of_pixels(w: u32, h: u32, pixels: &[(u32, u32)]) -> Self {
        let mut binary = GrayImage::new(w, h);
        for &(x, y) in pixels {
            binary.put_pixel(x, y, image::Luma([255]));
        }
        Self::unit(binary)
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.binary.width()
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.binary.height()
    }

    /// Whether `(x, y)` is an edge pixel.
    pub fn is_edge(&self, x: u32, y: u32) -> bool {
        self.binary.get_pixel(x, y).0[0] > 0
    }

    /// Strength (0..1) at `(x, y)`.
    pub fn strength_at(&self, x: u32, y: u32) -> f32 {
        self.strength[(y * self.width() + x) as usize]
    }

    /// Number of edge pixels.
    pub fn edge_pixels(&self) -> usize {
        self.binary.as_raw().iter().filter(|&&v| v > 0).count()
    }
}

/// Reads any image the `image` crate decodes (PNG, JPEG, TIFF incl. PackBits, big-endian and
/// 1-bit, BMP, PNM) as 8-bit gray: 16-bit samples are scaled to 8 bits, colour becomes luma,
/// alpha is dropped. An unreadable file or an image without pixels is an error naming the file.
pub fn load_gray(path: &Path) -> Result<GrayImage> {
    Ok(load_image(path)?.to_luma8())
}

/// Reads any image the `image` crate decodes, as it is (colour kept): [`load_gray`]'s
/// checks and errors.
pub fn load_image(path: &Path) -> Result<image::DynamicImage> {
    let what = path.display().to_string();
    let reader = image::ImageReader::open(path).map_err(|e| Error::io(path, e))?;
    let reader = reader
        .with_guessed_format()
        .map_err(|e| Error::io(path, e))?;
    let img = reader.decode().map_err(|e| Error::image(&what, e))?;
    if img.width() == 0 || img.height() == 0 {
        return Err(Error::image(
            what,
            format!("{}x{} has no pixels", img.width(), img.height()),
        ));
    }
    Ok(img)
}

fn check_size((w, h): (u32, u32), what: &str) -> Result<()> {
    if w == 0 || h == 0 {
        return Err(Error::image(what, format!("{w}x{h} has no pixels")));
    }
    Ok(())
}

/// Sect. 1: Canny edges of a gray image.
///
/// A median filter first (`median_radius`; imageproc's, by a quicker running median), which
/// leaves out texture finer than its window; then Gaussian smoothing (`blur_sigma`,
/// imageproc's kernel), Sobel gradients, non-maximum suppression along the quantised
/// gradient direction, hysteresis with 8-connectivity.
/// Thresholds are `canny_low`/`canny_high` when given, else derived from the image: the high
/// threshold is the `canny_high_quantile` of the gradient magnitudes of the pixels that survive
/// non-maximum suppression (never below `canny_min_high`), the low one `canny_low_ratio` of it.
///
/// Departs from `imageproc::edges::canny` (whose sigma is fixed at 1.4 and which returns no
/// gradient) because the segments need the strength and the thresholds need the gradient.
pub fn from_image(img: &GrayImage, p: &EdgeParams) -> Result<EdgeMap> {
    check_size(img.dimensions(), "input")?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    Ok(canny_of(smoothed_gradient(img, p), w, h, p))
}

/// [`from_image`] on a colour frame (`edges.colour`): each channel median-filtered,
/// smoothed and differentiated as a gray image is, and each pixel given the gradient of its
/// channel of largest magnitude; then the same suppression, thresholds and hysteresis. A
/// boundary between two regions of one brightness but different hues (a red mug on a green
/// cloth) is an edge here and is not in the gray image.
pub fn from_colour_image(img: &image::RgbImage, p: &EdgeParams) -> Result<EdgeMap> {
    check_size(img.dimensions(), "input")?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    // Each channel as a gray image, through the same filters (imageproc's colour median is
    // the median of each channel too).
    let mut gradients = (0..3).map(|c| {
        let plane = img.as_raw().iter().skip(c).step_by(3).copied().collect();
        let plane = GrayImage::from_raw(img.width(), img.height(), plane).expect("w x h");
        smoothed_gradient(&plane, p)
    });
    let mut best = gradients.next().expect("three channels");
    for g in gradients {
        for (i, &m) in g.mag.iter().enumerate() {
            if m > best.mag[i] {
                (best.gx[i], best.gy[i], best.mag[i]) = (g.gx[i], g.gy[i], m);
            }
        }
    }
    Ok(canny_of(best, w, h, p))
}

/// Sobel gradients (`gx`, `gy`) and their magnitude, row-major.
struct Gradient {
    gx: Vec<f32>,
    gy: Vec<f32>,
    mag: Vec<f32>,
}

/// The gradient of a gray image after Canny's filters: the median (`median_radius`) and the
/// Gaussian (`blur_sigma`).
fn smoothed_gradient(img: &GrayImage, p: &EdgeParams) -> Gradient {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let median;
    let img = if p.median_radius > 0 {
        median = median_filter(img, p.median_radius);
        &median
    } else {
        img
    };
    let blurred;
    let src = if p.blur_sigma > 0.0 {
        blurred = gaussian_blur(img, p.blur_sigma);
        &blurred
    } else {
        img
    };
    let (gx, gy, mag) = sobel(src.as_raw(), w, h);
    Gradient { gx, gy, mag }
}

/// Canny's last stages on a gradient: non-maximum suppression, the thresholds, hysteresis.
fn canny_of(g: Gradient, w: usize, h: usize, p: &EdgeParams) -> EdgeMap {
    let (nms, maxima) = non_maximum_suppression(&g.gx, &g.gy, &g.mag, w, h);
    let (low, high) = canny_thresholds(maxima, p);
    let binary = hysteresis(&nms, w, h, low, high);
    let strength = g
        .mag
        .iter()
        .map(|m| (m / SOBEL_FULL_STEP).min(1.0))
        .collect();
    EdgeMap { binary, strength }
}

/// Sect. 1 with a given edge-strength map (e.g. the Berkeley `*_edges.tif` of ETHZ): values
/// are strengths `0..255`. Pixels at or above `edge_map_threshold * 255` seed edges, which grow
/// through 8-connected pixels at or above `edge_map_low_ratio` of that (hysteresis); the result
/// is thinned to one pixel ([`thin::thin`], Zhang-Suen).
pub fn from_edge_map(map: &GrayImage, p: &EdgeParams) -> Result<EdgeMap> {
    check_size(map.dimensions(), "edge map")?;
    let (w, h) = (map.width() as usize, map.height() as usize);
    let strength: Vec<f32> = map.as_raw().iter().map(|&v| v as f32 / 255.0).collect();
    let high = p.edge_map_threshold;
    let low = high * p.edge_map_low_ratio;
    let mut binary = hysteresis(&strength, w, h, low, high);
    thin::thin(&mut binary);
    Ok(EdgeMap { binary, strength })
}
/// Hysteresis: pixels `>= high` seed edges that grow through 8-connected pixels `>= low`
/// (`low > 0` always, so a zero value is never an edge).
fn hysteresis(values: &[f32], w: usize, h: usize, low: f32, high: f32) -> GrayImage {
    let low = low.max(f32::MIN_POSITIVE);
    let high = high.max(low);
    let mut out = vec![0u8; w * h];
    let mut stack = Vec::new();
    for start in 0..w * h {
        if values[start] < high || out[start] != 0 {
            continue;
        }
        out[start] = 255;
        stack.push(start);
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            for ny in y.saturating_sub(1)..=(y + 1).min(h - 1) {
                for nx in x.saturating_sub(1)..=(x + 1).min(w - 1) {
                    let j = ny * w + nx;
                    if out[j] == 0 && values[j] >= low {
                        out[j] = 255;
                        stack.push(j);
                    }
                }
            }
        }
    }
    GrayImage::from_raw(w as u32, h as u32, out).expect("buffer of w*h")
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Luma;

    fn square(w: u32, h: u32, x0: u32, y0: u32, x1: u32, y1: u32) -> GrayImage {
        GrayImage::from_fn(w, h, |x, y| {
            let inside = (x0..x1).contains(&x) && (y0..y1).contains(&y);
            Luma([if inside { 200 } else { 50 }])
        })
    }

    #[test]
    fn canny_finds_the_square_outline_once() {
        let img = square(60, 50, 15, 10, 45, 40);
        // Canny itself, without the median filter (which rounds the square's corners).
        let p = EdgeParams {
            median_radius: 0,
            ..EdgeParams::default()
        };
        let e = from_image(&img, &p).unwrap();
        // Every edge pixel lies within one pixel of the square's border.
        for (x, y, v) in e.binary.enumerate_pixels() {
            if v.0[0] == 0 {
                continue;
            }
            let (xf, yf) = (x as f64, y as f64);
            let d = [
                (xf - 14.5).abs(),
                (xf - 44.5).abs(),
                (yf - 9.5).abs(),
                (yf - 39.5).abs(),
            ];
            let near = (d[0] <= 1.0 || d[1] <= 1.0) && (9.0..=40.0).contains(&yf)
                || (d[2] <= 1.0 || d[3] <= 1.0) && (14.0..=45.0).contains(&xf);
            assert!(near, "stray edge pixel ({x}, {y})");
        }
        // One pixel per row on the left side (thin), none missing along the side.
        for y in 14..36 {
            let row = (10..20).filter(|&x| e.is_edge(x, y)).count();
            assert_eq!(row, 1, "row {y}");
        }
        let s = e.strength_at(15, 25).max(e.strength_at(14, 25));
        assert!(s > 0.1 && s <= 1.0, "strength {s}");
    }

    #[test]
    fn the_median_filter_leaves_out_fine_texture_and_keeps_the_region_steps() {
        // A bright square on a dark ground, both crossed by a fine texture: lines 2 px wide
        // every 7 px, 60 gray levels brighter (grass, a print's strokes, wood grain).
        let img = GrayImage::from_fn(80, 70, |x, y| {
            let inside = (20..60).contains(&x) && (15..55).contains(&y);
            let stripe = if x % 7 < 2 { 60 } else { 0 };
            Luma([if inside { 180 } else { 40 } + stripe])
        });
        let with = |r: u32| {
            let p = EdgeParams {
                median_radius: r,
                ..EdgeParams::default()
            };
            from_image(&img, &p).unwrap()
        };
        // The square's border, its corners rounded by up to the window's reach.
        let on_border = |x: u32, y: u32| {
            let (xf, yf) = (x as f64, y as f64);
            let near = |v: f64, a: f64, b: f64| v >= a - 2.0 && v <= b + 2.0;
            let d = [
                (xf - 19.5).abs(),
                (xf - 59.5).abs(),
                (yf - 14.5).abs(),
                (yf - 54.5).abs(),
            ];
            (d[0] <= 3.0 || d[1] <= 3.0) && near(yf, 14.5, 54.5)
                || (d[2] <= 3.0 || d[3] <= 3.0) && near(xf, 19.5, 59.5)
        };
        let stray = |e: &EdgeMap| {
            e.binary
                .enumerate_pixels()
                .filter(|(x, y, v)| v.0[0] > 0 && !on_border(*x, *y))
                .count()
        };
        // Without the filter the stripes leave edges everywhere; with a 9x9 window none.
        let (plain, filtered) = (with(0), with(4));
        assert!(stray(&plain) > 200, "{} stray pixels", stray(&plain));
        assert_eq!(stray(&filtered), 0);
        // The square's sides are still found, away from its corners.
        for y in 22..48 {
            assert!(
                (17..23).any(|x| filtered.is_edge(x, y)),
                "left side, row {y}"
            );
            assert!(
                (57..63).any(|x| filtered.is_edge(x, y)),
                "right side, row {y}"
            );
        }
    }

    #[test]
    fn canny_on_the_channels_finds_a_boundary_of_two_colours_of_one_brightness() {
        // A red square on a green ground of the same gray level (the image crate's luma):
        // the gray image has no step, the red and green channels a large one.
        let (red, green) = (image::Rgb([200u8, 100, 100]), image::Rgb([100u8, 130, 100]));
        let rgb = image::RgbImage::from_fn(60, 50, |x, y| {
            let inside = (15..45).contains(&x) && (10..40).contains(&y);
            if inside { red } else { green }
        });
        let gray = image::DynamicImage::ImageRgb8(rgb.clone()).to_luma8();
        assert!(gray.pixels().all(|p| p.0[0] == gray.get_pixel(0, 0).0[0]));
        let p = EdgeParams::default();
        assert_eq!(from_image(&gray, &p).unwrap().edge_pixels(), 0);
        let e = from_colour_image(&rgb, &p).unwrap();
        // The square's sides, away from the corners, and nothing far from them.
        for y in 14..36 {
            assert!((13..17).any(|x| e.is_edge(x, y)), "left side, row {y}");
            assert!((43..47).any(|x| e.is_edge(x, y)), "right side, row {y}");
        }
        let near_border = |x: u32, y: u32| {
            let (x, y) = (x as f64, y as f64);
            let within = |v: f64, a: f64, b: f64| v >= a - 2.0 && v <= b + 2.0;
            ((x - 14.5).abs() <= 2.0 || (x - 44.5).abs() <= 2.0) && within(y, 9.5, 39.5)
                || ((y - 9.5).abs() <= 2.0 || (y - 39.5).abs() <= 2.0) && within(x, 14.5, 44.5)
        };
        for (x, y, v) in e.binary.enumerate_pixels() {
            assert!(v.0[0] == 0 || near_border(x, y), "stray edge at ({x}, {y})");
        }
    }

    #[test]
    fn canny_on_three_equal_channels_is_canny_on_the_gray_image() {
        // A textured square: the median, the blur and the derived thresholds all act.
        let gray = GrayImage::from_fn(80, 70, |x, y| {
            let inside = (20..60).contains(&x) && (15..55).contains(&y);
            Luma([if inside { 180 } else { 40 } + if (x * 7 + y * 3) % 11 < 3 { 50 } else { 0 }])
        });
        let rgb = image::DynamicImage::ImageLuma8(gray.clone()).to_rgb8();
        for median_radius in [0, 4] {
            let p = EdgeParams {
                colour: true,
                median_radius,
                ..EdgeParams::default()
            };
            let e = from_image(&gray, &p).unwrap();
            assert!(e.edge_pixels() > 100);
            assert_eq!(
                from_colour_image(&rgb, &p).unwrap(),
                e,
                "median {median_radius}"
            );
        }
    }

    #[test]
    fn flat_image_has_no_edges() {
        let img = GrayImage::from_pixel(40, 30, Luma([90]));
        let e = from_image(&img, &EdgeParams::default()).unwrap();
        assert_eq!(e.edge_pixels(), 0);
    }

    #[test]
    fn empty_images_are_errors() {
        let err = from_image(&GrayImage::new(0, 5), &EdgeParams::default()).unwrap_err();
        assert!(err.to_string().contains("no pixels"), "{err}");
        let err = from_edge_map(&GrayImage::new(5, 0), &EdgeParams::default()).unwrap_err();
        assert!(err.to_string().contains("edge map"), "{err}");
    }

    #[test]
    fn edge_map_is_thresholded_and_thinned() {
        // A 3-pixel-wide vertical ridge of strength 200 with a weak tail of 40 below it, and an
        // isolated weak blob that must not survive hysteresis.
        let mut map = GrayImage::new(30, 40);
        for y in 5..25 {
            for x in 9..12 {
                map.put_pixel(x, y, Luma([200]));
            }
        }
        for y in 25..32 {
            map.put_pixel(10, y, Luma([25]));
        }
        for y in 5..10 {
            map.put_pixel(22, y, Luma([25]));
        }
        let p = EdgeParams::default();
        let e = from_edge_map(&map, &p).unwrap();
        for y in 7..23 {
            let row: Vec<u32> = (0..30).filter(|&x| e.is_edge(x, y)).collect();
            assert_eq!(row.len(), 1, "row {y}: {row:?}");
            assert!((9..12).contains(&row[0]));
        }
        assert!(e.is_edge(10, 28), "the weak tail joins through hysteresis");
        assert!(
            !(5..10).any(|y| e.is_edge(22, y)),
            "isolated weak pixels dropped"
        );
        assert!((e.strength_at(10, 10) - 200.0 / 255.0).abs() < 1e-6);
    }
}
