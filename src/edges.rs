//! The gray-level edge image of Sect. 1: Canny edges of a photograph, or a given edge-strength
//! map (the Berkeley boundary maps shipped with ETHZ, `*_edges.tif`) thresholded and thinned.
//!
//! Both paths end in the same [`EdgeMap`]: a one-pixel-thin binary edge image plus a strength
//! in `0..1` per pixel, which is all the line fitting of [`crate::segments`] reads.

use std::path::Path;

use image::{GrayImage, Luma};

use crate::error::{Error, Result};
use crate::params::EdgeParams;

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

fn check_size(img: &GrayImage, what: &str) -> Result<()> {
    if img.width() == 0 || img.height() == 0 {
        return Err(Error::image(
            what,
            format!("{}x{} has no pixels", img.width(), img.height()),
        ));
    }
    Ok(())
}

/// Sect. 1: Canny edges of a gray image.
///
/// A median filter first (`median_radius`, imageproc's), which leaves out texture finer
/// than its window; then Gaussian smoothing (`blur_sigma`, imageproc's kernel), Sobel
/// gradients, non-maximum suppression along the quantised gradient direction, hysteresis
/// with 8-connectivity.
/// Thresholds are `canny_low`/`canny_high` when given, else derived from the image: the high
/// threshold is the `canny_high_quantile` of the gradient magnitudes of the pixels that survive
/// non-maximum suppression (never below `canny_min_high`), the low one `canny_low_ratio` of it.
///
/// Departs from `imageproc::edges::canny` (whose sigma is fixed at 1.4 and which returns no
/// gradient) because the segments need the strength and the thresholds need the gradient.
pub fn from_image(img: &GrayImage, p: &EdgeParams) -> Result<EdgeMap> {
    check_size(img, "input")?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let median;
    let img = if p.median_radius > 0 {
        median = imageproc::filter::median_filter(img, p.median_radius, p.median_radius);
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
    let (nms, maxima) = non_maximum_suppression(&gx, &gy, &mag, w, h);
    let (low, high) = canny_thresholds(maxima, p);
    let binary = hysteresis(&nms, w, h, low, high);
    let strength = mag.iter().map(|m| (m / SOBEL_FULL_STEP).min(1.0)).collect();
    Ok(EdgeMap { binary, strength })
}

/// Sect. 1 with a given edge-strength map (e.g. the Berkeley `*_edges.tif` of ETHZ): values
/// are strengths `0..255`. Pixels at or above `edge_map_threshold * 255` seed edges, which grow
/// through 8-connected pixels at or above `edge_map_low_ratio` of that (hysteresis); the result
/// is thinned to one pixel (Zhang-Suen).
pub fn from_edge_map(map: &GrayImage, p: &EdgeParams) -> Result<EdgeMap> {
    check_size(map, "edge map")?;
    let (w, h) = (map.width() as usize, map.height() as usize);
    let strength: Vec<f32> = map.as_raw().iter().map(|&v| v as f32 / 255.0).collect();
    let high = p.edge_map_threshold;
    let low = high * p.edge_map_low_ratio;
    let mut binary = hysteresis(&strength, w, h, low, high);
    zhang_suen_thin(&mut binary);
    Ok(EdgeMap { binary, strength })
}

/// `imageproc::filter::gaussian_blur_f32` of an 8-bit image, bit for bit, row by row.
///
/// The same kernel (radius `⌈2σ⌉`, normalised), the same `f32` products summed tap by tap in
/// the same order, the same truncating clamp to `u8` after each pass, borders replicated. Only
/// the loops differ: each pass runs along whole rows (the horizontal one over a row padded at
/// both ends), which the compiler vectorises; imageproc's generic loops go pixel by pixel.
fn gaussian_blur(img: &GrayImage, sigma: f32) -> GrayImage {
    let radius = (2.0 * sigma).ceil() as usize;
    // imageproc's `gaussian_pdf` and `gaussian_kernel_f32`, as written there.
    let pdf = |x: f32| {
        (sigma * (2.0 * std::f32::consts::PI).sqrt()).recip()
            * (-x.powi(2) / (2.0 * sigma.powi(2))).exp()
    };
    let mut kernel = vec![0f32; 2 * radius + 1];
    for i in 0..=radius {
        kernel[radius + i] = pdf(i as f32);
        kernel[radius - i] = pdf(i as f32);
    }
    let sum: f32 = kernel.iter().sum();
    kernel.iter_mut().for_each(|k| *k /= sum);
    // imageproc's `Clamp<f32> for u8`.
    let clamp = |x: f32| {
        if x < 255.0 {
            if x > 0.0 { x as u8 } else { 0 }
        } else {
            255
        }
    };
    let (w, h) = (img.width() as usize, img.height() as usize);
    let src = img.as_raw();
    let mut acc = vec![0f32; w];
    // Horizontal: each row padded by `radius` replicated pixels at either end.
    let mut across = vec![0u8; w * h];
    let mut padded = vec![0f32; w + 2 * radius];
    for y in 0..h {
        let line = row(src, w, y);
        for (j, v) in padded.iter_mut().enumerate() {
            *v = line[j.saturating_sub(radius).min(w - 1)] as f32;
        }
        acc.fill(0.0);
        for (i, &k) in kernel.iter().enumerate() {
            for (a, &v) in acc.iter_mut().zip(&padded[i..i + w]) {
                *a += v * k;
            }
        }
        for (o, &a) in across[y * w..(y + 1) * w].iter_mut().zip(&acc) {
            *o = clamp(a);
        }
    }
    // Vertical: the rows `y + i − radius`, clamped to the image.
    let mut out = vec![0u8; w * h];
    for y in 0..h {
        acc.fill(0.0);
        for (i, &k) in kernel.iter().enumerate() {
            let r = (y + i).saturating_sub(radius).min(h - 1);
            for (a, &v) in acc.iter_mut().zip(row(&across, w, r)) {
                *a += v as f32 * k;
            }
        }
        for (o, &a) in out[y * w..(y + 1) * w].iter_mut().zip(&acc) {
            *o = clamp(a);
        }
    }
    GrayImage::from_raw(w as u32, h as u32, out).expect("w x h pixels")
}

/// Row `y` of a row-major image `w` pixels wide.
fn row<T>(v: &[T], w: usize, y: usize) -> &[T] {
    &v[y * w..(y + 1) * w]
}

/// Sobel gradients and magnitude of an 8-bit image (borders replicated).
///
/// Row by row, separably: each column's vertical smoothing `up + 2 mid + down` and difference
/// `down − up` once, in integers, then `gx` and `gy` from three of them. The sums are exact in
/// `f32` (at most 4 × 255 a component), and so is the magnitude's square: its `sqrt` is the
/// correctly rounded `hypot` (checked for every pair in the tests).
fn sobel(src: &[u8], w: usize, h: usize) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let mut gx = vec![0f32; w * h];
    let mut gy = vec![0f32; w * h];
    let mut mag = vec![0f32; w * h];
    // Columns -1 and w replicate columns 0 and w − 1.
    let mut smooth = vec![0i32; w + 2];
    let mut diff = vec![0i32; w + 2];
    for y in 0..h {
        let (up, mid, down) = (
            row(src, w, y.saturating_sub(1)),
            row(src, w, y),
            row(src, w, (y + 1).min(h - 1)),
        );
        for ((s, d), ((&u, &m), &dn)) in smooth[1..=w]
            .iter_mut()
            .zip(&mut diff[1..=w])
            .zip(up.iter().zip(mid).zip(down))
        {
            *s = u as i32 + 2 * m as i32 + dn as i32;
            *d = dn as i32 - u as i32;
        }
        (smooth[0], diff[0]) = (smooth[1], diff[1]);
        (smooth[w + 1], diff[w + 1]) = (smooth[w], diff[w]);
        let out = y * w..(y + 1) * w;
        for (((ox, oy), om), (s, d)) in gx[out.clone()]
            .iter_mut()
            .zip(&mut gy[out.clone()])
            .zip(&mut mag[out])
            .zip(smooth.windows(3).zip(diff.windows(3)))
        {
            let dx = (s[2] - s[0]) as f32;
            let dy = (d[0] + 2 * d[1] + d[2]) as f32;
            *ox = dx;
            *oy = dy;
            *om = (dx * dx + dy * dy).sqrt();
        }
    }
    (gx, gy, mag)
}

