//! Geometry of the task box: bins, their centres, areas and difficulty (SPEC §2).

use crate::config::{SpaceKind, bins_per_axis};
use crate::{Config, MAX_DIM, Point};

/// A coordinate within this many bin widths below a bin edge counts as on it
/// (SPEC §2 Edges), so that a decimal grid point such as 0.3 with w = 0.1 lands
/// in the bin that starts at 0.3 although (0.3 − 0)/0.1 rounds to 2.9999999999999996.
pub(crate) const EDGE_EPSILON: f64 = 1e-9;

/// The binned task box. Bin `b = ix + nx·(iy + ny·iz)` (axis 0 fastest);
/// the axes past the space's dimension have one bin and coordinate 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Space {
    pub(crate) kind: SpaceKind,
    pub(crate) dim: usize,
    pub(crate) lo: [f64; MAX_DIM],
    pub(crate) hi: [f64; MAX_DIM],
    pub(crate) width: [f64; MAX_DIM],
    pub(crate) easy: [f64; MAX_DIM],
    pub(crate) scale: [f64; MAX_DIM],
    pub(crate) bins: [usize; MAX_DIM],
}

impl Space {
    /// The binned box of a config, once the config is valid.
    pub fn of(config: &Config) -> Result<Self, crate::Error> {
        config.validate()?;
        Ok(Space::new(config))
    }

    /// Assumes a validated config.
    pub(crate) fn new(config: &Config) -> Self {
        let b = config.as_box();
        let dim = b.dim as usize;
        let mut bins = [1; MAX_DIM];
        for (i, n) in bins[..dim].iter_mut().enumerate() {
            *n = bins_per_axis(b.low[i], b.high[i], b.bin_width[i]);
        }
        Space { kind: config.kind, dim, lo: b.low, hi: b.high, width: b.bin_width, easy: b.easy, scale: b.scale, bins }
    }

    /// The space's kind.
    pub const fn kind(&self) -> SpaceKind {
        self.kind
    }

    /// Coordinates per task: 1 to 3.
    pub const fn dim(&self) -> usize {
        self.dim
    }

    /// Bins along x and along y (1 in 1D). A 3D box has [`Space::bins_per_axis`].
    pub const fn shape(&self) -> (usize, usize) {
        (self.bins[0], self.bins[1])
    }

    /// Bins along each axis (1 past the dimension).
    pub const fn bins_per_axis(&self) -> [usize; MAX_DIM] {
        self.bins
    }

    /// Bins in all.
    pub const fn bin_count(&self) -> usize {
        self.bins[0] * self.bins[1] * self.bins[2]
    }

    /// The smallest and largest difficulty in the box.
    pub fn difficulty_range(&self) -> (f64, f64) {
        if self.kind == SpaceKind::OneSided1D {
            return (self.lo[0], self.hi[0]);
        }
        let mut d_max = 0.0f64;
        for i in 0..self.dim {
            d_max = d_max.max((self.hi[i] - self.easy[i]).max(self.easy[i] - self.lo[i]) / self.scale[i]);
        }
        (0.0, d_max)
    }

    /// d(τ) of SPEC §2 and §9: τ (one-sided 1D), else max_i |τ_i − c_i| / s_i
    /// (|τ| and max(|x|, |y|) for the symmetric kinds, whose c is 0 and s 1).
    pub fn difficulty(&self, p: Point) -> f64 {
        match self.kind {
            SpaceKind::OneSided1D => p[0],
            SpaceKind::Symmetric1D => p[0].abs(),
            SpaceKind::Symmetric2D => p[0].abs().max(p[1].abs()),
            SpaceKind::Box => {
                let axes = p.iter().zip(&self.easy).zip(&self.scale).take(self.dim);
                axes.fold(0.0f64, |d, ((x, c), s)| d.max((x - c).abs() / s))
            }
        }
    }

