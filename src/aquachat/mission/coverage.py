"""Net coverage: which parts of each net a forward-looking camera has seen.

Net surface
-----------
Each cage's net is the side wall of a vertical cylinder (centre ``cage.x, cage.y``, radius
``cage.radius``, z from ``net_bottom`` to ``net_top``; the net floor is not modelled). It is cut
into patches (:class:`PatchGrid`): ``n_azimuth`` equal azimuth sectors (default 72, i.e. 5 deg,
about 0.22 m of arc on a 2.5 m net) times ``ceil(height / row_height_m)`` equal rows (default
0.25 m, 20 rows on a 5 m net). All patches have the same area, so the covered fraction is the
fraction of patches seen. A patch is represented by its centre and its outward normal.

Camera
------
:class:`ForwardCamera` is the BlueROV2 forward camera, looking along the body x axis. Its
heading in the scenario frame is the vehicle's scenario yaw ``psi`` (counter-clockwise from +x,
the convention of :mod:`aquachat.vehicle.frames` and of the helix reference, which heads at the
net centre with ``psi = theta + pi``): forward ``f = (cos psi, sin psi, 0)``, left
``l = (-sin psi, cos psi, 0)``, up ``(0, 0, 1)``. Roll and pitch are taken as zero (the camera
is level; the BlueROV2's roll/pitch are small and hydrostatically stabilised). The camera sits
at the vehicle position (its 0.2 m offset to the nose is ignored).

A patch with centre ``c`` and outward normal ``n`` is **seen** from position ``p`` with yaw
``psi`` when, with ``d = c - p``:

* in front: ``d . f > 0``;
* inside the field of view, a rectangular pyramid: ``|atan2(d . l, d . f)| <= hfov / 2`` and
  ``|atan2(d_z, d . f)| <= vfov / 2``;
* within range: ``min_range_m <= |d| <= max_range_m``;
* facing the camera: the incidence angle between ``n`` and ``-d`` is below
  ``max_incidence_deg`` (90 deg by default, i.e. just ``n . d < 0``);
* (imaging limits, off in :class:`ForwardCamera`'s defaults, on in :data:`IMAGING_CAMERA`)
  the camera *axis* within ``max_axis_incidence_deg`` of the net normal, ``f . (-n) >=
  cos(max_axis_incidence)`` -- this is where a heading error costs: the helix's reference
  faces the net, a 0.47 rad yaw offset turns the axis 27 deg off the normal -- and sharp
  enough: the pixel footprint on the net ``|d| * mm_per_px_per_m / cos(ray incidence)`` at most
  ``max_mm_per_px`` mm (``mm_per_px_per_m = 1000 * 2 tan(hfov / 2) / width_px``).

Defaults: 80 deg horizontal x 64 deg vertical field of view, an approximation of Blue Robotics'
Low-Light HD USB camera in its housing behind the dome (Blue Robotics lists about 80 deg
horizontal and 64 deg vertical underwater); range 0.3 m to 4.0 m -- an *assumption* for the
useful imaging range in fish-farm water (the near limit for focus/overexposure, the far limit
for turbidity).

Two coverage metrics (both reported, ``summary.json``):

* ``coverage`` (the old metric, :class:`ForwardCamera` defaults): a patch counts once it has
  been in the field of view, within 0.3-4 m and facing the camera.
* ``image_coverage`` (:data:`IMAGING_CAMERA`): a patch counts only when a frame shows it well
  enough to inspect. Camera: the Blue Robotics Low-Light HD USB camera (Sony IMX322, 1920 x
  1080 px, about 80 deg horizontal field of view underwater; product page
  https://bluerobotics.com/store/sensors-cameras/cameras/cam-usb-low-light-r1/), so one pixel
  covers 0.874 mm per metre of range on a surface square to the ray. Required resolution
  ``max_mm_per_px = 1.0`` mm/px: a net twine of ~2 mm spans two pixels (*assumption*, typical
  of salmon-net twines and of hole/fouling inspection; a 1.14 m range limit square-on, 0.57 m
  at 60 deg ray incidence). Camera axis within ``max_axis_incidence_deg = 25`` deg of the net
  normal (*assumption*: beyond that neighbouring twines overlap and the mesh closes in the
  image). On the helix at the 0.5 m standoff (radius 3 m around a 2.5 m net) the old metric
  reads ~1.0 at any heading offset; ``image_coverage`` reads 0.996 with the reference heading
  and 0.81 with a 0.47 rad offset (``tests/mission/test_coverage_images.py``).

The test runs in a compiled (numba) loop over poses x patches that skips patches already seen,
about 1 ms per 1000 poses on a 1440-patch net.

Occlusion: the net is convex seen from outside, so self-occlusion is exactly the facing test.
A camera *inside* a net sees only inward-facing surfaces, which the facing test rejects, so it
sees nothing of that net. Occlusion by *other* cages is ignored (cages are usually further apart
than the 4 m range; a known limitation).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from aquachat.world.models import Cage, Scenario

__all__ = [
    "IMAGING_CAMERA",
    "ForwardCamera",
    "PatchGrid",
    "NetCoverage",
    "net_patches",
    "seen_mask",
]

@dataclass(frozen=True)
class ForwardCamera:
    """A level forward-looking camera (see the module docstring).

    Parameters
    ----------
    hfov_deg, vfov_deg : float
        Full horizontal / vertical field of view, deg, in (0, 180).
    min_range_m, max_range_m : float
        Range limits, m, ``0 <= min < max``.
    max_incidence_deg : float
        Largest angle between a patch's outward normal and the direction to the camera, deg,
        in (0, 90]; 90 = the patch only has to face the camera.
    max_axis_incidence_deg : float
        Largest angle between the camera axis and a patch's inward normal, deg, in (0, 90]; 90 =
        no test. A heading error adds to it.
    width_px : int
        Horizontal pixels of the image (1920 for the Low-Light HD USB camera).
    max_mm_per_px : float or None
        Coarsest usable pixel footprint on the net, mm/px (None: no resolution test); see
        :meth:`mm_per_px`.
    """

    hfov_deg: float = 80.0
    vfov_deg: float = 64.0
    min_range_m: float = 0.3
    max_range_m: float = 4.0
    max_incidence_deg: float = 90.0
    max_axis_incidence_deg: float = 90.0
    width_px: int = 1920
    max_mm_per_px: float | None = None

    def __post_init__(self) -> None:
        if int(self.width_px) != self.width_px or self.width_px < 1:
            raise ValueError(f"ForwardCamera.width_px = {self.width_px!r} must be an integer >= 1")
        if self.max_mm_per_px is not None and not (
            math.isfinite(self.max_mm_per_px) and self.max_mm_per_px > 0.0
        ):
            raise ValueError(
                f"ForwardCamera.max_mm_per_px = {self.max_mm_per_px!r} must be finite and > 0"
            )
        if not (math.isfinite(self.max_axis_incidence_deg)
                and 0.0 < self.max_axis_incidence_deg <= 90.0):
            raise ValueError(
                f"ForwardCamera.max_axis_incidence_deg = {self.max_axis_incidence_deg!r} is "
                "outside the limit (0, 90] deg"
            )
        for name in ("hfov_deg", "vfov_deg", "min_range_m", "max_range_m", "max_incidence_deg"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ValueError(f"ForwardCamera.{name} = {v!r} must be finite")
        for name in ("hfov_deg", "vfov_deg"):
            v = getattr(self, name)
            if not 0.0 < v < 180.0:
                raise ValueError(f"ForwardCamera.{name} = {v!r} is outside the limit (0, 180) deg")
        if self.min_range_m < 0.0:
            raise ValueError(f"ForwardCamera.min_range_m = {self.min_range_m!r} must be >= 0 m")
        if not self.max_range_m > self.min_range_m:
            raise ValueError(
                f"ForwardCamera.max_range_m = {self.max_range_m!r} must exceed "
                f"min_range_m = {self.min_range_m!r}"
            )
        if not 0.0 < self.max_incidence_deg <= 90.0:
            raise ValueError(
                f"ForwardCamera.max_incidence_deg = {self.max_incidence_deg!r} is outside the "
                "limit (0, 90] deg"
            )

    @property
    def tan_half_hfov(self) -> float:
        """tan(hfov / 2)."""
        return math.tan(math.radians(self.hfov_deg) / 2.0)

    @property
    def tan_half_vfov(self) -> float:
        """tan(vfov / 2)."""
        return math.tan(math.radians(self.vfov_deg) / 2.0)

    @property
    def mm_per_px_per_m(self) -> float:
        """Footprint of one pixel on a surface square to the ray, per metre of range, mm/px/m
        (``1000 * 2 tan(hfov / 2) / width_px``; 0.874 for 1920 px over 80 deg)."""
        return 1000.0 * 2.0 * self.tan_half_hfov / self.width_px

    def mm_per_px(self, range_m: float, incidence_rad: float = 0.0) -> float:
        """Footprint of one pixel on the net at ``range_m`` (m) seen at ray incidence
        ``incidence_rad`` (rad, between the ray and the net normal), mm/px: range times
        :attr:`mm_per_px_per_m` over ``cos(incidence)`` (the along-slope stretch)."""
        c = math.cos(incidence_rad)
        return math.inf if c <= 0.0 else range_m * self.mm_per_px_per_m / c

    @property
    def cos_max_axis_incidence(self) -> float:
        """cos(max_axis_incidence), -1 when not limited (90 deg: no test)."""
        return -1.0 if self.max_axis_incidence_deg == 90.0 else math.cos(
            math.radians(self.max_axis_incidence_deg)
        )

    @property
    def resolution_gain(self) -> float:
        """``max_mm_per_px / mm_per_px_per_m`` (m): a patch is sharp enough when
        ``|d|^2 <= gain * (-n . d)``; infinite when not limited."""
        if self.max_mm_per_px is None:
            return math.inf
        return self.max_mm_per_px / self.mm_per_px_per_m

    @property
    def cos_max_incidence(self) -> float:
        """cos(max_incidence), 0 for the plain facing test."""
        return 0.0 if self.max_incidence_deg == 90.0 else math.cos(
            math.radians(self.max_incidence_deg)
        )


IMAGING_CAMERA: ForwardCamera = ForwardCamera(max_axis_incidence_deg=25.0, max_mm_per_px=1.0)
"""The camera of the ``image_coverage`` metric: the Low-Light HD USB camera (1920 px over 80 deg)
with the inspection limits of the module docstring (axis within 25 deg of the net normal, at
most 1.0 mm per pixel on the net)."""


@dataclass(frozen=True)
class PatchGrid:
    """Resolution of the net discretisation.

    Parameters
    ----------
    n_azimuth : int
        Azimuth sectors around the net (default 72 = 5 deg), >= 4.
    row_height_m : float
        Target row height, m (default 0.25); the actual rows are ``ceil(height / row_height_m)``
        equal rows.
    """

    n_azimuth: int = 72
    row_height_m: float = 0.25

    def __post_init__(self) -> None:
        if int(self.n_azimuth) != self.n_azimuth or self.n_azimuth < 4:
            raise ValueError(f"PatchGrid.n_azimuth = {self.n_azimuth!r} must be an integer >= 4")
        if not math.isfinite(self.row_height_m) or self.row_height_m <= 0.0:
            raise ValueError(f"PatchGrid.row_height_m = {self.row_height_m!r} must be > 0 m")

    def n_rows(self, height_m: float) -> int:
        """Rows on a net of ``height_m`` metres."""
        return max(1, math.ceil(height_m / self.row_height_m - 1e-9))


def net_patches(
    cage: Cage, grid: PatchGrid = PatchGrid()
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Patch centres and outward unit normals of a cage's net side wall.

    Returns
    -------
    centres : (P, 3) m, scenario frame
    normals : (P, 3) unit vectors (horizontal, pointing away from the cage axis)

    Patches are ordered row-major: row ``i`` (from the top) times azimuth ``j``
    (``theta_j = 2 pi (j + 0.5) / n_azimuth`` counter-clockwise from +x).
    """
    n_rows = grid.n_rows(cage.height)
    theta = 2.0 * np.pi * (np.arange(grid.n_azimuth) + 0.5) / grid.n_azimuth
    dz = cage.height / n_rows
    z = cage.net_top - dz * (np.arange(n_rows) + 0.5)
    c, s = np.cos(theta), np.sin(theta)
    zz = np.repeat(z, grid.n_azimuth)
    cc = np.tile(c, n_rows)
    ss = np.tile(s, n_rows)
    centres = np.stack([cage.x + cage.radius * cc, cage.y + cage.radius * ss, zz], axis=1)
    normals = np.stack([cc, ss, np.zeros_like(cc)], axis=1)
    return centres, normals


