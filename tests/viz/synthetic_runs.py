"""A synthetic run folder for the figure and report tests (two ROVs, ROV2 with thrusters 2 and 5
failed), written with the real RunRecorder. Imported directly: tests/viz is on sys.path."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from aquachat.mission.records import COLUMN_SCHEMA, DEFAULT_COLUMNS, RunRecorder
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan
from aquachat.world import builtin_scenario

__all__ = ["PLAN", "PNG_MAGIC", "ROUTE", "SCENARIO", "make_run"]


SCENARIO = builtin_scenario("paper-final")
PLAN = Plan({
    "ROV1": RovPlan((
        MoveTo("cage_5", -23.0, -20.0, 0.0), InspectNet("cage_5", "top-to-bottom"),
        MoveTo("docking_station_1", 10.0, 0.0, 0.0),
    )),
    "ROV2": RovPlan((
        MoveTo("cage_2", 23.0, 20.0, 0.0), InspectNet("cage_2", "top-to-bottom"),
        MoveTo("docking_station_2", 25.0, 25.0, 0.0),
    )),
})
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
ROUTE = {
    "ROV1": [(2.0, 4.0, -1.0), (-23.0, -20.0, 0.0), (-23.0, -20.0, -5.0), (10.0, 0.0, 0.0)],
    "ROV2": [(25.0, 10.0, -2.0), (23.0, 20.0, 0.0), (23.0, 20.0, -5.0), (25.0, 25.0, 0.0)],
}


def _rows(rov: str, n: int, rng: np.random.Generator, failed: tuple[int, ...],
          dt: float = 0.5) -> dict[str, Any]:
    """Kinematic rows along ROUTE[rov]: piecewise-linear positions, small tracking errors,
    thrust with failed thrusters exactly 0."""
    t = dt * np.arange(n)
    way = np.array(ROUTE[rov])
    s = np.linspace(0.0, len(way) - 1.0, n)
    k = np.minimum(s.astype(int), len(way) - 2)
    f = (s - k)[:, None]
    ref = way[k] * (1 - f) + way[k + 1] * f
    err = 0.05 * rng.normal(size=(n, 3))
    pos = ref - err
    yaw = np.linspace(0.0, 2.0, n)
    eyaw = 0.02 * rng.normal(size=n)
    cols: dict[str, Any] = {c: np.zeros(n) for c in DEFAULT_COLUMNS}
    cols.update(t=t, x=pos[:, 0], y=pos[:, 1], z=pos[:, 2], yaw=yaw,
                ref_x=ref[:, 0], ref_y=ref[:, 1], ref_z=ref[:, 2], ref_yaw=yaw + eyaw,
                err_x=err[:, 0], err_y=err[:, 1], err_z=err[:, 2], err_yaw=eyaw)
    for i in range(1, 7):
        healthy = i not in failed
        cmd = 8.0 * np.sin(0.05 * t + i) + rng.normal(size=n) if healthy else np.zeros(n)
        cols[f"thrust_cmd_{i}"] = cmd
        cols[f"thrust_{i}"] = 0.95 * cmd
        cols[f"health_true_{i}"] = np.full(n, 1.0 if healthy else 0.0)
        cols[f"health_est_{i}"] = np.full(n, 1.0 if healthy else 0.0)
    cols["battery_pct"] = np.linspace(100.0, 70.0, n)
    cols["action_index"] = np.minimum(k, 2).astype(np.int64)
    cols["phase"] = np.array(["transit", "inspect", "dock"], dtype=object)[np.minimum(k, 2)]
    assert set(cols) == set(COLUMN_SCHEMA)
    return cols


def make_run(
    run_dir: Path,
    *,
    n: int = 300,
    complete: bool = True,
    path_events: bool = True,
    instruction: str = "Inspect all fish nets.",
    rovs_with_data: tuple[str, ...] = ("ROV1", "ROV2"),
    summary_extra: dict[str, Any] | None = None,
    chunk_rows: int = 128,
) -> Path:
    """A synthetic run folder written with RunRecorder (used by the report tests too)."""
    rng = np.random.default_rng(7)
    rec = RunRecorder(run_dir, SCENARIO, PLAN, chunk_rows=chunk_rows)
    rec.event(0.0, None, "mission_start", instruction=instruction)
    for rov in rovs_with_data:
        failed = SCENARIO.rov_by_id[rov].failed_thrusters
        rec.append(rov, **_rows(rov, n, rng, failed))
    for rov in ("ROV1", "ROV2"):
        rec.event(0.0, rov, "action_start", index=0, action="move_to")
        if path_events:
            w = np.array(ROUTE[rov][:2])
            mid = w.mean(axis=0) + np.array([1.5, -2.0, -1.0])
            # the brief's kind for ROV1, the executor's ("path", with target) for ROV2
            kind, extra = (("path_planned", {"action_index": 0}) if rov == "ROV1"
                           else ("path", {"target": "cage_2"}))
            rec.event(0.0, rov, kind, **extra,
                      raw=[w[0].tolist(), mid.tolist(), w[1].tolist()],
                      shortened=[w[0].tolist(), w[1].tolist()])
    rec.event(40.0, "ROV1", "fault_injected", thruster=3, health=0.0)
    rec.event(41.2, "ROV1", "fault_detected", thruster=3, health_estimate=0.0)
    rec.event(41.5, None, "replan", reason="fault_detected")
    rec.event(140.0, "ROV1", "docked", station="docking_station_1")
    if not complete:
        rec.flush()
        rec.abort(KeyboardInterrupt("stopped"))
        return run_dir
    summary: dict[str, Any] = {
        "success": True,
        "instruction": instruction,
        "min_clearance_m": 2.4,
        "sim_time_s": 0.5 * (n - 1),
        "total_energy_wh": 12.5,
        "rovs": {
            "ROV1": {"cages_inspected": ["cage_5"], "docked_at": "docking_station_1",
                     "energy_wh": 6.0, "distance_m": 80.0, "coverage": {"cage_5": 0.97},
                     "tracking": {"mean_abs": {"x": 0.04, "y": 0.04, "z": 0.04, "yaw": 0.016},
                                  "max_abs": {"x": 0.2, "y": 0.2, "z": 0.2, "yaw": 0.07}}},
            "ROV2": {"cages_inspected": ["cage_2"], "docked_at": "docking_station_2",
                     "energy_wh": 6.5, "distance_m": 40.0},
        },
    }
    summary.update(summary_extra or {})
    rec.close(summary)
    return run_dir
