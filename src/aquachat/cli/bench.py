"""``aquachat bench control``, ``bench cases`` and ``bench interpret``: the experiments."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

__all__ = ["app", "cases", "control", "experiments", "fleet", "interpret", "planner", "run"]

app = typer.Typer(no_args_is_help=True)


def _parse_weights(text: str | None) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        w = tuple(float(x) for x in text.replace(" ", "").split(","))
    except ValueError as exc:
        raise typer.BadParameter(
            f"--weights must be 6 comma-separated numbers, got {text!r}"
        ) from exc
    if len(w) != 6 or any(not (x >= 0.0) or x == float("inf") for x in w):
        raise typer.BadParameter(
            f"--weights must be 6 finite numbers >= 0 (X,Y,Z,K,M,N), got {text!r}"
        )
    return w


@app.command("control")
def control(
    json_out: Annotated[bool, typer.Option("--json", help="Print the table as JSON.")] = False,
    out: Annotated[
        Path | None, typer.Option("--out", help="Directory for the PNG figures.")
    ] = None,
    weights: Annotated[
        str | None,
        typer.Option("--weights", help="Allocator row weights X,Y,Z,K,M,N for the main rows."),
    ] = None,
    duration: Annotated[
        float | None,
        typer.Option("--duration", help="Simulated seconds (default: the whole helix, ~754 s)."),
    ] = None,
    tradeoff: Annotated[
        bool,
        typer.Option("--tradeoff/--no-tradeoff", help="Add F2,4,5 position-/yaw-priority rows."),
    ] = True,
    robust: Annotated[
        bool,
        typer.Option("--robust", help="Add rows with model mismatch (+30 %) and a gusty current."),
    ] = False,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the --robust rows' gusts.")] = 0,
    conditions: Annotated[
        str,
        typer.Option("--conditions", help="ideal (true state, still water, exact model) or "
                     "realistic (sensors + navigation filter, 0.3 m/s current with gusts, "
                     "+-30 % model error, tilt-safe allocation; median and worst over seeds)."),
    ] = "ideal",
    seeds: Annotated[
        int, typer.Option("--seeds", min=1, help="Number of seeds (0..N-1) of --conditions "
                          "realistic.")
    ] = 5,
) -> None:
    """Helix tracking under Normal, F2, F2,5, F2,4,5 vs the paper's Table "average_errors"."""
    from aquachat.bench.control import AXES, GOALS, run_control_bench

    w = _parse_weights(weights)
    if duration is not None and not duration > 0:
        raise typer.BadParameter(f"--duration must be > 0, got {duration!r}")
    if conditions not in ("ideal", "realistic"):
        raise typer.BadParameter(f"--conditions must be ideal or realistic, got {conditions!r}")
    if conditions == "realistic":
        from aquachat.cli.bench_realistic import realistic_control

        realistic_control(w, duration, seeds, tradeoff, json_out)
        return
    bench = run_control_bench(w, duration=duration, tradeoff=tradeoff, robust=robust, seed=seed)
    figures: list[str] = []
    if out is not None:
        from aquachat.viz.control import save_control_figures

        main = {k: v for k, v in bench.results.items() if k in ("Normal", "F2", "F2,5", "F2,4,5")}
        figures = [str(p) for p in save_control_figures(main, out)]
        trade = {k: v for k, v in bench.results.items() if k.startswith("F2,4,5")}
        if len(trade) > 1:
            from aquachat.viz.control import plot_errors

            figures.append(str(plot_errors(trade, Path(out) / "tracking_errors_f245_tradeoff.png")))
    if json_out:
        d = bench.as_dict()
        d["figures"] = figures
        typer.echo(json.dumps(d, indent=2))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title="Mean absolute tracking error on the helix: ours (paper)")
    table.add_column("condition", no_wrap=True)
    for a in AXES:
        table.add_column(f"{a} [{'rad' if a == 'yaw' else 'm'}]", justify="right", no_wrap=True)
    table.add_column("standoff [m]", justify="right")
    table.add_column("view [rad]", justify="right")
    for name, row in bench.rows.items():
        paper = row.paper
        cells = []
        for a in AXES:
            p = f" ({paper[a]:.3f})" if paper is not None else ""
            cells.append(f"{row.errors[a]:.4f}{p}")
        table.add_row(name, *cells, f"{row.standoff_error:.3f}", f"{row.view_error:.3f}")
    console = Console(width=max(Console().width, 130))
    console.print(table)
    goal = ", ".join(f"{a} <= {v}" for a, v in GOALS.items())
    console.print(f"goal for Normal, F2, F2,5: {goal}")
    for name in ("Normal", "F2", "F2,5"):
        if name in bench.rows:
            ok = bench.rows[name].meets_goal()
            console.print(f"  {name}: {'meets' if ok else 'MISSES'} the goal")
    s = bench.settings
    console.print(
        f"simulated {s['simulated_s']:.1f} s per row at {s['control_rate_hz']:.0f} Hz control; "
        f"weights {s['weights']}"
    )
    console.print(
        "standoff = mean |distance to the net centre - 3 m|; view = mean angle between the heading "
        "and the direction to the net centre from the actual position"
    )
    for f in figures:
        console.print(f"figure: {f}")


