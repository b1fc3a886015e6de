"""Run an experiment: jobs (case x approach x model x run), one row each, appended as they end.

:func:`plan_jobs` lists the jobs of a sweep; :func:`run_job` runs one in whatever process it is
sent to (a local pool worker, a Ray worker, or this process) and returns its row;
:func:`run_sweep` skips the jobs whose rows are already recorded (resume), hands the rest to an
executor (:mod:`aquachat.bench.experiments.executors`) and appends each row, with its raw
transcript, the moment it comes back (:mod:`aquachat.bench.experiments.records`), calling a
progress callback.

HAP's operator in a sweep is :class:`~aquachat.approaches.SimulatedOperator` (approves a valid
plan, else feeds the validator's findings back), as the paper's benchmark operator reads them.

What a row measures
-------------------
``psr``
    The approach accepted a plan, the validator passes it under the case's intent and it meets the
    case's "a correct plan" column (refusal cases: no plan accepted). A plan from an exact
    fallback is never the approach's success.
``exesr``
    The accepted, valid plan flown in the simulator (``mission.run_mission``, seeded from the
    row's seed) succeeds: every cage of the plan inspected, every ROV docked, no net touched,
    every battery at or above the rules' floor at the end (None when not executed).
``gap_distance_pct``, ``gap_makespan_pct``
    The plan's total travel distance and its makespan (longest per-ROV travel, m: the plan-level
    time proxy) against the exact planner's plan for the same intent, in percent.
``bound_gap_pct``, ``optimal``, ``objective``, ``optimal_at``
    When the exact planner made the plan: its value above the planner's proven lower bound of
    its ``objective``, percent (the distance for the exact approach, asked for explicitly: the
    paper's measure; the makespan, the planner's default, behind ``llm+exact`` and ``auto``),
    whether it is proven optimal, and where that holds (``{"standoff_m": 3.0}``, the nominal
    standoff: the validator's tolerance band is not covered).
``invalid_through``
    An accepted plan the validator rejects when re-run on it here (must never happen).
"""

from __future__ import annotations

import functools
import math
import platform
import time
from collections.abc import Callable, Mapping, Sequence
from contextlib import closing
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from aquachat import __version__
from aquachat.bench.experiments.records import (
    RECORD_VERSION,
    RowWriter,
    row_key,
    write_transcript,
)
from aquachat.bench.experiments.registry import (
    Experiment,
    ExperimentCase,
    draw_fault,
    get_experiment,
)
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import Plan
from aquachat.world.models import Scenario

__all__ = [
    "Job",
    "ProgressCallback",
    "SweepResult",
    "plan_jobs",
    "replay_transcript_path",
    "run_job",
    "run_job_safely",
    "run_sweep",
]

ProgressCallback = Callable[[int, int, Mapping[str, Any]], None]
"""``progress(done, total, row)``: called after each row is recorded."""


@dataclass(frozen=True)
class Job:
    """One row to compute (picklable: plain fields only).

    Attributes
    ----------
    experiment, case, approach : str
    llm : str or None
        Model spec (``openai:M``, ``local[:PATH]``, ``replay:FILE`` or ``replay:DIR``: a folder
        of ``<case>_<approach>.jsonl`` transcripts, ``+`` written ``-``); None without a model.
    run : int
        0-based run number.
    seed : int
        The row's seed: the model's ``seed``, the mission's generator, a drawn fault.
    execute : bool
        Fly valid plans of cases that ask for it (EXESR).
    quick : bool
        Fly them with ``MissionConfig.quick()`` (shortened helices).
    rounds, repair, max_tokens : int or None
        Approach options (None: the approach's default; HAP and MAS rounds, CLP/MAS/LLM+exact
        repair rounds, reply token cap).
    temperature : float or None
    time_limit_s : float
        Exact planner time limit, s.
    control_duration_s : float or None
        Simulated seconds of a control case (None: the whole helix).
    llm_timeout_s : float
        Per-request timeout of the model client, s (a generation deadline for ``local``).
    """

    experiment: str
    case: str
    approach: str
    llm: str | None
    run: int
    seed: int
    execute: bool = True
    quick: bool = False
    rounds: int | None = None
    repair: int | None = None
    max_tokens: int | None = None
    temperature: float | None = None
    time_limit_s: float = 10.0
    control_duration_s: float | None = None
    llm_timeout_s: float = 120.0

    @property
    def key(self) -> str:
        """The row key (:func:`~aquachat.bench.experiments.records.row_key`)."""
        return row_key(self.experiment, self.case, self.approach, self.llm, self.run, self.seed)


