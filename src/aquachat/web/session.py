"""Server-side state of one browser session (in memory): the world, the proposals and their
history, the HAP loop waiting for the person, the approved plan, the simulation.

Planning and simulating run in background threads; the page polls :meth:`ConsoleSession.snapshot`.
HAP's :class:`~aquachat.approaches.hap.Operator` protocol is the human-feedback hook: a
:class:`WebOperator` shows each round's review on the page and blocks HAP's thread until the
person approves, sends feedback or stops (or the session cancels the loop).

Every action that cannot be done now (approving an invalid plan, simulating without an approved
plan, a second plan request while one runs) raises :class:`ConsoleConflict` with the reason;
bad input raises :class:`ConsoleInputError`; the app turns both into 4xx answers.
"""

from __future__ import annotations

import io
import json
import logging
import queue
import re
import secrets
import shutil
import threading
import time
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aquachat import api
from aquachat._input import InputRejected, load_json_strict, load_yaml_strict
from aquachat.approaches.base import PlanResult
from aquachat.approaches.hap import OperatorDecision, PlanReview
from aquachat.llm.client import LLMError
from aquachat.llm.reply import feedback_text
from aquachat.web import views
from aquachat.web.requests import DecisionRequest, PlanRequest, ScenarioUpload, SimulateRequest
from aquachat.world.io import ScenarioError, parse_scenario
from aquachat.world.models import Scenario

__all__ = [
    "ConsoleConflict",
    "ConsoleInputError",
    "ConsoleSession",
    "ConsoleSettings",
    "ModelChoice",
    "SessionStore",
    "WebOperator",
    "bundled_transcripts",
    "read_uploaded_scenario",
]

log = logging.getLogger("aquachat.web")

_OPENAI_SPEC = re.compile(r"^openai:[A-Za-z0-9._:/@+-]{1,100}$")
_FIGURE_NAME = re.compile(r"^[A-Za-z0-9_.-]{1,80}\.(png|html)$")
_REVIEW_POLL_S = 0.25


class ConsoleInputError(ValueError):
    """A request the console cannot use (bad upload, unknown model spec, bad fault): 400."""


class ConsoleConflict(RuntimeError):
    """An action that does not fit the session's state now: 409."""


@dataclass(frozen=True)
class ModelChoice:
    """A model the page offers: its spec (what :func:`aquachat.llm.make_client` reads) and a
    label (for a bundled transcript, its file name, not the server's path)."""

    spec: str
    label: str


def bundled_transcripts() -> tuple[ModelChoice, ...]:
    """The recorded model transcripts shipped with the package, as ``replay:`` choices."""
    from importlib import resources

    folder = resources.files("aquachat.bench").joinpath("data", "transcripts")
    found = sorted(p for p in folder.iterdir() if p.name.endswith(".jsonl"))
    return tuple(ModelChoice(f"replay:{p}", f"replay: {p.name} (recorded)") for p in found)


@dataclass(frozen=True)
class ConsoleSettings:
    """How the console was started.

    Attributes
    ----------
    scenario : str
        Built-in id or file of the world each new session starts with.
    llm : str or None
        The model spec given on the command line (offered first).
    work_dir : Path
        Where run folders are written (one sub-folder per session).
    models : tuple of ModelChoice
        Models offered besides ``llm`` and ``openai:MODEL`` typed by the person.
    max_sessions : int
        Sessions kept in memory (the least recently used is dropped beyond it).
    """

    scenario: str = "paper-w0"
    llm: str | None = None
    work_dir: Path = field(default_factory=lambda: Path("runs") / "console")
    models: tuple[ModelChoice, ...] = field(default_factory=bundled_transcripts)
    max_sessions: int = 16

    @property
    def model_choices(self) -> tuple[ModelChoice, ...]:
        """Every model the page offers, the command line's first."""
        first = (ModelChoice(self.llm, f"{self.llm} (command line)"),) if self.llm else ()
        return first + tuple(m for m in self.models if m.spec != self.llm)

    def check_model(self, spec: str | None) -> str | None:
        """``spec`` when the console offers it (or it is ``openai:MODEL``), else an error.

        Raises
        ------
        ConsoleInputError
            A spec the console does not offer (a page cannot make the server read a file of
            its choosing).
        """
        if spec is None or spec == "":
            return None
        if spec in {m.spec for m in self.model_choices} or _OPENAI_SPEC.match(spec):
            return spec
        raise ConsoleInputError(
            f"llm: {spec!r} is not a model this console offers; choose one from the list or type "
            "openai:MODEL (start the console with --llm SPEC for another)")


