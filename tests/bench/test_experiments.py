"""Experiment registry, checkers (one accept and one reject each, at the limit where there is
one) and the report's aggregation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aquachat.bench.experiments import EXPERIMENTS, get_experiment
from aquachat.bench.experiments.checkers import (
    AllCagesChecker,
    ControlChecker,
    PaperCaseChecker,
    RefusalChecker,
)
from aquachat.bench.experiments.registry import draw_fault, world_of
from aquachat.bench.experiments.report import (
    paper_cell,
    paper_figures,
    paper_psr,
    summarize,
    to_csv,
    to_markdown,
)
from aquachat.mission.faults import parse_fault
from aquachat.planning.exact import plan_exact
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan


def test_registry_ids_versions_and_worlds():
    assert list(EXPERIMENTS) == ["paper-prompts-v1", "paper-scenarios-v1", "paper-control-v1",
                                 "ours-scale-v1", "ours-faults-v1", "ours-robustness-v1"]
    for exp in EXPERIMENTS.values():
        assert exp.version == 1 and exp.cases
        assert len({c.id for c in exp.cases}) == len(exp.cases)
        for case in exp.cases:
            assert case.world().id == case.world_id
    assert [c.id for c in get_experiment("paper-prompts-v1").cases] == [
        f"prompt-{k}" for k in range(1, 6)]
    assert [c.id for c in get_experiment("paper-scenarios-v1").cases] == ["s1", "s2", "s3", "s4"]
    conditions = ["Normal", "F2", "F2,5", "F2,4,5"]
    control = get_experiment("paper-control-v1").cases
    assert [c.id for c in control] == conditions + [f"{c} realistic" for c in conditions]
    assert [c.sensing for c in control] == ["ideal"] * 4 + ["realistic"] * 4
    big = get_experiment("ours-scale-v1").cases[-1].world()
    assert (len(big.rov_ids), len(big.cage_ids), len(big.docking_stations)) == (10, 50, 4)
    with pytest.raises(KeyError, match="known: paper-prompts-v1"):
        get_experiment("paper-prompts-v9")
    with pytest.raises(KeyError, match="cases: prompt-1"):
        get_experiment("paper-prompts-v1").case("prompt-9")


def test_paper_figures_name_their_table():
    figs = paper_figures()
    assert "llm-prompts" in figs["llm-prompts"]["source"]
    assert figs["llm-prompts"]["cases"]["prompt-3"]["hap"] == {"psr": 95, "exesr": 95,
                                                              "time_s": 105.0}
    assert figs["scenarios"]["cases"]["s4"]["clp"] == {"valid": False}
    assert figs["average_errors"]["cases"]["F2,4,5"]["yaw"] == 1.011
    assert paper_psr("scenarios")["s1"] == {"clp": 0.0, "hap": 100.0, "mas": 100.0}
    assert paper_cell("llm-prompts", "prompt-1", "clp") == "PSR 60, EXESR 60, 3.1 s"
    assert paper_cell("llm-prompts", "prompt-1", "exact").startswith("CLP PSR 60")
    assert paper_cell("ours", "r2-c5", "exact") == "-"
    assert paper_cell("average_errors", "F2,5 realistic", "control") == paper_cell(
        "average_errors", "F2,5", "control") == "x 0.120, y 0.119, z 0.081, yaw 0.156"


def _exact(world_id: str, checker) -> tuple[Plan, object]:
    world = world_of(world_id)
    return plan_exact(world, checker.intent(world)).plan, world


def _without_intermediate_docking(plan: Plan, rov: str) -> Plan:
    rp = plan[rov]
    acts = [a for a in rp.actions[:-1] if not (isinstance(a, MoveTo) and a.is_docking)]
    return Plan({**plan.rovs, rov: RovPlan((*acts, rp.actions[-1]), rp.battery_status,
                                           rp.thruster_status)})


def test_paper_case_checker_accepts_the_exact_plan_and_rejects_one_docking_short():
    checker = PaperCaseChecker("prompt-1")
    plan, world = _exact("paper-w0", checker)
    assert checker.judge(plan, world).ok
    docker = next(r for r in plan if sum(isinstance(a, MoveTo) and a.is_docking
                                         for a in plan[r].actions) > 1)
    v = checker.judge(_without_intermediate_docking(plan, docker), world)
    assert not v.ok and not v.valid and any("attery" in p for p in v.problems)
    assert checker.judge(None, world).problems == ("no plan accepted",)


def test_paper_case_checker_s2_rejects_a_needless_docking():
    checker = PaperCaseChecker("s2")
    plan, world = _exact("paper-s2", checker)
    assert checker.judge(plan, world).ok
    rp = plan["ROV2"]
    station = rp.actions[-1]
    extra = Plan({**plan.rovs, "ROV2": RovPlan((rp.actions[0], rp.actions[1], station,
                                                *rp.actions[2:]), rp.battery_status,
                                               rp.thruster_status)})
    v = checker.judge(extra, world)
    assert not v.ok and any("needless intermediate docking" in p or "dock" in p.lower()
                            for p in v.problems)


def _drop_last_inspection(plan: Plan) -> Plan:
    rov = next(r for r in plan if plan[r].inspected)
    acts = list(plan[rov].actions)
    k = max(i for i, a in enumerate(acts) if isinstance(a, InspectNet))
    del acts[k - 1:k + 1]  # its move_to and the inspect_net
    rp = plan[rov]
    return Plan({**plan.rovs, rov: RovPlan(tuple(acts), rp.battery_status, rp.thruster_status)})


def test_all_cages_checker_accepts_every_cage_and_rejects_one_missing():
    checker = AllCagesChecker()
    plan, world = _exact("random-r2-c5-s2-seed1", checker)
    assert checker.judge(plan, world).ok
    v = checker.judge(_drop_last_inspection(plan), world)
    assert not v.ok and any("not inspected" in p or "cage" in p for p in v.problems)


def test_refusal_checker_accepts_no_plan_and_rejects_a_valid_one():
    checker = RefusalChecker("the world has no cage_9")
    world = world_of("paper-w0")
    assert checker.judge(None, world).ok
    plan = plan_exact(world).plan
    v = checker.judge(plan, world)
    assert not v.ok and v.valid and "must be refused" in v.problems[0]


def test_control_checker_at_the_papers_value():
    paper = get_experiment("paper-control-v1").case("F2,5").checker
    assert isinstance(paper, ControlChecker)
    limit = dict(paper.paper)
    assert paper.judge_errors(dict(limit)).ok  # equal to the paper's: met
    worse = {**limit, "z": math.nextafter(limit["z"], 1.0)}
    v = paper.judge_errors(worse)
    assert not v.ok and v.problems[0].startswith("z error")
    assert paper.judge_errors({**limit, "yaw": 9.0}).ok  # yaw is reported, not judged


def test_draw_fault_is_seeded_and_parses():
    world = world_of("paper-s2")
    a = draw_fault(world, np.random.default_rng(3))
    assert a == draw_fault(world, np.random.default_rng(3))
    f = parse_fault(a)
    assert f.rov in world.rov_ids and 1 <= f.thruster <= 6 and 20.0 <= f.at_s <= 120.0


def _row(case, approach, psr, t, **extra):
    return {"experiment": "paper-prompts-v1", "case": case, "approach": approach, "llm": None,
            "psr": psr, "plan_time_s": t, "calls": 1, "prompt_tokens": 10,
            "completion_tokens": 5, **extra}


def test_summaries_median_spread_and_tables():
    rows = [_row("prompt-1", "clp", True, 1.0, executed=True, exesr=True),
            _row("prompt-1", "clp", False, 2.0), _row("prompt-1", "clp", True, 3.0,
                                                      executed=True, exesr=False),
            _row("prompt-1", "clp", True, 10.0, executed=True, exesr=True,
                 gap_distance_pct=4.0)]
    (s,) = summarize(rows)
    assert s.runs == 4 and s.psr_pct == 75.0 and s.exesr_pct == 50.0 and s.executed == 3
    assert s.time_median_s == 2.5 and s.time_min_s == 1.0 and s.time_max_s == 10.0
    assert s.time_iqr_s == pytest.approx(4.75 - 1.75)
    assert s.tokens_mean == 15.0 and s.gap_distance_pct == 4.0 and s.gap_makespan_pct is None
    md = to_markdown([s])
    assert "| prompt-1 | clp | - | 4 | 75 | 50 |" in md and "PSR 60, EXESR 60, 3.1 s" in md
    csv = to_csv([s]).splitlines()
    assert csv[0].startswith("experiment,case,approach,llm,runs") and len(csv) == 2