def plan_jobs(
    experiment: Experiment | str,
    approaches: Sequence[str] | None = None,
    llms: Sequence[str] = (),
    *,
    runs: int = 1,
    seed: int = 0,
    cases: Sequence[str] | None = None,
    **options: Any,
) -> list[Job]:
    """The jobs of a sweep, in a stable order (case, approach, model, run).

    Run ``k`` gets seed ``seed + k``. Approaches that need no model (``exact``, ``control``) get
    one job per run with ``llm=None``; model approaches one per model.

    Raises
    ------
    ValueError
        ``runs < 1``, an unknown case or approach, a model approach without ``llms``, or a
        control experiment with a planning approach (or the other way round).
    """
    from aquachat.approaches import APPROACHES, MODEL_APPROACHES

    exp = get_experiment(experiment) if isinstance(experiment, str) else experiment
    if runs < 1:
        raise ValueError(f"runs: value {runs!r} must be >= 1")
    chosen = tuple(approaches) if approaches else exp.approaches
    control = exp.source == "average_errors"
    for a in chosen:
        if control and a != "control":
            raise ValueError(f"approach: {exp.id} is a control experiment; its only approach "
                             f"is 'control', not {a!r}")
        if not control and a not in APPROACHES:
            raise ValueError(f"approach: value {a!r} is not one of "
                             + ", ".join(sorted(APPROACHES)))
        if a in MODEL_APPROACHES and not llms:
            raise ValueError(f"approach: {a!r} needs a model: give llm (e.g. 'openai:MODEL', "
                             "'local', 'replay:DIR')")
    selected = [exp.case(c) for c in cases] if cases else list(exp.cases)
    jobs = []
    for case in selected:
        for a in chosen:
            models: Sequence[str | None] = (
                tuple(llms) if a in MODEL_APPROACHES or (a == "auto" and llms) else (None,))
            for llm in models:
                jobs.extend(Job(exp.id, case.id, a, llm, k, seed + k, **options)
                            for k in range(runs))
    return jobs


def replay_transcript_path(llm: str, case: str, approach: str) -> str:
    """The spec a job hands to ``make_client``: ``replay:DIR`` becomes
    ``replay:DIR/<case>_<approach>.jsonl`` (``llm+exact`` written ``llm-exact``); any other
    spec is returned as is."""
    if llm.startswith("replay:"):
        target = Path(llm[len("replay:"):])
        if target.is_dir():
            slug = approach.replace("+", "-")
            return f"replay:{target / f'{case}_{slug}.jsonl'}"
    return llm


# ---------------------------------------------------------------------------------- one job
@functools.lru_cache(maxsize=64)
def _exact_reference(experiment: str, case: str) -> tuple[float, float] | None:
    """(total distance, longest per-ROV distance) of the exact planner's least-distance plan
    for the case's intent (m), None when there is no intent or no feasible plan."""
    from aquachat.planning.exact import plan_exact

    c = get_experiment(experiment).case(case)
    world = c.world()
    intent = c.checker.intent(world)
    if intent is None:
        return None
    try:  # the gaps are of travel distance, the paper's measure: the distance objective
        res = plan_exact(world, intent, objective="distance")
    except ValueError:
        return None
    return res.total_distance_m, res.makespan_m


def _plan_lengths(plan: Plan, world: Scenario) -> tuple[float, float]:
    """(total, longest per-ROV) travel distance of a plan by the plan-level rollout, m."""
    from aquachat.planning.rollout import rollout

    per = [rollout(world, r, plan[r]).total_distance_m for r in plan]
    return math.fsum(per), max(per, default=0.0)


def _gap_pct(value: float, reference: float) -> float | None:
    if reference <= 0.0:
        return 0.0 if value <= 0.0 else None
    return 100.0 * (value - reference) / reference


