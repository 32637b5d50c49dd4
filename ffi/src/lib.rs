//! C ABI of the RMRL-GTS curriculum engine: a thin shell over `rmrl-gts-core`.
//!
//! Every entry point returns an [`RmrlGtsStatus`] (an `int32_t`, `RMRL_GTS_OK`
//! = 0) and writes its answers through out-pointers. Every pointer is checked for NULL
//! and alignment, every code that comes from C is taken as an integer and
//! checked, every body runs behind one panic guard, and a refused call leaves
//! the engine exactly as it was. An engine is not thread-safe: one caller at
//! a time.
//!
//! Two ways to make an engine: `rmrl_gts_new` / `rmrl_gts_free` (heap), or
//! `rmrl_gts_engine_size_for` / `rmrl_gts_engine_align` / `rmrl_gts_init` into
//! caller memory (no allocation anywhere; nothing to release). Either way the
//! engine takes the memory its configuration needs: one of three sizes, the
//! smallest whose capacities hold the config (see `Tier`).

#![deny(missing_docs)]
#![warn(clippy::undocumented_unsafe_blocks)]

use core::ffi::{CStr, c_char, c_void};
use core::mem::{align_of, size_of};
use core::slice;
use rmrl_gts_core::{Config, Engine, Engine1D, EngineOf, Error, MAX_TASKS, Point, Region, Regions, Space, SpaceKind, Strategy, WeightMode};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The status every entry point returns: `RMRL_GTS_OK` (0) or the reason the
/// call was refused, in which case nothing was changed. Each value's comment
/// is the message `rmrl_gts_status_str` gives for it.
#[repr(i32)]
#[allow(non_camel_case_types)] // The C names, spelled as hyper's `hyper_code` spells its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RmrlGtsStatus {
    /// ok
    RMRL_GTS_OK = 0,
    /// a required pointer is NULL
    RMRL_GTS_ERR_NULL_POINTER = 1,
    /// a pointer is not aligned for its type
    RMRL_GTS_ERR_MISALIGNED = 2,
    /// internal error caught at the ABI boundary; the engine is unchanged
    RMRL_GTS_ERR_INTERNAL = 3,
    /// space kind must be one_sided_1d, symmetric_1d or symmetric_2d
    RMRL_GTS_ERR_INVALID_SPACE_KIND = 10,
    /// strategy must be uniform, approach1, approach2 or rmrl_gts
    RMRL_GTS_ERR_INVALID_STRATEGY = 11,
    /// weight mode must be paper or weighted_mean
    RMRL_GTS_ERR_INVALID_WEIGHT_MODE = 12,
    /// task box must lie in [-1e100, 1e100] with tau_min < tau_max (one-sided: 0 <= tau_min; symmetric: tau_min = -tau_max)
    RMRL_GTS_ERR_INVALID_BOX = 13,
    /// bin width must lie in [1e-60, 1e60] and be at least 1e-9 of the box's largest coordinate
    RMRL_GTS_ERR_INVALID_BIN_WIDTH = 14,
    /// box / bin width gives more bins than the engine holds (at most MAX_BINS_PER_AXIS per axis)
    RMRL_GTS_ERR_TOO_MANY_BINS = 15,
    /// delta must lie in [0, 1]
    RMRL_GTS_ERR_INVALID_DELTA = 16,
    /// tasks per epoch must be at least 1
    RMRL_GTS_ERR_INVALID_TASK_COUNT = 17,
    /// tasks per epoch is above the engine's task capacity (at most MAX_TASKS)
    RMRL_GTS_ERR_TASK_COUNT_OVER_CAPACITY = 18,
    /// n_epoch must be at least 1
    RMRL_GTS_ERR_INVALID_EPOCH_COUNT = 19,
    /// n_interval must be at least 1
    RMRL_GTS_ERR_INVALID_INTERVAL_COUNT = 20,
    /// epoch is not the one the engine expects next
    RMRL_GTS_ERR_WRONG_EPOCH = 21,
    /// calls must alternate: next_tasks(e), then record(e)
    RMRL_GTS_ERR_OUT_OF_ORDER = 22,
    /// tasks and scores differ in length
    RMRL_GTS_ERR_LENGTH_MISMATCH = 23,
    /// record needs at least one task
    RMRL_GTS_ERR_EMPTY_RECORD = 24,
    /// more tasks than the engine's task capacity
    RMRL_GTS_ERR_LENGTH_OVER_CAPACITY = 25,
    /// a score is NaN or infinite
    RMRL_GTS_ERR_NON_FINITE_SCORE = 26,
    /// a task is not finite or lies outside the task box
    RMRL_GTS_ERR_TASK_OUTSIDE_BOX = 27,
    /// output buffer is too small
    RMRL_GTS_ERR_BUFFER_TOO_SMALL = 28,
    /// snapshot is truncated, corrupted or not an engine snapshot
    RMRL_GTS_ERR_BAD_SNAPSHOT = 29,
    /// snapshot format version is not supported
    RMRL_GTS_ERR_SNAPSHOT_VERSION = 30,
    /// no regions: the strategy restricts none, or epoch 0 is not recorded yet
    RMRL_GTS_ERR_NO_REGIONS = 31,
    /// region must be all, easy, middle or difficult
    RMRL_GTS_ERR_INVALID_REGION = 32,
    /// a score's magnitude is above 1e100
    RMRL_GTS_ERR_SCORE_OUT_OF_RANGE = 33,
    /// a bin's record count would pass 4294967295
    RMRL_GTS_ERR_COUNT_OVERFLOW = 34,
    /// epochs run from 0 to 4294967294: the epoch counter is at its end
    RMRL_GTS_ERR_EPOCHS_EXHAUSTED = 35,
}

