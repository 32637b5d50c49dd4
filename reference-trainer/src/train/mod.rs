//! Layer 3, training: a run's configuration, its state and the epoch that
//! advances it (engine tasks → adaptation → engine record → meta-step:
//! `train.py`), and SPEC §8's evaluation of a policy on the test tasks. Uses
//! [`algorithm`](crate::algorithm) and [`numerics`](crate::numerics); knows
//! nothing of files.

pub mod config;
pub mod eval;
pub mod state;
