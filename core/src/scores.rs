//! Approach II: epoch-weighted bin scores, their spline fill, f̄ and p (SPEC §5).

use crate::space::Space;
use crate::spline::{Interpolation, Knots};
use crate::{MAX_BINS, MAX_BINS_PER_AXIS, WeightMode};

/// Per-bin accumulators (the state) and what is derived from them (f and p;
/// f̄ is computed from f when asked, see [`normalised`]), for up to `BINS` bins.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ScoreTable<const BINS: usize> {
    /// Σ c_i·R over the bin's records.
    pub(crate) weighted_sums: [f64; BINS],
    /// Σ c_i over the bin's records.
    pub(crate) weight_totals: [f64; BINS],
    /// n: the bin's record count.
    pub(crate) counts: [u32; BINS],
    pub(crate) f: [f64; BINS],
    pub(crate) p: [f64; BINS],
}

impl<const BINS: usize> ScoreTable<BINS> {
    /// A table with no records (the engine resets its own in place).
    #[cfg(test)]
    pub(crate) fn new(space: &Space, mode: WeightMode) -> Self {
        let mut table = ScoreTable::EMPTY;
        table.rebuild(space, mode, Interpolation::NaturalSpline);
        table
    }

    /// No records and nothing derived yet (p is filled by the first rebuild).
    pub(crate) const EMPTY: Self =
        ScoreTable { weighted_sums: [0.0; BINS], weight_totals: [0.0; BINS], counts: [0; BINS], f: [0.0; BINS], p: [0.0; BINS] };

    /// The accumulators of every bin from `bins` (sum, weight, count), in
    /// place, then f, f̄ and p rebuilt. Bins past the space are zeroed.
    pub(crate) fn load(&mut self, space: &Space, mode: WeightMode, fill: Interpolation, bins: impl Iterator<Item = (f64, f64, u32)>) {
        self.reset_accumulators();
        for (b, (sum, total, count)) in bins.enumerate() {
            (self.weighted_sums[b], self.weight_totals[b], self.counts[b]) = (sum, total, count);
        }
        self.rebuild(space, mode, fill);
    }

    fn reset_accumulators(&mut self) {
        for values in [&mut self.weighted_sums, &mut self.weight_totals, &mut self.f, &mut self.p] {
            values.fill(0.0);
        }
        self.counts.fill(0);
    }

    /// A table with no records over `bins` bins, as `rebuild` leaves it: f
    /// zero, p uniform. A const fn, for [`crate::EngineOf::PLACEHOLDER`].
    pub(crate) const fn fresh_uniform(bins: usize) -> Self {
        let mut table = ScoreTable::EMPTY;
        let mut b = 0;
        while b < bins {
            // rebuild's p: (1 − 0)·(1/Σ1), computed the same way.
            table.p[b] = 1.0 * (1.0 / bins as f64);
            b += 1;
        }
        table
    }

    /// Back to no records, in place (no table-sized temporary).
    pub(crate) fn reset(&mut self, space: &Space, mode: WeightMode, fill: Interpolation) {
        self.reset_accumulators();
        self.rebuild(space, mode, fill);
    }

    /// Adds one record of `score` made at `epoch` to bin `b`.
    pub(crate) fn add(&mut self, mode: WeightMode, b: usize, epoch: u32, score: f64) {
        let c = epoch_weight(mode, epoch);
        self.weighted_sums[b] += c * score;
        self.weight_totals[b] += c;
        self.counts[b] += 1;
    }

    /// Recomputes f and p from the accumulators, filling bins without records with `fill_mode`.
    pub(crate) fn rebuild(&mut self, space: &Space, mode: WeightMode, fill_mode: Interpolation) {
        let n = space.bin_count();
        for b in 0..n {
            self.f[b] = match (self.counts[b] > 0, mode) {
                (false, _) => 0.0,
                (true, WeightMode::Paper) => self.weighted_sums[b] / self.counts[b] as f64,
                (true, WeightMode::WeightedMean) => self.weighted_sums[b] / self.weight_totals[b],
            };
        }
        fill(space, fill_mode, &mut self.f[..n], &self.counts[..n]);
        self.normalise(n);
    }

    /// p = (1 − f̄) / Σ(1 − f̄), with f̄ written into p first: no f̄ array is kept.
    fn normalise(&mut self, n: usize) {
        normalised(&self.f[..n], &mut self.p[..n]);
        // Σ(1 − f̄) ≥ 1: the bin holding the minimum contributes 1.
        let mass: f64 = self.p[..n].iter().map(|v| 1.0 - v).sum();
        let inv_mass = 1.0 / mass;
        for p in &mut self.p[..n] {
            *p = (1.0 - *p) * inv_mass;
        }
    }
}

