//! Property tests of the C ABI called as C would call it (SPEC §6): random call
//! sequences with NULLs, misaligned and short buffers, bad codes, NaNs and
//! wrong epochs. No call may reach the internal-error path, every refused call
//! must leave the snapshot bytes unchanged, and accepted calls must keep the
//! engine usable.

use proptest::prelude::*;
use rmrl_gts::RmrlGtsStatus::{self, *};
use rmrl_gts::*;
use std::ptr::{null, null_mut};

fn config(kind: i32) -> RmrlGtsConfig {
    let mut c = RmrlGtsConfig::default();
    assert_eq!(unsafe { rmrl_gts_config_default(&mut c) }, RMRL_GTS_OK);
    c.space_kind = kind;
    if kind != RMRL_GTS_SPACE_ONE_SIDED_1D {
        c.tau_min = -c.tau_max;
    }
    c.tasks_per_epoch = 12;
    c
}

fn snapshot(e: *const RmrlGtsEngine) -> Vec<u8> {
    let mut buf = vec![0u8; RMRL_GTS_MAX_SNAPSHOT_LEN];
    let mut len = 0;
    assert_eq!(unsafe { rmrl_gts_save(e, buf.as_mut_ptr(), buf.len(), &mut len) }, RMRL_GTS_OK);
    buf.truncate(len);
    buf
}

#[derive(Debug, Clone)]
enum Call {
    Next { epoch_offset: i8, capacity: usize, null_out: bool },
    Record { epoch_offset: i8, count: usize, poison: u8, null_scores: bool, misalign: bool },
    Query { which: u8, region: i32, capacity: usize },
    Restore { flip: Option<usize>, truncate: bool },
}

fn any_call() -> impl Strategy<Value = Call> {
    prop_oneof![
        (-2i8..3, 0usize..20, any::<bool>()).prop_map(|(epoch_offset, capacity, null_out)| Call::Next { epoch_offset, capacity, null_out }),
        (-2i8..3, 0usize..300, 0u8..9, any::<bool>(), any::<bool>()).prop_map(|(epoch_offset, count, poison, null_scores, misalign)| {
            Call::Record { epoch_offset, count, poison, null_scores, misalign }
        }),
        (0u8..5, -1i32..5, 0usize..5000).prop_map(|(which, region, capacity)| Call::Query { which, region, capacity }),
        (proptest::option::of(0usize..4000), any::<bool>()).prop_map(|(flip, truncate)| Call::Restore { flip, truncate }),
    ]
}

