//! The Gaussian MLP policy and its exact derivatives (SPEC §7): what
//! pytorch-maml-rl's `normal_mlp.py` holds, with the derivatives written out.
//!
//! Mean μ(s) from an MLP with tanh hidden layers, a state-independent log-std
//! vector clamped below at log(1e-6). Every loss the trainer needs is a
//! weighted log-likelihood ℓ(θ) = Σ_t c_t·log π_θ(a_t|s_t) (the inner loss,
//! and the outer surrogate's gradient at fixed ratios). This module is the
//! network and its Gaussian; `backprop.rs` gives ∇ℓ; `curvature.rs` gives the
//! exact Hessian-vector product by Pearlmutter's R-operator (a forward and a
//! backward pass of directional derivatives) and the Gauss–Newton (= Fisher,
//! for a Gaussian) product of the mean KL. Both sweeps backwards share one loop.
//! All batch work is matrix products, generic over the float type: the
//! trainer runs f32, the finite-difference proofs run f64.

mod backprop;
mod curvature;

pub use backprop::Backward;
pub use curvature::{FirstLayerCache, KlBatch, Linearisation, Scratch};

use crate::numerics::linalg::{Float, Mat, View, any_cpu, gemm};
use crate::numerics::seeds::standard_normal;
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
pub struct Forward<F> {
    pub hidden: Vec<Mat<F>>,
    pub mean: Mat<F>,
}

