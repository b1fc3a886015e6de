"""Rule 6 (4-DOF controllability) and the attainable wrench per DOF."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from aquachat.planning.controllability import (
    CONTROLLED_DOF_NAMES,
    CONTROLLED_DOFS,
    controllability_report,
    controlled_rank,
    is_capable,
    lost_dofs,
)
from aquachat.vehicle.thruster_config import (
    BLUEROV2_K,
    T200_MAX_FORWARD_N,
    T200_MAX_REVERSE_N,
    health_from_faults,
)
from aquachat.world.registry import builtin_scenario

K = np.array(BLUEROV2_K)
FWD, REV = T200_MAX_FORWARD_N, T200_MAX_REVERSE_N


def _vertex_ranges(A: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> dict[str, tuple[float, float]]:
    """Independent check of the LP: enumerate every vertex of {lo <= u <= hi, A_o u = 0}.

    A vertex fixes some thrusters at a bound and solves the equality constraints for the rest
    uniquely (free columns of full column rank); the optimum of a linear function over the
    bounded polytope is attained at one of them.
    """
    m = A.shape[1]
    out: dict[str, tuple[float, float]] = {}
    for k, j in enumerate(CONTROLLED_DOFS):
        others = [i for i in CONTROLLED_DOFS if i != j]
        Ao = A[others]
        best_lo, best_hi = np.inf, -np.inf
        for states in itertools.product((0, 1, 2), repeat=m):  # 0 lo, 1 hi, 2 free
            free = [t for t in range(m) if states[t] == 2]
            u = np.array([lo[t] if states[t] == 0 else hi[t] if states[t] == 1 else 0.0
                          for t in range(m)])
            if free:
                Af = Ao[:, free]
                if np.linalg.matrix_rank(Af) < len(free):
                    continue
                rhs = -Ao @ u
                sol, *_ = np.linalg.lstsq(Af, rhs, rcond=None)
                if np.linalg.norm(Af @ sol - rhs) > 1e-9:
                    continue
                u[free] = sol
            elif np.linalg.norm(Ao @ u) > 1e-9:
                continue
            if np.any(u < lo - 1e-9) or np.any(u > hi + 1e-9):
                continue
            v = float(A[j] @ u)
            best_lo, best_hi = min(best_lo, v), max(best_hi, v)
        out[CONTROLLED_DOF_NAMES[k]] = (best_lo, best_hi)
    return out


def test_paper_matrix_rank_5_overall_but_4_on_controlled_rows():
    assert np.linalg.matrix_rank(K) == 5
    assert np.linalg.matrix_rank(K[list(CONTROLLED_DOFS)]) == 4
    rep = controllability_report(K, np.ones(6))
    assert rep.rank_all == 5 and rep.rank == 4 and rep.capable and rep.lost == ()


@pytest.mark.parametrize(
    ("faults", "capable", "lost"),
    [
        ((), True, ()),
        ((1,), True, ()),  # W0 ROV1
        ((2,), True, ()),
        ((5,), True, ()),  # W4 ROV2: one vertical thruster left
        ((2, 5), True, ()),  # paper S3 / final ROV2
        ((2, 4, 5), False, ("surge", "sway", "yaw")),  # paper S4
        ((1, 2), False, ("sway", "yaw")),  # the paper's ValidationOutput example
        ((5, 6), False, ("heave",)),
        ((1, 2, 3, 4, 5, 6), False, ("surge", "sway", "heave", "yaw")),
    ],
)
def test_paper_fault_cases(faults, capable, lost):
    d = health_from_faults(faults)
    assert is_capable(K, d) is capable
    assert lost_dofs(K, d) == lost
    rep = controllability_report(K, d)
    assert rep.capable is capable and rep.lost == lost
    assert rep.failed_thrusters == tuple(sorted(faults))
    for dof in CONTROLLED_DOF_NAMES:
        lo, hi = rep.range_of(dof)
        if dof in lost:
            assert lo == 0.0 and hi == 0.0
        else:
            assert lo < -1.0 and hi > 1.0  # both signs, clearly non-zero


def test_every_fault_subset_agrees_with_numpy_rank():
    Kc = K[list(CONTROLLED_DOFS)]
    for r in range(7):
        for faults in itertools.combinations(range(1, 7), r):
            d = health_from_faults(faults)
            work = d > 0
            expected = int(np.linalg.matrix_rank(Kc[:, work])) if work.any() else 0
            assert controlled_rank(K, d) == expected, faults
            assert is_capable(K, d) is (expected == 4)


def test_positive_health_does_not_change_capability_but_scales_ranges():
    d = health_from_faults((2, 5))
    half = d * 0.5
    assert is_capable(K, half) and is_capable(K, np.full(6, 1e-6))
    full = controllability_report(K, d).attainable
    scaled = controllability_report(K, half).attainable
    for dof in CONTROLLED_DOF_NAMES:
        assert scaled[dof][0] == pytest.approx(0.5 * full[dof][0], rel=1e-7, abs=1e-9)
        assert scaled[dof][1] == pytest.approx(0.5 * full[dof][1], rel=1e-7, abs=1e-9)


def test_hand_computed_healthy_wrench():
    rep = controllability_report(K, np.ones(6))
    # both vertical thrusters push along +Z only (column Z = 1): heave is 2 * 51.4 N / -2 * 39.9
    assert rep.range_of("heave") == pytest.approx((-2 * REV, 2 * FWD))
    # pure surge: thrusters 1, 2 forward and 3, 4 reverse, all at their limits
    assert rep.range_of("surge")[1] == pytest.approx(0.707 * (2 * FWD + 2 * REV))
    assert rep.range_of("surge")[0] == pytest.approx(-0.707 * (2 * FWD + 2 * REV))
    # F2,5: one vertical thruster left
    rep25 = controllability_report(K, health_from_faults((2, 5)))
    assert rep25.range_of("heave") == pytest.approx((-REV, FWD))


@pytest.mark.parametrize("faults", [(), (1,), (2, 5), (2, 4, 5), (1, 4), (3,)])
def test_lp_matches_vertex_enumeration(faults):
    d = health_from_faults(faults)
    lo, hi = -REV * d, FWD * d
    got = controllability_report(K, d).attainable
    ref = _vertex_ranges(K, lo, hi)
    for dof in CONTROLLED_DOF_NAMES:
        assert got[dof][0] == pytest.approx(ref[dof][0], abs=1e-6)
        assert got[dof][1] == pytest.approx(ref[dof][1], abs=1e-6)


def test_custom_bounds_and_failed_thruster_held_at_zero():
    d = health_from_faults((2,))
    lo = np.full(6, -10.0)
    hi = np.full(6, 10.0)
    rep = controllability_report(K, d, lo, hi)
    assert rep.lo[1] == 0.0 and rep.hi[1] == 0.0  # failed thruster 2 forced to zero
    assert rep.range_of("heave") == pytest.approx((-20.0, 20.0))


def test_scenario_vehicles():
    s3 = builtin_scenario("paper-s3").rov_by_id["ROV1"]
    s4 = builtin_scenario("paper-s4").rov_by_id["ROV1"]
    assert is_capable(s3.K, s3.health_factors)
    assert not is_capable(s4.K, s4.health_factors)


def test_to_text_and_dict():
    txt = controllability_report(K, health_from_faults((2, 4, 5))).to_text("ROV1")
    assert txt.startswith("ROV1: NOT capable (rank 3 < 4; lost surge, sway, yaw)")
    assert "failed thrusters 2, 4, 5" in txt and "heave -39.9..+51.4 N" in txt
    ok = controllability_report(K, np.ones(6))
    assert ok.to_text("ROV2").startswith("ROV2: capable (rank 4); surge -129.")
    assert ok.to_dict()["attainable"]["heave"] == pytest.approx([-79.8, 102.8])


@pytest.mark.parametrize(
    ("k", "health", "fragment"),
    [
        (np.ones((5, 6)), np.ones(6), "K must be a 6 x m matrix"),
        (K, np.ones(5), "health must have one factor per thruster"),
        (K, np.array([1, 1, 1.5, 1, 1, 1]), "health[2] = 1.5 is outside the limit [0, 1]"),
        (K, np.array([1, 1, np.nan, 1, 1, 1]), "health must be finite"),
    ],
)
def test_bad_input_names_field_value_and_limit(k, health, fragment):
    with pytest.raises(ValueError) as ei:
        is_capable(k, health)
    assert fragment in str(ei.value)


def test_bad_bounds():
    with pytest.raises(ValueError, match="lo and hi must be given together"):
        controllability_report(K, np.ones(6), lo=np.zeros(6))
    with pytest.raises(ValueError, match=r"lo\[0\] = 5.0 exceeds the limit hi\[0\]"):
        controllability_report(K, np.ones(6), lo=np.full(6, 5.0), hi=np.zeros(6))
