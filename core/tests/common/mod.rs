//! Helpers shared by the engine's integration tests.
#![allow(dead_code)]

use rmrl_gts_core::{Config, Engine, EngineOf, Point};

/// χ² critical value for `dof` degrees of freedom at significance 1e-4, by the
/// Wilson–Hilferty approximation (within 1% of the exact quantile for dof ≥ 3).
pub fn chi_square_critical(dof: usize) -> f64 {
    let k = dof as f64;
    let z = 3.719; // standard normal quantile at 1 − 1e-4
    k * (1.0 - 2.0 / (9.0 * k) + z * (2.0 / (9.0 * k)).sqrt()).powi(3)
}

/// Pearson's χ² of `counts` against `expected_p` (summing to 1), pooling bins
/// whose expected count is below 5 into one cell. Returns (statistic, dof).
pub fn chi_square(counts: &[u64], expected_p: &[f64]) -> (f64, usize) {
    let total: u64 = counts.iter().sum();
    let n = total as f64;
    let (mut stat, mut cells) = (0.0, 0usize);
    let (mut pooled_obs, mut pooled_exp) = (0.0, 0.0);
    for (&c, &p) in counts.iter().zip(expected_p) {
        let e = p * n;
        if e < 5.0 {
            assert!(p > 0.0 || c == 0, "a draw landed in a bin of probability 0");
            pooled_obs += c as f64;
            pooled_exp += e;
        } else {
            stat += (c as f64 - e).powi(2) / e;
            cells += 1;
        }
    }
    if pooled_exp >= 5.0 {
        stat += (pooled_obs - pooled_exp).powi(2) / pooled_exp;
        cells += 1;
    }
    (stat, cells.saturating_sub(1))
}

pub fn assert_chi_square(counts: &[u64], expected_p: &[f64], what: &str) {
    let (stat, dof) = chi_square(counts, expected_p);
    assert!(dof >= 1, "{what}: too few cells");
    let critical = chi_square_critical(dof);
    assert!(stat < critical, "{what}: chi2 {stat:.2} >= {critical:.2} (dof {dof})");
}

/// A score that falls with difficulty, like an untrained agent's return.
pub fn synthetic_score<const B: usize, const T: usize>(engine: &EngineOf<B, T>, t: Point) -> f64 {
    -10.0 * engine.space().difficulty(t) - 1.0
}

/// Runs epochs `0..epochs`, scoring every drawn task with `score`.
pub fn run(engine: &mut Engine, epochs: u32, score: impl Fn(&Engine, Point) -> f64) {
    for e in 0..epochs {
        let tasks: Vec<Point> = engine.next_tasks(e).unwrap().to_vec();
        let scores: Vec<f64> = tasks.iter().map(|&t| score(engine, t)).collect();
        engine.record(e, &tasks, &scores).unwrap();
    }
}

pub fn engine(config: Config) -> Engine {
    Engine::new(config).unwrap()
}

pub fn snapshot<const B: usize, const T: usize>(engine: &EngineOf<B, T>) -> Vec<u8> {
    let mut buf = vec![0u8; engine.snapshot_len()];
    engine.save(&mut buf).unwrap();
    buf
}

/// The engine's f̄ as a vector (the engine computes it into a buffer).
pub fn f_bar<const B: usize, const T: usize>(e: &EngineOf<B, T>) -> Vec<f64> {
    let mut out = vec![0.0; e.space().bin_count()];
    e.f_bar(&mut out).unwrap();
    out
}
