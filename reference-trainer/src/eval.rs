//! SPEC §8's evaluation: for each test task, N_samples episodes with the final
//! meta-policy, one adaptation step, N_samples episodes with θ'.

use crate::maml::Inner;
use crate::rollout::sample;
use crate::run::RunConfig;
use crate::seeds::{Phase, stream};
use crate::trainer::policy_for;
use rayon::prelude::*;
use rmrl_gts_core::Point;
use serde::{Deserialize, Serialize};

/// Scores on one test task.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EvalRecord {
    pub task_x: f64,
    pub task_y: f64,
    /// Mean return before adaptation.
    pub pre: f64,
    /// Mean return after one adaptation step.
    pub post: f64,
}

/// Evaluates θ on `tasks`, `episodes` episodes per phase; `seed` picks the streams.
pub fn evaluate(config: &RunConfig, theta: &[f64], tasks: &[Point], episodes: usize, seed: u64) -> Vec<EvalRecord> {
    let policy = policy_for(config);
    tasks
        .par_iter()
        .enumerate()
        .map(|(i, &task)| {
            let (kind, horizon) = (config.env, config.horizon);
            let pre = sample(kind, &policy, theta, task, episodes, horizon, &mut stream(seed, u64::MAX, i as u64, Phase::EvalPre));
            let pre_score = pre.mean_return();
            let adapted = Inner::new(&policy, theta, pre, &config.hyper).adapted;
            let post = sample(kind, &policy, &adapted, task, episodes, horizon, &mut stream(seed, u64::MAX, i as u64, Phase::EvalPost));
            EvalRecord { task_x: task[0], task_y: task[1], pre: pre_score, post: post.mean_return() }
        })
        .collect()
}

/// The paper's Table 3 metric and its pre-adaptation twin.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NavigationSummary {
    pub tasks: usize,
    /// Mean post-adaptation score over the test grid |x|, |y| ≤ 3.
    pub mean_post: f64,
    pub mean_pre: f64,
    /// The same means inside the training box only.
    pub mean_post_in_box: f64,
    pub mean_pre_in_box: f64,
}

pub fn navigation_summary(records: &[EvalRecord], half_width: f64) -> NavigationSummary {
    let mean = |rs: &[&EvalRecord], f: fn(&EvalRecord) -> f64| rs.iter().map(|r| f(r)).sum::<f64>() / rs.len().max(1) as f64;
    let all: Vec<&EvalRecord> = records.iter().collect();
    let inside: Vec<&EvalRecord> =
        records.iter().filter(|r| r.task_x.abs() <= half_width + 1e-9 && r.task_y.abs() <= half_width + 1e-9).collect();
    NavigationSummary {
        tasks: records.len(),
        mean_post: mean(&all, |r| r.post),
        mean_pre: mean(&all, |r| r.pre),
        mean_post_in_box: mean(&inside, |r| r.post),
        mean_pre_in_box: mean(&inside, |r| r.pre),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn navigation_summary_worked_by_hand() {
        let r = |x: f64, y: f64, pre: f64, post: f64| EvalRecord { task_x: x, task_y: y, pre, post };
        let records = [r(0.0, 0.0, -10.0, -4.0), r(0.5, -0.5, -20.0, -8.0), r(2.0, 0.0, -60.0, -30.0)];
        let s = navigation_summary(&records, 0.5);
        assert_eq!((s.tasks, s.mean_post, s.mean_pre), (3, -14.0, -30.0));
        assert_eq!((s.mean_post_in_box, s.mean_pre_in_box), (-6.0, -15.0));
    }
}
