//! The Gaussian MLP policy and its exact derivatives (SPEC §7).
//!
//! Mean μ(s) from an MLP with tanh hidden layers, a state-independent log-std
//! vector clamped below at log(1e-6). Every loss the trainer needs is a
//! weighted log-likelihood ℓ(θ) = Σ_t c_t·log π_θ(a_t|s_t) (the inner loss,
//! and the outer surrogate's gradient at fixed ratios), so this module gives
//! its gradient and its exact Hessian-vector product by Pearlmutter's
//! R-operator — a forward and a backward pass of directional derivatives —
//! and the Gauss–Newton (= Fisher, for a Gaussian) product of the mean KL.
//! All batch work is matrix products, generic over the float type: the
//! trainer runs f32, the finite-difference proofs run f64.

use crate::linalg::{Float, Mat, View, any_cpu, axpy, dot_lanes, gemm};
use rmrl_gts_core::Pcg32;
use std::ops::Range;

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

/// What the gradient pass leaves for the Hessian-vector product: δ_l = ∂ℓ/∂z_l
/// and e_l = ∂ℓ/∂h_l for every layer l ≥ 1 (index 0 stays empty).
#[derive(Clone, Debug)]
pub struct Backward<F> {
    delta: Vec<Mat<F>>,
    e: Vec<Mat<F>>,
}

/// A batch and the weights of ℓ(θ) = Σ_t c_t log π(a_t|s_t).
#[derive(Clone, Copy, Debug)]
pub struct Objective<'a, F> {
    pub obs: &'a Mat<F>,
    pub actions: &'a Mat<F>,
    pub coeffs: &'a [F],
}

/// Batch-sized buffers of the curvature products, kept per task so that the
/// conjugate gradient's products allocate nothing.
#[derive(Debug, Default)]
pub struct Scratch<F> {
    r_hidden: Vec<Mat<F>>,
    r_mean: Mat<F>,
    current: Mat<F>,
    next: Mat<F>,
}

/// K\[m\]\[j\]\[i\] = Σ_t x̃_tm (1 − h_tj²) δ_ti for the first layer's input x̃ = [s, 1],
/// its activations h and the second layer's δ of a fixed gradient pass. With it,
/// the two terms of the HVP that pair a direction in W₁, W₂ with the fixed
/// backward pass cost (d+1)·h₁·h₂ each instead of N·h₁·h₂ (two of the six
/// batch-sized GEMMs of a 2-hidden-layer HVP). Building it costs (d+1) GEMMs
/// of that size, so it pays when d + 1 < 2·(number of HVPs); see `cache_pays`.
#[derive(Clone, Debug)]
pub struct FirstLayerCache<F> {
    k: Vec<F>,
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

