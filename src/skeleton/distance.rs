//! Exact Euclidean distance transform with its feature transform: for every pixel, the squared
//! distance to the nearest feature pixel and which feature pixel that is.
//!
//! Uses the lower-envelope algorithm of Felzenszwalb and Huttenlocher, [Distance Transforms of
//! Sampled Functions] (Theory of Computing 8, 2012), run first down each column and then along
//! each row, keeping the argmin of every minimisation. The feature transform is what the
//! skeleton pruning of Bai, Latecki and Liu (PAMI 2007) needs: a skeleton point is judged by the
//! contour points that generate it.
//!
//! [Distance Transforms of Sampled Functions]: https://cs.brown.edu/people/pfelzens/papers/dt-final.pdf

/// Squared distances and nearest features of every pixel of a `width x height` grid.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureTransform {
    pub width: usize,
    pub height: usize,
    /// Squared Euclidean distance to the nearest feature, row-major; `i64::MAX` when the grid
    /// has no feature at all.
    pub dist2: Vec<i64>,
    /// Row-major index (`y * width + x`) of a nearest feature; [`NO_FEATURE`] when there is none.
    pub feature: Vec<u32>,
}

/// Marks "no feature anywhere" in [`FeatureTransform::feature`].
pub const NO_FEATURE: u32 = u32::MAX;

impl FeatureTransform {
    /// Euclidean distance (pixels) from `(x, y)` to its nearest feature.
    pub fn dist(&self, x: usize, y: usize) -> f64 {
        (self.dist2[y * self.width + x] as f64).sqrt()
    }

    /// The nearest feature of `(x, y)` as `(fx, fy)`, if any.
    pub fn nearest(&self, x: usize, y: usize) -> Option<(usize, usize)> {
        let f = self.feature[y * self.width + x];
        (f != NO_FEATURE).then(|| (f as usize % self.width, f as usize / self.width))
    }
}

/// Computes the exact Euclidean feature transform of a row-major grid where `is_feature`
/// marks the feature pixels.
///
/// Pass 1 gives, for each pixel, the nearest feature in its own column (a linear scan up and
/// down). Pass 2 minimises `(x - x')^2 + g(x', y)` over `x'` along each row, `g` being pass 1's
/// squared column distance: the lower envelope of the parabolas rooted at `(x', g(x', y))`.
/// The argmin `x'` together with pass 1's row at `x'` is the nearest feature.
///
/// ```
/// use contour_grouping::skeleton::distance::feature_transform;
/// let mut f = vec![false; 5 * 3];
/// f[0] = true; // (0, 0)
/// let ft = feature_transform(&f, 5, 3);
/// assert_eq!(ft.dist2[2 * 5 + 4], 4 * 4 + 2 * 2);
/// assert_eq!(ft.nearest(4, 2), Some((0, 0)));
/// ```
pub fn feature_transform(is_feature: &[bool], width: usize, height: usize) -> FeatureTransform {
    assert_eq!(is_feature.len(), width * height, "grid size mismatch");
    let n = width * height;
    // Pass 1: per column, the row of the nearest feature in that column (or none).
    let mut col_row: Vec<Option<u32>> = vec![None; n];
    for x in 0..width {
        let mut last: Option<u32> = None;
        for y in 0..height {
            if is_feature[y * width + x] {
                last = Some(y as u32);
            }
            col_row[y * width + x] = last;
        }
        let mut next: Option<u32> = None;
        for y in (0..height).rev() {
            if is_feature[y * width + x] {
                next = Some(y as u32);
            }
            let i = y * width + x;
            if let Some(ny) = next {
                let better = match col_row[i] {
                    Some(py) => (ny as usize - y) < (y - py as usize),
                    None => true,
                };
                if better {
                    col_row[i] = Some(ny);
                }
            }
        }
    }
    // Pass 2: along each row, the lower envelope of parabolas (x - q)^2 + g(q).
    let mut dist2 = vec![i64::MAX; n];
    let mut feature = vec![NO_FEATURE; n];
    let mut g = vec![0i64; width];
    let mut roots: Vec<usize> = Vec::with_capacity(width); // parabola positions q, in order
    let mut starts: Vec<f64> = Vec::with_capacity(width); // where each parabola begins to win
    for y in 0..height {
        roots.clear();
        starts.clear();
        for (q, gq) in g.iter_mut().enumerate() {
            *gq = match col_row[y * width + q] {
                Some(r) => {
                    let dy = r as i64 - y as i64;
                    dy * dy
                }
                None => i64::MAX,
            };
        }
        for q in 0..width {
            if g[q] == i64::MAX {
                continue;
            }
            // Pop parabolas that the new one hides entirely.
            loop {
                let Some(&p) = roots.last() else {
                    roots.push(q);
                    starts.push(f64::NEG_INFINITY);
                    break;
                };
                // Intersection abscissa of the parabolas rooted at p and q.
                let s = ((g[q] + (q * q) as i64) - (g[p] + (p * p) as i64)) as f64
                    / (2 * (q - p)) as f64;
                if s <= *starts.last().expect("starts parallels roots") {
                    roots.pop();
                    starts.pop();
                } else {
                    roots.push(q);
                    starts.push(s);
                    break;
                }
            }
        }
        if roots.is_empty() {
            continue;
        }
        let mut k = 0;
        for x in 0..width {
            while k + 1 < roots.len() && starts[k + 1] < x as f64 {
                k += 1;
            }
            let q = roots[k];
            let dx = x as i64 - q as i64;
            let i = y * width + x;
            dist2[i] = dx * dx + g[q];
            let r = col_row[y * width + q].expect("finite g has a feature") as usize;
            feature[i] = (r * width + q) as u32;
        }
    }
    FeatureTransform {
        width,
        height,
        dist2,
        feature,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(is_feature: &[bool], w: usize, h: usize) -> Vec<i64> {
        (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as i64, (i / w) as i64);
                (0..w * h)
                    .filter(|&j| is_feature[j])
                    .map(|j| {
                        let (fx, fy) = ((j % w) as i64, (j / w) as i64);
                        (x - fx).pow(2) + (y - fy).pow(2)
                    })
                    .min()
                    .unwrap_or(i64::MAX)
            })
            .collect()
    }

    proptest! {
        #[test]
        fn matches_brute_force(
            w in 1usize..14,
            h in 1usize..14,
            density in 0.0f64..0.5,
            seed in any::<u64>(),
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let f: Vec<bool> = (0..w * h).map(|_| rng.random_bool(density)).collect();
            let ft = feature_transform(&f, w, h);
            let expected = brute(&f, w, h);
            prop_assert_eq!(&ft.dist2, &expected);
            for (i, &e) in expected.iter().enumerate() {
                if e == i64::MAX {
                    prop_assert_eq!(ft.feature[i], NO_FEATURE);
                    continue;
                }
                let j = ft.feature[i] as usize;
                prop_assert!(f[j], "feature of pixel {} is not a feature", i);
                let (x, y) = ((i % w) as i64, (i / w) as i64);
                let (fx, fy) = ((j % w) as i64, (j / w) as i64);
                prop_assert_eq!((x - fx).pow(2) + (y - fy).pow(2), e);
            }
        }
    }

    #[test]
    fn features_are_their_own_nearest() {
        let mut f = vec![false; 7 * 4];
        f[3] = true;
        f[2 * 7 + 6] = true;
        let ft = feature_transform(&f, 7, 4);
        assert_eq!(ft.dist2[3], 0);
        assert_eq!(ft.nearest(6, 2), Some((6, 2)));
        assert_eq!(ft.dist(0, 0), 3.0);
    }
}