def read_uploaded_scenario(upload: ScenarioUpload) -> Scenario:
    """The world of an uploaded scenario file, through the package's strict readers.

    JSON for a ``.json`` name, else YAML, read as :func:`aquachat.world.io.load_scenario_file`
    reads files (no tags, few aliases, no duplicate keys, bounded nesting; one JSON document
    without NaN), then the scenario schema. Raises :class:`ConsoleInputError` with the reader's
    message (field path, value, rule) for anything refused.
    """
    name = Path(upload.filename).name or "upload"
    if not upload.text.strip():
        raise ConsoleInputError(f"invalid scenario {name}: the file is empty")
    is_json = name.lower().endswith(".json")
    try:
        data = (load_json_strict(upload.text, source=name, what="scenario file") if is_json
                else load_yaml_strict(upload.text, source=name, what="scenario file"))
    except InputRejected as err:
        kind = "JSON" if is_json else "YAML"
        problems = "\n".join(f"  - not valid {kind}: {q}" for q in err.problems)
        raise ConsoleInputError(f"invalid scenario {name}:\n{problems}") from None
    try:
        return parse_scenario(data, name)
    except ScenarioError as err:
        raise ConsoleInputError(str(err)) from None


def _error_text(err: BaseException) -> str:
    """What the page shows for a failed plan or run: the API's message; for anything else the
    exception's class only (details go to the server log)."""
    if isinstance(err, api.AquachatError | LLMError | ConsoleInputError):
        text = str(err)
        if isinstance(err, api.PlanRejected):
            text += "\n" + err.report.to_text()
        return text
    return f"internal error ({type(err).__name__}); the console's log has the details"


class WebOperator:
    """HAP's operator on the page: each review is shown; the thread waits for the person.

    Parameters
    ----------
    show : callable(PlanReview)
        Puts the review on the page (called in HAP's thread).
    cancelled : threading.Event
        Set when the session drops the loop; the operator then answers ``stop``.
    """

    def __init__(self, show: Callable[[PlanReview], None], cancelled: threading.Event) -> None:
        self._show = show
        self._cancelled = cancelled
        self._answers: queue.Queue[OperatorDecision] = queue.Queue(maxsize=1)

    def answer(self, decision: OperatorDecision) -> None:
        """Hand the person's decision to the waiting loop."""
        self._answers.put_nowait(decision)

    def review(self, review: PlanReview) -> OperatorDecision:
        self._show(review)
        while not self._cancelled.is_set():
            try:
                return self._answers.get(timeout=_REVIEW_POLL_S)
            except queue.Empty:
                continue
        return OperatorDecision("stop")


@dataclass
class _Job:
    """One background task (planning or a run): state, progress, error text."""

    kind: str
    state: str = "running"
    error: str | None = None
    progress: float = 0.0
    sim_t: float = 0.0
    total: float = 0.0
    started: float = field(default_factory=time.time)
    ended: float | None = None
    cancelled: threading.Event = field(default_factory=threading.Event)

    def finish(self, state: str, error: str | None = None) -> None:
        """End the job as ``"done"`` or ``"failed"`` (with the text the page shows)."""
        self.state, self.error, self.ended = state, error, time.time()


