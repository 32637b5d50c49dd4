//! One full engine epoch: record 40 scores, rebuild f and p, draw 40 tasks.
//! Paper 1D setting (30 bins), in the engine that holds every config and in
//! one sized to it (`EngineOf<30, 40>`), and a 2D 60 × 60 grid. Before timing, a counting
//! allocator proves the epoch allocates nothing.
//!
//! Run: cargo bench -p rmrl-gts-core --bench epoch

use criterion::{Criterion, criterion_group, criterion_main};
use rmrl_gts_core::{Config, EngineOf, Point, Strategy};
use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// An engine mid-curriculum (long N_epoch keeps T_middle in play) and a
/// scratch copy of its current tasks.
struct Bench<const B: usize, const T: usize> {
    engine: Box<EngineOf<B, T>>,
    tasks: [Point; 40],
    scores: [f64; 40],
}

impl<const B: usize, const T: usize> Bench<B, T> {
    fn new(config: Config) -> Self {
        let mut b = Bench { engine: Box::new(EngineOf::new(config).unwrap()), tasks: [[0.0; 3]; 40], scores: [0.0; 40] };
        b.draw();
        for _ in 0..10 {
            b.epoch();
        }
        b
    }

    fn draw(&mut self) {
        let e = self.engine.epoch();
        self.tasks.copy_from_slice(self.engine.next_tasks(e).unwrap());
    }

    /// Record the pending epoch, then draw the next one.
    fn epoch(&mut self) {
        let e = self.engine.epoch();
        for (s, t) in self.scores.iter_mut().zip(&self.tasks) {
            *s = -10.0 * (t[0].abs() + t[1].abs()) - 1.0;
        }
        self.engine.record(e, &self.tasks, &self.scores).unwrap();
        self.draw();
    }
}

fn one_d() -> Config {
    Config { n_epoch: 1_000_000, ..Config::paper_velocity() }
}

fn two_d() -> Config {
    Config { n_epoch: 1_000_000, tasks_per_epoch: 40, strategy: Strategy::RmrlGts, ..Config::paper_navigation(3.0) }
}

/// Checks that `config`'s epochs allocate nothing, then times them.
fn time<const B: usize, const T: usize>(c: &mut Criterion, name: &str, config: Config) {
    let mut bench = Bench::<B, T>::new(config);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..1000 {
        bench.epoch();
    }
    let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    println!("{name}: {allocations} allocations in 1000 epochs");
    assert_eq!(allocations, 0, "{name} allocated");
    c.bench_function(name, |b| b.iter(|| black_box(&mut bench).epoch()));
}

fn epoch(c: &mut Criterion) {
    const ALL_BINS: usize = rmrl_gts_core::MAX_BINS;
    const ALL_TASKS: usize = rmrl_gts_core::MAX_TASKS;
    time::<ALL_BINS, ALL_TASKS>(c, "epoch_1d_30_bins", one_d());
    time::<30, 40>(c, "epoch_1d_30_bins_sized", one_d());
    time::<ALL_BINS, ALL_TASKS>(c, "epoch_2d_60x60_bins", two_d());
}

criterion_group!(benches, epoch);
criterion_main!(benches);
