"""Random planning instances for tests and benchmarks of the exact planner.

:func:`random_instance` builds a seeded world of ``n_cages`` cages on a jittered square grid
(spacing ``spacing`` m, so nets never overlap), ``n_stations`` docking stations just outside
two opposite edges of the farm, and ``n_rovs`` healthy ROVs at random depths and battery levels,
each starting outside every net's inflated volume.
All randomness comes from the ``numpy.random.Generator`` passed in.

:func:`scale_instance` builds the large worlds of the planner's time and memory budget checks
(1,000 to 4,000 cages): a regular grid whose spacing keeps every net, its inspection circle
and a margin clear of its neighbours, stations on the farm's edges and ROVs starting in the
lanes between the cages (never inside a net's inflated volume).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from aquachat.world.models import DEFAULT_NET_DIAMETER_M, NET_CLEARANCE_M, Scenario

__all__ = ["BENCHMARK_LARGE_SIZE", "BENCHMARK_SMALL_SIZES", "benchmark_worlds", "random_instance",
           "scale_instance"]

#: (ROVs, cages, stations) of the benchmarks' small random worlds (exact mode proves them).
BENCHMARK_SMALL_SIZES: tuple[tuple[int, int, int], ...] = ((3, 6, 2), (2, 7, 2))
#: (ROVs, cages, stations) of the benchmarks' large random world (the heuristic mode's).
BENCHMARK_LARGE_SIZE: tuple[int, int, int] = (10, 50, 4)


def _start_outside_nets(rng: np.random.Generator, centres: np.ndarray,
                        ext: float) -> tuple[float, float]:
    """A uniform point of ``[0, ext]^2`` (m) outside every default net inflated by
    :data:`~aquachat.world.models.NET_CLEARANCE_M` (rejection sampling: a point drawn outside
    is the one the generator drew before the world checked its ROV starts)."""
    keep_out = DEFAULT_NET_DIAMETER_M / 2.0 + NET_CLEARANCE_M
    for _ in range(10_000):
        x, y = float(rng.uniform(0.0, ext)), float(rng.uniform(0.0, ext))
        if np.min(np.hypot(centres[:, 0] - x, centres[:, 1] - y)) >= keep_out:
            return x, y
    raise RuntimeError("no ROV start outside the nets after 10,000 draws")


def random_instance(
    rng: np.random.Generator,
    n_rovs: int = 10,
    n_cages: int = 50,
    n_stations: int = 4,
    *,
    spacing: float = 12.0,
    battery_range: tuple[float, float] = (40.0, 100.0),
    instance_id: str = "random",
) -> Scenario:
    """A random world (see the module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of all randomness.
    n_rovs, n_cages, n_stations : int
        Sizes, each >= 1.
    spacing : float
        Grid spacing of the cage centres (m), >= 8 (a 5 m net plus two 3 m standoffs need 6).
    battery_range : (float, float)
        Uniform range of the initial battery levels (percent), within 0..100.
    instance_id : str
        Scenario id.

    Returns
    -------
    Scenario
    """
    _check_sizes(n_rovs, n_cages, n_stations, battery_range)
    if not spacing >= 8.0:
        raise ValueError(f"spacing = {spacing!r} m: must be >= 8 m so nets do not overlap")
    lo, hi = battery_range
    side = math.ceil(math.sqrt(n_cages))
    cells = rng.permutation(side * side)[:n_cages]
    jitter = (spacing - 8.0) / 2.0
    cages = [
        {"id": f"cage_{i + 1}",
         "x": float(spacing * (c % side) + rng.uniform(-jitter, jitter)),
         "y": float(spacing * (c // side) + rng.uniform(-jitter, jitter))}
        for i, c in enumerate(cells)
    ]
    ext = spacing * side
    south = max(jitter - 2.0, 0.0)  # south stations >= 4 m from the (jittered) first row
    stations = [
        {"id": f"docking_station_{i + 1}", "x": float(rng.uniform(0.0, ext)),
         "y": float(-rng.uniform(6.0, 10.0) - south if i % 2 else ext + rng.uniform(0.0, 4.0))}
        for i in range(n_stations)
    ]
    centres = np.array([(c["x"], c["y"]) for c in cages], dtype=float)
    rovs = []
    for i in range(n_rovs):
        x, y = _start_outside_nets(rng, centres, ext)
        rovs.append({"id": f"ROV{i + 1}", "position": [x, y, float(-rng.uniform(0.0, 3.0))],
                     "battery": float(rng.uniform(lo, hi))})
    return Scenario.model_validate(
        {"id": instance_id, "cages": cages, "docking_stations": stations, "rovs": rovs})


def scale_instance(
    rng: np.random.Generator,
    n_rovs: int = 10,
    n_cages: int = 1000,
    n_stations: int = 8,
    *,
    spacing: float = 16.0,
    battery_range: tuple[float, float] = (60.0, 100.0),
    instance_id: str = "scale",
) -> Scenario:
    """A large, well-spaced world for the planner's scale checks (module docstring).

    Cages sit on a square grid of ``spacing`` m (row-major, ids in grid order); stations are
    spread along the south and north edges, ``spacing`` m outside the grid; each ROV starts at
    the surface at a random lane crossing (the centre of a grid cell's four cages), at least
    ``spacing / sqrt(2)`` m from every cage centre.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of all randomness (ROV start cells and battery levels).
    n_rovs, n_cages, n_stations : int
        Sizes, each >= 1.
    spacing : float
        Grid spacing (m), >= 16: two 2.5 m nets, their 3 m standoff circles and a 5 m lane.
    battery_range : (float, float)
        Uniform range of the initial battery levels (percent), within 0..100.
    instance_id : str
        Scenario id.

    Returns
    -------
    Scenario
    """
    _check_sizes(n_rovs, n_cages, n_stations, battery_range)
    if not spacing >= 16.0:
        raise ValueError(f"spacing = {spacing!r} m: must be >= 16 m (nets, standoffs, lane)")
    lo, hi = battery_range
    side = math.ceil(math.sqrt(n_cages))
    rows = math.ceil(n_cages / side)
    cages = [{"id": f"cage_{i + 1}", "x": float(spacing * (i % side)),
              "y": float(spacing * (i // side))} for i in range(n_cages)]
    width = spacing * (side - 1)
    stations = []
    for i in range(n_stations):
        south = i % 2 == 0
        k = i // 2
        per_edge = math.ceil(n_stations / 2)
        stations.append({"id": f"docking_station_{i + 1}",
                         "x": float(width * (k + 0.5) / per_edge),
                         "y": float(-spacing if south else spacing * rows)})
    cells = max(1, (side - 1) * max(rows - 1, 1))
    starts = rng.choice(cells, size=n_rovs, replace=n_rovs > cells)
    rovs = [
        {"id": f"ROV{i + 1}",
         "position": [float(spacing * (c % max(side - 1, 1) + 0.5)),
                      float(spacing * (c // max(side - 1, 1) + 0.5)), 0.0],
         "battery": float(rng.uniform(lo, hi))}
        for i, c in enumerate(starts)
    ]
    return Scenario.model_validate(
        {"id": instance_id, "cages": cages, "docking_stations": stations, "rovs": rovs})


def _check_sizes(n_rovs: int, n_cages: int, n_stations: int,
                 battery_range: tuple[float, float]) -> None:
    """Refuse sizes below 1 (or not integers) and a battery range outside 0..100 %."""
    for name, v in (("n_rovs", n_rovs), ("n_cages", n_cages), ("n_stations", n_stations)):
        if int(v) != v or v < 1:
            raise ValueError(f"{name} = {v!r}: must be an integer >= 1")
    lo, hi = battery_range
    if not 0.0 <= lo <= hi <= 100.0:
        raise ValueError(f"battery_range = {battery_range!r}: must satisfy 0 <= lo <= hi <= 100")


def benchmark_worlds(seeds: Iterable[int], large_seed: int | None = None
                     ) -> list[tuple[tuple[int, int, int], int, Scenario]]:
    """The random worlds the planner benchmarks share (``bench planner``, the fleet-solver
    comparison): for each seed the :data:`BENCHMARK_SMALL_SIZES` worlds, then, unless
    ``large_seed`` is None, the :data:`BENCHMARK_LARGE_SIZE` world of that seed.

    Returns
    -------
    list of ((rovs, cages, stations), seed, Scenario)
    """
    out = [(size, int(seed), random_instance(np.random.default_rng(seed), *size))
           for seed in seeds for size in BENCHMARK_SMALL_SIZES]
    if large_seed is not None:
        out.append((BENCHMARK_LARGE_SIZE, int(large_seed),
                    random_instance(np.random.default_rng(large_seed), *BENCHMARK_LARGE_SIZE)))
    return out
