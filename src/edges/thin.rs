//! Thinning of a binary image to one-pixel-wide lines (Zhang & Suen, "A fast parallel
//! algorithm for thinning digital patterns", CACM 1984): the given edge maps after their
//! hysteresis (Sect. 1), and ETHZ's ground-truth outlines, drawn a few pixels thick (mugs about
//! 8 px), before boundary precision / recall are measured.
//!
//! Written here rather than taken from a crate: `skeletonize` pins `image` 0.24 and `imgthin`
//! works on `Vec<Vec<bool>>`; the method is a table and a loop.

use image::{GrayImage, Luma};

/// Thins the non-zero pixels of `img` in place (they become 255, the rest 0).
///
/// Zhang–Suen: two alternating sub-iterations, repeated until neither removes a pixel, each
/// deleting in parallel the pixels P1 with 2 <= B(P1) <= 6 foreground neighbours, exactly one
/// 0 -> 1 transition A(P1) around P2..P9, and P2·P4·P6 = P4·P6·P8 = 0 (first, the south-east
/// boundary) or P2·P4·P8 = P2·P6·P8 = 0 (second, the north-west one). Pixels outside the image
/// count as background.
///
/// Only the pixels of the current boundary are tested: a pixel whose four 4-neighbours are
/// all foreground fails both sub-iterations' third condition, so it can go only once one of
/// them has gone, and it joins the candidates then, between sub-iterations as the parallel
/// rule has it.
pub fn thin(img: &mut GrayImage) {
    let (w, h) = (img.width() as usize, img.height() as usize);
    // Padded copy: one pixel of background on every side, 0/1 values.
    let pw = w + 2;
    let mut px = vec![0u8; pw * (h + 2)];
    for y in 0..h {
        for x in 0..w {
            px[(y + 1) * pw + x + 1] = (img.as_raw()[y * w + x] > 0) as u8;
        }
    }
    let touches_background =
        |px: &[u8], i: usize| [i - 1, i + 1, i - pw, i + pw].iter().any(|&j| px[j] == 0);
    let mut candidates: Vec<usize> = (0..px.len())
        .filter(|&i| px[i] == 1 && touches_background(&px, i))
        .collect();
    // Whether a pixel is or was a candidate (a removed one is background, never listed again).
    let mut listed = vec![false; px.len()];
    for &i in &candidates {
        listed[i] = true;
    }
    let mut remove = Vec::new();
    loop {
        let mut changed = false;
        for step in 0..2 {
            remove.clear();
            remove.extend(
                candidates
                    .iter()
                    .copied()
                    .filter(|&i| removable(&px, i, pw, step)),
            );
            for &i in &remove {
                px[i] = 0;
            }
            changed |= !remove.is_empty();
            candidates.retain(|&i| px[i] == 1);
            // The pixels the removal exposed.
            for &i in &remove {
                for j in [i - 1, i + 1, i - pw, i + pw] {
                    if px[j] == 1 && !listed[j] {
                        listed[j] = true;
                        candidates.push(j);
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    for y in 0..h {
        for x in 0..w {
            img.put_pixel(x as u32, y as u32, Luma([px[(y + 1) * pw + x + 1] * 255]));
        }
    }
}

/// The pixels [`thin`] keeps of the non-zero pixels of `mask`, row by row.
pub fn pixels(mask: &GrayImage) -> Vec<[u32; 2]> {
    let mut thinned = mask.clone();
    thin(&mut thinned);
    thinned
        .enumerate_pixels()
        .filter(|(_, _, v)| v[0] != 0)
        .map(|(x, y, _)| [x, y])
        .collect()
}

/// The Zhang-Suen deletion test of pixel `i` in sub-iteration `step` (0 or 1): a lookup of
/// its 8-neighbourhood in [`REMOVABLE`].
fn removable(px: &[u8], i: usize, pw: usize, step: usize) -> bool {
    // P2..P9 clockwise from north, P2 in bit 0.
    let code = px[i - pw]
        | px[i - pw + 1] << 1
        | px[i + 1] << 2
        | px[i + pw + 1] << 3
        | px[i + pw] << 4
        | px[i + pw - 1] << 5
        | px[i - 1] << 6
        | px[i - pw - 1] << 7;
    REMOVABLE[step][code as usize]
}

/// [`rule`] for every 8-neighbourhood and both sub-iterations, made at compile time.
const REMOVABLE: [[bool; 256]; 2] = {
    let mut t = [[false; 256]; 2];
    let mut code = 0;
    while code < 256 {
        t[0][code] = rule(code as u8, 0);
        t[1][code] = rule(code as u8, 1);
        code += 1;
    }
    t
};

/// The Zhang-Suen deletion rule for neighbours P2..P9 (clockwise from north, P2 in bit 0):
/// 2 to 6 foreground neighbours, exactly one 0 -> 1 transition around them, and for step 0
/// P2·P4·P6 = 0 and P4·P6·P8 = 0 (step 1: P2·P4·P8 = 0 and P2·P6·P8 = 0).
const fn rule(code: u8, step: usize) -> bool {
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
    use rand::{Rng, SeedableRng};

    /// Zhang and Suen's rule on the neighbours P2..P9 of pixel `(x, y)` of `on` (outside the
    /// image: background).
    fn rule_as_stated(on: &[Vec<bool>], x: usize, y: usize, step: usize) -> bool {
        let at = |dx: i64, dy: i64| {
            let (xx, yy) = (x as i64 + dx, y as i64 + dy);
            yy >= 0
                && xx >= 0
                && (yy as usize) < on.len()
                && (xx as usize) < on[0].len()
                && on[yy as usize][xx as usize]
        };
        let n = [
            at(0, -1),
            at(1, -1),
            at(1, 0),
            at(1, 1),
            at(0, 1),
            at(-1, 1),
            at(-1, 0),
            at(-1, -1),
        ];
        let b = n.iter().filter(|&&v| v).count();
        let a = (0..8).filter(|&k| !n[k] && n[(k + 1) % 8]).count();
        let [p2, _, p4, _, p6, _, p8, _] = n.map(u8::from);
        let third = if step == 0 {
            p2 * p4 * p6 == 0 && p4 * p6 * p8 == 0
        } else {
            p2 * p4 * p8 == 0 && p2 * p6 * p8 == 0
        };
        (2..=6).contains(&b) && a == 1 && third
    }

    /// The method as the paper states it: every pixel tested in every sub-iteration.
    fn reference(mask: &GrayImage) -> Vec<[u32; 2]> {
        let (w, h) = (mask.width() as usize, mask.height() as usize);
        let mut on: Vec<Vec<bool>> = (0..h)
            .map(|y| {
                (0..w)
                    .map(|x| mask.get_pixel(x as u32, y as u32)[0] != 0)
                    .collect()
            })
            .collect();
        loop {
            let mut changed = false;
            for step in 0..2 {
                let gone: Vec<(usize, usize)> = (0..h)
                    .flat_map(|y| (0..w).map(move |x| (x, y)))
                    .filter(|&(x, y)| on[y][x] && rule_as_stated(&on, x, y, step))
                    .collect();
                for &(x, y) in &gone {
                    on[y][x] = false;
                }
                changed |= !gone.is_empty();
            }
            if !changed {
                break;
            }
        }
        (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| on[y][x])
            .map(|(x, y)| [x as u32, y as u32])
            .collect()
    }

    /// The candidate lists change which pixels are looked at, not the result: random images
    /// of every density, thick blobs included (where a pixel exposed by the first
    /// sub-iteration can go in the second).
    #[test]
    fn thinning_equals_the_rule_applied_to_every_pixel() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for case in 0..600 {
            let (w, h) = (rng.random_range(1..24u32), rng.random_range(1..24u32));
            let density = rng.random_range(0.2..0.98);
            let mask = GrayImage::from_fn(w, h, |_, _| {
                Luma([if rng.random::<f64>() < density {
                    255
                } else {
                    0
                }])
            });
            assert_eq!(pixels(&mask), reference(&mask), "case {case}, {w}x{h}");
        }
    }

    /// The table lookup is the rule as Zhang and Suen state it, on the neighbours read from
    /// the image, for every 3x3 neighbourhood and both sub-iterations.
    #[test]
    fn the_table_is_the_zhang_suen_rule_on_every_neighbourhood() {
        // Offsets of P2..P9 (clockwise from north) in a 3-wide patch around its centre 4.
        let at = [1usize, 2, 5, 8, 7, 6, 3, 0];
        for code in 0..256usize {
            let mut px = [0u8; 9];
            px[4] = 1;
            for (k, &o) in at.iter().enumerate() {
                px[o] = ((code >> k) & 1) as u8;
            }
            let on: Vec<Vec<bool>> = (0..3)
                .map(|y| (0..3).map(|x| px[y * 3 + x] == 1).collect())
                .collect();
            for step in 0..2 {
                assert_eq!(
                    removable(&px, 4, 3, step),
                    rule_as_stated(&on, 1, 1, step),
                    "{code:08b} {step}"
                );
            }
        }
    }

    fn ring(size: u32, thickness: u32) -> GrayImage {
        GrayImage::from_fn(size, size, |x, y| {
            let d = x.min(y).min(size - 1 - x).min(size - 1 - y);
            Luma([u8::from((2..2 + thickness).contains(&d))])
        })
    }

    #[test]
    fn thick_ring_becomes_one_pixel_closed_line() {
        let kept = pixels(&ring(40, 6));
        // Every remaining pixel lies in the middle of the ring band (distance 2..8 from the
        // border, middle at about 4.5), and the line is thin: about one pixel per perimeter
        // step, far fewer than the 6-pixel-thick band.
        let band = ring(40, 6).pixels().filter(|p| p[0] != 0).count();
        assert!(kept.len() < band / 4, "{} of {band}", kept.len());
        assert!(kept.len() >= 4 * 28, "{}", kept.len());
        for [x, y] in &kept {
            let d = (*x).min(*y).min(39 - x).min(39 - y);
            assert!((3..=6).contains(&d), "pixel {x},{y} at depth {d}");
        }
    }

    #[test]
    fn one_pixel_line_is_kept() {
        let img = GrayImage::from_fn(20, 5, |x, y| Luma([u8::from(y == 2 && x >= 3)]));
        let kept = pixels(&img);
        // Zhang–Suen may shorten a line's ends by a pixel, never more.
        assert!(kept.len() >= 15, "{}", kept.len());
        assert!(kept.iter().all(|p| p[1] == 2));
    }
}
