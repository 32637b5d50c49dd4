//! Where a draw may land, exactly (SPEC §2 Draws): a pool is an interval of
//! difficulty (a region, one side of it, or the whole box), not a set of bins.
//!
//! Every pool is an outer box minus an inner box, the same interval on each
//! used axis: in 2D the square shell {a ≤ max(|x|, |y|) < b}, in symmetric 1D
//! the pair of intervals a ≤ |x| < b (or one side of it), in one-sided 1D the
//! interval [a, b). So a bin's part in the pool, b ∩ pool, has the measure
//! |Bx ∩ O|·|By ∩ O| − |Bx ∩ I|·|By ∩ I| from per-axis overlaps alone, and is
//! at most four rectangles (two intervals in 1D), drawn from without rejection.
//!
//! A draw picks bin b with probability ∝ weight(b)·|b ∩ pool|, weight 1
//! (uniform) or p(b)/|b| (prioritised), then a point uniformly in b ∩ pool.

use crate::rng::{Pcg32, UNIT};
use crate::schedule::{Region, Regions};
use crate::space::Space;
use crate::{MAX_BINS, MAX_BINS_PER_AXIS, MAX_DIM, MAX_TASKS, Point, SpaceKind};

/// A part of the box named by the regions in force.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Part {
    Whole,
    Region(Region),
    /// One side of 0 of T_middle, for symmetric 1D spaces.
    MiddleSide {
        positive: bool,
    },
}

/// The pool's set: inside `outer` on every used axis, and not inside `inner`
/// on every used axis. Each `inner[i]` lies within `outer[i]` and may be empty (length ≤ 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Shape {
    outer: [(f64, f64); MAX_DIM],
    inner: [(f64, f64); MAX_DIM],
}

/// The intersection of two closed intervals; empty when its end ≤ its start.
fn clip((a, b): (f64, f64), (c, d): (f64, f64)) -> (f64, f64) {
    (a.max(c), b.min(d))
}

fn length((a, b): (f64, f64)) -> f64 {
    (b - a).max(0.0)
}

impl Shape {
    /// The set of `part` under `regions`, clipped to the box.
    pub(crate) fn of(space: &Space, regions: Regions, part: Part) -> Shape {
        let (d_min, d_max) = space.difficulty_range();
        let ((d_lo, d_hi), side) = match part {
            Part::Whole => ((d_min, f64::INFINITY), None),
            Part::Region(Region::Easy) => ((d_min, regions.m1), None),
            Part::Region(Region::Middle) => ((regions.m1, regions.m2), None),
            Part::Region(Region::Difficult) => ((regions.m2, f64::INFINITY), None),
            Part::MiddleSide { positive } => ((regions.m1, regions.m2), Some(positive)),
        };
        // 1D sides: τ ≥ c and τ < c (the sides of 0 in symmetric 1D).
        let c = space.easy[0];
        let half = match side {
            None => (f64::NEG_INFINITY, f64::INFINITY),
            Some(true) => (c, f64::INFINITY),
            Some(false) => (f64::NEG_INFINITY, c),
        };
        let mut shape = Shape { outer: [(0.0, 0.0); MAX_DIM], inner: [(0.0, 0.0); MAX_DIM] };
        for i in 0..space.dim {
            let (lo, hi) = (space.lo[i], space.hi[i]);
            // d ≥ d_lo is "not inside the inner box"; d < d_hi "inside the outer one". Once
            // m2 ≥ d_max the outer box is the whole box: T_middle takes d_max (SPEC §4).
            let (outer, inner) = match space.kind {
                SpaceKind::OneSided1D => ((lo, d_hi.min(hi)), (lo, d_lo.min(hi))),
                SpaceKind::Symmetric1D | SpaceKind::Symmetric2D => {
                    let (h, a) = (d_hi.min(hi), d_lo.min(hi));
                    ((-h, h), (-a, a))
                }
                // B(c, r·s) ∩ box, the whole box from r = d_max on, where c + d_max·s may
                // round to just below the box's end (SPEC §9).
                SpaceKind::Box => {
                    let ball = |r: f64| {
                        if r >= d_max {
                            (lo, hi)
                        } else {
                            clip((space.easy[i] - r * space.scale[i], space.easy[i] + r * space.scale[i]), (lo, hi))
                        }
                    };
                    (ball(d_hi), ball(d_lo))
                }
            };
            let outer = clip(outer, half);
            (shape.outer[i], shape.inner[i]) = (outer, clip(clip(inner, half), outer));
        }
        shape
    }
}

