//! `rmrl-gts campaign`: one of the paper's experiments as a plan of runs.
//!
//! A plan (`configs/paper/*.toml`) names a benchmark's shared settings, its
//! arms (a strategy, a weighting, an N_epoch, a box…) and its seeds; it
//! expands to one ordinary `train` run folder per arm and seed,
//! `OUT/runs/ARM/seedK`. A campaign trains every run that is missing or
//! unfinished (resuming from its checkpoint), evaluates it, then aggregates
//! what is evaluated: per-arm seed averages and figures (`arms/ARM`), SPEC §8's
//! paired statistics per comparison (`compare/CANDIDATE-vs-BASELINE`), the
//! plan's figures (`figures/`) and `table.md`. Everything it writes comes from
//! the run folders alone, so a campaign killed at any moment and started again
//! ends with the same files, bit for bit, as one never interrupted (timing
//! columns aside), and losing at most the epochs since each run's last checkpoint.

pub mod figures;
pub mod plan;
pub mod status;
pub mod table;

use crate::error::{Error, invalid, run_state};
use crate::experiment::evaluation::{EvalRequest, eval_held};
use crate::experiment::io::{Result, io, write_atomic};
use crate::experiment::progress::EpochBar;
use crate::experiment::run_dir::{RunFiles, RunLock, load_checkpoint};
use crate::experiment::training::{TrainRequest, new_run, open_run, train_from, training_figures};
use crate::train::config::RunConfig;
use plan::{Plan, PlannedRun};
use serde::Serialize;
use std::fs;
use std::path::{Path, PathBuf};

/// Which stages a campaign trains: those up to `last` (None: every one), and
/// of them only those in `only` (empty: all).
#[derive(Clone, Debug, Default)]
pub struct Stages {
    pub last: Option<u32>,
    pub only: Vec<u32>,
}

/// What a campaign does.
#[derive(Clone, Debug)]
pub enum Action {
    /// Train and evaluate every missing or unfinished run of these stages, then report.
    Train(Stages),
    /// Report on the runs evaluated so far; train nothing.
    ReportOnly,
    /// Print finished and remaining runs and the compute left.
    Status,
    /// Print the plan's runs as JSON, for a scheduler that runs them elsewhere.
    List,
    /// Train (or resume) and evaluate this one run, ARM/seedK; report nothing.
    Run(String),
}

/// A campaign: its plan file, its folder and what to do.
#[derive(Clone, Debug)]
pub struct CampaignRequest {
    pub plan: PathBuf,
    pub out: PathBuf,
    pub action: Action,
}

/// One run as `--list` prints it.
#[derive(Serialize)]
struct Listed<'a> {
    name: String,
    arm: &'a str,
    seed: u64,
    stage: u32,
    dir: &'a Path,
    epochs: u32,
    epochs_done: u32,
    /// "training" (unfinished or not started), "trained" or "evaluated".
    state: &'static str,
}

/// How far a run folder is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Progress {
    /// Epochs done by its last checkpoint (0: none yet).
    Training(u32),
    Trained,
    Evaluated,
}

pub(crate) fn progress(run: &PlannedRun, plan: &Plan) -> Result<Progress> {
    let files = RunFiles::new(&run.dir);
    if !files.checkpoint.exists() {
        return Ok(Progress::Training(0));
    }
    let checkpoint = load_checkpoint(&files)?;
    if checkpoint.config != run.config {
        return Err(run_state!(
            "{} holds a run of another configuration than the plan's arm {}: move it away or fix the plan",
            run.dir.display(),
            plan.arms[run.arm].name
        ));
    }
    Ok(if checkpoint.epoch < run.config.epochs {
        Progress::Training(checkpoint.epoch)
    } else if files.summary.exists() {
        Progress::Evaluated
    } else {
        Progress::Trained
    })
}

pub(crate) fn epochs_done(p: Progress, config: &RunConfig) -> u32 {
    match p {
        Progress::Training(done) => done,
        _ => config.epochs,
    }
}

