//! The plan's figures (Figs. 5–9 and the training curves), drawn from the
//! evaluated runs; each names the seeds behind its arms and says where it is
//! partial.

use super::plan::{Figure, Plan, PlannedRun};
use super::table::Evaluated;
use super::{Progress, progress};
use crate::algorithm::env::EnvKind;
use crate::error::invalid;
use crate::experiment::curriculum::unsampled_p_zero;
use crate::experiment::io::{Result, io, read_csv, remove_stale, write_atomic};
use crate::experiment::plots;
use crate::experiment::run_dir::RunFiles;
use crate::experiment::training::training_figures;
use crate::train::config::Label;
use crate::train::state::{EpochRecord, TaskRecord};
use std::fs;
use std::path::Path;

/// Per epoch of the seeds' curves (as long as the shortest): (epoch, seed mean,
/// seed minimum, seed maximum), the band of the training and overshoot figures.
fn seed_band(per_seed: &[Vec<f64>]) -> Vec<(f64, f64, f64, f64)> {
    let n = per_seed.iter().map(Vec::len).min().unwrap_or(0);
    (0..n)
        .map(|e| {
            let at: Vec<f64> = per_seed.iter().map(|s| s[e]).collect();
            let mean = at.iter().sum::<f64>() / at.len() as f64;
            (e as f64, mean, at.iter().copied().fold(f64::INFINITY, f64::min), at.iter().copied().fold(f64::NEG_INFINITY, f64::max))
        })
        .collect()
}

/// Where a figure's arms are not all evaluated with every seed of the plan: the
/// words that say so, e.g. "partial: MAML, N_epoch 600: 1 of 5 seeds; Approach I: not run yet".
fn partial_note(plan: &Plan, arms: &[Evaluated], names: &[String]) -> Result<Option<String>> {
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

/// Removes a figure's PNG, SVG and CSV, if there.
fn remove_figure(stem: &Path) -> Result<()> {
    ["png", "svg", "csv"].iter().try_for_each(|ext| remove_stale(&plots::figure_file(stem, ext)))
}

/// Draws one of the plan's figures into `dir` from the evaluated runs;
/// returns its lines for table.md. A figure (or, of the samples figure, an
/// arm's panel) with no runs to draw is removed, so that no file in `dir`
/// shows runs that are no longer in `runs/`.
pub(crate) fn draw(plan: &Plan, arms: &[Evaluated], runs: &[PlannedRun], figure: &Figure, dir: &Path) -> Result<Vec<String>> {
    let lines = draw_figure(plan, arms, runs, figure, dir)?;
    if lines.is_empty() && !matches!(figure, Figure::Samples { .. }) {
        remove_figure(&dir.join(figure.name()))?;
    }
    Ok(lines)
}

/// [`draw`]'s drawing: a figure draws only arms with evaluated runs, names the
/// seeds behind each, and says in its title and its line which of its arms are
/// missing or short of seeds; it returns no line when it drew nothing.
fn draw_figure(plan: &Plan, arms: &[Evaluated], runs: &[PlannedRun], figure: &Figure, dir: &Path) -> Result<Vec<String>> {
    let index = |name: &String| plan.arm_index(name);
    let mut lines = Vec::new();
    match figure {
        Figure::Samples { seed, arms: names, .. } => {
            for (arm, stem) in names.iter().zip(figure.stems()) {
                let a = index(arm)?;
                let run = match runs.iter().find(|r| r.arm == a && r.config.seed == *seed) {
                    Some(run) if matches!(progress(run, plan)?, Progress::Trained | Progress::Evaluated) => Some(run),
                    _ => None,
                };
                let Some(run) = run else {
                    remove_figure(&dir.join(&stem))?;
                    continue;
                };
                let files = RunFiles::new(&run.dir);
                let source = &files.samples;
                // Run folders are committed without their figures: draw them from the CSVs.
                if ["png", "svg"].iter().any(|ext| !plots::figure_file(source, ext).exists()) {
                    training_figures(&files, &run.config)?;
                }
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
            let x_desc = match config.env {
                EnvKind::Navigation => "goal difficulty max(|x|, |y|)",
                EnvKind::Navigation3d => crate::experiment::evaluation::GOAL_3D,
                EnvKind::HalfcheetahVel | EnvKind::AntVel => "target velocity",
            };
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
                        .ok_or_else(|| invalid!("figure {name}: no test task has difficulty {d}"))?;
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
            // The axis spans every N_epoch the figure's arms plan, run or not.
            let planned = runs.iter().filter(|r| names.contains(&plan.arms[r.arm].name)).map(|r| f64::from(r.config.epochs));
            let planned = planned.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| (lo.min(e), hi.max(e)));
            plots::scores_against_epochs(&series, planned, &title, &dir.join(name))?;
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
                series.push((format!("{} ({})", plan.label(a), plots::seeds(per_seed.len())), seed_band(&per_seed)));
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
        Figure::Overshoot { name, title, arms: names } => {
            let (mut series, mut notes, mut table) = (Vec::new(), Vec::new(), String::from("arm,seed,epochs,epochs_p_zero_unsampled\n"));
            for arm in names {
                let a = index(arm)?;
                let mut per_seed = Vec::new();
                for run in runs.iter().filter(|r| r.arm == a) {
                    if !matches!(progress(run, plan)?, Progress::Trained | Progress::Evaluated) {
                        continue;
                    }
                    let records = read_csv::<TaskRecord>(&RunFiles::new(&run.dir).training)?;
                    let flags = unsampled_p_zero(&run.config, &records)?;
                    let hits = flags.iter().filter(|&&f| f).count();
                    table.push_str(&format!("{arm},{},{},{hits}\n", run.config.seed, flags.len()));
                    per_seed.push((run.config.seed, flags, hits));
                }
                if per_seed.is_empty() {
                    continue;
                }
                // Per seed, the running count of such epochs.
                let running: Vec<Vec<f64>> = per_seed
                    .iter()
                    .map(|(_, flags, _)| {
                        let mut count = 0.0;
                        flags
                            .iter()
                            .map(|&hit| {
                                count += f64::from(u8::from(hit));
                                count
                            })
                            .collect()
                    })
                    .collect();
                let counts: Vec<String> = per_seed.iter().map(|(seed, _, hits)| format!("seed {seed}: {hits}")).collect();
                let total: usize = per_seed.iter().map(|(_, _, hits)| hits).sum();
                let epochs: usize = per_seed.iter().map(|(_, f, _)| f.len()).sum();
                notes.push(format!(
                    "{}: p = 0 fell only on bins no task had been drawn in, a maximum the fill made up, after {total} of {epochs} epochs ({}).",
                    plan.label(a),
                    counts.join(", ")
                ));
                series.push((format!("{} ({})", plan.label(a), plots::seeds(per_seed.len())), seed_band(&running)));
            }
            if series.is_empty() {
                return Ok(lines);
            }
            let (title, line) = titled(title, &partial_note(plan, arms, names)?);
            plots::overshoot_curves(&series, &title, &dir.join(name))?;
            write_atomic(&dir.join(format!("{name}.csv")), table.as_bytes())?;
            lines.push(format!("{line}: ![{name}](figures/{name}.png) (per run: [figures/{name}.csv](figures/{name}.csv))"));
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
}
