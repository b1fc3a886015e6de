"""Geometry checks of a world: cages apart, stations and ROV starts clear of nets and seabed.

Pure functions over arrays (scenario frame, metres, z up, 0 at the surface); the
:class:`aquachat.world.models.Scenario` validation calls :func:`world_geometry_problems` so that
every loaded world is checked. The limits (what "apart" and "clear" mean) are the rule constants of
:mod:`aquachat.world.models`; this module only measures:

- **cage spacing**: two cages overlap when their centres are closer than ``min_cage_spacing_m``
  (two inspection circles plus a margin, :class:`GeometryLimits`);
- **net clearance**: a docking station or an ROV start lies inside a net's *inflated* volume when
  its horizontal distance from the centre is below ``radius + net_clearance_m`` and its z is
  strictly between ``net_bottom - net_clearance_m`` and ``net_top + net_clearance_m``. Touching the
  inflated surface is allowed, as in :mod:`aquachat.guidance.geometry`;
- **seabed**: ROV starts and net bottoms at or above ``seabed_z``.

Every limit is compared with a slack of :data:`GEOMETRY_TOL_M` (1e-9 m, the validator's float
slack), so a point exactly at a limit is accepted. Neighbour searches are a vectorised numpy
comparison for small worlds and a ``scipy.spatial.cKDTree`` beyond :data:`BRUTE_FORCE_MAX`
objects (scipy is imported only then), so a 4,000-cage world is checked in milliseconds.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "BRUTE_FORCE_MAX",
    "GEOMETRY_TOL_M",
    "MAX_REPORTED_PROBLEMS",
    "GeometryLimits",
    "GeometryProblem",
    "WorldGeometry",
    "cage_spacing_problems",
    "close_pairs",
    "net_clearance_problems",
    "points_in_cylinders",
    "seabed_problems",
    "world_geometry_problems",
]

#: Slack (m) of every geometric comparison: float noise never decides a limit.
GEOMETRY_TOL_M: float = 1e-9

#: Largest object count searched by a dense numpy comparison; above it a k-d tree is used.
BRUTE_FORCE_MAX: int = 256

#: Most problems of one kind listed in a refusal; the rest are counted in one line.
MAX_REPORTED_PROBLEMS: int = 20


@dataclass(frozen=True)
class GeometryProblem:
    """One refused piece of geometry.

    Attributes
    ----------
    loc : tuple of str and int
        Field path of the offending object (``("cages", 4)``, ``("rovs", 0, "position")``).
    value : tuple of float
        Its coordinates (m) or value, as shown in the refusal.
    message : str
        The rule broken, with ids and distances (m).
    """

    loc: tuple[str | int, ...]
    value: tuple[float, ...]
    message: str


@dataclass(frozen=True)
class GeometryLimits:
    """The numbers a world's geometry is checked against (all m).

    Attributes
    ----------
    standoff_m, standoff_tolerance_m : float
        Inspection distance from a cage centre and its tolerance (``RuleSettings``).
    spacing_margin_m : float
        Gap required between the outer inspection circles (radius standoff + tolerance) of two
        cages.
    net_clearance_m : float
        How far a station or an ROV start must stay from every net (radially and vertically).
    """

    standoff_m: float
    standoff_tolerance_m: float
    spacing_margin_m: float
    net_clearance_m: float

    @property
    def min_cage_spacing_m(self) -> float:
        """Smallest allowed distance between two cage centres (m)."""
        return 2.0 * (self.standoff_m + self.standoff_tolerance_m) + self.spacing_margin_m

    def spacing_rule(self) -> str:
        """How :attr:`min_cage_spacing_m` is made, for messages."""
        return (
            f"2 × ({self.standoff_m:g} m standoff + {self.standoff_tolerance_m:g} m tolerance) "
            f"+ {self.spacing_margin_m:g} m margin"
        )


@dataclass(frozen=True)
class WorldGeometry:
    """The positions a world's geometry check needs, as arrays (scenario frame, m).

    Attributes
    ----------
    cage_ids : tuple of str
    cage_xy : ndarray, shape (n, 2)
        Cage centres.
    cage_radius, cage_top, cage_bottom : ndarray, shape (n,)
        Net radius and vertical extent (z up).
    station_ids : tuple of str
    station_xyz : ndarray, shape (m, 3)
        Docking-station points (z = 0).
    rov_ids : tuple of str
    rov_xyz : ndarray, shape (k, 3)
        ROV start positions.
    seabed_z : float
        Lowest allowed z (negative).
    """

    cage_ids: tuple[str, ...]
    cage_xy: np.ndarray
    cage_radius: np.ndarray
    cage_top: np.ndarray
    cage_bottom: np.ndarray
    station_ids: tuple[str, ...]
    station_xyz: np.ndarray
    rov_ids: tuple[str, ...]
    rov_xyz: np.ndarray
    seabed_z: float


# ------------------------------------------------------------------------------- neighbour search
def close_pairs(xy: np.ndarray, min_distance: float) -> np.ndarray:
    """Index pairs of points closer than a distance.

    Parameters
    ----------
    xy : ndarray, shape (n, 2)
        Points (m).
    min_distance : float
        Distance (m); a pair exactly this far apart (within :data:`GEOMETRY_TOL_M`) is not close.

    Returns
    -------
    ndarray of int, shape (k, 2)
        Pairs ``(i, j)``, ``i < j``, with ``|xy_i - xy_j| < min_distance - GEOMETRY_TOL_M``,
        sorted lexicographically.
    """
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    limit = float(min_distance) - GEOMETRY_TOL_M
    if len(pts) < 2 or limit <= 0.0:
        return np.empty((0, 2), dtype=np.intp)
    if len(pts) <= BRUTE_FORCE_MAX:
        i, j = np.triu_indices(len(pts), k=1)
    else:
        from scipy.spatial import cKDTree

        candidates = cKDTree(pts).query_pairs(limit, output_type="ndarray")
        if len(candidates) == 0:
            return np.empty((0, 2), dtype=np.intp)
        i, j = candidates.min(axis=1), candidates.max(axis=1)
    dist = np.hypot(pts[i, 0] - pts[j, 0], pts[i, 1] - pts[j, 1])
    keep = dist < limit
    pairs = np.column_stack([i[keep], j[keep]]).astype(np.intp)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))] if len(pairs) else pairs


def points_in_cylinders(
    points: np.ndarray,
    centres: np.ndarray,
    radii: np.ndarray,
    z_top: np.ndarray,
    z_bottom: np.ndarray,
) -> np.ndarray:
    """Which points lie strictly inside which vertical cylinders.

    Parameters
    ----------
    points : ndarray, shape (m, 3)
        Points (x, y, z), m.
    centres : ndarray, shape (n, 2)
        Cylinder axes (x, y), m.
    radii, z_top, z_bottom : ndarray, shape (n,)
        Radius and vertical extent of each cylinder (m, z up).

    Returns
    -------
    ndarray of int, shape (k, 2)
        ``(point, cylinder)`` index pairs with horizontal distance ``< radius - tol`` and
        ``z_bottom + tol < z < z_top - tol`` (``tol`` = :data:`GEOMETRY_TOL_M`), sorted.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    cxy = np.asarray(centres, dtype=float).reshape(-1, 2)
    rad = np.asarray(radii, dtype=float).reshape(-1)
    if len(pts) == 0 or len(cxy) == 0:
        return np.empty((0, 2), dtype=np.intp)
    if len(pts) * len(cxy) <= BRUTE_FORCE_MAX**2:
        p_idx, c_idx = (a.ravel() for a in np.meshgrid(
            np.arange(len(pts)), np.arange(len(cxy)), indexing="ij"))
    else:
        from scipy.spatial import cKDTree

        reach = float(rad.max()) if len(rad) else 0.0
        near = cKDTree(cxy).query_ball_point(pts[:, :2], reach)
        counts = np.fromiter((len(n) for n in near), dtype=np.intp, count=len(near))
        p_idx = np.repeat(np.arange(len(pts)), counts)
        c_idx = np.fromiter((c for n in near for c in n), dtype=np.intp, count=int(counts.sum()))
    dist = np.hypot(pts[p_idx, 0] - cxy[c_idx, 0], pts[p_idx, 1] - cxy[c_idx, 1])
    z = pts[p_idx, 2]
    inside = (
        (dist < rad[c_idx] - GEOMETRY_TOL_M)
        & (z < np.asarray(z_top, dtype=float)[c_idx] - GEOMETRY_TOL_M)
        & (z > np.asarray(z_bottom, dtype=float)[c_idx] + GEOMETRY_TOL_M)
    )
    pairs = np.column_stack([p_idx[inside], c_idx[inside]]).astype(np.intp)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))] if len(pairs) else pairs


