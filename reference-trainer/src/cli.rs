//! The `rmrl-gts` command line: its subcommands, the run folder they share, and its files.

use crate::campaign::{self, CampaignArgs};
use crate::env::EnvKind;
use crate::eval::{EvalRecord, SeedBand, average_over_seeds, evaluate, navigation_summary, velocity_summary};
use crate::plots;
use crate::progress::EpochBar;
use crate::provenance::{Provenance, Stretch};
use crate::report;
use crate::run_config::{RunConfig, StrategyName, WeightName};
use crate::trainer::{Checkpoint, CsvLengths, EpochRecord, State, TaskRecord, run_epoch};
use clap::{Args, Parser, Subcommand};
use rmrl_gts_core::Space;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Parser, Debug)]
#[command(name = "rmrl-gts", version, about = "MAML-TRPO meta-training with RMRL-GTS curriculum task sampling")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Meta-train a policy; writes config, per-task and per-epoch CSVs, checkpoints and a learning curve.
    Train(TrainArgs),
    /// Evaluate a run's final policy on the paper's test tasks (SPEC §8).
    Eval(EvalArgs),
    /// Overlay the post-adaptation learning curves of several runs.
    Compare(CompareArgs),
    /// Average several evaluated runs (seeds) per task, then the paper's table metrics (SPEC §8).
    Aggregate(AggregateArgs),
    /// Redraw a run's training figures (learning curve, training samples) from its CSVs.
    Plot(PlotArgs),
    /// Compare two strategies over seeds, paired by seed: the paper's numbers beside
    /// ours, per-seed differences, sign agreement, 95% bootstrap interval, verdict (SPEC §8).
    Paired(PairedArgs),
    /// Run a paper experiment from its plan (configs/paper/*.toml): train and
    /// evaluate every missing or unfinished run (resuming each from its
    /// checkpoint), then aggregate: per-arm metrics, paired statistics, table.md, figures.
    Campaign(CampaignArgs),
    /// Re-train the first epochs of a run from its config.toml, in memory, and compare
    /// them with its training.csv and epochs.csv byte for byte (θ and the engine too
    /// when the whole run is replayed). Exits 1 at the first difference, naming it.
    Verify(VerifyArgs),
}

#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// The run folder written by `train` (only read).
    #[arg(long)]
    pub run: PathBuf,
    /// Epochs to re-train from the start (default: every recorded epoch).
    #[arg(long)]
    pub epochs: Option<u32>,
}

#[derive(Args, Debug)]
pub struct PairedArgs {
    /// Evaluated runs of the baseline strategy (MAML: uniform), one per seed.
    #[arg(long, num_args = 1.., required = true)]
    pub baseline: Vec<PathBuf>,
    /// Evaluated runs of the candidate strategy, with the same seeds.
    #[arg(long, num_args = 1.., required = true)]
    pub candidate: Vec<PathBuf>,
    /// Output folder: paired.json and paired.md.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// The run folder written by `train`.
    #[arg(long)]
    pub run: PathBuf,
}

#[derive(Args, Debug)]
pub struct AggregateArgs {
    /// Evaluated run folders (same benchmark and test tasks), one per seed.
    #[arg(long, num_args = 1.., required = true)]
    pub runs: Vec<PathBuf>,
    /// Output folder: aggregate.csv, summary.json and the figure.
    #[arg(long)]
    pub out: PathBuf,
    /// Aggregate runs that have not trained all their epochs too (their current policies).
    #[arg(long)]
    pub allow_unfinished: bool,
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Run folders written by `train`.
    #[arg(long, num_args = 1.., required = true)]
    pub runs: Vec<PathBuf>,
    /// Output stem: writes STEM.png and STEM.svg.
    #[arg(long)]
    pub out: PathBuf,
}

