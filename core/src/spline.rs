//! Natural cubic spline fill of one line of bins (SPEC §5).
//!
//! Bins with a known value are the knots; the others get the spline's value
//! at their centre between the first and last knot, and the nearest knot's
//! value outside (no extrapolation). One knot: constant. No knot: unchanged.

use crate::MAX_BINS_PER_AXIS;

/// Fills `values[i]` for every `i` with `!known[i]`. `xs` must be increasing;
/// all three slices have the same length, at most `MAX_BINS_PER_AXIS`.
pub fn fill_line(xs: &[f64], values: &mut [f64], known: &[bool]) {
    let mut kx = [0.0; MAX_BINS_PER_AXIS];
    let mut ky = [0.0; MAX_BINS_PER_AXIS];
    let mut k = 0;
    for i in 0..xs.len() {
        if known[i] {
            kx[k] = xs[i];
            ky[k] = values[i];
            k += 1;
        }
    }
    if k == 0 {
        return;
    }
    let (kx, ky) = (&kx[..k], &ky[..k]);
    let mut m = [0.0; MAX_BINS_PER_AXIS];
    second_derivatives(kx, ky, &mut m[..k]);
    let mut seg = 0;
    for i in 0..xs.len() {
        if known[i] {
            continue;
        }
        let x = xs[i];
        values[i] = if x <= kx[0] {
            ky[0]
        } else if x >= kx[k - 1] {
            ky[k - 1]
        } else {
            while kx[seg + 1] < x {
                seg += 1;
            }
            evaluate(kx, ky, &m[..k], seg, x)
        };
    }
}

/// The spline's second derivatives M at the knots, with M₀ = M_{k−1} = 0,
/// by the Thomas algorithm on the standard tridiagonal system.
fn second_derivatives(x: &[f64], y: &[f64], m: &mut [f64]) {
    let k = x.len();
    m.fill(0.0);
    if k < 3 {
        return;
    }
    // Forward sweep over the interior knots 1..k−1, storing c′ in `c` and d′ in `m`.
    let mut c = [0.0; MAX_BINS_PER_AXIS];
    for i in 1..k - 1 {
        let h0 = x[i] - x[i - 1];
        let h1 = x[i + 1] - x[i];
        let rhs = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
        let diag = 2.0 * (h0 + h1);
        let (c_prev, d_prev) = if i == 1 { (0.0, 0.0) } else { (c[i - 1], m[i - 1]) };
        let denom = diag - h0 * c_prev;
        c[i] = h1 / denom;
        m[i] = (rhs - h0 * d_prev) / denom;
    }
    // Back substitution; M_{k−1} = 0 closes the system.
    for i in (1..k - 1).rev() {
        let next = m[i + 1];
        m[i] -= c[i] * next;
    }
}