    /// [start, end) of bin `k` along `axis`; the last bin ends at the box's end and may be narrower.
    pub(crate) fn axis_interval(&self, axis: usize, k: usize) -> (f64, f64) {
        let (lo, w) = (self.lo[axis], self.width[axis]);
        let start = lo + k as f64 * w;
        let end = if k + 1 == self.bins[axis] { self.hi[axis] } else { lo + (k + 1) as f64 * w };
        (start, end)
    }

    pub(crate) fn axis_centre(&self, axis: usize, k: usize) -> f64 {
        let (a, b) = self.axis_interval(axis, k);
        0.5 * (a + b)
    }

    /// The bin along `axis` holding coordinate `x` (assumed inside the box):
    /// k = ⌊(x − lo)/w + ε⌋ clamped to [0, n − 1], SPEC §2's one rule for edges.
    pub(crate) fn axis_bin(&self, axis: usize, x: f64) -> usize {
        // x ≥ lo, so truncation is floor; the float-to-int cast saturates.
        (((x - self.lo[axis]) / self.width[axis] + EDGE_EPSILON) as usize).min(self.bins[axis] - 1)
    }

    /// Per-axis indices of bin `b`.
    pub(crate) const fn split(&self, b: usize) -> [usize; MAX_DIM] {
        let [nx, ny, _] = self.bins;
        [b % nx, (b / nx) % ny, b / (nx * ny)]
    }

    /// Bin `b` of per-axis indices.
    pub(crate) const fn join(&self, [ix, iy, iz]: [usize; MAX_DIM]) -> usize {
        let [nx, ny, _] = self.bins;
        ix + nx * (iy + ny * iz)
    }

    /// The centre of bin `b`.
    pub fn centre(&self, b: usize) -> Point {
        let k = self.split(b);
        let mut c = [0.0; MAX_DIM];
        for (i, c) in c[..self.dim].iter_mut().enumerate() {
            *c = self.axis_centre(i, k[i]);
        }
        c
    }

    /// The difficulty of bin `b`'s centre.
    pub fn bin_difficulty(&self, b: usize) -> f64 {
        self.difficulty(self.centre(b))
    }

    /// The bin's length, area or volume: the weight of a uniform draw.
    pub fn area(&self, b: usize) -> f64 {
        let k = self.split(b);
        let mut a = self.axis_extent(0, k[0]);
        for (i, &k) in k.iter().enumerate().take(self.dim).skip(1) {
            a *= self.axis_extent(i, k);
        }
        a
    }

    pub(crate) fn axis_extent(&self, axis: usize, k: usize) -> f64 {
        let (a, b) = self.axis_interval(axis, k);
        b - a
    }

    /// Finite and inside the box on every used axis.
    pub fn contains(&self, p: Point) -> bool {
        (0..self.dim).all(|i| p[i].is_finite() && self.lo[i] <= p[i] && p[i] <= self.hi[i])
    }

    /// The bin holding task `p` (inside the box), by SPEC §2's one rule for edges.
    pub fn bin_of(&self, p: Point) -> usize {
        let mut k = [0; MAX_DIM];
        for (i, k) in k[..self.dim].iter_mut().enumerate() {
            *k = self.axis_bin(i, p[i]);
        }
        self.join(k)
    }

    /// The epoch-0 grid's task `j` of `n` (SPEC §3, §9).
    pub(crate) fn grid_point(&self, j: usize, n: usize) -> Point {
        let cell = |axis: usize, i: usize, count: usize| self.lo[axis] + (i as f64 + 0.5) * (self.hi[axis] - self.lo[axis]) / count as f64;
        match self.dim {
            1 if n == 1 => [0.5 * (self.lo[0] + self.hi[0]), 0.0, 0.0],
            1 => {
                let (lo, hi) = (self.lo[0], self.hi[0]);
                let t = if j + 1 == n { hi } else { lo + j as f64 * (hi - lo) / (n - 1) as f64 };
                [t, 0.0, 0.0]
            }
            2 => {
                let rows = grid_rows(n);
                let cols = n / rows;
                let (r, c) = (j / cols, j % cols);
                [cell(0, c, cols), cell(1, r, rows), 0.0]
            }
            _ => {
                let [k0, k1, k2] = grid_counts_3d(n);
                let (i0, i1, i2) = (j % k0, (j / k0) % k1, j / (k0 * k1));
                [cell(0, i0, k0), cell(1, i1, k1), cell(2, i2, k2)]
            }
        }
    }
}

