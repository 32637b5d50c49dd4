//! Exact second-order MAML with a TRPO meta-update (SPEC §7).
//!
//! For task i, θ'_i = θ − α∇L_in,i(θ) on its train episodes (sampled with θ);
//! the outer surrogate L_out,i is evaluated on its valid episodes (sampled with
//! θ'_i). The meta-gradient is g = mean_i (I − αH_i)∇θ'L_out,i with H_i the inner
//! loss's Hessian at θ, and the trust region's metric is
//! F = mean_i J_iᵀ G_i J_i + damping·I, J_i = I − αH_i, G_i the KL's Hessian at θ'_i.
//! Every product is an exact Hessian-vector product (see `policy`).

use crate::advantage::batch_advantages;
use crate::linalg::{axpy, dot};
use crate::policy::{Backward, Forward, Objective, Policy};
use crate::rollout::Batch;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// The optimiser's settings; defaults are SPEC §7's.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Hyper {
    pub fast_lr: f64,
    pub gamma: f64,
    pub gae_lambda: f64,
    pub max_kl: f64,
    pub cg_iters: usize,
    pub cg_damping: f64,
    pub ls_steps: usize,
    pub ls_ratio: f64,
}

impl Default for Hyper {
    fn default() -> Self {
        Hyper { fast_lr: 0.1, gamma: 0.99, gae_lambda: 1.0, max_kl: 0.01, cg_iters: 10, cg_damping: 1e-5, ls_steps: 15, ls_ratio: 0.8 }
    }
}

/// A task's inner step at θ: its train episodes, their loss weights and the
/// passes that the Hessian-vector products reuse.
pub struct Inner {
    pub train: Batch,
    /// c_t = −w_t·A_t, so that Σ c_t log π = L_in.
    coeffs: Vec<f64>,
    forward: Forward,
    backward: Backward,
    /// θ' = θ − α∇L_in(θ).
    pub adapted: Vec<f64>,
}

impl Inner {
    pub fn new(policy: &Policy, theta: &[f64], train: Batch, hyper: &Hyper) -> Self {
        let coeffs = loss_coefficients(&train, hyper);
        let obj = Objective { obs: &train.obs, actions: &train.actions, coeffs: &coeffs };
        let (adapted, forward, backward) = gradient_step(policy, theta, obj, hyper.fast_lr);
        Inner { train, coeffs, forward, backward, adapted }
    }

    fn objective(&self) -> Objective<'_> {
        Objective { obs: &self.train.obs, actions: &self.train.actions, coeffs: &self.coeffs }
    }

    /// J v = v − α H v.
    fn jacobian_product(&self, policy: &Policy, theta: &[f64], v: &[f64], alpha: f64) -> Vec<f64> {
        let mut out = v.to_vec();
        axpy(-alpha, &policy.hvp(theta, self.objective(), &self.forward, &self.backward, v), &mut out);
        out
    }
}

/// c_t = −w_t·A_t for a batch's own normalised advantages.
fn loss_coefficients(batch: &Batch, hyper: &Hyper) -> Vec<f64> {
    let adv = batch_advantages(batch, hyper.gamma, hyper.gae_lambda);
    batch.weights().iter().zip(&adv).map(|(w, a)| -w * a).collect()
}

/// θ − α∇ℓ(θ), with the passes that computed it.
fn gradient_step(policy: &Policy, theta: &[f64], obj: Objective<'_>, alpha: f64) -> (Vec<f64>, Forward, Backward) {
    let forward = policy.forward(theta, obj.obs);
    let (grad, backward) = policy.gradient(theta, obj, &forward);
    let mut stepped = theta.to_vec();
    axpy(-alpha, &grad, &mut stepped);
    (stepped, forward, backward)
}

/// One task's share of a meta-update, everything at θ_old.
pub struct TaskStep {
    pub inner: Inner,
    pub valid: Batch,
    valid_weights: Vec<f64>,
    /// c_t = −w_t·A_t on the valid episodes.
    valid_coeffs: Vec<f64>,
    /// π_old' = π_θ'_old on the valid episodes: the surrogate's denominator and the KL's reference.
    valid_forward: Forward,
    valid_log_prob: Vec<f64>,
}

