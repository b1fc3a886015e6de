"""Mission metrics: per-ROV and mission-level results of an executed plan, as frozen objects.

All inputs are the recorded arrays of a run (scenario frame: m, rad, s, N, W). Conventions:

* Tracking errors are ``reference - actual`` in x, y, z (m) and yaw (rad, wrapped to
  [-pi, pi)); means and RMS are over samples (the executor records at a fixed rate).
* Distance travelled is the length of the recorded position polyline, m.
* Energy is the trapezoidal integral of the thrusters' electrical power
  (:func:`aquachat.vehicle.thrusters.thruster_power`) plus the hotel load, Wh.
* Clearance is the exact signed distance of the vehicle's *centre* to the nearest un-inflated net
  cylinder (:func:`aquachat.guidance.geometry.point_clearance`; negative inside). The vehicle is
  not a point: it *collides* when the clearance falls below ``body_radius_m``
  (:data:`DEFAULT_BODY_RADIUS_M` = 0.23 m, half the BlueROV2's 457 mm length, since the vehicle
  faces the net during an inspection). A collision is a failure.
* Success of a mission: every ROV docked at its intended station (any station when none is
  given), no collision, every intended cage inspected (and, when ``coverage_threshold`` is set,
  its net covered at least that much by the ROV that inspected it).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aquachat.guidance.geometry import Cylinder, point_clearance
from aquachat.mission.battery import HOTEL_LOAD_W, energy_trace
from aquachat.vehicle.frames import wrap_angle
from aquachat.vehicle.thrusters import thruster_power

__all__ = [
    "DEFAULT_BODY_RADIUS_M",
    "DOF_NAMES",
    "DofStats",
    "TrackingStats",
    "RovMetrics",
    "MissionMetrics",
    "path_length",
    "rov_metrics",
    "tracking_errors",
    "tracking_stats",
]

DEFAULT_BODY_RADIUS_M: float = 0.23
"""Clearance (m) of the vehicle centre below which it touches a net: half the BlueROV2 length."""

DOF_NAMES: tuple[str, str, str, str] = ("x", "y", "z", "yaw")
"""Tracked degrees of freedom, in column order."""


def _f(v: float) -> float | None:
    """JSON-safe float (non-finite -> None)."""
    v = float(v)
    return v if math.isfinite(v) else None


@dataclass(frozen=True)
class DofStats:
    """One statistic per tracked DOF: x, y, z in m, yaw in rad."""

    x: float
    y: float
    z: float
    yaw: float

    def to_dict(self) -> dict[str, float | None]:
        """``{"x": .., "y": .., "z": .., "yaw": ..}``."""
        return {k: _f(getattr(self, k)) for k in DOF_NAMES}

    @classmethod
    def from_array(cls, a: ArrayLike) -> DofStats:
        """From 4 values in the order of :data:`DOF_NAMES`."""
        v = np.asarray(a, dtype=float).reshape(4)
        return cls(float(v[0]), float(v[1]), float(v[2]), float(v[3]))


@dataclass(frozen=True)
class TrackingStats:
    """Tracking-error statistics over a run.

    Attributes
    ----------
    mean_abs : DofStats
        Mean absolute error (m, m, m, rad).
    rms : DofStats
        Root mean square error (m, m, m, rad).
    max_abs : DofStats
        Largest absolute error (m, m, m, rad).
    n_samples : int
    """

    mean_abs: DofStats
    rms: DofStats
    max_abs: DofStats
    n_samples: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "mean_abs": self.mean_abs.to_dict(),
            "rms": self.rms.to_dict(),
            "max_abs": self.max_abs.to_dict(),
            "n_samples": self.n_samples,
        }


def _as_n3(name: str, a: ArrayLike) -> NDArray[np.float64]:
    p = np.asarray(a, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got {np.shape(a)}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be finite")
    return p


def _as_n(name: str, a: ArrayLike, n: int) -> NDArray[np.float64]:
    v = np.asarray(a, dtype=float)
    if v.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {np.shape(a)}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be finite")
    return v


def tracking_errors(
    position: ArrayLike, yaw: ArrayLike, ref_position: ArrayLike, ref_yaw: ArrayLike
) -> NDArray[np.float64]:
    """Errors ``reference - actual`` (N, 4): x, y, z (m) and wrapped yaw (rad)."""
    p = _as_n3("position", position)
    r = _as_n3("ref_position", ref_position)
    if r.shape != p.shape:
        raise ValueError(f"ref_position must have shape {p.shape}, got {r.shape}")
    n = p.shape[0]
    e = np.empty((n, 4))
    e[:, :3] = r - p
    e[:, 3] = wrap_angle(_as_n("ref_yaw", ref_yaw, n) - _as_n("yaw", yaw, n))
    return e


def tracking_stats(errors: ArrayLike) -> TrackingStats:
    """Statistics of tracking errors (N, 4) (x, y, z m; yaw rad, wrapped again here).

    An empty array gives NaN statistics and ``n_samples = 0``.
    """
    e = np.array(errors, dtype=float)
    if e.ndim != 2 or e.shape[1] != 4:
        raise ValueError(f"errors must have shape (N, 4), got {np.shape(errors)}")
    if not np.all(np.isfinite(e)):
        raise ValueError("errors must be finite")
    if e.shape[0] == 0:
        nan = DofStats(math.nan, math.nan, math.nan, math.nan)
        return TrackingStats(nan, nan, nan, 0)
    e[:, 3] = wrap_angle(e[:, 3])
    a = np.abs(e)
    return TrackingStats(
        mean_abs=DofStats.from_array(a.mean(axis=0)),
        rms=DofStats.from_array(np.sqrt(np.mean(e * e, axis=0))),
        max_abs=DofStats.from_array(a.max(axis=0)),
        n_samples=int(e.shape[0]),
    )


def path_length(position: ArrayLike) -> float:
    """Length of the polyline through the positions (N, 3), m."""
    p = _as_n3("position", position)
    if p.shape[0] < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))


@dataclass(frozen=True)
class RovMetrics:
    """Results of one ROV.

    Attributes
    ----------
    rov_id : str
    intended_cages : tuple of str
        Cages the plan gave this ROV.
    cages_inspected : tuple of str
        Cages whose inspection the executor completed, in order.
    coverage : tuple of (cage id, fraction) pairs
        Net coverage by this ROV's camera, fraction in [0, 1]; see :attr:`coverage_by_cage`.
    tracking : TrackingStats
    distance_m : float
        Distance travelled, m.
    time_s : float
        Simulated time, s.
    thruster_energy_wh, hotel_energy_wh : float
        Energy drawn by the thrusters / the hotel load, Wh.
    min_clearance_m : float
        Smallest signed distance of the centre to any net, m (``inf`` with no nets).
    body_radius_m : float
        Clearance below which the vehicle touches a net, m.
    docked_at : str or None
        Station the ROV docked at at the end, ``None`` when it did not dock.
    intended_station : str or None
        Station the plan ends at (``None``: any).
    final_soc_pct, min_soc_pct : float or None
        Physical battery at the end / lowest, percent (None when not known).
    image_coverage : tuple of (cage id, fraction) pairs
        Net coverage by *usable images*: seen square enough, sharp enough (the imaging camera
        of :data:`aquachat.mission.coverage.IMAGING_CAMERA`: incidence, mm per pixel, heading);
        empty when not computed.
    """

    rov_id: str
    intended_cages: tuple[str, ...]
    cages_inspected: tuple[str, ...]
    coverage: tuple[tuple[str, float], ...]
    tracking: TrackingStats
    distance_m: float
    time_s: float
    thruster_energy_wh: float
    hotel_energy_wh: float
    min_clearance_m: float
    body_radius_m: float = DEFAULT_BODY_RADIUS_M
    docked_at: str | None = None
    intended_station: str | None = None
    final_soc_pct: float | None = None
    min_soc_pct: float | None = None
    image_coverage: tuple[tuple[str, float], ...] = ()

    @property
    def energy_wh(self) -> float:
        """Total energy drawn, Wh."""
        return self.thruster_energy_wh + self.hotel_energy_wh

    @property
    def coverage_by_cage(self) -> dict[str, float]:
        """Cage id -> coverage fraction."""
        return dict(self.coverage)

    @property
    def collided(self) -> bool:
        """The vehicle came closer to a net than its body radius."""
        return self.min_clearance_m < self.body_radius_m

    @property
    def docked(self) -> bool:
        """Docked at the intended station (any station when none is intended)."""
        if self.docked_at is None:
            return False
        return self.intended_station is None or self.docked_at == self.intended_station

    def missing_cages(self, coverage_threshold: float | None = None) -> tuple[str, ...]:
        """Intended cages not inspected (or, with a threshold, covered less than it)."""
        cov = self.coverage_by_cage
        out = []
        for c in self.intended_cages:
            if c not in self.cages_inspected or (
                coverage_threshold is not None and cov.get(c, 0.0) < coverage_threshold
            ):
                out.append(c)
        return tuple(out)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (non-finite numbers become null)."""
        return {
            "rov_id": self.rov_id,
            "intended_cages": list(self.intended_cages),
            "cages_inspected": list(self.cages_inspected),
            "coverage": {c: _f(v) for c, v in self.coverage},
            "tracking": self.tracking.to_dict(),
            "distance_m": _f(self.distance_m),
            "time_s": _f(self.time_s),
            "energy_wh": _f(self.energy_wh),
            "thruster_energy_wh": _f(self.thruster_energy_wh),
            "hotel_energy_wh": _f(self.hotel_energy_wh),
            "min_clearance_m": _f(self.min_clearance_m),
            "body_radius_m": self.body_radius_m,
            "collided": self.collided,
            "docked_at": self.docked_at,
            "intended_station": self.intended_station,
            "docked": self.docked,
            "final_soc_pct": None if self.final_soc_pct is None else _f(self.final_soc_pct),
            "min_soc_pct": None if self.min_soc_pct is None else _f(self.min_soc_pct),
            "image_coverage": {c: _f(v) for c, v in self.image_coverage},
        }


