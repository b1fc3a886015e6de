"""Evaluation harness of the thruster fault detector (:mod:`aquachat.mission.detection`).

:func:`run_detection_case` flies one BlueROV2 along a trajectory with optional injected faults
(:class:`FaultCase`, the truth, plant side only) and runs a
:class:`~aquachat.mission.detection.FaultDetector` in the executor's loop order;
:func:`evaluate_detection` draws a seeded batch of such runs (random helix, current, ESC biases,
faults) and returns their :class:`DetectionStats` (delays, misses, false alarms per hour, health
errors). Used by ``tests/mission/test_detection.py`` and ``benchmarks/bench_detection.py``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from aquachat.guidance.helix import HelixTrajectory
from aquachat.mission.detection import Detection, DetectorParams, FaultDetector
from aquachat.mission.telemetry import (
    MotionSensorModel,
    Telemetry,
    TelemetryModel,
    _finite_positive,
)
from aquachat.vehicle.navigation import NavigationLane
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.physics import Physics
from aquachat.vehicle.sensors import ESC_TELEMETRY, realistic_suite
from aquachat.vehicle.sim import CurrentModel, TrackingTask, VehicleSpec
from aquachat.vehicle.thruster_config import N_THRUSTERS
from aquachat.vehicle.thrusters import ThrusterParams

__all__ = [
    "DetectionStats",
    "FaultCase",
    "RunOutcome",
    "evaluate_detection",
    "evaluate_robust",
    "motion_margin",
    "robust_conditions",
    "robust_run_rng",
    "run_detection_case",
]


@dataclass(frozen=True)
class FaultCase:
    """An injected fault of an evaluation run (the truth, plant side only).

    Parameters
    ----------
    thruster : int
        1-based thruster, 1..6.
    at_s : float
        Onset, s.
    health : float
        0 = failed (delivers 0 N, reads 0 A / 0 rpm); 0 < h < 1 = degraded (delivers ``h``
        times the command, the effectiveness model).
    """

    thruster: int
    at_s: float
    health: float = 0.0

    def __post_init__(self) -> None:
        if int(self.thruster) != self.thruster or not 1 <= self.thruster <= N_THRUSTERS:
            raise ValueError(
                f"FaultCase.thruster = {self.thruster!r} is outside the limit 1..{N_THRUSTERS}"
            )
        _finite_positive("FaultCase", "at_s", self.at_s, allow_zero=True)
        if not (math.isfinite(self.health) and 0.0 <= self.health < 1.0):
            raise ValueError(f"FaultCase.health = {self.health!r} is outside the limit [0, 1)")

    @property
    def index(self) -> int:
        """0-based thruster column."""
        return int(self.thruster) - 1

    @property
    def kind(self) -> Literal["failed", "degraded"]:
        """``"failed"`` for health 0, else ``"degraded"``."""
        return "failed" if self.health == 0.0 else "degraded"


@dataclass(frozen=True)
class RunOutcome:
    """Result of one evaluation run.

    Attributes
    ----------
    faults : tuple of FaultCase
        Injected faults, by onset (empty: a fault-free run).
    detections : tuple of Detection
    final_health : ndarray (6,)
        The detector's estimate at the end.
    duration_s : float
    t : ndarray (N,)
        Time of each control step, s.
    position_error_m : ndarray (N,)
        Distance to the reference at each step, m.
    excited_at_s : tuple of (float or None)
        Per fault: first time at or after its onset at which the thruster's expected thrust
        reached ``min_command_n`` (before that a fault has no effect and cannot be seen).
    """

    faults: tuple[FaultCase, ...]
    detections: tuple[Detection, ...]
    final_health: NDArray[np.float64] = field(repr=False)
    duration_s: float
    t: NDArray[np.float64] = field(repr=False)
    position_error_m: NDArray[np.float64] = field(repr=False)
    excited_at_s: tuple[float | None, ...] = ()

    @property
    def fault(self) -> FaultCase | None:
        """The first fault (None in a fault-free run); the statistics use this one."""
        return self.faults[0] if self.faults else None

    def detection_of(self, fault: FaultCase) -> Detection | None:
        """First detection of the fault's thruster at or after its onset."""
        for d in self.detections:
            if d.thruster == fault.thruster and d.t >= fault.at_s:
                return d
        return None

    def delay_of(self, fault: FaultCase) -> float | None:
        """Detection delay of a fault from its onset, s (None when not detected)."""
        d = self.detection_of(fault)
        return None if d is None else d.t - fault.at_s

    @property
    def true_detection(self) -> Detection | None:
        """First detection of the (first) faulty thruster at or after the onset."""
        return None if self.fault is None else self.detection_of(self.fault)

    @property
    def delay_s(self) -> float | None:
        """Detection delay of the (first) fault from its onset, s (None: not detected/no fault)."""
        return None if self.fault is None else self.delay_of(self.fault)

    @property
    def delay_after_excitation_s(self) -> float | None:
        """Detection delay of the (first) fault from the first time its thruster was commanded
        (see ``excited_at_s``), s; None when not detected."""
        d = self.true_detection
        if d is None or not self.excited_at_s or self.excited_at_s[0] is None:
            return None
        return d.t - self.excited_at_s[0]

    @property
    def false_alarms(self) -> tuple[Detection, ...]:
        """Detections of a thruster without a fault, or before its fault's onset."""
        onset = {f.thruster: f.at_s for f in reversed(self.faults)}
        return tuple(
            d for d in self.detections if d.thruster not in onset or d.t < onset[d.thruster]
        )

    @property
    def fault_free_time_s(self) -> float:
        """Simulated time without a fault (the whole run, or up to the first onset), s."""
        return self.duration_s if self.fault is None else min(self.fault.at_s, self.duration_s)

    @property
    def health_error(self) -> float | None:
        """|final health estimate - truth| of the (first) faulty thruster when detected."""
        if self.fault is None or self.true_detection is None:
            return None
        return abs(float(self.final_health[self.fault.thruster - 1]) - self.fault.health)

    @property
    def kind_correct(self) -> bool | None:
        """Whether the last declared kind of the (first) faulty thruster matches the truth."""
        if self.fault is None or self.true_detection is None:
            return None
        last = [d for d in self.detections if d.thruster == self.fault.thruster][-1]
        return last.kind == self.fault.kind

    def max_position_error(self, t_from: float = 0.0, t_to: float = math.inf) -> float:
        """Largest distance to the reference with ``t_from <= t <= t_to``, m (0 if none)."""
        m = (self.t >= t_from) & (self.t <= t_to)
        return float(self.position_error_m[m].max()) if np.any(m) else 0.0


