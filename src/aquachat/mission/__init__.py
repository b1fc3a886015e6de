"""aquachat.mission: multi-ROV mission execution (the paper's Plan Execution Layer).

* :mod:`~aquachat.mission.executor` -- :func:`run_mission`: all ROVs of a validated plan on one
  simulated clock (RRT* paths, helices, docking), detection-driven allocation, replanning.
* :mod:`~aquachat.mission.replan` -- the replanner interface and the exact-planner default.
* :mod:`~aquachat.mission.faults` -- fault specs and the ``ROV2:T2@120s`` grammar.
* :mod:`~aquachat.mission.detection` -- thruster fault detection from telemetry and motion.

* :mod:`~aquachat.mission.battery` -- BlueROV2 pack energy model (thruster power + hotel load)
  and its comparison with the plan-level 25 %-per-inspection model.
* :mod:`~aquachat.mission.coverage` -- net coverage by a forward camera.
* :mod:`~aquachat.mission.metrics` -- per-ROV and mission metrics (tracking, distance, energy,
  clearance, success).
* :mod:`~aquachat.mission.records` -- run folders (scenario, plan, events, Parquet time series,
  summary) written incrementally and readable after a crash; see ``docs/RUN_RECORDS.md``.
"""

from aquachat.mission.battery import (
    BLUEROV2_PACK,
    HOTEL_LOAD_W,
    BatteryCheckpoint,
    BatteryComparison,
    BatteryModel,
    BatteryPack,
    compare_battery,
    energy_trace,
    plan_level_soc,
    soc_trace,
)
from aquachat.mission.coverage import (
    ForwardCamera,
    NetCoverage,
    PatchGrid,
    net_patches,
    seen_mask,
)
from aquachat.mission.detection import (
    DetectorParams,
    FaultDetector,
    TelemetryModel,
)
from aquachat.mission.executor import (
    MissionConfig,
    MissionError,
    MissionResult,
    PlanRefused,
    mission_summary,
    run_mission,
)
from aquachat.mission.faults import FaultSpec, FaultSpecError, parse_fault, parse_faults
from aquachat.mission.metrics import (
    DEFAULT_BODY_RADIUS_M,
    DOF_NAMES,
    DofStats,
    MissionMetrics,
    RovMetrics,
    TrackingStats,
    path_length,
    rov_metrics,
    tracking_errors,
    tracking_stats,
)
from aquachat.mission.records import (
    COLUMN_SCHEMA,
    DEFAULT_COLUMNS,
    REQUIRED_SUMMARY_KEYS,
    ColumnInfo,
    RunRecord,
    RunRecorder,
    read_run,
    to_json_value,
)
from aquachat.mission.replan import ExactReplanner, MissionState, Replanner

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
