//! The Gaussian MLP policy and its exact derivatives (SPEC §7).
//!
//! Mean μ(s) from an MLP with tanh hidden layers, a state-independent log-std
//! vector clamped below at log(1e-6). Every loss the trainer needs is a
//! weighted log-likelihood ℓ(θ) = Σ_t c_t·log π_θ(a_t|s_t) (the inner loss,
//! and the outer surrogate's gradient at fixed ratios), so this module gives
//! its gradient and its exact Hessian-vector product by Pearlmutter's
//! R-operator — a forward and a backward pass of directional derivatives —
//! and the Gauss–Newton (= Fisher, for a Gaussian) product of the mean KL.
//! All batch work is matrix products.

use crate::linalg::{Mat, View, gemm};
use rmrl_gts_core::Pcg32;

/// log(1e-6): the log-std clamp.
pub const MIN_LOG_STD: f64 = -13.815_510_557_964_274;
const LOG_SQRT_2PI: f64 = 0.918_938_533_204_672_8;

/// The network's shape; parameters live in a flat vector θ laid out layer by
/// layer as W (fan_in × fan_out, row-major) then b, and the log-std last.
#[derive(Clone, Debug, PartialEq)]
pub struct Policy {
    sizes: Vec<usize>,
}

/// The activations of a batch: `hidden[l]` is h_{l+1} = tanh(z_{l+1}); `mean` is μ.
#[derive(Clone, Debug)]
pub struct Forward {
    pub hidden: Vec<Mat>,
    pub mean: Mat,
}

/// What the gradient pass leaves for the Hessian-vector product: δ_l = ∂ℓ/∂z_l per
/// layer output and e_l = ∂ℓ/∂h_l per hidden layer.
#[derive(Clone, Debug)]
pub struct Backward {
    delta: Vec<Mat>,
    e: Vec<Mat>,
}

/// A batch and the weights of ℓ(θ) = Σ_t c_t log π(a_t|s_t).
#[derive(Clone, Copy, Debug)]
pub struct Objective<'a> {
    pub obs: &'a Mat,
    pub actions: &'a Mat,
    pub coeffs: &'a [f64],
}

impl Policy {
    /// `obs_dim → hidden… → act_dim`.
    pub fn new(obs_dim: usize, hidden: &[usize], act_dim: usize) -> Self {
        let mut sizes = vec![obs_dim];
        sizes.extend_from_slice(hidden);
        sizes.push(act_dim);
        Policy { sizes }
    }

    pub fn obs_dim(&self) -> usize {
        self.sizes[0]
    }

    pub fn act_dim(&self) -> usize {
        *self.sizes.last().unwrap()
    }

    fn layers(&self) -> usize {
        self.sizes.len() - 1
    }

    /// Where layer l's parameters start; layer `layers()` is the log-std.
    fn layer_start(&self, l: usize) -> usize {
        (0..l).map(|k| (self.sizes[k] + 1) * self.sizes[k + 1]).sum()
    }

    /// Offsets of layer l's W and b in θ.
    fn offsets(&self, l: usize) -> (usize, usize) {
        let start = self.layer_start(l);
        (start, start + self.sizes[l] * self.sizes[l + 1])
    }

    fn log_std_offset(&self) -> usize {
        self.layer_start(self.layers())
    }

    pub fn param_count(&self) -> usize {
        self.log_std_offset() + self.act_dim()
    }