@app.command("cases")
def cases(
    case_ids: Annotated[
        list[str] | None,
        typer.Argument(help="Case ids (prompt-1 ... prompt-5, s1 ... s4); default all."),
    ] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print the table as JSON.")] = False,
) -> None:
    """The paper's planning cases (Tables "llm-prompts" and "scenarios") with the offline planner
    (rule interpreter + exact planner), beside the paper's GPT-4o figures."""
    from rich.console import Console
    from rich.table import Table

    from aquachat.bench.cases import PLANNING_CASES, run_planning_cases

    ids = list(case_ids) if case_ids else list(PLANNING_CASES)
    unknown = [c for c in ids if c not in PLANNING_CASES]
    if unknown:
        raise typer.BadParameter(
            f"unknown case id(s) {', '.join(unknown)}; known: {', '.join(PLANNING_CASES)}"
        )
    runs = run_planning_cases(case_ids=ids)
    if json_out:
        rows = [{**r.to_dict(), "paper": PLANNING_CASES[r.case_id].paper} for r in runs]
        typer.echo(json.dumps(rows, indent=2))
        raise typer.Exit(0 if all(r.successes == r.runs for r in runs) else 1)
    table = Table(title="CASES.md planning cases: offline planner (paper, GPT-4o)")
    for col in ("case", "instruction", "valid & correct", "time (ms)", "paper"):
        table.add_column(col, overflow="fold")
    for r in runs:
        case = PLANNING_CASES[r.case_id]
        paper = case.paper
        if "CLP_PSR" in paper:
            psr = " / ".join(f"{k} {paper[k + '_PSR']}" for k in ("CLP", "HAP", "MAS"))
            secs = " / ".join(f"{k} {paper[k + '_s']}" for k in ("CLP", "HAP", "MAS"))
            ref = f"PSR {psr} %; time {secs} s"
        else:
            ref = "valid: " + ", ".join(k for k in ("CLP", "HAP", "MAS") if paper.get(k)) or "-"
        verdict = f"{r.psr:.0f} %" + ("" if not r.problems else f" ({r.problems[0]})")
        table.add_row(r.case_id, case.instruction, verdict, f"{1000 * r.mean_time_s:.1f}", ref)
    Console(highlight=False, soft_wrap=True).print(table)
    raise typer.Exit(0 if all(r.successes == r.runs for r in runs) else 1)


