//! Sect. 3, steps 2-3: weight normalisation in log space, `N_eff` (eq. 10) and systematic
//! selective resampling.

use rand::Rng;

/// Normalises log weights in place (log-sum-exp) and returns the linear weights (sum 1).
/// All `-inf` weights become uniform.
pub fn normalise(log_w: &mut [f64]) -> Vec<f64> {
    let max = log_w.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        let u = -(log_w.len() as f64).ln();
        log_w.iter_mut().for_each(|w| *w = u);
        return vec![1.0 / log_w.len() as f64; log_w.len()];
    }
    let sum: f64 = log_w.iter().map(|w| (w - max).exp()).sum();
    let log_z = max + sum.ln();
    log_w.iter_mut().for_each(|w| *w -= log_z);
    log_w.iter().map(|w| w.exp()).collect()
}

/// Eq. (10): `N_eff = 1 / Σ w_i²` of normalised weights.
///
/// ```
/// use contour_grouping::filter::resample::{n_eff, normalise};
///
/// // Four equal particles are worth four; one holding all the weight is worth one.
/// assert!((n_eff(&[0.25; 4]) - 4.0).abs() < 1e-12);
/// assert!((n_eff(&[1.0, 0.0, 0.0, 0.0]) - 1.0).abs() < 1e-12);
/// // From log weights: normalise first (log-sum-exp, so tiny likelihoods do not underflow).
/// let mut log_w = [-1000.0, -1000.0 + 2f64.ln()];
/// let w = normalise(&mut log_w);
/// assert!((w[0] - 1.0 / 3.0).abs() < 1e-12 && (n_eff(&w) - 1.8).abs() < 1e-12);
/// ```
pub fn n_eff(weights: &[f64]) -> f64 {
    let s: f64 = weights.iter().map(|w| w * w).sum();
    if s > 0.0 { 1.0 / s } else { 0.0 }
}

/// Systematic resampling: `n` ancestor indices drawn with one uniform offset, so a particle
/// of weight `w` is copied `floor(n w)` or `ceil(n w)` times.
///
/// ```
/// use contour_grouping::filter::resample::systematic;
/// use rand::SeedableRng;
///
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
/// let parents = systematic(&[0.5, 0.25, 0.125, 0.125], 8, &mut rng);
/// let copies = |i| parents.iter().filter(|&&p| p == i).count();
/// assert_eq!([copies(0), copies(1), copies(2), copies(3)], [4, 2, 1, 1]);
/// ```
pub fn systematic(weights: &[f64], n: usize, rng: &mut impl Rng) -> Vec<usize> {
    let total: f64 = weights.iter().sum();
    let step = total / n as f64;
    let mut u = rng.random::<f64>() * step;
    let mut out = Vec::with_capacity(n);
    let mut acc = 0.0;
    let mut i = 0;
    for _ in 0..n {
        while i + 1 < weights.len() && acc + weights[i] < u {
            acc += weights[i];
            i += 1;
        }
        out.push(i);
        u += step;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::Just;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn n_eff_of_known_weights() {
        assert!((n_eff(&[0.25; 4]) - 4.0).abs() < 1e-12);
        assert!((n_eff(&[1.0, 0.0, 0.0]) - 1.0).abs() < 1e-12);
        // 1 / (0.5² + 0.25² + 0.25²) = 1 / 0.375
        assert!((n_eff(&[0.5, 0.25, 0.25]) - 1.0 / 0.375).abs() < 1e-12);
    }

    #[test]
    fn normalise_in_log_space() {
        let mut lw = vec![-1000.0, -1000.0 + 2f64.ln()];
        let w = normalise(&mut lw);
        assert!((w[0] - 1.0 / 3.0).abs() < 1e-12 && (w[1] - 2.0 / 3.0).abs() < 1e-12);
        let mut dead = vec![f64::NEG_INFINITY; 4];
        assert_eq!(normalise(&mut dead), vec![0.25; 4]);
    }

    #[test]
    fn systematic_resampling_keeps_the_weight_mass() {
        let w = [0.5, 0.3, 0.15, 0.05];
        let n = 100;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..20 {
            let idx = systematic(&w, n, &mut rng);
            assert_eq!(idx.len(), n);
            for (i, wi) in w.iter().enumerate() {
                let copies = idx.iter().filter(|&&k| k == i).count() as f64;
                // Each particle gets floor(n w) or ceil(n w) copies.
                assert!(
                    (copies - n as f64 * wi).abs() <= 1.0 + 1e-9,
                    "{i}: {copies}"
                );
            }
        }
    }

    proptest::proptest! {
        /// Whatever the weights (unnormalised, some zero) and `n`, systematic resampling
        /// draws `n` ancestors in order and copies each particle `floor(n w)` or
        /// `ceil(n w)` times (its share `n w / Σw` of the draws, to within one).
        #[test]
        fn systematic_copies_each_particle_its_share(
            w in proptest::collection::vec(proptest::prop_oneof![Just(0.0), 1e-3f64..1.0], 1..60),
            n in 1usize..300,
            seed in 0u64..1000,
        ) {
            proptest::prop_assume!(w.iter().any(|&x| x > 0.0));
            let idx = systematic(&w, n, &mut ChaCha8Rng::seed_from_u64(seed));
            proptest::prop_assert_eq!(idx.len(), n);
            proptest::prop_assert!(idx.windows(2).all(|p| p[0] <= p[1]));
            let total: f64 = w.iter().sum();
            for (i, wi) in w.iter().enumerate() {
                let copies = idx.iter().filter(|&&k| k == i).count() as f64;
                let share = n as f64 * wi / total;
                proptest::prop_assert!(
                    copies >= share.floor() - 1e-6 && copies <= share.ceil() + 1e-6,
                    "particle {}: {} copies of a share {}", i, copies, share
                );
            }
        }

        /// `normalise` gives weights summing to one in the ratios `exp(l_i - l_j)` of the
        /// log weights, however far below zero they lie (no underflow).
        #[test]
        fn normalise_keeps_the_ratios(
            l in proptest::collection::vec(-30.0f64..0.0, 1..40),
            shift in -5000.0f64..5000.0,
        ) {
            let mut log_w: Vec<f64> = l.iter().map(|x| x + shift).collect();
            let w = normalise(&mut log_w);
            proptest::prop_assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-9);
            for i in 0..l.len() {
                proptest::prop_assert!((log_w[i] - w[i].ln()).abs() < 1e-9);
                let ratio = (w[i] / w[0]).ln();
                proptest::prop_assert!((ratio - (l[i] - l[0])).abs() < 1e-9);
            }
        }
    }
}
