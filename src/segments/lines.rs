//! Lines through points: (weighted) total least squares, and the split-and-merge polygonal
//! approximation that initialises the EM (Pavlidis & Horowitz 1974; the split is
//! Ramer-Douglas-Peucker's).

/// An infinite line: a point `c` on it and a unit direction `d`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    pub c: [f64; 2],
    pub d: [f64; 2],
}

impl Line {
    /// Signed position of `p`'s projection along the line, from `c`.
    pub fn t(&self, p: [f64; 2]) -> f64 {
        (p[0] - self.c[0]) * self.d[0] + (p[1] - self.c[1]) * self.d[1]
    }

    /// Perpendicular distance of `p` to the line.
    pub fn dist(&self, p: [f64; 2]) -> f64 {
        ((p[0] - self.c[0]) * self.d[1] - (p[1] - self.c[1]) * self.d[0]).abs()
    }

    /// The point at position `t`.
    pub fn at(&self, t: f64) -> [f64; 2] {
        [self.c[0] + t * self.d[0], self.c[1] + t * self.d[1]]
    }

    /// Intersection with another line; `None` when (nearly) parallel.
    pub fn intersect(&self, o: &Line) -> Option<[f64; 2]> {
        let den = self.d[0] * o.d[1] - self.d[1] * o.d[0];
        if den.abs() < 1e-9 {
            return None;
        }
        let (dx, dy) = (o.c[0] - self.c[0], o.c[1] - self.c[1]);
        Some(self.at((dx * o.d[1] - dy * o.d[0]) / den))
    }
}

/// Weighted second moments of a point set, accumulated incrementally.
#[derive(Debug, Clone, Copy, Default)]
pub struct Moments {
    sw: f64,
    sx: f64,
    sy: f64,
    sxx: f64,
    sxy: f64,
    syy: f64,
}

impl Moments {
    /// Adds `p` with weight `w`.
    pub fn add(&mut self, p: [f64; 2], w: f64) {
        self.sw += w;
        self.sx += w * p[0];
        self.sy += w * p[1];
        self.sxx += w * p[0] * p[0];
        self.sxy += w * p[0] * p[1];
        self.syy += w * p[1] * p[1];
    }

    /// Total weight.
    pub fn weight(&self) -> f64 {
        self.sw
    }

    /// The total-least-squares line: through the weighted centroid along the principal axis of
    /// the scatter matrix (closed-form 2x2 eigenvector). `None` without weight.
    pub fn line(&self) -> Option<Line> {
        if self.sw <= 1e-12 {
            return None;
        }
        let c = [self.sx / self.sw, self.sy / self.sw];
        let cxx = self.sxx / self.sw - c[0] * c[0];
        let cxy = self.sxy / self.sw - c[0] * c[1];
        let cyy = self.syy / self.sw - c[1] * c[1];
        let a = 0.5 * (2.0 * cxy).atan2(cxx - cyy);
        Some(Line {
            c,
            d: [a.cos(), a.sin()],
        })
    }
}

/// The TLS line of `pts` (unweighted); `None` for fewer than one point.
pub fn fit(pts: &[[f64; 2]]) -> Option<Line> {
    let mut m = Moments::default();
    for &p in pts {
        m.add(p, 1.0);
    }
    m.line()
}

/// Largest perpendicular distance of `pts` to `line`, with its index.
pub fn max_dev(pts: &[[f64; 2]], line: &Line) -> (f64, usize) {
    pts.iter()
        .enumerate()
        .map(|(i, &p)| (line.dist(p), i))
        .fold((0.0, 0), |best, x| if x.0 > best.0 { x } else { best })
}

/// How far `pts` (a run along a chain) stray from `line`: the largest magnitude of the signed
/// perpendicular residual averaged over `window` consecutive points (centred, shortened at the
/// ends), with the index where it occurs. Averaging lets pixel noise and the staircase of
/// digital lines pass while a systematic departure (a corner, a curve's sagitta) does not;
/// `window = 1` is the plain maximum distance.
pub fn deviation(pts: &[[f64; 2]], line: &Line, window: usize) -> (f64, usize) {
    let n = pts.len();
    let half = window.max(1) / 2;
    let signed: Vec<f64> = pts
        .iter()
        .map(|p| (p[0] - line.c[0]) * line.d[1] - (p[1] - line.c[1]) * line.d[0])
        .collect();
    // Prefix sums for the running mean.
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    for r in &signed {
        prefix.push(prefix[prefix.len() - 1] + r);
    }
    (0..n)
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(n));
            (((prefix[hi] - prefix[lo]) / (hi - lo) as f64).abs(), i)
        })
        .fold((0.0, 0), |best, x| if x.0 > best.0 { x } else { best })
}

/// Distance of `p` to the chord `a`-`b` (to `a` when they coincide).
pub fn chord_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx.hypot(dy);
    if l < 1e-12 {
        return (p[0] - a[0]).hypot(p[1] - a[1]);
    }
    ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / l
}

