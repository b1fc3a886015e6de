"""Reading model replies strictly and safely: the paper's JSON plan, the LLM+exact mission form,
a MAS agent's verdict.

A reply is text and never trusted. Nothing here evaluates it: JSON is decoded with
:func:`json.loads` (plain data only), a plan's actions are read by the plan grammar
(:func:`aquachat.planning.grammar.read_plan`; ``__import__('os')`` in an action is a syntax
error, never code), and the mission form and the verdict are checked by pydantic models whose
enums are the world's real ids. What is wrong becomes structured
:class:`~aquachat.planning.validator.Finding` objects that an approach feeds back to the model.

The reply's *form* is checked here (rule ``"reply"``): the whole reply must be one JSON object,
as the prompt asks ("do not include any additional explanation inside or outside the JSON"):
prose or a Markdown fence around it, truncated or malformed JSON, a JSON value that is not an
object, an empty or oversized reply are errors. The plan's *content* (unknown function, unknown
cage or station, wrong keys, every rule of RULES.md) is the validator's
(:func:`judge_plan_reply` runs both). A reply whose JSON is wrapped in prose is still read, so the
validator's findings about its content can be fed back too, but it can never be valid.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model

from aquachat.planning.grammar import read_plan
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.planning.plan import Plan
from aquachat.planning.validator import Finding, RovReport, ValidationReport, validate_plan
from aquachat.world.models import Scenario

__all__ = [
    "MAX_REPLY_CHARS",
    "REPLY_RULE",
    "AgentVerdict",
    "IntentReply",
    "PlanReply",
    "feedback_text",
    "form_report",
    "intent_form_model",
    "intent_form_schema",
    "judge_plan_reply",
    "plan_document_schema",
    "read_agent_reply",
    "read_intent_reply",
    "read_json_reply",
    "read_plan_reply",
    "verdict_schema",
]

#: Rule name of findings about a reply's form.
REPLY_RULE = "reply"
#: Longest reply read (characters); a longer one is refused unread.
MAX_REPLY_CHARS = 200_000
_SNIPPET = 120
_MAX_FEEDBACK_FINDINGS = 12


def _finding(message: str, measured: str | None = None, rule: str = REPLY_RULE) -> Finding:
    return Finding(rule, "error", None, None, message, measured, None)


def _snippet(text: str, n: int = _SNIPPET) -> str:
    one = " ".join(text.split())
    return one if len(one) <= n else one[: n - 3] + "..."


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number")


def _looks_cut(text: str) -> bool:
    """True when JSON text stops inside a string or with brackets still open (truncated)."""
    depth, in_string, escaped = 0, False, False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "{[":
            depth += 1
        elif ch in "}]":
            depth -= 1
    return in_string or depth > 0


def read_json_reply(text: object, *, finish_reason: str | None = None,
                    what: str = "the plan") -> tuple[Any, tuple[Finding, ...]]:
    """Decode a reply that must be exactly one JSON object.

    Parameters
    ----------
    text : str
        The model's reply.
    finish_reason : str, optional
        The server's finish reason; ``"length"`` says the reply was cut at ``max_tokens``.
    what : str
        What the object is, for messages (``"the plan"``, ``"the mission form"``).

    Returns
    -------
    (object or None, tuple of Finding)
        The decoded object (None unless the whole reply is one JSON object) and the form
        findings (empty when the reply is exactly one JSON object).
    """
    if not isinstance(text, str):
        return None, (_finding(f"the reply is a {type(text).__name__}, not text"),)
    if len(text) > MAX_REPLY_CHARS:
        return None, (_finding(f"the reply has {len(text)} characters, more than the "
                               f"{MAX_REPLY_CHARS} read"),)
    stripped = text.strip()
    if not stripped:
        return None, (_finding(f"the reply is empty; expected {what} as one JSON object"),)
    try:
        doc = json.loads(stripped, parse_constant=_reject_constant)
    except RecursionError:
        return None, (_finding("the reply's JSON is nested too deeply"),)
    except json.JSONDecodeError as err:
        # A reply the server cut at max_tokens is named as cut, even when a complete inner
        # object makes the rest look like text around JSON.
        wrapper = None if finish_reason == "length" else read_plan(stripped).wrapper
        if wrapper in ("fence", "prose"):
            where = "a Markdown fence" if wrapper == "fence" else "text"
            return None, (_finding(
                f"the reply has {where} around its JSON; answer with {what} as the JSON "
                "object only, no explanation inside or outside it", _snippet(stripped)),)
        cut = finish_reason == "length" or (stripped[:1] in "{[" and _looks_cut(stripped))
        why = ("the reply ends before its JSON does (truncated"
               + (" at the token limit" if finish_reason == "length" else "") + ")"
               if cut else f"the reply is not valid JSON: {err.msg} at line {err.lineno}, "
               f"column {err.colno}")
        return None, (_finding(f"{why}; expected {what} as one JSON object and nothing else",
                               _snippet(stripped[max(0, err.pos - 40): err.pos + 40])),)
    except ValueError as err:
        return None, (_finding(f"the reply is not valid JSON: {err}"),)
    if not isinstance(doc, dict):
        return None, (_finding(f"the reply is a JSON {type(doc).__name__}, not an object; "
                               f"expected {what} as one JSON object"),)
    return doc, ()


# --------------------------------------------------------------------------------------------
# plans


@dataclass(frozen=True)
class PlanReply:
    """A plan reply, read.

    Attributes
    ----------
    plan : Plan or None
        The plan the reply holds (also when prose surrounds its JSON); None when no JSON
        object could be found.
    findings : tuple of Finding
        Form findings (rule ``"reply"``); empty when the reply is exactly one JSON object.
    text : str
        The text the plan was read from (the whole reply, stripped).
    """

    plan: Plan | None
    findings: tuple[Finding, ...]
    text: str

    @property
    def ok(self) -> bool:
        """The reply is exactly one JSON object (its content is judged by the validator)."""
        return self.plan is not None and not self.findings


def read_plan_reply(text: object, *, finish_reason: str | None = None) -> PlanReply:
    """Read a planner's reply: one JSON object, the paper's plan document.

    Parameters
    ----------
    text : str
        The reply.
    finish_reason : str, optional
        The server's finish reason (``"length"`` = cut at the token limit).

    Returns
    -------
    PlanReply
        Never raises.
    """
    doc, findings = read_json_reply(text, finish_reason=finish_reason)
    if not isinstance(text, str) or len(text) > MAX_REPLY_CHARS:
        return PlanReply(None, findings, "")
    stripped = text.strip()
    if doc is not None:
        return PlanReply(read_plan(stripped).plan, (), stripped)
    read = read_plan(stripped)
    if read.wrapper in ("fence", "prose"):
        return PlanReply(read.plan, findings, stripped)
    return PlanReply(None, findings, stripped)


def plan_document_schema(scenario: Scenario, max_actions: int = 40) -> dict[str, Any]:
    """JSON Schema of the paper's plan document for a world (sent as the structured-output
    schema): one key per ROV, each with ``Plan`` (a list of call strings), ``BatteryStatus``
    and ``ThrusterStatus``. It fixes the shape only; the grammar and the validator still read
    every action."""
    entry = {
        "type": "object",
        "properties": {
            "Plan": {"type": "array", "items": {"type": "string"}, "maxItems": max_actions},
            "BatteryStatus": {"type": "string"},
            "ThrusterStatus": {"type": "string"},
        },
        "required": ["Plan", "BatteryStatus", "ThrusterStatus"],
        "additionalProperties": False,
    }
    return {"type": "object", "properties": {r: entry for r in scenario.rov_ids},
            "required": list(scenario.rov_ids), "additionalProperties": False}


def judge_plan_reply(
    text: object,
    scenario: Scenario,
    intent: MissionIntent | None = None,
    *,
    finish_reason: str | None = None,
) -> tuple[PlanReply, ValidationReport | None]:
    """Read a plan reply and validate what it holds.

    Returns
    -------
    (PlanReply, ValidationReport or None)
        The report is the validator's on the reply's plan, with the form findings put first
        (so a wrapped reply is never valid); None when the reply holds no plan at all.
    """
    reply = read_plan_reply(text, finish_reason=finish_reason)
    if reply.plan is None:
        return reply, None
    report = validate_plan(reply.text, scenario, intent)
    if reply.findings:
        report = ValidationReport(reply.findings + report.findings, report.per_rov,
                                  (REPLY_RULE,) + report.checks_run, report.checks_skipped)
    return reply, report


def form_report(findings: tuple[Finding, ...], scenario: Scenario) -> ValidationReport:
    """A report for a reply that holds no plan: its form findings, every ROV not valid."""
    per_rov = {r: RovReport(False, None, 0.0) for r in scenario.rov_ids}
    return ValidationReport(findings, per_rov, (REPLY_RULE,), ())


def feedback_text(findings: tuple[Finding, ...] | list[Finding]) -> str:
    """The errors among ``findings`` as the model reads them: one line each with the rule,
    the ROV, the action and the measured value against the limit, then the same as JSON."""
    errors = [f for f in findings if f.is_error][:_MAX_FEEDBACK_FINDINGS]
    lines = [(f"- {f.rov}: " if f.rov else "- ") + f.to_line(details=True) for f in errors]
    more = sum(1 for f in findings if f.is_error) - len(errors)
    if more > 0:
        lines.append(f"- ... and {more} more error(s)")
    data = [{k: v for k, v in f.to_dict().items() if v is not None and k != "severity"}
            for f in errors]
    return "\n".join(lines) + "\nFindings (JSON): " + json.dumps(data, separators=(",", ":"))


# --------------------------------------------------------------------------------------------
# the LLM+exact mission form


class _Form(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


@cache
def _form_model(cage_ids: tuple[str, ...], rov_ids: tuple[str, ...]) -> type[BaseModel]:
    cage = Literal[cage_ids]  # type: ignore[valid-type]
    rov = Literal[rov_ids]  # type: ignore[valid-type]
    assignment = create_model("AssignmentForm", __base__=_Form, rov=(rov, ...),
                              cages=(list[cage], ...), ordered=(bool, ...),
                              exclusive=(bool, ...))
    rov_cages = create_model("RovCagesForm", __base__=_Form, rov=(rov, ...),
                             cages=(list[cage], ...))
    cap = create_model("BatteryCapForm", __base__=_Form, rov=(rov, ...),
                       percent=(float, Field(ge=0.0, le=100.0)))
    depth = create_model("DepthLimitForm", __base__=_Form, rov=(rov, ...),
                         metres=(float, Field(ge=0.0, le=1000.0)))
    return create_model(
        "MissionForm", __base__=_Form,
        cages=(list[cage], ...), assignments=(list[assignment], ...),  # type: ignore[valid-type]
        forbidden=(list[rov_cages], ...), idle_rovs=(list[rov], ...),  # type: ignore[valid-type]
        battery_cap=(list[cap], ...), max_net_depth=(list[depth], ...),  # type: ignore[valid-type]
        unknown_names=(list[str], Field(max_length=20)),
    )


def intent_form_model(scenario: Scenario) -> type[BaseModel]:
    """The pydantic model of the mission form for a world: its enums are the world's ids."""
    return _form_model(scenario.cage_ids, scenario.rov_ids)