/// The ABI's own statuses; every other one is an engine error.
const ABI_STATUSES: [RmrlGtsStatus; 4] = [
    RmrlGtsStatus::RMRL_GTS_OK,
    RmrlGtsStatus::RMRL_GTS_ERR_NULL_POINTER,
    RmrlGtsStatus::RMRL_GTS_ERR_MISALIGNED,
    RmrlGtsStatus::RMRL_GTS_ERR_INTERNAL,
];

/// The one mapping from the core's errors to the ABI's statuses.
impl From<Error> for RmrlGtsStatus {
    fn from(e: Error) -> Self {
        use RmrlGtsStatus::*;
        match e {
            Error::InvalidSpaceKind => RMRL_GTS_ERR_INVALID_SPACE_KIND,
            Error::InvalidStrategy => RMRL_GTS_ERR_INVALID_STRATEGY,
            Error::InvalidWeightMode => RMRL_GTS_ERR_INVALID_WEIGHT_MODE,
            Error::InvalidBox => RMRL_GTS_ERR_INVALID_BOX,
            Error::InvalidBinWidth => RMRL_GTS_ERR_INVALID_BIN_WIDTH,
            Error::TooManyBins => RMRL_GTS_ERR_TOO_MANY_BINS,
            Error::InvalidDelta => RMRL_GTS_ERR_INVALID_DELTA,
            Error::InvalidTaskCount => RMRL_GTS_ERR_INVALID_TASK_COUNT,
            Error::TaskCountOverCapacity => RMRL_GTS_ERR_TASK_COUNT_OVER_CAPACITY,
            Error::InvalidEpochCount => RMRL_GTS_ERR_INVALID_EPOCH_COUNT,
            Error::InvalidIntervalCount => RMRL_GTS_ERR_INVALID_INTERVAL_COUNT,
            Error::WrongEpoch => RMRL_GTS_ERR_WRONG_EPOCH,
            Error::OutOfOrder => RMRL_GTS_ERR_OUT_OF_ORDER,
            Error::LengthMismatch => RMRL_GTS_ERR_LENGTH_MISMATCH,
            Error::EmptyRecord => RMRL_GTS_ERR_EMPTY_RECORD,
            Error::LengthOverCapacity => RMRL_GTS_ERR_LENGTH_OVER_CAPACITY,
            Error::NonFiniteScore => RMRL_GTS_ERR_NON_FINITE_SCORE,
            Error::TaskOutsideBox => RMRL_GTS_ERR_TASK_OUTSIDE_BOX,
            Error::BufferTooSmall => RMRL_GTS_ERR_BUFFER_TOO_SMALL,
            Error::BadSnapshot => RMRL_GTS_ERR_BAD_SNAPSHOT,
            Error::SnapshotVersion => RMRL_GTS_ERR_SNAPSHOT_VERSION,
            Error::NoRegions => RMRL_GTS_ERR_NO_REGIONS,
            Error::InvalidRegion => RMRL_GTS_ERR_INVALID_REGION,
            Error::ScoreOutOfRange => RMRL_GTS_ERR_SCORE_OUT_OF_RANGE,
            Error::CountOverflow => RMRL_GTS_ERR_COUNT_OVERFLOW,
            Error::EpochsExhausted => RMRL_GTS_ERR_EPOCHS_EXHAUSTED,
        }
    }
}

impl RmrlGtsStatus {
    /// The status with this integer code, if any.
    fn from_code(code: i32) -> Option<Self> {
        ABI_STATUSES.into_iter().chain(Error::ALL.iter().map(|&e| e.into())).find(|&s| s as i32 == code)
    }

    /// The status's message, as its comment in the header states it.
    fn message(self) -> &'static CStr {
        match self {
            RmrlGtsStatus::RMRL_GTS_OK => c"ok",
            RmrlGtsStatus::RMRL_GTS_ERR_NULL_POINTER => c"a required pointer is NULL",
            RmrlGtsStatus::RMRL_GTS_ERR_MISALIGNED => c"a pointer is not aligned for its type",
            RmrlGtsStatus::RMRL_GTS_ERR_INTERNAL => c"internal error caught at the ABI boundary; the engine is unchanged",
            engine => Error::ALL.iter().find(|&&e| RmrlGtsStatus::from(e) == engine).map_or(c"", |e| e.c_message()),
        }
    }
}

/// [τmin, τmax] with 0 ≤ τmin; difficulty τ.
pub const RMRL_GTS_SPACE_ONE_SIDED_1D: i32 = 0;
/// [−τmax, τmax]; difficulty |τ|.
pub const RMRL_GTS_SPACE_SYMMETRIC_1D: i32 = 1;
/// [−L, L]²; difficulty max(|x|, |y|).
pub const RMRL_GTS_SPACE_SYMMETRIC_2D: i32 = 2;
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
/// The largest snapshot any engine writes, in bytes.
pub const RMRL_GTS_MAX_SNAPSHOT_LEN: usize = 86_134;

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

/// An engine. Opaque: made by `rmrl_gts_new` or `rmrl_gts_init`, in the
/// memory its configuration needs (`rmrl_gts_engine_size_for`).
pub struct RmrlGtsEngine {
    // Its memory is a `Slot` of its tier; the zero-length field makes pointers to it 8-aligned.
    _opaque: [u64; 0],
}

