//! Seconds per meta-iteration at SPEC §7's full default 2D-navigation config
//! (20 tasks × 20 episodes × 100 steps), split into sampling, inner step,
//! meta-gradient, CG and line search. Medians over the measured epochs.
//!
//! Run: cargo run --release -p rmrl-gts-trainer --bin rmrl-gts-bench [-- EPOCHS]

use rmrl_gts_trainer::run::RunConfig;
use rmrl_gts_trainer::trainer::{EpochRecord, State, run_epoch};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let epochs: u32 = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(5);
    let config = RunConfig::default();
    let (mut state, mut engine) = State::new(config.clone()).expect("default config is valid");
    let mut records: Vec<EpochRecord> = Vec::new();
    // Epoch 0 warms caches and the thread pool; it is not measured.
    for _ in 0..=epochs {
        let (_, r) = run_epoch(&mut state, &mut engine).expect("epoch");
        records.push(r);
    }
    let measured = &records[1..];
    let part = |f: fn(&EpochRecord) -> f64| median(measured.iter().map(f).collect());
    let parts = [
        ("sampling", part(|r| r.sampling_s)),
        ("inner step", part(|r| r.inner_s)),
        ("meta-gradient", part(|r| r.meta_gradient_s)),
        ("conjugate gradient", part(|r| r.cg_s)),
        ("line search", part(|r| r.line_search_s)),
    ];
    let total = part(|r| r.sampling_s + r.inner_s + r.meta_gradient_s + r.cg_s + r.line_search_s);
    println!(
        "2D navigation, {} tasks x {} episodes x {} steps, {} threads, median of {} epochs:",
        config.tasks,
        config.episodes,
        config.horizon,
        rayon::current_num_threads(),
        measured.len()
    );
    for (name, s) in parts {
        println!("  {name:<20} {s:>8.3} s");
    }
    println!("  {:<20} {total:>8.3} s per meta-iteration", "total");
    println!("  pytorch-maml-rl, same config, this machine kind: 8.1 s  ->  {:.1}x", 8.1 / total);
}