@dataclass(frozen=True)
class DetectionStats:
    """Detection performance over a batch of runs (see :func:`evaluate_detection`)."""

    outcomes: tuple[RunOutcome, ...] = field(repr=False)

    def _faulty(self, kind: str | None = None) -> list[RunOutcome]:
        return [
            o
            for o in self.outcomes
            if o.fault is not None and (kind is None or o.fault.kind == kind)
        ]

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        return len(self.outcomes)

    @property
    def n_faulty(self) -> int:
        """Runs with an injected fault."""
        return len(self._faulty())

    def delays(self, kind: str | None = None) -> NDArray[np.float64]:
        """Detection delays (s) of the detected faults (optionally of one kind)."""
        return np.array([o.delay_s for o in self._faulty(kind) if o.delay_s is not None])

    def delays_after_excitation(self, kind: str | None = None) -> NDArray[np.float64]:
        """Delays (s) from the first use of the faulty thruster after the onset."""
        return np.array(
            [
                o.delay_after_excitation_s
                for o in self._faulty(kind)
                if o.delay_after_excitation_s is not None
            ]
        )

    def missed(self, kind: str | None = None) -> int:
        """Faults never detected by the end of their run."""
        return sum(1 for o in self._faulty(kind) if o.delay_s is None)

    def delay_summary(
        self, kind: str | None = None, *, from_excitation: bool = False
    ) -> dict[str, float]:
        """``{"mean", "p95", "max"}`` of the delays (from the onset, or from the first use of
        the thruster after it), s (NaN when none)."""
        d = self.delays_after_excitation(kind) if from_excitation else self.delays(kind)
        if d.size == 0:
            return {"mean": math.nan, "p95": math.nan, "max": math.nan}
        return {
            "mean": float(d.mean()),
            "p95": float(np.percentile(d, 95)),
            "max": float(d.max()),
        }

    @property
    def n_false_alarms(self) -> int:
        """Detections of healthy thrusters (or before an onset), all runs."""
        return sum(len(o.false_alarms) for o in self.outcomes)

    @property
    def fault_free_hours(self) -> float:
        """Simulated fault-free operation, h."""
        return sum(o.fault_free_time_s for o in self.outcomes) / 3600.0

    @property
    def false_alarms_per_hour(self) -> float:
        """False alarms per hour of fault-free operation."""
        h = self.fault_free_hours
        return self.n_false_alarms / h if h > 0 else math.nan

    @property
    def runs_with_false_alarm(self) -> float:
        """Fraction of runs with at least one false alarm."""
        return sum(1 for o in self.outcomes if o.false_alarms) / max(self.n_runs, 1)

    def health_errors(self, kind: str | None = None) -> NDArray[np.float64]:
        """|estimate - truth| of the detected faulty thrusters at the end of their run."""
        return np.array(
            [o.health_error for o in self._faulty(kind) if o.health_error is not None]
        )

    @property
    def misclassified(self) -> int:
        """Detected faults declared with the wrong kind (failed vs degraded)."""
        return sum(1 for o in self._faulty() if o.kind_correct is False)

    def table(self) -> list[tuple[str, str]]:
        """(name, value) rows for printing."""
        rows: list[tuple[str, str]] = [
            ("runs (with fault)", f"{self.n_runs} ({self.n_faulty})"),
        ]
        for kind in ("failed", "degraded"):
            n = len(self._faulty(kind))
            if n == 0:
                continue
            s = self.delay_summary(kind)
            rows.append(
                (
                    f"{kind}: delay mean / p95 / max (s)",
                    f"{s['mean']:.3f} / {s['p95']:.3f} / {s['max']:.3f}",
                )
            )
            s = self.delay_summary(kind, from_excitation=True)
            rows.append(
                (
                    f"{kind}: same, from first use after onset",
                    f"{s['mean']:.3f} / {s['p95']:.3f} / {s['max']:.3f}",
                )
            )
            rows.append((f"{kind}: missed", f"{self.missed(kind)} of {n}"))
            he = self.health_errors(kind)
            if he.size:
                rows.append(
                    (f"{kind}: health error mean / max", f"{he.mean():.3f} / {he.max():.3f}")
                )
        rows += [
            ("misclassified (failed <-> degraded)", str(self.misclassified)),
            ("false alarms (total)", str(self.n_false_alarms)),
            ("fault-free operation (h)", f"{self.fault_free_hours:.3f}"),
            ("false alarms per hour", f"{self.false_alarms_per_hour:.3f}"),
            ("runs with a false alarm", f"{self.runs_with_false_alarm:.3f}"),
        ]
        return rows


