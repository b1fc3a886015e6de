"""Mission metrics: tracking statistics, distance, energy, clearance/collision, success."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from aquachat.guidance.geometry import Cylinder
from aquachat.mission.metrics import (
    MissionMetrics,
    RovMetrics,
    path_length,
    rov_metrics,
    tracking_errors,
    tracking_stats,
)
from aquachat.vehicle.thrusters import thruster_power

NET = Cylinder(0.0, 0.0, 2.5, 0.0, -5.0)


def _circle(n: int = 721, radius: float = 3.0) -> tuple[np.ndarray, ...]:
    th = np.linspace(0.0, 2.0 * np.pi, n)
    t = np.linspace(0.0, 100.0, n)
    pos = np.stack([radius * np.cos(th), radius * np.sin(th), np.full(n, -2.0)], axis=1)
    return t, pos, th + np.pi


def test_tracking_stats_values_and_yaw_wrap() -> None:
    e = np.array([[0.1, -0.2, 0.0, 0.1], [-0.3, 0.2, 0.4, -0.1]])
    s = tracking_stats(e)
    assert s.mean_abs.x == pytest.approx(0.2) and s.mean_abs.y == pytest.approx(0.2)
    assert s.mean_abs.z == pytest.approx(0.2) and s.mean_abs.yaw == pytest.approx(0.1)
    assert s.rms.x == pytest.approx(math.sqrt((0.01 + 0.09) / 2))
    assert s.max_abs.z == pytest.approx(0.4)
    assert s.n_samples == 2
    # yaw error across the +-pi seam is small, not ~2 pi
    yaw = np.array([math.pi - 0.05, -math.pi + 0.02])
    ref = np.array([-math.pi + 0.05, math.pi - 0.02])
    p = np.zeros((2, 3))
    err = tracking_errors(p, yaw, p, ref)
    np.testing.assert_allclose(err[:, 3], [0.1, -0.04], atol=1e-12)
    assert tracking_stats(err).mean_abs.yaw == pytest.approx(0.07)
    # errors given unwrapped are wrapped again
    assert tracking_stats(np.array([[0, 0, 0, 2 * math.pi + 0.1]])).mean_abs.yaw == pytest.approx(
        0.1
    )


def test_tracking_stats_rms_at_least_mean_abs() -> None:
    rng = np.random.default_rng(3)
    e = rng.normal(0.0, 0.2, (500, 4))
    s = tracking_stats(e)
    for k in ("x", "y", "z", "yaw"):
        assert getattr(s.rms, k) >= getattr(s.mean_abs, k) - 1e-15
        assert getattr(s.max_abs, k) >= getattr(s.rms, k)


def test_path_length_of_circle() -> None:
    _, pos, _ = _circle(3601)
    assert path_length(pos) == pytest.approx(2 * math.pi * 3.0, rel=1e-6)
    assert path_length(pos[:1]) == 0.0


def test_rov_metrics_on_a_circle_around_a_net() -> None:
    t, pos, yaw = _circle()
    n = t.size
    thrust = np.full((n, 6), 5.0)
    ref = pos + np.array([0.05, 0.0, -0.02])
    soc = np.linspace(90.0, 80.0, n)
    m = rov_metrics(
        "ROV1", t, pos, yaw, ref, yaw, thrust, [NET],
        intended_cages=("cage_1",), cages_inspected=("cage_1",), coverage={"cage_1": 0.97},
        docked_at="docking_station_1", intended_station="docking_station_1", soc_pct=soc,
        hotel_w=20.0,
    )
    assert m.tracking.mean_abs.x == pytest.approx(0.05)
    assert m.tracking.mean_abs.z == pytest.approx(0.02)
    assert m.tracking.mean_abs.yaw == pytest.approx(0.0, abs=1e-12)
    assert m.distance_m == pytest.approx(2 * math.pi * 3.0, rel=1e-4)
    assert m.time_s == pytest.approx(100.0)
    p_thr = float(thruster_power(thrust[0]).sum())
    assert m.thruster_energy_wh == pytest.approx(p_thr * 100.0 / 3600.0)
    assert m.hotel_energy_wh == pytest.approx(20.0 * 100.0 / 3600.0)
    assert m.energy_wh == pytest.approx(m.thruster_energy_wh + m.hotel_energy_wh)
    assert m.min_clearance_m == pytest.approx(0.5)
    assert not m.collided and m.docked
    assert m.final_soc_pct == pytest.approx(80.0) and m.min_soc_pct == pytest.approx(80.0)
    assert m.missing_cages() == ()
    assert m.missing_cages(coverage_threshold=0.99) == ("cage_1",)
    d = json.loads(json.dumps(m.to_dict(), allow_nan=False))
    assert d["cages_inspected"] == ["cage_1"] and d["docked_at"] == "docking_station_1"
    assert d["coverage"] == {"cage_1": 0.97}


def test_collision_when_closer_than_body_radius() -> None:
    t, pos, yaw = _circle(radius=2.6)  # 0.1 m from the net
    thrust = np.zeros((t.size, 6))
    m = rov_metrics("ROV1", t, pos, yaw, pos, yaw, thrust, [NET], docked_at="docking_station_1")
    assert m.min_clearance_m == pytest.approx(0.1)
    assert m.collided  # 0.1 m < 0.23 m body radius
    m0 = rov_metrics("ROV1", t, pos, yaw, pos, yaw, thrust, [NET], body_radius_m=0.0)
    assert not m0.collided
    # inside the net: negative clearance
    t2, pin, yin = _circle(radius=2.0)
    mi = rov_metrics("ROV1", t2, pin, yin, pin, yin, thrust, [NET], body_radius_m=0.0)
    assert mi.min_clearance_m == pytest.approx(-0.5) and mi.collided


def test_rov_metrics_rejects_bad_input() -> None:
    t, pos, yaw = _circle(11)
    thr = np.zeros((11, 6))
    with pytest.raises(ValueError, match="thrust"):
        rov_metrics("ROV1", t, pos, yaw, pos, yaw, np.zeros((10, 6)), [NET])
    with pytest.raises(ValueError, match="coverage"):
        rov_metrics("ROV1", t, pos, yaw, pos, yaw, thr, [NET], coverage={"cage_1": 1.5})
    with pytest.raises(ValueError, match="body_radius_m"):
        rov_metrics("ROV1", t, pos, yaw, pos, yaw, thr, [NET], body_radius_m=-1.0)
    with pytest.raises(ValueError, match="non-decreasing"):
        rov_metrics("ROV1", t[::-1], pos, yaw, pos, yaw, thr, [NET])
    with pytest.raises(ValueError, match="ref_position"):
        rov_metrics("ROV1", t, pos, yaw, pos[:5], yaw, thr, [NET])


def _rov(rov_id: str, **kw: object) -> RovMetrics:
    t, pos, yaw = _circle(11)
    base: dict[str, object] = dict(
        intended_cages=("cage_1",), cages_inspected=("cage_1",),
        docked_at="docking_station_1", intended_station="docking_station_1",
    )
    base.update(kw)
    return rov_metrics(rov_id, t, pos, yaw, pos, yaw, np.zeros((11, 6)), [NET], **base)  # type: ignore[arg-type]


def test_mission_success_and_failures() -> None:
    ok = MissionMetrics((_rov("ROV1"), _rov("ROV2", intended_cages=(), cages_inspected=())))
    assert ok.success and ok.failures == ()
    assert ok.min_clearance_m == pytest.approx(0.5)
    assert ok.sim_time_s == pytest.approx(100.0)
    assert ok.total_distance_m == pytest.approx(2 * ok["ROV1"].distance_m)
    bad_dock = MissionMetrics((_rov("ROV1", docked_at="docking_station_2"),))
    assert not bad_dock.success and "did not dock" in bad_dock.failures[0]
    undocked = MissionMetrics((_rov("ROV1", docked_at=None),))
    assert not undocked.success
    missed = MissionMetrics((_rov("ROV1", cages_inspected=()),))
    assert not missed.success and "cage_1" in missed.failures[0]
    low_cov = MissionMetrics((_rov("ROV1", coverage={"cage_1": 0.5}),), coverage_threshold=0.9)
    assert not low_cov.success
    hi_cov = MissionMetrics((_rov("ROV1", coverage={"cage_1": 0.95}),), coverage_threshold=0.9)
    assert hi_cov.success
    t, pos, yaw = _circle(11, radius=2.55)
    crash = rov_metrics("ROV1", t, pos, yaw, pos, yaw, np.zeros((11, 6)), [NET],
                        docked_at="docking_station_1")
    mm = MissionMetrics((crash,))
    assert not mm.success and mm.n_collisions == 1 and "collided" in mm.failures[0]
    with pytest.raises(ValueError, match="unique"):
        MissionMetrics((_rov("ROV1"), _rov("ROV1")))
    with pytest.raises(ValueError, match="coverage_threshold"):
        MissionMetrics((), coverage_threshold=2.0)
    with pytest.raises(ValueError, match="cage_1"):
        MissionMetrics((), coverage=(("cage_1", 1.2),))


def test_mission_to_dict_is_strict_json_with_summary_keys() -> None:
    mm = MissionMetrics((_rov("ROV1"), _rov("ROV2")), coverage=(("cage_1", 0.98),))
    d = json.loads(json.dumps(mm.to_dict(), allow_nan=False))
    for key in ("success", "rovs", "min_clearance_m", "sim_time_s"):
        assert key in d
    assert d["rovs"]["ROV2"]["docked_at"] == "docking_station_1"
    assert d["coverage"] == {"cage_1": 0.98}
    # no nets: infinite clearance becomes null, still valid JSON
    t, pos, yaw = _circle(5)
    free = rov_metrics("ROV1", t, pos, yaw, pos, yaw, np.zeros((5, 6)), [])
    d2 = json.loads(json.dumps(MissionMetrics((free,)).to_dict(), allow_nan=False))
    assert d2["min_clearance_m"] is None