/// The start of every engine's memory.
#[repr(C)]
struct Header {
    /// A `Tier` code, set when the engine is built and never changed.
    tier: u32,
    /// Made by `rmrl_gts_new`: only then does `rmrl_gts_free` release it.
    heap: bool,
}

/// A header and the engine of its tier: what an engine's memory holds.
#[repr(C)]
struct Slot<E> {
    header: Header,
    engine: E,
}

/// The 2D tier: up to 40 × 40 bins (2D navigation at L = 2 with the paper's bin width), in 64 KB.
type Engine2D = EngineOf<1600, MAX_TASKS>;

/// The engine sizes the ABI builds, smallest first: an engine is built in the
/// first whose capacities hold its config.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Tier {
    /// Any 1D config (`Engine1D`: 64 bins), about 7 KB.
    OneD = 1,
    /// 2D up to 1600 bins (`Engine2D`), about 62 KB.
    TwoD = 2,
    /// Any config (`Engine`), about 150 KB.
    Any = 3,
}

impl Tier {
    const ALL: [Tier; 3] = [Tier::OneD, Tier::TwoD, Tier::Any];

    /// The smallest tier holding `config` (validated).
    fn of(config: &Config) -> Result<Tier, Error> {
        Engine::check_capacity(config)?;
        let fits = |tier: &Tier| match tier {
            Tier::OneD => Engine1D::check_capacity(config).is_ok(),
            Tier::TwoD => Engine2D::check_capacity(config).is_ok(),
            Tier::Any => true,
        };
        Ok(Tier::ALL.into_iter().find(fits).unwrap_or(Tier::Any))
    }

    fn size(self) -> usize {
        match self {
            Tier::OneD => size_of::<Slot<Engine1D>>(),
            Tier::TwoD => size_of::<Slot<Engine2D>>(),
            Tier::Any => size_of::<Slot<Engine>>(),
        }
    }

    /// The tier a header names.
    fn of_code(code: u32) -> Option<Tier> {
        Tier::ALL.into_iter().find(|&t| t as u32 == code)
    }
}

/// What every engine of a tier is built from in place: copied into its
/// memory, then reset to its config. No entry point makes an engine-sized
/// value on the stack.
static PLACEHOLDER_1D: Slot<Engine1D> = Slot { header: header(Tier::OneD), engine: Engine1D::PLACEHOLDER };
static PLACEHOLDER_2D: Slot<Engine2D> = Slot { header: header(Tier::TwoD), engine: Engine2D::PLACEHOLDER };
static PLACEHOLDER_ANY: Slot<Engine> = Slot { header: header(Tier::Any), engine: Engine::PLACEHOLDER };
// A bitwise copy of a placeholder is a valid engine because an engine owns
// nothing: its only drop glue is heapless's Vec of tasks, which drops tasks,
// and a task owns nothing either.
const _: () = assert!(!core::mem::needs_drop::<Point>());
const _: () = assert!(
    align_of::<RmrlGtsEngine>() == 8
        && align_of::<Slot<Engine1D>>() == 8
        && align_of::<Slot<Engine2D>>() == 8
        && align_of::<Slot<Engine>>() == 8
);

const fn header(tier: Tier) -> Header {
    Header { tier: tier as u32, heap: false }
}

/// The tier named by the header of a live engine's memory.
///
/// # Safety
/// `p` must be non-NULL, aligned and point to a live engine.
unsafe fn tier_of(p: *const RmrlGtsEngine) -> Option<Tier> {
    // SAFETY: a live engine's memory starts with its header (the contract).
    Tier::of_code(unsafe { (*p.cast::<Header>()).tier })
}

/// Builds an engine of `config` (validated, fitting the slot's capacities) in `slot`.
///
/// # Safety
/// `slot` must be non-NULL, aligned and valid for a write of `Slot<EngineOf<B, T>>`.
unsafe fn build_in<const B: usize, const T: usize>(
    slot: *mut Slot<EngineOf<B, T>>,
    placeholder: &Slot<EngineOf<B, T>>,
    config: Config,
    heap: bool,
) -> Outcome {
    // SAFETY: `slot` is writable (the contract) and cannot overlap the static; the
    // copy is a valid engine that owns nothing (see the placeholders).
    let slot = unsafe {
        core::ptr::copy_nonoverlapping(placeholder, slot, 1);
        &mut *slot
    };
    slot.header.heap = heap;
    Ok(slot.engine.reset(config)?)
}

/// Builds an engine of `config` in `memory`, in the slot of `tier` (which holds the config).
///
/// # Safety
/// `memory` must be non-NULL, 8-aligned and valid for writes of `tier.size()` bytes.
unsafe fn build_tier(memory: *mut RmrlGtsEngine, tier: Tier, config: Config, heap: bool) -> Outcome {
    // SAFETY: the caller's contract covers the slot of `tier`, which each arm casts to.
    unsafe {
        match tier {
            Tier::OneD => build_in(memory.cast(), &PLACEHOLDER_1D, config, heap),
            Tier::TwoD => build_in(memory.cast(), &PLACEHOLDER_2D, config, heap),
            Tier::Any => build_in(memory.cast(), &PLACEHOLDER_ANY, config, heap),
        }
    }
}

