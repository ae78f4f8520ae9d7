//! Sect. 4: geometric construction of center points (candidate skeleton points) from pairs of
//! line segments; [`CenterIndex`] answers "center points near (x, y)".
//!
//! For two sample points `p1 ∈ S1`, `p2 ∈ S2` the center `c(p1, p2)` is the midpoint of the
//! projections `p1'`, `p2'` of `p1`, `p2` onto the bisector `B` of the angle `∠(Qp1, Qp2)` at
//! the lines' intersection `Q`, each projected orthogonally to its own segment's direction.
//! With `u_i` the unit vector from `Q` towards `p_i`, `t_i = |p_i − Q|` and `θ = ∠(u1, u2)`,
//! the projection of `p_i` lies at distance `s_i = t_i / cos(θ/2)` from `Q` along
//! `b = (u1 + u2)/|u1 + u2|`, so `c = Q + b (s1 + s2)/2` and the quality is
//! `e = |p1' − c| = |s1 − s2| / 2`. Parallel segments: `c = (p1 + p2)/2` and `e` is half the
//! offset of `p1`, `p2` along the common direction (the same construction's limit).
//!
//! Since `e ≤ T_e` means `|t1 − t2| ≤ 2 T_e cos(θ/2) ≤ 2 T_e`, the partners of one sample
//! point are found in closed form: only the samples of `S2` in that band are visited, so the
//! cost is linear (not quadratic) in the samples of a pair.

mod index;

pub use index::CenterIndex;

use crate::params::CenterParams;
use crate::segments::Segment;

/// One center point (Sect. 4) with everything the filter needs about it (Sects. 5, 6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CenterPoint {
    /// Position `c` (pixels).
    pub pos: [f64; 2],
    /// Radius of the disk: mean distance from `c` to its two source points.
    pub r: f64,
    /// Quality `e` (pixels): 0 when both segments are tangent to the disk.
    pub e: f64,
    /// Indices of the source segments `(S1, S2)` in the frame's segment list.
    pub segs: [usize; 2],
    /// Source points `p1 ∈ S1`, `p2 ∈ S2`.
    pub src: [[f64; 2]; 2],
    /// Unit direction of the local symmetry axis (the bisector `B`; sign arbitrary).
    pub axis: [f64; 2],
}

impl CenterPoint {
    /// As `[x, y, r]`.
    pub fn xyr(&self) -> [f64; 3] {
        [self.pos[0], self.pos[1], self.r]
    }

    /// `V_i = p_i − c` (Sect. 5), for `i` in 0, 1.
    pub fn v(&self, i: usize) -> [f64; 2] {
        [self.src[i][0] - self.pos[0], self.src[i][1] - self.pos[1]]
    }
}

/// Which radii matter: centers outside `[min, max]` are not generated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadiusRange {
    pub min: f64,
    pub max: f64,
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn norm(a: [f64; 2]) -> f64 {
    // Plain sqrt: `hypot`'s overflow care costs several times more in the hot loops.
    (a[0] * a[0] + a[1] * a[1]).sqrt()
}

/// Equidistant samples of a segment of length `len` with step close to `eps`, both
/// endpoints included.
fn samples(len: f64, eps: f64) -> (usize, f64) {
    let n = ((len / eps).round() as usize).max(1);
    (n, len / n as f64)
}

/// A segment's length and unit direction, as [`Segment::length`] and [`Segment::direction`]
/// give them: computed once per segment, not once per pair.
#[derive(Debug, Clone, Copy)]
struct Extent {
    len: f64,
    dir: [f64; 2],
}

impl Extent {
    fn of(s: &Segment) -> Self {
        Extent {
            len: s.length(),
            dir: s.direction(),
        }
    }
}

