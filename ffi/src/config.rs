//! The engine's configuration as C sees it: the integer codes of its enums,
//! the capacity constants, `RmrlGtsConfig` (the paper's spaces),
//! `RmrlGtsBoxConfig` (any box, and the interpolation) and `RmrlGtsRegions`,
//! and their checked conversion to and from the core's types.

use crate::boundary::*;
use crate::*;
use rmrl_gts_core::{BoxSpace, Config, Error, Interpolation, SpaceKind, Strategy, WeightMode};

/// [τmin, τmax] with 0 ≤ τmin; difficulty τ.
pub const RMRL_GTS_SPACE_ONE_SIDED_1D: i32 = 0;
/// [−τmax, τmax]; difficulty |τ|.
pub const RMRL_GTS_SPACE_SYMMETRIC_1D: i32 = 1;
/// [−L, L]²; difficulty max(|x|, |y|).
pub const RMRL_GTS_SPACE_SYMMETRIC_2D: i32 = 2;
/// A box of 1 to 3 axes (`RmrlGtsBoxConfig`); `rmrl_gts_get_config` reports
/// it with this code and the τ fields 0.
pub const RMRL_GTS_SPACE_BOX: i32 = 3;
/// The paper's natural cubic spline between sampled bins.
pub const RMRL_GTS_INTERPOLATION_NATURAL_SPLINE: i32 = 0;
/// Fritsch–Carlson monotone cubic: never outside its neighbouring sampled values.
pub const RMRL_GTS_INTERPOLATION_PCHIP: i32 = 1;
/// Straight lines between sampled bins.
pub const RMRL_GTS_INTERPOLATION_LINEAR: i32 = 2;
/// MAML's baseline: uniform over the box at every epoch.
pub const RMRL_GTS_STRATEGY_UNIFORM: i32 = 0;
/// Approach I alone: region restriction, uniform within each region.
pub const RMRL_GTS_STRATEGY_APPROACH1: i32 = 1;
/// Approach II alone: δ-mixed prioritised sampling over the whole box.
pub const RMRL_GTS_STRATEGY_APPROACH2: i32 = 2;
/// Both approaches: RMRL-GTS.
pub const RMRL_GTS_STRATEGY_RMRL_GTS: i32 = 3;
/// The paper's Eq. (method2-1) as printed: c_i = i, f = Σ c_i R / n.
pub const RMRL_GTS_WEIGHT_PAPER: i32 = 0;
/// An epoch-weighted mean: c_i = i + 1, f = Σ c_i R / Σ c_i.
pub const RMRL_GTS_WEIGHT_WEIGHTED_MEAN: i32 = 1;
/// The whole box.
pub const RMRL_GTS_REGION_ALL: i32 = 0;
/// T_easy.
pub const RMRL_GTS_REGION_EASY: i32 = 1;
/// T_middle.
pub const RMRL_GTS_REGION_MIDDLE: i32 = 2;
/// T_difficult.
pub const RMRL_GTS_REGION_DIFFICULT: i32 = 3;
/// Tasks per epoch the engine can hold (capacities are fixed at compile time).
pub const RMRL_GTS_MAX_TASKS: usize = 256;
/// Bins per axis the engine can hold.
pub const RMRL_GTS_MAX_BINS_PER_AXIS: usize = 64;
/// Bins in all the engine can hold.
pub const RMRL_GTS_MAX_BINS: usize = 4096;
/// Axes a box can have.
pub const RMRL_GTS_MAX_DIM: usize = 3;
/// The largest snapshot an engine of the paper's spaces with the natural
/// spline writes (format version 2), in bytes: every engine `rmrl_gts_new`
/// and `rmrl_gts_init` make, until one restores a box's snapshot.
pub const RMRL_GTS_MAX_SNAPSHOT_LEN: usize = 86_134;
/// The largest snapshot any engine writes (format version 3: box spaces and
/// interpolations beyond the natural spline), in bytes. `rmrl_gts_snapshot_len`
/// gives one engine's.
pub const RMRL_GTS_MAX_BOX_SNAPSHOT_LEN: usize = 88_306;

