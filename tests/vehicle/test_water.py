"""Water as water (relative velocity in damping and added-mass Coriolis) and model error."""

from __future__ import annotations

import numpy as np
import pytest

from aquachat.vehicle.current import WaterCurrent
from aquachat.vehicle.dynamics import dynamics
from aquachat.vehicle.params import NET_BUOYANCY_SCALE, BlueROV2Params
from aquachat.vehicle.physics import Physics
from aquachat.vehicle.thrusters import ThrusterParams

P = BlueROV2Params()


def _drift(current: WaterCurrent, seconds: float, yaw: float = 0.3, depth: float = 3.0):
    ph = Physics(1)
    ph.set_pose(0, [0.0, 0.0, -depth], yaw)
    gust = current.start_gusts(1, np.random.default_rng(0))
    rng = np.random.default_rng(1)
    for _ in range(int(round(seconds / ph.dt))):
        current.velocity_into(ph.eta, gust, ph.dt, rng, ph.water_buffer)
        ph.step(np.zeros((1, 6)))
    return ph


def test_no_thrust_in_uniform_current_drifts_with_the_water():
    cur = WaterCurrent(velocity=(0.3, -0.2, 0.0))
    ph = _drift(cur, 60.0)
    # over-ground velocity in NED equals the water's: the relative velocity goes to 0
    from aquachat.vehicle.dynamics import rotation_matrix

    r = rotation_matrix(*ph.eta[0, 3:6])
    v_ned = r @ ph.nu[0, :3]
    assert v_ned == pytest.approx(cur.velocity_ned, abs=1e-4)
    assert np.max(np.abs(ph.nu[0, 3:])) < 1e-5  # an irrotational current turns nothing
    assert np.max(np.abs(ph.eta[0, 3:5])) < 1e-4  # and tilts nothing


def test_at_rest_in_still_water_stays_at_rest():
    ph = _drift(WaterCurrent(), 30.0)
    assert np.max(np.abs(ph.nu)) < 1e-12
    assert np.max(np.abs(ph.eta[0, :3] - [0.0, 0.0, 3.0])) < 1e-12


def test_still_water_is_the_still_water_model_exactly():
    rng = np.random.default_rng(3)
    for _ in range(20):
        eta = rng.normal(size=6) * 0.4
        nu = rng.normal(size=6)
        tau = rng.normal(size=6) * 5
        a = dynamics(eta, nu, tau, P)
        b = dynamics(eta, nu, tau, P, water_velocity=np.zeros(3))
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_moving_with_the_water_feels_no_drag():
    # a vehicle moving at exactly the water's velocity (level, not turning) is not accelerated
    vc = np.array([0.2, 0.4, 0.05])
    eta = np.array([0.0, 0.0, 4.0, 0.0, 0.0, 0.7])
    from aquachat.vehicle.dynamics import rotation_matrix

    nu = np.zeros(6)
    nu[:3] = rotation_matrix(0.0, 0.0, 0.7).T @ vc
    _, nd = dynamics(eta, nu, np.zeros(6), P, water_velocity=vc)
    assert np.max(np.abs(nd)) < 1e-12


def test_drag_follows_relative_velocity():
    vc = np.array([0.5, 0.0, 0.0])
    _, nd_still = dynamics(np.zeros(6), np.zeros(6), np.zeros(6), P)
    _, nd_cur = dynamics(np.zeros(6), np.zeros(6), np.zeros(6), P, water_velocity=vc)
    assert nd_still[0] == 0.0
    # at rest in a 0.5 m/s head-on flow: drag -(X_u + X_|u|u |u_r|) u_r pushes downstream
    expected = -(P.linear_damping[0] + P.quadratic_damping[0] * 0.5) * 0.5 / P.mass_matrix[0, 0]
    assert nd_cur[0] == pytest.approx(expected, rel=0.05)  # M couples surge and pitch slightly


def test_depth_profiles_and_gusts():
    power = WaterCurrent(velocity=(0.3, 0.0, 0.0), profile="power", seabed_depth_m=20.0)
    f = power.profile_factor(np.array([0.0, 10.0, 20.0, 25.0]))
    assert f[0] == 1.0 and f[1] == pytest.approx(0.5 ** (1 / 7)) and f[2] == 0.0 and f[3] == 0.0
    lin = WaterCurrent(velocity=(0.3, 0.0, 0.0), profile="linear", seabed_depth_m=20.0)
    assert lin.profile_factor(10.0) == pytest.approx(1.0 - 0.7 * 0.5)
    g = WaterCurrent(gust_std=0.1, gust_time_constant=5.0)
    rng = np.random.default_rng(0)
    state = g.start_gusts(1, rng)
    samples = []
    for _ in range(20000):
        g.advance_gusts(state, 0.5, rng)
        samples.append(state[0].copy())
    assert np.std(samples) == pytest.approx(0.1, rel=0.1)
    with pytest.raises(ValueError, match="Generator"):
        g.velocity_into(np.zeros((1, 6)), np.zeros((1, 2)), 0.02, None, np.zeros((1, 3)))
    with pytest.raises(ValueError, match="profile"):
        WaterCurrent(profile="log")  # type: ignore[arg-type]


def test_perturbed_params_differ_within_the_bound_and_are_seeded():
    a = P.perturbed(np.random.default_rng(5), 0.3)
    b = P.perturbed(np.random.default_rng(5), 0.3)
    assert a == b
    assert a != P
    pairs = [(a.mass, P.mass)]
    pairs += list(zip(a.inertia, P.inertia, strict=True))
    pairs += list(zip(a.added_mass, P.added_mass, strict=True))
    pairs += list(zip(a.linear_damping, P.linear_damping, strict=True))
    pairs += list(zip(a.quadratic_damping, P.quadratic_damping, strict=True))
    pairs += [(a.z_g, P.z_g)]
    for got, nominal in pairs:
        if nominal == 0.0:
            assert got == 0.0
        else:
            assert 0.7 <= got / nominal <= 1.3
            assert got != nominal
    trim = a.buoyancy_force / a.weight - 1.0
    assert 0.0 < abs(trim) <= 0.3 * NET_BUOYANCY_SCALE
    assert P.perturbed(np.random.default_rng(1), 0.0) == BlueROV2Params(buoyancy=P.weight)
    with pytest.raises(ValueError, match="fraction"):
        P.perturbed(np.random.default_rng(1), 1.5)


def test_perturbed_thrusters_change_lag_and_delivered_thrust():
    t = ThrusterParams().perturbed(np.random.default_rng(2), 0.3)
    assert np.all(np.abs(t.time_constants / 0.2 - 1.0) <= 0.3)
    c = t.thrust_coefficients
    assert np.all(np.abs(c - 1.0) <= 0.3) and np.all(c != 1.0)
    # the plant delivers c times the command: a pure heave command on thruster 5
    ph = Physics(1, thrusters=t)
    ph.set_pose(0, [0.0, 0.0, -5.0], 0.0)
    nominal = Physics(1)
    nominal.set_pose(0, [0.0, 0.0, -5.0], 0.0)
    cmd = np.zeros((1, 6))
    cmd[0, 4] = 10.0
    for _ in range(200):
        ph.step(cmd.copy())
        nominal.step(cmd.copy())
    assert ph.thrust[0, 4] == pytest.approx(10.0, rel=1e-3)  # the lag state is the command's
    assert ph.nu[0, 2] != pytest.approx(nominal.nu[0, 2], rel=1e-3)
