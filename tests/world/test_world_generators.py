"""World generators only make worlds the geometry check accepts (issue 10, item 5).

:func:`aquachat.planning.exact.instances.random_instance` drew ROV starts anywhere in the farm,
inside nets too; it now draws them outside every net's inflated volume, and its docking stations
keep clear of a jittered first row at any spacing.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from aquachat.planning.exact.instances import random_instance
from aquachat.world.models import DEFAULT_NET_DIAMETER_M, NET_CLEARANCE_M, RuleSettings


@pytest.mark.parametrize("spacing", [8.0, 12.0, 20.0, 40.0])
@pytest.mark.parametrize(("n_rovs", "n_cages", "n_stations"), [(3, 6, 2), (10, 50, 4)])
def test_random_instances_are_sound_at_every_spacing(spacing, n_rovs, n_cages, n_stations):
    rules = RuleSettings()
    need = 2 * (rules.standoff + rules.standoff_tolerance) + 2 * NET_CLEARANCE_M
    keep_out = DEFAULT_NET_DIAMETER_M / 2 + NET_CLEARANCE_M
    for seed in range(25):
        sc = random_instance(np.random.default_rng(seed), n_rovs, n_cages, n_stations,
                             spacing=spacing)  # validated: a refusal would raise here
        xy = [c.center for c in sc.cages]
        closest = min(math.dist(a, b) for k, a in enumerate(xy) for b in xy[k + 1:])
        assert closest >= need
        for point in [r.position[:2] for r in sc.rovs] + [s.position[:2] for s in
                                                           sc.docking_stations]:
            assert min(math.dist(point, c) for c in xy) >= keep_out


def test_a_4000_cage_random_instance_loads():
    sc = random_instance(np.random.default_rng(1), n_rovs=10, n_cages=4000, n_stations=8)
    assert len(sc.cages) == 4000 and len(sc.rovs) == 10


def test_the_seeded_worlds_stay_seeded():
    a = random_instance(np.random.default_rng(5), 10, 50, 4)
    b = random_instance(np.random.default_rng(5), 10, 50, 4)
    assert a == b