class ConsoleSession:
    """One browser session's state. Every public method takes the session's lock; background
    threads take it to publish results. ``version`` grows with every change the page shows."""

    def __init__(self, session_id: str, settings: ConsoleSettings) -> None:
        self.id = session_id
        self.settings = settings
        self.lock = threading.RLock()
        self.version = 0
        self.last_used = time.time()
        self.scenario: Scenario = api.load_scenario(settings.scenario)
        self.scenario_source = f"built-in {self.scenario.id}" if settings.scenario == \
            self.scenario.id else str(settings.scenario)
        self.history: list[dict[str, Any]] = []
        self.proposal: dict[str, Any] | None = None
        self._proposal_result: PlanResult | None = None
        self.approved: PlanResult | None = None
        self.plan_job: _Job | None = None
        self.sim_job: _Job | None = None
        self.run: dict[str, Any] | None = None
        self.run_dir: Path | None = None
        self._operator: WebOperator | None = None
        self._hap_review: dict[str, Any] | None = None
        self._runs = 0

    # ------------------------------------------------------------------------------- state
    def _changed(self) -> None:
        self.version += 1

    def _busy(self) -> str | None:
        if self.plan_job is not None and self.plan_job.state in ("running", "review"):
            return "a plan request is still running (stop it, or wait)"
        if self.sim_job is not None and self.sim_job.state in ("running", "saving"):
            return "a simulation is running"
        return None

    def _drop_plan_state(self) -> None:
        """Forget the proposal, the approval and the run (a running HAP loop is cancelled)."""
        if self.plan_job is not None:
            self.plan_job.cancelled.set()
        self.proposal = None
        self._proposal_result = None
        self.approved = None
        self._hap_review = None
        self._operator = None
        self.sim_job = None
        self.run = None
        self.run_dir = None

    def snapshot(self) -> dict[str, Any]:
        """Everything the page shows, JSON-ready."""
        with self.lock:
            self.last_used = time.time()
            return {
                "version": self.version,
                "scenario": views.scenario_view(self.scenario, self.scenario_source),
                "history": list(self.history),
                "proposal": self.proposal,
                "review": self._hap_review,
                "approved": self.approved is not None,
                "plan_job": None if self.plan_job is None else _job_view(self.plan_job),
                "sim_job": None if self.sim_job is None else _job_view(self.sim_job),
                "run": self.run,
            }

    # ---------------------------------------------------------------------------- scenario
    def pick_scenario(self, scenario_id: str) -> None:
        """Switch to a built-in world (drops the proposals of the previous one)."""
        from aquachat.world.registry import KNOWN_SCENARIO_IDS

        if scenario_id.partition("@")[0] not in KNOWN_SCENARIO_IDS:
            raise ConsoleInputError(f"scenario: unknown id {scenario_id!r}; built-in ids: "
                                    + ", ".join(KNOWN_SCENARIO_IDS))
        try:
            world = api.load_scenario(scenario_id)
        except api.InputError as err:
            raise ConsoleInputError(str(err)) from None
        self._set_world(world, f"built-in {scenario_id}")

    def upload_scenario(self, upload: ScenarioUpload) -> None:
        """Switch to an uploaded world (YAML/JSON text; refused with the reader's reasons)."""
        world = read_uploaded_scenario(upload)
        self._set_world(world, f"uploaded {Path(upload.filename).name}")

    def _set_world(self, world: Scenario, source: str) -> None:
        with self.lock:
            busy = self._busy()
            if busy:
                raise ConsoleConflict(f"cannot change the world now: {busy}")
            self._drop_plan_state()
            self.plan_job = None
            self.scenario = world
            self.scenario_source = source
            self.history.append({"n": len(self.history) + 1, "kind": "world",
                                 "text": f"world {world.id} ({source})"})
            self._changed()

    # ---------------------------------------------------------------------------- planning
    def start_plan(self, request: PlanRequest) -> None:
        """Start planning in a background thread (HAP: the loop waits for the person)."""
        llm = self.settings.check_model(request.llm)
        if request.approach != "exact" and llm is None:
            raise ConsoleInputError(f"llm: the {request.approach} approach needs a model; pick "
                                    "one (a recorded transcript replays offline)")
        with self.lock:
            busy = self._busy()
            if busy:
                raise ConsoleConflict(busy)
            self._drop_plan_state()
            job = _Job("plan")
            self.plan_job = job
            options: dict[str, Any] = {"approach": request.approach}
            if request.approach != "exact":
                options["llm"] = llm
                if request.fallback_exact:
                    options["fallback"] = "exact"
            if request.approach in ("hap", "mas"):
                options["max_rounds"] = request.rounds
            if request.approach == "hap":
                self._operator = WebOperator(
                    lambda review: self._show_review(job, request, review), job.cancelled)
                options["operator"] = self._operator
            self._changed()
        threading.Thread(target=self._plan_thread, args=(job, request, options, self.scenario),
                         name=f"console-plan-{self.id[:6]}", daemon=True).start()

    def _plan_thread(self, job: _Job, request: PlanRequest, options: dict[str, Any],
                     world: Scenario) -> None:
        try:
            result = api.plan(request.instruction, world, **options)
        except Exception as err:  # shown on the page; genuine bugs logged with their trace
            if not isinstance(err, api.AquachatError | LLMError):
                log.exception("planning failed")
            with self.lock:
                if job is self.plan_job and not job.cancelled.is_set():
                    job.finish("failed", _error_text(err))
                    self._hap_review = None
                    self.history.append({"n": len(self.history) + 1, "kind": "error",
                                         "approach": request.approach,
                                         "instruction": request.instruction,
                                         "text": job.error})
                    self._changed()
            return
        with self.lock:
            if job is not self.plan_job or job.cancelled.is_set():
                return
            job.finish("done")
            self._hap_review = None
            view = views.plan_result_view(result, world)
            self.proposal = {**view, "instruction": request.instruction, "source": "result"}
            self._proposal_result = result
            hap_approved = request.approach == "hap" and result.valid and not result.fallback
            if hap_approved:
                self.approved = result
            self.history.append(_history_entry(len(self.history) + 1, request, view,
                                               "approved in the HAP loop" if hap_approved
                                               else None))
            self._changed()

    def _show_review(self, job: _Job, request: PlanRequest, review: PlanReview) -> None:
        """HAP round on show (called in HAP's thread)."""
        result = PlanResult(plan=review.plan, report=review.report if review.plan else None,
                            intent=None, approach="hap", read_by="llm", rounds=review.round,
                            llm=request.llm)
        view = views.plan_result_view(result, self.scenario)
        view["report"] = views.report_view(review.report)
        view["valid"] = bool(review.plan is not None and review.report.valid)
        with self.lock:
            if job is not self.plan_job:
                return
            job.state = "review"
            self._hap_review = {
                **view, "round": review.round, "max_rounds": request.rounds,
                "instruction": request.instruction,
                "findings_feedback": feedback_text(review.report.findings),
            }
            self.history.append(_history_entry(len(self.history) + 1, request, view, None,
                                               hap_round=review.round))
            self._changed()

    def decide(self, decision: DecisionRequest) -> None:
        """The person's answer: to the HAP round on show, else to the proposal (approve)."""
        with self.lock:
            if self._hap_review is not None and self._operator is not None:
                self._answer_hap(decision)
                return
            if decision.action != "approve":
                raise ConsoleConflict(
                    "feedback goes to the HAP planner: pick the hap approach, or change the "
                    "instruction and plan again" if decision.action == "revise"
                    else "there is no HAP loop to stop")
            result = self._proposal_result
            if result is None:
                raise ConsoleConflict("there is no plan to approve; plan first")
            if result.plan is None:
                raise ConsoleConflict("the approach produced no plan: there is nothing to "
                                      "approve (the notes say why)")
            if not result.valid:
                raise ConsoleConflict("the validator rejects this plan (or its approach did not "
                                      "accept it): it cannot be approved")
            self.approved = result
            self._mark_last(f"approved{' (FALLBACK plan)' if result.fallback else ''}")
            self._changed()

    def _answer_hap(self, decision: DecisionRequest) -> None:
        review = self._hap_review
        assert review is not None and self._operator is not None
        feedback = decision.feedback.strip()
        if decision.action == "approve" and not review["valid"]:
            raise ConsoleConflict("the validator rejects this plan: give feedback or stop")
        if decision.action == "revise" and not feedback:
            raise ConsoleConflict("feedback is empty: write what to change (or use the "
                                  "validator's findings)")
        self._mark_last({"approve": "approved", "revise": "feedback sent",
                         "stop": "stopped"}[decision.action], feedback)
        self._hap_review = None
        if self.plan_job is not None:
            self.plan_job.state = "running"
        self._operator.answer(OperatorDecision(decision.action, feedback))
        self._changed()

    def _mark_last(self, decision: str, feedback: str = "") -> None:
        for entry in reversed(self.history):
            if entry.get("kind") == "proposal":
                entry["decision"] = decision
                if feedback:
                    entry["feedback"] = feedback
                return

    def stop(self) -> None:
        """Drop a running plan request or HAP loop (the thread ends at its next check)."""
        with self.lock:
            if self.plan_job is None or self.plan_job.state not in ("running", "review"):
                raise ConsoleConflict("no plan request is running")
            self.plan_job.cancelled.set()
            self.plan_job.finish("failed", "stopped by the operator")
            self._hap_review = None
            self._changed()

    def plan_document(self) -> dict[str, Any]:
        """The approved plan (else the proposal on show) as the paper's JSON."""
        with self.lock:
            result = self.approved or self._proposal_result
            if result is None or result.plan is None:
                raise ConsoleConflict("there is no plan yet")
            return result.plan.to_paper_json()

    # -------------------------------------------------------------------------- simulation
    def start_simulation(self, request: SimulateRequest) -> None:
        """Fly the approved plan in a background thread (progress polled)."""
        try:
            faults = api.check_faults(request.faults, self.scenario)
        except api.InputError as err:
            raise ConsoleInputError(f"faults: {err.detail}") from None
        with self.lock:
            if self.approved is None:
                raise ConsoleConflict("approve a valid plan first")
            busy = self._busy()
            if busy:
                raise ConsoleConflict(busy)
            self._runs += 1
            run_dir = self.settings.work_dir / self.id[:12] / f"run-{self._runs:03d}"
            if run_dir.exists():
                shutil.rmtree(run_dir)
            job = _Job("simulate")
            self.sim_job, self.run, self.run_dir = job, None, None
            self._changed()
            args = (job, self.approved, self.scenario, faults, request, run_dir)
        threading.Thread(target=self._sim_thread, args=args, daemon=True,
                         name=f"console-sim-{self.id[:6]}").start()

    def _sim_thread(self, job: _Job, result: PlanResult, world: Scenario, faults: Any,
                    request: SimulateRequest, run_dir: Path) -> None:
        from aquachat.mission.config import MissionConfig
        from aquachat.mission.records import read_run

        def progress(sim_t: float, total: float) -> None:
            with self.lock:
                job.sim_t, job.total = float(sim_t), float(total)
                job.progress = min(1.0, sim_t / total) if total > 0 else 0.0
                self._changed()

        try:
            config = MissionConfig.quick() if request.quick else MissionConfig()
            flown = api.simulate(result, world, faults=faults, seed=request.seed,
                                 config=config, progress=progress)
            with self.lock:
                job.state = "saving"
                self._changed()
            saved = flown.save(run_dir)
            record = read_run(run_dir)
            series = {rov: record.timeseries(rov) for rov in world.rov_ids
                      if record.parts(rov)}
            run_view = _run_view(flown, saved, world, series)
        except Exception as err:  # shown on the page; genuine bugs logged with their trace
            if not isinstance(err, api.AquachatError | LLMError):
                log.exception("simulation failed")
            with self.lock:
                job.finish("failed", _error_text(err))
                self._changed()
            return
        with self.lock:
            job.progress = 1.0
            job.finish("done")
            self.run, self.run_dir = run_view, run_dir
            self.history.append({"n": len(self.history) + 1, "kind": "run",
                                 "text": run_view["headline"]})
            self._changed()

    def run_zip(self) -> tuple[bytes, str]:
        """The run folder as a zip (bytes, file name)."""
        with self.lock:
            run_dir = self.run_dir
        if run_dir is None or not run_dir.is_dir():
            raise ConsoleConflict("there is no finished run yet")
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
            for path in sorted(run_dir.rglob("*")):
                if path.is_file():
                    archive.write(path, Path(run_dir.name) / path.relative_to(run_dir))
        return buffer.getvalue(), f"{run_dir.name}.zip"

    def figure_path(self, name: str) -> Path:
        """A figure file of the finished run, by its name in ``figures/``."""
        with self.lock:
            run_dir, run = self.run_dir, self.run
        if run_dir is None or run is None:
            raise ConsoleConflict("there is no finished run yet")
        if not _FIGURE_NAME.match(name) or name not in run["figure_files"]:
            raise ConsoleInputError(f"figure: {name!r} is not a figure of this run")
        return run_dir / "figures" / name


