//! The clutter of a synthetic scene: random lines, short distractor segments over the objects
//! (between their symmetric sides, the paper's first claim), and filled ellipses and
//! rectangles, drawn anti-aliased into a gray canvas of `f64` levels.

use image::GrayImage;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Draws segment `a`-`b`, `half` pixels wide either side, at gray level `v`, each pixel blended
/// by how much of it the stroke covers.
fn draw_segment(canvas: &mut [f64], w: u32, h: u32, a: [f64; 2], b: [f64; 2], half: f64, v: f64) {
    let xmin = (a[0].min(b[0]) - half - 1.0).floor().max(0.0) as i64;
    let xmax = (a[0].max(b[0]) + half + 1.0).ceil().min(w as f64 - 1.0) as i64;
    let ymin = (a[1].min(b[1]) - half - 1.0).floor().max(0.0) as i64;
    let ymax = (a[1].max(b[1]) + half + 1.0).ceil().min(h as f64 - 1.0) as i64;
    for y in ymin..=ymax {
        for x in xmin..=xmax {
            let d = super::shapes::dist_point_segment([x as f64, y as f64], a, b);
            let cover = (half + 0.5 - d).clamp(0.0, 1.0);
            if cover > 0.0 {
                let i = (y as u32 * w + x as u32) as usize;
                canvas[i] = canvas[i] * (1.0 - cover) + v * cover;
            }
        }
    }
}

/// A gray level for a piece of clutter, away from black and white.
fn random_level(rng: &mut ChaCha8Rng) -> f64 {
    rng.random_range(20.0..235.0)
}

/// A line anywhere, 10 px to a third of the frame long, 1 to 3 px wide.
pub(super) fn draw_random_line(canvas: &mut [f64], w: u32, h: u32, rng: &mut ChaCha8Rng) {
    let a = [
        rng.random_range(0.0..w as f64),
        rng.random_range(0.0..h as f64),
    ];
    let len = rng.random_range(10.0..(w.min(h) as f64 * 0.35).max(12.0));
    let ang: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let b = [a[0] + len * ang.cos(), a[1] + len * ang.sin()];
    let half = rng.random_range(0.5..1.5);
    let v = random_level(rng);
    draw_segment(canvas, w, h, a, b, half, v);
}

/// A short line segment drawn over a random object pixel: clutter between symmetric sides.
pub(super) fn draw_distractor(
    canvas: &mut [f64],
    w: u32,
    h: u32,
    masks: &[GrayImage],
    rng: &mut ChaCha8Rng,
) {
    let inside: Vec<(u32, u32)> = masks
        .iter()
        .flat_map(|m| {
            m.enumerate_pixels()
                .filter(|p| p.2.0[0] > 0)
                .map(|p| (p.0, p.1))
        })
        .collect();
    if inside.is_empty() {
        return draw_random_line(canvas, w, h, rng);
    }
    let (cx, cy) = inside[rng.random_range(0..inside.len())];
    let len = rng.random_range(8.0..25.0);
    let ang: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let (dx, dy) = (0.5 * len * ang.cos(), 0.5 * len * ang.sin());
    let a = [cx as f64 - dx, cy as f64 - dy];
    let b = [cx as f64 + dx, cy as f64 + dy];
    let v = random_level(rng);
    draw_segment(canvas, w, h, a, b, 0.8, v);
}

/// A filled ellipse or rectangle anywhere, 3% to 15% of the frame's smaller side a half-axis.
pub(super) fn draw_clutter_shape(canvas: &mut [f64], w: u32, h: u32, rng: &mut ChaCha8Rng) {
    let c = [
        rng.random_range(0.0..w as f64),
        rng.random_range(0.0..h as f64),
    ];
    let size = w.min(h) as f64;
    let r = [
        rng.random_range(0.03..0.15) * size,
        rng.random_range(0.03..0.15) * size,
    ];
    let ang: f64 = rng.random_range(0.0..std::f64::consts::PI);
    let rect = rng.random_bool(0.5);
    let v = random_level(rng);
    let (s, co) = ang.sin_cos();
    let reach = r[0].max(r[1]) * 1.5;
    let xs = (c[0] - reach).max(0.0) as u32..((c[0] + reach).min(w as f64 - 1.0)).max(0.0) as u32;
    let ys = (c[1] - reach).max(0.0) as u32..((c[1] + reach).min(h as f64 - 1.0)).max(0.0) as u32;
    for y in ys {
        for x in xs.clone() {
            let (dx, dy) = (x as f64 - c[0], y as f64 - c[1]);
            let u = (co * dx + s * dy) / r[0];
            let vv = (-s * dx + co * dy) / r[1];
            let inside = if rect {
                u.abs() <= 1.0 && vv.abs() <= 1.0
            } else {
                u * u + vv * vv <= 1.0
            };
            if inside {
                canvas[(y * w + x) as usize] = v;
            }
        }
    }
}
