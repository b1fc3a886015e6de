"""Holding authority on the helix and on transits (aquachat.vehicle.authority, issue 11):
helix_holding, facing_speed_limit, transit_speed_limit, transit_holding."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aquachat.vehicle.authority import (
    drag_to_hold,
    facing_speed_limit,
    helix_holding,
    holding_authority,
    transit_holding,
    transit_speed_limit,
)
from aquachat.vehicle.conditions import RealisticConditions
from aquachat.vehicle.params import NET_BUOYANCY_SCALE, BlueROV2Params
from aquachat.vehicle.thruster_config import BLUEROV2_K, health_from_faults, thrust_bounds

PARAMS = BlueROV2Params()
TILT = 0.45
TRIM_N = 0.3 * NET_BUOYANCY_SCALE * PARAMS.weight
MARGIN = 1.3
TOL = math.radians(25.0)  # the image metric's axis-incidence limit
WATER = (0.3 * math.cos(math.radians(30.0)), 0.3 * math.sin(math.radians(30.0)))


def _report(faulty: tuple[int, ...]):
    health = health_from_faults(faulty)
    lo, hi = thrust_bounds(health)
    return holding_authority(BLUEROV2_K, health, lo, hi,
                             restoring_moment_nm=PARAMS.z_g * PARAMS.weight,
                             tilt_limit_rad=TILT, heave_load_n=TRIM_N)


def test_healthy_vehicle_holds_the_helix_in_the_realistic_current():
    found = helix_holding(_report(()), PARAMS, WATER, 0.25, TOL, MARGIN)
    assert found.holds and found.available_n > 2.0 * found.needed_n


def test_f25_cannot_hold_the_helix_with_any_heading_within_the_tolerance():
    """Thrusters 2 and 5 failed: 8.5 N within the tilt limit against 20.5 N at 0.25 m/s along
    the helix, and still short (9.4 N) stopped on the circle, with any heading within 25 deg
    of the net normal."""
    report = _report((2, 5))
    moving = helix_holding(report, PARAMS, WATER, 0.25, TOL, MARGIN)
    assert not moving.holds
    assert moving.available_n == pytest.approx(8.46, abs=0.05)
    assert moving.needed_n == pytest.approx(20.53, abs=0.05)
    assert abs(moving.heading_offset_rad) <= TOL + 1e-12
    stopped = helix_holding(report, PARAMS, WATER, 0.0, TOL, MARGIN)
    assert not stopped.holds and stopped.needed_n > stopped.available_n > 8.0
    normal_only = helix_holding(report, PARAMS, WATER, 0.0, 0.0, MARGIN)
    assert normal_only.available_n / normal_only.needed_n <= (
        stopped.available_n / stopped.needed_n + 1e-12)  # freedom in heading never hurts


def _helix_ratio(report, speed: float) -> float:
    direction = np.array(WATER) / np.linalg.norm(WATER)
    found = helix_holding(report, PARAMS, speed * direction, 0.25, TOL, MARGIN)
    return found.available_n / found.needed_n


def test_helix_verdict_at_the_limit():
    """Just below the water speed the vehicle holds the helix in: holds; just above: not."""
    report = _report((2, 5))
    lo, hi = 0.0, 0.3
    for _ in range(10):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _helix_ratio(report, mid) >= 1.0 else (lo, mid)
    direction = np.array(WATER) / np.linalg.norm(WATER)
    below = helix_holding(report, PARAMS, 0.99 * lo * direction, 0.25, TOL, MARGIN)
    above = helix_holding(report, PARAMS, 1.02 * hi * direction, 0.25, TOL, MARGIN)
    assert below.holds and below.available_n >= below.needed_n
    assert not above.holds and above.available_n < above.needed_n


def test_no_water_and_no_speed_needs_no_force():
    found = helix_holding(_report((2, 5)), PARAMS, (0.0, 0.0), 0.0, TOL, MARGIN)
    assert found.holds and found.needed_n == 0.0


def test_facing_speed_limit_solves_the_surge_drag():
    report = _report((2, 5))
    v = facing_speed_limit(report, PARAMS, MARGIN)
    surge = report.by_name("surge+").available_n
    assert MARGIN * drag_to_hold(PARAMS, v)[0] == pytest.approx(surge, rel=1e-9)
    assert 0.45 < v < 0.55  # 13.2 N of surge against 1.3 x the surge drag


def test_the_pitched_body_s_heave_drag_lowers_the_f25_facing_limit():
    """Holding X pitches the body (M = 0.072 X), the water crosses it and thruster 6 must
    hold that heave drag too, which rolls an F2,5 vehicle: its limit drops from 0.49 to
    0.37-0.40 m/s; a healthy vehicle (two vertical thrusters) keeps its limit."""
    zgw = PARAMS.z_g * PARAMS.weight
    f25 = _report((2, 5))
    plain = facing_speed_limit(f25, PARAMS, MARGIN)
    coupled = facing_speed_limit(f25, PARAMS, MARGIN, restoring_moment_nm=zgw)
    assert 0.35 < coupled < 0.40 < plain
    healthy = _report(())
    assert facing_speed_limit(healthy, PARAMS, MARGIN, restoring_moment_nm=zgw) == (
        pytest.approx(facing_speed_limit(healthy, PARAMS, MARGIN)))
    # at the limit: just below holds the surge drag with the heave load, just above does not
    u = np.array(f25.by_name("surge+").thrust_n)
    arm = abs((BLUEROV2_K[4] @ u) / (BLUEROV2_K[0] @ u))
    assert arm == pytest.approx(0.072, abs=0.002)
    for v, holds in ((coupled - 1e-3, True), (coupled + 1e-3, False)):
        need = MARGIN * drag_to_hold(PARAMS, v)[0]
        tilt = math.asin(arm * need / zgw)
        heave = MARGIN * drag_to_hold(PARAMS, v * math.sin(tilt))[2]
        lo, hi = thrust_bounds(health_from_faults((2, 5)))
        entry = holding_authority(BLUEROV2_K, health_from_faults((2, 5)), lo, hi,
                                  restoring_moment_nm=zgw, tilt_limit_rad=TILT,
                                  heave_load_n=TRIM_N + heave, directions=4).by_name("surge+")
        assert bool(entry.feasible and entry.available_n >= need) == holds


@pytest.mark.parametrize(("direction", "expected"), [
    ((1.0, 0.0), 0.25),            # downstream: the cruise speed
    ((-1.0, 0.0), 0.19),           # upstream: 0.19 + 0.3 = 0.49 m/s through the water
    ((0.0, 1.0), math.sqrt(0.49**2 - 0.09)),  # across
])
def test_transit_speed_limit_keeps_the_speed_through_the_water(direction, expected):
    got = transit_speed_limit(direction, (0.3, 0.0), 0.49, 0.25)
    assert got == pytest.approx(min(expected, 0.25), abs=1e-12)
    assert np.linalg.norm(got * np.array(direction) - (0.3, 0.0)) <= 0.49 + 1e-12


def test_transit_speed_limit_without_a_holdable_speed():
    assert transit_speed_limit((-1.0, 0.0), (0.6, 0.0), 0.49, 0.25) is None  # water too fast
    assert transit_speed_limit((1.0, 0.0), (1.0, 0.0), 0.49, 0.25) is None  # would need > 0.25
    assert transit_speed_limit((0.0, 0.0), (0.3, 0.0), 0.49, 0.25) == 0.25  # vertical: holds
    with pytest.raises(ValueError):
        transit_speed_limit((1.0, 0.0), (0.3, 0.0), 0.49, 0.0)


def test_transit_holding_names_only_the_vehicle_that_cannot_hold():
    real = RealisticConditions()
    healthy = health_from_faults(())
    assert transit_holding(BLUEROV2_K, healthy, real) is None
    limit = transit_holding(BLUEROV2_K, health_from_faults((2, 5)), real)
    assert limit is not None and limit == pytest.approx(facing_speed_limit(
        _report((2, 5)), PARAMS, MARGIN, restoring_moment_nm=PARAMS.z_g * PARAMS.weight))
    assert transit_holding(BLUEROV2_K, health_from_faults((2, 5)),
                           RealisticConditions(tilt_limit=None)) is None


def test_helix_holding_refuses_bad_inputs():
    report = _report(())
    with pytest.raises(ValueError):
        helix_holding(report, PARAMS, (0.3,), 0.25, TOL)
    with pytest.raises(ValueError):
        helix_holding(report, PARAMS, WATER, -0.1, TOL)
    with pytest.raises(ValueError):
        helix_holding(report, PARAMS, WATER, 0.25, math.pi / 2)
    with pytest.raises(ValueError):
        helix_holding(report, PARAMS, WATER, 0.25, TOL, azimuths=0)
