"""``aquachat simulate`` and ``aquachat mission``: run a plan (or an instruction) in the simulator.

Both write a run folder (:mod:`aquachat.mission.records`), then the figures and the one-page
report when :mod:`aquachat.viz.mission` / :mod:`aquachat.viz.report` are installed, and print a
summary. Exit codes: 0 the mission succeeded; 1 it ran but failed (a net touched, a cage not
inspected, an ROV not docked, a replan that failed); 2 refused or bad input (unreadable scenario or
plan, a plan the validator rejects, an instruction refused, an infeasible mission, a malformed
``--fault``).

The commands are plain functions with typer annotations; :mod:`aquachat.cli` registers them.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from aquachat.cli_support import (
    ScenarioOpt,
    interpret_or_fail,
    plan_or_fail,
    print_plan,
    read_text_or_fail,
)
from aquachat.cli_support import err as _err
from aquachat.cli_support import fail as _fail
from aquachat.cli_support import load_scenario as _load_world
from aquachat.cli_support import out as _out

__all__ = ["default_run_dir", "mission_cmd", "simulate_cmd"]
FaultOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--fault", "-f",
        help="Inject a thruster fault: ROV<k>:T<n>@<time>s[:health|:fail|:degrade], e.g. "
        "ROV2:T2@120s (fail) or ROV1:T4@300s:0.5 (degrade). Repeatable.",
    ),
]
SeedOpt = Annotated[int, typer.Option("--seed", help="Seed of the run's random generator.")]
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


def default_run_dir(scenario_id: str, root: Path = Path("runs")) -> Path:
    """``runs/<UTC YYYYmmdd-HHMMSS>-<scenario id>`` (a suffix ``-2``, ``-3`` ... if taken)."""
    stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
    base = root / f"{stamp}-{scenario_id}"
    d, k = base, 2
    while d.exists():
        d = Path(f"{base}-{k}")
        k += 1
    return d


def _faults(texts: list[str] | None, world: Any) -> tuple[Any, ...]:
    from aquachat.mission.faults import FaultSpecError, check_faults, parse_fault

    try:
        return check_faults([parse_fault(t) for t in texts or ()], world)
    except FaultSpecError as err:
        raise _fail(f"--fault: {err}") from None


def _write_outputs(run_dir: Path) -> list[str]:
    """Figures and report into the run folder; returns notes for the user."""
    from aquachat.viz.mission import write_mission_figures
    from aquachat.viz.report import write_report, write_report_markdown

    notes: list[str] = []
    for what, write in (("figures", write_mission_figures), ("report", write_report),
                        ("markdown report", write_report_markdown)):
        try:
            write(run_dir)
        except Exception as e:  # a figure must not hide the mission's result
            notes.append(f"{what} failed: {type(e).__name__}: {e}")
    return notes


def _print_summary(result: Any, run_dir: Path, notes: list[str]) -> None:
    table = Table(title=f"{result.scenario.id}: mission "
                  + ("[green]succeeded[/]" if result.success else "[red]failed[/]"))
    for col in ("ROV", "cages inspected", "final station", "docked", "energy (Wh)",
                "battery end (%)", "min clearance (m)"):
        table.add_column(col, overflow="fold")
    for rov, o in result.rovs.items():
        table.add_row(rov, ", ".join(o.cages_inspected) or "-", o.final_station or "-",
                      "yes" if o.docked else "no", f"{o.energy_wh:.1f}",
                      f"{o.battery_end_pct:.1f}", f"{o.min_clearance_m:.3f}")
    _out.print(table)
    _out.print(
        f"simulated {result.sim_time_s:.1f} s in {result.wall_time_s:.2f} s "
        f"({result.real_time_factor:.0f}x real time), {len(result.replans)} replan(s), "
        f"{len(result.events_of('fault_detected'))} fault detection(s)"
    )
    if result.failure:
        _out.print(f"[red]failure:[/] {result.failure}", markup=True)
    for n in notes:
        _out.print(f"note: {n}")
    _out.print(f"run folder: {run_dir}")


def _execute(world: Any, plan: Any, intent: Any, faults: tuple[Any, ...], seed: int,
             out: Path | None, quick: bool, figures: bool = True) -> None:
    import numpy as np
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from aquachat.mission.executor import (
        MissionConfig,
        MissionError,
        PlanRefused,
        mission_summary,
        run_mission,
    )
    from aquachat.mission.records import RunRecorder

    cfg = MissionConfig.quick() if quick else MissionConfig()
    run_dir = out if out is not None else default_run_dir(world.id)
    try:
        rec = RunRecorder(run_dir, world, plan)
    except (FileExistsError, OSError) as err:
        raise _fail(f"--out: {err}") from None
    with rec:
        columns = (TextColumn("[bold]simulating[/]"), BarColumn(),
                   TextColumn("{task.completed:.0f} / {task.total:.0f} s sim"),
                   TimeElapsedColumn())
        with Progress(*columns, console=_err, transient=True) as bar:
            task = bar.add_task("mission", total=1.0)

            def progress(t: float, total: float) -> None:
                bar.update(task, completed=t, total=max(total, 1e-9))

            try:
                result = run_mission(world, plan, intent=intent, faults=faults,
                                     rng=np.random.default_rng(seed), config=cfg,
                                     recorder=rec, progress=progress)
            except PlanRefused as err:
                rec.abort(err)
                _err.print(err.report.to_text(), markup=False)  # type: ignore[attr-defined]
                raise _fail("plan refused by the validator") from None
            except MissionError as err:
                rec.abort(err)
                raise _fail(str(err)) from None
        rec.close(mission_summary(result))
    notes = _write_outputs(run_dir) if figures else ["figures and report skipped (--no-figures)"]
    _print_summary(result, run_dir, notes)
    raise typer.Exit(0 if result.success else 1)


def simulate_cmd(
    plan_file: Annotated[Path, typer.Argument(help="Plan document (the paper's JSON format).")],
    scenario: ScenarioOpt = None,
    fault: FaultOpt = None,
    seed: SeedOpt = 0,
    out: OutOpt = None,
    quick: QuickOpt = False,
    figures: FiguresOpt = True,
    instruction: Annotated[
        str | None,
        typer.Option("--instruction", "-i", help="Mission intent the plan must satisfy "
                     "(default: inspect all cages)."),
    ] = None,
) -> None:
    """Simulate a validated plan: every ROV at once, faults, replanning; write a run folder."""
    from aquachat.planning.grammar import read_plan
    from aquachat.planning.validator import validate_plan

    world = _load_world(scenario)
    faults = _faults(fault, world)
    text = read_text_or_fail(plan_file, "plan file")
    intent = None if instruction is None else interpret_or_fail(instruction, world)
    report = validate_plan(text, world, intent)
    if not report.valid:
        _err.print(report.to_text(), markup=False)
        raise _fail("plan refused by the validator")
    plan = read_plan(text).plan
    _execute(world, plan, intent, faults, seed, out, quick, figures)


def mission_cmd(
    instruction: Annotated[
        str | None,
        typer.Argument(help='Instruction, e.g. "Inspect all fish nets" (default: the '
                       "scenario's own instruction, else that one)."),
    ] = None,
    scenario: ScenarioOpt = None,
    fault: FaultOpt = None,
    seed: SeedOpt = 0,
    out: OutOpt = None,
    quick: QuickOpt = False,
    figures: FiguresOpt = True,
    time_limit: Annotated[
        float, typer.Option("--time-limit", min=0.01, help="Planner time limit (s).")
    ] = 10.0,
) -> None:
    """Instruction to inspected nets: interpret, plan (exact, offline), validate, simulate,
    write the run folder, figures and report."""
    from aquachat.planning.interpret import describe_intent

    world = _load_world(scenario)
    faults = _faults(fault, world)
    if instruction is None:
        instruction = world.instruction or "Inspect all fish nets."
    intent = interpret_or_fail(instruction, world)
    planned, report = plan_or_fail(world, intent, time_limit)
    _out.print(f"[bold]{world.id}[/]: {describe_intent(intent, world)}", markup=True)
    print_plan(planned.plan, report)
    _execute(world, planned.plan, intent, faults, seed, out, quick, figures)
