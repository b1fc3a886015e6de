"""Holding authority: can a (possibly faulty) vehicle hold station against a current?

A plan that reaches a vehicle must be one it can fly. In a current a vehicle holding station (or
flying a helix slowly) must push against the water's drag with a steady force while its roll and
pitch stay within what the hydrostatic restoring moment holds. With the paper's ``K`` the
horizontal thrusters' forces come with roll and pitch moments (``K ~= -0.072 Y``,
``M ~= 0.072 X``); a healthy BlueROV2 cancels the roll part with its two vertical thrusters,
but with thruster 5 out (F2,5) the roll moment is tied to sway and heave
(``K = -0.072 Y - 0.111 Z``), so its sideways force is bounded by the tilt limit.

:func:`holding_authority` solves, per force direction, a linear program (``scipy.optimize.
linprog``, HiGHS): the largest steady force ``s`` (N) along a unit direction ``d`` in the body
frame with

* ``(K u)_{X,Y,Z} = s d + (0, 0, heave_load_n)`` (the other force components zero, a steady
  heave load such as net buoyancy held besides),
* ``(K u)_N = 0`` (no yaw moment),
* ``|(K u)_K|, |(K u)_M| <= restoring_moment_nm * sin(tilt_limit_rad)`` (roll and pitch moments
  the restoring moment ``z_g W`` holds at the tilt limit),
* ``lower <= u <= upper`` and ``u_i = 0`` for failed thrusters (health 0).

:func:`drag_to_hold` gives the steady damping force (N) per body axis at a relative water speed
(linear + quadratic damping of :class:`~aquachat.vehicle.params.BlueROV2Params`);
:func:`can_hold` compares the two for water from every direction of the report.

What is not modelled: the Munk moments of the added masses (zero for horizontal water on a level
vehicle, ``-(Z_wdot - Y_vdot) v_r w_r`` once it rolls), the thruster lag and the plant's
thrust-coefficient error, the tilt feedback of :class:`~aquachat.vehicle.sim.TrackingTask`
(which narrows the leaning moment from ``TILT_SOFT_FRACTION`` of the limit on, so the simulated
vehicle holds a little less than this bound). A direction that fails here cannot be held; one
that passes is necessary, not sufficient.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aquachat.vehicle.params import NET_BUOYANCY_SCALE, BlueROV2Params
from aquachat.vehicle.thruster_config import check_health, thrust_bounds

if TYPE_CHECKING:
    from collections.abc import Mapping

    from aquachat.vehicle.conditions import RealisticConditions

__all__ = [
    "AuthorityReport",
    "DirectionAuthority",
    "HelixHolding",
    "authority_report",
    "HoldingCheck",
    "HoldingFinding",
    "can_hold",
    "drag_to_hold",
    "facing_speed_limit",
    "helix_holding",
    "holding_authority",
    "holding_reason",
    "max_force_along",
    "preflight_holding",
    "holding_warning",
    "transit_holding",
    "transit_speed_limit",
]

FloatArray = NDArray[np.float64]

#: Rows of K: forces X, Y, Z, moments K (roll), M (pitch), N (yaw).
_FORCE_ROWS = (0, 1, 2)
_ROLL, _PITCH, _YAW = 3, 4, 5


@dataclass(frozen=True)
class DirectionAuthority:
    """The largest steady force along one body direction.

    Attributes
    ----------
    name : str
        ``"surge+"``, ``"sway+"``, ``"surge-"``, ``"sway-"``, ``"<deg> deg"`` (horizontal, angle
        from body +x towards +y) or ``"heave up"`` / ``"heave down"``.
    direction : tuple of 3 float
        Unit force direction in the body frame (x forward, y starboard, z down).
    available_n : float
        Largest force along ``direction``, N (0 when even the heave load cannot be held).
    thrust_n : tuple of float
        The LP's thrusts, N, one per thruster (failed ones exactly 0).
    feasible : bool
        False when no thrust holds the constraints even at zero force.
    """

    name: str
    direction: tuple[float, float, float]
    available_n: float
    thrust_n: tuple[float, ...]
    feasible: bool

    @property
    def horizontal(self) -> bool:
        """True for a direction in the body x-y plane."""
        return self.direction[2] == 0.0


@dataclass(frozen=True)
class AuthorityReport:
    """:func:`holding_authority`'s result: per direction the available force, and the problem
    (so :func:`can_hold` can ask for other directions).

    Attributes
    ----------
    directions : tuple of DirectionAuthority
    K : ndarray (6, m)
    lower, upper : ndarray (m,)
        Thrust bounds used, N (failed thrusters 0).
    failed_thrusters : tuple of int
        1-based numbers of the thrusters with health 0.
    moment_limit_nm : float
        Roll and pitch moment bound, N m (``restoring_moment_nm * sin(tilt_limit_rad)``).
    heave_load_n : float
        Size of the steady heave force of either sign held besides (body z, N).
    """

    directions: tuple[DirectionAuthority, ...]
    K: FloatArray
    lower: FloatArray
    upper: FloatArray
    failed_thrusters: tuple[int, ...]
    moment_limit_nm: float
    heave_load_n: float

    def by_name(self, name: str) -> DirectionAuthority:
        """The entry called ``name`` (KeyError if none)."""
        for d in self.directions:
            if d.name == name:
                return d
        raise KeyError(name)

    def along(self, direction: ArrayLike) -> DirectionAuthority:
        """The largest force along any body ``direction`` (3-vector, normalised here)."""
        return _worst_load(self.K, self.lower, self.upper, direction, self.moment_limit_nm,
                           self.heave_load_n, "")


def _direction_name(angle_rad: float) -> str:
    deg = math.degrees(angle_rad) % 360.0
    named = {0.0: "surge+", 90.0: "sway+", 180.0: "surge-", 270.0: "sway-"}
    for k, v in named.items():
        if abs(deg - k) < 1e-9:
            return v
    return f"{deg:.1f} deg"


def max_force_along(
    K: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike,
    direction: ArrayLike,
    *,
    moment_limit_nm: float,
    heave_load_n: float = 0.0,
    name: str = "",
) -> DirectionAuthority:
    """The LP of the module docstring for one body ``direction`` (normalised here).

    Parameters
    ----------
    K : array_like (6, m)
        Thruster configuration matrix (rows X, Y, Z, K, M, N; N and N m per N of thrust).
    lower, upper : array_like (m,)
        Thrust bounds, N (a failed thruster 0 and 0).
    direction : array_like (3,)
        Force direction, body frame.
    moment_limit_nm : float
        Bound on |roll| and |pitch| moment, N m (>= 0).
    heave_load_n : float
        Steady body-z force produced besides, N.
    name : str
        Label of the entry.
    """
    from scipy.optimize import linprog

    A = np.asarray(K, dtype=np.float64)
    m = A.shape[1]
    d = np.asarray(direction, dtype=np.float64).reshape(3)
    norm = float(np.linalg.norm(d))
    if not norm > 0.0:
        raise ValueError(f"direction must be non-zero, got {d.tolist()}")
    d = d / norm
    # variables: u (m), s; maximise s
    c = np.zeros(m + 1)
    c[-1] = -1.0
    a_eq = np.zeros((4, m + 1))
    b_eq = np.zeros(4)
    for k, row in enumerate(_FORCE_ROWS):
        a_eq[k, :m] = A[row]
        a_eq[k, m] = -d[k]
    b_eq[2] = heave_load_n
    a_eq[3, :m] = A[_YAW]
    a_ub = np.zeros((4, m + 1))
    a_ub[0, :m], a_ub[1, :m] = A[_ROLL], -A[_ROLL]
    a_ub[2, :m], a_ub[3, :m] = A[_PITCH], -A[_PITCH]
    b_ub = np.full(4, float(moment_limit_nm))
    lo = np.asarray(lower, dtype=np.float64)
    hi = np.asarray(upper, dtype=np.float64)
    bounds = [(float(a), float(b)) for a, b in zip(lo, hi, strict=True)] + [(0.0, None)]
    res = linprog(c, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=b_eq, bounds=bounds, method="highs")
    dvec = (float(d[0]), float(d[1]), float(d[2]))
    if res.status != 0:
        return DirectionAuthority(name, dvec, 0.0, tuple(0.0 for _ in range(m)), False)
    u = np.where(hi - lo == 0.0, 0.0, res.x[:m])
    return DirectionAuthority(name, dvec, float(res.x[-1]), tuple(float(v) for v in u), True)


def _worst_load(K: ArrayLike, lower: ArrayLike, upper: ArrayLike, direction: ArrayLike,
                mlim: float, heave_load_n: float, name: str) -> DirectionAuthority:
    """:func:`max_force_along` with the heave load of either sign: the smaller force."""
    loads = (0.0,) if heave_load_n == 0.0 else (abs(heave_load_n), -abs(heave_load_n))
    found = [max_force_along(K, lower, upper, direction, moment_limit_nm=mlim,
                             heave_load_n=h, name=name) for h in loads]
    return min(found, key=lambda e: (e.feasible, e.available_n))


def holding_authority(
    K: ArrayLike,
    health: ArrayLike,
    lower: ArrayLike,
    upper: ArrayLike,
    *,
    restoring_moment_nm: float,
    tilt_limit_rad: float,
    directions: int = 16,
    heave_load_n: float = 0.0,
) -> AuthorityReport:
    """Largest steady force per direction within thrust and tilt limits (module docstring).

    Parameters
    ----------
    K : array_like (6, m)
        Thruster configuration matrix, rows X, Y, Z, K, M, N (N, N m per N of thrust).
    health : array_like (m,)
        Health factors in [0, 1]; a thruster with 0 is held at 0 N whatever its bounds.
    lower, upper : array_like (m,)
        Thrust bounds, N (e.g. :func:`~aquachat.vehicle.thruster_config.thrust_bounds` of the
        health).
    restoring_moment_nm : float
        ``z_g W``, N m: the righting moment per unit sine of tilt (> 0).
    tilt_limit_rad : float
        Largest steady roll or pitch, rad, in (0, pi/2).
    directions : int
        Number of horizontal directions, evenly spaced from body +x (surge+) towards +y (a
        multiple of 4 gives surge+/sway+/surge-/sway- exactly); heave up and down are added.
    heave_load_n : float
        Size of a steady body-z force (N) of unknown sign the thrusters produce besides, e.g.
        ``|W - B|`` of a vehicle off trim; it costs roll authority when a vertical thruster is
        out. Applied to the horizontal directions only, both signs solved, the smaller force
        kept.

    Returns
    -------
    AuthorityReport
    """
    A = np.asarray(K, dtype=np.float64)
    if A.ndim != 2 or A.shape[0] != 6:
        raise ValueError(f"K must be 6 x m, got shape {A.shape}")
    m = A.shape[1]
    h = check_health(health, m)
    lo = np.asarray(lower, dtype=np.float64).reshape(m).copy()
    hi = np.asarray(upper, dtype=np.float64).reshape(m).copy()
    if np.any(lo > hi):
        raise ValueError(f"lower must be <= upper, got {lo.tolist()} and {hi.tolist()}")
    lo[h == 0.0] = 0.0
    hi[h == 0.0] = 0.0
    if not (restoring_moment_nm > 0.0 and 0.0 < tilt_limit_rad < math.pi / 2):
        raise ValueError(f"need restoring_moment_nm > 0 and 0 < tilt_limit_rad < pi/2, got "
                         f"{restoring_moment_nm!r}, {tilt_limit_rad!r}")
    if not (isinstance(directions, int) and directions >= 1):
        raise ValueError(f"directions = {directions!r} must be an integer >= 1")
    mlim = float(restoring_moment_nm) * math.sin(tilt_limit_rad)
    entries = []
    for k in range(directions):
        a = 2.0 * math.pi * k / directions
        entries.append(_worst_load(A, lo, hi, (math.cos(a), math.sin(a), 0.0), mlim,
                                   heave_load_n, _direction_name(a)))
    for name, dz in (("heave up", -1.0), ("heave down", 1.0)):
        entries.append(max_force_along(A, lo, hi, (0.0, 0.0, dz), moment_limit_nm=mlim,
                                       name=name))
    failed = tuple(i + 1 for i in range(m) if h[i] == 0.0)
    return AuthorityReport(tuple(entries), A.copy(), lo, hi, failed, mlim, float(heave_load_n))


def drag_to_hold(params: BlueROV2Params, speed_mps: float | ArrayLike) -> FloatArray:
    """Steady damping force magnitude (N) per body axis (surge, sway, heave) at a relative water
    speed along that axis: ``(|X_u| + |X_u|u|| v) v``, ... with ``params``' damping.

    Parameters
    ----------
    params : BlueROV2Params
    speed_mps : float or array_like (3,)
        Relative water speed, m/s: one speed for every axis, or one per axis (signed: the force
        keeps the sign).

    Returns
    -------
    ndarray (3,)
        N.
    """
    v = np.broadcast_to(np.asarray(speed_mps, dtype=np.float64), (3,))
    lin = -np.asarray(params.linear_damping[:3], dtype=np.float64)
    quad = -np.asarray(params.quadratic_damping[:3], dtype=np.float64)
    return (lin + quad * np.abs(v)) * v


@dataclass(frozen=True)
class HoldingFinding:
    """One water direction of :func:`can_hold`.

    Attributes
    ----------
    direction : str
        Name of the report's direction the thrust must point in (water from the opposite side).
    thrust_direction : tuple of 3 float
        Unit direction of the needed force, body frame (the drag is not parallel to the water
        for unequal damping).
    available_n, needed_n : float
        Largest force along ``thrust_direction`` and ``margin`` times the drag, N.
    holds : bool
    """

    direction: str
    thrust_direction: tuple[float, float, float]
    available_n: float
    needed_n: float
    holds: bool

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form."""
        return {"direction": self.direction, "available_n": round(self.available_n, 3),
                "needed_n": round(self.needed_n, 3), "holds": self.holds}


