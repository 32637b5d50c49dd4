//! Approach I: the T_easy / T_middle / T_difficult schedule (SPEC §4).

use crate::space::Space;
use crate::{Config, Point};

/// One of the three task regions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// T_easy: difficulty below m1.
    Easy = 0,
    /// T_middle: difficulty in [m1, m2) (up to d_max once m2 ≥ d_max).
    Middle = 1,
    /// T_difficult: the rest, not drawn from.
    Difficult = 2,
}

impl Region {
    /// C codes: 1 easy, 2 middle, 3 difficult (0 means the whole box).
    pub const fn from_code(code: i32) -> Result<Option<Region>, crate::Error> {
        match code {
            0 => Ok(None),
            1 => Ok(Some(Region::Easy)),
            2 => Ok(Some(Region::Middle)),
            3 => Ok(Some(Region::Difficult)),
            _ => Err(crate::Error::InvalidRegion),
        }
    }
}

/// The region boundaries in force: T_easy d < m1, T_middle m1 ≤ d < m2, the rest difficult.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Regions {
    /// T_middle's lower bound: T_easy is below it.
    pub m1: f64,
    /// T_middle's upper bound: T_difficult starts there.
    pub m2: f64,
    /// Expansions applied so far, 0 ..= n_interval.
    pub expansions: u32,
    pub(crate) d_max: f64,
}

impl Regions {
    /// Once m2 reaches d_max, T_middle includes d_max and T_difficult is empty.
    pub fn classify(&self, d: f64) -> Region {
        if d < self.m1 {
            Region::Easy
        } else if d < self.m2 || self.m2 >= self.d_max {
            Region::Middle
        } else {
            Region::Difficult
        }
    }
}

/// The schedule fixed by epoch 0's scores. Everything else is derived from
/// τ_mean, the config and the number of expansions applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    pub(crate) tau_mean: f64,
    pub(crate) expansions: u32,
}

impl Schedule {
    /// τ_mean: the difficulty of the epoch-0 task whose score is closest to
    /// the mean score; ties go to the easier task, then to the earlier one.
    pub(crate) fn from_epoch_zero(space: &Space, tasks: &[Point], scores: &[f64]) -> Self {
        let mean = scores.iter().sum::<f64>() / scores.len() as f64;
        let mut best = (f64::INFINITY, f64::INFINITY);
        for (task, score) in tasks.iter().zip(scores) {
            let key = (libm::fabs(score - mean), space.difficulty(*task));
            if key.0 < best.0 || (key.0 == best.0 && key.1 < best.1) {
                best = key;
            }
        }
        Schedule { tau_mean: best.1, expansions: 0 }
    }

    /// τ_mean: the difficulty of the epoch-0 task scored closest to the mean.
    pub fn tau_mean(&self) -> f64 {
        self.tau_mean
    }

    /// n_batch = max(1, round(0.5·N_epoch / n_interval)).
    pub fn n_batch(config: &Config) -> u32 {
        let n = libm::round(0.5 * config.n_epoch as f64 / config.n_interval as f64);
        (n as u32).max(1)
    }

    /// The first expansion epoch, ⌈N_epoch / 2⌉ (0.5·N_epoch when N_epoch is even).
    pub fn first_expansion_epoch(config: &Config) -> u32 {
        config.n_epoch.div_ceil(2)
    }

    /// Whether the regions expand at the start of `epoch`.
    pub(crate) fn expands_at(&self, config: &Config, epoch: u32) -> bool {
        let first = Self::first_expansion_epoch(config);
        self.expansions < config.n_interval && epoch >= first && (epoch - first).is_multiple_of(Self::n_batch(config))
    }

    /// m1 and m2 after the expansions applied so far: m1 = τ_mean and
    /// m2 = τ_mean + 0.25·(d_max − τ_mean) at first; each expansion sets
    /// m1 ← m2, m2 ← m2 + dτ with dτ = (d_max − τ_mean) / n_interval.
    pub(crate) fn regions(&self, space: &Space, config: &Config) -> Regions {
        let (_, d_max) = space.difficulty_range();
        let span = d_max - self.tau_mean;
        let d_tau = span / config.n_interval as f64;
        let m2_after = |k: u32| self.tau_mean + 0.25 * span + k as f64 * d_tau;
        let m1 = match self.expansions {
            0 => self.tau_mean,
            k => m2_after(k - 1),
        };
        Regions { m1, m2: m2_after(self.expansions), expansions: self.expansions, d_max }
    }
}
