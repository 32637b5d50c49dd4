"""A drop-in task source for pytorch-maml-rl's training loop.

pytorch-maml-rl draws each meta-batch with ``sampler.sample_tasks(num_tasks)``:
a list of dicts that its environments' ``reset_task`` takes, ``{'velocity': v}``
for HalfCheetahVel and AntVel, ``{'goal': array([x, y])}`` for 2D navigation.
`CurriculumTaskSampler.sample_tasks` gives the engine's tasks of the next epoch
in that form, and `CurriculumTaskSampler.record` takes back each task's mean
post-adaptation return, so a trainer changes two lines (see
``python/examples/pytorch_maml_rl.py``).
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from ._native import CallOrderError, ConfigError, Engine, InvalidInputError

# pytorch-maml-rl's env names (without their "-vN"), as the engine's space and task key.
_MAML_RL_ENVS = {
    "2DNavigation": ("symmetric_2d", "goal"),
    "HalfCheetahVel": ("one_sided_1d", "velocity"),
    "AntVel": ("one_sided_1d", "velocity"),
}
# The paper's velocity range, where a config gives none.
_PAPER_VELOCITIES = (0.0, 3.0)


def _bad_argument(message: str) -> InvalidInputError:
    error = InvalidInputError(message)
    error.kind = "bad_argument"
    return error


class CurriculumTaskSampler:
    """The engine's tasks, one epoch at a time, as pytorch-maml-rl task dicts.

    Give it an `Engine`, or the engine's keyword arguments. ``key`` is the
    task dict's key: "velocity" for 1D spaces and "goal" for 2D by default.
    """

    def __init__(self, engine: Engine | None = None, *, key: str | None = None, **config: Any) -> None:
        if engine is not None and config:
            raise TypeError("give an Engine or its keyword arguments, not both")
        self.engine = engine if engine is not None else Engine(**config)
        self.key = key if key is not None else ("velocity" if self.engine.dim == 1 else "goal")
        self._tasks: npt.NDArray[np.float64] | None = None
        self._warned_past_schedule = False

    @classmethod
    def from_maml_rl_config(cls, config: Mapping[str, Any], *, seed: int = 0, **engine: Any) -> CurriculumTaskSampler:
        """The sampler for a pytorch-maml-rl config, the dict its train.py loads
        from the YAML: ``env-name`` gives the space and the task key ("goal" for
        2DNavigation, "velocity" for HalfCheetahVel and AntVel), ``env-kwargs``'
        ``low``/``high`` the box (navigation: [low, high]²; velocity: [low, high],
        the paper's [0, 3] where the config gives none), ``meta-batch-size`` the
        tasks per epoch and ``num-batches`` N_epoch, the schedule's length
        (Approach I's expansions start at N_epoch/2). ``engine`` overrides any
        other engine argument (strategy, bin_width, delta, ...)."""
        name = str(config.get("env-name", ""))
        base = re.sub(r"-v\d+$", "", name)
        if base not in _MAML_RL_ENVS:
            supported = ", ".join(f"{e}-vN" for e in _MAML_RL_ENVS)
            error = ConfigError(f"env-name {name!r} is not one the engine serves: {supported}")
            error.kind = "unsupported_env"
            raise error
        kind, key = _MAML_RL_ENVS[base]
        kwargs = dict(config.get("env-kwargs") or {})
        if kind == "symmetric_2d":
            low, high = float(kwargs.get("low", -0.5)), float(kwargs.get("high", 0.5))
            if low != -high:
                error = ConfigError(f"2DNavigation's box must be symmetric, low = -high (got low {low}, high {high})")
                error.kind = "invalid_box"
                raise error
        else:
            low = float(kwargs.get("low", _PAPER_VELOCITIES[0]))
            high = float(kwargs.get("high", _PAPER_VELOCITIES[1]))
        arguments: dict[str, Any] = {"kind": kind, "tau_min": low, "tau_max": high, "seed": seed}
        if "meta-batch-size" in config:
            arguments["tasks_per_epoch"] = int(config["meta-batch-size"])
        if "num-batches" in config:
            arguments["n_epoch"] = int(config["num-batches"])
        arguments.update(engine)
        return cls(key=key, **arguments)

    @property
    def epoch(self) -> int:
        """The epoch whose tasks `sample_tasks` gives next (or whose record is pending)."""
        return self.engine.epoch

    def sample_tasks(self, num_tasks: int | None = None) -> list[dict[str, Any]]:
        """The next epoch's tasks. ``num_tasks``, if given, must be the engine's
        ``tasks_per_epoch`` (pytorch-maml-rl passes its meta-batch size)."""
        wanted = self.engine.config["tasks_per_epoch"]
        if num_tasks is not None and num_tasks != wanted:
            error = InvalidInputError(f"num_tasks is {num_tasks}, but the engine draws {wanted} tasks per epoch")
            error.kind = "bad_argument"
            raise error
        tasks = self.engine.next_tasks(self.engine.epoch)
        self._tasks = tasks
        if self.engine.dim == 1:
            return [{self.key: float(t[0])} for t in tasks]
        return [{self.key: t.copy()} for t in tasks]

    def record(self, returns: npt.ArrayLike) -> None:
        """Records the post-adaptation return of each task `sample_tasks` gave,
        in its order: one mean per task, shape (N,), or every episode's return,
        shape (N, episodes), task first, as pytorch-maml-rl's
        ``get_returns(valid_episodes)`` gives them, averaged here over episodes.
        A first axis other than N is refused; with as many episodes as tasks a
        transposed array cannot be told apart, so prefer `record_episodes`."""
        if self._tasks is None:
            error = CallOrderError("record needs the tasks of sample_tasks first")
            error.kind = "out_of_order"
            raise error
        scores = np.asarray(returns, dtype=np.float64)
        tasks = len(self._tasks)
        if scores.ndim not in (1, 2) or scores.shape[0] != tasks:
            raise _bad_argument(f"returns of shape {scores.shape}: expected ({tasks},) or ({tasks}, episodes), task first")
        if scores.ndim == 2:
            scores = scores.mean(axis=1)
        self._record(scores)

    def record_episodes(self, valid_episodes: Iterable[Any]) -> None:
        """Records pytorch-maml-rl's post-adaptation episodes as they come from
        ``sampler.sample_wait(futures)``: one batch per task, in the order of
        `sample_tasks`, each with ``rewards`` of shape (horizon, episodes), as its
        ``get_returns`` reads them. Each task's score is the mean over its
        episodes of the summed rewards, so no layout can be taken the wrong way."""
        if self._tasks is None:
            error = CallOrderError("record_episodes needs the tasks of sample_tasks first")
            error.kind = "out_of_order"
            raise error
        batches = list(valid_episodes)
        if len(batches) != len(self._tasks):
            raise _bad_argument(f"{len(batches)} episode batches for {len(self._tasks)} tasks: one batch per task, in order")
        scores = []
        for i, batch in enumerate(batches):
            rewards = np.asarray(getattr(batch, "rewards", None), dtype=np.float64)
            if rewards.ndim != 2:
                raise _bad_argument(f"episode batch {i}: rewards of shape {rewards.shape}, not (horizon, episodes)")
            scores.append(rewards.sum(axis=0).mean())
        self._record(np.asarray(scores))

    def _record(self, scores: npt.NDArray[np.float64]) -> None:
        assert self._tasks is not None, "callers check that tasks were drawn"
        epoch, n_epoch = self.engine.epoch, self.engine.config["n_epoch"]
        self.engine.record(epoch, self._tasks, scores)
        self._tasks = None
        if epoch >= n_epoch and not self._warned_past_schedule:
            self._warned_past_schedule = True
            warnings.warn(
                f"epoch {epoch} is past the schedule's n_epoch = {n_epoch}: the regions stay as they are from here on",
                stacklevel=3,
            )
