//! Per-bin queries: each bin's difficulty, f, f̄ and p.

use crate::boundary::*;
use crate::engine::AnyEngine;
use crate::memory::engine_ref;
use crate::*;
use rmrl_gts_core::{Error, Region};

/// Copies one value per bin into `out` (bin order iy·nx + ix).
///
/// # Safety
/// `engine` NULL or a live engine; `out` NULL or valid for `capacity` doubles; `count` NULL or valid.
pub(crate) unsafe fn per_bin(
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
