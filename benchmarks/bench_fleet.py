"""Benchmark: the batched fleet step against the per-vehicle path, in one process (issue 14).

For each fleet size the farm of :mod:`aquachat.bench.fleet` (one cage per ROV, exact plan,
ideal conditions, seed 0) is flown ``--repeat`` times by each path, alternating (per-vehicle,
batched, per-vehicle, ...) so that both see the same load on a shared machine. Printed per run:
simulated s, the executor's timed loop (wall s) and its real-time factor, the process CPU time of
``run_mission`` and simulated s per CPU s (less moved by other jobs), the 1-minute load average;
then per size the best of each path and their ratio. The batched runs must equal the
per-vehicle ones (``tests/mission/test_batch.py`` checks it bit for bit); this script checks
the simulated time and success agree.

Usage::

    python benchmarks/bench_fleet.py [--rovs 2,6,20] [--repeat 2] [--quick] [--compile]
"""

from __future__ import annotations

import argparse
import os

from aquachat.bench.fleet import fleet_record, measure_compile_s
from aquachat.mission.config import MissionConfig
from aquachat.mission.warmup import warm_up_kernels


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rovs", default="2,6,20", help="fleet sizes, comma-separated")
    ap.add_argument("--repeat", type=int, default=2, help="runs per path and size")
    ap.add_argument("--quick", action="store_true", help="MissionConfig.quick() helices")
    ap.add_argument("--compile", action="store_true",
                    help="measure compile_s first (two fresh interpreters, one compiling)")
    args = ap.parse_args()
    sizes = [int(x) for x in args.rovs.split(",") if x.strip()]
    cfg = MissionConfig.quick() if args.quick else MissionConfig()
    if args.compile:
        print(f"compile_s {measure_compile_s():.1f} (load {os.getloadavg()[0]:.1f})")
    print(f"warm-up {warm_up_kernels(cfg):.1f} s")
    print(f"{'rovs':>4} {'path':>11} {'sim s':>7} {'wall s':>7} {'rtf':>6} {'cpu s':>7} "
          f"{'sim/cpu':>7} {'load':>5}")
    for n in sizes:
        best: dict[bool, tuple[float, float]] = {}
        sims: set[tuple[float, bool]] = set()
        for _ in range(args.repeat):
            for batched in (False, True):
                load = os.getloadavg()[0]
                r = fleet_record(n, config=cfg, batched=batched)
                sims.add((round(r["sim_s"], 6), r["success"]))
                path = "batched" if batched else "per-vehicle"
                print(f"{n:>4} {path:>11} {r['sim_s']:>7.1f} {r['wall_s']:>7.2f} "
                      f"{r['realtime_factor']:>6.0f} {r['cpu_s']:>7.2f} "
                      f"{r['sim_s'] / r['cpu_s']:>7.0f} {load:>5.1f}", flush=True)
                rtf, per_cpu = best.get(batched, (0.0, 0.0))
                best[batched] = (max(rtf, r["realtime_factor"]),
                                 max(per_cpu, r["sim_s"] / r["cpu_s"]))
        if len(sims) != 1:
            raise SystemExit(f"{n} ROVs: the two paths disagree: {sorted(sims)}")
        (old_rtf, old_cpu), (new_rtf, new_cpu) = best[False], best[True]
        print(f"{n:>4} best: per-vehicle {old_rtf:.0f}x, batched {new_rtf:.0f}x real time "
              f"(x{new_rtf / old_rtf:.2f}); sim/cpu {old_cpu:.0f} -> {new_cpu:.0f} "
              f"(x{new_cpu / old_cpu:.2f})", flush=True)


if __name__ == "__main__":
    main()
