"""Thruster bank: first-order lag, saturation, faults, allocation contract, power."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.guidance.helix import HelixTrajectory
from aquachat.vehicle.allocation import ThrustAllocator
from aquachat.vehicle.physics import Physics
from aquachat.vehicle.sim import VehicleSpec, simulate
from aquachat.vehicle.thruster_config import BLUEROV2_K, thrust_bounds
from aquachat.vehicle.thrusters import (
    ThrusterFault,
    ThrusterParams,
    health_at,
    saturate,
    thruster_power,
)


def test_first_order_lag_step_response():
    ph = Physics(1, dt=0.01, substeps=1)
    ph.set_pose(0, [0, 0, -3], 0.0)
    cmd = np.array([[10.0, 0, 0, 0, 0, 0]])
    tau = ThrusterParams().time_constant_s
    for _ in range(int(round(tau / 0.01))):
        ph.step(cmd)
    assert ph.thrust[0, 0] == pytest.approx(10.0 * (1 - math.exp(-1.0)), rel=1e-4)
    for _ in range(200):
        ph.step(cmd)
    assert ph.thrust[0, 0] == pytest.approx(10.0 * (1 - math.exp(-11.0)), rel=1e-6)


def test_saturation_at_t200_limits():
    ph = Physics(1)
    ph.set_pose(0, [0, 0, -3], 0.0)
    cmd = np.array([[100.0, -100.0, 0, 0, 100.0, -100.0]])
    for _ in range(100):
        applied = ph.step(cmd)
    assert np.allclose(applied, [[51.4, -39.9, 0, 0, 51.4, -39.9]])
    assert ph.thrust.max() <= 51.4 and ph.thrust.min() >= -39.9


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-200, 200), min_size=6, max_size=6),
    st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6),
)
def test_bounds_always_hold(cmd, health):
    ph = Physics(1)
    ph.set_pose(0, [0, 0, -3], 0.0)
    ph.set_health(0, health)
    lo, hi = thrust_bounds(health)
    for _ in range(20):
        applied = ph.step(np.array([cmd]))
        assert np.all(applied[0] >= lo) and np.all(applied[0] <= hi)
        assert np.all(ph.thrust[0] >= lo - 1e-12) and np.all(ph.thrust[0] <= hi + 1e-12)


def test_failed_thruster_is_exactly_zero_from_fault_onset():
    helix = HelixTrajectory(pitch=0.5, speed=0.25)
    spec = VehicleSpec(helix, faults=(ThrusterFault(2, at_s=3.0), ThrusterFault(5, at_s=3.0)))
    r = simulate([spec], duration=8.0)[0]
    before = r.t < 3.0
    after = r.t >= 3.0
    assert np.any(np.abs(r.thrust[before][:, [1, 4]]) > 0.01)  # they were working
    assert np.all(r.thrust[after][:, [1, 4]] == 0.0)
    assert np.all(r.thrust_cmd[after][:, [1, 4]] == 0.0)
    assert np.all(r.health[after][:, [1, 4]] == 0.0)


def test_degraded_thruster_range_scales():
    ph = Physics(1)
    ph.set_health(0, [0.5, 1, 1, 1, 1, 1])
    for _ in range(200):
        ph.step(np.array([[100.0, 0, 0, 0, 0, 0]]))
    assert ph.thrust[0, 0] == pytest.approx(0.5 * 51.4, rel=1e-6)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6), st.sampled_from([(), (2,), (2, 5)]))
def test_allocation_reproduces_attainable_wrench(frac, failed):
    health = np.ones(6)
    for f in failed:
        health[f - 1] = 0.0
    lo, hi = thrust_bounds(health)
    u0 = np.where(np.array(frac) >= 0, np.array(frac) * hi, -np.array(frac) * lo)
    tau = BLUEROV2_K @ u0
    alloc = ThrustAllocator(BLUEROV2_K, lo, hi)
    u = alloc.solve(tau)
    assert np.allclose(BLUEROV2_K @ u, tau, atol=1e-7)
    assert np.all(u >= lo - 1e-12) and np.all(u <= hi + 1e-12)
    assert np.all(u[health == 0] == 0.0)


def test_health_schedule_and_fault_validation():
    faults = [ThrusterFault(3, at_s=5.0, health=0.5), ThrusterFault(3, at_s=10.0, health=0.0)]
    assert health_at(0.0, faults)[2] == 1.0
    assert health_at(5.0, faults)[2] == 0.5
    assert health_at(12.0, faults)[2] == 0.0
    with pytest.raises(ValueError, match="thruster = 7 is outside the limit 1..6"):
        ThrusterFault(7)
    with pytest.raises(ValueError, match=r"health = 1.5 is outside the limit \[0, 1\]"):
        ThrusterFault(1, health=1.5)
    with pytest.raises(ValueError, match="at_s"):
        ThrusterFault(1, at_s=-1.0)


def test_power_fit():
    p = thruster_power([0.0, 4.0, -4.0, 51.4])
    assert p[0] == 0.0
    assert p[1] == pytest.approx(8.0)
    assert p[2] == pytest.approx(1.45 * 8.0)
    assert p[3] == pytest.approx(51.4**1.5)
    assert np.all(np.diff(thruster_power(np.linspace(0, 50, 20))) > 0)


def test_saturate_clips():
    out = saturate([5.0, -5.0, 1.0], [-1.0, -1.0, 0.0], [1.0, 1.0, 0.0])
    assert np.array_equal(out, [1.0, -1.0, 0.0])
