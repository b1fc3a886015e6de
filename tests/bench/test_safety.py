"""The fault-safety benchmark (aquachat.bench.safety): schedules, one flown case, the summary."""

from __future__ import annotations

import numpy as np
import pytest

from aquachat.bench.safety import (
    SafetyRow,
    plan_span_s,
    random_fault_schedule,
    run_safety_benchmark,
    summarize,
)
from aquachat.mission.config import MissionConfig
from aquachat.planning.exact import plan_exact
from aquachat.world import Scenario, builtin_scenario


def test_schedules_are_seeded_and_within_the_span() -> None:
    world = builtin_scenario("paper-final")
    a = [random_fault_schedule(world, np.random.default_rng(s), 400.0, 3) for s in range(40)]
    b = [random_fault_schedule(world, np.random.default_rng(s), 400.0, 3) for s in range(40)]
    assert a == b
    declared = {(r.id, t) for r in world.rovs for t in r.faulty_thrusters}
    kinds = set()
    for sched in a:
        assert 1 <= len(sched) <= 3
        assert len({(f.rov, f.thruster) for f in sched}) == len(sched)
        for f in sched:
            assert 0.0 <= f.at_s < 400.0 and (f.rov, f.thruster) not in declared
            assert f.health == 0.0 or 0.2 <= f.health <= 0.8
            kinds.add("fail" if f.health == 0.0 else "degrade")
    assert kinds == {"fail", "degrade"}
    with pytest.raises(ValueError, match="span_s"):
        random_fault_schedule(world, np.random.default_rng(0), 0.0)


def _tiny() -> Scenario:
    return Scenario.model_validate({
        "id": "tiny-safety",
        "cages": [{"id": "cage_1", "x": 0.0, "y": 0.0, "net_bottom": -2.5}],
        "docking_stations": [{"id": "docking_station_1", "x": 6.0, "y": 7.0},
                             {"id": "docking_station_2", "x": 6.0, "y": -7.0}],
        "rovs": [{"id": "ROV1", "position": [-6.0, 0.0, -1.0], "battery": 100},
                 {"id": "ROV2", "position": [8.0, 0.0, -1.0], "battery": 100}],
    })


def test_a_small_benchmark_runs_and_accounts_for_every_rov() -> None:
    world = _tiny()
    cfg = MissionConfig.quick()
    plan = plan_exact(world).plan
    assert plan_span_s(world, plan, cfg) > 0.0
    seen: list[SafetyRow] = []
    rows = run_safety_benchmark(world, 2, np.random.default_rng(7), cfg, plan=plan,
                                progress=seen.append)
    assert rows == seen and [r.case for r in rows] == [0, 1]
    for r in rows:
        assert r.faults and set(r.status) == {"ROV1", "ROV2"}
        assert r.accounted
        assert all(s.startswith(("docked at", "stranded: ")) for s in r.status.values())
        assert r.min_clearance_m > 0.0
        doc = r.to_dict()
        assert doc["safe"] == r.safe and doc["faults"] == list(r.faults)
    again = run_safety_benchmark(world, 2, np.random.default_rng(7), cfg, plan=plan)
    assert [r.faults for r in again] == [r.faults for r in rows]
    assert [r.min_clearance_m for r in again] == [r.min_clearance_m for r in rows]
    s = summarize(rows)
    assert s.n == 2 and s.min_clearance_worst_m == min(r.min_clearance_m for r in rows)
    assert s.lines()[0].startswith("cases 2:")


def _row(case: int, clear: float, sep: float | None, status: dict[str, str]) -> SafetyRow:
    return SafetyRow(case, ("ROV1:T2@10s:0",), True, None, 0, clear, sep, 0, 0, status,
                     True, False, 100.0, 1.0)


def test_summary_medians_worst_and_reasons() -> None:
    rows = [_row(0, 0.5, 10.0, {"ROV1": "docked at docking_station_1"}),
            _row(1, 0.4, 3.0, {"ROV1": "stranded: battery empty 12 m from docking_station_2"}),
            _row(2, 0.45, 20.0, {"ROV1": "stranded: battery empty 40 m from docking_station_2"}),
            _row(3, 0.6, 30.0, {"ROV2": "stranded: no thrust in heave after T5,T6 failed"})]
    s = summarize(rows)
    assert s.min_clearance_median_m == 0.475 and s.min_clearance_worst_m == 0.4
    assert s.min_separation_median_m == 15.0 and s.min_separation_worst_m == 3.0
    assert s.worst_case == 1 and s.n_stranded_rovs == 3
    assert s.stranded_reasons == {"battery empty N m from docking_station_2": 2,
                                  "no thrust in heave after T5,T6 failed": 1}
    with pytest.raises(ValueError):
        summarize([])