    fn weights<'a, F: Float>(&self, theta: &'a [F], l: usize) -> (View<'a, F>, &'a [F]) {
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
    fn std_power<F: Float>(&self, theta: &[F], k: f64) -> Vec<F> {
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
            gemm(F::ONE, input, w, F::ZERO, &mut z.data);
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

    /// ∇ℓ(θ).
    pub fn gradient<F: Float>(&self, theta: &[F], obj: Objective<'_, F>, fwd: &Forward<F>) -> Vec<F> {
        self.gradient_pass(theta, obj, fwd, None)
    }

    /// ∇ℓ(θ), and the pass's intermediates for `hvp`.
    pub fn gradient_with_passes<F: Float>(&self, theta: &[F], obj: Objective<'_, F>, fwd: &Forward<F>) -> (Vec<F>, Backward<F>) {
        let layers = self.layers();
        let mut keep = Backward { delta: vec![Mat::default(); layers], e: vec![Mat::default(); layers] };
        let grad = self.gradient_pass(theta, obj, fwd, Some(&mut keep));
        (grad, keep)
    }

    fn gradient_pass<F: Float>(&self, theta: &[F], obj: Objective<'_, F>, fwd: &Forward<F>, keep: Option<&mut Backward<F>>) -> Vec<F> {
        let (_, free) = self.log_std(theta);
        let inv_var = self.std_power(theta, -2.0);
        let mut grad = vec![F::ZERO; self.param_count()];
        let mut scratch = Scratch::default();
        let g_mu = &mut scratch.current;
        g_mu.clone_from(&fwd.mean);
        let ls = self.log_std_offset();
        let mut g_ls = vec![0.0; self.act_dim()];
        for t in 0..g_mu.rows {
            let (a, c) = (obj.actions.row(t), obj.coeffs[t]);
            for (d, g) in g_mu.row_mut(t).iter_mut().enumerate() {
                let diff = a[d] - *g;
                *g = c * diff * inv_var[d];
                g_ls[d] += (c * (diff * diff * inv_var[d] - F::ONE)).wide();
            }
        }
        for d in 0..self.act_dim() {
            if free[d] {
                grad[ls + d] = F::of(g_ls[d]);
            }
        }
        self.backpropagate(theta, obj.obs, fwd, 0..obj.obs.rows, &mut scratch, &mut grad, keep);
        grad
    }

    /// Backward pass over `rows` from δ_L = ∂ℓ/∂μ of those rows in `s.current`:
    /// adds the weight and bias gradients into `grad`, and records δ_l, e_l
    /// (l ≥ 1) in `keep` if given (then `rows` must be the whole batch).
    #[allow(clippy::too_many_arguments)]
    fn backpropagate<F: Float>(
        &self,
        theta: &[F],
        obs: &Mat<F>,
        fwd: &Forward<F>,
        rows: Range<usize>,
        s: &mut Scratch<F>,
        grad: &mut [F],
        mut keep: Option<&mut Backward<F>>,
    ) {
        for l in (0..self.layers()).rev() {
            let (w_at, b_at) = self.offsets(l);
            let input = if l == 0 { obs.rows_view(rows.clone()) } else { fwd.hidden[l - 1].rows_view(rows.clone()) };
            gemm(F::ONE, input.t(), s.current.view(), F::ONE, &mut grad[w_at..b_at]);
            s.current.add_column_sums(&mut grad[b_at..b_at + s.current.cols]);
            if l == 0 {
                break;
            }
            let (w, _) = self.weights(theta, l);
            s.next.reshape(s.current.rows, self.sizes[l]);
            gemm(F::ONE, s.current.view(), w.t(), F::ZERO, &mut s.next.data);
            if let Some(k) = keep.as_deref_mut() {
                k.delta[l].clone_from(&s.current);
                k.e[l].clone_from(&s.next);
            }
            times_tanh_slope(&mut s.next.data, fwd.hidden[l - 1].rows_data(rows.clone()));
            std::mem::swap(&mut s.current, &mut s.next);
        }
    }

    /// Directional derivatives along v of the activations of `rows`: R{h_l}
    /// into `s.r_hidden`, R{μ} = J_μ v into `s.r_mean`.
    fn r_forward<F: Float>(&self, theta: &[F], obs: &Mat<F>, fwd: &Forward<F>, v: &[F], rows: Range<usize>, s: &mut Scratch<F>) {
        let layers = self.layers();
        s.r_hidden.resize_with(layers - 1, Mat::default);
        for l in 0..layers {
            let (vw, vb) = self.weights(v, l);
            let (done, rest) = s.r_hidden.split_at_mut(l.min(layers - 1));
            let rz = if l + 1 == layers { &mut s.r_mean } else { &mut rest[0] };
            rz.reshape(rows.len(), vb.len());
            let input = if l == 0 { obs.rows_view(rows.clone()) } else { fwd.hidden[l - 1].rows_view(rows.clone()) };
            gemm(F::ONE, input, vw, F::ZERO, &mut rz.data);
            if l > 0 {
                let (w, _) = self.weights(theta, l);
                gemm(F::ONE, done[l - 1].view(), w, F::ONE, &mut rz.data);
            }
            if l + 1 == layers {
                rz.add_to_rows(vb);
            } else {
                r_tanh_of_biased(&mut rz.data, vb, fwd.hidden[l].rows_data(rows.clone()));
            }
        }
    }

    /// Whether building a `FirstLayerCache` costs less than it saves over `hvps` products.
    pub fn cache_pays(&self, hvps: usize) -> bool {
        self.layers() >= 2 && self.sizes[0] + 1 < 2 * hvps
    }

    /// The first-layer cache of a gradient pass (see `FirstLayerCache`).
    pub fn first_layer_cache<F: Float>(&self, obs: &Mat<F>, fwd: &Forward<F>, bwd: &Backward<F>) -> FirstLayerCache<F> {
        let (d, h1, h2) = (self.sizes[0], self.sizes[1], self.sizes[2]);
        let (h, delta) = (&fwd.hidden[0], &bwd.delta[1]);
        let mut k = vec![F::ZERO; (d + 1) * h1 * h2];
        let mut scaled = Mat::zeros(obs.rows, h1);
        for m in 0..=d {
            for t in 0..obs.rows {
                let x = if m < d { obs.row(t)[m] } else { F::ONE };
                for (o, &hj) in scaled.row_mut(t).iter_mut().zip(h.row(t)) {
                    *o = x * (F::ONE - hj * hj);
                }
            }
            gemm(F::ONE, scaled.view().t(), delta.view(), F::ZERO, &mut k[m * h1 * h2..(m + 1) * h1 * h2]);
        }
        FirstLayerCache { k }
    }

    /// out ← ∇²ℓ(θ)·v, exact (Pearlmutter's R-operator), with the gradient pass's
    /// `fwd`, `bwd` and, if built from them, its first-layer cache.
    #[allow(clippy::too_many_arguments)]
    pub fn hvp<F: Float>(
        &self,
        theta: &[F],
        obj: Objective<'_, F>,
        fwd: &Forward<F>,
        bwd: &Backward<F>,
        cache: Option<&FirstLayerCache<F>>,
        v: &[F],
        s: &mut Scratch<F>,
        out: &mut [F],
    ) {
        let (_, free) = self.log_std(theta);
        let inv_var = self.std_power(theta, -2.0);
        let ls = self.log_std_offset();
        let v_ls: Vec<F> = (0..self.act_dim()).map(|d| if free[d] { v[ls + d] } else { F::ZERO }).collect();
        out.fill(F::ZERO);
        let two = F::of(2.0);
        let mut r_ls = vec![0.0; self.act_dim()];
        for rows in blocks(obj.obs.rows) {
            self.r_forward(theta, obj.obs, fwd, v, rows.clone(), s);
            // R{∂ℓ/∂μ} and R{∂ℓ/∂log σ}: d(1/σ²) = −2/σ²·d log σ.
            std::mem::swap(&mut s.current, &mut s.r_mean);
            for (k, t) in rows.clone().enumerate() {
                let (a, mu, c) = (obj.actions.row(t), fwd.mean.row(t), obj.coeffs[t]);
                for (d, r) in s.current.row_mut(k).iter_mut().enumerate() {
                    let diff = a[d] - mu[d];
                    let r_mu = *r;
                    *r = c * inv_var[d] * (-r_mu - two * diff * v_ls[d]);
                    r_ls[d] += (c * inv_var[d] * (-two * diff * r_mu - two * diff * diff * v_ls[d])).wide();
                }
            }
            for l in (0..self.layers()).rev() {
                let (w_at, b_at) = self.offsets(l);
                let input = if l == 0 { obj.obs.rows_view(rows.clone()) } else { fwd.hidden[l - 1].rows_view(rows.clone()) };
                gemm(F::ONE, input.t(), s.current.view(), F::ONE, &mut out[w_at..b_at]);
                s.current.add_column_sums(&mut out[b_at..b_at + s.current.cols]);
                if l == 0 {
                    break;
                }
                let (w, _) = self.weights(theta, l);
                let (vw, _) = self.weights(v, l);
                s.next.reshape(s.current.rows, self.sizes[l]);
                gemm(F::ONE, s.current.view(), w.t(), F::ZERO, &mut s.next.data);
                if l != 1 || cache.is_none() {
                    let delta = bwd.delta[l].rows_view(rows.clone());
                    gemm(F::ONE, s.r_hidden[l - 1].view().t(), delta, F::ONE, &mut out[w_at..b_at]);
                    gemm(F::ONE, delta, vw.t(), F::ONE, &mut s.next.data);
                }
                let (h, e) = (fwd.hidden[l - 1].rows_data(rows.clone()), bwd.e[l].rows_data(rows.clone()));
                r_delta_of_tanh(&mut s.next.data, h, &s.r_hidden[l - 1].data, e);
                std::mem::swap(&mut s.current, &mut s.next);
            }
        }
        if let Some(c) = cache {
            self.add_cached_terms(c, v, out);
        }
        for d in 0..self.act_dim() {
            if free[d] {
                out[ls + d] = F::of(r_ls[d]);
            }
        }
    }

    /// The cache's share of the HVP: R{h₁}ᵀδ₂ into ∂/∂W₂ and δ₂V₂ᵀ's path into
    /// ∂/∂[W₁; b₁] (whose block, like v's, is (d+1) × h₁ contiguous in θ).
    fn add_cached_terms<F: Float>(&self, cache: &FirstLayerCache<F>, v: &[F], out: &mut [F]) {
        let (d, h1, h2) = (self.sizes[0], self.sizes[1], self.sizes[2]);
        let (w1, _) = self.offsets(1);
        let (first, second) = out.split_at_mut(w1);
        let (v_first, v_second) = (&v[..w1], &v[w1..w1 + h1 * h2]);
        let out_w1 = &mut second[..h1 * h2];
        for m in 0..=d {
            for j in 0..h1 {
                let k = &cache.k[(m * h1 + j) * h2..(m * h1 + j + 1) * h2];
                let (v_row, out_row) = (&v_second[j * h2..(j + 1) * h2], &mut out_w1[j * h2..(j + 1) * h2]);
                first[m * h1 + j] += dot_lanes(k, v_row);
                axpy(v_first[m * h1 + j], k, out_row);
            }
        }
    }

    /// out ← G·u for the batch's weighted mean KL(π_θ ‖ π_θ+) at θ+ = θ: exact
    /// for a Gaussian, J_μᵀ diag(w/σ²) J_μ u for the mean and 2·Σw·u for each
    /// free log-std.
    #[allow(clippy::too_many_arguments)]
    pub fn kl_hessian_product<F: Float>(
        &self,
        theta: &[F],
        obs: &Mat<F>,
        fwd: &Forward<F>,
        weights: &[F],
        u: &[F],
        s: &mut Scratch<F>,
        out: &mut [F],
    ) {
        let (_, free) = self.log_std(theta);
        let inv_var = self.std_power(theta, -2.0);
        out.fill(F::ZERO);
        for rows in blocks(obs.rows) {
            self.r_forward(theta, obs, fwd, u, rows.clone(), s);
            std::mem::swap(&mut s.current, &mut s.r_mean);
            for (k, t) in rows.clone().enumerate() {
                for (d, x) in s.current.row_mut(k).iter_mut().enumerate() {
                    *x *= weights[t] * inv_var[d];
                }
            }
            self.backpropagate(theta, obs, fwd, rows, s, out, None);
        }
        let total: f64 = weights.iter().map(|w| w.wide()).sum();
        let ls = self.log_std_offset();
        for d in 0..self.act_dim() {
            if free[d] {
                out[ls + d] += F::of(2.0 * total * u[ls + d].wide());
            }
        }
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
fn tanh_of_biased<F: Float>(z: &mut [F], b: &[F]) {
    for row in z.chunks_exact_mut(b.len()) {
        row.iter_mut().zip(b).for_each(|(x, &b)| *x = (*x + b).tanh());
    }
}
}

any_cpu! {
/// x ← x ⊙ (1 − h²): through a tanh layer backwards.
fn times_tanh_slope<F: Float>(x: &mut [F], h: &[F]) {
    x.iter_mut().zip(h).for_each(|(x, &h)| *x *= F::ONE - h * h);
}
}

any_cpu! {
/// R{h} = (R{z} + R{b}) ⊙ (1 − h²) for each row, R{z} in `x`.
fn r_tanh_of_biased<F: Float>(x: &mut [F], r_b: &[F], h: &[F]) {
    for (row, h) in x.chunks_exact_mut(r_b.len()).zip(h.chunks_exact(r_b.len())) {
        for ((x, &b), &h) in row.iter_mut().zip(r_b).zip(h) {
            *x = (*x + b) * (F::ONE - h * h);
        }
    }
}
}

any_cpu! {
/// R{δ} = R{e} ⊙ (1 − h²) − 2·e ⊙ h ⊙ R{h}, R{e} in `x`: the R-operator through
/// δ = e ⊙ (1 − h²).
fn r_delta_of_tanh<F: Float>(x: &mut [F], h: &[F], r_h: &[F], e: &[F]) {
    let two = F::of(2.0);
    for (((x, &h), &rh), &e) in x.iter_mut().zip(h).zip(r_h).zip(e) {
        *x = *x * (F::ONE - h * h) - two * e * h * rh;
    }
}
}

/// Rows per block of the curvature products: a block's intermediates (a few
/// 256 × 64 matrices) stay in L2 while the batch's fixed passes stream through.
const BLOCK_ROWS: usize = 256;

/// 0..n in consecutive blocks of `BLOCK_ROWS` (the last one shorter).
fn blocks(n: usize) -> impl Iterator<Item = Range<usize>> {
    (0..n.div_ceil(BLOCK_ROWS)).map(move |b| b * BLOCK_ROWS..((b + 1) * BLOCK_ROWS).min(n))
}

/// A standard normal draw by Box–Muller (one of the pair; simple and reproducible).
pub fn standard_normal(rng: &mut Pcg32) -> f64 {
    let u1 = 1.0 - rng.next_unit(); // (0, 1]
    let u2 = rng.next_unit();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    //! Finite-difference proofs of every derivative, in f64, on a small net; and
    //! the f32 instance checked against the f64 one.
    use super::*;

    struct Case {
        policy: Policy,
        theta: Vec<f64>,
        obs: Mat<f64>,
        actions: Mat<f64>,
        coeffs: Vec<f64>,
    }

    fn case(seed: u64) -> Case {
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

    fn objective(c: &Case) -> Objective<'_, f64> {
        Objective { obs: &c.obs, actions: &c.actions, coeffs: &c.coeffs }
    }

    fn perturbed(theta: &[f64], v: &[f64], eps: f64) -> Vec<f64> {
        theta.iter().zip(v).map(|(t, v)| t + eps * v).collect()
    }

    fn max_rel_error<F: Float>(a: &[F], b: &[f64]) -> f64 {
        let scale = b.iter().fold(1e-8f64, |m, x| m.max(x.abs()));
        a.iter().zip(b).map(|(x, y)| (x.wide() - y).abs()).fold(0.0, f64::max) / scale
    }

    fn hvp_of<F: Float>(p: &Policy, theta: &[F], obj: Objective<'_, F>, v: &[F], cached: bool) -> Vec<F> {
        let fwd = p.forward(theta, obj.obs);
        let (_, bwd) = p.gradient_with_passes(theta, obj, &fwd);
        let cache = cached.then(|| p.first_layer_cache(obj.obs, &fwd, &bwd));
        let mut out = vec![F::ZERO; theta.len()];
        p.hvp(theta, obj, &fwd, &bwd, cache.as_ref(), v, &mut Scratch::default(), &mut out);
        out
    }

    fn kl_product_of<F: Float>(p: &Policy, theta: &[F], obs: &Mat<F>, weights: &[F], u: &[F]) -> Vec<F> {
        let fwd = p.forward(theta, obs);
        let mut out = vec![F::ZERO; theta.len()];
        p.kl_hessian_product(theta, obs, &fwd, weights, u, &mut Scratch::default(), &mut out);
        out
    }

    #[test]
    fn gradient_matches_central_differences() {
        let c = case(1);
        let fwd = c.policy.forward(&c.theta, &c.obs);
        let (grad, bwd) = c.policy.gradient_with_passes(&c.theta, objective(&c), &fwd);
        assert_eq!(grad, c.policy.gradient(&c.theta, objective(&c), &fwd), "the same gradient with or without its passes");
        assert_eq!(bwd.delta.len(), 3);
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
    fn hessian_vector_product_matches_differences_of_the_gradient_with_and_without_the_cache() {
        let c = case(2);
        let mut rng = Pcg32::new(9, 9);
        let v: Vec<f64> = (0..c.theta.len()).map(|_| rng.next_unit() - 0.5).collect();
        let eps = 1e-5;
        let grad_at = |t: &[f64]| c.policy.gradient(t, objective(&c), &c.policy.forward(t, &c.obs));
        let up = grad_at(&perturbed(&c.theta, &v, eps));
        let down = grad_at(&perturbed(&c.theta, &v, -eps));
        let fd: Vec<f64> = up.iter().zip(&down).map(|(u, d)| (u - d) / (2.0 * eps)).collect();
        let plain = hvp_of(&c.policy, &c.theta, objective(&c), &v, false);
        let cached = hvp_of(&c.policy, &c.theta, objective(&c), &v, true);
        let err = max_rel_error(&plain, &fd);
        assert!(err < 1e-7, "HVP relative error {err:e}");
        // The cache regroups the same sums: equal to rounding.
        let gap = max_rel_error(&cached, &plain);
        assert!(gap < 1e-13, "cached HVP differs by {gap:e}");
    }

    #[test]
    fn the_cache_pays_for_low_dimensional_inputs_only() {
        // 2D navigation (d = 2) and HalfCheetah (d = 17) over 21 HVPs; not Ant (d = 111).
        let p = |d| Policy::new(d, &[64, 64], 2);
        assert!(p(2).cache_pays(21) && p(17).cache_pays(21) && !p(111).cache_pays(21));
        assert!(!Policy::new(2, &[], 2).cache_pays(21), "needs a hidden layer");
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
        let gu = kl_product_of(&c.policy, &c.theta, &c.obs, &weights, &u);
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
    fn clamped_log_std_has_no_gradient_or_curvature() {
        let mut c = case(4);
        let ls = c.policy.log_std_offset();
        c.theta[ls] = -20.0;
        let fwd = c.policy.forward(&c.theta, &c.obs);
        let grad = c.policy.gradient(&c.theta, objective(&c), &fwd);
        assert_eq!(grad[ls], 0.0);
        let mut v = vec![0.0; c.theta.len()];
        v[ls] = 1.0;
        let hv = hvp_of(&c.policy, &c.theta, objective(&c), &v, false);
        assert!(hv.iter().all(|&x| x == 0.0));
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
