"""Rows -> tables: per (case, approach, model) figures beside the paper's, as Markdown and CSV.

The paper's numbers live in ``bench/data/paper_figures.json``, keyed by the paper's table
(``llm-prompts``, ``scenarios``, ``average_errors``), each with its ``source`` line; an
experiment's ``source`` names the table its rows are set beside.
"""

from __future__ import annotations

import csv
import io
import json
import statistics
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from aquachat.bench.experiments.registry import get_experiment

__all__ = [
    "CaseSummary",
    "paper_figures",
    "paper_cell",
    "paper_psr",
    "summarize",
    "to_csv",
    "to_markdown",
    "write_outputs",
]


@lru_cache(maxsize=1)
def paper_figures() -> dict[str, Any]:
    """The paper's figures (``bench/data/paper_figures.json``)."""
    text = resources.files("aquachat.bench").joinpath("data", "paper_figures.json").read_text(
        encoding="utf-8")
    return json.loads(text)  # type: ignore[no-any-return]


@dataclass(frozen=True)
class CaseSummary:
    """Figures of one (experiment, case, approach, model) over its runs.

    Percentages are over all runs (a run that errored counts as a failure); times in s;
    distances gaps in percent of the exact planner's plan; ``None`` where nothing was measured.
    """

    experiment: str
    case: str
    approach: str
    llm: str | None
    runs: int
    errors: int
    psr_pct: float
    exesr_pct: float | None
    executed: int
    time_median_s: float
    time_iqr_s: float
    time_min_s: float
    time_max_s: float
    calls_mean: float
    tokens_mean: float
    gap_distance_pct: float | None
    gap_makespan_pct: float | None
    bound_gap_pct: float | None
    proven_optimal: int
    refused: int
    invalid_through: int
    detection_delay_median_s: float | None
    coverage_lost_mean: float | None
    control: dict[str, float] | None
    paper: str

    def to_dict(self) -> dict[str, Any]:
        """JSON/CSV-ready (``control`` flattened by :func:`to_csv`)."""
        return asdict(self)


def _mean(xs: Sequence[float]) -> float | None:
    return statistics.fmean(xs) if xs else None


def _quartiles(xs: Sequence[float]) -> tuple[float, float]:
    if len(xs) < 2:
        return (xs[0], xs[0]) if xs else (0.0, 0.0)
    q = statistics.quantiles(xs, n=4, method="inclusive")
    return q[0], q[2]


def paper_cell(source: str, case: str, approach: str) -> str:
    """The paper's figures for a case, as a short text: the approach's own when the paper ran
    it (``PSR 60, EXESR 60, 3.1 s``), else all of the paper's approaches; ``-`` for none."""
    table = paper_figures().get(source)
    if source == "average_errors":
        case = case.removesuffix(" realistic")  # the paper's row of the same fault condition
    if not isinstance(table, dict) or case not in table.get("cases", {}):
        return "-"
    entry = table["cases"][case]
    if source == "average_errors":
        return ", ".join(f"{a} {entry[a]:.3f}" for a in ("x", "y", "z", "yaw"))

    def one(fig: Mapping[str, Any]) -> str:
        if "valid" in fig:
            return "valid" if fig["valid"] else "invalid"
        return f"PSR {fig['psr']}, EXESR {fig['exesr']}, {fig['time_s']} s"

    if approach in entry:
        return one(entry[approach])
    return "; ".join(f"{a.upper()} {one(f)}" for a, f in entry.items())


def _order(experiment: str, case: str, approach: str, llm: str | None) -> tuple[int, int, str,
                                                                                 str]:
    """Sort key: registry order of the experiment and of its cases, then approach and model."""
    from aquachat.bench.experiments.registry import EXPERIMENTS

    ids = list(EXPERIMENTS)
    exp_rank = ids.index(experiment) if experiment in ids else len(ids)
    cases = [c.id for c in EXPERIMENTS[experiment].cases] if experiment in EXPERIMENTS else []
    case_rank = cases.index(case) if case in cases else len(cases)
    return exp_rank, case_rank, approach, llm or ""


