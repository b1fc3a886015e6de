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
    "HoldingCheck",
    "HoldingFinding",
    "can_hold",
    "drag_to_hold",
    "holding_authority",
    "max_force_along",
    "preflight_holding",
    "holding_warning",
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


def preflight_holding(
    vehicles: Mapping[str, tuple[ArrayLike, ArrayLike]],
    conditions: RealisticConditions,
    params: BlueROV2Params | None = None,
) -> dict[str, dict[str, object]]:
    """Pre-flight holding check of each vehicle in realistic ``conditions`` (JSON-ready).

    The inputs come from the conditions, not from the plant a run draws: the restoring moment
    ``z_g W`` of the controller's model ``params`` (what the tilt-safe allocator bounds its
    moments with) at ``conditions.tilt_limit``; a heave load of either sign of
    ``model_error * NET_BUOYANCY_SCALE * W`` (the plant's trim band, 3.3 N at +-30 %); the
    drag times ``1 + model_error`` (the damping band); the current's surface speed
    (``conditions.water.speed``, gusts aside).

    Parameters
    ----------
    vehicles : mapping
        Vehicle id -> (K (6 x m), health (m,)).
    conditions : RealisticConditions
    params : BlueROV2Params, optional
        The controller's model (default nominal).

    Returns
    -------
    dict
        Per vehicle: ``failed_thrusters``, ``current_speed_mps``, ``margin``,
        ``heave_load_n``, ``moment_limit_nm``, ``holds`` (every horizontal direction),
        ``shortfalls`` and ``worst`` (:meth:`HoldingFinding.to_dict`); empty without a tilt
        limit (no bound to check).
    """
    if conditions.tilt_limit is None:
        return {}
    model = params or BlueROV2Params()
    speed = conditions.water.speed
    margin = 1.0 + conditions.model_error
    trim = conditions.model_error * NET_BUOYANCY_SCALE * model.weight
    out: dict[str, dict[str, object]] = {}
    for vid, (K, health) in vehicles.items():
        lo, hi = thrust_bounds(health)
        report = holding_authority(K, health, lo, hi,
                                   restoring_moment_nm=model.z_g * model.weight,
                                   tilt_limit_rad=conditions.tilt_limit, heave_load_n=trim)
        check = can_hold(report, model, speed, margin)
        out[vid] = {
            "failed_thrusters": list(report.failed_thrusters),
            "current_speed_mps": round(speed, 4),
            "margin": margin,
            "heave_load_n": round(trim, 3),
            "moment_limit_nm": round(report.moment_limit_nm, 4),
            "holds": check.holds,
            "shortfalls": [f.to_dict() for f in check.shortfalls],
            "worst": check.worst().to_dict(),
        }
    return out


def holding_warning(vehicle: str, entry: Mapping[str, object]) -> str | None:
    """The operator's warning for one :func:`preflight_holding` entry (None when it holds)."""
    if entry["holds"]:
        return None
    worst = entry["worst"]
    assert isinstance(worst, dict)
    shortfalls = entry["shortfalls"]
    assert isinstance(shortfalls, list)
    failed = entry["failed_thrusters"]
    assert isinstance(failed, list)
    thrusters = ", ".join(f"T{t}" for t in failed) or "none"
    names = ", ".join(str(f["direction"]) for f in shortfalls)
    return (f"holding authority: {vehicle} (failed thrusters {thrusters}) cannot hold station "
            f"in the {entry['current_speed_mps']:.2f} m/s current with the water on its "
            f"{worst['direction']} side: {worst['available_n']:.1f} N available within the "
            f"tilt limit vs {worst['needed_n']:.1f} N needed (drag x {entry['margin']:.2f}); "
            f"short in {len(shortfalls)} of the directions checked ({names}). The plan is "
            "flown as planned (planning with holding authority is not done yet).")
