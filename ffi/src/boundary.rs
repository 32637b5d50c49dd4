//! The boundary between C and Rust: the one panic guard every body runs
//! behind, and the checks every pointer passes (NULL, alignment) before it
//! becomes a reference or a slice.

use core::mem::align_of;
use core::slice;
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::*;

pub(crate) type Outcome = Result<(), RmrlGtsStatus>;

/// Runs `body` behind the panic guard and turns its outcome into a status.
pub(crate) fn guard(body: impl FnOnce() -> Outcome) -> RmrlGtsStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => RmrlGtsStatus::RMRL_GTS_OK,
        Ok(Err(status)) => status,
        Err(_) => RmrlGtsStatus::RMRL_GTS_ERR_INTERNAL,
    }
}

/// Checks a pointer for NULL and alignment.
pub(crate) fn checked<T>(p: *const T) -> Result<*const T, RmrlGtsStatus> {
    if p.is_null() {
        Err(RmrlGtsStatus::RMRL_GTS_ERR_NULL_POINTER)
    } else if !(p as usize).is_multiple_of(align_of::<T>()) {
        Err(RmrlGtsStatus::RMRL_GTS_ERR_MISALIGNED)
    } else {
        Ok(p)
    }
}

pub(crate) fn checked_mut<T>(p: *mut T) -> Result<*mut T, RmrlGtsStatus> {
    checked(p as *const T).map(|p| p as *mut T)
}

/// Writes `value` through a checked out-pointer.
///
/// # Safety
/// `out` must be NULL or valid for a write of `T`.
pub(crate) unsafe fn put<T>(out: *mut T, value: T) -> Outcome {
    let out = checked_mut(out)?;
    // SAFETY: non-NULL and aligned (checked); writable by the caller's contract.
    unsafe { out.write(value) };
    Ok(())
}

/// # Safety
/// `p` must be NULL or valid for reads of `len` values of `T`.
pub(crate) unsafe fn input<'a, T>(p: *const T, len: usize) -> Result<&'a [T], RmrlGtsStatus> {
    let p = checked(p)?;
    // SAFETY: non-NULL and aligned (checked); readable for `len` values by the caller's contract.
    Ok(unsafe { slice::from_raw_parts(p, len) })
}

/// # Safety
/// `p` must be NULL or valid for writes of `len` values of `T`.
pub(crate) unsafe fn output<'a, T>(p: *mut T, len: usize) -> Result<&'a mut [T], RmrlGtsStatus> {
    let p = checked_mut(p)?;
    // SAFETY: non-NULL and aligned (checked); writable for `len` values by the caller's contract.
    Ok(unsafe { slice::from_raw_parts_mut(p, len) })
}
