//! The calls the ABI makes on an engine of any tier, as one trait object.

use rmrl_gts_core::{Config, EngineOf, Error, Point, Region, Regions, Space};

/// The calls the ABI makes on an engine of any tier.
pub(crate) trait AnyEngine {
    fn config(&self) -> &Config;
    fn space(&self) -> &Space;
    fn epoch(&self) -> u32;
    fn next_tasks(&mut self, epoch: u32) -> Result<&[Point], Error>;
    fn record(&mut self, epoch: u32, tasks: &[Point], scores: &[f64]) -> Result<(), Error>;
    fn regions(&self) -> Result<Regions, Error>;
    fn tau_mean(&self) -> Result<f64, Error>;
    fn f(&self) -> &[f64];
    fn f_bar(&self, out: &mut [f64]) -> Result<usize, Error>;
    fn probabilities(&self, region: Option<Region>, out: &mut [f64]) -> Result<usize, Error>;
    fn snapshot_len(&self) -> usize;
    fn save(&self, out: &mut [u8]) -> Result<usize, Error>;
    fn restore_in_place(&mut self, bytes: &[u8]) -> Result<(), Error>;
}

impl<const B: usize, const T: usize> AnyEngine for EngineOf<B, T> {
    fn config(&self) -> &Config {
        EngineOf::config(self)
    }
    fn space(&self) -> &Space {
        EngineOf::space(self)
    }
    fn epoch(&self) -> u32 {
        EngineOf::epoch(self)
    }
    fn next_tasks(&mut self, epoch: u32) -> Result<&[Point], Error> {
        EngineOf::next_tasks(self, epoch)
    }
    fn record(&mut self, epoch: u32, tasks: &[Point], scores: &[f64]) -> Result<(), Error> {
        EngineOf::record(self, epoch, tasks, scores)
    }
    fn regions(&self) -> Result<Regions, Error> {
        EngineOf::regions(self)
    }
    fn tau_mean(&self) -> Result<f64, Error> {
        EngineOf::tau_mean(self)
    }
    fn f(&self) -> &[f64] {
        EngineOf::f(self)
    }
    fn f_bar(&self, out: &mut [f64]) -> Result<usize, Error> {
        EngineOf::f_bar(self, out)
    }
    fn probabilities(&self, region: Option<Region>, out: &mut [f64]) -> Result<usize, Error> {
        EngineOf::probabilities(self, region, out)
    }
    fn snapshot_len(&self) -> usize {
        EngineOf::snapshot_len(self)
    }
    fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
        EngineOf::save(self, out)
    }
    fn restore_in_place(&mut self, bytes: &[u8]) -> Result<(), Error> {
        EngineOf::restore_in_place(self, bytes)
    }
}
