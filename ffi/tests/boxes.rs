//! The box configuration through the C ABI (SPEC §9): `RmrlGtsBoxConfig`, its
//! entry points, 3-coordinate tasks, the interpolation code, refusals with
//! their statuses and no change, and a paper space as a box giving the paper
//! engine's draws and snapshot bytes.

use rmrl_gts::RmrlGtsStatus::{self, *};
use rmrl_gts::*;
use std::ptr::{null, null_mut};

fn ok(status: RmrlGtsStatus) {
    assert_eq!(status, RMRL_GTS_OK, "{:?}", unsafe { std::ffi::CStr::from_ptr(rmrl_gts_status_str(status as i32)) });
}

/// A 3D box off its easy point: [−1, 2] × [0, 1] × [0, 4], c = (0, 0.5, 1), s = (1, 0.5, 2).
fn box_3d() -> RmrlGtsBoxConfig {
    let mut c = RmrlGtsBoxConfig::default();
    ok(unsafe { rmrl_gts_box_config_default(&mut c) });
    RmrlGtsBoxConfig {
        dim: 3,
        low: [-1.0, 0.0, 0.0],
        high: [2.0, 1.0, 4.0],
        easy: [0.0, 0.5, 1.0],
        scale: [1.0, 0.5, 2.0],
        bin_width: [0.5, 0.25, 1.0],
        tasks_per_epoch: 24,
        interpolation: RMRL_GTS_INTERPOLATION_PCHIP,
        ..c
    }
}

fn snapshot(e: *const RmrlGtsEngine) -> Vec<u8> {
    let mut buf = vec![0u8; RMRL_GTS_MAX_BOX_SNAPSHOT_LEN];
    let mut len = 0;
    ok(unsafe { rmrl_gts_save(e, buf.as_mut_ptr(), buf.len(), &mut len) });
    buf.truncate(len);
    buf
}

/// Runs `epochs` epochs with a score of the first coordinate; returns every task drawn.
fn drive(e: *mut RmrlGtsEngine, epochs: u32, n: usize, dim: usize) -> Vec<f64> {
    let mut all = Vec::new();
    let mut tasks = vec![0.0; n * dim];
    let mut count = 0;
    for epoch in 0..epochs {
        unsafe {
            ok(rmrl_gts_next_tasks(e, epoch, tasks.as_mut_ptr(), n, &mut count));
            let scores: Vec<f64> = tasks.chunks(dim).map(|t| -10.0 * t[0].abs() + t[dim - 1]).collect();
            ok(rmrl_gts_record(e, epoch, tasks.as_ptr(), scores.as_ptr(), count));
        }
        all.extend_from_slice(&tasks[..count * dim]);
    }
    all
}

#[test]
fn the_default_box_config_is_the_papers_velocity_setting() {
    let mut c = RmrlGtsBoxConfig::default();
    ok(unsafe { rmrl_gts_box_config_default(&mut c) });
    assert_eq!(
        (c.dim, c.low, c.high, c.easy, c.scale, c.bin_width),
        (1, [0.0; 3], [3.0, 0.0, 0.0], [0.0; 3], [1.0, 0.0, 0.0], [0.1, 0.0, 0.0])
    );
    assert_eq!(
        (c.strategy, c.weight_mode, c.interpolation),
        (RMRL_GTS_STRATEGY_RMRL_GTS, RMRL_GTS_WEIGHT_PAPER, RMRL_GTS_INTERPOLATION_NATURAL_SPLINE)
    );
    assert_eq!((c.tasks_per_epoch, c.n_epoch, c.n_interval, c.delta, c.seed), (40, 200, 10, 0.1, 0));
    assert_eq!(unsafe { rmrl_gts_box_config_default(null_mut()) }, RMRL_GTS_ERR_NULL_POINTER);
}

