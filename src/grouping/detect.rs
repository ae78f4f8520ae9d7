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

use super::elastic;
use super::support::SegmentGrid;
use super::verify::{self, Outline, Placement, Verdict};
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

/// An angle in `[-π, π)`.
pub(super) fn wrap(a: f64) -> f64 {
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

/// An axis rotation this close to upright (radians, 5°) makes the upright seed redundant.
const UPRIGHT_TOL: f64 = 0.087;

/// Seeds of the main path, best first, after non-maximum suppression.
fn seeds(fd: &FrameData<'_>, model: &ShapeModel, outline: &Outline, p: &Params) -> Vec<Seed> {
    let path = &model.paths[0];
    let plan = PathPlan::of(path);
    let pk = path.points[plan.k0];
    let range = scale_range(model, fd.height, p);
    let max_rot = p.filter.max_rotation_deg.to_radians();
    let model_angle = plan.tangent[1].atan2(plan.tangent[0]);
    let check = verify::Check::of(p);
    // `seeds_per_pair` seeds per source-segment pair: its centers at 1/(k+1) .. k/(k+1).
    let mut by_pair: std::collections::BTreeMap<[usize; 2], Vec<u32>> = Default::default();
    for (i, c) in fd.centers.iter().enumerate() {
        let s = c.r / pk.r.max(1e-6);
        if s >= range[0] && s <= range[1] {
            by_pair.entry(c.segs).or_default().push(i as u32);
        }
    }
    let mut out: Vec<Seed> = Vec::new();
    let k = p.detection.seeds_per_pair.max(1);
    let picks = by_pair.values().flat_map(|list| {
        let mut at: Vec<u32> = (1..=k).map(|j| list[j * list.len() / (k + 1)]).collect();
        at.dedup();
        at
    });
    for ci in picks {
        let c = &fd.centers[ci as usize];
        // The rotations the center's axis implies (either way along it), and upright.
        let mut thetas: Vec<f64> = [1.0, -1.0]
            .into_iter()
            .map(|sign: f64| wrap((sign * c.axis[1]).atan2(sign * c.axis[0]) - model_angle))
            .filter(|t| t.abs() <= max_rot)
            .collect();
        if p.detection.upright_seeds && thetas.iter().all(|t| t.abs() > UPRIGHT_TOL) {
            thetas.push(0.0);
        }
        for theta in thetas {
            let frame = Frame {
                scale: c.r / pk.r.max(1e-6),
                theta,
            };
            let pl = placement_at(frame, [pk.x, pk.y], c.pos);
            let verdict = verify::quick(fd.grid, outline, pl, &check);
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
    // Placements whole stretches of the skeleton vote for (`vote.rs`), as seeds at `k0`.
    for pl in super::vote::placements(fd.centers, model, range, p, p.detection.vote_seeds) {
        let frame = Frame {
            scale: pl.scale,
            theta: pl.theta,
        };
        let start = start_near(fd, plan, [pk.x, pk.y, pk.r], frame, &pl, p);
        let verdict = verify::quick(fd.grid, outline, pl, &check);
        out.push(Seed { start, verdict });
    }
    // Best first, ties by center, then as made (a stable sort's order, by an unstable sort
    // of small keys: thousands of seeds a frame, most never looked at again).
    let mut order: Vec<(f64, Option<u32>, u32)> = out
        .iter()
        .enumerate()
        .map(|(i, s)| (s.verdict.score, s.start.center, i as u32))
        .collect();
    order.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut kept: Vec<Seed> = Vec::new();
    for &(_, _, i) in &order {
        if kept.len() >= p.detection.starts {
            break;
        }
        let s = out[i as usize];
        let close = kept.iter().any(|k| {
            let (a, b) = (k.start.pose, s.start.pose);
            (0.7..1.43).contains(&(a[2] / b[2]))
                && closer_than([a[0] - b[0], a[1] - b[1]], 0.5 * a[2].min(b[2]))
        });
        if !close {
            kept.push(s);
        }
    }
    kept
}

/// Whether `|d| < h`, as `hypot` decides it, with a squared comparison away from the
/// boundary (the seeds' suppression makes this test for every pair of seeds).
fn closer_than(d: [f64; 2], h: f64) -> bool {
    let (d2, h2) = (d[0] * d[0] + d[1] * d[1], h * h);
    if d2 < h2 * (1.0 - 1e-9) {
        true
    } else if d2 > h2 * (1.0 + 1e-9) {
        false
    } else {
        d[0].hypot(d[1]) < h
    }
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
/// explains the outline better than its placement replaces it. The score of a hypothesis:
/// its elastic outline support above the clutter of its box (`clutter_power`), times the
/// share of its skeleton that center points back (`symmetry_weight`, the paper's local
/// symmetry; [`verify::skeleton_support`], a geometric mean over the paths), times
/// `1 − overshoot_weight × overshoot` (its backing segments running on past the outline,
/// [`verify::overshoot`]).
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
    let max_rot = check.max_rot;
    let coarse = Outline::of(model, (d.outline_points / 4).max(8))
        .with_rarity_weights(d.rarity_power, check.sin_tol);
    let v = |pl| verify::verify(fd.grid, &outline, pl, &check, None);
    let mut placed: Vec<(Seed, Verdict)> = seeds(fd, model, &coarse, p)
        .into_iter()
        .map(|s| (s, v(s.verdict.placement)))
        .collect();
    placed.sort_by(|a, b| b.1.score.total_cmp(&a.1.score));
    work.times.seeds_ms += lap(&mut mark);
    // Refine the best few placements only (the local search is costly).
    // Each from its own aspect and, when `refine_aspect` is above 1, also from that much
    // wider and narrower: a seed's aspect is the model's, and the local search seldom
    // walks far from it (mugs far wider than the drawn one).
    let a = d.refine_aspect.max(1.0);
    let aspects: &[f64] = if a > 1.0 { &[1.0, a, 1.0 / a] } else { &[1.0] };
    for (_, verdict) in placed.iter_mut().take(d.refine_top) {
        let start = verdict.placement;
        for &k in aspects {
            let pl = Placement {
                aspect: start.aspect * k,
                ..start
            };
            let r = verify::refine(fd.grid, &outline, pl, &check, d.refine_rounds);
            if k == 1.0 || r.score > verdict.score {
                *verdict = r;
            }
        }
    }
    // The walks start from the best placements by the final score's measure of the outline:
    // its support above clutter (`clutter_power`).
    let above_clutter = |v: &Verdict| (1.0 - v.clutter).clamp(0.0, 1.0).powf(d.clutter_power);
    let key = |v: &Verdict| v.score * above_clutter(v);
    placed.sort_by(|a, b| key(&b.1).total_cmp(&key(&a.1)));
    let boxes: Vec<[f64; 4]> = placed
        .iter()
        .map(|(_, v)| verify::bbox_of(&outline.place(&v.placement).0))
        .collect();
    let kept: Vec<usize> = greedy_nms(boxes.len(), d.walk_top, |k, i| {
        iou(&boxes[k], &boxes[i]) > d.nms_iou
    })
    .into_iter()
    .map(|(k, _)| k)
    .collect();
    let range = scale_range(model, fd.height, p);
    let main_plan = PathPlan::of(&model.paths[0]);
    let pk0 = model.paths[0].points[main_plan.k0];
    work.times.refine_ms += lap(&mut mark);
    let steps = &mut work.steps;
    let mut out = Vec::new();
    for (si, &i) in kept.iter().enumerate() {
        let (seed, mut verdict) = placed[i];
        let pl = verdict.placement;
        let frame = Frame {
            scale: pl.scale,
            theta: pl.theta,
        };
        // Walk from the verified placement, or from the seed's own center when the
        // placement did not move off it.
        let start = if pl == seed.verdict.placement {
            seed.start
        } else {
            start_near(fd, main_plan, [pk0.x, pk0.y, pk0.r], frame, &pl, p)
        };
        let main = walk(fd, model, 0, si, start, p, rng, observer, steps);
        let mut fit = main.fit;
        let mut walks = vec![(0usize, main)];
        for pi in 1..model.paths.len() {
            if let Some(w) = further_path(fd, model, pi, si, &fit, p, rng, observer, steps) {
                add_walk(&mut fit, &model.paths[pi], &w);
                walks.push((pi, w));
            }
        }
        work.times.walks_ms += lap(&mut mark);
        if let Some((scale, theta, t)) = fit.solve(0.0) {
            let walked = v(Placement {
                t,
                scale,
                aspect: 1.0,
                theta: theta.clamp(-max_rot, max_rot),
            });
            if (range[0]..=range[1]).contains(&scale) && walked.score > verdict.score {
                verdict = walked;
            }
        }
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
                &outline,
                &verdict.placement,
                &check,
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
        let bent = fit.bend(&outline, &verdict.placement, check.tol);
        let overshoot = verify::overshoot(fd.grid, &bent.pts, &bent.tans, bent.tau, check.sin_tol);
        // The elastic score is normalised by the headroom above clutter, `1 − c`; taken back
        // by `clutter_power` 1 it is the plain excess of support over clutter, so that a
        // placement in heavy clutter, whose support is the least telling, ranks lower.
        let score = (d.verify_weight * elastic + (1.0 - d.verify_weight) * quality)
            * (1.0 - d.symmetry_weight + d.symmetry_weight * sym)
            * (1.0 - d.overshoot_weight * overshoot).max(0.0)
            * above_clutter(&verdict);
        let mut detection = super::contour::detection(fd, model, &bent, &walks, &verdict, score, p);
        detection.evidence = super::Evidence {
            outline: verdict.score,
            elastic,
            support: verdict.support,
            clutter: verdict.clutter,
            walk: quality,
            symmetry: sym,
            scale: verdict.placement.scale,
            arcs: verify::arc_supports(fd.grid, &outline, &verdict.placement, &check),
            overshoot,
        };
        out.push(Hypothesis { detection, verdict });
        work.times.scoring_ms += lap(&mut mark);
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
    Some(walk(
        fd,
        model,
        pi,
        si,
        start_near(fd, plan, [pk.x, pk.y, pk.r], frame, &pl, p),
        p,
        rng,
        observer,
        steps,
    ))
}

/// The start at model point `pk` (`[x, y, r]`, index `plan.k0`) of a placement: on the
/// center point nearest to where the placement puts it, if one is within the motion gate,
/// else at the predicted pose itself.
fn start_near(
    fd: &FrameData<'_>,
    plan: PathPlan,
    pk: [f64; 3],
    frame: Frame,
    pl: &Placement,
    p: &Params,
) -> Start {
    let scale = frame.scale;
    let q = pl.apply([pk[0], pk[1]]);
    let pose = [q[0], q[1], scale * pk[2]];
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
    Start {
        model_index: plan.k0,
        center: best.map(|(_, j)| j),
        pose: best.map_or(pose, |(_, j)| fd.centers[j as usize].xyr()),
        frame,
    }
}

/// Intersection over union of two boxes.
pub fn iou(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    overlap(a, b).0
}

/// Intersection of two boxes over their union, and over the smaller box's area.
pub fn overlap(a: &[f64; 4], b: &[f64; 4]) -> (f64, f64) {
    let w = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let h = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = w * h;
    let area = |r: &[f64; 4]| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let union = area(a) + area(b) - inter;
    let smaller = area(a).min(area(b));
    (
        if union > 0.0 { inter / union } else { 0.0 },
        if smaller > 0.0 { inter / smaller } else { 0.0 },
    )
}

/// Whether a box is suppressed by a better one: IoU above `nms_iou`, or one box lying
/// within the other by more than `nms_containment` of its area (a placement on part of
/// the object, or one around it, is the same detection).
pub fn suppresses(better: &[f64; 4], other: &[f64; 4], d: &crate::params::DetectionParams) -> bool {
    let (iou, contained) = overlap(better, other);
    iou > d.nms_iou || contained > d.nms_containment
}

/// Greedy non-maximum suppression over `n` items sorted best first: at most `limit` items,
/// each kept unless `suppressed(kept, item)` holds for one already kept, and with each kept
/// item the items it was the first to suppress (the items past the limit that no kept one
/// suppresses are dropped).
fn greedy_nms(
    n: usize,
    limit: usize,
    suppressed: impl Fn(usize, usize) -> bool,
) -> Vec<(usize, Vec<usize>)> {
    let mut kept: Vec<(usize, Vec<usize>)> = Vec::new();
    for i in 0..n {
        match kept.iter().position(|(k, _)| suppressed(*k, i)) {
            Some(j) => kept[j].1.push(i),
            None if kept.len() < limit => kept.push((i, Vec::new())),
            None => {}
        }
    }
    kept
}

/// Greedy non-maximum suppression: best first, drop any a kept one `suppresses`, keep
/// at most `max_detections` scoring at least `min_score`. Each kept detection's box is then
/// the vote of the hypotheses it suppressed ([`vote_box`]): a giraffe's neck bent more than
/// the drawing's, or its legs spread wider, leaves rival placements of close score at
/// somewhat different scales; their consensus locates the animal better than either one.
/// The kept detection's score, segments and skeleton stay its own.
pub fn suppress(mut hyps: Vec<Detection>, p: &Params) -> Vec<Detection> {
    let d = &p.detection;
    hyps.retain(|h| h.score >= d.min_score);
    hyps.sort_by(|a, b| b.score.total_cmp(&a.score));
    let kept = greedy_nms(hyps.len(), d.max_detections, |k, i| {
        hyps[k].model == hyps[i].model && suppresses(&hyps[k].bbox, &hyps[i].bbox, d)
    });
    kept.into_iter()
        .map(|(k, rivals)| {
            let voters: Vec<Voter> = rivals
                .iter()
                .map(|&i| (hyps[i].bbox, hyps[i].score))
                .collect();
            let mut det = hyps[k].clone();
            det.bbox = vote_box(
                &det.bbox,
                det.score,
                &voters,
                d.box_vote_ratio,
                d.box_vote_iou,
            );
            det
        })
        .collect()
}

/// A suppressed hypothesis's box and score, as [`vote_box`] weighs it.
pub type Voter = ([f64; 4], f64);

/// Box voting: the mean of `kept` (scoring `score`) and of the `voters` (box, score) that
/// overlap it by IoU at least `min_iou` and score at least `ratio * score`, each weighted
/// by `s − ratio * score`. `ratio` 1 (or no such voter) leaves `kept` as it is.
pub fn vote_box(
    kept: &[f64; 4],
    score: f64,
    voters: &[Voter],
    ratio: f64,
    min_iou: f64,
) -> [f64; 4] {
    let floor = ratio * score;
    let own = score - floor;
    if ratio >= 1.0 || own <= 0.0 {
        return *kept;
    }
    let votes: Vec<&Voter> = voters
        .iter()
        .filter(|(b, s)| *s >= floor && overlap(kept, b).0 >= min_iou)
        .collect();
    if votes.is_empty() {
        return *kept;
    }
    let mut sum = kept.map(|v| v * own);
    let mut total = own;
    for (b, s) in votes {
        let w = s - floor;
        (0..4).for_each(|i| sum[i] += w * b[i]);
        total += w;
    }
    sum.map(|v| v / total)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlap_of_known_boxes() {
        let (iou, within) = overlap(&[0.0, 0.0, 10.0, 10.0], &[5.0, 0.0, 15.0, 10.0]);
        assert!((iou - 50.0 / 150.0).abs() < 1e-12);
        assert!((within - 0.5).abs() < 1e-12);
        // A small box inside a big one: low IoU, fully contained.
        let (iou, within) = overlap(&[0.0, 0.0, 10.0, 10.0], &[2.0, 2.0, 6.0, 6.0]);
        assert!((iou - 0.16).abs() < 1e-12);
        assert!((within - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_box_within_a_better_one_is_suppressed_unless_containment_is_off() {
        let mut d = Params::default().detection;
        d.nms_iou = 0.5;
        d.nms_containment = 0.8;
        let (big, small, apart) = (
            [0.0, 0.0, 10.0, 10.0],
            [2.0, 2.0, 6.0, 6.0],
            [20.0, 0.0, 30.0, 10.0],
        );
        assert!(suppresses(&big, &small, &d));
        assert!(suppresses(&small, &big, &d));
        assert!(!suppresses(&big, &apart, &d));
        d.nms_containment = 1.0;
        assert!(!suppresses(&big, &small, &d));
    }

    #[test]
    fn closer_than_agrees_with_hypot() {
        assert!(closer_than([3.0, 4.0], 5.0 + 1e-12));
        assert!(!closer_than([3.0, 4.0], 5.0));
        assert!(closer_than([0.0, 0.0], 1.0));
        assert!(!closer_than([0.0, 0.0], 0.0));
        assert!(!closer_than([10.0, 0.0], 9.0));
        for k in 0..1000 {
            let (x, y, h) = (
                k as f64 * 0.37 - 180.0,
                k as f64 * 0.11 - 50.0,
                k as f64 * 0.2,
            );
            assert_eq!(closer_than([x, y], h), x.hypot(y) < h, "{x} {y} {h}");
        }
    }

    #[test]
    fn a_kept_box_is_the_vote_of_the_close_rivals_it_suppressed() {
        let kept = [0.0, 0.0, 10.0, 10.0];
        // Ratio 0.8 of score 1.0: own weight 0.2; a rival at 0.9 weighs 0.1, one at 0.7 (below
        // the share) and one that overlaps too little (IoU 0.16) count for nothing.
        let rival = [3.0, 0.0, 13.0, 10.0];
        let weak = [0.0, 0.0, 20.0, 20.0];
        let inside = [2.0, 2.0, 6.0, 6.0];
        let voters = [(rival, 0.9), (weak, 0.7), (inside, 0.95)];
        let b = vote_box(&kept, 1.0, &voters, 0.8, 0.2);
        let want = [1.0, 0.0, 11.0, 10.0]; // (0.2 * kept + 0.1 * rival) / 0.3
        for i in 0..4 {
            assert!((b[i] - want[i]).abs() < 1e-12, "{b:?}");
        }
        // Ratio 1 turns voting off; with no IoU floor the small box inside votes too.
        assert_eq!(vote_box(&kept, 1.0, &voters, 1.0, 0.2), kept);
        let all = vote_box(&kept, 1.0, &voters, 0.8, 0.0);
        assert!((all[2] - (0.2 * 10.0 + 0.1 * 13.0 + 0.15 * 6.0) / 0.45).abs() < 1e-12);
    }

    #[test]
    fn suppress_keeps_the_best_box_moved_by_its_rivals_and_its_own_score() {
        let det = |bbox: [f64; 4], score: f64| Detection {
            model: "m".into(),
            score,
            bbox,
            segments: Vec::new(),
            skeleton: Vec::new(),
            evidence: Default::default(),
        };
        let mut p = Params::default();
        p.detection.box_vote_ratio = 0.8;
        p.detection.box_vote_iou = 0.2;
        let hyps = vec![
            det([3.0, 0.0, 13.0, 10.0], 0.9),
            det([0.0, 0.0, 10.0, 10.0], 1.0),
            det([50.0, 50.0, 60.0, 60.0], 0.5),
        ];
        let out = suppress(hyps.clone(), &p);
        assert_eq!(out.len(), 2);
        assert_eq!(out[0].score, 1.0);
        assert!((out[0].bbox[0] - 1.0).abs() < 1e-12, "{:?}", out[0].bbox);
        assert_eq!(out[1].bbox, [50.0, 50.0, 60.0, 60.0]);
        p.detection.box_vote_ratio = 1.0;
        assert_eq!(suppress(hyps, &p)[0].bbox, [0.0, 0.0, 10.0, 10.0]);
    }

    /// The seeds of the apple's outline placed upright in a 400x300 frame.
    fn apple_seeds(upright: bool) -> Vec<Seed> {
        apple_seeds_with(|d| d.upright_seeds = upright)
    }

    fn apple_seeds_with(tweak: impl FnOnce(&mut crate::params::DetectionParams)) -> Vec<Seed> {
        let mut p = Params::default();
        p.detection.vote_seeds = 0;
        tweak(&mut p.detection);
        let m = crate::model::build_builtin("apple", &p.model).unwrap();
        let truth = Placement {
            t: [120.0, 60.0],
            scale: 0.8,
            aspect: 1.0,
            theta: 0.0,
        };
        let segs = verify::placed_outline_segments(&m, &truth);
        let range = crate::centers::RadiusRange {
            min: 2.0,
            max: 200.0,
        };
        let cps = crate::centers::generate(&segs, &p.centers, range);
        let index = crate::centers::CenterIndex::new(&cps, 400, 300, 16.0);
        let grid = SegmentGrid::new(&segs, 400, 300, 16.0);
        let fd = FrameData {
            width: 400,
            height: 300,
            segments: &segs,
            centers: &cps,
            scene: Scene {
                segments: &segs,
                centers: &cps,
                index: &index,
            },
            grid: &grid,
        };
        seeds(&fd, &m, &Outline::of(&m, 50), &p)
    }

    #[test]
    fn each_pair_seeds_at_several_of_its_centers() {
        let one = apple_seeds_with(|d| d.seeds_per_pair = 1);
        let three = apple_seeds_with(|d| d.seeds_per_pair = 3);
        // More candidates: the best seed is at least as good, and some start elsewhere than
        // at a pair's middle center.
        let best = |v: &[Seed]| v.iter().map(|s| s.verdict.score).fold(0.0, f64::max);
        assert!(best(&three) >= best(&one));
        let middles: Vec<Option<u32>> = one.iter().map(|s| s.start.center).collect();
        assert!(
            three.iter().any(|s| !middles.contains(&s.start.center)),
            "all {} seeds start at middles",
            three.len()
        );
    }

    #[test]
    fn center_points_also_seed_upright_placements() {
        let (with, without) = (apple_seeds(true), apple_seeds(false));
        assert!(!without.is_empty());
        assert!(without.iter().all(|s| s.start.frame.theta != 0.0));
        assert!(with.iter().any(|s| s.start.frame.theta == 0.0));
        // The best seed of the upright apple fits its outline better with them.
        let best = |v: &[Seed]| v.iter().map(|s| s.verdict.score).fold(0.0, f64::max);
        assert!(
            best(&with) > best(&without),
            "{} <= {}",
            best(&with),
            best(&without)
        );
    }
}