/// Performs one call; returns its status.
fn perform(e: *mut RmrlGtsEngine, dim: usize, call: &Call, last_tasks: &mut Vec<f64>) -> RmrlGtsStatus {
    let mut epoch = 0u32;
    unsafe { rmrl_gts_epoch(e, &mut epoch) };
    let shifted = |o: i8| epoch.wrapping_add_signed(i32::from(o));
    unsafe {
        match *call {
            Call::Next { epoch_offset, capacity, null_out } => {
                let mut out = vec![0.0; capacity * dim];
                let mut count = 0usize;
                let ptr = if null_out { null_mut() } else { out.as_mut_ptr() };
                let status = rmrl_gts_next_tasks(e, shifted(epoch_offset), ptr, capacity, &mut count);
                if status == RMRL_GTS_OK {
                    out.truncate(count * dim);
                    *last_tasks = out;
                }
                status
            }
            Call::Record { epoch_offset, count, poison, null_scores, misalign } => {
                let n = if count > 280 { count } else { last_tasks.len() / dim };
                let mut tasks: Vec<f64> =
                    (0..n * dim + 1).map(|i| last_tasks.get(i % last_tasks.len().max(1)).copied().unwrap_or(0.0)).collect();
                let mut scores = vec![-1.5f64; n + 1];
                match poison {
                    1 if n > 0 => scores[n / 2] = f64::NAN,
                    2 if n > 0 => tasks[0] = 99.0,
                    3 if n > 0 => tasks[0] = f64::NEG_INFINITY,
                    // The envelope's edge is accepted, beyond it refused: the state stays finite.
                    4 if n > 0 => scores.iter_mut().for_each(|s| *s = 1e100),
                    5 if n > 0 => scores[0] = -1.0000001e100,
                    6 if n > 0 => scores[0] = f64::MAX,
                    _ => {}
                }
                let tasks_ptr = if misalign { (tasks.as_ptr() as *const u8).add(1) as *const f64 } else { tasks.as_ptr() };
                let scores_ptr = if null_scores { null() } else { scores.as_ptr() };
                rmrl_gts_record(e, shifted(epoch_offset), tasks_ptr, scores_ptr, n)
            }
            Call::Query { which, region, capacity } => {
                let mut out = vec![0.0; capacity];
                let mut count = 0usize;
                match which {
                    0 => rmrl_gts_f(e, out.as_mut_ptr(), capacity, &mut count),
                    1 => rmrl_gts_f_bar(e, out.as_mut_ptr(), capacity, &mut count),
                    2 => rmrl_gts_p(e, region, out.as_mut_ptr(), capacity, &mut count),
                    3 => rmrl_gts_bin_difficulty(e, out.as_mut_ptr(), capacity, null_mut()),
                    _ => {
                        let mut r = RmrlGtsRegions::default();
                        rmrl_gts_regions(e, &mut r)
                    }
                }
            }
            Call::Restore { flip, truncate } => {
                let mut bytes = snapshot(e);
                if let Some(at) = flip {
                    let at = at % bytes.len();
                    bytes[at] ^= 0x10;
                }
                let len = if truncate { bytes.len() - 3 } else { bytes.len() };
                rmrl_gts_restore(e, bytes.as_ptr(), len)
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_call_sequences_never_break_the_contract(
        kind in 0i32..3,
        calls in prop::collection::vec(any_call(), 1..60),
    ) {
        let c = config(kind);
        let mut e = null_mut();
        prop_assert_eq!(unsafe { rmrl_gts_new(&c, &mut e) }, RMRL_GTS_OK);
        let dim = if kind == RMRL_GTS_SPACE_SYMMETRIC_2D { 2 } else { 1 };
        let mut last_tasks = Vec::new();
        for call in &calls {
            let before = snapshot(e);
            let status = perform(e, dim, call, &mut last_tasks);
            prop_assert_ne!(status, RMRL_GTS_ERR_INTERNAL, "{:?}", call);
            let changes_allowed = status == RMRL_GTS_OK && matches!(call, Call::Next { .. } | Call::Record { .. });
            if !changes_allowed {
                prop_assert_eq!(snapshot(e), before, "{:?} returned {:?} and changed the state", call, status);
            }
            // Every state a call sequence reaches is finite, and saves and restores.
            let (mut f, mut n) = (vec![0.0; 4096], 0usize);
            prop_assert_eq!(unsafe { rmrl_gts_f_bar(e, f.as_mut_ptr(), f.len(), &mut n) }, RMRL_GTS_OK);
            prop_assert!(f[..n].iter().all(|x| x.is_finite()), "{:?} left a non-finite f-bar", call);
            let bytes = snapshot(e);
            let mut copy = null_mut();
            prop_assert_eq!(unsafe { rmrl_gts_new(&c, &mut copy) }, RMRL_GTS_OK);
            prop_assert_eq!(unsafe { rmrl_gts_restore(copy, bytes.as_ptr(), bytes.len()) }, RMRL_GTS_OK, "{:?}", call);
            unsafe { rmrl_gts_free(copy) };
        }
        unsafe { rmrl_gts_free(e) };
    }

    #[test]
    fn arbitrary_config_fields_are_errors_not_crashes(
        kind in -3i32..6, strategy in -3i32..6, mode in -3i32..4,
        tasks in 0u32..400, n_epoch in 0u32..3, n_interval in 0u32..3,
        lo in prop::num::f64::ANY, hi in prop::num::f64::ANY, width in prop::num::f64::ANY, delta in prop::num::f64::ANY,
    ) {
        let c = RmrlGtsConfig {
            space_kind: kind, strategy, weight_mode: mode, tasks_per_epoch: tasks, n_epoch, n_interval,
            tau_min: lo, tau_max: hi, bin_width: width, delta, seed: 1,
        };
        let mut e = null_mut();
        let status = unsafe { rmrl_gts_new(&c, &mut e) };
        prop_assert_ne!(status, RMRL_GTS_ERR_INTERNAL);
        if status == RMRL_GTS_OK {
            let mut out = vec![0.0; 2 * 400];
            let mut n = 0;
            prop_assert_eq!(unsafe { rmrl_gts_next_tasks(e, 0, out.as_mut_ptr(), 400, &mut n) }, RMRL_GTS_OK);
            unsafe { rmrl_gts_free(e) };
        } else {
            prop_assert!(e.is_null(), "a refused new must not write the handle");
        }
    }
}

#[test]
fn init_in_caller_memory_checks_size_alignment_and_nulls() {
    let c = config(RMRL_GTS_SPACE_SYMMETRIC_2D);
    let size = rmrl_gts_engine_size();
    let align = rmrl_gts_engine_align();
    assert!(align.is_power_of_two() && align >= 8);
    let mut memory = vec![0u64; size / 8 + 2];
    let base = memory.as_mut_ptr() as *mut std::ffi::c_void;
    let mut e = null_mut();
    unsafe {
        assert_eq!(rmrl_gts_init(null_mut(), size, &c, &mut e), RMRL_GTS_ERR_NULL_POINTER);
        assert_eq!(rmrl_gts_init(base, size, null(), &mut e), RMRL_GTS_ERR_NULL_POINTER);
        assert_eq!(rmrl_gts_init(base, size, &c, null_mut()), RMRL_GTS_ERR_NULL_POINTER);
        assert_eq!(rmrl_gts_init(base, size - 1, &c, &mut e), RMRL_GTS_ERR_BUFFER_TOO_SMALL);
        let odd = (base as *mut u8).add(4) as *mut std::ffi::c_void;
        assert_eq!(rmrl_gts_init(odd, size, &c, &mut e), RMRL_GTS_ERR_MISALIGNED);
        let bad = RmrlGtsConfig { delta: 2.0, ..c };
        assert_eq!(rmrl_gts_init(base, size, &bad, &mut e), RMRL_GTS_ERR_INVALID_DELTA);
        assert!(e.is_null());
        assert_eq!(rmrl_gts_init(base, size, &c, &mut e), RMRL_GTS_OK);
        assert_eq!(e as *mut std::ffi::c_void, base);
        let mut tasks = [0.0; 24];
        let mut n = 0;
        assert_eq!(rmrl_gts_next_tasks(e, 0, tasks.as_mut_ptr(), 12, &mut n), RMRL_GTS_OK);
        assert_eq!(n, 12);
        // Freeing an engine in caller memory is ignored, not a crash.
        rmrl_gts_free(e);
        rmrl_gts_free(null_mut());
        let mut epoch = 7;
        assert_eq!(rmrl_gts_epoch(e, &mut epoch), RMRL_GTS_OK);
        assert_eq!(epoch, 0);
    }
}

#[test]
fn every_entry_point_refuses_null_pointers() {
    let c = config(RMRL_GTS_SPACE_ONE_SIDED_1D);
    let mut e = null_mut();
    unsafe {
        assert_eq!(rmrl_gts_new(&c, &mut e), RMRL_GTS_OK);
        let (mut d, mut x, mut y, mut n, mut epoch) = (0usize, 0usize, 0usize, 0usize, 0u32);
        let mut buf = [0.0; 64];
        let mut cfg = c;
        let mut r = RmrlGtsRegions::default();
        let nul = RMRL_GTS_ERR_NULL_POINTER;
        assert_eq!(rmrl_gts_config_default(null_mut()), nul);
        assert_eq!(rmrl_gts_new(null(), &mut e), nul);
        assert_eq!(rmrl_gts_get_config(null(), &mut cfg), nul);
        assert_eq!(rmrl_gts_get_config(e, null_mut()), nul);
        assert_eq!(rmrl_gts_shape(null(), &mut d, &mut x, &mut y), nul);
        assert_eq!(rmrl_gts_shape(e, &mut d, null_mut(), &mut y), nul);
        assert_eq!(rmrl_gts_epoch(null(), &mut epoch), nul);
        assert_eq!(rmrl_gts_next_tasks(null_mut(), 0, buf.as_mut_ptr(), 64, &mut n), nul);
        assert_eq!(rmrl_gts_next_tasks(e, 0, buf.as_mut_ptr(), 64, null_mut()), nul);
        assert_eq!(rmrl_gts_record(null_mut(), 0, buf.as_ptr(), buf.as_ptr(), 1), nul);
        assert_eq!(rmrl_gts_record(e, 0, null(), buf.as_ptr(), 1), nul);
        assert_eq!(rmrl_gts_regions(null(), &mut r), nul);
        assert_eq!(rmrl_gts_f(null(), buf.as_mut_ptr(), 64, &mut n), nul);
        assert_eq!(rmrl_gts_f_bar(e, null_mut(), 64, &mut n), nul);
        assert_eq!(rmrl_gts_p(e, 0, buf.as_mut_ptr(), 64, null_mut()), nul);
        assert_eq!(rmrl_gts_bin_difficulty(null(), buf.as_mut_ptr(), 64, &mut n), nul);
        assert_eq!(rmrl_gts_snapshot_len(null(), &mut n), nul);
        assert_eq!(rmrl_gts_save(e, null_mut(), 64, &mut n), nul);
        assert_eq!(rmrl_gts_restore(e, null(), 64), nul);
        assert_eq!(rmrl_gts_restore(null_mut(), buf.as_ptr() as *const u8, 64), nul);
        // Short buffers report their own error.
        assert_eq!(rmrl_gts_f(e, buf.as_mut_ptr(), 29, &mut n), RMRL_GTS_ERR_BUFFER_TOO_SMALL);
        assert_eq!(rmrl_gts_next_tasks(e, 0, buf.as_mut_ptr(), 11, &mut n), RMRL_GTS_ERR_BUFFER_TOO_SMALL);
        assert_eq!(rmrl_gts_p(e, 9, buf.as_mut_ptr(), 64, &mut n), RMRL_GTS_ERR_INVALID_REGION);
        rmrl_gts_free(e);
    }
}

/// The bytes `rmrl_gts_engine_size_for` asks for `c`.
fn size_for(c: &RmrlGtsConfig) -> usize {
    let mut size = 0;
    assert_eq!(unsafe { rmrl_gts_engine_size_for(c, &mut size) }, RMRL_GTS_OK);
    size
}

/// Runs `epochs` epochs on `e` with a score that falls with |x|.
fn drive(e: *mut RmrlGtsEngine, epochs: u32, n: usize, dim: usize) {
    let mut tasks = vec![0.0; n * dim];
    let mut count = 0;
    for epoch in 0..epochs {
        unsafe {
            assert_eq!(rmrl_gts_next_tasks(e, epoch, tasks.as_mut_ptr(), n, &mut count), RMRL_GTS_OK);
            let scores: Vec<f64> = tasks.chunks(dim).map(|t| -10.0 * t[0].abs()).collect();
            assert_eq!(rmrl_gts_record(e, epoch, tasks.as_ptr(), scores.as_ptr(), count), RMRL_GTS_OK);
        }
    }
}

#[test]
fn each_config_gets_the_memory_it_needs_and_an_engine_holds_what_fits_it() {
    let velocity = config(RMRL_GTS_SPACE_ONE_SIDED_1D);
    let navigation_l2 = RmrlGtsConfig { tau_min: -2.0, tau_max: 2.0, tasks_per_epoch: 20, ..config(RMRL_GTS_SPACE_SYMMETRIC_2D) };
    let large = config(RMRL_GTS_SPACE_SYMMETRIC_2D);
    let sizes = [size_for(&velocity), size_for(&navigation_l2), size_for(&large)];
    println!("engine sizes: 1D {} B, 2D L = 2 (40 x 40 bins) {} B, 2D 60 x 60 bins {} B", sizes[0], sizes[1], sizes[2]);
    // 1D took 8 KB until tasks had three coordinates (box spaces): 6 KB of it are 256 tasks.
    assert!(sizes[0] <= 9 * 1024 && sizes[1] <= 64 * 1024 && sizes[2] == rmrl_gts_engine_size());
    assert!(sizes[0] < sizes[1] && sizes[1] < sizes[2]);
    unsafe {
        let mut size = 0;
        assert_eq!(rmrl_gts_engine_size_for(null(), &mut size), RMRL_GTS_ERR_NULL_POINTER);
        assert_eq!(rmrl_gts_engine_size_for(&velocity, null_mut()), RMRL_GTS_ERR_NULL_POINTER);
        assert_eq!(rmrl_gts_engine_size_for(&RmrlGtsConfig { delta: 2.0, ..velocity }, &mut size), RMRL_GTS_ERR_INVALID_DELTA);
    }
    // Each config in exactly its memory; one byte less is refused. The engines draw
    // what heap engines of the same configs draw, bit for bit.
    for (c, dim) in [(velocity, 1), (navigation_l2, 2), (large, 2)] {
        let size = size_for(&c);
        let mut memory = vec![0u64; size.div_ceil(8)];
        let base = memory.as_mut_ptr() as *mut std::ffi::c_void;
        let (mut e, mut heap) = (null_mut(), null_mut());
        unsafe {
            assert_eq!(rmrl_gts_init(base, size - 1, &c, &mut e), RMRL_GTS_ERR_BUFFER_TOO_SMALL);
            assert_eq!(rmrl_gts_init(base, size, &c, &mut e), RMRL_GTS_OK);
            assert_eq!(rmrl_gts_new(&c, &mut heap), RMRL_GTS_OK);
        }
        let n = c.tasks_per_epoch as usize;
        drive(e, 6, n, dim);
        drive(heap, 6, n, dim);
        assert_eq!(snapshot(e), snapshot(heap));
        unsafe { rmrl_gts_free(heap) };
    }
    // A 1D engine cannot hold a 60 x 60 snapshot: refused, unchanged.
    let (mut small, mut big) = (null_mut(), null_mut());
    unsafe {
        assert_eq!(rmrl_gts_new(&velocity, &mut small), RMRL_GTS_OK);
        assert_eq!(rmrl_gts_new(&large, &mut big), RMRL_GTS_OK);
    }
    drive(small, 3, 12, 1);
    drive(big, 3, 12, 2);
    let (before, foreign) = (snapshot(small), snapshot(big));
    unsafe {
        assert_eq!(rmrl_gts_restore(small, foreign.as_ptr(), foreign.len()), RMRL_GTS_ERR_TOO_MANY_BINS);
        assert_eq!(snapshot(small), before);
        // The large engine holds the small one's snapshot.
        assert_eq!(rmrl_gts_restore(big, before.as_ptr(), before.len()), RMRL_GTS_OK);
        assert_eq!(snapshot(big), before);
        rmrl_gts_free(small);
        rmrl_gts_free(big);
    }
}
