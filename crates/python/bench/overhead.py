"""What calling the Rust core from Python costs (`cargo xtask bench` runs this and writes
`results/performance.md`, section "Python").

1. A planner step from Python (`Planner.command(observation)`, with and without updating the
   observation from numpy arrays) against the same step called from Rust in a loop
   (`Planner._repeat`), at 10 and 300 obstacles: the difference is the price of the boundary.
2. A sweep through `potential_fields.sweep` against `compare sweep` on the same file.

Prints one JSON object. Times are the best of several repeats (wall clock).
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import potential_fields as pf

ROOT = Path(__file__).resolve().parents[3]
STEPS = 20_000


def field_of(n: int):
    """`n` static obstacles on a jittered grid of the report's field, clear of the start and
    the target."""
    rng = np.random.default_rng(7)
    rows = []
    while len(rows) < n:
        x, y = rng.uniform(0.5, 4.5, 2)
        if np.hypot(x, y) > 0.8 and np.hypot(x - 4, y - 4) > 0.8:
            rows.append((x, y, 0.05, 0.0, 0.0))
    return np.array(rows)


def best(f, repeat=7):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def step_costs(label: str, n: int) -> dict:
    rows = field_of(n)
    sc = pf.scenario("bench", obstacles=[tuple(r[:3]) for r in rows])
    planner = pf.Planner(label)
    obs = pf.Observation(sc)
    planner.reset(obs)
    position, velocity = np.array([1.0, 0.5]), np.array([0.4, 0.3])
    obs.update(step=1, position=position, velocity=velocity)

    def rust():
        planner._repeat(obs, STEPS)

    def command_only():
        command = planner.command
        for _ in range(STEPS):
            command(obs)

    def update_state_and_command():
        command, update = planner.command, obs.update
        for k in range(STEPS):
            update(step=k, position=position, velocity=velocity)
            command(obs)

    def update_all_and_command():
        command, update = planner.command, obs.update
        for k in range(STEPS):
            update(step=k, position=position, velocity=velocity, obstacles=rows)
            command(obs)

    ns = lambda f: best(f) / STEPS * 1e9
    r = ns(rust)
    return {
        "planner": label,
        "obstacles": n,
        "rust_ns": r,
        "command_ns": ns(command_only),
        "update_state_ns": ns(update_state_and_command),
        "update_all_ns": ns(update_all_and_command),
    }


def sweep_costs(spec: Path) -> dict:
    compare = ROOT / "target/release/compare"
    tmp = Path(tempfile.mkdtemp(prefix="pf-bench-"))
    try:
        def cli():
            shutil.rmtree(tmp / "cli", ignore_errors=True)
            subprocess.run([str(compare), "sweep", str(spec), "--out", str(tmp / "cli"), "--quiet"], check=True)

        def python():
            shutil.rmtree(tmp / "py", ignore_errors=True)
            pf.sweep(spec, out=tmp / "py", progress=False)

        cli_s, py_s = best(cli, 3), best(python, 3)
        episodes = sum(1 for _ in open(tmp / "cli/episodes.csv")) - 1
        same = (tmp / "cli/episodes.csv").read_bytes() == (tmp / "py/episodes.csv").read_bytes()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {"spec": str(spec.relative_to(ROOT)), "episodes": episodes, "cli_s": cli_s, "python_s": py_s,
            "identical": same, "threads": os.cpu_count()}


def main():
    steps = [step_costs(label, n) for label in ("wilschut/corrected", "straight-line") for n in (10, 300)]
    sweep = sweep_costs(ROOT / "bench-scenarios/sweeps/random_fields.json")
    json.dump({"python": sys.version.split()[0], "numpy": np.__version__, "steps": steps, "sweep": sweep},
              sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
