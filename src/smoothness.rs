//! Sect. 5: contour smoothness `C(c1, c2)` of the transition from the source segments of one
//! center point to those of the next (eqs. 11-13).

use crate::centers::{CenterPoint, point_segment_distance};
use crate::params::SmoothnessParams;
use crate::segments::Segment;

/// Eq. (12): `d_S(S_i, S_j)`, the smallest distance of an endpoint of either segment to the
/// other segment (0 for the same segment).
///
/// ```
/// use contour_grouping::segments::Segment;
/// use contour_grouping::smoothness::segment_distance;
///
/// // A contour broken by a gap of 3 pixels, and a segment 4 pixels above its end.
/// let s1 = Segment::new([0.0, 0.0], [10.0, 0.0]);
/// let s2 = Segment::new([13.0, 0.0], [20.0, 0.0]);
/// let s3 = Segment::new([10.0, 4.0], [10.0, 9.0]);
/// assert_eq!(segment_distance(&s1, &s2), 3.0);
/// assert_eq!(segment_distance(&s1, &s3), 4.0);
/// ```
pub fn segment_distance(si: &Segment, sj: &Segment) -> f64 {
    point_segment_distance(si.a, sj)
        .min(point_segment_distance(si.b, sj))
        .min(point_segment_distance(sj.a, si))
        .min(point_segment_distance(sj.b, si))
}

/// Eq. (11): `D_S(c1, c2)` and the pairing it implies: `false` when `S1` continues on `S3`
/// and `S2` on `S4`, `true` when crossed (`S1` on `S4`, `S2` on `S3`).
pub fn source_distance(segments: &[Segment], c1: &CenterPoint, c2: &CenterPoint) -> (f64, bool) {
    let d = |a: usize, b: usize| {
        if a == b {
            0.0
        } else {
            segment_distance(&segments[a], &segments[b])
        }
    };
    let straight = d(c1.segs[0], c2.segs[0]) + d(c1.segs[1], c2.segs[1]);
    let crossed = d(c1.segs[0], c2.segs[1]) + d(c1.segs[1], c2.segs[0]);
    if crossed < straight {
        (crossed, true)
    } else {
        (straight, false)
    }
}

/// Unsigned angle between two vectors (radians, 0..π).
pub fn angle_between(a: [f64; 2], b: [f64; 2]) -> f64 {
    let cross = a[0] * b[1] - a[1] * b[0];
    let dot = a[0] * b[0] + a[1] * b[1];
    cross.abs().atan2(dot)
}

/// `A_S(c1, c2)`: the sum of the angles between each source vector `V` of `c1` and the vector
/// of `c2` whose segment it continues (the pairing of eq. 11; the angles α + β of Fig. 4).
pub fn angular_distance(c1: &CenterPoint, c2: &CenterPoint, crossed: bool) -> f64 {
    let (j0, j1) = if crossed { (1, 0) } else { (0, 1) };
    angle_between(c1.v(0), c2.v(j0)) + angle_between(c1.v(1), c2.v(j1))
}

/// Unnormalised Gaussian `exp(−x² / 2σ²)` (peak 1, so the mixture of eq. 13 lies in [0, 1]).
pub fn gauss(x: f64, sigma: f64) -> f64 {
    (-(x * x) / (2.0 * sigma * sigma)).exp()
}

