"""The plan document: per-ROV action lists (RULES.md section 2), as immutable objects.

A plan maps each ROV id to a :class:`RovPlan`: an ordered tuple of actions (:class:`MoveTo`,
:class:`InspectNet`) plus the two status strings of the paper's format (``BatteryStatus``,
``ThrusterStatus``). Reading plans (call strings parsed by a grammar, or structured objects) lives
in :mod:`aquachat.planning.grammar`; this module holds the data model and writing.

Coordinates are in the scenario frame (m, z up, 0 at the surface).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from aquachat.world.models import DEFAULT_STANDOFF_M

__all__ = [
    "DIRECTIONS",
    "Action",
    "InspectNet",
    "MoveTo",
    "Plan",
    "RovPlan",
    "format_action",
    "format_number",
]

#: The two helix directions of ``inspect_net``.
DIRECTIONS: tuple[str, str] = ("top-to-bottom", "bottom-to-top")


def format_number(v: float) -> str:
    """Shortest text that reads back as the same float, always with a decimal point (``3.0``)."""
    if not math.isfinite(v):
        raise ValueError(f"cannot write non-finite number {v!r} in a plan")
    return repr(float(v))


def _quote(s: str) -> str:
    """A single-quoted string literal the plan grammar reads back exactly."""
    return "'" + s.replace("\\", "\\\\").replace("'", "\\'").replace("\n", "\\n") + "'"


@dataclass(frozen=True)
class MoveTo:
    """``move_to(target, {'x': x, 'y': y, 'z': z})``: go to a point next to a cage or a station.

    Attributes
    ----------
    target : str
        A cage id (``cage_k``) or a docking-station id (``docking_station_k``).
    x, y, z : float
        Goal point in the scenario frame (m).
    """

    target: str
    x: float
    y: float
    z: float
    kind: Literal["move_to"] = field(default="move_to", init=False, repr=False)

    @property
    def point(self) -> tuple[float, float, float]:
        """Goal (x, y, z) in m."""
        return (self.x, self.y, self.z)

    @property
    def is_docking(self) -> bool:
        """True when the target is a docking station."""
        return self.target.startswith("docking_station_")


@dataclass(frozen=True)
class InspectNet:
    """``inspect_net(target, {'direction': d, 'method': 'standard', 'distance': 3})``.

    Attributes
    ----------
    target : str
        Cage id.
    direction : str
        ``top-to-bottom`` or ``bottom-to-top`` (any other string is kept so the validator can
        report it).
    method : str
        Inspection method; the rules allow only ``standard``.
    distance : float
        Standoff from the cage centre (m); the rules require 3.
    """

    target: str
    direction: str
    method: str = "standard"
    distance: float = DEFAULT_STANDOFF_M
    kind: Literal["inspect_net"] = field(default="inspect_net", init=False, repr=False)


Action = MoveTo | InspectNet


def format_action(action: Action) -> str:
    """The paper's call string for one action (Fig. "full-plan")."""
    if isinstance(action, MoveTo):
        return (
            f"move_to({_quote(action.target)}, {{'x': {format_number(action.x)}, "
            f"'y': {format_number(action.y)}, 'z': {format_number(action.z)}}})"
        )
    if isinstance(action, InspectNet):
        dist = action.distance
        d = str(int(dist)) if float(dist).is_integer() else format_number(dist)
        return (
            f"inspect_net({_quote(action.target)}, {{'direction': {_quote(action.direction)}, "
            f"'method': {_quote(action.method)}, 'distance': {d}}})"
        )
    raise TypeError(f"not an action: {action!r}")


@dataclass(frozen=True)
class RovPlan:
    """One ROV's part of a plan.

    Attributes
    ----------
    actions : tuple of Action
        Ordered actions.
    battery_status : str, optional
        The plan's claim of the battery level on arrival at the final station (e.g. ``"15%"``).
    thruster_status : str, optional
        The plan's thruster summary (e.g. ``"Faulty Thrusters: 1"``).
    """

    actions: tuple[Action, ...] = ()
    battery_status: str | None = None
    thruster_status: str | None = None

    def __len__(self) -> int:
        return len(self.actions)

    @property
    def inspected(self) -> tuple[str, ...]:
        """Cage ids inspected, in order."""
        return tuple(a.target for a in self.actions if isinstance(a, InspectNet))

    @property
    def final_target(self) -> str | None:
        """Target of the last action, or None for an empty plan."""
        return self.actions[-1].target if self.actions else None


@dataclass(frozen=True)
class Plan:
    """A whole plan: ROV id -> :class:`RovPlan`, in document order."""

    rovs: Mapping[str, RovPlan]

    def __post_init__(self) -> None:
        object.__setattr__(self, "rovs", dict(self.rovs))

    def __getitem__(self, rov_id: str) -> RovPlan:
        return self.rovs[rov_id]

    def __iter__(self) -> Iterator[str]:
        return iter(self.rovs)

    def __len__(self) -> int:
        return len(self.rovs)

    def items(self) -> Iterator[tuple[str, RovPlan]]:
        """(ROV id, RovPlan) pairs in document order."""
        return iter(self.rovs.items())

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Plan) and list(self.rovs.items()) == list(other.rovs.items())

    def __hash__(self) -> int:
        return hash(tuple(self.rovs.items()))

    @property
    def inspected(self) -> dict[str, tuple[str, ...]]:
        """ROV id -> inspected cage ids in order."""
        return {r: p.inspected for r, p in self.rovs.items()}

    def to_paper_json(self) -> dict[str, Any]:
        """The paper's JSON document: per ROV ``Plan`` (call strings), ``BatteryStatus``,
        ``ThrusterStatus``."""
        out: dict[str, Any] = {}
        for rov, rp in self.rovs.items():
            entry: dict[str, Any] = {"Plan": [format_action(a) for a in rp.actions]}
            if rp.battery_status is not None:
                entry["BatteryStatus"] = rp.battery_status
            if rp.thruster_status is not None:
                entry["ThrusterStatus"] = rp.thruster_status
            out[rov] = entry
        return out

    def to_structured_json(self) -> dict[str, Any]:
        """The structured-object form (RULES.md section 2): actions as JSON objects."""
        out: dict[str, Any] = {}
        for rov, rp in self.rovs.items():
            acts: list[dict[str, Any]] = []
            for a in rp.actions:
                if isinstance(a, MoveTo):
                    acts.append({"action": "move_to", "target": a.target, "x": a.x, "y": a.y,
                                 "z": a.z})
                else:
                    acts.append({"action": "inspect_net", "target": a.target,
                                 "direction": a.direction, "method": a.method,
                                 "distance": a.distance})
            entry: dict[str, Any] = {"Plan": acts}
            if rp.battery_status is not None:
                entry["BatteryStatus"] = rp.battery_status
            if rp.thruster_status is not None:
                entry["ThrusterStatus"] = rp.thruster_status
            out[rov] = entry
        return out
