//! Approach I's schedule, worked by hand for the paper's setting (SPEC §4).

mod common;
use common::*;
use rmrl_gts_core::{Config, Engine, Error, Region, Schedule, Strategy};

/// N 31 on [0, 3]: the epoch-0 grid is τ_j = 0.1·j, and scores −j have the
/// exact mean −15, so τ_mean = τ_15 = 1.5.
fn paper_setting() -> Engine {
    let mut e = engine(Config { tasks_per_epoch: 31, ..Config::paper_velocity() });
    let tasks = e.next_tasks(0).unwrap().to_vec();
    for (j, t) in tasks.iter().enumerate() {
        assert!((t[0] - 0.1 * j as f64).abs() < 1e-12);
    }
    let scores: Vec<f64> = (0..31).map(|j| -(j as f64)).collect();
    e.record(0, &tasks, &scores).unwrap();
    e
}

#[test]
fn n_batch_and_first_expansion_for_the_paper_setting() {
    let c = Config::paper_velocity();
    assert_eq!(Schedule::n_batch(&c), 10);
    assert_eq!(Schedule::first_expansion_epoch(&c), 100);
    // round(0.5·N_epoch / n_interval), never below 1; odd N_epoch starts at ⌈N/2⌉.
    assert_eq!(Schedule::n_batch(&Config { n_epoch: 1000, ..c }), 50);
    assert_eq!(Schedule::n_batch(&Config { n_epoch: 10, n_interval: 20, ..c }), 1);
    assert_eq!(Schedule::n_batch(&Config { n_epoch: 30, ..c }), 2); // round(1.5)
    assert_eq!(Schedule::first_expansion_epoch(&Config { n_epoch: 7, ..c }), 4);
}

#[test]
fn tau_mean_and_regions_before_and_after_each_expansion() {
    let mut e = paper_setting();
    assert_eq!(e.tau_mean().unwrap(), 1.5);
    // dτ = (3 − 1.5) / 10 = 0.15; m2 = 1.5 + 0.25·1.5 = 1.875.
    let r = e.regions().unwrap();
    assert_eq!((r.m1, r.m2, r.expansions), (1.5, 1.875, 0));
    let mut expected = (1.5, 1.875);
    for epoch in 1..200u32 {
        let tasks = e.next_tasks(epoch).unwrap().to_vec();
        let r = e.regions().unwrap();
        if r.expansions == 8 {
            // m2 = 3.075 ≥ 3: T_middle = [2.925, 3] takes d_max, T_difficult is empty.
            assert_eq!(r.classify(3.0), Region::Middle);
            assert_eq!(e.region_of(e.space().centre(29)), Region::Middle);
            assert_eq!(e.region_of(e.space().centre(28)), Region::Easy);
        }
        if epoch >= 100 && (epoch - 100) % 10 == 0 {
            let k = (epoch - 100) / 10 + 1;
            expected = (1.875 + 0.15 * (k - 1) as f64, 1.875 + 0.15 * k as f64);
            assert_eq!(r.expansions, k, "expansion at epoch {epoch}");
        }
        assert!((r.m1 - expected.0).abs() < 1e-12, "epoch {epoch}: m1 {}", r.m1);
        assert!((r.m2 - expected.1).abs() < 1e-12, "epoch {epoch}: m2 {}", r.m2);
        let scores = vec![-1.0; tasks.len()];
        e.record(epoch, &tasks, &scores).unwrap();
    }
    // Ten expansions: m2 = 1.875 + 1.5 = 3.375 and m1 = 3.225, both past d_max = 3:
    // the whole box is T_easy (T_middle's quota moves there, SPEC §3).
    let r = e.regions().unwrap();
    assert_eq!(r.expansions, 10);
    assert!((r.m1 - 3.225).abs() < 1e-12 && (r.m2 - 3.375).abs() < 1e-12);
    assert!((0..30).all(|b| e.region_of(e.space().centre(b)) == Region::Easy));
    // Epochs past N_epoch keep the final regions.
    let tasks = e.next_tasks(200).unwrap().to_vec();
    assert_eq!(e.regions().unwrap().expansions, 10);
    e.record(200, &tasks, &vec![0.0; tasks.len()]).unwrap();
}

#[test]
fn classification_follows_the_half_open_intervals() {
    let e = paper_setting();
    let r = e.regions().unwrap();
    assert_eq!(r.classify(1.4999), Region::Easy);
    assert_eq!(r.classify(1.5), Region::Middle);
    assert_eq!(r.classify(1.8749), Region::Middle);
    assert_eq!(r.classify(1.875), Region::Difficult);
    assert_eq!(r.classify(3.0), Region::Difficult);
    // Bin 14 (centre 1.45) is easy, bin 15 (1.55) middle, bin 19 (1.95) difficult.
    assert_eq!(e.region_of(e.space().centre(14)), Region::Easy);
    assert_eq!(e.region_of(e.space().centre(15)), Region::Middle);
    assert_eq!(e.region_of(e.space().centre(18)), Region::Middle);
    assert_eq!(e.region_of(e.space().centre(19)), Region::Difficult);
}

#[test]
fn tau_mean_ties_go_to_the_easier_task() {
    // Tasks 0, 1, 2, 3 with scores 0, −1, −2, −3: mean −1.5 is equally close to
    // τ = 1 and τ = 2.
    let mut e = engine(Config { tasks_per_epoch: 4, ..Config::paper_velocity() });
    let tasks = e.next_tasks(0).unwrap().to_vec();
    assert_eq!(tasks.iter().map(|t| t[0]).collect::<Vec<_>>(), vec![0.0, 1.0, 2.0, 3.0]);
    e.record(0, &tasks, &[0.0, -1.0, -2.0, -3.0]).unwrap();
    assert_eq!(e.tau_mean().unwrap(), 1.0);
}

#[test]
fn symmetric_and_two_dimensional_spaces_use_the_difficulty_of_the_task() {
    // 2D grid 4 × 5 over [−0.5, 0.5]²; score = −difficulty·10: the mean is matched by some
    // grid cell, and τ_mean is that cell's Chebyshev radius.
    let mut e = engine(Config::paper_navigation(0.5));
    let tasks = e.next_tasks(0).unwrap().to_vec();
    let scores: Vec<f64> = tasks.iter().map(|&t| synthetic_score(&e, t)).collect();
    e.record(0, &tasks, &scores).unwrap();
    let mean = scores.iter().sum::<f64>() / scores.len() as f64;
    let closest = tasks
        .iter()
        .zip(&scores)
        .map(|(t, s)| ((s - mean).abs(), e.space().difficulty(*t)))
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 || (b.0 == a.0 && b.1 < a.1) { b } else { a });
    assert_eq!(e.tau_mean().unwrap(), closest.1);
}

#[test]
fn strategies_without_approach_one_report_no_regions() {
    for strategy in [Strategy::Uniform, Strategy::Approach2] {
        let mut e = engine(Config { strategy, ..Config::paper_velocity() });
        run(&mut e, 3, synthetic_score);
        assert_eq!(e.regions(), Err(Error::NoRegions));
        assert!((0..30).all(|b| e.region_of(e.space().centre(b)) == Region::Easy));
    }
    let e = engine(Config::paper_velocity());
    assert_eq!(e.regions(), Err(Error::NoRegions), "before epoch 0 is recorded");
}
