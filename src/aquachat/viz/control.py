"""Figures of the control benchmark (matplotlib, Agg; PNG files). No pyplot global state.

* :func:`plot_trajectory_comparison`: 3-D trajectory vs reference per condition (paper Fig.
  "trajectory_comparison").
* :func:`plot_thrust`: thrust per thruster over time, one panel per condition.
* :func:`plot_errors`: tracking error per DOF (x, y, z, yaw) over time.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from matplotlib.figure import Figure

from aquachat.vehicle.sim import SimResult
from aquachat.viz._style import THRUSTER_COLORS as _COLORS
from aquachat.viz._style import save_png as _save

__all__ = ["plot_trajectory_comparison", "plot_thrust", "plot_errors", "save_control_figures"]

def plot_trajectory_comparison(results: Mapping[str, SimResult], path: str | Path) -> Path:
    """3-D trajectories (scenario frame) of each condition against the reference (dashed)."""
    fig = Figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    first = next(iter(results.values()))
    ref = first.reference_position
    ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], "k--", lw=1.0, label="reference")
    for (name, r), c in zip(results.items(), _COLORS, strict=False):
        p = r.position
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color=c, lw=1.0, label=name)
        ax.scatter(*p[0], color="green", marker="o", s=30)
        ax.scatter(*p[-1], color="red", marker="x", s=40)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title("Helical net inspection under thruster faults")
    ax.legend(loc="upper left", fontsize=8)
    return _save(fig, Path(path))


def plot_thrust(results: Mapping[str, SimResult], path: str | Path) -> Path:
    """Actual thrust (N) of the six thrusters over time, one panel per condition."""
    n = len(results)
    fig = Figure(figsize=(9.0, 2.2 * n + 0.6))
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for ax, (name, r) in zip(axes, results.items(), strict=True):
        for j in range(r.thrust.shape[1]):
            ax.plot(r.t, r.thrust[:, j], color=_COLORS[j % 6], lw=0.8, label=f"T{j + 1}")
        ax.set_ylabel("thrust [N]")
        ax.set_title(name, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=6, fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return _save(fig, Path(path))


def plot_errors(results: Mapping[str, SimResult], path: str | Path) -> Path:
    """Tracking errors x, y, z (m) and yaw (rad) over time, one line per condition."""
    fig = Figure(figsize=(9.0, 8.0))
    axes = fig.subplots(4, 1, sharex=True)
    labels = ("e_x [m]", "e_y [m]", "e_z [m]", "e_yaw [rad]")
    for (name, r), c in zip(results.items(), _COLORS, strict=False):
        e = r.errors
        for k in range(4):
            axes[k].plot(r.t, e[:, k], color=c, lw=0.8, label=name)
    for ax, lab in zip(axes, labels, strict=True):
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return _save(fig, Path(path))


def save_control_figures(results: Mapping[str, SimResult], out_dir: str | Path) -> list[Path]:
    """Write the three figures into ``out_dir``; returns their paths."""
    out = Path(out_dir)
    if not results:
        raise ValueError("results must contain at least one SimResult")
    return [
        plot_trajectory_comparison(results, out / "trajectory_comparison.png"),
        plot_thrust(results, out / "thrust_per_thruster.png"),
        plot_errors(results, out / "tracking_errors.png"),
    ]
