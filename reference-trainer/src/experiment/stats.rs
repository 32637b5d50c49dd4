//! SPEC §8's statistics: a comparison of two strategies over seeds, paired by
//! seed (same training seed, same evaluation streams), and its verdict on a
//! claim of the paper.

use rmrl_gts_core::Pcg32;
use serde::{Deserialize, Serialize};

/// Resamples of the percentile bootstrap.
pub const BOOTSTRAP_RESAMPLES: usize = 10_000;
/// The bootstrap's own seed: a comparison is reproducible bit for bit.
const BOOTSTRAP_SEED: u64 = 0x5eed_b007;

/// Which way the paper says the candidate's metric differs from the baseline's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    Higher,
    Lower,
}

impl Direction {
    /// The direction of `candidate − baseline` in the paper's numbers.
    pub fn of(baseline: f64, candidate: f64) -> Direction {
        if candidate >= baseline { Direction::Higher } else { Direction::Lower }
    }

    /// The direction in a sentence: "higher" or "lower".
    pub fn word(self) -> &'static str {
        match self {
            Direction::Higher => "higher",
            Direction::Lower => "lower",
        }
    }

    fn agrees(self, difference: f64) -> bool {
        match self {
            Direction::Higher => difference > 0.0,
            Direction::Lower => difference < 0.0,
        }
    }
}

/// SPEC §8: reproduced when the mean difference has the paper's sign and its
/// 95% interval excludes 0; same direction, not settled, when only the sign
/// matches; otherwise not reproduced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Reproduced,
    SameDirectionNotSettled,
    NotReproduced,
}

impl Verdict {
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::SameDirectionNotSettled => "same direction, not settled",
            Verdict::NotReproduced => "not reproduced",
        }
    }
}

/// One metric compared over seeds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Paired {
    /// candidate − baseline, one per seed, in seed order.
    pub differences: Vec<f64>,
    pub mean_difference: f64,
    /// Seeds whose difference has the claimed sign.
    pub agreeing_seeds: usize,
    /// The 95% percentile-bootstrap interval of the mean difference; NaN with
    /// fewer than [`MIN_INTERVAL_SEEDS`], where it would only be the range.
    pub interval_low: f64,
    pub interval_high: f64,
    /// The exact one-sided sign-flip p-value in the claimed direction ([`sign_flip_p`]).
    pub sign_flip_p: f64,
    pub claim: Direction,
    pub verdict: Verdict,
}

/// The fewest seeds whose bootstrap interval says more than their signs do.
/// With n seeds a resample repeats the smallest difference n times with
/// probability n⁻ⁿ; for n ≤ 3 that is at least 1/27, above 2.5%, so the 2.5% and
/// 97.5% quantiles are the smallest and the largest difference: the interval is
/// their range, which excludes 0 exactly when every seed agrees in sign (two of
/// two seeds would be "reproduced" where a sign-flip test gives p = 1/4). Below
/// this count no interval is drawn and no claim is settled.
pub const MIN_INTERVAL_SEEDS: usize = 4;

/// Compares per-seed values (`baseline[i]` and `candidate[i]` from seed i).
pub fn paired(baseline: &[f64], candidate: &[f64], claim: Direction) -> Paired {
    assert_eq!(baseline.len(), candidate.len(), "paired values come in pairs");
    let differences: Vec<f64> = candidate.iter().zip(baseline).map(|(c, b)| c - b).collect();
    let mean_difference = mean(&differences);
    let (interval_low, interval_high) =
        if differences.len() < MIN_INTERVAL_SEEDS { (f64::NAN, f64::NAN) } else { bootstrap_interval(&differences, BOOTSTRAP_RESAMPLES) };
    let excludes_zero = interval_low > 0.0 || interval_high < 0.0;
    let verdict = match (claim.agrees(mean_difference), excludes_zero) {
        (true, true) => Verdict::Reproduced,
        (true, false) => Verdict::SameDirectionNotSettled,
        (false, _) => Verdict::NotReproduced,
    };
    Paired {
        agreeing_seeds: differences.iter().filter(|&&d| claim.agrees(d)).count(),
        sign_flip_p: sign_flip_p(&differences, claim),
        differences,
        mean_difference,
        interval_low,
        interval_high,
        claim,
        verdict,
    }
}

/// The most seeds [`sign_flip_p`] enumerates (2ⁿ sign choices).
pub const MAX_SIGN_FLIP_SEEDS: usize = 20;

