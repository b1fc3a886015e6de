"""The planning problem the exact planner solves: geometry, battery and stations of one world
and intent, in the form the search reads (scenario frame, m; battery in percent).

Directions are indexed ``0`` = top-to-bottom and ``1`` = bottom-to-top; cages ``0 .. n - 1``
in the intent's order, stations ``0 .. n_stations - 1`` in the world's order.

*Lower-bound legs* (:class:`LowerBoundLegs`) are the least distances between the two sets a
leg joins: an exit or entry point of a cage lies anywhere on the circle of radius ``standoff``
around the cage centre, at the depth the direction gives, so a point-circle leg is
``sqrt((|p - c| - r)^2 + dz^2)`` and a circle-circle leg ``sqrt(gap^2 + dz^2)``. The tables are
nested tuples (not numpy arrays) because the search reads them one scalar at a time in its
inner loops, where tuple indexing is about twice as fast as numpy element access.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from aquachat.planning.controllability import is_capable, lost_dofs
from aquachat.planning.docking import forced_stations
from aquachat.planning.intent import MissionIntent
from aquachat.world.models import ROV, Scenario

__all__ = [
    "UNLIMITED",
    "InfeasibleMission",
    "LowerBoundLegs",
    "Problem",
    "RovSpec",
    "dense_table_bytes",
    "lazy_row_bytes",
    "precheck",
    "station_table_bytes",
]

#: Stand-in for "no limit" in inspection counts (a count no route reaches).
UNLIMITED = 10**6
_CHECK_EVERY = 65_536  # table entries between two deadline checks while building the tables


class InfeasibleMission(ValueError):
    """No plan passes the hard rules for this world and intent; ``reason`` says why."""

    def __init__(self, reason: str):
        self.reason = reason
        super().__init__(reason)


@dataclass(frozen=True)
class RovSpec:
    """What the search needs of one ROV (derived from the world and the intent).

    Attributes
    ----------
    id : str
        ROV id.
    start : (float, float, float)
        Start position (m).
    start_battery : float
        Battery at the start (percent), after the intent's caps.
    capable : bool
        4-DOF controllable (rule 6); False: it only docks.
    idle : bool
        Told to stay idle.
    allowed, required : frozenset of int
        Cages it may inspect / must inspect.
    ordered : tuple of int
        Cages it must inspect in this order (empty: no order).
    exclusive : bool
        Its assignment is exclusive (it inspects the required cages only).
    start_inspections : int
        Inspections on the start charge (count mode); ``-1`` when it may not even move,
        :data:`UNLIMITED` when inspections are free.
    charge_inspections : int
        Inspections per full charge (:data:`UNLIMITED` when inspections are free).
    at_station : int or None
        The station it starts docked at.
    failed_thrusters : tuple of int
        Failed thruster numbers.
    lost_dofs : tuple of str
        Degrees of freedom lost (incapable ROVs only).
    leg_start_cage : tuple
        ``[j][d]``: lower-bound leg from the start to the entry of cage ``j`` in direction
        ``d`` (m).
    leg_start_station : tuple of float
        ``[s]``: straight distance from the start to station ``s`` (m).
    forced_station : int or None
        Rule 6: the station an incapable ROV must dock at.
    """

    id: str
    start: tuple[float, float, float]
    start_battery: float
    capable: bool
    idle: bool
    allowed: frozenset[int]
    required: frozenset[int]
    ordered: tuple[int, ...]
    exclusive: bool
    start_inspections: int
    charge_inspections: int
    at_station: int | None
    failed_thrusters: tuple[int, ...]
    lost_dofs: tuple[str, ...]
    leg_start_cage: tuple[tuple[float, float], ...]
    leg_start_station: tuple[float, ...]
    forced_station: int | None = None

    def least_dockings(self, k: int) -> int | None:
        """Least number of intermediate dockings for ``k`` inspections (None: impossible)."""
        if k <= max(self.start_inspections, 0):
            return 0
        if self.charge_inspections <= 0:
            return None
        return math.ceil((k - max(self.start_inspections, 0)) / self.charge_inspections)

    @property
    def inspects(self) -> bool:
        """True when this ROV can inspect at least one cage."""
        return self.capable and not self.idle and bool(self.allowed) and (
            self.start_inspections >= 1
            or (self.charge_inspections >= 1 and self.start_inspections >= 0))


@dataclass(frozen=True)
class LowerBoundLegs:
    """Lower-bound leg lengths (m) between cage exits/entries and stations.

    Attributes
    ----------
    cage_cage : tuple
        ``[i][di][j][dj]``: exit of cage ``i`` flown in direction ``di`` -> entry of cage ``j``
        in direction ``dj``; ``inf`` when ``i == j``.
    cage_station : tuple
        ``[i][d][s]``: exit of cage ``i`` (direction ``d``) -> station ``s``.
    station_cage : tuple
        ``[s][j][d]``: station ``s`` -> entry of cage ``j`` (direction ``d``).
    station_station : tuple
        ``[s][t]``: station ``s`` -> station ``t``.
    via_dock : tuple
        ``[i][di][j][dj]``: exit ``(i, di)`` -> the best station -> entry ``(j, dj)``.
    via_dock_station : tuple
        ``[i][di][j][dj]``: that best station's index.
    """

    cage_cage: tuple[tuple[tuple[tuple[float, float], ...], ...], ...]
    cage_station: tuple[tuple[tuple[float, ...], ...], ...]
    station_cage: tuple[tuple[tuple[float, float], ...], ...]
    station_station: tuple[tuple[float, ...], ...]
    via_dock: tuple[tuple[tuple[tuple[float, float], ...], ...], ...]
    via_dock_station: tuple[tuple[tuple[tuple[int, int], ...], ...], ...]


def _freeze(nested: list) -> tuple:
    """Nested lists -> nested tuples (same values)."""
    return tuple(_freeze(x) if isinstance(x, list) else x for x in nested)


def _cage_cage_row(i: int, cage_xy: list[tuple[float, float]],
                   z_entry: list[tuple[float, float]], z_exit: list[tuple[float, float]],
                   r: float) -> list[list[list[float]]]:
    """``[di][j][dj]``: lower-bound legs (m) from the exit of cage ``i`` to every entry."""
    n = len(cage_xy)
    row = [[[math.inf, math.inf] for _ in range(n)] for _ in range(2)]
    for j in range(n):
        if i == j:
            continue
        dc = math.dist(cage_xy[i], cage_xy[j])
        g = dc - 2 * r if dc >= 2 * r else 0.0
        for di in range(2):
            for dj in range(2):
                dz = z_exit[i][di] - z_entry[j][dj]
                row[di][j][dj] = math.sqrt(g * g + dz * dz)
    return row


def _via_dock_rows(i: int, cage_station: list, station_cage: list, n: int,
                   ns: int) -> tuple[list[list[list[float]]], list[list[list[int]]]]:
    """``[di][j][dj]``: the least exit ``(i, di)`` -> station -> entry ``(j, dj)`` legs (m) and
    that station's index."""
    via = [[[math.inf, math.inf] for _ in range(n)] for _ in range(2)]
    via_station = [[[0, 0] for _ in range(n)] for _ in range(2)]
    for di in range(2):
        out_i = cage_station[i][di]
        for j in range(n):
            for dj in range(2):
                s_best = min(range(ns), key=lambda q: out_i[q] + station_cage[q][j][dj])
                via[di][j][dj] = out_i[s_best] + station_cage[s_best][j][dj]
                via_station[di][j][dj] = s_best
    return via, via_station


