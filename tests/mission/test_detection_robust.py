"""A detector that survives model error (issue 11 item 6): lag and thrust-coefficient error,
hypotheses that confirm or are withdrawn, detection from motion alone (no ESC telemetry)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aquachat.bench.detection import FaultCase, _random_helix, run_detection_case
from aquachat.mission.detection import DetectorParams, FaultDetector
from aquachat.mission.telemetry import TelemetryModel
from aquachat.vehicle.sim import CurrentModel
from aquachat.vehicle.thrusters import ThrusterParams

DT = 0.02
CURRENT = CurrentModel(force=(3.0, 1.0, 0.0), gust_std=1.0)
PROP = TelemetryModel(degraded_reads="command")  # fouled / damaged prop: rpm follows the command


def _stepping_commands(k: int) -> np.ndarray:
    """Open-loop commands that jump every 0.6 s between 1x and 2.5x and change sign slowly: a
    lag error shows as large transient residuals."""
    t = k * DT
    base = np.array([8.0, -6.0, 12.0, 5.0, -9.0, 15.0])
    return base * (1.0 + 1.5 * (int(t / 0.6) % 2)) * np.sign(np.sin(0.7 * t + np.arange(6)))


@pytest.mark.parametrize("tau_true", [0.1, 0.3])
def test_lag_error_gives_no_false_alarm_on_stepping_commands(tau_true: float) -> None:
    """The detector assumes 0.2 s; the plant's lag is 0.1 or 0.3 s (the old detector declared
    six healthy thrusters degraded in 60 s at 0.3 s)."""
    rng = np.random.default_rng(0)
    model = TelemetryModel.with_random_bias(rng)
    det = FaultDetector(DetectorParams(), DT)
    a = math.exp(-DT / tau_true)
    actual = np.zeros(6)
    for k in range(3000):
        cmd = _stepping_commands(k)
        actual = cmd + (actual - cmd) * a
        assert det.update((k + 1) * DT, cmd, model.measure(actual, cmd, np.ones(6), rng)) == []
    assert np.all(det.health == 1.0)


def _healthy_run(plant: ThrusterParams, esc: str, seed: int = 3, duration_s: float = 90.0):
    rng = np.random.default_rng(seed)
    return run_detection_case(
        None, rng, duration_s=duration_s, current=CURRENT, trajectory=_random_helix(rng),
        plant_thrusters=plant, esc=esc,
    )


@pytest.mark.parametrize("esc", ["rpm+current", "none"])
@pytest.mark.parametrize(
    "plant",
    [
        ThrusterParams(time_constants_s=(0.1,) * 6),
        ThrusterParams(time_constants_s=(0.3,) * 6),
        ThrusterParams(thrust_coefficient=(1.3,) * 6),
    ],
    ids=["lag 0.1 s", "lag 0.3 s", "coefficient x1.3"],
)
def test_healthy_vehicle_with_model_error_no_false_alarm(plant: ThrusterParams, esc: str) -> None:
    """90 s of the helix in a 3.2 N current with gusts, seeded: nothing declared."""
    out = _healthy_run(plant, esc)
    assert out.detections == ()
    assert np.all(out.final_health == 1.0)


def test_baseline_learns_thrust_coefficient_error() -> None:
    """The motion path's baseline of each thruster approaches the plant's thrust coefficient."""
    rng = np.random.default_rng(5)
    plant = ThrusterParams().perturbed(rng, 0.3)
    seen: list[FaultDetector] = []
    out = run_detection_case(
        None, rng, duration_s=40.0, current=CURRENT, trajectory=_random_helix(rng),
        plant_thrusters=plant, esc="none", on_step=lambda t, det, phys: seen[:1] or
        seen.append(det),
    )
    assert out.detections == ()
    det = seen[0]
    assert np.all(det.baseline_learnt)
    err = np.abs(det.effectiveness_baseline - plant.thrust_coefficients)
    assert np.median(err) < 0.1, (det.effectiveness_baseline, plant.thrust_coefficients)


def _faulty_run(fault: FaultCase, esc: str, seed: int):
    rng = np.random.default_rng(seed)
    plant = ThrusterParams().perturbed(rng, 0.3)
    return run_detection_case(
        fault, rng, duration_s=40.0, telemetry=PROP, current=CURRENT,
        trajectory=_random_helix(rng), plant_thrusters=plant, esc=esc,
    )


@pytest.mark.parametrize("esc", ["rpm+current", "none"])
def test_failed_thruster_found_with_and_without_esc_telemetry(esc: str) -> None:
    out = _faulty_run(FaultCase(3, 22.0, 0.0), esc, seed=7)
    d = out.true_detection
    assert d is not None and d.thruster == 3 and d.kind == "failed"
    assert out.delay_s is not None and out.delay_s < (1.0 if esc != "none" else 5.0)
    assert d.source == ("telemetry" if esc != "none" else "motion")
    assert out.false_alarms == ()


@pytest.mark.parametrize("esc", ["rpm+current", "none"])
def test_degraded_prop_found_from_motion_with_and_without_esc_telemetry(esc: str) -> None:
    """A 0.6 prop spinning at the commanded rpm (telemetry-blind) on a plant with +-30 % lag
    and thrust coefficient: the motion path finds it, names the thruster, estimates its
    health relative to the learnt baseline."""
    out = _faulty_run(FaultCase(1, 22.0, 0.6), esc, seed=11)
    d = out.true_detection
    assert d is not None and d.thruster == 1 and d.kind == "degraded" and d.source == "motion"
    assert out.delay_s is not None and out.delay_s < 10.0  # bench_detection.py: delays
    assert abs(d.health_estimate - 0.6) < 0.2
    assert out.false_alarms == ()


def _open_loop_telemetry(
    health_at, steps: int, det: FaultDetector, seed: int = 0, on_step=None
) -> list:
    """Constant command, the plant's lag exact; ``health_at(k)`` the true health per step."""
    rng = np.random.default_rng(seed)
    model = TelemetryModel()
    cmd = np.array([8.0, -6.0, 10.0, 6.0, 5.0, -7.0])
    a = math.exp(-DT / 0.2)
    actual = np.zeros(6)
    found = []
    for k in range(steps):
        h = health_at(k)
        actual = h * cmd + (actual - h * cmd) * a
        found += det.update((k + 1) * DT, cmd, model.measure(actual, cmd, h, rng))
        if on_step is not None:
            on_step(k)
    return found


