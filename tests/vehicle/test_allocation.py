"""Tests of the exact thrust allocation (aquachat.vehicle.allocation)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog, lsq_linear

from _allocation_checks import assert_tilt_safe
from aquachat.vehicle.allocation import (
    ThrustAllocator,
    allocate,
    allocation_objective,
    max_wrench_per_dof,
    pseudo_inverse_clip,
)
from aquachat.vehicle.thruster_config import (
    BLUEROV2_K,
    T200_MAX_FORWARD_N,
    T200_MAX_REVERSE_N,
    health_from_faults,
    thrust_bounds,
)

K = np.array(BLUEROV2_K)
W4 = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 1.0])  # weight only the controlled DOFs

HEALTHS = {
    "healthy": np.ones(6),
    "F2": health_from_faults([2]),
    "F2,5": health_from_faults([2, 5]),
    "F2,4,5": health_from_faults([2, 4, 5]),
    "degraded": np.full(6, 0.5),
    "mixed": np.array([1.0, 0.0, 0.3, 0.8, 0.0, 0.6]),
}


def _reference_objective(tau, lo, hi, w) -> float:
    """Independent optimum via scipy's BVLS (failed thrusters' columns removed)."""
    sw = np.sqrt(w)
    A, b = sw[:, None] * K, sw * tau
    live = hi > lo
    u = lo.copy()
    rhs = b - A[:, ~live] @ lo[~live]
    res = lsq_linear(A[:, live], rhs, bounds=(lo[live], hi[live]), method="bvls", tol=1e-14)
    u[live] = res.x
    assert np.all(u >= lo - 1e-9) and np.all(u <= hi + 1e-9)
    return float(np.linalg.norm(A @ u - b))


def _kkt_violation(u, tau, lo, hi, w) -> float:
    """Largest violation of the bounded-LS KKT conditions (0 at an exact optimum)."""
    sw = np.sqrt(w)
    A = sw[:, None] * K
    g = A.T @ (sw * tau - A @ u)  # descent direction of 1/2 ||A u - b||^2
    live = hi > lo
    at_lo = live & (u <= lo)
    at_hi = live & (u >= hi)
    interior = live & ~at_lo & ~at_hi
    viol = np.zeros(6)
    viol[at_lo] = np.maximum(g[at_lo], 0.0)
    viol[at_hi] = np.maximum(-g[at_hi], 0.0)
    viol[interior] = np.abs(g[interior])
    return float(viol.max())


# --------------------------------------------------------------------------------------------
# thruster_config
# --------------------------------------------------------------------------------------------
def test_bluerov2_matrix_is_read_only_with_rank_5_and_known_null_vector() -> None:
    assert BLUEROV2_K.shape == (6, 6)
    assert not BLUEROV2_K.flags.writeable
    with pytest.raises(ValueError):
        BLUEROV2_K[0, 0] = 1.0
    assert np.linalg.matrix_rank(BLUEROV2_K) == 5
    np.testing.assert_allclose(BLUEROV2_K @ np.array([1, 1, 1, 1, 0, 0.0]), 0.0, atol=1e-12)


def test_thrust_bounds_scale_with_health_and_failed_are_exactly_zero() -> None:
    lo, hi = thrust_bounds([1.0, 0.5, 0.0, 1.0, 1.0, 0.25])
    np.testing.assert_allclose(hi, T200_MAX_FORWARD_N * np.array([1, 0.5, 0, 1, 1, 0.25]))
    np.testing.assert_allclose(lo, -T200_MAX_REVERSE_N * np.array([1, 0.5, 0, 1, 1, 0.25]))
    assert lo[2] == 0.0 and hi[2] == 0.0
    assert T200_MAX_FORWARD_N == 51.4 and T200_MAX_REVERSE_N == 39.9


@pytest.mark.parametrize(
    ("health", "match"),
    [([1.0, 1.2], r"health\[1\] = 1\.2 is outside the limit \[0, 1\]"),
     ([-0.1], r"health\[0\]"),
     ([np.nan], "finite"),
     ([[1.0]], "1-D")],
)
def test_thrust_bounds_rejects_bad_health(health, match) -> None:
    with pytest.raises(ValueError, match=match):
        thrust_bounds(health)


def test_health_from_faults_is_one_based_and_checked() -> None:
    np.testing.assert_array_equal(health_from_faults([2, 5]), [1, 0, 1, 1, 0, 1])
    with pytest.raises(ValueError, match="7"):
        health_from_faults([7])
    with pytest.raises(ValueError, match="0"):
        health_from_faults([0])


# --------------------------------------------------------------------------------------------
# exactness
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(HEALTHS))
def test_attainable_demand_is_met_exactly(name: str) -> None:
    rng = np.random.default_rng(7)
    lo, hi = thrust_bounds(HEALTHS[name])
    alloc = ThrustAllocator(K, lo, hi)
    for _ in range(200):
        u0 = rng.uniform(lo, hi)
        tau = K @ u0
        u = alloc.solve(tau)
        assert np.linalg.norm(K @ u - tau) <= 1e-10 * (1.0 + np.linalg.norm(tau))
        assert np.all(u >= lo) and np.all(u <= hi)
        # failed thrusters exactly zero, not merely small
        assert np.all(u[hi == lo] == 0.0)


@pytest.mark.parametrize("name", list(HEALTHS))
@pytest.mark.parametrize("weighted", [False, True])
def test_objective_matches_independent_bvls(name: str, weighted: bool) -> None:
    rng = np.random.default_rng(11 + int(weighted))
    lo, hi = thrust_bounds(HEALTHS[name])
    saturated = 0
    for i in range(40):
        w = rng.uniform(0.1, 10.0, 6) if weighted else np.ones(6)
        scale = (5.0, 40.0, 200.0)[i % 3]  # from mostly attainable to heavily saturated
        tau = rng.normal(0.0, scale, 6)
        u = allocate(tau, K, lo, hi, w)
        ours = allocation_objective(u, tau, K, w)
        ref = _reference_objective(tau, lo, hi, w)
        assert ours <= ref + 1e-6
        assert ref <= ours + 1e-6  # the reference is itself (nearly) exact
        saturated += int(np.any((u == lo) | (u == hi)))
    assert saturated > 10  # the sample really exercised the bounds


def test_objective_matches_daqp_on_saturated_demands() -> None:
    daqp = pytest.importorskip("daqp")
    rng = np.random.default_rng(5)
    for name in ("healthy", "F2,5", "degraded"):
        lo, hi = thrust_bounds(HEALTHS[name])
        for _ in range(30):
            tau = rng.normal(0.0, 150.0, 6)
            H = np.ascontiguousarray(K.T @ K)
            f = np.ascontiguousarray(-K.T @ tau)
            x, _, flag, _ = daqp.solve(H, f, np.zeros((0, 6)), hi.copy(), lo.copy(),
                                       np.zeros(6, dtype=np.int32))
            assert flag >= 1
            x = np.clip(x, lo, hi)
            u = allocate(tau, K, lo, hi)
            assert allocation_objective(u, tau, K) <= allocation_objective(x, tau, K) + 1e-6


# --------------------------------------------------------------------------------------------
# tie-break
# --------------------------------------------------------------------------------------------
def test_tie_break_is_reproducible_and_shared_by_all_entry_points() -> None:
    rng = np.random.default_rng(3)
    lo, hi = thrust_bounds(np.ones(6))
    a1 = ThrustAllocator(K, lo, hi)
    a2 = ThrustAllocator(K, *thrust_bounds(HEALTHS["F2"])).with_bounds(lo, hi)
    assert a1.null_space_dim == 1
    for _ in range(50):
        tau = rng.normal(0.0, 30.0, 6)
        u = a1.solve(tau)
        np.testing.assert_array_equal(u, a1.solve(tau))  # bitwise reproducible
        np.testing.assert_allclose(a2.solve(tau), u, atol=1e-10)
        np.testing.assert_allclose(allocate(tau, K, lo, hi), u, atol=1e-10)


def test_tie_break_is_least_norm_along_the_null_space() -> None:
    """Moving along null(K) = span([1,1,1,1,0,0]) inside the box never lowers ||u||."""
    rng = np.random.default_rng(4)
    nvec = np.array([1, 1, 1, 1, 0, 0.0]) / 2.0
    for name in ("healthy", "degraded"):
        lo, hi = thrust_bounds(HEALTHS[name])
        for _ in range(100):
            tau = rng.normal(0.0, 40.0, 6)
            u = allocate(tau, K, lo, hi)
            s = float(nvec @ u)  # d/dt ||u + t n||^2 / 2 at t = 0
            if abs(s) > 1e-9:
                # the descent direction -sign(s) * n must be blocked by a bound
                step = -np.sign(s) * nvec
                blocked = np.any((step > 0) & (u >= hi - 1e-9) | (step < 0) & (u <= lo + 1e-9))
                assert blocked


@pytest.mark.parametrize("weights", [None, W4])
def test_tie_break_equals_vanishing_ridge_limit(weights) -> None:
    """Independent check: the ridge solutions min ||W^.5(Ku-tau)||^2 + eps||u||^2 (scipy BVLS)
    converge to the least-norm minimiser as eps -> 0, with error O(eps)."""
    rng = np.random.default_rng(9)
    w = np.ones(6) if weights is None else weights
    eps = 1e-8
    for name in ("healthy", "degraded"):
        lo, hi = thrust_bounds(HEALTHS[name])
        for i in range(30):
            tau = rng.normal(0.0, [30, 30, 30, 2, 2, 5]) * (4.0 if i % 3 == 0 else 1.0)
            u = allocate(tau, K, lo, hi, weights)
            sw = np.sqrt(w)
            A = np.vstack([sw[:, None] * K, np.sqrt(eps) * np.eye(6)])
            b = np.concatenate([sw * tau, np.zeros(6)])
            ridge = lsq_linear(A, b, bounds=(lo, hi), method="bvls", tol=1e-15).x
            np.testing.assert_allclose(u, ridge, atol=1e-4)


# --------------------------------------------------------------------------------------------
# weights
# --------------------------------------------------------------------------------------------
def test_priority_weight_trades_error_towards_the_weighted_dof() -> None:
    # F2,5: a large surge + heave + yaw demand that cannot be met
    lo, hi = thrust_bounds(HEALTHS["F2,5"])
    tau = np.array([120.0, 0.0, 45.0, 0.0, 0.0, 15.0])
    base = allocate(tau, K, lo, hi, W4)
    yaw_first = allocate(tau, K, lo, hi, np.array([1.0, 1.0, 1.0, 0.0, 0.0, 100.0]))
    surge_first = allocate(tau, K, lo, hi, np.array([100.0, 1.0, 1.0, 0.0, 0.0, 1.0]))
    err = {k: np.abs(K @ v - tau) for k, v in
           {"base": base, "yaw": yaw_first, "surge": surge_first}.items()}
    assert err["base"][5] > 0.1 and err["base"][0] > 0.1  # really a trade-off
    # prioritising a DOF cuts its error (surge only partly: thruster 1 saturates at 51.4 N) ...
    assert err["yaw"][5] < 0.5 * err["base"][5]
    assert err["surge"][0] < 0.9 * err["base"][0]
    # ... and the other one pays for it
    assert err["yaw"][0] > 2.0 * err["base"][0]
    assert err["surge"][5] > err["base"][5]
    # heave, with its own thruster, is met in all three
    assert max(e[2] for e in err.values()) < 1e-9


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    tau=st.lists(st.floats(-300, 300), min_size=6, max_size=6),
    health=st.lists(st.sampled_from([0.0, 0.2, 0.5, 1.0]), min_size=6, max_size=6),
    j=st.integers(0, 5),
    factor=st.floats(1.5, 50.0),
)
def test_raising_a_weight_never_raises_that_dofs_error(tau, health, j, factor) -> None:
    """Exchange argument: for w' = w + delta e_j, |r_j(w')| <= |r_j(w)| for the (unique)
    optimal residuals."""
    tau_a = np.array(tau)
    lo, hi = thrust_bounds(np.array(health))
    w = np.ones(6)
    w2 = w.copy()
    w2[j] *= factor
    r1 = K @ allocate(tau_a, K, lo, hi, w) - tau_a
    r2 = K @ allocate(tau_a, K, lo, hi, w2) - tau_a
    assert abs(r2[j]) <= abs(r1[j]) + 1e-7 * (1.0 + np.abs(tau_a).max())


# --------------------------------------------------------------------------------------------
# property tests: bounds, faults, optimality certificate
# --------------------------------------------------------------------------------------------
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    tau=st.lists(st.floats(-400, 400), min_size=6, max_size=6),
    health=st.lists(st.one_of(st.just(0.0), st.floats(0.05, 1.0)), min_size=6, max_size=6),
    weights=st.one_of(st.none(), st.lists(st.floats(0.0, 20.0), min_size=6, max_size=6)),
)
def test_solution_is_feasible_and_satisfies_kkt(tau, health, weights) -> None:
    tau_a = np.array(tau)
    d = np.array(health)
    lo, hi = thrust_bounds(d)
    w = np.ones(6) if weights is None else np.array(weights)
    u = ThrustAllocator(K, lo, hi, weights).solve(tau_a)
    # the minimiser does not depend on the weights' overall scale: certify at scale max(w) = 1
    # (a raw vector like (7e-63, 0, ...) would sink below every tolerance of the certificate)
    if w.max() > 0:
        w = w / w.max()
    assert u.shape == (6,)
    assert np.all(u >= lo) and np.all(u <= hi)
    assert np.all(u[d == 0.0] == 0.0)
    scale = 1.0 + np.linalg.norm(np.sqrt(w) * tau_a) + 100.0 * np.sqrt(w.max())
    assert _kkt_violation(u, tau_a, lo, hi, w) <= 1e-8 * scale * (1.0 + w.max())
    assert _least_norm_certificate(np.sqrt(w)[:, None] * K, u, lo, hi, tol=1e-7)


@pytest.mark.parametrize("scale", [1e-60, 1e-6, 1e6])
def test_weight_scale_does_not_change_the_solution(scale) -> None:
    lo, hi = thrust_bounds(np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0]))
    w = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    tau = np.array([1.0, 0, 0, 0, 0, 0])
    u1 = ThrustAllocator(K, lo, hi, w).solve(tau)
    u2 = ThrustAllocator(K, lo, hi, scale * w).solve(tau)
    np.testing.assert_allclose(u2, u1, atol=1e-12)
    assert u1[3] == pytest.approx(-1.0 / 0.707)  # thruster 4 alone meets the surge demand


@st.composite
def _degenerate_problems(draw):
    """Small integer problems: dependent columns, zero bounds, zero weights (degenerate)."""
    n = draw(st.integers(1, 5))
    m = draw(st.integers(1, 8))
    ints = st.integers(-1, 1)
    Kg = np.array(draw(st.lists(st.lists(ints, min_size=m, max_size=m), min_size=n, max_size=n)),
                  dtype=float)
    lo = -np.array(draw(st.lists(st.integers(0, 2), min_size=m, max_size=m)), dtype=float)
    hi = np.array(draw(st.lists(st.integers(0, 2), min_size=m, max_size=m)), dtype=float)
    w = np.array(draw(st.lists(st.integers(0, 2), min_size=n, max_size=n)), dtype=float)
    tau = np.array(draw(st.lists(st.integers(-4, 4), min_size=n, max_size=n)), dtype=float)
    return Kg, lo, hi, w, tau


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problem=_degenerate_problems())
def test_degenerate_integer_problems_are_solved_exactly(problem) -> None:
    Kg, lo, hi, w, tau = problem
    u = ThrustAllocator(Kg, lo, hi, w).solve(tau)
    assert np.all(u >= lo) and np.all(u <= hi)
    sw = np.sqrt(w)
    A = sw[:, None] * Kg
    g = A.T @ (sw * tau - A @ u)
    live = hi > lo
    at_lo, at_hi = live & (u <= lo), live & (u >= hi)
    inner = live & ~at_lo & ~at_hi
    assert np.all(g[at_lo] <= 1e-9) and np.all(g[at_hi] >= -1e-9)
    assert np.all(np.abs(g[inner]) <= 1e-9)
    # least norm among the minimisers {v in box : A v = A u}: KKT of min 1/2 ||v||^2 there is
    # "exists mu: (A^T mu)_i = u_i (inner), <= lo_i (at lo), >= hi_i (at hi)"; find mu by LP
    assert _least_norm_certificate(A, u, lo, hi, tol=1e-7)


def _least_norm_certificate(A, u, lo, hi, tol: float) -> bool:
    """True iff an LP (scipy HiGHS) finds the dual mu proving u is least-norm on its face."""
    live = hi > lo
    at_lo, at_hi = live & (u <= lo), live & (u >= hi)
    inner = live & ~at_lo & ~at_hi
    At = A.T
    rows = [At[inner], -At[inner], At[at_lo], -At[at_hi]]
    rhs = [u[inner] + tol, -u[inner] + tol, lo[at_lo] + tol, -hi[at_hi] + tol]
    a_ub, b_ub = np.vstack(rows), np.concatenate(rhs)
    if a_ub.shape[0] == 0:
        return True
    res = linprog(np.zeros(A.shape[0]), A_ub=a_ub, b_ub=b_ub, bounds=(None, None),
                  method="highs")
    return bool(res.status == 0)


def test_least_norm_certificate_rejects_a_longer_minimiser() -> None:
    """The certificate is not vacuous: a minimiser of equal objective but larger norm fails."""
    lo, hi = thrust_bounds(np.ones(6))
    tau = np.array([10.0, 5.0, 3.0, 0.0, 0.0, 1.0])
    u = allocate(tau, K, lo, hi)
    longer = u + 2.0 * np.array([1, 1, 1, 1, 0, 0.0])  # same K u, still inside the box
    assert np.all(longer <= hi) and np.all(longer >= lo)
    assert _least_norm_certificate(K, u, lo, hi, tol=1e-7)
    assert not _least_norm_certificate(K, longer, lo, hi, tol=1e-7)


@settings(max_examples=100, deadline=None)
@given(tau=st.lists(st.floats(-300, 300), min_size=6, max_size=6),
       health=st.lists(st.sampled_from([0.0, 0.3, 1.0]), min_size=6, max_size=6))
def test_pseudo_inverse_clip_is_feasible_but_never_better(tau, health) -> None:
    tau_a = np.array(tau)
    lo, hi = thrust_bounds(np.array(health))
    ours = allocation_objective(allocate(tau_a, K, lo, hi), tau_a, K)
    for aware in (False, True):
        u = pseudo_inverse_clip(tau_a, K, lo, hi, fault_aware=aware)
        assert np.all(u >= lo) and np.all(u <= hi)
        assert allocation_objective(u, tau_a, K) >= ours - 1e-9


def test_pseudo_inverse_clip_is_suboptimal_under_faults() -> None:
    lo, hi = thrust_bounds(HEALTHS["F2"])
    tau = np.array([30.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    ours = allocation_objective(allocate(tau, K, lo, hi), tau, K)
    base = allocation_objective(pseudo_inverse_clip(tau, K, lo, hi), tau, K)
    assert ours < 0.5 * base


# --------------------------------------------------------------------------------------------
# attainable wrench
# --------------------------------------------------------------------------------------------
def test_max_wrench_healthy_matches_hand_computation() -> None:
    lo, hi = thrust_bounds(np.ones(6))
    r = max_wrench_per_dof(K, lo, hi)
    assert set(r) == {"surge", "sway", "heave", "yaw"}
    # pure surge: thrusters 1, 2 forward at 51.4 N, 3, 4 reverse at 39.9 N
    surge = 0.707 * 2 * (T200_MAX_FORWARD_N + T200_MAX_REVERSE_N)
    np.testing.assert_allclose(r["surge"], (-surge, surge), rtol=1e-9)
    np.testing.assert_allclose(r["heave"], (-2 * T200_MAX_REVERSE_N, 2 * T200_MAX_FORWARD_N),
                               rtol=1e-9)


def test_max_wrench_f245_loses_all_horizontal_control() -> None:
    lo, hi = thrust_bounds(HEALTHS["F2,4,5"])
    r = max_wrench_per_dof(K, lo, hi)
    for dof in ("surge", "sway", "yaw"):
        assert r[dof] == (0.0, 0.0)
    np.testing.assert_allclose(r["heave"], (-T200_MAX_REVERSE_N, T200_MAX_FORWARD_N), rtol=1e-9)


@pytest.mark.parametrize("name", ["healthy", "F2", "F2,5", "degraded"])
def test_max_wrench_extremes_are_attainable_and_not_beyond(name: str) -> None:
    lo, hi = thrust_bounds(HEALTHS[name])
    r = max_wrench_per_dof(K, lo, hi)
    for j, dof in ((0, "surge"), (1, "sway"), (2, "heave"), (5, "yaw")):
        for value in r[dof]:
            tau = np.zeros(6)
            tau[j] = value
            u = allocate(tau, K, lo, hi, W4)
            assert allocation_objective(u, tau, K, W4) <= 1e-6 * (1.0 + abs(value))
            if abs(value) > 1e-6:
                tau[j] = 1.02 * value
                u = allocate(tau, K, lo, hi, W4)
                assert allocation_objective(u, tau, K, W4) > 1e-3 * abs(value)


def test_max_wrench_rejects_bad_dofs() -> None:
    lo, hi = thrust_bounds(np.ones(6))
    with pytest.raises(ValueError, match="outside the limit"):
        max_wrench_per_dof(K, lo, hi, dofs=(0, 6))
    with pytest.raises(ValueError, match="repeat"):
        max_wrench_per_dof(K, lo, hi, dofs=(0, 0))


# --------------------------------------------------------------------------------------------
# result object and input validation
# --------------------------------------------------------------------------------------------
def test_solve_result_properties() -> None:
    lo, hi = thrust_bounds(HEALTHS["F2,5"])
    tau = np.array([200.0, 0.0, 10.0, 0.0, 0.0, 0.0])
    res = ThrustAllocator(K, lo, hi).solve_result(tau)
    np.testing.assert_allclose(res.achieved, K @ res.thrust)
    np.testing.assert_allclose(res.residual, K @ res.thrust - tau)
    assert res.error_norm == pytest.approx(allocation_objective(res.thrust, tau, K))
    assert res.saturated.any() and not res.saturated[[1, 4]].any()
    assert res.iterations >= 1


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tau": np.zeros(5)}, r"tau must have shape \(6,\)"),
        ({"tau": np.array([0, 0, np.nan, 0, 0, 0.0])}, r"tau\[2\] = nan"),
        ({"K": np.zeros(6)}, "2-D"),
        ({"K": np.where(np.eye(6) > 0, np.inf, 0.0)}, "not finite"),
        ({"lo": np.zeros(5)}, r"lo must have shape \(6,\)"),
        ({"lo": np.full(6, 60.0)}, r"lo\[0\] = 60\.0 exceeds hi\[0\] = 51\.4"),
        ({"hi": np.array([1, 1, np.nan, 1, 1, 1.0])}, r"hi\[2\]"),
        ({"weights": np.ones(4)}, r"weights must have shape \(6,\)"),
        ({"weights": -np.ones(6)}, r"weights\[0\] = -1\.0 is below the limit 0"),
    ],
)
def test_bad_input_raises_clear_value_error(kwargs, match) -> None:
    lo, hi = thrust_bounds(np.ones(6))
    args = {"tau": np.ones(6), "K": K, "lo": lo, "hi": hi, "weights": None} | kwargs
    with pytest.raises(ValueError, match=match):
        allocate(**args)


def test_allocator_solve_rejects_bad_tau() -> None:
    alloc = ThrustAllocator(K, *thrust_bounds(np.ones(6)))
    with pytest.raises(ValueError, match="shape"):
        alloc.solve(np.ones(3))
    with pytest.raises(ValueError, match="inf"):
        alloc.solve(np.array([np.inf, 0, 0, 0, 0, 0]))


def test_general_matrix_with_redundant_thrusters() -> None:
    """Not only the BlueROV2: 8 thrusters on 3 DOFs, null space of dimension 5."""
    rng = np.random.default_rng(2)
    Kg = rng.normal(size=(3, 8))
    lo, hi = -np.ones(8) * 2.0, np.ones(8) * 3.0
    alloc = ThrustAllocator(Kg, lo, hi)
    assert alloc.null_space_dim == 5
    for _ in range(30):
        tau = rng.normal(0.0, 5.0, 3)
        u = alloc.solve(tau)
        sub = lsq_linear(Kg, tau, bounds=(lo, hi), method="bvls", tol=1e-14)
        assert np.linalg.norm(Kg @ u - tau) <= np.linalg.norm(Kg @ sub.x - tau) + 1e-8
        # least-norm tie-break, checked against the vanishing-ridge limit (error O(eps))
        eps = 1e-8
        ridge = lsq_linear(np.vstack([Kg, np.sqrt(eps) * np.eye(8)]),
                           np.concatenate([tau, np.zeros(8)]),
                           bounds=(lo, hi), method="bvls", tol=1e-15).x
        np.testing.assert_allclose(u, ridge, atol=1e-4)


# ------------------------------------------------------------------ tilt-safe allocation (issue 11)
def test_tilt_safe_allocation_keeps_moments_within_the_restoring_limit() -> None:
    rng = np.random.default_rng(0)
    for faults in ((), (2,), (2, 5), (2, 4, 5)):
        demands = [rng.normal(size=6) * np.array([25, 25, 15, 0, 0, 3]) for _ in range(300)]
        assert_tilt_safe(faults, "uniform", demands)


def test_tilt_safe_scales_the_horizontal_demand_first_and_keeps_heave() -> None:
    from aquachat.vehicle.allocation import restoring_moment_limits

    lim = restoring_moment_limits(0.02, 11.26 * 9.81, 0.3)
    lo, hi = thrust_bounds(np.ones(6))
    safe = ThrustAllocator(BLUEROV2_K, lo, hi, (1, 1, 1, 0.01, 0.01, 1), moment_limits=lim)
    u = safe.solve([30.0, 0.0, 10.0, 0.0, 0.0, 0.0])  # 30 N surge pitches 2.2 N m: too much
    ach = BLUEROV2_K @ u
    assert ach[4] == pytest.approx(lim[1], rel=1e-3)
    assert ach[0] < 30.0 and ach[2] == pytest.approx(10.0, abs=1e-6)
    with pytest.raises(ValueError, match="moment_limits"):
        ThrustAllocator(BLUEROV2_K[:4], lo, hi, moment_limits=lim)
    # one-sided limits (the tilt feedback narrows only the leaning side)
    u2 = safe.solve_within([30.0, 0.0, 0.0, 0.0, 0.0, 0.0], np.array([1.0, 1.0, 1.0, 0.0]))
    assert (BLUEROV2_K @ u2)[4] <= 1e-9
    u3 = safe.solve_within([-30.0, 0.0, 0.0, 0.0, 0.0, 0.0], np.array([1.0, 1.0, 1.0, 0.0]))
    assert (BLUEROV2_K @ u3)[4] == pytest.approx(-1.0, rel=1e-3)


def test_f245_in_a_current_never_capsizes_with_tilt_safety() -> None:
    from aquachat.bench.control import control_helix
    from aquachat.vehicle.current import WaterCurrent
    from aquachat.vehicle.params import BlueROV2Params
    from aquachat.vehicle.physics import SimulationDivergedError
    from aquachat.vehicle.sim import VehicleSpec, simulate
    from aquachat.vehicle.thrusters import ThrusterFault

    faults = tuple(ThrusterFault(i, 0.0, 0.0) for i in (2, 4, 5))
    water = WaterCurrent(velocity=(0.26, 0.15, 0.0), gust_std=0.05)
    plant = BlueROV2Params().perturbed(np.random.default_rng(0), 0.3)
    unsafe = VehicleSpec(control_helix(), faults=faults, model=BlueROV2Params())
    with pytest.raises(SimulationDivergedError, match="pitch"):
        simulate([unsafe], duration=300.0, params=plant, water=water,
                 rng=np.random.default_rng(1))
    safe = VehicleSpec(control_helix(), faults=faults, model=BlueROV2Params(), tilt_limit=0.45)
    r = simulate([safe], duration=300.0, params=plant, water=water,
                 rng=np.random.default_rng(1))[0]
    assert np.max(np.abs(r.pitch)) < 0.5 and np.max(np.abs(r.roll)) < 0.5
