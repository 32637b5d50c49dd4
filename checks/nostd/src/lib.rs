//! Links the core into a `#![no_std]` staticlib with its own panic handler and
//! no global allocator. Built by `scripts/check-nostd.sh` with `-C panic=abort`:
//! if anything pulls in std the build fails with "duplicate lang item
//! panic_impl"; if anything allocates it fails with "no global memory
//! allocator found".
#![no_std]

use core::cell::UnsafeCell;
use core::mem::MaybeUninit;
use rmrl_gts_core::{Config, EngineOf};

/// The paper's 1D setting sized to itself: 30 bins, 40 tasks.
type Paper1D = EngineOf<30, 40>;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// The engine as firmware keeps it: a static, so its state is the `.bss` the
/// size report counts. One caller at a time (the probe's contract).
struct Slot(UnsafeCell<MaybeUninit<Paper1D>>);
// SAFETY: the probe is called from one thread at a time (its contract).
unsafe impl Sync for Slot {}
static ENGINE: Slot = Slot(UnsafeCell::new(MaybeUninit::uninit()));

/// Runs two epochs of the paper's velocity curriculum in a static engine,
/// saves it, and returns a task of the second epoch, so that the whole
/// sampling, recording and snapshot path is linked.
///
/// # Safety
/// Not reentrant: one caller at a time.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_nostd_probe(score: f64) -> f64 {
    // SAFETY: one caller at a time (the contract), so this is the only reference.
    let slot = unsafe { &mut *ENGINE.0.get() };
    // Built in place from the placeholder: no engine-sized value on the stack.
    let engine = slot.write(Paper1D::PLACEHOLDER);
    if engine.reset(Config::paper_velocity()).is_err() {
        return f64::NAN;
    }
    let mut tasks = [[0.0; 3]; 40];
    match engine.next_tasks(0) {
        Ok(t) => tasks.copy_from_slice(t),
        Err(_) => return f64::NAN,
    }
    let scores = [score; 40];
    if engine.record(0, &tasks, &scores).is_err() {
        return f64::NAN;
    }
    let mut buf = [0u8; Paper1D::MAX_SNAPSHOT_LEN];
    let _ = engine.save(&mut buf);
    engine.next_tasks(1).map_or(f64::NAN, |t| t[0][0])
}
