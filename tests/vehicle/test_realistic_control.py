"""Control in moving water (issue 11): axis-priority tilt safety, roll righting, reference
governor. All three are options that ideal runs never switch on."""

from __future__ import annotations

import numpy as np
import pytest

from _allocation_checks import TILT_WEIGHTS, assert_tilt_safe, tilt_limits
from aquachat.guidance.trajectory import PolylineTrajectory
from aquachat.vehicle.allocation import ThrustAllocator, restoring_moment_limits
from aquachat.vehicle.conditions import RealisticConditions
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.sim import TrackingTask, VehicleSpec
from aquachat.vehicle.thruster_config import BLUEROV2_K, health_from_faults, thrust_bounds
from aquachat.vehicle.thrusters import ThrusterParams

WEIGHTS = TILT_WEIGHTS


def test_axis_priority_cuts_only_the_axis_that_tilts() -> None:
    """A surge demand that pitches too far: "axis" cuts surge only and keeps sway, heave and
    yaw; "uniform" cuts sway and yaw with it."""
    lim = restoring_moment_limits(0.02, 11.26 * 9.81, 0.3)
    lo, hi = thrust_bounds(np.ones(6))
    tau = np.array([30.0, 8.0, 5.0, 0.0, 0.0, 1.0])
    axis = ThrustAllocator(BLUEROV2_K, lo, hi, WEIGHTS, moment_limits=lim,
                           moment_priority="axis")
    uniform = ThrustAllocator(BLUEROV2_K, lo, hi, WEIGHTS, moment_limits=lim)
    a = BLUEROV2_K @ axis.solve(tau)
    u = BLUEROV2_K @ uniform.solve(tau)
    assert a[4] == pytest.approx(lim[1], rel=1e-3)  # pitch at its limit
    assert a[0] < 30.0
    np.testing.assert_allclose(a[[1, 2, 5]], tau[[1, 2, 5]], rtol=1e-5, atol=1e-5)
    assert u[1] < 8.0 - 1.0 and u[5] < 1.0 - 0.1  # the uniform scale cut sway and yaw
    assert a[0] == pytest.approx(u[0], rel=0.05)  # about the same surge either way
    # with_bounds keeps the priority
    f2 = axis.with_bounds(*thrust_bounds(health_from_faults((2,))))
    assert abs((BLUEROV2_K @ f2.solve(tau))[4]) <= lim[1] * (1 + 1e-6)
    with pytest.raises(ValueError, match="moment_priority"):
        ThrustAllocator(BLUEROV2_K, lo, hi, moment_priority="heave")


@pytest.mark.parametrize("faults", [(), (2,), (2, 5), (2, 4, 5)])
def test_axis_priority_keeps_every_moment_within_its_limit(faults: tuple[int, ...]) -> None:
    lim = tilt_limits()
    rng = np.random.default_rng(3)
    demands = [rng.normal(size=6) * np.array([25, 25, 15, 0.5, 0, 3]) for _ in range(200)]
    safe = assert_tilt_safe(faults, "axis", demands)
    for tau in demands:
        # one-sided limits: the narrowed side holds
        one = safe.solve_within(tau, np.array([lim[0], 0.2, lim[1], 0.1]))
        m1 = BLUEROV2_K @ one
        assert -lim[0] * (1 + 1e-6) <= m1[3] <= 0.2 * (1 + 1e-6)
        assert -lim[1] * (1 + 1e-6) <= m1[4] <= 0.1 * (1 + 1e-6)


def _task(**options: object) -> TrackingTask:
    traj = PolylineTrajectory([[0.0, 0.0, -2.0], [20.0, 0.0, -2.0]], speed=0.25)
    spec = VehicleSpec(traj, tilt_limit=0.45, **options)  # type: ignore[arg-type]
    return TrackingTask(spec, BlueROV2Params(), ThrusterParams(), 0.02)


def _eta_at(task: TrackingTask, t: float, behind_m: float) -> np.ndarray:
    """NED pose ``behind_m`` metres behind the reference at ``t`` (scenario +x is NED +y)."""
    ref = task.trajectory.sample(t - task.trajectory_start)[0]
    eta = np.zeros(6)
    eta[0], eta[1], eta[2] = ref[1], ref[0] - behind_m, -ref[2]
    eta[5] = np.pi / 2.0  # facing scenario +x (east)
    return eta


