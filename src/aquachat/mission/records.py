"""Run records: one folder per executed mission, written as it runs and readable after a crash.

Layout
------
::

    RUN_DIR/
      scenario.yaml      the world as run (aquachat.world.dump_scenario), written first
      plan.json          the plan as run (the paper's JSON: {rov: {Plan, BatteryStatus, ...}})
      config.yaml        what else the run depends on (when the recorder is given it): seed,
                         faults, instruction, approach, intent, every MissionConfig field and the
                         package version (aquachat.mission.config.RunConfig); ``aquachat rerun``
                         reproduces the run from scenario.yaml, plan.json and config.yaml
      events.jsonl       one JSON object per line: {"t": s, "rov": id | null, "kind": "...", ...};
                         flushed after every event
      timeseries/<ROV>/part-00000.parquet, part-00001.parquet, ...
                         Apache Parquet, one file per chunk of rows; each is written under a
                         hidden temporary name (.part-NNNNN.parquet.tmp) and atomically renamed,
                         so every visible part is complete
      summary.json       {"complete": false, ...} from the start (rewritten after every part),
                         {"complete": true, ...} from close(); always written atomically
      faults.json        the fault record (aquachat.mission.fault_handling.fault_record):
                         every scheduled fault (rov, thruster, at_s, kind fail/degrade,
                         health), its status (injected / not reached), detection (time, delay,
                         the detector's verdict) and the response (replan, forced_dock,
                         failsafe, none), the scenario's declared faults, false alarms, the
                         failsafe and the stranded ROVs; written at the start from config.yaml's
                         faults ("complete": false, every fault "pending") and at close() from
                         the summary's "faults" entry ("complete": true); always atomically

Reading
-------
:func:`read_run` reads every file through :mod:`aquachat._input` (regular files within the
input size limit, strict JSON and YAML). Parquet parts too: each must be a regular file within
the limit when the folder is read, its bytes are read boundedly when its series is read
(:meth:`RunRecord.timeseries`), and the decoded size its footer declares may be at most
:data:`MAX_PARQUET_EXPANSION` times the limit. Records of older versions (without the
navigation columns) read as before.

A run that is killed keeps scenario.yaml, plan.json, config.yaml, every event written so far (a
torn last line is skipped by the reader), every complete part, and a provisional summary.json.

Time-series columns
-------------------
:data:`COLUMN_SCHEMA` documents every standard column (name -> dtype, unit, meaning);
:data:`DEFAULT_COLUMNS` is the standard set. A run in realistic conditions (its ``config.yaml``
says ``mission: {conditions: realistic}``) adds :data:`NAVIGATION_COLUMNS`: the navigation
estimate the controller flew on (``nav_x`` ... ``nav_r``) and its error, estimate - truth
(``nav_err_x`` ... ``nav_err_r``), NaN while the ROV is parked (:func:`run_columns`).
Positions and angles are in the scenario frame (x east, y north, z up; yaw counter-clockwise
from +x), body velocities in the body frame of the dynamics (:mod:`aquachat.vehicle.frames`).
A recorder may use other columns (float64 unless the schema or the ``columns`` mapping says
otherwise). Column metadata (unit, description) is stored in each Parquet field's metadata.

Every element of JSON files is strict JSON: NaN and infinities are written as ``null``.
"""

from __future__ import annotations

import json
import math
import os
import stat
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import yaml
from numpy.typing import NDArray

from aquachat import __version__
from aquachat._input import (
    InputRejected,
    load_json_file,
    load_json_strict,
    load_yaml_file,
    max_input_bytes,
    read_bytes_bounded,
)
from aquachat.planning.grammar import parse_plan
from aquachat.planning.plan import Plan
from aquachat.world.io import dump_scenario, load_scenario_file
from aquachat.world.models import Scenario

__all__ = [
    "COLUMN_SCHEMA",
    "DEFAULT_COLUMNS",
    "DTYPES",
    "MAX_PARQUET_EXPANSION",
    "NAVIGATION_COLUMNS",
    "NAVIGATION_SCHEMA",
    "REQUIRED_SUMMARY_KEYS",
    "ColumnInfo",
    "RunRecord",
    "RunRecorder",
    "read_parquet_part",
    "read_run",
    "run_columns",
    "to_json_value",
]

DTYPES: dict[str, pa.DataType] = {
    "float64": pa.float64(),
    "int64": pa.int64(),
    "bool": pa.bool_(),
    "string": pa.string(),
}
"""Column dtypes a record may hold."""


@dataclass(frozen=True)
class ColumnInfo:
    """A time-series column: dtype (a key of :data:`DTYPES`), unit, meaning."""

    dtype: str
    unit: str
    description: str


