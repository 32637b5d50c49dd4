//! Learning must be real: a small, seeded 2D-navigation run (8 tasks × 10
//! episodes × 100 steps, 12 epochs) through the same engine-driven loop users
//! run. Measured over seeds 0–3 for both strategies (release build, f32): the
//! last epoch's post-adaptation return beat its pre-adaptation return by 6.9 to
//! 21.5, and beat epoch 0's post-adaptation return by 81 to 169. The asserted
//! margins, 5 and 50, sit below the whole spread (seed 0, the one tested: 17.1
//! and 164 for uniform, 14.5 and 169 for rmrl_gts).

use rmrl_gts_core::Strategy;
use rmrl_gts_trainer::train::config::RunConfig;
use rmrl_gts_trainer::train::state::{Checkpoint, EpochRecord, State, run_epoch};

fn run(strategy: Strategy, seed: u64, epochs: u32) -> Vec<EpochRecord> {
    let config = RunConfig { strategy, tasks: 8, episodes: 10, epochs, seed, ..RunConfig::default() };
    let mut state = State::new(config).unwrap();
    (0..epochs).map(|_| run_epoch(&mut state).unwrap().summary).collect()
}

fn assert_learns(strategy: Strategy) {
    let r = run(strategy, 0, 12);
    let (first, last) = (&r[0], r.last().unwrap());
    assert!(r.iter().all(|e| e.accepted), "{strategy:?}: every meta-step within the trust region");
    assert!(last.mean_post > last.mean_pre + 5.0, "{strategy:?}: adaptation helps: pre {:.1}, post {:.1}", last.mean_pre, last.mean_post);
    assert!(
        last.mean_post > first.mean_post + 50.0,
        "{strategy:?}: meta-training helps: epoch 0 post {:.1}, last post {:.1}",
        first.mean_post,
        last.mean_post
    );
}

#[test]
fn maml_with_uniform_sampling_learns_2d_navigation() {
    assert_learns(Strategy::Uniform);
}

#[test]
fn maml_with_rmrl_gts_sampling_learns_2d_navigation() {
    assert_learns(Strategy::RmrlGts);
}

#[test]
fn same_seed_same_results_and_resume_continues_bit_for_bit() {
    let config = RunConfig { tasks: 4, episodes: 4, horizon: 30, epochs: 6, seed: 7, ..RunConfig::default() };
    let mut a = State::new(config.clone()).unwrap();
    for _ in 0..3 {
        run_epoch(&mut a).unwrap();
    }
    // A checkpoint round trip (JSON, engine snapshot included) mid-run.
    let saved: Checkpoint = serde_json::from_str(&serde_json::to_string(&a.checkpoint().unwrap()).unwrap()).unwrap();
    let mut b = State::resume(saved).unwrap();
    for _ in 0..3 {
        let ra = run_epoch(&mut a).unwrap();
        let rb = run_epoch(&mut b).unwrap();
        assert_eq!(serde_json::to_string(&ra.tasks).unwrap(), serde_json::to_string(&rb.tasks).unwrap());
        assert_eq!(ra.summary, rb.summary);
    }
    assert_eq!(a.theta, b.theta);
    assert_eq!(a.engine, b.engine);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let config = RunConfig { tasks: 4, episodes: 4, horizon: 30, epochs: 4, seed: 3, ..RunConfig::default() };
    let theta_with = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut s = State::new(config.clone()).unwrap();
            for _ in 0..2 {
                run_epoch(&mut s).unwrap();
            }
            s.theta
        })
    };
    assert_eq!(theta_with(1), theta_with(3));
}
