"""Missions in realistic conditions (issue 11): navigation estimate, moving water, model error."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from test_executor import tiny_plan  # tests/mission is on sys.path
from worlds import tiny_world

from aquachat import api
from aquachat.mission.config import (
    ConfigError,
    MissionConfig,
    RunConfig,
    dump_run_config,
    load_run_config,
)
from aquachat.mission.executor import MissionResult, mission_summary, run_mission
from aquachat.mission.metrics import DEFAULT_BODY_RADIUS_M
from aquachat.vehicle.conditions import RealisticConditions
from aquachat.vehicle.sensors import DvlSensor, SensorSuite

#: one helix turn on the tiny world's 2.5 m nets, at the paper's 0.25 m/s
SHORT = MissionConfig(helix_pitch=2.5, helix_speed=0.25)


def _traces_equal(a: MissionResult, b: MissionResult) -> None:
    for rov in a.rovs:
        sa, sb = a.rovs[rov].trace.sim, b.rovs[rov].trace.sim
        for name in ("t", "position", "yaw", "thrust", "thrust_cmd", "reference_position"):
            np.testing.assert_array_equal(getattr(sa, name), getattr(sb, name))
    assert [e.to_dict() for e in a.events] == [e.to_dict() for e in b.events]


@pytest.fixture(scope="module")
def realistic_run() -> MissionResult:
    world = tiny_world()
    cfg = replace(SHORT, conditions="realistic")
    return run_mission(world, tiny_plan(world), rng=np.random.default_rng(5), config=cfg)


def test_ideal_conditions_ignore_the_realistic_settings() -> None:
    """Ideal is today's executor: the realistic settings change nothing, the summary says
    ideal and has no navigation errors."""
    world = tiny_world()
    plan = tiny_plan(world)
    base = MissionConfig.quick()
    other = replace(base, conditions="ideal",
                    realistic=RealisticConditions(model_error=0.1, tilt_limit=None))
    a = run_mission(world, plan, rng=np.random.default_rng(7), config=base)
    b = run_mission(world, plan, rng=np.random.default_rng(7), config=other)
    assert a.success
    _traces_equal(a, b)
    doc = mission_summary(a)
    assert doc["conditions"] == {"kind": "ideal"}
    assert "navigation_error_rms" not in doc
    assert a.navigation is None


def test_realistic_mission_flies_on_the_estimate(realistic_run: MissionResult) -> None:
    r = realistic_run
    assert r.success, r.failure
    assert all(o.docked for o in r.rovs.values())
    assert {c for o in r.rovs.values() for c in o.cages_inspected} == {"cage_1", "cage_2"}
    assert r.min_clearance_m > DEFAULT_BODY_RADIUS_M
    assert r.navigation is not None
    for rov, nav in r.navigation.items():
        # the controller's estimate is off the truth by centimetres: not the truth, not lost
        assert 0.002 < nav["position_m"] < 0.2, (rov, nav)
        assert 0.0 < nav["yaw_rad"] < 0.1, (rov, nav)
        assert nav["samples"] > 100
    doc = mission_summary(r)
    assert doc["conditions"]["kind"] == "realistic"
    assert doc["conditions"]["water"]["speed_mps"] == pytest.approx(0.3)
    assert doc["conditions"]["model_error_fraction"] == 0.3
    assert set(doc["navigation_error_rms"]) == {"ROV1", "ROV2"}


def test_realistic_mission_differs_from_ideal_and_is_seeded(
    realistic_run: MissionResult,
) -> None:
    world = tiny_world()
    ideal = run_mission(world, tiny_plan(world), rng=np.random.default_rng(5), config=SHORT)
    a = realistic_run.rovs["ROV1"].trace.sim
    b = ideal.rovs["ROV1"].trace.sim
    n = min(a.t.size, b.t.size)
    assert not np.array_equal(a.position[:n], b.position[:n])
    # the plant is off its model and the water moves: the true state leaves the reference
    err = np.abs(a.errors[:, :3]).mean()
    assert err > np.abs(b.errors[:, :3]).mean()


def test_realistic_config_round_trip(tmp_path) -> None:  # noqa: ANN001
    real = RealisticConditions(
        sensors=SensorSuite(dvl=DvlSensor(noise_std=0.02), esc="current"),
        model_error=0.2, tilt_limit=0.4, motion_detection=True,
    )
    cfg = replace(SHORT, conditions="realistic", realistic=real)
    assert MissionConfig.from_dict(cfg.to_dict()) == cfg
    run = RunConfig(mission=cfg, seed=3)
    path = tmp_path / "config.yaml"
    path.write_text(dump_run_config(run), encoding="utf-8")
    back = load_run_config(path)
    assert replace(back.mission, detector_params=None) == cfg  # the file resolves the detector
    assert back.mission.realistic.sensors.dvl == DvlSensor(noise_std=0.02)
    # an old config.yaml (no conditions) reads as ideal
    assert MissionConfig.from_dict({}).conditions == "ideal"
    with pytest.raises(ConfigError, match="conditions"):
        MissionConfig.from_dict({"conditions": "stormy"})
    with pytest.raises(ConfigError, match="model_error"):
        MissionConfig.from_dict({"realistic": {"model_error": 1.5}})
    with pytest.raises(ConfigError, match="unknown key"):
        MissionConfig.from_dict({"realistic": {"current": 0.3}})


def test_api_conditions_argument_is_checked() -> None:
    world = tiny_world()
    with pytest.raises(api.InputError, match="conditions"):
        api.simulate(tiny_plan(world), world, conditions="stormy")


def test_plant_draw_is_seeded() -> None:
    real = RealisticConditions()
    a = real.plant(np.random.default_rng(1))
    b = real.plant(np.random.default_rng(1))
    assert a == b
    nominal = RealisticConditions(model_error=0.0).plant(np.random.default_rng(1))
    assert a[0].mass != nominal[0].mass
