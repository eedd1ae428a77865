"""Scenarios built in code and written back; and nothing leaks over 10^5 episodes."""

import gc
import os

import numpy as np
import pytest

import potential_fields as pf
from conftest import ROOT


def test_a_scenario_built_in_code_round_trips_through_json(tmp_path):
    sc = pf.scenario(
        "crossing",
        obstacles=[(2.0, 2.0, 0.4), (1.0, 3.0, 0.3, 0.5, -0.25)],
        target=(4.5, 4.0),
        target_velocity=(0.0, -0.1),
        robot={"v_max": 2.0, "a_max": 3.0},
        dt=0.05,
        max_steps=400,
        description="two obstacles, one moving",
    )
    d = sc.to_dict()
    assert d["robot"]["v_max"] == 2.0 and d["dt"] == 0.05 and sc.step_limit == 400
    assert d["obstacles"][1]["motion"] == {"type": "constant_velocity", "velocity": [0.5, -0.25]}
    path = tmp_path / "crossing.json"
    sc.save(path)
    back = pf.Scenario.load(path)
    assert back == sc and back.to_json() == sc.to_json() == path.read_text()
    assert pf.Scenario.from_dict(d) == sc
    assert pf.Scenario.from_json(sc.to_json(pretty=False)) == sc
    a, b = pf.run(sc, "wilschut"), pf.run(back, "wilschut")
    assert np.array_equal(a.x, b.x) and a.outcome == b.outcome


def test_the_appendix_style_reads_and_writes_back_in_the_projects_format(tmp_path):
    golden = sorted((ROOT / "reference/golden/scenarios").glob("*.json"))
    assert golden
    sc = pf.Scenario.load(golden[0])
    sc.save(tmp_path / "converted.json")
    again = pf.Scenario.load(tmp_path / "converted.json")
    assert again == sc
    assert "Robot" not in again.to_dict()


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="reads the resident size from /proc")
def test_no_leak_over_a_hundred_thousand_episodes():
    sc = pf.Scenario.load(ROOT / "bench-scenarios/ch8_2_1_two_obstacles.json")
    obstacles = np.array([[1.0, 1.0, 0.5, 0.0, 0.0]])

    def rounds(n):
        for i in range(n):
            ep = pf.run(sc, "wilschut" if i % 2 else "mouton", max_steps=5)
            assert len(ep) == 6
            p = pf.Planner("dwa")
            obs = pf.Observation(sc)
            p.reset(obs)
            obs.update(step=1, obstacles=obstacles)
            p.command(obs)
        gc.collect()

    rounds(10_000)  # allocator pools and caches settle
    before = rss_bytes()
    rounds(100_000)
    grown = rss_bytes() - before
    # A trace of 6 steps alone is ~700 bytes: a leaked episode in every round would be 70 MB.
    assert grown < 8 * 2**20, f"resident size grew by {grown / 2**20:.1f} MiB"
