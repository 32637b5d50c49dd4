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
//! smallest whose capacities hold the config.
//!
//! The modules, one concept each: `status` (the status enum, its messages, the
//! mapping from the core's errors), `config` (the C types and codes of the
//! configuration), `boundary` (the panic guard and pointer checks), `memory`
//! (tiers, placeholders, size, init, new and free, with their invariants),
//! `engine` (the calls on an engine of any tier), and the entry points by
//! concept: `sampling` (the curriculum's calls), `scores` (per-bin queries)
//! and `snapshot`. The three entry points that need no engine are here.

#![deny(missing_docs)]
#![warn(clippy::undocumented_unsafe_blocks)]

// cbindgen lists this file's entry points first, then each module's, modules
// by name: `memory`, `sampling`, `scores`, `snapshot` sort in the header's order.
mod boundary;
mod config;
mod engine;
mod memory;
mod sampling;
mod scores;
mod snapshot;
mod status;

pub use config::*;
pub use memory::{
    RmrlGtsEngine, rmrl_gts_box_engine_size_for, rmrl_gts_box_init, rmrl_gts_box_new, rmrl_gts_engine_align, rmrl_gts_engine_size,
    rmrl_gts_engine_size_for, rmrl_gts_free, rmrl_gts_init, rmrl_gts_new,
};
pub use sampling::*;
pub use scores::*;
pub use snapshot::*;
pub use status::*;

use boundary::{guard, put};
use core::ffi::c_char;
use rmrl_gts_core::Config;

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

/// Fills `out` with the paper's velocity setting as a box: one axis [0, 3],
/// easy point 0, scale 1, dτ_bin 0.1, the natural spline, and the other
/// fields as `rmrl_gts_config_default`'s.
///
/// # Safety
/// `out` must be NULL or valid for a write of `RmrlGtsBoxConfig`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_box_config_default(out: *mut RmrlGtsBoxConfig) -> RmrlGtsStatus {
    let boxed = Config::box_space(Config::paper_velocity().as_box());
    // SAFETY: `out` is NULL or writable (this function's contract); `put` checks NULL and alignment.
    guard(|| unsafe { put(out, box_config_to_c(&boxed)) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::status::ABI_STATUSES;
    use rmrl_gts_core::{Error, Interpolation, Region, SpaceKind, Strategy, WeightMode};

    #[test]
    fn integer_codes_agree_with_the_core() {
        assert_eq!(SpaceKind::from_code(RMRL_GTS_SPACE_SYMMETRIC_2D), Ok(SpaceKind::Symmetric2D));
        assert_eq!(SpaceKind::from_code(RMRL_GTS_SPACE_SYMMETRIC_1D), Ok(SpaceKind::Symmetric1D));
        assert_eq!(SpaceKind::from_code(RMRL_GTS_SPACE_ONE_SIDED_1D), Ok(SpaceKind::OneSided1D));
        assert_eq!(SpaceKind::from_code(RMRL_GTS_SPACE_BOX), Ok(SpaceKind::Box));
        assert_eq!(Interpolation::from_code(RMRL_GTS_INTERPOLATION_NATURAL_SPLINE), Ok(Interpolation::NaturalSpline));
        assert_eq!(Interpolation::from_code(RMRL_GTS_INTERPOLATION_PCHIP), Ok(Interpolation::Pchip));
        assert_eq!(Interpolation::from_code(RMRL_GTS_INTERPOLATION_LINEAR), Ok(Interpolation::Linear));
        assert_eq!(RMRL_GTS_MAX_DIM, rmrl_gts_core::MAX_DIM);
        assert_eq!(RMRL_GTS_MAX_BINS, rmrl_gts_core::MAX_BINS);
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
        assert_eq!(RMRL_GTS_MAX_BOX_SNAPSHOT_LEN, rmrl_gts_core::MAX_SNAPSHOT_LEN);
        assert_eq!(RMRL_GTS_MAX_SNAPSHOT_LEN, rmrl_gts_core::MAX_PAPER_SNAPSHOT_LEN);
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
