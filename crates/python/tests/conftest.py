"""Shared fixtures: the checkout's root (the tests run the bundled scenarios and the `compare`
binary of the same checkout), and the binary itself, built when it is not there."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def compare() -> Path:
    """The `compare` binary of this checkout (release), built if missing."""
    exe = Path(os.environ.get("COMPARE_BIN", ROOT / "target/release/compare"))
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "compare"], cwd=ROOT, check=True)
    return exe


@pytest.fixture()
def in_root(monkeypatch):
    """Run the test from the checkout's root, as the README's commands are."""
    monkeypatch.chdir(ROOT)
    return ROOT