/// The calls the ABI makes on an engine of any tier.
trait AnyEngine {
    fn config(&self) -> &Config;
    fn space(&self) -> &Space;
    fn epoch(&self) -> u32;
    fn next_tasks(&mut self, epoch: u32) -> Result<&[Point], Error>;
    fn record(&mut self, epoch: u32, tasks: &[Point], scores: &[f64]) -> Result<(), Error>;
    fn regions(&self) -> Result<Regions, Error>;
    fn tau_mean(&self) -> Result<f64, Error>;
    fn f(&self) -> &[f64];
    fn f_bar(&self, out: &mut [f64]) -> Result<usize, Error>;
    fn probabilities(&self, region: Option<Region>, out: &mut [f64]) -> Result<usize, Error>;
    fn snapshot_len(&self) -> usize;
    fn save(&self, out: &mut [u8]) -> Result<usize, Error>;
    fn restore_in_place(&mut self, bytes: &[u8]) -> Result<(), Error>;
}

impl<const B: usize, const T: usize> AnyEngine for EngineOf<B, T> {
    fn config(&self) -> &Config {
        EngineOf::config(self)
    }
    fn space(&self) -> &Space {
        EngineOf::space(self)
    }
    fn epoch(&self) -> u32 {
        EngineOf::epoch(self)
    }
    fn next_tasks(&mut self, epoch: u32) -> Result<&[Point], Error> {
        EngineOf::next_tasks(self, epoch)
    }
    fn record(&mut self, epoch: u32, tasks: &[Point], scores: &[f64]) -> Result<(), Error> {
        EngineOf::record(self, epoch, tasks, scores)
    }
    fn regions(&self) -> Result<Regions, Error> {
        EngineOf::regions(self)
    }
    fn tau_mean(&self) -> Result<f64, Error> {
        EngineOf::tau_mean(self)
    }
    fn f(&self) -> &[f64] {
        EngineOf::f(self)
    }
    fn f_bar(&self, out: &mut [f64]) -> Result<usize, Error> {
        EngineOf::f_bar(self, out)
    }
    fn probabilities(&self, region: Option<Region>, out: &mut [f64]) -> Result<usize, Error> {
        EngineOf::probabilities(self, region, out)
    }
    fn snapshot_len(&self) -> usize {
        EngineOf::snapshot_len(self)
    }
    fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
        EngineOf::save(self, out)
    }
    fn restore_in_place(&mut self, bytes: &[u8]) -> Result<(), Error> {
        EngineOf::restore_in_place(self, bytes)
    }
}

type Outcome = Result<(), RmrlGtsStatus>;

/// Runs `body` behind the panic guard and turns its outcome into a status.
fn guard(body: impl FnOnce() -> Outcome) -> RmrlGtsStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => RmrlGtsStatus::RMRL_GTS_OK,
        Ok(Err(status)) => status,
        Err(_) => RmrlGtsStatus::RMRL_GTS_ERR_INTERNAL,
    }
}

/// Checks a pointer for NULL and alignment.
fn checked<T>(p: *const T) -> Result<*const T, RmrlGtsStatus> {
    if p.is_null() {
        Err(RmrlGtsStatus::RMRL_GTS_ERR_NULL_POINTER)
    } else if !(p as usize).is_multiple_of(align_of::<T>()) {
        Err(RmrlGtsStatus::RMRL_GTS_ERR_MISALIGNED)
    } else {
        Ok(p)
    }
}

fn checked_mut<T>(p: *mut T) -> Result<*mut T, RmrlGtsStatus> {
    checked(p as *const T).map(|p| p as *mut T)
}

/// # Safety
/// `p` must be NULL or point to a live engine not used elsewhere during the call.
unsafe fn engine_mut<'a>(p: *mut RmrlGtsEngine) -> Result<&'a mut dyn AnyEngine, RmrlGtsStatus> {
    let p = checked_mut(p)?;
    // SAFETY: non-NULL and aligned (checked); a live engine by the caller's contract, so its
    // memory is the slot its header's tier names, built by `build_tier`.
    unsafe {
        match tier_of(p) {
            Some(Tier::OneD) => Ok(&mut (*p.cast::<Slot<Engine1D>>()).engine),
            Some(Tier::TwoD) => Ok(&mut (*p.cast::<Slot<Engine2D>>()).engine),
            Some(Tier::Any) => Ok(&mut (*p.cast::<Slot<Engine>>()).engine),
            None => Err(RmrlGtsStatus::RMRL_GTS_ERR_INTERNAL),
        }
    }
}

/// # Safety
/// As `engine_mut`.
unsafe fn engine_ref<'a>(p: *const RmrlGtsEngine) -> Result<&'a dyn AnyEngine, RmrlGtsStatus> {
    // SAFETY: as `engine_mut`; the reference is only read.
    unsafe { engine_mut(p.cast_mut()).map(|e| &*e) }
}

/// Writes `value` through a checked out-pointer.
///
/// # Safety
/// `out` must be NULL or valid for a write of `T`.
unsafe fn put<T>(out: *mut T, value: T) -> Outcome {
    let out = checked_mut(out)?;
    // SAFETY: non-NULL and aligned (checked); writable by the caller's contract.
    unsafe { out.write(value) };
    Ok(())
}

/// # Safety
/// `p` must be NULL or valid for reads of `len` values of `T`.
unsafe fn input<'a, T>(p: *const T, len: usize) -> Result<&'a [T], RmrlGtsStatus> {
    let p = checked(p)?;
    // SAFETY: non-NULL and aligned (checked); readable for `len` values by the caller's contract.
    Ok(unsafe { slice::from_raw_parts(p, len) })
}

