"""Worlds are checked when loaded: strict numbers, cages apart, stations and ROV starts clear.

Issue 10, "Worlds not checked": overlapping cages, a station inside a cage, an ROV starting
inside a net or below the seabed were accepted (and got "VALID" plans); ``battery: true``, YAML
``yes`` and ``"40"`` were coerced to numbers. Each is refused here as written, with the field
path, the value and the rule (ids and distances); every limit has an accept and a reject case
1 mm either side; a property test compares the check with a brute-force pairwise one.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from aquachat.cli import app
from aquachat.world import Scenario, ScenarioError, builtin_scenario, parse_scenario
from aquachat.world.checks import (
    BRUTE_FORCE_MAX,
    MAX_REPORTED_PROBLEMS,
    close_pairs,
    points_in_cylinders,
)
from aquachat.world.io import load_scenario_file
from aquachat.world.models import (
    CAGE_SPACING_MARGIN_M,
    MIN_STANDOFF_CLEARANCE_M,
    NET_CLEARANCE_M,
    RuleSettings,
)
from aquachat.world.registry import KNOWN_SCENARIO_IDS

MM = 1e-3

W0_YAML = """\
id: paper-w0-test
cages:
  - {id: cage_1, x: 0, y: 0}
  - {id: cage_2, x: 20, y: 20}
  - {id: cage_3, x: 20, y: -20}
  - {id: cage_4, x: -20, y: 20}
  - {id: cage_5, x: -20, y: -20}
docking_stations:
  - {id: docking_station_1, x: 10, y: 0}
  - {id: docking_station_2, x: 25, y: 25}
rovs:
  - {id: ROV1, position: [2, 4, -1], battery: 40, faulty_thrusters: [1]}
  - {id: ROV2, position: [25, 10, -2], battery: 100}
