"""Replays an action sequence on a MuJoCo model with the PyPI `mujoco` bindings.

stdin: JSON {"model": path, "actions": [[...], ...]} (policy actions, as the Rust env gets them).
Each env step: ctrl = clip(a, -10, 10) / 10, 5 x mj_step, mj_rnePostConstraint.
stdout: JSON of the state after every step: qpos, qvel, cfrc_ext, torso x.
"""

import json
import sys

import mujoco
import numpy as np

request = json.load(sys.stdin)
model = mujoco.MjModel.from_xml_path(request["model"])
data = mujoco.MjData(model)
mujoco.mj_resetData(model, data)
mujoco.mj_forward(model, data)
mujoco.mj_rnePostConstraint(model, data)
torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "torso")
states = []
for action in request["actions"]:
    before = float(data.xpos[torso][0])
    data.ctrl[:] = np.clip(np.array(action), -10.0, 10.0) / 10.0
    for _ in range(5):
        mujoco.mj_step(model, data)
    mujoco.mj_rnePostConstraint(model, data)
    states.append(
        {
            "qpos": data.qpos.tolist(),
            "qvel": data.qvel.tolist(),
            "cfrc_ext": data.cfrc_ext.flatten().tolist(),
            "x_before": before,
            "x_after": float(data.xpos[torso][0]),
        }
    )
json.dump({"mujoco": mujoco.__version__, "timestep": model.opt.timestep, "states": states}, sys.stdout)
