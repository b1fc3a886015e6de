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
  In realistic conditions an ROV that cannot hold the declared current on its side
  (:func:`~aquachat.vehicle.authority.transit_holding`, e.g. thrusters 2 and 5 failed: sway
  ties to roll) flies nose into the relative water
  (:class:`~aquachat.guidance.trajectory.WaterHeadingTrajectory`, event ``water_heading``) at
  the largest ground speed that keeps its speed through the water within what it holds nose
  first; heading is free on a transit.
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
- The mission ends when every ROV is done (or idle with an empty plan) or stranded, or when
  ``max_time_s`` is reached (ROVs still out are then stranded). A failure -- a replan refused or
  invalid, no path after the blocked-path replans, a vehicle whose simulation diverged, a net or
  another ROV touched -- does not stop the simulation: the failsafe
  (:mod:`aquachat.mission.failsafe`) brings every ROV that can still move to the nearest
  reachable station and the run goes on until they are docked or stranded (``success`` is
  False, the first failure is ``failure``, each ROV's end is :attr:`RovOutcome.status`).

Faults, detection, battery
--------------------------
Injected faults (:class:`~aquachat.mission.faults.FaultSpec`) change the *plant* at their onset: a
failed thruster is cut (:meth:`Physics.set_health`), a degraded one (health 0 < d < 1) delivers d
times its ESC command. The allocator never sees that truth: it allocates delivered thrust within
``d_est`` times the T200 range and the ESC is commanded ``u / d_est``, with ``d_est`` the health
estimate of a :class:`~aquachat.mission.detection.FaultDetector` fed each control step with
telemetry from the actual thrust (:class:`~aquachat.mission.telemetry.TelemetryModel`), combined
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

Modules
-------
The executor is :class:`_Executor` (set-up, replanning, the per-step loop) with the mixins
:class:`~aquachat.mission.sequencing.Sequencing` (per-vehicle actions) and
:class:`~aquachat.mission.fault_handling.FaultHandling` (faults, health estimate, detection);
:mod:`aquachat.mission.recording` stores the samples, :mod:`aquachat.mission.results` holds what
a run returns and its summary, :mod:`aquachat.mission.config` the settings. Every public name is
re-exported here.

Speed
-----
In ideal conditions the vehicles are stepped together (:mod:`aquachat.mission.batch`): between
Python events one compiled call runs the steps -- every vehicle's reference, PID, allocation,
telemetry and detector update, the separation check and the batched plant step -- and Python
runs the events (sequencing, faults, a detection to handle, a separation crossing) and every
recorded step's battery, sample and safety checks. ``_Executor.batched = False`` flies the same
arithmetic vehicle by vehicle (the reference sample, the compiled PID and allocator kernels, one
telemetry sample and one detector update per vehicle and step), as realistic conditions always
do. A docked, finished ROV is parked (no control, no telemetry). See
``benchmarks/bench_fleet.py`` and ``benchmarks/bench_mission.py`` for the real-time factor.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from aquachat.guidance.geometry import Bounds, obstacles_from_scenario, point_clearance
from aquachat.guidance.rrt import MAX_MARGIN, RRTStarParams
from aquachat.guidance.trajectory import HoldTrajectory
from aquachat.mission.batch import (
    STAGE_ADVANCE,
    STAGE_CONTROL,
    STAGE_DETECTED,
    STAGE_RECORD,
    STAGE_SEPARATED,
    STAGE_START,
    BatchedControl,
    BatchedDetection,
    add_thruster_power,
    fleet_steps,
)
from aquachat.mission.battery import BLUEROV2_PACK, HOTEL_LOAD_W, BatteryModel, BatteryPack
from aquachat.mission.config import PATH_MARGIN_M, MissionConfig
from aquachat.mission.failsafe import Failsafe
from aquachat.mission.fault_handling import REFINE_STEP, FaultHandling, fault_record
from aquachat.mission.faults import FaultSpec, check_faults, scenario_faults
from aquachat.mission.recording import PHASES, SampleBuffer, record_columns, sim_result
from aquachat.mission.replan import (
    ExactReplanner,
    MissionState,
    ReplanError,
    Replanner,
    validate_replan,
)
from aquachat.mission.results import (
    MissionError,
    MissionEvent,
    MissionResult,
    PathRecord,
    PlanRefused,
    ReplanRecord,
    RovOutcome,
    RovTrace,
    battery_comparisons,
    mission_summary,
    result_metrics,
)
from aquachat.mission.separation import SeparationMonitor
from aquachat.mission.sequencing import (
    DONE,
    HOLD,
    IDLE,
    INSPECT,
    RovState,
    Sequencing,
    estimate_duration,
)
from aquachat.mission.telemetry import MotionSensorModel, Telemetry
from aquachat.planning.controllability import is_capable
from aquachat.planning.exact.objective import TimingModel
from aquachat.planning.grammar import parse_plan
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan
from aquachat.planning.validator import validate_plan
from aquachat.vehicle.authority import transit_holding
from aquachat.vehicle.navigation import NavigationLane
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.physics import Physics, SimulationDivergedError
from aquachat.vehicle.sim import TrackingTask, VehicleSpec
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
    "REALISTIC_PATH_MARGIN_M",
    "REFINE_STEP",
    "PHASES",
    "RovTrace",
    "battery_comparisons",
    "mission_summary",
    "record_columns",
    "run_mission",
]

ProgressCallback = Callable[[float, float], None]


_STOCK_PLANT_STEP = Physics.step
"""The plant step :func:`fleet_steps` runs in compiled code; a plant class with its own
``step`` (a test's fault injection) is stepped through it, per step."""

_RESUME = -1
"""Loop stage after a recorded step whose control the batch ran: its plant step is next."""


