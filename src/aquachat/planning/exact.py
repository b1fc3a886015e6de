"""The exact mission planner: the valid plan of least total travel distance (RULES.md).

:func:`plan_exact` turns a world and a :class:`~aquachat.planning.intent.MissionIntent` into a
:class:`~aquachat.planning.plan.Plan` that passes every hard rule of RULES.md section 3 and the
soft rules of section 4 (no cage twice, no docking beyond the needed number, ``move_to`` z at the
helix start, BatteryStatus/ThrusterStatus as the rollout computes them), together with a lower
bound on the optimum and the gap.

Model (scenario frame, m)
-------------------------
Travel distance is what :func:`aquachat.planning.rollout.rollout` counts: the straight 3-D legs
of the ``move_to`` actions (the helix is not travel). A cage visit is ``move_to`` a point on
the circle of radius ``rules.standoff`` around the cage centre at the helix start depth
(``net_top`` for top-to-bottom, ``net_bottom`` for bottom-to-top) and one helix to the other end
of the net at the same ``x, y``. The discrete choices are: which ROV inspects which cage, the
order, where (before which inspection, at which station) to dock, the direction of the first
helix after every docking (the others alternate, rule 4), and the final stations (pairwise
distinct while #ROVs <= #stations, else at most ``ceil(#ROVs / #stations)`` each). The
continuous choices are the angles of the inspection points (:mod:`aquachat.planning.exact_geom`).

Battery (rule 5): with ``move_cost_per_m == 0`` an ROV can inspect ``k0 = floor((b0 - min) /
cost)`` cages on its start charge and ``kc = rules.inspections_per_charge`` after each docking;
a route with ``k`` inspections gets exactly the least number of intermediate dockings
``m(k) = ceil((k - k0) / kc)`` (0 when ``k <= k0``): docking more is never needed (soft rule
"no docking that is not needed"). With ``move_cost_per_m > 0`` dockings are free in number and
the battery is tracked leg by leg; the search uses lower-bound leg lengths (optimistic) and every
refined route is checked with its true legs (routes that fail are dropped).

Objective
---------
Lexicographic: (1) the fleet's number of intermediate dockings (when ``minimize_dockings`` and
``move_cost_per_m == 0``; a docking is "needed" only when the fleet's charges cannot cover the
cages otherwise, CASES S2), (2) the total travel distance, (3) the makespan proxy, the largest
per-ROV distance (ties within 1e-9 relative).

Search and optimality
---------------------
*Exact mode* (small instances: the paper's worlds): for every ROV, every ordered sequence of
allowed cages is scored by a dynamic programme over (direction, inspections left on the charge,
dockings used) with *lower-bound legs*: the least distance between the two sets a leg joins
(point-circle ``sqrt((|p - c| - r)^2 + dz^2)``, circle-circle ``sqrt(gap^2 + dz^2)``). Work
splits (cage subsets and final stations per ROV) are then processed best-first by the sum of
these bounds; for each ROV part the discrete routes are refined (optimal angles by coordinate
descent) in increasing order of their bound until the bound of the next one reaches the best
refined length. Every route refined also gets a certified lower bound (Frank-Wolfe bound of the
convex disk relaxation, :mod:`~aquachat.planning.exact_geom`). The reported lower bound is the
minimum, over all discrete solutions, of either their certified bound (refined ones) or their
leg bound (pruned ones), so it is valid for the whole problem, and ``optimal`` is reported only
when ``(upper - lower) <= 1e-6 * upper``: then the plan is globally optimal over every discrete
choice and every point on the circles (up to that tolerance and the 1e-6 m rounding of the
written coordinates). Ties in total distance (1e-9 relative) go to the smaller makespan (the
largest per-ROV distance).

*Heuristic mode* (instances with more than :data:`EXACT_MAX_SEQUENCES` ordered sequences, e.g.
10 ROVs x 50 cages x 4 stations, or when the exact mode runs out of time before finding a plan):
cheapest insertion (centre distances), then local search (relocation of one cage to a position
next to one of its 8 nearest cages or to either end of any allowed route, best move per cage;
2-opt inside routes) and a deterministic large-neighbourhood search (remove each cage with its
3 nearest cages, reinsert them one by one at their cheapest places, keep improvements), all
scored by the docking dynamic programme on lower-bound legs plus a large penalty per docking
(so the fleet's dockings are minimised first); final stations by a min-cost assignment, angles
refined per route, then final stations re-assigned on the true last positions. With
``move_cost_per_m > 0`` each route is scored with a docking pattern that is battery-safe for
any angles (legs bounded above by centre distance plus standoffs; dock before a cage when the
cage and the nearest station afterwards could not be afforded). The lower bound is the largest
of an assignment relaxation (every cage has one incoming and one outgoing leg, every ROV path
ends at a station, a lower bound ``D`` on the fleet's number of dockings adds ``D`` docking
nodes with the nearest station on either side; subtours allowed; solved exactly by
:func:`scipy.optimize.linear_sum_assignment`) and, with the time left, its linear-programming
form with optional docking nodes tightened by subtour-elimination and rounded-capacity cuts
(:func:`_capacity_bound`, HiGHS), and a radial bound from the charge structure (every run of
at most ``Q`` inspections on one charge flies to its farthest cage and back to a station,
:func:`_radial_bound`). They ignore the turning at the circles and most of where dockings
must happen, so the gap on large instances stays wide (about 31 % on the 10 x 50 x 4 benchmark)
even where the plan is close to optimal (the heuristic matches the proven optimum on the
3 x 6 x 2 benchmark worlds; see ``benchmarks/bench_planner.py``).

Deterministic: no randomness at all (orders, ties and iteration are fixed by the input order);
the only source of variation is the time limit, when it stops a search before it converges.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import linear_sum_assignment

from aquachat.planning.controllability import is_capable, lost_dofs
from aquachat.planning.docking import forced_stations
from aquachat.planning.exact_geom import (
    CageVisit,
    FixedPoint,
    RouteNode,
    refine_route,
    route_length,
)
from aquachat.planning.grammar import format_battery_status, format_thruster_status
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import DIRECTIONS, Action, InspectNet, MoveTo, Plan, RovPlan
from aquachat.planning.rollout import rollout
from aquachat.world.models import ROV, Scenario

__all__ = [
    "EXACT_MAX_SEQUENCES",
    "InfeasibleMission",
    "ExactResult",
    "RouteStop",
    "plan_exact",
]

#: Largest number of (ROV, ordered cage sequence) pairs the exact mode enumerates.
EXACT_MAX_SEQUENCES: int = 40_000
_MAX_COMBOS = 200_000
_OPT_RTOL = 1e-6
_TIE_RTOL = 1e-9
_COORD_DECIMALS = 6
_BIG = 10**6
_DOCK_PENALTY_M = 1e5
_INFEASIBLE_M = 1e9  # search cost of a route that breaks the battery rule
_NEIGHBOURS = 8
_RUIN = 4  # cages removed per ruin-and-recreate step
_LNS_ROUNDS = 8
_SEARCH_SHARE = 0.7  # share of the time limit the heuristic's local search may use
_POLISH_SHARE = 0.8  # ... and the exact re-solution of its short routes
_POLISH_MAX = 6


class InfeasibleMission(ValueError):
    """No plan passes the hard rules for this world and intent; ``reason`` says why."""

    def __init__(self, reason: str):
        self.reason = reason
        super().__init__(reason)


@dataclass(frozen=True)
class RouteStop:
    """One stop of a discrete route: a cage visit (``cage`` with ``direction`` 0 =
    top-to-bottom, 1 = bottom-to-top) or, when ``cage`` is None, a docking at ``station``."""

    cage: int | None
    direction: int = 0
    station: int | None = None


@dataclass(frozen=True)
class ExactResult:
    """What :func:`plan_exact` returns.

    Attributes
    ----------
    plan : Plan
        The plan (every ROV of the world, in world order).
    total_distance_m : float
        Sum of the per-ROV travel distances (m), as :func:`~aquachat.planning.rollout.rollout`
        computes them for this plan.
    per_rov_distance_m : dict
        ROV id -> travel distance (m).
    makespan_m : float
        Largest per-ROV distance (m): the mission-time proxy used to break ties.
    lower_bound_m : float
        A proven lower bound of the least total distance of any valid plan (m).
    gap : float
        ``(total - lower_bound) / total`` (0 when total is 0).
    optimal : bool
        True when the gap is at most 1e-6 (proven optimal).
    nodes_explored : int
        Discrete sequences scored plus routes refined (exact mode) or moves tried (heuristic).
    wall_time_s : float
        Wall-clock time of the call (s).
    explanation : str
        One paragraph on why the plan looks as it does.
    method : str
        ``"exact"`` or ``"heuristic"``.
    final_battery : dict
        ROV id -> level on arrival at the final station (percent).
    """

    plan: Plan
    total_distance_m: float
    per_rov_distance_m: dict[str, float]
    makespan_m: float
    lower_bound_m: float
    gap: float
    optimal: bool
    nodes_explored: int
    wall_time_s: float
    explanation: str
    method: str = "exact"
    final_battery: dict[str, float] = field(default_factory=dict)


# ------------------------------------------------------------------------------------------
# problem set-up


@dataclass(frozen=True)
class _Rov:
    """What the search needs of one ROV (derived from the world and the intent)."""

    id: str
    start: tuple[float, float, float]
    b0: float
    capable: bool
    idle: bool
    allowed: frozenset[int]
    required: frozenset[int]
    ordered: tuple[int, ...]
    exclusive: bool
    k0: int  # inspections on the start charge (count mode), -1 when it may not even move
    kc: int  # inspections per full charge
    at_station: int | None
    failed: tuple[int, ...]
    lost: tuple[str, ...]
    lpc: tuple[tuple[float, float], ...]  # lower-bound leg start -> cage entry [j][d], m
    lps: tuple[float, ...]  # start -> station [s], m
    forced_final: int | None = None  # rule 6: the station an incapable ROV must dock at

    def m_min(self, k: int) -> int | None:
        """Least number of intermediate dockings for k inspections (None: impossible)."""
        if k <= max(self.k0, 0):
            return 0
        if self.kc <= 0:
            return None
        return math.ceil((k - max(self.k0, 0)) / self.kc)

    @property
    def inspects(self) -> bool:
        return self.capable and not self.idle and bool(self.allowed) and (
            self.k0 >= 1 or (self.kc >= 1 and self.k0 >= 0))


class _Problem:
    def __init__(self, scenario: Scenario, intent: MissionIntent, min_dockings: bool = True):
        self.scenario = scenario
        self.min_dockings = min_dockings
        self.intent = intent
        rules = scenario.rules
        self.rules = rules
        self.r = float(rules.standoff)
        self.mc = float(rules.move_cost_per_m)
        self.count_mode = self.mc == 0.0
        self.cage_ids: tuple[str, ...] = tuple(intent.cages)
        cages = [scenario.cage_by_id[c] for c in self.cage_ids]
        self.cxy = [(c.x, c.y) for c in cages]
        # z_in / z_out per direction (0 top-to-bottom, 1 bottom-to-top)
        self.zin = [(c.net_top, c.net_bottom) for c in cages]
        self.zout = [(c.net_bottom, c.net_top) for c in cages]
        self.station_ids = scenario.station_ids
        self.sxy = [(s.x, s.y) for s in scenario.docking_stations]
        n, ns, r = len(cages), len(self.sxy), self.r
        self.n, self.ns = n, ns
        nr = len(scenario.rovs)
        self.cap = 1 if nr <= ns else math.ceil(nr / ns)
        # lower-bound legs
        self.lcc = [[[[math.inf, math.inf] for _ in range(n)] for _ in range(2)] for _ in range(n)]
        for i in range(n):
            for j in range(n):
                if i == j:
                    continue
                dc = math.dist(self.cxy[i], self.cxy[j])
                g = dc - 2 * r if dc >= 2 * r else 0.0
                for di in range(2):
                    for dj in range(2):
                        dz = self.zout[i][di] - self.zin[j][dj]
                        self.lcc[i][di][j][dj] = math.sqrt(g * g + dz * dz)
        self.lcs = [[[0.0] * ns for _ in range(2)] for _ in range(n)]  # exit -> station
        self.lsc = [[[0.0, 0.0] for _ in range(n)] for _ in range(ns)]  # station -> entry
        for i in range(n):
            for s in range(ns):
                h = abs(math.dist(self.cxy[i], self.sxy[s]) - r)
                for d in range(2):
                    self.lcs[i][d][s] = math.hypot(h, self.zout[i][d])
                    self.lsc[s][i][d] = math.hypot(h, self.zin[i][d])
        self.lss = [[math.dist(a, b) for b in self.sxy] for a in self.sxy]
        # via[i][di][j][dj]: exit (i, di) -> best station -> entry (j, dj); via_s: that station
        self.via = [[[[math.inf, math.inf] for _ in range(n)] for _ in range(2)] for _ in range(n)]
        self.via_s = [[[[0, 0] for _ in range(n)] for _ in range(2)] for _ in range(n)]
        for i in range(n):
            for di in range(2):
                out_i = self.lcs[i][di]
                for j in range(n):
                    for dj in range(2):
                        s_best = min(range(ns), key=lambda q: out_i[q] + self.lsc[q][j][dj])
                        self.via[i][di][j][dj] = out_i[s_best] + self.lsc[s_best][j][dj]
                        self.via_s[i][di][j][dj] = s_best
        forced = forced_stations(scenario)
        self.rovs = [
            replace(r, forced_final=self.station_ids.index(forced[r.id][0]))
            if r.id in forced else r
            for r in (self._rov(rv) for rv in scenario.rovs)
        ]

    def _rov(self, rv: ROV) -> _Rov:
        sc, it, rules = self.scenario, self.intent, self.rules
        b0 = float(it.start_battery(sc, rv.id))
        capable = is_capable(rv.K, rv.health_factors)
        idle = rv.id in it.idle_rovs
        index = {c: i for i, c in enumerate(self.cage_ids)}
        allowed = frozenset(index[c] for c in self.cage_ids if it.may_inspect(sc, rv.id, c))
        a = it.assignment_for(rv.id)
        required = frozenset(index[c] for c in a.cages) if a is not None else frozenset()
        ordered = tuple(index[c] for c in a.cages) if a is not None and a.ordered else ()
        cost, mn = rules.inspection_cost, rules.min_battery
        if b0 < mn:
            k0 = -1
        elif cost == 0:
            k0 = _BIG
        else:
            k0 = int(math.floor((b0 - mn) / cost + 1e-9))
        kc = _BIG if cost == 0 else rules.inspections_per_charge
        x, y, z = (float(v) for v in rv.position)
        at_station = None
        tol = rules.station_tolerance
        for s, (sx, sy) in enumerate(self.sxy):
            if math.hypot(x - sx, y - sy) <= tol and abs(z) <= tol:
                at_station = s
                break
        r = self.r
        lpc = []
        for j in range(self.n):
            h = abs(math.dist((x, y), self.cxy[j]) - r)
            lpc.append((math.hypot(h, z - self.zin[j][0]), math.hypot(h, z - self.zin[j][1])))
        lps = tuple(math.sqrt((x - sx) ** 2 + (y - sy) ** 2 + z * z) for sx, sy in self.sxy)
        return _Rov(rv.id, (x, y, z), b0, capable, idle, allowed, required, ordered,
                    a.exclusive if a is not None else False, k0, kc, at_station,
                    tuple(rv.failed_thrusters),
                    () if capable else lost_dofs(rv.K, rv.health_factors), tuple(lpc), lps)

    # ---------------------------------------------------------------- explanation of rovs
    def describe_rov(self, rv: _Rov) -> str:
        per = "unlimited" if rv.kc >= _BIG else str(rv.kc)
        if not rv.capable:
            lost = f", {'/'.join(rv.lost)} lost" if rv.lost else ""
            return (f"{rv.id} (thrusters {', '.join(map(str, rv.failed))} failed{lost}: not "
                    f"4-DOF controllable, so it docks at once without inspecting)")
        k0 = "unlimited" if rv.k0 >= _BIG else str(max(rv.k0, 0))
        txt = f"{rv.id} ({rv.b0:g} %: {k0} inspection(s) on its start charge, {per} per charge"
        if rv.failed:
            txt += f"; thrusters {', '.join(map(str, rv.failed))} failed but 4-DOF kept"
        if rv.idle:
            txt += "; told to stay idle"
        return txt + ")"


# ------------------------------------------------------------------------------------------
# discrete routes: dynamic programme (bounds) and explicit enumeration (patterns)


def _dp(P: _Problem, rv: _Rov, seq: Sequence[int]) -> tuple[list[float], list[list[RouteStop]]]:
    """Least lower-bound length of a cage sequence per final station, and the best pattern.

    States after each cage: (direction, inspections left on the charge, dockings used). In
    count mode the dockings must equal ``m(k)``; otherwise any number (a relaxation). A
    docking between two cages goes through the station that minimises the two legs (the state
    does not depend on which station it was).
    """
    k = len(seq)
    ns = P.ns
    inf = math.inf
    if k == 0:
        raise ValueError("empty sequence")
    if rv.k0 < 0:
        return [inf] * ns, [[] for _ in range(ns)]
    if P.count_mode:
        m = rv.m_min(k)
        if m is None:
            return [inf] * ns, [[] for _ in range(ns)]
        m_max = m
    else:
        m = None
        m_max = k
    kc = min(rv.kc, k)
    k0 = min(rv.k0, k)
    j0 = seq[0]
    Key = tuple[int, int, int]
    cur: dict[Key, float] = {}
    back: dict[Key, tuple[Key | None, int, int | None]] = {}
    if k0 >= 1:
        for d in (0, 1):
            cur[(d, k0 - 1, 0)] = rv.lpc[j0][d]
            back[(d, k0 - 1, 0)] = (None, d, None)
    if m_max >= 1 and kc >= 1:
        for d in (0, 1):
            s_best = min(range(ns), key=lambda q: rv.lps[q] + P.lsc[q][j0][d])
            c = rv.lps[s_best] + P.lsc[s_best][j0][d]
            key = (d, kc - 1, 1)
            if c < cur.get(key, inf):
                cur[key] = c
                back[key] = (None, d, s_best)
    backs = [back]
    for t in range(1, k):
        i, j = seq[t - 1], seq[t]
        nxt: dict[Key, float] = {}
        nback: dict[Key, tuple[Key | None, int, int | None]] = {}
        lcc_i, via_i, via_s_i = P.lcc[i], P.via[i], P.via_s[i]
        for key, cost in cur.items():
            dprev, cap, docks = key
            if cap >= 1:
                d = 1 - dprev
                nk = (d, cap - 1, docks)
                c = cost + lcc_i[dprev][j][d]
                if c < nxt.get(nk, inf):
                    nxt[nk] = c
                    nback[nk] = (key, d, None)
            if docks < m_max and kc >= 1:
                row, srow = via_i[dprev][j], via_s_i[dprev][j]
                for d in (0, 1):
                    nk = (d, kc - 1, docks + 1)
                    c = cost + row[d]
                    if c < nxt.get(nk, inf):
                        nxt[nk] = c
                        nback[nk] = (key, d, srow[d])
        cur = nxt
        backs.append(nback)
    last = seq[-1]
    best = [inf] * ns
    best_key: list[Key | None] = [None] * ns
    lcs_l = P.lcs[last]
    for key, cost in cur.items():
        if m is not None and key[2] != m:
            continue
        row = lcs_l[key[0]]
        for f in range(ns):
            c = cost + row[f]
            if c < best[f]:
                best[f], best_key[f] = c, key
    patterns: list[list[RouteStop]] = []
    for f in range(ns):
        bkey = best_key[f]
        stops: list[RouteStop] = []
        t = k - 1
        while bkey is not None:
            prev, d, s = backs[t][bkey]
            stops.append(RouteStop(seq[t], d))
            if s is not None:
                stops.append(RouteStop(None, station=s))
            bkey = prev
            t -= 1
        patterns.append(stops[::-1])
    return best, patterns


def _sequence_bounds(P: _Problem, rv: _Rov) -> list[tuple[tuple[int, ...], list[float]]]:
    """Lower-bound length per final station of every admissible ordered cage sequence of an
    ROV (containing its required cages, in the required order), by the docking dynamic
    programme of :func:`_dp` extended one cage at a time along a prefix tree."""
    allowed = sorted(rv.allowed)
    kmax = len(allowed)
    if rv.k0 < 0:
        return []
    if P.count_mode:
        if rv.kc <= 0:
            kmax = min(kmax, rv.k0)
        m_cap = rv.m_min(kmax) or 0
    else:
        m_cap = kmax
    kc = min(rv.kc, kmax)
    k0 = min(rv.k0, kmax)
    ns = P.ns
    ordered = rv.ordered
    ord_pos = {c: i for i, c in enumerate(ordered)}
    required = rv.required
    out: list[tuple[tuple[int, ...], list[float]]] = []
    inf = math.inf

    def finals(layer: dict[tuple[int, int, int], float], last: int, k: int) -> list[float]:
        m = rv.m_min(k) if P.count_mode else None
        best = [inf] * ns
        lcs_l = P.lcs[last]
        for (d, _, docks), cost in layer.items():
            if m is not None and docks != m:
                continue
            row = lcs_l[d]
            for f in range(ns):
                c = cost + row[f]
                if c < best[f]:
                    best[f] = c
        return best

    def first(j: int) -> dict[tuple[int, int, int], float]:
        layer: dict[tuple[int, int, int], float] = {}
        if k0 >= 1:
            for d in (0, 1):
                layer[(d, k0 - 1, 0)] = rv.lpc[j][d]
        if m_cap >= 1 and kc >= 1:
            for d in (0, 1):
                layer[(d, kc - 1, 1)] = min(rv.lps[s] + P.lsc[s][j][d] for s in range(ns))
        return layer


    def extend(layer: dict[tuple[int, int, int], float], i: int,
               j: int) -> dict[tuple[int, int, int], float]:
        nxt: dict[tuple[int, int, int], float] = {}
        lcc_i = P.lcc[i]
        for (dprev, cap, docks), cost in layer.items():
            if cap >= 1:
                d = 1 - dprev
                key = (d, cap - 1, docks)
                c = cost + lcc_i[dprev][j][d]
                if c < nxt.get(key, inf):
                    nxt[key] = c
            if docks < m_cap and kc >= 1:
                row = P.via[i][dprev][j]
                for d in (0, 1):
                    key = (d, kc - 1, docks + 1)
                    c = cost + row[d]
                    if c < nxt.get(key, inf):
                        nxt[key] = c
        return nxt

    def rec(prefix: tuple[int, ...], layer: dict[tuple[int, int, int], float],
            used: frozenset[int]) -> None:
        if required <= used:
            bounds = finals(layer, prefix[-1], len(prefix))
            if any(b < inf for b in bounds):
                out.append((prefix, bounds))
        if len(prefix) >= kmax:
            return
        for j in allowed:
            if j in used:
                continue
            if j in ord_pos and any(o not in used for o in ordered[:ord_pos[j]]):
                continue
            new = extend(layer, prefix[-1], j)
            if new:
                rec((*prefix, j), new, used | {j})

    for j in allowed:
        if j in ord_pos and ord_pos[j] > 0:
            continue
        layer = first(j)
        if layer:
            rec((j,), layer, frozenset((j,)))
    return out


def _enumerate_patterns(P: _Problem, rv: _Rov, seq: Sequence[int], f: int,
                        threshold: float) -> list[tuple[float, tuple[RouteStop, ...]]]:
    """Every docking/direction pattern of ``seq`` ending at ``f`` whose lower-bound length is
    below ``threshold`` (battery tracked with the lower-bound legs), sorted by that bound."""
    k = len(seq)
    rules = P.rules
    mn, cost_i, rech, mc = rules.min_battery, rules.inspection_cost, rules.recharge_level, P.mc
    if P.count_mode:
        m = rv.m_min(k)
        if m is None:
            return []
        m_max = m
    else:
        m, m_max = None, k
    out: list[tuple[float, tuple[RouteStop, ...]]] = []
    eps = 1e-9

    def rec(t: int, dprev: int, docks: int, cost: float, bat: float,
            stops: tuple[RouteStop, ...]) -> None:
        if cost >= threshold:
            return
        prev = seq[t - 1] if t > 0 else None
        if t == k:
            leg = P.lcs[prev][dprev][f]
            if (m is None or docks == m) and bat - mc * leg >= mn - eps:
                c = cost + leg
                if c < threshold:
                    out.append((c, stops))
            return
        j = seq[t]
        # straight to the next cage
        dirs = (0, 1) if t == 0 else (1 - dprev,)
        for d in dirs:
            leg = rv.lpc[j][d] if t == 0 else P.lcc[prev][dprev][j][d]
            b = bat - mc * leg
            if b >= mn - eps and b - cost_i >= mn - eps:
                rec(t + 1, d, docks, cost + leg, b - cost_i, (*stops, RouteStop(j, d)))
        # via a docking station
        if docks < m_max:
            for s in range(P.ns):
                leg1 = rv.lps[s] if t == 0 else P.lcs[prev][dprev][s]
                b = bat - mc * leg1
                if b < mn - eps:
                    continue
                b = max(b, rech)
                for d in (0, 1):
                    leg2 = P.lsc[s][j][d]
                    b2 = b - mc * leg2
                    if b2 >= mn - eps and b2 - cost_i >= mn - eps:
                        rec(t + 1, d, docks + 1, cost + leg1 + leg2, b2 - cost_i,
                            (*stops, RouteStop(None, station=s), RouteStop(j, d)))

    if rv.k0 >= 0:
        rec(0, 0, 0, 0.0, rv.b0, ())
    out.sort(key=lambda item: item[0])
    return out


def _nodes(P: _Problem, rv: _Rov, stops: Sequence[RouteStop], f: int) -> list[RouteNode]:
    nodes: list[RouteNode] = [FixedPoint(*rv.start)]
    for st in stops:
        if st.cage is None:
            assert st.station is not None
            nodes.append(FixedPoint(*P.sxy[st.station], 0.0))
        else:
            cx, cy = P.cxy[st.cage]
            nodes.append(CageVisit(cx, cy, P.r, P.zin[st.cage][st.direction],
                                   P.zout[st.cage][st.direction]))
    nodes.append(FixedPoint(*P.sxy[f], 0.0))
    return nodes


@dataclass(frozen=True)
class _Route:
    """A solved ROV part: stops, final station, angles, length (upper) and certified bound."""

    stops: tuple[RouteStop, ...]
    final: int | None  # None: empty plan (ROV stays at its station)
    thetas: tuple[float, ...]
    length: float
    lower: float


def _battery_ok(P: _Problem, rv: _Rov, nodes: Sequence[RouteNode],
                thetas: Sequence[float]) -> bool:
    """True when the battery rule holds along the refined route (true leg lengths)."""
    if P.count_mode:
        return True
    rules = P.rules
    mn, eps = rules.min_battery, 1e-9
    bat = rv.b0
    pts = [_pt(nd, th) for nd, th in zip(nodes, thetas, strict=True)]
    for t in range(1, len(nodes)):
        (x0, y0, _z0, zo), (x1, y1, zi, _z1) = pts[t - 1], pts[t]
        bat -= P.mc * math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2 + (zi - zo) ** 2)
        if bat < mn - eps:
            return False
        if isinstance(nodes[t], CageVisit):
            bat -= rules.inspection_cost
            if bat < mn - eps:
                return False
        elif t < len(nodes) - 1:
            bat = max(bat, rules.recharge_level)
    return True


def _pt(node: RouteNode, th: float) -> tuple[float, float, float, float]:
    if isinstance(node, FixedPoint):
        return node.x, node.y, node.z, node.z
    return (node.cx + node.r * math.cos(th), node.cy + node.r * math.sin(th), node.z_in,
            node.z_out)


def _refine(P: _Problem, rv: _Rov, stops: Sequence[RouteStop], f: int) -> _Route | None:
    nodes = _nodes(P, rv, stops, f)
    ref = refine_route(nodes)
    if not _battery_ok(P, rv, nodes, ref.thetas):
        return None
    return _Route(tuple(stops), f, ref.thetas, ref.length_m, ref.lower_bound_m)


def _empty_route(P: _Problem, rv: _Rov, f: int) -> _Route | None:
    """The part of an ROV that inspects nothing and ends at station f."""
    if rv.capable and rv.at_station == f:
        return _Route((), None, (), 0.0, 0.0)
    if rv.forced_final is not None and f != rv.forced_final:
        return None  # rule 6: an incapable ROV docks at its nearest free station only
    if rv.b0 - P.mc * rv.lps[f] < P.rules.min_battery - 1e-9:
        return None
    d = rv.lps[f]
    return _Route((), f, (math.nan, math.nan), d, d)


def _with_final(P: _Problem, rv: _Rov, rt: _Route, f: int) -> _Route | None:
    """The same route and angles, ending at station ``f`` instead (None: battery fails)."""
    if not rt.stops:
        return _empty_route(P, rv, f)
    nodes = _nodes(P, rv, rt.stops, f)
    thetas = (*rt.thetas[:-1], math.nan)
    if not _battery_ok(P, rv, nodes, thetas):
        return None
    length = route_length(nodes, [0.0 if math.isnan(t) else t for t in thetas])
    return _Route(rt.stops, f, thetas, length, -math.inf)


def _safe_pattern(P: _Problem, rv: _Rov, seq: Sequence[int], f: int) -> list[RouteStop] | None:
    """A docking/direction pattern for ``seq`` that keeps the battery rule for *any* angles
    (legs bounded above: centre distances plus the standoffs), docking before a cage whenever
    the cage and then the nearest station could not be afforded on the current charge; used
    when ``move_cost_per_m > 0`` and the shortest pattern fails its battery check."""
    r, mc, rules = P.r, P.mc, P.rules
    mn, ci, rech = rules.min_battery, rules.inspection_cost, rules.recharge_level
    eps = 1e-9

    def ub(a: tuple[float, float], za: float, ra: float, b: tuple[float, float], zb: float,
           rb: float) -> float:
        return math.hypot(math.dist(a, b) + ra + rb, za - zb)

    def to_station(j: int, d: int) -> float:
        return min(ub(P.cxy[j], P.zout[j][d], r, sxy, 0.0, 0.0) for sxy in P.sxy)

    pos, z, rad = rv.start[:2], rv.start[2], 0.0
    bat = rv.b0
    dprev: int | None = None
    stops: list[RouteStop] = []
    for j in seq:
        dirs = (0, 1) if dprev is None else (1 - dprev,)
        d = min(dirs, key=lambda dd: ub(pos, z, rad, P.cxy[j], P.zin[j][dd], r))
        leg = ub(pos, z, rad, P.cxy[j], P.zin[j][d], r)
        after = bat - mc * leg - ci
        if after < mn - eps or after - mc * to_station(j, d) < mn - eps:
            # dock first, at the station cheapest to pass through
            s = min(range(P.ns), key=lambda q: ub(pos, z, rad, P.sxy[q], 0.0, 0.0)
                    + ub(P.sxy[q], 0.0, 0.0, P.cxy[j], P.zin[j][0], r))
            if bat - mc * ub(pos, z, rad, P.sxy[s], 0.0, 0.0) < mn - eps:
                return None
            stops.append(RouteStop(None, station=s))
            pos, z, rad, bat = P.sxy[s], 0.0, 0.0, max(bat, rech)
            d = min((0, 1), key=lambda dd: ub(pos, z, rad, P.cxy[j], P.zin[j][dd], r))
            after = bat - mc * ub(pos, z, rad, P.cxy[j], P.zin[j][d], r) - ci
            if after < mn - eps or after - mc * to_station(j, d) < mn - eps:
                return None
        stops.append(RouteStop(j, d))
        pos, z, rad, bat, dprev = P.cxy[j], P.zout[j][d], r, after, d
    if bat - mc * ub(pos, z, rad, P.sxy[f], 0.0, 0.0) < mn - eps:
        s = min(range(P.ns), key=lambda q: ub(pos, z, rad, P.sxy[q], 0.0, 0.0))
        if rech - mc * P.lss[s][f] < mn - eps:
            return None
        stops.append(RouteStop(None, station=s))
    return stops


def _pattern_bound(P: _Problem, rv: _Rov, stops: Sequence[RouteStop], f: int) -> float:
    """Lower-bound length (m) of a fixed pattern: the sum of its lower-bound legs."""
    total = 0.0
    prev: tuple[str, int, int] = ("start", 0, 0)
    for st in (*stops, RouteStop(None, station=f)):
        kind, a, da = prev
        if st.cage is None:
            s = st.station
            assert s is not None
            total += (rv.lps[s] if kind == "start" else P.lss[a][s] if kind == "station"
                      else P.lcs[a][da][s])
            prev = ("station", s, 0)
        else:
            j, d = st.cage, st.direction
            total += (rv.lpc[j][d] if kind == "start" else P.lsc[a][j][d] if kind == "station"
                      else P.lcc[a][da][j][d])
            prev = ("cage", j, d)
    return total


def _order_ok(seq: Sequence[int], ordered: Sequence[int]) -> bool:
    if not ordered:
        return True
    pos = [seq.index(c) for c in ordered]
    return all(a < b for a, b in itertools.pairwise(pos))


class _Clock:
    def __init__(self, limit: float):
        self.t0 = time.perf_counter()
        self.deadline = self.t0 + limit

    def left(self) -> float:
        return self.deadline - time.perf_counter()

    def over(self) -> bool:
        return time.perf_counter() > self.deadline


# ------------------------------------------------------------------------------------------
# exact mode


class _ExactSearch:
    def __init__(self, P: _Problem, clock: _Clock):
        self.P = P
        self.clock = clock
        self.nodes = 0
        # per ROV: subset(frozenset) -> list of (seq, bounds per f)
        self.seqs: list[dict[frozenset[int], list[tuple[tuple[int, ...], list[float]]]]] = []
        self.table: list[dict[frozenset[int], list[float]]] = []
        self.memo: dict[tuple[int, frozenset[int], int], tuple[_Route | None, float]] = {}
        self.complete = True

    def build_tables(self) -> None:
        P = self.P
        for rv in P.rovs:
            by_set: dict[frozenset[int], list[tuple[tuple[int, ...], list[float]]]] = {}
            tab: dict[frozenset[int], list[float]] = {}
            tab[frozenset()] = [(_empty_route(P, rv, f) or _INF_ROUTE).length
                                for f in range(P.ns)]
            if rv.inspects:
                for seq, bounds in _sequence_bounds(P, rv):
                    self.nodes += 1
                    key = frozenset(seq)
                    by_set.setdefault(key, []).append((seq, bounds))
                    old = tab.get(key)
                    tab[key] = bounds if old is None else [min(a, b) for a, b in
                                                           zip(old, bounds, strict=True)]
            self.seqs.append(by_set)
            self.table.append(tab)

    def solve_part(self, ri: int, subset: frozenset[int], f: int) -> tuple[_Route | None, float]:
        """Best route of ROV ri over ``subset`` ending at ``f``; (route, certified bound)."""
        key = (ri, subset, f)
        if key in self.memo:
            return self.memo[key]
        P, rv = self.P, self.P.rovs[ri]
        if not subset:
            rt = _empty_route(P, rv, f)
            res = (rt, rt.lower if rt is not None else math.inf)
            self.memo[key] = res
            return res
        cands = sorted(((b[f], seq) for seq, b in self.seqs[ri].get(subset, ())
                        if math.isfinite(b[f])), key=lambda x: x[0])
        best: _Route | None = None
        lower = math.inf
        for bound, seq in cands:
            ub = best.length if best is not None else math.inf
            if bound >= ub * (1 - 1e-12):
                break
            if self.clock.over():
                self.complete = False
                lower = min(lower, bound)
                break
            for pbound, stops in _enumerate_patterns(P, rv, seq, f, ub):
                ub = best.length if best is not None else math.inf
                if pbound >= ub * (1 - 1e-12):
                    break
                rt = _refine(P, rv, stops, f)
                self.nodes += 1
                if rt is None:
                    continue
                lower = min(lower, max(pbound, rt.lower))
                if best is None or rt.length < best.length:
                    best = rt
        if best is not None:
            lower = min(lower, best.length)
        res = (best, lower)
        self.memo[key] = res
        return res

    def combos(self) -> list[tuple[float, tuple[tuple[frozenset[int], int], ...]]]:
        P = self.P
        all_cages = frozenset(range(P.n))
        out: list[tuple[float, tuple[tuple[frozenset[int], int], ...]]] = []
        nr = len(P.rovs)
        # cages some later ROV can still take
        later_sets = [frozenset().union(*(s for q in range(i + 1, nr) for s in self.table[q]))
                      for i in range(nr)]

        def rec(i: int, covered: frozenset[int], used: tuple[int, ...], cost: float,
                choice: tuple[tuple[frozenset[int], int], ...]) -> None:
            if len(out) > _MAX_COMBOS:
                raise _TooLarge
            if i == nr:
                if covered == all_cages:
                    out.append((cost, choice))
                return
            rest = all_cages - covered
            for subset, bounds in self.table[i].items():
                if subset & covered:
                    continue
                if not (rest - subset) <= later_sets[i]:
                    continue
                for f in range(P.ns):
                    if used.count(f) >= P.cap or not math.isfinite(bounds[f]):
                        continue
                    used2 = (*used, f)
                    rec(i + 1, covered | subset, used2, cost + bounds[f],
                        (*choice, (subset, f)))

        rec(0, frozenset(), (), 0.0, ())
        if P.count_mode and P.min_dockings and out:
            def docks(choice: tuple[tuple[frozenset[int], int], ...]) -> int:
                return sum(P.rovs[ri].m_min(len(sub)) or 0 for ri, (sub, _) in enumerate(choice))

            counted = [(docks(ch), b, ch) for b, ch in out]
            least = min(c[0] for c in counted)
            out = [(b, ch) for d, b, ch in counted if d == least]
        out.sort(key=lambda x: x[0])
        return out

    def run(self) -> tuple[list[_Route], float] | None:
        self.build_tables()
        combos = self.combos()
        best: list[_Route] | None = None
        best_tot, best_mk = math.inf, math.inf
        lower = math.inf
        for bound, choice in combos:
            if bound > best_tot * (1 + _TIE_RTOL) + 1e-12:
                break
            if self.clock.over():
                self.complete = False
                lower = min(lower, bound)
                break
            parts = []
            lb = 0.0
            feasible = True
            for ri, (subset, f) in enumerate(choice):
                rt, plb = self.solve_part(ri, subset, f)
                lb += plb
                if rt is None:
                    feasible = False
                parts.append(rt)
            lower = min(lower, lb)
            if not feasible:
                continue
            tot = math.fsum(p.length for p in parts)
            mk = max(p.length for p in parts)
            if tot < best_tot * (1 - _TIE_RTOL) or (tot <= best_tot * (1 + _TIE_RTOL)
                                                     and mk < best_mk):
                best, best_tot, best_mk = parts, tot, mk
        if best is None:
            return None
        return best, min(lower, best_tot)


class _TooLarge(Exception):
    pass


_INF_ROUTE = _Route((), None, (), math.inf, math.inf)


# ------------------------------------------------------------------------------------------
# heuristic mode


class _Heuristic:
    def __init__(self, P: _Problem, clock: _Clock):
        self.P = P
        self.clock = clock
        self.cache: dict[tuple[int, tuple[int, ...]], list[float]] = {}
        self.moves = 0

    def costs(self, ri: int, seq: Sequence[int]) -> list[float]:
        """Lower-bound length per final station of ROV ri's route through ``seq``."""
        key = (ri, tuple(seq))
        got = self.cache.get(key)
        if got is None:
            P, rv = self.P, self.P.rovs[ri]
            if not seq:
                got = [(_empty_route(P, rv, f) or _INF_ROUTE).length for f in range(P.ns)]
            elif P.count_mode:
                got = _dp(P, rv, seq)[0]
            else:  # battery depends on distance: score the always-feasible pattern
                got = []
                for f in range(P.ns):
                    pat = _safe_pattern(P, rv, seq, f)
                    got.append(math.inf if pat is None else _pattern_bound(P, rv, pat, f))
            got = [v if math.isfinite(v) else _INFEASIBLE_M for v in got]
            self.cache[key] = got
        return got

    def cost(self, ri: int, seq: Sequence[int]) -> float:
        """Search objective: the least bound length, plus a large penalty per docking when
        dockings are minimised first (count mode)."""
        val = min(self.costs(ri, seq))
        if self.P.count_mode and self.P.min_dockings and seq:
            val += _DOCK_PENALTY_M * (self.P.rovs[ri].m_min(len(seq)) or 0)
        return val

    def construct(self) -> list[list[int]]:
        P = self.P
        seqs: list[list[int]] = []
        taken: set[int] = set()
        for rv in P.rovs:
            if rv.ordered:
                seq = list(rv.ordered)
            else:
                seq = sorted(rv.required)
            seqs.append(seq)
            taken.update(seq)
        free = [c for c in range(P.n) if c not in taken]

        def xy(ri: int, pos: int) -> tuple[float, float]:
            if pos < 0:
                return P.rovs[ri].start[:2]
            return P.cxy[seqs[ri][pos]]

        while free:
            best: tuple[float, int, int, int] | None = None
            for c in free:
                cc = P.cxy[c]
                for ri, rv in enumerate(P.rovs):
                    if c not in rv.allowed or not rv.inspects:
                        continue
                    seq = seqs[ri]
                    for pos in range(len(seq) + 1):
                        a = xy(ri, pos - 1)
                        if pos < len(seq):
                            b = xy(ri, pos)
                            delta = math.dist(a, cc) + math.dist(cc, b) - math.dist(a, b)
                        else:
                            delta = math.dist(a, cc)
                        cand = (delta, c, ri, pos)
                        if best is None or cand < best:
                            best = cand
            if best is None:
                raise InfeasibleMission(
                    f"no ROV may inspect {', '.join(P.cage_ids[c] for c in free)}")
            _, c, ri, pos = best
            seqs[ri].insert(pos, c)
            free.remove(c)
        return seqs

    def improve(self, seqs: list[list[int]], stop_at: float) -> list[list[int]]:
        """Relocation (to positions next to the cage's nearest cages, or the ends of any
        allowed route) and 2-opt, best move per cage, passes until none improves."""
        P = self.P
        n = P.n
        cur = [self.cost(ri, s) for ri, s in enumerate(seqs)]
        cent = np.array(P.cxy, dtype=float).reshape(-1, 2)
        dmat = np.linalg.norm(cent[:, None, :] - cent[None, :, :], axis=2)
        near = [list(np.argsort(dmat[c], kind="stable")[1:1 + _NEIGHBOURS]) for c in range(n)]
        where = {c: ri for ri, sq in enumerate(seqs) for c in sq}

        def timed_out() -> bool:
            return time.perf_counter() > stop_at

        improved = True
        while improved and not timed_out():
            improved = False
            for c in range(n):
                if timed_out():
                    return seqs
                ri = where[c]
                p = seqs[ri].index(c)
                src = seqs[ri][:p] + seqs[ri][p + 1:]
                if not _order_ok(src, [o for o in P.rovs[ri].ordered if o != c]):
                    continue
                src_cost = self.cost(ri, src)
                cands: set[tuple[int, int]] = set()
                for rj, rv in enumerate(P.rovs):
                    if c in rv.allowed and rv.inspects and (rj == ri
                                                             or c not in P.rovs[ri].required):
                        base = src if rj == ri else seqs[rj]
                        cands.add((rj, 0))
                        cands.add((rj, len(base)))
                for nb in near[c]:
                    rj = where.get(int(nb))
                    if rj is None or c not in P.rovs[rj].allowed:
                        continue
                    if rj != ri and c in P.rovs[ri].required:
                        continue
                    base = src if rj == ri else seqs[rj]
                    q = base.index(int(nb))
                    cands.add((rj, q))
                    cands.add((rj, q + 1))
                best: tuple[float, int, int, list[int]] | None = None
                for rj, q in sorted(cands):
                    base = src if rj == ri else seqs[rj]
                    new = base[:q] + [c] + base[q:]
                    if rj == ri and new == seqs[ri]:
                        continue
                    if not _order_ok(new, P.rovs[rj].ordered):
                        continue
                    self.moves += 1
                    nc = self.cost(rj, new)
                    delta = (nc - cur[ri]) if rj == ri else (nc + src_cost - cur[ri] - cur[rj])
                    if delta < -1e-9 and (best is None or delta < best[0]):
                        best = (delta, rj, q, new)
                if best is not None:
                    _, rj, q, new = best
                    if rj == ri:
                        seqs[ri], cur[ri] = new, self.cost(ri, new)
                    else:
                        seqs[ri], cur[ri] = src, src_cost
                        seqs[rj], cur[rj] = new, self.cost(rj, new)
                        where[c] = rj
                    improved = True
            # 2-opt inside each route (best reversal, repeated)
            for ri in range(len(seqs)):
                while not timed_out():
                    seq = seqs[ri]
                    k = len(seq)
                    best2: tuple[float, list[int]] | None = None
                    for a in range(k - 1):
                        for b in range(a + 1, k):
                            new = seq[:a] + seq[a:b + 1][::-1] + seq[b + 1:]
                            if not _order_ok(new, P.rovs[ri].ordered):
                                continue
                            self.moves += 1
                            nc = self.cost(ri, new)
                            if nc < cur[ri] - 1e-9 and (best2 is None or nc < best2[0]):
                                best2 = (nc, new)
                    if best2 is None:
                        break
                    cur[ri], seqs[ri] = best2
                    improved = True
        return seqs

    def finish(self, seqs: list[list[int]]) -> list[_Route]:
        P = self.P
        nr = len(P.rovs)
        cols = [f for f in range(P.ns) for _ in range(P.cap)]
        cost = np.array([[self.costs(ri, seqs[ri])[f] for f in cols] for ri in range(nr)])
        big = _INFEASIBLE_M
        rows, picked = linear_sum_assignment(cost)
        routes: list[_Route] = []
        for ri, col in zip(rows, picked, strict=True):
            f = cols[col]
            rv = P.rovs[ri]
            if cost[ri, col] >= big:
                raise InfeasibleMission(
                    f"{rv.id}: no battery-feasible route found for "
                    f"{', '.join(P.cage_ids[c] for c in seqs[ri]) or 'docking'}")
            if not seqs[ri]:
                rt = _empty_route(P, rv, f)
            else:
                _, pats = _dp(P, rv, seqs[ri])
                rt = _refine(P, rv, pats[f], f)
                if not P.count_mode:
                    safe = _safe_pattern(P, rv, seqs[ri], f)
                    alt = _refine(P, rv, safe, f) if safe is not None else None
                    if alt is not None and (rt is None or alt.length < rt.length):
                        rt = alt
            if rt is None:
                raise InfeasibleMission(
                    f"{rv.id}: the heuristic found no route for "
                    f"{', '.join(P.cage_ids[c] for c in seqs[ri])} that keeps the battery at or "
                    f"above {P.rules.min_battery:g} % with move_cost_per_m = {P.mc:g}")
            routes.append(rt)
        routes = self.polish(routes, self.clock.t0 + _POLISH_SHARE
                             * (self.clock.deadline - self.clock.t0))
        return self.retarget_finals(routes)

    def polish(self, routes: list[_Route], stop_at: float) -> list[_Route]:
        """Re-solve each route of at most :data:`_POLISH_MAX` cages exactly for its cage set
        and final station (order, dockings, directions, angles; count mode only)."""
        P = self.P
        if not P.count_mode:
            return routes
        out = []
        for ri, rt in enumerate(routes):
            cages = [st.cage for st in rt.stops if st.cage is not None]
            if rt.final is None or not 2 <= len(cages) <= _POLISH_MAX or \
                    time.perf_counter() > stop_at:
                out.append(rt)
                continue
            rv = P.rovs[ri]
            sub = _ExactSearch(P, _Clock(max(1e-3, stop_at - time.perf_counter())))
            seqs = [(seq, _dp(P, rv, seq)[0]) for seq in itertools.permutations(cages)
                    if _order_ok(seq, rv.ordered)]
            self.moves += len(seqs)
            sub.seqs = [{} for _ in P.rovs]
            sub.seqs[ri][frozenset(cages)] = seqs
            best, _ = sub.solve_part(ri, frozenset(cages), rt.final)
            self.moves += sub.nodes
            out.append(best if best is not None and best.length < rt.length else rt)
        return out

    def retarget_finals(self, routes: list[_Route]) -> list[_Route]:
        """Re-choose the final stations for the refined routes (true last positions) by a
        min-cost assignment, re-refining changed routes, until no change lowers the total."""
        P = self.P
        cols = [f for f in range(P.ns) for _ in range(P.cap)]
        for _ in range(4):
            cost = np.empty((len(routes), len(cols)))
            for ri, rt in enumerate(routes):
                rv = P.rovs[ri]
                for k, f in enumerate(cols):
                    alt = _with_final(P, rv, rt, f)
                    cost[ri, k] = alt.length if alt is not None else 1e12
            rows, picked = linear_sum_assignment(cost)
            now = math.fsum(rt.length for rt in routes)
            if float(cost[rows, picked].sum()) >= now - 1e-9:
                break
            new_routes = []
            for ri, k in zip(rows, picked, strict=True):
                rt = routes[ri]
                f = cols[k]
                cur_f = rt.final if rt.final is not None else P.rovs[ri].at_station
                if f == cur_f:
                    new_routes.append(rt)
                    continue
                alt = _with_final(P, P.rovs[ri], rt, f)
                assert alt is not None
                if rt.stops:
                    ref = _refine(P, P.rovs[ri], rt.stops, f)
                    if ref is not None and ref.length < alt.length:
                        alt = ref
                new_routes.append(alt)
            routes = new_routes
        return routes

    def best_insertion(self, seqs: list[list[int]], c: int,
                       cur: list[float]) -> tuple[float, int, list[int]] | None:
        """Cheapest place for cage c over every allowed ROV and position (search cost)."""
        P = self.P
        best: tuple[float, int, list[int]] | None = None
        for rj, rv in enumerate(P.rovs):
            if c not in rv.allowed or not rv.inspects:
                continue
            base = seqs[rj]
            for q in range(len(base) + 1):
                new = base[:q] + [c] + base[q:]
                if not _order_ok(new, rv.ordered):
                    continue
                self.moves += 1
                delta = self.cost(rj, new) - cur[rj]
                if best is None or delta < best[0] - 1e-12:
                    best = (delta, rj, new)
        return best

    def ruin_recreate(self, seqs: list[list[int]], stop_at: float,
                      rounds: int) -> list[list[int]]:
        """Large-neighbourhood search: for each cage in turn remove it and its nearest cages
        (those not required of their ROV) and reinsert them one by one at their cheapest
        places; keep the result when the search cost drops. Deterministic."""
        P = self.P
        n = P.n
        cent = np.array(P.cxy, dtype=float).reshape(-1, 2)
        dmat = np.linalg.norm(cent[:, None, :] - cent[None, :, :], axis=2)
        required = set().union(*(rv.required for rv in P.rovs))
        cur = [self.cost(ri, sq) for ri, sq in enumerate(seqs)]
        for _ in range(rounds):
            changed = False
            for c in range(n):
                if time.perf_counter() > stop_at:
                    return seqs
                if c in required:
                    continue
                ruin = [int(j) for j in np.argsort(dmat[c], kind="stable")[:_RUIN]
                        if int(j) not in required]
                trial = [[x for x in sq if x not in ruin] for sq in seqs]
                tcur = [self.cost(ri, sq) if sq != seqs[ri] else cur[ri]
                        for ri, sq in enumerate(trial)]
                ok = True
                for j in ruin:
                    ins = self.best_insertion(trial, j, tcur)
                    if ins is None:
                        ok = False
                        break
                    _, rj, new = ins
                    trial[rj] = new
                    tcur[rj] = self.cost(rj, new)
                if ok and math.fsum(tcur) < math.fsum(cur) - 1e-9:
                    seqs, cur = trial, tcur
                    changed = True
            if not changed:
                break
        return seqs

    def run(self) -> list[_Route]:
        seqs = self.construct()
        budget = self.clock.deadline - self.clock.t0
        stop_at = self.clock.t0 + _SEARCH_SHARE * budget
        seqs = self.improve(seqs, stop_at)
        for _ in range(_LNS_ROUNDS):
            before = [list(sq) for sq in seqs]
            seqs = self.ruin_recreate(seqs, stop_at, 1)
            seqs = self.improve(seqs, stop_at)
            if seqs == before or time.perf_counter() > stop_at:
                break
        return self.finish(seqs)


