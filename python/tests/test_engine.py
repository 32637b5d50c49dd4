"""The Python API: shapes, regions, exceptions of each kind with the engine's
message and an unchanged engine, snapshots, pickling and copies."""

import copy
import pickle
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rmrl_gts
from rmrl_gts import CallOrderError, ConfigError, EngineError, InvalidInputError, SnapshotError


def run(engine, epochs, start=0):
    """Drives `engine` for `epochs` epochs with a score that depends on the task; returns the tasks."""
    drawn = []
    for epoch in range(start, start + epochs):
        tasks = engine.next_tasks(epoch)
        engine.record(epoch, tasks, -np.abs(tasks).max(axis=1) * 10.0)
        drawn.append(tasks)
    return drawn


def test_the_paper_velocity_setting_draws_the_epoch0_grid_then_its_quotas():
    engine = rmrl_gts.Engine()
    tasks = engine.next_tasks(0)
    assert tasks.shape == (40, 1) and tasks.dtype == np.float64
    np.testing.assert_allclose(tasks[:, 0], np.linspace(0.0, 3.0, 40), rtol=0, atol=1e-12)
    assert engine.awaiting_record
    # 1D tasks as shape (N,) or (N, 1), scores as a list: both accepted.
    engine.record(0, tasks[:, 0], list(-np.abs(tasks[:, 0] - 0.8)))
    regions = engine.regions()
    assert set(regions) == {"m1", "m2", "expansions", "tau_mean"} and regions["m1"] <= regions["m2"]
    tasks = engine.next_tasks(1)
    easy = [engine.region_of(t) for t in tasks[:20]]
    middle = [engine.region_of(t) for t in tasks[20:]]
    assert easy == ["easy"] * 20 and middle == ["middle"] * 20
    assert engine.bins == (30,) and engine.f().shape == engine.f_bar().shape == engine.p().shape == (30,)
    np.testing.assert_allclose(engine.bin_difficulty()[[0, -1]], [0.05, 2.95], atol=1e-12)
    assert abs(engine.p("middle").sum() - 1.0) < 1e-12
    # The paper's epoch weights give epoch 0 the weight c_0 = 0: f is still constant, f̄ = 0.
    assert engine.f_bar().max() == 0.0
    engine.record(1, tasks, -np.abs(tasks[:, 0] - 0.8))
    assert engine.f_bar().max() == 1.0 and engine.f_bar().min() == 0.0


def test_2d_arrays_are_laid_out_by_row_of_y():
    engine = rmrl_gts.Engine(kind="symmetric_2d", tau_min=-0.5, tau_max=0.5, tasks_per_epoch=20)
    assert engine.dim == 2 and engine.bins == (10, 10)
    run(engine, 3)
    assert engine.f().shape == engine.p("easy").shape == engine.bin_difficulty().shape == (10, 10)
    d = engine.bin_difficulty()
    assert d[0, 0] == d[9, 9] == d[0, 9] and d[4, 4] < d[0, 0]


def snapshot_after(engine, call):
    before = engine.save()
    with pytest.raises(EngineError) as info:
        call()
    assert engine.save() == before, "a refused call changed the engine"
    return info.value


def test_each_refusal_is_an_exception_of_its_kind_and_changes_nothing():
    engine = rmrl_gts.Engine()
    run(engine, 2)
    e = snapshot_after(engine, lambda: engine.next_tasks(5))
    assert isinstance(e, CallOrderError) and e.kind == "wrong_epoch"
    assert str(e) == "epoch is not the one the engine expects next"
    e = snapshot_after(engine, lambda: engine.record(2, [1.0], [1.0]))
    assert isinstance(e, CallOrderError) and e.kind == "out_of_order"
    tasks = engine.next_tasks(2)
    scores = np.zeros(40)
    cases = [
        (lambda: engine.record(2, tasks, np.full(40, np.nan)), InvalidInputError, "non_finite_score"),
        (lambda: engine.record(2, tasks, np.full(40, 1e300)), InvalidInputError, "score_out_of_range"),
        (lambda: engine.record(2, tasks + 5.0, scores), InvalidInputError, "task_outside_box"),
        (lambda: engine.record(2, tasks, scores[:39]), InvalidInputError, "length_mismatch"),
        (lambda: engine.record(2, tasks[:0], scores[:0]), InvalidInputError, "empty_record"),
        (lambda: engine.record(2, np.zeros((300, 1)), np.zeros(300)), InvalidInputError, "length_over_capacity"),
        (lambda: engine.record(2, tasks.reshape(20, 2), scores), InvalidInputError, "bad_argument"),
        (lambda: engine.record(2, tasks, scores.reshape(20, 2)), InvalidInputError, "bad_argument"),
        (lambda: engine.record(2, "tasks", scores), InvalidInputError, "bad_argument"),
        (lambda: engine.record(2, [object()] * 40, scores), InvalidInputError, "bad_argument"),
        (lambda: engine.record(3, tasks, scores), CallOrderError, "wrong_epoch"),
        (lambda: engine.next_tasks(2), CallOrderError, "out_of_order"),
        (lambda: engine.p("sideways"), InvalidInputError, "invalid_region"),
        (lambda: engine.region_of([1.0, 2.0]), InvalidInputError, "bad_argument"),
    ]
    for call, cls, kind in cases:
        e = snapshot_after(engine, call)
        assert type(e) is cls and e.kind == kind, (kind, e)
    # Integer and float32 inputs are converted, not refused.
    engine.record(2, tasks.astype(np.float32).astype(np.float64), np.arange(40))


