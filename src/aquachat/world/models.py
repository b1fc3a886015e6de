"""World model: cages, docking stations, ROVs, rule settings, scenarios.

All coordinates are in the *scenario frame* (RULES.md section 1): x and y horizontal in metres,
z up with 0 at the sea surface and negative below (z = -5 is 5 m deep). The vehicle dynamics use
NED/body frames internally; the one conversion lives in :mod:`aquachat.vehicle.frames`.

Identifiers follow RULES.md: cages ``cage_<n>``, docking stations ``docking_station_<n>``,
vehicles ``ROV<n>`` (``n`` a positive integer). Every model is frozen and refuses unknown keys,
so a scenario file with a typo is refused instead of silently ignored. A number must be written as
a number: a boolean (``true``, YAML's ``yes``) or a string (``"40"``) is refused, not coerced; an
integer is fine where a float is expected. Every :class:`Scenario` has its geometry checked
(:mod:`aquachat.world.checks`): cages apart by two inspection circles and
:data:`CAGE_SPACING_MARGIN_M`, docking stations and ROV starts outside every net inflated by
:data:`NET_CLEARANCE_M`, ROV starts and nets at or above the seabed.
"""

from __future__ import annotations

import math
from functools import cached_property
from typing import Annotated

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from aquachat.world.checks import (
    GeometryLimits,
    GeometryProblem,
    WorldGeometry,
    world_geometry_problems,
)

__all__ = [
    "BLUEROV2_K_ROWS",
    "CAGE_ID_PATTERN",
    "CAGE_SPACING_MARGIN_M",
    "DEFAULT_NET_DIAMETER_M",
    "DEFAULT_STANDOFF_M",
    "MIN_STANDOFF_CLEARANCE_M",
    "NET_CLEARANCE_M",
    "ROV_ID_PATTERN",
    "STATION_ID_PATTERN",
    "Cage",
    "DockingStation",
    "ROV",
    "RuleSettings",
    "Scenario",
    "Workspace",
]

CAGE_ID_PATTERN = r"^cage_[1-9][0-9]*$"
STATION_ID_PATTERN = r"^docking_station_[1-9][0-9]*$"
ROV_ID_PATTERN = r"^ROV[1-9][0-9]*$"

#: The paper's BlueROV2 thruster configuration matrix K (section "Adaptive Thrust Allocation"),
#: rows X, Y, Z, K, M, N (force in N / moment in N·m per N of thrust), columns thrusters 1..6.
#: Kept here as plain tuples so the world schema has no dependency on the vehicle package; the
#: vehicle package's ``BLUEROV2_K`` is the same matrix (a test checks they agree).
BLUEROV2_K_ROWS: tuple[tuple[float, ...], ...] = (
    (0.707, 0.707, -0.707, -0.707, 0.0, 0.0),
    (-0.707, 0.707, -0.707, 0.707, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 1.0, 1.0),
    (0.051, -0.051, 0.051, -0.051, 0.111, -0.111),
    (0.051, 0.051, -0.051, -0.051, 0.002, -0.002),
    (-0.167, 0.167, 0.175, -0.175, 0.0, 0.0),
)

#: The paper's inspection distance (m): an inspection point, and the helix flown from it, lies this
#: far from the cage centre (net radius 2.5 m + 0.5 m). Default of ``RuleSettings.standoff``; the
#: plan's ``inspect_net`` distance, the helix radius and the planner's margin limit derive from it.
DEFAULT_STANDOFF_M: float = 3.0

#: The paper's net diameter (m), default of ``Cage.diameter``.
DEFAULT_NET_DIAMETER_M: float = 5.0

#: Closest an inspection point may come to a net (m): the standoff circle, less its tolerance, must
#: clear every net by this much. It bounds the margins the path planners inflate the nets by, so
#: that every inspection point of a valid scenario is reachable; ordered, and checked by
#: ``tests/world/test_constants.py``::
#:
#:     guidance DEFAULT_MARGIN (0.3) <= mission PATH_MARGIN_M (0.35) <= this (0.35)
#:         <= the paper world's closest inspection point (3.0 - 0.1 - 2.5 = 0.4)
#:         < guidance MAX_MARGIN (0.5, exclusive upper limit of any RRT* margin)
#:
#: Touching an inflated net is not a collision (``aquachat.guidance.geometry``), so the
#: executor's margin may equal this clearance.
MIN_STANDOFF_CLEARANCE_M: float = 0.35