def _approach_options(job: Job) -> dict[str, Any]:
    """Keyword options of the approach for this job (only those the approach takes)."""
    import inspect

    from aquachat.approaches import APPROACHES, SimulatedOperator

    fn = APPROACHES[job.approach]
    takes = inspect.signature(fn).parameters
    opts: dict[str, Any] = {"time_limit_s": job.time_limit_s}
    if "objective" in takes:  # the exact approach: the paper's tables measure travel distance
        opts["objective"] = "distance"
    if "operator" in takes:
        opts["operator"] = SimulatedOperator()
    wanted = {"max_rounds": job.rounds, "repair": job.repair, "max_tokens": job.max_tokens,
              "temperature": job.temperature,
              "seed": job.seed if "client" in takes else None}
    opts.update({k: v for k, v in wanted.items() if v is not None and k in takes})
    return opts


def _plan_case(job: Job, case: ExperimentCase, world: Scenario) -> dict[str, Any]:
    """Plan the case's instruction with the job's approach: the row's planning fields."""
    from aquachat.approaches import plan_instruction
    from aquachat.llm.client import LLMError
    from aquachat.llm.spec import make_client
    from aquachat.llm.transcript import RecordingClient
    from aquachat.planning.validator import validate_plan

    opts = _approach_options(job)
    recorder = None
    out: dict[str, Any] = {"refused": True, "error": None, "accepted": False, "fallback": False,
                           "calls": 0, "prompt_tokens": 0, "completion_tokens": 0, "rounds": 0,
                           "notes": [], "_exchanges": [], "_plan": None, "_intent": None}
    t0 = time.perf_counter()
    try:
        if job.llm is not None:
            recorder = RecordingClient(make_client(
                replay_transcript_path(job.llm, job.case, job.approach),
                timeout_s=job.llm_timeout_s))
            opts["client"] = recorder
        assert case.instruction is not None
        result = plan_instruction(case.instruction, world, job.approach, **opts)
    except LLMError as err:
        out["error"] = f"{type(err).__name__}: {err}"
        out["refused"] = False
    except ValueError as err:  # IntentError, InfeasibleMission: the approach refuses
        out["refused"] = True
        out["notes"] = [f"{type(err).__name__}: {err}"]
    else:
        accepted = result.valid and not result.fallback
        out.update(accepted=accepted, fallback=result.fallback, calls=result.calls,
                   prompt_tokens=result.prompt_tokens, rounds=result.rounds,
                   completion_tokens=result.completion_tokens, notes=list(result.notes),
                   _plan=result.plan if accepted else None, _intent=result.intent)
        out["refused"] = not accepted
        if result.exact is not None:  # the exact planner planned: its own proven bound
            ex = result.exact
            out.update(bound_gap_pct=100.0 * ex.objective_gap, optimal=ex.optimal,
                       objective=ex.objective, optimal_at=ex.optimal_at,
                       planner_method=ex.method)
        if accepted and result.plan is not None:
            out["invalid_through"] = not validate_plan(result.plan, world, result.intent).valid
    out["plan_time_s"] = time.perf_counter() - t0
    if recorder is not None:
        out["_exchanges"] = list(recorder.exchanges)
    return out


def _detection_delay(events: Sequence[Any]) -> float | None:
    """Seconds from the first injected fault to its first detection on the same ROV."""
    inj = next((e for e in events if e.kind == "fault_injected"), None)
    if inj is None:
        return None
    det = next((e for e in events if e.kind == "fault_detected" and e.rov == inj.rov
                and e.t >= inj.t), None)
    return None if det is None else float(det.t - inj.t)