@app.command("planner")
def planner(
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON record per instance "
                        "and objective: id, rovs, cages, stations, objective, value, "
                        "lower_bound, gap, time_s, optimal, optimal_at (optimal at the nominal "
                        "standoff).")] = False,
    objective: Annotated[
        list[str] | None,
        typer.Option("--objective", help="makespan, distance or energy (repeat for several); "
                     "default makespan (the planner's default) and distance (the paper's)."),
    ] = None,
    seeds: Annotated[int, typer.Option("--seeds", min=0, help="Random 3x6x2 and 2x7x2 worlds "
                                       "per size.")] = 3,
    large: Annotated[bool, typer.Option("--large/--no-large", help="Include the 10x50x4 "
                                        "world.")] = True,
    large_seed: Annotated[int, typer.Option("--large-seed", min=0, help="Seed of the 10x50x4 "
                                            "world.")] = 2026,
    time_limit: Annotated[float, typer.Option("--time-limit", min=0.01, help="Planner time "
                                              "limit per instance (s).")] = 10.0,
) -> None:
    """The exact planner on the CASES.md cases and random worlds: value, proven lower bound,
    gap and time per instance and objective ("optimal" means optimal at the nominal
    standoff)."""
    from aquachat.bench.planner import planner_instances, planner_records
    from aquachat.planning.exact.objective import DEFAULT_OBJECTIVE, OBJECTIVES

    objectives = list(objective) if objective else [DEFAULT_OBJECTIVE, "distance"]
    bad = [o for o in objectives if o not in OBJECTIVES]
    if bad:
        raise typer.BadParameter(f"unknown objective(s) {', '.join(bad)}; known: "
                                 f"{', '.join(OBJECTIVES)}")
    rows = planner_records(planner_instances(seeds, large, large_seed), objectives, time_limit)
    if json_out:  # a JSON array, one instance per line
        typer.echo("[\n" + ",\n".join(json.dumps(r) for r in rows) + "\n]")
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title="exact planner: value, lower bound, gap (optimal: at the nominal "
                  "standoff)")
    for col in ("id", "rovs x cages x stations", "objective", "value", "lower bound", "gap %",
                "time s", "optimal", "method"):
        table.add_column(col)
    for r in rows:
        table.add_row(str(r["id"]), f"{r['rovs']} x {r['cages']} x {r['stations']}",
                      str(r["objective"]), f"{r['value']:.3f} {r['unit']}",
                      f"{r['lower_bound']:.3f}", f"{100 * float(r['gap']):.2f}",  # type: ignore[arg-type]
                      f"{r['time_s']:.3f}", "yes" if r["optimal"] else "no", str(r["method"]))
    Console(highlight=False, soft_wrap=True).print(table)


@app.command("fleet")
def fleet(
    rovs: Annotated[str, typer.Option("--rovs", help="Fleet sizes, comma-separated.")] = "2,6,20",
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON record per fleet "
                        "size: rovs, realtime_factor, compile_s, wall_s, sim_s, success, ...")
                        ] = False,
    quick: Annotated[bool, typer.Option("--quick", help="Shortened helices (5x less simulated "
                                        "time).")] = False,
    compile_: Annotated[bool, typer.Option("--compile/--no-compile", help="Measure the compile "
                        "time in two fresh interpreters (cold cache vs warm).")] = True,
) -> None:
    """Mission speed with N ROVs (one cage each) flown with the exact plan: real-time factor
    of the warm timed loop, compile time measured apart."""
    from aquachat.bench.fleet import fleet_records

    try:
        sizes = [int(s) for s in rovs.split(",") if s.strip()]
    except ValueError:
        raise typer.BadParameter(f"--rovs {rovs!r}: give integers, e.g. 2,6,20") from None
    if not sizes or min(sizes) < 1:
        raise typer.BadParameter(f"--rovs {rovs!r}: give fleet sizes >= 1")
    rows = fleet_records(sizes, quick=quick, measure_compile=compile_)
    if json_out:
        typer.echo("[\n" + ",\n".join(json.dumps(r) for r in rows) + "\n]")
        return
    for r in rows:
        comp = "n/a" if r["compile_s"] is None else f"{r['compile_s']:.1f} s"
        sep = "n/a" if r["min_separation_m"] is None else f"{r['min_separation_m']:.2f} m"
        typer.echo(f"{r['rovs']:>3} ROVs  {r['realtime_factor']:7.1f}x real time  sim "
                   f"{r['sim_s']:.0f} s  wall {r['wall_s']:.2f} s  cpu {r['cpu_s']:.2f} s  "
                   f"compile {comp}  success {r['success']}  min separation {sep}")


