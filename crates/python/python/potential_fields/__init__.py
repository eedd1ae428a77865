"""Reactive robot navigation with potential fields, from Python.

The planners of T. Wilschut's 2011 report (``wilschut``, in its ``as-printed`` and
``corrected`` profiles) and L. Mouton's baseline (``mouton``), beside DWA, ORCA, Khatib's
field and a straight line; each also ``+guided`` (a global path) and ``+safe`` (a
control-barrier-function filter). The Rust core runs them; this package hands you:

- :class:`Scenario`: read (``Scenario.load``), build (:func:`scenario`) and write scenarios;
- :func:`run`: one episode, its trace as numpy arrays and every metric of the tables;
- :class:`Planner`, :class:`Observation`: a planner stepped by a loop of your own;
- :func:`sweep`, :func:`barn`, :func:`dynabarn`: many episodes on every core, as pandas
  DataFrames.

Example::

    import potential_fields as pf

    sc = pf.Scenario.load("bench-scenarios/ch8_1_one_obstacle.json")
    ep = pf.run(sc, "wilschut", profile="corrected", escape={"gain": 1.5})
    print(ep.outcome, ep.completion_time, ep.x[-1], ep.y[-1])

Bad input raises :class:`InputError` (a ``ValueError``; :class:`ScenarioError` and
:class:`SettingsError` are its kinds) with the message ``compare`` prints.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _core
from ._core import (
    Command,
    InputError,
    Observation,
    Planner,
    Scenario,
    ScenarioError,
    SettingsError,
    __version__,
)

__all__ = [
    "Command",
    "Episode",
    "InputError",
    "Observation",
    "Planner",
    "Scenario",
    "ScenarioError",
    "SettingsError",
    "BenchmarkResult",
    "SweepResult",
    "barn",
    "dynabarn",
    "planner_config",
    "planners",
    "replay",
    "run",
    "scenario",
    "sweep",
    "__version__",
]

PathLike = Union[str, "os.PathLike[str]"]
Progress = Union[bool, None, Callable[[int, int], Any]]


def planners() -> dict:
    """Every registered planner id, with its profiles (the first is the default)."""
    return {name: list(profiles) for name, profiles in _core.planners()}


def planner_config(
    planner: str,
    *,
    profile: Optional[str] = None,
    guided: bool = False,
    safe: bool = False,
    settings: Optional[Mapping[str, Any]] = None,
    **kwargs: Any,
) -> dict:
    """A planner's whole configuration with ``settings`` and keyword settings applied: every
    setting it has, with its value. Raises :class:`SettingsError` naming an unknown one."""
    text = _core.planner_config(
        planner, profile=profile, guided=guided, safe=safe, settings=_dict(settings), **kwargs
    )
    return json.loads(text)


def _dict(settings: Optional[Mapping[str, Any]]) -> Optional[dict]:
    return None if settings is None else dict(settings)


def _obstacle(spec: Any) -> dict:
    """An obstacle of a scenario file from a dict (as in the file) or a tuple
    ``(x, y, radius)`` or ``(x, y, radius, vx, vy)``."""
    if isinstance(spec, Mapping):
        return dict(spec)
    values = [float(v) for v in spec]
    if len(values) == 3:
        return {"centre": values[:2], "radius": values[2]}
    if len(values) == 5:
        return {
            "centre": values[:2],
            "radius": values[2],
            "motion": {"type": "constant_velocity", "velocity": values[3:]},
        }
    raise ScenarioError(f"obstacles: expected (x, y, radius) or (x, y, radius, vx, vy), got {spec!r}")


def scenario(
    name: str = "custom",
    *,
    obstacles: Iterable[Any] = (),
    start: Optional[Sequence[float]] = None,
    target: Optional[Sequence[float]] = None,
    target_velocity: Optional[Sequence[float]] = None,
    robot: Optional[Mapping[str, Any]] = None,
    field: Optional[Sequence[float]] = None,
    **fields: Any,
) -> Scenario:
    """Builds a scenario in code, over the report's set-up (a 5 m x 5 m field, dt = 1/32 s, the
    report's robot at rest at the origin, the target at rest at (4, 4), 1,000 steps).

    ``obstacles`` are ``(x, y, radius)``, ``(x, y, radius, vx, vy)`` or dicts of the file
    format (keyframed motion, say); ``robot`` overrides fields of the robot (``v_max``,
    ``a_max``, ``radius``, ``drive``...); ``field`` is ``(left, bottom, right, top)``; any other
    keyword is a top-level field of the file (``dt``, ``max_steps``, ``time_limit``,
    ``completion_tolerance``, ``sensing``, ``settings``, ``description``). The result is checked
    as a file is: :class:`ScenarioError` names the field.
    """
    d = Scenario.report(name).to_dict()
    d["obstacles"] = [_obstacle(o) for o in obstacles]
    if start is not None:
        d["robot"]["position"] = [float(v) for v in start]
    if robot:
        d["robot"].update(robot)
    if target is not None:
        d["target"]["position"] = [float(v) for v in target]
    if target_velocity is not None:
        d["target"]["velocity"] = [float(v) for v in target_velocity]
    if field is not None:
        left, bottom, right, top = (float(v) for v in field)
        d["field"] = {"left": left, "bottom": bottom, "right": right, "top": top}
    d.update(fields)
    return Scenario.from_dict(d)


def _scenario_of(s: Union[Scenario, PathLike]) -> Scenario:
    return s if isinstance(s, Scenario) else Scenario.load(os.fspath(s))


class Episode:
    """One recorded episode: the trace, one row per step (step 0 first), as numpy arrays, and
    every metric of the results tables.

    The columns are those of ``compare run --trace``, with the same values bit for bit:
    ``step, t, x, y, vx, vy, ax, ay, tau_x, tau_y, speed, distance_to_target, clearance``
    (NaN where there is no obstacle) and ``flags`` (the planner's bits; :attr:`flag_names`).
    """

    #: The trace's columns, in order, as the Rust side lists them (one list for the CSV trace
    #: and these arrays); each is an attribute, a read-only numpy array.
    COLUMNS = tuple(_core.trace_columns())

    def __init__(self, data: "_core.EpisodeData") -> None:
        self._data = data
        self.trace: dict = data.columns()
        for name, column in self.trace.items():
            column.setflags(write=False)
            setattr(self, name, column)
        #: Every metric of the tables (``None`` where a table shows no value) and the counts.
        self.metrics: dict = data.metrics()
        self.outcome: str = self.metrics["outcome"]
        self.reached: bool = self.metrics["reached"]
        self.collided: bool = self.metrics["collided"]
        self.completion_time: Optional[float] = self.metrics["completion_time"]
        self.planner: str = data.planner
        self.scenario: str = data.scenario
        self.dt: float = data.dt
        #: ``{bit: name}`` of the flags the planner sets.
        self.flag_names: dict = dict(data.flag_names())
        self._obstacles: Optional[np.ndarray] = None
        self._heading: Optional[np.ndarray] = None
        self._perceived: Optional[list] = None

    def __getattr__(self, name: str) -> np.ndarray:
        """A trace column by name (``ep.x``, ``ep.flags``): one of :attr:`COLUMNS`."""
        # Only reached for names that are not attributes: the columns are set in __init__.
        raise AttributeError(f"Episode has no attribute {name!r} (its columns: {', '.join(self.COLUMNS)})")

    @property
    def obstacles(self) -> np.ndarray:
        """Obstacle centres at every step, shape ``(steps, obstacles, 2)``."""
        if self._obstacles is None:
            self._obstacles = self._data.obstacles()
        return self._obstacles

    @property
    def heading(self) -> np.ndarray:
        """Where the robot faced at every step, rad, shape ``(steps,)``: a differential
        drive's heading (it moves along it), or the way a holonomic robot last moved (its
        lidar looks along it)."""
        if self._heading is None:
            self._heading = self._data.headings()
            self._heading.setflags(write=False)
        return self._heading

    @property
    def perceived(self) -> list:
        """What the planner was given at every step under a lidar: a list with one
        ``(k, 3)`` array of ``(x, y, radius)`` a step (the tracked circles, or the scan's
        points with radius 0), not the true obstacles; an empty list under exact sensing."""
        if self._perceived is None:
            self._perceived = self._data.perceived()
        return self._perceived

    @property
    def target_path(self) -> np.ndarray:
        """The target's position at every step, shape ``(steps, 2)``."""
        return self._data.target()

    @property
    def markers(self) -> list:
        """``(kind, x, y, radius)`` of every ghost (``"ghost"``) or virtual obstacle
        (``"virtual"``) the planner placed, in order of appearance."""
        return self._data.markers()

    def flagged(self, name: str) -> np.ndarray:
        """A boolean array: the steps whose flags include the one called ``name``."""
        bits = [bit for bit, n in self.flag_names.items() if n == name]
        if not bits:
            known = ", ".join(sorted(self.flag_names.values())) or "none"
            raise KeyError(f"{self.planner} sets no flag called {name!r} (known: {known})")
        return (self.trace["flags"] & bits[0]) != 0

    def replay(self, path: PathLike, *others: "Episode", title: Optional[str] = None) -> Path:
        """Writes an interactive replay of this episode (and of ``others``, episodes of the same
        scenario, in lock-step) to ``path``: one self-contained HTML file, as ``compare replay``
        writes it. Returns the path."""
        return replay(path, self, *others, title=title)

    def to_mcap(self, path: PathLike, *others: "Episode") -> Path:
        """Writes this episode (and ``others``, episodes of the same scenario) to ``path`` as an
        MCAP file for Foxglove, as ``compare run --mcap`` writes it: Foxglove's schemas in JSON
        encoding (the scene, the pose, the lidar and what the planner perceived), the commands,
        the flags and the metrics, log times from the simulated clock. Returns the path."""
        _core.mcap(os.fspath(path), [self._data, *(e._data for e in others)])
        return Path(path)

    def to_pandas(self):
        """The trace as a pandas DataFrame, one row per step."""
        pd = _pandas("Episode.to_pandas()")
        return pd.DataFrame({name: self.trace[name] for name in self.COLUMNS})

    def __len__(self) -> int:
        return len(self.trace["t"])

    def __repr__(self) -> str:
        t = "-" if self.completion_time is None else f"{self.completion_time:g} s"
        return f"Episode({self.scenario!r}, {self.planner!r}, {self.outcome}, {len(self)} steps, time {t})"


