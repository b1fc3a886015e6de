"""RRT* with path shortening: collision-free, seedable, close to the exact shortest path."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path as FsPath

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from aquachat.guidance.geometry import (
    Bounds,
    Cylinder,
    inflate_all,
    segment_clearance,
    segments_collide,
)
from aquachat.guidance.rrt import (
    Path,
    PlanningError,
    RRTStarParams,
    path_length,
    plan_path,
    shorten_path,
    tighten_path,
)
from aquachat.guidance.shortest import shortest_path

CAGES = tuple(Cylinder(x, y, 2.5, 0.0, -5.0) for x, y in
              [(0, 0), (20, 20), (20, -20), (-20, 20), (-20, -20)])
BOUNDS = Bounds.around(CAGES, [[10, 0, 0], [25, 25, 0]], margin=10.0, z_min=-30.0)
MARGIN = RRTStarParams().margin

# blocked queries of the paper's world (start/goal on the 3 m inspection circles / stations)
BLOCKED = [
    ((3.0, 0.0, 0.0), (-3.0, 0.0, 0.0)),  # around the own cage
    ((20.0, 23.0, 0.0), (20.0, -23.0, 0.0)),  # around cage 2 and cage 3
    ((-23.0, -20.0, -2.5), (23.0, 20.0, -2.5)),  # diagonal through cage 1
    ((10.0, 0.0, 0.0), (-20.0, 23.0, 0.0)),
]


def _assert_collision_free(w: np.ndarray, cages=CAGES, margin=MARGIN, bounds=BOUNDS) -> None:
    infl = inflate_all(cages, margin)
    assert not segments_collide(w[:-1], w[1:], infl).any()
    assert segment_clearance(w[:-1], w[1:], infl).min() >= -1e-6
    assert bounds.contains(w).all()


@pytest.mark.parametrize("start,goal", BLOCKED)
def test_paths_never_enter_an_inflated_cage(start, goal) -> None:
    p = plan_path(start, goal, CAGES, BOUNDS, np.random.default_rng(3))
    assert isinstance(p, Path) and not p.straight_line and p.iterations > 0
    np.testing.assert_allclose(p.waypoints[0], start)
    np.testing.assert_allclose(p.waypoints[-1], goal)
    _assert_collision_free(p.waypoints)
    _assert_collision_free(p.raw_waypoints)
    assert p.length <= p.raw_length + 1e-9
    assert p.length == pytest.approx(path_length(p.waypoints))


@pytest.mark.parametrize("start,goal", BLOCKED)
def test_planar_length_close_to_and_never_below_the_exact_shortest(start, goal) -> None:
    """In the planar slice the tangent graph is the exact optimum: RRT* cannot beat it."""
    exact = shortest_path(start, goal, CAGES, margin=MARGIN).length
    p = plan_path(start, goal, CAGES, BOUNDS.with_depth(start[2]), np.random.default_rng(0))
    assert np.all(p.waypoints[:, 2] == start[2])
    assert p.length >= exact - 1e-6
    assert p.length <= 1.03 * exact


def test_3d_may_pass_beneath_a_cage() -> None:
    # at z = -5 the inflated bottom is only 0.3 m lower: the 3-D path ducks under cage 1
    start, goal = (-10.0, 0.0, -5.0), (10.0, 0.0, -5.0)
    exact2d = shortest_path(start, goal, CAGES).length
    p = plan_path(start, goal, CAGES, BOUNDS, np.random.default_rng(1))
    _assert_collision_free(p.waypoints)
    assert p.waypoints[:, 2].min() <= -5.3 + 1e-6
    assert p.length < exact2d


def test_same_seed_same_run_and_seed_matters() -> None:
    s, g = BLOCKED[2]
    a = plan_path(s, g, CAGES, BOUNDS, np.random.default_rng(42))
    b = plan_path(s, g, CAGES, BOUNDS, np.random.default_rng(42))
    c = plan_path(s, g, CAGES, BOUNDS, np.random.default_rng(43))
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    np.testing.assert_array_equal(a.raw_waypoints, b.raw_waypoints)
    assert a.iterations == b.iterations and a.tree_size == b.tree_size
    assert not np.array_equal(a.raw_waypoints, c.raw_waypoints)


def test_straight_line_when_free() -> None:
    s, g = (3.0, 0.0, 0.0), (17.0, 20.0, 0.0)
    p = plan_path(s, g, CAGES, BOUNDS, np.random.default_rng(0))
    assert p.straight_line and p.iterations == 0 and p.waypoints.shape == (2, 3)
    assert p.length == pytest.approx(math.dist(s, g))
    # with the shortcut disabled RRT* still finds (nearly) the same length
    q = plan_path(s, g, CAGES, BOUNDS, np.random.default_rng(0),
                  RRTStarParams(try_straight_line=False))
    assert not q.straight_line and q.length == pytest.approx(p.length, rel=1e-6)


def test_bad_input_raises_naming_the_field() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="start .* inside inflated cage"):
        plan_path((0.0, 2.7, -1.0), (10, 0, 0), CAGES, BOUNDS, rng)
    with pytest.raises(ValueError, match="goal .* outside the workspace"):
        plan_path((10, 0, 0), (10, 0, 1.0), CAGES, BOUNDS, rng)
    with pytest.raises(ValueError, match="margin"):
        RRTStarParams(margin=0.5)
    with pytest.raises(ValueError, match="goal_bias"):
        RRTStarParams(goal_bias=1.0)
    with pytest.raises(ValueError, match="shape"):
        plan_path((1, 2), (10, 0, 0), CAGES, BOUNDS, rng)


def test_planning_error_when_the_goal_is_cut_off() -> None:
    wall = (Cylinder(0.0, 0.0, 6.0, 0.0, -10.0),)
    b = Bounds(-10, 10, -5, 5, -2.0, -2.0)  # planar slice entirely cut by the cylinder
    with pytest.raises(PlanningError, match="no path"):
        plan_path((-8, 0, -2), (8, 0, -2), wall, b, np.random.default_rng(0),
                  RRTStarParams(max_iterations=200))


def test_callback_sees_every_added_node() -> None:
    seen: list[tuple[int, np.ndarray, np.ndarray, float]] = []
    p = plan_path(BLOCKED[0][0], BLOCKED[0][1], CAGES, BOUNDS, np.random.default_rng(5),
                  callback=lambda i, n, par, c: seen.append((i, n, par, c)))
    assert len(seen) == p.tree_size - 1
    assert all(math.dist(n, par) <= RRTStarParams().step_size + 1e-9 for _, n, par, _ in seen)
    assert math.isfinite(seen[-1][3])


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), iters=st.integers(0, 200))
def test_shortening_never_lengthens_and_stays_free(seed, iters) -> None:
    s, g = BLOCKED[1]
    raw = plan_path(s, g, CAGES, BOUNDS.with_depth(0.0), np.random.default_rng(7),
                    RRTStarParams(shortcut_iterations=0, tighten_passes=0)).raw_waypoints
    w = shorten_path(raw, CAGES, np.random.default_rng(seed), iters)
    np.testing.assert_allclose(w[0], s)
    np.testing.assert_allclose(w[-1], g)
    assert path_length(w) <= path_length(raw) + 1e-9
    _assert_collision_free(w)
    t = tighten_path(w, CAGES, passes=4)
    assert path_length(t) <= path_length(w) + 1e-9
    _assert_collision_free(t)


def _load_bench():
    path = FsPath(__file__).resolve().parents[2] / "benchmarks" / "bench_rrt.py"
    spec = importlib.util.spec_from_file_location("_aquachat_bench_rrt", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses resolve annotations through sys.modules
    spec.loader.exec_module(mod)
    return mod


def test_ompl_comparison_runs_on_two_queries() -> None:
    pytest.importorskip("ompl")
    bench = _load_bench()
    cages, bounds = bench.paper_world()
    queries = [
        bench.Query((3.0, 0.0, 0.0), (-3.0, 0.0, 0.0), bounds.with_depth(0.0), "planar"),
        bench.Query((10.0, 0.0, 0.0), (-20.0, 23.0, 0.0), bounds, "3d"),
    ]
    res = bench.run_ompl(queries, cages, "BITstar", 0.02, seed=1)
    assert len(res) == 2 and all(r.planner == "BITstar" for r in res)
    for r in res:
        if math.isfinite(r.length):
            assert r.length >= r.exact * (1 - 1e-3) or r.section == "3d"


_free_xy = st.tuples(st.floats(-30.0, 33.0), st.floats(-30.0, 33.0))


def _ends_are_free(s, g) -> bool:
    return not segments_collide([s, g], [s, g], inflate_all(CAGES, MARGIN)).any()


def _check_planar_query(s, g, z, seed, planner=plan_path) -> None:
    """The planner's path from ``s`` to ``g`` at depth ``z`` is free and within 10 % of the exact
    optimum, never shorter."""
    bounds = BOUNDS.with_depth(z)
    p = planner(s, g, CAGES, bounds, np.random.default_rng(seed))
    _assert_collision_free(p.waypoints, bounds=bounds)
    exact = shortest_path(s, g, CAGES, margin=MARGIN).length
    assert p.length >= exact - 1e-6
    assert p.length <= 1.10 * exact + 1e-9


@settings(max_examples=15, deadline=None)
@given(a=_free_xy, b=_free_xy, z=st.sampled_from([0.0, -2.5, -5.0]), seed=st.integers(0, 99))
@example(a=(3.0, 0.0), b=(-3.0, 0.0), z=0.0, seed=0)  # blocked: around its own cage
@example(a=(-23.0, -20.0), b=(23.0, 20.0), z=-2.5, seed=1)  # blocked: diagonal through cage 1
def test_random_planar_queries_are_free_and_never_beat_the_exact_optimum(a, b, z, seed) -> None:
    s, g = (a[0], a[1], z), (b[0], b[1], z)
    assume(_ends_are_free(s, g))  # an end inside an inflated cage is rejected (tested elsewhere)
    _check_planar_query(s, g, z, seed)


def test_the_planar_query_check_fails_on_a_broken_planner() -> None:
    """Mutation check: a planner that flies straight through a cage, or returns a detour longer
    than 10 % over the optimum, fails the property's assertions."""
    s, g = (3.0, 0.0, 0.0), (-3.0, 0.0, 0.0)
    assert _ends_are_free(s, g)

    def straight(s, g, cages, bounds, rng):
        return Path(np.array([s, g], dtype=float), np.array([s, g], dtype=float), 0, 2, True)

    def detour(s, g, cages, bounds, rng):
        w = np.array([s, (3.0, 4.0, 0.0), (-3.0, 4.0, 0.0), g], dtype=float)
        return Path(w, w, 0, 4, False)

    for broken in (straight, detour):
        with pytest.raises(AssertionError):
            _check_planar_query(s, g, 0.0, 0, planner=broken)
    _check_planar_query(s, g, 0.0, 0)  # the real planner passes the same check