impl TaskStep {
    pub fn new(policy: &Policy, inner: Inner, valid: Batch, hyper: &Hyper) -> Self {
        let valid_coeffs = loss_coefficients(&valid, hyper);
        let valid_forward = policy.forward(&inner.adapted, &valid.obs);
        let valid_log_prob = policy.log_prob(&inner.adapted, &valid_forward, &valid.actions);
        TaskStep { valid_weights: valid.weights(), inner, valid, valid_coeffs, valid_forward, valid_log_prob }
    }

    /// (L_out, KL) of this task at a candidate θ, re-adapting on the train episodes.
    fn surrogate_and_kl(&self, policy: &Policy, theta: &[f64], hyper: &Hyper) -> (f64, f64) {
        let (adapted, _, _) = gradient_step(policy, theta, self.inner.objective(), hyper.fast_lr);
        let fwd = policy.forward(&adapted, &self.valid.obs);
        let lp = policy.log_prob(&adapted, &fwd, &self.valid.actions);
        // −Σ w·A·ratio = Σ c·ratio with c = −w·A.
        let loss = self.valid_coeffs.iter().zip(lp.iter().zip(&self.valid_log_prob)).map(|(c, (l, o))| c * (l - o).exp()).sum();
        let kl = policy.weighted_kl(&self.inner.adapted, &self.valid_forward, &adapted, &fwd, &self.valid_weights);
        (loss, kl)
    }
}

/// Mean over tasks of a per-task vector, summed in task order (same bits for any thread count).
fn task_mean(per_task: Vec<Vec<f64>>) -> Vec<f64> {
    let n = per_task.len() as f64;
    let mut sum = vec![0.0; per_task[0].len()];
    for v in &per_task {
        axpy(1.0, v, &mut sum);
    }
    sum.iter_mut().for_each(|x| *x /= n);
    sum
}

/// g = mean_i (I − αH_i)∇θ'L_out,i at θ_old (ratios 1).
pub fn meta_gradient(policy: &Policy, theta: &[f64], steps: &[TaskStep], hyper: &Hyper) -> Vec<f64> {
    task_mean(
        steps
            .par_iter()
            .map(|s| {
                let obj = Objective { obs: &s.valid.obs, actions: &s.valid.actions, coeffs: &s.valid_coeffs };
                let (outer, _) = policy.gradient(&s.inner.adapted, obj, &s.valid_forward);
                s.inner.jacobian_product(policy, theta, &outer, hyper.fast_lr)
            })
            .collect(),
    )
}

/// F v = mean_i J_iᵀ G_i J_i v + damping·v (J_i symmetric: J_iᵀ = J_i).
pub fn fisher_product(policy: &Policy, theta: &[f64], steps: &[TaskStep], hyper: &Hyper, v: &[f64]) -> Vec<f64> {
    let mut out = task_mean(
        steps
            .par_iter()
            .map(|s| {
                let u = s.inner.jacobian_product(policy, theta, v, hyper.fast_lr);
                let g = policy.kl_hessian_product(&s.inner.adapted, &s.valid.obs, &s.valid_forward, &s.valid_weights, &u);
                s.inner.jacobian_product(policy, theta, &g, hyper.fast_lr)
            })
            .collect(),
    );
    axpy(hyper.cg_damping, v, &mut out);
    out
}

/// Mean over tasks of (L_out, KL) at a candidate θ.
pub fn surrogate_and_kl(policy: &Policy, theta: &[f64], steps: &[TaskStep], hyper: &Hyper) -> (f64, f64) {
    let per_task: Vec<(f64, f64)> = steps.par_iter().map(|s| s.surrogate_and_kl(policy, theta, hyper)).collect();
    let n = per_task.len() as f64;
    let (loss, kl) = per_task.iter().fold((0.0, 0.0), |(a, b), (l, k)| (a + l, b + k));
    (loss / n, kl / n)
}