/// # Safety
/// `p` must be NULL or valid for writes of `len` values of `T`.
unsafe fn output<'a, T>(p: *mut T, len: usize) -> Result<&'a mut [T], RmrlGtsStatus> {
    let p = checked_mut(p)?;
    // SAFETY: non-NULL and aligned (checked); writable for `len` values by the caller's contract.
    Ok(unsafe { slice::from_raw_parts_mut(p, len) })
}

fn config_from_c(c: &RmrlGtsConfig) -> Result<Config, Error> {
    let config = Config {
        kind: SpaceKind::from_code(c.space_kind)?,
        strategy: Strategy::from_code(c.strategy)?,
        weight_mode: WeightMode::from_code(c.weight_mode)?,
        tau_min: c.tau_min,
        tau_max: c.tau_max,
        bin_width: c.bin_width,
        delta: c.delta,
        tasks_per_epoch: c.tasks_per_epoch,
        n_epoch: c.n_epoch,
        n_interval: c.n_interval,
        seed: c.seed,
    };
    config.validate()?;
    Ok(config)
}

fn config_to_c(c: &Config) -> RmrlGtsConfig {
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

/// The library's version as a static NUL-terminated string, e.g. "0.1.0".
#[unsafe(no_mangle)]
pub extern "C" fn rmrl_gts_version() -> *const c_char {
    const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");
    VERSION.as_ptr().cast()
}

/// A static NUL-terminated message for any status code (unknown codes included).
#[unsafe(no_mangle)]
pub extern "C" fn rmrl_gts_status_str(status: i32) -> *const c_char {
    RmrlGtsStatus::from_code(status).map_or(c"unknown status code", RmrlGtsStatus::message).as_ptr()
}

/// Fills `out` with the paper's velocity setting: one-sided [0, 3], RMRL-GTS,
/// paper weighting, N 40, N_epoch 200, n_interval 10, dτ_bin 0.1, δ 0.1, seed 0.
///
/// # Safety
/// `out` must be NULL or valid for a write of `RmrlGtsConfig`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_config_default(out: *mut RmrlGtsConfig) -> RmrlGtsStatus {
    // SAFETY: `out` is NULL or writable (this function's contract); `put` checks NULL and alignment.
    guard(|| unsafe { put(out, config_to_c(&Config::paper_velocity())) })
}

/// Bytes of caller memory that `rmrl_gts_init` needs for any config (the
/// largest engine); `rmrl_gts_engine_size_for` gives what one config needs.
#[unsafe(no_mangle)]
pub extern "C" fn rmrl_gts_engine_size() -> usize {
    Tier::Any.size()
}

/// Bytes of caller memory that `rmrl_gts_init` needs for `config`: the
/// smallest engine whose capacities hold it (about 7 KB for any 1D config,
/// 62 KB for 2D up to 40 × 40 bins, 150 KB beyond).
///
/// # Safety
/// `config` NULL or valid for a read; `size` NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_engine_size_for(config: *const RmrlGtsConfig, size: *mut usize) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `config` is NULL or readable (this function's contract).
        let config = unsafe { read_config(config) }?;
        let tier = Tier::of(&config)?;
        // SAFETY: `size` is NULL or writable (this function's contract); `put` checks NULL and alignment.
        unsafe { put(size, tier.size()) }
    })
}

/// Alignment of the memory `rmrl_gts_init` needs.
#[unsafe(no_mangle)]
pub extern "C" fn rmrl_gts_engine_align() -> usize {
    align_of::<Slot<Engine>>()
}

/// Reads a C config through a checked pointer and validates it.
///
/// # Safety
/// `config` must be NULL or valid for a read of `RmrlGtsConfig`.
unsafe fn read_config(config: *const RmrlGtsConfig) -> Result<Config, RmrlGtsStatus> {
    let config = checked(config)?;
    // SAFETY: non-NULL and aligned (checked), readable by the caller's contract.
    Ok(config_from_c(unsafe { &*config })?)
}

/// Builds an engine inside caller memory of at least
/// `rmrl_gts_engine_size_for(config)` bytes aligned to `rmrl_gts_engine_align()`.
/// No allocation; the engine needs no release (do not pass it to
/// `rmrl_gts_free`, which would ignore it). The engine holds the configs of
/// its size: `rmrl_gts_restore` of a snapshot it cannot hold is refused.
///
/// # Safety
/// `memory` must be NULL or valid for writes of `size` bytes; `config` NULL or
/// valid; `out` NULL or valid for a write of one pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_init(
    memory: *mut c_void,
    size: usize,
    config: *const RmrlGtsConfig,
    out: *mut *mut RmrlGtsEngine,
) -> RmrlGtsStatus {
    guard(|| {
        let slot = checked_mut(memory.cast::<RmrlGtsEngine>())?;
        // SAFETY: `config` is NULL or readable (this function's contract).
        let config = unsafe { read_config(config) }?;
        checked_mut(out)?;
        let tier = Tier::of(&config)?;
        if size < tier.size() {
            return Err(Error::BufferTooSmall.into());
        }
        // SAFETY: `slot` is non-NULL and 8-aligned (checked) and holds `size` ≥ `tier.size()`
        // writable bytes by the caller's contract; `out` is NULL or writable, and `put` checks it.
        unsafe {
            build_tier(slot, tier, config, false)?;
            put(out, slot)
        }
    })
}

