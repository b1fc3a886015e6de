"""Shared matplotlib helpers of the figure modules (Agg canvas, no pyplot global state)."""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["DPI", "ROV_COLORS", "THRUSTER_COLORS", "rov_color", "save_png"]

DPI: int = 120
"""Resolution of every PNG, dots per inch."""

THRUSTER_COLORS: tuple[str, ...] = (
    "tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
)
"""One colour per thruster 1..6 (also used for conditions in the control figures)."""

ROV_COLORS: tuple[str, ...] = (
    "tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:pink",
)
"""ROV colours in order (ROV1 red, ROV2 blue, as in the paper's Fig. "plan_3d")."""


def rov_color(k: int) -> str:
    """Colour of the ``k``-th ROV (0-based), cycling through :data:`ROV_COLORS`."""
    return ROV_COLORS[k % len(ROV_COLORS)]


def save_png(fig: Figure, path: Path, dpi: int = DPI) -> Path:
    """Render ``fig`` on an Agg canvas and write it as PNG to ``path`` (parents created)."""
    FigureCanvasAgg(fig)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, format="png")
    return path