/// A batch and the weights of ℓ(θ) = Σ_t c_t log π(a_t|s_t).
#[derive(Clone, Copy, Debug)]
pub struct Objective<'a, F> {
    pub obs: &'a Mat<F>,
    pub actions: &'a Mat<F>,
    pub coeffs: &'a [F],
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

    pub(super) fn layers(&self) -> usize {
        self.sizes.len() - 1
    }

    /// Where layer l's parameters start; layer `layers()` is the log-std.
    pub(super) fn layer_start(&self, l: usize) -> usize {
        (0..l).map(|k| (self.sizes[k] + 1) * self.sizes[k + 1]).sum()
    }

    /// Offsets of layer l's W and b in θ.
    pub(super) fn offsets(&self, l: usize) -> (usize, usize) {
        let start = self.layer_start(l);
        (start, start + self.sizes[l] * self.sizes[l + 1])
    }

    pub(super) fn log_std_offset(&self) -> usize {
        self.layer_start(self.layers())
    }

    pub fn param_count(&self) -> usize {
        self.log_std_offset() + self.act_dim()
    }

    pub(super) fn weights<'a, F: Float>(&self, theta: &'a [F], l: usize) -> (View<'a, F>, &'a [F]) {
        let (w, b) = self.offsets(l);
        let (fan_in, fan_out) = (self.sizes[l], self.sizes[l + 1]);
        (View::new(&theta[w..b], fan_in, fan_out), &theta[b..b + fan_out])
    }

    /// Xavier-uniform weights, zero biases, log-std 0 (drawn in f64, then rounded).
    pub fn init<F: Float>(&self, rng: &mut Pcg32) -> Vec<F> {
        let mut theta = vec![F::ZERO; self.param_count()];
        for l in 0..self.layers() {
            let (w, b) = self.offsets(l);
            let (fan_in, fan_out) = (self.sizes[l], self.sizes[l + 1]);
            let limit = (6.0 / (fan_in + fan_out) as f64).sqrt();
            for x in &mut theta[w..b] {
                *x = F::of(limit * (2.0 * rng.next_unit() - 1.0));
            }
        }
        theta
    }

    /// The effective log-std and, per dimension, whether it moves with θ (not clamped).
    pub fn log_std<F: Float>(&self, theta: &[F]) -> (Vec<f64>, Vec<bool>) {
        let raw = &theta[self.log_std_offset()..];
        (raw.iter().map(|s| s.wide().max(MIN_LOG_STD)).collect(), raw.iter().map(|s| s.wide() >= MIN_LOG_STD).collect())
    }

    /// e^(k·log σ_d) per action dimension, in F.
    pub(super) fn std_power<F: Float>(&self, theta: &[F], k: f64) -> Vec<F> {
        self.log_std(theta).0.iter().map(|s| F::of((k * s).exp())).collect()
    }

    /// μ for a batch of observations (one per row), keeping the activations.
    pub fn forward<F: Float>(&self, theta: &[F], obs: &Mat<F>) -> Forward<F> {
        let n = obs.rows;
        let mut hidden: Vec<Mat<F>> = Vec::with_capacity(self.layers() - 1);
        for l in 0..self.layers() {
            let (w, b) = self.weights(theta, l);
            let input = if l == 0 { obs.view() } else { hidden[l - 1].view() };
            let mut z = Mat::zeros(n, b.len());
            gemm(input, w, F::ZERO, &mut z.data);
            if l + 1 == self.layers() {
                z.add_to_rows(b);
                return Forward { hidden, mean: z };
            }
            tanh_of_biased(&mut z.data, b);
            hidden.push(z);
        }
        unreachable!("a policy has at least one layer")
    }

    /// log π(a_t|s_t) per row, in f64.
    pub fn log_prob<F: Float>(&self, theta: &[F], fwd: &Forward<F>, actions: &Mat<F>) -> Vec<f64> {
        let (log_std, _) = self.log_std(theta);
        let inv_std: Vec<f64> = log_std.iter().map(|s| (-s).exp()).collect();
        let constant: f64 = log_std.iter().map(|s| -s - LOG_SQRT_2PI).sum();
        (0..actions.rows)
            .map(|t| {
                let (a, mu) = (actions.row(t), fwd.mean.row(t));
                let squares: f64 = (0..a.len()).map(|d| ((a[d] - mu[d]).wide() * inv_std[d]).powi(2)).sum();
                constant - 0.5 * squares
            })
            .collect()
    }

    /// Draws a ~ N(μ, σ²) per row.
    pub fn sample<F: Float>(&self, theta: &[F], mean: &Mat<F>, rng: &mut Pcg32) -> Mat<F> {
        let (log_std, _) = self.log_std(theta);
        let mut a = mean.clone();
        for t in 0..a.rows {
            for (d, x) in a.row_mut(t).iter_mut().enumerate() {
                *x += F::of(log_std[d].exp() * standard_normal(rng));
            }
        }
        a
    }

    /// ℓ(θ) = Σ_t c_t log π(a_t|s_t).
    pub fn objective<F: Float>(&self, theta: &[F], obj: Objective<'_, F>) -> f64 {
        let fwd = self.forward(theta, obj.obs);
        self.log_prob(theta, &fwd, obj.actions).iter().zip(obj.coeffs).map(|(lp, c)| c.wide() * lp).sum()
    }

    /// Σ_t w_t KL(N(μ_old, σ_old) ‖ N(μ, σ)) per row, summed over action dimensions.
    pub fn weighted_kl<F: Float>(&self, theta_old: &[F], fwd_old: &Forward<F>, theta: &[F], fwd: &Forward<F>, weights: &[F]) -> f64 {
        let (ls_old, _) = self.log_std(theta_old);
        let (ls, _) = self.log_std(theta);
        let inv_2var: Vec<f64> = ls.iter().map(|s| 0.5 * (-2.0 * s).exp()).collect();
        let constant: f64 = (0..ls.len()).map(|d| ls[d] - ls_old[d] + (2.0 * ls_old[d]).exp() * inv_2var[d] - 0.5).sum();
        (0..fwd.mean.rows)
            .map(|t| {
                let (mo, m) = (fwd_old.mean.row(t), fwd.mean.row(t));
                let squares: f64 = (0..m.len()).map(|d| (mo[d] - m[d]).wide().powi(2) * inv_2var[d]).sum();
                weights[t].wide() * (constant + squares)
            })
            .sum()
    }
}

// The batch passes between the matrix products, compiled for AVX-512 where the
// CPU has it (see `any_cpu`): each is a share of every product's time.
any_cpu! {
/// z ← tanh(z + b) for each row z of the row-major `z`.
pub(super) fn tanh_of_biased<F: Float>(z: &mut [F], b: &[F]) {
    for row in z.chunks_exact_mut(b.len()) {
        row.iter_mut().zip(b).for_each(|(x, &b)| *x = (*x + b).tanh());
    }
}
}

