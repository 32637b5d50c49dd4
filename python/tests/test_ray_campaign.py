"""`python -m rmrl_gts.campaign` on a local Ray instance (2 CPUs) ends with the
same results, bit for bit, as `rmrl-gts campaign` on the same plan; and so it
does when a task's worker process is SIGKILLed mid-run, with the retry in its log."""

import json
import os
import pathlib
import re
import signal
import subprocess
import sys
import threading
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BINARY = os.environ.get("RMRL_GTS_BIN", str(ROOT / "target" / "release" / "rmrl-gts"))

PLAN = """
title = "two runs"
seeds = [0, 1]
[base]
env = "navigation"
epochs = 30
tasks = 6
episodes = 6
horizon = 60
hidden = [16]
checkpoint_every = 3
[[arm]]
name = "rmrl_gts"
config = { strategy = "rmrl_gts" }
[[figure]]
kind = "overlay"
name = "overlay"
title = "two runs"
arms = ["rmrl_gts"]
"""


def contents(folder):
    """Every result file with its bytes but those that differ between two runs
    of one seed: timings.csv (wall times), provenance.json (one stretch per
    process) and checkpoint.json's byte length of timings.csv; the scheduler's
    log and write_atomic's leftovers aside."""
    files = {}
    for path in sorted(folder.rglob("*")):
        if path.is_dir() or path.suffix == ".tmp" or path.name in ("ray-campaign.log", "timings.csv", "provenance.json"):
            continue
        data = path.read_bytes()
        if path.name == "checkpoint.json":
            value = json.loads(data)
            del value["csv_lengths"]["timings"]
            data = json.dumps(value).encode()
        files[str(path.relative_to(folder))] = data
    return files


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    if not os.path.exists(BINARY):
        pytest.fail(f"{BINARY} is missing: `cargo build --release -p rmrl-gts-trainer`, or set RMRL_GTS_BIN")
    folder = tmp_path_factory.mktemp("ray")
    path = folder / "plan.toml"
    path.write_text(PLAN)
    reference = folder / "reference"
    subprocess.run([BINARY, "campaign", str(path), "--out", str(reference)], check=True, capture_output=True, timeout=300)
    return path, contents(reference)


def ray_campaign(plan, out, timeout=300):
    command = [sys.executable, "-m", "rmrl_gts.campaign", str(plan), "--out", str(out), "--binary", BINARY, "--num-cpus", "2"]
    # From the run folder, so `-m` finds the installed package, not a source tree.
    return subprocess.Popen(command, cwd=out, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def test_a_ray_campaign_ends_bit_identical_to_rmrl_gts_campaign(plan, tmp_path):
    path, expected = plan
    process = ray_campaign(path, tmp_path)
    output, _ = process.communicate(timeout=300)
    assert process.returncode == 0, output
    assert "[2/2]" in output and "# two runs" in output
    got = contents(tmp_path)
    assert sorted(got) == sorted(expected)
    for name, data in expected.items():
        assert got[name] == data, name
    log = (tmp_path / "ray-campaign.log").read_text()
    assert log.count(" start ") == 2 and log.count(" finished ") == 2 and "retry" not in log


def test_a_killed_worker_is_retried_and_the_run_resumes_from_its_checkpoint(plan, tmp_path):
    path, expected = plan
    killed = {}

    def kill_a_worker_mid_run():
        """Waits for run seed0 to checkpoint epoch 6 or later, then SIGKILLs its task's worker."""
        deadline = time.monotonic() + 240
        checkpoint = tmp_path / "runs" / "rmrl_gts" / "seed0" / "checkpoint.json"
        while time.monotonic() < deadline and "pid" not in killed:
            try:
                epoch = json.loads(checkpoint.read_text())["epoch"]
                log = (tmp_path / "ray-campaign.log").read_text()
            except (OSError, ValueError, KeyError):
                time.sleep(0.005)
                continue
            match = re.search(r"start rmrl_gts/seed0 pid (\d+)", log)
            if match and 6 <= epoch < 30:
                killed["pid"], killed["epoch"] = int(match.group(1)), epoch
                os.kill(killed["pid"], signal.SIGKILL)
            time.sleep(0.005)

    killer = threading.Thread(target=kill_a_worker_mid_run)
    process = ray_campaign(path, tmp_path)
    killer.start()
    output, _ = process.communicate(timeout=300)
    killer.join()
    assert process.returncode == 0, output
    assert "pid" in killed, "the run finished before it could be killed"
    log = (tmp_path / "ray-campaign.log").read_text()
    assert "retry rmrl_gts/seed0 attempt 2: resuming from its last checkpoint" in log, log
    got = contents(tmp_path)
    assert sorted(got) == sorted(expected)
    for name, data in expected.items():
        assert got[name] == data, f"{name} differs after the worker was killed at epoch {killed['epoch']}"
