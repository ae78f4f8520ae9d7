//! Corner completion: segment ends that smoothing and non-maximum suppression pulled back from a
//! corner or junction are moved to the crossing of their lines.
//!
//! Not in the paper; it closes the small gaps the grouping would otherwise have to bridge. A
//! crossing is accepted only when an edge pixel lies within `2 em_sigma` of it (smoothing pulls
//! the edge of a sharp corner back by about one pixel), so that a real bevel or rounded corner
//! of the object, whose edge passes farther from the crossing, is not cut off.

use super::Segment;
use super::lines::Line;
use crate::edges::EdgeMap;
use crate::params::SegmentParams;

/// Two segment ends (of any chains) no farther than `corner_snap` apart move to the crossing of
/// their lines when it lies within `corner_snap` of both, the lines differ in angle by at least
/// `merge_angle_deg`, and an edge pixel lies within `2 em_sigma` of the crossing. Closest pairs
/// first; each end moves at most
/// once, and never so that its segment flips or gets shorter than `min_length`.
pub fn snap(segs: &mut [Segment], edges: &EdgeMap, p: &SegmentParams) {
    let reach = p.corner_snap;
    if segs.len() < 2 || reach <= 0.0 {
        return;
    }
    let sin_min = p.merge_angle_deg.to_radians().sin();
    let end = |s: &Segment, e: usize| if e == 0 { s.a } else { s.b };
    // Endpoints sorted by x, swept for partners closer than `reach`.
    let mut ends: Vec<(usize, usize)> = (0..segs.len()).flat_map(|i| [(i, 0), (i, 1)]).collect();
    ends.sort_by(|u, v| end(&segs[u.0], u.1)[0].total_cmp(&end(&segs[v.0], v.1)[0]));
    let mut pairs = Vec::new();
    for (k, &(i, ei)) in ends.iter().enumerate() {
        let pi = end(&segs[i], ei);
        for &(j, ej) in &ends[k + 1..] {
            let pj = end(&segs[j], ej);
            if pj[0] - pi[0] > reach {
                break;
            }
            if i == j || dist(pi, pj) > reach {
                continue;
            }
            let (di, dj) = (segs[i].direction(), segs[j].direction());
            if (di[0] * dj[1] - di[1] * dj[0]).abs() < sin_min {
                continue;
            }
            let li = Line {
                c: segs[i].a,
                d: di,
            };
            let lj = Line {
                c: segs[j].a,
                d: dj,
            };
            let Some(x) = li.intersect(&lj) else { continue };
            let cost = dist(x, pi).max(dist(x, pj));
            if cost <= reach && supported(edges, x, 2.0 * p.em_sigma) {
                pairs.push((cost, (i, ei), (j, ej), x));
            }
        }
    }
    pairs.sort_by(|u, v| u.0.total_cmp(&v.0).then((u.1, u.2).cmp(&(v.1, v.2))));
    let mut moved = vec![[false; 2]; segs.len()];
    for (_, (i, ei), (j, ej), x) in pairs {
        if moved[i][ei] || moved[j][ej] {
            continue;
        }
        let keeps_direction = |s: &Segment, e: usize| {
            let (a, b) = if e == 0 { (x, s.b) } else { (s.a, x) };
            let d = s.direction();
            (b[0] - a[0]) * d[0] + (b[1] - a[1]) * d[1] >= p.min_length
        };
        if !keeps_direction(&segs[i], ei) || !keeps_direction(&segs[j], ej) {
            continue;
        }
        for (k, e) in [(i, ei), (j, ej)] {
            moved[k][e] = true;
            if e == 0 {
                segs[k].a = x;
            } else {
                segs[k].b = x;
            }
        }
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Whether some edge pixel lies within `within` of the crossing `x`: the completed corner must
/// be a plausible edge point under the EM's noise model.
fn supported(edges: &EdgeMap, x: [f64; 2], within: f64) -> bool {
    let (w, h) = (edges.width() as i64, edges.height() as i64);
    let r = within.ceil() as i64;
    let (cx, cy) = (x[0].round() as i64, x[1].round() as i64);
    ((cy - r).max(0)..=(cy + r).min(h - 1)).any(|y| {
        ((cx - r).max(0)..=(cx + r).min(w - 1)).any(|xx| {
            edges.is_edge(xx as u32, y as u32) && dist([xx as f64, y as f64], x) <= within
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rounded_right_angle_is_completed() {
        // Legs end 3 px short of the corner (20, 20); the rounded arc pixels hug the corner.
        let edges = EdgeMap::of_pixels(40, 40, &[(19, 19), (18, 20), (20, 18)]);
        let mut segs = vec![
            Segment::new([0.0, 20.0], [17.0, 20.0]),
            Segment::new([20.0, 17.0], [20.0, 0.0]),
        ];
        snap(&mut segs, &edges, &SegmentParams::default());
        assert_eq!(segs[0].b, [20.0, 20.0]);
        assert_eq!(segs[1].a, [20.0, 20.0]);
    }

    #[test]
    fn a_bevel_is_not_cut_off() {
        // A 45-degree bevel from (16, 20) to (20, 16): its nearest pixel is 2.8 px off the corner.
        let edges = EdgeMap::of_pixels(40, 40, &[(16, 20), (17, 19), (18, 18), (19, 17), (20, 16)]);
        let mut segs = vec![
            Segment::new([0.0, 20.0], [16.0, 20.0]),
            Segment::new([20.0, 16.0], [20.0, 0.0]),
        ];
        let before = segs.clone();
        let p = SegmentParams {
            corner_snap: 6.0,
            ..SegmentParams::default()
        };
        snap(&mut segs, &edges, &p);
        assert_eq!(segs, before);
        // Around a sharp corner that smoothing rounded off, the same ends meet.
        snap(
            &mut segs,
            &EdgeMap::of_pixels(40, 40, &[(18, 19), (19, 19), (19, 18)]),
            &p,
        );
        assert_eq!(segs[0].b, [20.0, 20.0]);
    }

    #[test]
    fn parallel_ends_are_left_alone() {
        let edges = EdgeMap::of_pixels(40, 40, &[]);
        let mut segs = vec![
            Segment::new([0.0, 20.0], [17.0, 20.0]),
            Segment::new([19.0, 20.5], [30.0, 20.5]),
        ];
        let before = segs.clone();
        snap(&mut segs, &edges, &SegmentParams::default());
        assert_eq!(segs, before);
    }
}
