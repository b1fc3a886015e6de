"""The mission intent under construction while an instruction is read, and its completion.

The clause handlers record what each clause asks for in an :class:`IntentBuilder` (the mission's
cages, per-ROV :class:`PendingAssignment`, forbidden cages, idle ROVs, caps, depth limits, notes);
:func:`build_intent` then resolves what only the whole instruction decides ("the rest", the
default cages, the ROVs left idle by "use only ROV1") into a :class:`MissionIntent`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from aquachat.planning.intent import Assignment, IntentError, MissionIntent
from aquachat.world.models import Scenario

__all__ = ["IntentBuilder", "PendingAssignment", "build_intent"]


@dataclass
class PendingAssignment:
    """One ROV's cages as read so far (mutable until the instruction is read).

    Attributes
    ----------
    rov : str
        The ROV id.
    cages : list of str
        Cage ids, in the order named (empty for "the rest" until it is resolved).
    rest : bool
        The ROV takes "the rest" / "the remaining" / "the others".
    ordered : bool
        The cages must be inspected in this order.
    exclusive : bool
        The ROV inspects exactly these cages (else at least these).
    except_cages : list of str
        Cages left out of "the rest" ("the rest except cage 3").
    order_word : bool
        The clause had an order word ("then", "first"), even with a single cage.
    clause : str
        The clause it came from, for messages.
    rest_count : int or None
        How many cages "the rest" was said to be ("the remaining two"): checked when resolved.
    """

    rov: str
    cages: list[str]
    rest: bool = False
    ordered: bool = False
    exclusive: bool = True
    except_cages: list[str] = field(default_factory=list)
    order_word: bool = False
    clause: str = ""
    rest_count: int | None = None


@dataclass
class IntentBuilder:
    """Everything the clauses of one instruction asked for, merged as they are read.

    Attributes
    ----------
    scenario : Scenario
        The world.
    global_cages : list of str or None
        The mission's cages named by clauses without an ROV subject (None: none named).
    global_rest : bool
        A clause without an ROV asked for "the rest".
    global_excluded : list of str
        Cages left out of the mission ("except cage 3", "skip deep cages").
    assignments : dict of str to PendingAssignment
        Per ROV id.
    forbidden : dict of str to list of str
        Cages each ROV must not inspect.
    idle : list of str
        ROVs that stay idle.
    used : list of str
        ROVs named as the mission's users ("use only ROV1"): the others are idle.
    battery_cap : dict of str to float
        Usable start battery per ROV (%).
    max_net_depth : dict of str to float
        Deepest net bottom per ROV (m).
    notes : list of str
        Notes for the operator, in reading order.
    check_capable : list of (str, str)
        (ROV id, clause) pairs whose 4-DOF control is checked at the end.
    narrow : bool
        "nothing else": the mission is the cages the instruction names, never all cages.
    team_rest : list of (tuple of str, str)
        "ROV2 and ROV3 the others": (ROVs, clause); no other ROV may inspect the rest.
    """

    scenario: Scenario
    global_cages: list[str] | None = None
    global_rest: bool = False
    global_excluded: list[str] = field(default_factory=list)
    assignments: dict[str, PendingAssignment] = field(default_factory=dict)
    forbidden: dict[str, list[str]] = field(default_factory=dict)
    idle: list[str] = field(default_factory=list)
    used: list[str] = field(default_factory=list)
    battery_cap: dict[str, float] = field(default_factory=dict)
    max_net_depth: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    check_capable: list[tuple[str, str]] = field(default_factory=list)
    narrow: bool = False
    team_rest: list[tuple[tuple[str, ...], str]] = field(default_factory=list)

    def add_global(self, cages: Sequence[str]) -> None:
        """Add cages to the mission's cages (keeping first-named order)."""
        if self.global_cages is None:
            self.global_cages = []
        for c in cages:
            if c not in self.global_cages:
                self.global_cages.append(c)

    def forbid(self, rov: str, cages: Sequence[str]) -> None:
        """Forbid ``rov`` the ``cages``."""
        lst = self.forbidden.setdefault(rov, [])
        for c in cages:
            if c not in lst:
                lst.append(c)

    def set_depth(self, rov: str, depth: float) -> None:
        """Limit ``rov`` to nets no deeper than ``depth`` m (the tightest limit wins)."""
        old = self.max_net_depth.get(rov)
        self.max_net_depth[rov] = depth if old is None else min(old, depth)

    def set_cap(self, rov: str, cap: float) -> None:
        """Cap ``rov``'s usable start battery at ``cap`` % (the tightest cap wins)."""
        old = self.battery_cap.get(rov)
        self.battery_cap[rov] = cap if old is None else min(old, cap)

    def make_idle(self, rov: str) -> None:
        """Keep ``rov`` idle."""
        if rov not in self.idle:
            self.idle.append(rov)

    def assign(self, p: PendingAssignment) -> None:
        """Record an assignment, merging it into an earlier one of the same ROV.

        Raises
        ------
        IntentError
            When "the rest" and other cages go to the same ROV in separate clauses.
        """
        old = self.assignments.get(p.rov)
        if old is None:
            self.assignments[p.rov] = p
            return
        if old.rest or p.rest:
            raise IntentError(f"{p.rov} is given 'the rest' and other cages in separate "
                              f"clauses ('{old.clause}', '{p.clause}'); say it in one clause")
        for c in p.cages:
            if c not in old.cages:
                old.cages.append(c)
        old.ordered = old.ordered or p.ordered or p.order_word
        old.exclusive = old.exclusive or p.exclusive
        old.except_cages.extend(p.except_cages)