/// Every option overrides the config file, which overrides SPEC §7's defaults.
#[derive(Args, Debug, Default)]
pub struct TrainArgs {
    /// Output folder of the run.
    #[arg(long)]
    pub out: PathBuf,
    /// A TOML file with any RunConfig fields.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Continue the run in --out from its last checkpoint.
    #[arg(long)]
    pub resume: bool,
    /// The benchmark (default: navigation).
    #[arg(long, value_enum)]
    pub env: Option<EnvKind>,
    /// How each epoch's tasks are drawn (default: rmrl_gts).
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyName>,
    /// How a bin's scores are weighted by epoch (default: paper).
    #[arg(long, value_enum)]
    pub weight_mode: Option<WeightName>,
    /// N_epoch.
    #[arg(long)]
    pub epochs: Option<u32>,
    /// Tasks per epoch.
    #[arg(long)]
    pub tasks: Option<u32>,
    /// Episodes per task and phase (N_samples).
    #[arg(long)]
    pub episodes: Option<usize>,
    /// Steps per episode (H).
    #[arg(long)]
    pub horizon: Option<usize>,
    /// L of the training box [−L, L]² (navigation) or the top velocity.
    #[arg(long)]
    pub half_width: Option<f64>,
    /// Seed of every random stream of the run (the engine's included).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Epochs between checkpoints (and after the last epoch).
    #[arg(long)]
    pub checkpoint_every: Option<u32>,
    /// Stop after this many epochs in this invocation (the schedule still spans --epochs).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub stop_after: Option<u32>,
}

#[derive(Args, Debug)]
pub struct EvalArgs {
    /// The run folder written by `train`.
    #[arg(long)]
    pub run: PathBuf,
    /// Episodes per test task and phase (default: the run's).
    #[arg(long)]
    pub episodes: Option<usize>,
    /// Seed of the evaluation's random streams (default: the run's training seed,
    /// so every strategy trained with one seed is evaluated on the same streams, SPEC §8).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Evaluate every k-th test task only (1: the full SPEC §8 set).
    #[arg(long, default_value_t = 1)]
    pub stride: usize,
    /// Evaluate a run that has not trained all its epochs (its current policy).
    #[arg(long)]
    pub allow_unfinished: bool,
}

pub type CliResult<T> = Result<T, String>;

pub(crate) fn io<E: std::fmt::Display>(what: &Path) -> impl Fn(E) -> String + '_ {
    move |e| format!("{}: {e}", what.display())
}

pub fn resolve_config(args: &TrainArgs) -> CliResult<RunConfig> {
    let base = match &args.config {
        Some(path) => read_config(path)?,
        None => RunConfig::for_env(args.env.unwrap_or(EnvKind::Navigation)),
    };
    let config = with_options(args, base);
    config.validate()?;
    Ok(config)
}

pub(crate) fn read_config(path: &Path) -> CliResult<RunConfig> {
    RunConfig::from_toml(&fs::read_to_string(path).map_err(io(path))?).map_err(io(path))
}

/// `base` with the options given on the command line put over it.
fn with_options(args: &TrainArgs, mut c: RunConfig) -> RunConfig {
    macro_rules! set {
        ($($field:ident),*) => { $(if let Some(v) = args.$field.clone() { c.$field = v; })* };
    }
    set!(env, strategy, weight_mode, epochs, tasks, episodes, horizon, half_width, seed, checkpoint_every);
    c
}

/// A resumed run keeps its configuration: `--config` and every option given
/// must agree with the checkpoint's, and the refusal names what differs.
fn check_resume_options(args: &TrainArgs, run: &RunConfig) -> CliResult<()> {
    let base = match &args.config {
        Some(path) => read_config(path)?,
        None => run.clone(),
    };
    let asked = with_options(args, base);
    if &asked == run {
        return Ok(());
    }
    Err(format!("--resume keeps the run's configuration, and these differ from it: {}", differing_fields(&asked, run)))
}

