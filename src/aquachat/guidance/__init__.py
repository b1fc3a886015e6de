"""aquachat.guidance: timed reference trajectories (helix, polyline) in the scenario frame."""

from aquachat.guidance.helix import HelixTrajectory
from aquachat.guidance.trajectory import (
    HoldTrajectory,
    PolylineTrajectory,
    SequenceTrajectory,
    Trajectory,
    TrajectorySample,
)

__all__ = [
    "HelixTrajectory",
    "HoldTrajectory",
    "PolylineTrajectory",
    "SequenceTrajectory",
    "Trajectory",
    "TrajectorySample",
]

# --- path planning (RRT* with shortening, exact shortest path, trapezoidal timing) ---
from aquachat.guidance.geometry import (  # noqa: E402
    DEFAULT_MARGIN,
    Bounds,
    Cylinder,
    obstacles_from_scenario,
)
from aquachat.guidance.rrt import (  # noqa: E402
    Path,
    PlanningError,
    RRTStarParams,
    plan_path,
    shorten_path,
    tighten_path,
)
from aquachat.guidance.shortest import ShortestPath, shortest_path  # noqa: E402
from aquachat.guidance.timing import TrapezoidalPolylineTrajectory  # noqa: E402

__all__ += [
    "DEFAULT_MARGIN",
    "Bounds",
    "Cylinder",
    "Path",
    "PlanningError",
    "RRTStarParams",
    "ShortestPath",
    "TrapezoidalPolylineTrajectory",
    "obstacles_from_scenario",
    "plan_path",
    "shorten_path",
    "shortest_path",
    "tighten_path",
]
