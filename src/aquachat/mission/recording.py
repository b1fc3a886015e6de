"""Recording of a mission run: one sample per ROV every ``record_every`` control steps.

The samples live in one (n, M, :data:`NCOL`) array (:class:`SampleBuffer`, grown by doubling),
written by a compiled kernel; a recorder (:class:`aquachat.mission.records.RunRecorder`) gets
them as the run record's standard columns (:func:`record_columns`) every ``flush_rows`` samples
and at the end; :func:`sim_result` turns one ROV's samples into a
:class:`~aquachat.vehicle.sim.SimResult` (scenario frame).

In realistic conditions the executor also hands :meth:`SampleBuffer.store` the navigation
estimate (``nav_eta``, ``nav_nu``: what the controller, the detector and the executor act on);
it is kept beside the samples (:attr:`SampleBuffer.nav`, (n, M, :data:`NAV_NCOL`)) and becomes
the ``nav_*`` columns (:func:`navigation_columns`). Ideal runs store none, and their columns
are exactly the standard ones.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from aquachat.vehicle.frames import ned_to_scenario_position, ned_to_scenario_yaw
from aquachat.vehicle.sim import SimResult
from aquachat.vehicle.thruster_config import N_THRUSTERS

__all__ = [
    "NAV_NCOL",
    "NCOL",
    "PHASES",
    "SampleBuffer",
    "navigation_columns",
    "record_columns",
    "sim_result",
    "store_sample",
]

# sample layout (per ROV): 0 t | 1:7 eta (NED) | 7:13 nu | 13:16 ref pos (NED) | 16 ref yaw (NED)
# | 17:23 thrust cmd | 23:29 thrust | 29:35 health true | 35:41 health estimate | 41 battery %
# | 42 action index | 43 plan battery % | 44:50 tau demand | 50:56 tau achieved | 56 phase code
NCOL = 57
"""Columns of one stored sample (the layout above)."""
PHASES: tuple[str, ...] = ("idle", "transit", "inspect", "dock", "docked")
"""Names of the ``phase`` column codes 0..4 (``dock``: moving to a station)."""
NAV_NCOL = 12
"""Columns of one stored navigation sample: 0:6 estimated eta (NED), 6:12 estimated nu (body);
NaN while the ROV is parked (no navigation runs then)."""
_BODY_VELOCITIES = ("u", "v", "w", "p", "q", "r")


@njit(cache=True)
def store_sample(  # pragma: no cover - compiled
    buf, r, t, eta, nu, refs, cmd, thr, h_true, h_est, extra, dem, ach
):
    """buf[i, r] = the sample of ROV i at time t, s (inputs (n, k), one row per ROV: NED pose and
    body velocities; refs: ``TrackingTask.ref`` (0:3 NED position, 6 NED yaw); thrust command and
    thrust, N; true and estimated health; extra: battery %, action index, plan battery %, phase
    code; demanded and achieved generalized forces, N / N m)."""
    for i in range(eta.shape[0]):
        buf[i, r, 0] = t
        for j in range(6):
            buf[i, r, 1 + j] = eta[i, j]
            buf[i, r, 7 + j] = nu[i, j]
            buf[i, r, 17 + j] = cmd[i, j]
            buf[i, r, 23 + j] = thr[i, j]
            buf[i, r, 29 + j] = h_true[i, j]
            buf[i, r, 35 + j] = h_est[i, j]
            buf[i, r, 44 + j] = dem[i, j]
            buf[i, r, 50 + j] = ach[i, j]
        for j in range(3):
            buf[i, r, 13 + j] = refs[i, j]
        buf[i, r, 16] = refs[i, 6]
        buf[i, r, 41] = extra[i, 0]
        buf[i, r, 42] = extra[i, 1]
        buf[i, r, 43] = extra[i, 2]
        buf[i, r, 56] = extra[i, 3]


class SampleBuffer:
    """The stored samples of all ROVs of a run, and their hand-over to a recorder.

    Parameters
    ----------
    rov_ids : sequence of str
        The ROVs, in index order.
    flush_rows : int
        Samples handed to ``recorder`` at a time (>= 1).
    recorder : object or None
        Gets ``append(rov_id, **record_columns(...))``; None keeps the samples only here.
    capacity : int
        Initial number of samples (doubled when full).

    Attributes
    ----------
    refs : ndarray (n, 8)
        Reference of each ROV's last command (NED; see :func:`store_sample`); a row the caller
        does not update keeps its last value.
    extra : ndarray (n, 4)
        Battery %, action index, plan battery %, phase code of each ROV.
    n_rec : int
        Samples stored.
    """

    def __init__(self, rov_ids: Sequence[str], flush_rows: int, recorder: Any,
                 capacity: int = 4096) -> None:
        n = len(rov_ids)
        self.rov_ids = tuple(rov_ids)
        self.flush_rows = int(flush_rows)
        self.recorder = recorder
        self.buf = np.zeros((n, capacity, NCOL))
        self.refs = np.zeros((n, 8))
        self.extra = np.zeros((n, 4))
        self.nav_buf: NDArray[np.float64] | None = None
        self.n_rec = 0
        self.n_flushed = 0

    def store(self, t: float, eta: NDArray[np.float64], nu: NDArray[np.float64],
              cmd: NDArray[np.float64], thrust: NDArray[np.float64],
              h_true: NDArray[np.float64], h_est: NDArray[np.float64],
              dem: NDArray[np.float64], ach: NDArray[np.float64], *,
              nav_eta: NDArray[np.float64] | None = None,
              nav_nu: NDArray[np.float64] | None = None,
              parked: NDArray[np.bool_] | None = None) -> None:
        """Store one sample per ROV at ``t`` (s; NED state, N thrust, N/Nm generalized forces)
        with the current :attr:`refs` and :attr:`extra`; flush every ``flush_rows``.

        ``nav_eta``, ``nav_nu`` (n, 6): the navigation estimate at ``t`` (NED pose, body
        velocities), given at every store of a run or at none (the first store decides); rows
        of ``parked`` ROVs are stored as NaN (their navigation is not run)."""
        n_rec = self.n_rec
        buf = self.buf
        if n_rec == buf.shape[1]:
            nb = np.zeros((buf.shape[0], 2 * buf.shape[1], NCOL))
            nb[:, :n_rec] = buf[:, :n_rec]
            self.buf = buf = nb
        store_sample(buf, n_rec, t, eta, nu, self.refs, cmd, thrust, h_true, h_est, self.extra,
                     dem, ach)
        self._store_navigation(n_rec, nav_eta, nav_nu, parked)
        self.n_rec = n_rec + 1
        if self.recorder is not None and self.n_rec - self.n_flushed >= self.flush_rows:
            self.flush()

    def _store_navigation(self, r: int, nav_eta: NDArray[np.float64] | None,
                          nav_nu: NDArray[np.float64] | None,
                          parked: NDArray[np.bool_] | None) -> None:
        """Row ``r`` of :attr:`nav_buf` (created at the first store that gives an estimate)."""
        given = nav_eta is not None and nav_nu is not None
        if r > 0 and given != (self.nav_buf is not None):
            raise ValueError("the navigation estimate must be given at every store of a run "
                             "or at none")
        if not given:
            return
        assert nav_eta is not None and nav_nu is not None
        nav = self.nav_buf
        if nav is None or r >= nav.shape[1]:
            grown = np.full((self.buf.shape[0], self.buf.shape[1], NAV_NCOL), np.nan)
            if nav is not None:
                grown[:, :r] = nav[:, :r]
            self.nav_buf = nav = grown
        nav[:, r, :6] = nav_eta
        nav[:, r, 6:] = nav_nu
        if parked is not None:
            nav[np.asarray(parked, dtype=bool), r] = np.nan

    def flush(self) -> None:
        """Hand the samples not yet handed over to the recorder (if any)."""
        if self.recorder is None or self.n_rec <= self.n_flushed:
            return
        a, b = self.n_flushed, self.n_rec
        for i, rov_id in enumerate(self.rov_ids):
            cols = record_columns(self.buf[i, a:b])
            if self.nav_buf is not None:
                cols.update(navigation_columns(self.buf[i, a:b], self.nav_buf[i, a:b]))
            self.recorder.append(rov_id, **cols)
        self.n_flushed = b

    @property
    def samples(self) -> NDArray[np.float64]:
        """The stored samples, (n, n_rec, NCOL) (a view)."""
        return self.buf[:, :self.n_rec]

    @property
    def nav(self) -> NDArray[np.float64] | None:
        """The stored navigation estimates, (n, n_rec, NAV_NCOL) (a view), or None when the
        run gave none (ideal conditions)."""
        return None if self.nav_buf is None else self.nav_buf[:, :self.n_rec]


def sim_result(b: NDArray[np.float64]) -> SimResult:
    """One ROV's stored samples (M, NCOL) as a :class:`SimResult` (scenario frame)."""
    return SimResult(
        t=b[:, 0].copy(),
        position=ned_to_scenario_position(b[:, 1:4]),
        yaw=ned_to_scenario_yaw(b[:, 6]),
        roll=b[:, 4].copy(),
        pitch=b[:, 5].copy(),
        body_velocity=b[:, 7:13].copy(),
        reference_position=ned_to_scenario_position(b[:, 13:16]),
        reference_yaw=ned_to_scenario_yaw(b[:, 16]),
        thrust_cmd=b[:, 17:23].copy(),
        thrust=b[:, 23:29].copy(),
        tau_demand=b[:, 44:50].copy(),
        tau_achieved=b[:, 50:56].copy(),
        health=b[:, 29:35].copy(),
    )


