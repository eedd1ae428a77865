"""An episode run from Python is the episode `compare run` runs: the trace bit for bit, and
the metrics of its table."""

import subprocess

import numpy as np
import pytest

import potential_fields as pf
from conftest import ROOT

SCENARIOS = sorted(p.name for p in (ROOT / "bench-scenarios").glob("*.json"))
PLANNERS = ["wilschut/corrected", "wilschut/as-printed", "mouton", "dwa", "orca+safe", "khatib+guided"]


def cli_trace(compare, scenario, planner, tmp_path, extra=()):
    out = tmp_path / "trace.csv"
    args = [compare, "run", ROOT / "bench-scenarios" / scenario, "--planner", planner, "--trace", out, *extra]
    subprocess.run([str(a) for a in args], check=True, capture_output=True)
    lines = out.read_text().splitlines()
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]
    return {name: [r[i] for r in rows] for i, name in enumerate(header)}


def assert_same_bits(py: np.ndarray, cli: list, name: str):
    if name in ("step", "flags"):
        assert py.tolist() == [int(v) for v in cli], name
        return
    values = np.array([float(v) if v != "" else np.nan for v in cli])
    assert py.dtype == np.float64
    assert np.array_equal(np.isnan(py), np.isnan(values)), name
    finite = ~np.isnan(values)
    # Bit for bit, signed zeros included: Rust prints the shortest digits that read back as
    # the same double, and Python reads them back exactly.
    assert np.array_equal(py[finite].view(np.uint64), values[finite].view(np.uint64)), name


def test_the_bundled_scenarios_are_all_here():
    assert len(SCENARIOS) >= 25


@pytest.mark.parametrize("scenario", SCENARIOS)
@pytest.mark.parametrize("planner", PLANNERS)
def test_trace_equals_the_cli_bit_for_bit(compare, tmp_path, scenario, planner):
    cli = cli_trace(compare, scenario, planner, tmp_path)
    ep = pf.run(pf.Scenario.load(ROOT / "bench-scenarios" / scenario), planner)
    assert list(cli) == list(pf.Episode.COLUMNS)
    assert len(ep) == len(cli["t"])
    for name in pf.Episode.COLUMNS:
        assert_same_bits(ep.trace[name], cli[name], name)


def test_settings_and_step_limit_reach_the_episode_as_on_the_command_line(compare, tmp_path):
    scenario = "mfile_locmin_two.json"
    cli = cli_trace(
        compare, scenario, "wilschut", tmp_path,
        ["--set", "escape.gain=0.5", "--set", "wilschut.alpha_v=0", "--max-steps", "300", "--settle", "1"],
    )
    ep = pf.run(
        ROOT / "bench-scenarios" / scenario, "wilschut",
        settings={"wilschut.alpha_v": 0}, escape={"gain": 0.5}, max_steps=300, settle=1.0,
    )
    for name in pf.Episode.COLUMNS:
        assert_same_bits(ep.trace[name], cli[name], name)
    # And the settings changed something: the default run differs.
    default = pf.run(ROOT / "bench-scenarios" / scenario, "wilschut", max_steps=300, settle=1.0)
    assert not np.array_equal(default.x[: len(ep)], ep.x[: len(default)])


def test_metrics_equal_the_cli_table(compare):
    path = ROOT / "bench-scenarios/ch8_2_2_three_obstacles.json"
    out = subprocess.run(
        [str(compare), "run", str(path), "--planner", "mouton"], check=True, capture_output=True, text=True
    ).stdout
    table = {}
    for line in out.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 2 and cells[0] not in ("metric", "---"):
            table[cells[0]] = cells[1]
    ep = pf.run(path, "mouton")
    assert table["outcome"] == ep.outcome
    assert table["steps"] == str(ep.metrics["steps"])
    assert float(table["completion time s"]) == pytest.approx(ep.completion_time, abs=5e-4)
    assert float(table["path length m"]) == pytest.approx(ep.metrics["path_length"], abs=5e-4)
    assert float(table["LDLJ"]) == pytest.approx(ep.metrics["ldlj"], abs=5e-3)


