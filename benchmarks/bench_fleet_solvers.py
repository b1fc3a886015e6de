"""Our exact planner side by side with OR-Tools routing and PyVRP (issue 14, item 3).

Run: ``python benchmarks/bench_fleet_solvers.py [--budget S] [--large-budget S] [--seeds N]
[--no-large] [--no-paper] [--objective distance|makespan]``

Every solver gets the same instances, the same lower-bound leg costs, the same constraints as
far as it can express them (multi-depot starts, inspections per charge with recharging at any
station, fewest dockings first, then total travel) and the same wall-clock budget in this
process (CPU time reported beside it); every solver's tours are scored the same way and judged
by the validator (:mod:`aquachat.bench.fleet_solvers` says what each cannot express). Prints
one row per instance: total travel (m), makespan (largest per-ROV travel, m), dockings, wall
and CPU time (s) per solver, and the ratios theirs / ours measured in the same run. With
``--objective makespan`` the first figure is the makespan (s, the executor's timing model) that
ours and OR-Tools (a time dimension's global span) minimise after the dockings; PyVRP has no
min-max objective and keeps distance (a reference, left out of the "ours <= theirs" check).
"""

from __future__ import annotations

import argparse
import math
import platform
import warnings

from aquachat.bench.fleet_solvers import SOLVERS, SolverRow, benchmark_instances, compare

__all__ = ["main"]


def _value(r: SolverRow, objective: str) -> float:
    return r.makespan_s if objective == "makespan" else r.total_m


def _cell(r: SolverRow, objective: str) -> str:
    if math.isnan(r.total_m):
        return f"{'no plan':>27}"
    flag = "" if r.valid else "!"
    second = r.total_m if objective == "makespan" else r.makespan_m
    return (f"{_value(r, objective):>8.2f}{flag:1}{second:>8.2f} {r.dockings:>2d} "
            f"{r.cpu_s:>5.2f}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=float, default=2.0, help="s per solver, small worlds")
    ap.add_argument("--large-budget", type=float, default=10.0, help="s per solver, 10x50x4")
    ap.add_argument("--seeds", type=int, default=3, help="random small worlds per size")
    ap.add_argument("--no-large", action="store_true", help="skip the 10x50x4 world")
    ap.add_argument("--no-paper", action="store_true", help="skip the paper's worlds")
    ap.add_argument("--objective", choices=("distance", "makespan"), default="distance")
    args = ap.parse_args(argv)
    warnings.filterwarnings("ignore", module="pyvrp")
    print(f"machine: {platform.machine()} {platform.processor() or ''} python "
          f"{platform.python_version()}; budgets {args.budget:g} s (small), "
          f"{args.large_budget:g} s (10x50x4), wall clock, single-threaded, in process")
    first = ("makespan s, total m" if args.objective == "makespan"
             else "total m, makespan m (largest per-ROV travel)")
    print(f"per solver: {first}, dockings, CPU s ('!' = the validator rejects)")
    head = "".join(f"{s:>28}" for s in SOLVERS)
    print(f"{'instance':<18}{head} {'ort/ours':>9} {'pyvrp/ours':>10}")
    worst = {s: 0.0 for s in SOLVERS[1:]}
    all_ok = True
    for inst in benchmark_instances(range(args.seeds), paper=not args.no_paper,
                                    large=not args.no_large):
        budget = args.large_budget if inst.id.startswith("10x50x4") else args.budget
        rows = {r.solver: r for r in compare(inst, budget, objective=args.objective)}
        ours = rows["ours"]
        ratios = []
        for s in SOLVERS[1:]:
            mine, theirs = _value(ours, args.objective), _value(rows[s], args.objective)
            q = theirs / mine if mine > 0 else math.nan
            ratios.append(q)
            if not math.isnan(q):
                worst[s] = max(worst[s], q)
            if args.objective == "makespan" and s == "pyvrp":
                continue
            ours_better = rows[s].dockings < 0 or (
                (ours.dockings, mine) <= (rows[s].dockings, theirs * (1 + 1e-9)))
            all_ok &= ours_better and ours.valid
        tag = " (proven)" if ours.optimal else ""
        print(f"{inst.id:<18}" + "".join(f" {_cell(rows[s], args.objective)}" for s in SOLVERS)
              + f" {ratios[0]:>9.3f} {ratios[1]:>10.3f}{tag}")
    what = "makespan" if args.objective == "makespan" else "total"
    print(f"largest theirs/ours {what}: OR-Tools {worst['ortools']:.3f}, PyVRP "
          f"{worst['pyvrp']:.3f}; ours <= {'OR-Tools' if what == 'makespan' else 'both'} "
          f"(fewest dockings, then {what}) on every instance: {'yes' if all_ok else 'NO'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
