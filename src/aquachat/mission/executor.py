"""Multi-ROV mission executor: a validated plan flown by every ROV at once on one simulated clock.

:func:`run_mission` turns a :class:`~aquachat.planning.plan.Plan` that the validator passes into a
closed-loop simulation of all vehicles (one batched :class:`~aquachat.vehicle.physics.Physics`,
50 Hz control by default, RK4 at 100 Hz), with thruster faults, fault detection, a battery per ROV,
event-triggered replanning and a run record.

Actions (documented choices)
----------------------------
- ``move_to(target, x, y, z)``: an RRT* path (:func:`aquachat.guidance.rrt.plan_path`, all cages
  as obstacles, workspace :meth:`Bounds.from_scenario`) from the ROV's current *reference* point
  (the end of what it tracked before; the vehicle is within its tracking error of it) to the
  point, timed by :class:`~aquachat.guidance.timing.TrapezoidalPolylineTrajectory` at
  ``MissionConfig.cruise_speed`` (0.5 m/s) with ``accel`` (0.1 m/s^2), after a turn in place
  towards the direction of travel (smoothstep yaw at ``turn_rate`` on average, so the yaw
  reference never jumps). When the next action
  inspects the same cage the final yaw is the helix's initial yaw (towards the net centre). Each
  query gets its own generator, spawned in query order from one child of the mission ``rng``.
- ``inspect_net(cage, direction)``: :class:`~aquachat.guidance.helix.HelixTrajectory` of radius
  ``distance`` (3 m) around the cage, pitch ``helix_pitch`` (0.5 m per turn), ``helix_speed``
  (0.25 m/s along the path, as the control benchmark), heading at the net centre, starting at the
  polar angle of the preceding ``move_to`` point. If that point is not the helix start (a
  ``move_to`` z inside the net's range but not at its top/bottom) a straight radial/vertical
  connector leads to it first.
- Arrival: a ``move_to`` ends when its trajectory has ended and the vehicle is within
  ``arrival_tolerance_m`` (0.5 m) of the point; until then the reference holds the point. After
  ``arrival_timeout_s`` (60 s) of holding an ``arrival_timeout`` event is logged and the ROV goes
  on. A helix ends with its trajectory.
- Docking: arriving at a docking station docks. If more actions follow the ROV recharges (the
  physical pack to 100 %, the plan-level battery to ``rules.recharge_level``), holds there for
  ``recharge_time_s`` (default 0: instant) and continues. At its final station the ROV is *done*:
  it is parked (on the charger, state frozen, no thrust; ``park_when_done``) until the mission
  ends or a replan gives it new work.
- The mission ends when every ROV is done (or idle with an empty plan), when ``max_time_s`` is
  reached, or when a replan fails or the simulation diverges (then ``success`` is False).

Faults, detection, battery
--------------------------
Injected faults (:class:`~aquachat.mission.faults.FaultSpec`) change the *plant* at their onset: a
failed thruster is cut (:meth:`Physics.set_health`), a degraded one (health 0 < d < 1) delivers d
times its ESC command. The allocator never sees that truth: it allocates delivered thrust within
``d_est`` times the T200 range and the ESC is commanded ``u / d_est``, with ``d_est`` the health
estimate of a :class:`~aquachat.mission.detection.FaultDetector` fed each control step with
telemetry from the actual thrust (:class:`~aquachat.mission.detection.TelemetryModel`), combined
with the faults the scenario declares (known to the operator from the start).
``MissionConfig.detection="known"`` is an ablation for testing the replanning logic alone: the
operator learns each injected fault ``known_fault_delay_s`` after its onset, without a detector.
The battery (:class:`~aquachat.mission.battery.BatteryModel`) integrates thruster power (T200
fit) plus the hotel load each control step.

Replanning (:mod:`aquachat.mission.replan`)
-------------------------------------------
Triggers: a detected fault (always), the physical state of charge at the end of an action below the
plan-level battery minus ``battery_margin_pct`` (when ``replan_on_battery``), a ``move_to`` whose
RRT* query fails (blocked path). The state is frozen into a :class:`MissionState`; the replanner's
plan is validated against the current-state world (:func:`validate_replan`) before any vehicle
gets it. An ROV that is inspecting and still capable finishes its helix first and starts the new
plan from the helix end; an ROV that is no longer capable (RULES rule 6) aborts at once and its
new plan (one ``move_to`` to a station) starts from where it is; every other ROV switches at once.

Recording
---------
Every ``record_every``-th control step (default 5: 10 Hz) one sample per ROV is stored; the last
step is always stored. With a recorder (:class:`aquachat.mission.records.RunRecorder`) the samples
go to it as the standard columns (:func:`record_columns`) every ``record_flush_s`` simulated
seconds, and every event as it happens (RRT* paths as ``path`` events with their raw and
shortened waypoints, for the figures). :func:`mission_summary` gives the ``summary.json``
content; the caller closes the recorder.

Speed
-----
One batched plant step per control step for all vehicles; per vehicle and step the Python work is
the reference sample, the compiled PID and allocator kernels, and (default) one telemetry sample
plus one detector update. A docked, finished ROV is parked (no control, no telemetry). See
``benchmarks/bench_mission.py`` for the real-time factor.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from aquachat.guidance.geometry import Bounds, obstacles_from_scenario, point_clearance
from aquachat.guidance.helix import HelixTrajectory
from aquachat.guidance.rrt import Path, PlanningError, plan_path
from aquachat.guidance.timing import TrapezoidalPolylineTrajectory
from aquachat.guidance.trajectory import HoldTrajectory, SequenceTrajectory, Trajectory
from aquachat.mission.battery import (
    BLUEROV2_PACK,
    HOTEL_LOAD_W,
    BatteryComparison,
    BatteryModel,
    BatteryPack,
    compare_battery,
)
from aquachat.mission.config import PATH_MARGIN_M, MissionConfig
from aquachat.mission.coverage import NetCoverage
from aquachat.mission.faults import FaultSpec, check_faults, scenario_faults
from aquachat.mission.metrics import MissionMetrics, rov_metrics
from aquachat.mission.replan import (
    ExactReplanner,
    MissionState,
    ReplanError,
    Replanner,
    validate_replan,
)
from aquachat.planning.controllability import is_capable
from aquachat.planning.grammar import parse_plan
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import Action, InspectNet, MoveTo, Plan, RovPlan
from aquachat.planning.rollout import rollout
from aquachat.planning.validator import validate_plan
from aquachat.vehicle.frames import ned_to_scenario_position, ned_to_scenario_yaw
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.physics import Physics, SimulationDivergedError
from aquachat.vehicle.sim import SimResult, TrackingTask, VehicleSpec
from aquachat.vehicle.thruster_config import N_THRUSTERS
from aquachat.vehicle.thrusters import ThrusterParams
from aquachat.world.models import Scenario

__all__ = [
    "MissionConfig",
    "MissionError",
    "MissionEvent",
    "MissionResult",
    "PathRecord",
    "PlanRefused",
    "ReplanRecord",
    "RovOutcome",
    "PATH_MARGIN_M",
    "REFINE_STEP",
    "PHASES",
    "RovTrace",
    "battery_comparisons",
    "mission_summary",
    "record_columns",
    "run_mission",
]

ProgressCallback = Callable[[float, float], None]

REFINE_STEP: float = 0.02
"""Smallest change of a degraded thruster's estimated effectiveness the allocator adopts."""


