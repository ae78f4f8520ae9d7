//! One object drawn into a synthetic scene: its anti-aliased silhouette, the faded arc of
//! its outline (a partial contour, `SceneSpec::outline_gap`: the paper's second claim) and
//! the occluding rectangle over it (`SceneSpec::occlusion`).

use image::{GrayImage, Luma};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::scene::{Background, Placement, SceneSpec, bbox_of, outline_of, to_unit};
use super::shapes::Shape;

/// Draws one object with anti-aliased edges (3x3 supersampling). Returns its mask (pixel
/// centers inside) and, per pixel, whether its edge is visible (outside the faded arc).
pub(super) fn draw_object(
    canvas: &mut [f64],
    bg: &Background,
    p: &Placement,
    shape: &Shape,
    spec: &SceneSpec,
    rng: &mut ChaCha8Rng,
) -> (GrayImage, Vec<bool>) {
    let (w, h) = (spec.width, spec.height);
    let local_bg = bg.at(p.center[0], p.center[1]);
    let contrast = rng.random_range(55.0..90.0);
    let level = if local_bg > 128.0 {
        local_bg - contrast
    } else {
        local_bg + contrast
    };
    let shade = rng.random_range(-0.15..0.15) * contrast; // gentle shading across the object
    let reach = p.height * 0.8;
    let window = [
        ((p.center[0] - reach).floor().max(0.0)) as u32,
        ((p.center[1] - reach).floor().max(0.0)) as u32,
        ((p.center[0] + reach).ceil().min(w as f64 - 1.0)).max(0.0) as u32,
        ((p.center[1] + reach).ceil().min(h as f64 - 1.0)).max(0.0) as u32,
    ];
    let (mask, cover) = coverage(p, shape, w, h, window);
    let arc = FadedArc::new(p, &mask, spec.outline_gap, rng);
    // Along the faded arc the outline is lost the way it is in a photograph: the ground
    // behind the object takes the object's own tone, easing back to the ground's over
    // `band` pixels outside it, so no edge is drawn where the outline was (and none of the
    // fade's own: its ramps are gentle).
    let near_object = (arc.gap > 0.0)
        .then(|| imageproc::distance_transform::euclidean_squared_distance_transform(&mask));
    let band = (0.25 * p.height).max(8.0);
    let mut visible = vec![true; (w * h) as usize];
    let [x0, y0, x1, y1] = window;
    for y in y0..=y1 {
        for x in x0..=x1 {
            let (xf, yf) = (x as f64, y as f64);
            let i = (y * w + x) as usize;
            let value = level + shade * to_unit(p, xf, yf)[0] * 2.0;
            if let Some(dt) = &near_object {
                let d = dt.get_pixel(x, y).0[0].sqrt();
                let a = arc.along(xf, yf);
                let fade = a * (1.0 - smoothstep(d / band));
                if fade > 0.0 {
                    canvas[i] = canvas[i] * (1.0 - fade) + value * fade;
                }
                visible[i] = a < 0.5;
            }
            let c = cover[i];
            if c > 0.0 {
                canvas[i] = canvas[i] * (1.0 - c) + value * c;
            }
        }
    }
    (mask, visible)
}

/// The object's mask (pixel centers inside) and each pixel's covered share (3x3
/// supersampling), over the `[x0, y0, x1, y1]` window (inclusive) of a `w x h` frame.
fn coverage(
    p: &Placement,
    shape: &Shape,
    w: u32,
    h: u32,
    [x0, y0, x1, y1]: [u32; 4],
) -> (GrayImage, Vec<f64>) {
    let mut mask = GrayImage::new(w, h);
    let mut cover = vec![0.0f64; (w * h) as usize];
    for y in y0..=y1 {
        for x in x0..=x1 {
            let (xf, yf) = (x as f64, y as f64);
            let i = (y * w + x) as usize;
            for sy in [-1.0 / 3.0, 0.0, 1.0 / 3.0] {
                for sx in [-1.0 / 3.0, 0.0, 1.0 / 3.0] {
                    if shape.contains(to_unit(p, xf + sx, yf + sy)) {
                        cover[i] += 1.0 / 9.0;
                    }
                }
            }
            if shape.contains(to_unit(p, xf, yf)) {
                mask.put_pixel(x, y, Luma([255]));
            }
        }
    }
    (mask, cover)
}

