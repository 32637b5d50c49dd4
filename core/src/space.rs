//! Geometry of the task box: bins, their centres, areas and difficulty (SPEC §2).

use crate::config::{SpaceKind, bins_per_axis};
use crate::{Config, Point};

/// A coordinate within this many bin widths below a bin edge counts as on it
/// (SPEC §2 Edges), so that a decimal grid point such as 0.3 with w = 0.1 lands
/// in the bin that starts at 0.3 although (0.3 − 0)/0.1 rounds to 2.9999999999999996.
pub(crate) const EDGE_EPSILON: f64 = 1e-9;

/// The binned task box. Bin `b = iy * nx + ix`; 1D spaces have `ny = 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Space {
    pub(crate) kind: SpaceKind,
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) width: f64,
    pub(crate) per_axis: usize,
}

impl Space {
    /// The binned box of a config, once the config is valid.
    pub fn of(config: &Config) -> Result<Self, crate::Error> {
        config.validate()?;
        Ok(Space::new(config))
    }

    /// Assumes a validated config.
    pub(crate) fn new(config: &Config) -> Self {
        Space {
            kind: config.kind,
            lo: config.tau_min,
            hi: config.tau_max,
            width: config.bin_width,
            per_axis: bins_per_axis(config.tau_min, config.tau_max, config.bin_width),
        }
    }

    /// Coordinates per task: 1 or 2.
    pub const fn dim(&self) -> usize {
        self.kind.dim()
    }

    /// Bins along x and along y.
    pub const fn shape(&self) -> (usize, usize) {
        match self.kind {
            SpaceKind::Symmetric2D => (self.per_axis, self.per_axis),
            _ => (self.per_axis, 1),
        }
    }

    /// Bins in all (nx · ny).
    pub const fn bin_count(&self) -> usize {
        let (nx, ny) = self.shape();
        nx * ny
    }

    /// The smallest and largest difficulty in the box.
    pub fn difficulty_range(&self) -> (f64, f64) {
        match self.kind {
            SpaceKind::OneSided1D => (self.lo, self.hi),
            _ => (0.0, self.hi),
        }
    }

    /// d(τ) of SPEC §2.
    pub fn difficulty(&self, p: Point) -> f64 {
        match self.kind {
            SpaceKind::OneSided1D => p[0],
            SpaceKind::Symmetric1D => p[0].abs(),
            SpaceKind::Symmetric2D => p[0].abs().max(p[1].abs()),
        }
    }

    /// [start, end) of bin `k` along an axis; the last bin ends at `hi` and may be narrower.
    pub(crate) fn axis_interval(&self, k: usize) -> (f64, f64) {
        let start = self.lo + k as f64 * self.width;
        let end = if k + 1 == self.per_axis { self.hi } else { self.lo + (k + 1) as f64 * self.width };
        (start, end)
    }

    pub(crate) fn axis_centre(&self, k: usize) -> f64 {
        let (a, b) = self.axis_interval(k);
        0.5 * (a + b)
    }

    /// The axis bin holding coordinate `x` (assumed inside the box):
    /// k = ⌊(x − lo)/w + ε⌋ clamped to [0, n − 1], SPEC §2's one rule for edges.
    pub(crate) fn axis_bin(&self, x: f64) -> usize {
        // x ≥ lo, so truncation is floor; the float-to-int cast saturates.
        (((x - self.lo) / self.width + EDGE_EPSILON) as usize).min(self.per_axis - 1)
    }

    /// (ix, iy) of bin `b`.
    pub(crate) const fn split(&self, b: usize) -> (usize, usize) {
        let (nx, _) = self.shape();
        (b % nx, b / nx)
    }

    /// The centre of bin `b`.
    pub fn centre(&self, b: usize) -> Point {
        let (ix, iy) = self.split(b);
        match self.kind {
            SpaceKind::Symmetric2D => [self.axis_centre(ix), self.axis_centre(iy)],
            _ => [self.axis_centre(ix), 0.0],
        }
    }

    /// The difficulty of bin `b`'s centre.
    pub fn bin_difficulty(&self, b: usize) -> f64 {
        self.difficulty(self.centre(b))
    }

