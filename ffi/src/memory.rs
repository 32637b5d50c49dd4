//! Where an engine lives, and the invariants every entry point relies on.
//!
//! An engine's memory is a [`Slot`]: a [`Header`] naming its [`Tier`] (and
//! whether the library allocated it), then the core's engine of that tier's
//! capacities. Three tiers, smallest first; an engine is built in the first
//! whose capacities hold its config. Invariants, stated once here:
//!
//! 1. Every engine is built in place by copying its tier's placeholder into
//!    the memory and resetting it to its config; no entry point makes an
//!    engine-sized value on the stack.
//! 2. A bitwise copy of a placeholder is a valid engine, because an engine
//!    owns nothing (checked at compile time below).
//! 3. The header is written with the engine when it is built and never
//!    changed after, so [`tier_of`] reads the tier of any live engine and
//!    `rmrl_gts_free` releases only engines the library allocated (`heap`).
//! 4. Memory from `rmrl_gts_init` is the caller's: 8-aligned, at least
//!    `rmrl_gts_engine_size_for` bytes; the library never frees it.

use crate::boundary::*;
use crate::config::*;
use crate::engine::AnyEngine;
use crate::*;
use core::ffi::c_void;
use core::mem::{align_of, size_of};
use rmrl_gts_core::{Config, Engine, Engine1D, EngineOf, Error, MAX_TASKS, Point};

/// An engine. Opaque: made by `rmrl_gts_new` or `rmrl_gts_init`, in the
/// memory its configuration needs (`rmrl_gts_engine_size_for`).
pub struct RmrlGtsEngine {
    // Its memory is a `Slot` of its tier; the zero-length field makes pointers to it 8-aligned.
    _opaque: [u64; 0],
}

/// The start of every engine's memory.
#[repr(C)]
pub(crate) struct Header {
    /// A `Tier` code, set when the engine is built and never changed.
    tier: u32,
    /// Made by `rmrl_gts_new`: only then does `rmrl_gts_free` release it.
    heap: bool,
}

/// A header and the engine of its tier: what an engine's memory holds.
#[repr(C)]
pub(crate) struct Slot<E> {
    header: Header,
    engine: E,
}

/// The 2D tier: up to 40 × 40 bins (2D navigation at L = 2 with the paper's bin width), in 64 KB;
/// boxes of up to 1600 bins in 2 or 3 axes too.
pub(crate) type Engine2D = EngineOf<1600, MAX_TASKS>;

/// The engine sizes the ABI builds, smallest first: an engine is built in the
/// first whose capacities hold its config.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Tier {
    /// Any 1D config (`Engine1D`: 64 bins), about 9 KB.
    OneD = 1,
    /// Up to 1600 bins (`Engine2D`; 2D, or a 3D box), about 64 KB.
    TwoD = 2,
    /// Any config (`Engine`), about 160 KB.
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
pub(crate) static PLACEHOLDER_1D: Slot<Engine1D> = Slot { header: header(Tier::OneD), engine: Engine1D::PLACEHOLDER };
pub(crate) static PLACEHOLDER_2D: Slot<Engine2D> = Slot { header: header(Tier::TwoD), engine: Engine2D::PLACEHOLDER };
pub(crate) static PLACEHOLDER_ANY: Slot<Engine> = Slot { header: header(Tier::Any), engine: Engine::PLACEHOLDER };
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

pub(crate) const fn header(tier: Tier) -> Header {
    Header { tier: tier as u32, heap: false }
}

/// The tier named by the header of a live engine's memory.
///
/// # Safety
/// `p` must be non-NULL, aligned and point to a live engine.
pub(crate) unsafe fn tier_of(p: *const RmrlGtsEngine) -> Option<Tier> {
    // SAFETY: a live engine's memory starts with its header (the contract).
    Tier::of_code(unsafe { (*p.cast::<Header>()).tier })
}

/// Builds an engine of `config` (validated, fitting the slot's capacities) in `slot`.
///
/// # Safety
/// `slot` must be non-NULL, aligned and valid for a write of `Slot<EngineOf<B, T>>`.
pub(crate) unsafe fn build_in<const B: usize, const T: usize>(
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
pub(crate) unsafe fn build_tier(memory: *mut RmrlGtsEngine, tier: Tier, config: Config, heap: bool) -> Outcome {
    // SAFETY: the caller's contract covers the slot of `tier`, which each arm casts to.
    unsafe {
        match tier {
            Tier::OneD => build_in(memory.cast(), &PLACEHOLDER_1D, config, heap),
            Tier::TwoD => build_in(memory.cast(), &PLACEHOLDER_2D, config, heap),
            Tier::Any => build_in(memory.cast(), &PLACEHOLDER_ANY, config, heap),
        }
    }
}

/// Bytes of caller memory that `rmrl_gts_init` needs for any config (the
/// largest engine); `rmrl_gts_engine_size_for` gives what one config needs.
#[unsafe(no_mangle)]
pub extern "C" fn rmrl_gts_engine_size() -> usize {
    Tier::Any.size()
}

/// Bytes of caller memory that `rmrl_gts_init` needs for `config`: the
/// smallest engine whose capacities hold it (about 9 KB for any 1D config,
/// 64 KB up to 1600 bins, 2D navigation at L = 2 among them, 160 KB beyond).
///
/// # Safety
/// `config` NULL or valid for a read; `size` NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_engine_size_for(config: *const RmrlGtsConfig, size: *mut usize) -> RmrlGtsStatus {
    // SAFETY: `config` is NULL or readable, `size` NULL or writable (this function's contract).
    guard(|| unsafe { size_for(read_config(config)?, size) })
}

