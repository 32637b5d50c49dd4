//! Same seed, same bits, on every CPU path: what any CI machine can check.
//!
//! - Forced paths: `RMRL_GTS_SIMD` runs the trainer on each path this CPU has
//!   (baseline always, AVX2 and AVX-512 where present); the runs' files must be
//!   byte-identical (timings.csv and provenance.json, which differ by design, aside).
//! - Golden replay: committed runs are re-trained for their first epochs by
//!   `rmrl-gts verify` and must give their committed rows bit for bit, so CI on
//!   whatever CPU it gets checks what was committed.

mod common;

use common::{BIN, copy_tree, scratch};
use rmrl_gts_trainer::numerics::simd::SimdPath;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The paths this CPU can run, as `RMRL_GTS_SIMD` names them.
fn paths() -> Vec<&'static str> {
    SimdPath::ALL.into_iter().filter(|p| p.supported()).map(SimdPath::name).collect()
}

fn rmrl_gts(args: &[&str], simd: Option<&str>) -> (bool, String) {
    let mut c = Command::new(BIN);
    c.args(args);
    match simd {
        Some(p) => c.env("RMRL_GTS_SIMD", p),
        None => c.env_remove("RMRL_GTS_SIMD"),
    };
    let out = c.output().expect("run the trainer");
    (out.status.success(), format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr)))
}

/// A run's files by name, with their bytes.
type Files = Vec<(String, Vec<u8>)>;

/// The files of a run that the seed fixes: config, CSVs, and the checkpoint
/// without its byte length of timings.csv.
fn deterministic(dir: &Path) -> Files {
    let mut out = Vec::new();
    for name in ["config.toml", "training.csv", "epochs.csv", "checkpoint.json"] {
        let mut bytes = std::fs::read(dir.join(name)).unwrap();
        if name == "checkpoint.json" {
            let mut value: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
            assert!(value["csv_lengths"].as_object_mut().unwrap().remove("timings").is_some());
            bytes = serde_json::to_vec(&value).unwrap();
        }
        out.push((name.to_string(), bytes));
    }
    out
}

/// Trains `args` once per path and requires identical runs, and provenance
/// that names each run's path.
fn same_bits_on_every_path(name: &str, args: &[&str]) {
    let root = scratch(name);
    let mut reference: Option<(String, Files)> = None;
    for path in paths() {
        let out = root.join(path);
        let mut all = vec!["train", "--out", out.to_str().unwrap()];
        all.extend_from_slice(args);
        let (ok, text) = rmrl_gts(&all, Some(path));
        assert!(ok, "{name} on {path}: {text}");
        let provenance: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("provenance.json")).unwrap()).unwrap();
        assert_eq!(provenance["stretches"][0]["numerics"], path, "{name}: provenance names the path");
        let files = deterministic(&out);
        match &reference {
            None => reference = Some((path.to_string(), files)),
            Some((first, expected)) => {
                for ((file, a), (_, b)) in expected.iter().zip(&files) {
                    assert!(a == b, "{name}: {file} on {path} differs from {first}");
                }
            }
        }
    }
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn three_epochs_of_navigation_are_byte_identical_on_every_path() {
    // The full default configuration (20 tasks × 20 episodes × 100 steps):
    // 2000-row batches, so the products' inner sums span several 256-blocks.
    same_bits_on_every_path("navigation", &["--env", "navigation", "--epochs", "3"]);
}

#[cfg(feature = "mujoco")]
#[test]
fn an_epoch_of_halfcheetah_vel_is_byte_identical_on_every_path() {
    // 4 tasks × 5 episodes × 200 steps: 1000-row batches through the 20-64-64-6
    // net, whose output layer goes through matrixmultiply; small enough for
    // the baseline path's emulated FMAs.
    same_bits_on_every_path(
        "halfcheetah",
        &["--env", "halfcheetah-vel", "--epochs", "200", "--stop-after", "1", "--tasks", "4", "--episodes", "5"],
    );
}

#[test]
fn a_path_the_cpu_lacks_or_a_bad_name_is_refused_with_the_names() {
    let out = scratch("refused");
    let dir = out.join("run");
    let args = ["train", "--out", dir.to_str().unwrap(), "--epochs", "1", "--tasks", "2", "--episodes", "2", "--horizon", "5"];
    let (ok, text) = rmrl_gts(&args, Some("sse9"));
    assert!(!ok && text.contains("RMRL_GTS_SIMD=\"sse9\": not a path; one of baseline, avx2, avx512"), "{text}");
    assert!(!dir.exists(), "a refused run writes nothing");
    for path in ["avx2", "avx512"] {
        if !paths().contains(&path) {
            let (ok, text) = rmrl_gts(&args, Some(path));
            assert!(!ok && text.contains("this CPU cannot run that path"), "{text}");
        }
    }
}

fn results() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../results")
}

/// `verify` on a committed run: it must say "identical" and leave the folder as it was.
fn replays(run: &str, epochs: &str) {
    let dir = results().join(run);
    let before: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    let (ok, text) = rmrl_gts(&["verify", "--run", dir.to_str().unwrap(), "--epochs", epochs], None);
    assert!(ok && text.contains(": identical: "), "{run}: {text}");
    let after: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(before, after, "verify wrote into {run}");
}

#[test]
fn the_golden_run_replays_whole_theta_and_engine_included() {
    // tests/golden/navigation-small: 3 epochs, 4 tasks × 5 episodes × 100 steps,
    // trained on AVX-512; scripts/test-aarch64.sh replays it under qemu too.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/golden/navigation-small");
    let (ok, text) = rmrl_gts(&["verify", "--run", dir.to_str().unwrap()], None);
    assert!(ok && text.contains("identical: 3 of 3 epochs") && text.contains("θ and the engine compared too"), "{text}");
}

#[test]
fn committed_navigation_runs_replay_bit_for_bit() {
    replays("navigation-100/uniform", "2");
    replays("campaigns/navigation-boxes/runs/L0.5-rmrl_gts-200/seed0", "1");
}

#[cfg(feature = "mujoco")]
#[test]
fn a_committed_halfcheetah_vel_run_replays_bit_for_bit() {
    replays("campaigns/halfcheetah-vel/runs/rmrl_gts-200/seed0", "1");
}

#[test]
fn verify_names_the_first_value_that_differs() {
    let copy = scratch("tampered");
    copy_tree(&results().join("navigation-100/uniform"), &copy);
    // Row 3 of training.csv (epoch 0, task 2): one digit of its post score changed.
    let path = copy.join("training.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut fields: Vec<String> = lines[3].split(',').map(str::to_string).collect();
    let post = fields[4].clone();
    let last = post.chars().last().unwrap();
    fields[4] = format!("{}{}", &post[..post.len() - 1], if last == '1' { '2' } else { '1' });
    lines[3] = fields.join(",");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let (ok, text) = rmrl_gts(&["verify", "--run", copy.to_str().unwrap(), "--epochs", "1"], None);
    assert!(!ok, "{text}");
    assert!(text.contains("first difference in training.csv row 3 column post"), "{text}");
    assert!(text.contains(&format!("recorded {}, recomputed {post}", fields[4])), "{text}");
    std::fs::remove_dir_all(&copy).unwrap();
}