/// A fresh heap slot for an engine of `E`.
fn allocate<E>() -> *mut RmrlGtsEngine {
    Box::into_raw(Box::<Slot<E>>::new_uninit()).cast()
}

/// Releases the heap slot of an engine of `E`.
///
/// # Safety
/// `p` came from `allocate::<E>` and holds a built engine of `E`; it is released once.
unsafe fn release<E>(p: *mut RmrlGtsEngine) {
    // SAFETY: the contract: a `Box<Slot<E>>` turned into a raw pointer, live and built.
    drop(unsafe { Box::from_raw(p.cast::<Slot<E>>()) });
}

/// Builds an engine on the heap, of the size its config needs; release it with `rmrl_gts_free`.
///
/// # Safety
/// `config` NULL or valid; `out` NULL or valid for a write of one pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_new(config: *const RmrlGtsConfig, out: *mut *mut RmrlGtsEngine) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `config` is NULL or readable (this function's contract).
        let config = unsafe { read_config(config) }?;
        checked_mut(out)?;
        let tier = Tier::of(&config)?;
        let memory = match tier {
            Tier::OneD => allocate::<Engine1D>(),
            Tier::TwoD => allocate::<Engine2D>(),
            Tier::Any => allocate::<Engine>(),
        };
        // SAFETY: a fresh allocation of the tier's slot; `build_tier` leaves a valid engine in it
        // (a validated config that fits the tier: its reset cannot fail).
        unsafe { build_tier(memory, tier, config, true) }?;
        // SAFETY: `out` is non-NULL and aligned (checked) and writable by the caller's contract.
        unsafe { put(out, memory) }
    })
}

/// Releases an engine made by `rmrl_gts_new`. NULL and engines made by
/// `rmrl_gts_init` are ignored.
///
/// # Safety
/// `engine` must be NULL or an engine not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_free(engine: *mut RmrlGtsEngine) {
    let _ = guard(|| {
        if let Ok(p) = checked_mut(engine) {
            // SAFETY: a live engine (the caller's contract); one made by `rmrl_gts_new` came from
            // `allocate` for its header's tier and is released once, here.
            unsafe {
                if (*p.cast::<Header>()).heap {
                    match tier_of(p) {
                        Some(Tier::OneD) => release::<Engine1D>(p),
                        Some(Tier::TwoD) => release::<Engine2D>(p),
                        Some(Tier::Any) => release::<Engine>(p),
                        None => {}
                    }
                }
            }
        }
        Ok(())
    });
}

/// The engine's configuration.
///
/// # Safety
/// Pointers NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_get_config(engine: *const RmrlGtsEngine, out: *mut RmrlGtsConfig) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine (this function's contract).
        let e = unsafe { engine_ref(engine) }?;
        // SAFETY: `out` is NULL or writable (this function's contract); `put` checks NULL and alignment.
        unsafe { put(out, config_to_c(e.config())) }
    })
}

/// Coordinates per task (1 or 2) and bins along x and y (ny = 1 in 1D).
///
/// # Safety
/// Pointers NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_shape(
    engine: *const RmrlGtsEngine,
    dim: *mut usize,
    bins_x: *mut usize,
    bins_y: *mut usize,
) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine (this function's contract).
        let space = unsafe { engine_ref(engine) }?.space();
        let (nx, ny) = space.shape();
        for p in [dim, bins_x, bins_y] {
            checked_mut(p)?;
        }
        // SAFETY: all three are non-NULL and aligned (checked), writable by the caller's contract.
        unsafe {
            put(dim, space.dim())?;
            put(bins_x, nx)?;
            put(bins_y, ny)
        }
    })
}

/// The epoch the next `rmrl_gts_next_tasks` (or pending `rmrl_gts_record`) is for.
///
/// # Safety
/// Pointers NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_epoch(engine: *const RmrlGtsEngine, epoch: *mut u32) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine (this function's contract).
        let e = unsafe { engine_ref(engine) }?;
        // SAFETY: `epoch` is NULL or writable (this function's contract); `put` checks NULL and alignment.
        unsafe { put(epoch, e.epoch()) }
    })
}

/// Draws epoch `epoch`'s tasks into `tasks`, which holds `capacity` tasks of
/// `dim` doubles each (x then y in 2D); writes the task count to `count`.
/// Each draw picks a bin b of its pool with probability ∝ weight(b)·|b ∩ pool|
/// and a point uniformly inside b ∩ pool (SPEC §2 Draws).
///
/// # Safety
/// `tasks` NULL or valid for writes of `capacity · dim` doubles; others NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_next_tasks(
    engine: *mut RmrlGtsEngine,
    epoch: u32,
    tasks: *mut f64,
    capacity: usize,
    count: *mut usize,
) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine used by no one else during the call.
        let e = unsafe { engine_mut(engine) }?;
        let dim = e.space().dim();
        checked_mut(count)?;
        let n = e.config().tasks_per_epoch as usize;
        // SAFETY: `tasks` is NULL or writable for `capacity · dim` ≥ `min(capacity, n) · dim` doubles.
        let out = unsafe { output(tasks, capacity.min(n) * dim) }?;
        if capacity < n {
            return Err(Error::BufferTooSmall.into());
        }
        let drawn = e.next_tasks(epoch)?;
        for (chunk, t) in out.chunks_exact_mut(dim).zip(drawn) {
            chunk.copy_from_slice(&t[..dim]);
        }
        // SAFETY: `count` is non-NULL and aligned (checked), writable by the caller's contract.
        unsafe { put(count, drawn.len()) }
    })
}

