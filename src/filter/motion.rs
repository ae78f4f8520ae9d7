//! Sect. 6: the motion model `p(x_t | x_{t−1}, u_t)`, a 3D Gaussian over `(x, y, r)` around
//! the point the model path predicts from the previous step.
//!
//! Invariance: the model step `P_t − P_{t−1}` (model pixels) is mapped into the image by the
//! particle's own similarity frame — scale `s` and rotation `θ` — so the walk does not depend
//! on where the object is or how large it is. The frame is re-estimated from the particle's
//! own walk after every step (a least-squares similarity fit of the walked centers to the
//! model points they matched, [`SimilarityFit`]); `θ` is clamped to `±max_rotation`, which is
//! what "tolerant to small rotation" means here. All standard deviations are fractions of
//! `s · R̄` (`R̄` the path's mean radius), so they scale with the object.

use crate::model::PathPoint;

/// A particle's similarity frame: image = `s R(θ) model + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub scale: f64,
    pub theta: f64,
}

impl Frame {
    /// Maps a model-space vector into the image.
    pub fn apply_vec(&self, v: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.theta.sin_cos();
        [
            self.scale * (c * v[0] - s * v[1]),
            self.scale * (s * v[0] + c * v[1]),
        ]
    }
}

/// Running sums of a least-squares similarity fit (Procrustes) from model points to image
/// points, and of radii; `Copy`, so a particle carries its own.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SimilarityFit {
    n: f64,
    sm: [f64; 2],
    sx: [f64; 2],
    smm: f64,
    s_dot: f64,
    s_cross: f64,
    sum_r: f64,
    sum_rm: f64,
}

impl SimilarityFit {
    /// Adds the pair (model point `m` with radius `rm`) -> (image point `x` with radius `r`).
    pub fn add(&mut self, m: [f64; 2], rm: f64, x: [f64; 2], r: f64) {
        self.n += 1.0;
        for k in 0..2 {
            self.sm[k] += m[k];
            self.sx[k] += x[k];
        }
        self.smm += m[0] * m[0] + m[1] * m[1];
        self.s_dot += m[0] * x[0] + m[1] * x[1];
        self.s_cross += m[0] * x[1] - m[1] * x[0];
        self.sum_r += r;
        self.sum_rm += rm;
    }

    /// Number of pairs added.
    pub fn count(&self) -> usize {
        self.n as usize
    }

    /// Scale from the radii alone: `Σ r / Σ R`.
    pub fn radius_scale(&self) -> Option<f64> {
        (self.sum_rm > 0.0).then(|| self.sum_r / self.sum_rm)
    }

    /// The least-squares similarity `(scale, θ, translation)`; `None` while the model points
    /// spread less than `min_spread` (RMS distance from their mean, model pixels).
    pub fn solve(&self, min_spread: f64) -> Option<(f64, f64, [f64; 2])> {
        if self.n < 2.0 {
            return None;
        }
        let mm = [self.sm[0] / self.n, self.sm[1] / self.n];
        let mx = [self.sx[0] / self.n, self.sx[1] / self.n];
        let var = self.smm - self.n * (mm[0] * mm[0] + mm[1] * mm[1]);
        if var <= self.n * min_spread * min_spread {
            return None;
        }
        let a = self.s_dot - self.n * (mm[0] * mx[0] + mm[1] * mx[1]);
        let b = self.s_cross - self.n * (mm[0] * mx[1] - mm[1] * mx[0]);
        let scale = a.hypot(b) / var;
        let theta = b.atan2(a);
        let (s, c) = theta.sin_cos();
        let t = [
            mx[0] - scale * (c * mm[0] - s * mm[1]),
            mx[1] - scale * (s * mm[0] + c * mm[1]),
        ];
        Some((scale, theta, t))
    }
}

/// Mean `[x, y, r]` of the motion model for the step from model point `from` to `to`, starting
/// at the image pose `prev`.
pub fn predict(prev: [f64; 3], from: &PathPoint, to: &PathPoint, frame: &Frame) -> [f64; 3] {
    let d = frame.apply_vec([to.x - from.x, to.y - from.y]);
    [prev[0] + d[0], prev[1] + d[1], frame.scale * to.r]
}

/// Squared Mahalanobis distance of `x` from `mean` under independent std. devs.
pub fn mahalanobis2(x: [f64; 3], mean: [f64; 3], sigma_xy: f64, sigma_r: f64) -> f64 {
    mahalanobis2_prec(x, mean, precisions(sigma_xy, sigma_r))
}

/// `(1/σ_xy², 1/σ_r²)`: taken once, they turn [`mahalanobis2_prec`] into multiplications
/// (a gate scan tests every center in the gate's box against one mean).
pub fn precisions(sigma_xy: f64, sigma_r: f64) -> [f64; 2] {
    [1.0 / (sigma_xy * sigma_xy), 1.0 / (sigma_r * sigma_r)]
}

/// [`mahalanobis2`] with the [`precisions`] given.
#[inline]
pub fn mahalanobis2_prec(x: [f64; 3], mean: [f64; 3], prec: [f64; 2]) -> f64 {
    let (dx, dy, dr) = (x[0] - mean[0], x[1] - mean[1], x[2] - mean[2]);
    (dx * dx + dy * dy) * prec[0] + dr * dr * prec[1]
}

/// The motion density relative to its peak, `exp(−d²/2)`; candidates need it above `α`, i.e.
/// `d² < −2 ln α` ([`gate`]).
pub fn density(d2: f64) -> f64 {
    (-0.5 * d2).exp()
}

/// The squared Mahalanobis radius where the relative density equals `alpha`.
pub fn gate(alpha: f64) -> f64 {
    -2.0 * alpha.max(1e-300).ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn similarity_fit_recovers_a_known_transform() {
        let (s, th, t) = (2.5, 0.3f64, [40.0, -7.0]);
        let (si, co) = th.sin_cos();
        let mut fit = SimilarityFit::default();
        for m in [[0.0, 0.0], [10.0, 0.0], [3.0, 8.0], [-4.0, 5.0]] {
            let x = [
                s * (co * m[0] - si * m[1]) + t[0],
                s * (si * m[0] + co * m[1]) + t[1],
            ];
            fit.add(m, 4.0, x, 10.0);
        }
        let (s2, th2, t2) = fit.solve(1.0).unwrap();
        assert!((s2 - s).abs() < 1e-9 && (th2 - th).abs() < 1e-9);
        assert!((t2[0] - t[0]).abs() < 1e-9 && (t2[1] - t[1]).abs() < 1e-9);
        assert!((fit.radius_scale().unwrap() - 2.5).abs() < 1e-12);
        assert!(fit.solve(100.0).is_none());
    }

    #[test]
    fn prediction_scales_and_rotates_the_model_step() {
        let from = PathPoint {
            x: 0.0,
            y: 0.0,
            r: 5.0,
        };
        let to = PathPoint {
            x: 0.0,
            y: 2.0,
            r: 6.0,
        };
        let f = Frame {
            scale: 2.0,
            theta: std::f64::consts::FRAC_PI_2,
        };
        let p = predict([10.0, 10.0, 10.0], &from, &to, &f);
        assert!((p[0] - 6.0).abs() < 1e-12 && (p[1] - 10.0).abs() < 1e-12 && p[2] == 12.0);
        assert!((density(gate(0.05)) - 0.05).abs() < 1e-12);
        assert_eq!(
            mahalanobis2([3.0, 4.0, 2.0], [0.0, 0.0, 0.0], 1.0, 2.0),
            26.0
        );
    }
}
