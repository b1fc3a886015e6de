"""Benchmark: fault safety on ``paper-final`` over seeded random fault schedules (issue 10).

Run ``.venv/bin/python benchmarks/bench_fault_safety.py --seeds 50 [--seed 0] [--quick]
[--scenario paper-final] [--max-faults 2] [--json rows.json]``.

Each case draws a schedule of 1..``--max-faults`` thruster faults (random ROV, thruster, onset
inside the plan's estimated span, failure or degradation to 0.2-0.8) from a child of
``numpy.random.default_rng(--seed)`` (:func:`aquachat.bench.safety.random_fault_schedule`) and
flies the world's exact plan under it with the exact replanner and the failsafe. Printed per case:
the faults, net collisions, least clearance to a net, least ROV-ROV separation (when the executor
measures it), separation violations, ROV contacts, each ROV's end (docked at a station or
stranded with the reason), the mission's success; then counts, medians and the worst case.
The default mission settings take about 15 s of wall time per case (``--quick``: a few s).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from aquachat.bench.safety import SafetyRow, run_safety_benchmark, summarize
from aquachat.mission.config import MissionConfig
from aquachat.world import builtin_scenario

__all__ = ["format_row", "main"]


def format_row(row: SafetyRow) -> str:
    """One table line."""
    sep = "n/a" if row.min_separation_m is None else f"{row.min_separation_m:6.2f}"
    viol = "-" if row.separation_violations is None else str(row.separation_violations)
    ends = "; ".join(f"{r}: {s}" for r, s in row.status.items())
    return (f"{row.case:>4}  {', '.join(row.faults):<34} {row.net_collisions:>3} "
            f"{row.min_clearance_m:7.3f} {sep:>6} {viol:>4} {row.rov_contacts:>3}  "
            f"{'yes' if row.safe else 'NO':<4} {'yes' if row.success else 'no':<4} "
            f"{row.wall_time_s:5.1f}  {ends}")


def main(argv: list[str] | None = None) -> int:
    """Entry point (see the module docstring); exit status 1 when a case is not safe."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=50, help="number of fault schedules")
    ap.add_argument("--seed", type=int, default=0, help="seed of the master generator")
    ap.add_argument("--scenario", default="paper-final")
    ap.add_argument("--max-faults", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="MissionConfig.quick() (short helices)")
    ap.add_argument("--json", default=None, help="write the rows and the summary to this file")
    args = ap.parse_args(argv)

    world = builtin_scenario(args.scenario)
    cfg = MissionConfig.quick() if args.quick else MissionConfig()
    print(f"# fault safety: {args.scenario}, {args.seeds} schedules, seed {args.seed}, "
          f"{'quick' if args.quick else 'default'} settings")
    print(f"{'case':>4}  {'faults':<34} {'net':>3} {'clear_m':>7} {'sep_m':>6} {'viol':>4} "
          f"{'ROV':>3}  {'safe':<4} {'ok':<4} {'wall':>5}  ends")
    t0 = time.perf_counter()
    rows = run_safety_benchmark(world, args.seeds, np.random.default_rng(args.seed), cfg,
                                max_faults=args.max_faults,
                                progress=lambda r: print(format_row(r), flush=True))
    summary = summarize(rows)
    print(f"\n## summary ({time.perf_counter() - t0:.0f} s wall)")
    for line in summary.lines():
        print("  " + line)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"rows": [r.to_dict() for r in rows], "summary": summary.__dict__}, fh,
                      indent=1, default=str)
    return 0 if summary.n_safe == summary.n else 1


if __name__ == "__main__":
    sys.exit(main())
