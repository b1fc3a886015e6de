"""Benchmark: the paper's final-plan mission, simulated time against wall time (one core).

Mission: ``paper-final`` (CASES.md "Final-plan execution"), the paper's MAS plan -- ROV1 (healthy)
cage_5, cage_4, cage_1 -> docking_station_1; ROV2 (thrusters 2 and 5 failed) cage_2, cage_3 ->
docking_station_2 -- with the paper's helix (0.5 m pitch, 0.25 m/s, ~754 s per cage), 50 Hz
control, RK4 at 100 Hz. Target: >= 500x real time.

Rows (all measured in this run, same machine):

- ``bare simulate``: the vehicle layer's :func:`aquachat.vehicle.sim.simulate` flying the same
  helices back to back (no paths, no executor logic, no telemetry, no battery): the baseline loop.
- ``executor, detection=known``: the full executor without the telemetry + fault detector.
- ``executor, telemetry every k``: the default executor (k = 1: ESC telemetry and the detector at
  the 50 Hz control rate), and k = 2 (25 Hz).

The ratio column is simulated seconds per wall-clock second; "vs bare" compares with the bare
loop's time per vehicle-step. Then the RRT* paths of the mission: raw and shortened lengths
against the straight-line distance (a lower bound) and, for legs at one depth, the exact shortest
path (:func:`aquachat.guidance.shortest.shortest_path`). RRT* against OMPL: see
``benchmarks/bench_rrt.py``.

Usage::

    python benchmarks/bench_mission.py [--seed 0] [--repeat 1] [--quick]
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace

import numpy as np

from aquachat.bench.cases import paper_final_plan
from aquachat.guidance.geometry import obstacles_from_scenario
from aquachat.guidance.helix import HelixTrajectory
from aquachat.guidance.shortest import shortest_path
from aquachat.guidance.trajectory import SequenceTrajectory
from aquachat.mission.executor import MissionConfig, MissionResult, run_mission
from aquachat.planning.plan import MoveTo, Plan
from aquachat.planning.validator import validate_plan
from aquachat.vehicle.sim import VehicleSpec, simulate
from aquachat.vehicle.thrusters import ThrusterFault
from aquachat.world import Scenario


def bare_baseline(
    world: Scenario, plan: Plan, cfg: MissionConfig
) -> tuple[float, float, float, int]:
    """simulate() of as many helices per ROV as its plan has, flown back to back around its
    first cage (alternating directions: a whole number of turns makes them continuous);
    returns (sim s, wall s, CPU s, vehicle-steps)."""
    specs = []
    for rov_id, rp in plan.items():
        parts = []
        first = next(a for a in rp.actions if isinstance(a, MoveTo))
        c = world.cage_by_id[first.target]
        for k in range(len(rp.inspected)):
            parts.append(HelixTrajectory(
                center=(c.x, c.y), radius=3.0, z_top=c.net_top, z_bottom=c.net_bottom,
                pitch=cfg.helix_pitch, speed=cfg.helix_speed,
                direction="top-to-bottom" if k % 2 == 0 else "bottom-to-top",
                theta0=math.atan2(first.y - c.y, first.x - c.x)))
        rov = world.rov_by_id[rov_id]
        faults = tuple(ThrusterFault(t, 0.0, 0.0) for t in rov.failed_thrusters)
        specs.append(VehicleSpec(SequenceTrajectory(parts), faults=faults))
    duration = max(s.trajectory.duration for s in specs)
    simulate(specs, 5.0, dt=cfg.dt)  # compile / warm up
    t0, c0 = time.perf_counter(), time.process_time()
    simulate(specs, duration, dt=cfg.dt, record_every=cfg.record_every)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return duration, wall, cpu, len(specs) * int(round(duration / cfg.dt))


def vehicle_steps(r: MissionResult, dt: float) -> int:
    """Vehicle-steps that were actively controlled (parked ROVs excluded)."""
    n = 0
    for o in r.rovs.values():
        done = [e.t for e in r.events_of("done", o.rov)]
        n += int(round((done[-1] if done else r.sim_time_s) / dt))
    return n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=1, help="runs per row (best time kept)")
    ap.add_argument("--quick", action="store_true", help="shortened helices (MissionConfig.quick)")
    args = ap.parse_args()

    world, plan = paper_final_plan()
    assert validate_plan(plan, world).valid
    base_cfg = MissionConfig.quick() if args.quick else MissionConfig()

    # warm-up (numba caches, imports) on a short run
    run_mission(world, plan, rng=np.random.default_rng(args.seed),
                config=MissionConfig.quick(max_time_s=60.0))

    sim_b, wall_b, cpu_b, steps_b = bare_baseline(world, plan, base_cfg)
    us_b = 1e6 * cpu_b / steps_b
    print(f"{'row':32s} {'sim s':>7s} {'wall s':>7s} {'CPU s':>7s} {'sim/wall':>9s} "
          f"{'sim/CPU':>8s} {'us/veh-step':>11s} {'vs bare':>7s}  ok")
    print(f"{'bare simulate (helices only)':32s} {sim_b:7.1f} {wall_b:7.2f} {cpu_b:7.2f} "
          f"{sim_b / wall_b:8.0f}x {sim_b / cpu_b:7.0f}x {us_b:11.1f} {1.0:7.2f}")
    rows = [
        ("executor, detection=known", {"detection": "known"}),
        ("executor, telemetry every step", {"telemetry_every": 1}),
        ("executor, telemetry every 2nd", {"telemetry_every": 2}),
    ]
    last: MissionResult | None = None
    for name, kw in rows:
        cfg = replace(base_cfg, **kw)
        best: tuple[float, MissionResult] | None = None
        for _ in range(max(1, args.repeat)):
            c0 = time.process_time()
            r = run_mission(world, plan, rng=np.random.default_rng(args.seed), config=cfg)
            cpu = time.process_time() - c0  # includes the metrics at the end (~0.1 s)
            if best is None or cpu < best[0]:
                best = (cpu, r)
        assert best is not None
        cpu, r = best
        us = 1e6 * cpu / vehicle_steps(r, cfg.dt)
        ok = "yes" if r.success and not r.events_of("fault_detected") else "NO"
        print(f"{name:32s} {r.sim_time_s:7.1f} {r.wall_time_s:7.2f} {cpu:7.2f} "
              f"{r.real_time_factor:8.0f}x {r.sim_time_s / cpu:7.0f}x {us:11.1f} "
              f"{us / us_b:7.2f}  {ok}")
        last = r
    print("target: >= 500x real time on one core for the default executor (telemetry every "
          "step); sim/CPU is the one-core figure on a shared machine")

    assert last is not None
    obstacles = obstacles_from_scenario(world)
    print()
    print(f"{'ROV':5s} {'target':18s} {'straight':>9s} {'exact':>8s} {'raw':>8s} {'short':>8s} "
          f"{'short/exact':>11s}")
    for p in last.paths:
        a, b = p.shortened[0], p.shortened[-1]
        straight = float(np.linalg.norm(b - a))
        exact = math.nan
        if abs(a[2] - b[2]) < 1e-9:
            exact = shortest_path(a, b, obstacles).length
        ratio = p.length_m / exact if math.isfinite(exact) else math.nan
        print(f"{p.rov:5s} {p.target:18s} {straight:9.2f} {exact:8.2f} {p.raw_length_m:8.2f} "
              f"{p.length_m:8.2f} {ratio:11.4f}")


if __name__ == "__main__":
    main()
