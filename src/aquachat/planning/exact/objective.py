"""What the exact planner minimises after the fleet's dockings: mission completion time
(makespan, the default: :data:`DEFAULT_OBJECTIVE`), total travel distance (what the paper and
CASES.md minimise; the paper-case benchmarks ask for it explicitly) or physical energy (issue 14,
item 1).

Every objective is a function of the per-ROV routes, each route's value an affine function of
its travel length ``L`` (m) once its discrete shape is fixed (cages ``k``, intermediate dockings
``m``, legs ``k + m + 1``)::

    distance  value = L                                              (m, summed over ROVs)
    makespan  T     = L / v + legs * v / a + sum_cages helix_s + m * recharge_s
                                                                     (s, largest over ROVs)
    energy    E     = P_move * (L / v + legs * v / a) + P_helix * sum_cages helix_s
                      + P_hotel * m * recharge_s                     (Wh, summed over ROVs)

Timing model (:class:`TimingModel`, defaults those of
:class:`aquachat.mission.config.MissionConfig`; the test suite checks they agree): a ``move_to``
leg of length ``L`` is flown on the executor's trapezoidal profile (:mod:`aquachat.guidance.timing`:
accelerate at ``a`` to the cruise speed ``v``, cruise, decelerate), whose duration is exactly
``L / v + v / a`` for ``L >= v^2 / a`` (2.5 m at the defaults) and at most that below (the
difference is ``(sqrt(L / v) - sqrt(v / a))^2 >= 0``): the model is exact or slightly
pessimistic per leg. A crippled ROV flies at ``min(v, incapable_speed)``. The helix of a cage
lasts ``(height / pitch) * hypot(2 pi r, pitch) / helix_speed`` with ``r`` the standoff (the
executor's :class:`~aquachat.guidance.helix.HelixTrajectory`); an intermediate docking adds
``recharge_time_s``. Not modelled: the turn in place before a leg (at most ``pi / turn_rate``,
about 10 s), the RRT* path being longer than the straight leg around nets, waits for station
slots or other ROVs' reservations.

Energy model (a documented proxy of :mod:`aquachat.mission.battery`): the pack supplies the
hotel load (:data:`HOTEL_LOAD_W`, the battery module's 25 W assumption) all the time, plus the
thruster power of steady motion: surge drag ``D(u) = -X_u u - X_uu u |u|`` of the BlueROV2
parameters shared by the four vectored horizontal thrusters at 45 degrees (each ``D / (4 cos
45)``), each drawing the T200 fit ``P = 1.00 |F|^1.5`` (:func:`~aquachat.vehicle.thrusters.
thruster_power`); at the cruise speed for travel and at the helix speed for inspections.
Acceleration, vertical thrust and currents are not modelled.

Because each route's value is affine in its length with a slope that does not depend on the
route, for a fixed cage subset, docking count and final station the least-distance route also
has the least value: the exact search keeps its per-part routes and combines them with the
objective's aggregation (sum or max). In count mode (``move_cost_per_m == 0``, the docking count
of a route fixed by its length) this makes each objective exact; with travel costing battery
the per-part route is the least-distance one, which is not proven best for time or energy.

Makespan tolerance (:data:`DEFAULT_MAKESPAN_TOLERANCE_S`, :func:`makespan_tolerance`). A
min-max objective is flat: many plans finish within seconds of the least makespan and may
travel much less (``farm-w7``: 0.23 s more for 21.5 m less). With the makespan objective the
exact mode returns the plan of least total travel among the fewest-docking plans whose
makespan is at most the least + the tolerance (:mod:`~aquachat.planning.exact.search`).
Not for the energy objective: with the dockings fixed, a fleet's energy is its total travel
times one slope (``move_w / v``) plus helices, dockings and ``v / a`` per leg, which barely
differ between plans, so energy and travel rank plans alike (the same plan on every paper
world and ``farm-w7``) and there is no trade to tolerate.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

from aquachat.planning.exact.problem import Problem, RovSpec
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.thrusters import thruster_power

__all__ = [
    "DEFAULT_MAKESPAN_TOLERANCE_S",
    "DEFAULT_OBJECTIVE",
    "HOTEL_LOAD_W",
    "OBJECTIVES",
    "ObjectiveModel",
    "ObjectiveName",
    "TimingModel",
    "makespan_tolerance",
    "objective_model",
]

ObjectiveName = Literal["distance", "makespan", "energy"]
#: The objectives :func:`~aquachat.planning.exact.plan_exact` accepts.
OBJECTIVES: tuple[str, ...] = ("distance", "makespan", "energy")
#: The objective of :func:`~aquachat.planning.exact.plan_exact`, ``api.plan``, ``aquachat plan``
#: and ``aquachat mission`` when none is given: a fleet exists to work in parallel, so the
#: mission's completion time (issue 14). The paper's figures are distances: the code that
#: reproduces them passes ``objective="distance"``.
DEFAULT_OBJECTIVE: ObjectiveName = "makespan"
#: Makespan tolerance (s) of the makespan objective when none is given: among the
#: fewest-docking plans whose makespan is within it of the least, the exact mode returns the one
#: of least total travel. Absolute, in seconds, because it is a statement about the timing
#: model's resolution, which does not grow with the mission: the model counts ``v / a`` = 5 s
#: of acceleration per leg (at the executor's 0.5 m/s and 0.1 m/s^2), exact for legs of
#: ``v^2 / a`` = 2.5 m or more and up to those 5 s pessimistic below; it leaves out the turn in
#: place before each leg (up to ``pi / turn_rate`` = 10.5 s). Two modelled makespans within
#: one leg's acceleration time are not told apart by the flight, so the default trades at most
#: 5 s of modelled mission time (0.1-0.2 % of the paper worlds' 2400-4800 s) for less travel:
#: ``farm-w7`` 3489.75 s and 210.95 m instead of 3489.52 s and 232.46 m. Larger tolerances are
#: a choice of the operator (``--makespan-tolerance``).
DEFAULT_MAKESPAN_TOLERANCE_S: float = 5.0
#: Hotel load (W): the value of :data:`aquachat.mission.battery.HOTEL_LOAD_W` (planning may not
#: import the mission package; a test checks they agree).
HOTEL_LOAD_W: float = 25.0
_UNITS = {"distance": "m", "makespan": "s", "energy": "Wh"}


@dataclass(frozen=True)
class TimingModel:
    """The executor's timing settings the makespan and energy objectives read (SI units).

    Attributes
    ----------
    cruise_speed : float
        ``move_to`` cruise speed, m/s.
    accel : float
        ``move_to`` acceleration and deceleration, m/s^2.
    helix_pitch : float
        Vertical distance per helix turn, m.
    helix_speed : float
        Speed along the helix, m/s.
    recharge_time_s : float
        Time at an intermediate station, s.
    incapable_speed : float
        Cruise speed of an ROV without 4-DOF control, m/s.
    hotel_w : float
        Constant electrical load, W.
    """

    cruise_speed: float = 0.5
    accel: float = 0.1
    helix_pitch: float = 0.5
    helix_speed: float = 0.25
    recharge_time_s: float = 0.0
    incapable_speed: float = 0.25
    hotel_w: float = HOTEL_LOAD_W

    def __post_init__(self) -> None:
        for name in ("cruise_speed", "accel", "helix_pitch", "helix_speed", "incapable_speed"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"TimingModel.{name} = {v!r}: must be a finite number > 0")
        for name in ("recharge_time_s", "hotel_w"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"TimingModel.{name} = {v!r}: must be a finite number >= 0")

    @classmethod
    def from_settings(cls, settings: object) -> TimingModel:
        """The timing model of any object with :class:`TimingModel`'s attribute names (a
        :class:`aquachat.mission.config.MissionConfig`); missing ones, and those set to None
        (``MissionConfig.hotel_w``: the battery module's default), keep the defaults."""
        names = ("cruise_speed", "accel", "helix_pitch", "helix_speed", "recharge_time_s",
                 "incapable_speed", "hotel_w")
        given = {n: getattr(settings, n, None) for n in names}
        return cls(**{n: float(v) for n, v in given.items() if v is not None})

    def helix_s(self, height_m: float, radius_m: float) -> float:
        """Duration (s) of the helix over ``height_m`` at horizontal radius ``radius_m``."""
        turns = abs(height_m) / self.helix_pitch
        return turns * math.hypot(2.0 * math.pi * radius_m, self.helix_pitch) / self.helix_speed


def _motion_power_w(speed: float) -> float:
    """Thruster power (W) of steady surge at ``speed`` m/s (module docstring)."""
    p = BlueROV2Params()
    drag = -p.linear_damping[0] * speed - p.quadratic_damping[0] * speed * abs(speed)
    per = drag / (4.0 * math.cos(math.pi / 4.0))
    return float(4.0 * thruster_power([per])[0])


@dataclass(frozen=True)
class ObjectiveModel:
    """An objective over per-ROV routes (module docstring).

    Attributes
    ----------
    name : {"distance", "makespan", "energy"}
        The objective.
    timing : TimingModel
        Timing and power settings.
    helix_s : tuple of float
        Per cage of the problem (intent order): helix duration (s).
    move_w, helix_w : float
        Electrical power (W, hotel load included) while moving and while inspecting.
    """

    name: str
    timing: TimingModel
    helix_s: tuple[float, ...]
    move_w: float
    helix_w: float

    @property
    def unit(self) -> str:
        """Unit of the value: ``"m"``, ``"s"`` or ``"Wh"``."""
        return _UNITS[self.name]

    @property
    def uses_max(self) -> bool:
        """True when the fleet's value is the largest route value (makespan), else the sum."""
        return self.name == "makespan"

    def aggregate(self, values: Iterable[float]) -> float:
        """The fleet's value from the route values."""
        vals = list(values)
        if self.uses_max:
            return max(vals, default=0.0)
        return math.fsum(vals)

    def speed(self, rv: RovSpec) -> float:
        """Cruise speed (m/s) of one ROV."""
        t = self.timing
        return t.cruise_speed if rv.capable else min(t.cruise_speed, t.incapable_speed)

    def route_value(self, rv: RovSpec, length_m: float, cages: Sequence[int], dockings: int,
                    legs: int) -> float:
        """Value of one route: ``length_m`` of travel over ``legs`` legs, the helices of
        ``cages`` and ``dockings`` intermediate dockings (m, s or Wh)."""
        if self.name == "distance":
            return length_m
        t = self.timing
        v = self.speed(rv)
        move_s = length_m / v + legs * v / t.accel
        helix = math.fsum(self.helix_s[c] for c in cages)
        wait = dockings * t.recharge_time_s
        if self.name == "makespan":
            return move_s + helix + wait
        return (self.move_w * move_s + self.helix_w * helix + t.hotel_w * wait) / 3600.0

    def part_bound(self, P: Problem, rv: RovSpec, subset: Iterable[int], final: int,
                   length_lb: float) -> float:
        """Lower bound of the value of any route of ``rv`` over ``subset`` ending at station
        ``final`` whose length is at least ``length_lb`` (m)."""
        cages = tuple(subset)
        if not cages:
            if rv.capable and rv.at_station == final:
                return 0.0
            return self.route_value(rv, length_lb, (), 0, 1)
        if P.count_mode:
            m = rv.least_dockings(len(cages)) or 0
        else:
            m = 0
        return self.route_value(rv, length_lb, cages, m, len(cages) + m + 1)

    def fleet_bound(self, P: Problem, distance_lb: float) -> float:
        """A lower bound of the fleet's value of any plan whose total travel is at least
        ``distance_lb`` (m): for the sum objectives every cage's helix and incoming leg, the
        total travel at the fastest speed; for the makespan the helix work shared evenly by
        the ROVs that can inspect (and no less than the longest single helix)."""
        if self.name == "distance":
            return distance_lb
        t = self.timing
        helix = math.fsum(self.helix_s)
        if self.name == "makespan":
            q = sum(1 for rv in P.rovs if rv.inspects)
            return max(helix / max(q, 1), max(self.helix_s, default=0.0))
        v = t.cruise_speed
        move_s = distance_lb / v + P.n_cages * v / t.accel
        return (self.move_w * move_s + self.helix_w * helix) / 3600.0


def makespan_tolerance(value: float | None, objective: str) -> float:
    """The makespan tolerance (s) :func:`~aquachat.planning.exact.plan_exact` applies.

    Parameters
    ----------
    value : float or None
        The tolerance asked for (s); None: :data:`DEFAULT_MAKESPAN_TOLERANCE_S` for the
        makespan objective, 0 for the others.
    objective : str
        The objective.

    Returns
    -------
    float
        The tolerance (s): 0 for the distance and energy objectives.

    Raises
    ------
    ValueError
        ``value`` is not a finite number >= 0 s (bools refused), or is > 0 for another
        objective than the makespan (the message names the field, the value and the limit).
    """
    if value is None:
        return DEFAULT_MAKESPAN_TOLERANCE_S if objective == "makespan" else 0.0
    if (isinstance(value, bool) or not isinstance(value, int | float)
            or not math.isfinite(value) or value < 0):
        raise ValueError(f"makespan_tolerance_s = {value!r}: must be a finite number >= 0 s")
    if value > 0 and objective != "makespan":
        raise ValueError(f"makespan_tolerance_s = {value!r}: applies to the makespan objective "
                         f"only, not {objective!r}")
    return float(value)


def objective_model(P: Problem, name: str = "distance",
                    timing: TimingModel | None = None) -> ObjectiveModel:
    """The :class:`ObjectiveModel` ``name`` for problem ``P`` (helix durations at the
    problem's standoff).

    Raises
    ------
    ValueError
        ``name`` is not one of :data:`OBJECTIVES`.
    """
    if name not in OBJECTIVES:
        raise ValueError(f"objective = {name!r}: must be one of {', '.join(OBJECTIVES)}")
    t = timing if timing is not None else TimingModel()
    helix = tuple(t.helix_s(zi[0] - zi[1], P.standoff_m) for zi in P.cage_z_entry)
    return ObjectiveModel(name, t, helix, t.hotel_w + _motion_power_w(t.cruise_speed),
                          t.hotel_w + _motion_power_w(t.helix_speed))
