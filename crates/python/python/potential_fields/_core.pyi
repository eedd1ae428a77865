"""Type stubs of the Rust half of `potential_fields` (crates/python/src). Use the package's
own names (`potential_fields.Scenario`, `potential_fields.run`); `run`, `sweep` and
`benchmark` here are the thin functions the Python half wraps."""

import os
from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Sequence, Union, final

import numpy as np
import numpy.typing as npt
from typing_extensions import TypedDict, Unpack

__version__: str
__all__ = [
    "InputError",
    "ScenarioError",
    "SettingsError",
    "__version__",
    "Scenario",
    "EpisodeData",
    "Planner",
    "Observation",
    "Command",
    "Env",
    "VecEnv",
    "run",
    "planners",
    "trace_columns",
    "planner_config",
    "replay",
    "mcap",
    "sweep",
    "benchmark",
    "benchmark_file",
]

_Path = Union[str, "os.PathLike[str]"]
_Pair = Union[Sequence[float], npt.NDArray[np.float64]]

class InputError(ValueError):
    """Bad input the user can fix; the message names the file and the field."""

class ScenarioError(InputError):
    """A scenario that cannot be read or is not valid."""

class SettingsError(InputError):
    """An unknown planner, or a setting it does not have or cannot take."""

@final
class Scenario:
    """A validated, immutable scenario."""

    @staticmethod
    def load(path: _Path, *, max_obstacles: Optional[int] = None, max_steps_limit: Optional[int] = None) -> Scenario: ...
    @staticmethod
    def from_json(
        text: str,
        *,
        source: Optional[str] = None,
        max_obstacles: Optional[int] = None,
        max_steps_limit: Optional[int] = None,
    ) -> Scenario: ...
    @staticmethod
    def from_dict(
        data: Mapping[str, Any], *, max_obstacles: Optional[int] = None, max_steps_limit: Optional[int] = None
    ) -> Scenario: ...
    @staticmethod
    def report(name: str) -> Scenario: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self, *, pretty: bool = True) -> str: ...
    def save(self, path: _Path) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def dt(self) -> float: ...
    @property
    def step_limit(self) -> int: ...
    @property
    def field(self) -> tuple[float, float, float, float]: ...
    @property
    def obstacle_count(self) -> int: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class EpisodeData:
    """A recorded episode; `potential_fields.Episode` wraps it."""

    def columns(self) -> dict[str, np.ndarray]: ...
    def obstacles(self) -> npt.NDArray[np.float64]: ...
    def target(self) -> npt.NDArray[np.float64]: ...
    def headings(self) -> npt.NDArray[np.float64]: ...
    def perceived(self) -> list[npt.NDArray[np.float64]]: ...
    def metrics(self) -> dict[str, Any]: ...
    def flag_names(self) -> list[tuple[int, str]]: ...
    def markers(self) -> list[tuple[str, float, float, float]]: ...
    @property
    def planner(self) -> str: ...
    @property
    def scenario_object(self) -> Scenario: ...
    @property
    def scenario(self) -> str: ...
    @property
    def dt(self) -> float: ...

class _EnvKeywords(TypedDict, total=False):
    """The keywords of `potential_fields.gym`'s environments (None: not given)."""

    worlds: Union[str, Sequence[int], None]
    worlds_file: Optional[_Path]
    paths_file: Optional[_Path]
    entrants: Optional[_Path]
    condition: Optional[str]
    robot: Optional[str]
    sensing: Optional[str]
    v_max: Optional[float]
    control_period: Optional[float]
    clock: Optional[str]
    body: Optional[str]
    vary: bool
    reward: Optional[Mapping[str, float]]
    action: Optional[str]
    frame: Optional[str]
    nearest: int
    fields: Optional[Mapping[str, Any]]

_Parts = list[tuple[str, list[int]]]
_Describe = tuple[_Parts, tuple[float, float], tuple[float, float], float]

@final
class Env:
    """One learning environment (`studies::gym`); `potential_fields.gym` wraps it."""

    def __new__(
        cls,
        benchmark: str,
        *,
        root: _Path,
        **kwargs: Unpack[_EnvKeywords],
    ) -> Env: ...
    def describe(self) -> _Describe: ...
    @property
    def world_ids(self) -> Optional[list[int]]: ...
    def reset(
        self, seed: Optional[int] = None, world: Optional[int] = None, trial: Optional[int] = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]: ...
    def step(
        self, action: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, Any]]: ...
    def observation(self) -> Optional[Observation]: ...
    def state(self) -> Optional[tuple[tuple[float, float], float, int]]: ...