def test_hypothesis_that_does_not_confirm_is_withdrawn() -> None:
    """Thruster 2 reads 30 % of its thrust for 0.16 s (cavitation, a weed strand): the deficit
    opens a hypothesis that ends before the confirmation time; it is withdrawn and nothing is
    declared."""
    det = FaultDetector(DetectorParams(), DT)
    rng = np.random.default_rng(0)
    model = TelemetryModel()
    cmd = np.array([8.0, -6.0, 10.0, 6.0, 5.0, -7.0])
    a = math.exp(-DT / 0.2)
    actual = np.zeros(6)
    found = []
    for k in range(300):
        actual = cmd + (actual - cmd) * a
        reading = actual.copy()
        if 100 <= k < 108:
            reading[1] *= 0.3
        found += det.update((k + 1) * DT, cmd, model.measure(reading, cmd, np.ones(6), rng))
    assert found == []
    assert np.all(det.health == 1.0)
    assert [(w.thruster, w.what) for w in det.withdrawals] == [(2, "hypothesis")]


def test_degraded_declaration_is_withdrawn_when_the_deficit_goes() -> None:
    """Thruster 4 at half thrust for 2 s is declared degraded; when it delivers full thrust
    again for ``withdraw_s`` the declaration is withdrawn and its health returns to 1."""
    params = DetectorParams()
    det = FaultDetector(params, DT)

    def health(k: int) -> np.ndarray:
        h = np.ones(6)
        if 100 <= k < 200:
            h[3] = 0.5
        return h

    steps = 200 + int(params.withdraw_s / DT) + 40
    seen: list[float] = []
    found = _open_loop_telemetry(health, steps, det, on_step=lambda k: seen.append(det.health[3]))
    assert [(d.thruster, d.kind) for d in found] == [(4, "degraded")]
    assert seen[199] == pytest.approx(0.5, abs=0.1)
    assert det.health[3] == 1.0
    assert [(w.thruster, w.what) for w in det.withdrawals][-1] == (4, "declaration")