def test_configs_are_checked_by_the_engine():
    for config, kind in [
        (dict(delta=1.5), "invalid_delta"),
        (dict(tasks_per_epoch=0), "invalid_task_count"),
        (dict(tasks_per_epoch=1000), "task_count_over_capacity"),
        (dict(tau_min=-1.0), "invalid_box"),
        (dict(bin_width=1e-3), "too_many_bins"),
        (dict(kind="round"), "invalid_kind"),
        (dict(strategy="greedy"), "invalid_strategy"),
    ]:
        with pytest.raises(ConfigError) as info:
            rmrl_gts.Engine(**config)
        assert info.value.kind == kind, config
    with pytest.raises(TypeError):
        rmrl_gts.Engine(0.5)  # keyword-only
    e = snapshot_after(rmrl_gts.Engine(strategy="uniform"), lambda: rmrl_gts.Engine(strategy="uniform").regions())
    assert isinstance(e, CallOrderError) and e.kind == "no_regions"


def test_snapshots_pickles_and_copies_continue_bit_for_bit():
    engine = rmrl_gts.Engine(kind="symmetric_2d", tau_min=-1.0, tau_max=1.0, tasks_per_epoch=20, n_epoch=30, seed=5)
    run(engine, 7)
    pending = engine.next_tasks(7)  # mid-epoch: the pending draw is part of the state
    clones = [
        rmrl_gts.Engine.restore(engine.save()),
        pickle.loads(pickle.dumps(engine)),
        copy.deepcopy(engine),
        copy.copy(engine),
    ]
    for clone in clones:
        assert clone == engine and clone is not engine and clone.awaiting_record and clone.epoch == 7
        assert np.array_equal(clone.tasks, pending)
    scores = np.linspace(-5.0, 0.0, 20)
    for e in [engine, *clones]:
        e.record(7, e.tasks, scores)
    expected = run(engine, 10, start=8)
    for clone in clones:
        assert all(np.array_equal(a, b) for a, b in zip(run(clone, 10, start=8), expected))
        assert clone == engine


def test_corrupt_snapshots_are_refused():
    good = rmrl_gts.Engine().save()
    for bad in [b"", good[:-1], good[:10], b"\x00" * len(good), good[:8] + b"\x01\x00\x00\x00" + good[12:]]:
        with pytest.raises(SnapshotError):
            rmrl_gts.Engine.restore(bad)


def test_the_name_tables_come_from_the_core_and_match_the_stubs():
    from rmrl_gts import _native

    assert rmrl_gts.STRATEGIES == ("uniform", "approach1", "approach2", "rmrl_gts")
    assert rmrl_gts.SPACE_KINDS == ("one_sided_1d", "symmetric_1d", "symmetric_2d", "box")
    assert rmrl_gts.WEIGHT_MODES == ("paper", "weighted_mean")
    assert rmrl_gts.INTERPOLATIONS == ("natural_spline", "pchip", "linear")
    assert rmrl_gts.REGIONS == ("all", "easy", "middle", "difficult")
    stub = (Path(_native.__file__).parent / "_native.pyi").read_text()
    for alias, names in [
        ("_SpaceKind", rmrl_gts.SPACE_KINDS),
        ("_StrategyName", rmrl_gts.STRATEGIES),
        ("_WeightModeName", rmrl_gts.WEIGHT_MODES),
        ("_InterpolationName", rmrl_gts.INTERPOLATIONS),
        ("_RegionName", rmrl_gts.REGIONS),
    ]:
        assert f"{alias} = Literal[{', '.join(repr(n).replace(chr(39), chr(34)) for n in names)}]" in stub, alias
    # Every name of each table makes an engine; every kind is distinct snake case.
    spaces: dict[str, dict[str, Any]] = {
        "one_sided_1d": dict(tau_min=0.0, tau_max=1.0),
        "symmetric_1d": dict(tau_min=-1.0, tau_max=1.0),
        "symmetric_2d": dict(tau_min=-1.0, tau_max=1.0),
        "box": dict(low=[0.5, 0.0], high=[1.5, 1.0], easy=[0.5, 0.2]),
    }
    for kind in rmrl_gts.SPACE_KINDS:
        for strategy in rmrl_gts.STRATEGIES:
            for mode in rmrl_gts.WEIGHT_MODES:
                for fill in rmrl_gts.INTERPOLATIONS:
                    engine = rmrl_gts.Engine(kind=kind, strategy=strategy, weight_mode=mode, interpolation=fill, **spaces[kind])
                    assert engine.config["strategy"] == strategy and engine.config["kind"] == kind
                    assert engine.config["interpolation"] == fill
    kinds = rmrl_gts.ERROR_KINDS
    assert len(set(kinds)) == len(kinds) and all(k.replace("_", "").isalpha() and k.islower() for k in kinds)
    assert {"wrong_epoch", "out_of_order", "invalid_region", "epochs_exhausted"} <= set(kinds)
