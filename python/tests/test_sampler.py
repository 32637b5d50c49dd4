"""The pytorch-maml-rl adapter, its example script and the README's Python example."""

import pathlib
import re
import runpy

import numpy as np
import pytest

import rmrl_gts

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_velocity_tasks_come_as_velocity_dicts_and_returns_go_back_per_task():
    sampler = rmrl_gts.CurriculumTaskSampler(tasks_per_epoch=8, n_epoch=10, seed=3)
    twin = rmrl_gts.Engine(tasks_per_epoch=8, n_epoch=10, seed=3)
    for epoch in range(4):
        tasks = sampler.sample_tasks(num_tasks=8)
        assert [set(t) for t in tasks] == [{"velocity"}] * 8 and all(isinstance(t["velocity"], float) for t in tasks)
        drawn = twin.next_tasks(epoch)
        assert [t["velocity"] for t in tasks] == list(drawn[:, 0])
        returns = np.outer([t["velocity"] for t in tasks], [1.0, 2.0, 3.0])  # (tasks, episodes)
        sampler.record(returns)
        twin.record(epoch, drawn, returns.mean(axis=1))
        assert sampler.engine == twin
    assert sampler.epoch == 4


def test_navigation_goals_come_as_arrays_and_mistakes_raise():
    sampler = rmrl_gts.CurriculumTaskSampler(kind="symmetric_2d", tau_min=-0.5, tau_max=0.5, tasks_per_epoch=20)
    with pytest.raises(rmrl_gts.CallOrderError):
        sampler.record(np.zeros(20))
    with pytest.raises(rmrl_gts.InvalidInputError):
        sampler.sample_tasks(num_tasks=40)
    tasks = sampler.sample_tasks()
    assert all(set(t) == {"goal"} and t["goal"].shape == (2,) for t in tasks)
    assert np.all(np.abs([t["goal"] for t in tasks]) <= 0.5)
    with pytest.raises(rmrl_gts.InvalidInputError):
        sampler.record(np.zeros(19))
    sampler.record(np.zeros(20))  # the refusal kept the tasks: the record can follow
    with pytest.raises(TypeError):
        rmrl_gts.CurriculumTaskSampler(rmrl_gts.Engine(), seed=1)


def test_the_example_runs_train_pys_loop_with_its_diff_for_both_kinds_of_env():
    path = ROOT / "python" / "examples" / "pytorch_maml_rl.py"
    example = runpy.run_path(str(path))
    for env, key in [("2d-navigation", "goal"), ("halfcheetah-vel", "velocity")]:
        curriculum = example["main"](env=env, batches=12, seed=1)
        assert curriculum.epoch == 12 and curriculum.key == key
        assert curriculum.engine.regions()["expansions"] >= 1, "the schedule moved by its second half"
    # Every added line of the diff in the docstring is a line train_loop runs.
    source = path.read_text()
    loop = source.split("def train_loop", 1)[1].split("\ndef ", 1)[0]
    docstring = source.split('"""', 2)[1]
    added = [line.strip()[1:].strip() for line in docstring.splitlines() if line.strip().startswith("+") and not line.strip().startswith("+++")]
    assert added[1:] == example["ADDED_LINES"], added
    assert added[0] == "import rmrl_gts" and "\nimport rmrl_gts\n" in source
    for line in example["ADDED_LINES"]:
        assert line in loop, line


def test_the_readme_python_example_runs():
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Using the engine from Python", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    exec(compile(code, "README.md", "exec"), {})


# pytorch-maml-rl's own configs (configs/maml/*.yaml at 21d4ba1), as train.py loads them.
NAVIGATION = {"env-name": "2DNavigation-v0", "env-kwargs": {"low": -0.5, "high": 0.5}, "meta-batch-size": 20, "num-batches": 500}
HALFCHEETAH = {"env-name": "HalfCheetahVel-v2", "env-kwargs": {"low": 0.0, "high": 2.0, "max_episode_steps": 100}, "meta-batch-size": 40, "num-batches": 500}
ANT = {"env-name": "AntVel-v2", "env-kwargs": {"low": 0.0, "high": 3.0}, "meta-batch-size": 40, "num-batches": 500}


def test_a_pytorch_maml_rl_config_gives_its_space_box_batch_and_schedule():
    nav = rmrl_gts.CurriculumTaskSampler.from_maml_rl_config(NAVIGATION, seed=4)
    c = nav.engine.config
    assert (c["kind"], c["tau_min"], c["tau_max"], c["tasks_per_epoch"], c["n_epoch"], c["seed"]) == ("symmetric_2d", -0.5, 0.5, 20, 500, 4)
    assert nav.key == "goal" and all(t["goal"].shape == (2,) for t in nav.sample_tasks(20))
    cheetah = rmrl_gts.CurriculumTaskSampler.from_maml_rl_config(HALFCHEETAH)
    c = cheetah.engine.config
    assert (c["kind"], c["tau_min"], c["tau_max"], c["tasks_per_epoch"]) == ("one_sided_1d", 0.0, 2.0, 40), "the config's own range"
    assert cheetah.key == "velocity"
    # Without a range in the config, the paper's [0, 3]; engine arguments override the rest.
    bare = rmrl_gts.CurriculumTaskSampler.from_maml_rl_config({"env-name": "AntVel-v1"}, strategy="uniform")
    assert (bare.engine.config["tau_min"], bare.engine.config["tau_max"], bare.engine.config["strategy"]) == (0.0, 3.0, "uniform")
    assert rmrl_gts.CurriculumTaskSampler.from_maml_rl_config(ANT).engine.config["tau_max"] == 3.0


