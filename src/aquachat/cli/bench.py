"""``aquachat bench control``, ``bench cases`` and ``bench interpret``: the experiments."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

__all__ = ["app", "cases", "control", "interpret"]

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
) -> None:
    """Helix tracking under Normal, F2, F2,5, F2,4,5 vs the paper's Table "average_errors"."""
    from aquachat.bench.control import AXES, GOALS, run_control_bench

    w = _parse_weights(weights)
    if duration is not None and not duration > 0:
        raise typer.BadParameter(f"--duration must be > 0, got {duration!r}")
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
