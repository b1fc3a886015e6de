"""The language-model side of the CLI: ``aquachat prompt`` and the options ``plan`` and
``mission`` share (``--approach``, ``--llm``, ``--transcript``, ``--fallback``, ``--repair``,
``--rounds``, ``--operator``), ``mission``'s ``--replanner``, and the line that says what an
approach spent."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from aquachat import api
from aquachat.cli.common import ScenarioOpt, api_errors, fail, out, reads_input

if TYPE_CHECKING:
    from aquachat.approaches.base import PlanResult
    from aquachat.llm.client import LLMClient

__all__ = [
    "ApproachOpt",
    "FallbackOpt",
    "LLMOpt",
    "OperatorOpt",
    "RepairOpt",
    "ReplannerOpt",
    "RoundsOpt",
    "TranscriptOpt",
    "approach_options",
    "print_approach_summary",
    "prompt_cmd",
    "register",
    "replanner_client",
]

ApproachOpt = Annotated[str, typer.Option(
    "--approach", "-a",
    help="exact (offline: rule interpreter + exact planner), auto (interpreter, else the model "
    "reads it), clp, hap, mas (the paper's), llm+exact (the model reads, the exact planner "
    "plans).")]
LLMOpt = Annotated[str | None, typer.Option(
    "--llm", help="Model: openai:MODEL (OPENAI_BASE_URL/OPENAI_API_KEY), local[:PATH.gguf] or "
    "replay:TRANSCRIPT.jsonl.")]
TranscriptOpt = Annotated[Path | None, typer.Option(
    "--transcript", help="Append every model call (prompt, reply, tokens) to this JSON Lines "
    "file.")]
FallbackOpt = Annotated[str | None, typer.Option(
    "--fallback", help="'exact': when the model gives no valid plan, plan with the exact "
    "planner (reported as a fallback, never as the model's success).")]
RepairOpt = Annotated[int, typer.Option(
    "--repair", min=0, help="CLP/MAS (and LLM+exact): feed the validator's findings back for "
    "up to N more rounds.")]
RoundsOpt = Annotated[int | None, typer.Option(
    "--rounds", min=1, help="HAP/MAS round limit (default 5 / 4).")]
ReplannerOpt = Annotated[str, typer.Option(
    "--replanner", help="Who replans after a fault, a low battery or a blocked path: exact "
    "(default, the exact planner) or mas (the MAS ROV agents get the executor's feedback; "
    "needs --llm). Every replan is validated; one the model cannot make valid fails the "
    "mission.")]
OperatorOpt = Annotated[str, typer.Option(
    "--operator", help="HAP reviewer: 'terminal' (you, on stdin) or 'simulated' (answers with "
    "the validator's findings).")]


def approach_options(approach: str, llm: str | None, transcript: Path | None,
                     fallback: str | None, repair: int, rounds: int | None,
                     operator: str = "terminal") -> dict[str, Any]:
    """The keyword options of :func:`aquachat.api.plan` for these CLI options (only those
    the approach takes)."""
    from aquachat.approaches import MODEL_APPROACHES

    options: dict[str, Any] = {"approach": approach}
    if approach in (*MODEL_APPROACHES, "auto"):
        options["llm"] = llm
        if transcript is not None:
            options["transcript"] = transcript
        if fallback is not None:
            options["fallback"] = fallback
        if approach in ("clp", "mas") or (approach != "hap" and repair):
            options["repair"] = repair
    elif llm is not None or fallback is not None or transcript is not None:
        raise fail(f"--approach {approach} uses no model; --llm, --transcript and --fallback "
                   "are for auto, clp, hap, mas and llm+exact")
    if approach in ("hap", "mas") and rounds is not None:
        options["max_rounds"] = rounds
    if approach == "hap":
        from aquachat.approaches import SimulatedOperator, TerminalOperator

        if operator not in ("terminal", "simulated"):
            raise fail(f"--operator: value {operator!r} is not one of: terminal, simulated")
        options["operator"] = (SimulatedOperator() if operator == "simulated"
                               else TerminalOperator(stdout=sys.stderr))
    return options


def replanner_client(replanner: str, llm: str | None, transcript: Path | None
                     ) -> LLMClient | None:
    """The model client of ``--replanner mas`` (None for ``exact``), from ``--llm`` and
    ``--transcript``; the caller hands the same client to the planning approach, so one
    transcript holds every call in order."""
    from aquachat.mission.config import REPLANNERS

    if replanner not in REPLANNERS:
        raise fail(f"--replanner: value {replanner!r} is not one of: {', '.join(REPLANNERS)}")
    if replanner == "exact":
        return None
    if llm is None:
        raise fail("--replanner mas needs --llm (openai:MODEL, local[:PATH.gguf] or "
                   "replay:TRANSCRIPT.jsonl)")
    from aquachat.llm import make_client

    with api_errors():
        try:
            return make_client(llm, transcript=transcript)
        except ValueError as error:
            raise api.InputError(f"llm: {error}", param="llm") from error


def print_approach_summary(result: PlanResult) -> None:
    """What the approach did: who read the instruction, calls, tokens, rounds, time, notes."""
    if result.approach == "exact" and not result.notes:
        return
    bits = [f"approach {result.approach}", f"read by {result.read_by}"]
    if result.llm is not None:
        bits += [f"model {result.llm}", f"{result.calls} call(s)",
                 f"{result.prompt_tokens} prompt + {result.completion_tokens} completion tokens",
                 f"{result.rounds} round(s)"]
        if result.repair_rounds:
            bits.append(f"{result.repair_rounds} repair round(s)")
    bits.append(f"{result.wall_time_s:.2f} s")
    out.print("; ".join(bits), markup=False)
    for note in result.notes:
        out.print(f"note: {note}", markup=False)
    if result.fallback:
        out.print("FALLBACK: the model gave no valid plan; this plan is the exact planner's",
                  markup=False)


def prompt_cmd(
    instruction: Annotated[str, typer.Argument(help="Operator instruction.")],
    scenario: ScenarioOpt = None,
    kind: Annotated[str, typer.Option(
        "--kind", help="planner (the paper's prompt, CLP/HAP/MAS), intent (LLM+exact), or "
        "agent:ROVk (a MAS ROV agent, with an empty proposal).")] = "planner",
    roles: Annotated[bool, typer.Option("--roles/--no-roles",
                                        help="Mark each chat message's role.")] = False,
) -> None:
    """Print the prompt a model would get for an instruction on a world (no model is called)."""
    from aquachat import api
    from aquachat.llm.prompt import (
        build_agent_prompt,
        build_intent_prompt,
        build_planner_prompt,
        render_prompt_text,
    )

    with api_errors():
        world = api.load_scenario(scenario)
    if kind == "planner":
        messages = build_planner_prompt(world, instruction)
    elif kind == "intent":
        messages = build_intent_prompt(world, instruction)
    elif kind.startswith("agent:") and kind[6:] in world.rov_by_id:
        messages = build_agent_prompt(world, kind[6:], '{"Plan": []}', instruction)
    else:
        raise fail(f"--kind: value {kind!r} is not one of: planner, intent, "
                   + ", ".join(f"agent:{r}" for r in world.rov_ids))
    sys.stdout.write(render_prompt_text(messages, roles=roles))


def register(app: typer.Typer) -> None:
    """Add ``prompt`` to the application."""
    app.command("prompt")(reads_input(prompt_cmd))