def test_an_unknown_env_or_an_asymmetric_box_is_refused_by_name():
    with pytest.raises(rmrl_gts.ConfigError, match="2DNavigation-vN, HalfCheetahVel-vN, AntVel-vN") as e:
        rmrl_gts.CurriculumTaskSampler.from_maml_rl_config({"env-name": "HalfCheetahDir-v2"})
    assert e.value.kind == "unsupported_env"
    with pytest.raises(rmrl_gts.ConfigError, match="low = -high"):
        rmrl_gts.CurriculumTaskSampler.from_maml_rl_config({"env-name": "2DNavigation-v0", "env-kwargs": {"low": 0.0, "high": 1.0}})


class Episodes:
    """What pytorch-maml-rl's get_returns reads of a BatchEpisodes: rewards, (horizon, episodes)."""

    def __init__(self, rewards):
        self.rewards = rewards


def test_record_episodes_scores_each_task_itself_and_record_refuses_a_transposed_array():
    config = dict(tasks_per_epoch=6, n_epoch=10, seed=2)
    by_episodes, by_returns = rmrl_gts.CurriculumTaskSampler(**config), rmrl_gts.CurriculumTaskSampler(**config)
    rng = np.random.default_rng(5)
    for _ in range(3):
        tasks = by_episodes.sample_tasks()
        assert by_returns.sample_tasks() == tasks
        rewards = [rng.normal(size=(100, 4)) for _ in tasks]  # horizon 100, 4 episodes a task
        by_episodes.record_episodes(Episodes(r) for r in rewards)
        returns = np.array([r.sum(axis=0) for r in rewards])  # (tasks, episodes), get_returns's shape
        with pytest.raises(rmrl_gts.InvalidInputError, match=r"expected \(6,\) or \(6, episodes\), task first"):
            by_returns.record(returns.T)  # (episodes, tasks): refused, not averaged the wrong way
        by_returns.record(returns)
        assert by_episodes.engine == by_returns.engine
    by_episodes.sample_tasks()
    with pytest.raises(rmrl_gts.InvalidInputError, match="5 episode batches for 6 tasks"):
        by_episodes.record_episodes([Episodes(np.zeros((10, 2)))] * 5)
    with pytest.raises(rmrl_gts.InvalidInputError, match=r"rewards of shape \(10,\)"):
        by_episodes.record_episodes([Episodes(np.zeros(10))] * 6)


def test_a_run_past_its_schedule_is_told_once():
    sampler = rmrl_gts.CurriculumTaskSampler(tasks_per_epoch=4, n_epoch=2, seed=1)
    for _ in range(2):
        sampler.sample_tasks()
        sampler.record(np.zeros(4))
    sampler.sample_tasks()
    with pytest.warns(UserWarning, match="epoch 2 is past the schedule's n_epoch = 2"):
        sampler.record(np.zeros(4))
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sampler.sample_tasks()
        sampler.record(np.zeros(4))  # said once only


class Particles2D:
    """learn2learn's Particles2DEnv as its MAML-TRPO script uses it: sample_tasks, set_task,
    get_task, reset, step (reward: minus the distance to the goal)."""

    def __init__(self):
        self.rng = np.random.default_rng(0)
        self.set_task(self.sample_tasks(1)[0])

    def sample_tasks(self, num_tasks):
        return [{"goal": goal} for goal in self.rng.uniform(-0.5, 0.5, size=(num_tasks, 2))]

    def set_task(self, task):
        self._task, self._goal = task, task["goal"]

    def get_task(self):
        return self._task

    def reset(self):
        self._state = np.zeros(2)
        return self._state

    def step(self, action):
        self._state = self._state + np.clip(action, -0.1, 0.1)
        return self._state, -float(np.linalg.norm(self._state - self._goal)), False, self._task


def test_a_learn2learn_meta_env_draws_its_tasks_from_the_engine():
    sampler = rmrl_gts.CurriculumTaskSampler(kind="symmetric_2d", tau_min=-0.5, tau_max=0.5, tasks_per_epoch=8, n_epoch=6, seed=3)
    twin = rmrl_gts.Engine(kind="symmetric_2d", tau_min=-0.5, tau_max=0.5, tasks_per_epoch=8, n_epoch=6, seed=3)
    env = rmrl_gts.CurriculumMetaEnv(Particles2D(), sampler)
    for iteration in range(6):
        valid_returns, goals = [], []
        for task_config in env.sample_tasks(8):
            goals.append(task_config["goal"])
            env.set_task(task_config)
            assert env.get_task() is task_config
            env.reset()
            # A stand-in for adaptation and the validation episodes: walk towards the goal.
            rewards = [env.step(0.1 * np.sign(task_config["goal"]))[1] for _ in range(5)]
            valid_returns.append(sum(rewards))
        drawn = twin.next_tasks(iteration)
        assert np.array_equal(np.array(goals), drawn), "the engine's tasks, in its order"
        env.record(valid_returns)
        twin.record(iteration, drawn, valid_returns)
        assert sampler.engine == twin
    with pytest.raises(rmrl_gts.InvalidInputError):
        env.sample_tasks(5)
    assert env.rng is env.env.rng, "the rest is the wrapped environment's"
