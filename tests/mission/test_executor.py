"""The multi-ROV executor: the paper's final-plan mission end to end, contracts, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest
from worlds import tiny_world  # tests/mission is on sys.path

from aquachat.bench.cases import paper_final_plan
from aquachat.guidance.geometry import (
    obstacles_from_scenario,
    point_clearance,
    segment_clearance,
)
from aquachat.mission.executor import (
    PATH_MARGIN_M,
    MissionConfig,
    MissionResult,
    PlanRefused,
    mission_summary,
    run_mission,
)
from aquachat.mission.metrics import DEFAULT_BODY_RADIUS_M
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan
from aquachat.planning.validator import validate_plan
from aquachat.world import Scenario

# ------------------------------------------------------------------------------------ helpers


def visit_plan(world: Scenario, routes: dict[str, tuple[list[str], str]]) -> Plan:
    """Plan visiting cages in the given order: inspection point on the standoff circle nearest
    to the previous position, at the helix start depth; directions alternate from
    top-to-bottom; then the station."""
    out = {}
    for rov_id, (cages, station) in routes.items():
        pos = np.array(world.rov_by_id[rov_id].position, dtype=float)
        acts: list = []
        for k, cid in enumerate(cages):
            c = world.cage_by_id[cid]
            d = "top-to-bottom" if k % 2 == 0 else "bottom-to-top"
            th = math.atan2(pos[1] - c.y, pos[0] - c.x)
            z = c.net_top if d == "top-to-bottom" else c.net_bottom
            p = (round(c.x + 3.0 * math.cos(th), 6), round(c.y + 3.0 * math.sin(th), 6), z)
            acts += [MoveTo(cid, *p), InspectNet(cid, d)]
            pos = np.array([p[0], p[1], c.net_bottom if z == c.net_top else c.net_top])
        s = world.station_by_id[station]
        acts.append(MoveTo(station, s.x, s.y, 0.0))
        out[rov_id] = RovPlan(tuple(acts))
    return Plan(out)


def tiny_plan(world: Scenario) -> Plan:
    return visit_plan(world, {"ROV1": (["cage_1"], "docking_station_1"),
                              "ROV2": (["cage_2"], "docking_station_2")})


def assert_paths_clear(result: MissionResult, margin: float = PATH_MARGIN_M) -> None:
    obstacles = obstacles_from_scenario(result.scenario)
    for p in result.paths:
        w = p.shortened
        assert np.all(point_clearance(w, obstacles) >= margin - 1e-6), p.target
        assert np.all(segment_clearance(w[:-1], w[1:], obstacles) >= margin - 1e-6), p.target


# ------------------------------------------------------------------------------ paper final


@pytest.fixture(scope="module")
def final_run() -> MissionResult:
    world, plan = paper_final_plan()
    assert validate_plan(plan, world).valid
    return run_mission(world, plan, rng=np.random.default_rng(2024), config=MissionConfig())


def test_final_plan_inspects_every_cage_and_docks(final_run: MissionResult) -> None:
    r = final_run
    assert r.success, r.failure
    assert r.rovs["ROV1"].cages_inspected == ("cage_5", "cage_4", "cage_1")
    assert r.rovs["ROV2"].cages_inspected == ("cage_2", "cage_3")
    assert r.rovs["ROV1"].final_station == "docking_station_1"
    assert r.rovs["ROV2"].final_station == "docking_station_2"
    assert all(o.docked for o in r.rovs.values())
    assert not r.replans
    # the paper's helix: 10 turns of radius 3 m at 0.25 m/s, ~754 s per cage
    assert r.sim_time_s > 3 * 754.0


def test_final_plan_failed_thrusters_stay_exactly_zero(final_run: MissionResult) -> None:
    sim = final_run.rovs["ROV2"].trace.sim
    for j in (1, 4):  # thrusters 2 and 5
        assert np.all(sim.thrust[:, j] == 0.0)
        assert np.all(sim.thrust_cmd[:, j] == 0.0)
    assert np.all(final_run.rovs["ROV2"].trace.health_estimate[:, [1, 4]] == 0.0)
    # the working thrusters did work
    assert np.all(np.abs(sim.thrust[:, [0, 2, 3, 5]]).max(axis=0) > 1.0)


def test_final_plan_touches_no_net_and_no_false_alarm(final_run: MissionResult) -> None:
    assert final_run.min_clearance_m > DEFAULT_BODY_RADIUS_M
    assert not final_run.events_of("fault_detected")
    assert_paths_clear(final_run)


def test_final_plan_tracks_the_helix(final_run: MissionResult) -> None:
    for o in final_run.rovs.values():
        sim = o.trace.sim
        phase = o.trace.action_index
        inspecting = np.isin(phase, [i for i, a in enumerate(o.executed)
                                     if isinstance(a, InspectNet)])
        err = np.abs(sim.errors[inspecting])
        assert err[:, :3].mean() < 0.1  # m
        # horizontal radius from the cage stays near the 3 m standoff
        assert np.all(point_clearance(sim.position[inspecting],
                                      obstacles_from_scenario(final_run.scenario)) > 0.3)


def test_final_plan_battery_and_energy(final_run: MissionResult) -> None:
    for o in final_run.rovs.values():
        b = o.trace.battery_pct
        assert b[0] == 100.0
        assert np.all(np.diff(b) <= 1e-12)  # no recharge in this plan: never rises
        assert o.energy_wh > 0
        # SoC drop equals the energy drawn from the 266.4 Wh pack
        assert 100.0 - b[-1] == pytest.approx(100.0 * o.energy_wh / 266.4, rel=1e-9)
    assert final_run.metrics is not None and final_run.metrics.success


def test_final_plan_helices_see_the_nets(final_run: MissionResult) -> None:
    # the paper's 0.5 m pitch at 0.5 m standoff: the camera sees (almost) the whole net
    cov = dict(final_run.metrics.coverage)
    assert min(cov.values()) > 0.9, cov


def test_final_plan_runs_faster_than_real_time(final_run: MissionResult) -> None:
    # a loose floor only (the speed target is checked in benchmarks/bench_mission.py)
    assert final_run.real_time_factor > 20.0


# ------------------------------------------------------------------------------- contracts


def test_invalid_plan_is_refused() -> None:
    world = tiny_world()
    plan = tiny_plan(world)
    bad = Plan({"ROV1": RovPlan(plan["ROV1"].actions[:-1]), "ROV2": plan["ROV2"]})
    with pytest.raises(PlanRefused, match="ROV1"):
        run_mission(world, bad, rng=np.random.default_rng(0), config=MissionConfig.quick())


def test_config_rejects_bad_values() -> None:
    with pytest.raises(ValueError, match="cruise_speed"):
        MissionConfig(cruise_speed=0.0)
    with pytest.raises(ValueError, match="record_every"):
        MissionConfig(record_every=0)
    with pytest.raises(ValueError, match="detection"):
        MissionConfig(detection="oracle")  # type: ignore[arg-type]


def test_rng_must_be_a_generator() -> None:
    world = tiny_world()
    with pytest.raises(TypeError, match="rng"):
        run_mission(world, tiny_plan(world), rng=0)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def tiny_runs() -> tuple[MissionResult, MissionResult]:
    world = tiny_world()
    plan = tiny_plan(world)
    cfg = MissionConfig.quick()
    return tuple(  # type: ignore[return-value]
        run_mission(world, plan, rng=np.random.default_rng(7), config=cfg) for _ in range(2)
    )


def test_same_seed_same_run(tiny_runs: tuple[MissionResult, MissionResult]) -> None:
    a, b = tiny_runs
    assert a.success and b.success
    for rov in a.rovs:
        sa, sb = a.rovs[rov].trace.sim, b.rovs[rov].trace.sim
        for name in ("t", "position", "yaw", "thrust", "thrust_cmd", "reference_position"):
            np.testing.assert_array_equal(getattr(sa, name), getattr(sb, name))
        np.testing.assert_array_equal(a.rovs[rov].trace.battery_pct,
                                      b.rovs[rov].trace.battery_pct)
    assert [e.to_dict() for e in a.events] == [e.to_dict() for e in b.events]


def test_done_rov_is_parked_at_its_station(tiny_runs: tuple[MissionResult, MissionResult]) -> None:
    r = tiny_runs[0]
    for o in r.rovs.values():
        st = r.scenario.station_by_id[o.final_station]  # type: ignore[index]
        done_t = next(e.t for e in r.events_of("done", o.rov))
        sim = o.trace.sim
        after = sim.t > done_t + 1e-9
        # within the arrival tolerance of the station, then frozen with zero thrust
        assert np.linalg.norm(sim.position[-1] - np.array(st.position)) < 0.5
        if after.sum() > 1:
            assert np.ptp(sim.position[after], axis=0).max() == 0.0
            assert np.all(sim.thrust[after] == 0.0)


def test_events_are_ordered_and_complete(tiny_runs: tuple[MissionResult, MissionResult]) -> None:
    r = tiny_runs[0]
    ts = [e.t for e in r.events]
    assert ts == sorted(ts)
    for rov in r.rovs:
        kinds = [e.kind for e in r.events if e.rov == rov]
        assert kinds[0] == "start"
        assert kinds.count("action_start") == kinds.count("action_end") == 3
        assert kinds[-2:] == ["docked", "done"]
    assert r.events[-1].kind == "mission_end" and r.events[-1].data["success"] is True
    summary = mission_summary(r)
    assert summary["success"] is True
    assert summary["rovs"]["ROV1"]["docked_at"] == "docking_station_1"


def test_blocked_straight_line_goes_around_the_cage() -> None:
    """ROV1 must pass cage_1 to reach cage_2's far side: the RRT* path avoids the net."""
    world = tiny_world()
    plan = visit_plan(world, {"ROV1": (["cage_1"], "docking_station_2"),
                              "ROV2": (["cage_2"], "docking_station_1")})
    acts = list(plan["ROV1"].actions)
    c = world.cage_by_id["cage_1"]
    acts[0] = MoveTo("cage_1", c.x + 3.0, c.y, 0.0)  # far side from ROV1's start
    plan = Plan({"ROV1": RovPlan(tuple(acts)), "ROV2": plan["ROV2"]})
    assert validate_plan(plan, world).valid
    r = run_mission(world, plan, rng=np.random.default_rng(3), config=MissionConfig.quick())
    assert r.success, r.failure
    first = r.paths[0]
    assert first.rov == "ROV1" and len(first.shortened) > 2  # not the straight line
    assert_paths_clear(r)
    assert r.min_clearance_m > DEFAULT_BODY_RADIUS_M


