//! The skeleton as a graph: end points and junctions are nodes, the one-pixel chains between
//! them are branches.

use super::prune::RING;

/// What a node is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeKind {
    /// One neighbour: where a branch meets the contour.
    End,
    /// Three or more neighbours (a cluster of such pixels is one node).
    Junction,
    /// A lone pixel, or the pixel chosen to cut a loop without other nodes.
    Other,
}

/// A node: its pixels (row-major indices) and kind.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub kind: NodeKind,
    pub pixels: Vec<usize>,
}

/// A chain of pixels from a pixel of node `a` to a pixel of node `b`, both included.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    pub a: usize,
    pub b: usize,
    pub pixels: Vec<usize>,
}

impl Branch {
    /// Length of the 8-connected chain (pixels; diagonal steps count sqrt 2).
    pub fn length(&self, w: usize) -> f64 {
        self.pixels
            .windows(2)
            .map(|p| {
                let dx = (p[0] % w) as f64 - (p[1] % w) as f64;
                let dy = (p[0] / w) as f64 - (p[1] / w) as f64;
                dx.hypot(dy)
            })
            .sum()
    }

    /// The node at the other end from `n`.
    pub fn other(&self, n: usize) -> usize {
        if self.a == n { self.b } else { self.a }
    }
}

/// Nodes and branches of a one-pixel-wide skeleton on a `w x h` grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Graph {
    pub w: usize,
    pub h: usize,
    pub nodes: Vec<Node>,
    pub branches: Vec<Branch>,
}

impl Graph {
    /// Number of branch ends at node `n` (a loop counts twice).
    pub fn degree(&self, n: usize) -> usize {
        self.branches
            .iter()
            .map(|b| usize::from(b.a == n) + usize::from(b.b == n))
            .sum()
    }

    /// Indices of the end-point nodes.
    pub fn ends(&self) -> Vec<usize> {
        (0..self.nodes.len())
            .filter(|&n| self.nodes[n].kind == NodeKind::End)
            .collect()
    }
}

fn neighbours(grid: &[bool], w: usize, h: usize, i: usize) -> impl Iterator<Item = usize> + '_ {
    let (x, y) = ((i % w) as i32, (i / w) as i32);
    RING.iter().filter_map(move |(dx, dy)| {
        let (nx, ny) = (x + dx, y + dy);
        (nx >= 0 && ny >= 0 && (nx as usize) < w && (ny as usize) < h)
            .then(|| ny as usize * w + nx as usize)
            .filter(|&j| grid[j])
    })
}

/// Builds the graph of a thinned skeleton.
pub fn build(grid: &[bool], w: usize, h: usize) -> Graph {
    let (nodes, node_of) = find_nodes(grid, w, h);
    let mut t = Tracer {
        grid,
        w,
        h,
        nodes,
        node_of,
        used: vec![false; w * h],
        branches: Vec::new(),
        direct: Vec::new(),
    };
    for s in 0..t.nodes.len() {
        t.branches_of(s);
    }
    // Loops without any node: cut each at one pixel.
    for (i, &on) in grid.iter().enumerate() {
        if on && t.node_of[i].is_none() && !t.used[i] {
            let id = t.nodes.len();
            t.nodes.push(Node {
                kind: NodeKind::Other,
                pixels: vec![i],
            });
            t.node_of[i] = Some(id);
            t.branches_of(id);
        }
    }
    Graph {
        w,
        h,
        nodes: t.nodes,
        branches: t.branches,
    }
}

/// The nodes of a skeleton: every pixel without exactly two neighbours, each 8-connected
/// cluster of junction pixels (three or more neighbours) as one; and each pixel's node.
fn find_nodes(grid: &[bool], w: usize, h: usize) -> (Vec<Node>, Vec<Option<usize>>) {
    let n = w * h;
    let degree: Vec<usize> = (0..n)
        .map(|i| {
            if grid[i] {
                neighbours(grid, w, h, i).count()
            } else {
                0
            }
        })
        .collect();
    let mut node_of: Vec<Option<usize>> = vec![None; n];
    let mut nodes: Vec<Node> = Vec::new();
    for i in 0..n {
        if !grid[i] || degree[i] == 2 || node_of[i].is_some() {
            continue;
        }
        let id = nodes.len();
        let (kind, pixels) = match degree[i] {
            1 => (NodeKind::End, vec![i]),
            0 => (NodeKind::Other, vec![i]),
            _ => {
                // Flood the 8-connected cluster of junction pixels.
                let mut cluster = vec![i];
                node_of[i] = Some(id);
                let mut k = 0;
                while k < cluster.len() {
                    let c = cluster[k];
                    k += 1;
                    for j in neighbours(grid, w, h, c) {
                        if degree[j] >= 3 && node_of[j].is_none() {
                            node_of[j] = Some(id);
                            cluster.push(j);
                        }
                    }
                }
                (NodeKind::Junction, cluster)
            }
        };
        for &p in &pixels {
            node_of[p] = Some(id);
        }
        nodes.push(Node { kind, pixels });
    }
    (nodes, node_of)
}

