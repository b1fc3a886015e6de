"""The exact planner's time limit and memory budget at any size (issue 10, bounded input).

Deadlines are checked with a fake clock that expires when a chosen phase begins (no wall-clock
assertion); memory budgets at and around the planner's own estimates; a 1,000-cage world with
a small time limit gives a valid plan.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from aquachat.cli import app
from aquachat.planning.exact import (
    DENSE_MAX_CAGES,
    ExactResult,
    PlanningBudgetExceeded,
    plan_exact,
    random_instance,
    scale_instance,
)
from aquachat.planning.exact import planner as exact_planner
from aquachat.planning.exact import scale as exact_scale
from aquachat.planning.exact.heuristic import Heuristic
from aquachat.planning.exact.problem import Problem, lazy_row_bytes
from aquachat.planning.exact.scale import ScaleHeuristic, hilbert_keys, scale_bound, scale_bytes
from aquachat.planning.exact.search import ExactSearch
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.planning.rollout import rollout
from aquachat.planning.validator import validate_plan
from aquachat.world.models import Scenario
from aquachat.world.registry import builtin_scenario

_MIB = 1024 * 1024


class _ExpiringClock:
    """A fake time source: 0 until :meth:`expire`, then far past any deadline; counts reads."""

    def __init__(self) -> None:
        self.t = 0.0
        self.reads = 0
        self.reads_at_expiry: int | None = None

    def __call__(self) -> float:
        self.reads += 1
        return self.t

    def expire(self) -> None:
        if self.reads_at_expiry is None:
            self.reads_at_expiry = self.reads
            self.t = 1e6

    @property
    def reads_after(self) -> int:
        assert self.reads_at_expiry is not None, "the phase never ran"
        return self.reads - self.reads_at_expiry


def _expire_when(monkeypatch: pytest.MonkeyPatch, owner: Any, name: str,
                 clock: _ExpiringClock) -> None:
    """Make ``owner.name`` expire the clock before it runs."""
    original: Callable[..., Any] = getattr(owner, name)

    def wrapped(*args: Any, **kwargs: Any) -> Any:
        clock.expire()
        return original(*args, **kwargs)

    monkeypatch.setattr(owner, name, wrapped)


def _check_valid(res: ExactResult, sc: Scenario, intent: MissionIntent) -> None:
    rep = validate_plan(res.plan, sc, intent)
    assert rep.valid, rep.to_text()
    assert not rep.findings, [f.message for f in rep.findings]
    total = 0.0
    for rov in sc.rov_ids:
        ro = rollout(sc, rov, res.plan[rov], intent.start_battery(sc, rov))
        assert res.per_rov_distance_m[rov] == pytest.approx(ro.total_distance_m, abs=1e-9)
        total += ro.total_distance_m
    assert res.total_distance_m == pytest.approx(total, abs=1e-9)
    assert 0.0 <= res.lower_bound_m <= res.total_distance_m + 1e-9
    inspected = sorted(c for r in sc.rov_ids for c in res.plan.inspected[r])
    assert inspected == sorted(intent.cages)


def _scale_world(n_cages: int = 200, n_rovs: int = 3, n_stations: int = 4,
                 seed: int = 5) -> Scenario:
    return scale_instance(np.random.default_rng(seed), n_rovs, n_cages, n_stations)


# --------------------------------------------------------------------------- time limit


@pytest.mark.parametrize("phase, owner, name", [
    ("2-opt", ScaleHeuristic, "two_opt"),
    ("refine", ScaleHeuristic, "refine"),
])
def test_scale_mode_stops_at_the_deadline_in_each_phase(monkeypatch: pytest.MonkeyPatch,
                                                        phase: str, owner: Any,
                                                        name: str) -> None:
    sc = _scale_world()
    intent = MissionIntent.inspect_all(sc)
    clock = _ExpiringClock()
    _expire_when(monkeypatch, owner, name, clock)
    res = plan_exact(sc, intent, time_limit_s=5.0, clock=clock)
    assert res.method == "scale" and not res.optimal
    assert (res.stopped_by, res.stopped_in) == ("time limit", phase)
    assert "time limit" in res.explanation and phase in res.explanation
    assert clock.reads_after <= 10 * len(sc.rovs) + 10  # a few per ROV, none per cage
    _check_valid(res, sc, intent)


def test_scale_mode_bound_phase_at_the_deadline(monkeypatch: pytest.MonkeyPatch) -> None:
    sc = _scale_world()
    intent = MissionIntent.inspect_all(sc)
    clock = _ExpiringClock()
    _expire_when(monkeypatch, exact_planner, "scale_bound", clock)
    res = plan_exact(sc, intent, time_limit_s=5.0, clock=clock)
    assert (res.stopped_by, res.stopped_in) == ("time limit", "lower bound")
    assert res.lower_bound_m == 0.0  # no time left for the bound: the trivial one
    _check_valid(res, sc, intent)


def test_dense_tables_stop_at_the_deadline(monkeypatch: pytest.MonkeyPatch) -> None:
    """The deadline is read while the dense tables are built; the scale mode then plans."""
    sc = random_instance(np.random.default_rng(4), n_rovs=4, n_cages=DENSE_MAX_CAGES,
                         n_stations=4)
    intent = MissionIntent.inspect_all(sc)
    clock = _ExpiringClock()
    _expire_when(monkeypatch, Problem, "densify", clock)
    res = plan_exact(sc, intent, time_limit_s=5.0, clock=clock)
    assert (res.stopped_by, res.stopped_in) == ("time limit", "tables")
    assert res.method == "scale"
    _check_valid(res, sc, intent)


def test_exact_search_stops_at_the_deadline(monkeypatch: pytest.MonkeyPatch) -> None:
    sc = builtin_scenario("paper-w0")
    intent = MissionIntent.inspect_all(sc)
    clock = _ExpiringClock()
    _expire_when(monkeypatch, ExactSearch, "combos", clock)
    res = plan_exact(sc, intent, time_limit_s=5.0, clock=clock)
    assert (res.stopped_by, res.stopped_in) == ("time limit", "exact search")
    assert not res.optimal
    _check_valid(res, sc, intent)


def test_exact_tables_stop_at_the_deadline(monkeypatch: pytest.MonkeyPatch) -> None:
    """The deadline is read while the sequence tables are built (every CHECK_EVERY
    sequences); the heuristic then plans with what time is left."""
    sc = random_instance(np.random.default_rng(0), n_rovs=3, n_cages=6, n_stations=2)
    intent = MissionIntent.inspect_all(sc)
    clock = _ExpiringClock()
    _expire_when(monkeypatch, ExactSearch, "build_tables", clock)
    res = plan_exact(sc, intent, time_limit_s=5.0, clock=clock)
    assert (res.stopped_by, res.stopped_in) == ("time limit", "exact search")
    assert res.method == "heuristic" and not res.optimal
    assert clock.reads_after <= 40
    _check_valid(res, sc, intent)


def test_heuristic_local_search_stops_at_the_deadline(monkeypatch: pytest.MonkeyPatch) -> None:
    sc = random_instance(np.random.default_rng(0), n_rovs=3, n_cages=6, n_stations=2)
    intent = MissionIntent.inspect_all(sc)
    monkeypatch.setattr(exact_planner, "EXACT_MAX_SEQUENCES", 0)
    clock = _ExpiringClock()
    _expire_when(monkeypatch, Heuristic, "improve", clock)
    res = plan_exact(sc, intent, time_limit_s=5.0, clock=clock)
    assert res.method == "heuristic"
    assert (res.stopped_by, res.stopped_in) == ("time limit", "local search")
    _check_valid(res, sc, intent)


def test_no_stop_reported_when_the_planner_finishes() -> None:
    sc = builtin_scenario("paper-w0")
    res = plan_exact(sc, None, clock=lambda: 0.0)
    assert res.optimal and res.stopped_by == "" and res.stopped_in == ""
    assert "Stopped" not in res.explanation


def test_thousand_cages_with_a_small_time_limit() -> None:
    """1,000 cages, 10 ROVs, 8 stations, 1 s on the wall clock: a valid plan (scale mode),
    never proven optimal; on a clock that stands still the same steps give a positive bound
    (no assertion on the machine's speed)."""
    sc = scale_instance(np.random.default_rng(7), 10, 1000, 8)
    intent = MissionIntent.inspect_all(sc)
    res = plan_exact(sc, intent, time_limit_s=1.0)
    assert res.method == "scale" and not res.optimal
    assert res.memory_estimate_mb < 200.0
    _check_valid(res, sc, intent)
    if res.stopped_in != "lower bound":
        assert res.lower_bound_m > 0.0
    still = plan_exact(sc, intent, time_limit_s=1.0, clock=lambda: 0.0)
    assert still.stopped_by == "" and 0.0 < still.lower_bound_m < still.total_distance_m
    _check_valid(still, sc, intent)


# --------------------------------------------------------------------------- memory budget


def test_memory_budget_just_above_and_below_the_dense_estimate() -> None:
    sc = builtin_scenario("paper-w0")
    intent = MissionIntent.inspect_all(sc)
    free = plan_exact(sc, intent, clock=lambda: 0.0)
    est = free.memory_estimate_mb
    assert free.method == "exact" and est > 0.0
    above = plan_exact(sc, intent, clock=lambda: 0.0, memory_limit_mb=est * (1 + 1e-9))
    assert above.plan == free.plan and above.method == "exact" and above.optimal
    assert above.nodes_explored == free.nodes_explored
    assert above.lower_bound_m == free.lower_bound_m and above.stopped_by == ""
    below = plan_exact(sc, intent, clock=lambda: 0.0, memory_limit_mb=est * (1 - 1e-9))
    assert below.method == "scale" and not below.optimal
    assert (below.stopped_by, below.stopped_in) == ("memory budget", "dense tables")
    assert "memory budget" in below.explanation
    assert below.memory_estimate_mb <= est * (1 - 1e-9)
    _check_valid(below, sc, intent)
    assert below.total_distance_m >= free.total_distance_m - 1e-6


def test_memory_budget_refused_below_the_scale_estimate() -> None:
    sc = _scale_world(n_cages=300)
    intent = MissionIntent.inspect_all(sc)
    need = (scale_bytes(300, 3, 4) + lazy_row_bytes(300)) / _MIB
    with pytest.raises(PlanningBudgetExceeded, match="memory budget") as err:
        plan_exact(sc, intent, time_limit_s=5.0, memory_limit_mb=need * (1 - 1e-9))
    assert err.value.limit == "memory"
    assert err.value.needed_mb == pytest.approx(need)
    assert "300 cages" in err.value.reason
    res = plan_exact(sc, intent, time_limit_s=5.0, memory_limit_mb=need * (1 + 1e-9))
    assert res.method == "scale" and res.memory_estimate_mb <= need * (1 + 1e-9)
    _check_valid(res, sc, intent)


def test_no_cages_left_to_plan() -> None:
    """An intent with no cage (a replan after the last inspection) sizes its budget too."""
    sc = builtin_scenario("paper-w0")
    res = plan_exact(sc, MissionIntent(cages=()), clock=lambda: 0.0)
    assert sum(res.plan.inspected[r] != () for r in sc.rov_ids) == 0


@pytest.mark.parametrize("bad", [0.0, -1.0, math.inf, math.nan, True])
def test_bad_memory_limit(bad: float) -> None:
    with pytest.raises(ValueError, match="memory_limit_mb"):
        plan_exact(builtin_scenario("paper-w0"), None, memory_limit_mb=bad)


def test_cli_memory_limit_refusal_names_the_option() -> None:
    got = CliRunner().invoke(app, ["plan", "Inspect all fish nets", "--memory-limit-mb", "1"])
    assert got.exit_code == 2
    assert "--memory-limit-mb" in got.output and "memory budget" in got.output


def test_cli_says_when_a_budget_stopped_the_planner() -> None:
    """paper-w0 under a 10 MiB budget: the dense tables do not fit, the scale mode plans, and
    the output (and stderr beside --json) says so."""
    args = ["plan", "Inspect all fish nets", "--memory-limit-mb", "10"]
    got = CliRunner().invoke(app, args)
    assert got.exit_code == 0, got.output
    assert "stopped by the memory budget (dense tables)" in got.output
    got = CliRunner().invoke(app, [*args, "--json"])
    assert got.exit_code == 0
    assert "note: the planner was stopped by the memory budget" in got.output


# --------------------------------------------------------------------------- scale mode


def _with_move_cost(sc: Scenario, cost: float) -> Scenario:
    data = sc.model_dump()
    data["rules"]["move_cost_per_m"] = cost
    return Scenario.model_validate(data)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_scale_mode_valid_and_bound_below_the_optimum(seed: int,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """Forced on small worlds (dense tables off): valid plans, and its bound never exceeds
    the distance-only exact optimum."""
    sc = random_instance(np.random.default_rng(seed), n_rovs=3, n_cages=5, n_stations=2,
                         battery_range=(30.0, 60.0))
    intent = MissionIntent.inspect_all(sc)
    best = plan_exact(sc, intent, minimize_dockings=False)
    assert best.optimal
    assert scale_bound(Problem(sc, intent)) <= best.total_distance_m + 1e-9
    monkeypatch.setattr(exact_planner, "DENSE_MAX_CAGES", 0)
    res = plan_exact(sc, intent, time_limit_s=5.0)
    assert res.method == "scale"
    _check_valid(res, sc, intent)
    assert res.lower_bound_m <= best.total_distance_m + 1e-9


def test_scale_mode_keeps_assignments_order_and_move_cost(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(exact_planner, "DENSE_MAX_CAGES", 0)
    sc = random_instance(np.random.default_rng(11), n_rovs=5, n_cages=20, n_stations=2)
    ids = sc.cage_ids
    intent = MissionIntent(cages=ids, assignments=(
        Assignment(rov="ROV1", cages=(ids[7], ids[2], ids[11]), ordered=True),
        Assignment(rov="ROV2", cages=(ids[0], ids[1]), exclusive=True)))
    res = plan_exact(sc, intent, time_limit_s=5.0)
    assert res.method == "scale"
    _check_valid(res, sc, intent)
    mine = res.plan.inspected["ROV1"]
    assert [c for c in mine if c in (ids[7], ids[2], ids[11])] == [ids[7], ids[2], ids[11]]
    assert res.plan.inspected["ROV2"] == (ids[0], ids[1]) or sorted(
        res.plan.inspected["ROV2"]) == sorted((ids[0], ids[1]))
    costly = _with_move_cost(sc, 0.3)
    got = plan_exact(costly, MissionIntent.inspect_all(costly), time_limit_s=5.0)
    assert got.method == "scale"
    _check_valid(got, costly, MissionIntent.inspect_all(costly))


def test_lazy_leg_rows_equal_the_dense_tables() -> None:
    sc = random_instance(np.random.default_rng(1), 3, 12, 3)
    intent = MissionIntent.inspect_all(sc)
    dense, lazy = Problem(sc, intent), Problem(sc, intent, lazy_rows=2)
    assert dense.dense and not lazy.dense
    for name in ("cage_cage", "via_dock", "via_dock_station"):
        for i in range(dense.n_cages):
            assert getattr(lazy.legs, name)[i] == getattr(dense.legs, name)[i]
    for name in ("cage_station", "station_cage", "station_station"):
        assert getattr(lazy.legs, name) == getattr(dense.legs, name)
    lazy.densify()
    assert lazy.dense and lazy.legs == dense.legs


def test_hilbert_keys_keep_neighbours_close() -> None:
    xy = np.array([(x, y) for y in range(8) for x in range(8)], dtype=float)
    order = np.argsort(hilbert_keys(xy), kind="stable")
    steps = np.linalg.norm(np.diff(xy[order], axis=0), axis=1)
    assert np.allclose(steps, 1.0)  # a Hilbert curve visits a grid one cell at a time
    assert exact_scale.SCALE_NEIGHBOURS >= 1


def test_dense_modes_skipped_when_their_work_exceeds_half_the_time_limit() -> None:
    """The dense modes' clock-free work is estimated from the sizes; over half the limit, the
    scale mode plans (and says why); at or under it, the dense heuristic does."""
    sc = random_instance(np.random.default_rng(3), n_rovs=4, n_cages=100, n_stations=4)
    intent = MissionIntent.inspect_all(sc)
    edge = 2.0 * exact_planner.dense_seconds(100, 4)
    fast = plan_exact(sc, intent, time_limit_s=edge * (1 - 1e-9), clock=lambda: 0.0)
    assert fast.method == "scale"
    assert (fast.stopped_by, fast.stopped_in) == ("time limit", "dense tables")
    assert "over half the" in fast.explanation
    _check_valid(fast, sc, intent)
    dense = plan_exact(sc, intent, time_limit_s=edge * (1 + 1e-9))
    assert dense.method == "heuristic"
    _check_valid(dense, sc, intent)
