"""ROV-ROV separation (issue 10 item 1): measured every step, kept by slots and deconfliction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aquachat.mission.metrics import DEFAULT_BODY_RADIUS_M
from aquachat.mission.separation import (
    DEFAULT_MIN_SEPARATION_M,
    SeparationMonitor,
    SlotBook,
    pair_distances,
    separation_from_positions,
    station_slots,
)


def _two_rovs_at(distance: float) -> np.ndarray:
    eta = np.zeros((2, 6))
    eta[1, 1] = distance  # NED east: the distance is the same in either frame
    return eta


def test_default_is_two_bodies_and_a_margin() -> None:
    assert DEFAULT_MIN_SEPARATION_M == 2.0
    assert DEFAULT_MIN_SEPARATION_M > 2 * DEFAULT_BODY_RADIUS_M


@pytest.mark.parametrize(("distance", "violated"), [(1.999, True), (2.0, False), (2.001, False)])
def test_monitor_at_the_limit(distance: float, violated: bool) -> None:
    mon = SeparationMonitor(["ROV1", "ROV2"], 2.0)
    crossed = mon.step(_two_rovs_at(distance), 0.0)
    assert bool(crossed) is violated
    rep = mon.report()
    assert rep.ok is not violated
    assert rep.min_distance_m == pytest.approx(distance)
    assert rep.min_pair == ("ROV1", "ROV2") and rep.min_t_s == 0.0
    doc = rep.to_dict()
    assert doc["min_separation_m"] == pytest.approx(distance)
    assert len(doc["separation_violations"]) == int(violated)


def test_monitor_matches_the_numpy_reference_over_episodes() -> None:
    rng = np.random.default_rng(3)
    n, steps = 4, 600
    walk = np.cumsum(rng.normal(scale=0.3, size=(steps, n, 3)), axis=0)
    walk[:, :, 2] = 0.0
    t = np.arange(steps) * 0.1
    ids = [f"ROV{i + 1}" for i in range(n)]
    mon = SeparationMonitor(ids, 3.0)
    for k in range(steps):
        eta = np.zeros((n, 6))
        eta[:, :3] = walk[k]
        mon.step(eta, float(t[k]))
    got, ref = mon.report(), separation_from_positions(t, walk, ids, 3.0)
    assert ref.episodes, "the walk should produce violations"
    assert got == ref
    assert ref.min_distance_m == pytest.approx(float(pair_distances(walk).min()))


def test_no_pairs() -> None:
    rep = SeparationMonitor(["ROV1"], 2.0).report()
    assert rep.ok and math.isinf(rep.min_distance_m)
    assert rep.to_dict()["min_separation_m"] is None


# ---------------------------------------------------------------- station slots


def test_slots_are_apart_and_where_allowed() -> None:
    st = station_slots("s", (10.0, 0.0, 0.0), 4.0, max_slots=7,
                       keep=lambda p: p[:, 0] > 7.0)  # e.g. a net west of x = 7 m
    assert np.allclose(st.slots[0], (10.0, 0.0, 0.0))  # the station's own point first
    assert 1 < len(st.slots) <= 7
    assert np.all(st.slots[1:, 0] > 7.0) and np.all(st.holding[:, 0] > 7.0)
    pts = np.vstack([st.slots, st.holding])
    assert pair_distances(pts).min() >= 4.0 - 1e-9
    ring = np.linalg.norm(st.slots[1:] - st.slots[0], axis=1)
    assert np.all(np.linalg.norm(st.holding - st.slots[0], axis=1) > ring.max())


def test_more_rovs_than_slots_queue_first_come_first_served() -> None:
    book = SlotBook([station_slots("ds", (0.0, 0.0, 0.0), 4.0, max_slots=2)])
    got = [book.reserve(f"ROV{k}", "ds", (20.0, 0.0, 0.0)) for k in (1, 2, 3, 4)]
    assert [is_slot for _, is_slot in got] == [True, True, False, False]
    assert np.allclose(got[0][0], 0.0)  # the first takes the charger
    assert np.linalg.norm(got[1][0] - got[0][0]) >= 4.0
    assert np.linalg.norm(got[2][0] - got[3][0]) >= 4.0  # distinct holding points
    assert not book.has_free_slot("ds")
    assert book.reserve("ROV1", "ds", (0.0, 0.0, 0.0))[0] == pytest.approx(got[0][0])  # kept
    book.release("ROV2")  # ROV2 leaves: the first in the queue gets its slot
    point, is_slot = book.reserve("ROV3", "ds", got[2][0])
    assert is_slot and np.allclose(point, got[1][0])
    assert not book.reserve("ROV4", "ds", got[3][0])[1]  # still waiting
    # a slot next to an ROV holding still elsewhere is not handed out
    point, kind, _ = SlotBook([station_slots("ds", (0.0, 0.0, 0.0), 4.0)]).choose(
        "ROV9", "ds", (9.0, 0.0, 0.0), avoid=[(0.5, 0.0, 0.0)], avoid_radius=3.0)
    assert kind == "slot" and np.linalg.norm(point[:2] - (0.5, 0.0)) >= 3.0


# ---------------------------------------------------------------- missions (issue 10 cases)


def _fly(sid: str, faults: tuple[str, ...] = (), objective: str = "distance",
         **config: object):
    from aquachat.mission.config import MissionConfig
    from aquachat.mission.executor import run_mission
    from aquachat.mission.faults import parse_fault
    from aquachat.planning.exact import plan_exact
    from aquachat.planning.interpret import interpret
    from aquachat.world.registry import builtin_scenario

    world = builtin_scenario(sid)
    intent = interpret("Inspect all fish nets", world)
    # the least-distance plan: the issue-10 cases below are its timelines (the planner's
    # default objective is now the makespan)
    plan = plan_exact(world, intent, objective=objective).plan
    cfg = MissionConfig(**config)  # type: ignore[arg-type]
    return run_mission(world, plan, intent=intent, faults=[parse_fault(f) for f in faults],
                       rng=np.random.default_rng(0), config=cfg)


@pytest.mark.parametrize(("sid", "faults"), [
    ("paper-final", ("ROV1:T2@300s", "ROV1:T4@900s")),  # was 0.080 m at t = 1724.4 s
    ("paper-final", ()),
    ("paper-s4", ()),  # was 0.079 m at t = 1667.4 s: ROV2 recharged where ROV1 was parked
])
def test_rovs_keep_apart_and_succeed(sid: str, faults: tuple[str, ...]) -> None:
    res = _fly(sid, faults)
    sep = res.separation
    assert sep is not None and sep.ok, sep.describe()
    assert sep.min_distance_m >= 2.0
    assert res.success, res.failure
    assert not res.events_of("separation_violation")
    if faults:  # both ROVs used docking_station_1: ROV2 got another slot than parked ROV1
        slots = res.events_of("slot", "ROV2")
        assert slots and slots[0].data["station"] == "docking_station_1"
        assert res.final_plan["ROV2"].actions  # the plan still names the station
        assert any(a.target == "docking_station_1" for a in res.final_plan["ROV2"].actions)


def test_the_readme_main_job_by_the_default_makespan_keeps_apart_and_succeeds() -> None:
    """paper-w0 "Inspect all fish nets" planned by the default objective: both ROVs work (ROV1
    two cages after recharging, ROV2 three), apart, and the mission ends sooner than the
    least-distance plan's 3360.7 s."""
    res = _fly("paper-w0", objective="makespan")
    assert res.separation is not None and res.separation.ok, res.separation.describe()
    assert res.success, res.failure
    assert sorted(len(r.cages_inspected) for r in res.rovs.values()) == [2, 3]
    assert res.sim_time_s < 3360.0