#[test]
fn a_3d_box_engine_through_the_abi() {
    let c = box_3d();
    let mut e = null_mut();
    ok(unsafe { rmrl_gts_box_new(&c, &mut e) });
    let (mut dim, mut bins) = (0usize, [0usize; RMRL_GTS_MAX_DIM]);
    ok(unsafe { rmrl_gts_bins_per_axis(e, &mut dim, bins.as_mut_ptr()) });
    assert_eq!((dim, bins), (3, [6, 4, 4]));
    let (mut d, mut nx, mut ny) = (0, 0, 0);
    ok(unsafe { rmrl_gts_shape(e, &mut d, &mut nx, &mut ny) });
    assert_eq!((d, nx, ny), (3, 6, 4));
    // The engine's config comes back as it went in; the paper-field view says "box".
    let mut back = RmrlGtsBoxConfig::default();
    ok(unsafe { rmrl_gts_get_box_config(e, &mut back) });
    assert_eq!(format!("{back:?}"), format!("{c:?}"));
    let mut paper = RmrlGtsConfig::default();
    ok(unsafe { rmrl_gts_get_config(e, &mut paper) });
    assert_eq!((paper.space_kind, paper.tau_min, paper.tau_max, paper.bin_width), (RMRL_GTS_SPACE_BOX, 0.0, 0.0, 0.0));
    let tasks = drive(e, 12, 24, 3);
    // Epoch 0 is the 4 × 3 × 2 grid (SPEC §9): its last cell's centre.
    assert_eq!(&tasks[23 * 3..24 * 3], &[-1.0 + 3.5 * 0.75, 2.5 / 3.0, 3.0]);
    for t in tasks.chunks(3) {
        assert!((-1.0..=2.0).contains(&t[0]) && (0.0..=1.0).contains(&t[1]) && (0.0..=4.0).contains(&t[2]), "{t:?}");
    }
    // Per-bin queries cover all 96 bins; f stays in the recorded range (pchip).
    let mut f = vec![0.0; 96];
    let mut written = 0;
    ok(unsafe { rmrl_gts_f(e, f.as_mut_ptr(), f.len(), &mut written) });
    assert_eq!(written, 96);
    // A snapshot of version 3 restores into a fresh engine and both go on the same.
    let bytes = snapshot(e);
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 3);
    let mut twin = null_mut();
    ok(unsafe { rmrl_gts_box_new(&RmrlGtsBoxConfig { seed: 77, ..c }, &mut twin) });
    ok(unsafe { rmrl_gts_restore(twin, bytes.as_ptr(), bytes.len()) });
    assert_eq!(snapshot(twin), bytes);
    unsafe {
        rmrl_gts_free(e);
        rmrl_gts_free(twin);
    }
}

