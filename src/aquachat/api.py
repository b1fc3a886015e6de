"""The Python API: scenario, instruction -> verified plan -> simulated mission -> run folder.

A notebook, a script and the ``aquachat`` command line use the same five calls::

    import aquachat

    world = aquachat.load_scenario("paper-w0")
    r = aquachat.plan("Inspect all fish nets", world)          # PlanResult, validated
    report = aquachat.validate(r.plan, world)                  # ValidationReport
    m = aquachat.simulate(r.plan, world, seed=1, config=aquachat.MissionConfig.quick())
    m.save("runs/demo")                                        # the CLI's run folder
    aquachat.rerun("runs/demo", "runs/demo-again")             # the same run, bit for bit

Errors are exceptions derived from :class:`AquachatError`; their messages are the ones the CLI
prints after ``error:``, and ``exit_code`` is the CLI's exit status (2 refused or bad input, 3
internal error). Where a message concerns an argument that the CLI spells as an option (``faults``
is ``--fault``, ``out`` is ``--out``, ``config`` is ``--config``), ``param`` names the argument and
``detail`` is the text after it; the CLI prints its option name in its place.

Heavy modules (the planner, the simulator, numba, pyarrow, the figures) are imported when a call
needs them, so ``import aquachat`` stays fast.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from aquachat.approaches.base import PlanResult
    from aquachat.llm.client import LLMClient
    from aquachat.mission.config import MissionConfig, RunConfig
    from aquachat.mission.executor import MissionResult
    from aquachat.mission.faults import FaultSpec
    from aquachat.planning.intent import MissionIntent
    from aquachat.planning.plan import Plan
    from aquachat.planning.validator import ValidationReport
    from aquachat.world.models import Scenario

__all__ = [
    "EXIT_INTERNAL",
    "EXIT_REFUSED",
    "AquachatError",
    "InputError",
    "InstructionRefused",
    "InternalError",
    "MissionInfeasible",
    "MissionRun",
    "PlanRejected",
    "SavedRun",
    "VOLATILE_SUMMARY_KEYS",
    "check_faults",
    "holding_check",
    "holding_intent",
    "holding_stations",
    "interpret_instruction",
    "load_scenario",
    "plan",
    "read_config",
    "read_plan_file",
    "rerun",
    "simulate",
    "summary_differences",
    "validate",
]

EXIT_REFUSED = 2
"""Exit status of the CLI for refused or bad input."""
EXIT_INTERNAL = 3
"""Exit status of the CLI for an internal error (never expected)."""

PlanLike = Any
"""A plan: :class:`~aquachat.planning.plan.Plan`, a :class:`PlanResult` (its plan), the paper's
JSON document as a mapping or as text (``str``/``bytes``), or a file (``os.PathLike``)."""
ScenarioLike = Any
"""A world: a :class:`~aquachat.world.models.Scenario`, a built-in id (``"paper-w0"``, optionally
``@version``), a YAML/JSON file, or None for ``paper-w0``."""
ProgressCallback = Callable[[float, float], None]


# ------------------------------------------------------------------------------------ errors
class AquachatError(Exception):
    """Base of the API's errors. ``exit_code`` is the CLI's exit status for it."""

    exit_code: int = EXIT_REFUSED

    def __init__(self, message: str, *, param: str | None = None) -> None:
        super().__init__(message)
        self.param = param

    @property
    def detail(self) -> str:
        """The message without its leading ``<param>: ``."""
        text = str(self)
        prefix = f"{self.param}: "
        return text[len(prefix):] if self.param and text.startswith(prefix) else text


class InputError(AquachatError, ValueError):
    """Bad input: an unreadable or invalid scenario, plan or config file, a malformed fault, an
    unknown approach, a run folder that exists (CLI exit 2)."""


class InstructionRefused(InputError):
    """The instruction cannot be turned into an intent; ``reason`` says why (CLI exit 2)."""

    def __init__(self, reason: str) -> None:
        super().__init__(f"instruction refused: {reason}")
        self.reason = reason


class MissionInfeasible(InputError):
    """No plan passes the hard rules for the world and the intent (CLI exit 2)."""

    def __init__(self, reason: str) -> None:
        super().__init__(f"mission infeasible: {reason}")
        self.reason = reason


class PlanRejected(InputError):
    """A plan given to :func:`simulate` does not pass the validator; ``report`` holds the
    findings (CLI exit 2, the findings on stderr)."""

    def __init__(self, report: ValidationReport) -> None:
        super().__init__("plan refused by the validator")
        self.report = report


class InternalError(AquachatError, RuntimeError):
    """A planner that must only emit valid plans produced one the validator rejects (CLI exit 3);
    ``report`` holds the findings."""

    exit_code = EXIT_INTERNAL

    def __init__(self, message: str, report: ValidationReport | None = None) -> None:
        super().__init__(message)
        self.report = report


# ------------------------------------------------------------------------------------ inputs
def load_scenario(ref: ScenarioLike = None) -> Scenario:
    """A world from a built-in id, a YAML/JSON file, or a :class:`Scenario` (returned as is).

    Parameters
    ----------
    ref : str, os.PathLike, Scenario or None
        None gives ``paper-w0``.

    Raises
    ------
    InputError
        Unknown id, missing or invalid file (the message names field, value and rule).
    """
    from aquachat.world import Scenario, ScenarioError, resolve_scenario

    if isinstance(ref, Scenario):
        return ref
    try:
        return resolve_scenario(None if ref is None else os.fspath(ref))
    except ScenarioError as err:
        raise InputError(str(err)) from err


def read_plan_file(path: str | os.PathLike[str]) -> str:
    """The UTF-8 text of a plan file, checked to be exactly one JSON object.

    The file is read boundedly (a regular file within the input size limit, default 4 MiB,
    :mod:`aquachat._input`) and strictly: one JSON document, an object, without duplicate keys,
    ``NaN`` or text after it (:func:`aquachat.planning.grammar.load_plan_document`; nothing is
    extracted from prose, as it is from a model's reply). Its content is the validator's.

    Raises
    ------
    InputError
        ``cannot read plan file <path>: <reason>`` (missing, not a regular file, too large, not
        UTF-8) or ``plan file <path> is not valid JSON: <problem>`` (CLI exit 2).
    """
    from aquachat._input import InputRejected, read_text_bounded
    from aquachat.planning.grammar import load_plan_document

    p = os.fspath(path)
    try:
        text = read_text_bounded(p, what="plan file")
        load_plan_document(text, source=p, what="plan file")
    except InputRejected as err:
        raise InputError(str(err)) from err
    return text


def _load_plan_text(text: str | bytes) -> dict[str, Any]:
    """A plan document given as text: exactly one JSON object (as a plan file is read)."""
    from aquachat._input import InputRejected
    from aquachat.planning.grammar import load_plan_document

    try:
        return load_plan_document(text, source="(text)", what="plan")
    except InputRejected as err:
        raise InputError(str(err)) from err


def interpret_instruction(instruction: str, scenario: ScenarioLike = None) -> MissionIntent:
    """The intent the rule-based interpreter reads from an instruction.

    Raises
    ------
    InstructionRefused
        ``instruction refused: <reason>`` (the reason names the words and what the world lacks).
    """
    from aquachat.planning.intent import IntentError
    from aquachat.planning.interpret import interpret

    world = load_scenario(scenario)
    try:
        return interpret(instruction, world)
    except IntentError as err:
        raise InstructionRefused(err.reason) from err


def check_faults(faults: Sequence[FaultSpec | str], scenario: ScenarioLike = None
                 ) -> tuple[FaultSpec, ...]:
    """Faults (:class:`~aquachat.mission.faults.FaultSpec` or ``ROV2:T2@120s`` strings) checked
    against the world, sorted by onset.

    Raises
    ------
    InputError
        ``faults: <problem>`` (``param="faults"``; the CLI says ``--fault``).
    """
    from aquachat.mission.faults import FaultSpecError, parse_fault
    from aquachat.mission.faults import check_faults as _check

    world = load_scenario(scenario)
    try:
        specs = [parse_fault(f) if isinstance(f, str) else f for f in faults]
        return _check(specs, world)
    except FaultSpecError as err:
        raise InputError(f"faults: {err}", param="faults") from err


def _plan_document(plan: PlanLike) -> tuple[Any, MissionIntent | None]:
    """What :func:`validate_plan` reads, and the intent a :class:`PlanResult` carries."""
    from aquachat.approaches.base import PlanResult

    if isinstance(plan, PlanResult):
        if plan.plan is None:
            raise InputError(f"plan: the {plan.approach} approach produced no plan")
        if not plan.accepted:
            raise InputError(f"plan: the {plan.approach} approach did not accept its plan "
                             "(no operator approval or no agent agreement)")
        return plan.plan, plan.intent
    if isinstance(plan, os.PathLike):
        return _load_plan_text(read_plan_file(plan)), None
    if isinstance(plan, str | bytes | bytearray):
        return _load_plan_text(plan), None
    return plan, None


def _intent_for(world: Scenario, intent: MissionIntent | None, instruction: str | None,
                carried: MissionIntent | None) -> MissionIntent | None:
    if intent is not None:
        return intent
    if instruction is not None:
        return interpret_instruction(instruction, world)
    return carried


# ------------------------------------------------------------------------------------ planning
def plan(
    instruction: str,
    scenario: ScenarioLike = None,
    *,
    approach: str = "exact",
    llm: str | None = None,
    time_limit_s: float = 10.0,
    memory_limit_mb: float | None = None,
    objective: str | None = None,
    makespan_tolerance_s: float | None = None,
    **options: Any,
) -> PlanResult:
    """Turn an instruction into a validated plan.

    Parameters
    ----------
    instruction : str
        The operator's instruction, e.g. ``"Inspect all fish nets"``.
    scenario : Scenario, id, file or None
        The world (None: ``paper-w0``).
    approach : str
        A key of :data:`aquachat.approaches.APPROACHES` (``"exact"``: rule-based interpreter
        and exact planner, offline).
    llm : str, optional
        Model client spec for the language-model approaches (``"openai:gpt-4o"``,
        ``"local:PATH"``, ``"replay:FILE"``); made with :func:`aquachat.llm.make_client`
        (``transcript=`` in ``options`` goes to it).
    time_limit_s : float
        Exact planner time limit, s: at any size it returns the best valid plan found by then
        (``result.exact.stopped_by``).
    memory_limit_mb : float, optional
        Exact planner memory budget, MiB (``approach="exact"`` only; None: 2048). A world even
        the planner's scale mode cannot plan within it is refused (:class:`InputError`,
        ``param="memory_limit_mb"``).
    objective : {"makespan", "distance", "energy"}, optional
        What the exact planner minimises after the fewest dockings: mission completion time in
        the executor's timing model (None: the default,
        :data:`~aquachat.planning.exact.objective.DEFAULT_OBJECTIVE` = ``"makespan"``), total
        travel (``"distance"``, the paper's measure) or fleet energy. Makespan and energy are
        for ``approach="exact"`` only (:class:`InputError`, ``param="objective"``, for them
        with another approach or for an unknown objective). ``result.exact.optimal`` means
        optimal at the nominal standoff (``result.exact.optimal_at``).
    makespan_tolerance_s : float, optional
        Makespan objective, exact approach: among the plans whose makespan is within this many
        seconds (>= 0) of the least, the one of least total travel (None: the planner's
        default, :data:`~aquachat.planning.exact.objective.DEFAULT_MAKESPAN_TOLERANCE_S` =
        5 s; 0: the least makespan alone). :class:`InputError`, ``param=
        "makespan_tolerance_s"``, for a negative or non-finite value, or a value > 0 with
        another objective or approach.
    **options
        Passed to the approach (e.g. ``intent=`` to plan a given intent).

    Returns
    -------
    PlanResult
        ``result.plan``, ``result.report`` (the validator's), ``result.intent``,
        ``result.exact`` (bound and gap of the exact planner).

    Raises
    ------
    InstructionRefused, MissionInfeasible, InputError, InternalError
    """
    from aquachat.approaches import ApproachError, PlannerInternalError, plan_instruction
    from aquachat.planning.exact import InfeasibleMission, PlanningBudgetExceeded
    from aquachat.planning.intent import IntentError

    world = load_scenario(scenario)
    if memory_limit_mb is not None:
        if approach != "exact":
            raise InputError(f"memory_limit_mb: applies to the exact approach only, not "
                             f"{approach!r}", param="memory_limit_mb")
        if not (isinstance(memory_limit_mb, int | float) and 0 < memory_limit_mb < float("inf")):
            raise InputError(f"memory_limit_mb: value {memory_limit_mb!r}: must be a finite "
                             "number > 0 MiB", param="memory_limit_mb")
        options["memory_limit_mb"] = memory_limit_mb
    if objective is not None:
        from aquachat.planning.exact.objective import OBJECTIVES

        if objective not in OBJECTIVES:
            raise InputError(f"objective: value {objective!r}: must be one of "
                             f"{', '.join(OBJECTIVES)}", param="objective")
        if approach == "exact":
            options["objective"] = objective
        elif objective != "distance":
            raise InputError(f"objective: applies to the exact approach only, not "
                             f"{approach!r}", param="objective")
    if makespan_tolerance_s is not None:
        _check_makespan_tolerance(makespan_tolerance_s, objective, approach)
        if approach == "exact":
            options["makespan_tolerance_s"] = makespan_tolerance_s
    if llm is not None:
        from aquachat.llm import make_client

        try:
            options["client"] = make_client(llm, transcript=options.pop("transcript", None))
        except ValueError as err:
            raise InputError(f"llm: {err}", param="llm") from err
    try:
        return plan_instruction(instruction, world, approach, time_limit_s=time_limit_s,
                                **options)
    except IntentError as err:
        raise InstructionRefused(err.reason) from err
    except InfeasibleMission as err:
        raise MissionInfeasible(str(err)) from err
    except PlanningBudgetExceeded as err:
        raise InputError(f"memory_limit_mb: {err.reason}", param="memory_limit_mb") from err
    except PlannerInternalError as err:
        raise InternalError(str(err), err.report) from err
    except ApproachError as err:
        raise InputError(str(err), param="approach") from err


def _check_makespan_tolerance(value: object, objective: str | None, approach: str) -> None:
    """:class:`InputError` (``param="makespan_tolerance_s"``) unless ``value`` is a finite
    number >= 0 s that applies: 0, or > 0 with the makespan objective of the exact approach."""
    from aquachat.planning.exact.objective import DEFAULT_OBJECTIVE, makespan_tolerance

    try:
        makespan_tolerance(value, objective if objective is not None  # type: ignore[arg-type]
                           else DEFAULT_OBJECTIVE)
    except ValueError as err:
        text = str(err).replace("makespan_tolerance_s = ", "value ", 1)
        raise InputError(f"makespan_tolerance_s: {text}", param="makespan_tolerance_s") from err
    if approach != "exact" and value != 0:
        raise InputError(f"makespan_tolerance_s: value {value!r}: applies to the exact "
                         f"approach only, not {approach!r}", param="makespan_tolerance_s")


def validate(
    plan: PlanLike,
    scenario: ScenarioLike = None,
    *,
    instruction: str | None = None,
    intent: MissionIntent | None = None,
) -> ValidationReport:
    """Check a plan against the rules (RULES.md sections 3-4); never raises for a bad plan.

    Parameters
    ----------
    plan : Plan, PlanResult, mapping, str, bytes or os.PathLike
        A ``str`` is the document's text; a file is given as a :class:`pathlib.Path`. Text and
        files must hold exactly one JSON object (:func:`read_plan_file`); what the object
        holds is judged here.
    scenario : Scenario, id, file or None
    instruction : str, optional
        Check the task rule against this instruction (read by the rule-based interpreter).
    intent : MissionIntent, optional
        Or against this intent. Default: a :class:`PlanResult`'s intent, else inspect all.

    Raises
    ------
    InputError
        Unreadable scenario or plan file, plan text that is not exactly one JSON object.
    InstructionRefused
        The instruction cannot be read.
    """
    from aquachat.planning.validator import validate_plan

    world = load_scenario(scenario)
    doc, carried = _plan_document(plan)
    return validate_plan(doc, world, _intent_for(world, intent, instruction, carried))


# ------------------------------------------------------------------------------------ missions
class _Tape:
    """A recorder that keeps every ``event`` and ``append`` call of a run, in order (for
    :meth:`MissionRun.save`), and forwards them to a live recorder when there is one."""

    def __init__(self, live: Any = None) -> None:
        self.live = live
        self.calls: list[tuple[str, tuple[Any, ...], dict[str, Any]]] = []

    def event(self, t: float, rov: str | None, kind: str, **data: Any) -> None:
        from aquachat.mission.records import to_json_value

        self.calls.append(("event", (t, rov, kind), to_json_value(data)))
        if self.live is not None:
            self.live.event(t, rov, kind, **data)

    def append(self, rov: str, **columns: Any) -> None:
        import numpy as np

        self.calls.append(("append", (rov,), {c: np.array(v, copy=True)
                                              for c, v in columns.items()}))
        if self.live is not None:
            self.live.append(rov, **columns)

    def replay(self, recorder: Any) -> None:
        for method, args, kwargs in self.calls:
            getattr(recorder, method)(*args, **kwargs)


@dataclass(frozen=True)
class SavedRun:
    """Where :meth:`MissionRun.save` wrote a run, and what it could not write (a figure that
    failed does not hide the mission's result)."""

    folder: Path
    notes: tuple[str, ...] = ()


@dataclass(frozen=True, eq=False)
class MissionRun:
    """A simulated mission and everything needed to write (and rerun) its run folder.

    Why not ``MissionResult.save``: the run folder holds figures and a report, drawn by
    :mod:`aquachat.viz`, which reads run records from :mod:`aquachat.mission.records`; a
    ``save`` on the mission's own result would make ``mission`` import ``viz`` and the two
    packages depend on each other. This API-level object holds the mission's
    :class:`~aquachat.mission.executor.MissionResult` with the inputs of the run and writes the
    folder through both layers.

    Attributes
    ----------
    result : MissionResult
        What the executor returned (per-ROV outcomes, events, replans, metrics).
    scenario : Scenario
    plan : Plan
        The plan as flown at the start.
    run_config : RunConfig
        Seed, faults, instruction, approach, intent and :class:`MissionConfig` of the run (what
        ``config.yaml`` holds).
    recorded_to : Path or None
        The folder the run was recorded into as it ran (``simulate(..., out=...)``).
    replan_results : tuple of PlanResult
        One per call of the language-model replanner (``replanner="mas"``), in order, valid or
        not (calls, tokens, notes, ``exchanges``); empty for the exact replanner.
    startup_s : float
        Wall seconds of the kernel warm-up before the timed loop
        (:func:`aquachat.mission.warmup.warm_up_kernels`: numba compilation on a first run, cache
        loading after; 0 when the process had warmed up already). Not in ``real_time_factor``.
    """

    result: MissionResult
    scenario: Scenario
    plan: Plan
    run_config: RunConfig
    recorded_to: Path | None = None
    _tape: _Tape = field(default_factory=_Tape, repr=False)
    replan_results: tuple[PlanResult, ...] = ()
    startup_s: float = 0.0

    @property
    def replan_transcript(self) -> tuple[dict[str, Any], ...]:
        """Every model call of the language-model replanner: one transcript row per call
        (:mod:`aquachat.llm.transcript`), over all replannings in order."""
        return tuple(row for r in self.replan_results for row in r.exchanges)

    @property
    def success(self) -> bool:
        """Every cage of the intent inspected, every ROV docked, no net touched."""
        return self.result.success

    @property
    def failure(self) -> str | None:
        """Why the mission failed, None when it succeeded."""
        return self.result.failure

    @property
    def warnings(self) -> tuple[str, ...]:
        """What the operator should know that did not stop the run (a fault scheduled outside
        the mission's span: it is recorded as ``not reached`` in ``faults.json``)."""
        return self.result.warnings

    @property
    def config(self) -> MissionConfig:
        """The executor settings of the run."""
        return self.run_config.mission

    @property
    def seed(self) -> int:
        """Seed of the run's random generator."""
        return self.run_config.seed

    @property
    def faults(self) -> tuple[FaultSpec, ...]:
        """Faults injected during the run."""
        return self.run_config.faults

    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` content of the run (without the recorder's bookkeeping)."""
        from aquachat.mission import mission_summary

        return {**mission_summary(self.result), "startup_s": self.startup_s,
                **_holding_summary(self.scenario, self.config)}

    def save(self, folder: str | os.PathLike[str], *, figures: bool = True) -> SavedRun:
        """Write the run folder: scenario.yaml, plan.json, config.yaml, events.jsonl, Parquet
        time series, summary.json and (``figures``) figures/, report.html, report.md.

        The folder is the one the CLI writes for the same run. A run recorded as it ran
        (``recorded_to``) gets only its figures and report when saved to that folder.

        Raises
        ------
        InputError
            ``out: <reason>`` when the folder exists and is not empty, or cannot be written.
        """
        target = Path(folder)
        if self.recorded_to is None or target.resolve() != self.recorded_to.resolve():
            self._write_record(target)
        notes = _write_figures(target) if figures else []
        return SavedRun(target, tuple(notes))

    def _write_record(self, target: Path) -> None:
        from aquachat.mission.records import RunRecorder

        rec = _open_recorder(target, self.scenario, self.plan, self.run_config)
        assert isinstance(rec, RunRecorder)
        with rec:
            self._tape.replay(rec)
            summary = self.summary()
            summary.setdefault("wall_time_s", self.result.wall_time_s)
            rec.close(summary)


def _open_recorder(target: Path, world: Scenario, plan: Plan, run_config: RunConfig) -> Any:
    from aquachat.mission.records import RunRecorder

    try:
        return RunRecorder(target, world, plan, run_config=run_config.to_dict())
    except (FileExistsError, OSError) as err:
        raise InputError(f"out: {err}", param="out") from err


def _write_figures(run_dir: Path) -> list[str]:
    """Figures and reports into a run folder; returns notes on what failed."""
    from aquachat.viz.mission import write_mission_figures
    from aquachat.viz.report import write_report, write_report_markdown

    notes: list[str] = []
    for what, write in (("figures", write_mission_figures), ("report", write_report),
                        ("markdown report", write_report_markdown)):
        try:
            write(run_dir)
        except Exception as err:  # a figure must not hide the mission's result
            notes.append(f"{what} failed: {type(err).__name__}: {err}")
    return notes


def simulate(
    plan: PlanLike,
    scenario: ScenarioLike = None,
    *,
    faults: Sequence[FaultSpec | str] = (),
    config: MissionConfig | None = None,
    seed: int = 0,
    intent: MissionIntent | None = None,
    instruction: str | None = None,
    approach: str | None = None,
    replanner: str = "exact",
    llm: str | None = None,
    client: LLMClient | None = None,
    transcript: str | os.PathLike[str] | None = None,
    progress: ProgressCallback | None = None,
    out: str | os.PathLike[str] | None = None,
    conditions: str | None = None,
) -> MissionRun:
    """Fly a validated plan with every ROV at once in the simulator.

    Parameters
    ----------
    plan : Plan, PlanResult, mapping, str, bytes or os.PathLike
        The plan (a :class:`PlanResult` also gives its intent, instruction and approach).
    scenario : Scenario, id, file or None
    faults : sequence of FaultSpec or str
        Thruster faults injected during the run (``"ROV2:T2@120s"``; onset in simulated s).
    config : MissionConfig, optional
        Executor settings (default :class:`MissionConfig`; ``MissionConfig.quick()`` for demos;
        by default ``replan_objective`` is the objective of a :class:`PlanResult` planned by
        the exact approach, so a replan keeps it).
    seed : int
        Seed of ``numpy.random.default_rng``, the run's only source of randomness.
    intent, instruction : optional
        What the mission must do (default: the :class:`PlanResult`'s intent, else inspect all).
    approach : str, optional
        Recorded in ``config.yaml`` (default: the :class:`PlanResult`'s approach).
    replanner : {"exact", "mas"}
        Who replans at a trigger (a fault, a battery below plan, a blocked path): the exact
        planner, or the MAS language-model replanner
        (:class:`~aquachat.approaches.mas.LLMReplanner`: the ROV agents get the executor's
        feedback). Either way the executor validates every replanned plan; one the model
        cannot make valid ends the mission as a failed replan (``replan_failed`` event).
        Recorded in ``config.yaml``.
    llm : str, optional
        Model spec of the ``"mas"`` replanner (``"openai:MODEL"``, ``"local:PATH"``,
        ``"replay:FILE"``), made with :func:`aquachat.llm.make_client`.
    client : LLMClient, optional
        Or the client itself (then ``llm`` only names it in ``config.yaml``; default its
        ``spec``).
    transcript : path, optional
        Append every model call of the replanner to this JSON Lines file (with ``llm``).
    progress : callable(sim_t, total_estimate), optional
        Called about once per simulated second.
    out : path, optional
        Record the run into this folder *as it runs* (crash-safe, as the CLI does); without
        it the run is kept in memory until :meth:`MissionRun.save`.
    conditions : {"ideal", "realistic"}, optional
        Overrides ``config.conditions`` (default: the config's, ``"ideal"``): ``"realistic"``
        flies every ROV on its navigation estimate in moving water with a plant off by up to
        ±30 % (:class:`~aquachat.vehicle.conditions.RealisticConditions`, ``config.realistic``).
        Recorded in ``config.yaml`` and ``summary.json``.

    Returns
    -------
    MissionRun
        ``.result`` (the executor's :class:`MissionResult`), ``.success``, ``.save(folder)``.
        A mission that ran but failed is a result, not an exception.

    Raises
    ------
    PlanRejected
        The validator rejects the plan.
    InputError
        Bad scenario, plan file, fault, seed, or ``out`` folder; a ``move_to`` point outside the
        workspace or inside a cage; an unknown ``replanner``, ``"mas"`` without a model.
    """
    from aquachat.approaches.base import PlanResult
    from aquachat.mission.config import MissionConfig, RunConfig
    from aquachat.planning.grammar import read_plan
    from aquachat.planning.plan import Plan
    from aquachat.planning.validator import validate_plan

    world = load_scenario(scenario)
    specs = check_faults(faults, world)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"seed: value {seed!r} must be an integer >= 0", param="seed")
    doc, carried = _plan_document(plan)
    mission_intent = _intent_for(world, intent, instruction, carried)
    mission_config = config if config is not None else MissionConfig()
    if config is None and isinstance(plan, PlanResult) and plan.exact is not None:
        from dataclasses import replace as _replace  # a replan keeps the plan's objective

        mission_config = _replace(mission_config, replan_objective=plan.exact.objective)
    if conditions is not None:
        from dataclasses import replace as _replace

        from aquachat.vehicle.conditions import CONDITIONS

        if conditions not in CONDITIONS:
            raise InputError(f"conditions: value {conditions!r} is not one of: "
                             + ", ".join(CONDITIONS), param="conditions")
        mission_config = _replace(mission_config, conditions=conditions)
    mission_intent, _ = holding_intent(world, mission_config, mission_intent)
    report = validate_plan(doc, world, mission_intent)
    if not report.valid:
        raise PlanRejected(report)
    flown = doc if isinstance(doc, Plan) else read_plan(doc).plan
    if isinstance(plan, PlanResult):
        approach = approach if approach is not None else plan.approach
    if instruction is None and mission_intent is not None and mission_intent.text:
        instruction = mission_intent.text
    model = _replanner_client(replanner, llm, client, transcript)
    run_config = RunConfig(mission=mission_config, seed=seed,
                           faults=specs, instruction=instruction, approach=approach,
                           intent=mission_intent, replanner=replanner,
                           replanner_llm=None if model is None else (llm or model.spec))
    return _fly(world, flown, run_config, progress, None if out is None else Path(out), model)


def holding_check(world: Scenario, config: MissionConfig) -> dict[str, dict[str, Any]]:
    """Pre-flight holding authority of every ROV of ``world`` in ``config``'s realistic
    conditions (:func:`aquachat.vehicle.authority.preflight_holding`; empty when ideal): can it
    hold station in the current within the tilt limit, and the inspection helix
    (``config.helix_speed``, heading within the image metric's axis-incidence limit of the net
    normal, :data:`~aquachat.mission.coverage.IMAGING_CAMERA`)? An ROV that cannot hold the
    helix gets no inspections (:func:`holding_intent`); one that cannot hold station from
    every direction flies its transits nose into the water (the executor)."""
    if config.conditions != "realistic":
        return {}
    import math

    from aquachat.mission.coverage import IMAGING_CAMERA
    from aquachat.vehicle.authority import preflight_holding

    return preflight_holding({r.id: (r.K, r.health_factors) for r in world.rovs},
                             config.realistic, helix_speed_mps=config.helix_speed,
                             heading_tolerance_rad=math.radians(
                                 IMAGING_CAMERA.max_axis_incidence_deg),
                             ccw=config.helix_ccw)


def holding_intent(world: Scenario, config: MissionConfig,
                   intent: MissionIntent | None) -> tuple[MissionIntent | None, tuple[str, ...]]:
    """The intent planned and flown in ``config``'s conditions, and why it differs.

    In realistic conditions every ROV that cannot hold the inspection helix in the declared
    current (:func:`holding_check`'s ``helix_holds`` False) is forbidden every cage of the
    intent, so the planner gives its cages to the others and the validator refuses a plan
    that gives it one (the same intent goes to the executor's replanner); the reasons name
    the ROV, the force available vs needed and the current. Ideal conditions, or every ROV
    holding: ``intent`` unchanged and no reasons.

    Parameters
    ----------
    world : Scenario
    config : MissionConfig
    intent : MissionIntent or None
        None: inspect every cage.

    Raises
    ------
    MissionInfeasible
        The intent assigns cages to an ROV that cannot hold the helix (the reason says which,
        and why).
    """
    from aquachat.planning.intent import MissionIntent
    from aquachat.vehicle.authority import holding_reason

    reasons: dict[str, str] = {}
    for rov, entry in holding_check(world, config).items():
        why = holding_reason(rov, entry)
        if why is not None:
            reasons[rov] = why
    if not reasons:
        return intent, ()
    base = intent if intent is not None else MissionIntent.inspect_all(world)
    forbidden = {r: tuple(cs) for r, cs in base.forbidden.items()}
    for rov, why in reasons.items():
        mine = base.assignment_for(rov)
        if mine is not None and mine.cages:
            raise MissionInfeasible(f"{why}, but the instruction assigns it "
                                    f"{', '.join(mine.cages)}")
        extra = tuple(c for c in base.cages if c not in forbidden.get(rov, ()))
        if extra:
            forbidden[rov] = forbidden.get(rov, ()) + extra
    return base.model_copy(update={"forbidden": forbidden}), tuple(reasons.values())


def holding_stations(world: Scenario, config: MissionConfig, plan: Plan,
                     intent: MissionIntent | None) -> tuple[Plan, tuple[str, ...]]:
    """The plan with the final stations of the ROVs that cannot hold the water on their side
    chosen for the current, and why (realistic conditions; else ``plan`` unchanged).

    Such an ROV (:func:`~aquachat.vehicle.authority.transit_holding` not None) flies its
    transits nose into the water at the ground speed that keeps its speed through the water
    within what it holds (:func:`~aquachat.vehicle.authority.transit_speed_limit`): upstream
    that is a crawl, long exposed to the water. Each such ROV's final station may be swapped
    with another ROV's final station or replaced by an unused one; the choice minimising those
    ROVs' final legs in time (straight line from the leg's start at the held ground speed)
    is kept when it is shorter by more than 1 s and the validator accepts the plan against
    ``intent``. The planner's objective does not see this (it times every ROV at the cruise
    speed).
    """
    import math
    from dataclasses import replace as _replace

    import numpy as np

    from aquachat.planning.plan import MoveTo
    from aquachat.planning.validator import validate_plan
    from aquachat.vehicle.authority import transit_holding, transit_speed_limit

    if config.conditions != "realistic":
        return plan, ()
    cruise = min(config.cruise_speed, config.realistic.transit_speed or config.cruise_speed)
    water = np.asarray(config.realistic.water.velocity, dtype=float)[:2]
    weak = {r.id: lim for r in world.rovs
            if (lim := transit_holding(r.K, r.health_factors, config.realistic)) is not None}
    finals = {rid: rp.actions[-1] for rid, rp in plan.rovs.items()
              if rp.actions and isinstance(rp.actions[-1], MoveTo) and rp.actions[-1].is_docking}
    stations = {st.id: st for st in world.docking_stations}

    def leg_start(rid: str) -> tuple[float, float]:
        moves = [a for a in plan.rovs[rid].actions[:-1] if isinstance(a, MoveTo)]
        if moves:
            return moves[-1].x, moves[-1].y
        pos = world.rov_by_id[rid].position
        return float(pos[0]), float(pos[1])

    def leg(rid: str, station: str) -> tuple[float, float | None]:
        x0, y0 = leg_start(rid)
        st = stations[station]
        d = (st.x - x0, st.y - y0)
        return math.hypot(*d), transit_speed_limit(d, water, weak[rid], cruise)

    def cost(choice: dict[str, str]) -> float:
        total = 0.0
        for rid in weak:
            if rid in choice:
                dist, speed = leg(rid, choice[rid])
                total += math.inf if speed is None else dist / speed
        return total

    base = {rid: a.target for rid, a in finals.items()}
    candidates = []
    for rid in (r for r in weak if r in base):
        for other in stations:
            if other == base[rid]:
                continue
            choice = dict(base)
            holder = next((o for o, s in base.items() if s == other and o != rid), None)
            choice[rid] = other
            if holder is not None:
                choice[holder] = base[rid]
            candidates.append(choice)
    best, best_cost, plan_out = base, cost(base), plan
    for choice in sorted(candidates, key=cost):
        if not cost(choice) < best_cost - 1.0:
            break
        rovs = {}
        for rid, rp in plan.rovs.items():
            if rid in choice and choice[rid] != base[rid]:
                st = stations[choice[rid]]
                rovs[rid] = _replace(rp, actions=rp.actions[:-1] + (
                    MoveTo(st.id, float(st.x), float(st.y), 0.0),))
            else:
                rovs[rid] = rp
        trial = _replace(plan, rovs=rovs)
        if validate_plan(trial, world, intent).valid:
            best, best_cost = choice, cost(choice)
            plan_out = trial
            break
    if best is base:
        return plan, ()
    reasons = []
    for rid in weak:
        if rid in best and best[rid] != base[rid]:
            (d0, s0), (d1, s1) = leg(rid, base[rid]), leg(rid, best[rid])
            t0 = "no holdable speed" if s0 is None else f"{d0:.1f} m at {s0:.2f} m/s"
            reasons.append(
                f"{rid} cannot hold the {float(np.linalg.norm(water)):.2f} m/s current on its "
                f"side and flies nose into it at most {weak[rid]:.2f} m/s through the water: "
                f"it docks at {best[rid]} ({d1:.1f} m at {s1:.2f} m/s over the ground) "
                f"instead of {base[rid]} ({t0})")
    return plan_out, tuple(reasons)


def _holding_summary(world: Scenario, config: MissionConfig) -> dict[str, Any]:
    """``summary.json``'s ``holding_authority`` (realistic runs only) and, when an ROV was
    given no inspections for it, ``holding_reasons`` (ROV id -> why)."""
    from aquachat.vehicle.authority import holding_reason

    found = holding_check(world, config)
    if not found:
        return {}
    reasons = {rov: why for rov, entry in found.items()
               if (why := holding_reason(rov, entry)) is not None}
    return {"holding_authority": found, **({"holding_reasons": reasons} if reasons else {})}


def _replanner_client(replanner: str, llm: str | None, client: LLMClient | None,
                      transcript: str | os.PathLike[str] | None) -> LLMClient | None:
    """The model client of the ``"mas"`` replanner (None for ``"exact"``).

    Raises
    ------
    InputError
        ``replanner: ...`` for an unknown replanner or ``"mas"`` without a model, a model for
        ``"exact"``; ``llm: ...`` for a spec :func:`aquachat.llm.make_client` refuses.
    """
    from aquachat.mission.config import REPLANNERS

    if replanner not in REPLANNERS:
        raise InputError(f"replanner: value {replanner!r} is not one of: "
                         + ", ".join(REPLANNERS), param="replanner")
    if replanner == "exact":
        if llm is not None or client is not None or transcript is not None:
            raise InputError("replanner: 'exact' uses no model; a model (llm, client, "
                             "transcript) is for replanner 'mas'", param="replanner")
        return None
    if client is not None:
        return client
    if llm is None:
        raise InputError("replanner: 'mas' needs a model: give llm (e.g. 'openai:MODEL' or "
                         "'replay:TRANSCRIPT.jsonl')", param="replanner")
    from aquachat.llm import make_client

    try:
        return make_client(llm, transcript=None if transcript is None else Path(transcript))
    except ValueError as err:
        raise InputError(f"llm: {err}", param="llm") from err


def _fly(world: Scenario, flown: Plan, run_config: RunConfig,
         progress: ProgressCallback | None, out: Path | None,
         model: LLMClient | None = None) -> MissionRun:
    """Run the executor under a tape (and a live recorder into ``out``), replanning with the
    MAS language-model replanner on ``model`` when the run config says ``"mas"``."""
    import numpy as np

    from aquachat.mission import MissionError, PlanRefused, mission_summary, run_mission
    from aquachat.mission.warmup import warm_up_kernels

    startup_s = warm_up_kernels(run_config.mission)
    llm_replanner = None
    if run_config.replanner == "mas":
        from aquachat.approaches.mas import LLMReplanner

        assert model is not None, "the 'mas' replanner needs a model client"
        llm_replanner = LLMReplanner(model)
    live = None if out is None else _open_recorder(out, world, flown, run_config)
    tape = _Tape(live)
    try:
        result = run_mission(world, flown, intent=run_config.intent, faults=run_config.faults,
                             rng=np.random.default_rng(run_config.seed),
                             config=run_config.mission, replanner=llm_replanner,
                             recorder=tape, progress=progress)
    except PlanRefused as err:
        if live is not None:
            live.abort(err)
        raise PlanRejected(err.report) from err  # type: ignore[arg-type]
    except MissionError as err:
        if live is not None:
            live.abort(err)
        raise InputError(str(err)) from err
    except BaseException as err:
        if live is not None:
            live.abort(err)
        raise
    if live is not None:
        live.close({**mission_summary(result), "startup_s": startup_s,
                    **_holding_summary(world, run_config.mission)})
    return MissionRun(result, world, flown, run_config, out, tape,
                      replan_results=() if llm_replanner is None
                      else tuple(llm_replanner.results), startup_s=startup_s)


def rerun(
    run_dir: str | os.PathLike[str],
    out: str | os.PathLike[str] | None = None,
    *,
    progress: ProgressCallback | None = None,
    llm: str | None = None,
    client: LLMClient | None = None,
) -> MissionRun:
    """Run a recorded mission again from its folder's scenario.yaml, plan.json and config.yaml
    (same seed, faults, intent and settings: the same time series and summary).

    A run whose ``config.yaml`` says ``replanner: mas`` replanned with a language model; the
    same run needs the same replies, so it is rerun only with a model given here, normally the
    run's transcript as ``llm="replay:TRANSCRIPT.jsonl"`` (``aquachat mission --transcript``);
    a live model may answer differently.

    Parameters
    ----------
    run_dir : path
        A run folder written by this version (with ``config.yaml``).
    out : path, optional
        Record the new run into this folder as it runs (then :meth:`MissionRun.save` it there
        for the figures).
    llm : str, optional
        Model spec of the ``"mas"`` replanner (required for such a run; refused otherwise).
    client : LLMClient, optional
        Or the client itself.

    Raises
    ------
    InputError
        Not a run folder, no ``config.yaml`` (written before runs recorded one), a bad config;
        a ``mas`` run without a model, a model for an ``exact`` run.
    """
    from aquachat.mission.config import ConfigError, RunConfig
    from aquachat.mission.records import read_run

    try:
        record = read_run(run_dir)
        plan_obj = record.plan_object()
    except (FileNotFoundError, ValueError) as err:
        raise InputError(f"run_dir: {err}", param="run_dir") from err
    if record.config is None:
        raise InputError(f"run_dir: {str(Path(run_dir) / 'config.yaml')!r} is missing: the run "
                         "cannot be rerun (it was recorded without its configuration)",
                         param="run_dir")
    try:
        run_config = RunConfig.from_dict(record.config)
    except ConfigError as err:
        raise InputError(f"config: {err}", param="config") from err
    check_faults(run_config.faults, record.scenario)
    if run_config.replanner == "mas" and llm is None and client is None:
        raise InputError(f"replanner: the run replanned with the 'mas' language-model replanner "
                         f"(model {run_config.replanner_llm!r}); rerunning it needs its replies "
                         "again: give llm='replay:TRANSCRIPT.jsonl'", param="replanner")
    model = _replanner_client(run_config.replanner, llm, client, None)
    if model is not None:
        from dataclasses import replace

        run_config = replace(run_config, replanner_llm=llm or model.spec)
    return _fly(record.scenario, plan_obj, run_config, progress,
                None if out is None else Path(out), model)



# ------------------------------------------------------------------------------------ configs
VOLATILE_SUMMARY_KEYS: frozenset[str] = frozenset(
    {"started_utc", "updated_utc", "finished_utc", "wall_time_s", "real_time_factor",
     "startup_s"}
)
"""``summary.json`` keys that hold wall-clock times: the only ones a rerun may change."""


def read_config(path: str | os.PathLike[str], *, base: MissionConfig | None = None
                ) -> RunConfig:
    """Read a ``config.yaml`` (a run folder's, or a partial one: unspecified keys default,
    :class:`MissionConfig` fields under ``mission:`` onto ``base``).

    Raises
    ------
    InputError
        ``config: <problem>`` naming the key, the value and the limit (CLI: ``--config``).
    """
    from aquachat.mission.config import ConfigError, load_run_config

    try:
        return load_run_config(path, base_mission=base)
    except ConfigError as err:
        raise InputError(f"config: {err}", param="config") from err


def summary_differences(a: Mapping[str, Any], b: Mapping[str, Any],
                        ignore: frozenset[str] = VOLATILE_SUMMARY_KEYS) -> list[str]:
    """Keys (dotted paths) where two ``summary.json`` documents differ, wall-clock keys aside."""
    diffs: list[str] = []

    def walk(x: Any, y: Any, where: str) -> None:
        if isinstance(x, Mapping) and isinstance(y, Mapping):
            for k in sorted(set(x) | set(y)):
                if k in ignore:
                    continue
                if k not in x or k not in y:
                    diffs.append(f"{where}{k}")
                else:
                    walk(x[k], y[k], f"{where}{k}.")
        elif x != y:
            diffs.append(where.rstrip(".") or "(document)")

    walk(a, b, "")
    return diffs
