//! The reference trainer of RMRL-GTS: exact second-order MAML + TRPO, drawing
//! every epoch's tasks from the curriculum engine through its public API.
//!
//! Five layers, each a module that uses only those above it in this list
//! (ARCHITECTURE.md; `tests/layers.rs` holds the direction):
//!
//! 1. [`numerics`]: matrices, GEMM and its canonical order on every CPU path,
//!    random streams.
//! 2. [`algorithm`]: the policy with its derivatives, the environments,
//!    rollouts, advantages, MAML-TRPO.
//! 3. [`train`]: a run's configuration and state, the epoch loop around the
//!    engine, SPEC §8's evaluation of a policy. No files.
//! 4. [`experiment`]: run folders (atomic files, locks, checkpoints,
//!    provenance), metrics, statistics, reports, figures, campaigns.
//! 5. [`cli`]: the `rmrl-gts` command line, argument parsing only.

/// The one error type of every layer below.
pub mod error;

pub mod numerics;

pub mod algorithm;

pub mod train;

pub mod experiment;

pub mod cli;
