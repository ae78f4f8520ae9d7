//! Hypotheses: how the seeds' placements are verified and refined, where particle sets
//! begin and how a walk becomes a scored detection (Sects. 3 to 6 and beyond).
//!
//! The main path's particle sets start from the best verified placements ([`super::seeds`]);
//! further paths of a model start where the first path's walk places them; several models
//! get independent particle sets.
use rand_chacha::ChaCha8Rng;

use super::elastic;
use super::nms::{greedy_nms, iou};
use super::outline::Outline;
use super::seeds::{Seed, placement_at, seeds, start_near};
use super::support::SegmentGrid;
use super::verify::{self, Placement, Verdict};
use super::{Detection, Observer, ParticleView, StepView};
use crate::centers::CenterPoint;
use crate::filter::motion::{Frame, SimilarityFit};
use crate::filter::{self, RunParams, Scene, Start, Walk};
use crate::model::{ModelPath, ShapeModel};
use crate::params::{DetectionParams, Params};
use crate::segments::Segment;

/// Where and how a path is walked: its start point `k0`, the skeleton direction there and
/// the path's mean radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPlan {
    pub k0: usize,
    pub tangent: [f64; 2],
    pub r_mean: f64,
}

impl PathPlan {
    /// `k0`: the point of largest radius in the middle 80% of the path where the path runs
    /// straight (turning less than 20° over ±3 points), so the skeleton direction at the
    /// start is well defined (not at a junction); the direction is taken over those points.
    pub fn of(path: &ModelPath) -> Self {
        let pts = &path.points;
        let n = pts.len();
        let w = 3.min(n / 2).max(1);
        let dir = |a: usize, b: usize| {
            let (dx, dy) = (pts[b].x - pts[a].x, pts[b].y - pts[a].y);
            let l = (dx * dx + dy * dy).sqrt().max(1e-12);
            [dx / l, dy / l]
        };
        let straight = |k: usize| {
            if k < w || k + w >= n {
                return false;
            }
            let (u, v) = (dir(k - w, k), dir(k, k + w));
            u[0] * v[0] + u[1] * v[1] > 20f64.to_radians().cos()
        };
        let (lo, hi) = (n / 10, (n - n / 10).max(n / 10 + 1).min(n));
        let best = |cands: &mut dyn Iterator<Item = usize>| {
            cands.max_by(|&a, &b| pts[a].r.total_cmp(&pts[b].r).then(b.cmp(&a)))
        };
        let k0 = best(&mut (lo..hi).filter(|&k| straight(k)))
            .or_else(|| best(&mut (lo..hi)))
            .unwrap_or(0);
        let tangent = dir(k0.saturating_sub(w), (k0 + w).min(n - 1));
        let r_mean = pts.iter().map(|p| p.r).sum::<f64>() / n as f64;
        PathPlan {
            k0,
            tangent,
            r_mean: r_mean.max(1e-6),
        }
    }
}

/// Everything the detector needs about one frame.
pub struct FrameData<'a> {
    pub width: u32,
    pub height: u32,
    pub segments: &'a [Segment],
    pub centers: &'a [CenterPoint],
    pub scene: Scene<'a>,
    pub grid: &'a SegmentGrid<'a>,
    /// The frame's colour image, when it has one (the trace weighs edges by the colours
    /// they separate, `detection.trace_colour`).
    pub colour: Option<&'a image::RgbImage>,
}

/// An angle in `[-π, π)`.
pub(super) fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI
}

/// The scale range (image pixels per model pixel) allowed by `detection.scale_min/max`.
pub fn scale_range(model: &ShapeModel, height: u32, p: &Params) -> [f64; 2] {
    let h = model.height.max(1e-6);
    [
        p.detection.scale_min * height as f64 / h,
        p.detection.scale_max * height as f64 / h,
    ]
}

/// One model's particle sets on one frame: what every walk reads, the seeded generator the
/// sets draw from in turn, the observer their steps go to and the count of those steps.
struct Walker<'w, 'a> {
    fd: &'w FrameData<'a>,
    model: &'w ShapeModel,
    p: &'w Params,
    rng: &'w mut ChaCha8Rng,
    observer: &'w mut dyn Observer,
    steps: &'w mut usize,
}