/// A pool's total weight under each weighting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Masses {
    /// Σ |b ∩ pool|: the pool's length or area.
    pub(crate) area: f64,
    /// Σ p(b)·|b ∩ pool|/|b|: the pool's p-mass.
    pub(crate) priority: f64,
}

impl Masses {
    /// The weighting a draw really uses and the total under it: priority
    /// falls back to area when the pool holds no p-mass (SPEC §5).
    pub(crate) fn resolve(&self, wanted: Weighting) -> (Weighting, f64) {
        match wanted {
            Weighting::Priority if self.priority > 0.0 => (Weighting::Priority, self.priority),
            _ => (Weighting::Area, self.area),
        }
    }
}

/// How a draw weighs the bins of its pool.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Weighting {
    /// weight(b) = 1: uniform over the pool's measure.
    Area,
    /// weight(b) = p(b)/|b|: p restricted to the pool.
    Priority,
}

/// One draw packed into a sort key: its pool (the high bits), 53 random bits
/// (the unit draw that picks its bin) and its slot in the epoch (the low bits).
/// Sorting the keys groups each pool's draws in increasing order of their unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct DrawKey(u64);

impl DrawKey {
    const SLOT_BITS: u32 = 8;
    const UNIT_BITS: u32 = 53;
    pub(crate) const POOL_BITS: u32 = 64 - Self::UNIT_BITS - Self::SLOT_BITS;

    pub(crate) fn new(pool: u64, bits53: u64, slot: usize) -> Self {
        debug_assert!(pool < 1 << Self::POOL_BITS && bits53 < 1 << Self::UNIT_BITS && slot < 1 << Self::SLOT_BITS);
        DrawKey(pool << (Self::UNIT_BITS + Self::SLOT_BITS) | bits53 << Self::SLOT_BITS | slot as u64)
    }

    pub(crate) fn pool(self) -> u64 {
        self.0 >> (Self::UNIT_BITS + Self::SLOT_BITS)
    }

    /// The unit draw in [0, 1).
    fn unit(self) -> f64 {
        ((self.0 >> Self::SLOT_BITS) & ((1 << Self::UNIT_BITS) - 1)) as f64 * UNIT
    }

    pub(crate) fn slot(self) -> usize {
        (self.0 & ((1 << Self::SLOT_BITS) - 1)) as usize
    }
}

// The capacities the key and the bin indices silently depend on.
const _: () = assert!(MAX_TASKS <= 1 << DrawKey::SLOT_BITS, "every slot fits the key's slot field");
const _: () = assert!(MAX_BINS <= u16::MAX as usize + 1, "bin indices fit in u16");

/// Axis bins a cover holds in all: Σ n_i over the axes of a box of at most
/// [`MAX_BINS`] bins with at most [`MAX_BINS_PER_AXIS`] per axis is at most 64 + 64 + 1.
const AXIS_SLOTS: usize = 2 * MAX_BINS_PER_AXIS + 1;

