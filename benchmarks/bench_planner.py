"""Benchmark of the exact planner (:func:`aquachat.planning.exact.plan_exact`).

Run: ``python benchmarks/bench_planner.py [--repeat N] [--seed S] [--time-limit T]``

Prints one row per CASES.md case (prompt cases 1-5, scenario cases S1-S4, the final-plan world)
with the median wall time over ``--repeat`` runs and its ratio to the 50 ms target, the total
travel distance, the proven lower bound, the gap and whether the plan is proven optimal and
valid (:func:`aquachat.planning.validator.validate_plan`); then the seeded random
10 ROVs x 50 cages x 4 stations instance against its 10 s target, with lower bound and gap
(and the column generation bound alone: each grid's bound and when it was reached);
then, on small random worlds where both run, the heuristic mode (forced) against the exact
optimum, to show how much of the large instance's gap is the bound rather than the plan.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from aquachat.planning.exact import ExactResult, plan_exact
from aquachat.planning.exact import planner as exact_planner
from aquachat.planning.exact.colgen import GRIDS, colgen_trip_bound
from aquachat.planning.exact.instances import random_instance
from aquachat.planning.exact.problem import Problem
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.planning.validator import validate_plan
from aquachat.world.models import Scenario
from aquachat.world.registry import builtin_scenario

__all__ = ["cases", "main"]

CASE_TARGET_S = 0.050
LARGE_TARGET_S = 10.0


def cases() -> list[tuple[str, Scenario, MissionIntent]]:
    """The CASES.md benchmark cases as (name, world, intent)."""
    w0, w4 = builtin_scenario("paper-w0"), builtin_scenario("paper-w4")
    out = [
        ("case 1", w0, MissionIntent(cages=w0.cage_ids, text="Inspect all five cages using ROV1 "
                                     "and ROV2 with intermediate docking if needed")),
        ("case 2", w0, MissionIntent(cages=w0.cage_ids, assignments=(
            Assignment(rov="ROV1", cages=("cage_1", "cage_3"), ordered=True),
            Assignment(rov="ROV2", cages=("cage_2", "cage_4", "cage_5"), ordered=True)))),
        ("case 3", w0, MissionIntent(cages=w0.cage_ids, battery_cap={"ROV1": 50, "ROV2": 50})),
        ("case 4", w4, MissionIntent(cages=w4.cage_ids, max_net_depth={"ROV2": 5.0})),
        ("case 5", w0, MissionIntent(cages=w0.cage_ids, assignments=(
            Assignment(rov="ROV1", cages=("cage_1", "cage_2", "cage_3")),
            Assignment(rov="ROV2", cages=("cage_4", "cage_5"))))),
    ]
    for sid in ("paper-s1", "paper-s2", "paper-s3", "paper-s4", "paper-final"):
        sc = builtin_scenario(sid)
        out.append((sid, sc, MissionIntent.inspect_all(sc, "Inspect all fish nets.")))
    return out


def _timed(sc: Scenario, intent: MissionIntent, repeat: int,
           time_limit: float) -> tuple[float, ExactResult]:
    times = []
    res = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        # distance, lower bound and gap of the least-distance plan (the paper's measure; the
        # planner's default objective is the makespan: `aquachat bench planner` prints both)
        res = plan_exact(sc, intent, time_limit_s=time_limit, objective="distance")
        times.append(time.perf_counter() - t0)
    assert res is not None
    return statistics.median(times), res


def _row(name: str, t: float, target: float, res: ExactResult, valid: bool) -> str:
    return (f"{name:<14} {1e3 * t:>9.1f} {1e3 * target:>9.0f} {t / target:>6.2f} "
            f"{res.total_distance_m:>10.2f} {res.lower_bound_m:>10.2f} {100 * res.gap:>7.3f} "
            f"{'yes' if res.optimal else 'no':>7} {'yes' if valid else 'NO':>6} "
            f"{res.method:>9} {res.nodes_explored:>7}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs per CASES.md case (median)")
    ap.add_argument("--seed", type=int, default=2026, help="seed of the 10x50x4 instance")
    ap.add_argument("--time-limit", type=float, default=10.0, help="s, for the 10x50x4 case")
    ap.add_argument("--mid-seeds", type=int, default=3, help="3x6x2 worlds heuristic vs exact")
    args = ap.parse_args(argv)
    print(f"{'case':<14} {'time ms':>9} {'target':>9} {'ratio':>6} {'total m':>10} "
          f"{'lower m':>10} {'gap %':>7} {'optimal':>7} {'valid':>6} {'method':>9} "
          f"{'nodes':>7}")
    worst = 0.0
    for name, sc, intent in cases():
        t, res = _timed(sc, intent, args.repeat, 10.0)
        valid = validate_plan(res.plan, sc, intent).valid
        worst = max(worst, t / CASE_TARGET_S)
        print(_row(name, t, CASE_TARGET_S, res, valid))
    sc = random_instance(np.random.default_rng(args.seed), 10, 50, 4)
    intent = MissionIntent.inspect_all(sc)
    t, res = _timed(sc, intent, 1, args.time_limit)
    valid = validate_plan(res.plan, sc, intent).valid
    print(_row("10x50x4", t, LARGE_TARGET_S, res, valid))
    cg = colgen_trip_bound(Problem(sc, intent))
    phases = ", ".join(f"{b:.1f} m at {s:.2f} s" for b, s in
                       zip(cg.phases, cg.phase_seconds, strict=True))
    print(f"10x50x4 bound alone: trip LP {cg.trip_lp:.1f} m; column generation per grid "
          f"{GRIDS}: {phases}; {cg.rounds} master LPs, {cg.raised} columns raised, "
          f"{'converged' if cg.converged else 'stopped'} in {cg.seconds:.2f} s")
    print(f"worst CASES.md ratio to the {1e3 * CASE_TARGET_S:.0f} ms target: {worst:.2f}; "
          f"10x50x4 ratio to the {LARGE_TARGET_S:.0f} s target: {t / LARGE_TARGET_S:.2f}")
    print()
    print("heuristic mode (forced) against the proven optimum of the exact mode, same worlds:")
    print(f"{'world':<14} {'exact m':>10} {'exact s':>8} {'heur m':>10} {'heur s':>8} "
          f"{'heur/opt':>9} {'heur LB/opt':>12}")
    for seed in range(args.mid_seeds):
        sc = random_instance(np.random.default_rng(seed), 3, 6, 2)
        te, ex = _timed(sc, MissionIntent.inspect_all(sc), 1, 30.0)
        old = exact_planner.EXACT_MAX_SEQUENCES
        exact_planner.EXACT_MAX_SEQUENCES = 0
        try:
            th, he = _timed(sc, MissionIntent.inspect_all(sc), 1, 10.0)
        finally:
            exact_planner.EXACT_MAX_SEQUENCES = old
        opt = ex.total_distance_m
        print(f"{f'3x6x2 seed {seed}':<14} {opt:>10.2f} {te:>8.3f} {he.total_distance_m:>10.2f} "
              f"{th:>8.3f} {he.total_distance_m / opt:>9.3f} {he.lower_bound_m / opt:>12.3f}"
              f"{'' if ex.optimal else '  (exact not proven)'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
