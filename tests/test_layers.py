"""Import layering of src/aquachat, the whole package (tests/vehicle/test_layering.py checks the
plant alone), read with ``ast``: every import statement, at module level, inside functions and
under ``TYPE_CHECKING``.

The layers, lowest first (docs/ARCHITECTURE.md, "Layers"); a module may import its own layer
and the layers below, never one above:

    _lazy < _input < vehicle < world < guidance < planning < llm < mission < approaches < viz
          < bench < api < web < cli

``_lazy`` is the one helper below everything: the packages' lazy re-exports (PEP 562);
``_input`` beside it: bounded, strict reading of user files and safe printing of their text.

``vehicle`` and ``world`` import no other aquachat package (the plant keeps its own trajectory
protocol; the world schema its own copy of the thruster matrix), ``vehicle`` is written first
as tests/vehicle/test_layering.py also keeps it free of ``world``. ``llm`` (model clients and
the paper's prompt) needs planning's plan grammar and intent; ``mission`` needs no model;
``approaches`` (exact and language-model planners) may use mission's replanner protocol;
``viz`` draws run records of ``mission``; ``bench`` runs experiments over all of them; ``api`` is
the Python API, ``web`` the console over it, ``cli`` the command line over both (the only
user of typer and rich).

``from aquachat import __version__`` is allowed everywhere (a constant of the root package);
any other name imported from the root package is the API (``aquachat.plan`` ...).
"""

from __future__ import annotations

import ast
from pathlib import Path

import aquachat

SRC = Path(aquachat.__file__).parent

LAYERS: tuple[str, ...] = (
    "_lazy", "_input", "vehicle", "world", "guidance", "planning", "llm", "mission", "approaches",
    "viz", "bench", "api", "web", "cli",
)
RANK = {name: k for k, name in enumerate(LAYERS)}
UI_LIBRARIES = ("typer", "rich")
"""Third-party packages only the command line may import."""

ALLOWED: dict[tuple[str, str], str] = {}
"""Known violations being fixed elsewhere: (file relative to src/aquachat, imported module) ->
who fixes it. Empty: every layer rule holds."""


def _unit(path: Path) -> str:
    """The layer a source file belongs to (``api``/``cli``/... for top-level modules)."""
    rel = path.relative_to(SRC)
    top = rel.parts[0]
    return top[:-3] if top.endswith(".py") else top


def _imports(path: Path, package: str) -> list[tuple[str, int]]:
    """Absolute module names imported by a file of ``package``, with line numbers (relative
    imports resolved)."""
    found: list[tuple[str, int]] = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.extend((a.name, node.lineno) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parent, *([base] if base else [])])
            if base == "aquachat":  # from aquachat import x: the submodule or a root name
                for alias in node.names:
                    if alias.name != "__version__":
                        sub = alias.name if alias.name in RANK else "api"
                        found.append((f"aquachat.{sub}", node.lineno))
            else:
                found.append((base, node.lineno))
    return found


def _package_of(path: Path) -> str:
    return ".".join(("aquachat", *path.relative_to(SRC).parent.parts))


def _file_violations(path: Path, unit: str, package: str, rel: str) -> list[str]:
    """Layer problems of one file of layer ``unit``."""
    bad: list[str] = []
    for module, line in _imports(path, package):
        parts = module.split(".")
        if parts[0] in UI_LIBRARIES and unit != "cli":
            problem = f"imports {module} (only aquachat.cli may)"
        elif parts[0] == "aquachat" and len(parts) > 1 and parts[1] in RANK:
            if RANK[parts[1]] <= RANK[unit]:
                continue
            problem = f"imports {module}: layer {parts[1]!r} is above {unit!r}"
        else:
            continue
        if (rel, module) not in ALLOWED:
            bad.append(f"{rel}:{line}: {problem}")
    return bad


def _sources() -> list[Path]:
    files = sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)
    assert len(files) > 50  # the scan really sees the package
    return files


def _violations() -> list[str]:
    bad: list[str] = []
    for path in _sources():
        unit = _unit(path)
        if unit in ("__init__", "__main__"):
            continue  # the root package (lazy re-exports) and the `python -m` entry point
        assert unit in RANK, f"{path}: package {unit!r} has no place in LAYERS"
        bad += _file_violations(path, unit, _package_of(path), str(path.relative_to(SRC)))
    return bad


def test_no_module_imports_a_higher_layer_or_the_cli():
    assert _violations() == []


def test_every_package_has_a_layer():
    packages = {p.name for p in SRC.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    modules = {p.stem for p in SRC.glob("*.py")} - {"__init__", "__main__"}
    assert packages | modules <= set(LAYERS)


def test_the_scan_catches_a_violation(tmp_path):
    """The checker itself: a typer import and an upward import in a domain file are caught."""
    probe = tmp_path / "probe.py"
    probe.write_text("import typer\n\ndef f():\n    from ..viz import mission\n\n"
                     "from aquachat import plan, __version__\n")
    found = _file_violations(probe, "mission", "aquachat.mission", "mission/probe.py")
    assert sorted(found) == [
        "mission/probe.py:1: imports typer (only aquachat.cli may)",
        "mission/probe.py:4: imports aquachat.viz: layer 'viz' is above 'mission'",
        "mission/probe.py:6: imports aquachat.api: layer 'api' is above 'mission'",
    ]


def test_allowances_are_still_needed():
    """An allowance whose import is gone must be deleted (no silent, stale exceptions)."""
    present = {(str(p.relative_to(SRC)), m) for p in _sources()
               for m, _ in _imports(p, _package_of(p))}
    assert set(ALLOWED) <= present