def _station_legs(cage_xy: list[tuple[float, float]], z_entry: list[tuple[float, float]],
                  z_exit: list[tuple[float, float]], station_xy: list[tuple[float, float]],
                  r: float) -> tuple[list, list]:
    """``cage_station[i][d][s]`` and ``station_cage[s][i][d]`` lower-bound legs (m)."""
    n, ns = len(cage_xy), len(station_xy)
    cage_station = [[[0.0] * ns for _ in range(2)] for _ in range(n)]
    station_cage = [[[0.0, 0.0] for _ in range(n)] for _ in range(ns)]
    for i in range(n):
        for s in range(ns):
            h = abs(math.dist(cage_xy[i], station_xy[s]) - r)
            for d in range(2):
                cage_station[i][d][s] = math.hypot(h, z_exit[i][d])
                station_cage[s][i][d] = math.hypot(h, z_entry[i][d])
    return cage_station, station_cage


def dense_table_bytes(n_cages: int, n_stations: int) -> int:
    """Estimated memory (bytes) of the dense :class:`LowerBoundLegs` tables: ``4 n^2`` entries
    in each of ``cage_cage`` and ``via_dock`` (a float object and a tuple slot each, 32 B),
    ``4 n^2`` small-int slots of ``via_dock_station`` (8 B) and the tuple headers, plus the
    ``O(n * n_stations)`` station tables."""
    n, ns = int(n_cages), int(n_stations)
    return 4 * n * n * (32 + 32 + 8) + 3 * 2 * n * n * 72 + station_table_bytes(n, ns)


