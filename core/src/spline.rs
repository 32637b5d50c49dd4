//! The fill of one line of bins from its known ones (SPEC §5): the paper's
//! natural cubic spline, and two interpolants that cannot overshoot (SPEC §9).
//!
//! Bins with a known value are the knots; the others get the interpolant's
//! value at their centre between the first and last knot, and the nearest
//! knot's value outside (no extrapolation). One knot: constant. No knot: unchanged.
//!
//! The natural spline can overshoot: between knots it may rise above every
//! known score, and that bin then gets the highest f̄ and p = 0. `Pchip`
//! (Fritsch–Carlson's monotone cubic) and `Linear` keep every filled value
//! between the two knots around it. The engine fills with the one its
//! configuration names ([`crate::Config::interpolation`]; the natural spline by default).

use crate::MAX_BINS_PER_AXIS;

/// How a line's unknown bins are filled between its knots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// The paper's natural cubic spline (second derivative 0 at the end knots).
    NaturalSpline,
    /// Fritsch–Carlson's monotone piecewise cubic Hermite interpolant: on each
    /// knot interval it stays between the interval's two knot values.
    Pchip,
    /// Straight lines between neighbouring knots.
    Linear,
}

/// Fills `values[i]` for every `i` with `!known[i]`. `xs` must be increasing;
/// all three slices have the same length, at most `MAX_BINS_PER_AXIS`.
pub fn fill_line(xs: &[f64], values: &mut [f64], known: &[bool]) {
    Knots::new(xs, known).fill(xs, values);
}

/// [`fill_line`] with the interpolant `mode`.
pub fn fill_line_with(mode: Interpolation, xs: &[f64], values: &mut [f64], known: &[bool]) {
    Knots::with(mode, xs, known).fill(xs, values);
}

/// The knot positions of a line and the LU factors of their natural-spline
/// system, which depend on x alone: lines sharing knots (the columns of a 2D
/// fill) factor once, and filling costs no division.
#[derive(Clone, Debug)]
pub struct Knots {
    mode: Interpolation,
    len: usize,
    /// Indices into the line of the known points, and their x.
    index: [u8; MAX_BINS_PER_AXIS],
    x: [f64; MAX_BINS_PER_AXIS],
    /// h_j = x_{j+1} − x_j and its inverse, per knot interval.
    h: [f64; MAX_BINS_PER_AXIS],
    inv_h: [f64; MAX_BINS_PER_AXIS],
    /// The Thomas algorithm's c′ and inverse pivots, per interior knot.
    upper: [f64; MAX_BINS_PER_AXIS],
    inv_pivot: [f64; MAX_BINS_PER_AXIS],
}

impl Knots {
    /// The knots of a line: the points with `known[i]`, and their spline system's factors.
    pub fn new(xs: &[f64], known: &[bool]) -> Self {
        Knots::with(Interpolation::NaturalSpline, xs, known)
    }

    /// The knots of a line for the interpolant `mode` (only the natural spline
    /// has a system to factor).
    pub fn with(mode: Interpolation, xs: &[f64], known: &[bool]) -> Self {
        let mut k = Knots {
            mode,
            len: 0,
            index: [0; MAX_BINS_PER_AXIS],
            x: [0.0; MAX_BINS_PER_AXIS],
            h: [0.0; MAX_BINS_PER_AXIS],
            inv_h: [0.0; MAX_BINS_PER_AXIS],
            upper: [0.0; MAX_BINS_PER_AXIS],
            inv_pivot: [0.0; MAX_BINS_PER_AXIS],
        };
        for (i, (&x, _)) in xs.iter().zip(known).enumerate().filter(|(_, (_, k))| **k) {
            k.index[k.len] = i as u8;
            k.x[k.len] = x;
            k.len += 1;
        }
        let n = k.len;
        for j in 0..n.saturating_sub(1) {
            k.h[j] = k.x[j + 1] - k.x[j];
            k.inv_h[j] = 1.0 / k.h[j];
        }
        for j in (1..n.saturating_sub(1)).filter(|_| mode == Interpolation::NaturalSpline) {
            k.inv_pivot[j] = 1.0 / (2.0 * (k.h[j - 1] + k.h[j]) - k.h[j - 1] * k.upper[j - 1]);
            k.upper[j] = k.h[j] * k.inv_pivot[j];
        }
        k
    }

