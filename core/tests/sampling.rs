//! Statistical tests of every strategy's draws (SPEC §3), fixed seeds.
//!
//! Each test builds many engines that differ only in their seed and feeds them
//! identical records, so their states agree but for the generator; the draws of
//! one epoch across all of them are then i.i.d. from the distribution the engine
//! claims. χ² at significance 1e-4 (see `common::chi_square_critical`);
//! binomial counts within 4.5 standard deviations.

mod common;
use common::*;
use rmrl_gts_core::{Config, Engine, Point, Region, SpaceKind, Strategy, WeightMode};

const ENGINES: u64 = 400;

/// Records that pin down a non-trivial p: a score that dips in the middle of the box.
fn fixed_records(engine: &Engine) -> (Vec<Point>, Vec<f64>) {
    let space = engine.space();
    let (nx, ny) = space.shape();
    let tasks: Vec<Point> = (0..(nx * ny).min(200)).map(|b| space.centre(b * (nx * ny) / (nx * ny).min(200))).collect();
    let scores = tasks
        .iter()
        .map(|t| {
            let d = space.difficulty(*t);
            -20.0 * (d - 0.6 * space.difficulty_range().1).powi(2) - d
        })
        .collect();
    (tasks, scores)
}

/// `ENGINES` engines with equal state but seed, each at the start of `epoch`.
fn engines_at(config: Config, epoch: u32) -> Vec<Engine> {
    (0..ENGINES)
        .map(|seed| {
            let mut e = engine(Config { seed, ..config });
            for ep in 0..epoch {
                e.next_tasks(ep).unwrap();
                let (tasks, scores) = fixed_records(&e);
                e.record(ep, &tasks, &scores).unwrap();
            }
            e
        })
        .collect()
}

/// Draws one epoch from every engine; per-slot-range bin counts.
fn bin_counts(engines: &mut [Engine], epoch: u32, slots: std::ops::Range<usize>) -> Vec<u64> {
    let bins = engines[0].space().bin_count();
    let mut counts = vec![0u64; bins];
    for e in engines.iter_mut() {
        let tasks = e.next_tasks(epoch).unwrap().to_vec();
        for t in &tasks[slots.clone()] {
            counts[e.space().bin_of(*t)] += 1;
        }
    }
    counts
}

/// The difficulty interval [a, b) of `region` under the engine's regions
/// (`None`: the whole box), as SPEC §2–4 define it: T_middle takes d_max once
/// m2 ≥ d_max, and without regions the whole box is T_easy.
fn difficulty_interval(engine: &Engine, region: Option<Region>) -> (f64, f64) {
    let inf = f64::INFINITY;
    let d_max = engine.space().difficulty_range().1;
    match (region, engine.regions()) {
        (None, _) | (Some(Region::Easy), Err(_)) => (-inf, inf),
        (Some(_), Err(_)) => (inf, inf),
        (Some(Region::Easy), Ok(r)) => (-inf, r.m1),
        (Some(Region::Middle), Ok(r)) => (r.m1, if r.m2 >= d_max { inf } else { r.m2 }),
        (Some(Region::Difficult), Ok(r)) => (if r.m2 >= d_max { inf } else { r.m2 }, inf),
    }
}

/// [start, end) of bin k of an axis, from the config as SPEC §2 states it.
fn axis_bin(engine: &Engine, k: usize, n: usize) -> (f64, f64) {
    let c = engine.config();
    let start = c.tau_min + k as f64 * c.bin_width;
    (start, if k + 1 == n { c.tau_max } else { c.tau_min + (k + 1) as f64 * c.bin_width })
}

fn overlap((a, b): (f64, f64), (c, d): (f64, f64)) -> f64 {
    (b.min(d) - a.max(c)).max(0.0)
}

