//! Every bad input to the `rmrl-gts` binary gets one clear line on stderr and
//! exit code 1: no panic (exit 101), no hang (each call has a time limit).

mod common;

use common::{BIN, hold, scratch};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const TINY: [&str; 8] = ["--epochs", "2", "--episodes", "2", "--horizon", "10", "--checkpoint-every", "1"];

/// Runs the binary with a 120 s limit; returns (exit code, stderr).
fn rmrl_gts(args: &[&str]) -> (i32, String) {
    let mut child = Command::new(BIN).args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(120) {
            child.kill().unwrap();
            panic!("rmrl-gts {args:?} hung");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Asserts exit code 1 and a single-line message containing `expected`.
fn refused(args: &[&str], expected: &str) {
    let (code, stderr) = rmrl_gts(args);
    assert_eq!(code, 1, "rmrl-gts {args:?}: exit {code}, stderr {stderr}");
    let message = stderr.trim_end();
    assert!(message.contains(expected), "rmrl-gts {args:?}: {message:?} lacks {expected:?}");
    assert_eq!(message.lines().count(), 1, "rmrl-gts {args:?}: more than one line: {message}");
}

/// A tiny run of `tasks` tasks per epoch.
fn trained(name: &str, tasks: &str, extra: &[&str]) -> PathBuf {
    let dir = scratch(name).join("run");
    let out = dir.to_str().unwrap();
    let (code, stderr) = rmrl_gts(&[&["train", "--out", out, "--tasks", tasks], &TINY[..], extra].concat());
    assert_eq!(code, 0, "{stderr}");
    dir
}

fn edit_checkpoint(run: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let path = run.join("checkpoint.json");
    let mut checkpoint: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut checkpoint);
    std::fs::write(&path, serde_json::to_string(&checkpoint).unwrap()).unwrap();
}

#[test]
fn bad_configs_are_refused_with_their_field_named() {
    let dir = scratch("configs");
    let out = dir.join("run");
    let out = out.to_str().unwrap();
    refused(&["train", "--out", out, "--horizon", "0"], "horizon must be at least 1");
    refused(&["train", "--out", out, "--episodes", "0"], "episodes must be at least 1");
    refused(&["train", "--out", out, "--half-width=-1"], "half_width must be a finite number > 0");
    for (toml, expected) in [
        ("hidden = [0]", "every hidden layer's width must be at least 1"),
        ("[hyper]\ncg_iters = 0", "hyper.cg_iters must be at least 1"),
        ("[hyper]\nmax_kl = -1.0", "hyper.max_kl must be a finite number > 0"),
        ("[hyper]\nmax_kl = nan", "hyper.max_kl must be a finite number > 0"),
        ("[hyper]\ngamma = 2.0", "hyper.gamma must be in (0, 1]"),
        ("[hyper]\nls_ratio = 0.0", "hyper.ls_ratio must be in (0, 1)"),
        ("[hyper]\nmax_kll = 0.01", "unknown field `max_kll`"),
        ("bin_width = 0.0", "engine config: bin width must lie in [1e-60, 1e60]"),
    ] {
        let file = dir.join("config.toml");
        std::fs::write(&file, toml).unwrap();
        refused(&["train", "--out", out, "--config", file.to_str().unwrap()], expected);
    }
    assert!(!Path::new(out).join("checkpoint.json").exists(), "a refused config starts no run");
}

/// The files of a run folder and their bytes.
fn files_of(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).map(|p| (p.clone(), std::fs::read(p).unwrap())).collect()
}

#[test]
fn a_run_another_process_writes_is_refused_and_left_as_it_was() {
    let partial = trained("held-partial", "4", &["--stop-after", "1"]);
    let finished = trained("held-finished", "4", &[]);
    let fresh = scratch("held-fresh");
    // This test holds the three folders, as a trainer writing them would.
    let held = [&partial, &finished, &fresh].map(|dir| hold(dir));
    let before: Vec<_> = [&partial, &finished, &fresh].map(|d| files_of(d)).into();
    let (partial_s, finished_s, fresh_s) = (partial.to_str().unwrap(), finished.to_str().unwrap(), fresh.to_str().unwrap());
    let writing = "another rmrl-gts process is writing this run";
    refused(&["train", "--resume", "--out", partial_s], writing);
    refused(&[&["train", "--out", fresh_s][..], &TINY].concat(), writing);
    refused(&["eval", "--run", finished_s, "--stride", "100"], writing);
    refused(&["plot", "--run", finished_s], writing);
    let after: Vec<_> = [&partial, &finished, &fresh].map(|d| files_of(d)).into();
    assert!(after == before, "a refused command changed a run folder");
    // Once let go, the same commands go through.
    drop(held);
    assert_eq!(rmrl_gts(&["train", "--resume", "--out", partial_s]).0, 0);
    assert_eq!(rmrl_gts(&["eval", "--run", finished_s, "--stride", "100"]).0, 0);
    assert!(finished.join("summary.json").exists());
    // A fresh run into a folder that holds one is refused, with the way out.
    let before = files_of(&finished);
    refused(&[&["train", "--out", finished_s][..], &TINY].concat(), "holds a run: pass --resume or choose another --out");
    assert!(files_of(&finished) == before, "a refused train changed the run");
}

