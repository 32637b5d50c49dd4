//! The committed results are what this code makes of the committed runs: every
//! reported campaign under `results/campaigns/` and every one-seed `paired` report
//! is made again from its run folders, in a scratch copy, and its text files
//! (tables, statistics, CSV, JSON, the plan) must equal the committed ones byte for
//! byte. A change to the metrics, the statistics or the report's wording fails here
//! until the results are regenerated (`campaign … --report-only`, `paired`).
//! Figures are redrawn too but not compared.

mod common;

use common::{BIN, copy_tree, scratch};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn results() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../results")
}

/// The report's text files under `dir`, by relative path; `runs/` (the inputs) aside.
fn report_texts(dir: &Path) -> BTreeMap<PathBuf, String> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let relative = path.strip_prefix(root).unwrap().to_path_buf();
            if path.is_dir() {
                if relative != Path::new("runs") {
                    walk(root, &path, out);
                }
            } else if path.extension().is_some_and(|e| ["md", "json", "csv", "toml"].iter().any(|t| e == *t)) {
                out.insert(relative, std::fs::read_to_string(&path).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn assert_same(committed: &BTreeMap<PathBuf, String>, made: &BTreeMap<PathBuf, String>, what: &str) {
    assert_eq!(committed.keys().collect::<Vec<_>>(), made.keys().collect::<Vec<_>>(), "{what}: the report's files");
    for (path, text) in committed {
        assert!(made[path] == *text, "{what}: {} is not what the committed runs give; regenerate it", path.display());
    }
}

#[test]
fn every_reported_campaign_is_what_its_runs_give() {
    let mut checked = 0;
    for entry in std::fs::read_dir(results().join("campaigns")).unwrap() {
        let dir = entry.unwrap().path();
        let name = dir.file_name().unwrap().to_str().unwrap().to_owned();
        if !dir.join("table.md").exists() {
            continue; // started, never reported
        }
        let copy = scratch(&name);
        copy_tree(&dir, &copy);
        // The paper's plans, and those beyond it (configs/beyond: issue 31's).
        let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs");
        let plan = ["paper", "beyond"]
            .iter()
            .map(|kind| configs.join(kind).join(format!("{name}.toml")))
            .find(|p| p.exists())
            .unwrap_or_else(|| panic!("{name}: no plan in configs/paper or configs/beyond"));
        let output = Command::new(BIN).arg("campaign").arg(&plan).arg("--out").arg(&copy).arg("--report-only").output().unwrap();
        assert!(output.status.success(), "{name}: {}", String::from_utf8_lossy(&output.stderr));
        assert_same(&report_texts(&dir), &report_texts(&copy), &name);
        std::fs::remove_dir_all(&copy).unwrap();
        checked += 1;
    }
    assert!(checked >= 3, "{checked} campaigns checked");
}

#[test]
fn every_one_seed_paired_report_is_what_its_runs_give() {
    for name in ["navigation-100", "halfcheetah-vel-50"] {
        let dir = results().join(name);
        let out = scratch(name);
        let status = Command::new(BIN)
            .arg("paired")
            .arg("--baseline")
            .arg(dir.join("uniform"))
            .arg("--candidate")
            .arg(dir.join("rmrl_gts"))
            .arg("--out")
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .status()
            .unwrap();
        assert!(status.success(), "{name}");
        let committed: BTreeMap<PathBuf, String> =
            ["paired.md", "paired.json"].iter().map(|f| (PathBuf::from(f), std::fs::read_to_string(dir.join(f)).unwrap())).collect();
        assert_same(&committed, &report_texts(&out), name);
        std::fs::remove_dir_all(&out).unwrap();
    }
}