def _poses(
    positions: ArrayLike, yaws: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    p = np.asarray(positions, dtype=float)
    if p.ndim == 1:
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"positions must have shape (N, 3), got {np.shape(positions)}")
    y = np.atleast_1d(np.asarray(yaws, dtype=float))
    if y.shape != (p.shape[0],):
        raise ValueError(f"yaws must have shape ({p.shape[0]},), got {np.shape(yaws)}")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(y))):
        raise ValueError("positions and yaws must be finite")
    return p, y


@njit(cache=True)
def _seen_kernel(cx, cy, cz, nx, ny, px, py, pz, yaw, th, tv, r2min, r2max, cos_inc, cos_axis, gain, seen):  # noqa: E501  # pragma: no cover - compiled
    """Mark in ``seen`` (P,) the patches any pose sees (the tests of the module docstring)."""
    n_p = cx.shape[0]
    for k in range(px.shape[0]):
        cf = math.cos(yaw[k])
        sf = math.sin(yaw[k])
        for j in range(n_p):
            if seen[j]:
                continue
            dx = cx[j] - px[k]
            dy = cy[j] - py[k]
            df = dx * cf + dy * sf  # along the camera axis
            if df <= 0.0:
                continue
            dl = -dx * sf + dy * cf  # to the left
            if abs(dl) > th * df:
                continue
            dz = cz[j] - pz[k]
            if abs(dz) > tv * df:
                continue
            r2 = dx * dx + dy * dy + dz * dz
            if r2 < r2min or r2 > r2max:
                continue
            # facing: -n . d > cos_inc |d|  (n horizontal)
            facing = -(dx * nx[j] + dy * ny[j])
            if facing <= cos_inc * math.sqrt(r2):
                continue
            # camera axis against the net normal: f . (-n) >= cos_axis (f level, n horizontal)
            if -(cf * nx[j] + sf * ny[j]) < cos_axis:
                continue
            # resolution: |d| mm_per_px_per_m / cos(ray incidence) <= max_mm_per_px
            if r2 > gain * facing:
                continue
            seen[j] = True


