//! Environments: a task τ (goal or target velocity) makes one.

pub mod navigation;
#[cfg(feature = "mujoco")]
pub mod velocity;

use crate::error::{Error, Result};
use rmrl_gts_core::{BoxSpace, Config, Pcg32, Point};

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
    /// 3D navigation (beyond the paper): the same dynamics in three axes, goals
    /// in a box that is not centred on the start (SPEC §9's box space).
    #[serde(rename = "navigation-3d")]
    #[value(name = "navigation-3d")]
    Navigation3d,
    /// HalfCheetah running at a target velocity (MuJoCo; the `mujoco` feature).
    HalfcheetahVel,
    /// Ant running at a target velocity (MuJoCo; the `mujoco` feature).
    AntVel,
}

impl EnvKind {
    pub fn label(self) -> &'static str {
        match self {
            EnvKind::Navigation => "2D navigation",
            EnvKind::Navigation3d => "3D navigation",
            EnvKind::HalfcheetahVel => "HalfCheetah-Vel",
            EnvKind::AntVel => "Ant-Vel",
        }
    }

    pub fn obs_dim(self) -> usize {
        match self {
            EnvKind::Navigation => 2,
            EnvKind::Navigation3d => 3,
            EnvKind::HalfcheetahVel => 17,
            EnvKind::AntVel => 111,
        }
    }

    pub fn act_dim(self) -> usize {
        match self {
            EnvKind::Navigation => 2,
            EnvKind::Navigation3d => 3,
            EnvKind::HalfcheetahVel => 6,
            EnvKind::AntVel => 8,
        }
    }

    pub fn is_mujoco(self) -> bool {
        !matches!(self, EnvKind::Navigation | EnvKind::Navigation3d)
    }

    /// Whether tasks are goals in a box (navigation) rather than target velocities.
    pub fn is_navigation(self) -> bool {
        matches!(self, EnvKind::Navigation | EnvKind::Navigation3d)
    }

    /// Coordinates per task: 1 (velocity), 2 or 3 (navigation).
    pub fn task_dim(self) -> usize {
        match self {
            EnvKind::Navigation => 2,
            EnvKind::Navigation3d => 3,
            EnvKind::HalfcheetahVel | EnvKind::AntVel => 1,
        }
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
            EnvKind::Navigation | EnvKind::Navigation3d => None,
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
            EnvKind::Navigation => Box::new(navigation::Navigation::<2>::new(task)),
            EnvKind::Navigation3d => Box::new(navigation::Navigation3d::new(task)),
            _ => unreachable!("{} is not built in; EnvKind::check_available says so first", self.label()),
        }
    }

    /// The engine's configuration for this benchmark's training box (`half_width`
    /// is L of [−L, L]² for navigation, of [−L/2, 3L/2] × [−L, L] × [0, L] for 3D
    /// navigation, the top velocity otherwise).
    pub fn engine_config(self, half_width: f64) -> Config {
        match self {
            EnvKind::Navigation => Config::paper_navigation(half_width),
            EnvKind::Navigation3d => Config { tasks_per_epoch: 20, ..Config::box_space(navigation_3d_box(half_width)) },
            _ => Config { tau_max: half_width, ..Config::paper_velocity() },
        }
    }

    /// The paper's test tasks (SPEC §8); 3D navigation's depend on its box's `half_width`.
    pub fn test_tasks(self, half_width: f64) -> Vec<Point> {
        match self {
            EnvKind::Navigation => {
                let axis: Vec<f64> = (0..=24).map(|i| -3.0 + 0.25 * i as f64).collect();
                axis.iter().flat_map(|&y| axis.iter().map(move |&x| [x, y, 0.0])).collect()
            }
            EnvKind::Navigation3d => {
                // The training box grown by L on every side, on a 0.25 grid: 9 × 9 × 7 goals at L = 0.5.
                let b = navigation_3d_box(half_width);
                let axis = |i: usize| -> Vec<f64> {
                    let (lo, hi) = (b.low[i] - half_width, b.high[i] + half_width);
                    let n = ((hi - lo) / 0.25).round() as usize;
                    (0..=n).map(|k| lo + 0.25 * k as f64).collect()
                };
                let (xs, ys, zs) = (axis(0), axis(1), axis(2));
                let mut goals = Vec::with_capacity(xs.len() * ys.len() * zs.len());
                for &z in &zs {
                    for &y in &ys {
                        goals.extend(xs.iter().map(|&x| [x, y, z]));
                    }
                }
                goals
            }
            _ => (0..=100).map(|i| [0.05 * i as f64, 0.0, 0.0]).collect(),
        }
    }
}

/// The bin width of 3D navigation's goal box on every axis, as 2D navigation's (SPEC §7).
pub const NAVIGATION_3D_BIN_WIDTH: f64 = 0.1;

/// 3D navigation's goal box for `half_width` L: [−L/2, 3L/2] × [−L, L] × [0, L],
/// bins [`NAVIGATION_3D_BIN_WIDTH`] wide, the easy point the start (the origin), scale 1:
/// not centred on the start along x and z, so difficulty grows unevenly across it.
pub fn navigation_3d_box(half_width: f64) -> BoxSpace {
    let l = half_width;
    BoxSpace {
        dim: 3,
        low: [-0.5 * l, -l, 0.0],
        high: [1.5 * l, l, l],
        easy: [0.0; 3],
        scale: [1.0; 3],
        bin_width: [NAVIGATION_3D_BIN_WIDTH; 3],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rmrl_gts_core::{Engine, SpaceKind};

    #[test]
    fn the_3d_navigation_box_and_test_goals_worked_by_hand() {
        // L = 0.5: goals in [−0.25, 0.75] × [−0.5, 0.5] × [0, 0.5], bins of 0.1: 10 × 10 × 5.
        let e = Engine::new(EnvKind::Navigation3d.engine_config(0.5)).unwrap();
        assert_eq!((e.config().kind, e.space().bins_per_axis()), (SpaceKind::Box, [10, 10, 5]));
        // The start is the easy point; the far corner (0.75, ±0.5, 0.5) is the hardest goal.
        assert_eq!(e.space().difficulty([0.75, -0.5, 0.5]), 0.75);
        assert_eq!(e.space().difficulty_range(), (0.0, 0.75));
        // Test goals: the box grown by L, on a 0.25 grid: x −0.75..1.25 (9), y −1..1 (9), z −0.5..1 (7).
        let goals = EnvKind::Navigation3d.test_tasks(0.5);
        assert_eq!(goals.len(), 9 * 9 * 7);
        assert_eq!((goals[0], goals[goals.len() - 1]), ([-0.75, -1.0, -0.5], [1.25, 1.0, 1.0]));
        assert_eq!((EnvKind::Navigation3d.obs_dim(), EnvKind::Navigation3d.act_dim(), EnvKind::Navigation3d.task_dim()), (3, 3, 3));
    }
}
