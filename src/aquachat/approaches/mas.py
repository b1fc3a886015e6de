"""MAS, the paper's LLM-Coordinated Multi-Agent System, and its language-model replanner.

A central planner agent proposes a plan for every ROV (the paper's prompt); one agent per ROV,
holding only that ROV's local state and constraints (:func:`aquachat.llm.prompt.build_agent_prompt`:
its position, battery, thrusters and K, the environment and the rules, no other ROV), reviews
its own part and answers accept or reject with reasons (JSON,
:class:`aquachat.llm.reply.AgentVerdict`); the planner revises with the objections; rounds go on
to agreement or ``max_rounds``. There is no direct agent-to-agent talk (the paper's centralized
communication). A proposal whose reply is not one JSON plan is rejected by the coordinator
itself (no agent calls) with the reply findings. An agreed plan is then validated; with
``repair=N`` an agreed plan the validator rejects goes back to the planner with the validator's
findings for up to N rounds. The result is accepted only on agreement, and valid only when the
validator passes it too.

During execution, :class:`LLMReplanner` implements the executor's
:class:`~aquachat.mission.replan.Replanner` protocol: at each replanning trigger the ROV agents
get the executor's feedback (the event, their position, plan-level battery and estimated thruster
health) and the negotiation runs on the current-state world and the remaining intent.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field

from aquachat.approaches._llm import (
    DEFAULT_PLAN_TOKENS,
    ModelSession,
    checking_intent,
    finish,
    require_client,
    require_count,
    require_fallback,
)
from aquachat.approaches.base import PlanResult
from aquachat.approaches.clp import VALIDATOR_SOURCE, plan_with_clp
from aquachat.llm.client import LLMClient, Message
from aquachat.llm.prompt import (
    build_agent_prompt,
    build_feedback_message,
    build_planner_prompt,
    build_revision_message,
    rov_proposal_text,
)
from aquachat.llm.reply import (
    AgentVerdict,
    PlanReply,
    feedback_text,
    judge_plan_reply,
    plan_document_schema,
    read_agent_reply,
    verdict_schema,
)
from aquachat.mission.replan import MissionState, ReplanError
from aquachat.planning.intent import MissionIntent
from aquachat.planning.interpret import describe_intent
from aquachat.planning.plan import Plan
from aquachat.world.models import Scenario

__all__ = [
    "AGENT_TOKENS",
    "LLMReplanner",
    "agents_verdicts",
    "plan_with_mas",
    "replan_instruction",
]

#: Cap on completion tokens of one agent verdict.
AGENT_TOKENS = 256


def agents_verdicts(session: ModelSession, scenario: Scenario, reply: PlanReply,
                    instruction: str, feedback: Mapping[str, str] | None = None,
                    max_tokens: int | None = AGENT_TOKENS) -> dict[str, AgentVerdict]:
    """Ask each ROV agent about its own part of a proposal (one call per ROV with a part).

    An ROV missing from the proposal, or an agent whose verdict cannot be read (a reply cut at
    ``max_tokens`` completion tokens, say), counts as a rejection whose reasons say so.
    """
    assert reply.plan is not None
    out: dict[str, AgentVerdict] = {}
    for rov_id in scenario.rov_ids:
        part = reply.plan.rovs.get(rov_id)
        if part is None:
            out[rov_id] = AgentVerdict(decision="reject",
                                       reasons=[f"the proposal has no entry for {rov_id}"])
            continue
        messages = build_agent_prompt(scenario, rov_id, rov_proposal_text(part), instruction,
                                      (feedback or {}).get(rov_id, ""))
        completion = session.ask(messages, purpose=f"agent:{rov_id}", schema=verdict_schema(),
                                 schema_name="agent_verdict", max_tokens=max_tokens)
        verdict, findings = read_agent_reply(completion.text,
                                             finish_reason=completion.finish_reason)
        out[rov_id] = verdict if verdict is not None else AgentVerdict(
            decision="reject",
            reasons=[f"no readable verdict from {rov_id}'s agent: "
                     + "; ".join(f.message for f in findings)])
    return out


def _verdicts_text(verdicts: Mapping[str, AgentVerdict]) -> str:
    lines = []
    for rov_id, v in verdicts.items():
        why = "; ".join(r.strip() for r in v.reasons if r.strip())
        lines.append(f"- {rov_id}'s agent: {v.decision.upper()}" + (f": {why}" if why else ""))
    return "\n".join(lines)


def plan_with_mas(
    instruction: str,
    scenario: Scenario,
    *,
    client: LLMClient | None = None,
    max_rounds: int = 4,
    repair: int = 0,
    intent: MissionIntent | None = None,
    agent_feedback: Mapping[str, str] | None = None,
    fallback: str | None = None,
    structured: bool = True,
    temperature: float = 0.0,
    seed: int | None = None,
    max_tokens: int | None = DEFAULT_PLAN_TOKENS,
    agent_max_tokens: int | None = AGENT_TOKENS,
    time_limit_s: float = 10.0,
) -> PlanResult:
    """Negotiate a plan between a central planner agent and one agent per ROV.

    Parameters
    ----------
    instruction, scenario, client, intent, fallback, structured, temperature, seed,
    max_tokens, time_limit_s
        As :func:`aquachat.approaches.clp.plan_with_clp`.
    max_rounds : int
        Most negotiation rounds (proposal -> verdicts -> revision), >= 1.
    repair : int
        Extra rounds feeding the validator's findings back after an agreement on an invalid
        plan.
    agent_feedback : dict, optional
        ROV id -> execution feedback shown to that ROV's agent (used when replanning).
    agent_max_tokens : int or None
        Cap on completion tokens of each agent verdict (``max_tokens`` caps the planner's).

    Returns
    -------
    PlanResult
        ``rounds`` = proposals made, ``calls`` = planner plus agent calls; accepted only on
        agreement, valid only when the validator passes the agreed plan too.
    """
    t0 = time.perf_counter()
    session = ModelSession(require_client(client, "mas"), temperature, seed, max_tokens)
    max_rounds = require_count("max_rounds", max_rounds, 1)
    repair = require_count("repair", repair, 0)
    fallback = require_fallback(fallback)
    check = checking_intent(instruction, scenario, intent)
    schema = plan_document_schema(scenario) if structured else None
    messages: list[Message] = build_planner_prompt(scenario, instruction)
    rounds = repairs = 0
    agreed = False
    notes: list[str] = []
    while True:
        completion = session.ask(messages, purpose="propose" if rounds == 0 else "revise",
                                 schema=schema, schema_name="inspection_plan")
        rounds += 1
        reply, report = judge_plan_reply(completion.text, scenario, check.intent,
                                         finish_reason=completion.finish_reason)
        if reply.ok:
            verdicts = agents_verdicts(session, scenario, reply, instruction, agent_feedback,
                                       agent_max_tokens)
            agreed = all(v.decision == "accept" for v in verdicts.values())
            objections = _verdicts_text(verdicts)
            notes.append(f"round {rounds}: " + ", ".join(
                f"{r} {v.decision}" for r, v in verdicts.items()))
        else:
            agreed = False
            objections = "The coordinator could not read the proposal:\n" + feedback_text(
                reply.findings)
            notes.append(f"round {rounds}: proposal unreadable, no agent asked")
        if agreed and report is not None and report.valid:
            notes.append(f"the agents agreed in round {rounds}")
            break
        if agreed:
            if repairs >= repair:
                notes.append(f"the agents agreed in round {rounds} on a plan the validator "
                             "rejects")
                break
            repairs += 1
            assert report is not None
            follow_up = build_feedback_message(scenario, feedback_text(report.findings),
                                               VALIDATOR_SOURCE)
        elif rounds - repairs >= max_rounds:
            notes.append(f"no agreement within {max_rounds} round(s)")
            break
        else:
            follow_up = build_revision_message(scenario, objections)
        messages = [*messages, Message("assistant", completion.text), follow_up]
    return finish("mas", session, t0=t0, plan=reply.plan, report=report, check=check,
                  rounds=rounds, repair_rounds=repairs, notes=notes, fallback=fallback,
                  scenario=scenario, time_limit_s=time_limit_s, accepted=agreed,
                  reply_notes=[f.message for f in reply.findings])


# --------------------------------------------------------------------------------------------
# replanning during execution


def _execution_feedback(state: MissionState) -> dict[str, str]:
    out = {}
    for rov_id in state.scenario.rov_ids:
        x, y, z = state.positions[rov_id]
        health = ", ".join(f"{h:.2f}" for h in state.health[rov_id])
        text = (f"at t = {state.t_s:.1f} s you are at ({x:.1f}, {y:.1f}, {z:.1f}) with "
                f"{state.batteries[rov_id]:.0f}% plan-level battery; estimated thruster "
                f"health (1-6): {health}"
                + ("" if state.capable(rov_id) else
                   " - you can no longer control surge, sway, heave and yaw"))
        if rov_id == state.trigger_rov:
            text += f"; your {state.reason.replace('_', ' ')} event triggered this replan"
        if rov_id in state.cages_in_progress:
            text += f"; you finish inspecting {state.cages_in_progress[rov_id]} first"
        out[rov_id] = text
    return out


def replan_instruction(state: MissionState, scenario: Scenario, intent: MissionIntent) -> str:
    """The instruction the planner agent gets when replanning."""
    done = ", ".join(state.cages_done) or "none"
    return (f"Replan the rest of the mission after a {state.reason.replace('_', ' ')} event "
            f"of {state.trigger_rov or 'the fleet'} at t = {state.t_s:.1f} s. Cages already "
            f"inspected: {done}. Remaining task: {describe_intent(intent, scenario)}.")


@dataclass
class LLMReplanner:
    """The executor's replanner backed by MAS (or CLP): ``state -> Plan`` or
    :class:`~aquachat.mission.replan.ReplanError`.

    Mutable: ``results`` collects each replanning's :class:`PlanResult` (calls, tokens,
    transcript) for the run record.

    Attributes
    ----------
    client : LLMClient
    approach : {"mas", "clp"}
    max_rounds, repair, max_tokens, fallback
        Passed to the approach.
    """

    client: LLMClient
    approach: str = "mas"
    max_rounds: int = 3
    repair: int = 0
    max_tokens: int | None = DEFAULT_PLAN_TOKENS
    fallback: str | None = None
    results: list[PlanResult] = field(default_factory=list)

    def __call__(self, state: MissionState) -> Plan:
        scenario, intent = state.current_scenario(), state.remaining_intent()
        instruction = replan_instruction(state, scenario, intent)
        if self.approach == "mas":
            result = plan_with_mas(instruction, scenario, client=self.client, intent=intent,
                                   max_rounds=self.max_rounds, repair=self.repair,
                                   agent_feedback=_execution_feedback(state),
                                   fallback=self.fallback, max_tokens=self.max_tokens)
        else:
            result = plan_with_clp(instruction, scenario, client=self.client, intent=intent,
                                   repair=self.repair, fallback=self.fallback,
                                   max_tokens=self.max_tokens)
        self.results.append(result)
        if not result.valid or result.plan is None:
            raise ReplanError(f"the language-model replanner ({self.approach}) found no valid "
                              f"plan at t = {state.t_s:.2f} s: " + "; ".join(result.notes[-2:]))
        return result.plan
