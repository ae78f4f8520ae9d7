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

/// A subtree hanging off junction `j` through branch `b`: its branches, nodes, end points,
/// and its depth (longest path length from `j`). `None` when that side closes a loop.
struct Subtree {
    branches: Vec<usize>,
    nodes: Vec<usize>,
    ends: Vec<usize>,
    depth: f64,
}

fn subtree(graph: &Graph, lengths: &[f64], j: usize, b: usize) -> Option<Subtree> {
    let start = graph.branches[b].other(j);
    if start == j {
        return None;
    }
    let mut seen = vec![false; graph.nodes.len()];
    seen[j] = true;
    seen[start] = true;
    let mut out = Subtree {
        branches: vec![b],
        nodes: vec![start],
        ends: Vec::new(),
        depth: 0.0,
    };
    let mut stack = vec![(start, lengths[b], b)];
    while let Some((n, d, via)) = stack.pop() {
        out.depth = out.depth.max(d);
        if graph.nodes[n].kind == NodeKind::End {
            out.ends.push(n);
            continue;
        }
        for (e, br) in graph.branches.iter().enumerate() {
            if e == via || (br.a != n && br.b != n) {
                continue;
            }
            let m = br.other(n);
            if m == n || seen[m] {
                return None;
            }
            seen[m] = true;
            out.branches.push(e);
            out.nodes.push(m);
            stack.push((m, d + lengths[e], e));
        }
    }
    Some(out)
}

/// Pixels of the shape inside the maximal disks of the subtree's skeleton pixels but outside
/// the junction's own disk: what the subtree adds to the reconstruction. Counting stops at
/// `limit` (only "below the limit or not" matters).
fn added_area(
    ft: &FeatureTransform,
    inside: &[bool],
    graph: &Graph,
    t: &Subtree,
    j: usize,
    r_j: f64,
    limit: f64,
) -> f64 {
    let w = graph.w;
    let h = inside.len() / w;
    let jp = graph.nodes[j].pixels[0];
    let (jx, jy) = ((jp % w) as f64, (jp / w) as f64);
    // Disks along each branch, one every quarter radius (neighbours overlap almost wholly),
    // and always the branch's last one.
    let mut disks: Vec<(f64, f64, f64)> = Vec::new();
    for &e in &t.branches {
        let px = &graph.branches[e].pixels;
        let mut last: Option<(f64, f64, f64)> = None;
        for (k, &p) in px.iter().enumerate() {
            let (x, y) = (p % w, p / w);
            let d = (x as f64, y as f64, ft.dist(x, y) + 0.5);
            let far = last.is_none_or(|l| (d.0 - l.0).hypot(d.1 - l.1) >= (l.2 / 4.0).max(1.0));
            if far || k + 1 == px.len() {
                disks.push(d);
                last = Some(d);
            }
        }
    }
    // Largest disks first: most covered pixels are found in the first few.
    disks.sort_by(|a, b| b.2.total_cmp(&a.2));
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for &(x, y, r) in &disks {
        x0 = x0.min(x - r);
        y0 = y0.min(y - r);
        x1 = x1.max(x + r);
        y1 = y1.max(y + r);
    }
    let clampx = |v: f64| v.clamp(0.0, (w - 1) as f64) as usize;
    let clampy = |v: f64| v.clamp(0.0, (h - 1) as f64) as usize;
    let r_j2 = r_j * r_j;
    let mut count = 0usize;
    for y in clampy(y0.floor())..=clampy(y1.ceil()) {
        for x in clampx(x0.floor())..=clampx(x1.ceil()) {
            let (fx, fy) = (x as f64, y as f64);
            if !inside[y * w + x] || (fx - jx).powi(2) + (fy - jy).powi(2) <= r_j2 {
                continue;
            }
            let covered = disks
                .iter()
                .any(|&(dx, dy, r)| (fx - dx).powi(2) + (fy - dy).powi(2) <= r * r);
            if covered {
                count += 1;
                if count as f64 >= limit {
                    return count as f64;
                }
            }
        }
    }
    count as f64
}