#: Gap (m) the outer inspection circles (``standoff + standoff_tolerance`` from the centre) of two
#: cages must leave between them: two vehicles inspecting neighbouring cages at once each keep
#: :data:`MIN_STANDOFF_CLEARANCE_M` (body radius + tracking allowance of the executor's paths) to
#: themselves. The standoff circle holds the whole net (every valid scenario's standoff clears its
#: nets, see ``Scenario``), so with the paper's numbers cage centres must be at least
#: ``2 × (3.0 + 0.1) + 0.7 = 6.9`` m apart (``aquachat.world.checks``).
CAGE_SPACING_MARGIN_M: float = 2.0 * MIN_STANDOFF_CLEARANCE_M

#: How far (m) docking stations and ROV starts must stay from every net, radially and above or
#: below it (the net's *inflated volume*): the clearance the world guarantees its inspection points,
#: so that every path margin up to it (``tests/world/test_constants.py``) leaves them free.
NET_CLEARANCE_M: float = MIN_STANDOFF_CLEARANCE_M


def _refuse_coercion(value: object) -> object:
    """Refuse what pydantic's lax mode would turn into a number: booleans and strings.

    ``battery: true`` (or YAML's ``yes``/``on``) would otherwise read as 1 and ``"40"`` as 40.
    Integers stay welcome where a float is expected.
    """
    if isinstance(value, bool):
        raise PydanticCustomError(
            "number_type",
            "must be a number, not a boolean (YAML reads yes/no/on/off/true/false as booleans)",
        )
    if isinstance(value, str | bytes | bytearray):
        raise PydanticCustomError(
            "number_type", "must be a number, not a string; write it without quotes"
        )
    return value


_NoCoercion = BeforeValidator(_refuse_coercion)

#: A finite float (m, %, ...) given as a number: no NaN or infinity, no bool, no string.
Finite = Annotated[float, _NoCoercion, Field(allow_inf_nan=False)]
#: An integer given as a number: no bool, no string.
Integer = Annotated[int, _NoCoercion]
#: A thruster health factor d_i in [0, 1].
Health = Annotated[float, _NoCoercion, Field(ge=0.0, le=1.0)]


def _geometry_error(problem: GeometryProblem) -> InitErrorDetails:
    """A geometry problem as one pydantic line error (field path, value, rule)."""
    value = problem.value[0] if len(problem.value) == 1 else list(problem.value)
    return InitErrorDetails(
        type=PydanticCustomError("world_geometry", "{rule}", {"rule": problem.message}),
        loc=problem.loc,
        input=value,
    )


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", validate_default=True)


class Cage(_Frozen):
    """A cylindrical net pen.

    Attributes
    ----------
    id : str
        ``cage_<n>``.
    x, y : float
        Centre of the cylinder in the scenario frame (m).
    diameter : float
        Net diameter (m), > 0. Default 5.0 (the paper's).
    net_top, net_bottom : float
        Vertical extent of the net (m, z up): ``net_bottom < net_top <= 0``. Default 0 and -5.
    """

    id: str = Field(pattern=CAGE_ID_PATTERN)
    x: Finite
    y: Finite
    diameter: Finite = Field(default=DEFAULT_NET_DIAMETER_M, gt=0.0, le=500.0)
    net_top: Finite = Field(default=0.0, le=0.0)
    net_bottom: Finite = Field(default=-5.0, lt=0.0)

    @model_validator(mode="after")
    def _check_extent(self) -> Cage:
        if not self.net_bottom < self.net_top:
            raise ValueError(
                f"net_bottom ({self.net_bottom}) must be below net_top ({self.net_top})"
            )
        return self

    @property
    def radius(self) -> float:
        """Net radius (m)."""
        return self.diameter / 2.0

    @property
    def center(self) -> tuple[float, float]:
        """Centre (x, y) in m."""
        return (self.x, self.y)

    @property
    def depth(self) -> float:
        """Depth of the net bottom below the surface (m, positive)."""
        return -self.net_bottom

    @property
    def height(self) -> float:
        """Vertical extent of the net (m)."""
        return self.net_top - self.net_bottom


