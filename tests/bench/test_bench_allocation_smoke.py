"""Smoke test of benchmarks/bench_allocation.py: a correctness check on 50 demands, not timing."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _load_bench():
    path = ROOT / "benchmarks" / "bench_allocation.py"
    spec = importlib.util.spec_from_file_location("bench_allocation", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses resolve their module through sys.modules
    spec.loader.exec_module(mod)
    return mod


def test_ours_matches_the_independent_exact_solvers_on_50_demands() -> None:
    pytest.importorskip("daqp")
    pytest.importorskip("cvxpy")
    bench = _load_bench()
    report = bench.run_benchmark(50, np.random.default_rng(0))
    assert {"ours", "daqp", "scipy-bvls", "cvxpy", "pinv-clip"} <= set(report.names)
    assert len(report.demands) == 50
    # every thruster condition and saturated demands are in the sample
    assert {d.condition for d in report.demands} == set(bench.CONDITIONS)
    # ours is never worse than the best independent exact solver (beyond 1e-6)
    assert report.ours_gap_vs_independent <= 1e-6
    # ... and the independent solvers agree with ours to their own tolerance
    ours = report.stats("ours").objectives
    for name in ("scipy-bvls", "daqp"):
        assert np.max(report.stats(name).objectives - ours) <= 1e-4
    # the baseline is genuinely worse on some saturated / faulty demands
    assert np.max(report.stats("pinv-clip").objectives - ours) > 1.0
    assert "ours" in bench.format_report(report)
