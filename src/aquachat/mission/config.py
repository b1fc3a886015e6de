"""Settings of a mission run (:class:`MissionConfig`) and the cage inflation of its paths.

:class:`MissionConfig` holds every knob of :func:`aquachat.mission.executor.run_mission` (SI
units); :data:`PATH_MARGIN_M` is the margin its default RRT* settings inflate the cages by.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Literal

from aquachat.guidance.rrt import RRTStarParams
from aquachat.vehicle.sim import CurrentModel

__all__ = ["PATH_MARGIN_M", "MissionConfig"]

PATH_MARGIN_M: float = 0.35
"""Inflation of the cages for the ``move_to`` paths, m: the body radius (0.23 m, half the
BlueROV2's length, :data:`aquachat.mission.metrics.DEFAULT_BODY_RADIUS_M`) plus 0.12 m for
tracking errors; below the 0.4 m clearance of the closest allowed inspection point (2.9 m from the
centre of a 2.5 m net), so every ``move_to`` goal stays reachable."""


@dataclass(frozen=True)
class MissionConfig:
    """Settings of :func:`run_mission` (SI units).

    Attributes
    ----------
    dt : float
        Control period, s (50 Hz).
    substeps : int
        RK4 sub-steps per control period.
    cruise_speed : float
        Cruise speed of ``move_to`` paths, m/s.
    accel : float
        Acceleration/deceleration of ``move_to`` paths, m/s^2.
    helix_pitch : float
        Vertical distance per helix turn, m (the paper's helix: 0.5).
    helix_speed : float
        Speed along the helix, m/s (0.25).
    helix_ccw : bool
        Helix turns counter-clockwise seen from above.
    arrival_tolerance_m : float
        Distance to a ``move_to`` point that counts as arrived, m.
    arrival_timeout_s : float
        Holding time after which an unreached point is given up (event), s.
    recharge_time_s : float
        Time an ROV stays at an intermediate station, s (0 = instant recharge).
    record_every : int
        Store one sample every this many control steps.
    max_time_s : float
        Simulated time limit, s.
    rrt : RRTStarParams
        RRT* settings of the ``move_to`` paths; cages inflated by :data:`PATH_MARGIN_M`.
    incapable_speed : float
        Cruise speed of an ROV that has lost 4-DOF control (it tracks poorly), m/s.
    turn_rate : float
        Mean yaw rate of the turn in place before a ``move_to`` (towards the direction of
        travel, when that differs by more than 0.05 rad), rad/s.
    detection : {"detector", "known"}
        Fault detector on telemetry (default) or the "known" ablation (see the module doc).
    known_fault_delay_s : float
        Delay of the "known" ablation, s.
    detector_params : object or None
        :class:`~aquachat.mission.detection.DetectorParams` (None = its defaults).
    replan_on_battery : bool
        Replan when the physical SoC falls ``battery_margin_pct`` below the plan level.
    battery_margin_pct : float
        Margin of that trigger, percentage points.
    battery_capacity_wh : float or None
        Pack capacity, Wh (None = the BlueROV2 pack of :mod:`aquachat.mission.battery`).
    hotel_w : float or None
        Hotel load, W (None = :data:`~aquachat.mission.battery.HOTEL_LOAD_W`).
    current : CurrentModel or None
        Ocean current disturbance (gusts draw from a child of the mission rng).
    replan_time_limit_s : float
        Time limit handed to the default :class:`ExactReplanner`, s.
    park_when_done : bool
        An ROV docked at its final station is *parked*: on the charger, no thrust, its state
        frozen, its pack not drained, no fault detection (True, default); False keeps it
        holding the station under closed-loop control (and drawing power).
    max_blocked_replans : int
        Replans in a row an ROV may trigger by blocked paths before the mission fails.
    telemetry_every : int
        ESC telemetry (and the fault detector) runs every this many control steps (1: at the
        50 Hz control rate; 2: 25 Hz). The detector is built with that period.
    record_flush_s : float
        Stored samples are handed to the recorder every this many simulated seconds (and at
        the end), so a killed run keeps all but the last stretch.
    """

    dt: float = 0.02
    substeps: int = 2
    cruise_speed: float = 0.5
    accel: float = 0.1
    helix_pitch: float = 0.5
    helix_speed: float = 0.25
    helix_ccw: bool = True
    arrival_tolerance_m: float = 0.5
    arrival_timeout_s: float = 60.0
    recharge_time_s: float = 0.0
    record_every: int = 5
    max_time_s: float = 30000.0
    rrt: RRTStarParams = field(default_factory=lambda: RRTStarParams(margin=PATH_MARGIN_M))
    detection: Literal["detector", "known"] = "detector"
    known_fault_delay_s: float = 1.0
    detector_params: Any = None
    replan_on_battery: bool = True
    battery_margin_pct: float = 10.0
    battery_capacity_wh: float | None = None
    hotel_w: float | None = None
    current: CurrentModel | None = None
    replan_time_limit_s: float = 5.0
    incapable_speed: float = 0.25
    turn_rate: float = 0.3
    park_when_done: bool = True
    max_blocked_replans: int = 2
    telemetry_every: int = 1
    record_flush_s: float = 60.0

    def __post_init__(self) -> None:
        for name in ("dt", "cruise_speed", "accel", "helix_pitch", "helix_speed", "incapable_speed",
                     "turn_rate",
                     "arrival_tolerance_m", "arrival_timeout_s", "max_time_s",
                     "replan_time_limit_s", "record_flush_s"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"MissionConfig.{name} = {v!r} must be finite and > 0")
        for name in ("recharge_time_s", "known_fault_delay_s", "battery_margin_pct"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise ValueError(f"MissionConfig.{name} = {v!r} must be finite and >= 0")
        for name in ("substeps", "record_every", "telemetry_every"):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise ValueError(f"MissionConfig.{name} = {v!r} must be an integer >= 1")
        if self.detection not in ("detector", "known"):
            raise ValueError(
                f"MissionConfig.detection = {self.detection!r} must be 'detector' or 'known'"
            )
        if self.battery_capacity_wh is not None and not (
            math.isfinite(self.battery_capacity_wh) and self.battery_capacity_wh > 0
        ):
            raise ValueError(
                f"MissionConfig.battery_capacity_wh = {self.battery_capacity_wh!r} must be > 0"
            )

    @classmethod
    def quick(cls, **changes: Any) -> MissionConfig:
        """A shortened mission for demos and tests: helix pitch 2.5 m (2 turns on a 5 m net
        instead of 10) flown at 0.5 m/s, 5x shorter in time; everything else as the default."""
        base = cls(helix_pitch=2.5, helix_speed=0.5)
        return replace(base, **changes)
