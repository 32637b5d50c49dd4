//! A campaign's report from its evaluated runs: per-arm seed averages
//! (`arms/`), SPEC §8's paired comparisons (`compare/`), the plan's figures
//! and `table.md`.

use super::figures::draw;
use super::plan::{Plan, PlannedRun};
use super::{Progress, progress};
use crate::error::engine;
use crate::experiment::evaluation::aggregate_runs;
use crate::experiment::io::{Result, io, read_csv, remove_stale, write_atomic, write_json};
use crate::experiment::metrics::{CurvePoint, difficulty_curve};
use crate::experiment::report::{self, named_metrics};
use crate::experiment::run_dir::RunFiles;
use crate::train::config::RunConfig;
use crate::train::eval::EvalRecord;
use rmrl_gts_core::Space;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

/// The evaluated runs of one arm: their folders, configs and evaluations, by seed.
pub(crate) struct Evaluated {
    pub(crate) dirs: Vec<PathBuf>,
    pub(crate) configs: Vec<RunConfig>,
    pub(crate) evals: Vec<Vec<EvalRecord>>,
}

impl Evaluated {
    pub(crate) fn seeds(&self) -> Vec<u64> {
        self.configs.iter().map(|c| c.seed).collect()
    }

    /// The runs of `seeds` that are evaluated, in the order of `seeds`.
    pub(crate) fn only(&self, seeds: &[u64]) -> Evaluated {
        let keep: Vec<usize> = seeds.iter().filter_map(|&s| self.configs.iter().position(|c| c.seed == s)).collect();
        Evaluated {
            dirs: keep.iter().map(|&i| self.dirs[i].clone()).collect(),
            configs: keep.iter().map(|&i| self.configs[i].clone()).collect(),
            evals: keep.iter().map(|&i| self.evals[i].clone()).collect(),
        }
    }

    pub(crate) fn curve(&self) -> Result<Vec<CurvePoint>> {
        let space = Space::of(&self.configs[0].engine_config()).map_err(engine("engine config"))?;
        difficulty_curve(&self.evals, |r| space.difficulty([r.task_x, r.task_y, r.task_z.unwrap_or(0.0)]))
    }
}

fn evaluated(plan: &Plan, runs: &[PlannedRun]) -> Result<Vec<Evaluated>> {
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
pub(crate) fn report(plan: &Plan, runs: &[PlannedRun], out: &Path) -> Result<String> {
    let arms = evaluated(plan, runs)?;
    let first = &runs[0].config;
    let mut table = format!("# {}\n\n", plan.title);
    if !plan.claim.is_empty() {
        writeln!(table, "The paper's claim: {}\n", plan.claim.trim())?;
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
    )?;

    // Per arm: the seed average and its figure (Fig. 4 / Fig. 10), and the metrics.
    let mut header_done = false;
    for (a, arm) in arms.iter().enumerate() {
        if arm.configs.is_empty() {
            // An arm whose runs were removed keeps no figures or averages of them.
            remove_stale(&out.join("arms").join(&plan.arms[a].name))?;
            continue;
        }
        let label = plan.label(a);
        aggregate_runs(&arm.dirs, &out.join("arms").join(&plan.arms[a].name), Some(&label), false)?;
        let band = crate::experiment::metrics::average_over_seeds(&arm.evals)?;
        let mean: Vec<EvalRecord> = band.iter().map(crate::experiment::metrics::SeedBand::mean).collect();
        let metrics = named_metrics(&arm.configs[0], &mean);
        if !header_done {
            let names: Vec<&str> = metrics.iter().map(|(n, _)| *n).collect();
            writeln!(
                table,
                "## Per arm\n\n| arm | N_epoch | seeds | {} |\n|---|---|---|{}",
                names.join(" | "),
                "---|".repeat(names.len())
            )?;
            header_done = true;
        }
        let values: Vec<String> = metrics.iter().map(|(_, v)| format!("{v:.2}")).collect();
        writeln!(table, "| {label} | {} | {} | {} |", arm.configs[0].epochs, seeds_text(&arm.seeds()), values.join(" | "))?;
    }
    if !header_done {
        table += "No run is evaluated yet.\n";
    }

    // SPEC §8's paired comparisons, over the seeds both arms have.
    for c in &plan.comparisons {
        let (b, k) = (plan.arm_index(&c.baseline)?, plan.arm_index(&c.candidate)?);
        let common: Vec<u64> = arms[b].seeds().into_iter().filter(|s| arms[k].seeds().contains(s)).collect();
        writeln!(table, "\n## {} against {}\n", plan.label(k), plan.label(b))?;
        let dir = out.join("compare").join(format!("{}-vs-{}", c.candidate, c.baseline));
        if common.is_empty() {
            remove_stale(&dir)?;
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
            // A heat map of the 2D test grid; score curves otherwise (3D goals, velocities).
            let stem = if first.env == crate::algorithm::env::EnvKind::Navigation { "heatmap" } else { "scores" };
            writeln!(table, "- {}: ![{}](arms/{}/{stem}.png)", plan.label(a), plan.label(a), plan.arms[a].name)?;
        }
    }
    let figures = out.join("figures");
    fs::create_dir_all(&figures).map_err(io(&figures))?;
    for figure in &plan.figures {
        for line in draw(plan, &arms, runs, figure, &figures)? {
            writeln!(table, "- {line}")?;
        }
    }
    write_atomic(&out.join("table.md"), table.as_bytes())?;
    Ok(table)
}