class DockingStation(_Frozen):
    """A docking (charging) station: a point at the surface, z = 0."""

    id: str = Field(pattern=STATION_ID_PATTERN)
    x: Finite
    y: Finite

    @property
    def position(self) -> tuple[float, float, float]:
        """Position (x, y, z) in m, z = 0."""
        return (self.x, self.y, 0.0)


class ROV(_Frozen):
    """A BlueROV2-class vehicle.

    Attributes
    ----------
    id : str
        ``ROV<n>``.
    position : tuple of 3 floats
        Initial position (x, y, z) in m, z <= 0.
    battery : float
        Initial state of charge in percent, 0–100.
    faulty_thrusters : list of int
        Failed thrusters, numbered 1–6, no repeats.
    health : list of 6 floats, optional
        Per-thruster health factor d_i in [0, 1] (1 healthy, 0 failed). A thruster listed in
        ``faulty_thrusters`` has health 0 whatever this says.
    thruster_matrix : 6x6 nested list, optional
        Thruster configuration K, rows X, Y, Z, K, M, N; default the paper's BlueROV2 matrix.
    """

    id: str = Field(pattern=ROV_ID_PATTERN)
    position: tuple[Finite, Finite, Finite]
    battery: Finite = Field(ge=0.0, le=100.0)
    faulty_thrusters: tuple[Annotated[Integer, Field(ge=1, le=6)], ...] = ()
    health: tuple[Health, Health, Health, Health, Health, Health] | None = None
    thruster_matrix: tuple[
        tuple[Finite, Finite, Finite, Finite, Finite, Finite],
        tuple[Finite, Finite, Finite, Finite, Finite, Finite],
        tuple[Finite, Finite, Finite, Finite, Finite, Finite],
        tuple[Finite, Finite, Finite, Finite, Finite, Finite],
        tuple[Finite, Finite, Finite, Finite, Finite, Finite],
        tuple[Finite, Finite, Finite, Finite, Finite, Finite],
    ] | None = None

    @field_validator("position")
    @classmethod
    def _below_surface(cls, v: tuple[float, float, float]) -> tuple[float, float, float]:
        if v[2] > 0.0:
            raise ValueError(f"z = {v[2]} is above the surface; must be <= 0")
        return v

    @field_validator("faulty_thrusters")
    @classmethod
    def _unique_thrusters(cls, v: tuple[int, ...]) -> tuple[int, ...]:
        if len(set(v)) != len(v):
            raise ValueError(f"thruster numbers repeat in {list(v)}")
        return tuple(sorted(v))

    @property
    def health_factors(self) -> np.ndarray:
        """Effective health d_i in [0, 1] for thrusters 1..6 (faulty ones 0), shape (6,)."""
        d = np.ones(6) if self.health is None else np.array(self.health, dtype=float)
        for t in self.faulty_thrusters:
            d[t - 1] = 0.0
        return d

    @property
    def K(self) -> np.ndarray:  # noqa: N802 - the paper's symbol
        """Thruster configuration matrix (6x6, rows X, Y, Z, K, M, N), a fresh copy."""
        rows = self.thruster_matrix if self.thruster_matrix is not None else BLUEROV2_K_ROWS
        return np.array(rows, dtype=float)

    @property
    def working_thrusters(self) -> tuple[int, ...]:
        """Thruster numbers (1–6) with health > 0."""
        return tuple(i + 1 for i, d in enumerate(self.health_factors) if d > 0.0)

    @property
    def failed_thrusters(self) -> tuple[int, ...]:
        """Thruster numbers (1–6) with health 0 (listed faulty, or health factor 0)."""
        return tuple(i + 1 for i, d in enumerate(self.health_factors) if d == 0.0)

    @property
    def xyz(self) -> np.ndarray:
        """Initial position as an array (3,), m."""
        return np.array(self.position, dtype=float)