/// The engine's configuration. Integer fields take the `RMRL_GTS_SPACE_*`,
/// `RMRL_GTS_STRATEGY_*` and `RMRL_GTS_WEIGHT_*` codes; any other value is an
/// error, never undefined behaviour. Symmetric kinds need tau_min = −tau_max.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct RmrlGtsConfig {
    /// An `RMRL_GTS_SPACE_*` code.
    pub space_kind: i32,
    /// An `RMRL_GTS_STRATEGY_*` code.
    pub strategy: i32,
    /// An `RMRL_GTS_WEIGHT_*` code.
    pub weight_mode: i32,
    /// N: tasks per epoch, 1 ..= RMRL_GTS_MAX_TASKS.
    pub tasks_per_epoch: u32,
    /// N_epoch: the schedule's length.
    pub n_epoch: u32,
    /// n_interval: number of region expansions.
    pub n_interval: u32,
    /// τmin: the low end of every axis (symmetric kinds: −τmax).
    pub tau_min: f64,
    /// τmax: the high end of every axis.
    pub tau_max: f64,
    /// dτ_bin.
    pub bin_width: f64,
    /// δ ∈ [0, 1].
    pub delta: f64,
    /// Expanded by SplitMix64 into the generator's state and stream, so
    /// consecutive seeds (0, 1, 2, …) give independent runs.
    pub seed: u64,
}

/// A box task space of `dim` axes and the whole configuration around it
/// (SPEC §9): per axis i the interval `[low[i], high[i]]` in bins `bin_width[i]`
/// wide, the easy point's coordinate `easy[i]` and the scale `scale[i]` > 0;
/// difficulty max_i |x_i − easy_i| / scale_i. Fields of the axes from `dim`
/// on must be 0. A box that is one of the paper's spaces builds that space's
/// engine, bit for bit. Made by `rmrl_gts_box_config_default`; an addition to
/// the ABI beside `RmrlGtsConfig`, which keeps its layout.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct RmrlGtsBoxConfig {
    /// The low end of each axis.
    pub low: [f64; RMRL_GTS_MAX_DIM],
    /// The high end of each axis.
    pub high: [f64; RMRL_GTS_MAX_DIM],
    /// The easy point c: difficulty 0.
    pub easy: [f64; RMRL_GTS_MAX_DIM],
    /// s_i: one unit of difficulty along axis i.
    pub scale: [f64; RMRL_GTS_MAX_DIM],
    /// dτ_bin along each axis.
    pub bin_width: [f64; RMRL_GTS_MAX_DIM],
    /// δ ∈ [0, 1].
    pub delta: f64,
    /// Expanded by SplitMix64, as `RmrlGtsConfig`'s.
    pub seed: u64,
    /// Axes: 1, 2 or 3.
    pub dim: u32,
    /// An `RMRL_GTS_STRATEGY_*` code.
    pub strategy: i32,
    /// An `RMRL_GTS_WEIGHT_*` code.
    pub weight_mode: i32,
    /// An `RMRL_GTS_INTERPOLATION_*` code.
    pub interpolation: i32,
    /// N: tasks per epoch, 1 ..= RMRL_GTS_MAX_TASKS.
    pub tasks_per_epoch: u32,
    /// N_epoch: the schedule's length.
    pub n_epoch: u32,
    /// n_interval: number of region expansions.
    pub n_interval: u32,
}

/// Approach I's regions, intervals of difficulty d: T_easy d < m1, T_middle
/// m1 ≤ d < m2 (up to d_max inclusive once m2 ≥ d_max), T_difficult the rest.
/// A region need not hold a bin centre: draws come from its own bounds.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct RmrlGtsRegions {
    /// τ_mean: the difficulty of the epoch-0 task scored closest to the mean.
    pub tau_mean: f64,
    /// T_middle's lower bound.
    pub m1: f64,
    /// T_middle's upper bound.
    pub m2: f64,
    /// Expansions applied so far, 0 ..= n_interval.
    pub expansions: u32,
}

