"""One-page mission report of a run folder: ``RUN_DIR/report.html`` (and ``report.md``).

The page is a single self-contained HTML file: inline CSS, no scripts, the PNG figures of
``RUN_DIR/figures/`` **embedded as base64** ``data:`` URIs (so the file can be mailed or moved on
its own); only the interactive 3-D view ``figures/trajectories_3d.html`` is *linked* (relative
link, it embeds plotly.js itself). The Markdown version links the PNGs relatively.

Content: scenario id and version, run status, the instruction (from ``summary.json``, else the
first event carrying an ``instruction`` field, else the scenario's own), the plan as a table per
ROV (with the plan-level battery after each action), the validation result, the summary metrics
(success, per ROV cages inspected, station docked, coverage, energy, distance, tracking errors,
clearance), the plan-level vs physical battery comparison when the summary holds one, the events
timeline (faults injected/detected, replans, ...), the figures, and a list of what is missing
(no summary yet, an interrupted run, no RRT* path events, an ROV without time series).

Every string that comes from the run (instruction, ids, event fields, error messages) is
HTML-escaped (:func:`html.escape`); nothing from the run is inserted raw.

Summary keys read (all optional; :mod:`aquachat.mission.metrics` and the executor's
``mission_summary`` write them): ``success``, ``failure``/``failures``, ``sim_time_s``,
``wall_time_s``, ``min_clearance_m``, ``total_distance_m``, ``total_energy_wh``, ``n_replans``,
``coverage``, ``instruction``, ``validation`` (a ``ValidationReport.to_dict()``), ``intent``
(a ``MissionIntent`` dump), ``final_plan``, ``error``, ``rovs.<ROV>.*`` (``cages_inspected``,
``intended_cages``, ``docked_at``, ``intended_station``, ``coverage``, ``energy_wh``,
``distance_m``, ``tracking.mean_abs``/``tracking.max_abs``, ``min_clearance_m``,
``final_soc_pct``, ``battery_end_pct``), and the battery comparison as
``battery_comparison.<ROV>`` or ``rovs.<ROV>.battery_comparison``
(a ``BatteryComparison.to_dict()``).
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aquachat.mission.records import RunRecord, read_run
from aquachat.viz.mission import FIGURES_DIR, INDEX_FILE, PATH_EVENTS, write_mission_figures

__all__ = [
    "FIGURE_ORDER",
    "HIGHLIGHT_EVENTS",
    "ReportContent",
    "gather_report",
    "report_html",
    "report_markdown",
    "write_report",
    "write_report_markdown",
]

HIGHLIGHT_EVENTS: frozenset[str] = frozenset({
    "fault", "fault_injected", "fault_detected", "replan", "replan_failed", "collision",
    "battery_depleted", "battery_below_plan", "aborted", "blocked_path", "arrival_timeout",
    "time_limit", "diverged",
})
"""Event kinds highlighted in the timeline (faults, replans, failures)."""

FIGURE_ORDER: tuple[str, ...] = ("trajectories_3d", "thrust_", "errors_", "navigation_",
                                 "rrt")
"""Order of the figures on the page (file-name prefixes)."""

_MAX_EVENTS = 400
_MAX_FIELD_CHARS = 160


# ------------------------------------------------------------------------------- gathering
@dataclass(frozen=True)
class ReportContent:
    """Everything the report shows, gathered from a run folder (no formatting).

    Attributes
    ----------
    record : RunRecord
    instruction : str or None
    instruction_source : str
        Where the instruction came from (``summary.json``, ``events.jsonl``, ``scenario``).
    validation : dict or None
        ``ValidationReport.to_dict()`` plus ``"text"`` (the paper's diagnostic text) and
        ``"source"`` (``summary.json`` or ``re-validated ...``).
    plan_battery : dict
        ROV -> plan-level battery after each action (percent), from the rollout; absent ROVs
        could not be rolled out.
    figures : dict
        File name -> path of the PNG/HTML figures found in ``figures/``.
    skipped_figures : dict
        File name -> reason, from ``figures/index.json``.
    missing : tuple of str
        Human-readable notes on what the run folder lacks.
    """

    record: RunRecord
    instruction: str | None
    instruction_source: str
    validation: dict[str, Any] | None
    plan_battery: dict[str, list[float]]
    figures: dict[str, Path]
    skipped_figures: dict[str, str]
    missing: tuple[str, ...] = field(default=())


def _find_instruction(record: RunRecord) -> tuple[str | None, str]:
    s = record.summary or {}
    if isinstance(s.get("instruction"), str):
        return s["instruction"], "summary.json"
    for e in record.events:
        if isinstance(e.get("instruction"), str):
            return e["instruction"], f"events.jsonl ({e.get('kind')})"
    if record.scenario.instruction:
        return record.scenario.instruction, "scenario"
    return None, ""


def _validation(record: RunRecord, instruction: str | None) -> dict[str, Any] | None:
    from aquachat.planning.intent import MissionIntent
    from aquachat.planning.validator import validate_plan

    s = record.summary or {}
    v = s.get("validation")
    if isinstance(v, Mapping):
        return {**v, "source": "summary.json"}
    intent = None
    source = "re-validated by the report: intent inspect every cage (no instruction known)"
    if isinstance(s.get("intent"), Mapping):
        try:
            intent = MissionIntent.model_validate(s["intent"])
            source = "re-validated by the report with the intent of summary.json"
        except ValueError:
            intent = None
    if intent is None and instruction:
        try:
            from aquachat.planning.interpret import interpret

            intent = interpret(instruction, record.scenario)
            source = "re-validated by the report with the intent read from the instruction"
        except ValueError as err:
            source = (f"re-validated by the report: intent inspect every cage (the instruction "
                      f"could not be interpreted: {err})")
    try:
        rep = validate_plan(record.plan, record.scenario, intent)
    except (ValueError, TypeError) as err:
        return {"valid": None, "text": f"could not validate: {err}", "source": source}
    return {**rep.to_dict(), "text": rep.to_text(), "source": source}


def _plan_battery(record: RunRecord) -> dict[str, list[float]]:
    from aquachat.planning.rollout import rollout

    out: dict[str, list[float]] = {}
    try:
        plan = record.plan_object()
    except ValueError:
        return out
    for rov, rp in plan.items():
        if rov not in record.scenario.rov_by_id:
            continue
        try:
            ro = rollout(record.scenario, rov, rp)
        except (ValueError, KeyError):
            continue
        out[rov] = [s.battery for s in ro.steps]
    return out


def _figures(run_dir: Path) -> tuple[dict[str, Path], dict[str, str]]:
    d = run_dir / FIGURES_DIR
    found: dict[str, Path] = {}
    skipped: dict[str, str] = {}
    if not d.is_dir():
        return found, skipped
    for p in sorted(d.iterdir()):
        if p.suffix in (".png", ".html") and p.is_file():
            found[p.name] = p
    idx = d / INDEX_FILE
    if idx.is_file():
        try:
            doc = json.loads(idx.read_text(encoding="utf-8"))
            if isinstance(doc.get("skipped"), Mapping):
                skipped = {str(k): str(v) for k, v in doc["skipped"].items()}
        except (json.JSONDecodeError, AttributeError):
            skipped = {INDEX_FILE: "figures/index.json is not valid JSON"}
    return found, skipped


def gather_report(run_dir: str | os.PathLike[str]) -> ReportContent:
    """Read a run folder and collect what the report shows (see :class:`ReportContent`)."""
    d = Path(run_dir)
    record = read_run(d)
    instruction, src = _find_instruction(record)
    figures, skipped = _figures(d)
    missing: list[str] = []
    s = record.summary
    if s is None:
        missing.append("summary.json is missing: no metrics")
    elif not record.complete:
        err = s.get("error")
        why = ""
        if isinstance(err, Mapping):
            why = f" ({err.get('type')}: {err.get('message')})"
        missing.append("the run is incomplete (summary.json says complete: false)" + why
                       + ": no final metrics; figures and events cover the run so far")
    if record.events_truncated:
        missing.append("the last line of events.jsonl was torn (run killed while writing it)")
    if not record.events:
        missing.append("no events recorded")
    have = set(record.rov_ids)
    for rov in record.scenario.rov_ids:
        if rov in record.plan and (rov not in have or not record.parts(rov)):
            missing.append(f"no time series for {rov}")
    if not any(e.get("kind") in PATH_EVENTS for e in record.events):
        kinds = " or ".join(f"'{k}'" for k in PATH_EVENTS)
        missing.append(f"no RRT* path events ({kinds}) in events.jsonl")
    if not figures:
        missing.append("no figures in figures/")
    for name, reason in skipped.items():
        missing.append(f"figure {name} not drawn: {reason}")
    if s is not None and record.complete and not _battery_comparisons(s):
        missing.append("no plan-level vs physical battery comparison in summary.json")
    return ReportContent(record, instruction, src, _validation(record, instruction),
                         _plan_battery(record), figures, skipped, tuple(missing))


# ------------------------------------------------------------------------------- formatting
def _num(v: Any, digits: int = 2, unit: str = "") -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int | float):
        f = float(v)
        if not math.isfinite(f):
            return "–"
        s = f"{f:.{digits}f}"
        return f"{s} {unit}".rstrip() if unit else s
    return str(v)


def _battery_comparisons(s: Mapping[str, Any]) -> dict[str, Mapping[str, Any]]:
    out: dict[str, Mapping[str, Any]] = {}
    bc = s.get("battery_comparison")
    if isinstance(bc, Mapping):
        out.update({str(k): v for k, v in bc.items() if isinstance(v, Mapping)})
    elif isinstance(bc, list):
        out.update({str(v.get("rov_id")): v for v in bc if isinstance(v, Mapping)})
    rovs = s.get("rovs")
    if isinstance(rovs, Mapping):
        for rov, entry in rovs.items():
            if isinstance(entry, Mapping) and isinstance(entry.get("battery_comparison"),
                                                         Mapping):
                out.setdefault(str(rov), entry["battery_comparison"])
    return out


def _rounded(v: Any) -> Any:
    if isinstance(v, float):
        return float(f"{v:.4g}") if math.isfinite(v) else v
    if isinstance(v, list):
        return [_rounded(x) for x in v]
    if isinstance(v, dict):
        return {k: _rounded(x) for k, x in v.items()}
    return v


def _event_data(e: Mapping[str, Any]) -> str:
    parts = []
    for k, v in e.items():
        if k in ("t", "rov", "kind"):
            continue
        if isinstance(v, list) and v and isinstance(v[0], list):
            text = f"[{len(v)} points]"
        else:
            text = v if isinstance(v, str) else json.dumps(_rounded(v), default=str)
        if len(text) > _MAX_FIELD_CHARS:
            text = text[: _MAX_FIELD_CHARS - 1] + "…"
        parts.append(f"{k}={text}")
    return ", ".join(parts)


def _fmt_cov(cov: Any) -> str:
    if isinstance(cov, Mapping) and cov:
        return ", ".join(f"{k} {_num(100 * v if isinstance(v, int | float) else v, 0)} %"
                         for k, v in cov.items())
    return "–"


def _tracking(entry: Mapping[str, Any], key: str) -> str:
    tr = entry.get("tracking")
    if not isinstance(tr, Mapping) or not isinstance(tr.get(key), Mapping):
        return "–"
    m = tr[key]
    return (f"x {_num(m.get('x'), 3)} / y {_num(m.get('y'), 3)} / z {_num(m.get('z'), 3)} m, "
            f"yaw {_num(m.get('yaw'), 3)} rad")


def _rov_rows(s: Mapping[str, Any]) -> list[tuple[str, list[tuple[str, str]]]]:
    rovs = s.get("rovs")
    if not isinstance(rovs, Mapping):
        return []
    out = []
    for rov, e in rovs.items():
        if not isinstance(e, Mapping):
            continue
        cages = e.get("cages_inspected")
        intended = e.get("intended_cages")
        rows = [
            ("cages inspected", ", ".join(map(str, cages)) if cages else "none"),
            ("intended cages", ", ".join(map(str, intended)) if intended else "–"),
            ("docked at", str(e.get("docked_at") or "not docked")),
            ("intended station", str(e.get("intended_station") or "–")),
            ("coverage", _fmt_cov(e.get("coverage"))),
            ("image coverage (usable images)", _fmt_cov(e.get("image_coverage"))),
            ("energy", _num(e.get("energy_wh"), 1, "Wh")),
            ("distance", _num(e.get("distance_m"), 1, "m")),
            ("mean |tracking error|", _tracking(e, "mean_abs")),
            ("max |tracking error|", _tracking(e, "max_abs")),
            ("min clearance to a net", _num(e.get("min_clearance_m"), 2, "m")),
            ("battery at the end",
             _num(e.get("final_soc_pct", e.get("battery_end_pct")), 1, "%")),
        ]
        out.append((str(rov), rows))
    return out


def _mission_rows(c: ReportContent) -> list[tuple[str, str]]:
    s = c.record.summary or {}
    fails = s.get("failures") or ([s["failure"]] if s.get("failure") else [])
    rows = [
        ("success", _num(s.get("success")) if "success" in s else "– (no final summary)"),
        ("failure", "; ".join(map(str, fails)) if fails else "–"),
        ("simulated time", _num(s.get("sim_time_s"), 1, "s")),
        ("wall-clock time", _num(s.get("wall_time_s"), 1, "s")),
        ("min clearance to a net", _num(s.get("min_clearance_m"), 2, "m")),
        ("total distance", _num(s.get("total_distance_m"), 1, "m")),
        ("total energy", _num(s.get("total_energy_wh"), 1, "Wh")),
        ("replans", _num(s.get("n_replans"), 0)),
        ("coverage (all ROVs)", _fmt_cov(s.get("coverage"))),
        ("image coverage (all ROVs)", _fmt_cov(s.get("image_coverage"))),
        ("events", str(len(c.record.events))),
    ]
    return rows


def _figure_sort_key(name: str) -> tuple[int, str]:
    for k, prefix in enumerate(FIGURE_ORDER):
        if name.startswith(prefix):
            return k, name
    return len(FIGURE_ORDER), name


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;
margin:1.5em auto;padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.5em;margin-bottom:.2em}h2{font-size:1.15em;border-bottom:1px solid #ccc;
padding-bottom:.15em;margin-top:1.6em}h3{font-size:1em;margin:1em 0 .3em}
table{border-collapse:collapse;margin:.4em 0 .8em;font-size:.9em}
th,td{border:1px solid #ddd;padding:.25em .55em;text-align:left;vertical-align:top}
th{background:#f3f3f3}tr.hl td{background:#fff3e0}
.ok{color:#1b7e2a;font-weight:600}.bad{color:#b3261e;font-weight:600}
.muted{color:#777}pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.85em}
blockquote{margin:.3em 0;padding:.4em .8em;background:#f4f8ff;border-left:4px solid #6a9fe0}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #eee}
figcaption{font-size:.85em;color:#555}ul.missing li{color:#8a5300}
"""


def _e(v: Any) -> str:
    return html.escape(str(v), quote=True)


def _table(header: Sequence[str], rows: Sequence[Sequence[str]],
           highlight: Sequence[bool] | None = None) -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = []
    for k, r in enumerate(rows):
        cls = ' class="hl"' if highlight is not None and highlight[k] else ""
        body.append(f"<tr{cls}>" + "".join(f"<td>{_e(v)}</td>" for v in r) + "</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def _kv_table(rows: Sequence[tuple[str, str]]) -> str:
    return "<table>" + "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>"
                               for k, v in rows) + "</table>"


def _plan_tables(c: ReportContent) -> list[tuple[str, str, list[list[str]]]]:
    """(rov, status line, rows [#, action, plan battery after]) per ROV of plan.json."""
    out = []
    for rov, entry in c.record.plan.items():
        if not isinstance(entry, Mapping):
            continue
        acts = entry.get("Plan")
        acts = acts if isinstance(acts, list) else []
        bat = c.plan_battery.get(str(rov), [])
        rows = [[str(k), str(a), _num(bat[k], 1, "%") if k < len(bat) else "–"]
                for k, a in enumerate(acts)]
        status = "; ".join(f"{k}: {entry[k]}" for k in ("BatteryStatus", "ThrusterStatus")
                           if k in entry)
        out.append((str(rov), status, rows))
    return out


def _events_rows(c: ReportContent) -> tuple[list[list[str]], list[bool], int]:
    ev = list(c.record.events)
    n = len(ev)
    if n > _MAX_EVENTS:  # keep every highlighted event, then the first others
        hl = [e for e in ev if e.get("kind") in HIGHLIGHT_EVENTS]
        rest = [e for e in ev if e.get("kind") not in HIGHLIGHT_EVENTS]
        ev = sorted(hl + rest[: max(0, _MAX_EVENTS - len(hl))],
                    key=lambda e: float(e.get("t", 0.0)))
    rows = [[_num(e.get("t"), 2), str(e.get("rov") or "mission"), str(e.get("kind")),
             _event_data(e)] for e in ev]
    return rows, [e.get("kind") in HIGHLIGHT_EVENTS for e in ev], n - len(ev)


def _battery_rows(bc: Mapping[str, Any]) -> list[list[str]]:
    rows = [["start", "", _num(bc.get("start_plan_pct"), 1), _num(bc.get("start_physical_pct"),
                                                               1), ""]]
    for cp in bc.get("checkpoints") or []:
        if not isinstance(cp, Mapping):
            continue
        rows.append([f"{cp.get('index')}: {cp.get('kind')} {cp.get('target')}",
                     _num(cp.get("t_s"), 1), _num(cp.get("plan_pct"), 1),
                     _num(cp.get("physical_pct"), 1), _num(cp.get("difference_pct"), 1)])
    return rows


def report_html(content: ReportContent, *, embed_images: bool = True) -> str:
    """The report page as HTML text (pure; see the module docstring).

    Parameters
    ----------
    content : ReportContent
        From :func:`gather_report`.
    embed_images : bool
        Embed the PNGs as base64 ``data:`` URIs (default) or link them relatively
        (``figures/<name>``).
    """
    rec = content.record
    sc = rec.scenario
    s = rec.summary or {}
    parts: list[str] = []
    if s.get("complete") is True:
        status = ('<span class="ok">complete</span>' if s.get("success") else
                  '<span class="bad">complete, mission failed</span>')
    elif rec.summary is None:
        status = '<span class="bad">no summary (interrupted run?)</span>'
    else:
        status = '<span class="bad">incomplete (interrupted or still running)</span>'
    parts.append(f"<h1>Mission report: {_e(sc.id)} v{_e(sc.version)}</h1>")
    meta = [f"status: {status}"]
    for k in ("aquachat_version", "started_utc", "finished_utc"):
        if s.get(k):
            meta.append(f"{_e(k.replace('_', ' '))}: {_e(s[k])}")
    parts.append(f"<p>{' · '.join(meta)}</p>")
    if sc.title or sc.description:
        parts.append(f"<p class=\"muted\">{_e(sc.title)}. {_e(sc.description)}</p>")

    parts.append("<h2>Instruction</h2>")
    if content.instruction is not None:
        parts.append(f"<blockquote>{_e(content.instruction)}</blockquote>"
                     f"<p class=\"muted\">from {_e(content.instruction_source)}</p>")
    else:
        parts.append('<p class="muted">no instruction recorded</p>')

    if content.missing:
        parts.append("<h2>Missing or incomplete</h2><ul class=\"missing\">"
                     + "".join(f"<li>{_e(m)}</li>" for m in content.missing) + "</ul>")

    parts.append("<h2>Plan</h2>")
    tables = _plan_tables(content)
    if not tables:
        parts.append('<p class="muted">plan.json holds no ROV plans</p>')
    for rov, st, rows in tables:
        parts.append(f"<h3>{_e(rov)}</h3>")
        if st:
            parts.append(f"<p class=\"muted\">{_e(st)}</p>")
        parts.append(_table(["#", "action", "plan battery after"], rows) if rows
                     else '<p class="muted">no actions</p>')
    fp = s.get("final_plan")
    if isinstance(fp, Mapping) and fp != rec.plan:
        parts.append("<h3>Executed plan (after replans)</h3>")
        for rov, entry in fp.items():
            acts = entry.get("Plan", []) if isinstance(entry, Mapping) else []
            parts.append(f"<p><b>{_e(rov)}</b></p>"
                         + _table(["#", "action"], [[str(k), str(a)]
                                                    for k, a in enumerate(acts)]))

    parts.append("<h2>Validation</h2>")
    v = content.validation
    if v is None:
        parts.append('<p class="muted">no validation result</p>')
    else:
        ok = v.get("valid")
        cls, word = (("ok", "VALID") if ok else ("bad", "NOT valid")) if ok is not None else (
            "bad", "unknown")
        parts.append(f"<p>plan: <span class=\"{cls}\">{word}</span> "
                     f"<span class=\"muted\">({_e(v.get('source', ''))})</span></p>")
        if v.get("text"):
            parts.append(f"<pre>{_e(v['text'])}</pre>")

    parts.append("<h2>Results</h2>")
    if rec.summary is None:
        parts.append('<p class="bad">no summary.json: no results</p>')
    else:
        parts.append(_kv_table(_mission_rows(content)))
        for rov, rows in _rov_rows(s):
            parts.append(f"<h3>{_e(rov)}</h3>" + _kv_table(rows))
        if isinstance(s.get("error"), Mapping):
            parts.append(f"<p class=\"bad\">error: {_e(s['error'].get('type'))}: "
                         f"{_e(s['error'].get('message'))}</p>")

    bcs = _battery_comparisons(s)
    if bcs:
        parts.append("<h2>Battery: plan-level vs physical</h2>")
        for rov, bc in bcs.items():
            parts.append(f"<h3>{_e(rov)} <span class=\"muted\">(max |difference| "
                         f"{_e(_num(bc.get('max_abs_difference_pct'), 1, '%'))})</span></h3>")
            parts.append(_table(["action", "t [s]", "plan [%]", "physical [%]",
                                 "physical - plan [%]"], _battery_rows(bc)))

    parts.append("<h2>Events</h2>")
    rows, hl, dropped = _events_rows(content)
    if rows:
        parts.append('<p class="muted">highlighted: faults, replans and failures</p>')
        parts.append(_table(["t [s]", "ROV", "kind", "data"], rows, hl))
        if dropped:
            parts.append(f"<p class=\"muted\">{dropped} routine events not shown</p>")
    else:
        parts.append('<p class="muted">no events</p>')

    parts.append("<h2>Figures</h2>")
    pngs = sorted((n for n in content.figures if n.endswith(".png")), key=_figure_sort_key)
    if "trajectories_3d.html" in content.figures:
        parts.append(f"<p><a href=\"{FIGURES_DIR}/trajectories_3d.html\">interactive 3-D "
                     "trajectories (opens offline)</a></p>")
    if not pngs:
        parts.append('<p class="muted">no figures</p>')
    for name in pngs:
        path = content.figures[name]
        if embed_images:
            src = "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")
        else:
            src = f"{FIGURES_DIR}/{name}"
        parts.append(f"<figure><img src=\"{_e(src)}\" alt=\"{_e(name)}\">"
                     f"<figcaption>{_e(name)}</figcaption></figure>")

    title = f"aquachat report: {sc.id}"
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{_e(title)}</title><style>{_CSS}</style></head><body>\n"
            + "\n".join(parts) + "\n</body></html>\n")