#[test]
fn box_configs_are_refused_with_their_statuses() {
    let good = box_3d();
    let cases = [
        (RmrlGtsBoxConfig { dim: 0, ..good }, RMRL_GTS_ERR_INVALID_DIMENSION),
        (RmrlGtsBoxConfig { dim: 2, ..good }, RMRL_GTS_ERR_INVALID_DIMENSION),
        (RmrlGtsBoxConfig { easy: [3.0, 0.5, 1.0], ..good }, RMRL_GTS_ERR_INVALID_EASY_POINT),
        (RmrlGtsBoxConfig { scale: [1.0, -0.5, 2.0], ..good }, RMRL_GTS_ERR_INVALID_EASY_POINT),
        (RmrlGtsBoxConfig { high: [2.0, f64::NAN, 4.0], ..good }, RMRL_GTS_ERR_INVALID_BOX),
        (RmrlGtsBoxConfig { bin_width: [0.01, 0.01, 0.01], ..good }, RMRL_GTS_ERR_TOO_MANY_BINS),
        (RmrlGtsBoxConfig { interpolation: 3, ..good }, RMRL_GTS_ERR_INVALID_INTERPOLATION),
        (RmrlGtsBoxConfig { strategy: -1, ..good }, RMRL_GTS_ERR_INVALID_STRATEGY),
        (RmrlGtsBoxConfig { delta: 1.5, ..good }, RMRL_GTS_ERR_INVALID_DELTA),
    ];
    for (c, status) in cases {
        let (mut e, mut size) = (null_mut(), 0usize);
        assert_eq!(unsafe { rmrl_gts_box_new(&c, &mut e) }, status, "{c:?}");
        assert!(e.is_null(), "a refused call writes no engine");
        assert_eq!(unsafe { rmrl_gts_box_engine_size_for(&c, &mut size) }, status);
        assert_eq!(size, 0);
    }
    // A box code in the paper's struct has no box: refused, with the box's own status.
    let mut paper = RmrlGtsConfig::default();
    ok(unsafe { rmrl_gts_config_default(&mut paper) });
    let mut e = null_mut();
    assert_eq!(unsafe { rmrl_gts_new(&RmrlGtsConfig { space_kind: RMRL_GTS_SPACE_BOX, ..paper }, &mut e) }, RMRL_GTS_ERR_INVALID_DIMENSION);
    // NULLs and misalignment.
    let mut size = 0;
    assert_eq!(unsafe { rmrl_gts_box_new(null(), &mut e) }, RMRL_GTS_ERR_NULL_POINTER);
    assert_eq!(unsafe { rmrl_gts_box_new(&good, null_mut()) }, RMRL_GTS_ERR_NULL_POINTER);
    assert_eq!(unsafe { rmrl_gts_box_engine_size_for(null(), &mut size) }, RMRL_GTS_ERR_NULL_POINTER);
    assert_eq!(unsafe { rmrl_gts_get_box_config(null(), &mut RmrlGtsBoxConfig::default()) }, RMRL_GTS_ERR_NULL_POINTER);
    assert_eq!(unsafe { rmrl_gts_bins_per_axis(null(), &mut size, [0; 3].as_mut_ptr()) }, RMRL_GTS_ERR_NULL_POINTER);
    let raw = [0u8; 2 * std::mem::size_of::<RmrlGtsBoxConfig>()];
    let misaligned = raw.as_ptr().wrapping_add(1 + raw.as_ptr().align_offset(8)).cast::<RmrlGtsBoxConfig>();
    assert_eq!(unsafe { rmrl_gts_box_new(misaligned, &mut e) }, RMRL_GTS_ERR_MISALIGNED);
}

#[test]
fn box_init_takes_exactly_the_memory_its_size_for_says() {
    let c = box_3d();
    let mut size = 0;
    ok(unsafe { rmrl_gts_box_engine_size_for(&c, &mut size) });
    // 96 bins: the smallest tier above 1D (the 1D tier holds 64 bins).
    assert!(size > 9 * 1024 && size <= 64 * 1024, "{size}");
    let mut memory = vec![0u64; size.div_ceil(8)];
    let mut e = null_mut();
    assert_eq!(unsafe { rmrl_gts_box_init(memory.as_mut_ptr().cast(), size - 1, &c, &mut e) }, RMRL_GTS_ERR_BUFFER_TOO_SMALL);
    assert!(e.is_null());
    ok(unsafe { rmrl_gts_box_init(memory.as_mut_ptr().cast(), size, &c, &mut e) });
    let mut heap = null_mut();
    ok(unsafe { rmrl_gts_box_new(&c, &mut heap) });
    assert_eq!(drive(e, 8, 24, 3), drive(heap, 8, 24, 3), "caller memory and heap draw alike");
    unsafe { rmrl_gts_free(heap) };
}

#[test]
fn a_paper_space_as_a_box_is_the_paper_engine_to_the_byte() {
    let mut paper = RmrlGtsConfig::default();
    ok(unsafe { rmrl_gts_config_default(&mut paper) });
    let paper =
        RmrlGtsConfig { space_kind: RMRL_GTS_SPACE_SYMMETRIC_2D, tau_min: -0.5, tau_max: 0.5, tasks_per_epoch: 20, seed: 4, ..paper };
    let mut as_box = RmrlGtsBoxConfig::default();
    ok(unsafe { rmrl_gts_box_config_default(&mut as_box) });
    let as_box = RmrlGtsBoxConfig {
        dim: 2,
        low: [-0.5, -0.5, 0.0],
        high: [0.5, 0.5, 0.0],
        easy: [0.0; 3],
        scale: [1.0, 1.0, 0.0],
        bin_width: [0.1, 0.1, 0.0],
        tasks_per_epoch: 20,
        seed: 4,
        ..as_box
    };
    let (mut a, mut b) = (null_mut(), null_mut());
    ok(unsafe { rmrl_gts_new(&paper, &mut a) });
    ok(unsafe { rmrl_gts_box_new(&as_box, &mut b) });
    assert_eq!(drive(a, 120, 20, 2), drive(b, 120, 20, 2));
    assert_eq!(snapshot(a), snapshot(b));
    assert!(snapshot(a).len() <= RMRL_GTS_MAX_SNAPSHOT_LEN, "a paper engine's snapshot fits the version-2 bound");
    let mut back = RmrlGtsConfig::default();
    ok(unsafe { rmrl_gts_get_config(b, &mut back) });
    assert_eq!(back.space_kind, RMRL_GTS_SPACE_SYMMETRIC_2D);
    unsafe {
        rmrl_gts_free(a);
        rmrl_gts_free(b);
    }
}