/// The faded arc of an outline: seen from the object's center, the directions from `start`
/// on that hold the `outline_gap` share of the border pixels (`gap` radians wide).
struct FadedArc {
    center: [f64; 2],
    start: f64,
    gap: f64,
}

impl FadedArc {
    /// Radians over which [`FadedArc::along`] eases about each end of the arc.
    const RAMP: f64 = 0.25;

    /// The arc holding the `share` of `mask`'s border pixels, from a random direction on.
    fn new(p: &Placement, mask: &GrayImage, share: f64, rng: &mut ChaCha8Rng) -> Self {
        let tau = std::f64::consts::TAU;
        let mut arc = FadedArc {
            center: p.center,
            start: rng.random_range(0.0..tau),
            gap: 0.0,
        };
        if share > 0.0 {
            let mut border: Vec<f64> = outline_of(mask)
                .enumerate_pixels()
                .filter(|(_, _, v)| v.0[0] > 0)
                .map(|(x, y, _)| arc.angle(x as f64, y as f64))
                .collect();
            border.sort_by(f64::total_cmp);
            let k = (share.min(1.0) * border.len() as f64).round() as usize;
            arc.gap = match k {
                0 => 0.0,
                k if k >= border.len() => tau,
                k => 0.5 * (border[k - 1] + border[k]),
            };
        }
        arc
    }

    /// The direction of `(x, y)` from the center, measured from the arc's start.
    fn angle(&self, x: f64, y: f64) -> f64 {
        ((y - self.center[1]).atan2(x - self.center[0]) - self.start)
            .rem_euclid(std::f64::consts::TAU)
    }

    /// 1 inside the arc, 0 outside, easing over [`FadedArc::RAMP`] about each end (0.5 at
    /// the ends).
    fn along(&self, x: f64, y: f64) -> f64 {
        if self.gap <= 0.0 {
            return 0.0;
        }
        let ramp = Self::RAMP;
        // Signed angle into the arc (negative before its start or past its end).
        let u = (self.angle(x, y) + ramp).rem_euclid(std::f64::consts::TAU) - ramp;
        let d = u.min(self.gap - u);
        if d <= -ramp {
            return 0.0;
        }
        smoothstep(0.5 + d / (2.0 * ramp))
    }
}

/// `3u² − 2u³` on `u` clamped to 0..1.
fn smoothstep(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * (3.0 - 2.0 * u)
}

/// An axis-aligned rectangle of background texture over one side of the object's box.
pub(super) fn draw_occluder(
    canvas: &mut [f64],
    w: u32,
    bg: &Background,
    mask: &GrayImage,
    fraction: f64,
    rng: &mut ChaCha8Rng,
) -> Option<[u32; 4]> {
    let b = bbox_of(mask)?;
    let [x0, y0, x1, y1] = b.map(|v| v as u32);
    let f = fraction.clamp(0.0, 1.0);
    let rect = match rng.random_range(0..4) {
        0 => [x0, y0, x0 + ((x1 - x0) as f64 * f) as u32, y1],
        1 => [x1 - ((x1 - x0) as f64 * f) as u32, y0, x1, y1],
        2 => [x0, y0, x1, y0 + ((y1 - y0) as f64 * f) as u32],
        _ => [x0, y1 - ((y1 - y0) as f64 * f) as u32, x1, y1],
    };
    let level = bg.at(((x0 + x1) / 2) as f64, ((y0 + y1) / 2) as f64) + 40.0;
    for y in rect[1]..=rect[3] {
        for x in rect[0]..=rect[2] {
            canvas[(y * w + x) as usize] = level;
        }
    }
    Some(rect)
}
