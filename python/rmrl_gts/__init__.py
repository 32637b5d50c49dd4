"""RMRL-GTS curriculum task sampling for meta-RL trainers.

`Engine` is the curriculum engine of the paper (SPEC §3-§6): each epoch,
``next_tasks(epoch)`` gives the tasks to train on and ``record(epoch, tasks,
scores)`` takes back their post-adaptation scores. `CurriculumTaskSampler`
wraps it in the form pytorch-maml-rl's training loop uses. Every refusal
raises an `EngineError` subclass and leaves the engine unchanged.
"""

from ._native import (
    ERROR_KINDS,
    INTERPOLATIONS,
    MAX_BINS,
    MAX_BINS_PER_AXIS,
    MAX_DIM,
    MAX_SNAPSHOT_LEN,
    MAX_TASKS,
    REGIONS,
    SNAPSHOT_VERSION,
    SPACE_KINDS,
    STRATEGIES,
    VERSION,
    WEIGHT_MODES,
    CallOrderError,
    ConfigError,
    Engine,
    EngineError,
    InvalidInputError,
    SnapshotError,
)
from .learn2learn import CurriculumMetaEnv
from .sampler import CurriculumTaskSampler

__version__ = VERSION
__all__ = [
    "Engine",
    "CurriculumTaskSampler",
    "CurriculumMetaEnv",
    "EngineError",
    "ConfigError",
    "CallOrderError",
    "InvalidInputError",
    "SnapshotError",
    "MAX_TASKS",
    "MAX_BINS_PER_AXIS",
    "MAX_BINS",
    "MAX_DIM",
    "MAX_SNAPSHOT_LEN",
    "SNAPSHOT_VERSION",
    "VERSION",
    "SPACE_KINDS",
    "STRATEGIES",
    "WEIGHT_MODES",
    "INTERPOLATIONS",
    "REGIONS",
    "ERROR_KINDS",
]
