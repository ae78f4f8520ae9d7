//! How far a detection rate could move on another draw of images (beyond the protocol): the
//! percentile bootstrap over the set's images (Efron and Tibshirani, *An Introduction to the
//! Bootstrap*, 1993, ch. 13), stratified by class folder.
//!
//! Each resample draws, within every class folder, as many images as the folder holds, with
//! replacement, and reads the detection rate at a false-positive rate per image off the
//! detections of the drawn images, each counted as often as its image was drawn. A
//! detection's correctness does not depend on the other images (PASCAL matching takes the
//! ground-truth boxes of the detection's own image only), so the set's one matching serves
//! every resample. On a development split of a few dozen instances a class the interval is
//! wide: one mug of 43 is 0.023 of the rate.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::metrics::{Box4, Matching, Scored, true_positives_within};

/// Coverage of the intervals reported: the 5th to the 95th percentile of the resampled rates.
pub const INTERVAL_LEVEL: f64 = 0.9;

/// One class's detections as the resamples read them.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassDetections {
    /// In score order (that of [`Matching::order`]): each detection's image and whether it
    /// is correct.
    ranked: Vec<(usize, bool)>,
    /// Ground-truth instances of the class in each image.
    positives: Vec<usize>,
}

impl ClassDetections {
    /// From the set's detections, their matching, and each image's boxes of the class.
    pub fn new(dets: &[Scored], matching: &Matching, truth: &[Vec<Box4>]) -> Self {
        ClassDetections {
            ranked: matching
                .order
                .iter()
                .map(|&d| (dets[d].image, matching.matched[d].is_some()))
                .collect(),
            positives: truth.iter().map(Vec::len).collect(),
        }
    }

    /// The detection rate at `fppi` with image `i` counted `counts[i]` times, over `images`
    /// images (the FPPI denominator); 0 when no instance was drawn.
    fn detection_rate(&self, counts: &[u32], images: u32, fppi: f64) -> f64 {
        let positives: u64 = self
            .positives
            .iter()
            .zip(counts)
            .map(|(&p, &c)| p as u64 * c as u64)
            .sum();
        if positives == 0 || images == 0 {
            return 0.0;
        }
        // As `Matching::detection_rate_at`, each detection counted as often as its image.
        let ranked = self
            .ranked
            .iter()
            .map(|&(image, correct)| (counts[image] as u64, correct));
        true_positives_within(ranked, fppi * images as f64) as f64 / positives as f64
    }
}

/// The set's images as the resamples draw them.
#[derive(Debug, Clone, PartialEq)]
pub struct Resampling {
    /// The images of each stratum (class folder).
    strata: Vec<Vec<usize>>,
    /// Whether each image is in the FPPI count (skipped images are drawn too, and count
    /// their instances as missed, as in the point estimate).
    evaluated: Vec<bool>,
}

impl Resampling {
    /// `stratum[i]` is image `i`'s class folder (any labels), `evaluated[i]` whether it is in
    /// the FPPI count.
    pub fn new<S: PartialEq + Copy>(stratum: &[S], evaluated: &[bool]) -> Self {
        let mut labels: Vec<S> = Vec::new();
        let mut strata: Vec<Vec<usize>> = Vec::new();
        for (i, s) in stratum.iter().enumerate() {
            match labels.iter().position(|l| l == s) {
                Some(k) => strata[k].push(i),
                None => {
                    labels.push(*s);
                    strata.push(vec![i]);
                }
            }
        }
        Resampling {
            strata,
            evaluated: evaluated.to_vec(),
        }
    }

    /// One resample: how often each image is drawn.
    fn draw(&self, rng: &mut ChaCha8Rng, counts: &mut [u32]) {
        counts.iter_mut().for_each(|c| *c = 0);
        for images in &self.strata {
            for _ in 0..images.len() {
                counts[images[rng.random_range(0..images.len())]] += 1;
            }
        }
    }

