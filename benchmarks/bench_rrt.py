"""Benchmark: our RRT* + shortening vs the exact shortest path and OMPL (RRT*, BIT*).

World: the paper's (W0) five cages at (0,0), (+-20,+-20), diameter 5 m, net z 0 to -5, inflated by
0.3 m; docking stations (10, 0) and (25, 25) at z = 0. Queries: pairs of inspection points (4 per
cage, 3.0 m from the centre) and stations at constant depth (z = 0 and z = -2.5), plus 3-D
queries (a station at z = 0 to an inspection point at z = -5, and between inspection points at
different depths).

Sections
--------
planar : the workspace is the slice at the query's depth, so the tangent-visibility-graph length
         is the exact optimum (ratio >= 1 for every planner, up to OMPL's discrete edge checks).
3d     : the full workspace (x/y box around the farm + 10 m, z in [-30, 0]). For constant-depth
         queries the ratio is to the exact constant-depth length, an upper bound of the 3-D
         optimum (a path may pass beneath a cage; ratio < 1 is then possible).

OMPL uses the same state-validity checker (exact point test against the inflated cages) with its
discrete motion validator (resolution 0.1 m); its paths are checked afterwards with our exact
segment test ("ok" column: fraction whose every edge is collision-free).

Usage::

    python benchmarks/bench_rrt.py [--queries N] [--budget-ms 20] [--seed 0] [--no-ompl]

The printed times are wall-clock on this machine; compare only numbers from the same run.
"""

from __future__ import annotations

import argparse
import itertools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from aquachat.guidance.geometry import (
    DEFAULT_MARGIN,
    Bounds,
    Cylinder,
    cylinder_arrays,
    inflate_all,
    point_is_free,
    segments_collide,
)
from aquachat.guidance.rrt import PlanningError, RRTStarParams, path_length, plan_path
from aquachat.guidance.shortest import shortest_path

__all__ = [
    "Query",
    "QueryResult",
    "make_queries",
    "paper_world",
    "run_ompl",
    "run_ours",
    "summarise",
    "main",
]

CAGE_CENTRES = ((0.0, 0.0), (20.0, 20.0), (20.0, -20.0), (-20.0, 20.0), (-20.0, -20.0))
STATIONS = ((10.0, 0.0), (25.0, 25.0))


@dataclass(frozen=True)
class Query:
    """A start/goal pair (m) with the workspace to plan in."""

    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    bounds: Bounds
    section: str  # "planar" or "3d"

    @property
    def constant_depth(self) -> bool:
        return abs(self.start[2] - self.goal[2]) < 1e-9


@dataclass(frozen=True)
class QueryResult:
    """One planner on one query."""

    planner: str
    section: str
    length: float  # m, inf on failure
    time_s: float  # wall clock
    cpu_s: float  # process CPU time (robust to other load on the machine)
    exact: float  # exact constant-depth length (m), nan for 3-D queries
    valid: bool  # every edge passes our exact collision test
    straight: bool  # the straight line was free


def paper_world() -> tuple[tuple[Cylinder, ...], Bounds]:
    """The paper's W0 cages and the 3-D workspace (farm box + 10 m, z in [-30, 0])."""
    cages = tuple(Cylinder(x, y, 2.5, 0.0, -5.0) for x, y in CAGE_CENTRES)
    pts = np.array([[x, y, 0.0] for x, y in STATIONS])
    return cages, Bounds.around(cages, pts, margin=10.0, z_min=-30.0, z_max=0.0)


def _inspection_points() -> list[tuple[float, float]]:
    out = []
    for cx, cy in CAGE_CENTRES:
        for a in (0.0, 90.0, 180.0, 270.0):
            out.append((cx + 3.0 * math.cos(math.radians(a)), cy + 3.0 * math.sin(math.radians(a))))
    return out