/// k of the k × m epoch-0 grid: the largest divisor of n not above √n.
pub(crate) fn grid_rows(n: usize) -> usize {
    (1..=n).take_while(|k| k * k <= n).filter(|k| n.is_multiple_of(*k)).last().unwrap_or(1)
}

/// Cells per axis of the 3D epoch-0 grid (SPEC §9): a the largest divisor of
/// n not above ∛n, b the largest divisor of n/a not above √(n/a), c = n/(ab);
/// the largest count on axis 0, the smallest on axis 2.
pub(crate) fn grid_counts_3d(n: usize) -> [usize; MAX_DIM] {
    let a = (1..=n).take_while(|k| k * k * k <= n).filter(|k| n.is_multiple_of(*k)).last().unwrap_or(1);
    let b = grid_rows(n / a);
    let mut k = [a, b, n / (a * b)];
    k.sort_unstable();
    [k[2], k[1], k[0]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Config;

    #[test]
    fn paper_velocity_box_has_thirty_bins_of_width_one_tenth() {
        let s = Space::new(&Config::paper_velocity());
        assert_eq!(s.shape(), (30, 1));
        assert_eq!(s.axis_interval(0, 29), (0.1 * 29.0, 3.0));
        assert!((s.centre(0)[0] - 0.05).abs() < 1e-15);
        assert_eq!(s.bin_of([3.0, 0.0, 0.0]), 29);
        assert_eq!(s.bin_of([0.0, 0.0, 0.0]), 0);
        assert_eq!(s.bin_of([0.15, 0.0, 0.0]), 1);
    }

    #[test]
    fn last_bin_is_narrower_when_the_width_does_not_divide_the_box() {
        let s = Space::new(&Config { tau_max: 0.25, ..Config::paper_velocity() });
        assert_eq!(s.shape(), (3, 1));
        assert!((s.area(2) - 0.05).abs() < 1e-15);
        assert!((s.area(0) - 0.1).abs() < 1e-15);
        assert!((s.centre(2)[0] - 0.225).abs() < 1e-15);
    }

    #[test]
    fn chebyshev_difficulty_in_two_dimensions() {
        let s = Space::new(&Config::paper_navigation(0.5));
        assert_eq!(s.shape(), (10, 10));
        assert_eq!(s.difficulty([0.3, -0.4, 0.0]), 0.4);
        // Bin (ix 0, iy 9): centre (−0.45, 0.45).
        let b = 9 * 10;
        assert!((s.bin_difficulty(b) - 0.45).abs() < 1e-15);
        assert_eq!(s.bin_of([-0.45, 0.45, 0.0]), b);
    }

    #[test]
    fn grid_of_twenty_is_four_rows_of_five() {
        assert_eq!(grid_rows(20), 4);
        assert_eq!(grid_rows(40), 5);
        assert_eq!(grid_rows(7), 1);
        assert_eq!(grid_rows(1), 1);
        let s = Space::new(&Config::paper_navigation(0.5));
        assert_eq!(s.grid_point(0, 20), [-0.4, -0.375, 0.0]);
        assert_eq!(s.grid_point(19, 20), [0.4, 0.375, 0.0]);
    }

    #[test]
    fn one_dimensional_grid_includes_both_ends() {
        let s = Space::new(&Config::paper_velocity());
        assert_eq!(s.grid_point(0, 40)[0], 0.0);
        assert_eq!(s.grid_point(39, 40)[0], 3.0);
        assert!((s.grid_point(13, 40)[0] - 1.0).abs() < 1e-15);
    }
}
