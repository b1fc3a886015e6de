"""What the console page shows, as plain JSON-ready data: pure functions of the world, the plan,
the validator's report and the run record (no FastAPI, no state).

3-D views are lists of plotly.js trace dicts (scenario frame: x east, y north, z up, m) that the
page hands to ``Plotly.react``; every label that goes into a trace is a world id (ids are
pattern-checked by the scenario schema) passed through :func:`plot_label`, because plotly.js
renders a subset of HTML in trace text. Everything else a user or a model wrote reaches the page
as JSON strings that the page sets with ``textContent``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from aquachat.approaches.base import PlanResult
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan, format_action
from aquachat.planning.rollout import Rollout, rollout
from aquachat.planning.validator import Finding, ValidationReport
from aquachat.world.models import Cage, Scenario

__all__ = [
    "HELIX_PITCH_M",
    "ROV_COLORS",
    "finding_view",
    "plan_result_view",
    "plan_rows",
    "plan_traces",
    "plot_label",
    "report_view",
    "rov_color",
    "scenario_traces",
    "scenario_view",
    "scene_layout",
    "trajectory_traces",
]

ROV_COLORS: tuple[str, ...] = ("#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
                               "#e377c2")
"""ROV colours in world order (ROV1 red, ROV2 blue, as the paper's Fig. "plan_3d" and
:mod:`aquachat.viz` draw them)."""

HELIX_PITCH_M: float = 1.0
"""Vertical distance per turn of the schematic helix drawn for ``inspect_net`` in the plan
view, m (the executor's helix pitch is a mission setting; the plan view only shows where)."""

_LABEL_CHARS = re.compile(r"[^A-Za-z0-9_.\- ]")


def plot_label(text: str, max_len: int = 40) -> str:
    """``text`` reduced to letters, digits, ``_ . -`` and spaces (at most ``max_len``), safe as
    plotly.js trace text, which renders a subset of HTML."""
    return _LABEL_CHARS.sub("", str(text))[:max_len]


def rov_color(scenario: Scenario, rov_id: str) -> str:
    """The ROV's colour (world order; grey for an id the world lacks)."""
    if rov_id not in scenario.rov_ids:
        return "#7f7f7f"
    return ROV_COLORS[scenario.rov_ids.index(rov_id) % len(ROV_COLORS)]


# ------------------------------------------------------------------------------------ world
def _cage_lines(cage: Cage, n_theta: int = 37, n_vert: int = 12) -> tuple[list[Any], ...]:
    """Top and bottom rings and vertical lines of a net, None-separated, m."""
    xs: list[Any] = []
    ys: list[Any] = []
    zs: list[Any] = []
    th = np.linspace(0.0, 2.0 * math.pi, n_theta)
    for z in (cage.net_top, cage.net_bottom):
        xs += [*np.round(cage.x + cage.radius * np.cos(th), 3).tolist(), None]
        ys += [*np.round(cage.y + cage.radius * np.sin(th), 3).tolist(), None]
        zs += [*([float(z)] * n_theta), None]
    for a in np.linspace(0.0, 2.0 * math.pi, n_vert, endpoint=False):
        x = round(cage.x + cage.radius * math.cos(a), 3)
        y = round(cage.y + cage.radius * math.sin(a), 3)
        xs += [x, x, None]
        ys += [y, y, None]
        zs += [float(cage.net_top), float(cage.net_bottom), None]
    return xs, ys, zs


def scenario_traces(scenario: Scenario) -> list[dict[str, Any]]:
    """The farm in 3-D: cages (wireframes), docking stations (squares at the surface) and ROVs
    at their start (hover: battery %, failed thrusters, health factors)."""
    traces: list[dict[str, Any]] = []
    for k, cage in enumerate(scenario.cages):
        xs, ys, zs = _cage_lines(cage)
        traces.append({
            "type": "scatter3d", "mode": "lines", "x": xs, "y": ys, "z": zs,
            "line": {"color": "#888888", "width": 2}, "name": "cages" if k == 0 else
            plot_label(cage.id), "legendgroup": "cages", "showlegend": k == 0,
            "hoverinfo": "text", "text": plot_label(cage.id),
        })
    stations = scenario.docking_stations
    traces.append({
        "type": "scatter3d", "mode": "markers+text", "name": "docking stations",
        "x": [s.x for s in stations], "y": [s.y for s in stations], "z": [0.0] * len(stations),
        "text": [plot_label(s.id.replace("docking_station_", "DS")) for s in stations],
        "hovertext": [plot_label(s.id) for s in stations],
        "hoverinfo": "text", "textposition": "top center",
        "marker": {"symbol": "square", "size": 6, "color": "gold",
                   "line": {"color": "black", "width": 1}},
    })
    for rov in scenario.rovs:
        failed = rov.failed_thrusters
        health = " ".join(f"{d:.2g}" for d in rov.health_factors)
        hover = (f"{plot_label(rov.id)}: battery {rov.battery:.0f} percent; failed thrusters "
                 f"{', '.join(map(str, failed)) or 'none'}; health {health}")
        traces.append({
            "type": "scatter3d", "mode": "markers+text", "name": f"{plot_label(rov.id)} start",
            "x": [rov.position[0]], "y": [rov.position[1]], "z": [rov.position[2]],
            "text": [plot_label(rov.id)], "textposition": "bottom center",
            "hovertext": [hover], "hoverinfo": "text", "legendgroup": plot_label(rov.id),
            "marker": {"symbol": "diamond", "size": 6, "color": rov_color(scenario, rov.id),
                       "line": {"color": "black" if not failed else "red", "width": 2}},
        })
    return traces


def scene_layout(scenario: Scenario, title: str) -> dict[str, Any]:
    """A plotly layout for the world's 3-D views: axis titles, the world's extent, equal
    horizontal scale."""
    lo, hi = scenario.bounds()
    span = np.maximum(np.asarray(hi, float) - np.asarray(lo, float), 1e-6)
    horiz = float(max(span[0], span[1]))
    return {
        "title": {"text": plot_label(title, 80), "font": {"size": 13}},
        "margin": {"l": 0, "r": 0, "t": 30, "b": 0},
        "legend": {"x": 0, "y": 1},
        "scene": {
            "xaxis": {"title": {"text": "x (east) [m]"}},
            "yaxis": {"title": {"text": "y (north) [m]"}},
            "zaxis": {"title": {"text": "z (up) [m]"}},
            "aspectmode": "manual",
            "aspectratio": {"x": float(span[0] / horiz), "y": float(span[1] / horiz),
                            "z": float(max(span[2], 0.3 * horiz) / horiz)},
        },
    }


def scenario_view(scenario: Scenario, source: str) -> dict[str, Any]:
    """The world panel: id, title, description, counts, per-ROV state, and the 3-D traces."""
    return {
        "id": scenario.id, "version": scenario.version, "title": scenario.title,
        "description": scenario.description, "source": source,
        "instruction": scenario.instruction or "",
        "cages": [{"id": c.id, "x": c.x, "y": c.y, "diameter": c.diameter,
                   "net_top": c.net_top, "net_bottom": c.net_bottom} for c in scenario.cages],
        "stations": [{"id": s.id, "x": s.x, "y": s.y} for s in scenario.docking_stations],
        "rovs": [{"id": r.id, "position": list(r.position), "battery": r.battery,
                  "failed_thrusters": list(r.failed_thrusters),
                  "health": [float(d) for d in r.health_factors],
                  "color": rov_color(scenario, r.id)} for r in scenario.rovs],
        "traces": scenario_traces(scenario),
        "layout": scene_layout(scenario, f"{scenario.id}: the farm"),
    }


# ------------------------------------------------------------------------------------- plan
def _helix_points(cage: Cage, start: Sequence[float], z_from: float, z_to: float
                  ) -> list[list[float]]:
    """A schematic helix around ``cage`` from ``z_from`` to ``z_to`` at the radius of ``start``
    (its polar angle first), :data:`HELIX_PITCH_M` per turn, m."""
    dx, dy = float(start[0]) - cage.x, float(start[1]) - cage.y
    radius = math.hypot(dx, dy) or cage.radius
    theta0 = math.atan2(dy, dx)
    turns = max(1.0, abs(z_to - z_from) / HELIX_PITCH_M)
    n = int(24 * turns) + 1
    s = np.linspace(0.0, 1.0, n)
    th = theta0 + 2.0 * math.pi * turns * s
    xs = cage.x + radius * np.cos(th)
    ys = cage.y + radius * np.sin(th)
    zs = z_from + (z_to - z_from) * s
    return np.round(np.column_stack([xs, ys, zs]), 3).tolist()


def _rollout_or_none(scenario: Scenario, rov_id: str, rov_plan: RovPlan,
                     intent: MissionIntent | None) -> Rollout | None:
    if rov_id not in scenario.rov_by_id:
        return None
    start = intent.start_battery(scenario, rov_id) if intent is not None else None
    return rollout(scenario, rov_id, rov_plan, start)


def plan_traces(plan: Plan, scenario: Scenario, intent: MissionIntent | None = None
                ) -> list[dict[str, Any]]:
    """The plan per ROV in 3-D over the farm: straight legs of ``move_to`` (the plan level; the
    executor flies RRT* paths) and a schematic helix per ``inspect_net``. One ``"<ROV> plan"``
    line trace per ROV of the world that has actions (ROVs the world lacks are not drawn)."""
    traces = scenario_traces(scenario)
    for rov_id, rov_plan in plan.items():
        ro = _rollout_or_none(scenario, rov_id, rov_plan, intent)
        if ro is None or not rov_plan.actions:
            continue
        points: list[list[float]] = [list(ro.start_position)]
        for step, action in zip(ro.steps, rov_plan.actions, strict=True):
            if isinstance(action, InspectNet) and action.target in scenario.cage_by_id \
                    and step.helix_start_z is not None:
                here = points[-1]
                points.append([here[0], here[1], step.helix_start_z])
                points.extend(_helix_points(scenario.cage_by_id[action.target], here,
                                            step.helix_start_z, step.position[2]))
            else:
                points.append([float(v) for v in step.position])
        xyz = np.asarray(points, dtype=float)
        label = plot_label(rov_id)
        traces.append({
            "type": "scatter3d", "mode": "lines", "name": f"{label} plan",
            "x": xyz[:, 0].tolist(), "y": xyz[:, 1].tolist(), "z": xyz[:, 2].tolist(),
            "line": {"color": rov_color(scenario, rov_id), "width": 5},
            "legendgroup": label, "hoverinfo": "name",
        })
    return traces


def plan_rows(plan: Plan, scenario: Scenario, intent: MissionIntent | None = None
              ) -> list[dict[str, Any]]:
    """The plan as table rows: ROV, action index, call string, target, where (point or helix
    direction), plan-level battery on arrival (percent, None for an ROV the world lacks)."""
    rows: list[dict[str, Any]] = []
    for rov_id, rov_plan in plan.items():
        ro = _rollout_or_none(scenario, rov_id, rov_plan, intent)
        for i, action in enumerate(rov_plan.actions):
            if isinstance(action, MoveTo):
                where = f"({action.x:g}, {action.y:g}, {action.z:g})"
            else:
                where = action.direction
            battery = ro.steps[i].battery_on_arrival if ro is not None else None
            rows.append({"rov": rov_id, "index": i, "kind": action.kind,
                         "target": action.target, "where": where,
                         "call": format_action(action),
                         "battery": None if battery is None else round(float(battery), 2),
                         "recharged": bool(ro.steps[i].recharged) if ro is not None else False})
    return rows


# -------------------------------------------------------------------------------- findings
def finding_view(finding: Finding) -> dict[str, Any]:
    """One finding: its paper-format line (``Error: ...``), the line with rule, action,
    measured value and limit, and the ROV and action index it points at."""
    return {**finding.to_dict(), "line": finding.to_line(), "detail": finding.to_line(True)}


def report_view(report: ValidationReport) -> dict[str, Any]:
    """The validator's verdict in the paper's format (Fig. "ValidationOutput"), as blocks: per
    ROV ``Evaluating ROV1...``, its findings, ``ROV1 plan is VALID.``/``NOT valid!`` and the final
    battery; then mission-level findings. ``text`` is :meth:`ValidationReport.to_text`."""
    blocks: list[dict[str, Any]] = []
    for rov, rr in report.per_rov.items():
        blocks.append({
            "rov": rov, "valid": rr.valid,
            "header": f"Evaluating {rov}...",
            "findings": [finding_view(f) for f in rr.findings],
            "verdict": f"{rov} plan is VALID." if rr.valid else f"{rov} plan is NOT valid!",
            "final_battery": (f"Final Battery: {rr.final_battery:.2f}%"
                              if rr.valid and rr.final_battery is not None else ""),
        })
    mission = report.mission_findings
    if mission:
        bad = any(f.is_error for f in mission)
        blocks.append({
            "rov": None, "valid": not bad, "header": "Evaluating mission...",
            "findings": [finding_view(f) for f in mission],
            "verdict": "Mission plan is NOT valid!" if bad else "", "final_battery": "",
        })
    return {"valid": report.valid, "blocks": blocks, "text": report.to_text(),
            "n_errors": len(report.errors)}


def plan_result_view(result: PlanResult, scenario: Scenario) -> dict[str, Any]:
    """A proposal for the page: verdict, the paper's JSON, table rows, 3-D traces, the report's
    blocks, and what the approach did (who read the instruction, calls, tokens, rounds, notes)."""
    plan = result.plan
    view: dict[str, Any] = {
        "approach": result.approach, "read_by": result.read_by, "llm": result.llm,
        "calls": result.calls, "prompt_tokens": result.prompt_tokens,
        "completion_tokens": result.completion_tokens, "rounds": result.rounds,
        "wall_time_s": round(result.wall_time_s, 3), "fallback": result.fallback,
        "accepted": result.accepted, "valid": result.valid, "notes": list(result.notes),
        "plan_json": None if plan is None else plan.to_paper_json(),
        "rows": [] if plan is None else plan_rows(plan, scenario, result.intent),
        "traces": scenario_traces(scenario) if plan is None
        else plan_traces(plan, scenario, result.intent),
        "layout": scene_layout(scenario, f"{scenario.id}: plan ({result.approach})"),
        "report": None if result.report is None else report_view(result.report),
    }
    if result.exact is not None:
        ex = result.exact
        view["exact"] = {"total_distance_m": round(ex.total_distance_m, 3),
                         "lower_bound_m": round(ex.lower_bound_m, 3),
                         "gap": ex.gap, "optimal": ex.optimal,
                         "objective": ex.objective, "unit": ex.objective_unit,
                         "objective_value": round(ex.objective_value, 3),
                         "objective_gap": ex.objective_gap,
                         "optimal_at": ex.optimal_at}
    return view


# ---------------------------------------------------------------------------------- mission
def trajectory_traces(scenario: Scenario, series: Mapping[str, Mapping[str, Any]],
                      max_points: int = 1500) -> list[dict[str, Any]]:
    """Executed trajectories over the farm: one line per ROV from its recorded ``x, y, z``
    columns (evenly thinned to at most ``max_points`` samples, first and last kept)."""
    traces = scenario_traces(scenario)
    for rov_id, ts in series.items():
        if not all(c in ts for c in ("t", "x", "y", "z")) or len(ts["t"]) == 0:
            continue
        n = len(ts["t"])
        idx = np.unique(np.linspace(0, n - 1, min(n, max_points)).round().astype(int))
        label = plot_label(rov_id)
        traces.append({
            "type": "scatter3d", "mode": "lines", "name": f"{label} flown",
            "x": np.round(np.asarray(ts["x"])[idx], 3).tolist(),
            "y": np.round(np.asarray(ts["y"])[idx], 3).tolist(),
            "z": np.round(np.asarray(ts["z"])[idx], 3).tolist(),
            "customdata": np.round(np.asarray(ts["t"])[idx], 2).tolist(),
            "hovertemplate": f"{label} t=%{{customdata}} s<extra></extra>",
            "line": {"color": rov_color(scenario, rov_id), "width": 4},
        })
    return traces