/// Writes a file so that a kill or a full disk at any moment leaves either
/// the old file or the new one whole: a temporary file in the same folder,
/// fsync, rename over the target, fsync of the folder.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> CliResult<()> {
    // Named by process, so concurrent writers of one file (tasks of one campaign) never share it.
    let mut temporary = path.as_os_str().to_owned();
    temporary.push(format!(".{}.tmp", std::process::id()));
    let temporary = PathBuf::from(temporary);
    let mut file = fs::File::create(&temporary).map_err(io(&temporary))?;
    file.write_all(bytes).map_err(io(&temporary))?;
    file.sync_all().map_err(io(&temporary))?;
    fs::rename(&temporary, path).map_err(io(path))?;
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    fs::File::open(folder).and_then(|f| f.sync_all()).map_err(io(folder))
}

pub(crate) fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> CliResult<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(io(path))?;
    }
    write_atomic(path, &w.into_inner().map_err(|e| format!("{}: {e}", path.display()))?)
}

pub(crate) fn read_csv<T: DeserializeOwned>(path: &Path) -> CliResult<Vec<T>> {
    csv::Reader::from_path(path).map_err(io(path))?.deserialize().collect::<Result<_, _>>().map_err(io(path))
}

fn append_csv<T: Serialize>(path: &Path, rows: &[T]) -> CliResult<()> {
    let fresh = !path.exists();
    let file = fs::OpenOptions::new().create(true).append(true).open(path).map_err(io(path))?;
    let mut w = csv::WriterBuilder::new().has_headers(fresh).from_writer(file);
    for r in rows {
        w.serialize(r).map_err(io(path))?;
    }
    w.flush().map_err(io(path))
}

pub(crate) fn write_json<T: Serialize>(path: &Path, value: &T) -> CliResult<()> {
    write_atomic(path, serde_json::to_string_pretty(value).map_err(io(path))?.as_bytes())
}

/// Makes the CSVs durable and returns their lengths, for the checkpoint that follows.
fn sync_csvs(files: &RunFiles) -> CliResult<CsvLengths> {
    let length = |path: &Path| -> CliResult<u64> {
        let file = fs::File::open(path).map_err(io(path))?;
        file.sync_all().map_err(io(path))?;
        Ok(file.metadata().map_err(io(path))?.len())
    };
    Ok(CsvLengths { training: length(&files.training)?, epochs: length(&files.epochs)?, timings: Some(length(&files.timings)?) })
}

/// Cuts each CSV back to the length its checkpoint records: rows of epochs
/// after the checkpoint, and a row torn by a kill, go; the checkpointed
/// history stays as it was written.
fn truncate_csvs(files: &RunFiles, lengths: CsvLengths) -> CliResult<()> {
    let timings = lengths.timings.ok_or_else(|| {
        format!(
            "{}: written before timings left epochs.csv: run `python3 scripts/migrate-run.py {}` once, then resume",
            files.checkpoint.display(),
            files.checkpoint.parent().map_or(Path::new("."), |p| p).display()
        )
    })?;
    for (path, recorded) in [(&files.training, lengths.training), (&files.epochs, lengths.epochs), (&files.timings, timings)] {
        let file = fs::OpenOptions::new().write(true).open(path).map_err(io(path))?;
        let found = file.metadata().map_err(io(path))?.len();
        if found < recorded {
            return Err(format!(
                "{}: {found} bytes, but its checkpoint records {recorded}: rows of checkpointed epochs are lost",
                path.display()
            ));
        }
        file.set_len(recorded).map_err(io(path))?;
        file.sync_all().map_err(io(path))?;
    }
    Ok(())
}

/// The files of a run folder.
pub struct RunFiles {
    pub config: PathBuf,
    pub checkpoint: PathBuf,
    pub training: PathBuf,
    pub epochs: PathBuf,
    pub timings: PathBuf,
    pub provenance: PathBuf,
    pub curve: PathBuf,
    pub eval: PathBuf,
    pub summary: PathBuf,
    pub heatmap: PathBuf,
    pub scores: PathBuf,
    pub samples: PathBuf,
}