/// Records `count` tasks (`dim` doubles each) and their scores for epoch `epoch`.
///
/// # Safety
/// `tasks` NULL or valid for `count · dim` doubles, `scores` for `count` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_record(
    engine: *mut RmrlGtsEngine,
    epoch: u32,
    tasks: *const f64,
    scores: *const f64,
    count: usize,
) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine used by no one else during the call.
        let e = unsafe { engine_mut(engine) }?;
        let dim = e.space().dim();
        if count > RMRL_GTS_MAX_TASKS {
            checked(tasks)?;
            checked(scores)?;
            return Err(Error::LengthOverCapacity.into());
        }
        // SAFETY: `tasks` and `scores` are NULL or readable for `count · dim` and `count` doubles.
        let (coords, scores) = unsafe { (input(tasks, count * dim)?, input(scores, count)?) };
        let mut points = [[0.0; 2]; RMRL_GTS_MAX_TASKS];
        for (p, c) in points.iter_mut().zip(coords.chunks_exact(dim)) {
            p[..dim].copy_from_slice(c);
        }
        Ok(e.record(epoch, &points[..count], scores)?)
    })
}

/// Approach I's regions in force (`RMRL_GTS_ERR_NO_REGIONS` for strategies
/// without Approach I, and before epoch 0 is recorded).
///
/// # Safety
/// Pointers NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_regions(engine: *const RmrlGtsEngine, out: *mut RmrlGtsRegions) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine (this function's contract).
        let e = unsafe { engine_ref(engine) }?;
        checked_mut(out)?;
        let r = e.regions()?;
        let regions = RmrlGtsRegions { tau_mean: e.tau_mean()?, m1: r.m1, m2: r.m2, expansions: r.expansions };
        // SAFETY: `out` is non-NULL and aligned (checked), writable by the caller's contract.
        unsafe { put(out, regions) }
    })
}

/// Copies one value per bin into `out` (bin order iy·nx + ix).
///
/// # Safety
/// `engine` NULL or a live engine; `out` NULL or valid for `capacity` doubles; `count` NULL or valid.
unsafe fn per_bin(
    engine: *const RmrlGtsEngine,
    out: *mut f64,
    capacity: usize,
    count: *mut usize,
    fill: impl FnOnce(&dyn AnyEngine, &mut [f64]) -> Result<(), Error>,
) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine (this function's contract).
        let e = unsafe { engine_ref(engine) }?;
        checked_mut(count)?;
        let n = e.space().bin_count();
        // SAFETY: `out` is NULL or writable for `capacity` ≥ `min(capacity, n)` doubles.
        let out = unsafe { output(out, capacity.min(n)) }?;
        if capacity < n {
            return Err(Error::BufferTooSmall.into());
        }
        fill(e, out)?;
        // SAFETY: `count` is non-NULL and aligned (checked), writable by the caller's contract.
        unsafe { put(count, n) }
    })
}

/// Each bin's centre difficulty d(centre).
///
/// # Safety
/// See `per_bin`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_bin_difficulty(
    engine: *const RmrlGtsEngine,
    out: *mut f64,
    capacity: usize,
    count: *mut usize,
) -> RmrlGtsStatus {
    let fill = |e: &dyn AnyEngine, out: &mut [f64]| {
        for (b, o) in out.iter_mut().enumerate() {
            *o = e.space().bin_difficulty(b);
        }
        Ok(())
    };
    // SAFETY: this function's contract is `per_bin`'s.
    unsafe { per_bin(engine, out, capacity, count, fill) }
}

/// Each bin's f: the epoch-weighted score, spline-filled where unsampled.
///
/// # Safety
/// See `per_bin`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_f(engine: *const RmrlGtsEngine, out: *mut f64, capacity: usize, count: *mut usize) -> RmrlGtsStatus {
    let fill = |e: &dyn AnyEngine, out: &mut [f64]| {
        out.copy_from_slice(e.f());
        Ok(())
    };
    // SAFETY: this function's contract is `per_bin`'s.
    unsafe { per_bin(engine, out, capacity, count, fill) }
}

/// Each bin's f̄: min-max normalised f.
///
/// # Safety
/// See `per_bin`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_f_bar(engine: *const RmrlGtsEngine, out: *mut f64, capacity: usize, count: *mut usize) -> RmrlGtsStatus {
    let fill = |e: &dyn AnyEngine, out: &mut [f64]| e.f_bar(out).map(drop);
    // SAFETY: this function's contract is `per_bin`'s.
    unsafe { per_bin(engine, out, capacity, count, fill) }
}

/// Each bin's p restricted to `region` (an `RMRL_GTS_REGION_*` code):
/// p(b)·|b ∩ region|/|b|, renormalised, where |b ∩ region| is the length or
/// area of the part of bin b whose difficulty lies in the region. That is the
/// distribution over bins of a prioritised draw from the region (uniform over
/// its measure when it holds no p-mass; all 0 for a region of zero measure).
///
/// # Safety
/// See `per_bin`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_p(
    engine: *const RmrlGtsEngine,
    region: i32,
    out: *mut f64,
    capacity: usize,
    count: *mut usize,
) -> RmrlGtsStatus {
    let fill = |e: &dyn AnyEngine, out: &mut [f64]| {
        let region: Option<Region> = Region::from_code(region)?;
        e.probabilities(region, out).map(drop)
    };
    // SAFETY: this function's contract is `per_bin`'s.
    unsafe { per_bin(engine, out, capacity, count, fill) }
}