def record_columns(b: NDArray[np.float64]) -> dict[str, NDArray[Any]]:
    """Stored samples (M, NCOL) of one ROV as the run record's standard columns
    (:data:`aquachat.mission.records.DEFAULT_COLUMNS`; scenario frame)."""
    pos = ned_to_scenario_position(b[:, 1:4])
    ref = ned_to_scenario_position(b[:, 13:16])
    yaw = ned_to_scenario_yaw(b[:, 6])
    ref_yaw = ned_to_scenario_yaw(b[:, 16])
    cols: dict[str, NDArray[Any]] = {
        "t": b[:, 0].copy(),
        "x": pos[:, 0], "y": pos[:, 1], "z": pos[:, 2],
        "roll": b[:, 4].copy(), "pitch": b[:, 5].copy(), "yaw": yaw,
    }
    for j, name in enumerate(_BODY_VELOCITIES):
        cols[name] = b[:, 7 + j].copy()
    cols.update({"ref_x": ref[:, 0], "ref_y": ref[:, 1], "ref_z": ref[:, 2], "ref_yaw": ref_yaw})
    cols.update({
        "err_x": ref[:, 0] - pos[:, 0], "err_y": ref[:, 1] - pos[:, 1],
        "err_z": ref[:, 2] - pos[:, 2],
        "err_yaw": (ref_yaw - yaw + math.pi) % (2 * math.pi) - math.pi,
    })
    for j in range(N_THRUSTERS):
        cols[f"thrust_cmd_{j + 1}"] = b[:, 17 + j].copy()
    for j in range(N_THRUSTERS):
        cols[f"thrust_{j + 1}"] = b[:, 23 + j].copy()
    for j in range(N_THRUSTERS):
        cols[f"health_true_{j + 1}"] = b[:, 29 + j].copy()
    for j in range(N_THRUSTERS):
        cols[f"health_est_{j + 1}"] = b[:, 35 + j].copy()
    cols["battery_pct"] = b[:, 41].copy()
    cols["action_index"] = b[:, 42].astype(np.int64)
    cols["phase"] = np.array([PHASES[int(c)] for c in b[:, 56]], dtype=object)
    return cols



