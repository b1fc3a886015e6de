"""Fault handling of the mission executor: injected faults, the health estimate, detection.

The *plant* learns a fault at its onset (:meth:`FaultHandling.inject`): a failed thruster is cut
(:meth:`~aquachat.vehicle.physics.Physics.set_health`), a degraded one (health 0 < d < 1)
delivers d times its ESC command. The controller only learns it from the detector
(:meth:`FaultHandling.detect_step`: ESC telemetry of the thrust produced over the last step into
one :class:`~aquachat.mission.detection.FaultDetector` per ROV) or, in the ``"known"`` ablation,
``known_fault_delay_s`` after the onset; it then allocates delivered thrust within ``d_est``
times the T200 range and commands the ESC ``u / d_est`` (:meth:`FaultHandling._set_estimate`).
:class:`FaultHandling` is a mixin of :class:`aquachat.mission.executor._Executor`.

What happened to each fault is the run's ``faults.json`` (:func:`fault_record`, written by
:class:`aquachat.mission.records.RunRecorder`): the schedule, when the plant got it, when and how
the detector saw it, and the response. A fault scheduled at or after ``max_time_s``, or after the
plan's estimated end, is warned about before the run starts (:meth:`FaultHandling.fault_warnings`)
and recorded as ``not reached`` when the run ends before it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from aquachat.mission.config import MissionConfig
from aquachat.mission.faults import FaultSpec
from aquachat.mission.sequencing import DONE, RovState
from aquachat.world.models import Scenario

if TYPE_CHECKING:
    from aquachat.mission.detection import FaultDetector
    from aquachat.mission.telemetry import TelemetryModel
    from aquachat.vehicle.physics import Physics
    from aquachat.vehicle.sim import TrackingTask

__all__ = ["REFINE_STEP", "FaultHandling", "fault_record"]

REFINE_STEP: float = 0.02
"""Smallest change of a degraded thruster's estimated effectiveness the allocator adopts."""


