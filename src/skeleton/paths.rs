//! From the pruned skeleton to model paths (Adluru et al. 2007, Sects. 1 and 7): ligature
//! branches removed, endpoint-to-endpoint paths enumerated, a covering subset kept, each
//! resampled to N equidistant points carrying the maximal-disk radius.

use super::distance::FeatureTransform;
use super::graph::{Graph, NodeKind};

/// Radius of the maximal disk at `(x, y)`: distance to the nearest border pixel (signed:
/// negative outside), bilinearly interpolated, plus half a pixel (border pixels' centers lie
/// half a pixel inside the true boundary). Never below half a pixel.
pub fn radius_at(ft: &FeatureTransform, inside: &[bool], x: f64, y: f64) -> f64 {
    let (w, h) = (ft.width, ft.height);
    let signed = |xi: usize, yi: usize| {
        let d = ft.dist(xi, yi);
        if inside[yi * w + xi] { d } else { -d }
    };
    let x = x.clamp(0.0, (w - 1) as f64);
    let y = y.clamp(0.0, (h - 1) as f64);
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
    let (fx, fy) = (x - x0 as f64, y - y0 as f64);
    let top = signed(x0, y0) * (1.0 - fx) + signed(x1, y0) * fx;
    let bottom = signed(x0, y1) * (1.0 - fx) + signed(x1, y1) * fx;
    (top * (1.0 - fy) + bottom * fy + 0.5).max(0.5)
}

/// One round of ligature removal; returns how many branches were removed.
///
/// Departure from Bai et al. 2007, who keep a branch to every convex DCE vertex: a terminal
/// branch shorter than `ratio` times the radius at its junction adds almost nothing to the
/// reconstruction (a rectangle's corner branches have ratio sqrt 2) and is removed. Where
/// this leaves a junction with a single branch, that branch is prolonged along its own
/// direction to the contour, so every path still starts and ends on the contour; where all
/// branches of a junction qualify, the two longest stay.
pub fn remove_ligatures(
    grid: &mut [bool],
    anchors: &mut [bool],
    inside: &[bool],
    ft: &FeatureTransform,
    graph: &Graph,
    ratio: f64,
) -> usize {
    let w = graph.w;
    let mut removed = 0;
    for (j, node) in graph.nodes.iter().enumerate() {
        if node.kind != NodeKind::Junction {
            continue;
        }
        let r_j = node
            .pixels
            .iter()
            .map(|&p| ft.dist(p % w, p / w) + 0.5)
            .fold(0.0, f64::max);
        let at_j: Vec<usize> = (0..graph.branches.len())
            .filter(|&b| graph.branches[b].a == j || graph.branches[b].b == j)
            .collect();
        let terminal = |b: usize| {
            let br = &graph.branches[b];
            br.a != br.b && graph.nodes[br.other(j)].kind == NodeKind::End
        };
        let mut short: Vec<usize> = at_j
            .iter()
            .copied()
            .filter(|&b| terminal(b) && graph.branches[b].length(w) < ratio * r_j)
            .collect();
        if short.is_empty() {
            continue;
        }
        let degree = graph.degree(j);
        if short.len() >= degree {
            // All branches are short terminal ones: keep the two longest as a path.
            short.sort_by(|&a, &b| {
                graph.branches[b]
                    .length(w)
                    .total_cmp(&graph.branches[a].length(w))
            });
            short.drain(..2.min(short.len()));
        }
        for &b in &short {
            // Clear the branch beyond the junction's own pixels.
            for &p in &graph.branches[b].pixels {
                if !node.pixels.contains(&p) {
                    grid[p] = false;
                    anchors[p] = false;
                }
            }
            removed += 1;
        }
        if degree - short.len() == 1 {
            let rest = at_j
                .iter()
                .copied()
                .find(|b| !short.contains(b))
                .expect("one branch remains");
            if let Some(tip) = prolong(grid, inside, &graph.branches[rest], j, r_j, w) {
                anchors[tip] = true;
            }
        }
    }
    removed
}