/// A shape laid over the bins: per axis bin, the length of its part inside
/// the outer and the inner interval and those lengths over the bin's extent.
#[derive(Clone, Debug)]
pub(crate) struct Cover {
    /// The pool's totals under the p it was laid with.
    pub(crate) masses: Masses,
    shape: Shape,
    dim: usize,
    /// Bins along each axis (1 past the dimension).
    bins: [usize; MAX_DIM],
    /// Axis i's bins are `axis[offset[i]..offset[i] + bins[i]]`.
    offset: [usize; MAX_DIM],
    axis: [AxisCover; AXIS_SLOTS],
    /// Along axis i, the bins `first[i]..end[i]` meet the outer interval; no other bin is in the pool.
    first: [usize; MAX_DIM],
    end: [usize; MAX_DIM],
}

/// One axis bin's share of a shape's outer and inner interval; for several
/// axes (a [`Cell`] of axes 1 and 2), the products of their shares.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct AxisCover {
    outer_len: f64,
    inner_len: f64,
    outer_frac: f64,
    inner_frac: f64,
}

/// The products of axes 1 and 2's shares for one (iy, iz): with axis 0's,
/// a bin's measure x.outer·c.outer − x.inner·c.inner. An unused axis shares 1
/// in everything, and ·1 is exact, so 1D and 2D bins get the bits of their
/// own formulas (x.outer − x.inner, x.outer·y.outer − x.inner·y.inner).
pub(crate) type Cell = AxisCover;

impl AxisCover {
    /// An unused axis: all of it is inside both intervals.
    const ONE: AxisCover = AxisCover { outer_len: 1.0, inner_len: 1.0, outer_frac: 1.0, inner_frac: 1.0 };

    fn times(&self, o: &AxisCover) -> AxisCover {
        AxisCover {
            outer_len: self.outer_len * o.outer_len,
            inner_len: self.inner_len * o.inner_len,
            outer_frac: self.outer_frac * o.outer_frac,
            inner_frac: self.inner_frac * o.inner_frac,
        }
    }
}

// Σ n_i ≤ 64 + 64 + 1 for n_i ≤ 64 and Π n_i ≤ 4096: the largest sum puts two axes at 64.
const _: () = assert!(MAX_BINS == MAX_BINS_PER_AXIS * MAX_BINS_PER_AXIS && MAX_DIM == 3, "AXIS_SLOTS assumes these capacities");

impl Cover {
    /// A cover of nothing, to be laid over a shape.
    pub(crate) const EMPTY: Cover = Cover {
        masses: Masses { area: 0.0, priority: 0.0 },
        shape: Shape { outer: [(0.0, 0.0); MAX_DIM], inner: [(0.0, 0.0); MAX_DIM] },
        dim: 1,
        bins: [1; MAX_DIM],
        offset: [0; MAX_DIM],
        axis: [AxisCover { outer_len: 0.0, inner_len: 0.0, outer_frac: 0.0, inner_frac: 0.0 }; AXIS_SLOTS],
        first: [0; MAX_DIM],
        end: [0; MAX_DIM],
    };

    /// The cover of `shape`, with its masses under `p`.
    #[cfg(test)]
    pub(crate) fn new(space: &Space, shape: Shape, p: &[f64]) -> Self {
        let mut cover = Cover::EMPTY;
        cover.lay(space, shape, p);
        cover
    }