def _least_dockings(P: _Problem) -> int:
    """A lower bound on the fleet's number of intermediate dockings: the least sum of
    ``m_r(k_r)`` over inspection counts ``k_r`` (within each ROV's allowed and required
    cages) that add up to the number of cages (cage identities relaxed)."""
    n = P.n
    inf = math.inf
    best = [0.0] + [inf] * n  # best[c]: least dockings for c inspections so far
    for rv in P.rovs:
        lo = len(rv.required)
        hi = len(rv.allowed) if rv.inspects else 0
        new = [inf] * (n + 1)
        for c in range(n + 1):
            if best[c] == inf:
                continue
            for k in range(lo, min(hi, n - c) + 1):
                m = rv.m_min(k) if k else 0
                if m is None or (k and rv.k0 < 0):
                    continue
                new[c + k] = min(new[c + k], best[c] + m)
        best = new
    return 0 if best[n] == inf else int(best[n])


def _assignment_bound(P: _Problem, deadline: float | None = None) -> float:
    """Assignment relaxation (see the module docstring), m.

    Tails (cage exits, ROV starts, ``D`` docking nodes) are matched to heads (cage entries, one
    terminal per ROV, the ``D`` docking nodes) at lower-bound leg costs; ``D`` is
    :func:`_least_dockings`. A docking node's legs use the nearest station on either side
    (which may differ: a relaxation). Every valid plan maps onto such a matching of no greater
    cost (surplus dockings are shortcut by the triangle inequality), so the optimum of the
    matching is a lower bound of every plan's total distance.
    """
    n, nr = P.n, len(P.rovs)
    nd = _least_dockings(P)
    big = 1e9
    size = n + nr + nd
    C = np.full((size, size), big)
    dock0 = n + nr  # index of the first docking node (rows and columns)
    for i in range(n):
        for j in range(n):
            if i != j:
                C[i, j] = min(P.lcc[i][di][j][dj] for di in (0, 1) for dj in (0, 1))
        C[i, n:dock0] = min(P.lcs[i][d][s] for d in (0, 1) for s in range(P.ns))
        C[i, dock0:] = min(P.lcs[i][d][s] for d in (0, 1) for s in range(P.ns))
        C[dock0:, i] = min(P.lsc[s][i][d] for d in (0, 1) for s in range(P.ns))
    for q, rv in enumerate(P.rovs):
        row = n + q
        if rv.inspects:
            for j in rv.allowed:
                direct = min(rv.lpc[j]) if rv.k0 >= 1 else math.inf
                via = min(rv.lps[s] + min(P.lsc[s][j]) for s in range(P.ns))
                C[row, j] = min(direct, via)
            C[row, dock0:] = min(rv.lps)
        C[row, n:dock0] = min((_empty_route(P, rv, f) or _INF_ROUTE).length
                              for f in range(P.ns))
    C = np.where(np.isfinite(C), C, big)
    rows, cols = linear_sum_assignment(C)
    val = float(C[rows, cols].sum())
    if val >= big:
        return math.inf
    val = max(val, _radial_bound(P))
    if deadline is not None:
        val = max(val, _capacity_bound(P, deadline))
    return val


