"""Run records: round trip, crash safety (SIGKILL mid-run), atomic summary, input checks."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from aquachat.mission.metrics import MissionMetrics, rov_metrics
from aquachat.mission.records import (
    COLUMN_SCHEMA,
    DEFAULT_COLUMNS,
    RunRecorder,
    read_run,
    to_json_value,
)
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan
from aquachat.world import builtin_scenario

SCENARIO = builtin_scenario("paper-w0")
PLAN = Plan(
    {
        "ROV1": RovPlan((MoveTo("cage_1", 3.0, 0.0, 0.0), InspectNet("cage_1", "top-to-bottom"),
                         MoveTo("docking_station_1", 10.0, 0.0, 0.0))),
        "ROV2": RovPlan((MoveTo("docking_station_2", 25.0, 25.0, 0.0),)),
    }
)
SMALL = {"t": "float64", "x": "float64", "action_index": "int64", "phase": "string",
         "ok": "bool"}


def _rows(n: int, start: int = 0, rng: np.random.Generator | None = None) -> dict[str, object]:
    rng = rng or np.random.default_rng(start)
    k = np.arange(start, start + n)
    out: dict[str, object] = {}
    for c in DEFAULT_COLUMNS:
        dt = COLUMN_SCHEMA[c].dtype
        if c == "t":
            out[c] = 0.02 * k
        elif dt == "float64":
            out[c] = rng.normal(size=n)
        elif dt == "int64":
            out[c] = k // 7
        else:
            out[c] = np.array(["transit", "inspect", "dock"])[k % 3]
    return out


def _summary() -> dict[str, object]:
    return {
        "success": True,
        "rovs": {"ROV1": {"cages_inspected": ["cage_1"], "docked_at": "docking_station_1"},
                 "ROV2": {"cages_inspected": [], "docked_at": "docking_station_2"}},
        "min_clearance_m": 0.41,
        "sim_time_s": 12.5,
    }


def test_round_trip_identical_arrays(tmp_path: Path) -> None:
    run = tmp_path / "run"
    rng = np.random.default_rng(7)
    written: dict[str, list[dict[str, object]]] = {"ROV1": [], "ROV2": []}
    with RunRecorder(run, SCENARIO, PLAN, chunk_rows=64) as rec:
        rec.event(0.0, None, "mission_start", n_rovs=2)
        start = {"ROV1": 0, "ROV2": 0}
        for size in (10, 100, 1, 37, 200):
            for rov in ("ROV1", "ROV2"):
                rows = _rows(size, start[rov], rng)
                start[rov] += size
                rec.append(rov, **rows)
                written[rov].append(rows)
        rec.event(1.5, "ROV1", "action_end", index=np.int64(1), target="cage_1",
                  coverage=np.float64(0.97), where=np.array([3.0, 0.0, -5.0]))
        # one scalar row: scalars broadcast
        scalar = {c: (v[0] if isinstance(v, np.ndarray) else v)
                  for c, v in _rows(1, start["ROV1"]).items()}
        rec.append("ROV1", **scalar)
        written["ROV1"].append({c: np.atleast_1d(v) for c, v in scalar.items()})
        rec.close(_summary())
    rr = read_run(run)
    assert rr.complete and not rr.events_truncated
    assert rr.scenario == SCENARIO
    assert rr.plan_object() == PLAN
    assert rr.plan == PLAN.to_paper_json()
    assert rr.rov_ids == ("ROV1", "ROV2")
    assert [e["kind"] for e in rr.events] == ["mission_start", "action_end"]
    ev = rr.events_of("action_end", "ROV1")[0]
    assert ev == {"t": 1.5, "rov": "ROV1", "kind": "action_end", "index": 1,
                  "target": "cage_1", "coverage": 0.97, "where": [3.0, 0.0, -5.0]}
    for rov in ("ROV1", "ROV2"):
        ts = rr.timeseries(rov)
        assert list(ts) == list(DEFAULT_COLUMNS)
        for c in DEFAULT_COLUMNS:
            expect = np.concatenate([np.atleast_1d(np.asarray(w[c])) for w in written[rov]])
            if COLUMN_SCHEMA[c].dtype == "string":
                assert ts[c].tolist() == expect.tolist()
            else:
                np.testing.assert_array_equal(ts[c], expect)
                assert ts[c].dtype == expect.dtype
    n1 = sum(np.atleast_1d(w["t"]).size for w in written["ROV1"])
    assert len(rr.parts("ROV1")) == -(-n1 // 64)
    s = rr.summary
    assert s is not None and s["complete"] is True and s["success"] is True
    assert s["rows_written"] == {"ROV1": n1, "ROV2": n1 - 1}
    assert s["wall_time_s"] >= 0.0 and s["rovs"]["ROV1"]["docked_at"] == "docking_station_1"


def test_parquet_has_units_in_field_metadata(tmp_path: Path) -> None:
    import pyarrow.parquet as pq

    with RunRecorder(tmp_path / "r", SCENARIO, PLAN, chunk_rows=5) as rec:
        rec.append("ROV1", **_rows(5))
        rec.close(_summary())
    schema = pq.read_schema(next((tmp_path / "r" / "timeseries" / "ROV1").glob("part-*")))
    assert schema.field("x").metadata[b"unit"] == b"m"
    assert schema.field("yaw").metadata[b"unit"] == b"rad"
    assert schema.field("thrust_3").metadata[b"unit"] == b"N"


_CHILD = textwrap.dedent(
    """
    import sys
    import numpy as np
    from aquachat.mission.records import RunRecorder
    from aquachat.planning.plan import MoveTo, Plan, RovPlan
    from aquachat.world import builtin_scenario

    run_dir = sys.argv[1]
    sc = builtin_scenario("paper-w0")
    plan = Plan({"ROV1": RovPlan((MoveTo("docking_station_1", 10.0, 0.0, 0.0),))})
    cols = {"t": "float64", "x": "float64", "action_index": "int64", "phase": "string"}
    rec = RunRecorder(run_dir, sc, plan, columns=cols, chunk_rows=50)
    k = 0
    ready = False
    while True:
        idx = np.arange(k, k + 10)
        rec.append("ROV1", t=0.02 * idx, x=np.sin(idx), action_index=idx // 100,
                   phase=np.where(idx % 2 == 0, "transit", "inspect"))
        rec.event(0.02 * k, "ROV1", "tick", k=int(k), note="x" * 200)
        k += 10
        if not ready and rec.rows_written("ROV1") >= 150:
            print("READY", flush=True)
            ready = True
    """
)


def test_killed_run_leaves_readable_record(tmp_path: Path) -> None:
    run = tmp_path / "killed"
    env = dict(os.environ)
    proc = subprocess.Popen(
        [sys.executable, "-c", _CHILD, str(run)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert line.strip() == "READY", proc.stderr.read() if proc.stderr else line
        time.sleep(0.3)  # let it keep writing parts and events, then kill it mid-stride
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL

    rr = read_run(run)
    assert not rr.complete
    assert rr.summary is not None and rr.summary["complete"] is False
    assert rr.scenario.id == "paper-w0"
    assert list(rr.plan) == ["ROV1"]
    parts = rr.parts("ROV1")
    assert len(parts) >= 3
    ts = rr.timeseries("ROV1")
    n = ts["t"].size
    assert n == 50 * len(parts)  # every visible part is complete
    np.testing.assert_allclose(ts["t"], 0.02 * np.arange(n))
    np.testing.assert_allclose(ts["x"], np.sin(np.arange(n)))
    np.testing.assert_array_equal(ts["action_index"], np.arange(n) // 100)
    assert ts["phase"][:4].tolist() == ["transit", "inspect", "transit", "inspect"]
    # the provisional summary is valid JSON and not ahead of the parts on disk
    assert rr.summary["rows_written"]["ROV1"] <= n
    # events: all complete lines, in order; the event of each 10-row block follows its append,
    # so the kill can fall between the append that wrote the last part and its event
    ks = [e["k"] for e in rr.events]
    assert ks == list(range(0, 10 * len(ks), 10))
    assert len(ks) * 10 >= n - 10
    assert all(e["kind"] == "tick" and e["note"] == "x" * 200 for e in rr.events)


def test_context_manager_on_exception_keeps_partial_data(tmp_path: Path) -> None:
    run = tmp_path / "err"
    with pytest.raises(RuntimeError, match="boom"):
        with RunRecorder(run, SCENARIO, PLAN, columns=SMALL, chunk_rows=100) as rec:
            rec.append("ROV1", t=[0.0, 0.1, 0.2], x=[1.0, 2.0, 3.0], action_index=0,
                       phase="transit", ok=True)
            rec.event(0.2, "ROV1", "note")
            raise RuntimeError("boom")
    rr = read_run(run)
    assert not rr.complete
    assert rr.summary is not None and rr.summary["error"] == {"type": "RuntimeError",
                                                              "message": "boom"}
    ts = rr.timeseries("ROV1")  # the short buffer was flushed
    np.testing.assert_array_equal(ts["x"], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(ts["ok"], [True, True, True])
    assert ts["phase"].tolist() == ["transit"] * 3
    assert len(rr.events) == 1


def test_summary_is_always_valid_json(tmp_path: Path) -> None:
    run = tmp_path / "s"
    rec = RunRecorder(run, SCENARIO, PLAN, columns=SMALL, chunk_rows=2)
    for k in range(5):
        rec.append("ROV1", t=float(k), x=float(k), action_index=k, phase="p", ok=False)
        doc = json.loads((run / "summary.json").read_text())
        assert doc["complete"] is False
    rec.update_summary(progress=0.5, best=float("nan"))
    doc = json.loads((run / "summary.json").read_text())
    assert doc["progress"] == 0.5 and doc["best"] is None
    s = _summary()
    s["min_clearance_m"] = float("inf")
    rec.close(s)
    doc = json.loads((run / "summary.json").read_text())
    assert doc["complete"] is True and doc["min_clearance_m"] is None
    # no temporary files are left behind
    assert not [p for p in run.rglob("*") if ".tmp" in p.name]


def test_metrics_summary_closes_recorder(tmp_path: Path) -> None:
    from aquachat.guidance.geometry import obstacles_from_scenario

    t = np.linspace(0.0, 10.0, 11)
    pos = np.stack([np.full(11, 3.0), np.zeros(11), np.full(11, -1.0)], axis=1)
    yaw = np.full(11, np.pi)
    rm = [rov_metrics(r, t, pos, yaw, pos, yaw, np.zeros((11, 6)),
                      obstacles_from_scenario(SCENARIO), docked_at="docking_station_1")
          for r in ("ROV1", "ROV2")]
    with RunRecorder(tmp_path / "m", SCENARIO, PLAN, columns=SMALL) as rec:
        rec.close(MissionMetrics(tuple(rm)).to_dict())
    assert read_run(tmp_path / "m").summary["min_clearance_m"] == pytest.approx(0.5)


def test_recorder_rejects_bad_input(tmp_path: Path) -> None:
    rec = RunRecorder(tmp_path / "b", SCENARIO, PLAN, columns=SMALL, chunk_rows=10)
    good = dict(t=[0.0, 1.0], x=[0.0, 0.0], action_index=[0, 0], phase="a", ok=True)
    with pytest.raises(ValueError, match="missing columns.*'ok'"):
        rec.append("ROV1", **{k: v for k, v in good.items() if k != "ok"})
    with pytest.raises(ValueError, match="unknown columns.*'zz'"):
        rec.append("ROV1", zz=1.0, **good)
    with pytest.raises(ValueError, match="ROV9"):
        rec.append("ROV9", **good)
    with pytest.raises(ValueError, match="'x' has 3 rows"):
        rec.append("ROV1", **{**good, "x": [1.0, 2.0, 3.0]})
    with pytest.raises(ValueError, match="action_index"):
        rec.append("ROV1", **{**good, "action_index": [0.5, 1.0]})
    rec.append("ROV1", **good)
    with pytest.raises(ValueError, match="non-decreasing"):
        rec.append("ROV1", **{**good, "t": [0.5, 0.6]})
    with pytest.raises(ValueError, match="kind"):
        rec.event(0.0, None, "")
    with pytest.raises(ValueError, match="finite"):
        rec.event(float("nan"), None, "x")
    with pytest.raises(ValueError, match="success"):
        rec.close({k: v for k, v in _summary().items() if k != "success"})
    with pytest.raises(ValueError, match="ROV2"):
        rec.close({**_summary(), "rovs": {"ROV1": {"cages_inspected": [], "docked_at": None}}})
    rec.close(_summary())
    with pytest.raises(RuntimeError, match="closed"):
        rec.append("ROV1", **good)
    with pytest.raises(FileExistsError, match="not empty"):
        RunRecorder(tmp_path / "b", SCENARIO, PLAN)
    with pytest.raises(ValueError, match="chunk_rows"):
        RunRecorder(tmp_path / "c", SCENARIO, PLAN, chunk_rows=0)
    with pytest.raises(ValueError, match="dtype"):
        RunRecorder(tmp_path / "d", SCENARIO, PLAN, columns={"t": "complex"})


def test_reader_tolerates_torn_last_event_only(tmp_path: Path) -> None:
    run = tmp_path / "torn"
    rec = RunRecorder(run, SCENARIO, PLAN, columns=SMALL)
    rec.event(0.0, None, "a")
    rec.event(1.0, None, "b")
    rec.abort("test")
    with open(run / "events.jsonl", "a") as fh:
        fh.write('{"t": 2.0, "rov": null, "ki')
    rr = read_run(run)
    assert [e["kind"] for e in rr.events] == ["a", "b"] and rr.events_truncated
    assert rr.summary is not None and rr.summary["error"]["message"] == "test"
    with open(run / "events.jsonl", "w") as fh:
        fh.write('{"t": 0}\nnot json\n{"t": 1}\n')
    with pytest.raises(ValueError, match="line 2"):
        read_run(run)
    with pytest.raises(FileNotFoundError):
        read_run(tmp_path / "nope")
    with pytest.raises(KeyError, match="ROV1"):
        rr.timeseries("ROV1")


def test_to_json_value() -> None:
    assert to_json_value({"a": (np.float32(1.5), np.int8(2), np.bool_(True), None)}) == {
        "a": [1.5, 2, True, None]
    }
    assert to_json_value([float("-inf")]) == [None]
    with pytest.raises(TypeError, match="set"):
        to_json_value({1, 2})
    with pytest.raises(TypeError, match="keys"):
        to_json_value({1: 2})
