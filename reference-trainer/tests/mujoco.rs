//! The MuJoCo environments against the PyPI `mujoco` Python bindings on the same
//! XML, and their reward, observation, termination and action-scaling rules.
//! Needs scripts/setup-mujoco.sh (the README's test command runs it).
#![cfg(feature = "mujoco")]

use rmrl_gts_core::Pcg32;
use rmrl_gts_trainer::algorithm::env::Env;
use rmrl_gts_trainer::algorithm::env::velocity::{Robot, Velocity, models_dir};
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[derive(serde::Deserialize)]
struct PyState {
    qpos: Vec<f64>,
    qvel: Vec<f64>,
    cfrc_ext: Vec<f64>,
    x_before: f64,
    x_after: f64,
}

#[derive(serde::Deserialize)]
struct PyRun {
    mujoco: String,
    timestep: f64,
    states: Vec<PyState>,
}

fn python_replay(robot: Robot, actions: &[Vec<f64>]) -> PyRun {
    let file = if robot == Robot::Ant { "ant.xml" } else { "half_cheetah.xml" };
    let request = serde_json::json!({ "model": models_dir().join(file), "actions": actions });
    // MuJoCo's Python bindings log warnings to MUJOCO_LOG.TXT in their working
    // directory: give them a scratch one and its output in the test's stderr.
    let scratch = std::env::temp_dir().join(format!("rmrl-gts-parity-{}-{robot:?}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let mut child = Command::new("python3")
        .arg(root().join("tests/mujoco/parity.py"))
        .current_dir(&scratch)
        .env("PYTHONPATH", root().join("third_party/mujoco/python"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("python3");
    child.stdin.take().unwrap().write_all(request.to_string().as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "parity.py failed: {}", String::from_utf8_lossy(&out.stderr));
    std::fs::remove_dir_all(&scratch).unwrap();
    serde_json::from_slice(&out.stdout).unwrap()
}

/// A fixed, varied action sequence, partly outside [−10, 10] to exercise the clip.
fn actions(robot: Robot, steps: usize) -> Vec<Vec<f64>> {
    let mut rng = Pcg32::new(11, 2);
    (0..steps).map(|_| (0..robot.act_dim()).map(|_| 24.0 * rng.next_unit() - 12.0).collect()).collect()
}

fn parity(robot: Robot, target: f64) {
    let steps = 200;
    let acts = actions(robot, steps);
    let py = python_replay(robot, &acts);
    assert_eq!(py.mujoco, "3.17.0");
    let mut env = Velocity::new(robot, target).unwrap();
    let model = robot.model().unwrap();
    env.set_state(model.qpos0(), &vec![0.0; env.data().qvel().len()]);
    let mut obs = vec![0.0; robot.obs_dim()];
    let dt = 5.0 * py.timestep;
    for (k, (a, s)) in acts.iter().zip(&py.states).enumerate() {
        let (reward, done) = env.step(a, &mut obs);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(env.data().qpos()), bits(&s.qpos), "{robot:?} qpos at step {k}");
        assert_eq!(bits(env.data().qvel()), bits(&s.qvel), "{robot:?} qvel at step {k}");
        // The observation and the reward, computed by hand from Python's state.
        let mut expected = match robot {
            Robot::HalfCheetah => s.qpos[1..].to_vec(),
            Robot::Ant => s.qpos[2..].to_vec(),
        };
        expected.extend(&s.qvel);
        if robot == Robot::Ant {
            expected.extend(s.cfrc_ext.iter().map(|f| f.clamp(-1.0, 1.0)));
        }
        assert_eq!(obs, expected, "{robot:?} observation at step {k}");
        let ctrl: f64 = a.iter().map(|x| (x.clamp(-10.0, 10.0) / 10.0).powi(2)).sum();
        let healthy = robot == Robot::HalfCheetah || (0.2..=1.0).contains(&s.qpos[2]);
        let (ctrl_w, contact) = match robot {
            Robot::HalfCheetah => (0.05, 0.0),
            Robot::Ant => (0.5e-2, 0.5e-3 * s.cfrc_ext.iter().map(|f| f.clamp(-1.0, 1.0).powi(2)).sum::<f64>()),
        };
        let v = (s.x_after - s.x_before) / dt;
        let want = -(v - target).abs() + 1.0 + if healthy { 0.05 } else { 0.0 } - ctrl_w * ctrl - contact;
        assert!((reward - want).abs() < 1e-12, "{robot:?} reward at step {k}: {reward} vs {want}");
        assert_eq!(done, !healthy);
        if done {
            break;
        }
    }
}

#[test]
fn half_cheetah_matches_the_python_bindings_bit_for_bit() {
    parity(Robot::HalfCheetah, 1.5);
}

#[test]
fn ant_matches_the_python_bindings_bit_for_bit() {
    parity(Robot::Ant, 0.7);
}

#[test]
fn ant_terminates_outside_its_torso_height_range() {
    let model = Robot::Ant.model().unwrap();
    let mut env = Velocity::new(Robot::Ant, 1.0).unwrap();
    let mut obs = vec![0.0; 111];
    let zero = vec![0.0; 8];
    // Above the range, inside it, and far below the floor (one step cannot push it back up).
    for (z, done) in [(0.55, false), (1.5, true), (-3.0, true)] {
        let mut qpos = model.qpos0().to_vec();
        qpos[2] = z;
        env.set_state(&qpos, &[0.0; 14]);
        let (reward, d) = env.step(&zero, &mut obs);
        assert_eq!(d, done, "torso z {z}");
        // The healthy bonus is paid only while healthy.
        let z_after = env.data().qpos()[2];
        assert_eq!((0.2..=1.0).contains(&z_after), !d);
        assert!(reward.is_finite());
    }
}

#[test]
fn ant_contact_forces_are_observed_after_each_step_not_stale_zeros() {
    let mut env = Velocity::new(Robot::Ant, 1.0).unwrap();
    let mut obs = vec![0.0; 111];
    env.reset(&mut Pcg32::new(1, 1), &mut obs);
    let mut seen_contact = false;
    for _ in 0..20 {
        env.step(&[0.0; 8], &mut obs);
        let expected: Vec<f64> = env.data().cfrc_ext().iter().flatten().map(|f| f.clamp(-1.0, 1.0)).collect();
        assert_eq!(&obs[27..], expected.as_slice());
        seen_contact |= obs[27..].iter().any(|&f| f != 0.0);
    }
    assert!(seen_contact, "the ant lands on its legs: contact forces must show");
}

#[test]
fn actions_are_clipped_to_ten_and_scaled_by_a_tenth() {
    let mut env = Velocity::new(Robot::HalfCheetah, 0.0).unwrap();
    let mut obs = vec![0.0; 17];
    env.reset(&mut Pcg32::new(2, 2), &mut obs);
    env.step(&[25.0, -3.0, 10.0, -10.0, 0.5, -40.0], &mut obs);
    assert_eq!(env.data().ctrl(), &[1.0, -0.3, 1.0, -1.0, 0.05, -1.0]);
}

#[test]
fn resets_are_noisy_around_qpos0_and_leave_no_log_file() {
    let model = Robot::HalfCheetah.model().unwrap();
    let mut env = Velocity::new(Robot::HalfCheetah, 0.0).unwrap();
    let mut obs = vec![0.0; 17];
    env.reset(&mut Pcg32::new(3, 3), &mut obs);
    let q0 = model.qpos0();
    let qpos = env.data().qpos();
    assert!(qpos.iter().zip(q0).all(|(q, z)| (q - z).abs() <= 0.1) && qpos != q0);
    assert!(env.data().qvel().iter().any(|&v| v != 0.0));
    assert!(!std::path::Path::new("MUJOCO_LOG.TXT").exists());
}

/// HalfCheetah-Vel learns in a tiny seeded setting (6 tasks × 5 episodes × 100
/// steps, 10 epochs): the meta-policy's mean post-adaptation score on fixed
/// velocities 0.25, 0.75, …, 2.75 (same evaluation streams before and after) rises.
/// Measured (release, f32, seeds 0–2, both strategies): +1.19 to +2.34 after 10
/// epochs (+0.57 to +1.16 after 5); the evaluation's own noise across its seeds
/// is SD 0.17 (−46.50 … −45.98 for the untrained policy). Asserted: > 0.6.
mod learning {
    use rmrl_gts_core::Strategy;
    use rmrl_gts_trainer::algorithm::env::EnvKind;
    use rmrl_gts_trainer::train::config::RunConfig;
    use rmrl_gts_trainer::train::eval::evaluate;
    use rmrl_gts_trainer::train::state::{State, run_epoch};

    fn gain(strategy: Strategy) -> (f64, f64) {
        let config = RunConfig { strategy, tasks: 6, episodes: 5, epochs: 10, seed: 0, ..RunConfig::for_env(EnvKind::HalfcheetahVel) };
        let mut state = State::new(config.clone()).unwrap();
        let tasks: Vec<[f64; 3]> = (0..6).map(|i| [0.25 + 0.5 * i as f64, 0.0, 0.0]).collect();
        let score = |theta: &[rmrl_gts_trainer::numerics::linalg::Real]| {
            let r = evaluate(&config, theta, &tasks, 5, 99).unwrap();
            r.iter().map(|r| r.post).sum::<f64>() / r.len() as f64
        };
        let before = score(&state.theta);
        for _ in 0..config.epochs {
            assert!(run_epoch(&mut state).unwrap().summary.accepted);
        }
        (before, score(&state.theta))
    }

    #[test]
    fn half_cheetah_vel_learns_with_uniform_sampling() {
        let (before, after) = gain(Strategy::Uniform);
        assert!(after > before + 0.6, "{before:.2} -> {after:.2}");
    }

    #[test]
    fn half_cheetah_vel_learns_with_rmrl_gts_sampling() {
        let (before, after) = gain(Strategy::RmrlGts);
        assert!(after > before + 0.6, "{before:.2} -> {after:.2}");
    }
}
