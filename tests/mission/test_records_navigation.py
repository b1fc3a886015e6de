"""The navigation estimate in run records (issue 11): realistic runs record it as a time series
beside the true state, with its error; ideal runs record exactly the standard columns."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from test_executor import tiny_plan  # tests/mission is on sys.path
from worlds import tiny_world

from aquachat import api
from aquachat.mission.config import MissionConfig
from aquachat.mission.recording import NCOL, SampleBuffer
from aquachat.mission.records import (
    DEFAULT_COLUMNS,
    NAVIGATION_COLUMNS,
    NAVIGATION_SCHEMA,
    RunRecorder,
    read_run,
    run_columns,
)
from aquachat.viz.mission import FIGURES_DIR, INDEX_FILE
from aquachat.viz.navigation import has_navigation, navigation_figure, navigation_rms

#: one helix turn on the tiny world's 2.5 m nets (the fastest realistic mission, ~5 s)
SHORT = MissionConfig(helix_pitch=2.5, helix_speed=0.25)
SEED = 5


@pytest.fixture(scope="module")
def realistic_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    world = tiny_world()
    out = tmp_path_factory.mktemp("nav") / "realistic"
    run = api.simulate(tiny_plan(world), world, config=replace(SHORT, conditions="realistic"),
                       seed=SEED, out=out)
    run.save(out)  # the figures and the report, as the CLI writes them
    assert run.success, run.result.failure
    return out


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def test_realistic_record_holds_the_estimate_beside_the_truth(realistic_dir: Path) -> None:
    rec = read_run(realistic_dir)
    assert rec.config is not None and rec.config["mission"]["conditions"] == "realistic"
    for rov in ("ROV1", "ROV2"):
        ts = rec.timeseries(rov)
        assert list(ts) == [*DEFAULT_COLUMNS, *NAVIGATION_COLUMNS]
        flying = np.isfinite(ts["nav_x"])
        assert flying.sum() > 100
        # the estimate is the controller's, not the truth, and centimetres off it
        for q in ("x", "y", "z", "yaw", "u"):
            est, true, err = ts[f"nav_{q}"], ts[q], ts[f"nav_err_{q}"]
            diff = est - true
            np.testing.assert_allclose(err[flying], _wrap(diff[flying]) if q == "yaw"
                                       else diff[flying], atol=1e-12)
            assert 0.0 < np.sqrt(np.mean(err[flying] ** 2)) < 0.2, (rov, q)
        # the RMS of the recorded errors is the summary's navigation_error_rms
        nav = rec.summary["navigation_error_rms"][rov]
        assert nav["samples"] == int(flying.sum())
        horizontal = np.sqrt(np.mean(ts["nav_err_x"][flying] ** 2
                                     + ts["nav_err_y"][flying] ** 2))
        assert horizontal == pytest.approx(nav["position_m"], rel=1e-9)
        assert navigation_rms(ts, "z") == pytest.approx(nav["depth_m"], rel=1e-9)
        assert navigation_rms(ts, "yaw") == pytest.approx(nav["yaw_rad"], rel=1e-9)
        velocity = np.sqrt(np.mean(sum(ts[f"nav_err_{q}"][flying] ** 2 for q in "uvw")))
        assert velocity == pytest.approx(nav["velocity_mps"], rel=1e-9)
        # parked at the end (docked): no navigation, NaN; the true state is still recorded
        assert ts["phase"][-1] == "docked"
        assert np.isnan(ts["nav_x"][-1]) and np.isfinite(ts["x"][-1])
        assert np.isnan(ts["nav_err_r"][~flying]).all()


def test_navigation_columns_carry_units_in_the_parquet_metadata(realistic_dir: Path) -> None:
    part = read_run(realistic_dir).parts("ROV1")[0]
    schema = pq.read_schema(part)
    for name in ("nav_x", "nav_err_yaw", "nav_err_u"):
        meta = schema.field(name).metadata
        assert meta[b"unit"].decode() == NAVIGATION_SCHEMA[name].unit
        assert meta[b"description"].decode() == NAVIGATION_SCHEMA[name].description
    assert NAVIGATION_SCHEMA["nav_err_yaw"].unit == "rad"
    assert NAVIGATION_SCHEMA["nav_u"].unit == "m/s"


def test_realistic_figures_include_the_navigation_figure(realistic_dir: Path) -> None:
    index = json.loads((realistic_dir / FIGURES_DIR / INDEX_FILE).read_text())
    for rov in ("ROV1", "ROV2"):
        name = f"navigation_{rov}.png"
        assert index["figures"][name] == name
        assert (realistic_dir / FIGURES_DIR / name).stat().st_size > 10_000
    assert "navigation_ROV1.png" in (realistic_dir / "report.md").read_text()
    ts = read_run(realistic_dir).timeseries("ROV1")
    fig = navigation_figure(ts, "ROV1", max_points=400)
    lines = {ln.get_gid(): ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid()}
    assert {"track_true", "track_estimate", "nav_err_x", "nav_err_y", "nav_err_z",
            "nav_err_yaw", "nav_err_u", "nav_err_v", "nav_err_w"} <= set(lines)
    assert f"RMS {navigation_rms(ts, 'z'):.3f} m" in lines["nav_err_z"].get_label()
    assert len(lines["nav_err_x"].get_xdata()) < ts["t"].size  # thinned


def test_rerun_of_a_realistic_record_gives_the_same_navigation_series(
    realistic_dir: Path, tmp_path: Path,
) -> None:
    again = api.rerun(realistic_dir, tmp_path / "again")
    assert again.success
    old, new = read_run(realistic_dir), read_run(tmp_path / "again")
    for rov in ("ROV1", "ROV2"):
        a, b = old.timeseries(rov), new.timeseries(rov)
        assert list(a) == list(b)
        for c in NAVIGATION_COLUMNS:
            np.testing.assert_array_equal(a[c], b[c])


def test_ideal_record_has_exactly_the_standard_columns_and_no_navigation_figure(
    tmp_path: Path,
) -> None:
    world = tiny_world()
    out = tmp_path / "ideal"
    run = api.simulate(tiny_plan(world), world, config=MissionConfig.quick(), seed=SEED, out=out)
    run.save(out)
    rec = read_run(out)
    assert rec.config is not None and rec.config["mission"]["conditions"] == "ideal"
    ts = rec.timeseries("ROV1")
    assert list(ts) == list(DEFAULT_COLUMNS)
    assert not has_navigation(ts)
    assert pq.read_schema(rec.parts("ROV1")[0]).names == list(DEFAULT_COLUMNS)
    index = json.loads((out / FIGURES_DIR / INDEX_FILE).read_text())
    assert not [n for n in (*index["figures"], *index["skipped"]) if n.startswith("navigation")]
    with pytest.raises(ValueError, match="realistic conditions"):
        navigation_figure(ts, "ROV1")


def test_old_records_without_navigation_columns_read_as_before(tmp_path: Path) -> None:
    """A record written before the navigation columns existed (no run config, the standard
    columns only) and a realistic one read side by side."""
    world = tiny_world()
    plan = tiny_plan(world)
    rec = RunRecorder(tmp_path / "old", world, plan, chunk_rows=4)
    n = 6
    cols = {c: np.zeros(n) for c in DEFAULT_COLUMNS}
    cols.update(t=np.arange(n) * 0.1, action_index=np.zeros(n, dtype=np.int64),
                phase=np.array(["transit"] * n))
    rec.append("ROV1", **cols)
    rec.abort("stopped")
    back = read_run(tmp_path / "old")
    ts = back.timeseries("ROV1")
    assert list(ts) == list(DEFAULT_COLUMNS) and ts["t"].size == n
    assert list(ts["phase"]) == ["transit"] * n
    # the recorder's columns follow the run config
    assert run_columns(None) == DEFAULT_COLUMNS
    assert run_columns({"mission": {"conditions": "ideal"}}) == DEFAULT_COLUMNS
    assert run_columns({"mission": {"conditions": "realistic"}}) == (*DEFAULT_COLUMNS,
                                                                      *NAVIGATION_COLUMNS)


class _Sink:
    def __init__(self) -> None:
        self.rows: dict[str, list[dict[str, np.ndarray]]] = {}

    def append(self, rov: str, **columns: np.ndarray) -> None:
        self.rows.setdefault(rov, []).append(columns)


def _store(buf: SampleBuffer, t: float, eta: np.ndarray, **nav: object) -> None:
    z = np.zeros((2, 6))
    buf.store(t, eta, z, z, z, np.ones((2, 6)), np.ones((2, 6)), z, z, **nav)  # type: ignore[arg-type]


def test_sample_buffer_keeps_the_estimate_through_growth_and_parking() -> None:
    sink = _Sink()
    buf = SampleBuffer(("ROV1", "ROV2"), flush_rows=3, recorder=sink, capacity=2)
    eta = np.zeros((2, 6))
    for k in range(7):  # past the capacity twice
        nav_eta = np.full((2, 6), 0.01 * k)
        parked = np.array([False, k >= 5])
        _store(buf, 0.1 * k, eta, nav_eta=nav_eta, nav_nu=np.zeros((2, 6)), parked=parked)
    buf.flush()
    assert buf.samples.shape == (2, 7, NCOL) and buf.nav is not None
    rov1 = np.concatenate([c["nav_err_x"] for c in sink.rows["ROV1"]])
    rov2 = np.concatenate([c["nav_x"] for c in sink.rows["ROV2"]])
    # NED north (nav_eta[:, 0]) is scenario y; scenario x is NED east (nav_eta[:, 1])
    np.testing.assert_allclose(rov1, 0.01 * np.arange(7))
    assert np.isnan(rov2[5:]).all() and np.isfinite(rov2[:5]).all()
    assert set(sink.rows["ROV1"][0]) == {*DEFAULT_COLUMNS, *NAVIGATION_COLUMNS}


def test_sample_buffer_refuses_an_estimate_given_at_some_stores_only() -> None:
    buf = SampleBuffer(("ROV1", "ROV2"), flush_rows=10, recorder=None)
    eta = np.zeros((2, 6))
    _store(buf, 0.0, eta)
    with pytest.raises(ValueError, match="every store"):
        _store(buf, 0.1, eta, nav_eta=eta, nav_nu=eta)
    buf = SampleBuffer(("ROV1", "ROV2"), flush_rows=10, recorder=None)
    _store(buf, 0.0, eta, nav_eta=eta, nav_nu=eta)
    with pytest.raises(ValueError, match="every store"):
        _store(buf, 0.1, eta)
    assert SampleBuffer(("ROV1",), 1, None).nav is None
