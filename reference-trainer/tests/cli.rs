//! The command line end to end on a tiny run: train, resume, eval, and the
//! files and figures each writes.

use rmrl_gts_trainer::cli::{AggregateArgs, EvalArgs, RunFiles, TrainArgs, aggregate, eval, train};
use std::path::PathBuf;

fn tiny(out: PathBuf) -> TrainArgs {
    TrainArgs { out, epochs: Some(4), tasks: Some(4), episodes: Some(3), horizon: Some(20), checkpoint_every: Some(2), ..Default::default() }
}

#[test]
fn train_resume_and_eval_write_their_results() {
    let dir = std::env::temp_dir().join(format!("rmrl-gts-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let files = RunFiles::new(&dir);

    // Two epochs, stop; resume to the end.
    let first = train(&TrainArgs { stop_after: Some(2), ..tiny(dir.clone()) }).unwrap();
    assert_eq!(first.epoch, 2);
    assert!(train(&tiny(dir.clone())).is_err(), "an existing run is not overwritten");
    let resumed = train(&TrainArgs { resume: true, ..tiny(dir.clone()) }).unwrap();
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

    let records = eval(&EvalArgs { run: dir.clone(), episodes: Some(2), seed: 1, stride: 25 }).unwrap();
    assert_eq!(records.len(), 25, "every 25th of the 625 grid tasks");
    assert!(records.iter().all(|r| r.pre.is_finite() && r.post.is_finite()));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&files.summary).unwrap()).unwrap();
    assert!(summary["mean_post"].as_f64().unwrap() < 0.0);
    for ext in ["png", "svg"] {
        assert!(files.heatmap.with_extension(ext).metadata().unwrap().len() > 1000);
    }

    // A second seed, then SPEC §8's aggregate: mean per task over seeds, then the metric.
    let other = dir.join("seed1");
    train(&TrainArgs { seed: Some(1), ..tiny(other.clone()) }).unwrap();
    let other_records = eval(&EvalArgs { run: other.clone(), episodes: Some(2), seed: 1, stride: 25 }).unwrap();
    let out = dir.join("aggregate");
    aggregate(&AggregateArgs { runs: vec![dir.clone(), other], out: out.clone() }).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let mean = |r: &[rmrl_gts_trainer::eval::EvalRecord]| r.iter().map(|r| r.post).sum::<f64>() / r.len() as f64;
    let expected = 0.5 * (mean(&records) + mean(&other_records));
    assert!((summary["mean_post"].as_f64().unwrap() - expected).abs() < 1e-9);
    std::fs::remove_dir_all(&dir).unwrap();
}