    /// Lays this cover, fresh from [`Cover::EMPTY`], over `shape`, in place
    /// (covers are 4 KB: they are not moved around), with its masses under `p`.
    /// Only the axis bins that meet the shape are written; the rest stay empty.
    pub(crate) fn lay(&mut self, space: &Space, shape: Shape, p: &[f64]) {
        debug_assert!(self.end == [0; MAX_DIM] && self.axis.iter().all(|a| a.outer_len == 0.0), "lay needs an empty cover");
        debug_assert!(space.bin_count() <= MAX_BINS);
        (self.shape, self.dim, self.bins) = (shape, space.dim, space.bins);
        let mut at = 0;
        for i in 0..MAX_DIM {
            self.offset[i] = at;
            at += self.bins[i];
            if i >= space.dim {
                // An unused axis: its one bin, wholly inside both intervals.
                (self.first[i], self.end[i]) = (0, 1);
                self.axis[at - 1] = AxisCover::ONE;
                continue;
            }
            let n = self.bins[i];
            (self.first[i], self.end[i]) = (n, 0);
            let outer_i = shape.outer[i];
            // Bins before the one holding the outer start, less one for its edge rule,
            // end before the interval and are never read: start the scan there.
            let start = space.axis_bin(i, outer_i.0.max(space.lo[i])).saturating_sub(1);
            for k in start..n {
                let bin = space.axis_interval(i, k);
                let outer = length(clip(bin, outer_i));
                if outer == 0.0 {
                    if self.end[i] > 0 {
                        break;
                    }
                    continue;
                }
                let (inner, extent) = (length(clip(bin, shape.inner[i])), bin.1 - bin.0);
                self.axis[self.offset[i] + k] = AxisCover {
                    outer_len: outer,
                    inner_len: inner,
                    outer_frac: fraction(outer, extent),
                    inner_frac: fraction(inner, extent),
                };
                self.first[i] = self.first[i].min(k);
                self.end[i] = k + 1;
            }
        }
        debug_assert!(at <= AXIS_SLOTS);
        self.masses = self.sum_masses(p);
    }

    #[inline]
    fn at(&self, i: usize, k: usize) -> &AxisCover {
        &self.axis[self.offset[i] + k]
    }

    /// |b ∩ pool| for the bin of axis-0 share `x` in `cell`. Rounding is monotone and
    /// inner ⊂ outer, so the difference is never below 0; a bin wholly inside the
    /// inner box gets exactly 0.
    #[inline]
    fn measure(x: &AxisCover, cell: &Cell) -> f64 {
        x.outer_len * cell.outer_len - x.inner_len * cell.inner_len
    }

    /// |b ∩ pool| / |b|.
    #[inline]
    fn fraction(x: &AxisCover, cell: &Cell) -> f64 {
        x.outer_frac * cell.outer_frac - x.inner_frac * cell.inner_frac
    }

    /// Bin b (axis-0 share `x` in `cell`)'s weight·|b ∩ pool|: its share of a draw before normalisation.
    #[inline]
    pub(crate) fn weight(weighting: Weighting, p: &[f64], b: usize, x: &AxisCover, cell: &Cell) -> f64 {
        match weighting {
            Weighting::Area => Self::measure(x, cell),
            Weighting::Priority => p[b] * Self::fraction(x, cell),
        }
    }

    /// |b ∩ pool| for bin `k` (per-axis indices), for tests.
    #[cfg(test)]
    fn measure_at(&self, k: [usize; MAX_DIM]) -> f64 {
        Self::measure(self.at(0, k[0]), &self.at(1, k[1]).times(self.at(2, k[2])))
    }

    /// |b ∩ pool| / |b| for bin `k`, for tests.
    #[cfg(test)]
    fn fraction_at(&self, k: [usize; MAX_DIM]) -> f64 {
        Self::fraction(self.at(0, k[0]), &self.at(1, k[1]).times(self.at(2, k[2])))
    }

    /// Calls `visit(b, x, cell)` on every bin that meets the outer box, axis 0
    /// fastest (row by row in 2D), until it returns false.
    #[inline]
    pub(crate) fn sweep(&self, mut visit: impl FnMut(usize, &AxisCover, &Cell) -> bool) {
        let [nx, ny, _] = self.bins;
        let row = &self.axis[self.offset[0]..self.offset[0] + nx];
        for iz in self.first[2]..self.end[2] {
            let z = self.at(2, iz);
            for iy in self.first[1]..self.end[1] {
                let cell = self.at(1, iy).times(z);
                let start = nx * (iy + ny * iz);
                for (ix, x) in row.iter().enumerate().take(self.end[0]).skip(self.first[0]) {
                    if !visit(start + ix, x, &cell) {
                        return;
                    }
                }
            }
        }
    }

