//! What a trainer tells the engine once, at construction.

use crate::spline::Interpolation;
use crate::{Error, MAX_BIN_WIDTH, MAX_BINS, MAX_BINS_PER_AXIS, MAX_COORDINATE, MAX_DIM, MAX_TASKS, MIN_BIN_WIDTH};

/// The shape of the task space and how difficulty is read from a task (SPEC §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpaceKind {
    /// [τmin, τmax] with 0 ≤ τmin; difficulty τ (velocity tasks).
    OneSided1D,
    /// [−τmax, τmax]; difficulty |τ| (the paper's Eq. aprroach1-negative).
    Symmetric1D,
    /// [−L, L]²; difficulty max(|x|, |y|), so regions are square shells (2D navigation).
    Symmetric2D,
    /// Any box of 1 to 3 axes with an easy point c and scales s (SPEC §9):
    /// difficulty max_i |x_i − c_i| / s_i, from [`Config::boxed`].
    Box,
}

impl SpaceKind {
    /// Coordinates per task of the paper's kinds (a box has its own, [`BoxSpace::dim`]).
    pub const fn paper_dim(self) -> Option<usize> {
        match self {
            SpaceKind::Symmetric2D => Some(2),
            SpaceKind::OneSided1D | SpaceKind::Symmetric1D => Some(1),
            SpaceKind::Box => None,
        }
    }

    /// Inverse of `code`, for bindings that receive integers.
    pub const fn from_code(code: i32) -> Result<Self, Error> {
        match code {
            0 => Ok(SpaceKind::OneSided1D),
            1 => Ok(SpaceKind::Symmetric1D),
            2 => Ok(SpaceKind::Symmetric2D),
            3 => Ok(SpaceKind::Box),
            _ => Err(Error::InvalidSpaceKind),
        }
    }

    /// The stable integer of this kind (C ABI and snapshots).
    pub const fn code(self) -> i32 {
        self as i32
    }
}

/// How each epoch's tasks are drawn (SPEC §3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// MAML's baseline: uniform over the box at every epoch.
    Uniform,
    /// Approach I alone: region restriction, uniform within each region.
    Approach1,
    /// Approach II alone: the whole box is T_easy, δ-mixed prioritised sampling.
    Approach2,
    /// Both approaches: RMRL-GTS.
    RmrlGts,
}

impl Strategy {
    /// Inverse of `code`, for bindings that receive integers.
    pub const fn from_code(code: i32) -> Result<Self, Error> {
        match code {
            0 => Ok(Strategy::Uniform),
            1 => Ok(Strategy::Approach1),
            2 => Ok(Strategy::Approach2),
            3 => Ok(Strategy::RmrlGts),
            _ => Err(Error::InvalidStrategy),
        }
    }

    /// The stable integer of this strategy (C ABI and snapshots).
    pub const fn code(self) -> i32 {
        self as i32
    }

    /// Whether Approach I's regions govern the draws.
    pub const fn restricts_regions(self) -> bool {
        matches!(self, Strategy::Approach1 | Strategy::RmrlGts)
    }

    /// Whether epoch 0 is the constant-interval grid (all but `uniform`).
    pub const fn starts_with_grid(self) -> bool {
        !matches!(self, Strategy::Uniform)
    }
}

/// How epochs weigh a bin's records in f (SPEC §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WeightMode {
    /// The paper's Eq. (method2-1) as printed: c_i = i, f = Σ c_i R / n.
    Paper,
    /// An epoch-weighted mean: c_i = i + 1, f = Σ c_i R / Σ c_i.
    WeightedMean,
}

impl WeightMode {
    /// Inverse of `code`, for bindings that receive integers.
    pub const fn from_code(code: i32) -> Result<Self, Error> {
        match code {
            0 => Ok(WeightMode::Paper),
            1 => Ok(WeightMode::WeightedMean),
            _ => Err(Error::InvalidWeightMode),
        }
    }

    /// The stable integer of this mode (C ABI and snapshots).
    pub const fn code(self) -> i32 {
        self as i32
    }
}

