//! Starts, hypotheses and detections: where particle sets begin, how a walk becomes a scored
//! detection, and non-maximum suppression.
//!
//! Starts (the paper leaves them open): every center point whose radius fits the model's
//! start radius `R_{k0}` at some scale of the range, and whose local axis (its bisector) is
//! within `±max_rotation` of the model's skeleton direction at `k0`, is a seed. Seeds are
//! ranked by a cheap verification of the model outline placed by the seed alone (position,
//! scale `r / R_{k0}`, rotation from the axis), thinned by non-maximum suppression, and the
//! best `detection.starts` get a particle set. Further paths of a model start where the
//! first path's walk places them; several models get independent particle sets.

use rand_chacha::ChaCha8Rng;

use super::verify::{self, Outline, Placement, SegmentGrid, Verdict};
use super::{Detection, Observer, ParticleView, StepView};
use crate::centers::CenterPoint;
use crate::filter::motion::{Frame, SimilarityFit};
use crate::filter::{self, RunParams, Scene, Start, Walk};
use crate::model::{ModelPath, ShapeModel};
use crate::params::Params;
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
}

/// A seed: a start for the main path, and the verdict of the outline it places.
#[derive(Debug, Clone, Copy)]
struct Seed {
    start: Start,
    verdict: Verdict,
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI
}

/// The placement implied by a similarity frame that puts model point `m` at image point `x`.
fn placement_at(frame: Frame, m: [f64; 2], x: [f64; 2]) -> Placement {
    let mut pl = Placement {
        t: [0.0, 0.0],
        scale: frame.scale,
        aspect: 1.0,
        theta: frame.theta,
    };
    let v = pl.apply(m);
    pl.t = [x[0] - v[0], x[1] - v[1]];
    pl
}

/// The scale range (image pixels per model pixel) allowed by `detection.scale_min/max`.
pub fn scale_range(model: &ShapeModel, height: u32, p: &Params) -> [f64; 2] {
    let h = model.height.max(1e-6);
    [
        p.detection.scale_min * height as f64 / h,
        p.detection.scale_max * height as f64 / h,
    ]
}

/// Seeds of the main path, best first, after non-maximum suppression.
fn seeds(fd: &FrameData<'_>, model: &ShapeModel, outline: &Outline, p: &Params) -> Vec<Seed> {
    let path = &model.paths[0];
    let plan = PathPlan::of(path);
    let pk = path.points[plan.k0];
    let range = scale_range(model, fd.height, p);
    let max_rot = p.filter.max_rotation_deg.to_radians();
    let model_angle = plan.tangent[1].atan2(plan.tangent[0]);
    let sin_tol = p.detection.orientation_tolerance_deg.to_radians().sin();
    // One seed per source-segment pair: its middle center.
    let mut by_pair: std::collections::BTreeMap<[usize; 2], Vec<u32>> = Default::default();
    for (i, c) in fd.centers.iter().enumerate() {
        let s = c.r / pk.r.max(1e-6);
        if s >= range[0] && s <= range[1] {
            by_pair.entry(c.segs).or_default().push(i as u32);
        }
    }
    let mut out: Vec<Seed> = Vec::new();
    for list in by_pair.values() {
        let ci = list[list.len() / 2];
        let c = &fd.centers[ci as usize];
        for sign in [1.0, -1.0] {
            let axis_angle = (sign * c.axis[1]).atan2(sign * c.axis[0]);
            let theta = wrap(axis_angle - model_angle);
            if theta.abs() > max_rot {
                continue;
            }
            let frame = Frame {
                scale: c.r / pk.r.max(1e-6),
                theta,
            };
            let pl = placement_at(frame, [pk.x, pk.y], c.pos);
            let verdict =
                verify::quick(fd.grid, outline, pl, p.detection.verify_tolerance, sin_tol);
            out.push(Seed {
                start: Start {
                    model_index: plan.k0,
                    center: Some(ci),
                    pose: c.xyr(),
                    frame,
                },
                verdict,
            });
        }
    }
    out.sort_by(|a, b| {
        b.verdict
            .score
            .total_cmp(&a.verdict.score)
            .then(a.start.center.cmp(&b.start.center))
    });
    let mut kept: Vec<Seed> = Vec::new();
    for s in out {
        if kept.len() >= p.detection.starts {
            break;
        }
        let close = kept.iter().any(|k| {
            let (a, b) = (k.start.pose, s.start.pose);
            let ratio = a[2] / b[2];
            (a[0] - b[0]).hypot(a[1] - b[1]) < 0.5 * a[2].min(b[2]) && (0.7..1.43).contains(&ratio)
        });
        if !close {
            kept.push(s);
        }
    }
    kept
}

