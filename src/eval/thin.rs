//! Thinning of a binary image to one-pixel-wide lines (Zhang & Suen, "A fast parallel
//! algorithm for thinning digital patterns", CACM 1984).
//!
//! The ETHZ ground-truth outlines are drawn a few pixels thick (mugs about 8 px); boundary
//! precision/recall needs them one pixel wide. Written here rather than taken from a crate:
//! `skeletonize` pins `image` 0.24 and `imgthin` works on `Vec<Vec<bool>>`; the method is
//! twenty lines.

use image::GrayImage;

/// Thins the non-zero pixels of `mask` and returns the remaining pixels, row by row.
///
/// Zhang–Suen: two sub-iterations, repeated until nothing changes, each deleting (in
/// parallel) the pixels P1 with 2 <= B(P1) <= 6 neighbours, exactly one 0->1 transition
/// A(P1) == 1 around P2..P9, and (first pass) P2·P4·P6 = P4·P6·P8 = 0 (south-east boundary),
/// (second pass) P2·P4·P8 = P2·P6·P8 = 0 (north-west boundary). Pixels outside the image
/// count as background.
pub fn thin(mask: &GrayImage) -> Vec<[u32; 2]> {
    let (w, h) = (mask.width() as usize, mask.height() as usize);
    // One pixel of background border so that neighbours always exist.
    let (pw, ph) = (w + 2, h + 2);
    let mut on = vec![false; pw * ph];
    for (x, y, p) in mask.enumerate_pixels() {
        on[(y as usize + 1) * pw + x as usize + 1] = p[0] != 0;
    }
    // Candidates are kept in a list so that each pass only visits foreground pixels.
    let mut alive: Vec<usize> = (0..on.len()).filter(|&i| on[i]).collect();
    let mut delete = Vec::new();
    loop {
        let mut changed = false;
        for pass in 0..2 {
            delete.clear();
            for &i in &alive {
                if on[i] && deletable(&on, i, pw, pass) {
                    delete.push(i);
                }
            }
            for &i in &delete {
                on[i] = false;
            }
            changed |= !delete.is_empty();
            alive.retain(|&i| on[i]);
        }
        if !changed {
            break;
        }
    }
    alive
        .into_iter()
        .map(|i| [(i % pw - 1) as u32, (i / pw - 1) as u32])
        .collect()
}

/// The Zhang–Suen deletion test of pixel `i` in sub-iteration `pass` (0 or 1).
fn deletable(on: &[bool], i: usize, pw: usize, pass: usize) -> bool {
    // P2..P9: north, north-east, east, south-east, south, south-west, west, north-west.
    let n = [
        on[i - pw],
        on[i - pw + 1],
        on[i + 1],
        on[i + pw + 1],
        on[i + pw],
        on[i + pw - 1],
        on[i - 1],
        on[i - pw - 1],
    ];
    let b = n.iter().filter(|&&v| v).count();
    if !(2..=6).contains(&b) {
        return false;
    }
    let a = (0..8).filter(|&k| !n[k] && n[(k + 1) % 8]).count();
    if a != 1 {
        return false;
    }
    let [p2, _, p4, _, p6, _, p8, _] = n;
    // P2·P4·P6 = P4·P6·P8 = 0, i.e. not (P4 and P6 and (P2 or P8)); mirrored in pass 2.
    if pass == 0 {
        !(p4 && p6 && (p2 || p8))
    } else {
        !(p2 && p8 && (p4 || p6))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(size: u32, thickness: u32) -> GrayImage {
        GrayImage::from_fn(size, size, |x, y| {
            let d = x.min(y).min(size - 1 - x).min(size - 1 - y);
            image::Luma([u8::from((2..2 + thickness).contains(&d))])
        })
    }

    #[test]
    fn thick_ring_becomes_one_pixel_closed_line() {
        let pixels = thin(&ring(40, 6));
        // Every remaining pixel lies in the middle of the ring band (distance 2..8 from the
        // border, middle at about 4.5), and the line is thin: about one pixel per perimeter
        // step, far fewer than the 6-pixel-thick band.
        let band = ring(40, 6).pixels().filter(|p| p[0] != 0).count();
        assert!(pixels.len() < band / 4, "{} of {band}", pixels.len());
        assert!(pixels.len() >= 4 * 28, "{}", pixels.len());
        for [x, y] in &pixels {
            let d = (*x).min(*y).min(39 - x).min(39 - y);
            assert!((3..=6).contains(&d), "pixel {x},{y} at depth {d}");
        }
    }

    #[test]
    fn one_pixel_line_is_kept() {
        let img = GrayImage::from_fn(20, 5, |x, y| image::Luma([u8::from(y == 2 && x >= 3)]));
        let pixels = thin(&img);
        // Zhang–Suen may shorten a line's ends by a pixel, never more.
        assert!(pixels.len() >= 15, "{}", pixels.len());
        assert!(pixels.iter().all(|p| p[1] == 2));
    }
}