def _random_helix(rng: np.random.Generator) -> HelixTrajectory:
    """The benchmark helix (radius 3 m around (0, 0), 0 -> -5 m, 0.25 m/s) from a random start
    angle and turning direction."""
    return HelixTrajectory(
        center=(0.0, 0.0),
        radius=3.0,
        z_top=0.0,
        z_bottom=-5.0,
        pitch=0.5,
        speed=0.25,
        theta0=float(rng.uniform(0.0, 2.0 * math.pi)),
        ccw=bool(rng.integers(2)),
    )


def _random_course(
    rng: np.random.Generator, max_current_n: float, gust_std_n: float
) -> tuple[HelixTrajectory, CurrentModel]:
    """A run's course: the benchmark helix (:func:`_random_helix`) and a constant current force
    of uniform direction and magnitude ``U(0, max_current_n)`` N (NED) with gusts of std
    ``gust_std_n`` N, drawn from ``rng`` in that order."""
    traj = _random_helix(rng)
    ang = rng.uniform(0.0, 2.0 * math.pi)
    mag = rng.uniform(0.0, max_current_n)
    current = CurrentModel(
        force=(mag * math.cos(ang), mag * math.sin(ang), 0.0), gust_std=gust_std_n
    )
    return traj, current


def _seeded_batch(
    n_runs: int,
    rng: np.random.Generator,
    draw: Callable[[np.random.Generator], dict[str, Any]],
    only: Sequence[int] | None = None,
    **fixed: Any,
) -> DetectionStats:
    """``n_runs`` runs of :func:`run_detection_case`, each on its own generator seeded from
    ``rng``: ``draw(run_rng)`` gives the run's fault and drawn conditions (keyword arguments of
    :func:`run_detection_case`, ``"fault"`` among them), ``fixed`` the rest; with ``only``, just
    the runs of those 0-based indices (each the same run as in the whole batch)."""
    keep = None if only is None else {int(k) for k in only}
    if keep is not None and not all(0 <= k < n_runs for k in keep):
        raise ValueError(f"run indices {sorted(keep)} are outside the limit 0..{n_runs - 1}")
    outcomes = []
    for k in range(int(n_runs)):
        run_rng = np.random.default_rng(rng.integers(2**63))
        if keep is not None and k not in keep:
            continue
        drawn = draw(run_rng)
        fault = drawn.pop("fault")
        outcomes.append(run_detection_case(fault, run_rng, **drawn, **fixed))
    return DetectionStats(tuple(outcomes))


