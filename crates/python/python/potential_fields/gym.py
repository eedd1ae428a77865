"""Gymnasium environments: BARN, DynaBARN and random fields, stepped in Rust.

Importing this module registers

- ``potential_fields/BARN-v0``: BARN's static clutter (the challenge's start, goal, 1 m success
  radius and 100 s limit, on its clock);
- ``potential_fields/DynaBARN-v0``: DynaBARN's moving obstacles;
- ``potential_fields/RandomFields-v0``: the sweeps' seeded random fields on the report's set-up
  (5 m x 5 m, the episode's clock);

each also as a vectorised environment (``gymnasium.make_vec``), which steps every copy in
Rust on every core in one call. The episode is the benchmark's own: driving ``BARN-v0`` with the
commands a planner gives reproduces its ``compare barn`` run (``tests/test_gym.py`` checks it
for ``dwa``).

Keywords (all optional):

- ``worlds``: ``"tuning"`` (default: the entrants file's tuning worlds, so that what trains a
  policy is not what judges it), ``"validation"``, ``"all"``, or a list of world numbers;
- ``condition``: a condition of the entrants file by name (``"challenge"``: the Jackal, its
  lidar, the planner at 16 Hz), or one of your own from ``robot`` (``"holonomic"``,
  ``"jackal"``), ``sensing`` (``"exact"``, ``"lidar"``, ...), ``v_max`` and
  ``control_period`` (s: a whole number of the world's steps; the action is held that long);
- ``clock`` (``"challenge"``, ``"episode"``), ``body`` (``"footprint"``, ``"disc"``);
- ``vary``: each reset draws a trial of the drawn world (start, heading, lidar noise, obstacle
  phase, start delay varied as the benchmark's trials are); off, trial 0 (the world as it is);
- ``reward``: the weights of :data:`REWARD` to change (``{"time": -0.5}``);
- ``action``: ``"force"`` (the holonomic robot's; the Jackal's through the world's adapter) or
  ``"twist"`` (the Jackal's default); ``frame``: ``"robot"`` (default) or ``"world"``, the axes
  of the observation's vectors and of a force;
- ``nearest``: obstacles in an exact observation (default 16); ``fields``: the random family's
  fields (``{"obstacles": [5, 20]}``); ``root``: the checkout whose files are the defaults
  (default: the current folder); ``worlds_file``, ``paths_file``, ``entrants``: other files.

The observation is a dict: ``goal`` (the goal's offset, m), ``velocity`` (m/s, and the yaw rate,
rad/s), ``heading`` (its cosine and sine), and ``obstacles`` (exact sensing: the ``nearest``
obstacles by surface distance, nearest first, rows ``x, y, radius, vx, vy``; a row of radius 0
is no obstacle) or ``scan`` (a lidar condition: the ranges, m, first beam first; no return
reads the longest range). Vectors are in the robot's frame (x ahead, y to its left; the
holonomic robot faces where it faced the goal at the start, or under a lidar where it moves),
or with ``frame="world"`` in the world's axes.

The action is a force ``(tau_x, tau_y)``, N, in the observation's axes, limited as the world limits a planner's
(``|tau| <= tau0``), or a twist ``(v, omega)``, m/s and rad/s, within the drive's limits and
rates. The reward of a step is ``progress * (metres nearer the goal) + time * (seconds) +
arrival (on arrival) + collision (on contact)``; ``info`` carries each term (``progress``,
``duration``, ``status``) to compute another. ``terminated`` on arrival or contact,
``truncated`` when the step limit (100 s) runs out; ``info["time"]`` is the benchmark's time
on arrival. ``reset(seed=...)`` seeds the environment's own generator (unseeded: seed 0);
``options={"world": n, "trial": k}`` runs a given world and trial.
"""

from __future__ import annotations

import os
from typing import Any, Optional, Union

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core

__all__ = ["REWARD", "PotentialFieldsEnv", "PotentialFieldsVecEnv", "IDS"]

#: The reward's default weights: per metre of progress, per second, on arrival, on contact.
REWARD = {"progress": 1.0, "time": -0.1, "arrival": 10.0, "collision": -10.0}

#: The registered ids and their benchmark.
IDS = {
    "potential_fields/BARN-v0": "barn",
    "potential_fields/DynaBARN-v0": "dynabarn",
    "potential_fields/RandomFields-v0": "random_fields",
}


def _keywords(root: Optional[Union[str, "os.PathLike[str]"]], kwargs: dict) -> dict:
    out = dict(kwargs)
    out["root"] = os.fspath(root) if root is not None else os.getcwd()
    for key in ("worlds_file", "paths_file", "entrants"):
        if out.get(key) is not None:
            out[key] = os.fspath(out[key])
    if isinstance(out.get("worlds"), (list, tuple, np.ndarray)):
        out["worlds"] = [int(w) for w in out["worlds"]]
    return out