class _TurnInPlace:
    """Hold a point while the yaw turns from ``yaw0`` to ``yaw1`` (the short way) with a
    smoothstep profile over ``duration`` s (scenario frame; a :class:`Trajectory`)."""

    def __init__(self, position: NDArray[np.float64], yaw0: float, yaw1: float,
                 duration: float) -> None:
        self._p = np.array(position, dtype=float)
        self._y0 = float(yaw0)
        self._d = (yaw1 - yaw0 + math.pi) % (2.0 * math.pi) - math.pi
        self.duration = float(duration)

    def sample(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64], float, float]:
        x = min(max(t / self.duration, 0.0), 1.0) if self.duration > 0 else 1.0
        w = x * x * (3.0 - 2.0 * x)
        rate = 6.0 * x * (1.0 - x) / self.duration * self._d if 0.0 < x < 1.0 else 0.0
        yaw = (self._y0 + w * self._d + math.pi) % (2.0 * math.pi) - math.pi
        return self._p.copy(), np.zeros(3), yaw, rate


class MissionError(RuntimeError):
    """The mission cannot be set up (bad configuration, a start point inside a cage)."""


class PlanRefused(ValueError):
    """The plan does not pass the validator; ``report`` holds the findings."""

    def __init__(self, message: str, report: object) -> None:
        super().__init__(message)
        self.report = report


@dataclass(frozen=True)
class MissionEvent:
    """Something that happened during the run.

    Attributes
    ----------
    t : float
        Simulated time, s.
    rov : str or None
        The ROV concerned (None: the whole mission).
    kind : str
        ``action_start``, ``action_end``, ``docked``, ``recharged``, ``done``,
        ``fault_injected``, ``fault_detected``, ``replan``, ``replan_failed``, ``aborted``,
        ``arrival_timeout``, ``blocked_path``, ``battery_below_plan``, ``diverged``,
        ``time_limit``, ``mission_end``, ``path`` (an RRT* path: ``raw`` and ``shortened``
        waypoint lists, m, and their lengths), ``start``.
    data : dict
        Details (JSON-ready).
    """

    t: float
    rov: str | None
    kind: str
    data: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {"t": self.t, "rov": self.rov, "kind": self.kind, **dict(self.data)}


@dataclass(frozen=True, eq=False)
class PathRecord:
    """One RRT* path of a ``move_to`` (for the figures).

    Attributes
    ----------
    rov, target : str
    t_start : float
        Simulated time the ROV started it, s.
    raw : ndarray (M, 3)
        RRT* tree path before shortening, m.
    shortened : ndarray (N, 3)
        The path flown (shortened, tightened), m.
    """

    rov: str
    target: str
    t_start: float
    raw: NDArray[np.float64]
    shortened: NDArray[np.float64]

    @property
    def length_m(self) -> float:
        """Length of the flown path, m."""
        return float(np.linalg.norm(np.diff(self.shortened, axis=0), axis=1).sum())

    @property
    def raw_length_m(self) -> float:
        """Length of the raw RRT* path, m."""
        return float(np.linalg.norm(np.diff(self.raw, axis=0), axis=1).sum())


@dataclass(frozen=True)
class ReplanRecord:
    """One replanning: when, why, and the plan that came out (in the current-state world)."""

    t: float
    reason: str
    trigger_rov: str | None
    state: MissionState
    plan: Plan


@dataclass(frozen=True, eq=False)
class RovTrace:
    """Recorded time series of one ROV (``record_every`` samples).

    Attributes
    ----------
    sim : SimResult
        Pose, velocities, references, thrust commands and actual thrust, true health.
    health_estimate : ndarray (N, 6)
        Health the allocator used.
    battery_pct : ndarray (N,)
        Physical state of charge, percent.
    plan_battery_pct : ndarray (N,)
        Plan-level battery, percent.
    action_index : ndarray (N,) int
        Index of the action being executed in :attr:`RovOutcome.executed` (-1 before the first,
        ``len(executed)`` once done).
    """

    sim: SimResult
    health_estimate: NDArray[np.float64]
    battery_pct: NDArray[np.float64]
    plan_battery_pct: NDArray[np.float64]
    action_index: NDArray[np.int64]


@dataclass(frozen=True, eq=False)
class RovOutcome:
    """What one ROV did.

    Attributes
    ----------
    rov : str
    cages_inspected : tuple of str
        Cages whose helix it completed, in order.
    executed : tuple of Action
        Actions it started, in order (across replans; an aborted one included).
    final_station : str or None
        Station it docked at last (None if it never docked).
    docked : bool
        It ended docked at the final station of its (last) plan, or had nothing to do.
    energy_wh : float
        Energy drawn from its pack (thrusters + hotel load), Wh.
    battery_end_pct : float
        Physical state of charge at the end, percent.
    min_clearance_m : float
        Least distance of the recorded positions to any net, m (negative: inside a net).
    distance_m : float
        Distance travelled (recorded positions), m.
    trace : RovTrace
    """

    rov: str
    cages_inspected: tuple[str, ...]
    executed: tuple[Action, ...]
    final_station: str | None
    docked: bool
    energy_wh: float
    battery_end_pct: float
    min_clearance_m: float
    distance_m: float
    trace: RovTrace


