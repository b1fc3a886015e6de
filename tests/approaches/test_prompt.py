"""The paper's prompt (Fig. "prompt") and the agents' prompts, built from the world."""

from __future__ import annotations

import tomllib
from pathlib import Path

from scripted_llm import w0

from aquachat.llm.prompt import (
    build_agent_prompt,
    build_intent_prompt,
    build_planner_prompt,
    load_template,
    render_prompt_text,
)
from aquachat.world import Scenario

ROOT = Path(__file__).resolve().parents[2]


def _changed(scenario: Scenario, **rules: float) -> Scenario:
    data = scenario.model_dump()
    data["rules"].update(rules)
    return Scenario.model_validate(data)


def test_planner_prompt_lists_the_world_as_the_paper_does():
    s = w0()
    system, user = build_planner_prompt(s, "Inspect all fish nets")
    assert (system.role, user.role) == ("system", "user")
    text = system.content
    assert "Shape: Cylindrical, Diameter: 5 meters, Depth range: 0 meters (surface) to -5" in text
    for c in s.cages:
        assert f"({c.id}): ({c.x:g}, {c.y:g})" in text
    for st in s.docking_stations:
        assert f"({st.id}): ({st.x:g}, {st.y:g})" in text
    assert "Initial Position: (2, 4, -1)" in text and "Battery Level: 40%" in text
    assert "Thruster Status: Thruster #1 faulty" in text
    assert "Initial Position: (25, 10, -2)" in text and "All thrusters functional" in text
    k = s.rovs[0].K
    for row in k:  # the full 6x6 matrix, every entry
        assert "".join(f"{v:8.3f}" for v in row) in text
    assert "move_to(target, {'x': value, 'y': value, 'z': value})" in text
    assert "inspect_net(target, {'direction': 'top-to-bottom'/'bottom-to-top'" in text
    assert "main keys: ROV1 and ROV2" in text and "BatteryStatus" in text
    assert user.content.endswith("Inspect all fish nets. Generate the inspection plan now.")
    order = [text.index(w) for w in ("Net Cage Information", "Docking Stations", "- ROV1",
                                     "Thruster Configuration Matrix", "Constraints & Rules",
                                     "Functions Available", "Output Format")]
    assert order == sorted(order)


def test_rule_numbers_come_from_the_scenario():
    s = _changed(w0(), inspection_cost=20.0, min_battery=15.0, recharge_level=90.0,
                 move_cost_per_m=0.5, standoff=3.5)
    text = build_planner_prompt(s, "Inspect all fish nets.")[0].content
    assert "consumes 20% battery" in text and "below 15%" in text and "recharges the battery "\
        "to 90%" in text
    assert "Each metre travelled consumes 0.5% battery" in text
    assert "EXACTLY a 3.5-meter separation" in text and "'distance': 3.5" in text
    assert "Each metre travelled" not in build_planner_prompt(w0(), "x")[0].content


def test_per_rov_matrices_when_they_differ():
    data = w0().model_dump()
    k = [list(r) for r in w0().rovs[1].K]
    k[0][0] = 0.5
    data["rovs"][1]["thruster_matrix"] = k
    text = build_planner_prompt(Scenario.model_validate(data), "x")[0].content
    assert "ROV1:\n" in text and "ROV2:\n" in text and "   0.500" in text


def test_instruction_is_inserted_verbatim_never_as_template_fields():
    text = render_prompt_text(build_planner_prompt(w0(), "Inspect $cage_positions ${rov_keys}"))
    assert "Inspect $cage_positions ${rov_keys}. Generate the inspection plan now." in text


def test_agent_prompt_holds_only_its_own_rov():
    msgs = build_agent_prompt(w0(), "ROV1", '{"Plan": []}', "Inspect all fish nets",
                              feedback="thruster 2 lost")
    text = render_prompt_text(msgs)
    assert "Initial Position: (2, 4, -1)" in text
    assert "(25, 10, -2)" not in text and "ROV2" not in text
    assert "Execution feedback for ROV1: thruster 2 lost" in text
    assert '{"decision": "accept" or "reject"' in text


def test_intent_prompt_names_the_world_ids():
    text = render_prompt_text(build_intent_prompt(w0(), "Have the robots look over every pen"))
    for i in w0().cage_ids + w0().rov_ids + w0().station_ids:
        assert i in text
    assert text.rstrip().endswith("Instruction: Have the robots look over every pen")


def test_templates_are_versioned_package_data():
    for name in ("planner_v1.txt", "feedback_v1.txt", "mas_agent_v1.txt", "mas_revise_v1.txt",
                 "intent_v1.txt", "intent_feedback_v1.txt"):
        assert load_template(name)
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "llm/templates/*.txt" in data["tool"]["setuptools"]["package-data"]["aquachat"]
