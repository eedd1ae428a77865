"""Sweeps and benchmarks from Python: the files and DataFrames equal those of `compare`, on
any thread count; progress is reported; the GIL is released while Rust works."""

import csv
import json
import subprocess
import sys
import threading
import time

import numpy as np
import pandas as pd
import pytest

import potential_fields as pf
from conftest import ROOT

SWEEP = ROOT / "bench-scenarios/sweeps/dt.json"


def values_of(path):
    """Every cell of a CSV file as Python reads numbers: int, float (exactly), or text."""
    def read(v):
        for kind in (int, float):
            try:
                return kind(v)
            except ValueError:
                pass
        return v if v != "" else None
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[read(v) for v in r] for r in rows[1:]]


def assert_frame_is_file(df: pd.DataFrame, path):
    header, rows = values_of(path)
    assert list(df.columns) == header
    assert len(df) == len(rows)
    for i, row in enumerate(rows):
        for name, expected, got in zip(header, row, df.iloc[i].tolist()):
            if expected is None:
                assert pd.isna(got), (i, name)
            else:
                assert got == expected, (i, name, got, expected)
                if isinstance(expected, float):
                    # Bit for bit: the DataFrame holds the very doubles of the file.
                    assert np.float64(got).view(np.uint64) == np.float64(expected).view(np.uint64), (i, name)


def test_sweep_writes_the_bytes_of_compare_sweep_and_returns_them_as_frames(compare, tmp_path):
    cli = tmp_path / "cli"
    subprocess.run([str(compare), "sweep", str(SWEEP), "--out", str(cli), "--quiet"], check=True)
    calls = []
    result = pf.sweep(SWEEP, out=tmp_path / "py", threads=2, progress=lambda done, total: calls.append((done, total)))
    for name in ("episodes.csv", "summary.csv", "summary.md"):
        assert (tmp_path / "py" / name).read_bytes() == (cli / name).read_bytes(), name
    assert result.cells == 60 and result.resumed_from == 0 and result.out == tmp_path / "py"
    assert_frame_is_file(result.episodes, cli / "episodes.csv")
    assert_frame_is_file(result.summary, cli / "summary.csv")
    assert calls and calls[-1] == (60, 60)
    assert all(a[0] <= b[0] for a, b in zip(calls, calls[1:]))


def test_a_sweep_as_a_dict_on_one_thread_gives_the_same_rows(tmp_path):
    spec = json.loads(SWEEP.read_text())
    for s in spec["scenarios"]:
        s["file"] = str((SWEEP.parent / s["file"]).resolve())
    one = pf.sweep(spec, threads=1, progress=False)
    two = pf.sweep(SWEEP, threads=2, progress=False)
    assert one.out is None
    pd.testing.assert_frame_equal(one.episodes, two.episodes, check_exact=True)
    pd.testing.assert_frame_equal(one.summary, two.summary, check_exact=True)


def test_resume_continues_a_finished_sweep_without_rerunning(tmp_path):
    first = pf.sweep(SWEEP, out=tmp_path / "s", progress=False)
    again = pf.sweep(SWEEP, out=tmp_path / "s", resume=True, progress=False)
    assert again.resumed_from == again.cells == 60
    pd.testing.assert_frame_equal(first.episodes, again.episodes, check_exact=True)


def test_barn_and_dynabarn_equal_compare(compare, tmp_path):
    for name, run in (("barn", pf.barn), ("dynabarn", pf.dynabarn)):
        cli = tmp_path / f"{name}-cli"
        subprocess.run(
            [str(compare), name, "--planner", "straight-line", "--planner", "khatib", "--condition", "ideal",
             "--out", str(cli), "--quiet"],
            check=True, cwd=ROOT,
        )
        result = run(root=ROOT, planners=["straight-line", "khatib"], conditions=["ideal"], out=tmp_path / name,
                     progress=False)
        for file in ("worlds.csv", "overall.csv", "overall.md"):
            assert (tmp_path / name / file).read_bytes() == (cli / file).read_bytes(), (name, file)
        episodes = result.episodes.drop(columns="condition")
        assert_frame_is_file(episodes, cli / "worlds.csv")
        assert set(result.episodes["condition"]) == {"ideal"}
        assert result.conditions is None
        assert_frame_is_file(result.summary.drop(columns="condition"), cli / "overall.csv")
        assert result.markdown == (cli / "overall.md").read_text()


def test_a_condition_of_ones_own_with_a_slower_controller_equals_compare(compare, tmp_path):
    flags = ["--robot", "jackal", "--sensing", "lidar", "--control-period", "0.0625"]
    cli = tmp_path / "cli"
    subprocess.run([str(compare), "dynabarn", "--planner", "khatib", *flags, "--out", str(cli), "--quiet"],
                   check=True, cwd=ROOT)
    result = pf.dynabarn(root=ROOT, planners=["khatib"], robot="jackal", sensing="lidar", control_period=0.0625,
                         out=tmp_path / "py", progress=False)
    assert (tmp_path / "py" / "worlds.csv").read_bytes() == (cli / "worlds.csv").read_bytes()
    assert "planner at 16.000 Hz" in result.markdown
    every_step = pf.dynabarn(root=ROOT, planners=["khatib"], robot="jackal", sensing="lidar", progress=False)
    assert not every_step.episodes.equals(result.episodes), "the controller's period changes the runs"


