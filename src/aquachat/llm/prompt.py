"""The paper's planner prompt (Fig. "prompt") and the prompts of the MAS agents and LLM+exact.

Every prompt is built from a :class:`~aquachat.world.models.Scenario` and an instruction by
filling one versioned template file of :mod:`aquachat.llm.templates` (``planner_v1.txt``,
``feedback_v1.txt``, ``mas_agent_v1.txt``, ``mas_revise_v1.txt``, ``intent_v1.txt``). A
template is plain text with ``$name`` fields (:class:`string.Template`: values are inserted
verbatim and never parsed again, so an instruction cannot inject fields) cut into chat messages
by the marker lines ``[[system]]`` and ``[[user]]``.

The planner prompt lists, as the paper's figure does and in its order: (i) the cages (shape,
diameter, depth range, x/y), (ii) the docking stations, (iii) each ROV's position, battery and
thruster status, (iv) the full 6x6 thruster configuration matrix K, (v) the constraints and rules
with the numbers of the scenario's :class:`~aquachat.world.models.RuleSettings` (RULES.md), (vi)
the functions with their parameters, the output format, and the user instruction last.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from functools import cache
from importlib import resources
from string import Template
from typing import Any

from aquachat.llm.client import Message
from aquachat.planning.plan import InspectNet, MoveTo, RovPlan, format_action
from aquachat.world.models import ROV, Scenario

__all__ = [
    "AGENT_TEMPLATE",
    "FEEDBACK_TEMPLATE",
    "INTENT_FEEDBACK_TEMPLATE",
    "INTENT_TEMPLATE",
    "PLANNER_TEMPLATE",
    "REVISE_TEMPLATE",
    "build_agent_prompt",
    "build_feedback_message",
    "build_intent_feedback_message",
    "build_intent_prompt",
    "build_planner_prompt",
    "build_revision_message",
    "load_template",
    "render_prompt_text",
    "rov_proposal_text",
]

#: Template file names (the ``_v1`` suffix is the version; a changed prompt is a new file).
PLANNER_TEMPLATE = "planner_v1.txt"
FEEDBACK_TEMPLATE = "feedback_v1.txt"
AGENT_TEMPLATE = "mas_agent_v1.txt"
REVISE_TEMPLATE = "mas_revise_v1.txt"
INTENT_TEMPLATE = "intent_v1.txt"
INTENT_FEEDBACK_TEMPLATE = "intent_feedback_v1.txt"

_K_ROWS = (("X", "surge"), ("Y", "sway"), ("Z", "heave"), ("K", "roll"), ("M", "pitch"),
           ("N", "yaw"))


@cache
def load_template(name: str) -> tuple[tuple[str, Template], ...]:
    """A template file cut into ``(role, Template)`` parts.

    Parameters
    ----------
    name : str
        File name in :mod:`aquachat.llm.templates`, e.g. ``"planner_v1.txt"``.

    Raises
    ------
    FileNotFoundError
        No such template.
    ValueError
        The file has no ``[[system]]``/``[[user]]`` marker before its text.
    """
    text = resources.files("aquachat.llm").joinpath("templates", name).read_text(
        encoding="utf-8")
    parts: list[tuple[str, list[str]]] = []
    for line in text.splitlines():
        marker = line.strip()
        if marker in ("[[system]]", "[[user]]"):
            parts.append((marker[2:-2], []))
        elif parts:
            parts[-1][1].append(line)
        elif line.strip():
            raise ValueError(f"template {name}: text before the first [[system]]/[[user]] marker")
    return tuple((role, Template("\n".join(lines).strip("\n"))) for role, lines in parts)


def _fill(name: str, fields: Mapping[str, str]) -> list[Message]:
    return [Message(role, tpl.substitute(fields))  # type: ignore[arg-type]
            for role, tpl in load_template(name)]


def render_prompt_text(messages: Sequence[Message], *, roles: bool = False) -> str:
    """The messages as one text (the paper's figure is the system and user parts in a row).

    Parameters
    ----------
    messages : sequence of Message
    roles : bool
        Put a ``--- system ---`` / ``--- user ---`` line before each message.
    """
    chunks = [(f"--- {m.role} ---\n" if roles else "") + m.content for m in messages]
    return "\n\n".join(chunks) + "\n"


# --------------------------------------------------------------------------------------------
# pieces of the world


def _g(v: float) -> str:
    """A number as the prompt writes it (``5``, ``2.5``, ``-5``)."""
    return f"{float(v):g}"


def _and(items: Sequence[str]) -> str:
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _number(id_: str) -> str:
    return id_.rsplit("_", 1)[-1] if "_" in id_ else id_.removeprefix("ROV")


def _cage_information(scenario: Scenario) -> str:
    def shape(c: Any) -> str:
        return (f"Shape: Cylindrical, Diameter: {_g(c.diameter)} meters, Depth range: "
                f"{_g(c.net_top)} meters{' (surface)' if c.net_top == 0 else ''} to "
                f"{_g(c.net_bottom)} meters")

    kinds = {(c.diameter, c.net_top, c.net_bottom) for c in scenario.cages}
    if len(kinds) == 1:
        return "- " + shape(scenario.cages[0])
    return "\n".join(f"- Cage {_number(c.id)} ({c.id}): {shape(c)}" for c in scenario.cages)


def _cage_positions(scenario: Scenario) -> str:
    return ", ".join(f"Cage {_number(c.id)} ({c.id}): ({_g(c.x)}, {_g(c.y)})"
                     for c in scenario.cages)


def _station_positions(scenario: Scenario) -> str:
    return ", ".join(f"Docking Station {_number(s.id)} ({s.id}): ({_g(s.x)}, {_g(s.y)})"
                     for s in scenario.docking_stations)


def _thruster_status(rov: ROV) -> str:
    failed = rov.failed_thrusters
    partial = [(i + 1, d) for i, d in enumerate(rov.health_factors) if 0.0 < d < 1.0]
    bits = []
    if failed:
        nums = ", ".join(f"#{t}" for t in failed)
        bits.append(f"Thruster{'s' if len(failed) > 1 else ''} {nums} faulty")
    bits += [f"Thruster #{t} at {100 * d:.0f}% effectiveness" for t, d in partial]
    return "; ".join(bits) if bits else "All thrusters functional"


def _rov_state(rov: ROV) -> str:
    x, y, z = rov.position
    return (f"- {rov.id}\n  - Initial Position: ({_g(x)}, {_g(y)}, {_g(z)})\n"
            f"  - Battery Level: {_g(rov.battery)}%\n  - Thruster Status: {_thruster_status(rov)}")


def _matrix(rov: ROV) -> str:
    K = rov.K
    lines = [" " * 12 + "".join(f"{'T' + str(j + 1):>8}" for j in range(6))]
    lines += [f"{name} ({dof})".ljust(12) + "".join(f"{K[i, j]:8.3f}" for j in range(6))
              for i, (name, dof) in enumerate(_K_ROWS)]
    return "\n".join(lines)


def _thruster_matrix(scenario: Scenario) -> str:
    note = ("Rows X (surge), Y (sway), Z (heave), K (roll), M (pitch), N (yaw): force (N) or "
            "moment (N·m) per N of thrust; columns thrusters 1-6.")
    mats = {rov.id: _matrix(rov) for rov in scenario.rovs}
    if len(set(mats.values())) == 1:
        return note + " The same for every ROV:\n" + next(iter(mats.values()))
    return note + "\n" + "\n".join(f"{rid}:\n{m}" for rid, m in mats.items())


def _rule_fields(scenario: Scenario) -> dict[str, str]:
    rules = scenario.rules
    first = scenario.cages[0]
    standoff_int = str(int(rules.standoff)) if float(rules.standoff).is_integer() \
        else _g(rules.standoff)
    move_cost = (f" Each metre travelled consumes {_g(rules.move_cost_per_m)}% battery."
                 if rules.move_cost_per_m > 0 else "")
    return {
        "standoff": _g(rules.standoff),
        "standoff_int": standoff_int,
        "inspection_cost": _g(rules.inspection_cost),
        "min_battery": _g(rules.min_battery),
        "recharge_level": _g(rules.recharge_level),
        "move_cost_rule": move_cost,
        "net_top_example": _g(first.net_top),
        "net_bottom_example": _g(first.net_bottom),
        "cage_information": _cage_information(scenario),
        "cage_positions": _cage_positions(scenario),
        "station_positions": _station_positions(scenario),
    }


def _sentence(instruction: str) -> str:
    text = " ".join(instruction.split())
    return text if text.endswith((".", "!", "?")) else text + "."


# --------------------------------------------------------------------------------------------
# prompts


def build_planner_prompt(scenario: Scenario, instruction: str) -> list[Message]:
    """The paper's planner prompt (Fig. "prompt") for a world and an instruction.

    Parameters
    ----------
    scenario : Scenario
        The world: cages, stations, ROVs, rule numbers.
    instruction : str
        The operator's instruction, verbatim (put last).

    Returns
    -------
    list of Message
        A system message (environment, K, rules, functions, output format) and a user message
        (the instruction), from ``planner_v1.txt``.
    """
    first = scenario.cages[0]
    fields = _rule_fields(scenario)
    fields.update(
        rov_states="\n".join(_rov_state(r) for r in scenario.rovs),
        thruster_matrix=_thruster_matrix(scenario),
        target_ids=", ".join(scenario.cage_ids + scenario.station_ids),
        rov_keys=_and(scenario.rov_ids),
        example_move=format_action(MoveTo(first.id, first.x + scenario.rules.standoff,
                                          first.y, first.net_top)),
        example_inspect=format_action(InspectNet(first.id, "top-to-bottom", "standard",
                                                 scenario.rules.standoff)),
        instruction=_sentence(instruction),
    )
    return _fill(PLANNER_TEMPLATE, fields)


def build_feedback_message(scenario: Scenario, feedback: str, source: str) -> Message:
    """The user message that asks for a corrected plan (repair rounds, HAP feedback).

    Parameters
    ----------
    scenario : Scenario
    feedback : str
        What was wrong: the validator's findings, or a person's words.
    source : str
        One sentence saying who judged it (``"The plan validator found these problems:"``).
    """
    (msg,) = _fill(FEEDBACK_TEMPLATE, {"source": source, "feedback": feedback,
                                       "rov_keys": _and(scenario.rov_ids)})
    return msg


def rov_proposal_text(rov_plan: RovPlan) -> str:
    """One ROV's part of a proposal as the agent reads it (the paper's JSON of that key)."""
    entry: dict[str, Any] = {"Plan": [format_action(a) for a in rov_plan.actions]}
    if rov_plan.battery_status is not None:
        entry["BatteryStatus"] = rov_plan.battery_status
    if rov_plan.thruster_status is not None:
        entry["ThrusterStatus"] = rov_plan.thruster_status
    return json.dumps(entry, indent=1)


def build_agent_prompt(scenario: Scenario, rov_id: str, proposal: str, instruction: str,
                       feedback: str = "") -> list[Message]:
    """The prompt of one MAS ROV agent: its own state and rules, and its part of a proposal.

    Parameters
    ----------
    scenario : Scenario
        The world; only ``rov_id``'s vehicle state goes into the prompt (no other ROV's).
    rov_id : str
    proposal : str
        That ROV's part of the central planner's proposal (:func:`rov_proposal_text`).
    instruction : str
        The mission instruction (context).
    feedback : str
        Execution feedback for this ROV (from the executor when replanning), or empty.
    """
    rov = scenario.rov_by_id[rov_id]
    fields = _rule_fields(scenario)
    fields.update(
        rov_id=rov_id, rov_state=_rov_state(rov), thruster_matrix=_matrix(rov),
        proposal=proposal, instruction=" ".join(instruction.split()).replace('"', "'"),
        agent_feedback=(f"\nExecution feedback for {rov_id}: {feedback}\n" if feedback else ""),
    )
    return _fill(AGENT_TEMPLATE, fields)


def build_revision_message(scenario: Scenario, verdicts: str) -> Message:
    """The user message giving the central planner the agents' objections (MAS revision)."""
    (msg,) = _fill(REVISE_TEMPLATE, {"verdicts": verdicts, "rov_keys": _and(scenario.rov_ids)})
    return msg


