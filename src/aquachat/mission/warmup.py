"""Compile (or load from numba's cache) the mission's kernels before a timed run.

numba compiles a kernel at its first call. The kernels carry ``cache=True``, so the machine code
is written once (beside the package, or in numba's user-wide cache directory when the package
folder is read-only, or in ``NUMBA_CACHE_DIR``) and later processes only load it. The first run
after an install still compiles, and without a warm-up that happens inside the executor's timed
loop, so its real-time factor would count the compiler. :func:`warm_up_kernels` flies a tiny
two-ROV, two-cage mission with the caller's settings (same conditions, detector and separation
monitor: the same kernel signatures) once per process and returns how long it took: the run's
``startup_s``. The warm-up has its own generator; it draws nothing from the caller's, so a
seeded run is the same with or without it.

In ideal conditions that mission runs the batched fleet kernels (:mod:`aquachat.mission.batch`:
the per-step control and detection and the multi-step ``fleet_steps``); the detector's own
``update``, which the batch hands a vehicle only when it declares something, is called once on
a healthy vehicle's telemetry too (:func:`_warm_up_detector`), so a first fault in the timed
loop does not compile it.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from aquachat.mission.config import MissionConfig
from aquachat.world.models import Scenario

__all__ = ["WARM_UP_SCENARIO", "warm_up_kernels"]

#: The warm-up world: two healthy ROVs, one cage each, a station each, far apart.
WARM_UP_SCENARIO: dict[str, object] = {
    "id": "warm-up",
    "cages": [{"id": "cage_1", "x": 0.0, "y": 0.0}, {"id": "cage_2", "x": 30.0, "y": 0.0}],
    "docking_stations": [{"id": "docking_station_1", "x": -8.0, "y": -6.0},
                         {"id": "docking_station_2", "x": 38.0, "y": -6.0}],
    "rovs": [{"id": "ROV1", "position": [-8.0, -2.0, -1.0], "battery": 100.0},
             {"id": "ROV2", "position": [38.0, -2.0, -1.0], "battery": 100.0}],
}

_WARMED: set[str] = set()


def warm_up_kernels(config: MissionConfig | None = None) -> float:
    """Fly the warm-up mission once per process and conditions kind; wall seconds it took.

    Parameters
    ----------
    config : MissionConfig, optional
        The settings of the run to come (default: the defaults). The warm-up keeps them but for
        a one-turn helix (pitch 5 m at 0.5 m/s) and no recording, so it is short.

    Returns
    -------
    float
        Wall-clock seconds of the warm-up (compilation or cache loading and a short flight);
        0.0 when this process has already warmed up for these conditions.
    """
    from aquachat.mission.executor import run_mission
    from aquachat.planning.exact import plan_exact
    from aquachat.planning.intent import MissionIntent

    cfg = config or MissionConfig()
    key = cfg.conditions
    if key in _WARMED:
        return 0.0
    t0 = time.perf_counter()
    world = Scenario.model_validate(WARM_UP_SCENARIO)
    intent = MissionIntent.inspect_all(world)
    plan = plan_exact(world, intent).plan
    short = replace(cfg, helix_pitch=5.0, helix_speed=0.5)
    run_mission(world, plan, intent=intent, rng=np.random.default_rng(0), config=short)
    if cfg.detection == "detector":
        _warm_up_detector(cfg)
    _WARMED.add(key)
    return time.perf_counter() - t0


def _warm_up_detector(cfg: MissionConfig) -> None:
    """One :meth:`FaultDetector.update` (and telemetry sample) of a hovering healthy vehicle:
    the per-vehicle detector path the batch falls back to (compiled or loaded here)."""
    from aquachat.mission.detection import DetectorParams, FaultDetector
    from aquachat.mission.telemetry import TelemetryModel

    params = cfg.detector_params if cfg.detector_params is not None else DetectorParams()
    detector = FaultDetector(params, cfg.dt * cfg.telemetry_every)
    thrust = np.zeros(6)
    telemetry = TelemetryModel().measure(thrust, thrust, np.ones(6), np.random.default_rng(0))
    detector.update(0.0, thrust, telemetry)
