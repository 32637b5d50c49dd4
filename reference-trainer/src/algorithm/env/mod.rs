//! Environments: a task τ (goal or target velocity) makes one.

pub mod navigation;
#[cfg(feature = "mujoco")]
pub mod velocity;

use crate::error::{Error, Result};
use rmrl_gts_core::{Config, Pcg32, Point};

/// One environment instance bound to a task.
pub trait Env: Send {
    /// Resets to a start state and writes the observation.
    fn reset(&mut self, rng: &mut Pcg32, obs: &mut [f64]);
    /// Applies an action (the raw policy sample; the env clips it), writes the
    /// next observation, returns (reward, done).
    fn step(&mut self, action: &[f64], obs: &mut [f64]) -> (f64, bool);
}

/// The benchmarks of the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum EnvKind {
    /// 2D navigation: a point moves to a goal in the plane.
    Navigation,
    /// HalfCheetah running at a target velocity (MuJoCo; the `mujoco` feature).
    HalfcheetahVel,
    /// Ant running at a target velocity (MuJoCo; the `mujoco` feature).
    AntVel,
}

impl EnvKind {
    pub fn label(self) -> &'static str {
        match self {
            EnvKind::Navigation => "2D navigation",
            EnvKind::HalfcheetahVel => "HalfCheetah-Vel",
            EnvKind::AntVel => "Ant-Vel",
        }
    }

    pub fn obs_dim(self) -> usize {
        match self {
            EnvKind::Navigation => 2,
            EnvKind::HalfcheetahVel => 17,
            EnvKind::AntVel => 111,
        }
    }

    pub fn act_dim(self) -> usize {
        match self {
            EnvKind::Navigation => 2,
            EnvKind::HalfcheetahVel => 6,
            EnvKind::AntVel => 8,
        }
    }

    pub fn is_mujoco(self) -> bool {
        self != EnvKind::Navigation
    }

    /// Whether this build can make the environment, and why not.
    pub fn check_available(self) -> Result<()> {
        #[cfg(feature = "mujoco")]
        if let Some(robot) = self.robot() {
            return robot.model().map(drop);
        }
        if self.is_mujoco() && !cfg!(feature = "mujoco") {
            return Err(Error::Unavailable(format!(
                "{} needs MuJoCo: build with `--features mujoco` after scripts/setup-mujoco.sh",
                self.label()
            )));
        }
        Ok(())
    }

    #[cfg(feature = "mujoco")]
    fn robot(self) -> Option<velocity::Robot> {
        match self {
            EnvKind::Navigation => None,
            EnvKind::HalfcheetahVel => Some(velocity::Robot::HalfCheetah),
            EnvKind::AntVel => Some(velocity::Robot::Ant),
        }
    }

    /// An environment for `task`; `check_available` must have passed.
    pub fn make(self, task: Point) -> Box<dyn Env> {
        #[cfg(feature = "mujoco")]
        if let Some(robot) = self.robot() {
            return Box::new(velocity::Velocity::new(robot, task[0]).expect("checked by EnvKind::check_available"));
        }
        match self {
            EnvKind::Navigation => Box::new(navigation::Navigation::new(task)),
            _ => unreachable!("{} is not built in; EnvKind::check_available says so first", self.label()),
        }
    }

    /// The engine's configuration for this benchmark's training box (`half_width`
    /// is L of [−L, L]² for navigation, the top velocity otherwise).
    pub fn engine_config(self, half_width: f64) -> Config {
        match self {
            EnvKind::Navigation => Config::paper_navigation(half_width),
            _ => Config { tau_max: half_width, ..Config::paper_velocity() },
        }
    }

    /// The paper's test tasks (SPEC §8).
    pub fn test_tasks(self) -> Vec<Point> {
        match self {
            EnvKind::Navigation => {
                let axis: Vec<f64> = (0..=24).map(|i| -3.0 + 0.25 * i as f64).collect();
                axis.iter().flat_map(|&y| axis.iter().map(move |&x| [x, y, 0.0])).collect()
            }
            _ => (0..=100).map(|i| [0.05 * i as f64, 0.0, 0.0]).collect(),
        }
    }
}