/// `floor(v)` by truncation (exact for `|v| < 2^63`, `NaN` kept): the baseline x86-64
/// target has no rounding instruction, and `f64::floor` is a library call there.
#[inline]
pub(crate) fn floor(v: f64) -> f64 {
    let t = v as i64 as f64;
    if v.is_nan() || v.abs() >= 9.2e18 {
        v.floor()
    } else if t > v {
        t - 1.0
    } else {
        t
    }
}

/// `v as usize` for a non-negative `v` (`floor` by truncation; the grids' cell indices), through
/// `i64`: one instruction where `as usize` takes several, the same value below 2^63 and
/// beyond every grid's size above it.
#[inline]
pub(crate) fn trunc_index(v: f64) -> usize {
    v as i64 as usize
}

/// `floor(v) as i64` without the float round trip: `as` saturates (and takes `NaN` to 0)
/// as it does on [`floor`]'s value.
#[inline]
pub(crate) fn floor_i64(v: f64) -> i64 {
    let t = v as i64;
    if t as f64 > v { t.saturating_sub(1) } else { t }
}

/// `v.round() as i64` (halves away from zero) without the library call `round` is on the
/// baseline x86-64 target: the fraction `v − trunc(v)` is exact, so it is compared with one
/// half as the library does. `as` saturates (and takes `NaN` to 0) as it does on `round`'s
/// value.
#[inline]
pub(crate) fn round_i64(v: f64) -> i64 {
    let t = v as i64;
    let f = v - t as f64;
    // Without branches: the fraction is a coin toss to the predictor.
    t.saturating_add((f >= 0.5) as i64)
        .saturating_sub((f <= -0.5) as i64)
}

/// `ceil(v)`, as [`floor`].
#[inline]
pub(crate) fn ceil(v: f64) -> f64 {
    -floor(-v)
}

/// Distance between two segments (smallest distance of any endpoint to the other segment, or
/// 0 if they cross): used to skip pairs that cannot share a disk of the allowed radius.
pub fn segment_gap(s: &Segment, t: &Segment) -> f64 {
    let crossing = {
        let d1 = cross(sub(s.b, s.a), sub(t.a, s.a));
        let d2 = cross(sub(s.b, s.a), sub(t.b, s.a));
        let d3 = cross(sub(t.b, t.a), sub(s.a, t.a));
        let d4 = cross(sub(t.b, t.a), sub(s.b, t.a));
        d1 * d2 < 0.0 && d3 * d4 < 0.0
    };
    if crossing {
        return 0.0;
    }
    point_segment_distance(s.a, t)
        .min(point_segment_distance(s.b, t))
        .min(point_segment_distance(t.a, s))
        .min(point_segment_distance(t.b, s))
}

/// `d_e(p, S)`: Euclidean distance from a point to a segment (Sect. 5).
pub fn point_segment_distance(p: [f64; 2], s: &Segment) -> f64 {
    norm(sub(p, s.at(s.project(p).clamp(0.0, 1.0))))
}

