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

use crate::cli::{
    self, CliResult, EvalArgs, RunFiles, RunLock, TrainArgs, aggregate_runs, io, load_checkpoint, read_csv, training_figures, write_atomic,
    write_json,
};
use crate::eval::{CurvePoint, EvalRecord, difficulty_curve};
use crate::plots;
use crate::progress::EpochBar;
use crate::report::{self, named_metrics};
use crate::run_config::RunConfig;
use crate::trainer::{EpochRecord, EpochTiming};
use clap::Args;
use rmrl_gts_core::Space;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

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

/// A plan file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// What the experiment is, in one line.
    pub title: String,
    /// The paper's claim this experiment tests, in its words; table.md quotes it.
    #[serde(default)]
    pub claim: String,
    pub seeds: Vec<u64>,
    /// RunConfig fields every arm shares, over SPEC §7's defaults for their `env`.
    #[serde(default)]
    pub base: toml::Table,
    #[serde(rename = "arm")]
    pub arms: Vec<Arm>,
    #[serde(default, rename = "compare")]
    pub comparisons: Vec<Comparison>,
    #[serde(default, rename = "figure")]
    pub figures: Vec<Figure>,
}

/// One setting of the experiment, run once per seed.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arm {
    /// Its folder name (letters, digits, `_`, `-`, `.`).
    pub name: String,
    /// How tables and figures name it (default: its strategy's label).
    pub label: Option<String>,
    /// Runs go by (stage, seed, plan order): a later stage starts when every
    /// run of the earlier ones is done, and within a stage every arm of a seed
    /// is done before the next seed, so a partial campaign is paired by seed.
    #[serde(default)]
    pub stage: u32,
    /// RunConfig fields over the plan's `base` (not `seed`: the plan's seeds are).
    #[serde(default)]
    pub config: toml::Table,
}

/// A paired comparison of two arms over the seeds both have evaluated.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Comparison {
    pub baseline: String,
    pub candidate: String,
}

/// A figure of the plan beyond each arm's own (its scores before and after
/// adaptation with a seed band, or its seed-averaged heat map: Figs. 4, 10).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
pub enum Figure {
    /// The training samples of one seed's run of each arm (Fig. 5).
    Samples { name: String, seed: u64, arms: Vec<String> },
    /// The arms' seed-mean scores after adaptation against task difficulty, with seed bands (Figs. 6–8).
    Overlay { name: String, title: String, arms: Vec<String> },
    /// Seed-mean scores at the tasks of difficulty `at` against the arms' N_epoch, per strategy (Fig. 9).
    Epochs { name: String, title: String, arms: Vec<String>, at: Vec<f64> },
    /// The arms' training return after adaptation (epochs.csv) against the epoch,
    /// seed mean and range, with where its running mean peaks and how far it falls after.
    Training { name: String, title: String, arms: Vec<String> },
}

impl Figure {
    fn name(&self) -> &str {
        match self {
            Figure::Samples { name, .. } | Figure::Overlay { name, .. } | Figure::Epochs { name, .. } | Figure::Training { name, .. } => {
                name
            }
        }
    }

    fn arms(&self) -> &[String] {
        match self {
            Figure::Samples { arms, .. } | Figure::Overlay { arms, .. } | Figure::Epochs { arms, .. } | Figure::Training { arms, .. } => {
                arms
            }
        }
    }
}

/// One run of the plan: an arm at a seed.
#[derive(Debug)]
pub struct PlannedRun {
    pub arm: usize,
    pub config: RunConfig,
    pub dir: PathBuf,
}

impl PlannedRun {
    fn name(&self, plan: &Plan) -> String {
        format!("{}/seed{}", plan.arms[self.arm].name, self.config.seed)
    }
}

fn folder_safe(name: &str) -> bool {
    !name.is_empty() && name != "." && name != ".." && name.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
}

