//! Seconds per meta-iteration at SPEC §7's full default config, split into its
//! parts (medians over the measured epochs; the first epoch only warms up).
//! For the MuJoCo benchmarks it first measures env steps per second on one core
//! against a bare mj_step loop on the same model, in the same run.
//!
//! Run: `cargo run --release -p rmrl-gts-trainer [--features mujoco] --bin rmrl-gts-bench -- [ENV] [EPOCHS]`
//! ENV: navigation (default), halfcheetah-vel, ant-vel.
//!
//! It prints the numerics path it ran (`RMRL_GTS_SIMD` forces one) and the CPU.
//! `-- products` instead times the policy's batch products alone on one core
//! (minimum and median of many calls): the numbers to compare two builds by,
//! since a single call's minimum hardly moves with the VM's load.

use clap::ValueEnum;
use rmrl_gts_trainer::algorithm::env::EnvKind;
use rmrl_gts_trainer::numerics::simd::{SimdPath, cpu_model};
use rmrl_gts_trainer::train::config::RunConfig;
use rmrl_gts_trainer::train::state::{EpochTiming, State, run_epoch};

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[cfg(feature = "mujoco")]
fn physics_throughput(kind: EnvKind) {
    use rmrl_gts_core::Pcg32;
    use rmrl_gts_trainer::algorithm::env::Env;
    use rmrl_gts_trainer::algorithm::env::velocity::{FRAME_SKIP, Robot, Velocity};
    use std::time::Instant;
    let robot = if kind == EnvKind::AntVel { Robot::Ant } else { Robot::HalfCheetah };
    let (rounds, steps) = (9, if robot == Robot::Ant { 500 } else { 3_000 });
    let mut rng = Pcg32::new(1, 1);
    let mut obs = vec![0.0; robot.obs_dim()];
    let actions: Vec<Vec<f64>> = (0..steps).map(|_| (0..robot.act_dim()).map(|_| 20.0 * rng.next_unit() - 10.0).collect()).collect();
    let mut env = Velocity::new(robot, 1.0).unwrap();
    env.reset(&mut rng, &mut obs);
    let mut data = mujoco_rs::prelude::MjData::new(robot.model().unwrap());
    // The two loops alternate in rounds, so a change of the VM's speed hits both.
    let (mut env_rates, mut bare_rates, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rounds {
        // Env loop: 5 mj_steps + observation + reward (+ mj_rnePostConstraint for Ant), resets on done.
        let clock = Instant::now();
        for a in &actions {
            if env.step(a, &mut obs).1 {
                env.reset(&mut rng, &mut obs);
            }
        }
        let env_rate = steps as f64 / clock.elapsed().as_secs_f64();
        // Bare physics: the same number of mj_steps with the same controls.
        let clock = Instant::now();
        for a in &actions {
            for (c, x) in data.ctrl_mut().iter_mut().zip(a) {
                *c = x / 10.0;
            }
            for _ in 0..FRAME_SKIP {
                data.step();
            }
        }
        let bare_rate = (steps * FRAME_SKIP) as f64 / clock.elapsed().as_secs_f64();
        ratios.push(bare_rate / FRAME_SKIP as f64 / env_rate);
        env_rates.push(env_rate);
        bare_rates.push(bare_rate);
    }
    let (env_rate, bare_rate, ratio) = (median(env_rates), median(bare_rates), median(ratios));
    println!("{} physics, one core, medians of {rounds} alternating rounds:", kind.label());
    println!("  bare mj_step          {bare_rate:>10.0} steps/s  ({:.0} env-step equivalents/s)", bare_rate / FRAME_SKIP as f64);
    println!("  env step (5 mj_step)  {env_rate:>10.0} steps/s  -> {ratio:.3}x the bare physics time (target <= 1.25)");
}

/// One core, synthetic batches of the two shapes that matter: 2D navigation's
/// 2-64-64-2 net on 20 × 100 rows and HalfCheetah's 20-64-64-6 on 20 × 200.
fn products() {
    use rmrl_gts_core::Pcg32;
    use rmrl_gts_trainer::algorithm::policy::{KlBatch, Linearisation, Objective, Policy, Scratch};
    use rmrl_gts_trainer::numerics::linalg::{Mat, Real, gemm};
    use std::hint::black_box;
    use std::time::Instant;
    fn time(name: &str, reps: usize, mut f: impl FnMut()) {
        let mut samples: Vec<f64> = (0..reps)
            .map(|_| {
                let clock = Instant::now();
                f();
                clock.elapsed().as_secs_f64() * 1e6
            })
            .collect();
        samples.sort_by(f64::total_cmp);
        println!("  {name:<22} min {:>8.1} us   median {:>8.1} us", samples[0], samples[reps / 2]);
    }
    for (label, obs_dim, act_dim, rows) in [("2D navigation", 2, 2, 2000), ("HalfCheetah-Vel", 20, 6, 4000)] {
        let policy = Policy::new(obs_dim, &[64, 64], act_dim);
        let mut rng = Pcg32::new(7, 1);
        let mut uniform = |n: usize| -> Vec<Real> { (0..n).map(|_| (2.0 * rng.next_unit() - 1.0) as Real).collect() };
        let theta: Vec<Real> = policy.init(&mut Pcg32::new(3, 1));
        let obs = Mat::from_vec(rows, obs_dim, uniform(rows * obs_dim));
        let actions = Mat::from_vec(rows, act_dim, uniform(rows * act_dim));
        let (coeffs, v) = (uniform(rows), uniform(policy.param_count()));
        let obj = Objective { obs: &obs, actions: &actions, coeffs: &coeffs };
        let forward = policy.forward(&theta, &obs);
        let (_, backward) = policy.gradient_with_passes(&theta, obj, &forward);
        let cache = Some(policy.first_layer_cache(&obs, &forward, &backward));
        let plain = Linearisation { forward, backward, cache: None };
        let cached = Linearisation { cache, ..plain.clone() };
        let fwd = &plain.forward;
        let (mut s, mut out) = (Scratch::default(), vec![0.0; policy.param_count()]);
        println!("{label}: {obs_dim}-64-64-{act_dim} net, {rows} rows, one core:");
        let reps = 300;
        let (hidden, mut z) = (Mat::from_vec(rows, 64, uniform(rows * 64)), vec![0.0; rows * 64]);
        let w = Mat::from_vec(64, 64, uniform(64 * 64));
        time("gemm rows x 64 x 64", reps, || gemm(hidden.view(), w.view(), 0.0, black_box(&mut z)));
        let mut wz = vec![0.0; 64 * 64];
        time("gemm 64 x rows x 64", reps, || gemm(hidden.view().t(), hidden.view(), 0.0, black_box(&mut wz)));
        let narrow = Mat::from_vec(rows, act_dim, uniform(rows * act_dim));
        let w_out = Mat::from_vec(64, act_dim, uniform(64 * act_dim));
        time("gemm rows x act x 64", reps, || gemm(narrow.view(), w_out.view().t(), 0.0, black_box(&mut z)));
        time("forward", reps, || drop(black_box(policy.forward(&theta, &obs))));
        time("gradient", reps, || drop(black_box(policy.gradient(&theta, obj, fwd))));
        time("hvp", reps, || policy.hvp(&theta, obj, &plain, &v, &mut s, black_box(&mut out)));
        time("hvp, first-layer cache", reps, || policy.hvp(&theta, obj, &cached, &v, &mut s, black_box(&mut out)));
        let batch = KlBatch { obs: &obs, fwd, weights: &coeffs };
        time("kl_hessian_product", reps, || policy.kl_hessian_product(&theta, batch, &v, &mut s, black_box(&mut out)));
    }
}

fn main() {
    let path = SimdPath::init().unwrap_or_else(|e| {
        eprintln!("rmrl-gts-bench: {e}");
        std::process::exit(2);
    });
    println!(
        "numerics path: {} ({}); {}=baseline|avx2|avx512 forces one",
        path.name(),
        cpu_model(),
        rmrl_gts_trainer::numerics::simd::ENV_VAR
    );
    if let Some(note) = SimdPath::bits_warning() {
        println!("{note}");
    }
    if std::env::args().nth(1).as_deref() == Some("products") {
        return products();
    }
    let mut args = std::env::args().skip(1);
    let kind = match args.next().map(|a| EnvKind::from_str(&a, true)) {
        None => EnvKind::Navigation,
        Some(Ok(kind)) => kind,
        Some(Err(_)) => {
            eprintln!("usage: rmrl-gts-bench [navigation | halfcheetah-vel | ant-vel] [EPOCHS]\n       rmrl-gts-bench products");
            std::process::exit(2);
        }
    };
    let epochs: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(if kind.is_mujoco() { 2 } else { 5 }).max(1);
    #[cfg(feature = "mujoco")]
    if kind.is_mujoco() {
        physics_throughput(kind);
    }
    let config = RunConfig::for_env(kind);
    let mut state = State::new(config.clone()).unwrap_or_else(|e| panic!("{e}"));
    let mut records: Vec<EpochTiming> = Vec::new();
    for _ in 0..=epochs {
        records.push(run_epoch(&mut state).expect("epoch").timing);
    }
    let measured = &records[1..];
    let part = |f: fn(&EpochTiming) -> f64| median(measured.iter().map(f).collect());
    let total = part(EpochTiming::total_s);
    println!(
        "{}, {} tasks x {} episodes x {} steps, {} threads, median of {} epochs:",
        kind.label(),
        config.tasks,
        config.episodes,
        config.horizon,
        rayon::current_num_threads(),
        measured.len()
    );
    let rows = [
        ("sampling", part(|r| r.sampling_s)),
        ("  of which physics", part(|r| r.physics_s)),
        ("  of which policy", part(|r| r.sampling_s - r.physics_s)),
        ("inner step", part(|r| r.inner_s)),
        ("meta-gradient", part(|r| r.meta_gradient_s)),
        ("conjugate gradient", part(|r| r.cg_s)),
        ("line search", part(|r| r.line_search_s)),
    ];
    for (name, s) in rows {
        println!("  {name:<20} {s:>8.3} s");
    }
    println!("  {:<20} {total:>8.3} s per meta-iteration", "total");
    if kind.is_mujoco() {
        let physics = part(|r| r.physics_s);
        println!("  total / physics      {:>8.2}x (target <= 1.5)", total / physics);
    }
}