/// Split-and-merge of an ordered point chain into pieces `[start, end]` (inclusive indices,
/// consecutive pieces share their break point).
///
/// Split: a piece is cut at its point farthest from the chord while that distance exceeds
/// `tol`. Merge: neighbouring pieces whose union has a TLS line within `tol` of its points
/// ([`deviation`] over `window` points) are joined, best pair first. A `closed` chain is first cut at the point farthest from its
/// first point; its pieces then cover `0..=len` where index `len` stands for point 0 again.
pub fn split_and_merge(pts: &[[f64; 2]], closed: bool, tol: f64, window: usize) -> Vec<[usize; 2]> {
    let n = pts.len();
    if n < 2 {
        return Vec::new();
    }
    let p = |i: usize| pts[i % n];
    let mut todo = if closed {
        let far = (1..n)
            .max_by(|&a, &b| {
                let (da, db) = (dist2(pts[0], pts[a]), dist2(pts[0], pts[b]));
                da.total_cmp(&db).then(b.cmp(&a))
            })
            .unwrap_or(0);
        vec![[far, n], [0, far]]
    } else {
        vec![[0, n - 1]]
    };
    let mut pieces = Vec::new();
    while let Some([s, e]) = todo.pop() {
        let (a, b) = (p(s), p(e));
        let far = (s + 1..e)
            .map(|i| (chord_dist(p(i), a, b), i))
            .fold((0.0, s), |best, x| if x.0 > best.0 { x } else { best });
        if far.0 > tol && e - s >= 2 {
            todo.push([far.1, e]);
            todo.push([s, far.1]);
        } else {
            pieces.push([s, e]);
        }
    }
    merge(&p, pieces, tol, window)
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// Joins neighbouring pieces, best pair first, while the union's TLS deviation stays within
/// `tol`.
fn merge(
    p: &dyn Fn(usize) -> [f64; 2],
    mut pieces: Vec<[usize; 2]>,
    tol: f64,
    window: usize,
) -> Vec<[usize; 2]> {
    let dev = |s: usize, e: usize| -> f64 {
        let pts: Vec<[f64; 2]> = (s..=e).map(p).collect();
        fit(&pts).map_or(f64::INFINITY, |l| deviation(&pts, &l, window).0)
    };
    let mut cost: Vec<f64> = pieces.windows(2).map(|w| dev(w[0][0], w[1][1])).collect();
    loop {
        let best = cost
            .iter()
            .enumerate()
            .filter(|c| *c.1 <= tol)
            .min_by(|a, b| a.1.total_cmp(b.1).then(a.0.cmp(&b.0)));
        let Some((k, _)) = best else { break };
        pieces[k][1] = pieces[k + 1][1];
        pieces.remove(k + 1);
        cost.remove(k);
        if k > 0 {
            cost[k - 1] = dev(pieces[k - 1][0], pieces[k][1]);
        }
        if k < cost.len() {
            cost[k] = dev(pieces[k][0], pieces[k + 1][1]);
        }
    }
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tls_recovers_a_steep_line() {
        let pts: Vec<[f64; 2]> = (0..30).map(|i| [3.0 + 0.1 * i as f64, i as f64]).collect();
        let l = fit(&pts).unwrap();
        assert!(max_dev(&pts, &l).0 < 1e-9);
        assert!((l.d[0].abs() - 0.1 / 1.01f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn intersection_of_two_axes() {
        let a = Line {
            c: [2.0, 5.0],
            d: [1.0, 0.0],
        };
        let b = Line {
            c: [7.0, -1.0],
            d: [0.0, 1.0],
        };
        let x = a.intersect(&b).unwrap();
        assert!((x[0] - 7.0).abs() < 1e-12 && (x[1] - 5.0).abs() < 1e-12);
        assert!(a.intersect(&a).is_none());
    }

    #[test]
    fn deviation_averages_noise_but_not_a_bump() {
        let line = Line {
            c: [0.0, 0.0],
            d: [1.0, 0.0],
        };
        // Alternating +-1 noise: each point 1 px off, the running mean of 5 about 0.2.
        let zigzag: Vec<[f64; 2]> = (0..20)
            .map(|i| [i as f64, if i % 2 == 0 { 1.0 } else { -1.0 }])
            .collect();
        assert!((deviation(&zigzag, &line, 1).0 - 1.0).abs() < 1e-12);
        assert!(deviation(&zigzag, &line, 5).0 <= 0.34);
        // A bump of five points 1.5 px off keeps its height.
        let bump: Vec<[f64; 2]> = (0..20)
            .map(|i| [i as f64, if (8..13).contains(&i) { 1.5 } else { 0.0 }])
            .collect();
        let (d, at) = deviation(&bump, &line, 5);
        assert!((d - 1.5).abs() < 1e-12 && at == 10, "{d} at {at}");
    }

    #[test]
    fn an_l_shape_splits_at_its_corner() {
        let mut pts: Vec<[f64; 2]> = (0..20).map(|i| [i as f64, 0.0]).collect();
        pts.extend((1..15).map(|i| [19.0, i as f64]));
        let pieces = split_and_merge(&pts, false, 1.0, 1);
        assert_eq!(pieces, vec![[0, 19], [19, 33]]);
    }

    #[test]
    fn a_closed_square_gives_four_pieces() {
        let mut pts = Vec::new();
        for i in 0..10 {
            let f = i as f64;
            pts.push([f, 0.0]);
        }
        for i in 0..10 {
            pts.push([10.0, i as f64]);
        }
        for i in 0..10 {
            pts.push([10.0 - i as f64, 10.0]);
        }
        for i in 0..10 {
            pts.push([0.0, 10.0 - i as f64]);
        }
        let pieces = split_and_merge(&pts, true, 1.0, 1);
        assert_eq!(pieces.len(), 4, "{pieces:?}");
        assert_eq!(pieces.last().unwrap()[1], 40);
    }
}
