//! Skeleton pruning by contour partitioning (Bai, Latecki, Liu, "Skeleton Pruning by Contour
//! Partitioning with Discrete Curve Evolution", PAMI 2007, Sects. 3-4): a skeleton point is
//! kept only if its generating contour points lie on different segments of the contour, the
//! segments being the arcs between consecutive convex DCE vertices.
//!
//! Discrete version: the generating points of a pixel are its nearest border pixel (the
//! feature transform) and those of its 4-neighbours; a pixel is marked when its feature and a
//! neighbour's feature lie on different segments. The marked band (one or two pixels wide) is
//! then thinned to one pixel by deleting simple points, nearest-to-the-border first, so the
//! skeleton keeps its topology and stays centred.

use super::distance::{FeatureTransform, NO_FEATURE};

/// Which contour segment each border pixel belongs to (`None` for pixels that are not border
/// pixels); row-major like the feature transform.
pub type SegmentLabels = Vec<Option<u32>>;

/// Marks every inside pixel whose feature and an 8-neighbour's feature lie on different
/// segments (Bai et al. 2007, Sect. 4: "skeleton growing" with the partition as the test).
/// The 8-neighbourhood matters at the tips: consecutive border pixels are often diagonal
/// neighbours, and a branch must reach the border pixel at its convex vertex.
pub fn mark(inside: &[bool], ft: &FeatureTransform, labels: &SegmentLabels) -> Vec<bool> {
    let (w, h) = (ft.width, ft.height);
    let seg = |i: usize| -> Option<u32> {
        let f = ft.feature[i];
        if f == NO_FEATURE {
            None
        } else {
            labels[f as usize]
        }
    };
    let mut out = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if !inside[i] {
                continue;
            }
            let Some(a) = seg(i) else { continue };
            // Each unordered pair once: east, south-west, south, south-east.
            for j in [
                (x + 1 < w).then(|| i + 1),
                (x > 0 && y + 1 < h).then(|| i + w - 1),
                (y + 1 < h).then(|| i + w),
                (x + 1 < w && y + 1 < h).then(|| i + w + 1),
            ]
            .into_iter()
            .flatten()
            {
                if inside[j] && seg(j).is_some_and(|b| b != a) {
                    out[i] = true;
                    out[j] = true;
                }
            }
        }
    }
    out
}

/// Fills the gaps of the marked band: unmarked pixels enclosed by marked ones that reach
/// neither the background nor a border pixel (4-connected). Without this, thinning would
/// keep a small loop around each such gap; loops around the shape's holes stay, since a
/// hole's border pixels are reachable inside them.
pub fn fill_gaps(grid: &mut [bool], inside: &[bool], is_border: &[bool], w: usize, h: usize) {
    let mut reach = vec![false; w * h];
    let mut stack: Vec<usize> = (0..w * h)
        .filter(|&i| !grid[i] && (!inside[i] || is_border[i]))
        .collect();
    for &i in &stack {
        reach[i] = true;
    }
    while let Some(i) = stack.pop() {
        let (x, y) = (i % w, i / w);
        let next = [
            (x > 0).then(|| i - 1),
            (x + 1 < w).then(|| i + 1),
            (y > 0).then(|| i - w),
            (y + 1 < h).then(|| i + w),
        ];
        for j in next.into_iter().flatten() {
            if !grid[j] && !reach[j] {
                reach[j] = true;
                stack.push(j);
            }
        }
    }
    for i in 0..w * h {
        if !grid[i] && !reach[i] {
            grid[i] = true;
        }
    }
}

