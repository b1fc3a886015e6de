"""Fault-safety benchmark: seeded random thruster-fault schedules flown on one world.

Issue 10 asks that, whatever fault comes, no ROV touches a net or another ROV and every ROV ends
docked or is reported stranded with a reason. :func:`random_fault_schedule` draws one schedule
(a random ROV, thruster, onset inside the plan's estimated span, and fail or degrade) from a
passed-in :class:`numpy.random.Generator`; :func:`run_safety_case` flies the world's exact plan
under it (:func:`aquachat.mission.executor.run_mission`, the exact replanner) and measures one
:class:`SafetyRow`; :func:`run_safety_benchmark` does ``n`` cases, each with its own child
generator (schedule and mission), and :func:`summarize` gives the medians and the worst case.
``benchmarks/bench_fault_safety.py`` prints the table.

Per case
--------
- ``net_collisions``: ROVs whose recorded clearance to a net fell below the body radius
  (:attr:`~aquachat.mission.metrics.MissionMetrics.n_collisions`);
- ``min_clearance_m``: least clearance of any ROV to any net, m;
- ``min_separation_m``, ``separation_violations``: least ROV-ROV centre distance and the episodes
  under the set minimum, from ``summary.json`` when the executor measures them
  (``min_separation_m``, ``separation_violations``; None otherwise);
- ``rov_contacts``: ``collision`` events between two ROVs (centres closer than two body radii);
- per ROV ``docked at <station>`` or ``stranded: <why>``; ``accounted`` is True when every ROV
  is docked or stranded with a non-empty reason;
- ``safe``: no net collision, no ROV contact, no separation violation, every ROV accounted;
  ``success``: the mission's own verdict (every cage inspected too).
"""

from __future__ import annotations

import math
import re
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from aquachat.mission.config import MissionConfig
from aquachat.mission.executor import run_mission
from aquachat.mission.faults import FaultSpec
from aquachat.mission.results import MissionResult, mission_summary
from aquachat.mission.sequencing import estimate_duration
from aquachat.planning.exact import plan_exact
from aquachat.planning.plan import Plan
from aquachat.vehicle.thruster_config import N_THRUSTERS
from aquachat.world.models import Scenario

__all__ = [
    "SafetyRow",
    "SafetySummary",
    "plan_span_s",
    "random_fault_schedule",
    "run_safety_benchmark",
    "run_safety_case",
    "summarize",
]

FAIL_PROBABILITY: float = 0.5
"""Chance that a drawn fault is a failure (health 0); otherwise a degradation."""
DEGRADE_RANGE: tuple[float, float] = (0.2, 0.8)
"""Health of a drawn degradation: uniform in this range, rounded to 0.05."""


def plan_span_s(scenario: Scenario, plan: Plan, config: MissionConfig) -> float:
    """The plan's estimated duration (longest ROV, straight legs and helices), s."""
    return max(
        (estimate_duration(scenario, np.array(r.position, dtype=float),
                           plan[r.id].actions if r.id in plan.rovs else (), config)
         for r in scenario.rovs),
        default=0.0,
    )


def random_fault_schedule(
    scenario: Scenario,
    rng: np.random.Generator,
    span_s: float,
    max_faults: int = 2,
) -> tuple[FaultSpec, ...]:
    """One random schedule of 1..``max_faults`` faults.

    Each fault: a random ROV, a random thruster that is still working for it (not declared
    faulty by the scenario, not drawn before), an onset uniform in ``[0, span_s)`` rounded to
    0.1 s, a failure with probability :data:`FAIL_PROBABILITY` else a degradation with health
    uniform in :data:`DEGRADE_RANGE` (rounded to 0.05).

    Parameters
    ----------
    scenario : Scenario
    rng : numpy.random.Generator
        The only source of randomness.
    span_s : float
        Onsets are drawn in ``[0, span_s)``, s (the plan's estimated duration).
    max_faults : int
        Most faults in one schedule (>= 1).
    """
    if max_faults < 1:
        raise ValueError(f"max_faults = {max_faults!r} must be >= 1")
    if not math.isfinite(span_s) or span_s <= 0.0:
        raise ValueError(f"span_s = {span_s!r} must be finite and > 0 s")
    n = int(rng.integers(1, max_faults + 1))
    taken = {(r.id, t) for r in scenario.rovs for t in r.faulty_thrusters}
    out: list[FaultSpec] = []
    for _ in range(n):
        rov = scenario.rovs[int(rng.integers(len(scenario.rovs)))].id
        free = [t for t in range(1, N_THRUSTERS + 1) if (rov, t) not in taken]
        if not free:
            continue
        thruster = free[int(rng.integers(len(free)))]
        taken.add((rov, thruster))
        at = round(float(rng.uniform(0.0, span_s)), 1)
        if rng.random() < FAIL_PROBABILITY:
            health = 0.0
        else:
            health = round(float(rng.uniform(*DEGRADE_RANGE)) * 20.0) / 20.0
        out.append(FaultSpec(rov, thruster, at, health))
    return tuple(sorted(out, key=lambda f: (f.at_s, f.rov, f.thruster)))


