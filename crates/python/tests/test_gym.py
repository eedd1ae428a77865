"""The Gymnasium environments: Gymnasium's own checker passes them, driving BARN-v0 with the
actions `dwa` commands is `compare barn --planner dwa` on the same worlds, vectors repeat from a
seed whatever the thread count, and bad keywords say which."""

import csv
import subprocess
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import potential_fields as pf
import potential_fields.gym as pg
from conftest import ROOT

BARN = ROOT / "reference/benchmarks/barn"
#: Validation and tuning worlds, each of which DWA reaches or fails within a second or two.
WORLDS = [1, 2, 4, 5]


@pytest.fixture(autouse=True)
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)


@pytest.mark.parametrize("env_id", sorted(pg.IDS))
def test_gymnasiums_checker_passes_every_environment(env_id):
    with warnings.catch_warnings():
        # Unbounded offsets and a force in newtons are what they are; the checker only advises.
        warnings.filterwarnings("ignore", message=".*(infinity|symmetric and normalized).*")
        check_env(gym.make(env_id).unwrapped)
        check_env(gym.make(env_id, robot="jackal", sensing="lidar").unwrapped)


def test_the_registered_ids_make_the_benchmarks_worlds():
    barn = gym.make("potential_fields/BARN-v0")
    ids = barn.unwrapped.world_ids
    # The entrants file's split: every third world in order validates; the rest tune.
    assert len(ids) == 166 and 1 not in ids and 2 in ids
    validation = gym.make("potential_fields/BARN-v0", worlds="validation").unwrapped.world_ids
    assert len(validation) == 84 and set(validation).isdisjoint(ids)
    assert len(gym.make("potential_fields/DynaBARN-v0", worlds="all").unwrapped.world_ids) == 40
    obs, info = barn.reset(seed=3)
    assert info["world"] in ids and info["trial"] == 0 and info["distance"] == 10.0
    assert barn.observation_space.contains(obs)
    # The robot's frame: it faces the goal at the start, 10 m ahead; the world's: 10 m north.
    np.testing.assert_allclose(obs["goal"], [10.0, 0.0], atol=1e-6)
    world_axes, _ = gym.make("potential_fields/BARN-v0", frame="world").reset(seed=3)
    np.testing.assert_array_equal(world_axes["goal"], [0.0, 10.0])
    assert barn.action_space.shape == (2,) and barn.action_space.dtype == np.float64


def run_compare(compare, tmp_path, condition):
    """`compare barn --planner dwa` on WORLDS under `condition`: {world: (outcome, time)}."""
    subset = tmp_path / "circles.csv"
    with open(BARN / "barn_circles.csv", newline="") as f, open(subset, "w", newline="") as g:
        rows = csv.reader(f)
        out = csv.writer(g)
        out.writerow(next(rows))
        out.writerows(r for r in rows if int(r[0]) in WORLDS)
    out = tmp_path / condition
    subprocess.run(
        [str(compare), "barn", "--planner", "dwa", "--condition", condition, "--worlds", str(subset),
         "--out", str(out), "--quiet"],
        check=True, cwd=ROOT,
    )
    folder = out if condition == "ideal" else out / condition
    with open(folder / "worlds.csv", newline="") as f:
        # `--planner dwa` also chooses `dwa+adapter` (the planner's other variant).
        rows = [r for r in csv.DictReader(f) if r["variant"] == "plain"]
    assert sorted(int(r["world"]) for r in rows) == WORLDS
    return {int(r["world"]): (r["outcome"], float(r["time_s"]) if r["time_s"] else None) for r in rows}


def drive_with_dwa(env, world):
    """The episode of `world` with DWA's commands as actions: (status, time)."""
    planner = pf.Planner("dwa")
    _, info = env.reset(options={"world": world, "trial": 0})
    planner.reset(env.unwrapped.planner_observation())
    twist = env.unwrapped.action_space.low[0] == 0.0
    while True:
        c = planner.command(env.unwrapped.planner_observation())
        action = np.array(c.twist if twist else c.tau)
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return info["status"], info["time"]


@pytest.mark.parametrize("condition", ["ideal", "challenge"])
def test_driving_barn_with_dwas_actions_is_compare_barn_planner_dwa(compare, tmp_path, condition):
    expected = run_compare(compare, tmp_path, condition)
    # The world's axes: DWA's force as it is (in the robot's frame the turn there and back may
    # round it a bit away from the benchmark's).
    env = gym.make("potential_fields/BARN-v0", worlds="all", condition=condition, frame="world")
    got = {w: drive_with_dwa(env, w) for w in WORLDS}
    assert got == expected
    assert sum(1 for s, _ in got.values() if s == "reached") >= 2, got


def rollout(vec, seed, steps):
    obs, _ = vec.reset(seed=seed)
    out = [obs["goal"].copy()]
    rewards = []
    for k in range(steps):
        # A policy of the observation: towards the goal, turning with the nearest obstacle.
        a = np.stack([obs["goal"][:, 0] * 0.4, obs["goal"][:, 1] * 0.4 - obs["obstacles"][:, 0, 1]], axis=1)
        obs, r, term, trunc, info = vec.step(a.astype(np.float64))
        out.append(np.concatenate([obs["goal"], obs["obstacles"].reshape(vec.num_envs, -1)], axis=1))
        rewards.append(r.copy())
    return out, rewards