impl Interpolation {
    /// Inverse of `code`, for bindings that receive integers.
    pub const fn from_code(code: i32) -> Result<Self, Error> {
        match code {
            0 => Ok(Interpolation::NaturalSpline),
            1 => Ok(Interpolation::Pchip),
            2 => Ok(Interpolation::Linear),
            _ => Err(Error::InvalidInterpolation),
        }
    }

    /// The stable integer of this mode (C ABI and snapshots).
    pub const fn code(self) -> i32 {
        self as i32
    }
}

/// A box task space of `dim` axes (SPEC §9): per axis i the interval
/// [`low[i]`, `high[i]`], bins `bin_width[i]` wide, the easy point's
/// coordinate `easy[i]` and the scale `scale[i]` > 0; difficulty
/// max_i |x_i − easy_i| / scale_i. Axes from `dim` on are unused and must be 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxSpace {
    /// Axes: 1, 2 or 3.
    pub dim: u32,
    /// The low end of each axis.
    pub low: [f64; MAX_DIM],
    /// The high end of each axis.
    pub high: [f64; MAX_DIM],
    /// The easy point c: difficulty 0.
    pub easy: [f64; MAX_DIM],
    /// s_i: a unit of difficulty along axis i.
    pub scale: [f64; MAX_DIM],
    /// dτ_bin along each axis.
    pub bin_width: [f64; MAX_DIM],
}

impl BoxSpace {
    /// No box: what [`Config::boxed`] holds for the paper's kinds.
    pub const UNUSED: BoxSpace = BoxSpace {
        dim: 0,
        low: [0.0; MAX_DIM],
        high: [0.0; MAX_DIM],
        easy: [0.0; MAX_DIM],
        scale: [0.0; MAX_DIM],
        bin_width: [0.0; MAX_DIM],
    };

    /// The box of `dim` axes, each [lo, hi] with bins `width` wide, easy point
    /// `easy` on every axis and scale 1.
    pub const fn cube(dim: u32, lo: f64, hi: f64, width: f64, easy: f64) -> BoxSpace {
        let mut b = BoxSpace::UNUSED;
        b.dim = dim;
        let mut i = 0;
        while i < dim as usize && i < MAX_DIM {
            (b.low[i], b.high[i], b.bin_width[i], b.easy[i], b.scale[i]) = (lo, hi, width, easy, 1.0);
            i += 1;
        }
        b
    }

    /// Checks the box's every field; the first failure found is returned.
    pub fn validate(&self) -> Result<(), Error> {
        if !(1..=MAX_DIM as u32).contains(&self.dim) {
            return Err(Error::InvalidDimension);
        }
        let d = self.dim as usize;
        let unused = |v: &[f64; MAX_DIM]| v[d..].iter().all(|x| x.to_bits() == 0);
        if ![&self.low, &self.high, &self.easy, &self.scale, &self.bin_width].into_iter().all(unused) {
            return Err(Error::InvalidDimension);
        }
        let within = |x: f64| (-MAX_COORDINATE..=MAX_COORDINATE).contains(&x);
        let mut bins = 1usize;
        for i in 0..d {
            let (lo, hi, w) = (self.low[i], self.high[i], self.bin_width[i]);
            if !(within(lo) && within(hi) && lo < hi) {
                return Err(Error::InvalidBox);
            }
            check_bin_width(lo, hi, w)?;
            bins = bins.saturating_mul(bins_per_axis(lo, hi, w));
            if !((lo..=hi).contains(&self.easy[i]) && (MIN_BIN_WIDTH..=MAX_COORDINATE).contains(&self.scale[i])) {
                return Err(Error::InvalidEasyPoint);
            }
        }
        if bins > MAX_BINS {
            return Err(Error::TooManyBins);
        }
        Ok(())
    }
}

