//! What a trainer tells the engine once, at construction.

use crate::{Error, MAX_BIN_WIDTH, MAX_BINS_PER_AXIS, MAX_COORDINATE, MAX_TASKS, MIN_BIN_WIDTH};

/// The shape of the task space and how difficulty is read from a task (SPEC §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpaceKind {
    /// [τmin, τmax] with 0 ≤ τmin; difficulty τ (velocity tasks).
    OneSided1D,
    /// [−τmax, τmax]; difficulty |τ| (the paper's Eq. aprroach1-negative).
    Symmetric1D,
    /// [−L, L]²; difficulty max(|x|, |y|), so regions are square shells (2D navigation).
    Symmetric2D,
}

impl SpaceKind {
    /// Coordinates per task.
    pub const fn dim(self) -> usize {
        match self {
            SpaceKind::Symmetric2D => 2,
            _ => 1,
        }
    }

    /// Inverse of `code`, for bindings that receive integers.
    pub const fn from_code(code: i32) -> Result<Self, Error> {
        match code {
            0 => Ok(SpaceKind::OneSided1D),
            1 => Ok(SpaceKind::Symmetric1D),
            2 => Ok(SpaceKind::Symmetric2D),
            _ => Err(Error::InvalidSpaceKind),
        }
    }

    /// The stable integer of this kind (C ABI and snapshots).
    pub const fn code(self) -> i32 {
        self as i32
    }
}

/// How each epoch's tasks are drawn (SPEC §3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// MAML's baseline: uniform over the box at every epoch.
    Uniform,
    /// Approach I alone: region restriction, uniform within each region.
    Approach1,
    /// Approach II alone: the whole box is T_easy, δ-mixed prioritised sampling.
    Approach2,
    /// Both approaches: RMRL-GTS.
    RmrlGts,
}

impl Strategy {
    /// Inverse of `code`, for bindings that receive integers.
    pub const fn from_code(code: i32) -> Result<Self, Error> {
        match code {
            0 => Ok(Strategy::Uniform),
            1 => Ok(Strategy::Approach1),
            2 => Ok(Strategy::Approach2),
            3 => Ok(Strategy::RmrlGts),
            _ => Err(Error::InvalidStrategy),
        }
    }

    /// The stable integer of this strategy (C ABI and snapshots).
    pub const fn code(self) -> i32 {
        self as i32
    }

    /// Whether Approach I's regions govern the draws.
    pub const fn restricts_regions(self) -> bool {
        matches!(self, Strategy::Approach1 | Strategy::RmrlGts)
    }

    /// Whether epoch 0 is the constant-interval grid (all but `uniform`).
    pub const fn starts_with_grid(self) -> bool {
        !matches!(self, Strategy::Uniform)
    }
}

/// How epochs weigh a bin's records in f (SPEC §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WeightMode {
    /// The paper's Eq. (method2-1) as printed: c_i = i, f = Σ c_i R / n.
    Paper,
    /// An epoch-weighted mean: c_i = i + 1, f = Σ c_i R / Σ c_i.
    WeightedMean,
}

impl WeightMode {
    /// Inverse of `code`, for bindings that receive integers.
    pub const fn from_code(code: i32) -> Result<Self, Error> {
        match code {
            0 => Ok(WeightMode::Paper),
            1 => Ok(WeightMode::WeightedMean),
            _ => Err(Error::InvalidWeightMode),
        }
    }

    /// The stable integer of this mode (C ABI and snapshots).
    pub const fn code(self) -> i32 {
        self as i32
    }
}

