//! Layer 1, numerics: dense matrices and their products, the CPU path of the
//! process with the canonical operation order that gives every path the same
//! bits (docs/NUMERICS.md), and the random streams. Uses nothing of the crate.

mod kernel64;
pub mod linalg;
pub mod seeds;
pub mod simd;