def station_table_bytes(n_cages: int, n_stations: int) -> int:
    """Estimated memory (bytes) of the station tables (``4 n * n_stations`` floats, 32 B each,
    and their lists)."""
    n, ns = int(n_cages), int(n_stations)
    return 4 * n * ns * 32 + 6 * n * 72 + ns * ns * 32


def _lower_bound_legs(cage_xy: list[tuple[float, float]],
                      z_entry: list[tuple[float, float]], z_exit: list[tuple[float, float]],
                      station_xy: list[tuple[float, float]], standoff: float,
                      check: Callable[[], None] | None = None) -> LowerBoundLegs:
    """The tables of :class:`LowerBoundLegs` (m) for circles of radius ``standoff``.

    ``check`` (optional) is called every :data:`_CHECK_EVERY` table entries or so (it raises
    to stop the build, e.g. at the planner's deadline)."""
    n, ns, r = len(cage_xy), len(station_xy), standoff
    every = max(1, _CHECK_EVERY // max(1, 4 * n * (ns + 1)))
    cage_cage = []
    for i in range(n):
        if check is not None and i % every == every - 1:
            check()
        cage_cage.append(_cage_cage_row(i, cage_xy, z_entry, z_exit, r))
    cage_station, station_cage = _station_legs(cage_xy, z_entry, z_exit, station_xy, r)
    station_station = [[math.dist(a, b) for b in station_xy] for a in station_xy]
    via, via_station = [], []
    for i in range(n):
        if check is not None and i % every == every - 1:
            check()
        row, srow = _via_dock_rows(i, cage_station, station_cage, n, ns)
        via.append(row)
        via_station.append(srow)
    return LowerBoundLegs(_freeze(cage_cage), _freeze(cage_station), _freeze(station_cage),
                          _freeze(station_station), _freeze(via), _freeze(via_station))


class _LazyRows:
    """Rows ``[i]`` of an ``n x ...`` leg table computed on first use by ``make(i)`` (the
    same code as the dense tables, so the same values) and kept in a least-recently-used
    cache of at most ``max_rows`` rows."""

    def __init__(self, n: int, make: Callable[[int], Any], max_rows: int):
        self.n = n
        self.make = make
        self.max_rows = max(1, int(max_rows))
        self.cache: OrderedDict[int, Any] = OrderedDict()

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i: int) -> Any:
        row = self.cache.get(i)
        if row is None:
            if not 0 <= i < self.n:
                raise IndexError(i)
            row = self.make(i)
            self.cache[i] = row
            if len(self.cache) > self.max_rows:
                self.cache.popitem(last=False)
        else:
            self.cache.move_to_end(i)
        return row


