//! Sampling episodes of a policy on one task, all episodes in lock-step so that
//! each step's policy evaluation is one batched forward pass.

use crate::algorithm::env::EnvKind;
use crate::algorithm::policy::Policy;
use crate::numerics::linalg::{Float, Mat};
use rmrl_gts_core::{Pcg32, Point};
use std::ops::Range;
use std::time::{Duration, Instant};

/// Episodes stacked row by row: episode e's steps are rows `episodes[e]`.
/// Observations and actions are in the policy's float type F.
#[derive(Clone, Debug)]
pub struct Batch<F> {
    pub obs: Mat<F>,
    pub actions: Mat<F>,
    pub rewards: Vec<f64>,
    pub episodes: Vec<Range<usize>>,
    /// Time spent in the environments' steps (physics).
    pub env_time: Duration,
}

impl<F: Float> Batch<F> {
    /// The weights of the batch mean M (SPEC §7): 1 / (episodes · episode length).
    pub fn weights(&self) -> Vec<f64> {
        let mut w = vec![0.0; self.rewards.len()];
        let per_episode = 1.0 / self.episodes.len() as f64;
        for e in &self.episodes {
            let x = per_episode / e.len() as f64;
            w[e.clone()].fill(x);
        }
        w
    }

    /// The mean over episodes of the undiscounted return (Eq. reward-total).
    pub fn mean_return(&self) -> f64 {
        let total: f64 = self.episodes.iter().map(|e| self.rewards[e.clone()].iter().sum::<f64>()).sum();
        total / self.episodes.len() as f64
    }

    /// The 0-based step index of every row.
    pub fn time_steps(&self) -> Vec<usize> {
        let mut t = vec![0; self.rewards.len()];
        for e in &self.episodes {
            for (k, i) in e.clone().enumerate() {
                t[i] = k;
            }
        }
        t
    }
}

/// Samples `episodes` episodes of at most `horizon` steps of θ on `task`.
pub fn sample<F: Float>(
    kind: EnvKind,
    policy: &Policy,
    theta: &[F],
    task: Point,
    episodes: usize,
    horizon: usize,
    rng: &mut Pcg32,
) -> Batch<F> {
    let (obs_dim, act_dim) = (kind.obs_dim(), kind.act_dim());
    let mut envs: Vec<_> = (0..episodes).map(|_| kind.make(task)).collect();
    let mut current = Mat::zeros(episodes, obs_dim);
    let mut next_obs = vec![0.0; obs_dim];
    for (e, env) in envs.iter_mut().enumerate() {
        env.reset(rng, &mut next_obs);
        narrow_into(&next_obs, current.row_mut(e));
    }
    // Per episode: observations, actions, rewards, in step order.
    let mut trace: Vec<(Vec<F>, Vec<F>, Vec<f64>)> = vec![Default::default(); episodes];
    let mut active: Vec<usize> = (0..episodes).collect();
    let mut action = vec![0.0; act_dim];
    let mut env_time = Duration::ZERO;
    for _ in 0..horizon {
        if active.is_empty() {
            break;
        }
        let obs = Mat::from_vec(active.len(), obs_dim, active.iter().flat_map(|&e| current.row(e).iter().copied()).collect());
        let fwd = policy.forward(theta, &obs);
        let actions = policy.sample(theta, &fwd.mean, rng);
        let mut still = Vec::with_capacity(active.len());
        for (k, &e) in active.iter().enumerate() {
            let clock = Instant::now();
            action.iter_mut().zip(actions.row(k)).for_each(|(a, x)| *a = x.wide());
            let (reward, done) = envs[e].step(&action, &mut next_obs);
            env_time += clock.elapsed();
            let (o, a, r) = &mut trace[e];
            o.extend_from_slice(obs.row(k));
            a.extend_from_slice(actions.row(k));
            r.push(reward);
            narrow_into(&next_obs, current.row_mut(e));
            if !done {
                still.push(e);
            }
        }
        active = still;
    }
    let mut batch =
        Batch { obs: Mat::zeros(0, obs_dim), actions: Mat::zeros(0, act_dim), rewards: Vec::new(), episodes: Vec::new(), env_time };
    for (o, a, r) in trace {
        let start = batch.rewards.len();
        batch.obs.data.extend(o);
        batch.actions.data.extend(a);
        batch.rewards.extend(r);
        batch.episodes.push(start..batch.rewards.len());
    }
    batch.obs.rows = batch.rewards.len();
    batch.actions.rows = batch.rewards.len();
    batch
}

/// The environment's f64 observation, rounded into the policy's float type.
fn narrow_into<F: Float>(x: &[f64], out: &mut [F]) {
    out.iter_mut().zip(x).for_each(|(o, &x)| *o = F::of(x));
}
