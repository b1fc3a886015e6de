"""Discrete routes of one ROV: the docking dynamic programme on lower-bound legs, the
enumeration of docking/direction patterns, and the battery-safe pattern of move-cost mode.

A *layer* of the dynamic programme maps a state ``(direction of the last helix, inspections
left on the charge, dockings used)`` to the least lower-bound length (m) of a route prefix
ending in that state. Directions alternate along a charge (rule 4); after a docking the next
direction is free. In count mode (``move_cost_per_m == 0``) a route of ``k`` inspections makes
exactly ``least_dockings(k)`` dockings; otherwise any number (a relaxation).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

from aquachat.planning.exact.problem import Problem, RovSpec
from aquachat.planning.exact.routes import RouteStop

__all__ = [
    "docking_dp",
    "enumerate_patterns",
    "order_ok",
    "pattern_bound",
    "safe_pattern",
    "sequence_bounds",
]

_State = tuple[int, int, int]  # (direction, inspections left on the charge, dockings used)
_Back = tuple[_State | None, int, int | None]  # (previous state, direction, docking station)
_Layer = dict[_State, float]


def _docking_range(P: Problem, rv: RovSpec, k: int) -> tuple[int | None, int] | None:
    """``(exact dockings or None, most dockings)`` for ``k`` inspections (None: impossible)."""
    if P.count_mode:
        m = rv.least_dockings(k)
        if m is None:
            return None
        return m, m
    return None, k


def _dp_first_layer(P: Problem, rv: RovSpec, j0: int, k0: int, kc: int,
                    m_max: int) -> tuple[_Layer, dict[_State, _Back]]:
    """States after the first cage ``j0``: flown straight from the start, or via a docking
    at the station that minimises the two legs."""
    ns = P.n_stations
    station_cage = P.legs.station_cage
    cur: _Layer = {}
    back: dict[_State, _Back] = {}
    if k0 >= 1:
        for d in (0, 1):
            cur[(d, k0 - 1, 0)] = rv.leg_start_cage[j0][d]
            back[(d, k0 - 1, 0)] = (None, d, None)
    if m_max >= 1 and kc >= 1:
        for d in (0, 1):
            s_best = min(range(ns), key=lambda q: rv.leg_start_station[q]
                         + station_cage[q][j0][d])
            c = rv.leg_start_station[s_best] + station_cage[s_best][j0][d]
            key = (d, kc - 1, 1)
            if c < cur.get(key, math.inf):
                cur[key] = c
                back[key] = (None, d, s_best)
    return cur, back


def _dp_step(P: Problem, cur: _Layer, i: int, j: int, kc: int,
             m_max: int) -> tuple[_Layer, dict[_State, _Back]]:
    """Extend every state from cage ``i`` to cage ``j`` (straight, or via a docking)."""
    inf = math.inf
    nxt: _Layer = {}
    nback: dict[_State, _Back] = {}
    cage_cage_i = P.legs.cage_cage[i]
    via_i, via_station_i = P.legs.via_dock[i], P.legs.via_dock_station[i]
    for key, cost in cur.items():
        dprev, cap, docks = key
        if cap >= 1:
            d = 1 - dprev
            nk = (d, cap - 1, docks)
            c = cost + cage_cage_i[dprev][j][d]
            if c < nxt.get(nk, inf):
                nxt[nk] = c
                nback[nk] = (key, d, None)
        if docks < m_max and kc >= 1:
            row, srow = via_i[dprev][j], via_station_i[dprev][j]
            for d in (0, 1):
                nk = (d, kc - 1, docks + 1)
                c = cost + row[d]
                if c < nxt.get(nk, inf):
                    nxt[nk] = c
                    nback[nk] = (key, d, srow[d])
    return nxt, nback


def _dp_backtrack(seq: Sequence[int], backs: list[dict[_State, _Back]],
                  final_state: _State | None) -> list[RouteStop]:
    """The stops of the best pattern ending in ``final_state`` (empty when None)."""
    stops: list[RouteStop] = []
    t = len(seq) - 1
    state = final_state
    while state is not None:
        prev, d, s = backs[t][state]
        stops.append(RouteStop(seq[t], d))
        if s is not None:
            stops.append(RouteStop(None, station=s))
        state = prev
        t -= 1
    return stops[::-1]


def docking_dp(P: Problem, rv: RovSpec,
               seq: Sequence[int]) -> tuple[list[float], list[list[RouteStop]]]:
    """Least lower-bound length (m) of a cage sequence per final station, and the best
    pattern per final station.

    States after each cage: (direction, inspections left on the charge, dockings used). In
    count mode the dockings must equal ``least_dockings(k)``; otherwise any number (a
    relaxation). A docking between two cages goes through the station that minimises the two
    legs (the state does not depend on which station it was).
    """
    k = len(seq)
    ns = P.n_stations
    inf = math.inf
    if k == 0:
        raise ValueError("empty sequence")
    docking = _docking_range(P, rv, k) if rv.start_inspections >= 0 else None
    if docking is None:
        return [inf] * ns, [[] for _ in range(ns)]
    m, m_max = docking
    kc = min(rv.charge_inspections, k)
    k0 = min(rv.start_inspections, k)
    cur, back = _dp_first_layer(P, rv, seq[0], k0, kc, m_max)
    backs = [back]
    for t in range(1, k):
        cur, back = _dp_step(P, cur, seq[t - 1], seq[t], kc, m_max)
        backs.append(back)
    best = [inf] * ns
    best_state: list[_State | None] = [None] * ns
    exit_to_station = P.legs.cage_station[seq[-1]]
    for key, cost in cur.items():
        if m is not None and key[2] != m:
            continue
        row = exit_to_station[key[0]]
        for f in range(ns):
            c = cost + row[f]
            if c < best[f]:
                best[f], best_state[f] = c, key
    return best, [_dp_backtrack(seq, backs, best_state[f]) for f in range(ns)]


# ------------------------------------------------------------------------------------------
# every admissible sequence of an ROV, along a prefix tree


def _layer_finals(P: Problem, layer: _Layer, last: int, m: int | None) -> list[float]:
    """Least length per final station of the prefixes in ``layer`` ending at cage ``last``
    (only states with ``m`` dockings when ``m`` is given)."""
    inf = math.inf
    ns = P.n_stations
    best = [inf] * ns
    exit_to_station = P.legs.cage_station[last]
    for (d, _, docks), cost in layer.items():
        if m is not None and docks != m:
            continue
        row = exit_to_station[d]
        for f in range(ns):
            c = cost + row[f]
            if c < best[f]:
                best[f] = c
    return best


def _first_layer(P: Problem, rv: RovSpec, j: int, k0: int, kc: int, m_cap: int) -> _Layer:
    """States after the first cage ``j`` (lengths only)."""
    layer: _Layer = {}
    if k0 >= 1:
        for d in (0, 1):
            layer[(d, k0 - 1, 0)] = rv.leg_start_cage[j][d]
    if m_cap >= 1 and kc >= 1:
        station_cage = P.legs.station_cage
        for d in (0, 1):
            layer[(d, kc - 1, 1)] = min(rv.leg_start_station[s] + station_cage[s][j][d]
                                        for s in range(P.n_stations))
    return layer


def _extend_layer(P: Problem, layer: _Layer, i: int, j: int, kc: int, m_cap: int) -> _Layer:
    """States after extending every prefix in ``layer`` from cage ``i`` to cage ``j``."""
    inf = math.inf
    nxt: _Layer = {}
    cage_cage_i = P.legs.cage_cage[i]
    via_i = P.legs.via_dock[i]
    for (dprev, cap, docks), cost in layer.items():
        if cap >= 1:
            d = 1 - dprev
            key = (d, cap - 1, docks)
            c = cost + cage_cage_i[dprev][j][d]
            if c < nxt.get(key, inf):
                nxt[key] = c
        if docks < m_cap and kc >= 1:
            row = via_i[dprev][j]
            for d in (0, 1):
                key = (d, kc - 1, docks + 1)
                c = cost + row[d]
                if c < nxt.get(key, inf):
                    nxt[key] = c
    return nxt


def sequence_bounds(P: Problem, rv: RovSpec) -> list[tuple[tuple[int, ...], list[float]]]:
    """Lower-bound length (m) per final station of every admissible ordered cage sequence of
    an ROV (containing its required cages, in the required order), by the docking dynamic
    programme of :func:`docking_dp` extended one cage at a time along a prefix tree."""
    allowed = sorted(rv.allowed)
    kmax = len(allowed)
    if rv.start_inspections < 0:
        return []
    if P.count_mode:
        if rv.charge_inspections <= 0:
            kmax = min(kmax, rv.start_inspections)
        m_cap = rv.least_dockings(kmax) or 0
    else:
        m_cap = kmax
    kc = min(rv.charge_inspections, kmax)
    k0 = min(rv.start_inspections, kmax)
    ordered = rv.ordered
    ord_pos = {c: i for i, c in enumerate(ordered)}
    required = rv.required
    out: list[tuple[tuple[int, ...], list[float]]] = []
    inf = math.inf

    def rec(prefix: tuple[int, ...], layer: _Layer, used: frozenset[int]) -> None:
        if required <= used:
            m = rv.least_dockings(len(prefix)) if P.count_mode else None
            bounds = _layer_finals(P, layer, prefix[-1], m)
            if any(b < inf for b in bounds):
                out.append((prefix, bounds))
        if len(prefix) >= kmax:
            return
        for j in allowed:
            if j in used:
                continue
            if j in ord_pos and any(o not in used for o in ordered[:ord_pos[j]]):
                continue
            new = _extend_layer(P, layer, prefix[-1], j, kc, m_cap)
            if new:
                rec((*prefix, j), new, used | {j})

    for j in allowed:
        if j in ord_pos and ord_pos[j] > 0:
            continue
        layer = _first_layer(P, rv, j, k0, kc, m_cap)
        if layer:
            rec((j,), layer, frozenset((j,)))
    return out


# ------------------------------------------------------------------------------------------
# explicit patterns


def enumerate_patterns(P: Problem, rv: RovSpec, seq: Sequence[int], f: int,
                       threshold: float) -> list[tuple[float, tuple[RouteStop, ...]]]:
    """Every docking/direction pattern of ``seq`` ending at ``f`` whose lower-bound length (m)
    is below ``threshold`` (battery tracked with the lower-bound legs), sorted by that bound."""
    k = len(seq)
    rules = P.rules
    mn, cost_i, rech = rules.min_battery, rules.inspection_cost, rules.recharge_level
    mc = P.move_cost_per_m
    legs = P.legs
    cage_cage, cage_station, station_cage = legs.cage_cage, legs.cage_station, legs.station_cage
    docking = _docking_range(P, rv, k)
    if docking is None:
        return []
    m, m_max = docking
    out: list[tuple[float, tuple[RouteStop, ...]]] = []
    eps = 1e-9

    def rec(t: int, dprev: int, docks: int, cost: float, bat: float,
            stops: tuple[RouteStop, ...]) -> None:
        if cost >= threshold:
            return
        prev = seq[t - 1] if t > 0 else None
        if t == k:
            leg = cage_station[prev][dprev][f]
            if (m is None or docks == m) and bat - mc * leg >= mn - eps:
                c = cost + leg
                if c < threshold:
                    out.append((c, stops))
            return
        j = seq[t]
        # straight to the next cage
        dirs = (0, 1) if t == 0 else (1 - dprev,)
        for d in dirs:
            leg = rv.leg_start_cage[j][d] if t == 0 else cage_cage[prev][dprev][j][d]
            b = bat - mc * leg
            if b >= mn - eps and b - cost_i >= mn - eps:
                rec(t + 1, d, docks, cost + leg, b - cost_i, (*stops, RouteStop(j, d)))
        # via a docking station
        if docks < m_max:
            for s in range(P.n_stations):
                leg1 = rv.leg_start_station[s] if t == 0 else cage_station[prev][dprev][s]
                b = bat - mc * leg1
                if b < mn - eps:
                    continue
                b = max(b, rech)
                for d in (0, 1):
                    leg2 = station_cage[s][j][d]
                    b2 = b - mc * leg2
                    if b2 >= mn - eps and b2 - cost_i >= mn - eps:
                        rec(t + 1, d, docks + 1, cost + leg1 + leg2, b2 - cost_i,
                            (*stops, RouteStop(None, station=s), RouteStop(j, d)))

    if rv.start_inspections >= 0:
        rec(0, 0, 0, 0.0, rv.start_battery, ())
    out.sort(key=lambda item: item[0])
    return out


def _upper_leg(a: tuple[float, float], za: float, ra: float, b: tuple[float, float], zb: float,
               rb: float) -> float:
    """Upper bound (m) of a leg between points on circles of radii ``ra``, ``rb`` around
    ``a`` and ``b`` at depths ``za``, ``zb`` (centre distance plus both radii)."""
    return math.hypot(math.dist(a, b) + ra + rb, za - zb)


def safe_pattern(P: Problem, rv: RovSpec, seq: Sequence[int], f: int) -> list[RouteStop] | None:
    """A docking/direction pattern for ``seq`` that keeps the battery rule for *any* angles
    (legs bounded above: centre distances plus the standoffs), docking before a cage whenever
    the cage and then the nearest station could not be afforded on the current charge; used
    when ``move_cost_per_m > 0`` and the shortest pattern fails its battery check."""
    r, mc, rules = P.standoff_m, P.move_cost_per_m, P.rules
    mn, ci, rech = rules.min_battery, rules.inspection_cost, rules.recharge_level
    cxy, zin, zout, sxy = P.cage_xy, P.cage_z_entry, P.cage_z_exit, P.station_xy
    eps = 1e-9
    ub = _upper_leg

    def to_station(j: int, d: int) -> float:
        return min(ub(cxy[j], zout[j][d], r, st, 0.0, 0.0) for st in sxy)

    pos, z, rad = rv.start[:2], rv.start[2], 0.0
    bat = rv.start_battery
    dprev: int | None = None
    stops: list[RouteStop] = []
    for j in seq:
        dirs = (0, 1) if dprev is None else (1 - dprev,)
        d = min(dirs, key=lambda dd: ub(pos, z, rad, cxy[j], zin[j][dd], r))
        leg = ub(pos, z, rad, cxy[j], zin[j][d], r)
        after = bat - mc * leg - ci
        if after < mn - eps or after - mc * to_station(j, d) < mn - eps:
            # dock first, at the station cheapest to pass through
            s = min(range(P.n_stations), key=lambda q: ub(pos, z, rad, sxy[q], 0.0, 0.0)
                    + ub(sxy[q], 0.0, 0.0, cxy[j], zin[j][0], r))
            if bat - mc * ub(pos, z, rad, sxy[s], 0.0, 0.0) < mn - eps:
                return None
            stops.append(RouteStop(None, station=s))
            pos, z, rad, bat = sxy[s], 0.0, 0.0, max(bat, rech)
            d = min((0, 1), key=lambda dd: ub(pos, z, rad, cxy[j], zin[j][dd], r))
            after = bat - mc * ub(pos, z, rad, cxy[j], zin[j][d], r) - ci
            if after < mn - eps or after - mc * to_station(j, d) < mn - eps:
                return None
        stops.append(RouteStop(j, d))
        pos, z, rad, bat, dprev = cxy[j], zout[j][d], r, after, d
    if bat - mc * ub(pos, z, rad, sxy[f], 0.0, 0.0) < mn - eps:
        s = min(range(P.n_stations), key=lambda q: ub(pos, z, rad, sxy[q], 0.0, 0.0))
        if rech - mc * P.legs.station_station[s][f] < mn - eps:
            return None
        stops.append(RouteStop(None, station=s))
    return stops


def pattern_bound(P: Problem, rv: RovSpec, stops: Sequence[RouteStop], f: int) -> float:
    """Lower-bound length (m) of a fixed pattern ending at ``f``: the sum of its legs."""
    legs = P.legs
    total = 0.0
    prev: tuple[str, int, int] = ("start", 0, 0)
    for st in (*stops, RouteStop(None, station=f)):
        kind, a, da = prev
        if st.cage is None:
            s = st.station
            assert s is not None
            total += (rv.leg_start_station[s] if kind == "start"
                      else legs.station_station[a][s] if kind == "station"
                      else legs.cage_station[a][da][s])
            prev = ("station", s, 0)
        else:
            j, d = st.cage, st.direction
            total += (rv.leg_start_cage[j][d] if kind == "start"
                      else legs.station_cage[a][j][d] if kind == "station"
                      else legs.cage_cage[a][da][j][d])
            prev = ("cage", j, d)
    return total


def order_ok(seq: Sequence[int], ordered: Sequence[int]) -> bool:
    """True when the cages of ``ordered`` appear in ``seq`` in that order."""
    if not ordered:
        return True
    pos = [seq.index(c) for c in ordered]
    return all(a < b for a, b in itertools.pairwise(pos))