def _fault_cases(fault: FaultCase | Sequence[FaultCase] | None) -> tuple[FaultCase, ...]:
    """The injected faults of a run, by onset (at most one per thruster)."""
    if fault is None:
        faults: tuple[FaultCase, ...] = ()
    elif isinstance(fault, FaultCase):
        faults = (fault,)
    else:
        faults = tuple(sorted(fault, key=lambda f: f.at_s))
    for f in faults:
        if not isinstance(f, FaultCase):
            raise TypeError(f"run_detection_case fault must hold FaultCase, got {f!r}")
    if len({f.thruster for f in faults}) != len(faults):
        raise ValueError("run_detection_case: at most one fault per thruster")
    return faults


def run_detection_case(
    fault: FaultCase | Sequence[FaultCase] | None,
    rng: np.random.Generator,
    *,
    duration_s: float = 40.0,
    params: DetectorParams | None = None,
    telemetry: TelemetryModel | None = None,
    current: CurrentModel | None = None,
    trajectory: object | None = None,
    dt: float = 0.02,
    closed_loop: bool = True,
    motion: bool = True,
    motion_sensor: MotionSensorModel | None = None,
    plant: BlueROV2Params | None = None,
    plant_thrusters: ThrusterParams | None = None,
    esc: str = "rpm+current",
    navigation: bool = False,
    on_step: Callable[[float, FaultDetector, Physics], None] | None = None,
) -> RunOutcome:
    """Fly one BlueROV2 along a trajectory with an optional fault and run the detector.

    The loop is the executor's: ``TrackingTask`` command at ``t_k``, one :class:`Physics` step,
    telemetry from the actual thrust, ``detector.update(t_k + dt, ...)``; with ``closed_loop``
    the allocator's bounds follow the detector's health estimate
    (``task.allocator = task.allocator.with_bounds(*thrusters.bounds(detector.health))``).
    A failed thruster is injected through :meth:`Physics.set_health`; a degraded one scales the
    command the plant receives by its health (effectiveness model).

    Parameters
    ----------
    fault : FaultCase, sequence of FaultCase, or None
        Injected fault(s) (at most one per thruster).
    rng : numpy.random.Generator
        Only source of randomness (telemetry noise, gusts).
    duration_s : float
        Simulated time, s.
    params : DetectorParams or None
    telemetry : TelemetryModel or None
        Default: biases drawn from ``rng`` (std 0.02 A).
    current : CurrentModel or None
        Disturbance (default none).
    trajectory : Trajectory or None
        Default: the benchmark helix around (0, 0), radius 3 m, starting east.
    dt : float
        Control period, s.
    closed_loop : bool
        Feed the health estimate back to the allocator.
    motion : bool
        Give the detector the motion measurements of ``motion_sensor`` (default
        :class:`MotionSensorModel`).
    plant : BlueROV2Params or None
        The simulated vehicle; the controller and the detector keep the nominal model, so a
        different value models parameter mismatch.
    plant_thrusters : ThrusterParams or None
        The simulated thrusters (lag and thrust-per-rpm^2 error, e.g.
        :meth:`ThrusterParams.perturbed`); the controller and the detector keep the nominal
        T200 model.
    esc : {"rpm+current", "current", "none"}
        What the ESCs report (:data:`aquachat.vehicle.sensors.ESC_TELEMETRY`): ``"current"``
        drops the rpm of ``telemetry``; ``"none"`` (the stock Basic ESC) gives the detector no
        telemetry at all, only the motion measurements.
    navigation : bool
        The controller flies on the navigation filter's estimate
        (:class:`aquachat.vehicle.navigation.NavigationLane` with the realistic sensor suite:
        USBL 0.05 m at 1 Hz, DVL, depth, compass) instead of the true state, so its commands
        carry the estimate's noise; the detector's motion measurements stay those of
        ``motion_sensor``.
    on_step : callable(t, detector, physics) or None
        Optional observer (plotting, logging) called after each detector update.
    """
    _finite_positive("run_detection_case", "duration_s", duration_s)
    faults = _fault_cases(fault)
    params = params or DetectorParams()
    thrusters = ThrusterParams()
    bparams = BlueROV2Params()
    tel = telemetry or TelemetryModel.with_random_bias(rng)
    traj = trajectory if trajectory is not None else HelixTrajectory()
    task = TrackingTask(VehicleSpec(traj), bparams, thrusters, dt)  # type: ignore[arg-type]
    if esc not in ESC_TELEMETRY:
        raise ValueError(f"run_detection_case esc = {esc!r} is not one of {ESC_TELEMETRY}")
    phys = Physics(1, plant or bparams, plant_thrusters or thrusters, dt=dt)
    p0, _, y0, _ = traj.sample(0.0)  # type: ignore[attr-defined]
    phys.set_pose(0, p0, y0)
    det = FaultDetector(params, dt, thrusters=thrusters)

    eff = np.ones(N_THRUSTERS)
    health_true = np.ones(N_THRUSTERS)
    cmd = np.zeros(N_THRUSTERS)
    dem = np.zeros(6)
    ach = np.zeros(6)
    plant_cmd = phys.command_buffer
    tau_d = phys.disturbance_buffer
    gust = np.zeros((1, 2))
    use_current = current is not None and current.active
    n_injected = 0
    msensor = motion_sensor or MotionSensorModel()
    excited: list[float | None] = [None] * len(faults)
    min_cmd = params.min_command_n
    nu_prev = phys.nu[0].copy()
    lane = (
        NavigationLane(realistic_suite(), bparams, phys.eta[0].copy(), rng)
        if navigation
        else None
    )
    steps = int(round(duration_s / dt))
    errs = np.empty(steps)
    for k in range(steps):
        t = k * dt
        while n_injected < len(faults) and t >= faults[n_injected].at_s - 1e-12:
            f = faults[n_injected]
            n_injected += 1
            i = f.thruster - 1
            health_true[i] = f.health
            if f.health == 0.0:
                phys.set_health(0, np.where(health_true == 0.0, 0.0, 1.0))
            else:
                eff[i] = f.health
        if lane is None:
            task.command_into(phys.eta[0], phys.nu[0], t, cmd, dem, ach)
        else:
            est = lane.step(t, phys.eta[0], phys.nu[0], cmd)
            task.water_estimate[:] = est.water
            task.command_into(est.eta, est.nu, t, cmd, dem, ach)
        errs[k] = math.dist(task.ref[:3], phys.eta[0, :3])
        plant_cmd[0] = cmd * eff
        if use_current:
            assert current is not None
            current.disturbance_into(phys.eta, gust, dt, rng, tau_d)
        phys.step(plant_cmd, tau_d)
        meas = tel.measure(phys.thrust[0], cmd, health_true, rng)
        if esc == "none":
            meas = None
        elif esc == "current" and meas.rpm is not None:
            meas = Telemetry(current_a=meas.current_a)
        if motion:
            nu_now, acc = msensor.measure(nu_prev, phys.nu[0], dt, rng)
            nu_prev = nu_now
            found = det.update(t + dt, cmd, meas, nu=nu_now, nu_dot_meas=acc, eta=phys.eta[0])
        else:
            found = det.update(t + dt, cmd, meas)
        if found and closed_loop:
            task.allocator = task.allocator.with_bounds(*thrusters.bounds(det.health))
        for j in range(n_injected):
            if excited[j] is None and abs(det.expected_thrust[faults[j].index]) >= min_cmd:
                excited[j] = t + dt
        if on_step is not None:
            on_step(t + dt, det, phys)
    return RunOutcome(
        faults=faults,
        detections=det.detections,
        final_health=det.health,
        duration_s=steps * dt,
        t=np.arange(steps) * dt,
        position_error_m=errs,
        excited_at_s=tuple(excited),
    )