def summarize(rows: Iterable[Mapping[str, Any]]) -> list[CaseSummary]:
    """Group rows by (experiment, case, approach, model), in registry order, and sum them up."""
    groups: dict[tuple[str, str, str, str | None], list[Mapping[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["experiment"], r["case"], r["approach"], r.get("llm")), []).append(r)
    out = []
    for (exp, case, approach, llm), rs in sorted(groups.items(), key=lambda kv: _order(*kv[0])):
        n = len(rs)
        times = sorted(float(r.get("plan_time_s") or 0.0) for r in rs)
        q1, q3 = _quartiles(times)
        executed = [r for r in rs if r.get("executed")]
        gaps_d = [r["gap_distance_pct"] for r in rs if r.get("gap_distance_pct") is not None]
        gaps_m = [r["gap_makespan_pct"] for r in rs if r.get("gap_makespan_pct") is not None]
        delays = [r["detection_delay_s"] for r in rs if r.get("detection_delay_s") is not None]
        lost = [r["coverage_lost"] for r in executed if r.get("coverage_lost") is not None]
        controls = [r["control"] for r in rs if r.get("control")]
        control = None
        if controls:
            control = {a: statistics.fmean(c[a] for c in controls)
                       for a in ("x", "y", "z", "yaw", "standoff_m", "view_rad")}
        out.append(CaseSummary(
            experiment=exp, case=case, approach=approach, llm=llm, runs=n,
            errors=sum(1 for r in rs if r.get("error")),
            psr_pct=100.0 * sum(1 for r in rs if r.get("psr")) / n,
            exesr_pct=(100.0 * sum(1 for r in rs if r.get("exesr")) / n) if executed else None,
            executed=len(executed),
            time_median_s=statistics.median(times), time_iqr_s=q3 - q1,
            time_min_s=times[0], time_max_s=times[-1],
            calls_mean=statistics.fmean(float(r.get("calls") or 0) for r in rs),
            tokens_mean=statistics.fmean(float((r.get("prompt_tokens") or 0)
                                               + (r.get("completion_tokens") or 0)) for r in rs),
            gap_distance_pct=_mean(gaps_d), gap_makespan_pct=_mean(gaps_m),
            bound_gap_pct=_mean([r["bound_gap_pct"] for r in rs
                                 if r.get("bound_gap_pct") is not None]),
            proven_optimal=sum(1 for r in rs if r.get("optimal")),
            refused=sum(1 for r in rs if r.get("refused")),
            invalid_through=sum(1 for r in rs if r.get("invalid_through")),
            detection_delay_median_s=statistics.median(delays) if delays else None,
            coverage_lost_mean=_mean(lost), control=control,
            paper=paper_cell(get_experiment(exp).source, case, approach),
        ))
    return out


def _fmt(value: float | None, digits: int = 1, unit: str = "") -> str:
    return "-" if value is None else f"{value:.{digits}f}{unit}"


def _sig(value: float | None) -> str:
    return "-" if value is None else f"{value:.3g}"


def _md_row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"


def to_markdown(summaries: Sequence[CaseSummary]) -> str:
    """A Markdown table per experiment, our figures beside the paper's (last column)."""
    blocks = []
    for exp_id in dict.fromkeys(s.experiment for s in summaries):
        exp = get_experiment(exp_id)
        rows = [s for s in summaries if s.experiment == exp_id]
        source = paper_figures().get(exp.source, {}).get("source", "ours (no paper figure)")
        lines = [f"**{exp.id}**: {exp.title}. Paper: {source}.", ""]
        if exp.source == "average_errors":
            head = ["case", "runs", "x (m)", "y (m)", "z (m)", "yaw (rad)", "standoff (m)",
                    "meets", "paper x, y, z, yaw"]
            lines += [_md_row(head), _md_row(["---"] * len(head))]
            for s in rows:
                c = s.control or {}
                lines.append(_md_row([
                    s.case, str(s.runs), *(_sig(c.get(a)) for a in ("x", "y", "z", "yaw")),
                    _sig(c.get("standoff_m")), f"{s.psr_pct:.0f} %", s.paper]))
        else:
            head = ["case", "approach", "model", "runs", "PSR %", "EXESR %",
                    "plan time median (IQR) s", "calls", "tokens", "gap dist. %",
                    "gap makespan %", "refused", "invalid through"]
            faults = exp.id.startswith("ours-faults")
            scale = exp.id.startswith("ours-scale")
            if faults:
                head += ["detection delay s", "coverage lost"]
            if scale:
                head += ["gap to bound %", "proven optimal (nominal standoff)"]
            head.append("paper")
            lines += [_md_row(head), _md_row(["---"] * len(head))]
            for s in rows:
                cells = [s.case, s.approach, s.llm or "-", str(s.runs), f"{s.psr_pct:.0f}",
                         _fmt(s.exesr_pct, 0),
                         f"{s.time_median_s:.3g} ({s.time_iqr_s:.2g})",
                         f"{s.calls_mean:.1f}", f"{s.tokens_mean:.0f}",
                         _fmt(s.gap_distance_pct, 1), _fmt(s.gap_makespan_pct, 1),
                         str(s.refused), str(s.invalid_through)]
                if faults:
                    cells += [_fmt(s.detection_delay_median_s, 2),
                              _fmt(s.coverage_lost_mean, 2)]
                if scale:
                    cells += [_fmt(s.bound_gap_pct, 1), f"{s.proven_optimal}/{s.runs}"]
                cells.append(s.paper)
                lines.append(_md_row(cells))
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks) + "\n"


