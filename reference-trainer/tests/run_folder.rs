//! The experiment layer end to end on a tiny run folder, as the command line
//! drives it: train, resume, eval, aggregate, and the files and figures each writes.

use rmrl_gts_trainer::error::Error;
use rmrl_gts_trainer::experiment::evaluation::{EvalRequest, aggregate_runs, eval};
use rmrl_gts_trainer::experiment::run_dir::RunFiles;
use rmrl_gts_trainer::experiment::training::{Overrides, TrainRequest, train};
use std::path::PathBuf;

fn tiny(out: PathBuf) -> TrainRequest {
    TrainRequest {
        out,
        overrides: Overrides {
            epochs: Some(4),
            tasks: Some(4),
            episodes: Some(3),
            horizon: Some(20),
            checkpoint_every: Some(2),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Episodes 2 on every 25th test task.
fn quick(run: &std::path::Path, seed: Option<u64>) -> EvalRequest {
    EvalRequest { episodes: Some(2), seed, stride: 25, ..EvalRequest::of(run) }
}

#[test]
fn train_resume_and_eval_write_their_results() {
    let dir = std::env::temp_dir().join(format!("rmrl-gts-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let files = RunFiles::new(&dir);

    // Two epochs, stop; resume to the end.
    let first = train(&TrainRequest { stop_after: Some(2), ..tiny(dir.clone()) }).unwrap();
    assert_eq!(first.epoch, 2);
    assert!(train(&tiny(dir.clone())).is_err(), "an existing run is not overwritten");
    // A row torn by a kill mid-append, and a whole row of an epoch after the checkpoint:
    // resume cuts both and keeps the checkpointed history.
    use std::io::Write;
    let append = |path: &std::path::Path, text: &str| {
        std::fs::OpenOptions::new().append(true).open(path).unwrap().write_all(text.as_bytes()).unwrap()
    };
    append(&files.training, "2,0.1,0.2,-3");
    append(&files.epochs, "2,-1.0,-2.0,true,1.0,0.001,0.1,0.0,0.1,0.1,0.1,0.1\n");
    let resumed = train(&TrainRequest { resume: true, ..tiny(dir.clone()) }).unwrap();
    assert_eq!(resumed.epoch, 4);

    // The same run without the interruption ends with the same parameters.
    let straight_dir = dir.join("straight");
    let straight = train(&tiny(straight_dir)).unwrap();
    assert_eq!(straight.theta, resumed.theta);

    let epochs = std::fs::read_to_string(&files.epochs).unwrap();
    assert_eq!(epochs.lines().count(), 1 + 4, "header and one row per epoch");
    let training = std::fs::read_to_string(&files.training).unwrap();
    assert_eq!(training.lines().count(), 1 + 4 * 4, "header and one row per task and epoch");
    for ext in ["png", "svg"] {
        assert!(files.curve.with_extension(ext).metadata().unwrap().len() > 1000);
        assert!(files.samples.with_extension(ext).metadata().unwrap().len() > 1000);
    }

    let records = eval(&quick(&dir, None)).unwrap();
    assert_eq!(records.len(), 25, "every 25th of the 625 grid tasks");
    assert!(records.iter().all(|r| r.pre.is_finite() && r.post.is_finite()));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&files.summary).unwrap()).unwrap();
    assert!(summary["mean_post"].as_f64().unwrap() < 0.0);
    for ext in ["png", "svg"] {
        assert!(files.heatmap.with_extension(ext).metadata().unwrap().len() > 1000);
    }

    // A second seed, then SPEC §8's aggregate: mean per task over seeds, then the metric.
    let other = dir.join("seed1");
    train(&{
        let mut r = tiny(other.clone());
        r.overrides.seed = Some(1);
        r
    })
    .unwrap();
    let other_records = eval(&quick(&other, None)).unwrap();
    // The evaluation's streams default to the training seed (SPEC §8): seed 1's run
    // evaluated with --seed 1 gives the same records bit for bit, and with another seed not.
    let explicit = eval(&quick(&other, Some(1))).unwrap();
    let bits = |r: &[rmrl_gts_trainer::train::eval::EvalRecord]| r.iter().map(|r| (r.pre.to_bits(), r.post.to_bits())).collect::<Vec<_>>();
    assert_eq!(bits(&explicit), bits(&other_records));
    let elsewhere = eval(&quick(&other, Some(7))).unwrap();
    assert_ne!(bits(&elsewhere), bits(&other_records));
    eval(&quick(&other, None)).unwrap();
    let out = dir.join("aggregate");
    aggregate_runs(&[dir.clone(), other], &out, None, false).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let mean = |r: &[rmrl_gts_trainer::train::eval::EvalRecord]| r.iter().map(|r| r.post).sum::<f64>() / r.len() as f64;
    let expected = 0.5 * (mean(&records) + mean(&other_records));
    assert!((summary["mean_post"].as_f64().unwrap() - expected).abs() < 1e-9);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn resuming_a_checkpoint_of_an_older_engine_says_so_in_one_line() {
    let dir = std::env::temp_dir().join(format!("rmrl-gts-cli-old-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    train(&TrainRequest { stop_after: Some(2), ..tiny(dir.clone()) }).unwrap();
    // Rewrite the snapshot's format version (bytes 8..12, hex digits 16..24) to 1.
    let path = dir.join("checkpoint.json");
    let mut checkpoint: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let hex = checkpoint["engine"].as_str().unwrap().to_string();
    checkpoint["engine"] = serde_json::Value::String(format!("{}01000000{}", &hex[..16], &hex[24..]));
    std::fs::write(&path, serde_json::to_string(&checkpoint).unwrap()).unwrap();
    let error = train(&TrainRequest { resume: true, ..tiny(dir.clone()) }).unwrap_err();
    assert!(matches!(error.root(), Error::Run(_)), "{error:?}");
    let error = error.to_string();
    assert!(error.contains("snapshot format version 1, this build reads versions 2 to 3"), "{error}");
    assert!(!error.contains('\n'), "{error}");
    // A snapshot that is not hex (here a non-ASCII character) is an error, not a panic.
    checkpoint["engine"] = serde_json::Value::String(format!("é{}", &hex[2..]));
    std::fs::write(&path, serde_json::to_string(&checkpoint).unwrap()).unwrap();
    let error = train(&TrainRequest { resume: true, ..tiny(dir.clone()) }).unwrap_err().to_string();
    assert!(error.contains("the snapshot is not hex"), "{error}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_3d_navigation_run_records_three_coordinates_a_task() {
    use rmrl_gts_trainer::algorithm::env::EnvKind;
    let dir = std::env::temp_dir().join(format!("rmrl-gts-3d-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let files = RunFiles::new(&dir);
    let mut request = tiny(dir.clone());
    request.overrides.env = Some(EnvKind::Navigation3d);
    let state = train(&request).unwrap();
    assert_eq!(state.epoch, 4);
    let training = std::fs::read_to_string(&files.training).unwrap();
    assert_eq!(training.lines().next(), Some("epoch,task_x,task_y,task_z,pre,post"));
    // Epoch 0 is the 4-task grid of SPEC §9 (4 = 1 · 2 · 2: 2 cells on x and y, 1 on z, at z = 0.25).
    let first: Vec<f64> = training.lines().nth(1).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(&first[..4], &[0.0, 0.0, -0.25, 0.25]);
    let records = eval(&quick(&dir, None)).unwrap();
    assert!(records.iter().all(|r| r.task_z.is_some()) && records.len() == (9 * 9 * 7usize).div_ceil(25));
    let summary = std::fs::read_to_string(&files.summary).unwrap();
    assert!(summary.contains("mean_post_in_box"), "{summary}");
    assert!(std::fs::read_to_string(&files.eval).unwrap().starts_with("task_x,task_y,task_z,pre,post"));
    let _ = std::fs::remove_dir_all(&dir);
}
