"""Per-vehicle action sequencing of the mission executor: what each ROV flies, and when.

:class:`RovState` is the mutable execution state of one ROV; :class:`Sequencing` is the part of
the executor (a mixin of :class:`aquachat.mission.executor._Executor`) that turns its actions into
trajectories and ends them: ``move_to`` (an RRT* path behind a :class:`TurnInPlace`),
``inspect_net`` (a helix, with a connector when needed), arrival and its timeout, docking,
recharging and the battery trigger. The choices are documented in
:mod:`aquachat.mission.executor`. In realistic conditions a vehicle that cannot hold the
declared current on its side flies its ``move_to`` legs nose into the water at a ground speed it
holds (:meth:`Sequencing.water_leg`), and the RRT* queries get the executor's
``path_params(start, goal)`` (a wider margin from the nets).

Keeping ROVs apart (:mod:`aquachat.mission.separation`)
-------------------------------------------------------
- Station slots: a ``move_to`` a docking station flies to a *slot* of that station
  (:class:`~aquachat.mission.separation.SlotBook`): the station's own point (the plan's point)
  when free, else the free slot nearest to the ROV on a ring around it, ``min_separation_m +
  2 x separation_margin_m`` apart, inside the workspace and clear of the nets. The slot is booked
  when the transit starts and held while the ROV is docked, recharging or parked; it is released
  when the ROV leaves. With every slot taken the ROV flies to a holding point outside the ring
  and waits there (queued, rechecking every :data:`QUEUE_RECHECK_S`) until one is free; when
  every slot holder is done (parked for good) or after :data:`MAX_SEPARATION_WAIT_S` it docks
  at the holding point (events ``queue_full``, ``queue_timeout``). The plan (and what the
  validator sees) still says ``move_to docking_station_k``.
- Deconfliction: before a transit or a helix starts, its timed reference is checked against the
  other ROVs' *reservations* (their current trajectories in time, then their end points) at
  ``min_separation_m + separation_margin_m``, every :data:`SEPARATION_SAMPLE_S`. A conflict with
  an ROV holding still is re-routed around it (RRT* with a cylinder about its point), one with an
  inspecting ROV around its helix; a conflict with a moving ROV (or one that cannot be re-routed)
  waits at the start point (event ``separation_wait``) and checks again. After
  :data:`MAX_SEPARATION_WAIT_S` of waiting for one action the ROV goes on
  (``separation_wait_timeout``; the measurement still reports any violation). The same checks
  run for the actions a replan installs. Every extra RRT* query draws its generator from the
  same stream as the others, so the same seed gives the same run.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from aquachat.guidance.geometry import Cylinder, point_clearance
from aquachat.guidance.helix import HelixTrajectory
from aquachat.guidance.rrt import Path, PlanningError, plan_path
from aquachat.guidance.timing import TrapezoidalPolylineTrajectory
from aquachat.guidance.trajectory import (
    HoldTrajectory,
    SequenceTrajectory,
    Trajectory,
    WaterHeadingTrajectory,
)
from aquachat.mission.config import MissionConfig
from aquachat.mission.metrics import DEFAULT_BODY_RADIUS_M
from aquachat.mission.results import MissionError, PathRecord
from aquachat.mission.separation import (
    Conflict,
    Reservation,
    SlotBook,
    first_conflict,
    station_slots,
)
from aquachat.planning.plan import Action, InspectNet, MoveTo
from aquachat.vehicle.authority import transit_speed_limit
from aquachat.vehicle.frames import ned_to_scenario_position
from aquachat.world.models import Scenario

if TYPE_CHECKING:
    from aquachat.guidance.geometry import Bounds
    from aquachat.mission.battery import BatteryModel
    from aquachat.vehicle.physics import Physics
    from aquachat.vehicle.sim import TrackingTask

__all__ = [
    "DONE",
    "HOLD",
    "IDLE",
    "INSPECT",
    "MAX_SEPARATION_WAIT_S",
    "MOVE",
    "QUEUE_RECHECK_S",
    "SEPARATION_SAMPLE_S",
    "WAIT",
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

WAIT = "wait"
"""Mode of an ROV holding still before its current action until it is clear of the others (or,
queued, until a slot is free)."""

SEPARATION_SAMPLE_S: float = 0.5
"""Time step of the deconfliction check, s (two ROVs at cruise speed close 0.5 m in it)."""

MAX_SEPARATION_WAIT_S: float = 600.0
"""Longest wait for one action, s; then the ROV goes on (event ``separation_wait_timeout``)."""

QUEUE_RECHECK_S: float = 2.0
"""A queued ROV (every slot of its station taken) checks for a free slot this often, s."""

_REROUTES = 3
"""RRT* queries with extra keep-out cylinders per attempt to start a transit."""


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
        self.wait_since: float | None = None  # first wait for the current action, s
        self.queued = False  # flying to / waiting at a holding point of a full station
        self.wait_reason = ""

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
    **data)``, ``capable(i)``, ``water_limit(i)``, ``path_params(start, goal)`` and
    ``replan(t, reason, rov)``.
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

    slot_book: SlotBook
    _reservations: dict[int, tuple[Any, float, Reservation]]

    # the executor's (declared for the type checker; the executor's methods take precedence)
    event: Any
    capable: Any
    water_limit: Any
    path_params: Any
    replan: Any

    # ------------------------------------------------------------------ slots and reservations
    def init_slots(self) -> None:
        """The station slots (:func:`station_slots`) and the slot book; an ROV that starts on a
        station's point holds its first slot."""
        cfg = self.cfg
        spacing = max(cfg.min_separation_m + 2.0 * cfg.separation_margin_m,
                      2.0 * DEFAULT_BODY_RADIUS_M)
        clear = cfg.rrt.margin + cfg.separation_margin_m

        def keep(points: NDArray[np.float64]) -> NDArray[np.bool_]:
            return self.bounds.contains(points) & (point_clearance(points, self.obstacles) >= clear)

        self.slot_book = SlotBook([
            station_slots(st.id, st.position, spacing, max_slots=cfg.station_slots, keep=keep)
            for st in self.sc.docking_stations
        ])
        self._reservations = {}
        for r in self.rovs:
            for st in self.sc.docking_stations:
                near = np.linalg.norm(r.end_pos - np.array(st.position)) <= cfg.arrival_tolerance_m
                if near and not any(self.slot_book.slot_of.get(h) == (st.id, 0)
                                    for h in self.slot_book.holders(st.id)):
                    self.slot_book.book(r.id, st.id, "slot", 0)
                    break

    @property
    def keep_apart_m(self) -> float:
        """Distance the deconfliction keeps between references, m."""
        return self.cfg.min_separation_m + self.cfg.separation_margin_m

    def docked_point(self, r: RovState, station: str) -> NDArray[np.float64]:
        """Where ``r`` docked at ``station``: its slot (or, after a queue timeout, its holding
        point) there, else the station's point, m."""
        book = self.slot_book
        have = book.slot_of.get(r.id)
        if have is not None and have[0] == station and have[1] > 0:
            return book.stations[station].slots[have[1]].copy()
        hold = book.hold_of.get(r.id)
        if hold is not None and hold[0] == station:
            return book.stations[station].holding[hold[1]].copy()
        return np.array(self.sc.station_by_id[station].position, dtype=float)

    def reservation(self, j: RovState) -> Reservation:
        """Where ROV ``j``'s reference will be (its current trajectory, then its end point)."""
        task = self.tasks[j.i]
        traj, t0 = task.trajectory, task.trajectory_start
        cached = self._reservations.get(j.i)
        if cached is not None and cached[0] is traj and cached[1] == t0:
            return cached[2]
        dur = float(traj.duration)
        count = int(math.floor(dur / SEPARATION_SAMPLE_S)) + 2
        offsets = np.minimum(np.arange(count) * SEPARATION_SAMPLE_S, dur)
        points = np.array([traj.sample(float(s))[0] for s in offsets], dtype=float)
        res = Reservation(float(t0), SEPARATION_SAMPLE_S, points, float(t0) + dur)
        self._reservations[j.i] = (traj, t0, res)
        return res

    def conflict_of(self, r: RovState, traj: Trajectory, t: float,
                    start_delay: float = 0.0) -> tuple[Conflict | None, list[RovState]]:
        """The first conflict of ``traj`` (started at ``t + start_delay`` s, r holding its
        start before) with the other ROVs' reservations, and those ROVs (in order)."""
        others = [j for j in self.rovs if j is not r]
        if not others:
            return None, others
        res = [self.reservation(j) for j in others]
        dur = float(traj.duration) + start_delay
        horizon = max([t + dur] + [min(x.t_end, t + dur + 1200.0) for x in res])
        count = int(math.ceil((horizon - t) / SEPARATION_SAMPLE_S)) + 1
        times = t + np.arange(count) * SEPARATION_SAMPLE_S
        own_t = np.clip(times - t - start_delay, 0.0, float(traj.duration))
        moving = own_t < traj.duration
        own = np.empty((count, 3))
        own[:] = traj.sample(float(traj.duration))[0]  # held at its end
        if moving.any():
            own[moving] = [traj.sample(float(s))[0] for s in own_t[moving]]
        return first_conflict(times, own, res, self.keep_apart_m), others

    def keep_out(self, j: RovState, c: Conflict, start: NDArray[np.float64],
                 goal: NDArray[np.float64]) -> Cylinder | None:
        """A keep-out cylinder that routes around the conflict ``c`` with ``j`` (None: j is
        moving; wait instead). Around its point when j holds still, around its helix when it
        inspects; shrunk to leave ``start`` and ``goal`` outside."""
        res = self.reservation(j)
        margin = self.cfg.rrt.margin
        keep = self.keep_apart_m
        if c.t_s >= res.t_end:
            cx, cy, reach = float(c.point[0]), float(c.point[1]), keep
            z_top, z_bottom = float(c.point[2]) + keep, float(c.point[2]) - keep
        elif j.mode == INSPECT and j.helix is not None and isinstance(j.current_action,
                                                                       InspectNet):
            cage = self.sc.cage_by_id[j.current_action.target]
            cx, cy, reach = cage.x, cage.y, float(j.current_action.distance) + keep
            z_top, z_bottom = cage.net_top + keep, cage.net_bottom - keep
        else:
            return None
        centre = np.array([cx, cy])
        room = min(np.linalg.norm(start[:2] - centre), np.linalg.norm(goal[:2] - centre))
        radius = min(reach, room - 0.05) - margin
        if radius <= 0.05:
            return None
        return Cylinder(cx, cy, radius, z_top, z_bottom)

    def wait(self, r: RovState, t: float, seconds: float, reason: str,
             other: str | None = None) -> None:
        """Hold r still at its reference end for ``seconds`` s before trying its current action
        again (mode :data:`WAIT`)."""
        first = r.wait_since is None or r.mode != WAIT or reason != r.wait_reason
        if r.wait_since is None:
            r.wait_since = t
        r.wait_reason = reason
        r.mode = WAIT
        r.seg_start = t
        r.seg_end = t + seconds
        self.tasks[r.i].set_trajectory(HoldTrajectory(tuple(r.end_pos), r.end_yaw), t)
        if first:  # one event per stretch of waiting for one reason
            self.event(t, r.id, "separation_wait", reason=reason, other=other, wait_s=seconds,
                       target=None if r.current_action is None else r.current_action.target)

    def wait_for(self, r: RovState, traj: Trajectory, t: float, c: Conflict,
                 j: RovState) -> float:
        """How long r should wait before ``traj`` to clear the moving ``j``, s: the shortest
        of 1, 2, 4, ... s that clears it, else until j's motion ends."""
        end = self.reservation(j).t_end
        delay = 1.0
        while t + delay < end:
            c2, others = self.conflict_of(r, traj, t, start_delay=delay)
            if c2 is None or others[c2.index] is not j:
                return delay
            delay *= 2.0
        return max(end - t + SEPARATION_SAMPLE_S, 1.0)

    def waited_too_long(self, r: RovState, t: float, c: Conflict, other: RovState) -> bool:
        """True (and an event) when r has waited :data:`MAX_SEPARATION_WAIT_S` for its action."""
        if r.wait_since is None or t - r.wait_since < MAX_SEPARATION_WAIT_S:
            return False
        self.event(t, r.id, "separation_wait_timeout", other=other.id, waited_s=t - r.wait_since,
                   distance_m=c.distance_m, at_s=c.t_s)
        return True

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
        r.wait_since = None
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

    def move_goal(self, r: RovState, a: MoveTo,
                  start: NDArray[np.float64]) -> tuple[NDArray[np.float64], tuple[str, str, int]]:
        """Where ``a`` takes r: the plan's point, or for a docking its slot (the plan's point
        for the station's own slot) or a holding point; and the booking ``(station, kind,
        index)`` (kind ``"none"``: not a station)."""
        if not a.is_docking or a.target not in self.slot_book.stations:
            return np.array(a.point, dtype=float), ("", "none", -1)
        avoid = [self.reservation(j).points[-1] for j in self.rovs
                 if j is not r and j.mode in (DONE, HOLD, WAIT, IDLE)]
        point, kind, index = self.slot_book.choose(r.id, a.target, start, avoid,
                                                   self.keep_apart_m)
        if kind == "slot" and index == 0:
            point = np.array(a.point, dtype=float)
        return point, (a.target, kind, index)

    def start_move(self, r: RovState, a: MoveTo, t: float) -> None:
        """Start ``move_to`` ``a`` at ``t`` (s): an RRT* path from r's reference end, timed, after a
        turn in place, clear of the other ROVs (re-routed or waited for, see the module doc); a
        blocked path replans (or fails the mission after too many)."""
        start = r.end_pos.copy()
        start[2] = min(start[2], 0.0)
        goal, booking = self.move_goal(r, a, start)
        if booking[1] != "slot" and r.queued and np.linalg.norm(goal - start) < 1e-6:
            self.queue_step(r, a, t, goal)  # still no free slot
            return
        extra: list[Cylinder] = []
        for attempt in range(1 + _REROUTES):
            child = self.path_rng.spawn(1)[0]
            try:
                found = plan_path(start, goal, self.obstacles + tuple(extra), self.bounds, child,
                                  self.path_params(start, goal))
            except PlanningError as err:
                if attempt == 0:
                    self.on_blocked_path(r, a, t, err)
                    return
                found = None  # no way around: wait, as for a conflict
            except ValueError as err:
                if attempt == 0:
                    raise MissionError(f"{r.id}: move_to {a.target}: {err}") from err
                found = None
            if found is not None:
                path = found
                leg, traj = self.transit(r, a, start, goal, found)
                c, others = self.conflict_of(r, traj, t)
                if c is None:
                    break
                other = others[c.index]
            if self.waited_too_long(r, t, c, other):
                break  # go on with the last path
            cyl = self.keep_out(other, c, start, goal) if found is not None else None
            if cyl is None or attempt == _REROUTES:
                moving = c.t_s < self.reservation(other).t_end
                delay = self.wait_for(r, traj, t, c, other) if moving else 5.0
                self.wait(r, t, delay, "moving" if moving else "no_route", other.id)
                return
            extra.append(cyl)
        self.commit_move(r, a, t, path, traj, leg, goal, booking)

    def queue_step(self, r: RovState, a: MoveTo, t: float, at: NDArray[np.float64]) -> None:
        """r waits at a holding point of a full station for a free slot. When every slot is
        held by an ROV that is done (parked for good: none will free) it docks at the holding
        point at once (event ``queue_full``); after :data:`MAX_SEPARATION_WAIT_S` of waiting
        too (``queue_timeout``)."""
        by_id = {x.id: x for x in self.rovs}
        for_good = all(by_id[h].mode == DONE for h in self.slot_book.holders(a.target))
        waited = 0.0 if r.wait_since is None else t - r.wait_since
        if not for_good and waited < MAX_SEPARATION_WAIT_S:
            self.wait(r, t, QUEUE_RECHECK_S, "queued")
            return
        self.event(t, r.id, "queue_full" if for_good else "queue_timeout", station=a.target,
                   waited_s=waited, point=[float(v) for v in at])
        r.queued = False
        r.wait_since = None
        r.mode = MOVE  # arrived: the next sequencing step docks it here
        r.goal = at.copy()
        r.hold_since = None
        r.seg_start = t
        r.seg_end = t

    def on_blocked_path(self, r: RovState, a: MoveTo, t: float, err: PlanningError) -> None:
        """No RRT* path for ``a`` at ``t`` (s): r holds and replans (or the mission fails after
        too many blocked paths in a row)."""
        self.event(t, r.id, "blocked_path", target=a.target, error=str(err))
        r.executed.pop()
        r.mode = IDLE
        r.seg_end = math.inf
        r.wait_since = None
        self.tasks[r.i].set_trajectory(HoldTrajectory(tuple(r.end_pos), r.end_yaw), t)
        r.cursor -= 1
        r.blocked += 1
        if r.blocked > self.cfg.max_blocked_replans:
            self.failure = (f"{r.id}: no path to {a.target} after {r.blocked - 1} replan(s) "
                            f"(RRT*: {err})")
            self.event(t, r.id, "replan_failed", reason="blocked_path", error=self.failure)
            return
        self.replan(t, "blocked_path", r)

    def transit(self, r: RovState, a: MoveTo, start: NDArray[np.float64],
                goal: NDArray[np.float64], path: Path) -> tuple[Any, Trajectory]:
        """The timed leg along ``path`` (m) and the trajectory flown (a turn in place first
        when the heading is off by more than 0.05 rad)."""
        final_yaw = None
        nxt = r.actions[r.cursor + 1] if r.cursor + 1 < len(r.actions) else None
        if isinstance(nxt, InspectNet) and nxt.target == a.target:
            final_yaw = self.make_helix(nxt, goal).start_yaw
        speed = self.cfg.cruise_speed if self.capable(r.i) else min(
            self.cfg.cruise_speed, self.cfg.incapable_speed)
        crab = self.water_limit(r.i)
        if crab is None:
            leg: Any = TrapezoidalPolylineTrajectory(
                path.waypoints, speed, self.cfg.accel, final_yaw=final_yaw,
                initial_yaw=r.end_yaw,
            )
        else:
            leg = self.water_leg(r, path, speed, crab, final_yaw)
        traj: Trajectory = leg
        turn = abs((leg.sample(0.0)[2] - r.end_yaw + math.pi) % (2.0 * math.pi) - math.pi)
        if turn > 0.05:  # face the direction of travel first (peak rate 1.5 x turn_rate)
            traj = SequenceTrajectory([
                TurnInPlace(start, r.end_yaw, leg.sample(0.0)[2], turn / self.cfg.turn_rate),
                leg,
            ])
        return leg, traj

    def water_leg(self, r: RovState, path: Path, speed: float, relative_limit: float,
                  final_yaw: float | None) -> WaterHeadingTrajectory:
        """The leg of a vehicle that cannot hold the declared water on its side
        (:meth:`water_limit`): along ``path`` nose into the relative water
        (:class:`WaterHeadingTrajectory`), at the largest ground speed up to ``speed`` (m/s)
        that keeps its speed through the water within ``relative_limit`` (m/s) on every
        segment (:func:`~aquachat.vehicle.authority.transit_speed_limit`; ``speed`` kept
        where no speed does)."""
        water = np.asarray(self.cfg.realistic.water.velocity, dtype=float)[:2]
        held = speed
        for seg in np.diff(np.asarray(path.waypoints, dtype=float), axis=0):
            if math.hypot(seg[0], seg[1]) < 1e-9:
                continue
            s = transit_speed_limit(seg, water, relative_limit, speed)
            if s is not None:
                held = min(held, s)
        base = TrapezoidalPolylineTrajectory(path.waypoints, held, self.cfg.accel,
                                             initial_yaw=r.end_yaw)
        return WaterHeadingTrajectory(base, water, final_yaw=final_yaw,
                                      blend_s=base.profile.t_accel)

    def commit_move(self, r: RovState, a: MoveTo, t: float, path: Path, traj: Trajectory,
                    leg: Any, goal: NDArray[np.float64], booking: tuple[str, str, int]) -> None:
        """Fly ``traj`` from ``t`` (s): book the slot (or release r's), record the path."""
        station, kind, index = booking
        if kind == "none":
            self.slot_book.release(r.id)
        else:
            self.slot_book.book(r.id, station, kind, index)
            if index != 0 or kind != "slot":
                self.event(t, r.id, "slot", station=station, slot_kind=kind, index=index,
                           point=[float(v) for v in goal])
        r.queued = kind == "hold" or (a.is_docking and kind == "none"
                                      and a.target in self.slot_book.stations)
        r.blocked = 0
        r.wait_since = None
        self.paths.append(PathRecord(r.id, a.target, t, np.array(path.raw_waypoints),
                                     np.array(path.waypoints)))
        self.event(t, r.id, "path", target=a.target, length_m=self.paths[-1].length_m,
                   raw_length_m=self.paths[-1].raw_length_m,
                   raw=np.round(path.raw_waypoints, 6).tolist(),
                   shortened=np.round(path.waypoints, 6).tolist())
        if isinstance(leg, WaterHeadingTrajectory):
            self.event(t, r.id, "water_heading", target=a.target,
                       speed_mps=float(leg.base.profile.peak_speed),
                       water_mps=[float(v) for v in leg.water])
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
        c, others = self.conflict_of(r, traj, t)
        if c is not None and not self.waited_too_long(r, t, c, others[c.index]):
            other = others[c.index]
            moving = c.t_s < self.reservation(other).t_end
            delay = self.wait_for(r, traj, t, c, other) if moving else 5.0
            self.wait(r, t, delay, "moving" if moving else "in_the_way", other.id)
            return
        r.wait_since = None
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
        if r.mode == WAIT:  # try the current action again
            a = r.current_action
            if isinstance(a, MoveTo):
                self.start_move(r, a, t)
            elif isinstance(a, InspectNet):
                self.start_inspect(r, a, t)
            return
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
        pos = ned_to_scenario_position(self.believed_eta[r.i, :3])  # the estimate if realistic
        dist = float(np.linalg.norm(pos - r.goal))
        if dist > self.cfg.arrival_tolerance_m:
            if r.hold_since is None:
                r.hold_since = t
            if t - r.hold_since < self.cfg.arrival_timeout_s:
                r.seg_end = t + 0.2  # check again in 0.2 s
                return
            self.event(t, r.id, "arrival_timeout", target=a.target, distance_m=dist)
        if r.queued:  # at a holding point: wait there for a free slot
            self.wait(r, t, QUEUE_RECHECK_S, "queued")
            return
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