/// Draws the prolongation of `branch` beyond its end at node `j` until it leaves the shape;
/// returns the last pixel drawn (on the contour).
fn prolong(
    grid: &mut [bool],
    inside: &[bool],
    branch: &super::graph::Branch,
    j: usize,
    r_j: f64,
    w: usize,
) -> Option<usize> {
    let mut px = branch.pixels.clone();
    if branch.a != j {
        px.reverse();
    }
    let pos = |p: usize| ((p % w) as f64, (p / w) as f64);
    let start = pos(px[0]);
    // Direction over about one junction radius of the branch (at least 3 pixels).
    let reach = r_j.max(3.0);
    let mut s = 0.0;
    let mut back = pos(px[px.len() - 1]);
    for win in px.windows(2) {
        let (a, b) = (pos(win[0]), pos(win[1]));
        s += (b.0 - a.0).hypot(b.1 - a.1);
        if s >= reach {
            back = b;
            break;
        }
    }
    let (dx, dy) = (start.0 - back.0, start.1 - back.1);
    let len = dx.hypot(dy);
    if len < 1e-9 {
        return None;
    }
    let (dx, dy) = (dx / len, dy / len);
    let h = inside.len() / w;
    let mut t = 0.5;
    let mut last = None;
    loop {
        let (x, y) = (start.0 + t * dx, start.1 + t * dy);
        let (xi, yi) = (x.round(), y.round());
        if xi < 0.0 || yi < 0.0 || xi as usize >= w || yi as usize >= h {
            break;
        }
        let i = yi as usize * w + xi as usize;
        if !inside[i] {
            break;
        }
        grid[i] = true;
        last = Some(i);
        t += 0.5;
    }
    last
}

/// An endpoint-to-endpoint path through the graph: its branches in order, each with whether
/// it is walked from `b` to `a`.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    pub steps: Vec<(usize, bool)>,
    pub from: usize,
    pub to: usize,
    pub length: f64,
}

