"""Net coverage: camera geometry, helix coverage, range/facing limits, accumulator properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.guidance.helix import HelixTrajectory
from aquachat.mission.coverage import (
    ForwardCamera,
    NetCoverage,
    PatchGrid,
    net_patches,
    seen_mask,
)
from aquachat.world.models import Cage

CAGE = Cage(id="cage_1", x=4.0, y=-2.0)  # radius 2.5, net from 0 to -5


GRID = PatchGrid()


def _patch_index(cage: Cage, theta: float, z: float, grid: PatchGrid = GRID) -> int:
    """Index of the patch whose centre is nearest to azimuth theta, height z."""
    c, _ = net_patches(cage, grid)
    target = np.array([cage.x + cage.radius * math.cos(theta),
                       cage.y + cage.radius * math.sin(theta), z])
    return int(np.argmin(np.linalg.norm(c - target, axis=1)))


def _helix(
    cage: Cage, turns: float = 10.0, n: int = 3600, radius: float = 3.0, facing: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    s = np.linspace(0.0, 1.0, n)
    th = 2.0 * np.pi * turns * s
    pos = np.stack([cage.x + radius * np.cos(th), cage.y + radius * np.sin(th),
                    cage.net_top + (cage.net_bottom - cage.net_top) * s], axis=1)
    yaw = th + np.pi if facing else th
    return pos, yaw


def test_patches_lie_on_the_net_with_outward_normals() -> None:
    c, n = net_patches(CAGE)
    assert c.shape == (72 * 20, 3) and n.shape == c.shape
    rho = np.hypot(c[:, 0] - CAGE.x, c[:, 1] - CAGE.y)
    np.testing.assert_allclose(rho, CAGE.radius)
    assert np.all((c[:, 2] < CAGE.net_top) & (c[:, 2] > CAGE.net_bottom))
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)
    radial = (c[:, :2] - [CAGE.x, CAGE.y]) / CAGE.radius
    np.testing.assert_allclose(n[:, :2], radial, atol=1e-12)
    # rows of equal height: 0.25 m by default; a 4.6 m net gets 19 rows of 0.242 m
    g = PatchGrid(n_azimuth=36, row_height_m=0.25)
    assert g.n_rows(4.6) == 19 and g.n_rows(5.0) == 20


def test_patch_in_front_seen_patch_behind_not() -> None:
    theta, z = 0.7, -2.0
    pos = np.array([[CAGE.x + 3.0 * math.cos(theta), CAGE.y + 3.0 * math.sin(theta), z]])
    yaw = np.array([theta + math.pi])  # facing the centre (scenario yaw, CCW from +x)
    m = seen_mask(CAGE, pos, yaw)
    front = _patch_index(CAGE, theta, z)
    behind = _patch_index(CAGE, theta + math.pi, z)
    side = _patch_index(CAGE, theta + math.pi / 2, z)
    assert m[front]
    assert not m[behind]
    assert not m[side]
    # what is seen is a small window around the front patch only
    c, _ = net_patches(CAGE)
    seen_pts = c[m]
    ang = np.arctan2(seen_pts[:, 1] - CAGE.y, seen_pts[:, 0] - CAGE.x)
    assert np.all(np.abs((ang - theta + np.pi) % (2 * np.pi) - np.pi) < math.radians(20))
    assert np.all(np.abs(seen_pts[:, 2] - z) < 0.5)


def _mean_azimuth(mask: np.ndarray) -> float:
    c, _ = net_patches(CAGE)
    v = c[mask, :2] - [CAGE.x, CAGE.y]
    return math.atan2(float(v[:, 1].mean()), float(v[:, 0].mean()))


@pytest.mark.parametrize("theta", [0.0, math.pi / 2, math.pi, -math.pi / 2])
def test_yaw_convention_matches_scenario_frame(theta: float) -> None:
    """Scenario yaw is CCW from +x (east): a vehicle at azimuth theta with yaw theta + pi faces
    the centre and sees the net around azimuth theta; with yaw theta it faces away."""
    pos = np.array([[CAGE.x + 3.0 * math.cos(theta), CAGE.y + 3.0 * math.sin(theta), -1.0]])
    m = seen_mask(CAGE, pos, [theta + math.pi])
    assert m.any()
    assert abs(math.remainder(_mean_azimuth(m) - theta, 2 * math.pi)) < 1e-6
    assert not seen_mask(CAGE, pos, [theta]).any()


def test_helix_facing_centre_covers_net() -> None:
    pos, yaw = _helix(CAGE)
    frac = float(np.mean(seen_mask(CAGE, pos, yaw)))
    assert frac > 0.95


def test_helix_from_helix_trajectory_covers_net() -> None:
    """The guidance helix (heading at the net centre) sampled in time covers the net."""
    tr = HelixTrajectory(center=(CAGE.x, CAGE.y), radius=3.0, z_top=0.0, z_bottom=-5.0,
                         pitch=0.5, speed=0.25)
    ts = np.linspace(0.0, tr.duration, 3000)
    samples = [tr.sample(t) for t in ts]
    pos = np.array([s[0] for s in samples])
    yaw = np.array([s[2] for s in samples])
    assert float(np.mean(seen_mask(CAGE, pos, yaw))) > 0.95


def test_facing_away_covers_nothing() -> None:
    pos, yaw = _helix(CAGE, facing=False)
    assert not seen_mask(CAGE, pos, yaw).any()


def test_inside_the_net_sees_nothing() -> None:
    pos, yaw = _helix(CAGE, radius=2.0, facing=False, n=720)  # inside, looking outward
    assert not seen_mask(CAGE, pos, yaw).any()


@pytest.mark.parametrize("dist,seen", [(0.2, False), (0.5, True), (3.9, True), (4.1, False)])
def test_range_limits(dist: float, seen: bool) -> None:
    """Camera straight out from the patch centre at distance ``dist`` from the net."""
    theta, z = 1.0, -2.625  # a patch centre: row 10, azimuth of patch nearest to 1 rad
    k = _patch_index(CAGE, theta, z)
    c, n = net_patches(CAGE)
    pos = c[k] + dist * n[k]
    yaw = math.atan2(-n[k][1], -n[k][0])
    m = seen_mask(CAGE, pos[None, :], [yaw], ForwardCamera(min_range_m=0.3, max_range_m=4.0))
    assert bool(m[k]) is seen


def test_incidence_limit_narrows_view() -> None:
    pos, yaw = _helix(CAGE, n=400, turns=1.0)
    wide = seen_mask(CAGE, pos, yaw, ForwardCamera(hfov_deg=170.0))
    narrow = seen_mask(CAGE, pos, yaw, ForwardCamera(hfov_deg=170.0, max_incidence_deg=30.0))
    assert narrow.sum() < wide.sum()
    assert not np.any(narrow & ~wide)


@pytest.mark.parametrize(
    "kwargs,name",
    [({"hfov_deg": 0.0}, "hfov_deg"), ({"vfov_deg": 200.0}, "vfov_deg"),
     ({"min_range_m": 5.0}, "max_range_m"), ({"max_incidence_deg": 95.0}, "max_incidence_deg"),
     ({"min_range_m": -1.0}, "min_range_m")],
)
def test_camera_rejects_bad_values(kwargs: dict[str, float], name: str) -> None:
    with pytest.raises(ValueError, match=name):
        ForwardCamera(**kwargs)


def test_bad_pose_shapes_rejected() -> None:
    with pytest.raises(ValueError, match="positions"):
        seen_mask(CAGE, np.zeros((3, 2)), np.zeros(3))
    with pytest.raises(ValueError, match="yaws"):
        seen_mask(CAGE, np.zeros((3, 3)), np.zeros(2))


def test_accumulator_matches_pure_function_and_per_cage() -> None:
    other = Cage(id="cage_2", x=30.0, y=30.0)
    cov = NetCoverage([CAGE, other])
    pos, yaw = _helix(CAGE, n=1800)
    cov.update(pos[:900], yaw[:900])
    cov.update(pos[900:], yaw[900:])
    np.testing.assert_array_equal(cov.seen("cage_1"), seen_mask(CAGE, pos, yaw))
    assert cov.fraction["cage_2"] == 0.0
    assert cov.fraction_of("cage_1") == pytest.approx(float(np.mean(seen_mask(CAGE, pos, yaw))))
    with pytest.raises(KeyError, match="cage_9"):
        cov.seen("cage_9")
    merged = cov.merge([NetCoverage([CAGE, other])])
    assert merged.fraction == cov.fraction


poses = st.lists(
    st.tuples(
        st.floats(-4.0, 12.0), st.floats(-10.0, 6.0), st.floats(-7.0, 1.0),
        st.floats(-math.pi, math.pi),
    ),
    min_size=1,
    max_size=30,
)


@settings(max_examples=60, deadline=None)
@given(a=poses, b=poses)
def test_fraction_bounded_and_monotone(
    a: list[tuple[float, ...]], b: list[tuple[float, ...]]
) -> None:
    grid = PatchGrid(n_azimuth=24, row_height_m=0.5)
    pa = np.array(a)
    pb = np.array(b)
    cov = NetCoverage([CAGE], grid=grid)
    cov.update(pa[:, :3], pa[:, 3])
    f1 = cov.fraction["cage_1"]
    m1 = cov.seen("cage_1")
    cov.update(pb[:, :3], pb[:, 3])
    f2 = cov.fraction["cage_1"]
    assert 0.0 <= f1 <= f2 <= 1.0
    assert np.all(cov.seen("cage_1") >= m1)
    # union semantics: the order of the batches does not matter
    both = np.vstack([pb, pa])
    np.testing.assert_array_equal(
        seen_mask(CAGE, both[:, :3], both[:, 3], grid=grid), cov.seen("cage_1")
    )
    # seen patches are within range and facing the pose that sees them
    c, n = net_patches(CAGE, grid)
    for k in np.flatnonzero(cov.seen("cage_1")):
        d = c[k] - both[:, :3]
        r = np.linalg.norm(d, axis=1)
        ok = (r <= 4.0) & (r >= 0.3) & (np.einsum("ij,j->i", d, n[k]) < 0)
        assert ok.any()


def _reference_mask(cage: Cage, pos: np.ndarray, yaw: np.ndarray, cam: ForwardCamera,
                    grid: PatchGrid) -> np.ndarray:
    """Independent dense numpy statement of the visibility rule (angles, not tangents)."""
    c, n = net_patches(cage, grid)
    d = c[None, :, :] - pos[:, None, :]
    f = np.stack([np.cos(yaw), np.sin(yaw), np.zeros_like(yaw)], axis=1)[:, None, :]
    left = np.stack([-np.sin(yaw), np.cos(yaw), np.zeros_like(yaw)], axis=1)[:, None, :]
    df = np.sum(d * f, axis=2)
    dl = np.sum(d * left, axis=2)
    r = np.linalg.norm(d, axis=2)
    inc = np.degrees(np.arccos(np.clip(-np.sum(d * n[None], axis=2) / r, -1.0, 1.0)))
    ok = (
        (df > 0)
        & (np.degrees(np.abs(np.arctan2(dl, df))) <= cam.hfov_deg / 2 + 1e-9)
        & (np.degrees(np.abs(np.arctan2(d[:, :, 2], df))) <= cam.vfov_deg / 2 + 1e-9)
        & (r >= cam.min_range_m) & (r <= cam.max_range_m)
        & (inc < cam.max_incidence_deg)
    )
    return ok.any(axis=0)


@settings(max_examples=60, deadline=None)
@given(
    a=poses,
    hfov=st.floats(20.0, 170.0),
    vfov=st.floats(20.0, 170.0),
    max_range=st.floats(1.0, 8.0),
    inc=st.floats(20.0, 90.0),
)
def test_kernel_matches_dense_reference(
    a: list[tuple[float, ...]], hfov: float, vfov: float, max_range: float, inc: float
) -> None:
    grid = PatchGrid(n_azimuth=24, row_height_m=0.5)
    cam = ForwardCamera(hfov_deg=hfov, vfov_deg=vfov, max_range_m=max_range,
                        max_incidence_deg=inc)
    p = np.array(a)
    got = seen_mask(CAGE, p[:, :3], p[:, 3], cam, grid)
    ref = _reference_mask(CAGE, p[:, :3], p[:, 3], cam, grid)
    np.testing.assert_array_equal(got, ref)