impl RunFiles {
    pub fn new(dir: &Path) -> Self {
        RunFiles {
            config: dir.join("config.toml"),
            checkpoint: dir.join("checkpoint.json"),
            training: dir.join("training.csv"),
            epochs: dir.join("epochs.csv"),
            timings: dir.join("timings.csv"),
            provenance: dir.join("provenance.json"),
            curve: dir.join("learning_curve"),
            eval: dir.join("eval.csv"),
            summary: dir.join("summary.json"),
            heatmap: dir.join("heatmap"),
            scores: dir.join("scores"),
            samples: dir.join("training_samples"),
        }
    }
}

/// A run's checkpoint, its config and θ checked; `eval` and the reports need
/// only those, so they read a checkpoint of any engine version.
pub(crate) fn load_checkpoint(files: &RunFiles) -> CliResult<Checkpoint> {
    let checkpoint = parse_checkpoint(files)?;
    checkpoint.validate().map_err(|e| format!("{}: {e}", files.checkpoint.display()))?;
    Ok(checkpoint)
}

fn parse_checkpoint(files: &RunFiles) -> CliResult<Checkpoint> {
    let text = fs::read_to_string(&files.checkpoint).map_err(io(&files.checkpoint))?;
    serde_json::from_str(&text).map_err(io(&files.checkpoint))
}

/// A run folder held for writing. Every command that writes a run (train, eval,
/// plot, a campaign's run) holds it, so a second process on the same run (a
/// campaign started twice, a cluster's retry beside a task it lost sight of) is
/// refused instead of interleaving its rows and checkpoints with the first's.
/// It is flock(2) on the folder itself: no lock file to leave behind or commit,
/// and the kernel lets go when the process ends, however it ends. Where the file
/// system has no flock, the run goes on unguarded, with a warning.
pub(crate) struct RunLock {
    _folder: fs::File,
}

impl RunLock {
    /// Locks the existing run folder `dir`, or says who holds it.
    pub(crate) fn take(dir: &Path) -> CliResult<RunLock> {
        let folder = fs::File::open(dir).map_err(io(dir))?;
        match folder.try_lock() {
            Ok(()) => {
                remove_stale_temporaries(dir);
                Ok(RunLock { _folder: folder })
            }
            Err(fs::TryLockError::WouldBlock) => Err(format!(
                "{}: another rmrl-gts process is writing this run (train, eval, plot or campaign): let it end or stop it first",
                dir.display()
            )),
            // A file system without flock (some cluster mounts) must not stop the run:
            // nothing else can fail a non-blocking flock on an open folder.
            Err(fs::TryLockError::Error(e)) => {
                eprintln!("warning: {}: the run folder cannot be locked ({e}): make sure no other process writes it", dir.display());
                Ok(RunLock { _folder: folder })
            }
        }
    }
}

/// Removes `NAME.PID.tmp` files in `dir` that `write_atomic` left behind when its
/// process died (killed, or its disk full) before the rename. Only under the
/// run's lock, and only where no process PID is alive, so no live writer's
/// temporary is touched.
fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(stem) = name.to_str().and_then(|n| n.strip_suffix(".tmp")) else { continue };
        let Some(pid) = stem.rsplit_once('.').and_then(|(_, pid)| pid.parse::<u32>().ok()) else { continue };
        if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// Trains; returns the final state.
pub fn train(args: &TrainArgs) -> CliResult<State> {
    let (lock, state) = open_run(args)?;
    let bar = EpochBar::new(u64::from(state.config.epochs), u64::from(state.epoch), "epochs")?;
    let state = train_from(&lock, args, state, &bar)?;
    bar.finish();
    Ok(state)
}