@dataclass(frozen=True)
class HoldingCheck:
    """:func:`can_hold`'s result: per horizontal direction available vs needed force.

    Attributes
    ----------
    current_speed_mps, margin : float
    findings : tuple of HoldingFinding
    """

    current_speed_mps: float
    margin: float
    findings: tuple[HoldingFinding, ...]

    @property
    def holds(self) -> bool:
        """True when every direction holds."""
        return all(f.holds for f in self.findings)

    @property
    def shortfalls(self) -> tuple[HoldingFinding, ...]:
        """The directions that do not hold."""
        return tuple(f for f in self.findings if not f.holds)

    def worst(self) -> HoldingFinding:
        """The direction with the smallest ratio available / needed."""
        return min(self.findings,
                   key=lambda f: f.available_n / f.needed_n if f.needed_n > 0 else np.inf)


def can_hold(
    report: AuthorityReport,
    params: BlueROV2Params,
    current_speed_mps: float,
    margin: float = 1.0,
) -> HoldingCheck:
    """Whether the vehicle of ``report`` holds station in water of ``current_speed_mps`` coming
    from each of the report's horizontal directions.

    For the direction at angle ``a`` the water moves along ``-(cos a, sin a)`` relative to the
    body, the drag is :func:`drag_to_hold` per axis, and the thrust must point along the drag's
    opposite; its size is compared with the largest force along that exact direction
    (:meth:`AuthorityReport.along`).

    Parameters
    ----------
    report : AuthorityReport
    params : BlueROV2Params
        Damping of the vehicle.
    current_speed_mps : float
        Relative water speed, m/s (>= 0).
    margin : float
        Factor on the drag (>= 1 for damping uncertainty, e.g. 1.3 for +-30 %).
    """
    if not (current_speed_mps >= 0.0 and margin > 0.0):
        raise ValueError(f"need current_speed_mps >= 0 and margin > 0, got "
                         f"{current_speed_mps!r}, {margin!r}")
    findings = []
    for entry in report.directions:
        if not entry.horizontal:
            continue
        v = float(current_speed_mps) * np.array(entry.direction)
        force = drag_to_hold(params, v)
        force[2] = 0.0
        needed = float(margin) * float(np.linalg.norm(force))
        if needed == 0.0:
            findings.append(HoldingFinding(entry.name, entry.direction, entry.available_n, 0.0,
                                           entry.feasible))
            continue
        along = report.along(force)
        findings.append(HoldingFinding(entry.name, along.direction, along.available_n, needed,
                                       along.feasible and along.available_n >= needed))
    return HoldingCheck(float(current_speed_mps), float(margin), tuple(findings))


