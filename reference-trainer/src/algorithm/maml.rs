//! Exact second-order MAML with a TRPO meta-update (SPEC §7).
//!
//! For task i, θ'_i = θ − α∇L_in,i(θ) on its train episodes (sampled with θ);
//! the outer surrogate L_out,i is evaluated on its valid episodes (sampled with
//! θ'_i). The meta-gradient is g = mean_i (I − αH_i)∇θ'L_out,i with H_i the inner
//! loss's Hessian at θ, and the trust region's metric is
//! F = mean_i J_iᵀ G_i J_i + damping·I, J_i = I − αH_i, G_i the KL's Hessian at θ'_i.
//! Every product is an exact Hessian-vector product (see `policy`).

use crate::algorithm::advantage::batch_advantages;
use crate::algorithm::policy::{Forward, KlBatch, Linearisation, Objective, Policy, Scratch};
use crate::algorithm::rollout::Batch;
use crate::error::{Result, invalid};
use crate::numerics::linalg::{Float, axpy, dot};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// The optimiser's settings; defaults are SPEC §7's.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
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

impl Hyper {
    /// Checks every setting; the first one out of its range is named.
    pub fn validate(&self) -> Result<()> {
        let checks: [(&str, bool, &str); 8] = [
            ("fast_lr", self.fast_lr.is_finite() && self.fast_lr > 0.0, "a finite number > 0"),
            ("gamma", self.gamma > 0.0 && self.gamma <= 1.0, "in (0, 1]"),
            ("gae_lambda", (0.0..=1.0).contains(&self.gae_lambda), "in [0, 1]"),
            ("max_kl", self.max_kl.is_finite() && self.max_kl > 0.0, "a finite number > 0"),
            ("cg_iters", self.cg_iters >= 1, "at least 1"),
            ("cg_damping", self.cg_damping.is_finite() && self.cg_damping >= 0.0, "a finite number >= 0"),
            ("ls_steps", self.ls_steps >= 1, "at least 1"),
            ("ls_ratio", self.ls_ratio > 0.0 && self.ls_ratio < 1.0, "in (0, 1)"),
        ];
        match checks.iter().find(|(_, ok, _)| !ok) {
            Some((name, _, range)) => Err(invalid!("hyper.{name} must be {range}")),
            None => Ok(()),
        }
    }

    /// Inner-loss HVPs per meta-update: one for the meta-gradient, two per CG iteration.
    fn hvps_per_update(&self) -> usize {
        1 + 2 * self.cg_iters
    }
}

/// A task's inner step at θ: its train episodes, their loss weights and the
/// passes that the Hessian-vector products reuse.
pub struct Inner<F> {
    pub train: Batch<F>,
    /// c_t = −w_t·A_t, so that Σ c_t log π = L_in.
    coeffs: Vec<F>,
    /// The passes at θ that the Hessian-vector products reuse.
    linearisation: Linearisation<F>,
    /// θ' = θ − α∇L_in(θ).
    pub adapted: Vec<F>,
    /// False when every ridge solve of the train episodes' baseline failed (values 0).
    pub baseline_fitted: bool,
}

impl<F: Float> Inner<F> {
    pub fn new(policy: &Policy, theta: &[F], train: Batch<F>, hyper: &Hyper) -> Self {
        let (coeffs, baseline_fitted) = loss_coefficients(&train, hyper);
        let obj = Objective { obs: &train.obs, actions: &train.actions, coeffs: &coeffs };
        let forward = policy.forward(theta, obj.obs);
        let (grad, backward) = policy.gradient_with_passes(theta, obj, &forward);
        let adapted = step(theta, &grad, hyper.fast_lr);
        Inner { train, coeffs, linearisation: Linearisation { forward, backward, cache: None }, adapted, baseline_fitted }
    }

    fn objective(&self) -> Objective<'_, F> {
        Objective { obs: &self.train.obs, actions: &self.train.actions, coeffs: &self.coeffs }
    }

    /// out ← J v = v − α H v.
    fn jacobian_product(&self, policy: &Policy, theta: &[F], v: &[F], alpha: f64, s: &mut Scratch<F>, out: &mut [F]) {
        policy.hvp(theta, self.objective(), &self.linearisation, v, s, out);
        let alpha = F::of(alpha);
        for (o, &x) in out.iter_mut().zip(v) {
            *o = x - alpha * *o;
        }
    }
}