def _schema() -> dict[str, ColumnInfo]:
    s: dict[str, ColumnInfo] = {
        "t": ColumnInfo("float64", "s", "simulated time"),
        "x": ColumnInfo("float64", "m", "position, scenario frame (east)"),
        "y": ColumnInfo("float64", "m", "position, scenario frame (north)"),
        "z": ColumnInfo("float64", "m", "position, scenario frame (up, 0 at the surface)"),
        "roll": ColumnInfo("float64", "rad", "roll angle"),
        "pitch": ColumnInfo("float64", "rad", "pitch angle"),
        "yaw": ColumnInfo("float64", "rad", "scenario yaw, counter-clockwise from +x (east)"),
        "u": ColumnInfo("float64", "m/s", "surge velocity, body frame"),
        "v": ColumnInfo("float64", "m/s", "sway velocity, body frame"),
        "w": ColumnInfo("float64", "m/s", "heave velocity, body frame (down positive)"),
        "p": ColumnInfo("float64", "rad/s", "roll rate, body frame"),
        "q": ColumnInfo("float64", "rad/s", "pitch rate, body frame"),
        "r": ColumnInfo("float64", "rad/s", "yaw rate, body frame (NED sense)"),
        "ref_x": ColumnInfo("float64", "m", "reference position x"),
        "ref_y": ColumnInfo("float64", "m", "reference position y"),
        "ref_z": ColumnInfo("float64", "m", "reference position z"),
        "ref_yaw": ColumnInfo("float64", "rad", "reference scenario yaw"),
        "err_x": ColumnInfo("float64", "m", "ref_x - x"),
        "err_y": ColumnInfo("float64", "m", "ref_y - y"),
        "err_z": ColumnInfo("float64", "m", "ref_z - z"),
        "err_yaw": ColumnInfo("float64", "rad", "ref_yaw - yaw wrapped to [-pi, pi)"),
    }
    for i in range(1, 7):
        s[f"thrust_cmd_{i}"] = ColumnInfo(
            "float64", "N", f"thrust commanded to thruster {i} (allocator output)"
        )
    for i in range(1, 7):
        s[f"thrust_{i}"] = ColumnInfo("float64", "N", f"actual thrust of thruster {i} (after lag)")
    for i in range(1, 7):
        s[f"health_true_{i}"] = ColumnInfo(
            "float64", "1", f"true health factor of thruster {i} in [0, 1] (plant)"
        )
    for i in range(1, 7):
        s[f"health_est_{i}"] = ColumnInfo(
            "float64", "1", f"health factor of thruster {i} the controller assumes, in [0, 1]"
        )
    s["battery_pct"] = ColumnInfo("float64", "%", "physical state of charge (battery model)")
    s["action_index"] = ColumnInfo(
        "int64", "1", "index of the plan action being executed (-1 before the first / after)"
    )
    s["phase"] = ColumnInfo(
        "string", "", "executor phase, e.g. 'transit', 'inspect', 'dock', 'idle'"
    )
    return s


_NAV_QUANTITIES: tuple[tuple[str, str, str], ...] = (
    ("x", "m", "position x, scenario frame (east)"),
    ("y", "m", "position y, scenario frame (north)"),
    ("z", "m", "position z, scenario frame (up)"),
    ("roll", "rad", "roll angle"),
    ("pitch", "rad", "pitch angle"),
    ("yaw", "rad", "scenario yaw"),
    ("u", "m/s", "surge velocity, body frame"),
    ("v", "m/s", "sway velocity, body frame"),
    ("w", "m/s", "heave velocity, body frame (down positive)"),
    ("p", "rad/s", "roll rate, body frame"),
    ("q", "rad/s", "pitch rate, body frame"),
    ("r", "rad/s", "yaw rate, body frame (NED sense)"),
)


def _navigation_schema() -> dict[str, ColumnInfo]:
    s: dict[str, ColumnInfo] = {}
    parked = "; NaN while the ROV is parked (no navigation runs)"
    for name, unit, what in _NAV_QUANTITIES:
        s[f"nav_{name}"] = ColumnInfo(
            "float64", unit, f"navigation estimate: {what} (what the controller used){parked}")
    for name, unit, what in _NAV_QUANTITIES:
        wrapped = " wrapped to [-pi, pi)" if unit == "rad" else ""
        s[f"nav_err_{name}"] = ColumnInfo(
            "float64", unit, f"estimate error nav_{name} - {name}{wrapped} ({what}){parked}")
    return s


COLUMN_SCHEMA: dict[str, ColumnInfo] = _schema()
"""Standard time-series columns (every run): name -> :class:`ColumnInfo`."""

DEFAULT_COLUMNS: tuple[str, ...] = tuple(COLUMN_SCHEMA)
"""The standard column set, in order."""

NAVIGATION_SCHEMA: dict[str, ColumnInfo] = _navigation_schema()
"""The navigation columns of a run in realistic conditions: name -> :class:`ColumnInfo`."""

NAVIGATION_COLUMNS: tuple[str, ...] = tuple(NAVIGATION_SCHEMA)
"""The columns a run in realistic conditions adds after :data:`DEFAULT_COLUMNS`: the
navigation estimate ``nav_<q>`` and its error ``nav_err_<q>`` (estimate - truth) for
q = x, y, z, roll, pitch, yaw, u, v, w, p, q, r."""