    /// The [`INTERVAL_LEVEL`] percentile intervals of each class's detection rate at `fppi`,
    /// and of their mean, over `resamples` resamples drawn from `seed`. `None` when
    /// `resamples` is 0.
    pub fn detection_rate_intervals(
        &self,
        classes: &[ClassDetections],
        fppi: f64,
        resamples: usize,
        seed: u64,
    ) -> Option<(Vec<[f64; 2]>, [f64; 2])> {
        if resamples == 0 {
            return None;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut counts = vec![0u32; self.evaluated.len()];
        let mut rates: Vec<Vec<f64>> = vec![Vec::with_capacity(resamples); classes.len()];
        let mut means = Vec::with_capacity(resamples);
        for _ in 0..resamples {
            self.draw(&mut rng, &mut counts);
            let images: u32 = counts
                .iter()
                .zip(&self.evaluated)
                .filter(|(_, e)| **e)
                .map(|(c, _)| c)
                .sum();
            let mut sum = 0.0;
            for (class, r) in classes.iter().zip(&mut rates) {
                let dr = class.detection_rate(&counts, images, fppi);
                r.push(dr);
                sum += dr;
            }
            means.push(if classes.is_empty() {
                0.0
            } else {
                sum / classes.len() as f64
            });
        }
        Some((
            rates.iter_mut().map(|r| percentile_interval(r)).collect(),
            percentile_interval(&mut means),
        ))
    }
}

/// The [`INTERVAL_LEVEL`] percentile interval of `values` (nearest rank; not empty).
fn percentile_interval(values: &mut [f64]) -> [f64; 2] {
    values.sort_by(f64::total_cmp);
    let at = |q: f64| values[((values.len() - 1) as f64 * q).round() as usize];
    let tail = (1.0 - INTERVAL_LEVEL) / 2.0;
    [at(tail), at(1.0 - tail)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::metrics::match_detections;

    const FPPI: f64 = 0.4;

    /// `n` copies of a small set: per copy, image 0 holds two instances (one found by a
    /// detection of score 0.9, one missed), image 1 one instance found at 0.5, image 2 (of
    /// another folder) a false positive at 0.7. Returns the class's detections, the strata
    /// and the point estimate.
    fn copies(n: usize) -> (ClassDetections, Vec<u8>, f64) {
        let gt: Box4 = [0.0, 0.0, 10.0, 10.0];
        let other: Box4 = [20.0, 20.0, 30.0, 30.0];
        let (mut dets, mut truth, mut strata) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            let base = 3 * k;
            let det = |image: usize, score: f64| Scored {
                image,
                score,
                bbox: gt,
            };
            dets.extend([det(base, 0.9), det(base + 1, 0.5), det(base + 2, 0.7)]);
            truth.extend([vec![gt, other], vec![gt], vec![]]);
            strata.extend([0u8, 0, 1]);
        }
        let m = match_detections(&dets, &truth, 0.5);
        let point = m.detection_rate_at(FPPI, truth.len());
        (ClassDetections::new(&dets, &m, &truth), strata, point)
    }

    #[test]
    fn every_resample_of_one_image_is_that_image() {
        let gt: Box4 = [0.0, 0.0, 10.0, 10.0];
        let dets = [Scored {
            image: 0,
            score: 1.0,
            bbox: gt,
        }];
        let truth = vec![vec![gt, [50.0, 50.0, 60.0, 60.0]]];
        let m = match_detections(&dets, &truth, 0.5);
        let class = ClassDetections::new(&dets, &m, &truth);
        let (per, mean) = Resampling::new(&[0u8], &[true])
            .detection_rate_intervals(&[class], FPPI, 200, 1)
            .unwrap();
        assert_eq!(per, vec![[0.5, 0.5]]);
        assert_eq!(mean, [0.5, 0.5]);
    }

    #[test]
    fn a_resample_counts_each_drawn_image_as_often_as_it_is_drawn() {
        let (class, _, point) = copies(1);
        // All three once: the point estimate (2 of 3 found; the false positive at 0.7 is
        // within 0.4 x 3 images).
        assert!((point - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(class.detection_rate(&[1, 1, 1], 3, FPPI), point);
        // Image 0 twice, image 1 never: 2 of 4 instances; the false positive (once, within
        // 1.2 of 3 images) does not stop the count.
        assert_eq!(class.detection_rate(&[2, 0, 1], 3, FPPI), 0.5);
        // The false positive drawn three times exceeds the allowance (1.2) before the
        // detection at 0.5: only image 0's found instance counts, 1 of 3.
        assert_eq!(class.detection_rate(&[1, 1, 3], 3, FPPI), 1.0 / 3.0);
        // No instance drawn: 0.
        assert_eq!(class.detection_rate(&[0, 0, 3], 3, FPPI), 0.0);
    }

    #[test]
    fn draws_keep_each_folders_size() {
        let strata = [3u8, 3, 7, 3, 7, 9];
        let r = Resampling::new(&strata, &[true; 6]);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut counts = vec![0u32; 6];
        for _ in 0..50 {
            r.draw(&mut rng, &mut counts);
            let sum = |label: u8| -> u32 {
                strata
                    .iter()
                    .zip(&counts)
                    .filter(|(s, _)| **s == label)
                    .map(|(_, c)| c)
                    .sum()
            };
            assert_eq!((sum(3), sum(7), sum(9)), (3, 2, 1), "{counts:?}");
        }
    }

    #[test]
    fn intervals_hold_the_estimate_narrow_with_more_images_and_repeat_with_the_seed() {
        let width = |n: usize| {
            let (class, strata, point) = copies(n);
            let r = Resampling::new(&strata, &vec![true; strata.len()]);
            let (per, mean) = r.detection_rate_intervals(&[class], FPPI, 400, 3).unwrap();
            let [lo, hi] = per[0];
            assert!(
                lo <= point && point <= hi,
                "{lo} {point} {hi} with {n} copies"
            );
            assert!(lo < hi, "a varied set gives an interval, {n} copies");
            assert_eq!(mean, per[0], "the mean of one class is that class");
            hi - lo
        };
        let (w5, w80) = (width(5), width(80));
        assert!(w80 < 0.5 * w5, "80 copies: {w80}, 5 copies: {w5}");
        let (class, strata, _) = copies(10);
        let r = Resampling::new(&strata, &vec![true; strata.len()]);
        let once = r.detection_rate_intervals(std::slice::from_ref(&class), FPPI, 100, 9);
        assert_eq!(once, r.detection_rate_intervals(&[class], FPPI, 100, 9));
        assert_eq!(r.detection_rate_intervals(&[], FPPI, 0, 9), None);
    }
}