# ----------------------------------------------------------------------------------- the checks
def _capped(problems: list[GeometryProblem], field: str, what: str) -> list[GeometryProblem]:
    """The first :data:`MAX_REPORTED_PROBLEMS` problems and one line counting the rest."""
    if len(problems) <= MAX_REPORTED_PROBLEMS:
        return problems
    rest = len(problems) - MAX_REPORTED_PROBLEMS
    summary = GeometryProblem(
        (field,), (float(rest),), f"{rest} more {what} not listed (first "
        f"{MAX_REPORTED_PROBLEMS} shown)")
    return [*problems[:MAX_REPORTED_PROBLEMS], summary]


def cage_spacing_problems(world: WorldGeometry, limits: GeometryLimits) -> list[GeometryProblem]:
    """Pairs of cages whose centres are closer than ``limits.min_cage_spacing_m``.

    Each pair is reported once, on the later cage of the file.
    """
    need = limits.min_cage_spacing_m
    problems = []
    for i, j in close_pairs(world.cage_xy, need):
        d = float(np.hypot(*(world.cage_xy[j] - world.cage_xy[i])))
        a, b = world.cage_ids[i], world.cage_ids[j]
        problems.append(GeometryProblem(
            ("cages", int(j)), tuple(float(v) for v in world.cage_xy[j]),
            f"cages {a} and {b} overlap: centres {d:.3f} m apart, need >= {need:.3f} m "
            f"({limits.spacing_rule()})"))
    return _capped(problems, "cages", "overlapping cage pairs")