    /// Both totals, from one sweep in the order the draws sum them.
    fn sum_masses(&self, p: &[f64]) -> Masses {
        let mut m = Masses { area: 0.0, priority: 0.0 };
        self.sweep(|b, x, cell| {
            m.area += Self::weight(Weighting::Area, p, b, x, cell);
            m.priority += Self::weight(Weighting::Priority, p, b, x, cell);
            true
        });
        m
    }

    /// Places a pool's draws, given as sorted keys, by one sweep over the
    /// cumulative weights: `bins[slot]` gets each key's bin.
    pub(crate) fn choose_bins(&self, (weighting, total): (Weighting, f64), p: &[f64], keys: &[DrawKey], bins: &mut [u16]) {
        let (unit, slot) = (DrawKey::unit, DrawKey::slot);
        let (mut cumulative, mut next, mut last) = (0.0, 0, None);
        self.sweep(|b, x, cell| {
            let w = Self::weight(weighting, p, b, x, cell);
            if w > 0.0 {
                cumulative += w;
                last = Some(b as u16);
                while next < keys.len() && unit(keys[next]) * total < cumulative {
                    bins[slot(keys[next])] = b as u16;
                    next += 1;
                }
            }
            next < keys.len()
        });
        // Rounding can leave a draw at the very top of the range: it belongs to the last bin.
        let last = last.unwrap_or(0);
        for &key in &keys[next..] {
            bins[slot(key)] = last;
        }
    }

    /// [`Cover::choose_bins`] for a 1D cover, with the same bins, from keys in
    /// any order: each draw's bin is the first whose cumulative weight exceeds
    /// its unit·total, which is the number of bins whose cumulative weight does
    /// not (the cumulative weights never fall). Counting has no branch to
    /// mispredict and needs no sort, where the sweep's merge of keys and bins
    /// branches on every step.
    pub(crate) fn choose_bins_1d<'k>(
        &self,
        (weighting, total): (Weighting, f64),
        p: &[f64],
        keys: impl Iterator<Item = &'k DrawKey>,
        bins: &mut [u16],
    ) {
        debug_assert!(self.dim == 1);
        let mut cumulative = [0.0; MAX_BINS_PER_AXIS];
        let (mut sum, mut last) = (0.0, None);
        let (first, end) = (self.first[0], self.end[0]);
        for k in first..end {
            let w = Self::weight(weighting, p, k, self.at(0, k), &Cell::ONE);
            // The sweep's sum skips w = 0; adding +0 to a sum ≥ 0 changes no bit either.
            sum += w;
            cumulative[k - first] = sum;
            if w > 0.0 {
                last = Some(k as u16);
            }
        }
        let cumulative = &cumulative[..end.saturating_sub(first)];
        for &key in keys {
            let target = key.unit() * total;
            let below = cumulative.iter().map(|&c| usize::from(c <= target)).sum::<usize>();
            // Rounding can leave a draw at the very top of the range: it belongs to the last bin.
            bins[key.slot()] = if below < cumulative.len() { (first + below) as u16 } else { last.unwrap_or(0) };
        }
    }

    /// A point uniform in bin b ∩ pool: b ∩ outer box minus b ∩ inner box,
    /// split into at most 2·dim disjoint boxes (slabs axis by axis, lower then
    /// upper: in 2D four rectangles, in 1D two intervals) and drawn from by
    /// measure. Consumes one unit for the piece when more than one has
    /// measure, then one per axis.
    pub(crate) fn point_in(&self, space: &Space, b: usize, rng: &mut Pcg32) -> Point {
        let dim = self.dim;
        if dim == 1 {
            let a_x = clip(space.axis_interval(0, b), self.shape.outer[0]);
            let c_x = clip(a_x, self.shape.inner[0]);
            // b ∩ pool is a_x less c_x: one interval, or two when c_x lies inside it.
            let piece = if c_x.1 <= c_x.0 {
                a_x
            } else {
                let (left, right) = ((a_x.0, c_x.0), (c_x.1, a_x.1));
                match (length(left) > 0.0, length(right) > 0.0) {
                    (true, true) if rng.next_unit() * (length(left) + length(right)) >= length(left) => right,
                    (true, _) => left,
                    (false, _) => right,
                }
            };
            return [open_draw(piece, rng), 0.0, 0.0];
        }
        let k = space.split(b);
        let (mut a, mut c) = ([(0.0, 0.0); MAX_DIM], [(0.0, 0.0); MAX_DIM]);
        for i in 0..dim {
            a[i] = clip(space.axis_interval(i, k[i]), self.shape.outer[i]);
            c[i] = clip(a[i], self.shape.inner[i]);
        }
        let chosen = if (0..dim).any(|i| length(c[i]) == 0.0) {
            a
        } else {
            // Slab `2i` lies below the inner box along axis i, `2i + 1` above; along the
            // axes before i it is the inner box's, along those after it the bin's.
            let piece = |j: usize| {
                let i = j / 2;
                let mut p = a;
                p[..i].copy_from_slice(&c[..i]);
                p[i] = if j.is_multiple_of(2) { (a[i].0, c[i].0) } else { (c[i].1, a[i].1) };
                p
            };
            // 1·l0·l1 = l0·l1 to the bit: the 2D areas of the paper's spaces.
            let volume = |p: &[(f64, f64); MAX_DIM]| p[..dim].iter().fold(1.0, |v, &x| v * length(x));
            let (mut chosen, mut total, mut with_measure) = (piece(0), 0.0, 0);
            for j in 0..2 * dim {
                let p = piece(j);
                if volume(&p) > 0.0 {
                    (chosen, total, with_measure) = (p, total + volume(&p), with_measure + 1);
                }
            }
            if with_measure > 1 {
                let target = rng.next_unit() * total;
                let mut cumulative = 0.0;
                for j in 0..2 * dim {
                    let p = piece(j);
                    cumulative += volume(&p);
                    if volume(&p) > 0.0 && target < cumulative {
                        chosen = p;
                        break;
                    }
                }
            }
            chosen
        };
        let mut point = [0.0; MAX_DIM];
        for (x, &piece) in point[..dim].iter_mut().zip(&chosen[..dim]) {
            *x = open_draw(piece, rng);
        }
        point
    }
}