    /// Fills the line's unknown values from its known ones (SPEC §5 rules).
    pub fn fill(&self, xs: &[f64], values: &mut [f64]) {
        let k = self.len;
        if k == 0 || k == xs.len() {
            return;
        }
        let mut y = [0.0; MAX_BINS_PER_AXIS];
        for (y, &i) in y.iter_mut().zip(&self.index[..k]) {
            *y = values[i as usize];
        }
        let (first, last) = (self.index[0] as usize, self.index[k - 1] as usize);
        values[..first].fill(y[0]);
        values[last + 1..].fill(y[k - 1]);
        if k == 1 {
            return;
        }
        match self.mode {
            Interpolation::NaturalSpline => self.fill_natural(xs, values, &y[..k]),
            Interpolation::Pchip => self.fill_hermite(xs, values, &y[..k], &self.pchip_slopes(&y[..k])),
            Interpolation::Linear => {
                for j in 0..k - 1 {
                    let (i0, i1) = (self.index[j] as usize, self.index[j + 1] as usize);
                    for (v, &x) in values[i0 + 1..i1].iter_mut().zip(&xs[i0 + 1..i1]) {
                        // y0 + Δy·t: exactly y0 where Δy = 0, and within [y0, y1] for t in [0, 1].
                        *v = y[j] + (y[j + 1] - y[j]) * ((x - self.x[j]) * self.inv_h[j]);
                    }
                }
            }
        }
    }

    fn fill_natural(&self, xs: &[f64], values: &mut [f64], y: &[f64]) {
        let k = y.len();
        let m = self.second_derivatives(y);
        for j in 0..k - 1 {
            let (i0, i1) = (self.index[j] as usize, self.index[j + 1] as usize);
            if i1 == i0 + 1 {
                continue;
            }
            let segment = Segment::new(self.x[j], self.h[j], self.inv_h[j], (y[j], y[j + 1]), (m[j], m[j + 1]));
            for (v, &x) in values[i0 + 1..i1].iter_mut().zip(&xs[i0 + 1..i1]) {
                *v = segment.at(x);
            }
        }
    }

    /// The cubic Hermite interpolant of knot values `y` and knot slopes `d`.
    fn fill_hermite(&self, xs: &[f64], values: &mut [f64], y: &[f64], d: &[f64; MAX_BINS_PER_AXIS]) {
        for j in 0..y.len() - 1 {
            let (i0, i1) = (self.index[j] as usize, self.index[j + 1] as usize);
            let (h, dy) = (self.h[j], y[j + 1] - y[j]);
            for (v, &x) in values[i0 + 1..i1].iter_mut().zip(&xs[i0 + 1..i1]) {
                let t = (x - self.x[j]) * self.inv_h[j];
                let t2 = t * t;
                let (h01, h10, h11) = (t2 * (3.0 - 2.0 * t), t * (1.0 - t) * (1.0 - t), t2 * (t - 1.0));
                // Written about y0 so that flat data (Δy = 0, d = 0) gives exactly y0.
                *v = y[j] + dy * h01 + h * (d[j] * h10 + d[j + 1] * h11);
            }
        }
    }

    /// Fritsch–Carlson's knot slopes: 0 at a local extremum or flat step, else
    /// the weighted harmonic mean of the neighbouring secants (weights
    /// 2h_j + h_{j−1} and h_j + 2h_{j−1}); at the ends the three-point
    /// estimate, set to 0 against the first secant's sign and limited to 3 times
    /// it where the secants change sign (as SciPy's PchipInterpolator).
    fn pchip_slopes(&self, y: &[f64]) -> [f64; MAX_BINS_PER_AXIS] {
        let k = y.len();
        let mut d = [0.0; MAX_BINS_PER_AXIS];
        let mut delta = [0.0; MAX_BINS_PER_AXIS];
        for j in 0..k - 1 {
            delta[j] = (y[j + 1] - y[j]) * self.inv_h[j];
        }
        if k == 2 {
            d[0] = delta[0];
            d[1] = delta[0];
            return d;
        }
        for j in 1..k - 1 {
            let (a, b) = (delta[j - 1], delta[j]);
            if a * b > 0.0 {
                let (w1, w2) = (2.0 * self.h[j] + self.h[j - 1], self.h[j] + 2.0 * self.h[j - 1]);
                d[j] = (w1 + w2) / (w1 / a + w2 / b);
            }
        }
        let end = |h0: f64, h1: f64, s0: f64, s1: f64| {
            let e = ((2.0 * h0 + h1) * s0 - h0 * s1) / (h0 + h1);
            if sign(e) != sign(s0) {
                0.0
            } else if sign(s0) != sign(s1) && e.abs() > 3.0 * s0.abs() {
                3.0 * s0
            } else {
                e
            }
        };
        d[0] = end(self.h[0], self.h[1], delta[0], delta[1]);
        d[k - 1] = end(self.h[k - 2], self.h[k - 3], delta[k - 2], delta[k - 3]);
        d
    }

