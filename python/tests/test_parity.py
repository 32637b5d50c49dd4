"""The Python engine and the C ABI give the same tasks, bit for bit, for the
same config, seed and records: all four strategies in the three spaces."""

import numpy as np
import pytest

import rmrl_gts

SPACES = {
    "one_sided_1d": dict(tau_min=0.0, tau_max=3.0, tasks_per_epoch=40),
    "symmetric_1d": dict(tau_min=-2.0, tau_max=2.0, tasks_per_epoch=41),
    "symmetric_2d": dict(tau_min=-1.0, tau_max=1.0, tasks_per_epoch=20),
}


def score(tasks):
    """A synthetic post-adaptation score: best near difficulty 0.8, with ripples."""
    d = np.abs(tasks).max(axis=1)
    return -30.0 * np.abs(d - 0.8) + np.sin(13.0 * tasks[:, 0])


@pytest.mark.parametrize("kind", sorted(SPACES))
@pytest.mark.parametrize("strategy", ["uniform", "approach1", "approach2", "rmrl_gts"])
def test_python_and_c_draw_the_same_tasks(clib, kind, strategy):
    config = dict(kind=kind, strategy=strategy, n_epoch=24, n_interval=4, seed=11, weight_mode="weighted_mean", **SPACES[kind])
    py = rmrl_gts.Engine(**config)
    c = pytest.importorskip("conftest").CEngine(clib, **config)
    assert c.status == 0
    try:
        for epoch in range(30):
            a, b = py.next_tasks(epoch), c.next_tasks(epoch)
            assert a.shape == b.shape == (config["tasks_per_epoch"], py.dim)
            assert a.tobytes() == b.tobytes(), f"epoch {epoch}"
            s = score(a)
            py.record(epoch, a, s)
            assert c.record(epoch, b, s) == 0
        assert py.f().ravel().tobytes() == c.per_bin("rmrl_gts_f").tobytes()
        assert py.f_bar().ravel().tobytes() == c.per_bin("rmrl_gts_f_bar").tobytes()
        for region, code in [("all", 0), ("easy", 1), ("middle", 2)]:
            assert py.p(region).ravel().tobytes() == c.per_bin("rmrl_gts_p", code).tobytes(), region
        assert py.save() == c.save()
    finally:
        c.close()


def test_defaults_are_the_c_abis_default_config(clib):
    c = pytest.importorskip("conftest").CEngine(clib)
    try:
        assert rmrl_gts.Engine().save() == c.save()
        assert rmrl_gts.Engine().config == {
            "kind": "one_sided_1d",
            "strategy": "rmrl_gts",
            "weight_mode": "paper",
            "interpolation": "natural_spline",
            "tau_min": 0.0,
            "tau_max": 3.0,
            "bin_width": 0.1,
            "delta": 0.1,
            "tasks_per_epoch": 40,
            "n_epoch": 200,
            "n_interval": 10,
            "seed": 0,
        }
    finally:
        c.close()