/// |b ∩ {a ≤ d(τ) < b}|, restricted to x ≥ 0 or x < 0 by `side`: an independent
/// model of the pool geometry (intervals in 1D, square shells in 2D).
fn pool_measure(engine: &Engine, b: usize, (lo, hi): (f64, f64), side: Option<bool>) -> f64 {
    let s = engine.space();
    let (nx, ny) = s.shape();
    let bx = axis_bin(engine, b % nx, nx);
    let bx = match side {
        None => bx,
        Some(true) => (bx.0.max(0.0), bx.1.max(0.0)),
        Some(false) => (bx.0.min(0.0), bx.1.min(0.0)),
    };
    match engine.config().kind {
        SpaceKind::OneSided1D => overlap(bx, (lo, hi)),
        SpaceKind::Symmetric1D => overlap(bx, (lo.max(0.0), hi)) + overlap(bx, (-hi, -lo.max(0.0))),
        SpaceKind::Symmetric2D => {
            let by = axis_bin(engine, b / nx, ny);
            let square = |r: f64| {
                let r = r.clamp(0.0, 1e300);
                overlap(bx, (-r, r)) * overlap(by, (-r, r))
            };
            square(hi) - square(lo)
        }
        SpaceKind::Box => unreachable!("the box model is in tests/boxes.rs"),
    }
}

fn normalised(w: Vec<f64>) -> Vec<f64> {
    let total: f64 = w.iter().sum();
    w.into_iter().map(|x| x / total).collect()
}

/// The uniform draw's law over bins: ∝ |b ∩ pool|.
fn area_distribution(engine: &Engine, region: Option<Region>) -> Vec<f64> {
    area_distribution_on_side(engine, region, None)
}

fn area_distribution_on_side(engine: &Engine, region: Option<Region>, side: Option<bool>) -> Vec<f64> {
    let interval = difficulty_interval(engine, region);
    normalised((0..engine.space().bin_count()).map(|b| pool_measure(engine, b, interval, side)).collect())
}

/// The prioritised draw's law over bins: ∝ p(b)·|b ∩ pool|/|b|, from the whole box's p.
fn priority_distribution(engine: &Engine, region: Option<Region>) -> Vec<f64> {
    let p = probabilities(engine, None);
    let interval = difficulty_interval(engine, region);
    let whole = (f64::NEG_INFINITY, f64::INFINITY);
    normalised((0..p.len()).map(|b| p[b] * pool_measure(engine, b, interval, None) / pool_measure(engine, b, whole, None)).collect())
}

fn probabilities(engine: &Engine, region: Option<Region>) -> Vec<f64> {
    let mut p = vec![0.0; engine.space().bin_count()];
    engine.probabilities(region, &mut p).unwrap();
    p
}

fn mix(a: &[f64], wa: f64, b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| wa * x + (1.0 - wa) * y).collect()
}

#[test]
fn uniform_is_uniform_over_the_box_at_every_epoch() {
    let config = Config { strategy: Strategy::Uniform, tau_max: 2.95, ..Config::paper_velocity() };
    for epoch in [0, 3] {
        let mut engines = engines_at(config, epoch);
        let expected = area_distribution(&engines[0], None);
        let counts = bin_counts(&mut engines, epoch, 0..40);
        assert_chi_square(&counts, &expected, &format!("uniform epoch {epoch}"));
    }
}

#[test]
fn uniform_in_two_dimensions_covers_the_square() {
    let config = Config { strategy: Strategy::Uniform, ..Config::paper_navigation(1.0) };
    let mut engines = engines_at(config, 2);
    let expected = area_distribution(&engines[0], None);
    let counts = bin_counts(&mut engines, 2, 0..20);
    assert_chi_square(&counts, &expected, "uniform 2D");
}

#[test]
fn approach2_draws_follow_the_delta_mixture_of_uniform_and_p() {
    for mode in [WeightMode::Paper, WeightMode::WeightedMean] {
        let config = Config { strategy: Strategy::Approach2, weight_mode: mode, ..Config::paper_velocity() };
        let mut engines = engines_at(config, 4);
        let e = &engines[0];
        let expected = mix(&area_distribution(e, None), 0.1, &priority_distribution(e, None));
        let counts = bin_counts(&mut engines, 4, 0..40);
        assert_chi_square(&counts, &expected, &format!("approach2 {mode:?}"));
    }
}

#[test]
fn rmrl_gts_easy_half_is_delta_mixed_and_middle_half_follows_p() {
    for config in [Config::paper_velocity(), Config::paper_navigation(2.0)] {
        let n = config.tasks_per_epoch as usize;
        let epoch = 3;
        let mut engines = engines_at(config, epoch);
        let e = engines[0].clone();
        let easy = mix(&area_distribution(&e, Some(Region::Easy)), 0.1, &priority_distribution(&e, Some(Region::Easy)));
        let middle = priority_distribution(&e, Some(Region::Middle));
        let mut fresh = engines.clone();
        let easy_counts = bin_counts(&mut engines, epoch, 0..n / 2);
        assert_chi_square(&easy_counts, &easy, &format!("rmrl_gts T_easy {:?}", config.kind));
        let middle_counts = bin_counts(&mut fresh, epoch, n / 2..n);
        assert_chi_square(&middle_counts, &middle, &format!("rmrl_gts T_middle {:?}", config.kind));
    }
}