def evaluate_detection(
    n_runs: int,
    rng: np.random.Generator,
    *,
    duration_s: float = 40.0,
    p_no_fault: float = 0.25,
    p_failed: float = 0.5,
    degraded_range: Sequence[float] = (0.3, 0.7),
    params: DetectorParams | None = None,
    max_current_n: float = 5.0,
    gust_std_n: float = 1.0,
    report_rpm: bool = True,
    noise_scale: float = 1.0,
    degraded_reads: Literal["thrust", "command"] = "thrust",
    motion: bool = True,
    plant: BlueROV2Params | None = None,
    dt: float = 0.02,
) -> DetectionStats:
    """A seeded batch of single-ROV helix runs with random faults; detection statistics.

    Each run: helix (radius 3 m, 0 -> -5 m, 0.25 m/s) from a random start angle and turning
    direction, a constant current of random direction and magnitude ``U(0, max_current_n)`` N
    plus gusts, ESC biases ``N(0, 0.02^2)`` A; with probability ``1 - p_no_fault`` one fault on a
    uniformly drawn thruster at an onset ``U(5, duration - 10)`` s: failed with probability
    ``p_failed``, else degraded to ``U(*degraded_range)``.

    Parameters
    ----------
    n_runs : int
        Number of runs (>= 1).
    rng : numpy.random.Generator
        Only source of randomness; the same seed gives the same statistics.
    duration_s : float
        Length of each run, s (>= 20).
    report_rpm : bool
        Whether the ESCs report rpm (else current only).
    noise_scale : float
        Multiplies the default current noise (0.05 A), rpm noise (15 rpm) and bias std
        (0.02 A); the detector keeps assuming the default noise.
    degraded_reads : {"thrust", "command"}
        See :class:`TelemetryModel`.
    motion : bool
        Feed the motion measurements to the detector (see :func:`run_detection_case`).
    plant : BlueROV2Params or None
        Simulated vehicle (model mismatch); controller and detector keep the nominal model.

    Returns
    -------
    DetectionStats
    """
    if int(n_runs) != n_runs or n_runs < 1:
        raise ValueError(f"evaluate_detection n_runs = {n_runs!r} must be an integer >= 1")
    if not (math.isfinite(duration_s) and duration_s >= 20.0):
        raise ValueError(f"evaluate_detection duration_s = {duration_s!r} must be >= 20 s")
    for name, v in (("p_no_fault", p_no_fault), ("p_failed", p_failed)):
        if not (math.isfinite(v) and 0.0 <= v <= 1.0):
            raise ValueError(f"evaluate_detection {name} = {v!r} is outside the limit [0, 1]")
    lo_d, hi_d = (float(x) for x in degraded_range)
    if not 0.0 < lo_d <= hi_d < 1.0:
        raise ValueError(
            f"evaluate_detection degraded_range = {degraded_range!r} must satisfy 0 < lo <= hi < 1"
        )
    _finite_positive("evaluate_detection", "noise_scale", noise_scale)

    def draw(run_rng: np.random.Generator) -> dict[str, Any]:
        tel = TelemetryModel.with_random_bias(
            run_rng,
            bias_std_a=0.02 * noise_scale,
            current_noise_a=0.05 * noise_scale,
            rpm_noise=15.0 * noise_scale,
            report_rpm=report_rpm,
            degraded_reads=degraded_reads,
        )
        traj, current = _random_course(run_rng, max_current_n, gust_std_n)
        fault = None
        if run_rng.random() >= p_no_fault:
            thr = int(run_rng.integers(1, N_THRUSTERS + 1))
            at = float(run_rng.uniform(5.0, duration_s - 10.0))
            h = 0.0 if run_rng.random() < p_failed else float(run_rng.uniform(lo_d, hi_d))
            fault = FaultCase(thr, at, h)
        return {"fault": fault, "telemetry": tel, "trajectory": traj, "current": current}

    return _seeded_batch(
        n_runs, rng, draw, duration_s=duration_s, params=params, dt=dt, motion=motion,
        plant=plant,
    )


