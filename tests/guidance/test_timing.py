"""Trapezoidal timing along a polyline."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.guidance.timing import SpeedProfile, TrapezoidalPolylineTrajectory, wrap_angle
from aquachat.guidance.trajectory import Trajectory

L_SHAPE = np.array([[0.0, 0.0, -1.0], [10.0, 0.0, -1.0], [10.0, 5.0, -1.0], [10.0, 5.0, -3.0]])


def test_trapezoid_duration_and_phases() -> None:
    p = SpeedProfile(length=20.0, speed=1.0, accel=0.5)
    assert p.peak_speed == 1.0 and p.t_accel == pytest.approx(2.0)
    assert p.duration == pytest.approx(20.0 / 1.0 + 1.0 / 0.5)
    assert p(1.0) == pytest.approx((0.25, 0.5))
    assert p(p.duration) == (20.0, 0.0)
    assert p(-1.0) == (0.0, 0.0)


def test_triangle_when_short() -> None:
    p = SpeedProfile(length=1.0, speed=2.0, accel=1.0)
    assert p.peak_speed == pytest.approx(1.0)  # sqrt(a L)
    assert p.t_cruise == 0.0 and p.duration == pytest.approx(2.0)


@settings(max_examples=80, deadline=None)
@given(
    length=st.floats(0.0, 200.0),
    speed=st.floats(0.05, 3.0),
    accel=st.floats(0.02, 2.0),
)
def test_profile_limits_and_continuity(length, speed, accel) -> None:
    p = SpeedProfile(length, speed, accel)
    t = np.linspace(-0.5, p.duration + 0.5, 801)
    sv = np.array([p(x) for x in t])
    s, v = sv[:, 0], sv[:, 1]
    assert np.all(np.diff(s) >= -1e-9)
    assert np.all(v <= speed + 1e-9) and np.all(v >= 0)
    assert s[-1] == pytest.approx(length) and s[0] == 0.0
    dt = t[1] - t[0]
    assert np.all(np.abs(np.diff(v)) <= accel * dt + 1e-9)  # |dv/dt| <= accel
    # ds/dt = v (trapezoid rule on the samples)
    assert np.allclose(np.diff(s), 0.5 * (v[1:] + v[:-1]) * dt, atol=accel * dt * dt + 1e-9)


def test_polyline_trajectory_contract() -> None:
    tr = TrapezoidalPolylineTrajectory(L_SHAPE, speed=0.5, accel=0.1)
    assert isinstance(tr, Trajectory)
    assert tr.length == pytest.approx(17.0)
    p0, v0, y0, _ = tr.sample(0.0)
    p1, v1, _, _ = tr.sample(tr.duration)
    np.testing.assert_allclose(p0, L_SHAPE[0])
    np.testing.assert_allclose(p1, L_SHAPE[-1], atol=1e-12)
    assert np.all(v0 == 0) and np.all(v1 == 0)
    assert y0 == pytest.approx(0.0)
    # cruising along the second leg: heading +y at 0.5 m/s
    t = (10.0 + 2.5) / 0.5 + 0.5 * 0.5 / 0.1  # s = 12.5 m (after the 5 s acceleration)
    p, v, yaw, rate = tr.sample(t)
    np.testing.assert_allclose(p, [10.0, 2.5, -1.0], atol=1e-9)
    np.testing.assert_allclose(v, [0.0, 0.5, 0.0], atol=1e-12)
    assert yaw == pytest.approx(math.pi / 2) and rate == 0.0
    # the vertical leg keeps the last horizontal heading
    _, v, yaw, _ = tr.sample(tr.duration - 1.0)
    assert v[2] < 0 and yaw == pytest.approx(math.pi / 2)


def test_velocity_is_the_derivative_of_position() -> None:
    tr = TrapezoidalPolylineTrajectory(L_SHAPE, speed=0.5, accel=0.1)
    h = 1e-4
    for t in np.linspace(0.3, tr.duration - 0.3, 37):
        pa, _, _, _ = tr.sample(t - h)
        pb, _, _, _ = tr.sample(t + h)
        _, v, _, _ = tr.sample(t)
        fd = (pb - pa) / (2 * h)
        if np.linalg.norm(fd - v) > 1e-3:  # only at a corner
            assert min(np.linalg.norm(tr.sample(t)[0] - w) for w in L_SHAPE) < 0.5 * h * 10
        else:
            np.testing.assert_allclose(fd, v, atol=1e-3)


def test_final_heading_blend() -> None:
    w = np.array([[0.0, 0.0, -1.0], [10.0, 0.0, -1.0]])
    tr = TrapezoidalPolylineTrajectory(w, speed=1.0, accel=0.5, final_yaw=math.pi / 2)
    _, _, y_end, r_end = tr.sample(tr.duration)
    assert y_end == pytest.approx(math.pi / 2) and r_end == 0.0
    _, _, y_cruise, _ = tr.sample(5.0)
    assert y_cruise == pytest.approx(0.0)
    h = 1e-5
    for t in np.linspace(tr.profile.t_decel_start + 0.1, tr.duration - 0.1, 9):
        fd = wrap_angle(tr.sample(t + h)[2] - tr.sample(t - h)[2]) / (2 * h)
        assert tr.sample(t)[3] == pytest.approx(fd, rel=1e-4, abs=1e-6)


def test_single_point_and_errors() -> None:
    tr = TrapezoidalPolylineTrajectory([[1.0, 2.0, -3.0]], speed=1.0, accel=1.0, final_yaw=1.0)
    assert tr.duration == 0.0
    p, v, yaw, _ = tr.sample(3.0)
    np.testing.assert_allclose(p, [1, 2, -3])
    assert yaw == pytest.approx(1.0) and np.all(v == 0)
    with pytest.raises(ValueError, match="speed"):
        TrapezoidalPolylineTrajectory(L_SHAPE, speed=0.0, accel=1.0)
    with pytest.raises(ValueError, match="accel"):
        TrapezoidalPolylineTrajectory(L_SHAPE, speed=1.0, accel=-1.0)
    with pytest.raises(ValueError, match="shape"):
        TrapezoidalPolylineTrajectory(np.zeros((3, 2)), speed=1.0, accel=1.0)
