//! Synthetic scenes: silhouettes placed into a cluttered, noisy image, with their ground truth.

use image::{GrayImage, Luma};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use super::clutter::{draw_clutter_shape, draw_distractor, draw_random_line};
use super::object::{draw_object, draw_occluder};
use super::shapes::Shape;
use crate::error::{Error, Result};

/// Where one object goes: center (pixels), height (pixels), rotation (radians, clockwise in
/// image coordinates).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    pub shape: String,
    pub center: [f64; 2],
    pub height: f64,
    pub rotation: f64,
}

impl Placement {
    /// `shape` upright (rotation 0) at `center`, `height` pixels tall.
    pub fn upright(shape: &str, center: [f64; 2], height: f64) -> Self {
        Placement {
            shape: shape.into(),
            center,
            height,
            rotation: 0.0,
        }
    }
}

/// Everything that defines a scene; the same spec gives the same bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SceneSpec {
    pub width: u32,
    pub height: u32,
    pub objects: Vec<Placement>,
    /// Random line segments drawn behind the objects.
    pub clutter_lines: usize,
    /// Random line segments drawn over the objects (distractors between symmetric sides).
    pub distractor_lines: usize,
    /// Random filled ellipses and rectangles behind the objects.
    pub clutter_shapes: usize,
    /// Amplitude (gray levels) of the smooth background texture.
    pub texture: f64,
    /// Standard deviation (gray levels) of the pixel noise.
    pub noise_sigma: f64,
    /// Gaussian blur (pixels) applied before the noise; 0 = none.
    pub blur_sigma: f32,
    /// Fraction (0..1) of each object's outline pixels, one contiguous arc, along which the
    /// ground behind the object takes the object's tone, so its edges vanish there (a
    /// partial contour) without another edge drawn in their place.
    pub outline_gap: f64,
    /// Fraction (0..1) of each object's box hidden by an occluding rectangle drawn on top.
    pub occlusion: f64,
    pub seed: u64,
}

impl Default for SceneSpec {
    fn default() -> Self {
        SceneSpec {
            width: 320,
            height: 240,
            objects: Vec::new(),
            clutter_lines: 25,
            distractor_lines: 0,
            clutter_shapes: 4,
            texture: 20.0,
            noise_sigma: 4.0,
            blur_sigma: 0.7,
            outline_gap: 0.0,
            occlusion: 0.0,
            seed: 1,
        }
    }
}

/// Ground truth of one placed object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectTruth {
    pub shape: String,
    /// Inclusive pixel extent of the mask: `[x0, y0, x1, y1]`.
    pub bbox: [f64; 4],
    pub center: [f64; 2],
    pub height: f64,
    pub rotation: f64,
    /// Pixels on the object's outline (mask boundary).
    pub outline_pixels: usize,
    /// Of those, the ones whose edge is visible in the image (not faded, not occluded).
    pub visible_outline_pixels: usize,
}

/// Ground truth of a scene (written as `truth.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    pub width: u32,
    pub height: u32,
    pub seed: u64,
    pub objects: Vec<ObjectTruth>,
}

/// A rendered scene: the gray image and, per object, its mask and outline.
#[derive(Debug, Clone)]
pub struct Scene {
    pub image: GrayImage,
    /// Per object: 255 inside, 0 outside (the full silhouette, occlusion ignored).
    pub masks: Vec<GrayImage>,
    /// Per object: 255 on the mask boundary (inside pixels with a 4-neighbour outside).
    pub outlines: Vec<GrayImage>,
    pub truth: Truth,
}

impl Scene {
    /// Union of all object masks.
    pub fn mask(&self) -> GrayImage {
        union(&self.masks, self.image.width(), self.image.height())
    }

    /// Union of all object outlines.
    pub fn outline(&self) -> GrayImage {
        union(&self.outlines, self.image.width(), self.image.height())
    }
}

fn union(layers: &[GrayImage], w: u32, h: u32) -> GrayImage {
    let mut out = GrayImage::new(w, h);
    for layer in layers {
        for (o, l) in out.pixels_mut().zip(layer.pixels()) {
            o.0[0] = o.0[0].max(l.0[0]);
        }
    }
    out
}

/// Smooth background: a base level plus a few low-frequency waves.
pub(super) struct Background {
    base: f64,
    waves: Vec<(f64, f64, f64, f64)>, // (kx, ky, phase, amplitude)
}

impl Background {
    pub(super) fn new(rng: &mut ChaCha8Rng, spec: &SceneSpec) -> Self {
        let base = rng.random_range(70.0..190.0);
        let diag = (spec.width as f64).hypot(spec.height as f64).max(1.0);
        let waves = (0..4)
            .map(|_| {
                let period = rng.random_range(0.3..1.5) * diag;
                let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                let k = std::f64::consts::TAU / period;
                (
                    k * a.cos(),
                    k * a.sin(),
                    rng.random_range(0.0..std::f64::consts::TAU),
                    spec.texture * rng.random_range(0.3..1.0) / 2.0,
                )
            })
            .collect();
        Background { base, waves }
    }