def test_no_telemetry_update_needs_motion_and_refuses_bad_shapes() -> None:
    det = FaultDetector(DetectorParams(), DT)
    assert det.update(0.02, np.zeros(6), None) == []  # nothing to judge, nothing declared
    with pytest.raises(ValueError, match="shape"):
        det.update(0.04, np.zeros(5), None)
    with pytest.raises(ValueError, match="lag_tolerance"):
        DetectorParams(lag_tolerance=1.0)
    with pytest.raises(ValueError, match="esc"):
        run_detection_case(None, np.random.default_rng(0), duration_s=1.0, esc="rpm")


def test_motion_glr_names_the_failed_thruster_for_each_thruster() -> None:
    """Motion alone (no ESC telemetry), +-30 % lag and thrust coefficient: whichever thruster
    fails, the likelihood-ratio test declares that one (the residual's direction, the column
    of K, names it, including the pairs whose moments are alike) and no other."""
    for thruster in range(1, 7):
        out = _faulty_run(FaultCase(thruster, 22.0, 0.0), "none", seed=20 + thruster)
        d = out.true_detection
        assert d is not None and d.thruster == thruster, out.detections
        assert out.kind_correct  # failed (a first "degraded" below 0.2 is re-declared failed)
        assert out.delay_s is not None and out.delay_s < 3.0
        assert out.false_alarms == ()


def test_degraded_prop_batch_found_within_3_s_from_motion_alone() -> None:
    """Ten seeded runs of the robust benchmark's degraded 0.6 prop without telemetry: every
    fault found, 9 of 10 within 3 s (the tenth, a lightly loaded thruster, in 4.5 s), median
    under 1.5 s, no healthy thruster declared (docs/BENCHMARKS.md: 100 runs)."""
    from aquachat.bench.detection import evaluate_robust

    st = evaluate_robust(0.6, 10, np.random.default_rng(0), esc="none")
    assert st.missed() == 0
    d = st.delays()
    assert np.sum(d < 3.0) >= 9 and np.median(d) < 1.5 and d.max() < 5.0, d
    assert st.n_false_alarms == 0


def test_whole_plant_error_within_the_band_gives_no_false_alarm() -> None:
    """+-30 % on every vehicle parameter as well as the thrusters, motion alone, the detector
    told ``plant_error_band = 0.3``: 60 s of the helix in a current, nothing declared; a failed
    thruster is still found."""
    from aquachat.mission.detection import DetectorParams as Params
    from aquachat.vehicle.params import BlueROV2Params

    params = Params(plant_error_band=0.3)
    for seed in (1, 2):
        rng = np.random.default_rng(seed)
        plant = BlueROV2Params().perturbed(rng, 0.3)
        out = run_detection_case(
            None, rng, duration_s=60.0, current=CURRENT, trajectory=_random_helix(rng),
            plant=plant, plant_thrusters=ThrusterParams().perturbed(rng, 0.3), esc="none",
            params=params,
        )
        assert out.detections == (), out.detections
    rng = np.random.default_rng(3)
    out = run_detection_case(
        FaultCase(2, 22.0, 0.0), rng, duration_s=30.0, current=CURRENT,
        trajectory=_random_helix(rng), plant=BlueROV2Params().perturbed(rng, 0.3),
        plant_thrusters=ThrusterParams().perturbed(rng, 0.3), esc="none", params=params,
    )
    d = out.true_detection
    assert d is not None and d.thruster == 2 and d.kind == "failed" and out.false_alarms == ()


def _benchmark_run(seed: int, index: int, fault: FaultCase | None, on_step=None):
    """Run ``index`` of the robust benchmark's batch of ``seed`` (its plant, current, helix,
    biases), without telemetry, with ``fault`` instead of the batch's."""
    from aquachat.bench.detection import robust_conditions, robust_run_rng

    run_rng = robust_run_rng(np.random.default_rng(seed), index)
    return run_detection_case(
        fault, run_rng, esc="none", on_step=on_step, **robust_conditions(run_rng)
    )


