//! The curvature products: ∇²ℓ(θ)·v by Pearlmutter's R-operator, with an
//! optional first-layer cache, and the Gauss–Newton (Fisher) product of the mean KL.

use super::backprop::{At, Backward, Sweep};
use super::{Forward, Objective, Policy};
use crate::numerics::linalg::{Float, Mat, any_cpu, axpy, dot_lanes, gemm};
use std::ops::Range;

/// Batch-sized buffers of the curvature products, kept per task so that the
/// conjugate gradient's products allocate nothing.
#[derive(Debug, Default)]
pub struct Scratch<F> {
    pub(super) r_hidden: Vec<Mat<F>>,
    pub(super) r_mean: Mat<F>,
    pub(super) current: Mat<F>,
    pub(super) next: Mat<F>,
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

/// The fixed passes of a loss at θ that its Hessian-vector products linearise
/// around: the forward pass, the gradient pass's intermediates and, where it
/// pays, the first-layer cache built from them.
#[derive(Clone, Debug)]
pub struct Linearisation<F> {
    pub forward: Forward<F>,
    pub backward: Backward<F>,
    pub cache: Option<FirstLayerCache<F>>,
}

/// A batch whose weighted mean KL the Fisher product differentiates: its
/// observations, the forward pass at the reference θ, and per-row weights.
#[derive(Clone, Copy, Debug)]
pub struct KlBatch<'a, F> {
    pub obs: &'a Mat<F>,
    pub fwd: &'a Forward<F>,
    pub weights: &'a [F],
}

impl Policy {
    /// Directional derivatives along v of the activations of `rows`: R{h_l}
    /// into `s.r_hidden`, R{μ} = J_μ v into `s.r_mean`.
    fn r_forward<F: Float>(&self, at: At<'_, F>, v: &[F], rows: Range<usize>, s: &mut Scratch<F>) {
        let layers = self.layers();
        s.r_hidden.resize_with(layers - 1, Mat::default);
        for l in 0..layers {
            let (vw, vb) = self.weights(v, l);
            let (done, rest) = s.r_hidden.split_at_mut(l.min(layers - 1));
            let rz = if l + 1 == layers { &mut s.r_mean } else { &mut rest[0] };
            rz.reshape(rows.len(), vb.len());
            gemm(at.input(l, rows.clone()), vw, F::ZERO, &mut rz.data);
            if l > 0 {
                let (w, _) = self.weights(at.theta, l);
                gemm(done[l - 1].view(), w, F::ONE, &mut rz.data);
            }
            if l + 1 == layers {
                rz.add_to_rows(vb);
            } else {
                r_tanh_of_biased(&mut rz.data, vb, at.fwd.hidden[l].rows_data(rows.clone()));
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
            gemm(scaled.view().t(), delta.view(), F::ZERO, &mut k[m * h1 * h2..(m + 1) * h1 * h2]);
        }
        FirstLayerCache { k }
    }

    /// out ← ∇²ℓ(θ)·v, exact (Pearlmutter's R-operator), around the passes of `lin`.
    pub fn hvp<F: Float>(&self, theta: &[F], obj: Objective<'_, F>, lin: &Linearisation<F>, v: &[F], s: &mut Scratch<F>, out: &mut [F]) {
        let (_, free) = self.log_std(theta);
        let inv_var = self.std_power(theta, -2.0);
        let ls = self.log_std_offset();
        let v_ls: Vec<F> = (0..self.act_dim()).map(|d| if free[d] { v[ls + d] } else { F::ZERO }).collect();
        out.fill(F::ZERO);
        let two = F::of(2.0);
        let mut r_ls = vec![0.0; self.act_dim()];
        let at = At { theta, obs: obj.obs, fwd: &lin.forward };
        for rows in blocks(obj.obs.rows) {
            self.r_forward(at, v, rows.clone(), s);
            // R{∂ℓ/∂μ} and R{∂ℓ/∂log σ}: d(1/σ²) = −2/σ²·d log σ.
            std::mem::swap(&mut s.current, &mut s.r_mean);
            for (k, t) in rows.clone().enumerate() {
                let (a, mu, c) = (obj.actions.row(t), lin.forward.mean.row(t), obj.coeffs[t]);
                for (d, r) in s.current.row_mut(k).iter_mut().enumerate() {
                    let diff = a[d] - mu[d];
                    let r_mu = *r;
                    *r = c * inv_var[d] * (-r_mu - two * diff * v_ls[d]);
                    r_ls[d] += (c * inv_var[d] * (-two * diff * r_mu - two * diff * diff * v_ls[d])).wide();
                }
            }
            let sweep = Sweep::Curvature { bwd: &lin.backward, v, cached: lin.cache.is_some() };
            self.backward_sweep(at, rows, s, out, sweep);
        }
        if let Some(c) = &lin.cache {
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
    pub fn kl_hessian_product<F: Float>(&self, theta: &[F], batch: KlBatch<'_, F>, u: &[F], s: &mut Scratch<F>, out: &mut [F]) {
        let (_, free) = self.log_std(theta);
        let inv_var = self.std_power(theta, -2.0);
        out.fill(F::ZERO);
        let at = At { theta, obs: batch.obs, fwd: batch.fwd };
        for rows in blocks(batch.obs.rows) {
            self.r_forward(at, u, rows.clone(), s);
            std::mem::swap(&mut s.current, &mut s.r_mean);
            for (k, t) in rows.clone().enumerate() {
                for (d, x) in s.current.row_mut(k).iter_mut().enumerate() {
                    *x *= batch.weights[t] * inv_var[d];
                }
            }
            self.backward_sweep(at, rows, s, out, Sweep::Gradient { keep: None });
        }
        let total: f64 = batch.weights.iter().map(|w| w.wide()).sum();
        let ls = self.log_std_offset();
        for d in 0..self.act_dim() {
            if free[d] {
                out[ls + d] += F::of(2.0 * total * u[ls + d].wide());
            }
        }
    }
}

any_cpu! {
/// R{h} = (R{z} + R{b}) ⊙ (1 − h²) for each row, R{z} in `x`.
pub(super) fn r_tanh_of_biased<F: Float>(x: &mut [F], r_b: &[F], h: &[F]) {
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
pub(super) fn r_delta_of_tanh<F: Float>(x: &mut [F], h: &[F], r_h: &[F], e: &[F]) {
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

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::*;
    use rmrl_gts_core::Pcg32;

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
    fn clamped_log_std_has_no_curvature() {
        let mut c = case(4);
        let ls = c.policy.log_std_offset();
        c.theta[ls] = -20.0;
        let mut v = vec![0.0; c.theta.len()];
        v[ls] = 1.0;
        let hv = hvp_of(&c.policy, &c.theta, objective(&c), &v, false);
        assert!(hv.iter().all(|&x| x == 0.0));
    }
}