/// Every simple path (no node twice) between two end points; each pair in one direction.
/// Stops at `limit` paths (skeletons with many loops).
pub fn enumerate(graph: &Graph, limit: usize) -> Vec<Route> {
    let ends = graph.ends();
    let mut out = Vec::new();
    let lengths: Vec<f64> = graph.branches.iter().map(|b| b.length(graph.w)).collect();
    for &s in &ends {
        let mut on_path = vec![false; graph.nodes.len()];
        let mut steps = Vec::new();
        dfs(
            graph,
            &lengths,
            s,
            s,
            &mut on_path,
            &mut steps,
            &mut out,
            limit,
        );
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn dfs(
    graph: &Graph,
    lengths: &[f64],
    start: usize,
    node: usize,
    on_path: &mut Vec<bool>,
    steps: &mut Vec<(usize, bool)>,
    out: &mut Vec<Route>,
    limit: usize,
) {
    if out.len() >= limit {
        return;
    }
    on_path[node] = true;
    if node != start && graph.nodes[node].kind == NodeKind::End {
        if node > start {
            out.push(Route {
                steps: steps.clone(),
                from: start,
                to: node,
                length: steps.iter().map(|&(b, _)| lengths[b]).sum(),
            });
        }
    } else {
        for (bi, br) in graph.branches.iter().enumerate() {
            let (next, reversed) = if br.a == node {
                (br.b, false)
            } else if br.b == node {
                (br.a, true)
            } else {
                continue;
            };
            if on_path[next] {
                continue;
            }
            steps.push((bi, reversed));
            dfs(graph, lengths, start, next, on_path, steps, out, limit);
            steps.pop();
        }
    }
    on_path[node] = false;
}

/// The kept paths: the longest first, then repeatedly the one covering the most branch
/// length not yet covered, until every branch on some path is covered.
pub fn select(graph: &Graph, routes: &[Route]) -> Vec<usize> {
    let lengths: Vec<f64> = graph.branches.iter().map(|b| b.length(graph.w)).collect();
    let mut covered = vec![false; graph.branches.len()];
    let mut chosen: Vec<usize> = Vec::new();
    loop {
        let gain = |r: &Route| -> f64 {
            let mut seen = Vec::new();
            r.steps
                .iter()
                .filter(|(b, _)| {
                    let new = !covered[*b] && !seen.contains(b);
                    seen.push(*b);
                    new
                })
                .map(|(b, _)| lengths[*b])
                .sum()
        };
        let best = (0..routes.len())
            .filter(|i| !chosen.contains(i))
            .map(|i| (i, gain(&routes[i])))
            .filter(|(_, g)| *g > 0.0)
            .max_by(|a, b| {
                a.1.total_cmp(&b.1)
                    .then(routes[a.0].length.total_cmp(&routes[b.0].length))
                    .then(b.0.cmp(&a.0))
            });
        let Some((i, _)) = best else { break };
        for (b, _) in &routes[i].steps {
            covered[*b] = true;
        }
        chosen.push(i);
    }
    chosen
}

/// The pixel chain of a route, as `(x, y)` positions from its `from` node to its `to` node.
pub fn chain(graph: &Graph, route: &Route) -> Vec<[f64; 2]> {
    let w = graph.w;
    let mut out: Vec<usize> = Vec::new();
    for &(b, reversed) in &route.steps {
        let mut px = graph.branches[b].pixels.clone();
        if reversed {
            px.reverse();
        }
        // Consecutive branches meet in a junction cluster: skip a repeated pixel.
        let skip = usize::from(out.last() == px.first());
        out.extend_from_slice(&px[skip..]);
    }
    out.iter()
        .map(|&p| [(p % w) as f64, (p / w) as f64])
        .collect()
}

/// Moving average over `half` points either side (ends stay put), then `n` points at equal
/// arc-length spacing.
pub fn resample(pts: &[[f64; 2]], n: usize, half: usize) -> Vec<[f64; 2]> {
    let m = pts.len();
    if m == 0 {
        return Vec::new();
    }
    let smooth: Vec<[f64; 2]> = (0..m)
        .map(|i| {
            let k = half.min(i).min(m - 1 - i);
            let win = &pts[i - k..=i + k];
            let c = win.len() as f64;
            [
                win.iter().map(|p| p[0]).sum::<f64>() / c,
                win.iter().map(|p| p[1]).sum::<f64>() / c,
            ]
        })
        .collect();
    let mut cum = vec![0.0; m];
    for i in 1..m {
        let (a, b) = (smooth[i - 1], smooth[i]);
        cum[i] = cum[i - 1] + (b[0] - a[0]).hypot(b[1] - a[1]);
    }
    let total = cum[m - 1];
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    for s in 0..n {
        let target = if n == 1 {
            0.0
        } else {
            total * s as f64 / (n - 1) as f64
        };
        while k + 1 < m - 1 && cum[k + 1] < target {
            k += 1;
        }
        if m == 1 || cum[k + 1] <= cum[k] {
            out.push(smooth[k.min(m - 1)]);
            continue;
        }
        let t = ((target - cum[k]) / (cum[k + 1] - cum[k])).clamp(0.0, 1.0);
        let (a, b) = (smooth[k], smooth[k + 1]);
        out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_is_equidistant_and_keeps_the_ends() {
        let pts: Vec<[f64; 2]> = (0..=20).map(|i| [i as f64, 0.0]).collect();
        let r = resample(&pts, 5, 2);
        assert_eq!(r.len(), 5);
        assert_eq!(r[0], [0.0, 0.0]);
        assert!((r[4][0] - 20.0).abs() < 1e-9);
        for w in r.windows(2) {
            assert!((w[1][0] - w[0][0] - 5.0).abs() < 1e-9, "{r:?}");
        }
    }
}