/// Follows the branches out of the nodes, marking the chain pixels it has walked.
struct Tracer<'a> {
    grid: &'a [bool],
    w: usize,
    h: usize,
    nodes: Vec<Node>,
    node_of: Vec<Option<usize>>,
    used: Vec<bool>,
    branches: Vec<Branch>,
    /// Two-pixel branches between touching nodes already recorded (by their pixels).
    direct: Vec<(usize, usize)>,
}

impl Tracer<'_> {
    /// Every branch leaving node `start` not walked yet.
    fn branches_of(&mut self, start: usize) {
        let pixels = self.nodes[start].pixels.clone();
        for p in pixels {
            for q in neighbours(self.grid, self.w, self.h, p).collect::<Vec<_>>() {
                if let Some(m) = self.node_of[q] {
                    // Two nodes touching: a branch of two pixels, recorded once.
                    let key = (p.min(q), p.max(q));
                    if m != start && !self.direct.contains(&key) {
                        self.direct.push(key);
                        self.branches.push(Branch {
                            a: start,
                            b: m,
                            pixels: vec![p, q],
                        });
                    }
                } else if !self.used[q] {
                    let (end, pixels) = self.chain(start, p, q);
                    self.branches.push(Branch {
                        a: start,
                        b: end,
                        pixels,
                    });
                }
            }
        }
    }

    /// The chain from node pixel `p` through its free neighbour `q` to the next node
    /// (`start` itself when the chain closes back on itself): that node and the pixels.
    fn chain(&mut self, start: usize, p: usize, q: usize) -> (usize, Vec<usize>) {
        let mut chain = vec![p, q];
        self.used[q] = true;
        let (mut prev, mut cur) = (p, q);
        loop {
            let next: Vec<usize> = neighbours(self.grid, self.w, self.h, cur)
                .filter(|&j| j != prev && !(chain.len() == 2 && j == p))
                .collect();
            if let Some(&j) = next.iter().find(|&&j| self.node_of[j].is_some()) {
                chain.push(j);
                return (self.node_of[j].expect("checked"), chain);
            }
            match next.iter().find(|&&j| !self.used[j]) {
                Some(&j) => {
                    self.used[j] = true;
                    chain.push(j);
                    prev = cur;
                    cur = j;
                }
                None => return (start, chain), // closed back on itself
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_from(rows: &[&str]) -> (Vec<bool>, usize, usize) {
        let h = rows.len();
        let w = rows[0].len();
        let g = rows
            .iter()
            .flat_map(|r| r.chars().map(|c| c == '#'))
            .collect();
        (g, w, h)
    }

    #[test]
    fn a_t_shape_has_three_ends_one_junction_three_branches() {
        let (g, w, h) = grid_from(&[
            ".........",
            ".#######.",
            "....#....",
            "....#....",
            "....#....",
            ".........",
        ]);
        let graph = build(&g, w, h);
        assert_eq!(graph.ends().len(), 3);
        let junctions = graph
            .nodes
            .iter()
            .filter(|n| n.kind == NodeKind::Junction)
            .count();
        assert_eq!(junctions, 1);
        assert_eq!(graph.branches.len(), 3);
        let total: f64 = graph.branches.iter().map(|b| b.length(w)).sum();
        // The junction is the 4-pixel cluster around the crossing; each arm is 2 long.
        assert!((total - 6.0).abs() < 1e-9, "{total}");
    }

    #[test]
    fn a_plain_loop_is_cut_once() {
        let (g, w, h) = grid_from(&[
            ".......", "...#...", "..#.#..", ".#...#.", "..#.#..", "...#...", ".......",
        ]);
        let graph = build(&g, w, h);
        assert_eq!(graph.nodes.len(), 1);
        assert_eq!(graph.branches.len(), 1);
        assert_eq!(graph.degree(0), 2);
    }
}
