"""Mission figures from a synthetic run folder (two ROVs, ROV2 with thrusters 2 and 5 failed)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.collections import Collection
from matplotlib.lines import Line2D
from matplotlib.patches import Circle
from plotly.offline import get_plotlyjs

from aquachat.guidance.rrt import Path as RRTPath
from aquachat.mission.records import COLUMN_SCHEMA, DEFAULT_COLUMNS, RunRecorder, read_run
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan
from aquachat.viz.mission import (
    PlannedPath,
    errors_figure,
    minmax_indices,
    paths_from_events,
    planned_paths,
    rrt_figure,
    stride_indices,
    thrust_figure,
    thruster_status,
    trajectories_figure,
    trajectories_html,
    write_mission_figures,
)
from aquachat.world import builtin_scenario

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


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_run(tmp_path_factory.mktemp("viz") / "run")


@pytest.fixture(scope="module")
def written(run_dir: Path) -> dict[str, Path]:
    return write_mission_figures(run_dir)


def _lines(fig: Any) -> dict[str, Line2D]:
    return {ln.get_gid(): ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid()}


def test_all_figures_written_as_real_pngs(written: dict[str, Path], run_dir: Path) -> None:
    expected = {"trajectories_3d.png", "trajectories_3d.html", "thrust_ROV1.png",
                "thrust_ROV2.png", "errors_ROV1.png", "errors_ROV2.png", "rrt.png"}
    assert set(written) == expected
    for name, p in written.items():
        assert p.parent == run_dir / "figures" and p.name == name
        data = p.read_bytes()
        if name.endswith(".png"):
            assert data[:8] == PNG_MAGIC
            assert 10_000 < len(data) < 2_000_000
            w, h = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
            assert 600 <= w <= 2000 and 400 <= h <= 2000
    index = json.loads((run_dir / "figures" / "index.json").read_text())
    assert index["skipped"] == {} and set(index["figures"]) == expected


def test_failed_thrusters_are_flat_zero_and_labelled(run_dir: Path) -> None:
    ts = read_run(run_dir).timeseries("ROV2")
    fig = thrust_figure(ts, "ROV2")
    lines = _lines(fig)
    titles = [ax.get_title() for ax in fig.axes]
    for i in range(1, 7):
        y = np.asarray(lines[f"thrust_{i}"].get_ydata(), dtype=float)
        assert f"thrust_cmd_{i}" in lines and lines[f"thrust_cmd_{i}"].get_linestyle() == "--"
        if i in (2, 5):
            assert y.size > 0 and np.all(y == 0.0)
            assert "failed" in titles[i - 1]
        else:
            assert np.max(np.abs(y)) > 1.0
            assert "failed" not in titles[i - 1]
    # the healthy vehicle has no failed label at all
    ts1 = read_run(run_dir).timeseries("ROV1")
    assert not any("failed" in ax.get_title() for ax in thrust_figure(ts1, "ROV1").axes)


def test_fault_during_run_is_dated() -> None:
    t = np.linspace(0.0, 10.0, 101)
    ts: dict[str, Any] = {"t": t}
    for i in range(1, 7):
        h = np.ones_like(t)
        e = np.ones_like(t)
        if i == 4:
            h[t >= 4.0] = 0.0
            e[t >= 5.0] = 0.0
        ts[f"health_true_{i}"] = h
        ts[f"health_est_{i}"] = e
        ts[f"thrust_{i}"] = np.where(h > 0, 3.0, 0.0)
    st4 = thruster_status(ts)[3]
    assert st4.failed and st4.failed_from_s == pytest.approx(4.0)
    assert st4.detected_at_s == pytest.approx(5.0)
    assert st4.label(0.0) == "failed at 4.0 s (detected 5.0 s)"
    assert "failed at 4.0 s" in thrust_figure(ts, "ROV1").axes[3].get_title()
    assert not thruster_status(ts)[0].failed


def test_trajectory_figure_has_one_line_per_rov_and_one_cylinder_per_cage(run_dir: Path) -> None:
    rec = read_run(run_dir)
    fig = trajectories_figure(rec, max_points=100)
    ax = fig.axes[0]
    traj = [ln for ln in ax.get_lines() if str(ln.get_gid()).startswith("trajectory:")]
    assert sorted(ln.get_gid() for ln in traj) == ["trajectory:ROV1", "trajectory:ROV2"]
    cages = [c for c in ax.collections
             if isinstance(c, Collection) and str(c.get_gid()).startswith("cage:")]
    assert sorted(c.get_gid() for c in cages) == sorted(f"cage:{c}" for c in SCENARIO.cage_ids)
    stations = [c for c in ax.collections if str(c.get_gid()).startswith("station:")]
    assert len(stations) == len(SCENARIO.docking_stations)
    # the line is the recorded track (decimated), starting and ending at its first/last sample
    ts = rec.timeseries("ROV1")
    x, y, z = traj[0].get_data_3d() if traj[0].get_gid() == "trajectory:ROV1" else \
        traj[1].get_data_3d()
    assert len(x) <= 100
    assert (x[0], y[0], z[0]) == (ts["x"][0], ts["y"][0], ts["z"][0])
    assert (x[-1], y[-1], z[-1]) == (ts["x"][-1], ts["y"][-1], ts["z"][-1])


def test_cage_wireframe_has_the_real_net_extent(run_dir: Path) -> None:
    from aquachat.viz.mission import cage_wireframe

    deep = SCENARIO.cages[0].model_copy(update={"net_top": -1.0, "net_bottom": -12.0})
    x, y, z = cage_wireframe(deep)
    assert z.min() == -12.0 and z.max() == -1.0
    r = np.hypot(x - deep.x, y - deep.y)
    np.testing.assert_allclose(r, deep.radius)


def test_errors_figure_plots_the_error_columns(run_dir: Path) -> None:
    ts = read_run(run_dir).timeseries("ROV2")
    lines = _lines(errors_figure(ts, "ROV2"))
    for d in ("x", "y", "z", "yaw"):
        np.testing.assert_array_equal(lines[f"err_{d}"].get_ydata(), ts[f"err_{d}"])
    # without err_* columns the errors are computed from the reference, yaw wrapped
    bare = {k: v for k, v in ts.items() if not k.startswith("err_")}
    bare["ref_yaw"] = bare["yaw"] + 2 * math.pi + 0.1
    lines2 = _lines(errors_figure(bare, "ROV2"))
    np.testing.assert_allclose(lines2["err_yaw"].get_ydata(), 0.1, atol=1e-9)
    np.testing.assert_allclose(lines2["err_x"].get_ydata(), ts["err_x"], atol=1e-12)


def test_html_is_offline_and_small(run_dir: Path, written: dict[str, Path]) -> None:
    text = written["trajectories_3d.html"].read_text(encoding="utf-8")
    assert '<script src="http' not in text and "src='http" not in text
    assert get_plotlyjs() in text  # plotly.js is embedded ...
    page = text.replace(get_plotlyjs(), "")
    assert "<script src" not in page and "http" not in page  # ... and nothing is fetched
    assert "ROV1" in text and "cage_3" in text
    # the page is plotly.js plus the decimated data
    assert len(text) - len(get_plotlyjs()) < 300_000


def test_html_size_of_a_long_mission_is_bounded(tmp_path: Path) -> None:
    # 2500 s at 50 Hz = 125 000 rows per ROV: the page must not grow with the mission length
    rec = read_run(make_run(tmp_path / "long", n=125_000, path_events=False,
                            chunk_rows=125_000))
    text = trajectories_html(rec)
    assert len(text.encode()) < 5_000_000
    assert len(text) - len(get_plotlyjs()) < 300_000


def test_rrt_figure_from_path_objects_and_records() -> None:
    raw = np.array([[0.0, 0.0, -1.0], [4.0, 9.0, -2.0], [10.0, 10.0, -1.0]])
    short = raw[[0, 2]]
    p = RRTPath(short, raw, iterations=10, tree_size=20)
    fig = rrt_figure(p, SCENARIO)
    lines = _lines(fig)
    np.testing.assert_array_equal(lines["rrt_raw:0"].get_xdata(), raw[:, 0])
    np.testing.assert_array_equal(lines["rrt_shortened:0"].get_ydata(), short[:, 1])
    assert lines["rrt_raw:0"].get_color() == "tab:green"
    assert lines["rrt_shortened:0"].get_color() == "tab:orange"
    circles = [a for a in fig.axes[0].patches if isinstance(a, Circle)]
    assert len(circles) == len(SCENARIO.cages)
    # several paths, of different input types
    class Rec:
        rov, target = "ROV2", "cage_2"
        def __init__(self) -> None:
            self.raw, self.shortened = raw + 1.0, short + 1.0
    paths = planned_paths([p, Rec(), {"raw": raw.tolist(), "shortened": short.tolist(),
                                      "rov": "ROV1", "action_index": 3}])
    assert [q.label for q in paths] == ["path 0", "ROV2 -> cage_2", "ROV1 #3"]
    assert paths[0].raw_length_m >= paths[0].length_m
    lines3 = _lines(rrt_figure(paths, SCENARIO))
    assert {"rrt_raw:2", "rrt_shortened:2"} <= set(lines3)


def test_paths_come_from_both_event_kinds(run_dir: Path) -> None:
    paths = paths_from_events(read_run(run_dir))
    assert [p.label for p in paths] == ["ROV1 #0", "ROV2 -> cage_2"]
    np.testing.assert_array_equal(paths[1].shortened[-1], ROUTE["ROV2"][1])
    assert paths[0].raw.shape == (3, 3) and paths[0].raw_length_m > paths[0].length_m


def test_rrt_bad_input_is_refused() -> None:
    with pytest.raises(ValueError, match="shortened"):
        planned_paths({"raw": [[0, 0, 0], [1, 1, 1]]})
    with pytest.raises(ValueError, match=r"PlannedPath.raw must have shape"):
        PlannedPath(np.zeros((1, 3)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="at least one"):
        rrt_figure([], SCENARIO)


def test_missing_parts_are_skipped_and_noted(tmp_path: Path) -> None:
    d = make_run(tmp_path / "partial", n=50, complete=False, path_events=False,
                 rovs_with_data=("ROV1",))
    out = write_mission_figures(d, formats=("png",))
    assert "rrt.png" not in out and "thrust_ROV2.png" not in out
    assert "trajectories_3d.html" not in out
    assert {"trajectories_3d.png", "thrust_ROV1.png", "errors_ROV1.png"} <= set(out)
    skipped = json.loads((d / "figures" / "index.json").read_text())["skipped"]
    assert "'path_planned' or 'path'" in skipped["rrt.png"]
    assert "ROV2" in skipped["thrust_ROV2.png"]
    # the RRT figure can still come from the executor's path objects
    raw = np.array([[0.0, 0.0, -1.0], [5.0, 5.0, -1.0]])
    out2 = write_mission_figures(d, formats=("png",), paths=[RRTPath(raw, raw, 0, 1)])
    assert out2["rrt.png"].read_bytes()[:8] == PNG_MAGIC


def test_bad_formats_are_refused(run_dir: Path) -> None:
    with pytest.raises(ValueError, match=r"formats = \['svg'\]"):
        write_mission_figures(run_dir, formats=("svg",))
    with pytest.raises(ValueError, match="max_points"):
        stride_indices(10, 1)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(0, 5000), m=st.integers(4, 600), seed=st.integers(0, 2**16))
def test_decimation_properties(n: int, m: int, seed: int) -> None:
    y = np.random.default_rng(seed).normal(size=n)
    for idx in (stride_indices(n, m), minmax_indices(y, m)):
        assert np.all(np.diff(idx) > 0)
        if n:
            assert idx[0] == 0 and idx[-1] == n - 1
        assert idx.size == min(n, idx.size) and idx.size <= m + 2
    assert stride_indices(n, m).size <= m
    if n:
        k = minmax_indices(y, m)
        assert y[k].max() == y.max() and y[k].min() == y.min()  # the envelope survives