/// c_t = −w_t·A_t for a batch's own normalised advantages, and whether its baseline was fitted.
fn loss_coefficients<F: Float>(batch: &Batch<F>, hyper: &Hyper) -> (Vec<F>, bool) {
    let (adv, fitted) = batch_advantages(batch, hyper.gamma, hyper.gae_lambda);
    (batch.weights().iter().zip(&adv).map(|(w, a)| F::of(-w * a)).collect(), fitted)
}

/// θ − α·g.
fn step<F: Float>(theta: &[F], grad: &[F], alpha: f64) -> Vec<F> {
    let mut stepped = theta.to_vec();
    axpy(F::of(-alpha), grad, &mut stepped);
    stepped
}

/// One task's share of a meta-update, everything at θ_old.
pub struct TaskStep<F> {
    pub inner: Inner<F>,
    pub valid: Batch<F>,
    valid_weights: Vec<F>,
    /// c_t = −w_t·A_t on the valid episodes.
    valid_coeffs: Vec<F>,
    /// π_old' = π_θ'_old on the valid episodes: the surrogate's denominator and the KL's reference.
    valid_forward: Forward<F>,
    valid_log_prob: Vec<f64>,
    /// The products' batch-sized buffers, reused across the conjugate gradient.
    scratch: Scratch<F>,
    /// False when every ridge solve of the valid episodes' baseline failed (values 0).
    pub valid_baseline_fitted: bool,
}

impl<F: Float> TaskStep<F> {
    pub fn new(policy: &Policy, mut inner: Inner<F>, valid: Batch<F>, hyper: &Hyper) -> Self {
        if policy.cache_pays(hyper.hvps_per_update()) {
            let lin = &inner.linearisation;
            inner.linearisation.cache = Some(policy.first_layer_cache(&inner.train.obs, &lin.forward, &lin.backward));
        }
        let (valid_coeffs, valid_baseline_fitted) = loss_coefficients(&valid, hyper);
        let valid_forward = policy.forward(&inner.adapted, &valid.obs);
        let valid_log_prob = policy.log_prob(&inner.adapted, &valid_forward, &valid.actions);
        let valid_weights = valid.weights().iter().map(|&w| F::of(w)).collect();
        let scratch = Scratch::default();
        TaskStep { valid_weights, inner, valid, valid_coeffs, valid_forward, valid_log_prob, scratch, valid_baseline_fitted }
    }

    fn valid_objective(&self) -> Objective<'_, F> {
        Objective { obs: &self.valid.obs, actions: &self.valid.actions, coeffs: &self.valid_coeffs }
    }

    /// (I − αH)∇θ'L_out at θ_old (ratios 1).
    fn meta_gradient_share(&mut self, policy: &Policy, theta: &[F], hyper: &Hyper) -> Vec<F> {
        let outer = policy.gradient(&self.inner.adapted, self.valid_objective(), &self.valid_forward);
        let mut out = vec![F::ZERO; outer.len()];
        self.inner.jacobian_product(policy, theta, &outer, hyper.fast_lr, &mut self.scratch, &mut out);
        out
    }

    /// J Gᵢ J v (J symmetric: Jᵀ = J).
    fn fisher_share(&mut self, policy: &Policy, theta: &[F], hyper: &Hyper, v: &[F]) -> Vec<F> {
        let (mut u, mut g) = (vec![F::ZERO; v.len()], vec![F::ZERO; v.len()]);
        self.inner.jacobian_product(policy, theta, v, hyper.fast_lr, &mut self.scratch, &mut u);
        let batch = KlBatch { obs: &self.valid.obs, fwd: &self.valid_forward, weights: &self.valid_weights };
        policy.kl_hessian_product(&self.inner.adapted, batch, &u, &mut self.scratch, &mut g);
        self.inner.jacobian_product(policy, theta, &g, hyper.fast_lr, &mut self.scratch, &mut u);
        u
    }

    /// L_out at θ_old: every ratio is exactly 1 there (θ' and its log-probs are
    /// recomputed bit for bit), so the surrogate is Σ c_t and the KL is 0.
    fn surrogate_at_old(&self) -> f64 {
        self.valid_coeffs.iter().map(|c| c.wide()).sum()
    }

    /// (L_out, KL) of this task at a candidate θ, re-adapting on the train episodes.
    fn surrogate_and_kl(&self, policy: &Policy, theta: &[F], hyper: &Hyper) -> (f64, f64) {
        let obj = self.inner.objective();
        let adapted = step(theta, &policy.gradient(theta, obj, &policy.forward(theta, obj.obs)), hyper.fast_lr);
        let fwd = policy.forward(&adapted, &self.valid.obs);
        let lp = policy.log_prob(&adapted, &fwd, &self.valid.actions);
        // −Σ w·A·ratio = Σ c·ratio with c = −w·A.
        let loss = self.valid_coeffs.iter().zip(lp.iter().zip(&self.valid_log_prob)).map(|(c, (l, o))| c.wide() * (l - o).exp()).sum();
        let kl = policy.weighted_kl(&self.inner.adapted, &self.valid_forward, &adapted, &fwd, &self.valid_weights);
        (loss, kl)
    }
}

