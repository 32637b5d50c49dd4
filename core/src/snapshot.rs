//! Saving the engine to bytes and restoring it (SPEC §6).
//!
//! Little-endian, versioned, closed by an FNV-1a checksum. Only true state is
//! stored; f, f̄ and p are rebuilt from the accumulators on restore.

use crate::config::BoxSpace;
use crate::engine::EngineOf;
use crate::rng::Pcg32;
use crate::schedule::Schedule;
use crate::space::Space;
use crate::spline::Interpolation;
use crate::{Config, Error, MAX_BINS, MAX_DIM, MAX_SCORE, MAX_TASKS, SpaceKind, Strategy, WeightMode};

const MAGIC: [u8; 8] = *b"RMRLGTS\0";
/// The newest snapshot format version this build writes and reads.
///
/// Version 3 adds the box space and the interpolation (SPEC §9) and three
/// coordinates per task. An engine of one of the paper's spaces with the
/// natural spline still writes version 2, byte for byte as before, so its
/// snapshots stay readable by older builds; every other engine writes version 3.
/// Version 2 is engine v2 (SplitMix64 seeding, regions as intervals of
/// difficulty), read as a natural-spline engine. A version-1 engine would go
/// on with other draws than it began with, so its snapshots are refused with
/// [`Error::SnapshotVersion`].
pub const SNAPSHOT_VERSION: u32 = 3;

/// The oldest format version this build reads.
pub const OLDEST_SNAPSHOT_VERSION: u32 = 2;

const HEADER_LEN_V2: usize = 8 + 4 + 4 + 4 * 8 + 3 * 4 + 8 + 2 * 8 + 4 + 1 + 1 + 8 + 4 + 4;
/// Version 3's box: its dimension, then low, high, easy, scale and bin width per axis.
const BOX_LEN: usize = 4 + 5 * MAX_DIM * 8;
const BIN_LEN: usize = 8 + 8 + 4;
const CHECKSUM_LEN: usize = 8;

const fn header_len(version: u32) -> usize {
    if version == 2 { HEADER_LEN_V2 } else { HEADER_LEN_V2 + BOX_LEN }
}

/// Coordinates stored per task: 2 in version 2, 3 from version 3.
const fn task_coordinates(version: u32) -> usize {
    if version == 2 { 2 } else { MAX_DIM }
}

/// The largest snapshot any engine writes.
pub const MAX_SNAPSHOT_LEN: usize = snapshot_len(SNAPSHOT_VERSION, MAX_TASKS, MAX_BINS);
/// The largest snapshot an engine of the paper's spaces with the natural spline writes (version 2).
pub const MAX_PAPER_SNAPSHOT_LEN: usize = snapshot_len(2, MAX_TASKS, MAX_BINS);

const fn snapshot_len(version: u32, tasks: usize, bins: usize) -> usize {
    header_len(version) + tasks * task_coordinates(version) * 8 + 4 + bins * BIN_LEN + CHECKSUM_LEN
}

/// The version a config's snapshots are written in: 2 when that format can
/// hold it (a paper space, the natural spline), else 3.
fn version_for(config: &Config) -> u32 {
    if config.kind != SpaceKind::Box && config.interpolation == Interpolation::NaturalSpline { 2 } else { SNAPSHOT_VERSION }
}

/// Every bit of a config, in one order: two configs with the same words are
/// the same config to the bit (−0.0 and 0.0 differ), which `==` on f64 is not.
fn config_words(c: &Config) -> [u64; 10 + 1 + 5 * MAX_DIM] {
    let mut words = [0u64; 10 + 1 + 5 * MAX_DIM];
    let b = &c.boxed;
    let head = [c.kind.code() as u64, c.strategy.code() as u64, c.weight_mode.code() as u64, c.interpolation.code() as u64];
    let fields = head.into_iter().chain([c.tau_min, c.tau_max, c.bin_width, c.delta].map(f64::to_bits));
    let counts = [c.tasks_per_epoch, c.n_epoch, c.n_interval, b.dim].map(u64::from);
    let axes = [b.low, b.high, b.easy, b.scale, b.bin_width].into_iter().flatten().map(f64::to_bits);
    for (w, v) in words.iter_mut().zip(fields.chain(counts).chain([c.seed]).chain(axes)) {
        *w = v;
    }
    words
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

struct Writer<'a> {
    buf: &'a mut [u8],
    at: usize,
}