#[test]
fn approach1_is_uniform_within_each_region() {
    let config = Config { strategy: Strategy::Approach1, ..Config::paper_velocity() };
    let mut engines = engines_at(config, 2);
    let mut fresh = engines.clone();
    let e = engines[0].clone();
    assert_chi_square(&bin_counts(&mut engines, 2, 0..20), &area_distribution(&e, Some(Region::Easy)), "approach1 easy");
    assert_chi_square(&bin_counts(&mut fresh, 2, 20..40), &area_distribution(&e, Some(Region::Middle)), "approach1 middle");
}

#[test]
fn symmetric_1d_middle_draws_split_equally_between_the_sides() {
    let config = Config { kind: SpaceKind::Symmetric1D, tau_min: -3.0, ..Config::paper_velocity() };
    for e in engines_at(config, 1).iter_mut().take(50) {
        let tasks = e.next_tasks(1).unwrap().to_vec();
        let middle = &tasks[20..];
        assert!(middle.iter().all(|t| e.region_of(*t) == Region::Middle));
        let positive = middle.iter().filter(|t| t[0] >= 0.0).count();
        assert_eq!(positive, 10, "20 middle draws: 10 each side");
    }
}

#[test]
fn approach1_never_draws_from_t_difficult_before_half_of_n_epoch() {
    for strategy in [Strategy::Approach1, Strategy::RmrlGts] {
        for config in [Config::paper_velocity(), Config::paper_navigation(1.0)] {
            let mut e = engine(Config { strategy, seed: 11, ..config });
            let n = config.tasks_per_epoch as usize;
            let mut difficult_seen_late = false;
            for epoch in 0..200 {
                let tasks = e.next_tasks(epoch).unwrap().to_vec();
                if epoch > 0 {
                    let regions: Vec<Region> = tasks.iter().map(|t| e.region_of(*t)).collect();
                    // Only a T_middle of zero measure (every expansion done) gives its quota to T_easy.
                    let middle = difficulty_interval(&e, Some(Region::Middle));
                    let has_middle = (0..e.space().bin_count()).any(|b| pool_measure(&e, b, middle, None) > 0.0);
                    let easy_quota = if has_middle { n / 2 } else { n };
                    assert!(regions[..easy_quota].iter().all(|&r| r == Region::Easy), "{strategy:?} epoch {epoch}: T_easy quota");
                    assert!(regions[easy_quota..].iter().all(|&r| r == Region::Middle), "{strategy:?} epoch {epoch}: T_middle quota");
                    let d_max = e.space().difficulty_range().1;
                    let r = e.regions().unwrap();
                    if epoch < 100 {
                        assert!(tasks.iter().all(|t| e.space().difficulty(*t) < r.m2 + 0.1), "epoch {epoch}");
                        assert_eq!(r.expansions, 0);
                    } else if tasks.iter().any(|t| e.space().difficulty(*t) > d_max - 0.3) {
                        difficult_seen_late = true;
                    }
                }
                let scores: Vec<f64> = tasks.iter().map(|&t| synthetic_score(&e, t)).collect();
                e.record(epoch, &tasks, &scores).unwrap();
            }
            assert!(difficult_seen_late, "{strategy:?}: the hardest tasks are reached after the expansions");
        }
    }
}

#[test]
fn delta_mix_share_is_within_its_binomial_bound() {
    // Every bin but the first scores 0 and bin 0 scores −100: f̄ = 1 except there,
    // so p is all on bin 0 and any draw elsewhere is one of the δ-uniform draws,
    // which land outside bin 0 with probability 29/30.
    let config = Config { strategy: Strategy::Approach2, weight_mode: WeightMode::WeightedMean, ..Config::paper_velocity() };
    let mut outside = 0u64;
    let mut total = 0u64;
    for seed in 0..ENGINES {
        let mut e = engine(Config { seed, ..config });
        e.next_tasks(0).unwrap();
        let tasks: Vec<Point> = (0..30).map(|b| e.space().centre(b)).collect();
        let scores: Vec<f64> = (0..30).map(|b| if b == 0 { -100.0 } else { 0.0 }).collect();
        e.record(0, &tasks, &scores).unwrap();
        for t in e.next_tasks(1).unwrap().to_vec() {
            total += 1;
            outside += (e.space().bin_of(t) != 0) as u64;
        }
    }
    let q = 0.1 * 29.0 / 30.0;
    let mean = total as f64 * q;
    let sd = (total as f64 * q * (1.0 - q)).sqrt();
    assert!((outside as f64 - mean).abs() < 4.5 * sd, "{outside} outside bin 0 of {total}, expected {mean:.1} ± {sd:.1}");
}