def _md(v: Any) -> str:
    """Text safe for a Markdown table cell: HTML-escaped, pipes and newlines neutralised."""
    return html.escape(str(v), quote=False).replace("|", "\\|").replace("\n", " ")


def _md_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    out = ["| " + " | ".join(_md(h) for h in header) + " |",
           "|" + "---|" * len(header)]
    out += ["| " + " | ".join(_md(v) for v in r) + " |" for r in rows]
    return out + [""]


def report_markdown(content: ReportContent) -> str:
    """The report as Markdown (for terminals); figures are linked relatively."""
    rec = content.record
    sc = rec.scenario
    s = rec.summary or {}
    status = ("complete" if rec.complete else
              "no summary (interrupted run?)" if rec.summary is None else "incomplete")
    lines = [f"# Mission report: {_md(sc.id)} v{sc.version}", "", f"Status: {status}", ""]
    lines += ["## Instruction", ""]
    lines += [f"> {_md(content.instruction)}" if content.instruction is not None
              else "(no instruction recorded)", ""]
    if content.missing:
        lines += ["## Missing or incomplete", ""] + [f"- {_md(m)}" for m in content.missing]
        lines.append("")
    lines += ["## Plan", ""]
    for rov, st, rows in _plan_tables(content):
        lines += [f"### {_md(rov)}", ""] + ([_md(st), ""] if st else [])
        lines += _md_table(["#", "action", "plan battery after"], rows)
    v = content.validation
    lines += ["## Validation", ""]
    if v is not None:
        word = {True: "VALID", False: "NOT valid"}.get(v.get("valid"), "unknown")
        lines += [f"Plan: **{word}** ({_md(v.get('source', ''))})", ""]
        if v.get("text"):
            lines += ["```", str(v["text"]).replace("```", "'''"), "```", ""]
    lines += ["## Results", ""]
    if rec.summary is None:
        lines += ["No summary.json: no results.", ""]
    else:
        lines += _md_table(["", ""], _mission_rows(content))
        for rov, rows in _rov_rows(s):
            lines += [f"### {_md(rov)}", ""] + _md_table(["", ""], rows)
    for rov, bc in _battery_comparisons(s).items():
        lines += [f"## Battery {_md(rov)}: plan-level vs physical", ""]
        lines += _md_table(["action", "t [s]", "plan [%]", "physical [%]", "diff [%]"],
                           _battery_rows(bc))
    rows, _, dropped = _events_rows(content)
    lines += ["## Events", ""] + (_md_table(["t [s]", "ROV", "kind", "data"], rows)
                                  if rows else ["(no events)", ""])
    if dropped:
        lines += [f"{dropped} routine events not shown.", ""]
    lines += ["## Figures", ""]
    for name in sorted(content.figures, key=_figure_sort_key):
        lines.append(f"- [{_md(name)}]({FIGURES_DIR}/{name})")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------- writing
