"""Column generation over the trip LP with per-trip angle bounds: a much stronger lower bound
(m) on the total travel of any plan with the fleet's least dockings (issue 14, item 2).

The trip LP (:mod:`~aquachat.planning.exact.trip_bound`) partitions the cages into trips
between fixed points. Its set partitioning is nearly tight (at 10 x 50 x 4 its integer optimum
is within 0.5 % of the LP, and per-station flow conservation adds nothing); what it gives away
is the *cost* of each trip: the leg bounds and the turning bound miss 3-15 % of a trip's
length. Here each trip's cost is raised to a near-exact lower bound of its optimal length, and
only where the LP needs it:

*Angle bound of a trip* (:func:`trip_angle_bounds`). For a start point ``X``, cages
``c_1 .. c_k`` in one order with alternating helix directions (rule 4) and the nearest station
``Y``, the trip's length is ``|X - q_1^in| + sum_t |q_t^out - q_{t+1}^in| + |q_k^out - Y|`` with
one horizontal point ``p_t`` per circle (arrival and departure, module
:mod:`~aquachat.planning.exact.routes`). The circle of radius ``r`` is cut into ``G`` arcs
(*cells*) of angle ``2 pi / G``. For each cell a lower bound of every leg whose end lies on it:

- a fixed end (start, station): the exact least distance from the point to the arc (the
  distance to a circle point grows with the angle from the point's bearing, so the least is at
  the arc's nearest end or at the bearing);
- between two circles: the exact least distance from one arc to the other cell's centre point,
  less ``eps = 2 r sin(pi / (2 G))`` (the farthest a point of that cell lies from its centre),
  the larger of the two sides, and never less than the circles' gap.

A dynamic programme over the cells (``k G^2`` steps per order and direction pattern) gives the
least sum of these bounds, a valid lower bound of the trip's length over every placement of
its points, minimised over the orders and patterns. A trip's cost is the largest of the trip
LP's cost and the angle bounds of the grids it has been raised to (:data:`GRIDS`).

*Column generation* (:func:`colgen_trip_bound`). All trips up to the charge are in the pool
(``Q <= 3``: about 230,000 at 10 x 50 x 4, the trip LP's columns), solved once at their first
costs (the trip LP's bound, the fallback). The restricted master LP (HiGHS) then holds the
columns the LP needs; pricing is exact over the pool: the reduced costs of every column at
the master's duals, and the (at most :data:`RAISE_PER_ROUND`) most negative are raised one
grid at a time while they still price out, then enter the master. The grids are reached in
*phases*: with the coarsest as the finest allowed until no column of the pool prices out,
then the master's columns are raised to the next grid and so on. At the end of a phase the
master's optimum is the LP optimum of the pool at the current costs, a valid bound (every cost
is a lower bound of its trip's length), so an early stop keeps the last phase's bound; between
phases the best *Lagrangian* bound (the cage rows relaxed with the master's duals:
``sum y + sum_r min rc_r + D min rc_station``, valid for any duals) is kept too. The master's
value itself is never returned before its phase converges.

Standoff: the nominal 3.0 m circle (the planner's; the validator's +- 0.1 m band is not
covered). Station capacity at the end, rule 6's forced stations and the battery beyond counts
are relaxed as in the trip LP.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np

from aquachat.planning.exact.problem import Problem
from aquachat.planning.exact.trip_bound import TripPool, solve_pool_lp, trip_pool

__all__ = ["GRIDS", "RAISE_PER_ROUND", "ColgenResult", "colgen_trip_bound", "trip_angle_bounds",
           "trip_minima"]

#: Cells per circle of the angle bounds, coarse to fine (a column is raised one at a time).
GRIDS = (24, 64, 128)
_TOL = 1e-7  # reduced cost (m) below which a column prices out
#: Most columns raised (and entering the master) per pricing round.
RAISE_PER_ROUND = 500
_SAFETY = 1e-9  # relative safety off every bound (floating point)


@dataclass(frozen=True)
class ColgenResult:
    """What :func:`colgen_trip_bound` found.

    Attributes
    ----------
    bound : float
        The valid lower bound (m); ``-inf`` when the trip LP does not apply.
    trip_lp : float
        The trip LP's bound at its first costs (m), for comparison.
    converged : bool
        True: no column of the pool prices out (the bound is the pool LP's optimum).
    rounds : int
        Master LPs solved.
    raised : tuple of int
        Columns raised to each grid of :data:`GRIDS`.
    master_columns : int
        Columns in the master at the end.
    phases : tuple of float
        The bound (m) when the pool converged with each grid of :data:`GRIDS` as the finest
        (one entry per grid reached).
    phase_seconds : tuple of float
        Wall time (s) from the start when each of ``phases`` was reached.
    seconds : float
        Wall time (s).
    station_trip_min : tuple of float
        ``[q]``: a lower bound (m) of the length of every trip from a station over ``q``
        cages back to a station (``inf`` where the pool has none; ``q = 0 .. Q``), the least
        cost of the pool's station trips of that size with the least raised to the finest
        grid (:func:`trip_minima`); empty when the trip LP does not apply.
    start_trip_min : tuple of tuple of float
        ``[r][q]``: the same for ROV ``r``'s first trip (from its start over ``q`` cages to a
        station; ``q = 0``: straight to a station, 0 when it stays).
    """

    bound: float
    trip_lp: float
    converged: bool
    rounds: int
    raised: tuple[int, ...]
    master_columns: int
    phases: tuple[float, ...]
    phase_seconds: tuple[float, ...]
    seconds: float
    station_trip_min: tuple[float, ...] = ()
    start_trip_min: tuple[tuple[float, ...], ...] = ()


@numba.njit(cache=True)
def _arc_dist(cx: float, cy: float, r: float, g: int, G: int, px: float, py: float) -> float:
    """Least horizontal distance (m) from ``(px, py)`` to cell ``g`` (angles within
    ``pi / G`` of ``2 pi g / G``) of the circle of radius ``r`` around ``(cx, cy)``."""
    dx, dy = px - cx, py - cy
    rho = math.sqrt(dx * dx + dy * dy)
    delta = 2.0 * math.pi * g / G - math.atan2(dy, dx)
    delta = abs((delta + math.pi) % (2.0 * math.pi) - math.pi)
    delta = max(delta - math.pi / G, 0.0)
    d2 = rho * rho + r * r - 2.0 * r * rho * math.cos(delta)
    return math.sqrt(max(d2, 0.0))


@numba.njit(cache=True)
def _arc_dist_table(cx: float, cy: float, r: float, G: int, px: np.ndarray, py: np.ndarray,
                    out: np.ndarray) -> None:
    """``out[g, h]``: :func:`_arc_dist` from point ``(px[h], py[h])`` to cell ``g`` of the
    circle, from the grid's cosines and sines (no trigonometry per entry)."""
    half = math.pi / G
    ch, sh = math.cos(half), math.sin(half)
    cg = np.empty(G)
    sg = np.empty(G)
    for g in range(G):
        cg[g], sg[g] = math.cos(2.0 * math.pi * g / G), math.sin(2.0 * math.pi * g / G)
    for h in range(px.shape[0]):
        dx, dy = px[h] - cx, py[h] - cy
        rho = math.sqrt(dx * dx + dy * dy)
        if rho > 0.0:
            ux, uy = dx / rho, dy / rho
        else:
            ux, uy = 1.0, 0.0
        for g in range(G):
            cd = cg[g] * ux + sg[g] * uy  # cos of the angle between cell centre and bearing
            sd = abs(sg[g] * ux - cg[g] * uy)
            # cos(max(|delta| - half, 0)): the bearing inside the cell gives cos 0 = 1
            c = 1.0 if cd >= ch else cd * ch + sd * sh
            d2 = rho * rho + r * r - 2.0 * r * rho * c
            out[g, h] = math.sqrt(max(d2, 0.0))