    fn weights<'a>(&self, theta: &'a [f64], l: usize) -> (View<'a>, &'a [f64]) {
        let (w, b) = self.offsets(l);
        let (fan_in, fan_out) = (self.sizes[l], self.sizes[l + 1]);
        (View::new(&theta[w..b], fan_in, fan_out), &theta[b..b + fan_out])
    }

    /// Xavier-uniform weights, zero biases, log-std 0.
    pub fn init(&self, rng: &mut Pcg32) -> Vec<f64> {
        let mut theta = vec![0.0; self.param_count()];
        for l in 0..self.layers() {
            let (w, b) = self.offsets(l);
            let (fan_in, fan_out) = (self.sizes[l], self.sizes[l + 1]);
            let limit = (6.0 / (fan_in + fan_out) as f64).sqrt();
            for x in &mut theta[w..b] {
                *x = limit * (2.0 * rng.next_unit() - 1.0);
            }
        }
        theta
    }

    /// The effective log-std and, per dimension, whether it moves with θ (not clamped).
    pub fn log_std(&self, theta: &[f64]) -> (Vec<f64>, Vec<bool>) {
        let raw = &theta[self.log_std_offset()..];
        (raw.iter().map(|&s| s.max(MIN_LOG_STD)).collect(), raw.iter().map(|&s| s >= MIN_LOG_STD).collect())
    }

    /// μ for a batch of observations (one per row), keeping the activations.
    pub fn forward(&self, theta: &[f64], obs: &Mat) -> Forward {
        let n = obs.rows;
        let mut hidden: Vec<Mat> = Vec::with_capacity(self.layers() - 1);
        for l in 0..self.layers() {
            let (w, b) = self.weights(theta, l);
            let input = if l == 0 { obs.view() } else { hidden[l - 1].view() };
            let mut z = Mat::zeros(n, b.len());
            for i in 0..n {
                z.row_mut(i).copy_from_slice(b);
            }
            gemm(1.0, input, w, 1.0, &mut z.data);
            if l + 1 == self.layers() {
                return Forward { hidden, mean: z };
            }
            z.data.iter_mut().for_each(|x| *x = x.tanh());
            hidden.push(z);
        }
        unreachable!("a policy has at least one layer")
    }

    /// log π(a_t|s_t) per row.
    pub fn log_prob(&self, theta: &[f64], fwd: &Forward, actions: &Mat) -> Vec<f64> {
        let (log_std, _) = self.log_std(theta);
        (0..actions.rows)
            .map(|t| {
                let (a, mu) = (actions.row(t), fwd.mean.row(t));
                (0..a.len())
                    .map(|d| {
                        let r = (a[d] - mu[d]) * (-log_std[d]).exp();
                        -0.5 * r * r - log_std[d] - LOG_SQRT_2PI
                    })
                    .sum()
            })
            .collect()
    }

    /// Draws a ~ N(μ, σ²) per row.
    pub fn sample(&self, theta: &[f64], mean: &Mat, rng: &mut Pcg32) -> Mat {
        let (log_std, _) = self.log_std(theta);
        let mut a = mean.clone();
        for t in 0..a.rows {
            for (d, x) in a.row_mut(t).iter_mut().enumerate() {
                *x += log_std[d].exp() * standard_normal(rng);
            }
        }
        a
    }

    /// ℓ(θ) = Σ_t c_t log π(a_t|s_t).
    pub fn objective(&self, theta: &[f64], obj: Objective<'_>) -> f64 {
        let fwd = self.forward(theta, obj.obs);
        self.log_prob(theta, &fwd, obj.actions).iter().zip(obj.coeffs).map(|(lp, c)| c * lp).sum()
    }

    /// ∇ℓ(θ), and the pass's intermediates for `hvp`.
    pub fn gradient(&self, theta: &[f64], obj: Objective<'_>, fwd: &Forward) -> (Vec<f64>, Backward) {
        let (log_std, free) = self.log_std(theta);
        let inv_var: Vec<f64> = log_std.iter().map(|s| (-2.0 * s).exp()).collect();
        let mut grad = vec![0.0; self.param_count()];
        let mut g_mu = fwd.mean.clone();
        let ls = self.log_std_offset();
        for t in 0..g_mu.rows {
            let (a, c) = (obj.actions.row(t), obj.coeffs[t]);
            for (d, g) in g_mu.row_mut(t).iter_mut().enumerate() {
                let diff = a[d] - *g;
                *g = c * diff * inv_var[d];
                if free[d] {
                    grad[ls + d] += c * (diff * diff * inv_var[d] - 1.0);
                }
            }
        }
        let bwd = self.backpropagate(theta, obj.obs, fwd, g_mu, &mut grad);
        (grad, bwd)
    }

    /// Backward pass from δ_L = ∂ℓ/∂μ: adds the weight and bias gradients into `grad`.
    fn backpropagate(&self, theta: &[f64], obs: &Mat, fwd: &Forward, g_mu: Mat, grad: &mut [f64]) -> Backward {
        let layers = self.layers();
        let mut delta = vec![Mat::zeros(0, 0); layers];
        let mut e = vec![Mat::zeros(0, 0); layers];
        delta[layers - 1] = g_mu;
        for l in (0..layers).rev() {
            let (w_at, b_at) = self.offsets(l);
            let input = if l == 0 { obs.view() } else { fwd.hidden[l - 1].view() };
            let d = &delta[l];
            gemm(1.0, input.t(), d.view(), 1.0, &mut grad[w_at..b_at]);
            add_column_sums(d, &mut grad[b_at..b_at + d.cols]);
            if l > 0 {
                let (w, _) = self.weights(theta, l);
                let mut e_l = Mat::zeros(d.rows, self.sizes[l]);
                gemm(1.0, d.view(), w.t(), 0.0, &mut e_l.data);
                let h = &fwd.hidden[l - 1];
                let mut d_prev = e_l.clone();
                for (x, h) in d_prev.data.iter_mut().zip(&h.data) {
                    *x *= 1.0 - h * h;
                }
                delta[l - 1] = d_prev;
                e[l] = e_l;
            }
        }
        Backward { delta, e }
    }

    /// Directional derivatives of the activations along v: R{h_l} and R{μ} = J_μ v.
    fn r_forward(&self, theta: &[f64], obs: &Mat, fwd: &Forward, v: &[f64]) -> (Vec<Mat>, Mat) {
        let n = obs.rows;
        let mut r_hidden: Vec<Mat> = Vec::with_capacity(self.layers() - 1);
        for l in 0..self.layers() {
            let (vw, vb) = self.weights(v, l);
            let input = if l == 0 { obs.view() } else { fwd.hidden[l - 1].view() };
            let mut rz = Mat::zeros(n, vb.len());
            for i in 0..n {
                rz.row_mut(i).copy_from_slice(vb);
            }
            gemm(1.0, input, vw, 1.0, &mut rz.data);
            if l > 0 {
                let (w, _) = self.weights(theta, l);
                gemm(1.0, r_hidden[l - 1].view(), w, 1.0, &mut rz.data);
            }
            if l + 1 == self.layers() {
                return (r_hidden, rz);
            }
            for (x, h) in rz.data.iter_mut().zip(&fwd.hidden[l].data) {
                *x *= 1.0 - h * h;
            }
            r_hidden.push(rz);
        }
        unreachable!("a policy has at least one layer")
    }

    /// The exact Hessian-vector product ∇²ℓ(θ)·v (Pearlmutter's R-operator).
    pub fn hvp(&self, theta: &[f64], obj: Objective<'_>, fwd: &Forward, bwd: &Backward, v: &[f64]) -> Vec<f64> {
        let (log_std, free) = self.log_std(theta);
        let inv_var: Vec<f64> = log_std.iter().map(|s| (-2.0 * s).exp()).collect();
        let ls = self.log_std_offset();
        let v_ls: Vec<f64> = (0..self.act_dim()).map(|d| if free[d] { v[ls + d] } else { 0.0 }).collect();
        let (r_hidden, r_mu) = self.r_forward(theta, obj.obs, fwd, v);
        let mut out = vec![0.0; self.param_count()];
        // R{∂ℓ/∂μ} and R{∂ℓ/∂log σ}: d(1/σ²) = −2/σ²·d log σ.
        let mut r_delta = r_mu.clone();
        for t in 0..r_delta.rows {
            let (a, mu, c) = (obj.actions.row(t), fwd.mean.row(t), obj.coeffs[t]);
            for (d, r) in r_delta.row_mut(t).iter_mut().enumerate() {
                let diff = a[d] - mu[d];
                let r_mu_d = *r;
                *r = c * inv_var[d] * (-r_mu_d - 2.0 * diff * v_ls[d]);
                if free[d] {
                    out[ls + d] += c * inv_var[d] * (-2.0 * diff * r_mu_d - 2.0 * diff * diff * v_ls[d]);
                }
            }
        }
        for l in (0..self.layers()).rev() {
            let (w_at, b_at) = self.offsets(l);
            let input = if l == 0 { obj.obs.view() } else { fwd.hidden[l - 1].view() };
            gemm(1.0, input.t(), r_delta.view(), 1.0, &mut out[w_at..b_at]);
            if l > 0 {
                gemm(1.0, r_hidden[l - 1].view().t(), bwd.delta[l].view(), 1.0, &mut out[w_at..b_at]);
            }
            add_column_sums(&r_delta, &mut out[b_at..b_at + r_delta.cols]);
            if l > 0 {
                let (w, _) = self.weights(theta, l);
                let (vw, _) = self.weights(v, l);
                let mut r_e = Mat::zeros(r_delta.rows, self.sizes[l]);
                gemm(1.0, r_delta.view(), w.t(), 0.0, &mut r_e.data);
                gemm(1.0, bwd.delta[l].view(), vw.t(), 1.0, &mut r_e.data);
                let (h, rh, e) = (&fwd.hidden[l - 1], &r_hidden[l - 1], &bwd.e[l]);
                for i in 0..r_e.data.len() {
                    let hi = h.data[i];
                    r_e.data[i] = r_e.data[i] * (1.0 - hi * hi) - 2.0 * e.data[i] * hi * rh.data[i];
                }
                r_delta = r_e;
            }
        }
        out
    }

    /// G·u for the batch's weighted mean KL(π_θ ‖ π_θ+) at θ+ = θ: exact for a
    /// Gaussian, J_μᵀ diag(w/σ²) J_μ u for the mean and 2·Σw·u for each free log-std.
    pub fn kl_hessian_product(&self, theta: &[f64], obs: &Mat, fwd: &Forward, weights: &[f64], u: &[f64]) -> Vec<f64> {
        let (log_std, free) = self.log_std(theta);
        let (_, mut y) = self.r_forward(theta, obs, fwd, u);
        for t in 0..y.rows {
            for (d, x) in y.row_mut(t).iter_mut().enumerate() {
                *x *= weights[t] * (-2.0 * log_std[d]).exp();
            }
        }
        let mut out = vec![0.0; self.param_count()];
        self.backpropagate(theta, obs, fwd, y, &mut out);
        let total: f64 = weights.iter().sum();
        let ls = self.log_std_offset();
        for d in 0..self.act_dim() {
            if free[d] {
                out[ls + d] += 2.0 * total * u[ls + d];
            }
        }
        out
    }

    /// Σ_t w_t KL(N(μ_old, σ_old) ‖ N(μ, σ)) per row, summed over action dimensions.
    pub fn weighted_kl(&self, theta_old: &[f64], fwd_old: &Forward, theta: &[f64], fwd: &Forward, weights: &[f64]) -> f64 {
        let (ls_old, _) = self.log_std(theta_old);
        let (ls, _) = self.log_std(theta);
        (0..fwd.mean.rows)
            .map(|t| {
                let (mo, m) = (fwd_old.mean.row(t), fwd.mean.row(t));
                let kl: f64 = (0..m.len())
                    .map(|d| {
                        let var = (2.0 * ls[d]).exp();
                        let var_old = (2.0 * ls_old[d]).exp();
                        ls[d] - ls_old[d] + (var_old + (mo[d] - m[d]).powi(2)) / (2.0 * var) - 0.5
                    })
                    .sum();
                weights[t] * kl
            })
            .sum()
    }
}