def _seen(
    centres: NDArray[np.float64],
    normals: NDArray[np.float64],
    p: NDArray[np.float64],
    yaw: NDArray[np.float64],
    cam: ForwardCamera,
    seen: NDArray[np.bool_] | None = None,
) -> NDArray[np.bool_]:
    """(P,) patches seen by any of the poses, or-ed into ``seen`` (no validation)."""
    out = np.zeros(centres.shape[0], dtype=np.bool_) if seen is None else seen
    c = np.ascontiguousarray(centres, dtype=np.float64)
    n = np.ascontiguousarray(normals, dtype=np.float64)
    q = np.ascontiguousarray(p, dtype=np.float64)
    _seen_kernel(
        c[:, 0].copy(), c[:, 1].copy(), c[:, 2].copy(), n[:, 0].copy(), n[:, 1].copy(),
        q[:, 0].copy(), q[:, 1].copy(), q[:, 2].copy(),
        np.ascontiguousarray(yaw, dtype=np.float64),
        cam.tan_half_hfov, cam.tan_half_vfov, cam.min_range_m**2, cam.max_range_m**2,
        cam.cos_max_incidence, cam.cos_max_axis_incidence, cam.resolution_gain, out,
    )
    return out


def seen_mask(
    cage: Cage,
    positions: ArrayLike,
    yaws: ArrayLike,
    camera: ForwardCamera = ForwardCamera(),
    grid: PatchGrid = PatchGrid(),
) -> NDArray[np.bool_]:
    """Which patches of ``cage``'s net (order of :func:`net_patches`) any pose sees.

    Parameters
    ----------
    cage : Cage
    positions : (N, 3) m, scenario frame
    yaws : (N,) rad, scenario yaw (counter-clockwise from +x)
    camera : ForwardCamera
    grid : PatchGrid

    Returns
    -------
    ndarray of bool, shape (P,)
    """
    p, y = _poses(positions, yaws)
    centres, normals = net_patches(cage, grid)
    return _seen(centres, normals, p, y, camera)