@dataclass(frozen=True, eq=False)
class MissionResult:
    """Outcome of :func:`run_mission`.

    Attributes
    ----------
    scenario : Scenario
    plan : Plan
        The plan the mission started with.
    final_plan : Plan
        The actions each ROV actually executed (after replans), as a plan.
    rovs : dict
        ROV id -> :class:`RovOutcome`.
    events : tuple of MissionEvent
    replans : tuple of ReplanRecord
    paths : tuple of PathRecord
        Every RRT* path flown, in order.
    success : bool
        Every cage of the intent inspected, every ROV docked, no net touched, no failure.
    failure : str or None
        Why not, when ``success`` is False.
    sim_time_s, wall_time_s : float
    metrics : MissionMetrics or None
        Per-ROV and mission metrics (set once the run has ended).
    """

    scenario: Scenario
    plan: Plan
    final_plan: Plan
    rovs: Mapping[str, RovOutcome]
    events: tuple[MissionEvent, ...]
    replans: tuple[ReplanRecord, ...]
    paths: tuple[PathRecord, ...]
    success: bool
    failure: str | None
    sim_time_s: float
    wall_time_s: float
    intent: MissionIntent | None = None
    metrics: MissionMetrics | None = None

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    @property
    def cages_inspected(self) -> tuple[str, ...]:
        """All cages inspected, ROV by ROV in world order."""
        return tuple(c for o in self.rovs.values() for c in o.cages_inspected)

    @property
    def min_clearance_m(self) -> float:
        """Least clearance of any ROV to any net, m."""
        return min((o.min_clearance_m for o in self.rovs.values()), default=math.inf)

    def events_of(self, kind: str, rov: str | None = None) -> tuple[MissionEvent, ...]:
        """Events of one kind (optionally of one ROV)."""
        return tuple(e for e in self.events if e.kind == kind and (rov is None or e.rov == rov))

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary (per ROV: cages, station, energy, clearance)."""
        return {
            "scenario": self.scenario.id,
            "success": self.success,
            "failure": self.failure,
            "sim_time_s": self.sim_time_s,
            "wall_time_s": self.wall_time_s,
            "real_time_factor": self.real_time_factor,
            "n_replans": len(self.replans),
            "rovs": {
                r: {
                    "cages_inspected": list(o.cages_inspected),
                    "final_station": o.final_station,
                    "docked": o.docked,
                    "energy_wh": o.energy_wh,
                    "battery_end_pct": o.battery_end_pct,
                    "min_clearance_m": o.min_clearance_m,
                    "distance_m": o.distance_m,
                }
                for r, o in self.rovs.items()
            },
        }


# ----------------------------------------------------------------------------------- kernels
# sample layout (per ROV): 0 t | 1:7 eta (NED) | 7:13 nu | 13:16 ref pos (NED) | 16 ref yaw (NED)
# | 17:23 thrust cmd | 23:29 thrust | 29:35 health true | 35:41 health estimate | 41 battery %
# | 42 action index | 43 plan battery % | 44:50 tau demand | 50:56 tau achieved | 56 phase code
_NCOL = 57
PHASES: tuple[str, ...] = ("idle", "transit", "inspect", "dock", "docked")
"""Names of the ``phase`` column codes 0..4 (``dock``: moving to a station)."""


@njit(cache=True)
def _store(buf, r, t, eta, nu, refs, cmd, thr, h_true, h_est, extra, dem, ach):  # pragma: no cover
    for i in range(eta.shape[0]):
        buf[i, r, 0] = t
        for j in range(6):
            buf[i, r, 1 + j] = eta[i, j]
            buf[i, r, 7 + j] = nu[i, j]
            buf[i, r, 17 + j] = cmd[i, j]
            buf[i, r, 23 + j] = thr[i, j]
            buf[i, r, 29 + j] = h_true[i, j]
            buf[i, r, 35 + j] = h_est[i, j]
            buf[i, r, 44 + j] = dem[i, j]
            buf[i, r, 50 + j] = ach[i, j]
        for j in range(3):
            buf[i, r, 13 + j] = refs[i, j]
        buf[i, r, 16] = refs[i, 6]
        buf[i, r, 41] = extra[i, 0]
        buf[i, r, 42] = extra[i, 1]
        buf[i, r, 43] = extra[i, 2]
        buf[i, r, 56] = extra[i, 3]


@njit(cache=True)
def _add_power(thrust, acc):  # pragma: no cover - compiled
    """acc[i] += electrical power of ROV i's thrusters (T200 fit, same as thruster_power)."""
    for i in range(thrust.shape[0]):
        p = 0.0
        for j in range(thrust.shape[1]):
            f = thrust[i, j]
            if f >= 0.0:
                p += 1.00 * f**1.5
            else:
                p += 1.45 * (-f) ** 1.5
        acc[i] += p


# ----------------------------------------------------------------------------------- per ROV
_IDLE, _MOVE, _INSPECT, _HOLD, _DONE = "idle", "move", "inspect", "hold", "done"


class _Rov:
    """Mutable execution state of one ROV (internal)."""

    def __init__(self, index: int, rov_id: str, actions: Sequence[Action]) -> None:
        self.i = index
        self.id = rov_id
        self.actions: list[Action] = list(actions)
        self.cursor = -1
        self.mode = _IDLE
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
        return len(self.executed) - 1 if self.mode != _DONE else len(self.executed)

    @property
    def phase(self) -> int:
        """Code of :data:`PHASES`."""
        if self.mode == _INSPECT:
            return 2
        if self.mode == _MOVE:
            a = self.current_action
            return 3 if isinstance(a, MoveTo) and a.is_docking else 1
        if self.docked:
            return 4
        return 0