def _spaces(describe: tuple) -> tuple[spaces.Dict, spaces.Box, list[tuple[str, tuple[int, ...], int, int]]]:
    """The observation's dict space, the action's box, and where each part lies in a row."""
    parts, low, high, range_max = describe
    layout = []
    boxes: dict[str, spaces.Space[Any]] = {}
    at = 0
    for name, shape in parts:
        size = int(np.prod(shape))
        layout.append((name, tuple(shape), at, at + size))
        at += size
        if name == "scan":
            boxes[name] = spaces.Box(0.0, np.float32(range_max), shape=tuple(shape), dtype=np.float32)
        elif name == "heading":
            boxes[name] = spaces.Box(-1.0, 1.0, shape=tuple(shape), dtype=np.float32)
        else:
            boxes[name] = spaces.Box(-np.inf, np.inf, shape=tuple(shape), dtype=np.float32)
    action = spaces.Box(np.array(low, dtype=np.float64), np.array(high, dtype=np.float64), dtype=np.float64)
    return spaces.Dict(boxes), action, layout


def _split(rows: np.ndarray, layout: list) -> dict:
    """A row (or a block of rows) as the observation's dict, views into it."""
    lead = rows.shape[:-1]
    return {name: rows[..., a:b].reshape(lead + shape) for name, shape, a, b in layout}


class PotentialFieldsEnv(gymnasium.Env):
    """One environment; ``benchmark`` is ``"barn"``, ``"dynabarn"`` or ``"random_fields"``
    (see the module's documentation for the keywords)."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, benchmark: str = "barn", *, root: Optional[Union[str, "os.PathLike[str]"]] = None, **kwargs: Any):
        self._env = _core.Env(benchmark, **_keywords(root, kwargs))
        self.observation_space, self.action_space, self._layout = _spaces(self._env.describe())
        self.benchmark = benchmark

    @property
    def world_ids(self) -> Optional[list[int]]:
        """The numbers of the worlds it draws from (``None`` for random fields)."""
        return self._env.world_ids

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> tuple[dict, dict]:
        super().reset(seed=seed)
        options = options or {}
        unknown = set(options) - {"world", "trial"}
        if unknown:
            raise _core.InputError(f"options: unknown keys {sorted(unknown)} (world, trial)")
        row, info = self._env.reset(seed, options.get("world"), options.get("trial"))
        return _split(row, self._layout), info

    def step(self, action: Any) -> tuple[dict, float, bool, bool, dict]:
        row, reward, terminated, truncated, info = self._env.step(np.ascontiguousarray(action, dtype=np.float64).reshape(-1))
        return _split(row, self._layout), reward, terminated, truncated, info

    def planner_observation(self) -> Optional[_core.Observation]:
        """What a planner would be given now (the condition's perception): drive the
        environment with a planner's commands, ``Planner.command(env.planner_observation())``."""
        return self._env.observation()

    def state(self) -> Optional[tuple[tuple[float, float], float, int]]:
        """The robot's true position and heading, and the simulator's steps so far."""
        return self._env.state()


class PotentialFieldsVecEnv(VectorEnv):
    """``num_envs`` environments stepped in Rust on every core (``threads`` to pin the count);
    an environment whose episode ended is reset on its next step (``AutoresetMode.NEXT_STEP``).
    ``info`` holds one array per key (``status``: 0 running, 1 reached, 2 collided, 3 timed
    out; ``time``: NaN until arrival)."""

    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        benchmark: str = "barn",
        num_envs: int = 8,
        *,
        root: Optional[Union[str, "os.PathLike[str]"]] = None,
        threads: Optional[int] = None,
        **kwargs: Any,
    ):
        self._vec = _core.VecEnv(benchmark, num_envs=num_envs, threads=threads, **_keywords(root, kwargs))
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space, self._layout = _spaces(self._vec.describe())
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.benchmark = benchmark

    def reset(self, *, seed: Optional[Union[int, list]] = None, options: Optional[dict] = None) -> tuple[dict, dict]:
        if isinstance(seed, (list, tuple)):
            raise _core.InputError("seed: one number (environment i takes seed + i)")
        if options:
            raise _core.InputError("options: a vector of environments draws its worlds (use the single environment)")
        super().reset(seed=seed)
        rows, info = self._vec.reset(seed)
        return _split(rows, self._layout), info

    def step(self, actions: Any) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray, dict]:
        a = np.ascontiguousarray(actions, dtype=np.float64).reshape(self.num_envs, 2)
        rows, rewards, terminated, truncated, info = self._vec.step(a)
        return _split(rows, self._layout), rewards, terminated, truncated, info


def _register() -> None:
    for env_id, benchmark in IDS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            env_id,
            entry_point="potential_fields.gym:PotentialFieldsEnv",
            vector_entry_point="potential_fields.gym:PotentialFieldsVecEnv",
            kwargs={"benchmark": benchmark},
            # The environment ends its own episodes at the challenge's 100 s.
            max_episode_steps=None,
            disable_env_checker=False,
        )


_register()