class _RowView:
    """Item ``k`` of every row of a :class:`_LazyRows` whose rows are tuples."""

    def __init__(self, rows: _LazyRows, k: int):
        self.rows, self.k = rows, k

    def __len__(self) -> int:
        return len(self.rows)

    def __getitem__(self, i: int) -> Any:
        return self.rows[i][self.k]


def lazy_row_bytes(n_cages: int) -> int:
    """Estimated memory (bytes) of one cached row of each lazy ``n x ...`` table
    (``cage_cage``, ``via_dock``, ``via_dock_station``: ``4 n`` entries each)."""
    n = int(n_cages)
    return 4 * n * (32 + 32 + 8) + 3 * 2 * n * 72


def _lazy_lower_bound_legs(cage_xy: list[tuple[float, float]],
                           z_entry: list[tuple[float, float]],
                           z_exit: list[tuple[float, float]],
                           station_xy: list[tuple[float, float]], standoff: float,
                           max_rows: int) -> LowerBoundLegs:
    """:class:`LowerBoundLegs` whose ``n x n`` tables are computed row by row on demand
    (:class:`_LazyRows`, at most ``max_rows`` rows of each kept); the station tables are
    dense (``O(n * n_stations)``). Values are those of :func:`_lower_bound_legs`."""
    n, ns, r = len(cage_xy), len(station_xy), standoff
    cage_station, station_cage = _station_legs(cage_xy, z_entry, z_exit, station_xy, r)
    cage_station_t, station_cage_t = _freeze(cage_station), _freeze(station_cage)
    station_station = _freeze([[math.dist(a, b) for b in station_xy] for a in station_xy])
    cage_cage = _LazyRows(n, lambda i: _freeze(_cage_cage_row(i, cage_xy, z_entry, z_exit, r)),
                          max_rows)
    via_pairs = _LazyRows(n, lambda i: tuple(
        _freeze(t) for t in _via_dock_rows(i, cage_station_t, station_cage_t, n, ns)), max_rows)
    via, via_station = _RowView(via_pairs, 0), _RowView(via_pairs, 1)
    return LowerBoundLegs(cage_cage, cage_station_t, station_cage_t,  # type: ignore[arg-type]
                          station_station, via, via_station)  # type: ignore[arg-type]


