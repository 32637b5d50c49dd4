//! Layer 4, experiments: run folders on disk and what is made of them.
//! Training and evaluating a run folder with its checkpoints, locks and
//! atomic files; SPEC §8's metrics and paired statistics; reports, figures
//! and progress bars; `verify` and provenance; and campaigns, the paper's
//! experiments as plans of runs. Uses [`train`](crate::train) and the layers
//! below it.

pub mod campaign;
pub mod curriculum;
pub mod evaluation;
pub mod io;
pub mod metrics;
pub mod plots;
mod progress;
pub mod provenance;
pub mod report;
pub mod run_dir;
pub mod stats;
pub mod training;
pub mod verify;
