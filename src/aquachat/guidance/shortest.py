"""Exact shortest path at constant depth among vertical cylinders (tangent visibility graph).

At a fixed height ``z`` the (inflated) cylinders that span ``z`` are disks in the plane. The
shortest obstacle-avoiding path between two points among disjoint or overlapping disks consists of
straight tangent segments and arcs of the disk boundaries. The tangent visibility graph has as
nodes the start, the goal and every tangent point (point-to-disk tangents and the external /
internal bitangents of every pair of disks); its edges are the collision-free tangent segments and
the arcs between consecutive tangent points of each disk that no other disk covers. Dijkstra on
this graph gives the exact shortest path (length exact up to floating point).

The workspace box is not taken into account (it is assumed not to bind), and the path stays at
constant depth: in 3-D a vehicle may also pass beneath a cage, so this length is an upper bound
on the 3-D optimum and the exact optimum of the planar problem.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aquachat.guidance.geometry import DEFAULT_MARGIN, GEOM_TOL, Cylinder, segments_collide

__all__ = ["ShortestPath", "shortest_path", "shortest_path_2d"]

FloatArray = NDArray[np.float64]
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class ShortestPath:
    """Result of :func:`shortest_path`.

    Attributes
    ----------
    length : float
        Exact path length (m).
    waypoints : ndarray, shape (N, 3)
        The path as a polyline: tangent points, with arcs sampled at ``arc_step`` (m) -- the
        polyline's chords make it (slightly) shorter than ``length`` and may cut the disks.
    depth : float
        The constant height z (m) of the path.
    disks : ndarray, shape (K, 3)
        The disks ``cx, cy, r`` (m) active at that depth (inflated).
    """

    length: float
    waypoints: FloatArray
    depth: float
    disks: FloatArray


def _tangents_from_point(p: FloatArray, c: FloatArray, r: float) -> list[FloatArray]:
    """Tangent points from ``p`` to the circle (c, r); ``p`` itself if it lies on the circle."""
    v = p - c
    d = math.hypot(v[0], v[1])
    if d < r * (1.0 - 1e-12):
        return []
    alpha = math.acos(min(1.0, r / d))
    base = math.atan2(v[1], v[0])
    return [c + r * np.array([math.cos(base + s * alpha), math.sin(base + s * alpha)])
            for s in (-1.0, 1.0)]


def _bitangents(
    c1: FloatArray, r1: float, c2: FloatArray, r2: float
) -> list[tuple[FloatArray, FloatArray]]:
    """Pairs of tangent points (on circle 1, on circle 2) of the common tangents."""
    w = c2 - c1
    d = math.hypot(w[0], w[1])
    out: list[tuple[FloatArray, FloatArray]] = []
    if d <= 1e-12:
        return out
    v = w / d
    perp = np.array([-v[1], v[0]])
    for internal in (False, True):
        cval = (-(r1 + r2) if internal else (r2 - r1)) / d
        if abs(cval) > 1.0:
            continue
        s = math.sqrt(max(0.0, 1.0 - cval * cval))
        for sign in (-1.0, 1.0):
            n = cval * v + sign * s * perp
            t1 = c1 - r1 * n
            t2 = c2 + r2 * n if internal else c2 - r2 * n
            out.append((t1, t2))
    return out


def _arc_blocked(
    i: int, theta0: float, dtheta: float, disks: FloatArray, tol: float
) -> bool:
    """Whether the ccw arc of disk ``i`` from ``theta0`` over ``dtheta`` enters another disk."""
    ci, ri = disks[i, :2], disks[i, 2]
    for j in range(disks.shape[0]):
        if j == i:
            continue
        cj, rj = disks[j, :2], disks[j, 2] - tol
        d = math.hypot(*(cj - ci))
        if d >= ri + rj:
            continue
        if d + ri <= rj:  # circle i inside disk j
            return True
        if d + rj <= ri:  # disk j strictly inside circle i: never touches the boundary
            continue
        phi = math.atan2(cj[1] - ci[1], cj[0] - ci[0])
        beta = math.acos(max(-1.0, min(1.0, (ri * ri + d * d - rj * rj) / (2.0 * ri * d))))
        s = (phi - beta - theta0) % _TWO_PI
        if s < dtheta or s + 2.0 * beta > _TWO_PI:
            return True
    return False


def shortest_path_2d(
    start: ArrayLike,
    goal: ArrayLike,
    disks: ArrayLike,
    arc_step: float = 0.25,
    tol: float = GEOM_TOL,
) -> tuple[float, FloatArray]:
    """Exact shortest path in the plane among disks.

    Parameters
    ----------
    start, goal : array_like, shape (2,)
        End points (m); must lie outside every disk (deeper than ``tol`` counts as inside).
    disks : array_like, shape (K, 3)
        ``cx, cy, r`` (m).
    arc_step : float
        Spacing (m) of the points that sample arcs in the returned polyline.
    tol : float
        Geometric tolerance (m), see :mod:`aquachat.guidance.geometry`.

    Returns
    -------
    length : float
        Exact length (m); ``inf`` if the goal cannot be reached.
    points : ndarray, shape (N, 2)
        The path polyline.

    Raises
    ------
    ValueError
        If ``start`` or ``goal`` is inside a disk.
    """
    s = np.asarray(start, dtype=float).reshape(2)
    g = np.asarray(goal, dtype=float).reshape(2)
    dk = np.asarray(disks, dtype=float).reshape(-1, 3)
    for name, p in (("start", s), ("goal", g)):
        for k in range(dk.shape[0]):
            dist = math.hypot(*(p - dk[k, :2]))
            if dist < dk[k, 2] - tol:
                raise ValueError(
                    f"{name} {tuple(p)} lies inside disk {k} (distance {dist:.6g} m from its "
                    f"centre < radius {dk[k, 2]:.6g} m)"
                )
    cyl = np.column_stack([dk, np.full(len(dk), 1e9), np.full(len(dk), -1e9)])

    nodes: list[FloatArray] = [s, g]
    on_disk: list[list[int]] = [[] for _ in range(dk.shape[0])]  # node ids on each circle
    seg_a: list[FloatArray] = []
    seg_b: list[FloatArray] = []
    seg_ij: list[tuple[int, int]] = []

    def add_node(p: FloatArray, disk: int) -> int:
        nodes.append(p)
        on_disk[disk].append(len(nodes) - 1)
        return len(nodes) - 1

    seg_a.append(s)
    seg_b.append(g)
    seg_ij.append((0, 1))
    for k in range(dk.shape[0]):
        for end in (0, 1):
            for t in _tangents_from_point(nodes[end], dk[k, :2], dk[k, 2]):
                n = add_node(t, k)
                seg_a.append(nodes[end])
                seg_b.append(t)
                seg_ij.append((end, n))
    for i in range(dk.shape[0]):
        for j in range(i + 1, dk.shape[0]):
            for t1, t2 in _bitangents(dk[i, :2], dk[i, 2], dk[j, :2], dk[j, 2]):
                n1 = add_node(t1, i)
                n2 = add_node(t2, j)
                seg_a.append(t1)
                seg_b.append(t2)
                seg_ij.append((n1, n2))

    Arc = tuple[int, float, float] | None  # (disk, start angle, signed sweep) of an arc edge
    adj: list[list[tuple[int, float, Arc]]] = [[] for _ in range(len(nodes))]
    a3 = np.column_stack([np.array(seg_a), np.zeros(len(seg_a))])
    b3 = np.column_stack([np.array(seg_b), np.zeros(len(seg_b))])
    hit = segments_collide(a3, b3, cyl, tol) if dk.shape[0] else np.zeros(len(seg_a), bool)
    for (u, v), blocked, pa, pb in zip(seg_ij, hit, seg_a, seg_b, strict=True):
        if not blocked:
            w = float(math.hypot(*(pb - pa)))
            adj[u].append((v, w, None))
            adj[v].append((u, w, None))
    for k, ids in enumerate(on_disk):
        if len(ids) < 2:
            continue
        c, r = dk[k, :2], dk[k, 2]
        ang = [math.atan2(nodes[n][1] - c[1], nodes[n][0] - c[0]) % _TWO_PI for n in ids]
        order = sorted(range(len(ids)), key=lambda q: ang[q])
        for q in range(len(order)):
            u, v = ids[order[q]], ids[order[(q + 1) % len(order)]]
            th0 = ang[order[q]]
            dth = (ang[order[(q + 1) % len(order)]] - th0) % _TWO_PI
            if _arc_blocked(k, th0, dth, dk, tol):
                continue
            w = r * dth
            adj[u].append((v, w, (k, th0, dth)))
            adj[v].append((u, w, (k, th0 + dth, -dth)))

    dist = [math.inf] * len(nodes)
    prev: list[tuple[int, Arc]] = [(-1, None)] * len(nodes)
    dist[0] = 0.0
    heap = [(0.0, 0)]
    while heap:
        du, u = heapq.heappop(heap)
        if du > dist[u]:
            continue
        if u == 1:
            break
        for v, w, arc in adj[u]:
            if du + w < dist[v]:
                dist[v] = du + w
                prev[v] = (u, arc)
                heapq.heappush(heap, (du + w, v))
    if not math.isfinite(dist[1]):
        return math.inf, np.zeros((0, 2))
    steps: list[tuple[int, Arc]] = []
    v = 1
    while v != 0:
        u, arc = prev[v]
        steps.append((v, arc))
        v = u
    steps.reverse()
    pts: list[FloatArray] = [nodes[0]]
    for v, arc in steps:
        if arc is not None:
            k, th0, dth = arc
            c, r = dk[k, :2], dk[k, 2]
            n_seg = max(1, math.ceil(abs(dth) * r / arc_step))
            for q in range(1, n_seg):
                th = th0 + dth * q / n_seg
                pts.append(c + r * np.array([math.cos(th), math.sin(th)]))
        pts.append(nodes[v])
    return float(dist[1]), np.array(pts)


def shortest_path(
    start: ArrayLike,
    goal: ArrayLike,
    obstacles: Sequence[Cylinder],
    margin: float = DEFAULT_MARGIN,
    arc_step: float = 0.25,
    tol: float = GEOM_TOL,
) -> ShortestPath:
    """Exact shortest path between two points at the same depth among inflated cages.

    Parameters
    ----------
    start, goal : array_like, shape (3,)
        End points (m, scenario frame); their z must agree (within 1e-9 m).
    obstacles : sequence of Cylinder
        Cages (not inflated).
    margin : float
        Safety margin (m) by which the cages are inflated (as in the planner).
    arc_step : float
        Arc sampling (m) for the returned polyline.
    tol : float
        Geometric tolerance (m).

    Returns
    -------
    ShortestPath

    Raises
    ------
    ValueError
        If the depths differ, or an end point lies inside an inflated cage.
    """
    s = np.asarray(start, dtype=float).reshape(3)
    g = np.asarray(goal, dtype=float).reshape(3)
    if abs(s[2] - g[2]) > 1e-9:
        raise ValueError(
            f"shortest_path needs start and goal at the same depth, got z = {s[2]} and {g[2]} m"
        )
    z = float(s[2])
    infl = [c.inflated(margin) for c in obstacles]
    disks = np.array(
        [[c.cx, c.cy, c.radius] for c in infl if c.z_bottom + tol < z < c.z_top - tol],
        dtype=float,
    ).reshape(-1, 3)
    length, pts = shortest_path_2d(s[:2], g[:2], disks, arc_step=arc_step, tol=tol)
    wp = np.column_stack([pts, np.full(len(pts), z)]) if len(pts) else np.zeros((0, 3))
    return ShortestPath(length=length, waypoints=wp, depth=z, disks=disks)
