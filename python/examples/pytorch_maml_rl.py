"""How a pytorch-maml-rl trainer (github.com/tristandeleu/pytorch-maml-rl, 21d4ba1)
takes its tasks from RMRL-GTS: the diff to its train.py, four lines added and one
changed, the same for 2D navigation and the velocity environments.

    --- train.py
    +++ train.py
    @@ imports @@
    +import rmrl_gts
    @@ def main(args): after metalearner = MAMLTRPO(...) @@
    +    curriculum = rmrl_gts.CurriculumTaskSampler.from_maml_rl_config(config, seed=args.seed or 0)
         num_iterations = 0
         for batch in trange(config['num-batches']):
    -        tasks = sampler.sample_tasks(num_tasks=config['meta-batch-size'])
    +        tasks = curriculum.sample_tasks(num_tasks=config['meta-batch-size'])
             futures = sampler.sample_async(tasks, ...)
             logs = metalearner.step(*futures, ...)
             train_episodes, valid_episodes = sampler.sample_wait(futures)
    +        curriculum.record_episodes(valid_episodes)

What it relies on, and what to know:

- `from_maml_rl_config` reads the config train.py loaded: ``env-name`` gives the
  space and the task key (``{'goal': array([x, y])}`` for 2DNavigation,
  ``{'velocity': v}`` for HalfCheetahVel and AntVel), ``env-kwargs``' ``low``/``high``
  the box, ``meta-batch-size`` the tasks per epoch and ``num-batches`` N_epoch.
- N_epoch is the schedule's length: Approach I's expansions start at
  num-batches/2 and reach the box's edge at num-batches. Training longer than
  that is allowed; the sampler warns once that the regions have stopped.
- ``env-kwargs``' ``low``/``high`` now set only the training box through the
  curriculum; the environments' own task sampling is no longer used for
  training (test.py still draws its test goals from them).
- The peer's HalfCheetah-Vel config has v ∈ [0, 2]; the paper (and a config
  without a range) uses [0, 3]: set ``high: 3.0`` to train as the paper does.
- `MultiTaskSampler` needs no change: its ``sample_tasks`` only passes through
  to the environment; ``sample_async(tasks)`` takes any list of task dicts.
- ``record_episodes(valid_episodes)`` goes after ``sample_wait``, on the
  post-adaptation episodes: each task's score is the mean over its episodes of
  the summed rewards (``get_returns``'s numbers), one batch per task in the
  order of ``sample_tasks``. ``record(get_returns(valid_episodes))`` also
  works; it takes the (tasks, episodes) array, task first.

Run as a script (or by ``python/tests/test_sampler.py``), this file runs
`train_loop`: train.py's loop with the diff applied, line for line, over
stand-ins of MultiTaskSampler, MAMLTRPO and trange with the peer's call
shapes, so it runs without torch or gym. The stand-in's post-adaptation
return is best near one task, so the curriculum has something to learn.
"""

import argparse
from typing import Any

import numpy as np
import numpy.typing as npt

import rmrl_gts

# The diff above, its added lines as they stand in train_loop below (the test checks).
ADDED_LINES = [
    "curriculum = rmrl_gts.CurriculumTaskSampler.from_maml_rl_config(config, seed=args.seed or 0)",
    "tasks = curriculum.sample_tasks(num_tasks=config['meta-batch-size'])",
    "curriculum.record_episodes(valid_episodes)",
]

# pytorch-maml-rl's own configs (configs/maml/*.yaml), as train.py loads them: the
# algorithm's settings, which both share, and each benchmark's own.
_MAML_TRPO = {
    "fast-batch-size": 20,
    "num-batches": 500,
    "num-steps": 1,
    "fast-lr": 0.1,
    "gamma": 0.99,
    "gae-lambda": 1.0,
    "max-kl": 1.0e-2,
    "cg-iters": 10,
    "cg-damping": 1.0e-5,
    "ls-max-steps": 15,
    "ls-backtrack-ratio": 0.8,
}
CONFIGS: dict[str, dict[str, Any]] = {
    "2d-navigation": {
        **_MAML_TRPO,
        "env-name": "2DNavigation-v0",
        "env-kwargs": {"low": -0.5, "high": 0.5},
        "meta-batch-size": 20,
    },
    "halfcheetah-vel": {
        **_MAML_TRPO,
        "env-name": "HalfCheetahVel-v2",
        "env-kwargs": {"low": 0.0, "high": 2.0, "normalization_scale": 10.0, "max_episode_steps": 100},
        "meta-batch-size": 40,
    },
}