MAX_PARQUET_EXPANSION: int = 16
"""A Parquet part may declare at most this many times the input size limit of decoded data
(our parts decode to about 1.5 times their size; a small file that claims gigabytes is
refused before it is decoded)."""


_DOCUMENTED: dict[str, ColumnInfo] = {**COLUMN_SCHEMA, **NAVIGATION_SCHEMA}


def _column_info(name: str) -> ColumnInfo | None:
    """The documented column ``name`` (standard or navigation), or None."""
    return _DOCUMENTED.get(name)


def run_columns(run_config: Mapping[str, Any] | None) -> tuple[str, ...]:
    """The time-series columns of a run with this ``config.yaml`` document
    (:meth:`aquachat.mission.config.RunConfig.to_dict`): :data:`DEFAULT_COLUMNS`, plus
    :data:`NAVIGATION_COLUMNS` when ``mission.conditions`` is ``"realistic"``."""
    mission = None if run_config is None else run_config.get("mission")
    realistic = isinstance(mission, Mapping) and mission.get("conditions") == "realistic"
    return DEFAULT_COLUMNS + NAVIGATION_COLUMNS if realistic else DEFAULT_COLUMNS

REQUIRED_SUMMARY_KEYS: tuple[str, ...] = ("success", "rovs", "min_clearance_m", "sim_time_s")
"""Keys ``close()`` requires in the summary (``wall_time_s`` is added by the recorder); each
``rovs[<ROV>]`` must hold ``cages_inspected`` and ``docked_at``."""

_SUMMARY = "summary.json"
_EVENTS = "events.jsonl"
_SCENARIO = "scenario.yaml"
_PLAN = "plan.json"
_CONFIG = "config.yaml"
_FAULTS = "faults.json"
_TS = "timeseries"
_PART_WHAT = "time-series part"


def to_json_value(obj: Any) -> Any:
    """Strict-JSON version of ``obj``: numpy scalars/arrays to Python, tuples to lists, objects
    with ``to_dict()`` to dicts, non-finite floats to None.

    Raises
    ------
    TypeError
        For a value of another type (naming the type), or a non-string mapping key.
    """
    if obj is None or isinstance(obj, bool | str):
        return obj
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return [to_json_value(v) for v in obj.tolist()]
    if isinstance(obj, Mapping):
        out: dict[str, Any] = {}
        for k, v in obj.items():
            if not isinstance(k, str):
                raise TypeError(f"JSON object keys must be str, got {type(k).__name__} {k!r}")
            out[k] = to_json_value(v)
        return out
    if isinstance(obj, list | tuple):
        return [to_json_value(v) for v in obj]
    if hasattr(obj, "to_dict") and callable(obj.to_dict):
        return to_json_value(obj.to_dict())
    raise TypeError(f"cannot write a {type(obj).__name__} as JSON: {obj!r:.80}")


def _dumps(obj: Any, indent: int | None = None) -> str:
    return json.dumps(to_json_value(obj), indent=indent, allow_nan=False)


def _atomic_write(path: Path, data: bytes, durable: bool) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        if durable:
            os.fsync(fh.fileno())
    os.replace(tmp, path)


def _utc_now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def _column_dtypes(columns: Sequence[str] | Mapping[str, str] | None,
                   run_config: Mapping[str, Any] | None = None) -> dict[str, str]:
    if columns is None:
        return {c: _DOCUMENTED[c].dtype for c in run_columns(run_config)}
    if isinstance(columns, Mapping):
        out = {str(k): str(v) for k, v in columns.items()}
    else:
        names = [str(c) for c in columns]
        if len(set(names)) != len(names):
            raise ValueError(f"columns repeat a name: {names}")
        out = {c: getattr(_column_info(c), "dtype", "float64") for c in names}
    if not out:
        raise ValueError("columns must name at least one column")
    for name, dt in out.items():
        if dt not in DTYPES:
            raise ValueError(f"column {name!r}: dtype {dt!r} is not one of {', '.join(DTYPES)}")
        if not name or name.startswith("."):
            raise ValueError(f"column name {name!r} must be non-empty and not start with '.'")
    return out