def test_fast_lag_start_transient_is_not_learnt_as_a_coefficient_error() -> None:
    """The benchmark's fault-free run 48 of seed 0, where thruster 3 (lag 0.14 s against the
    model's 0.2 s, thrust coefficient 1.049) was declared degraded at 17.6 s: its start
    transient had been learnt as a coefficient of 1.53 (1 s) and 1.23 (10 s, 3.7 standard
    deviations off), and the baselines froze there. Its baseline now stays within 0.1 and 3
    standard deviations of the coefficient, nothing is declared in the 40 s, and the motion
    path never comes within 25 % of a declaration (its margin stays under 0.75)."""
    from aquachat.bench.detection import motion_margin

    seen: dict[float, tuple[float, float]] = {}
    margin = [0.0]

    def record(t: float, det: FaultDetector, phys: object) -> None:
        margin[0] = max(margin[0], motion_margin(det))
        if any(abs(t - x) < 1e-9 for x in (1.0, 5.0, 10.0)):
            seen[round(t)] = (det.motion_effectiveness[2], det.motion_effectiveness_std[2])

    out = _benchmark_run(0, 48, None, record)
    assert out.detections == ()
    assert 0.2 < margin[0] < 0.75, margin
    assert sorted(seen) == [1, 5, 10]
    for est, std in seen.values():
        err = abs(est - 1.0489401)
        assert err < 0.1 and err < 3.0 * std, seen


@pytest.mark.parametrize("health", [0.6, 0.0])
def test_same_run_with_a_fault_on_that_thruster_is_found(health: float) -> None:
    """The other side of that run: a degraded 0.6 prop or a failure of thruster 3 at 25 s is
    declared within 1 s, of the right kind, and no other thruster; the motion margin had
    reached 1 before it."""
    from aquachat.bench.detection import motion_margin

    margin = [0.0]

    def record(t: float, det: FaultDetector, phys: object) -> None:
        if not det.detections:
            margin[0] = max(margin[0], motion_margin(det))

    out = _benchmark_run(0, 48, FaultCase(3, 25.0, health), record)
    assert margin[0] >= 1.0, margin
    d = out.true_detection
    assert d is not None and d.kind == ("failed" if health == 0.0 else "degraded")
    assert out.delay_s is not None and out.delay_s < 1.0
    assert out.false_alarms == ()


def test_allowance_of_an_unlearnt_baseline_follows_its_standard_deviation() -> None:
    """The relative deficit a thruster must show: 0.12 once learnt, 3 standard deviations of
    its baseline before (within [0.12, 0.5]), 0.5 while it relearns after a declaration."""
    from aquachat.mission.detection import _allowance

    det = FaultDetector(DetectorParams(), DT)
    dp = det._dp
    n_learn = dp[9]
    bn = np.array([n_learn, 0.0, 0.0, 0.0, 0.0, 0.0])
    base = np.array([1.0, 1.0, 1.2, 1.0, 1.0, 1.0])
    bsd = np.array([0.3, 0.039, 0.06, 0.041, 0.2, -1.0])
    got = [_allowance(i, bn, base, bsd, dp) for i in range(6)]
    assert got[0] == pytest.approx(0.12)  # learnt: the relative threshold, whatever its std
    assert got[1] == pytest.approx(0.12)  # 3 x 0.039 = 0.117 < 0.12
    assert got[2] == pytest.approx(0.15)  # 3 x 0.06 / 1.2
    assert got[3] == pytest.approx(0.123)  # just above the relative threshold
    assert got[4] == pytest.approx(0.5)  # 0.6 capped at the absolute threshold
    assert got[5] == pytest.approx(0.5)  # relearning after a declaration


def test_lightly_loaded_thruster_degraded_before_its_baseline_is_learnt() -> None:
    """The benchmark's degraded 0.6 run 31 of seed 0 (thruster 2, 0.2-1 N before its onset at
    26.0 s, so its baseline never had 10 s of excited samples): the fault was missed under the
    absolute allowance 0.5 (its deficit estimate stayed near 0.3); with the allowance from the
    baseline's standard deviation it is declared degraded, and nothing else is."""
    from aquachat.bench.detection import evaluate_robust

    out = evaluate_robust(0.6, 32, np.random.default_rng(0), esc="none", only=[31]).outcomes[0]
    assert out.fault == FaultCase(2, out.fault.at_s, 0.6) and 25.9 < out.fault.at_s < 26.0
    d = out.true_detection
    assert d is not None and d.kind == "degraded" and 0.5 < d.health_estimate < 0.85
    assert out.false_alarms == ()