/// `over` put over `base`, one level of sub-tables deep (as config files merge).
fn merged(base: &toml::Table, over: &toml::Table) -> toml::Table {
    let mut table = base.clone();
    for (key, value) in over {
        match (table.get_mut(key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => b.extend(o.clone()),
            _ => {
                table.insert(key.clone(), value.clone());
            }
        }
    }
    table
}

impl Plan {
    pub fn read(path: &Path) -> CliResult<Plan> {
        let text = fs::read_to_string(path).map_err(io(path))?;
        Plan::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Parses and checks a plan: every arm's config valid at every seed, one
    /// benchmark, names that are folders, references to arms that exist.
    pub fn parse(text: &str) -> Result<Plan, String> {
        let plan: Plan = toml::from_str(text).map_err(|e| e.to_string())?;
        if plan.seeds.is_empty() || plan.arms.is_empty() {
            return Err("a plan needs at least one seed and one [[arm]]".into());
        }
        let mut seeds = plan.seeds.clone();
        seeds.sort_unstable();
        if seeds.windows(2).any(|w| w[0] == w[1]) {
            return Err("the plan's seeds must be distinct".into());
        }
        for (i, arm) in plan.arms.iter().enumerate() {
            if !folder_safe(&arm.name) {
                return Err(format!("arm name {:?}: use letters, digits, '_', '-' and '.'", arm.name));
            }
            if plan.arms[..i].iter().any(|a| a.name == arm.name) {
                return Err(format!("two arms are named {:?}", arm.name));
            }
        }
        if plan.base.contains_key("seed") || plan.arms.iter().any(|a| a.config.contains_key("seed")) {
            return Err("`seed` is set by the plan's `seeds`, not in a config table".into());
        }
        let configs = plan.arms.iter().map(|arm| plan.config(arm, plan.seeds[0])).collect::<Result<Vec<_>, _>>()?;
        if configs.iter().any(|c| c.env != configs[0].env) {
            return Err("a plan is one benchmark: every arm must have the same env".into());
        }
        for c in &plan.comparisons {
            let (b, k) = (plan.arm_index(&c.baseline)?, plan.arm_index(&c.candidate)?);
            let setting = |c: &RunConfig| (c.epochs, c.half_width);
            if b == k || setting(&configs[b]) != setting(&configs[k]) {
                return Err(format!("compare {} against {}: two arms of one N_epoch and training box", c.candidate, c.baseline));
            }
        }
        for (i, figure) in plan.figures.iter().enumerate() {
            if !folder_safe(figure.name()) || plan.figures[..i].iter().any(|f| f.name() == figure.name()) {
                return Err(format!("figure name {:?}: distinct names of letters, digits, '_', '-' and '.'", figure.name()));
            }
            if figure.arms().is_empty() {
                return Err(format!("figure {}: name at least one arm", figure.name()));
            }
            for arm in figure.arms() {
                plan.arm_index(arm)?;
            }
            match figure {
                Figure::Samples { seed, name, .. } if !plan.seeds.contains(seed) => {
                    return Err(format!("figure {name}: seed {seed} is not one of the plan's"));
                }
                Figure::Epochs { at, name, .. } if at.is_empty() => return Err(format!("figure {name}: `at` names no task")),
                _ => {}
            }
        }
        Ok(plan)
    }

    fn arm_index(&self, name: &str) -> Result<usize, String> {
        self.arms.iter().position(|a| a.name == name).ok_or_else(|| format!("no arm is named {name:?}"))
    }

    /// The run config of `arm` at `seed`: SPEC §7's defaults, the plan's base, the arm's config.
    fn config(&self, arm: &Arm, seed: u64) -> Result<RunConfig, String> {
        let mut table = merged(&self.base, &arm.config);
        table.insert("seed".into(), toml::Value::Integer(i64::try_from(seed).map_err(|_| format!("seed {seed} is too large"))?));
        let text = toml::to_string(&table).map_err(|e| e.to_string())?;
        let config = RunConfig::from_toml(&text).map_err(|e| format!("arm {}: {e}", arm.name))?;
        config.validate().map_err(|e| format!("arm {}: {e}", arm.name))?;
        Ok(config)
    }

    fn label(&self, arm: usize) -> String {
        let a = &self.arms[arm];
        a.label.clone().unwrap_or_else(|| self.config(a, self.seeds[0]).map_or_else(|_| a.name.clone(), |c| c.strategy.label().into()))
    }

    /// Every run, in the order a campaign trains them.
    pub fn expand(&self, out: &Path) -> CliResult<Vec<PlannedRun>> {
        let mut order: Vec<(u32, usize, usize)> = Vec::new();
        for (a, arm) in self.arms.iter().enumerate() {
            for s in 0..self.seeds.len() {
                order.push((arm.stage, s, a));
            }
        }
        order.sort_unstable();
        order
            .into_iter()
            .map(|(_, s, a)| {
                let arm = &self.arms[a];
                let seed = self.seeds[s];
                Ok(PlannedRun {
                    arm: a,
                    config: self.config(arm, seed)?,
                    dir: out.join("runs").join(&arm.name).join(format!("seed{seed}")),
                })
            })
            .collect()
    }
}

/// How far a run folder is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Progress {
    /// Epochs done by its last checkpoint (0: none yet).
    Training(u32),
    Trained,
    Evaluated,
}

fn progress(run: &PlannedRun, plan: &Plan) -> CliResult<Progress> {
    let files = RunFiles::new(&run.dir);
    if !files.checkpoint.exists() {
        return Ok(Progress::Training(0));
    }
    let checkpoint = load_checkpoint(&files)?;
    if checkpoint.config != run.config {
        return Err(format!(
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

fn epochs_done(p: Progress, config: &RunConfig) -> u32 {
    match p {
        Progress::Training(done) => done,
        _ => config.epochs,
    }
}

/// Runs `rmrl-gts campaign`.
pub fn run(args: &CampaignArgs) -> CliResult<()> {
    let plan = Plan::read(&args.plan)?;
    let runs = plan.expand(&args.out)?;
    let found = runs.iter().map(|r| progress(r, &plan)).collect::<CliResult<Vec<_>>>()?;
    if args.status {
        print!("{}", status(&plan, &runs, &found)?);
        return Ok(());
    }
    if args.list {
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
        println!("{}", serde_json::to_string_pretty(&listed).map_err(|e| e.to_string())?);
        return Ok(());
    }
    if let Some(name) = &args.run {
        let index = runs.iter().position(|r| r.name(&plan) == *name).ok_or_else(|| format!("the plan has no run {name:?} (ARM/seedK)"))?;
        train_and_evaluate(&plan, &[&runs[index]], &found[index..=index])?;
        println!("run {name} trained and evaluated in {}", runs[index].dir.display());
        return Ok(());
    }
    fs::create_dir_all(&args.out).map_err(io(&args.out))?;
    // The plan that made these results, beside them.
    write_atomic(&args.out.join("plan.toml"), fs::read(&args.plan).map_err(io(&args.plan))?.as_slice())?;
    if !args.report_only {
        let chosen = |r: &&PlannedRun| {
            let stage = plan.arms[r.arm].stage;
            args.last_stage.is_none_or(|last| stage <= last) && (args.stage.is_empty() || args.stage.contains(&stage))
        };
        let (runs, found): (Vec<&PlannedRun>, Vec<Progress>) = runs.iter().zip(found).filter(|(r, _)| chosen(r)).unzip();
        train_and_evaluate(&plan, &runs, &found)?;
    }
    let table = report(&plan, &runs, &args.out)?;
    println!("{table}");
    println!("campaign results in {}", args.out.display());
    Ok(())
}

fn train_and_evaluate(plan: &Plan, runs: &[&PlannedRun], found: &[Progress]) -> CliResult<()> {
    let total: u64 = runs.iter().map(|r| u64::from(r.config.epochs)).sum();
    let done: u64 = runs.iter().zip(found).map(|(r, &p)| u64::from(epochs_done(p, &r.config))).sum();
    let bar = EpochBar::new(total, done, "epochs of the campaign")?;
    for (run, &p) in runs.iter().zip(found) {
        bar.set_prefix(run.name(plan));
        let files = RunFiles::new(&run.dir);
        let lock = match p {
            Progress::Training(done) => {
                let args = TrainArgs { out: run.dir.clone(), resume: done > 0, ..Default::default() };
                let (lock, state) = if done > 0 { cli::open_run(&args)? } else { cli::new_run(&run.dir, run.config.clone())? };
                let _ = fs::remove_file(&files.summary);
                cli::train_from(&lock, &args, state, &bar)?;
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
            cli::eval_held(&lock, &EvalArgs { run: run.dir.clone(), episodes: None, seed: None, stride: 1, allow_unfinished: false })?;
            bar.set_message("");
            bar.log("trained and evaluated");
        }
    }
    bar.finish();
    Ok(())
}

/// `--status`: finished and remaining runs, and the compute left.
fn status(plan: &Plan, runs: &[PlannedRun], found: &[Progress]) -> CliResult<String> {
    let mut out =
        format!("{}\n\n| arm | runs | trained | evaluated | epochs done | measured s/epoch |\n|---|---|---|---|---|---|\n", plan.title);
    // Per arm: the measured epoch wall times (timings.csv).
    let mut seconds = vec![(0.0, 0u64); plan.arms.len()];
    for run in runs {
        let path = RunFiles::new(&run.dir).timings;
        if path.exists() {
            for e in read_csv::<EpochTiming>(&path)? {
                let s = &mut seconds[run.arm];
                *s = (s.0 + e.total_s(), s.1 + 1);
            }
        }
    }
    let (all_s, all_n) = seconds.iter().fold((0.0, 0), |(s, n), &(a, b)| (s + a, n + b));
    // An arm's measured time per epoch, else the plan's.
    let per_epoch = |a: usize| match seconds[a] {
        (s, n) if n > 0 => Some(s / n as f64),
        _ if all_n > 0 => Some(all_s / all_n as f64),
        _ => None,
    };
    let err = |e: std::fmt::Error| e.to_string();
    for (a, arm) in plan.arms.iter().enumerate() {
        let mine: Vec<(&PlannedRun, Progress)> = runs.iter().zip(found.iter().copied()).filter(|(r, _)| r.arm == a).collect();
        let trained = mine.iter().filter(|(_, p)| !matches!(p, Progress::Training(_))).count();
        let evaluated = mine.iter().filter(|(_, p)| *p == Progress::Evaluated).count();
        let done: u64 = mine.iter().map(|(r, p)| u64::from(epochs_done(*p, &r.config))).sum();
        let total: u64 = mine.iter().map(|(r, _)| u64::from(r.config.epochs)).sum();
        let measured = if seconds[a].1 > 0 { format!("{:.3}", seconds[a].0 / seconds[a].1 as f64) } else { "—".into() };
        writeln!(out, "| {} | {} | {trained} | {evaluated} | {done}/{total} | {measured} |", arm.name, mine.len()).map_err(err)?;
    }
    // What is left, per stage: epochs, and seconds at the measured epoch times (None: not measurable yet).
    let mut stages: std::collections::BTreeMap<u32, (u64, Option<f64>)> = std::collections::BTreeMap::new();
    for (r, &p) in runs.iter().zip(found) {
        let left = u64::from(r.config.epochs - epochs_done(p, &r.config));
        let stage = stages.entry(plan.arms[r.arm].stage).or_insert((0, Some(0.0)));
        stage.0 += left;
        stage.1 = match (stage.1, per_epoch(r.arm)) {
            (Some(s), Some(t)) => Some(s + t * left as f64),
            (s, None) if left == 0 => s,
            _ => None,
        };
    }
    let unfinished: Vec<String> = runs
        .iter()
        .zip(found)
        .filter_map(|(r, p)| match p {
            Progress::Training(k) => Some(format!("{} ({k}/{})", r.name(plan), r.config.epochs)),
            _ => None,
        })
        .collect();
    let to_evaluate = found.iter().filter(|p| **p != Progress::Evaluated).count();
    let finished = found.iter().filter(|p| **p == Progress::Evaluated).count();
    writeln!(out, "\n{finished} of {} runs finished and evaluated; {} to train, {to_evaluate} to evaluate.", runs.len(), unfinished.len())
        .map_err(err)?;
    let hours = |s: f64| format!("about {:.2} h", s / 3600.0);
    let (epochs, seconds) = stages.values().fold((0, Some(0.0)), |(e, s), &(le, ls)| (e + le, s.zip(ls).map(|(a, b)| a + b)));
    let estimate = match seconds {
        Some(s) => format!("{} of training at the measured epoch times, plus the evaluations", hours(s)),
        None => "no epoch of this plan is measured yet, so no estimate".into(),
    };
    writeln!(out, "{epochs} epochs left: {estimate}.").map_err(err)?;
    if stages.len() > 1 {
        for (stage, &(left, seconds)) in &stages {
            writeln!(out, "- stage {stage}: {left} epochs, {}", seconds.map_or("not measured yet".into(), hours)).map_err(err)?;
        }
    }
    if !unfinished.is_empty() {
        writeln!(out, "Unfinished, in campaign order: {}.", unfinished.join(", ")).map_err(err)?;
    }
    Ok(out)
}

/// The evaluated runs of one arm: their folders, configs and evaluations, by seed.
struct Evaluated {
    dirs: Vec<PathBuf>,
    configs: Vec<RunConfig>,
    evals: Vec<Vec<EvalRecord>>,
}

impl Evaluated {
    fn seeds(&self) -> Vec<u64> {
        self.configs.iter().map(|c| c.seed).collect()
    }

    /// The runs of `seeds` that are evaluated, in the order of `seeds`.
    fn only(&self, seeds: &[u64]) -> Evaluated {
        let keep: Vec<usize> = seeds.iter().filter_map(|&s| self.configs.iter().position(|c| c.seed == s)).collect();
        Evaluated {
            dirs: keep.iter().map(|&i| self.dirs[i].clone()).collect(),
            configs: keep.iter().map(|&i| self.configs[i].clone()).collect(),
            evals: keep.iter().map(|&i| self.evals[i].clone()).collect(),
        }
    }

    fn curve(&self) -> CliResult<Vec<CurvePoint>> {
        let space = Space::of(&self.configs[0].engine_config()).map_err(|e| format!("engine config: {e}"))?;
        difficulty_curve(&self.evals, |r| space.difficulty([r.task_x, r.task_y]))
    }
}

fn evaluated(plan: &Plan, runs: &[PlannedRun]) -> CliResult<Vec<Evaluated>> {
    let mut arms: Vec<Evaluated> =
        plan.arms.iter().map(|_| Evaluated { dirs: Vec::new(), configs: Vec::new(), evals: Vec::new() }).collect();
    for run in runs {
        if progress(run, plan)? == Progress::Evaluated {
            let arm = &mut arms[run.arm];
            arm.dirs.push(run.dir.clone());
            arm.configs.push(run.config.clone());
            arm.evals.push(read_csv(&RunFiles::new(&run.dir).eval)?);
        }
    }
    // By seed, so the seed averages do not depend on the order the plan lists its seeds in.
    for arm in &mut arms {
        let mut seeds = arm.seeds();
        seeds.sort_unstable();
        *arm = arm.only(&seeds);
    }
    Ok(arms)
}

fn seeds_text(seeds: &[u64]) -> String {
    seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(", ")
}

/// Aggregates what is evaluated into `out`; returns table.md.
fn report(plan: &Plan, runs: &[PlannedRun], out: &Path) -> CliResult<String> {
    let arms = evaluated(plan, runs)?;
    let first = &runs[0].config;
    let mut table = format!("# {}\n\n", plan.title);
    if !plan.claim.is_empty() {
        writeln!(table, "The paper's claim: {}\n", plan.claim.trim()).map_err(|e| e.to_string())?;
    }
    let finished = arms.iter().map(|a| a.configs.len()).sum::<usize>();
    writeln!(
        table,
        "{} arms × {} seeds ({}): {finished} of {} runs evaluated{}. Every number below is computed from the runs in `runs/` \
         (SPEC §8: scores averaged per test task over seeds, then the metric).\n",
        plan.arms.len(),
        plan.seeds.len(),
        seeds_text(&plan.seeds),
        runs.len(),
        if finished < runs.len() { " — a partial campaign: read each row with its seeds" } else { "" }
    )
    .map_err(|e| e.to_string())?;

    // Per arm: the seed average and its figure (Fig. 4 / Fig. 10), and the metrics.
    let mut header_done = false;
    for (a, arm) in arms.iter().enumerate() {
        if arm.configs.is_empty() {
            continue;
        }
        let label = plan.label(a);
        aggregate_runs(&arm.dirs, &out.join("arms").join(&plan.arms[a].name), Some(&label), false)?;
        let band = crate::eval::average_over_seeds(&arm.evals)?;
        let mean: Vec<EvalRecord> = band.iter().map(crate::eval::SeedBand::mean).collect();
        let metrics = named_metrics(&arm.configs[0], &mean);
        if !header_done {
            let names: Vec<&str> = metrics.iter().map(|(n, _)| *n).collect();
            writeln!(table, "## Per arm\n\n| arm | N_epoch | seeds | {} |\n|---|---|---|{}", names.join(" | "), "---|".repeat(names.len()))
                .map_err(|e| e.to_string())?;
            header_done = true;
        }
        let values: Vec<String> = metrics.iter().map(|(_, v)| format!("{v:.2}")).collect();
        writeln!(table, "| {label} | {} | {} | {} |", arm.configs[0].epochs, seeds_text(&arm.seeds()), values.join(" | "))
            .map_err(|e| e.to_string())?;
    }
    if !header_done {
        table += "No run is evaluated yet.\n";
    }

    // SPEC §8's paired comparisons, over the seeds both arms have.
    for c in &plan.comparisons {
        let (b, k) = (plan.arm_index(&c.baseline)?, plan.arm_index(&c.candidate)?);
        let common: Vec<u64> = arms[b].seeds().into_iter().filter(|s| arms[k].seeds().contains(s)).collect();
        writeln!(table, "\n## {} against {}\n", plan.label(k), plan.label(b)).map_err(|e| e.to_string())?;
        if common.is_empty() {
            table += "No seed is evaluated in both arms yet.\n";
            continue;
        }
        let side = |arm: &Evaluated| -> report::Runs {
            let arm = arm.only(&common);
            arm.configs.into_iter().zip(arm.evals).collect()
        };
        let mut paired = report::compare(side(&arms[b]), side(&arms[k]))?;
        paired.baseline_label = plan.label(b);
        paired.candidate_label = plan.label(k);
        let dir = out.join("compare").join(format!("{}-vs-{}", c.candidate, c.baseline));
        fs::create_dir_all(&dir).map_err(io(&dir))?;
        write_json(&dir.join("paired.json"), &paired)?;
        let markdown = paired.markdown();
        write_atomic(&dir.join("paired.md"), markdown.as_bytes())?;
        table += &markdown;
    }

    // The figures: each arm's own, then the plan's.
    table += "\n## Figures\n\n";
    for (a, arm) in arms.iter().enumerate() {
        if !arm.configs.is_empty() {
            let stem = if first.env == crate::env::EnvKind::Navigation { "heatmap" } else { "scores" };
            writeln!(table, "- {}: ![{}](arms/{}/{stem}.png)", plan.label(a), plan.label(a), plan.arms[a].name)
                .map_err(|e| e.to_string())?;
        }
    }
    let figures = out.join("figures");
    fs::create_dir_all(&figures).map_err(io(&figures))?;
    for figure in &plan.figures {
        for line in draw(plan, &arms, runs, figure, &figures)? {
            writeln!(table, "- {line}").map_err(|e| e.to_string())?;
        }
    }
    write_atomic(&out.join("table.md"), table.as_bytes())?;
    Ok(table)
}

/// Where a figure's arms are not all evaluated with every seed of the plan: the
/// words that say so, e.g. "partial: MAML, N_epoch 600: 1 of 5 seeds; Approach I: not run yet".
fn partial_note(plan: &Plan, arms: &[Evaluated], names: &[String]) -> CliResult<Option<String>> {
    let mut gaps = Vec::new();
    for name in names {
        let a = plan.arm_index(name)?;
        match arms[a].configs.len() {
            n if n == plan.seeds.len() => {}
            0 => gaps.push(format!("{}: not run yet", plan.label(a))),
            n => gaps.push(format!("{}: {n} of {} seeds", plan.label(a), plan.seeds.len())),
        }
    }
    Ok((!gaps.is_empty()).then(|| format!("partial: {}", gaps.join("; "))))
}

/// The epochs of the running mean that finds a training curve's peak, and the
/// last epochs whose mean is compared with it.
const PEAK_WINDOW: usize = 10;
const TAIL: usize = 20;

/// (peak of the `PEAK_WINDOW`-epoch running mean, the epoch it ends at, mean of
/// the last `TAIL` epochs) of one training curve; None if it is too short.
fn peak_and_tail(curve: &[f64]) -> Option<(f64, usize, f64)> {
    if curve.len() < PEAK_WINDOW.max(TAIL) {
        return None;
    }
    let mean = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len() as f64;
    let (end, peak) = (PEAK_WINDOW - 1..curve.len())
        .map(|e| (e, mean(&curve[e + 1 - PEAK_WINDOW..=e])))
        .fold((0, f64::NEG_INFINITY), |best, (e, m)| if m > best.1 { (e, m) } else { best });
    Some((peak, end, mean(&curve[curve.len() - TAIL..])))
}

/// One arm's line under a training figure: where its seed-mean training return
/// peaks and how far its last epochs fall below that peak, per seed too.
fn training_note(label: &str, per_seed: &[Vec<f64>]) -> Option<String> {
    let n = per_seed.iter().map(Vec::len).min()?;
    let mean: Vec<f64> = (0..n).map(|e| per_seed.iter().map(|s| s[e]).sum::<f64>() / per_seed.len() as f64).collect();
    let (peak, end, tail) = peak_and_tail(&mean)?;
    let falls: Vec<String> = per_seed.iter().filter_map(|s| peak_and_tail(s)).map(|(p, _, t)| format!("{:.1}", p - t)).collect();
    Some(format!(
        "{label}: the seed-mean training return after adaptation peaks at {peak:.1} ({PEAK_WINDOW}-epoch running mean, \
         epochs {}–{end}); its last {TAIL} epochs average {tail:.1}, {:.1} below the peak (per seed: {})",
        end + 1 - PEAK_WINDOW,
        peak - tail,
        falls.join(", ")
    ))
}

/// The figure's title (marked partial where it is; the legend names the seeds)
/// and its table.md line's (with the whole partial note).
fn titled(title: &str, note: &Option<String>) -> (String, String) {
    match note {
        None => (title.to_string(), title.to_string()),
        Some(n) => (format!("{title} (partial)"), format!("{title} ({n})")),
    }
}

/// Draws one of the plan's figures from the evaluated runs; returns its table.md lines.
/// A figure draws only arms with evaluated runs, names the seeds behind each, and says
/// in its title and its line which of its arms are missing or short of seeds.
fn draw(plan: &Plan, arms: &[Evaluated], runs: &[PlannedRun], figure: &Figure, dir: &Path) -> CliResult<Vec<String>> {
    let index = |name: &String| plan.arm_index(name);
    let mut lines = Vec::new();
    match figure {
        Figure::Samples { name, seed, arms: names } => {
            for arm in names {
                let a = index(arm)?;
                let Some(run) = runs.iter().find(|r| r.arm == a && r.config.seed == *seed) else { continue };
                let files = RunFiles::new(&run.dir);
                if !matches!(progress(run, plan)?, Progress::Trained | Progress::Evaluated) {
                    continue;
                }
                let source = &files.samples;
                // Run folders are committed without their figures: draw them from the CSVs.
                if ["png", "svg"].iter().any(|ext| !plots::figure_file(source, ext).exists()) {
                    training_figures(&files, &run.config)?;
                }
                let stem = format!("{name}-{arm}");
                for ext in ["png", "svg"] {
                    let target = plots::figure_file(&dir.join(&stem), ext);
                    write_atomic(&target, &fs::read(plots::figure_file(source, ext)).map_err(io(source))?)?;
                }
                lines.push(format!("training samples, {}, seed {seed}: ![{stem}](figures/{stem}.png)", plan.label(a)));
            }
        }
        Figure::Overlay { name, title, arms: names } => {
            let (mut series, mut first) = (Vec::new(), None);
            for arm in names {
                let a = index(arm)?;
                if let Some(config) = arms[a].configs.first() {
                    first.get_or_insert(config);
                    series.push((format!("{} ({})", plan.label(a), plots::seeds(arms[a].configs.len())), arms[a].curve()?));
                }
            }
            // The figure's own arms give its training box, not the campaign's first run.
            let Some(config) = first else { return Ok(lines) };
            let x_desc = if config.env == crate::env::EnvKind::Navigation { "goal difficulty max(|x|, |y|)" } else { "target velocity" };
            let (title, line) = titled(title, &partial_note(plan, arms, names)?);
            plots::score_curves(&series, x_desc, (0.0, config.half_width), &title, &dir.join(name))?;
            lines.push(format!("{line}: ![{name}](figures/{name}.png)"));
        }
        Figure::Epochs { name, title, arms: names, at } => {
            // One line per strategy and task: (N_epoch, seed-mean score) of each evaluated arm.
            let mut series: Vec<plots::EpochSeries> = Vec::new();
            for arm in names {
                let a = index(arm)?;
                if arms[a].configs.is_empty() {
                    continue;
                }
                let curve = arms[a].curve()?;
                let config = &arms[a].configs[0];
                for &d in at {
                    let point = curve
                        .iter()
                        .find(|p| (p.difficulty - d).abs() <= 1e-9)
                        .ok_or_else(|| format!("figure {name}: no test task has difficulty {d}"))?;
                    let strategy = config.strategy.label();
                    let line = match series.iter_mut().find(|s| s.strategy == strategy && s.task == d) {
                        Some(line) => line,
                        None => {
                            series.push(plots::EpochSeries { strategy: strategy.into(), task: d, points: Vec::new(), seeds: Vec::new() });
                            series.last_mut().expect("just pushed")
                        }
                    };
                    line.points.push((f64::from(config.epochs), point.post));
                    line.seeds.push(arms[a].configs.len());
                }
            }
            if series.is_empty() {
                return Ok(lines);
            }
            for line in &mut series {
                let mut order: Vec<usize> = (0..line.points.len()).collect();
                order.sort_by(|&i, &j| line.points[i].0.total_cmp(&line.points[j].0));
                (line.points, line.seeds) = order.iter().map(|&i| (line.points[i], line.seeds[i])).unzip();
            }
            let (title, line) = titled(title, &partial_note(plan, arms, names)?);
            plots::scores_against_epochs(&series, &title, &dir.join(name))?;
            lines.push(format!("{line}: ![{name}](figures/{name}.png)"));
        }
        Figure::Training { name, title, arms: names } => {
            let (mut series, mut notes) = (Vec::new(), Vec::new());
            for arm in names {
                let a = index(arm)?;
                if arms[a].dirs.is_empty() {
                    continue;
                }
                let mut per_seed = Vec::new();
                for d in &arms[a].dirs {
                    per_seed.push(read_csv::<EpochRecord>(&RunFiles::new(d).epochs)?.iter().map(|e| e.mean_post).collect::<Vec<f64>>());
                }
                let n = per_seed.iter().map(Vec::len).min().unwrap_or(0);
                let band: Vec<(f64, f64, f64, f64)> = (0..n)
                    .map(|e| {
                        let at: Vec<f64> = per_seed.iter().map(|s| s[e]).collect();
                        let mean = at.iter().sum::<f64>() / at.len() as f64;
                        (
                            e as f64,
                            mean,
                            at.iter().copied().fold(f64::INFINITY, f64::min),
                            at.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                        )
                    })
                    .collect();
                series.push((format!("{} ({})", plan.label(a), plots::seeds(per_seed.len())), band));
                notes.extend(training_note(&plan.label(a), &per_seed));
            }
            if series.is_empty() {
                return Ok(lines);
            }
            let (title, line) = titled(title, &partial_note(plan, arms, names)?);
            plots::training_curves(&series, &title, &dir.join(name))?;
            lines.push(format!("{line}: ![{name}](figures/{name}.png)"));
            lines.extend(notes);
        }
    }
    Ok(lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_training_curves_peak_and_fall_worked_by_hand() {
        // 0, 1, …, 14 at epochs 0–14, then 13, 12, …, −1 at epochs 15–29. The
        // 10-epoch running mean peaks at epochs 9–18: (9 + … + 14 + 13 + 12 + 11 + 10)/10
        // = 11.5 (epochs 10–19 tie at 11.5; the first is kept). The last 20 epochs:
        // (10 + … + 14) + (13 + … + −1) = 60 + 90, mean 7.5: a fall of 4.
        let curve: Vec<f64> = (0..30).map(|e| if e < 15 { e as f64 } else { 14.0 - (e - 14) as f64 }).collect();
        assert_eq!(peak_and_tail(&curve), Some((11.5, 18, 7.5)));
        assert_eq!(peak_and_tail(&curve[..19]), None, "shorter than the 20-epoch tail");
        let note = training_note("MAML", &[curve.clone(), curve.iter().map(|x| x - 2.0).collect()]).unwrap();
        assert!(note.contains("peaks at 10.5 (10-epoch running mean, epochs 9–18); its last 20 epochs average 6.5, 4.0 below"), "{note}");
        assert!(note.ends_with("(per seed: 4.0, 4.0)"), "{note}");
    }

    const PLAN: &str = r#"
title = "test"
seeds = [3, 1]
[base]
env = "navigation"
epochs = 4
[[arm]]
name = "uniform"
config = { strategy = "uniform" }
[[arm]]
name = "rmrl_gts-weighted_mean"
stage = 1
config = { strategy = "rmrl_gts", weight_mode = "weighted_mean", hyper = { max_kl = 0.02 } }
[[compare]]
baseline = "uniform"
candidate = "rmrl_gts-weighted_mean"
[[figure]]
kind = "samples"
name = "fig5"
seed = 1
arms = ["uniform"]
"#;

    #[test]
    fn a_plan_expands_to_one_run_per_arm_and_seed_in_stage_then_seed_order() {
        let plan = Plan::parse(PLAN).unwrap();
        let runs = plan.expand(Path::new("out")).unwrap();
        let names: Vec<String> = runs.iter().map(|r| r.name(&plan)).collect();
        assert_eq!(names, ["uniform/seed3", "uniform/seed1", "rmrl_gts-weighted_mean/seed3", "rmrl_gts-weighted_mean/seed1"]);
        let c = &runs[2].config;
        assert_eq!((c.epochs, c.seed, c.tasks, c.hyper.max_kl, c.hyper.fast_lr), (4, 3, 20, 0.02, 0.1));
        assert_eq!(runs[2].dir, Path::new("out/runs/rmrl_gts-weighted_mean/seed3"));
        assert_eq!(plan.label(0), "MAML (uniform)");
    }

    #[test]
    fn a_plan_with_a_mistake_is_refused_with_its_reason() {
        let cases = [
            (PLAN.replace("seeds = [3, 1]", "seeds = [3, 3]"), "distinct"),
            (PLAN.replace("name = \"uniform\"\n", "name = \"../x\"\n"), "letters"),
            (PLAN.replace("epochs = 4", "epochs = 4\nseed = 2"), "seed"),
            (PLAN.replace("candidate = \"rmrl_gts-weighted_mean\"", "candidate = \"nope\""), "no arm"),
            (PLAN.replace("seed = 1\n", "seed = 9\n"), "not one of"),
            (PLAN.replace("epochs = 4", "epochs = 0"), "epochs"),
            (PLAN.replace("stage = 1", "stage = 1\ncolour = 2"), "colour"),
            (PLAN.replace("kind = \"samples\"", "kind = \"samples\"\nextra = 1"), "extra"),
            (PLAN.replace("weight_mode = \"weighted_mean\"", "env = \"ant-vel\""), "one benchmark"),
        ];
        for (text, reason) in cases {
            let e = Plan::parse(&text).unwrap_err();
            assert!(e.contains(reason), "{reason}: {e}");
        }
    }
}
