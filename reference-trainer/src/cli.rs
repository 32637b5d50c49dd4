//! Layer 5, the `rmrl-gts` command line: its arguments, parsed by clap, and
//! each subcommand handed to the [`experiment`](crate::experiment) layer with
//! plain parameters. Nothing else is here.

use crate::algorithm::env::EnvKind;
use crate::error::{Result, invalid};
use crate::experiment::campaign::{self, Action, CampaignRequest, Stages};
use crate::experiment::evaluation::{self, EvalRequest};
use crate::experiment::run_dir::RunFiles;
use crate::experiment::training::{self, Overrides, TrainRequest};
use crate::experiment::verify;
use crate::numerics::simd::SimdPath;
use clap::{Args, Parser, Subcommand};
use rmrl_gts_core::{Interpolation, Named, Strategy, WeightMode};
use std::path::PathBuf;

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
    #[arg(long, value_parser = named::<Strategy>())]
    pub strategy: Option<Strategy>,
    /// How a bin's scores are weighted by epoch (default: paper).
    #[arg(long, value_parser = named::<WeightMode>())]
    pub weight_mode: Option<WeightMode>,
    /// How bins without records are filled (default: natural_spline, the paper's).
    #[arg(long, value_parser = named::<Interpolation>())]
    pub interpolation: Option<Interpolation>,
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

/// The values of one of the engine's enums by their names in the core's
/// table, each with its one-line summary in `--help`.
fn named<T: Named + Send + Sync>() -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(T::ALL.iter().map(|v| PossibleValue::new(v.name()).help(v.summary())))
        .map(|name| T::from_name(&name).expect("clap admits only the table's names"))
}

/// `rmrl-gts campaign`'s arguments.
#[derive(Args, Debug)]
pub struct CampaignArgs {
    /// The plan file (configs/paper/*.toml).
    pub plan: PathBuf,
    /// The campaign folder: runs/ARM/seedK, arms/, compare/, figures/, table.md.
    #[arg(long)]
    pub out: PathBuf,
    /// Print finished and remaining runs and the remaining compute, estimated
    /// from the epoch times measured so far; train nothing.
    #[arg(long, conflicts_with = "report_only")]
    pub status: bool,
    /// Aggregate the runs evaluated so far; train and evaluate nothing.
    #[arg(long)]
    pub report_only: bool,
    /// Train and evaluate only the arms of stages 0 to this one (default: every stage).
    #[arg(long, conflicts_with = "stage")]
    pub last_stage: Option<u32>,
    /// Train and evaluate only the arms of this stage (repeat for several), in
    /// any order of stages: `--stage 3` before stage 2 is done, say.
    #[arg(long)]
    pub stage: Vec<u32>,
    /// Print the plan's runs as JSON (name, stage, folder, epochs done and in all,
    /// state) for a scheduler that runs them elsewhere; train nothing.
    #[arg(long, conflicts_with_all = ["status", "report_only", "run"])]
    pub list: bool,
    /// Train (or resume) and evaluate this one run, ARM/seedK, and aggregate nothing:
    /// what a scheduler's task does (`python -m rmrl_gts.campaign`).
    #[arg(long, conflicts_with_all = ["status", "report_only"])]
    pub run: Option<String>,
}

impl TrainArgs {
    pub fn request(&self) -> TrainRequest {
        TrainRequest {
            out: self.out.clone(),
            config: self.config.clone(),
            resume: self.resume,
            overrides: Overrides {
                env: self.env,
                strategy: self.strategy,
                weight_mode: self.weight_mode,
                interpolation: self.interpolation,
                epochs: self.epochs,
                tasks: self.tasks,
                episodes: self.episodes,
                horizon: self.horizon,
                half_width: self.half_width,
                seed: self.seed,
                checkpoint_every: self.checkpoint_every,
            },
            stop_after: self.stop_after,
        }
    }
}

impl EvalArgs {
    pub fn request(&self) -> EvalRequest {
        EvalRequest {
            run: self.run.clone(),
            episodes: self.episodes,
            seed: self.seed,
            stride: self.stride,
            allow_unfinished: self.allow_unfinished,
        }
    }
}

impl CampaignArgs {
    pub fn request(&self) -> CampaignRequest {
        let action = if self.status {
            Action::Status
        } else if self.list {
            Action::List
        } else if let Some(name) = &self.run {
            Action::Run(name.clone())
        } else if self.report_only {
            Action::ReportOnly
        } else {
            Action::Train(Stages { last: self.last_stage, only: self.stage.clone() })
        };
        CampaignRequest { plan: self.plan.clone(), out: self.out.clone(), action }
    }
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    SimdPath::init()?;
    if let Some(note) = SimdPath::bits_warning() {
        eprintln!("{note}");
    }
    match cli.command {
        Command::Train(args) => {
            let state = training::train(&args.request())?;
            println!("trained {} epochs; results in {}", state.epoch, args.out.display());
        }
        Command::Eval(args) => {
            evaluation::eval(&args.request())?;
            let files = RunFiles::new(&args.run);
            println!("evaluation: {}, {} and its figure", files.eval.display(), files.summary.display());
        }
        Command::Compare(args) => {
            evaluation::compare(&args.runs, &args.out)?;
            println!("comparison: {}.png/.svg", args.out.display());
        }
        Command::Aggregate(args) => {
            evaluation::aggregate_runs(&args.runs, &args.out, None, args.allow_unfinished)?;
            println!("aggregate of {} runs in {}", args.runs.len(), args.out.display());
        }
        Command::Paired(args) => {
            print!("{}", evaluation::paired(&args.baseline, &args.candidate, &args.out)?.markdown());
        }
        Command::Campaign(args) => campaign::run(&args.request())?,
        Command::Verify(args) => {
            let verdict = verify::verify(&args.run, args.epochs)?;
            if verdict.difference.is_some() {
                return Err(invalid!("{}: {verdict}", args.run.display()));
            }
            println!("{}: {verdict}", args.run.display());
        }
        Command::Plot(args) => {
            training::plot(&args.run)?;
            println!("figures redrawn in {}", args.run.display());
        }
    }
    Ok(())
}