/// # Safety
/// `size` NULL or valid for a write.
unsafe fn size_for(config: Config, size: *mut usize) -> Outcome {
    let tier = Tier::of(&config)?;
    // SAFETY: `size` is NULL or writable (the contract); `put` checks NULL and alignment.
    unsafe { put(size, tier.size()) }
}

/// Alignment of the memory `rmrl_gts_init` needs.
#[unsafe(no_mangle)]
pub extern "C" fn rmrl_gts_engine_align() -> usize {
    align_of::<Slot<Engine>>()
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
    // SAFETY: the pointers are NULL or valid as `init_with` needs (this function's contract).
    guard(|| unsafe { init_with(memory, size, || read_config(config), out) })
}

/// `rmrl_gts_init` with the config `read` gives, read after the memory is checked.
///
/// # Safety
/// As `rmrl_gts_init`'s `memory`, `size` and `out`.
unsafe fn init_with(
    memory: *mut c_void,
    size: usize,
    read: impl FnOnce() -> Result<Config, RmrlGtsStatus>,
    out: *mut *mut RmrlGtsEngine,
) -> Outcome {
    let slot = checked_mut(memory.cast::<RmrlGtsEngine>())?;
    let config = read()?;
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
}

/// A fresh heap slot for an engine of `E`.
pub(crate) fn allocate<E>() -> *mut RmrlGtsEngine {
    Box::into_raw(Box::<Slot<E>>::new_uninit()).cast()
}

/// Releases the heap slot of an engine of `E`.
///
/// # Safety
/// `p` came from `allocate::<E>` and holds a built engine of `E`; it is released once.
pub(crate) unsafe fn release<E>(p: *mut RmrlGtsEngine) {
    // SAFETY: the contract: a `Box<Slot<E>>` turned into a raw pointer, live and built.
    drop(unsafe { Box::from_raw(p.cast::<Slot<E>>()) });
}

/// Builds an engine on the heap, of the size its config needs; release it with `rmrl_gts_free`.
///
/// # Safety
/// `config` NULL or valid; `out` NULL or valid for a write of one pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_new(config: *const RmrlGtsConfig, out: *mut *mut RmrlGtsEngine) -> RmrlGtsStatus {
    // SAFETY: `config` is NULL or readable, `out` NULL or writable (this function's contract).
    guard(|| unsafe { new_engine(read_config(config)?, out) })
}

/// # Safety
/// `out` NULL or valid for a write of one pointer.
unsafe fn new_engine(config: Config, out: *mut *mut RmrlGtsEngine) -> Outcome {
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
}

/// `rmrl_gts_engine_size_for` for a box configuration.
///
/// # Safety
/// `config` NULL or valid for a read; `size` NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_box_engine_size_for(config: *const RmrlGtsBoxConfig, size: *mut usize) -> RmrlGtsStatus {
    // SAFETY: `config` is NULL or readable, `size` NULL or writable (this function's contract).
    guard(|| unsafe { size_for(read_box_config(config)?, size) })
}

/// `rmrl_gts_init` for a box configuration: an engine in caller memory of at
/// least `rmrl_gts_box_engine_size_for(config)` bytes.
///
/// # Safety
/// As `rmrl_gts_init`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_box_init(
    memory: *mut c_void,
    size: usize,
    config: *const RmrlGtsBoxConfig,
    out: *mut *mut RmrlGtsEngine,
) -> RmrlGtsStatus {
    // SAFETY: the pointers are NULL or valid as `init_with` needs (this function's contract).
    guard(|| unsafe { init_with(memory, size, || read_box_config(config), out) })
}

/// `rmrl_gts_new` for a box configuration; release it with `rmrl_gts_free`.
///
/// # Safety
/// `config` NULL or valid; `out` NULL or valid for a write of one pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_box_new(config: *const RmrlGtsBoxConfig, out: *mut *mut RmrlGtsEngine) -> RmrlGtsStatus {
    // SAFETY: `config` is NULL or readable, `out` NULL or writable (this function's contract).
    guard(|| unsafe { new_engine(read_box_config(config)?, out) })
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

/// # Safety
/// `p` must be NULL or point to a live engine not used elsewhere during the call.
pub(crate) unsafe fn engine_mut<'a>(p: *mut RmrlGtsEngine) -> Result<&'a mut dyn AnyEngine, RmrlGtsStatus> {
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
pub(crate) unsafe fn engine_ref<'a>(p: *const RmrlGtsEngine) -> Result<&'a dyn AnyEngine, RmrlGtsStatus> {
    // SAFETY: as `engine_mut`; the reference is only read.
    unsafe { engine_mut(p.cast_mut()).map(|e| &*e) }
}
