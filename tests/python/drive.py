"""A Python trainer driving librmrl_gts through ctypes.

Runs the paper's velocity curriculum for 12 epochs with a synthetic score,
checks the epoch-0 grid, the T_easy / T_middle quotas, the regions and p, and
that bad input is refused without a change. Usage: drive.py path/to/librmrl_gts.so
Prints "N passed, M failed"; exits 1 on any failure.
"""

import ctypes as C
import math
import sys


class Config(C.Structure):
    _fields_ = [
        ("space_kind", C.c_int32),
        ("strategy", C.c_int32),
        ("weight_mode", C.c_int32),
        ("tasks_per_epoch", C.c_uint32),
        ("n_epoch", C.c_uint32),
        ("n_interval", C.c_uint32),
        ("tau_min", C.c_double),
        ("tau_max", C.c_double),
        ("bin_width", C.c_double),
        ("delta", C.c_double),
        ("seed", C.c_uint64),
    ]


class BoxConfig(C.Structure):
    """RmrlGtsBoxConfig (SPEC §9): a box of 1 to 3 axes and the interpolation."""

    _fields_ = [
        ("low", C.c_double * 3),
        ("high", C.c_double * 3),
        ("easy", C.c_double * 3),
        ("scale", C.c_double * 3),
        ("bin_width", C.c_double * 3),
        ("delta", C.c_double),
        ("seed", C.c_uint64),
        ("dim", C.c_uint32),
        ("strategy", C.c_int32),
        ("weight_mode", C.c_int32),
        ("interpolation", C.c_int32),
        ("tasks_per_epoch", C.c_uint32),
        ("n_epoch", C.c_uint32),
        ("n_interval", C.c_uint32),
    ]


class Regions(C.Structure):
    _fields_ = [("tau_mean", C.c_double), ("m1", C.c_double), ("m2", C.c_double), ("expansions", C.c_uint32)]


OK, ERR_WRONG_EPOCH, ERR_NON_FINITE_SCORE, ERR_TASK_OUTSIDE_BOX = 0, 21, 26, 27
REGION_MIDDLE = 2
SIZE = C.c_size_t


def load(path):
    lib = C.CDLL(path)
    lib.rmrl_gts_version.restype = C.c_char_p
    lib.rmrl_gts_status_str.restype = C.c_char_p
    lib.rmrl_gts_status_str.argtypes = [C.c_int32]
    lib.rmrl_gts_free.restype = None
    engine = C.c_void_p
    signatures = {
        "rmrl_gts_config_default": [C.POINTER(Config)],
        "rmrl_gts_new": [C.POINTER(Config), C.POINTER(engine)],
        "rmrl_gts_box_config_default": [C.POINTER(BoxConfig)],
        "rmrl_gts_box_new": [C.POINTER(BoxConfig), C.POINTER(engine)],
        "rmrl_gts_next_tasks": [engine, C.c_uint32, C.POINTER(C.c_double), SIZE, C.POINTER(SIZE)],
        "rmrl_gts_record": [engine, C.c_uint32, C.POINTER(C.c_double), C.POINTER(C.c_double), SIZE],
        "rmrl_gts_regions": [engine, C.POINTER(Regions)],
        "rmrl_gts_p": [engine, C.c_int32, C.POINTER(C.c_double), SIZE, C.POINTER(SIZE)],
        "rmrl_gts_bin_difficulty": [engine, C.POINTER(C.c_double), SIZE, C.POINTER(SIZE)],
        "rmrl_gts_snapshot_len": [engine, C.POINTER(SIZE)],
        "rmrl_gts_save": [engine, C.POINTER(C.c_uint8), SIZE, C.POINTER(SIZE)],
        "rmrl_gts_f": [engine, C.POINTER(C.c_double), SIZE, C.POINTER(SIZE)],
        "rmrl_gts_f_bar": [engine, C.POINTER(C.c_double), SIZE, C.POINTER(SIZE)],
    }
    for name, argtypes in signatures.items():
        fn = getattr(lib, name)
        fn.argtypes = argtypes
        fn.restype = C.c_int32
    lib.rmrl_gts_free.argtypes = [engine]
    return lib


