"""A task source for learn2learn's meta-environments (``learn2learn.gym.MetaEnv``).

learn2learn's MAML-TRPO scripts draw each meta-batch with
``env.sample_tasks(meta_bsz)`` and set each task with ``env.set_task(task)``.
`CurriculumMetaEnv` wraps such an environment so that ``sample_tasks`` gives
the engine's tasks of the next epoch, in the environment's own task form
(``{'goal': array([x, y])}`` for ``Particles2D-v1``), and ``record(returns)``
takes back each task's post-adaptation return, in the order the tasks came::

    env = CurriculumMetaEnv(gym.make('Particles2D-v1'),
                            CurriculumTaskSampler(kind='symmetric_2d', tau_min=-0.5, tau_max=0.5,
                                                  tasks_per_epoch=meta_bsz, n_epoch=num_iterations))
    for iteration in range(num_iterations):
        valid_returns = []                                                  # added
        for task_config in env.sample_tasks(meta_bsz):                      # unchanged
            env.set_task(task_config)
            ...                                                             # adapt, then
            valid_episodes = task.run(clone, episodes=adapt_bsz)
            valid_returns.append(valid_episodes.reward().sum().item() / adapt_bsz)   # added
        env.record(valid_returns)                                           # added
        ...                                                                 # the meta-step

Everything else (``set_task``, ``get_task``, ``reset``, ``step``, spaces, seeding)
is the wrapped environment's. learn2learn's velocity-free MuJoCo tasks (forward
or backward, a direction on the circle) are not boxes, so this serves its 2D
navigation and any MetaEnv whose task is one value or point in a box (give the
sampler's ``key``).
"""

from __future__ import annotations

from typing import Any

import numpy.typing as npt

from .sampler import CurriculumTaskSampler


class CurriculumMetaEnv:
    """A learn2learn MetaEnv whose ``sample_tasks`` comes from the curriculum engine."""

    def __init__(self, env: Any, sampler: CurriculumTaskSampler) -> None:
        self.env = env
        self.sampler = sampler

    def sample_tasks(self, num_tasks: int) -> list[dict[str, Any]]:
        """The engine's next epoch of tasks; ``num_tasks`` must be its tasks per epoch."""
        return self.sampler.sample_tasks(num_tasks)

    def record(self, returns: npt.ArrayLike) -> None:
        """Each task's post-adaptation return, in the order `sample_tasks` gave them
        (shape (N,), or (N, episodes) averaged over episodes)."""
        self.sampler.record(returns)

    def set_task(self, task: dict[str, Any]) -> None:
        self.env.set_task(task)

    def get_task(self) -> Any:
        return self.env.get_task()

    def __getattr__(self, name: str) -> Any:
        # Only called for what this class lacks: the environment's own API.
        return getattr(self.env, name)