def rov_metrics(
    rov_id: str,
    t: ArrayLike,
    position: ArrayLike,
    yaw: ArrayLike,
    ref_position: ArrayLike,
    ref_yaw: ArrayLike,
    thrust: ArrayLike,
    obstacles: Sequence[Cylinder],
    *,
    intended_cages: Sequence[str] = (),
    cages_inspected: Sequence[str] = (),
    coverage: Mapping[str, float] | None = None,
    docked_at: str | None = None,
    intended_station: str | None = None,
    soc_pct: ArrayLike | None = None,
    image_coverage: Mapping[str, float] | None = None,
    hotel_w: float = HOTEL_LOAD_W,
    body_radius_m: float = DEFAULT_BODY_RADIUS_M,
) -> RovMetrics:
    """Compute one ROV's metrics from its recorded arrays.

    Parameters
    ----------
    rov_id : str
    t : (N,) s, non-decreasing
    position : (N, 3) m;  yaw : (N,) rad (scenario frame)
    ref_position : (N, 3) m;  ref_yaw : (N,) rad
    thrust : (N, 6) N, actual thrust per thruster
    obstacles : sequence of Cylinder
        The *un-inflated* nets (:func:`aquachat.guidance.geometry.obstacles_from_scenario`).
    intended_cages, cages_inspected : sequences of cage ids
    coverage : mapping cage id -> fraction in [0, 1], optional
    docked_at, intended_station : str or None
    soc_pct : (N,) percent, optional
        Physical battery trace (for final/min levels).
    hotel_w : float
        Hotel load, W.
    body_radius_m : float
        Collision radius of the vehicle, m (>= 0).

    Returns
    -------
    RovMetrics
    """
    p = _as_n3("position", position)
    n = p.shape[0]
    if n == 0:
        raise ValueError(f"{rov_id}: position must hold at least one sample")
    tt = _as_n("t", t, n)
    if n > 1 and np.any(np.diff(tt) < 0):
        raise ValueError(f"{rov_id}: t must be non-decreasing")
    th = np.asarray(thrust, dtype=float)
    if th.ndim != 2 or th.shape[0] != n:
        raise ValueError(f"thrust must have shape ({n}, n_thrusters), got {np.shape(thrust)}")
    br = float(body_radius_m)
    if not math.isfinite(br) or br < 0.0:
        raise ValueError(f"body_radius_m = {body_radius_m!r} must be finite and >= 0 m")
    cov: dict[str, float] = {}
    for c, v in (coverage or {}).items():
        fv = float(v)
        if not 0.0 <= fv <= 1.0:
            raise ValueError(f"coverage[{c!r}] = {v!r} is outside the limit [0, 1]")
        cov[c] = fv
    img: dict[str, float] = {}
    for c, v in (image_coverage or {}).items():
        fv = float(v)
        if not 0.0 <= fv <= 1.0:
            raise ValueError(f"image_coverage[{c!r}] = {v!r} is outside the limit [0, 1]")
        img[c] = fv
    errors = tracking_errors(p, yaw, ref_position, ref_yaw)
    pw = thruster_power(th).sum(axis=1)
    e_thr = float(energy_trace(tt, pw, 0.0)[-1])
    e_hot = float(energy_trace(tt, np.zeros(n), hotel_w)[-1])
    final_soc = min_soc = None
    if soc_pct is not None:
        s = _as_n("soc_pct", soc_pct, n)
        final_soc, min_soc = float(s[-1]), float(s.min())
    clearance = float(point_clearance(p, list(obstacles)).min())
    return RovMetrics(
        rov_id=rov_id,
        intended_cages=tuple(intended_cages),
        cages_inspected=tuple(cages_inspected),
        coverage=tuple(cov.items()),
        image_coverage=tuple(img.items()),
        tracking=tracking_stats(errors),
        distance_m=path_length(p),
        time_s=float(tt[-1] - tt[0]),
        thruster_energy_wh=e_thr,
        hotel_energy_wh=e_hot,
        min_clearance_m=clearance,
        body_radius_m=br,
        docked_at=docked_at,
        intended_station=intended_station,
        final_soc_pct=final_soc,
        min_soc_pct=min_soc,
    )