@numba.njit(cache=True)
def _pair_cells(ax: float, ay: float, bx: float, by: float, r: float, G: int,
                gap: float) -> np.ndarray:
    """``[g, h]``: lower bound (m) of the horizontal distance between cell ``g`` of circle
    ``a`` and cell ``h`` of circle ``b`` (module docstring): exact for disjoint circles,
    else the point-to-arc distance less ``eps``."""
    pax = np.empty(G)
    pay = np.empty(G)
    pbx = np.empty(G)
    pby = np.empty(G)
    disjoint = gap > 0.0
    shift = math.pi / G if disjoint else 0.0  # cell edges (upper edge of cell g), or centres
    for g in range(G):
        th = 2.0 * math.pi * g / G + shift
        pax[g], pay[g] = ax + r * math.cos(th), ay + r * math.sin(th)
        pbx[g], pby[g] = bx + r * math.cos(th), by + r * math.sin(th)
    to_b = np.empty((G, G))  # [h, e]: point e of a to cell h of b
    to_a = np.empty((G, G))  # [g, e]: point e of b to cell g of a
    _arc_dist_table(bx, by, r, G, pax, pay, to_b)
    _arc_dist_table(ax, ay, r, G, pbx, pby, to_a)
    out = np.empty((G, G))
    if not disjoint:
        eps = 2.0 * r * math.sin(math.pi / (2.0 * G))
        for g in range(G):
            for h in range(G):
                out[g, h] = max(gap, to_a[g, h] - eps, to_b[h, g] - eps, 0.0)
        return out
    # disjoint circles: the distance between two arcs is least on an edge of the cell pair
    # (point to arc, exact) or at the circles' nearest points (the only interior minimum)
    for g in range(G):
        for h in range(G):
            v = min(to_b[h, g], to_b[h, (g - 1) % G], to_a[g, h], to_a[g, (h - 1) % G])
            out[g, h] = max(v, gap)
    ga = int(math.floor((math.atan2(by - ay, bx - ax) / (2.0 * math.pi)) * G + 0.5)) % G
    hb = int(math.floor((math.atan2(ay - by, ax - bx) / (2.0 * math.pi)) * G + 0.5)) % G
    out[ga, hb] = gap
    return out


