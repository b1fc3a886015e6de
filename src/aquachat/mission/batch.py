"""Batched fleet stepping of the mission executor (issue 14, item 4): every vehicle in one call.

In ideal conditions the executor's per-step work per vehicle was Python: the reference sample
(``TrackingTask.reference``, a trajectory object's ``sample``), the PID and allocator kernels
behind ``TrackingTask.command_into``, and the ESC telemetry sample plus the fault-detector update.
This module does them for all vehicles in two compiled calls per control step:

* :class:`BatchedControl` -- :func:`control_step`: per unparked vehicle the reference of its
  trajectory (compiled from the trajectory objects by :func:`encode_trajectory` when a task gets a
  new one), the cascaded PID (:func:`aquachat.vehicle.kernels.pid_kernel`), the allocation
  (:func:`aquachat.vehicle.allocation._kernel`, the exact bounded least squares) and the achieved
  force (:func:`aquachat.vehicle.sim._achieved`), the ESC scaling of degraded thrusters.
* :class:`BatchedDetection` -- :func:`detection_step`: per active vehicle the ESC telemetry
  (:func:`aquachat.mission.telemetry._telemetry_kernel`, the noise drawn for all vehicles at
  once from the same generator: the same numbers in the same order) and the detector update
  (:func:`aquachat.mission.detection._detector_kernel`). A vehicle whose update declares or
  withdraws something (rare) gets its detector state back and is updated again by the
  detector's own :meth:`FaultDetector.update` in Python, which records it.

One implementation of each law: the batch calls the very kernels the per-vehicle path calls, on
the same state (the tasks' integrators, saturation flags, references and the detectors' filter
states become rows of the batch's arrays; both paths read and write them). The one new piece of
arithmetic is the reference sampler, a compiled twin of the trajectory classes' ``sample``
(:class:`~aquachat.guidance.trajectory.HoldTrajectory`,
:class:`~aquachat.guidance.trajectory.SequenceTrajectory`,
:class:`~aquachat.guidance.timing.TrapezoidalPolylineTrajectory`,
:class:`~aquachat.guidance.helix.HelixTrajectory`,
:class:`~aquachat.mission.sequencing.TurnInPlace`), operation for operation the same, so the
references are bit for bit those of the objects (``tests/mission/test_batch.py``); any other
trajectory is sampled by its object in Python. Vehicles with tilt-safe allocation or other
allocator tables are stepped by ``TrackingTask.command_into``.

numba's cache (``cache=True``) is keyed by the source of the function it compiles, not by the
functions it calls; the batch kernels are therefore built by a factory whose closure holds a
hash of the sources they call (:data:`DEPENDENCY_STAMP`), so an edit of a callee compiles them
afresh instead of loading stale machine code.
"""

from __future__ import annotations

import hashlib
import importlib.util
import math
from collections.abc import Sequence
from operator import attrgetter, is_not
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from aquachat.guidance.helix import HelixTrajectory
from aquachat.guidance.timing import TrapezoidalPolylineTrajectory
from aquachat.guidance.trajectory import HoldTrajectory, SequenceTrajectory
from aquachat.mission.detection import _detector_kernel
from aquachat.mission.separation import _separation_kernel
from aquachat.mission.sequencing import TurnInPlace
from aquachat.mission.telemetry import Telemetry, _telemetry_kernel
from aquachat.vehicle.allocation import _kernel_into as _allocation_kernel
from aquachat.vehicle.kernels import pid_kernel, rk4_batch
from aquachat.vehicle.sim import TrackingTask, _achieved, _ref_to_ned
from aquachat.vehicle.thruster_config import N_THRUSTERS
from aquachat.vehicle.thrusters import POWER_COEFF_FORWARD, POWER_COEFF_REVERSE

__all__ = [
    "DEPENDENCY_STAMP",
    "DETECTOR_STATE",
    "PART_HELIX",
    "PART_HOLD",
    "PART_TRAPEZOID",
    "PART_TURN",
    "BatchedControl",
    "BatchedDetection",
    "add_thruster_power",
    "control_step",
    "detection_step",
    "encode_trajectory",
    "fleet_steps",
    "sample_encoded",
]

PART_HOLD, PART_TURN, PART_HELIX, PART_TRAPEZOID = 0, 1, 2, 3
"""Codes of the trajectory parts :func:`encode_trajectory` compiles."""

DETECTOR_STATE: tuple[str, ...] = (
    "_e", "_e_f", "_e_s", "_rho", "_timer", "_sum", "_cnt", "_health", "_bias", "_wtimer",
    "_lo", "_hi",
)
"""The float state arrays (6,) of a :class:`~aquachat.mission.detection.FaultDetector` that
its ``_detector_kernel`` updates (with the int arrays ``_kind``, ``_source``), in kernel order."""

_DETECTOR_INT_STATE: tuple[str, ...] = ("_kind", "_source")

_NOISE_BLOCK = 1 << 15
"""Telemetry normals drawn ahead at a time (:meth:`BatchedDetection.noise`)."""

