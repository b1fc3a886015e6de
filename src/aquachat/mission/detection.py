"""Thruster fault detection and health estimation: ESC telemetry, motion, or both (issues 4, 11).

The detector never reads the injected truth (:class:`~aquachat.vehicle.thrusters.ThrusterFault`
or :attr:`Physics.health`) nor the plant's true thruster lag or thrust-per-rpm^2 (which differ
from its model: :meth:`ThrusterParams.perturbed`). It sees the allocator's thrust command and,
when the vehicle has them, the ESC telemetry (motor current and electrical rpm, generated from
the *actual* rotor state by a :class:`TelemetryModel`; what a vehicle reports is the scenario's
:data:`aquachat.vehicle.sensors.ESC_TELEMETRY`: the stock Basic ESC reports nothing, then
``update`` gets ``telemetry=None``) and the motion measurements (body velocity and mean
acceleration over the step).

The sensor models (:class:`~aquachat.mission.telemetry.TelemetryModel`,
:class:`~aquachat.mission.telemetry.MotionSensorModel`) are in :mod:`aquachat.mission.telemetry`
(re-exported here); the evaluation harness (:func:`aquachat.bench.detection.evaluate_detection`,
:func:`aquachat.bench.detection.evaluate_robust`) in :mod:`aquachat.bench.detection`.

Telemetry path (per thruster and step, one compiled kernel, O(1) state)
-----------------------------------------------------------------------
1. Expected thrust: the first-order lag of the command clipped to the believed bounds, run at
   the model's ``tau`` and at both ends of the lag band ``tau (1 -+ lag_tolerance)`` (0.1-0.3 s
   for the T200's 0.2 s). The measured thrust is judged against the *smallest* of the three
   (same sign, at least ``min_command_n``): a lag error alone never looks like a deficit (the
   old single-lag residual declared healthy thrusters degraded while the command stepped).
2. Measured thrust ``F_hat``: inverse-variance fusion of the thrust implied by the current
   (bias-corrected; the bias is learnt while the thruster idles) and by the rpm.
3. Effectiveness sample ``r = F_hat / e_low`` (only when its predicted noise is at most
   ``max_ratio_noise``), filtered with time constant ``window_s`` into ``rho``.
4. Hypothesis: ``1 - rho > deficit_threshold``; it must persist ``confirm_s`` of judged time to
   be declared (health = the mean of ``r`` since it began: ``failed`` below ``fail_below``,
   else ``degraded``); one that ends earlier is withdrawn (:attr:`FaultDetector.withdrawals`).
   A declared degraded thruster whose deficit stays below half the threshold for
   ``withdraw_s`` is withdrawn (health 1); one whose ``rho`` stays below ``fail_below`` is
   re-declared ``failed``. A ``failed`` declaration (0 A, 0 rpm for ``confirm_s``) stands
   until :meth:`FaultDetector.reset`: the allocator stops using the thruster, so nothing can
   confirm it back.

The thrust-per-rpm^2 error does not show in the telemetry (rpm and current follow the rotor);
it shows only in the motion, where the next path learns it.

Motion path (when ``update`` gets ``nu`` and ``nu_dot_meas``)
-------------------------------------------------------------
Model of one step: ``nu_dot_meas = 1/2 (f_k + f_k+1) + M^-1 (K diag(eff) e_bar + R^T b) + v``,
``f`` the model's acceleration without thrust from the one dynamics function
(:func:`aquachat.vehicle.kernels.dyn_row`), ``e_bar`` the mean expected thrust over the step,
``eff`` each thruster's believed effectiveness, ``b`` an unknown force (current, buoyancy error;
north/east in the NED frame, so a steady current does not drift as the vehicle turns) and ``v``
the acceleration noise, widened per degree of freedom by the lag band (half the spread of the
thrusts the lag band predicts) and by ``plant_error_band`` times the model's inertial and
hydrodynamic terms (a plant that differs from the vehicle model within that band is noise, not
a thrust deficit). Each thruster's column of the allocation matrix ``K`` identifies it.

1. Baselines (the thrust-per-rpm^2 error, +-30 % in the robust benchmark): a 9-state Kalman
   filter on ``[d_1 - 1, ..., d_6 - 1, b_N, b_E, b_Z]`` (prior ``effectiveness_prior_std``, slow
   random walks; the force's random walk follows the gusts the controller answers, so the
   closed loop does not bias ``d``; its residual noise is widened by the lag band as the
   detection filter's below, or the start transient of a thruster faster or slower than the
   model's lag is learnt as a coefficient error, up to +50 %; not by the plant-error band,
   which would leave the coefficients unlearnt). While no thruster is suspect each healthy
   thruster's baseline is its estimate ``d_i`` with its standard deviation ``s_i``.
2. Detection: a no-fault Kalman filter with ``eff = baseline x declared health`` (states: ``b``
   as a random walk, and the deficits of declared degraded thrusters, refined) and, on its
   innovations, Willsky and Jones' generalised likelihood ratio of "thruster i lost ``delta_i``
   of its thrust at onset ``t0``" for every healthy thruster and an onset grid (one candidate
   every ``glr_onset_step_s``, each kept ``glr_window_s``): the signature of a deficit through
   the filter's response is propagated, so a force the filter absorbs is not evidence and a
   step is told from a gust. ``glr_i`` (chi^2 units) is the best over the onsets.
3. Isolation and confirmation: a candidate has ``glr_i >= glr_threshold``, ``delta_i`` at least
   the allowance (``motion_relative_threshold`` once the baseline has ``baseline_learn_s`` of
   excited samples; before that ``baseline_z`` x ``s_i / d_i``, between
   ``motion_relative_threshold`` and ``motion_deficit_threshold``: a baseline error is a
   deficit the motion shows; ``motion_deficit_threshold`` while a baseline relearns after a
   declaration), at least ``motion_min_deficit_n`` N of missing thrust, and
   leads every other healthy thruster's ratio by ``glr_isolation`` (the innovations' direction
   names one column of ``K``; the pairs whose moments are alike, 1/2, 3/4 and 5/6 with opposite
   thrusts, are told apart by the force, so they wait for it). It must stay the one candidate
   ``motion_confirm_s`` (one that stops being one after half of that is withdrawn: a
   :class:`Withdrawal`); none for ``motion_holdoff_s`` after any declaration. Declared
   ``failed`` when ``1 - delta_i < fail_below``, else ``degraded`` with health ``1 - delta_i``
   once the evidence excludes ``failed`` at 99 % (``delta_i``'s standard error is
   ``delta_i / sqrt(glr_i)``: a failure is confirmed while its deficit estimate still rises),
   or one more ``motion_confirm_s`` later.
4. After a declaration the signatures restart, the declared thruster's Kalman effectiveness
   restarts at its declared health (it refines the health; re-declared ``failed`` below
   ``fail_below``, withdrawn when the deficit stays below half the allowance for
   ``withdraw_s``), and the healthy thrusters' estimates roll back 2 s (a fresh fault the
   estimate absorbed before it was suspected does not stay in their baselines), trusted again
   after ``baseline_learn_s``.

Limits (``benchmarks/bench_detection.py``, docs/BENCHMARKS.md): the deficit a thruster shows
is ``delta x`` its thrust, 1-5 N on the benchmark helix, so a lightly loaded thruster's fault is
found later; a degraded 0.8 prop (a 20 % deficit) is at the edge of the baselines' accuracy.

The health vector (:attr:`FaultDetector.health`) is what the allocator uses
(``allocator.with_bounds(*thrusters.bounds(detector.health))``).

Call order in a loop (what :func:`aquachat.bench.detection.run_detection_case` does): compute
the command ``u_k`` at ``t_k``, step the plant over ``[t_k, t_k + dt]``, sample the telemetry at
``t_k + dt``, then ``detector.update(t_k + dt, u_k, telemetry)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from aquachat.mission.telemetry import (
    T200_RPM_AT_MAX,
    MotionSensorModel,
    Telemetry,
    TelemetryModel,
    _finite_positive,
    _rpm_coeffs,
    rpm_from_thrust,
    thrust_from_rpm,
)
from aquachat.vehicle.kernels import dyn_row_water as _dyn_row_water
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.thruster_config import BLUEROV2_K, N_THRUSTERS
from aquachat.vehicle.thrusters import (
    POWER_COEFF_FORWARD,
    POWER_COEFF_REVERSE,
    ThrusterParams,
)

__all__ = [
    "T200_RPM_AT_MAX",
    "Detection",
    "DetectorParams",
    "FaultDetector",
    "MotionSensorModel",
    "Telemetry",
    "TelemetryModel",
    "Withdrawal",
    "rpm_from_thrust",
    "thrust_from_rpm",
]

_KIND_DEGRADED = 1
_KIND_FAILED = 2
_KIND_NAMES = {_KIND_DEGRADED: "degraded", _KIND_FAILED: "failed"}


@dataclass(frozen=True)
class DetectorParams:
    """Tuning of :class:`FaultDetector`.

    Parameters
    ----------
    window_s : float
        Time constant of the exponential filter of the effectiveness ratio, s.
    deficit_threshold : float
        Declare when ``1 - ratio`` exceeds this (0 < value < 1).
    min_command_n : float
        Thrusters whose expected thrust is below this (N) are not judged.
    max_ratio_noise : float
        Samples whose effectiveness ratio has a predicted noise (std, from the sensor noise
        linearised at the expected thrust) above this are not judged. With rpm telemetry this
        rarely binds; with current only it sets the smallest judged thrust (~3.1 N at defaults).
    confirm_s : float
        Active time the deficit must persist before a fault is declared, s.
    fail_below : float
        A ratio below this declares ``failed`` (health 0), otherwise ``degraded``.
    bias_window_s : float
        Time constant of the current-bias estimate (learnt while the expected thrust is ~0), s.
    current_noise_a, rpm_noise : float
        Assumed sensor noise (A, rpm), used to weight the current and rpm thrust estimates.
    current_bias_std_a : float
        Assumed spread of the ESC current offsets, A: it does not average out, so the current
        path is weighted (and gated) with ``hypot(current_noise_a, 3 current_bias_std_a)``.
    voltage_v : float
        Bus voltage, V.
    use_motion : bool
        Run the motion-based effectiveness estimator when ``update`` gets ``nu`` and
        ``nu_dot_meas`` (catches a degradation the telemetry does not show).
    accel_noise, angular_accel_noise : float
        Assumed noise (std) of the measured mean acceleration over one step, m/s^2 and rad/s^2.
    effectiveness_drift : float
        Random-walk intensity of each thruster's effectiveness in the estimator, 1/sqrt(s).
    disturbance_drift_n : float
        Random-walk intensity of the unknown horizontal body force (current), N/sqrt(s).
    heave_drift_n : float
        Random-walk intensity of the unknown heave force (buoyancy error), N/sqrt(s).
    motion_deficit_threshold : float
        Deficit ``1 - d`` the motion estimate must exceed (0 < value < 1); higher than the
        telemetry threshold because the motion model's errors (hydrodynamic mismatch) look like
        thrust deficits.
    motion_confirm_s : float
        A motion hypothesis must stay the one candidate this long before it is declared, s.
    motion_holdoff_s : float
        After any declaration, no motion-based one for this long (the regression restarts with
        the new believed effectiveness; one fault at a time), s.
    lag_tolerance : float
        Relative uncertainty of the thruster lag time constant (0.5: the real lag may be
        anywhere in ``[0.5, 1.5] tau``, 0.1-0.3 s for the T200's 0.2 s). The telemetry path runs
        the lag at both ends and judges the measured thrust against the *smaller* of the two
        expected thrusts, so a lag error alone never looks like a deficit.
    effectiveness_prior_std : float
        Prior standard deviation of each thruster's effectiveness (its thrust-per-rpm^2 error
        against the nominal map) in the Kalman estimator the baselines are read from: the
        spread of the plant's coefficients (0.2 for +-30 %); directions of the six-thruster
        fit the motion does not excite stay near the nominal map.
    motion_relative_threshold : float
        Relative thrust deficit against the learnt baseline the motion path must estimate
        before it declares (0 < value < 1; with ``glr_threshold``, ``glr_isolation`` and
        ``motion_confirm_s``).
    baseline_learn_s : float
        Excited time a thruster needs before its baseline is trusted to
        ``motion_relative_threshold``, s (before it, and while it relearns after a
        declaration, see ``baseline_z``).
    glr_window_s, glr_onset_step_s : float
        The generalised likelihood ratio tests fault onsets on a grid: one candidate onset
        every ``glr_onset_step_s``, each kept for ``glr_window_s`` (the longest evidence), s.
    glr_min_age_s : float
        An onset candidate is judged once it is this old, s.
    motion_min_deficit_n : float
        ... and the thrust it lacks, ``delta x`` the expected thrust, must be at least this, N
        (a relative deficit of a lightly loaded thruster is within the others' baseline error).
    glr_threshold : float
        Generalised likelihood ratio (chi^2 units, 2 x the log-likelihood ratio) a thruster's
        single-fault hypothesis needs against "no fault".
    glr_isolation : float
        Its ratio must exceed every other healthy thruster's by this much: the residual's
        direction (the columns of ``K``) must name one thruster.
    plant_error_band : float
        Relative error of the vehicle model the motion residual tolerates (0.3: +-30 % on
        mass, added mass, damping and restoring terms): each degree of freedom's residual is
        weighted with ``band x`` the model's inertial and hydrodynamic acceleration as extra
        noise, so a plant that differs from the model within the band is not a thrust deficit;
        and the relative allowance is at least ``band + 0.1`` (in steady motion a thrust
        deficit within the band looks like a drag error). 0 (default) trusts the vehicle model
        (the thrusters' lag and coefficient are still unknown: lag band, learnt baselines).
    baseline_z : float
        Before ``baseline_learn_s``, the relative allowance is ``baseline_z`` standard
        deviations of the baseline's Kalman estimate (within ``[motion_relative_threshold,
        motion_deficit_threshold]``); after a declaration, until the healthy baselines have
        relearnt, ``motion_deficit_threshold``.
    withdraw_s : float
        A hypothesis (a deficit not yet confirmed) is withdrawn as soon as the deficit is gone;
        a declared *degraded* thruster whose deficit stays gone (effectiveness above
        ``1 - threshold / 2``) for this long is withdrawn too (health back to 1), s.
    """

    window_s: float = 0.2
    deficit_threshold: float = 0.2
    min_command_n: float = 0.5
    max_ratio_noise: float = 0.15
    confirm_s: float = 0.3
    fail_below: float = 0.15
    bias_window_s: float = 5.0
    current_noise_a: float = 0.05
    current_bias_std_a: float = 0.02
    rpm_noise: float = 15.0
    voltage_v: float = 16.0
    use_motion: bool = True
    accel_noise: float = 0.05
    angular_accel_noise: float = 0.1
    effectiveness_drift: float = 0.005
    disturbance_drift_n: float = 0.7
    heave_drift_n: float = 0.05
    motion_deficit_threshold: float = 0.5
    motion_confirm_s: float = 0.3
    motion_holdoff_s: float = 2.0
    lag_tolerance: float = 0.5
    effectiveness_prior_std: float = 0.2
    motion_relative_threshold: float = 0.12
    baseline_learn_s: float = 10.0
    withdraw_s: float = 3.0
    glr_window_s: float = 4.0
    glr_onset_step_s: float = 0.25
    glr_min_age_s: float = 0.2
    motion_min_deficit_n: float = 0.1
    glr_threshold: float = 30.0
    glr_isolation: float = 10.0
    plant_error_band: float = 0.0
    baseline_z: float = 3.0

    def __post_init__(self) -> None:
        for name in (
            "window_s",
            "min_command_n",
            "max_ratio_noise",
            "bias_window_s",
            "voltage_v",
            "accel_noise",
            "angular_accel_noise",
            "effectiveness_drift",
            "disturbance_drift_n",
            "heave_drift_n",
            "motion_confirm_s",
            "withdraw_s",
            "glr_window_s",
            "glr_onset_step_s",
            "glr_threshold",
        ):
            _finite_positive("DetectorParams", name, getattr(self, name))
        for name in (
            "confirm_s",
            "motion_holdoff_s",
            "current_bias_std_a",
            "baseline_learn_s",
            "glr_isolation",
            "plant_error_band",
            "motion_min_deficit_n",
            "glr_min_age_s",
            "baseline_z",
        ):
            _finite_positive("DetectorParams", name, getattr(self, name), allow_zero=True)
        for name in ("current_noise_a", "rpm_noise"):
            _finite_positive("DetectorParams", name, getattr(self, name))
        if not (math.isfinite(self.deficit_threshold) and 0.0 < self.deficit_threshold < 1.0):
            raise ValueError(
                f"DetectorParams.deficit_threshold = {self.deficit_threshold!r} is outside the "
                "limit (0, 1)"
            )
        if not (
            math.isfinite(self.motion_deficit_threshold)
            and 0.0 < self.motion_deficit_threshold < 1.0
        ):
            raise ValueError(
                f"DetectorParams.motion_deficit_threshold = {self.motion_deficit_threshold!r} is "
                "outside the limit (0, 1)"
            )
        _finite_positive("DetectorParams", "effectiveness_prior_std", self.effectiveness_prior_std)
        for name in ("lag_tolerance", "motion_relative_threshold"):
            v = getattr(self, name)
            if not (math.isfinite(v) and 0.0 <= v < 1.0) or (
                name == "motion_relative_threshold" and v == 0.0
            ):
                raise ValueError(f"DetectorParams.{name} = {v!r} is outside the limit [0, 1)")
        top = 1.0 - self.deficit_threshold
        if not (math.isfinite(self.fail_below) and 0.0 <= self.fail_below < top):
            raise ValueError(
                f"DetectorParams.fail_below = {self.fail_below!r} is outside the limit "
                f"[0, 1 - deficit_threshold = {top:.3g})"
            )


@dataclass(frozen=True)
class Detection:
    """A declared thruster fault.

    Attributes
    ----------
    t : float
        Time of the declaration, s.
    thruster : int
        1-based thruster number, 1..6.
    health_estimate : float
        Estimated health at the declaration (0 = failed), in [0, 1].
    kind : {"failed", "degraded"}
    source : {"telemetry", "motion"}
        Which path confirmed it: the ESC telemetry residual or the motion estimator.
    """

    t: float
    thruster: int
    health_estimate: float
    kind: Literal["failed", "degraded"]
    source: Literal["telemetry", "motion"] = "telemetry"

    @property
    def index(self) -> int:
        """0-based thruster column."""
        return self.thruster - 1


@dataclass(frozen=True)
class Withdrawal:
    """A fault hypothesis that did not confirm, or a degraded declaration taken back.

    Attributes
    ----------
    t : float
        Time, s.
    thruster : int
        1-based thruster number.
    what : {"hypothesis", "declaration"}
    """

    t: float
    thruster: int
    what: Literal["hypothesis", "declaration"]


@njit(cache=True)
def _detector_kernel(
    cmd, cur, rpm, has_tel, has_rpm, e, e_f, e_s, rho, timer, sr, nr, kind, source, health,
    bias, wtimer, lo, hi, p, new, wd
):
    # pragma: no cover - compiled
    """One step of every thruster; writes new[i] = 1 for a new declaration, wd[i] = 1 for a
    withdrawn degraded declaration and 2 for a withdrawn hypothesis; returns the number of new
    declarations.

    p = [a_lag, alpha_rho, alpha_bias, min_cmd, deficit_thr, confirm_s, dt, fail_below, V,
         c_fwd, c_rev, k_fwd, k_rev, sig_I, sig_rpm, max_ratio_noise, F_max_fwd, F_max_rev,
         a_lag_fast, a_lag_slow, withdraw_s]
    (the bounds ``lo, hi`` follow ``health``; the caller sets them after its own changes).
    Without telemetry (``has_tel`` False) only the expected thrusts advance.
    """
    a_lag = p[0]
    alpha = p[1]
    alpha_b = p[2]
    min_cmd = p[3]
    thr = p[4]
    confirm = p[5]
    dt = p[6]
    fail_below = p[7]
    volt = p[8]
    sig_i = p[13]
    sig_w = p[14]
    count = 0
    for i in range(e.shape[0]):
        new[i] = 0
        wd[i] = 0
        c = min(max(cmd[i], lo[i]), hi[i])
        e[i] = c + (e[i] - c) * a_lag
        e_f[i] = c + (e_f[i] - c) * p[18]
        e_s[i] = c + (e_s[i] - c) * p[19]
        ei = e[i]
        if not has_tel or kind[i] == 2:
            continue
        if max(abs(ei), abs(e_f[i]), abs(e_s[i])) < 0.02:  # idle: learn the current offset
            bias[i] += alpha_b * (cur[i] - bias[i])
        # the lowest thrust any lag in the tolerance band predicts (same sign as e)
        if e_f[i] * ei <= 0.0 or e_s[i] * ei <= 0.0:
            continue
        ej = ei
        if abs(e_f[i]) < abs(ej):
            ej = e_f[i]
        if abs(e_s[i]) < abs(ej):
            ej = e_s[i]
        mag = abs(ej)
        if mag < min_cmd:
            continue
        fwd = ej >= 0.0
        cp = p[9] if fwd else p[10]
        kk = p[11] if fwd else p[12]
        # thrust implied by the current (no sign: take the expected one)
        ic = cur[i] - bias[i]
        f_i = 0.0
        if ic > 0.0:
            f_i = (volt * ic / cp) ** (2.0 / 3.0)
        if not fwd:
            f_i = -f_i
        s_i = sig_i * volt / (1.5 * cp * math.sqrt(mag))  # sig_i includes the bias uncertainty
        w_i = 1.0 / (s_i * s_i)
        num = w_i * f_i
        den = w_i
        if has_rpm:
            w = rpm[i]
            kw = p[11] if w >= 0.0 else p[12]
            f_r = kw * w * abs(w)
            s_r = 2.0 * math.sqrt(kk * mag) * sig_w
            w_r = 1.0 / (s_r * s_r)
            num += w_r * f_r
            den += w_r
        if 1.0 / (math.sqrt(den) * mag) > p[15]:  # ratio too noisy at this thrust: skip
            continue
        r = (num / den) / ej
        rho[i] += alpha * (r - rho[i])
        suspicious = 1.0 - rho[i] > thr
        if kind[i] == 1:  # declared degraded: refine (mean since the suspicion began)
            sr[i] += r
            nr[i] += 1.0
            if source[i] != 2:  # (a motion-based declaration is refined by that estimator)
                health[i] = min(max(sr[i] / nr[i], 0.0), 1.0)
                lo[i] = -p[17] * health[i]
                hi[i] = p[16] * health[i]
                # withdrawn when the deficit stays gone
                if 1.0 - rho[i] < 0.5 * thr:
                    wtimer[i] += dt
                else:
                    wtimer[i] = 0.0
                if wtimer[i] >= p[20] - 1e-12:
                    kind[i] = 0
                    source[i] = 0
                    health[i] = 1.0
                    lo[i] = -p[17]
                    hi[i] = p[16]
                    wtimer[i] = 0.0
                    timer[i] = 0.0
                    wd[i] = 1
                    continue
            if suspicious and rho[i] < fail_below:
                timer[i] += dt
            else:
                timer[i] = 0.0
            if timer[i] >= confirm - 1e-12:
                kind[i] = 2
                health[i] = 0.0
                lo[i] = 0.0
                hi[i] = 0.0
                new[i] = 1
                count += 1
            continue
        if not suspicious:
            if timer[i] >= 0.5 * confirm:
                wd[i] = 2  # a hypothesis that did not confirm
            timer[i] = 0.0
            continue
        if timer[i] == 0.0:
            sr[i] = 0.0
            nr[i] = 0.0
        timer[i] += dt
        sr[i] += r
        nr[i] += 1.0
        if timer[i] >= confirm - 1e-12:
            est = sr[i] / nr[i]
            new[i] = 1
            count += 1
            wtimer[i] = 0.0
            if est < fail_below:
                kind[i] = 2
                health[i] = 0.0
            else:
                kind[i] = 1
                source[i] = 1
                health[i] = min(max(est, 0.0), 1.0)
            lo[i] = -p[17] * health[i]
            hi[i] = p[16] * health[i]
    return count


_N_MOTION = N_THRUSTERS + 3  # effectiveness deficits (6) + body force bias X, Y, Z
def _band_allowance(band: float) -> float:
    """The least relative deficit the motion path declares under a plant-error band: the band
    plus 0.1 (0 without a band)."""
    return band + 0.1 if band > 0.0 else 0.0


_BASELINE_DELAY_S = 2.0  # a declaration rolls the healthy baselines back this far, s
_DECLARED_DRIFT = 0.05  # random walk of a declared degraded thruster's deficit, 1/sqrt(s)
_DECLARED_PRIOR_STD = 0.3  # its prior std right after the declaration
_KIND_Z = 2.576  # two-sided 99 % normal quantile: "failed" excluded before "degraded" is declared


@njit(cache=True)
def _motion_kernel(eta, nu, acc, e, e_prev, e_f, e_s, f_prev, ws, theta, pmat, minv_k, pv, q,
                   r, pcap, mst, vc, band):
    # pragma: no cover - compiled
    """Kalman update of theta = [d_i - 1 (6), b_N, b_E, b_Z] from one measured acceleration
    (the slow estimator the baselines are learnt from). Writes the model's acceleration without
    thrust at the end of the step into ``ws[6]`` (and keeps the previous one in ``ws[7]``).

    Model: ``acc = 1/2 (f_k + f_k+1) + M^-1 (K diag(e_bar) (d - 1) + R^T b) + v`` (``b`` the
    unknown force, north and east in the NED frame, heave in the body frame) with
    ``f = nu_dot(eta, nu, K e)`` from the one dynamics function, ``e_bar`` the mean expected
    thrust over the step, ``v`` white noise of variance ``r``; random-walk parameters
    (variance ``q`` per step, not grown past ``pcap``); ``vc`` the estimated water velocity
    (NED, m/s; zeros: still water) in the relative-velocity terms. mst = [has_prev,
    holdoff_left_s].
    """
    n = theta.shape[0]
    tau = ws[0, :6]
    eta_dot = ws[1, :6]
    f_now = ws[2, :6]
    ebar = ws[3, :6]
    h = ws[4]
    ph = ws[5]
    free_now = ws[6, :6]
    free_prev = ws[7, :6]
    for j in range(6):
        free_prev[j] = free_now[j]
    for j in range(6):
        tau[j] = 0.0
    _dyn_row_water(eta, nu, tau, pv, vc, eta_dot, free_now)
    for j in range(6):
        acc_j = 0.0
        for i in range(6):
            acc_j += minv_k[j, i] * e[i]
        f_now[j] = free_now[j] + acc_j  # the dynamics are linear in the thrust
    if mst[0] == 1.0:
        for i in range(n):
            if pmat[i, i] < pcap[i]:
                pmat[i, i] += q[i]
        for i in range(6):
            ebar[i] = 0.5 * (e[i] + e_prev[i])
        cy = math.cos(eta[5])
        sy = math.sin(eta[5])
        for j in range(6):
            for i in range(6):
                h[i] = minv_k[j, i] * ebar[i]
            # the unknown force is constant in the NED frame (a current does not turn with the
            # vehicle): body force = Rz(psi)^T [X_n, Y_n] and Z; M^-1[j, m] = pv[j * 6 + m]
            h[6] = pv[j * 6] * cy - pv[j * 6 + 1] * sy
            h[7] = pv[j * 6] * sy + pv[j * 6 + 1] * cy
            h[8] = pv[j * 6 + 2]
            pred = 0.5 * (f_prev[j] + f_now[j])
            innov = acc[j] - pred
            for i in range(n):
                innov -= h[i] * theta[i]
            # the residual noise of the no-fault filter (_glr_update): the lag band and the
            # plant-error band are noise here too, or a start transient under a faster or
            # slower lag than the model's is learnt as a thrust-coefficient error
            s = r[j] + _model_error_variance(j, e_f, e_s, minv_k, theta, pred,
                                             0.5 * (free_now[j] + free_prev[j]), band)
            for a in range(n):
                acc_a = 0.0
                for b in range(n):
                    acc_a += pmat[a, b] * h[b]
                ph[a] = acc_a
                s += h[a] * acc_a
            for a in range(n):
                ka = ph[a] / s
                theta[a] += ka * innov
                for b in range(n):
                    pmat[a, b] -= ka * ph[b]
    for i in range(6):
        f_prev[i] = f_now[i]


@njit(cache=True)
def _model_error_variance(j, e_f, e_s, minv_k, eff_minus_1, pred, free, band):
    # pragma: no cover - compiled
    """Extra residual variance of degree of freedom ``j`` ((m/s^2)^2 or (rad/s^2)^2) for what
    the model does not know: half the spread of the thrusts the lag band predicts (``e_f``,
    ``e_s``) through column ``j`` of ``M^-1 K`` at effectiveness ``1 + eff_minus_1``, and
    ``band`` x (|predicted acceleration| + |acceleration without thrust|)."""
    lag_u = 0.0
    for i in range(e_f.shape[0]):
        lag_u += abs(minv_k[j, i] * (1.0 + eff_minus_1[i])) * abs(e_f[i] - e_s[i])
    band_u = band * (abs(pred) + abs(free))
    return band_u * band_u + 0.25 * lag_u * lag_u


@njit(cache=True)
def _glr_update(eta, acc, e, e_prev, e_f, e_s, ws, hv, xk, pk, qk, sig, ssum, isum, age, minv_k,
                pv, r, base, health, kind, band, dt, onset_every, mst):
    # pragma: no cover - compiled
    """One measured acceleration through the no-fault Kalman filter and the fault signatures.

    No-fault model: ``acc - pred = -sum_j g_j delta_j + H_b b + v``, ``pred`` the model's
    acceleration with the believed effectiveness ``eff = base x health`` (learnt baseline times
    declared health), ``g_j = M^-1 K_j eff_j e_bar_j``; states ``xk = [delta_1..6, b_N, b_E,
    b_Z]``: ``b`` the unknown force (north/east in the NED frame, heave in the body frame) as a
    random walk (a gust the controller answers is tracked, not fitted by a thrust deficit),
    ``delta_j`` of the declared degraded thrusters as slow random walks (their health is
    refined), those of healthy thrusters held at 0. Each degree of freedom's noise is
    ``r_j + u_j^2``: ``u_j`` the plant-error band (``band`` x the model's inertial and
    hydrodynamic terms) plus half the spread of the thrusts the lag band predicts (``e_f``,
    ``e_s``).

    Fault signatures (Willsky and Jones' generalised likelihood ratio): for each onset
    candidate ``c`` (one started every ``onset_every`` steps, the oldest replaced) and healthy
    thruster ``i``, a deficit ``delta_i`` from that onset adds ``Gamma delta_i`` to the
    innovations, ``Gamma = -g_i - h F`` with the filter's response ``F += k Gamma``
    (``sig[c, i]``); ``ssum[c, i] += Gamma nu / s`` and ``isum[c, i] += Gamma^2 / s``. Sets
    ``mst[0]`` (a previous step exists), ``mst[2]`` (steps since the last onset) and
    ``e_prev``.
    """
    if mst[0] != 1.0:
        mst[0] = 1.0
        for i in range(6):
            e_prev[i] = e[i]
        return
    n = xk.shape[0]
    nc = sig.shape[0]
    nt = sig.shape[1]
    for a in range(n):
        if qk[a] > 0.0:
            pk[a, a] += qk[a]
    mst[2] += 1.0
    if mst[2] >= onset_every:  # a new onset candidate replaces the oldest
        mst[2] = 0.0
        c_old = 0
        for c in range(nc):
            if age[c] > age[c_old]:
                c_old = c
        age[c_old] = 0.0
        for i in range(nt):
            ssum[c_old, i] = 0.0
            isum[c_old, i] = 0.0
            for a in range(n):
                sig[c_old, i, a] = 0.0
    h = hv[0]
    ph = hv[1]
    gain = hv[2]
    cy = math.cos(eta[5])
    sy = math.sin(eta[5])
    for j in range(6):
        free = 0.5 * (ws[6, j] + ws[7, j])  # the model without thrust (see _motion_kernel)
        pred = free
        lag_u = 0.0
        for i in range(nt):
            ebar = 0.5 * (e[i] + e_prev[i])
            g = minv_k[j, i] * base[i] * health[i]
            pred += g * ebar
            h[i] = -g * ebar
            lag_u += abs(g) * abs(e_f[i] - e_s[i])
        h[6] = pv[j * 6] * cy - pv[j * 6 + 1] * sy
        h[7] = pv[j * 6] * sy + pv[j * 6 + 1] * cy
        h[8] = pv[j * 6 + 2]
        band_u = band * (abs(pred) + abs(free))
        innov = acc[j] - pred
        for a in range(n):
            innov -= h[a] * xk[a]
        s = r[j] + band_u * band_u + 0.25 * lag_u * lag_u
        for a in range(n):
            acc_a = 0.0
            for b in range(n):
                acc_a += pk[a, b] * h[b]
            ph[a] = acc_a
            s += h[a] * acc_a
        for a in range(n):
            gain[a] = ph[a] / s
        for c in range(nc):
            for i in range(nt):
                if kind[i] != 0:
                    continue
                gam = h[i]  # -g_i: the deficit's direct effect (h[i] = -g_i e_bar_i)
                for a in range(n):
                    gam -= h[a] * sig[c, i, a]
                ssum[c, i] += gam * innov / s
                isum[c, i] += gam * gam / s
                for a in range(n):
                    sig[c, i, a] += gain[a] * gam
        for a in range(n):
            xk[a] += gain[a] * innov
            for b in range(n):
                pk[a, b] -= gain[a] * ph[b]
    for c in range(nc):
        age[c] += dt
    for i in range(6):
        e_prev[i] = e[i]


@njit(cache=True)
def _glr_decide(sig, ssum, isum, age, xk, pk, e, kind, source, health, base, bn, bsd, theta,
                pmat, snap, ctimer, wtimer, glr, delta, lo, hi, dp, mst, new, wd):
    # pragma: no cover - compiled
    """Hypotheses and declarations of the motion path; returns the number of new ones.

    Per healthy thruster i: ``glr_i = max_c ssum^2 / isum`` over the onset candidates at least
    ``min_age`` old with a deficit ``delta_i = ssum / isum > 0`` (the generalised likelihood
    ratio of "thruster i lost delta_i of its thrust at that onset" against "no fault"). A
    candidate has ``glr_i >= h``, ``delta_i`` at least the allowance (``thr_rel`` against a
    learnt baseline, ``thr_abs`` before), lacks at least ``min_deficit_n`` of thrust and leads
    every other healthy thruster's ratio by ``h_iso`` (the innovations' direction, the columns
    of ``K``, names it); it is confirmed after ``confirm_s`` as the one candidate (none for
    ``holdoff_s`` after a declaration) and withdrawn (``wd = 2``) when it stops being one after
    half of that. A declaration clears the signatures, lets the filter refine the thruster's
    deficit and starts the Kalman estimate of its effectiveness at the declared health.
    Declared-degraded thrusters of this path are refined from that estimate, re-declared
    failed when it stays below ``fail_below`` for ``confirm_s``, and withdrawn (``wd = 1``)
    when their deficit stays below half the allowance for ``withdraw_s``.
    Baselines (the Kalman effectiveness of each healthy thruster) learn while none is suspect.

    dp = [thr_abs, h, confirm_s, dt, fail_below, holdoff_s, F_max_fwd, F_max_rev, thr_rel,
    n_learn, withdraw_s, h_iso, min_command_n, min_deficit_n, min_age, baseline_z]; mst =
    [has_prev, holdoff_left_s, steps_since_onset].
    """
    nt = kind.shape[0]
    nc = sig.shape[0]
    hmin = dp[1]
    confirm = dp[2]
    dt = dp[3]
    fail_below = dp[4]
    h_iso = dp[11]
    for i in range(nt):
        glr[i] = 0.0
        delta[i] = 0.0
        if kind[i] != 0:
            continue
        for c in range(nc):
            if age[c] < dp[14] - 1e-12 or isum[c, i] <= 0.0:
                continue
            d = ssum[c, i] / isum[c, i]
            g = ssum[c, i] * d
            if d > 0.0 and g > glr[i]:
                glr[i] = g
                delta[i] = d
    best = -1
    suspect = False
    for i in range(nt):
        new[i] = 0
        wd[i] = 0
        if kind[i] != 0:
            continue
        allowance = _allowance(i, bn, base, bsd, dp)
        if glr[i] >= 0.5 * hmin and delta[i] >= 0.5 * allowance:
            suspect = True
        if glr[i] < hmin or delta[i] < allowance or delta[i] * abs(e[i]) * base[i] < dp[13]:
            continue  # (a relative deficit of a lightly loaded thruster is a few newtons' noise)
        lead = True
        for j in range(nt):
            if j != i and kind[j] == 0 and glr[i] - glr[j] < h_iso:
                lead = False
        if lead:
            best = i
    # refine, re-declare failed or withdraw this path's degraded declarations
    count = 0
    for i in range(nt):
        d = 1.0 + theta[i]
        if kind[i] == 1 and source[i] == 2:
            thr = _allowance(i, bn, base, bsd, dp)
            if d / base[i] < fail_below:  # the refined estimate says failed
                ctimer[i] += dt
                if ctimer[i] >= confirm - 1e-12:
                    kind[i] = 2
                    health[i] = 0.0
                    lo[i] = 0.0
                    hi[i] = 0.0
                    new[i] = 1
                    ctimer[i] = 0.0
                    count += 1
                    continue
            else:
                ctimer[i] = 0.0
            health[i] = min(max(d / base[i], fail_below), 1.0)
            lo[i] = -dp[7] * health[i]
            hi[i] = dp[6] * health[i]
            if 1.0 - d / base[i] < 0.5 * thr:
                wtimer[i] += dt
            else:
                wtimer[i] = 0.0
            if wtimer[i] >= dp[10] - 1e-12:
                kind[i] = 0
                source[i] = 0
                health[i] = 1.0
                lo[i] = -dp[7]
                hi[i] = dp[6]
                wtimer[i] = 0.0
                wd[i] = 1
                _hold_deficit(xk, pk, i, 0.0)
    # baselines: the Kalman effectiveness of each healthy thruster (its random-walk force
    # follows the gusts the controller answers, so the closed loop does not bias it), frozen
    # while a thruster is suspect; a delay line of ``snap.shape[0]`` snapshots of the estimate
    # (one per onset step) is what a declaration rolls the healthy thrusters back to (a fresh
    # fault the estimate absorbed before it was suspected must not stay in their baselines)
    if not suspect:
        if mst[2] == 0.0:  # (an onset step began)
            ns = snap.shape[0]
            for k in range(ns - 1):
                for i in range(nt):
                    snap[k, i] = snap[k + 1, i]
            for i in range(nt):
                snap[ns - 1, i] = min(max(1.0 + theta[i], 0.3), 2.0)
        for i in range(nt):
            if kind[i] == 0:
                base[i] = min(max(1.0 + theta[i], 0.3), 2.0)
                if bsd[i] >= 0.0:
                    bsd[i] = math.sqrt(pmat[i, i])
                if abs(e[i]) >= dp[12]:
                    bn[i] += 1.0
    for i in range(nt):
        if kind[i] != 0:
            continue
        if i == best and mst[1] <= 0.0:
            ctimer[i] += dt
        else:
            if ctimer[i] >= 0.5 * confirm:
                wd[i] = 2  # a hypothesis that did not confirm
            ctimer[i] = 0.0
    if mst[1] > 0.0:
        mst[1] -= dt
        return count
    if best < 0 or ctimer[best] < confirm - 1e-12:
        return count
    i = best
    est = 1.0 - delta[i]
    # "degraded" only once the evidence excludes "failed" (the deficit's standard error is
    # delta / sqrt(glr)), or a second confirmation time later: a failure is declared while
    # its deficit estimate still rises, and a first "degraded" just above fail_below would
    # leave a dead thruster in the allocation until the refinement re-declares it
    if (est >= fail_below and est - _KIND_Z * delta[i] / math.sqrt(glr[i]) < fail_below
            and ctimer[i] < 2.0 * confirm - 1e-12):
        return count
    if est < fail_below:
        kind[i] = 2
        health[i] = 0.0
    else:
        kind[i] = 1
        health[i] = min(est, 1.0)
    source[i] = 2
    lo[i] = -dp[7] * health[i]
    hi[i] = dp[6] * health[i]
    new[i] = 1
    wtimer[i] = 0.0
    ctimer[i] = 0.0
    mst[1] = dp[5]
    return count + 1


@njit(cache=True)
def _allowance(i, bn, base, bsd, dp):
    # pragma: no cover - compiled
    """The least relative deficit thruster ``i`` must show to be declared: ``thr_rel`` once
    its baseline has ``n_learn`` excited samples (``bn``); before that ``baseline_z`` standard
    deviations of the learnt baseline (``bsd / base``: a baseline error is a deficit the
    motion shows from the start), within ``[thr_rel, thr_abs]``; ``thr_abs`` while the
    baseline relearns after a declaration (``bsd`` set to -1: the load moved)."""
    if bn[i] >= dp[9]:
        return dp[8]
    if bsd[i] < 0.0:
        return dp[0]
    return min(dp[0], max(dp[8], dp[15] * bsd[i] / base[i]))


@njit(cache=True)
def _hold_deficit(xk, pk, i, var):
    # pragma: no cover - compiled
    """Thruster ``i``'s deficit state of the no-fault filter: 0, with variance ``var`` (0: held
    at 0, a healthy thruster; > 0: refined, a declared degraded one)."""
    xk[i] = 0.0
    for a in range(xk.shape[0]):
        pk[i, a] = 0.0
        pk[a, i] = 0.0
    pk[i, i] = var


class FaultDetector:
    """Thruster fault detector and health estimator (see the module doc).

    Parameters
    ----------
    params : DetectorParams
    dt : float
        Update period, s (the control period; ``update`` is called once per step).
    n_thrusters : int
        Number of thrusters (6 for the BlueROV2).
    thrusters : ThrusterParams or None
        Known thruster model (lag time constant, limits); default T200.
    K : 6x6 array or None
        Known thruster configuration (motion estimator); default the paper's BlueROV2 K.
    model : BlueROV2Params or None
        Known vehicle model (motion estimator); default the nominal BlueROV2.
    """

    def __init__(
        self,
        params: DetectorParams,
        dt: float,
        n_thrusters: int = N_THRUSTERS,
        thrusters: ThrusterParams | None = None,
        *,
        K: ArrayLike | None = None,
        model: BlueROV2Params | None = None,
    ) -> None:
        if not isinstance(params, DetectorParams):
            raise TypeError(f"params must be a DetectorParams, got {params!r}")
        _finite_positive("FaultDetector", "dt", float(dt))
        if int(n_thrusters) != n_thrusters or n_thrusters != N_THRUSTERS:
            raise ValueError(
                f"FaultDetector.n_thrusters = {n_thrusters!r}: only {N_THRUSTERS} is supported"
            )
        self.params = params
        self.dt = float(dt)
        self.n_thrusters = int(n_thrusters)
        self.thrusters = thrusters or ThrusterParams()
        kf, kr = _rpm_coeffs(self.thrusters)
        self._p = np.array(
            [
                math.exp(-self.dt / self.thrusters.time_constant_s),
                1.0 - math.exp(-self.dt / params.window_s),
                1.0 - math.exp(-self.dt / params.bias_window_s),
                params.min_command_n,
                params.deficit_threshold,
                params.confirm_s,
                self.dt,
                params.fail_below,
                params.voltage_v,
                POWER_COEFF_FORWARD,
                POWER_COEFF_REVERSE,
                kf,
                kr,
                math.hypot(params.current_noise_a, 3.0 * params.current_bias_std_a),
                params.rpm_noise,
                params.max_ratio_noise,
                self.thrusters.max_forward_n,
                self.thrusters.max_reverse_n,
                math.exp(-self.dt / (self.thrusters.time_constant_s * (1 - params.lag_tolerance))),
                math.exp(-self.dt / (self.thrusters.time_constant_s * (1 + params.lag_tolerance))),
                params.withdraw_s,
            ]
        )
        kmat = np.ascontiguousarray(BLUEROV2_K if K is None else K, dtype=np.float64)
        if kmat.shape != (6, N_THRUSTERS) or not np.all(np.isfinite(kmat)):
            raise ValueError(f"FaultDetector.K must be a finite 6x6 matrix, got {kmat.shape}")
        self._K = kmat
        self.model = model or BlueROV2Params()
        self._pv = self.model.packed
        self._minv_k = np.ascontiguousarray(self.model.mass_matrix_inv @ kmat)
        dof = params.effectiveness_drift**2 * self.dt
        self._q = np.array(
            [dof] * N_THRUSTERS
            + [params.disturbance_drift_n**2 * self.dt] * 2
            + [params.heave_drift_n**2 * self.dt]
        )
        self._r = np.array([params.accel_noise**2] * 3 + [params.angular_accel_noise**2] * 3)
        self._pcap = np.array([0.25] * N_THRUSTERS + [100.0, 100.0, 25.0])
        self._zeros = np.zeros(self.n_thrusters)
        self._new = np.zeros(self.n_thrusters, dtype=np.int64)
        self._new_m = np.zeros(self.n_thrusters, dtype=np.int64)
        self._wd = np.zeros(self.n_thrusters, dtype=np.int64)
        self._wd_m = np.zeros(self.n_thrusters, dtype=np.int64)
        self._level = np.zeros(6)
        self._vc = np.zeros(3)
        self._ws = np.zeros((8, _N_MOTION))
        self._onset_every = max(round(params.glr_onset_step_s / self.dt), 1)
        self._n_onsets = max(math.ceil(params.glr_window_s / params.glr_onset_step_s), 1)
        self._hv = np.zeros((3, _N_MOTION))
        # the no-fault filter's process noise: declared deficits (set when declared), force
        self._qk0 = np.array(
            [0.0] * N_THRUSTERS
            + [params.disturbance_drift_n**2 * self.dt] * 2
            + [params.heave_drift_n**2 * self.dt]
        )
        self._dp = np.array(
            [
                params.motion_deficit_threshold,
                params.glr_threshold,
                params.motion_confirm_s,
                self.dt,
                params.fail_below,
                params.motion_holdoff_s,
                self.thrusters.max_forward_n,
                self.thrusters.max_reverse_n,
                max(params.motion_relative_threshold, _band_allowance(params.plant_error_band)),
                params.baseline_learn_s / self.dt,
                params.withdraw_s,
                params.glr_isolation,
                params.min_command_n,
                params.motion_min_deficit_n,
                params.glr_min_age_s,
                params.baseline_z,
            ]
        )
        self._prior_std = params.effectiveness_prior_std
        self.reset()

    def reset(self) -> None:
        """Forget all declarations and filter states (all thrusters healthy)."""
        n = self.n_thrusters
        self._e = np.zeros(n)
        self._e_f = np.zeros(n)
        self._e_s = np.zeros(n)
        self._wtimer = np.zeros(n)
        self._wtimer_m = np.zeros(n)
        self._base = np.ones(n)
        self._bn = np.zeros(n)
        self._bsd = np.full(n, self._prior_std)
        self._withdrawals: list[Withdrawal] = []
        self._rho = np.ones(n)
        self._timer = np.zeros(n)
        self._sum = np.zeros(n)
        self._cnt = np.zeros(n)
        self._kind = np.zeros(n, dtype=np.int64)
        self._source = np.zeros(n, dtype=np.int64)
        self._health = np.ones(n)
        self._bias = np.zeros(n)
        self._lo, self._hi = self.thrusters.bounds(self._health)
        self._detections: list[Detection] = []
        # motion estimator
        self._theta = np.zeros(_N_MOTION)
        self._pmat = np.diag([self._prior_std**2] * n + [5.0**2, 5.0**2, 1.0**2])
        self._f_prev = np.zeros(6)
        self._e_prev = np.zeros(n)
        self._mtimer = np.zeros(n)
        self._mst = np.zeros(3)
        self._xk = np.zeros(_N_MOTION)
        self._pk = np.diag([0.0] * n + [5.0**2, 5.0**2, 1.0**2])
        self._qk = self._qk0.copy()
        self._sig = np.zeros((self._n_onsets, n, _N_MOTION))
        self._ssum = np.zeros((self._n_onsets, n))
        self._isum = np.zeros((self._n_onsets, n))
        # onset candidates start staggered (the oldest is replaced every onset step)
        self._age = -np.arange(self._n_onsets) * self.params.glr_onset_step_s
        self._glr = np.zeros(n)
        self._delta = np.zeros(n)
        self._snap = np.zeros((max(round(_BASELINE_DELAY_S / self.params.glr_onset_step_s), 1), n))
        self._ws[:] = 0.0

    def update(
        self,
        t: float,
        thrust_cmd: NDArray[np.float64],
        telemetry: Telemetry | None,
        *,
        nu: NDArray[np.float64] | None = None,
        nu_dot_meas: NDArray[np.float64] | None = None,
        eta: NDArray[np.float64] | None = None,
        water: NDArray[np.float64] | None = None,
    ) -> list[Detection]:
        """Process one step; returns the detections declared in it (usually none).

        Parameters
        ----------
        t : float
            Time of the measurements, s (end of the step the command was applied over).
        thrust_cmd : ndarray (6,)
            The allocator's command applied during the step, N.
        telemetry : Telemetry or None
            ESC telemetry sampled at ``t``; None for a vehicle whose ESCs report nothing (the
            stock Basic ESC): then only the motion path (``nu``, ``nu_dot_meas``) judges.
        nu : ndarray (6,), optional
            Measured body velocity at ``t`` [u, v, w, p, q, r] (m/s, rad/s; DVL + gyro).
        nu_dot_meas : ndarray (6,), optional
            Measured mean body acceleration over the step (e.g. the finite difference of the
            measured velocity), m/s^2 and rad/s^2. With ``nu`` it drives the motion estimator.
        eta : ndarray (6,), optional
            NED pose at ``t`` (roll and pitch: restoring forces; yaw: the water's and the
            unknown force's body components); default level.
        water : ndarray (3,), optional
            Estimated water velocity at the vehicle, NED, m/s (the navigation filter's): the
            motion model's damping and Coriolis terms use the relative velocity; default still
            water.
        """
        cmd = np.ascontiguousarray(thrust_cmd, dtype=np.float64)
        has_tel = telemetry is not None
        cur = (
            np.ascontiguousarray(telemetry.current_a, dtype=np.float64)
            if telemetry is not None
            else self._zeros
        )
        if cmd.shape != (self.n_thrusters,) or cur.shape != (self.n_thrusters,):
            raise ValueError(
                f"thrust_cmd and telemetry.current_a must have shape ({self.n_thrusters},), got "
                f"{cmd.shape} and {cur.shape}"
            )
        has_rpm = telemetry is not None and telemetry.rpm is not None
        rpm = (
            np.ascontiguousarray(telemetry.rpm, dtype=np.float64)
            if telemetry is not None and telemetry.rpm is not None
            else self._zeros
        )
        count = _detector_kernel(
            cmd, cur, rpm, has_tel, has_rpm, self._e, self._e_f, self._e_s, self._rho,
            self._timer, self._sum, self._cnt, self._kind, self._source, self._health,
            self._bias, self._wtimer, self._lo, self._hi, self._p, self._new, self._wd,
        )
        new = self._new
        wd = self._wd
        n_wd = int(wd.any())
        if count:
            self._after_declaration(self._new)
        if self.params.use_motion and nu is not None and nu_dot_meas is not None:
            nu_a = np.ascontiguousarray(nu, dtype=np.float64)
            acc = np.ascontiguousarray(nu_dot_meas, dtype=np.float64)
            eta_a = self._level if eta is None else np.ascontiguousarray(eta, dtype=np.float64)
            if (nu_a.shape != (6,) or acc.shape != (6,) or eta_a.shape != (6,)
                    or (water is not None and np.shape(water) != (3,))):
                raise ValueError(
                    f"nu, nu_dot_meas and eta must have shape (6,) and water (3,), got "
                    f"{nu_a.shape}, {acc.shape}, {eta_a.shape} and {np.shape(water)}"
                )
            _motion_kernel(
                eta_a, nu_a, acc, self._e, self._e_prev, self._e_f, self._e_s, self._f_prev,
                self._ws, self._theta, self._pmat, self._minv_k, self._pv, self._q, self._r,
                self._pcap, self._mst,
                self._vc if water is None else np.ascontiguousarray(water, dtype=np.float64),
                0.0,
            )
            _glr_update(
                eta_a, acc, self._e, self._e_prev, self._e_f, self._e_s, self._ws, self._hv,
                self._xk, self._pk, self._qk, self._sig, self._ssum, self._isum, self._age,
                self._minv_k, self._pv, self._r, self._base, self._health, self._kind,
                self.params.plant_error_band, self.dt, self._onset_every, self._mst,
            )
            cm = _glr_decide(
                self._sig, self._ssum, self._isum, self._age, self._xk, self._pk, self._e,
                self._kind, self._source, self._health, self._base, self._bn, self._bsd,
                self._theta,
                self._pmat, self._snap, self._mtimer, self._wtimer_m, self._glr, self._delta,
                self._lo, self._hi, self._dp, self._mst, self._new_m, self._wd_m,
            )
            if cm:
                new = new | self._new_m
                count += cm
                self._after_declaration(self._new_m)
            if self._wd_m.any():
                wd = np.where(wd > 0, wd, self._wd_m)
                n_wd = 1
        if n_wd:
            self._record_withdrawals(t, wd)
        if count == 0:
            return []
        out = []
        for i in np.flatnonzero(new):
            k = int(self._kind[i])
            out.append(
                Detection(
                    t=float(t),
                    thruster=int(i) + 1,
                    health_estimate=float(self._health[i]),
                    kind=_KIND_NAMES[k],  # type: ignore[arg-type]
                    source="motion" if self._source[i] == 2 else "telemetry",
                )
            )
        self._detections.extend(out)
        return out

    def _after_declaration(self, declared: NDArray[np.int64]) -> None:
        """A declaration (either path) changed the believed effectiveness: the fault
        signatures start afresh after ``motion_holdoff_s``; the Kalman effectiveness of each
        thruster just ``declared`` (6,) restarts at its declared health and those of the
        healthy ones roll back ``_BASELINE_DELAY_S`` (a fresh fault it absorbed before it was
        suspected); the no-fault filter refines the
        deficit of each declared degraded thruster (a random walk from 0), and the load moves to
        the other thrusters: their baselines are trusted again only after ``baseline_learn_s``
        of new samples (the absolute allowance until then)."""
        self._mst[1] = self.params.motion_holdoff_s
        n = self.n_thrusters
        for i in range(n):
            if declared[i]:  # the Kalman effectiveness restarts at the
                self._theta[i] = self._base[i] * self._health[i] - 1.0  # declared health
                self._pmat[i, :] = 0.0
                self._pmat[:, i] = 0.0
                self._pmat[i, i] = _DECLARED_PRIOR_STD**2
            elif self._kind[i] == 0 and self._snap[0, i] > 0.0:  # rolled back
                self._theta[i] = self._snap[0, i] - 1.0
                self._base[i] = self._snap[0, i]
        self._sig[:] = 0.0
        self._ssum[:] = 0.0
        self._isum[:] = 0.0
        for i in range(n):
            refine = self._kind[i] == 1
            if refine and self._qk[i] == 0.0:
                _hold_deficit(self._xk, self._pk, i, _DECLARED_PRIOR_STD**2)
            elif not refine:
                _hold_deficit(self._xk, self._pk, i, 0.0)
            self._qk[i] = _DECLARED_DRIFT**2 * self.dt if refine else 0.0
        self._bn[self._kind == 0] = 0.0
        self._bsd[self._kind == 0] = -1.0  # relearning: the absolute allowance until learnt

    def _record_withdrawals(self, t: float, wd: NDArray[np.int64]) -> None:
        """Append a :class:`Withdrawal` per nonzero entry of ``wd`` (1: a degraded declaration,
        2: a hypothesis)."""
        for i in np.flatnonzero(wd):
            self._withdrawals.append(
                Withdrawal(
                    t=float(t),
                    thruster=int(i) + 1,
                    what="declaration" if wd[i] == 1 else "hypothesis",
                )
            )

    @property
    def withdrawals(self) -> tuple[Withdrawal, ...]:
        """Hypotheses that did not confirm (those that had lasted half of the confirmation time)
        and degraded declarations taken back, since the last :meth:`reset`, in order."""
        return tuple(self._withdrawals)

    @property
    def effectiveness_baseline(self) -> NDArray[np.float64]:
        """Learnt healthy effectiveness per thruster (6,) of the motion path (1 until learnt):
        the thrust-per-rpm^2 error against the nominal T200 map."""
        return self._base.copy()

    @property
    def baseline_learnt(self) -> NDArray[np.bool_]:
        """Per thruster (6,): whether the motion path trusts its learnt baseline yet."""
        return self._bn >= self._dp[9]

    @property
    def motion_allowance(self) -> NDArray[np.float64]:
        """Per thruster (6,): the least relative deficit the motion path declares now (see
        ``baseline_z``, ``motion_relative_threshold``, ``motion_deficit_threshold``)."""
        return np.array([_allowance(i, self._bn, self._base, self._bsd, self._dp)
                         for i in range(self.n_thrusters)])

    @property
    def motion_effectiveness(self) -> NDArray[np.float64]:
        """Motion-based effectiveness estimate per thruster (6,) (1 until it has data)."""
        return 1.0 + self._theta[: self.n_thrusters]

    @property
    def motion_effectiveness_std(self) -> NDArray[np.float64]:
        """Standard deviation of :attr:`motion_effectiveness` (6,)."""
        return np.sqrt(np.diag(self._pmat)[: self.n_thrusters])

    @property
    def motion_deficit(self) -> NDArray[np.float64]:
        """Per thruster (6,): the motion path's estimated relative thrust deficit ``delta``
        (against the believed effectiveness) of the single-fault hypothesis with the largest
        likelihood ratio (0 for declared thrusters)."""
        return self._delta.copy()

    @property
    def motion_likelihood_ratio(self) -> NDArray[np.float64]:
        """Per thruster (6,): the generalised likelihood ratio statistic (chi^2 units) of its
        single-fault hypothesis against no fault, the best over the onset candidates."""
        return self._glr.copy()

    @property
    def disturbance_estimate(self) -> NDArray[np.float64]:
        """Estimated unknown body force [X, Y, Z] (3,), N."""
        return self._theta[self.n_thrusters :].copy()

    @property
    def health(self) -> NDArray[np.float64]:
        """Current health estimate (6,): 1 healthy, 0 failed (what the allocator uses)."""
        return self._health.copy()

    @property
    def detections(self) -> tuple[Detection, ...]:
        """All detections since the last :meth:`reset`, in order."""
        return tuple(self._detections)

    @property
    def expected_thrust(self) -> NDArray[np.float64]:
        """The detector's model of the current thrust (6,), N."""
        return self._e.copy()

    @property
    def effectiveness(self) -> NDArray[np.float64]:
        """Filtered delivered / expected thrust ratio per thruster (6,)."""
        return self._rho.copy()

    @property
    def current_bias(self) -> NDArray[np.float64]:
        """Learnt current offset per ESC (6,), A."""
        return self._bias.copy()