def make_queries(bounds: Bounds, n: int | None, rng: np.random.Generator) -> list[Query]:
    """Constant-depth pairs (planar and 3-D sections) plus 3-D queries; ``n`` per section."""
    insp = _inspection_points()
    flat: list[tuple[tuple[float, float, float], tuple[float, float, float]]] = []
    for z in (0.0, -2.5):
        pts = insp + (list(STATIONS) if z == 0.0 else [])
        for p, q in itertools.combinations(pts, 2):
            flat.append(((p[0], p[1], z), (q[0], q[1], z)))
    deep: list[tuple[tuple[float, float, float], tuple[float, float, float]]] = []
    for st in STATIONS:
        for p in insp:
            deep.append(((st[0], st[1], 0.0), (p[0], p[1], -5.0)))
    for p, q in itertools.combinations(insp, 2):
        deep.append(((p[0], p[1], 0.0), (q[0], q[1], -5.0)))

    def pick(items: list, k: int | None) -> list:
        if k is None or k >= len(items):
            return items
        idx = rng.choice(len(items), size=k, replace=False)
        return [items[i] for i in sorted(idx)]

    queries = [Query(s, g, bounds.with_depth(s[2]), "planar") for s, g in pick(flat, n)]
    queries += [Query(s, g, bounds, "3d") for s, g in pick(flat, n)]
    queries += [Query(s, g, bounds, "3d") for s, g in pick(deep, n)]
    return queries


def _valid(w: np.ndarray, infl: np.ndarray) -> bool:
    if len(w) < 2:
        return False
    return not bool(np.any(segments_collide(w[:-1], w[1:], infl)))


def _exact(q: Query, cages: Sequence[Cylinder]) -> float:
    if not q.constant_depth:
        return math.nan
    return shortest_path(q.start, q.goal, cages, margin=DEFAULT_MARGIN).length


def run_ours(
    queries: Sequence[Query],
    cages: Sequence[Cylinder],
    rng: np.random.Generator,
    params: RRTStarParams = RRTStarParams(),  # noqa: B008 - frozen
) -> list[QueryResult]:
    """Our planner on every query."""
    infl = cylinder_arrays(inflate_all(cages, params.margin))
    out = []
    for q in queries:
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            p = plan_path(q.start, q.goal, cages, q.bounds, rng, params)
            dt, dc = time.perf_counter() - t0, time.process_time() - c0
            out.append(
                QueryResult("ours", q.section, p.length, dt, dc, _exact(q, cages),
                            _valid(p.waypoints, infl), p.straight_line)
            )
        except PlanningError:
            dt, dc = time.perf_counter() - t0, time.process_time() - c0
            out.append(QueryResult("ours", q.section, math.inf, dt, dc, _exact(q, cages), False,
                                   False))
    return out


