//! The reference trainer of RMRL-GTS: exact second-order MAML + TRPO, drawing
//! every epoch's tasks from the curriculum engine through its public API.
//!
//! A map, for a reader who knows pytorch-maml-rl:
//!
//! - **Algorithm**: [`trainer`] is the train loop (engine tasks → adaptation →
//!   engine record → meta-step; `train.py`); [`maml`] the inner step, the
//!   meta-gradient and the TRPO step with its conjugate gradient
//!   (`maml_trpo.py`); [`policy`] the Gaussian MLP with its gradient and
//!   curvature products (`normal_mlp.py`, with the derivatives written out);
//!   [`rollout`] the episodes of a task (`multi_task_sampler.py`); [`advantage`]
//!   the linear baseline and GAE (`baseline.py`, `reinforcement_learning.py`);
//!   [`env`](mod@env) 2D navigation and the MuJoCo velocity tasks; [`seeds`] the random
//!   streams.
//! - **Numerics**: [`linalg`] (matrices, GEMM dispatch, CPU-specific batch
//!   passes), its kernels for 64-wide products, and [`simd`]: the CPU path of
//!   the process and the canonical operation order that makes every path
//!   compute the same bits.
//! - **App**: [`cli`] (the `rmrl-gts` commands), [`campaign`] (a paper
//!   experiment as a plan of runs), [`run_config`] (a run's configuration),
//!   [`eval`] (SPEC §8's evaluation and metrics), [`stats`] and [`report`]
//!   (the paired comparison over seeds), [`plots`].

pub mod advantage;
pub mod campaign;
pub mod cli;
pub mod env;
pub mod eval;
mod kernel64;
pub mod linalg;
pub mod maml;
pub mod plots;
pub mod policy;
mod progress;
pub mod provenance;
pub mod report;
pub mod rollout;
pub mod run_config;
pub mod seeds;
pub mod simd;
pub mod stats;
pub mod trainer;
pub mod verify;
