//! How the recording looks: colours, line widths and draw order. Presentation only, so
//! these are named constants here rather than method parameters in `Params`.

use rerun::components::DrawOrder;
use rerun::datatypes::Rgba32;
use rerun::{Color, Radius};

/// Line width of the fitted segments (UI points).
pub const SEGMENT_WIDTH: f32 = 0.75;
/// Size of a center-point dot (UI points); its colour carries the radius.
pub const CENTER_SIZE: f32 = 1.5;
/// Line width of one particle's walk (UI points); its colour carries the weight.
pub const PARTICLE_WIDTH: f32 = 1.0;
/// Size of a particle's chosen center point (UI points).
pub const CHOSEN_SIZE: f32 = 2.5;
/// Line width of the placed model path and of the final skeleton (UI points).
pub const SKELETON_WIDTH: f32 = 1.5;
/// Line width of the final grouped contour (UI points).
pub const CONTOUR_WIDTH: f32 = 2.5;
/// Outline width of the maximal disks (UI points).
pub const DISK_WIDTH: f32 = 0.5;

/// Opacity of the edge map drawn over the image.
pub const EDGE_OPACITY: f32 = 0.5;

/// Colour of the fitted segments.
pub const SEGMENT_COLOR: Color = Color(Rgba32::from_rgb(0x9a, 0xa5, 0xb1));
/// Colour of the placed model path and its disks.
pub const PLACED_COLOR: Color = Color(Rgba32::from_unmultiplied_rgba(0xff, 0xff, 0xff, 0xa0));
/// Colours of the detections, best first, cycled.
pub const DETECTION_COLORS: [Color; 4] = [
    Color(Rgba32::from_rgb(0x2e, 0xcc, 0x71)),
    Color(Rgba32::from_rgb(0xe6, 0x7e, 0x22)),
    Color(Rgba32::from_rgb(0x34, 0x98, 0xdb)),
    Color(Rgba32::from_rgb(0xe7, 0x4c, 0x3c)),
];

/// Layers, bottom to top (the images are at the viewer's default, -10).
pub fn order(layer: Layer) -> DrawOrder {
    DrawOrder::from(match layer {
        Layer::Edges => -5.0_f32,
        Layer::Segments => 10.0,
        Layer::Centers => 20.0,
        Layer::Placed => 30.0,
        Layer::Particles => 40.0,
        Layer::Result => 50.0,
    })
}

/// What sits on which layer of the 2D view.
#[derive(Debug, Clone, Copy)]
pub enum Layer {
    Edges,
    Segments,
    Centers,
    Placed,
    Particles,
    Result,
}

/// A width or size in UI points, independent of the zoom.
pub fn ui(points: f32) -> Radius {
    Radius::new_ui_points(points)
}

/// The detection colour of rank `k` (0 = best).
pub fn detection_color(k: usize) -> Color {
    DETECTION_COLORS[k % DETECTION_COLORS.len()]
}

/// Viridis (Smith & van der Walt, matplotlib) sampled at 0, 1/4, ..., 1.
const VIRIDIS: [[f32; 3]; 5] = [
    [68.0, 1.0, 84.0],
    [59.0, 82.0, 139.0],
    [33.0, 145.0, 140.0],
    [94.0, 201.0, 98.0],
    [253.0, 231.0, 37.0],
];

/// `t` in `[0, 1]` (clamped; NaN counts as 0) on the viridis scale: dark purple for 0,
/// yellow for 1, piecewise linear between five samples.
pub fn viridis(t: f64) -> Color {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } as f32;
    let x = t * (VIRIDIS.len() - 1) as f32;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f32;
    let [a, b] = [VIRIDIS[i], VIRIDIS[i + 1]];
    let c = |k: usize| (a[k] + (b[k] - a[k]) * f).round() as u8;
    Color::from_rgb(c(0), c(1), c(2))
}

/// Each value divided by the largest (all zero when the largest is not positive), so the
/// best particle of a step is always yellow whatever the number of particles.
pub fn relative(values: impl IntoIterator<Item = f64> + Clone) -> Vec<f64> {
    let max = values.clone().into_iter().fold(0.0_f64, f64::max);
    values
        .into_iter()
        .map(|v| if max > 0.0 { v / max } else { 0.0 })
        .collect()
}

/// Each value mapped linearly from `[min, max]` of the set to `[0, 1]` (all 0.5 when the
/// values are equal).
pub fn spread(values: &[f64]) -> Vec<f64> {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    values
        .iter()
        .map(|&v| if hi > lo { (v - lo) / (hi - lo) } else { 0.5 })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_and_clamps() {
        assert_eq!(viridis(0.0), Color::from_rgb(68, 1, 84));
        assert_eq!(viridis(1.0), Color::from_rgb(253, 231, 37));
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(viridis(0.5), Color::from_rgb(33, 145, 140));
    }

    #[test]
    fn relative_puts_the_best_at_one() {
        assert_eq!(relative([0.1, 0.4, 0.2]), vec![0.25, 1.0, 0.5]);
        assert_eq!(relative([0.0, 0.0]), vec![0.0, 0.0]);
    }

    #[test]
    fn spread_maps_min_and_max() {
        assert_eq!(spread(&[2.0, 6.0, 4.0]), vec![0.0, 1.0, 0.5]);
        assert_eq!(spread(&[3.0, 3.0]), vec![0.5, 0.5]);
    }
}
