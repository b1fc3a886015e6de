"""Benchmark: exact thrust allocation vs cvxpy, scipy BVLS, DAQP and pseudo-inverse + clip.

Run ``python benchmarks/bench_allocation.py [--n 10000] [--seed 0] [--skip cvxpy]``.

All methods solve the same ``n`` random demands for the paper's BlueROV2 ``K`` under five
thruster conditions taken in turn (healthy, F2, F2,5, F2,4,5, all degraded to d = 0.5), with
three kinds of demand in turn: attainable (``K u0`` with ``u0`` inside the bounds), moderately
saturating (``N(0, 60)`` per DOF) and heavily saturating (``N(0, 200)``). Per method it reports
the time per solve (µs, wall clock, Python call included, problem set-up per thruster condition
excluded), the objective ``||K u - tau||_2`` gap to the best exact solver on each demand (max
and mean), and the time ratio to ours. Solutions of the external solvers are clipped to the
bounds before evaluation (they satisfy them only to their tolerance).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from aquachat.vehicle.allocation import ThrustAllocator, allocate
from aquachat.vehicle.thruster_config import BLUEROV2_K, health_from_faults, thrust_bounds

__all__ = [
    "CONDITIONS",
    "EXACT_METHODS",
    "BenchmarkReport",
    "Demand",
    "MethodStats",
    "format_report",
    "make_demands",
    "run_benchmark",
]

FloatArray = NDArray[np.float64]

#: Thruster conditions (name -> health vector).
CONDITIONS: dict[str, FloatArray] = {
    "healthy": np.ones(6),
    "F2": health_from_faults([2]),
    "F2,5": health_from_faults([2, 5]),
    "F2,4,5": health_from_faults([2, 4, 5]),
    "degraded0.5": np.full(6, 0.5),
}
#: Methods that solve the bounded problem exactly (to their tolerance).
EXACT_METHODS: tuple[str, ...] = ("ours", "ours-oneshot", "daqp", "scipy-bvls", "cvxpy")
#: Exact methods independent of our code (the smoke test compares ours against these).
INDEPENDENT_METHODS: tuple[str, ...] = ("daqp", "scipy-bvls", "cvxpy")


@dataclass(frozen=True)
class Demand:
    """One allocation problem: a generalised force under a thruster condition."""

    condition: str
    tau: FloatArray
    lo: FloatArray
    hi: FloatArray


@dataclass(frozen=True)
class MethodStats:
    """Per-method results over all demands."""

    name: str
    us_per_solve: float
    objectives: FloatArray

    def gaps(self, best: FloatArray) -> FloatArray:
        """Objective gap to ``best`` per demand (N / N·m)."""
        return self.objectives - best


@dataclass(frozen=True)
class BenchmarkReport:
    """All methods on the same demands."""

    demands: tuple[Demand, ...]
    methods: tuple[MethodStats, ...]

    def stats(self, name: str) -> MethodStats:
        """The stats of one method by name."""
        for m in self.methods:
            if m.name == name:
                return m
        raise KeyError(f"method {name!r} not in report ({[m.name for m in self.methods]})")

    @property
    def names(self) -> tuple[str, ...]:
        """Method names in run order."""
        return tuple(m.name for m in self.methods)

    @property
    def best_exact(self) -> FloatArray:
        """Per demand, the least objective found by any exact method."""
        rows = [m.objectives for m in self.methods if m.name in EXACT_METHODS]
        return np.min(np.vstack(rows), axis=0)

    @property
    def best_independent(self) -> FloatArray:
        """Per demand, the least objective of the exact methods that are not ours."""
        rows = [m.objectives for m in self.methods if m.name in INDEPENDENT_METHODS]
        if not rows:
            raise ValueError("no independent exact solver in the report")
        return np.min(np.vstack(rows), axis=0)

    @property
    def ours_gap_vs_independent(self) -> float:
        """Max over demands of ``obj(ours) - min(obj(independent exact solvers))``."""
        return float(np.max(self.stats("ours").objectives - self.best_independent))


def make_demands(n: int, rng: np.random.Generator) -> tuple[Demand, ...]:
    """``n`` demands cycling through :data:`CONDITIONS` and three demand kinds."""
    if n < 1:
        raise ValueError(f"n = {n} must be >= 1")
    K = np.asarray(BLUEROV2_K)
    names = list(CONDITIONS)
    out: list[Demand] = []
    for i in range(n):
        cond = names[i % len(names)]
        lo, hi = thrust_bounds(CONDITIONS[cond])
        kind = (i // len(names)) % 3
        if kind == 0:
            tau = K @ rng.uniform(lo, hi)
        else:
            tau = rng.normal(0.0, 60.0 if kind == 1 else 200.0, 6)
        out.append(Demand(cond, tau, lo, hi))
    return tuple(out)


Solver = Callable[[Demand], FloatArray]


def _ours() -> Solver:
    K = np.asarray(BLUEROV2_K)
    base = ThrustAllocator(K, *thrust_bounds(np.ones(6)))
    allocs = {c: base.with_bounds(*thrust_bounds(d)) for c, d in CONDITIONS.items()}
    return lambda dm: allocs[dm.condition].solve(dm.tau)


def _ours_oneshot() -> Solver:
    K = np.asarray(BLUEROV2_K)
    return lambda dm: allocate(dm.tau, K, dm.lo, dm.hi)


def _pinv(fault_aware: bool) -> Solver:
    K = np.asarray(BLUEROV2_K)
    pinvs = {}
    for c, d in CONDITIONS.items():
        live = (d > 0).astype(float) if fault_aware else np.ones(6)
        pinvs[c] = np.linalg.pinv(K * live[None, :])
    # equivalent to pseudo_inverse_clip() with the pseudo-inverse precomputed per condition
    return lambda dm: np.clip(pinvs[dm.condition] @ dm.tau, dm.lo, dm.hi)


def _daqp() -> Solver:
    import daqp

    K = np.asarray(BLUEROV2_K)
    H = np.ascontiguousarray(K.T @ K)
    A = np.zeros((0, 6))
    sense = np.zeros(6, dtype=np.int32)

    def solve(dm: Demand) -> FloatArray:
        f = np.ascontiguousarray(-K.T @ dm.tau)
        x, _, flag, _ = daqp.solve(H, f, A, dm.hi, dm.lo, sense)
        if flag < 1:
            raise RuntimeError(f"daqp failed with exit flag {flag}")
        return np.asarray(x)

    return solve


def _scipy_bvls() -> Solver:
    from scipy.optimize import lsq_linear

    K = np.asarray(BLUEROV2_K)

    def solve(dm: Demand) -> FloatArray:
        live = dm.hi > dm.lo  # bvls needs lb < ub: drop fixed (failed) thrusters' columns
        u = dm.lo.copy()
        rhs = dm.tau - K[:, ~live] @ dm.lo[~live]
        res = lsq_linear(K[:, live], rhs, bounds=(dm.lo[live], dm.hi[live]), method="bvls")
        u[live] = res.x
        return u

    return solve


def _cvxpy() -> Solver:
    import cvxpy as cp

    K = np.asarray(BLUEROV2_K)
    problems = {}
    for c, d in CONDITIONS.items():
        lo, hi = thrust_bounds(d)
        u = cp.Variable(6)
        tau = cp.Parameter(6)
        prob = cp.Problem(cp.Minimize(cp.sum_squares(K @ u - tau)), [u >= lo, u <= hi])
        problems[c] = (prob, u, tau)

    def solve(dm: Demand) -> FloatArray:
        prob, u, tau = problems[dm.condition]
        tau.value = dm.tau
        prob.solve(solver=cp.CLARABEL)
        return np.asarray(u.value)

    return solve


_FACTORIES: dict[str, Callable[[], Solver]] = {
    "ours": _ours,
    "ours-oneshot": _ours_oneshot,
    "daqp": _daqp,
    "scipy-bvls": _scipy_bvls,
    "cvxpy": _cvxpy,
    "pinv-clip": lambda: _pinv(False),
    "pinv-clip-aware": lambda: _pinv(True),
}


def run_benchmark(
    n: int,
    rng: np.random.Generator,
    methods: Sequence[str] | None = None,
    skip: Sequence[str] = (),
) -> BenchmarkReport:
    """Run the methods on the same ``n`` demands.

    Parameters
    ----------
    n : int
        Number of demands.
    rng : numpy.random.Generator
        Source of the random demands.
    methods : sequence of str, optional
        Method names (default all: ours, ours-oneshot, daqp, scipy-bvls, cvxpy, pinv-clip,
        pinv-clip-aware). A method whose package is missing is skipped.
    skip : sequence of str
        Methods to leave out.

    Returns
    -------
    BenchmarkReport
    """
    demands = make_demands(n, rng)
    K = np.asarray(BLUEROV2_K)
    names = [m for m in (methods or list(_FACTORIES)) if m not in set(skip)]
    stats: list[MethodStats] = []
    for name in names:
        if name not in _FACTORIES:
            raise ValueError(f"unknown method {name!r}; known: {sorted(_FACTORIES)}")
        try:
            solver = _FACTORIES[name]()
        except ImportError:
            continue
        solver(demands[0])  # warm-up (numba load, cvxpy canonicalisation)
        t0 = time.perf_counter()
        sols = [solver(dm) for dm in demands]
        dt = time.perf_counter() - t0
        obj = np.array(
            [np.linalg.norm(K @ np.clip(u, dm.lo, dm.hi) - dm.tau)
             for u, dm in zip(sols, demands, strict=True)]
        )
        stats.append(MethodStats(name, 1e6 * dt / n, obj))
    return BenchmarkReport(demands, tuple(stats))


def format_report(report: BenchmarkReport) -> str:
    """A plain-text table of the report."""
    best = report.best_exact
    ours_t = report.stats("ours").us_per_solve if "ours" in report.names else float("nan")
    lines = [
        f"{len(report.demands)} demands; objective ||K u - tau||_2; gap vs best exact solver",
        f"{'method':<16}{'us/solve':>11}{'x ours':>9}{'max gap':>12}{'mean gap':>12}",
    ]
    for m in report.methods:
        g = m.gaps(best)
        lines.append(
            f"{m.name:<16}{m.us_per_solve:>11.2f}{m.us_per_solve / ours_t:>9.1f}"
            f"{g.max():>12.2e}{g.mean():>12.2e}"
        )
    if "ours" in report.names and any(n in INDEPENDENT_METHODS for n in report.names):
        lines.append(f"ours - best independent exact (max): {report.ours_gap_vs_independent:.2e}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000, help="number of demands")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--skip", nargs="*", default=[], help="methods to leave out")
    args = ap.parse_args(argv)
    report = run_benchmark(args.n, np.random.default_rng(args.seed), skip=args.skip)
    print(format_report(report))


if __name__ == "__main__":
    main()
