"""Shared fixtures: the C ABI through ctypes (tests/python/drive.py's bindings),
for the tests that hold the Python engine to it bit for bit."""

import ctypes as C
import os
import pathlib
import sys

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import drive  # noqa: E402

KIND_CODES = {"one_sided_1d": 0, "symmetric_1d": 1, "symmetric_2d": 2}
STRATEGY_CODES = {"uniform": 0, "approach1": 1, "approach2": 2, "rmrl_gts": 3}
WEIGHT_CODES = {"paper": 0, "weighted_mean": 1}
INTERPOLATION_CODES = {"natural_spline": 0, "pchip": 1, "linear": 2}
REGION_CODES = {"all": 0, "easy": 1, "middle": 2, "difficult": 3}


class CEngine:
    """The C ABI's engine, with numpy in and out."""

    def __init__(self, lib, **config):
        self.lib = lib
        boxed = config.get("kind") == "box"
        c = drive.BoxConfig() if boxed else drive.Config()
        assert (lib.rmrl_gts_box_config_default if boxed else lib.rmrl_gts_config_default)(C.byref(c)) == 0
        names = {
            "kind": ("space_kind", KIND_CODES),
            "strategy": ("strategy", STRATEGY_CODES),
            "weight_mode": ("weight_mode", WEIGHT_CODES),
            "interpolation": ("interpolation", INTERPOLATION_CODES),
        }
        if boxed:
            config = dict(config)
            del config["kind"]
            c.dim = len(config["low"])
            config.setdefault("scale", [1.0] * c.dim)
            width = config.get("bin_width", 0.1)
            config["bin_width"] = [width] * c.dim if isinstance(width, float) else width
        for key, value in config.items():
            if key in names:
                field, codes = names[key]
                setattr(c, field, codes[value])
            elif isinstance(value, list):
                setattr(c, key, (C.c_double * 3)(*value, *[0.0] * (3 - len(value))))
            else:
                setattr(c, key, value)
        self.handle = C.c_void_p()
        new = lib.rmrl_gts_box_new if boxed else lib.rmrl_gts_new
        self.status = new(C.byref(c), C.byref(self.handle))
        self.dim = c.dim if boxed else (2 if config.get("kind") == "symmetric_2d" else 1)
        self.n = c.tasks_per_epoch

    def message(self, status):
        return self.lib.rmrl_gts_status_str(status).decode()

    def next_tasks(self, epoch):
        out = np.empty((self.n, self.dim))
        count = drive.SIZE()
        status = self.lib.rmrl_gts_next_tasks(self.handle, epoch, out.ctypes.data_as(C.POINTER(C.c_double)), self.n, C.byref(count))
        assert status == 0, self.message(status)
        return out[: count.value]

    def record(self, epoch, tasks, scores):
        tasks = np.ascontiguousarray(tasks, dtype=np.float64)
        scores = np.ascontiguousarray(scores, dtype=np.float64)
        ptr = lambda a: a.ctypes.data_as(C.POINTER(C.c_double))  # noqa: E731
        return self.lib.rmrl_gts_record(self.handle, epoch, ptr(tasks), ptr(scores), len(scores))

    def per_bin(self, name, *args):
        out = np.empty(4096)
        count = drive.SIZE()
        status = getattr(self.lib, name)(self.handle, *args, out.ctypes.data_as(C.POINTER(C.c_double)), out.size, C.byref(count))
        assert status == 0, self.message(status)
        return out[: count.value]

    def save(self):
        n = drive.SIZE()
        self.lib.rmrl_gts_snapshot_len(self.handle, C.byref(n))
        buffer = (C.c_uint8 * n.value)()
        assert self.lib.rmrl_gts_save(self.handle, buffer, n.value, C.byref(n)) == 0
        return bytes(buffer[: n.value])

    def close(self):
        if self.handle:
            self.lib.rmrl_gts_free(self.handle)
            self.handle = None


@pytest.fixture(scope="session")
def clib():
    path = os.environ.get("RMRL_GTS_LIB", str(ROOT / "target" / "release" / "librmrl_gts.so"))
    if not os.path.exists(path):
        pytest.fail(f"{path} is missing: build it with `cargo build --release -p rmrl-gts-ffi` or set RMRL_GTS_LIB")
    return drive.load(path)