    pub(super) fn at(&self, x: f64, y: f64) -> f64 {
        self.base
            + self
                .waves
                .iter()
                .map(|(kx, ky, ph, a)| a * (kx * x + ky * y + ph).sin())
                .sum::<f64>()
    }
}

/// Maps a pixel to the unit coordinates of a placed shape.
pub(super) fn to_unit(p: &Placement, x: f64, y: f64) -> [f64; 2] {
    let (s, c) = p.rotation.sin_cos();
    let dx = (x - p.center[0]) / p.height;
    let dy = (y - p.center[1]) / p.height;
    [c * dx + s * dy, -s * dx + c * dy]
}

/// Renders a scene. Errors name an unknown shape or an empty image size.
pub fn render(spec: &SceneSpec) -> Result<Scene> {
    if spec.width == 0 || spec.height == 0 {
        return Err(Error::input(
            "scene size",
            format!("{}x{} has no pixels", spec.width, spec.height),
        ));
    }
    let shapes = spec
        .objects
        .iter()
        .map(|o| {
            Shape::builtin(&o.shape).ok_or_else(|| {
                Error::input(
                    format!("shape `{}`", o.shape),
                    format!("unknown; built-in shapes: {}", Shape::BUILTIN.join(", ")),
                )
            })
        })
        .collect::<Result<Vec<_>>>()?;
    render_shapes(spec, &shapes)
}

/// Renders a scene with the given shapes (one per placement; placement names are labels).
pub fn render_shapes(spec: &SceneSpec, shapes: &[Shape]) -> Result<Scene> {
    let (w, h) = (spec.width, spec.height);
    if w == 0 || h == 0 {
        return Err(Error::input("scene size", format!("{w}x{h} has no pixels")));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let bg = Background::new(&mut rng, spec);
    let mut canvas: Vec<f64> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| bg.at(x as f64, y as f64))
        .collect();

    for _ in 0..spec.clutter_shapes {
        draw_clutter_shape(&mut canvas, w, h, &mut rng);
    }
    for _ in 0..spec.clutter_lines {
        draw_random_line(&mut canvas, w, h, &mut rng);
    }

    let mut masks = Vec::new();
    let mut outlines = Vec::new();
    let mut visible_maps = Vec::new();
    for (placement, shape) in spec.objects.iter().zip(shapes) {
        let (mask, visible) = draw_object(&mut canvas, &bg, placement, shape, spec, &mut rng);
        outlines.push(outline_of(&mask));
        masks.push(mask);
        visible_maps.push(visible);
    }

    for _ in 0..spec.distractor_lines {
        draw_distractor(&mut canvas, w, h, &masks, &mut rng);
    }
    let mut occluders = Vec::new();
    if spec.occlusion > 0.0 {
        for mask in &masks {
            if let Some(rect) = draw_occluder(&mut canvas, w, &bg, mask, spec.occlusion, &mut rng) {
                occluders.push(rect);
            }
        }
    }

    let image = photograph(&canvas, spec, &mut rng)?;
    let objects = truths(spec, &masks, &outlines, &visible_maps, &occluders);

    Ok(Scene {
        image,
        masks,
        outlines,
        truth: Truth {
            width: w,
            height: h,
            seed: spec.seed,
            objects,
        },
    })
}

/// The canvas as the camera sees it: rounded to gray levels, blurred by `blur_sigma`, with
/// pixel noise of `noise_sigma` (drawn from `rng`).
fn photograph(canvas: &[f64], spec: &SceneSpec, rng: &mut ChaCha8Rng) -> Result<GrayImage> {
    let (w, h) = (spec.width, spec.height);
    let mut image = GrayImage::from_fn(w, h, |x, y| {
        Luma([canvas[(y * w + x) as usize].round().clamp(0.0, 255.0) as u8])
    });
    if spec.blur_sigma > 0.0 {
        image = imageproc::filter::gaussian_blur_f32(&image, spec.blur_sigma);
    }
    if spec.noise_sigma > 0.0 {
        let normal = Normal::new(0.0, spec.noise_sigma)
            .map_err(|e| Error::input("noise_sigma", e.to_string()))?;
        for p in image.pixels_mut() {
            let v = p.0[0] as f64 + normal.sample(rng);
            p.0[0] = v.round().clamp(0.0, 255.0) as u8;
        }
    }
    Ok(image)
}