/// The length of the engine's snapshot now (at most `RMRL_GTS_MAX_SNAPSHOT_LEN`).
///
/// # Safety
/// Pointers NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_snapshot_len(engine: *const RmrlGtsEngine, len: *mut usize) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine (this function's contract).
        let e = unsafe { engine_ref(engine) }?;
        // SAFETY: `len` is NULL or writable (this function's contract); `put` checks NULL and alignment.
        unsafe { put(len, e.snapshot_len()) }
    })
}

/// Saves the engine into `buffer` (`capacity` bytes); writes the length to `len`.
///
/// # Safety
/// `buffer` NULL or valid for `capacity` bytes; others NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_save(engine: *const RmrlGtsEngine, buffer: *mut u8, capacity: usize, len: *mut usize) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine (this function's contract).
        let e = unsafe { engine_ref(engine) }?;
        checked_mut(len)?;
        // SAFETY: `buffer` is NULL or writable for `capacity` bytes.
        let written = e.save(unsafe { output(buffer, capacity) }?)?;
        // SAFETY: `len` is non-NULL and aligned (checked), writable by the caller's contract.
        unsafe { put(len, written) }
    })
}

/// Replaces the engine's whole state (configuration included) by a snapshot.
/// A refused snapshot leaves the engine unchanged.
///
/// # Safety
/// `buffer` NULL or valid for `len` bytes; `engine` NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_restore(engine: *mut RmrlGtsEngine, buffer: *const u8, len: usize) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine used by no one else during the call;
        // `buffer` NULL or readable for `len` bytes (this function's contract).
        let (e, bytes) = unsafe { (engine_mut(engine)?, input(buffer, len)?) };
        Ok(e.restore_in_place(bytes)?)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_codes_agree_with_the_core() {
        assert_eq!(SpaceKind::from_code(RMRL_GTS_SPACE_SYMMETRIC_2D), Ok(SpaceKind::Symmetric2D));
        assert_eq!(SpaceKind::from_code(RMRL_GTS_SPACE_SYMMETRIC_1D), Ok(SpaceKind::Symmetric1D));
        assert_eq!(SpaceKind::from_code(RMRL_GTS_SPACE_ONE_SIDED_1D), Ok(SpaceKind::OneSided1D));
        assert_eq!(Strategy::from_code(RMRL_GTS_STRATEGY_UNIFORM), Ok(Strategy::Uniform));
        assert_eq!(Strategy::from_code(RMRL_GTS_STRATEGY_APPROACH1), Ok(Strategy::Approach1));
        assert_eq!(Strategy::from_code(RMRL_GTS_STRATEGY_APPROACH2), Ok(Strategy::Approach2));
        assert_eq!(Strategy::from_code(RMRL_GTS_STRATEGY_RMRL_GTS), Ok(Strategy::RmrlGts));
        assert_eq!(WeightMode::from_code(RMRL_GTS_WEIGHT_PAPER), Ok(WeightMode::Paper));
        assert_eq!(WeightMode::from_code(RMRL_GTS_WEIGHT_WEIGHTED_MEAN), Ok(WeightMode::WeightedMean));
        assert_eq!(Region::from_code(RMRL_GTS_REGION_ALL), Ok(None));
        assert_eq!(Region::from_code(RMRL_GTS_REGION_EASY), Ok(Some(Region::Easy)));
        assert_eq!(Region::from_code(RMRL_GTS_REGION_MIDDLE), Ok(Some(Region::Middle)));
        assert_eq!(Region::from_code(RMRL_GTS_REGION_DIFFICULT), Ok(Some(Region::Difficult)));
        assert_eq!(RMRL_GTS_MAX_TASKS, rmrl_gts_core::MAX_TASKS);
        assert_eq!(RMRL_GTS_MAX_BINS_PER_AXIS, rmrl_gts_core::MAX_BINS_PER_AXIS);
        assert_eq!(RMRL_GTS_MAX_SNAPSHOT_LEN, rmrl_gts_core::MAX_SNAPSHOT_LEN);
    }

    /// The message `rmrl_gts_status_str` gives for `code`.
    fn message(code: i32) -> &'static str {
        // SAFETY: `rmrl_gts_status_str` returns a static NUL-terminated string for every code.
        unsafe { core::ffi::CStr::from_ptr(rmrl_gts_status_str(code)) }.to_str().unwrap()
    }

    #[test]
    fn every_status_has_its_own_code_and_message() {
        let statuses: Vec<RmrlGtsStatus> = ABI_STATUSES.into_iter().chain(Error::ALL.iter().map(|&e| e.into())).collect();
        let mut seen = std::collections::HashSet::new();
        for &status in &statuses {
            let code = status as i32;
            assert_eq!(RmrlGtsStatus::from_code(code), Some(status));
            let m = message(code);
            assert!(!m.is_empty() && m != "unknown status code", "code {code}");
            assert!(seen.insert(m), "code {code} repeats a message");
        }
        assert_eq!(statuses.iter().map(|&s| s as i32).collect::<std::collections::HashSet<_>>().len(), statuses.len());
        for &e in Error::ALL {
            assert_eq!(message(RmrlGtsStatus::from(e) as i32), e.message());
        }
        assert_eq!(message(-7), "unknown status code");
    }
}
