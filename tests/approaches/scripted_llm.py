"""A scripted language-model client for the approaches' control-flow tests (tests/approaches
on sys.path): canned replies in order, every call's messages kept."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from typing import Any

from aquachat.llm.client import Completion, LLMReplayMismatch, Message, Usage
from aquachat.planning.exact import plan_exact
from aquachat.world import builtin_scenario

__all__ = ["ACCEPT", "ScriptedClient", "reject", "valid_w0_plan", "w0"]

ACCEPT = '{"decision": "accept", "reasons": []}'


def reject(*reasons: str) -> str:
    """An agent's rejection as JSON text."""
    return json.dumps({"decision": "reject", "reasons": list(reasons)})


@cache
def w0():
    return builtin_scenario("paper-w0")


@cache
def valid_w0_plan() -> str:
    """A valid plan document for W0, inspect all (the exact planner's least-distance plan: ROV1
    ends at docking_station_1, ROV2 at docking_station_2), as JSON text."""
    return json.dumps(plan_exact(w0(), objective="distance").plan.to_paper_json())


@dataclass
class ScriptedClient:
    """Answers call n with ``replies[n]`` (text, or a Completion for a finish reason); a call
    past the script is an error, so a test pins the number of calls."""

    replies: Sequence[str | Completion]
    spec: str = "scripted:test"
    calls: list[tuple[list[Message], dict[str, Any]]] = field(default_factory=list)

    def complete(self, messages: Sequence[Message], *, schema: Mapping[str, Any] | None = None,
                 schema_name: str = "reply", json_mode: bool = False, temperature: float = 0.0,
                 seed: int | None = None, max_tokens: int | None = None) -> Completion:
        n = len(self.calls)
        self.calls.append((list(messages), {"schema": schema, "schema_name": schema_name,
                                            "json_mode": json_mode, "max_tokens": max_tokens}))
        if n >= len(self.replies):
            raise LLMReplayMismatch(f"scripted client: call {n + 1} past the script")
        r = self.replies[n]
        if isinstance(r, Completion):
            return r
        return Completion(text=r, model="scripted", usage=Usage(100 + n, 10 + n),
                          finish_reason="stop", output_mode="schema" if schema else "json")

    def last_user(self, call: int) -> str:
        """The last user message of a call (0-based)."""
        return [m for m in self.calls[call][0] if m.role == "user"][-1].content
