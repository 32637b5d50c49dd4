//! `rmrl-gts campaign` end to end on a tiny plan: a campaign killed again and
//! again (SIGKILL and SIGINT, or SIGTERM where SIGINT is ignored; mid-run,
//! between runs, while evaluating) and
//! started again each time ends with the same files, bit for bit, as one run
//! straight through; `--status` counts what is done.

mod common;

use common::{BIN, hold, scratch};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const PLAN: &str = r#"
title = "tiny campaign"
seeds = [0, 1]
[base]
env = "navigation"
epochs = 8
tasks = 4
episodes = 2
horizon = 10
hidden = [8]
checkpoint_every = 2
[[arm]]
name = "uniform"
config = { strategy = "uniform" }
[[arm]]
name = "rmrl_gts"
stage = 1
config = { strategy = "rmrl_gts" }
[[compare]]
baseline = "uniform"
candidate = "rmrl_gts"
[[figure]]
kind = "overlay"
name = "overlay_L0.5"
title = "tiny overlay"
arms = ["uniform", "rmrl_gts"]
[[figure]]
kind = "samples"
name = "samples_v1.5"
seed = 1
arms = ["uniform", "rmrl_gts"]
"#;

fn campaign(plan: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut command = Command::new(BIN);
    command.arg("campaign").arg(plan).arg("--out").arg(out).args(extra).stdout(Stdio::piped()).stderr(Stdio::null());
    command
}

/// Every file under `dir` (write_atomic's leftover temporaries aside) with
/// its content, but those that differ between two runs of the same seed:
/// timings.csv (wall times), provenance.json (one stretch per process) and
/// checkpoint.json's byte length of timings.csv.
fn contents(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = path.file_name().unwrap();
            if path.extension().is_some_and(|e| e == "tmp") || name == "timings.csv" || name == "provenance.json" {
                continue;
            }
            let mut bytes = std::fs::read(&path).unwrap();
            if name == "checkpoint.json" {
                let mut value: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                let lengths = value["csv_lengths"].as_object_mut().unwrap();
                assert!(lengths.remove("timings").is_some() && lengths.contains_key("epochs"));
                bytes = serde_json::to_vec(&value).unwrap();
            }
            files.insert(path.strip_prefix(dir).unwrap().to_path_buf(), bytes);
        }
    }
    files
}

/// Whether this process ignores SIGINT, and so every child it starts does
/// too (ignored signals survive exec): a shell without job control starts
/// its `cmd &` jobs that way, `setsid nohup sh -c '… &'` included. Linux's
/// `/proc/self/status` says so in SigIgn (bit 1 is SIGINT); elsewhere no.
fn sigint_ignored() -> bool {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let mask = status.lines().find_map(|l| l.strip_prefix("SigIgn:")).and_then(|m| u64::from_str_radix(m.trim(), 16).ok());
    mask.is_some_and(|m| m & (1 << 1) != 0)
}

/// Epochs checkpointed so far over every run of the campaign in `out`.
fn checkpointed_epochs(out: &Path) -> u64 {
    let mut total = 0;
    for arm in ["uniform", "rmrl_gts"] {
        for seed in [0, 1] {
            let path = out.join("runs").join(arm).join(format!("seed{seed}")).join("checkpoint.json");
            if let Ok(text) = std::fs::read_to_string(path) {
                let value: serde_json::Value = serde_json::from_str(&text).unwrap();
                total += value["epoch"].as_u64().unwrap();
            }
        }
    }
    total
}

/// A scratch folder holding `plan.toml` with `text`: the folder and the plan's path.
fn scratch_plan(name: &str, text: &str) -> (PathBuf, PathBuf) {
    let dir = scratch(name);
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, text).unwrap();
    (dir, plan)
}

fn status(plan: &Path, out: &Path) -> String {
    let output = campaign(plan, out, &["--status"]).output().unwrap();
    assert!(output.status.success());
    String::from_utf8(output.stdout).unwrap()
}

