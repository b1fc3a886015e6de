"""Routes of the exact planner: discrete stops, where on each inspection circle an ROV
stands, and the solved route of one ROV.

A *discrete route* is a sequence of :class:`RouteStop` (cage visits with a helix direction,
dockings at stations) ending at a final station; :func:`route_nodes` turns it into the geometric
nodes below, :func:`refine_stops` optimises its angles and checks the battery with the true legs.

Geometry
--------
For a fixed *discrete* route (start point, then a sequence of cage visits with a helix direction
each and of docking stations, ending at a final station) the only free quantities are the
angles ``theta_i`` of the inspection points ``c_i + r (cos theta_i, sin theta_i)`` on the circles
of horizontal radius ``r`` (the standoff, m) around the cage centres. A cage visit enters at
``(p_i, z_in)`` (the helix start) and leaves at ``(p_i, z_out)`` (the helix end); the helix
itself is not travel (as in :func:`aquachat.planning.rollout.rollout`). The route length is the
sum of the straight 3-D legs between consecutive positions::

    L(theta) = sum_legs || q_k - q_{k+1} ||        (m)

Refinement (upper bound)
------------------------
:func:`refine_route` minimises ``L`` by cyclic coordinate descent: each angle in turn is set to
the global minimiser of the 1-D function ``|a - p(theta), z_in| + |p(theta), z_out - b|`` (a 48
point grid, then safeguarded Newton steps on the analytic derivatives to ``|step| < 1e-13``),
sweeps repeat until a sweep lowers ``L`` by less than ``1e-13 (1 + L)``. Deterministic; every
iterate is feasible (on the circles), so the value is a valid upper bound of the route's optimum.

Certificate (lower bound)
-------------------------
Replacing each circle by its disk makes the problem convex (a sum of Euclidean norms of affine
maps over a product of disks). For any feasible ``x`` the Frank-Wolfe inequality gives

    min_disks L >= L(x) + min_{y in disks} grad L(x) . (y - x)
                 = L(x) - sum_i r (|g_i| + g_i . n_i)

(``g_i`` the gradient with respect to point ``i``'s horizontal position, ``n_i`` its outward
unit normal), a valid lower bound of the route's optimum over the circles too (circle subset
disk). At a local minimiser on the circles where every gradient points into the disk
(``g_i = -|g_i| n_i``: the path bends around the cage rather than wanting to cut through it) the
bound equals ``L`` up to the square of the residual, which proves the refined angles globally
optimal for that route. When some point wants to move inwards the bound is weaker (still valid)
and the exact planner reports the remaining gap.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from aquachat.planning.exact.problem import Problem, RovSpec

__all__ = [
    "INF_ROUTE",
    "CageVisit",
    "FixedPoint",
    "RefinedRoute",
    "RouteNode",
    "RouteStop",
    "SolvedRoute",
    "battery_ok",
    "circle_gap",
    "empty_route",
    "node_point",
    "quick_route_length",
    "refine_route",
    "refine_stops",
    "route_length",
    "route_nodes",
    "with_final",
]

_GRID = 48
_STOP_EVERY = 256  # nodes of a sweep between two reads of refine_route's stop
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, slots=True)
class FixedPoint:
    """A fixed position of a route (the ROV start, a docking station): (x, y, z) in m."""

    x: float
    y: float
    z: float


@dataclass(frozen=True, slots=True)
class CageVisit:
    """A cage visit: inspection circle centre (cx, cy), radius r (m), helix from z_in to z_out."""

    cx: float
    cy: float
    r: float
    z_in: float
    z_out: float


RouteNode = FixedPoint | CageVisit


@dataclass(frozen=True)
class RefinedRoute:
    """Result of :func:`refine_route`.

    Attributes
    ----------
    thetas : tuple of float
        Angle (rad) of each node's inspection point; ``nan`` for fixed points.
    length_m : float
        Route length at these angles (m): an upper bound of the route's optimum.
    lower_bound_m : float
        Frank-Wolfe bound of the disk relaxation (m): a lower bound of the route's optimum.
    sweeps : int
        Coordinate-descent sweeps used.
    """

    thetas: tuple[float, ...]
    length_m: float
    lower_bound_m: float
    sweeps: int

    def points(self, nodes: Sequence[RouteNode]) -> list[tuple[float, float, float, float]]:
        """Per node ``(x, y, z_in, z_out)`` in m at the refined angles."""
        out = []
        for node, th in zip(nodes, self.thetas, strict=True):
            if isinstance(node, FixedPoint):
                out.append((node.x, node.y, node.z, node.z))
            else:
                out.append((node.cx + node.r * math.cos(th), node.cy + node.r * math.sin(th),
                            node.z_in, node.z_out))
        return out


def circle_gap(d_centres: float, r1: float, r2: float) -> float:
    """Least horizontal distance (m) between two circles of radii r1, r2 whose centres are
    ``d_centres`` apart (0 when they intersect)."""
    if d_centres >= r1 + r2:
        return d_centres - r1 - r2
    if d_centres <= abs(r1 - r2):
        return abs(r1 - r2) - d_centres
    return 0.0


def _xy(node: RouteNode, th: float) -> tuple[float, float]:
    if isinstance(node, FixedPoint):
        return node.x, node.y
    return node.cx + node.r * math.cos(th), node.cy + node.r * math.sin(th)


def _z_in(node: RouteNode) -> float:
    return node.z if isinstance(node, FixedPoint) else node.z_in


def _z_out(node: RouteNode) -> float:
    return node.z if isinstance(node, FixedPoint) else node.z_out


def route_length(nodes: Sequence[RouteNode], thetas: Sequence[float]) -> float:
    """Length (m) of the route through ``nodes`` at angles ``thetas`` (helices excluded)."""
    total = 0.0
    px, py = _xy(nodes[0], thetas[0])
    pz = _z_out(nodes[0])
    for node, th in zip(nodes[1:], thetas[1:], strict=True):
        x, y = _xy(node, th)
        total += math.sqrt((x - px) ** 2 + (y - py) ** 2 + (_z_in(node) - pz) ** 2)
        px, py, pz = x, y, _z_out(node)
    return total


def _h(th: float, v: CageVisit, ax: float, ay: float, dza: float, bx: float, by: float,
       dzb: float) -> float:
    ux = v.cx + v.r * math.cos(th)
    uy = v.cy + v.r * math.sin(th)
    return math.sqrt((ux - ax) ** 2 + (uy - ay) ** 2 + dza * dza) + math.sqrt(
        (ux - bx) ** 2 + (uy - by) ** 2 + dzb * dzb)


def _h_derivs(th: float, v: CageVisit, ax: float, ay: float, dza: float, bx: float, by: float,
              dzb: float) -> tuple[float, float, float]:
    c, s = math.cos(th), math.sin(th)
    r = v.r
    ux, uy = v.cx + r * c, v.cy + r * s
    upx, upy = -r * s, r * c
    h = hp = hpp = 0.0
    for px, py, dz in ((ax, ay, dza), (bx, by, dzb)):
        wx, wy = ux - px, uy - py
        t = math.sqrt(wx * wx + wy * wy + dz * dz)
        h += t
        if t > 1e-15:
            tp = (wx * upx + wy * upy) / t
            hp += tp
            hpp += (r * r - r * (wx * c + wy * s)) / t - tp * tp / t
    return h, hp, hpp


def _local_min(th: float, v: CageVisit, args: tuple[float, ...]) -> tuple[float, float]:
    h, hp, hpp = _h_derivs(th, v, *args)
    for _ in range(60):
        step = -hp / hpp if hpp > 1e-12 else -math.copysign(0.25, hp)
        step = max(-0.5, min(0.5, step))
        if abs(step) < 1e-13:
            break
        for _ in range(50):
            h_new = _h(th + step, v, *args)
            if h_new <= h:
                break
            step *= 0.5
        else:
            break
        if abs(step) < 1e-13:
            break
        th += step
        h, hp, hpp = _h_derivs(th, v, *args)
    return math.remainder(th, _TWO_PI), h


def _best_angle(v: CageVisit, args: tuple[float, ...], th0: float | None) -> tuple[float, float]:
    if th0 is not None:
        return _local_min(th0, v, args)
    best_th, best_h = 0.0, math.inf
    for k in range(_GRID):
        th = -math.pi + _TWO_PI * k / _GRID
        h = _h(th, v, *args)
        if h < best_h:
            best_th, best_h = th, h
    return _local_min(best_th, v, args)


def _neighbours(nodes: Sequence[RouteNode], th: list[float], i: int) -> tuple[float, ...]:
    node = nodes[i]
    ax, ay = _xy(nodes[i - 1], th[i - 1])
    dza = _z_out(nodes[i - 1]) - _z_in(node)
    if i + 1 < len(nodes):
        bx, by = _xy(nodes[i + 1], th[i + 1])
        dzb = _z_in(nodes[i + 1]) - _z_out(node)
    else:  # a route never ends at a cage; keep the function defined anyway
        bx, by, dzb = ax, ay, 0.0
    return ax, ay, dza, bx, by, dzb


def _fw_lower_bound(nodes: Sequence[RouteNode], th: list[float], length: float) -> float:
    gap = 0.0
    for i, node in enumerate(nodes):
        if not isinstance(node, CageVisit):
            continue
        c, s = math.cos(th[i]), math.sin(th[i])
        ux, uy = node.cx + node.r * c, node.cy + node.r * s
        gx = gy = 0.0
        for j, zself in ((i - 1, node.z_in), (i + 1, node.z_out)):
            if j < 0 or j >= len(nodes):
                continue
            other = nodes[j]
            ox, oy = _xy(other, th[j])
            oz = _z_out(other) if j < i else _z_in(other)
            t = math.sqrt((ux - ox) ** 2 + (uy - oy) ** 2 + (zself - oz) ** 2)
            if t > 1e-15:
                gx += (ux - ox) / t
                gy += (uy - oy) / t
        gap += node.r * (math.hypot(gx, gy) + gx * c + gy * s)
    return length - gap


def _initial_angles(nodes: Sequence[RouteNode]) -> list[float]:
    """Angles (rad) towards the mean of each cage node's neighbours' reference points
    (centres; ``nan`` for fixed points): where :func:`refine_route` starts."""
    n = len(nodes)
    th = [math.nan] * n
    for i in range(n):
        v = nodes[i]
        if not isinstance(v, CageVisit):
            continue
        refs = []
        for j in (i - 1, i + 1):
            if 0 <= j < n:
                o = nodes[j]
                refs.append((o.x, o.y) if isinstance(o, FixedPoint) else (o.cx, o.cy))
        mx = sum(p[0] for p in refs) / len(refs) - v.cx
        my = sum(p[1] for p in refs) / len(refs) - v.cy
        th[i] = math.atan2(my, mx) if (mx or my) else 0.0
    return th


def quick_route_length(nodes: Sequence[RouteNode], sweeps: int = 0) -> float:
    """A fast upper bound (m) of a fixed route's optimum, for search: the length at
    :func:`refine_route`'s starting angles after ``sweeps`` sweeps of local (Newton) angle
    steps without its grid (each angle only ever moves to a point that is no longer). Within
    about 0.3 % of the refined length with ``sweeps = 0`` and 1e-5 with 2 on the benchmark
    worlds; the plan itself is always refined by :func:`refine_route`."""
    th = _initial_angles(nodes)
    th_eval = [0.0 if math.isnan(t) else t for t in th]
    cage_idx = [i for i in range(len(nodes)) if isinstance(nodes[i], CageVisit)]
    for _ in range(sweeps):
        for i in cage_idx:
            v = nodes[i]
            assert isinstance(v, CageVisit)
            args = _neighbours(nodes, th_eval, i)
            cand, h_new = _local_min(th_eval[i], v, args)
            if h_new <= _h(th_eval[i], v, *args):
                th_eval[i] = cand
    return route_length(nodes, th_eval)


def refine_route(nodes: Sequence[RouteNode], *, max_sweeps: int = 400,
                 stop: Callable[[], bool] | None = None) -> RefinedRoute:
    """Optimise the inspection-point angles of a fixed route (see the module docstring).

    Parameters
    ----------
    nodes : sequence of RouteNode
        The route: ``nodes[0]`` is the start (a :class:`FixedPoint`), then cage visits and fixed
        points (stations, m).
    max_sweeps : int
        Cap on coordinate-descent sweeps.
    stop : callable, optional
        Read before every sweep and every :data:`_STOP_EVERY` nodes within one; when it
        returns True the refinement ends with the angles reached (each a point on its circle,
        so the route stays valid; ``sweeps`` counts the sweeps begun). None: never stop.

    Returns
    -------
    RefinedRoute
        Angles, length (upper bound) and Frank-Wolfe lower bound, m.
    """
    if not nodes or not isinstance(nodes[0], FixedPoint):
        raise ValueError("nodes[0] must be the FixedPoint start of the route")
    n = len(nodes)
    th = _initial_angles(nodes)
    cage_idx = [i for i in range(n) if isinstance(nodes[i], CageVisit)]
    length = route_length(nodes, [0.0 if math.isnan(t) else t for t in th])
    sweeps = 0
    for sweep in range(max_sweeps):
        if stop is not None and stop():
            break
        sweeps = sweep + 1
        for k, i in enumerate(cage_idx):
            if stop is not None and k % _STOP_EVERY == _STOP_EVERY - 1 and stop():
                break
            v = nodes[i]
            assert isinstance(v, CageVisit)
            args = _neighbours(nodes, th, i)
            cand, _ = _best_angle(v, args, None if sweep == 0 else th[i])
            if _h(cand, v, *args) <= _h(th[i], v, *args):
                th[i] = cand
        new_len = route_length(nodes, [0.0 if math.isnan(t) else t for t in th])
        done = length - new_len < 1e-13 * (1.0 + new_len) and sweep > 0
        length = min(length, new_len)
        if done:
            break
    th_eval = [0.0 if math.isnan(t) else t for t in th]
    length = route_length(nodes, th_eval)
    lb = min(length, _fw_lower_bound(nodes, th_eval, length))
    return RefinedRoute(tuple(th), length, lb, sweeps)


# ------------------------------------------------------------------------------------------
# discrete routes of one ROV in a Problem


@dataclass(frozen=True)
class RouteStop:
    """One stop of a discrete route: a cage visit (``cage`` with ``direction`` 0 =
    top-to-bottom, 1 = bottom-to-top) or, when ``cage`` is None, a docking at ``station``."""

    cage: int | None
    direction: int = 0
    station: int | None = None


@dataclass(frozen=True)
class SolvedRoute:
    """A solved ROV part: stops, final station, angles, length (upper) and certified bound.

    Attributes
    ----------
    stops : tuple of RouteStop
        The discrete route (final station excluded).
    final : int or None
        Final station; None: empty plan (the ROV stays at its station).
    thetas : tuple of float
        Angle (rad) per route node (:func:`route_nodes`); ``nan`` for fixed points.
    length : float
        Route length at these angles (m).
    lower : float
        Certified lower bound (m) of this discrete route's optimum.
    """

    stops: tuple[RouteStop, ...]
    final: int | None
    thetas: tuple[float, ...]
    length: float
    lower: float


#: A route that cannot be flown (length and bound infinite).
INF_ROUTE = SolvedRoute((), None, (), math.inf, math.inf)


def route_nodes(P: Problem, rv: RovSpec, stops: Sequence[RouteStop],
                final: int) -> list[RouteNode]:
    """The geometric nodes of a discrete route: start, stops, final station ``final``."""
    nodes: list[RouteNode] = [FixedPoint(*rv.start)]
    for st in stops:
        if st.cage is None:
            assert st.station is not None
            nodes.append(FixedPoint(*P.station_xy[st.station], 0.0))
        else:
            cx, cy = P.cage_xy[st.cage]
            nodes.append(CageVisit(cx, cy, P.standoff_m, P.cage_z_entry[st.cage][st.direction],
                                   P.cage_z_exit[st.cage][st.direction]))
    nodes.append(FixedPoint(*P.station_xy[final], 0.0))
    return nodes


def node_point(node: RouteNode, th: float) -> tuple[float, float, float, float]:
    """``(x, y, z_in, z_out)`` (m) of a node at angle ``th`` (rad; ignored for fixed points)."""
    if isinstance(node, FixedPoint):
        return node.x, node.y, node.z, node.z
    return (node.cx + node.r * math.cos(th), node.cy + node.r * math.sin(th), node.z_in,
            node.z_out)


def battery_ok(P: Problem, rv: RovSpec, nodes: Sequence[RouteNode],
               thetas: Sequence[float]) -> bool:
    """True when the battery rule holds along the refined route (true leg lengths)."""
    if P.count_mode:
        return True
    rules = P.rules
    mn, eps = rules.min_battery, 1e-9
    bat = rv.start_battery
    pts = [node_point(nd, th) for nd, th in zip(nodes, thetas, strict=True)]
    for t in range(1, len(nodes)):
        (x0, y0, _z0, zo), (x1, y1, zi, _z1) = pts[t - 1], pts[t]
        bat -= P.move_cost_per_m * math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2 + (zi - zo) ** 2)
        if bat < mn - eps:
            return False
        if isinstance(nodes[t], CageVisit):
            bat -= rules.inspection_cost
            if bat < mn - eps:
                return False
        elif t < len(nodes) - 1:
            bat = max(bat, rules.recharge_level)
    return True


def refine_stops(P: Problem, rv: RovSpec, stops: Sequence[RouteStop],
                 final: int) -> SolvedRoute | None:
    """Refine the angles of a discrete route (None: the battery rule fails on its true legs)."""
    nodes = route_nodes(P, rv, stops, final)
    ref = refine_route(nodes)
    if not battery_ok(P, rv, nodes, ref.thetas):
        return None
    return SolvedRoute(tuple(stops), final, ref.thetas, ref.length_m, ref.lower_bound_m)


def empty_route(P: Problem, rv: RovSpec, final: int) -> SolvedRoute | None:
    """The part of an ROV that inspects nothing and ends at station ``final`` (None: not
    allowed, rule 6, or the battery cannot pay the move)."""
    if rv.capable and rv.at_station == final:
        return SolvedRoute((), None, (), 0.0, 0.0)
    if rv.forced_station is not None and final != rv.forced_station:
        return None  # rule 6: an incapable ROV docks at its nearest free station only
    d = rv.leg_start_station[final]
    if rv.start_battery - P.move_cost_per_m * d < P.rules.min_battery - 1e-9:
        return None
    return SolvedRoute((), final, (math.nan, math.nan), d, d)


def with_final(P: Problem, rv: RovSpec, rt: SolvedRoute, final: int) -> SolvedRoute | None:
    """The same route and angles, ending at station ``final`` instead (None: battery fails)."""
    if not rt.stops:
        return empty_route(P, rv, final)
    nodes = route_nodes(P, rv, rt.stops, final)
    thetas = (*rt.thetas[:-1], math.nan)
    if not battery_ok(P, rv, nodes, thetas):
        return None
    length = route_length(nodes, [0.0 if math.isnan(t) else t for t in thetas])
    return SolvedRoute(rt.stops, final, thetas, length, -math.inf)