# TrackingTask's own fields behind its ``trajectory`` and ``trajectory_start`` properties (read
# for every vehicle at every batched step: attribute reads, not property calls)
_TRAJECTORY_OF = attrgetter("_trajectory")
_ALLOCATOR_OF = attrgetter("allocator")
_START_OF = attrgetter("_t_offset")

_SOURCES = (
    "aquachat.vehicle.kernels",
    "aquachat.vehicle.allocation",
    "aquachat.vehicle.sim",
    "aquachat.mission.detection",
    "aquachat.mission.telemetry",
    "aquachat.mission.separation",
    "aquachat.vehicle.thrusters",
)


def _dependency_stamp(modules: Sequence[str] = _SOURCES) -> int:
    """A hash (int, 60 bits) of the source files of ``modules`` (0 for one that has none)."""
    h = hashlib.sha256()
    for name in modules:
        spec = importlib.util.find_spec(name)
        origin = None if spec is None else spec.origin
        if origin is not None and origin.endswith(".py") and Path(origin).is_file():
            h.update(Path(origin).read_bytes())
    return int(h.hexdigest()[:15], 16)


DEPENDENCY_STAMP: int = _dependency_stamp()
"""Hash of the sources of the kernels the batch calls; part of the batch kernels' cache key."""


# ---------------------------------------------------------------------- trajectory programs
def _encode_part(part: Any) -> list[float] | None:
    """One trajectory part as floats (layouts in :func:`_sample_part`); None: not compiled."""
    kind = type(part)
    if kind is HoldTrajectory:
        return [PART_HOLD, *map(float, part.position), float(part.yaw)]
    if kind is TurnInPlace:
        return [PART_TURN, *map(float, part._p), part._y0, part._d, part.duration]
    if kind is HelixTrajectory:
        return [PART_HELIX, float(part.center[0]), float(part.center[1]), float(part.radius),
                float(part.theta0), part.omega, part._z0, part.vertical_speed, part.duration]
    if kind is TrapezoidalPolylineTrajectory:
        prof = part.profile
        nseg = len(part._seg_len)
        seg_yaw = np.asarray(part._seg_yaw, dtype=float)
        final = part.final_yaw
        head = [PART_TRAPEZOID, nseg, len(seg_yaw), 0.0 if final is None else 1.0,
                0.0 if final is None else float(final), float(part._y0), prof.accel,
                prof.t_accel, prof.peak_speed, prof.duration, prof.length, prof.t_decel_start,
                *map(float, part._start)]
        if nseg == 0:
            return head
        return head + [*np.asarray(part._pts, float).ravel(), *np.asarray(part._seg).ravel(),
                       *part._seg_len, *part._cum, *seg_yaw]
    return None


def encode_trajectory(traj: Any) -> NDArray[np.float64] | None:
    """A trajectory as the flat program :func:`sample_encoded` samples, or None when some part
    is of a type not compiled here (it is then sampled by its object).

    Layout: ``[P, starts (P + 1), part offsets (P), parts...]``; a trajectory that is not a
    :class:`SequenceTrajectory` is one part starting at 0 (``t - 0.0`` is ``t``).
    """
    if type(traj) is SequenceTrajectory:
        parts = traj.parts
        starts = traj.start_times
    else:
        parts = (traj,)
        starts = np.array([0.0, float(traj.duration)])
    encoded = [_encode_part(p) for p in parts]
    if any(e is None for e in encoded):
        return None
    n = len(parts)
    head = 1 + (n + 1) + n
    out = [float(n), *map(float, starts)]
    offset = head
    offsets = []
    for e in encoded:
        assert e is not None
        offsets.append(float(offset))
        offset += len(e)
    out += offsets
    for e in encoded:
        assert e is not None
        out += [float(v) for v in e]
    return np.asarray(out, dtype=np.float64)