def _radial_bound(P: _Problem) -> float:
    """A lower bound (m) from the charge structure of every plan ("radial" bound of vehicle
    routing).

    A plan's inspections split into runs flown on one charge. A run that starts at a station
    and holds ``L <= Q`` cages (``Q`` the most inspections per charge of any ROV) is at least
    ``2 max_i d_i >= (2 / Q) sum_i d_i`` long, ``d_i`` the least distance between cage ``i``'s
    inspection circle and any station; the first run of ROV r (from its start, at most ``k0_r``
    cages) is at least ``max_i (a_ri + d_i) >= (1 / k0_r) sum_i (a_ri + d_i)``, ``a_ri`` the
    least distance from the start to the circle. The least total over all ways to place the
    cages in such run slots is a min-cost assignment (cages to slots), solved exactly.
    """
    n = P.n
    insp = [rv for rv in P.rovs if rv.inspects]
    if n == 0 or not insp:
        return 0.0
    d_st = np.array([min(min(P.lcs[i][d][s], P.lsc[s][i][d]) for s in range(P.ns)
                         for d in (0, 1)) for i in range(n)])
    q = max(min(max(rv.kc, rv.k0), n) for rv in insp)
    cols: list[np.ndarray] = []
    for rv in insp:
        k0 = min(rv.k0, n)
        if k0 >= 1:
            a = np.array([min(rv.lpc[i]) if i in rv.allowed else math.inf for i in range(n)])
            cols.extend([(a + d_st) / k0] * k0)
    cols.extend([2.0 * d_st / q] * n)
    cost = np.stack(cols, axis=1)
    cost = np.where(np.isfinite(cost), cost, 1e12)
    rows, picked = linear_sum_assignment(cost)
    val = float(cost[rows, picked].sum())
    return val if val < 1e12 else 0.0


