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

from typing import Any

import numpy as np
import numpy.typing as npt

from ._native import CallOrderError, Engine, InvalidInputError


class CurriculumTaskSampler:
    """The engine's tasks, one epoch at a time, as pytorch-maml-rl task dicts.

    Give it an `Engine`, or the engine's keyword arguments. ``key`` is the
    task dict's key: "velocity" for 1D spaces and "goal" for 2D by default.
    """

    def __init__(self, engine: Engine | None = None, *, key: str | None = None, **config: Any) -> None:
        if engine is not None and config:
            raise TypeError("give an Engine or its keyword arguments, not both")
        self.engine = engine if engine is not None else Engine(**config)
        self.key = key if key is not None else ("goal" if self.engine.dim == 2 else "velocity")
        self._tasks: npt.NDArray[np.float64] | None = None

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
        shape (N, episodes), as pytorch-maml-rl's ``get_returns(valid_episodes)``
        gives them, averaged here over episodes."""
        if self._tasks is None:
            error = CallOrderError("record needs the tasks of sample_tasks first")
            error.kind = "out_of_order"
            raise error
        scores = np.asarray(returns, dtype=np.float64)
        if scores.ndim == 2:
            scores = scores.mean(axis=1)
        self.engine.record(self.engine.epoch, self._tasks, scores)
        self._tasks = None