def _job_view(job: _Job) -> dict[str, Any]:
    return {"kind": job.kind, "state": job.state, "error": job.error,
            "progress": round(job.progress, 4), "sim_t": round(job.sim_t, 1),
            "total": round(job.total, 1),
            "elapsed_s": round((job.ended or time.time()) - job.started, 1)}


def _history_entry(n: int, request: PlanRequest, view: dict[str, Any], decision: str | None,
                   hap_round: int | None = None) -> dict[str, Any]:
    """A light record of one proposal (no traces): verdict, the paper's text, the plan."""
    report = view.get("report")
    return {"n": n, "kind": "proposal", "approach": request.approach,
            "instruction": request.instruction, "hap_round": hap_round,
            "valid": view.get("valid", False), "fallback": view.get("fallback", False),
            "verdict_text": report["text"] if report else "no plan",
            "plan_json": view.get("plan_json"), "notes": view.get("notes", []),
            "decision": decision, "feedback": ""}


def _run_view(flown: api.MissionRun, saved: api.SavedRun, world: Scenario,
              series: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """The finished run for the page: headline, metrics, figures, executed trajectories."""
    summary = flown.summary()
    index_file = saved.folder / "figures" / "index.json"
    index = json.loads(index_file.read_text(encoding="utf-8")) if index_file.exists() else {}
    figures = sorted(index.get("figures", {}))
    rovs = []
    for rov_id, r in summary.get("rovs", {}).items():
        tracking = r.get("tracking", {}).get("rms", {})
        rovs.append({"rov": rov_id, "cages_inspected": r.get("cages_inspected", []),
                     "docked_at": r.get("docked_at"), "distance_m": r.get("distance_m"),
                     "time_s": r.get("time_s"), "energy_wh": r.get("energy_wh"),
                     "final_soc_pct": r.get("final_soc_pct"),
                     "min_clearance_m": r.get("min_clearance_m"),
                     "rms_error": tracking, "collided": r.get("collided")})
    ok = flown.success
    headline = ("mission succeeded" if ok else f"mission FAILED: {flown.failure}") + \
        f" ({summary.get('sim_time_s', 0):.0f} s simulated)"
    return {
        "success": ok, "failure": flown.failure, "headline": headline,
        "metrics": {k: summary.get(k) for k in ("sim_time_s", "total_distance_m",
                                                 "total_energy_wh", "min_clearance_m",
                                                 "n_collisions", "cages_inspected")},
        "rovs": rovs, "events": len(flown.result.events) if hasattr(flown.result, "events")
        else None,
        "figure_files": figures,
        "images": [f for f in figures if f.endswith(".png")],
        "notes": list(saved.notes),
        "traces": views.trajectory_traces(world, series),
        "layout": views.scene_layout(world, f"{world.id}: executed trajectories"),
        "faults": [str(f) for f in flown.faults],
    }


class SessionStore:
    """Sessions by their cookie token, the least recently used dropped beyond the limit."""

    def __init__(self, settings: ConsoleSettings) -> None:
        self.settings = settings
        self._sessions: dict[str, ConsoleSession] = {}
        self._lock = threading.Lock()

    def get(self, token: str | None) -> ConsoleSession | None:
        """The session of a token, None when unknown."""
        with self._lock:
            return self._sessions.get(token) if token else None

    def create(self) -> ConsoleSession:
        """A new session with a fresh random token."""
        session = ConsoleSession(secrets.token_urlsafe(24), self.settings)
        with self._lock:
            self._sessions[session.id] = session
            while len(self._sessions) > self.settings.max_sessions:
                oldest = min(self._sessions.values(), key=lambda s: s.last_used)
                oldest._drop_plan_state()
                del self._sessions[oldest.id]
        return session
