"""Objectives of the exact planner (issue 14, item 1): brute force over every discrete plan of
tiny worlds (assignment, order, docking places and stations, helix directions, distinct final
stations; angles by the planner's certified refinement) agrees with plan_exact for distance,
makespan and energy; the default objective and the paper cases are unchanged."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from _brute_force import every_route  # tests/ is on sys.path (tests/conftest.py)
from aquachat.guidance.helix import HelixTrajectory
from aquachat.guidance.timing import SpeedProfile
from aquachat.mission.battery import HOTEL_LOAD_W as BATTERY_HOTEL_W
from aquachat.mission.config import MissionConfig
from aquachat.planning.exact import plan_exact
from aquachat.planning.exact.instances import random_instance
from aquachat.planning.exact.objective import (
    DEFAULT_OBJECTIVE,
    HOTEL_LOAD_W,
    OBJECTIVES,
    TimingModel,
    objective_model,
)
from aquachat.planning.exact.problem import Problem, RovSpec
from aquachat.planning.exact.routes import empty_route
from aquachat.planning.intent import MissionIntent
from aquachat.planning.validator import validate_plan
from aquachat.world.registry import builtin_scenario

TIMING = TimingModel(recharge_time_s=120.0)


def _helix_s(P: Problem, c: int, t: TimingModel) -> float:
    top, bottom = P.cage_z_entry[c]
    return HelixTrajectory(center=P.cage_xy[c], radius=P.standoff_m, z_top=top, z_bottom=bottom,
                           pitch=t.helix_pitch, speed=t.helix_speed).duration


def _value(name: str, P: Problem, rv: RovSpec, length: float, cages: tuple[int, ...],
           docks: int, legs: int, t: TimingModel) -> float:
    """The objective's route value, written out independently of the planner's code."""
    if name == "distance":
        return length
    move_s = length / t.cruise_speed + legs * t.cruise_speed / t.accel
    helix = sum(_helix_s(P, c, t) for c in cages)
    if name == "makespan":
        return move_s + helix + docks * t.recharge_time_s
    model = objective_model(P, "energy", t)
    return (model.move_w * move_s + model.helix_w * helix
            + t.hotel_w * docks * t.recharge_time_s) / 3600.0


def _brute_force(P: Problem, name: str, t: TimingModel) -> tuple[int, float]:
    """(least fleet dockings, least value with them) over every discrete plan."""
    n, nr = P.n_cages, len(P.rovs)
    part: dict[tuple[int, tuple[int, ...], int], tuple[int, float]] = {}
    for ri, rv in enumerate(P.rovs):
        for f in range(P.n_stations):
            rt = empty_route(P, rv, f)
            if rt is not None:
                stays = rt.final is None
                part[(ri, (), f)] = (0, 0.0 if stays else _value(name, P, rv, rt.length, (), 0,
                                                                 1, t))
            for r in range(1, n + 1):
                for subset in itertools.combinations(range(n), r):
                    best = None
                    for seq in itertools.permutations(subset):
                        for rt, m, legs in every_route(P, rv, seq, f):
                            v = _value(name, P, rv, rt.length, seq, m, legs, t)
                            if best is None or (m, v) < best:
                                best = (m, v)
                    if best is not None:
                        part[(ri, subset, f)] = best
    best_plan = None
    for owner in itertools.product(range(nr), repeat=n):
        subsets = [tuple(c for c in range(n) if owner[c] == ri) for ri in range(nr)]
        for finals in itertools.permutations(range(P.n_stations), nr):
            parts = [part.get((ri, subsets[ri], finals[ri])) for ri in range(nr)]
            if any(p is None for p in parts):
                continue
            docks = sum(p[0] for p in parts)
            vals = [p[1] for p in parts]
            value = max(vals) if name == "makespan" else math.fsum(vals)
            if best_plan is None or (docks, value) < best_plan:
                best_plan = (docks, value)
    assert best_plan is not None
    return best_plan


def _docks(plan) -> int:
    return sum(max(0, sum(1 for a in rp.actions if getattr(a, "is_docking", False)) - 1)
               for rp in plan.rovs.values())


@pytest.mark.parametrize("name", OBJECTIVES)
@pytest.mark.parametrize("seed,n_cages", [(0, 3), (1, 3), (2, 3), (3, 4)])
def test_plan_exact_matches_brute_force(name: str, seed: int, n_cages: int) -> None:
    sc = random_instance(np.random.default_rng(seed), 2, n_cages, 2, battery_range=(35.0, 60.0))
    intent = MissionIntent.inspect_all(sc)
    P = Problem(sc, intent)
    docks, value = _brute_force(P, name, TIMING)
    res = plan_exact(sc, intent, objective=name, timing=TIMING, time_limit_s=60.0)
    assert res.objective == name
    assert res.optimal, res.explanation
    assert validate_plan(res.plan, sc, intent).valid
    assert _docks(res.plan) == docks
    assert res.objective_value == pytest.approx(value, rel=1e-6)
    assert res.objective_lower_bound <= res.objective_value * (1 + 1e-9)
    assert res.objective_lower_bound >= value * (1 - 1e-6)


def test_makespan_balances_the_fleet_on_paper_w0() -> None:
    sc = builtin_scenario("paper-w0")
    by_distance = plan_exact(sc, objective="distance")
    by_time = plan_exact(sc, objective="makespan")
    assert by_time.optimal and validate_plan(by_time.plan, sc).valid
    assert by_time.makespan_s < 0.8 * by_distance.makespan_s
    assert by_time.total_distance_m >= by_distance.total_distance_m
    assert _docks(by_time.plan) == _docks(by_distance.plan)


#: Least total travel (m) of "Inspect all fish nets" per paper world (docs/BENCHMARKS.md, the
#: paper's measure): what ``objective="distance"`` must keep giving.
PAPER_DISTANCE_M = {"paper-w0": 151.96, "paper-w4": 152.21, "paper-s1": 151.96,
                    "paper-s2": 163.35, "paper-s3": 163.35, "paper-s4": 179.63,
                    "paper-final": 163.35}


@pytest.mark.parametrize("sid", sorted(PAPER_DISTANCE_M))
def test_default_objective_is_makespan_and_distance_is_unchanged(sid: str) -> None:
    sc = builtin_scenario(sid)
    default, by_time = plan_exact(sc), plan_exact(sc, objective="makespan")
    by_distance = plan_exact(sc, objective="distance")
    assert DEFAULT_OBJECTIVE == "makespan"
    assert default.objective == "makespan" and default.objective_unit == "s"
    assert default.plan == by_time.plan and default.optimal
    assert default.objective_value == pytest.approx(default.makespan_s, rel=1e-12)
    assert _docks(default.plan) == _docks(by_distance.plan)  # dockings still first
    assert default.makespan_s <= by_distance.makespan_s * (1 + 1e-9)
    assert default.total_distance_m >= by_distance.total_distance_m * (1 - 1e-9)
    # the distance objective, asked for explicitly, is what it was
    assert by_distance.objective == "distance" and by_distance.objective_unit == "m"
    assert by_distance.optimal
    assert by_distance.total_distance_m == pytest.approx(PAPER_DISTANCE_M[sid], abs=0.005)
    assert by_distance.objective_value == pytest.approx(by_distance.total_distance_m,
                                                        rel=1e-12)
    assert by_distance.objective_lower_bound == by_distance.lower_bound_m
    assert by_distance.makespan_s > 0 and by_distance.energy_wh > 0


def test_the_default_gives_both_rovs_of_paper_w0_work() -> None:
    """Issue 14: by distance ROV1 takes four cages (with a docking) while ROV2 idles after one;
    the default plan shares them and finishes sooner."""
    sc = builtin_scenario("paper-w0")
    default, by_distance = plan_exact(sc), plan_exact(sc, objective="distance")
    assert sorted(len(c) for c in by_distance.plan.inspected.values()) == [1, 4]
    assert all(len(c) >= 2 for c in default.plan.inspected.values())
    assert default.makespan_s <= by_distance.makespan_s
    assert default.makespan_s == pytest.approx(2429.18, abs=0.01)
    assert validate_plan(default.plan, sc).findings == ()


def test_timing_model_defaults_are_the_executors() -> None:
    cfg, t = MissionConfig(), TimingModel()
    for name in ("cruise_speed", "accel", "helix_pitch", "helix_speed", "recharge_time_s",
                 "incapable_speed"):
        assert getattr(t, name) == getattr(cfg, name), name
    assert HOTEL_LOAD_W == BATTERY_HOTEL_W == t.hotel_w
    # a run's settings (MissionConfig.hotel_w None: the battery module's load) give the model
    assert TimingModel.from_settings(cfg) == t
    quick = TimingModel.from_settings(MissionConfig.quick())
    assert (quick.helix_pitch, quick.helix_speed) == (MissionConfig.quick().helix_pitch,
                                                      MissionConfig.quick().helix_speed)


@pytest.mark.parametrize("length", [0.0, 0.3, 1.0, 2.5, 2.6, 10.0, 100.0])
def test_leg_time_model_bounds_the_trapezoid(length: float) -> None:
    t = TimingModel()
    model = t.cruise_speed, t.accel
    trapezoid = SpeedProfile(length, *model).duration
    bound = length / t.cruise_speed + t.cruise_speed / t.accel
    assert trapezoid <= bound + 1e-12
    if length >= t.cruise_speed ** 2 / t.accel:
        assert trapezoid == pytest.approx(bound, rel=1e-12)


def test_unknown_objective_is_refused() -> None:
    with pytest.raises(ValueError, match="objective"):
        plan_exact(builtin_scenario("paper-w0"), objective="speed")


def test_api_and_cli_objective() -> None:
    from typer.testing import CliRunner

    from aquachat import api
    from aquachat.cli import app

    res = api.plan("Inspect all fish nets", "paper-w0", objective="makespan")
    assert res.exact is not None and res.exact.objective == "makespan" and res.valid
    with pytest.raises(api.InputError, match="objective"):
        api.plan("Inspect all fish nets", "paper-w0", objective="speed")
    with pytest.raises(api.InputError, match="objective"):
        api.plan("Inspect all fish nets", "paper-w0", objective="energy", approach="clp")
    got = CliRunner().invoke(app, ["plan", "Inspect all fish nets", "--objective", "makespan"])
    assert got.exit_code == 0, got.output
    assert "makespan 2429" in got.output
    assert "objective makespan (after the fewest dockings)" in got.output


def test_api_and_cli_default_to_makespan_and_print_it() -> None:
    from typer.testing import CliRunner

    from aquachat import api
    from aquachat.cli import app

    res = api.plan("Inspect all fish nets", "paper-w0")
    assert res.exact is not None and res.exact.objective == "makespan" and res.valid
    assert res.exact.optimal_at == {"standoff_m": 3.0}
    by_distance = api.plan("Inspect all fish nets", "paper-w0", objective="distance")
    assert by_distance.exact is not None and by_distance.exact.objective == "distance"
    assert res.exact.makespan_s <= by_distance.exact.makespan_s
    got = CliRunner().invoke(app, ["plan", "Inspect all fish nets"])
    assert got.exit_code == 0, got.output
    assert "objective makespan (after the fewest dockings, the default)" in got.output
    assert ("makespan 2429.18 s (lower bound 2429.18 s, proven optimal at the nominal standoff "
            "3.0 m)") in got.output
    assert "total travel 194.35 m (not minimised" in got.output
    got = CliRunner().invoke(app, ["plan", "Inspect all fish nets", "--objective", "distance"])
    assert got.exit_code == 0, got.output
    assert "objective distance (after the fewest dockings)" in got.output
    assert ("total travel 151.96 m (lower bound 151.96 m, proven optimal at the nominal "
            "standoff 3.0 m)") in got.output


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_heuristic_mode_balances_the_makespan(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    from aquachat.planning.exact import planner

    monkeypatch.setattr(planner, "EXACT_MAX_SEQUENCES", 0)
    sc = random_instance(np.random.default_rng(seed), 3, 9, 2, battery_range=(60.0, 100.0))
    by_distance = plan_exact(sc, objective="distance")
    by_time = plan_exact(sc, objective="makespan")
    assert by_time.method == "heuristic" and not by_time.optimal
    assert validate_plan(by_time.plan, sc).valid
    assert _docks(by_time.plan) == _docks(by_distance.plan)
    assert by_time.makespan_s <= by_distance.makespan_s * (1 + 1e-9)
    assert by_time.objective_lower_bound <= by_time.objective_value