/// f̄ = (f − min f) / (max f − min f) into `out` (as long as `f`), dividing so
/// that the maximum's f̄ is exactly 1 (its p exactly 0); f̄ = 0 everywhere when
/// the range is within [`FLAT_RANGE`] of the scale of f, so rounding noise is
/// never stretched into a full [0, 1] range (SPEC §5). The one place f̄ is
/// computed: for p in `rebuild`, and for [`crate::EngineOf::f_bar`].
pub(crate) fn normalised(f: &[f64], out: &mut [f64]) {
    let (lo, hi) = f.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let range = hi - lo;
    let flat = range.is_nan() || range <= FLAT_RANGE * lo.abs().max(hi.abs()).max(1.0);
    for (f_bar, f) in out.iter_mut().zip(f) {
        // f ≤ hi and rounding is monotone, so the quotient never exceeds 1.
        *f_bar = if flat { 0.0 } else { (f - lo) / range };
    }
}

/// The relative range below which f counts as constant: max f − min f ≤
/// 1e-12·max(1, max|f|) gives f̄ = 0 (SPEC §5).
pub const FLAT_RANGE: f64 = 1e-12;

/// c_i of Eq. (method2-2) in the chosen mode.
fn epoch_weight(mode: WeightMode, epoch: u32) -> f64 {
    match mode {
        WeightMode::Paper => epoch as f64,
        WeightMode::WeightedMean => epoch as f64 + 1.0,
    }
}

