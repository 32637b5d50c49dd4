//! The engine: one value holding the whole curriculum state (SPEC §3, §6).

use crate::pool::{Cover, DrawKey, Part, Shape, Weighting};
use crate::rng::Pcg32;
use crate::schedule::{Region, Regions, Schedule};
use crate::scores::{ScoreTable, normalised};
use crate::space::Space;
use crate::{Config, Error, MAX_BINS, MAX_SCORE, MAX_TASKS, Point, SpaceKind, Strategy};
use heapless::Vec;

/// The curriculum engine. A plain value of fixed size: no heap, no handles.
///
/// Calls go `next_tasks(0)`, `record(0, …)`, `next_tasks(1)`, … A refused
/// call returns its [`Error`] and leaves the engine exactly as it was.
///
/// `BINS` and `TASKS` are its capacities: the bins of the largest box it can
/// hold and the most tasks per epoch. The state grows with them (about 36
/// bytes per bin and 24 per task), so an engine sized to its problem is small:
/// the paper's 1D setting (30 bins, 40 tasks) fits `EngineOf<30, 40>` in under 3 KB.
/// [`Engine`] holds every configuration. A config beyond the capacities is
/// refused with [`Error::TooManyBins`] or [`Error::TaskCountOverCapacity`].
#[derive(Clone, Debug, PartialEq)]
pub struct EngineOf<const BINS: usize, const TASKS: usize> {
    pub(crate) config: Config,
    pub(crate) space: Space,
    pub(crate) rng: Pcg32,
    /// The epoch the next `next_tasks`, or the pending `record`, is for.
    pub(crate) epoch: u32,
    pub(crate) awaiting_record: bool,
    pub(crate) schedule: Option<Schedule>,
    pub(crate) table: ScoreTable<BINS>,
    pub(crate) tasks: Vec<Point, TASKS>,
}

/// The engine that holds every configuration: up to 64 × 64 bins and
/// [`MAX_TASKS`] tasks per epoch (about 150 KB).
pub type Engine = EngineOf<MAX_BINS, MAX_TASKS>;

/// An engine for any 1D configuration (at most 64 bins) with up to
/// [`MAX_TASKS`] tasks per epoch, in under 9 KB.
pub type Engine1D = EngineOf<{ crate::MAX_BINS_PER_AXIS }, MAX_TASKS>;

/// The smallest configuration there is (one bin, one task): the state
/// [`EngineOf::PLACEHOLDER`] holds, valid at every capacity.
const PLACEHOLDER_CONFIG: Config = Config { tau_max: 0.1, tasks_per_epoch: 1, ..Config::paper_velocity() };

impl<const BINS: usize, const TASKS: usize> EngineOf<BINS, TASKS> {
    /// Checked where an engine of these capacities is built: within the
    /// global capacities, whose fit to bin indices (u16) and draw keys pool.rs asserts.
    pub(crate) const CAPACITIES: () = {
        assert!(BINS >= 1 && TASKS >= 1, "an engine holds at least one bin and one task");
        assert!(BINS <= MAX_BINS && TASKS <= MAX_TASKS, "capacities above MAX_BINS or MAX_TASKS");
    };

    /// A fresh engine, ready for `next_tasks(0)`.
    pub fn new(config: Config) -> Result<Self, Error> {
        let mut engine = Self::PLACEHOLDER;
        engine.reset(config)?;
        Ok(engine)
    }

    /// A fresh engine of the smallest configuration (one bin, one task), as a
    /// constant: what engines are made from in place ([`EngineOf::reset`],
    /// [`EngineOf::restore_in_place`]). A binding can copy it into memory of
    /// its own (from a static into caller memory or a fresh allocation) with
    /// no engine-sized value on the stack; the engine holds no resources, so a
    /// bitwise copy is a valid engine.
    pub const PLACEHOLDER: Self = EngineOf {
        config: PLACEHOLDER_CONFIG,
        space: Space {
            kind: SpaceKind::OneSided1D,
            dim: 1,
            lo: [0.0, 0.0, 0.0],
            hi: [0.1, 0.0, 0.0],
            width: [0.1, 0.0, 0.0],
            easy: [0.0; 3],
            scale: [1.0, 0.0, 0.0],
            bins: [1; 3],
        },
        rng: Pcg32::from_seed_u64(0),
        epoch: 0,
        awaiting_record: false,
        schedule: None,
        table: ScoreTable::fresh_uniform(1),
        tasks: Vec::new(),
    };