impl Walker<'_, '_> {
    /// Runs one particle set on path `path_index` (for the frame's start `start_index`)
    /// and forwards its steps to the observer.
    fn walk(&mut self, path_index: usize, start_index: usize, start: Start) -> Walk {
        let (fd, model, p) = (self.fd, self.model, self.p);
        let path = &model.paths[path_index];
        let plan = PathPlan::of(path);
        let rp = RunParams {
            filter: &p.filter,
            smoothness: &p.smoothness,
            r_mean: plan.r_mean,
            scale_range: scale_range(model, fd.height, p),
        };
        let want = self.observer.wants_particles();
        if want {
            let placed = placed_path(path, &start);
            self.observer
                .placed_path(&model.name, path_index, start_index, &placed);
        }
        let name = model.name.clone();
        let mut report = |r: filter::StepReport| {
            *self.steps += 1;
            if !want {
                return;
            }
            let particles: Vec<ParticleView> = r
                .walks
                .into_iter()
                .map(|(walk, weight)| ParticleView { walk, weight })
                .collect();
            self.observer.step(&StepView {
                model: &name,
                path: path_index,
                start: start_index,
                step: r.step,
                particles: &particles,
                n_eff: r.n_eff,
                candidates: r.candidates,
                resampled: r.resampled,
            });
        };
        filter::run(fd.scene, path, start, rp, self.rng, want, &mut report)
    }

    /// Walks the model's paths from a verified placement (`start`: the walk's index among the
    /// image's starts, its seed and the placement's verdict): the main path from the seed's own
    /// center when the placement did not move off it (else from a center point near where the
    /// placement puts the path's start), each further path where the paths walked so far place
    /// it. Returns the walks (with their path indices) and the verdict, replaced by that of the
    /// similarity the walks imply (fitted at the placement's aspect) when it verifies better
    /// and lies in the scale range.
    fn walks_from(
        &mut self,
        outline: &Outline,
        check: &verify::Check,
        (si, seed, mut verdict): (usize, Seed, Verdict),
    ) -> (Vec<(usize, Walk)>, Verdict) {
        let (fd, model, p) = (self.fd, self.model, self.p);
        let pl = verdict.placement;
        let main_plan = PathPlan::of(&model.paths[0]);
        let pk0 = model.paths[0].points[main_plan.k0];
        let frame = Frame {
            scale: pl.scale,
            theta: pl.theta,
        };
        let start = if pl == seed.verdict.placement {
            seed.start
        } else {
            start_near(fd, main_plan, [pk0.x, pk0.y, pk0.r], frame, &pl, p)
        };
        let main = self.walk(0, si, start);
        let mut fit = main.fit;
        let mut walks = vec![(0usize, main)];
        for pi in 1..model.paths.len() {
            if let Some(w) = self.further_path(pi, si, &fit) {
                add_walk(&mut fit, &model.paths[pi], &w, 1.0);
                walks.push((pi, w));
            }
        }
        // The walks fit a similarity; the aspect is the one the placement's refinement found,
        // so the similarity is fitted to the model points stretched by it.
        let aspect = verdict.placement.aspect;
        let mut stretched = SimilarityFit::default();
        for (pi, w) in &walks {
            add_walk(&mut stretched, &model.paths[*pi], w, aspect);
        }
        let range = scale_range(model, fd.height, p);
        if let Some((scale, theta, t)) = stretched.solve(0.0)
            && (range[0]..=range[1]).contains(&scale)
        {
            let walked = verify::verify(
                fd.grid,
                outline,
                Placement {
                    t,
                    scale,
                    aspect,
                    theta: theta.clamp(-check.max_rot, check.max_rot),
                },
                check,
                None,
            );
            if walked.score > verdict.score {
                verdict = walked;
            }
        }
        (walks, verdict)
    }