def _capacity_bound(P: _Problem, deadline: float, max_rounds: int = 60) -> float:
    """A linear-programming lower bound (m) on every valid plan's total distance.

    The successor map of a plan (each cage exit, ROV start or docking to the next cage entry,
    docking or final station) is relaxed to a fractional assignment ``x`` over lower-bound leg
    costs, with ``n`` optional docking nodes (an unused one is assigned to itself at cost 0;
    at most ``n - D`` unused, ``D`` from :func:`_least_dockings`). Cuts added while violated
    by the LP solution (HiGHS), until none is found, ``max_rounds`` or the deadline:

    - subtour elimination: ``x(inside S) <= |S| - 1`` for node sets S closed off from every
      start and terminal (self-assignments excluded);
    - rounded capacity: ``x(entering S) >= ceil(|S| / Q)`` for cage sets S, where ``Q`` is the
      most inspections any ROV can make on one charge: the visits of S split into maximal runs
      of consecutive cages, each entered once from outside S and flown on a single charge.

    Every LP value along the way is a valid bound (each cut holds for every plan); the largest
    is returned, 0 when no LP could be solved.
    """
    from scipy.optimize import linprog
    from scipy.sparse import coo_matrix, csr_matrix, vstack
    from scipy.sparse.csgraph import connected_components

    n, nr = P.n, len(P.rovs)
    if n == 0:
        return 0.0
    nd_min = _least_dockings(P)
    nd = n
    size = n + nr + nd
    dock0 = n + nr
    inf = math.inf
    C = np.full((size, size), inf)
    min_out = [min(P.lcs[i][d][s] for d in (0, 1) for s in range(P.ns)) for i in range(n)]
    min_in = [min(P.lsc[s][i][d] for d in (0, 1) for s in range(P.ns)) for i in range(n)]
    for i in range(n):
        for j in range(n):
            if i != j:
                C[i, j] = min(P.lcc[i][di][j][dj] for di in (0, 1) for dj in (0, 1))
        C[i, n:] = min_out[i]
        C[dock0:, i] = min_in[i]
    for k in range(dock0, size):
        C[k, k] = 0.0
        if not P.count_mode:
            C[k, n:dock0] = 0.0
    q_max = 1
    for q, rv in enumerate(P.rovs):
        row = n + q
        if rv.inspects:
            q_max = max(q_max, min(max(rv.k0, rv.kc), n))
            for j in rv.allowed:
                direct = min(rv.lpc[j]) if rv.k0 >= 1 else inf
                via = min(rv.lps[s] + min(P.lsc[s][j]) for s in range(P.ns))
                C[row, j] = min(direct, via)
            C[row, dock0:] = min(rv.lps)
        C[row, n:dock0] = min((_empty_route(P, rv, f) or _INF_ROUTE).length
                              for f in range(P.ns))
    tails, heads = np.nonzero(np.isfinite(C))
    cost = C[tails, heads]
    m = len(cost)
    idx = np.arange(m)
    a_eq = coo_matrix((np.ones(2 * m), (np.concatenate([tails, size + heads]),
                                        np.concatenate([idx, idx]))), shape=(2 * size, m))
    b_eq = np.ones(2 * size)
    self_loop = (tails == heads) & (tails >= dock0)
    base_ub = [csr_matrix(self_loop.astype(float)[None, :])]
    base_rhs = [float(nd - nd_min)]
    # graph nodes: cages, starts, docking nodes keep their index; terminals size..size+nr-1
    head_node = np.where((heads >= n) & (heads < dock0), size + heads - n, heads)
    n_nodes = size + nr
    open_end = np.zeros(n_nodes, dtype=bool)
    open_end[n:dock0] = True
    open_end[size:] = True
    is_cage_t = tails < n
    is_cage_h = heads < n
    cuts: list[csr_matrix] = []
    rhs: list[float] = []
    seen: set[bytes] = set()
    best = 0.0

    def add_capacity(members: np.ndarray, x: np.ndarray) -> bool:
        if len(members) <= q_max:
            return False
        mem = np.zeros(n_nodes, dtype=bool)
        mem[members] = True
        entering = (~mem[tails]) & mem[heads]
        need = math.ceil(len(members) / q_max)
        if float(x[entering].sum()) >= need - 1e-7:
            return False
        key = b"c" + mem.tobytes()
        if key in seen:
            return False
        seen.add(key)
        cuts.append(csr_matrix(-entering.astype(float)[None, :]))
        rhs.append(-float(need))
        return True

    for _ in range(max_rounds):
        left = deadline - time.perf_counter()
        if left <= 0:
            break
        a_ub = vstack(base_ub + cuts)
        res = linprog(cost, A_ub=a_ub, b_ub=np.array(base_rhs + rhs), A_eq=a_eq, b_eq=b_eq,
                      bounds=(0.0, 1.0), method="highs", options={"time_limit": max(0.05, left)})
        if res.status != 0 or res.x is None:
            break
        best = max(best, float(res.fun))
        x = res.x
        added = 0
        # subtour elimination
        sup = (x > 1e-7) & ~self_loop
        graph = coo_matrix((np.ones(int(sup.sum())), (tails[sup], head_node[sup])),
                           shape=(n_nodes, n_nodes))
        n_comp, labels = connected_components(graph, directed=False)
        for k in range(n_comp):
            members = np.nonzero(labels == k)[0]
            if open_end[members].any() or len(members) < 2:
                continue
            mem = np.zeros(n_nodes, dtype=bool)
            mem[members] = True
            inside = mem[tails] & mem[head_node] & ~self_loop
            key = b"s" + mem.tobytes()
            if float(x[inside].sum()) > len(members) - 1 + 1e-7 and key not in seen:
                seen.add(key)
                cuts.append(csr_matrix(inside.astype(float)[None, :]))
                rhs.append(float(len(members) - 1))
                added += 1
        # rounded capacity: components of the cage-to-cage support, and windows of chains
        if q_max < n:
            for thr in (1e-7, 0.5):
                cc = (x > thr) & is_cage_t & is_cage_h
                graph = coo_matrix((np.ones(int(cc.sum())), (tails[cc], heads[cc])),
                                   shape=(n, n))
                n_comp, labels = connected_components(graph, directed=False)
                for k in range(n_comp):
                    added += add_capacity(np.nonzero(labels == k)[0], x)
            succ = {int(tails[e]): int(heads[e]) for e in
                    np.nonzero((x > 0.5) & is_cage_t & is_cage_h)[0]}
            has_pred = set(succ.values())
            for s0 in [u for u in succ if u not in has_pred]:
                chain = [s0]
                while chain[-1] in succ and len(chain) <= n:
                    chain.append(succ[chain[-1]])
                for a in range(0, max(0, len(chain) - q_max)):
                    added += add_capacity(np.array(chain[a:a + q_max + 1]), x)
        if not added:
            break
    return best