/// Mean over tasks of a per-task vector, summed in task order (same bits for any thread count).
fn task_mean<F: Float>(per_task: Vec<Vec<F>>) -> Vec<F> {
    let n = F::of(per_task.len() as f64);
    let mut sum = vec![F::ZERO; per_task[0].len()];
    for v in &per_task {
        axpy(F::ONE, v, &mut sum);
    }
    sum.iter_mut().for_each(|x| *x = *x / n);
    sum
}

/// g = mean_i (I − αH_i)∇θ'L_out,i at θ_old (ratios 1).
pub fn meta_gradient<F: Float>(policy: &Policy, theta: &[F], steps: &mut [TaskStep<F>], hyper: &Hyper) -> Vec<F> {
    task_mean(steps.par_iter_mut().map(|s| s.meta_gradient_share(policy, theta, hyper)).collect())
}

/// F v = mean_i J_iᵀ G_i J_i v + damping·v.
pub fn fisher_product<F: Float>(policy: &Policy, theta: &[F], steps: &mut [TaskStep<F>], hyper: &Hyper, v: &[F]) -> Vec<F> {
    let mut out = task_mean(steps.par_iter_mut().map(|s| s.fisher_share(policy, theta, hyper, v)).collect());
    axpy(F::of(hyper.cg_damping), v, &mut out);
    out
}

/// Mean over tasks of (L_out, KL) at a candidate θ.
pub fn surrogate_and_kl<F: Float>(policy: &Policy, theta: &[F], steps: &[TaskStep<F>], hyper: &Hyper) -> (f64, f64) {
    let per_task: Vec<(f64, f64)> = steps.par_iter().map(|s| s.surrogate_and_kl(policy, theta, hyper)).collect();
    let n = per_task.len() as f64;
    let (loss, kl) = per_task.iter().fold((0.0, 0.0), |(a, b), (l, k)| (a + l, b + k));
    (loss / n, kl / n)
}