@dataclass(frozen=True)
class SafetyRow:
    """One case of the benchmark (see the module docstring)."""

    case: int
    faults: tuple[str, ...]
    success: bool
    failure: str | None
    net_collisions: int
    min_clearance_m: float
    min_separation_m: float | None
    separation_violations: int | None
    rov_contacts: int
    status: dict[str, str]
    accounted: bool
    failsafe: bool
    sim_time_s: float
    wall_time_s: float

    @property
    def safe(self) -> bool:
        """No net collision, no ROV contact, no separation violation, every ROV accounted."""
        return (self.net_collisions == 0 and self.rov_contacts == 0
                and not self.separation_violations and self.accounted)

    @property
    def n_stranded(self) -> int:
        """ROVs stranded."""
        return sum(s.startswith("stranded") for s in self.status.values())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "case": self.case, "faults": list(self.faults), "success": self.success,
            "failure": self.failure, "safe": self.safe, "net_collisions": self.net_collisions,
            "min_clearance_m": self.min_clearance_m, "min_separation_m": self.min_separation_m,
            "separation_violations": self.separation_violations,
            "rov_contacts": self.rov_contacts, "status": dict(self.status),
            "accounted": self.accounted, "failsafe": self.failsafe,
            "sim_time_s": self.sim_time_s, "wall_time_s": self.wall_time_s,
        }


def _row(case: int, faults: Sequence[FaultSpec], result: MissionResult,
         wall: float) -> SafetyRow:
    summary = mission_summary(result)
    metrics = result.metrics
    sep = summary.get("min_separation_m")
    violations = summary.get("separation_violations")
    status = {r: o.status_text() for r, o in result.rovs.items()}
    accounted = all(o.docked or (o.status == "stranded" and bool(o.reason))
                    for o in result.rovs.values())
    contacts = sum(1 for e in result.events_of("collision") if "other" in e.data)
    return SafetyRow(
        case=case,
        faults=tuple(f.to_text() for f in faults),
        success=result.success,
        failure=result.failure,
        net_collisions=0 if metrics is None else int(metrics.n_collisions),
        min_clearance_m=float(result.min_clearance_m),
        min_separation_m=None if sep is None else float(sep),
        separation_violations=None if violations is None else len(violations),
        rov_contacts=contacts,
        status=status,
        accounted=accounted,
        failsafe=result.failsafe is not None,
        sim_time_s=float(result.sim_time_s),
        wall_time_s=wall,
    )


def run_safety_case(
    scenario: Scenario,
    plan: Plan,
    faults: Sequence[FaultSpec],
    rng: np.random.Generator,
    config: MissionConfig | None = None,
    case: int = 0,
) -> SafetyRow:
    """Fly ``plan`` under ``faults`` (mission randomness from ``rng``) and measure it."""
    t0 = time.perf_counter()
    result = run_mission(scenario, plan, faults=faults, rng=rng, config=config)
    return _row(case, faults, result, time.perf_counter() - t0)


