//! Layer 2, the algorithm: MAML-TRPO and what it acts on. Uses only
//! [`numerics`](crate::numerics).
//!
//! A map for a reader who knows pytorch-maml-rl: [`maml`] is `maml_trpo.py`
//! (inner step, meta-gradient, TRPO step with its conjugate gradient);
//! [`policy`] is `normal_mlp.py` with its gradient and curvature products
//! written out; [`rollout`] is `multi_task_sampler.py`; [`advantage`] is
//! `baseline.py` and `reinforcement_learning.py` (linear baseline, GAE);
//! [`env`](mod@env) holds 2D navigation and the MuJoCo velocity tasks.

pub mod advantage;
pub mod env;
pub mod maml;
pub mod policy;
pub mod rollout;