def _wrap(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Angles wrapped to [-pi, pi), rad."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def navigation_columns(b: NDArray[np.float64],
                       nav: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
    """One ROV's navigation estimates (M, :data:`NAV_NCOL`) beside its samples (M, NCOL) as
    the run record's ``nav_*`` columns (:data:`aquachat.mission.records.NAVIGATION_COLUMNS`;
    scenario frame like the true pose): the estimate ``nav_<x|y|z|roll|pitch|yaw>`` (m, rad),
    ``nav_<u|v|w|p|q|r>`` (m/s, rad/s, body frame), and the estimate error
    ``nav_err_<...> = estimate - truth`` (angles wrapped to [-pi, pi)). NaN rows stay NaN."""
    pos = ned_to_scenario_position(b[:, 1:4])
    yaw = ned_to_scenario_yaw(b[:, 6])
    est_pos = ned_to_scenario_position(nav[:, 0:3])
    est_yaw = ned_to_scenario_yaw(nav[:, 5])
    est = {"x": est_pos[:, 0], "y": est_pos[:, 1], "z": est_pos[:, 2],
           "roll": nav[:, 3].copy(), "pitch": nav[:, 4].copy(), "yaw": est_yaw}
    true = {"x": pos[:, 0], "y": pos[:, 1], "z": pos[:, 2],
            "roll": b[:, 4], "pitch": b[:, 5], "yaw": yaw}
    for j, name in enumerate(_BODY_VELOCITIES):
        est[name] = nav[:, 6 + j].copy()
        true[name] = b[:, 7 + j]
    cols: dict[str, NDArray[np.float64]] = {f"nav_{k}": v for k, v in est.items()}
    for k, v in est.items():
        d = v - true[k]
        cols[f"nav_err_{k}"] = _wrap(d) if k in ("roll", "pitch", "yaw") else d
    return cols
