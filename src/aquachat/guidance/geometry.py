"""Obstacle geometry for path planning: vertical cylinders (cages) and a workspace box.

Frame: the scenario frame -- x, y horizontal (m), z up (m), 0 at the sea surface, negative below.

A cage is a *solid* vertical cylinder ``Cylinder(cx, cy, radius, z_top, z_bottom)``. The planner
keeps out of each cage inflated by a safety margin (:data:`DEFAULT_MARGIN` = 0.3 m): radius +
margin, z_top + margin, z_bottom - margin. The margin must stay below the 0.5 m inspection
standoff, so that an inspection point (3.0 m from the centre of a 2.5 m cage) is valid.

Collision semantics
-------------------
A point *collides* with a cylinder when its signed distance to the cylinder is below ``-tol``,
i.e. when it lies in the open cylinder eroded by ``tol`` (:data:`GEOM_TOL` = 1e-6 m by default).
Touching the surface (a tangent segment, a point on the boundary) is therefore *not* a
collision, which is what the exact shortest path (tangent segments and arcs on the inflated
circles) needs. Segment checks are exact (a quadratic for the radial extent, a linear interval
for the height, intersected on [0, 1]) and vectorised over segments x cylinders.

Clearance
---------
:func:`point_clearance` is the exact signed distance (m) from points to the solid cylinders
(negative inside). :func:`segment_clearance` is the minimum over a segment of that signed
distance; the signed distance of a convex set is a convex function, so its restriction to a
segment is convex in the segment parameter and a golden-section search finds the minimum
(to ~1e-9 of the segment length).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:  # pragma: no cover
    from aquachat.world.models import Scenario

__all__ = [
    "DEFAULT_MARGIN",
    "GEOM_TOL",
    "Bounds",
    "Cylinder",
    "cylinder_arrays",
    "inflate_all",
    "obstacles_from_scenario",
    "point_clearance",
    "points_collide",
    "segment_clearance",
    "segments_collide",
    "segments_collide_any",
    "point_is_free",
    "segment_is_free",
]

DEFAULT_MARGIN: float = 0.3
"""Default safety margin (m) by which cages are inflated; at most the clearance every valid scenario
leaves its inspection points (:data:`aquachat.world.models.MIN_STANDOFF_CLEARANCE_M`, 0.35 m), so
default paths reach them. The mission executor inflates by its own, larger
:data:`aquachat.mission.config.PATH_MARGIN_M`; ``tests/world/test_constants.py`` checks the
order."""

GEOM_TOL: float = 1e-6
"""Geometric tolerance (m): penetration deeper than this counts as a collision."""

FloatArray = NDArray[np.float64]


def _finite(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


@dataclass(frozen=True)
class Cylinder:
    """A solid vertical cylinder (a net pen seen as an obstacle).

    Parameters
    ----------
    cx, cy : float
        Centre in the horizontal plane (m).
    radius : float
        Radius (m), > 0.
    z_top : float
        Upper end (m, scenario frame, z up); 0 for a net that reaches the surface.
    z_bottom : float
        Lower end (m), < z_top.
    """

    cx: float
    cy: float
    radius: float
    z_top: float = 0.0
    z_bottom: float = -5.0

    def __post_init__(self) -> None:
        for name in ("cx", "cy", "radius", "z_top", "z_bottom"):
            object.__setattr__(self, name, _finite(name, getattr(self, name)))
        if self.radius <= 0.0:
            raise ValueError(f"radius must be > 0 m, got {self.radius}")
        if not self.z_bottom < self.z_top:
            raise ValueError(
                f"z_bottom ({self.z_bottom} m) must be below z_top ({self.z_top} m)"
            )

    @property
    def center(self) -> FloatArray:
        """Horizontal centre ``[cx, cy]`` (m)."""
        return np.array([self.cx, self.cy])

    @property
    def height(self) -> float:
        """Height ``z_top - z_bottom`` (m)."""
        return self.z_top - self.z_bottom

    def inflated(self, margin: float) -> Cylinder:
        """The cylinder grown by ``margin`` (m) radially and at both ends.

        Raises
        ------
        ValueError
            If ``margin`` is negative or not finite.
        """
        m = _finite("margin", margin)
        if m < 0.0:
            raise ValueError(f"margin must be >= 0 m, got {margin}")
        return Cylinder(self.cx, self.cy, self.radius + m, self.z_top + m, self.z_bottom - m)

    def spans_depth(self, z: float) -> bool:
        """Whether the horizontal plane at height ``z`` (m) cuts the open cylinder."""
        return self.z_bottom < z < self.z_top


def inflate_all(obstacles: Iterable[Cylinder], margin: float) -> tuple[Cylinder, ...]:
    """Inflate every cylinder by ``margin`` (m)."""
    return tuple(c.inflated(margin) for c in obstacles)


def cylinder_arrays(obstacles: Sequence[Cylinder]) -> FloatArray:
    """Stack cylinders into a ``(K, 5)`` array of ``cx, cy, radius, z_top, z_bottom``."""
    if len(obstacles) == 0:
        return np.zeros((0, 5))
    return np.array([[c.cx, c.cy, c.radius, c.z_top, c.z_bottom] for c in obstacles], dtype=float)


def _as_cyl_array(obstacles: Sequence[Cylinder] | FloatArray) -> FloatArray:
    if isinstance(obstacles, np.ndarray):
        arr = np.asarray(obstacles, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != 5:
            raise ValueError(f"obstacle array must have shape (K, 5), got {arr.shape}")
        return arr
    return cylinder_arrays(list(obstacles))


def _as_points(points: ArrayLike, name: str = "points") -> FloatArray:
    p = np.asarray(points, dtype=float)
    if p.ndim == 1:
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3) or (3,), got {np.shape(points)}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be finite")
    return p


@dataclass(frozen=True)
class Bounds:
    """Axis-aligned workspace box (m, scenario frame). ``z_max`` is usually 0 (the surface).

    ``z_min == z_max`` is allowed: a planar workspace at constant depth.
    """

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    z_min: float
    z_max: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x_min", "x_max", "y_min", "y_max", "z_min", "z_max"):
            object.__setattr__(self, name, _finite(name, getattr(self, name)))
        for axis in ("x", "y", "z"):
            lo, hi = getattr(self, f"{axis}_min"), getattr(self, f"{axis}_max")
            if lo > hi:
                raise ValueError(f"{axis}_min ({lo} m) must be <= {axis}_max ({hi} m)")
        if self.x_min == self.x_max or self.y_min == self.y_max:
            raise ValueError("the horizontal extent of the bounds must be positive")

    @property
    def low(self) -> FloatArray:
        """Lower corner ``[x_min, y_min, z_min]`` (m)."""
        return np.array([self.x_min, self.y_min, self.z_min])

    @property
    def high(self) -> FloatArray:
        """Upper corner ``[x_max, y_max, z_max]`` (m)."""
        return np.array([self.x_max, self.y_max, self.z_max])

    @property
    def extent(self) -> FloatArray:
        """Side lengths (m)."""
        return self.high - self.low

    @property
    def is_planar(self) -> bool:
        """True when ``z_min == z_max`` (constant-depth workspace)."""
        return self.z_min == self.z_max

    def contains(self, points: ArrayLike, tol: float = GEOM_TOL) -> NDArray[np.bool_]:
        """Whether each point ``(N, 3)`` lies in the box (within ``tol`` m)."""
        p = _as_points(points)
        return np.all((p >= self.low - tol) & (p <= self.high + tol), axis=1)

    def sample(self, rng: np.random.Generator, n: int) -> FloatArray:
        """``n`` uniform samples ``(n, 3)`` in the box."""
        return self.low + rng.random((n, 3)) * self.extent

    def with_depth(self, z: float) -> Bounds:
        """The planar slice of this box at height ``z`` (m)."""
        return Bounds(self.x_min, self.x_max, self.y_min, self.y_max, z, z)

    @classmethod
    def around(
        cls,
        obstacles: Sequence[Cylinder],
        points: ArrayLike | None = None,
        margin: float = 10.0,
        z_min: float = -30.0,
        z_max: float = 0.0,
    ) -> Bounds:
        """Box around all cylinders (their full radius) and ``points``, grown by ``margin`` (m)."""
        xs: list[float] = []
        ys: list[float] = []
        for c in obstacles:
            xs += [c.cx - c.radius, c.cx + c.radius]
            ys += [c.cy - c.radius, c.cy + c.radius]
        if points is not None:
            p = _as_points(points)
            xs += list(p[:, 0])
            ys += list(p[:, 1])
        if not xs:
            raise ValueError("Bounds.around needs at least one obstacle or point")
        m = _finite("margin", margin)
        return cls(min(xs) - m, max(xs) + m, min(ys) - m, max(ys) + m, z_min, z_max)

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> Bounds:
        """Workspace of a scenario: cages, stations and ROVs plus ``workspace.margin``;
        z from ``workspace.seabed_z`` to 0."""
        pts = [s.position for s in scenario.docking_stations] + [r.position for r in scenario.rovs]
        return cls.around(
            obstacles_from_scenario(scenario),
            np.array(pts, dtype=float),
            margin=scenario.workspace.margin,
            z_min=scenario.workspace.seabed_z,
            z_max=0.0,
        )


def obstacles_from_scenario(scenario: Scenario) -> tuple[Cylinder, ...]:
    """The cages of a scenario as (not inflated) cylinders."""
    return tuple(
        Cylinder(c.x, c.y, c.radius, c.net_top, c.net_bottom) for c in scenario.cages
    )


# --------------------------------------------------------------------------------- checks
def points_collide(
    points: ArrayLike, obstacles: Sequence[Cylinder] | FloatArray, tol: float = GEOM_TOL
) -> NDArray[np.bool_]:
    """Which points ``(N, 3)`` lie deeper than ``tol`` (m) inside any of the cylinders.

    Returns
    -------
    ndarray of bool, shape (N,)
    """
    p = _as_points(points)
    cyl = _as_cyl_array(obstacles)
    if cyl.shape[0] == 0:
        return np.zeros(p.shape[0], dtype=bool)
    dx = p[:, 0:1] - cyl[None, :, 0]
    dy = p[:, 1:2] - cyl[None, :, 1]
    r = cyl[None, :, 2] - tol
    z = p[:, 2:3]
    inside = (
        (dx * dx + dy * dy < r * r)
        & (r > 0)
        & (z < cyl[None, :, 3] - tol)
        & (z > cyl[None, :, 4] + tol)
    )
    return np.any(inside, axis=1)


def _segment_hits(a: FloatArray, b: FloatArray, cyl: FloatArray, tol: float) -> NDArray[np.bool_]:
    """``(M, K)`` hit matrix for segments ``a[i] -> b[i]`` against the eroded open cylinders."""
    d = b - a  # (M, 3)
    ox = a[:, 0:1] - cyl[None, :, 0]  # (M, K)
    oy = a[:, 1:2] - cyl[None, :, 1]
    r = cyl[None, :, 2] - tol
    dx = d[:, 0:1]
    dy = d[:, 1:2]
    qa = dx * dx + dy * dy  # (M, 1)
    qb = 2.0 * (ox * dx + oy * dy)
    qc = ox * ox + oy * oy - r * r
    # radial interval where |xy(t) - c| < r
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = qb * qb - 4.0 * qa * qc
        sq = np.sqrt(np.maximum(disc, 0.0))
        t0 = (-qb - sq) / (2.0 * qa)
        t1 = (-qb + sq) / (2.0 * qa)
    flat = qa <= 1e-24  # (M, 1): purely vertical segment
    flat = np.broadcast_to(flat, qc.shape)
    r_lo = np.where(flat, np.where(qc < 0, -np.inf, np.inf), np.where(disc > 0, t0, np.inf))
    r_hi = np.where(flat, np.where(qc < 0, np.inf, -np.inf), np.where(disc > 0, t1, -np.inf))
    # height interval where z_bottom + tol < z(t) < z_top - tol
    z0 = a[:, 2:3]
    dz = d[:, 2:3]
    zt = cyl[None, :, 3] - tol
    zb = cyl[None, :, 4] + tol
    with np.errstate(divide="ignore", invalid="ignore"):
        ta = (zb - z0) / dz
        tb = (zt - z0) / dz
    level = np.broadcast_to(np.abs(dz) <= 1e-15, ta.shape)
    inside_z = (z0 > zb) & (z0 < zt)
    z_lo = np.where(level, np.where(inside_z, -np.inf, np.inf), np.minimum(ta, tb))
    z_hi = np.where(level, np.where(inside_z, np.inf, -np.inf), np.maximum(ta, tb))
    lo = np.maximum(np.maximum(r_lo, z_lo), 0.0)
    hi = np.minimum(np.minimum(r_hi, z_hi), 1.0)
    # a zero-length segment gets lo = 0, hi = 1 exactly when its point is inside (point test)
    return lo < hi


def segments_collide(
    a: ArrayLike,
    b: ArrayLike,
    obstacles: Sequence[Cylinder] | FloatArray,
    tol: float = GEOM_TOL,
) -> NDArray[np.bool_]:
    """Which segments ``a[i] -> b[i]`` (each ``(M, 3)``) pass deeper than ``tol`` into a cylinder.

    Exact: for each segment and cylinder the parameter interval inside the radius (a quadratic)
    and inside the height range (linear) are intersected on [0, 1].

    Returns
    -------
    ndarray of bool, shape (M,)
    """
    pa = _as_points(a, "a")
    pb = _as_points(b, "b")
    if pa.shape != pb.shape:
        raise ValueError(f"a and b must have the same shape, got {pa.shape} and {pb.shape}")
    cyl = _as_cyl_array(obstacles)
    if cyl.shape[0] == 0:
        return np.zeros(pa.shape[0], dtype=bool)
    return np.any(_segment_hits(pa, pb, cyl, tol), axis=1)


def segments_collide_any(
    a: ArrayLike, b: ArrayLike, obstacles: Sequence[Cylinder] | FloatArray, tol: float = GEOM_TOL
) -> bool:
    """True if any of the segments ``a[i] -> b[i]`` collides (see :func:`segments_collide`)."""
    return bool(np.any(segments_collide(a, b, obstacles, tol)))


def point_clearance(points: ArrayLike, obstacles: Sequence[Cylinder] | FloatArray) -> FloatArray:
    """Exact signed distance (m) from each point to the nearest solid cylinder (negative inside).

    Returns
    -------
    ndarray, shape (N,)
        ``+inf`` when there are no obstacles.
    """
    p = _as_points(points)
    return _sdf(p, _as_cyl_array(obstacles)).min(axis=1, initial=np.inf)


def _sdf(p: FloatArray, cyl: FloatArray) -> FloatArray:
    """Signed distance ``(N, K)`` from points to solid cylinders."""
    if cyl.shape[0] == 0:
        return np.full((p.shape[0], 0), np.inf)
    rho = np.hypot(p[:, 0:1] - cyl[None, :, 0], p[:, 1:2] - cyl[None, :, 1])
    dr = rho - cyl[None, :, 2]
    z = p[:, 2:3]
    dzv = np.maximum(cyl[None, :, 4] - z, z - cyl[None, :, 3])  # > 0 outside the height range
    outside = np.hypot(np.maximum(dr, 0.0), np.maximum(dzv, 0.0))
    inside = np.minimum(np.maximum(dr, dzv), 0.0)
    return outside + inside


_GOLD = (math.sqrt(5.0) - 1.0) / 2.0


def segment_clearance(
    a: ArrayLike,
    b: ArrayLike,
    obstacles: Sequence[Cylinder] | FloatArray,
    iterations: int = 60,
) -> FloatArray:
    """Minimum signed distance (m) along each segment ``a[i] -> b[i]`` to the nearest cylinder.

    The signed distance to a convex solid is convex, so along a segment it is a convex function of
    the segment parameter; a vectorised golden-section search per (segment, cylinder) finds its
    minimum (bracket shrinks by 0.618 per iteration: 60 iterations -> 3e-13 of the segment length).

    Returns
    -------
    ndarray, shape (M,)
        ``+inf`` when there are no obstacles.
    """
    pa = _as_points(a, "a")
    pb = _as_points(b, "b")
    if pa.shape != pb.shape:
        raise ValueError(f"a and b must have the same shape, got {pa.shape} and {pb.shape}")
    cyl = _as_cyl_array(obstacles)
    m, k = pa.shape[0], cyl.shape[0]
    if k == 0:
        return np.full(m, np.inf)
    # per (segment, cylinder) pair, flattened
    A = np.repeat(pa, k, axis=0)
    D = np.repeat(pb - pa, k, axis=0)
    C = np.tile(cyl, (m, 1))

    def f(t: FloatArray) -> FloatArray:
        pts = A + t[:, None] * D
        rho = np.hypot(pts[:, 0] - C[:, 0], pts[:, 1] - C[:, 1])
        dr = rho - C[:, 2]
        dzv = np.maximum(C[:, 4] - pts[:, 2], pts[:, 2] - C[:, 3])
        return np.hypot(np.maximum(dr, 0.0), np.maximum(dzv, 0.0)) + np.minimum(
            np.maximum(dr, dzv), 0.0
        )

    lo = np.zeros(m * k)
    hi = np.ones(m * k)
    x1 = hi - _GOLD * (hi - lo)
    x2 = lo + _GOLD * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(iterations):
        left = f1 <= f2  # minimum in [lo, x2]
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        nx1 = np.where(left, hi - _GOLD * (hi - lo), x2)
        nx2 = np.where(left, x1, lo + _GOLD * (hi - lo))
        x1, x2 = nx1, nx2
        fnew = f(np.where(left, x1, x2))
        f1, f2 = np.where(left, fnew, f2), np.where(left, f1, fnew)
    best = np.minimum(np.minimum(f1, f2), np.minimum(f(np.zeros(m * k)), f(np.ones(m * k))))
    return best.reshape(m, k).min(axis=1)


def segment_is_free(
    a: Sequence[float],
    b: Sequence[float],
    cylinders: Sequence[tuple[float, float, float, float, float]],
    tol: float = GEOM_TOL,
) -> bool:
    """Scalar fast path of :func:`segments_collide` for one segment (same exact test).

    Parameters
    ----------
    a, b : sequence of 3 floats
        Segment end points (m).
    cylinders : sequence of ``(cx, cy, radius, z_top, z_bottom)`` tuples
        Obstacles, already inflated (m).
    tol : float
        Geometric tolerance (m).

    Returns
    -------
    bool
        True when the segment does not pass deeper than ``tol`` into any cylinder.
    """
    ax, ay, az = float(a[0]), float(a[1]), float(a[2])
    bx, by = float(b[0]), float(b[1])
    dx, dy, dz = bx - ax, by - ay, float(b[2]) - az
    x_lo, x_hi = (ax, bx) if ax < bx else (bx, ax)
    y_lo, y_hi = (ay, by) if ay < by else (by, ay)
    qa = dx * dx + dy * dy
    for cx, cy, rad, zt, zb in cylinders:
        r = rad - tol
        # bounding-box rejection in the horizontal plane
        if x_hi <= cx - r or x_lo >= cx + r or y_hi <= cy - r or y_lo >= cy + r:
            continue
        zt -= tol
        zb += tol
        # height interval
        if abs(dz) <= 1e-15:
            if not (zb < az < zt):
                continue
            lo, hi = 0.0, 1.0
        else:
            ta, tb = (zb - az) / dz, (zt - az) / dz
            lo, hi = (ta, tb) if ta < tb else (tb, ta)
            lo, hi = max(lo, 0.0), min(hi, 1.0)
            if not lo < hi:
                continue
        ox, oy = ax - cx, ay - cy
        qc = ox * ox + oy * oy - r * r
        if qa <= 1e-24:
            if qc < 0.0:
                return False
            continue
        qb = 2.0 * (ox * dx + oy * dy)
        disc = qb * qb - 4.0 * qa * qc
        if disc <= 0.0:
            continue
        sq = math.sqrt(disc)
        t0 = (-qb - sq) / (2.0 * qa)
        t1 = (-qb + sq) / (2.0 * qa)
        if max(lo, t0) < min(hi, t1):
            return False
    return True


def point_is_free(
    p: Sequence[float],
    cylinders: Sequence[tuple[float, float, float, float, float]],
    tol: float = GEOM_TOL,
) -> bool:
    """Scalar fast path of :func:`points_collide` for one point (inflated cylinder tuples)."""
    x, y, z = float(p[0]), float(p[1]), float(p[2])
    for cx, cy, rad, zt, zb in cylinders:
        r = rad - tol
        if zb + tol < z < zt - tol and r > 0.0:
            dx, dy = x - cx, y - cy
            if dx * dx + dy * dy < r * r:
                return False
    return True
