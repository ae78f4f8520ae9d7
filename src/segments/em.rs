//! The extended EM of Latecki & Lakaemper (Sect. 1 of the paper cites it for grouping edge
//! pixels into linear structures), run on one chain at a time.
//!
//! Model: the chain's pixels are drawn from a mixture of line segments with Gaussian
//! perpendicular noise (`em_sigma`) plus a uniform outlier component, whose density equals
//! that of a pixel `em_outlier` pixels off a line. E-step: soft assignment of each pixel to
//! the segments; M-step: weighted total-least-squares refit of each segment. The extension
//! (their "split / merge / insert" steps) runs between EM rounds: a segment whose pixels are
//! not contiguous along the chain, or stray farther than `split_tolerance` from its line
//! (averaged over `fit_window` pixels), is split; a segment with fewer than `min_support` pixels is removed (its pixels go to
//! its neighbours or become unexplained); collinear neighbours (angle below `merge_angle_deg`, joint fit within
//! `split_tolerance`) are merged; runs of unexplained pixels become new segments.
//!
//! Departure, for speed and determinism: the components are those of one chain, and a pixel
//! competes only among the segment it belongs to and that segment's two neighbours along the
//! chain, so one round is linear in the number of pixels. Initialisation is split-and-merge.

use super::lines::{self, Line, Moments};
use crate::params::SegmentParams;

/// One fitted segment of a chain: its line and its pixels (indices into the chain, in chain
/// order; for a closed chain a run may wrap past the last index).
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    pub line: Line,
    pub pixels: Vec<usize>,
}

struct State<'a> {
    pts: &'a [[f64; 2]],
    closed: bool,
    lines: Vec<Line>,
    /// Projected extent `[t_min, t_max]` of each line's pixels.
    ext: Vec<[f64; 2]>,
    /// The line each pixel last belonged to (its window centre).
    home: Vec<usize>,
    /// Hard assignment; `None`: explained best by the outlier component.
    assign: Vec<Option<usize>>,
}

/// Runs the extended EM on a chain, initialised with split-and-merge `pieces`.
pub fn refine(
    pts: &[[f64; 2]],
    closed: bool,
    pieces: &[[usize; 2]],
    p: &SegmentParams,
) -> Vec<Fitted> {
    let n = pts.len();
    let mut runs: Vec<Vec<usize>> = pieces
        .iter()
        .enumerate()
        .map(|(j, &[s, e])| {
            let end = if !closed && j + 1 == pieces.len() {
                e + 1
            } else {
                e
            };
            (s..end).map(|i| i % n).collect()
        })
        .collect();
    let mut state = State::from_runs(pts, closed, &runs);
    for _ in 0..p.em_rounds.max(1) {
        if state.lines.is_empty() {
            return Vec::new();
        }
        for _ in 0..p.em_iterations {
            if !state.step(p) {
                break;
            }
        }
        let next = restructure(&state, p);
        state = State::from_runs(pts, closed, &next);
        if next == runs {
            break;
        }
        runs = next;
    }
    let final_runs = state.runs();
    final_runs
        .into_iter()
        .zip(state.lines.iter())
        .filter(|(r, _)| r.len() >= 2)
        .map(|(pixels, &line)| Fitted { line, pixels })
        .collect()
}

/// `exp(a)`, without calling `exp` where it would underflow to 0 anyway: a pixel far from
/// a neighbouring line gives exponents in the thousands, and libm's underflow path is slow.
#[inline]
fn responsibility(a: f64) -> f64 {
    // Below about −745.13 `exp` returns +0 (round to nearest); the subnormals above are kept.
    if a < -746.0 { 0.0 } else { a.exp() }
}

impl<'a> State<'a> {
    fn from_runs(pts: &'a [[f64; 2]], closed: bool, runs: &[Vec<usize>]) -> Self {
        let n = pts.len();
        let mut home = vec![usize::MAX; n];
        let mut assign = vec![None; n];
        let mut lines = Vec::with_capacity(runs.len());
        for (k, run) in runs.iter().enumerate() {
            let sel: Vec<[f64; 2]> = run.iter().map(|&i| pts[i]).collect();
            lines.push(lines::fit(&sel).expect("a run has pixels"));
            for &i in run {
                home[i] = k;
                assign[i] = Some(k);
            }
        }
        // Pixels of no run take the nearest earlier run along the chain as home.
        let mut last = 0;
        for h in home.iter_mut() {
            if *h == usize::MAX {
                *h = last;
            } else {
                last = *h;
            }
        }
        let mut s = State {
            pts,
            closed,
            ext: vec![[0.0, 0.0]; lines.len()],
            lines,
            home,
            assign,
        };
        s.update_extents();
        s
    }