    /// Walks path `pi` from where the fit of the paths walked so far places its `k0`.
    fn further_path(&mut self, pi: usize, si: usize, fit: &SimilarityFit) -> Option<Walk> {
        let (scale, theta, t) = fit.solve(0.0)?;
        let path = &self.model.paths[pi];
        let plan = PathPlan::of(path);
        let pk = path.points[plan.k0];
        let frame = Frame { scale, theta };
        let pl = Placement {
            t,
            scale,
            aspect: 1.0,
            theta,
        };
        let start = start_near(self.fd, plan, [pk.x, pk.y, pk.r], frame, &pl, self.p);
        Some(self.walk(pi, si, start))
    }
}

/// The disks `(x, y, r)` of `path` as `start` places it, in the walk's visiting order.
fn placed_path(path: &ModelPath, start: &Start) -> Vec<[f64; 3]> {
    let k = start.model_index;
    let pl = placement_at(
        start.frame,
        [path.points[k].x, path.points[k].y],
        [start.pose[0], start.pose[1]],
    );
    filter::visiting_order(path.points.len(), k)
        .iter()
        .map(|&(m, _)| {
            let q = pl.apply([path.points[m].x, path.points[m].y]);
            [q[0], q[1], start.frame.scale * path.points[m].r]
        })
        .collect()
}

/// What the detector did on a frame so far: filter steps and the stages' wall time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Work {
    pub steps: usize,
    pub times: super::StageTimes,
}

/// Milliseconds since `*mark`, which moves on to now: consecutive stages time themselves
/// with one clock reading each.
fn lap(mark: &mut std::time::Instant) -> f64 {
    let now = std::time::Instant::now();
    let ms = (now - *mark).as_secs_f64() * 1e3;
    *mark = now;
    ms
}

/// A scored hypothesis before non-maximum suppression.
#[derive(Debug, Clone)]
pub struct Hypothesis {
    pub detection: Detection,
    pub verdict: Verdict,
}

/// All hypotheses of one model on one frame, unsorted.
///
/// The seeds' placements are verified first (and the best `refine_top` refined), since
/// the outline's verification is what ranks hypotheses across images; then the particle
/// filter walks the skeleton only from the `walk_top` best placements left after
/// non-maximum suppression, grouping their contours (Sects. 3 to 6). A walk whose fit
/// explains the outline better than its placement replaces it. Each is then scored
/// (`score`).
pub fn hypotheses(
    fd: &FrameData<'_>,
    model: &ShapeModel,
    p: &Params,
    rng: &mut ChaCha8Rng,
    observer: &mut dyn Observer,
    work: &mut Work,
) -> Vec<Hypothesis> {
    let mut mark = std::time::Instant::now();
    let d = &p.detection;
    let check = verify::Check::of(p);
    let outline =
        Outline::of(model, d.outline_points).with_rarity_weights(d.rarity_power, check.sin_tol);
    let coarse = Outline::of(model, (d.outline_points / 4).max(8))
        .with_rarity_weights(d.rarity_power, check.sin_tol);
    let mut placed: Vec<(Seed, Verdict)> = seeds(fd, model, &coarse, p)
        .into_iter()
        .map(|s| {
            (
                s,
                verify::verify(fd.grid, &outline, s.verdict.placement, &check, None),
            )
        })
        .collect();
    placed.sort_by(|a, b| b.1.score.total_cmp(&a.1.score));
    work.times.seeds_ms += lap(&mut mark);
    refine_best(fd.grid, &outline, &check, d, &mut placed);
    let kept = walk_starts(&outline, d, &mut placed);
    work.times.refine_ms += lap(&mut mark);
    let mut out = Vec::new();
    let mut walker = Walker {
        fd,
        model,
        p,
        rng,
        observer,
        steps: &mut work.steps,
    };
    for (si, &i) in kept.iter().enumerate() {
        let (seed, verdict) = placed[i];
        let (walks, verdict) = walker.walks_from(&outline, &check, (si, seed, verdict));
        work.times.walks_ms += lap(&mut mark);
        out.push(score(fd, model, &outline, &check, &walks, verdict, p));
        work.times.scoring_ms += lap(&mut mark);
    }
    out
}

