//! Starts (the paper leaves them open): every center point whose radius fits the model's
//! start radius `R_{k0}` at some scale of the range, and whose local axis (its bisector) is
//! within `±max_rotation` of the model's skeleton direction at `k0`, is a seed, and so is
//! every peak of the center points' votes ([`super::vote`]). Seeds are ranked by a cheap
//! verification of the model outline placed by the seed alone (position, scale `r / R_{k0}`,
//! rotation from the axis), thinned by non-maximum suppression, and the best
//! `detection.starts` go on to the full verification ([`super::detect::hypotheses`]).
//! That cheap verification is itself coarse to fine: every seed on an outline of
//! `detection.seed_prefilter_points` points first, the best `detection.seed_prefilter` share
//! of them on the seeds' outline.

use super::detect::{FrameData, PathPlan, scale_range, wrap};
use super::outline::Outline;
use super::verify::{self, Placement, Verdict};
use crate::filter::motion::Frame;
use crate::filter::{self, Start};
use crate::model::ShapeModel;
use crate::params::Params;

/// A seed: a start for the main path, and the verdict of the outline it places.
#[derive(Debug, Clone, Copy)]
pub(super) struct Seed {
    pub(super) start: Start,
    pub(super) verdict: Verdict,
}

/// The placement implied by a similarity frame that puts model point `m` at image point `x`.
pub(super) fn placement_at(frame: Frame, m: [f64; 2], x: [f64; 2]) -> Placement {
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

/// An axis rotation this close to upright (radians, 5°) makes the upright seed redundant.
const UPRIGHT_TOL: f64 = 0.087;

/// Seeds of the main path, best first, after non-maximum suppression: a seed at each of
/// `seeds_per_pair` center points of every symmetric pair ([`center_seeds`]) and at each
/// placement the skeleton's stretches vote for ([`super::vote`]), ranked coarse to fine
/// (`seed_prefilter`), then one start per stretch of a pair ([`suppressed`]).
pub(super) fn seeds(
    fd: &FrameData<'_>,
    model: &ShapeModel,
    outline: &Outline,
    p: &Params,
) -> Vec<Seed> {
    let path = &model.paths[0];
    let plan = PathPlan::of(path);
    let pk = path.points[plan.k0];
    let range = scale_range(model, fd.height, p);
    let check = verify::Check::of(p);
    // Coarse to fine: with a prefilter, seeds are verified on a tiny outline first.
    let d = &p.detection;
    let tiny = (d.seed_prefilter < 1.0).then(|| {
        Outline::of(model, d.seed_prefilter_points)
            .with_rarity_weights(d.rarity_power, check.sin_tol)
    });
    let first = tiny.as_ref().unwrap_or(outline);
    let quick = |pl| verify::quick(fd.grid, first, pl, &check);
    let mut out = center_seeds(fd, plan, pk, range, p, &quick);
    // Placements whole stretches of the skeleton vote for (`vote.rs`), as seeds at `k0`.
    for pl in super::vote::placements(fd.centers, model, range, p, d.vote_seeds) {
        let frame = Frame {
            scale: pl.scale,
            theta: pl.theta,
        };
        let start = start_near(fd, plan, [pk.x, pk.y, pk.r], frame, &pl, p);
        out.push(Seed {
            start,
            verdict: quick(pl),
        });
    }
    if tiny.is_some() {
        out = prefiltered(out, d.seed_prefilter, 4 * d.starts, |pl| {
            verify::quick(fd.grid, outline, pl, &check)
        });
    }
    suppressed(&out, p)
}

/// A seed at each of `seeds_per_pair` center points of every symmetric pair (at 1/(k+1) ..
/// k/(k+1) of its centers) whose radius puts the model in the scale `range`, at the
/// rotations the center's axis implies (either way along it) and upright
/// (`upright_seeds`), each ranked by `quick`.
fn center_seeds(
    fd: &FrameData<'_>,
    plan: PathPlan,
    pk: crate::model::PathPoint,
    range: [f64; 2],
    p: &Params,
    quick: &dyn Fn(Placement) -> Verdict,
) -> Vec<Seed> {
    let max_rot = p.filter.max_rotation_deg.to_radians();
    let model_angle = plan.tangent[1].atan2(plan.tangent[0]);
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
            out.push(Seed {
                start: Start {
                    model_index: plan.k0,
                    center: Some(ci),
                    pose: c.xyr(),
                    frame,
                },
                verdict: quick(pl),
            });
        }
    }
    out
}

/// The best `starts` of `seeds`, one per stretch of a symmetric pair: a seed whose start
/// disk lies within `seed_nms_distance` of the smaller radius of a better one's, radii
/// within `seed_nms_radius_ratio`, is dropped.
fn suppressed(seeds: &[Seed], p: &Params) -> Vec<Seed> {
    // Best first, ties by center, then as made (a stable sort's order, by an unstable sort
    // of small keys: thousands of seeds a frame, most never looked at again).
    let mut order: Vec<(f64, Option<u32>, u32)> = seeds
        .iter()
        .enumerate()
        .map(|(i, s)| (s.verdict.score, s.start.center, i as u32))
        .collect();
    order.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let ratio = p.detection.seed_nms_radius_ratio;
    let alike = 1.0 / ratio..ratio;
    let reach = p.detection.seed_nms_distance;
    let mut kept: Vec<Seed> = Vec::new();
    for &(_, _, i) in &order {
        if kept.len() >= p.detection.starts {
            break;
        }
        let s = seeds[i as usize];
        let close = kept.iter().any(|k| {
            let (a, b) = (k.start.pose, s.start.pose);
            alike.contains(&(a[2] / b[2]))
                && closer_than([a[0] - b[0], a[1] - b[1]], reach * a[2].min(b[2]))
        });
        if !close {
            kept.push(s);
        }
    }
    kept
}

