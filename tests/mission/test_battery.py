"""Battery model: energy accounting, units, recharge, and the plan-versus-physics comparison."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.mission.battery import (
    BLUEROV2_PACK,
    HOTEL_LOAD_W,
    BatteryModel,
    BatteryPack,
    compare_battery,
    energy_trace,
    plan_level_soc,
    soc_trace,
)
from aquachat.planning.plan import InspectNet, MoveTo, RovPlan
from aquachat.planning.rollout import rollout
from aquachat.vehicle.thrusters import thruster_power
from aquachat.world import builtin_scenario


def test_bluerov2_pack_numbers() -> None:
    assert BLUEROV2_PACK.nominal_voltage_v == 14.8
    assert BLUEROV2_PACK.capacity_ah == 18.0
    assert BLUEROV2_PACK.capacity_wh == pytest.approx(266.4)
    # percent <-> Wh round trip, 1 % of the pack = 2.664 Wh
    assert float(BLUEROV2_PACK.pct_to_wh(1.0)) == pytest.approx(2.664)
    assert float(BLUEROV2_PACK.wh_to_pct(BLUEROV2_PACK.pct_to_wh(37.0))) == pytest.approx(37.0)


@pytest.mark.parametrize("field,value", [("capacity_ah", 0.0), ("nominal_voltage_v", -1.0),
                                         ("capacity_ah", math.nan)])
def test_pack_rejects_bad_values(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        BatteryPack(**{field: value})


def test_zero_thrust_drains_exactly_hotel_load() -> None:
    hotel = 25.0
    m = BatteryModel(start_soc_pct=100.0, hotel_w=hotel)
    for _ in range(3600):
        m.step(0.0, 1.0)  # one hour in 1 s steps
    assert m.energy_used_wh == pytest.approx(hotel, rel=1e-12)
    assert m.soc_pct == pytest.approx(100.0 - 100.0 * hotel / 266.4, rel=1e-12)
    # the sampled-trace function agrees: t up to 1000 s, non-uniform steps
    t = np.cumsum(np.r_[0.0, np.random.default_rng(1).uniform(0.01, 0.5, 999)])
    e = energy_trace(t, np.zeros((t.size, 6)), hotel_w=hotel)
    assert e[-1] == pytest.approx(hotel * t[-1] / 3600.0, rel=1e-12)
    soc = soc_trace(t, np.zeros(t.size), 80.0, hotel_w=hotel)
    assert soc[-1] == pytest.approx(80.0 - 100.0 * hotel * t[-1] / 3600.0 / 266.4, rel=1e-12)


def test_thruster_power_adds_to_hotel() -> None:
    # 6 thrusters at 10 N forward for 60 s: 6 * 10^1.5 W
    thrust = np.full((61, 6), 10.0)
    t = np.arange(61.0)
    p = thruster_power(thrust)
    e = energy_trace(t, p, hotel_w=HOTEL_LOAD_W)
    assert e[-1] == pytest.approx((6 * 10.0**1.5 + HOTEL_LOAD_W) * 60.0 / 3600.0)
    m = BatteryModel()
    for _ in range(60):
        m.step(float(p[0].sum()), 1.0)
    assert m.energy_used_wh == pytest.approx(e[-1])


@settings(max_examples=40, deadline=None)
@given(
    powers=st.lists(st.floats(0.0, 800.0), min_size=2, max_size=40),
    dts=st.lists(st.floats(0.0, 5.0), min_size=40, max_size=40),
    hotel=st.floats(0.0, 100.0),
)
def test_energy_monotone(powers: list[float], dts: list[float], hotel: float) -> None:
    t = np.cumsum(np.r_[0.0, dts[: len(powers) - 1]])
    e = energy_trace(t, np.array(powers), hotel_w=hotel)
    assert np.all(np.diff(e) >= -1e-12)
    s = soc_trace(t, np.array(powers), 100.0, hotel_w=hotel)
    assert np.all(np.diff(s) <= 1e-12)
    m = BatteryModel(hotel_w=hotel)
    prev = m.soc_pct
    for p, dt in zip(powers, dts, strict=False):
        m.step(p, dt)
        assert m.soc_pct <= prev
        prev = m.soc_pct


def test_soc_is_not_clamped_and_depletion_flagged() -> None:
    m = BatteryModel(start_soc_pct=1.0, hotel_w=0.0)
    m.step(266.4, 3600.0 * 0.02)  # 2 % of the pack
    assert m.soc_pct == pytest.approx(-1.0)
    assert m.depleted
    assert m.remaining_wh == pytest.approx(-2.664)


def test_recharge_behaves_like_plan_model() -> None:
    m = BatteryModel(start_soc_pct=50.0)
    m.step(100.0, 600.0)
    used = m.energy_used_wh
    assert m.recharge() == 100.0
    assert m.n_recharges == 1
    assert m.energy_used_wh == used  # recharging does not erase the energy drawn
    # recharge never lowers the level (max(level, to_pct)), as rollout()
    assert m.recharge(60.0) == 100.0
    assert m.n_recharges == 1
    with pytest.raises(ValueError, match="to_pct"):
        m.recharge(120.0)


@pytest.mark.parametrize(
    "kwargs,name",
    [({"start_soc_pct": 101.0}, "start_soc_pct"), ({"hotel_w": -1.0}, "hotel_w")],
)
def test_model_rejects_bad_parameters(kwargs: dict[str, float], name: str) -> None:
    with pytest.raises(ValueError, match=name):
        BatteryModel(**kwargs)


def test_step_rejects_bad_input() -> None:
    m = BatteryModel()
    with pytest.raises(ValueError, match="thruster_power_w_total"):
        m.step(-1.0, 0.1)
    with pytest.raises(ValueError, match="dt"):
        m.step(1.0, -0.1)
    with pytest.raises(ValueError, match="non-decreasing"):
        energy_trace([0.0, 2.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="thruster_power_w"):
        energy_trace([0.0, 1.0], [0.0, 0.0, 0.0])


def _two_cage_plan() -> tuple[object, RovPlan]:
    sc = builtin_scenario("paper-w0")
    c1, c2 = sc.cages[0], sc.cages[1]
    st_ = sc.docking_stations[0]
    plan = RovPlan(
        (
            MoveTo(c1.id, c1.x + 3.0, c1.y, 0.0),
            InspectNet(c1.id, "top-to-bottom"),
            MoveTo(c2.id, c2.x + 3.0, c2.y, -5.0),
            InspectNet(c2.id, "bottom-to-top"),
            MoveTo(st_.id, st_.x, st_.y, 0.0),
        )
    )
    return sc, plan


def test_plan_level_soc_matches_rollout() -> None:
    sc, plan = _two_cage_plan()
    rov = sc.rovs[0].id
    levels = plan_level_soc(sc, rov, plan, start_battery=100.0)
    assert levels.tolist() == [100.0, 100.0, 75.0, 75.0, 50.0, 50.0]


def test_compare_battery_reports_disagreement() -> None:
    sc, plan = _two_cage_plan()
    rov = sc.rovs[0].id
    ro = rollout(sc, rov, plan, start_battery=100.0)
    # a physical trace: 200 W total for 1000 s (about 20.9 %)
    t = np.linspace(0.0, 1000.0, 1001)
    soc = soc_trace(t, np.full(t.size, 200.0 - HOTEL_LOAD_W), 100.0)
    ends = [100.0, 400.0, 500.0, 800.0, 1000.0]
    cmp = compare_battery(ro, t, soc, ends)
    assert [c.index for c in cmp.checkpoints] == [0, 1, 2, 3, 4]
    assert [c.plan_pct for c in cmp.checkpoints] == [100.0, 75.0, 75.0, 50.0, 50.0]
    for c, e in zip(cmp.checkpoints, ends, strict=True):
        expect = 100.0 - 100.0 * 200.0 * e / 3600.0 / 266.4
        assert c.physical_pct == pytest.approx(expect, rel=1e-9)
        assert c.difference_pct == pytest.approx(expect - c.plan_pct)
    # physics drains 2.1 % in the first 100 s although the plan charges nothing for travel
    assert cmp.checkpoints[0].difference_pct < -2.0
    # after inspections the plan is more pessimistic than physics here
    assert cmp.checkpoints[3].difference_pct > 20.0
    assert cmp.max_abs_difference_pct == pytest.approx(
        max(abs(c.difference_pct) for c in cmp.checkpoints)
    )
    assert [c.index for c in cmp.disagreements(5.0)] == [1, 2, 3, 4]
    d = cmp.to_dict()
    assert d["rov_id"] == rov and len(d["checkpoints"]) == 5


def test_compare_battery_uses_pre_recharge_sample_and_partial_runs() -> None:
    sc, plan = _two_cage_plan()
    ro = rollout(sc, sc.rovs[0].id, plan, start_battery=100.0)
    # recharge recorded as a second sample at t = 10
    t = np.array([0.0, 10.0, 10.0, 20.0])
    soc = np.array([100.0, 40.0, 100.0, 99.0])
    cmp = compare_battery(ro, t, soc, [10.0, 15.0])
    assert cmp.checkpoints[0].physical_pct == 40.0  # before the recharge
    assert cmp.checkpoints[1].physical_pct == pytest.approx(99.5)  # interpolated
    assert len(cmp.checkpoints) == 2  # the run stopped after two actions
    with pytest.raises(ValueError, match="action_end_t"):
        compare_battery(ro, t, soc, [1.0] * 6)
    with pytest.raises(ValueError, match="non-decreasing"):
        compare_battery(ro, t, soc, [5.0, 1.0])
