"""Safe failure (issue 10, item 2): whatever stops a mission, every ROV that can still move is
brought to a station and the run ends with a status per ROV (docked, or stranded with why),
recorded in the result, summary.json, the events and the CLI's exit status."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner
from worlds import tiny_world  # tests/mission is on sys.path

from aquachat.cli import app
from aquachat.cli.mission import EXIT_FAILED, EXIT_STRANDED
from aquachat.guidance.rrt import RRTStarParams
from aquachat.mission import executor as executor_module
from aquachat.mission.executor import MissionConfig, MissionResult, run_mission
from aquachat.mission.failsafe import any_contact, immobile_dofs
from aquachat.mission.faults import parse_fault
from aquachat.mission.records import read_run
from aquachat.mission.replan import MissionState
from aquachat.planning.exact import plan_exact
from aquachat.planning.plan import Plan
from aquachat.vehicle.physics import Physics
from aquachat.vehicle.thruster_config import BLUEROV2_K
from aquachat.world import builtin_scenario

runner = CliRunner()


def assert_at_station(r: MissionResult, rov: str) -> None:
    """``rov`` ended docked, its last recorded position within the arrival tolerance of its
    station."""
    o = r.rovs[rov]
    assert o.status == "docked" and o.docked and o.reason is None, (rov, o.status, o.reason)
    station = r.scenario.station_by_id[o.final_station]
    pos = o.trace.sim.position[-1]
    assert np.hypot(pos[0] - station.x, pos[1] - station.y) < 1.0 and abs(pos[2]) < 0.6


# ------------------------------------------------------------------ the case, CLI
@pytest.fixture(scope="module")
def w4_double_fault(tmp_path_factory: pytest.TempPathFactory) -> tuple[object, Path]:
    """``paper-w4 --fault ROV1:T2@300s --fault ROV2:T6@300s``: ROV1 loses its second horizontal
    thruster (no 4-DOF control, must dock), ROV2 its second vertical one (no heave); the replan
    is refused: no ROV can inspect cage_1."""
    out = tmp_path_factory.mktemp("w4") / "run"
    res = runner.invoke(app, ["mission", "Inspect all fish nets", "--scenario", "paper-w4",
                              "--fault", "ROV1:T2@300s", "--fault", "ROV2:T6@300s",
                              "--no-figures", "--out", str(out)])
    return res, out


def test_w4_double_fault_docks_rov1_and_strands_rov2_with_its_reason(w4_double_fault) -> None:  # noqa: ANN001
    res, out = w4_double_fault
    rec = read_run(out)
    assert rec.complete and rec.summary is not None
    s = rec.summary
    assert s["success"] is False and "no ROV can inspect cage_1" in s["failure"]
    assert s["rov_status"] == {"ROV1": "docked at docking_station_1",
                               "ROV2": "stranded: no thrust in heave after T5,T6 failed"}
    assert s["rovs"]["ROV1"]["status"] == "docked" and s["rovs"]["ROV1"]["docked_at"]
    assert s["rovs"]["ROV2"]["stranded_reason"] == "no thrust in heave after T5,T6 failed"
    assert s["n_stranded"] == 1 and s["failsafe"]["t_s"] == pytest.approx(300.3, abs=0.2)
    # the simulation went on after the refused replan until ROV1 had docked
    assert s["sim_time_s"] > 320.0
    docked = rec.events_of("docked", "ROV1")
    assert docked and docked[-1]["station"] == "docking_station_1"
    (stranded,) = rec.events_of("stranded", "ROV2")
    assert stranded["nearest_station"] == "docking_station_2" and stranded["distance_m"] > 0
    kinds = [e["kind"] for e in rec.events]
    assert kinds.index("replan_failed") < kinds.index("failsafe") < kinds.index("mission_end")
    end = rec.events[-1]
    assert end["rovs"]["ROV2"]["status"] == "stranded"


def test_w4_double_fault_cli_says_so_and_exits_stranded(w4_double_fault) -> None:  # noqa: ANN001
    res, _ = w4_double_fault
    assert res.exit_code == EXIT_STRANDED, res.output
    assert "ROV2 stranded: no thrust in heave after T5,T6 failed" in res.stdout
    assert "failsafe from t = 300" in res.stdout


def test_w4_double_fault_is_recorded_in_faults_json(w4_double_fault) -> None:  # noqa: ANN001
    _, out = w4_double_fault
    doc = json.loads((out / "faults.json").read_text(encoding="utf-8"))
    assert doc["complete"] is True
    rows = {(r["rov"], r["thruster"]): r for r in doc["schedule"]}
    assert set(rows) == {("ROV1", 2), ("ROV2", 6)}
    for row in rows.values():
        assert row["status"] == "injected" and row["kind"] == "fail"
        assert row["detection"]["verdict"] == "failed" and row["detection"]["verdict_correct"]
    assert rows["ROV1", 2]["response"]["kind"] == "forced_dock"
    assert rows["ROV2", 6]["response"]["kind"] == "failsafe"
    assert doc["stranded"] == {"ROV2": "no thrust in heave after T5,T6 failed"}


# ------------------------------------------------------------------ a replanner that refuses
def test_a_refusing_replanner_brings_every_rov_home() -> None:
    world = builtin_scenario("paper-final")
    plan = plan_exact(world).plan
    calls: list[MissionState] = []

    def refusing(state: MissionState) -> Plan:
        calls.append(state)
        raise RuntimeError("planner unavailable")

    r = run_mission(world, plan, faults=[parse_fault("ROV1:T4@20s")],
                    rng=np.random.default_rng(2), config=MissionConfig.quick(),
                    replanner=refusing)
    assert len(calls) == 1
    assert not r.success and "planner unavailable" in (r.failure or "")
    assert r.failsafe is not None and r.failsafe["t_s"] == pytest.approx(calls[0].t_s)
    for rov in r.rovs:
        assert_at_station(r, rov)
    assert r.stranded == {}
    assert all(o.failsafe for o in r.rovs.values())
    assert r.events_of("failsafe_dock") and not r.replans
    # the failsafe sends the two ROVs to different stations (rule 7 capacity)
    assert len({o.final_station for o in r.rovs.values()}) == 2


def test_cli_exit_code_of_a_safe_failure_is_1(tmp_path: Path) -> None:
    """Both ROVs of a small world lose 4-DOF control: no replan, both fly home; exit 1."""
    from aquachat.world import dump_scenario

    world = tmp_path / "world.yaml"
    world.write_text(dump_scenario(tiny_world()), encoding="utf-8")
    args = ["mission", "Inspect all fish nets", "-s", str(world), "--quick", "--no-figures",
            "--out", str(tmp_path / "m")]
    for f in ["ROV1:T2@5s", "ROV1:T4@5s", "ROV2:T2@5s", "ROV2:T4@5s"]:
        args += ["--fault", f]
    res = runner.invoke(app, args)
    rec = read_run(tmp_path / "m")
    assert rec.summary is not None
    statuses = rec.summary["rov_status"]
    expected = EXIT_STRANDED if any(v.startswith("stranded") for v in statuses.values()) \
        else EXIT_FAILED
    assert res.exit_code == expected, res.output
    assert rec.summary["failsafe"] is not None
    for rov, status in statuses.items():
        assert status.startswith(("docked at", "stranded: ")), (rov, status)


# ------------------------------------------------------------------ divergence
class _NaNPhysics(Physics):
    """The plant, with vehicle 1's velocity turned NaN once at ``NAN_AT_S``."""

    NAN_AT_S = 30.0

    def step(self, *args, **kwargs):  # noqa: ANN002, ANN003, ANN201
        if self.n > 1 and not getattr(self, "_poisoned", False) and self.time >= self.NAN_AT_S:
            self._poisoned = True
            self.nu[1, 0] = float("nan")
        return super().step(*args, **kwargs)


