//! `campaign --status`: finished and remaining runs per arm, and the compute
//! left per stage at the epoch times measured so far.

use super::plan::{Plan, PlannedRun};
use super::{Progress, epochs_done};
use crate::experiment::io::{Result, read_csv};
use crate::experiment::run_dir::RunFiles;
use crate::train::state::EpochTiming;
use std::fmt::Write as _;

/// `--status`: finished and remaining runs, and the compute left.
pub(crate) fn status(plan: &Plan, runs: &[PlannedRun], found: &[Progress]) -> Result<String> {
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
    for (a, arm) in plan.arms.iter().enumerate() {
        let mine: Vec<(&PlannedRun, Progress)> = runs.iter().zip(found.iter().copied()).filter(|(r, _)| r.arm == a).collect();
        let trained = mine.iter().filter(|(_, p)| !matches!(p, Progress::Training(_))).count();
        let evaluated = mine.iter().filter(|(_, p)| *p == Progress::Evaluated).count();
        let done: u64 = mine.iter().map(|(r, p)| u64::from(epochs_done(*p, &r.config))).sum();
        let total: u64 = mine.iter().map(|(r, _)| u64::from(r.config.epochs)).sum();
        let measured = if seconds[a].1 > 0 { format!("{:.3}", seconds[a].0 / seconds[a].1 as f64) } else { "—".into() };
        writeln!(out, "| {} | {} | {trained} | {evaluated} | {done}/{total} | {measured} |", arm.name, mine.len())?;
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
    writeln!(out, "\n{finished} of {} runs finished and evaluated; {} to train, {to_evaluate} to evaluate.", runs.len(), unfinished.len())?;
    let hours = |s: f64| format!("about {:.2} h", s / 3600.0);
    let (epochs, seconds) = stages.values().fold((0, Some(0.0)), |(e, s), &(le, ls)| (e + le, s.zip(ls).map(|(a, b)| a + b)));
    let estimate = match seconds {
        Some(s) => format!("{} of training at the measured epoch times, plus the evaluations", hours(s)),
        None => "no epoch of this plan is measured yet, so no estimate".into(),
    };
    writeln!(out, "{epochs} epochs left: {estimate}.")?;
    if stages.len() > 1 {
        for (stage, &(left, seconds)) in &stages {
            writeln!(out, "- stage {stage}: {left} epochs, {}", seconds.map_or("not measured yet".into(), hours))?;
        }
    }
    if !unfinished.is_empty() {
        writeln!(out, "Unfinished, in campaign order: {}.", unfinished.join(", "))?;
    }
    Ok(out)
}