/// Keeps a pixel's magnitude where it is a maximum across the edge (along the gradient,
/// quantised to 4 directions), 0 elsewhere. Ties: strictly greater than the "before"
/// neighbour, so a plateau two pixels wide keeps one. Also returns the kept magnitudes (all
/// positive), in no particular order, for the thresholds.
fn non_maximum_suppression(
    gx: &[f32],
    gy: &[f32],
    mag: &[f32],
    w: usize,
    h: usize,
) -> (Vec<f32>, Vec<f32>) {
    // tan(22.5 degrees)
    const T: f32 = 0.414_213_57;
    let mut out = vec![0f32; w * h];
    let mut maxima = Vec::new();
    if w < 3 || h < 3 {
        return (out, maxima);
    }
    for y in 1..h - 1 {
        let (up, mid, down) = (row(mag, w, y - 1), row(mag, w, y), row(mag, w, y + 1));
        let (rx, ry) = (row(gx, w, y), row(gy, w, y));
        let o = &mut out[y * w..(y + 1) * w];
        for x in 1..w - 1 {
            let m = mid[x];
            if m <= 0.0 {
                continue;
            }
            let (dx, dy) = (rx[x], ry[x]);
            let (ax, ay) = (dx.abs(), dy.abs());
            let (before, after) = if ay <= T * ax {
                (mid[x - 1], mid[x + 1])
            } else if ax <= T * ay {
                (up[x], down[x])
            } else if (dx > 0.0) == (dy > 0.0) {
                (up[x - 1], down[x + 1])
            } else {
                (up[x + 1], down[x - 1])
            };
            if m > before && m >= after {
                o[x] = m;
                maxima.push(m);
            }
        }
    }
    (out, maxima)
}

