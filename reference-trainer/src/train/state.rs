//! The meta-training loop: each epoch asks the engine for its tasks, samples
//! and adapts on each in parallel, records the post-adaptation scores back
//! into the engine, and takes one TRPO meta-step.

use crate::algorithm::maml::{Inner, StepReport, TaskStep, trpo_step};
use crate::algorithm::policy::Policy;
use crate::algorithm::rollout::sample;
use crate::error::{Result, engine, invalid, run_state};
use crate::numerics::linalg::Real;
use crate::numerics::seeds::{Phase, stream};
use crate::train::config::RunConfig;
use rayon::prelude::*;
use rmrl_gts_core::{Engine, OLDEST_SNAPSHOT_VERSION, Point, SNAPSHOT_VERSION};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// One training task's result in one epoch (the data of the paper's Fig. 5).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TaskRecord {
    pub epoch: u32,
    pub task_x: f64,
    pub task_y: f64,
    /// The third coordinate of a 3D task; no column at all for 1D and 2D tasks,
    /// so their files are as they always were.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task_z: Option<f64>,
    /// Mean return of the train episodes (policy θ, before adaptation).
    pub pre: f64,
    /// Mean return of the valid episodes (policy θ', after adaptation): the engine's score.
    pub post: f64,
}

/// One epoch's summary (`epochs.csv`): deterministic, so a replay compares it whole.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EpochRecord {
    pub epoch: u32,
    pub mean_pre: f64,
    pub mean_post: f64,
    pub accepted: bool,
    pub step_fraction: f64,
    pub kl: f64,
}

/// Where one epoch's wall time went (`timings.csv`): apart from the results,
/// since it changes from one run of the same seed to the next.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct EpochTiming {
    pub epoch: u32,
    /// Sampling wall time, and its physics (environment steps) part.
    pub sampling_s: f64,
    pub physics_s: f64,
    pub inner_s: f64,
    pub meta_gradient_s: f64,
    pub cg_s: f64,
    pub line_search_s: f64,
}

impl EpochTiming {
    /// The meta-iteration's wall time: the sum of its parts.
    pub fn total_s(&self) -> f64 {
        self.sampling_s + self.inner_s + self.meta_gradient_s + self.cg_s + self.line_search_s
    }
}

/// What one epoch produced: its training tasks' rows, its summary and its timing.
#[derive(Clone, Debug)]
pub struct EpochOutput {
    pub tasks: Vec<TaskRecord>,
    pub summary: EpochRecord,
    pub timing: EpochTiming,
}

/// `checkpoint.json`: a run between two epochs, on disk; enough to continue
/// bit for bit. The engine is its own snapshot (`Engine::save`), hex-encoded.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    pub config: RunConfig,
    /// The next epoch to run.
    pub epoch: u32,
    pub theta: Vec<Real>,
    pub engine: String,
    /// How much of the run's CSVs belongs to this checkpoint (written by the
    /// command line; absent in checkpoints of trainers before it).
    #[serde(default)]
    pub csv_lengths: Option<CsvLengths>,
}

/// Byte lengths of `training.csv`, `epochs.csv` and `timings.csv` when a
/// checkpoint was written: rows are only appended, so the files up to these
/// lengths are the history of the checkpointed epochs, and anything after them
/// (rows of later epochs, a row torn by a kill) is cut on resume.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvLengths {
    pub training: u64,
    pub epochs: u64,
    /// Absent in runs written before timings left epochs.csv
    /// (`scripts/migrate-run.py` splits them).
    #[serde(default)]
    pub timings: Option<u64>,
}

/// A run's live state: what a checkpoint holds, with the engine itself.
#[derive(Clone, Debug)]
pub struct State {
    pub config: RunConfig,
    /// The next epoch to run.
    pub epoch: u32,
    pub theta: Vec<Real>,
    /// Boxed: the engine that holds every config is a 150 KB value, and a state moves between frames.
    pub engine: Box<Engine>,
}

