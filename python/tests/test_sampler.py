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


def test_the_example_script_runs_the_loop():
    example = runpy.run_path(str(ROOT / "python" / "examples" / "pytorch_maml_rl.py"))
    curriculum = example["main"](epochs=12, seed=1)
    assert curriculum.epoch == 12 and curriculum.engine.regions()["expansions"] >= 1


def test_the_readme_python_example_runs():
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Using the engine from Python", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    exec(compile(code, "README.md", "exec"), {})