class Problem:
    """One world and intent as the exact planner reads them.

    Parameters
    ----------
    scenario, intent, min_dockings
        The world, the intent and whether dockings are minimised first.
    lazy_rows : int, optional
        None (default): dense leg tables. Else the ``n x n`` tables are computed per row on
        demand, at most this many rows of each kept (:func:`lazy_row_bytes` bytes per row).
    check : callable, optional
        Called now and then while the dense tables are built; it raises to stop the build
        (the planner's deadline).

    Attributes
    ----------
    scenario, intent, rules
        The inputs (``rules`` is ``scenario.rules``).
    min_dockings : bool
        Minimise the fleet's dockings first (count mode only).
    standoff_m : float
        Radius of the inspection circles (m).
    move_cost_per_m : float
        Battery points per metre of travel; 0 is *count mode* (``count_mode``), where only
        inspections cost battery and the docking count per route is fixed by its length.
    cage_ids : tuple of str
        The cages to inspect, in the intent's order (index = cage number).
    cage_xy : list of (float, float)
        Cage centres (m).
    cage_z_entry, cage_z_exit : list of (float, float)
        ``[j][d]``: depth (m) where the helix of cage ``j`` in direction ``d`` starts / ends.
    station_ids, station_xy
        Docking stations and their positions (m); stations are at z = 0.
    n_cages, n_stations : int
        Sizes.
    rovs_per_station : int
        Most ROVs that may end at one station (1 while #ROVs <= #stations).
    legs : LowerBoundLegs
        Lower-bound leg lengths (m): dense tables, or (``lazy_rows`` given) the ``n x n``
        tables computed row by row on demand with at most ``lazy_rows`` rows cached (same
        values).
    dense : bool
        True when the tables are dense.
    rovs : list of RovSpec
        The world's ROVs, in world order.
    """

    def __init__(self, scenario: Scenario, intent: MissionIntent, min_dockings: bool = True,
                 *, lazy_rows: int | None = None, check: Callable[[], None] | None = None):
        self.scenario = scenario
        self.min_dockings = min_dockings
        self.intent = intent
        rules = scenario.rules
        self.rules = rules
        self.standoff_m = float(rules.standoff)
        self.move_cost_per_m = float(rules.move_cost_per_m)
        self.count_mode = self.move_cost_per_m == 0.0
        self.cage_ids: tuple[str, ...] = tuple(intent.cages)
        cages = [scenario.cage_by_id[c] for c in self.cage_ids]
        self.cage_xy = [(c.x, c.y) for c in cages]
        self.cage_z_entry = [(c.net_top, c.net_bottom) for c in cages]
        self.cage_z_exit = [(c.net_bottom, c.net_top) for c in cages]
        self.station_ids = scenario.station_ids
        self.station_xy = [(s.x, s.y) for s in scenario.docking_stations]
        self.n_cages, self.n_stations = len(cages), len(self.station_xy)
        nr = len(scenario.rovs)
        self.rovs_per_station = (1 if nr <= self.n_stations
                                 else math.ceil(nr / self.n_stations))
        if lazy_rows is None:
            self.legs = _lower_bound_legs(self.cage_xy, self.cage_z_entry, self.cage_z_exit,
                                          self.station_xy, self.standoff_m, check)
        else:
            self.legs = _lazy_lower_bound_legs(self.cage_xy, self.cage_z_entry,
                                               self.cage_z_exit, self.station_xy,
                                               self.standoff_m, lazy_rows)
        self.dense = lazy_rows is None
        forced = forced_stations(scenario)
        self.rovs = [
            replace(r, forced_station=self.station_ids.index(forced[r.id][0]))
            if r.id in forced else r
            for r in (self._rov(rv) for rv in scenario.rovs)
        ]

    def densify(self, check: Callable[[], None] | None = None) -> None:
        """Replace lazy leg tables by the dense ones (same values); ``check`` as for the
        constructor (when it raises, the lazy tables stay)."""
        if not self.dense:
            self.legs = _lower_bound_legs(self.cage_xy, self.cage_z_entry, self.cage_z_exit,
                                          self.station_xy, self.standoff_m, check)
            self.dense = True

    def _start_inspections(self, start_battery: float) -> int:
        """Inspections an ROV can make on its start charge (-1: it may not even move)."""
        cost, mn = self.rules.inspection_cost, self.rules.min_battery
        if start_battery < mn:
            return -1
        if cost == 0:
            return UNLIMITED
        return int(math.floor((start_battery - mn) / cost + 1e-9))

    def _rov(self, rv: ROV) -> RovSpec:
        sc, it, rules = self.scenario, self.intent, self.rules
        b0 = float(it.start_battery(sc, rv.id))
        capable = is_capable(rv.K, rv.health_factors)
        idle = rv.id in it.idle_rovs
        index = {c: i for i, c in enumerate(self.cage_ids)}
        allowed = frozenset(index[c] for c in self.cage_ids if it.may_inspect(sc, rv.id, c))
        a = it.assignment_for(rv.id)
        required = frozenset(index[c] for c in a.cages) if a is not None else frozenset()
        ordered = tuple(index[c] for c in a.cages) if a is not None and a.ordered else ()
        kc = UNLIMITED if rules.inspection_cost == 0 else rules.inspections_per_charge
        x, y, z = (float(v) for v in rv.position)
        at_station = None
        tol = rules.station_tolerance
        for s, (sx, sy) in enumerate(self.station_xy):
            if math.hypot(x - sx, y - sy) <= tol and abs(z) <= tol:
                at_station = s
                break
        r = self.standoff_m
        leg_start_cage = []
        for j in range(self.n_cages):
            h = abs(math.dist((x, y), self.cage_xy[j]) - r)
            leg_start_cage.append((math.hypot(h, z - self.cage_z_entry[j][0]),
                                   math.hypot(h, z - self.cage_z_entry[j][1])))
        leg_start_station = tuple(math.sqrt((x - sx) ** 2 + (y - sy) ** 2 + z * z)
                                  for sx, sy in self.station_xy)
        return RovSpec(rv.id, (x, y, z), b0, capable, idle, allowed, required, ordered,
                       a.exclusive if a is not None else False, self._start_inspections(b0),
                       kc, at_station, tuple(rv.failed_thrusters),
                       () if capable else lost_dofs(rv.K, rv.health_factors),
                       tuple(leg_start_cage), leg_start_station)

    def describe_rov(self, rv: RovSpec) -> str:
        """One phrase on what an ROV can do (battery, thrusters, idle)."""
        per = "unlimited" if rv.charge_inspections >= UNLIMITED else str(rv.charge_inspections)
        failed = ", ".join(map(str, rv.failed_thrusters))
        if not rv.capable:
            lost = f", {'/'.join(rv.lost_dofs)} lost" if rv.lost_dofs else ""
            return (f"{rv.id} (thrusters {failed} failed{lost}: not "
                    f"4-DOF controllable, so it docks at once without inspecting)")
        k0 = ("unlimited" if rv.start_inspections >= UNLIMITED
              else str(max(rv.start_inspections, 0)))
        txt = (f"{rv.id} ({rv.start_battery:g} %: {k0} inspection(s) on its start charge, "
               f"{per} per charge")
        if rv.failed_thrusters:
            txt += f"; thrusters {failed} failed but 4-DOF kept"
        if rv.idle:
            txt += "; told to stay idle"
        return txt + ")"


