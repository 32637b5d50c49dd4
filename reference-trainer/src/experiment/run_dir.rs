//! A run folder: its files, the lock a writer holds, its checkpoint and
//! provenance read back and checked, and its CSVs made durable and cut back
//! to a checkpoint.

use crate::error::run_state;
use crate::experiment::io::{Result, content, io};
use crate::experiment::provenance::Provenance;
use crate::train::config::RunConfig;
use crate::train::state::{Checkpoint, CsvLengths};
use std::fs;
use std::path::{Path, PathBuf};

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

pub(crate) fn read_config(path: &Path) -> Result<RunConfig> {
    RunConfig::from_toml(&fs::read_to_string(path).map_err(io(path))?).map_err(|e| e.context(path.display()))
}

/// A run's checkpoint, its config and θ checked; `eval` and the reports need
/// only those, so they read a checkpoint of any engine version.
pub(crate) fn load_checkpoint(files: &RunFiles) -> Result<Checkpoint> {
    let checkpoint = parse_checkpoint(files)?;
    checkpoint.validate().map_err(|e| e.context(files.checkpoint.display()))?;
    Ok(checkpoint)
}

pub(crate) fn parse_checkpoint(files: &RunFiles) -> Result<Checkpoint> {
    let text = fs::read_to_string(&files.checkpoint).map_err(io(&files.checkpoint))?;
    serde_json::from_str(&text).map_err(content(&files.checkpoint))
}

/// A run's provenance.json (none yet: no stretches).
pub(crate) fn read_provenance(files: &RunFiles) -> Result<Provenance> {
    if !files.provenance.exists() {
        return Ok(Provenance::default());
    }
    let text = fs::read_to_string(&files.provenance).map_err(io(&files.provenance))?;
    let p: Provenance = serde_json::from_str(&text).map_err(content(&files.provenance))?;
    p.validate().map_err(|e| e.context(files.provenance.display()))?;
    Ok(p)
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
    pub(crate) fn take(dir: &Path) -> Result<RunLock> {
        let folder = fs::File::open(dir).map_err(io(dir))?;
        match folder.try_lock() {
            Ok(()) => {
                remove_stale_temporaries(dir);
                Ok(RunLock { _folder: folder })
            }
            Err(fs::TryLockError::WouldBlock) => Err(run_state!(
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
pub(crate) fn remove_stale_temporaries(dir: &Path) {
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

/// Makes the CSVs durable and returns their lengths, for the checkpoint that follows.
pub(crate) fn sync_csvs(files: &RunFiles) -> Result<CsvLengths> {
    let length = |path: &Path| -> Result<u64> {
        let file = fs::File::open(path).map_err(io(path))?;
        file.sync_all().map_err(io(path))?;
        Ok(file.metadata().map_err(io(path))?.len())
    };
    Ok(CsvLengths { training: length(&files.training)?, epochs: length(&files.epochs)?, timings: Some(length(&files.timings)?) })
}

/// Cuts each CSV back to the length its checkpoint records: rows of epochs
/// after the checkpoint, and a row torn by a kill, go; the checkpointed
/// history stays as it was written.
pub(crate) fn truncate_csvs(files: &RunFiles, lengths: CsvLengths) -> Result<()> {
    let timings = lengths.timings.ok_or_else(|| {
        run_state!(
            "{}: written before timings left epochs.csv: run `python3 scripts/migrate-run.py {}` once, then resume",
            files.checkpoint.display(),
            files.checkpoint.parent().map_or(Path::new("."), |p| p).display()
        )
    })?;
    for (path, recorded) in [(&files.training, lengths.training), (&files.epochs, lengths.epochs), (&files.timings, timings)] {
        let file = fs::OpenOptions::new().write(true).open(path).map_err(io(path))?;
        let found = file.metadata().map_err(io(path))?.len();
        if found < recorded {
            return Err(run_state!(
                "{}: {found} bytes, but its checkpoint records {recorded}: rows of checkpointed epochs are lost",
                path.display()
            ));
        }
        file.set_len(recorded).map_err(io(path))?;
        file.sync_all().map_err(io(path))?;
    }
    Ok(())
}

/// A run that has trained every epoch of its schedule, or why not.
pub(crate) fn finished(files: &RunFiles, checkpoint: &Checkpoint) -> Result<()> {
    if checkpoint.epoch < checkpoint.config.epochs {
        return Err(run_state!(
            "{}: trained {} of {} epochs: finish it (train --resume) or pass --allow-unfinished to use its current policy",
            files.checkpoint.parent().unwrap_or(Path::new(".")).display(),
            checkpoint.epoch,
            checkpoint.config.epochs
        ));
    }
    Ok(())
}

/// The fields where two configurations differ, as "field (a against b)".
pub(crate) fn differing_fields(asked: &RunConfig, run: &RunConfig) -> String {
    let table = |c: &RunConfig| toml::Table::try_from(c).unwrap_or_default();
    let (asked, run) = (table(asked), table(run));
    run.iter()
        .filter(|(k, v)| asked.get(*k) != Some(v))
        .map(|(k, v)| format!("{k} ({} against the run's {v})", asked.get(k).map_or_else(String::new, |a| a.to_string())))
        .collect::<Vec<_>>()
        .join(", ")
}
