//! Placements voted for by center points (beyond the paper): a generalised Hough transform
//! over the model's skeleton paths.
//!
//! The paper starts its walk at one end of a path and leaves open where. A center point `c`
//! with radius `r` and local axis direction `a` could be any point `k` of any model path
//! whose maximal disk fits at some scale: `s = r / R_k`, rotation `θ = a − φ_k` (φ_k the
//! path's direction at `k`, either sign of the axis, `|θ| ≤ max_rotation`). Each such
//! reading places the model's box centre at `c + s R(θ) (m_ref − m_k)`. On the object, the
//! readings of its many center points agree; in clutter they scatter. The peaks of these
//! votes, binned in position (relative to the placed size) and log-scale, are placements
//! that whole stretches of the skeleton agree on: seeds for the particle filter that do not
//! depend on a single symmetric pair being present at the start point.

use rustc_hash::FxHashMap as HashMap;

use super::detect::wrap;
use super::verify::Placement;
use crate::centers::CenterPoint;
use crate::model::ShapeModel;
use crate::params::Params;

/// One model path point as a voter reads it: offset to the reference point, radius, angle.
struct Reading {
    /// `m_ref − m_k` (model pixels).
    offset: [f64; 2],
    r: f64,
    phi: f64,
    /// `(cos φ_k, sin φ_k)`.
    u: [f64; 2],
}

/// Sums of the votes that fell in one bin.
#[derive(Debug, Clone, Copy, Default)]
struct Bin {
    w: f64,
    x: f64,
    y: f64,
    ls: f64,
    sin: f64,
    cos: f64,
}

/// A reading within the rotation bound either way along a center's axis has
/// `|cos(axis − φ)| ≥ cos(max_rotation)`: this bound on the dot product of the two unit
/// directions rules most readings out before the exact wrapped-angle test (the margin covers
/// rounding; no bound from a right angle on).
fn min_cos(max_rot: f64) -> f64 {
    if max_rot < std::f64::consts::FRAC_PI_2 {
        max_rot.cos() - 1e-9
    } else {
        f64::NEG_INFINITY
    }
}

fn readings(model: &ShapeModel) -> Vec<Reading> {
    let mref = [model.width / 2.0, model.height / 2.0];
    let mut out = Vec::new();
    for path in &model.paths {
        let pts = &path.points;
        let n = pts.len();
        if n < 3 {
            continue;
        }
        for k in 1..n - 1 {
            let (a, b) = (pts[k - 1], pts[k + 1]);
            let phi = (b.y - a.y).atan2(b.x - a.x);
            out.push(Reading {
                offset: [mref[0] - pts[k].x, mref[1] - pts[k].y],
                r: pts[k].r.max(1e-6),
                phi,
                u: [phi.cos(), phi.sin()],
            });
        }
    }
    out
}