def run(
    scenario: Union[Scenario, PathLike],
    planner: str = "wilschut",
    *,
    profile: Optional[str] = None,
    guided: bool = False,
    safe: bool = False,
    settings: Optional[Mapping[str, Any]] = None,
    max_steps: Optional[int] = None,
    stop_on_collision: bool = True,
    settle: Optional[float] = None,
    **kwargs: Any,
) -> Episode:
    """Runs one episode as ``compare run`` does and returns it.

    ``planner`` is a label (``"wilschut"``, ``"wilschut/as-printed"``, ``"dwa+guided+safe"``);
    ``profile``, ``guided`` and ``safe`` amend it. Settings come from the scenario first, then
    ``settings`` (keys dotted paths or nested: ``{"escape.gain": 1.5}``), then keyword
    arguments (``escape={"gain": 1.5}``); an unknown one raises :class:`SettingsError` naming
    it. The GIL is released while the episode runs.
    """
    data = _core.run(
        _scenario_of(scenario),
        planner,
        profile=profile,
        guided=guided,
        safe=safe,
        settings=_dict(settings),
        max_steps=max_steps,
        stop_on_collision=stop_on_collision,
        settle=settle,
        **kwargs,
    )
    return Episode(data)


def replay(path: PathLike, *episodes: Episode, title: Optional[str] = None) -> Path:
    """Writes an interactive replay of ``episodes`` (of one scenario, played in lock-step) to
    ``path``: one self-contained HTML file that opens from disk in any current browser."""
    _core.replay(os.fspath(path), [e._data for e in episodes], title=title)
    return Path(path)