/// The best `share` of `seeds` by their (tiny outline's) verdicts, at least `min_keep`,
/// re-verified by `verify` (the seeds' outline), in their order as made.
fn prefiltered(
    seeds: Vec<Seed>,
    share: f64,
    min_keep: usize,
    verify: impl Fn(Placement) -> Verdict,
) -> Vec<Seed> {
    let keep = ((seeds.len() as f64 * share).ceil() as usize)
        .max(min_keep)
        .min(seeds.len());
    // The `keep` best by a total order (score, then as made): a selection, not a sort.
    let mut order: Vec<usize> = (0..seeds.len()).collect();
    if keep > 0 && keep < order.len() {
        order.select_nth_unstable_by(keep - 1, |&a, &b| {
            seeds[b]
                .verdict
                .score
                .total_cmp(&seeds[a].verdict.score)
                .then(a.cmp(&b))
        });
        order.truncate(keep);
    }
    order.sort_unstable();
    order
        .into_iter()
        .map(|i| Seed {
            verdict: verify(seeds[i].verdict.placement),
            ..seeds[i]
        })
        .collect()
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

/// The start at model point `pk` (`[x, y, r]`, index `plan.k0`) of a placement: on the
/// center point nearest to where the placement puts it, if one is within the motion gate,
/// else at the predicted pose itself.
pub(super) fn start_near(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::Scene;
    use crate::grouping::support::SegmentGrid;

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

    /// The seeds of the apple's outline placed upright in a 400x300 frame.
    fn apple_seeds(upright: bool) -> Vec<Seed> {
        apple_seeds_with(|d| d.upright_seeds = upright)
    }

    /// The apple model and its outline's segments, placed upright in a 400x300 frame.
    fn apple_scene(p: &Params) -> (crate::model::ShapeModel, Vec<crate::segments::Segment>) {
        let m = crate::model::build_builtin("apple", &p.model).unwrap();
        let truth = Placement {
            t: [120.0, 60.0],
            scale: 0.8,
            aspect: 1.0,
            theta: 0.0,
        };
        let segs = verify::placed_outline_segments(&m, &truth);
        (m, segs)
    }

    fn apple_seeds_with(tweak: impl FnOnce(&mut crate::params::DetectionParams)) -> Vec<Seed> {
        let mut p = Params::default();
        p.detection.vote_seeds = 0;
        tweak(&mut p.detection);
        let (m, segs) = apple_scene(&p);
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
            colour: None,
        };
        seeds(&fd, &m, &Outline::of(&m, 50), &p)
    }

    #[test]
    fn the_prefilter_keeps_the_best_share_in_order_and_verifies_it_again() {
        let seed = |x: f64, score: f64| Seed {
            start: Start {
                model_index: 0,
                center: None,
                pose: [x, 0.0, 1.0],
                frame: Frame {
                    scale: 1.0,
                    theta: 0.0,
                },
            },
            verdict: Verdict {
                placement: Placement {
                    t: [x, 0.0],
                    scale: 1.0,
                    aspect: 1.0,
                    theta: 0.0,
                },
                support: score,
                clutter: 0.0,
                score,
            },
        };
        let scores = [0.1, 0.9, 0.3, 0.8, 0.2, 0.7, 0.4, 0.6];
        let all: Vec<Seed> = scores
            .iter()
            .enumerate()
            .map(|(i, &s)| seed(i as f64, s))
            .collect();
        // The second verification's score: ten times the seed's position.
        let base = all[0].verdict;
        let again = |pl: Placement| Verdict {
            score: 10.0 * pl.t[0],
            ..base
        };
        let kept = prefiltered(all.clone(), 0.5, 2, again);
        let at: Vec<f64> = kept.iter().map(|s| s.start.pose[0]).collect();
        assert_eq!(
            at,
            [1.0, 3.0, 5.0, 7.0],
            "the four best (0.9, 0.8, 0.7, 0.6), as made"
        );
        assert!(
            kept.iter()
                .all(|s| s.verdict.score == 10.0 * s.start.pose[0])
        );
        // At least `min_keep`, at most all.
        assert_eq!(prefiltered(all.clone(), 0.1, 3, again).len(), 3);
        assert_eq!(prefiltered(all, 0.5, 20, again).len(), 8);
    }

    #[test]
    fn prefiltered_seeds_carry_the_seeds_outline_verdict_and_keep_the_best() {
        let full = apple_seeds_with(|d| d.seed_prefilter = 1.0);
        let pre = apple_seeds_with(|d| d.seed_prefilter = 0.25);
        assert!(!pre.is_empty());
        // The clean apple's best seed survives the tiny outline's ranking, with the score
        // of the seeds' outline.
        let best = |v: &[Seed]| v.iter().map(|s| s.verdict.score).fold(0.0, f64::max);
        assert_eq!(best(&pre), best(&full));
        let p = Params::default();
        let (m, segs) = apple_scene(&p);
        let grid = SegmentGrid::new(&segs, 400, 300, 16.0);
        let coarse = Outline::of(&m, 50);
        for s in &pre {
            let v = verify::quick(&grid, &coarse, s.verdict.placement, &verify::Check::of(&p));
            assert_eq!(v.score, s.verdict.score);
        }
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