"""


def _w0() -> dict:
    return builtin_scenario("paper-w0").model_dump(mode="json")


def _refusal(doc: dict) -> str:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(doc, "world.yaml")
    return str(info.value)


def _yaml_file(tmp_path: Path, old: str, new: str) -> Path:
    assert old in W0_YAML
    p = tmp_path / "world.yaml"
    p.write_text(W0_YAML.replace(old, new), encoding="utf-8")
    return p


def _min_spacing() -> float:
    r = RuleSettings()
    return 2.0 * (r.standoff + r.standoff_tolerance) + CAGE_SPACING_MARGIN_M


# ------------------------------------------------------------------- the issue's cases as written
def test_the_unmodified_world_loads(tmp_path):
    p = tmp_path / "world.yaml"
    p.write_text(W0_YAML, encoding="utf-8")
    assert load_scenario_file(p).cage_ids == builtin_scenario("paper-w0").cage_ids


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        pytest.param(
            "{id: cage_2, x: 20, y: 20}", "{id: cage_2, x: 3, y: -2}",
            ["cages[1]: value [3.0, -2.0]", "cages cage_1 and cage_2 overlap",
             "centres 3.606 m apart, need >= 6.900 m",
             "(2 × (3 m standoff + 0.1 m tolerance) + 0.7 m margin)"],
            id="overlapping-cages"),
        pytest.param(
            "{id: docking_station_1, x: 10, y: 0}", "{id: docking_station_1, x: 0.5, y: 0}",
            ["docking_stations[0]: value [0.5, 0.0]",
             "docking station docking_station_1 is inside the inflated net of cage_1",
             "0.500 m from its centre, need >= 2.850 m (net radius 2.5 m + 0.35 m clearance)"],
            id="station-inside-a-cage"),
        pytest.param(
            "position: [2, 4, -1]", "position: [0, 1, -2]",
            ["rovs[0].position: value [0.0, 1.0, -2.0]",
             "ROV ROV1 starts inside the inflated net of cage_1",
             "1.000 m from its centre at z = -2 m, need >= 2.850 m",
             "z outside -5.35 .. 0.35 m"],
            id="rov-start-inside-a-net"),
        pytest.param(
            "position: [25, 10, -2]", "position: [25, 10, -40]",
            ["rovs[1].position: value [25.0, 10.0, -40.0]",
             "ROV ROV2 starts below the seabed: z = -40 m, workspace.seabed_z is -30 m"],
            id="rov-below-the-seabed"),
        pytest.param(
            "battery: 40", "battery: true",
            ["rovs[0].battery: value true: must be a number, not a boolean"],
            id="battery-true"),
        pytest.param(
            "battery: 40", "battery: yes",
            ["rovs[0].battery: value true: must be a number, not a boolean",
             "YAML reads yes/no/on/off/true/false as booleans"],
            id="battery-yes"),
        pytest.param(
            "battery: 40", 'battery: "40"',
            ['rovs[0].battery: value "40": must be a number, not a string'],
            id="battery-string-40"),
    ],
)
def test_the_issues_worlds_are_refused_naming_path_value_and_rule(tmp_path, old, new, expected):
    p = _yaml_file(tmp_path, old, new)
    with pytest.raises(ScenarioError) as info:
        load_scenario_file(p)
    text = str(info.value)
    assert str(p) in text
    assert len(info.value.problems) == 1, text
    for fragment in expected:
        assert fragment in text, text


def test_the_command_line_refuses_an_overlapping_world_before_planning(tmp_path):
    p = _yaml_file(tmp_path, "{id: cage_2, x: 20, y: 20}", "{id: cage_2, x: 3, y: -2}")
    res = CliRunner().invoke(app, ["plan", "Inspect all fish nets", "--scenario", str(p)])
    assert res.exit_code == 2, res.output
    assert "cages cage_1 and cage_2 overlap" in res.stderr
    assert "VALID" not in res.stdout


def test_a_duplicate_key_is_refused_not_the_last_one_kept(tmp_path):
    """``"battery": 40, "battery": 100`` silently gave 100; the strict readers of
    :mod:`aquachat._input` refuse it with the field path, in YAML and in JSON."""
    p = _yaml_file(tmp_path, "battery: 40", "battery: 40, battery: 100")
    with pytest.raises(ScenarioError, match=r"rovs\[0\]\.battery: duplicate key 'battery'"):
        load_scenario_file(p)
    doc = json.dumps(_w0()).replace('"battery": 40.0', '"battery": 40, "battery": 100', 1)
    assert doc.count('"battery"') == 3
    q = tmp_path / "world.json"
    q.write_text(doc, encoding="utf-8")
    with pytest.raises(ScenarioError, match=r"rovs\[0\]\.battery: duplicate key 'battery'"):
        load_scenario_file(q)


def test_json_booleans_and_strings_are_refused_too(tmp_path):
    doc = _w0()
    doc["rovs"][1]["battery"] = True
    doc["rovs"][0]["position"] = ["2", 4, -1]
    p = tmp_path / "world.json"
    p.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario_file(p)
    text = str(info.value)
    assert "rovs[1].battery: value true: must be a number, not a boolean" in text
    assert 'rovs[0].position[0]: value "2": must be a number, not a string' in text


@pytest.mark.parametrize(
    ("path", "value", "fragment"),
    [
        (("rovs", 0, "faulty_thrusters"), [True], "rovs[0].faulty_thrusters[0]: value true"),
        (("rovs", 0, "faulty_thrusters"), ["2"], 'rovs[0].faulty_thrusters[0]: value "2"'),
        (("rovs", 1, "health"), [1, 1, 1, 1, 1, False], "rovs[1].health[5]: value false"),
        (("cages", 0, "diameter"), "5", 'cages[0].diameter: value "5"'),
        (("cages", 0, "x"), False, "cages[0].x: value false"),
        (("version",), True, "version: value true"),
        (("version",), "1", 'version: value "1"'),
        (("rules", "standoff"), "3.0", 'rules.standoff: value "3.0"'),
        (("rules", "min_battery"), True, "rules.min_battery: value true"),
        (("workspace", "seabed_z"), "-30", 'workspace.seabed_z: value "-30"'),
    ],
)
def test_no_field_coerces_booleans_or_strings_to_numbers(path, value, fragment):
    doc = _w0()
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    text = _refusal(doc)
    assert fragment in text and "must be a number" in text, text


def test_integers_are_still_fine_for_floats():
    doc = _w0()
    doc["rovs"][0].update(position=[2, 4, -1], battery=40)
    doc["cages"][0].update(x=0, y=0, diameter=5)
    doc["rules"] = {"standoff": 3, "inspection_cost": 25}
    sc = parse_scenario(doc)
    assert sc.rovs[0].battery == 40.0 and isinstance(sc.rovs[0].battery, float)
    assert sc.rovs[0].position == (2.0, 4.0, -1.0)
    assert sc.rules.standoff == 3.0


# ---------------------------------------------------------------------------------- the limits
@pytest.mark.parametrize("angle", [0.0, 0.7, math.pi / 2])
def test_cages_exactly_at_the_minimum_spacing_are_accepted(angle):
    need = _min_spacing()
    assert need == pytest.approx(6.9)
    for delta, ok in ((0.0, True), (MM, True), (-MM, False)):
        doc = _w0()
        doc["cages"][1].update(x=(need + delta) * math.cos(angle),
                               y=(need + delta) * math.sin(angle))
        doc["docking_stations"][0].update(x=-10.0, y=0.0)
        doc["rovs"][0]["position"] = [-4.0, -4.0, -1.0]
        if ok:
            parse_scenario(doc)
        else:
            text = _refusal(doc)
            assert "cages cage_1 and cage_2 overlap: centres 6.899 m apart" in text, text


def test_the_spacing_follows_the_rule_settings():
    doc = _w0()
    doc["rules"] = {"standoff": 4.0, "standoff_tolerance": 0.2}
    need = 2 * (4.0 + 0.2) + CAGE_SPACING_MARGIN_M
    doc["cages"][1].update(x=need - MM, y=0.0)
    doc["docking_stations"][0].update(x=-10.0, y=0.0)
    doc["rovs"][0]["position"] = [-4.0, -4.0, -1.0]
    assert "need >= 9.100 m (2 × (4 m standoff + 0.2 m tolerance) + 0.7 m margin)" in _refusal(doc)
    doc["cages"][1]["x"] = need
    parse_scenario(doc)


def test_a_station_exactly_at_the_inflated_radius_is_accepted():
    edge = 2.5 + NET_CLEARANCE_M
    for delta, ok in ((0.0, True), (MM, True), (-MM, False)):
        doc = _w0()
        doc["docking_stations"][0].update(x=0.0, y=-(edge + delta))
        if ok:
            parse_scenario(doc)
        else:
            assert "2.849 m from its centre, need >= 2.850 m" in _refusal(doc)


def test_a_station_above_a_submerged_net_is_clear_only_beyond_the_clearance():
    doc = _w0()
    doc["docking_stations"][0].update(x=0.0, y=0.0)
    doc["cages"][0].update(net_top=-NET_CLEARANCE_M, net_bottom=-5.0)
    parse_scenario(doc)  # the surface is exactly the clearance above the net top
    doc["cages"][0]["net_top"] = -NET_CLEARANCE_M + MM
    assert "docking_station_1 is inside the inflated net of cage_1" in _refusal(doc)


@pytest.mark.parametrize(
    ("position", "ok"),
    [
        ((2.85, 0.0, -1.0), True),  # radially at the inflated radius
        ((2.851, 0.0, -1.0), True),
        ((2.849, 0.0, -1.0), False),
        ((0.0, 0.0, -5.0 - NET_CLEARANCE_M), True),  # under the net by the clearance
        ((0.0, 0.0, -5.0 - NET_CLEARANCE_M - MM), True),
        ((0.0, 0.0, -5.0 - NET_CLEARANCE_M + MM), False),
    ],
)
def test_an_rov_start_at_the_inflated_net(position, ok):
    doc = _w0()
    doc["rovs"][0]["position"] = list(position)
    if ok:
        parse_scenario(doc)
    else:
        assert "ROV ROV1 starts inside the inflated net of cage_1" in _refusal(doc)


def test_an_rov_at_the_seabed_is_accepted_below_it_refused():
    doc = _w0()
    doc["workspace"] = {"seabed_z": -30.0}
    doc["rovs"][1]["position"] = [25.0, 10.0, -30.0]
    parse_scenario(doc)
    doc["rovs"][1]["position"] = [25.0, 10.0, -30.0 - MM]
    assert "ROV ROV2 starts below the seabed: z = -30.001 m" in _refusal(doc)


def test_a_net_reaching_below_the_seabed_is_refused():
    doc = _w0()
    doc["workspace"] = {"seabed_z": -12.0}
    doc["cages"][3]["net_bottom"] = -12.0
    parse_scenario(doc)
    doc["cages"][3]["net_bottom"] = -12.0 - MM
    text = _refusal(doc)
    assert "cages[3].net_bottom: value -12.001" in text
    assert "the net of cage_4 reaches below the seabed" in text


def test_the_clearances_are_the_worlds_rule_constants():
    assert NET_CLEARANCE_M == MIN_STANDOFF_CLEARANCE_M
    assert CAGE_SPACING_MARGIN_M == 2 * MIN_STANDOFF_CLEARANCE_M


# ---------------------------------------------------------------------------- every problem shown
def test_every_problem_is_one_line_naming_both_ids():
    doc = _w0()
    doc["cages"][1].update(x=3.0, y=0.0)
    doc["cages"][2].update(x=0.0, y=3.0)
    doc["docking_stations"][1].update(x=-20.5, y=-20.0)
    doc["rovs"][1]["position"] = [-20.0, 21.0, -3.0]
    problems = pytest.raises(ScenarioError, parse_scenario, doc).value.problems
    assert len(problems) == 6, problems
    joined = "\n".join(problems)
    for pair in ("cage_1 and cage_2", "cage_1 and cage_3", "cage_2 and cage_3"):
        assert f"cages {pair} overlap" in joined
    assert "docking_station_2 is inside the inflated net of cage_5" in joined
    assert "ROV ROV2 starts inside the inflated net of cage_4" in joined


def test_a_crowded_world_lists_the_first_problems_and_counts_the_rest():
    cages = [{"id": f"cage_{i + 1}", "x": float(i), "y": 0.0} for i in range(40)]
    doc = {"id": "crowded", "cages": cages,
           "docking_stations": [{"id": "docking_station_1", "x": 0.0, "y": 50.0}],
           "rovs": [{"id": "ROV1", "position": [0.0, 40.0, -1.0], "battery": 100}]}
    problems = pytest.raises(ScenarioError, parse_scenario, doc).value.problems
    n_pairs = sum(1 for i in range(40) for j in range(i + 1, 40) if j - i < _min_spacing())
    assert len(problems) == MAX_REPORTED_PROBLEMS + 1
    assert problems[-1].startswith(f"cages: value {float(n_pairs - MAX_REPORTED_PROBLEMS)}")
    assert "more overlapping cage pairs not listed" in problems[-1]


def test_every_built_in_world_loads():
    for sid in KNOWN_SCENARIO_IDS:
        sc = builtin_scenario(sid)
        assert Scenario.model_validate(sc.model_dump()) == sc


# ------------------------------------------------------------------------------ property tests
def _brute_force_problems(doc: dict) -> list[str]:
    """The field paths the rules of :mod:`aquachat.world.checks` refuse, found by plain pairwise
    loops (one entry per problem: a pair of cages on the later cage)."""
    rules = RuleSettings(**doc.get("rules", {}))
    seabed = doc.get("workspace", {}).get("seabed_z", -30.0)
    need = 2 * (rules.standoff + rules.standoff_tolerance) + 2 * MIN_STANDOFF_CLEARANCE_M
    c = MIN_STANDOFF_CLEARANCE_M
    tol = 1e-9
    cages = doc["cages"]
    out: list[str] = []
    for k, cage in enumerate(cages):
        if cage.get("net_bottom", -5.0) < seabed - tol:
            out.append(f"cages[{k}].net_bottom")
    for r, rov in enumerate(doc["rovs"]):
        if rov["position"][2] < seabed - tol:
            out.append(f"rovs[{r}].position")
    for i in range(len(cages)):
        for j in range(i + 1, len(cages)):
            d = math.dist((cages[i]["x"], cages[i]["y"]), (cages[j]["x"], cages[j]["y"]))
            if d < need - tol:
                out.append(f"cages[{j}]")
    points = [(f"docking_stations[{k}]", s["x"], s["y"], 0.0)
              for k, s in enumerate(doc["docking_stations"])]
    points += [(f"rovs[{k}].position", *r["position"]) for k, r in enumerate(doc["rovs"])]
    for path, x, y, z in points:
        for cage in cages:
            radius = cage.get("diameter", 5.0) / 2
            top, bottom = cage.get("net_top", 0.0), cage.get("net_bottom", -5.0)
            d = math.dist((x, y), (cage["x"], cage["y"]))
            if d < radius + c - tol and bottom - c + tol < z < top + c - tol:
                out.append(path)
    return sorted(out)


_coord = st.floats(-25.0, 25.0, allow_nan=False).map(lambda v: round(v, 3))


@settings(max_examples=150, deadline=None)
@given(
    # at most 6 cages: 15 pairs, 18 station-net and ROV-net overlaps, all under the listing cap
    cage_xy=st.lists(st.tuples(_coord, _coord), min_size=1, max_size=6),
    diameters=st.lists(st.sampled_from([2.0, 4.0, 5.0]), min_size=6, max_size=6),
    bottoms=st.lists(st.sampled_from([-5.0, -10.0, -20.0, -31.0]), min_size=6, max_size=6),
    station_xy=st.lists(st.tuples(_coord, _coord), min_size=1, max_size=3),
    rov_xyz=st.lists(st.tuples(_coord, _coord, st.sampled_from([0.0, -1.0, -5.3, -12.0, -30.5])),
                     min_size=1, max_size=3),
    spread=st.sampled_from([1.0, 2.0, 4.0]),
)
def test_random_worlds_are_accepted_iff_the_brute_force_check_accepts_them(
    cage_xy, diameters, bottoms, station_xy, rov_xyz, spread
):
    doc = {
        "id": "random",
        "cages": [{"id": f"cage_{k + 1}", "x": x * spread, "y": y * spread,
                   "diameter": diameters[k], "net_bottom": bottoms[k]}
                  for k, (x, y) in enumerate(cage_xy)],
        "docking_stations": [{"id": f"docking_station_{k + 1}", "x": x * spread, "y": y * spread}
                             for k, (x, y) in enumerate(station_xy)],
        "rovs": [{"id": f"ROV{k + 1}", "position": [x * spread, y * spread, z], "battery": 50}
                 for k, (x, y, z) in enumerate(rov_xyz)],
    }
    expected = _brute_force_problems(doc)
    event("accepted" if not expected else "refused")
    if not expected:
        parse_scenario(doc)
        return
    with pytest.raises(ScenarioError) as info:
        parse_scenario(doc)
    found = sorted(line.split(": value ")[0] for line in info.value.problems)
    assert found == expected, info.value.problems


def test_the_kd_tree_search_agrees_with_the_dense_one():
    rng = np.random.default_rng(7)
    xy = rng.uniform(0.0, 300.0, size=(3 * BRUTE_FORCE_MAX, 2))
    tree = close_pairs(xy, 6.9)
    i, j = np.triu_indices(len(xy), k=1)
    d = np.hypot(*(xy[i] - xy[j]).T)
    dense = np.column_stack([i, j])[d < 6.9 - 1e-9]
    assert len(dense) > 10
    np.testing.assert_array_equal(tree, dense)
    pts = np.column_stack([rng.uniform(0.0, 300.0, size=(400, 2)), rng.uniform(-6, 0, 400)])
    radius = rng.uniform(1.0, 4.0, size=len(xy))
    top, bottom = np.zeros(len(xy)), np.full(len(xy), -5.0)
    found = points_in_cylinders(pts, xy, radius, top, bottom)  # 400 x 768 > 256^2: the tree
    dd = np.hypot(pts[:, None, 0] - xy[None, :, 0], pts[:, None, 1] - xy[None, :, 1])
    inside = (dd < radius[None, :] - 1e-9) & (pts[:, None, 2] < -1e-9) & (pts[:, None, 2] > -5.0)
    assert inside.sum() > 10
    np.testing.assert_array_equal(found, np.argwhere(inside))


# ------------------------------------------------------------------------------------ the scale
def _grid_world(n: int, spacing: float) -> dict:
    side = math.ceil(math.sqrt(n))
    return {
        "id": "grid",
        "cages": [{"id": f"cage_{k + 1}", "x": spacing * (k % side), "y": spacing * (k // side)}
                  for k in range(n)],
        "docking_stations": [{"id": "docking_station_1", "x": -spacing, "y": 0.0}],
        "rovs": [{"id": f"ROV{k + 1}", "position": [spacing * (k + 0.5), spacing / 2, -1.0],
                  "battery": 100} for k in range(10)],
    }


def test_a_4000_cage_world_loads_quickly_and_one_overlap_in_it_is_found():
    doc = _grid_world(4000, 12.0)
    parse_scenario(doc)  # warm (scipy.spatial is imported on the first large world)
    start = time.perf_counter()
    sc = parse_scenario(doc)
    elapsed = time.perf_counter() - start
    assert len(sc.cages) == 4000
    assert elapsed < 2.0, elapsed  # about 0.05 s on one core; generous for a shared machine
    doc["cages"][2500]["x"] = doc["cages"][2501]["x"] - 6.0  # cage_2501 6 m from cage_2502
    problems = pytest.raises(ScenarioError, parse_scenario, doc).value.problems
    later = doc["cages"][2501]
    assert problems == [
        f"cages[2501]: value [{later['x']:.1f}, {later['y']:.1f}]: cages cage_2501 and cage_2502 "
        "overlap: centres 6.000 m apart, need >= 6.900 m "
        "(2 × (3 m standoff + 0.1 m tolerance) + 0.7 m margin)"
    ]
