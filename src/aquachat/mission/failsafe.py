"""Safe failure of the mission executor: nothing left stranded without a reason.

Whatever stops the mission -- a replan the planner refuses or gets wrong, no path, a vehicle whose
simulation diverged, a net or another ROV touched -- the executor enters the *failsafe*
(:meth:`Failsafe.fail`): the first failure stays the mission's, a ``failsafe`` event is logged and
every ROV not yet docked is brought to a station:

- an ROV already flying to the station its plan ends at keeps flying there; one recharging at a
  station (or docked) stays there;
- any other ROV aborts what it does (a helix included) and flies from its current reference
  point (on the collision-free path it was tracking) to the nearest station with room (3-D
  distance, ties by station number; room: at most :func:`~aquachat.planning.docking.
  station_capacity` ROVs per station, counting those docked or heading there) by the executor's
  own ``move_to`` machinery (RRT* path around every cage, trapezoidal timing, the slower
  ``incapable_speed`` for an ROV without 4-DOF control); when RRT* finds no path the next
  nearest station is tried, then the ROV is stranded;
- an ROV that cannot move (:meth:`Failsafe.immobile_reason`: its working thrusters, as the
  controller knows them, give no force in some horizontal direction, or none in heave while it
  is below the arrival tolerance from the surface; or its battery is empty) is *stranded* at
  once.

The simulation goes on until every ROV is docked or stranded (or ``max_time_s``). A *stranded*
ROV is parked where it is (state frozen, no thrust, no battery drawn) with its reason, which the
run records as a ``stranded`` event and as its :attr:`~aquachat.mission.results.RovOutcome.
reason`. ROVs are also stranded outside the failsafe: an ROV whose pack is empty
(``battery empty 40 m from docking_station_2``), one the replanner sends to dock that cannot move
(``no thrust in heave after T5,T6 failed``), one whose arrival at its final station timed out
more than the arrival tolerance away, one still out at the time limit; the other ROVs go on with
their plans (a later replan sees the stranded ROV with every thruster failed and gives it no
work). A diverged vehicle (:class:`~aquachat.vehicle.physics.SimulationDivergedError`) is put
back at its last recorded (finite) pose, stranded (``diverged at t = ... s: ...``) and the failsafe
brings the others home; the plant's per-vehicle status says which vehicles diverged.

:class:`Failsafe` is a mixin of :class:`aquachat.mission.executor._Executor`, like
:class:`~aquachat.mission.sequencing.Sequencing` and
:class:`~aquachat.mission.fault_handling.FaultHandling`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from aquachat.guidance.geometry import point_clearance
from aquachat.guidance.trajectory import HoldTrajectory
from aquachat.mission.config import MissionConfig
from aquachat.mission.metrics import DEFAULT_BODY_RADIUS_M
from aquachat.mission.results import MissionError
from aquachat.mission.sequencing import DONE, HOLD, IDLE, INSPECT, MOVE, WAIT, RovState
from aquachat.planning.docking import station_capacity, station_order_key
from aquachat.planning.plan import MoveTo
from aquachat.vehicle.frames import ned_to_scenario_position, ned_to_scenario_yaw
from aquachat.world.models import Scenario

if TYPE_CHECKING:
    from aquachat.guidance.geometry import Cylinder
    from aquachat.mission.battery import BatteryModel
    from aquachat.mission.recording import SampleBuffer
    from aquachat.vehicle.physics import Physics
    from aquachat.vehicle.sim import TrackingTask

__all__ = ["HEAVE_ROW", "Failsafe", "immobile_dofs"]

HEAVE_ROW: int = 2
"""Row of the thruster configuration matrix K that gives heave force (rows X, Y, Z, K, M, N)."""

_TOL = 1e-9


@njit(cache=True)
def any_contact(eta, cyl, parked, radius):  # pragma: no cover - compiled
    """True when some unparked vehicle (NED poses ``eta`` (n, 6)) is closer than ``radius``
    (m) to a cylinder of ``cyl`` (K, 5: cx, cy, radius, z_top, z_bottom, scenario frame) or
    closer than ``2 radius`` to another vehicle (not both parked)."""
    n = eta.shape[0]
    for i in range(n):
        if parked[i]:
            continue
        xs = eta[i, 1]
        ys = eta[i, 0]
        zs = -eta[i, 2]
        for k in range(cyl.shape[0]):
            dr = math.hypot(xs - cyl[k, 0], ys - cyl[k, 1]) - cyl[k, 2]
            dz = max(cyl[k, 4] - zs, zs - cyl[k, 3])
            sd = math.hypot(max(dr, 0.0), max(dz, 0.0)) + min(max(dr, dz), 0.0)
            if sd < radius:
                return True
    for i in range(n):
        for j in range(i + 1, n):
            if parked[i] and parked[j]:
                continue
            d = math.sqrt((eta[i, 0] - eta[j, 0]) ** 2 + (eta[i, 1] - eta[j, 1]) ** 2
                          + (eta[i, 2] - eta[j, 2]) ** 2)
            if d < 2.0 * radius:
                return True
    return False


def immobile_dofs(K: NDArray[np.float64], health: NDArray[np.float64], depth_m: float,
                  surface_tolerance_m: float) -> tuple[str, ...]:
    """Motions an ROV needs to reach a surface station and cannot make (empty: it can move).

    Parameters
    ----------
    K : ndarray (6, m)
        Thruster configuration matrix (rows X, Y, Z, K, M, N).
    health : ndarray (m,)
        Health factors the controller uses (0 = failed).
    depth_m : float
        Depth below the surface, m (positive down).
    surface_tolerance_m : float
        Depth at which the ROV counts as at the surface (no heave needed), m.

    Returns
    -------
    tuple of str
        ``"surge/sway"`` when the working thrusters cannot push in every horizontal direction
        (rank of rows X, Y below 2; yaw may stay uncontrolled, as for an ROV docking under
        rule 6), ``"heave"`` when they give no vertical force and the ROV is deeper than
        ``surface_tolerance_m``.
    """
    work = np.asarray(health, dtype=float) > 0.0
    k = np.asarray(K, dtype=float)[:, work]
    lost: list[str] = []
    horizontal = k[:2]
    if horizontal.size == 0 or np.linalg.matrix_rank(horizontal, tol=_TOL) < 2:
        lost.append("surge/sway")
    if depth_m > surface_tolerance_m and not np.any(np.abs(k[HEAVE_ROW]) > _TOL):
        lost.append("heave")
    return tuple(lost)


class Failsafe:
    """The failsafe and the stranded ROVs of a run (a mixin; the executor owns the state it
    names).

    Attributes
    ----------
    stranded : dict
        ROV index -> why it is stranded (parked where it is, never given work again).
    homing : dict
        ROV index -> station the failsafe sent it to.
    failsafe_t : float or None
        Simulated time the failsafe began, s (None: it did not).
    """

    sc: Scenario
    cfg: MissionConfig
    phys: Physics
    rovs: list[RovState]
    tasks: list[TrackingTask]
    batteries: list[BatteryModel]
    est_health: NDArray[np.float64]
    samples: SampleBuffer
    obstacles: tuple[Cylinder, ...]
    parked: NDArray[np.bool_]
    changed: bool

    # the executor's and the other mixins' (declared for the type checker)
    event: Any
    capable: Any
    ref_now: Any
    next_action: Any
    replan: Any
    finish: Any
    _update_parking: Any

    def _init_failsafe(self) -> None:
        self.stranded: dict[int, str] = {}
        self.homing: dict[int, str] = {}
        self.failsafe_t: float | None = None
        self.failsafe_reason: str | None = None
        self.replan_depth = 0  # > 0 while a replan runs
        self._tried: dict[int, list[str]] = {}
        self._dock_checked: set[int] = set()
        self._contacts: set[tuple[int, ...]] = set()
        self._cage_ids = tuple(c.id for c in self.sc.cages)
        self._cyl = np.array([[c.cx, c.cy, c.radius, c.z_top, c.z_bottom] for c in self.obstacles],
                             dtype=float).reshape(-1, 5)

    # ------------------------------------------------------------------ the mission's failure
    @property
    def failure(self) -> str | None:
        """Why the mission failed (the first failure; later ones are only events)."""
        return getattr(self, "_first_failure", None)

    @failure.setter
    def failure(self, value: str | None) -> None:
        if getattr(self, "_first_failure", None) is None:
            self._first_failure = value

    @property
    def failsafe_active(self) -> bool:
        """The failsafe has begun: every ROV is on its way to a station or stranded."""
        return self.failsafe_t is not None

    def fail(self, t: float, reason: str, rov: str | None = None) -> None:
        """The mission fails at ``t`` (s) for ``reason``: begin the failsafe (once)."""
        self.failure = reason
        if self.failsafe_t is not None:
            return
        self.failsafe_t = float(t)
        self.failsafe_reason = reason
        self.event(t, rov, "failsafe", reason=reason)
        for r in self.rovs:
            self._bring_home(r, t)
        self.changed = True

    # ------------------------------------------------------------------ mobility
    def position_of(self, i: int) -> NDArray[np.float64]:
        """ROV ``i``'s position as the executor knows it (the navigation estimate in realistic
        conditions, else the true state), scenario frame, m."""
        return np.asarray(ned_to_scenario_position(self.believed_eta[i, :3]), dtype=float)

    def nearest_station(self, pos: NDArray[np.float64]) -> tuple[str, float]:
        """Nearest station to ``pos`` (m) and its 3-D distance, m."""
        best = min(
            ((math.dist(pos, s.position), station_order_key(s.id), s.id)
             for s in self.sc.docking_stations),
        )
        return best[2], best[0]

    def immobile_reason(self, i: int) -> str | None:
        """Why ROV ``i`` cannot fly to a station now (None: it can), e.g. ``no thrust in heave
        after T5,T6 failed`` (from the health the controller knows) or ``battery empty``."""
        h = self.est_health[i]
        pos = self.position_of(i)
        lost = immobile_dofs(self.sc.rovs[i].K, h, -float(pos[2]), self.cfg.arrival_tolerance_m)
        if lost:
            failed = [f"T{j + 1}" for j in range(h.shape[0]) if h[j] <= 0.0]
            after = f" after {','.join(failed)} failed" if failed else ""
            return f"no thrust in {' and '.join(lost)}{after}"
        if self.batteries[i].depleted:
            sid, d = self.nearest_station(pos)
            return f"battery empty {d:.0f} m from {sid}"
        return None

    # ------------------------------------------------------------------ stranding
    def strand(self, r: RovState, t: float, reason: str) -> None:
        """ROV ``r`` stays where it is from ``t`` (s) on: parked, with ``reason``."""
        if r.i in self.stranded:
            return
        self.stranded[r.i] = reason
        self.homing.pop(r.i, None)
        pos = self.position_of(r.i)
        sid, d = self.nearest_station(pos)
        if r.mode == INSPECT:
            a = r.current_action
            self.event(t, r.id, "aborted", action="inspect_net",
                       target=None if a is None else a.target)
        r.mode = DONE
        r.seg_end = math.inf
        r.current_action = None
        r.pending = None
        r.docked = False
        yaw = float(ned_to_scenario_yaw(self.believed_eta[r.i, 5]))
        r.end_pos = pos.copy()
        r.end_yaw = yaw
        # the reference holds where it is: what the others' deconfliction sees of it
        self.tasks[r.i].set_trajectory(HoldTrajectory(tuple(pos), yaw), t)
        self.event(t, r.id, "stranded", reason=reason,
                   position=[round(float(v), 6) for v in pos], nearest_station=sid,
                   distance_m=round(d, 6))
        self.changed = True
        if self.failure is None and self.replan_depth == 0:
            self.replan(t, "stranded", r)  # the others' plans avoid it (its blocked cages)

    def strand_immobile(self, t: float) -> None:
        """Strand every ROV without 4-DOF control, not docked, that cannot move at all (its plan
        sends it to dock, rule 6, but its working thrusters cannot take it there)."""
        for r in self.rovs:
            if r.i in self.stranded or (r.mode == DONE and (r.docked or not r.executed)):
                continue
            if self.capable(r.i):
                continue
            why = self.immobile_reason(r.i)
            if why is not None:
                self.strand(r, t, why)

    def on_divergence(self, t: float, error: Exception) -> None:
        """The plant diverged at ``t`` (s): each diverged vehicle goes back to its last recorded
        pose and is stranded; the failsafe brings the others home."""
        phys = self.phys
        status = np.asarray(getattr(phys, "_status", np.zeros(len(self.rovs))))
        bad = [int(i) for i in np.flatnonzero(status)]
        if not bad:  # cannot tell which: every vehicle with a non-finite state
            bad = [i for i in range(len(self.rovs))
                   if not (np.all(np.isfinite(phys.eta[i])) and np.all(np.isfinite(phys.nu[i])))]
        samples = self.samples
        text = str(error)
        for i in bad:
            if samples.n_rec:
                phys.eta[i] = samples.buf[i, samples.n_rec - 1, 1:7]
            else:
                phys.set_pose(i, self.rovs[i].end_pos, self.rovs[i].end_yaw)
            phys.nu[i] = 0.0
            phys.thrust[i] = 0.0
            detail = text.split(": ", 1)[1] if text.startswith(f"vehicle {i}: ") else (
                "non-finite or runaway state")
            self.strand(self.rovs[i], t, f"diverged at t = {t:.2f} s: {detail}")
        self._update_parking()
        self.fail(t, f"simulation diverged: {text}", None)

    def check_batteries(self, t: float) -> None:
        """Strand every moving ROV whose pack is empty at ``t`` (s)."""
        for r in self.rovs:
            if self.batteries[r.i].soc_pct > 0.0 or r.i in self.stranded:
                continue
            if r.mode == DONE and r.docked:
                continue
            pos = self.position_of(r.i)
            a = r.current_action
            if r.mode in (MOVE, WAIT) and isinstance(a, MoveTo) and a.is_docking:
                sid, d = a.target, math.dist(pos, a.point)
            else:
                sid, d = self.nearest_station(pos)
            self.strand(r, t, f"battery empty {d:.0f} m from {sid}")

    def safety_check(self, t: float) -> None:
        """At every recorded step ``t`` (s): an empty pack strands its ROV; a net or another ROV
        touched (:meth:`check_contacts`) begins the failsafe."""
        self.check_batteries(t)
        self.check_contacts(t)

    def check_contacts(self, t: float) -> None:
        """Contacts at ``t`` (s) of the moving ROVs: a net closer than the body radius
        (:data:`~aquachat.mission.metrics.DEFAULT_BODY_RADIUS_M`, the metrics' collision), or
        another ROV's centre closer than two body radii. Each contact is a ``collision`` event
        (once per ROV and net, or pair of ROVs) and fails the mission."""
        parked = self.parked
        radius = DEFAULT_BODY_RADIUS_M
        if not any_contact(self.phys.eta, self._cyl, parked, radius):
            return
        pos = ned_to_scenario_position(self.phys.eta[:, :3])
        clearance = point_clearance(pos, self.obstacles)
        for i in np.flatnonzero((clearance < radius) & ~parked):
            self._contact(t, (int(i),), float(clearance[i]), pos)
        n = pos.shape[0]
        if n > 1:
            d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=2)
            close = np.argwhere(np.triu(d < 2.0 * radius, k=1))
            for i, j in close:
                if not (parked[i] and parked[j]):
                    self._contact(t, (int(i), int(j)), float(d[i, j]), pos)

    def _contact(self, t: float, who: tuple[int, ...], dist: float,
                 pos: NDArray[np.float64]) -> None:
        if len(who) == 1:
            i = who[0]
            per_cage = [float(point_clearance(pos[i:i + 1], [c])[0]) for c in self.obstacles]
            k = int(np.argmin(per_cage))
            key: tuple[int, ...] = (i, -1 - k)
            what = f"{self.rovs[i].id} touched the net of {self._cage_ids[k]}"
            data: dict[str, Any] = {"cage": self._cage_ids[k], "clearance_m": round(dist, 6)}
            limit = f"clearance {dist:.3f} m < body radius {DEFAULT_BODY_RADIUS_M} m"
        else:
            i, j = who
            key = (i, j)
            what = f"{self.rovs[i].id} and {self.rovs[j].id} touched"
            data = {"other": self.rovs[j].id, "distance_m": round(dist, 6)}
            limit = f"centres {dist:.3f} m apart < {2 * DEFAULT_BODY_RADIUS_M:g} m"
        if key in self._contacts:
            return
        self._contacts.add(key)
        self.event(t, self.rovs[i].id, "collision", **data)
        self.fail(t, f"collision at t = {t:.2f} s: {what} ({limit})", self.rovs[i].id)

    def check_arrivals(self) -> list[tuple[RovState, str]]:
        """ROVs that ended at their final station farther than the arrival tolerance from the
        point they were sent to (their arrival timed out), with a reason; each checked once."""
        out = []
        tol = self.cfg.arrival_tolerance_m
        for r in self.rovs:
            if r.i in self._dock_checked or r.i in self.stranded:
                continue
            if not (r.mode == DONE and r.docked and r.goal is not None):
                continue
            self._dock_checked.add(r.i)
            d = math.dist(self.position_of(r.i), r.goal)
            if d > tol:
                out.append((r, f"stopped {d:.1f} m from {r.final_station} (arrival timed out "
                               f"after {self.cfg.arrival_timeout_s:g} s)"))
        return out

    def undock_checked(self, r: RovState) -> None:
        """``r`` got new work: check its next final arrival again."""
        self._dock_checked.discard(r.i)

    def strand_the_rest(self, t: float, why: str) -> None:
        """At the end of the run (time limit): every ROV not docked is stranded, ``why`` plus
        its distance to the station it was heading to (or the nearest)."""
        for r in self.rovs:
            if r.i in self.stranded or (r.mode == DONE and (r.docked or not r.executed)):
                continue
            pos = self.position_of(r.i)
            a = r.current_action
            if isinstance(a, MoveTo) and a.is_docking:
                sid, d = a.target, math.dist(pos, a.point)
            else:
                sid, d = self.nearest_station(pos)
            self.strand(r, t, f"{why} {d:.1f} m from {sid}")

    # ------------------------------------------------------------------ bringing ROVs home
    def _heading_home(self, r: RovState) -> bool:
        """``r`` flies (or waits to fly, :data:`~aquachat.mission.sequencing.WAIT`) to the
        station its plan ends at."""
        a = r.current_action
        return (r.mode in (MOVE, WAIT) and isinstance(a, MoveTo) and a.is_docking
                and r.cursor + 1 >= len(r.actions) and r.pending is None)

    def _bring_home(self, r: RovState, t: float) -> None:
        """Send ``r`` to a station at ``t`` (s), or leave it where it is when it is docked, on
        its way to its final station, or stranded."""
        if r.i in self.stranded:
            return
        if r.docked and r.mode in (DONE, HOLD):
            if r.mode == HOLD or r.actions[r.cursor + 1:] or r.pending:
                r.actions = r.actions[:r.cursor + 1]
                r.pending = None
                self.finish(r, t)
            return
        if r.mode == DONE and not r.executed:
            return  # nothing to do and never left its start (a station)
        if self._heading_home(r):
            a = r.current_action
            assert isinstance(a, MoveTo)
            self.homing[r.i] = a.target
            return
        why = self.immobile_reason(r.i)
        if why is not None:
            self.strand(r, t, why)
            return
        if r.mode == INSPECT:
            a = r.current_action
            self.event(t, r.id, "aborted", action="inspect_net",
                       target=None if a is None else a.target)
        pos, yaw = self.ref_now(r, t)
        r.end_pos = pos
        r.end_pos[2] = min(r.end_pos[2], 0.0)
        r.end_yaw = yaw
        self.send_to_station(r, t)

    def _station_load(self, skip: int) -> dict[str, int]:
        """Station id -> ROVs (other than index ``skip``) docked there or heading there."""
        load: dict[str, int] = {}
        for o in self.rovs:
            if o.i == skip or o.i in self.stranded:
                continue
            sid = self.homing.get(o.i)
            if sid is None and o.docked and o.mode in (DONE, HOLD):
                sid = o.final_station
            if sid is None and self._heading_home(o):
                a = o.current_action
                assert isinstance(a, MoveTo)
                sid = a.target
            if sid is not None:
                load[sid] = load.get(sid, 0) + 1
        return load

    def _station_order(self, r: RovState) -> list[str]:
        """Stations not yet tried for ``r``: nearest with room first, then the full ones."""
        cap = station_capacity(self.sc)
        load = self._station_load(r.i)
        tried = self._tried.get(r.i, [])
        ranked = sorted(
            (math.dist(r.end_pos, s.position), station_order_key(s.id), s.id)
            for s in self.sc.docking_stations if s.id not in tried
        )
        free = [sid for _, _, sid in ranked if load.get(sid, 0) < cap]
        full = [sid for _, _, sid in ranked if load.get(sid, 0) >= cap]
        return free + full

    def send_to_station(self, r: RovState, t: float) -> None:
        """Fly ``r`` from its reference end to the nearest station with room to which RRT*
        finds a path (next nearest when it finds none); stranded when no station is
        reachable."""
        tried = self._tried.setdefault(r.i, [])
        last_error = ""
        for sid in self._station_order(r):
            tried.append(sid)
            st = self.sc.station_by_id[sid]
            x, y, z = st.position
            r.actions = [MoveTo(sid, float(x), float(y), float(z))]
            r.cursor = -1
            r.pending = None
            r.mode = IDLE
            r.blocked = 0
            self.homing[r.i] = sid
            self.undock_checked(r)
            self.event(t, r.id, "failsafe_dock", station=sid,
                       distance_m=round(math.dist(r.end_pos, st.position), 6))
            try:
                self.next_action(r, t)
            except MissionError as err:
                if r.executed and r.mode not in (MOVE, WAIT):
                    r.executed.pop()
                last_error = str(err)
                continue
            if r.mode in (MOVE, WAIT):  # on its way, or waiting for the way to clear
                return
            last_error = "RRT* found no path"
        self.homing.pop(r.i, None)
        self.strand(r, t, f"no collision-free path to any station "
                          f"({', '.join(tried)}: {last_error})")

    def failsafe_step(self, t: float) -> None:
        """While the failsafe runs (each step something changed): an ROV it sent home whose
        path was blocked tries the next station."""
        for r in self.rovs:
            if r.i in self.stranded or r.i not in self.homing:
                continue
            if r.mode == IDLE:
                self.send_to_station(r, t)