def motion_margin(det: FaultDetector) -> float:
    """How near the motion path of ``det`` is to declaring a healthy thruster now: the largest
    over its healthy thrusters of the smallest of ``glr / glr_threshold``, ``delta /
    allowance``, ``lead / glr_isolation`` (the ratio's lead over every other healthy
    thruster) and ``missing thrust / motion_min_deficit_n``; a thruster whose four are all at
    least 1 for ``motion_confirm_s`` is declared (dimensionless; 0 with no hypothesis)."""
    p = det.params
    glr = det.motion_likelihood_ratio
    delta = det.motion_deficit
    allowance = det.motion_allowance
    missing = delta * np.abs(det.expected_thrust) * det.effectiveness_baseline
    healthy = np.flatnonzero(det.health == 1.0)
    best = 0.0
    for i in healthy:
        others = [glr[i] - glr[j] for j in healthy if j != i]
        lead = min(others) / p.glr_isolation if others and p.glr_isolation > 0 else math.inf
        best = max(best, min(glr[i] / p.glr_threshold, delta[i] / allowance[i], lead,
                             missing[i] / p.motion_min_deficit_n
                             if p.motion_min_deficit_n > 0 else math.inf))
    return float(best)


def robust_run_rng(rng: np.random.Generator, index: int) -> np.random.Generator:
    """The generator of run ``index`` (0-based) of a batch seeded by ``rng``
    (:func:`evaluate_robust`, :func:`evaluate_detection`); advances ``rng`` past it."""
    if int(index) != index or index < 0:
        raise ValueError(f"robust_run_rng index = {index!r} must be an integer >= 0")
    for _ in range(int(index)):
        rng.integers(2**63)
    return np.random.default_rng(rng.integers(2**63))


