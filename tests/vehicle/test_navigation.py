"""Sensors (rates, noise, latency, dropouts), the navigation EKF, and control on its estimate."""

from __future__ import annotations

import numpy as np
import pytest

from aquachat.vehicle.current import WaterCurrent
from aquachat.vehicle.navigation import NavigationConfig, NavigationFilter, NavigationLane
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.sensors import (
    DvlSensor,
    Measurement,
    PositionFixSensor,
    SensorBank,
    SensorSuite,
    realistic_suite,
)
from aquachat.vehicle.sim import VehicleSpec, simulate

P = BlueROV2Params()


def _collect(suite: SensorSuite, seconds: float, seed: int = 0) -> list[Measurement]:
    bank = SensorBank(suite, np.random.default_rng(seed))
    eta = np.array([1.0, 2.0, 3.0, 0.0, 0.0, 0.5])
    nu = np.zeros(6)
    out: list[Measurement] = []
    for k in range(int(round(seconds / 0.02)) + 1):
        out += bank.sample(k * 0.02, eta, nu)
    return out


def test_rates_latency_and_noise_follow_the_suite():
    suite = SensorSuite(
        position=PositionFixSensor(dropout=0.0),
        dvl=DvlSensor(lock_loss_per_s=0.0, bias_std=0.0),
    )
    ms = _collect(suite, 100.0)
    by = {k: [m for m in ms if m.kind == k] for k in ("position", "dvl", "depth", "attitude")}
    # the last samples of each sensor may still be in flight (latency)
    assert 99 <= len(by["position"]) <= 101
    assert 498 <= len(by["dvl"]) <= 501
    assert 998 <= len(by["depth"]) <= 1001
    assert 2497 <= len(by["attitude"]) <= 2501
    for m in by["position"]:
        assert m.t_arrival - m.t_valid == pytest.approx(0.25)
    pos = np.array([m.value for m in by["position"]])
    assert np.std(pos[:, 0]) == pytest.approx(0.05, rel=0.25)
    dvl = np.array([m.value for m in by["dvl"]])
    assert np.std(dvl[:, 0]) == pytest.approx(0.01, rel=0.2)
    assert np.all(np.abs(np.array([m.value[2] for m in by["attitude"]]) - 0.5) < 0.2)


def test_same_seed_same_readings_and_dvl_loses_lock():
    a = _collect(realistic_suite(), 20.0, seed=4)
    b = _collect(realistic_suite(), 20.0, seed=4)
    assert len(a) == len(b) and all(np.array_equal(x.value, y.value) for x, y in zip(a, b,
                                                                                  strict=True))
    lossy = SensorSuite(dvl=DvlSensor(lock_loss_per_s=0.5, mean_outage_s=2.0))
    n = sum(m.kind == "dvl" for m in _collect(lossy, 100.0))
    assert n < 400  # 500 samples at 5 Hz without losses


def test_filter_converges_on_a_vehicle_at_rest():
    eta_true = np.array([1.0, 2.0, 3.0, 0.0, 0.0, 0.5])
    f = NavigationFilter(P, eta_true + [0.3, -0.3, 0.1, 0.0, 0.0, 0.05])
    bank = SensorBank(realistic_suite(), np.random.default_rng(1))
    for k in range(1, 3001):
        t = k * 0.02
        f.step(t, bank.sample(t, eta_true, np.zeros(6)), np.zeros(6))
    st = f.state()
    assert np.linalg.norm(st.eta[:2] - eta_true[:2]) < 0.05
    assert abs(st.eta[2] - eta_true[2]) < 0.03
    assert np.max(np.abs(st.nu[:3])) < 0.02
    assert st.std[0] < 0.05


def test_controller_on_the_estimate_tracks_the_helix_in_a_current():
    from aquachat.bench.control import control_helix

    rng = np.random.default_rng(0)
    plant = P.perturbed(rng, 0.3)
    spec = VehicleSpec(control_helix(), model=P, sensors=realistic_suite(), tilt_limit=0.45)
    water = WaterCurrent(velocity=(0.2, 0.1, 0.0), gust_std=0.03)
    r = simulate([spec], duration=60.0, params=plant, water=water,
                 rng=np.random.default_rng(1))[0]
    err = r.mean_abs_error()
    assert err["x"] < 0.15 and err["y"] < 0.15 and err["z"] < 0.05
    nav = r.navigation_errors()
    assert nav["position"] < 0.08 and nav["velocity"] < 0.03 and nav["yaw"] < 0.05
    assert r.estimated_position is not None and r.estimated_position.shape == r.position.shape
    # the estimate is not the truth
    assert np.max(np.abs(r.estimated_position - r.position)) > 1e-3


def test_lane_is_a_per_vehicle_entry_point():
    lane = NavigationLane(realistic_suite(), P, np.zeros(6), np.random.default_rng(0),
                          config=NavigationConfig())
    st = lane.step(0.0, np.zeros(6), np.zeros(6), np.zeros(6))
    st = lane.step(0.02, np.zeros(6), np.zeros(6))
    assert st.t == pytest.approx(0.02) and st.eta.shape == (6,) and st.water.shape == (3,)
    with pytest.raises(ValueError, match="Generator"):
        simulate([VehicleSpec(_Hold(), sensors=realistic_suite())], duration=0.1)


class _Hold:
    duration = 1.0

    def sample(self, t: float):
        return np.array([0.0, 0.0, -1.0]), np.zeros(3), 0.0, 0.0
