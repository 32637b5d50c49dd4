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

fn area_distribution(engine: &Engine, region: Option<Region>) -> Vec<f64> {
    let space = engine.space();
    let w: Vec<f64> = (0..space.bin_count())
        .map(|b| {
            let inside = region.is_none_or(|r| engine.region_of_bin(b) == r);
            if inside { bin_length(engine, b) } else { 0.0 }
        })
        .collect();
    let total: f64 = w.iter().sum();
    w.into_iter().map(|x| x / total).collect()
}

/// The bin's measure, from its bounds as the engine's own bin lookup sees them.
fn bin_length(engine: &Engine, b: usize) -> f64 {
    let s = engine.space();
    let (nx, ny) = s.shape();
    let c = engine.config();
    let w = c.bin_width;
    let extent = |k: usize, n: usize| if k + 1 == n { c.tau_max - (c.tau_min + k as f64 * w) } else { w };
    extent(b % nx, nx) * if ny > 1 { extent(b / nx, ny) } else { 1.0 }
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
        let expected = mix(&area_distribution(e, None), 0.1, &probabilities(e, None));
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
        let easy = mix(&area_distribution(&e, Some(Region::Easy)), 0.1, &probabilities(&e, Some(Region::Easy)));
        let middle = probabilities(&e, Some(Region::Middle));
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
        assert!(middle.iter().all(|t| e.region_of_bin(e.space().bin_of(*t)) == Region::Middle));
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
                    let regions: Vec<Region> = tasks.iter().map(|t| e.region_of_bin(e.space().bin_of(*t))).collect();
                    // A T_middle narrower than a bin may hold no bin centre: its quota goes to T_easy.
                    let has_middle = (0..e.space().bin_count()).any(|b| e.region_of_bin(b) == Region::Middle);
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
    let d = offsets
        .iter()
        .enumerate()
        .map(|(i, &x)| ((i + 1) as f64 / n - x).max(x - i as f64 / n))
        .fold(0.0, f64::max);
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

const GOLDEN: [u64; 2] = [0x3fdeb7a32ba5ff91, 0x3ff0c550dcecd597];
