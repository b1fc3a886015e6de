"""``aquachat bench control --conditions realistic``: the table printer (the command is in
:mod:`aquachat.cli.bench`)."""

from __future__ import annotations

import json
from collections.abc import Sequence

import typer

__all__ = ["realistic_control"]


def realistic_control(
    weights: Sequence[float] | None,
    duration: float | None,
    seeds: int,
    tradeoff: bool,
    json_out: bool,
) -> None:
    """Run :func:`aquachat.bench.control.run_realistic_bench` over seeds ``0..seeds-1`` and
    print its JSON or a table (median, worst in brackets)."""
    from aquachat.bench.control import AXES, GOALS, TILT_GOAL, run_realistic_bench

    bench = run_realistic_bench(
        tuple(range(seeds)), weights=weights, duration=duration, tradeoff=tradeoff,
        untilted=("F2,5",),
    )
    if json_out:
        typer.echo(json.dumps(bench.as_dict(), indent=2))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(
        title=f"Realistic conditions, mean absolute error of the true state: median (worst) "
        f"over {seeds} seed(s)"
    )
    table.add_column("condition", no_wrap=True)
    for a in AXES:
        table.add_column(f"{a} [{'rad' if a == 'yaw' else 'm'}]", justify="right", no_wrap=True)
    table.add_column("max |pitch| [rad]", justify="right")
    table.add_column("max |roll| [rad]", justify="right")
    table.add_column("governor delay [s]", justify="right")
    table.add_column("goal", justify="center")
    for name, row in bench.rows.items():
        med, worst = row.median, row.worst
        cells = [f"{med[a]:.4f} ({worst[a]:.4f})" for a in AXES]
        cells += [f"{med[k]:.3f} ({worst[k]:.3f})" for k in ("max_abs_pitch", "max_abs_roll")]
        cells.append(f"{med['governor_delay_s']:.0f} ({worst['governor_delay_s']:.0f})")
        verdict = "meets" if row.meets_goal() else "MISSES"
        if row.diverged:
            verdict += f", {len(row.diverged)} capsized"
        table.add_row(name, *cells, verdict)
    console = Console(width=max(Console().width, 150))
    console.print(table)
    goal = ", ".join(f"{a} <= {v}" for a, v in GOALS.items())
    console.print(
        f"goal: Normal, F2, F2,5 {goal} (every seed); F2,4,5 |pitch|, |roll| <= {TILT_GOAL} rad"
    )
    s = bench.settings
    console.print(
        f"{s['simulated_s']:.1f} s per run; plant +-{100 * float(s['model_error_fraction']):.0f} "
        f"% on every parameter; water {s['water']}; tilt limit {s['tilt_limit_rad']} rad; "
        f"controller on the navigation filter's estimate, {s['control']}"
    )