class RunRecorder:
    """Writes one run folder (see the module docstring) incrementally.

    Parameters
    ----------
    run_dir : path
        Folder to create; it must not exist or be empty.
    scenario : Scenario
        The world as run.
    plan : Plan or mapping
        The plan as run (a :class:`~aquachat.planning.plan.Plan` is written in the paper's
        JSON form; a mapping is written as given).
    columns : sequence of names, mapping name -> dtype, or None
        Time-series columns every :meth:`append` must give (default :func:`run_columns` of
        ``run_config``: :data:`DEFAULT_COLUMNS`, plus :data:`NAVIGATION_COLUMNS` for a run in
        realistic conditions).
    chunk_rows : int
        Rows per Parquet part (>= 1).
    durable : bool
        ``fsync`` every file before it becomes visible (survives an OS crash, slower); a killed
        process keeps everything flushed either way.
    run_config : mapping, optional
        Written as ``config.yaml`` with the scenario and the plan (e.g.
        :meth:`aquachat.mission.config.RunConfig.to_dict`); its ``seed`` is also recorded in
        every ``summary.json``.

    Use as a context manager: leaving the block by an exception flushes what was buffered and
    writes ``summary.json`` with ``complete: false`` and the error.
    """

    def __init__(
        self,
        run_dir: str | os.PathLike[str],
        scenario: Scenario,
        plan: Plan | Mapping[str, Any],
        columns: Sequence[str] | Mapping[str, str] | None = None,
        chunk_rows: int = 5000,
        *,
        durable: bool = False,
        run_config: Mapping[str, Any] | None = None,
    ) -> None:
        if int(chunk_rows) != chunk_rows or chunk_rows < 1:
            raise ValueError(f"chunk_rows = {chunk_rows!r} must be an integer >= 1")
        if not isinstance(scenario, Scenario):
            raise TypeError(f"scenario must be a Scenario, got {type(scenario).__name__}")
        self.run_dir = Path(run_dir)
        if self.run_dir.exists() and (not self.run_dir.is_dir() or any(self.run_dir.iterdir())):
            raise FileExistsError(f"run_dir {str(self.run_dir)!r} exists and is not empty")
        self.scenario = scenario
        self.chunk_rows = int(chunk_rows)
        self.durable = bool(durable)
        self.columns = _column_dtypes(columns, run_config)
        self._arrow_schema = pa.schema(
            [pa.field(c, DTYPES[d], metadata=self._field_meta(c)) for c, d in self.columns.items()]
        )
        plan_doc = plan.to_paper_json() if isinstance(plan, Plan) else to_json_value(plan)
        if not isinstance(plan_doc, dict):
            raise TypeError(f"plan must be a Plan or a mapping, got {type(plan).__name__}")
        self.plan_rovs = tuple(plan_doc)
        config_doc = None if run_config is None else to_json_value(dict(run_config))
        self.seed = None if config_doc is None else config_doc.get("seed")
        self._t0_wall = time.monotonic()
        self.started_utc = _utc_now()
        self._buffers: dict[str, list[dict[str, NDArray[Any]]]] = {}
        self._buffered: dict[str, int] = {}
        self._parts: dict[str, int] = {}
        self._rows: dict[str, int] = {}
        self._last_t: dict[str, float] = {}
        self._n_events = 0
        self._closed = False

        self.run_dir.mkdir(parents=True, exist_ok=True)
        (self.run_dir / _TS).mkdir(exist_ok=True)
        _atomic_write(
            self.run_dir / _SCENARIO, dump_scenario(scenario, "yaml").encode(), self.durable
        )
        _atomic_write(self.run_dir / _PLAN, (_dumps(plan_doc, 2) + "\n").encode(), self.durable)
        if config_doc is not None:
            text = yaml.safe_dump(config_doc, sort_keys=False, allow_unicode=True)
            _atomic_write(self.run_dir / _CONFIG, text.encode(), self.durable)
        self._events = open(self.run_dir / _EVENTS, "a", encoding="utf-8")
        self._write_summary({})
        self._write_faults(_pending_faults(config_doc), complete=False)

    # ------------------------------------------------------------------ helpers
    @staticmethod
    def _field_meta(name: str) -> dict[bytes, bytes] | None:
        info = _column_info(name)
        if info is None:
            return None
        return {b"unit": info.unit.encode(), b"description": info.description.encode()}

    @property
    def wall_time_s(self) -> float:
        """Wall-clock seconds since the recorder was created."""
        return time.monotonic() - self._t0_wall

    @property
    def closed(self) -> bool:
        """True after :meth:`close` or leaving the context."""
        return self._closed

    def rows_written(self, rov: str) -> int:
        """Rows of ``rov`` already in visible parts."""
        return self._rows.get(rov, 0)

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError(f"the recorder of {str(self.run_dir)!r} is closed")

    def _check_rov(self, rov: str | None, allow_none: bool) -> None:
        if rov is None and allow_none:
            return
        if rov not in self.scenario.rov_by_id:
            raise ValueError(
                f"rov = {rov!r} is not an ROV of the scenario ({', '.join(self.scenario.rov_ids)})"
            )

    def _base_summary(self) -> dict[str, Any]:
        return {
            "aquachat_version": __version__,
            "scenario_id": self.scenario.id,
            "scenario_version": self.scenario.version,
            "seed": self.seed,
            "started_utc": self.started_utc,
            "updated_utc": _utc_now(),
            "wall_time_s": self.wall_time_s,
            "chunk_rows": self.chunk_rows,
            "rows_written": dict(self._rows),
            "parts_written": dict(self._parts),
            "last_t": dict(self._last_t),
            "n_events": self._n_events,
        }

    def _write_summary(self, extra: Mapping[str, Any], complete: bool = False) -> None:
        doc = self._base_summary()
        doc.update(to_json_value(dict(extra)))
        doc["complete"] = complete
        _atomic_write(self.run_dir / _SUMMARY, (_dumps(doc, 2) + "\n").encode(), self.durable)

    def _write_faults(self, record: Mapping[str, Any], complete: bool) -> None:
        doc = dict(to_json_value(dict(record)))
        doc["complete"] = complete
        _atomic_write(self.run_dir / _FAULTS, (_dumps(doc, 2) + "\n").encode(), self.durable)

    # ------------------------------------------------------------------ events
    def event(self, t: float, rov: str | None, kind: str, **data: Any) -> None:
        """Append one event line ``{"t", "rov", "kind", **data}`` and flush it.

        Parameters
        ----------
        t : float
            Simulated time, s (finite).
        rov : str or None
            ROV id of the scenario, or None for a mission-level event.
        kind : str
            Event kind, e.g. ``"action_start"``, ``"action_end"``, ``"dock"``, ``"collision"``.
        **data
            JSON-able extra fields (numpy values are converted).
        """
        self._check_open()
        tf = float(t)
        if not math.isfinite(tf):
            raise ValueError(f"event t = {t!r} must be finite")
        self._check_rov(rov, allow_none=True)
        if not isinstance(kind, str) or not kind:
            raise ValueError(f"event kind = {kind!r} must be a non-empty string")
        line = _dumps({"t": tf, "rov": rov, "kind": kind, **data})
        self._events.write(line + "\n")
        self._events.flush()
        if self.durable:
            os.fsync(self._events.fileno())
        self._n_events += 1

    # ------------------------------------------------------------------ time series
    def append(self, rov: str, **columns: Any) -> None:
        """Buffer rows of one ROV; every column must be given (scalars broadcast).

        A Parquet part is written each time ``chunk_rows`` rows are buffered.

        Raises
        ------
        ValueError
            For a missing or unknown column, arrays of different lengths, or a decreasing ``t``.
        """
        self._check_open()
        self._check_rov(rov, allow_none=False)
        missing = [c for c in self.columns if c not in columns]
        if missing:
            raise ValueError(f"append({rov}): missing columns {missing}")
        unknown = [c for c in columns if c not in self.columns]
        if unknown:
            raise ValueError(f"append({rov}): unknown columns {unknown}")
        arrays: dict[str, NDArray[Any]] = {}
        n: int | None = None
        for c, v in columns.items():
            a = np.asarray(v)
            if a.ndim > 1:
                raise ValueError(f"append({rov}): column {c!r} must be scalar or 1-D, "
                                 f"got shape {a.shape}")
            if a.ndim == 1:
                if n is not None and a.shape[0] != n:
                    raise ValueError(
                        f"append({rov}): column {c!r} has {a.shape[0]} rows, others {n}"
                    )
                n = a.shape[0]
            arrays[c] = a
        n = 1 if n is None else n
        if n == 0:
            return
        for c, a in arrays.items():
            arrays[c] = self._coerce(rov, c, np.broadcast_to(a, (n,)) if a.ndim == 0 else a)
        if "t" in arrays and self.columns.get("t") == "float64":
            tt = arrays["t"]
            prev = self._last_t.get(rov, -math.inf)
            if not np.all(np.isfinite(tt)) or tt[0] < prev or np.any(np.diff(tt) < 0):
                raise ValueError(
                    f"append({rov}): t must be finite and non-decreasing (last t {prev})"
                )
            self._last_t[rov] = float(tt[-1])
        self._buffers.setdefault(rov, []).append(arrays)
        self._buffered[rov] = self._buffered.get(rov, 0) + n
        while self._buffered[rov] >= self.chunk_rows:
            self._flush_rows(rov, self.chunk_rows)

    def _coerce(self, rov: str, c: str, a: NDArray[Any]) -> NDArray[Any]:
        dt = self.columns[c]
        try:
            if dt == "float64":
                return np.asarray(a, dtype=np.float64)
            if dt == "int64":
                out = np.asarray(a)
                if out.dtype.kind == "f":
                    if not np.all(np.isfinite(out)) or np.any(out != np.round(out)):
                        raise ValueError("non-integer value")
                return np.asarray(out, dtype=np.int64)
            if dt == "bool":
                return np.asarray(a, dtype=np.bool_)
            return np.asarray(a, dtype=str).astype(object)
        except (TypeError, ValueError) as err:
            raise ValueError(f"append({rov}): column {c!r} is not {dt}: {err}") from None

    def _take(self, rov: str, n: int) -> dict[str, NDArray[Any]]:
        """Pop the first ``n`` buffered rows of ``rov``."""
        bufs = self._buffers[rov]
        got: list[dict[str, NDArray[Any]]] = []
        need = n
        while need > 0:
            head = bufs[0]
            m = next(iter(head.values())).shape[0]
            if m <= need:
                got.append(bufs.pop(0))
                need -= m
            else:
                got.append({c: a[:need] for c, a in head.items()})
                bufs[0] = {c: a[need:] for c, a in head.items()}
                need = 0
        self._buffered[rov] -= n
        return {c: np.concatenate([g[c] for g in got]) for c in self.columns}

    def _flush_rows(self, rov: str, n: int) -> None:
        cols = self._take(rov, n)
        table = pa.Table.from_arrays(
            [pa.array(cols[c], type=DTYPES[d]) for c, d in self.columns.items()],
            schema=self._arrow_schema,
        )
        k = self._parts.get(rov, 0)
        folder = self.run_dir / _TS / rov
        folder.mkdir(parents=True, exist_ok=True)
        final = folder / f"part-{k:05d}.parquet"
        tmp = folder / f".part-{k:05d}.parquet.tmp"
        pq.write_table(table, tmp)
        if self.durable:
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())
        os.replace(tmp, final)
        self._parts[rov] = k + 1
        self._rows[rov] = self._rows.get(rov, 0) + n
        self._write_summary({})

    def flush(self) -> None:
        """Write every buffered row as (possibly short) parts now."""
        self._check_open()
        self._flush_all()

    def _flush_all(self) -> None:
        for rov in list(self._buffers):
            if self._buffered.get(rov, 0) > 0:
                self._flush_rows(rov, self._buffered[rov])

    def update_summary(self, **data: Any) -> None:
        """Rewrite the provisional summary (``complete: false``) with extra fields."""
        self._check_open()
        self._write_summary(data)

    # ------------------------------------------------------------------ closing
    def _validate_summary(self, summary: Mapping[str, Any]) -> None:
        missing = [k for k in REQUIRED_SUMMARY_KEYS if k not in summary]
        if missing:
            raise ValueError(f"summary lacks required keys {missing}")
        if not isinstance(summary["success"], bool | np.bool_):
            raise ValueError(f"summary['success'] = {summary['success']!r} must be a bool")
        rovs = summary["rovs"]
        if not isinstance(rovs, Mapping):
            raise ValueError("summary['rovs'] must map ROV ids to their results")
        for rov in self.plan_rovs:
            if rov not in rovs:
                raise ValueError(f"summary['rovs'] lacks ROV {rov!r} of the plan")
        for rov, entry in rovs.items():
            for key in ("cages_inspected", "docked_at"):
                if not isinstance(entry, Mapping) or key not in entry:
                    raise ValueError(f"summary['rovs'][{rov!r}] lacks {key!r}")

    def close(self, summary: Mapping[str, Any]) -> None:
        """Flush all rows, write the final ``summary.json`` (``complete: true``) and close.

        ``summary`` must hold :data:`REQUIRED_SUMMARY_KEYS` (e.g.
        :meth:`aquachat.mission.metrics.MissionMetrics.to_dict`); ``wall_time_s`` is set by the
        recorder unless given.
        """
        self._check_open()
        doc = dict(to_json_value(dict(summary)))
        self._validate_summary(doc)
        self._flush_all()
        doc.setdefault("wall_time_s", self.wall_time_s)
        doc["finished_utc"] = _utc_now()
        self._events.close()
        faults = doc.get("faults")
        if isinstance(faults, Mapping):
            self._write_faults(faults, complete=True)
        self._write_summary(doc, complete=True)
        self._closed = True

    def abort(self, error: BaseException | str | None = None) -> None:
        """Flush what is buffered and write ``summary.json`` with ``complete: false``."""
        if self._closed:
            return
        extra: dict[str, Any] = {"finished_utc": _utc_now()}
        if error is not None:
            extra["error"] = (
                {"type": type(error).__name__, "message": str(error)}
                if isinstance(error, BaseException)
                else {"type": "abort", "message": str(error)}
            )
        try:
            self._flush_all()
        finally:
            self._events.close()
            self._write_summary(extra, complete=False)
            self._closed = True

    def __enter__(self) -> RunRecorder:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if not self._closed:
            self.abort(exc if exc is not None else "left the recorder without close()")


