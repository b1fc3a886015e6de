"""The OR-Tools / PyVRP comparison harness on tiny worlds: both solvers give valid tours that
cover every cage once within the charge limits, scored the same way as ours."""

from __future__ import annotations

import numpy as np
import pytest

from aquachat.bench.fleet_solvers import (
    FleetInstance,
    compare,
    leg_matrix,
    solve_ortools,
    solve_pyvrp,
    tours_result,
)
from aquachat.planning.exact.instances import random_instance
from aquachat.planning.exact.problem import Problem
from aquachat.planning.intent import MissionIntent
from aquachat.planning.validator import validate_plan
from aquachat.world.registry import builtin_scenario

pytest.importorskip("ortools")
pytest.importorskip("pyvrp")


def _tiny(seed: int = 3) -> FleetInstance:
    sc = random_instance(np.random.default_rng(seed), 2, 5, 2)
    return FleetInstance("tiny", sc, MissionIntent.inspect_all(sc))


@pytest.mark.parametrize("solver", ["ortools", "pyvrp"])
def test_solver_tours_are_valid_plans(solver: str) -> None:
    inst = _tiny()
    P = Problem(inst.scenario, inst.intent)
    L = leg_matrix(P)
    tours = (solve_ortools(P, L, 0.3) if solver == "ortools" else solve_pyvrp(P, L, 0.3))
    assert tours is not None
    cages = sorted(st.cage for t in tours for st in t if st.cage is not None)
    assert cages == list(range(P.n_cages))
    for rv, tour in zip(P.rovs, tours, strict=True):  # inspections per charge kept
        run, cap = 0, max(rv.start_inspections, 0)
        for st in tour:
            if st.cage is None:
                run, cap = 0, rv.charge_inspections
            else:
                run += 1
                assert run <= cap
    res = tours_result(P, tours)
    assert validate_plan(res.plan, inst.scenario, inst.intent).valid


def test_leg_matrix_is_the_planners_lower_bound_legs() -> None:
    inst = _tiny()
    P = Problem(inst.scenario, inst.intent)
    L = leg_matrix(P)
    lb = P.legs
    assert L.cage_cage[0, 1] == min(lb.cage_cage[0][0][1][1], lb.cage_cage[0][1][1][0])
    assert L.cage_station[2, 1] == min(lb.cage_station[2][0][1], lb.cage_station[2][1][1])
    assert L.start_cage[1, 3] == min(P.rovs[1].leg_start_cage[3])
    assert L.dock_penalty_mm > 1000 * (L.cage_cage.max(axis=0).sum() + L.cage_station.max())


def test_compare_rows_on_a_paper_world() -> None:
    sc = builtin_scenario("paper-w0")
    rows = compare(FleetInstance("paper-w0", sc, MissionIntent.inspect_all(sc)), 0.3)
    by = {r.solver: r for r in rows}
    assert set(by) == {"ours", "ortools", "pyvrp"}
    assert by["ours"].optimal and by["ours"].valid
    for s in ("ortools", "pyvrp"):
        assert by[s].valid
        # fewest dockings first, then distance: ours is proven optimal on this world
        assert (by["ours"].dockings, by["ours"].total_m) <= (by[s].dockings,
                                                              by[s].total_m + 1e-6)


def test_ortools_makespan_tours_are_valid_and_not_below_ours() -> None:
    inst = _tiny()
    rows = {r.solver: r for r in compare(inst, 0.3, solvers=("ours", "ortools"),
                                          objective="makespan")}
    assert rows["ours"].optimal and rows["ours"].valid and rows["ortools"].valid
    assert (rows["ours"].dockings, rows["ours"].makespan_s) <= (
        rows["ortools"].dockings, rows["ortools"].makespan_s * (1 + 1e-9))