@njit(cache=True, inline="always")
def _wrap(a):  # pragma: no cover - compiled
    """Angle wrapped to [-pi, pi) (rad), as :func:`aquachat.guidance.timing.wrap_angle`."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def _sample_trapezoid(prog, o, t, pos, vel):  # pragma: no cover - compiled
    """:meth:`TrapezoidalPolylineTrajectory.sample` of the part at ``prog[o]``: writes
    ``pos``, ``vel`` (m, m/s); returns (yaw, yaw rate) in rad, rad/s.

    Part layout: kind, nseg, n_yaw, has_final, final_yaw, y0, accel, t_accel, peak_speed,
    duration, length, t_decel_start, start (3), points (3 (nseg + 1)), segments (3 nseg),
    segment lengths (nseg), cumulative lengths (nseg + 1), segment yaws (n_yaw)."""
    nseg = int(prog[o + 1])
    n_yaw = int(prog[o + 2])
    has_final = prog[o + 3] != 0.0
    final = prog[o + 4]
    if nseg == 0:
        for k in range(3):
            pos[k] = prog[o + 12 + k]
            vel[k] = 0.0
        return _wrap(final if has_final else prog[o + 5]), 0.0
    a = prog[o + 6]
    ta = prog[o + 7]
    vp = prog[o + 8]
    dur = prog[o + 9]
    length = prog[o + 10]
    t_dec0 = prog[o + 11]
    # SpeedProfile.__call__
    if t <= 0.0:
        s, v = 0.0, 0.0
    elif t >= dur:
        s, v = length, 0.0
    elif t < ta:
        s, v = 0.5 * a * t * t, a * t
    else:
        d_accel = 0.5 * a * ta * ta
        if t < t_dec0:
            s, v = d_accel + vp * (t - ta), vp
        else:
            tr = dur - t
            s, v = length - 0.5 * a * tr * tr, a * tr
    p_pts = o + 15
    p_seg = p_pts + 3 * (nseg + 1)
    p_len = p_seg + 3 * nseg
    p_cum = p_len + nseg
    p_yaw = p_cum + nseg + 1
    count = 0  # searchsorted(cum, s, side="right")
    for j in range(nseg + 1):
        if prog[p_cum + j] <= s:
            count += 1
        else:
            break
    i = min(max(count - 1, 0), nseg - 1)
    seg_len = prog[p_len + i]
    along = s - prog[p_cum + i]
    for k in range(3):
        u = prog[p_seg + 3 * i + k] / seg_len
        pos[k] = prog[p_pts + 3 * i + k] + along * u
        vel[k] = v * u
    yaw = prog[p_yaw + min(i, n_yaw - 1)]
    rate = 0.0
    if has_final:
        if t >= dur:
            for k in range(3):
                vel[k] = 0.0
            return _wrap(final), 0.0
        if t > t_dec0 and ta > 0.0:
            x = (t - t_dec0) / ta
            wgt = x * x * (3.0 - 2.0 * x)
            dwgt = 6.0 * x * (1.0 - x) / ta
            delta = _wrap(final - yaw)
            yaw = yaw + wgt * delta
            rate = dwgt * delta
    return _wrap(yaw), rate


@njit(cache=True)
def _sample_part(prog, o, t, pos, vel):  # pragma: no cover - compiled
    """The part at ``prog[o]`` at its own time ``t`` (s): writes ``pos`` (m), ``vel`` (m/s)
    (scenario frame); returns (yaw, yaw rate) in rad, rad/s.

    Layouts after the kind: hold: position (3), yaw; turn in place: position (3), yaw0, the
    wrapped turn, duration; helix: centre (2), radius, theta0, omega, z0, vertical speed,
    duration; trapezoid: :func:`_sample_trapezoid`."""
    kind = int(prog[o])
    if kind == PART_HOLD:
        for k in range(3):
            pos[k] = prog[o + 1 + k]
            vel[k] = 0.0
        return prog[o + 4], 0.0
    if kind == PART_TURN:
        y0 = prog[o + 4]
        d = prog[o + 5]
        dur = prog[o + 6]
        x = min(max(t / dur, 0.0), 1.0) if dur > 0 else 1.0
        w = x * x * (3.0 - 2.0 * x)
        rate = 6.0 * x * (1.0 - x) / dur * d if 0.0 < x < 1.0 else 0.0
        for k in range(3):
            pos[k] = prog[o + 1 + k]
            vel[k] = 0.0
        return (y0 + w * d + math.pi) % (2.0 * math.pi) - math.pi, rate
    if kind == PART_HELIX:
        dur = prog[o + 8]
        inside = 0.0 <= t <= dur
        tc = min(max(t, 0.0), dur)
        w = prog[o + 5]
        th = prog[o + 4] + w * tc
        c = math.cos(th)
        s = math.sin(th)
        vz = prog[o + 7]
        rad = prog[o + 3]
        pos[0] = prog[o + 1] + rad * c
        pos[1] = prog[o + 2] + rad * s
        pos[2] = prog[o + 6] + vz * tc
        yaw = math.atan2(-s, -c)
        if inside:
            vel[0] = -rad * w * s
            vel[1] = rad * w * c
            vel[2] = vz
            return yaw, w
        for k in range(3):
            vel[k] = 0.0
        return yaw, 0.0
    return _sample_trapezoid(prog, o, t, pos, vel)


@njit(cache=True)
def sample_encoded(prog, t, pos, vel):  # pragma: no cover - compiled
    """Sample an :func:`encode_trajectory` program at ``t`` (s, its own time), as
    :meth:`SequenceTrajectory.sample`: writes ``pos`` (3,), m, and ``vel`` (3,), m/s (scenario
    frame); returns (yaw, yaw rate), rad and rad/s."""
    n = int(prog[0])
    count = 0  # searchsorted(starts, t, side="right")
    for j in range(n + 1):
        if prog[1 + j] <= t:
            count += 1
        else:
            break
    k = min(max(count - 1, 0), n - 1)
    return _sample_part(prog, int(prog[2 + n + k]), t - prog[1 + k], pos, vel)


# ---------------------------------------------------------------------- the batch kernels
MODE_PARKED, MODE_COMPILED, MODE_PYTHON_REF, MODE_PYTHON = 0, 1, 2, 3
"""Per vehicle in :func:`control_step`: parked (no command), reference compiled, reference
sampled in Python beforehand, stepped entirely in Python (skipped here)."""

(STAGE_START, STAGE_DETECTED, STAGE_SEPARATED, STAGE_ADVANCE, STAGE_CONTROL,
 STAGE_RECORD) = range(6)
"""Where :func:`fleet_steps` stopped in the executor's step: before it (nothing of it done),
after a detection that needs Python, after a separation crossing, before the plant step (which
diverged and was undone), at a failed allocation, after the control of a recorded step."""


@njit(cache=True)
def add_thruster_power(thrust, acc):  # pragma: no cover - compiled
    """acc[i] += electrical power of ROV i's thrusters, W (the T200 fit of
    :func:`aquachat.vehicle.thrusters.thruster_power`, its coefficients)."""
    for i in range(thrust.shape[0]):
        p = 0.0
        for j in range(thrust.shape[1]):
            f = thrust[i, j]
            if f >= 0.0:
                p += POWER_COEFF_FORWARD * f**1.5
            else:
                p += POWER_COEFF_REVERSE * (-f) ** 1.5
        acc[i] += p


def _make_control_all(stamp: int) -> Any:
    @njit(cache=True)
    def control_all(t, dt, mode, eta, nu, progs, offsets, ref, integ, sat, gains, pv, vc,
                    amat, sw, lo, hi, tables, nulls, kdim, kmat, scale, degraded, cmd, dem,
                    ach, work):  # pragma: no cover - compiled
        """One control step of every vehicle (layouts in :class:`BatchedControl`; ``work``
        its :attr:`~BatchedControl.work` buffers: nothing allocated per step); returns the
        index of a vehicle whose allocation failed (its status in ``ach[i, 0]``), else -1."""
        if stamp == -1:
            return -2
        n = eta.shape[0]
        x, rows, p, flags, pos, vel = work
        max_iter = 60 + 10 * lo.shape[1]
        for i in range(n):
            m = mode[i]
            if m == MODE_PYTHON:
                continue
            if m == MODE_PARKED:
                for j in range(6):
                    cmd[i, j] = 0.0
                    dem[i, j] = 0.0
                    ach[i, j] = 0.0
                continue
            if m == MODE_COMPILED:
                yaw, rate = sample_encoded(progs[i], t - offsets[i], pos, vel)
                _ref_to_ned(pos, vel, yaw, rate, ref[i])
            pid_kernel(eta[i], nu[i], ref[i], integ[i], gains[i], pv[i], vc[i], dt, sat[i],
                       dem[i])
            status, _ = _allocation_kernel(amat[i], sw[i], dem[i], lo[i], hi[i], tables[i],
                                           nulls[i, :, :kdim[i]], max_iter, x, rows, p, flags)
            if status != 0:
                ach[i, 0] = status
                return i
            for j in range(6):
                cmd[i, j] = x[j]
            _achieved(kmat[i], x, dem[i], ach[i], sat[i])
            if degraded:
                for j in range(6):
                    cmd[i, j] *= scale[i, j]
        return -1

    return control_all


def _make_detect_all(stamp: int) -> Any:
    @njit(cache=True)
    def detect_all(lanes, thrust, prev_cmd, true_health, noise, pk, reads_command, report_rpm,
                   fstate, istate, params, new, wd, cur, rpm, zeros, snap_f, snap_i,
                   flags):  # pragma: no cover - compiled
        """Telemetry and detector update of each active vehicle ``lanes[a]`` (noise row ``a``);
        a vehicle whose update declares or withdraws anything gets its state back and
        ``flags[a] = 1``; returns the number flagged."""
        if stamp == -1:
            return -1
        flagged = 0
        for a in range(lanes.shape[0]):
            i = lanes[a]
            _telemetry_kernel(thrust[i], true_health[i], reads_command, noise[a], pk, cur[a],
                              rpm[a])
            f = fstate[i]
            s = istate[i]
            for q in range(f.shape[0]):
                for j in range(f.shape[1]):
                    snap_f[q, j] = f[q, j]
            for q in range(s.shape[0]):
                for j in range(s.shape[1]):
                    snap_i[q, j] = s[q, j]
            count = _detector_kernel(
                prev_cmd[i], cur[a], rpm[a] if report_rpm else zeros, True, report_rpm,
                f[0], f[1], f[2], f[3], f[4], f[5], f[6], s[0], s[1], f[7], f[8], f[9], f[10],
                f[11], params[i], new[i], wd[i])
            any_wd = False
            for j in range(wd.shape[1]):
                if wd[i, j] != 0:
                    any_wd = True
            if count > 0 or any_wd:
                for q in range(f.shape[0]):
                    for j in range(f.shape[1]):
                        f[q, j] = snap_f[q, j]
                for q in range(s.shape[0]):
                    for j in range(s.shape[1]):
                        s[q, j] = snap_i[q, j]
                flags[a] = 1
                flagged += 1
            else:
                flags[a] = 0
        return flagged

    return detect_all


_control_all = _make_control_all(DEPENDENCY_STAMP)
_detect_all = _make_detect_all(DEPENDENCY_STAMP)


def _make_control_step(stamp: int) -> Any:
    @njit(cache=True)
    def control_step(t, dt, mode, eta, nu, progs, offsets, ref, integ, sat, gains, pv, vc,
                     amat, sw, lo, hi, tables, nulls, kdim, kmat, scale, degraded, cmd, dem,
                     ach, work):  # pragma: no cover - compiled
        """One control step of every vehicle: :func:`_control_all` (the executor's step)."""
        if stamp == -1:
            return -2
        return _control_all(t, dt, mode, eta, nu, progs, offsets, ref, integ, sat, gains, pv,
                            vc, amat, sw, lo, hi, tables, nulls, kdim, kmat, scale, degraded,
                            cmd, dem, ach, work)

    return control_step


def _make_detection_step(stamp: int) -> Any:
    @njit(cache=True)
    def detection_step(lanes, thrust, prev_cmd, true_health, noise, pk, reads_command,
                       report_rpm, fstate, istate, params, new, wd, cur, rpm, zeros, snap_f,
                       snap_i, flags):  # pragma: no cover - compiled
        """Telemetry and detector update of every active vehicle: :func:`_detect_all`."""
        if stamp == -1:
            return -1
        return _detect_all(lanes, thrust, prev_cmd, true_health, noise, pk, reads_command,
                           report_rpm, fstate, istate, params, new, wd, cur, rpm, zeros,
                           snap_f, snap_i, flags)

    return detection_step


def _make_fleet_steps(stamp: int) -> Any:
    @njit(cache=True)
    def fleet_steps(k0, k_stop, resume, rec_every, dt, time, control, detection, detect, noise,
                    separation, plant, efficiency, degraded_true, parked_idx, park_eta,
                    power_acc, backup):  # pragma: no cover - compiled
        """The executor's steps ``k0 .. k_stop - 1`` with no Python event: per step detection
        (noise ``noise[k - k0 - resume]``), separation check, control, plant step (``prev_cmd =
        cmd``, degraded propellers, RK4, parked ROVs held, thruster power summed), as
        :meth:`aquachat.mission.executor._Executor.run` does them; ``resume``: step ``k0``
        begins at its plant step (Python recorded it). Stops where Python must act (a
        ``STAGE_*`` code): after the control of a step ``k % rec_every == 0``, or early.
        Returns ``(k, stage, plant time (s), vehicle whose allocation failed or -1)``."""
        if stamp == -1:
            return k0, -1, time, -1
        (mode, eta, nu, progs, offsets, ref, integ, sat, gains, pv, vc, amat, sw, lo, hi,
         tables, nulls, kdim, kmat, scale, degraded, cmd, dem, ach, work) = control
        (lanes, thrust, prev_cmd, true_health, pk, reads_command, report_rpm, fstate, istate,
         params, new, wd, cur, rpm, zeros, snap_f, snap_i, flags) = detection
        pairs, limit, sep_state = separation
        (tau_d, water, kplant, tconst, ppv, pdt, nsub, vmax, wmax, status, plo, phi) = plant
        n = eta.shape[0]
        base = k0 + 1 if resume else k0
        for k in range(k0, k_stop):
            t = k * dt
            if k >= base:
                if detect:
                    if _detect_all(lanes, thrust, prev_cmd, true_health, noise[k - base], pk,
                                   reads_command, report_rpm, fstate, istate, params, new, wd,
                                   cur, rpm, zeros, snap_f, snap_i, flags) > 0:
                        return k, STAGE_DETECTED, time, -1
                if _separation_kernel(eta, pairs, limit, t, sep_state):
                    return k, STAGE_SEPARATED, time, -1
                bad = _control_all(t, dt, mode, eta, nu, progs, offsets, ref, integ, sat, gains,
                                   pv, vc, amat, sw, lo, hi, tables, nulls, kdim, kmat, scale,
                                   degraded, cmd, dem, ach, work)
                if bad >= 0:
                    return k, STAGE_CONTROL, time, bad
                if k % rec_every == 0:
                    return k, STAGE_RECORD, time, -1
            for i in range(n):
                for j in range(6):
                    backup[i, 0, j] = eta[i, j]
                    backup[i, 1, j] = nu[i, j]
                    backup[i, 2, j] = thrust[i, j]
                    backup[i, 3, j] = cmd[i, j]
                    if detect:
                        prev_cmd[i, j] = cmd[i, j]
                    if degraded_true:
                        cmd[i, j] *= efficiency[i, j]
            if rk4_batch(eta, nu, thrust, cmd, tau_d, water, kplant, tconst, ppv, pdt, nsub,
                         vmax, wmax, status, plo, phi):
                for i in range(n):  # undone: Physics.step runs it again and raises
                    for j in range(6):
                        eta[i, j] = backup[i, 0, j]
                        nu[i, j] = backup[i, 1, j]
                        thrust[i, j] = backup[i, 2, j]
                        cmd[i, j] = backup[i, 3, j]
                return k, STAGE_ADVANCE, time, -1
            time += pdt
            for i in parked_idx:
                for j in range(6):
                    eta[i, j] = park_eta[i, j]
                    nu[i, j] = 0.0
                    thrust[i, j] = 0.0
            add_thruster_power(thrust, power_acc)
        return k_stop, STAGE_START, time, -1

    return fleet_steps


control_step = _make_control_step(DEPENDENCY_STAMP)
detection_step = _make_detection_step(DEPENDENCY_STAMP)
fleet_steps = _make_fleet_steps(DEPENDENCY_STAMP)


# ---------------------------------------------------------------------- the batch state
class BatchedControl:
    """The control state of every vehicle as rows of arrays, and :func:`control_step`.

    The tasks' ``ref`` (8,), ``integrators`` (8,), ``saturated`` (4,) and ``water_estimate``
    (3,) become row views of this object's ``ref``, ``integ``, ``sat`` and ``vc`` (both paths
    share them). Each step :meth:`step` re-reads a task's trajectory (compiled by
    :func:`encode_trajectory`) and allocator (its matrices, bounds, tables and null-space
    basis) when the task holds new ones.

    Parameters
    ----------
    tasks : sequence of TrackingTask
        One per vehicle, in index order.
    """

    def __init__(self, tasks: Sequence[TrackingTask]) -> None:
        n = len(tasks)
        self.tasks = list(tasks)
        self.n = n
        self.dt = float(self.tasks[0].dt) if self.tasks else 0.02
        self.ref = np.zeros((n, 8))
        self.integ = np.zeros((n, 8))
        self.sat = np.zeros((n, 4), dtype=np.bool_)
        self.vc = np.zeros((n, 3))
        for i, task in enumerate(self.tasks):
            for name, rows in (("ref", self.ref), ("integrators", self.integ),
                               ("saturated", self.sat), ("water_estimate", self.vc)):
                rows[i] = getattr(task, name)
                setattr(task, name, rows[i])
        self.gains = np.stack([task._gains for task in self.tasks])
        self.pv = np.stack([task._pv for task in self.tasks])
        self.kmat = np.stack([task.K for task in self.tasks])
        self.amat = np.zeros((n, 6, N_THRUSTERS))
        self.sw = np.zeros((n, 6))
        self.lo = np.zeros((n, N_THRUSTERS))
        self.hi = np.zeros((n, N_THRUSTERS))
        self.tables = np.zeros((n, 1 << N_THRUSTERS, N_THRUSTERS, 6))
        self.nulls = np.zeros((n, N_THRUSTERS, N_THRUSTERS))
        self.kdim = np.zeros(n, dtype=np.int64)
        self.offsets = np.zeros(n)
        self.progs = np.zeros((n, 1))
        self.mode = np.full(n, MODE_PYTHON, dtype=np.int64)
        self.work = (np.zeros(N_THRUSTERS), np.zeros((2, 6)), np.zeros(N_THRUSTERS),
                     np.zeros((3, N_THRUSTERS), dtype=np.bool_), np.zeros(3), np.zeros(3))
        """Work buffers of :func:`control_step` (allocation ``u``, its rows, step and flags;
        the reference's position and velocity), so a control step allocates nothing."""
        self._can = [self._batchable(task) for task in self.tasks]
        self._traj: list[Any] = [None] * n
        self._alloc: list[Any] = [None] * n
        self._starts: list[float] = []
        self._seen_traj: list[Any] = [None] * n
        self._seen_alloc: list[Any] = [None] * n
        self._parking_changed = True
        self._python: list[int] = []
        self._python_ref: list[int] = []
        self._compiled = np.zeros(n, dtype=np.bool_)
        self.fusable = False
        """Every unparked vehicle is stepped by the compiled control (after :meth:`refresh`)."""

    @staticmethod
    def _batchable(task: TrackingTask) -> bool:
        """The task's law is the batch's: no tilt limits, reference governor or levelled-frame
        PID (realistic control), a 6 x 6 ``K``."""
        return (task._tilt_hard is None and getattr(task, "_governor", None) is None
                and not getattr(task, "_level", False) and task.K.shape == (6, N_THRUSTERS))

    def _read_allocator(self, i: int) -> bool:
        """Copy task ``i``'s allocator into row ``i``; False when it has no full table."""
        alloc = self.tasks[i].allocator
        self._alloc[i] = alloc
        table = alloc._table
        if table.shape != self.tables.shape[1:] or alloc.moment_limits is not None:
            return False
        self.amat[i] = alloc._A
        self.sw[i] = alloc._sw
        self.lo[i] = alloc._lo
        self.hi[i] = alloc._hi
        self.tables[i] = table
        k = alloc._N.shape[1]
        self.kdim[i] = k
        self.nulls[i, :, :k] = alloc._N
        return True

    def _read_trajectory(self, i: int) -> None:
        """Compile task ``i``'s trajectory into row ``i`` of the programs (or mark it sampled
        in Python)."""
        task = self.tasks[i]
        traj = task.trajectory
        self._traj[i] = traj
        self.offsets[i] = task.trajectory_start
        prog = encode_trajectory(traj)
        self._compiled[i] = prog is not None
        if prog is None:
            return
        if prog.size > self.progs.shape[1]:
            wider = np.zeros((self.n, max(prog.size, 2 * self.progs.shape[1])))
            wider[:, : self.progs.shape[1]] = self.progs
            self.progs = wider
        self.progs[i, : prog.size] = prog

    def refresh(self, t: float, parked: NDArray[np.bool_]) -> list[int]:
        """Set each vehicle's mode for the step at ``t`` (s) (re-reading a task's new
        trajectory or allocator; ``parked`` only after :meth:`parking_changed`); the vehicles
        stepped in Python (:data:`MODE_PYTHON`). A vehicle whose reference is sampled in
        Python gets it here."""
        tasks = self.tasks
        trajs = list(map(_TRAJECTORY_OF, tasks))
        allocs = list(map(_ALLOCATOR_OF, tasks))
        starts = list(map(_START_OF, tasks))
        unchanged = (not self._parking_changed
                     and not any(map(is_not, trajs, self._seen_traj))
                     and not any(map(is_not, allocs, self._seen_alloc))
                     and starts == self._starts)
        if not unchanged:
            self._seen_traj, self._seen_alloc, self._starts = trajs, allocs, starts
            self._parking_changed = False
            self._python = []
            self._python_ref = []
            for i in range(self.n):
                self.mode[i] = self._mode_of(i, bool(parked[i]))
                if self.mode[i] == MODE_PYTHON:
                    self._python.append(i)
                elif self.mode[i] == MODE_PYTHON_REF:
                    self._python_ref.append(i)
            self.fusable = not self._python and not self._python_ref
        for i in self._python_ref:
            tasks[i].reference(t)  # writes task.ref, a row of self.ref
        return self._python

    def parking_changed(self) -> None:
        """The caller changed its ``parked`` flags (:meth:`refresh` reads them again)."""
        self._parking_changed = True

    def _mode_of(self, i: int, parked: bool) -> int:
        """Vehicle ``i``'s mode (re-reading its task's allocator and trajectory when new)."""
        if parked:
            return MODE_PARKED
        task = self.tasks[i]
        if not self._can[i]:
            return MODE_PYTHON
        if task.allocator is not self._alloc[i] and not self._read_allocator(i):
            self._can[i] = False
            return MODE_PYTHON
        if task.trajectory is not self._traj[i] or task.trajectory_start != self.offsets[i]:
            self._read_trajectory(i)
        return MODE_COMPILED if self._compiled[i] else MODE_PYTHON_REF

    def arrays(self, eta: NDArray[np.float64], nu: NDArray[np.float64],
               cmd: NDArray[np.float64], dem: NDArray[np.float64], ach: NDArray[np.float64],
               scale: NDArray[np.float64], degraded: bool) -> tuple[Any, ...]:
        """The control arguments of :func:`fleet_steps` (after :meth:`refresh`)."""
        return (self.mode, eta, nu, self.progs, self.offsets, self.ref, self.integ, self.sat,
                self.gains, self.pv, self.vc, self.amat, self.sw, self.lo, self.hi,
                self.tables, self.nulls, self.kdim, self.kmat, scale, degraded, cmd, dem, ach,
                self.work)

    def step(self, t: float, parked: NDArray[np.bool_], eta: NDArray[np.float64],
             nu: NDArray[np.float64], cmd: NDArray[np.float64], dem: NDArray[np.float64],
             ach: NDArray[np.float64], scale: NDArray[np.float64], degraded: bool) -> None:
        """Thrust command ``cmd`` (n, 6), N, demanded and achieved forces ``dem``, ``ach`` (n,
        6) of every vehicle at ``t`` (s), as ``TrackingTask.command_into`` per vehicle would
        (a parked one: zeros; ``cmd`` scaled by ``scale`` when ``degraded``)."""
        python = self.refresh(t, parked)
        bad = control_step(t, self.dt, self.mode, eta, nu, self.progs, self.offsets, self.ref,
                           self.integ, self.sat, self.gains, self.pv, self.vc, self.amat,
                           self.sw, self.lo, self.hi, self.tables, self.nulls, self.kdim,
                           self.kmat, scale, degraded, cmd, dem, ach, self.work)
        if bad >= 0:
            self.raise_failed(bad, dem)
        tasks = self.tasks
        for i in python:
            tasks[i].command_into(eta[i], nu[i], t, cmd[i], dem[i], ach[i])
            if degraded:
                cmd[i] *= scale[i]

    def raise_failed(self, i: int, dem: NDArray[np.float64]) -> None:
        """Vehicle ``i``'s allocation failed: raise the allocator's own error."""
        self.tasks[i].allocator.solve(dem[i])
        raise RuntimeError(f"thrust allocation of vehicle {i} failed")


class BatchedDetection:
    """Every detector's state as rows of arrays, and :func:`detection_step`.

    The float state arrays of each :class:`~aquachat.mission.detection.FaultDetector`
    (:data:`DETECTOR_STATE`) and its ``_kind``, ``_source`` become row views of ``fstate`` (n,
    12, 6) and ``istate`` (n, 2, 6), so the detector's own ``update`` and the batch work on one
    state.

    Parameters
    ----------
    detectors : sequence of FaultDetector
        One per vehicle, in index order.
    telemetry : TelemetryModel
        The ESC sensor model.
    """

    def __init__(self, detectors: Sequence[Any], telemetry: Any) -> None:
        n = len(detectors)
        self.detectors = list(detectors)
        self.fstate = np.zeros((n, len(DETECTOR_STATE), N_THRUSTERS))
        self.istate = np.zeros((n, len(_DETECTOR_INT_STATE), N_THRUSTERS), dtype=np.int64)
        for i, det in enumerate(self.detectors):
            for q, name in enumerate(DETECTOR_STATE):
                self.fstate[i, q] = getattr(det, name)
                setattr(det, name, self.fstate[i, q])
            for q, name in enumerate(_DETECTOR_INT_STATE):
                self.istate[i, q] = getattr(det, name)
                setattr(det, name, self.istate[i, q])
        self.params = np.stack([det._p for det in self.detectors]) if n else np.zeros((0, 1))
        self.new = np.zeros((n, N_THRUSTERS), dtype=np.int64)
        self.wd = np.zeros((n, N_THRUSTERS), dtype=np.int64)
        self.zeros = np.zeros(N_THRUSTERS)
        self.snap_f = np.zeros(self.fstate.shape[1:])
        self.snap_i = np.zeros(self.istate.shape[1:], dtype=np.int64)
        self._stream = np.zeros(0)
        self._cursor = 0
        self.telemetry = telemetry
        self.pk = np.asarray(telemetry._pk, dtype=np.float64)
        self.reads_command = telemetry.degraded_reads == "command"
        self.report_rpm = bool(telemetry.report_rpm)
        self.set_lanes([])

    def set_lanes(self, lanes: Sequence[int]) -> None:
        """The vehicles (indices, in order) whose detectors run each step."""
        m = len(lanes)
        self.lanes = np.asarray(lanes, dtype=np.int64)
        self.cur = np.zeros((m, N_THRUSTERS))
        self.rpm = np.zeros((m, N_THRUSTERS))
        self.flags = np.zeros(m, dtype=np.int64)

    def step(self, thrust: NDArray[np.float64], prev_cmd: NDArray[np.float64],
             true_health: NDArray[np.float64], rng: np.random.Generator) -> int:
        """Telemetry of every lane from the actual thrust (noise from ``rng``, lane by lane as
        ``TelemetryModel.measure`` draws it) and its detector update; returns how many lanes
        need the detector's own update (``flags``; their telemetry in :meth:`telemetry_of`)."""
        m = self.lanes.shape[0]
        if m == 0:
            return 0
        noise = self.noise(rng, 1)[0]
        self.consume(1)
        return int(detection_step(self.lanes, thrust, prev_cmd, true_health, noise, self.pk,
                                  self.reads_command, self.report_rpm, self.fstate,
                                  self.istate, self.params, self.new, self.wd, self.cur,
                                  self.rpm, self.zeros, self.snap_f, self.snap_i, self.flags))

    def noise(self, rng: np.random.Generator, steps: int) -> NDArray[np.float64]:
        """The telemetry noise of the next ``steps`` steps (steps, lanes, 12), not yet
        consumed (:meth:`consume`): the generator's normals in order, drawn ahead in blocks
        (``standard_normal(a)`` then ``standard_normal(b)`` are ``standard_normal(a + b)``),
        so every step gets exactly the numbers ``TelemetryModel.measure`` would draw."""
        need = steps * self.lanes.shape[0] * 2 * N_THRUSTERS
        left = self._stream.shape[0] - self._cursor
        if need > left:
            fresh = rng.standard_normal(max(need - left, _NOISE_BLOCK))
            self._stream = np.concatenate([self._stream[self._cursor:], fresh])
            self._cursor = 0
        view = self._stream[self._cursor:self._cursor + need]
        return view.reshape(steps, self.lanes.shape[0], 2 * N_THRUSTERS)

    def consume(self, steps: int) -> None:
        """``steps`` steps of :meth:`noise` were used."""
        self._cursor += steps * self.lanes.shape[0] * 2 * N_THRUSTERS

    def arrays(self, thrust: NDArray[np.float64], prev_cmd: NDArray[np.float64],
               true_health: NDArray[np.float64]) -> tuple[Any, ...]:
        """The detection arguments of :func:`fleet_steps` but the noise."""
        return (self.lanes, thrust, prev_cmd, true_health, self.pk, self.reads_command,
                self.report_rpm, self.fstate, self.istate, self.params, self.new, self.wd,
                self.cur, self.rpm, self.zeros, self.snap_f, self.snap_i, self.flags)

    def telemetry_of(self, a: int) -> Telemetry:
        """The telemetry lane ``a`` measured this step (what ``TelemetryModel.measure`` gave)."""
        return Telemetry(current_a=self.cur[a].copy(),
                         rpm=self.rpm[a].copy() if self.report_rpm else None)