impl Writer<'_> {
    fn put(&mut self, bytes: &[u8]) {
        self.buf[self.at..self.at + bytes.len()].copy_from_slice(bytes);
        self.at += bytes.len();
    }
    fn u8(&mut self, v: u8) {
        self.put(&[v]);
    }
    fn u32(&mut self, v: u32) {
        self.put(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.put(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
}

struct Reader<'a> {
    buf: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], Error> {
        let bytes = self.buf.get(self.at..self.at + N).ok_or(Error::BadSnapshot)?;
        self.at += N;
        let mut out = [0u8; N];
        out.copy_from_slice(bytes);
        Ok(out)
    }
    fn u8(&mut self) -> Result<u8, Error> {
        Ok(self.take::<1>()?[0])
    }
    fn u32(&mut self) -> Result<u32, Error> {
        Ok(u32::from_le_bytes(self.take()?))
    }
    fn u64(&mut self) -> Result<u64, Error> {
        Ok(u64::from_le_bytes(self.take()?))
    }
    fn f64(&mut self) -> Result<f64, Error> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn flag(&mut self) -> Result<bool, Error> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(Error::BadSnapshot),
        }
    }
}

impl<const BINS: usize, const TASKS: usize> EngineOf<BINS, TASKS> {
    /// The largest snapshot an engine of these capacities writes.
    pub const MAX_SNAPSHOT_LEN: usize = snapshot_len(SNAPSHOT_VERSION, TASKS, BINS);

    /// The length of this engine's snapshot now.
    pub fn snapshot_len(&self) -> usize {
        snapshot_len(version_for(&self.config), self.tasks.len(), self.space.bin_count())
    }

    /// Writes the snapshot into `out`; returns its length.
    pub fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
        let len = self.snapshot_len();
        let buf = out.get_mut(..len).ok_or(Error::BufferTooSmall)?;
        let mut w = Writer { buf, at: 0 };
        let c = &self.config;
        let version = version_for(c);
        w.put(&MAGIC);
        w.u32(version);
        // Version 2's fourth byte was reserved as 0: the natural spline's code.
        for code in [c.kind.code(), c.strategy.code(), c.weight_mode.code(), c.interpolation.code()] {
            w.u8(code as u8);
        }
        for v in [c.tau_min, c.tau_max, c.bin_width, c.delta] {
            w.f64(v);
        }
        for v in [c.tasks_per_epoch, c.n_epoch, c.n_interval] {
            w.u32(v);
        }
        w.u64(c.seed);
        if version >= 3 {
            let b = &c.boxed;
            w.u32(b.dim);
            for axes in [b.low, b.high, b.easy, b.scale, b.bin_width] {
                for v in axes {
                    w.f64(v);
                }
            }
        }
        let (state, increment) = self.rng.words();
        w.u64(state);
        w.u64(increment);
        w.u32(self.epoch);
        w.u8(self.awaiting_record as u8);
        w.u8(self.schedule.is_some() as u8);
        w.f64(self.schedule.map_or(0.0, |s| s.tau_mean));
        w.u32(self.schedule.map_or(0, |s| s.expansions));
        w.u32(self.tasks.len() as u32);
        for t in &self.tasks {
            for &x in &t[..task_coordinates(version)] {
                w.f64(x);
            }
        }
        let bins = self.space.bin_count();
        w.u32(bins as u32);
        let t = &self.table;
        for b in 0..bins {
            w.f64(t.weighted_sums[b]);
            w.f64(t.weight_totals[b]);
            w.u32(t.counts[b]);
        }
        let sum = fnv1a(&w.buf[..w.at]);
        w.u64(sum);
        Ok(len)
    }

    /// Rebuilds an engine from a snapshot written by [`EngineOf::save`] (of
    /// any capacities). Everything is checked before anything is built.
    pub fn restore(bytes: &[u8]) -> Result<Self, Error> {
        let mut engine = Self::PLACEHOLDER;
        engine.restore_in_place(bytes)?;
        Ok(engine)
    }

    /// Replaces this engine's whole state by a snapshot's, in place: the
    /// snapshot is checked whole first, so a refused one changes nothing, and
    /// no engine-sized temporary is made, so it fits a small stack. A valid
    /// snapshot of a configuration beyond this engine's capacities is refused
    /// with [`Error::TooManyBins`] or [`Error::TaskCountOverCapacity`].
    pub fn restore_in_place(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let () = Self::CAPACITIES;
        let checked = Checked::read(bytes)?;
        Self::check_capacity(&checked.config)?;
        // From here on nothing can fail.
        let Checked { config, rng, epoch, awaiting_record, schedule, tasks, task_len, bins } = checked;
        let space = Space::new(&config);
        (self.config, self.space, self.rng, self.epoch) = (config, space, rng, epoch);
        (self.awaiting_record, self.schedule) = (awaiting_record, schedule);
        self.tasks.clear();
        for t in tasks.chunks_exact(task_len) {
            let mut task = [0.0; MAX_DIM];
            for (i, x) in task.iter_mut().enumerate().take(task_len / 8) {
                *x = f64_at(t, 8 * i);
            }
            let pushed = self.tasks.push(task);
            debug_assert!(pushed.is_ok(), "checked: at most N tasks");
        }
        let fill = config.interpolation;
        self.table.load(&space, config.weight_mode, fill, bins.chunks_exact(BIN_LEN).map(|b| (f64_at(b, 0), f64_at(b, 8), u32_at(b, 16))));
        // The envelope (lib.rs) keeps every reachable state finite; the checks above admit no other.
        debug_assert!(self.f().iter().chain(&self.table.p[..space.bin_count()]).all(|x| x.is_finite()));
        Ok(())
    }
}