REALISTIC_PATH_MARGIN_M: float = MAX_MARGIN - 0.01
"""Largest cage inflation of a realistic run's ``move_to`` paths, m (0.49: just under the
inspection standoff's 0.5 m clearance, :data:`~aquachat.guidance.rrt.MAX_MARGIN`), so a transit
passes a net no closer than the helix does (:meth:`_Executor.path_params`)."""


def _first_step_at(t: float, dt: float) -> int:
    """The first control step ``k`` with ``k * dt >= t`` (``t`` in s; a huge number for inf)."""
    if t == math.inf:
        return 1 << 62
    if not t > 0.0:
        return 0
    k = math.ceil(t / dt)
    while k > 0 and (k - 1) * dt >= t:
        k -= 1
    while k * dt < t:
        k += 1
    return k


def _pack(cfg: MissionConfig) -> BatteryPack:
    """The battery pack of every ROV: the BlueROV2 pack, or one of ``battery_capacity_wh`` at
    its nominal voltage."""
    if cfg.battery_capacity_wh is None:
        return BLUEROV2_PACK
    volts = BLUEROV2_PACK.nominal_voltage_v
    return BatteryPack(nominal_voltage_v=volts, capacity_ah=cfg.battery_capacity_wh / volts)


class _Executor(Sequencing, FaultHandling, Failsafe):
    """The run (internal); see :func:`run_mission`.

    Set-up, replanning and the per-step loop (:meth:`run`); the action sequencing and the fault
    handling are the mixins' (:mod:`aquachat.mission.sequencing`,
    :mod:`aquachat.mission.fault_handling`).
    """

    batched: bool = True
    """Ideal conditions: step every vehicle's control and detection in one compiled call each
    (:mod:`aquachat.mission.batch`); False flies the per-vehicle path (the same arithmetic, kept
    for the equality test and speed comparisons)."""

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
        if cfg.conditions == "realistic" and cfg.realistic.transit_speed is not None:
            cfg = replace(cfg, cruise_speed=min(cfg.cruise_speed, cfg.realistic.transit_speed))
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
        self.failure = None  # the first failure (Failsafe.failure)
        self._init_failsafe()
        self.n = len(scenario.rovs)
        self.thr = ThrusterParams()
        kmats = np.stack([r.K for r in scenario.rovs])
        self.realistic = cfg.conditions == "realistic"
        plant, plant_thr = BlueROV2Params(), self.thr
        if self.realistic:  # the plant differs from the controller's model (one draw per run)
            r_plant, self.nav_rng, self.water_rng, self.imu_rng = rng.spawn(4)
            plant, plant_thr = cfg.realistic.plant(r_plant)
        self.phys = Physics(self.n, plant, plant_thr, kmats, dt=cfg.dt,
                            substeps=cfg.substeps)
        self._init_health(faults)
        self._init_rovs()
        self._init_detection()
        self._init_navigation()
        self._init_loop()
        self.generation = 0
        self.t = 0.0
        self.t_now = 0.0
        self.total_estimate = max(
            (estimate_duration(scenario, r.end_pos, r.actions, cfg) for r in self.rovs),
            default=0.0,
        )
        self.plan_end_estimate_s = self.total_estimate
        self.warnings = self.fault_warnings()

    def _init_health(self, faults: Sequence[FaultSpec]) -> None:
        """Known (scenario-declared) and injected faults; the plant and estimate models."""
        n, sc = self.n, self.sc
        self.known_health = np.ones((n, N_THRUSTERS))
        for f in scenario_faults(sc):
            self.known_health[sc.rov_ids.index(f.rov), f.index] = f.health
        self.injected = list(check_faults(faults, sc))
        self.next_fault = 0
        self.next_fault_t = self.injected[0].at_s - 1e-9 if self.injected else math.inf
        self.pending_known: list[tuple[float, FaultSpec]] = []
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

    def _init_rovs(self) -> None:
        """Per ROV: pose (facing its first ``move_to``), tracking task, health, state, pack."""
        sc, cfg, plan = self.sc, self.cfg, self.plan
        params = BlueROV2Params()
        pack = _pack(cfg)
        hotel = HOTEL_LOAD_W if cfg.hotel_w is None else cfg.hotel_w
        self.rovs: list[RovState] = []
        self.tasks: list[TrackingTask] = []
        self.batteries: list[BatteryModel] = []
        for i, rv in enumerate(sc.rovs):
            pos = np.array(rv.position, dtype=float)
            acts = plan[rv.id].actions if rv.id in plan.rovs else ()
            yaw0 = 0.0
            if acts and isinstance(acts[0], MoveTo):
                d = np.array(acts[0].point) - pos
                if math.hypot(d[0], d[1]) > 1e-6:
                    yaw0 = math.atan2(d[1], d[0])
            spec = VehicleSpec(HoldTrajectory(tuple(pos), yaw0), K=rv.K,
                               **(cfg.realistic.vehicle_options() if self.realistic else {}))
            self.tasks.append(TrackingTask(spec, params, self.thr, cfg.dt))
            self.phys.set_pose(i, pos, yaw0)
            self._apply_true_health(i)
            self._set_estimate(i, self.known_health[i])
            r = RovState(i, rv.id, acts)
            r.end_pos = pos.copy()
            r.end_yaw = yaw0
            r.plan_battery = self.intent.start_battery(sc, rv.id)
            self.rovs.append(r)
            self.batteries.append(BatteryModel(pack, rv.battery, hotel))

    def _init_detection(self) -> None:
        """One telemetry model and one fault detector per ROV (``detection="detector"``)."""
        cfg = self.cfg
        self.detect = cfg.detection == "detector"
        self.detectors = []
        self.telemetry = None
        if self.detect:
            from aquachat.mission.detection import DetectorParams, FaultDetector
            from aquachat.mission.telemetry import TelemetryModel

            dp = cfg.detector_params if cfg.detector_params is not None else DetectorParams()
            self.telemetry = TelemetryModel()
            self.detectors = [
                FaultDetector(dp, cfg.dt * cfg.telemetry_every, thrusters=self.thr)
                for _ in range(self.n)
            ]

    def _init_navigation(self) -> None:
        """Realistic conditions: one navigation lane (sensors + EKF on the controller's model)
        per ROV on its own child generator, the estimate arrays the controller, detector and
        executor read (``nav_eta``, ``nav_nu``; NED/body), the gust states of the water and the
        navigation-error sums (estimate - truth, at every recorded step). Ideal: none."""
        n = self.n
        self.nav_lanes: list[NavigationLane | None] = [None] * n
        if not self.realistic:
            return
        self.nav_eta = self.phys.eta.copy()
        self.nav_nu = np.zeros((n, 6))
        self.nav_nu_prev = np.zeros((n, 6))
        self.nav_cmd = np.zeros((n, N_THRUSTERS))
        self.true_nu_prev = np.zeros((n, 6))
        self.imu = MotionSensorModel()
        for i in range(n):
            self._start_lane(i, 0.0)
        water = self.cfg.realistic.water
        self.water_gust = water.start_gusts(n, self.water_rng)
        self.use_water = water.active
        # per ROV: sum of squared horizontal, depth, yaw, velocity errors; samples
        self.nav_err_sum = np.zeros((n, 4))
        self.nav_err_max = np.zeros(n)
        self.nav_err_count = np.zeros(n, dtype=np.int64)

    @property
    def believed_eta(self) -> NDArray[np.float64]:
        """The poses (n, 6), NED, the executor decides on (arrivals, where a stranded ROV
        holds): the navigation estimate in realistic conditions, else the true state."""
        return self.nav_eta if self.realistic else self.phys.eta

    def detect_on_estimate(self, i: int, t: float, cmd: NDArray[np.float64], tm: Any,
                           detector: Any) -> list[Any]:
        """Realistic conditions: ROV ``i``'s detector update at ``t`` (s) with the ESC
        telemetry its sensor suite reports (``none``: no telemetry, ``current``: no rpm) and,
        with ``RealisticConditions.motion_detection``, the motion: velocity and attitude of the
        navigation estimate, the mean acceleration over the last control step as the IMU
        measures it (:class:`MotionSensorModel`: the true change of velocity plus
        accelerometer / gyro noise)."""
        real = self.cfg.realistic
        if real.sensors.esc == "none":
            tm = None
        elif real.sensors.esc == "current":
            tm = Telemetry(current_a=tm.current_a, rpm=None)
        if not real.motion_detection:
            return [] if tm is None else detector.update(t, cmd, tm)
        _, acc = self.imu.measure(self.true_nu_prev[i], self.phys.nu[i], self.cfg.dt,
                                  self.imu_rng)
        return detector.update(t, cmd, tm, nu=self.nav_nu[i], nu_dot_meas=acc,
                               eta=self.nav_eta[i], water=self.tasks[i].water_estimate)

    def _start_lane(self, i: int, t: float) -> None:
        """(Re)start ROV ``i``'s navigation at ``t`` (s) from its true pose (the launch point,
        or the docking station it was parked at: both known positions)."""
        phys = self.phys
        self.nav_lanes[i] = NavigationLane(
            self.cfg.realistic.sensors, self.tasks[i].params, phys.eta[i].copy(),
            self.nav_rng.spawn(1)[0], K=self.tasks[i].K,
            thruster_time_constant=self.thr.time_constant_s, t0=t)
        self.nav_eta[i] = phys.eta[i]
        self.nav_nu[i] = phys.nu[i]
        self.nav_nu_prev[i] = phys.nu[i]
        self.nav_cmd[i] = 0.0

    def _init_loop(self) -> None:
        """Buffers of the per-step loop (commands, forces, power, parking, samples)."""
        n, cfg, phys = self.n, self.cfg, self.phys
        self.cmd = phys.command_buffer
        self.tau_d = phys.disturbance_buffer
        self.dem = np.zeros((n, 6))
        self.ach = np.zeros((n, 6))
        self.prev_cmd = np.zeros((n, 6))
        self.gust = np.zeros((n, 2))
        self.use_current = cfg.current is not None and cfg.current.active
        self.power_acc = np.zeros(n)
        self.since_power = 0
        self.parked = np.zeros(n, dtype=bool)
        self.park_eta = np.zeros((n, 6))
        self.parked_idx: list[int] = []
        self._parked_rows = np.zeros(0, dtype=np.int64)
        self._backup = np.zeros((n, 4, N_THRUSTERS))
        self.active: list[RovState] = list(self.rovs)
        self.changed = True
        self.next_seg_t = -math.inf
        flush_rows = max(1, int(round(cfg.record_flush_s / (cfg.dt * cfg.record_every))))
        self.samples = SampleBuffer(self.sc.rov_ids, flush_rows, self.recorder)
        self.separation = SeparationMonitor(self.sc.rov_ids, cfg.min_separation_m)
        batched = self.batched and not self.realistic
        self._batch = BatchedControl(self.tasks) if batched else None
        self._det_batch = (BatchedDetection(self.detectors, self.telemetry)
                           if batched and self.detect else None)
        self._det_lanes: list[Any] | None = None
        self._fused_args: tuple[Any, ...] | None = None
        self._build_lanes()
        self.init_slots()

    # ------------------------------------------------------------------ events / helpers
    def event(self, t: float, rov: str | None, kind: str, **data: Any) -> None:
        """Log an event at ``t`` (s) and hand it to the recorder."""
        ev = MissionEvent(float(t), rov, kind, data)
        self.events.append(ev)
        if self.recorder is not None:
            self.recorder.event(float(t), rov, kind, **data)

    def ref_now(self, r: RovState, t: float) -> tuple[NDArray[np.float64], float]:
        """r's reference position (scenario frame, m) and yaw (rad) at ``t`` (s)."""
        task = self.tasks[r.i]
        pos, _, yaw, _ = task.trajectory.sample(t - task.trajectory_start)
        return np.array(pos, dtype=float), float(yaw)

    def capable(self, i: int) -> bool:
        """ROV ``i`` keeps 4-DOF control with its estimated health (RULES rule 6)."""
        return is_capable(self.sc.rovs[i].K, self.est_health[i])

    def path_params(self, start: NDArray[np.float64],
                    goal: NDArray[np.float64]) -> RRTStarParams:
        """RRT* settings of one ``move_to`` query from ``start`` to ``goal`` (m).

        Ideal conditions: ``MissionConfig.rrt`` (cages inflated by 0.35 m, 0.12 m beyond the
        body radius for tracking). Realistic conditions: tracking errors reach 0.1-0.16 m in
        the current (docs/BENCHMARKS.md), which at 0.35 m leaves the body 0.2 m from a net it
        passes; the cages are inflated up to :data:`REALISTIC_PATH_MARGIN_M` (the inspection
        standoff's clearance, just under the helix's 0.5 m), but never beyond the clearance
        of ``start`` or ``goal`` less 0.01 m (both stay reachable) and never below the
        config's margin."""
        rrt = self.cfg.rrt
        if not self.realistic:
            return rrt
        ends = point_clearance(np.vstack([start, goal]), self.obstacles)
        margin = min(REALISTIC_PATH_MARGIN_M, float(np.min(ends)) - 0.01)
        return replace(rrt, margin=margin) if margin > rrt.margin else rrt

    def water_limit(self, i: int) -> float | None:
        """In realistic conditions, when ROV ``i`` (with its estimated health) cannot hold
        station in the declared current from every side: the largest speed through the water
        it holds nose first, m/s (its transits then face into the water,
        :meth:`~aquachat.mission.sequencing.Sequencing.water_leg`); else None (ideal
        conditions always)."""
        if not self.realistic:
            return None
        return transit_holding(self.sc.rovs[i].K, self.est_health[i], self.cfg.realistic)

    # ------------------------------------------------------------------ replanning
    def replan(self, t: float, reason: str, trigger: RovState) -> None:
        """Strand the ROVs that lost the thrust to move at all, freeze the state, ask the
        replanner, validate its plan and install it (a failure begins the failsafe)."""
        if self.failure is not None:
            return
        self.replan_depth += 1
        try:
            self._replan(t, reason, trigger)
        finally:
            self.replan_depth -= 1

    def _replan(self, t: float, reason: str, trigger: RovState) -> None:
        self.strand_immobile(t)
        self.generation += 1
        gen = self.generation
        state, finishing = self._freeze_state(t, reason, trigger)
        try:
            new_plan = self.replanner(state)
            if not isinstance(new_plan, Plan):
                raise ReplanError(f"the replanner returned {type(new_plan).__name__}, not a Plan")
            validate_replan(new_plan, state)
        except Exception as err:  # any planner failure: the failsafe brings every ROV home
            self.event(t, trigger.id, "replan_failed", reason=reason, error=str(err))
            self.fail(t, f"replanning at t = {t:.2f} s ({reason}) failed: {err}", trigger.id)
            return
        self.replans.append(ReplanRecord(float(t), reason, trigger.id, state, new_plan))
        self.event(t, trigger.id, "replan", reason=reason,
                   plan={k: [a.kind + ":" + a.target for a in v.actions]
                         for k, v in new_plan.items()},
                   incapable=[r for r in state.scenario.rov_ids
                              if r not in state.stranded and not state.capable(r)])
        self._install_plan(t, new_plan, state, finishing, gen)

    def _freeze_state(self, t: float, reason: str,
                      trigger: RovState) -> tuple[MissionState, set[int]]:
        """The mission state at ``t`` for the replanner, and the ROVs that finish their helix
        first (indices): an inspecting, capable ROV counts as at its helix end."""
        positions: dict[str, tuple[float, float, float]] = {}
        batteries: dict[str, float] = {}
        health: dict[str, tuple[float, ...]] = {}
        done = [c for r in self.rovs for c in r.cages_done]
        in_progress: dict[str, str] = {}
        docked_at: dict[str, str] = {}
        finishing: set[int] = set()
        for r in self.rovs:
            # a stranded ROV counts as having lost every thruster: the replanner gives it no work
            health[r.id] = (tuple(float(v) for v in self.est_health[r.i])
                            if r.i not in self.stranded else (0.0,) * N_THRUSTERS)
            cap = self.capable(r.i) and r.i not in self.stranded
            bat = r.plan_battery
            if r.mode == INSPECT and cap:
                a = r.current_action
                assert isinstance(a, InspectNet)
                positions[r.id] = tuple(float(v) for v in r.end_pos)  # type: ignore[assignment]
                in_progress[r.id] = a.target
                done.append(a.target)
                bat -= self.sc.rules.inspection_cost
                finishing.add(r.i)
            elif r.docked and r.mode in (DONE, HOLD) and r.final_station is not None:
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
            stranded={self.rovs[i].id: why for i, why in self.stranded.items()},
        )
        return state, finishing

    def _install_plan(self, t: float, new_plan: Plan, state: MissionState, finishing: set[int],
                      gen: int) -> None:
        """Hand each ROV its part of ``new_plan`` at ``t``: a finishing ROV after its helix,
        every other at once (an incapable inspecting ROV aborts its helix)."""
        docked_at = state.docked_at
        for r in self.rovs:
            if self.generation != gen or self.failure is not None:
                return  # a nested replan (a blocked path while installing) superseded this one
            if r.i in self.stranded:
                continue  # stays where it is
            acts = list(new_plan[r.id].actions) if r.id in new_plan.rovs else []
            self.undock_checked(r)
            if r.i in finishing:
                r.pending = acts
                continue
            if r.mode == INSPECT:  # incapable: abort the helix
                a = r.current_action
                self.event(t, r.id, "aborted", action="inspect_net",
                           target=None if a is None else a.target)
            if r.id in docked_at:
                r.plan_battery = state.batteries[r.id]
                if acts:
                    self.recharge(r, t)
            pos, yaw = self.ref_now(r, t)
            r.end_pos = pos
            r.end_pos[2] = min(r.end_pos[2], 0.0)
            r.end_yaw = yaw
            if r.id in docked_at:
                r.end_pos = self.docked_point(r, docked_at[r.id])
            r.actions = acts
            r.cursor = -1
            r.pending = None
            if r.mode == DONE and not acts:
                continue
            r.mode = IDLE
            self.next_action(r, t)
        self.total_estimate = t + max(
            (estimate_duration(self.sc, r.end_pos, r.actions[max(r.cursor, 0):], self.cfg)
             for r in self.rovs), default=0.0)

    # ------------------------------------------------------------------ the per-step loop
    def run(self) -> MissionResult:
        """Fly the mission to its end: one control step of every ROV per iteration."""
        cfg = self.cfg
        wall0 = time.perf_counter()
        dt = cfg.dt
        max_steps = int(math.ceil(cfg.max_time_s / dt))
        rec_every = cfg.record_every
        progress = self.progress
        progress_every = max(1, int(round(1.0 / dt)))
        self._start()
        k = 0
        stage = STAGE_START
        while True:
            if self._batch is not None and k > 0 and stage in (STAGE_START, _RESUME):
                k, stage = self._fleet_steps(k, stage == _RESUME, max_steps, rec_every,
                                             progress_every if progress is not None else 0)
            t = k * dt
            self.t_now = t
            ended = False
            if stage <= STAGE_DETECTED:
                if stage == STAGE_START:
                    if t >= self.next_fault_t:
                        self.inject_due(t)
                    if k > 0:
                        self.detect_step(k, t)
                else:  # the batch ran this step's detection; these ROVs need their detector
                    self._after_detection(t)
                if t >= self.next_seg_t or self.changed:
                    self.sequence_step(t)
                changed = self.changed
                if changed:
                    self.changed = False
                    self._update_parking()
                ended = self._ended(k, t, changed, max_steps)
                crossed = self.separation.step(self.phys.eta, t)
            elif stage == STAGE_SEPARATED:  # the batch ran this step's separation check
                self.separation.last_t = t
                crossed = self.separation._flip(t)
            else:
                crossed = []
            if crossed:
                self._separation_changed(t, crossed)
            if stage <= STAGE_SEPARATED:
                self._control(t)
            if stage not in (STAGE_ADVANCE, _RESUME):  # (STAGE_RECORD: control done)
                if k % rec_every == 0 or ended:
                    self._drain_batteries()
                    self._record(t)
                    if self.realistic:
                        self._navigation_errors()
                    self.safety_check(t)
                if ended:
                    break
                if progress is not None and k % progress_every == 0:
                    progress(t, max(self.total_estimate, t))
            if stage == STAGE_RECORD:
                stage = _RESUME  # the batch goes on with this step's plant step
                continue
            self._advance_plant()
            k += 1
            stage = STAGE_START
        self.samples.flush()
        sim_time = k * dt
        wall = time.perf_counter() - wall0
        if progress is not None:
            progress(sim_time, sim_time)
        return self.result(self.samples.samples, sim_time, wall)

    def _start(self) -> None:
        """Start events; every ROV begins its first action at t = 0."""
        for r in self.rovs:
            self.event(0.0, r.id, "start", position=[float(v) for v in r.end_pos],
                       battery_pct=self.batteries[r.i].soc_pct, plan_battery_pct=r.plan_battery)
            if r.mode == IDLE and r.cursor == -1 and self.failure is None:
                self.next_action(r, 0.0)
        self.strand_immobile(0.0)
        self.changed = True

    def _separation_changed(self, t: float,
                            crossed: list[tuple[tuple[str, str], bool, float]]) -> None:
        """Log the pairs that crossed ``min_separation_m`` at ``t`` (s) (events
        ``separation_violation`` and ``separation_restored``)."""
        for (a, b), entered, dist in crossed:
            kind = "separation_violation" if entered else "separation_restored"
            self.event(t, None, kind, pair=[a, b], distance_m=dist,
                       limit_m=self.cfg.min_separation_m)

    def _update_parking(self) -> None:
        """Park the ROVs docked at their final station (``park_when_done``): state frozen, no
        thrust, no control or detection; un-park those given new work."""
        phys = self.phys
        parked = self.parked
        park = self.cfg.park_when_done
        for r in self.rovs:
            p = (r.mode == DONE and r.docked and park) or r.i in self.stranded
            if p and not parked[r.i]:
                self.park_eta[r.i] = phys.eta[r.i]
                phys.nu[r.i] = 0.0
                phys.thrust[r.i] = 0.0
            elif self.realistic and parked[r.i] and not p:
                self._start_lane(r.i, self.t_now)  # leaves the station: navigation restarts
            parked[r.i] = p
        self.parked_idx = [int(i) for i in np.flatnonzero(parked)]
        self._parked_rows = np.array(self.parked_idx, dtype=np.int64)
        if self._batch is not None:
            self._batch.parking_changed()
        self.active = [r for r in self.rovs if not parked[r.i]]
        self._build_lanes()

    def _ended(self, k: int, t: float, changed: bool, max_steps: int) -> bool:
        """The mission ends at step ``k``: every ROV done (docked or stranded), or the time
        limit (ROVs still out are stranded). A failure (set anywhere) begins the failsafe,
        which brings every ROV that can move to a station first."""
        if self.failure is not None and not self.failsafe_active:
            self.fail(t, self.failure)
        if changed:
            if self.failsafe_active:
                self.failsafe_step(t)
            for r, why in self.check_arrivals():
                self.strand(r, t, why)
        if (changed or self.changed) and all(r.mode == DONE for r in self.rovs):
            return True
        if k >= max_steps:
            self.failure = f"time limit {self.cfg.max_time_s:g} s reached"
            self.event(t, None, "time_limit", max_time_s=self.cfg.max_time_s)
            self.strand_the_rest(t, f"time limit {self.cfg.max_time_s:g} s reached")
            return True
        return False

    def _control(self, t: float) -> None:
        """Thrust commands of this step (a parked ROV: none), ESC-scaled for the estimated
        effectiveness of degraded thrusters."""
        if self.phys.eta is not self._lanes_eta:
            self._build_lanes()  # the plant replaced its state arrays: fresh row views
        if self.realistic:
            self._control_on_estimate(t)
            return
        if self._batch is not None:
            phys = self.phys
            self._batch.step(t, self.parked, phys.eta, phys.nu, self.cmd, self.dem, self.ach,
                             self.cmd_scale, self.degraded_est)
            return
        degraded = self.degraded_est
        for parked, command_into, eta, nu, cmd, dem, ach, scale in self._lanes:
            if parked:
                cmd[:] = 0.0
                dem[:] = 0.0
                ach[:] = 0.0
                continue
            command_into(eta, nu, t, cmd, dem, ach)
            if degraded:
                cmd *= scale  # ESC command for the estimated effectiveness

    def _control_on_estimate(self, t: float) -> None:
        """Realistic conditions: each unparked ROV's sensors sample the true state, its filter
        gives the estimate, the controller commands on the estimate (and the filter's current
        as its feed-forward)."""
        phys = self.phys
        degraded = self.degraded_est
        for i, (parked, command_into, _, _, cmd, dem, ach, scale) in enumerate(self._lanes):
            if parked:
                cmd[:] = 0.0
                dem[:] = 0.0
                ach[:] = 0.0
                continue
            lane = self.nav_lanes[i]
            assert lane is not None
            est = lane.step(t, phys.eta[i], phys.nu[i], self.nav_cmd[i])
            self.tasks[i].water_estimate[:] = est.water
            self.nav_nu_prev[i] = self.nav_nu[i]
            self.nav_eta[i] = est.eta
            self.nav_nu[i] = est.nu
            command_into(self.nav_eta[i], self.nav_nu[i], t, cmd, dem, ach)
            held = 1.0 - self.tasks[i].governor_rate
            if held > 0.0:  # the reference governor held the path back: its end moves too
                self.rovs[i].seg_end += held * self.cfg.dt
            self.nav_cmd[i] = cmd  # the thrust the controller means to deliver
            if degraded:
                cmd *= scale

    def _telemetry_step(self, t: float) -> None:
        """One telemetry sample and detector update per active ROV at ``t`` (s): all ROVs in
        one compiled call (:class:`BatchedDetection`); a ROV whose detector declares or
        withdraws something is updated by the detector itself, its detections handled as
        :meth:`FaultHandling._telemetry_step` does, ROV by ROV in order."""
        batch = self._det_batch
        if batch is None:
            super()._telemetry_step(t)
            return
        if self.phys.thrust is not self._tel_thrust:
            self.build_telemetry_lanes()
        lanes = self._tel_lanes
        if lanes is not self._det_lanes:
            batch.set_lanes([lane[0] for lane in lanes])
            self._det_lanes = lanes
        flagged = batch.step(self.phys.thrust, self.prev_cmd, self.true_health, self.tel_rng)
        if flagged or self.degraded_est:
            self._after_detection(t)

    def _after_detection(self, t: float) -> None:
        """After the batch's detection at ``t`` (s): the ROVs it flagged are updated by their
        own detector and their detections handled, ROV by ROV in order, with the refinement of
        degraded estimates (:meth:`FaultHandling._telemetry_step`)."""
        batch = self._det_batch
        assert batch is not None
        flags = batch.flags
        for a, (i, _, prev_cmd, _, detector) in enumerate(self._det_lanes or ()):
            if flags[a]:
                self.handle_detections(i, t, detector.update(t, prev_cmd, batch.telemetry_of(a)))
            if self.degraded_est:
                self._refine_estimate(i, detector.health)

    def _fused_ready(self) -> bool:
        """The next steps need no Python until an event: ideal conditions, every unparked ROV on
        the compiled control, nothing changed, no failure to begin, no degraded estimate to
        refine, no current, the detector's detection batched, the stock plant step."""
        if self.changed or self.degraded_est or self.use_current:
            return False
        if self.failure is not None and not self.failsafe_active:
            return False
        if self._det_batch is None or self.phys.thrust is not self._tel_thrust:
            return False
        if type(self.phys).step is not _STOCK_PLANT_STEP:  # a plant of its own: per step
            return False
        if self._tel_lanes is not self._det_lanes:
            self._det_batch.set_lanes([lane[0] for lane in self._tel_lanes])
            self._det_lanes = self._tel_lanes
        return self.phys.eta is self._lanes_eta

    def _fleet_steps(self, k: int, resume: bool, max_steps: int, rec_every: int,
                     progress_every: int) -> tuple[int, int]:
        """Run steps ``k ..`` in the compiled :func:`fleet_steps` (``resume``: from step ``k``'s
        plant step, after Python recorded it) up to the next step that needs Python (a
        sequencing or fault time, a progress step, the time limit), the control of a recorded
        step, or an event inside (a detection, a separation crossing, a divergence, a failed
        allocation); the step it stopped at and its ``STAGE_*``. Nothing run: ``(k,
        STAGE_START)``, or ``(k, STAGE_ADVANCE)`` with ``resume``."""
        batch = self._batch
        assert batch is not None
        dt = self.cfg.dt
        nothing = (k, STAGE_ADVANCE if resume else STAGE_START)
        stop = min(max_steps, _first_step_at(self.next_seg_t, dt),
                   _first_step_at(self.next_fault_t, dt))
        first = k + 1 if resume else k  # the first step the batch begins
        stop = min(stop, first + (-first) % rec_every + 1)  # it ends after a recorded one
        if progress_every:
            stop = min(stop, first + (-first) % progress_every)
        if stop <= k or not self._fused_ready():
            return nothing
        batch.refresh(k * dt, self.parked)
        if not batch.fusable:
            return nothing
        phys = self.phys
        det = self._det_batch
        assert det is not None  # _fused_ready: the detection is batched
        args = self._fused_args
        if (args is None or args[0] is not batch.progs or args[1] is not det.lanes
                or args[6] is not phys.eta or args[7] is not phys.thrust):
            # the kernel's array arguments (rebuilt when the batch replaced one of its arrays)
            sep = self.separation
            plant = (phys.disturbance_buffer, phys.water_buffer, phys._kplant, phys._tconst,
                     phys._pv, phys.dt, phys.substeps, phys.max_speed, phys.max_rate,
                     phys._status, phys._lo, phys._hi)
            args = self._fused_args = (
                batch.progs, det.lanes,
                batch.arrays(phys.eta, phys.nu, self.cmd, self.dem, self.ach, self.cmd_scale,
                             False),
                det.arrays(phys.thrust, self.prev_cmd, self.true_health),
                (sep.pairs, sep.limit, sep.state), plant, phys.eta, phys.thrust)
        base = first
        noise = det.noise(self.tel_rng, stop - base)
        k_out, stage, phys.time, bad = fleet_steps(
            k, stop, resume, rec_every, dt, phys.time, args[2], args[3],
            det.lanes.shape[0] > 0, noise, args[4], args[5], self.efficiency,
            self.degraded_true, self._parked_rows, self.park_eta, self.power_acc, self._backup)
        ran_at_out = stage != STAGE_START and k_out >= base  # detection, separation of k_out
        det.consume(max(k_out - base, 0) + int(ran_at_out))
        self.since_power += k_out - k
        last = k_out if ran_at_out and stage != STAGE_DETECTED else k_out - 1
        if last >= base:
            self.separation.last_t = last * dt
        if stage == STAGE_CONTROL:  # the allocator's own error, as the per-vehicle path
            batch.raise_failed(bad, self.dem)
        return k_out, stage

    def _navigation_errors(self) -> None:
        """Add this recorded step's estimate - truth errors of the unparked ROVs."""
        phys = self.phys
        for i in range(self.n):
            if self.parked[i]:
                continue
            d = self.nav_eta[i] - phys.eta[i]
            h2 = d[0] * d[0] + d[1] * d[1]
            yaw = (d[5] + math.pi) % (2.0 * math.pi) - math.pi
            dv = self.nav_nu[i, :3] - phys.nu[i, :3]
            self.nav_err_sum[i] += (h2, d[2] * d[2], yaw * yaw, float(dv @ dv))
            self.nav_err_max[i] = max(self.nav_err_max[i], math.sqrt(h2))
            self.nav_err_count[i] += 1

    def navigation_summary(self) -> dict[str, Any] | None:
        """Per ROV, RMS of estimate - truth over the recorded steps it flew: ``position_m``
        (horizontal), ``depth_m``, ``yaw_rad``, ``velocity_mps`` (body linear), the largest
        horizontal error ``max_position_m`` and ``samples``; None in ideal conditions."""
        if not self.realistic:
            return None
        out: dict[str, Any] = {}
        for r in self.rovs:
            c = int(self.nav_err_count[r.i])
            rms = np.sqrt(self.nav_err_sum[r.i] / max(c, 1))
            out[r.id] = {"position_m": float(rms[0]), "depth_m": float(rms[1]),
                         "yaw_rad": float(rms[2]), "velocity_mps": float(rms[3]),
                         "max_position_m": float(self.nav_err_max[r.i]), "samples": c}
        return out

    def _build_lanes(self) -> None:
        """Per ROV, in index order: parked flag, bound control method and (6,) row views of
        the state, command, force and ESC-scale arrays (so the step loop slices nothing)."""
        phys = self.phys
        self._lanes_eta = phys.eta
        self._lanes = [
            (bool(self.parked[i]), task.command_into, phys.eta[i], phys.nu[i], self.cmd[i],
             self.dem[i], self.ach[i], self.cmd_scale[i])
            for i, task in enumerate(self.tasks)
        ]
        self.build_telemetry_lanes()

    def _drain_batteries(self) -> None:
        """Draw the mean thruster power since the last drain (plus the hotel load) from every
        unparked ROV's pack."""
        steps = self.since_power
        if not steps:
            return
        dt = self.cfg.dt
        acc = self.power_acc
        for r in self.rovs:
            if not self.parked[r.i]:
                self.batteries[r.i].step(acc[r.i] / steps, steps * dt)
        acc[:] = 0.0
        self.since_power = 0

    def _record(self, t: float) -> None:
        """Store one sample per ROV at ``t`` (s); in realistic conditions with the navigation
        estimate beside the true state (the ``nav_*`` columns)."""
        samples = self.samples
        refs, extra = samples.refs, samples.extra
        parked = self.parked
        bats = self.batteries
        extra[:] = [(bats[r.i].soc_pct, r.exec_index, r.plan_battery, r.phase) for r in self.rovs]
        if self._batch is not None:  # the tasks' references are rows of the batch's
            np.copyto(refs, self._batch.ref, where=~parked[:, None])
        else:
            for r in self.rovs:
                if not parked[r.i]:
                    refs[r.i] = self.tasks[r.i].ref  # the reference of this step's command
        phys = self.phys
        nav = ({"nav_eta": self.nav_eta, "nav_nu": self.nav_nu, "parked": parked}
               if self.realistic else {})
        samples.store(t, phys.eta, phys.nu, self.cmd, phys.thrust, self.true_health,
                      self.est_health, self.dem, self.ach, **nav)

    def _advance_plant(self) -> None:
        """One plant step (current, degraded propellers, RK4), parked ROVs held, power summed; a
        vehicle that diverged is stranded at its last recorded pose and the failsafe begins."""
        phys = self.phys
        cmd = self.cmd
        if self.use_current:
            cur = self.cfg.current
            assert cur is not None
            cur.disturbance_into(phys.eta, self.gust, self.cfg.dt, self.cur_rng, self.tau_d)
        if self.realistic:
            self.true_nu_prev[:] = phys.nu
        if self.realistic and self.use_water:
            self.cfg.realistic.water.velocity_into(phys.eta, self.water_gust, self.cfg.dt,
                                                   self.water_rng, phys.water_buffer)
        if self.detect:
            self.prev_cmd[:] = cmd
        if self.degraded_true:
            cmd *= self.efficiency  # what degraded propellers deliver of their command
        try:
            phys.step(cmd, self.tau_d)
        except SimulationDivergedError as err:  # the diverged vehicle is stranded, the rest home
            self.event(phys.time, None, "diverged", error=str(err))
            self.on_divergence(phys.time, err)
        for i in self.parked_idx:
            phys.eta[i] = self.park_eta[i]
            phys.nu[i] = 0.0
            phys.thrust[i] = 0.0
        add_thruster_power(phys.thrust, self.power_acc)
        self.since_power += 1

    # ------------------------------------------------------------------ result
    def result(self, buf: NDArray[np.float64], sim_time: float, wall: float) -> MissionResult:
        """The :class:`MissionResult` of the run from its samples ``buf`` (n, M, NCOL)."""
        outcomes: dict[str, RovOutcome] = {}
        for r in self.rovs:
            b = buf[r.i]
            sim = sim_result(b)
            trace = RovTrace(sim, b[:, 35:41].copy(), b[:, 41].copy(), b[:, 43].copy(),
                             b[:, 42].astype(np.int64))
            clearance = (
                float(np.min(point_clearance(sim.position, self.obstacles)))
                if sim.t.size else math.inf
            )
            dist = float(np.linalg.norm(np.diff(sim.position, axis=0), axis=1).sum())
            bat = self.batteries[r.i]
            stranded = self.stranded.get(r.i)
            outcomes[r.id] = RovOutcome(
                rov=r.id,
                cages_inspected=tuple(r.cages_done),
                executed=tuple(r.executed),
                final_station=r.final_station,
                docked=stranded is None and r.mode == DONE and (r.docked or not r.executed),
                energy_wh=float(bat.energy_used_wh),
                battery_end_pct=float(bat.soc_pct),
                min_clearance_m=clearance,
                distance_m=dist,
                trace=trace,
                status="stranded" if stranded is not None else "docked",
                reason=stranded,
                failsafe=r.i in self.homing,
            )
        final_plan = Plan({r.id: RovPlan(tuple(r.executed)) for r in self.rovs})
        separation = self.separation.report()
        failure = self.failure
        if failure is None:
            missing = [c for c in self.intent.cages
                       if c not in {x for o in outcomes.values() for x in o.cages_inspected}]
            undocked = [o.rov for o in outcomes.values() if not o.docked]
            touched = [o.rov for o in outcomes.values() if o.min_clearance_m <= 0.0]
            stranded_rovs = [f"{o.rov} ({o.reason})" for o in outcomes.values()
                             if o.status == "stranded"]
            if touched:
                failure = f"net touched by {', '.join(touched)}"
            elif not separation.ok:
                failure = separation.describe()
            elif stranded_rovs:
                failure = f"stranded: {'; '.join(stranded_rovs)}"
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
            warnings=tuple(self.warnings),
            separation=separation,
        )
        metrics = result_metrics(res)
        if failure is None and metrics.n_collisions:
            bad = [r.rov_id for r in metrics.rovs if r.collided]
            failure = f"closer to a net than the body radius: {', '.join(bad)}"
        self.event(sim_time, None, "mission_end", success=failure is None, failure=failure,
                   rovs={o.rov: {"status": o.status, "station": o.final_station if o.docked
                                 else None, "reason": o.reason} for o in outcomes.values()})
        events = tuple(self.events)
        record = fault_record(self.injected, scenario_faults(self.sc), events, self.cfg.max_time_s,
                              self.plan_end_estimate_s, sim_time, self.warnings)
        conditions = (self.cfg.realistic.summary() if self.realistic else {"kind": "ideal"})
        return replace(res, metrics=metrics, success=failure is None, failure=failure,
                       events=events, fault_record=record, conditions=conditions,
                       navigation=self.navigation_summary())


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
    rp = (replanner if replanner is not None  # the run's own timing model (speeds, helix, recharge)
          else ExactReplanner(cfg.replan_time_limit_s, objective=cfg.replan_objective,
                              timing=TimingModel.from_settings(cfg),
                              makespan_tolerance_s=cfg.replan_makespan_tolerance_s))
    ex = _Executor(scenario, plan, intent, faults, rng, cfg, rp, recorder, progress)
    return ex.run()