# ------------------------------------------------------------------------------------------
# checks, assembly, explanation


def _precheck(P: _Problem) -> None:
    sc, it = P.scenario, P.intent
    probs = it.problems(sc)
    if probs:
        raise InfeasibleMission("the intent does not fit the world: " + "; ".join(probs))
    mn = P.rules.min_battery
    for rv in P.rovs:
        names = ", ".join(P.cage_ids[c] for c in sorted(rv.required))
        if rv.required and not rv.capable:
            raise InfeasibleMission(
                f"{rv.id} is assigned {names} but cannot inspect: {P.describe_rov(rv)} "
                f"(RULES rule 6)")
        if rv.required:
            m = rv.m_min(len(rv.required))
            if rv.k0 < 0 or m is None:
                raise InfeasibleMission(
                    f"{rv.id} is assigned {names} but its battery cannot do it: it starts at "
                    f"{rv.b0:g} % and each inspection costs {P.rules.inspection_cost:g} points "
                    f"with the level kept >= {mn:g} % (recharge to "
                    f"{P.rules.recharge_level:g} %)")
        must_move = (not rv.capable) or rv.at_station is None
        if must_move and rv.b0 < mn:
            raise InfeasibleMission(
                f"{rv.id} starts at {rv.b0:g} % battery, below the {mn:g} % minimum: even its "
                f"docking move would break the battery rule")
    for c in range(P.n):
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
                why.append(f"{rv.id}'s battery ({rv.b0:g} %) allows no inspection")
        raise InfeasibleMission(f"no ROV can inspect {P.cage_ids[c]}: " + "; ".join(why))


