//! The model outline as the verification reads it (beyond the paper): the model's contour
//! (its drawn lines, or its closed outline polygon) resampled at equal arc length, with unit
//! tangents and a weight per point, and placed in the image by a [`Placement`].

use super::verify::Placement;
use crate::model::ShapeModel;

/// The model outline resampled at equal arc length, with unit tangents (model coordinates)
/// and the weight of each point in the verification (1 for all unless
/// [`Outline::with_rarity_weights`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    pub points: Vec<[f64; 2]>,
    pub tangents: Vec<[f64; 2]>,
    pub weights: Vec<f64>,
}

impl Outline {
    /// `n` points at equal arc length along the model's contour: its drawn lines
    /// (`model.lines`, open polylines) when it has them, else the closed polygon
    /// `model.outline`.
    pub fn of(model: &ShapeModel, n: usize) -> Self {
        if model.lines.is_empty() {
            Self::along(std::slice::from_ref(&model.outline), true, n)
        } else {
            Self::along(&model.lines, false, n)
        }
    }

    /// `n` points at equal arc length along `curves` taken one after the other, each a
    /// closed polygon when `is_closed`, else an open polyline.
    pub fn along(curves: &[Vec<[f64; 2]>], is_closed: bool, n: usize) -> Self {
        // Every piece of every curve, as (start, end).
        let mut pieces: Vec<([f64; 2], [f64; 2])> = Vec::new();
        for c in curves {
            let m = c.len();
            if m < 2 {
                continue;
            }
            let last = if is_closed { m } else { m - 1 };
            pieces.extend((0..last).map(|i| (c[i], c[(i + 1) % m])));
        }
        let len = |&(a, b): &([f64; 2], [f64; 2])| (b[0] - a[0]).hypot(b[1] - a[1]);
        let total: f64 = pieces.iter().map(len).sum();
        let mut points = Vec::with_capacity(n);
        let mut tangents = Vec::with_capacity(n);
        if pieces.is_empty() || total <= 0.0 {
            return Outline {
                points,
                tangents,
                weights: Vec::new(),
            };
        }
        // Open curves: half a step in, so that their ends are not sampled twice.
        let first = if is_closed { 0.0 } else { 0.5 };
        let (mut i, mut acc) = (0usize, 0.0);
        for k in 0..n {
            let target = total * (k as f64 + first) / n as f64;
            while acc + len(&pieces[i]) < target && i + 1 < pieces.len() {
                acc += len(&pieces[i]);
                i += 1;
            }
            let (a, b) = pieces[i];
            let l = len(&pieces[i]).max(1e-12);
            let u = ((target - acc) / l).clamp(0.0, 1.0);
            points.push([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]);
            tangents.push([(b[0] - a[0]) / l, (b[1] - a[1]) / l]);
        }
        let weights = vec![1.0; points.len()];
        Outline {
            points,
            tangents,
            weights,
        }
    }

    /// Weighs each point by how rare its orientation is along the outline (beyond the
    /// paper): `w_i ∝ ρ_i^−power`, `ρ_i` the share of the outline's points whose tangent is
    /// within the verification's orientation tolerance of point `i`'s (`sin_tol`, the sine
    /// of that angle), normalised to mean 1. The verification's mean support becomes a
    /// weighted mean: a bottle's long sides, which any rectangle or shelf edge also backs,
    /// count less per point, and its shoulders and base, which set it apart, count more.
    /// `power` 0 leaves every point at 1.
    pub fn with_rarity_weights(mut self, power: f64, sin_tol: f64) -> Self {
        let n = self.tangents.len();
        if power == 0.0 || n == 0 {
            return self;
        }
        let raw: Vec<f64> = self
            .tangents
            .iter()
            .map(|t| {
                let alike = self
                    .tangents
                    .iter()
                    .filter(|u| (t[0] * u[1] - t[1] * u[0]).abs() <= sin_tol)
                    .count();
                (alike as f64 / n as f64).powf(-power)
            })
            .collect();
        let mean = raw.iter().sum::<f64>() / n as f64;
        self.weights = raw.into_iter().map(|w| w / mean).collect();
        self
    }

    /// The outline placed in the image: points and unit tangents.
    pub fn place(&self, pl: &Placement) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let pts = self.points.iter().map(|&p| pl.apply(p)).collect();
        let tans = if pl.aspect == 1.0 {
            // A similarity turns unit tangents into unit tangents: the rotation alone.
            let (s, c) = pl.theta.sin_cos();
            self.tangents
                .iter()
                .map(|t| [c * t[0] - s * t[1], s * t[0] + c * t[1]])
                .collect()
        } else {
            self.tangents
                .iter()
                .map(|&t| {
                    let v = pl.apply_vec(t);
                    // Plain sqrt: `hypot`'s overflow care costs several times more here.
                    let l = (v[0] * v[0] + v[1] * v[1]).sqrt().max(1e-12);
                    [v[0] / l, v[1] / l]
                })
                .collect()
        };
        (pts, tans)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grouping::verify::placed_bottle;

    #[test]
    fn the_outline_follows_drawn_lines_when_the_model_has_them() {
        let (_, mut m, _) = placed_bottle();
        let closed = Outline::of(&m, 40);
        assert_eq!(closed.points.len(), 40);
        // Two open strokes, 30 and 10 px long: 3 of every 4 points on the first, none on the
        // (undrawn) chord that would close them.
        m.lines = vec![
            vec![[0.0, 0.0], [30.0, 0.0]],
            vec![[0.0, 20.0], [0.0, 30.0]],
        ];
        let o = Outline::of(&m, 40);
        let on_first = o.points.iter().filter(|q| q[1] == 0.0).count();
        let on_second = o
            .points
            .iter()
            .filter(|q| q[0] == 0.0 && q[1] >= 20.0)
            .count();
        assert_eq!((on_first, on_second), (30, 10), "{:?}", o.points);
        assert_eq!(o.tangents[0], [1.0, 0.0]);
        assert_eq!(o.tangents[39], [0.0, 1.0]);
    }

    #[test]
    fn placed_tangents_are_the_unit_images_of_the_model_tangents() {
        let (_, m, pl) = placed_bottle();
        let o = Outline::of(&m, 60);
        for (aspect, theta) in [(1.0, 0.0), (1.0, 0.4), (1.0, -2.9), (1.2, 0.4), (0.8, -0.3)] {
            let pl = Placement {
                aspect,
                theta,
                ..pl
            };
            let (pts, tans) = o.place(&pl);
            for (i, (t, q)) in tans.iter().zip(&pts).enumerate() {
                // The image of the tangent, normalised, and the image point itself.
                let v = pl.apply_vec(o.tangents[i]);
                let l = v[0].hypot(v[1]);
                assert!((t[0] - v[0] / l).abs() < 1e-12 && (t[1] - v[1] / l).abs() < 1e-12);
                assert_eq!(*q, pl.apply(o.points[i]));
            }
        }
    }
}