def _pending_faults(config_doc: Mapping[str, Any] | None) -> dict[str, Any]:
    """The provisional ``faults.json`` of a run that has not ended: the schedule of its
    ``config.yaml`` (mappings ``rov``, ``thruster``, ``at_s``, ``health`` or grammar strings),
    every fault ``pending``."""
    from aquachat.mission.faults import FaultSpecError, parse_fault

    rows: list[dict[str, Any]] = []
    items = [] if config_doc is None else config_doc.get("faults") or []
    for item in items if isinstance(items, list) else []:
        if isinstance(item, str):
            try:
                f = parse_fault(item)
            except FaultSpecError:
                continue
            item = {"rov": f.rov, "thruster": f.thruster, "at_s": f.at_s, "health": f.health}
        if not isinstance(item, Mapping):
            continue
        health = item.get("health", 0.0)
        rows.append({"rov": item.get("rov"), "thruster": item.get("thruster"),
                     "at_s": item.get("at_s"),
                     "kind": "fail" if health == 0.0 else "degrade", "health": health,
                     "status": "pending"})
    return {"schedule": rows}


# ---------------------------------------------------------------------- reading
@dataclass(frozen=True)
class RunRecord:
    """A run folder read back by :func:`read_run`.

    Attributes
    ----------
    run_dir : Path
    scenario : Scenario
    plan : dict
        plan.json as decoded JSON (the paper's form); :meth:`plan_object` parses it.
    events : tuple of dict
        Events in order.
    summary : dict or None
        summary.json, None when absent.
    events_truncated : bool
        The last line of events.jsonl was torn (the run was killed while writing it) and is
        skipped.
    config : dict or None
        config.yaml as decoded YAML (:class:`aquachat.mission.config.RunConfig` reads it), None
        when absent (a folder written without ``run_config``).
    """

    run_dir: Path
    scenario: Scenario
    plan: dict[str, Any]
    events: tuple[dict[str, Any], ...]
    summary: dict[str, Any] | None
    events_truncated: bool = False
    config: dict[str, Any] | None = None

    @property
    def complete(self) -> bool:
        """The run closed normally (summary says ``complete: true``)."""
        return bool(self.summary and self.summary.get("complete") is True)

    @property
    def rov_ids(self) -> tuple[str, ...]:
        """ROVs with a time-series folder, sorted."""
        ts = self.run_dir / _TS
        if not ts.is_dir():
            return ()
        return tuple(sorted(p.name for p in ts.iterdir() if p.is_dir()))

    def parts(self, rov: str) -> tuple[Path, ...]:
        """Complete Parquet parts of one ROV, in order (temporary files excluded)."""
        return tuple(sorted((self.run_dir / _TS / rov).glob("part-*.parquet")))

    def plan_object(self) -> Plan:
        """The plan parsed strictly (:func:`aquachat.planning.grammar.parse_plan`)."""
        return parse_plan(self.plan)

    def events_of(self, kind: str | None = None, rov: str | None = None) -> list[dict[str, Any]]:
        """Events filtered by kind and/or ROV."""
        return [
            e for e in self.events
            if (kind is None or e.get("kind") == kind) and (rov is None or e.get("rov") == rov)
        ]

    def timeseries(self, rov: str) -> dict[str, NDArray[Any]]:
        """All rows of one ROV: column name -> array (float64/int64/bool; strings as object).

        Each part is read boundedly (:func:`read_parquet_part`: a regular file within the input
        size limit, declaring at most :data:`MAX_PARQUET_EXPANSION` times the limit decoded).
        Realistic runs have the :data:`NAVIGATION_COLUMNS` too; older and ideal records only
        the columns they were written with.

        Raises
        ------
        KeyError
            When the ROV has no time series.
        ValueError
            When a part is not a regular file, is over the size limit, declares too much decoded
            data, is not a Parquet file, or the parts' columns differ (naming the file).
        """
        parts = self.parts(rov)
        if not parts:
            raise KeyError(
                f"no time series for ROV {rov!r} in {str(self.run_dir)!r} "
                f"(have: {', '.join(self.rov_ids) or 'none'})"
            )
        tables = [read_parquet_part(p) for p in parts]
        try:
            table = pa.concat_tables(tables)
        except pa.ArrowInvalid as err:
            raise ValueError(f"time series of {rov} in {str(self.run_dir)!r}: the parts' "
                             f"columns differ: {err}") from None
        out: dict[str, NDArray[Any]] = {}
        for name in table.column_names:
            col = table.column(name)
            if pa.types.is_dictionary(col.type) or pa.types.is_string(col.type):
                out[name] = _string_values(col)
            else:
                out[name] = col.to_numpy()
        return out


