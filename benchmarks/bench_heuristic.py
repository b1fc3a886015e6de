"""Quality of the exact planner's heuristic mode against the proven optimum (issue 14).

Run: ``python benchmarks/bench_heuristic.py [--seeds N] [--sizes 3x6x2,2x7x2]
[--objective distance|makespan|energy] [--time-limit S] [--exact-time-limit S]
[--first-seed K] [--verbose]``

On ``N`` seeded random worlds per size (:func:`aquachat.planning.exact.random_instance`,
``numpy.random.default_rng(seed)``, "inspect all") the planner runs twice: the exact mode with a
generous time limit (the proven optimum: fewest dockings, then the objective, total travel by
default), then the heuristic mode, forced by setting
:data:`aquachat.planning.exact.planner.EXACT_MAX_SEQUENCES` to 0, at ``--time-limit``. Per
world the ratio of the heuristic's objective value to the optimum (``inf`` when the heuristic
docks more often, the lexicographic objective's first term); then per size
and over all worlds the median and worst ratio, how many worlds the heuristic solves to the
optimum (ratio <= 1 + 1e-6), the heuristic's CPU time (median and largest, s) and whether every
plan passed the validator. Worlds whose exact run is not proven optimal are reported and left
out of the ratios.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from dataclasses import dataclass

import numpy as np

from aquachat.planning.exact import ExactResult, plan_exact
from aquachat.planning.exact import planner as exact_planner
from aquachat.planning.exact.instances import random_instance
from aquachat.planning.exact.objective import OBJECTIVES
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import MoveTo
from aquachat.planning.validator import validate_plan
from aquachat.world.models import Scenario

__all__ = ["WorldRow", "dockings", "main", "run_world"]

_OPT_RTOL = 1e-6


@dataclass(frozen=True)
class WorldRow:
    """One world: the optimum, the heuristic's plan and their ratio."""

    size: str
    seed: int
    optimum: float
    optimum_dockings: int
    proven: bool
    heuristic: float
    heuristic_dockings: int
    heuristic_cpu_s: float
    valid: bool
    ratio: float


def dockings(res: ExactResult) -> int:
    """Intermediate dockings of a plan (every docking move but each ROV's last)."""
    total = 0
    for rp in res.plan.rovs.values():
        moves = [a for a in rp.actions if isinstance(a, MoveTo)]
        total += sum(1 for a in moves[:-1] if a.is_docking)
    return total


def _heuristic(sc: Scenario, intent: MissionIntent, time_limit: float,
               objective: str) -> tuple[ExactResult, float]:
    """The forced heuristic mode's result and its CPU time (s)."""
    old = exact_planner.EXACT_MAX_SEQUENCES
    exact_planner.EXACT_MAX_SEQUENCES = 0
    try:
        c0 = time.process_time()
        res = plan_exact(sc, intent, time_limit_s=time_limit, objective=objective)
        cpu = time.process_time() - c0
    finally:
        exact_planner.EXACT_MAX_SEQUENCES = old
    return res, cpu


def run_world(size: tuple[int, int, int], seed: int, time_limit: float,
              exact_time_limit: float, objective: str = "distance") -> WorldRow:
    """Exact and heuristic plans of one random world (``size`` = ROVs, cages, stations)."""
    sc = random_instance(np.random.default_rng(seed), *size)
    intent = MissionIntent.inspect_all(sc)
    # the objective's own optimum: no makespan tolerance (the heuristic mode applies none)
    ex = plan_exact(sc, intent, time_limit_s=exact_time_limit, objective=objective,
                    makespan_tolerance_s=0.0)
    he, cpu = _heuristic(sc, intent, time_limit, objective)
    assert he.method == "heuristic", he.method
    valid = (validate_plan(he.plan, sc, intent).valid
             and validate_plan(ex.plan, sc, intent).valid)
    dx, dh = dockings(ex), dockings(he)
    ratio = he.objective_value / ex.objective_value if dh <= dx else math.inf
    return WorldRow("x".join(map(str, size)), seed, ex.objective_value, dx, ex.optimal,
                    he.objective_value, dh, cpu, valid, ratio)


def _summary(label: str, rows: list[WorldRow]) -> str:
    proven = [r for r in rows if r.proven]
    ratios = [r.ratio for r in proven]
    if not ratios:
        return f"{label}: no world proven optimal"
    hits = sum(1 for q in ratios if q <= 1 + _OPT_RTOL)
    cpus = [r.heuristic_cpu_s for r in rows]
    return (f"{label}: {len(proven)} worlds, median ratio {statistics.median(ratios):.4f}, "
            f"worst {max(ratios):.4f}, optimal {hits}/{len(proven)}, heuristic CPU median "
            f"{statistics.median(cpus):.3f} s, max {max(cpus):.3f} s, all valid: "
            f"{'yes' if all(r.valid for r in rows) else 'NO'}")


def _size(text: str) -> tuple[int, int, int]:
    parts = tuple(int(p) for p in text.lower().split("x"))
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"{text!r}: ROVSxCAGESxSTATIONS, e.g. 3x6x2")
    return parts  # type: ignore[return-value]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=25, help="worlds per size")
    ap.add_argument("--first-seed", type=int, default=0, help="first seed")
    ap.add_argument("--sizes", default="3x6x2,2x7x2", help="comma-separated ROVSxCAGESxSTATIONS")
    ap.add_argument("--objective", default="distance", choices=OBJECTIVES)
    ap.add_argument("--time-limit", type=float, default=10.0, help="s, heuristic mode")
    ap.add_argument("--exact-time-limit", type=float, default=120.0, help="s, exact mode")
    ap.add_argument("--verbose", action="store_true", help="one line per world")
    args = ap.parse_args(argv)
    print(f"objective {args.objective} (after the fewest dockings); heuristic time limit "
          f"{args.time_limit:g} s, exact {args.exact_time_limit:g} s")
    sizes = [_size(s) for s in args.sizes.split(",") if s]
    all_rows: list[WorldRow] = []
    for size in sizes:
        rows = []
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            row = run_world(size, seed, args.time_limit, args.exact_time_limit,
                            args.objective)
            rows.append(row)
            if args.verbose or row.ratio > 1 + _OPT_RTOL or not row.proven:
                print(f"{row.size} seed {seed:>3}: optimum {row.optimum:9.3f} "
                      f"({row.optimum_dockings} dockings{'' if row.proven else ', NOT proven'})"
                      f", heuristic {row.heuristic:9.3f} ({row.heuristic_dockings}), "
                      f"ratio {row.ratio:.4f}, CPU {row.heuristic_cpu_s:.3f} s"
                      f"{'' if row.valid else ', INVALID'}", flush=True)
        print(_summary(rows[0].size if rows else "x".join(map(str, size)), rows), flush=True)
        all_rows += rows
    print(_summary("all", all_rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