    /// The spline's second derivatives M at the knots, M₀ = M_{k−1} = 0, from
    /// h_{j−1}M_{j−1} + 2(h_{j−1} + h_j)M_j + h_jM_{j+1} = 6(s_j − s_{j−1}), s the slopes.
    fn second_derivatives(&self, y: &[f64]) -> [f64; MAX_BINS_PER_AXIS] {
        let k = y.len();
        let mut m = [0.0; MAX_BINS_PER_AXIS];
        if k < 3 {
            return m;
        }
        let mut slope = [0.0; MAX_BINS_PER_AXIS];
        for j in 0..k - 1 {
            slope[j] = (y[j + 1] - y[j]) * self.inv_h[j];
        }
        for j in 1..k - 1 {
            m[j] = (6.0 * (slope[j] - slope[j - 1]) - self.h[j - 1] * m[j - 1]) * self.inv_pivot[j];
        }
        for j in (1..k - 1).rev() {
            m[j] -= self.upper[j] * m[j + 1];
        }
        m
    }
}

/// −1, 0 or 1 by the sign of `x` (0 for ±0).
fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// The cubic on one knot interval [x0, x1], written about its left knot:
/// S(t) = y0 + b·(B + b·(C + b·D)) with b = t − x0 and
/// B = (y1 − y0)/h − h(2M0 + M1)/6, C = M0/2, D = (M1 − M0)/6h.
/// On constant data the slope and every M are exactly 0, so S is exactly y0
/// (SPEC §5): no rounding is left for min-max normalisation to stretch.
struct Segment {
    x0: f64,
    y0: f64,
    coefficients: [f64; 3],
}

impl Segment {
    fn new(x0: f64, h: f64, inv_h: f64, (y0, y1): (f64, f64), (m0, m1): (f64, f64)) -> Self {
        let slope = (y1 - y0) * inv_h;
        Segment { x0, y0, coefficients: [slope - h * (2.0 * m0 + m1) / 6.0, 0.5 * m0, (m1 - m0) * inv_h / 6.0] }
    }