def read_parquet_part(path: str | os.PathLike[str], *,
                      max_bytes: int | None = None) -> pa.Table:
    """One Parquet part of a run folder, read boundedly.

    The file's bytes are read with :func:`aquachat._input.read_bytes_bounded` (a regular file,
    at most the input size limit: ``--max-input-mb``, ``$AQUACHAT_MAX_INPUT_MB``, 4 MiB); the
    decoded size its row groups declare must be at most :data:`MAX_PARQUET_EXPANSION` times
    that limit; then it is decoded from memory.

    Parameters
    ----------
    path : path
        The part (``timeseries/<ROV>/part-NNNNN.parquet``).
    max_bytes : int, optional
        Size limit, bytes (default: :func:`aquachat._input.max_input_bytes`).

    Raises
    ------
    ValueError
        ``cannot read time-series part <path>: <why>`` naming the size and the limit (or the
        kind of file, or what is wrong with the Parquet data).
    """
    source = os.fspath(path)
    try:
        limit = max_input_bytes(max_bytes)
        data = read_bytes_bounded(path, what=_PART_WHAT, max_bytes=limit)
    except InputRejected as err:
        raise ValueError(str(err)) from None
    try:
        meta = pq.ParquetFile(pa.BufferReader(data)).metadata
        declared = _declared_decoded_bytes(meta)
        if declared > MAX_PARQUET_EXPANSION * limit:
            raise ValueError(
                f"cannot read {_PART_WHAT} {source}: it declares {declared:,} bytes of decoded "
                f"data ({meta.num_rows:,} rows), over {MAX_PARQUET_EXPANSION} x the input size "
                f"limit of {limit:,} bytes; raise it with --max-input-mb or "
                "$AQUACHAT_MAX_INPUT_MB")
        strings = [f.name for f in meta.schema.to_arrow_schema()
                   if pa.types.is_string(f.type) or pa.types.is_large_string(f.type)]
        # strings stay dictionary-encoded: a repeated value is decoded once, not once a row
        return pq.ParquetFile(pa.BufferReader(data), read_dictionary=strings).read()
    except (pa.ArrowException, OSError) as err:
        raise ValueError(f"cannot read {_PART_WHAT} {source}: not a readable Parquet file: "
                         f"{err}") from None


