"""Repository contracts: lint, typing marker, README/CI agreement, no eval on inputs."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_clean():
    proc = subprocess.run(
        [sys.executable, "-m", "ruff", "check", "src", "tests", "benchmarks"],
        cwd=ROOT, capture_output=True, text=True,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_py_typed_marker_ships():
    assert (ROOT / "src" / "aquachat" / "py.typed").exists()


def test_ci_runs_exactly_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    m = re.search(r"<!-- test-command -->\s*```(?:bash|sh)?\n(.+?)\n```", readme, re.S)
    assert m, "README must hold the test command after a <!-- test-command --> marker"
    cmd = m.group(1).strip()
    assert cmd in ci.splitlines(), f"{cmd!r} not a line of .ci/run"


def test_no_eval_exec_or_pickle_in_the_package():
    banned = re.compile(r"\b(eval|exec|literal_eval|pickle|marshal)\s*\(|import pickle")
    hits = []
    for p in (ROOT / "src").rglob("*.py"):
        for i, line in enumerate(p.read_text().splitlines(), 1):
            code = line.split("#", 1)[0]
            if banned.search(code):
                hits.append(f"{p.relative_to(ROOT)}:{i}: {line.strip()}")
    assert not hits, "\n".join(hits)


def test_every_module_declares_all():
    missing = [
        str(p.relative_to(ROOT))
        for p in (ROOT / "src" / "aquachat").rglob("*.py")
        if "__all__" not in p.read_text() and p.stat().st_size > 200
    ]
    assert not missing, missing
