"""One source for each constant: the margins keep their order, physical constants are named once.

The four margins are different quantities that must keep an order (all in m)::

    DEFAULT_MARGIN (guidance's default cage inflation, 0.3)
        <= PATH_MARGIN_M (the executor's inflation: body radius + tracking allowance, 0.35)
        <= MIN_STANDOFF_CLEARANCE_M (clearance every valid scenario leaves its inspection
           points, 0.35)
        <= the paper world's closest inspection point (3.0 - 0.1 - 2.5 = 0.4)
        <  MAX_MARGIN (exclusive upper limit of an RRT* margin: 3.0 - 2.5 = 0.5)

Why: a path planner that inflates the nets by more than the clearance the world guarantees could
not reach an inspection point of a valid scenario; a path margin below the body radius would let
the vehicle touch a net while tracking its path exactly.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import aquachat
from aquachat.guidance.geometry import (
    DEFAULT_MARGIN,
    inflate_all,
    obstacles_from_scenario,
    point_is_free,
)
from aquachat.guidance.helix import HelixTrajectory
from aquachat.guidance.rrt import MAX_MARGIN, RRTStarParams
from aquachat.mission.config import PATH_MARGIN_M, MissionConfig
from aquachat.mission.metrics import DEFAULT_BODY_RADIUS_M
from aquachat.planning.plan import InspectNet
from aquachat.world import builtin_scenario
from aquachat.world.models import (
    CAGE_SPACING_MARGIN_M,
    DEFAULT_NET_DIAMETER_M,
    DEFAULT_STANDOFF_M,
    MIN_STANDOFF_CLEARANCE_M,
    NET_CLEARANCE_M,
    Cage,
    RuleSettings,
    Scenario,
)

SRC = Path(aquachat.__file__).parent


def _paper_closest_clearance() -> float:
    rules = RuleSettings()
    return rules.standoff - rules.standoff_tolerance - DEFAULT_NET_DIAMETER_M / 2.0


def test_margins_keep_their_order():
    closest = _paper_closest_clearance()
    assert DEFAULT_MARGIN <= PATH_MARGIN_M <= MIN_STANDOFF_CLEARANCE_M <= closest < MAX_MARGIN
    assert PATH_MARGIN_M > DEFAULT_BODY_RADIUS_M  # the body stays off the net on an exact path


def test_margin_values_are_unchanged():
    assert (DEFAULT_MARGIN, PATH_MARGIN_M, MIN_STANDOFF_CLEARANCE_M, MAX_MARGIN) == (
        0.3, 0.35, 0.35, 0.5,
    )
    assert _paper_closest_clearance() == pytest.approx(0.4)


def test_derived_margins_come_from_their_sources():
    assert MAX_MARGIN == DEFAULT_STANDOFF_M - Cage(id="cage_1", x=0.0, y=0.0).radius
    assert PATH_MARGIN_M == DEFAULT_BODY_RADIUS_M + 0.12
    assert MissionConfig().rrt.margin == PATH_MARGIN_M
    RRTStarParams(margin=PATH_MARGIN_M)  # accepted
    RRTStarParams(margin=MIN_STANDOFF_CLEARANCE_M)
    with pytest.raises(ValueError, match="margin"):
        RRTStarParams(margin=MAX_MARGIN)


def _tightest_scenario(standoff: float) -> Scenario:
    base = builtin_scenario("paper-w0").model_dump()
    base["rules"] = {**base["rules"], "standoff": standoff}
    return Scenario.model_validate(base)


def test_the_closest_inspection_point_the_world_allows_is_reachable_by_the_executor():
    tol = RuleSettings().standoff_tolerance
    radius = DEFAULT_NET_DIAMETER_M / 2.0
    standoff = radius + MIN_STANDOFF_CLEARANCE_M + tol
    scenario = _tightest_scenario(standoff)  # accepted: exactly the clearance the world demands
    with pytest.raises(ValueError, match="clear the net"):
        _tightest_scenario(standoff - 0.01)
    cage = scenario.cages[0]
    closest = standoff - tol
    inflated = inflate_all(obstacles_from_scenario(scenario), PATH_MARGIN_M)
    cyl = [(c.cx, c.cy, c.radius, c.z_top, c.z_bottom) for c in inflated]
    for z in (cage.net_top, 0.5 * (cage.net_top + cage.net_bottom), cage.net_bottom):
        assert point_is_free((cage.x + closest, cage.y, z), cyl)
    # a margin beyond the world's clearance would make that point unreachable
    wider = inflate_all(obstacles_from_scenario(scenario), MIN_STANDOFF_CLEARANCE_M + 0.01)
    cyl_wide = [(c.cx, c.cy, c.radius, c.z_top, c.z_bottom) for c in wider]
    assert not point_is_free((cage.x + closest, cage.y, -1.0), cyl_wide)


def test_starts_and_stations_the_world_allows_are_free_for_the_executor():
    """A station or ROV start exactly at the world's net clearance (the closest the geometry
    check accepts) is outside the nets as the executor's paths inflate them; and two vehicles on
    the outer inspection circles of two cages at the closest allowed spacing keep their inflated
    bodies apart."""
    assert PATH_MARGIN_M <= NET_CLEARANCE_M == MIN_STANDOFF_CLEARANCE_M
    base = builtin_scenario("paper-w0").model_dump()
    edge = DEFAULT_NET_DIAMETER_M / 2.0 + NET_CLEARANCE_M
    base["docking_stations"][0].update(x=edge, y=0.0)
    base["rovs"][0]["position"] = (0.0, -edge, -1.0)
    scenario = Scenario.model_validate(base)  # accepted: exactly at the clearance
    inflated = inflate_all(obstacles_from_scenario(scenario), PATH_MARGIN_M)
    cyl = [(c.cx, c.cy, c.radius, c.z_top, c.z_bottom) for c in inflated]
    assert point_is_free(scenario.docking_stations[0].position, cyl)
    assert point_is_free(scenario.rovs[0].position, cyl)
    rules = RuleSettings()
    outer = rules.standoff + rules.standoff_tolerance
    spacing = scenario.geometry_limits().min_cage_spacing_m
    assert spacing == 2 * outer + CAGE_SPACING_MARGIN_M
    assert spacing - 2 * outer >= 2 * PATH_MARGIN_M


def test_inspection_distance_is_defined_once():
    assert RuleSettings().standoff == DEFAULT_STANDOFF_M
    assert InspectNet("cage_1", "top-to-bottom").distance == DEFAULT_STANDOFF_M
    assert HelixTrajectory().radius == DEFAULT_STANDOFF_M
    assert Cage(id="cage_1", x=0.0, y=0.0).diameter == DEFAULT_NET_DIAMETER_M


# --------------------------------------------------------------- physical constants named once
#: literal value -> the one module (relative to src/aquachat) allowed to write it in code.
NAMED_ONCE: dict[float, tuple[str, str]] = {
    9.81: ("vehicle/params.py", "GRAVITY"),
    14.8: ("mission/battery.py", "BatteryPack.nominal_voltage_v"),
    1.45: ("vehicle/thrusters.py", "POWER_COEFF_REVERSE"),
    51.4: ("vehicle/thruster_config.py", "T200_MAX_FORWARD_N"),
    39.9: ("vehicle/thruster_config.py", "T200_MAX_REVERSE_N"),
}
#: derived values no module may write: the pack's 266.4 Wh is 14.8 V x 18 Ah.
DERIVED: dict[float, str] = {266.4: "BatteryPack.capacity_wh"}


def _code_constants(path: Path) -> set[float]:
    """Float literals in code (docstrings and comments are not code)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    docstrings = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
        and node.body
        and isinstance(node.body[0], ast.Expr)
        and isinstance(node.body[0].value, ast.Constant)
    }
    return {
        float(node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant)
        and isinstance(node.value, float)
        and id(node) not in docstrings
    }


def test_physical_constants_are_written_once():
    files = sorted(SRC.rglob("*.py"))
    assert len(files) > 30
    repeats = {}
    for value, (home, name) in NAMED_ONCE.items():
        assert value in _code_constants(SRC / home), (home, name)
        others = [
            str(f.relative_to(SRC))
            for f in files
            if f != SRC / home and value in _code_constants(f)
        ]
        if others:
            repeats[f"{value} ({name})"] = others
    for value, name in DERIVED.items():
        written = [str(f.relative_to(SRC)) for f in files if value in _code_constants(f)]
        if written:
            repeats[f"{value} ({name})"] = written
    assert repeats == {}