/// Canny thresholds (gradient-magnitude units): given, or from the image's statistics (the
/// magnitudes `m` non-maximum suppression kept).
fn canny_thresholds(mut m: Vec<f32>, p: &EdgeParams) -> (f32, f32) {
    let high = p.canny_high.unwrap_or_else(|| {
        let q = if m.is_empty() {
            0.0
        } else {
            let k = ((m.len() - 1) as f32 * p.canny_high_quantile).round() as usize;
            *m.select_nth_unstable_by(k, f32::total_cmp).1
        };
        q.max(p.canny_min_high)
    });
    let low = p.canny_low.unwrap_or(high * p.canny_low_ratio).min(high);
    (low, high)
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

/// Zhang & Suen (1984) thinning of a binary image (non-zero = foreground), in place: two
/// alternating sub-iterations remove boundary pixels that are neither end points nor
/// connecting, until none is removed. Only pixels of the current boundary are revisited.
fn zhang_suen_thin(img: &mut GrayImage) {
    let (w, h) = (img.width() as usize, img.height() as usize);
    // Padded copy: one pixel of background on every side, 0/1 values.
    let pw = w + 2;
    let mut px = vec![0u8; pw * (h + 2)];
    for y in 0..h {
        for x in 0..w {
            px[(y + 1) * pw + x + 1] = (img.as_raw()[y * w + x] > 0) as u8;
        }
    }
    let mut candidates: Vec<usize> = (0..px.len()).filter(|&i| px[i] == 1).collect();
    let mut remove = Vec::new();
    loop {
        let mut changed = false;
        for step in 0..2 {
            remove.clear();
            for &i in &candidates {
                if px[i] == 1 && zhang_suen_removable(&px, i, pw, step) {
                    remove.push(i);
                }
            }
            for &i in &remove {
                px[i] = 0;
            }
            changed |= !remove.is_empty();
        }
        if !changed {
            break;
        }
        // Only pixels touching the background can be removed next.
        candidates
            .retain(|&i| px[i] == 1 && [i - 1, i + 1, i - pw, i + pw].iter().any(|&j| px[j] == 0));
    }
    for y in 0..h {
        for x in 0..w {
            img.put_pixel(x as u32, y as u32, Luma([px[(y + 1) * pw + x + 1] * 255]));
        }
    }
}

/// The Zhang-Suen deletion test of pixel `i` in sub-iteration `step` (0 or 1): a lookup of
/// its 8-neighbourhood in [`ZS_REMOVABLE`].
fn zhang_suen_removable(px: &[u8], i: usize, pw: usize, step: usize) -> bool {
    // P2..P9 clockwise from north, P2 in bit 0.
    let code = px[i - pw]
        | px[i - pw + 1] << 1
        | px[i + 1] << 2
        | px[i + pw + 1] << 3
        | px[i + pw] << 4
        | px[i + pw - 1] << 5
        | px[i - 1] << 6
        | px[i - pw - 1] << 7;
    ZS_REMOVABLE[step][code as usize]
}

/// [`zhang_suen_rule`] for every 8-neighbourhood and both sub-iterations, made at compile
/// time.
const ZS_REMOVABLE: [[bool; 256]; 2] = {
    let mut t = [[false; 256]; 2];
    let mut code = 0;
    while code < 256 {
        t[0][code] = zhang_suen_rule(code as u8, 0);
        t[1][code] = zhang_suen_rule(code as u8, 1);
        code += 1;
    }
    t
};

/// The Zhang-Suen deletion rule for neighbours P2..P9 (clockwise from north, P2 in bit 0):
/// 2 to 6 foreground neighbours, exactly one 0 -> 1 transition around them, and for step 0
/// P2·P4·P6 = 0 and P4·P6·P8 = 0 (step 1: P2·P4·P8 = 0 and P2·P6·P8 = 0).
const fn zhang_suen_rule(code: u8, step: usize) -> bool {
    const fn bit(code: u8, k: u32) -> u8 {
        (code >> (k % 8)) & 1
    }
    let b = code.count_ones();
    if b < 2 || b > 6 {
        return false;
    }
    let mut a = 0;
    let mut k = 0;
    while k < 8 {
        if bit(code, k) == 0 && bit(code, k + 1) == 1 {
            a += 1;
        }
        k += 1;
    }
    if a != 1 {
        return false;
    }
    let (p2, p4, p6, p8) = (bit(code, 0), bit(code, 2), bit(code, 4), bit(code, 6));
    if step == 0 {
        p2 * p4 * p6 == 0 && p4 * p6 * p8 == 0
    } else {
        p2 * p4 * p8 == 0 && p2 * p6 * p8 == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The per-pixel Sobel and non-maximum suppression [`sobel`] and
    /// [`non_maximum_suppression`] replace: clamped neighbours, `f32::hypot`.
    fn reference_sobel_nms(src: &[u8], w: usize, h: usize) -> [Vec<f32>; 4] {
        let (mut gx, mut gy, mut mag) = (vec![0f32; w * h], vec![0f32; w * h], vec![0f32; w * h]);
        for y in 0..h {
            let (ym, y0, yp) = (y.saturating_sub(1) * w, y * w, (y + 1).min(h - 1) * w);
            for x in 0..w {
                let (xm, xp) = (x.saturating_sub(1), (x + 1).min(w - 1));
                let v = |r: usize, c: usize| src[r + c] as f32;
                let dx = (v(ym, xp) + 2.0 * v(y0, xp) + v(yp, xp))
                    - (v(ym, xm) + 2.0 * v(y0, xm) + v(yp, xm));
                let dy = (v(yp, xm) + 2.0 * v(yp, x) + v(yp, xp))
                    - (v(ym, xm) + 2.0 * v(ym, x) + v(ym, xp));
                (gx[y0 + x], gy[y0 + x], mag[y0 + x]) = (dx, dy, dx.hypot(dy));
            }
        }
        let mut out = vec![0f32; w * h];
        for y in 1..h.saturating_sub(1) {
            for x in 1..w.saturating_sub(1) {
                let i = y * w + x;
                let (m, ax, ay) = (mag[i], gx[i].abs(), gy[i].abs());
                let t = 0.414_213_57;
                let (b, a) = if ay <= t * ax {
                    (i - 1, i + 1)
                } else if ax <= t * ay {
                    (i - w, i + w)
                } else if (gx[i] > 0.0) == (gy[i] > 0.0) {
                    (i - w - 1, i + w + 1)
                } else {
                    (i - w + 1, i + w - 1)
                };
                if m > 0.0 && m > mag[b] && m >= mag[a] {
                    out[i] = m;
                }
            }
        }
        [gx, gy, mag, out]
    }

    #[test]
    fn sobel_and_suppression_equal_the_per_pixel_reference() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for (w, h) in [(1, 1), (1, 5), (5, 1), (2, 2), (3, 3), (17, 9), (64, 48)] {
            // Noise, and blocks of it, so that ties and plateaus occur too.
            let noise: Vec<u8> = (0..w * h).map(|_| rng.random()).collect();
            let blocky: Vec<u8> = (0..w * h).map(|i| noise[i / 7] & 0xc0).collect();
            for src in [noise, blocky] {
                let (gx, gy, mag) = sobel(&src, w, h);
                let (nms, mut maxima) = non_maximum_suppression(&gx, &gy, &mag, w, h);
                let mut positive: Vec<f32> = nms.iter().copied().filter(|&v| v > 0.0).collect();
                maxima.sort_by(f32::total_cmp);
                positive.sort_by(f32::total_cmp);
                assert_eq!(maxima, positive, "{w}x{h}");
                assert_eq!(
                    [gx, gy, mag, nms],
                    reference_sobel_nms(&src, w, h),
                    "{w}x{h}"
                );
            }
        }
    }

    #[test]
    fn the_blur_is_imageprocs_gaussian_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        // Images narrower and shorter than the kernel too (both of imageproc's code paths).
        for (w, h) in [(1, 1), (1, 7), (7, 1), (3, 4), (9, 9), (40, 23), (97, 64)] {
            let noise: Vec<u8> = (0..w * h).map(|_| rng.random()).collect();
            // Blocks of white and black: sums at the clamp's ends.
            let blocky: Vec<u8> = (0..w * h)
                .map(|i| noise[i / 5] & 0x80)
                .map(|v| v | (v >> 1))
                .collect();
            for raw in [noise, blocky] {
                let img = GrayImage::from_raw(w as u32, h as u32, raw).unwrap();
                for sigma in [0.3, 0.8, 1.0, 1.4, 2.0, 3.2, 5.5] {
                    assert_eq!(
                        gaussian_blur(&img, sigma),
                        imageproc::filter::gaussian_blur_f32(&img, sigma),
                        "{w}x{h}, sigma {sigma}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_magnitude_square_root_is_hypot_for_every_sobel_gradient() {
        // Sobel components of 8-bit images are integers within ±4 × 255; the sign does not
        // change either.
        for dx in 0..=1020 {
            for dy in dx..=1020 {
                let (x, y) = (dx as f32, dy as f32);
                assert_eq!((x * x + y * y).sqrt(), x.hypot(y), "({dx}, {dy})");
            }
        }
    }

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

    /// The table lookup is the rule as Zhang and Suen state it, on the neighbours read from
    /// the image, for every 3x3 neighbourhood and both sub-iterations.
    #[test]
    fn the_thinning_table_is_the_zhang_suen_rule_on_every_neighbourhood() {
        // Offsets of P2..P9 (clockwise from north) in a 3-wide patch around its centre 4.
        let at = [1usize, 2, 5, 8, 7, 6, 3, 0];
        for code in 0..256usize {
            let mut px = [0u8; 9];
            px[4] = 1;
            for (k, &o) in at.iter().enumerate() {
                px[o] = ((code >> k) & 1) as u8;
            }
            let n: Vec<u8> = at.iter().map(|&o| px[o]).collect();
            let b: u8 = n.iter().sum();
            let a = (0..8).filter(|&k| n[k] == 0 && n[(k + 1) % 8] == 1).count();
            let (p2, p4, p6, p8) = (n[0], n[2], n[4], n[6]);
            let want = [
                (2..=6).contains(&b) && a == 1 && p2 * p4 * p6 == 0 && p4 * p6 * p8 == 0,
                (2..=6).contains(&b) && a == 1 && p2 * p4 * p8 == 0 && p2 * p6 * p8 == 0,
            ];
            for (step, want) in want.into_iter().enumerate() {
                assert_eq!(
                    zhang_suen_removable(&px, 4, 3, step),
                    want,
                    "{code:08b} {step}"
                );
            }
        }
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
