//! What the trainer's integration tests share. Each file under `tests/` is its
//! own crate and takes this in with `mod common;`, so a crate that needs only
//! part of it would warn of the rest: hence the `allow`.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The `rmrl-gts` binary cargo built for these tests.
pub const BIN: &str = env!("CARGO_BIN_EXE_rmrl-gts");

/// A new, empty directory under the temp dir. Its name holds the test crate's,
/// `name` and this process's id, so no two tests or test binaries share one.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rmrl-gts-{}-{name}-{}", env!("CARGO_CRATE_NAME"), std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Holds the run folder `dir` as a trainer writing it does (flock on the folder),
/// until the returned file is dropped.
pub fn hold(dir: &Path) -> std::fs::File {
    let folder = std::fs::File::open(dir).unwrap();
    folder.lock().unwrap();
    folder
}

/// Copies the tree under `from` to `to`, creating `to`.
pub fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}