def run_ompl(
    queries: Sequence[Query],
    cages: Sequence[Cylinder],
    planner: str,
    budget_s: float,
    seed: int = 0,
    simplify: bool = False,
    margin: float = DEFAULT_MARGIN,
    resolution: float = 0.1,
) -> list[QueryResult]:
    """OMPL ``planner`` ("RRTstar" or "BITstar") with a time budget on every query.

    Raises
    ------
    ImportError
        If the ``ompl`` package is not installed.
    """
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(seed)
    infl_cyl = inflate_all(cages, margin)
    infl = cylinder_arrays(infl_cyl)
    tuples = [tuple(map(float, row)) for row in infl]
    name = planner + ("+simplify" if simplify else "")
    out = []
    for q in queries:
        planar = q.bounds.is_planar
        dim = 2 if planar else 3
        space = ob.RealVectorStateSpace(dim)
        rb = ob.RealVectorBounds(dim)
        lo, hi = q.bounds.low, q.bounds.high
        for k in range(dim):
            rb.setLow(k, float(lo[k]))
            rb.setHigh(k, float(hi[k]))
        space.setBounds(rb)
        ss = og.SimpleSetup(space)
        z_fixed = float(q.start[2])

        def valid(state: object, _planar: bool = planar, _z: float = z_fixed) -> bool:
            p = (state[0], state[1], _z if _planar else state[2])  # type: ignore[index]
            return point_is_free(p, tuples)

        ss.setStateValidityChecker(valid)
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(resolution / space.getMaximumExtent())
        start = space.allocState()
        goal = space.allocState()
        for k in range(dim):
            start[k] = float(q.start[k])
            goal[k] = float(q.goal[k])
        ss.setStartAndGoalStates(start, goal)
        ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
        ss.setPlanner(og.RRTstar(si) if planner == "RRTstar" else og.BITstar(si))
        t0, c0 = time.perf_counter(), time.process_time()
        ss.solve(budget_s)
        ok = ss.haveExactSolutionPath()
        if ok and simplify:
            ss.simplifySolution()
        dt, dc = time.perf_counter() - t0, time.process_time() - c0
        exact = _exact(q, cages)
        if not ok:
            out.append(QueryResult(name, q.section, math.inf, dt, dc, exact, False, False))
            continue
        states = ss.getSolutionPath().getStates()
        w = np.array(
            [[s[0], s[1], z_fixed if planar else s[2]] for s in states], dtype=float
        )
        out.append(
            QueryResult(name, q.section, path_length(w), dt, dc, exact, _valid(w, infl), False)
        )
    return out


def summarise(results: Sequence[QueryResult], best: dict[int, float] | None = None) -> dict:
    """Median/p95 of the length ratio (to the exact constant-depth length) and of the time."""
    r = np.array([x.length / x.exact for x in results if math.isfinite(x.exact)], dtype=float)
    r = r[np.isfinite(r)]
    t = np.array([x.time_s for x in results]) * 1e3
    c = np.array([x.cpu_s for x in results]) * 1e3
    blocked = np.array([x.time_s for x in results if not x.straight]) * 1e3
    return {
        "n": len(results),
        "solved": float(np.mean([math.isfinite(x.length) for x in results])),
        "ok": float(np.mean([x.valid for x in results])),
        "ratio_med": float(np.median(r)) if r.size else math.nan,
        "ratio_p95": float(np.percentile(r, 95)) if r.size else math.nan,
        "ratio_max": float(np.max(r)) if r.size else math.nan,
        "within2": float(np.mean(r <= 1.02)) if r.size else math.nan,
        "t_med": float(np.median(t)),
        "t_p95": float(np.percentile(t, 95)),
        "cpu_med": float(np.median(c)),
        "cpu_p95": float(np.percentile(c, 95)),
        "t_blocked_med": float(np.median(blocked)) if blocked.size else math.nan,
    }