def test_queueing_at_a_full_station_keeps_apart() -> None:
    res = _fly("paper-final", ("ROV1:T2@300s", "ROV1:T4@900s"), station_slots=1)
    assert res.separation is not None and res.separation.ok, res.separation.describe()
    # ROV2 comes to recharge at docking_station_1, whose one slot parked ROV1 holds for good:
    # it waits at a holding point outside the slot ring and docks there
    queued = [e for e in res.events_of("slot", "ROV2") if e.data["slot_kind"] == "hold"]
    assert queued and res.events_of("separation_wait", "ROV2")
    (full,) = res.events_of("queue_full", "ROV2")
    assert full.data["station"] == "docking_station_1" and full.data["waited_s"] < 10.0
    assert res.success, res.failure


def test_a_violation_is_not_a_success() -> None:
    from aquachat.mission.results import mission_summary

    # a minimum larger than the ROVs' start distance (23.8 m): violated at t = 0
    res = _fly("paper-final", min_separation_m=24.0, separation_margin_m=0.0, helix_pitch=2.5,
               helix_speed=0.5)
    assert not res.success
    assert res.failure is not None and "closer than 24 m" in res.failure
    doc = mission_summary(res)
    assert doc["success"] is False
    assert doc["min_separation_m"] == pytest.approx(23.79, abs=0.01)
    assert doc["min_separation_t_s"] == 0.0 and doc["min_separation_pair"] == ["ROV1", "ROV2"]
    (ep,) = doc["separation_violations"]
    assert ep["pair"] == ["ROV1", "ROV2"] and ep["start_s"] == 0.0 and ep["end_s"] > 0.0
    assert res.events_of("separation_violation")


def test_same_seed_same_run_with_slots_and_waits() -> None:
    from aquachat.mission.config import MissionConfig
    from aquachat.mission.executor import run_mission
    from aquachat.mission.faults import parse_fault
    from aquachat.planning.exact import plan_exact
    from aquachat.world.registry import builtin_scenario

    world = builtin_scenario("paper-final")
    plan = plan_exact(world, objective="distance").plan  # the issue-10 case's timeline
    faults = [parse_fault("ROV1:T2@70s"), parse_fault("ROV1:T4@100s")]  # was 0.042 m at 310.9 s

    def fly():
        return run_mission(world, plan, faults=faults, rng=np.random.default_rng(11),
                           config=MissionConfig.quick())

    a, b = fly(), fly()
    assert a.separation is not None and a.separation.ok and a.success, a.failure
    assert a.events_of("slot")  # the ROVs shared a station
    assert [e.to_dict() for e in a.events] == [e.to_dict() for e in b.events]
    for rov in a.rovs:
        assert np.array_equal(a.rovs[rov].trace.sim.position, b.rovs[rov].trace.sim.position)