def _prepare(run_dir: Path, make_figures: bool) -> ReportContent:
    if make_figures and not (run_dir / FIGURES_DIR / INDEX_FILE).exists():
        read_run(run_dir)  # clear error for a non-run folder before writing anything
        write_mission_figures(run_dir)
    return gather_report(run_dir)


def write_report(
    run_dir: str | os.PathLike[str], *, make_figures: bool = True, embed_images: bool = True
) -> Path:
    """Write ``run_dir/report.html`` (one self-contained page) and return its path.

    Parameters
    ----------
    run_dir : path
        A run folder (complete or interrupted).
    make_figures : bool
        Write the figures first (:func:`aquachat.viz.mission.write_mission_figures`) when
        ``figures/index.json`` does not exist yet.
    embed_images : bool
        Embed the PNGs as base64 (default) instead of linking ``figures/*.png``.
    """
    d = Path(run_dir)
    content = _prepare(d, make_figures)
    out = d / "report.html"
    out.write_text(report_html(content, embed_images=embed_images), encoding="utf-8")
    return out


def write_report_markdown(
    run_dir: str | os.PathLike[str], *, make_figures: bool = True
) -> Path:
    """Write ``run_dir/report.md`` (figures linked relatively) and return its path."""
    d = Path(run_dir)
    content = _prepare(d, make_figures)
    out = d / "report.md"
    out.write_text(report_markdown(content), encoding="utf-8")
    return out