/// The small net and batch of the finite-difference proofs, shared by the
/// tests of the network, its gradient and its curvature products.
#[cfg(test)]
mod fixtures {
    pub(super) use super::{Linearisation, Objective, Policy, Scratch};
    pub(super) use crate::numerics::linalg::{Float, Mat};
    use rmrl_gts_core::Pcg32;

    pub(super) struct Case {
        pub(super) policy: Policy,
        pub(super) theta: Vec<f64>,
        pub(super) obs: Mat<f64>,
        pub(super) actions: Mat<f64>,
        pub(super) coeffs: Vec<f64>,
    }

    pub(super) fn case(seed: u64) -> Case {
        let policy = Policy::new(3, &[5, 4], 2);
        let mut rng = Pcg32::new(seed, 1);
        let mut theta: Vec<f64> = policy.init(&mut rng);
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

    pub(super) fn objective(c: &Case) -> Objective<'_, f64> {
        Objective { obs: &c.obs, actions: &c.actions, coeffs: &c.coeffs }
    }

    pub(super) fn perturbed(theta: &[f64], v: &[f64], eps: f64) -> Vec<f64> {
        theta.iter().zip(v).map(|(t, v)| t + eps * v).collect()
    }

    pub(super) fn max_rel_error<F: Float>(a: &[F], b: &[f64]) -> f64 {
        let scale = b.iter().fold(1e-8f64, |m, x| m.max(x.abs()));
        a.iter().zip(b).map(|(x, y)| (x.wide() - y).abs()).fold(0.0, f64::max) / scale
    }

    pub(super) fn hvp_of<F: Float>(p: &Policy, theta: &[F], obj: Objective<'_, F>, v: &[F], cached: bool) -> Vec<F> {
        let forward = p.forward(theta, obj.obs);
        let (_, backward) = p.gradient_with_passes(theta, obj, &forward);
        let cache = cached.then(|| p.first_layer_cache(obj.obs, &forward, &backward));
        let mut out = vec![F::ZERO; theta.len()];
        p.hvp(theta, obj, &Linearisation { forward, backward, cache }, v, &mut Scratch::default(), &mut out);
        out
    }

