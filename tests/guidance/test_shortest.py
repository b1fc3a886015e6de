"""Exact constant-depth shortest path (tangent visibility graph)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from aquachat.guidance.geometry import Cylinder, point_clearance
from aquachat.guidance.rrt import path_length
from aquachat.guidance.shortest import shortest_path, shortest_path_2d

PAPER = [Cylinder(x, y, 2.5, 0.0, -5.0) for x, y in
         [(0, 0), (20, 20), (20, -20), (-20, 20), (-20, -20)]]


def _around_one_disk(d: float, r: float) -> float:
    """Two tangents and the arc between them, for points at (-d, 0), (d, 0) and a disk at 0."""
    return 2.0 * math.sqrt(d * d - r * r) + r * (math.pi - 2.0 * math.acos(r / d))


def test_one_disk_analytic() -> None:
    sp = shortest_path([-10, 0, -2], [10, 0, -2], [Cylinder(0, 0, 2.5)], margin=0.3)
    assert sp.length == pytest.approx(_around_one_disk(10.0, 2.8), rel=1e-12)
    assert sp.depth == -2.0 and np.all(sp.waypoints[:, 2] == -2.0)


def test_free_line_and_other_depth() -> None:
    sp = shortest_path([-10, 5, -2], [10, 5, -2], [Cylinder(0, 0, 2.5)])
    assert sp.length == pytest.approx(20.0)
    # beneath the inflated bottom (-5.3) the cage is not an obstacle
    sp = shortest_path([-10, 0, -6], [10, 0, -6], [Cylinder(0, 0, 2.5)])
    assert sp.length == pytest.approx(20.0) and len(sp.disks) == 0


def test_inspection_point_to_opposite_point_wraps_the_own_cage() -> None:
    # from (3, 0) to (-3, 0) around the own cage (inflated radius 2.8)
    r, d = 2.8, 3.0
    expected = 2.0 * math.sqrt(d * d - r * r) + r * (math.pi - 2.0 * math.acos(r / d))
    sp = shortest_path([3, 0, 0], [-3, 0, 0], PAPER)
    assert sp.length == pytest.approx(expected, rel=1e-12)


def test_two_disks_internal_bitangent() -> None:
    # start left of disk A, goal right of disk B; A above, B below the line: the path crosses
    # between them along an internal bitangent
    disks = np.array([[0.0, 0.5, 1.0], [4.0, -0.5, 1.0]])
    length, pts = shortest_path_2d([-3, 0], [7, 0], disks)
    assert length > 10.0
    assert length == pytest.approx(path_length(np.column_stack([pts, np.zeros(len(pts))])),
                                   rel=2e-3)


def test_start_inside_raises() -> None:
    with pytest.raises(ValueError, match="start"):
        shortest_path([0, 1, -1], [10, 0, -1], PAPER)
    with pytest.raises(ValueError, match="same depth"):
        shortest_path([5, 5, -1], [10, 0, -2], PAPER)


def test_unreachable_goal_gives_inf() -> None:
    # goal enclosed by a ring of overlapping disks
    ring = np.array([[5 * math.cos(a), 5 * math.sin(a), 1.5] for a in np.linspace(0, 2 * np.pi,
                                                                                   16,
                                                                                   endpoint=False)])
    length, pts = shortest_path_2d([20, 0], [0, 0], ring)
    assert math.isinf(length) and len(pts) == 0


disk_st = st.tuples(st.floats(-15, 15), st.floats(-15, 15), st.floats(0.5, 3.0))


@settings(max_examples=60, deadline=None)
@given(
    disks=st.lists(disk_st, min_size=1, max_size=4),
    s=st.tuples(st.floats(-20, 20), st.floats(-20, 20)),
    g=st.tuples(st.floats(-20, 20), st.floats(-20, 20)),
)
def test_shortest_path_properties(disks, s, g) -> None:
    """Feasible, no shorter than the straight line, and its polyline length agrees."""
    dk = np.array(disks)
    for p in (s, g):
        assume(np.all(np.hypot(dk[:, 0] - p[0], dk[:, 1] - p[1]) > dk[:, 2] + 1e-3))
    length, pts = shortest_path_2d(s, g, dk, arc_step=0.05)
    assume(math.isfinite(length))
    straight = math.dist(s, g)
    assert length >= straight - 1e-9
    w = np.column_stack([pts, np.zeros(len(pts))])
    poly = path_length(w)
    assert poly <= length + 1e-9  # chords of arcs are shorter
    assert poly >= length * (1 - 1e-3) - 1e-9
    cyl = [Cylinder(x, y, r, 1.0, -1.0) for x, y, r in dk]
    # the polyline's vertices lie on or outside every disk
    assert point_clearance(w, cyl).min() >= -1e-6
    # if the straight segment is free, the shortest path is that segment
    t = np.linspace(0, 1, 400)[:, None]
    line = np.asarray(s) + t * (np.asarray(g) - np.asarray(s))
    line3 = np.column_stack([line, np.zeros(len(line))])
    if point_clearance(line3, cyl).min() > 1e-3:
        assert length == pytest.approx(straight, rel=1e-9)
