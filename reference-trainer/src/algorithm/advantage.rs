//! The linear feature baseline, GAE and advantage normalisation (SPEC §7).

use crate::algorithm::rollout::Batch;
use crate::numerics::linalg::Float;
use nalgebra::{DMatrix, DVector};

/// Discounted return-to-go of every row.
pub fn discounted_returns<F: Float>(batch: &Batch<F>, gamma: f64) -> Vec<f64> {
    let mut g = vec![0.0; batch.rewards.len()];
    for e in &batch.episodes {
        let mut acc = 0.0;
        for i in e.clone().rev() {
            acc = batch.rewards[i] + gamma * acc;
            g[i] = acc;
        }
    }
    g
}

/// Features [s, s², t/100, (t/100)², (t/100)³, 1] of every row.
fn features<F: Float>(batch: &Batch<F>) -> DMatrix<f64> {
    let d = batch.obs.cols;
    let steps = batch.time_steps();
    DMatrix::from_fn(batch.rewards.len(), 2 * d + 4, |i, j| {
        let s = batch.obs.row(i);
        let t = steps[i] as f64 / 100.0;
        match j {
            j if j < d => s[j].wide(),
            j if j < 2 * d => s[j - d].wide() * s[j - d].wide(),
            j if j == 2 * d => t,
            j if j == 2 * d + 1 => t * t,
            j if j == 2 * d + 2 => t * t * t,
            _ => 1.0,
        }
    })
}

/// The baseline's value of every row: ridge least squares of the returns on
/// the features, reg 1e-5 raised ×10 up to 5 times if the solve fails; `None`
/// if all five fail.
pub fn baseline_values<F: Float>(batch: &Batch<F>, returns: &[f64]) -> Option<Vec<f64>> {
    let x = features(batch);
    let y = DVector::from_column_slice(returns);
    let xtx = x.transpose() * &x;
    let xty = x.transpose() * y;
    let mut reg = 1e-5;
    for _ in 0..5 {
        let a = &xtx + DMatrix::identity(xtx.nrows(), xtx.ncols()) * reg;
        if let Some(chol) = a.cholesky() {
            let coeffs = chol.solve(&xty);
            if coeffs.iter().all(|c| c.is_finite()) {
                return Some((&x * coeffs).iter().copied().collect());
            }
        }
        reg *= 10.0;
    }
    None
}

/// GAE(γ, λ) against `values` (the value after an episode's last step is 0),
/// then normalised with the batch mean M: (A − M\[A\]) / (√M\[(A − M\[A\])²\] + 1e-8).
pub fn advantages<F: Float>(batch: &Batch<F>, values: &[f64], gamma: f64, lambda: f64) -> Vec<f64> {
    let mut adv = vec![0.0; batch.rewards.len()];
    for e in &batch.episodes {
        let mut gae = 0.0;
        let mut next_value = 0.0;
        for i in e.clone().rev() {
            let delta = batch.rewards[i] + gamma * next_value - values[i];
            gae = delta + gamma * lambda * gae;
            adv[i] = gae;
            next_value = values[i];
        }
    }
    let w = batch.weights();
    let mean: f64 = adv.iter().zip(&w).map(|(a, w)| a * w).sum();
    let var: f64 = adv.iter().zip(&w).map(|(a, w)| w * (a - mean).powi(2)).sum();
    let scale = 1.0 / (var.sqrt() + 1e-8);
    adv.iter().map(|a| (a - mean) * scale).collect()
}