def _estimate_duration(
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


class _Executor:
    """The run loop (internal); see :func:`run_mission`."""

    def __init__(
        self,
        scenario: Scenario,
        plan: Plan,
        intent: MissionIntent,
        faults: Sequence[FaultSpec],
        rng: np.random.Generator,
        cfg: MissionConfig,
        replanner: Replanner,
        recorder: Any,
        progress: ProgressCallback | None,
    ) -> None:
        self.sc = scenario
        self.plan = plan
        self.intent = intent
        self.cfg = cfg
        self.replanner = replanner
        self.recorder = recorder
        self.progress = progress
        self.obstacles = obstacles_from_scenario(scenario)
        self.bounds = Bounds.from_scenario(scenario)
        r_path, r_tel, r_cur = rng.spawn(3)
        self.path_rng = r_path
        self.tel_rng = r_tel
        self.cur_rng = r_cur
        self.events: list[MissionEvent] = []
        self.paths: list[PathRecord] = []
        self.replans: list[ReplanRecord] = []
        self.failure: str | None = None
        n = len(scenario.rovs)
        self.n = n
        params = BlueROV2Params()
        thr = ThrusterParams()
        self.thr = thr
        kmats = np.stack([r.K for r in scenario.rovs])
        self.phys = Physics(n, params, thr, kmats, dt=cfg.dt, substeps=cfg.substeps)
        pack = (
            BLUEROV2_PACK
            if cfg.battery_capacity_wh is None
            else BatteryPack(nominal_voltage_v=14.8, capacity_ah=cfg.battery_capacity_wh / 14.8)
        )
        hotel = HOTEL_LOAD_W if cfg.hotel_w is None else cfg.hotel_w
        self.rovs: list[_Rov] = []
        self.tasks: list[TrackingTask] = []
        self.batteries = []
        # known (scenario-declared) and injected faults
        declared = scenario_faults(scenario)
        self.known_health = np.ones((n, N_THRUSTERS))
        for f in declared:
            self.known_health[scenario.rov_ids.index(f.rov), f.index] = f.health
        self.injected = list(check_faults(faults, scenario))
        self.true_health = self.known_health.copy()
        self.est_health = self.known_health.copy()
        # Effectiveness model of a degraded thruster (0 < d < 1): it delivers d times the lagged
        # ESC command (a fouled or damaged propeller), so its range is d times the T200 range as in
        # the paper's u_min d <= u <= u_max d. The plant applies d to the ESC command; the
        # allocator works in delivered thrust with the *estimated* d and the ESC is commanded
        # u / d_est. A failed thruster (d = 0) is cut in the plant (Physics.set_health).
        self.efficiency = np.ones((n, N_THRUSTERS))
        self.cmd_scale = np.ones((n, N_THRUSTERS))
        self.degraded_true = False
        self.degraded_est = False
        for i, rv in enumerate(scenario.rovs):
            pos = np.array(rv.position, dtype=float)
            acts = plan[rv.id].actions if rv.id in plan.rovs else ()
            yaw0 = 0.0
            if acts and isinstance(acts[0], MoveTo):
                d = np.array(acts[0].point) - pos
                if math.hypot(d[0], d[1]) > 1e-6:
                    yaw0 = math.atan2(d[1], d[0])
            spec = VehicleSpec(HoldTrajectory(tuple(pos), yaw0), K=rv.K)
            task = TrackingTask(spec, params, thr, cfg.dt)
            self.tasks.append(task)
            self.phys.set_pose(i, pos, yaw0)
            self._apply_true_health(i)
            self._set_estimate(i, self.known_health[i])
            r = _Rov(i, rv.id, acts)
            r.end_pos = pos.copy()
            r.end_yaw = yaw0
            r.plan_battery = intent.start_battery(scenario, rv.id)
            self.rovs.append(r)
            self.batteries.append(BatteryModel(pack, rv.battery, hotel))
        self.detectors: list[Any] = []
        self.telemetry: Any = None
        if cfg.detection == "detector":
            from aquachat.mission.detection import (
                DetectorParams,
                FaultDetector,
                TelemetryModel,
            )

            dp = cfg.detector_params if cfg.detector_params is not None else DetectorParams()
            self.telemetry = TelemetryModel()
            self.detectors = [
                FaultDetector(dp, cfg.dt * cfg.telemetry_every, thrusters=thr) for _ in range(n)
            ]
        self.pending_known: list[tuple[float, FaultSpec]] = []
        self.generation = 0
        self.t = 0.0
        self.total_estimate = max(
            (_estimate_duration(scenario, r.end_pos, r.actions, cfg) for r in self.rovs),
            default=0.0,
        )

    # ------------------------------------------------------------------ events / helpers
    def event(self, t: float, rov: str | None, kind: str, **data: Any) -> None:
        ev = MissionEvent(float(t), rov, kind, data)
        self.events.append(ev)
        if self.recorder is not None:
            self.recorder.event(float(t), rov, kind, **data)

    def ref_now(self, r: _Rov, t: float) -> tuple[NDArray[np.float64], float]:
        task = self.tasks[r.i]
        pos, _, yaw, _ = task.trajectory.sample(t - task.trajectory_start)
        return np.array(pos, dtype=float), float(yaw)

    def capable(self, i: int) -> bool:
        return is_capable(self.sc.rovs[i].K, self.est_health[i])

    # ------------------------------------------------------------------ action sequencing
    def next_action(self, r: _Rov, t: float) -> None:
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

    def finish(self, r: _Rov, t: float) -> None:
        self.changed = True
        r.mode = _DONE
        r.seg_end = math.inf
        r.current_action = None
        self.tasks[r.i].set_trajectory(HoldTrajectory(tuple(r.end_pos), r.end_yaw), t)
        self.event(t, r.id, "done", station=r.final_station, docked=r.docked)

    def start_move(self, r: _Rov, a: MoveTo, t: float) -> None:
        goal = np.array(a.point, dtype=float)
        start = r.end_pos.copy()
        start[2] = min(start[2], 0.0)
        child = self.path_rng.spawn(1)[0]
        try:
            path: Path = plan_path(start, goal, self.obstacles, self.bounds, child, self.cfg.rrt)
        except PlanningError as err:
            self.event(t, r.id, "blocked_path", target=a.target, error=str(err))
            r.executed.pop()
            r.mode = _IDLE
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
                _TurnInPlace(start, r.end_yaw, leg.sample(0.0)[2], turn / self.cfg.turn_rate),
                leg,
            ])
        self.paths.append(PathRecord(r.id, a.target, t, np.array(path.raw_waypoints),
                                     np.array(path.waypoints)))
        self.event(t, r.id, "path", target=a.target, length_m=self.paths[-1].length_m,
                   raw_length_m=self.paths[-1].raw_length_m,
                   raw=np.round(path.raw_waypoints, 6).tolist(),
                   shortened=np.round(path.waypoints, 6).tolist())
        self.tasks[r.i].set_trajectory(traj, t)
        r.mode = _MOVE
        r.goal = goal
        r.hold_since = None
        r.seg_start = t
        r.seg_end = t + traj.duration
        r.end_pos = goal.copy()
        r.end_yaw = float(leg.sample(leg.duration)[2])

    def make_helix(self, a: InspectNet, at: NDArray[np.float64]) -> HelixTrajectory:
        c = self.sc.cage_by_id[a.target]
        theta0 = math.atan2(at[1] - c.y, at[0] - c.x)
        return HelixTrajectory(
            center=(c.x, c.y), radius=float(a.distance), z_top=c.net_top, z_bottom=c.net_bottom,
            pitch=self.cfg.helix_pitch, speed=self.cfg.helix_speed, direction=a.direction,
            theta0=theta0, ccw=self.cfg.helix_ccw,
        )

    def start_inspect(self, r: _Rov, a: InspectNet, t: float) -> None:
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
        r.mode = _INSPECT
        r.helix = helix
        r.seg_start = t
        r.seg_end = t + traj.duration
        end, _, yaw, _ = helix.sample(helix.duration)
        r.end_pos = np.array(end, dtype=float)
        r.end_yaw = float(yaw)

    def on_segment_time(self, r: _Rov, t: float) -> None:
        """Called once t >= r.seg_end: arrival checks and action completion."""
        if r.mode == _INSPECT:
            a = r.current_action
            assert isinstance(a, InspectNet)
            r.cages_done.append(a.target)
            r.plan_battery -= self.sc.rules.inspection_cost
            self.event(t, r.id, "action_end", index=len(r.executed) - 1, action=a.kind,
                       target=a.target)
            r.mode = _IDLE
            if not self.check_battery(r, t):
                self.next_action(r, t)
            return
        if r.mode == _HOLD:  # recharge hold finished
            self.next_action(r, t)
            return
        if r.mode != _MOVE:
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
                    r.mode = _HOLD
                    r.seg_end = t + self.cfg.recharge_time_s
                    self.tasks[r.i].set_trajectory(HoldTrajectory(tuple(r.end_pos), r.end_yaw), t)
                    return
        r.mode = _IDLE
        if not self.check_battery(r, t):
            self.next_action(r, t)

    def recharge(self, r: _Rov, t: float) -> None:
        self.batteries[r.i].recharge(100.0)
        r.plan_battery = max(r.plan_battery, self.sc.rules.recharge_level)
        self.event(t, r.id, "recharged", battery_pct=self.batteries[r.i].soc_pct)

    def check_battery(self, r: _Rov, t: float) -> bool:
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

    # ------------------------------------------------------------------ faults
    def inject(self, f: FaultSpec, t: float) -> None:
        i = self.sc.rov_ids.index(f.rov)
        self.true_health[i, f.index] = f.health
        self._apply_true_health(i)
        self.event(t, f.rov, "fault_injected", thruster=f.thruster, health=f.health)
        if self.cfg.detection == "known":
            self.pending_known.append((t + self.cfg.known_fault_delay_s, f))

    def _apply_true_health(self, i: int) -> None:
        """Plant side: failed thrusters cut, degraded ones deliver d times their command."""
        d = self.true_health[i]
        self.phys.set_health(i, np.where(d > 0.0, 1.0, 0.0))
        self.efficiency[i] = np.where(d > 0.0, d, 1.0)
        self.degraded_true = bool(np.any(self.efficiency != 1.0))

    def _set_estimate(self, i: int, est: NDArray[np.float64]) -> None:
        """Controller side: allocate delivered thrust within est * limits, command u / est."""
        self.est_health[i] = est
        self.tasks[i].set_health_estimate(est)
        self.cmd_scale[i] = np.where((est > 0.0) & (est < 1.0), 1.0 / np.maximum(est, 1e-12),
                                     1.0)
        self.degraded_est = bool(np.any(self.cmd_scale != 1.0))

    def _refine_estimate(self, i: int, health: NDArray[np.float64]) -> None:
        """Adopt the detector's refined effectiveness of thrusters already declared degraded
        (changes above :data:`REFINE_STEP` only; no replan: capability does not change)."""
        est = self.est_health[i]
        mask = (est > 0.0) & (est < 1.0) & (health > 0.0) & (np.abs(health - est) > REFINE_STEP)
        if np.any(mask):
            new = est.copy()
            new[mask] = np.minimum(health[mask], self.known_health[i][mask])
            self._set_estimate(i, new)

    def on_detection(self, i: int, t: float, thruster: int, health: float, kind: str) -> None:
        r = self.rovs[i]
        est = self.est_health[i].copy()
        est[thruster - 1] = min(health, self.known_health[i, thruster - 1])
        self._set_estimate(i, est)
        self.event(t, r.id, "fault_detected", thruster=thruster, health_estimate=health,
                   detection=kind)
        if r.mode == _DONE and r.docked:
            return  # a docked ROV with nothing to do: the new health matters at the next replan
        self.replan(t, "fault", r)

    # ------------------------------------------------------------------ replanning
    def replan(self, t: float, reason: str, trigger: _Rov) -> None:
        if self.failure is not None:
            return
        self.generation += 1
        gen = self.generation
        positions: dict[str, tuple[float, float, float]] = {}
        batteries: dict[str, float] = {}
        health: dict[str, tuple[float, ...]] = {}
        done = [c for r in self.rovs for c in r.cages_done]
        in_progress: dict[str, str] = {}
        docked_at: dict[str, str] = {}
        finishing: set[int] = set()
        for r in self.rovs:
            health[r.id] = tuple(float(v) for v in self.est_health[r.i])
            cap = self.capable(r.i)
            bat = r.plan_battery
            if r.mode == _INSPECT and cap:
                a = r.current_action
                assert isinstance(a, InspectNet)
                positions[r.id] = tuple(float(v) for v in r.end_pos)  # type: ignore[assignment]
                in_progress[r.id] = a.target
                done.append(a.target)
                bat -= self.sc.rules.inspection_cost
                finishing.add(r.i)
            elif r.docked and r.mode in (_DONE, _HOLD) and r.final_station is not None:
                st = self.sc.station_by_id[r.final_station]
                positions[r.id] = st.position
                docked_at[r.id] = st.id
                bat = max(bat, self.sc.rules.recharge_level)
            else:
                pos, _ = self.ref_now(r, t)
                positions[r.id] = (float(pos[0]), float(pos[1]), min(float(pos[2]), 0.0))
            batteries[r.id] = bat
        state = MissionState(
            scenario=self.sc, intent=self.intent, t_s=float(t), reason=reason,
            trigger_rov=trigger.id, positions=positions, batteries=batteries, health=health,
            cages_done=tuple(done), cages_in_progress=in_progress, docked_at=docked_at,
        )
        try:
            new_plan = self.replanner(state)
            if not isinstance(new_plan, Plan):
                raise ReplanError(f"the replanner returned {type(new_plan).__name__}, not a Plan")
            validate_replan(new_plan, state)
        except Exception as err:  # any planner failure ends the mission cleanly, recorded
            self.event(t, trigger.id, "replan_failed", reason=reason, error=str(err))
            self.failure = f"replanning at t = {t:.2f} s ({reason}) failed: {err}"
            return
        self.replans.append(ReplanRecord(float(t), reason, trigger.id, state, new_plan))
        self.event(t, trigger.id, "replan", reason=reason,
                   plan={k: [a.kind + ":" + a.target for a in v.actions]
                         for k, v in new_plan.items()})
        for r in self.rovs:
            if self.generation != gen or self.failure is not None:
                return  # a nested replan (a blocked path while installing) superseded this one
            acts = list(new_plan[r.id].actions) if r.id in new_plan.rovs else []
            if r.i in finishing:
                r.pending = acts
                continue
            if r.mode == _INSPECT:  # incapable: abort the helix
                a = r.current_action
                self.event(t, r.id, "aborted", action="inspect_net",
                           target=None if a is None else a.target)
            if r.id in docked_at:
                r.plan_battery = batteries[r.id]
                if acts:
                    self.recharge(r, t)
            pos, yaw = self.ref_now(r, t)
            r.end_pos = pos
            r.end_pos[2] = min(r.end_pos[2], 0.0)
            r.end_yaw = yaw
            if r.id in docked_at:
                r.end_pos = np.array(self.sc.station_by_id[docked_at[r.id]].position)
            r.actions = acts
            r.cursor = -1
            r.pending = None
            if r.mode == _DONE and not acts:
                continue
            r.mode = _IDLE
            self.next_action(r, t)
        self.total_estimate = t + max(
            (_estimate_duration(self.sc, r.end_pos, r.actions[max(r.cursor, 0):], self.cfg)
             for r in self.rovs), default=0.0)

    # ------------------------------------------------------------------ main loop
    def run(self) -> MissionResult:
        cfg = self.cfg
        wall0 = time.perf_counter()
        n = self.n
        phys = self.phys
        tasks = self.tasks
        rovs = self.rovs
        dt = cfg.dt
        cmd = phys.command_buffer
        dem = np.zeros((n, 6))
        ach = np.zeros((n, 6))
        refs = np.zeros((n, 8))
        extra = np.zeros((n, 4))
        power_acc = np.zeros(n)
        cap = 4096
        buf = np.zeros((n, cap, _NCOL))
        n_rec = 0
        n_flushed = 0
        flush_rows = max(1, int(round(cfg.record_flush_s / (dt * cfg.record_every))))
        tau_d = phys.disturbance_buffer
        cur = cfg.current
        use_current = cur is not None and cur.active
        gust = np.zeros((n, 2))
        faults = self.injected
        fi = 0
        next_fault_t = faults[0].at_s - 1e-9 if faults else math.inf
        next_seg_t = -math.inf
        max_steps = int(math.ceil(cfg.max_time_s / dt))
        rec_every = cfg.record_every
        detect = self.cfg.detection == "detector"
        tel_every = cfg.telemetry_every
        detectors = self.detectors
        tel = self.telemetry
        tel_rng = self.tel_rng
        since_power = 0
        progress_every = max(1, int(round(1.0 / dt)))
        for r in rovs:
            self.event(0.0, r.id, "start", position=[float(v) for v in r.end_pos],
                       battery_pct=self.batteries[r.i].soc_pct, plan_battery_pct=r.plan_battery)
            if r.mode == _IDLE and r.cursor == -1 and self.failure is None:
                self.next_action(r, 0.0)
        k = 0
        ended = False
        diverged = False
        prev_cmd = np.zeros((n, 6))
        parked = np.zeros(n, dtype=bool)
        park_eta = np.zeros((n, 6))
        parked_idx: list[int] = []
        active = list(rovs)
        self.changed = True
        while True:
            t = k * dt
            # faults whose onset has come
            if t >= next_fault_t:
                while fi < len(faults) and faults[fi].at_s <= t + 1e-9:
                    self.inject(faults[fi], t)
                    fi += 1
                next_fault_t = faults[fi].at_s - 1e-9 if fi < len(faults) else math.inf
            # detection: telemetry of the thrust produced over the last step
            if k > 0:
                if detect and k % tel_every == 0:
                    for r in active:
                        i = r.i
                        tm = tel.measure(phys.thrust[i], prev_cmd[i], self.true_health[i],
                                         tel_rng)
                        for d in detectors[i].update(t, prev_cmd[i], tm):
                            if self.known_health[i, d.index] < 1.0 and d.kind == "failed":
                                continue
                            if d.health_estimate < self.est_health[i, d.index] - 1e-9:
                                self.on_detection(i, t, d.thruster, d.health_estimate, d.kind)
                        if self.degraded_est:
                            self._refine_estimate(i, detectors[i].health)
                elif self.pending_known:
                    due = [p for p in self.pending_known if p[0] <= t + 1e-9]
                    if due:
                        self.pending_known = [p for p in self.pending_known if p[0] > t + 1e-9]
                        for _, f in due:
                            i = self.sc.rov_ids.index(f.rov)
                            self.on_detection(i, t, f.thruster, f.health, "known")
            # action sequencing
            if t >= next_seg_t or self.changed:
                for r in rovs:
                    if t >= r.seg_end - 1e-9:
                        self.on_segment_time(r, t)
                next_seg_t = min(r.seg_end for r in rovs) - 1e-9
            changed = self.changed
            if changed:
                self.changed = False
                for r in rovs:
                    p = r.mode == _DONE and r.docked and cfg.park_when_done
                    if p and not parked[r.i]:
                        park_eta[r.i] = phys.eta[r.i]
                        phys.nu[r.i] = 0.0
                        phys.thrust[r.i] = 0.0
                    parked[r.i] = p
                parked_idx = [int(i) for i in np.flatnonzero(parked)]
                active = [r for r in rovs if not parked[r.i]]
            if self.failure is not None:
                ended = True
            elif changed and all(r.mode == _DONE for r in rovs):
                ended = True
            elif k >= max_steps:
                self.failure = f"time limit {cfg.max_time_s:g} s reached"
                self.event(t, None, "time_limit", max_time_s=cfg.max_time_s)
                ended = True
            # control (a parked ROV: no command, frozen state)
            for i in range(n):
                if parked[i]:
                    cmd[i] = 0.0
                    dem[i] = 0.0
                    ach[i] = 0.0
                    continue
                tasks[i].command_into(phys.eta[i], phys.nu[i], t, cmd[i], dem[i], ach[i])
                if self.degraded_est:
                    cmd[i] *= self.cmd_scale[i]  # ESC command for the estimated effectiveness
            if k % rec_every == 0 or ended:
                if since_power:
                    for r in rovs:
                        if not parked[r.i]:
                            self.batteries[r.i].step(power_acc[r.i] / since_power,
                                                     since_power * dt)
                    power_acc[:] = 0.0
                    since_power = 0
                if n_rec == cap:
                    cap *= 2
                    nb = np.zeros((n, cap, _NCOL))
                    nb[:, :n_rec] = buf[:, :n_rec]
                    buf = nb
                for r in rovs:
                    if not parked[r.i]:
                        refs[r.i] = tasks[r.i].ref  # the reference of this step's command
                    extra[r.i, 0] = self.batteries[r.i].soc_pct
                    extra[r.i, 1] = r.exec_index
                    extra[r.i, 2] = r.plan_battery
                    extra[r.i, 3] = r.phase
                _store(buf, n_rec, t, phys.eta, phys.nu, refs, cmd, phys.thrust,
                       self.true_health, self.est_health, extra, dem, ach)
                n_rec += 1
                if self.recorder is not None and n_rec - n_flushed >= flush_rows:
                    self.append_records(buf, n_flushed, n_rec)
                    n_flushed = n_rec
            if ended:
                break
            if self.progress is not None and k % progress_every == 0:
                self.progress(t, max(self.total_estimate, t))
            if use_current:
                assert cur is not None
                cur.disturbance_into(phys.eta, gust, dt, self.cur_rng, tau_d)
            if detect:
                prev_cmd[:] = cmd
            if self.degraded_true:
                cmd *= self.efficiency  # what degraded propellers deliver of their command
            try:
                phys.step(cmd, tau_d)
            except SimulationDivergedError as err:
                self.failure = f"simulation diverged: {err}"
                self.event(phys.time, None, "diverged", error=str(err))
                diverged = True
                ended = True
            if parked_idx:
                for i in parked_idx:
                    phys.eta[i] = park_eta[i]
                    phys.nu[i] = 0.0
                    phys.thrust[i] = 0.0
            _add_power(phys.thrust, power_acc)
            since_power += 1
            k += 1
            if diverged:
                break
        if self.recorder is not None and n_rec > n_flushed:
            self.append_records(buf, n_flushed, n_rec)
        sim_time = k * dt
        wall = time.perf_counter() - wall0
        if self.progress is not None:
            self.progress(sim_time, sim_time)
        return self.result(buf[:, :n_rec], sim_time, wall)

    def append_records(self, buf: NDArray[np.float64], a: int, b: int) -> None:
        for rv in self.rovs:
            self.recorder.append(rv.id, **record_columns(buf[rv.i, a:b]))

    # ------------------------------------------------------------------ result
    def result(self, buf: NDArray[np.float64], sim_time: float, wall: float) -> MissionResult:
        outcomes: dict[str, RovOutcome] = {}
        for r in self.rovs:
            b = buf[r.i]
            sim = _sim_result(b)
            trace = RovTrace(sim, b[:, 35:41].copy(), b[:, 41].copy(), b[:, 43].copy(),
                             b[:, 42].astype(np.int64))
            clearance = (
                float(np.min(point_clearance(sim.position, self.obstacles)))
                if sim.t.size else math.inf
            )
            dist = float(np.linalg.norm(np.diff(sim.position, axis=0), axis=1).sum())
            bat = self.batteries[r.i]
            outcomes[r.id] = RovOutcome(
                rov=r.id,
                cages_inspected=tuple(r.cages_done),
                executed=tuple(r.executed),
                final_station=r.final_station,
                docked=r.mode == _DONE and (r.docked or not r.executed),
                energy_wh=float(bat.energy_used_wh),
                battery_end_pct=float(bat.soc_pct),
                min_clearance_m=clearance,
                distance_m=dist,
                trace=trace,
            )
        final_plan = Plan({r.id: RovPlan(tuple(r.executed)) for r in self.rovs})
        failure = self.failure
        if failure is None:
            missing = [c for c in self.intent.cages
                       if c not in {x for o in outcomes.values() for x in o.cages_inspected}]
            undocked = [o.rov for o in outcomes.values() if not o.docked]
            touched = [o.rov for o in outcomes.values() if o.min_clearance_m <= 0.0]
            if touched:
                failure = f"net touched by {', '.join(touched)}"
            elif undocked:
                failure = f"not docked: {', '.join(undocked)}"
            elif missing:
                failure = f"cages not inspected: {', '.join(missing)}"
        res = MissionResult(
            scenario=self.sc,
            plan=self.plan,
            final_plan=final_plan,
            rovs=outcomes,
            events=tuple(self.events),
            replans=tuple(self.replans),
            paths=tuple(self.paths),
            success=failure is None,
            failure=failure,
            sim_time_s=sim_time,
            wall_time_s=wall,
            intent=self.intent,
        )
        metrics = _metrics(res)
        if failure is None and metrics.n_collisions:
            bad = [r.rov_id for r in metrics.rovs if r.collided]
            failure = f"closer to a net than the body radius: {', '.join(bad)}"
        self.event(sim_time, None, "mission_end", success=failure is None, failure=failure)
        return replace(res, metrics=metrics, success=failure is None, failure=failure,
                       events=tuple(self.events))


