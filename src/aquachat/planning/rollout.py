"""Plan-level simulation of one ROV's actions: positions, travel distances, battery (RULES §3.5).

:func:`rollout` steps through an ROV's action list without any dynamics: the vehicle is a point
that moves in straight lines. It is the single place where the plan-level battery and distance
book-keeping is done; the validator and the exact planner both use it.

Semantics (scenario frame, m, z up, 0 at the surface)
-----------------------------------------------------
- The ROV starts at its initial position ``scenario.rov_by_id[rov_id].position``.
- ``move_to(target, x, y, z)``: a straight leg from the current position to ``(x, y, z)``; the
  leg distance is the 3-D Euclidean length. It costs ``move_cost_per_m`` battery points per
  metre. When ``target`` is a docking station of the world and the action is *not* the plan's
  last one, the ROV recharges on arrival to ``max(level, recharge_level)`` (the arrival level is
  kept as ``battery_on_arrival``). The recharge depends on the target id only; whether the point
  really is at the station is the validator's rule 2.
- ``inspect_net(cage, direction)``: a helix around the net at the current ``x, y`` radius. A
  ``top-to-bottom`` helix starts at the net top (``net_top``) and ends at the net bottom
  (``net_bottom``); ``bottom-to-top`` the other way round. The ROV ends at the same ``x, y`` at
  the helix's end depth. The helix length itself is **not** part of the travel distance: it is
  the same for every assignment of cages to ROVs (one full-net helix per cage), so it cannot
  change which plan is best. What *is* counted, as the step's leg distance, is the vertical
  repositioning ``|z - z_start|`` from where the ROV is (normally the preceding ``move_to``
  point) to the helix's start depth: zero when the ``move_to`` z is where the helix starts
  (the soft rule "helix_start_depth"). The inspection costs ``inspection_cost`` points plus
  ``move_cost_per_m`` per metre of that repositioning. An inspection of a cage the world lacks,
  or with a direction other than the two of :data:`~aquachat.planning.plan.DIRECTIONS`, still
  costs ``inspection_cost`` but leaves the position unchanged (the validator reports it).
- Battery levels are in percent and are *not* clamped: a negative level means the plan cannot
  be flown.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from aquachat.planning.plan import Action, InspectNet, MoveTo, RovPlan
from aquachat.world.models import Scenario

__all__ = ["Rollout", "RolloutStep", "rollout"]


@dataclass(frozen=True, slots=True)
class RolloutStep:
    """The state after one action.

    Attributes
    ----------
    index : int
        Position of the action in the ROV's plan (0-based).
    kind : str
        ``"move_to"`` or ``"inspect_net"``.
    target : str
        The action's target id.
    position : tuple of 3 floats
        ROV position (x, y, z) after the action, m.
    leg_m : float
        Distance travelled by this action, m (a move's straight leg; an inspection's vertical
        repositioning to the helix start, the helix itself excluded).
    battery_on_arrival : float
        Level (percent) at the end of the action, before any recharge.
    battery : float
        Level (percent) after the action, after a recharge if there was one.
    recharged : bool
        The ROV recharged at a docking station at the end of this action.
    helix_start_z : float or None
        For an inspection of a known cage with a known direction: z where the helix starts, m.
    """

    index: int
    kind: str
    target: str
    position: tuple[float, float, float]
    leg_m: float
    battery_on_arrival: float
    battery: float
    recharged: bool
    helix_start_z: float | None = None


@dataclass(frozen=True, slots=True)
class Rollout:
    """Result of :func:`rollout` for one ROV.

    Attributes
    ----------
    rov_id : str
        The ROV.
    start_position : tuple of 3 floats
        Initial position, m.
    start_battery : float
        Initial level, percent.
    steps : tuple of RolloutStep
        One record per action, in plan order.
    """

    rov_id: str
    start_position: tuple[float, float, float]
    start_battery: float
    steps: tuple[RolloutStep, ...]

    def __len__(self) -> int:
        return len(self.steps)

    @property
    def total_distance_m(self) -> float:
        """Sum of all leg distances, m (helices excluded)."""
        return math.fsum(s.leg_m for s in self.steps)

    @property
    def final_battery(self) -> float:
        """Level after the last action (the start level for an empty plan), percent."""
        return self.steps[-1].battery if self.steps else self.start_battery

    @property
    def final_position(self) -> tuple[float, float, float]:
        """Position after the last action (the start for an empty plan), m."""
        return self.steps[-1].position if self.steps else self.start_position

    @property
    def min_battery(self) -> float:
        """Lowest level reached at the end of any action (before recharges), percent."""
        return min((s.battery_on_arrival for s in self.steps), default=self.start_battery)

    @property
    def n_recharges(self) -> int:
        """Number of intermediate dockings with a recharge."""
        return sum(1 for s in self.steps if s.recharged)

    @property
    def positions(self) -> NDArray[np.float64]:
        """Start position then the position after each action, shape (n + 1, 3), m."""
        return np.array([self.start_position, *(s.position for s in self.steps)], dtype=float)

    def position_before(self, index: int) -> tuple[float, float, float]:
        """Position just before action ``index`` (the start for ``index == 0``), m."""
        if not 0 <= index <= len(self.steps):
            raise IndexError(f"action index {index} is outside 0..{len(self.steps)}")
        return self.steps[index - 1].position if index > 0 else self.start_position

    def battery_before(self, index: int) -> float:
        """Level just before action ``index`` (after any recharge of the previous one), %."""
        if not 0 <= index <= len(self.steps):
            raise IndexError(f"action index {index} is outside 0..{len(self.steps)}")
        return self.steps[index - 1].battery if index > 0 else self.start_battery


def rollout(
    scenario: Scenario,
    rov_id: str,
    rov_plan: RovPlan | Iterable[Action],
    start_battery: float | None = None,
) -> Rollout:
    """Step one ROV's plan through the plan-level model (see the module docstring).

    Parameters
    ----------
    scenario : Scenario
        The world (cages, stations, rule numbers).
    rov_id : str
        The ROV whose initial position is the start.
    rov_plan : RovPlan or iterable of Action
        The actions, in order.
    start_battery : float, optional
        Initial level in percent (default: the ROV's battery in the scenario). Pass
        ``intent.start_battery(scenario, rov_id)`` to apply an intent's battery cap.

    Returns
    -------
    Rollout

    Raises
    ------
    KeyError
        ``rov_id`` is not in the world.
    ValueError
        ``start_battery`` is not finite.
    TypeError
        An element of the plan is not a ``MoveTo`` or ``InspectNet``.
    """
    rov = scenario.rov_by_id.get(rov_id)
    if rov is None:
        raise KeyError(f"rov_id {rov_id!r} is not in the world ({', '.join(scenario.rov_ids)})")
    level = float(rov.battery if start_battery is None else start_battery)
    if not math.isfinite(level):
        raise ValueError(f"start_battery = {start_battery!r} must be finite")
    start_level = level
    actions = rov_plan.actions if isinstance(rov_plan, RovPlan) else tuple(rov_plan)
    rules = scenario.rules
    cost_m = rules.move_cost_per_m
    insp_cost = rules.inspection_cost
    recharge = rules.recharge_level
    stations = scenario.station_by_id
    cages = scenario.cage_by_id
    x, y, z = (float(v) for v in rov.position)
    start = (x, y, z)
    last = len(actions) - 1
    steps: list[RolloutStep] = []
    for i, a in enumerate(actions):
        if isinstance(a, MoveTo):
            nx, ny, nz = float(a.x), float(a.y), float(a.z)
            dx, dy, dz = nx - x, ny - y, nz - z  # products, not ** (no OverflowError: inf)
            leg = math.sqrt(dx * dx + dy * dy + dz * dz)
            x, y, z = nx, ny, nz
            level -= cost_m * leg
            arrival = level
            recharged = a.target in stations and i != last
            if recharged:
                level = max(level, recharge)
            steps.append(
                RolloutStep(i, "move_to", a.target, (x, y, z), leg, arrival, level, recharged)
            )
        elif isinstance(a, InspectNet):
            cage = cages.get(a.target)
            leg = 0.0
            z_start: float | None = None
            if cage is not None and a.direction in ("top-to-bottom", "bottom-to-top"):
                if a.direction == "top-to-bottom":
                    z_start, z_end = cage.net_top, cage.net_bottom
                else:
                    z_start, z_end = cage.net_bottom, cage.net_top
                leg = abs(z - z_start)
                z = float(z_end)
            level -= insp_cost + cost_m * leg
            steps.append(
                RolloutStep(
                    i, "inspect_net", a.target, (x, y, z), leg, level, level, False, z_start
                )
            )
        else:
            raise TypeError(f"action {i} is not a MoveTo or InspectNet: {a!r}")
    return Rollout(rov_id=rov_id, start_position=start, start_battery=start_level,
                   steps=tuple(steps))