/// Eq. (13): `C(c1, c2) = η φ_σ1(D_S) + (1 − η) φ_σ2(A_S)`.
///
/// Departure: `σ1` is a fraction of the mean disk radius of `c1` and `c2` (the paper gives no
/// unit), so the measure does not change with the object's scale.
pub fn smoothness(
    segments: &[Segment],
    c1: &CenterPoint,
    c2: &CenterPoint,
    p: &SmoothnessParams,
) -> f64 {
    let (ds, crossed) = source_distance(segments, c1, c2);
    let a_s = angular_distance(c1, c2, crossed);
    let scale = ((c1.r + c2.r) / 2.0).max(1e-9);
    p.eta * gauss(ds, p.sigma1 * scale) + (1.0 - p.eta) * gauss(a_s, p.sigma2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn center(pos: [f64; 2], segs: [usize; 2], src: [[f64; 2]; 2]) -> CenterPoint {
        CenterPoint {
            pos,
            r: 10.0,
            e: 0.0,
            segs,
            src,
            axis: [1.0, 0.0],
        }
    }

    #[test]
    fn segment_distance_of_known_configurations() {
        let a = Segment::new([0.0, 0.0], [10.0, 0.0]);
        let b = Segment::new([13.0, 4.0], [20.0, 4.0]); // endpoint (13,4) to (10,0): 5
        assert!((segment_distance(&a, &b) - 5.0).abs() < 1e-12);
        let c = Segment::new([5.0, 3.0], [5.0, 9.0]); // endpoint (5,3) above a: 3
        assert!((segment_distance(&a, &c) - 3.0).abs() < 1e-12);
        assert_eq!(segment_distance(&a, &a), 0.0);
    }

    #[test]
    fn ds_picks_the_cheaper_pairing() {
        // Two horizontal sides y = 0 and y = 20, each continued by a segment after a gap of 2.
        let segs = vec![
            Segment::new([0.0, 0.0], [10.0, 0.0]),
            Segment::new([0.0, 20.0], [10.0, 20.0]),
            Segment::new([12.0, 0.0], [22.0, 0.0]),
            Segment::new([12.0, 20.0], [22.0, 20.0]),
        ];
        let c1 = center([5.0, 10.0], [0, 1], [[5.0, 0.0], [5.0, 20.0]]);
        let straight = center([17.0, 10.0], [2, 3], [[17.0, 0.0], [17.0, 20.0]]);
        let (d, crossed) = source_distance(&segs, &c1, &straight);
        assert!((d - 4.0).abs() < 1e-12 && !crossed);
        let swapped = center([17.0, 10.0], [3, 2], [[17.0, 20.0], [17.0, 0.0]]);
        let (d, crossed) = source_distance(&segs, &c1, &swapped);
        assert!((d - 4.0).abs() < 1e-12 && crossed);
        // Parallel continuation: A_S = 0 either way.
        assert!(angular_distance(&c1, &swapped, crossed).abs() < 1e-12);
    }

    #[test]
    fn as_sums_the_angles_of_the_paired_vectors() {
        // V1 = (0,-10), V2 = (0,10) at c1; at c2 the vectors turn by 90° and 45°.
        let c1 = center([0.0, 0.0], [0, 1], [[0.0, -10.0], [0.0, 10.0]]);
        let c2 = center([0.0, 0.0], [2, 3], [[10.0, 0.0], [10.0, 10.0]]);
        let a = angular_distance(&c1, &c2, false);
        assert!(
            (a - (std::f64::consts::FRAC_PI_2 + std::f64::consts::FRAC_PI_4)).abs() < 1e-12,
            "{a}"
        );
    }

    #[test]
    fn smoothness_mixes_two_gaussians() {
        let p = SmoothnessParams {
            sigma1: 0.5,
            sigma2: 0.6,
            eta: 0.5,
        };
        let segs = vec![
            Segment::new([0.0, 0.0], [10.0, 0.0]),
            Segment::new([0.0, 20.0], [10.0, 20.0]),
            Segment::new([15.0, 0.0], [22.0, 0.0]),
            Segment::new([12.0, 20.0], [22.0, 20.0]),
        ];
        let c1 = center([5.0, 10.0], [0, 1], [[5.0, 0.0], [5.0, 20.0]]);
        let same = center([7.0, 10.0], [0, 1], [[7.0, 0.0], [7.0, 20.0]]);
        assert!((smoothness(&segs, &c1, &same, &p) - 1.0).abs() < 1e-12);
        // D_S = 5 + 2 = 7, sigma = 0.5 * 10 = 5; A_S = 0.
        let next = center([17.0, 10.0], [2, 3], [[17.0, 0.0], [17.0, 20.0]]);
        let expect = 0.5 * (-(49.0) / 50.0f64).exp() + 0.5;
        assert!((smoothness(&segs, &c1, &next, &p) - expect).abs() < 1e-12);
    }

    proptest::proptest! {
        /// `C` is a property of the configuration alone: the same under any translation,
        /// rotation, mirroring and scaling of the segments and center points (σ1 scales with
        /// the disks, the angles do not change), symmetric in `c1` and `c2`, and in [0, 1].
        #[test]
        fn smoothness_is_invariant_under_similarity_and_symmetric(
            ends in proptest::collection::vec((0.0f64..100.0, 0.0f64..100.0), 8),
            along in proptest::collection::vec(0.0f64..1.0, 4),
            pos in proptest::collection::vec((0.0f64..100.0, 0.0f64..100.0), 2),
            radii in (2.0f64..40.0, 2.0f64..40.0),
            (angle, scale, shift) in (0.0f64..6.3, 0.3f64..3.0, (-200.0f64..200.0, -200.0f64..200.0)),
            mirror in proptest::bool::ANY,
        ) {
            let segs: Vec<Segment> = (0..4)
                .map(|i| Segment::new([ends[2 * i].0, ends[2 * i].1], [ends[2 * i + 1].0, ends[2 * i + 1].1]))
                .collect();
            let make = |segs: &[Segment], k: usize, pos: [f64; 2], r: f64| CenterPoint {
                pos,
                r,
                e: 0.0,
                segs: [2 * k, 2 * k + 1],
                src: [segs[2 * k].at(along[2 * k]), segs[2 * k + 1].at(along[2 * k + 1])],
                axis: [1.0, 0.0],
            };
            let p = SmoothnessParams::default();
            let c1 = make(&segs, 0, [pos[0].0, pos[0].1], radii.0);
            let c2 = make(&segs, 1, [pos[1].0, pos[1].1], radii.1);
            let c = smoothness(&segs, &c1, &c2, &p);
            proptest::prop_assert!((0.0..=1.0).contains(&c));
            proptest::prop_assert!((c - smoothness(&segs, &c2, &c1, &p)).abs() < 1e-12);

            let (sn, cs) = angle.sin_cos();
            let t = |q: [f64; 2]| {
                let x = if mirror { -q[0] } else { q[0] };
                [
                    scale * (cs * x - sn * q[1]) + shift.0,
                    scale * (sn * x + cs * q[1]) + shift.1,
                ]
            };
            let moved: Vec<Segment> = segs.iter().map(|s| Segment::new(t(s.a), t(s.b))).collect();
            let c1m = make(&moved, 0, t(c1.pos), scale * c1.r);
            let c2m = make(&moved, 1, t(c2.pos), scale * c2.r);
            let cm = smoothness(&moved, &c1m, &c2m, &p);
            proptest::prop_assert!((c - cm).abs() < 1e-9, "C {} moved {}", c, cm);
        }
    }
}