/// The `n` strongest placements of `model` the center points vote for, strongest first,
/// each a local maximum of the vote sums over its 3x3x3 neighbourhood of bins. `range` is
/// the scale range (image pixels per model pixel).
pub fn placements(
    centers: &[CenterPoint],
    model: &ShapeModel,
    range: [f64; 2],
    p: &Params,
    n: usize,
) -> Vec<Placement> {
    if n == 0 || centers.is_empty() {
        return Vec::new();
    }
    let d = &p.detection;
    let max_rot = p.filter.max_rotation_deg.to_radians();
    let reads = readings(model);
    let lstep = d.vote_scale_step.ln();
    let l0 = range[0].max(1e-9).ln();
    // Position bins are `vote_cell` of the placed model's height at the bin's scale.
    let cell_at = |sb: i64| d.vote_cell * model.height * (l0 + (sb as f64 + 0.5) * lstep).exp();
    // The cell of every scale bin the range spans, computed once (not once per vote).
    let top = ((range[1].max(1e-9).ln() - l0) / lstep).floor().max(0.0) as i64 + 1;
    let cells: Vec<f64> = (0..=top).map(cell_at).collect();
    let cell_of = |sb: i64| match usize::try_from(sb).ok().and_then(|i| cells.get(i)) {
        Some(&c) => c,
        None => cell_at(sb),
    };
    let mut bins: HashMap<(i64, i64, i64), Bin> = HashMap::default();
    let min_cos = min_cos(max_rot);
    for c in centers {
        let axis = c.axis[1].atan2(c.axis[0]);
        for rd in &reads {
            let s = c.r / rd.r;
            if s < range[0]
                || s > range[1]
                || (c.axis[0] * rd.u[0] + c.axis[1] * rd.u[1]).abs() < min_cos
            {
                continue;
            }
            // The readings within the rotation bound (either way along the axis); the scale
            // bin only for a reading that votes.
            let thetas = [0.0, std::f64::consts::PI].map(|flip| wrap(axis + flip - rd.phi));
            if thetas.iter().all(|t| t.abs() > max_rot) {
                continue;
            }
            let ls = s.ln();
            let sb = ((ls - l0) / lstep).floor() as i64;
            let cell = cell_of(sb);
            for theta in thetas {
                if theta.abs() > max_rot {
                    continue;
                }
                let (sn, cs) = theta.sin_cos();
                let o = rd.offset;
                let x = c.pos[0] + s * (cs * o[0] - sn * o[1]);
                let y = c.pos[1] + s * (sn * o[0] + cs * o[1]);
                let key = (sb, (x / cell).floor() as i64, (y / cell).floor() as i64);
                let b = bins.entry(key).or_default();
                b.w += 1.0;
                b.x += x;
                b.y += y;
                b.ls += ls;
                b.sin += sn;
                b.cos += cs;
            }
        }
    }
    // Neighbourhood sums; a bin is a peak when no neighbour's sum is larger (ties: by key).
    let neighbourhood = |k: (i64, i64, i64)| {
        let mut acc = Bin::default();
        for ds in -1..=1 {
            for dx in -1..=1 {
                for dy in -1..=1 {
                    if let Some(b) = bins.get(&(k.0 + ds, k.1 + dx, k.2 + dy)) {
                        acc.w += b.w;
                        acc.x += b.x;
                        acc.y += b.y;
                        acc.ls += b.ls;
                        acc.sin += b.sin;
                        acc.cos += b.cos;
                    }
                }
            }
        }
        acc
    };
    let mut keys: Vec<(i64, i64, i64)> = bins.keys().copied().collect();
    keys.sort_unstable();
    let sums: HashMap<(i64, i64, i64), Bin> = keys.iter().map(|&k| (k, neighbourhood(k))).collect();
    let mut peaks: Vec<((i64, i64, i64), Bin)> = keys
        .iter()
        .filter(|&&k| {
            let w = sums[&k].w;
            (-1..=1).all(|ds| {
                (-1..=1).all(|dx| {
                    (-1..=1).all(|dy| {
                        let q = (k.0 + ds, k.1 + dx, k.2 + dy);
                        q == k || sums.get(&q).is_none_or(|b| b.w < w || (b.w == w && q > k))
                    })
                })
            })
        })
        .map(|&k| (k, sums[&k]))
        .collect();
    peaks.sort_by(|a, b| b.1.w.total_cmp(&a.1.w).then(a.0.cmp(&b.0)));
    let mref = [model.width / 2.0, model.height / 2.0];
    peaks
        .into_iter()
        .take(n)
        .map(|(_, b)| {
            let scale = (b.ls / b.w).exp();
            let theta = b.sin.atan2(b.cos);
            let mut pl = Placement {
                t: [0.0, 0.0],
                scale,
                aspect: 1.0,
                theta,
            };
            let v = pl.apply(mref);
            pl.t = [b.x / b.w - v[0], b.y / b.w - v[1]];
            pl
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::centers::{self, RadiusRange};
    use crate::model;

    /// The dot-product bound never rules out a reading the exact test keeps, at the bound
    /// itself included, and does rule out some of those beyond it.
    #[test]
    fn the_dot_bound_keeps_every_reading_within_the_rotation_bound() {
        for max_deg in [5.0f64, 30.0, 60.0, 89.0] {
            let max_rot = max_deg.to_radians();
            let bound = min_cos(max_rot);
            let (mut kept, mut out) = (0, 0);
            for i in 0..3600 {
                let axis = -std::f64::consts::PI + i as f64 * std::f64::consts::TAU / 3600.0;
                // Readings at, just inside and just outside the bound, and spread around.
                for phi in [
                    axis - max_rot,
                    axis + max_rot + std::f64::consts::PI,
                    axis + max_rot * (1.0 - 1e-12),
                    0.3 * i as f64,
                ] {
                    let exact = [0.0, std::f64::consts::PI]
                        .iter()
                        .any(|flip| wrap(axis + flip - phi).abs() <= max_rot);
                    let dot = (axis.cos() * phi.cos() + axis.sin() * phi.sin()).abs();
                    if exact {
                        assert!(dot >= bound, "axis {axis}, phi {phi}, max {max_deg}°");
                        kept += 1;
                    } else if dot < bound {
                        out += 1;
                    }
                }
            }
            assert!(
                kept > 0 && out > 0,
                "{max_deg}°: {kept} kept, {out} ruled out"
            );
        }
        assert_eq!(min_cos(std::f64::consts::FRAC_PI_2), f64::NEG_INFINITY);
    }

    /// Center points of the model's own outline, drawn as segments at a known placement,
    /// vote for that placement first.
    #[test]
    fn the_outline_votes_for_its_own_placement() {
        let p = Params::default();
        let m = model::build_builtin("bottle", &p.model).unwrap();
        let truth = Placement {
            t: [120.0, 40.0],
            scale: 0.8,
            aspect: 1.0,
            theta: 0.1,
        };
        let segs = super::super::verify::placed_outline_segments(&m, &truth);
        let cps = centers::generate(
            &segs,
            &p.centers,
            RadiusRange {
                min: 2.0,
                max: 200.0,
            },
        );
        assert!(!cps.is_empty());
        let best = placements(&cps, &m, [0.2, 3.0], &p, 3);
        assert!(!best.is_empty());
        let mref = [m.width / 2.0, m.height / 2.0];
        let (want, got) = (truth.apply(mref), best[0].apply(mref));
        let size = truth.scale * m.height;
        assert!(
            (want[0] - got[0]).hypot(want[1] - got[1]) < 0.1 * size,
            "centre {got:?}, want {want:?}"
        );
        assert!(
            (best[0].scale / truth.scale - 1.0).abs() < 0.15,
            "{:?}",
            best[0]
        );
        assert!((best[0].theta - truth.theta).abs() < 0.15, "{:?}", best[0]);
    }
}
