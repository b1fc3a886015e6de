"""docs/RELIABILITY.md names the test behind each promise as ``tests/<file>.py::<name>``: every
such reference must be a file of the repository that defines a test function of that name (at
module level or in a class), so the page cannot drift silently from the tests."""

from __future__ import annotations

import ast
import re
from functools import cache
from pathlib import Path

import pytest

__all__: list[str] = []

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "RELIABILITY.md"

REFERENCE = re.compile(r"(tests/[\w/.-]+\.py)::(\w+)")
"""``tests/planning/test_validator.py::test_battery_exactly_minimum_after_inspection``."""


def references(text: str) -> list[tuple[str, str]]:
    """The (file, test name) pairs the text refers to, in order of first mention."""
    return list(dict.fromkeys(REFERENCE.findall(text)))


@cache
def defined_functions(path: Path) -> frozenset[str]:
    """Names of the functions (sync or async) defined anywhere in a Python file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    return frozenset(node.name for node in ast.walk(tree)
                     if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef))


REFS = references(DOC.read_text(encoding="utf-8"))


def test_the_page_names_tests() -> None:
    assert len(REFS) >= 100, f"only {len(REFS)} test references found in {DOC}"


def test_the_reference_pattern() -> None:
    text = "see `tests/a/test_b.py::test_c`, `tests/x.py::test_y` and tests/a/test_b.py::test_c"
    assert references(text) == [("tests/a/test_b.py", "test_c"), ("tests/x.py", "test_y")]


@pytest.mark.parametrize(("file", "name"), REFS, ids=[f"{f}::{n}" for f, n in REFS])
def test_each_referenced_test_exists(file: str, name: str) -> None:
    path = ROOT / file
    assert path.is_file(), f"{DOC.name} refers to {file}, which does not exist"
    assert name.startswith("test"), f"{file}::{name} is not a test name"
    assert name in defined_functions(path), f"{DOC.name} refers to {file}::{name}: no such test"


def test_the_page_is_linked_from_the_readme_and_the_architecture() -> None:
    for doc in ("README.md", "docs/ARCHITECTURE.md"):
        assert "RELIABILITY.md" in (ROOT / doc).read_text(encoding="utf-8"), doc
