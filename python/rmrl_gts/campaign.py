"""Run a campaign's runs as Ray tasks: ``python -m rmrl_gts.campaign PLAN --out DIR``.

The plan files and run folders are `rmrl-gts campaign`'s (configs/paper/*.toml).
This module schedules and nothing else: the trainer binary expands the plan
(``--list``), each Ray task trains one run, resuming from its checkpoint
(``--run ARM/seedK``), and the binary aggregates at the end (``--report-only``),
so the results are those of ``rmrl-gts campaign`` on the same plan, bit for bit.

Without ``--address`` a local Ray instance is started on this machine. With
``--address`` the tasks go to that cluster: then DIR (and PLAN, and the binary)
must be on a file system every node reads and writes at the same path. A task
whose worker dies (node lost, process killed) is retried by Ray and resumes
from the run's last checkpoint; the trainer runs as the worker's child and dies
with it, so no orphan writes beside the retry.
"""

from __future__ import annotations

import argparse
import ctypes
import fcntl
import json
import logging
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

LOG_NAME = "ray-campaign.log"


def _die_with_parent() -> None:
    """In the trainer's process: SIGKILL it when the Ray worker that started it dies."""
    libc = ctypes.CDLL(None, use_errno=True)
    pr_set_pdeathsig = 1
    libc.prctl(pr_set_pdeathsig, signal.SIGKILL)


def _log(out: Path, line: str) -> int:
    """Appends a line to DIR/ray-campaign.log (locked: tasks write concurrently);
    returns how many lines before it start with the same first two words."""
    path = out / LOG_NAME
    with open(path, "a+") as log:
        fcntl.flock(log, fcntl.LOCK_EX)
        log.seek(0)
        key = line.split()[:2]  # stored lines carry a time stamp before these two words
        seen = sum(1 for previous in log if previous.split()[1:3] == key)
        log.write(f"{time.strftime('%H:%M:%S')} {line}\n")
        log.flush()
        return seen


def train_run(binary: str, plan: str, out: str, name: str, threads: int) -> str:
    """The body of one Ray task: train (or resume) and evaluate one run."""
    out_dir = Path(out)
    attempt = 1 + _log(out_dir, f"start {name} pid {os.getpid()}")
    if attempt > 1:
        _log(out_dir, f"retry {name} attempt {attempt}: resuming from its last checkpoint")
    env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
    done = subprocess.run(
        [binary, "campaign", plan, "--out", out, "--run", name],
        env=env,
        preexec_fn=_die_with_parent,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    if done.returncode != 0:
        _log(out_dir, f"failed {name}: {done.stderr.strip().splitlines()[-1:]}")
        raise RuntimeError(f"{name}: {done.stderr.strip()}")
    _log(out_dir, f"finished {name}")
    return name


def _binary(given: str | None) -> str:
    found = given or os.environ.get("RMRL_GTS_BIN") or shutil.which("rmrl-gts")
    if not found:
        sys.exit("rmrl_gts.campaign: no trainer binary: pass --binary, set RMRL_GTS_BIN or put rmrl-gts on PATH")
    return os.path.abspath(found)


def list_runs(binary: str, plan: str, out: str) -> list[dict[str, Any]]:
    """The plan's runs and their state, as the trainer binary expands them."""
    text = subprocess.run([binary, "campaign", plan, "--out", out, "--list"], check=True, capture_output=True, text=True).stdout
    runs: list[dict[str, Any]] = json.loads(text)
    return runs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rmrl_gts.campaign", description=__doc__.splitlines()[0])
    parser.add_argument("plan", help="the plan file (configs/paper/*.toml)")
    parser.add_argument("--out", required=True, help="the campaign folder (shared by every node on a cluster)")
    parser.add_argument("--address", help="a Ray cluster's address; without it, a local Ray instance")
    parser.add_argument("--binary", help="the rmrl-gts trainer binary (default: $RMRL_GTS_BIN, else rmrl-gts on PATH)")
    parser.add_argument("--threads", type=int, default=1, help="threads per run, its Ray task's num_cpus (default 1)")
    parser.add_argument("--num-cpus", type=int, help="CPUs of the local Ray instance (default: all)")
    stages = parser.add_mutually_exclusive_group()
    stages.add_argument("--last-stage", type=int, help="run only the arms of stages 0 to this one")
    stages.add_argument("--stage", type=int, action="append", help="run only the arms of this stage (repeatable, any order)")
    parser.add_argument("--max-retries", type=int, default=3, help="retries of a run whose worker dies (default 3)")
    args = parser.parse_args(argv)

    import ray  # only the scheduler needs Ray; the engine does not

    binary = _binary(args.binary)
    plan, out = os.path.abspath(args.plan), os.path.abspath(args.out)
    Path(out).mkdir(parents=True, exist_ok=True)
    runs = list_runs(binary, plan, out)
    todo = [
        r
        for r in runs
        if r["state"] != "evaluated"
        and (args.last_stage is None or r["stage"] <= args.last_stage)
        and (not args.stage or r["stage"] in args.stage)
    ]
    print(f"{len(runs)} runs in the plan, {len(todo)} to train or evaluate")
    if todo:
        if args.address:
            ray.init(address=args.address, logging_level=logging.WARNING)
        else:
            # A local instance reports nothing home unless asked to.
            os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
            ray.init(num_cpus=args.num_cpus or os.cpu_count(), include_dashboard=False, logging_level=logging.WARNING)
        try:
            task = ray.remote(train_run).options(num_cpus=args.threads, max_retries=args.max_retries, retry_exceptions=False)
            pending = {task.remote(binary, plan, out, r["name"], args.threads): r["name"] for r in todo}
            start, finished = time.monotonic(), 0
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                name = pending.pop(ready[0])
                ray.get(ready[0])  # raises if the run failed for good
                finished += 1
                elapsed = time.monotonic() - start
                eta = elapsed / finished * (len(todo) - finished)
                print(f"[{finished}/{len(todo)}] {name} done; {elapsed:.0f} s elapsed, about {eta:.0f} s to go", flush=True)
        finally:
            ray.shutdown()
    # Aggregate exactly as `rmrl-gts campaign` does: it is the same code.
    report = subprocess.run([binary, "campaign", plan, "--out", out, "--report-only"])
    return report.returncode


if __name__ == "__main__":
    sys.exit(main())
