"""``aquachat bench fleet``: mission speed with N ROVs, warm and compiled (issue 14).

For each fleet size N, :func:`fleet_scenario` builds a farm of N cages on a square grid of
``spacing`` m, the N ROVs in a row ``spacing / 2`` m south of the first cage row (at least 4 m
apart), and ``ceil(N / 2)`` docking stations further south. :func:`fleet_intent` gives every ROV
one cage (left to right), so every vehicle works and the simulated work per vehicle is the same
for every N (an "inspect all" plan of least distance leaves most of a large fleet docked). The
exact planner plans it (route, direction, standoff point and final station), the executor flies
it, and :func:`fleet_record` reports the executor's timed loop: simulated
seconds, wall seconds and their ratio, the real-time factor.

Compilation is kept out of those figures: the process warms the kernels up first
(:func:`aquachat.mission.warmup.warm_up_kernels`, reported as ``startup_s``), and
:func:`measure_compile_s` measures what a first run after install pays: the warm-up in a fresh
interpreter with an empty ``NUMBA_CACHE_DIR`` minus the same in a fresh interpreter with that
cache filled.

The executor flies ideal conditions batched (:mod:`aquachat.mission.batch`: every vehicle's
control, detection and plant step in compiled calls between Python events); ``batched=False``
flies the per-vehicle path of the same arithmetic, the baseline of
``benchmarks/bench_fleet.py``.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from aquachat.mission.config import MissionConfig
from aquachat.mission.warmup import warm_up_kernels
from aquachat.planning.exact import plan_exact
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.world.models import Scenario

__all__ = ["DEFAULT_FLEET_SIZES", "fleet_intent", "fleet_record", "fleet_records",
           "fleet_scenario", "measure_compile_s"]

#: The fleet sizes of the issue's targets.
DEFAULT_FLEET_SIZES: tuple[int, ...] = (2, 6, 20)

_WARM_UP_SNIPPET = ("from aquachat.mission.warmup import warm_up_kernels; "
                    "print(warm_up_kernels())")


def fleet_scenario(n_rovs: int, *, spacing: float = 20.0, row_gap: float = 4.0) -> Scenario:
    """The N-ROV, N-cage farm of the module docstring (deterministic; no randomness).

    Parameters
    ----------
    n_rovs : int
        ROVs (and cages), >= 1.
    spacing : float
        Distance between neighbouring cage centres (m), >= 16.
    row_gap : float
        Least distance between neighbouring ROV starts (m).

    Returns
    -------
    Scenario
        Passes the world's geometry checks (:mod:`aquachat.world.checks`).
    """
    if int(n_rovs) != n_rovs or n_rovs < 1:
        raise ValueError(f"n_rovs = {n_rovs!r}: must be an integer >= 1")
    if not spacing >= 16.0:
        raise ValueError(f"spacing = {spacing!r} m: must be >= 16 m")
    side = math.ceil(math.sqrt(n_rovs))
    cages = [{"id": f"cage_{i + 1}", "x": spacing * (i % side), "y": spacing * (i // side)}
             for i in range(n_rovs)]
    width = max(spacing * (side - 1), row_gap * (n_rovs - 1))
    step = width / (n_rovs - 1) if n_rovs > 1 else 0.0
    rovs = [{"id": f"ROV{i + 1}", "position": [i * step, -spacing / 2.0, -1.0], "battery": 100.0}
            for i in range(n_rovs)]
    n_stations = math.ceil(n_rovs / 2)
    stations = [{"id": f"docking_station_{k + 1}",
                 "x": width * (k + 0.5) / n_stations, "y": -spacing}
                for k in range(n_stations)]
    return Scenario.model_validate({"id": f"fleet-{n_rovs}", "cages": cages,
                                    "docking_stations": stations, "rovs": rovs})


def fleet_intent(world: Scenario) -> MissionIntent:
    """Every cage, one per ROV: ROVs from west to east get the cages in column order (x, then
    y); exclusive assignments, so no ROV idles while another inspects several."""
    rovs = sorted(world.rovs, key=lambda r: (r.position[0], r.id))
    cages = sorted(world.cages, key=lambda c: (c.x, c.y, c.id))
    pairs = tuple(Assignment(rov=r.id, cages=(c.id,)) for r, c in zip(rovs, cages, strict=False))
    return MissionIntent(cages=tuple(c.id for c in world.cages), assignments=pairs,
                         text="Each ROV inspects one cage.")


def measure_compile_s(timeout_s: float = 600.0) -> float:
    """Seconds a first run after install spends compiling the mission kernels (s).

    Two fresh interpreters run the warm-up against one new, empty ``NUMBA_CACHE_DIR``: the
    first compiles and writes the cache, the second loads it; the difference is the compile
    time (both also pay the same short warm-up flight).
    """
    with tempfile.TemporaryDirectory(prefix="aquachat-numba-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        times = []
        for _ in range(2):
            out = subprocess.run([sys.executable, "-c", _WARM_UP_SNIPPET], env=env, check=True,
                                 capture_output=True, text=True, timeout=timeout_s)
            times.append(float(out.stdout.strip().splitlines()[-1]))
    return max(times[0] - times[1], 0.0)


def fleet_record(n_rovs: int, *, config: MissionConfig | None = None, seed: int = 0,
                 time_limit_s: float = 10.0, compile_s: float | None = None,
                 batched: bool = True) -> dict[str, Any]:
    """Plan and fly the N-ROV farm once; the record of the module docstring.

    Parameters
    ----------
    n_rovs : int
        Fleet size.
    config : MissionConfig, optional
        Executor settings (default: the paper's helix; :meth:`MissionConfig.quick` is 5x
        shorter).
    seed : int
        Seed of the run's generator (RRT*).
    time_limit_s : float
        Planner time limit (s).
    compile_s : float, optional
        The compile time measured by :func:`measure_compile_s`, copied into the record.
    batched : bool
        Fly the batched fleet step (default) or, False, the per-vehicle path (the baseline).

    Returns
    -------
    dict
        ``{"rovs", "cages", "realtime_factor", "compile_s", "startup_s", "wall_s", "cpu_s",
        "sim_s", "plan_s", "rovs_inspecting", "success", "failure", "min_separation_m"}`` (seconds;
        ``wall_s`` is the executor's timed loop, ``cpu_s`` this process's CPU time over the
        whole ``run_mission`` call (a figure less moved by other load on a shared machine),
        ``startup_s`` this process's warm-up, 0 once warm).
    """
    from aquachat.mission import executor

    cfg = config or MissionConfig()
    startup_s = warm_up_kernels(cfg)
    world = fleet_scenario(n_rovs)
    intent = fleet_intent(world)
    planned = plan_exact(world, intent, time_limit_s=time_limit_s)
    saved = executor._Executor.batched
    executor._Executor.batched = batched
    try:
        cpu0 = time.process_time()
        result = executor.run_mission(world, planned.plan, intent=intent,
                                      rng=np.random.default_rng(seed), config=cfg)
        cpu_s = time.process_time() - cpu0
    finally:
        executor._Executor.batched = saved
    sep = result.separation.to_dict() if result.separation is not None else {}
    busy = sum(1 for o in result.rovs.values() if o.cages_inspected)
    return {"rovs": n_rovs, "cages": len(world.cages),
            "realtime_factor": float(result.real_time_factor),
            "compile_s": None if compile_s is None else float(compile_s),
            "startup_s": float(startup_s), "wall_s": float(result.wall_time_s),
            "cpu_s": float(cpu_s),
            "sim_s": float(result.sim_time_s), "plan_s": float(planned.wall_time_s),
            "rovs_inspecting": busy,
            "success": bool(result.success), "failure": result.failure,
            "min_separation_m": sep.get("min_separation_m")}


def fleet_records(sizes: Sequence[int] = DEFAULT_FLEET_SIZES, *, quick: bool = False,
                  measure_compile: bool = True, seed: int = 0,
                  time_limit_s: float = 10.0) -> list[dict[str, Any]]:
    """:func:`fleet_record` for each fleet size, with one compile measurement for all.

    Parameters
    ----------
    sizes : sequence of int
        Fleet sizes.
    quick : bool
        Fly :meth:`MissionConfig.quick` helices (5x shorter missions).
    measure_compile : bool
        Run :func:`measure_compile_s` first (two fresh interpreters; a cold one compiles for
        tens of seconds); ``compile_s`` is None without it.
    seed, time_limit_s :
        As :func:`fleet_record`.
    """
    compile_s = measure_compile_s() if measure_compile else None
    cfg = MissionConfig.quick() if quick else MissionConfig()
    return [fleet_record(n, config=cfg, seed=seed, time_limit_s=time_limit_s,
                         compile_s=compile_s) for n in sizes]