#[test]
fn resume_refuses_options_that_differ_from_the_run() {
    let run = trained("resume", "4", &["--stop-after", "1"]);
    let out = run.to_str().unwrap();
    refused(&["train", "--resume", "--out", out, "--epochs", "300"], "--resume keeps the run's configuration");
    refused(&["train", "--resume", "--out", out, "--seed", "9"], "seed (9 against the run's 0)");
    // The same values as the run's are fine, and so is no option at all.
    assert_eq!(rmrl_gts(&["train", "--resume", "--out", out, "--epochs", "2", "--tasks", "4"]).0, 0);
}

#[test]
fn broken_checkpoints_get_a_message_not_a_panic() {
    let run = trained("checkpoints", "4", &["--stop-after", "1"]);
    let out = run.to_str().unwrap();
    let pristine = std::fs::read_to_string(run.join("checkpoint.json")).unwrap();
    let restore = || std::fs::write(run.join("checkpoint.json"), &pristine).unwrap();

    edit_checkpoint(&run, |c| c["theta"].as_array_mut().unwrap().truncate(10));
    refused(&["eval", "--run", out], "theta has 10 values");
    refused(&["train", "--resume", "--out", out], "theta has 10 values");
    restore();
    edit_checkpoint(&run, |c| c["theta"].as_array_mut().unwrap().push(0.5.into()));
    refused(&["eval", "--run", out], "the config's policy");
    restore();
    edit_checkpoint(&run, |c| c["engine"] = serde_json::Value::String(format!("é{}", &c["engine"].as_str().unwrap()[2..])));
    refused(&["train", "--resume", "--out", out], "the snapshot is not hex");
    restore();
    // An engine snapshot of another configuration (8 tasks per epoch against 4).
    let other = trained("checkpoints-other", "8", &["--stop-after", "1"]);
    let foreign: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(other.join("checkpoint.json")).unwrap()).unwrap();
    edit_checkpoint(&run, |c| c["engine"] = foreign["engine"].clone());
    refused(&["train", "--resume", "--out", out], "its configuration is not the run's");
    restore();
}

#[test]
fn empty_or_non_finite_files_are_refused_without_hanging() {
    let run = trained("files", "4", &[]);
    let out = run.to_str().unwrap();
    refused(&["eval", "--run", out, "--episodes", "0"], "--episodes must be at least 1");
    // A header-only epochs.csv: plotters would loop forever on its empty range.
    let epochs = std::fs::read_to_string(run.join("epochs.csv")).unwrap();
    std::fs::write(run.join("epochs.csv"), epochs.lines().next().unwrap().to_owned() + "\n").unwrap();
    refused(&["plot", "--run", out], "no rows to plot");
    std::fs::write(run.join("epochs.csv"), "").unwrap();
    refused(&["plot", "--run", out], "no rows to plot");
    // An evaluation with a NaN score, aggregated.
    assert_eq!(rmrl_gts(&["eval", "--run", out, "--stride", "25", "--episodes", "1"]).0, 0);
    let eval = std::fs::read_to_string(run.join("eval.csv")).unwrap();
    let mut lines: Vec<String> = eval.lines().map(String::from).collect();
    let cells: Vec<&str> = lines[1].split(',').collect();
    lines[1] = format!("{},{},{},NaN", cells[0], cells[1], cells[2]);
    std::fs::write(run.join("eval.csv"), lines.join("\n") + "\n").unwrap();
    let aggregate = run.parent().unwrap().join("aggregate");
    refused(&["aggregate", "--runs", out, "--out", aggregate.to_str().unwrap()], "not finite");
}

