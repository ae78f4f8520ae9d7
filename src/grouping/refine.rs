//! Refinement of a placement (beyond the paper): a local search over the model's translation,
//! scale, aspect and rotation that maximises the verification score ([`super::verify`]). A
//! seed places the model only roughly (from a vote's bin or one center point's radius and
//! axis, [`super::seeds`]); the search fits the whole outline to the segments around it.

use super::outline::Outline;
use super::support::SegmentGrid;
use super::verify::{Check, Placement, Verdict, bbox_of, verify};

/// Local search (coordinate ascent with shrinking steps) over translation, scale, aspect and
/// rotation, maximising the verification score; `rounds` halvings of the initial steps.
pub fn refine(
    grid: &SegmentGrid<'_>,
    outline: &Outline,
    start: Placement,
    check: &Check,
    rounds: usize,
) -> Verdict {
    let max_rot = check.max_rot;
    let mut best = verify(grid, outline, start, check, None);
    let clutter = Some(best.clutter);
    let (pts, _) = outline.place(&start);
    let b = bbox_of(&pts);
    let size = (b[2] - b[0]).hypot(b[3] - b[1]);
    let mut step = [0.04 * size, 0.04 * size, 0.06, 0.06, 0.04];
    // Placements already verified: none of them can beat the best any more (the best only
    // rises, and each was taken when it did), so a sweep after a move, the move back onto
    // the placement a move just left (the same but for rounding), and the last sweep of a
    // round skip the neighbours they saw before. A few dozen a search: a list suffices.
    let mut seen: Vec<Placement> = vec![start];
    for _ in 0..rounds {
        let mut improved = true;
        while improved {
            improved = false;
            for (k, &st) in step.iter().enumerate() {
                for sign in [-1.0, 1.0] {
                    let mut pl = best.placement;
                    let d = sign * st;
                    match k {
                        0 => pl.t[0] += d,
                        1 => pl.t[1] += d,
                        // Scale stays within 1.5x of the start: a collapsing outline would
                        // find "support" on a single segment.
                        2 => {
                            pl.scale =
                                (pl.scale * d.exp()).clamp(start.scale / 1.5, start.scale * 1.5)
                        }
                        3 => {
                            pl.aspect = (pl.aspect * d.exp())
                                .clamp(1.0 / check.max_aspect, check.max_aspect)
                        }
                        _ => pl.theta = (pl.theta + d).clamp(-max_rot, max_rot),
                    }
                    if seen.iter().any(|q| q.near(&pl)) {
                        continue;
                    }
                    seen.push(pl);
                    let v = verify(grid, outline, pl, check, clutter);
                    if v.score > best.score + 1e-9 {
                        best = v;
                        improved = true;
                    }
                }
            }
        }
        step.iter_mut().for_each(|s| *s /= 2.0);
    }
    // The final score takes the clutter of the final box.
    verify(grid, outline, best.placement, check, None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grouping::verify::{placed_bottle, placed_outline_segments};

    #[test]
    fn refinement_climbs_from_a_displaced_placement_and_keeps_a_true_one() {
        let (p, m, truth) = placed_bottle();
        let segs = placed_outline_segments(&m, &truth);
        let grid = SegmentGrid::new(&segs, 400, 300, 16.0);
        let outline = Outline::of(&m, 200);
        let check = Check::of(&p);
        let at_truth = verify(&grid, &outline, truth, &check, None).score;
        // From the true placement the local search has nowhere better to go.
        let kept = refine(&grid, &outline, truth, &check, 3);
        assert!(
            (kept.score - at_truth).abs() < 1e-9,
            "{} against {at_truth}",
            kept.score
        );
        assert_eq!(kept.placement, truth);
        // Displaced by 4 px and 3 px (the tolerance is 3% of the box diagonal, 6.7 px): the
        // search climbs (it is a pattern search; it need not reach the truth itself).
        let off = Placement {
            t: [truth.t[0] + 4.0, truth.t[1] - 3.0],
            ..truth
        };
        let before = verify(&grid, &outline, off, &check, None).score;
        let r = refine(&grid, &outline, off, &check, 3);
        assert!(before < 0.5 * at_truth, "before {before}, truth {at_truth}");
        assert!(
            r.score > before + 0.15,
            "refined {}, before {before}",
            r.score
        );
        // No rounds: the start, verified as it is.
        let same = refine(&grid, &outline, off, &check, 0);
        assert_eq!(same.placement, off);
        assert!((same.score - before).abs() < 1e-12);
        // The test that lets a sweep skip the move back onto the placement it left.
        let back = Placement {
            t: [off.t[0] - 0.3 + 0.3, off.t[1]],
            scale: off.scale * (-0.06f64).exp() * 0.06f64.exp(),
            ..off
        };
        assert!(off.near(&back));
        assert!(!off.near(&Placement { theta: 1e-6, ..off }));
    }
}