def _body_thrust(params: BlueROV2Params, relative_xy: FloatArray, yaw: float,
                 margin: float) -> FloatArray:
    """Thrust (N, body frame) that holds a vehicle with scenario yaw ``yaw`` (rad) moving
    through the water at ``relative_xy`` (m/s, scenario frame): ``margin`` times
    :func:`drag_to_hold` of the body components (forward ``(cos, sin)``, starboard
    ``(sin, -cos)``)."""
    c, s = math.cos(yaw), math.sin(yaw)
    u = c * relative_xy[0] + s * relative_xy[1]
    v = s * relative_xy[0] - c * relative_xy[1]
    return float(margin) * drag_to_hold(params, np.array([u, v, 0.0]))


@dataclass(frozen=True)
class HelixHolding:
    """:func:`helix_holding`'s verdict: the worst point of the inspection circle.

    Attributes
    ----------
    current_speed_mps, helix_speed_mps : float
        Water speed and speed along the helix, m/s.
    heading_tolerance_rad : float
        Largest heading offset from the net normal tried, rad.
    margin : float
        Factor on the drag.
    azimuth_rad : float
        Polar angle (scenario frame, from +x) of the worst point of the circle, rad.
    heading_offset_rad : float
        The best heading offset from the net normal there, rad.
    available_n, needed_n : float
        Largest force along the needed thrust and the needed thrust there, N.
    holds : bool
        The needed thrust is available at every point of the circle with some heading within
        the tolerance.
    """

    current_speed_mps: float
    helix_speed_mps: float
    heading_tolerance_rad: float
    margin: float
    azimuth_rad: float
    heading_offset_rad: float
    available_n: float
    needed_n: float
    holds: bool

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form (angles in degrees)."""
        return {"holds": self.holds, "helix_speed_mps": round(self.helix_speed_mps, 4),
                "current_speed_mps": round(self.current_speed_mps, 4),
                "heading_tolerance_deg": round(math.degrees(self.heading_tolerance_rad), 3),
                "margin": self.margin,
                "worst_azimuth_deg": round(math.degrees(self.azimuth_rad) % 360.0, 3),
                "heading_offset_deg": round(math.degrees(self.heading_offset_rad), 3),
                "available_n": round(self.available_n, 3), "needed_n": round(self.needed_n, 3)}


def helix_holding(
    report: AuthorityReport,
    params: BlueROV2Params,
    water_velocity: ArrayLike,
    helix_speed_mps: float,
    heading_tolerance_rad: float,
    margin: float = 1.0,
    *,
    azimuths: int = 24,
    headings: int = 11,
    ccw: bool = True,
) -> HelixHolding:
    """Whether the vehicle of ``report`` holds an inspection helix in a uniform current.

    At each of ``azimuths`` points of the circle (polar angle ``theta`` from +x) the vehicle
    moves at ``helix_speed_mps`` along the circle's tangent (counter-clockwise seen from above
    when ``ccw``; the helix's vertical speed, 0.007 m/s for the paper's helix, is neglected),
    so it moves through the water at ``v_ground - water``. Its heading may be the net normal
    ``theta + pi`` (the helix's reference) or off it by up to ``heading_tolerance_rad`` (e.g.
    the image metric's axis-incidence limit), tried at ``headings`` evenly spaced offsets; the
    best offset is the one with the largest ratio of available (:meth:`AuthorityReport.along`)
    to needed thrust (``margin`` times :func:`drag_to_hold` of the body components). The
    verdict is the worst point's best offset. The helix's radius does not enter (the
    centripetal force, ``m v^2 / r`` = 0.3 N at 0.25 m/s on 3 m, is neglected too).

    Parameters
    ----------
    report : AuthorityReport
    params : BlueROV2Params
        Damping of the vehicle.
    water_velocity : array_like (2,) or (3,)
        Current, scenario frame (x east, y north), m/s; only x and y are used.
    helix_speed_mps : float
        Speed along the helix, m/s (>= 0).
    heading_tolerance_rad : float
        Largest heading offset from the net normal, rad, in [0, pi/2).
    margin : float
        Factor on the drag (> 0).
    azimuths, headings : int
        Grid sizes (>= 1).
    ccw : bool
        Direction around the cage.

    Returns
    -------
    HelixHolding
    """
    wv = np.asarray(water_velocity, dtype=np.float64).reshape(-1)
    if wv.shape[0] not in (2, 3) or not np.all(np.isfinite(wv)):
        raise ValueError(f"water_velocity must be 2 or 3 finite numbers, got {wv.tolist()}")
    if not (helix_speed_mps >= 0.0 and 0.0 <= heading_tolerance_rad < math.pi / 2
            and margin > 0.0):
        raise ValueError(f"need helix_speed_mps >= 0, 0 <= heading_tolerance_rad < pi/2 and "
                         f"margin > 0, got {helix_speed_mps!r}, {heading_tolerance_rad!r}, "
                         f"{margin!r}")
    if not (isinstance(azimuths, int) and azimuths >= 1
            and isinstance(headings, int) and headings >= 1):
        raise ValueError(f"azimuths and headings must be integers >= 1, got {azimuths!r}, "
                         f"{headings!r}")
    water = wv[:2]
    offsets = (np.zeros(1) if headings == 1 or heading_tolerance_rad == 0.0
               else np.linspace(-heading_tolerance_rad, heading_tolerance_rad, headings))
    offsets = offsets[np.argsort(np.abs(offsets), kind="stable")]  # the normal first
    sense = 1.0 if ccw else -1.0
    worst: tuple[float, float, float, float, float] | None = None  # ratio, theta, off, av, ne
    for k in range(azimuths):
        theta = 2.0 * math.pi * k / azimuths
        tangent = sense * np.array([-math.sin(theta), math.cos(theta)])
        relative = float(helix_speed_mps) * tangent - water
        best: tuple[float, float, float, float] | None = None  # ratio, offset, avail, need
        for off in offsets:
            force = _body_thrust(params, relative, theta + math.pi + float(off), margin)
            need = float(np.linalg.norm(force))
            if need == 0.0:
                entry = (math.inf, float(off), math.inf, 0.0)
            else:
                along = report.along(force)
                avail = along.available_n if along.feasible else 0.0
                entry = (avail / need, float(off), avail, need)
            if best is None or entry[0] > best[0]:
                best = entry
        assert best is not None
        if worst is None or best[0] < worst[0]:
            worst = (best[0], theta, best[1], best[2], best[3])
    assert worst is not None
    ratio, theta, off, avail, need = worst
    return HelixHolding(float(np.linalg.norm(water)), float(helix_speed_mps),
                        float(heading_tolerance_rad), float(margin), theta, off,
                        avail, need, ratio >= 1.0)


def facing_speed_limit(report: AuthorityReport, params: BlueROV2Params,
                       margin: float = 1.0, *,
                       restoring_moment_nm: float | None = None) -> float:
    """Largest speed through the water (m/s) the vehicle of ``report`` holds facing along it
    (nose into the relative water, the drag on surge alone).

    Without ``restoring_moment_nm``: the root of ``margin (|X_u| v + |X_|u|u|| v^2) =
    F_surge+`` with ``F_surge+`` the report's surge+ force (0 when surge+ is infeasible).

    With it, the pitch the surge force costs is counted too: the paper's ``K`` ties the pitch
    moment to surge (``M = 0.072 X`` for any mix of thrusters 1-4; the ratio is read from the
    surge+ solution's thrusts), so holding ``X`` pitches the body to ``theta = asin(M / z_g
    W)``, the water then crosses it at ``w_r = v sin(theta)`` and the thrusters must also hold
    ``margin`` times that heave drag (besides the report's heave load, both signs). With
    thruster 5 out that heave thrust rolls the vehicle (``K = -0.072 Y - 0.111 Z``), so this
    is what binds: for thrusters 2 and 5 failed, 0.3 m/s of trim band and the 0.45 rad tilt
    limit the speed drops from 0.49 to about 0.37 m/s. The largest ``v`` whose surge drag
    the LP (:func:`max_force_along` with that heave load) still holds, by bisection to 1e-4
    m/s. The Munk pitch moment (``(Z_wdot - X_udot) u_r w_r``, 0.07 N m at 0.3 m/s) is not
    counted.

    Parameters
    ----------
    report : AuthorityReport
        Must hold a ``"surge+"`` entry (any ``directions`` that is a multiple of 4).
    params : BlueROV2Params
    margin : float
        Factor on the drag (> 0).
    restoring_moment_nm : float, optional
        ``z_g W`` (N m, > 0): count the pitch-induced heave drag.
    """
    if not margin > 0.0:
        raise ValueError(f"margin must be > 0, got {margin!r}")
    entry = report.by_name("surge+")
    force = entry.available_n / float(margin) if entry.feasible else 0.0
    lin = -float(params.linear_damping[0])
    quad = -float(params.quadratic_damping[0])
    if quad == 0.0:
        plain = force / lin if lin > 0.0 else math.inf
    else:
        plain = (-lin + math.sqrt(lin * lin + 4.0 * quad * force)) / (2.0 * quad)
    if restoring_moment_nm is None or not entry.feasible or not math.isfinite(plain):
        return plain
    if not restoring_moment_nm > 0.0:
        raise ValueError(f"restoring_moment_nm must be > 0, got {restoring_moment_nm!r}")
    u = np.asarray(entry.thrust_n, dtype=np.float64)
    surge = float(report.K[0] @ u)
    arm = abs(float(report.K[_PITCH] @ u) / surge) if surge > 0.0 else 0.0

    def holds(v: float) -> bool:
        need = float(margin) * float(drag_to_hold(params, v)[0])
        tilt = math.asin(min(1.0, arm * need / float(restoring_moment_nm)))
        heave = float(margin) * float(drag_to_hold(params, v * math.sin(tilt))[2])
        found = _worst_load(report.K, report.lower, report.upper, (1.0, 0.0, 0.0),
                            report.moment_limit_nm, report.heave_load_n + heave, "")
        return found.feasible and found.available_n >= need

    lo, hi = 0.0, plain
    if holds(hi):
        return hi
    while hi - lo > 1e-4:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if holds(mid) else (lo, mid)
    return lo


def transit_speed_limit(direction: ArrayLike, water_velocity: ArrayLike,
                        relative_limit_mps: float, speed_mps: float) -> float | None:
    """Largest ground speed ``s`` in ``(0, speed_mps]`` along the horizontal ``direction`` with
    ``|s u - water| <= relative_limit_mps`` (the vehicle's speed through the water within what
    it holds, e.g. :func:`facing_speed_limit`); None when no such speed exists.

    Parameters
    ----------
    direction : array_like (2,) or (3,)
        Direction of travel, scenario frame (only x, y used; a vertical direction gives the
        speed when the water alone can be held, else None).
    water_velocity : array_like (2,) or (3,)
        Current, scenario frame, m/s (only x, y used).
    relative_limit_mps, speed_mps : float
        m/s (>= 0, > 0).
    """
    if not (relative_limit_mps >= 0.0 and speed_mps > 0.0):
        raise ValueError(f"need relative_limit_mps >= 0 and speed_mps > 0, got "
                         f"{relative_limit_mps!r}, {speed_mps!r}")
    d = np.asarray(direction, dtype=np.float64).reshape(-1)[:2]
    c = np.asarray(water_velocity, dtype=np.float64).reshape(-1)[:2]
    n = float(np.linalg.norm(d))
    c2 = float(c @ c)
    lim2 = float(relative_limit_mps) ** 2
    if n == 0.0:
        return float(speed_mps) if c2 <= lim2 else None
    b = float(d @ c) / n
    disc = b * b - c2 + lim2
    if disc < 0.0:
        return None
    hi, lo = b + math.sqrt(disc), b - math.sqrt(disc)
    if hi <= 1e-9 or lo > speed_mps:
        return None
    return min(hi, float(speed_mps))


def preflight_holding(
    vehicles: Mapping[str, tuple[ArrayLike, ArrayLike]],
    conditions: RealisticConditions,
    params: BlueROV2Params | None = None,
    *,
    helix_speed_mps: float | None = None,
    heading_tolerance_rad: float = 0.0,
    ccw: bool = True,
) -> dict[str, dict[str, object]]:
    """Pre-flight holding check of each vehicle in realistic ``conditions`` (JSON-ready).

    The inputs come from the conditions, not from the plant a run draws: the restoring moment
    ``z_g W`` of the controller's model ``params`` (what the tilt-safe allocator bounds its
    moments with) at ``conditions.tilt_limit``; a heave load of either sign of
    ``model_error * NET_BUOYANCY_SCALE * W`` (the plant's trim band, 3.3 N at +-30 %); the
    drag times ``1 + model_error`` (the damping band); the current's surface speed
    (``conditions.water.speed``, gusts aside; the depth profile only slows it).

    Parameters
    ----------
    vehicles : mapping
        Vehicle id -> (K (6 x m), health (m,)).
    conditions : RealisticConditions
    params : BlueROV2Params, optional
        The controller's model (default nominal).
    helix_speed_mps : float, optional
        Speed along the inspection helix, m/s: with it each entry also has ``helix``
        (:meth:`HelixHolding.to_dict` of :func:`helix_holding` in the surface current) and
        ``helix_holds``.
    heading_tolerance_rad : float
        The helix heading's allowed offset from the net normal, rad.
    ccw : bool
        Direction of the helix around the cage.

    Returns
    -------
    dict
        Per vehicle: ``failed_thrusters``, ``current_speed_mps``, ``margin``,
        ``heave_load_n``, ``moment_limit_nm``, ``holds`` (station in water from every
        horizontal direction), ``shortfalls`` and ``worst`` (:meth:`HoldingFinding.to_dict`),
        ``facing_speed_limit_mps`` (:func:`facing_speed_limit` with the pitch-induced heave
        drag), and the helix keys above; empty without a tilt limit (no bound to check).
    """
    if conditions.tilt_limit is None:
        return {}
    model = params or BlueROV2Params()
    speed = conditions.water.speed
    margin = 1.0 + conditions.model_error
    trim = conditions.model_error * NET_BUOYANCY_SCALE * model.weight
    out: dict[str, dict[str, object]] = {}
    for vid, (K, health) in vehicles.items():
        report = _cached_report(_key(K), _key(health), model.z_g * model.weight,
                                float(conditions.tilt_limit), trim)
        check = can_hold(report, model, speed, margin)
        entry: dict[str, object] = {
            "failed_thrusters": list(report.failed_thrusters),
            "current_speed_mps": round(speed, 4),
            "margin": margin,
            "heave_load_n": round(trim, 3),
            "moment_limit_nm": round(report.moment_limit_nm, 4),
            "holds": check.holds,
            "shortfalls": [f.to_dict() for f in check.shortfalls],
            "worst": check.worst().to_dict(),
            "facing_speed_limit_mps": round(_cached_facing(
                _key(K), _key(health), model.z_g * model.weight, float(conditions.tilt_limit),
                trim, model, margin), 4),
        }
        if helix_speed_mps is not None:
            helix = _cached_helix(_key(K), _key(health), model.z_g * model.weight,
                                  float(conditions.tilt_limit), trim, model,
                                  tuple(float(v) for v in conditions.water.velocity),
                                  float(helix_speed_mps), float(heading_tolerance_rad),
                                  margin, bool(ccw))
            entry["helix"] = helix.to_dict()
            entry["helix_holds"] = helix.holds
        out[vid] = entry
    return out


def _key(a: ArrayLike) -> tuple[tuple[float, ...], ...]:
    """A hashable copy of a 1-D or 2-D array (cache key)."""
    arr = np.atleast_2d(np.asarray(a, dtype=np.float64))
    return tuple(tuple(float(v) for v in row) for row in arr)


@functools.lru_cache(maxsize=64)
def _cached_report(K: tuple[tuple[float, ...], ...], health: tuple[tuple[float, ...], ...],
                   restoring_moment_nm: float, tilt_limit_rad: float,
                   heave_load_n: float) -> AuthorityReport:
    """:func:`holding_authority` with the health's thrust bounds, cached per input (the
    pre-flight check, the planner's restriction and the executor ask for the same vehicle)."""
    h = np.asarray(health[0], dtype=np.float64)
    lo, hi = thrust_bounds(h)
    return holding_authority(np.asarray(K), h, lo, hi, restoring_moment_nm=restoring_moment_nm,
                             tilt_limit_rad=tilt_limit_rad, heave_load_n=heave_load_n)


@functools.lru_cache(maxsize=64)
def _cached_helix(K: tuple[tuple[float, ...], ...], health: tuple[tuple[float, ...], ...],
                  restoring_moment_nm: float, tilt_limit_rad: float, heave_load_n: float,
                  params: BlueROV2Params, water: tuple[float, ...], helix_speed_mps: float,
                  heading_tolerance_rad: float, margin: float, ccw: bool) -> HelixHolding:
    """:func:`helix_holding` of :func:`_cached_report`'s report, cached per input (about 1 s
    of LPs per vehicle)."""
    report = _cached_report(K, health, restoring_moment_nm, tilt_limit_rad, heave_load_n)
    return helix_holding(report, params, water, helix_speed_mps, heading_tolerance_rad,
                         margin, ccw=ccw)


@functools.lru_cache(maxsize=64)
def _cached_facing(K: tuple[tuple[float, ...], ...], health: tuple[tuple[float, ...], ...],
                   restoring_moment_nm: float, tilt_limit_rad: float, heave_load_n: float,
                   params: BlueROV2Params, margin: float) -> float:
    """:func:`facing_speed_limit` with the pitch-induced heave drag, cached per input."""
    report = _cached_report(K, health, restoring_moment_nm, tilt_limit_rad, heave_load_n)
    return facing_speed_limit(report, params, margin, restoring_moment_nm=restoring_moment_nm)


def authority_report(K: ArrayLike, health: ArrayLike, conditions: RealisticConditions,
                     params: BlueROV2Params | None = None) -> AuthorityReport | None:
    """The :func:`holding_authority` report :func:`preflight_holding` uses for one vehicle
    (None without a tilt limit), cached per input."""
    if conditions.tilt_limit is None:
        return None
    model = params or BlueROV2Params()
    trim = conditions.model_error * NET_BUOYANCY_SCALE * model.weight
    return _cached_report(_key(K), _key(health), model.z_g * model.weight,
                          float(conditions.tilt_limit), trim)


def transit_holding(K: ArrayLike, health: ArrayLike, conditions: RealisticConditions,
                    params: BlueROV2Params | None = None) -> float | None:
    """How a vehicle flies its transits in ``conditions``' declared water.

    None when it holds station in the surface current from every horizontal direction
    (:func:`can_hold` with :func:`preflight_holding`'s margin and heave load, or no tilt limit
    to check): it faces along its path. Otherwise the largest speed through the water it
    holds nose first (:func:`facing_speed_limit` with the pitch-induced heave drag, m/s): its
    transits are flown nose into the relative water
    (:class:`~aquachat.guidance.trajectory.WaterHeadingTrajectory`) at a ground speed that
    keeps the speed through the water within it (:func:`transit_speed_limit`).

    Parameters
    ----------
    K : array_like (6, m)
    health : array_like (m,)
        The operator's health estimate.
    conditions : RealisticConditions
    params : BlueROV2Params, optional
        The controller's model (default nominal).
    """
    model = params or BlueROV2Params()
    report = authority_report(K, health, conditions, model)
    if report is None:
        return None
    margin = 1.0 + conditions.model_error
    if can_hold(report, model, conditions.water.speed, margin).holds:
        return None
    trim = conditions.model_error * NET_BUOYANCY_SCALE * model.weight
    assert conditions.tilt_limit is not None
    return _cached_facing(_key(K), _key(health), model.z_g * model.weight,
                          float(conditions.tilt_limit), trim, model, margin)


def _thrusters(entry: Mapping[str, object]) -> str:
    failed = entry["failed_thrusters"]
    assert isinstance(failed, list)
    return ", ".join(f"T{t}" for t in failed) or "none"


def holding_warning(vehicle: str, entry: Mapping[str, object]) -> str | None:
    """The operator's warning for one :func:`preflight_holding` entry (None when it holds
    station from every direction)."""
    if entry["holds"]:
        return None
    worst = entry["worst"]
    assert isinstance(worst, dict)
    shortfalls = entry["shortfalls"]
    assert isinstance(shortfalls, list)
    names = ", ".join(str(f["direction"]) for f in shortfalls)
    return (f"holding authority: {vehicle} (failed thrusters {_thrusters(entry)}) cannot hold "
            f"station in the {entry['current_speed_mps']:.2f} m/s current with the water on "
            f"its {worst['direction']} side: {worst['available_n']:.1f} N available within "
            f"the tilt limit vs {worst['needed_n']:.1f} N needed (drag x "
            f"{entry['margin']:.2f}); short in {len(shortfalls)} of the directions checked "
            f"({names}). Its transits are flown nose into the water, at most "
            f"{entry['facing_speed_limit_mps']:.2f} m/s through it.")


def holding_reason(vehicle: str, entry: Mapping[str, object]) -> str | None:
    """Why a vehicle gets no inspections (None when ``entry`` has no helix check or the
    helix holds): named vehicle, force available vs needed, current, helix speed and the
    heading tolerance tried."""
    helix = entry.get("helix")
    if not isinstance(helix, dict) or helix["holds"]:
        return None
    return (f"{vehicle} (failed thrusters {_thrusters(entry)}) cannot hold the inspection "
            f"helix in the {helix['current_speed_mps']:.2f} m/s current: at its worst point "
            f"(azimuth {helix['worst_azimuth_deg']:.0f} deg) the best heading within "
            f"+-{helix['heading_tolerance_deg']:.0f} deg of the net normal gives "
            f"{helix['available_n']:.1f} N within the tilt limit vs {helix['needed_n']:.1f} N "
            f"needed (drag at {helix['helix_speed_mps']:.2f} m/s along the helix x "
            f"{helix['margin']:.2f}), so it is given no inspections")