    /// The lines a pixel with home `k` competes for.
    fn window(&self, k: usize) -> [Option<usize>; 3] {
        let m = self.lines.len();
        let prev = if k > 0 {
            Some(k - 1)
        } else if self.closed && m > 2 {
            Some(m - 1)
        } else {
            None
        };
        let next = if k + 1 < m {
            Some(k + 1)
        } else if self.closed && m > 2 {
            Some(0)
        } else {
            None
        };
        [Some(k), prev, next]
    }

    /// Distance of `q` to line `k`'s segment (perpendicular, plus overshoot past its extent).
    fn seg_dist2(&self, k: usize, q: [f64; 2]) -> f64 {
        let l = &self.lines[k];
        let t = l.t(q);
        let over = (self.ext[k][0] - t).max(t - self.ext[k][1]).max(0.0);
        l.dist(q).powi(2) + over * over
    }

    /// One E-step and M-step. Returns whether any hard assignment changed.
    fn step(&mut self, p: &SegmentParams) -> bool {
        let inv = 1.0 / (2.0 * p.em_sigma * p.em_sigma);
        let outlier = (-p.em_outlier * p.em_outlier * inv).exp();
        let mut moments = vec![Moments::default(); self.lines.len()];
        let mut changed = false;
        for i in 0..self.pts.len() {
            let q = self.pts[i];
            let mut r = [0.0; 3];
            let cand = self.window(self.home[i]);
            let mut total = outlier;
            for (slot, k) in cand.iter().enumerate() {
                if let Some(k) = *k {
                    r[slot] = responsibility(-self.seg_dist2(k, q) * inv);
                    total += r[slot];
                }
            }
            let mut best = (outlier, None);
            for (slot, k) in cand.iter().enumerate() {
                if let Some(k) = *k {
                    moments[k].add(q, r[slot] / total);
                    if r[slot] > best.0 {
                        best = (r[slot], Some(k));
                    }
                }
            }
            if best.1 != self.assign[i] {
                changed = true;
                self.assign[i] = best.1;
            }
            if let Some(k) = best.1 {
                self.home[i] = k;
            }
        }
        for (k, m) in moments.iter().enumerate() {
            if let Some(l) = m.line() {
                self.lines[k] = l;
            }
        }
        self.update_extents();
        changed
    }

    fn update_extents(&mut self) {
        for e in self.ext.iter_mut() {
            *e = [f64::INFINITY, f64::NEG_INFINITY];
        }
        for (i, a) in self.assign.iter().enumerate() {
            if let Some(k) = *a {
                let t = self.lines[k].t(self.pts[i]);
                self.ext[k][0] = self.ext[k][0].min(t);
                self.ext[k][1] = self.ext[k][1].max(t);
            }
        }
    }

    /// Each line's hard-assigned pixels in chain order (a closed chain's run starts after its
    /// largest gap, so a run across the wrap stays in order).
    fn runs(&self) -> Vec<Vec<usize>> {
        let mut runs = vec![Vec::new(); self.lines.len()];
        for (i, a) in self.assign.iter().enumerate() {
            if let Some(k) = *a {
                runs[k].push(i);
            }
        }
        if self.closed {
            let n = self.pts.len();
            for run in runs.iter_mut().filter(|r| r.len() > 1) {
                let len = run.len();
                let widest = (0..len)
                    .max_by_key(|&j| ((run[(j + 1) % len] + n - run[j]) % n, j))
                    .unwrap_or(0);
                run.rotate_left((widest + 1) % len);
            }
        }
        runs
    }
}

/// The extension step: split, insert, merge. Returns the new runs in chain order.
fn restructure(s: &State, p: &SegmentParams) -> Vec<Vec<usize>> {
    let n = s.pts.len();
    let mut out: Vec<Vec<usize>> = Vec::new();
    // Split at gaps along the chain, then where the fit is poor.
    for run in s.runs() {
        let mut piece: Vec<usize> = Vec::new();
        for i in run {
            if let Some(&last) = piece.last()
                && (i + n - last) % n > 1
            {
                out.extend(split_poor(s.pts, std::mem::take(&mut piece), p));
            }
            piece.push(i);
        }
        if !piece.is_empty() {
            out.extend(split_poor(s.pts, piece, p));
        }
    }
    // Insert: runs of unexplained pixels.
    let mut piece: Vec<usize> = Vec::new();
    for i in 0..n {
        if s.assign[i].is_none() {
            piece.push(i);
        } else if !piece.is_empty() {
            if piece.len() >= p.min_support {
                out.extend(split_poor(s.pts, std::mem::take(&mut piece), p));
            }
            piece.clear();
        }
    }
    if piece.len() >= p.min_support {
        out.extend(split_poor(s.pts, piece, p));
    }
    // Poor support: a run too small to be a chain of its own goes back to its neighbours.
    out.retain(|r| r.len() >= p.min_support.max(2));
    // Chain order: by the position of the run's first pixel (a wrapping run counts from its
    // start, late in the chain).
    out.sort_by_key(|r| r[0]);
    merge_collinear(s.pts, out, s.closed, p)
}

