"""The tilt-safe allocation's property check, shared by the allocation and realistic-control tests.

Importable as ``_allocation_checks`` from any test (``tests/`` is on ``sys.path``, see
``_worlds.py``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from aquachat.vehicle.allocation import ThrustAllocator, restoring_moment_limits
from aquachat.vehicle.thruster_config import BLUEROV2_K, health_from_faults, thrust_bounds

__all__ = ["TILT_WEIGHTS", "assert_tilt_safe", "tilt_limits"]

TILT_WEIGHTS = (1.0, 1.0, 1.0, 0.01, 0.01, 1.0)
"""Per-DOF weights of the tilt-safe tests: roll and pitch nearly free."""


def tilt_limits() -> NDArray[np.float64]:
    """Roll and pitch moment limits (N m) of the BlueROV2 (z_g 0.02 m, 11.26 kg) at 0.45 rad."""
    return restoring_moment_limits(0.02, 11.26 * 9.81, 0.45)


def assert_tilt_safe(faults: Sequence[int], priority: str,
                     demands: Sequence[NDArray[np.float64]]) -> ThrustAllocator:
    """For each demand (6,), N / N m: the ``priority`` tilt-safe allocation with ``faults``
    stays in the thrust bounds, keeps roll and pitch within :func:`tilt_limits`, and equals
    the plain allocation wherever that already does (K u = tau kept where the tilt allows it).
    Returns the tilt-safe allocator."""
    lim = tilt_limits()
    lo, hi = thrust_bounds(health_from_faults(tuple(faults)))
    plain = ThrustAllocator(BLUEROV2_K, lo, hi, TILT_WEIGHTS)
    safe = ThrustAllocator(BLUEROV2_K, lo, hi, TILT_WEIGHTS, moment_limits=lim,
                           moment_priority=priority)
    for tau in demands:
        u0, u = plain.solve(tau), safe.solve(tau)
        assert np.all(u >= lo - 1e-12) and np.all(u <= hi + 1e-12)
        m = BLUEROV2_K @ u
        assert abs(m[3]) <= lim[0] * (1 + 1e-6) and abs(m[4]) <= lim[1] * (1 + 1e-6)
        m0 = BLUEROV2_K @ u0
        if abs(m0[3]) <= lim[0] and abs(m0[4]) <= lim[1]:
            assert np.array_equal(u, u0)
    return safe
