"""``aquachat simulate``, ``aquachat mission`` and ``aquachat rerun``: fly a plan in the simulator.

Each writes a run folder (:mod:`aquachat.mission.records`) as the run goes, then the figures and
the one-page report, and prints a summary: per ROV how it ended (``docked at <station>`` or
``stranded: <why>``), the failure, and on stderr the warnings (a ``--fault`` outside the
mission's span). Exit codes: 0 the mission succeeded; 1 it ran but failed and every ROV ended at a
station (a net touched, a cage not inspected, a replan that failed: the failsafe brought them
home); 2 refused or bad input (unreadable scenario, plan or config, a plan the validator rejects,
an instruction refused, an infeasible mission, a malformed ``--fault``); 3 internal error;
:data:`EXIT_STRANDED` (4) it ran, failed and at least one ROV is stranded (not at a station:
it cannot move, its battery is empty, its simulation diverged, or it was still out at the time
limit).

Thin layers over :func:`aquachat.api.simulate`, :func:`aquachat.api.plan` and
:func:`aquachat.api.rerun`.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from aquachat import __version__, api
from aquachat.cli.common import ScenarioOpt, api_errors, err, out, print_plan, reads_input
from aquachat.cli.llm import (
    ApproachOpt,
    FallbackOpt,
    LLMOpt,
    OperatorOpt,
    RepairOpt,
    ReplannerOpt,
    RoundsOpt,
    TranscriptOpt,
    approach_options,
    print_approach_summary,
    replanner_client,
)
from aquachat.cli.plan import MakespanToleranceOpt, ObjectiveOpt, objective_line

if TYPE_CHECKING:
    from aquachat.api import MissionRun
    from aquachat.approaches.base import PlanResult
    from aquachat.mission.config import MissionConfig, RunConfig
    from aquachat.world.models import Scenario

__all__ = [
    "EXIT_FAILED",
    "EXIT_STRANDED",
    "default_run_dir",
    "exit_code",
    "mission_cmd",
    "register",
    "rerun_cmd",
    "simulate_cmd",
]

EXIT_FAILED: int = 1
"""Exit status of a mission that ran and failed with every ROV at a station."""
EXIT_STRANDED: int = 4
"""Exit status of a mission that ran and failed with at least one ROV stranded."""

FaultOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--fault", "-f",
        help="Inject a thruster fault: ROV<k>:T<n>@<time>s[:health|:fail|:degrade], e.g. "
        "ROV2:T2@120s (fail) or ROV1:T4@300s:0.5 (degrade). Repeatable; replaces the "
        "--config file's faults.",
    ),
]
SeedOpt = Annotated[
    int | None,
    typer.Option("--seed", min=0,
                 help="Seed of the run's random generator (default: the --config file's, else 0)."),
]
OutOpt = Annotated[
    Path | None,
    typer.Option("--out", "-o", help="Run folder (default runs/<UTC time>-<scenario>)."),
]
QuickOpt = Annotated[
    bool,
    typer.Option(
        "--quick",
        help="Shortened helices for demos: pitch 2.5 m (2 turns on a 5 m net) at 0.5 m/s, "
        "about 5x less simulated time. Default: the paper's helix (0.5 m pitch, 0.25 m/s).",
    ),
]
FiguresOpt = Annotated[
    bool,
    typer.Option("--figures/--no-figures",
                 help="Write the figures and the one-page report into the run folder."),
]
ConfigOpt = Annotated[
    Path | None,
    typer.Option(
        "--config", "-c",
        help="Run settings: a run folder's config.yaml, or a part of one (unspecified keys "
        "default), e.g. 'mission: {rrt: {step_size: 5.0}}'. Every MissionConfig field goes "
        "under 'mission:' (applied on top of --quick); 'seed' and 'faults' apply unless "
        "--seed / --fault are given.",
    ),
]
ConditionsOpt = Annotated[
    str | None,
    typer.Option(
        "--conditions",
        help="ideal (default: the controller reads the true state, still water, exact model) "
        "or realistic (sensors + navigation EKF, 0.3 m/s current with gusts, plant off by up "
        "to 30 %, tilt-safe allocation). Replaces the --config file's mission.conditions.",
    ),
]
RunFn = Callable[[Callable[[float, float], None], Path], "MissionRun"]


def default_run_dir(scenario_id: str, root: Path = Path("runs")) -> Path:
    """``runs/<UTC YYYYmmdd-HHMMSS>-<scenario id>`` (a suffix ``-2``, ``-3`` ... if taken)."""
    stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
    base = root / f"{stamp}-{scenario_id}"
    d, k = base, 2
    while d.exists():
        d = Path(f"{base}-{k}")
        k += 1
    return d


def _run_settings(world: Scenario, config_file: Path | None, quick: bool, seed: int | None,
                  faults: list[str] | None, conditions: str | None = None) -> RunConfig:
    """Mission settings, seed, faults and conditions from ``--quick``, ``--config``,
    ``--seed``, ``--fault``, ``--conditions`` (each option given on the command line wins over
    the file)."""
    from dataclasses import replace

    from aquachat.mission.config import MissionConfig, RunConfig

    base = MissionConfig.quick() if quick else MissionConfig()
    settings = (api.read_config(config_file, base=base) if config_file is not None
                else RunConfig(mission=base))
    checked = api.check_faults(faults if faults else settings.faults, world)
    if conditions is not None:
        from aquachat.vehicle.conditions import CONDITIONS

        if conditions not in CONDITIONS:
            raise api.InputError(f"--conditions: value {conditions!r} is not one of: "
                                 + ", ".join(CONDITIONS), param="conditions")
        settings = replace(settings, mission=replace(settings.mission, conditions=conditions))
    return replace(settings, seed=settings.seed if seed is None else seed, faults=checked)


def exit_code(run: MissionRun) -> int:
    """0 when the mission succeeded, :data:`EXIT_STRANDED` when an ROV is stranded, else
    :data:`EXIT_FAILED`."""
    if run.success:
        return 0
    return EXIT_STRANDED if run.result.stranded else EXIT_FAILED


def _print_summary(run: MissionRun, run_dir: Path, notes: list[str]) -> None:
    from rich.markup import escape

    result = run.result
    table = Table(title=f"{result.scenario.id}: mission "
                  + ("[green]succeeded[/]" if result.success else "[red]failed[/]"))
    for col in ("ROV", "cages inspected", "status", "energy (Wh)", "battery end (%)",
                "min clearance (m)"):
        table.add_column(col, overflow="fold")
    for rov, o in result.rovs.items():
        status = escape(o.status_text()) + (" (failsafe)" if o.failsafe and o.docked else "")
        table.add_row(rov, ", ".join(o.cages_inspected) or "-",
                      status if o.docked else f"[red]{status}[/]", f"{o.energy_wh:.1f}",
                      f"{o.battery_end_pct:.1f}", f"{o.min_clearance_m:.3f}")
    out.print(table)
    out.print(
        f"simulated {result.sim_time_s:.1f} s in {result.wall_time_s:.2f} s "
        f"({result.real_time_factor:.0f}x real time), {len(result.replans)} replan(s), "
        f"{len(result.events_of('fault_detected'))} fault detection(s)"
    )
    if result.navigation is not None:
        nav = ", ".join(f"{rov} {e['position_m']:.3f} m" for rov, e in result.navigation.items())
        out.print(f"realistic conditions: navigation error RMS (horizontal) {nav}")
    if result.failure:
        out.print(f"[red]failure:[/] {escape(result.failure)}", markup=True)
    for rov, why in result.stranded.items():
        out.print(f"{rov} stranded: {why}", markup=False, highlight=False, soft_wrap=True)
    if result.failsafe is not None:
        out.print(f"failsafe from t = {result.failsafe['t_s']:.2f} s: every ROV that could move "
                  "was brought to a station")
    for n in notes:
        out.print(f"note: {n}")
    out.print(f"run folder: {run_dir}")


def _warn_holding(world: Scenario, settings: MissionConfig) -> None:
    """Before flying in realistic conditions: warn of every ROV that cannot hold station in the
    current within the tilt limit (its transits face into the water) or the inspection helix
    (it gets no inspections) (:func:`aquachat.api.holding_check`; summary.json's
    ``holding_authority`` and ``holding_reasons`` record it)."""
    from aquachat.vehicle.authority import holding_reason, holding_warning

    for rov, entry in api.holding_check(world, settings).items():
        for text in (holding_warning(rov, entry), holding_reason(rov, entry)):
            if text is not None:
                err.print(f"warning: {text}", markup=False, highlight=False, soft_wrap=True)


def _holding_plan(world: Scenario, settings: MissionConfig, planned: PlanResult) -> PlanResult:
    """The planned result with the final stations of ROVs that cannot hold the water on their
    side chosen for the current (:func:`aquachat.api.holding_stations`, validated again; the
    reasons become notes); unchanged in ideal conditions or when nothing changes."""
    from dataclasses import replace

    assert planned.plan is not None
    plan, reasons = api.holding_stations(world, settings, planned.plan, planned.intent)
    if not reasons:
        return planned
    return replace(planned, plan=plan, report=api.validate(plan, world, intent=planned.intent),
                   notes=planned.notes + reasons)


def _holding_options(world: Scenario, settings: MissionConfig, instruction: str,
                     approach: str, options: dict[str, object]) -> None:
    """For the exact approach in realistic conditions: plan the intent without the ROVs that
    cannot hold the helix in the current (:func:`aquachat.api.holding_intent`) as
    ``options["intent"]``; nothing when every ROV holds (the plan is the instruction's)."""
    if approach != "exact" or settings.conditions != "realistic":
        return
    if not any(entry.get("helix_holds") is False
               for entry in api.holding_check(world, settings).values()):
        return
    held, _ = api.holding_intent(world, settings,
                                 api.interpret_instruction(instruction, world))
    options["intent"] = held


def _execute(run: RunFn, run_dir: Path, figures: bool) -> MissionRun:
    """Fly under a progress bar, recording into ``run_dir``; figures; the summary. Exits 2 on an
    API error; returns the run (the caller exits 0 or 1)."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    columns = (TextColumn("[bold]simulating[/]"), BarColumn(),
               TextColumn("{task.completed:.0f} / {task.total:.0f} s sim"), TimeElapsedColumn())
    with api_errors():
        with Progress(*columns, console=err, transient=True) as bar:
            task = bar.add_task("mission", total=1.0)

            def progress(t: float, total: float) -> None:
                bar.update(task, completed=t, total=max(total, 1e-9))

            flown = run(progress, run_dir)
        saved = flown.save(run_dir, figures=figures)
    for w in flown.result.warnings:
        err.print(f"warning: {w}", markup=False, highlight=False)
    notes = list(saved.notes)
    if not figures:
        notes.append("figures and report skipped (--no-figures)")
    _print_summary(flown, run_dir, notes)
    return flown


def simulate_cmd(
    plan_file: Annotated[Path, typer.Argument(help="Plan document (the paper's JSON format).")],
    scenario: ScenarioOpt = None,
    fault: FaultOpt = None,
    seed: SeedOpt = None,
    out_dir: OutOpt = None,
    quick: QuickOpt = False,
    figures: FiguresOpt = True,
    instruction: Annotated[
        str | None,
        typer.Option("--instruction", "-i", help="Mission intent the plan must satisfy "
                     "(default: inspect all cages)."),
    ] = None,
    config_file: ConfigOpt = None,
    conditions: ConditionsOpt = None,
) -> None:
    """Simulate a validated plan: every ROV at once, faults, replanning; write a run folder."""
    with api_errors():
        world = api.load_scenario(scenario)
        settings = _run_settings(world, config_file, quick, seed, fault, conditions)
        text = api.read_plan_file(plan_file)
        intent = None if instruction is None else api.interpret_instruction(instruction, world)
        report = api.validate(text, world, intent=intent)
        if not report.valid:
            raise api.PlanRejected(report)
    _warn_holding(world, settings.mission)

    def run(progress: Callable[[float, float], None], run_dir: Path) -> MissionRun:
        return api.simulate(text, world, faults=settings.faults, config=settings.mission,
                            seed=settings.seed, intent=intent, instruction=instruction,
                            progress=progress, out=run_dir)

    flown = _execute(run, out_dir or default_run_dir(world.id), figures)
    raise typer.Exit(exit_code(flown))


def mission_cmd(
    instruction: Annotated[
        str | None,
        typer.Argument(help='Instruction, e.g. "Inspect all fish nets" (default: the '
                       "--config file's, else the scenario's own instruction, else that one)."),
    ] = None,
    scenario: ScenarioOpt = None,
    fault: FaultOpt = None,
    seed: SeedOpt = None,
    out_dir: OutOpt = None,
    quick: QuickOpt = False,
    figures: FiguresOpt = True,
    time_limit: Annotated[
        float, typer.Option("--time-limit", min=0.01, help="Planner time limit (s).")
    ] = 10.0,
    config_file: ConfigOpt = None,
    objective: ObjectiveOpt = None,
    makespan_tolerance: MakespanToleranceOpt = None,
    approach: ApproachOpt = "exact",
    llm: LLMOpt = None,
    transcript: TranscriptOpt = None,
    fallback: FallbackOpt = None,
    repair: RepairOpt = 0,
    rounds: RoundsOpt = None,
    operator: OperatorOpt = "terminal",
    replanner: ReplannerOpt = "exact",
    conditions: ConditionsOpt = None,
) -> None:
    """Instruction to inspected nets: interpret, plan (exact, offline; or --approach with
    --llm), validate, simulate, write the run folder, figures and report. Only a valid plan
    flies; a model approach without one exits 1. --replanner mas replans with the MAS agents
    on the --llm model (the same client plans and replans: one --transcript, in order)."""
    from aquachat.approaches import MODEL_APPROACHES
    from aquachat.planning.interpret import describe_intent

    model = replanner_client(replanner, llm, transcript)
    uses_model = approach in (*MODEL_APPROACHES, "auto")
    options = approach_options(approach, llm if model is None or uses_model else None,
                               transcript if model is None or uses_model else None,
                               fallback, repair, rounds, operator)
    if model is not None and uses_model:
        options.pop("llm", None)
        options.pop("transcript", None)
        options["client"] = model
    with api_errors():
        world = api.load_scenario(scenario)
        settings = _run_settings(world, config_file, quick, seed, fault, conditions)
        if instruction is None:
            instruction = settings.instruction or world.instruction or "Inspect all fish nets."
        if approach == "exact" and objective != "distance":  # makespan (default) or energy:
            from aquachat.planning.exact.objective import TimingModel  # the run's own timing

            options["timing"] = TimingModel.from_settings(settings.mission)
        _holding_options(world, settings.mission, instruction, approach, options)
        planned = api.plan(instruction, world, time_limit_s=time_limit, objective=objective,
                           makespan_tolerance_s=makespan_tolerance, **options)
    if not planned.valid:
        if planned.plan is not None and planned.report is not None:
            print_plan(planned.plan, planned.report)
        print_approach_summary(planned)
        raise typer.Exit(1)
    assert planned.plan is not None and planned.report is not None
    with api_errors():
        planned = _holding_plan(world, settings.mission, planned)
    if planned.intent is not None:
        out.print(f"[bold]{world.id}[/]: {describe_intent(planned.intent, world)}", markup=True)
    print_plan(planned.plan, planned.report)
    if planned.exact is not None:
        swapped = planned.plan is not planned.exact.plan  # final stations chosen for the water
        out.print(f"objective {planned.exact.objective}: {objective_line(planned.exact)}; "
                  f"total travel {planned.exact.total_distance_m:.2f} m"
                  + (" (the planner's plan, before the final stations were chosen for the "
                     "water; see the notes)" if swapped else ""), markup=False)
    print_approach_summary(planned)
    _warn_holding(world, settings.mission)

    flown_config = settings.mission
    if planned.exact is not None:  # a replan keeps the objective the mission was planned with
        from dataclasses import replace

        flown_config = replace(flown_config, replan_objective=planned.exact.objective,
                               replan_makespan_tolerance_s=(
                                   makespan_tolerance if planned.exact.objective == "makespan"
                                   else None))

    def run(progress: Callable[[float, float], None], run_dir: Path) -> MissionRun:
        return api.simulate(planned, world, faults=settings.faults, config=flown_config,
                            seed=settings.seed, instruction=instruction, replanner=replanner,
                            llm=llm if model is not None else None, client=model,
                            progress=progress, out=run_dir)

    flown = _execute(run, out_dir or default_run_dir(world.id), figures)
    raise typer.Exit(exit_code(flown))


def rerun_cmd(
    run_dir: Annotated[Path, typer.Argument(help="A run folder (with config.yaml).")],
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="New run folder.")],
    figures: FiguresOpt = True,
    llm: Annotated[str | None, typer.Option(
        "--llm", help="For a run whose config.yaml says 'replanner: mas': the model of its "
        "replanner, normally replay:TRANSCRIPT.jsonl (the run's --transcript).")] = None,
) -> None:
    """Run a recorded mission again from its scenario.yaml, plan.json and config.yaml (same
    seed, faults, intent and settings) and say whether summary.json came out the same. A run
    replanned by the MAS model needs its replies again: --llm replay:TRANSCRIPT.jsonl."""
    import json

    def run(progress: Callable[[float, float], None], new_dir: Path) -> MissionRun:
        return api.rerun(run_dir, new_dir, progress=progress, llm=llm)

    flown = _execute(run, out_dir, figures)
    notes: list[str] = []
    recorded = flown.run_config.aquachat_version
    if recorded != __version__:
        notes.append(f"recorded with aquachat {recorded}, rerun with {__version__}")
    try:
        old = json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
        new = json.loads((out_dir / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as error:
        notes.append(f"cannot compare summary.json: {error}")
    else:
        diffs = api.summary_differences(old, new)
        notes.append("summary.json identical to the original (wall-clock times aside)"
                     if not diffs else f"summary.json differs from the original in: "
                     f"{', '.join(diffs[:12])}{' ...' if len(diffs) > 12 else ''}")
    for n in notes:
        out.print(f"note: {n}")
    raise typer.Exit(exit_code(flown))


def register(app: typer.Typer) -> None:
    """Add ``simulate``, ``mission`` and ``rerun`` to the application."""
    app.command("simulate")(reads_input(simulate_cmd))
    app.command("mission")(reads_input(mission_cmd))
    app.command("rerun")(reads_input(rerun_cmd))
