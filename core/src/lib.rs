//! # rmrl-gts-core
//!
//! The curriculum engine of *Robust Meta-Reinforcement Learning with
//! Curriculum-Based Task Sampling* (RMRL-GTS, Matsumoto, Matsuba, Kujirai):
//! each meta-training epoch it answers "which tasks now?" and takes back "this
//! is how the agent scored on them".
//!
//! `#![no_std]` and allocation-free: the whole state is one fixed-size
//! [`EngineOf`] value whose capacities (bins, tasks per epoch) are its type's,
//! so an engine is sized to its problem: `EngineOf<30, 40>`, the paper's 1D
//! setting, is under 3 KB; [`Engine1D`] holds any 1D config in under 9 KB;
//! [`Engine`] holds every config, up to the constants below, in about 150 KB.
//!
//! ```
//! use rmrl_gts_core::{Config, Engine};
//! let mut engine = Engine::new(Config::paper_velocity()).unwrap();
//! for epoch in 0..3 {
//!     let tasks: heapless::Vec<[f64; 3], 256> = engine.next_tasks(epoch).unwrap().iter().copied().collect();
//!     // Train on the tasks; the score of a task is its mean post-adaptation return.
//!     let scores: heapless::Vec<f64, 256> = tasks.iter().map(|t| -t[0]).collect();
//!     engine.record(epoch, &tasks, &scores).unwrap();
//! }
//! ```
//!
//! Beyond the paper's three spaces, any box of 1 to 3 axes with an easy point
//! and scales ([`BoxSpace`], [`Config::box_space`]), and bins without records
//! filled by the natural spline, pchip or straight lines ([`Interpolation`]).
//!
//! Decisions the paper leaves open are fixed by the project's SPEC.md and
//! documented where they are implemented: bins and difficulty in [`Space`],
//! the draws in [`Engine`], Approach I in [`Schedule`], Approach II in the
//! score table and [`spline`].

#![deny(missing_docs)]
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_debug_implementations)]

mod config;
mod engine;
mod error;
mod names;
mod pool;
mod rng;
mod schedule;
mod scores;
mod snapshot;
mod space;
pub mod spline;

pub use config::{BoxSpace, Config, SpaceKind, Strategy, WeightMode};
pub use engine::{Engine, Engine1D, EngineOf};
pub use error::Error;
pub use names::Named;
pub use rng::Pcg32;
pub use schedule::{Region, Regions, Schedule};
pub use snapshot::{MAX_PAPER_SNAPSHOT_LEN, MAX_SNAPSHOT_LEN, OLDEST_SNAPSHOT_VERSION, SNAPSHOT_VERSION};
pub use space::Space;
pub use spline::Interpolation;

/// A task: its coordinates, one per axis of the space; the unused ones are 0.
pub type Point = [f64; MAX_DIM];

/// Axes a task space can have.
pub const MAX_DIM: usize = 3;
/// Bins per axis any engine can hold.
pub const MAX_BINS_PER_AXIS: usize = 64;
/// Bins in all (a full 2D grid, or a 3D box of at most as many): the largest bin capacity.
pub const MAX_BINS: usize = MAX_BINS_PER_AXIS * MAX_BINS_PER_AXIS;
/// Tasks per epoch any engine can hold: the largest task capacity.
pub const MAX_TASKS: usize = 256;
/// The arithmetic envelope (see [`Engine`]): with scores of magnitude at most
/// `MAX_SCORE`, bin widths in [`MIN_BIN_WIDTH`, `MAX_BIN_WIDTH`] and the box
/// within ±`MAX_COORDINATE`, every sum, f, f̄ and p the engine can reach is
/// finite: |Σ c_i·R| ≤ 2⁶⁴·1e100 ≈ 1.8e119 (at most 2³² records of weight at
/// most 2³² per bin), and the spline's intermediates grow at most as f/h³
/// ≤ 1.8e119·1e180 < 1.8e308 for knot spacings h ≥ the bin width.
pub const MAX_SCORE: f64 = 1e100;
/// The smallest bin width the engine accepts.
pub const MIN_BIN_WIDTH: f64 = 1e-60;
/// The largest bin width the engine accepts.
pub const MAX_BIN_WIDTH: f64 = 1e60;
/// The box lies within [−`MAX_COORDINATE`, `MAX_COORDINATE`] on every axis.
pub const MAX_COORDINATE: f64 = 1e100;
/// The library's version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