def _execute(job: Job, case: ExperimentCase, world: Scenario, plan: Plan,
             intent: MissionIntent | None) -> dict[str, Any]:
    """Fly the plan: the row's execution fields (EXESR and, with a fault, its effects)."""
    from aquachat.mission import run_mission
    from aquachat.mission.config import MissionConfig
    from aquachat.mission.faults import parse_fault

    rng = np.random.default_rng(job.seed)
    fault = draw_fault(world, np.random.default_rng([job.seed, 1])) if case.random_fault else None
    config = MissionConfig.quick() if job.quick else MissionConfig()
    t0 = time.perf_counter()
    res = run_mission(world, plan, intent=intent, faults=() if fault is None
                      else (parse_fault(fault),), rng=rng, config=config)
    floor = world.rules.min_battery
    done = {c for o in res.rovs.values() for c in o.cages_inspected}
    planned = {c for cs in plan.inspected.values() for c in cs}
    needed = set(intent.cages) if intent is not None else planned
    low = sorted(r for r, o in res.rovs.items() if o.battery_end_pct < floor)
    problems = [] if res.success else [str(res.failure)]
    if not planned <= done and fault is None:
        problems.append("planned cages not inspected: " + ", ".join(sorted(planned - done)))
    if low:
        problems.append(f"battery below the {floor:g} % floor: {', '.join(low)}")
    return {
        "executed": True, "exesr": not problems, "mission_problems": problems,
        "fault": fault, "sim_time_s": res.sim_time_s, "mission_wall_s": time.perf_counter() - t0,
        "min_battery_end_pct": min((o.battery_end_pct for o in res.rovs.values()), default=None),
        "detection_delay_s": _detection_delay(res.events) if fault else None,
        "coverage_lost": (len(needed - done) / len(needed)) if needed else 0.0,
        "n_replans": len(res.replans),
    }


def _control_row(job: Job, case: ExperimentCase) -> dict[str, Any]:
    """A control case: the helix flown with the case's thrusters failed, with ideal or realistic
    sensing (the realistic plant error, gusts and sensor noise drawn from the row's seed)."""
    from aquachat.bench.control import run_condition, run_realistic_condition
    from aquachat.bench.experiments.checkers import ControlChecker

    assert isinstance(case.checker, ControlChecker)
    t0 = time.perf_counter()
    if case.sensing == "realistic":
        found, _ = run_realistic_condition(case.id, case.failed_thrusters, job.seed,
                                           duration=job.control_duration_s)
        errors = {a: float(found[a]) for a in ("x", "y", "z", "yaw")}  # type: ignore[arg-type]
        extra = {"standoff_m": found["standoff_error_m"], "view_rad": found["view_error_rad"],
                 "max_abs_pitch": found["max_abs_pitch"], "max_abs_roll": found["max_abs_roll"],
                 "navigation": found["navigation"]}
    else:
        res = run_condition(case.id, case.failed_thrusters, duration=job.control_duration_s)
        errors = {a: float(v) for a, v in res.errors.items()}
        extra = {"standoff_m": res.standoff_error, "view_rad": res.view_error,
                 "energy_wh": res.energy_wh}
    verdict = case.checker.judge_errors(errors)
    return {"psr": verdict.ok, "valid": True, "problems": list(verdict.problems),
            "control": {**errors, **extra, "sensing": case.sensing,
                        "duration_s": job.control_duration_s},
            "plan_time_s": time.perf_counter() - t0}


