//! Evaluating a run folder (SPEC §8), and what is made of evaluated runs:
//! learning-curve overlays, seed averages with the paper's metrics, and the
//! paired comparison of two strategies.

use crate::algorithm::env::EnvKind;
use crate::error::{Error, invalid};
use crate::experiment::io::{Result, io, read_csv, write_atomic, write_csv, write_json};
use crate::experiment::metrics::{
    SeedBand, average_over_seeds, difficulty_curve, goal_difficulty, navigation_3d_summary, navigation_summary, velocity_summary,
};

/// The x axis of 3D navigation's score curves.
pub(crate) const GOAL_3D: &str = "goal difficulty max(|x|, |y|, |z|)";
use crate::experiment::plots;
use crate::experiment::report;
use crate::experiment::run_dir::{RunFiles, RunLock, finished, load_checkpoint};
use crate::train::config::Label;
use crate::train::eval::{EvalRecord, evaluate};
use crate::train::state::EpochRecord;
use std::fs;
use std::path::{Path, PathBuf};

/// What to evaluate, and how.
#[derive(Clone, Debug)]
pub struct EvalRequest {
    /// The run folder.
    pub run: PathBuf,
    /// Episodes per test task and phase (None: the run's).
    pub episodes: Option<usize>,
    /// Seed of the evaluation's random streams (None: the run's training seed,
    /// so every strategy trained with one seed is evaluated on the same streams).
    pub seed: Option<u64>,
    /// Every k-th test task only (1: the full SPEC §8 set).
    pub stride: usize,
    /// Evaluate a run that has not trained all its epochs (its current policy).
    pub allow_unfinished: bool,
}

impl EvalRequest {
    /// SPEC §8's evaluation of the finished run in `run`.
    pub fn of(run: &Path) -> EvalRequest {
        EvalRequest { run: run.to_path_buf(), episodes: None, seed: None, stride: 1, allow_unfinished: false }
    }
}

/// Evaluates a run's final policy; returns the records.
pub fn eval(request: &EvalRequest) -> Result<Vec<EvalRecord>> {
    eval_held(&RunLock::take(&request.run)?, request)
}

/// `eval` of a run this process holds.
pub(crate) fn eval_held(_held: &RunLock, request: &EvalRequest) -> Result<Vec<EvalRecord>> {
    let files = RunFiles::new(&request.run);
    let state = load_checkpoint(&files)?;
    let config = &state.config;
    if !request.allow_unfinished {
        finished(&files, &state)?;
    }
    let tasks: Vec<_> = config.env.test_tasks(config.half_width).into_iter().step_by(request.stride.max(1)).collect();
    let seed = request.seed.unwrap_or(config.seed);
    if request.episodes == Some(0) {
        return Err(invalid!("--episodes must be at least 1"));
    }
    let records = evaluate(config, &state.theta, &tasks, request.episodes.unwrap_or(config.episodes), seed)?;
    write_csv(&files.eval, &records)?;
    match config.env {
        // summary.json comes last: a run that has one is evaluated, its figure included.
        EnvKind::Navigation => {
            let summary = navigation_summary(&records, config.half_width);
            let title = format!("{}, L = {}, after adaptation (mean {:.2})", config.strategy.label(), config.half_width, summary.mean_post);
            plots::navigation_heatmap(&records, config.half_width, &title, &files.heatmap)?;
            write_json(&files.summary, &summary)?;
        }
        EnvKind::Navigation3d => {
            let summary = navigation_3d_summary(config.half_width, &records);
            let title = format!(
                "3D navigation, {}, seed {}, after adaptation (mean {:.2})",
                config.strategy.label(),
                config.seed,
                summary.mean_post
            );
            let curve = difficulty_curve(std::slice::from_ref(&records), goal_difficulty)?;
            plots::score_curves(
                &[(config.strategy.label().into(), curve)],
                GOAL_3D,
                (0.0, 1.5 * config.half_width),
                &title,
                &files.scores,
            )?;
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
pub fn compare(runs: &[PathBuf], out: &Path) -> Result<()> {
    let mut series = Vec::new();
    for dir in runs {
        let files = RunFiles::new(dir);
        let state = load_checkpoint(&files)?;
        let epochs: Vec<EpochRecord> = read_csv(&files.epochs)?;
        series.push((format!("{}, seed {}", state.config.strategy.label(), state.config.seed), epochs));
    }
    plots::compare_curves(&series, "Mean return after adaptation", out)
}

/// Averages the evaluated `runs` per task into `out` (aggregate.csv,
/// summary.json of the paper's metrics on the mean, the figure); `label`
/// names them in the figure (default: their strategy).
pub fn aggregate_runs(runs: &[PathBuf], out: &Path, label: Option<&str>, allow_unfinished: bool) -> Result<()> {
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
            return Err(Error::Content { path: files.eval.clone(), message: format!("row {} holds a value that is not finite", row + 1) });
        }
        evals.push(records);
    }
    let config = &configs[0];
    if configs
        .iter()
        .any(|c| (c.env, c.strategy, c.epochs, c.half_width) != (config.env, config.strategy, config.epochs, config.half_width))
    {
        return Err(invalid!("aggregate runs of one benchmark, strategy, N_epoch and training box"));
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
        EnvKind::Navigation3d => {
            write_json(&files.summary, &navigation_3d_summary(config.half_width, &mean))?;
            let curve = difficulty_curve(&evals, goal_difficulty)?;
            let label = label.unwrap_or(config.strategy.label()).to_string();
            plots::score_curves(&[(label, curve)], GOAL_3D, (0.0, 1.5 * config.half_width), &title, &files.scores)
        }
        _ => {
            write_json(&files.summary, &velocity_summary(&mean))?;
            plots::velocity_band(&band, config.half_width, &title, &files.scores)
        }
    }
}

/// Compares two strategies' evaluated runs over seeds; returns the report.
pub fn paired(baseline: &[PathBuf], candidate: &[PathBuf], out: &Path) -> Result<report::Report> {
    let load = |dirs: &[PathBuf]| -> Result<report::Runs> {
        dirs.iter()
            .map(|dir| {
                let files = RunFiles::new(dir);
                Ok((load_checkpoint(&files)?.config, read_csv::<EvalRecord>(&files.eval)?))
            })
            .collect()
    };
    let report = report::compare(load(baseline)?, load(candidate)?)?;
    fs::create_dir_all(out).map_err(io(out))?;
    write_json(&out.join("paired.json"), &report)?;
    write_atomic(&out.join("paired.md"), report.markdown().as_bytes())?;
    Ok(report)
}