#[test]
fn a_campaign_killed_and_resumed_again_and_again_ends_bit_identical_to_one_run_straight() {
    let (dir, plan) = scratch_plan("kill", PLAN);

    let straight = dir.join("straight");
    assert!(status(&plan, &straight).contains("32 epochs left: no epoch of this plan is measured yet, so no estimate."));
    let output = campaign(&plan, &straight, &[]).output().unwrap();
    assert!(output.status.success());
    assert!(String::from_utf8(output.stdout).unwrap().contains("## RMRL-GTS against MAML (uniform)"));
    let expected = contents(&straight);
    for file in ["table.md", "compare/rmrl_gts-vs-uniform/paired.md", "arms/uniform/heatmap.png", "figures/overlay_L0.5.svg"] {
        assert!(expected.contains_key(Path::new(file)), "{file} is written");
    }
    // Every figure table.md shows is there, names with dots included.
    let table = String::from_utf8(expected[Path::new("table.md")].clone()).unwrap();
    let links: Vec<&str> = table.split("](").skip(1).map(|rest| &rest[..rest.find(')').unwrap()]).collect();
    assert_eq!(links.len(), 5, "{table}");
    for link in links {
        assert!(expected.contains_key(Path::new(link)), "table.md shows {link}, which is not written");
    }
    assert!(status(&plan, &straight).contains("4 of 4 runs finished and evaluated; 0 to train, 0 to evaluate."));

    // Kill the campaign as soon as each new checkpoint lands (or at once when
    // none does), alternating SIGKILL and SIGINT, until it finishes by itself.
    // Where SIGINT reaches the campaign ignored (the test started from a
    // background job), SIGTERM stands in for it: the trainer handles neither,
    // so each ends it as Ctrl-C would. An ignored SIGINT once let a killed
    // campaign run to its end and failed the count below (6 kills, 2 mid-run).
    let gentle = if sigint_ignored() { "-TERM" } else { "-INT" };
    let killed = dir.join("killed");
    let (mut kills, mut mid_run_kills, mut end_kills) = (0, 0, 0u64);
    for attempt in 0.. {
        assert!(attempt < 60, "the campaign never finished");
        let before = checkpointed_epochs(&killed);
        let mut child = campaign(&plan, &killed, &[]).spawn().unwrap();
        let clock = Instant::now();
        let finished = loop {
            if let Some(exit) = child.try_wait().unwrap() {
                assert!(exit.success(), "attempt {attempt}: the campaign failed");
                break true;
            }
            let now = checkpointed_epochs(&killed);
            // Once every epoch is checkpointed the campaign evaluates and
            // reports: kill it there too, a little later each time.
            let at_end = now == 32 && end_kills < 4 && clock.elapsed() > Duration::from_millis(5 + 25 * end_kills);
            if now > before || at_end {
                let signal = if kills % 2 == 0 { "-KILL" } else { gentle };
                Command::new("kill").arg(signal).arg(child.id().to_string()).status().unwrap();
                child.wait().unwrap();
                kills += 1;
                mid_run_kills += usize::from(!now.is_multiple_of(8));
                end_kills += u64::from(at_end && now == before);
                break false;
            }
            std::thread::sleep(Duration::from_millis(1));
        };
        if finished {
            break;
        }
    }
    eprintln!(
        "{kills} kills (SIGKILL and SIG{}), {mid_run_kills} in the middle of a run, {end_kills} after the last checkpoint",
        &gentle[1..]
    );
    assert!(kills >= 8 && mid_run_kills >= 2, "{kills} kills, {mid_run_kills} in the middle of a run");
    let got = contents(&killed);
    assert_eq!(got.keys().collect::<Vec<_>>(), expected.keys().collect::<Vec<_>>());
    for (path, bytes) in &expected {
        assert!(got[path] == *bytes, "{} differs after {kills} kills", path.display());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn stage_runs_a_later_stage_before_an_earlier_one() {
    let (dir, plan) = scratch_plan("stage-first", PLAN);
    let out = dir.join("out");
    let output = campaign(&plan, &out, &["--stage", "1"]).stderr(Stdio::piped()).output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let report = status(&plan, &out);
    assert!(report.contains("| uniform | 2 | 0 | 0 | 0/16 |"), "stage 0 untouched: {report}");
    assert!(report.contains("| rmrl_gts | 2 | 2 | 2 | 16/16 |"), "stage 1 done: {report}");
    let both = campaign(&plan, &out, &["--stage", "1", "--last-stage", "1"]).stderr(Stdio::piped()).output().unwrap();
    assert!(!both.status.success(), "--stage and --last-stage together are refused");
}

#[test]
fn status_and_stages_report_and_limit_what_is_done() {
    let (dir, plan) = scratch_plan("stages", PLAN);
    let out = dir.join("out");
    // Stage 0 only: the uniform arm; the report has no pair yet.
    let output = campaign(&plan, &out, &["--last-stage", "0"]).stderr(Stdio::piped()).output().unwrap();
    assert!(output.status.success());
    // stderr is a pipe, so the bar is hidden and a log gets a line per checkpoint and per finished run.
    let log = String::from_utf8(output.stderr).unwrap();
    let lines: Vec<&str> = log.lines().collect();
    assert_eq!(lines.len(), 2 * (4 + 1), "4 checkpoints and one finish per run: {log}");
    assert!(lines[0].starts_with("uniform/seed0: epoch 2/8: return before "), "{log}");
    assert!(lines[0].contains("; checkpointed [2/16 epochs, "), "{log}");
    assert!(lines[4].starts_with("uniform/seed0: trained and evaluated [8/16 epochs, "), "{log}");
    assert!(lines[9].starts_with("uniform/seed1: trained and evaluated [16/16 epochs, "), "{log}");
    let table = String::from_utf8(output.stdout).unwrap();
    assert!(table.contains("2 of 4 runs evaluated — a partial campaign"), "{table}");
    assert!(table.contains("No seed is evaluated in both arms yet."));
    let report = status(&plan, &out);
    assert!(report.contains("| uniform | 2 | 2 | 2 | 16/16 |"), "{report}");
    assert!(report.contains("| rmrl_gts | 2 | 0 | 0 | 0/16 |"), "{report}");
    assert!(report.contains("2 of 4 runs finished and evaluated; 2 to train, 2 to evaluate."), "{report}");
    assert!(report.contains("16 epochs left: about"), "an estimate from the uniform arm's epochs: {report}");
    assert!(report.contains("- stage 0: 0 epochs, about 0.00 h\n- stage 1: 16 epochs, about"), "{report}");
    assert!(report.contains("Unfinished, in campaign order: rmrl_gts/seed0 (0/8), rmrl_gts/seed1 (0/8)."), "{report}");

    // A run another process holds (this test, as a second campaign would) is refused and left alone.
    let held = hold(&out.join("runs/uniform/seed0"));
    let before = contents(&out);
    let output = campaign(&plan, &out, &["--last-stage", "0"]).stderr(Stdio::piped()).output().unwrap();
    assert!(!output.status.success());
    let message = String::from_utf8(output.stderr).unwrap();
    assert!(message.contains("seed0: another rmrl-gts process is writing this run"), "{message}");
    assert!(contents(&out) == before, "a refused campaign changed its folder");
    drop(held);

    // A run folder holding another configuration is refused, not overwritten.
    let other = PLAN.replace("epochs = 8", "epochs = 9");
    std::fs::write(&plan, other).unwrap();
    let output = campaign(&plan, &out, &[]).stderr(Stdio::piped()).output().unwrap();
    assert!(!output.status.success());
    let message = String::from_utf8(output.stderr).unwrap();
    assert!(message.contains("holds a run of another configuration than the plan's arm uniform"), "{message}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn arms_of_several_n_epoch_give_the_scores_against_n_epoch_figure() {
    // Fig. 8's form on a tiny plan: two strategies at N_epoch 2 and 4, scores at two difficulties.
    let mut text = PLAN.split("[[arm]]").next().unwrap().replace("seeds = [0, 1]", "seeds = [0]").replace("epochs = 8\n", "");
    for (strategy, epochs) in [("uniform", 2), ("uniform", 4), ("rmrl_gts", 2), ("rmrl_gts", 4)] {
        text += &format!("[[arm]]\nname = \"{strategy}-{epochs}\"\nconfig = {{ strategy = \"{strategy}\", epochs = {epochs} }}\n");
    }
    text += "[[figure]]\nkind = \"epochs\"\nname = \"fig8\"\ntitle = \"against N_epoch\"\n";
    text += "arms = [\"uniform-2\", \"uniform-4\", \"rmrl_gts-2\", \"rmrl_gts-4\"]\nat = [0.0, 1.0]\n";
    let (dir, plan) = scratch_plan("epochs", &text);
    let out = dir.join("out");
    let output = campaign(&plan, &out, &[]).output().unwrap();
    assert!(output.status.success());
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(table.contains("against N_epoch: ![fig8](figures/fig8.png)"), "{table}");
    for ext in ["png", "svg"] {
        assert!(out.join("figures").join("fig8").with_extension(ext).metadata().unwrap().len() > 1000);
    }
    // A difficulty no test task has is refused with its name.
    let bad = std::fs::read_to_string(&plan).unwrap().replace("at = [0.0, 1.0]", "at = [0.3]");
    std::fs::write(&plan, bad).unwrap();
    let output = campaign(&plan, &out, &["--report-only"]).stderr(Stdio::piped()).output().unwrap();
    assert!(!output.status.success());
    assert!(String::from_utf8(output.stderr).unwrap().contains("figure fig8: no test task has difficulty 0.3"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_report_keeps_nothing_drawn_from_runs_that_were_removed() {
    let (dir, plan) = scratch_plan("removed", PLAN);
    let out = dir.join("out");
    assert!(campaign(&plan, &out, &[]).output().unwrap().status.success());
    let arm = out.join("arms/rmrl_gts");
    let pair = out.join("compare/rmrl_gts-vs-uniform");
    let samples = |arm: &str| out.join(format!("figures/samples_v1.5-{arm}.png"));
    for drawn in [&arm.join("heatmap.png"), &pair.join("paired.md"), &samples("rmrl_gts"), &samples("uniform")] {
        assert!(drawn.exists(), "{} missing after the whole campaign", drawn.display());
    }

    // The RMRL-GTS runs removed (as a run of an older contract is, to be trained anew):
    // the report drops that arm's folder, the pair and its panel of the samples figure.
    std::fs::remove_dir_all(out.join("runs/rmrl_gts")).unwrap();
    let output = campaign(&plan, &out, &["--report-only"]).output().unwrap();
    assert!(output.status.success());
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(table.contains("2 of 4 runs evaluated") && table.contains("No seed is evaluated in both arms yet."), "{table}");
    assert!(!arm.exists() && !pair.exists() && !samples("rmrl_gts").exists());
    assert!(!out.join("figures/samples_v1.5-rmrl_gts.svg").exists());
    assert!(samples("uniform").exists() && out.join("figures/overlay_L0.5.png").exists() && out.join("arms/uniform/heatmap.png").exists());

    // No run left: no figure left either, and table.md says so.
    std::fs::remove_dir_all(out.join("runs/uniform")).unwrap();
    assert!(campaign(&plan, &out, &["--report-only"]).output().unwrap().status.success());
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(table.contains("No run is evaluated yet."), "{table}");
    for gone in ["arms/uniform", "figures/overlay_L0.5.png", "figures/overlay_L0.5.svg", "figures/samples_v1.5-uniform.png"] {
        assert!(!out.join(gone).exists(), "{gone} outlived its runs");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