@numba.njit(cache=True)
def _point_cells(cx: float, cy: float, r: float, G: int, px: np.ndarray, py: np.ndarray,
                 pz: np.ndarray, z: float) -> np.ndarray:
    """``[g]``: least 3-D distance (m) from the nearest of the points ``(px, py, pz)`` to
    cell ``g`` of the circle at depth ``z``."""
    out = np.full(G, np.inf)
    for g in range(G):
        for s in range(px.shape[0]):
            h = _arc_dist(cx, cy, r, g, G, px[s], py[s])
            dz = pz[s] - z
            out[g] = min(out[g], math.sqrt(h * h + dz * dz))
    return out


@numba.njit(cache=True)
def _dp_columns(cols: np.ndarray, size: np.ndarray, src: np.ndarray, todo: np.ndarray,
                perms: np.ndarray, perm_lo: np.ndarray, perm_hi: np.ndarray,
                canonical: np.ndarray, start_cells: np.ndarray, end_cells: np.ndarray,
                pair: np.ndarray, pair_of: np.ndarray, z_in: np.ndarray, z_out: np.ndarray,
                out: np.ndarray) -> None:
    """The angle bound (m) of each column ``todo[i]`` into ``out[i]`` (module docstring).

    ``start_cells[src, j, d, g]``: start legs (source 0: any station, ``1 + r``: ROV ``r``);
    ``end_cells[j, d, g]``: legs to the nearest station; ``pair[pair_of[a, b]]``: the cell
    table of circles ``min(a, b)``, ``max(a, b)``; ``perms[perm_lo[k]:perm_hi[k]]``: the
    orders of ``k`` cages (``canonical``: first index below last, enough for a station trip,
    whose reverse has the same bound)."""
    G = end_cells.shape[2]
    V = np.empty(G)
    W = np.empty(G)
    for i in range(todo.shape[0]):
        m = todo[i]
        k = size[m]
        s = src[m]
        best = np.inf
        for p in range(perm_lo[k], perm_hi[k]):
            if s == 0 and k > 1 and not canonical[p]:
                continue
            for d0 in range(2):
                c0 = cols[m, perms[p, 0]]
                for g in range(G):
                    V[g] = start_cells[s, c0, d0, g]
                for t in range(k - 1):
                    a = cols[m, perms[p, t]]
                    b = cols[m, perms[p, t + 1]]
                    da = (d0 + t) % 2
                    db = (d0 + t + 1) % 2
                    dz = z_out[a, da] - z_in[b, db]
                    dz2 = dz * dz
                    q = pair_of[a, b]
                    flip = a > b
                    for h in range(G):
                        low = np.inf
                        for g in range(G):
                            hv = float(pair[q, h, g] if flip else pair[q, g, h])
                            v = V[g] + (hv if dz2 == 0.0 else math.sqrt(hv * hv + dz2))
                            if v < low:
                                low = v
                        W[h] = low
                    for g in range(G):
                        V[g] = W[g]
                last = cols[m, perms[p, k - 1]]
                dl = (d0 + k - 1) % 2
                for g in range(G):
                    v = V[g] + end_cells[last, dl, g]
                    if v < best:
                        best = v
        out[i] = best