pub fn policy_for(config: &RunConfig) -> Policy {
    Policy::new(config.env.obs_dim(), &config.hidden, config.env.act_dim())
}

impl Checkpoint {
    /// The config is valid, the epoch within its schedule, and θ has exactly the
    /// policy's parameter count.
    pub fn validate(&self) -> Result<()> {
        self.config.validate()?;
        if self.epoch > self.config.epochs {
            return Err(invalid!("epoch {} is past the run's {} epochs", self.epoch, self.config.epochs));
        }
        let expected = policy_for(&self.config).param_count();
        if self.theta.len() != expected {
            return Err(invalid!("theta has {} values, the config's policy {expected}", self.theta.len()));
        }
        Ok(())
    }
}

impl State {
    pub fn new(config: RunConfig) -> Result<State> {
        config.validate()?;
        config.env.check_available()?;
        let engine = Box::new(Engine::new(config.engine_config()).map_err(engine("engine"))?);
        let theta = policy_for(&config).init(&mut stream(config.seed, 0, 0, Phase::Init));
        Ok(State { config, epoch: 0, theta, engine })
    }

    /// Continues from a checkpoint: its engine is restored from the snapshot.
    pub fn resume(checkpoint: Checkpoint) -> Result<State> {
        checkpoint.validate()?;
        let text = &checkpoint.engine;
        let bytes = (0..text.len() / 2)
            .map(|i| text.get(2 * i..2 * i + 2).and_then(|pair| u8::from_str_radix(pair, 16).ok()))
            .collect::<Option<Vec<u8>>>()
            .filter(|_| text.len().is_multiple_of(2))
            .ok_or_else(|| invalid!("checkpoint engine: the snapshot is not hex"))?;
        let engine = Box::new(Engine::restore(&bytes).map_err(|e| match e {
            rmrl_gts_core::Error::SnapshotVersion => {
                let found = bytes.get(8..12).map_or(0, |v| u32::from_le_bytes([v[0], v[1], v[2], v[3]]));
                run_state!(
                    "checkpoint engine: snapshot format version {found}, this build reads versions {OLDEST_SNAPSHOT_VERSION} to {SNAPSHOT_VERSION} \
                     (the engine's draws changed): the run cannot be resumed, train it afresh"
                )
            }
            e => engine("checkpoint engine")(e),
        })?);
        if *engine.config() != checkpoint.config.engine_config() {
            return Err(invalid!("checkpoint engine: its configuration is not the run's (config.toml)"));
        }
        if engine.epoch() != checkpoint.epoch || engine.awaiting_record() {
            return Err(invalid!(
                "epoch {}, but its engine snapshot is at epoch {}{}: the two do not belong together",
                checkpoint.epoch,
                engine.epoch(),
                if engine.awaiting_record() { ", between drawing tasks and recording them" } else { "" }
            ));
        }
        let Checkpoint { config, epoch, theta, .. } = checkpoint;
        Ok(State { config, epoch, theta, engine })
    }

    /// The checkpoint of this state; a snapshot the engine cannot write is an error.
    pub fn checkpoint(&self) -> Result<Checkpoint> {
        let mut bytes = vec![0u8; self.engine.snapshot_len()];
        let n = self.engine.save(&mut bytes).map_err(engine("engine snapshot"))?;
        let engine = bytes[..n].iter().map(|b| format!("{b:02x}")).collect();
        Ok(Checkpoint { config: self.config.clone(), epoch: self.epoch, theta: self.theta.clone(), engine, csv_lengths: None })
    }
}

/// Per-task work times: sampling, its physics part, and the inner step.
struct TaskTimes {
    sampling: Duration,
    physics: Duration,
    inner: Duration,
}