def net_clearance_problems(
    world: WorldGeometry, limits: GeometryLimits
) -> list[GeometryProblem]:
    """Docking stations and ROV starts inside a net inflated by ``limits.net_clearance_m``."""
    c = limits.net_clearance_m
    grown = (world.cage_xy, world.cage_radius + c, world.cage_top + c, world.cage_bottom - c)
    problems = []
    groups: Sequence[tuple[str, str, tuple[str, ...], np.ndarray]] = (
        ("docking_stations", "docking station", world.station_ids, world.station_xyz),
        ("rovs", "ROV", world.rov_ids, world.rov_xyz),
    )
    for field, noun, ids, xyz in groups:
        found = []
        for p, k in points_in_cylinders(xyz, *grown):
            x, y, z = (float(v) for v in xyz[p])
            d = float(np.hypot(x - world.cage_xy[k, 0], y - world.cage_xy[k, 1]))
            r = float(world.cage_radius[k])
            top, bottom = float(world.cage_top[k]), float(world.cage_bottom[k])
            radial = f"need >= {r + c:.3f} m (net radius {r:g} m + {c:g} m clearance)"
            if field == "docking_stations":
                found.append(GeometryProblem((field, int(p)), (x, y), (
                    f"{noun} {ids[p]} is inside the inflated net of {world.cage_ids[k]}: "
                    f"{d:.3f} m from its centre, {radial}")))
                continue
            found.append(GeometryProblem((field, int(p), "position"), (x, y, z), (
                f"{noun} {ids[p]} starts inside the inflated net of {world.cage_ids[k]}: "
                f"{d:.3f} m from its centre at z = {z:g} m, {radial} or z outside "
                f"{bottom - c:g} .. {top + c:g} m (net {bottom:g} .. {top:g} m ± {c:g} m)")))
        problems += _capped(found, field, f"{noun}s inside nets")
    return problems


def seabed_problems(world: WorldGeometry) -> list[GeometryProblem]:
    """ROV starts and net bottoms below ``world.seabed_z``."""
    floor = world.seabed_z - GEOMETRY_TOL_M
    problems = []
    for p in np.flatnonzero(world.rov_xyz[:, 2] < floor):
        x, y, z = (float(v) for v in world.rov_xyz[p])
        problems.append(GeometryProblem(("rovs", int(p), "position"), (x, y, z), (
            f"ROV {world.rov_ids[p]} starts below the seabed: z = {z:g} m, "
            f"workspace.seabed_z is {world.seabed_z:g} m")))
    low = []
    for k in np.flatnonzero(world.cage_bottom < floor):
        b = float(world.cage_bottom[k])
        low.append(GeometryProblem(("cages", int(k), "net_bottom"), (b,), (
            f"the net of {world.cage_ids[k]} reaches below the seabed: net_bottom {b:g} m, "
            f"workspace.seabed_z is {world.seabed_z:g} m; raise net_bottom or lower the seabed")))
    return _capped(problems, "rovs", "ROVs below the seabed") + _capped(
        low, "cages", "nets below the seabed")


def world_geometry_problems(
    world: WorldGeometry, limits: GeometryLimits
) -> list[GeometryProblem]:
    """Every geometry problem of a world (empty when it is sound).

    Parameters
    ----------
    world : WorldGeometry
        Positions (m).
    limits : GeometryLimits
        Spacing and clearance limits (m).

    Returns
    -------
    list of GeometryProblem
        Seabed problems, then overlapping cages, then stations and ROVs inside nets; at most
        :data:`MAX_REPORTED_PROBLEMS` (+ one count line) of each kind.
    """
    return (
        seabed_problems(world)
        + cage_spacing_problems(world, limits)
        + net_clearance_problems(world, limits)
    )