# ------------------------------------------------------------------------ killed run record

_CHILD = """
import sys, time
import numpy as np
from aquachat.mission.executor import MissionConfig, run_mission
from aquachat.mission.records import RunRecorder
from aquachat.planning.grammar import parse_plan
from aquachat.world import load_scenario_file

world = load_scenario_file(sys.argv[1])
plan = parse_plan(open(sys.argv[2], encoding="utf-8").read())
rec = RunRecorder(sys.argv[3], world, plan, chunk_rows=20)
run_mission(world, plan, rng=np.random.default_rng(0), recorder=rec,
            config=MissionConfig(record_flush_s=1.0),
            progress=lambda t, total: time.sleep(0.01))  # slow it down: we get killed
print("finished")
"""


def test_killed_run_leaves_a_readable_record(tmp_path) -> None:  # noqa: ANN001
    import json
    import subprocess
    import sys
    import time

    from aquachat.mission.records import read_run
    from aquachat.world import dump_scenario

    world = tiny_world()
    (tmp_path / "w.yaml").write_text(dump_scenario(world), encoding="utf-8")
    (tmp_path / "p.json").write_text(json.dumps(tiny_plan(world).to_paper_json()),
                                     encoding="utf-8")
    run_dir = tmp_path / "run"
    child = subprocess.Popen(
        [sys.executable, "-c", _CHILD, str(tmp_path / "w.yaml"), str(tmp_path / "p.json"),
         str(run_dir)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 90.0
        while time.monotonic() < deadline and child.poll() is None:
            if len(list((run_dir / "timeseries").glob("*/part-*.parquet"))) >= 4:
                break
            time.sleep(0.05)
        assert child.poll() is None, child.communicate()
        child.kill()
        child.wait(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait(timeout=30)
    rec = read_run(run_dir)
    assert not rec.complete
    kinds = [e["kind"] for e in rec.events]
    assert kinds[0] == "start" and kinds.count("start") == 2
    assert "path" in kinds and "mission_end" not in kinds
    for rov in ("ROV1", "ROV2"):
        ts = rec.timeseries(rov)
        assert ts["t"].size >= 20
        assert np.all(np.diff(ts["t"]) > 0)
        assert ts["t"][0] == 0.0


def test_final_plan_battery_models_side_by_side(final_run: MissionResult) -> None:
    import json

    from aquachat.mission.executor import battery_comparisons, mission_summary

    comps = battery_comparisons(final_run)
    rov1 = comps["ROV1"]
    executed = final_run.rovs["ROV1"].executed
    assert len(rov1.checkpoints) == len(executed) == 7  # 3 x (move, inspect) + dock
    # plan model: 25 points per inspection from 100 %; physics: a few Wh per helix
    assert [c.plan_pct for c in rov1.checkpoints if c.kind == "inspect_net"] == [75, 50, 25]
    assert rov1.checkpoints[-1].physical_pct > rov1.checkpoints[-1].plan_pct + 50
    assert rov1.checkpoints[-1].physical_pct == pytest.approx(
        final_run.rovs["ROV1"].battery_end_pct, abs=0.5)
    doc = mission_summary(final_run)
    json.dumps(doc)  # JSON-ready
    assert doc["battery_comparison"]["ROV2"]["rov_id"] == "ROV2"
    assert doc["validation"]["valid"] is True and "ROV2 plan is VALID." in doc["validation"]["text"]


def test_degraded_thruster_is_detected_and_compensated() -> None:
    """A fouled propeller (delivers 30 % of its command from 20 s) is found from telemetry, its
    effectiveness estimated, and the ESC commanded u / d_est so the vehicle keeps tracking."""
    from aquachat.mission.faults import parse_fault

    world = tiny_world()
    res = run_mission(world, tiny_plan(world), faults=[parse_fault("ROV1:T3@20s:0.3")],
                      rng=np.random.default_rng(3), config=MissionConfig.quick())
    assert res.success, res.failure
    (det,) = res.events_of("fault_detected", "ROV1")
    assert det.data["thruster"] == 3 and det.data["detection"] == "degraded"
    assert 20.0 < det.t < 22.0
    trace = res.rovs["ROV1"].trace
    sim = trace.sim
    assert 0.25 < trace.health_estimate[-1, 2] < 0.45  # refined towards the true 0.3
    late = (sim.t > det.t + 2.0) & (np.abs(sim.thrust_cmd[:, 2]) > 1.0)
    assert late.sum() > 100
    # the plant delivers 30 % of the ESC command; the ESC is driven harder than the thrust needed
    assert np.median(sim.thrust[late, 2] / sim.thrust_cmd[late, 2]) == pytest.approx(0.3, abs=0.01)
    assert np.abs(sim.errors[sim.t > det.t + 2.0, :3]).mean() < 0.05
    assert not res.events_of("fault_detected", "ROV2")