/// Normalised GAE advantages of a batch with its own fitted baseline.
/// A batch's advantages against its own baseline, and whether that baseline
/// was fitted: where every solve fails its values are 0 (the advantages are
/// then the returns' GAE), and the caller says so.
pub fn batch_advantages<F: Float>(batch: &Batch<F>, gamma: f64, lambda: f64) -> (Vec<f64>, bool) {
    let returns = discounted_returns(batch, gamma);
    let values = baseline_values(batch, &returns);
    let fitted = values.is_some();
    (advantages(batch, &values.unwrap_or_else(|| vec![0.0; returns.len()]), gamma, lambda), fitted)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::linalg::Mat;

    fn batch() -> Batch<f64> {
        // Two episodes: lengths 3 and 2, one-dimensional observations.
        Batch {
            obs: Mat::from_vec(5, 1, vec![0.0, 1.0, 2.0, 0.5, 1.5]),
            actions: Mat::zeros(5, 1),
            rewards: vec![1.0, 2.0, 3.0, -1.0, 4.0],
            episodes: vec![0..3, 3..5],
            env_time: Default::default(),
        }
    }

    #[test]
    fn returns_worked_by_hand() {
        let g = discounted_returns(&batch(), 0.5);
        assert_eq!(g, vec![1.0 + 0.5 * (2.0 + 0.5 * 3.0), 2.0 + 1.5, 3.0, -1.0 + 2.0, 4.0]);
    }

    #[test]
    fn gae_with_lambda_one_and_zero_values_is_the_discounted_return() {
        let b = batch();
        let raw: Vec<f64> = {
            // Undo the normalisation by comparing normalised forms.
            let g = discounted_returns(&b, 0.9);
            let w = b.weights();
            let mean: f64 = g.iter().zip(&w).map(|(a, w)| a * w).sum();
            let sd = g.iter().zip(&w).map(|(a, w)| w * (a - mean).powi(2)).sum::<f64>().sqrt();
            g.iter().map(|a| (a - mean) / (sd + 1e-8)).collect()
        };
        let adv = advantages(&b, &[0.0; 5], 0.9, 1.0);
        for (a, r) in adv.iter().zip(&raw) {
            assert!((a - r).abs() < 1e-12);
        }
    }

    #[test]
    fn normalised_advantages_have_zero_weighted_mean_and_unit_weighted_variance() {
        let b = batch();
        let (adv, fitted) = batch_advantages(&b, 0.99, 1.0);
        assert!(fitted);
        let w = b.weights();
        let mean: f64 = adv.iter().zip(&w).map(|(a, w)| a * w).sum();
        let var: f64 = adv.iter().zip(&w).map(|(a, w)| w * (a - mean).powi(2)).sum();
        assert!(mean.abs() < 1e-12 && (var - 1.0).abs() < 1e-6);
    }

    #[test]
    fn batch_mean_weights_sum_to_one_per_episode_share() {
        let w = batch().weights();
        assert!((w[0] - 1.0 / 6.0).abs() < 1e-15 && (w[4] - 0.25).abs() < 1e-15);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn baseline_fits_returns_that_are_linear_in_the_features() {
        // Returns exactly 2 + 3·s − t/100 are reproduced (ridge 1e-5 barely shrinks).
        let b = Batch {
            obs: Mat::from_vec(8, 1, vec![0.1, 0.4, 0.2, 0.9, 0.3, 0.5, 0.7, 0.6]),
            actions: Mat::zeros(8, 1),
            rewards: vec![0.0; 8],
            episodes: vec![0..4, 4..8],
            env_time: Default::default(),
        };
        let t = b.time_steps();
        let target: Vec<f64> = (0..8).map(|i| 2.0 + 3.0 * b.obs.row(i)[0] - t[i] as f64 / 100.0).collect();
        let v = baseline_values(&b, &target).unwrap();
        for (v, y) in v.iter().zip(&target) {
            assert!((v - y).abs() < 1e-3, "{v} vs {y}");
        }
    }

    #[test]
    fn a_baseline_that_cannot_be_fitted_says_so() {
        // A NaN observation poisons every solve: no values, and advantages against 0.
        let mut b = batch();
        b.obs.data[1] = f64::NAN;
        assert!(baseline_values(&b, &discounted_returns(&b, 0.9)).is_none());
        let (adv, fitted) = batch_advantages(&b, 0.9, 1.0);
        assert!(!fitted);
        assert_eq!(adv.len(), 5);
    }
}