/// The exact one-sided p-value of the paired sign-flip (randomisation) test. If
/// the strategies did not differ, each seed's difference would be as likely
/// negative as positive; p is the share of the 2ⁿ choices of signs for the
/// differences whose sum lies at least as far in the claimed direction as the
/// observed one. It reads beside the bootstrap interval, which small n makes
/// narrow: with n seeds p is never below 2⁻ⁿ (1/32 for five). NaN without seeds
/// or with more than [`MAX_SIGN_FLIP_SEEDS`].
pub fn sign_flip_p(differences: &[f64], claim: Direction) -> f64 {
    let n = differences.len();
    if n == 0 || n > MAX_SIGN_FLIP_SEEDS {
        return f64::NAN;
    }
    let toward = |d: f64| if claim == Direction::Higher { d } else { -d };
    let observed: f64 = differences.iter().map(|&d| toward(d)).sum();
    let sizes: Vec<f64> = differences.iter().map(|d| d.abs()).collect();
    // A choice of signs that gives the observed sum in another order of additions
    // must count as reaching it.
    let tie = 1e-9 * sizes.iter().sum::<f64>();
    let patterns = 1u64 << n;
    let reaching = (0..patterns)
        .filter(|signs| {
            let sum: f64 = sizes.iter().enumerate().map(|(i, &a)| if signs >> i & 1 == 1 { a } else { -a }).sum();
            sum >= observed - tie
        })
        .count();
    reaching as f64 / patterns as f64
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// The 2.5% and 97.5% quantiles of the mean of `values` resampled with
/// replacement `resamples` times (nearest-rank quantiles of the sorted means).
pub fn bootstrap_interval(values: &[f64], resamples: usize) -> (f64, f64) {
    let n = values.len();
    if n < 2 {
        return (f64::NAN, f64::NAN);
    }
    let mut rng = Pcg32::from_seed_u64(BOOTSTRAP_SEED);
    let mut means: Vec<f64> = (0..resamples)
        .map(|_| {
            let sum: f64 = (0..n).map(|_| values[((rng.next_unit() * n as f64) as usize).min(n - 1)]).sum();
            sum / n as f64
        })
        .collect();
    means.sort_by(f64::total_cmp);
    let rank = |q: f64| means[((q * resamples as f64).ceil() as usize).clamp(1, resamples) - 1];
    (rank(0.025), rank(0.975))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consistent_gains_are_reproduced() {
        // Differences 1, 2, 3, 4, 5: mean 3; every resampled mean lies in [1, 5].
        let p = paired(&[0.0; 5], &[1.0, 2.0, 3.0, 4.0, 5.0], Direction::Higher);
        assert_eq!(p.differences, vec![1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!((p.mean_difference, p.agreeing_seeds), (3.0, 5));
        assert!(1.0 <= p.interval_low && p.interval_low < 3.0 && 3.0 < p.interval_high && p.interval_high <= 5.0);
        assert_eq!(p.verdict, Verdict::Reproduced);
        // The same numbers against a claim of "lower" are not reproduced.
        assert_eq!(paired(&[0.0; 5], &[1.0, 2.0, 3.0, 4.0, 5.0], Direction::Lower).verdict, Verdict::NotReproduced);
    }

    #[test]
    fn a_sign_without_a_clear_interval_is_not_settled() {
        // Mean 0.1 > 0 but two seeds disagree strongly: the interval holds 0.
        let p = paired(&[0.0; 5], &[-1.0, 1.0, 2.0, -2.0, 0.5], Direction::Higher);
        assert!((p.mean_difference - 0.1).abs() < 1e-15);
        assert_eq!(p.agreeing_seeds, 3);
        assert!(p.interval_low < 0.0 && p.interval_high > 0.0);
        assert_eq!(p.verdict, Verdict::SameDirectionNotSettled);
    }

    #[test]
    fn fewer_than_four_seeds_give_no_interval_and_never_a_reproduction() {
        for n in 1..MIN_INTERVAL_SEEDS {
            let candidate: Vec<f64> = (1..=n).map(|i| i as f64).collect();
            let p = paired(&vec![0.0; n], &candidate, Direction::Higher);
            assert_eq!(p.agreeing_seeds, n);
            assert!(p.interval_low.is_nan() && p.interval_high.is_nan(), "{n} seeds");
            assert_eq!(p.verdict, Verdict::SameDirectionNotSettled, "{n} seeds");
        }
        // From four seeds on the interval exists, and here excludes 0.
        assert_eq!(paired(&[0.0; 4], &[1.0, 2.0, 3.0, 4.0], Direction::Higher).verdict, Verdict::Reproduced);
    }

    #[test]
    fn below_four_seeds_the_percentile_interval_is_the_range() {
        // Why MIN_INTERVAL_SEEDS is 4: at n = 3 the bootstrap's 2.5% and 97.5%
        // quantiles are the extreme differences (each all-repeat resample has
        // probability 1/27 > 2.5%); at n = 4 (1/256) they lie strictly inside.
        assert_eq!(bootstrap_interval(&[1.0, 2.0, 7.0], BOOTSTRAP_RESAMPLES), (1.0, 7.0));
        let (lo, hi) = bootstrap_interval(&[1.0, 2.0, 3.0, 7.0], BOOTSTRAP_RESAMPLES);
        assert!(1.0 < lo && hi < 7.0, "[{lo}, {hi}]");
    }

    #[test]
    fn sign_flip_p_worked_by_hand() {
        // All five differences positive: only the observed signs reach the observed sum.
        assert_eq!(sign_flip_p(&[1.0, 2.0, 3.0, 4.0, 5.0], Direction::Higher), 1.0 / 32.0);
        assert_eq!(sign_flip_p(&[-1.0, -2.0, -3.0, -4.0, -5.0], Direction::Lower), 1.0 / 32.0);
        // Against the claim every choice of signs reaches the observed sum (−15).
        assert_eq!(sign_flip_p(&[1.0, 2.0, 3.0, 4.0, 5.0], Direction::Lower), 1.0);
        // Navigation L = 1 (README): sum 43.44. All signs + gives 49.68; the observed
        // signs (only −3.12) give 43.44; every other choice flips a difference of at
        // least 5.17, giving at most 49.68 − 10.34 = 39.34. So 2 of 32.
        assert_eq!(sign_flip_p(&[-3.12, 10.83, 5.17, 18.09, 12.47], Direction::Higher), 2.0 / 32.0);
        // L = 2: sum 31.84 = 109.28 − 2·38.72. A choice of signs reaches it when the
        // sizes it makes negative add up to at most 38.72: none; 10.11; 10.50; both
        // (20.61); 18.12; 18.12 + 10.11; 18.12 + 10.50; 20.60; 20.60 + 10.11;
        // 20.60 + 10.50; 20.60 + 18.12 (the observed). 18.12 + 10.50 + 10.11 = 38.73
        // just misses. So 11 of 32.
        assert_eq!(sign_flip_p(&[-20.60, -18.12, 10.50, 49.95, 10.11], Direction::Higher), 11.0 / 32.0);
        // No difference at all: every choice ties.
        assert_eq!(sign_flip_p(&[0.0; 3], Direction::Higher), 1.0);
        assert_eq!(sign_flip_p(&[2.0], Direction::Higher), 0.5);
        assert!(sign_flip_p(&[], Direction::Higher).is_nan());
        assert!(sign_flip_p(&[1.0; MAX_SIGN_FLIP_SEEDS + 1], Direction::Higher).is_nan());
        assert_eq!(sign_flip_p(&[1.0; MAX_SIGN_FLIP_SEEDS], Direction::Higher), 1.0 / f64::from(1u32 << 20));
    }

    #[test]
    fn sign_flip_p_holds_its_level_when_nothing_differs() {
        // Five differences from a symmetric continuous law: each of the 32 sign
        // choices is equally likely and ties have probability 0, so p ≤ k/32 with
        // probability exactly k/32. At k = 2 over 4000 trials: sd 0.0038, accept ±4.5 sd.
        let mut rng = Pcg32::from_seed_u64(12);
        let trials = 4000;
        let small = (0..trials)
            .filter(|_| {
                let differences: Vec<f64> = (0..5).map(|_| 2.0 * rng.next_unit() - 1.0).collect();
                sign_flip_p(&differences, Direction::Higher) <= 2.0 / 32.0
            })
            .count();
        let rate = small as f64 / f64::from(trials);
        assert!((rate - 2.0 / 32.0).abs() < 4.5 * 0.0038, "P(p ≤ 2/32) = {rate}");
    }

    #[test]
    fn equal_differences_give_a_point_interval() {
        assert_eq!(bootstrap_interval(&[2.5; 4], 1000), (2.5, 2.5));
    }

    #[test]
    fn the_interval_covers_the_true_mean_about_95_percent_of_the_time() {
        // 400 samples of 30 values, mean 1 and spread 1 (uniform on [1 − √3, 1 + √3]):
        // the percentile bootstrap covers the mean with probability near 0.95
        // (a little less at n = 30). Binomial sd at 400 trials: 0.011; accept 0.90–0.98.
        let mut rng = Pcg32::from_seed_u64(11);
        let half = 3.0f64.sqrt();
        let covered = (0..400)
            .filter(|_| {
                let values: Vec<f64> = (0..30).map(|_| 1.0 + half * (2.0 * rng.next_unit() - 1.0)).collect();
                let (lo, hi) = bootstrap_interval(&values, 2000);
                lo <= 1.0 && 1.0 <= hi
            })
            .count();
        let rate = covered as f64 / 400.0;
        assert!((0.90..=0.98).contains(&rate), "coverage {rate}");
    }
}