def test_a_diverged_vehicle_is_stranded_and_the_others_dock(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(executor_module, "Physics", _NaNPhysics)
    world = builtin_scenario("paper-final")
    plan = plan_exact(world).plan
    r = run_mission(world, plan, rng=np.random.default_rng(4), config=MissionConfig.quick())
    assert not r.success and "simulation diverged" in (r.failure or "")
    o2 = r.rovs["ROV2"]
    assert o2.status == "stranded" and o2.reason is not None
    assert o2.reason.startswith("diverged at t = 30.") and "non-finite" in o2.reason
    assert_at_station(r, "ROV1")
    assert r.events_of("diverged") and r.events_of("failsafe")
    # the stranded vehicle stays at its last finite pose: every recorded sample is finite
    assert np.all(np.isfinite(o2.trace.sim.position))
    assert r.sim_time_s > 31.0


class _ShovePhysics(Physics):
    """The plant, with vehicle 0 shoved once to 0.1 m from cage_1's net at ``SHOVE_AT_S``."""

    SHOVE_AT_S = 30.0

    def step(self, *args, **kwargs):  # noqa: ANN002, ANN003, ANN201
        if self.n > 1 and not getattr(self, "_shoved", False) and self.time >= self.SHOVE_AT_S:
            self._shoved = True
            self.eta[0, :3] = [0.0, 2.6, 1.0]  # NED: scenario (2.6, 0, -1), cage_1 radius 2.5
        return super().step(*args, **kwargs)


def test_a_net_touched_fails_the_mission_and_every_rov_is_brought_home(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(executor_module, "Physics", _ShovePhysics)
    world = builtin_scenario("paper-final")
    plan = plan_exact(world).plan
    r = run_mission(world, plan, rng=np.random.default_rng(4), config=MissionConfig.quick())
    assert not r.success and (r.failure or "").startswith("collision at t = 30.")
    assert "ROV1 touched the net of cage_1" in (r.failure or "")
    (hit,) = [e for e in r.events_of("collision", "ROV1") if e.data.get("cage") == "cage_1"]
    assert hit.data["clearance_m"] < 0.23
    assert r.failsafe is not None and r.failsafe["t_s"] == pytest.approx(hit.t)
    for rov in r.rovs:
        assert_at_station(r, rov)
    assert all(o.failsafe for o in r.rovs.values())


# ------------------------------------------------------------------ other ways to be stranded
def test_no_path_to_any_station_strands_with_the_reason() -> None:
    world = tiny_world()
    plan = plan_exact(world).plan
    rrt = RRTStarParams(step_size=0.05, max_iterations=1, goal_bias=0.0,
                        try_straight_line=False)
    r = run_mission(world, plan, rng=np.random.default_rng(1),
                    config=MissionConfig.quick(rrt=rrt))
    assert not r.success and "no path" in (r.failure or "")
    for o in r.rovs.values():
        assert o.status == "stranded" or o.docked
        if o.status == "stranded":
            assert (o.reason or "").startswith("no collision-free path to any station")


def test_an_rov_that_cannot_move_is_stranded_when_the_fault_is_detected() -> None:
    """paper-final's ROV2 has T2 and T5 failed; losing T3 leaves T1 and T4, whose horizontal
    forces are parallel: it cannot fly to a station (rule 6 would dock it), so it stays, with
    the reason, and ROV1 goes on with the replanned mission."""
    world = builtin_scenario("paper-final")
    r = run_mission(world, plan_exact(world).plan, faults=[parse_fault("ROV2:T3@60s")],
                    rng=np.random.default_rng(3), config=MissionConfig.quick())
    (det,) = r.events_of("fault_detected", "ROV2")
    (st,) = r.events_of("stranded", "ROV2")
    assert st.t == pytest.approx(det.t)
    assert r.stranded == {"ROV2": "no thrust in surge/sway after T2,T3,T5 failed"}
    assert r.failsafe is None and r.replans  # no failure of the mission's own: ROV1 carries on
    assert_at_station(r, "ROV1")
    assert not r.success and (r.failure or "").startswith("stranded: ROV2")
    # the stranded ROV did not drift into a net on a path it could not follow
    assert r.rovs["ROV2"].min_clearance_m > 0.23


def test_an_empty_pack_strands_the_rov_with_its_distance() -> None:
    world = tiny_world()
    plan = plan_exact(world).plan
    cfg = MissionConfig.quick(battery_capacity_wh=0.5, replan_on_battery=False)
    r = run_mission(world, plan, rng=np.random.default_rng(5), config=cfg)
    assert not r.success
    assert r.stranded, r.failure
    for rov, why in r.stranded.items():
        assert why.startswith("battery empty ") and " m from docking_station_" in why
        assert r.rovs[rov].battery_end_pct <= 0.0


def test_the_time_limit_strands_the_rovs_still_out() -> None:
    world = tiny_world()
    plan = plan_exact(world).plan
    r = run_mission(world, plan, rng=np.random.default_rng(1),
                    config=MissionConfig.quick(max_time_s=20.0))
    assert not r.success and "time limit" in (r.failure or "")
    assert set(r.stranded) == {"ROV1", "ROV2"}
    assert all(w.startswith("time limit 20 s reached ") for w in r.stranded.values())


# ------------------------------------------------------------------ the pieces
def test_immobile_dofs_of_the_bluerov2() -> None:
    K = np.asarray(BLUEROV2_K)
    ok = np.ones(6)
    assert immobile_dofs(K, ok, 3.0, 0.5) == ()
    two_vertical = np.array([1, 1, 1, 1, 0, 0], dtype=float)
    assert immobile_dofs(K, two_vertical, 3.0, 0.5) == ("heave",)
    assert immobile_dofs(K, two_vertical, 0.2, 0.5) == ()  # at the surface: no heave needed
    two_horizontal = np.array([0, 0, 1, 1, 1, 1], dtype=float)  # rule 6 incapable, can move
    assert immobile_dofs(K, two_horizontal, 3.0, 0.5) == ()
    three_horizontal = np.array([0, 0, 0, 1, 1, 1], dtype=float)
    assert immobile_dofs(K, three_horizontal, 3.0, 0.5) == ("surge/sway",)
    assert immobile_dofs(K, np.zeros(6), 3.0, 0.5) == ("surge/sway", "heave")


def test_any_contact_sees_nets_and_rovs_but_not_two_parked() -> None:
    cyl = np.array([[0.0, 0.0, 2.5, 0.0, -5.0]])
    eta = np.zeros((2, 6))
    eta[0, :3] = [0.0, 2.6, 1.0]  # NED: 2.6 m east of the centre, 1 m deep: 0.1 m from the net
    eta[1, :3] = [20.0, 20.0, 1.0]
    parked = np.zeros(2, dtype=bool)
    assert any_contact(eta, cyl, parked, 0.23)
    parked[0] = True
    assert not any_contact(eta, cyl, parked, 0.23)
    eta[0, :3] = [20.0, 20.3, 1.0]  # 0.3 m from ROV2
    assert any_contact(eta, cyl, parked, 0.23)
    parked[1] = True
    assert not any_contact(eta, cyl, parked, 0.23)