def test_benchmark_under_two_conditions_labels_its_rows(tmp_path):
    result = pf.dynabarn(root=ROOT, planners=["khatib"], conditions=["ideal", "challenge"], progress=False)
    assert list(result.summary["condition"]) == ["ideal", "challenge"]
    assert len(result.episodes) == 2 * 40
    assert result.conditions is not None and "entrant" in result.conditions.columns
    assert result.out is None


def test_trials_run_on_the_validation_worlds_and_the_clock_and_body_are_keywords(tmp_path):
    result = pf.dynabarn(root=ROOT, planners=["khatib"], conditions=["ideal"], trials=2, clock="episode",
                         out=tmp_path / "py", progress=False)
    # A third of the 40 worlds validate (14, every third in order of number) and run both
    # trials; the 26 tuning worlds run trial 0.
    episodes = result.episodes
    assert len(episodes) == 26 + 2 * 14
    assert set(episodes["trial"]) == {0, 1}
    assert set(episodes[episodes["trial"] == 1]["split"]) == {"validation"}
    summary = result.summary.iloc[0]
    assert summary["worlds"] == 40 and summary["validation_worlds"] == 14 and summary["validation_runs"] == 28
    low, high = (float(x) for x in summary["validation_success_95_ci"].split("–"))
    assert low <= summary["validation_success"] <= high
    with pytest.raises(pf.InputError, match="clock: no clock is called"):
        pf.dynabarn(root=ROOT, planners=["khatib"], clock="wall", progress=False)


def test_the_gil_is_released_while_episodes_run():
    """While one thread runs episodes in Rust, another runs Python: its loop gets through at
    least a fifth of what it does alone in the same time. Were the GIL held, it would stall but
    for the interpreter's switch interval (5 ms) between episodes of some 200 ms."""
    far = [(20.0 + 0.01 * i, 20.0, 0.001) for i in range(300)]
    sc = pf.scenario("long", field=(0, 0, 30, 30), obstacles=far, max_steps=60_000)
    stop, running = threading.Event(), threading.Event()
    episodes = []

    def work():
        running.set()
        while not stop.is_set():
            episodes.append(pf.run(sc, "wilschut", settle=1500.0))

    def spin(seconds):
        n, end = 0, time.perf_counter() + seconds
        while time.perf_counter() < end:
            n += 1
        return n

    alone = spin(0.4)
    worker = threading.Thread(target=work)
    worker.start()
    running.wait()
    beside = spin(0.4)
    stop.set()
    worker.join()
    assert episodes and len(episodes[0]) > 40_000, "the episodes were too short to tell"
    assert beside > 0.2 * alone, (beside, alone)


def test_two_threads_run_episodes_at_once_with_the_same_results():
    sc = pf.Scenario.load(ROOT / "bench-scenarios/mfile_tricky.json")
    reference = pf.run(sc, "wilschut")
    results = [None, None]

    def work(i):
        results[i] = [pf.run(sc, "wilschut") for _ in range(20)]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for batch in results:
        for ep in batch:
            assert np.array_equal(ep.x, reference.x) and np.array_equal(ep.y, reference.y)


def test_ctrl_c_stops_a_sweep_which_resumes_to_the_bytes_of_one_run(tmp_path):
    import _thread

    spec = {
        "name": "interrupted",
        "scenarios": [{"random": {"count": 600, "seed": 5, "obstacles": [3, 12], "radius": [0.2, 0.6],
                                  "moving_fraction": 0.25, "speed": [0.5, 2.0], "clearance": 0.3}}],
        "planners": ["wilschut/corrected", "dwa", "orca"],
    }
    whole = pf.sweep(spec, out=tmp_path / "whole", batch=100, progress=False)
    seen = []

    def interrupt_when_started(done, total):
        seen.append(done)
        if done >= 200 and len(seen) < 1000:
            _thread.interrupt_main()  # as Ctrl-C would

    with pytest.raises(KeyboardInterrupt):
        pf.sweep(spec, out=tmp_path / "cut", batch=100, threads=1, progress=interrupt_when_started)
    manifest = json.loads((tmp_path / "cut/manifest.json").read_text())
    assert not manifest["complete"] and 0 < manifest["done"] < 1800
    assert not (tmp_path / "cut/episodes.csv").exists()
    resumed = pf.sweep(spec, out=tmp_path / "cut", batch=100, resume=True, progress=False)
    assert resumed.resumed_from == manifest["done"]
    assert (tmp_path / "cut/episodes.csv").read_bytes() == (tmp_path / "whole/episodes.csv").read_bytes()
    pd.testing.assert_frame_equal(resumed.episodes, whole.episodes, check_exact=True)
