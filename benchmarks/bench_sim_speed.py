"""Simulation speed: simulated seconds per wall second, one and several vehicles, one core.

Runs the control benchmark's helix (50 Hz cascaded PID + exact allocation + RK4 with 2 sub-steps
of rigid body and thruster lag) and prints the real-time factor per vehicle, for one vehicle and
for batches (one batched plant step per control step), against a baseline measured in the same run:
the same vehicles simulated one ``simulate`` call at a time. Target: >= 1000x real time per
vehicle.

    python benchmarks/bench_sim_speed.py [--seconds 300] [--vehicles 1 2 4 8]
"""

from __future__ import annotations

import argparse
import os
import time

from aquachat.bench.control import control_helix
from aquachat.vehicle.sim import VehicleSpec, simulate
from aquachat.vehicle.thrusters import ThrusterFault

__all__ = ["main"]


def _specs(n: int) -> list[VehicleSpec]:
    faults = [(), (2,), (2, 5), (2, 4, 5)]
    return [
        VehicleSpec(control_helix(), faults=tuple(ThrusterFault(i) for i in faults[k % 4]))
        for k in range(n)
    ]


def _time(fn, repeat: int = 3) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=300.0, help="simulated seconds per run")
    ap.add_argument("--vehicles", type=int, nargs="+", default=[1, 2, 4, 8])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core
    simulate(_specs(1), duration=1.0)  # compile / load the numba cache
    sim_s = args.seconds
    print(f"control 50 Hz, RK4 2 sub-steps, {sim_s:.0f} simulated s per run, best of {args.repeat}")
    print(f"{'vehicles':>8} {'batched x RT/veh':>17} {'looped x RT/veh':>16} {'batch/loop':>11}")
    for n in args.vehicles:
        specs = _specs(n)
        t_batch = _time(lambda s=specs: simulate(s, duration=sim_s), args.repeat)
        t_loop = _time(lambda s=specs: [simulate([v], duration=sim_s) for v in s], args.repeat)
        rt_b = sim_s * n / t_batch
        rt_l = sim_s * n / t_loop
        print(f"{n:>8d} {rt_b:>17.0f} {rt_l:>16.0f} {rt_b / rt_l:>11.2f}")
    print("target: >= 1000x real time per vehicle")


if __name__ == "__main__":
    main()