/// Runs a campaign.
pub fn run(request: &CampaignRequest) -> Result<()> {
    let plan = Plan::read(&request.plan)?;
    let runs = plan.expand(&request.out)?;
    let found = runs.iter().map(|r| progress(r, &plan)).collect::<Result<Vec<_>>>()?;
    let stages = match &request.action {
        Action::Status => {
            print!("{}", status::status(&plan, &runs, &found)?);
            return Ok(());
        }
        Action::List => {
            let listed: Vec<Listed> = runs
                .iter()
                .zip(&found)
                .map(|(r, &p)| Listed {
                    name: r.name(&plan),
                    arm: &plan.arms[r.arm].name,
                    seed: r.config.seed,
                    stage: plan.arms[r.arm].stage,
                    dir: &r.dir,
                    epochs: r.config.epochs,
                    epochs_done: epochs_done(p, &r.config),
                    state: match p {
                        Progress::Training(_) => "training",
                        Progress::Trained => "trained",
                        Progress::Evaluated => "evaluated",
                    },
                })
                .collect();
            println!("{}", serde_json::to_string_pretty(&listed).map_err(|e| Error::Invalid(e.to_string()))?);
            return Ok(());
        }
        Action::Run(name) => {
            let index =
                runs.iter().position(|r| r.name(&plan) == *name).ok_or_else(|| invalid!("the plan has no run {name:?} (ARM/seedK)"))?;
            train_and_evaluate(&plan, &[&runs[index]], &found[index..=index])?;
            println!("run {name} trained and evaluated in {}", runs[index].dir.display());
            return Ok(());
        }
        Action::ReportOnly => None,
        Action::Train(stages) => Some(stages),
    };
    fs::create_dir_all(&request.out).map_err(io(&request.out))?;
    // The plan that made these results, beside them.
    write_atomic(&request.out.join("plan.toml"), fs::read(&request.plan).map_err(io(&request.plan))?.as_slice())?;
    if let Some(stages) = stages {
        let chosen = |r: &&PlannedRun| {
            let stage = plan.arms[r.arm].stage;
            stages.last.is_none_or(|last| stage <= last) && (stages.only.is_empty() || stages.only.contains(&stage))
        };
        let (runs, found): (Vec<&PlannedRun>, Vec<Progress>) = runs.iter().zip(found).filter(|(r, _)| chosen(r)).unzip();
        train_and_evaluate(&plan, &runs, &found)?;
    }
    let table = table::report(&plan, &runs, &request.out)?;
    println!("{table}");
    println!("campaign results in {}", request.out.display());
    Ok(())
}

fn train_and_evaluate(plan: &Plan, runs: &[&PlannedRun], found: &[Progress]) -> Result<()> {
    let total: u64 = runs.iter().map(|r| u64::from(r.config.epochs)).sum();
    let done: u64 = runs.iter().zip(found).map(|(r, &p)| u64::from(epochs_done(p, &r.config))).sum();
    let bar = EpochBar::new(total, done, "epochs of the campaign")?;
    for (run, &p) in runs.iter().zip(found) {
        bar.set_prefix(run.name(plan));
        let files = RunFiles::new(&run.dir);
        let lock = match p {
            Progress::Training(done) => {
                let (lock, state) = if done > 0 {
                    open_run(&TrainRequest { out: run.dir.clone(), resume: true, ..Default::default() })?
                } else {
                    new_run(&run.dir, run.config.clone())?
                };
                let _ = fs::remove_file(&files.summary);
                train_from(&lock, &run.dir, None, state, &bar)?;
                lock
            }
            // Figures drawn after the last checkpoint may be torn by a kill: redraw them.
            Progress::Trained | Progress::Evaluated => {
                let lock = RunLock::take(&run.dir)?;
                training_figures(&files, &run.config)?;
                lock
            }
        };
        if p != Progress::Evaluated {
            bar.set_message("evaluating");
            eval_held(&lock, &EvalRequest::of(&run.dir))?;
            bar.set_message("");
            bar.log("trained and evaluated");
        }
    }
    bar.finish();
    Ok(())
}
