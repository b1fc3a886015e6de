"""Thruster fault detection from ESC telemetry: delays, false alarms, estimates, contracts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.bench.detection import FaultCase, evaluate_detection, run_detection_case
from aquachat.mission.detection import Detection, DetectorParams, FaultDetector
from aquachat.mission.telemetry import (
    Telemetry,
    TelemetryModel,
    rpm_from_thrust,
    thrust_from_rpm,
)
from aquachat.vehicle.sim import CurrentModel
from aquachat.vehicle.thrusters import ThrusterParams, thruster_power

DT = 0.02
TAU = ThrusterParams().time_constant_s


def _open_loop(
    cmd: np.ndarray,
    health: np.ndarray,
    steps: int,
    rng: np.random.Generator,
    *,
    model: TelemetryModel | None = None,
    params: DetectorParams | None = None,
    onset_step: int = 0,
) -> tuple[FaultDetector, list[Detection]]:
    """Constant command; the true thrust is the exact lag of ``health * cmd`` after onset."""
    model = model or TelemetryModel()
    det = FaultDetector(params or DetectorParams(), DT)
    a = math.exp(-DT / TAU)
    actual = np.zeros(6)
    found: list[Detection] = []
    for k in range(steps):
        h = health if k >= onset_step else np.ones(6)
        target = h * cmd
        actual = target + (actual - target) * a
        if k == onset_step:
            actual = np.where(h == 0.0, 0.0, actual)
        tel = model.measure(actual, cmd, h, rng)
        found += det.update((k + 1) * DT, cmd, tel)
    return det, found


def test_rpm_curve_round_trip_and_limits() -> None:
    f = np.array([-39.9, -5.0, 0.0, 1.0, 25.0, 51.4])
    w = rpm_from_thrust(f)
    assert np.allclose(thrust_from_rpm(w), f)
    assert w[0] == pytest.approx(-3500.0) and w[-1] == pytest.approx(3500.0)
    assert np.all(np.diff(w) > 0)


def test_telemetry_model_current_is_power_over_voltage_plus_bias() -> None:
    bias = (0.01, -0.02, 0.0, 0.03, 0.0, 0.0)
    m = TelemetryModel(current_noise_a=0.0, rpm_noise=0.0, current_bias_a=bias)
    f = np.array([10.0, -10.0, 0.0, 2.0, 51.4, -39.9])
    tel = m.measure(f, f, np.ones(6), np.random.default_rng(0))
    assert np.allclose(tel.current_a, thruster_power(f) / 16.0 + np.array(bias))
    assert tel.rpm is not None and np.allclose(tel.rpm, rpm_from_thrust(f))
    # a failed thruster (actual 0) reads the bias only
    tel0 = m.measure(np.zeros(6), f, np.zeros(6), np.random.default_rng(0))
    assert np.allclose(tel0.current_a, bias) and np.allclose(tel0.rpm, 0.0)
    # a fouled prop (degraded_reads="command") reads the commanded thrust
    mc = TelemetryModel(current_noise_a=0.0, rpm_noise=0.0, degraded_reads="command")
    h = np.array([0.5, 1, 1, 1, 1, 1.0])
    telc = mc.measure(h * f, f, h, np.random.default_rng(0))
    assert np.allclose(telc.current_a, thruster_power(f) / 16.0)


def test_failed_thruster_detected_within_bound_open_loop() -> None:
    cmd = np.array([8.0, -6.0, 3.0, 1.0, 4.0, -4.0])
    health = np.array([1.0, 1.0, 0.0, 1.0, 1.0, 1.0])
    onset = 100
    det, found = _open_loop(cmd, health, 200, np.random.default_rng(3), onset_step=onset)
    assert [d.thruster for d in found] == [3]
    d = found[0]
    assert d.kind == "failed" and d.health_estimate == 0.0
    delay = d.t - onset * DT
    # filter crossing (a few steps) + confirm_s; documented bound 0.5 s
    assert DetectorParams().confirm_s <= delay < 0.5
    assert det.health.tolist() == [1.0, 1.0, 0.0, 1.0, 1.0, 1.0]


def test_failed_thruster_detected_within_one_second_in_closed_loop_sim() -> None:
    out = run_detection_case(FaultCase(2, 12.0, 0.0), np.random.default_rng(11), duration_s=20.0)
    assert out.delay_s is not None and out.delay_s < 1.0
    assert out.kind_correct is True
    assert out.false_alarms == ()
    assert out.final_health[1] == 0.0 and np.all(np.delete(out.final_health, 1) == 1.0)


def test_issue_case_thruster_2_then_4_fail_detected_and_allocator_adapts() -> None:
    """Issue 4: thruster 2 and then 4 fail mid-run; both found, the allocator gets the health."""
    faults = [FaultCase(2, 15.0, 0.0), FaultCase(4, 25.0, 0.0)]
    current = CurrentModel(force=(3.0, 1.0, 0.0), gust_std=1.0)
    runs = {
        cl: run_detection_case(
            faults, np.random.default_rng(0), duration_s=40.0, current=current, closed_loop=cl
        )
        for cl in (True, False)
    }
    out = runs[True]
    assert [(d.thruster, d.kind) for d in out.detections] == [(2, "failed"), (4, "failed")]
    for f in faults:
        delay = out.delay_of(f)
        assert delay is not None and 0.0 < delay < 1.0
    assert out.false_alarms == ()
    assert out.final_health.tolist() == [1.0, 0.0, 1.0, 0.0, 1.0, 1.0]
    # with the estimate fed to the allocator the vehicle tracks better after the faults
    err_cl = runs[True].position_error_m[runs[True].t > 15.0].mean()
    err_ol = runs[False].position_error_m[runs[False].t > 15.0].mean()
    assert err_cl < 0.5 * err_ol
    assert runs[True].max_position_error(15.0) < runs[False].max_position_error(15.0)


def test_no_false_alarm_over_120_s_fault_free_run_with_noise_and_gusts() -> None:
    current = CurrentModel(force=(4.0, -2.0, 0.0), gust_std=1.5)
    model = TelemetryModel.with_random_bias(np.random.default_rng(5), bias_std_a=0.03)
    out = run_detection_case(
        None, np.random.default_rng(7), duration_s=120.0, current=current, telemetry=model
    )
    assert out.detections == ()
    assert np.all(out.final_health == 1.0)


def test_current_only_telemetry_still_detects_failure_without_false_alarms() -> None:
    model = TelemetryModel(report_rpm=False)
    cmd = np.array([8.0, -6.0, 3.0, 0.7, 4.0, -4.0])
    _, found = _open_loop(cmd, np.ones(6), 3000, np.random.default_rng(1), model=model)
    assert found == []  # 60 s healthy, including thruster 4 below the judged thrust
    health = np.array([1.0, 0.0, 1.0, 1.0, 1.0, 1.0])
    _, found = _open_loop(cmd, health, 200, np.random.default_rng(2), model=model, onset_step=50)
    assert [(d.thruster, d.kind) for d in found] == [(2, "failed")]


@pytest.mark.parametrize("h_true", [0.3, 0.5, 0.7])
def test_degraded_health_estimate_within_0_15(h_true: float) -> None:
    out = run_detection_case(FaultCase(4, 8.0, h_true), np.random.default_rng(2), duration_s=25.0)
    assert out.true_detection is not None and out.true_detection.kind == "degraded"
    assert abs(out.true_detection.health_estimate - h_true) < 0.15
    assert out.health_error is not None and out.health_error < 0.15
    assert out.false_alarms == ()


def test_fouled_prop_is_invisible_to_telemetry() -> None:
    """A prop spinning at the commanded rpm shows no telemetry residual (needs the motion path)."""
    model = TelemetryModel(degraded_reads="command")
    cmd = np.array([8.0, -6.0, 3.0, 1.0, 4.0, -4.0])
    health = np.array([0.5, 1.0, 1.0, 1.0, 1.0, 1.0])
    _, found = _open_loop(cmd, health, 500, np.random.default_rng(0), model=model)
    assert found == []
    out = run_detection_case(
        FaultCase(1, 8.0, 0.5), np.random.default_rng(0), duration_s=20.0, telemetry=model,
        motion=False,
    )
    assert out.detections == ()


@pytest.mark.parametrize(("thruster", "h_true"), [(3, 0.3), (1, 0.4), (6, 0.3)])
def test_motion_estimator_finds_fouled_prop_and_its_health(thruster: int, h_true: float) -> None:
    model = TelemetryModel(degraded_reads="command")
    out = run_detection_case(
        FaultCase(thruster, 8.0, h_true), np.random.default_rng(1), duration_s=25.0,
        telemetry=model,
    )
    assert out.true_detection is not None and out.true_detection.kind == "degraded"
    assert out.delay_s is not None and out.delay_s < 5.0
    assert out.false_alarms == ()
    assert out.health_error is not None and out.health_error < 0.15


def test_no_false_alarm_with_model_mismatch() -> None:
    """30 % hydrodynamic mismatch, +1 N buoyancy, z_g 0.03 m: the motion path stays quiet."""
    from aquachat.bench.control import mismatched_plant

    out = run_detection_case(
        None, np.random.default_rng(3), duration_s=120.0, plant=mismatched_plant(1.3),
        current=CurrentModel(force=(3.0, 1.0, 0.0), gust_std=1.0),
    )
    assert out.detections == ()


def test_failed_is_latched_until_reset() -> None:
    cmd = np.full(6, 5.0)
    health = np.array([1.0, 1.0, 1.0, 1.0, 0.0, 1.0])
    det, found = _open_loop(cmd, health, 100, np.random.default_rng(0))
    assert [d.thruster for d in found] == [5]
    model = TelemetryModel()
    rng = np.random.default_rng(1)
    for k in range(200):  # the thruster "comes back": still failed, no new detection
        assert det.update(10.0 + k * DT, cmd, model.measure(cmd, cmd, np.ones(6), rng)) == []
    assert det.health[4] == 0.0
    assert len(det.detections) == 1
    det.reset()
    assert np.all(det.health == 1.0) and det.detections == ()


def test_degraded_then_failed_is_redeclared_failed() -> None:
    det = FaultDetector(DetectorParams(), DT)
    model = TelemetryModel()
    rng = np.random.default_rng(4)
    cmd = np.full(6, 6.0)
    a = math.exp(-DT / TAU)
    actual = np.zeros(6)
    kinds = []
    for k in range(600):
        h = np.ones(6)
        if k >= 200:
            h[0] = 0.5
        if k >= 400:
            h[0] = 0.0
        actual = h * cmd + (actual - h * cmd) * a
        kinds += [(d.thruster, d.kind) for d in det.update(k * DT, cmd, model.measure(
            actual, cmd, h, rng))]
    assert kinds == [(1, "degraded"), (1, "failed")]
    assert det.health[0] == 0.0


def test_current_bias_is_learnt_while_idle() -> None:
    bias = (0.04, -0.03, 0.0, 0.02, 0.0, 0.01)
    model = TelemetryModel(current_bias_a=bias)
    cmd = np.zeros(6)
    det, found = _open_loop(cmd, np.ones(6), 1500, np.random.default_rng(0), model=model)
    assert found == []
    assert np.allclose(det.current_bias, bias, atol=0.01)


def test_same_seed_same_detections() -> None:
    a = evaluate_detection(4, np.random.default_rng(42), duration_s=20.0)
    b = evaluate_detection(4, np.random.default_rng(42), duration_s=20.0)
    assert [o.fault for o in a.outcomes] == [o.fault for o in b.outcomes]
    assert [o.detections for o in a.outcomes] == [o.detections for o in b.outcomes]
    assert a.table() == b.table()


def test_evaluate_detection_small_batch() -> None:
    stats = evaluate_detection(8, np.random.default_rng(0), duration_s=25.0, p_no_fault=0.25)
    assert stats.n_runs == 8
    assert stats.n_false_alarms == 0
    assert stats.missed() == 0
    assert stats.misclassified == 0
    d = stats.delays()
    assert d.size == stats.n_faulty and np.all(d > 0)
    assert stats.delay_summary()["max"] < 3.0
    he = stats.health_errors()
    assert he.size == stats.n_faulty and np.all(he < 0.15)
    assert stats.fault_free_hours > 0 and stats.false_alarms_per_hour == 0.0


@settings(max_examples=25, deadline=None)
@given(
    cmd=st.lists(st.floats(-30.0, 40.0), min_size=6, max_size=6),
    seed=st.integers(0, 2**32 - 1),
)
def test_property_healthy_thrusters_never_alarm(cmd: list[float], seed: int) -> None:
    _, found = _open_loop(np.array(cmd), np.ones(6), 250, np.random.default_rng(seed))
    assert found == []


@settings(max_examples=25, deadline=None)
@given(
    cmd=st.lists(st.floats(-30.0, 40.0), min_size=6, max_size=6),
    which=st.integers(0, 5),
    mag=st.floats(1.0, 30.0),
    sign=st.sampled_from([-1.0, 1.0]),
    seed=st.integers(0, 2**32 - 1),
)
def test_property_failed_thruster_is_isolated_quickly(
    cmd: list[float], which: int, mag: float, sign: float, seed: int
) -> None:
    c = np.array(cmd)
    c[which] = sign * mag
    health = np.ones(6)
    health[which] = 0.0
    _, found = _open_loop(c, health, 60, np.random.default_rng(seed), onset_step=20)
    assert [(d.thruster, d.kind) for d in found] == [(which + 1, "failed")]
    assert found[0].t - 20 * DT < 0.5


def test_bad_params_raise_clear_errors() -> None:
    with pytest.raises(ValueError, match="window_s = 0"):
        DetectorParams(window_s=0.0)
    with pytest.raises(ValueError, match=r"deficit_threshold = 1.5 is outside the limit \(0, 1\)"):
        DetectorParams(deficit_threshold=1.5)
    with pytest.raises(ValueError, match="motion_deficit_threshold = 0"):
        DetectorParams(motion_deficit_threshold=0.0)
    with pytest.raises(ValueError, match="fail_below = 0.9"):
        DetectorParams(fail_below=0.9)
    with pytest.raises(ValueError, match="confirm_s"):
        DetectorParams(confirm_s=-1.0)
    with pytest.raises(ValueError, match="current_bias_a"):
        TelemetryModel(current_bias_a=(0.0,) * 5)
    with pytest.raises(ValueError, match="degraded_reads"):
        TelemetryModel(degraded_reads="rpm")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="dt = -1"):
        FaultDetector(DetectorParams(), -1.0)
    with pytest.raises(ValueError, match="n_thrusters"):
        FaultDetector(DetectorParams(), DT, n_thrusters=8)
    with pytest.raises(ValueError, match="thruster = 7"):
        FaultCase(7, 1.0)
    with pytest.raises(ValueError, match=r"health = 1.0 is outside the limit \[0, 1\)"):
        FaultCase(1, 1.0, 1.0)
    with pytest.raises(ValueError, match="n_runs"):
        evaluate_detection(0, np.random.default_rng(0))
    det = FaultDetector(DetectorParams(), DT)
    with pytest.raises(ValueError, match="shape"):
        det.update(0.0, np.zeros(5), Telemetry(current_a=np.zeros(6)))
    with pytest.raises(ValueError, match="nu_dot_meas"):
        det.update(0.0, np.zeros(6), Telemetry(current_a=np.zeros(6)), nu=np.zeros(6),
                   nu_dot_meas=np.zeros(3))
