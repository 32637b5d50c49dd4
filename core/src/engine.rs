//! The engine: one value holding the whole curriculum state (SPEC §3, §6).

use crate::rng::Pcg32;
use crate::schedule::{Region, Regions, Schedule};
use crate::scores::ScoreTable;
use crate::space::Space;
use crate::{Config, Error, MAX_BINS, MAX_TASKS, Point, Strategy};
use heapless::Vec;

/// How a draw weighs the bins of its pool.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Weighting {
    /// By bin length/area: uniform over the pool.
    Area,
    /// By p(τ) restricted to the pool (area when the pool's p-mass is 0).
    Priority,
}

/// The bins one draw may come from: a region (or the whole box), optionally
/// one side of 0 (symmetric 1D T_middle), and how they are weighed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Pool {
    region: Option<Region>,
    positive_side: Option<bool>,
    weighting: Weighting,
}

impl Pool {
    const WHOLE_BOX: Pool = Pool { region: None, positive_side: None, weighting: Weighting::Area };

    const fn of(region: Region, weighting: Weighting) -> Pool {
        Pool { region: Some(region), positive_side: None, weighting }
    }
}

/// The curriculum engine. A plain value of fixed size: no heap, no handles.
///
/// Calls go `next_tasks(0)`, `record(0, …)`, `next_tasks(1)`, … A refused
/// call returns its [`Error`] and leaves the engine exactly as it was.
#[derive(Clone, Debug, PartialEq)]
pub struct Engine {
    pub(crate) config: Config,
    pub(crate) space: Space,
    pub(crate) rng: Pcg32,
    /// The epoch the next `next_tasks`, or the pending `record`, is for.
    pub(crate) epoch: u32,
    pub(crate) awaiting_record: bool,
    pub(crate) schedule: Option<Schedule>,
    pub(crate) table: ScoreTable,
    pub(crate) tasks: Vec<Point, MAX_TASKS>,
}

/// The stream of the engine's PCG32, fixed so that a seed alone names a run.
pub(crate) const RNG_STREAM: u64 = 0x524d_524c_4754_53; // "RMRLGTS"

