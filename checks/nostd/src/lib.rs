//! Links the core into a `#![no_std]` staticlib with its own panic handler and
//! no global allocator. Built by `scripts/check-nostd.sh` with `-C panic=abort`:
//! if anything pulls in std the build fails with "duplicate lang item
//! panic_impl"; if anything allocates it fails with "no global memory
//! allocator found".
#![no_std]

use rmrl_gts_core::{Config, Engine};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// Runs one epoch of the paper's velocity curriculum in caller memory and
/// returns the first task, so that the whole sampling path is linked.
///
/// # Safety
/// `slot` must be valid for a write of an `Engine`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rmrl_gts_nostd_probe(slot: *mut Engine, score: f64) -> f64 {
    let Ok(engine) = Engine::new(Config::paper_velocity()) else { return f64::NAN };
    unsafe { slot.write(engine) };
    let engine = unsafe { &mut *slot };
    let mut tasks = [[0.0; 2]; 40];
    match engine.next_tasks(0) {
        Ok(t) => tasks.copy_from_slice(t),
        Err(_) => return f64::NAN,
    }
    let scores = [score; 40];
    if engine.record(0, &tasks, &scores).is_err() {
        return f64::NAN;
    }
    let mut buf = [0u8; 2048];
    let _ = engine.save(&mut buf);
    engine.next_tasks(1).map_or(f64::NAN, |t| t[0][0])
}
