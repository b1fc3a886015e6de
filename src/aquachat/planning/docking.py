"""Docking-station rules shared by the validator and the planners (RULES.md rules 6 and 7)."""

from __future__ import annotations

import math

from aquachat.planning.controllability import is_capable
from aquachat.world.models import Scenario

__all__ = ["forced_stations", "station_capacity", "station_order_key"]


def station_capacity(scenario: Scenario) -> int:
    """Most ROVs one station may take as final station (rule 7): 1 while #ROVs <= #stations,
    else ``ceil(#ROVs / #stations)``."""
    n, m = len(scenario.rovs), len(scenario.docking_stations)
    return 1 if n <= m else math.ceil(n / m)


def station_order_key(station_id: str) -> tuple[int, str]:
    """Tie-break order of stations: by their number (``docking_station_2`` before ``_10``)."""
    tail = station_id.rsplit("_", 1)[-1]
    return (int(tail) if tail.isdigit() else 1 << 30, station_id)


def forced_stations(scenario: Scenario) -> dict[str, tuple[str, float]]:
    """Rule 6: where each ROV without 4-DOF control must dock, and how far away it is (m).

    An incapable ROV docks at once at the nearest station (3-D distance from its position, ties
    by station number). Incapable ROVs choose first, in world order, each taking the nearest
    station with room left after the earlier ones (rule 7 capacity); capable ROVs then end at
    other stations. A crippled vehicle is never sent further than it must go so that a healthy
    one can dock nearer.

    Returns
    -------
    dict
        ROV id -> (station id, distance in m), for incapable ROVs only.
    """
    cap = station_capacity(scenario)
    used: dict[str, int] = {}
    out: dict[str, tuple[str, float]] = {}
    for rov in scenario.rovs:
        if is_capable(rov.K, rov.health_factors):
            continue
        ranked = sorted(
            (round(math.dist(rov.position, s.position), 9), station_order_key(s.id), s.id)
            for s in scenario.docking_stations
        )
        free = [(d, sid) for d, _, sid in ranked if used.get(sid, 0) < cap]
        d, sid = free[0] if free else (ranked[0][0], ranked[0][2])
        used[sid] = used.get(sid, 0) + 1
        out[rov.id] = (sid, d)
    return out