def _declared_decoded_bytes(meta: pq.FileMetaData) -> int:
    """The decoded size a Parquet footer declares, bytes: per column chunk its uncompressed
    size, and at least 8 bytes a row (a number, or a reference to a string of the
    dictionary)."""
    total = 0
    for k in range(meta.num_row_groups):
        group = meta.row_group(k)
        for j in range(group.num_columns):
            total += max(group.column(j).total_uncompressed_size, 8 * group.num_rows)
    return total


def _string_values(col: pa.ChunkedArray) -> NDArray[Any]:
    """A string column (dictionary-encoded or plain) as an object array of str (None for a
    null); a dictionary's values are decoded once and shared."""
    pieces: list[NDArray[Any]] = []
    for chunk in col.chunks:
        if pa.types.is_dictionary(chunk.type):
            values = np.array([*chunk.dictionary.to_pylist(), None], dtype=object)
            idx = chunk.indices.fill_null(len(values) - 1)  # a null: the None at the end
            pieces.append(values[idx.to_numpy(zero_copy_only=False).astype(np.int64)])
        else:
            pieces.append(np.array(chunk.to_pylist(), dtype=object))
    return np.concatenate(pieces) if pieces else np.array([], dtype=object)


def _check_parts(record: RunRecord) -> None:
    """Refuse a folder with a part that is not a regular file or is over the size limit (only
    ``stat``; nothing is read; the refusal is :func:`read_bytes_bounded`'s own)."""
    limit = max_input_bytes()
    for rov in record.rov_ids:
        for part in record.parts(rov):
            try:
                info = part.stat()
            except OSError:
                info = None  # gone or unreadable: let the bounded reader say which
            if info is None or not stat.S_ISREG(info.st_mode) or info.st_size > limit:
                read_bytes_bounded(part, what=_PART_WHAT, max_bytes=limit)


