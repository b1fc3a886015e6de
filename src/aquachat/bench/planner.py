"""``aquachat bench planner``: the exact planner over its benchmark instances, one record per
instance with the objective's value, proven lower bound, gap and time (issue 14).

Instances (:func:`planner_instances`): the CASES.md planning cases
(:data:`aquachat.bench.cases.PLANNING_CASES`, their intents), random 3 x 6 x 2 and 2 x 7 x 2
worlds (ROVs x cages x stations; :func:`~aquachat.planning.exact.instances.random_instance`,
seeds ``0 .. seeds - 1``) and the 10 x 50 x 4 world of ``benchmarks/bench_planner.py``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

from aquachat.planning.exact import plan_exact
from aquachat.planning.exact.instances import benchmark_worlds
from aquachat.planning.exact.objective import DEFAULT_OBJECTIVE
from aquachat.planning.intent import MissionIntent
from aquachat.world.models import Scenario

__all__ = ["PlannerInstance", "planner_instances", "planner_record", "planner_records"]


@dataclass(frozen=True)
class PlannerInstance:
    """One benchmark instance: id, world and intent."""

    id: str
    scenario: Scenario
    intent: MissionIntent


def planner_instances(seeds: int = 3, large: bool = True, large_seed: int = 2026,
                      cases: bool = True) -> list[PlannerInstance]:
    """The instances of the module docstring."""
    from aquachat.bench.cases import PLANNING_CASES

    out = []
    if cases:
        for cid, case in PLANNING_CASES.items():
            sc = case.scenario()
            out.append(PlannerInstance(cid, sc, case.intent(sc)))
    for (nr, nc, ns), seed, sc in benchmark_worlds(range(seeds), large_seed if large else None):
        out.append(PlannerInstance(f"random-{nr}x{nc}x{ns}-s{seed}", sc,
                                   MissionIntent.inspect_all(sc)))
    return out


def planner_record(inst: PlannerInstance, objective: str = DEFAULT_OBJECTIVE,
                   time_limit_s: float = 10.0) -> dict[str, object]:
    """``{"id", "rovs", "cages", "stations", "objective", "value", "lower_bound", "gap",
    "time_s", "optimal"}`` of one instance (value and bound in the objective's unit: m, s or
    Wh; ``gap`` a fraction; ``time_s`` the wall time of :func:`plan_exact`), plus ``"unit"``,
    ``"method"``, ``"optimal_at"``: ``{"standoff_m": 3.0}``, where ``optimal`` and the bound
    hold (the nominal standoff; the validator's tolerance band around it is not covered), and
    ``"makespan_tolerance_s"``: the planner's default tolerance the exact mode applied (then
    ``optimal`` means the least makespan proven and the least travel within the tolerance of
    it, and ``gap`` may be up to the tolerance over the value; 0 in the heuristic mode)."""
    t0 = time.perf_counter()
    res = plan_exact(inst.scenario, inst.intent, time_limit_s=time_limit_s, objective=objective)
    wall = time.perf_counter() - t0
    return {"id": inst.id, "rovs": len(inst.scenario.rovs), "cages": len(inst.intent.cages),
            "stations": len(inst.scenario.docking_stations), "objective": res.objective,
            "value": round(res.objective_value, 6),
            "lower_bound": round(res.objective_lower_bound, 6),
            "gap": round(res.objective_gap, 6), "time_s": round(wall, 4),
            "optimal": bool(res.optimal), "unit": res.objective_unit, "method": res.method,
            "optimal_at": res.optimal_at,
            "makespan_tolerance_s": round(res.makespan_tolerance_s, 6)}


def planner_records(instances: Sequence[PlannerInstance], objectives: Sequence[str],
                    time_limit_s: float = 10.0) -> list[dict[str, object]]:
    """:func:`planner_record` of every instance for every objective, instance-major."""
    return [planner_record(inst, obj, time_limit_s) for inst in instances for obj in objectives]
