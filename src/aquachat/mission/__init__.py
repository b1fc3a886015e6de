"""aquachat.mission: multi-ROV mission execution (the paper's Plan Execution Layer).

* :mod:`~aquachat.mission.executor` -- :func:`run_mission`: all ROVs of a validated plan on one
  simulated clock (RRT* paths, helices, docking), detection-driven allocation, replanning.
* :mod:`~aquachat.mission.config` -- :class:`MissionConfig`, the settings of a run.
* :mod:`~aquachat.mission.replan` -- the replanner interface and the exact-planner default.
* :mod:`~aquachat.mission.faults` -- fault specs and the ``ROV2:T2@120s`` grammar.
* :mod:`~aquachat.mission.results` -- what a run returns (:class:`MissionResult`, events,
  paths, traces) and its ``summary.json`` content (:func:`mission_summary`).
* :mod:`~aquachat.mission.sequencing`, :mod:`~aquachat.mission.fault_handling`,
  :mod:`~aquachat.mission.recording` -- the executor's per-vehicle action sequencing, fault
  injection and health estimate, and sample recording.
* :mod:`~aquachat.mission.detection` -- thruster fault detection from telemetry and motion
  (the evaluation harness: :mod:`aquachat.bench.detection`).
* :mod:`~aquachat.mission.telemetry` -- the ESC telemetry and motion sensor models.
* :mod:`~aquachat.mission.battery` -- BlueROV2 pack energy model (thruster power + hotel load)
  and its comparison with the plan-level 25 %-per-inspection model.
* :mod:`~aquachat.mission.coverage` -- net coverage by a forward camera.
* :mod:`~aquachat.mission.metrics` -- per-ROV and mission metrics (tracking, distance, energy,
  clearance, success).
* :mod:`~aquachat.mission.records` -- run folders (scenario, plan, events, Parquet time series,
  summary) written incrementally and readable after a crash; see ``docs/RUN_RECORDS.md``.

Names are re-exported lazily (PEP 562), so ``import aquachat.mission`` (and the CLI, which
imports it) does not pay for numba, pyarrow and the simulator until a
name is used.
"""

from __future__ import annotations

from aquachat._lazy import lazy_exports

#: Public name -> the module that defines it.
_EXPORTS: dict[str, str] = {
    "BLUEROV2_PACK": "aquachat.mission.battery",
    "BatteryCheckpoint": "aquachat.mission.battery",
    "BatteryComparison": "aquachat.mission.battery",
    "BatteryModel": "aquachat.mission.battery",
    "BatteryPack": "aquachat.mission.battery",
    "HOTEL_LOAD_W": "aquachat.mission.battery",
    "compare_battery": "aquachat.mission.battery",
    "energy_trace": "aquachat.mission.battery",
    "plan_level_soc": "aquachat.mission.battery",
    "soc_trace": "aquachat.mission.battery",
    "ForwardCamera": "aquachat.mission.coverage",
    "NetCoverage": "aquachat.mission.coverage",
    "PatchGrid": "aquachat.mission.coverage",
    "net_patches": "aquachat.mission.coverage",
    "seen_mask": "aquachat.mission.coverage",
    "DetectorParams": "aquachat.mission.detection",
    "FaultDetector": "aquachat.mission.detection",
    "TelemetryModel": "aquachat.mission.telemetry",
    "MissionConfig": "aquachat.mission.config",
    "MissionError": "aquachat.mission.executor",
    "MissionResult": "aquachat.mission.executor",
    "PlanRefused": "aquachat.mission.executor",
    "mission_summary": "aquachat.mission.executor",
    "run_mission": "aquachat.mission.executor",
    "FaultSpec": "aquachat.mission.faults",
    "FaultSpecError": "aquachat.mission.faults",
    "parse_fault": "aquachat.mission.faults",
    "parse_faults": "aquachat.mission.faults",
    "DEFAULT_BODY_RADIUS_M": "aquachat.mission.metrics",
    "DOF_NAMES": "aquachat.mission.metrics",
    "DofStats": "aquachat.mission.metrics",
    "MissionMetrics": "aquachat.mission.metrics",
    "RovMetrics": "aquachat.mission.metrics",
    "TrackingStats": "aquachat.mission.metrics",
    "path_length": "aquachat.mission.metrics",
    "rov_metrics": "aquachat.mission.metrics",
    "tracking_errors": "aquachat.mission.metrics",
    "tracking_stats": "aquachat.mission.metrics",
    "COLUMN_SCHEMA": "aquachat.mission.records",
    "ColumnInfo": "aquachat.mission.records",
    "DEFAULT_COLUMNS": "aquachat.mission.records",
    "REQUIRED_SUMMARY_KEYS": "aquachat.mission.records",
    "RunRecord": "aquachat.mission.records",
    "RunRecorder": "aquachat.mission.records",
    "read_run": "aquachat.mission.records",
    "to_json_value": "aquachat.mission.records",
    "ExactReplanner": "aquachat.mission.replan",
    "MissionState": "aquachat.mission.replan",
    "Replanner": "aquachat.mission.replan",
}

__all__ = [
    "BLUEROV2_PACK",
    "DetectorParams",
    "ExactReplanner",
    "FaultDetector",
    "FaultSpec",
    "FaultSpecError",
    "MissionConfig",
    "MissionError",
    "MissionResult",
    "MissionState",
    "PlanRefused",
    "Replanner",
    "TelemetryModel",
    "mission_summary",
    "parse_fault",
    "parse_faults",
    "run_mission",
    "COLUMN_SCHEMA",
    "DEFAULT_BODY_RADIUS_M",
    "DEFAULT_COLUMNS",
    "DOF_NAMES",
    "HOTEL_LOAD_W",
    "REQUIRED_SUMMARY_KEYS",
    "BatteryCheckpoint",
    "BatteryComparison",
    "BatteryModel",
    "BatteryPack",
    "ColumnInfo",
    "DofStats",
    "ForwardCamera",
    "MissionMetrics",
    "NetCoverage",
    "PatchGrid",
    "RovMetrics",
    "RunRecord",
    "RunRecorder",
    "TrackingStats",
    "compare_battery",
    "energy_trace",
    "net_patches",
    "path_length",
    "plan_level_soc",
    "read_run",
    "rov_metrics",
    "seen_mask",
    "soc_trace",
    "to_json_value",
    "tracking_errors",
    "tracking_stats",
]


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