def _round(v: float) -> float:
    out = round(float(v), _COORD_DECIMALS)
    return 0.0 if out == 0 else out


def _actions(P: _Problem, rv: _Rov, rt: _Route) -> tuple[Action, ...]:
    if rt.final is None:
        return ()
    nodes = _nodes(P, rv, rt.stops, rt.final)
    thetas = rt.thetas if len(rt.thetas) == len(nodes) else (math.nan,) * len(nodes)
    acts: list[Action] = []
    for k, st in enumerate(rt.stops, start=1):
        if st.cage is None:
            assert st.station is not None
            sx, sy = P.sxy[st.station]
            acts.append(MoveTo(P.station_ids[st.station], _round(sx), _round(sy), 0.0))
        else:
            x, y, zi, _ = _pt(nodes[k], thetas[k])
            cid = P.cage_ids[st.cage]
            acts.append(MoveTo(cid, _round(x), _round(y), float(zi)))
            acts.append(InspectNet(cid, DIRECTIONS[st.direction], "standard",
                                   float(P.rules.standoff)))
    sx, sy = P.sxy[rt.final]
    acts.append(MoveTo(P.station_ids[rt.final], _round(sx), _round(sy), 0.0))
    return tuple(acts)


def _describe_route(P: _Problem, rv: _Rov, actions: Sequence[Action], level: float) -> str:
    if not actions:
        return f"{rv.id} stays at its station"
    parts = []
    for i, a in enumerate(actions):
        if isinstance(a, InspectNet):
            parts.append(f"inspects {a.target} {a.direction}")
        elif isinstance(a, MoveTo) and a.is_docking:
            parts.append(("ends at " if i == len(actions) - 1 else "recharges at ") + a.target)
    return f"{rv.id} " + ", ".join(parts) + f" ({format_battery_status(level)} left)"


