"""The reader: instruction text -> :class:`MissionIntent`, driving the four passes.

:func:`interpret_with_notes` runs the lexer, the chunker and the tagger, splits sentences and
clauses, and lets an :class:`InstructionReader` read each sentence: a condition governs the
clauses after it in its sentence (or, when it ends the sentence, the one clause before it); the
clause handlers (:mod:`aquachat.planning.interpret.clauses`) fill the intent builder, and
:func:`~aquachat.planning.interpret.builder.build_intent` completes the intent. The grammar and
its semantics are described in :mod:`aquachat.planning.interpret`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from aquachat.planning.controllability import lost_dofs
from aquachat.planning.intent import IntentError, MissionIntent
from aquachat.planning.interpret.builder import PendingAssignment, build_intent
from aquachat.planning.interpret.chunker import CageRef, Chunk, Chunker, RovRef
from aquachat.planning.interpret.clauses import read_clause
from aquachat.planning.interpret.conditions import (
    Condition,
    check_stated_fact,
    keeps_control,
    read_condition,
)
from aquachat.planning.interpret.context import (
    ContinuationFlags,
    ReadingContext,
    compact_cage_list,
)
from aquachat.planning.interpret.explain import (
    ExplainedSpan,
    builder_snapshot,
    snapshot_changes,
)
from aquachat.planning.interpret.lexer import normalise, tokenize
from aquachat.planning.interpret.sentences import Clause, has_order_adverb, split_sentences
from aquachat.planning.interpret.tagger import tag
from aquachat.world.models import Scenario

__all__ = [
    "MAX_INSTRUCTION_CHARS",
    "InstructionReader",
    "InterpretResult",
    "describe_intent",
    "explain",
    "interpret",
    "interpret_with_notes",
]

#: Longest instruction accepted (characters); longer text is refused.
MAX_INSTRUCTION_CHARS: int = 4000


@dataclass(frozen=True)
class InterpretResult:
    """An interpreted instruction.

    Attributes
    ----------
    intent : MissionIntent
        The checkable intent.
    notes : tuple of str
        What the operator should know: conditions found false (and so not applied), permissions
        that add no constraint, orders that cannot be enforced, capability not checked.
    """

    intent: MissionIntent
    notes: tuple[str, ...] = ()


class InstructionReader:
    """Reads the sentences of one instruction into ``context.builder``.

    Parameters
    ----------
    scenario : Scenario
        The world.
    norm : str
        The normalised instruction.
    """

    def __init__(self, scenario: Scenario, norm: str, *, trace: bool = False) -> None:
        self.context = ReadingContext(scenario, norm)
        #: with ``trace``: (clause, what it changed in the intent) per clause read
        self.trace: list[tuple[Clause, list[str]]] | None = [] if trace else None

    def read(self, items: list[Chunk]) -> None:
        """Read the tagged chunks of the whole instruction.

        Raises
        ------
        IntentError
            Empty text, names the world lacks, words not understood (naming them, with what was
            understood), or whatever a clause cannot express.
        """
        ctx = self.context
        if not any(it.role not in ("SEP", "END", "FILLER", "CONJ", "THEN") for it in items):
            raise IntentError("the instruction is empty; say what to inspect, e.g. "
                              "'Inspect all fish nets.'")
        refuse_vague_or_workload(items, ctx)
        unknown = [it.text for it in items if it.role == "UNKNOWN"]
        if unknown:
            # check names first so "cage 9" is reported as such even next to unknown words
            ctx.check_names(items)
            understood = " ".join(it.text for it in items if it.role not in ("UNKNOWN",))
            words = ", ".join(f"'{w}'" for w in dict.fromkeys(unknown))
            err = IntentError(
                f"could not understand {words} in the instruction; understood only: "
                f"'{understood.strip() or '(nothing)'}' - rephrase without those words"
            )
            err.understood_items = [it for it in items if it.role != "UNKNOWN"]  # type: ignore[attr-defined]
            raise err
        ctx.check_names(items)
        for sentence in split_sentences(items, ctx.norm):
            self.sentence(sentence)

    def sentence(self, clauses: list[Clause]) -> None:
        """One sentence. A condition governs the clauses after it, or, when it ends the
        sentence, the one clause before it.

        Raises
        ------
        IntentError
            Two conditions in one sentence, or a condition with nothing to do.
        """
        ctx = self.context
        ctx.last_flags = ContinuationFlags()
        where = [k for k, cl in enumerate(clauses) if cl.has("IF", "UNLESS")]
        if len(where) > 1:
            raise IntentError(f"two conditions in one sentence ('{clauses[where[1]].text}'); "
                              "give each condition its own sentence")
        if not where:
            self.group(clauses, None)
            return
        k = where[0]
        if len(clauses) == 1:
            raise IntentError(f"'{clauses[0].text}' is a condition with nothing to do when "
                              "it holds")
        if k < len(clauses) - 1:
            before, scoped = clauses[:k], clauses[k + 1:]
        else:
            before, scoped = clauses[:k - 1], clauses[k - 1:k]
        for cl in clauses[:k]:  # a pronoun in the condition refers to an ROV named before it
            for it in cl.items:
                if isinstance(it.payload, RovRef) and it.payload.kind == "ids":
                    ctx.last_rovs = ctx.rovs_of(it.payload)
        self.group(before, None)
        cond = read_condition(ctx, clauses[k])
        self.group(scoped, cond)

    def group(self, clauses: list[Clause], cond: Condition | None) -> None:
        """Clauses read together (one sentence, or the part a condition governs).

        A restrictive consequence without its own ROV applies to the ROVs the condition holds
        for; a false condition's clauses are only checked, and a note says they were not applied.
        An order adverb ending the group, with no order word before it, orders every assignment
        of the group.
        """
        if not clauses:
            return
        ctx = self.context
        if cond is None:
            for cl in clauses:
                check_stated_fact(ctx, cl)
        # a final order adverb distributes over parallel assignments
        # (a trailing "..., docking whenever necessary" does not hide it)
        body = list(clauses)
        while len(body) > 1 and set(body[-1].roles()) <= _NO_TASK_ROLES:
            body.pop()
        distribute = len(body) > 1 and has_order_adverb(body[-1]) and not any(
            has_order_adverb(c) for c in body[:-1])
        if cond is not None and not cond.holds_for:
            for cl in clauses:
                read_clause(ctx, cl, default_rovs=(), dry_run=True)
            consequence = "; ".join(c.text for c in clauses)
            ctx.builder.notes.append(
                f"Condition not met: {cond.explanation}; '{consequence}' not applied."
            )
            return
        default_rovs = cond.holds_for if cond is not None else ()
        made: list[PendingAssignment] = []
        prev_subject: tuple[str, ...] = ()
        for k, cl in enumerate(clauses):
            before = builder_snapshot(ctx.builder) if self.trace is not None else None
            got = read_clause(ctx, cl, default_rovs=default_rovs, prev_subject=prev_subject,
                              sentence_then=k > 0 and cl.then_before)
            if self.trace is not None and before is not None:
                self.trace.append((cl, snapshot_changes(before, builder_snapshot(ctx.builder))))
            if got is not None:
                made.extend(got[0])
                prev_subject = got[1]
        if distribute:
            for p in made:
                p.ordered = p.ordered or len(p.cages) > 1 or p.rest


#: roles of a clause that asks for nothing (docking is a rule, politeness adds nothing)
_NO_TASK_ROLES = frozenset({"DOCK", "FILLER", "BE", "STATION"})


def refuse_vague_or_workload(items: Sequence[Chunk], ctx: ReadingContext) -> None:
    """Refuse a share of the work ("most", "evenly") or a vague quantity ("some cages").

    A mission intent names cages per ROV; a share cannot be written in it, and reading one
    silently (as no constraint, or as a guessed split) would plan another job. The refusal says
    so and suggests an explicit split.

    Raises
    ------
    IntentError
        When any such word is present.
    """
    sc = ctx.scenario
    for it in items:
        if it.role == "WORKLOAD":
            cages = sc.cage_ids
            rovs = [r.id for r in sc.rovs if keeps_control(r)] or list(sc.rov_ids)
            half = (len(cages) + 1) // 2
            example = (f"{rovs[0]} inspects {compact_cage_list(cages[:half], cages)}; "
                       f"{rovs[1]} inspects the rest" if len(rovs) > 1 else
                       f"{rovs[0]} inspects {compact_cage_list(cages, cages)}")
            raise IntentError(
                f"'{it.text}' asks for a share of the work, which a mission intent cannot "
                "state (it names the cages of each ROV); name the cages for each ROV - "
                f"did you mean, for example: '{example}'?")
        if it.role == "VAGUE":
            raise IntentError(f"'{it.text}' does not say which cages; name the cages (e.g. "
                              f"'cages 1-3') or say 'all cages'")


def _check_capability(ctx: ReadingContext) -> None:
    """Every ROV given cages (or used) keeps 4-DOF control (RULES §3.6), else refuse."""
    sc = ctx.scenario
    seen: set[str] = set()
    for rov_id, where in ctx.builder.check_capable:
        if rov_id in seen:
            continue
        seen.add(rov_id)
        rov = sc.rov_by_id[rov_id]
        if not keeps_control(rov):
            failed = ", ".join(map(str, rov.failed_thrusters))
            lost = ", ".join(lost_dofs(rov.K, rov.health_factors)) or "4-DOF control"
            raise IntentError(f"'{where}': {rov_id} cannot inspect - with thrusters {failed} "
                              f"failed it loses {lost}, so it must dock at once "
                              "(RULES.md §3.6)")


def _battery_cap_notes(intent: MissionIntent, sc: Scenario) -> list[str]:
    """A note per capped ROV that must recharge before any inspection it may do."""
    notes: list[str] = []
    for r, cap in intent.battery_cap.items():
        need = sc.rules.min_battery + sc.rules.inspection_cost
        if cap < need and any(intent.may_inspect(sc, r, c) for c in intent.cages):
            notes.append(f"{r}: with the {cap:g} % cap it must recharge before any inspection "
                         f"(one needs {need:g} %).")
    return notes


def interpret_with_notes(instruction: str, scenario: Scenario) -> InterpretResult:
    """Interpret an operator instruction on a world, with notes for the operator.

    Parameters
    ----------
    instruction : str
        Free text, e.g. ``"ROV1 to inspect cages 1-3 and dock, ROV2 to inspect remaining"``.
    scenario : Scenario
        The world the ids resolve against (cage ranges, "the rest", conditions).

    Returns
    -------
    InterpretResult
        The intent (``text`` = the instruction) and notes.

    Raises
    ------
    IntentError
        With a one-line reason: unknown names, rule-breaking requests, contradictions,
        words not understood, text longer than :data:`MAX_INSTRUCTION_CHARS`.
    """
    if not isinstance(instruction, str):
        raise IntentError(f"instruction: expected text, got {type(instruction).__name__}")
    if len(instruction) > MAX_INSTRUCTION_CHARS:
        raise IntentError(f"instruction: {len(instruction)} characters is longer than the "
                          f"limit of {MAX_INSTRUCTION_CHARS}")
    norm = normalise(instruction)
    items = tag(Chunker(tokenize(instruction), norm).run())
    try:
        result, _ = _read_items(items, scenario, norm, instruction)
    except IntentError as err:
        understood = getattr(err, "understood_items", None)
        if understood is None:
            raise
        raise IntentError(err.reason + _suggestion(understood, scenario, norm)) from None
    return result


def _read_items(items: list[Chunk], scenario: Scenario, norm: str, text: str, *,
                trace: bool = False) -> tuple[InterpretResult, InstructionReader]:
    """Read tagged chunks into a checked intent with its notes (and the reader, for traces)."""
    reader = InstructionReader(scenario, norm, trace=trace)
    reader.read(items)
    ctx = reader.context
    intent = build_intent(ctx.builder, text)
    notes = list(ctx.builder.notes)
    _check_capability(ctx)
    notes.extend(_battery_cap_notes(intent, scenario))
    return InterpretResult(intent=intent, notes=tuple(dict.fromkeys(notes))), reader


def _suggestion(understood: list[Chunk], scenario: Scenario, norm: str) -> str:
    """"; did you mean: <the intent without the words not understood>?" when that reads, and
    differs from the default of inspecting every cage with no constraint (which would suggest
    nothing the operator said)."""
    try:
        res, _ = _read_items(understood, scenario, norm, "")
    except IntentError:
        return ""
    plain = MissionIntent.inspect_all(scenario, text="")
    if res.intent == plain and any(isinstance(it.payload, CageRef | RovRef)
                                   and getattr(it.payload, "kind", "") != "all"
                                   for it in understood):
        return ""
    return f"; did you mean: {describe_intent(res.intent, scenario)}?"


def explain(instruction: str, scenario: Scenario) -> tuple[ExplainedSpan, ...]:
    """Which words of an instruction produced which part of its intent.

    Parameters
    ----------
    instruction : str
        Free text (as for :func:`interpret`).
    scenario : Scenario
        The world.

    Returns
    -------
    tuple of ExplainedSpan
        One per part a clause produced (its character range in ``instruction``), then the
        decisions about the whole instruction (``start == end``): the cages inspected when no
        clause names them, and the final intent.

    Raises
    ------
    IntentError
        As :func:`interpret` (an instruction that is refused has nothing to explain).
    """
    norm = normalise(instruction)
    items = tag(Chunker(tokenize(instruction), norm).run())
    result, reader = _read_items(items, scenario, norm, instruction, trace=True)
    spans: list[ExplainedSpan] = []
    for cl, parts in reader.trace or ():
        start = min(it.start for it in cl.items)
        end = max(it.end for it in cl.items)
        spans.extend(ExplainedSpan(start, end, instruction[start:end], part) for part in parts)
    b = reader.context.builder
    n = len(instruction)
    if b.global_cages is None and not b.global_rest and not b.narrow:
        spans.append(ExplainedSpan(n, n, "", "no words name the mission's cages: "
                                   "every cage of the world is inspected (RULES.md §5)"))
    spans.append(ExplainedSpan(n, n, "", f"intent: {describe_intent(result.intent, scenario)}"))
    return tuple(spans)


def interpret(instruction: str, scenario: Scenario) -> MissionIntent:
    """Interpret an operator instruction on a world (see :mod:`aquachat.planning.interpret`).

    Parameters
    ----------
    instruction : str
        Free text.
    scenario : Scenario
        The world.

    Returns
    -------
    MissionIntent
        ``text`` holds the instruction.

    Raises
    ------
    IntentError
        One-line reason (unknown names, rule-breaking requests, contradictions, words not
        understood).
    """
    return interpret_with_notes(instruction, scenario).intent


def describe_intent(intent: MissionIntent, scenario: Scenario) -> str:
    """A short human-readable summary of an intent, for the CLI.

    Parameters
    ----------
    intent : MissionIntent
        The intent.
    scenario : Scenario
        The world (for compact cage ranges).

    Returns
    -------
    str
        E.g. ``"Inspect cage_1..cage_5; ROV1 exactly cage_1, cage_2, cage_3; ROV2 exactly
        cage_4, cage_5"``.
    """
    world = scenario.cage_ids
    parts = [f"Inspect {compact_cage_list(intent.cages, world) or 'no cages'}"]
    for a in intent.assignments:
        how = "exactly" if a.exclusive else "at least"
        lst = " then ".join(a.cages) if a.ordered else ", ".join(a.cages)
        parts.append(f"{a.rov} {how} {lst}" + (" (in this order)" if a.ordered else ""))
    for r, cs in intent.forbidden.items():
        parts.append(f"{r} not {', '.join(cs)}")
    for r in intent.idle_rovs:
        parts.append(f"{r} idle")
    for r, cap in intent.battery_cap.items():
        parts.append(f"{r} battery capped at {cap:g} %")
    for r, d in intent.max_net_depth.items():
        parts.append(f"{r} nets no deeper than {d:g} m")
    return "; ".join(parts)