class NetCoverage:
    """Accumulates the patches seen of every net over a run.

    Parameters
    ----------
    cages : sequence of Cage
    camera : ForwardCamera
    grid : PatchGrid
    """

    def __init__(
        self,
        cages: Sequence[Cage],
        camera: ForwardCamera = ForwardCamera(),
        grid: PatchGrid = PatchGrid(),
    ) -> None:
        ids = [c.id for c in cages]
        if len(set(ids)) != len(ids):
            raise ValueError(f"cages must have unique ids, got {ids}")
        self.camera = camera
        self.grid = grid
        self._cages = {c.id: c for c in cages}
        self._patches = {c.id: net_patches(c, grid) for c in cages}
        self._seen = {c.id: np.zeros(self._patches[c.id][0].shape[0], dtype=bool) for c in cages}

    @classmethod
    def from_scenario(
        cls, scenario: Scenario, camera: ForwardCamera = ForwardCamera(),
        grid: PatchGrid = PatchGrid(),
    ) -> NetCoverage:
        """Coverage of all cages of a scenario."""
        return cls(scenario.cages, camera, grid)

    @cached_property
    def cage_ids(self) -> tuple[str, ...]:
        """Cage ids, in the given order."""
        return tuple(self._cages)

    def update(self, positions: ArrayLike, yaws: ArrayLike) -> None:
        """Add a batch of poses (positions (N, 3) m, scenario yaws (N,) rad)."""
        p, y = _poses(positions, yaws)
        reach = self.camera.max_range_m
        for cid, cage in self._cages.items():
            # only poses that can reach the net: within radius + range of the axis, and of its
            # height band
            rho = np.hypot(p[:, 0] - cage.x, p[:, 1] - cage.y)
            near = (
                (rho <= cage.radius + reach)
                & (p[:, 2] <= cage.net_top + reach)
                & (p[:, 2] >= cage.net_bottom - reach)
            )
            if not near.any():
                continue
            centres, normals = self._patches[cid]
            _seen(centres, normals, p[near], y[near], self.camera, self._seen[cid])

    def seen(self, cage_id: str) -> NDArray[np.bool_]:
        """A copy of the seen mask (P,) of one cage (order of :func:`net_patches`)."""
        if cage_id not in self._seen:
            raise KeyError(f"cage_id {cage_id!r} is not covered; known: {', '.join(self._seen)}")
        return self._seen[cage_id].copy()

    def fraction_of(self, cage_id: str) -> float:
        """Fraction of one net's surface seen, in [0, 1]."""
        return float(np.mean(self.seen(cage_id)))

    @property
    def fraction(self) -> dict[str, float]:
        """Cage id -> fraction of its net surface seen, in [0, 1]."""
        return {cid: float(np.mean(m)) for cid, m in self._seen.items()}

    def merge(self, others: Iterable[NetCoverage]) -> NetCoverage:
        """A new accumulator with the union of this one's and ``others``' seen patches (e.g. the
        mission's coverage from the per-ROV ones; all must share cages and grid)."""
        out = NetCoverage(list(self._cages.values()), self.camera, self.grid)
        for cid in self._seen:
            out._seen[cid] |= self._seen[cid]
        for o in others:
            if o.cage_ids != self.cage_ids or o.grid != self.grid:
                raise ValueError("merge needs accumulators over the same cages and grid")
            for cid in self._seen:
                out._seen[cid] |= o._seen[cid]
        return out