/// Conjugate gradient for A x = b from x = 0, `iters` iterations at most.
pub fn conjugate_gradient(apply: impl Fn(&[f64]) -> Vec<f64>, b: &[f64], iters: usize) -> Vec<f64> {
    let mut x = vec![0.0; b.len()];
    let mut r = b.to_vec();
    let mut p = b.to_vec();
    let mut rr = dot(&r, &r);
    for _ in 0..iters {
        if rr < 1e-10 {
            break;
        }
        let ap = apply(&p);
        let alpha = rr / dot(&p, &ap);
        axpy(alpha, &p, &mut x);
        axpy(-alpha, &ap, &mut r);
        let rr_next = dot(&r, &r);
        let beta = rr_next / rr;
        for (p, r) in p.iter_mut().zip(&r) {
            *p = r + beta * *p;
        }
        rr = rr_next;
    }
    x
}

/// What one meta-update did, and where its time went.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct StepReport {
    pub accepted: bool,
    /// The fraction of the full step taken (ratio^k), 0 if none was accepted.
    pub step_fraction: f64,
    pub loss_before: f64,
    pub loss_after: f64,
    pub kl: f64,
    #[serde(skip)]
    pub meta_gradient_time: Duration,
    #[serde(skip)]
    pub cg_time: Duration,
    #[serde(skip)]
    pub line_search_time: Duration,
}

/// The TRPO meta-update: solve F s = g by CG, scale to the KL bound, and
/// backtrack until the surrogate improves within the trust region.
pub fn trpo_step(policy: &Policy, theta: &mut Vec<f64>, steps: &[TaskStep], hyper: &Hyper) -> StepReport {
    let mut report = StepReport::default();
    let clock = Instant::now();
    let grad = meta_gradient(policy, theta, steps, hyper);
    report.meta_gradient_time = clock.elapsed();

    let clock = Instant::now();
    let direction = conjugate_gradient(|v| fisher_product(policy, theta, steps, hyper, v), &grad, hyper.cg_iters);
    let shs = 0.5 * dot(&direction, &fisher_product(policy, theta, steps, hyper, &direction));
    let scale = 1.0 / (shs / hyper.max_kl).sqrt();
    report.cg_time = clock.elapsed();

    let clock = Instant::now();
    let (loss_before, _) = surrogate_and_kl(policy, theta, steps, hyper);
    report.loss_before = loss_before;
    report.loss_after = loss_before;
    let mut fraction = 1.0;
    for _ in 0..hyper.ls_steps {
        let mut candidate = theta.clone();
        axpy(-fraction * scale, &direction, &mut candidate);
        let (loss, kl) = surrogate_and_kl(policy, &candidate, steps, hyper);
        if loss < loss_before && kl < hyper.max_kl && shs > 0.0 {
            *theta = candidate;
            report = StepReport { accepted: true, step_fraction: fraction, loss_after: loss, kl, ..report };
            break;
        }
        fraction *= hyper.ls_ratio;
    }
    report.line_search_time = clock.elapsed();
    report
}

#[cfg(test)]
mod tests {
    //! Finite-difference proofs of the meta-gradient and of the Fisher product
    //! through adaptation, against the line search's own surrogate and KL.
    use super::*;
    use crate::linalg::Mat;
    use rmrl_gts_core::Pcg32;

    fn batch(rng: &mut Pcg32, obs_dim: usize, act_dim: usize, lengths: &[usize]) -> Batch {
        let n: usize = lengths.iter().sum();
        let mut episodes = Vec::new();
        let mut start = 0;
        for &l in lengths {
            episodes.push(start..start + l);
            start += l;
        }
        Batch {
            obs: Mat::from_vec(n, obs_dim, (0..n * obs_dim).map(|_| 2.0 * rng.next_unit() - 1.0).collect()),
            actions: Mat::from_vec(n, act_dim, (0..n * act_dim).map(|_| rng.next_unit() - 0.5).collect()),
            rewards: (0..n).map(|_| -rng.next_unit()).collect(),
            episodes,
            env_time: Default::default(),
            policy_time: Default::default(),
        }
    }

    fn setup() -> (Policy, Vec<f64>, Vec<TaskStep>, Hyper) {
        let policy = Policy::new(2, &[6, 5], 2);
        let mut rng = Pcg32::new(17, 3);
        let mut theta = policy.init(&mut rng);
        let n = theta.len();
        theta[n - 2] = -0.2;
        for x in theta.iter_mut() {
            *x += 0.05 * (rng.next_unit() - 0.5);
        }
        // A large inner step makes the second-order terms matter.
        let hyper = Hyper { fast_lr: 0.5, cg_damping: 0.0, ..Hyper::default() };
        let steps = (0..3)
            .map(|_| {
                let train = batch(&mut rng, 2, 2, &[4, 3]);
                let valid = batch(&mut rng, 2, 2, &[3, 5]);
                TaskStep::new(&policy, Inner::new(&policy, &theta, train, &hyper), valid, &hyper)
            })
            .collect();
        (policy, theta, steps, hyper)
    }