def robust_conditions(
    run_rng: np.random.Generator,
    *,
    fraction: float = 0.3,
    hydro_fraction: float = 0.0,
    degraded_reads: Literal["thrust", "command"] = "command",
    max_current_n: float = 5.0,
    gust_std_n: float = 1.0,
) -> dict[str, Any]:
    """One run's drawn conditions of :func:`evaluate_robust` (before its fault), as keyword
    arguments of :func:`run_detection_case`: the plant's thrusters
    (:meth:`ThrusterParams.perturbed` by ``fraction``), its vehicle
    (:meth:`BlueROV2Params.perturbed` by ``hydro_fraction``; None when 0), ESC current biases,
    the helix and the current, drawn from ``run_rng`` in that order."""
    plant_thr = ThrusterParams().perturbed(run_rng, fraction)
    plant = BlueROV2Params().perturbed(run_rng, hydro_fraction) if hydro_fraction else None
    tel = TelemetryModel.with_random_bias(run_rng, degraded_reads=degraded_reads)
    traj, current = _random_course(run_rng, max_current_n, gust_std_n)
    return {
        "telemetry": tel, "trajectory": traj, "current": current, "plant": plant,
        "plant_thrusters": plant_thr,
    }


def evaluate_robust(
    health: float | None,
    n_runs: int,
    rng: np.random.Generator,
    *,
    esc: str = "rpm+current",
    degraded_reads: Literal["thrust", "command"] = "command",
    duration_s: float = 40.0,
    onset_range_s: Sequence[float] = (20.0, 30.0),
    fraction: float = 0.3,
    hydro_fraction: float = 0.0,
    max_current_n: float = 5.0,
    gust_std_n: float = 1.0,
    params: DetectorParams | None = None,
    dt: float = 0.02,
    only: Sequence[int] | None = None,
    on_step: Callable[[float, FaultDetector, Physics], None] | None = None,
) -> DetectionStats:
    """A seeded batch of helix runs whose plant thrusters differ from the detector's model.

    Each run draws, from its own generator (seeded from ``rng``): the plant's thrusters
    (:meth:`ThrusterParams.perturbed`: every lag time constant and thrust coefficient times
    ``1 + U(-fraction, fraction)``), optionally the plant's rigid-body and hydrodynamic
    parameters (:meth:`BlueROV2Params.perturbed` with ``hydro_fraction``), ESC current biases
    (std 0.02 A), the helix start and direction, a constant current ``U(0, max_current_n)`` N
    of random direction plus gusts, and -- unless ``health`` is None -- one fault on a uniformly
    drawn thruster at an onset ``U(*onset_range_s)`` s (the time before it is the detector's
    learning time on a healthy vehicle).

    Parameters
    ----------
    health : float or None
        The fault: 0 failed (0 N, reads 0 A / 0 rpm), 0 < h < 1 degraded (delivers ``h`` times
        its thrust), None fault-free.
    n_runs : int
    rng : numpy.random.Generator
        The only source of randomness.
    esc : {"rpm+current", "current", "none"}
        What the ESCs report (see :func:`run_detection_case`).
    degraded_reads : {"command", "thrust"}
        What a degraded thruster's telemetry follows (:class:`TelemetryModel`): ``"command"``
        (default: a fouled or damaged prop spinning at the commanded rpm, invisible to the
        telemetry) or ``"thrust"`` (a weak motor).
    duration_s : float
        Length of each run, s.
    onset_range_s : (float, float)
        Onset window, s.
    fraction, hydro_fraction : float
        Relative model error of the thrusters (lag, thrust coefficient) and of the vehicle.
    only : sequence of int, optional
        Fly only these runs of the batch (0-based; each the same run as in the whole batch),
        e.g. to look at one benchmark run again.
    on_step : callable(t, detector, physics) or None
        Observer of every run's steps (:func:`run_detection_case`; a new run has a new
        detector).

    Returns
    -------
    DetectionStats
    """
    if int(n_runs) != n_runs or n_runs < 1:
        raise ValueError(f"evaluate_robust n_runs = {n_runs!r} must be an integer >= 1")
    lo_s, hi_s = (float(x) for x in onset_range_s)
    if not 0.0 <= lo_s <= hi_s < duration_s:
        raise ValueError(
            f"evaluate_robust onset_range_s = {onset_range_s!r} must satisfy "
            f"0 <= lo <= hi < duration_s = {duration_s!r}"
        )

    def draw(run_rng: np.random.Generator) -> dict[str, Any]:
        drawn = robust_conditions(
            run_rng, fraction=fraction, hydro_fraction=hydro_fraction,
            degraded_reads=degraded_reads, max_current_n=max_current_n, gust_std_n=gust_std_n,
        )
        fault = None
        if health is not None:
            thr = int(run_rng.integers(1, N_THRUSTERS + 1))
            fault = FaultCase(thr, float(run_rng.uniform(lo_s, hi_s)), float(health))
        return {"fault": fault, **drawn}

    return _seeded_batch(
        n_runs, rng, draw, only, duration_s=duration_s, params=params, dt=dt, esc=esc,
        on_step=on_step,
    )