    pub(super) fn kl_product_of<F: Float>(p: &Policy, theta: &[F], obs: &Mat<F>, weights: &[F], u: &[F]) -> Vec<F> {
        let fwd = p.forward(theta, obs);
        let mut out = vec![F::ZERO; theta.len()];
        p.kl_hessian_product(theta, super::KlBatch { obs, fwd: &fwd, weights }, u, &mut Scratch::default(), &mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::backprop::times_tanh_slope;
    use super::curvature::{r_delta_of_tanh, r_tanh_of_biased};
    use super::fixtures::*;
    use super::tanh_of_biased;
    use rmrl_gts_core::Pcg32;

    #[test]
    fn the_f32_instance_agrees_with_the_proven_f64_one() {
        // Same inputs rounded to f32 (a 64-wide net, 200 rows): gradient, HVP (cached)
        // and KL product within 1e-4 of the largest entry. Measured: 1e-6 … 1e-5.
        let p = Policy::new(3, &[64, 64], 2);
        let mut rng = Pcg32::new(21, 2);
        let theta: Vec<f64> = p.init(&mut rng);
        let n = 200;
        let mut draw = |k: usize, lo: f64| (0..k).map(|_| rng.next_unit() + lo).collect::<Vec<f64>>();
        let (obs, actions, coeffs) = (Mat::from_vec(n, 3, draw(n * 3, -0.5)), Mat::from_vec(n, 2, draw(n * 2, -0.5)), draw(n, -0.4));
        let (v, weights) = (draw(theta.len(), -0.5), vec![1.0 / n as f64; n]);
        let narrow = |x: &[f64]| x.iter().map(|&y| y as f32).collect::<Vec<f32>>();
        let narrow_mat = |m: &Mat<f64>| Mat::from_vec(m.rows, m.cols, narrow(&m.data));
        let (theta32, obs32, actions32, coeffs32, v32, weights32) =
            (narrow(&theta), narrow_mat(&obs), narrow_mat(&actions), narrow(&coeffs), narrow(&v), narrow(&weights));
        let obj = Objective { obs: &obs, actions: &actions, coeffs: &coeffs };
        let obj32 = Objective { obs: &obs32, actions: &actions32, coeffs: &coeffs32 };
        let g = p.gradient(&theta, obj, &p.forward(&theta, &obs));
        let g32 = p.gradient(&theta32, obj32, &p.forward(&theta32, &obs32));
        let hv = hvp_of(&p, &theta, obj, &v, false);
        let hv32 = hvp_of(&p, &theta32, obj32, &v32, true);
        let gv = kl_product_of(&p, &theta, &obs, &weights, &v);
        let gv32 = kl_product_of(&p, &theta32, &obs32, &weights32, &v32);
        for (name, a, b) in [("gradient", &g32, &g), ("HVP", &hv32, &hv), ("KL product", &gv32, &gv)] {
            let err = max_rel_error(a, b);
            assert!(err < 1e-4, "{name}: f32 vs f64 relative error {err:e}");
        }
    }

    #[test]
    fn the_batch_passes_equal_their_scalar_formulas_bit_for_bit() {
        // `any_cpu!` runs these 16 lanes wide where the CPU has AVX-512: the same
        // operations in the same order must give the same f32 bits as one element
        // at a time. 37 × 67 elements: rows that are not a multiple of the lanes,
        // and a 15-element tail.
        let (rows, cols) = (37, 67);
        let mut rng = Pcg32::new(9, 4);
        let mut draw = |k: usize| (0..k).map(|_| (2.0 * rng.next_unit() - 1.0) as f32).collect::<Vec<f32>>();
        let (x, h, r_h, e, b) = (draw(rows * cols), draw(rows * cols), draw(rows * cols), draw(rows * cols), draw(cols));
        let col = |i: usize| i % cols;
        let two = 2.0f32;

        let mut got = x.clone();
        tanh_of_biased(&mut got, &b);
        assert!(got.iter().enumerate().all(|(i, &g)| g == Float::tanh(x[i] + b[col(i)])));

        let mut got = x.clone();
        times_tanh_slope(&mut got, &h);
        assert!(got.iter().enumerate().all(|(i, &g)| g == x[i] * (1.0 - h[i] * h[i])));

        let mut got = x.clone();
        r_tanh_of_biased(&mut got, &b, &h);
        assert!(got.iter().enumerate().all(|(i, &g)| g == (x[i] + b[col(i)]) * (1.0 - h[i] * h[i])));

        let mut got = x.clone();
        r_delta_of_tanh(&mut got, &h, &r_h, &e);
        assert!(got.iter().enumerate().all(|(i, &g)| g == x[i] * (1.0 - h[i] * h[i]) - two * e[i] * h[i] * r_h[i]));

        let mut sums = b.clone();
        Mat::from_vec(rows, cols, x.clone()).add_column_sums(&mut sums);
        assert!((0..cols).all(|j| sums[j] == (0..rows).fold(b[j], |s, i| s + x[i * cols + j])));
    }

    #[test]
    fn xavier_init_respects_its_limit_and_zeroes_biases() {
        let p = Policy::new(2, &[64, 64], 2);
        assert_eq!(p.param_count(), 2 * 64 + 64 + 64 * 64 + 64 + 64 * 2 + 2 + 2);
        let theta: Vec<f64> = p.init(&mut Pcg32::new(0, 0));
        let (w, b) = p.offsets(1);
        let limit = (6.0f64 / 128.0).sqrt();
        assert!(theta[w..b].iter().all(|x| x.abs() <= limit));
        assert!(theta[b..b + 64].iter().all(|&x| x == 0.0));
        assert!(theta[p.log_std_offset()..].iter().all(|&x| x == 0.0));
        // The f32 init is the f64 one rounded.
        let theta32: Vec<f32> = p.init(&mut Pcg32::new(0, 0));
        assert!(theta32.iter().zip(&theta).all(|(a, b)| *a == *b as f32));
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