def _pandas(what: str):
    try:
        import pandas as pd  # type: ignore[import-untyped,unused-ignore]
    except ImportError as e:  # pragma: no cover - exercised only without pandas
        raise ImportError(f"{what} returns pandas DataFrames: pip install pandas") from e
    return pd


def _read_csv(path: Path, missing: Sequence[str] = ()):
    """A results table; an empty cell is a missing value, and so is each of ``missing``."""
    pd = _pandas("reading results")
    # Every number must read back as the very double that was written: pandas 3 parses so by
    # default (and deprecates the option); before it, only "round_trip" does.
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    return pd.read_csv(path, na_values=["", *missing], keep_default_na=False, **exact)


class _Bar:
    """The progress callback: a tqdm bar when tqdm is installed (``progress=True``), the
    caller's own ``callback(done, total)``, or nothing."""

    def __init__(self, progress: Progress, label: str) -> None:
        self.bar: Any = None
        self.callback: Optional[Callable[[int, int], Any]] = None
        if callable(progress):
            self.callback = progress
        elif progress:
            try:
                from tqdm.auto import tqdm  # type: ignore[import-untyped,unused-ignore]
            except ImportError:
                tqdm = None
            if tqdm is not None:
                self.bar = tqdm(desc=label, unit="episode")
                self.callback = self._update

    def _update(self, done: int, total: int) -> None:
        if self.bar.total != total:
            self.bar.total = total
        self.bar.n = done
        self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