@app.command("interpret")
def interpret(
    json_out: Annotated[bool, typer.Option("--json", help="Print the figures as JSON.")] = False,
    corpus: Annotated[
        Path | None,
        typer.Option("--corpus", help="Corpus folder or YAML file (default: the repository's "
                     "tests/data/interpret_corpus)."),
    ] = None,
) -> None:
    """The rule interpreter on the paraphrase corpus: precision, recall and every misreading.

    Exit 1 when anything is misread."""
    from aquachat.bench.interpret import CorpusError, load_corpus, run_interpret_corpus

    try:
        res = run_interpret_corpus(load_corpus(corpus))
    except CorpusError as err:
        typer.echo(f"error: {err}", err=True)
        raise typer.Exit(2) from None
    if json_out:
        typer.echo(json.dumps(res.summary()))
        raise typer.Exit(1 if res.misread else 0)
    s = res.summary()
    typer.echo(f"n {s['n']}  read {s['read']}  refused {s['refused']}  misread {s['misread']}  "
               f"precision {s['precision']:.4f}  recall {s['recall']:.4f}  "
               f"({1000 * res.seconds:.0f} ms)")
    for o in res.misreadings:
        typer.echo(f"MISREAD {o.case.where} [{o.case.world}] {o.case.text!r}")
        for d in o.differences:
            typer.echo(f"    {d}")
    for o in res.missed:
        typer.echo(f"refused {o.case.where} [{o.case.world}] {o.case.text!r}: {o.reason}")
    raise typer.Exit(1 if res.misread else 0)


def _split(text: str | None) -> list[str]:
    return [x.strip() for x in (text or "").split(",") if x.strip()]


@app.command("experiments")
def experiments(
    json_out: Annotated[bool, typer.Option("--json", help="Print the registry as JSON.")] = False,
) -> None:
    """The registered experiments (``bench run ID``): id, paper table, cases."""
    from aquachat.bench.experiments import EXPERIMENTS

    if json_out:
        typer.echo(json.dumps([
            {"id": e.id, "title": e.title, "source": e.source, "approaches": list(e.approaches),
             "cases": [{"id": c.id, "world": c.world_id, "instruction": c.instruction,
                        "correct": c.checker.description} for c in e.cases]}
            for e in EXPERIMENTS.values()], indent=2))
        return
    for e in EXPERIMENTS.values():
        typer.echo(f"{e.id:<20} {len(e.cases):>2} cases  paper table: {e.source:<15} {e.title}")


