//! Which vector instructions the trainer's kernels run with, chosen once per
//! process, and the contract that keeps the choice out of the results.
//!
//! # Canonical numerics
//!
//! Every kernel that feeds training is defined by its operation order, not by
//! the instructions that carry it out, so each path below computes the same
//! bits (docs/NUMERICS.md has the full table and its evidence):
//!
//! - **GEMM, 64-wide row-major outputs** (the hidden layers'): each element is
//!   s = fma(a_ik, b_kj, … fma(a_i0, b_0j, 0)), the inner index increasing,
//!   then c ← β = 0 ? α·s : fma(β, c, α·s). `kernel64` carries it out with
//!   AVX-512 (6 × 64 tiles), AVX2 + FMA (6 × 16 tiles) or `f32::mul_add`.
//! - **GEMM, other shapes with no side of at most 4**: matrixmultiply 0.3.11
//!   (pinned). With α = 1, the only α the trainer uses, its FMA kernels
//!   (AVX-512, AVX2 + FMA, NEON) all compute each element as fma chains over
//!   blocks of 256 inner indices, added to c in block order; they differ only in
//!   tile shapes, which then do not change a bit.
//!   `linalg::gemm` takes no α, so no caller can leave that case.
//! - **GEMM with a side of at most 4, and the batch passes** (`any_cpu!`):
//!   plain loops of separate multiplies and adds in a fixed order; Rust never
//!   contracts them into FMAs, so the vector width does not matter.
//! - **exp, ln, cos** (f64, in the policy's log-probabilities and the Gaussian
//!   draws): glibc's, which picks its FMA variants when the CPU has FMA and AVX2:
//!   the same code on every x86-64-v3 CPU, AVX-512 or not.
//!
//! So the bits are those of the committed runs on any x86-64 CPU with AVX2 and
//! FMA (x86-64-v3 and above), whichever path runs. A CPU without FMA runs
//! matrixmultiply's and glibc's non-FMA code and says so at start
//! ([`SimdPath::bits_warning`]).

use crate::error::{Error, Result, invalid};
use std::sync::OnceLock;

/// The environment variable that forces a path (one the CPU has).
pub const ENV_VAR: &str = "RMRL_GTS_SIMD";

/// A set of vector instructions the kernels can be compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SimdPath {
    /// The target's baseline (SSE2 on x86-64, NEON on aarch64): FMAs by `f32::mul_add`.
    Baseline,
    /// AVX2 + FMA (x86-64-v3).
    Avx2,
    /// AVX-512F.
    Avx512,
}

/// The one name table of [`SimdPath`]: what `RMRL_GTS_SIMD` takes and provenance records.
const NAMES: [(SimdPath, &str); 3] = [(SimdPath::Baseline, "baseline"), (SimdPath::Avx2, "avx2"), (SimdPath::Avx512, "avx512")];

static ACTIVE: OnceLock<SimdPath> = OnceLock::new();

impl SimdPath {
    /// Every path, widest last.
    pub const ALL: [SimdPath; 3] = [SimdPath::Baseline, SimdPath::Avx2, SimdPath::Avx512];

    pub fn name(self) -> &'static str {
        NAMES.iter().find(|(p, _)| *p == self).map(|(_, n)| *n).unwrap_or("?")
    }

    /// The path of `name` (`baseline`, `avx2`, `avx512`).
    pub fn parse(name: &str) -> Result<SimdPath> {
        NAMES.iter().find(|(_, n)| *n == name).map(|(p, _)| *p).ok_or_else(|| {
            let names: Vec<&str> = NAMES.iter().map(|(_, n)| *n).collect();
            invalid!("{ENV_VAR}={name:?}: not a path; one of {}", names.join(", "))
        })
    }

    /// Whether this CPU can run the path.
    pub fn supported(self) -> bool {
        match self {
            SimdPath::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma"),
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            SimdPath::Avx2 | SimdPath::Avx512 => false,
        }
    }

    /// The widest path this CPU has.
    pub fn best() -> SimdPath {
        *SimdPath::ALL.iter().rev().find(|p| p.supported()).unwrap_or(&SimdPath::Baseline)
    }

    /// The path `RMRL_GTS_SIMD` asks for (it must be one this CPU has), else the widest.
    pub fn from_env() -> Result<SimdPath> {
        match std::env::var(ENV_VAR) {
            Err(std::env::VarError::NotPresent) => Ok(SimdPath::best()),
            Err(e) => Err(invalid!("{ENV_VAR}: {e}")),
            Ok(name) if name.is_empty() => Ok(SimdPath::best()),
            Ok(name) => {
                let path = SimdPath::parse(&name)?;
                if path.supported() {
                    Ok(path)
                } else {
                    Err(Error::Unavailable(format!("{ENV_VAR}={name}: this CPU cannot run that path")))
                }
            }
        }
    }

    /// The path of this process: chosen by `from_env` on first use. A command
    /// line calls [`SimdPath::init`] first, so that a bad `RMRL_GTS_SIMD` is an
    /// error message rather than this panic.
    pub fn active() -> SimdPath {
        *ACTIVE.get_or_init(|| SimdPath::from_env().unwrap_or_else(|e| panic!("{e}")))
    }

    /// Chooses the process's path from the environment, or says why it cannot.
    pub fn init() -> Result<SimdPath> {
        let path = SimdPath::from_env()?;
        Ok(*ACTIVE.get_or_init(|| path))
    }

    /// One line for a CPU whose results will differ from the committed ones
    /// (see the module doc), or None where they are the same.
    pub fn bits_warning() -> Option<&'static str> {
        #[cfg(target_arch = "x86_64")]
        {
            if SimdPath::Avx2.supported() {
                None
            } else {
                Some(
                    "note: this CPU has no AVX2/FMA: matrixmultiply and glibc run their non-FMA code, so results will differ from the committed ones in the last bits",
                )
            }
        }
        #[cfg(target_arch = "aarch64")]
        {
            None
        }
        #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
        {
            Some("note: results on this architecture are not checked against the committed ones")
        }
    }
}

/// The CPU's model name as the OS reports it (/proc/cpuinfo), or "unknown".
pub fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find(|l| l.starts_with("model name") || l.starts_with("Model") || l.starts_with("CPU part"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_say_which_exist() {
        for p in SimdPath::ALL {
            assert_eq!(SimdPath::parse(p.name()).ok(), Some(p));
        }
        let e = SimdPath::parse("sse4").unwrap_err();
        assert!(e.to_string().contains("baseline, avx2, avx512"), "{e}");
    }

    #[test]
    fn the_best_path_is_supported_and_baseline_always_is() {
        assert!(SimdPath::Baseline.supported());
        assert!(SimdPath::best().supported());
        if SimdPath::Avx512.supported() {
            assert_eq!(SimdPath::best(), SimdPath::Avx512);
        }
    }
}