/// The center point of two sample points `p1` on a line of direction `d1` and `p2` on a line
/// of direction `d2` (Sect. 4, Fig. 2). `None` when a point lies on the lines' intersection.
/// Returns the center, its quality `e` and the bisector's direction.
///
/// Two lines meeting at a right angle at the origin: the projections of `p1 = (4, 0)` and
/// `p2 = (0, 6)` onto the bisector lie `4√2` and `6√2` from the corner, so the center is
/// their midpoint `(5, 5)` (a disk of radius 5 touching both lines) and `e = √2`:
///
/// ```
/// use contour_grouping::centers::center_of;
///
/// let (c, e, b) = center_of([4.0, 0.0], [1.0, 0.0], [0.0, 6.0], [0.0, 1.0], 1e-3).unwrap();
/// assert!((c[0] - 5.0).abs() < 1e-9 && (c[1] - 5.0).abs() < 1e-9);
/// assert!((e - 2f64.sqrt()).abs() < 1e-9);
/// assert!((b[0] - b[1]).abs() < 1e-9); // the bisector of the right angle
///
/// // Parallel lines: the midpoint of the sample points.
/// let (c, e, _) = center_of([3.0, 0.0], [1.0, 0.0], [3.0, 8.0], [1.0, 0.0], 1e-3).unwrap();
/// assert_eq!((c, e), ([3.0, 4.0], 0.0));
/// ```
pub fn center_of(
    p1: [f64; 2],
    d1: [f64; 2],
    p2: [f64; 2],
    d2: [f64; 2],
    parallel_sin: f64,
) -> Option<([f64; 2], f64, [f64; 2])> {
    let sin = cross(d1, d2);
    if sin.abs() <= parallel_sin {
        // Parallel: c = (p1 + p2)/2; p1', p2' are the feet on the midline along d1.
        let c = [(p1[0] + p2[0]) / 2.0, (p1[1] + p2[1]) / 2.0];
        let e = dot(sub(p1, p2), d1).abs() / 2.0;
        return Some((c, e, d1));
    }
    // Q = p1 + a d1 with (Q − p2) × d2 = 0.
    let a = cross(sub(p2, p1), d2) / sin;
    let q = [p1[0] + a * d1[0], p1[1] + a * d1[1]];
    let (w1, w2) = (sub(p1, q), sub(p2, q));
    let (t1, t2) = (norm(w1), norm(w2));
    if t1 <= 1e-9 || t2 <= 1e-9 {
        return None;
    }
    let u1 = [w1[0] / t1, w1[1] / t1];
    let u2 = [w2[0] / t2, w2[1] / t2];
    let bsum = [u1[0] + u2[0], u1[1] + u2[1]];
    let bl = norm(bsum);
    if bl <= 1e-9 {
        return None; // p1, p2 on opposite rays of one line: no wedge
    }
    let b = [bsum[0] / bl, bsum[1] / bl];
    let half_cos = dot(b, u1);
    let (s1, s2) = (t1 / half_cos, t2 / half_cos);
    let s = (s1 + s2) / 2.0;
    Some(([q[0] + s * b[0], q[1] + s * b[1]], (s1 - s2).abs() / 2.0, b))
}

/// All center points of a set of segments (Sect. 4) with `e ≤ T_e` and radius in `range`.
///
/// Only pairs whose gap is at most `2 range.max` and whose wedge opening is at most
/// `max_wedge_deg` are considered ("pairs that can matter": a disk of the allowed size can
/// touch both, and they face each other rather than continue each other around a corner).
pub fn generate(segments: &[Segment], p: &CenterParams, range: RadiusRange) -> Vec<CenterPoint> {
    let mut out = Vec::new();
    let boxes: Vec<[f64; 4]> = segments
        .iter()
        .map(|s| {
            [
                s.a[0].min(s.b[0]),
                s.a[1].min(s.b[1]),
                s.a[0].max(s.b[0]),
                s.a[1].max(s.b[1]),
            ]
        })
        .collect();
    let extents: Vec<Extent> = segments.iter().map(Extent::of).collect();
    let reach = 2.0 * range.max;
    for i in 0..segments.len() {
        for j in i + 1..segments.len() {
            let (bi, bj) = (boxes[i], boxes[j]);
            if bj[0] > bi[2] + reach
                || bi[0] > bj[2] + reach
                || bj[1] > bi[3] + reach
                || bi[1] > bj[3] + reach
            {
                continue;
            }
            let gap = segment_gap(&segments[i], &segments[j]);
            if gap > reach {
                continue;
            }
            // Departure (scale invariance): the sample step grows with the disk the pair
            // can hold (about gap / 2), and T_e with it, so a large object does not yield
            // quadratically more center points than a small one.
            let step = p.epsilon.max(p.epsilon_rel * gap / 2.0);
            pair_centers(segments, &extents, [i, j], p, step, range, &mut out);
        }
    }
    out
}