def _finite(value: Any) -> Any:
    """Non-finite floats as None, recursively (rows are strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def run_job(job: Job) -> dict[str, Any]:
    """Run one job and return its row (``_exchanges``: the transcript, written by the caller).

    Never raises for a planner's failure: a refusal, a model error or an invalid plan is a row.
    """
    t0 = time.perf_counter()
    case = get_experiment(job.experiment).case(job.case)
    row: dict[str, Any] = {
        "record": RECORD_VERSION, "key": job.key, "experiment": job.experiment,
        "case": job.case, "approach": job.approach, "llm": job.llm, "run": job.run,
        "seed": job.seed, "world": case.world_id, "instruction": case.instruction,
        "job": asdict(job), "version": __version__, "host": platform.node(),
        "executed": False, "exesr": None, "invalid_through": False,
    }
    if case.is_control:
        row.update(_control_row(job, case))
    else:
        world = case.world()
        row.update(_plan_case(job, case, world))
        plan: Plan | None = row.pop("_plan")
        intent = row.pop("_intent")
        verdict = case.checker.judge(plan, world)
        row.update(psr=verdict.ok, valid=verdict.valid, problems=list(verdict.problems),
                   plan=None if plan is None else plan.to_paper_json())
        ref = _exact_reference(job.experiment, job.case)
        if plan is not None and verdict.valid and ref is not None:
            dist, span = _plan_lengths(plan, world)
            row.update(distance_m=dist, makespan_m=span, exact_distance_m=ref[0],
                       exact_makespan_m=ref[1], gap_distance_pct=_gap_pct(dist, ref[0]),
                       gap_makespan_pct=_gap_pct(span, ref[1]))
        if plan is not None and verdict.valid and case.execute and job.execute:
            row.update(_execute(job, case, world, plan,
                                case.checker.intent(world) or intent))
    row["wall_s"] = time.perf_counter() - t0
    exchanges = row.pop("_exchanges", [])
    out = _finite(row)
    out["_exchanges"] = exchanges
    return out


def run_job_safely(job: Job) -> dict[str, Any]:
    """:func:`run_job`, with an unexpected exception (a bug, a crashed simulator) returned as
    ``{"key": ..., "_crashed": "Type: message"}`` instead of raised: the sweep records the
    other rows and a rerun tries this job again."""
    try:
        return run_job(job)
    except Exception as err:  # noqa: BLE001 - reported per job, never recorded as a row
        return {"key": job.key, "_crashed": f"{type(err).__name__}: {err}"}


# ---------------------------------------------------------------------------------- a sweep
@dataclass(frozen=True)
class SweepResult:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    folder : Path
    total : int
        Jobs of the sweep.
    skipped : int
        Jobs whose rows were already recorded (resume).
    ran : int
        Rows recorded by this call.
    rows : list of dict
        Every row of the sweep's jobs now in the folder (old and new), in job order.
    crashed : dict
        Key -> error of the jobs that raised (not recorded; a rerun tries them again).
    """

    folder: Path
    total: int
    skipped: int
    ran: int
    rows: list[dict[str, Any]] = field(default_factory=list)
    crashed: dict[str, str] = field(default_factory=dict)


def run_sweep(
    jobs: Sequence[Job],
    out: Path | str,
    *,
    executor: str = "pool",
    workers: int | None = None,
    address: str | None = None,
    progress: ProgressCallback | None = None,
) -> SweepResult:
    """Run the jobs not yet recorded in ``out`` and append each row as it comes back.

    Parameters
    ----------
    jobs : sequence of Job
    out : path
        Sweep folder (``rows.jsonl``, ``transcripts/``); created when missing.
    executor : {"pool", "ray", "serial"}
        Local process pool (default), Ray (``address`` or a local instance), or this process.
    workers : int, optional
        Pool processes / local Ray CPUs (default: the CPU count, at most the job count).
    address : str, optional
        Ray cluster address (``ray://host:10001``, ``auto``).
    progress : callable(done, total, row), optional
        Called after each row is recorded (``done`` counts skipped rows too).

    Returns
    -------
    SweepResult

    Notes
    -----
    An interrupted sweep (Ctrl-C, a crash) keeps every row recorded before it; running the same
    call again runs only the rest.
    """
    from aquachat.bench.experiments.executors import EXECUTORS, map_unordered

    if executor not in EXECUTORS:
        raise ValueError(f"executor: value {executor!r} is not one of {', '.join(EXECUTORS)}")
    folder = Path(out)
    writer = RowWriter(folder)
    todo = [j for j in jobs if j.key not in writer.keys]
    skipped = len(jobs) - len(todo)
    done = skipped
    ran = 0
    crashed: dict[str, str] = {}
    results = map_unordered(run_job_safely, todo, executor=executor, workers=workers,
                            address=address)
    with closing(results):
        for row in results:
            if "_crashed" in row:
                crashed[row["key"]] = row["_crashed"]
                done += 1
                continue
            exchanges = row.pop("_exchanges", [])
            row["transcript"] = write_transcript(folder, row["key"], exchanges)
            if writer.append(row):
                ran += 1
            done += 1
            if progress is not None:
                progress(done, len(jobs), row)
    from aquachat.bench.experiments.records import read_rows

    by_key = {r["key"]: r for r in read_rows(writer.path)}
    rows = [by_key[j.key] for j in jobs if j.key in by_key]
    return SweepResult(folder, len(jobs), skipped, ran, rows, crashed)
