"""CASES.md planning cases: the exact planner meets every case's "a correct plan" column, and
the column checks reject plans that miss it."""

from __future__ import annotations

import pytest

from aquachat.bench.cases import (
    PLANNING_CASES,
    check_case,
    get_case,
    intermediate_dockings,
    paper_example_plan_text,
)
from aquachat.planning.exact import plan_exact
from aquachat.planning.interpret import interpret
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan


@pytest.mark.parametrize("objective", ["distance", "makespan"])  # the paper's, the default
@pytest.mark.parametrize("case_id", list(PLANNING_CASES))
def test_exact_planner_meets_every_case(case_id, objective):
    case = get_case(case_id)
    world = case.scenario()
    plan = plan_exact(world, case.intent(world), objective=objective).plan
    verdict = check_case(case, plan)
    assert verdict.ok, verdict.problems
    # the offline interpreter reads the verbatim instruction as the column implies
    assert interpret(case.instruction, world).model_dump(exclude={"text"}) == case.intent(
        world
    ).model_dump(exclude={"text"})


def test_case_ids_and_paper_figures():
    assert list(PLANNING_CASES) == [
        "prompt-1", "prompt-2", "prompt-3", "prompt-4", "prompt-5", "s1", "s2", "s3", "s4",
    ]
    assert get_case("prompt-3").paper["CLP_PSR"] == 0
    with pytest.raises(KeyError, match="known"):
        get_case("prompt-9")


def test_the_papers_example_fails_case_1():
    verdict = check_case(get_case("prompt-1"), paper_example_plan_text())
    assert not verdict.valid and not verdict.ok
    assert any("Battery" in p for p in verdict.problems)


def _swap_rov2_order(plan: Plan) -> Plan:
    """ROV2's inspections of cage_4 and cage_5 swapped (still a valid plan)."""
    rp = plan["ROV2"]
    acts = list(rp.actions)
    i4 = next(i for i, a in enumerate(acts) if isinstance(a, MoveTo) and a.target == "cage_4")
    i5 = next(i for i, a in enumerate(acts) if isinstance(a, MoveTo) and a.target == "cage_5")
    acts[i4:i4 + 2], acts[i5:i5 + 2] = acts[i5:i5 + 2], acts[i4:i4 + 2]
    return Plan({**plan.rovs, "ROV2": RovPlan(tuple(acts), rp.battery_status, rp.thruster_status)})


def test_column_checks_can_fail():
    # case 2 with ROV2's order changed: the validator (ordered intent) or the column rejects it
    case = get_case("prompt-2")
    world = case.scenario()
    good = plan_exact(world, case.intent(world)).plan
    assert not check_case(case, _swap_rov2_order(good)).ok
    # S2's column forbids intermediate docking; distance alone picks a plan with one (why the
    # planner minimises dockings first), and the column check catches it
    s2 = get_case("s2")
    s2_world = s2.scenario()
    plan = plan_exact(s2_world, s2.intent(s2_world), minimize_dockings=False,
                      objective="distance").plan
    assert any(intermediate_dockings(plan, r) for r in plan)
    verdict = check_case(s2, plan)
    assert verdict.valid and not verdict.meets_case
    # S4: ROV1 inspecting anything breaks the column (and the thruster rule)
    s4 = get_case("s4")
    bad = Plan({
        "ROV1": RovPlan((MoveTo("cage_1", 3.0, 0.0, 0.0),
                         InspectNet("cage_1", "top-to-bottom"),
                         MoveTo("docking_station_1", 10.0, 0.0, 0.0))),
        "ROV2": RovPlan(()),
    })
    assert not check_case(s4, bad).ok


def test_run_planning_cases_counts_failures_and_refusals():
    from aquachat.bench.cases import run_planning_cases
    from aquachat.planning.intent import IntentError

    runs = run_planning_cases()
    assert [r.case_id for r in runs] == list(PLANNING_CASES)
    assert all(r.psr == 100.0 and not r.problems for r in runs)

    def refuses(world, instruction):  # noqa: ANN001, ANN202 - a planner that always refuses
        raise IntentError("no")

    (bad,) = run_planning_cases(refuses, ["s4"], runs=3)
    assert bad.successes == 0 and bad.psr == 0.0 and "IntentError" in bad.problems[0]
    (paper,) = run_planning_cases(lambda w, i: paper_example_plan_text(), ["prompt-1"], runs=2)
    assert paper.successes == 0 and any("Battery" in p for p in paper.problems)
    with pytest.raises(ValueError, match="runs"):
        run_planning_cases(runs=0)


def test_bench_cases_cli():
    import json

    from typer.testing import CliRunner

    from aquachat.cli import app

    runner = CliRunner()
    res = runner.invoke(app, ["bench", "cases", "--json"])
    assert res.exit_code == 0, res.stdout
    rows = json.loads(res.stdout)
    assert [r["case"] for r in rows] == list(PLANNING_CASES)
    assert all(r["psr_pct"] == 100.0 for r in rows)
    table = runner.invoke(app, ["bench", "cases", "s1", "prompt-3"])
    assert table.exit_code == 0 and "prompt-3" in table.stdout
    assert runner.invoke(app, ["bench", "cases", "s9"]).exit_code == 2