/// Offsets of the 8 neighbours, counter-clockwise from east (x right, y down: "north" is -y).
pub const RING: [(i32, i32); 8] = [
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
    (-1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
];

/// The 8 neighbours of `(x, y)` in `grid` (outside the grid counts as empty).
pub fn ring(grid: &[bool], w: usize, h: usize, x: usize, y: usize) -> [bool; 8] {
    let mut r = [false; 8];
    for (k, (dx, dy)) in RING.iter().enumerate() {
        let (nx, ny) = (x as i32 + dx, y as i32 + dy);
        if nx >= 0 && ny >= 0 && (nx as usize) < w && (ny as usize) < h {
            r[k] = grid[ny as usize * w + nx as usize];
        }
    }
    r
}

/// Yokoi's 8-connectivity number: 1 exactly when deleting the pixel changes no topology
/// (a simple point, or an end point).
pub fn connectivity8(r: &[bool; 8]) -> i32 {
    let c = |k: usize| i32::from(!r[k % 8]);
    [0, 2, 4, 6]
        .iter()
        .map(|&k| c(k) - c(k) * c(k + 1) * c(k + 2))
        .sum()
}

/// Which pixels thinning must keep besides those that carry the topology.
#[derive(Debug, Clone, Copy)]
pub enum Keep<'a> {
    /// Every end point (thin lines without shortening them).
    Ends,
    /// These pixels (the convex DCE vertices where branches meet the contour); all other end
    /// points are spurs and are eaten, so every surviving branch ends at an anchor or a loop.
    Anchors(&'a [bool]),
}

/// Thins `grid` to one pixel by repeatedly deleting simple points in the order of increasing
/// `ft` distance (nearest to the border first), keeping what `keep` says.
pub fn thin(grid: &mut [bool], w: usize, h: usize, ft: &FeatureTransform, keep: Keep) {
    let mut order: Vec<usize> = (0..w * h).filter(|&i| grid[i]).collect();
    order.sort_by_key(|&i| (ft.dist2[i], i));
    loop {
        let mut changed = false;
        for &i in &order {
            if !grid[i] {
                continue;
            }
            if let Keep::Anchors(a) = keep
                && a[i]
            {
                continue;
            }
            let r = ring(grid, w, h, i % w, i / w);
            let neighbours = r.iter().filter(|&&b| b).count();
            if connectivity8(&r) != 1 || neighbours == 0 {
                continue;
            }
            if neighbours == 1 && matches!(keep, Keep::Ends) {
                continue;
            }
            grid[i] = false;
            changed = true;
        }
        if !changed {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::distance::feature_transform;

    #[test]
    fn connectivity_number_of_simple_and_bridge_pixels() {
        // Bridge between west and east: not simple.
        let mut r = [false; 8];
        r[0] = true;
        r[4] = true;
        assert_eq!(connectivity8(&r), 2);
        // End point: simple.
        let mut r = [false; 8];
        r[2] = true;
        assert_eq!(connectivity8(&r), 1);
        // Interior pixel (all neighbours set): not deletable.
        assert_eq!(connectivity8(&[true; 8]), 0);
        // Corner of a blob: simple.
        let r = [true, true, true, false, false, false, false, false];
        assert_eq!(connectivity8(&r), 1);
    }

    #[test]
    fn thinning_a_thick_bar_leaves_a_connected_line() {
        let (w, h) = (20, 7);
        let mut grid = vec![false; w * h];
        for y in 2..5 {
            for x in 2..18 {
                grid[y * w + x] = true;
            }
        }
        let border: Vec<bool> = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                !(2..18).contains(&x) || !(2..5).contains(&y)
            })
            .collect();
        let ft = feature_transform(&border, w, h);
        let mut ends = grid.clone();
        thin(&mut ends, w, h, &ft, Keep::Ends);
        // Kept end points: a one-pixel line along the middle row (its ends may bend a pixel).
        let n = ends.iter().filter(|&&b| b).count();
        assert!((14..=16).contains(&n), "{n}");
        assert!((3..17).all(|x| ends[3 * w + x]));
        // One anchor at the left end: the line shrinks towards it, leaving the anchor only.
        let mut anchors = vec![false; w * h];
        anchors[3 * w + 2] = true;
        thin(&mut grid, w, h, &ft, Keep::Anchors(&anchors));
        assert_eq!(grid.iter().filter(|&&b| b).count(), 1);
        assert!(grid[3 * w + 2]);
    }
}