    /// The bin's length (1D) or area (2D): the weight of a uniform draw.
    pub fn area(&self, b: usize) -> f64 {
        let (ix, iy) = self.split(b);
        match self.kind {
            SpaceKind::Symmetric2D => self.axis_extent(ix) * self.axis_extent(iy),
            _ => self.axis_extent(ix),
        }
    }

    pub(crate) fn axis_extent(&self, k: usize) -> f64 {
        let (a, b) = self.axis_interval(k);
        b - a
    }

    /// Finite and inside the box on every used axis.
    pub fn contains(&self, p: Point) -> bool {
        p[..self.dim()].iter().all(|&x| x.is_finite() && self.lo <= x && x <= self.hi)
    }

    /// The bin holding task `p` (inside the box), by SPEC §2's one rule for edges.
    pub fn bin_of(&self, p: Point) -> usize {
        match self.kind {
            SpaceKind::Symmetric2D => self.axis_bin(p[1]) * self.per_axis + self.axis_bin(p[0]),
            _ => self.axis_bin(p[0]),
        }
    }

    /// The epoch-0 grid's task `j` of `n` (SPEC §3).
    pub(crate) fn grid_point(&self, j: usize, n: usize) -> Point {
        match self.kind {
            SpaceKind::Symmetric2D => {
                let rows = grid_rows(n);
                let cols = n / rows;
                let (r, c) = (j / cols, j % cols);
                let cell = |i: usize, count: usize| self.lo + (i as f64 + 0.5) * (self.hi - self.lo) / count as f64;
                [cell(c, cols), cell(r, rows)]
            }
            _ if n == 1 => [0.5 * (self.lo + self.hi), 0.0],
            _ => {
                let t = if j + 1 == n { self.hi } else { self.lo + j as f64 * (self.hi - self.lo) / (n - 1) as f64 };
                [t, 0.0]
            }
        }
    }
}

/// k of the k × m epoch-0 grid: the largest divisor of n not above √n.
pub(crate) fn grid_rows(n: usize) -> usize {
    (1..=n).take_while(|k| k * k <= n).filter(|k| n.is_multiple_of(*k)).last().unwrap_or(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Config;

    #[test]
    fn paper_velocity_box_has_thirty_bins_of_width_one_tenth() {
        let s = Space::new(&Config::paper_velocity());
        assert_eq!(s.shape(), (30, 1));
        assert_eq!(s.axis_interval(29), (0.1 * 29.0, 3.0));
        assert!((s.centre(0)[0] - 0.05).abs() < 1e-15);
        assert_eq!(s.bin_of([3.0, 0.0]), 29);
        assert_eq!(s.bin_of([0.0, 0.0]), 0);
        assert_eq!(s.bin_of([0.15, 0.0]), 1);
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
        assert_eq!(s.difficulty([0.3, -0.4]), 0.4);
        // Bin (ix 0, iy 9): centre (−0.45, 0.45).
        let b = 9 * 10;
        assert!((s.bin_difficulty(b) - 0.45).abs() < 1e-15);
        assert_eq!(s.bin_of([-0.45, 0.45]), b);
    }

    #[test]
    fn grid_of_twenty_is_four_rows_of_five() {
        assert_eq!(grid_rows(20), 4);
        assert_eq!(grid_rows(40), 5);
        assert_eq!(grid_rows(7), 1);
        assert_eq!(grid_rows(1), 1);
        let s = Space::new(&Config::paper_navigation(0.5));
        assert_eq!(s.grid_point(0, 20), [-0.4, -0.375]);
        assert_eq!(s.grid_point(19, 20), [0.4, 0.375]);
    }

    #[test]
    fn one_dimensional_grid_includes_both_ends() {
        let s = Space::new(&Config::paper_velocity());
        assert_eq!(s.grid_point(0, 40)[0], 0.0);
        assert_eq!(s.grid_point(39, 40)[0], 3.0);
        assert!((s.grid_point(13, 40)[0] - 1.0).abs() < 1e-15);
    }
}
