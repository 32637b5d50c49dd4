//! SPEC §8's evaluation: for each test task, N_samples episodes with the final
//! meta-policy, one adaptation step, N_samples episodes with θ'.

use crate::algorithm::maml::Inner;
use crate::algorithm::rollout::sample;
use crate::error::Result;
use crate::numerics::linalg::Real;
use crate::numerics::seeds::{Phase, stream};
use crate::train::config::RunConfig;
use crate::train::state::policy_for;
use rayon::prelude::*;
use rmrl_gts_core::Point;
use serde::{Deserialize, Serialize};

/// Scores on one test task.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EvalRecord {
    pub task_x: f64,
    pub task_y: f64,
    /// A 3D task's third coordinate; no column for 1D and 2D tasks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task_z: Option<f64>,
    /// Mean return before adaptation.
    pub pre: f64,
    /// Mean return after one adaptation step.
    pub post: f64,
}

/// Evaluates θ on `tasks`, `episodes` episodes per phase; `seed` picks the streams.
pub fn evaluate(config: &RunConfig, theta: &[Real], tasks: &[Point], episodes: usize, seed: u64) -> Result<Vec<EvalRecord>> {
    config.env.check_available()?;
    let policy = policy_for(config);
    let records = tasks
        .par_iter()
        .enumerate()
        .map(|(i, &task)| {
            let (kind, horizon) = (config.env, config.horizon);
            let pre = sample(kind, &policy, theta, task, episodes, horizon, &mut stream(seed, u64::MAX, i as u64, Phase::EvalPre));
            let pre_score = pre.mean_return();
            let inner = Inner::new(&policy, theta, pre, &config.hyper);
            if !inner.baseline_fitted {
                eprintln!("warning: evaluation, test task {i} ({task:?}): the linear baseline failed all 5 ridge solves; its values are 0");
            }
            let adapted = inner.adapted;
            let post = sample(kind, &policy, &adapted, task, episodes, horizon, &mut stream(seed, u64::MAX, i as u64, Phase::EvalPost));
            let task_z = (kind.task_dim() == 3).then_some(task[2]);
            EvalRecord { task_x: task[0], task_y: task[1], task_z, pre: pre_score, post: post.mean_return() }
        })
        .collect();
    Ok(records)
}