def test_governor_holds_the_path_for_a_vehicle_left_behind() -> None:
    """On time: the governed reference is the plain one. Left 0.5 m behind (beyond the band's
    0.2 m): the clock slows to a stop and the delay grows by about dt per step."""
    gov = _task(governor=(0.05, 0.2))
    plain = _task()
    u, d, a = np.empty(6), np.empty(6), np.empty(6)
    for k in range(50):
        t = 5.0 + 0.02 * k
        eta = _eta_at(plain, t, 0.0)
        plain.command_into(eta, np.zeros(6), t, u, d, a)
        gov.command_into(eta, np.zeros(6), t, u, d, a)
        np.testing.assert_allclose(gov.ref, plain.ref, atol=1e-9)
    assert gov.governor_rate == pytest.approx(1.0) and gov.governor_delay_s == pytest.approx(0.0)
    for k in range(400):
        t = 6.0 + 0.02 * k
        gov.command_into(_eta_at(gov, t, 0.5), np.zeros(6), t, u, d, a)
    assert gov.governor_rate == pytest.approx(0.2, abs=1e-3)  # GOVERNOR_MIN_RATE
    assert 4.0 < gov.governor_delay_s < 6.4  # 8 s at a rate falling to 0.2
    assert gov.ref[4] == pytest.approx(0.2 * 0.25, rel=1e-2)  # its velocity scaled too
    with pytest.raises(ValueError, match="governor"):
        VehicleSpec(gov.trajectory, governor=(0.2, 0.1))


def test_roll_righting_demands_a_moment_against_the_roll() -> None:
    task = _task(roll_stiffness=4.0, roll_damping=1.0)
    u, d, a = np.empty(6), np.empty(6), np.empty(6)
    eta = _eta_at(task, 0.0, 0.0)
    eta[3] = 0.1
    nu = np.zeros(6)
    nu[3] = 0.05
    task.command_into(eta, nu, 0.0, u, d, a)
    assert d[3] == pytest.approx(-(4.0 * 0.1 + 1.0 * 0.05))
    assert a[3] == pytest.approx(d[3], rel=1e-3)  # thrusters 5 and 6 deliver it
    eta[3] = 2.0  # far past the limit: capped at the restoring moment of the tilt limit
    task.command_into(eta, nu, 0.0, u, d, a)
    assert d[3] == pytest.approx(-task.moment_limits[0])


def test_realistic_conditions_carry_the_controller_options() -> None:
    real = RealisticConditions()
    opts = real.vehicle_options()
    assert opts == {"tilt_limit": 0.45, "tilt_priority": "axis", "roll_stiffness": 4.0,
                    "roll_damping": 1.0, "governor": (0.05, 0.2), "level_frame": True}
    assert real.summary()["tilt_priority"] == "axis"
    for bad in ({"tilt_priority": "x"}, {"roll_stiffness": -1.0}, {"governor": (0.3, 0.1)}):
        with pytest.raises(ValueError):
            RealisticConditions(**bad)  # type: ignore[arg-type]


def test_level_frame_keeps_a_horizontal_demand_out_of_heave() -> None:
    """Rolled 0.3 rad with the path 0.5 m to the side: in the body frame the sideways velocity
    demand becomes a heave demand (w_d = sin(phi) v_d); in the levelled frame it does not."""
    u, d, a = np.empty(6), np.empty(6), np.empty(6)
    demands = {}
    for level in (False, True):
        task = _task(level_frame=level)
        eta = _eta_at(task, 0.0, 0.0)
        eta[0] += 0.5  # 0.5 m south of the path (NED x north)
        eta[3] = 0.3
        task.command_into(eta, np.zeros(6), 0.0, u, d, a)
        demands[level] = d.copy()
    assert abs(demands[False][2]) > 3.0
    assert abs(demands[True][2]) < 0.5
    assert abs(demands[True][0]) > 3.0 or abs(demands[True][1]) > 3.0  # it still steers
