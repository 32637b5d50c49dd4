"""Box spaces of 1 to 3 axes and the interpolation modes from Python (SPEC §9):
the keyword form, `bin_width` as a number or one per axis, 3D shapes, the
paper's spaces as boxes, and refusals."""

import pickle

import numpy as np
import pytest

import rmrl_gts
from rmrl_gts import ConfigError

BOX_3D = dict(low=[-1.0, 0.0, 0.0], high=[2.0, 1.0, 4.0], easy=[0.0, 0.5, 1.0], scale=[1.0, 0.5, 2.0], bin_width=[0.5, 0.25, 1.0])


def drive(engine, epochs):
    drawn = []
    for epoch in range(engine.epoch, engine.epoch + epochs):
        tasks = engine.next_tasks(epoch)
        drawn.append(tasks.copy())
        engine.record(epoch, tasks, -np.abs(tasks).sum(axis=1))
    return drawn


def test_a_3d_box_has_3d_shapes_and_its_config_round_trips():
    engine = rmrl_gts.Engine(kind="box", interpolation="pchip", tasks_per_epoch=24, **BOX_3D)
    assert engine.dim == 3 and engine.bins == (4, 4, 6)
    config = engine.config
    assert config["kind"] == "box" and config["interpolation"] == "pchip"
    assert config["low"] == [-1.0, 0.0, 0.0] and config["scale"] == [1.0, 0.5, 2.0] and config["bin_width"] == [0.5, 0.25, 1.0]
    assert rmrl_gts.Engine(**config) == engine
    tasks = engine.next_tasks(0)
    assert tasks.shape == (24, 3)
    # The 4 × 3 × 2 grid of SPEC §9: the last cell's centre.
    np.testing.assert_array_equal(tasks[23], [-1.0 + 3.5 * 0.75, 2.5 / 3.0, 3.0])
    engine.record(0, tasks, -np.abs(tasks).sum(axis=1))
    for values in (engine.f(), engine.f_bar(), engine.p(), engine.p("middle"), engine.bin_difficulty()):
        assert values.shape == (4, 4, 6)
    # Bin (ix 5, iy 1, iz 3) at [iz, iy, ix]: its centre (1.75, 0.375, 3.5) has d = max(1.75, 0.25, 1.25).
    assert engine.bin_difficulty()[3, 1, 5] == 1.75
    assert engine.region_of([0.0, 0.5, 1.0]) == "easy"
    restored = pickle.loads(pickle.dumps(engine))
    assert restored == engine
    np.testing.assert_array_equal(drive(restored, 3)[-1], drive(engine, 3)[-1])


def test_bin_width_is_a_number_or_one_per_axis():
    one = rmrl_gts.Engine(kind="box", low=[0, 0], high=[1, 2], easy=[0, 0], bin_width=0.25)
    per_axis = rmrl_gts.Engine(kind="box", low=[0, 0], high=[1, 2], easy=[0, 0], bin_width=[0.25, 0.25])
    assert one == per_axis and one.bins == (8, 4)
    with pytest.raises(ConfigError, match="one per axis"):
        rmrl_gts.Engine(kind="box", low=[0, 0], high=[1, 2], easy=[0, 0], bin_width=[0.25, 0.25, 0.25])


def test_the_papers_spaces_as_boxes_are_the_paper_engines():
    for paper, box in [
        (dict(kind="symmetric_2d", tau_min=-0.5, tau_max=0.5, tasks_per_epoch=20), dict(low=[-0.5, -0.5], high=[0.5, 0.5], easy=[0, 0], tasks_per_epoch=20)),
        (dict(kind="one_sided_1d", tau_min=0.0, tau_max=3.0), dict(low=[0.0], high=[3.0], easy=[0.0])),
        (dict(kind="symmetric_1d", tau_min=-3.0, tau_max=3.0), dict(low=[-3.0], high=[3.0], easy=[0.0])),
    ]:
        a, b = rmrl_gts.Engine(seed=3, **paper), rmrl_gts.Engine(kind="box", seed=3, **box)
        assert b.config["kind"] == paper["kind"], "a paper space as a box is that space"
        for ta, tb in zip(drive(a, 40), drive(b, 40), strict=True):
            np.testing.assert_array_equal(ta, tb)
        assert a.save() == b.save()


def test_pchip_stays_in_the_recorded_range_where_the_natural_spline_overshoots():
    # A step recorded at 4 of 16 bins: the natural spline over- and undershoots.
    tasks, scores = np.array([0.5, 4.5, 8.5, 12.5]), np.array([0.0, 0.0, 1.0, 1.0])
    f = {}
    for fill in rmrl_gts.INTERPOLATIONS:
        e = rmrl_gts.Engine(kind="box", low=[0], high=[16], easy=[0], bin_width=1.0, weight_mode="weighted_mean", interpolation=fill, tasks_per_epoch=4)
        e.next_tasks(0)
        e.record(0, tasks, scores)
        f[fill] = e.f()
    assert f["natural_spline"].max() > 1.0 and f["natural_spline"].min() < 0.0
    for fill in ("pchip", "linear"):
        assert 0.0 <= f[fill].min() and f[fill].max() <= 1.0, fill


@pytest.mark.parametrize(
    "arguments, kind",
    [
        (dict(kind="box", low=[0], high=[1]), "bad_argument"),  # no easy point
        (dict(kind="box", low=[0], high=[1], easy=[0], tau_max=2.0), "bad_argument"),
        (dict(low=[0], high=[1], easy=[0]), "bad_argument"),  # box fields for a paper kind
        (dict(kind="box", low=[0, 0, 0, 0], high=[1] * 4, easy=[0] * 4), "bad_argument"),
        (dict(kind="box", low=[0], high=[1], easy=[2]), "invalid_easy_point"),
        (dict(kind="box", low=[0], high=[1], easy=[0], scale=0.0), "invalid_easy_point"),
        (dict(kind="box", low=[0, 0, 0], high=[2] * 3, easy=[0] * 3, bin_width=0.1), "too_many_bins"),
        (dict(interpolation="cubic"), "invalid_interpolation"),
    ],
)
def test_bad_box_arguments_are_config_errors_of_their_kind(arguments, kind):
    with pytest.raises(ConfigError) as raised:
        rmrl_gts.Engine(**arguments)
    assert raised.value.kind == kind


@pytest.mark.parametrize("strategy", rmrl_gts.STRATEGIES)
@pytest.mark.parametrize("fill", rmrl_gts.INTERPOLATIONS)
def test_a_3d_box_engine_is_the_c_abis_bit_for_bit(clib, strategy, fill):
    config = dict(kind="box", strategy=strategy, interpolation=fill, weight_mode="weighted_mean", tasks_per_epoch=24, n_epoch=20, n_interval=4, seed=5, **BOX_3D)
    py = rmrl_gts.Engine(**config)
    c = pytest.importorskip("conftest").CEngine(clib, **config)
    assert c.status == 0, c.message(c.status)
    try:
        for epoch in range(20):
            a, b = py.next_tasks(epoch), c.next_tasks(epoch)
            assert a.tobytes() == b.tobytes(), f"epoch {epoch}"
            s = -np.abs(a).sum(axis=1) + np.sin(7 * a[:, 2])
            py.record(epoch, a, s)
            assert c.record(epoch, b, s) == 0
        assert py.f().ravel().tobytes() == c.per_bin("rmrl_gts_f").tobytes()
        for region, code in [("all", 0), ("easy", 1), ("middle", 2)]:
            assert py.p(region).ravel().tobytes() == c.per_bin("rmrl_gts_p", code).tobytes(), region
        assert py.save() == c.save()
    finally:
        c.close()