class RuleSettings(_Frozen):
    """Numbers of the planning rules (RULES.md sections 3–4); a scenario file may change them.

    Attributes
    ----------
    inspection_cost : float
        Battery points one ``inspect_net`` costs (default 25).
    min_battery : float
        Level (percent) the battery must stay at or above after every action (default 10).
    standoff : float
        Horizontal distance (m) of an inspection point from the cage centre (default 3.0).
    standoff_tolerance : float
        Allowed deviation from ``standoff`` (m, default 0.1).
    station_tolerance : float
        Allowed distance of a docking ``move_to`` from the station, horizontally and in z (m, 0.25).
    move_cost_per_m : float
        Battery points per metre travelled (default 0, as in the paper).
    recharge_level : float
        Level after an intermediate docking (default 100).
    """

    inspection_cost: Finite = Field(default=25.0, ge=0.0, le=100.0)
    min_battery: Finite = Field(default=10.0, ge=0.0, le=100.0)
    standoff: Finite = Field(default=DEFAULT_STANDOFF_M, gt=0.0)
    standoff_tolerance: Finite = Field(default=0.1, ge=0.0)
    station_tolerance: Finite = Field(default=0.25, ge=0.0)
    move_cost_per_m: Finite = Field(default=0.0, ge=0.0)
    recharge_level: Finite = Field(default=100.0, gt=0.0, le=100.0)

    @property
    def inspections_per_charge(self) -> int:
        """How many inspections a full charge allows under the battery rule."""
        if self.inspection_cost == 0:
            return 10**9
        usable = self.recharge_level - self.min_battery
        return int(math.floor(usable / self.inspection_cost + 1e-9))


class Workspace(_Frozen):
    """Where vehicles may move: the sea between the surface and ``seabed_z``.

    Attributes
    ----------
    seabed_z : float
        Lowest allowed z (m, negative). Default -30.
    margin : float
        Horizontal margin (m) around the bounding box of all cages, stations and ROVs. Default 10.
    """

    seabed_z: Finite = Field(default=-30.0, lt=0.0)
    margin: Finite = Field(default=10.0, ge=0.0)