def _read_events(path: Path) -> tuple[tuple[dict[str, Any], ...], bool]:
    """events.jsonl, bounded (a regular file within the input size limit); each line one JSON
    object, read strictly; a torn last line skipped."""
    if not path.exists():
        return (), False
    text = read_bytes_bounded(path, what="events file").decode("utf-8", errors="replace")
    lines = text.split("\n")
    torn = False
    if lines and lines[-1] == "":
        lines.pop()
    elif lines:
        torn = True  # no final newline: the last line was being written
    events: list[dict[str, Any]] = []
    for k, line in enumerate(lines):
        last = k == len(lines) - 1
        try:
            obj = load_json_strict(line, source=f"{path} line {k + 1}", what="event")
        except InputRejected as err:
            if last and torn:
                break
            raise ValueError(f"{path}: line {k + 1} is not valid JSON: "
                             f"{'; '.join(err.problems)}") from None
        if last and torn:
            # a complete JSON object without newline: keep it, it was fully written
            torn = False
        if not isinstance(obj, dict):
            raise ValueError(f"{path}: line {k + 1} is not a JSON object")
        events.append(obj)
    return tuple(events), torn


def read_run(run_dir: str | os.PathLike[str]) -> RunRecord:
    """Read a run folder (complete or interrupted).

    Every file is read boundedly and strictly (:mod:`aquachat._input`: regular files within
    the input size limit; one JSON document, YAML without tags or duplicate keys).

    Raises
    ------
    FileNotFoundError
        When the folder or its scenario.yaml / plan.json is missing.
    ValueError
        When a file is too large or not a regular file (Parquet parts included: checked here,
        read boundedly by :meth:`RunRecord.timeseries`), an event line other than a torn last
        one is not valid JSON, summary.json or plan.json is not, or config.yaml is not YAML.
    """
    d = Path(run_dir)
    if not d.is_dir():
        raise FileNotFoundError(f"run_dir {str(d)!r} is not a folder")
    for name in (_SCENARIO, _PLAN):
        if not (d / name).exists():
            raise FileNotFoundError(f"{str(d / name)!r} is missing: not a run folder")
    scenario = load_scenario_file(d / _SCENARIO)
    try:
        plan = load_json_file(d / _PLAN, what="plan file")
        events, torn = _read_events(d / _EVENTS)
        summary: dict[str, Any] | None = None
        if (d / _SUMMARY).exists():
            summary = load_json_file(d / _SUMMARY, what="summary file")
        config: dict[str, Any] | None = None
        if (d / _CONFIG).exists():
            config = load_yaml_file(d / _CONFIG, what="config file")
        record = RunRecord(d, scenario, plan, events, summary, torn, config)
        _check_parts(record)
    except InputRejected as err:
        raise ValueError(str(err)) from None
    return record