    /// Whether `config` fits these capacities (after [`Config::validate`]).
    pub fn check_capacity(config: &Config) -> Result<(), Error> {
        config.validate()?;
        if Space::new(config).bin_count() > BINS {
            return Err(Error::TooManyBins);
        }
        if config.tasks_per_epoch as usize > TASKS {
            return Err(Error::TaskCountOverCapacity);
        }
        Ok(())
    }

    /// Makes this engine a fresh one of `config`, in place: no engine-sized
    /// temporary, so it fits a small stack. A refused config changes nothing.
    /// The engine keeps the config's canonical form ([`Config::canonical`]).
    pub fn reset(&mut self, config: Config) -> Result<(), Error> {
        let () = Self::CAPACITIES;
        Self::check_capacity(&config)?;
        let config = config.canonical();
        let space = Space::new(&config);
        self.config = config;
        self.space = space;
        self.rng = Pcg32::from_seed_u64(config.seed);
        self.epoch = 0;
        self.awaiting_record = false;
        self.schedule = None;
        self.table.reset(&space, config.weight_mode, config.interpolation);
        self.tasks.clear();
        Ok(())
    }

    /// The configuration the engine was built with.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The binned task box.
    pub fn space(&self) -> &Space {
        &self.space
    }

    /// The epoch the next call is for.
    pub fn epoch(&self) -> u32 {
        self.epoch
    }

    /// True between `next_tasks(e)` and `record(e, …)`.
    pub fn awaiting_record(&self) -> bool {
        self.awaiting_record
    }

    /// The tasks drawn by the last `next_tasks` (empty before the first).
    pub fn tasks(&self) -> &[Point] {
        &self.tasks
    }

    /// Draws epoch `epoch`'s tasks. At the start of an expansion epoch
    /// Approach I's regions expand first.
    pub fn next_tasks(&mut self, epoch: u32) -> Result<&[Point], Error> {
        if self.awaiting_record {
            return Err(Error::OutOfOrder);
        }
        if epoch != self.epoch {
            return Err(Error::WrongEpoch);
        }
        if epoch == u32::MAX {
            return Err(Error::EpochsExhausted);
        }
        if let Some(schedule) = self.schedule.as_mut()
            && schedule.expands_at(&self.config, epoch)
        {
            schedule.expansions += 1;
        }
        self.draw(epoch);
        self.awaiting_record = true;
        Ok(&self.tasks)
    }

    /// Records the scores (mean post-adaptation returns) of epoch `epoch`'s tasks.
    /// The tasks need not be exactly those drawn, but must lie in the box.
    pub fn record(&mut self, epoch: u32, tasks: &[Point], scores: &[f64]) -> Result<(), Error> {
        if !self.awaiting_record {
            return Err(Error::OutOfOrder);
        }
        if epoch != self.epoch {
            return Err(Error::WrongEpoch);
        }
        if tasks.len() != scores.len() {
            return Err(Error::LengthMismatch);
        }
        if tasks.is_empty() {
            return Err(Error::EmptyRecord);
        }
        if tasks.len() > TASKS {
            return Err(Error::LengthOverCapacity);
        }
        if !scores.iter().all(|s| s.is_finite()) {
            return Err(Error::NonFiniteScore);
        }
        if scores.iter().any(|s| s.abs() > MAX_SCORE) {
            return Err(Error::ScoreOutOfRange);
        }
        if !tasks.iter().all(|&t| self.space.contains(t)) {
            return Err(Error::TaskOutsideBox);
        }
        // Checked before anything is written: each task adds one to its bin's
        // count, so a bin may take as many as it has room for, counted per bin.
        let mut bins = [0u16; TASKS];
        for (i, &task) in tasks.iter().enumerate() {
            bins[i] = self.space.bin_of(task) as u16;
            let into_this_bin = bins[..=i].iter().filter(|&&b| b == bins[i]).count() as u32;
            if self.table.counts[bins[i] as usize] > u32::MAX - into_this_bin {
                return Err(Error::CountOverflow);
            }
        }
        let mode = self.config.weight_mode;
        for (&bin, &score) in bins.iter().zip(scores) {
            self.table.add(mode, bin as usize, epoch, score);
        }
        self.table.rebuild(&self.space, mode, self.config.interpolation);
        if epoch == 0 && self.config.strategy.restricts_regions() {
            self.schedule = Some(Schedule::from_epoch_zero(&self.space, tasks, scores));
        }
        // next_tasks refuses the last u32 and restore a state awaiting its record, so
        // this cannot wrap.
        self.epoch += 1;
        self.awaiting_record = false;
        Ok(())
    }

    /// Approach I's regions in force, once epoch 0 is recorded.
    pub fn regions(&self) -> Result<Regions, Error> {
        self.schedule.map(|s| s.regions(&self.space, &self.config)).ok_or(Error::NoRegions)
    }

