//! SPEC §2 Edges and §5 normalisation: where a coordinate lands, and what equal
//! scores give. Values worked by hand.

mod common;
use common::*;
use rmrl_gts_core::{Config, Engine, SpaceKind, Strategy, WeightMode};

/// The double nearest the decimal `tenths / 10`, as a user's grid writes it:
/// IEEE division of two exact integers rounds correctly.
fn decimal(tenths: i64) -> f64 {
    tenths as f64 / 10.0
}

#[test]
fn decimal_grid_points_on_edges_land_in_the_bin_that_starts_there() {
    assert_eq!((decimal(3), decimal(-4), decimal(-15)), (0.3, -0.4, -1.5));
    for (lo, hi) in [(0, 30), (-10, 10)] {
        let kind = if lo < 0 { SpaceKind::Symmetric1D } else { SpaceKind::OneSided1D };
        let e = engine(Config { kind, tau_min: lo as f64 / 10.0, tau_max: hi as f64 / 10.0, ..Config::paper_velocity() });
        let n = (hi - lo) as usize;
        assert_eq!(e.space().shape(), (n, 1));
        for k in 0..n {
            let x = decimal(lo + k as i64);
            assert_eq!(e.space().bin_of([x, 0.0, 0.0]), k, "{x} on [{lo}, {hi}]/10");
        }
        // The upper end belongs to the last bin, closed at hi.
        assert_eq!(e.space().bin_of([hi as f64 / 10.0, 0.0, 0.0]), n - 1);
    }
    // 0.3 with w = 0.1 is in [0.3, 0.4), and −0.4 in [−0.5, 0.5] is in bin 1.
    assert_eq!(engine(Config::paper_velocity()).space().bin_of([0.3, 0.0, 0.0]), 3);
    let nav = engine(Config::paper_navigation(0.5));
    assert_eq!(nav.space().bin_of([-0.4, -0.5, 0.0]), 1);
    let nav2 = engine(Config::paper_navigation(2.0));
    assert_eq!(nav2.space().shape(), (40, 40));
    for ky in 0..40 {
        for kx in 0..40 {
            let t = [decimal(kx as i64 - 20), decimal(ky as i64 - 20), 0.0];
            assert_eq!(nav2.space().bin_of(t), ky * 40 + kx, "{t:?}");
        }
    }
}

#[test]
fn a_point_just_below_an_edge_counts_as_on_it_within_epsilon_only() {
    let e = engine(Config::paper_velocity());
    assert_eq!(e.space().bin_of([0.3 - 0.5e-10, 0.0, 0.0]), 3, "within 1e-9 bin widths: on the edge");
    assert_eq!(e.space().bin_of([0.3 - 1e-8, 0.0, 0.0]), 2, "further below: the bin before");
}

#[test]
fn bin_counts_forgive_the_rounding_of_the_division() {
    let count = |tau_max: f64, bin_width: f64| engine(Config { tau_max, bin_width, ..Config::paper_velocity() }).space().shape().0;
    assert_eq!(count(3.0, 0.1), 30);
    assert_eq!(count(0.3, 0.1), 3); // 0.3 / 0.1 = 2.9999999999999996
    assert_eq!(count(0.7, 0.1), 7); // 0.7 / 0.1 = 6.999999999999999
    assert_eq!(count(2.95, 0.1), 30); // the last bin is half as wide
    assert_eq!(count(0.05, 0.1), 1);
}

#[test]
fn the_epoch_zero_navigation_grid_lands_in_the_bins_a_person_expects() {
    // 4 × 5 cell centres over [−0.5, 0.5]²: columns x = −0.4, −0.2, 0, 0.2, 0.4 start
    // bins 1, 3, 5, 7, 9; rows y = ∓0.375, ∓0.125 lie inside bins 1, 3, 6, 8.
    let mut e = engine(Config::paper_navigation(0.5));
    let tasks = e.next_tasks(0).unwrap().to_vec();
    let columns: Vec<usize> = tasks[..5].iter().map(|&t| e.space().bin_of(t) % 10).collect();
    assert_eq!(columns, [1, 3, 5, 7, 9]);
    let rows: Vec<usize> = tasks.iter().step_by(5).map(|&t| e.space().bin_of(t) / 10).collect();
    assert_eq!(rows, [1, 3, 6, 8]);
}