impl Engine {
    /// A fresh engine, ready for `next_tasks(0)`.
    pub fn new(config: Config) -> Result<Self, Error> {
        config.validate()?;
        let space = Space::new(&config);
        Ok(Engine {
            config,
            space,
            rng: Pcg32::new(config.seed, RNG_STREAM),
            epoch: 0,
            awaiting_record: false,
            schedule: None,
            table: ScoreTable::new(&space, config.weight_mode),
            tasks: Vec::new(),
        })
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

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
        if let Some(schedule) = self.schedule.as_mut() {
            if schedule.expands_at(&self.config, epoch) {
                schedule.expansions += 1;
            }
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
        if tasks.len() > MAX_TASKS {
            return Err(Error::LengthOverCapacity);
        }
        if !scores.iter().all(|s| s.is_finite()) {
            return Err(Error::NonFiniteScore);
        }
        if !tasks.iter().all(|&t| self.space.contains(t)) {
            return Err(Error::TaskOutsideBox);
        }
        let mode = self.config.weight_mode;
        for (&task, &score) in tasks.iter().zip(scores) {
            self.table.add(mode, self.space.bin_of(task), epoch, score);
        }
        self.table.rebuild(&self.space, mode);
        if epoch == 0 && self.config.strategy.restricts_regions() {
            self.schedule = Some(Schedule::from_epoch_zero(&self.space, tasks, scores));
        }
        self.epoch = self.epoch.saturating_add(1);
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

    /// The region a bin belongs to now. Until the schedule exists, and always
    /// for strategies without Approach I, the whole box is T_easy.
    pub fn region_of_bin(&self, b: usize) -> Region {
        classify(self.active_regions(), self.space.bin_difficulty(b))
    }

    fn active_regions(&self) -> Option<Regions> {
        self.config.strategy.restricts_regions().then(|| self.regions().ok()).flatten()
    }

    /// Per-bin f (epoch-weighted score, spline-filled), bin order `iy·nx + ix`.
    pub fn f(&self) -> &[f64] {
        &self.table.f[..self.space.bin_count()]
    }

    /// Per-bin f̄, the min-max normalised f.
    pub fn f_bar(&self) -> &[f64] {
        &self.table.f_bar[..self.space.bin_count()]
    }

    /// p restricted to `region` and renormalised there (`None`: the whole box),
    /// exactly the distribution a prioritised draw from that region uses.
    /// Bins outside the region get 0. Returns the number of bins written.
    pub fn probabilities(&self, region: Option<Region>, out: &mut [f64]) -> Result<usize, Error> {
        let n = self.space.bin_count();
        let out = out.get_mut(..n).ok_or(Error::BufferTooSmall)?;
        let classes = self.classes();
        let pool = Pool { region, positive_side: None, weighting: Weighting::Priority };
        let (weighting, total) = self.weighting_and_mass(pool, &classes);
        for (b, o) in out.iter_mut().enumerate() {
            let w = self.weight(pool, weighting, &classes, b);
            *o = if total > 0.0 { w / total } else { 0.0 };
        }
        Ok(n)
    }

    /// The engine's tasks for `epoch` into `self.tasks`.
    fn draw(&mut self, epoch: u32) {
        let n = self.config.tasks_per_epoch as usize;
        self.tasks.clear();
        if epoch == 0 && self.config.strategy.starts_with_grid() {
            for j in 0..n {
                // Capacity was checked against MAX_TASKS by `Config::validate`.
                let _ = self.tasks.push(self.space.grid_point(j, n));
            }
            return;
        }
        let classes = self.classes();
        let mut pools = [Pool::WHOLE_BOX; MAX_TASKS];
        self.assign_pools(&classes, &mut pools[..n]);
        let mut picks = [(0.0f64, 0u16); MAX_TASKS];
        for (slot, pick) in picks[..n].iter_mut().enumerate() {
            *pick = (self.rng.next_unit(), slot as u16);
        }
        let mut bins = [0u16; MAX_TASKS];
        let mut done = [false; MAX_TASKS];
        for first in 0..n {
            if done[first] {
                continue;
            }
            let pool = pools[first];
            let mut members = [(0.0f64, 0u16); MAX_TASKS];
            let mut count = 0;
            for slot in first..n {
                if pools[slot] == pool {
                    members[count] = picks[slot];
                    done[slot] = true;
                    count += 1;
                }
            }
            self.choose_bins(pool, &classes, &mut members[..count], &mut bins);
        }
        for &bin in &bins[..n] {
            let (ux, uy) = (self.rng.next_unit(), if self.space.dim() == 2 { self.rng.next_unit() } else { 0.0 });
            let _ = self.tasks.push(self.space.point_in(bin as usize, ux, uy));
        }
    }

    /// Which pool each of the epoch's draws comes from (SPEC §3's table).
    fn assign_pools(&mut self, classes: &Classes, pools: &mut [Pool]) {
        let n = pools.len();
        let delta = self.config.delta;
        let easy_quota = n / 2;
        match self.config.strategy {
            Strategy::Uniform => pools.fill(Pool::WHOLE_BOX),
            Strategy::Approach2 => {
                for pool in pools.iter_mut() {
                    let weighting = if self.rng.next_unit() < delta { Weighting::Area } else { Weighting::Priority };
                    *pool = Pool { weighting, ..Pool::WHOLE_BOX };
                }
            }
            Strategy::Approach1 | Strategy::RmrlGts => {
                let approach2 = self.config.strategy == Strategy::RmrlGts;
                let (has_easy, has_middle) = (classes.has(Region::Easy), classes.has(Region::Middle));
                let easy_quota = match (has_easy, has_middle) {
                    (true, true) => easy_quota,
                    (true, false) => n,
                    (false, true) => 0,
                    (false, false) => {
                        // A box too small for its regions to hold a bin centre.
                        pools.fill(Pool::WHOLE_BOX);
                        return;
                    }
                };
                for pool in &mut pools[..easy_quota] {
                    let mixed = approach2 && self.rng.next_unit() >= delta;
                    *pool = Pool::of(Region::Easy, if mixed { Weighting::Priority } else { Weighting::Area });
                }
                let middle = Pool::of(Region::Middle, if approach2 { Weighting::Priority } else { Weighting::Area });
                let rest = &mut pools[easy_quota..];
                rest.fill(middle);
                if self.space.kind == crate::SpaceKind::Symmetric1D {
                    self.split_sides(classes, middle, rest);
                }
            }
        }
    }

    /// Splits symmetric 1D T_middle draws equally between the two sides of 0;
    /// an odd one out goes to a side chosen by a fair coin, an empty side's share to the other.
    fn split_sides(&mut self, classes: &Classes, middle: Pool, pools: &mut [Pool]) {
        let (pos, neg) = (classes.has_side(Region::Middle, true), classes.has_side(Region::Middle, false));
        let q = pools.len();
        let positive = match (pos, neg) {
            (true, true) => q / 2 + if q % 2 == 1 && self.rng.next_unit() < 0.5 { 1 } else { 0 },
            (true, false) => q,
            _ => 0,
        };
        for (i, pool) in pools.iter_mut().enumerate() {
            *pool = Pool { positive_side: Some(i < positive), ..middle };
        }
    }

    /// Assigns a bin to each member draw: members are (unit draw, slot), and
    /// a single sorted sweep over the cumulative weights places them all.
    fn choose_bins(&self, pool: Pool, classes: &Classes, members: &mut [(f64, u16)], bins: &mut [u16; MAX_TASKS]) {
        members.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let (weighting, total) = self.weighting_and_mass(pool, classes);
        let mut cumulative = 0.0;
        let mut next = 0;
        let mut last = 0;
        for b in 0..self.space.bin_count() {
            let w = self.weight(pool, weighting, classes, b);
            if w <= 0.0 {
                continue;
            }
            cumulative += w;
            last = b as u16;
            while next < members.len() && members[next].0 * total < cumulative {
                bins[members[next].1 as usize] = last;
                next += 1;
            }
        }
        // Rounding can leave a draw at the very top of the range: it belongs to the last bin.
        for &(_, slot) in &members[next..] {
            bins[slot as usize] = last;
        }
    }

    /// The weighting a pool's draws really use, and the pool's total weight
    /// under it: priority falls back to area when the pool holds no p-mass (SPEC §5).
    fn weighting_and_mass(&self, pool: Pool, classes: &Classes) -> (Weighting, f64) {
        if pool.weighting == Weighting::Priority {
            let mass = self.pool_mass(pool, Weighting::Priority, classes);
            if mass > 0.0 {
                return (Weighting::Priority, mass);
            }
        }
        (Weighting::Area, self.pool_mass(pool, Weighting::Area, classes))
    }

    fn pool_mass(&self, pool: Pool, weighting: Weighting, classes: &Classes) -> f64 {
        (0..self.space.bin_count()).map(|b| self.weight(pool, weighting, classes, b)).sum()
    }

    fn weight(&self, pool: Pool, weighting: Weighting, classes: &Classes, b: usize) -> f64 {
        let inside = pool.region.is_none_or(|r| classes.region[b] == r)
            && pool.positive_side.is_none_or(|s| self.space.is_positive_side(b) == s);
        match (inside, weighting) {
            (false, _) => 0.0,
            (true, Weighting::Area) => self.space.area(b),
            (true, Weighting::Priority) => self.table.p[b],
        }
    }

    fn classes(&self) -> Classes {
        let regions = self.active_regions();
        let mut classes = Classes { region: [Region::Easy; MAX_BINS], space: self.space };
        for b in 0..self.space.bin_count() {
            classes.region[b] = classify(regions, self.space.bin_difficulty(b));
        }
        classes
    }
}

fn classify(regions: Option<Regions>, difficulty: f64) -> Region {
    regions.map_or(Region::Easy, |r| r.classify(difficulty))
}

/// Each bin's region, computed once per call that needs it.
struct Classes {
    region: [Region; MAX_BINS],
    space: Space,
}

impl Classes {
    fn has(&self, r: Region) -> bool {
        self.region[..self.space.bin_count()].contains(&r)
    }

    fn has_side(&self, r: Region, positive: bool) -> bool {
        (0..self.space.bin_count()).any(|b| self.region[b] == r && self.space.is_positive_side(b) == positive)
    }
}