/// Each object's truth: its placement, its mask's box, and how many of its outline pixels
/// are drawn and how many are visible (outside the faded arc and every occluder).
fn truths(
    spec: &SceneSpec,
    masks: &[GrayImage],
    outlines: &[GrayImage],
    visible_maps: &[Vec<bool>],
    occluders: &[[u32; 4]],
) -> Vec<ObjectTruth> {
    let w = spec.width;
    spec.objects
        .iter()
        .zip(masks)
        .zip(outlines.iter().zip(visible_maps))
        .map(|((p, mask), (outline, visible))| {
            let outline_pixels = outline.pixels().filter(|v| v.0[0] > 0).count();
            let visible_outline_pixels = outline
                .enumerate_pixels()
                .filter(|(x, y, v)| {
                    v.0[0] > 0
                        && visible[(*y * w + *x) as usize]
                        && !occluders.iter().any(|r: &[u32; 4]| {
                            *x >= r[0] && *x <= r[2] && *y >= r[1] && *y <= r[3]
                        })
                })
                .count();
            ObjectTruth {
                shape: p.shape.clone(),
                bbox: bbox_of(mask).unwrap_or([0.0; 4]),
                center: p.center,
                height: p.height,
                rotation: p.rotation,
                outline_pixels,
                visible_outline_pixels,
            }
        })
        .collect()
}

/// Inside pixels with a 4-neighbour outside (or on the image border).
pub fn outline_of(mask: &GrayImage) -> GrayImage {
    let (w, h) = mask.dimensions();
    GrayImage::from_fn(w, h, |x, y| {
        if mask.get_pixel(x, y).0[0] == 0 {
            return Luma([0]);
        }
        let outside = |xx: i64, yy: i64| {
            xx < 0
                || yy < 0
                || xx >= w as i64
                || yy >= h as i64
                || mask.get_pixel(xx as u32, yy as u32).0[0] == 0
        };
        let (xi, yi) = (x as i64, y as i64);
        let edge = outside(xi - 1, yi)
            || outside(xi + 1, yi)
            || outside(xi, yi - 1)
            || outside(xi, yi + 1);
        Luma([if edge { 255 } else { 0 }])
    })
}

/// Inclusive pixel extent `[x0, y0, x1, y1]` of the non-zero pixels, `None` if there are none.
pub fn bbox_of(mask: &GrayImage) -> Option<[f64; 4]> {
    let mut b: Option<[u32; 4]> = None;
    for (x, y, v) in mask.enumerate_pixels() {
        if v.0[0] == 0 {
            continue;
        }
        b = Some(match b {
            None => [x, y, x, y],
            Some([x0, y0, x1, y1]) => [x0.min(x), y0.min(y), x1.max(x), y1.max(y)],
        });
    }
    b.map(|b| b.map(|v| v as f64))
}

/// A random placement of `shape` that keeps it inside the image.
pub fn random_placement(shape: &str, w: u32, h: u32, rng: &mut ChaCha8Rng) -> Placement {
    let height = rng.random_range(0.35..0.7) * h as f64;
    let margin_x = (0.55 * height).min(w as f64 / 2.0);
    let margin_y = (0.55 * height).min(h as f64 / 2.0);
    Placement {
        shape: shape.to_string(),
        center: [
            rng.random_range(margin_x..=(w as f64 - margin_x).max(margin_x)),
            rng.random_range(margin_y..=(h as f64 - margin_y).max(margin_y)),
        ],
        height,
        rotation: rng.random_range(-0.1..0.1),
    }
}