mod fuzz {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        #[test]
        fn arbitrary_box_fields_are_errors_not_crashes(
            dim in -1i64..5, strategy in -1i32..5, mode in -1i32..3, interpolation in -1i32..4,
            tasks in 0u32..300, n_epoch in 0u32..3, n_interval in 0u32..3,
            axes in prop::array::uniform5(prop::array::uniform3(prop_oneof![
                prop::num::f64::ANY, -3.0f64..3.0, Just(0.0), Just(1.0), 0.01f64..1.0,
            ])),
            delta in prop_oneof![prop::num::f64::ANY, 0.0f64..1.0],
        ) {
            let c = RmrlGtsBoxConfig {
                dim: dim as u32, strategy, weight_mode: mode, interpolation, tasks_per_epoch: tasks, n_epoch, n_interval,
                low: axes[0], high: axes[1], easy: axes[2], scale: axes[3], bin_width: axes[4], delta, seed: 1,
            };
            let mut e = null_mut();
            let status = unsafe { rmrl_gts_box_new(&c, &mut e) };
            prop_assert_ne!(status, RMRL_GTS_ERR_INTERNAL);
            if status == RMRL_GTS_OK {
                let mut out = vec![0.0; 3 * 300];
                let mut n = 0;
                prop_assert_eq!(unsafe { rmrl_gts_next_tasks(e, 0, out.as_mut_ptr(), 300, &mut n) }, RMRL_GTS_OK);
                unsafe { rmrl_gts_free(e) };
            } else {
                prop_assert!(e.is_null(), "a refused new must not write the handle");
            }
        }

        #[test]
        fn refused_calls_on_a_3d_engine_change_nothing(
            calls in prop::collection::vec((any::<bool>(), -1i8..2, 0usize..30, 0u8..6), 1..40),
        ) {
            let c = box_3d();
            let mut e = null_mut();
            ok(unsafe { rmrl_gts_box_new(&c, &mut e) });
            let mut tasks = vec![0.5; 3 * 30];
            for (next, offset, count, poison) in calls {
                let before = snapshot(e);
                let mut epoch = 0;
                unsafe { rmrl_gts_epoch(e, &mut epoch) };
                let epoch = epoch.wrapping_add_signed(i32::from(offset));
                let status = unsafe {
                    if next {
                        let mut n = 0;
                        rmrl_gts_next_tasks(e, epoch, tasks.as_mut_ptr(), count, &mut n)
                    } else {
                        let mut t = tasks.clone();
                        match poison {
                            1 => t[2] = f64::NAN,
                            2 => t[2] = 4.5, // z above the box
                            3 => t[1] = -0.1, // y below it
                            _ => {}
                        }
                        let scores = vec![if poison == 4 { f64::INFINITY } else { -1.0 }; count];
                        rmrl_gts_record(e, epoch, t.as_ptr(), scores.as_ptr(), count.min(24))
                    }
                };
                prop_assert_ne!(status, RMRL_GTS_ERR_INTERNAL);
                if status != RMRL_GTS_OK {
                    prop_assert_eq!(snapshot(e), before, "status {:?}", status);
                }
            }
            unsafe { rmrl_gts_free(e) };
        }
    }
}