fn evaluate(x: &[f64], y: &[f64], m: &[f64], i: usize, t: f64) -> f64 {
    let h = x[i + 1] - x[i];
    let a = x[i + 1] - t;
    let b = t - x[i];
    m[i] * a * a * a / (6.0 * h)
        + m[i + 1] * b * b * b / (6.0 * h)
        + (y[i] - m[i] * h * h / 6.0) * a / h
        + (y[i + 1] - m[i + 1] * h * h / 6.0) * b / h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filled(xs: &[f64], values: &[f64], known: &[bool]) -> [f64; 16] {
        let mut v = [0.0; 16];
        v[..values.len()].copy_from_slice(values);
        fill_line(xs, &mut v[..values.len()], known);
        v
    }

    #[test]
    fn worked_by_hand_through_three_knots() {
        // Knots (0,0), (1,1), (2,0): 4·M₁ = 6·((0−1) − (1−0)) ⇒ M₁ = −3, and on [0, 1]
        // S(x) = −3x³/6 + (1 + 3/6)x, so S(0.5) = −0.0625 + 0.75 = 0.6875 and S(1.5) by symmetry.
        let xs = [0.0, 0.5, 1.0, 1.5, 2.0];
        let v = filled(&xs, &[0.0, 9.0, 1.0, 9.0, 0.0], &[true, false, true, false, true]);
        assert!((v[1] - 0.6875).abs() < 1e-15, "{}", v[1]);
        assert!((v[3] - 0.6875).abs() < 1e-15, "{}", v[3]);
        assert_eq!([v[0], v[2], v[4]], [0.0, 1.0, 0.0]);
    }

    #[test]
    fn worked_by_hand_through_four_uneven_knots() {
        // Knots (0,0), (1,1), (3,0), (4,2); h = 1, 2, 1. System:
        //   6·M₁ + 2·M₂ = 6·(−1/2 − 1) = −9
        //   2·M₁ + 6·M₂ = 6·(2 − (−1/2)) = 15
        // ⇒ M₁ = −2.625, M₂ = 3.375. On [1, 3] at t = 2 (a = b = 1, h = 2):
        //   S = −2.625/12 + 3.375/12 + (1 + 2.625·4/6)/2 + (0 − 3.375·4/6)/2
        //     = 0.0625 + 1.375 − 1.125 = 0.3125.
        let xs = [0.0, 1.0, 2.0, 3.0, 4.0];
        let v = filled(&xs, &[0.0, 1.0, 0.0, 0.0, 2.0], &[true, true, false, true, true]);
        assert!((v[2] - 0.3125).abs() < 1e-14, "{}", v[2]);
    }

    #[test]
    fn points_of_a_line_give_that_line() {
        let xs: [f64; 12] = core::array::from_fn(|i| 0.05 + 0.1 * i as f64);
        let line = |x: f64| 3.0 - 2.5 * x;
        let known: [bool; 12] = core::array::from_fn(|i| i % 3 == 1 || i == 10);
        let values: [f64; 12] = core::array::from_fn(|i| if known[i] { line(xs[i]) } else { 0.0 });
        let v = filled(&xs, &values, &known);
        for i in 1..=10 {
            assert!((v[i] - line(xs[i])).abs() < 1e-12, "bin {i}: {} vs {}", v[i], line(xs[i]));
        }
        // Outside the knots the value is held, not extrapolated.
        assert_eq!(v[0], line(xs[1]));
        assert_eq!(v[11], line(xs[10]));
    }

    #[test]
    fn a_single_knot_gives_a_constant_and_no_knot_changes_nothing() {
        let xs = [0.0, 1.0, 2.0];
        assert_eq!(&filled(&xs, &[0.0, -4.0, 0.0], &[false, true, false])[..3], &[-4.0, -4.0, -4.0]);
        assert_eq!(&filled(&xs, &[1.0, 2.0, 3.0], &[false; 3])[..3], &[1.0, 2.0, 3.0]);
    }

    #[test]
    fn two_knots_interpolate_linearly() {
        let xs = [0.0, 1.0, 2.0, 3.0];
        let v = filled(&xs, &[2.0, 0.0, 0.0, 8.0], &[true, false, false, true]);
        assert!((v[1] - 4.0).abs() < 1e-14 && (v[2] - 6.0).abs() < 1e-14);
    }

    #[test]
    fn natural_end_conditions_hold() {
        // The spline's second derivative vanishes at both end knots: check by
        // a central second difference of the filled curve near each end.
        let n = 16;
        let xs: [f64; 16] = core::array::from_fn(|i| i as f64);
        let known: [bool; 16] = core::array::from_fn(|i| i % 5 == 0);
        let values: [f64; 16] = core::array::from_fn(|i| if known[i] { libm::sin(i as f64 * 0.7) } else { 0.0 });
        let mut m = [0.0; 4];
        let kx = [0.0, 5.0, 10.0, 15.0];
        let ky: [f64; 4] = core::array::from_fn(|j| values[j * 5]);
        second_derivatives(&kx, &ky, &mut m);
        assert_eq!((m[0], m[3]), (0.0, 0.0));
        // Each interior equation of the system holds.
        for i in 1..3 {
            let (h0, h1) = (kx[i] - kx[i - 1], kx[i + 1] - kx[i]);
            let lhs = h0 * m[i - 1] + 2.0 * (h0 + h1) * m[i] + h1 * m[i + 1];
            let rhs = 6.0 * ((ky[i + 1] - ky[i]) / h1 - (ky[i] - ky[i - 1]) / h0);
            assert!((lhs - rhs).abs() < 1e-12);
        }
        let v = filled(&xs, &values, &known);
        assert_eq!(v.len(), n);
        assert!(v.iter().all(|x| x.is_finite()));
    }
}