class SweepResult(NamedTuple):
    """A finished sweep: its episode rows (``episodes.csv``) and its summary
    (``summary.csv``) as DataFrames, and the folder that holds them (``None`` when the sweep
    ran in a temporary folder, since removed)."""

    episodes: Any
    summary: Any
    out: Optional[Path]
    cells: int
    resumed_from: int


def sweep(
    spec_or_path: Union[PathLike, Mapping[str, Any]],
    *,
    out: Optional[PathLike] = None,
    threads: Optional[int] = None,
    resume: bool = False,
    shard: Optional[str] = None,
    batch: int = 2048,
    base: Optional[PathLike] = None,
    max_cells: int = 20_000_000,
    max_obstacles: Optional[int] = None,
    max_steps_limit: Optional[int] = None,
    progress: Progress = True,
) -> SweepResult:
    """Runs a sweep as ``compare sweep`` does, on ``threads`` cores (default: every one), and
    returns its episodes and summary as DataFrames.

    ``spec_or_path`` is a sweep file or the sweep itself as a dict (its scenario paths then
    relative to ``base``, default the current folder). With ``out`` the sweep writes there
    (and ``resume=True`` continues an interrupted one); without, it runs in a temporary
    folder. ``progress``: a tqdm bar when tqdm is installed (``True``), ``False`` for none, or
    a callable ``callback(done, total)``. Ctrl-C stops the sweep after the jobs under way; every
    batch it finished stays in ``out``.
    """
    _pandas("sweep()")
    tmp = None
    if out is None:
        tmp = tempfile.mkdtemp(prefix="potential-fields-sweep-")
        folder = Path(tmp)
    else:
        folder = Path(out)
    bar = _Bar(progress, "sweep")
    try:
        if isinstance(spec_or_path, Mapping):
            text = json.dumps(spec_or_path)
            args: dict = {"text": text, "base": os.fspath(base) if base is not None else None}
        else:
            args = {"path": os.fspath(spec_or_path)}
        cells, resumed_from = _core.sweep(
            os.fspath(folder),
            threads=threads,
            resume=resume,
            batch=batch,
            shard=shard,
            max_cells=max_cells,
            max_obstacles=max_obstacles,
            max_steps_limit=max_steps_limit,
            progress=bar.callback,
            **args,
        )
        episodes = _read_csv(folder / "episodes.csv")
        summary = _read_csv(folder / "summary.csv")
    finally:
        bar.close()
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    return SweepResult(episodes, summary, None if tmp else folder, cells, resumed_from)


class BenchmarkResult(NamedTuple):
    """A finished benchmark run: one row per world and entrant (``worlds.csv``) and one per
    entrant (``overall.csv``), each with a ``condition`` column; the conditions side by side
    (``conditions.csv``, ``None`` when one ran); the overall table as Markdown; and the folder
    (``None`` when it ran in a temporary one)."""

    episodes: Any
    summary: Any
    conditions: Any
    markdown: str
    out: Optional[Path]


def _benchmark(
    name: str,
    worlds: Path,
    paths: Optional[Path],
    root: Path,
    entrants: Optional[PathLike],
    planners: Sequence[str],
    settings: Optional[Mapping[str, Any]],
    conditions: Sequence[str],
    robot: Optional[str],
    sensing: Optional[str],
    v_max: Optional[float],
    control_period: Optional[float],
    trials: Optional[int],
    clock: Optional[str],
    body: Optional[str],
    out: Optional[PathLike],
    threads: Optional[int],
    progress: Progress,
) -> BenchmarkResult:
    pd = _pandas(f"{name}()")
    entrants_file = Path(entrants) if entrants is not None else root / "bench-scenarios/studies" / f"{name}_entrants.json"
    tmp = tempfile.mkdtemp(prefix=f"potential-fields-{name}-") if out is None else None
    folder = Path(tmp) if tmp is not None else Path(out)  # type: ignore[arg-type]
    bar = _Bar(progress, name)
    try:
        overall, _, folders = _core.benchmark(
            name,
            worlds=os.fspath(worlds),
            paths=None if paths is None else os.fspath(paths),
            entrants=os.fspath(entrants_file),
            out=os.fspath(folder),
            planners=list(planners),
            settings=_dict(settings),
            conditions=list(conditions),
            robot=robot,
            sensing=sensing,
            v_max=v_max,
            control_period=control_period,
            trials=trials,
            clock=clock,
            body=body,
            threads=threads,
            progress=bar.callback,
        )
        frames: dict = {"episodes": [], "summary": []}
        for condition, here in folders:
            for key, file in (("episodes", "worlds.csv"), ("summary", "overall.csv")):
                df = _read_csv(Path(here) / file)
                df.insert(0, "condition", condition)
                frames[key].append(df)
        side = folder / "conditions.csv"
        # "-": the entrant did not run under that condition.
        side_by_side = _read_csv(side, missing=["-"]) if len(folders) > 1 and side.exists() else None
        episodes = pd.concat(frames["episodes"], ignore_index=True)
        summary = pd.concat(frames["summary"], ignore_index=True)
    finally:
        bar.close()
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    return BenchmarkResult(episodes, summary, side_by_side, overall, None if tmp else folder)


