//! Canny's stages (Sect. 1's edge image of a photograph): the median filter before it,
//! Gaussian smoothing, Sobel gradients, non-maximum suppression and the thresholds derived
//! from the image.

use image::GrayImage;

use crate::params::EdgeParams;

/// `imageproc::filter::gaussian_blur_f32` of an 8-bit image, bit for bit, row by row.
///
/// The same kernel (radius `⌈2σ⌉`, normalised), the same `f32` products summed tap by tap in
/// the same order, the same truncating clamp to `u8` after each pass, borders replicated. Only
/// the loops differ: each pass runs along whole rows (the horizontal one over a row padded at
/// both ends), which the compiler vectorises; imageproc's generic loops go pixel by pixel.
pub(super) fn gaussian_blur(img: &GrayImage, sigma: f32) -> GrayImage {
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

/// `imageproc::filter::median_filter(img, r, r)` of an 8-bit image, bit for bit: the median
/// of the `(2r + 1)²` window (the smallest level `v` with at least half the window at or below
/// it), borders replicated.
///
/// Huang's running histogram, as imageproc's, but the median is carried from pixel to pixel
/// with the count of window pixels below it, so each step moves it by the few levels the
/// window's change asks rather than scanning the 256 levels again. Row by row: each row's
/// histogram is built at its first pixel, then slid right one column at a time.
pub(super) fn median_filter(img: &GrayImage, r: u32) -> GrayImage {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let (r, src) = (r as usize, img.as_raw());
    let n = ((2 * r + 1) * (2 * r + 1)) as u32;
    let clamp = |v: isize, len: usize| v.clamp(0, len as isize - 1) as usize;
    let mut out = vec![0u8; w * h];
    let mut hist = [0u32; 256];
    for y in 0..h {
        let rows: Vec<&[u8]> = (0..=2 * r)
            .map(|i| row(src, w, clamp(y as isize + i as isize - r as isize, h)))
            .collect();
        hist.fill(0);
        for line in &rows {
            for dx in 0..=2 * r {
                hist[line[clamp(dx as isize - r as isize, w)] as usize] += 1;
            }
        }
        // The median `m` and the count of window pixels below it.
        let (mut m, mut below) = (0usize, 0u32);
        while 2 * (below + hist[m]) < n {
            below += hist[m];
            m += 1;
        }
        out[y * w] = m as u8;
        for x in 1..w {
            let (gone, come) = (
                clamp(x as isize - r as isize - 1, w),
                clamp((x + r) as isize, w),
            );
            for line in &rows {
                let (a, b) = (line[gone] as usize, line[come] as usize);
                hist[a] -= 1;
                hist[b] += 1;
                below = below + u32::from(b < m) - u32::from(a < m);
            }
            // Down while at least half the window lies below `m`, up while less than half
            // lies at or below it.
            while 2 * below >= n {
                m -= 1;
                below -= hist[m];
            }
            while 2 * (below + hist[m]) < n {
                below += hist[m];
                m += 1;
            }
            out[y * w + x] = m as u8;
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
pub(super) fn sobel(src: &[u8], w: usize, h: usize) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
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
///
/// Without a branch on a pixel's direction or verdict: all eight neighbours are read and the
/// direction's pair selected, since on texture both change from pixel to pixel and the
/// mispredicted branches had cost about half of Canny's time.
pub(super) fn non_maximum_suppression(
    gx: &[f32],
    gy: &[f32],
    mag: &[f32],
    w: usize,
    h: usize,
) -> (Vec<f32>, Vec<f32>) {
    // tan(22.5 degrees)
    const T: f32 = 0.414_213_57;
    let mut out = vec![0f32; w * h];
    if w < 3 || h < 3 {
        return (out, Vec::new());
    }
    for y in 1..h - 1 {
        let (up, mid, down) = (row(mag, w, y - 1), row(mag, w, y), row(mag, w, y + 1));
        let (rx, ry) = (row(gx, w, y), row(gy, w, y));
        let o = &mut out[y * w..(y + 1) * w];
        for x in 1..w - 1 {
            let m = mid[x];
            // Flat regions (`m = 0`, never kept) are skipped: a branch the predictor gets
            // right both in flat regions and in texture, where `m` is seldom 0.
            if m <= 0.0 {
                continue;
            }
            let (dx, dy) = (rx[x], ry[x]);
            let (ax, ay) = (dx.abs(), dy.abs());
            // At most one of the two holds when `m > 0` (both would need ax = ay = 0).
            let horizontal = ay <= T * ax;
            let vertical = ax <= T * ay;
            let diagonal = if (dx > 0.0) == (dy > 0.0) {
                (up[x - 1], down[x + 1])
            } else {
                (up[x + 1], down[x - 1])
            };
            let across = if vertical { (up[x], down[x]) } else { diagonal };
            let (before, after) = if horizontal {
                (mid[x - 1], mid[x + 1])
            } else {
                across
            };
            // `&`, not `&&`: both comparisons, no branch between them.
            o[x] = if (m > before) & (m >= after) { m } else { 0.0 };
        }
    }
    // The kept magnitudes, gathered without a branch per pixel: each is written at the next
    // slot, which advances only past a kept one (writes after the last kept one go to the
    // spare slot).
    let kept = out.iter().filter(|&&v| v > 0.0).count();
    let mut maxima = vec![0f32; kept + 1];
    let mut n = 0;
    for &v in &out {
        maxima[n] = v;
        n += (v > 0.0) as usize;
    }
    maxima.truncate(kept);
    (out, maxima)
}

/// Canny thresholds (gradient-magnitude units): given, or from the image's statistics (the
/// magnitudes `m` non-maximum suppression kept).
pub(super) fn canny_thresholds(mut m: Vec<f32>, p: &EdgeParams) -> (f32, f32) {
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

    /// A `w` x `h` image of noise, and one of its values in blocks of `block` pixels cut to
    /// the bits of `mask` (few levels: ties, plateaus, sums at a clamp's ends).
    fn noise_and_blocks(
        rng: &mut rand_chacha::ChaCha8Rng,
        (w, h): (usize, usize),
        block: usize,
        mask: u8,
    ) -> [Vec<u8>; 2] {
        use rand::Rng;
        let noise: Vec<u8> = (0..w * h).map(|_| rng.random()).collect();
        let blocky = (0..w * h).map(|i| noise[i / block] & mask).collect();
        [noise, blocky]
    }

    #[test]
    fn sobel_and_suppression_equal_the_per_pixel_reference() {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for (w, h) in [(1, 1), (1, 5), (5, 1), (2, 2), (3, 3), (17, 9), (64, 48)] {
            // Noise, and blocks of it, so that ties and plateaus occur too.
            for src in noise_and_blocks(&mut rng, (w, h), 7, 0xc0) {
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
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        // Images narrower and shorter than the kernel too (both of imageproc's code paths).
        for (w, h) in [(1, 1), (1, 7), (7, 1), (3, 4), (9, 9), (40, 23), (97, 64)] {
            // Blocks of white and black (0x80 spread to 0xc0): sums at the clamp's ends.
            let [noise, mut blocky] = noise_and_blocks(&mut rng, (w, h), 5, 0x80);
            blocky.iter_mut().for_each(|v| *v |= *v >> 1);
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
    fn the_median_is_imageprocs_bit_for_bit() {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        // Images narrower and shorter than the window too, where the replicated borders
        // fill most of it.
        for (w, h) in [(1, 1), (1, 9), (9, 1), (2, 3), (8, 8), (31, 17), (80, 61)] {
            // Few levels in blocks: many ties at the median.
            for raw in noise_and_blocks(&mut rng, (w, h), 6, 0xe0) {
                let img = GrayImage::from_raw(w as u32, h as u32, raw).unwrap();
                for r in 0..=5 {
                    assert_eq!(
                        median_filter(&img, r),
                        imageproc::filter::median_filter(&img, r, r),
                        "{w}x{h}, radius {r}"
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
}