class Scenario(_Frozen):
    """A world: cages, docking stations, ROVs and rule settings, with a versioned id.

    Attributes
    ----------
    id : str
        Registry id, e.g. ``paper-w0``.
    version : int
        Version of this scenario's definition (bumped when its content changes).
    title, description : str
        Human-readable text.
    cages, docking_stations, rovs
        The objects of the world; ids are unique within each list.
    rules : RuleSettings
        Rule numbers.
    workspace : Workspace
        Motion bounds for path planning.
    instruction : str, optional
        The instruction the scenario is meant to be run with (for benchmark cases).
    """

    id: str = Field(pattern=r"^[a-z0-9][a-z0-9._-]*$", max_length=80)
    version: Integer = Field(default=1, ge=1)
    title: str = ""
    description: str = ""
    cages: tuple[Cage, ...] = Field(min_length=1)
    docking_stations: tuple[DockingStation, ...] = Field(min_length=1)
    rovs: tuple[ROV, ...] = Field(min_length=1)
    rules: RuleSettings = RuleSettings()
    workspace: Workspace = Workspace()
    instruction: str | None = None

    @model_validator(mode="after")
    def _unique_ids(self) -> Scenario:
        for name, items in (
            ("cages", self.cages),
            ("docking_stations", self.docking_stations),
            ("rovs", self.rovs),
        ):
            seen: set[str] = set()
            for k, item in enumerate(items):
                if item.id in seen:
                    raise ValueError(f"{name}[{k}].id: value {item.id!r}: duplicate id")
                seen.add(item.id)
        closest = self.rules.standoff - self.rules.standoff_tolerance
        for k, cage in enumerate(self.cages):
            if closest + 1e-9 < cage.radius + MIN_STANDOFF_CLEARANCE_M:
                need = cage.radius + MIN_STANDOFF_CLEARANCE_M + self.rules.standoff_tolerance
                raise ValueError(
                    f"cages[{k}].diameter: value {cage.diameter:g}: inspection points "
                    f"(rules.standoff {self.rules.standoff:g} m - tolerance "
                    f"{self.rules.standoff_tolerance:g} m from the centre) must clear the net "
                    f"(radius {cage.radius:g} m) by at least {MIN_STANDOFF_CLEARANCE_M} m; "
                    f"raise rules.standoff to {need:g} m or more"
                )
        if self.rules.min_battery >= self.rules.recharge_level:
            raise ValueError(
                f"rules.min_battery ({self.rules.min_battery}) must be below "
                f"rules.recharge_level ({self.rules.recharge_level})"
            )
        return self

    @model_validator(mode="after")
    def _check_geometry(self) -> Scenario:
        """Cages apart, stations and ROV starts clear of every net and above the seabed
        (:mod:`aquachat.world.checks`); one error per problem, naming ids and distances."""
        problems = world_geometry_problems(self.geometry(), self.geometry_limits())
        if problems:
            raise ValidationError.from_exception_data(
                type(self).__name__, [_geometry_error(p) for p in problems]
            )
        return self

    # ------------------------------------------------------------------ geometry
    def geometry_limits(self) -> GeometryLimits:
        """The spacing and clearance limits (m) this world's geometry is checked against."""
        return GeometryLimits(
            standoff_m=self.rules.standoff,
            standoff_tolerance_m=self.rules.standoff_tolerance,
            spacing_margin_m=CAGE_SPACING_MARGIN_M,
            net_clearance_m=NET_CLEARANCE_M,
        )

    def geometry(self) -> WorldGeometry:
        """Positions of cages, stations and ROV starts as arrays (m), for the geometry checks."""
        n = len(self.cages)
        cage_cols = np.array(
            [(c.x, c.y, c.radius, c.net_top, c.net_bottom) for c in self.cages], dtype=float
        ).reshape(n, 5)
        return WorldGeometry(
            cage_ids=tuple(c.id for c in self.cages),
            cage_xy=cage_cols[:, :2],
            cage_radius=cage_cols[:, 2],
            cage_top=cage_cols[:, 3],
            cage_bottom=cage_cols[:, 4],
            station_ids=tuple(s.id for s in self.docking_stations),
            station_xyz=np.array(
                [s.position for s in self.docking_stations], dtype=float
            ).reshape(-1, 3),
            rov_ids=tuple(r.id for r in self.rovs),
            rov_xyz=np.array([r.position for r in self.rovs], dtype=float).reshape(-1, 3),
            seabed_z=self.workspace.seabed_z,
        )

    # ------------------------------------------------------------------ look-ups
    @cached_property
    def cage_by_id(self) -> dict[str, Cage]:
        """Cages keyed by id."""
        return {c.id: c for c in self.cages}

    @cached_property
    def station_by_id(self) -> dict[str, DockingStation]:
        """Docking stations keyed by id."""
        return {s.id: s for s in self.docking_stations}

    @cached_property
    def rov_by_id(self) -> dict[str, ROV]:
        """ROVs keyed by id."""
        return {r.id: r for r in self.rovs}

    @property
    def cage_ids(self) -> tuple[str, ...]:
        """Cage ids in file order."""
        return tuple(c.id for c in self.cages)

    @property
    def station_ids(self) -> tuple[str, ...]:
        """Docking-station ids in file order."""
        return tuple(s.id for s in self.docking_stations)

    @property
    def rov_ids(self) -> tuple[str, ...]:
        """ROV ids in file order."""
        return tuple(r.id for r in self.rovs)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned workspace box ``(lo, hi)`` in m (each shape (3,)), z from seabed to 0."""
        pts = [(c.x - c.radius, c.y - c.radius) for c in self.cages]
        pts += [(c.x + c.radius, c.y + c.radius) for c in self.cages]
        pts += [(s.x, s.y) for s in self.docking_stations]
        pts += [(r.position[0], r.position[1]) for r in self.rovs]
        xy = np.array(pts, dtype=float)
        m = self.workspace.margin
        lo = np.array([xy[:, 0].min() - m, xy[:, 1].min() - m, self.workspace.seabed_z])
        hi = np.array([xy[:, 0].max() + m, xy[:, 1].max() + m, 0.0])
        return lo, hi

    def with_rov(self, rov_id: str, **changes: object) -> Scenario:
        """A copy with one ROV's fields changed (validated again)."""
        if rov_id not in self.rov_by_id:
            raise KeyError(f"no ROV {rov_id!r}; known: {', '.join(self.rov_ids)}")
        data = self.model_dump()
        for r in data["rovs"]:
            if r["id"] == rov_id:
                r.update(changes)
        return Scenario.model_validate(data)
