//! Snapshots: their length, save and restore (refused whole or applied whole).

use crate::boundary::*;
use crate::memory::{engine_mut, engine_ref};
use crate::*;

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