def test_a_vector_repeats_from_a_seed_whatever_the_thread_count():
    one = rollout(pg.PotentialFieldsVecEnv("random_fields", 8, threads=1), 5, 300)
    two = rollout(pg.PotentialFieldsVecEnv("random_fields", 8, threads=2), 5, 300)
    for a, b in zip(one[0] + one[1], two[0] + two[1]):
        np.testing.assert_array_equal(a, b)
    other = rollout(pg.PotentialFieldsVecEnv("random_fields", 8, threads=2), 6, 10)
    assert not np.array_equal(one[0][1], other[0][1]), "another seed, other fields"


def test_a_vector_is_its_single_environments_and_resets_on_the_next_step():
    vec = gym.make_vec("potential_fields/RandomFields-v0", num_envs=3, threads=1)
    assert isinstance(vec, pg.PotentialFieldsVecEnv)
    single = [pg.PotentialFieldsEnv("random_fields") for _ in range(3)]
    obs, info = vec.reset(seed=40)
    firsts = [e.reset(seed=40 + i) for i, e in enumerate(single)]
    for i, (o, inf) in enumerate(firsts):
        np.testing.assert_array_equal(obs["goal"][i], o["goal"])
        assert info["world"][i] == inf["world"]
    done = np.zeros(3, dtype=bool)
    ended = 0
    for _ in range(1500):
        action = np.tile([5.0, 5.0], (3, 1))
        obs, r, term, trunc, info = vec.step(action)
        for i, e in enumerate(single):
            if done[i]:
                # Gymnasium's NEXT_STEP autoreset: this step began a new episode, paid nothing.
                assert r[i] == 0.0 and info["elapsed"][i] == 0.0 and info["status"][i] == 0
                o, _ = e.reset()
            else:
                o, ri, *_ = e.step(action[i])
                assert r[i] == ri
            np.testing.assert_array_equal(obs["obstacles"][i], o["obstacles"])
        ended += int(np.sum(term | trunc))
        done = term | trunc
    assert ended >= 3


def test_the_reward_is_its_weights():
    weights = {"progress": 0.0, "time": 0.0, "arrival": 1.0, "collision": -1.0}
    env = pg.PotentialFieldsEnv("random_fields", reward=weights)
    env.reset(seed=1, options={"world": 2})
    total = 0.0
    while True:
        obs, r, terminated, truncated, info = env.step(np.array([4.0, 4.0]))
        total += r
        if terminated or truncated:
            break
    assert total == {"reached": 1.0, "collided": -1.0, "timed_out": 0.0}[info["status"]]


def test_a_varied_reset_draws_a_trial_that_a_named_reset_repeats():
    env = pg.PotentialFieldsEnv("barn", vary=True)
    obs, info = env.reset(seed=8)
    assert info["trial"] > 0
    start = env.state()[0]
    again, same = env.reset(options={"world": info["world"], "trial": info["trial"]})
    assert (same["world"], same["trial"]) == (info["world"], info["trial"]) and env.state()[0] == start
    np.testing.assert_array_equal(obs["obstacles"], again["obstacles"])


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"condition": "nowhere"}, "condition: no condition is called \"nowhere\""),
        ({"worlds": [6]}, "worlds: there is no world 6"),
        ({"worlds": "most"}, "worlds: \"most\" is not a part"),
        ({"robot": "tank"}, "robot: no robot is called \"tank\""),
        ({"reward": {"speed": 1.0}}, "reward: unknown field `speed`"),
        ({"action": "twist"}, "action: a twist needs the jackal robot"),
        ({"control_period": 0.05}, "control_period: must be a whole number of 1/32 s steps"),
        ({"nearest": 0}, "nearest: must lie in 1..=4096"),
        ({"frame": "map"}, "frame: no frame is called \"map\""),
        ({"speed": 1.0}, "speed: not a keyword of the environments"),
        ({"vary": "often"}, "vary: must be True or False"),
    ],
)
def test_bad_keywords_say_which(kwargs, message):
    with pytest.raises(pf.InputError, match=message.replace("(", r"\(").replace(".", r"\.")):
        pg.PotentialFieldsEnv("barn", **kwargs)


def test_bad_calls_say_which():
    with pytest.raises(pf.InputError, match="benchmark: no environment is called"):
        pg.PotentialFieldsEnv("carn")
    with pytest.raises(pf.InputError, match="fields.obstacles"):
        pg.PotentialFieldsEnv("random_fields", fields={"obstacles": [9, 3]})
    env = pg.PotentialFieldsEnv("barn")
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(2))
    with pytest.raises(pf.InputError, match="world: 1 is not one of this environment's 166 worlds"):
        env.reset(options={"world": 1})
    with pytest.raises(pf.InputError, match="options: unknown keys"):
        env.reset(options={"start": 1})
    vec = pg.PotentialFieldsVecEnv("barn", 2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="actions"):
        vec._vec.step(np.zeros((3, 2)))
