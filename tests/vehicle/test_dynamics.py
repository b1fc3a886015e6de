"""Physics of the 6-DOF BlueROV2 model: equilibrium, energy, steady speed, frames, divergence."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.vehicle.dynamics import (
    dynamics,
    kinetic_energy,
    potential_energy,
    rk4_step,
    rotation_matrix,
)
from aquachat.vehicle.frames import (
    ned_to_scenario_position,
    ned_to_scenario_yaw,
    scenario_to_ned_position,
    scenario_to_ned_yaw,
    wrap_angle,
)
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.physics import Physics, SimulationDivergedError

P = BlueROV2Params()


def _free_run(eta0, nu0, seconds, params=P, dt=0.01, force=None):
    """Integrate without thrusters (force applied directly through K = I)."""
    eta = np.array([eta0], dtype=float)
    nu = np.array([nu0], dtype=float)
    f = np.zeros((1, 6)) if force is None else np.array([force], dtype=float)
    thr = f.copy()
    kmat = np.eye(6)[None].copy()
    traj = [(eta[0].copy(), nu[0].copy())]
    for _ in range(int(round(seconds / dt))):
        st_ = rk4_step(
            eta, nu, thr, f.copy(), np.zeros((1, 6)), kmat, np.full(6, 0.2), params, dt, substeps=1
        )
        assert st_[0] == 0
        traj.append((eta[0].copy(), nu[0].copy()))
    return traj


def test_params_table_values_and_documented_extras():
    assert P.mass == 11.26
    assert P.inertia == (0.30, 0.63, 0.58)
    assert P.added_mass == (1.72, 0.0, 5.47, 0.0, 1.25, 0.40)
    assert P.linear_damping == (-11.74, -20.0, -31.87, -25.0, -44.91, -5.0)
    assert P.quadratic_damping[:3] == (-18.18, -21.66, -36.99)
    assert P.quadratic_damping[3:] == (-1.55, -1.55, -1.55)
    assert P.z_g == 0.02
    assert P.buoyancy_force == pytest.approx(P.weight)


def test_mass_matrix_fossen_cg_offset():
    m = P.rigid_body_mass_matrix
    mz = P.mass * P.z_g
    assert np.allclose(m, m.T)
    assert m[0, 4] == pytest.approx(mz) and m[4, 0] == pytest.approx(mz)
    assert m[1, 3] == pytest.approx(-mz) and m[3, 1] == pytest.approx(-mz)
    assert m[0, 5] == 0.0 and m[1, 4] == 0.0  # the paper's appendix slots are a typo
    assert np.all(np.linalg.eigvalsh(P.mass_matrix) > 0)


def test_bad_params_name_the_field():
    with pytest.raises(ValueError, match="mass"):
        BlueROV2Params(mass=-1.0)
    with pytest.raises(ValueError, match="linear_damping"):
        BlueROV2Params(linear_damping=(1.0, 0, 0, 0, 0, 0))


def test_at_rest_with_neutral_buoyancy_stays_put():
    ph = Physics(1)
    ph.set_pose(0, [3.0, 0.0, -2.0], 1.0)
    eta0 = ph.eta.copy()
    for _ in range(3000):  # 60 s
        ph.step(np.zeros((1, 6)))
    assert np.max(np.abs(ph.eta - eta0)) < 1e-12
    assert np.max(np.abs(ph.nu)) < 1e-12


def test_buoyant_vehicle_rises():
    light = BlueROV2Params(buoyancy=BlueROV2Params().weight + 2.0)
    _, nd = dynamics(np.zeros(6), np.zeros(6), np.zeros(6), light)
    assert nd[2] < 0.0  # NED: negative heave acceleration = upwards


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6),
    st.floats(-0.5, 0.5),
    st.floats(-0.5, 0.5),
)
def test_energy_only_decays_without_thrust(nu0, phi0, th0):
    nu0 = np.array(nu0) * np.array([1.0, 1.0, 1.0, 2.0, 2.0, 2.0])
    traj = _free_run([0, 0, 5, phi0, th0, 0.3], nu0, 3.0, dt=0.005)
    e = np.array([kinetic_energy(n, P) + potential_energy(et, P) for et, n in traj])
    assert np.all(np.diff(e) <= 1e-9 * max(1.0, e[0]))
    assert e[-1] < e[0] or e[0] == 0.0


def test_kinetic_energy_only_decays_without_restoring_offset():
    p0 = BlueROV2Params(r_g=(0.0, 0.0, 0.0))
    traj = _free_run([0, 0, 5, 0, 0, 0], [0.8, -0.5, 0.3, 1.0, -1.0, 0.7], 3.0, params=p0)
    ke = np.array([kinetic_energy(n, p0) for _, n in traj])
    assert np.all(np.diff(ke) < 0.0)


def test_coriolis_does_no_work():
    rng = np.random.default_rng(0)
    for _ in range(20):
        nu = rng.normal(size=6)
        # with no damping and no restoring force, d/dt KE = nu^T tau = 0 for tau = 0
        p = BlueROV2Params(linear_damping=(0,) * 6, quadratic_damping=(0,) * 6, r_g=(0, 0, 0))
        _, nd = dynamics(np.zeros(6), nu, np.zeros(6), p)
        assert abs(nu @ p.mass_matrix @ nd) < 1e-10


@pytest.mark.parametrize(("dof", "force"), [(0, 20.0), (0, -10.0), (1, 15.0), (2, 8.0)])
def test_constant_force_reaches_damping_steady_speed(dof, force):
    f = np.zeros(6)
    f[dof] = force
    traj = _free_run([0, 0, 5, 0, 0, 0], np.zeros(6), 20.0, force=f, dt=0.01)
    v = traj[-1][1][dof]
    assert v == pytest.approx(P.steady_speed(dof, force), rel=1e-3)


def test_constant_yaw_moment_reaches_steady_rate():
    f = np.array([0, 0, 0, 0, 0, 2.0])
    traj = _free_run([0, 0, 5, 0, 0, 0], np.zeros(6), 20.0, force=f)
    assert traj[-1][1][5] == pytest.approx(P.steady_speed(5, 2.0), rel=1e-3)


def test_roll_restoring_moment_and_last_entry_of_g():
    _, nd = dynamics([0, 0, 0, 0.3, 0, 0], np.zeros(6), np.zeros(6), P)
    assert nd[3] < 0.0  # rolled starboard-down -> restoring moment back
    _, nd2 = dynamics([0, 0, 0, 0.3, 0.2, 0], np.zeros(6), np.zeros(6), P)
    g = -(P.mass_matrix @ nd2)  # at rest M nu_dot = -g(eta)
    assert abs(g[5]) < 1e-12  # Fossen: no yaw restoring moment for a z_g-only offset
    assert g[3] == pytest.approx(P.z_g * P.weight * math.cos(0.2) * math.sin(0.3))
    assert g[4] == pytest.approx(P.z_g * P.weight * math.sin(0.2))
    assert np.allclose(g[:3], 0.0, atol=1e-12)  # neutral buoyancy


def test_dynamics_vectorised_matches_rows():
    rng = np.random.default_rng(1)
    eta = rng.normal(size=(4, 3, 6)) * 0.3
    nu = rng.normal(size=(4, 3, 6))
    tau = rng.normal(size=(4, 3, 6)) * 5
    ed, nd = dynamics(eta, nu, tau, P)
    assert ed.shape == nd.shape == (4, 3, 6)
    e1, n1 = dynamics(eta[2, 1], nu[2, 1], tau[2, 1], P)
    assert np.allclose(ed[2, 1], e1) and np.allclose(nd[2, 1], n1)


def test_kinematics_use_zyx_rotation():
    eta = np.array([0, 0, 0, 0.2, -0.3, 1.1])
    nu = np.array([0.5, -0.2, 0.1, 0.0, 0.0, 0.0])
    ed, _ = dynamics(eta, nu, np.zeros(6), P)
    r = rotation_matrix(0.2, -0.3, 1.1)
    assert np.allclose(r @ r.T, np.eye(3))
    assert np.linalg.det(r) == pytest.approx(1.0)
    assert np.allclose(ed[:3], r @ nu[:3])
    # pure yaw: body x at psi = 90 deg (NED) points east
    ed2, _ = dynamics([0, 0, 0, 0, 0, math.pi / 2], [1, 0, 0, 0, 0, 0], np.zeros(6), P)
    assert np.allclose(ed2[:3], [0, 1, 0], atol=1e-12)


@settings(max_examples=50, deadline=None)
@given(
    st.lists(st.floats(-100, 100), min_size=3, max_size=3),
    st.floats(-10, 10),
)
def test_frames_round_trip(p, yaw):
    p = np.array(p)
    assert np.allclose(ned_to_scenario_position(scenario_to_ned_position(p)), p)
    y2 = ned_to_scenario_yaw(scenario_to_ned_yaw(yaw))
    assert abs(wrap_angle(y2 - yaw)) < 1e-9


def test_frames_axes():
    # east in the scenario frame is +y in NED; up is -z
    assert np.allclose(scenario_to_ned_position([1.0, 2.0, -3.0]), [2.0, 1.0, 3.0])
    assert scenario_to_ned_yaw(0.0) == pytest.approx(math.pi / 2)  # facing east
    assert scenario_to_ned_yaw(math.pi / 2) == pytest.approx(0.0)  # facing north


def test_divergence_check_raises_on_nan_and_runaway():
    ph = Physics(1)
    ph.nu[0, 0] = float("nan")
    with pytest.raises(SimulationDivergedError, match="non-finite"):
        ph.step(np.zeros((1, 6)))
    ph2 = Physics(1, max_speed=0.5)
    with pytest.raises(SimulationDivergedError, match="speed .* exceeds the limit 0.5"):
        for _ in range(2000):
            ph2.step(np.array([[51.4, 51.4, -39.9, -39.9, 0, 0]]))


def test_compiled_rotation_entries_match_the_array_rotation():
    from aquachat.vehicle.dynamics import rotation_entries, rotation_matrix

    rng = np.random.default_rng(7)
    for phi, theta, psi in rng.uniform(-3.1, 3.1, size=(50, 3)):
        got = np.array(rotation_entries(phi, theta, psi)).reshape(3, 3)
        np.testing.assert_allclose(got, rotation_matrix(phi, theta, psi), atol=1e-15)
        np.testing.assert_allclose(got @ got.T, np.eye(3), atol=1e-12)  # a rotation