def test_episode_arrays_and_frames(in_root):
    sc = pf.Scenario.load("bench-scenarios/mfile_move1_diag_headon.json")
    ep = pf.run(sc, "mouton")
    n = len(ep)
    assert ep.obstacles.shape == (n, sc.obstacle_count, 2)
    assert ep.target_path.shape == (n, 2)
    assert ep.t[0] == 0.0 and ep.step[-1] == n - 1
    assert np.allclose(ep.speed, np.hypot(ep.vx, ep.vy))
    with pytest.raises(ValueError):
        ep.x[0] = 1.0  # the trace is read-only
    df = ep.to_pandas()
    assert list(df.columns) == list(pf.Episode.COLUMNS) and len(df) == n
    assert ep.reached == (ep.outcome == "reached")
    with pytest.raises(KeyError, match="no flag called"):
        ep.flagged("warp")
    # Mouton's virtual obstacles stand in for the moving one: flagged and drawn.
    assert ep.flag_names == {4: "ghost", 8: "virtual-obstacle", 16: "equilibrium"}
    assert ep.flagged("virtual-obstacle").any()
    kinds = {kind for kind, *_ in ep.markers}
    assert "virtual" in kinds and kinds <= {"ghost", "virtual"}
    safe = pf.run(sc, "orca", safe=True)
    assert safe.planner == "orca+safe"
    assert safe.flagged("safety-active").sum() > 0
    assert safe.metrics["infeasible_safety_steps"] == int(safe.flagged("safety-infeasible").sum())


def test_a_replay_from_python_is_compares_byte_for_byte(compare, tmp_path, in_root):
    path = ROOT / "bench-scenarios/mfile_move1_diag_headon.json"
    labels = ["mouton", "wilschut/corrected", "dwa+safe"]
    cli = tmp_path / "cli.html"
    args = [str(compare), "replay", str(path), "--out", str(cli)]
    for p in labels:
        args += ["--planner", p]
    subprocess.run(args, check=True, capture_output=True)
    sc = pf.Scenario.load(path)
    episodes = [pf.run(sc, p) for p in labels]
    out = episodes[0].replay(tmp_path / "py.html", *episodes[1:])
    assert out.read_bytes() == cli.read_bytes()
    other = pf.run("bench-scenarios/ch8_1_one_obstacle.json", "mouton")
    with pytest.raises(pf.InputError, match="different scenarios"):
        pf.replay(tmp_path / "mixed.html", episodes[0], other)
    assert not (tmp_path / "mixed.html").exists()


def test_a_differential_drive_under_a_lidar_shows_its_heading_and_what_it_perceived():
    s = pf.scenario(
        "jackal-lidar",
        obstacles=[(2.0, 2.2, 0.4)],
        start=(0.0, 0.0),
        target=(4.0, 4.0),
        robot={"drive": {"differential": {}}, "v_max": 0.5},
        sensing={"lidar": {}},
        max_steps=600,
    )
    ep = pf.run(s, "dwa")
    assert ep.heading.shape == (len(ep),)
    assert not ep.heading.flags.writeable
    # A unicycle moves along its heading: the velocity has no part across it.
    moving = ep.speed > 1e-6
    assert moving.sum() > 100
    across = ep.vx * np.sin(ep.heading) - ep.vy * np.cos(ep.heading)
    assert np.max(np.abs(across[moving])) < 1e-9
    assert np.ptp(ep.heading) > 0.3, "it never turned"
    # What the planner saw: circles near the one true obstacle, never the obstacle itself.
    assert len(ep.perceived) == len(ep)
    assert all(p.ndim == 2 and p.shape[1] == 3 for p in ep.perceived)
    seen = [p for p in ep.perceived if len(p)]
    assert len(seen) > len(ep) // 2
    truth = np.array([2.0, 2.2])
    nearest = [np.min(np.hypot(p[:, 0] - truth[0], p[:, 1] - truth[1])) for p in seen]
    # A fit from a few beams' sliver of the circle can be off; most are within centimetres.
    assert np.median(nearest) < 0.02
    assert max(nearest) < 0.5
    assert not any(np.array_equal(p, [[2.0, 2.2, 0.4]]) for p in seen)
    # Under exact sensing there is nothing apart from the obstacles.
    exact = pf.run(pf.scenario("exact", obstacles=[(2.0, 2.2, 0.4)], max_steps=50), "dwa")
    assert exact.perceived == []
    assert exact.heading.shape == (len(exact),)