def to_csv(summaries: Sequence[CaseSummary]) -> str:
    """One CSV line per summary (``control`` flattened to ``control_x`` ...)."""
    buf = io.StringIO()
    dicts = []
    for s in summaries:
        d = s.to_dict()
        control = d.pop("control") or {}
        d.update({f"control_{k}": v for k, v in control.items()})
        dicts.append(d)
    names = list(dict.fromkeys(k for d in dicts for k in d))
    writer = csv.DictWriter(buf, fieldnames=names, lineterminator="\n")
    writer.writeheader()
    writer.writerows(dicts)
    return buf.getvalue()


def paper_psr(source: str) -> dict[str, dict[str, float]]:
    """The paper's PSR per case and approach for a table (``scenarios``: valid = 100, invalid
    = 0); empty for a table without one."""
    table = paper_figures().get(source)
    if not isinstance(table, dict) or source == "average_errors":
        return {}
    out: dict[str, dict[str, float]] = {}
    for case, entry in table.get("cases", {}).items():
        out[case] = {a: float(f["psr"]) if "psr" in f else (100.0 if f["valid"] else 0.0)
                     for a, f in entry.items()}
    return out


def write_outputs(rows: Sequence[Mapping[str, Any]], folder: str | Path,
                  *, plot: bool = True) -> list[Path]:
    """Write ``results.md``, ``results.csv`` and (``plot``, planning experiments only)
    ``success.png`` for the rows into ``folder``; returns the files written."""
    target = Path(folder)
    target.mkdir(parents=True, exist_ok=True)
    summaries = summarize(rows)
    written = [target / "results.md", target / "results.csv"]
    written[0].write_text(to_markdown(summaries), encoding="utf-8")
    written[1].write_text(to_csv(summaries), encoding="utf-8")
    planning = [s for s in summaries if s.control is None]
    if plot and planning:
        from aquachat.viz.experiments import plot_success_rates

        sources = {get_experiment(s.experiment).source for s in planning}
        figures: dict[str, dict[str, float]] = {}
        for src in sources:
            figures.update(paper_psr(src))
        written.append(plot_success_rates([s.to_dict() for s in planning],
                                          target / "success.png", paper_psr=figures,
                                          title=", ".join(dict.fromkeys(
                                              s.experiment for s in planning))))
    return written
