"""Mission intent: what an instruction asks for, as an explicit, checkable object (RULES.md §5).

The intent is what every planner (exact or language model) must satisfy and what the validator's
task rule (rule 8) checks. Interpreters (:mod:`aquachat.planning.interpret` for the deterministic
one, the LLM interpreter later) fill it from an operator's instruction.
"""

from __future__ import annotations

from functools import cached_property

from pydantic import BaseModel, ConfigDict, Field

from aquachat.world.models import Scenario

__all__ = ["Assignment", "IntentError", "MissionIntent"]


class IntentError(ValueError):
    """An instruction cannot be turned into an intent: names what the world lacks, or asks for
    something the rules forbid. ``reason`` is the one-line explanation shown to the operator."""

    def __init__(self, reason: str):
        reason = " ".join(reason.split())  # one line, even when it quotes multi-line input
        self.reason = reason
        super().__init__(reason)


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Assignment(_Frozen):
    """Cages an ROV must inspect.

    Attributes
    ----------
    rov : str
        ROV id.
    cages : tuple of str
        Cage ids the ROV must inspect.
    ordered : bool
        The ROV must inspect them in the given order (other inspections may not interleave
        when ``exclusive``).
    exclusive : bool
        The ROV inspects exactly these cages and no others ("ROV1 only cage 1", or an explicit
        split of the work such as "ROV1 cages 1-3, ROV2 the rest").
    """

    rov: str
    cages: tuple[str, ...]
    ordered: bool = False
    exclusive: bool = True


class MissionIntent(_Frozen):
    """The checkable content of an instruction.

    Attributes
    ----------
    cages : tuple of str
        Cages that must be inspected, each exactly once; no other cage may be inspected.
    assignments : tuple of Assignment
        Per-ROV required cages (at most one assignment per ROV).
    forbidden : dict
        ROV id -> cage ids it must not inspect.
    idle_rovs : tuple of str
        ROVs that must not be used (no inspection; they may still dock if away from a station).
    battery_cap : dict
        ROV id -> cap on the usable starting battery in percent (plan as if the ROV starts with
        ``min(actual, cap)``).
    max_net_depth : dict
        ROV id -> deepest net bottom (m below the surface, positive) that ROV may inspect.
    text : str
        The instruction it came from.
    """

    cages: tuple[str, ...]
    assignments: tuple[Assignment, ...] = ()
    forbidden: dict[str, tuple[str, ...]] = Field(default_factory=dict)
    idle_rovs: tuple[str, ...] = ()
    battery_cap: dict[str, float] = Field(default_factory=dict)
    max_net_depth: dict[str, float] = Field(default_factory=dict)
    text: str = ""

    @classmethod
    def inspect_all(cls, scenario: Scenario, text: str = "Inspect all fish nets.") -> MissionIntent:
        """The default intent: every cage, no constraints."""
        return cls(cages=scenario.cage_ids, text=text)

    def assignment_for(self, rov: str) -> Assignment | None:
        """The assignment of one ROV, if any."""
        for a in self.assignments:
            if a.rov == rov:
                return a
        return None

    def start_battery(self, scenario: Scenario, rov: str) -> float:
        """Battery level (percent) a plan for ``rov`` starts from, after the cap."""
        level = scenario.rov_by_id[rov].battery
        cap = self.battery_cap.get(rov)
        return level if cap is None else min(level, cap)

    @cached_property
    def cage_set(self) -> frozenset[str]:
        """:attr:`cages` as a set (computed once: membership in O(1) for large worlds)."""
        return frozenset(self.cages)

    def may_inspect(self, scenario: Scenario, rov: str, cage: str) -> bool:
        """Whether the intent allows ``rov`` to inspect ``cage`` (ignores vehicle capability)."""
        if cage not in self.cage_set or rov in self.idle_rovs:
            return False
        if cage in self.forbidden.get(rov, ()):
            return False
        limit = self.max_net_depth.get(rov)
        if limit is not None and scenario.cage_by_id[cage].depth > limit + 1e-9:
            return False
        mine = self.assignment_for(rov)
        if mine is not None and mine.exclusive and cage not in mine.cages:
            return False
        for other in self.assignments:
            if other.rov != rov and cage in other.cages:
                return False
        return True

    def problems(self, scenario: Scenario) -> list[str]:
        """Inconsistencies with a world: unknown ids, contradictions. Empty when usable."""
        out: list[str] = []
        cages, rovs = set(scenario.cage_ids), set(scenario.rov_ids)

        def known_cage(c: str, where: str) -> None:
            if c not in cages:
                out.append(f"{where}: cage {c!r} is not in the world ({', '.join(sorted(cages))})")

        def known_rov(r: str, where: str) -> None:
            if r not in rovs:
                out.append(f"{where}: ROV {r!r} is not in the world ({', '.join(sorted(rovs))})")

        for c in self.cages:
            known_cage(c, "cages")
        if len(set(self.cages)) != len(self.cages):
            out.append("cages: a cage is listed twice")
        seen_rovs: set[str] = set()
        owner: dict[str, str] = {}
        for a in self.assignments:
            known_rov(a.rov, "assignments")
            if a.rov in seen_rovs:
                out.append(f"assignments: {a.rov} has two assignments")
            seen_rovs.add(a.rov)
            for c in a.cages:
                known_cage(c, f"assignments[{a.rov}]")
                if c not in self.cages:
                    out.append(f"assignments[{a.rov}]: {c} is assigned but not to be inspected")
                if c in owner and owner[c] != a.rov:
                    out.append(f"assignments: {c} is assigned to both {owner[c]} and {a.rov}")
                owner[c] = a.rov
                if c in self.forbidden.get(a.rov, ()):
                    out.append(f"assignments[{a.rov}]: {c} is both assigned and forbidden")
            if a.rov in self.idle_rovs and a.cages:
                out.append(f"assignments[{a.rov}]: {a.rov} is also told to stay idle")
        for r, cs in self.forbidden.items():
            known_rov(r, "forbidden")
            for c in cs:
                known_cage(c, f"forbidden[{r}]")
        for r in self.idle_rovs:
            known_rov(r, "idle_rovs")
        for r, cap in self.battery_cap.items():
            known_rov(r, "battery_cap")
            if not 0.0 <= cap <= 100.0:
                out.append(f"battery_cap[{r}]: value {cap}: must be within 0..100 %")
        for r, depth in self.max_net_depth.items():
            known_rov(r, "max_net_depth")
            if depth < 0:
                out.append(f"max_net_depth[{r}]: value {depth}: must be >= 0 m")
        if not out:
            for c in self.cages:
                if not any(self.may_inspect(scenario, r, c) for r in scenario.rov_ids):
                    out.append(f"cages: no ROV is allowed to inspect {c}")
        return out
