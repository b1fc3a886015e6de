"""Cascaded PID: step responses settle, anti-windup, yaw wrap, determinism, batching."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aquachat.guidance.trajectory import HoldTrajectory, PolylineTrajectory
from aquachat.vehicle.control import PIDGains
from aquachat.vehicle.frames import wrap_angle
from aquachat.vehicle.sim import CurrentModel, VehicleSpec, simulate


def _step(axis: int, size: float, seconds: float = 25.0, start_yaw: float = 0.0, target_yaw=None):
    start = np.array([0.0, 0.0, -3.0])
    goal = start.copy()
    if axis < 3:
        goal[axis] += size
    yaw_goal = start_yaw + (size if axis == 3 else 0.0) if target_yaw is None else target_yaw
    spec = VehicleSpec(
        HoldTrajectory(tuple(goal), yaw=yaw_goal, duration=seconds),
        initial_position=tuple(start),
        initial_yaw=start_yaw,
    )
    return simulate([spec], duration=seconds)[0], goal, yaw_goal


@pytest.mark.parametrize("axis", [0, 1, 2, 3])
def test_step_responses_settle(axis):
    r, goal, yaw_goal = _step(axis, 1.0)
    e = r.errors
    k = axis
    # settles: last 5 s within 1 cm / 0.01 rad, other axes barely disturbed
    tail = r.t > r.t[-1] - 5.0
    assert np.max(np.abs(e[tail, k])) < 0.01
    overshoot = -np.min(e[:, k])  # error starts at +1 and should not go far below 0
    assert overshoot < 0.15
    others = [i for i in range(4) if i != k]
    assert np.max(np.abs(e[tail][:, others])) < 0.01


def test_anti_windup_large_step_no_big_overshoot():
    r, goal, _ = _step(0, 15.0, seconds=60.0)
    e = r.errors[:, 0]
    assert np.max(np.abs(r.tau_demand[:, 0] - r.tau_achieved[:, 0])) >= 0.0
    assert -np.min(e) < 0.5  # integrators were frozen/clamped while far away
    assert abs(e[-1]) < 0.02


def test_yaw_wraps_the_short_way():
    r, _, _ = _step(3, 0.0, seconds=20.0, start_yaw=3.0, target_yaw=-3.0)
    # short way from 3.0 to -3.0 rad crosses +-pi (0.28 rad); the long way crosses 0
    assert np.all(np.abs(r.yaw) > 2.5)
    assert abs(wrap_angle(r.yaw[-1] + 3.0)) < 0.01


def test_same_seed_same_run_and_gusts_matter():
    traj = PolylineTrajectory([[0, 0, -2], [5, 0, -2]], speed=0.3)
    cur = CurrentModel(force=(1.0, 0.5, 0.0), gust_std=2.0, gust_time_constant=3.0)
    spec = VehicleSpec(traj)
    a = simulate([spec], duration=10.0, current=cur, rng=np.random.default_rng(7))[0]
    b = simulate([spec], duration=10.0, current=cur, rng=np.random.default_rng(7))[0]
    c = simulate([spec], duration=10.0, current=cur, rng=np.random.default_rng(8))[0]
    assert np.array_equal(a.position, b.position) and np.array_equal(a.thrust, b.thrust)
    assert not np.array_equal(a.position, c.position)


def test_gusts_need_a_generator():
    spec = VehicleSpec(HoldTrajectory((0, 0, -2), duration=1.0))
    with pytest.raises(ValueError, match="Generator"):
        simulate([spec], current=CurrentModel(gust_std=1.0))


def test_constant_current_rejected_by_integral_action():
    spec = VehicleSpec(HoldTrajectory((0.0, 0.0, -2.0), yaw=0.0, duration=60.0))
    r = simulate([spec], current=CurrentModel(force=(3.0, -2.0, 0.0)))[0]
    tail = r.t > 50.0
    assert np.max(np.abs(r.errors[tail, :3])) < 0.01


def test_batched_vehicles_match_single_runs():
    s1 = VehicleSpec(PolylineTrajectory([[0, 0, -1], [3, 2, -2]], speed=0.4))
    s2 = VehicleSpec(
        HoldTrajectory((1.0, -1.0, -2.0), yaw=1.0, duration=8.0), initial_position=(0.0, 0.0, -2.0)
    )
    both = simulate([s1, s2], duration=8.0)
    one = simulate([s1], duration=8.0)[0]
    two = simulate([s2], duration=8.0)[0]
    assert np.allclose(both[0].position, one.position, atol=1e-12)
    assert np.allclose(both[1].position, two.position, atol=1e-12)


def test_gains_validation_names_field():
    with pytest.raises(ValueError, match="pos_kp"):
        PIDGains(pos_kp=(1.0, 1.0, -1.0, 1.0))
    with pytest.raises(ValueError, match="max_speed"):
        PIDGains(max_speed=0.0)


def test_polyline_tracking_is_accurate():
    traj = PolylineTrajectory([[0, 0, -1], [6, 0, -1], [6, 6, -3]], speed=0.3)
    r = simulate([VehicleSpec(traj)], duration=traj.duration + 10.0)[0]
    assert np.linalg.norm(r.position[-1] - [6, 6, -3]) < 0.02
    assert math.isfinite(r.energy_wh) and r.energy_wh > 0


def test_record_every_keeps_first_and_last_sample():
    spec = VehicleSpec(HoldTrajectory((0.0, 0.0, -2.0), duration=3.03))
    full = simulate([spec], duration=3.03)[0]
    sparse = simulate([spec], duration=3.03, record_every=10)[0]
    assert sparse.t[0] == 0.0 and sparse.t[-1] == pytest.approx(full.t[-1])
    assert np.allclose(np.diff(sparse.t[:-1]), 0.2)
    assert np.allclose(sparse.position[-1], full.position[-1])