    fn at(&self, t: f64) -> f64 {
        let b = t - self.x0;
        let [cb, cc, cd] = self.coefficients;
        self.y0 + b * (cb + b * (cc + b * cd))
    }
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
    fn constant_data_gives_exactly_that_constant() {
        // Uneven knots over decimal centres: every filled value must be the constant
        // bit for bit, or min-max normalisation stretches the ulp into [0, 1].
        let xs: [f64; 16] = core::array::from_fn(|i| -0.75 + 0.1 * i as f64);
        for known in [[0usize, 9, 0, 0], [0, 2, 7, 15], [1, 3, 4, 12]] {
            let mask: [bool; 16] = core::array::from_fn(|i| known.contains(&i));
            for c in [0.1, -123.456, 1e-300, 7.0e12] {
                let values: [f64; 16] = core::array::from_fn(|i| if mask[i] { c } else { f64::NAN });
                let v = filled(&xs, &values, &mask);
                assert!(v.iter().all(|&x| x.to_bits() == c.to_bits()), "{c}: {v:?}");
            }
        }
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
        let kx = [0.0, 5.0, 10.0, 15.0];
        let ky: [f64; 4] = core::array::from_fn(|j| values[j * 5]);
        let m = Knots::new(&xs, &known).second_derivatives(&ky);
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

    fn filled_with(mode: Interpolation, xs: &[f64], values: &[f64], known: &[bool]) -> [f64; 16] {
        let mut v = [0.0; 16];
        v[..values.len()].copy_from_slice(values);
        fill_line_with(mode, xs, &mut v[..values.len()], known);
        v
    }

    #[test]
    fn pchip_worked_by_hand_through_three_knots() {
        // Knots (0,0), (1,1), (2,0): secants 1 and −1 change sign, so the middle slope is 0.
        // End slope at 0: ((2·1 + 1)·1 − 1·(−1))/2 = 2, the first secant's sign, not over 3·1.
        // At x = 0.5 (t = 1/2): h01 = 1/2, h10 = 1/8, h11 = −1/8, so
        // S = 0 + 1·(1/2) + 1·(2·(1/8) + 0·(−1/8)) = 0.75; x = 1.5 mirrors it.
        let xs = [0.0, 0.5, 1.0, 1.5, 2.0];
        let v = filled_with(Interpolation::Pchip, &xs, &[0.0, 9.0, 1.0, 9.0, 0.0], &[true, false, true, false, true]);
        assert_eq!((v[1], v[3]), (0.75, 0.75));
        assert_eq!([v[0], v[2], v[4]], [0.0, 1.0, 0.0]);
    }

    #[test]
    fn linear_worked_by_hand() {
        // Knots (0,0), (1,1), (3,0): at 0.5 half of 1; at 2 half-way down from 1 to 0.
        let xs = [0.0, 0.5, 1.0, 2.0, 3.0];
        let v = filled_with(Interpolation::Linear, &xs, &[0.0, 9.0, 1.0, 9.0, 0.0], &[true, false, true, false, true]);
        assert_eq!((v[1], v[3]), (0.5, 0.5));
    }

    #[test]
    fn a_step_overshoots_with_the_natural_spline_and_not_with_pchip_or_linear() {
        // Knots 0, 0, 1, 1 at x = 0, 1, 2, 3 (bins every 0.5). The natural spline's M:
        // 4M₁ + M₂ = 6, M₁ + 4M₂ = −6 ⇒ M₁ = 2, M₂ = −2; on [0, 1], S(b) = b(−1/3 + b²/3),
        // so S(0.5) = −0.125, below every known value, and S(2.5) = 1.125 by symmetry.
        // Pchip's slopes at the flat steps are 0 (the secants 0, 1, 0 meet a 0), so it
        // rises from 0 to 1 on [1, 2] only, through 1/2 at 1.5.
        let xs: [f64; 7] = core::array::from_fn(|i| 0.5 * i as f64);
        let known = [true, false, true, false, true, false, true];
        let values = [0.0, 9.0, 0.0, 9.0, 1.0, 9.0, 1.0];
        let natural = filled_with(Interpolation::NaturalSpline, &xs, &values, &known);
        assert!((natural[1] + 0.125).abs() < 1e-15 && (natural[5] - 1.125).abs() < 1e-15, "{natural:?}");
        assert_eq!(natural, filled(&xs, &values, &known), "fill_line is the natural spline");
        let pchip = filled_with(Interpolation::Pchip, &xs, &values, &known);
        assert_eq!(&pchip[..7], &[0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]);
        let linear = filled_with(Interpolation::Linear, &xs, &values, &known);
        assert_eq!(&linear[..7], &[0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]);
    }

    #[test]
    fn pchip_and_linear_never_leave_the_range_of_the_knots_around_a_bin() {
        // 2000 random lines of 16 bins with 2 to 16 random knots, uneven values
        // over five orders of magnitude: each filled bin lies between its two
        // bracketing knots' values (so no fill leaves the observed range), flat
        // stretches stay exactly flat, and outside the knots the nearest is held.
        let mut rng = crate::Pcg32::new(7, 1);
        let xs: [f64; 16] = core::array::from_fn(|i| -0.75 + 0.1 * i as f64);
        for _ in 0..2000 {
            let known: [bool; 16] = core::array::from_fn(|_| rng.next_unit() < 0.4);
            if known.iter().filter(|&&k| k).count() < 2 {
                continue;
            }
            let scale = [1e-3, 1.0, 1e2][(rng.next_unit() * 3.0) as usize % 3];
            let values: [f64; 16] = core::array::from_fn(|i| {
                if !known[i] {
                    f64::NAN
                } else if rng.next_unit() < 0.2 {
                    0.5 // repeated values: flat steps
                } else {
                    scale * (rng.next_unit() - 0.5)
                }
            });
            for mode in [Interpolation::Pchip, Interpolation::Linear] {
                let v = filled_with(mode, &xs, &values, &known);
                let knots: heapless::Vec<usize, 16> = (0..16).filter(|&i| known[i]).collect();
                for w in knots.windows(2) {
                    let (a, b) = (values[w[0]], values[w[1]]);
                    for (i, &x) in v.iter().enumerate().take(w[1]).skip(w[0] + 1) {
                        assert!(x >= a.min(b) && x <= a.max(b), "{mode:?}: bin {i} = {x} outside [{a}, {b}]");
                        if a == b {
                            assert_eq!(x.to_bits(), a.to_bits(), "{mode:?}: a flat step stays exactly flat");
                        }
                    }
                }
                assert!(v[..knots[0]].iter().all(|&x| x == values[knots[0]]));
                assert!(v[knots[knots.len() - 1] + 1..].iter().all(|&x| x == values[knots[knots.len() - 1]]));
            }
        }
    }

    #[test]
    fn every_interpolant_keeps_the_one_and_no_knot_rules() {
        let xs = [0.0, 1.0, 2.0];
        for mode in [Interpolation::NaturalSpline, Interpolation::Pchip, Interpolation::Linear] {
            assert_eq!(&filled_with(mode, &xs, &[0.0, -4.0, 0.0], &[false, true, false])[..3], &[-4.0, -4.0, -4.0]);
            assert_eq!(&filled_with(mode, &xs, &[1.0, 2.0, 3.0], &[false; 3])[..3], &[1.0, 2.0, 3.0]);
            // Two knots: the straight line, for all three.
            let v = filled_with(mode, &[0.0, 1.0, 2.0, 3.0], &[2.0, 0.0, 0.0, 8.0], &[true, false, false, true]);
            assert!((v[1] - 4.0).abs() < 1e-14 && (v[2] - 6.0).abs() < 1e-14, "{mode:?}: {v:?}");
        }
    }
}
