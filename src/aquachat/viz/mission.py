"""Figures of an executed mission, drawn from its run folder (:mod:`aquachat.mission.records`).

The paper's figures (matplotlib on an Agg canvas, no pyplot global state; plotly for the
interactive page):

* :func:`trajectories_figure` / :func:`trajectories_html`: 3-D executed trajectories of every
  ROV with the cages (wireframe cylinders with their real net extent) and the docking stations
  (Fig. "plan_3d").
* :func:`thrust_figure`: actual thrust per thruster over time (commanded dashed); failed
  thrusters are labelled "failed" and their actual thrust is flat at 0 (Fig.
  "thrust_comparison").
* :func:`errors_figure`: tracking errors in x, y, z (m) and yaw (rad) over time (Fig.
  "error_comparison").
* :func:`rrt_figure`: RRT* raw (green) vs shortened (orange) paths with the cages, top view and
  3-D (Fig. "rrt").
* realistic runs only: :func:`aquachat.viz.navigation.navigation_figure`, the navigation
  estimate against the truth and its error over time, per ROV.

:func:`write_mission_figures` writes them into ``RUN_DIR/figures/``. Every builder is a pure
function of its inputs returning a :class:`matplotlib.figure.Figure` (or an HTML string); only
the writer touches files.

Decimation
----------
Long time series are thinned before plotting, so figures and the HTML page stay small whatever
the mission length (a 2500 s two-ROV mission at 50 Hz has 125 000 rows per ROV):

* trajectories (PNG and HTML): :func:`stride_indices`, evenly spaced samples including the first
  and the last, at most ``max_points`` per ROV (default :data:`MAX_POINTS_3D`);
* time plots (thrust, errors): :func:`minmax_indices`, per line the smallest and the largest
  sample of each of ``max_points / 2`` equal buckets (default :data:`MAX_POINTS_TIME`), so peaks
  survive and a line that is identically 0 stays identically 0.

The HTML page embeds plotly.js (``include_plotlyjs=True``: it works offline, no CDN) and stores
the decimated coordinates as float32; its size is plotly.js (about 4.8 MB) plus roughly 50 kB per
ROV.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from matplotlib.ticker import MaxNLocator
from numpy.typing import ArrayLike, NDArray

from aquachat.mission.records import RunRecord, read_run
from aquachat.viz._style import THRUSTER_COLORS, rov_color, save_png
from aquachat.world.models import Cage, Scenario

__all__ = [
    "FIGURES_DIR",
    "FIGURE_FORMATS",
    "INDEX_FILE",
    "MAX_POINTS_3D",
    "MAX_POINTS_TIME",
    "PATH_EVENTS",
    "PlannedPath",
    "ThrusterStatus",
    "cage_wireframe",
    "errors_figure",
    "minmax_indices",
    "paths_from_events",
    "planned_paths",
    "rrt_figure",
    "stride_indices",
    "thrust_figure",
    "thruster_status",
    "trajectories_figure",
    "trajectories_html",
    "write_mission_figures",
]

FIGURES_DIR: str = "figures"
"""Folder of the figures inside a run folder."""

INDEX_FILE: str = "index.json"
"""``figures/index.json``: ``{"figures": {name: file}, "skipped": {name: reason}}``."""

FIGURE_FORMATS: tuple[str, ...] = ("png", "html")
"""Formats :func:`write_mission_figures` can write."""

MAX_POINTS_3D: int = 2000
"""Default maximum samples per ROV trajectory in the 3-D figures."""

MAX_POINTS_TIME: int = 4000
"""Default maximum samples per line of the time plots."""

PATH_EVENTS: tuple[str, ...] = ("path_planned", "path")
"""Event kinds carrying an RRT* path: data ``raw`` and ``shortened`` ([x, y, z] lists, m), and
optionally ``action_index`` or ``target`` (the executor writes ``path`` events)."""

_FloatArray = NDArray[np.float64]
_IntArray = NDArray[np.int64]


# ------------------------------------------------------------------------------- decimation
def _check_max_points(max_points: int, minimum: int) -> int:
    if int(max_points) != max_points or max_points < minimum:
        raise ValueError(f"max_points = {max_points!r} must be an integer >= {minimum}")
    return int(max_points)


def stride_indices(n: int, max_points: int) -> _IntArray:
    """Indices of at most ``max_points`` evenly spaced samples of ``n``, first and last included.

    Parameters
    ----------
    n : int
        Number of samples (>= 0).
    max_points : int
        Upper bound on the returned indices (>= 2).

    Returns
    -------
    ndarray of int64, increasing, unique
    """
    if n < 0:
        raise ValueError(f"n = {n!r} must be >= 0")
    m = _check_max_points(max_points, 2)
    if n <= m:
        return np.arange(n, dtype=np.int64)
    return np.unique(np.linspace(0, n - 1, m).round().astype(np.int64))


def minmax_indices(y: ArrayLike, max_points: int) -> _IntArray:
    """Indices that keep the envelope of ``y``: min and max of each of ``max_points // 2`` buckets.

    The first and last samples are always kept; at most ``max_points + 2`` indices are returned,
    increasing and unique. NaNs are ignored inside a bucket (an all-NaN bucket keeps its first
    sample).

    Parameters
    ----------
    y : array_like, shape (N,)
        The signal (any unit).
    max_points : int
        Target number of samples (>= 4).
    """
    v = np.asarray(y, dtype=float)
    if v.ndim != 1:
        raise ValueError(f"y must be 1-D, got shape {v.shape}")
    m = _check_max_points(max_points, 4)
    n = v.shape[0]
    if n <= m:
        return np.arange(n, dtype=np.int64)
    nb = m // 2
    edges = np.linspace(0, n, nb + 1).astype(np.int64)
    size = int(np.max(np.diff(edges)))
    # pad each bucket to the same length so the arg-min/max are vectorised
    idx = edges[:-1, None] + np.arange(size)[None, :]
    valid = idx < edges[1:, None]
    idx = np.where(valid, idx, edges[:-1, None])
    vals = v[idx]
    lo = np.where(valid & np.isfinite(vals), vals, np.inf)
    hi = np.where(valid & np.isfinite(vals), vals, -np.inf)
    rows = np.arange(nb)
    keep = np.concatenate(
        [idx[rows, np.argmin(lo, axis=1)], idx[rows, np.argmax(hi, axis=1)], [0, n - 1]]
    )
    return np.unique(keep.astype(np.int64))


# --------------------------------------------------------------------------------- geometry
def cage_wireframe(
    cage: Cage, n_theta: int = 25, n_z: int = 6
) -> tuple[_FloatArray, _FloatArray, _FloatArray]:
    """Grid ``(X, Y, Z)`` (each ``(n_z, n_theta)``, m) of the net cylinder of ``cage``.

    The cylinder has the net's radius and spans ``net_bottom``..``net_top`` (scenario frame,
    z up); the first and last columns coincide so the wireframe is closed.
    """
    if n_theta < 3 or n_z < 2:
        raise ValueError(f"n_theta = {n_theta} must be >= 3 and n_z = {n_z} >= 2")
    th = np.linspace(0.0, 2.0 * math.pi, n_theta)
    zz = np.linspace(cage.net_bottom, cage.net_top, n_z)
    t_grid, z_grid = np.meshgrid(th, zz)
    return (
        cage.x + cage.radius * np.cos(t_grid),
        cage.y + cage.radius * np.sin(t_grid),
        z_grid,
    )


def _set_3d_aspect(ax: Any, lo: NDArray[np.float64], hi: NDArray[np.float64]) -> None:
    span = np.maximum(hi - lo, 1e-6)
    horiz = float(max(span[0], span[1]))
    ax.set_box_aspect((float(span[0]), float(span[1]), float(max(span[2], 0.35 * horiz))))
    ax.zaxis.set_major_locator(MaxNLocator(5))


def _scene_extent(scenario: Scenario, tracks: Iterable[_FloatArray]) -> tuple[Any, Any]:
    pts = [np.array([[c.x - c.radius, c.y - c.radius, c.net_bottom],
                     [c.x + c.radius, c.y + c.radius, c.net_top]]) for c in scenario.cages]
    pts += [np.array([s.position]) for s in scenario.docking_stations]
    pts += [np.asarray(p, dtype=float).reshape(-1, 3) for p in tracks if len(p)]
    allp = np.vstack(pts)
    finite = allp[np.all(np.isfinite(allp), axis=1)]
    lo, hi = finite.min(axis=0), finite.max(axis=0)
    pad = 0.04 * max(float(np.max(hi - lo)), 1.0)
    return lo - pad, hi + pad


def _draw_scene_3d(ax: Any, scenario: Scenario) -> None:
    """Cages as wireframe cylinders (gid ``cage:<id>``), stations as markers (``station:<id>``)."""
    for c in scenario.cages:
        x, y, z = cage_wireframe(c)
        wf = ax.plot_wireframe(x, y, z, color="0.45", lw=0.5, alpha=0.6)
        wf.set_gid(f"cage:{c.id}")
        ax.text(c.x, c.y, c.net_top + 0.4, c.id, fontsize=7, color="0.3", ha="center")
    for s in scenario.docking_stations:
        sc = ax.scatter([s.x], [s.y], [0.0], marker="s", s=45, color="gold",
                        edgecolor="k", depthshade=False)
        sc.set_gid(f"station:{s.id}")
        ax.text(s.x, s.y, 0.6, s.id.replace("docking_station_", "DS"), fontsize=7, ha="center")


# ------------------------------------------------------------------------------ trajectories
_Series = Mapping[str, Mapping[str, NDArray[Any]]]


def _all_series(record: RunRecord) -> dict[str, dict[str, NDArray[Any]]]:
    """Time series of every ROV that has one (scenario order first)."""
    have = [r for r in record.rov_ids if record.parts(r)]
    order = [r for r in record.scenario.rov_ids if r in have]
    order += [r for r in have if r not in order]
    return {rov: record.timeseries(rov) for rov in order}


def _tracks(series: _Series) -> dict[str, tuple[_FloatArray, _FloatArray]]:
    """(times (N,) s, executed positions (N, 3) m) per ROV with x, y, z columns."""
    out: dict[str, tuple[_FloatArray, _FloatArray]] = {}
    for rov, ts in series.items():
        if not {"t", "x", "y", "z"} <= ts.keys():
            continue
        out[rov] = (np.asarray(ts["t"], dtype=float),
                    np.column_stack([ts["x"], ts["y"], ts["z"]]).astype(float))
    return out


def trajectories_figure(
    record: RunRecord, *, max_points: int = MAX_POINTS_3D, series: _Series | None = None
) -> Figure:
    """3-D executed trajectories of every ROV with cages and stations (paper Fig. "plan_3d").

    Parameters
    ----------
    record : RunRecord
        A run read with :func:`aquachat.mission.records.read_run` (complete or interrupted).
    max_points : int
        Samples per ROV after :func:`stride_indices` decimation.
    series : mapping, optional
        ROV -> time series already read from ``record`` (saves reading the Parquet parts again).

    Returns
    -------
    Figure
        One 3-D axes: a wireframe per cage (artist gid ``cage:<id>``), a marker per station
        (``station:<id>``), one line per ROV (``trajectory:<ROV>``, m) with start (circle) and
        end (cross) markers.
    """
    tracks = {r: p for r, (_, p) in _tracks(series or _all_series(record)).items()}
    sc = record.scenario
    fig = Figure(figsize=(8.0, 6.8))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    _draw_scene_3d(ax, sc)
    for k, (rov, p) in enumerate(tracks.items()):
        color = rov_color(sc.rov_ids.index(rov) if rov in sc.rov_ids else k)
        if p.shape[0] == 0:
            continue
        q = p[stride_indices(p.shape[0], max_points)]
        (line,) = ax.plot(q[:, 0], q[:, 1], q[:, 2], color=color, lw=1.2, label=rov)
        line.set_gid(f"trajectory:{rov}")
        ax.scatter(*q[0], color=color, marker="o", s=30, edgecolor="k", depthshade=False)
        ax.scatter(*q[-1], color=color, marker="X", s=50, edgecolor="k", depthshade=False)
    lo, hi = _scene_extent(sc, tracks.values())
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], max(hi[2], 0.5))
    _set_3d_aspect(ax, lo, hi)
    ax.set_xlabel("x (east) [m]")
    ax.set_ylabel("y (north) [m]")
    ax.set_zlabel("z (up) [m]")
    state = "" if record.complete else " (run incomplete)"
    ax.set_title(f"{sc.id}: executed trajectories{state}\n"
                 "circle: start, cross: end, squares: docking stations", fontsize=9)
    if tracks:
        ax.legend(loc="upper left", fontsize=8)
    return fig


def _cage_lines(c: Cage, n_theta: int = 37, n_vert: int = 12) -> tuple[list[Any], ...]:
    """Rings (top, bottom) and vertical lines of a cage as plotly coordinates (None breaks)."""
    xs: list[Any] = []
    ys: list[Any] = []
    zs: list[Any] = []
    th = np.linspace(0.0, 2.0 * math.pi, n_theta)
    for z in (c.net_top, c.net_bottom):
        xs += [*np.round(c.x + c.radius * np.cos(th), 3).tolist(), None]
        ys += [*np.round(c.y + c.radius * np.sin(th), 3).tolist(), None]
        zs += [*([float(z)] * n_theta), None]
    for a in np.linspace(0.0, 2.0 * math.pi, n_vert, endpoint=False):
        x = round(c.x + c.radius * math.cos(a), 3)
        y = round(c.y + c.radius * math.sin(a), 3)
        xs += [x, x, None]
        ys += [y, y, None]
        zs += [float(c.net_top), float(c.net_bottom), None]
    return xs, ys, zs


def trajectories_html(
    record: RunRecord, *, max_points: int = MAX_POINTS_3D, series: _Series | None = None
) -> str:
    """Interactive 3-D view of the run as one self-contained HTML page (plotly, offline).

    Same content as :func:`trajectories_figure`: cages as wireframes plus a translucent
    surface, stations, one line per ROV (float32 coordinates after :func:`stride_indices`,
    hover shows the time in s). plotly.js is embedded (``include_plotlyjs=True``): no network
    access is needed to view it. ``series`` as in :func:`trajectories_figure`.
    """
    import plotly.graph_objects as go

    sc = record.scenario
    tracks = _tracks(series or _all_series(record))
    fig = go.Figure()
    for k, c in enumerate(sc.cages):
        xs, ys, zs = _cage_lines(c)
        fig.add_trace(go.Scatter3d(
            x=xs, y=ys, z=zs, mode="lines", line={"color": "gray", "width": 2},
            name="cages" if k == 0 else c.id, legendgroup="cages", showlegend=k == 0,
            hoverinfo="text", text=c.id,
        ))
        gx, gy, gz = cage_wireframe(c, n_theta=25, n_z=2)
        fig.add_trace(go.Surface(
            x=gx.astype(np.float32), y=gy.astype(np.float32), z=gz.astype(np.float32),
            opacity=0.12, showscale=False, colorscale=[[0, "gray"], [1, "gray"]],
            legendgroup="cages", showlegend=False, hoverinfo="skip",
        ))
    fig.add_trace(go.Scatter3d(
        x=[s.x for s in sc.docking_stations], y=[s.y for s in sc.docking_stations],
        z=[0.0] * len(sc.docking_stations), mode="markers+text",
        text=list(sc.station_ids), textposition="top center",
        marker={"symbol": "square", "size": 6, "color": "gold", "line": {"color": "black"}},
        name="docking stations",
    ))
    for k, (rov, (tt, p)) in enumerate(tracks.items()):
        if p.shape[0] == 0:
            continue
        color = rov_color(sc.rov_ids.index(rov) if rov in sc.rov_ids else k).removeprefix("tab:")
        idx = stride_indices(p.shape[0], max_points)
        q = p[idx].astype(np.float32)
        t = tt[idx].astype(np.float32)
        fig.add_trace(go.Scatter3d(
            x=q[:, 0], y=q[:, 1], z=q[:, 2], mode="lines", line={"color": color, "width": 4},
            name=rov, customdata=t,
            hovertemplate=f"{rov}<br>t=%{{customdata:.1f}} s<br>"
                          "x=%{x:.2f} y=%{y:.2f} z=%{z:.2f} m<extra></extra>",
        ))
        fig.add_trace(go.Scatter3d(
            x=[float(q[0, 0]), float(q[-1, 0])], y=[float(q[0, 1]), float(q[-1, 1])],
            z=[float(q[0, 2]), float(q[-1, 2])], mode="markers",
            marker={"symbol": ["circle", "x"], "size": 5, "color": color},
            name=f"{rov} start/end", showlegend=False, legendgroup=rov,
        ))
    lo, hi = _scene_extent(sc, (p for _, p in tracks.values()))
    span = np.maximum(hi - lo, 1e-6)
    horiz = float(max(span[0], span[1]))
    state = "" if record.complete else " (run incomplete)"
    fig.update_layout(
        title=f"{sc.id} v{sc.version}: executed trajectories{state}",
        scene={
            "xaxis_title": "x (east) [m]", "yaxis_title": "y (north) [m]",
            "zaxis_title": "z (up) [m]", "aspectmode": "manual",
            "aspectratio": {"x": float(span[0] / horiz), "y": float(span[1] / horiz),
                            "z": float(max(span[2], 0.3 * horiz) / horiz)},
        },
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
    )
    return str(fig.to_html(include_plotlyjs=True, full_html=True,
                           config={"displaylogo": False}))


# ----------------------------------------------------------------------------------- thrust
@dataclass(frozen=True)
class ThrusterStatus:
    """Health of one thruster over a run, from the recorded health columns.

    Attributes
    ----------
    number : int
        Thruster number 1..6.
    failed_from_s : float or None
        First time the true health is 0 (s); None if it never is.
    detected_at_s : float or None
        First time the controller's health estimate is 0 (s); None if never (or not recorded).
    min_health : float
        Smallest true health factor over the run (1 when not recorded).
    """

    number: int
    failed_from_s: float | None
    detected_at_s: float | None
    min_health: float

    @property
    def failed(self) -> bool:
        """The thruster was failed (health 0) at some time of the run."""
        return self.failed_from_s is not None

    def label(self, t0: float) -> str:
        """Short text for the figure: ``failed``, ``failed at 120.0 s (detected 121.3 s)``,
        ``degraded (health >= 0.50)`` or ``ok``; ``t0`` is the first recorded time, s."""
        if self.failed_from_s is not None:
            at = "" if self.failed_from_s <= t0 else f" at {self.failed_from_s:.1f} s"
            det = ""
            if self.detected_at_s is not None and self.detected_at_s > self.failed_from_s:
                det = f" (detected {self.detected_at_s:.1f} s)"
            return f"failed{at}{det}"
        if self.min_health < 1.0:
            return f"degraded (health >= {self.min_health:.2f})"
        return "ok"


def thruster_status(
    ts: Mapping[str, NDArray[Any]], failed: Sequence[int] = ()
) -> tuple[ThrusterStatus, ...]:
    """Status of thrusters 1..6 from ``health_true_<i>`` / ``health_est_<i>`` columns.

    Parameters
    ----------
    ts : mapping
        A time series (:meth:`RunRecord.timeseries`), with ``t`` in s.
    failed : sequence of int
        Thrusters known to be failed from the start (e.g. the scenario's ``failed_thrusters``);
        used for thrusters without a ``health_true_<i>`` column.
    """
    if "t" not in ts:
        raise ValueError("time series lacks column 't'")
    t = np.asarray(ts["t"], dtype=float)
    out: list[ThrusterStatus] = []
    for i in range(1, 7):
        h = ts.get(f"health_true_{i}")
        if h is None or len(h) == 0:
            known = i in failed
            out.append(ThrusterStatus(i, float(t[0]) if known and t.size else None, None,
                                      0.0 if known else 1.0))
            continue
        hv = np.asarray(h, dtype=float)
        zero = np.flatnonzero(hv <= 0.0)
        failed_from = float(t[zero[0]]) if zero.size else None
        est = ts.get(f"health_est_{i}")
        detected = None
        if est is not None and len(est):
            ez = np.flatnonzero(np.asarray(est, dtype=float) <= 0.0)
            detected = float(t[ez[0]]) if ez.size else None
        out.append(ThrusterStatus(i, failed_from, detected, float(np.nanmin(hv))))
    return tuple(out)


def _require(ts: Mapping[str, NDArray[Any]], cols: Iterable[str], what: str) -> None:
    missing = [c for c in cols if c not in ts]
    if missing:
        raise ValueError(f"{what}: time series lacks columns {missing}")


def thrust_figure(
    ts: Mapping[str, NDArray[Any]],
    rov: str,
    *,
    failed: Sequence[int] = (),
    max_points: int = MAX_POINTS_TIME,
) -> Figure:
    """Thrust of the six thrusters over time, one panel each (paper Fig. "thrust_comparison").

    Parameters
    ----------
    ts : mapping
        Time series of one ROV: ``t`` (s), ``thrust_<i>`` (actual, N) and optionally
        ``thrust_cmd_<i>`` (commanded, N) and the health columns, i = 1..6.
    rov : str
        ROV id (title).
    failed : sequence of int
        Thrusters failed from the start when the series has no health columns.
    max_points : int
        Samples per line after :func:`minmax_indices` decimation.

    Returns
    -------
    Figure
        3 x 2 panels; per thruster a solid line of the actual thrust (gid ``thrust_<i>``) and a
        dashed line of the commanded thrust (gid ``thrust_cmd_<i>``). A failed thruster's panel
        title says "failed" (with the time when it failed during the run).
    """
    _require(ts, ["t", *(f"thrust_{i}" for i in range(1, 7))], f"thrust_figure({rov})")
    t = np.asarray(ts["t"], dtype=float)
    status = thruster_status(ts, failed)
    t0 = float(t[0]) if t.size else 0.0
    fig = Figure(figsize=(10.0, 7.0))
    axes = fig.subplots(3, 2, sharex=True, sharey=True)
    for i, ax in zip(range(1, 7), axes.ravel(), strict=True):
        color = THRUSTER_COLORS[i - 1]
        y = np.asarray(ts[f"thrust_{i}"], dtype=float)
        k = minmax_indices(y, max_points)
        (la,) = ax.plot(t[k], y[k], color=color, lw=0.8, label="actual")
        la.set_gid(f"thrust_{i}")
        cmd = ts.get(f"thrust_cmd_{i}")
        if cmd is not None:
            c = np.asarray(cmd, dtype=float)
            kc = minmax_indices(c, max_points)
            (lc,) = ax.plot(t[kc], c[kc], color="k", lw=0.6, ls="--", alpha=0.6,
                            label="commanded")
            lc.set_gid(f"thrust_cmd_{i}")
        st = status[i - 1]
        label = st.label(t0)
        if st.failed and st.failed_from_s is not None and st.failed_from_s > t0:
            ax.axvspan(st.failed_from_s, float(t[-1]), color="red", alpha=0.07, lw=0)
        ax.set_title(f"T{i}" + ("" if label == "ok" else f": {label}"), fontsize=9,
                     color="firebrick" if st.failed else "black")
        ax.grid(alpha=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel("thrust [N]")
    for ax in axes[-1, :]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    n_failed = sum(s.failed for s in status)
    fig.suptitle(f"{rov}: thrust per thruster (solid actual, dashed commanded"
                 f"{'; ' + str(n_failed) + ' failed' if n_failed else ''})", fontsize=10)
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------------------------- errors
_ERR = (("x", "e_x [m]"), ("y", "e_y [m]"), ("z", "e_z [m]"), ("yaw", "e_yaw [rad]"))
_UNIT = {"x": "m", "y": "m", "z": "m", "yaw": "rad"}


def _error_columns(ts: Mapping[str, NDArray[Any]], rov: str) -> dict[str, _FloatArray]:
    if all(f"err_{d}" in ts for d, _ in _ERR):
        return {d: np.asarray(ts[f"err_{d}"], dtype=float) for d, _ in _ERR}
    need = ["x", "y", "z", "yaw", "ref_x", "ref_y", "ref_z", "ref_yaw"]
    _require(ts, need, f"errors_figure({rov}) (no err_* columns)")
    out = {d: np.asarray(ts[f"ref_{d}"], dtype=float) - np.asarray(ts[d], dtype=float)
           for d in ("x", "y", "z")}
    dyaw = np.asarray(ts["ref_yaw"], dtype=float) - np.asarray(ts["yaw"], dtype=float)
    out["yaw"] = (dyaw + math.pi) % (2.0 * math.pi) - math.pi
    return out


def _phase_spans(t: _FloatArray, phase: NDArray[Any], name: str) -> list[tuple[float, float]]:
    on = np.asarray(phase == name, dtype=bool)
    if not on.any():
        return []
    d = np.diff(np.concatenate([[False], on, [False]]).astype(np.int8))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    return [(float(t[a]), float(t[b])) for a, b in zip(starts, ends, strict=True)]


def errors_figure(
    ts: Mapping[str, NDArray[Any]], rov: str, *, max_points: int = MAX_POINTS_TIME
) -> Figure:
    """Tracking errors ``reference - actual`` in x, y, z (m) and yaw (rad) over time
    (paper Fig. "error_comparison").

    Uses the ``err_*`` columns (or computes them from ``ref_*`` and the pose, yaw wrapped to
    [-pi, pi)); inspection phases (``phase == "inspect"``) are shaded. Line gids ``err_x``,
    ``err_y``, ``err_z``, ``err_yaw``; each panel's label gives the mean absolute error.
    """
    _require(ts, ["t"], f"errors_figure({rov})")
    t = np.asarray(ts["t"], dtype=float)
    errs = _error_columns(ts, rov)
    spans = _phase_spans(t, np.asarray(ts["phase"]), "inspect") if "phase" in ts else []
    fig = Figure(figsize=(9.0, 8.0))
    axes = fig.subplots(4, 1, sharex=True)
    for ax, (d, ylab) in zip(axes, _ERR, strict=True):
        e = errs[d]
        k = minmax_indices(e, max_points)
        mae = float(np.nanmean(np.abs(e))) if e.size else math.nan
        (ln,) = ax.plot(t[k], e[k], lw=0.8, color="tab:blue",
                        label=f"mean |e| = {mae:.3f} {_UNIT[d]}")
        ln.set_gid(f"err_{d}")
        for a, b in spans:
            ax.axvspan(a, b, color="tab:green", alpha=0.08, lw=0)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(ylab)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    shade = " (green: inspection)" if spans else ""
    fig.suptitle(f"{rov}: tracking errors, reference - actual{shade}", fontsize=10)
    fig.tight_layout()
    return fig


# -------------------------------------------------------------------------------------- RRT
@dataclass(frozen=True, eq=False)
class PlannedPath:
    """One RRT* path for :func:`rrt_figure`.

    Attributes
    ----------
    raw : ndarray (M, 3)
        The RRT* tree path before shortening, m.
    shortened : ndarray (N, 3)
        The path after shortening, m.
    label : str
        Legend text, e.g. ``"ROV1 #0"``.
    """

    raw: _FloatArray
    shortened: _FloatArray
    label: str = ""

    def __post_init__(self) -> None:
        for name in ("raw", "shortened"):
            a = np.array(getattr(self, name), dtype=float)
            if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] < 2:
                raise ValueError(f"PlannedPath.{name} must have shape (N >= 2, 3), "
                                 f"got {a.shape}")
            if not np.all(np.isfinite(a)):
                raise ValueError(f"PlannedPath.{name} must be finite")
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def raw_length_m(self) -> float:
        """Length of :attr:`raw`, m."""
        return float(np.linalg.norm(np.diff(self.raw, axis=0), axis=1).sum())

    @property
    def length_m(self) -> float:
        """Length of :attr:`shortened`, m."""
        return float(np.linalg.norm(np.diff(self.shortened, axis=0), axis=1).sum())


def planned_paths(path_or_paths: Any) -> tuple[PlannedPath, ...]:
    """Normalise RRT* path(s) to :class:`PlannedPath` objects.

    Accepts one object or a sequence of: :class:`PlannedPath`; an
    :class:`aquachat.guidance.rrt.Path` (``raw_waypoints``, ``waypoints``); an executor
    ``PathRecord`` (``raw``, ``shortened``, ``rov``, ``target``); or a mapping with keys
    ``raw`` and ``shortened`` (optional ``label``, ``rov``, ``action_index``, ``target``).
    """
    def one(p: Any, k: int) -> PlannedPath:
        if isinstance(p, PlannedPath):
            return p
        if isinstance(p, Mapping):
            if "raw" not in p or "shortened" not in p:
                raise ValueError(f"path {k}: a mapping needs keys 'raw' and 'shortened', "
                                 f"got {sorted(map(str, p))}")
            label = p.get("label")
            if label is None:
                rov, idx, target = p.get("rov"), p.get("action_index"), p.get("target")
                label = " ".join(x for x in (
                    None if rov is None else str(rov),
                    None if idx is None else f"#{idx}",
                    None if target is None else f"-> {target}",
                ) if x) or f"path {k}"
            return PlannedPath(p["raw"], p["shortened"], str(label))
        if hasattr(p, "raw_waypoints") and hasattr(p, "waypoints"):
            return PlannedPath(p.raw_waypoints, p.waypoints, f"path {k}")
        if hasattr(p, "raw") and hasattr(p, "shortened"):
            rov, target = getattr(p, "rov", None), getattr(p, "target", None)
            label = f"{rov} -> {target}" if rov is not None else f"path {k}"
            return PlannedPath(p.raw, p.shortened, label)
        raise TypeError(f"path {k}: cannot draw a {type(p).__name__} as an RRT* path")

    single = (isinstance(path_or_paths, PlannedPath | Mapping)
              or hasattr(path_or_paths, "raw_waypoints") or hasattr(path_or_paths, "shortened"))
    items = [path_or_paths] if single else list(path_or_paths)
    return tuple(one(p, k) for k, p in enumerate(items))


def paths_from_events(record: RunRecord) -> tuple[PlannedPath, ...]:
    """RRT* paths of the run's :data:`PATH_EVENTS` events with ``raw`` and ``shortened``
    waypoints, in order (empty when there are none)."""
    out: list[PlannedPath] = []
    for e in record.events:
        if e.get("kind") not in PATH_EVENTS or "raw" not in e or "shortened" not in e:
            continue
        out.append(planned_paths({"raw": e["raw"], "shortened": e["shortened"],
                                  "rov": e.get("rov"), "action_index": e.get("action_index"),
                                  "target": e.get("target")})[0])
    return tuple(out)


def rrt_figure(path_or_paths: Any, scenario: Scenario) -> Figure:
    """RRT* raw (green) vs shortened (orange) path(s) among the cages (paper Fig. "rrt").

    Parameters
    ----------
    path_or_paths : path or sequence of paths
        Anything :func:`planned_paths` accepts (m, scenario frame).
    scenario : Scenario
        The world (cages drawn at their real net extent).

    Returns
    -------
    Figure
        Left a top view (cages as circles, gid ``cage:<id>``), right a 3-D view (wireframes).
        Lines have gids ``rrt_raw:<k>`` and ``rrt_shortened:<k>`` (k = path index) in both
        views.
    """
    paths = planned_paths(path_or_paths)
    if not paths:
        raise ValueError("path_or_paths must hold at least one path")
    fig = Figure(figsize=(12.0, 5.6))
    ax2 = fig.add_subplot(1, 2, 1)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    for c in scenario.cages:
        circ = Circle((c.x, c.y), c.radius, fill=True, fc="0.85", ec="0.4", lw=0.8)
        circ.set_gid(f"cage:{c.id}")
        ax2.add_patch(circ)
        ax2.text(c.x, c.y, c.id, fontsize=7, ha="center", va="center", color="0.3")
    for s in scenario.docking_stations:
        ax2.plot([s.x], [s.y], "s", color="gold", mec="k", ms=6)
    _draw_scene_3d(ax3, scenario)
    raw_len = sum(p.raw_length_m for p in paths)
    short_len = sum(p.length_m for p in paths)
    for k, p in enumerate(paths):
        first = k == 0
        for ax, dims in ((ax2, (0, 1)), (ax3, (0, 1, 2))):
            (lr,) = ax.plot(*(p.raw[:, d] for d in dims), color="tab:green", lw=1.0,
                            marker=".", ms=3, label="RRT* raw" if first else None)
            lr.set_gid(f"rrt_raw:{k}")
            (ls,) = ax.plot(*(p.shortened[:, d] for d in dims), color="tab:orange", lw=1.8,
                            label="shortened" if first else None)
            ls.set_gid(f"rrt_shortened:{k}")
        ax2.plot(*p.shortened[0, :2], "o", color="k", ms=4)
        ax2.plot(*p.shortened[-1, :2], "x", color="k", ms=6)
        if len(paths) <= 12 and p.label:
            ax2.annotate(p.label, p.shortened[-1, :2], fontsize=6, xytext=(3, 3),
                         textcoords="offset points")
    ax2.set_aspect("equal", adjustable="datalim")
    ax2.autoscale_view()
    ax2.set_xlabel("x (east) [m]")
    ax2.set_ylabel("y (north) [m]")
    ax2.set_title("top view", fontsize=9)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8, loc="best")
    lo, hi = _scene_extent(scenario, [p.raw for p in paths] + [p.shortened for p in paths])
    ax3.set_xlim(lo[0], hi[0])
    ax3.set_ylim(lo[1], hi[1])
    ax3.set_zlim(lo[2], max(hi[2], 0.5))
    _set_3d_aspect(ax3, lo, hi)
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.set_title("3-D", fontsize=9)
    n = len(paths)
    same = sum(p.raw.shape == p.shortened.shape and bool(np.allclose(p.raw, p.shortened))
               for p in paths)
    note = f"; {same} unchanged (straight line free or already short)" if same else ""
    fig.suptitle(f"RRT* raw vs shortened: {n} path{'s' if n > 1 else ''}, "
                 f"{raw_len:.1f} m -> {short_len:.1f} m{note}", fontsize=10)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------- writing
def _navigation_builder(ts: Mapping[str, NDArray[Any]], rov: str,
                        max_points: int) -> tuple[tuple[str, Any], ...]:
    """``("navigation", builder)`` for a series with the navigation columns (a realistic run),
    else nothing (an ideal run's figures are what they were)."""
    from aquachat.viz.navigation import has_navigation, navigation_figure

    if not has_navigation(ts):
        return ()
    return (("navigation", partial(navigation_figure, ts, rov, max_points=max_points)),)


def write_mission_figures(
    run_dir: str | os.PathLike[str],
    *,
    formats: Sequence[str] = FIGURE_FORMATS,
    paths: Any = None,
    max_points_3d: int = MAX_POINTS_3D,
    max_points_time: int = MAX_POINTS_TIME,
) -> dict[str, Path]:
    """Write the mission figures of a run folder into ``run_dir/figures/``.

    Files: ``trajectories_3d.png``, ``trajectories_3d.html`` (interactive, offline),
    ``thrust_<ROV>.png`` and ``errors_<ROV>.png`` per ROV with a time series,
    ``navigation_<ROV>.png`` per ROV whose series has the navigation estimate (realistic
    conditions; :func:`aquachat.viz.navigation.navigation_figure`), ``rrt.png`` when RRT* paths
    are known. A figure that cannot be drawn (no path events and no
    ``paths`` given, an ROV without time series, missing columns) is skipped; the reason is
    written to ``figures/index.json`` (``{"figures": {name: file}, "skipped": {name: reason}}``).

    Parameters
    ----------
    run_dir : path
        A run folder (complete or interrupted).
    formats : sequence of str
        Subset of :data:`FIGURE_FORMATS`: ``"png"`` (matplotlib figures), ``"html"`` (plotly).
    paths : path(s), optional
        RRT* paths to draw instead of the run's path events (:data:`PATH_EVENTS`; anything
        :func:`planned_paths` accepts, e.g. ``MissionResult.paths``).
    max_points_3d, max_points_time : int
        Decimation limits (see the module docstring).

    Returns
    -------
    dict
        File name (e.g. ``"thrust_ROV2.png"``) -> path written.
    """
    fmts = tuple(formats)
    bad = [f for f in fmts if f not in FIGURE_FORMATS]
    if bad or not fmts:
        raise ValueError(f"formats = {list(fmts)!r}: each must be one of {list(FIGURE_FORMATS)} "
                         "and at least one given")
    _check_max_points(max_points_3d, 2)
    _check_max_points(max_points_time, 4)
    record = read_run(run_dir)
    out_dir = Path(run_dir) / FIGURES_DIR
    out_dir.mkdir(parents=True, exist_ok=True)
    written: dict[str, Path] = {}
    skipped: dict[str, str] = {}
    series = _all_series(record)

    if "png" in fmts:
        written["trajectories_3d.png"] = save_png(
            trajectories_figure(record, max_points=max_points_3d, series=series),
            out_dir / "trajectories_3d.png")
    if "html" in fmts:
        p = out_dir / "trajectories_3d.html"
        p.write_text(trajectories_html(record, max_points=max_points_3d, series=series),
                     encoding="utf-8")
        written[p.name] = p
    if "png" in fmts:
        for rov in record.scenario.rov_ids:
            if rov not in series:
                for stem in ("thrust", "errors"):
                    skipped[f"{stem}_{rov}.png"] = f"no time series recorded for {rov}"
                continue
            ts = series[rov]
            failed = record.scenario.rov_by_id[rov].failed_thrusters
            builders = (
                ("thrust", partial(thrust_figure, ts, rov, failed=failed,
                                   max_points=max_points_time)),
                ("errors", partial(errors_figure, ts, rov, max_points=max_points_time)),
                *_navigation_builder(ts, rov, max_points_time),
            )
            for stem, build in builders:
                name = f"{stem}_{rov}.png"
                try:
                    fig = build()
                except ValueError as err:
                    skipped[name] = str(err)
                    continue
                written[name] = save_png(fig, out_dir / name)
        drawn = planned_paths(paths) if paths is not None else paths_from_events(record)
        if drawn:
            written["rrt.png"] = save_png(rrt_figure(drawn, record.scenario), out_dir / "rrt.png")
        else:
            kinds = " or ".join(f"'{k}'" for k in PATH_EVENTS)
            skipped["rrt.png"] = (f"no {kinds} events with 'raw' and 'shortened' "
                                  "waypoints in events.jsonl (and no paths given)")
    index = {
        "figures": {k: v.name for k, v in written.items()},
        "skipped": skipped,
        "decimation": {"max_points_3d": max_points_3d, "max_points_time": max_points_time},
    }
    (out_dir / INDEX_FILE).write_text(json.dumps(index, indent=2) + "\n", encoding="utf-8")
    return written