/// Refines the best `refine_top` placements in place (the local search is costly), each
/// from its own aspect and, when `refine_aspect` is above 1, also from that much wider and
/// narrower: a seed's aspect is the model's, and the local search seldom walks far from it
/// (mugs far wider than the drawn one).
fn refine_best(
    grid: &SegmentGrid<'_>,
    outline: &Outline,
    check: &verify::Check,
    d: &DetectionParams,
    placed: &mut [(Seed, Verdict)],
) {
    let a = d.refine_aspect.max(1.0);
    let aspects: &[f64] = if a > 1.0 { &[1.0, a, 1.0 / a] } else { &[1.0] };
    for (_, verdict) in placed.iter_mut().take(d.refine_top) {
        let start = verdict.placement;
        for &k in aspects {
            let pl = Placement {
                aspect: start.aspect * k,
                ..start
            };
            let r = super::refine::refine(grid, outline, pl, check, d.refine_rounds);
            if k == 1.0 || r.score > verdict.score {
                *verdict = r;
            }
        }
    }
}

/// The final score's measure of a placement's outline alone: its support above clutter,
/// `(1 − clutter)^clutter_power` times its verification score.
fn above_clutter(v: &Verdict, d: &DetectionParams) -> f64 {
    (1.0 - v.clutter).clamp(0.0, 1.0).powf(d.clutter_power)
}

/// Sorts `placed` by the final score's measure of the outline (support above clutter) and
/// returns the indices of the `walk_top` best left after non-maximum suppression: the
/// placements the walks start from.
fn walk_starts(
    outline: &Outline,
    d: &DetectionParams,
    placed: &mut [(Seed, Verdict)],
) -> Vec<usize> {
    let key = |v: &Verdict| v.score * above_clutter(v, d);
    placed.sort_by(|a, b| key(&b.1).total_cmp(&key(&a.1)));
    let boxes: Vec<[f64; 4]> = placed
        .iter()
        .map(|(_, v)| verify::bbox_of(&outline.place(&v.placement).0))
        .collect();
    greedy_nms(boxes.len(), d.walk_top, |k, i| {
        iou(&boxes[k], &boxes[i]) > d.nms_iou
    })
    .into_iter()
    .map(|(k, _)| k)
    .collect()
}

/// Scores a walked hypothesis and groups its contour. The score: its elastic outline
/// support above the clutter of its box (`clutter_power`), times the share of its skeleton
/// that center points back (`symmetry_weight`, the paper's local symmetry;
/// [`verify::skeleton_support`], a geometric mean over the paths), times
/// `1 − overshoot_weight × overshoot` (its backing segments running on past the outline,
/// [`verify::overshoot`]).
fn score(
    fd: &FrameData<'_>,
    model: &ShapeModel,
    outline: &Outline,
    check: &verify::Check,
    walks: &[(usize, Walk)],
    verdict: Verdict,
    p: &Params,
) -> Hypothesis {
    let d = &p.detection;
    let quality = walks.iter().map(|(_, w)| w.quality).sum::<f64>() / walks.len() as f64;
    let sym = verify::skeleton_support(
        fd.centers,
        fd.scene.index,
        model,
        &verdict.placement,
        check.sin_tol,
    );
    let fit = if d.elastic_reach > 0.0 {
        elastic::elastic_fit(
            fd.grid,
            outline,
            &verdict.placement,
            check,
            verdict.clutter,
            &elastic::Elastic::of(d),
        )
    } else {
        elastic::ElasticFit {
            score: verdict.score,
            shifts: Vec::new(),
        }
    };
    let elastic = fit.score;
    // Outline evidence times symmetry evidence: an outline backed by edges that do not
    // also face each other across the skeleton (Sect. 4) is most likely clutter.
    // The elastically bent outline's backing segments, and how far they run past it.
    let bent = fit.bend(outline, &verdict.placement, check.tol);
    let overshoot = verify::overshoot(fd.grid, &bent.pts, &bent.tans, bent.tau, check.sin_tol);
    // The elastic score is normalised by the headroom above clutter, `1 − c`; taken back
    // by `clutter_power` 1 it is the plain excess of support over clutter, so that a
    // placement in heavy clutter, whose support is the least telling, ranks lower.
    let score = (d.verify_weight * elastic + (1.0 - d.verify_weight) * quality)
        * (1.0 - d.symmetry_weight + d.symmetry_weight * sym)
        * (1.0 - d.overshoot_weight * overshoot).max(0.0)
        * above_clutter(&verdict, d);
    let mut detection = super::contour::detection(fd, model, &bent, walks, &verdict, score, p);
    detection.evidence = super::Evidence {
        outline: verdict.score,
        elastic,
        support: verdict.support,
        clutter: verdict.clutter,
        walk: quality,
        symmetry: sym,
        scale: verdict.placement.scale,
        arcs: verify::arc_supports(fd.grid, outline, &verdict.placement, check),
        overshoot,
        // Set after non-maximum suppression, when the frame's colours are known.
        region: 0.0,
    };
    Hypothesis { detection, verdict }
}