/// The run `args` asks for, locked: its checkpoint with `--resume` (checked
/// against the options and with its CSVs cut back to it), else a fresh run folder.
pub(crate) fn open_run(args: &TrainArgs) -> CliResult<(RunLock, State)> {
    if !args.resume {
        return new_run(&args.out, resolve_config(args)?);
    }
    let lock = RunLock::take(&args.out)?;
    let files = RunFiles::new(&args.out);
    let state = load_checkpoint(&files)?;
    let on_disk = read_config(&files.config)?;
    if on_disk != state.config {
        return Err(format!("config.toml differs from the checkpoint's config in: {}", differing_fields(&on_disk, &state.config)));
    }
    check_resume_options(args, &state.config)?;
    // Rows written after the checkpoint go: those epochs are re-run identically.
    let lengths = state
        .csv_lengths
        .ok_or_else(|| format!("{}: written by an older trainer (no CSV lengths): train the run afresh", files.checkpoint.display()))?;
    let (epoch, tasks) = (u64::from(state.epoch), u64::from(state.config.tasks));
    let state = State::resume(state).map_err(|e| format!("{}: {e}", files.checkpoint.display()))?;
    truncate_csvs(&files, lengths)?;
    // The CSVs up to the recorded lengths must hold exactly the checkpoint's epochs.
    for (path, expected) in [(&files.epochs, epoch), (&files.timings, epoch), (&files.training, epoch * tasks)] {
        let found = data_rows(path)?;
        if found != expected {
            return Err(format!(
                "{}: {found} rows up to the length the checkpoint records, but its epoch {epoch} needs {expected}: the checkpoint does not belong to these files",
                path.display()
            ));
        }
    }
    Ok((lock, state))
}

/// A fresh run of `config` in the folder `out`, which must hold no checkpoint; locked.
pub(crate) fn new_run(out: &Path, config: RunConfig) -> CliResult<(RunLock, State)> {
    let files = RunFiles::new(out);
    config.validate()?;
    fs::create_dir_all(out).map_err(io(out))?;
    let lock = RunLock::take(out)?;
    // Checked under the lock, so that no other process can start this run meanwhile.
    if files.checkpoint.exists() {
        return Err(format!("{} holds a run: pass --resume or choose another --out", out.display()));
    }
    write_atomic(&files.config, toml::to_string_pretty(&config).map_err(io(&files.config))?.as_bytes())?;
    for f in [&files.training, &files.epochs, &files.timings, &files.provenance] {
        let _ = fs::remove_file(f);
    }
    Ok((lock, State::new(config)?))
}