/// Everything the engine needs to know. For the paper's kinds `tau_min`/`tau_max`
/// bound every axis (symmetric kinds need `tau_min == -tau_max`) and `boxed`
/// is unused; for [`SpaceKind::Box`], `boxed` is the space and `tau_min`,
/// `tau_max`, `bin_width` are unused. An engine keeps the canonical form
/// ([`Config::canonical`]): unused fields 0, and a box that is one of the
/// paper's spaces stored as that space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// The task space and its difficulty.
    pub kind: SpaceKind,
    /// How each epoch's tasks are drawn.
    pub strategy: Strategy,
    /// How epochs weigh a bin's records in f.
    pub weight_mode: WeightMode,
    /// τmin: the low end of every axis of the box.
    pub tau_min: f64,
    /// τmax: the high end of every axis of the box.
    pub tau_max: f64,
    /// dτ_bin.
    pub bin_width: f64,
    /// The box, for [`SpaceKind::Box`].
    pub boxed: BoxSpace,
    /// How bins without records are filled between those with (SPEC §5, §9).
    pub interpolation: Interpolation,
    /// δ: the share of T_easy draws made uniformly.
    pub delta: f64,
    /// N: tasks drawn per epoch (N_batch = N_sample).
    pub tasks_per_epoch: u32,
    /// N_epoch: the length of the schedule.
    pub n_epoch: u32,
    /// n_interval: how many times Approach I expands the regions.
    pub n_interval: u32,
    /// The generator's seed, expanded by SplitMix64 (SPEC §6).
    pub seed: u64,
}

impl Config {
    /// The paper's velocity setting: v ∈ [0, 3], RMRL-GTS, N 40, N_epoch 200.
    pub const fn paper_velocity() -> Self {
        Config {
            kind: SpaceKind::OneSided1D,
            strategy: Strategy::RmrlGts,
            weight_mode: WeightMode::Paper,
            tau_min: 0.0,
            tau_max: 3.0,
            bin_width: 0.1,
            boxed: BoxSpace::UNUSED,
            interpolation: Interpolation::NaturalSpline,
            delta: 0.1,
            tasks_per_epoch: 40,
            n_epoch: 200,
            n_interval: 10,
            seed: 0,
        }
    }

    /// The paper's 2D-navigation setting: [−L, L]², N 20, N_epoch 200.
    pub const fn paper_navigation(half_width: f64) -> Self {
        Config { kind: SpaceKind::Symmetric2D, tau_min: -half_width, tau_max: half_width, tasks_per_epoch: 20, ..Config::paper_velocity() }
    }

    /// A box space (SPEC §9) with the paper's velocity setting's other fields.
    pub const fn box_space(boxed: BoxSpace) -> Self {
        Config { kind: SpaceKind::Box, tau_min: 0.0, tau_max: 0.0, bin_width: 0.0, boxed, ..Config::paper_velocity() }
    }

    /// The space as a box: `boxed` for [`SpaceKind::Box`], else the paper
    /// space's box (one-sided 1D: easy point τmin; symmetric: 0; scale 1).
    pub const fn as_box(&self) -> BoxSpace {
        match self.kind {
            SpaceKind::Box => self.boxed,
            SpaceKind::OneSided1D => BoxSpace::cube(1, self.tau_min, self.tau_max, self.bin_width, self.tau_min),
            SpaceKind::Symmetric1D => BoxSpace::cube(1, self.tau_min, self.tau_max, self.bin_width, 0.0),
            SpaceKind::Symmetric2D => BoxSpace::cube(2, self.tau_min, self.tau_max, self.bin_width, 0.0),
        }
    }

    /// Coordinates per task: 1 to 3.
    pub const fn dim(&self) -> usize {
        match self.kind.paper_dim() {
            Some(d) => d,
            None => self.boxed.dim as usize,
        }
    }