def plan_exact(scenario: Scenario, intent: MissionIntent | None = None, *,
               time_limit_s: float = 10.0, minimize_dockings: bool = True) -> ExactResult:
    """The valid plan of least total travel distance for a world and a mission intent.

    Parameters
    ----------
    scenario : Scenario
        The world.
    intent : MissionIntent, optional
        What must be done; default :meth:`MissionIntent.inspect_all`.
    time_limit_s : float
        Wall-clock budget (s), > 0. The exact mode stops at the limit with its best plan and a
        valid lower bound; the heuristic mode uses it for local search.
    minimize_dockings : bool
        When True (default) and ``move_cost_per_m == 0``, the fleet's number of intermediate
        dockings is minimised first and the distance second (RULES soft rule "no docking that
        is not needed", read at mission level: CASES S2 docks only at the end); the bound and
        ``optimal`` then refer to plans with that least number of dockings. False: distance
        only.

    Returns
    -------
    ExactResult

    Raises
    ------
    InfeasibleMission
        No plan passes the hard rules (the reason names the ROV/cage and the limit).
    ValueError
        ``time_limit_s`` is not a positive finite number.
    """
    if not (isinstance(time_limit_s, int | float) and math.isfinite(time_limit_s)
            and time_limit_s > 0):
        raise ValueError(f"time_limit_s = {time_limit_s!r}: must be a finite number > 0 s")
    clock = _Clock(float(time_limit_s))
    if intent is None:
        intent = MissionIntent.inspect_all(scenario)
    P = _Problem(scenario, intent, bool(minimize_dockings))
    _precheck(P)
    n_seq = 0
    for rv in P.rovs:
        if rv.inspects:
            a = len(rv.allowed)
            if rv.exclusive:
                n_seq += math.factorial(len(rv.required))
            else:
                n_seq += sum(math.comb(a, k) * math.factorial(k) for k in range(a + 1))
    routes: list[_Route] | None = None
    lower = math.inf
    method = "exact"
    nodes = 0
    if n_seq <= EXACT_MAX_SEQUENCES:
        search = _ExactSearch(P, clock)
        try:
            got = search.run()
        except _TooLarge:
            got = None
            search.complete = False
        nodes = search.nodes
        if got is not None:
            routes, lower = got
        elif search.complete:
            raise InfeasibleMission(
                "no assignment of the cages keeps every ROV's battery at or above "
                f"{P.rules.min_battery:g} % (move_cost_per_m = {P.mc:g}): "
                + "; ".join(P.describe_rov(rv) for rv in P.rovs))
    if routes is None:
        method = "heuristic"
        heur = _Heuristic(P, clock)
        routes = heur.run()
        nodes += heur.moves
        lower = _assignment_bound(P, clock.deadline)
    rov_plans: dict[str, RovPlan] = {}
    per_rov: dict[str, float] = {}
    final_bat: dict[str, float] = {}
    texts = []
    for rv, rt in zip(P.rovs, routes, strict=True):
        acts = _actions(P, rv, rt)
        ro = rollout(scenario, rv.id, acts, start_battery=rv.b0)
        level = ro.steps[-1].battery_on_arrival if ro.steps else rv.b0
        per_rov[rv.id] = ro.total_distance_m
        final_bat[rv.id] = level
        rov_plans[rv.id] = RovPlan(
            acts, format_battery_status(level), format_thruster_status(rv.failed)
        )
        texts.append(_describe_route(P, rv, acts, level))
    total = math.fsum(per_rov.values())
    lower = min(lower, total)
    gap = 0.0 if total <= 0 else max(0.0, (total - lower) / total)
    optimal = method == "exact" and gap <= _OPT_RTOL
    makespan = max(per_rov.values(), default=0.0)
    status = (f"proven optimal (lower bound {lower:.3f} m)" if optimal else
              f"lower bound {lower:.3f} m, gap {100 * gap:.3g} %")
    explanation = (
        "Vehicles: " + "; ".join(P.describe_rov(rv) for rv in P.rovs) + ". Plan: "
        + "; ".join(texts) + f". Total travel {total:.3f} m, makespan {makespan:.3f} m, "
        + status + f", {method} search, {nodes} nodes."
    )
    return ExactResult(
        plan=Plan(rov_plans),
        total_distance_m=total,
        per_rov_distance_m=per_rov,
        makespan_m=makespan,
        lower_bound_m=lower,
        gap=gap,
        optimal=optimal,
        nodes_explored=nodes,
        wall_time_s=time.perf_counter() - clock.t0,
        explanation=explanation,
        method=method,
        final_battery=final_bat,
    )


