//! What the engine did during a run, recomputed from its `training.csv`: the
//! engine is deterministic and its f depends only on the tasks and scores it
//! was given, so replaying the recorded (task, post-adaptation score) pairs
//! epoch by epoch rebuilds the f and p every epoch's draws saw, bit for bit.
//!
//! The question it answers (issue 31, SPEC §9): how often p = 0 (the highest
//! f, f̄ = 1) falls only on bins no task has been drawn in: a maximum the fill
//! made up, above every sampled bin's f. The natural spline can overshoot so;
//! pchip and linear cannot rise above the sampled values, so their maximum is
//! always a sampled bin's (held flat, perhaps, over unsampled neighbours).

use crate::error::{Result, engine, invalid};
use crate::train::config::RunConfig;
use crate::train::state::TaskRecord;
use rmrl_gts_core::{Engine, Point};

/// Per epoch e, after e's record (the p that epoch e + 1 drew from): whether
/// p = 0 falls only on bins that have had no task in them so far.
pub fn unsampled_p_zero(config: &RunConfig, records: &[TaskRecord]) -> Result<Vec<bool>> {
    let mut core = Box::new(Engine::new(config.engine_config()).map_err(engine("engine config"))?);
    let bins = core.space().bin_count();
    let (mut counts, mut p) = (vec![0u64; bins], vec![0.0; bins]);
    let mut out = Vec::new();
    let mut rows = records.iter().peekable();
    while let Some(first) = rows.peek() {
        let epoch = first.epoch;
        if epoch as usize != out.len() {
            return Err(invalid!("training records jump to epoch {epoch} after {} epochs", out.len()));
        }
        let (mut tasks, mut scores): (Vec<Point>, Vec<f64>) = (Vec::new(), Vec::new());
        while let Some(r) = rows.next_if(|r| r.epoch == epoch) {
            tasks.push([r.task_x, r.task_y, r.task_z.unwrap_or(0.0)]);
            scores.push(r.post);
        }
        core.next_tasks(epoch).map_err(engine(format_args!("next_tasks({epoch})")))?;
        core.record(epoch, &tasks, &scores).map_err(engine(format_args!("record({epoch})")))?;
        for &t in &tasks {
            counts[core.space().bin_of(t)] += 1;
        }
        core.probabilities(None, &mut p).map_err(engine("probabilities"))?;
        let mut zeros = p.iter().zip(&counts).filter(|(q, _)| **q == 0.0);
        out.push(zeros.clone().next().is_some() && zeros.all(|(_, &n)| n == 0));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithm::env::EnvKind;
    use rmrl_gts_core::Interpolation;

    fn record(epoch: u32, x: f64, post: f64) -> TaskRecord {
        TaskRecord { epoch, task_x: x, task_y: 0.0, task_z: None, pre: 0.0, post }
    }

    #[test]
    fn the_natural_spline_puts_p_zero_on_an_unsampled_bin_and_pchip_does_not() {
        // Velocity tasks on [0, 1.6], 16 bins of 0.1. Epochs 0 and 1 record the same four
        // tasks, at bins 0, 4, 8 and 12, with a step 0, 0, 1, 1. Epoch 0's weight is 0 (the
        // paper's c_0 = 0), so f is flat: p is uniform, nowhere 0. After epoch 1, f is 0, 0,
        // ½, ½ at the knots; the natural spline rises above ½ between bins 8 and 12 (the
        // step's overshoot, 1.125 of the step midway), so p = 0 is on unsampled bins only;
        // pchip stays flat at ½ there and puts p = 0 on bins 8 to 15, 8 and 12 sampled.
        let tasks = [0.05, 0.45, 0.85, 1.25];
        let records: Vec<TaskRecord> =
            (0..2).flat_map(|e| tasks.iter().zip([0.0, 0.0, 1.0, 1.0]).map(move |(&x, s)| record(e, x, s))).collect();
        let natural = RunConfig { tasks: 4, half_width: 1.6, ..RunConfig::for_env(EnvKind::HalfcheetahVel) };
        assert_eq!(unsampled_p_zero(&natural, &records).unwrap(), [false, true]);
        let pchip = RunConfig { interpolation: Interpolation::Pchip, ..natural.clone() };
        assert_eq!(unsampled_p_zero(&pchip, &records).unwrap(), [false, false]);
        // A gap in the epochs is refused, naming it.
        let gap: Vec<TaskRecord> = records.iter().filter(|r| r.epoch == 1).cloned().collect();
        assert!(unsampled_p_zero(&natural, &gap).unwrap_err().to_string().contains("jump to epoch 1"));
    }
}