/// Adds a walk's real steps to a fit, the model points stretched by `aspect` as a
/// [`Placement`] stretches them (x by `aspect`, y by `1 / aspect`).
fn add_walk(fit: &mut SimilarityFit, path: &ModelPath, w: &Walk, aspect: f64) {
    for n in &w.nodes {
        if n.center.is_some() {
            let m = path.points[n.model_index as usize];
            fit.add(
                [aspect * m.x, m.y / aspect],
                m.r,
                [n.pose[0], n.pose[1]],
                n.pose[2],
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::tree::TNode;
    use crate::model::PathPoint;

    /// A walk that visits every point of `path` on the disk `placement` puts it on, but for
    /// a gap step (no center, a pose off the placement) at the third point.
    fn walk_on(path: &ModelPath, placement: &Placement) -> Walk {
        let nodes = path
            .points
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let q = if k == 2 {
                    [0.0, 0.0]
                } else {
                    placement.apply([m.x, m.y])
                };
                TNode {
                    center: (k != 2).then_some(k as u32),
                    pose: [q[0], q[1], placement.scale * m.r],
                    model_index: k as u32,
                    parent: k.checked_sub(1).map(|p| p as u32),
                }
            })
            .collect();
        Walk {
            nodes,
            fit: SimilarityFit::default(),
            frame: Frame {
                scale: placement.scale,
                theta: placement.theta,
            },
            quality: 1.0,
            real_steps: path.points.len() - 1,
        }
    }

    #[test]
    fn a_walk_fitted_at_its_placements_aspect_gives_that_placement_back() {
        let path = ModelPath {
            points: [
                (0.0, 0.0),
                (10.0, 5.0),
                (99.0, 99.0),
                (20.0, 30.0),
                (-5.0, 40.0),
            ]
            .iter()
            .map(|&(x, y)| PathPoint { x, y, r: 6.0 })
            .collect(),
        };
        let placed = Placement {
            t: [120.0, 80.0],
            scale: 1.7,
            aspect: 1.2,
            theta: 0.3,
        };
        let walk = walk_on(&path, &placed);
        let mut stretched = SimilarityFit::default();
        add_walk(&mut stretched, &path, &walk, placed.aspect);
        let (scale, theta, t) = stretched.solve(0.0).expect("spread points");
        assert!((scale - placed.scale).abs() < 1e-9, "{scale}");
        assert!((theta - placed.theta).abs() < 1e-9, "{theta}");
        assert!((t[0] - placed.t[0]).abs() < 1e-9 && (t[1] - placed.t[1]).abs() < 1e-9);
        // At aspect 1 the same walk is fitted by another similarity, which misplaces it.
        let mut plain = SimilarityFit::default();
        add_walk(&mut plain, &path, &walk, 1.0);
        let (s1, th1, t1) = plain.solve(0.0).expect("spread points");
        let off = Placement {
            t: t1,
            scale: s1,
            aspect: 1.0,
            theta: th1,
        };
        let worst = path
            .points
            .iter()
            .map(|m| {
                let (a, b) = (off.apply([m.x, m.y]), placed.apply([m.x, m.y]));
                (a[0] - b[0]).hypot(a[1] - b[1])
            })
            .fold(0.0, f64::max);
        assert!(worst > 2.0, "{worst}");
    }
}
