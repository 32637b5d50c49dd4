//! The curriculum's calls: shape, epoch, next tasks, record, regions.

use crate::boundary::*;
use crate::config::*;
use crate::memory::{engine_mut, engine_ref};
use crate::*;
use rmrl_gts_core::Error;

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

/// Coordinates per task (1 to 3) and bins along x and y (ny = 1 in 1D). A
/// 3D box has bins along z too: `rmrl_gts_bins_per_axis` gives all three.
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
        let mut points = [[0.0; RMRL_GTS_MAX_DIM]; RMRL_GTS_MAX_TASKS];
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

/// The engine's configuration as a box (`rmrl_gts_box_new`'s input): every
/// engine has one, and it alone holds the interpolation. For the paper's
/// spaces it is their box (one-sided 1D: easy point τmin, scale 1; symmetric:
/// easy point 0), which builds the same engine, except for one-sided 1D with
/// τmin > 0 (a box with c = τmin is the same curriculum in exact arithmetic,
/// not to the bit; SPEC §9).
///
/// # Safety
/// Pointers NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_get_box_config(engine: *const RmrlGtsEngine, out: *mut RmrlGtsBoxConfig) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine (this function's contract).
        let e = unsafe { engine_ref(engine) }?;
        // SAFETY: `out` is NULL or writable (this function's contract); `put` checks NULL and alignment.
        unsafe { put(out, box_config_to_c(e.config())) }
    })
}

/// Coordinates per task (1 to 3) and bins along each of the
/// `RMRL_GTS_MAX_DIM` axes (1 past the dimension); the engine has their product.
///
/// # Safety
/// `dim` NULL or valid for a write; `bins` NULL or valid for writes of
/// `RMRL_GTS_MAX_DIM` values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_bins_per_axis(engine: *const RmrlGtsEngine, dim: *mut usize, bins: *mut usize) -> RmrlGtsStatus {
    guard(|| {
        // SAFETY: `engine` is NULL or a live engine (this function's contract).
        let space = unsafe { engine_ref(engine) }?.space();
        checked_mut(dim)?;
        // SAFETY: `bins` is NULL or writable for RMRL_GTS_MAX_DIM values (this function's contract).
        let bins = unsafe { output(bins, RMRL_GTS_MAX_DIM) }?;
        bins.copy_from_slice(&space.bins_per_axis());
        // SAFETY: `dim` is non-NULL and aligned (checked), writable by the caller's contract.
        unsafe { put(dim, space.dim()) }
    })
}