    /// The same engine in canonical form: the unused fields 0 (and −0.0 as 0),
    /// and a box that is one of the paper's spaces (SPEC §9: [0, τmax] with c = 0,
    /// [−τmax, τmax] with c = 0, or [−L, L]² with c = 0 and equal widths, all
    /// scales 1) as that space, so both give the same state and snapshot, bit
    /// for bit. Other fields are kept as they are.
    pub fn canonical(&self) -> Config {
        if self.kind != SpaceKind::Box {
            return Config { boxed: BoxSpace::UNUSED, ..*self };
        }
        let b = &self.boxed;
        let unit = |i: usize| b.easy[i] == 0.0 && b.scale[i] == 1.0;
        let paper = match b.dim {
            1 if unit(0) && b.low[0] == 0.0 => Some(SpaceKind::OneSided1D),
            1 if unit(0) && b.low[0] == -b.high[0] => Some(SpaceKind::Symmetric1D),
            2 if unit(0)
                && unit(1)
                && b.low[0] == -b.high[0]
                && b.low[1] == b.low[0]
                && b.high[1] == b.high[0]
                && b.bin_width[1] == b.bin_width[0] =>
            {
                Some(SpaceKind::Symmetric2D)
            }
            _ => None,
        };
        match paper {
            // 0.0 for a low end of −0.0: the paper's one-sided τmin is +0.
            Some(kind) => {
                Config { kind, tau_min: b.low[0] + 0.0, tau_max: b.high[0], bin_width: b.bin_width[0], boxed: BoxSpace::UNUSED, ..*self }
            }
            None => Config { tau_min: 0.0, tau_max: 0.0, bin_width: 0.0, ..*self },
        }
    }

    /// Checks every field; the first failure found is returned.
    pub fn validate(&self) -> Result<(), Error> {
        if self.kind == SpaceKind::Box {
            self.boxed.validate()?;
        } else {
            self.validate_paper_space()?;
        }
        if !(0.0..=1.0).contains(&self.delta) {
            return Err(Error::InvalidDelta);
        }
        if self.tasks_per_epoch == 0 {
            return Err(Error::InvalidTaskCount);
        }
        if self.tasks_per_epoch as usize > MAX_TASKS {
            return Err(Error::TaskCountOverCapacity);
        }
        if self.n_epoch == 0 {
            return Err(Error::InvalidEpochCount);
        }
        if self.n_interval == 0 {
            return Err(Error::InvalidIntervalCount);
        }
        Ok(())
    }

    fn validate_paper_space(&self) -> Result<(), Error> {
        let (lo, hi) = (self.tau_min, self.tau_max);
        let shaped = match self.kind {
            SpaceKind::OneSided1D => lo >= 0.0,
            _ => lo == -hi,
        };
        let within = |x: f64| (-MAX_COORDINATE..=MAX_COORDINATE).contains(&x);
        if !(within(lo) && within(hi) && lo < hi && shaped) {
            return Err(Error::InvalidBox);
        }
        check_bin_width(lo, hi, self.bin_width)
    }
}

/// A bin width the engine can resolve on [lo, hi], giving at most
/// [`MAX_BINS_PER_AXIS`] bins.
fn check_bin_width(lo: f64, hi: f64, width: f64) -> Result<(), Error> {
    // Bin edges lo + k·w stay distinct to 2⁻⁵²·1e9 ≈ 2e-7 of a bin, so no two
    // spline knots coincide however far the box sits from 0.
    let resolvable = width >= 1e-9 * lo.abs().max(hi.abs());
    if !((MIN_BIN_WIDTH..=MAX_BIN_WIDTH).contains(&width) && resolvable) {
        return Err(Error::InvalidBinWidth);
    }
    if bins_per_axis(lo, hi, width) > MAX_BINS_PER_AXIS {
        return Err(Error::TooManyBins);
    }
    Ok(())
}

/// n = ⌈(hi − lo)/w − ε⌉ bins (SPEC §2 Edges, the ε of [`crate::space`]'s
/// edge rule), so that [0, 3] with w = 0.1 is 30 bins, not 31. Saturates
/// instead of overflowing.
pub(crate) fn bins_per_axis(lo: f64, hi: f64, width: f64) -> usize {
    let ratio = (hi - lo) / width;
    if ratio.is_nan() || ratio >= (MAX_BINS_PER_AXIS + 1) as f64 {
        return usize::MAX;
    }
    let n = libm::ceil(ratio - crate::space::EDGE_EPSILON);
    (n as usize).max(1)
}