@dataclass(frozen=True)
class MissionMetrics:
    """Results of a whole mission.

    Attributes
    ----------
    rovs : tuple of RovMetrics
    coverage_threshold : float or None
        When set, an intended cage counts as inspected only if the ROV that inspected it covered
        at least this fraction of its net.
    coverage : tuple of (cage id, fraction) pairs
        Mission-level net coverage, all ROVs' cameras together (e.g. from
        :meth:`aquachat.mission.coverage.NetCoverage.merge`); empty when not computed.
    image_coverage : tuple of (cage id, fraction) pairs
        The same with usable images only (:data:`aquachat.mission.coverage.IMAGING_CAMERA`).
    """

    rovs: tuple[RovMetrics, ...]
    coverage_threshold: float | None = None
    coverage: tuple[tuple[str, float], ...] = ()
    image_coverage: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        ids = [r.rov_id for r in self.rovs]
        if len(set(ids)) != len(ids):
            raise ValueError(f"MissionMetrics.rovs must have unique ROV ids, got {ids}")
        ct = self.coverage_threshold
        if ct is not None and not 0.0 <= ct <= 1.0:
            raise ValueError(f"coverage_threshold = {ct!r} is outside the limit [0, 1]")
        for c, v in self.coverage:
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"MissionMetrics.coverage[{c!r}] = {v!r} is outside [0, 1]")

    def __getitem__(self, rov_id: str) -> RovMetrics:
        for r in self.rovs:
            if r.rov_id == rov_id:
                return r
        raise KeyError(f"no metrics for ROV {rov_id!r}")

    @property
    def failures(self) -> tuple[str, ...]:
        """Why the mission failed, one line per reason (empty when it succeeded)."""
        out: list[str] = []
        for r in self.rovs:
            if not r.docked:
                want = r.intended_station or "a docking station"
                out.append(f"{r.rov_id} did not dock at {want} (docked at {r.docked_at})")
            if r.collided:
                out.append(
                    f"{r.rov_id} collided: min clearance {r.min_clearance_m:.3f} m < body "
                    f"radius {r.body_radius_m} m"
                )
            miss = r.missing_cages(self.coverage_threshold)
            if miss:
                out.append(f"{r.rov_id} did not inspect {', '.join(miss)}")
        return tuple(out)

    @property
    def success(self) -> bool:
        """Every ROV docked, no collision, every intended cage inspected."""
        return not self.failures

    @property
    def cages_inspected(self) -> tuple[str, ...]:
        """All cages inspected by any ROV, in ROV order."""
        return tuple(c for r in self.rovs for c in r.cages_inspected)

    @property
    def min_clearance_m(self) -> float:
        """Smallest clearance of any ROV, m."""
        return min((r.min_clearance_m for r in self.rovs), default=math.inf)

    @property
    def sim_time_s(self) -> float:
        """Mission time: the longest ROV time, s."""
        return max((r.time_s for r in self.rovs), default=0.0)

    @property
    def total_distance_m(self) -> float:
        """Distance of all ROVs together, m."""
        return math.fsum(r.distance_m for r in self.rovs)

    @property
    def total_energy_wh(self) -> float:
        """Energy of all ROVs together, Wh."""
        return math.fsum(r.energy_wh for r in self.rovs)

    @property
    def n_collisions(self) -> int:
        """Number of ROVs that collided."""
        return sum(1 for r in self.rovs if r.collided)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict; holds the keys :mod:`aquachat.mission.records` requires in
        ``summary.json`` except ``wall_time_s`` (success, rovs.*.cages_inspected,
        rovs.*.docked_at, min_clearance_m, sim_time_s)."""
        return {
            "success": self.success,
            "failures": list(self.failures),
            "cages_inspected": list(self.cages_inspected),
            "min_clearance_m": _f(self.min_clearance_m),
            "sim_time_s": self.sim_time_s,
            "total_distance_m": self.total_distance_m,
            "total_energy_wh": self.total_energy_wh,
            "n_collisions": self.n_collisions,
            "coverage_threshold": self.coverage_threshold,
            "coverage": {c: _f(v) for c, v in self.coverage},
            "image_coverage": {c: _f(v) for c, v in self.image_coverage},
            "rovs": {r.rov_id: r.to_dict() for r in self.rovs},
        }