def _sim_result(b: NDArray[np.float64]) -> SimResult:
    return SimResult(
        t=b[:, 0].copy(),
        position=ned_to_scenario_position(b[:, 1:4]),
        yaw=ned_to_scenario_yaw(b[:, 6]),
        roll=b[:, 4].copy(),
        pitch=b[:, 5].copy(),
        body_velocity=b[:, 7:13].copy(),
        reference_position=ned_to_scenario_position(b[:, 13:16]),
        reference_yaw=ned_to_scenario_yaw(b[:, 16]),
        thrust_cmd=b[:, 17:23].copy(),
        thrust=b[:, 23:29].copy(),
        tau_demand=b[:, 44:50].copy(),
        tau_achieved=b[:, 50:56].copy(),
        health=b[:, 29:35].copy(),
    )


def record_columns(b: NDArray[np.float64]) -> dict[str, NDArray[Any]]:
    """Stored samples (M, _NCOL) of one ROV as the run record's standard columns
    (:data:`aquachat.mission.records.DEFAULT_COLUMNS`; scenario frame)."""
    pos = ned_to_scenario_position(b[:, 1:4])
    ref = ned_to_scenario_position(b[:, 13:16])
    yaw = ned_to_scenario_yaw(b[:, 6])
    ref_yaw = ned_to_scenario_yaw(b[:, 16])
    cols: dict[str, NDArray[Any]] = {
        "t": b[:, 0].copy(),
        "x": pos[:, 0], "y": pos[:, 1], "z": pos[:, 2],
        "roll": b[:, 4].copy(), "pitch": b[:, 5].copy(), "yaw": yaw,
    }
    for j, name in enumerate(("u", "v", "w", "p", "q", "r")):
        cols[name] = b[:, 7 + j].copy()
    cols.update({"ref_x": ref[:, 0], "ref_y": ref[:, 1], "ref_z": ref[:, 2], "ref_yaw": ref_yaw})
    cols.update({
        "err_x": ref[:, 0] - pos[:, 0], "err_y": ref[:, 1] - pos[:, 1],
        "err_z": ref[:, 2] - pos[:, 2],
        "err_yaw": (ref_yaw - yaw + math.pi) % (2 * math.pi) - math.pi,
    })
    for j in range(N_THRUSTERS):
        cols[f"thrust_cmd_{j + 1}"] = b[:, 17 + j].copy()
    for j in range(N_THRUSTERS):
        cols[f"thrust_{j + 1}"] = b[:, 23 + j].copy()
    for j in range(N_THRUSTERS):
        cols[f"health_true_{j + 1}"] = b[:, 29 + j].copy()
    for j in range(N_THRUSTERS):
        cols[f"health_est_{j + 1}"] = b[:, 35 + j].copy()
    cols["battery_pct"] = b[:, 41].copy()
    cols["action_index"] = b[:, 42].astype(np.int64)
    cols["phase"] = np.array([PHASES[int(c)] for c in b[:, 56]], dtype=object)
    return cols