#[test]
fn a_checkpoint_that_disagrees_with_itself_or_its_files_is_refused_by_name() {
    let run = trained("consistency", "4", &["--stop-after", "1"]);
    let out = run.to_str().unwrap();
    let pristine = std::fs::read_to_string(run.join("checkpoint.json")).unwrap();
    let restore = || std::fs::write(run.join("checkpoint.json"), &pristine).unwrap();
    let resume = ["train", "--resume", "--out", out];
    // Its epoch against its engine snapshot's, and against the schedule.
    edit_checkpoint(&run, |c| c["epoch"] = 2.into());
    refused(&resume, "epoch 2, but its engine snapshot is at epoch 1");
    edit_checkpoint(&run, |c| c["epoch"] = 1000.into());
    refused(&resume, "epoch 1000 is past the run's 2 epochs");
    refused(&["eval", "--run", out], "epoch 1000 is past the run's 2 epochs");
    restore();
    // Fields it does not know.
    edit_checkpoint(&run, |c| c["comment"] = "edited".into());
    refused(&resume, "unknown field `comment`");
    restore();
    edit_checkpoint(&run, |c| c["csv_lengths"]["rows"] = 3.into());
    refused(&resume, "unknown field `rows`");
    restore();
    // CSV lengths that cover another number of rows than its epoch has.
    let epochs = run.join("epochs.csv");
    let text = std::fs::read_to_string(&epochs).unwrap();
    let doubled = format!("{text}{}\n", text.lines().last().unwrap());
    std::fs::write(&epochs, &doubled).unwrap();
    edit_checkpoint(&run, |c| c["csv_lengths"]["epochs"] = doubled.len().into());
    refused(&resume, "epochs.csv: 2 rows up to the length the checkpoint records, but its epoch 1 needs 1");
    std::fs::write(&epochs, &text).unwrap();
    restore();
    // An edited config.toml is named by field.
    let config = run.join("config.toml");
    let toml = std::fs::read_to_string(&config).unwrap();
    std::fs::write(&config, toml.replace("seed = 0", "seed = 5")).unwrap();
    refused(&resume, "config.toml differs from the checkpoint's config in: seed (5 against the run's 0)");
    std::fs::write(&config, toml).unwrap();
    let (code, stderr) = rmrl_gts(&resume);
    assert_eq!(code, 0, "the run, put back, resumes: {stderr}");
}

#[test]
fn unfinished_runs_are_evaluated_or_aggregated_only_when_asked() {
    let run = trained("unfinished", "4", &["--stop-after", "1"]);
    let out = run.to_str().unwrap();
    let quick = ["--stride", "100", "--episodes", "1"];
    refused(
        &[&["eval", "--run", out][..], &quick].concat(),
        "trained 1 of 2 epochs: finish it (train --resume) or pass --allow-unfinished",
    );
    assert!(!run.join("eval.csv").exists(), "a refused eval writes nothing");
    let (code, stderr) = rmrl_gts(&[&["eval", "--run", out, "--allow-unfinished"][..], &quick].concat());
    assert_eq!(code, 0, "{stderr}");
    let agg = run.parent().unwrap().join("aggregate");
    let agg = agg.to_str().unwrap();
    refused(&["aggregate", "--runs", out, "--out", agg], "trained 1 of 2 epochs");
    assert!(!Path::new(agg).exists(), "a refused aggregate writes nothing");
    let (code, stderr) = rmrl_gts(&["aggregate", "--runs", out, "--out", agg, "--allow-unfinished"]);
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn stop_after_zero_is_a_usage_error_that_leaves_nothing() {
    let dir = scratch("stop-zero").join("run");
    let (code, stderr) = rmrl_gts(&[&["train", "--out", dir.to_str().unwrap(), "--stop-after", "0"][..], &TINY].concat());
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("invalid value '0' for '--stop-after <STOP_AFTER>'"), "{stderr}");
    assert!(!dir.exists());
}

#[test]
fn temporaries_of_dead_writers_go_when_the_run_is_next_locked() {
    let run = trained("stale", "4", &["--stop-after", "1"]);
    // Above Linux's largest pid (2²²): no such process can be alive.
    let dead = run.join("checkpoint.json.4194305.tmp");
    std::fs::write(&dead, "torn").unwrap();
    let unrelated = run.join("notes.tmp");
    std::fs::write(&unrelated, "mine").unwrap();
    let (code, stderr) = rmrl_gts(&["train", "--resume", "--out", run.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(!dead.exists(), "a dead writer's temporary is removed under the lock");
    assert!(unrelated.exists(), "files not named NAME.PID.tmp are left alone");
}

#[test]
fn aggregate_checks_every_value_before_writing_anything() {
    let run = trained("nan", "4", &[]);
    let out = run.to_str().unwrap();
    let (code, stderr) = rmrl_gts(&["eval", "--run", out, "--stride", "100", "--episodes", "1"]);
    assert_eq!(code, 0, "{stderr}");
    let eval = run.join("eval.csv");
    let text = std::fs::read_to_string(&eval).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut fields: Vec<String> = lines[1].split(',').map(str::to_string).collect();
    *fields.last_mut().unwrap() = "NaN".into();
    lines[1] = fields.join(",");
    std::fs::write(&eval, lines.join("\n") + "\n").unwrap();
    let agg = run.parent().unwrap().join("aggregate");
    refused(&["aggregate", "--runs", out, "--out", agg.to_str().unwrap()], "eval.csv: row 1 holds a value that is not finite");
    assert!(!agg.exists(), "nothing written");
}

#[test]
fn a_figure_that_cannot_be_written_is_named() {
    let run = trained("figure-path", "4", &[]);
    let out = run.parent().unwrap().join("missing/sub/curves");
    refused(&["compare", "--runs", run.to_str().unwrap(), "--out", out.to_str().unwrap()], "missing/sub/curves.png: ");
}
