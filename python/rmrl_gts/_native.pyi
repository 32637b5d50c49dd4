"""Types of the native module (python/src/lib.rs)."""

from typing import Any, Literal, TypedDict, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "CallOrderError",
    "ConfigError",
    "Engine",
    "EngineError",
    "InvalidInputError",
    "MAX_BINS",
    "MAX_BINS_PER_AXIS",
    "MAX_DIM",
    "MAX_SNAPSHOT_LEN",
    "MAX_TASKS",
    "SNAPSHOT_VERSION",
    "SnapshotError",
    "VERSION",
    "SPACE_KINDS",
    "STRATEGIES",
    "WEIGHT_MODES",
    "INTERPOLATIONS",
    "REGIONS",
    "ERROR_KINDS",
]

_SpaceKind = Literal["one_sided_1d", "symmetric_1d", "symmetric_2d", "box"]
_StrategyName = Literal["uniform", "approach1", "approach2", "rmrl_gts"]
_WeightModeName = Literal["paper", "weighted_mean"]
_InterpolationName = Literal["natural_spline", "pchip", "linear"]
_RegionName = Literal["all", "easy", "middle", "difficult"]

MAX_TASKS: int
MAX_BINS_PER_AXIS: int
MAX_BINS: int
MAX_DIM: int
MAX_SNAPSHOT_LEN: int
SNAPSHOT_VERSION: int
VERSION: str
# The names the engine accepts, from the core's tables (the Literals above
# spell the same; tests/test_engine.py checks that they agree).
SPACE_KINDS: tuple[_SpaceKind, ...]
STRATEGIES: tuple[_StrategyName, ...]
WEIGHT_MODES: tuple[_WeightModeName, ...]
INTERPOLATIONS: tuple[_InterpolationName, ...]
REGIONS: tuple[_RegionName, ...]
ERROR_KINDS: tuple[str, ...]

class EngineError(Exception):
    """The engine refused a call; the engine is unchanged."""

    kind: str
    """The refusal's name in snake case, e.g. "wrong_epoch", "task_outside_box", "bad_argument"."""

class ConfigError(EngineError): ...
class CallOrderError(EngineError): ...
class InvalidInputError(EngineError): ...
class SnapshotError(EngineError): ...

class _Config(TypedDict, total=False):
    """The paper's kinds have tau_min, tau_max and a number bin_width; a box
    has low, high, easy, scale and bin_width as one number per axis."""

    kind: _SpaceKind
    strategy: _StrategyName
    weight_mode: _WeightModeName
    interpolation: _InterpolationName
    tau_min: float
    tau_max: float
    bin_width: float | list[float]
    low: list[float]
    high: list[float]
    easy: list[float]
    scale: list[float]
    delta: float
    tasks_per_epoch: int
    n_epoch: int
    n_interval: int
    seed: int

class _Regions(TypedDict):
    m1: float
    m2: float
    expansions: int
    tau_mean: float

@final
class Engine:
    """The curriculum engine: next_tasks(e), then record(e, ...), for e = 0, 1, 2, ..."""

    def __new__(
        cls,
        *,
        kind: _SpaceKind | None = None,
        strategy: _StrategyName | None = None,
        weight_mode: _WeightModeName | None = None,
        interpolation: _InterpolationName | None = None,
        tau_min: float | None = None,
        tau_max: float | None = None,
        bin_width: float | npt.ArrayLike | None = None,
        low: npt.ArrayLike | None = None,
        high: npt.ArrayLike | None = None,
        easy: npt.ArrayLike | None = None,
        scale: float | npt.ArrayLike | None = None,
        delta: float | None = None,
        tasks_per_epoch: int | None = None,
        n_epoch: int | None = None,
        n_interval: int | None = None,
        seed: int | None = None,
    ) -> Engine: ...
    @property
    def config(self) -> _Config: ...
    @property
    def epoch(self) -> int: ...
    @property
    def awaiting_record(self) -> bool: ...
    @property
    def dim(self) -> Literal[1, 2, 3]: ...
    @property
    def bins(self) -> tuple[int] | tuple[int, int] | tuple[int, int, int]: ...
    def next_tasks(self, epoch: int) -> npt.NDArray[np.float64]: ...
    @property
    def tasks(self) -> npt.NDArray[np.float64]: ...
    def record(self, epoch: int, tasks: npt.ArrayLike, scores: npt.ArrayLike) -> None: ...
    def regions(self) -> _Regions: ...
    def region_of(self, task: npt.ArrayLike) -> Literal["easy", "middle", "difficult"]: ...
    def f(self) -> npt.NDArray[np.float64]: ...
    def f_bar(self) -> npt.NDArray[np.float64]: ...
    def p(self, region: _RegionName = "all") -> npt.NDArray[np.float64]: ...
    def bin_difficulty(self) -> npt.NDArray[np.float64]: ...
    def save(self) -> bytes: ...
    @staticmethod
    def restore(snapshot: bytes) -> Engine: ...
    def __reduce__(self) -> tuple[Any, tuple[bytes]]: ...
    def __copy__(self) -> Engine: ...
    def __deepcopy__(self, memo: Any) -> Engine: ...
    def __eq__(self, other: object, /) -> bool: ...
