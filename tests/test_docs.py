"""The Python code blocks of docs/API.md run, in order, in one fresh namespace inside an empty
working folder (our own documentation: the page's example must keep working)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

API_PAGE = Path(__file__).resolve().parents[1] / "docs" / "API.md"
_BLOCK = re.compile(r"^```python\n(.*?)^```", re.DOTALL | re.MULTILINE)


def python_blocks(page: Path) -> list[str]:
    """The ```python blocks of a Markdown page, in order."""
    return _BLOCK.findall(page.read_text(encoding="utf-8"))


def test_api_page_has_a_worked_example():
    blocks = python_blocks(API_PAGE)
    assert len(blocks) >= 5
    assert any("aquachat.simulate(" in b and ".save(" in b for b in blocks)


def test_api_page_examples_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {"__name__": "api_docs"}
    for k, block in enumerate(python_blocks(API_PAGE)):
        code = compile(block, f"{API_PAGE.name}[python block {k}]", "exec")
        exec(code, namespace)  # the repository's own documentation, not user input
    assert (tmp_path / "runs" / "demo" / "report.html").is_file()
    assert (tmp_path / "runs" / "demo-again" / "summary.json").is_file()
