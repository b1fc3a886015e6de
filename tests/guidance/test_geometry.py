"""Geometry: exact collision tests and clearance against vertical cylinders."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.guidance.geometry import (
    DEFAULT_MARGIN,
    Bounds,
    Cylinder,
    cylinder_arrays,
    inflate_all,
    point_clearance,
    point_is_free,
    points_collide,
    segment_clearance,
    segment_is_free,
    segments_collide,
)

CAGE = Cylinder(0.0, 0.0, 2.5, 0.0, -5.0)
coord = st.floats(-8.0, 8.0, allow_nan=False)
zc = st.floats(-9.0, 1.0, allow_nan=False)
point = st.tuples(coord, coord, zc)
cyl = st.builds(
    lambda cx, cy, r, zt, h: Cylinder(cx, cy, r, zt, zt - h),
    st.floats(-3, 3),
    st.floats(-3, 3),
    st.floats(0.5, 4.0),
    st.floats(-3.0, 0.5),
    st.floats(0.5, 6.0),
)


def _tuples(cs: list[Cylinder]) -> list[tuple[float, float, float, float, float]]:
    return [tuple(row) for row in cylinder_arrays(cs).tolist()]


def test_inspection_point_is_outside_the_inflated_cage() -> None:
    infl = [CAGE.inflated(DEFAULT_MARGIN)]
    assert DEFAULT_MARGIN < 0.5
    for a in np.linspace(0, 2 * np.pi, 13):
        for z in (0.0, -2.5, -5.0):
            p = np.array([3.0 * np.cos(a), 3.0 * np.sin(a), z])
            assert not points_collide(p, infl)[0]
            assert point_clearance(p, infl)[0] == pytest.approx(0.2, abs=1e-9)


def test_point_inside_and_below() -> None:
    infl = [CAGE.inflated(0.3)]
    assert points_collide([0.0, 2.7, -1.0], infl)[0]
    assert not points_collide([0.0, 2.9, -1.0], infl)[0]
    assert points_collide([0.0, 0.0, -5.2], infl)[0]  # within the inflated bottom
    assert not points_collide([0.0, 0.0, -5.4], infl)[0]  # beneath the cage
    assert point_clearance([0.0, 0.0, -6.3], infl)[0] == pytest.approx(1.0)
    assert point_clearance([0.0, 0.0, -2.0], infl)[0] == pytest.approx(-2.3)  # to the top
    # corner distance: 1 m out radially and 1 m below
    assert point_clearance([3.8, 0.0, -6.3], infl)[0] == pytest.approx(math.sqrt(2.0))


def test_segment_through_and_beneath() -> None:
    infl = [CAGE.inflated(0.3)]
    assert segments_collide([[-10, 0, -2]], [[10, 0, -2]], infl)[0]
    assert not segments_collide([[-10, 0, -6]], [[10, 0, -6]], infl)[0]
    assert not segments_collide([[-10, 2.9, -2]], [[10, 2.9, -2]], infl)[0]
    # diving under: from z=-2 at x=-10 to z=-2 at x=10 via -8 at 0 -> two segments free
    assert not segments_collide([[-10, 0, -2], [0, 0, -8]], [[0, 0, -8], [10, 0, -2]], infl).any()
    # vertical segment inside the cylinder footprint
    assert segments_collide([[0, 0, -10]], [[0, 0, -1]], infl)[0]
    assert not segments_collide([[0, 0, -10]], [[0, 0, -6]], infl)[0]


def test_tangent_segment_is_not_a_collision() -> None:
    r = 2.8
    infl = [CAGE.inflated(0.3)]
    assert not segments_collide([[-5, r, -1]], [[5, r, -1]], infl)[0]
    assert segments_collide([[-5, r - 1e-4, -1]], [[5, r - 1e-4, -1]], infl)[0]


def test_cylinder_validation() -> None:
    with pytest.raises(ValueError, match="radius"):
        Cylinder(0, 0, -1.0)
    with pytest.raises(ValueError, match="z_bottom"):
        Cylinder(0, 0, 1.0, -5.0, -1.0)
    with pytest.raises(ValueError, match="margin"):
        CAGE.inflated(-0.1)
    with pytest.raises(ValueError, match="finite"):
        Cylinder(float("nan"), 0, 1.0)


def test_bounds() -> None:
    b = Bounds.around([CAGE], [[10, 0, 0]], margin=5.0, z_min=-20.0)
    assert (b.x_min, b.x_max, b.y_min, b.y_max) == (-7.5, 15.0, -7.5, 7.5)
    assert b.contains([[0, 0, 0], [0, 0, -20]]).all()
    assert not b.contains([0, 0, 0.1])[0]
    rng = np.random.default_rng(0)
    assert b.contains(b.sample(rng, 100)).all()
    flat = b.with_depth(-2.0)
    assert flat.is_planar and (flat.sample(rng, 10)[:, 2] == -2.0).all()
    with pytest.raises(ValueError, match="z_min"):
        Bounds(0, 1, 0, 1, 1.0, 0.0)


def test_bounds_from_scenario() -> None:
    from aquachat.world.registry import builtin_scenario

    sc = builtin_scenario("paper-w0")
    b = Bounds.from_scenario(sc)
    assert b.z_max == 0.0 and b.z_min == sc.workspace.seabed_z
    assert b.x_min <= -22.5 - sc.workspace.margin + 1e-9
    assert b.x_max >= 25.0 + sc.workspace.margin - 1e-9


@settings(max_examples=150, deadline=None)
@given(a=point, b=point, c=cyl)
def test_segment_test_matches_dense_sampling(a, b, c) -> None:
    """A segment collides iff some point on it lies inside (checked by dense sampling)."""
    hit = bool(segments_collide([a], [b], [c])[0])
    t = np.linspace(0, 1, 2001)[:, None]
    pts = np.asarray(a) + t * (np.asarray(b) - np.asarray(a))
    depth = point_clearance(pts, [c])
    if hit:
        assert segment_clearance([a], [b], [c])[0] < 0.0
    else:
        assert depth.min() >= -1e-6
    if depth.min() < -1e-3:
        assert hit
    assert hit == (not segment_is_free(a, b, _tuples([c])))
    assert hit == bool(segments_collide([b], [a], [c])[0])  # symmetric


@settings(max_examples=150, deadline=None)
@given(p=point, q=point, c=cyl)
def test_clearance_is_1_lipschitz_and_signed(p, q, c) -> None:
    dp, dq = point_clearance([p, q], [c])
    assert abs(dp - dq) <= math.dist(p, q) + 1e-9
    assert (dp < -1e-6) == bool(points_collide([p], [c])[0])
    assert (dp < -1e-6) == (not point_is_free(p, _tuples([c])))


@settings(max_examples=100, deadline=None)
@given(a=point, b=point, c=cyl)
def test_segment_clearance_is_the_minimum_along_the_segment(a, b, c) -> None:
    n = 400
    t = np.linspace(0, 1, n + 1)[:, None]
    pts = np.asarray(a) + t * (np.asarray(b) - np.asarray(a))
    sampled = point_clearance(pts, [c]).min()
    exact = segment_clearance([a], [b], [c])[0]
    assert exact <= sampled + 1e-9
    assert exact >= sampled - math.dist(a, b) / n - 1e-9


@settings(max_examples=100, deadline=None)
@given(p=point, c=cyl, m=st.floats(0.0, 0.49))
def test_inflation_contains_the_cage(p, c, m) -> None:
    if points_collide([p], [c])[0]:
        assert points_collide([p], [c.inflated(m)])[0]
    d0 = point_clearance([p], [c])[0]
    d1 = point_clearance([p], [c.inflated(m)])[0]
    assert d1 <= d0 + 1e-12
    if d0 >= 0:
        assert d1 >= d0 - m * math.sqrt(2) - 1e-9


def test_vectorised_over_many_cylinders() -> None:
    cs = inflate_all([Cylinder(x, 0.0, 1.0) for x in (-5.0, 0.0, 5.0)], 0.3)
    a = np.array([[-10, 0, -1], [-10, 2, -1], [0, -5, -1]], dtype=float)
    b = np.array([[10, 0, -1], [10, 2, -1], [0, 5, -1]], dtype=float)
    assert segments_collide(a, b, cs).tolist() == [True, False, True]
    assert np.allclose(segment_clearance(a, b, cs), [-1.3, 0.7, -1.3], atol=1e-7)
