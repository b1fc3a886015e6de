"""Figures of experiment sweeps (matplotlib, Agg; PNG). No pyplot global state.

:func:`plot_success_rates` draws, per case, one bar group per (approach, model): PSR as a
solid bar, EXESR as a hatched bar beside it, and the paper's PSR of each of its approaches
(CLP, HAP, MAS with GPT-4o) as black markers over the case. It reads plain mappings (the
``to_dict()`` of ``aquachat.bench.experiments.report.CaseSummary``), never runs anything.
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
        The paper's PSR, drawn as one black marker per approach over each case.
    title : str

    Returns
    -------
    Path
    """
    cases = list(dict.fromkeys(str(s["case"]) for s in summaries))
    series = list(dict.fromkeys(_label(s) for s in summaries))
    by = {(str(s["case"]), _label(s)): s for s in summaries}
    fig = Figure(figsize=(max(7.5, 2.5 + 1.4 * len(cases) * max(1, len(series)) ** 0.5), 4.2))
    ax = fig.add_subplot(1, 1, 1)
    width = 0.8 / max(1, len(series))
    for k, name in enumerate(series):
        colour = _COLORS[k % len(_COLORS)]
        labelled: set[str] = set()
        for i, case in enumerate(cases):
            s = by.get((case, name))
            if s is None:
                continue
            x = i - 0.4 + (k + 0.5) * width
            ax.bar(x - width / 4, float(s["psr_pct"]), width / 2, color=colour,
                   label=None if "psr" in labelled else f"{name} PSR")
            labelled.add("psr")
            if s.get("exesr_pct") is not None:
                ax.bar(x + width / 4, float(s["exesr_pct"]), width / 2, color="white",
                       edgecolor=colour, hatch="//",
                       label=None if "exesr" in labelled else f"{name} EXESR")
                labelled.add("exesr")
    markers = ("v", "s", "D", "^", "o")
    paper_labels: set[str] = set()
    for i, case in enumerate(cases):
        figures = (paper_psr or {}).get(case, {})
        for j, (approach, value) in enumerate(figures.items()):
            label = f"paper {approach.upper()} PSR"
            ax.scatter(i - 0.3 + 0.6 * (j + 0.5) / len(figures), value,
                       marker=markers[j % len(markers)], color="black", s=28, zorder=3,
                       label=None if label in paper_labels else label)
            paper_labels.add(label)
    ax.set_xticks(range(len(cases)), cases)
    ax.set_ylim(0, 105)
    ax.set_ylabel("success rate [%]")
    ax.set_title(title)
    ax.grid(axis="y", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    return _save(fig, Path(path))