class FaultHandling:
    """Injected faults, the allocator's health estimate and fault detection (a mixin; the
    executor owns the state it names).

    The executor provides the attributes annotated here and the methods ``event(t, rov, kind,
    **data)`` and ``replan(t, reason, rov)``.

    Attributes
    ----------
    true_health, est_health, known_health : ndarray (n, 6)
        Plant health, the allocator's estimate, the faults the scenario declares.
    efficiency : ndarray (n, 6)
        Fraction of its command each thruster delivers (1 unless degraded).
    cmd_scale : ndarray (n, 6)
        ESC command factor ``1 / d_est`` of thrusters estimated degraded (else 1).
    degraded_true, degraded_est : bool
        Some thruster is degraded in the plant / in the estimate (the per-step loop skips the
        scaling otherwise).
    injected : list of FaultSpec
        Faults to inject, by onset; ``next_fault`` indexes the next one, due at
        ``next_fault_t`` (s).
    """

    sc: Scenario
    cfg: MissionConfig
    phys: Physics
    tasks: list[TrackingTask]
    rovs: list[RovState]
    true_health: NDArray[np.float64]
    est_health: NDArray[np.float64]
    known_health: NDArray[np.float64]
    efficiency: NDArray[np.float64]
    cmd_scale: NDArray[np.float64]
    degraded_true: bool
    degraded_est: bool
    injected: list[FaultSpec]
    next_fault: int
    next_fault_t: float
    pending_known: list[tuple[float, FaultSpec]]
    detect: bool
    detectors: list[FaultDetector]
    telemetry: TelemetryModel | None
    tel_rng: np.random.Generator
    prev_cmd: NDArray[np.float64]
    active: list[RovState]
    _tel_thrust: NDArray[np.float64]
    _tel_lanes: list[tuple[int, NDArray[np.float64], NDArray[np.float64],
                           NDArray[np.float64], FaultDetector]]

    # the executor's (declared for the type checker; the executor's methods take precedence)
    event: Any
    replan: Any
    realistic: bool
    detect_on_estimate: Any

    total_estimate: float

    # ------------------------------------------------------------------ before the run
    def fault_warnings(self) -> list[str]:
        """Warnings (also ``fault_warning`` events at t = 0) for each injected fault outside
        the mission's span: at or after ``max_time_s`` (never reached), or after the plan's
        estimated end (``total_estimate``; reached only if the mission runs longer)."""
        out: list[str] = []
        limit = self.cfg.max_time_s
        end = self.total_estimate
        for f in self.injected:
            if f.at_s >= limit:
                msg = (f"fault {f.to_text()} is at or after the time limit max_time_s = "
                       f"{limit:g} s: it will not be reached")
            elif f.at_s > end:
                msg = (f"fault {f.to_text()} is after the plan's estimated end (about "
                       f"{end:.0f} s): it is reached only if the mission runs longer")
            else:
                continue
            out.append(msg)
            self.event(0.0, f.rov, "fault_warning", thruster=f.thruster, at_s=f.at_s,
                       message=msg)
        return out

    # ------------------------------------------------------------------ per step
    def inject_due(self, t: float) -> None:
        """Inject every fault whose onset has come by ``t`` (s)."""
        faults = self.injected
        fi = self.next_fault
        while fi < len(faults) and faults[fi].at_s <= t + 1e-9:
            self.inject(faults[fi], t)
            fi += 1
        self.next_fault = fi
        self.next_fault_t = faults[fi].at_s - 1e-9 if fi < len(faults) else math.inf

    def detect_step(self, k: int, t: float) -> None:
        """Detection at control step ``k`` (time ``t``, s): telemetry of the thrust produced over
        the last step into each active ROV's detector (every ``telemetry_every`` steps), or the
        "known" ablation's due faults."""
        if self.detect:
            if k % self.cfg.telemetry_every == 0:
                self._telemetry_step(t)
        elif self.pending_known:
            self._deliver_known(t)

    def _telemetry_step(self, t: float) -> None:
        """One telemetry sample and detector update per active ROV at ``t`` (s)."""
        if self.phys.thrust is not self._tel_thrust:
            self.build_telemetry_lanes()  # the plant replaced its arrays: fresh row views
        tel = self.telemetry
        assert tel is not None
        measure = tel.measure
        tel_rng = self.tel_rng
        for i, thrust, prev_cmd, true_health, detector in self._tel_lanes:
            tm = measure(thrust, prev_cmd, true_health, tel_rng)
            found = (self.detect_on_estimate(i, t, prev_cmd, tm, detector) if self.realistic
                     else detector.update(t, prev_cmd, tm))
            self.handle_detections(i, t, found)
            if self.degraded_est:
                self._refine_estimate(i, detector.health)

    def handle_detections(self, i: int, t: float, found: Sequence[Any]) -> None:
        """ROV ``i``'s detections at ``t`` (s): each one below the current estimate (and not a
        failure of a thruster the scenario declares degraded) is adopted (:meth:`on_detection`)."""
        for d in found:
            if self.known_health[i, d.index] < 1.0 and d.kind == "failed":
                continue
            if d.health_estimate < self.est_health[i, d.index] - 1e-9:
                self.on_detection(i, t, d.thruster, d.health_estimate, d.kind)

    def build_telemetry_lanes(self) -> None:
        """Per active ROV: index and (6,) row views of thrust, last command and true health,
        and its detector (rebuilt when the active set changes)."""
        phys = self.phys
        self._tel_thrust = phys.thrust
        self._tel_lanes = (
            [(r.i, phys.thrust[r.i], self.prev_cmd[r.i], self.true_health[r.i],
              self.detectors[r.i]) for r in self.active]
            if self.detect else []
        )

    def _deliver_known(self, t: float) -> None:
        """The "known" ablation: faults whose delay has passed by ``t`` (s) count as detected."""
        due = [p for p in self.pending_known if p[0] <= t + 1e-9]
        if due:
            self.pending_known = [p for p in self.pending_known if p[0] > t + 1e-9]
            for _, f in due:
                i = self.sc.rov_ids.index(f.rov)
                self.on_detection(i, t, f.thruster, f.health, "known")

    # ------------------------------------------------------------------ faults
    def inject(self, f: FaultSpec, t: float) -> None:
        """Fault ``f`` reaches the plant at ``t`` (s); the "known" ablation schedules its news."""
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
        """ROV ``i``'s thruster ``thruster`` (1-based) is detected at health ``health`` at ``t``
        (s): the allocator adopts it (never above the declared health) and the mission replans
        (unless the ROV is docked with nothing to do)."""
        r = self.rovs[i]
        est = self.est_health[i].copy()
        est[thruster - 1] = min(health, self.known_health[i, thruster - 1])
        self._set_estimate(i, est)
        self.event(t, r.id, "fault_detected", thruster=thruster, health_estimate=health,
                   detection=kind)
        if r.mode == DONE and r.docked:
            return  # a docked ROV with nothing to do: the new health matters at the next replan
        self.replan(t, "fault", r)



# ---------------------------------------------------------------------- the record
def _fault_kind(health: float) -> str:
    return "fail" if health == 0.0 else "degrade"


def _response(f_rov: str, t_det: float, events: Sequence[Any]) -> dict[str, Any]:
    """What the executor did about a detection of ``f_rov`` at ``t_det`` (s): the events at that
    instant (``replan`` / ``replan_failed`` it triggered, a failsafe already running)."""
    same = [e for e in events if abs(e.t - t_det) <= 1e-9]
    for e in same:
        if e.kind == "replan" and e.rov == f_rov:
            plan = e.data.get("plan", {}).get(f_rov, [])
            if f_rov in e.data.get("incapable", ()):
                station = plan[0].split(":", 1)[1] if plan else None
                return {"kind": "forced_dock", "t_s": e.t, "station": station,
                        "detail": "no 4-DOF control (rule 6): replanned to dock at once"}
            return {"kind": "replan", "t_s": e.t, "plan": list(plan),
                    "detail": "replanned the remaining work"}
        if e.kind == "replan_failed" and e.rov == f_rov:
            return {"kind": "failsafe", "t_s": e.t, "detail": f"replan failed: "
                    f"{e.data.get('error')}; every ROV brought to a station"}
    earlier = [e for e in events if e.kind == "failsafe" and e.t <= t_det + 1e-9]
    if earlier:
        return {"kind": "none", "t_s": None,
                "detail": f"the failsafe was already bringing every ROV home "
                          f"(since t = {earlier[0].t:.2f} s)"}
    return {"kind": "none", "t_s": None,
            "detail": "the ROV was docked with nothing left to do"}


