"""Figure of the navigation estimate of a realistic run: estimate against truth, and its error.

In realistic conditions the controller, the fault detector and the executor act on the
navigation filter's estimate, not on the true state; the run record keeps both (the ``nav_*``
and ``nav_err_*`` columns of :data:`aquachat.mission.records.NAVIGATION_COLUMNS`).
:func:`navigation_figure` draws one ROV's:

* left: the track seen from above, true (solid) and estimated (dashed), m;
* right, over time: the estimate error (estimate - truth) in x and y (m), z (m), yaw (rad) and
  the body velocities u, v, w (m/s), each with its RMS over the samples the ROV flew.

Rows where the ROV was parked are NaN in the record and leave gaps. Time lines are thinned with
:func:`aquachat.viz.mission.minmax_indices` (peaks kept), the track with
:func:`~aquachat.viz.mission.stride_indices`. A pure function of the time series returning a
:class:`matplotlib.figure.Figure`; :func:`aquachat.viz.mission.write_mission_figures` writes it
as ``figures/navigation_<ROV>.png`` for every ROV whose series has the columns.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from aquachat.mission.records import NAVIGATION_COLUMNS
from aquachat.viz.mission import minmax_indices, stride_indices

__all__ = [
    "NAVIGATION_ERROR_PANELS",
    "has_navigation",
    "navigation_figure",
    "navigation_rms",
]

NAVIGATION_ERROR_PANELS: tuple[tuple[tuple[str, ...], str], ...] = (
    (("x", "y"), "e_xy [m]"),
    (("z",), "e_z [m]"),
    (("yaw",), "e_yaw [rad]"),
    (("u", "v", "w"), "e_uvw [m/s]"),
)
"""The error panels of :func:`navigation_figure`: the quantities (``nav_err_<q>`` columns) drawn
in each, and the axis label."""

_LINE_COLORS: dict[str, str] = {"x": "tab:blue", "y": "tab:orange", "z": "tab:green",
                                "yaw": "tab:purple", "u": "tab:blue", "v": "tab:orange",
                                "w": "tab:green"}
_UNIT: dict[str, str] = {"x": "m", "y": "m", "z": "m", "yaw": "rad", "u": "m/s", "v": "m/s",
                         "w": "m/s"}


def has_navigation(ts: Mapping[str, Any]) -> bool:
    """The time series holds the navigation columns (a run in realistic conditions)."""
    return all(c in ts for c in NAVIGATION_COLUMNS)


def navigation_rms(ts: Mapping[str, NDArray[Any]], quantity: str) -> float:
    """RMS of ``nav_err_<quantity>`` over the samples with an estimate (NaN rows, where the ROV
    was parked, left out); NaN when there are none. Units of the quantity (m, rad, m/s)."""
    e = np.asarray(ts[f"nav_err_{quantity}"], dtype=float)
    e = e[np.isfinite(e)]
    return float(np.sqrt(np.mean(e * e))) if e.size else math.nan


def _track_panel(ax: Any, ts: Mapping[str, NDArray[Any]], max_points: int) -> None:
    x, y = np.asarray(ts["x"], dtype=float), np.asarray(ts["y"], dtype=float)
    nx, ny = np.asarray(ts["nav_x"], dtype=float), np.asarray(ts["nav_y"], dtype=float)
    k = stride_indices(x.size, max_points)
    (lt,) = ax.plot(x[k], y[k], color="k", lw=1.0, label="true")
    lt.set_gid("track_true")
    (le,) = ax.plot(nx[k], ny[k], color="tab:red", lw=0.9, ls="--", label="estimate")
    le.set_gid("track_estimate")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("track from above", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")


def _error_panel(ax: Any, t: NDArray[np.float64], ts: Mapping[str, NDArray[Any]],
                 quantities: tuple[str, ...], label: str, max_points: int) -> None:
    for q in quantities:
        e = np.asarray(ts[f"nav_err_{q}"], dtype=float)
        k = minmax_indices(np.nan_to_num(e), max_points)
        (ln,) = ax.plot(t[k], e[k], lw=0.8, color=_LINE_COLORS[q],
                        label=f"{q}: RMS {navigation_rms(ts, q):.3f} {_UNIT[q]}")
        ln.set_gid(f"nav_err_{q}")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right", ncol=len(quantities))


def navigation_figure(ts: Mapping[str, NDArray[Any]], rov: str, *,
                      max_points: int = 4000) -> Figure:
    """One ROV's navigation estimate against the truth, and its error over time.

    Parameters
    ----------
    ts : mapping
        Time series of one ROV (:meth:`aquachat.mission.records.RunRecord.timeseries`) with
        ``t`` (s), ``x``, ``y`` (m) and the :data:`~aquachat.mission.records.NAVIGATION_COLUMNS`.
    rov : str
        ROV id (title).
    max_points : int
        Samples per line after decimation (>= 4).

    Returns
    -------
    Figure
        Left the track from above (gids ``track_true``, ``track_estimate``); right one panel per
        entry of :data:`NAVIGATION_ERROR_PANELS`, lines with gids ``nav_err_<q>`` and the RMS in
        their labels.

    Raises
    ------
    ValueError
        When the series lacks a column (an ideal run has no navigation columns).
    """
    need = ["t", "x", "y", *NAVIGATION_COLUMNS]
    missing = [c for c in need if c not in ts]
    if missing:
        raise ValueError(f"navigation_figure({rov}): time series lacks columns {missing} "
                         "(only runs in realistic conditions record the navigation estimate)")
    if int(max_points) != max_points or max_points < 4:
        raise ValueError(f"max_points = {max_points!r} must be an integer >= 4")
    t = np.asarray(ts["t"], dtype=float)
    fig = Figure(figsize=(12.0, 7.5))
    grid = fig.add_gridspec(len(NAVIGATION_ERROR_PANELS), 2, width_ratios=(1.0, 1.6))
    _track_panel(fig.add_subplot(grid[:, 0]), ts, int(max_points))
    first = None
    for row, (quantities, label) in enumerate(NAVIGATION_ERROR_PANELS):
        ax = fig.add_subplot(grid[row, 1], sharex=first)
        first = first or ax
        _error_panel(ax, t, ts, quantities, label, int(max_points))
        if row < len(NAVIGATION_ERROR_PANELS) - 1:
            ax.tick_params(labelbottom=False)
    ax.set_xlabel("time [s]")
    horizontal = math.hypot(navigation_rms(ts, "x"), navigation_rms(ts, "y"))
    fig.suptitle(f"{rov}: navigation estimate vs truth (error = estimate - truth; horizontal "
                 f"RMS {horizontal:.3f} m)", fontsize=10)
    fig.tight_layout()
    return fig