    /// τ_mean of Approach I, once epoch 0 is recorded.
    pub fn tau_mean(&self) -> Result<f64, Error> {
        self.schedule.map(|s| s.tau_mean()).ok_or(Error::NoRegions)
    }

    /// The region a task lies in now, by its difficulty. Until the schedule
    /// exists, and always for strategies without Approach I, the whole box is T_easy.
    pub fn region_of(&self, task: Point) -> Region {
        self.region_bounds().classify(self.space.difficulty(task))
    }

    /// The regions in force; without Approach I, m1 = m2 = ∞ so everything is T_easy.
    fn region_bounds(&self) -> Regions {
        let active = self.config.strategy.restricts_regions().then(|| self.regions().ok()).flatten();
        active.unwrap_or(Regions { m1: f64::INFINITY, m2: f64::INFINITY, expansions: 0, d_max: f64::INFINITY })
    }

    /// Per-bin f (epoch-weighted score, spline-filled), bin order `iy·nx + ix`.
    pub fn f(&self) -> &[f64] {
        &self.table.f[..self.space.bin_count()]
    }

    /// Per-bin f̄, the min-max normalised f, into `out` (computed from f:
    /// the engine keeps no f̄). Returns the number of bins written.
    pub fn f_bar(&self, out: &mut [f64]) -> Result<usize, Error> {
        let n = self.space.bin_count();
        normalised(&self.table.f[..n], out.get_mut(..n).ok_or(Error::BufferTooSmall)?);
        Ok(n)
    }

    /// The distribution over bins of a prioritised draw from `region` (`None`:
    /// the whole box): p(b)·|b ∩ R|/|b|, renormalised (SPEC §2 Draws). When
    /// the region holds no p-mass the draw is uniform over its measure, and so
    /// is this answer; a region of zero measure gets 0 everywhere. Returns the
    /// number of bins written.
    pub fn probabilities(&self, region: Option<Region>, out: &mut [f64]) -> Result<usize, Error> {
        let n = self.space.bin_count();
        let out = out.get_mut(..n).ok_or(Error::BufferTooSmall)?;
        let part = region.map_or(Part::Whole, Part::Region);
        let mut cover = Cover::EMPTY;
        cover.lay(&self.space, Shape::of(&self.space, self.region_bounds(), part), &self.table.p);
        let (weighting, total) = cover.masses.resolve(Weighting::Priority);
        out.fill(0.0);
        if total > 0.0 {
            cover.sweep(|b, x, cell| {
                out[b] = Cover::weight(weighting, &self.table.p, b, x, cell) / total;
                true
            });
        }
        Ok(n)
    }

    /// The engine's tasks for `epoch` into `self.tasks`.
    fn draw(&mut self, epoch: u32) {
        let n = self.config.tasks_per_epoch as usize;
        self.tasks.clear();
        if epoch == 0 && self.config.strategy.starts_with_grid() {
            for j in 0..n {
                let pushed = self.tasks.push(self.space.grid_point(j, n));
                debug_assert!(pushed.is_ok(), "check_capacity keeps N within TASKS");
            }
            return;
        }
        let regions = self.region_bounds();
        let parts = self.parts();
        let mut all_covers = [Cover::EMPTY; MAX_PARTS];
        for (cover, &part) in all_covers.iter_mut().zip(parts) {
            cover.lay(&self.space, Shape::of(&self.space, regions, part), &self.table.p);
        }
        let covers = &all_covers[..parts.len()];
        let mut pools = [Pool { part: 0, weighting: Weighting::Area }; TASKS];
        let pools = &mut pools[..n];
        self.assign_pools(covers, pools);
        let mut keys: Vec<DrawKey, TASKS> = Vec::new();
        for (slot, pool) in pools.iter().enumerate() {
            let pushed = keys.push(DrawKey::new(pool.index(), self.rng.next_bits53(), slot));
            debug_assert!(pushed.is_ok(), "one key per slot, n ≤ TASKS");
        }
        let mut bins = [0u16; TASKS];
        if self.space.dim() == 1 {
            // At most 64 bins: each draw counts its own, in any order.
            for index in 0..MAX_POOLS {
                let Some(pool) = pools.iter().find(|p| p.index() == index) else { continue };
                let cover = &covers[pool.part as usize];
                let of_pool = keys.iter().filter(|k| k.pool() == index);
                cover.choose_bins_1d(cover.masses.resolve(pool.weighting), &self.table.p, of_pool, &mut bins);
            }
        } else {
            // One sort of keys groups each pool's draws in increasing order, so a single
            // sweep per pool over its (up to 4096) bins places all of them.
            keys.sort_unstable();
            for run in keys.chunk_by(|a, b| a.pool() == b.pool()) {
                let pool = pools[run[0].slot()];
                let cover = &covers[pool.part as usize];
                cover.choose_bins(cover.masses.resolve(pool.weighting), &self.table.p, run, &mut bins);
            }
        }
        for (&bin, pool) in bins[..n].iter().zip(pools.iter()) {
            let task = covers[pool.part as usize].point_in(&self.space, bin as usize, &mut self.rng);
            let pushed = self.tasks.push(task);
            debug_assert!(pushed.is_ok(), "n ≤ TASKS");
        }
    }