def run_mission(
    scenario: Scenario,
    plan: Plan,
    *,
    intent: MissionIntent | None = None,
    faults: Sequence[FaultSpec] = (),
    rng: np.random.Generator,
    config: MissionConfig | None = None,
    replanner: Replanner | None = None,
    recorder: Any = None,
    progress: ProgressCallback | None = None,
) -> MissionResult:
    """Fly a validated plan with every ROV at once (see the module docstring).

    Parameters
    ----------
    scenario : Scenario
        The world.
    plan : Plan
        A plan that :func:`~aquachat.planning.validator.validate_plan` passes for ``scenario``
        and ``intent``.
    intent : MissionIntent, optional
        What the mission must do (default: inspect every cage).
    faults : sequence of FaultSpec
        Faults injected during the run (onset in simulated seconds).
    rng : numpy.random.Generator
        The only source of randomness (RRT*, telemetry noise, current gusts).
    config : MissionConfig, optional
    replanner : Replanner, optional
        Called on a trigger; default :class:`~aquachat.mission.replan.ExactReplanner`.
    recorder : object, optional
        A run recorder with ``event(t, rov, kind, **data)`` and ``append(rov, **columns)``
        (:class:`aquachat.mission.records.RunRecorder`); the caller opens and closes it.
    progress : callable(sim_t, total_estimate), optional
        Called about once per simulated second.

    Returns
    -------
    MissionResult

    Raises
    ------
    PlanRefused
        The validator rejects the plan (the message lists the errors).
    MissionError
        A path end point is outside the workspace or inside a cage.
    """

    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    cfg = config if config is not None else MissionConfig()
    if intent is None:
        intent = MissionIntent.inspect_all(scenario)
    report = validate_plan(plan, scenario, intent)
    if not report.valid:
        raise PlanRefused(
            "the plan does not pass the validator: "
            + "; ".join(f.to_line() for f in report.errors),
            report,
        )
    if not isinstance(plan, Plan):
        plan = parse_plan(plan)
    rp = replanner if replanner is not None else ExactReplanner(cfg.replan_time_limit_s)
    ex = _Executor(scenario, plan, intent, faults, rng, cfg, rp, recorder, progress)
    return ex.run()


