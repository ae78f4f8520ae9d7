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

/// Eqs. (7)-(9) fitted to one set of candidates: the mean `μ` and the Cholesky factor of
/// `Σ` (regularised by `reg`, pixels², so that collinear candidates still give a positive
/// definite `Σ`). Particles on one leaf share their candidates, so the fit is made once per
/// leaf and step, and each particle only draws through it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proposal {
    mu: [f64; 3],
    l: [[f64; 3]; 3],
}

impl Proposal {
    /// The Gaussian of eqs. (8)-(9) over `cands`; `None` if their weights are all zero.
    pub fn fit(cands: &[Candidate], reg: f64) -> Option<Self> {
        let (mu, cov) = gaussian(cands)?;
        Some(Proposal {
            mu,
            l: cholesky(&cov, reg),
        })
    }

    /// Eq. (7): draws `x ~ N(μ, Σ)` and returns the index of the candidate of `cands` (those
    /// the proposal was fitted to) nearest to it: the proposal lives on center points.
    /// `scale` `[σ_xy, σ_r]` makes the distance unitless.
    pub fn draw(&self, cands: &[Candidate], scale: [f64; 2], rng: &mut impl Rng) -> Option<usize> {
        let z: [f64; 3] = [
            StandardNormal.sample(rng),
            StandardNormal.sample(rng),
            StandardNormal.sample(rng),
        ];
        let mut x = self.mu;
        // x = μ + L z, L lower triangular: row i takes z[0..=i].
        for ((xi, row), i) in x.iter_mut().zip(&self.l).zip(0..) {
            for (lij, zj) in row.iter().zip(&z).take(i + 1) {
                *xi += lij * zj;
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
}

/// Eq. (7) in one call: fits the proposal to `cands` and draws through it (no random
/// number is used when the weights are all zero).
pub fn draw(cands: &[Candidate], scale: [f64; 2], reg: f64, rng: &mut impl Rng) -> Option<usize> {
    Proposal::fit(cands, reg)?.draw(cands, scale, rng)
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

    #[test]
    fn one_fit_per_leaf_draws_as_a_fit_per_particle_would() {
        // The filter fits once per leaf and step and lets every particle on the leaf draw
        // through that fit: the same picks, from the same random numbers, as fitting anew.
        let cands = [cand(0, 0.0, 0.3), cand(1, 6.0, 1.0), cand(2, 9.0, 0.6)];
        let fitted = Proposal::fit(&cands, 1.0).unwrap();
        let (mut a, mut b) = (ChaCha8Rng::seed_from_u64(4), ChaCha8Rng::seed_from_u64(4));
        let shared: Vec<_> = (0..50)
            .map(|_| fitted.draw(&cands, [3.0, 3.0], &mut a))
            .collect();
        let anew: Vec<_> = (0..50)
            .map(|_| draw(&cands, [3.0, 3.0], 1.0, &mut b))
            .collect();
        assert_eq!(shared, anew);
        assert!(
            shared.contains(&Some(0)) && shared.contains(&Some(2)),
            "{shared:?}"
        );
        // No weight at all: no proposal, and no random number used.
        assert!(Proposal::fit(&[cand(0, 0.0, 0.0)], 1.0).is_none());
        let mut c = ChaCha8Rng::seed_from_u64(4);
        assert_eq!(draw(&[cand(0, 0.0, 0.0)], [3.0, 3.0], 1.0, &mut c), None);
        assert_eq!(
            c.random::<u64>(),
            ChaCha8Rng::seed_from_u64(4).random::<u64>()
        );
    }
}
