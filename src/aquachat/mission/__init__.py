"""aquachat.mission: building blocks of mission execution (issue 4).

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

__all__ = [
    "BLUEROV2_PACK",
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
