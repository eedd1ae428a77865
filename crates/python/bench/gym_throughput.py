"""How fast the Gymnasium environments step, measured from Python (`cargo xtask bench` runs this
and writes `results/performance.md`, section "Gymnasium").

`gymnasium.make_vec("potential_fields/BARN-v0", num_envs=N)` on every core, stepped with a
policy's worth of numpy work per step (an action from the observation), over 3 s after a
warm-up: environment steps per second, the whole process (Python's loop, the arrays, resets
included). A step is one control period: 1/32 s under the exact condition, 1/16 s (two
simulator steps and one scan) under the challenge's. The single environment
(`gymnasium.make`) for comparison.

Prints one JSON object.
"""

import json
import os
import sys
import time

import gymnasium as gym
import numpy as np

import potential_fields.gym  # noqa: F401  (registers the environments)

SECONDS = 3.0


def policy(obs, twist):
    """Towards the goal, at a speed the robot has: cheap numpy, as a network's forward pass is not."""
    g = obs["goal"]
    if twist:
        return np.stack([np.full(len(g), 0.5), np.clip(np.arctan2(g[:, 1], g[:, 0]), -2.0, 2.0)], axis=1)
    return g * (2.0 / np.maximum(np.hypot(g[:, 0], g[:, 1]), 1e-9))[:, None]


def vector(condition, num_envs):
    vec = gym.make_vec("potential_fields/BARN-v0", num_envs=num_envs, condition=condition, worlds="all")
    twist = vec.single_action_space.low[0] == 0.0
    obs, _ = vec.reset(seed=0)
    for _ in range(20):
        obs, *_ = vec.step(policy(obs, twist))
    steps, ended = 0, 0
    t = time.perf_counter()
    while time.perf_counter() - t < SECONDS:
        obs, _, term, trunc, _ = vec.step(policy(obs, twist))
        steps += num_envs
        ended += int(np.sum(term | trunc))
    return {"condition": condition, "num_envs": num_envs, "steps_per_s": steps / (time.perf_counter() - t),
            "episodes_ended": ended}


def single(condition):
    env = gym.make("potential_fields/BARN-v0", condition=condition, worlds="all")
    twist = env.action_space.low[0] == 0.0
    obs, _ = env.reset(seed=0)
    steps = 0
    t = time.perf_counter()
    while time.perf_counter() - t < SECONDS:
        batch = {k: v[None] for k, v in obs.items()}
        obs, _, term, trunc, _ = env.step(policy(batch, twist)[0])
        steps += 1
        if term or trunc:
            obs, _ = env.reset()
    return {"condition": condition, "num_envs": 1, "steps_per_s": steps / (time.perf_counter() - t)}


def main():
    rows = [vector(c, n) for c in ("ideal", "challenge") for n in (64, 256)]
    rows += [single(c) for c in ("ideal", "challenge")]
    json.dump({"python": sys.version.split()[0], "gymnasium": gym.__version__, "threads": os.cpu_count(),
               "rows": rows}, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