/// A sequence of frames: every object moves by `velocity` pixels per frame; the background
/// stays, the noise and clutter change with the frame (seed + frame index).
pub fn sequence(spec: &SceneSpec, frames: usize, velocity: [f64; 2]) -> Result<Vec<Scene>> {
    (0..frames)
        .map(|i| {
            let mut s = spec.clone();
            s.seed = spec.seed.wrapping_add(i as u64);
            for o in &mut s.objects {
                o.center[0] += velocity[0] * i as f64;
                o.center[1] += velocity[1] * i as f64;
            }
            render(&s)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(shape: &str, seed: u64) -> SceneSpec {
        SceneSpec {
            objects: vec![Placement {
                shape: shape.into(),
                center: [160.0, 120.0],
                height: 150.0,
                rotation: 0.05,
            }],
            seed,
            ..SceneSpec::default()
        }
    }

    #[test]
    fn outline_pixels_lie_on_the_mask_boundary() {
        for shape in Shape::BUILTIN {
            let scene = render(&spec(shape, 3)).unwrap();
            let (mask, outline) = (&scene.masks[0], &scene.outlines[0]);
            let mut n = 0;
            for (x, y, v) in outline.enumerate_pixels() {
                if v.0[0] == 0 {
                    continue;
                }
                n += 1;
                assert!(
                    mask.get_pixel(x, y).0[0] > 0,
                    "{shape}: outline off the mask"
                );
                let has_outside_neighbour =
                    [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)]
                        .iter()
                        .any(|(dx, dy)| {
                            let (xx, yy) = (x as i64 + dx, y as i64 + dy);
                            mask.get_pixel(xx as u32, yy as u32).0[0] == 0
                        });
                assert!(
                    has_outside_neighbour,
                    "{shape}: outline pixel inside the mask"
                );
            }
            assert!(n > 200, "{shape}: only {n} outline pixels");
        }
    }

    #[test]
    fn bbox_matches_the_mask() {
        let scene = render(&spec("bottle", 5)).unwrap();
        let [x0, y0, x1, y1] = scene.truth.objects[0].bbox;
        let mask = &scene.masks[0];
        for (x, y, v) in mask.enumerate_pixels() {
            if v.0[0] > 0 {
                assert!(
                    (x as f64) >= x0 && (x as f64) <= x1 && (y as f64) >= y0 && (y as f64) <= y1
                );
            }
        }
        // Every side of the box touches the mask.
        let on = |x: u32, y: u32| mask.get_pixel(x, y).0[0] > 0;
        assert!((y0 as u32..=y1 as u32).any(|y| on(x0 as u32, y)));
        assert!((y0 as u32..=y1 as u32).any(|y| on(x1 as u32, y)));
        assert!((x0 as u32..=x1 as u32).any(|x| on(x, y0 as u32)));
        assert!((x0 as u32..=x1 as u32).any(|x| on(x, y1 as u32)));
        // The bottle is about 150 px tall.
        assert!(
            (y1 - y0 - 150.0).abs() < 6.0,
            "{:?}",
            scene.truth.objects[0].bbox
        );
    }

    #[test]
    fn same_seed_same_bytes_other_seed_differs() {
        let a = render(&spec("swan", 11)).unwrap();
        let b = render(&spec("swan", 11)).unwrap();
        let c = render(&spec("swan", 12)).unwrap();
        assert_eq!(a.image.as_raw(), b.image.as_raw());
        assert_ne!(a.image.as_raw(), c.image.as_raw());
    }

    #[test]
    fn outline_gap_hides_part_of_the_outline() {
        let mut s = spec("apple", 2);
        s.outline_gap = 0.3;
        let scene = render(&s).unwrap();
        let t = &scene.truth.objects[0];
        let visible = t.visible_outline_pixels as f64 / t.outline_pixels as f64;
        // The faded arc holds 30% of the border pixels.
        assert!((visible - 0.7).abs() < 0.03, "visible fraction {visible}");
        // The outline's edge is gone there (its gradient below a third of the unfaded
        // scene's) and no other edge is drawn in its place: no more pixels anywhere have a
        // strong gradient than without the fade.
        s.noise_sigma = 0.0;
        let faded = render(&s).unwrap();
        s.outline_gap = 0.0;
        let whole = render(&s).unwrap();
        let grad = |img: &GrayImage, x: u32, y: u32| {
            let v = |x: u32, y: u32| img.get_pixel(x, y).0[0] as f64;
            let gx = v(x + 1, y) - v(x - 1, y);
            let gy = v(x, y + 1) - v(x, y - 1);
            gx.hypot(gy)
        };
        let (mut lost, mut n) = (0, 0);
        for (x, y, p) in whole.outlines[0].enumerate_pixels() {
            if p.0[0] > 0 {
                n += 1;
                lost += (grad(&faded.image, x, y) < 0.3 * grad(&whole.image, x, y)) as usize;
            }
        }
        let share = lost as f64 / n as f64;
        assert!(
            (share - 0.3).abs() < 0.07,
            "{share:.2} of the outline lost its edge"
        );
        let strong = |img: &GrayImage| {
            let (w, h) = img.dimensions();
            (1..h - 1)
                .flat_map(|y| (1..w - 1).map(move |x| (x, y)))
                .filter(|&(x, y)| grad(img, x, y) > 40.0)
                .count()
        };
        assert!(
            strong(&faded.image) <= strong(&whole.image),
            "{} strong-gradient pixels with the fade, {} without",
            strong(&faded.image),
            strong(&whole.image)
        );
    }

    #[test]
    fn unknown_shape_and_empty_size_are_errors() {
        let err = render(&spec("teapot", 1)).unwrap_err().to_string();
        assert!(err.contains("teapot"), "{err}");
        let mut s = spec("mug", 1);
        s.width = 0;
        assert!(render(&s).is_err());
    }

    #[test]
    fn sequence_moves_the_object() {
        let frames = sequence(&spec("mug", 4), 3, [5.0, 0.0]).unwrap();
        let b0 = frames[0].truth.objects[0].bbox;
        let b2 = frames[2].truth.objects[0].bbox;
        assert!((b2[0] - b0[0] - 10.0).abs() <= 1.0, "{b0:?} {b2:?}");
    }
}
