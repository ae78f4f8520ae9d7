//! Sect. 3, eqs. (6)-(9): the candidates `x_j` of one particle step, the Gaussian proposal
//! fitted to them, and drawing the next center through it.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// One candidate `x_j`: a center point (or `None`, a gap step at the predicted point), its
/// `[x, y, r]`, the observation likelihood `p(z | m, x_j)` (eq. 15) and the motion density.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    pub center: Option<u32>,
    pub xyr: [f64; 3],
    pub likelihood: f64,
    pub motion: f64,
}

impl Candidate {
    /// The candidate's share of the integral of eq. (5): likelihood times motion density.
    pub fn mass(&self) -> f64 {
        self.likelihood * self.motion
    }
}

/// Keeps the `k` candidates of largest mass (ties broken by center index, deterministic).
pub fn keep_best(cands: &mut Vec<Candidate>, k: usize) {
    if cands.len() > k {
        cands.select_nth_unstable_by(k - 1, |a, b| {
            b.mass()
                .total_cmp(&a.mass())
                .then_with(|| a.center.cmp(&b.center))
        });
        cands.truncate(k);
    }
}

/// Eqs. (8)-(9): weighted mean and covariance of the candidates' `[x, y, r]`, weights
/// `mass()`. `None` if the weights are all zero.
pub fn gaussian(cands: &[Candidate]) -> Option<([f64; 3], [[f64; 3]; 3])> {
    let nu: f64 = cands.iter().map(Candidate::mass).sum();
    if nu <= 0.0 || !nu.is_finite() {
        return None;
    }
    let mut mu = [0.0; 3];
    for c in cands {
        for (m, x) in mu.iter_mut().zip(c.xyr) {
            *m += x * c.mass() / nu;
        }
    }
    let mut cov = [[0.0; 3]; 3];
    for c in cands {
        let d = [c.xyr[0] - mu[0], c.xyr[1] - mu[1], c.xyr[2] - mu[2]];
        for a in 0..3 {
            for b in 0..3 {
                cov[a][b] += d[a] * d[b] * c.mass() / nu;
            }
        }
    }
    Some((mu, cov))
}

/// Cholesky factor of a 3x3 covariance after adding `reg` to the diagonal.
fn cholesky(cov: &[[f64; 3]; 3], reg: f64) -> [[f64; 3]; 3] {
    let mut a = *cov;
    for (k, row) in a.iter_mut().enumerate() {
        row[k] += reg;
    }
    let mut l = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                l[i][j] = (a[i][i] - s).max(1e-12).sqrt();
            } else {
                l[i][j] = (a[i][j] - s) / l[j][j];
            }
        }
    }
    l
}

/// Eq. (7): draws `x ~ N(μ, Σ)` and returns the index of the candidate nearest to it (the
/// proposal lives on center points). `scale` `[σ_xy, σ_r]` makes the distance unitless;
/// `reg` (pixels²) keeps Σ positive definite when the candidates are collinear.
pub fn draw(cands: &[Candidate], scale: [f64; 2], reg: f64, rng: &mut impl Rng) -> Option<usize> {
    let (mu, cov) = gaussian(cands)?;
    let l = cholesky(&cov, reg);
    let z: [f64; 3] = [
        StandardNormal.sample(rng),
        StandardNormal.sample(rng),
        StandardNormal.sample(rng),
    ];
    let mut x = mu;
    for i in 0..3 {
        for j in 0..=i {
            x[i] += l[i][j] * z[j];
        }
    }
    let dist = |c: &Candidate| {
        let dx = (c.xyr[0] - x[0]) / scale[0];
        let dy = (c.xyr[1] - x[1]) / scale[0];
        let dr = (c.xyr[2] - x[2]) / scale[1];
        dx * dx + dy * dy + dr * dr
    };
    (0..cands.len())
        .filter(|&i| cands[i].mass() > 0.0)
        .min_by(|&a, &b| dist(&cands[a]).total_cmp(&dist(&cands[b])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn cand(i: u32, x: f64, lik: f64) -> Candidate {
        Candidate {
            center: Some(i),
            xyr: [x, 0.0, 5.0],
            likelihood: lik,
            motion: 1.0,
        }
    }

    #[test]
    fn gaussian_of_weighted_candidates() {
        // Weights 1 and 3 at x = 0 and x = 4: mean 3, variance (1*9 + 3*1)/4 = 3.
        let (mu, cov) = gaussian(&[cand(0, 0.0, 1.0), cand(1, 4.0, 3.0)]).unwrap();
        assert!((mu[0] - 3.0).abs() < 1e-12 && mu[2] == 5.0);
        assert!((cov[0][0] - 3.0).abs() < 1e-12 && cov[1][1] == 0.0);
        assert!(gaussian(&[cand(0, 0.0, 0.0)]).is_none());
    }

    #[test]
    fn draws_follow_the_likelihood() {
        let cands = [cand(0, 0.0, 0.05), cand(1, 20.0, 1.0)];
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let hits = (0..200)
            .filter(|_| draw(&cands, [5.0, 5.0], 1.0, &mut rng) == Some(1))
            .count();
        assert!(hits > 150, "{hits}");
        let mut v = vec![cand(0, 0.0, 0.1), cand(1, 1.0, 0.9), cand(2, 2.0, 0.5)];
        keep_best(&mut v, 2);
        let mut kept: Vec<u32> = v.iter().map(|c| c.center.unwrap()).collect();
        kept.sort_unstable();
        assert_eq!(kept, vec![1, 2]);
    }
}
