//! Edge linking: the pixels of a thin edge image become ordered chains (8-connectivity), split
//! at junctions.
//!
//! A pixel is a junction when its 8 neighbours form three or more separate runs around it (the
//! crossing number of Rutovitz); junction pixels end chains and are shared by the chains that
//! meet there, so their segments stay connected. Chains are traced from raster-order starts,
//! preferring 4-neighbours, so that the two-pixel "staircase" corners of digital lines do not
//! leave one-pixel spurs. Output order is deterministic.

use crate::edges::EdgeMap;

/// An ordered run of edge pixels `[x, y]`, consecutive pixels 8-adjacent. `closed`: the last
/// pixel is adjacent to the first (a loop with no junction on it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Chain {
    pub pixels: Vec<[u32; 2]>,
    pub closed: bool,
}

/// Links the edge pixels of `edges` into chains; chains with fewer than `min_pixels` pixels are
/// dropped.
pub fn link(edges: &EdgeMap, min_pixels: usize) -> Vec<Chain> {
    let (w, h) = (edges.width() as usize, edges.height() as usize);
    let pw = w + 2;
    // Padded 0/1 map so that every pixel has 8 neighbours in the buffer.
    let mut on = vec![false; pw * (h + 2)];
    let raw = edges.binary.as_raw();
    for y in 0..h {
        for x in 0..w {
            on[(y + 1) * pw + x + 1] = raw[y * w + x] > 0;
        }
    }
    // Neighbour offsets, 4-neighbours first.
    let p = pw as isize;
    let step: [isize; 8] = [-1, 1, -p, p, -p - 1, -p + 1, p - 1, p + 1];
    // Clockwise ring N, NE, E, SE, S, SW, W, NW for the crossing number.
    let ring: [isize; 8] = [-p, -p + 1, 1, p + 1, p, p - 1, -1, -p - 1];
    let at = |i: usize, d: isize| (i as isize + d) as usize;
    let junction: Vec<bool> = (0..on.len())
        .map(|i| {
            on[i] && {
                let runs = (0..8)
                    .filter(|&k| !on[at(i, ring[k])] && on[at(i, ring[(k + 1) % 8])])
                    .count();
                runs >= 3
            }
        })
        .collect();
    let free = |i: usize, visited: &[bool]| on[i] && !junction[i] && !visited[i];
    let mut visited = vec![false; on.len()];
    let mut chains = Vec::new();
    // A diagonal step must not cut the corner of a junction: the two 4-neighbours it passes
    // between are `cur + dx` and `cur + dy`.
    let cuts_junction = |cur: usize, k: usize| {
        k >= 4 && {
            let d = step[k];
            let dx = if d == -p - 1 || d == p - 1 { -1 } else { 1 };
            let dy = if d < 0 { -p } else { p };
            junction[at(cur, dx)] || junction[at(cur, dy)]
        }
    };
    let walk = |start: usize, visited: &mut Vec<bool>| -> Vec<usize> {
        let mut out = Vec::new();
        let mut cur = start;
        while let Some(next) = (0..8)
            .filter(|&k| !cuts_junction(cur, k))
            .map(|k| at(cur, step[k]))
            .find(|&j| free(j, visited))
        {
            visited[next] = true;
            out.push(next);
            cur = next;
        }
        out
    };
    let junction_next_to = |i: usize| step.iter().map(|&d| at(i, d)).find(|&j| junction[j]);
    for start in 0..on.len() {
        if !free(start, &visited) {
            continue;
        }
        visited[start] = true;
        let forward = walk(start, &mut visited);
        let backward = walk(start, &mut visited);
        let mut idx: Vec<usize> = backward.into_iter().rev().collect();
        idx.push(start);
        idx.extend(forward);
        let (first, last) = (idx[0], idx[idx.len() - 1]);
        let adjacent = step.iter().any(|&d| at(first, d) == last);
        let closed = idx.len() >= 4 && adjacent;
        if !closed {
            if let Some(j) = junction_next_to(first) {
                idx.insert(0, j);
            }
            if let Some(j) = junction_next_to(last) {
                idx.push(j);
            }
        }
        if idx.len() < min_pixels.max(2) {
            continue;
        }
        let pixels = idx
            .iter()
            .map(|&i| [(i % pw - 1) as u32, (i / pw - 1) as u32])
            .collect();
        chains.push(Chain { pixels, closed });
    }
    chains
}

#[cfg(test)]
mod tests {
    use super::*;

    fn adjacent(a: [u32; 2], b: [u32; 2]) -> bool {
        a != b && a[0].abs_diff(b[0]) <= 1 && a[1].abs_diff(b[1]) <= 1
    }

    #[test]
    fn a_staircase_line_is_one_chain() {
        // Digital line of slope 1/2 drawn with 4-connected steps.
        let pts: Vec<(u32, u32)> = (0..20).flat_map(|x| [(x, 2 + x / 2)]).collect();
        let chains = link(&EdgeMap::of_pixels(25, 15, &pts), 2);
        assert_eq!(chains.len(), 1);
        assert_eq!(chains[0].pixels.len(), 20);
        assert!(!chains[0].closed);
        assert!(chains[0].pixels.windows(2).all(|p| adjacent(p[0], p[1])));
    }

    #[test]
    fn a_t_junction_gives_three_chains_sharing_the_junction() {
        let mut pts: Vec<(u32, u32)> = (2..30).map(|x| (x, 5)).collect();
        pts.extend((6..20).map(|y| (15, y)));
        let chains = link(&EdgeMap::of_pixels(32, 22, &pts), 2);
        assert_eq!(chains.len(), 3, "{chains:?}");
        for c in &chains {
            assert!(c.pixels.contains(&[15, 5]), "{c:?}");
            assert!(c.pixels.windows(2).all(|p| adjacent(p[0], p[1])));
        }
        let total: usize = chains.iter().map(|c| c.pixels.len()).sum();
        assert_eq!(total, pts.len() + 2);
    }

    #[test]
    fn a_loop_is_closed_and_short_chains_dropped() {
        let mut pts = Vec::new();
        for i in 0..10 {
            pts.extend([(5 + i, 5), (15, 5 + i), (15 - i, 15), (5, 15 - i)]);
        }
        pts.extend([(25, 3), (26, 3), (27, 3)]);
        let chains = link(&EdgeMap::of_pixels(30, 20, &pts), 5);
        assert_eq!(chains.len(), 1);
        assert!(chains[0].closed);
        assert_eq!(chains[0].pixels.len(), 40);
    }
}
