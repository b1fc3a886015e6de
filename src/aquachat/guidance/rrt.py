"""RRT* with path shortening (the paper's Algorithm "rrtstar"), in 3-D among vertical cylinders.

:func:`plan_path` is a pure function of its inputs and the random generator: same seed, same path.

Algorithm
---------
0. *Straight line first* (``RRTStarParams.try_straight_line``, default on): if the segment from the
   start to the goal is collision-free it is returned at once (``Path.iterations == 0``). This is
   the path RRT*'s goal bias would find on its first goal-biased sample anyway, and it is optimal.
1. RRT* (Karaman & Frazzoli 2011): sample ``q_rand`` uniformly in the workspace box (with
   probability ``goal_bias`` the goal itself), find the nearest tree node, extend towards the
   sample by at most the step ``eta`` (``step_size``), and if the new edge is collision-free add
   the node with the parent that minimises the cost-to-come among the nodes within the RRT* radius
   ``min(eta, gamma (log n / n)^(1/3))``, then rewire those neighbours through the new node where
   that lowers their cost (costs are propagated to the subtrees). Nodes within ``eta`` of the goal
   with a free edge to it are goal candidates. The search stops ``iterations_after_solution``
   iterations after the first solution, or after ``max_iterations``. With ``informed`` (default)
   the samples after the first solution are drawn in the prolate ellipsoid that holds every
   shorter path (Informed RRT*), sized by the first solution after a few shortcuts.
2. Path shortening (the paper's post-processing, :func:`shorten_path`): repeat
   ``shortcut_iterations`` times -- sample two points along the path by arc length, interpolate
   them, and if the straight edge between them is collision-free replace the part between them.
3. Tightening (an addition beyond the paper, :func:`tighten_path`, ``tighten_passes``): the
   heights are replaced by the linear profile in horizontal arc length where that stays free,
   each interior vertex is pulled towards the chord of its neighbours as far as the edges stay
   free, and edges next to blocked vertices are subdivided, so that a path wrapping a cage
   converges to the taut string (tangent segments and arcs) instead of staying a coarse
   polygon. The first solution, tightened the same way, is kept instead when it is shorter
   (it may lie in a better homotopy class than the final tree path).

Cost: a query whose straight line is blocked takes about 10 ms on the paper's world (one CPU
core, see ``benchmarks/bench_rrt.py``); the RRT* loop is plain Python + numpy.

Collision model: cages inflated by ``RRTStarParams.margin`` (default
:data:`~aquachat.guidance.geometry.DEFAULT_MARGIN` = 0.3 m < the 0.5 m inspection standoff), exact
segment tests (:mod:`aquachat.guidance.geometry`), the workspace box :class:`Bounds` (z <= 0: the
vehicle cannot leave the water). Straight edges between points in the box stay in the box.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aquachat.guidance.geometry import (
    DEFAULT_MARGIN,
    GEOM_TOL,
    Bounds,
    Cylinder,
    inflate_all,
    segment_is_free,
)
from aquachat.world.models import DEFAULT_NET_DIAMETER_M, DEFAULT_STANDOFF_M

__all__ = [
    "MAX_MARGIN",
    "Path",
    "PlanningError",
    "RRTCallback",
    "RRTStarParams",
    "path_length",
    "plan_path",
    "shorten_path",
    "tighten_path",
]

MAX_MARGIN: float = DEFAULT_STANDOFF_M - DEFAULT_NET_DIAMETER_M / 2.0
"""Upper limit (m, exclusive) of the safety margin: the paper's inspection standoff from the net,
3.0 m - 2.5 m = 0.5 m (:data:`aquachat.world.models.DEFAULT_STANDOFF_M` less the radius of a
:data:`~aquachat.world.models.DEFAULT_NET_DIAMETER_M` net). The margins in use are smaller; their
order is checked by ``tests/world/test_constants.py``."""

FloatArray = NDArray[np.float64]
_CylTuple = tuple[float, float, float, float, float]
_Pt = tuple[float, float, float]


class PlanningError(RuntimeError):
    """No collision-free path was found within the iteration budget."""


class RRTCallback(Protocol):
    """Optional progress/drawing hook: called for every node added to the tree.

    Parameters
    ----------
    iteration : int
        The RRT* iteration (1-based).
    node : ndarray, shape (3,)
        The new node (m).
    parent : ndarray, shape (3,)
        Its parent (m).
    best_cost : float
        Length (m) of the best start-goal path so far (``inf`` before the first).
    """

    def __call__(
        self, iteration: int, node: FloatArray, parent: FloatArray, best_cost: float
    ) -> None: ...


@dataclass(frozen=True)
class RRTStarParams:
    """Settings of :func:`plan_path` (lengths in m).

    Attributes
    ----------
    step_size : float
        Extension step ``eta`` (m).
    goal_bias : float
        Probability of sampling the goal, in [0, 1).
    max_iterations : int
        Iteration cap of the RRT* loop.
    iterations_after_solution : int
        Iterations spent improving (rewiring) after the first solution.
    gamma : float
        RRT* neighbourhood constant (m): radius ``min(eta, gamma (log n / n)^(1/3))``.
    margin : float
        Safety margin (m) by which cages are inflated; 0 <= margin < :data:`MAX_MARGIN`.
    shortcut_iterations : int
        Random shortcut attempts (the paper's path shortening).
    tighten_passes : int
        Tightening passes after shortcutting (0 = the paper's algorithm only).
    try_straight_line : bool
        Return the straight segment at once when it is free (see the module docstring).
    informed : bool
        After the first solution, sample only the prolate ellipsoid (ellipse in a planar
        workspace) with foci start and goal that holds every shorter path (Informed RRT*,
        Gammell et al. 2014); its size is the length of the first solution after
        shortening, or the best tree cost when that is smaller.
    tol : float
        Geometric tolerance (m) of the collision tests.
    """

    step_size: float = 10.0
    goal_bias: float = 0.1
    max_iterations: int = 4000
    iterations_after_solution: int = 200
    gamma: float = 40.0
    margin: float = DEFAULT_MARGIN
    shortcut_iterations: int = 100
    tighten_passes: int = 6
    try_straight_line: bool = True
    informed: bool = True
    tol: float = GEOM_TOL

    def __post_init__(self) -> None:
        if not (math.isfinite(self.step_size) and self.step_size > 0.0):
            raise ValueError(f"step_size must be > 0 m, got {self.step_size}")
        if not 0.0 <= self.goal_bias < 1.0:
            raise ValueError(f"goal_bias must be in [0, 1), got {self.goal_bias}")
        for name in ("max_iterations", "iterations_after_solution", "shortcut_iterations",
                     "tighten_passes"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 0:
                raise ValueError(f"{name} must be an integer >= 0, got {v!r}")
        if self.max_iterations < 1:
            raise ValueError(f"max_iterations must be >= 1, got {self.max_iterations}")
        if not (math.isfinite(self.gamma) and self.gamma > 0.0):
            raise ValueError(f"gamma must be > 0 m, got {self.gamma}")
        if not 0.0 <= self.margin < MAX_MARGIN:
            raise ValueError(
                f"margin must be in [0, {MAX_MARGIN}) m (below the inspection standoff), "
                f"got {self.margin}"
            )
        if not (math.isfinite(self.tol) and 0.0 <= self.tol < 0.01):
            raise ValueError(f"tol must be in [0, 0.01) m, got {self.tol}")


def path_length(waypoints: ArrayLike) -> float:
    """Length (m) of a polyline ``(N, 3)``."""
    w = np.asarray(waypoints, dtype=float)
    if w.shape[0] < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(w, axis=0), axis=1).sum())


@dataclass(frozen=True, eq=False)
class Path:
    """Result of :func:`plan_path`.

    Attributes
    ----------
    waypoints : ndarray, shape (N, 3)
        Final (shortened, tightened) polyline from start to goal (m).
    raw_waypoints : ndarray, shape (M, 3)
        The RRT* tree path before shortening (m).
    iterations : int
        RRT* iterations used (0 when the straight line was free).
    tree_size : int
        Number of tree nodes (including the start).
    straight_line : bool
        Whether the straight start-goal segment was returned directly.
    """

    waypoints: FloatArray
    raw_waypoints: FloatArray
    iterations: int
    tree_size: int
    straight_line: bool = False

    def __post_init__(self) -> None:
        wp = np.array(self.waypoints, dtype=float)
        raw = np.array(self.raw_waypoints, dtype=float)
        wp.setflags(write=False)
        raw.setflags(write=False)
        object.__setattr__(self, "waypoints", wp)
        object.__setattr__(self, "raw_waypoints", raw)

    @property
    def length(self) -> float:
        """Length (m) of :attr:`waypoints`."""
        return path_length(self.waypoints)

    @property
    def raw_length(self) -> float:
        """Length (m) of :attr:`raw_waypoints` (before shortening)."""
        return path_length(self.raw_waypoints)

    @property
    def start(self) -> FloatArray:
        """First waypoint (m)."""
        return self.waypoints[0]

    @property
    def goal(self) -> FloatArray:
        """Last waypoint (m)."""
        return self.waypoints[-1]


# ------------------------------------------------------------------------------ helpers
def _cyl_tuples(obstacles: Sequence[Cylinder], margin: float) -> list[_CylTuple]:
    return [(c.cx, c.cy, c.radius, c.z_top, c.z_bottom) for c in inflate_all(obstacles, margin)]


def _point(name: str, p: ArrayLike) -> FloatArray:
    a = np.asarray(p, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{name} must be a point of shape (3,), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    return a


def _check_endpoint(
    name: str, p: FloatArray, cyls: list[_CylTuple], bounds: Bounds, tol: float
) -> None:
    if not bool(bounds.contains(p)[0]):
        raise ValueError(
            f"{name} {p.tolist()} is outside the workspace bounds "
            f"low {bounds.low.tolist()} high {bounds.high.tolist()} (m)"
        )
    for k, (cx, cy, r, zt, zb) in enumerate(cyls):
        d = math.hypot(p[0] - cx, p[1] - cy)
        if d < r - tol and zb + tol < p[2] < zt - tol:
            raise ValueError(
                f"{name} {p.tolist()} lies inside inflated cage {k}: horizontal distance "
                f"{d:.4f} m from its centre < inflated radius {r:.4f} m"
            )


def _dedupe(w: FloatArray, eps: float = 1e-9) -> FloatArray:
    keep = np.ones(len(w), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(w, axis=0), axis=1) > eps
    keep[-1] = True
    out = w[keep]
    if len(out) >= 2 and np.linalg.norm(out[-1] - out[-2]) <= eps:
        out = np.delete(out, -2, axis=0)
    return out


# ---------------------------------------------------------------------------- shortening
def shorten_path(
    waypoints: ArrayLike,
    obstacles: Sequence[Cylinder],
    rng: np.random.Generator,
    iterations: int = 100,
    margin: float = DEFAULT_MARGIN,
    tol: float = GEOM_TOL,
) -> FloatArray:
    """Random shortcutting (the paper's path shortening).

    Repeat ``iterations`` times: sample two arc-length positions uniformly along the path,
    interpolate the two points, and if the straight edge between them is free of the cages
    inflated by ``margin`` (m), replace the part of the path between them by that edge.

    Parameters
    ----------
    waypoints : array_like, shape (N, 3)
        A collision-free polyline (m).
    obstacles : sequence of Cylinder
        Cages (not inflated).
    rng : numpy.random.Generator
        Source of the random positions.
    iterations : int
        Number of attempts.
    margin, tol : float
        Inflation margin and geometric tolerance (m).

    Returns
    -------
    ndarray, shape (K, 3)
        The shortened polyline, same end points, never longer.
    """
    w = np.array(waypoints, dtype=float)
    if w.ndim != 2 or w.shape[1] != 3:
        raise ValueError(f"waypoints must have shape (N, 3), got {w.shape}")
    if iterations < 0:
        raise ValueError(f"iterations must be >= 0, got {iterations}")
    return _shorten_t(w, _cyl_tuples(obstacles, margin), rng, iterations, tol)



def _shorten_t(
    w: FloatArray, cyls: list[_CylTuple], rng: np.random.Generator, iterations: int, tol: float
) -> FloatArray:
    """:func:`shorten_path` on inflated cylinder tuples."""
    pts = [tuple(map(float, p)) for p in _dedupe(w)]
    if iterations == 0 or len(pts) < 3:
        return np.array(pts, dtype=float)
    us = rng.random((iterations, 2))
    cum = _cumulative(pts)
    for u1, u2 in us.tolist():
        if len(pts) < 3:
            break
        total = cum[-1]
        s1, s2 = (u1 * total, u2 * total) if u1 < u2 else (u2 * total, u1 * total)
        i = min(bisect.bisect_right(cum, s1) - 1, len(pts) - 2)
        j = min(bisect.bisect_right(cum, s2) - 1, len(pts) - 2)
        if i == j:
            continue
        p1 = _lerp(pts[i], pts[i + 1], (s1 - cum[i]) / (cum[i + 1] - cum[i]))
        p2 = _lerp(pts[j], pts[j + 1], (s2 - cum[j]) / (cum[j + 1] - cum[j]))
        if segment_is_free(p1, p2, cyls, tol):
            new = pts[: i + 1] + [p1, p2] + pts[j + 1 :]
            pts = [new[0]]
            for q in new[1:]:
                if math.dist(q, pts[-1]) > 1e-9:
                    pts.append(q)
            if len(pts) == 1:
                pts.append(new[-1])
            pts[-1] = new[-1]  # keep the exact goal
            cum = _cumulative(pts)
    return np.array(pts, dtype=float)


def _cumulative(pts: list[tuple[float, ...]]) -> list[float]:
    cum = [0.0]
    for k in range(1, len(pts)):
        cum.append(cum[-1] + math.dist(pts[k - 1], pts[k]))
    return cum


def _lerp(a: tuple[float, ...], b: tuple[float, ...], t: float) -> tuple[float, float, float]:
    return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2]))


def tighten_path(
    waypoints: ArrayLike,
    obstacles: Sequence[Cylinder],
    passes: int = 6,
    margin: float = DEFAULT_MARGIN,
    tol: float = GEOM_TOL,
) -> FloatArray:
    """Deterministic tightening of a collision-free polyline (an addition beyond the paper).

    Each pass first tries to replace the heights by the linear profile in horizontal arc
    length (the shortest for the current horizontal path; kept only if collision-free), then
    pulls every interior vertex towards the closest point of its neighbours' chord by
    the largest step in {1, 1/2, ..., 1/64} that keeps both its edges free; a vertex that could
    not move the whole way rests against a cage, and the edges next to it are then split at
    their midpoints (edges shorter than 0.05 m are not split), so that the polyline can follow
    the cage's curvature. Finally every vertex whose neighbours see each other is dropped. The
    length never increases and the result stays collision-free.

    Parameters
    ----------
    waypoints : array_like, shape (N, 3)
        A collision-free polyline (m).
    obstacles : sequence of Cylinder
        Cages (not inflated).
    passes : int
        Number of pull passes.
    margin, tol : float
        Inflation margin and geometric tolerance (m).

    Returns
    -------
    ndarray, shape (K, 3)
    """
    return _tighten_t(
        np.array(waypoints, dtype=float), _cyl_tuples(obstacles, margin), passes, tol
    )


_ALPHAS = (1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625)
_MIN_SPLIT = 0.05
_MAX_POINTS = 400


def _flatten_z(pts: list[_Pt], cyls: list[_CylTuple], tol: float) -> list[_Pt]:
    """Replace the heights by the linear profile in horizontal arc length, if that stays free.

    For a fixed horizontal polyline this profile is the shortest (the length is a convex
    function of the height steps with a fixed sum, minimal when they are proportional to the
    horizontal steps); it is kept only when every edge stays collision-free.
    """
    if len(pts) < 3:
        return pts
    h = [0.0]
    for k in range(1, len(pts)):
        h.append(h[-1] + math.hypot(pts[k][0] - pts[k - 1][0], pts[k][1] - pts[k - 1][1]))
    if h[-1] <= 1e-12:
        return pts
    z0, z1 = pts[0][2], pts[-1][2]
    new = [(p[0], p[1], z0 + (z1 - z0) * hk / h[-1]) for p, hk in zip(pts, h, strict=True)]
    new[-1] = pts[-1]
    if all(abs(p[2] - q[2]) <= 1e-12 for p, q in zip(pts, new, strict=True)):
        return pts
    for k in range(len(new) - 1):
        if not segment_is_free(new[k], new[k + 1], cyls, tol):
            return pts
    return new


def _tighten_t(w: FloatArray, cyls: list[_CylTuple], passes: int, tol: float) -> FloatArray:
    """:func:`tighten_path` on inflated cylinder tuples."""
    pts: list[_Pt] = [(float(p[0]), float(p[1]), float(p[2])) for p in _dedupe(w)]
    for n in range(passes):
        pts = _flatten_z(pts, cyls, tol)
        resting = [False] * len(pts)
        for k in range(1, len(pts) - 1):
            a, v, b = pts[k - 1], pts[k], pts[k + 1]
            abx, aby, abz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
            denom = abx * abx + aby * aby + abz * abz
            if denom <= 1e-18:
                continue
            t = ((v[0] - a[0]) * abx + (v[1] - a[1]) * aby + (v[2] - a[2]) * abz) / denom
            t = min(1.0, max(0.0, t))
            sx = a[0] + t * abx - v[0]
            sy = a[1] + t * aby - v[1]
            sz = a[2] + t * abz - v[2]
            if sx * sx + sy * sy + sz * sz <= 1e-18:
                continue
            alpha = 0.0
            for al in _ALPHAS:
                c = (v[0] + al * sx, v[1] + al * sy, v[2] + al * sz)
                if segment_is_free(a, c, cyls, tol) and segment_is_free(c, b, cyls, tol):
                    pts[k] = c
                    alpha = al
                    break
            resting[k] = alpha < 1.0
        if n == passes - 1 or len(pts) >= _MAX_POINTS:
            continue
        sub = [pts[0]]
        for k in range(1, len(pts)):
            p, q = pts[k - 1], pts[k]
            if (resting[k - 1] or resting[k]) and math.dist(p, q) > _MIN_SPLIT:
                sub.append(((p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0, (p[2] + q[2]) / 2.0))
            sub.append(q)
        pts = sub
    # drop vertices whose neighbours see each other
    out = [pts[0]]
    k = 1
    while k < len(pts) - 1:
        if not segment_is_free(out[-1], pts[k + 1], cyls, tol):
            out.append(pts[k])
        k += 1
    out.append(pts[-1])
    return _dedupe(np.array(out, dtype=float))


# ---------------------------------------------------------------------------------- RRT*
def plan_path(
    start: ArrayLike,
    goal: ArrayLike,
    obstacles: Sequence[Cylinder],
    bounds: Bounds,
    rng: np.random.Generator,
    params: RRTStarParams = RRTStarParams(),  # noqa: B008 - frozen, immutable default
    callback: RRTCallback | None = None,
) -> Path:
    """Plan a collision-free 3-D path with RRT*, then shorten and tighten it.

    Parameters
    ----------
    start, goal : array_like, shape (3,)
        End points (m, scenario frame); inside ``bounds``, outside every inflated cage.
    obstacles : sequence of Cylinder
        Cages (not inflated); they are inflated by ``params.margin``.
    bounds : Bounds
        Workspace box (m).
    rng : numpy.random.Generator
        The only source of randomness.
    params : RRTStarParams
        Settings.
    callback : RRTCallback, optional
        Called for each node added to the tree (drawing, progress).

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        If an end point is outside the bounds or inside an inflated cage.
    PlanningError
        If no path is found within ``params.max_iterations``.
    """
    s = _point("start", start)
    g = _point("goal", goal)
    cyls = _cyl_tuples(obstacles, params.margin)
    tol = params.tol
    _check_endpoint("start", s, cyls, bounds, tol)
    _check_endpoint("goal", g, cyls, bounds, tol)

    if params.try_straight_line and segment_is_free(s, g, cyls, tol):
        line = np.vstack([s, g])
        return Path(line, line, iterations=0, tree_size=1, straight_line=True)

    raw, first, iterations, tree_size = _rrt_star(s, g, cyls, bounds, rng, params, callback)
    w = _shorten_t(raw, cyls, rng, params.shortcut_iterations, tol)
    if params.tighten_passes:
        w = _tighten_t(w, cyls, params.tighten_passes, tol)
        if first is not None and path_length(first) < 1.1 * path_length(w):
            # the first solution may lie in a better homotopy class than the final tree path
            w_first = _tighten_t(first, cyls, params.tighten_passes, tol)
            if path_length(w_first) < path_length(w):
                w = w_first
    return Path(w, raw, iterations=iterations, tree_size=tree_size)


def _rrt_star(
    s: FloatArray,
    g: FloatArray,
    cyls: list[_CylTuple],
    bounds: Bounds,
    rng: np.random.Generator,
    p: RRTStarParams,
    callback: RRTCallback | None,
) -> tuple[FloatArray, FloatArray | None, int, int]:
    """The RRT* loop.

    Returns
    -------
    (best tree path start -> goal, the first solution after shortening (with ``informed``,
    else None), iterations, tree size)
    """
    tol = p.tol
    eta = p.step_size
    cap = p.max_iterations + 1
    nodes = np.empty((cap, 3))
    nodes[0] = s
    cost = np.zeros(cap)
    node_list: list[tuple[float, float, float]] = [tuple(map(float, s))]
    parent = [-1]
    children: list[list[int]] = [[]]
    goal_cands: list[int] = []
    goal_dist = np.empty(cap)
    g_t = (float(g[0]), float(g[1]), float(g[2]))
    low, ext = bounds.low, bounds.extent
    best = math.inf
    first_solution_at: int | None = None
    dims = 2 if bounds.is_planar else 3
    c_min = float(np.linalg.norm(g - s))
    centre = (s + g) / 2.0
    rot = _frame(g - s)
    c_informed = math.inf
    first_short: FloatArray | None = None
    block = 256
    bi = block
    uniform = ball = choice = np.empty(0)
    it = 0
    while it < p.max_iterations:
        if first_solution_at is not None and it - first_solution_at >= p.iterations_after_solution:
            break
        it += 1
        if bi == block:
            uniform = low + rng.random((block, 3)) * ext
            choice = rng.random(block)
            ball = _unit_ball(rng, block, dims)
            bi = 0
        c_inf = min(c_informed, best)
        if choice[bi] < p.goal_bias:
            q = g
        elif p.informed and c_inf < math.inf and c_inf > c_min:
            r1 = c_inf / 2.0
            r2 = math.sqrt(c_inf * c_inf - c_min * c_min) / 2.0
            q = centre + rot @ (ball[bi] * (r1, r2, r2))
            q = np.minimum(np.maximum(q, low), low + ext)
        else:
            q = uniform[bi]
        bi += 1
        n = len(parent)
        diff = nodes[:n] - q
        d2 = np.einsum("ij,ij->i", diff, diff)
        i_near = int(np.argmin(d2))
        dn = math.sqrt(float(d2[i_near]))
        if dn <= 1e-12:
            continue
        qn = node_list[i_near]
        if dn <= eta:
            q_new_t = (float(q[0]), float(q[1]), float(q[2]))
        else:
            f = eta / dn
            q_new_t = (
                qn[0] + f * (float(q[0]) - qn[0]),
                qn[1] + f * (float(q[1]) - qn[1]),
                qn[2] + f * (float(q[2]) - qn[2]),
            )
        if not segment_is_free(qn, q_new_t, cyls, tol):
            continue
        # neighbourhood (reuse the distances when the sample itself was added)
        radius = min(eta, p.gamma * (math.log(n + 1) / (n + 1)) ** (1.0 / 3.0))
        if dn <= eta:
            dd = np.sqrt(d2)
        else:
            diff = nodes[:n] - q_new_t
            dd = np.sqrt(np.einsum("ij,ij->i", diff, diff))
        near = np.flatnonzero(dd <= radius)
        # choose the parent: cheapest free neighbour (lazy: check in cost order)
        best_parent = i_near
        best_c = float(cost[i_near] + dd[i_near])
        free_cache: dict[int, bool] = {i_near: True}
        if near.size > 1:
            cand_cost = cost[near] + dd[near]
            for k in np.argsort(cand_cost, kind="stable").tolist():
                j = int(near[k])
                cj = float(cand_cost[k])
                if cj >= best_c:
                    break
                ok = segment_is_free(node_list[j], q_new_t, cyls, tol)
                free_cache[j] = ok
                if ok:
                    best_parent, best_c = j, cj
                    break
        new = n
        nodes[new] = q_new_t
        node_list.append(q_new_t)
        parent.append(best_parent)
        cost[new] = best_c
        children.append([])
        children[best_parent].append(new)
        # rewire neighbours through the new node
        changed = False
        if near.size > 1:
            c_via_all = best_c + dd[near]
            better = near[c_via_all + 1e-12 < cost[near]]
            for j in better.tolist():
                if j == best_parent:
                    continue
                ok = free_cache.get(j)
                if ok is None:
                    ok = segment_is_free(node_list[j], q_new_t, cyls, tol)
                if not ok:
                    continue
                children[parent[j]].remove(j)
                parent[j] = new
                children[new].append(j)
                delta = best_c + float(dd[j]) - float(cost[j])
                changed = True
                stack = [j]
                while stack:
                    u = stack.pop()
                    cost[u] += delta
                    stack.extend(children[u])
        # goal connection
        dg = math.dist(q_new_t, g_t)
        if dg <= eta and segment_is_free(q_new_t, g_t, cyls, tol):
            goal_dist[len(goal_cands)] = dg
            goal_cands.append(new)
            changed = True
            if first_solution_at is None:
                first_solution_at = it
                if p.informed:
                    first_short = _shorten_t(
                        _tree_path(new, parent, nodes, g),
                        cyls,
                        rng,
                        max(1, p.shortcut_iterations // 3),
                        tol,
                    )
                    c_informed = path_length(first_short)
        if goal_cands and changed:
            best = float(np.min(cost[goal_cands] + goal_dist[: len(goal_cands)]))
        if callback is not None:
            callback(it, nodes[new].copy(), nodes[best_parent].copy(), best)
    if not goal_cands:
        raise PlanningError(
            f"RRT* found no path from {s.tolist()} to {g.tolist()} within "
            f"max_iterations={p.max_iterations} ({len(parent)} tree nodes)"
        )
    i_best = min(goal_cands, key=lambda i: float(cost[i]) + math.dist(node_list[i], g_t))
    return _tree_path(i_best, parent, nodes, g), first_short, it, len(parent)


def _unit_ball(rng: np.random.Generator, n: int, dims: int) -> FloatArray:
    """``n`` uniform samples of the unit ball in the first ``dims`` coordinates, shape (n, 3)."""
    v = rng.standard_normal((n, 3))
    v[:, dims:] = 0.0
    norm = np.linalg.norm(v, axis=1, keepdims=True)
    norm[norm <= 1e-12] = 1.0
    return v / norm * rng.random((n, 1)) ** (1.0 / dims)


def _tree_path(i: int, parent: list[int], nodes: FloatArray, g: FloatArray) -> FloatArray:
    chain = [i]
    while parent[chain[-1]] != -1:
        chain.append(parent[chain[-1]])
    chain.reverse()
    return np.vstack([nodes[chain], g])


def _frame(axis: FloatArray) -> FloatArray:
    """Rotation matrix whose first column is ``axis`` normalised (horizontal second column)."""
    a1 = axis / np.linalg.norm(axis)
    helper = np.array([0.0, 0.0, 1.0]) if abs(a1[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    a3 = np.cross(a1, helper)
    a3 /= np.linalg.norm(a3)
    a2 = np.cross(a3, a1)
    # order so that in the planar case (a1 horizontal) column 2 is horizontal, column 3 vertical
    return np.column_stack([a1, a3, a2]) if abs(a1[2]) < 0.9 else np.column_stack([a1, a2, a3])
