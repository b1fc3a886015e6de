"""Small worlds shared by tests in several folders.

Importable as ``_worlds`` from any test: ``tests/conftest.py`` has no package above it, so
pytest (default ``prepend`` import mode) puts ``tests/`` on ``sys.path`` when it loads it.
"""

from __future__ import annotations

from aquachat.world import Scenario

__all__ = ["three_cage_world", "tiny_world"]


def tiny_world() -> Scenario:
    """Two small cages (net 0 .. -2.5 m), two stations, two healthy ROVs (the executor tests'
    world; the MAS replanner's mission test flies it too)."""
    return Scenario.model_validate({
        "id": "tiny-two-cages",
        "cages": [
            {"id": "cage_1", "x": 0.0, "y": 0.0, "net_bottom": -2.5},
            {"id": "cage_2", "x": 12.0, "y": 0.0, "net_bottom": -2.5},
        ],
        "docking_stations": [
            {"id": "docking_station_1", "x": 6.0, "y": 7.0},
            {"id": "docking_station_2", "x": 6.0, "y": -7.0},
        ],
        "rovs": [
            {"id": "ROV1", "position": [-6.0, 0.0, -1.0], "battery": 100},
            {"id": "ROV2", "position": [18.0, 0.0, -1.0], "battery": 100},
        ],
    })


def three_cage_world(n_rovs: int = 2) -> Scenario:
    """Three small cages (net 0 .. -2.5 m), two stations between them, ``n_rovs`` (2 or 3)
    healthy ROVs at 100 % (the replanner's and the batched fleet step's tests)."""
    rovs = [
        {"id": "ROV1", "position": [-6.0, 0.0, -1.0], "battery": 100},
        {"id": "ROV2", "position": [18.0, 0.0, -1.0], "battery": 100},
        {"id": "ROV3", "position": [6.0, 16.0, -1.0], "battery": 100},
    ]
    if n_rovs not in (2, 3):
        raise ValueError(f"n_rovs = {n_rovs!r}: must be 2 or 3")
    return Scenario.model_validate({
        "id": f"three-cages-{n_rovs}-rovs",
        "cages": [
            {"id": "cage_1", "x": 0.0, "y": 0.0, "net_bottom": -2.5},
            {"id": "cage_2", "x": 12.0, "y": 0.0, "net_bottom": -2.5},
            {"id": "cage_3", "x": 6.0, "y": 10.0, "net_bottom": -2.5},
        ],
        "docking_stations": [
            {"id": "docking_station_1", "x": 6.0, "y": 4.0},
            {"id": "docking_station_2", "x": 6.0, "y": -7.0},
        ],
        "rovs": rovs[:n_rovs],
    })