def _perm_tables(Q: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Orders of ``k = 1 .. Q`` cages as rows of one table, each ``k``'s range and whether
    the order is canonical (first index below the last)."""
    rows, lo, hi, canon = [], [0] * (Q + 1), [0] * (Q + 1), []
    for k in range(1, Q + 1):
        lo[k] = len(rows)
        for perm in itertools.permutations(range(k)):
            rows.append(list(perm) + [0] * (Q - k))
            canon.append(perm[0] < perm[-1] if k > 1 else True)
        hi[k] = len(rows)
    return (np.array(rows, dtype=np.int64).reshape(len(rows), max(Q, 1)),
            np.array(lo, dtype=np.int64), np.array(hi, dtype=np.int64),
            np.array(canon, dtype=np.bool_))


class _AngleBounds:
    """The angle-bound tables of one problem and grid, cell tables of circle pairs made on
    first use."""

    def __init__(self, P: Problem, G: int):
        self.G = G
        n, r = P.n_cages, P.standoff_m
        self.xy = np.asarray(P.cage_xy, dtype=float).reshape(n, 2)
        self.r = r
        self.z_in = np.asarray(P.cage_z_entry, dtype=float).reshape(n, 2)
        self.z_out = np.asarray(P.cage_z_exit, dtype=float).reshape(n, 2)
        st = np.asarray(P.station_xy, dtype=float).reshape(P.n_stations, 2)
        st_z = np.zeros(P.n_stations)
        sources = [(st[:, 0], st[:, 1], st_z)]
        for rv in P.rovs:
            x, y, z = (float(v) for v in rv.start)
            sources.append((np.array([x]), np.array([y]), np.array([z])))
        self.start_cells = np.empty((len(sources), n, 2, G))
        self.end_cells = np.empty((n, 2, G))
        for j in range(n):
            cx, cy = self.xy[j]
            for d in range(2):
                for s, (px, py, pz) in enumerate(sources):
                    self.start_cells[s, j, d] = _point_cells(cx, cy, r, G, px, py, pz,
                                                             self.z_in[j, d])
                self.end_cells[j, d] = _point_cells(cx, cy, r, G, st[:, 0], st[:, 1], st_z,
                                                    self.z_out[j, d])
        self.pair_of = np.full((n, n), -1, dtype=np.int64)
        self.pair = np.empty((0, G, G), dtype=np.float32)
        self.n_pairs = 0

    def ensure_pairs(self, cols: np.ndarray) -> None:
        """Make the cell tables of every circle pair within the trips ``cols`` (rows, -1
        padded). Stored as float32 rounded down (one step toward -inf), so still bounds; the
        store grows geometrically, to at most one table per pair (``4 G^2`` bytes each)."""
        need = set()
        for t1 in range(cols.shape[1]):
            for t2 in range(t1 + 1, cols.shape[1]):
                a, b = cols[:, t1], cols[:, t2]
                ok = (a >= 0) & (b >= 0)
                lo, hi = np.minimum(a[ok], b[ok]), np.maximum(a[ok], b[ok])
                fresh = self.pair_of[lo, hi] < 0
                need.update(zip(lo[fresh].tolist(), hi[fresh].tolist(), strict=True))
        if not need:
            return
        base = self.n_pairs
        if base + len(need) > self.pair.shape[0]:
            n = self.pair_of.shape[0]
            size = min(max(2 * self.pair.shape[0], 64), n * (n - 1) // 2)
            grown = np.empty((max(size, base + len(need)), self.G, self.G), dtype=np.float32)
            grown[:base] = self.pair[:base]
            self.pair = grown
        down = np.float32(-np.inf)
        for q, (a, b) in enumerate(sorted(need)):
            (ax, ay), (bx, by) = self.xy[a], self.xy[b]
            gap = max(math.hypot(ax - bx, ay - by) - 2.0 * self.r, 0.0)
            table = _pair_cells(ax, ay, bx, by, self.r, self.G, gap)
            self.pair[base + q] = np.nextafter(table.astype(np.float32), down)
            self.pair_of[a, b] = self.pair_of[b, a] = base + q
        self.n_pairs = base + len(need)


def trip_angle_bounds(P: Problem, pool: TripPool, columns: np.ndarray, G: int,
                      tables: _AngleBounds | None = None) -> np.ndarray:
    """The angle bound (m, module docstring) on a ``G``-cell grid of the pool's trips
    ``columns``: a lower bound of each trip's length over its orders, helix directions
    (alternating) and inspection points. Trips without cages get ``-inf`` (no bound)."""
    tables = tables if tables is not None else _AngleBounds(P, G)
    columns = np.asarray(columns, dtype=np.int64)
    Q = pool.cages.shape[1]
    perms, lo, hi, canon = _perm_tables(Q)
    tables.ensure_pairs(pool.cages[columns])
    out = np.full(len(columns), -np.inf)
    has = pool.size[columns] > 0
    todo = columns[has]
    vals = np.empty(len(todo))
    _dp_columns(pool.cages, pool.size, pool.group + 1, todo, perms, lo, hi, canon,
                tables.start_cells, tables.end_cells, tables.pair, tables.pair_of,
                tables.z_in, tables.z_out, vals)
    out[has] = vals * (1.0 - _SAFETY) - _SAFETY
    return out


@dataclass
class _State:
    """The column generation's working state."""

    cost: np.ndarray
    level: np.ndarray  # grids each column was raised to (0: the trip LP's cost only)
    in_master: np.ndarray
    best: float = -math.inf


def _duals(pool: TripPool, res: object) -> np.ndarray:
    """Row duals of the pool's rows from scipy's HiGHS result (the count row's sign made
    that of ``a x >= D`` when it is an inequality)."""
    eq = np.asarray(res.eqlin.marginals, dtype=float)  # type: ignore[attr-defined]
    if pool.exact_count:
        return eq
    ub = np.asarray(res.ineqlin.marginals, dtype=float)  # type: ignore[attr-defined]
    return np.concatenate([eq, -ub])


def _lagrangian(pool: TripPool, cost: np.ndarray, y_cage: np.ndarray) -> float:
    """The Lagrangian bound (m) of the pool LP at ``cost`` with the cage rows relaxed by
    ``y_cage``: ``sum y + sum_r min_r rc + count * min_station rc`` (module docstring)."""
    n, nr = pool.n_cages, pool.n_rovs
    y = np.concatenate([y_cage, np.zeros(nr + 1)])
    rc = cost - pool.A.T @ y
    total = float(y_cage.sum())
    groups = np.full(nr + 1, np.inf)
    np.minimum.at(groups, pool.group, rc)  # group -1 lands in the last slot
    total += float(groups[:nr].sum())
    if np.any(pool.group < 0):
        m = float(groups[nr])
        count = pool.dockings if (pool.exact_count or m >= 0) else n
        total += count * m
    elif pool.dockings > 0:
        return -math.inf
    return total


def _raise(P: Problem, pool: TripPool, st: _State, cols: np.ndarray,
           tables: list[_AngleBounds]) -> None:
    """Raise each of ``cols`` one grid (their cost to the larger of it and that grid's
    bound)."""
    for lv in np.unique(st.level[cols]):
        sel = cols[st.level[cols] == lv]
        if lv >= len(GRIDS):
            continue
        val = trip_angle_bounds(P, pool, sel, GRIDS[lv], tables[lv])
        st.cost[sel] = np.maximum(st.cost[sel], val)
        st.level[sel] = lv + 1


def _master(pool: TripPool, st: _State) -> tuple[float, np.ndarray] | None:
    """The master LP over the columns in it: optimum (m) and row duals; None if not
    solved."""
    cols = np.flatnonzero(st.in_master)
    res = solve_pool_lp(pool, st.cost, cols)
    if res.status != 0:
        return None
    return float(res.fun), _duals(pool, res)


def colgen_trip_bound(P: Problem, check: Callable[[], bool] | None = None,
                      max_rounds: int = 200) -> ColgenResult:
    """The column generation bound of the module docstring (m).

    Parameters
    ----------
    P : Problem
        The problem (the trip LP must apply, else the bound is ``-inf``).
    check : callable, optional
        Returns True when out of time; read between rounds and inside the raising.
    max_rounds : int
        Most master LPs.

    Returns
    -------
    ColgenResult
        ``bound``: the master's optimum when converged, else the best Lagrangian bound (at
        least the trip LP's optimum either way).
    """
    t0 = time.perf_counter()
    over = check if check is not None else (lambda: False)
    pool = trip_pool(P, check)
    res = solve_pool_lp(pool) if pool is not None and not over() else None
    if pool is None or res is None or res.status != 0:
        return ColgenResult(-math.inf, -math.inf, False, 0, (0,) * len(GRIDS), 0, (), (),
                            time.perf_counter() - t0)
    base = float(res.fun) * (1 - _SAFETY) - _SAFETY
    m = len(pool.cost)
    st = _State(pool.cost.copy(), np.zeros(m, dtype=np.int64), np.zeros(m, dtype=bool), base)
    tables = [_AngleBounds(P, G) for G in GRIDS]
    y = _duals(pool, res)
    start = np.flatnonzero((res.x > 1e-9) | (pool.cost - pool.A.T @ y < 1.0))
    st.in_master[np.union1d(start, np.flatnonzero(pool.size == 0))] = True
    rounds, phases, phase_s = 0, [], []
    for top in range(1, len(GRIDS) + 1):
        if over() or not _raise_master(P, pool, st, top, tables, over):
            break
        done, rounds = _converge(P, pool, st, top, tables, over, rounds, max_rounds)
        if not done:
            break
        phases.append(st.best)
        phase_s.append(time.perf_counter() - t0)
    station_min, start_min = trip_minima(P, pool, st, tables, over)
    raised = tuple(int(np.count_nonzero(st.level >= i + 1)) for i in range(len(GRIDS)))
    return ColgenResult(st.best, base, len(phases) == len(GRIDS), rounds, raised,
                        int(st.in_master.sum()), tuple(phases), tuple(phase_s),
                        time.perf_counter() - t0, station_min, start_min)


def trip_minima(P: Problem, pool: TripPool, st: _State, tables: list[_AngleBounds],
                over: Callable[[], bool]
                ) -> tuple[tuple[float, ...], tuple[tuple[float, ...], ...]]:
    """Per class of trips (station trips, each ROV's first trips) and size ``q``: a lower
    bound (m) of the length of every trip of the class, the least cost of its columns.

    Costs are lower bounds of the trips' lengths, so their least is one for the class; the
    least column is raised to the finest grid, and again while a raise moves the least to
    another column (stopped when ``over()``: the least of the costs as they are is still a
    bound). For the makespan's count bound (:func:`~aquachat.planning.exact.bounds.
    makespan_count_bound`).
    """
    Q = pool.cages.shape[1]
    top = len(GRIDS)

    def least(mask: np.ndarray) -> float:
        cols = np.flatnonzero(mask)
        if not cols.size:
            return math.inf
        while True:
            j = int(cols[np.argmin(st.cost[cols])])
            if st.level[j] >= top or pool.size[j] == 0 or over():
                return float(st.cost[j]) * (1 - _SAFETY) - _SAFETY
            while st.level[j] < top:
                _raise(P, pool, st, np.array([j]), tables)

    station = tuple(least((pool.group < 0) & (pool.size == q)) for q in range(Q + 1))
    start = tuple(tuple(least((pool.group == r) & (pool.size == q)) for q in range(Q + 1))
                  for r in range(pool.n_rovs))
    return station, start


def _raise_master(P: Problem, pool: TripPool, st: _State, top: int,
                  tables: list[_AngleBounds], over: Callable[[], bool]) -> bool:
    """Raise every column of the master to grid ``top`` (False: out of time)."""
    cols = np.flatnonzero(st.in_master & (pool.size > 0))
    while True:
        low = cols[st.level[cols] < top]
        if low.size == 0:
            return True
        if over():
            return False
        _raise(P, pool, st, low, tables)


def _converge(P: Problem, pool: TripPool, st: _State, top: int, tables: list[_AngleBounds],
              over: Callable[[], bool], rounds: int, max_rounds: int) -> tuple[bool, int]:
    """Master LPs and pricing with grid ``top`` as the finest until no column prices out
    (True; the master's optimum then bounds, recorded in ``st.best``) or time or rounds
    run out (False). Each master's Lagrangian bound is recorded. Returns (converged,
    rounds so far)."""
    while rounds < max_rounds and not over():
        got = _master(pool, st)
        rounds += 1
        if got is None:
            return False, rounds
        value, y = got
        lag = _lagrangian(pool, st.cost, y[:pool.n_cages])
        st.best = max(st.best, lag)
        added = _price(P, pool, st, y, tables, over, top)
        if added is None:
            return False, rounds
        if added == 0:
            st.best = max(st.best, value * (1 - _SAFETY) - _SAFETY)
            return True, rounds
    return False, rounds


def _price(P: Problem, pool: TripPool, st: _State, y: np.ndarray,
           tables: list[_AngleBounds], over: Callable[[], bool], top: int) -> int | None:
    """Price the whole pool at duals ``y``: raise the (at most :data:`RAISE_PER_ROUND`)
    columns with the most negative reduced costs one grid at a time up to grid ``top``
    while they still price out, then add to the master those that still do. Returns how
    many entered (0: no column of the pool prices out), None when out of time."""
    while True:
        rc = st.cost - pool.A.T @ y
        neg = np.flatnonzero((rc < -_TOL) & ~st.in_master)
        if neg.size == 0:
            return 0
        chosen = neg[np.argsort(rc[neg])][:RAISE_PER_ROUND]
        while True:
            low = chosen[st.level[chosen] < top]
            if low.size == 0:
                break
            if over():
                return None
            _raise(P, pool, st, low, tables)
            rc_low = st.cost[low] - pool.A[:, low].T @ y
            chosen = np.concatenate([chosen[st.level[chosen] >= top], low[rc_low < -_TOL]])
        if chosen.size:  # else all chosen were raised out of pricing: look at the pool again
            st.in_master[chosen] = True
            return int(chosen.size)
