"""Benchmark: our RRT* + shortening vs OMPL's RRT* and BIT* at equal CPU time (issue 14, item 5).

World: the paper's (W0) five cages at (0,0), (+-20,+-20), diameter 5 m, net z 0 to -5, inflated by
0.3 m; docking stations (10, 0) and (25, 25) at z = 0. Queries (only those whose straight line is
blocked, drawn by a seeded numpy Generator): pairs of inspection points (4 per cage, 3.0 m from
the centre) and stations at constant depth (z = 0 and z = -2.5), planned in the planar slice
(``planar``) and in the 3-D box (``3d``: x/y box around the farm + 10 m, z in [-30, 0]), and pairs
at different depths (``3d-deep``: a station or inspection point at z = 0 to one at z = -5).

Conditions (see :mod:`aquachat.bench.paths`):

- OMPL runs to each CPU budget (``--budgets``, ms of the planner thread's CPU clock); ours runs
  its fixed schedules (default, 0/50/800 iterations after the first solution, and the paper's
  algorithm without tightening), CPU time measured the same way.
- OMPL's checkers: ``compiled-exact`` (numba point test + the exact segment test ours uses, one
  callback per edge; the main rows, named by the planner alone), ``compiled`` (numba point test,
  OMPL's discrete motion validator at 0.1 m) and ``python`` (pure-Python point test, 0.1 m: the
  old benchmark). The numba compile time is measured before the runs and printed separately.
- Simplification: OMPL's raw path and ``PathSimplifier.simplifyMax`` of it (its CPU time added to
  the row's); ours: the tree path and the shortcut + tightened path (both inside its time).
- Lengths are divided by a lower bound of the optimum (``aquachat.bench.paths.reference_length``):
  exact in the planar slice; in 3-D the smaller of the in-band and under-the-cage bounds, equal to
  the constant-depth optimum (an upper bound) where the "ref exact" column says so.
- A path that fails our exact segment test counts as unsolved.

Usage::

    python benchmarks/bench_rrt.py [--queries 50] [--budgets 5 10 20 50 100] [--seed 0]
                                   [--out out/bench_rrt] [--no-ompl]

Ratios theirs/ours are per query against ``ours`` (default schedule) measured in the same run.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np

from aquachat.bench.paths import (
    OUR_SCHEDULES,
    PlannerRun,
    Query,
    Reference,
    RowSummary,
    call_costs,
    compile_checkers,
    count_our_checks,
    make_queries,
    paired_ratio,
    paper_world,
    reference_length,
    run_ompl,
    run_ours,
    seed_ompl,
    summarise,
)

__all__ = [
    "Query",
    "main",
    "paper_world",
    "run_ompl",
    "run_ours",
    "run_benchmark",
]

SECTIONS = ("planar", "3d", "3d-deep")
OMPL_PLANNERS = ("RRTstar", "BITstar")


def _references(
    queries: Sequence[Query], cages: Sequence, runs: Sequence[PlannerRun]
) -> list[Reference]:
    """Lower/upper bounds per query; a valid path found by any planner lowers the upper bound."""
    refs = [reference_length(q, cages) for q in queries]
    best = [math.inf] * len(queries)
    for r in runs:
        if r.valid and r.length < best[r.query]:
            best[r.query] = r.length
    return [Reference(ref.lower, min(ref.upper, b)) for ref, b in zip(refs, best, strict=True)]


def run_benchmark(
    n_queries: int,
    budgets_ms: Sequence[float],
    rng: np.random.Generator,
    seed: int,
    ompl: bool = True,
    side_budget_ms: float = 20.0,
    call_samples: int = 2000,
) -> dict:
    """Every run of the comparison; ``side_budget_ms``: the budget of the ``compiled`` and
    ``python`` checker rows (the ``compiled-exact`` rows run at every budget); ``call_samples``:
    calls timed per checker (:func:`aquachat.bench.paths.call_costs`)."""
    cages, bounds = paper_world()
    compile_s = compile_checkers()
    queries = make_queries(bounds, n_queries, rng, cages=cages)
    runs = run_ours(queries, cages, rng, OUR_SCHEDULES)
    our_checks = count_our_checks(queries, cages, rng)
    costs: dict[str, float] = {}
    if ompl:
        seed_ompl(seed)
        for planner in OMPL_PLANNERS:
            for b in budgets_ms:
                runs += run_ompl(queries, cages, planner, b / 1e3, checker="compiled-exact")
            for checker in ("compiled", "python"):
                runs += run_ompl(queries, cages, planner, side_budget_ms / 1e3, checker=checker)
        costs = call_costs(cages, bounds, rng, call_samples)
    refs = _references(queries, cages, runs)
    return {"queries": queries, "runs": runs, "refs": refs, "compile_s": compile_s,
            "our_checks": our_checks, "call_costs": costs}


def _groups(runs: Sequence[PlannerRun], section: str) -> dict[tuple[str, float], list[PlannerRun]]:
    out: dict[tuple[str, float], list[PlannerRun]] = {}
    for r in runs:
        if r.section == section:
            key = (r.planner, -1.0 if math.isnan(r.budget_s) else r.budget_s * 1e3)
            out.setdefault(key, []).append(r)
    return out


def _print_section(section: str, res: dict) -> list[RowSummary]:
    runs, refs = res["runs"], res["refs"]
    lower = [r.lower for r in refs]
    upper = [r.upper for r in refs]
    sec_q = [i for i, q in enumerate(res["queries"]) if q.section == section]
    exact = sum(refs[i].kind == "exact" for i in sec_q)
    gap = np.array([refs[i].upper / refs[i].lower for i in sec_q])
    print(f"\n== {section}: {len(sec_q)} queries, reference exact for {exact}, bounds for "
          f"{len(sec_q) - exact} (upper/lower median {np.median(gap):.4f}, max {np.max(gap):.4f}; "
          f"upper: constant-depth optimum or the best valid path found); length / lower bound")
    groups = _groups(runs, section)
    ours = groups[("ours", -1.0)]
    head = (f"{'planner':24s} {'budget':>6s} {'solved':>6s} {'med':>7s} {'worst':>7s} "
            f"{'med/up':>7s} {'wst/up':>7s} {'raw med':>7s} {'cpu ms':>7s} {'simp ms':>7s} "
            f"{'checks':>7s} {'ptc':>6s} "
            f"{'len/ours':>8s} {'cpu/ours':>8s}")
    print(head)
    print("-" * len(head))
    rows = []
    for (name, budget), rs in groups.items():
        s = summarise(rs, lower, upper)
        rows.append(s)
        lr, cr = paired_ratio(rs, ours)
        btxt = "-" if budget < 0 else f"{budget:g}"
        print(f"{name:24s} {btxt:>6s} {s.solved:6.2f} {s.ratio_med:7.4f} {s.ratio_max:7.4f} "
              f"{s.upper_med:7.4f} {s.upper_max:7.4f} {s.raw_ratio_med:7.4f} {s.cpu_ms:7.2f} "
              f"{s.simplify_ms:7.2f} {s.checks:7.0f} "
              f"{s.ptc:6.0f} {lr:8.4f} {cr:8.2f}")
    return rows


def _within_budget(res: dict, budgets_ms: Sequence[float]) -> None:
    ours = [r for r in res["runs"] if r.planner == "ours"]
    print("\nours (default schedule) finished within the budget, fraction of queries:")
    for sec in SECTIONS:
        cpu = np.array([r.total_cpu_s for r in ours if r.section == sec]) * 1e3
        print(f"  {sec:8s} " + "  ".join(f"{b:g} ms {np.mean(cpu <= b):.2f}" for b in budgets_ms))


def _print_costs(res: dict) -> None:
    print(f"\nnumba compile of the OMPL checkers: {res['compile_s']:.2f} s CPU (before the runs)")
    oc = np.array(res["our_checks"])
    print(f"ours: segment tests per query median {np.median(oc):.0f}, max {np.max(oc):.0f}")
    if res["call_costs"]:
        print("CPU per validity call (us; OMPL's via SpaceInformation from Python, random 3-D "
              "points and segments):")
        for k, v in res["call_costs"].items():
            print(f"  {k:30s} {v * 1e6:8.3f}")


def _figure(rows: list[RowSummary], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(SECTIONS), figsize=(13, 7), sharex=True)
    for j, sec in enumerate(SECTIONS):
        sr = [r for r in rows if r.section == sec]
        curves: dict[str, list[RowSummary]] = {}
        for r in sr:
            key = r.planner
            if r.planner.startswith("ours") and r.planner != "ours paper":
                key = "ours (schedules: i0, i50, default, i800)"
            curves.setdefault(key, []).append(r)
        for name, rs in curves.items():
            rs = sorted(rs, key=lambda r: r.cpu_ms)
            x = [r.cpu_ms for r in rs]
            style = "o-" if len(rs) > 1 else "s"
            axes[0, j].plot(x, [r.ratio_med for r in rs], style, label=name)
            axes[1, j].plot(x, [r.ratio_max for r in rs], style, label=name)
        axes[0, j].set_title(sec)
        axes[1, j].set_xlabel("median CPU per query (ms, planning + simplification)")
        axes[1, j].set_xscale("log")
    axes[0, 0].set_ylabel("median length / lower bound")
    axes[1, 0].set_ylabel("worst length / lower bound (solved)")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    path = out / "length_vs_cpu.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _write_json(res: dict, rows: list[RowSummary], out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    path = out / "bench_rrt.json"
    doc = {
        "compile_s": res["compile_s"],
        "call_costs_s": res["call_costs"],
        "our_checks": res["our_checks"],
        "references": [{"lower": r.lower, "upper": r.upper, "kind": r.kind} for r in res["refs"]],
        "rows": [asdict(r) for r in rows],
        "runs": [asdict(r) for r in res["runs"]],
    }
    path.write_text(json.dumps(doc, indent=1, default=str), encoding="utf-8")
    return path


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--queries", type=int, default=50, help="blocked queries per section")
    ap.add_argument("--budgets", type=float, nargs="+", default=[5.0, 10.0, 20.0, 50.0, 100.0],
                    help="OMPL CPU budgets (ms)")
    ap.add_argument("--side-budget", type=float, default=20.0,
                    help="budget (ms) of the compiled/python discrete-checker rows")
    ap.add_argument("--call-samples", type=int, default=2000,
                    help="points/segments timed per validity checker")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("out/bench_rrt"))
    ap.add_argument("--no-ompl", action="store_true")
    args = ap.parse_args(argv)
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        import ompl  # noqa: F401
        have_ompl = not args.no_ompl
    except ImportError:
        print("ompl not installed: OMPL rows skipped")
        have_ompl = False
    res = run_benchmark(args.queries, args.budgets, np.random.default_rng(args.seed), args.seed,
                        ompl=have_ompl, side_budget_ms=args.side_budget,
                        call_samples=args.call_samples)
    print(f"{len(res['queries'])} queries (straight line blocked), seed {args.seed}; "
          f"budgets {args.budgets} ms CPU")
    rows: list[RowSummary] = []
    for sec in SECTIONS:
        rows += _print_section(sec, res)
    _within_budget(res, args.budgets)
    _print_costs(res)
    fig = _figure(rows, args.out)
    js = _write_json(res, rows, args.out)
    print(f"\nfigure {fig}; runs {js}; whole benchmark {time.perf_counter() - t0:.0f} s wall, "
          f"{time.process_time() - c0:.0f} s CPU")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
