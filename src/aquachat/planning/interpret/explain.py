"""What each part of an instruction contributed to its intent (``aquachat plan --explain``).

The reader records, clause by clause, how the intent under construction changed
(:func:`builder_snapshot` before and after each clause, :func:`snapshot_changes` between them);
:func:`explain` returns those as :class:`ExplainedSpan` s -- character ranges of the instruction
with the part of the intent they produced -- followed by what was decided for the instruction as a
whole (the default "all cages", "the rest", the users named, the final intent).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from aquachat.planning.interpret.builder import IntentBuilder

__all__ = ["ExplainedSpan", "builder_snapshot", "snapshot_changes"]


@dataclass(frozen=True)
class ExplainedSpan:
    """Words of the instruction and the part of the intent they produced.

    Attributes
    ----------
    start, end : int
        Character range in the instruction (``start == end`` for a decision about the whole
        instruction rather than some of its words).
    text : str
        ``instruction[start:end]``.
    part : str
        What those words produced, e.g. ``"ROV1 inspects exactly cage_2, cage_4"``.
    """

    start: int
    end: int
    text: str
    part: str


def builder_snapshot(b: IntentBuilder) -> dict[str, Any]:
    """A comparable copy of what the builder holds (for :func:`snapshot_changes`)."""
    return {
        "mission cages": tuple(b.global_cages) if b.global_cages is not None else None,
        "the rest of the cages": b.global_rest,
        "left out": tuple(dict.fromkeys(b.global_excluded)),
        "assignments": {r: (tuple(p.cages), p.rest, p.ordered or p.order_word, p.exclusive)
                        for r, p in b.assignments.items()},
        "forbidden": {r: tuple(cs) for r, cs in b.forbidden.items()},
        "idle": tuple(b.idle),
        "users": tuple(b.used),
        "battery cap": dict(b.battery_cap),
        "depth limit": dict(b.max_net_depth),
        "nothing else": b.narrow,
        "team rest": tuple(t for t, _ in b.team_rest),
    }


def _assignment_text(rov: str, value: tuple[tuple[str, ...], bool, bool, bool]) -> str:
    cages, rest, ordered, exclusive = value
    what = "the rest" if rest else (" then ".join(cages) if ordered else ", ".join(cages))
    how = "exactly" if exclusive else "at least"
    return f"{rov} inspects {how} {what}" + (" (in this order)" if ordered and not rest else "")


def snapshot_changes(before: dict[str, Any], after: dict[str, Any]) -> list[str]:
    """The parts of the intent that changed between two snapshots, one line each."""
    out: list[str] = []
    if after["mission cages"] != before["mission cages"]:
        new = [c for c in after["mission cages"] or () if c not in (before["mission cages"] or ())]
        out.append(f"cages to inspect: {', '.join(new)}")
    if after["the rest of the cages"] and not before["the rest of the cages"]:
        out.append("cages to inspect: every cage not named otherwise")
    new_out = [c for c in after["left out"] if c not in before["left out"]]
    if new_out:
        out.append(f"left out of the mission: {', '.join(new_out)}")
    for rov, value in after["assignments"].items():
        if before["assignments"].get(rov) != value:
            out.append(_assignment_text(rov, value))
    for rov, cages in after["forbidden"].items():
        new = [c for c in cages if c not in before["forbidden"].get(rov, ())]
        if new:
            out.append(f"{rov} must not inspect {', '.join(new)}")
    for key, fmt in (("idle", "{} stays idle"), ("users", "{} is a vehicle of the mission")):
        for rov in after[key]:
            if rov not in before[key]:
                out.append(fmt.format(rov))
    for rov, cap in after["battery cap"].items():
        if before["battery cap"].get(rov) != cap:
            out.append(f"{rov} battery capped at {cap:g} %")
    for rov, depth in after["depth limit"].items():
        if before["depth limit"].get(rov) != depth:
            out.append(f"{rov} nets no deeper than {depth:g} m")
    if after["nothing else"] and not before["nothing else"]:
        out.append("nothing else: only the cages named are inspected")
    for team in after["team rest"]:
        if team not in before["team rest"]:
            out.append(f"{' and '.join(team)} share the rest (no other ROV inspects it)")
    return out
