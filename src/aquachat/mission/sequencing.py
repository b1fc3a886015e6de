"""Per-vehicle action sequencing of the mission executor: what each ROV flies, and when.

:class:`RovState` is the mutable execution state of one ROV; :class:`Sequencing` is the part of
the executor (a mixin of :class:`aquachat.mission.executor._Executor`) that turns its actions into
trajectories and ends them: ``move_to`` (an RRT* path behind a :class:`TurnInPlace`),
``inspect_net`` (a helix, with a connector when needed), arrival and its timeout, docking,
recharging and the battery trigger. The choices are documented in
:mod:`aquachat.mission.executor`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from aquachat.guidance.helix import HelixTrajectory
from aquachat.guidance.rrt import Path, PlanningError, plan_path
from aquachat.guidance.timing import TrapezoidalPolylineTrajectory
from aquachat.guidance.trajectory import HoldTrajectory, SequenceTrajectory, Trajectory
from aquachat.mission.config import MissionConfig
from aquachat.mission.results import MissionError, PathRecord
from aquachat.planning.plan import Action, InspectNet, MoveTo
from aquachat.vehicle.frames import ned_to_scenario_position
from aquachat.world.models import Scenario

if TYPE_CHECKING:
    from aquachat.guidance.geometry import Bounds, Cylinder
    from aquachat.mission.battery import BatteryModel
    from aquachat.vehicle.physics import Physics
    from aquachat.vehicle.sim import TrackingTask

__all__ = [
    "DONE",
    "HOLD",
    "IDLE",
    "INSPECT",
    "MOVE",
    "RovState",
    "Sequencing",
    "TurnInPlace",
    "estimate_duration",
]


class TurnInPlace:
    """Hold a point while the yaw turns from ``yaw0`` to ``yaw1`` (the short way) with a
    smoothstep profile over ``duration`` s (scenario frame; a :class:`Trajectory`)."""

    def __init__(self, position: NDArray[np.float64], yaw0: float, yaw1: float,
                 duration: float) -> None:
        self._p = np.array(position, dtype=float)
        self._y0 = float(yaw0)
        self._d = (yaw1 - yaw0 + math.pi) % (2.0 * math.pi) - math.pi
        self.duration = float(duration)

    def sample(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64], float, float]:
        """Position (m), velocity (m/s), yaw (rad) and yaw rate (rad/s) at ``t`` s."""
        x = min(max(t / self.duration, 0.0), 1.0) if self.duration > 0 else 1.0
        w = x * x * (3.0 - 2.0 * x)
        rate = 6.0 * x * (1.0 - x) / self.duration * self._d if 0.0 < x < 1.0 else 0.0
        yaw = (self._y0 + w * self._d + math.pi) % (2.0 * math.pi) - math.pi
        return self._p.copy(), np.zeros(3), yaw, rate


IDLE, MOVE, INSPECT, HOLD, DONE = "idle", "move", "inspect", "hold", "done"
"""Modes of :attr:`RovState.mode`: no segment, a ``move_to``, a helix, holding at a station
(recharge), finished."""


class RovState:
    """Mutable execution state of one ROV during a run."""

    def __init__(self, index: int, rov_id: str, actions: Sequence[Action]) -> None:
        self.i = index
        self.id = rov_id
        self.actions: list[Action] = list(actions)
        self.cursor = -1
        self.mode = IDLE
        self.seg_end = math.inf  # time at which the current segment's trajectory ends
        self.seg_start = 0.0
        self.goal: NDArray[np.float64] | None = None
        self.hold_since: float | None = None
        self.executed: list[Action] = []
        self.cages_done: list[str] = []
        self.final_station: str | None = None
        self.docked = False
        self.pending: list[Action] | None = None
        self.incapable = False
        self.plan_battery = 0.0
        self.end_pos = np.zeros(3)  # end of the current reference (scenario frame)
        self.end_yaw = 0.0
        self.helix: HelixTrajectory | None = None
        self.current_action: Action | None = None
        self.battery_checked = -1
        self.blocked = 0  # consecutive blocked-path replans

    @property
    def exec_index(self) -> int:
        """Index in :attr:`executed` of the action under way (``len(executed)`` once done)."""
        return len(self.executed) - 1 if self.mode != DONE else len(self.executed)

    @property
    def phase(self) -> int:
        """Code of :data:`aquachat.mission.recording.PHASES`."""
        if self.mode == INSPECT:
            return 2
        if self.mode == MOVE:
            a = self.current_action
            return 3 if isinstance(a, MoveTo) and a.is_docking else 1
        if self.docked:
            return 4
        return 0


def estimate_duration(
    scenario: Scenario, start: NDArray[np.float64], actions: Sequence[Action], cfg: MissionConfig
) -> float:
    """Rough mission time of an action list (straight legs at cruise speed + helices), s."""
    pos = np.array(start, dtype=float)
    total = 0.0
    for a in actions:
        if isinstance(a, MoveTo):
            p = np.array(a.point)
            total += float(np.linalg.norm(p - pos)) / cfg.cruise_speed + 2 * cfg.cruise_speed / (
                cfg.accel
            )
            pos = p
        elif isinstance(a, InspectNet) and a.target in scenario.cage_by_id:
            c = scenario.cage_by_id[a.target]
            h = HelixTrajectory(center=(c.x, c.y), radius=float(a.distance), z_top=c.net_top,
                                z_bottom=c.net_bottom, pitch=cfg.helix_pitch,
                                speed=cfg.helix_speed)
            total += h.duration
    return total


class Sequencing:
    """Action sequencing of the executor (a mixin; the executor owns the state it names).

    The executor provides the attributes annotated here and the methods ``event(t, rov, kind,
    **data)``, ``capable(i)`` and ``replan(t, reason, rov)``.
    """

    sc: Scenario
    cfg: MissionConfig
    phys: Physics
    tasks: list[TrackingTask]
    batteries: list[BatteryModel]
    rovs: list[RovState]
    paths: list[PathRecord]
    obstacles: tuple[Cylinder, ...]
    bounds: Bounds
    path_rng: np.random.Generator
    failure: str | None
    changed: bool
    next_seg_t: float

    # the executor's (declared for the type checker; the executor's methods take precedence)
    event: Any
    capable: Any
    replan: Any

    def sequence_step(self, t: float) -> None:
        """End the segments whose time has come (in ROV order) and note when the next ends."""
        rovs = self.rovs
        for r in rovs:
            if t >= r.seg_end - 1e-9:
                self.on_segment_time(r, t)
        self.next_seg_t = min(r.seg_end for r in rovs) - 1e-9

    # ------------------------------------------------------------------ action sequencing
    def next_action(self, r: RovState, t: float) -> None:
        """Start r's next action (or finish r) at time t."""
        if r.pending is not None:
            r.actions = r.pending
            r.cursor = -1
            r.pending = None
        r.cursor += 1
        if r.cursor >= len(r.actions):
            self.finish(r, t)
            return
        a = r.actions[r.cursor]
        self.changed = True
        r.current_action = a
        r.executed.append(a)
        r.docked = False
        self.event(t, r.id, "action_start", index=len(r.executed) - 1, action=a.kind,
                   target=a.target)
        if isinstance(a, MoveTo):
            self.start_move(r, a, t)
        else:
            self.start_inspect(r, a, t)

    def finish(self, r: RovState, t: float) -> None:
        """r has no action left at ``t`` (s): it holds its last reference, done."""
        self.changed = True
        r.mode = DONE
        r.seg_end = math.inf
        r.current_action = None
        self.tasks[r.i].set_trajectory(HoldTrajectory(tuple(r.end_pos), r.end_yaw), t)
        self.event(t, r.id, "done", station=r.final_station, docked=r.docked)

    def start_move(self, r: RovState, a: MoveTo, t: float) -> None:
        """Start ``move_to`` ``a`` at ``t`` (s): an RRT* path from r's reference end, timed, after a
        turn in place; a blocked path replans (or fails the mission after too many)."""
        goal = np.array(a.point, dtype=float)
        start = r.end_pos.copy()
        start[2] = min(start[2], 0.0)
        child = self.path_rng.spawn(1)[0]
        try:
            path: Path = plan_path(start, goal, self.obstacles, self.bounds, child, self.cfg.rrt)
        except PlanningError as err:
            self.event(t, r.id, "blocked_path", target=a.target, error=str(err))
            r.executed.pop()
            r.mode = IDLE
            r.seg_end = math.inf
            self.tasks[r.i].set_trajectory(HoldTrajectory(tuple(r.end_pos), r.end_yaw), t)
            r.cursor -= 1
            r.blocked += 1
            if r.blocked > self.cfg.max_blocked_replans:
                self.failure = (f"{r.id}: no path to {a.target} after {r.blocked - 1} replan(s) "
                                f"(RRT*: {err})")
                self.event(t, r.id, "replan_failed", reason="blocked_path", error=self.failure)
                return
            self.replan(t, "blocked_path", r)
            return
        except ValueError as err:
            raise MissionError(f"{r.id}: move_to {a.target}: {err}") from err
        r.blocked = 0
        final_yaw = None
        nxt = r.actions[r.cursor + 1] if r.cursor + 1 < len(r.actions) else None
        if isinstance(nxt, InspectNet) and nxt.target == a.target:
            final_yaw = self.make_helix(nxt, goal).start_yaw
        speed = self.cfg.cruise_speed if self.capable(r.i) else min(
            self.cfg.cruise_speed, self.cfg.incapable_speed)
        leg = TrapezoidalPolylineTrajectory(
            path.waypoints, speed, self.cfg.accel, final_yaw=final_yaw, initial_yaw=r.end_yaw,
        )
        traj: Trajectory = leg
        turn = abs((leg.sample(0.0)[2] - r.end_yaw + math.pi) % (2.0 * math.pi) - math.pi)
        if turn > 0.05:  # face the direction of travel first (peak rate 1.5 x turn_rate)
            traj = SequenceTrajectory([
                TurnInPlace(start, r.end_yaw, leg.sample(0.0)[2], turn / self.cfg.turn_rate),
                leg,
            ])
        self.paths.append(PathRecord(r.id, a.target, t, np.array(path.raw_waypoints),
                                     np.array(path.waypoints)))
        self.event(t, r.id, "path", target=a.target, length_m=self.paths[-1].length_m,
                   raw_length_m=self.paths[-1].raw_length_m,
                   raw=np.round(path.raw_waypoints, 6).tolist(),
                   shortened=np.round(path.waypoints, 6).tolist())
        self.tasks[r.i].set_trajectory(traj, t)
        r.mode = MOVE
        r.goal = goal
        r.hold_since = None
        r.seg_start = t
        r.seg_end = t + traj.duration
        r.end_pos = goal.copy()
        r.end_yaw = float(leg.sample(leg.duration)[2])

    def make_helix(self, a: InspectNet, at: NDArray[np.float64]) -> HelixTrajectory:
        """The helix of ``a`` starting at the polar angle of the point ``at`` (m)."""
        c = self.sc.cage_by_id[a.target]
        theta0 = math.atan2(at[1] - c.y, at[0] - c.x)
        return HelixTrajectory(
            center=(c.x, c.y), radius=float(a.distance), z_top=c.net_top, z_bottom=c.net_bottom,
            pitch=self.cfg.helix_pitch, speed=self.cfg.helix_speed, direction=a.direction,
            theta0=theta0, ccw=self.cfg.helix_ccw,
        )

    def start_inspect(self, r: RovState, a: InspectNet, t: float) -> None:
        """Start ``inspect_net`` ``a`` at ``t`` (s): the helix, behind a connector when r's
        reference end is not its start."""
        helix = self.make_helix(a, r.end_pos)
        parts: list[Trajectory] = []
        gap = float(np.linalg.norm(helix.start - r.end_pos))
        if gap > 1e-6:
            parts.append(TrapezoidalPolylineTrajectory(
                np.vstack([r.end_pos, helix.start]), self.cfg.cruise_speed, self.cfg.accel,
                final_yaw=helix.start_yaw, initial_yaw=r.end_yaw))
        parts.append(helix)
        traj: Trajectory = parts[0] if len(parts) == 1 else SequenceTrajectory(parts)
        self.tasks[r.i].set_trajectory(traj, t)
        r.mode = INSPECT
        r.helix = helix
        r.seg_start = t
        r.seg_end = t + traj.duration
        end, _, yaw, _ = helix.sample(helix.duration)
        r.end_pos = np.array(end, dtype=float)
        r.end_yaw = float(yaw)

    def on_segment_time(self, r: RovState, t: float) -> None:
        """Called once t >= r.seg_end: arrival checks and action completion."""
        if r.mode == INSPECT:
            a = r.current_action
            assert isinstance(a, InspectNet)
            r.cages_done.append(a.target)
            r.plan_battery -= self.sc.rules.inspection_cost
            self.event(t, r.id, "action_end", index=len(r.executed) - 1, action=a.kind,
                       target=a.target)
            r.mode = IDLE
            if not self.check_battery(r, t):
                self.next_action(r, t)
            return
        if r.mode == HOLD:  # recharge hold finished
            self.next_action(r, t)
            return
        if r.mode != MOVE:
            r.seg_end = math.inf
            return
        a = r.current_action
        assert isinstance(a, MoveTo) and r.goal is not None
        pos = ned_to_scenario_position(self.phys.eta[r.i, :3])
        dist = float(np.linalg.norm(pos - r.goal))
        if dist > self.cfg.arrival_tolerance_m:
            if r.hold_since is None:
                r.hold_since = t
            if t - r.hold_since < self.cfg.arrival_timeout_s:
                r.seg_end = t + 0.2  # check again in 0.2 s
                return
            self.event(t, r.id, "arrival_timeout", target=a.target, distance_m=dist)
        self.event(t, r.id, "action_end", index=len(r.executed) - 1, action=a.kind,
                   target=a.target, distance_m=dist)
        seg_len = self.paths[-1].length_m if self.paths else 0.0
        r.plan_battery -= self.sc.rules.move_cost_per_m * seg_len
        if a.is_docking:
            r.final_station = a.target
            r.docked = True
            self.event(t, r.id, "docked", station=a.target)
            last = r.cursor + 1 >= len(r.actions) and r.pending is None
            if not last:
                self.recharge(r, t)
                if self.cfg.recharge_time_s > 0:
                    r.mode = HOLD
                    r.seg_end = t + self.cfg.recharge_time_s
                    self.tasks[r.i].set_trajectory(HoldTrajectory(tuple(r.end_pos), r.end_yaw), t)
                    return
        r.mode = IDLE
        if not self.check_battery(r, t):
            self.next_action(r, t)

    def recharge(self, r: RovState, t: float) -> None:
        """Recharge r at its station at ``t`` (s): the pack to 100 %, the plan-level battery to
        at least ``rules.recharge_level``."""
        self.batteries[r.i].recharge(100.0)
        r.plan_battery = max(r.plan_battery, self.sc.rules.recharge_level)
        self.event(t, r.id, "recharged", battery_pct=self.batteries[r.i].soc_pct)

    def check_battery(self, r: RovState, t: float) -> bool:
        """Replan when the physical SoC is below the plan level minus the margin (True then)."""
        if not self.cfg.replan_on_battery or r.battery_checked == len(r.executed):
            return False
        if r.cursor + 1 >= len(r.actions) and r.pending is None:
            return False  # the last action: nothing left to replan
        soc = self.batteries[r.i].soc_pct
        if soc >= r.plan_battery - self.cfg.battery_margin_pct:
            return False
        r.battery_checked = len(r.executed)
        self.event(t, r.id, "battery_below_plan", battery_pct=soc,
                   plan_battery_pct=r.plan_battery)
        r.plan_battery = soc
        self.replan(t, "battery", r)
        return True