def _metrics(result: MissionResult) -> MissionMetrics:
    """:class:`~aquachat.mission.metrics.MissionMetrics` of a run (coverage from the traces)."""
    sc = result.scenario
    obstacles = obstacles_from_scenario(sc)
    per_rov = []
    covs = []
    for rov_id, o in result.rovs.items():
        sim = o.trace.sim
        cov = NetCoverage.from_scenario(sc)
        if sim.t.size:
            cov.update(sim.position, sim.yaw)
        covs.append(cov)
        intended_station = next(
            (a.target for a in reversed(o.executed) if isinstance(a, MoveTo) and a.is_docking),
            None,
        )
        per_rov.append(rov_metrics(
            rov_id, sim.t, sim.position, sim.yaw, sim.reference_position, sim.reference_yaw,
            sim.thrust, obstacles,
            intended_cages=o.cages_inspected,
            cages_inspected=o.cages_inspected,
            coverage={c: cov.fraction_of(c) for c in o.cages_inspected},
            docked_at=o.final_station if o.docked else None,
            intended_station=intended_station,
            soc_pct=o.trace.battery_pct,
        ))
    merged = covs[0].merge(covs[1:]) if covs else None
    coverage = tuple(merged.fraction.items()) if merged is not None else ()
    return MissionMetrics(tuple(per_rov), coverage=coverage)


