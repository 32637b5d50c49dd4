//! Files written so that a kill or a full disk at any moment leaves every one
//! whole: atomic replacement, appends cut back at resume (`run_dir`), and the
//! CSV and JSON forms of the results.

use serde::Serialize;
use serde::de::DeserializeOwned;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

pub use crate::error::{Result, content, io};

/// Writes a file so that a kill or a full disk at any moment leaves either
/// the old file or the new one whole: a temporary file in the same folder,
/// fsync, rename over the target, fsync of the folder.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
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

/// Removes a file or a folder and what it holds, if there: what a report
/// wrote from runs that are no longer there.
pub(crate) fn remove_stale(path: &Path) -> Result<()> {
    let removed = if path.is_dir() { fs::remove_dir_all(path) } else { fs::remove_file(path) };
    match removed {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io(path)(e)),
        _ => Ok(()),
    }
}

pub(crate) fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(content(path))?;
    }
    write_atomic(path, &w.into_inner().map_err(content(path))?)
}

pub(crate) fn read_csv<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>> {
    csv::Reader::from_path(path).map_err(content(path))?.deserialize().collect::<std::result::Result<_, _>>().map_err(content(path))
}

pub(crate) fn append_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<()> {
    let fresh = !path.exists();
    let file = fs::OpenOptions::new().create(true).append(true).open(path).map_err(io(path))?;
    let mut w = csv::WriterBuilder::new().has_headers(fresh).from_writer(file);
    for r in rows {
        w.serialize(r).map_err(content(path))?;
    }
    w.flush().map_err(io(path))
}

pub(crate) fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    write_atomic(path, serde_json::to_string_pretty(value).map_err(content(path))?.as_bytes())
}

/// The lines of a CSV file after its header (a file torn mid-row counts its torn row).
pub(crate) fn data_rows(path: &Path) -> Result<u64> {
    let text = fs::read(path).map_err(io(path))?;
    Ok(text.split(|&b| b == b'\n').filter(|l| !l.is_empty()).count().saturating_sub(1) as u64)
}
