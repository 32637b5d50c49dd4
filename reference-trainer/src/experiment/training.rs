//! Training a run folder: a fresh run of a configuration (a config file and
//! overrides over SPEC §7's defaults), or a resumed one checked against its
//! checkpoint; checkpoints, provenance and the training figures as it goes.

use crate::algorithm::env::EnvKind;
use crate::error::{engine, invalid, run_state};
use crate::experiment::io::{Result, append_csv, content, data_rows, io, read_csv, write_atomic, write_json};
use crate::experiment::plots;
use crate::experiment::progress::EpochBar;
use crate::experiment::provenance::Stretch;
use crate::experiment::run_dir::{
    RunFiles, RunLock, differing_fields, load_checkpoint, read_config, read_provenance, sync_csvs, truncate_csvs,
};
use crate::train::config::Label;
use crate::train::config::RunConfig;
use crate::train::state::{Checkpoint, EpochRecord, State, TaskRecord, run_epoch};
use rmrl_gts_core::Space;
use rmrl_gts_core::{Interpolation, Strategy, WeightMode};
use std::fs;
use std::path::{Path, PathBuf};

/// The [`RunConfig`] fields a caller may set over a config file (the
/// `train` command's options).
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    pub env: Option<EnvKind>,
    pub strategy: Option<Strategy>,
    pub weight_mode: Option<WeightMode>,
    pub interpolation: Option<Interpolation>,
    pub epochs: Option<u32>,
    pub tasks: Option<u32>,
    pub episodes: Option<usize>,
    pub horizon: Option<usize>,
    pub half_width: Option<f64>,
    pub seed: Option<u64>,
    pub checkpoint_every: Option<u32>,
}

/// What to train: a run folder, its configuration and how far to go.
#[derive(Clone, Debug, Default)]
pub struct TrainRequest {
    /// The run folder.
    pub out: PathBuf,
    /// A TOML file of RunConfig fields, under the overrides.
    pub config: Option<PathBuf>,
    /// Continue the run in `out` from its last checkpoint.
    pub resume: bool,
    pub overrides: Overrides,
    /// Stop after this many epochs in this call (the schedule still spans `epochs`).
    pub stop_after: Option<u32>,
}

/// The configuration `request` asks for: its config file (or SPEC §7's
/// defaults for its env) with the overrides over it, checked.
pub fn resolve_config(request: &TrainRequest) -> Result<RunConfig> {
    let args = &request.overrides;
    let base = match &request.config {
        Some(path) => read_config(path)?,
        None => RunConfig::for_env(args.env.unwrap_or(EnvKind::Navigation)),
    };
    let config = with_options(args, base);
    config.validate()?;
    Ok(config)
}

/// `base` with the overrides put over it.
fn with_options(args: &Overrides, mut c: RunConfig) -> RunConfig {
    macro_rules! set {
        ($($field:ident),*) => { $(if let Some(v) = args.$field.clone() { c.$field = v; })* };
    }
    set!(env, strategy, weight_mode, interpolation, epochs, tasks, episodes, horizon, half_width, seed, checkpoint_every);
    c
}

/// A resumed run keeps its configuration: `--config` and every option given
/// must agree with the checkpoint's, and the refusal names what differs.
fn check_resume_options(request: &TrainRequest, run: &RunConfig) -> Result<()> {
    let base = match &request.config {
        Some(path) => read_config(path)?,
        None => run.clone(),
    };
    let asked = with_options(&request.overrides, base);
    if &asked == run {
        return Ok(());
    }
    Err(invalid!("--resume keeps the run's configuration, and these differ from it: {}", differing_fields(&asked, run)))
}

/// Trains; returns the final state.
pub fn train(request: &TrainRequest) -> Result<State> {
    let (lock, state) = open_run(request)?;
    let bar = EpochBar::new(u64::from(state.config.epochs), u64::from(state.epoch), "epochs")?;
    let state = train_from(&lock, &request.out, request.stop_after, state, &bar)?;
    bar.finish();
    Ok(state)
}