def fault_record(
    schedule: Sequence[FaultSpec],
    declared: Sequence[FaultSpec],
    events: Sequence[Any],
    max_time_s: float,
    plan_end_estimate_s: float,
    sim_time_s: float,
    warnings: Sequence[str] = (),
) -> dict[str, Any]:
    """The ``faults.json`` content of a run (a pure function of its schedule and events).

    Parameters
    ----------
    schedule : sequence of FaultSpec
        Faults injected during the run (by onset).
    declared : sequence of FaultSpec
        Faults the scenario declares (known from t = 0).
    events : sequence of MissionEvent
        The run's events (``fault_injected``, ``fault_detected``, ``replan``,
        ``replan_failed``, ``failsafe``, ``stranded``).
    max_time_s, plan_end_estimate_s, sim_time_s : float
        The time limit, the plan's estimated end and when the run ended, s.
    warnings : sequence of str
        The run's warnings.

    Returns
    -------
    dict
        ``schedule``: per fault ``rov``, ``thruster``, ``at_s``, ``kind`` (``fail`` /
        ``degrade``), ``health``, ``status`` (``injected`` / ``not reached``) with
        ``injected_at_s``, ``detection`` (``detected_at_s``, ``delay_s``, ``verdict``: the
        detector's kind ``failed`` / ``degraded`` / ``known``, ``health_estimate``,
        ``estimate_error``, ``verdict_correct``: failed when failed, degraded when degraded;
        None when not detected) and ``response`` (``kind``: ``replan``, ``forced_dock``,
        ``failsafe`` or ``none``, ``t_s``, ``detail``); ``declared``; ``unmatched_detections``
        (detections of no scheduled fault: false alarms); ``failsafe`` (``t_s``, ``reason``)
        or None; ``stranded`` (ROV -> reason); the times and ``warnings``.
    """
    injected = [e for e in events if e.kind == "fault_injected"]
    detected = [e for e in events if e.kind == "fault_detected"]
    used_inj: set[int] = set()
    used_det: set[int] = set()
    rows: list[dict[str, Any]] = []
    for f in schedule:
        row: dict[str, Any] = {"rov": f.rov, "thruster": f.thruster, "at_s": f.at_s,
                               "kind": _fault_kind(f.health), "health": f.health}
        k_inj = next((k for k, e in enumerate(injected) if k not in used_inj and e.rov == f.rov
                      and e.data.get("thruster") == f.thruster), None)
        if k_inj is None:
            why = ("at or after the time limit" if f.at_s >= max_time_s
                   else f"after the run ended at {sim_time_s:.2f} s")
            row.update(status="not reached", reason=why, injected_at_s=None, detection=None,
                       response={"kind": "none", "t_s": None, "detail": "never injected"})
            rows.append(row)
            continue
        used_inj.add(k_inj)
        t_inj = injected[k_inj].t
        row.update(status="injected", injected_at_s=t_inj)
        k_det = next((k for k, e in enumerate(detected) if k not in used_det and e.rov == f.rov
                      and e.data.get("thruster") == f.thruster and e.t >= t_inj - 1e-9), None)
        if k_det is None:
            row.update(detection=None, response={"kind": "none", "t_s": None,
                                                 "detail": "not detected"})
            rows.append(row)
            continue
        used_det.add(k_det)
        d = detected[k_det]
        est = float(d.data.get("health_estimate", math.nan))
        verdict = str(d.data.get("detection"))
        row["detection"] = {
            "detected_at_s": d.t, "delay_s": d.t - t_inj, "verdict": verdict,
            "health_estimate": est, "estimate_error": abs(est - f.health),
            "verdict_correct": verdict == "known" or (verdict == "failed") == (f.health == 0.0),
        }
        row["response"] = _response(f.rov, d.t, events)
        rows.append(row)
    unmatched = [{"rov": e.rov, "thruster": e.data.get("thruster"), "t_s": e.t,
                  "verdict": e.data.get("detection"),
                  "health_estimate": e.data.get("health_estimate")}
                 for k, e in enumerate(detected) if k not in used_det]
    fs = next((e for e in events if e.kind == "failsafe"), None)
    return {
        "schedule": rows,
        "declared": [{"rov": f.rov, "thruster": f.thruster, "kind": _fault_kind(f.health),
                      "health": f.health} for f in declared],
        "unmatched_detections": unmatched,
        "failsafe": None if fs is None else {"t_s": fs.t, "reason": fs.data.get("reason")},
        "stranded": {e.rov: e.data.get("reason") for e in events if e.kind == "stranded"},
        "max_time_s": max_time_s,
        "plan_end_estimate_s": plan_end_estimate_s,
        "sim_time_s": sim_time_s,
        "warnings": list(warnings),
    }