/// Trains `state` (opened by `open_run` for `args`) to its last epoch or
/// `--stop-after`, checkpointing as it goes; `bar` advances one step per epoch.
pub(crate) fn train_from(_held: &RunLock, args: &TrainArgs, mut state: State, bar: &EpochBar) -> CliResult<State> {
    let files = RunFiles::new(&args.out);
    let total = state.config.epochs;
    let stop = args.stop_after.map_or(total, |n| (state.epoch + n).min(total));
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

/// A run that has trained every epoch of its schedule, or why not.
fn finished(files: &RunFiles, checkpoint: &Checkpoint) -> CliResult<()> {
    if checkpoint.epoch < checkpoint.config.epochs {
        return Err(format!(
            "{}: trained {} of {} epochs: finish it (train --resume) or pass --allow-unfinished to use its current policy",
            files.checkpoint.parent().unwrap_or(Path::new(".")).display(),
            checkpoint.epoch,
            checkpoint.config.epochs
        ));
    }
    Ok(())
}

/// The fields where two configurations differ, as "field (a against b)".
fn differing_fields(asked: &RunConfig, run: &RunConfig) -> String {
    let table = |c: &RunConfig| toml::Table::try_from(c).unwrap_or_default();
    let (asked, run) = (table(asked), table(run));
    run.iter()
        .filter(|(k, v)| asked.get(*k) != Some(v))
        .map(|(k, v)| format!("{k} ({} against the run's {v})", asked.get(k).map_or_else(String::new, |a| a.to_string())))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The lines of a CSV file after its header (a file torn mid-row counts its torn row).
fn data_rows(path: &Path) -> CliResult<u64> {
    let text = fs::read(path).map_err(io(path))?;
    Ok(text.split(|&b| b == b'\n').filter(|l| !l.is_empty()).count().saturating_sub(1) as u64)
}

/// A run's provenance.json (none yet: no stretches).
pub(crate) fn read_provenance(files: &RunFiles) -> CliResult<Provenance> {
    if !files.provenance.exists() {
        return Ok(Provenance::default());
    }
    let text = fs::read_to_string(&files.provenance).map_err(io(&files.provenance))?;
    let p: Provenance = serde_json::from_str(&text).map_err(io(&files.provenance))?;
    p.validate().map_err(io(&files.provenance))?;
    Ok(p)
}

/// The learning curve and the training samples (Fig. 5) of a run, from its CSVs.
pub(crate) fn training_figures(files: &RunFiles, config: &RunConfig) -> CliResult<()> {
    let title = format!("{}, {}, seed {}", config.env.label(), config.strategy.label(), config.seed);
    plots::learning_curve(&read_csv::<EpochRecord>(&files.epochs)?, &title, &files.curve)?;
    let space = Space::of(&config.engine_config()).map_err(|e| format!("engine config: {e}"))?;
    let samples = read_csv::<TaskRecord>(&files.training)?;
    plots::training_samples(&samples, &space, &format!("Training tasks: {title}"), &files.samples)
}

/// Redraws a run's training figures.
pub fn plot(args: &PlotArgs) -> CliResult<()> {
    let _lock = RunLock::take(&args.run)?;
    let files = RunFiles::new(&args.run);
    training_figures(&files, &load_checkpoint(&files)?.config)
}

/// Evaluates a run's final policy; returns the records.
pub fn eval(args: &EvalArgs) -> CliResult<Vec<EvalRecord>> {
    eval_held(&RunLock::take(&args.run)?, args)
}

/// `eval` of a run this process holds.
pub(crate) fn eval_held(_held: &RunLock, args: &EvalArgs) -> CliResult<Vec<EvalRecord>> {
    let files = RunFiles::new(&args.run);
    let state = load_checkpoint(&files)?;
    let config = &state.config;
    if !args.allow_unfinished {
        finished(&files, &state)?;
    }
    let tasks: Vec<_> = config.env.test_tasks().into_iter().step_by(args.stride.max(1)).collect();
    let seed = args.seed.unwrap_or(config.seed);
    if args.episodes == Some(0) {
        return Err("--episodes must be at least 1".into());
    }
    let records = evaluate(config, &state.theta, &tasks, args.episodes.unwrap_or(config.episodes), seed)?;
    write_csv(&files.eval, &records)?;
    match config.env {
        // summary.json comes last: a run that has one is evaluated, its figure included.
        EnvKind::Navigation => {
            let summary = navigation_summary(&records, config.half_width);
            let title = format!("{}, L = {}, after adaptation (mean {:.2})", config.strategy.label(), config.half_width, summary.mean_post);
            plots::navigation_heatmap(&records, config.half_width, &title, &files.heatmap)?;
            write_json(&files.summary, &summary)?;
        }
        _ => {
            let title = format!("{}, {}, seed {}", config.env.label(), config.strategy.label(), config.seed);
            plots::velocity_scores(&records, config.half_width, &title, &files.scores)?;
            write_json(&files.summary, &velocity_summary(&records))?;
        }
    }
    Ok(records)
}

/// Overlays the runs' post-adaptation learning curves, labelled by strategy.
pub fn compare(args: &CompareArgs) -> CliResult<()> {
    let mut series = Vec::new();
    for dir in &args.runs {
        let files = RunFiles::new(dir);
        let state = load_checkpoint(&files)?;
        let epochs: Vec<EpochRecord> = read_csv(&files.epochs)?;
        series.push((format!("{}, seed {}", state.config.strategy.label(), state.config.seed), epochs));
    }
    plots::compare_curves(&series, "Mean return after adaptation", &args.out)
}

/// Averages evaluated runs per task and computes the paper's metrics on the mean.
pub fn aggregate(args: &AggregateArgs) -> CliResult<()> {
    aggregate_runs(&args.runs, &args.out, None, args.allow_unfinished)
}

/// `aggregate` of `runs` into `out`; `label` names them in the figure (default: their strategy).
pub(crate) fn aggregate_runs(runs: &[PathBuf], out: &Path, label: Option<&str>, allow_unfinished: bool) -> CliResult<()> {
    let mut evals = Vec::new();
    let mut configs = Vec::new();
    for dir in runs {
        let files = RunFiles::new(dir);
        let checkpoint = load_checkpoint(&files)?;
        if !allow_unfinished {
            finished(&files, &checkpoint)?;
        }
        configs.push(checkpoint.config);
        let records = read_csv::<EvalRecord>(&files.eval)?;
        // Checked before anything is written: a NaN would leave a half-written aggregate.
        if let Some(row) = records.iter().position(|r| ![r.task_x, r.task_y, r.pre, r.post].iter().all(|x| x.is_finite())) {
            return Err(format!("{}: row {} holds a value that is not finite", files.eval.display(), row + 1));
        }
        evals.push(records);
    }
    let config = &configs[0];
    if configs
        .iter()
        .any(|c| (c.env, c.strategy, c.epochs, c.half_width) != (config.env, config.strategy, config.epochs, config.half_width))
    {
        return Err("aggregate runs of one benchmark, strategy, N_epoch and training box".into());
    }
    let band = average_over_seeds(&evals)?;
    let mean: Vec<EvalRecord> = band.iter().map(SeedBand::mean).collect();
    fs::create_dir_all(out).map_err(io(out))?;
    let files = RunFiles::new(out);
    write_csv(&out.join("aggregate.csv"), &band)?;
    let title = format!("{}, {}, {}", config.env.label(), label.unwrap_or(config.strategy.label()), plots::seeds(configs.len()));
    match config.env {
        EnvKind::Navigation => {
            write_json(&files.summary, &navigation_summary(&mean, config.half_width))?;
            plots::navigation_heatmap(&mean, config.half_width, &title, &files.heatmap)
        }
        _ => {
            write_json(&files.summary, &velocity_summary(&mean))?;
            plots::velocity_band(&band, config.half_width, &title, &files.scores)
        }
    }
}

/// Compares two strategies' evaluated runs over seeds; returns the report.
pub fn paired(args: &PairedArgs) -> CliResult<report::Report> {
    let load = |dirs: &[PathBuf]| -> CliResult<report::Runs> {
        dirs.iter()
            .map(|dir| {
                let files = RunFiles::new(dir);
                Ok((load_checkpoint(&files)?.config, read_csv::<EvalRecord>(&files.eval)?))
            })
            .collect()
    };
    let report = report::compare(load(&args.baseline)?, load(&args.candidate)?)?;
    fs::create_dir_all(&args.out).map_err(io(&args.out))?;
    write_json(&args.out.join("paired.json"), &report)?;
    write_atomic(&args.out.join("paired.md"), report.markdown().as_bytes())?;
    Ok(report)
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> CliResult<()> {
    crate::simd::SimdPath::init()?;
    if let Some(note) = crate::simd::SimdPath::bits_warning() {
        eprintln!("{note}");
    }
    match cli.command {
        Command::Train(args) => {
            let state = train(&args)?;
            println!("trained {} epochs; results in {}", state.epoch, args.out.display());
        }
        Command::Eval(args) => {
            eval(&args)?;
            let files = RunFiles::new(&args.run);
            println!("evaluation: {}, {} and its figure", files.eval.display(), files.summary.display());
        }
        Command::Compare(args) => {
            compare(&args)?;
            println!("comparison: {}.png/.svg", args.out.display());
        }
        Command::Aggregate(args) => {
            aggregate(&args)?;
            println!("aggregate of {} runs in {}", args.runs.len(), args.out.display());
        }
        Command::Paired(args) => {
            print!("{}", paired(&args)?.markdown());
        }
        Command::Campaign(args) => campaign::run(&args)?,
        Command::Verify(args) => {
            let verdict = crate::verify::verify(&args.run, args.epochs)?;
            if verdict.difference.is_some() {
                return Err(format!("{}: {verdict}", args.run.display()));
            }
            println!("{}: {verdict}", args.run.display());
        }
        Command::Plot(args) => {
            plot(&args)?;
            println!("figures redrawn in {}", args.run.display());
        }
    }
    Ok(())
}
