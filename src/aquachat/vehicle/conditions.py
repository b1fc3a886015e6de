"""Realistic operating conditions of a simulation: sensors, moving water, model error, tilt safety.

:class:`RealisticConditions` bundles what "realistic" means for the mission executor
(``aquachat mission --conditions realistic``): the controller's state comes from a navigation
filter fed by :attr:`sensors`, the water moves (:attr:`water`, relative-velocity dynamics), the
plant's parameters differ from the controller's model by up to :attr:`model_error` (drawn by
:meth:`RealisticConditions.plant` from a passed generator) and the allocation is tilt-safe
(:attr:`tilt_limit`). The defaults are those of the realistic control benchmark
(:mod:`aquachat.bench.control`: :data:`REALISTIC_WATER`, ±30 %, the sensor suite's defaults,
0.45 rad).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from aquachat.vehicle.allocation import MOMENT_PRIORITIES
from aquachat.vehicle.current import WaterCurrent
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.sensors import SensorSuite
from aquachat.vehicle.thrusters import ThrusterParams

__all__ = ["CONDITIONS", "REALISTIC_WATER", "RealisticConditions"]

CONDITIONS: tuple[str, ...] = ("ideal", "realistic")
"""Names of the operating conditions: ``ideal`` (true state, still water, exact model) and
``realistic`` (:class:`RealisticConditions`)."""

REALISTIC_WATER = WaterCurrent(
    velocity=(0.3 * math.cos(math.radians(30.0)), 0.3 * math.sin(math.radians(30.0)), 0.0),
    profile="power",
    seabed_depth_m=30.0,
    gust_std=0.05,
    gust_time_constant=10.0,
)
"""0.3 m/s at the surface towards 30 deg north of east, 1/7 power law to a 30 m seabed, Gauss-Markov
gusts of 0.05 m/s over 10 s (the realistic control benchmark's water)."""


@dataclass(frozen=True)
class RealisticConditions:
    """What a realistic run changes (see the module docstring).

    Attributes
    ----------
    sensors : SensorSuite
        Sensors of every vehicle: the suite's defaults (USBL 0.05 m at 1 Hz, DVL 0.01 m/s at
        5 Hz, depth, IMU + compass) with ESC telemetry ``"rpm+current"``, the telemetry the
        ideal mission's detector reads (``"none"`` = the stock Basic ESC: then only
        ``motion_detection`` can find a fault).
    water : WaterCurrent
        The current, m/s (default :data:`REALISTIC_WATER`).
    model_error : float
        Relative error bound of every plant parameter against the controller's model, in
        [0, 1) (0.3 = ±30 %).
    tilt_limit : float or None
        Tilt-safe allocation limit, rad (None: off).
    transit_speed : float or None
        Cruise speed of ``move_to`` paths in these conditions, m/s (the mission uses the
        smaller of it and ``MissionConfig.cruise_speed``; None: the config's). 0.25 by default:
        the paper's K ties pitch to surge (M = 0.072 X), so under the tilt-safe allocation a
        BlueROV2 cannot make 0.5 m/s through a 0.3 m/s current; its reference ran up to 10 m
        ahead on a 26 m transit of ``paper-final`` and the wound-up controller tilted it past
        the limit (0.25 m/s: 2 m, caught up at the end).
    tilt_priority : {"uniform", "axis"}
        How the tilt-safe allocation cuts a demand that tilts too much
        (:attr:`~aquachat.vehicle.sim.VehicleSpec.tilt_priority`): ``"axis"`` (default) cuts
        only the axis that loads the moment (surge for pitch, sway for roll) and keeps heave,
        yaw and the other horizontal axis; ``"uniform"`` scales the whole horizontal demand.
    roll_stiffness, roll_damping : float
        Active roll righting on the estimate, N m/rad and N m s/rad
        (:attr:`~aquachat.vehicle.sim.VehicleSpec.roll_stiffness`; 0: hydrostatics only).
        In a current the paper's added masses (Z_wdot 5.47 kg, Y_vdot 0) give a Munk moment
        ``-(Z_wdot - Y_vdot) v_r w_r`` that eats up to ~0.8 N m of the 2.2 N m restoring moment
        at 0.5 m/s of sideways water; the vertical thrusters hold roll against it.
    level_frame : bool
        The PID works in the yaw-only frame (:attr:`~aquachat.vehicle.sim.VehicleSpec.
        level_frame`): a rolled vehicle's horizontal demand does not leak into heave (with
        thruster 5 out, heave thrust rolls the vehicle).
    governor : 2 floats or None
        Reference governor band ``(e0, e1)``, m (:attr:`~aquachat.vehicle.sim.VehicleSpec.
        governor`; None: off): a vehicle that falls behind its path (estimated error above
        ``e0``) slows the path's clock, to a stop at ``e1``, and the executor waits for it
        (the action's end moves by the delay).
    motion_detection : bool
        Also feed the fault detector's motion path (navigation estimate + IMU acceleration).
        Off by default: on ``paper-final`` with the quick helices, the ±30 % plant and the
        current it still declares healthy thrusters degraded or failed (1-5 per run over
        seeds 0-3 with the detector's water input, a 0.3 plant-error band and the baseline
        weighed by the lag band; 12-23 at first; docs/BENCHMARKS.md, "Fault detection under
        model error": the ±30 % drag acts as a persistent thrust deficit), and the replans
        that follow fail the mission.
    """

    sensors: SensorSuite = field(default_factory=lambda: SensorSuite(esc="rpm+current"))
    water: WaterCurrent = REALISTIC_WATER
    model_error: float = 0.3
    tilt_limit: float | None = 0.45
    transit_speed: float | None = 0.25
    motion_detection: bool = False
    tilt_priority: str = "axis"
    roll_stiffness: float = 4.0
    roll_damping: float = 1.0
    governor: tuple[float, float] | None = (0.05, 0.2)
    level_frame: bool = True

    def __post_init__(self) -> None:
        if not (isinstance(self.model_error, int | float) and 0.0 <= self.model_error < 1.0):
            raise ValueError(
                f"RealisticConditions.model_error = {self.model_error!r} is outside [0, 1)"
            )
        if self.transit_speed is not None and not (
            isinstance(self.transit_speed, int | float) and 0.0 < self.transit_speed < 10.0
        ):
            raise ValueError(
                f"RealisticConditions.transit_speed = {self.transit_speed!r} must be in (0, 10)"
            )
        if self.tilt_priority not in MOMENT_PRIORITIES:
            raise ValueError(
                f"RealisticConditions.tilt_priority = {self.tilt_priority!r} is not one of "
                f"{MOMENT_PRIORITIES}"
            )
        for name in ("roll_stiffness", "roll_damping"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0.0):
                raise ValueError(f"RealisticConditions.{name} = {v!r} must be finite and >= 0")
        if self.governor is not None:
            band = tuple(self.governor)
            if not (len(band) == 2 and all(isinstance(v, int | float) for v in band)
                    and 0.0 <= band[0] < band[1] and math.isfinite(band[1])):
                raise ValueError(
                    f"RealisticConditions.governor = {self.governor!r} must be (e0, e1) m "
                    "with 0 <= e0 < e1"
                )
        if self.tilt_limit is not None and not (
            isinstance(self.tilt_limit, int | float) and 0.0 < self.tilt_limit < math.pi / 2
        ):
            raise ValueError(
                f"RealisticConditions.tilt_limit = {self.tilt_limit!r} must be in (0, pi/2)"
            )

    def vehicle_options(self) -> dict[str, object]:
        """The :class:`~aquachat.vehicle.sim.VehicleSpec` keywords of these conditions (tilt
        limit, tilt priority, roll righting)."""
        return {
            "tilt_limit": self.tilt_limit,
            "tilt_priority": self.tilt_priority,
            "roll_stiffness": self.roll_stiffness,
            "roll_damping": self.roll_damping,
            "governor": self.governor,
            "level_frame": self.level_frame,
        }

    def plant(
        self,
        rng: np.random.Generator,
        model: BlueROV2Params | None = None,
        thrusters: ThrusterParams | None = None,
    ) -> tuple[BlueROV2Params, ThrusterParams]:
        """The plant: the controller's ``model`` and ``thrusters`` (defaults nominal), each
        parameter off by up to :attr:`model_error`, drawn from ``rng`` (vehicle, then
        thrusters)."""
        base = model or BlueROV2Params()
        thr = thrusters or ThrusterParams()
        return base.perturbed(rng, self.model_error), thr.perturbed(rng, self.model_error)

    def summary(self) -> dict[str, object]:
        """JSON-ready description (``summary.json``'s ``conditions``)."""
        return {
            "kind": "realistic",
            "model_error_fraction": self.model_error,
            "tilt_limit_rad": self.tilt_limit,
            "water": self.water.to_dict(with_speed=True),
            "sensors": self.sensors.to_dict(),
            "transit_speed_mps": self.transit_speed,
            "tilt_priority": self.tilt_priority,
            "roll_righting": {"stiffness_nm_per_rad": self.roll_stiffness,
                              "damping_nms_per_rad": self.roll_damping},
            "governor_band_m": None if self.governor is None else list(self.governor),
            "level_frame": self.level_frame,
            "motion_detection": self.motion_detection,
            "controller": "nominal model on the navigation EKF's estimate",
        }
