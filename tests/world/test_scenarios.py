"""World model and scenario files: CASES.md worlds, refusals that name field, value and rule."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aquachat.world import (
    BLUEROV2_K_ROWS,
    BUILTIN_SCENARIO_IDS,
    Scenario,
    ScenarioError,
    builtin_scenario,
    dump_scenario,
    list_scenarios,
    load_scenario_file,
    parse_scenario,
    resolve_scenario,
    scenario_json_schema,
)

W0_CAGES = {
    "cage_1": (0, 0),
    "cage_2": (20, 20),
    "cage_3": (20, -20),
    "cage_4": (-20, 20),
    "cage_5": (-20, -20),
}


def test_every_cases_world_is_built_in():
    assert set(BUILTIN_SCENARIO_IDS) == {
        "paper-w0", "paper-w4", "paper-s1", "paper-s2", "paper-s3", "paper-s4", "paper-final",
    }
    assert [r.id for r in list_scenarios()] == list(BUILTIN_SCENARIO_IDS)


def test_w0_matches_the_paper_prompt():
    w0 = builtin_scenario("paper-w0")
    assert {c.id: (c.x, c.y) for c in w0.cages} == W0_CAGES
    assert all(c.diameter == 5 and c.net_top == 0 and c.net_bottom == -5 for c in w0.cages)
    assert {s.id: (s.x, s.y) for s in w0.docking_stations} == {
        "docking_station_1": (10, 0),
        "docking_station_2": (25, 25),
    }
    r1, r2 = w0.rov_by_id["ROV1"], w0.rov_by_id["ROV2"]
    assert r1.position == (2, 4, -1) and r1.battery == 40 and r1.faulty_thrusters == (1,)
    assert r2.position == (25, 10, -2) and r2.battery == 100 and r2.faulty_thrusters == ()
    np.testing.assert_array_equal(r1.K, np.array(BLUEROV2_K_ROWS))
    np.testing.assert_array_equal(r1.health_factors, [0, 1, 1, 1, 1, 1])


@pytest.mark.parametrize(
    ("sid", "rov", "battery", "faulty"),
    [
        ("paper-s1", "ROV2", 50, ()),
        ("paper-s2", "ROV1", 100, ()),
        ("paper-s3", "ROV1", 100, (2, 5)),
        ("paper-s4", "ROV1", 40, (2, 4, 5)),
        ("paper-w4", "ROV2", 100, (5,)),
        ("paper-final", "ROV1", 100, ()),
        ("paper-final", "ROV2", 100, (2, 5)),
    ],
)
def test_variants_change_only_what_cases_says(sid, rov, battery, faulty):
    s, w0 = builtin_scenario(sid), builtin_scenario("paper-w0")
    r = s.rov_by_id[rov]
    assert (r.battery, r.faulty_thrusters) == (battery, faulty)
    assert r.position == w0.rov_by_id[rov].position
    assert s.station_by_id == w0.station_by_id


def test_w4_has_two_deep_cages():
    w4 = builtin_scenario("paper-w4")
    assert {c.id for c in w4.cages if c.depth > 5} == {"cage_4", "cage_5"}
    assert w4.cage_by_id["cage_4"].net_bottom == -10


def test_vehicle_package_uses_the_same_matrix():
    from aquachat.vehicle.thruster_config import BLUEROV2_K

    np.testing.assert_array_equal(np.asarray(BLUEROV2_K), np.array(BLUEROV2_K_ROWS))


def _w0_doc() -> dict:
    return builtin_scenario("paper-w0").model_dump(mode="json")


def _set(path: str, value):  # noqa: ANN001, ANN202
    """A mutation that sets doc[...path...] = value (path like 'rovs.0.battery')."""

    def apply(doc: dict) -> None:
        *parents, last = path.split(".")
        node = doc
        for key in parents:
            node = node[int(key)] if key.isdigit() else node[key]
        node[int(last) if last.isdigit() else last] = value

    return apply


@pytest.mark.parametrize(
    ("mutate", "expected"),
    [
        (_set("colour", "red"), ["colour: unknown key"]),
        (_set("cages.0.diameter", -5), ["cages[0].diameter: value -5", "greater than 0"]),
        (_set("rovs.0.battery", 140), ["rovs[0].battery: value 140", "100"]),
        (_set("rovs.1.faulty_thrusters", [7]), ["rovs[1].faulty_thrusters[0]: value 7", "6"]),
        (_set("cages.1.id", "cage_1"), ["cages[1].id: value 'cage_1': duplicate id"]),
        (_set("rovs.0.battery", "full"), ['rovs[0].battery: value "full"', "number"]),
        (_set("rovs.0.position", [0, 0, 3]), ["rovs[0].position", "above the surface"]),
        (_set("cages.0.net_bottom", 1), ["cages[0].net_bottom: value 1"]),
        (_set("rovs.0.faulty_thrusters", [2, 2]), ["rovs[0].faulty_thrusters", "repeat"]),
        (_set("rovs.0.health", [1, 1, 1, 1, 1, 1.5]), ["rovs[0].health[5]: value 1.5"]),
        (_set("cages.0.id", "pen one"), ['cages[0].id: value "pen one"']),
        (_set("cages.0.x", float("nan")), ["cages[0].x"]),
        (lambda d: d.pop("rovs"), ["rovs: required field is missing"]),
    ],
)
def test_bad_scenarios_are_refused_naming_field_value_and_rule(mutate, expected):
    doc = _w0_doc()
    mutate(doc)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(doc, "test.yaml")
    text = str(info.value)
    assert "test.yaml" in text
    for fragment in expected:
        assert fragment in text, text


def test_several_problems_are_all_reported():
    doc = _w0_doc()
    doc["rovs"][0]["battery"] = 140
    doc["rovs"][1]["battery"] = -1
    with pytest.raises(ScenarioError) as info:
        parse_scenario(doc)
    assert len(info.value.problems) == 2


def test_files_round_trip_and_load(tmp_path):
    for sid in BUILTIN_SCENARIO_IDS:
        s = builtin_scenario(sid)
        for fmt in ("yaml", "json"):
            p = tmp_path / f"{sid}.{fmt}"
            p.write_text(dump_scenario(s, fmt))
            assert load_scenario_file(p) == s
            assert resolve_scenario(str(p)) == s


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read file"):
        load_scenario_file(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ScenarioError, match="not valid json"):
        load_scenario_file(bad)
    lst = tmp_path / "list.yaml"
    lst.write_text("- 1\n- 2\n")
    with pytest.raises(ScenarioError, match="expected a mapping"):
        load_scenario_file(lst)


def test_resolve_ids_and_versions():
    assert resolve_scenario(None).id == "paper-w0"
    assert resolve_scenario("paper-s3@1").id == "paper-s3"
    with pytest.raises(ScenarioError, match="version"):
        resolve_scenario("paper-s3@7")
    with pytest.raises(ScenarioError, match="not a built-in scenario id"):
        resolve_scenario("paper-s9")


def test_json_schema_is_exported_and_describes_fields():
    schema = scenario_json_schema()
    json.dumps(schema)
    assert schema["title"] == "aquachat scenario"
    assert {"cages", "docking_stations", "rovs"} <= set(schema["properties"])
    assert schema["additionalProperties"] is False


def test_rule_settings_derived_values():
    s = builtin_scenario("paper-w0")
    assert s.rules.inspections_per_charge == 3  # (100 - 10) / 25
    lo, hi = s.bounds()
    assert hi[2] == 0 and lo[2] == s.workspace.seabed_z
    assert lo[0] < -22.5 and hi[0] > 25


@settings(max_examples=40, deadline=None)
@given(
    cages=st.lists(
        st.tuples(
            st.floats(-1e3, 1e3, allow_nan=False),
            st.floats(-1e3, 1e3, allow_nan=False),
            st.floats(0.5, 40),
            st.floats(-60, -0.5),
        ),
        min_size=1,
        max_size=6,
    ),
    battery=st.floats(0, 100),
    faulty=st.sets(st.integers(1, 6), max_size=6),
)
def test_generated_scenarios_round_trip(cages, battery, faulty):
    # cage k is shifted 3 km east per k, the station and the ROV sit 3 km west: the world is sound
    # (cages apart, station and start clear of the nets) whatever the generated offsets
    s = Scenario(
        id="gen",
        cages=[
            {"id": f"cage_{i + 1}", "x": x + 3e3 * i, "y": y, "diameter": d, "net_bottom": b}
            for i, (x, y, d, b) in enumerate(cages)
        ],
        docking_stations=[{"id": "docking_station_1", "x": -3e3, "y": 0}],
        rovs=[{"id": "ROV1", "position": (-3e3 + 1, 2, -3), "battery": battery,
               "faulty_thrusters": sorted(faulty)}],
        rules={"standoff": max(d for _, _, d, _ in cages) / 2 + 0.5},
        workspace={"seabed_z": -60.0},
    )
    for fmt in ("yaml", "json"):
        import yaml

        text = dump_scenario(s, fmt)
        data = json.loads(text) if fmt == "json" else yaml.safe_load(text)
        assert parse_scenario(data) == s
    assert set(s.rovs[0].failed_thrusters) == faulty


def test_standoff_must_clear_every_net():
    doc = _w0_doc()
    doc["cages"][2]["diameter"] = 6.0  # radius 3 m: the 3 m standoff would touch the net
    with pytest.raises(ScenarioError) as info:
        parse_scenario(doc)
    text = str(info.value)
    assert "cages[2].diameter: value 6" in text and "rules.standoff" in text
    doc["rules"] = {"standoff": 3.45}  # 3.45 - 0.1 = 3.35 = 3.0 + 0.35: exactly at the limit
    assert parse_scenario(doc).rules.standoff == 3.45
    doc["rules"] = {"standoff": 3.44}
    with pytest.raises(ScenarioError):
        parse_scenario(doc)
