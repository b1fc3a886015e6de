"""Figures of experiment sweeps (matplotlib, Agg; PNG). No pyplot global state.

:func:`plot_success_rates` draws, per case, one bar group per (approach, model): PSR as a
solid bar, EXESR as a hatched bar beside it, and the paper's PSR for the same approach as a
black tick when the paper reports one. It reads plain mappings (the ``to_dict()`` of
``aquachat.bench.experiments.report.CaseSummary``), never runs anything.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from aquachat.viz._style import THRUSTER_COLORS as _COLORS
from aquachat.viz._style import save_png as _save

__all__ = ["plot_success_rates"]


def _label(s: Mapping[str, Any]) -> str:
    llm = s.get("llm")
    return f"{s['approach']} ({llm})" if llm else str(s["approach"])


def plot_success_rates(
    summaries: Sequence[Mapping[str, Any]],
    path: str | Path,
    *,
    paper_psr: Mapping[str, Mapping[str, float]] | None = None,
    title: str = "Planning and execution success",
) -> Path:
    """Grouped bars of PSR and EXESR (percent) per case and (approach, model).

    Parameters
    ----------
    summaries : sequence of mapping
        Keys ``case``, ``approach``, ``llm``, ``psr_pct``, ``exesr_pct`` (None: not executed).
    path : path
        PNG file written.
    paper_psr : mapping case -> approach -> percent, optional
        The paper's PSR, drawn as ticks over the matching bars.
    title : str

    Returns
    -------
    Path
    """
    cases = list(dict.fromkeys(str(s["case"]) for s in summaries))
    series = list(dict.fromkeys(_label(s) for s in summaries))
    by = {(str(s["case"]), _label(s)): s for s in summaries}
    fig = Figure(figsize=(max(6.0, 1.4 * len(cases) * max(1, len(series)) ** 0.5), 4.2))
    ax = fig.add_subplot(1, 1, 1)
    width = 0.8 / max(1, len(series))
    paper_labelled = False
    for k, name in enumerate(series):
        colour = _COLORS[k % len(_COLORS)]
        for i, case in enumerate(cases):
            s = by.get((case, name))
            if s is None:
                continue
            x = i - 0.4 + (k + 0.5) * width
            ax.bar(x - width / 4, float(s["psr_pct"]), width / 2, color=colour,
                   label=f"{name} PSR" if i == 0 else None)
            if s.get("exesr_pct") is not None:
                ax.bar(x + width / 4, float(s["exesr_pct"]), width / 2, color="white",
                       edgecolor=colour, hatch="//", label=f"{name} EXESR" if i == 0 else None)
            paper = (paper_psr or {}).get(case, {}).get(str(s["approach"]))
            if paper is not None:
                ax.plot([x - width / 2, x + width / 2], [paper, paper], color="black", lw=2,
                        label=None if paper_labelled else "paper PSR (GPT-4o)")
                paper_labelled = True
    ax.set_xticks(range(len(cases)), cases)
    ax.set_ylim(0, 105)
    ax.set_ylabel("success rate [%]")
    ax.set_title(title)
    ax.grid(axis="y", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return _save(fig, Path(path))
