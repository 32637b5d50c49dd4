//! `rmrl-gts verify`: re-trains the first epochs of a run from its
//! `config.toml`, in memory, and compares every row with the run's
//! `training.csv` and `epochs.csv`, byte for byte. The run folder is only read.
//!
//! Same seed, same bits on every CPU path (see `simd`), so a committed run
//! replays on whatever machine checks it; where it does not, the report names
//! the first differing file, row and column.

use crate::error::{Error, invalid};
use crate::experiment::io::{Result, io};
use crate::experiment::run_dir::{RunFiles, load_checkpoint, read_config, read_provenance};
use crate::numerics::simd::SimdPath;
use crate::train::state::{State, run_epoch};
use serde::Serialize;
use std::fmt;
use std::fs;
use std::path::Path;

/// The first value a replay computed otherwise than the run had recorded.
#[derive(Clone, Debug, PartialEq)]
pub struct Difference {
    pub file: &'static str,
    /// The data row, from 1 (the header is row 0).
    pub row: usize,
    pub column: String,
    pub recorded: String,
    pub recomputed: String,
}

/// What `verify` found.
#[derive(Clone, Debug)]
pub struct Verdict {
    /// Epochs re-trained.
    pub epochs: u32,
    /// Epochs the run has recorded.
    pub recorded_epochs: u32,
    /// The path the replay ran on, and the paths provenance.json names for the run.
    pub path: SimdPath,
    pub recorded_paths: Vec<String>,
    /// Whether θ and the engine were compared too (the whole run replayed).
    pub compared_state: bool,
    pub difference: Option<Difference>,
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let recorded = if self.recorded_paths.is_empty() { "none recorded".to_string() } else { self.recorded_paths.join(" then ") };
        let what = format!(
            "{} of {} epochs re-trained on {} (the run's provenance: {recorded}){}",
            self.epochs,
            self.recorded_epochs,
            self.path.name(),
            if self.compared_state { ", θ and the engine compared too" } else { "" }
        );
        match &self.difference {
            None => write!(f, "identical: {what}"),
            Some(d) => write!(
                f,
                "differs: {what}; first difference in {} row {} column {}: recorded {}, recomputed {}",
                d.file, d.row, d.column, d.recorded, d.recomputed
            ),
        }
    }
}

/// CSV text of `rows` with its header, as the trainer appends it.
fn csv_text<T: Serialize>(rows: &[T]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| Error::Invalid(e.to_string()))?;
    }
    String::from_utf8(w.into_inner().map_err(|e| Error::Invalid(e.to_string()))?).map_err(|e| Error::Invalid(e.to_string()))
}

/// The first line where `recomputed` differs from the start of `recorded`, as a Difference.
fn first_difference(file: &'static str, recorded: &str, recomputed: &str) -> Option<Difference> {
    let header: Vec<&str> = recorded.lines().next().unwrap_or("").split(',').collect();
    let mut recorded_lines = recorded.lines();
    for (row, line) in recomputed.lines().enumerate() {
        let Some(theirs) = recorded_lines.next() else {
            let column = header.first().map_or(String::new(), |h| h.to_string());
            return Some(Difference { file, row, column, recorded: "(no such row)".into(), recomputed: line.into() });
        };
        if theirs == line {
            continue;
        }
        let (a, b): (Vec<&str>, Vec<&str>) = (theirs.split(',').collect(), line.split(',').collect());
        let column = (0..a.len().max(b.len())).find(|&i| a.get(i) != b.get(i)).unwrap_or(0);
        return Some(Difference {
            file,
            row,
            column: header.get(column).map_or_else(|| format!("#{column}"), |h| h.to_string()),
            recorded: a.get(column).map_or("(missing)".into(), |s| s.to_string()),
            recomputed: b.get(column).map_or("(missing)".into(), |s| s.to_string()),
        });
    }
    None
}

/// Re-trains the first `epochs` epochs of the run in `dir` (all of them when
/// `epochs` is None or larger) and compares them with its CSVs.
pub fn verify(dir: &Path, epochs: Option<u32>) -> Result<Verdict> {
    let files = RunFiles::new(dir);
    let config = read_config(&files.config)?;
    let read = |path: &Path| fs::read_to_string(path).map_err(io(path));
    let (training, epochs_csv) = (read(&files.training)?, read(&files.epochs)?);
    let recorded_epochs = epochs_csv.lines().count().saturating_sub(1) as u32;
    let wanted = epochs.unwrap_or(recorded_epochs).min(recorded_epochs);
    if wanted == 0 {
        return Err(invalid!("{}: no recorded epoch to verify", files.epochs.display()));
    }
    let recorded_paths = read_provenance(&files)?.paths().iter().map(|s| s.to_string()).collect();
    let mut state = State::new(config)?;
    let (mut task_rows, mut epoch_rows) = (Vec::new(), Vec::new());
    let mut verdict =
        Verdict { epochs: 0, recorded_epochs, path: SimdPath::active(), recorded_paths, compared_state: false, difference: None };
    while verdict.epochs < wanted {
        let out = run_epoch(&mut state)?;
        task_rows.extend(out.tasks);
        epoch_rows.push(out.summary);
        verdict.epochs += 1;
        verdict.difference = first_difference("training.csv", &training, &csv_text(&task_rows)?)
            .or_else(|| csv_text(&epoch_rows).ok().and_then(|text| first_difference("epochs.csv", &epochs_csv, &text)));
        if verdict.difference.is_some() {
            return Ok(verdict);
        }
    }
    // The whole run replayed: its final θ and engine must be the checkpoint's.
    if files.checkpoint.exists() {
        let checkpoint = load_checkpoint(&files)?;
        if checkpoint.epoch == verdict.epochs {
            verdict.compared_state = true;
            let mine = state.checkpoint()?;
            let differing = |what: &str, a: String, b: String| Difference {
                file: "checkpoint.json",
                row: 0,
                column: what.into(),
                recorded: a,
                recomputed: b,
            };
            if let Some(i) = (0..checkpoint.theta.len()).find(|&i| checkpoint.theta[i].to_bits() != mine.theta[i].to_bits()) {
                verdict.difference = Some(differing(&format!("theta[{i}]"), checkpoint.theta[i].to_string(), mine.theta[i].to_string()));
            } else if checkpoint.engine != mine.engine {
                verdict.difference = Some(differing("engine", "(snapshot)".into(), "(another snapshot)".into()));
            }
        }
    }
    Ok(verdict)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_difference_names_its_row_and_column() {
        let recorded = "epoch,a,b\n0,1.5,2\n1,3,4\n";
        assert_eq!(first_difference("x.csv", recorded, "epoch,a,b\n0,1.5,2\n"), None);
        let d = first_difference("x.csv", recorded, "epoch,a,b\n0,1.5,2\n1,3,4.25\n").unwrap();
        assert_eq!((d.row, d.column.as_str(), d.recorded.as_str(), d.recomputed.as_str()), (2, "b", "4", "4.25"));
        let d = first_difference("x.csv", "epoch,a\n", "epoch,a\n0,1\n").unwrap();
        assert_eq!((d.row, d.column.as_str(), d.recorded.as_str()), (1, "epoch", "(no such row)"));
        let d = first_difference("x.csv", "epoch,a\n0\n", "epoch,a\n0,1\n").unwrap();
        assert_eq!((d.column.as_str(), d.recorded.as_str(), d.recomputed.as_str()), ("a", "(missing)", "1"));
    }
}
