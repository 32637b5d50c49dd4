//! A run survives a kill at any moment. The trainer is killed inside its N-th
//! write(2) by strace's fault injection (deterministic, not a timing race),
//! for many N: inside CSV appends, inside the checkpoint's write, inside the
//! figures'. Each killed run is then resumed and must end bit for bit where an
//! uninterrupted run ends: the same θ, the same training.csv and epochs.csv.

mod common;

use common::{BIN, copy_tree, scratch};
use std::path::Path;
use std::process::Command;

fn train(out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.arg("train").arg("--out").arg(out);
    c.args(["--epochs", "4", "--tasks", "4", "--episodes", "3", "--horizon", "20", "--checkpoint-every", "1"]).args(extra);
    c
}

fn run(mut c: Command) -> std::process::ExitStatus {
    c.stdout(std::process::Stdio::null()).stderr(std::process::Stdio::null()).status().expect("run the trainer")
}

/// θ, training.csv and epochs.csv; and that timings.csv has one row per epoch.
fn outcome(dir: &Path) -> (serde_json::Value, String, String) {
    let checkpoint: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("checkpoint.json")).unwrap()).unwrap();
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
    let epochs = read("epochs.csv");
    assert_eq!(read("timings.csv").lines().count(), epochs.lines().count(), "{}: a timings row per epoch", dir.display());
    (checkpoint["theta"].clone(), read("training.csv"), epochs)
}

#[test]
fn a_run_killed_inside_any_write_resumes_to_the_same_end() {
    let strace = Command::new("strace").arg("-V").output();
    assert!(strace.is_ok_and(|o| o.status.success()), "this test needs strace (Debian package strace)");

    let reference = scratch("reference");
    assert!(run(train(&reference, &[])).success());
    let expected = outcome(&reference);

    // Two epochs done and checkpointed: the starting point of every killed resume.
    let start = scratch("start");
    assert!(run(train(&start, &["--stop-after", "2"])).success());

    let (mut killed, mut inside_checkpoint) = (0, 0);
    for n in (1..=12).chain([16, 24, 40, 80]) {
        let dir = scratch(&format!("kill-{n}"));
        copy_tree(&start, &dir);
        let mut c = Command::new("strace");
        c.args(["-f", "-qq", "-o", "/dev/null", "-e", "trace=write", "-e", &format!("inject=write:signal=KILL:when={n}")]);
        c.arg(BIN).arg("train").arg("--resume").arg("--out").arg(&dir);
        if !run(c).success() {
            killed += 1;
        }
        let temporary = std::fs::read_dir(&dir).unwrap().any(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            name.starts_with("checkpoint.json.") && name.ends_with(".tmp")
        });
        if temporary {
            // Killed between the temporary file's creation and its rename: the
            // checkpoint in force must still be whole.
            inside_checkpoint += 1;
            serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(dir.join("checkpoint.json")).unwrap()).unwrap();
        }
        let mut resume = Command::new(BIN);
        resume.arg("train").arg("--resume").arg("--out").arg(&dir);
        assert!(run(resume).success(), "resume after a kill at write {n}");
        assert_eq!(outcome(&dir), expected, "kill at write {n}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
    assert!(killed >= 10, "only {killed} of the runs were killed: the injection missed");
    assert!(inside_checkpoint >= 1, "no kill landed inside a checkpoint write");
    for dir in [reference, start] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}