pub(crate) fn config_from_c(c: &RmrlGtsConfig) -> Result<Config, Error> {
    let config = Config {
        kind: SpaceKind::from_code(c.space_kind)?,
        strategy: Strategy::from_code(c.strategy)?,
        weight_mode: WeightMode::from_code(c.weight_mode)?,
        tau_min: c.tau_min,
        tau_max: c.tau_max,
        bin_width: c.bin_width,
        boxed: BoxSpace::UNUSED,
        interpolation: Interpolation::NaturalSpline,
        delta: c.delta,
        tasks_per_epoch: c.tasks_per_epoch,
        n_epoch: c.n_epoch,
        n_interval: c.n_interval,
        seed: c.seed,
    };
    config.validate()?;
    Ok(config)
}

pub(crate) fn box_config_from_c(c: &RmrlGtsBoxConfig) -> Result<Config, Error> {
    let boxed = BoxSpace { dim: c.dim, low: c.low, high: c.high, easy: c.easy, scale: c.scale, bin_width: c.bin_width };
    let config = Config {
        strategy: Strategy::from_code(c.strategy)?,
        weight_mode: WeightMode::from_code(c.weight_mode)?,
        interpolation: Interpolation::from_code(c.interpolation)?,
        delta: c.delta,
        tasks_per_epoch: c.tasks_per_epoch,
        n_epoch: c.n_epoch,
        n_interval: c.n_interval,
        seed: c.seed,
        ..Config::box_space(boxed)
    };
    config.validate()?;
    Ok(config)
}

pub(crate) fn box_config_to_c(c: &Config) -> RmrlGtsBoxConfig {
    let b = c.as_box();
    RmrlGtsBoxConfig {
        low: b.low,
        high: b.high,
        easy: b.easy,
        scale: b.scale,
        bin_width: b.bin_width,
        delta: c.delta,
        seed: c.seed,
        dim: b.dim,
        strategy: c.strategy.code(),
        weight_mode: c.weight_mode.code(),
        interpolation: c.interpolation.code(),
        tasks_per_epoch: c.tasks_per_epoch,
        n_epoch: c.n_epoch,
        n_interval: c.n_interval,
    }
}

pub(crate) fn config_to_c(c: &Config) -> RmrlGtsConfig {
    RmrlGtsConfig {
        space_kind: c.kind.code(),
        strategy: c.strategy.code(),
        weight_mode: c.weight_mode.code(),
        tasks_per_epoch: c.tasks_per_epoch,
        n_epoch: c.n_epoch,
        n_interval: c.n_interval,
        tau_min: c.tau_min,
        tau_max: c.tau_max,
        bin_width: c.bin_width,
        delta: c.delta,
        seed: c.seed,
    }
}

/// Reads a C config through a checked pointer and validates it.
///
/// # Safety
/// `config` must be NULL or valid for a read of `RmrlGtsConfig`.
pub(crate) unsafe fn read_config(config: *const RmrlGtsConfig) -> Result<Config, RmrlGtsStatus> {
    let config = checked(config)?;
    // SAFETY: non-NULL and aligned (checked), readable by the caller's contract.
    Ok(config_from_c(unsafe { &*config })?)
}

/// Reads a C box config through a checked pointer and validates it.
///
/// # Safety
/// `config` must be NULL or valid for a read of `RmrlGtsBoxConfig`.
pub(crate) unsafe fn read_box_config(config: *const RmrlGtsBoxConfig) -> Result<Config, RmrlGtsStatus> {
    let config = checked(config)?;
    // SAFETY: non-NULL and aligned (checked), readable by the caller's contract.
    Ok(box_config_from_c(unsafe { &*config })?)
}
