//! ∇ℓ(θ) by backpropagation, and the one backward sweep that the gradient and
//! the curvature products share.

use super::curvature::{Scratch, r_delta_of_tanh};
use super::{Forward, Objective, Policy};
use crate::numerics::linalg::{Float, Mat, any_cpu, gemm};
use std::ops::Range;

/// What the gradient pass leaves for the Hessian-vector product: δ_l = ∂ℓ/∂z_l
/// and e_l = ∂ℓ/∂h_l for every layer l ≥ 1 (index 0 stays empty).
#[derive(Clone, Debug)]
pub struct Backward<F> {
    pub(super) delta: Vec<Mat<F>>,
    pub(super) e: Vec<Mat<F>>,
}

/// Where a pass runs: parameters θ, a batch's observations and their forward pass.
#[derive(Clone, Copy)]
pub(super) struct At<'a, F> {
    pub(super) theta: &'a [F],
    pub(super) obs: &'a Mat<F>,
    pub(super) fwd: &'a Forward<F>,
}

impl<F: Float> At<'_, F> {
    /// Layer l's input over `rows`: the observations, or the previous hidden layer.
    pub(super) fn input(&self, l: usize, rows: Range<usize>) -> crate::numerics::linalg::View<'_, F> {
        if l == 0 { self.obs.rows_view(rows) } else { self.fwd.hidden[l - 1].rows_view(rows) }
    }
}

/// What a backward sweep does besides the chain rule through W and tanh.
pub(super) enum Sweep<'a, F> {
    /// A gradient: records δ_l and e_l for the curvature products when given.
    Gradient { keep: Option<&'a mut Backward<F>> },
    /// The R-operator's sweep of R{δ} (Pearlmutter): adds the terms that pair
    /// the direction v (its weights, and R{h} in the scratch) with the fixed
    /// gradient pass `bwd`. With the first-layer cache, layer 1's pair of
    /// terms is left to the cache.
    Curvature { bwd: &'a Backward<F>, v: &'a [F], cached: bool },
}

impl Policy {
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
        let at = At { theta, obs: obj.obs, fwd };
        self.backward_sweep(at, 0..obj.obs.rows, &mut scratch, &mut grad, Sweep::Gradient { keep });
        grad
    }

    /// Backward sweep over `rows` from ∂/∂μ of those rows in `s.current`:
    /// adds the weight and bias terms into `grad` layer by layer. A gradient
    /// sweep that keeps its intermediates must cover the whole batch.
    pub(super) fn backward_sweep<F: Float>(
        &self,
        at: At<'_, F>,
        rows: Range<usize>,
        s: &mut Scratch<F>,
        grad: &mut [F],
        mut sweep: Sweep<'_, F>,
    ) {
        for l in (0..self.layers()).rev() {
            let (w_at, b_at) = self.offsets(l);
            gemm(at.input(l, rows.clone()).t(), s.current.view(), F::ONE, &mut grad[w_at..b_at]);
            s.current.add_column_sums(&mut grad[b_at..b_at + s.current.cols]);
            if l == 0 {
                break;
            }
            let (w, _) = self.weights(at.theta, l);
            s.next.reshape(s.current.rows, self.sizes[l]);
            gemm(s.current.view(), w.t(), F::ZERO, &mut s.next.data);
            let h = at.fwd.hidden[l - 1].rows_data(rows.clone());
            match &mut sweep {
                Sweep::Gradient { keep } => {
                    if let Some(k) = keep.as_deref_mut() {
                        k.delta[l].clone_from(&s.current);
                        k.e[l].clone_from(&s.next);
                    }
                    times_tanh_slope(&mut s.next.data, h);
                }
                Sweep::Curvature { bwd, v, cached } => {
                    if l != 1 || !*cached {
                        let delta = bwd.delta[l].rows_view(rows.clone());
                        let (vw, _) = self.weights(v, l);
                        gemm(s.r_hidden[l - 1].view().t(), delta, F::ONE, &mut grad[w_at..b_at]);
                        gemm(delta, vw.t(), F::ONE, &mut s.next.data);
                    }
                    r_delta_of_tanh(&mut s.next.data, h, &s.r_hidden[l - 1].data, bwd.e[l].rows_data(rows.clone()));
                }
            }
            std::mem::swap(&mut s.current, &mut s.next);
        }
    }
}

any_cpu! {
/// x ← x ⊙ (1 − h²): through a tanh layer backwards.
pub(super) fn times_tanh_slope<F: Float>(x: &mut [F], h: &[F]) {
    x.iter_mut().zip(h).for_each(|(x, &h)| *x *= F::ONE - h * h);
}
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;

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
    fn clamped_log_std_has_no_gradient() {
        let mut c = case(4);
        let ls = c.policy.log_std_offset();
        c.theta[ls] = -20.0;
        let fwd = c.policy.forward(&c.theta, &c.obs);
        assert_eq!(c.policy.gradient(&c.theta, objective(&c), &fwd)[ls], 0.0);
    }
}