def run_safety_benchmark(
    scenario: Scenario,
    n: int,
    rng: np.random.Generator,
    config: MissionConfig | None = None,
    plan: Plan | None = None,
    max_faults: int = 2,
    progress: Callable[[SafetyRow], None] | None = None,
) -> list[SafetyRow]:
    """``n`` cases: for each, a child of ``rng`` draws the schedule
    (:func:`random_fault_schedule` over the plan's estimated span) and seeds the mission.

    Parameters
    ----------
    scenario : Scenario
    n : int
        Number of cases (>= 1).
    rng : numpy.random.Generator
        The only source of randomness; case ``k`` uses ``rng.spawn(n)[k]``.
    config : MissionConfig, optional
    plan : Plan, optional
        The plan flown (default the exact planner's for ``scenario``).
    max_faults : int
        Most faults per schedule.
    progress : callable(SafetyRow), optional
        Called after each case.
    """
    if n < 1:
        raise ValueError(f"n = {n!r} must be >= 1")
    cfg = config if config is not None else MissionConfig()
    flown = plan if plan is not None else plan_exact(scenario).plan
    span = plan_span_s(scenario, flown, cfg)
    rows: list[SafetyRow] = []
    for k, child in enumerate(rng.spawn(n)):
        sched_rng, mission_rng = child.spawn(2)
        faults = random_fault_schedule(scenario, sched_rng, span, max_faults)
        row = run_safety_case(scenario, flown, faults, mission_rng, cfg, case=k)
        rows.append(row)
        if progress is not None:
            progress(row)
    return rows


@dataclass(frozen=True)
class SafetySummary:
    """Medians and worst cases over :class:`SafetyRow` s."""

    n: int
    n_safe: int
    n_success: int
    n_failsafe: int
    n_stranded_rovs: int
    net_collisions: int
    rov_contacts: int
    separation_violations: int | None
    min_clearance_median_m: float
    min_clearance_worst_m: float
    min_separation_median_m: float | None
    min_separation_worst_m: float | None
    worst_case: int | None
    stranded_reasons: dict[str, int] = field(default_factory=dict)

    def lines(self) -> list[str]:
        """Human-readable lines."""
        def fmt(v: float | None) -> str:
            return "n/a" if v is None else f"{v:.3f}"

        viol = "n/a" if self.separation_violations is None else str(self.separation_violations)
        out = [
            f"cases {self.n}: safe {self.n_safe}, mission success {self.n_success}, "
            f"failsafe used {self.n_failsafe}",
            f"net collisions {self.net_collisions}, ROV contacts {self.rov_contacts}, "
            f"separation violations {viol}",
            f"min clearance to a net: median {fmt(self.min_clearance_median_m)} m, "
            f"worst {fmt(self.min_clearance_worst_m)} m",
            f"min ROV separation: median {fmt(self.min_separation_median_m)} m, "
            f"worst {fmt(self.min_separation_worst_m)} m",
            f"stranded ROVs {self.n_stranded_rovs}"
            + (": " + "; ".join(f"{k} x{v}" for k, v in self.stranded_reasons.items())
               if self.stranded_reasons else ""),
        ]
        if self.worst_case is not None:
            out.append(f"worst case (least clearance or separation): case {self.worst_case}")
        return out


def summarize(rows: Sequence[SafetyRow]) -> SafetySummary:
    """Counts, medians and worst values over ``rows`` (at least one)."""
    if not rows:
        raise ValueError("summarize needs at least one row")
    clear = [r.min_clearance_m for r in rows]
    seps = [r.min_separation_m for r in rows if r.min_separation_m is not None]
    viol = [r.separation_violations for r in rows if r.separation_violations is not None]
    reasons: dict[str, int] = {}
    for r in rows:
        for s in r.status.values():
            if s.startswith("stranded"):
                key = re.sub(r"(?<![A-Za-z_])[0-9]+(\.[0-9]+)?", "N",
                             s.removeprefix("stranded: "))
                key = key.split(": ")[0]
                reasons[key] = reasons.get(key, 0) + 1

    def badness(r: SafetyRow) -> float:
        return min(r.min_clearance_m, math.inf if r.min_separation_m is None
                   else r.min_separation_m / 2.0)

    worst = min(rows, key=badness)
    return SafetySummary(
        n=len(rows),
        n_safe=sum(r.safe for r in rows),
        n_success=sum(r.success for r in rows),
        n_failsafe=sum(r.failsafe for r in rows),
        n_stranded_rovs=sum(r.n_stranded for r in rows),
        net_collisions=sum(r.net_collisions for r in rows),
        rov_contacts=sum(r.rov_contacts for r in rows),
        separation_violations=sum(viol) if viol else None,
        min_clearance_median_m=float(statistics.median(clear)),
        min_clearance_worst_m=float(min(clear)),
        min_separation_median_m=float(statistics.median(seps)) if seps else None,
        min_separation_worst_m=float(min(seps)) if seps else None,
        worst_case=worst.case,
        stranded_reasons=dict(sorted(reasons.items(), key=lambda kv: -kv[1])),
    )