/// Runs one particle set and forwards its steps to the observer.
#[allow(clippy::too_many_arguments)]
fn walk(
    fd: &FrameData<'_>,
    model: &ShapeModel,
    path_index: usize,
    start_index: usize,
    start: Start,
    p: &Params,
    rng: &mut ChaCha8Rng,
    observer: &mut dyn Observer,
    steps: &mut usize,
) -> Walk {
    let path = &model.paths[path_index];
    let plan = PathPlan::of(path);
    let rp = RunParams {
        filter: &p.filter,
        smoothness: &p.smoothness,
        r_mean: plan.r_mean,
        scale_range: scale_range(model, fd.height, p),
    };
    let want = observer.wants_particles();
    if want {
        let placed: Vec<[f64; 3]> = filter::visiting_order(path.points.len(), start.model_index)
            .iter()
            .map(|&(m, _)| {
                let pl = placement_at(
                    start.frame,
                    [
                        path.points[start.model_index].x,
                        path.points[start.model_index].y,
                    ],
                    [start.pose[0], start.pose[1]],
                );
                let q = pl.apply([path.points[m].x, path.points[m].y]);
                [q[0], q[1], start.frame.scale * path.points[m].r]
            })
            .collect();
        observer.placed_path(&model.name, path_index, start_index, &placed);
    }
    let name = model.name.clone();
    let mut report = |r: filter::StepReport| {
        *steps += 1;
        if !want {
            return;
        }
        let particles: Vec<ParticleView> = r
            .walks
            .into_iter()
            .map(|(walk, weight)| ParticleView { walk, weight })
            .collect();
        observer.step(&StepView {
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
    filter::run(fd.scene, path, start, rp, rng, want, &mut report)
}

/// A scored hypothesis before non-maximum suppression.
#[derive(Debug, Clone)]
pub struct Hypothesis {
    pub detection: Detection,
    pub verdict: Verdict,
}

/// All hypotheses of one model on one frame (one per start), unsorted.
pub fn hypotheses(
    fd: &FrameData<'_>,
    model: &ShapeModel,
    p: &Params,
    rng: &mut ChaCha8Rng,
    observer: &mut dyn Observer,
    steps: &mut usize,
) -> Vec<Hypothesis> {
    let outline = Outline::of(model, p.detection.outline_points);
    let sin_tol = p.detection.orientation_tolerance_deg.to_radians().sin();
    let max_rot = p.filter.max_rotation_deg.to_radians();
    let mut pending = Vec::new();
    let coarse = Outline::of(model, (p.detection.outline_points / 4).max(8));
    for (si, seed) in seeds(fd, model, &coarse, p).into_iter().enumerate() {
        let main = walk(fd, model, 0, si, seed.start, p, rng, observer, steps);
        let mut fit = main.fit;
        let mut walks = vec![(0usize, main)];
        for pi in 1..model.paths.len() {
            if let Some(w) = further_path(fd, model, pi, si, &fit, p, rng, observer, steps) {
                add_walk(&mut fit, &model.paths[pi], &w);
                walks.push((pi, w));
            }
        }
        // The placement the walk implies, or (if it explains the outline worse) the one
        // the seed alone implied: a walk that wandered off must not lose a good start.
        let v = |pl| {
            verify::verify(
                fd.grid,
                &outline,
                pl,
                p.detection.verify_tolerance,
                sin_tol,
                None,
            )
        };
        let from_seed = v(seed.verdict.placement);
        let range = scale_range(model, fd.height, p);
        let verdict = match fit.solve(0.0) {
            Some((scale, theta, t)) => {
                let walked = v(Placement {
                    t,
                    scale,
                    aspect: 1.0,
                    theta: theta.clamp(-max_rot, max_rot),
                });
                let in_range = (range[0]..=range[1]).contains(&scale);
                if in_range && walked.score >= from_seed.score {
                    walked
                } else {
                    from_seed
                }
            }
            None => from_seed,
        };
        let quality = walks.iter().map(|(_, w)| w.quality).sum::<f64>() / walks.len() as f64;
        pending.push((verdict, quality, walks));
    }
    // Refine the best few placements only (the local search is the costly part).
    pending.sort_by(|a, b| b.0.score.total_cmp(&a.0.score));
    let mut out = Vec::new();
    for (rank, (verdict, quality, walks)) in pending.into_iter().enumerate() {
        let verdict = if rank < p.detection.refine_top {
            verify::refine(
                fd.grid,
                &outline,
                verdict.placement,
                p.detection.verify_tolerance,
                sin_tol,
                max_rot,
                p.detection.refine_rounds,
            )
        } else {
            verdict
        };
        let score =
            p.detection.verify_weight * verdict.score + (1.0 - p.detection.verify_weight) * quality;
        let detection = super::contour::detection(fd, model, &outline, &walks, &verdict, score, p);
        out.push(Hypothesis { detection, verdict });
    }
    out
}

/// Adds a walk's real steps to a fit.
fn add_walk(fit: &mut SimilarityFit, path: &ModelPath, w: &Walk) {
    for n in &w.nodes {
        if n.center.is_some() {
            let m = path.points[n.model_index as usize];
            fit.add([m.x, m.y], m.r, [n.pose[0], n.pose[1]], n.pose[2]);
        }
    }
}

/// Walks path `pi` from where the fit of the paths walked so far places its `k0`.
#[allow(clippy::too_many_arguments)]
fn further_path(
    fd: &FrameData<'_>,
    model: &ShapeModel,
    pi: usize,
    si: usize,
    fit: &SimilarityFit,
    p: &Params,
    rng: &mut ChaCha8Rng,
    observer: &mut dyn Observer,
    steps: &mut usize,
) -> Option<Walk> {
    let (scale, theta, t) = fit.solve(0.0)?;
    let path = &model.paths[pi];
    let plan = PathPlan::of(path);
    let pk = path.points[plan.k0];
    let frame = Frame { scale, theta };
    let pl = Placement {
        t,
        scale,
        aspect: 1.0,
        theta,
    };
    let q = pl.apply([pk.x, pk.y]);
    let pose = [q[0], q[1], scale * pk.r];
    // Start on the center nearest to the predicted pose, if one is close enough.
    let unit = scale * plan.r_mean;
    let (sxy, sr) = (
        p.filter.motion_sigma_xy * unit,
        p.filter.motion_sigma_r * unit,
    );
    let gate = filter::motion::gate(p.filter.alpha);
    let mut best: Option<(f64, u32)> = None;
    fd.scene.index.near(q[0], q[1], gate.sqrt() * sxy, |j| {
        let d2 = filter::motion::mahalanobis2(fd.centers[j].xyr(), pose, sxy, sr);
        if d2 < gate && best.is_none_or(|(b, _)| d2 < b) {
            best = Some((d2, j as u32));
        }
    });
    let start = Start {
        model_index: plan.k0,
        center: best.map(|(_, j)| j),
        pose: best.map_or(pose, |(_, j)| fd.centers[j as usize].xyr()),
        frame,
    };
    Some(walk(fd, model, pi, si, start, p, rng, observer, steps))
}

/// Intersection over union of two boxes.
pub fn iou(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let w = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let h = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = w * h;
    let area = |r: &[f64; 4]| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let union = area(a) + area(b) - inter;
    if union > 0.0 { inter / union } else { 0.0 }
}

/// Greedy non-maximum suppression: best first, drop any overlapping a kept one by more than
/// `nms_iou`, keep at most `max_detections` scoring at least `min_score`.
pub fn suppress(mut hyps: Vec<Detection>, p: &Params) -> Vec<Detection> {
    hyps.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut kept: Vec<Detection> = Vec::new();
    for h in hyps {
        if kept.len() >= p.detection.max_detections {
            break;
        }
        if h.score < p.detection.min_score {
            continue;
        }
        if kept
            .iter()
            .all(|k| k.model != h.model || iou(&k.bbox, &h.bbox) <= p.detection.nms_iou)
        {
            kept.push(h);
        }
    }
    kept
}