#[test]
fn jitter_is_uniform_inside_the_chosen_bin() {
    // Kolmogorov–Smirnov on the position within the bin of uniform draws; the
    // 1e-4 critical value of D is 1.95 / √n.
    let mut e = engine(Config { strategy: Strategy::Uniform, tasks_per_epoch: 256, seed: 5, ..Config::paper_velocity() });
    let mut offsets = Vec::new();
    for epoch in 0..40 {
        let tasks = e.next_tasks(epoch).unwrap().to_vec();
        offsets.extend(tasks.iter().map(|t| (t[0] / 0.1).fract()));
        e.record(epoch, &tasks, &vec![0.0; tasks.len()]).unwrap();
    }
    offsets.sort_by(f64::total_cmp);
    let n = offsets.len() as f64;
    let d = offsets.iter().enumerate().map(|(i, &x)| ((i + 1) as f64 / n - x).max(x - i as f64 / n)).fold(0.0, f64::max);
    assert!(d < 1.95 / n.sqrt(), "KS D = {d}");
}

#[test]
fn same_seed_and_records_give_the_same_tasks_bit_for_bit() {
    let config = Config { seed: 99, ..Config::paper_navigation(2.0) };
    let (mut a, mut b) = (engine(config), engine(config));
    run(&mut a, 30, synthetic_score);
    run(&mut b, 30, synthetic_score);
    assert_eq!(snapshot(&a), snapshot(&b));
    let ta: Vec<u64> = a.next_tasks(30).unwrap().iter().flat_map(|t| t.map(f64::to_bits)).collect();
    let tb: Vec<u64> = b.next_tasks(30).unwrap().iter().flat_map(|t| t.map(f64::to_bits)).collect();
    assert_eq!(ta, tb);
    // A different seed gives different tasks.
    let mut c = engine(Config { seed: 100, ..config });
    run(&mut c, 1, synthetic_score);
    assert_ne!(c.next_tasks(1).unwrap(), engine_tasks_at(config, 1).as_slice());
}

fn engine_tasks_at(config: Config, epoch: u32) -> Vec<Point> {
    let mut e = engine(config);
    run(&mut e, epoch, synthetic_score);
    e.next_tasks(epoch).unwrap().to_vec()
}

#[test]
fn golden_tasks_pin_the_generator_and_the_sampler_across_platforms() {
    // The first two epoch-1 tasks of the paper's velocity setting, seed 0, as bits.
    // A change here means runs are no longer reproducible across versions.
    let tasks = engine_tasks_at(Config::paper_velocity(), 1);
    let bits: Vec<u64> = tasks[..2].iter().map(|t| t[0].to_bits()).collect();
    assert_eq!(bits, GOLDEN);
}

const GOLDEN: [u64; 2] = [0x3fa9669a860d99eb, 0x3fc677cf979a2b74];

