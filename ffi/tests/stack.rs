//! Every entry point fits a small stack: a whole engine life (both ways of
//! making one, every query, save and restore) on a thread whose entire stack
//! is 32 KiB, for 1D and 2D spaces and every strategy. The largest engine is
//! 150 KB (184 KB once): built or restored as a value on the stack, it overflowed a 512 KiB thread.
//! Run in the test profile and, by scripts/test-all.sh, in the dev profile.

use rmrl_gts::RmrlGtsStatus::{self, *};
use rmrl_gts::*;
use std::ptr::null_mut;

const STACK: usize = 32 * 1024;

fn ok(status: RmrlGtsStatus, what: &str) {
    assert_eq!(status, RMRL_GTS_OK, "{what}");
}

/// One engine life through the ABI, `epochs` epochs long.
/// `tau_max` 3 makes a 2D box of 60 × 60 bins (the largest engine), 2 one of 40 × 40 (the 2D one).
fn life(kind: i32, strategy: i32, in_caller_memory: bool, epochs: u32, tau_max: f64) {
    let mut c = RmrlGtsConfig::default();
    unsafe {
        ok(rmrl_gts_config_default(&mut c), "config");
        (c.space_kind, c.strategy, c.n_epoch, c.tau_max) = (kind, strategy, 8, tau_max);
        if kind != RMRL_GTS_SPACE_ONE_SIDED_1D {
            c.tau_min = -c.tau_max;
        }
        let mut memory: Vec<u64> = Vec::new(); // u64: aligned for the engine (checked below)
        let mut e = null_mut();
        if in_caller_memory {
            assert!(rmrl_gts_engine_align() <= 8);
            let mut size = 0;
            ok(rmrl_gts_engine_size_for(&c, &mut size), "engine_size_for");
            memory.resize(size.div_ceil(8), 0);
            ok(rmrl_gts_init(memory.as_mut_ptr().cast(), memory.len() * 8, &c, &mut e), "init");
        } else {
            ok(rmrl_gts_new(&c, &mut e), "new");
        }
        let (mut dim, mut nx, mut ny) = (0, 0, 0);
        ok(rmrl_gts_shape(e, &mut dim, &mut nx, &mut ny), "shape");
        let mut tasks = vec![0.0; 256 * 2];
        let mut per_bin = vec![0.0; 64 * 64];
        let mut snapshot = vec![0u8; RMRL_GTS_MAX_SNAPSHOT_LEN];
        for epoch in 0..epochs {
            let mut count = 0;
            ok(rmrl_gts_next_tasks(e, epoch, tasks.as_mut_ptr(), 256, &mut count), "next_tasks");
            let scores: Vec<f64> = (0..count).map(|i| -(tasks[i * dim].abs() * 10.0)).collect();
            ok(rmrl_gts_record(e, epoch, tasks.as_ptr(), scores.as_ptr(), count), "record");
            let mut n = 0;
            ok(rmrl_gts_f(e, per_bin.as_mut_ptr(), per_bin.len(), &mut n), "f");
            ok(rmrl_gts_f_bar(e, per_bin.as_mut_ptr(), per_bin.len(), &mut n), "f_bar");
            ok(rmrl_gts_p(e, RMRL_GTS_REGION_MIDDLE, per_bin.as_mut_ptr(), per_bin.len(), &mut n), "p");
            ok(rmrl_gts_bin_difficulty(e, per_bin.as_mut_ptr(), per_bin.len(), &mut n), "bin_difficulty");
            let mut regions = RmrlGtsRegions::default();
            let _ = rmrl_gts_regions(e, &mut regions); // NO_REGIONS for some strategies
            let mut len = 0;
            ok(rmrl_gts_snapshot_len(e, &mut len), "snapshot_len");
            ok(rmrl_gts_save(e, snapshot.as_mut_ptr(), snapshot.len(), &mut len), "save");
            ok(rmrl_gts_restore(e, snapshot.as_ptr(), len), "restore");
            snapshot[len / 2] ^= 1;
            assert_eq!(rmrl_gts_restore(e, snapshot.as_ptr(), len), RMRL_GTS_ERR_BAD_SNAPSHOT);
            let mut got = c;
            ok(rmrl_gts_get_config(e, &mut got), "get_config");
        }
        rmrl_gts_free(e);
    }
}

#[test]
fn a_whole_engine_life_fits_a_32_kib_thread() {
    let spaces = [
        (RMRL_GTS_SPACE_ONE_SIDED_1D, 3.0),
        (RMRL_GTS_SPACE_SYMMETRIC_1D, 3.0),
        (RMRL_GTS_SPACE_SYMMETRIC_2D, 2.0),
        (RMRL_GTS_SPACE_SYMMETRIC_2D, 3.0),
    ];
    for (kind, tau_max) in spaces {
        for strategy in 0..4 {
            for in_caller_memory in [false, true] {
                let thread =
                    std::thread::Builder::new().stack_size(STACK).spawn(move || life(kind, strategy, in_caller_memory, 6, tau_max));
                thread
                    .unwrap()
                    .join()
                    .unwrap_or_else(|_| panic!("kind {kind}, box {tau_max}, strategy {strategy}, caller memory {in_caller_memory}"));
            }
        }
    }
}