/// The center points of one pair `[i, j]`, `(S_i, S_j)`, sampled every `step` pixels (T_e
/// scaled by `step / epsilon`), appended to `out`.
fn pair_centers(
    segments: &[Segment],
    extents: &[Extent],
    [i, j]: [usize; 2],
    p: &CenterParams,
    step: f64,
    range: RadiusRange,
    out: &mut Vec<CenterPoint>,
) {
    let t_e = p.t_e * step / p.epsilon;
    let (s1, s2) = (&segments[i], &segments[j]);
    let (e1, e2) = (extents[i], extents[j]);
    if e1.len <= 0.0 || e2.len <= 0.0 {
        return;
    }
    let (d1, d2) = (e1.dir, e2.dir);
    let cos_max = (p.max_wedge_deg.to_radians() / 2.0).cos();
    let (n1, h1) = samples(e1.len, step);
    let (n2, h2) = samples(e2.len, step);
    let sin = cross(d1, d2);
    let parallel = sin.abs() <= p.parallel_sin;
    // Parametrise S2 by tau: its signed coordinate along d2 from Q (if parallel: along d1).
    let (origin, tau_a2) = if parallel {
        ([0.0, 0.0], dot(s2.a, d1))
    } else {
        let a = cross(sub(s2.a, s1.a), d2) / sin;
        let q = [s1.a[0] + a * d1[0], s1.a[1] + a * d1[1]];
        (q, dot(sub(s2.a, q), d2))
    };
    // Sample k of S2 sits at tau_a2 + k * step2 (step2 < 0 if S2 runs against d1).
    let step2 = if parallel { h2 * dot(d2, d1) } else { h2 };
    let band = 2.0 * t_e;
    for k1 in 0..=n1 {
        let p1 = [
            s1.a[0] + k1 as f64 * h1 * d1[0],
            s1.a[1] + k1 as f64 * h1 * d1[1],
        ];
        let windows: [(f64, f64); 2] = if parallel {
            let r = dot(p1, d1);
            [(r - band, r + band), (f64::NAN, f64::NAN)]
        } else {
            let t1 = norm(sub(p1, origin));
            [(t1 - band, t1 + band), (-t1 - band, -t1 + band)]
        };
        for (lo, hi) in windows {
            if lo.is_nan() {
                continue;
            }
            let (ka, kb) = ((lo - tau_a2) / step2, (hi - tau_a2) / step2);
            let (ka, kb) = (ceil(ka.min(kb)).max(0.0), floor(ka.max(kb)).min(n2 as f64));
            if ka > kb {
                continue;
            }
            for k2 in ka as usize..=kb as usize {
                let p2 = [
                    s2.a[0] + k2 as f64 * h2 * d2[0],
                    s2.a[1] + k2 as f64 * h2 * d2[1],
                ];
                let Some((c, e, axis)) = center_of(p1, d1, p2, d2, p.parallel_sin) else {
                    continue;
                };
                if e > t_e {
                    continue;
                }
                let (v1, v2) = (sub(p1, c), sub(p2, c));
                // Wedge opening: the angle between the lines on the disk's side.
                if !parallel && dot(axis, d1).abs().min(1.0) < cos_max {
                    continue;
                }
                let r = (norm(v1) + norm(v2)) / 2.0;
                if r < range.min || r > range.max {
                    continue;
                }
                out.push(CenterPoint {
                    pos: c,
                    r,
                    e,
                    segs: [i, j],
                    src: [p1, p2],
                    axis,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> CenterParams {
        CenterParams::default()
    }

    #[test]
    fn center_of_a_right_angle_wedge() {
        // Lines y = 0 and x = 0 meet at Q = (0, 0); p1 = (4, 0), p2 = (0, 4): both at t = 4,
        // bisector at 45°, s = 4 / cos 45° = 4√2, so c = (4, 4) and e = 0.
        let (c, e, b) = center_of([4.0, 0.0], [1.0, 0.0], [0.0, 4.0], [0.0, 1.0], 1e-6).unwrap();
        assert!(
            (c[0] - 4.0).abs() < 1e-9 && (c[1] - 4.0).abs() < 1e-9,
            "{c:?}"
        );
        assert!(e.abs() < 1e-9);
        assert!((b[0] - b[1]).abs() < 1e-9);
        // p2 = (0, 6): s1 = 4√2, s2 = 6√2, c = Q + 5√2 b = (5, 5), e = √2.
        let (c, e, _) = center_of([4.0, 0.0], [1.0, 0.0], [0.0, 6.0], [0.0, -1.0], 1e-6).unwrap();
        assert!(
            (c[0] - 5.0).abs() < 1e-9 && (c[1] - 5.0).abs() < 1e-9,
            "{c:?}"
        );
        assert!((e - 2f64.sqrt()).abs() < 1e-9, "{e}");
    }

    #[test]
    fn center_of_parallel_lines_is_the_midpoint() {
        let (c, e, _) = center_of([2.0, 0.0], [1.0, 0.0], [3.0, 10.0], [-1.0, 0.0], 1e-6).unwrap();
        assert_eq!(c, [2.5, 5.0]);
        assert!((e - 0.5).abs() < 1e-12);
    }

    #[test]
    fn parallel_pair_gives_centers_on_the_midline() {
        let segs = [
            Segment::new([0.0, 0.0], [40.0, 0.0]),
            Segment::new([40.0, 20.0], [0.0, 20.0]),
        ];
        let range = RadiusRange {
            min: 1.0,
            max: 50.0,
        };
        let cs = generate(&segs, &params(), range);
        assert!(cs.len() >= 10, "{}", cs.len());
        for c in &cs {
            assert!((c.pos[1] - 10.0).abs() < 1e-9);
            assert!(c.e <= params().t_e + 1e-9);
            assert!((c.r - 10.0).abs() < 0.5, "{}", c.r);
            assert!(c.axis[1].abs() < 1e-9);
        }
        // Too small a radius range: none.
        assert!(generate(&segs, &params(), RadiusRange { min: 1.0, max: 5.0 }).is_empty());
    }

    #[test]
    fn wedge_centers_lie_on_the_bisector() {
        // Two segments of a 60° wedge opening from Q = (0, 0) to the right.
        let a = 30f64.to_radians();
        let segs = [
            Segment::new(
                [10.0 * a.cos(), -10.0 * a.sin()],
                [60.0 * a.cos(), -60.0 * a.sin()],
            ),
            Segment::new(
                [10.0 * a.cos(), 10.0 * a.sin()],
                [60.0 * a.cos(), 60.0 * a.sin()],
            ),
        ];
        let cs = generate(
            &segs,
            &params(),
            RadiusRange {
                min: 1.0,
                max: 100.0,
            },
        );
        assert!(!cs.is_empty());
        for c in &cs {
            assert!(c.pos[1].abs() < 1e-6, "{:?}", c.pos);
            // Radius of the inscribed disk at distance x from Q: x sin 30°.
            assert!(
                (c.r - c.pos[0] * 0.5).abs() < 0.1 * c.r + 2.0 * c.e,
                "{c:?}"
            );
        }
    }

    #[test]
    fn floor_and_ceil_by_truncation_agree_with_the_library_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            -0.5,
            2.999999999,
            -2.999999999,
            1e17 + 1.0,
            -4.5e15,
            1e19,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
        ];
        values.extend((0..10_000).map(|_| rng.random_range(-1e4..1e4)));
        values.extend((0..1_000).map(|_| rng.random_range(-30i32..30) as f64));
        for v in values {
            // Bits, except the sign of a zero result (no caller tells -0 from 0).
            assert_eq!(floor(v), v.floor(), "floor({v})");
            assert_eq!(ceil(v), v.ceil(), "ceil({v})");
        }
        assert!(floor(f64::NAN).is_nan() && ceil(f64::NAN).is_nan());
        for v in [
            1e19, -1e19, 9.3e18, -9.3e18, -1e300, 1e300, -0.5, -2.5, 2.5, -0.0,
        ] {
            assert_eq!(floor_i64(v), v.floor() as i64, "floor_i64({v})");
        }
        assert_eq!(floor_i64(f64::NAN), 0);
        let mut halves: Vec<f64> = (-40..40).map(|k| k as f64 * 0.5).collect();
        halves.extend([
            0.49999999999999994,
            -0.49999999999999994,
            4503599627370495.5,
        ]);
        halves.extend([
            2f64.powi(52) + 1.0,
            2f64.powi(53) + 2.0,
            1e19,
            -1e19,
            1e300,
            -1e300,
        ]);
        halves.extend([f64::INFINITY, f64::NEG_INFINITY, -0.0, f64::MIN_POSITIVE]);
        halves.extend((0..10_000).map(|_| rng.random_range(-1e4..1e4)));
        for v in halves {
            assert_eq!(round_i64(v), v.round() as i64, "round_i64({v})");
        }
        assert_eq!(round_i64(f64::NAN), 0);
        for v in [0.0, 0.5, 15.99, 16.0, 4096.25, 9.3e18, 1e300] {
            assert_eq!(
                trunc_index(v).min(1 << 40),
                (v as usize).min(1 << 40),
                "trunc_index({v})"
            );
        }
    }

    proptest::proptest! {
        /// `center_of` against the construction of Fig. 2 done the slow way: the bisector of
        /// the wedge the two rays through `p1`, `p2` span from their lines' intersection Q,
        /// the perpendiculars at `p1` and `p2` to their lines intersected with it
        /// ([`Line::intersect`]); the center is the midpoint of the two feet and `e` half
        /// their distance. The segments' directions may point either way.
        #[test]
        fn center_of_matches_the_construction_of_fig_2(
            q in (-100.0f64..100.0, -100.0f64..100.0),
            a1 in 0.0f64..std::f64::consts::TAU,
            opening in 0.2f64..2.9,
            (t1, t2) in (1.0f64..80.0, 1.0f64..80.0),
            (flip1, flip2) in (proptest::bool::ANY, proptest::bool::ANY),
        ) {
            use crate::segments::lines::Line;
            let a2 = a1 + opening;
            let (u1, u2) = ([a1.cos(), a1.sin()], [a2.cos(), a2.sin()]);
            let p1 = [q.0 + t1 * u1[0], q.1 + t1 * u1[1]];
            let p2 = [q.0 + t2 * u2[0], q.1 + t2 * u2[1]];
            let sign = |f: bool, u: [f64; 2]| if f { [-u[0], -u[1]] } else { u };
            let (d1, d2) = (sign(flip1, u1), sign(flip2, u2));
            let (c, e, _) = center_of(p1, d1, p2, d2, 1e-6).unwrap();

            let bl = (u1[0] + u2[0]).hypot(u1[1] + u2[1]);
            let bisector = Line { c: [q.0, q.1], d: [(u1[0] + u2[0]) / bl, (u1[1] + u2[1]) / bl] };
            let foot = |p: [f64; 2], u: [f64; 2]| {
                bisector.intersect(&Line { c: p, d: [-u[1], u[0]] }).unwrap()
            };
            let (f1, f2) = (foot(p1, u1), foot(p2, u2));
            let mid = [(f1[0] + f2[0]) / 2.0, (f1[1] + f2[1]) / 2.0];
            let tol = 1e-6 * (1.0 + t1 + t2);
            proptest::prop_assert!(norm(sub(c, mid)) < tol, "{:?} vs {:?}", c, mid);
            proptest::prop_assert!((e - norm(sub(f1, f2)) / 2.0).abs() < tol);
            // On the bisector, the center is as far from one line as from the other.
            let l1 = Line { c: p1, d: u1 };
            let l2 = Line { c: p2, d: u2 };
            proptest::prop_assert!((l1.dist(c) - l2.dist(c)).abs() < tol);
        }
    }
}
