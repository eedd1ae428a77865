"""A planner stepped by a loop of the caller's own gives the commands it gives inside the
simulator: replaying a recorded episode's states through `Planner.command` reproduces the
force the simulator applied at every step, bit for bit."""

import numpy as np
import pytest

import potential_fields as pf
from conftest import ROOT


def clamp_norm(x: float, y: float, limit: float):
    """The simulator's force limit, operation for operation (`world::math::clamp_norm`)."""
    bound = limit * (1.0 + 1e-12)
    if x * x + y * y > bound * bound:
        n = np.sqrt(x * x + y * y)
        return x * (limit / n), y * (limit / n)
    return x, y


def obstacle_rows(spec: dict, centres: np.ndarray) -> np.ndarray:
    """x, y, radius, vx, vy of every obstacle at one step (constant velocities)."""
    rows = np.empty((len(centres), 5))
    for i, (o, c) in enumerate(zip(spec["obstacles"], centres)):
        v = o.get("motion", {}).get("velocity", [0.0, 0.0])
        rows[i] = (c[0], c[1], o["radius"], v[0], v[1])
    return rows


CASES = [
    ("ch8_2_2_three_obstacles.json", "wilschut/corrected"),
    ("mfile_locmin_two.json", "wilschut/as-printed"),
    ("mfile_move2_right_to_left.json", "wilschut/corrected"),
    ("s7_7_moving_target.json", "wilschut/as-printed"),
    ("mfile_move4_bottom_to_top.json", "mouton"),
    ("ch8_1_one_obstacle.json", "khatib"),
    ("mfile_move1_diag_headon.json", "orca+safe"),
]


@pytest.mark.parametrize("scenario,planner", CASES)
def test_replaying_an_episode_through_command_gives_its_forces(scenario, planner):
    sc = pf.Scenario.load(ROOT / "bench-scenarios" / scenario)
    spec = sc.to_dict()
    ep = pf.run(sc, planner)
    tau0 = spec["robot"].get("tau0") or spec["robot"]["mass"] * spec["robot"]["a_max"]
    p = pf.Planner(planner, scenario=sc)
    obs = pf.Observation(sc)
    target_velocity = spec["target"].get("velocity", [0.0, 0.0])
    checked = 0
    for k in range(len(ep) - 1):
        obs.update(
            step=k,
            position=(ep.x[k], ep.y[k]),
            velocity=(ep.vx[k], ep.vy[k]),
            target=ep.target_path[k],
            target_velocity=target_velocity,
            obstacles=obstacle_rows(spec, ep.obstacles[k]),
        )
        if k == 0:
            p.reset(obs)
        c = p.command(obs)
        assert clamp_norm(c.tau_x, c.tau_y, tau0) == (ep.tau_x[k + 1], ep.tau_y[k + 1]), f"step {k}"
        assert c.flags == ep.flags[k + 1], f"step {k}"
        checked += 1
    assert checked == len(ep) - 1 > 10


def test_observations_read_numpy_arrays_lists_and_defaults():
    sc = pf.Scenario.load(ROOT / "bench-scenarios/ch8_2_1_two_obstacles.json")
    obs = pf.Observation(sc)
    assert obs.step == 0 and obs.position == (0.0, 0.0) and obs.target == (4.0, 4.0)
    assert len(obs.obstacles) == 2
    obs.update(step=3, obstacles=np.array([[1.0, 1.0, 0.5]]))
    assert obs.obstacles == [(1.0, 1.0, 0.5, 0.0, 0.0)]
    assert obs.time == 3 * sc.dt
    obs.update(obstacles=[[2.0, 1.0, 0.25, 0.5, -0.5], [3.0, 3.0, 0.25, 0.0, 0.0]])
    assert obs.obstacles[0] == (2.0, 1.0, 0.25, 0.5, -0.5)
    # A strided view is read where it lies.
    wide = np.arange(20.0).reshape(2, 10)
    obs.update(obstacles=wide[:, ::2])
    assert obs.obstacles[1] == (10.0, 12.0, 14.0, 16.0, 18.0)
    with pytest.raises(ValueError, match=r"shape \(n, 3\) or \(n, 5\)"):
        obs.update(obstacles=np.zeros((2, 4)))
    plain = pf.Observation(position=(1, 1), velocity=(0.5, 0), target=(3, 3), dt=0.05)
    assert plain.dt == 0.05 and plain.velocity == (0.5, 0.0)
    cmd = pf.Planner("straight-line").command(plain)
    assert cmd.tau == pytest.approx((5 / np.sqrt(2), 5 / np.sqrt(2)))
    assert cmd.twist is None and cmd.flag_names == []


def test_every_registered_planner_runs_from_python_by_name():
    sc = pf.Scenario.load(ROOT / "bench-scenarios/ch8_2_1_two_obstacles.json")
    seen = []
    for planner, profiles in pf.planners().items():
        for label in [f"{planner}/{p}" for p in profiles] or [planner]:
            for suffix in ("", "+guided", "+safe"):
                ep = pf.run(sc, label + suffix)
                assert ep.planner.startswith(planner)
                assert len(ep) > 1
                p = pf.Planner(label + suffix, scenario=sc)
                obs = pf.Observation(sc)
                p.reset(obs)
                c = p.command(obs)
                assert np.isfinite(c.tau_x) and np.isfinite(c.tau_y)
                seen.append(ep.planner)
    assert len(set(seen)) == len(seen) == 27
    # The typed configuration: the keyword reaches the planner, and the config shows it.
    assert pf.planner_config("dwa", samples=7)["samples"] == 7
    assert pf.Planner("wilschut", escape={"gain": 0.25}).config.count('"gain": 0.25') == 1
