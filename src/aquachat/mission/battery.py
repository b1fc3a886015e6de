"""Battery: physical energy model of a BlueROV2 pack beside the plan-level model (25 % per
inspection).

Physical model
--------------
Electrical power drawn from the pack is the thruster power (the T200 fit of
:func:`aquachat.vehicle.thrusters.thruster_power`, W) plus a constant *hotel load* (electronics,
camera, lights; :data:`HOTEL_LOAD_W`). Energy is the time integral of that power (Wh) and the
state of charge (SoC, percent) falls linearly with it::

    soc(t) = start_soc - 100 * E(t) / capacity_wh,   E(t) = int_0^t (P_thr + P_hotel) dt / 3600

No Peukert effect, voltage sag or temperature dependence is modelled: the pack is an ideal
energy store of ``capacity_wh``. The T200 power fit is at 16 V while the pack's nominal voltage is
14.8 V; only energy (W, Wh) is exchanged between the two, so the voltage mismatch is ignored.
SoC is **not** clamped at 0 %: a negative level means the pack would have been exhausted, which
is exactly what a user comparing with the plan should see.

Pack (:class:`BatteryPack`): Blue Robotics "Lithium-ion Battery (14.8 V, 18 Ah)", the standard
BlueROV2 pack: 4S Li-ion, 14.8 V nominal, 18 Ah, 266.4 Wh (Blue Robotics product page and
BlueROV2 technical details; the issue quotes it as 266 Wh).

Hotel load (:data:`HOTEL_LOAD_W` = 25 W) is an *assumption*, built from Blue Robotics component
figures: Raspberry Pi 4 companion computer + Navigator flight controller ~6 W, Low-Light HD USB
camera ~1 W, Fathom-X tether interface ~1 W, six Basic ESCs idling ~2 W (together ~10 W), plus
two Lumen Subsea Lights (15 W each at full brightness) at half brightness, 15 W. It is not a
measured value; pass ``hotel_w`` to use another.

Integration
-----------
:meth:`BatteryModel.step` holds the given power over the step (zero-order hold, as the thrust
command is held over a control period). :func:`soc_trace` integrates sampled power with the
trapezoidal rule (as :attr:`aquachat.vehicle.sim.SimResult.energy_wh`). Both are exact for
constant power, so zero thrust drains exactly ``hotel_w * t / 3600`` Wh.

Plan model versus physics
-------------------------
The plan model (:func:`aquachat.planning.rollout.rollout`, RULES.md section 3.5) charges a fixed
25 points per inspection and nothing for travel. :func:`compare_battery` puts, at every action
boundary, the plan-level level on arrival next to the physical SoC at the time the executor
finished that action, in a :class:`BatteryComparison` per ROV.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aquachat.planning.plan import Action, RovPlan
from aquachat.planning.rollout import Rollout, rollout
from aquachat.world.models import Scenario

__all__ = [
    "HOTEL_LOAD_W",
    "BLUEROV2_PACK",
    "BatteryPack",
    "BatteryModel",
    "BatteryCheckpoint",
    "BatteryComparison",
    "compare_battery",
    "energy_trace",
    "plan_level_soc",
    "soc_trace",
]

HOTEL_LOAD_W: float = 25.0
"""Default hotel load, W: ~10 W electronics/camera/tether + 15 W for two Lumen lights at half
brightness. An assumption from Blue Robotics component figures (see the module docstring)."""


def _finite(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} = {value!r} must be finite")
    return v


@dataclass(frozen=True)
class BatteryPack:
    """Battery pack parameters (default: the BlueROV2 14.8 V, 18 Ah Li-ion pack).

    Parameters
    ----------
    nominal_voltage_v : float
        Nominal pack voltage, V (14.8 V for 4S Li-ion).
    capacity_ah : float
        Rated charge, Ah (18 Ah).
    """

    nominal_voltage_v: float = 14.8
    capacity_ah: float = 18.0

    def __post_init__(self) -> None:
        for name in ("nominal_voltage_v", "capacity_ah"):
            v = _finite(f"BatteryPack.{name}", getattr(self, name))
            if v <= 0.0:
                raise ValueError(f"BatteryPack.{name} = {v!r} must be > 0")

    @property
    def capacity_wh(self) -> float:
        """Energy capacity, Wh (``nominal_voltage_v * capacity_ah``; 266.4 Wh by default)."""
        return self.nominal_voltage_v * self.capacity_ah

    def wh_to_pct(self, energy_wh: ArrayLike) -> NDArray[np.float64]:
        """Energy (Wh) as percent of the capacity."""
        return 100.0 * np.asarray(energy_wh, dtype=float) / self.capacity_wh

    def pct_to_wh(self, pct: ArrayLike) -> NDArray[np.float64]:
        """Percent of the capacity as energy, Wh."""
        return np.asarray(pct, dtype=float) * self.capacity_wh / 100.0


BLUEROV2_PACK = BatteryPack()
"""The BlueROV2 pack: 14.8 V, 18 Ah, 266.4 Wh."""


def _check_soc(name: str, value: float) -> float:
    v = _finite(name, value)
    if not 0.0 <= v <= 100.0:
        raise ValueError(f"{name} = {value!r} is outside the limit [0, 100] %")
    return v


def _check_hotel(hotel_w: float) -> float:
    v = _finite("hotel_w", hotel_w)
    if v < 0.0:
        raise ValueError(f"hotel_w = {hotel_w!r} W must be >= 0")
    return v


class BatteryModel:
    """Mutable state of one ROV's pack during a run.

    Parameters
    ----------
    pack : BatteryPack
    start_soc_pct : float
        Initial state of charge, percent in [0, 100].
    hotel_w : float
        Constant hotel load, W (default :data:`HOTEL_LOAD_W`).

    Attributes
    ----------
    soc_pct : float
        Current state of charge, percent (not clamped: may go below 0).
    energy_used_wh : float
        Energy drawn since the start, Wh, over all charges (recharges do not reset it).
    n_recharges : int
        Number of :meth:`recharge` calls that raised the level.
    """

    def __init__(
        self,
        pack: BatteryPack = BLUEROV2_PACK,
        start_soc_pct: float = 100.0,
        hotel_w: float = HOTEL_LOAD_W,
    ) -> None:
        self.pack = pack
        self.hotel_w = _check_hotel(hotel_w)
        self.start_soc_pct = _check_soc("start_soc_pct", start_soc_pct)
        self.soc_pct = self.start_soc_pct
        self.energy_used_wh = 0.0
        self.n_recharges = 0

    @property
    def remaining_wh(self) -> float:
        """Energy left in the pack, Wh (negative when exhausted)."""
        return float(self.pack.pct_to_wh(self.soc_pct))

    @property
    def depleted(self) -> bool:
        """True when the state of charge is at or below 0 %."""
        return self.soc_pct <= 0.0

    def step(self, thruster_power_w_total: float, dt: float) -> float:
        """Draw ``thruster_power_w_total + hotel_w`` for ``dt`` seconds; returns the new SoC (%).

        Parameters
        ----------
        thruster_power_w_total : float
            Electrical power of all thrusters together, W (>= 0), held over the step.
        dt : float
            Step length, s (>= 0).
        """
        p = _finite("thruster_power_w_total", thruster_power_w_total)
        if p < 0.0:
            raise ValueError(f"thruster_power_w_total = {p!r} W must be >= 0")
        h = _finite("dt", dt)
        if h < 0.0:
            raise ValueError(f"dt = {dt!r} s must be >= 0")
        e = (p + self.hotel_w) * h / 3600.0
        self.energy_used_wh += e
        self.soc_pct -= 100.0 * e / self.pack.capacity_wh
        return self.soc_pct

    def recharge(self, to_pct: float = 100.0) -> float:
        """Recharge at a docking station to ``max(soc, to_pct)`` (as the plan model); new SoC."""
        level = _check_soc("to_pct", to_pct)
        if level > self.soc_pct:
            self.soc_pct = level
            self.n_recharges += 1
        return self.soc_pct


def _as_time(t: ArrayLike) -> NDArray[np.float64]:
    tt = np.asarray(t, dtype=float)
    if tt.ndim != 1:
        raise ValueError(f"t must be 1-D, got shape {tt.shape}")
    if not np.all(np.isfinite(tt)):
        raise ValueError("t must be finite")
    if tt.size > 1 and np.any(np.diff(tt) < 0.0):
        k = int(np.argmax(np.diff(tt) < 0.0))
        raise ValueError(f"t must be non-decreasing; t[{k + 1}] = {tt[k + 1]} < t[{k}] = {tt[k]}")
    return tt


def _total_power(thruster_power_w: ArrayLike, n: int) -> NDArray[np.float64]:
    p = np.asarray(thruster_power_w, dtype=float)
    if p.ndim == 2:
        p = p.sum(axis=1)
    if p.shape != (n,):
        raise ValueError(
            f"thruster_power_w must have shape ({n},) or ({n}, n_thrusters), "
            f"got {np.shape(thruster_power_w)}"
        )
    if not np.all(np.isfinite(p)) or np.any(p < 0.0):
        raise ValueError("thruster_power_w must be finite and >= 0 W")
    return p


def energy_trace(
    t: ArrayLike, thruster_power_w: ArrayLike, hotel_w: float = HOTEL_LOAD_W
) -> NDArray[np.float64]:
    """Cumulative energy drawn (Wh) at each sample, trapezoidal rule, 0 at ``t[0]``.

    Parameters
    ----------
    t : (N,) s, non-decreasing
    thruster_power_w : (N,) total or (N, 6) per-thruster electrical power, W
    hotel_w : float
        Hotel load, W.

    Returns
    -------
    ndarray (N,), Wh
    """
    tt = _as_time(t)
    p = _total_power(thruster_power_w, tt.size) + _check_hotel(hotel_w)
    out = np.zeros(tt.size)
    if tt.size > 1:
        out[1:] = np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(tt)) / 3600.0
    return out


def soc_trace(
    t: ArrayLike,
    thruster_power_w: ArrayLike,
    start_soc_pct: float = 100.0,
    pack: BatteryPack = BLUEROV2_PACK,
    hotel_w: float = HOTEL_LOAD_W,
) -> NDArray[np.float64]:
    """State of charge (%) at each sample, without recharges (see the module docstring).

    Parameters
    ----------
    t : (N,) s
    thruster_power_w : (N,) or (N, 6) W
    start_soc_pct : float
        Level at ``t[0]``, percent.
    pack : BatteryPack
    hotel_w : float
        Hotel load, W.

    Returns
    -------
    ndarray (N,), percent (not clamped)
    """
    start = _check_soc("start_soc_pct", start_soc_pct)
    return start - pack.wh_to_pct(energy_trace(t, thruster_power_w, hotel_w))


def plan_level_soc(
    scenario: Scenario,
    rov_id: str,
    rov_plan: RovPlan | Sequence[Action],
    start_battery: float | None = None,
) -> NDArray[np.float64]:
    """Plan-level battery (%) at the action boundaries: start, then on arrival after each action.

    Uses :func:`aquachat.planning.rollout.rollout` (25 points per inspection by default). The
    value after action ``k`` is the level *on arrival*, before any recharge.

    Returns
    -------
    ndarray (n_actions + 1,), percent
    """
    ro = rollout(scenario, rov_id, rov_plan, start_battery)
    return np.array([ro.start_battery, *(s.battery_on_arrival for s in ro.steps)], dtype=float)


@dataclass(frozen=True)
class BatteryCheckpoint:
    """Plan versus physics at the end of one action.

    Attributes
    ----------
    index : int
        Action index in the ROV's plan (0-based).
    kind, target : str
        The action.
    t_s : float
        Time the executor finished the action, s.
    plan_pct : float
        Plan-level level on arrival (before a recharge), percent.
    physical_pct : float
        Physical SoC at ``t_s`` (before a recharge recorded at the same instant), percent.
    recharged : bool
        The plan recharges at the end of this action.
    """

    index: int
    kind: str
    target: str
    t_s: float
    plan_pct: float
    physical_pct: float
    recharged: bool

    @property
    def difference_pct(self) -> float:
        """``physical_pct - plan_pct``: negative when physics drains more than the plan says."""
        return self.physical_pct - self.plan_pct

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "index": self.index,
            "kind": self.kind,
            "target": self.target,
            "t_s": self.t_s,
            "plan_pct": self.plan_pct,
            "physical_pct": self.physical_pct,
            "difference_pct": self.difference_pct,
            "recharged": self.recharged,
        }


@dataclass(frozen=True)
class BatteryComparison:
    """Plan-level and physical battery of one ROV at every action boundary.

    Attributes
    ----------
    rov_id : str
    start_plan_pct, start_physical_pct : float
        Levels at the start, percent.
    checkpoints : tuple of BatteryCheckpoint
        One per finished action, in plan order (fewer than the plan's actions when the run
        stopped early).
    """

    rov_id: str
    start_plan_pct: float
    start_physical_pct: float
    checkpoints: tuple[BatteryCheckpoint, ...]

    @property
    def max_abs_difference_pct(self) -> float:
        """Largest ``|physical - plan|`` over the checkpoints, percent (0 when there are none)."""
        return max((abs(c.difference_pct) for c in self.checkpoints), default=0.0)

    def disagreements(self, threshold_pct: float = 5.0) -> tuple[BatteryCheckpoint, ...]:
        """Checkpoints where plan and physics differ by more than ``threshold_pct`` points."""
        return tuple(c for c in self.checkpoints if abs(c.difference_pct) > threshold_pct)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "rov_id": self.rov_id,
            "start_plan_pct": self.start_plan_pct,
            "start_physical_pct": self.start_physical_pct,
            "max_abs_difference_pct": self.max_abs_difference_pct,
            "checkpoints": [c.to_dict() for c in self.checkpoints],
        }


def _value_at(t: NDArray[np.float64], y: NDArray[np.float64], at: float) -> float:
    """y at time ``at``: the first sample with t == at (pre-recharge), else linear interpolation
    (held constant outside the samples)."""
    i = int(np.searchsorted(t, at, side="left"))
    if i < t.size and t[i] == at:
        return float(y[i])
    if i == 0:
        return float(y[0])
    if i >= t.size:
        return float(y[-1])
    w = (at - t[i - 1]) / (t[i] - t[i - 1])
    return float(y[i - 1] + w * (y[i] - y[i - 1]))


def compare_battery(
    plan_rollout: Rollout,
    t: ArrayLike,
    soc_pct: ArrayLike,
    action_end_t: Sequence[float],
) -> BatteryComparison:
    """Put the plan-level battery next to the physical SoC at the end of each action.

    Parameters
    ----------
    plan_rollout : Rollout
        The ROV's plan-level rollout (:func:`aquachat.planning.rollout.rollout`).
    t : (N,) s
        Times of the physical SoC samples (non-decreasing; a recharge may be recorded as a
        second sample at the same time).
    soc_pct : (N,) percent
        Physical SoC trace (e.g. the recorded ``battery_pct`` column).
    action_end_t : sequence of float, s
        Time each action finished, in order; may be shorter than the plan (a run that stopped).

    Returns
    -------
    BatteryComparison
    """
    tt = _as_time(t)
    y = np.asarray(soc_pct, dtype=float)
    if y.shape != tt.shape:
        raise ValueError(f"soc_pct must have the shape of t {tt.shape}, got {y.shape}")
    if tt.size == 0:
        raise ValueError("t must hold at least one sample")
    ends = [float(v) for v in action_end_t]
    if len(ends) > len(plan_rollout.steps):
        raise ValueError(
            f"action_end_t has {len(ends)} entries; the plan of {plan_rollout.rov_id} has only "
            f"{len(plan_rollout.steps)} actions"
        )
    for k, e in enumerate(ends):
        if not math.isfinite(e):
            raise ValueError(f"action_end_t[{k}] = {e!r} must be finite")
        if k and e < ends[k - 1]:
            raise ValueError(f"action_end_t must be non-decreasing; [{k}] = {e} < {ends[k - 1]}")
    cps = tuple(
        BatteryCheckpoint(
            index=s.index,
            kind=s.kind,
            target=s.target,
            t_s=e,
            plan_pct=float(s.battery_on_arrival),
            physical_pct=_value_at(tt, y, e),
            recharged=bool(s.recharged),
        )
        for s, e in zip(plan_rollout.steps, ends, strict=False)
    )
    return BatteryComparison(
        rov_id=plan_rollout.rov_id,
        start_plan_pct=float(plan_rollout.start_battery),
        start_physical_pct=float(y[0]),
        checkpoints=cps,
    )
