"""The helical inspection trajectory and the polyline trajectory (scenario frame)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.guidance import (
    HelixTrajectory,
    PolylineTrajectory,
    SequenceTrajectory,
    Trajectory,
)
from aquachat.vehicle.frames import wrap_angle


def test_benchmark_helix_geometry_and_timing():
    h = HelixTrajectory(center=(0.0, 0.0), radius=3.0, pitch=0.5, speed=0.25)
    assert isinstance(h, Trajectory)
    assert h.n_turns == pytest.approx(10.0)
    assert h.length == pytest.approx(10 * math.hypot(2 * math.pi * 3.0, 0.5))
    assert h.duration == pytest.approx(h.length / 0.25)
    ts = np.linspace(0.0, h.duration, 2001)
    pos = np.array([h.sample(t)[0] for t in ts])
    assert np.allclose(np.hypot(pos[:, 0], pos[:, 1]), 3.0)
    assert pos[0] == pytest.approx([3.0, 0.0, 0.0])
    assert pos[-1] == pytest.approx([3.0, 0.0, -5.0], abs=1e-9)
    assert np.all(np.diff(pos[:, 2]) < 0)  # top to bottom
    # one turn per 0.5 m of descent
    theta = np.unwrap(np.arctan2(pos[:, 1], pos[:, 0]))
    assert (theta[-1] - theta[0]) == pytest.approx(2 * math.pi * 10)


def test_velocity_and_yaw_rate_are_derivatives():
    h = HelixTrajectory(center=(20.0, -20.0), pitch=0.5, speed=0.25, theta0=0.7)
    for t in (1.0, 100.0, 500.0):
        p0, v, y0, r = h.sample(t)
        p1, _, y1, _ = h.sample(t + 1e-4)
        pm, _, ym, _ = h.sample(t - 1e-4)
        assert np.allclose((p1 - pm) / 2e-4, v, atol=1e-7)
        assert wrap_angle(y1 - ym) / 2e-4 == pytest.approx(r, rel=1e-6)
        assert np.linalg.norm(v) == pytest.approx(0.25)


def test_heading_points_at_the_net_centre():
    h = HelixTrajectory(center=(-20.0, 20.0))
    for t in np.linspace(0, h.duration, 37):
        p, _, yaw, _ = h.sample(t)
        to_c = math.atan2(20.0 - p[1], -20.0 - p[0])
        assert abs(wrap_angle(to_c - yaw)) < 1e-9


def test_bottom_to_top_and_clockwise():
    h = HelixTrajectory(direction="bottom-to-top", ccw=False)
    p0 = h.sample(0.0)[0]
    p1 = h.sample(h.duration)[0]
    assert p0[2] == pytest.approx(-5.0) and p1[2] == pytest.approx(0.0)
    assert h.sample(1.0)[3] < 0 and h.vertical_speed > 0


def test_clamped_outside_the_time_range():
    h = HelixTrajectory()
    p, v, _, r = h.sample(h.duration + 50.0)
    assert np.allclose(p, h.sample(h.duration)[0]) and np.all(v == 0) and r == 0.0
    p, v, _, r = h.sample(-3.0)
    assert np.allclose(p, h.start) and np.all(v == 0)


@settings(max_examples=40, deadline=None)
@given(
    st.floats(0.5, 10.0),
    st.floats(0.1, 2.0),
    st.floats(0.05, 1.0),
    st.floats(0.0, 1.0),
    st.booleans(),
)
def test_speed_along_path_is_constant(radius, pitch, speed, frac, ccw):
    h = HelixTrajectory(radius=radius, pitch=pitch, speed=speed, ccw=ccw)
    _, v, _, r = h.sample(frac * h.duration)
    assert np.linalg.norm(v) == pytest.approx(speed, rel=1e-9)
    assert abs(r) * radius == pytest.approx(math.hypot(v[0], v[1]), rel=1e-9)


def test_validation_names_field_and_limit():
    with pytest.raises(ValueError, match="radius"):
        HelixTrajectory(radius=0.0)
    with pytest.raises(ValueError, match="direction"):
        HelixTrajectory(direction="sideways")
    with pytest.raises(ValueError, match="z_bottom"):
        HelixTrajectory(z_top=-5.0, z_bottom=0.0)


def test_polyline_constant_speed_and_endpoints():
    w = [[0, 0, 0], [3, 4, 0], [3, 4, -2]]
    tr = PolylineTrajectory(w, speed=0.5)
    assert tr.length == pytest.approx(7.0) and tr.duration == pytest.approx(14.0)
    p, v, yaw, _ = tr.sample(5.0)
    assert np.allclose(p, [1.5, 2.0, 0.0]) and np.linalg.norm(v) == pytest.approx(0.5)
    assert yaw == pytest.approx(math.atan2(4, 3))
    p, v, yaw2, _ = tr.sample(100.0)
    assert np.allclose(p, [3, 4, -2]) and np.all(v == 0)
    assert yaw2 == pytest.approx(yaw)  # vertical leg keeps the last horizontal heading
    with pytest.raises(ValueError, match="speed"):
        PolylineTrajectory(w, speed=0.0)


def test_sequence_trajectory_chains_legs():
    leg1 = PolylineTrajectory([[0, 0, 0], [3, 0, 0]], speed=1.0)
    leg2 = HelixTrajectory(center=(0.0, 0.0), radius=3.0, pitch=1.0, z_bottom=-2.0, speed=0.5)
    seq = SequenceTrajectory([leg1, leg2])
    assert isinstance(seq, Trajectory)
    assert seq.duration == pytest.approx(3.0 + leg2.duration)
    assert np.allclose(seq.sample(1.5)[0], [1.5, 0, 0])
    assert np.allclose(seq.sample(3.0 + 10.0)[0], leg2.sample(10.0)[0])
    assert np.allclose(seq.sample(1e6)[0], leg2.sample(leg2.duration)[0])
    with pytest.raises(ValueError, match="at least one"):
        SequenceTrajectory([])
