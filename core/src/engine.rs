//! The engine: one value holding the whole curriculum state (SPEC §3, §6).

use crate::rng::{Pcg32, UNIT};
use crate::schedule::{Region, Regions, Schedule};
use crate::scores::ScoreTable;
use crate::space::Space;
use crate::{Config, Error, MAX_BINS_PER_AXIS, MAX_TASKS, Point, Strategy};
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

    /// Whether a bin of `region`, on the positive side of 0 or not, is in the pool.
    fn contains(&self, region: Region, positive: bool) -> bool {
        self.region.is_none_or(|r| r == region) && self.positive_side.is_none_or(|s| s == positive)
    }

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
        let (weighting, total) = self.weightings_and_masses(&[pool], &classes)[0];
        for (b, ix, iy) in classes.bins() {
            let w = self.weight(pool, weighting, &classes, b, ix, iy);
            out[b] = if total > 0.0 { w / total } else { 0.0 };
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
        // heapless Vecs: only the n slots in use are written, nothing is zeroed.
        let mut pools: Vec<Pool, MAX_TASKS> = Vec::new();
        let _ = pools.resize(n, Pool::WHOLE_BOX);
        self.assign_pools(&classes, &mut pools);
        // One sort of keys (pool index, unit draw, slot) groups each pool's draws in
        // increasing order, so a single sweep per pool places all of them.
        let mut distinct: Vec<Pool, 8> = Vec::new();
        let mut keys: Vec<u64, MAX_TASKS> = Vec::new();
        let mut index = 0;
        for (slot, &pool) in pools.iter().enumerate() {
            // Equal pools mostly come in runs: look the pool up only when it changes.
            if distinct.get(index) != Some(&pool) {
                index = distinct.iter().position(|&p| p == pool).unwrap_or_else(|| {
                    // At most four distinct pools exist (RmrlGts: easy ×2, middle sides ×2).
                    let _ = distinct.push(pool);
                    distinct.len() - 1
                });
            }
            let _ = keys.push((index as u64) << 61 | self.rng.next_bits53() << 8 | slot as u64);
        }
        keys.sort_unstable();
        let weightings = self.weightings_and_masses(&distinct, &classes);
        let mut bins = [0u16; MAX_TASKS];
        for run in keys.chunk_by(|a, b| a >> 61 == b >> 61) {
            let index = (run[0] >> 61) as usize;
            self.choose_bins(distinct[index], weightings[index], &classes, run, &mut bins);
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

    /// Places a pool's draws, given as sorted keys (see `draw`), by one sweep
    /// over the cumulative weights.
    fn choose_bins(
        &self,
        pool: Pool,
        (weighting, total): (Weighting, f64),
        classes: &Classes,
        keys: &[u64],
        bins: &mut [u16; MAX_TASKS],
    ) {
        let unit = |key: u64| ((key >> 8) & ((1 << 53) - 1)) as f64 * UNIT;
        let slot = |key: u64| (key & 0xff) as usize;
        let mut cumulative = 0.0;
        let mut next = 0;
        let mut last = 0;
        for (b, ix, iy) in classes.bins() {
            let w = self.weight(pool, weighting, classes, b, ix, iy);
            if w <= 0.0 {
                continue;
            }
            cumulative += w;
            last = b as u16;
            while next < keys.len() && unit(keys[next]) * total < cumulative {
                bins[slot(keys[next])] = last;
                next += 1;
            }
            if next == keys.len() {
                return;
            }
        }
        // Rounding can leave a draw at the very top of the range: it belongs to the last bin.
        for &key in &keys[next..] {
            bins[slot(key)] = last;
        }
    }

    /// For each pool, the weighting its draws really use and its total weight
    /// under it, from one sweep over the bins: priority falls back to area
    /// when the pool holds no p-mass (SPEC §5).
    fn weightings_and_masses(&self, pools: &[Pool], classes: &Classes) -> Vec<(Weighting, f64), 8> {
        // Area and p-mass per (region, side) bucket, then each pool sums its buckets.
        let (mut area, mut priority) = ([[0.0; 2]; 3], [[0.0; 2]; 3]);
        for (b, ix, iy) in classes.bins() {
            let (r, s) = (classes.region(ix, iy) as usize, (classes.centres[ix] >= 0.0) as usize);
            area[r][s] += classes.area(ix, iy);
            priority[r][s] += self.table.p[b];
        }
        let bucket_sum = |pool: &Pool, mass: &[[f64; 2]; 3]| -> f64 {
            let mut total = 0.0;
            for region in [Region::Easy, Region::Middle, Region::Difficult] {
                for positive in [false, true] {
                    if pool.contains(region, positive) {
                        total += mass[region as usize][positive as usize];
                    }
                }
            }
            total
        };
        pools
            .iter()
            .map(|pool| match pool.weighting {
                Weighting::Priority if bucket_sum(pool, &priority) > 0.0 => {
                    (Weighting::Priority, bucket_sum(pool, &priority))
                }
                _ => (Weighting::Area, bucket_sum(pool, &area)),
            })
            .collect()
    }

    /// Bin `b` = (ix, iy)'s weight in `pool`.
    fn weight(&self, pool: Pool, weighting: Weighting, classes: &Classes, b: usize, ix: usize, iy: usize) -> f64 {
        match (pool.contains(classes.region(ix, iy), classes.centres[ix] >= 0.0), weighting) {
            (false, _) => 0.0,
            (true, Weighting::Area) => classes.area(ix, iy),
            (true, Weighting::Priority) => self.table.p[b],
        }
    }
    fn classes(&self) -> Classes {
        Classes::new(&self.space, self.active_regions())
    }
}

fn classify(regions: Option<Regions>, difficulty: f64) -> Region {
    regions.map_or(Region::Easy, |r| r.classify(difficulty))
}

/// The regions in force and the per-axis geometry, gathered once per call that
/// needs them so that sweeps over the bins do no division and no allocation-size copy.
struct Classes {
    /// The regions; without Approach I, m1 = m2 = ∞ so every bin is T_easy.
    regions: Regions,
    /// Per axis bin: its centre's difficulty along that axis alone, so that a
    /// bin's difficulty is max(x entry, y entry): max(|x|, |y|) in 2D, and in
    /// 1D the x entry (the single y entry is −∞).
    difficulty_x: [f64; MAX_BINS_PER_AXIS],
    difficulty_y: [f64; MAX_BINS_PER_AXIS],
    /// Per axis bin: extent, so that a bin's area is x entry × y entry (1D: y entry 1).
    extent_x: [f64; MAX_BINS_PER_AXIS],
    extent_y: [f64; MAX_BINS_PER_AXIS],
    centres: [f64; MAX_BINS_PER_AXIS],
    nx: usize,
    ny: usize,
}

impl Classes {
    fn new(space: &Space, regions: Option<Regions>) -> Self {
        let (nx, ny) = space.shape();
        let everything_easy = Regions { m1: f64::INFINITY, m2: f64::INFINITY, expansions: 0, d_max: f64::INFINITY };
        let mut c = Classes {
            regions: regions.unwrap_or(everything_easy),
            difficulty_x: [0.0; MAX_BINS_PER_AXIS],
            difficulty_y: [f64::NEG_INFINITY; MAX_BINS_PER_AXIS],
            extent_x: [0.0; MAX_BINS_PER_AXIS],
            extent_y: [1.0; MAX_BINS_PER_AXIS],
            centres: [0.0; MAX_BINS_PER_AXIS],
            nx,
            ny,
        };
        for k in 0..nx {
            c.centres[k] = space.axis_centre(k);
            c.extent_x[k] = space.axis_extent(k);
            c.difficulty_x[k] = space.difficulty([c.centres[k], 0.0]);
        }
        if ny > 1 {
            c.difficulty_y = c.difficulty_x;
            c.extent_y = c.extent_x;
        }
        c
    }

    /// The region of bin (ix, iy).
    fn region(&self, ix: usize, iy: usize) -> Region {
        self.regions.classify(self.difficulty_x[ix].max(self.difficulty_y[iy]))
    }

    /// The length (1D) or area (2D) of bin (ix, iy).
    fn area(&self, ix: usize, iy: usize) -> f64 {
        self.extent_x[ix] * self.extent_y[iy]
    }

    /// Every bin as (b, ix, iy), row by row.
    fn bins(&self) -> impl Iterator<Item = (usize, usize, usize)> + use<> {
        let (nx, ny) = (self.nx, self.ny);
        (0..ny).flat_map(move |iy| (0..nx).map(move |ix| (iy * nx + ix, ix, iy)))
    }

    fn has(&self, r: Region) -> bool {
        self.bins().any(|(_, ix, iy)| self.region(ix, iy) == r)
    }

    fn has_side(&self, r: Region, positive: bool) -> bool {
        self.bins().any(|(_, ix, iy)| self.region(ix, iy) == r && (self.centres[ix] >= 0.0) == positive)
    }
}
