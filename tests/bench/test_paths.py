"""The fair path-planning comparison (aquachat.bench.paths, benchmarks/bench_rrt.py): the compiled
checkers handed to OMPL agree with our geometry, the reference bounds hold, the harness runs."""

from __future__ import annotations

import importlib.util
import itertools
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.bench.paths import (
    Query,
    _ompl_setup,
    compile_checkers,
    make_queries,
    paper_world,
    point_free_compiled,
    reference_length,
    run_ours,
    segment_free_compiled,
)
from aquachat.guidance.geometry import (
    DEFAULT_MARGIN,
    GEOM_TOL,
    cylinder_arrays,
    inflate_all,
    point_is_free,
    segment_is_free,
)
from aquachat.guidance.rrt import RRTStarParams

ROOT = Path(__file__).resolve().parents[2]
CAGES, BOUNDS = paper_world()
INFL = cylinder_arrays(inflate_all(CAGES, DEFAULT_MARGIN))
TUPLES = [tuple(map(float, row)) for row in INFL]

# points spread over the farm, and points within a few mm of an inflated cage's surface
_coord = st.floats(-35.0, 40.0, allow_nan=False)
_depth = st.floats(-8.0, 0.5, allow_nan=False)


@st.composite
def _near_surface(draw: st.DrawFn) -> tuple[float, float, float]:
    k = draw(st.integers(0, len(TUPLES) - 1))
    cx, cy, r, zt, zb = TUPLES[k]
    a = draw(st.floats(0.0, 2.0 * math.pi))
    dr = draw(st.sampled_from([-1e-3, -2e-6, -1e-6, 0.0, 1e-6, 2e-6, 1e-3]))
    z = draw(st.one_of(st.floats(zb - 0.01, zt + 0.01), st.sampled_from([zb, zt, zb + 1e-6])))
    return (cx + (r + dr) * math.cos(a), cy + (r + dr) * math.sin(a), z)


_point = st.one_of(st.tuples(_coord, _coord, _depth), _near_surface())


def setup_module() -> None:
    compile_checkers()


@settings(max_examples=400, deadline=None)
@given(p=_point)
def test_compiled_point_check_agrees_with_ours(p: tuple[float, float, float]) -> None:
    assert point_free_compiled(p[0], p[1], p[2], INFL, GEOM_TOL) == point_is_free(p, TUPLES)


@settings(max_examples=400, deadline=None)
@given(a=_point, b=_point)
def test_compiled_segment_check_agrees_with_ours(
    a: tuple[float, float, float], b: tuple[float, float, float]
) -> None:
    ours = segment_is_free(a, b, TUPLES)
    assert segment_free_compiled(*a, *b, INFL, GEOM_TOL) == ours


@settings(max_examples=60, deadline=None)
@given(pts=st.lists(_point, min_size=2, max_size=2), planar=st.booleans())
def test_ompl_callbacks_agree_with_ours(
    pts: list[tuple[float, float, float]], planar: bool
) -> None:
    """OMPL's isValid/checkMotion through the harness's compiled-exact checker equal our tests
    (planar: both points at the start's depth)."""
    pytest.importorskip("ompl")
    a, b = pts
    z = a[2]
    bounds = BOUNDS.with_depth(z) if planar else BOUNDS
    q = Query((0.0, 0.0, z), (1.0, 1.0, z), bounds, "planar" if planar else "3d")
    setup = _ompl_setup(q, "RRTstar", INFL, "compiled-exact", 0.1, itertools.count())
    dim = 2 if planar else 3
    states = []
    for p in (a, b):
        s = setup.space.allocState()
        for k in range(dim):
            s[k] = float(p[k])
        states.append(s)
    if planar:
        a, b = (a[0], a[1], z), (b[0], b[1], z)
    assert setup.si.isValid(states[0]) == point_is_free(a, TUPLES)
    assert setup.si.checkMotion(states[0], states[1]) == segment_is_free(a, b, TUPLES)


def test_reference_bounds_hold() -> None:
    """Lower <= upper; exact in the planar slice; our valid paths are never below the lower
    bound."""
    rng = np.random.default_rng(3)
    queries = make_queries(BOUNDS, 2, rng, cages=CAGES)
    assert {q.section for q in queries} == {"planar", "3d", "3d-deep"}
    runs = run_ours(queries, CAGES, rng, {"ours": RRTStarParams()})
    for q, r in zip(queries, runs, strict=True):
        ref = reference_length(q, CAGES)
        assert ref.lower <= ref.upper
        if q.section == "planar":
            assert ref.kind == "exact"
        if q.section == "3d-deep":
            assert math.isinf(ref.upper)
        assert r.valid and r.length >= ref.lower * (1.0 - 1e-9)


def _load_bench():
    path = ROOT / "benchmarks" / "bench_rrt.py"
    spec = importlib.util.spec_from_file_location("_aquachat_bench_rrt_fair", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def test_harness_runs_on_a_tiny_budget(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    pytest.importorskip("ompl")
    bench = _load_bench()
    rc = bench.main(["--queries", "1", "--budgets", "2", "--side-budget", "2",
                     "--call-samples", "20", "--out", str(tmp_path)])
    assert rc == 0
    text = capsys.readouterr().out
    for row in ("ours", "RRTstar", "BITstar compiled", "RRTstar python", "numba compile"):
        assert row in text
    assert (tmp_path / "length_vs_cpu.png").stat().st_size > 0
    import json

    doc = json.loads((tmp_path / "bench_rrt.json").read_text())
    refs = doc["references"]
    for run in doc["runs"]:
        if run["valid"]:
            assert run["length"] >= refs[run["query"]]["lower"] * (1.0 - 1e-9)
        if run["planner"].startswith(("RRTstar", "BITstar")):
            assert run["budget_s"] == pytest.approx(0.002)