def _table(rows: list[tuple[str, str, dict]], printer: Callable[[str], None]) -> None:
    head = (f"{'section':8s} {'planner':18s} {'n':>4s} {'solved':>6s} {'ok':>5s} "
            f"{'len/exact med':>13s} {'p95':>7s} {'max':>7s} {'<=2%':>5s} "
            f"{'t med ms':>8s} {'t p95':>7s} {'t med blocked':>13s} {'cpu med':>7s} "
            f"{'cpu p95':>7s}")
    printer(head)
    printer("-" * len(head))
    for sec, name, s in rows:
        printer(
            f"{sec:8s} {name:18s} {s['n']:4d} {s['solved']:6.2f} {s['ok']:5.2f} "
            f"{s['ratio_med']:13.4f} {s['ratio_p95']:7.4f} {s['ratio_max']:7.4f} "
            f"{s['within2']:5.2f} {s['t_med']:8.2f} {s['t_p95']:7.2f} {s['t_blocked_med']:13.2f} "
            f"{s['cpu_med']:7.2f} {s['cpu_p95']:7.2f}"
        )


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--queries", type=int, default=60, help="queries per group (default 60)")
    ap.add_argument("--budget-ms", type=float, default=20.0, help="OMPL time budget per query")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-ompl", action="store_true")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    cages, bounds = paper_world()
    queries = make_queries(bounds, args.queries, rng)
    print(f"{len(queries)} queries; OMPL budget {args.budget_ms:.1f} ms; seed {args.seed}")
    results: dict[str, list[QueryResult]] = {"ours": run_ours(queries, cages, rng)}
    if not args.no_ompl:
        try:
            b = args.budget_ms / 1e3
            results["OMPL RRTstar"] = run_ompl(queries, cages, "RRTstar", b, args.seed)
            results["OMPL RRTstar+simp"] = run_ompl(queries, cages, "RRTstar", b, args.seed,
                                                    simplify=True)
            results["OMPL BITstar"] = run_ompl(queries, cages, "BITstar", b, args.seed)
        except ImportError:
            print("ompl not installed: OMPL columns skipped")
    rows = []
    for sec in ("planar", "3d"):
        for name, res in results.items():
            rows.append((sec, name, summarise([x for x in res if x.section == sec])))
    _table(rows, print)
    # 3-D queries without an exact reference: ratio to the best length any planner found
    idx3 = [i for i, q in enumerate(queries) if not q.constant_depth]
    if idx3:
        best = [min(res[i].length for res in results.values()) for i in idx3]
        print("\n3-D queries (different depths): length / best of all planners (solved only)")
        for name, res in results.items():
            r = np.array([res[i].length / b for i, b in zip(idx3, best, strict=True)])
            r = r[np.isfinite(r)]
            t = np.array([res[i].time_s for i in idx3]) * 1e3
            if r.size == 0:
                print(f"  {name:18s} no solution")
                continue
            print(f"  {name:18s} solved {r.size}/{len(idx3)} median {np.median(r):.4f} "
                  f"p95 {np.percentile(r, 95):.4f} max {np.max(r):.4f}  "
                  f"t med {np.median(t):.2f} ms p95 {np.percentile(t, 95):.2f} ms")
    ours = results["ours"]
    blocked = [i for i, x in enumerate(ours) if not x.straight]
    print(f"\nours: {len(blocked)}/{len(ours)} queries needed RRT* (straight line blocked)")
    open_q = [i for i, x in enumerate(ours) if x.straight]
    if open_q:
        print("open queries (straight line free), median wall time: " + ", ".join(
            f"{name} {np.median([res[i].time_s for i in open_q]) * 1e3:.2f} ms"
            for name, res in results.items()))
    t_ours = float(np.median([x.time_s for x in ours]))
    c_ours = float(np.median([x.cpu_s for x in ours]))
    cb_ours = float(np.median([ours[i].cpu_s for i in blocked])) if blocked else math.nan
    print(f"ours: median CPU {c_ours * 1e3:.2f} ms per query, {cb_ours * 1e3:.2f} ms when blocked "
          f"(wall {t_ours * 1e3:.2f} ms)")
    tb_ours = float(np.median([ours[i].time_s for i in blocked])) if blocked else math.nan
    for name, res in results.items():
        if name == "ours":
            continue
        t_o = float(np.median([x.time_s for x in res]))
        tb_o = float(np.median([res[i].time_s for i in blocked])) if blocked else math.nan
        pairs = [(a.length, b.length) for a, b in zip(ours, res, strict=True)
                 if math.isfinite(a.length) and math.isfinite(b.length)]
        pb = [(ours[i].length, res[i].length) for i in blocked
              if math.isfinite(ours[i].length) and math.isfinite(res[i].length)]
        lr = np.median([a / b for a, b in pairs]) if pairs else math.nan
        lrb = np.median([a / b for a, b in pb]) if pb else math.nan
        print(f"ours vs {name}: median time theirs/ours {t_o / t_ours:.2f}x "
              f"(blocked only {tb_o / tb_ours:.2f}x); median length ours/theirs {lr:.4f} "
              f"(blocked only {lrb:.4f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