/// part / whole, dividing only for a bin partly inside: a bin wholly inside an
/// interval gets exactly 1, so p(b) passes unscaled, and most bins cost no division.
fn fraction(part: f64, whole: f64) -> f64 {
    if part == whole {
        1.0
    } else if part == 0.0 {
        0.0
    } else {
        part / whole
    }
}

/// A point uniform strictly inside (a, b): never on a bin edge or a region
/// bound, so a T_middle draw has m1 < d < m2 whatever the rounding.
/// A piece of no length (only a box whose measure underflows gives one) yields its start.
#[inline]
fn open_draw((a, b): (f64, f64), rng: &mut Pcg32) -> f64 {
    // The midpoints of 2⁵³ equal cells of [0, 1): uniform on (0, 1).
    let u = (rng.next_bits53() as f64 + 0.5) * UNIT;
    let x = a + u * (b - a);
    if a < x && x < b {
        x
    } else if b <= a.next_up() {
        a
    } else if x <= a {
        a.next_up()
    } else {
        b.next_down()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Config;

    fn regions(m1: f64, m2: f64, d_max: f64) -> Regions {
        Regions { m1, m2, expansions: 0, d_max }
    }

    #[test]
    fn shell_measure_per_bin_worked_by_hand() {
        // [−0.5, 0.5]², w 0.1, T_middle = [0.4, 0.425): the outer ring of bins holds
        // strips 0.025 wide. Edge bin (ix 9, iy 5): [0.4, 0.5) × [0, 0.1) ∩ shell =
        // [0.4, 0.425) × [0, 0.1): 0.0025. Corner bin (9, 9): [0.4, 0.425)²: 0.000625.
        let space = Space::new(&Config::paper_navigation(0.5));
        let cover = Cover::new(&space, Shape::of(&space, regions(0.4, 0.425, 0.5), Part::Region(Region::Middle)), &[0.01; 100]);
        assert!((cover.measure_at([9, 5, 0]) - 0.0025).abs() < 1e-15);
        assert!((cover.measure_at([9, 9, 0]) - 0.025 * 0.025).abs() < 1e-15);
        assert_eq!(cover.measure_at([5, 5, 0]), 0.0);
        assert_eq!(cover.measure_at([8, 5, 0]), 0.0);
        // Total: the shell's area 4·(0.425² − 0.4²) = 0.0825.
        let m = cover.masses;
        assert!((m.area - 0.0825).abs() < 1e-14, "{}", m.area);
        // Uniform p = 1/100 per bin of area 0.01: p-mass = area / box area.
        assert!((m.priority - 0.0825).abs() < 1e-14, "{}", m.priority);
    }

    #[test]
    fn one_sided_interval_inside_one_bin() {
        // [0, 3], T_middle = [2.9, 2.925): all of it in bin 29, a quarter of the bin.
        let space = Space::new(&Config::paper_velocity());
        let cover = Cover::new(&space, Shape::of(&space, regions(2.9, 2.925, 3.0), Part::Region(Region::Middle)), &[0.0; 30]);
        assert_eq!((cover.first[0], cover.end[0]), (0, 30));
        assert!((cover.measure_at([29, 0, 0]) - 0.025).abs() < 1e-15);
        assert!((cover.fraction_at([29, 0, 0]) - 0.25).abs() < 1e-12);
        // Bin 28 ends at 0 + 29·0.1 = 2.9000000000000004, so it holds a 4e-16 sliver of [2.9, 2.925).
        assert!((0..28).all(|k| cover.measure_at([k, 0, 0]) == 0.0));
        assert!(cover.measure_at([28, 0, 0]) < 1e-15);
    }

    #[test]
    fn symmetric_sides_and_zero_measure_parts() {
        let space = Space::new(&Config { kind: SpaceKind::Symmetric1D, tau_min: -3.0, ..Config::paper_velocity() });
        let r = regions(1.0, 1.25, 3.0);
        let masses = |regions, part| Cover::new(&space, Shape::of(&space, regions, part), &[0.0; 60]).masses;
        let side = |positive| masses(r, Part::MiddleSide { positive });
        assert!((side(true).area - 0.25).abs() < 1e-12 && (side(false).area - 0.25).abs() < 1e-12);
        // Both sides make the whole of T_middle.
        let middle = masses(r, Part::Region(Region::Middle));
        assert!((middle.area - 0.5).abs() < 1e-12);
        // Past d_max (every expansion done), T_middle is empty and T_easy the box.
        let done = regions(3.225, 3.375, 3.0);
        assert_eq!(masses(done, Part::Region(Region::Middle)).area, 0.0);
        let easy = masses(done, Part::Region(Region::Easy));
        assert!((easy.area - 6.0).abs() < 1e-12);
    }

    #[test]
    fn counting_places_every_1d_draw_in_the_bin_the_sweep_does() {
        // Random regions, p (a third of the bins at 0, so zero-weight bins sit
        // inside pools), parts and weightings over both 1D kinds, with units up to
        // 1 − 2⁻⁵³ (the top of the range): the count on unsorted keys and the
        // sweep on sorted keys must agree on every draw.
        let mut rng = Pcg32::from_seed_u64(7);
        let spaces = [
            Space::new(&Config::paper_velocity()),
            Space::new(&Config { kind: SpaceKind::Symmetric1D, tau_min: -3.0, ..Config::paper_velocity() }),
            Space::new(&Config { tau_max: 0.25, ..Config::paper_velocity() }),
        ];
        let parts = [
            Part::Whole,
            Part::Region(Region::Easy),
            Part::Region(Region::Middle),
            Part::Region(Region::Difficult),
            Part::MiddleSide { positive: true },
            Part::MiddleSide { positive: false },
        ];
        // Exact ties first: bins 0.25 wide over [0, 2], so the cumulative areas are
        // exactly 0.25·(k + 1), and unit m/8 draws target 0.25·m, the end of bin m − 1:
        // a draw on a bin's end belongs to the next bin.
        let space = Space::new(&Config { tau_max: 2.0, bin_width: 0.25, ..Config::paper_velocity() });
        let cover = Cover::new(&space, Shape::of(&space, regions(9.0, 9.0, 2.0), Part::Whole), &[0.125; 8]);
        assert_eq!(cover.masses.area, 2.0);
        let ties: [DrawKey; 8] = core::array::from_fn(|m| DrawKey::new(0, (m as u64) << (DrawKey::UNIT_BITS - 3), m));
        let (mut counted, mut swept) = ([u16::MAX; 8], [u16::MAX; 8]);
        cover.choose_bins_1d(cover.masses.resolve(Weighting::Area), &[0.125; 8], ties.iter(), &mut counted);
        cover.choose_bins(cover.masses.resolve(Weighting::Area), &[0.125; 8], &ties, &mut swept);
        assert_eq!((counted, swept), ([0, 1, 2, 3, 4, 5, 6, 7], [0, 1, 2, 3, 4, 5, 6, 7]));

        let mut compared = 0;
        for trial in 0..3000 {
            let space = &spaces[trial % spaces.len()];
            let (nx, _) = space.shape();
            let mut p = [0.0; 64];
            for q in &mut p[..nx] {
                *q = if rng.next_unit() < 1.0 / 3.0 { 0.0 } else { rng.next_unit() };
            }
            let d_max = space.difficulty_range().1;
            let m1 = rng.next_unit() * 1.1 * d_max;
            let m2 = m1 + rng.next_unit() * 0.3 * d_max;
            let part = parts[(rng.next_bits53() % parts.len() as u64) as usize];
            let cover = Cover::new(space, Shape::of(space, regions(m1, m2, d_max), part), &p[..nx]);
            let wanted = if rng.next_unit() < 0.5 { Weighting::Area } else { Weighting::Priority };
            let resolved = cover.masses.resolve(wanted);
            if resolved.1 <= 0.0 {
                continue; // an empty pool takes no draws
            }
            let keys: [DrawKey; 40] = core::array::from_fn(|slot| {
                let bits = if slot == 0 { (1 << DrawKey::UNIT_BITS) - 1 } else { rng.next_bits53() };
                DrawKey::new(1, bits, slot)
            });
            let (mut counted, mut swept) = ([u16::MAX; 40], [u16::MAX; 40]);
            cover.choose_bins_1d(resolved, &p[..nx], keys.iter(), &mut counted);
            let mut sorted = keys;
            sorted.sort_unstable();
            cover.choose_bins(resolved, &p[..nx], &sorted, &mut swept);
            assert_eq!(counted, swept, "trial {trial}: {part:?} {wanted:?} m1 {m1} m2 {m2}");
            compared += 1;
        }
        assert!(compared > 2000, "{compared} pools compared");
    }

    #[test]
    fn points_stay_strictly_inside_the_bin_and_the_shell() {
        let space = Space::new(&Config::paper_navigation(0.5));
        let shape = Shape::of(&space, regions(0.4, 0.425, 0.5), Part::Region(Region::Middle));
        let cover = Cover::new(&space, shape, &[0.01; 100]);
        let mut rng = Pcg32::from_seed_u64(3);
        for b in 0..100 {
            if cover.measure_at([b % 10, b / 10, 0]) == 0.0 {
                continue;
            }
            for _ in 0..200 {
                let t = cover.point_in(&space, b, &mut rng);
                let d = space.difficulty(t);
                assert!((0.4..0.425).contains(&d), "bin {b}: {t:?}");
                assert_eq!(space.bin_of(t), b);
            }
        }
    }
}