def build_intent_prompt(scenario: Scenario, instruction: str, *,
                        deep_m: float = 5.0) -> list[Message]:
    """The LLM+exact prompt: the world's ids and the mission form to fill from the instruction.

    Parameters
    ----------
    scenario : Scenario
    instruction : str
    deep_m : float
        Net bottom depth (m below the surface) beyond which a net counts as deep.
    """
    cages = "; ".join(f"{c.id} at ({_g(c.x)}, {_g(c.y)}), net bottom {_g(c.depth)} m deep"
                      for c in scenario.cages)
    stations = ", ".join(f"{s.id} at ({_g(s.x)}, {_g(s.y)})" for s in scenario.docking_stations)
    rovs = "; ".join(
        f"{r.id} at ({', '.join(_g(v) for v in r.position)}), battery {_g(r.battery)}%, "
        f"{_thruster_status(r).lower()}" for r in scenario.rovs)
    return _fill(INTENT_TEMPLATE, {"cage_list": cages, "station_list": stations,
                                   "rov_list": rovs, "deep_m": _g(deep_m),
                                   "instruction": " ".join(instruction.split())})


def build_intent_feedback_message(feedback: str, source: str) -> Message:
    """The user message that asks for a corrected mission form (LLM+exact repair rounds)."""
    (msg,) = _fill(INTENT_FEEDBACK_TEMPLATE, {"source": source, "feedback": feedback})
    return msg