def _precheck_rov(P: Problem, rv: RovSpec) -> None:
    """Raise :class:`InfeasibleMission` when one ROV cannot do what it is assigned."""
    mn = P.rules.min_battery
    names = ", ".join(P.cage_ids[c] for c in sorted(rv.required))
    if rv.required and not rv.capable:
        raise InfeasibleMission(
            f"{rv.id} is assigned {names} but cannot inspect: {P.describe_rov(rv)} "
            f"(RULES rule 6)")
    if rv.required:
        m = rv.least_dockings(len(rv.required))
        if rv.start_inspections < 0 or m is None:
            raise InfeasibleMission(
                f"{rv.id} is assigned {names} but its battery cannot do it: it starts at "
                f"{rv.start_battery:g} % and each inspection costs "
                f"{P.rules.inspection_cost:g} points with the level kept >= {mn:g} % "
                f"(recharge to {P.rules.recharge_level:g} %)")
    must_move = (not rv.capable) or rv.at_station is None
    if must_move and rv.start_battery < mn:
        raise InfeasibleMission(
            f"{rv.id} starts at {rv.start_battery:g} % battery, below the {mn:g} % minimum: "
            f"even its docking move would break the battery rule")


def precheck(P: Problem) -> None:
    """Raise :class:`InfeasibleMission` for the infeasibilities visible before any search:
    intent problems, assignments an ROV cannot do, cages no ROV can inspect."""
    probs = P.intent.problems(P.scenario)
    if probs:
        raise InfeasibleMission("the intent does not fit the world: " + "; ".join(probs))
    for rv in P.rovs:
        _precheck_rov(P, rv)
    for c in range(P.n_cages):
        if any(c in rv.allowed and rv.inspects for rv in P.rovs):
            continue
        why = []
        for rv in P.rovs:
            if not rv.capable:
                why.append(f"{rv.id} is not 4-DOF controllable")
            elif rv.idle:
                why.append(f"{rv.id} must stay idle")
            elif c not in rv.allowed:
                why.append(f"{rv.id} is not allowed to by the instruction")
            else:
                why.append(f"{rv.id}'s battery ({rv.start_battery:g} %) allows no inspection")
        raise InfeasibleMission(f"no ROV can inspect {P.cage_ids[c]}: " + "; ".join(why))