def main(path):
    lib = load(path)
    results = []

    def check(ok, what):
        results.append(ok)
        if not ok:
            print("check failed:", what, file=sys.stderr)

    def snapshot(e):
        n = SIZE()
        lib.rmrl_gts_snapshot_len(e, C.byref(n))
        buf = (C.c_uint8 * n.value)()
        lib.rmrl_gts_save(e, buf, n.value, C.byref(n))
        return bytes(buf)

    config = Config()
    check(lib.rmrl_gts_config_default(C.byref(config)) == OK, "default config")
    engine = C.c_void_p()
    check(lib.rmrl_gts_new(C.byref(config), C.byref(engine)) == OK, "new")
    N = config.tasks_per_epoch
    tasks = (C.c_double * N)()
    scores = (C.c_double * N)()
    count = SIZE()
    difficulty = (C.c_double * 64)()
    check(lib.rmrl_gts_bin_difficulty(engine, difficulty, 64, C.byref(count)) == OK, "bin difficulty")
    check(count.value == 30 and abs(difficulty[0] - 0.05) < 1e-12 and abs(difficulty[29] - 2.95) < 1e-12, "bin centres")
    for epoch in range(12):
        check(lib.rmrl_gts_next_tasks(engine, epoch, tasks, N, C.byref(count)) == OK, "next_tasks")
        drawn = list(tasks[: count.value])
        if epoch == 0:
            check(all(abs(t - 3.0 * j / (N - 1)) < 1e-12 for j, t in enumerate(drawn)), "epoch-0 grid")
        else:
            regions = Regions()
            check(lib.rmrl_gts_regions(engine, C.byref(regions)) == OK, "regions")
            # Regions are intervals of difficulty (here d = v): each draw lies inside its own.
            easy = [t for t in drawn[: N // 2] if t < regions.m1]
            check(len(easy) == N // 2, "T_easy gets floor(N/2) draws")
            middle = [t for t in drawn[N // 2 :] if regions.m1 <= t < regions.m2]
            check(len(middle) == N - N // 2, "the rest come from T_middle")
        for i, t in enumerate(drawn):
            scores[i] = -abs(t - 0.8) * 30.0
        check(lib.rmrl_gts_record(engine, epoch, tasks, scores, count.value) == OK, "record")

    p = (C.c_double * 64)()
    check(lib.rmrl_gts_p(engine, REGION_MIDDLE, p, 64, C.byref(count)) == OK, "p")
    check(abs(sum(p[: count.value]) - 1.0) < 1e-12, "p over T_middle sums to 1")

    before = snapshot(engine)
    lib.rmrl_gts_next_tasks(engine, 12, tasks, N, C.byref(count))
    after_draw = snapshot(engine)
    scores[3] = math.nan
    check(lib.rmrl_gts_record(engine, 12, tasks, scores, count.value) == ERR_NON_FINITE_SCORE, "NaN refused")
    scores[3] = -1.0
    tasks[0] = -0.5
    check(lib.rmrl_gts_record(engine, 12, tasks, scores, count.value) == ERR_TASK_OUTSIDE_BOX, "outside refused")
    check(lib.rmrl_gts_record(engine, 13, tasks, scores, count.value) == ERR_WRONG_EPOCH, "wrong epoch refused")
    check(snapshot(engine) == after_draw and before != after_draw, "refused calls changed nothing")
    message = lib.rmrl_gts_status_str(ERR_WRONG_EPOCH).decode()
    check(message == "epoch is not the one the engine expects next", "status message")
    lib.rmrl_gts_free(engine)

    print("librmrl_gts", lib.rmrl_gts_version().decode(), "via ctypes")
    print(f"{sum(results)} passed, {len(results) - sum(results)} failed")
    return 0 if all(results) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
