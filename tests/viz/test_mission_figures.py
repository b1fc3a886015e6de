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
from synthetic_runs import PNG_MAGIC, ROUTE, SCENARIO, make_run  # tests/viz on sys.path

from aquachat._input import MIB, input_size_limit
from aquachat.guidance.rrt import Path as RRTPath
from aquachat.mission.records import read_run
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
    # (one 30 MiB part: over the default 4 MiB input limit, so the limit is raised to read it)
    with input_size_limit(64 * MIB):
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
