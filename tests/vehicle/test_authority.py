"""Holding authority (aquachat.vehicle.authority): the LP per direction, the drag, the check."""

from __future__ import annotations

import numpy as np
import pytest

from aquachat.vehicle.authority import can_hold, drag_to_hold, holding_authority
from aquachat.vehicle.params import NET_BUOYANCY_SCALE, BlueROV2Params
from aquachat.vehicle.thruster_config import BLUEROV2_K, health_from_faults, thrust_bounds

PARAMS = BlueROV2Params()
TILT = 0.45  # RealisticConditions' tilt limit, rad
TRIM_N = 0.3 * NET_BUOYANCY_SCALE * PARAMS.weight  # +-30 % plant: |W - B| up to 3.3 N


def _report(faulty: tuple[int, ...], heave_load_n: float = 0.0):
    health = health_from_faults(faulty)
    lo, hi = thrust_bounds(health)
    return holding_authority(BLUEROV2_K, health, lo, hi,
                             restoring_moment_nm=PARAMS.z_g * PARAMS.weight,
                             tilt_limit_rad=TILT, heave_load_n=heave_load_n)


def _table(check) -> str:
    return ", ".join(f"{f.direction}: {f.available_n:.2f} N vs {f.needed_n:.2f} N"
                     for f in check.findings)


def test_drag_uses_the_params_damping():
    v = 0.3
    expected = [-(PARAMS.linear_damping[j] + PARAMS.quadratic_damping[j] * v) * v
                for j in range(3)]
    assert np.allclose(drag_to_hold(PARAMS, v), expected)
    assert np.allclose(drag_to_hold(PARAMS, -v), -np.asarray(expected))


def test_healthy_vehicle_holds_0p3_mps_from_every_direction():
    report = _report((), TRIM_N)
    assert len([d for d in report.directions if d.horizontal]) == 16
    check = can_hold(report, PARAMS, 0.3, margin=1.3)
    assert check.holds, _table(check)


def test_f25_does_not_hold_0p3_mps_sideways_in_realistic_conditions():
    check = can_hold(_report((2, 5), TRIM_N), PARAMS, 0.3, margin=1.3)
    sway = {f.direction: f for f in check.findings}["sway+"]
    assert not sway.holds, _table(check)
    assert sway.available_n < sway.needed_n, _table(check)
    assert {f.direction for f in check.shortfalls} >= {"sway+"}, _table(check)
    # the same vehicle holds the same water head-on (surge)
    surge = {f.direction: f for f in check.findings}["surge+"]
    assert surge.holds, _table(check)


def test_f25_sway_is_tied_to_roll_at_the_tilt_limit():
    """With T5 out, K = -0.072 Y - 0.111 Z: at Z = 0 the sway force is the roll limit / 0.072;
    a heave load of either sign takes 0.111 |Z| of it (to 0.1 %: zero yaw puts a little
    thrust on T4, which pushes sway and rolls in the same proportion)."""
    mlim = PARAMS.z_g * PARAMS.weight * np.sin(TILT)
    plain = _report((2, 5)).by_name("sway+").available_n
    loaded = _report((2, 5), TRIM_N).by_name("sway+").available_n
    assert plain == pytest.approx(mlim / (2 * 0.707 * 0.051), rel=1e-3)
    assert loaded == pytest.approx((mlim - 0.111 * TRIM_N) / (2 * 0.707 * 0.051), rel=1e-3)


@pytest.mark.parametrize("factor, holds", [(0.99, True), (1.01, False)])
def test_at_the_f25_sway_limit(factor: float, holds: bool):
    report = _report((2, 5), TRIM_N)
    available = report.by_name("sway+").available_n
    limit = abs(PARAMS.steady_speed(1, available))  # speed whose sway drag is the authority
    check = can_hold(report, PARAMS, factor * limit)
    sway = {f.direction: f for f in check.findings}["sway+"]
    assert sway.holds is holds, (limit, _table(check))


@pytest.mark.parametrize("faulty", [(), (2,), (2, 5), (2, 4, 5)])
def test_lp_solution_is_a_valid_thrust(faulty: tuple[int, ...]):
    report = _report(faulty, TRIM_N)
    lo, hi = thrust_bounds(health_from_faults(faulty))
    for entry in report.directions:
        if not entry.feasible:
            continue
        u = np.asarray(entry.thrust_n)
        for t in faulty:
            assert u[t - 1] == 0.0, (entry.name, u)
        assert np.all(u >= lo - 1e-6) and np.all(u <= hi + 1e-6)
        tau = BLUEROV2_K @ u
        target = entry.available_n * np.asarray(entry.direction)
        load = tau[2] - target[2] if entry.horizontal else 0.0
        assert abs(load) in (pytest.approx(0.0, abs=1e-6), pytest.approx(TRIM_N, abs=1e-6))
        assert np.allclose(tau[:2], target[:2], atol=1e-6), (entry.name, tau, target)
        assert tau[5] == pytest.approx(0.0, abs=1e-6)
        assert np.all(np.abs(tau[3:5]) <= report.moment_limit_nm + 1e-6)


def test_failed_thrusters_are_held_at_zero_whatever_the_bounds():
    health = health_from_faults((2, 5))
    lo, hi = np.full(6, -39.9), np.full(6, 51.4)  # bounds that ignore the failure
    report = holding_authority(BLUEROV2_K, health, lo, hi,
                               restoring_moment_nm=PARAMS.z_g * PARAMS.weight,
                               tilt_limit_rad=TILT)
    assert report.failed_thrusters == (2, 5)
    for entry in report.directions:
        assert entry.thrust_n[1] == 0.0 and entry.thrust_n[4] == 0.0


def test_bad_inputs_are_refused():
    lo, hi = thrust_bounds(np.ones(6))
    with pytest.raises(ValueError):
        holding_authority(BLUEROV2_K, np.ones(6), lo, hi, restoring_moment_nm=0.0,
                          tilt_limit_rad=TILT)
    with pytest.raises(ValueError):
        holding_authority(BLUEROV2_K, np.ones(6), hi, lo, restoring_moment_nm=2.0,
                          tilt_limit_rad=TILT)
    with pytest.raises(ValueError):
        can_hold(_report(()), PARAMS, -0.1)


def test_preflight_check_of_paper_final_names_rov2():
    """The realistic mission's pre-flight check (api.holding_check, printed by the CLI, in
    summary.json): ROV1 holds everywhere, ROV2 (T2, T5 failed) not sideways."""
    from aquachat import api
    from aquachat.mission.config import MissionConfig
    from aquachat.vehicle.authority import holding_warning

    world = api.load_scenario("paper-final")
    assert api.holding_check(world, MissionConfig()) == {}  # ideal: nothing to check
    found = api.holding_check(world, MissionConfig(conditions="realistic"))
    assert found["ROV1"]["holds"] and holding_warning("ROV1", found["ROV1"]) is None
    rov2 = found["ROV2"]
    assert not rov2["holds"] and rov2["failed_thrusters"] == [2, 5]
    assert rov2["worst"]["direction"] in ("sway+", "sway-")
    text = holding_warning("ROV2", rov2)
    assert text is not None
    for part in ("ROV2", "T2, T5", "sway", "0.30 m/s", "N available", "N needed"):
        assert part in text, text
