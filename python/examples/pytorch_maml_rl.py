"""How a pytorch-maml-rl trainer (github.com/tristandeleu/pytorch-maml-rl)
takes its tasks from RMRL-GTS: two lines of its train.py change.

    curriculum = rmrl_gts.CurriculumTaskSampler(tau_max=3.0, tasks_per_epoch=config['meta-batch-size'],
                                                n_epoch=args.num_batches, seed=args.seed)
    for batch in trange(config['num-batches']):
        tasks = sampler.sample_tasks(num_tasks=config['meta-batch-size'])   # before
        tasks = curriculum.sample_tasks()                                   # after (line 1)
        futures = sampler.sample_async(tasks, num_steps=..., fast_lr=..., gamma=..., gae_lambda=..., device=...)
        logs = metalearner.step(*futures, max_kl=..., cg_iters=..., cg_damping=..., ls_max_steps=..., ls_backtrack_ratio=...)
        train_episodes, valid_episodes = sampler.sample_wait(futures)
        curriculum.record(get_returns(valid_episodes))                      # new (line 2)

`get_returns(valid_episodes)` is each task's post-adaptation episode returns,
shape (tasks, episodes); `record` averages them per task. For 2D navigation
use ``kind="symmetric_2d", tau_min=-L, tau_max=L`` and the tasks come as
``{'goal': array([x, y])}``.

Run as a script, this file drives the same loop for a few epochs with a
stand-in for the MAML step (a return that is best near v = 0.8), so it runs
without torch or gym.
"""

import argparse
from typing import Any

import numpy as np
import numpy.typing as npt

import rmrl_gts


def stand_in_post_adaptation_returns(tasks: list[dict[str, Any]], episodes: int, rng: np.random.Generator) -> npt.NDArray[np.float64]:
    """Each task's valid-episode returns, shape (tasks, episodes): what get_returns(valid_episodes) gives."""
    v = np.array([task["velocity"] for task in tasks])
    return -30.0 * np.abs(v - 0.8)[:, None] + rng.normal(0.0, 1.0, (len(tasks), episodes))


def main(epochs: int = 20, seed: int = 0) -> rmrl_gts.CurriculumTaskSampler:
    curriculum = rmrl_gts.CurriculumTaskSampler(tau_max=3.0, tasks_per_epoch=40, n_epoch=epochs, seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(epochs):
        tasks = curriculum.sample_tasks(num_tasks=40)
        returns = stand_in_post_adaptation_returns(tasks, episodes=20, rng=rng)
        curriculum.record(returns)
    regions = curriculum.engine.regions()
    print(f"after {epochs} epochs: T_easy below {regions['m1']:.3f}, T_middle [{regions['m1']:.3f}, {regions['m2']:.3f})")
    return curriculum


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--epochs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    main(args.epochs, args.seed)
