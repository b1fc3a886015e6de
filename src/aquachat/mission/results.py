"""What a mission run returns: events, paths, replans, per-ROV traces and outcomes, the result.

:class:`MissionResult` is the outcome of :func:`aquachat.mission.executor.run_mission`;
:func:`mission_summary` turns it into the run record's ``summary.json`` content,
:func:`battery_comparisons` sets the plan-level battery beside the physical state of charge and
:func:`result_metrics` computes its :class:`~aquachat.mission.metrics.MissionMetrics`.
:class:`MissionError` and :class:`PlanRefused` are the errors ``run_mission`` raises.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from aquachat.guidance.geometry import obstacles_from_scenario
from aquachat.mission.battery import BatteryComparison, compare_battery
from aquachat.mission.coverage import IMAGING_CAMERA, NetCoverage
from aquachat.mission.metrics import MissionMetrics, rov_metrics
from aquachat.mission.replan import MissionState
from aquachat.mission.separation import SeparationReport
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import Action, MoveTo, Plan
from aquachat.planning.rollout import rollout
from aquachat.planning.validator import validate_plan
from aquachat.vehicle.sim import SimResult
from aquachat.world.models import Scenario

__all__ = [
    "MissionError",
    "MissionEvent",
    "MissionResult",
    "PathRecord",
    "PlanRefused",
    "ReplanRecord",
    "RovOutcome",
    "RovTrace",
    "battery_comparisons",
    "mission_summary",
    "result_metrics",
]


class MissionError(RuntimeError):
    """The mission cannot be set up (bad configuration, a start point inside a cage)."""


class PlanRefused(ValueError):
    """The plan does not pass the validator; ``report`` holds the findings."""

    def __init__(self, message: str, report: object) -> None:
        super().__init__(message)
        self.report = report


@dataclass(frozen=True)
class MissionEvent:
    """Something that happened during the run.

    Attributes
    ----------
    t : float
        Simulated time, s.
    rov : str or None
        The ROV concerned (None: the whole mission).
    kind : str
        ``action_start``, ``action_end``, ``docked``, ``recharged``, ``done``,
        ``fault_injected``, ``fault_detected``, ``replan``, ``replan_failed``, ``aborted``,
        ``arrival_timeout``, ``blocked_path``, ``battery_below_plan``, ``diverged``,
        ``time_limit``, ``mission_end`` (with each ROV's status), ``path`` (an RRT* path:
        ``raw`` and ``shortened`` waypoint lists, m, and their lengths), ``start``,
        ``fault_warning`` (a fault outside the mission's span), ``collision`` (a net or another
        ROV touched), ``failsafe`` (the mission failed: every ROV is brought to a station),
        ``failsafe_dock`` (the station the failsafe sends an ROV to), ``stranded`` (an ROV
        left where it is, with ``reason``); see :mod:`aquachat.mission.failsafe`.
    data : dict
        Details (JSON-ready).
    """

    t: float
    rov: str | None
    kind: str
    data: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {"t": self.t, "rov": self.rov, "kind": self.kind, **dict(self.data)}


@dataclass(frozen=True, eq=False)
class PathRecord:
    """One RRT* path of a ``move_to`` (for the figures).

    Attributes
    ----------
    rov, target : str
    t_start : float
        Simulated time the ROV started it, s.
    raw : ndarray (M, 3)
        RRT* tree path before shortening, m.
    shortened : ndarray (N, 3)
        The path flown (shortened, tightened), m.
    """

    rov: str
    target: str
    t_start: float
    raw: NDArray[np.float64]
    shortened: NDArray[np.float64]

    @property
    def length_m(self) -> float:
        """Length of the flown path, m."""
        return float(np.linalg.norm(np.diff(self.shortened, axis=0), axis=1).sum())

    @property
    def raw_length_m(self) -> float:
        """Length of the raw RRT* path, m."""
        return float(np.linalg.norm(np.diff(self.raw, axis=0), axis=1).sum())


@dataclass(frozen=True)
class ReplanRecord:
    """One replanning: when, why, and the plan that came out (in the current-state world)."""

    t: float
    reason: str
    trigger_rov: str | None
    state: MissionState
    plan: Plan


@dataclass(frozen=True, eq=False)
class RovTrace:
    """Recorded time series of one ROV (``record_every`` samples).

    Attributes
    ----------
    sim : SimResult
        Pose, velocities, references, thrust commands and actual thrust, true health.
    health_estimate : ndarray (N, 6)
        Health the allocator used.
    battery_pct : ndarray (N,)
        Physical state of charge, percent.
    plan_battery_pct : ndarray (N,)
        Plan-level battery, percent.
    action_index : ndarray (N,) int
        Index of the action being executed in :attr:`RovOutcome.executed` (-1 before the first,
        ``len(executed)`` once done).
    """

    sim: SimResult
    health_estimate: NDArray[np.float64]
    battery_pct: NDArray[np.float64]
    plan_battery_pct: NDArray[np.float64]
    action_index: NDArray[np.int64]


@dataclass(frozen=True, eq=False)
class RovOutcome:
    """What one ROV did.

    Attributes
    ----------
    rov : str
    cages_inspected : tuple of str
        Cages whose helix it completed, in order.
    executed : tuple of Action
        Actions it started, in order (across replans; an aborted one included).
    final_station : str or None
        Station it docked at last (None if it never docked).
    docked : bool
        It ended docked at the final station of its (last) plan, or had nothing to do (and is
        not stranded).
    energy_wh : float
        Energy drawn from its pack (thrusters + hotel load), Wh.
    battery_end_pct : float
        Physical state of charge at the end, percent.
    min_clearance_m : float
        Least distance of the recorded positions to any net, m (negative: inside a net).
    distance_m : float
        Distance travelled (recorded positions), m.
    trace : RovTrace
    status : {"docked", "stranded"}
        How it ended: at a station, or left where it is (:mod:`aquachat.mission.failsafe`).
    reason : str or None
        Why it is stranded, e.g. ``no thrust in heave after T5,T6 failed``, ``battery empty
        40 m from docking_station_2``, ``diverged at t = 52.30 s: ...`` (None when docked).
    failsafe : bool
        The failsafe sent it to its station (the mission had failed).
    """

    rov: str
    cages_inspected: tuple[str, ...]
    executed: tuple[Action, ...]
    final_station: str | None
    docked: bool
    energy_wh: float
    battery_end_pct: float
    min_clearance_m: float
    distance_m: float
    trace: RovTrace
    status: str = "docked"
    reason: str | None = None
    failsafe: bool = False

    def status_text(self) -> str:
        """``docked at docking_station_1`` or ``stranded: <reason>``."""
        if self.status == "stranded":
            return f"stranded: {self.reason}"
        return f"docked at {self.final_station}" if self.final_station else "docked (start)"


@dataclass(frozen=True, eq=False)
class MissionResult:
    """Outcome of :func:`run_mission`.

    Attributes
    ----------
    scenario : Scenario
    plan : Plan
        The plan the mission started with.
    final_plan : Plan
        The actions each ROV actually executed (after replans), as a plan.
    rovs : dict
        ROV id -> :class:`RovOutcome`.
    events : tuple of MissionEvent
    replans : tuple of ReplanRecord
    paths : tuple of PathRecord
        Every RRT* path flown, in order.
    success : bool
        Every cage of the intent inspected, every ROV docked, no net touched, no two ROVs
        closer than ``MissionConfig.min_separation_m``, no failure.
    failure : str or None
        Why not, when ``success`` is False.
    sim_time_s, wall_time_s : float
    metrics : MissionMetrics or None
        Per-ROV and mission metrics (set once the run has ended).
    separation : SeparationReport or None
        ROV-ROV separation measured every control step (:mod:`aquachat.mission.separation`).
    warnings : tuple of str
        Things the operator should know that did not stop the run (a fault scheduled outside
        the mission's span).
    fault_record : dict or None
        The run's ``faults.json`` content (:func:`aquachat.mission.fault_handling.fault_record`):
        every scheduled fault with its detection and the response.
    conditions : dict or None
        The operating conditions (``{"kind": "ideal"}`` or the realistic settings:
        :meth:`aquachat.vehicle.conditions.RealisticConditions.summary`).
    navigation : dict or None
        Realistic conditions: per ROV, RMS of navigation estimate - truth (``position_m``,
        ``depth_m``, ``yaw_rad``, ``velocity_mps``, ``max_position_m``, ``samples``).
    """

    scenario: Scenario
    plan: Plan
    final_plan: Plan
    rovs: Mapping[str, RovOutcome]
    events: tuple[MissionEvent, ...]
    replans: tuple[ReplanRecord, ...]
    paths: tuple[PathRecord, ...]
    success: bool
    failure: str | None
    sim_time_s: float
    wall_time_s: float
    intent: MissionIntent | None = None
    metrics: MissionMetrics | None = None
    separation: SeparationReport | None = None
    warnings: tuple[str, ...] = ()
    fault_record: Mapping[str, Any] | None = None
    conditions: Mapping[str, Any] | None = None
    navigation: Mapping[str, Any] | None = None

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    @property
    def cages_inspected(self) -> tuple[str, ...]:
        """All cages inspected, ROV by ROV in world order."""
        return tuple(c for o in self.rovs.values() for c in o.cages_inspected)

    @property
    def stranded(self) -> dict[str, str]:
        """ROV id -> why it is stranded, for every stranded ROV."""
        return {r: o.reason or "" for r, o in self.rovs.items() if o.status == "stranded"}

    @property
    def failsafe(self) -> dict[str, Any] | None:
        """When and why the failsafe began (``{"t_s", "reason"}``), None if it did not."""
        ev = self.events_of("failsafe")
        return {"t_s": ev[0].t, "reason": ev[0].data.get("reason")} if ev else None

    @property
    def min_clearance_m(self) -> float:
        """Least clearance of any ROV to any net, m."""
        return min((o.min_clearance_m for o in self.rovs.values()), default=math.inf)

    def events_of(self, kind: str, rov: str | None = None) -> tuple[MissionEvent, ...]:
        """Events of one kind (optionally of one ROV)."""
        return tuple(e for e in self.events if e.kind == kind and (rov is None or e.rov == rov))

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary (per ROV: cages, station, energy, clearance)."""
        return {
            "scenario": self.scenario.id,
            "success": self.success,
            "failure": self.failure,
            "sim_time_s": self.sim_time_s,
            "wall_time_s": self.wall_time_s,
            "real_time_factor": self.real_time_factor,
            "n_replans": len(self.replans),
            "failsafe": self.failsafe,
            "warnings": list(self.warnings),
            "rovs": {
                r: {
                    "cages_inspected": list(o.cages_inspected),
                    "final_station": o.final_station,
                    "docked": o.docked,
                    "status": o.status,
                    "stranded_reason": o.reason,
                    "failsafe_dock": o.failsafe,
                    "energy_wh": o.energy_wh,
                    "battery_end_pct": o.battery_end_pct,
                    "min_clearance_m": o.min_clearance_m,
                    "distance_m": o.distance_m,
                }
                for r, o in self.rovs.items()
            },
        }


def result_metrics(result: MissionResult) -> MissionMetrics:
    """:class:`~aquachat.mission.metrics.MissionMetrics` of a run (coverage from the traces)."""
    sc = result.scenario
    obstacles = obstacles_from_scenario(sc)
    per_rov = []
    covs = []
    imgs = []
    for rov_id, o in result.rovs.items():
        sim = o.trace.sim
        cov = NetCoverage.from_scenario(sc)
        img = NetCoverage.from_scenario(sc, IMAGING_CAMERA)
        if sim.t.size:
            cov.update(sim.position, sim.yaw)
            img.update(sim.position, sim.yaw)
        covs.append(cov)
        imgs.append(img)
        intended_station = next(
            (a.target for a in reversed(o.executed) if isinstance(a, MoveTo) and a.is_docking),
            None,
        )
        per_rov.append(rov_metrics(
            rov_id, sim.t, sim.position, sim.yaw, sim.reference_position, sim.reference_yaw,
            sim.thrust, obstacles,
            intended_cages=o.cages_inspected,
            cages_inspected=o.cages_inspected,
            coverage={c: cov.fraction_of(c) for c in o.cages_inspected},
            docked_at=o.final_station if o.docked else None,
            intended_station=intended_station,
            soc_pct=o.trace.battery_pct,
            image_coverage={c: img.fraction_of(c) for c in o.cages_inspected},
        ))
    merged = covs[0].merge(covs[1:]) if covs else None
    coverage = tuple(merged.fraction.items()) if merged is not None else ()
    merged_img = imgs[0].merge(imgs[1:]) if imgs else None
    image_coverage = tuple(merged_img.fraction.items()) if merged_img is not None else ()
    return MissionMetrics(tuple(per_rov), coverage=coverage, image_coverage=image_coverage)


def battery_comparisons(result: MissionResult) -> dict[str, BatteryComparison]:
    """Plan-level battery (RULES.md: 25 % per inspection) beside the physical state of charge, at
    the end of every action each ROV completed (RULES.md section 3.5 rollout of those actions from
    the plan's start level; an inspection aborted by a fault is left out, the plan model having
    no partial inspection). ROV id -> :class:`~aquachat.mission.battery.BatteryComparison`."""
    intent = result.intent or MissionIntent.inspect_all(result.scenario)
    out: dict[str, BatteryComparison] = {}
    for rov_id, o in result.rovs.items():
        ends = [(float(e.t), int(e.data["index"])) for e in result.events_of("action_end", rov_id)]
        done = [o.executed[k] for _, k in ends if 0 <= k < len(o.executed)]
        ro = rollout(result.scenario, rov_id, done, intent.start_battery(result.scenario, rov_id))
        out[rov_id] = compare_battery(ro, o.trace.sim.t, o.trace.battery_pct,
                                      [t for t, _ in ends])
    return out


def mission_summary(result: MissionResult) -> dict[str, Any]:
    """The run record's ``summary.json`` content: the metrics' dict plus the executor's view
    (success, failure, replans, per-ROV docking and energy)."""
    doc: dict[str, Any] = {}
    if result.metrics is not None:
        doc.update(result.metrics.to_dict())
    ex = result.summary()
    doc["success"] = result.success
    doc["failure"] = result.failure
    doc["sim_time_s"] = result.sim_time_s
    doc["min_clearance_m"] = result.min_clearance_m
    doc["real_time_factor"] = result.real_time_factor
    doc["n_replans"] = len(result.replans)
    doc["failsafe"] = ex["failsafe"]
    doc["rov_status"] = {r: o.status_text() for r, o in result.rovs.items()}
    doc["n_stranded"] = len(result.stranded)
    doc["warnings"] = ex["warnings"]
    if result.fault_record is not None:
        doc["faults"] = dict(result.fault_record)
    if result.separation is not None:
        doc.update(result.separation.to_dict())
    doc["conditions"] = dict(result.conditions) if result.conditions else {"kind": "ideal"}
    if result.navigation is not None:
        doc["navigation_error_rms"] = dict(result.navigation)
    rovs = doc.get("rovs")
    merged: dict[str, Any] = {}
    metric_rovs = {}
    if isinstance(rovs, list):
        metric_rovs = {r.get("rov_id"): r for r in rovs if isinstance(r, dict)}
    elif isinstance(rovs, dict):
        metric_rovs = dict(rovs)
    for rov_id, entry in ex["rovs"].items():
        m = dict(metric_rovs.get(rov_id, {}))
        m.update(entry)
        m["docked_at"] = entry["final_station"] if entry["docked"] else None
        merged[rov_id] = m
    doc["rovs"] = merged
    doc["final_plan"] = result.final_plan.to_paper_json()
    if result.intent is not None:
        doc["instruction"] = result.intent.text
    report = validate_plan(result.plan, result.scenario, result.intent)
    doc["validation"] = {**report.to_dict(), "text": report.to_text()}
    comparisons = battery_comparisons(result)
    doc["battery_comparison"] = {r: c.to_dict() for r, c in comparisons.items()}
    for rov_id, c in comparisons.items():
        doc["rovs"][rov_id]["battery_comparison"] = c.to_dict()
    return doc
