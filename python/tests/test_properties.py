"""Property tests (hypothesis) of the Python boundary: any config gives an
engine or a ConfigError with the C ABI's verdict and message; any sequence of
calls, good or bad (NaN, out of the box, wrong epoch, wrong shapes and dtypes,
corrupt snapshots), either succeeds as the call order says or raises an
EngineError of the right kind and leaves the engine unchanged. Never a crash."""

import pickle

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rmrl_gts
from conftest import CEngine
from rmrl_gts import CallOrderError, ConfigError, EngineError, InvalidInputError, SnapshotError

KINDS = ["one_sided_1d", "symmetric_1d", "symmetric_2d"]
STRATEGIES = ["uniform", "approach1", "approach2", "rmrl_gts"]
special = st.sampled_from([0.0, -0.0, 0.05, 0.1, 1.0, 3.0, -1.0, -3.0, 1e-9, 1e-70, 1e100, 1e101, float("nan"), float("inf"), -float("inf")])
numbers = st.one_of(special, st.floats(allow_nan=True, allow_infinity=True))

configs = st.fixed_dictionaries(
    {},
    optional={
        "kind": st.sampled_from(KINDS),
        "strategy": st.sampled_from(STRATEGIES),
        "weight_mode": st.sampled_from(["paper", "weighted_mean"]),
        "tau_min": numbers,
        "tau_max": numbers,
        "bin_width": numbers,
        "delta": numbers,
        "tasks_per_epoch": st.integers(0, 300),
        "n_epoch": st.integers(0, 60),
        "n_interval": st.integers(0, 15),
        "seed": st.integers(0, 2**64 - 1),
    },
)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(config=configs)
def test_any_config_gives_an_engine_or_the_c_abis_refusal(clib, config):
    c = CEngine(clib, **config)
    try:
        try:
            engine = rmrl_gts.Engine(**config)
        except ConfigError as e:
            assert c.status != 0, f"Python refused what C accepts: {e}"
            assert str(e) == c.message(c.status)
        else:
            assert c.status == 0, f"C refused ({c.message(c.status)}) what Python accepts"
            assert engine.save() == c.save()
    finally:
        c.close()


valid_configs = st.builds(
    dict,
    kind=st.sampled_from(KINDS),
    strategy=st.sampled_from(STRATEGIES),
    tasks_per_epoch=st.integers(1, 12),
    n_epoch=st.integers(1, 8),
    n_interval=st.integers(1, 4),
    seed=st.integers(0, 2**64 - 1),
).map(lambda c: {**c, "tau_min": 0.0 if c["kind"] == "one_sided_1d" else -1.0, "tau_max": 1.0})

ACTIONS = [
    "next",
    "record",
    "next_wrong_epoch",
    "record_wrong_epoch",
    "record_nan",
    "record_outside",
    "record_wrong_shape",
    "record_wrong_dtype",
    "record_short",
    "restore_corrupt",
    "pickle",
]


@settings(max_examples=300, deadline=None)
@given(config=valid_configs, actions=st.lists(st.sampled_from(ACTIONS), max_size=40), data=st.data())
def test_any_call_sequence_succeeds_by_the_call_order_or_is_refused_without_change(config, actions, data):
    engine = rmrl_gts.Engine(**config)
    dim = engine.dim
    for action in actions:
        before = engine.save()
        epoch, pending = engine.epoch, engine.awaiting_record
        tasks = engine.tasks
        scores = np.linspace(-3.0, 1.0, len(tasks))
        expect_ok, kinds = False, (EngineError,)
        try:
            if action == "next":
                expect_ok, kinds = not pending, (CallOrderError,)
                engine.next_tasks(epoch)
            elif action == "record":
                expect_ok, kinds = pending, (CallOrderError,)
                engine.record(epoch, tasks if pending else np.zeros((1, dim)), scores if pending else [0.0])
            elif action == "next_wrong_epoch":
                kinds = (CallOrderError,)
                engine.next_tasks(epoch + data.draw(st.integers(1, 5)))
            elif action == "record_wrong_epoch":
                kinds = (CallOrderError,)
                engine.record(epoch + 1, tasks, scores)
            elif action == "record_nan" and pending:
                bad = scores.copy()
                bad[data.draw(st.integers(0, len(bad) - 1))] = data.draw(st.sampled_from([np.nan, np.inf, -np.inf, 1e101]))
                kinds = (InvalidInputError,)
                engine.record(epoch, tasks, bad)
            elif action == "record_outside" and pending:
                bad = tasks.copy()
                bad[data.draw(st.integers(0, len(bad) - 1)), 0] = data.draw(st.sampled_from([1.5, -1.5, np.nan, 1e300]))
                kinds = (InvalidInputError,)
                engine.record(epoch, bad, scores)
            elif action == "record_wrong_shape" and pending:
                kinds = (InvalidInputError,)
                shape = data.draw(st.sampled_from([(len(tasks), 3), (len(tasks), dim, 1), (len(tasks) * dim + 1,)]))
                engine.record(epoch, np.zeros(shape), scores)
            elif action == "record_wrong_dtype" and pending:
                kinds = (InvalidInputError,)
                engine.record(epoch, data.draw(st.sampled_from([["a"] * len(tasks), [None] * len(tasks), {"x": 1}])), scores)
            elif action == "record_short" and pending:
                kinds = (InvalidInputError,)
                engine.record(epoch, tasks, scores[:-1])
            elif action == "restore_corrupt":
                snapshot = bytearray(before)
                position = data.draw(st.integers(0, len(snapshot) - 1))
                snapshot[position] ^= data.draw(st.integers(1, 255))
                cut = data.draw(st.integers(0, len(snapshot)))
                try:
                    restored = rmrl_gts.Engine.restore(bytes(snapshot[:cut]))
                except SnapshotError:
                    continue
                # Accepted: it passed every check, so it is a working engine.
                if not restored.awaiting_record:
                    restored.next_tasks(restored.epoch)
                continue
            elif action == "pickle":
                engine = pickle.loads(pickle.dumps(engine))
                assert engine.save() == before
                continue
            else:
                continue
        except EngineError as e:
            assert not expect_ok, f"{action} refused: {e}"
            assert isinstance(e, kinds), f"{action}: {type(e).__name__} {e}"
            assert engine.save() == before, f"{action} was refused but changed the engine"
        else:
            assert expect_ok, f"{action} was accepted"