fn add_column_sums(m: &Mat, out: &mut [f64]) {
    for i in 0..m.rows {
        for (o, x) in out.iter_mut().zip(m.row(i)) {
            *o += x;
        }
    }
}

/// A standard normal draw by Box–Muller (one of the pair; simple and reproducible).
pub fn standard_normal(rng: &mut Pcg32) -> f64 {
    let u1 = 1.0 - rng.next_unit(); // (0, 1]
    let u2 = rng.next_unit();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    //! Finite-difference proofs of every derivative, in f64, on a small net.
    use super::*;

    struct Case {
        policy: Policy,
        theta: Vec<f64>,
        obs: Mat,
        actions: Mat,
        coeffs: Vec<f64>,
    }

    fn case(seed: u64) -> Case {
        let policy = Policy::new(3, &[5, 4], 2);
        let mut rng = Pcg32::new(seed, 1);
        let mut theta = policy.init(&mut rng);
        let ls = policy.log_std_offset();
        theta[ls] = -0.3;
        theta[ls + 1] = 0.2;
        // Non-zero biases so that every parameter is exercised.
        for x in theta.iter_mut().take(ls) {
            *x += 0.1 * (rng.next_unit() - 0.5);
        }
        let n = 7;
        let obs = Mat::from_vec(n, 3, (0..n * 3).map(|_| 2.0 * rng.next_unit() - 1.0).collect());
        let actions = Mat::from_vec(n, 2, (0..n * 2).map(|_| rng.next_unit() - 0.5).collect());
        let coeffs = (0..n).map(|_| rng.next_unit() - 0.4).collect();
        Case { policy, theta, obs, actions, coeffs }
    }

    fn objective(c: &Case) -> Objective<'_> {
        Objective { obs: &c.obs, actions: &c.actions, coeffs: &c.coeffs }
    }

    fn perturbed(theta: &[f64], v: &[f64], eps: f64) -> Vec<f64> {
        theta.iter().zip(v).map(|(t, v)| t + eps * v).collect()
    }

    fn max_rel_error(a: &[f64], b: &[f64]) -> f64 {
        let scale = b.iter().fold(1e-8f64, |m, x| m.max(x.abs()));
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
    }

    #[test]
    fn gradient_matches_central_differences() {
        let c = case(1);
        let fwd = c.policy.forward(&c.theta, &c.obs);
        let (grad, _) = c.policy.gradient(&c.theta, objective(&c), &fwd);
        let eps = 1e-6;
        let fd: Vec<f64> = (0..c.theta.len())
            .map(|i| {
                let mut e = vec![0.0; c.theta.len()];
                e[i] = 1.0;
                let up = c.policy.objective(&perturbed(&c.theta, &e, eps), objective(&c));
                let down = c.policy.objective(&perturbed(&c.theta, &e, -eps), objective(&c));
                (up - down) / (2.0 * eps)
            })
            .collect();
        let err = max_rel_error(&grad, &fd);
        assert!(err < 1e-7, "gradient relative error {err:e}");
    }

    #[test]
    fn hessian_vector_product_matches_differences_of_the_gradient() {
        let c = case(2);
        let mut rng = Pcg32::new(9, 9);
        let v: Vec<f64> = (0..c.theta.len()).map(|_| rng.next_unit() - 0.5).collect();
        let fwd = c.policy.forward(&c.theta, &c.obs);
        let (_, bwd) = c.policy.gradient(&c.theta, objective(&c), &fwd);
        let hv = c.policy.hvp(&c.theta, objective(&c), &fwd, &bwd, &v);
        let eps = 1e-5;
        let grad_at = |t: &[f64]| c.policy.gradient(t, objective(&c), &c.policy.forward(t, &c.obs)).0;
        let up = grad_at(&perturbed(&c.theta, &v, eps));
        let down = grad_at(&perturbed(&c.theta, &v, -eps));
        let fd: Vec<f64> = up.iter().zip(&down).map(|(u, d)| (u - d) / (2.0 * eps)).collect();
        let err = max_rel_error(&hv, &fd);
        assert!(err < 1e-7, "HVP relative error {err:e}");
    }

    #[test]
    fn kl_hessian_product_matches_second_differences_of_the_kl() {
        // wᵀGu by polarisation of second differences of KL(π_θ ‖ π_θ+εx) at ε = 0.
        let c = case(3);
        let weights: Vec<f64> = (0..c.obs.rows).map(|t| 1.0 / (t as f64 + 2.0)).collect();
        let mut rng = Pcg32::new(4, 4);
        let mut random = || (0..c.theta.len()).map(|_| rng.next_unit() - 0.5).collect::<Vec<f64>>();
        let (u, w) = (random(), random());
        let fwd = c.policy.forward(&c.theta, &c.obs);
        let gu = c.policy.kl_hessian_product(&c.theta, &c.obs, &fwd, &weights, &u);
        let kl_along = |x: &[f64], eps: f64| {
            let t = perturbed(&c.theta, x, eps);
            c.policy.weighted_kl(&c.theta, &fwd, &t, &c.policy.forward(&t, &c.obs), &weights)
        };
        let quadratic = |x: &[f64]| {
            let eps = 1e-4;
            (kl_along(x, eps) + kl_along(x, -eps)) / (eps * eps) // KL(θ) = 0 and ∇KL(θ) = 0
        };
        let plus: Vec<f64> = u.iter().zip(&w).map(|(a, b)| a + b).collect();
        let minus: Vec<f64> = u.iter().zip(&w).map(|(a, b)| a - b).collect();
        let fd = (quadratic(&plus) - quadratic(&minus)) / 4.0;
        let exact: f64 = w.iter().zip(&gu).map(|(a, b)| a * b).sum();
        assert!((exact - fd).abs() < 1e-6 * exact.abs().max(1.0), "wᵀGu {exact} vs {fd}");
    }

    #[test]
    fn clamped_log_std_has_no_gradient_or_curvature() {
        let mut c = case(4);
        let ls = c.policy.log_std_offset();
        c.theta[ls] = -20.0;
        let fwd = c.policy.forward(&c.theta, &c.obs);
        let (grad, bwd) = c.policy.gradient(&c.theta, objective(&c), &fwd);
        assert_eq!(grad[ls], 0.0);
        let mut v = vec![0.0; c.theta.len()];
        v[ls] = 1.0;
        let hv = c.policy.hvp(&c.theta, objective(&c), &fwd, &bwd, &v);
        assert!(hv.iter().all(|&x| x == 0.0));
    }

    #[test]
    fn xavier_init_respects_its_limit_and_zeroes_biases() {
        let p = Policy::new(2, &[64, 64], 2);
        assert_eq!(p.param_count(), 2 * 64 + 64 + 64 * 64 + 64 + 64 * 2 + 2 + 2);
        let theta = p.init(&mut Pcg32::new(0, 0));
        let (w, b) = p.offsets(1);
        let limit = (6.0f64 / 128.0).sqrt();
        assert!(theta[w..b].iter().all(|x| x.abs() <= limit));
        assert!(theta[b..b + 64].iter().all(|&x| x == 0.0));
        assert!(theta[p.log_std_offset()..].iter().all(|&x| x == 0.0));
    }

    #[test]
    fn log_prob_of_a_standard_normal_worked_by_hand() {
        // One layer 1 → 1 with W = 0, b = 0, log σ = 0: log π(a = 1) = −½ − ½ log 2π.
        let p = Policy::new(1, &[], 1);
        let theta = vec![0.0; p.param_count()];
        let obs = Mat::from_vec(1, 1, vec![0.3]);
        let fwd = p.forward(&theta, &obs);
        let lp = p.log_prob(&theta, &fwd, &Mat::from_vec(1, 1, vec![1.0]));
        assert!((lp[0] - (-0.5 - 0.5 * (2.0 * std::f64::consts::PI).ln())).abs() < 1e-15);
    }
}
