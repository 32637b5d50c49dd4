//! Box spaces of 1 to 3 axes and the interpolation modes (SPEC §9).
//!
//! The paper's three spaces configured as boxes are the paper's spaces, bit
//! for bit; a 3D box's grid, difficulty and fill are worked by hand; its draws
//! are tested against an outside model of b ∩ pool; pchip never leaves the
//! recorded range where the natural spline does; snapshots of version 3 round
//! trip and version 2 still restores.

mod common;

use common::{chi_square, chi_square_critical};
use rmrl_gts_core::{
    BoxSpace, Config, Engine, Error, Interpolation, MAX_DIM, Named, Point, Region, SNAPSHOT_VERSION, SpaceKind, Strategy, WeightMode,
};

/// A score with structure in every axis, so f, the fill and p are not trivial.
fn score(e: &Engine, t: Point) -> f64 {
    let d = e.space().difficulty(t);
    -10.0 * d - 1.0 + 3.0 * ((5.0 * t[0] + 3.0 * t[1] + 2.0 * t[2]).sin())
}

fn run(e: &mut Engine, epochs: u32) -> Vec<Vec<Point>> {
    let mut all = Vec::new();
    for epoch in e.epoch()..e.epoch() + epochs {
        let tasks = e.next_tasks(epoch).unwrap().to_vec();
        let scores: Vec<f64> = tasks.iter().map(|&t| score(e, t)).collect();
        e.record(epoch, &tasks, &scores).unwrap();
        all.push(tasks);
    }
    all
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn snapshot(e: &Engine) -> Vec<u8> {
    let mut buf = vec![0u8; e.snapshot_len()];
    e.save(&mut buf).unwrap();
    buf
}

/// Everything an outside caller can read, as bits: f, f̄, p over the box and each region.
fn observables(e: &Engine) -> Vec<u64> {
    let n = e.space().bin_count();
    let mut out = bits(e.f());
    let mut buf = vec![0.0; n];
    e.f_bar(&mut buf).unwrap();
    out.extend(bits(&buf));
    for region in [None, Some(Region::Easy), Some(Region::Middle), Some(Region::Difficult)] {
        e.probabilities(region, &mut buf).unwrap();
        out.extend(bits(&buf));
    }
    out
}

#[test]
fn the_papers_spaces_configured_as_boxes_are_the_same_engines_bit_for_bit() {
    let velocity = Config::paper_velocity();
    let symmetric = Config { kind: SpaceKind::Symmetric1D, tau_min: -3.0, ..velocity };
    let navigation = Config::paper_navigation(0.5);
    let as_boxes = [
        (velocity, BoxSpace::cube(1, 0.0, 3.0, 0.1, 0.0)),
        (symmetric, BoxSpace::cube(1, -3.0, 3.0, 0.1, 0.0)),
        (navigation, BoxSpace::cube(2, -0.5, 0.5, 0.1, 0.0)),
    ];
    let mut compared = 0;
    for (paper, boxed) in as_boxes {
        for &strategy in Strategy::ALL {
            for &weight_mode in WeightMode::ALL {
                // 30 epochs: past N_epoch / 2 = 15 of a 30-epoch schedule, so regions expand.
                let a_config = Config { strategy, weight_mode, seed: 11, n_epoch: 30, ..paper };
                let b_config = Config { kind: SpaceKind::Box, boxed, tau_min: 0.0, tau_max: 0.0, bin_width: 0.0, ..a_config };
                let (mut a, mut b) = (Engine::new(a_config).unwrap(), Engine::new(b_config).unwrap());
                assert_eq!(b.config().kind, paper.kind, "a paper space as a box is stored as the paper space");
                assert_eq!(b.config(), a.config());
                for epoch in 0..30 {
                    let ta = a.next_tasks(epoch).unwrap().to_vec();
                    let tb = b.next_tasks(epoch).unwrap().to_vec();
                    assert_eq!(bits(ta.as_flattened()), bits(tb.as_flattened()), "{paper:?} {strategy:?} epoch {epoch}");
                    let scores: Vec<f64> = ta.iter().map(|&t| score(&a, t)).collect();
                    a.record(epoch, &ta, &scores).unwrap();
                    b.record(epoch, &tb, &scores).unwrap();
                    assert_eq!(observables(&a), observables(&b));
                }
                assert_eq!(snapshot(&a), snapshot(&b));
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 3 * 4 * 2);
}

/// A 3D box that is not centred on its easy point: [−1, 2] × [0, 1] × [0, 4],
/// c = (0, 0.5, 1), s = (1, 0.5, 2), bins 0.5 × 0.25 × 1 (6 × 4 × 4 = 96 bins).
fn box_3d() -> BoxSpace {
    BoxSpace {
        dim: 3,
        low: [-1.0, 0.0, 0.0],
        high: [2.0, 1.0, 4.0],
        easy: [0.0, 0.5, 1.0],
        scale: [1.0, 0.5, 2.0],
        bin_width: [0.5, 0.25, 1.0],
    }
}

#[test]
fn a_3d_box_worked_by_hand() {
    let e = Engine::new(Config { tasks_per_epoch: 10, ..Config::box_space(box_3d()) }).unwrap();
    let s = e.space();
    assert_eq!((s.dim(), s.bins_per_axis(), s.bin_count()), (3, [6, 4, 4], 96));
    // d = max(|x − 0|/1, |y − 0.5|/0.5, |z − 1|/2): (1.5, 0.5, 1) → max(1.5, 0, 0) = 1.5;
    // (0, 1, 4) → max(0, 1, 1.5) = 1.5; (0.25, 0.25, 2) → max(0.25, 0.5, 0.5) = 0.5.
    assert_eq!(s.difficulty([1.5, 0.5, 1.0]), 1.5);
    assert_eq!(s.difficulty([0.0, 1.0, 4.0]), 1.5);
    assert_eq!(s.difficulty([0.25, 0.25, 2.0]), 0.5);
    // d_max = max(max(2, 1)/1, max(0.5, 0.5)/0.5, max(3, 1)/2) = 2, at x = 2.
    assert_eq!(s.difficulty([2.0, 0.0, 4.0]), 2.0);
    // Bin of (1.9, 0.3, 3.5): ix ⌊2.9/0.5⌋ = 5, iy ⌊0.3/0.25⌋ = 1, iz 3: 5 + 6·(1 + 4·3) = 83.
    assert_eq!(s.bin_of([1.9, 0.3, 3.5]), 83);
    assert_eq!(s.centre(83), [1.75, 0.375, 3.5]);
    // Its volume 0.5 · 0.25 · 1.
    assert_eq!(s.area(83), 0.125);
}

#[test]
fn the_3d_epoch_zero_grid_worked_by_hand() {
    // N = 10: a = 2 (the largest divisor ≤ ∛10), b = 1 (of 5, ≤ √5), c = 5: sorted 1, 2, 5;
    // 5 cells on axis 0, 2 on axis 1, 1 on axis 2; axis 0 fastest.
    let mut e = Engine::new(Config { tasks_per_epoch: 10, ..Config::box_space(box_3d()) }).unwrap();
    let tasks = e.next_tasks(0).unwrap().to_vec();
    // Axis 0 cells of [−1, 2] in 5: centres −1 + (i + ½)·0.6; axis 1 of [0, 1] in 2: 0.25, 0.75; axis 2: 2.
    let x = |i: f64| -1.0 + (i + 0.5) * 3.0 / 5.0;
    assert_eq!(tasks[0], [x(0.0), 0.25, 2.0]);
    assert_eq!(tasks[4], [x(4.0), 0.25, 2.0]);
    assert_eq!(tasks[5], [x(0.0), 0.75, 2.0]);
    assert_eq!(tasks[9], [x(4.0), 0.75, 2.0]);
    // N = 24 = 2 · 3 · 4 (a = 2, b = 3 of 12, c = 4): 4 on axis 0, 3 on axis 1, 2 on axis 2.
    let mut e = Engine::new(Config { tasks_per_epoch: 24, ..Config::box_space(box_3d()) }).unwrap();
    let tasks = e.next_tasks(0).unwrap().to_vec();
    assert_eq!(tasks[23], [-1.0 + 3.5 * 0.75, 2.5 / 3.0, 3.0]);
    assert_eq!(tasks[4], [-1.0 + 0.5 * 0.75, 1.5 / 3.0, 1.0]);
}

/// |[a, b] ∩ [c, d]|.
fn overlap((a, b): (f64, f64), (c, d): (f64, f64)) -> f64 {
    (b.min(d) - a.max(c)).max(0.0)
}

/// An outside model of |bin ∩ {m1 ≤ d < m2}| for a box: the bin's box ∩ B(c, m2·s)
/// less the bin's box ∩ B(c, m1·s), each a product of per-axis overlaps.
fn shell_measure(b: &BoxSpace, bins: [usize; MAX_DIM], bin: usize, m1: f64, m2: f64) -> f64 {
    let d = b.dim as usize;
    let k = [bin % bins[0], (bin / bins[0]) % bins[1], bin / (bins[0] * bins[1])];
    let ball = |r: f64| -> f64 {
        (0..d)
            .map(|i| {
                let lo = b.low[i] + k[i] as f64 * b.bin_width[i];
                let hi = if k[i] + 1 == bins[i] { b.high[i] } else { b.low[i] + (k[i] + 1) as f64 * b.bin_width[i] };
                overlap((lo, hi), (b.easy[i] - r * b.scale[i], b.easy[i] + r * b.scale[i]))
            })
            .product()
    };
    ball(m2) - ball(m1)
}

#[test]
fn uniform_draws_in_a_3d_box_are_uniform_over_its_volume() {
    let b = box_3d();
    let config = Config { strategy: Strategy::Uniform, tasks_per_epoch: 200, seed: 3, ..Config::box_space(b) };
    let mut e = Engine::new(config).unwrap();
    let bins = e.space().bins_per_axis();
    let n = e.space().bin_count();
    let volume = 3.0 * 1.0 * 4.0;
    let expected: Vec<f64> = (0..n).map(|k| e.space().area(k) / volume).collect();
    let mut counts = vec![0u64; n];
    for epoch in 0..200 {
        let tasks = e.next_tasks(epoch).unwrap().to_vec();
        for &t in &tasks {
            assert!(e.space().contains(t) && t[..3].iter().all(|x| x.is_finite()));
            counts[e.space().bin_of(t)] += 1;
        }
        e.record(epoch, &tasks, &vec![-1.0; tasks.len()]).unwrap();
    }
    let (stat, dof) = chi_square(&counts, &expected);
    assert!(stat < chi_square_critical(dof), "χ² {stat} on {dof} dof");
    assert_eq!(bins, [6, 4, 4]);
}

#[test]
fn approach1_draws_in_a_3d_box_follow_the_shells_measure_per_bin() {
    // Approach I: half of the draws uniform in T_easy, half in T_middle, each
    // per bin ∝ |b ∩ region| by the outside model above (not the engine's cover).
    let b = box_3d();
    let config = Config { strategy: Strategy::Approach1, tasks_per_epoch: 240, n_epoch: 400, seed: 5, ..Config::box_space(b) };
    let mut e = Engine::new(config).unwrap();
    run(&mut e, 1);
    let r = e.regions().unwrap();
    assert!(r.m1 > 0.0 && r.m2 > r.m1 && r.m2 < 2.0, "{r:?}");
    let bins = e.space().bins_per_axis();
    let n = e.space().bin_count();
    let model = |m1: f64, m2: f64| -> Vec<f64> {
        let w: Vec<f64> = (0..n).map(|k| shell_measure(&b, bins, k, m1, m2)).collect();
        let total: f64 = w.iter().sum();
        w.iter().map(|x| x / total).collect()
    };
    let (easy, middle) = (model(0.0, r.m1), model(r.m1, r.m2));
    let (mut easy_counts, mut middle_counts) = (vec![0u64; n], vec![0u64; n]);
    for epoch in 1..150 {
        let tasks = e.next_tasks(epoch).unwrap().to_vec();
        for (slot, &t) in tasks.iter().enumerate() {
            let d = e.space().difficulty(t);
            let bin = e.space().bin_of(t);
            if slot < tasks.len() / 2 {
                assert!(d <= r.m1 * (1.0 + 1e-12), "easy draw at d = {d}");
                easy_counts[bin] += 1;
            } else {
                assert!(d >= r.m1 * (1.0 - 1e-12) && d <= r.m2 * (1.0 + 1e-12), "middle draw at d = {d}, [{}, {})", r.m1, r.m2);
                middle_counts[bin] += 1;
            }
        }
        let scores = vec![-1.0; tasks.len()];
        e.record(epoch, &tasks, &scores).unwrap();
    }
    for (counts, expected, what) in [(&easy_counts, &easy, "T_easy"), (&middle_counts, &middle, "T_middle")] {
        let (stat, dof) = chi_square(counts, expected);
        assert!(stat < chi_square_critical(dof), "{what}: χ² {stat} on {dof} dof");
    }
}

#[test]
fn a_1d_box_off_its_easy_point_splits_t_middle_between_the_sides_of_c() {
    // [0, 3] with c = 1: T_middle is {m1 ≤ |x − 1| < m2}, one interval each side of c.
    let b = BoxSpace {
        dim: 1,
        low: [0.0, 0.0, 0.0],
        high: [3.0, 0.0, 0.0],
        easy: [1.0, 0.0, 0.0],
        scale: [1.0, 0.0, 0.0],
        bin_width: [0.1, 0.0, 0.0],
    };
    let config = Config { strategy: Strategy::Approach1, tasks_per_epoch: 40, ..Config::box_space(b) };
    let mut e = Engine::new(config).unwrap();
    // Epoch 0: the grid; scores fall with d, so τ_mean is a middling difficulty.
    run(&mut e, 1);
    let r = e.regions().unwrap();
    // c − m1 > 0 = low: the side below c still holds part of T_middle.
    assert!(r.m1 < 1.0, "both sides hold T_middle: {r:?}");
    let tasks = e.next_tasks(1).unwrap().to_vec();
    let middle = &tasks[20..];
    let below = middle.iter().filter(|t| t[0] < 1.0).count();
    assert_eq!((below, middle.len() - below), (10, 10));
    for t in middle {
        let d = (t[0] - 1.0).abs();
        assert!(r.m1 < d && d < r.m2, "{t:?}");
    }
}

#[test]
fn the_fill_runs_axis_by_axis_in_3d() {
    // Records on two full z-slabs (iz 0 and 2) of a plane f = x + 2y + 3z: passes along
    // x and y change nothing, the pass along z is a line through both slabs (exact
    // for every interpolation mode with two knots) and is held above iz 2.
    let b = BoxSpace { dim: 3, low: [0.0; 3], high: [1.0, 1.0, 1.0], easy: [0.0; 3], scale: [1.0; 3], bin_width: [0.25, 0.5, 0.25] };
    for &mode in Interpolation::ALL {
        let mut e = Engine::new(Config {
            strategy: Strategy::Uniform,
            weight_mode: WeightMode::WeightedMean,
            interpolation: mode,
            tasks_per_epoch: 16,
            ..Config::box_space(b)
        })
        .unwrap();
        let s = *e.space();
        let plane = |p: Point| p[0] + 2.0 * p[1] + 3.0 * p[2];
        e.next_tasks(0).unwrap();
        let tasks: Vec<Point> = (0..s.bin_count()).map(|k| s.centre(k)).filter(|c| c[2] == 0.125 || c[2] == 0.625).collect();
        assert_eq!(tasks.len(), 16);
        let scores: Vec<f64> = tasks.iter().map(|&t| plane(t)).collect();
        e.record(0, &tasks, &scores).unwrap();
        for k in 0..s.bin_count() {
            let c = s.centre(k);
            let held = [c[0], c[1], c[2].min(0.625)];
            assert!((e.f()[k] - plane(held)).abs() < 1e-12, "{mode:?} bin {k} at {c:?}: {}", e.f()[k]);
        }
    }
}

#[test]
fn pchip_and_linear_never_leave_the_recorded_range_where_the_natural_spline_does() {
    // A step recorded at bins 0, 4, 8, 12 of [0, 16] (f = 0, 0, 1, 1): the natural spline
    // dips below 0 between the first two knots and rises above 1 between the last two
    // (−0.125 and 1.125 midway, worked by hand in spline.rs), so its highest-f bin, the
    // one with p = 0, is a bin nobody sampled.
    let b = BoxSpace::cube(1, 0.0, 16.0, 1.0, 0.0);
    let records: Vec<Point> = [0.5, 4.5, 8.5, 12.5].iter().map(|&x| [x, 0.0, 0.0]).collect();
    let scores = [0.0, 0.0, 1.0, 1.0];
    let f_of = |mode: Interpolation| {
        // A 1D box [0, 16] with c = 0, s = 1 is the one-sided paper space; any interpolation goes.
        let config = Config {
            strategy: Strategy::Approach2,
            weight_mode: WeightMode::WeightedMean,
            interpolation: mode,
            tasks_per_epoch: 4,
            ..Config::box_space(b)
        };
        let mut e = Engine::new(config).unwrap();
        e.next_tasks(0).unwrap();
        e.record(0, &records, &scores).unwrap();
        let mut p = vec![0.0; 16];
        e.probabilities(None, &mut p).unwrap();
        (e.f().to_vec(), p)
    };
    let (natural, p_natural) = f_of(Interpolation::NaturalSpline);
    assert!(natural.iter().any(|&f| f > 1.0) && natural.iter().any(|&f| f < 0.0), "{natural:?}");
    let top = (0..16).max_by(|&i, &j| natural[i].total_cmp(&natural[j])).unwrap();
    assert!(![0, 4, 8, 12].contains(&top) && p_natural[top] == 0.0, "p = 0 at unsampled bin {top}");
    for mode in [Interpolation::Pchip, Interpolation::Linear] {
        let (f, p) = f_of(mode);
        assert!(f.iter().all(|&v| (0.0..=1.0).contains(&v)), "{mode:?}: {f:?}");
        // Between the equal knots 0, 0 (and 1, 1) the fill is flat, to the bit.
        assert!(f[..=4].iter().all(|&v| v == 0.0) && f[8..].iter().all(|&v| v == 1.0), "{mode:?}: {f:?}");
        // p = 0 on every bin at the recorded maximum, sampled (12) or held at it.
        assert_eq!(p[12], 0.0);
    }
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

fn reseal(bytes: &mut [u8]) {
    let body = bytes.len() - 8;
    let sum = fnv1a(&bytes[..body]);
    bytes[body..].copy_from_slice(&sum.to_le_bytes());
}

#[test]
fn box_and_pchip_engines_write_version_3_snapshots_that_round_trip() {
    let configs = [
        Config {
            strategy: Strategy::RmrlGts,
            interpolation: Interpolation::Pchip,
            tasks_per_epoch: 30,
            n_epoch: 20,
            ..Config::box_space(box_3d())
        },
        Config { interpolation: Interpolation::Linear, ..Config::paper_navigation(0.5) },
    ];
    for config in configs {
        let mut e = Engine::new(config).unwrap();
        run(&mut e, 12);
        let bytes = snapshot(&e);
        assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), SNAPSHOT_VERSION);
        let restored = Engine::restore(&bytes).unwrap();
        assert_eq!(restored, e);
        assert_eq!(snapshot(&restored), bytes, "canonical: restore then save gives the same bytes");
        // Both go on identically.
        let (mut a, mut b) = (e.clone(), restored);
        assert_eq!(run(&mut a, 5), run(&mut b, 5));
        // Corruptions are refused: flipped bytes, and a well-sealed v3 snapshot that
        // names the natural spline for a paper space (save writes version 2 for that).
        for at in [12, 15, 60, 100, bytes.len() / 2] {
            let mut bad = bytes.clone();
            bad[at] ^= 0x08;
            assert!(Engine::restore(&bad).is_err(), "flip at {at} accepted");
            reseal(&mut bad);
            let again = Engine::restore(&bad);
            assert!(again.is_err() || again.as_ref().unwrap() != &e, "a resealed flip at {at} restored the same engine");
        }
        if config.kind != SpaceKind::Box {
            let mut renamed = bytes.clone();
            renamed[15] = Interpolation::NaturalSpline.code() as u8;
            reseal(&mut renamed);
            assert_eq!(Engine::restore(&renamed).err(), Some(Error::BadSnapshot));
        }
    }
}

#[test]
fn box_configurations_are_checked() {
    let good = box_3d();
    assert_eq!(Config::box_space(good).validate(), Ok(()));
    let cases: [(BoxSpace, Error); 8] = [
        (BoxSpace { dim: 0, ..good }, Error::InvalidDimension),
        (BoxSpace { dim: 4, ..good }, Error::InvalidDimension),
        (BoxSpace { dim: 2, ..good }, Error::InvalidDimension), // axis 2's fields are not 0
        (BoxSpace { easy: [2.5, 0.5, 1.0], ..good }, Error::InvalidEasyPoint),
        (BoxSpace { scale: [1.0, 0.0, 2.0], ..good }, Error::InvalidEasyPoint),
        (BoxSpace { low: [-1.0, 1.0, 0.0], ..good }, Error::InvalidBox),
        (BoxSpace { bin_width: [0.5, 0.25, 0.0], ..good }, Error::InvalidBinWidth),
        // 20 × 20 × 20 bins: each axis fits, the total (8000) does not.
        (BoxSpace::cube(3, 0.0, 2.0, 0.1, 0.0), Error::TooManyBins),
    ];
    for (b, error) in cases {
        assert_eq!(Config::box_space(b).validate(), Err(error), "{b:?}");
        assert_eq!(Engine::new(Config::box_space(b)).err(), Some(error));
    }
    assert_eq!(Interpolation::from_code(3), Err(Error::InvalidInterpolation));
    // 16 × 16 × 16 = 4096 bins: the largest engine holds it.
    let full = Engine::new(Config::box_space(BoxSpace::cube(3, 0.0, 1.6, 0.1, 0.8))).unwrap();
    assert_eq!(full.space().bin_count(), 4096);
}

#[test]
fn a_full_3d_life_stays_in_its_regions_and_restores_at_every_epoch() {
    let config = Config {
        strategy: Strategy::RmrlGts,
        interpolation: Interpolation::Pchip,
        tasks_per_epoch: 64,
        n_epoch: 40,
        n_interval: 4,
        seed: 9,
        ..Config::box_space(BoxSpace::cube(3, 0.0, 1.6, 0.1, 0.8))
    };
    let mut e = Engine::new(config).unwrap();
    let mut expanded = 0;
    for epoch in 0..40 {
        let restored = Engine::restore(&snapshot(&e)).unwrap();
        assert_eq!(restored, e);
        let tasks = e.next_tasks(epoch).unwrap().to_vec();
        if epoch > 0 {
            let r = e.regions().unwrap();
            expanded = r.expansions;
            for &t in &tasks {
                assert!(e.space().contains(t));
                assert_ne!(e.region_of(t), Region::Difficult, "{t:?} at epoch {epoch}: {r:?}");
            }
        }
        let scores: Vec<f64> = tasks.iter().map(|&t| score(&e, t)).collect();
        e.record(epoch, &tasks, &scores).unwrap();
        let mut p = vec![0.0; 4096];
        e.probabilities(None, &mut p).unwrap();
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9 && p.iter().all(|&x| x >= 0.0));
    }
    assert_eq!(expanded, 4);
}

mod properties {
    use super::*;
    use proptest::prelude::{ProptestConfig, any, prop, prop_assert, prop_assert_eq, proptest};
    use proptest::strategy::Strategy as _;

    /// A random valid box: 1 to 3 axes, each [lo, lo + span] with the easy point
    /// anywhere in it, a scale in [0.2, 5] and 2 to 12 bins.
    fn any_box() -> impl proptest::strategy::Strategy<Value = BoxSpace> {
        (1u32..=3, prop::array::uniform3((-5.0f64..5.0, 0.1f64..4.0, 0.0f64..=1.0, 0.2f64..5.0, 2u32..=12))).prop_map(|(dim, axes)| {
            let mut b = BoxSpace { dim, ..BoxSpace::UNUSED };
            for (i, &(lo, span, at, scale, bins)) in axes.iter().enumerate().take(dim as usize) {
                (b.low[i], b.high[i], b.easy[i], b.scale[i]) = (lo, lo + span, lo + at * span, scale);
                b.bin_width[i] = span / f64::from(bins);
            }
            b
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

        #[test]
        fn any_box_draws_inside_its_box_and_regions_and_restores_bit_for_bit(
            b in any_box(), strategy in 0i32..4, fill in 0i32..3, seed in any::<u64>(), n in 1u32..40,
        ) {
            let config = Config {
                strategy: Strategy::from_code(strategy).unwrap(),
                interpolation: Interpolation::from_code(fill).unwrap(),
                weight_mode: WeightMode::WeightedMean,
                tasks_per_epoch: n,
                n_epoch: 16,
                n_interval: 3,
                seed,
                ..Config::box_space(b)
            };
            let mut e = Engine::new(config).unwrap();
            let (lo, hi) = e.space().difficulty_range();
            let mut sampled = std::collections::BTreeSet::new();
            for epoch in 0..16 {
                let bytes = snapshot(&e);
                prop_assert_eq!(&Engine::restore(&bytes).unwrap(), &e);
                let tasks = e.next_tasks(epoch).unwrap().to_vec();
                for &t in &tasks {
                    prop_assert!(e.space().contains(t), "{:?} outside {:?}", t, b);
                    prop_assert!(t[e.space().dim()..].iter().all(|&x| x == 0.0));
                    let d = e.space().difficulty(t);
                    prop_assert!(lo <= d && d <= hi * (1.0 + 1e-12));
                    // Drawn from T_easy or T_middle, never from T_difficult, up to the rounding
                    // of |x − c| / s at a region's bound (SPEC §9).
                    if epoch > 0 && config.strategy.restricts_regions() {
                        let r = e.regions().unwrap();
                        let outside = !(d < r.m1 * (1.0 + 1e-12) || d < r.m2 * (1.0 + 1e-12) || r.m2 >= hi);
                        prop_assert!(!outside, "d {} with m1 {} m2 {}", d, r.m1, r.m2);
                    }
                }
                // A refused record changes nothing.
                let before = snapshot(&e);
                let mut bad = tasks.clone();
                bad[0][0] = b.high[0] + 1.0;
                prop_assert_eq!(e.record(epoch, &bad, &vec![0.0; bad.len()]), Err(Error::TaskOutsideBox));
                prop_assert_eq!(snapshot(&e), before);
                let scores: Vec<f64> = tasks.iter().map(|&t| score(&e, t)).collect();
                e.record(epoch, &tasks, &scores).unwrap();
                let mut p = vec![0.0; e.space().bin_count()];
                e.probabilities(None, &mut p).unwrap();
                prop_assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
                sampled.extend(tasks.iter().map(|&t| e.space().bin_of(t)));
                if config.interpolation != Interpolation::NaturalSpline {
                    // pchip and linear, pass after pass, fill only between values already
                    // there: every f within the range of the sampled bins' f.
                    let f = e.f();
                    let (min, max) = sampled.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, z), &k| (a.min(f[k]), z.max(f[k])));
                    prop_assert!(f.iter().all(|&v| min <= v && v <= max), "{:?} fill left [{}, {}]", config.interpolation, min, max);
                }
            }
        }
    }
}