def intent_form_schema(scenario: Scenario) -> dict[str, Any]:
    """The form's JSON Schema (sent as the structured-output schema)."""
    return intent_form_model(scenario).model_json_schema()


@dataclass(frozen=True)
class IntentReply:
    """A mission-form reply, read.

    Attributes
    ----------
    intent : MissionIntent or None
        The intent the form describes; None when the form is unreadable or inconsistent.
    findings : tuple of Finding
        Problems (rule ``"reply"`` for the form, ``"intent"`` for its content).
    unknown_names : tuple of str
        Names the model says the instruction uses and the world lacks (a refusal).
    """

    intent: MissionIntent | None
    findings: tuple[Finding, ...]
    unknown_names: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        """An intent was read without any finding."""
        return self.intent is not None and not self.findings


def _pydantic_findings(err: ValidationError) -> tuple[Finding, ...]:
    out = []
    for e in err.errors()[:_MAX_FEEDBACK_FINDINGS]:
        loc = ".".join(str(p) for p in e.get("loc", ())) or "(form)"
        out.append(_finding(f"{loc}: {e.get('msg', 'invalid')}",
                            _snippet(repr(e.get("input")), 60)))
    return tuple(out)


def read_intent_reply(text: object, scenario: Scenario, instruction: str = "", *,
                      finish_reason: str | None = None) -> IntentReply:
    """Read an LLM+exact reply: the mission form as one JSON object, checked against the world.

    Parameters
    ----------
    text : str
        The reply.
    scenario : Scenario
        The world whose ids the form's enums hold.
    instruction : str
        Kept as the intent's ``text``.
    finish_reason : str, optional

    Returns
    -------
    IntentReply
        Never raises.
    """
    doc, findings = read_json_reply(text, finish_reason=finish_reason, what="the mission form")
    if doc is None:
        return IntentReply(None, findings)
    try:
        form = intent_form_model(scenario).model_validate(doc)
    except ValidationError as err:
        return IntentReply(None, _pydantic_findings(err))
    data = form.model_dump()
    unknown = tuple(str(n) for n in data["unknown_names"] if str(n).strip())
    if unknown:
        return IntentReply(None, (_finding(
            f"the instruction names {', '.join(repr(n) for n in unknown)}, which the world "
            f"lacks (cages {', '.join(scenario.cage_ids)}; ROVs {', '.join(scenario.rov_ids)})",
            rule="intent"),), unknown)
    forbidden: dict[str, tuple[str, ...]] = {}
    for item in data["forbidden"]:
        forbidden[item["rov"]] = tuple(dict.fromkeys(forbidden.get(item["rov"], ())
                                                     + tuple(item["cages"])))
    try:
        intent = MissionIntent(
            cages=tuple(data["cages"]),
            assignments=tuple(Assignment(**a) for a in data["assignments"]),
            forbidden=forbidden,
            idle_rovs=tuple(dict.fromkeys(data["idle_rovs"])),
            battery_cap={c["rov"]: c["percent"] for c in data["battery_cap"]},
            max_net_depth={d["rov"]: d["metres"] for d in data["max_net_depth"]},
            text=instruction,
        )
    except ValidationError as err:
        return IntentReply(None, _pydantic_findings(err))
    problems = intent.problems(scenario)
    if problems:
        return IntentReply(None, tuple(_finding(p, rule="intent") for p in problems))
    return IntentReply(intent, ())


# --------------------------------------------------------------------------------------------
# MAS agent verdicts


class AgentVerdict(BaseModel):
    """A MAS ROV agent's answer on its part of a proposal.

    Attributes
    ----------
    decision : {"accept", "reject"}
    reasons : list of str
        One short reason per problem (empty on accept).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    decision: Literal["accept", "reject"]
    reasons: list[str] = Field(max_length=20)


def verdict_schema() -> dict[str, Any]:
    """The verdict's JSON Schema (sent as the structured-output schema)."""
    return AgentVerdict.model_json_schema()


def read_agent_reply(text: object, *, finish_reason: str | None = None,
                     ) -> tuple[AgentVerdict | None, tuple[Finding, ...]]:
    """Read a MAS agent's verdict; ``(None, findings)`` when it is not one JSON verdict."""
    doc, findings = read_json_reply(text, finish_reason=finish_reason, what="the verdict")
    if doc is None:
        return None, findings
    try:
        return AgentVerdict.model_validate(doc), ()
    except ValidationError as err:
        return None, _pydantic_findings(err)