/// The run `request` asks for, locked: its checkpoint when it resumes (checked
/// against the overrides and with its CSVs cut back to it), else a fresh run folder.
pub(crate) fn open_run(request: &TrainRequest) -> Result<(RunLock, State)> {
    if !request.resume {
        return new_run(&request.out, resolve_config(request)?);
    }
    let lock = RunLock::take(&request.out)?;
    let files = RunFiles::new(&request.out);
    let state = load_checkpoint(&files)?;
    let on_disk = read_config(&files.config)?;
    if on_disk != state.config {
        return Err(run_state!("config.toml differs from the checkpoint's config in: {}", differing_fields(&on_disk, &state.config)));
    }
    check_resume_options(request, &state.config)?;
    // Rows written after the checkpoint go: those epochs are re-run identically.
    let lengths = state
        .csv_lengths
        .ok_or_else(|| run_state!("{}: written by an older trainer (no CSV lengths): train the run afresh", files.checkpoint.display()))?;
    let (epoch, tasks) = (u64::from(state.epoch), u64::from(state.config.tasks));
    let state = State::resume(state).map_err(|e| e.context(files.checkpoint.display()))?;
    truncate_csvs(&files, lengths)?;
    // The CSVs up to the recorded lengths must hold exactly the checkpoint's epochs.
    for (path, expected) in [(&files.epochs, epoch), (&files.timings, epoch), (&files.training, epoch * tasks)] {
        let found = data_rows(path)?;
        if found != expected {
            return Err(run_state!(
                "{}: {found} rows up to the length the checkpoint records, but its epoch {epoch} needs {expected}: the checkpoint does not belong to these files",
                path.display()
            ));
        }
    }
    Ok((lock, state))
}

/// A fresh run of `config` in the folder `out`, which must hold no checkpoint; locked.
pub(crate) fn new_run(out: &Path, config: RunConfig) -> Result<(RunLock, State)> {
    let files = RunFiles::new(out);
    config.validate()?;
    fs::create_dir_all(out).map_err(io(out))?;
    let lock = RunLock::take(out)?;
    // Checked under the lock, so that no other process can start this run meanwhile.
    if files.checkpoint.exists() {
        return Err(run_state!("{} holds a run: pass --resume or choose another --out", out.display()));
    }
    write_atomic(&files.config, toml::to_string_pretty(&config).map_err(content(&files.config))?.as_bytes())?;
    for f in [&files.training, &files.epochs, &files.timings, &files.provenance] {
        let _ = fs::remove_file(f);
    }
    Ok((lock, State::new(config)?))
}

/// Trains `state` (opened by `open_run` or `new_run` for the run folder `out`)
/// to its last epoch or for `stop_after` epochs, checkpointing as it goes; `bar`
/// advances one step per epoch.
pub(crate) fn train_from(_held: &RunLock, out: &Path, stop_after: Option<u32>, mut state: State, bar: &EpochBar) -> Result<State> {
    let files = RunFiles::new(out);
    let total = state.config.epochs;
    let stop = stop_after.map_or(total, |n| (state.epoch + n).min(total));
    let earlier = read_provenance(&files)?.up_to(state.epoch);
    let mut stretch = Stretch::this_process(state.epoch);
    while state.epoch < stop {
        let out = run_epoch(&mut state)?;
        let summary = out.summary;
        append_csv(&files.training, &out.tasks)?;
        append_csv(&files.epochs, std::slice::from_ref(&summary))?;
        append_csv(&files.timings, std::slice::from_ref(&out.timing))?;
        bar.set_message(format!("return before {:8.2}  after {:8.2}", summary.mean_pre, summary.mean_post));
        bar.inc();
        if state.epoch.is_multiple_of(state.config.checkpoint_every.max(1)) || state.epoch == stop {
            // Provenance first: a kill between the two leaves it ahead of the
            // checkpoint, and the resume cuts it back (`Provenance::up_to`).
            stretch.to_epoch = state.epoch;
            write_json(&files.provenance, &earlier.with(&stretch))?;
            let checkpoint = Checkpoint { csv_lengths: Some(sync_csvs(&files)?), ..state.checkpoint()? };
            write_json(&files.checkpoint, &checkpoint)?;
            bar.log(&format!(
                "epoch {}/{total}: return before {:.2}, after {:.2}; checkpointed",
                state.epoch, summary.mean_pre, summary.mean_post
            ));
        }
    }
    training_figures(&files, &state.config)?;
    Ok(state)
}

/// The learning curve and the training samples (Fig. 5) of a run, from its CSVs.
pub fn training_figures(files: &RunFiles, config: &RunConfig) -> Result<()> {
    let title = format!("{}, {}, seed {}", config.env.label(), config.strategy.label(), config.seed);
    plots::learning_curve(&read_csv::<EpochRecord>(&files.epochs)?, &title, &files.curve)?;
    let space = Space::of(&config.engine_config()).map_err(engine("engine config"))?;
    let samples = read_csv::<TaskRecord>(&files.training)?;
    plots::training_samples(&samples, &space, &format!("Training tasks: {title}"), &files.samples)
}

/// Redraws a run's training figures.
pub fn plot(run: &Path) -> Result<()> {
    let _lock = RunLock::take(run)?;
    let files = RunFiles::new(run);
    training_figures(&files, &load_checkpoint(&files)?.config)
}
