//! Discrete curve evolution (Latecki & Lakämper, CVIU 1999): a closed polygon is simplified by
//! repeatedly deleting the vertex of least relevance
//! `K(s1, s2) = beta(s1, s2) * l(s1) * l(s2) / (l(s1) + l(s2))`, `beta` the turn angle at the
//! vertex between its two edges and `l` their lengths relative to the perimeter. The convex
//! vertices of the evolved polygon partition the contour for the skeleton pruning of Bai,
//! Latecki and Liu (PAMI 2007, Sect. 3).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// When the evolution stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DceStop {
    /// Keep at most this many vertices.
    pub max_vertices: usize,
    /// Keep deleting, below `max_vertices`, while the least relevance is below this.
    pub min_relevance: f64,
}

/// The evolved polygon: indices into the input, in input order, and which of them are convex.
#[derive(Debug, Clone, PartialEq)]
pub struct Evolved {
    pub vertices: Vec<usize>,
    pub convex: Vec<bool>,
}

impl Evolved {
    /// Indices (into the input) of the convex vertices, in input order.
    pub fn convex_vertices(&self) -> Vec<usize> {
        self.vertices
            .iter()
            .zip(&self.convex)
            .filter(|(_, c)| **c)
            .map(|(v, _)| *v)
            .collect()
    }
}

#[derive(PartialEq)]
struct Entry {
    k: f64,
    v: usize,
    stamp: u32,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on relevance; ties broken by index so the result is deterministic.
        o.k.total_cmp(&self.k).then_with(|| o.v.cmp(&self.v))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Relevance of vertex `b` between `a` and `c` (lengths divided by `perimeter`).
pub fn relevance(a: [f64; 2], b: [f64; 2], c: [f64; 2], perimeter: f64) -> f64 {
    let (d1, d2) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
    let (l1, l2) = (d1[0].hypot(d1[1]), d2[0].hypot(d2[1]));
    if l1 == 0.0 || l2 == 0.0 {
        return 0.0;
    }
    let cross = d1[0] * d2[1] - d1[1] * d2[0];
    let dot = d1[0] * d2[0] + d1[1] * d2[1];
    let beta = cross.atan2(dot).abs();
    let (l1, l2) = (l1 / perimeter, l2 / perimeter);
    beta * l1 * l2 / (l1 + l2)
}

/// Evolves the closed polygon `pts` (at least 3 points) until `stop` holds. A vertex is
/// convex when its turn has the sign of the polygon's oriented area.
///
/// ```
/// use contour_grouping::skeleton::dce::{evolve, DceStop};
/// // A square with a point in the middle of each side: DCE drops the collinear points.
/// let pts = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0],
///            [0.0, 2.0], [0.0, 1.0]];
/// let e = evolve(&pts, DceStop { max_vertices: 4, min_relevance: 0.0 });
/// assert_eq!(e.vertices, vec![0, 2, 4, 6]);
/// assert!(e.convex.iter().all(|&c| c));
/// ```
pub fn evolve(pts: &[[f64; 2]], stop: DceStop) -> Evolved {
    let n = pts.len();
    if n <= 3 {
        let all: Vec<usize> = (0..n).collect();
        let convex = convexity(pts, &all);
        return Evolved {
            vertices: all,
            convex,
        };
    }
    let perimeter: f64 = (0..n)
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            (b[0] - a[0]).hypot(b[1] - a[1])
        })
        .sum::<f64>()
        .max(1e-12);
    let mut prev: Vec<usize> = (0..n).map(|i| (i + n - 1) % n).collect();
    let mut next: Vec<usize> = (0..n).map(|i| (i + 1) % n).collect();
    let mut alive = vec![true; n];
    let mut stamp = vec![0u32; n];
    let k_of = |v: usize, prev: &[usize], next: &[usize]| {
        relevance(pts[prev[v]], pts[v], pts[next[v]], perimeter)
    };
    let mut heap: BinaryHeap<Entry> = (0..n)
        .map(|v| Entry {
            k: k_of(v, &prev, &next),
            v,
            stamp: 0,
        })
        .collect();
    let mut count = n;
    let min_vertices = 3;
    while count > min_vertices {
        let Some(top) = heap.pop() else { break };
        if !alive[top.v] || stamp[top.v] != top.stamp {
            continue;
        }
        if count <= stop.max_vertices && top.k >= stop.min_relevance {
            break;
        }
        let (p, q) = (prev[top.v], next[top.v]);
        alive[top.v] = false;
        next[p] = q;
        prev[q] = p;
        count -= 1;
        for v in [p, q] {
            stamp[v] += 1;
            heap.push(Entry {
                k: k_of(v, &prev, &next),
                v,
                stamp: stamp[v],
            });
        }
    }
    let vertices: Vec<usize> = (0..n).filter(|&i| alive[i]).collect();
    let kept: Vec<[f64; 2]> = vertices.iter().map(|&i| pts[i]).collect();
    let idx: Vec<usize> = (0..kept.len()).collect();
    let convex = convexity(&kept, &idx);
    Evolved { vertices, convex }
}

/// Convexity of each listed vertex of the closed polygon `pts[order]`.
fn convexity(pts: &[[f64; 2]], order: &[usize]) -> Vec<bool> {
    let m = order.len();
    let area2: f64 = (0..m)
        .map(|i| {
            let (a, b) = (pts[order[i]], pts[order[(i + 1) % m]]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    (0..m)
        .map(|i| {
            let (a, b, c) = (
                pts[order[(i + m - 1) % m]],
                pts[order[i]],
                pts[order[(i + 1) % m]],
            );
            let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
            cross * area2 > 0.0
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relevance_grows_with_angle_and_length() {
        let k_small = relevance([0.0, 0.0], [1.0, 0.0], [2.0, 0.1], 10.0);
        let k_turn = relevance([0.0, 0.0], [1.0, 0.0], [1.0, 1.0], 10.0);
        let k_long = relevance([0.0, 0.0], [3.0, 0.0], [3.0, 3.0], 10.0);
        assert!(k_small < k_turn && k_turn < k_long);
        let k_straight = relevance([0.0, 0.0], [1.0, 0.0], [2.0, 0.0], 10.0);
        assert_eq!(k_straight, 0.0);
    }

    #[test]
    fn concave_vertex_of_an_l_shape_is_found() {
        // L shape, clockwise on screen (y down).
        let pts = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [2.0, 1.0],
            [2.0, 2.0],
            [0.0, 2.0],
        ];
        let e = evolve(
            &pts,
            DceStop {
                max_vertices: 6,
                min_relevance: 0.0,
            },
        );
        assert_eq!(e.vertices.len(), 6);
        assert_eq!(e.convex, vec![true, true, false, true, true, true]);
        assert_eq!(e.convex_vertices(), vec![0, 1, 3, 4, 5]);
    }

    #[test]
    fn min_relevance_removes_noise_below_the_cap() {
        // A square with a tiny bump: the bump's vertices go even though the cap allows 8.
        let pts = [
            [0.0, 0.0],
            [5.0, 0.0],
            [5.1, -0.05],
            [5.2, 0.0],
            [10.0, 0.0],
            [10.0, 10.0],
            [0.0, 10.0],
        ];
        let e = evolve(
            &pts,
            DceStop {
                max_vertices: 8,
                min_relevance: 0.01,
            },
        );
        assert_eq!(e.vertices, vec![0, 4, 5, 6]);
    }
}