@final
class VecEnv:
    """`num_envs` learning environments stepped together on rayon's threads."""

    def __new__(
        cls,
        benchmark: str,
        *,
        root: _Path,
        num_envs: int,
        threads: Optional[int] = None,
        **kwargs: Unpack[_EnvKeywords],
    ) -> VecEnv: ...
    def describe(self) -> _Describe: ...
    @property
    def world_ids(self) -> Optional[list[int]]: ...
    @property
    def num_envs(self) -> int: ...
    def reset(self, seed: Optional[int] = None) -> tuple[npt.NDArray[np.float32], dict[str, Any]]: ...
    def step(
        self, actions: npt.NDArray[np.float64]
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        dict[str, Any],
    ]: ...

@final
class Observation:
    """What a planner may know at one step; kept on the Rust side, updated in place."""

    def __new__(
        cls,
        scenario: Optional[Scenario] = None,
        *,
        position: Optional[_Pair] = None,
        velocity: Optional[_Pair] = None,
        target: Optional[_Pair] = None,
        target_velocity: Optional[_Pair] = None,
        obstacles: Optional[npt.ArrayLike] = None,
        step: int = 0,
        time: Optional[float] = None,
        dt: Optional[float] = None,
        heading: Optional[float] = None,
        yaw_rate: Optional[float] = None,
    ) -> Observation: ...
    def update(
        self,
        step: Optional[int] = None,
        position: Optional[_Pair] = None,
        velocity: Optional[_Pair] = None,
        target: Optional[_Pair] = None,
        target_velocity: Optional[_Pair] = None,
        obstacles: Optional[npt.ArrayLike] = None,
        time: Optional[float] = None,
        heading: Optional[float] = None,
        yaw_rate: Optional[float] = None,
    ) -> None: ...
    @property
    def step(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def position(self) -> tuple[float, float]: ...
    @property
    def velocity(self) -> tuple[float, float]: ...
    @property
    def target(self) -> tuple[float, float]: ...
    @property
    def obstacles(self) -> list[tuple[float, float, float, float, float]]: ...

@final
class Command:
    """A planner's output for one step."""

    @property
    def tau_x(self) -> float: ...
    @property
    def tau_y(self) -> float: ...
    @property
    def tau(self) -> tuple[float, float]: ...
    @property
    def flags(self) -> int: ...
    @property
    def flag_names(self) -> list[str]: ...
    @property
    def twist(self) -> Optional[tuple[float, float]]: ...

@final
class Planner:
    """A planner of the registry, stepped by the caller."""

    def __new__(
        cls,
        planner: str,
        *,
        profile: Optional[str] = None,
        guided: bool = False,
        safe: bool = False,
        settings: Optional[Mapping[str, Any]] = None,
        scenario: Optional[Scenario] = None,
        **kwargs: Any,
    ) -> Planner: ...
    def reset(self, observation: Observation) -> None: ...
    def command(self, observation: Observation) -> Command: ...
    def markers(self) -> list[tuple[str, float, float, float]]: ...
    def _repeat(self, observation: Observation, n: int) -> Optional[Command]: ...
    @property
    def name(self) -> str: ...
    @property
    def config(self) -> str: ...
    @property
    def flag_names(self) -> list[tuple[int, str]]: ...

def run(
    scenario: Scenario,
    planner: str,
    *,
    profile: Optional[str] = None,
    guided: bool = False,
    safe: bool = False,
    settings: Optional[Mapping[str, Any]] = None,
    max_steps: Optional[int] = None,
    stop_on_collision: bool = True,
    settle: Optional[float] = None,
    **kwargs: Any,
) -> EpisodeData: ...
def planners() -> list[tuple[str, list[str]]]: ...
def trace_columns() -> list[str]: ...
def replay(path: _Path, episodes: Sequence[EpisodeData], *, title: Optional[str] = None) -> int: ...
def mcap(path: _Path, episodes: Sequence[EpisodeData]) -> int: ...
def planner_config(
    planner: str,
    *,
    profile: Optional[str] = None,
    guided: bool = False,
    safe: bool = False,
    settings: Optional[Mapping[str, Any]] = None,
    **kwargs: Any,
) -> str: ...
def benchmark_file(root: _Path, relative: str) -> Path: ...
def sweep(
    out: _Path,
    *,
    path: Optional[_Path] = None,
    text: Optional[str] = None,
    base: Optional[_Path] = None,
    threads: Optional[int] = None,
    resume: bool = False,
    batch: int = 2048,
    shard: Optional[str] = None,
    max_cells: int = 20_000_000,
    max_obstacles: Optional[int] = None,
    max_steps_limit: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> tuple[int, int]: ...
def benchmark(
    name: str,
    *,
    worlds: _Path,
    entrants: _Path,
    out: _Path,
    paths: Optional[_Path] = None,
    planners: Sequence[str] = ...,
    settings: Optional[Mapping[str, Any]] = None,
    conditions: Sequence[str] = ...,
    robot: Optional[str] = None,
    sensing: Optional[str] = None,
    v_max: Optional[float] = None,
    control_period: Optional[float] = None,
    trials: Optional[int] = None,
    clock: Optional[str] = None,
    body: Optional[str] = None,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> tuple[str, str, list[tuple[str, str]]]: ...
