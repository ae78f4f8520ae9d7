//! Sect. 6: the candidates `x_j` of one particle's step: the center points inside the
//! motion model's `α` region around the predicted pose, each with its observation likelihood
//! `p(z | m, x_j) = C(c_{t−1}, x_j) M(x_j)` (eqs. 13-15) and its motion density, the best `K`.

use rustc_hash::FxHashMap as HashMap;

use super::proposal::{self, Candidate};
use super::{Particle, RunParams, Scene, motion};
use crate::model::PathPoint;
use crate::smoothness::{gauss, smoothness};

/// What one run's candidate searches read, and their buffers (allocated once per run).
pub(super) struct Search<'a> {
    scene: Scene<'a>,
    /// The model path walked, and the run's parameters (the filter's step reads them too).
    pub pts: &'a [PathPoint],
    k0: usize,
    pub p: RunParams<'a>,
    /// The motion density's gate (`α`, as a squared Mahalanobis distance).
    gate: f64,
    /// The last search's candidates.
    pub cands: Vec<Candidate>,
    gated: Vec<(f64, u32, f64)>,
    /// C(c1, c2) depends on the two centers only: computed once per pair and run.
    memo: HashMap<(u32, u32), f64>,
}

/// The motion model's prediction for a step: the mean `[x, y, r]` and the position and
/// radius sigmas.
#[derive(Debug, Clone, Copy)]
pub(super) struct Prediction {
    pub mean: [f64; 3],
    pub sigma_xy: f64,
    pub sigma_r: f64,
}

impl<'a> Search<'a> {
    pub fn new(scene: Scene<'a>, pts: &'a [PathPoint], k0: usize, p: RunParams<'a>) -> Self {
        Search {
            scene,
            pts,
            k0,
            p,
            gate: motion::gate(p.filter.alpha),
            cands: Vec::new(),
            gated: Vec::new(),
            memo: HashMap::default(),
        }
    }

    /// The candidates `x_j` of one particle for the step to model point `m` (from `pm`), into
    /// `self.cands`: center points inside the motion gate, their likelihood `C · M`
    /// (eqs. 13-15) and motion density, the best `K`. Returns the motion mean and its sigmas.
    pub fn candidates(&mut self, (m, pm): (usize, usize), part: &Particle) -> Prediction {
        let Search {
            scene,
            pts,
            k0,
            p,
            gate,
            cands,
            gated,
            memo,
        } = self;
        let (scene, pts, k0, p, gate) = (*scene, *pts, *k0, *p, *gate);
        let f = p.filter;
        let (prev_pose, prev_last) = if m < k0 && pm == k0 {
            part.anchor
        } else {
            (part.pose, part.last)
        };
        let fr = part.frame;
        let mean = motion::predict(prev_pose, &pts[pm], &pts[m], &fr);
        let unit = fr.scale * p.r_mean;
        let (sxy, sr) = (f.motion_sigma_xy * unit, f.motion_sigma_r * unit);
        cands.clear();
        let reach = gate.sqrt() * sxy;
        let r_reach = gate.sqrt() * sr;
        let (r0, r1) = (mean[2] - r_reach, mean[2] + r_reach);
        // Every center in the gate, by log of motion density times M (eq. 15); the two
        // exponentials are taken only for the 2K best, which alone get the costly smoothness.
        let s3 = f.sigma3 * unit;
        let inv_2s3 = 1.0 / (2.0 * s3 * s3);
        gated.clear();
        let prec = motion::precisions(sxy, sr);
        scene
            .index
            .near_r_xyr(mean[0], mean[1], reach, r0, r1, |j, xyr| {
                let d2 = motion::mahalanobis2_prec(xyr, mean, prec);
                if d2 < gate {
                    let dr = xyr[2] - mean[2];
                    gated.push((-0.5 * d2 - dr * dr * inv_2s3, j as u32, d2));
                }
            });
        let keep = 2 * f.k;
        if gated.len() > keep {
            gated.select_nth_unstable_by(keep - 1, |a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            gated.truncate(keep);
        }
        for &(_, j, d2) in gated.iter() {
            let c = &scene.centers[j as usize];
            cands.push(Candidate {
                center: Some(j),
                xyr: c.xyr(),
                likelihood: gauss(c.r - mean[2], s3),
                motion: motion::density(d2),
            });
        }
        if let Some(last) = prev_last {
            let c1 = &scene.centers[last as usize];
            for c in cands.iter_mut() {
                let j = c.center.expect("real candidate");
                let sm = *memo.entry((last, j)).or_insert_with(|| {
                    smoothness(scene.segments, c1, &scene.centers[j as usize], p.smoothness)
                });
                c.likelihood *= sm;
            }
        }
        proposal::keep_best(cands, f.k);
        Prediction {
            mean,
            sigma_xy: sxy,
            sigma_r: sr,
        }
    }
}