/// FNV-1a over the bits of every task `config`'s engine draws in 80 epochs,
/// scored by a rugged function of difficulty built from exact IEEE operations
/// only (no libm), so the fingerprint is the same on every platform. 80 epochs
/// of N_epoch 60 take Approach I through all its expansions and past them.
fn draws_fingerprint(config: Config) -> u64 {
    let mut e = engine(Config { n_epoch: 60, ..config });
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for epoch in 0..80 {
        let tasks = e.next_tasks(epoch).unwrap().to_vec();
        // Two coordinates per task, as tasks had when these were pinned (the third is 0).
        for bits in tasks.iter().flat_map(|t| t[..2].iter().map(|x| x.to_bits())) {
            for byte in bits.to_le_bytes() {
                hash = (hash ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        let scores: Vec<f64> = tasks
            .iter()
            .map(|&t| {
                let d = e.space().difficulty(t);
                -10.0 * d - 1.0 + 6.0 * ((7.0 * d) % 1.0)
            })
            .collect();
        e.record(epoch, &tasks, &scores).unwrap();
    }
    hash
}

#[test]
fn every_strategy_draws_the_same_tasks_as_when_runs_were_committed() {
    // A resumed campaign continues from a snapshot: if any strategy's draws changed
    // (the sampler, the spline, the schedule, the generator), committed runs
    // could no longer be continued or reproduced. So every strategy in every kind
    // of space is pinned by a fingerprint of 80 epochs of draws. A change that
    // means to change the draws updates these, and its commit says why.
    let spaces = [
        ("one-sided 1D", Config::paper_velocity()),
        ("symmetric 1D", Config { kind: SpaceKind::Symmetric1D, tau_min: -3.0, ..Config::paper_velocity() }),
        ("2D", Config::paper_navigation(0.5)),
    ];
    let strategies = [Strategy::Uniform, Strategy::Approach1, Strategy::Approach2, Strategy::RmrlGts];
    let mut found = Vec::new();
    for (space, config) in spaces {
        for strategy in strategies {
            found.push((space, strategy, draws_fingerprint(Config { strategy, ..config })));
        }
    }
    let expected: Vec<u64> = FINGERPRINTS.to_vec();
    let got: Vec<u64> = found.iter().map(|f| f.2).collect();
    assert_eq!(got, expected, "draws changed: {found:x?}");
}

/// By space (one-sided 1D, symmetric 1D, 2D), then strategy (uniform, I, II, RMRL-GTS).
const FINGERPRINTS: [u64; 12] = [
    0xca6cd9cab92d9603,
    0xcf1fbc1632349f4b,
    0xa57016533cc60665,
    0xbe5393536f47a026,
    0x1b4f8c6786685428,
    0x89cf74a2df33a097,
    0x07edddaf6a1b4117,
    0x09eb37f6318200af,
    0x2e1717b0652c6f1d,
    0x639df6b199e0c1e4,
    0xe93887590766707f,
    0x5fcf65b1a0328eaa,
];

/// Kolmogorov–Smirnov D of `u` against U(0, 1); the 1e-4 critical value is 1.95 / √n.
fn assert_uniform(mut u: Vec<f64>, what: &str) {
    assert!(u.iter().all(|x| (0.0..=1.0).contains(x)), "{what}: a position outside its piece");
    u.sort_by(f64::total_cmp);
    let n = u.len() as f64;
    let d = u.iter().enumerate().map(|(i, &x)| ((i + 1) as f64 / n - x).max(x - i as f64 / n)).fold(0.0, f64::max);
    assert!(d < 1.95 / n.sqrt(), "{what}: KS D = {d} over {n} draws");
}

/// Epoch-0 scores that put τ_mean on the grid task `target`: it and `twin` score 0
/// (a tie of equal difficulty), every other task ±1 in turn, so the mean is exactly 0.
fn epoch_zero_with_tau_mean_at(e: &mut Engine, target: usize, twin: usize) -> (Vec<Point>, Vec<f64>) {
    let tasks = e.next_tasks(0).unwrap().to_vec();
    let mut sign = 1.0;
    let scores = (0..tasks.len())
        .map(|j| {
            if j == target || j == twin {
                0.0
            } else {
                sign = -sign;
                sign
            }
        })
        .collect();
    (tasks, scores)
}

/// Engines over `seeds` that share the epoch-0 records putting τ_mean on grid task `target`.
fn thin_engines(config: Config, target: usize, twin: usize, seeds: u64) -> Vec<Engine> {
    (0..seeds)
        .map(|seed| {
            let mut e = engine(Config { seed, ..config });
            let (tasks, scores) = epoch_zero_with_tau_mean_at(&mut e, target, twin);
            e.record(0, &tasks, &scores).unwrap();
            e
        })
        .collect()
}

#[test]
fn a_middle_region_inside_one_bin_gets_its_quota_inside_its_bounds_1d() {
    // [0, 3], N 31: the grid is τ_j = 0.1·j; τ_mean = τ_29 = 2.9, so T_middle =
    // [2.9, 2.925), a quarter of bin 29 and no bin centre. Engine v1 drew nothing there.
    for strategy in [Strategy::Approach1, Strategy::RmrlGts] {
        let config = Config { strategy, weight_mode: WeightMode::WeightedMean, tasks_per_epoch: 31, ..Config::paper_velocity() };
        let mut engines = thin_engines(config, 29, 29, ENGINES);
        let r = engines[0].regions().unwrap();
        assert!((r.m1 - 2.9).abs() < 1e-12 && (r.m2 - 2.925).abs() < 1e-12, "{r:?}");
        let mut positions = Vec::new();
        for e in &mut engines {
            let tasks = e.next_tasks(1).unwrap().to_vec();
            for t in &tasks[15..] {
                let d = e.space().difficulty(*t);
                assert!(r.m1 <= d && d < r.m2, "{strategy:?}: T_middle draw at {d}");
                positions.push((d - r.m1) / (r.m2 - r.m1));
            }
            assert!(tasks[..15].iter().all(|t| e.space().difficulty(*t) < r.m1));
        }
        assert_uniform(positions, &format!("{strategy:?} thin T_middle"));
    }
}

#[test]
fn a_middle_shell_narrower_than_a_bin_gets_its_quota_every_epoch_2d() {
    // [−0.5, 0.5]², the 4 × 5 epoch-0 grid; grid tasks 0 and 4 sit at x = ∓0.4
    // (difficulty 0.4) and score 0, so τ_mean = 0.4 and T_middle = [0.4, 0.425):
    // a shell 0.025 wide inside the outer ring of bins, holding no bin centre.
    for mode in [WeightMode::Paper, WeightMode::WeightedMean] {
        let config = Config { weight_mode: mode, ..Config::paper_navigation(0.5) };
        let mut engines = thin_engines(config, 4, 0, ENGINES);
        let r = engines[0].regions().unwrap();
        assert_eq!((engines[0].tau_mean().unwrap(), r.m1), (0.4, 0.4));
        assert!((r.m2 - 0.425).abs() < 1e-15);
        // The engine's restricted p is the independent model's p(b)·|b ∩ shell|/|b|.
        let expected = priority_distribution(&engines[0], Some(Region::Middle));
        let reported = probabilities(&engines[0], Some(Region::Middle));
        for (b, (x, y)) in expected.iter().zip(&reported).enumerate() {
            assert!((x - y).abs() < 1e-12, "{mode:?} bin {b}: {x} vs {y}");
        }
        // Bins against weight·|b ∩ pool|; positions uniform inside b ∩ pool, which here is
        // the rectangle b ∩ [−m2, m2]² (the inner square's edges are bin edges).
        let mut counts = vec![0u64; 100];
        let mut positions = Vec::new();
        for e in &mut engines {
            let tasks = e.next_tasks(1).unwrap().to_vec();
            for t in &tasks[10..] {
                let d = e.space().difficulty(*t);
                assert!(r.m1 <= d && d < r.m2, "{mode:?}: T_middle draw {t:?} at {d}");
                let b = e.space().bin_of(*t);
                counts[b] += 1;
                let (nx, _) = e.space().shape();
                for (x, k) in [(t[0], b % nx), (t[1], b / nx)] {
                    let (a, c) = axis_bin(e, k, nx);
                    let (a, c) = (a.max(-r.m2), c.min(r.m2));
                    positions.push((x - a) / (c - a));
                }
            }
        }
        assert_chi_square(&counts, &expected, &format!("{mode:?} thin shell bins"));
        assert_uniform(positions, &format!("{mode:?} thin shell positions"));
    }
    // One run over the first half of N_epoch: T_middle's full quota at every epoch.
    let mut e = thin_engines(Config::paper_navigation(0.5), 4, 0, 1).remove(0);
    for epoch in 1..100 {
        let tasks = e.next_tasks(epoch).unwrap().to_vec();
        let r = e.regions().unwrap();
        let middle = tasks.iter().filter(|&&t| e.region_of(t) == Region::Middle).count();
        assert_eq!(middle, 10, "epoch {epoch}");
        assert!(tasks[10..].iter().all(|&t| (r.m1..r.m2).contains(&e.space().difficulty(t))), "epoch {epoch}");
        let scores: Vec<f64> = tasks.iter().map(|&t| synthetic_score(&e, t)).collect();
        e.record(epoch, &tasks, &scores).unwrap();
    }
}

#[test]
fn uniform_draws_from_a_shell_follow_its_area_law() {
    // Approach I on [−1, 1]²: T_middle = [m1, m2) with edges off the bin grid, so
    // corner bins hold L-shaped pieces. Uniform over the shell, P(d < s) =
    // (s² − m1²)/(m2² − m1²); and the bins follow |b ∩ shell|.
    let config = Config { strategy: Strategy::Approach1, ..Config::paper_navigation(1.0) };
    let mut engines = engines_at(config, 1);
    let r = engines[0].regions().unwrap();
    assert!(((r.m1 * 10.0).fract().abs() > 1e-6) || ((r.m2 * 10.0).fract().abs() > 1e-6), "{r:?}");
    let expected = area_distribution(&engines[0], Some(Region::Middle));
    let mut counts = vec![0u64; expected.len()];
    let mut cdf = Vec::new();
    for e in &mut engines {
        let space = *e.space();
        for &t in &e.next_tasks(1).unwrap()[10..] {
            counts[space.bin_of(t)] += 1;
            let d = space.difficulty(t);
            cdf.push((d * d - r.m1 * r.m1) / (r.m2 * r.m2 - r.m1 * r.m1));
        }
    }
    assert_chi_square(&counts, &expected, "approach1 shell bins");
    assert_uniform(cdf, "approach1 shell difficulty");
}

#[test]
fn a_region_without_p_mass_is_drawn_uniformly_over_its_measure() {
    // [0, 3], N 31, weighted mean: bins 0–14 score −1 and 15–29 score 0, so f̄ = 1 and
    // p = 0 on all of T_middle = [1.5, 1.875). Its draws follow its measure: bins 15, 16,
    // 17 whole and three quarters of bin 18.
    let config = Config { weight_mode: WeightMode::WeightedMean, tasks_per_epoch: 31, ..Config::paper_velocity() };
    let mut engines: Vec<Engine> = (0..ENGINES)
        .map(|seed| {
            let mut e = engine(Config { seed, ..config });
            let tasks = e.next_tasks(0).unwrap().to_vec();
            let scores: Vec<f64> = (0..31).map(|j| if j < 15 { -1.0 } else { 0.0 }).collect();
            e.record(0, &tasks, &scores).unwrap();
            e
        })
        .collect();
    let r = engines[0].regions().unwrap();
    assert!((r.m1 - 1.5).abs() < 1e-12 && (r.m2 - 1.875).abs() < 1e-12);
    assert!(f_bar(&engines[0])[15..].iter().all(|&v| v == 1.0));
    let mut expected = vec![0.0; 30];
    expected[15..19].copy_from_slice(&[0.1 / 0.375, 0.1 / 0.375, 0.1 / 0.375, 0.075 / 0.375]);
    let reported = probabilities(&engines[0], Some(Region::Middle));
    assert!(reported.iter().zip(&expected).all(|(a, b)| (a - b).abs() < 1e-9), "{reported:?}");
    let counts = bin_counts(&mut engines, 1, 15..31);
    assert_chi_square(&counts, &expected, "zero p-mass T_middle");
}

#[test]
fn consecutive_seeds_give_independent_first_tasks() {
    // Seeds 0..4000, uniform strategy, the first four tasks as u = τ/3: each falls in
    // 20 equal cells uniformly, and the pairs (u_s, u_{s+1}) of consecutive seeds fill
    // a 10 × 10 grid uniformly, as independent draws do. Seeding PCG with the seed
    // itself (engine v1) fails the pair test (χ² ≈ 200 on 99 dof at stream position 1).
    let seeds = 4000u64;
    let config = Config { strategy: Strategy::Uniform, ..Config::paper_velocity() };
    let firsts: Vec<Vec<f64>> =
        (0..seeds).map(|seed| engine(Config { seed, ..config }).next_tasks(0).unwrap()[..4].iter().map(|t| t[0] / 3.0).collect()).collect();
    let cell = |u: f64, k: usize| ((u * k as f64) as usize).min(k - 1);
    for position in 0..4 {
        let mut marginal = vec![0u64; 20];
        for f in &firsts {
            marginal[cell(f[position], 20)] += 1;
        }
        assert_chi_square(&marginal, &[1.0 / 20.0; 20], &format!("task {position} over seeds"));
        let mut pairs = vec![0u64; 100];
        for w in firsts.windows(2) {
            pairs[cell(w[0][position], 10) * 10 + cell(w[1][position], 10)] += 1;
        }
        assert_chi_square(&pairs, &[1.0 / 100.0; 100], &format!("task {position}, consecutive seeds as pairs"));
    }
}