class BatchEpisodes:
    """What the loop and get_returns read of pytorch-maml-rl's BatchEpisodes."""

    def __init__(self, rewards: npt.NDArray[np.float64]) -> None:
        self.rewards = rewards  # (horizon, episodes)
        self.lengths = [rewards.shape[0]] * rewards.shape[1]


class StandInSampler:
    """MultiTaskSampler's calls as train.py makes them: sample_async(tasks, ...) gives
    futures; sample_wait(futures) gives (train_episodes, valid_episodes), one batch per task."""

    def __init__(self, batch_size: int, seed: int) -> None:
        self.batch_size, self.rng = batch_size, np.random.default_rng(seed)

    def sample_tasks(self, num_tasks: int) -> list[dict[str, Any]]:
        raise AssertionError("with the curriculum, the environments' task sampling is not used")

    def sample_async(self, tasks: list[dict[str, Any]], **kwargs: Any) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
        return tasks, tasks

    def sample_wait(self, futures: tuple[list[dict[str, Any]], list[dict[str, Any]]]) -> tuple[list[BatchEpisodes], list[BatchEpisodes]]:
        def episodes(task: dict[str, Any], adapted: bool) -> BatchEpisodes:
            x = np.atleast_1d(np.asarray(task.get("velocity", task.get("goal")), dtype=np.float64))
            best = 0.8 if x.size == 1 else 0.0
            per_step = -np.abs(x - best).sum() - (0.0 if adapted else 0.5)
            return BatchEpisodes(per_step + self.rng.normal(0.0, 0.1, (100, self.batch_size)))

        train, valid = futures
        return [episodes(t, False) for t in train], [episodes(t, True) for t in valid]


class StandInMetalearner:
    def step(self, *futures: Any, **kwargs: Any) -> dict[str, Any]:
        return {}


def get_returns(episodes: list[BatchEpisodes]) -> npt.NDArray[np.float64]:
    """pytorch-maml-rl's maml_rl.utils.reinforcement_learning.get_returns."""
    return np.array([episode.rewards.sum(axis=0) for episode in episodes])


def trange(n: int) -> range:
    return range(n)


def train_loop(config: dict[str, Any], args: argparse.Namespace) -> rmrl_gts.CurriculumTaskSampler:
    """train.py's loop with the diff applied; the sampler and the metalearner are stand-ins."""
    sampler = StandInSampler(config["fast-batch-size"], args.seed or 0)
    metalearner = StandInMetalearner()
    curriculum = rmrl_gts.CurriculumTaskSampler.from_maml_rl_config(config, seed=args.seed or 0)
    num_iterations = 0
    for batch in trange(config["num-batches"]):
        tasks = curriculum.sample_tasks(num_tasks=config['meta-batch-size'])
        futures = sampler.sample_async(
            tasks, num_steps=config["num-steps"], fast_lr=config["fast-lr"], gamma=config["gamma"], gae_lambda=config["gae-lambda"], device="cpu"
        )
        logs = metalearner.step(
            *futures,
            max_kl=config["max-kl"],
            cg_iters=config["cg-iters"],
            cg_damping=config["cg-damping"],
            ls_max_steps=config["ls-max-steps"],
            ls_backtrack_ratio=config["ls-backtrack-ratio"],
        )
        train_episodes, valid_episodes = sampler.sample_wait(futures)
        curriculum.record_episodes(valid_episodes)
        num_iterations += sum(sum(episode.lengths) for episode in train_episodes)
        num_iterations += sum(sum(episode.lengths) for episode in valid_episodes)
        logs.update(tasks=tasks, num_iterations=num_iterations, train_returns=get_returns(train_episodes), valid_returns=get_returns(valid_episodes))
    return curriculum


def main(env: str = "halfcheetah-vel", batches: int = 20, seed: int = 0) -> rmrl_gts.CurriculumTaskSampler:
    config = dict(CONFIGS[env], **{"num-batches": batches})
    curriculum = train_loop(config, argparse.Namespace(seed=seed))
    regions = curriculum.engine.regions()
    print(f"{env}, after {batches} batches: T_easy below {regions['m1']:.3f}, T_middle [{regions['m1']:.3f}, {regions['m2']:.3f})")
    return curriculum


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", choices=sorted(CONFIGS), default="halfcheetah-vel")
    parser.add_argument("--batches", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    arguments = parser.parse_args()
    main(arguments.env, arguments.batches, arguments.seed)