fn f64_at(bytes: &[u8], at: usize) -> f64 {
    f64::from_bits(u64::from_le_bytes(core::array::from_fn(|i| bytes[at + i])))
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(core::array::from_fn(|i| bytes[at + i]))
}

/// A snapshot read and checked whole: its scalars, and its task and bin
/// records still as bytes (every one of them already checked).
struct Checked<'a> {
    config: Config,
    rng: Pcg32,
    epoch: u32,
    awaiting_record: bool,
    schedule: Option<Schedule>,
    tasks: &'a [u8],
    /// Bytes per task record.
    task_len: usize,
    bins: &'a [u8],
}

impl<'a> Checked<'a> {
    fn read(bytes: &'a [u8]) -> Result<Self, Error> {
        let mut r = Reader { buf: bytes, at: 0 };
        if r.take::<8>()? != MAGIC {
            return Err(Error::BadSnapshot);
        }
        let version = r.u32()?;
        if !(OLDEST_SNAPSHOT_VERSION..=SNAPSHOT_VERSION).contains(&version) {
            return Err(Error::SnapshotVersion);
        }
        let body = bytes.len().checked_sub(CHECKSUM_LEN).ok_or(Error::BadSnapshot)?;
        let mut tail = [0u8; 8];
        tail.copy_from_slice(&bytes[body..]);
        if fnv1a(&bytes[..body]) != u64::from_le_bytes(tail) {
            return Err(Error::BadSnapshot);
        }
        let bad = |_| Error::BadSnapshot;
        let kind = SpaceKind::from_code(i32::from(r.u8()?)).map_err(bad)?;
        let strategy = Strategy::from_code(i32::from(r.u8()?)).map_err(bad)?;
        let weight_mode = WeightMode::from_code(i32::from(r.u8()?)).map_err(bad)?;
        let interpolation = Interpolation::from_code(i32::from(r.u8()?)).map_err(bad)?;
        let mut config = Config {
            kind,
            strategy,
            weight_mode,
            interpolation,
            tau_min: r.f64()?,
            tau_max: r.f64()?,
            bin_width: r.f64()?,
            delta: r.f64()?,
            tasks_per_epoch: r.u32()?,
            n_epoch: r.u32()?,
            n_interval: r.u32()?,
            seed: r.u64()?,
            boxed: BoxSpace::UNUSED,
        };
        if version >= 3 {
            let b = &mut config.boxed;
            b.dim = r.u32()?;
            for axes in [&mut b.low, &mut b.high, &mut b.easy, &mut b.scale, &mut b.bin_width] {
                for v in axes.iter_mut() {
                    *v = r.f64()?;
                }
            }
        }
        config.validate().map_err(bad)?;
        // A snapshot is canonical, so that one that restores saves back to the same
        // bytes: its config in canonical form to the bit (unused fields 0), in the
        // version `save` writes for it (version 2's reserved byte, the interpolation,
        // 0).
        if config_words(&config.canonical()) != config_words(&config) || version_for(&config) != version {
            return Err(Error::BadSnapshot);
        }
        let space = Space::new(&config);
        let (state, increment) = (r.u64()?, r.u64()?);
        let rng = Pcg32::from_words(state, increment).ok_or(Error::BadSnapshot)?;
        let epoch = r.u32()?;
        let awaiting_record = r.flag()?;
        // next_tasks refuses the last epoch, so no engine awaits its record.
        if awaiting_record && epoch == u32::MAX {
            return Err(Error::BadSnapshot);
        }
        let has_schedule = r.flag()?;
        let (tau_mean, expansions) = (r.f64()?, r.u32()?);
        let (d_min, d_max) = space.difficulty_range();
        let schedule_expected = strategy.restricts_regions() && epoch >= 1;
        let schedule_valid = if has_schedule {
            d_min <= tau_mean && tau_mean <= d_max && expansions <= config.n_interval
        } else {
            tau_mean.to_bits() == 0 && expansions == 0
        };
        if has_schedule != schedule_expected || !schedule_valid {
            return Err(Error::BadSnapshot);
        }
        let schedule = has_schedule.then_some(Schedule { tau_mean, expansions });
        let task_count = r.u32()? as usize;
        if task_count > config.tasks_per_epoch as usize {
            return Err(Error::BadSnapshot);
        }
        let tasks_at = r.at;
        let coordinates = task_coordinates(version);
        for _ in 0..task_count {
            let mut task = [0.0; MAX_DIM];
            for x in &mut task[..coordinates] {
                *x = r.f64()?;
            }
            // The coordinates past the space's dimension are 0, as the engine draws them.
            if !space.contains(task) || task[space.dim()..].iter().any(|x| x.to_bits() != 0) {
                return Err(Error::BadSnapshot);
            }
        }
        let tasks = &bytes[tasks_at..r.at];
        if r.u32()? as usize != space.bin_count() {
            return Err(Error::BadSnapshot);
        }
        let bins_at = r.at;
        // Each of the `epoch` records so far added at most MAX_TASKS tasks, to any bins.
        let most_records = u64::from(epoch) * crate::MAX_TASKS as u64;
        let mut records = 0u64;
        for _ in 0..space.bin_count() {
            let (sum, total, count) = (r.f64()?, r.f64()?, r.u32()?);
            records += u64::from(count);
            if !bin_is_reachable(weight_mode, epoch, sum, total, count) || records > most_records {
                return Err(Error::BadSnapshot);
            }
        }
        let bins = &bytes[bins_at..r.at];
        if r.at != body {
            return Err(Error::BadSnapshot);
        }
        Ok(Checked { config, rng, epoch, awaiting_record, schedule, tasks, task_len: coordinates * 8, bins })
    }
}

/// Whether a bin's accumulators are ones that records can produce by the
/// engine's `epoch` (with the bins' counts together at most `epoch` × MAX_TASKS,
/// checked by the caller): no weight or sum without a record; each record's weight
/// c_i at most `epoch` (and at least 1 in the weighted-mean mode); each score
/// within ±`MAX_SCORE`, so |Σ c_i·R| ≤ MAX_SCORE·Σ c_i (to rounding). A crafted
/// snapshot outside this is refused, so restored states stay inside the
/// engine's arithmetic envelope.
fn bin_is_reachable(mode: WeightMode, epoch: u32, sum: f64, total: f64, count: u32) -> bool {
    if count == 0 {
        return sum == 0.0 && total == 0.0;
    }
    let least = if mode == WeightMode::WeightedMean { f64::from(count) } else { 0.0 };
    let most = f64::from(count) * f64::from(epoch);
    sum.is_finite() && (least..=most).contains(&total) && sum.abs() <= MAX_SCORE * total * (1.0 + 1e-9)
}