@app.command("run")
def run(
    experiment: Annotated[str, typer.Argument(help="Experiment id (aquachat bench experiments).")],
    approach: Annotated[
        str | None, typer.Option("--approach", help="Approach(es), comma-separated "
                                 "(exact, auto, clp, hap, mas, llm+exact; control).")] = None,
    llm: Annotated[
        str | None, typer.Option("--llm", help="Model spec(s), comma-separated: openai:M, "
                                 "local[:PATH], replay:FILE or replay:DIR "
                                 "(DIR/<case>_<approach>.jsonl).")] = None,
    runs: Annotated[int, typer.Option("--runs", min=1, help="Runs per case (paper: 20).")] = 1,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of run 0 (run k: seed+k).")] = 0,
    out: Annotated[
        Path | None, typer.Option("--out", help="Sweep folder (default runs/experiments/ID); "
                                  "rows already there are kept and skipped.")] = None,
    executor: Annotated[
        str, typer.Option("--executor", help="pool (local processes), ray, or serial.")] = "pool",
    workers: Annotated[
        int | None, typer.Option("--workers", min=1, help="Processes / local Ray CPUs.")] = None,
    address: Annotated[
        str | None, typer.Option("--address", help="Ray cluster address (default: a local "
                                 "instance).")] = None,
    cases: Annotated[
        str | None, typer.Option("--cases", help="Only these case ids, comma-separated.")] = None,
    execute: Annotated[
        bool, typer.Option("--execute/--no-execute", help="Fly valid plans (EXESR).")] = True,
    quick: Annotated[
        bool, typer.Option("--quick", help="Fly shortened helices (MissionConfig.quick()).")
    ] = False,
    rounds: Annotated[
        int | None, typer.Option("--rounds", min=1, help="HAP/MAS round limit.")] = None,
    repair: Annotated[
        int | None, typer.Option("--repair", min=0, help="Repair rounds (CLP, MAS, LLM+exact).")
    ] = None,
    max_tokens: Annotated[
        int | None, typer.Option("--max-tokens", min=1, help="Reply token cap.")] = None,
    temperature: Annotated[
        float | None, typer.Option("--temperature", min=0.0, help="Model temperature.")] = None,
    control_duration: Annotated[
        float | None, typer.Option("--control-duration", min=0.1,
                                   help="Simulated s of each control case (default: whole "
                                   "helix).")] = None,
    llm_timeout: Annotated[
        float, typer.Option("--llm-timeout", min=1.0, help="Per-request model timeout, s.")
    ] = 120.0,
    json_out: Annotated[bool, typer.Option("--json", help="Print the summaries as JSON.")] = False,
) -> None:
    """Run an experiment sweep: one recorded row per (case, approach, model, run, seed);
    results.md (beside the paper's figures), results.csv and success.png in the folder, over
    every row it holds.

    Exit 0 when the sweep finished; 1 when an accepted plan failed the validator (never
    expected); 2 for bad options; 3 when a job crashed (the others are recorded)."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    from aquachat.bench.experiments import get_experiment, plan_jobs, run_sweep
    from aquachat.bench.experiments.records import ROWS_FILE, read_rows
    from aquachat.bench.experiments.report import summarize, to_markdown, write_outputs

    try:
        exp = get_experiment(experiment)
        jobs = plan_jobs(exp, _split(approach) or None, _split(llm), runs=runs, seed=seed,
                         cases=_split(cases) or None, execute=execute, quick=quick,
                         rounds=rounds, repair=repair, max_tokens=max_tokens,
                         temperature=temperature, control_duration_s=control_duration,
                         llm_timeout_s=llm_timeout)
    except (KeyError, ValueError) as err:
        typer.echo(f"error: {err.args[0] if err.args else err}", err=True)
        raise typer.Exit(2) from None
    folder = out if out is not None else Path("runs") / "experiments" / exp.id
    console = Console(stderr=True)
    with Progress("[progress.description]{task.description}", BarColumn(),
                  MofNCompleteColumn(), TimeElapsedColumn(), console=console,
                  transient=True) as bar:
        task = bar.add_task(exp.id, total=len(jobs))

        def advance(done: int, total: int, row: dict) -> None:
            bar.update(task, completed=done, description=f"{exp.id} {row['case']} "
                       f"{row['approach']}")

        try:
            res = run_sweep(jobs, folder, executor=executor, workers=workers, address=address,
                            progress=advance)
        except ValueError as err:
            typer.echo(f"error: {err}", err=True)
            raise typer.Exit(2) from None
    recorded = read_rows(folder / ROWS_FILE)  # the folder's table: earlier sweeps' rows too
    files = write_outputs(recorded, folder)
    summaries = summarize(recorded)
    if json_out:
        typer.echo(json.dumps([s.to_dict() for s in summaries], indent=2))
    else:
        typer.echo(to_markdown(summaries))
        typer.echo(f"{res.ran} row(s) run, {res.skipped} already recorded, {res.total} in all; "
                   f"rows: {folder / 'rows.jsonl'}")
        for f in files:
            typer.echo(f"wrote {f}")
    for key, message in res.crashed.items():
        typer.echo(f"error: job {key} crashed (not recorded; rerun to retry): {message}",
                   err=True)
    if res.crashed:
        raise typer.Exit(3)
    raise typer.Exit(1 if any(s.invalid_through for s in summaries) else 0)