def _mission_cages(b: IntentBuilder) -> tuple[str, ...]:
    """The cages to inspect, in world order (appends a note when the union of exact lists is
    used)."""
    sc = b.scenario
    excluded = set(b.global_excluded)
    if b.global_cages is None or b.global_rest:
        base = list(sc.cage_ids)
    else:
        base = [c for c in sc.cage_ids if c in b.global_cages]
    cages = tuple(c for c in base if c not in excluded)
    pend = list(b.assignments.values())
    if b.narrow and b.global_cages is None:
        # "nothing else": only the cages the assignments name
        if b.global_rest or b.team_rest or any(p.rest for p in pend):
            raise IntentError("'nothing else' and 'the rest' contradict each other; name the "
                              "cages to inspect")
        union = {c for p in pend for c in p.cages}
        if not union:
            raise IntentError("'nothing else' but the instruction names no cages; name them")
        return tuple(c for c in sc.cage_ids if c in union and c not in excluded)
    if (b.global_cages is None and not b.global_rest and pend and not any(p.rest for p in pend)
            and all(r in b.idle or (r in b.assignments and b.assignments[r].exclusive)
                    for r in sc.rov_ids)):
        # every ROV got its exact list and no sentence names the cages: the mission is the union
        union = {c for p in pend for c in p.cages}
        cages = tuple(c for c in sc.cage_ids if c in union and c not in excluded)
        left = [c for c in sc.cage_ids if c not in union]
        if left:
            b.notes.append(f"Every ROV has its exact list, so only the assigned cages are "
                           f"inspected; {', '.join(left)} not.")
    return cages


def _resolve_rest(b: IntentBuilder, cages: Sequence[str]) -> None:
    """Give the ROV that takes "the rest" the mission's cages no other assignment names."""
    rest = [p for p in b.assignments.values() if p.rest]
    if len(rest) > 1:
        raise IntentError(f"'the rest' is given to {len(rest)} ROVs "
                          f"({', '.join(p.rov for p in rest)}); give it to one")
    for p in rest:
        taken = {c for q in b.assignments.values() if q is not p for c in q.cages}
        p.cages = [c for c in cages if c not in taken and c not in p.except_cages]
        if not p.cages:
            raise IntentError(f"'{p.clause}': no cages are left for {p.rov}")
        if p.rest_count is not None and p.rest_count != len(p.cages):
            raise IntentError(f"'{p.clause}' says {p.rest_count} cages, but the rest is "
                              f"{len(p.cages)} ({', '.join(p.cages)})")
        p.ordered = p.ordered and len(p.cages) > 1


def _resolve_team_rest(b: IntentBuilder, cages: Sequence[str]) -> None:
    """"ROV2 and ROV3 the rest": the ROVs outside the team may not inspect the rest."""
    if not b.team_rest:
        return
    if len(b.team_rest) > 1 or any(p.rest for p in b.assignments.values()):
        raise IntentError("'the rest' is given twice; give it once")
    team, clause = b.team_rest[0]
    taken = {c for p in b.assignments.values() for c in p.cages}
    rest = [c for c in cages if c not in taken]
    if not rest:
        raise IntentError(f"'{clause}': no cages are left for {' and '.join(team)}")
    for r in b.scenario.rov_ids:
        if r not in team and r not in b.assignments:
            b.forbid(r, rest)


def _idle_rovs(b: IntentBuilder) -> list[str]:
    """The idle ROVs: those named idle, and, when users are named for the whole mission, every
    other ROV without an assignment."""
    idle = list(b.idle)
    if b.used:
        for r in b.scenario.rov_ids:
            if r not in b.used and r not in idle and r not in b.assignments:
                idle.append(r)
    return idle


def build_intent(b: IntentBuilder, text: str) -> MissionIntent:
    """Resolve what the whole instruction decides and check the intent on the world.

    Parameters
    ----------
    b : IntentBuilder
        What the clauses asked for (its notes may get one more; "the rest" is resolved in place).
    text : str
        The instruction, kept in the intent.

    Returns
    -------
    MissionIntent
        With no problems on ``b.scenario``.

    Raises
    ------
    IntentError
        "The rest" for several ROVs or with nothing left, no cage left, or a contradiction
        (:meth:`MissionIntent.problems`).
    """
    sc = b.scenario
    cages = _mission_cages(b)
    _resolve_rest(b, cages)
    _resolve_team_rest(b, cages)
    idle = _idle_rovs(b)
    assignments = tuple(
        Assignment(rov=p.rov, cages=tuple(p.cages), ordered=p.ordered and len(p.cages) > 1,
                   exclusive=p.exclusive)
        for p in sorted(b.assignments.values(), key=lambda p: sc.rov_ids.index(p.rov))
    )
    intent = MissionIntent(
        cages=cages,
        assignments=assignments,
        forbidden={r: tuple(cs) for r, cs in b.forbidden.items() if cs},
        idle_rovs=tuple(r for r in sc.rov_ids if r in idle),
        battery_cap=dict(b.battery_cap),
        max_net_depth=dict(b.max_net_depth),
        text=text,
    )
    if not intent.cages:
        raise IntentError("the instruction leaves no cage to inspect")
    problems = intent.problems(sc)
    if problems:
        raise IntentError(f"the instruction contradicts itself or the world: {problems[0]}"
                          + (f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""))
    return intent
