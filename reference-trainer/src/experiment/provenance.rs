//! `provenance.json`: which build, on which CPU and numerics path, trained
//! which epochs of a run. Kept apart from the results, which do not depend on
//! any of it (see `simd`), so that a reader can check that claim run by run
//! and `verify` has something to name when a replay differs.

use crate::error::{Result, invalid};
use crate::numerics::simd::{SimdPath, cpu_model};
use serde::{Deserialize, Serialize};

/// The trainer's version and the commit it was built from (`+dirty` when its
/// sources had uncommitted changes; `unknown` outside a git checkout).
pub const TRAINER_VERSION: &str = env!("CARGO_PKG_VERSION");
pub const COMMIT: &str = env!("RMRL_GTS_COMMIT");

/// The epochs `from_epoch..to_epoch` of a run, trained by one process.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stretch {
    pub from_epoch: u32,
    pub to_epoch: u32,
    pub trainer_version: String,
    pub commit: String,
    /// The `SimdPath` name, or `unrecorded` for epochs trained before provenance was kept.
    pub numerics: String,
    pub cpu: String,
    pub threads: usize,
}

/// A run's stretches, in epoch order, covering 0..(its checkpoint's epoch).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    pub stretches: Vec<Stretch>,
}

impl Stretch {
    /// This process, from `from_epoch` on (no epoch trained yet).
    pub fn this_process(from_epoch: u32) -> Stretch {
        Stretch {
            from_epoch,
            to_epoch: from_epoch,
            trainer_version: TRAINER_VERSION.into(),
            commit: COMMIT.into(),
            numerics: SimdPath::active().name().into(),
            cpu: cpu_model(),
            threads: rayon::current_num_threads(),
        }
    }
}

impl Provenance {
    /// The stretches of epochs before `epoch` only (a resumed run re-trains the rest).
    pub fn up_to(mut self, epoch: u32) -> Provenance {
        self.stretches.retain(|s| s.from_epoch < epoch);
        if let Some(last) = self.stretches.last_mut() {
            last.to_epoch = last.to_epoch.min(epoch);
        }
        self
    }

    /// These stretches followed by `current`, which must start where they end.
    pub fn with(&self, current: &Stretch) -> Provenance {
        let mut stretches = self.stretches.clone();
        stretches.push(current.clone());
        Provenance { stretches }
    }

    /// The numerics paths that trained the run, in order, without repeats.
    pub fn paths(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for s in &self.stretches {
            if out.last() != Some(&s.numerics.as_str()) {
                out.push(&s.numerics);
            }
        }
        out
    }

    /// Every stretch follows the one before it, from epoch 0.
    pub fn validate(&self) -> Result<()> {
        let mut next = 0;
        for s in &self.stretches {
            if s.from_epoch != next || s.to_epoch < s.from_epoch {
                return Err(invalid!("stretch {}..{} does not follow epoch {next}", s.from_epoch, s.to_epoch));
            }
            next = s.to_epoch;
        }
        Ok(())
    }

    /// The last epoch + 1 that the stretches cover.
    pub fn end(&self) -> u32 {
        self.stretches.last().map_or(0, |s| s.to_epoch)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stretch(from: u32, to: u32, numerics: &str) -> Stretch {
        Stretch { from_epoch: from, to_epoch: to, numerics: numerics.into(), ..Stretch::this_process(from) }
    }

    #[test]
    fn a_resume_cuts_the_stretches_back_to_its_checkpoint_and_continues_them() {
        let p = Provenance { stretches: vec![stretch(0, 10, "avx512"), stretch(10, 25, "avx2")] };
        assert!(p.validate().is_ok());
        let cut = p.clone().up_to(20);
        assert_eq!(cut.stretches.iter().map(|s| (s.from_epoch, s.to_epoch)).collect::<Vec<_>>(), [(0, 10), (10, 20)]);
        assert_eq!(p.clone().up_to(10).end(), 10);
        assert_eq!(p.clone().up_to(10).stretches.len(), 1);
        let next = cut.with(&Stretch { to_epoch: 30, ..stretch(20, 20, "avx2") });
        assert!(next.validate().is_ok());
        assert_eq!(next.paths(), ["avx512", "avx2"]);
        assert_eq!(next.end(), 30);
        let gap = Provenance { stretches: vec![stretch(0, 10, "avx512"), stretch(12, 20, "avx512")] };
        assert!(gap.validate().unwrap_err().to_string().contains("12..20"));
    }

    #[test]
    fn this_process_names_its_build_path_and_cpu() {
        let s = Stretch::this_process(3);
        assert_eq!((s.from_epoch, s.to_epoch), (3, 3));
        assert_eq!(s.trainer_version, env!("CARGO_PKG_VERSION"));
        assert!(SimdPath::parse(&s.numerics).is_ok());
        assert!(!s.commit.is_empty() && !s.cpu.is_empty() && s.threads >= 1);
    }
}