/// Everything the engine needs to know. `tau_min`/`tau_max` bound every axis;
/// symmetric kinds need `tau_min == -tau_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// The task space and its difficulty.
    pub kind: SpaceKind,
    /// How each epoch's tasks are drawn.
    pub strategy: Strategy,
    /// How epochs weigh a bin's records in f.
    pub weight_mode: WeightMode,
    /// τmin: the low end of every axis of the box.
    pub tau_min: f64,
    /// τmax: the high end of every axis of the box.
    pub tau_max: f64,
    /// dτ_bin.
    pub bin_width: f64,
    /// δ: the share of T_easy draws made uniformly.
    pub delta: f64,
    /// N: tasks drawn per epoch (N_batch = N_sample).
    pub tasks_per_epoch: u32,
    /// N_epoch: the length of the schedule.
    pub n_epoch: u32,
    /// n_interval: how many times Approach I expands the regions.
    pub n_interval: u32,
    /// The generator's seed, expanded by SplitMix64 (SPEC §6).
    pub seed: u64,
}

impl Config {
    /// The paper's velocity setting: v ∈ [0, 3], RMRL-GTS, N 40, N_epoch 200.
    pub const fn paper_velocity() -> Self {
        Config {
            kind: SpaceKind::OneSided1D,
            strategy: Strategy::RmrlGts,
            weight_mode: WeightMode::Paper,
            tau_min: 0.0,
            tau_max: 3.0,
            bin_width: 0.1,
            delta: 0.1,
            tasks_per_epoch: 40,
            n_epoch: 200,
            n_interval: 10,
            seed: 0,
        }
    }

    /// The paper's 2D-navigation setting: [−L, L]², N 20, N_epoch 200.
    pub const fn paper_navigation(half_width: f64) -> Self {
        Config { kind: SpaceKind::Symmetric2D, tau_min: -half_width, tau_max: half_width, tasks_per_epoch: 20, ..Config::paper_velocity() }
    }

    /// Checks every field; the first failure found is returned.
    pub fn validate(&self) -> Result<(), Error> {
        let (lo, hi) = (self.tau_min, self.tau_max);
        let shaped = match self.kind {
            SpaceKind::OneSided1D => lo >= 0.0,
            SpaceKind::Symmetric1D | SpaceKind::Symmetric2D => lo == -hi,
        };
        let within = |x: f64| (-MAX_COORDINATE..=MAX_COORDINATE).contains(&x);
        if !(within(lo) && within(hi) && lo < hi && shaped) {
            return Err(Error::InvalidBox);
        }
        // Bin edges lo + k·w stay distinct to 2⁻⁵²·1e9 ≈ 2e-7 of a bin, so no two
        // spline knots coincide however far the box sits from 0.
        let resolvable = self.bin_width >= 1e-9 * lo.abs().max(hi.abs());
        if !((MIN_BIN_WIDTH..=MAX_BIN_WIDTH).contains(&self.bin_width) && resolvable) {
            return Err(Error::InvalidBinWidth);
        }
        if bins_per_axis(lo, hi, self.bin_width) > MAX_BINS_PER_AXIS {
            return Err(Error::TooManyBins);
        }
        if !(0.0..=1.0).contains(&self.delta) {
            return Err(Error::InvalidDelta);
        }
        if self.tasks_per_epoch == 0 {
            return Err(Error::InvalidTaskCount);
        }
        if self.tasks_per_epoch as usize > MAX_TASKS {
            return Err(Error::TaskCountOverCapacity);
        }
        if self.n_epoch == 0 {
            return Err(Error::InvalidEpochCount);
        }
        if self.n_interval == 0 {
            return Err(Error::InvalidIntervalCount);
        }
        Ok(())
    }
}

/// n = ⌈(hi − lo)/w − ε⌉ bins (SPEC §2 Edges, the ε of [`crate::space`]'s
/// edge rule), so that [0, 3] with w = 0.1 is 30 bins, not 31. Saturates
/// instead of overflowing.
pub(crate) fn bins_per_axis(lo: f64, hi: f64, width: f64) -> usize {
    let ratio = (hi - lo) / width;
    if ratio.is_nan() || ratio >= (MAX_BINS_PER_AXIS + 1) as f64 {
        return usize::MAX;
    }
    let n = libm::ceil(ratio - crate::space::EDGE_EPSILON);
    (n as usize).max(1)
}