def battery_comparisons(result: MissionResult) -> dict[str, BatteryComparison]:
    """Plan-level battery (RULES.md: 25 % per inspection) beside the physical state of charge, at
    the end of every action each ROV completed (RULES.md section 3.5 rollout of those actions from
    the plan's start level; an inspection aborted by a fault is left out, the plan model having
    no partial inspection). ROV id -> :class:`~aquachat.mission.battery.BatteryComparison`."""
    intent = result.intent or MissionIntent.inspect_all(result.scenario)
    out: dict[str, BatteryComparison] = {}
    for rov_id, o in result.rovs.items():
        ends = [(float(e.t), int(e.data["index"])) for e in result.events_of("action_end", rov_id)]
        done = [o.executed[k] for _, k in ends if 0 <= k < len(o.executed)]
        ro = rollout(result.scenario, rov_id, done, intent.start_battery(result.scenario, rov_id))
        out[rov_id] = compare_battery(ro, o.trace.sim.t, o.trace.battery_pct,
                                      [t for t, _ in ends])
    return out


def mission_summary(result: MissionResult) -> dict[str, Any]:
    """The run record's ``summary.json`` content: the metrics' dict plus the executor's view
    (success, failure, replans, per-ROV docking and energy)."""
    doc: dict[str, Any] = {}
    if result.metrics is not None:
        doc.update(result.metrics.to_dict())
    ex = result.summary()
    doc["success"] = result.success
    doc["failure"] = result.failure
    doc["sim_time_s"] = result.sim_time_s
    doc["min_clearance_m"] = result.min_clearance_m
    doc["real_time_factor"] = result.real_time_factor
    doc["n_replans"] = len(result.replans)
    rovs = doc.get("rovs")
    merged: dict[str, Any] = {}
    metric_rovs = {}
    if isinstance(rovs, list):
        metric_rovs = {r.get("rov_id"): r for r in rovs if isinstance(r, dict)}
    elif isinstance(rovs, dict):
        metric_rovs = dict(rovs)
    for rov_id, entry in ex["rovs"].items():
        m = dict(metric_rovs.get(rov_id, {}))
        m.update(entry)
        m["docked_at"] = entry["final_station"] if entry["docked"] else None
        merged[rov_id] = m
    doc["rovs"] = merged
    doc["final_plan"] = result.final_plan.to_paper_json()
    if result.intent is not None:
        doc["instruction"] = result.intent.text
    report = validate_plan(result.plan, result.scenario, result.intent)
    doc["validation"] = {**report.to_dict(), "text": report.to_text()}
    comparisons = battery_comparisons(result)
    doc["battery_comparison"] = {r: c.to_dict() for r, c in comparisons.items()}
    for rov_id, c in comparisons.items():
        doc["rovs"][rov_id]["battery_comparison"] = c.to_dict()
    return doc