/// One round of ligature removal; returns how many subtrees were removed.
///
/// Departure from Bai et al. 2007, who keep a branch to every convex DCE vertex: a subtree
/// hanging off a junction whose maximal disks add fewer than `share` of the shape's area to
/// the junction's own disk, or whose depth is below `ratio` times the junction's radius `r`
/// and whose disks add fewer than `area * r^2` pixels, adds almost nothing to the
/// reconstruction (a rectangle's corner branches: depth sqrt 2 r, area (1 - pi/4) r^2) and
/// is removed, the smallest depth-to-radius ratios first. Where this leaves a junction with a single
/// branch, that branch is prolonged along its own direction to the contour, so every path
/// still starts and ends on the contour. Two end points always remain, and a junction is
/// never reduced to a single terminal branch (its two last branches stay as one path).
pub fn remove_ligatures(
    grid: &mut [bool],
    anchors: &mut [bool],
    inside: &[bool],
    ft: &FeatureTransform,
    graph: &Graph,
    test: LigatureTest,
) -> usize {
    let w = graph.w;
    let radius: Vec<f64> = graph
        .nodes
        .iter()
        .map(|n| {
            n.pixels
                .iter()
                .map(|&p| ft.dist(p % w, p / w) + 0.5)
                .fold(0.0, f64::max)
        })
        .collect();
    let mut cut = Cuts {
        deg: (0..graph.nodes.len()).map(|n| graph.degree(n)).collect(),
        branch_gone: vec![false; graph.branches.len()],
        node_gone: vec![false; graph.nodes.len()],
        ends: graph.ends().len(),
        touched: Vec::new(),
    };
    let mut removed = 0;
    for (_, j, b, t) in &ligatures(graph, inside, ft, &radius, test) {
        if let Some(lost) = cut.allows(graph, *j, *b, t) {
            cut.remove(grid, anchors, graph, *j, t, lost);
            removed += 1;
        }
    }
    for &j in &cut.touched {
        if cut.deg[j] != 1 || cut.node_gone[j] {
            continue;
        }
        let rest = (0..graph.branches.len())
            .find(|&e| cut.live_at(graph, e, j))
            .expect("one branch remains");
        if let Some(tip) = prolong(grid, inside, &graph.branches[rest], j, radius[j], w) {
            anchors[tip] = true;
        }
    }
    removed
}

/// The ligature test's three thresholds (`model.ligature_ratio`, `ligature_area`,
/// `ligature_share`; see [`remove_ligatures`]).
#[derive(Debug, Clone, Copy)]
pub struct LigatureTest {
    /// A subtree shallower than this times its junction's radius is shallow.
    pub ratio: f64,
    /// A shallow subtree adding fewer than this times the radius squared pixels goes.
    pub area: f64,
    /// Any subtree adding less than this share of the shape's area goes.
    pub share: f64,
}

/// Every subtree hanging off a junction that fails to add enough area (see
/// [`remove_ligatures`]), as `(depth / junction radius, junction, branch, subtree)`, the
/// smallest ratios first.
fn ligatures(
    graph: &Graph,
    inside: &[bool],
    ft: &FeatureTransform,
    radius: &[f64],
    test: LigatureTest,
) -> Vec<(f64, usize, usize, Subtree)> {
    let shape_area = inside.iter().filter(|&&b| b).count() as f64;
    let lengths: Vec<f64> = graph.branches.iter().map(|b| b.length(graph.w)).collect();
    let mut cands: Vec<(f64, usize, usize, Subtree)> = Vec::new();
    for (j, node) in graph.nodes.iter().enumerate() {
        if node.kind != NodeKind::Junction {
            continue;
        }
        for (b, br) in graph.branches.iter().enumerate() {
            if br.a != j && br.b != j {
                continue;
            }
            if let Some(t) = subtree(graph, &lengths, j, b)
                && {
                    let by_share = test.share * shape_area;
                    let shallow = t.depth < test.ratio * radius[j];
                    let by_radius = if shallow {
                        test.area * radius[j].powi(2)
                    } else {
                        0.0
                    };
                    let limit = by_share.max(by_radius);
                    added_area(ft, inside, graph, &t, j, radius[j], limit) < limit
                }
            {
                cands.push((t.depth / radius[j], j, b, t));
            }
        }
    }
    cands.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    cands
}

/// What one round of ligature removal has cut so far.
struct Cuts {
    /// Each node's number of live branch ends.
    deg: Vec<usize>,
    branch_gone: Vec<bool>,
    node_gone: Vec<bool>,
    /// Live end points, junctions to be prolonged into end points included.
    ends: usize,
    /// Junctions that lost a subtree.
    touched: Vec<usize>,
}