/// Samples, adapts and re-samples one task: its meta-step share and its record.
fn task_step(
    config: &RunConfig,
    policy: &Policy,
    theta: &[Real],
    epoch: u32,
    index: usize,
    task: Point,
) -> (TaskStep<Real>, TaskRecord, TaskTimes) {
    let h = &config.hyper;
    let (kind, episodes, horizon) = (config.env, config.episodes, config.horizon);
    let clock = Instant::now();
    let train = sample(kind, policy, theta, task, episodes, horizon, &mut stream(config.seed, epoch.into(), index as u64, Phase::Train));
    let mut sampling = clock.elapsed();
    let clock = Instant::now();
    let inner = Inner::new(policy, theta, train, h);
    let inner_time = clock.elapsed();
    let clock = Instant::now();
    let valid =
        sample(kind, policy, &inner.adapted, task, episodes, horizon, &mut stream(config.seed, epoch.into(), index as u64, Phase::Valid));
    sampling += clock.elapsed();
    let record = TaskRecord {
        epoch,
        task_x: task[0],
        task_y: task[1],
        task_z: (kind.task_dim() == 3).then_some(task[2]),
        pre: inner.train.mean_return(),
        post: valid.mean_return(),
    };
    let times = TaskTimes { sampling, physics: inner.train.env_time + valid.env_time, inner: inner_time };
    let step = TaskStep::new(policy, inner, valid, h);
    for (fitted, episodes) in [(step.inner.baseline_fitted, "train"), (step.valid_baseline_fitted, "valid")] {
        if !fitted {
            eprintln!(
                "warning: epoch {epoch}, task {index} ({:?}): the linear baseline of the {episodes} episodes failed all 5 ridge solves; \
                 its values are 0",
                task
            );
        }
    }
    (step, record, times)
}

/// Runs one epoch: engine tasks → adaptation → engine record → TRPO step.
pub fn run_epoch(state: &mut State) -> Result<EpochOutput> {
    let config = state.config.clone();
    let policy = policy_for(&config);
    let epoch = state.epoch;
    let tasks: Vec<Point> = state.engine.next_tasks(epoch).map_err(engine(format_args!("next_tasks({epoch})")))?.to_vec();
    let clock = Instant::now();
    let results: Vec<_> =
        tasks.par_iter().enumerate().map(|(i, &task)| task_step(&config, &policy, &state.theta, epoch, i, task)).collect();
    let parallel_wall = clock.elapsed().as_secs_f64();
    let (mut steps, mut records) = (Vec::new(), Vec::new());
    let (mut sampling, mut physics, mut inner) = (Duration::ZERO, Duration::ZERO, Duration::ZERO);
    for (step, record, t) in results {
        steps.push(step);
        records.push(record);
        sampling += t.sampling;
        physics += t.physics;
        inner += t.inner;
    }
    let scores: Vec<f64> = records.iter().map(|r| r.post).collect();
    state.engine.record(epoch, &tasks, &scores).map_err(engine(format_args!("record({epoch})")))?;
    let report: StepReport = trpo_step(&policy, &mut state.theta, &mut steps, &config.hyper);
    state.epoch += 1;
    let mean = |f: fn(&TaskRecord) -> f64| records.iter().map(f).sum::<f64>() / records.len() as f64;
    // The parallel phase's wall time, split by the workers' summed time in each part.
    let sampling_share = sampling.as_secs_f64() / (sampling + inner).as_secs_f64().max(1e-12);
    let summary = EpochRecord {
        epoch,
        mean_pre: mean(|r| r.pre),
        mean_post: mean(|r| r.post),
        accepted: report.accepted,
        step_fraction: report.step_fraction,
        kl: report.kl,
    };
    let timing = EpochTiming {
        epoch,
        sampling_s: parallel_wall * sampling_share,
        physics_s: parallel_wall * sampling_share * physics.as_secs_f64() / sampling.as_secs_f64().max(1e-12),
        inner_s: parallel_wall * (1.0 - sampling_share),
        meta_gradient_s: report.meta_gradient_time.as_secs_f64(),
        cg_s: report.cg_time.as_secs_f64(),
        line_search_s: report.line_search_time.as_secs_f64(),
    };
    Ok(EpochOutput { tasks: records, summary, timing })
}
