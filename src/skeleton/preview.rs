//! A picture of a model for people: the shape, its DCE vertices, the pruned skeleton, and the
//! kept paths with their maximal disks.

use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_filled_circle_mut, draw_hollow_circle_mut, draw_line_segment_mut};

use super::Skeleton;
use crate::model::ShapeModel;

/// Colours of the paths, main path first.
const PATH_COLOURS: [[u8; 3]; 6] = [
    [220, 30, 30],
    [30, 110, 230],
    [20, 160, 60],
    [200, 120, 0],
    [150, 40, 190],
    [0, 160, 170],
];

/// Draws `skel` and `model` (built from it) `scale` times enlarged: shape light gray, border
/// dark gray, DCE-pruned skeleton pink where ligatures were removed, final skeleton black, convex DCE vertices as green dots, each path in its colour with
/// every fifth maximal disk, its start marked by a filled dot.
pub fn render(skel: &Skeleton, model: &ShapeModel, scale: u32) -> RgbImage {
    let s = scale.max(1);
    let (w, h) = (skel.width as u32, skel.height as u32);
    let mut img = RgbImage::from_pixel(w * s, h * s, Rgb([255, 255, 255]));
    let paint = |img: &mut RgbImage, i: usize, c: [u8; 3]| {
        let (x, y) = ((i % skel.width) as u32, (i / skel.width) as u32);
        for dy in 0..s {
            for dx in 0..s {
                img.put_pixel(x * s + dx, y * s + dy, Rgb(c));
            }
        }
    };
    for i in 0..skel.inside.len() {
        if skel.inside[i] {
            paint(&mut img, i, [215, 215, 215]);
        }
    }
    for p in skel
        .borders
        .outer
        .iter()
        .chain(skel.borders.holes.iter().flatten())
    {
        paint(
            &mut img,
            p.1 as usize * skel.width + p.0 as usize,
            [140, 140, 140],
        );
    }
    for i in 0..skel.grid.len() {
        if skel.grid[i] {
            paint(&mut img, i, [0, 0, 0]);
        } else if skel.raw[i] {
            paint(&mut img, i, [250, 150, 150]);
        }
    }
    let at = |x: f64, y: f64| ((x + 0.5) * s as f64, (y + 0.5) * s as f64);
    for v in &skel.dce_convex {
        let (x, y) = at(v.0 as f64, v.1 as f64);
        draw_filled_circle_mut(
            &mut img,
            (x as i32, y as i32),
            2 * s as i32,
            Rgb([0, 170, 0]),
        );
    }
    for (k, path) in model.paths.iter().enumerate().rev() {
        let c = Rgb(PATH_COLOURS[k % PATH_COLOURS.len()]);
        // Working-grid coordinates are model coordinates plus half a pixel.
        let pts: Vec<(f32, f32)> = path
            .points
            .iter()
            .map(|q| {
                let (x, y) = at(q.x + 0.5, q.y + 0.5);
                (x as f32, y as f32)
            })
            .collect();
        for wdw in pts.windows(2) {
            draw_line_segment_mut(&mut img, wdw[0], wdw[1], c);
        }
        for (j, q) in path.points.iter().enumerate() {
            if j % 5 == 0 || j + 1 == path.points.len() {
                let (x, y) = at(q.x + 0.5, q.y + 0.5);
                let r = (q.r * s as f64).round() as i32;
                draw_hollow_circle_mut(&mut img, (x as i32, y as i32), r.max(1), c);
            }
        }
        let (x0, y0) = pts[0];
        draw_filled_circle_mut(&mut img, (x0 as i32, y0 as i32), 3 * s as i32, c);
    }
    img
}
