"""Our exact planner side by side with OR-Tools routing and PyVRP (issue 14, item 3).

Run: ``python benchmarks/bench_fleet_solvers.py [--budget S] [--large-budget S] [--seeds N]
[--no-large] [--no-paper]``

Every solver gets the same instances, the same lower-bound leg costs, the same constraints as
far as it can express them (multi-depot starts, inspections per charge with recharging at any
station, fewest dockings first, then total travel) and the same wall-clock budget in this
process (CPU time reported beside it); every solver's tours are scored the same way and judged
by the validator (:mod:`aquachat.bench.fleet_solvers` says what each cannot express). Prints
one row per instance: total travel (m), makespan (largest per-ROV travel, m), dockings, wall
and CPU time (s) per solver, and the ratios theirs / ours measured in the same run.
"""

from __future__ import annotations

import argparse
import math
import platform
import warnings

from aquachat.bench.fleet_solvers import SOLVERS, SolverRow, benchmark_instances, compare

__all__ = ["main"]


def _cell(r: SolverRow) -> str:
    if math.isnan(r.total_m):
        return f"{'no plan':>27}"
    flag = "" if r.valid else "!"
    return f"{r.total_m:>8.2f}{flag:1}{r.makespan_m:>8.2f} {r.dockings:>2d} {r.cpu_s:>5.2f}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=float, default=2.0, help="s per solver, small worlds")
    ap.add_argument("--large-budget", type=float, default=10.0, help="s per solver, 10x50x4")
    ap.add_argument("--seeds", type=int, default=3, help="random small worlds per size")
    ap.add_argument("--no-large", action="store_true", help="skip the 10x50x4 world")
    ap.add_argument("--no-paper", action="store_true", help="skip the paper's worlds")
    args = ap.parse_args(argv)
    warnings.filterwarnings("ignore", module="pyvrp")
    print(f"machine: {platform.machine()} {platform.processor() or ''} python "
          f"{platform.python_version()}; budgets {args.budget:g} s (small), "
          f"{args.large_budget:g} s (10x50x4), wall clock, single-threaded, in process")
    print("per solver: total m, makespan m, dockings, CPU s ('!' = the validator rejects)")
    head = "".join(f"{s:>28}" for s in SOLVERS)
    print(f"{'instance':<18}{head} {'ort/ours':>9} {'pyvrp/ours':>10}")
    worst = {s: 0.0 for s in SOLVERS[1:]}
    all_ok = True
    for inst in benchmark_instances(range(args.seeds), paper=not args.no_paper,
                                    large=not args.no_large):
        budget = args.large_budget if inst.id.startswith("10x50x4") else args.budget
        rows = {r.solver: r for r in compare(inst, budget)}
        ours = rows["ours"]
        ratios = []
        for s in SOLVERS[1:]:
            q = rows[s].total_m / ours.total_m if ours.total_m > 0 else math.nan
            ratios.append(q)
            if not math.isnan(q):
                worst[s] = max(worst[s], q)
            ours_better = rows[s].dockings < 0 or (
                (ours.dockings, ours.total_m) <= (rows[s].dockings, rows[s].total_m * (1 + 1e-9)))
            all_ok &= ours_better and ours.valid
        tag = " (proven)" if ours.optimal else ""
        print(f"{inst.id:<18}" + "".join(f" {_cell(rows[s])}" for s in SOLVERS)
              + f" {ratios[0]:>9.3f} {ratios[1]:>10.3f}{tag}")
    print(f"largest theirs/ours total: OR-Tools {worst['ortools']:.3f}, PyVRP "
          f"{worst['pyvrp']:.3f}; ours <= both (fewest dockings, then total) on every "
          f"instance: {'yes' if all_ok else 'NO'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
