"""The package as a user meets it: its stubs match the module, and the README's Python
example runs as printed."""

import importlib.util
import re
import subprocess
import sys

import pytest

from conftest import ROOT


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is not installed")
def test_the_stubs_match_the_module():
    out = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "--ignore-disjoint-bases", "potential_fields"],
        capture_output=True, text=True, cwd="/",
    )
    assert out.returncode == 0, out.stdout + out.stderr


def readme_python_blocks():
    """The README's Python example, and the book's Python page's."""
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## From Python\n", 1)[1].split("\n## ", 1)[0]
    book = (ROOT / "docs/python.md").read_text()
    return [("README.md", b) for b in re.findall(r"```python\n(.*?)```", section, re.S)] + [
        ("docs/python.md", b) for b in re.findall(r"```python\n(.*?)```", book, re.S)
    ]


def test_the_readme_examples_run(in_root):
    blocks = readme_python_blocks()
    assert len(blocks) >= 3
    for name, code in blocks:
        exec(compile(code, name, "exec"), {"__name__": "readme"})