/// Splits a run while its TLS line fits poorly ([`lines::deviation`] over `fit_window` pixels
/// above `split_tolerance`), at the pixel farthest from the chord of its two ends (the
/// split-and-merge rule, which cuts an arc in its middle and a hooked end where the hook
/// starts). Pieces too small to support a segment are then removed by the caller, which leaves
/// the rounded-off end of a corner unexplained for corner completion to restore.
fn split_poor(pts: &[[f64; 2]], run: Vec<usize>, p: &SegmentParams) -> Vec<Vec<usize>> {
    let mut todo = vec![run];
    let mut done = Vec::new();
    while let Some(r) = todo.pop() {
        let sel: Vec<[f64; 2]> = r.iter().map(|&i| pts[i]).collect();
        let poor = r.len() > 2
            && lines::fit(&sel)
                .is_some_and(|l| lines::deviation(&sel, &l, p.fit_window).0 > p.split_tolerance);
        if !poor {
            done.push(r);
            continue;
        }
        let (a, b) = (sel[0], sel[sel.len() - 1]);
        let j = (1..sel.len() - 1)
            .max_by(|&u, &v| {
                let (du, dv) = (
                    lines::chord_dist(sel[u], a, b),
                    lines::chord_dist(sel[v], a, b),
                );
                du.total_cmp(&dv).then(v.cmp(&u))
            })
            .unwrap_or(1);
        todo.push(r[j..].to_vec());
        todo.push(r[..=j].to_vec());
    }
    done
}

/// Joins neighbouring runs (cyclically on a closed chain) while they are collinear.
fn merge_collinear(
    pts: &[[f64; 2]],
    mut runs: Vec<Vec<usize>>,
    closed: bool,
    p: &SegmentParams,
) -> Vec<Vec<usize>> {
    let cos_max = p.merge_angle_deg.to_radians().cos();
    let fits = |a: &[usize], b: &[usize]| -> bool {
        let la = lines::fit(&a.iter().map(|&i| pts[i]).collect::<Vec<_>>());
        let lb = lines::fit(&b.iter().map(|&i| pts[i]).collect::<Vec<_>>());
        let (Some(la), Some(lb)) = (la, lb) else {
            return false;
        };
        let cos = (la.d[0] * lb.d[0] + la.d[1] * lb.d[1]).abs();
        if cos < cos_max {
            return false;
        }
        let sel: Vec<[f64; 2]> = a.iter().chain(b).map(|&i| pts[i]).collect();
        lines::fit(&sel)
            .is_some_and(|l| lines::deviation(&sel, &l, p.fit_window).0 <= p.split_tolerance)
    };
    let mut k = 0;
    while runs.len() > 1 && k < runs.len() {
        let next = if k + 1 < runs.len() {
            k + 1
        } else if closed && runs.len() > 2 {
            0
        } else {
            break;
        };
        if fits(&runs[k], &runs[next]) {
            let b = runs.remove(next);
            let at = if next < k { k - 1 } else { k };
            runs[at].extend(b);
            k = at;
        } else {
            k += 1;
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn responsibilities_are_exp_bit_for_bit_where_it_underflows_too() {
        for a in [
            0.0, -1.0, -700.0, -708.5, -745.0, -745.13, -745.2, -746.0, -800.0, -1e9,
        ] {
            assert_eq!(responsibility(a).to_bits(), a.exp().to_bits(), "{a}");
        }
        let mut a = -740.0;
        while a > -750.0 {
            assert_eq!(responsibility(a).to_bits(), a.exp().to_bits(), "{a}");
            a -= 0.001;
        }
    }

    #[test]
    fn a_chain_too_small_to_support_a_segment_gives_none() {
        let pts: Vec<[f64; 2]> = (0..10).map(|i| [i as f64, 3.0]).collect();
        let p = SegmentParams::default();
        assert!(p.min_support > pts.len());
        assert!(refine(&pts, false, &[[0, 9]], &p).is_empty());
    }

    #[test]
    fn em_moves_a_misplaced_break_to_the_corner() {
        let mut pts: Vec<[f64; 2]> = (0..30).map(|i| [i as f64, 0.0]).collect();
        pts.extend((1..25).map(|i| [29.0, i as f64]));
        let p = SegmentParams::default();
        // A poor initialisation: the break 6 pixels before the corner (index 29).
        let fitted = refine(&pts, false, &[[0, 23], [23, pts.len() - 1]], &p);
        assert_eq!(fitted.len(), 2, "{fitted:?}");
        let last_of_first = *fitted[0].pixels.last().unwrap();
        assert!((27..=30).contains(&last_of_first), "{fitted:?}");
        assert!(fitted[1].pixels.iter().all(|&i| i >= 27), "{fitted:?}");
        assert!(fitted[0].line.d[1].abs() < 1e-6 && fitted[1].line.d[0].abs() < 0.02);
    }
}