    fn shifted(theta: &[f64], v: &[f64], eps: f64) -> Vec<f64> {
        theta.iter().zip(v).map(|(t, v)| t + eps * v).collect()
    }

    #[test]
    fn meta_gradient_matches_central_differences_of_the_surrogate() {
        let (policy, theta, steps, hyper) = setup();
        let g = meta_gradient(&policy, &theta, &steps, &hyper);
        let eps = 1e-6;
        let mut worst: f64 = 0.0;
        let scale = g.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..theta.len() {
            let mut e = vec![0.0; theta.len()];
            e[i] = 1.0;
            let up = surrogate_and_kl(&policy, &shifted(&theta, &e, eps), &steps, &hyper).0;
            let down = surrogate_and_kl(&policy, &shifted(&theta, &e, -eps), &steps, &hyper).0;
            worst = worst.max(((up - down) / (2.0 * eps) - g[i]).abs());
        }
        assert!(worst < 1e-7 * scale.max(1.0), "meta-gradient error {worst:e} (scale {scale:e})");
        // The second-order term is not negligible here: the first-order gradient differs.
        let first_order = task_mean(
            steps
                .iter()
                .map(|s| {
                    let obj = Objective { obs: &s.valid.obs, actions: &s.valid.actions, coeffs: &s.valid_coeffs };
                    policy.gradient(&s.inner.adapted, obj, &s.valid_forward).0
                })
                .collect(),
        );
        let gap = g.iter().zip(&first_order).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(gap > 1e3 * worst, "second-order term {gap:e} not resolved");
    }

    #[test]
    fn fisher_product_matches_second_differences_of_the_kl_through_adaptation() {
        let (policy, theta, steps, hyper) = setup();
        let mut rng = Pcg32::new(5, 5);
        let mut random = || (0..theta.len()).map(|_| rng.next_unit() - 0.5).collect::<Vec<f64>>();
        let (u, w) = (random(), random());
        let fu = fisher_product(&policy, &theta, &steps, &hyper, &u);
        let quadratic = |x: &[f64]| {
            let eps = 1e-4;
            let kl = |e: f64| surrogate_and_kl(&policy, &shifted(&theta, x, e), &steps, &hyper).1;
            (kl(eps) + kl(-eps)) / (eps * eps)
        };
        let plus: Vec<f64> = u.iter().zip(&w).map(|(a, b)| a + b).collect();
        let minus: Vec<f64> = u.iter().zip(&w).map(|(a, b)| a - b).collect();
        let fd = (quadratic(&plus) - quadratic(&minus)) / 4.0;
        let exact = dot(&w, &fu);
        assert!((exact - fd).abs() < 1e-5 * exact.abs().max(1.0), "wᵀFu {exact} vs {fd}");
    }

    #[test]
    fn conjugate_gradient_solves_a_small_spd_system() {
        // A = [[4, 1], [1, 3]], b = [1, 2]: x = [1/11, 7/11].
        let apply = |v: &[f64]| vec![4.0 * v[0] + v[1], v[0] + 3.0 * v[1]];
        let x = conjugate_gradient(apply, &[1.0, 2.0], 10);
        assert!((x[0] - 1.0 / 11.0).abs() < 1e-12 && (x[1] - 7.0 / 11.0).abs() < 1e-12);
    }

    #[test]
    fn trpo_step_improves_the_surrogate_within_the_trust_region() {
        let (policy, mut theta, steps, _) = setup();
        let hyper = Hyper { fast_lr: 0.5, ..Hyper::default() };
        let report = trpo_step(&policy, &mut theta, &steps, &hyper);
        assert!(report.accepted);
        assert!(report.loss_after < report.loss_before);
        assert!(report.kl < hyper.max_kl && report.kl > 0.0);
    }
}
