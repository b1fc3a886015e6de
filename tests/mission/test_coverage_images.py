"""Coverage that means images (issue 11 item 7): incidence, mm per pixel, heading error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aquachat.mission.coverage import (
    IMAGING_CAMERA,
    ForwardCamera,
    NetCoverage,
    net_patches,
    seen_mask,
)
from aquachat.world.models import Cage

CAGE = Cage(id="cage_1", x=0.0, y=0.0)  # radius 2.5 m, net 0 .. -5 m


def _helix_poses(offset_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """Ten turns of the inspection helix at the 3 m standoff radius, facing the net centre
    (scenario yaw ``theta + pi``) plus a constant heading offset."""
    th = np.linspace(0.0, 2.0 * math.pi * 10.0, 4000)
    pos = np.stack([3.0 * np.cos(th), 3.0 * np.sin(th), np.linspace(0.0, -5.0, th.size)], 1)
    return pos, th + math.pi + offset_rad


def _image_fraction(offset_rad: float, camera: ForwardCamera = IMAGING_CAMERA) -> float:
    cov = NetCoverage([CAGE], camera)
    cov.update(*_helix_poses(offset_rad))
    return cov.fraction_of("cage_1")


def test_heading_offset_costs_image_coverage_not_old_coverage() -> None:
    img0 = _image_fraction(0.0)
    img47 = _image_fraction(0.47)
    assert img0 > 0.99
    assert img47 < img0 - 0.1  # the F2,4,5 heading offset loses usable images
    # the old metric (in view, in range, facing) does not see the difference
    old0 = _image_fraction(0.0, ForwardCamera())
    old47 = _image_fraction(0.47, ForwardCamera())
    assert old0 > 0.99 and old47 > 0.99


def test_low_light_hd_camera_pixel_footprint() -> None:
    cam = IMAGING_CAMERA
    assert cam.width_px == 1920 and cam.hfov_deg == 80.0
    assert cam.mm_per_px_per_m == pytest.approx(0.874, abs=1e-3)
    assert cam.mm_per_px(1.0) == pytest.approx(0.874, abs=1e-3)
    assert cam.mm_per_px(1.0, math.radians(60.0)) == pytest.approx(2 * 0.874, abs=2e-3)


def _square_on(j: int, range_m: float, yaw_offset_rad: float = 0.0) -> bool:
    """Whether patch ``j`` (first row) is imaged from ``range_m`` along its normal."""
    centres, normals = net_patches(CAGE)
    p = centres[j] + range_m * normals[j]
    yaw = math.atan2(-normals[j, 1], -normals[j, 0]) + yaw_offset_rad
    return bool(seen_mask(CAGE, p[None, :], [yaw], IMAGING_CAMERA)[j])


@pytest.mark.parametrize("j", [0, 17, 40])
def test_axis_incidence_limit_accepts_below_and_rejects_above(j: int) -> None:
    lim = math.radians(IMAGING_CAMERA.max_axis_incidence_deg)
    for sign in (1.0, -1.0):
        assert _square_on(j, 0.5, sign * (lim - 1e-3))
        assert not _square_on(j, 0.5, sign * (lim + 1e-3))


@pytest.mark.parametrize("j", [3, 50])
def test_resolution_limit_accepts_below_and_rejects_above(j: int) -> None:
    r_max = IMAGING_CAMERA.max_mm_per_px / IMAGING_CAMERA.mm_per_px_per_m  # 1.144 m
    assert r_max == pytest.approx(1.144, abs=1e-3)
    assert _square_on(j, r_max * 0.99)
    assert not _square_on(j, r_max * 1.01)
    # the old camera sees it out to 4 m
    centres, normals = net_patches(CAGE)
    p = centres[j] + 1.5 * normals[j]
    yaw = math.atan2(-normals[j, 1], -normals[j, 0])
    assert seen_mask(CAGE, p[None, :], [yaw])[j]


def test_oblique_ray_needs_a_closer_camera() -> None:
    """At ray incidence a the footprint grows by 1 / cos a: a patch seen 50 deg off its normal
    from 0.8 m (0.874 * 0.8 / cos 50 = 1.09 mm/px) fails; from 0.6 m (0.82 mm/px) it passes."""
    cam = ForwardCamera(max_mm_per_px=1.0)  # no axis limit: isolate the resolution test
    centres, normals = net_patches(CAGE)
    j = 10
    n = normals[j]
    t = np.array([-n[1], n[0], 0.0])  # along the net, horizontal
    a = math.radians(50.0)
    for r, ok in ((0.8, False), (0.6, True)):
        d = r * (math.cos(a) * n + math.sin(a) * t)  # camera at centre + d, looking back at it
        p = centres[j] + d
        yaw = math.atan2(-d[1], -d[0])
        assert bool(seen_mask(CAGE, p[None, :], [yaw], cam)[j]) is ok


def test_imaging_camera_refuses_bad_limits() -> None:
    with pytest.raises(ValueError, match="max_axis_incidence_deg"):
        ForwardCamera(max_axis_incidence_deg=0.0)
    with pytest.raises(ValueError, match="max_mm_per_px"):
        ForwardCamera(max_mm_per_px=-1.0)
    with pytest.raises(ValueError, match="width_px"):
        ForwardCamera(width_px=0)