fn assert_uniform_p(e: &Engine, what: &str) {
    let n = e.space().bin_count();
    assert!(f_bar(e).iter().all(|&v| v == 0.0), "{what}: f̄ {:?}", f_bar(e));
    let mut p = vec![0.0; n];
    e.probabilities(None, &mut p).unwrap();
    assert!(p.iter().all(|&x| x == p[0]), "{what}: p {p:?}");
    assert!((p[0] * n as f64 - 1.0).abs() < 1e-12, "{what}");
}

#[test]
fn equal_scores_give_a_uniform_p() {
    // The case: [0, 1], w 0.1, Approach II, weighted mean; two records of 0.1
    // at the ends. The spline between them must be exactly 0.1, not an ulp off.
    let config = Config { strategy: Strategy::Approach2, weight_mode: WeightMode::WeightedMean, tau_max: 1.0, ..Config::paper_velocity() };
    let mut e = engine(config);
    e.next_tasks(0).unwrap();
    e.record(0, &[[0.05, 0.0, 0.0], [0.95, 0.0, 0.0]], &[0.1, 0.1]).unwrap();
    assert!(e.f().iter().all(|&v| v == 0.1));
    assert_uniform_p(&e, "two equal records on [0, 1]");
    // Every epoch-0 score equal in the navigation box, both weightings; and scores
    // spread by a few ulps only.
    for mode in [WeightMode::Paper, WeightMode::WeightedMean] {
        for spread in [0u64, 3] {
            let mut e = engine(Config { weight_mode: mode, ..Config::paper_navigation(0.5) });
            let tasks = e.next_tasks(0).unwrap().to_vec();
            let scores: Vec<f64> = (0..20).map(|j| f64::from_bits((-37.3f64).to_bits() + j as u64 % (spread + 1))).collect();
            e.record(0, &tasks, &scores).unwrap();
            assert_uniform_p(&e, &format!("{mode:?}, spread {spread} ulps"));
            // And in 1D, with records in a few bins only (the spline fills the rest).
            let mut e = engine(Config { weight_mode: mode, tasks_per_epoch: 7, ..Config::paper_velocity() });
            let tasks = e.next_tasks(0).unwrap().to_vec();
            e.record(0, &tasks, &scores[..7]).unwrap();
            assert_uniform_p(&e, &format!("1D {mode:?}, spread {spread} ulps"));
        }
    }
}

#[test]
fn the_maximum_normalises_to_exactly_one_and_its_p_to_zero() {
    // [0, 2.95], weighted mean, one record per bin, scores −1/3 · k: f̄ = k / 29 by
    // division, so the top bin's f̄ is 1.0 exactly and its p 0.0 exactly.
    let config = Config { weight_mode: WeightMode::WeightedMean, strategy: Strategy::Approach2, tau_max: 2.95, ..Config::paper_velocity() };
    let mut e = engine(config);
    e.next_tasks(0).unwrap();
    let tasks: Vec<[f64; 3]> = (0..30).map(|b| e.space().centre(b)).collect();
    let scores: Vec<f64> = (0..30).map(|k| k as f64 / 3.0).collect();
    e.record(0, &tasks, &scores).unwrap();
    assert_eq!(f_bar(&e)[29], 1.0);
    assert_eq!(f_bar(&e)[0], 0.0);
    let mut p = vec![0.0; 30];
    e.probabilities(None, &mut p).unwrap();
    assert_eq!(p[29], 0.0);
    // Σ(1 − k/29) over k = 0..29 = 15: p(0) = 1/15.
    assert!((p[0] - 1.0 / 15.0).abs() < 1e-15);
}