/// The fill of the bins without records (SPEC §5, §9): along axis 0 for each
/// line that holds a recorded bin, then along axis 1, then axis 2. In each
/// later pass a bin counts as known when an earlier pass filled it, which is
/// when the slab of bins sharing its coordinates on this and the later axes
/// holds a record; the pattern is then one per slab, and one set of knots
/// serves its every line (the columns of 2D).
fn fill(space: &Space, mode: Interpolation, f: &mut [f64], counts: &[u32]) {
    let n = space.bins;
    let mut xs = [0.0; MAX_BINS_PER_AXIS];
    let mut known = [false; MAX_BINS_PER_AXIS];
    let mut line = [0.0; MAX_BINS_PER_AXIS];
    // has[j]: slab j holds a record, slabs indexed by their coordinates on the axes
    // from the pass's own on (k + len·u); at first every bin is its own slab.
    let mut has = [false; MAX_BINS];
    for (h, &c) in has.iter_mut().zip(counts) {
        *h = c > 0;
    }
    for axis in 0..space.dim {
        let len = n[axis];
        for (k, x) in xs[..len].iter_mut().enumerate() {
            *x = space.axis_centre(axis, k);
        }
        // Bin of (lower l, along k, upper u): l + stride·(k + len·u).
        let stride: usize = n[..axis].iter().product();
        let uppers: usize = n[axis + 1..].iter().product();
        for u in 0..uppers {
            for (k, known) in known[..len].iter_mut().enumerate() {
                *known = has[k + len * u];
            }
            let pattern = &known[..len];
            // The next pass's slab u holds a record when one of this pass's slabs along it does
            // (has[u] is written after has[len·u..] is read, and no later u reads it).
            let any = pattern.contains(&true);
            has[u] = any;
            if !(any && pattern.contains(&false)) {
                continue;
            }
            let knots = Knots::with(mode, &xs[..len], pattern);
            if stride == 1 {
                // Axis 0: the line is contiguous, filled where it lies.
                knots.fill(&xs[..len], &mut f[len * u..len * (u + 1)]);
                continue;
            }
            let bin = |l: usize, k: usize| l + stride * (k + len * u);
            for l in 0..stride {
                for (k, v) in line[..len].iter_mut().enumerate() {
                    *v = f[bin(l, k)];
                }
                knots.fill(&xs[..len], &mut line[..len]);
                for (k, &v) in line[..len].iter().enumerate() {
                    f[bin(l, k)] = v;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Config, MAX_BINS};

    type Table = ScoreTable<MAX_BINS>;

    fn f_bar<const N: usize>(t: &Table) -> [f64; N] {
        let mut out = [0.0; N];
        normalised(&t.f[..N], &mut out);
        out
    }

    fn velocity_space() -> Space {
        Space::new(&Config::paper_velocity())
    }

    #[test]
    fn paper_mode_divides_the_epoch_weighted_sum_by_the_record_count() {
        // Bin 3 gets R = −10 at epoch 0 and R = −4 at epoch 2: f = (0·(−10) + 2·(−4)) / 2 = −4.
        let s = velocity_space();
        let mut t = Table::new(&s, WeightMode::Paper);
        t.add(WeightMode::Paper, 3, 0, -10.0);
        t.add(WeightMode::Paper, 3, 2, -4.0);
        t.rebuild(&s, WeightMode::Paper, Interpolation::NaturalSpline);
        assert_eq!(t.f[3], -4.0);
    }

    #[test]
    fn weighted_mean_mode_divides_by_the_weight_total() {
        // c = 1 and 3: f = (1·(−10) + 3·(−4)) / 4 = −5.5.
        let s = velocity_space();
        let mode = WeightMode::WeightedMean;
        let mut t = Table::new(&s, mode);
        t.add(mode, 3, 0, -10.0);
        t.add(mode, 3, 2, -4.0);
        t.rebuild(&s, mode, Interpolation::NaturalSpline);
        assert_eq!(t.f[3], -5.5);
    }

    #[test]
    fn probabilities_worked_by_hand() {
        // Four bins with f = 0, 1, 2, 4 (all known): f̄ = 0, .25, .5, 1;
        // 1 − f̄ = 1, .75, .5, 0 with sum 2.25.
        let s = Space::new(&Config { tau_max: 0.4, ..Config::paper_velocity() });
        let mode = WeightMode::WeightedMean;
        let mut t = Table::new(&s, mode);
        for (b, r) in [0.0, 1.0, 2.0, 4.0].into_iter().enumerate() {
            t.add(mode, b, 0, r);
        }
        t.rebuild(&s, mode, Interpolation::NaturalSpline);
        assert_eq!(f_bar::<4>(&t), [0.0, 0.25, 0.5, 1.0]);
        let expected = [1.0 / 2.25, 0.75 / 2.25, 0.5 / 2.25, 0.0];
        for (p, e) in t.p[..4].iter().zip(expected) {
            assert!((p - e).abs() < 1e-15);
        }
    }

    #[test]
    fn no_record_or_equal_scores_give_uniform_probabilities() {
        let s = velocity_space();
        let t = Table::new(&s, WeightMode::Paper);
        assert!(t.p[..30].iter().all(|&p| (p - 1.0 / 30.0).abs() < 1e-15));
        assert!(f_bar::<30>(&t).iter().all(|&v| v == 0.0));
    }

    #[test]
    fn unknown_bins_are_spline_filled_and_held_outside() {
        // Records on a line f = −x at bins 5, 10, 20: inside, the line; outside, held.
        let s = velocity_space();
        let mode = WeightMode::WeightedMean;
        let mut t = Table::new(&s, mode);
        for b in [5, 10, 20] {
            t.add(mode, b, 0, -s.centre(b)[0]);
        }
        t.rebuild(&s, mode, Interpolation::NaturalSpline);
        for b in 5..=20 {
            assert!((t.f[b] + s.centre(b)[0]).abs() < 1e-12);
        }
        assert_eq!(t.f[0], t.f[5]);
        assert_eq!(t.f[29], t.f[20]);
    }

    #[test]
    fn two_dimensional_fill_goes_rows_then_columns() {
        // 10 × 10 grid; known bins in rows 2 and 7 only, values a plane f = x + 2y.
        // Rows 2 and 7 fill along x exactly (a line), then every column is a line
        // through rows 2 and 7 and is held constant outside them.
        let s = Space::new(&Config::paper_navigation(0.5));
        let mode = WeightMode::WeightedMean;
        let mut t = Table::new(&s, mode);
        let plane = |p: [f64; 3]| p[0] + 2.0 * p[1];
        for (iy, ix) in [(2, 1), (2, 6), (7, 0), (7, 4), (7, 9)] {
            let b = iy * 10 + ix;
            t.add(mode, b, 0, plane(s.centre(b)));
        }
        t.rebuild(&s, mode, Interpolation::NaturalSpline);
        for iy in 0..10 {
            for ix in 1..7 {
                let b = iy * 10 + ix;
                let c = s.centre(b);
                let held = [c[0], c[1].clamp(s.axis_centre(1, 2), s.axis_centre(1, 7)), 0.0];
                assert!((t.f[b] - plane(held)).abs() < 1e-12, "bin ({ix}, {iy})");
            }
        }
    }
}
