"""One epoch from Python in the paper's 1D setting (record 40 scores, draw 40
tasks, numpy in and out): the native module against the C ABI through ctypes,
measured side by side. Prints the median and the 10th-90th percentiles of
per-epoch wall times over EPOCHS epochs, best of ROUNDS rounds.

Usage: python python/bench/bench_epoch.py [path/to/librmrl_gts.so]
"""

import ctypes as C
import pathlib
import sys
import time

import numpy as np

import rmrl_gts

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import drive  # noqa: E402

EPOCHS, ROUNDS, N = 4000, 5, 40


def score(tasks):
    return -30.0 * np.abs(tasks[:, 0] - 0.8)


def native_epochs():
    engine = rmrl_gts.Engine(n_epoch=EPOCHS)
    tasks = engine.next_tasks(0)
    times = np.empty(EPOCHS - 1)
    scores = score(tasks)
    for epoch in range(EPOCHS - 1):
        start = time.perf_counter_ns()
        engine.record(epoch, tasks, scores)
        tasks = engine.next_tasks(epoch + 1)
        times[epoch] = time.perf_counter_ns() - start
        scores = score(tasks)
    return times


def ctypes_epochs(lib):
    config = drive.Config()
    lib.rmrl_gts_config_default(C.byref(config))
    config.n_epoch = EPOCHS
    handle = C.c_void_p()
    assert lib.rmrl_gts_new(C.byref(config), C.byref(handle)) == 0
    count = drive.SIZE()
    as_doubles = C.POINTER(C.c_double)
    tasks = np.empty(N)
    assert lib.rmrl_gts_next_tasks(handle, 0, tasks.ctypes.data_as(as_doubles), N, C.byref(count)) == 0
    times = np.empty(EPOCHS - 1)
    scores = score(tasks[:, None])
    for epoch in range(EPOCHS - 1):
        start = time.perf_counter_ns()
        # numpy in and out, as a Python trainer holds its tasks and scores.
        status = lib.rmrl_gts_record(handle, epoch, tasks.ctypes.data_as(as_doubles), scores.ctypes.data_as(as_doubles), count.value)
        tasks = np.empty(N)
        status |= lib.rmrl_gts_next_tasks(handle, epoch + 1, tasks.ctypes.data_as(as_doubles), N, C.byref(count))
        times[epoch] = time.perf_counter_ns() - start
        assert status == 0
        scores = score(tasks[:, None])
    lib.rmrl_gts_free(handle)
    return times


def summary(name, rounds):
    best = min(rounds, key=np.median)
    p10, p50, p90 = np.percentile(best, [10, 50, 90]) / 1000.0
    print(f"{name:28s} median {p50:6.2f} us per epoch  (p10 {p10:.2f}, p90 {p90:.2f}; best of {ROUNDS} rounds of {EPOCHS - 1} epochs)")
    return p50


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "release" / "librmrl_gts.so")
    lib = drive.load(path)
    native, via_ctypes = [], []
    for _ in range(ROUNDS):  # alternate, so both see the same machine
        native.append(native_epochs())
        via_ctypes.append(ctypes_epochs(lib))
    a = summary("rmrl_gts (PyO3, numpy)", native)
    b = summary("librmrl_gts via ctypes", via_ctypes)
    print(f"target <= 4 us: {'met' if a <= 4.0 else 'missed'}; ctypes / native = {b / a:.2f}")


if __name__ == "__main__":
    main()