impl Cuts {
    /// Branch `e` is live and meets node `j`.
    fn live_at(&self, graph: &Graph, e: usize, j: usize) -> bool {
        !self.branch_gone[e] && (graph.branches[e].a == j || graph.branches[e].b == j)
    }

    /// End points subtree `t` would take: its live ones, and the junctions inside it that
    /// were to become end points by prolongation.
    fn lost(&self, t: &Subtree) -> usize {
        t.ends.iter().filter(|&&e| !self.node_gone[e]).count()
            + t.nodes
                .iter()
                .filter(|&&n| !self.node_gone[n] && self.deg[n] == 1 && self.touched.contains(&n))
                .count()
    }

    /// Whether subtree `t` (branch `b` off junction `j`) may go: it is still there, `j`
    /// keeps a branch that does not end the skeleton alone, and two end points remain. If
    /// so, the end points it takes ([`Cuts::lost`]).
    fn allows(&self, graph: &Graph, j: usize, b: usize, t: &Subtree) -> Option<usize> {
        if self.branch_gone[b] || self.node_gone[j] {
            return None;
        }
        let new_deg = self.deg[j] - 1;
        if new_deg == 0 {
            return None;
        }
        if new_deg == 1 {
            let rest = (0..graph.branches.len()).find(|&e| e != b && self.live_at(graph, e, j));
            let terminal =
                rest.is_some_and(|e| graph.nodes[graph.branches[e].other(j)].kind == NodeKind::End);
            if terminal {
                return None;
            }
        }
        let lost = self.lost(t);
        (self.ends + usize::from(new_deg == 1) >= lost + 2).then_some(lost)
    }

    /// Erases subtree `t` off junction `j` from `grid` and `anchors` (the junction's own
    /// pixels stay); it takes `lost` end points ([`Cuts::allows`]).
    fn remove(
        &mut self,
        grid: &mut [bool],
        anchors: &mut [bool],
        graph: &Graph,
        j: usize,
        t: &Subtree,
        lost: usize,
    ) {
        let new_deg = self.deg[j] - 1;
        let keep = &graph.nodes[j].pixels;
        for &e in &t.branches {
            self.branch_gone[e] = true;
            for &p in &graph.branches[e].pixels {
                if !keep.contains(&p) {
                    grid[p] = false;
                    anchors[p] = false;
                }
            }
        }
        for &n in &t.nodes {
            self.node_gone[n] = true;
            for &p in &graph.nodes[n].pixels {
                grid[p] = false;
                anchors[p] = false;
            }
        }
        // A junction left with one branch becomes an end point (it is prolonged after).
        self.ends = self.ends + usize::from(new_deg == 1) - lost;
        self.deg[j] = new_deg;
        self.touched.push(j);
    }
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
    let mut search = RouteSearch {
        graph,
        lengths: graph.branches.iter().map(|b| b.length(graph.w)).collect(),
        limit,
        on_path: vec![false; graph.nodes.len()],
        steps: Vec::new(),
        out: Vec::new(),
    };
    for s in graph.ends() {
        search.dfs(s, s);
    }
    search.out
}

/// The depth-first search of [`enumerate`]: the graph and its branch lengths, the route
/// being walked (its nodes marked in `on_path`) and the routes found so far.
struct RouteSearch<'g> {
    graph: &'g Graph,
    lengths: Vec<f64>,
    limit: usize,
    on_path: Vec<bool>,
    steps: Vec<(usize, bool)>,
    out: Vec<Route>,
}

impl RouteSearch<'_> {
    /// Extends the route from `start`, now at `node`, along every branch to a node not yet
    /// on it; a route reaching another end point (of larger index: each pair once) is kept.
    fn dfs(&mut self, start: usize, node: usize) {
        if self.out.len() >= self.limit {
            return;
        }
        let graph = self.graph;
        self.on_path[node] = true;
        if node != start && graph.nodes[node].kind == NodeKind::End {
            if node > start {
                self.out.push(Route {
                    steps: self.steps.clone(),
                    from: start,
                    to: node,
                    length: self.steps.iter().map(|&(b, _)| self.lengths[b]).sum(),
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
                if self.on_path[next] {
                    continue;
                }
                self.steps.push((bi, reversed));
                self.dfs(start, next);
                self.steps.pop();
            }
        }
        self.on_path[node] = false;
    }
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
