"""Event-triggered replanning: the mission state at a trigger and the replanner interface.

When the executor (:mod:`aquachat.mission.executor`) meets a trigger -- a detected thruster fault,
a physical battery below the plan, a path RRT* cannot find -- it freezes a :class:`MissionState`
and calls a :class:`Replanner` (any callable ``state -> Plan``). The default,
:class:`ExactReplanner`, plans the remaining work with the exact planner
(:func:`aquachat.planning.exact.plan_exact`) on a *current-state* world
(:meth:`MissionState.current_scenario`) and a *remaining* intent
(:meth:`MissionState.remaining_intent`), and validates the result before it reaches a vehicle.
The executor validates every replanned plan again (whatever planner made it), so a language-model
planner plugs in with the same guarantee.

Semantics of the state (documented choices)
-------------------------------------------
- ``positions``: where each ROV's new plan starts. An ROV that is inspecting and still capable
  finishes its current helix first, so its position is that helix's end point and its cage counts
  as done (``cages_in_progress``); every other ROV starts from its current *reference* point (on
  the collision-free path it is tracking). A docked ROV starts at its station's point.
- ``batteries``: plan-level percent (RULES.md rule 5 units): the intent's start level minus 25
  per inspection done (or finishing), recharged to ``rules.recharge_level`` at every docking --
  and an ROV sitting at a station counts as recharged. When the trigger is "battery below plan"
  the physical state of charge replaces the plan level for that ROV.
- ``health``: the fault detector's estimate per thruster (never the injected truth).
- A stranded ROV (``stranded``, :mod:`aquachat.mission.failsafe`) has every thruster failed in
  ``health`` (a replanner gives it no work) and its position is where it stays; a cage whose
  helix passes it is *blocked* (:attr:`MissionState.blocked_cages`) and left out of the
  remaining cages.
- The remaining intent keeps the original cages not yet done (and not blocked), idle ROVs,
  forbidden cages and depth limits; assignments keep only their remaining cages, and an ROV
  that is no longer capable loses its assignment: its cages go to the others, so the other
  assignments stop being exclusive when that leaves cages without an owner. The battery cap is
  dropped: it is already in the plan-level batteries.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from aquachat.planning.controllability import is_capable
from aquachat.planning.exact import InfeasibleMission, plan_exact
from aquachat.planning.exact.objective import DEFAULT_OBJECTIVE, TimingModel
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.planning.plan import Plan
from aquachat.planning.validator import validate_plan
from aquachat.world.models import Scenario

__all__ = [
    "BLOCKING_DISTANCE_M",
    "ExactReplanner",
    "MissionState",
    "ReplanError",
    "Replanner",
    "validate_replan",
]


BLOCKING_DISTANCE_M: float = 2.5
"""A stranded ROV closer than this (m) to a cage's inspection helix blocks that cage: the
default minimum ROV separation (2 m) plus a margin."""


class ReplanError(RuntimeError):
    """Replanning failed: no plan, or a plan the validator rejects (message says why)."""


@dataclass(frozen=True)
class MissionState:
    """Everything a replanner may use, frozen at the trigger time.

    Attributes
    ----------
    scenario : Scenario
        The original world.
    intent : MissionIntent
        The original mission intent.
    t_s : float
        Simulated time of the trigger, s.
    reason : str
        ``"fault"``, ``"battery"``, ``"blocked_path"`` or ``"stranded"`` (an ROV was left
        where it is).
    trigger_rov : str or None
        The ROV whose event triggered the replan.
    positions : dict
        ROV id -> (x, y, z) where its new plan starts, m (scenario frame).
    batteries : dict
        ROV id -> plan-level battery percent at that point.
    health : dict
        ROV id -> estimated health factors (6,), 0 = failed.
    cages_done : tuple of str
        Cages inspected completely (including those being finished, see ``cages_in_progress``).
    cages_in_progress : dict
        ROV id -> cage whose helix it finishes before the new plan starts.
    docked_at : dict
        ROV id -> station id where it sits docked (its plan may stay empty).
    stranded : dict
        ROV id -> why it is stranded (:mod:`aquachat.mission.failsafe`): it stays where it is
        whatever the plan says; its ``health`` is all zero, so a replanner gives it no work.
    """

    scenario: Scenario
    intent: MissionIntent
    t_s: float
    reason: str
    trigger_rov: str | None
    positions: Mapping[str, tuple[float, float, float]]
    batteries: Mapping[str, float]
    health: Mapping[str, tuple[float, ...]]
    cages_done: tuple[str, ...] = ()
    cages_in_progress: Mapping[str, str] = field(default_factory=dict)
    docked_at: Mapping[str, str] = field(default_factory=dict)
    stranded: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("positions", "batteries", "health"):
            got = set(getattr(self, name))
            want = set(self.scenario.rov_ids)
            if got != want:
                raise ValueError(
                    f"MissionState.{name}: ROVs {sorted(got)} must be the world's {sorted(want)}"
                )
        for rov, b in self.batteries.items():
            if not math.isfinite(b):
                raise ValueError(f"MissionState.batteries[{rov}] = {b!r} must be finite")

    @property
    def remaining_cages(self) -> tuple[str, ...]:
        """Cages of the intent not yet inspected, in intent order, less those a stranded ROV
        blocks (:attr:`blocked_cages`)."""
        done = set(self.cages_done) | set(self.blocked_cages)
        return tuple(c for c in self.intent.cages if c not in done)

    @property
    def blocked_cages(self) -> dict[str, str]:
        """Cage -> the stranded ROV that blocks its inspection: one closer than
        :data:`BLOCKING_DISTANCE_M` to the cage's helix (the standoff circle over the net's depth
        range), so that no other ROV can inspect it without touching it."""
        out: dict[str, str] = {}
        standoff = self.scenario.rules.standoff
        for rov in self.stranded:
            x, y, z = self.positions[rov]
            for c in self.scenario.cages:
                dr = math.hypot(x - c.x, y - c.y) - standoff
                dz = max(c.net_bottom - z, z - c.net_top, 0.0)
                if math.hypot(dr, dz) < BLOCKING_DISTANCE_M:
                    out.setdefault(c.id, rov)
        return out

    def capable(self, rov_id: str) -> bool:
        """Whether the ROV keeps 4-DOF control with its estimated health (RULES rule 6)."""
        rov = self.scenario.rov_by_id[rov_id]
        return is_capable(rov.K, np.asarray(self.health[rov_id], dtype=float))

    def current_scenario(self) -> Scenario:
        """The world as it is now: ROVs at their start points, with their batteries (clipped to
        [0, 100]) and estimated thruster health (health 0 -> listed as faulty)."""
        data = self.scenario.model_dump()
        for r in data["rovs"]:
            rid = r["id"]
            x, y, z = self.positions[rid]
            r["position"] = (float(x), float(y), min(float(z), 0.0))
            r["battery"] = min(max(float(self.batteries[rid]), 0.0), 100.0)
            h = tuple(min(max(float(v), 0.0), 1.0) for v in self.health[rid])
            r["health"] = h
            r["faulty_thrusters"] = tuple(i + 1 for i, v in enumerate(h) if v == 0.0)
        data["id"] = (self.scenario.id + "-replan")[:80]
        data["instruction"] = None
        return Scenario.model_validate(data)

    def remaining_intent(self) -> MissionIntent:
        """The intent restricted to the remaining cages (see the module docstring)."""
        it = self.intent
        remaining = set(self.remaining_cages)
        kept = [a for a in it.assignments if self.capable(a.rov)]
        orphaned = any(
            c in remaining for a in it.assignments if not self.capable(a.rov) for c in a.cages
        )
        assignments = []
        for a in kept:
            cages = tuple(c for c in a.cages if c in remaining)
            assignments.append(Assignment(
                rov=a.rov, cages=cages, ordered=a.ordered, exclusive=a.exclusive and not orphaned
            ))
        return MissionIntent(
            cages=self.remaining_cages,
            assignments=tuple(assignments),
            forbidden={r: tuple(cs) for r, cs in it.forbidden.items()},
            idle_rovs=it.idle_rovs,
            battery_cap={},
            max_net_depth=dict(it.max_net_depth),
            text=it.text,
        )


@runtime_checkable
class Replanner(Protocol):
    """Anything that turns a :class:`MissionState` into a new plan for every ROV of the world.

    The plan is read against ``state.current_scenario()`` and ``state.remaining_intent()``; the
    executor refuses a plan the validator rejects.
    """

    def __call__(self, state: MissionState) -> Plan: ...


def validate_replan(plan: Plan, state: MissionState) -> None:
    """Raise :class:`ReplanError` unless ``plan`` passes every hard rule in the current state."""
    report = validate_plan(plan, state.current_scenario(), state.remaining_intent())
    if not report.valid:
        raise ReplanError(
            f"replanned plan at t = {state.t_s:.2f} s ({state.reason}) is invalid: "
            + "; ".join(f.to_line() for f in report.errors)
        )


@dataclass(frozen=True)
class ExactReplanner:
    """The default replanner: the exact planner on the current state, then the validator.

    Parameters
    ----------
    time_limit_s : float
        Wall-clock budget of :func:`~aquachat.planning.exact.plan_exact`, s.
    objective : {"makespan", "distance", "energy"}
        What the remaining plan minimises after the fewest dockings (the planner's default).
    timing : TimingModel or None
        The timing model of the makespan and energy objectives: the run's own (speeds, helix,
        recharge time; :meth:`TimingModel.from_settings` of the mission config), so a replan
        minimises the completion time the executor will fly. None: the planner's defaults.
    makespan_tolerance_s : float or None
        The makespan tolerance (s) of :func:`~aquachat.planning.exact.plan_exact` (None: its
        default; makespan objective only).
    """

    time_limit_s: float = 5.0
    objective: str = DEFAULT_OBJECTIVE
    timing: TimingModel | None = None
    makespan_tolerance_s: float | None = None

    def __call__(self, state: MissionState) -> Plan:
        try:
            result = plan_exact(
                state.current_scenario(), state.remaining_intent(), time_limit_s=self.time_limit_s,
                objective=self.objective, timing=self.timing,
                makespan_tolerance_s=(self.makespan_tolerance_s
                                      if self.objective == "makespan" else None),
            )
        except InfeasibleMission as err:
            raise ReplanError(
                f"no valid plan for the remaining cages at t = {state.t_s:.2f} s: {err.reason}"
            ) from err
        validate_replan(result.plan, state)
        return result.plan
