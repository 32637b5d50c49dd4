//! The reference trainer of RMRL-GTS: exact second-order MAML + TRPO, drawing
//! every epoch's tasks from the curriculum engine through its public API.

pub mod advantage;
pub mod cli;
pub mod env;
pub mod eval;
mod kernel64;
pub mod linalg;
pub mod maml;
pub mod plots;
pub mod policy;
pub mod report;
pub mod rollout;
pub mod run;
pub mod seeds;
pub mod stats;
pub mod trainer;