def _root(root: Optional[PathLike]) -> Path:
    return Path(root) if root is not None else Path.cwd()


def _vendored(root: Path, relative: str) -> Path:
    return Path(_core.benchmark_file(str(root), relative))


def barn(
    *,
    root: Optional[PathLike] = None,
    worlds: Optional[PathLike] = None,
    paths: Optional[PathLike] = None,
    entrants: Optional[PathLike] = None,
    planners: Sequence[str] = (),
    settings: Optional[Mapping[str, Any]] = None,
    conditions: Sequence[str] = (),
    robot: Optional[str] = None,
    sensing: Optional[str] = None,
    v_max: Optional[float] = None,
    control_period: Optional[float] = None,
    trials: Optional[int] = None,
    clock: Optional[str] = None,
    body: Optional[str] = None,
    out: Optional[PathLike] = None,
    threads: Optional[int] = None,
    progress: Progress = True,
) -> BenchmarkResult:
    """Runs the BARN benchmark as ``compare barn`` does: every entrant of the entrants file
    (or those ``planners`` names) on the 250 worlds, under every condition of the file (or
    those ``conditions`` names; or one of your own from ``robot``, ``sensing``, ``v_max`` and
    ``control_period``, the seconds between planner steps: a whole number of 1/32 s steps, the
    command held in between). ``trials`` runs every chosen entrant that many times per world
    (default the entrants file's); ``clock`` is ``"challenge"`` (the default: timed from the
    first 0.1 m of motion, arrival checked every 0.1 s, as the challenge's ``run.py``) or
    ``"episode"``; ``body`` is ``"footprint"`` (the default: the Jackal's chassis and wheels)
    or ``"disc"``.

    Files default to those of the checkout at ``root`` (default: the current folder):
    ``reference/benchmarks/barn/{barn_circles,barn_optimal_paths}.csv`` and
    ``bench-scenarios/studies/barn_entrants.json``.
    """
    r = _root(root)
    return _benchmark(
        "barn",
        Path(worlds) if worlds is not None else _vendored(r, "barn/barn_circles.csv"),
        Path(paths) if paths is not None else _vendored(r, "barn/barn_optimal_paths.csv"),
        r, entrants, planners, settings, conditions, robot, sensing, v_max, control_period, trials, clock, body,
        out, threads, progress,
    )


def dynabarn(
    *,
    root: Optional[PathLike] = None,
    keyframes: Optional[PathLike] = None,
    entrants: Optional[PathLike] = None,
    planners: Sequence[str] = (),
    settings: Optional[Mapping[str, Any]] = None,
    conditions: Sequence[str] = (),
    robot: Optional[str] = None,
    sensing: Optional[str] = None,
    v_max: Optional[float] = None,
    control_period: Optional[float] = None,
    trials: Optional[int] = None,
    clock: Optional[str] = None,
    body: Optional[str] = None,
    out: Optional[PathLike] = None,
    threads: Optional[int] = None,
    progress: Progress = True,
) -> BenchmarkResult:
    """Runs the DynaBARN benchmark as ``compare dynabarn`` does (see :func:`barn`); its worlds
    default to ``reference/benchmarks/dynabarn/dynabarn_keyframes.csv`` under ``root``."""
    r = _root(root)
    return _benchmark(
        "dynabarn",
        Path(keyframes) if keyframes is not None else _vendored(r, "dynabarn/dynabarn_keyframes.csv"),
        None,
        r, entrants, planners, settings, conditions, robot, sensing, v_max, control_period, trials, clock, body,
        out, threads, progress,
    )