/// Conjugate gradient for A x = b from x = 0, `iters` iterations at most.
/// Returns x and A x, the latter summed from the products CG already made
/// (A x = Σ α_k A p_k), so the step's quadratic form costs no extra product.
pub fn conjugate_gradient<F: Float>(mut apply: impl FnMut(&[F]) -> Vec<F>, b: &[F], iters: usize) -> (Vec<F>, Vec<F>) {
    let mut x = vec![F::ZERO; b.len()];
    let mut ax = vec![F::ZERO; b.len()];
    let mut r = b.to_vec();
    let mut p = b.to_vec();
    let mut rr = dot(&r, &r);
    for _ in 0..iters {
        if rr < 1e-10 {
            break;
        }
        let ap = apply(&p);
        let alpha = rr / dot(&p, &ap);
        axpy(F::of(alpha), &p, &mut x);
        axpy(F::of(alpha), &ap, &mut ax);
        axpy(F::of(-alpha), &ap, &mut r);
        let rr_next = dot(&r, &r);
        let beta = F::of(rr_next / rr);
        for (p, &r) in p.iter_mut().zip(&r) {
            *p = r + beta * *p;
        }
        rr = rr_next;
    }
    (x, ax)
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
pub fn trpo_step<F: Float>(policy: &Policy, theta: &mut Vec<F>, steps: &mut [TaskStep<F>], hyper: &Hyper) -> StepReport {
    let mut report = StepReport::default();
    let clock = Instant::now();
    let grad = meta_gradient(policy, theta, steps, hyper);
    report.meta_gradient_time = clock.elapsed();

    let clock = Instant::now();
    let (direction, f_direction) = conjugate_gradient(|v| fisher_product(policy, theta, steps, hyper, v), &grad, hyper.cg_iters);
    let shs = 0.5 * dot(&direction, &f_direction);
    let scale = 1.0 / (shs / hyper.max_kl).sqrt();
    report.cg_time = clock.elapsed();

    let clock = Instant::now();
    let loss_before = steps.iter().map(TaskStep::surrogate_at_old).sum::<f64>() / steps.len() as f64;
    report.loss_before = loss_before;
    report.loss_after = loss_before;
    let mut fraction = 1.0;
    for _ in 0..hyper.ls_steps {
        let mut candidate = theta.clone();
        axpy(F::of(-fraction * scale), &direction, &mut candidate);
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
    use crate::numerics::linalg::Mat;
    use rmrl_gts_core::Pcg32;

    fn batch(rng: &mut Pcg32, obs_dim: usize, act_dim: usize, lengths: &[usize]) -> Batch<f64> {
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
        }
    }

    fn setup() -> (Policy, Vec<f64>, Vec<TaskStep<f64>>, Hyper) {
        let policy = Policy::new(2, &[6, 5], 2);
        let mut rng = Pcg32::new(17, 3);
        let mut theta: Vec<f64> = policy.init(&mut rng);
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
        let (policy, theta, mut steps, hyper) = setup();
        assert!(steps.iter().all(|s| s.inner.linearisation.cache.is_some()), "the cached HVP path is the one under test");
        let g = meta_gradient(&policy, &theta, &mut steps, &hyper);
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
        let first_order =
            task_mean(steps.iter().map(|s| policy.gradient(&s.inner.adapted, s.valid_objective(), &s.valid_forward)).collect());
        let gap = g.iter().zip(&first_order).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(gap > 1e3 * worst, "second-order term {gap:e} not resolved");
    }

    #[test]
    fn fisher_product_matches_second_differences_of_the_kl_through_adaptation() {
        let (policy, theta, mut steps, hyper) = setup();
        let mut rng = Pcg32::new(5, 5);
        let mut random = || (0..theta.len()).map(|_| rng.next_unit() - 0.5).collect::<Vec<f64>>();
        let (u, w) = (random(), random());
        let fu = fisher_product(&policy, &theta, &mut steps, &hyper, &u);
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
    fn the_surrogate_at_theta_old_is_the_sum_of_its_coefficients_exactly() {
        let (policy, theta, steps, hyper) = setup();
        for s in &steps {
            let (loss, kl) = s.surrogate_and_kl(&policy, &theta, &hyper);
            assert_eq!(loss, s.surrogate_at_old());
            assert!(kl.abs() < 1e-15, "KL at θ_old {kl:e}");
        }
    }

    #[test]
    fn conjugate_gradient_solves_a_small_spd_system() {
        // A = [[4, 1], [1, 3]], b = [1, 2]: x = [1/11, 7/11].
        let apply = |v: &[f64]| vec![4.0 * v[0] + v[1], v[0] + 3.0 * v[1]];
        let (x, ax) = conjugate_gradient(apply, &[1.0, 2.0], 10);
        assert!((x[0] - 1.0 / 11.0).abs() < 1e-12 && (x[1] - 7.0 / 11.0).abs() < 1e-12);
        // A x from CG's own products equals a fresh product.
        let fresh = apply(&x);
        assert!((ax[0] - fresh[0]).abs() < 1e-12 && (ax[1] - fresh[1]).abs() < 1e-12);
    }

    #[test]
    fn trpo_step_improves_the_surrogate_within_the_trust_region() {
        let (policy, mut theta, mut steps, _) = setup();
        let hyper = Hyper { fast_lr: 0.5, ..Hyper::default() };
        let report = trpo_step(&policy, &mut theta, &mut steps, &hyper);
        assert!(report.accepted);
        assert!(report.loss_after < report.loss_before);
        assert!(report.kl < hyper.max_kl && report.kl > 0.0);
    }
}