    /// The parts of the box this epoch's draws can come from (SPEC §3's table):
    /// T_easy and T_middle, whose two sides of c are two parts in symmetric 1D
    /// and 1D boxes; or the whole box.
    fn parts(&self) -> &'static [Part] {
        const REGIONS: [Part; 2] = [Part::Region(Region::Easy), Part::Region(Region::Middle)];
        const SIDES: [Part; 3] = [Part::Region(Region::Easy), Part::MiddleSide { positive: true }, Part::MiddleSide { positive: false }];
        let sided = match self.space.kind {
            SpaceKind::Symmetric1D => true,
            SpaceKind::Box => self.space.dim == 1,
            SpaceKind::OneSided1D | SpaceKind::Symmetric2D => false,
        };
        match (self.config.strategy.restricts_regions(), sided) {
            (false, _) => &[Part::Whole],
            (true, true) => &SIDES,
            (true, false) => &REGIONS,
        }
    }

    /// Which part and weighting each of the epoch's draws uses (SPEC §3's
    /// quotas); `covers` are the parts of [`EngineOf::parts`].
    fn assign_pools(&mut self, covers: &[Cover], pools: &mut [Pool]) {
        let n = pools.len();
        let delta = self.config.delta;
        let has = |part: usize| covers.get(part).is_some_and(|c| c.masses.area > 0.0);
        match self.config.strategy {
            Strategy::Uniform => pools.fill(Pool { part: 0, weighting: Weighting::Area }),
            Strategy::Approach2 => {
                for pool in pools.iter_mut() {
                    let weighting = if self.rng.next_unit() < delta { Weighting::Area } else { Weighting::Priority };
                    *pool = Pool { part: 0, weighting };
                }
            }
            Strategy::Approach1 | Strategy::RmrlGts => {
                let approach2 = self.config.strategy == Strategy::RmrlGts;
                let (sides, (positive, negative)) = (covers.len() == 3, (has(1), has(2)));
                // Both regions of zero measure: only a box whose area underflows.
                let easy_quota = match (has(0), positive || negative) {
                    (true, true) => n / 2,
                    (false, true) => 0,
                    (_, false) => n,
                };
                for pool in &mut pools[..easy_quota] {
                    let mixed = approach2 && self.rng.next_unit() >= delta;
                    *pool = Pool { part: 0, weighting: if mixed { Weighting::Priority } else { Weighting::Area } };
                }
                let weighting = if approach2 { Weighting::Priority } else { Weighting::Area };
                let middle = &mut pools[easy_quota..];
                // Symmetric 1D and 1D boxes: T_middle's draws split equally between the sides
                // of c, an odd one out to a side chosen by a fair coin, an empty side's share
                // to the other.
                let q = middle.len();
                let on_positive = match (sides, positive, negative) {
                    (false, _, _) | (true, true, false) => q,
                    (true, false, _) => 0,
                    (true, true, true) => q / 2 + usize::from(q % 2 == 1 && self.rng.next_unit() < 0.5),
                };
                for (i, pool) in middle.iter_mut().enumerate() {
                    *pool = Pool { part: if i < on_positive { 1 } else { 2 }, weighting };
                }
            }
        }
    }
}

/// One draw's pool: a part of the box (an index into the epoch's parts) and its weighting.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Pool {
    part: u8,
    weighting: Weighting,
}

impl Pool {
    /// A small integer naming the pool, below `MAX_POOLS`: the high bits of its draw keys.
    fn index(self) -> u64 {
        u64::from(self.part) << 1 | u64::from(self.weighting == Weighting::Priority)
    }
}

/// Parts of the box one epoch draws from, and pools (a part and a weighting).
const MAX_PARTS: usize = 3;
const MAX_POOLS: u64 = 2 * MAX_PARTS as u64;
const _: () = assert!(MAX_POOLS <= 1 << DrawKey::POOL_BITS, "pool indices fit the key's pool field");
