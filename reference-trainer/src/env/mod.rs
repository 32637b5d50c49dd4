//! Environments: a task τ (goal or target velocity) makes one.

pub mod navigation;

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
}

impl EnvKind {
    pub fn label(self) -> &'static str {
        match self {
            EnvKind::Navigation => "2D navigation",
        }
    }

    pub fn obs_dim(self) -> usize {
        match self {
            EnvKind::Navigation => 2,
        }
    }

    pub fn act_dim(self) -> usize {
        match self {
            EnvKind::Navigation => 2,
        }
    }

    pub fn make(self, task: Point) -> Box<dyn Env> {
        match self {
            EnvKind::Navigation => Box::new(navigation::Navigation::new(task)),
        }
    }

    /// The engine's configuration for this benchmark's training box (`half_width`
    /// is L of [−L, L]² for navigation, the top velocity otherwise).
    pub fn engine_config(self, half_width: f64) -> Config {
        match self {
            EnvKind::Navigation => Config::paper_navigation(half_width),
        }
    }

    /// The paper's test tasks (SPEC §8).
    pub fn test_tasks(self) -> Vec<Point> {
        match self {
            EnvKind::Navigation => {
                let axis: Vec<f64> = (0..=24).map(|i| -3.0 + 0.25 * i as f64).collect();
                axis.iter().flat_map(|&y| axis.iter().map(move |&x| [x, y])).collect()
            }
        }
    }
}
