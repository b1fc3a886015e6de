"""Pass 4b of the interpreter: the clause handlers (one clause -> entries in the intent builder).

:func:`read_clause` reads one clause as a fixed sequence of named steps; each step either refuses
the clause (:class:`IntentError`), records what it asks for in the
:class:`~aquachat.planning.interpret.builder.IntentBuilder`, or passes the clause on:

1. :func:`read_despite_tail` -- "..., even though its thrusters failed": a capability claim
   (checked at the end) or a rule waiver (refused); the head is read as a clause of its own.
2. :func:`refuse_rule_breaking` -- "ignore the battery rule" is refused; "ignore cage 3" reads as
   "skip cage 3". :func:`refuse_fixed_settings` refuses a helix direction, a method, "which rule".
3. :func:`check_docking` -- docking words add no constraint; skipping docking or choosing a
   station is refused. :func:`refuse_bare_rovs` refuses ROVs with nothing to do.
4. :func:`collect_roles` -- one pass over the chunks: subject / agent / excepted ROVs, cages and
   excepted cages, quantities, "only", modal, permission, order word, "use", idle.
   :func:`check_companions`, :func:`is_thruster_fact` and :func:`resolve_subject` (elliptical
   continuations, the previous clause's subject, the condition's ROVs) finish the reading.
5. :func:`apply_battery_cap` -- "under 50% battery", "as if the batteries were at 50%".
6. :func:`apply_metres` -- "not deeper than 7 m" (a depth limit) or an inspection distance
   (refused unless it is the fixed standoff).
7. :func:`apply_idle` -- "ROV1 stays idle", "without ROV2", "don't use ROV1".
8. :func:`apply_cages` -- the cages: exclusions (:func:`apply_excluded_cages`), depth selections,
   the mission's cages, and assignments to one ROV (:func:`apply_one_rov_cages`) or several.

A new construction usually fits one step: add its words to
:mod:`aquachat.planning.interpret.lexicon`, read them in :func:`collect_roles` into a field of
:class:`ClauseReading`, and act on that field in the step it belongs to.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from aquachat.planning.intent import IntentError
from aquachat.planning.interpret.builder import PendingAssignment
from aquachat.planning.interpret.chunker import CageRef, Chunk, Quantity, RovRef, StationRef
from aquachat.planning.interpret.context import (
    DEEP_NET_DEPTH_M,
    ContinuationFlags,
    ReadingContext,
)
from aquachat.planning.interpret.lexicon import IGNORE_VERBS, THIRD_PERSON_VERB
from aquachat.planning.interpret.sentences import Clause, check_companions

__all__ = [
    "CageSelection",
    "ClauseOutcome",
    "ClauseReading",
    "apply_battery_cap",
    "apply_cages",
    "apply_excluded_cages",
    "apply_idle",
    "apply_metres",
    "apply_one_rov_cages",
    "check_docking",
    "collect_roles",
    "is_thruster_fact",
    "read_clause",
    "read_despite_tail",
    "refuse_bare_rovs",
    "refuse_fixed_settings",
    "refuse_rule_breaking",
    "resolve_subject",
]

#: what reading a clause gives: the assignments it made, and its subject (the ROVs it is about,
#: which the next clause of the sentence may continue); None for a clause read only for names
#: (a dry run, a statement of fact)
ClauseOutcome = tuple[list[PendingAssignment], tuple[str, ...]]

_THRUSTER_ROLES = {"THRUSTER", "THRUSTERS", "FAILED", "HEALTHY", "VERTICAL", "HORIZONTAL"}
_RULE_TOPICS = {"RULE", "BATTERY", "THRUSTER", "THRUSTERS", "FAILED", "DOCK", "DISTANCE", "DEPTH",
                "QTY", "DIRECTION", "METHOD", "STATION"}


@dataclass
class ClauseReading:
    """What one clause says, filled in by the steps of :func:`read_clause`.

    Attributes
    ----------
    clause : Clause
        The clause.
    roles : list of str
        Its chunks' roles, with a rule-breaking verb that only means "leave out" read as SKIP.
    role_set : set of str
        The same roles as a set.
    inherited : ContinuationFlags
        The previous clause's flags in this sentence.
    negated : bool
        A negation or a skip verb ("must not", "skip", "never"; "without ROVk" does not count).
    subject, agents : tuple of str
        ROVs before the verb / after "with", "for", "to" or the verb.
    except_rovs, without : tuple of str
        ROVs after "except" / after "without".
    cages, except_cages : list of CageRef
        Cages named / named after "except".
    quantities : list of Quantity
        Percentages and lengths.
    only_cages, only_rov : bool
        "only" about the cages ("inspect only cage 2") / about the ROV ("only ROV1", "alone").
    modal, permit : bool
        A requirement ("must") / a permission ("may").
    order_word : bool
        An order word or adverb.
    use, idle : bool
        A "use" verb / an idle word.
    thruster_words : bool
        Thruster-state words (only meaningful in a condition or a statement of fact).
    imperative : bool
        An imperative without an ROV subject (its cages are the mission's).
    rovs : tuple of str
        The ROVs the clause is about (subject, agents, or the condition's ROVs).
    nothing_else : bool
        "nothing else" / "no other cages": the instruction asks for nothing beyond the cages
        it names.
    explicit_rovs : bool
        An ROV is named by id or counted ("ROV1", "all three vehicles", "both robots"), not
        only as "the ROVs".
    """

    clause: Clause
    roles: list[str]
    role_set: set[str]
    inherited: ContinuationFlags
    negated: bool = False
    subject: tuple[str, ...] = ()
    agents: tuple[str, ...] = ()
    except_rovs: tuple[str, ...] = ()
    without: tuple[str, ...] = ()
    cages: list[CageRef] = field(default_factory=list)
    except_cages: list[CageRef] = field(default_factory=list)
    quantities: list[Quantity] = field(default_factory=list)
    only_cages: bool = False
    only_rov: bool = False
    modal: bool = False
    permit: bool = False
    order_word: bool = False
    use: bool = False
    idle: bool = False
    thruster_words: bool = False
    imperative: bool = False
    rovs: tuple[str, ...] = ()
    nothing_else: bool = False
    explicit_rovs: bool = False


@dataclass
class CageSelection:
    """The cages of a clause resolved against the world.

    Attributes
    ----------
    depth_refs : list of CageRef
        "deep cages" / "shallow cages".
    plain_refs : list of CageRef
        The other cage references.
    ids : list of str
        Cage ids of ``plain_refs``, in the order named (depth selections may add to it).
    rest : bool
        "the rest" is among them.
    has_quantity : bool
        The clause has a quantity (a cap or a depth: not a bare "ROV1, 50%" assignment).
    ordered : bool
        An order word (without "in any order") or an ordered list.
    except_ids : list of str
        Cage ids after "except".
    """

    depth_refs: list[CageRef]
    plain_refs: list[CageRef]
    ids: list[str]
    rest: bool
    has_quantity: bool
    ordered: bool
    except_ids: list[str]


# ============================================================================ the driver
def read_clause(
    ctx: ReadingContext,
    cl: Clause,
    *,
    default_rovs: tuple[str, ...],
    prev_subject: tuple[str, ...] = (),
    sentence_then: bool = False,
    dry_run: bool = False,
) -> ClauseOutcome | None:
    """Read one clause into ``ctx.builder``.

    Parameters
    ----------
    ctx : ReadingContext
        The reading.
    cl : Clause
        The clause.
    default_rovs : tuple of str
        The ROVs a restrictive clause without its own ROV applies to (a condition's ROVs).
    prev_subject : tuple of str
        The previous clause's subject in this group (continued by elliptical clauses).
    sentence_then : bool
        "then" joined this clause to the previous one.
    dry_run : bool
        Only check the clause (a condition found false): nothing is recorded.

    Returns
    -------
    ClauseOutcome or None
        The assignments made and the clause's subject; None for a dry run or a statement of fact.

    Raises
    ------
    IntentError
        Whatever the clause asks that cannot be expressed or breaks a rule.
    """
    if "DESPITE" in cl.roles():
        return read_despite_tail(ctx, cl, default_rovs=default_rovs,
                                 prev_subject=prev_subject, dry_run=dry_run)
    roles = refuse_rule_breaking(cl)
    role_set = set(roles)
    refuse_fixed_settings(cl, role_set)
    reading = ClauseReading(cl, roles, role_set, ctx.last_flags,
                            negated=_is_negated(cl, role_set))
    check_docking(reading)
    refuse_bare_rovs(reading)
    collect_roles(ctx, reading)
    if reading.nothing_else and not dry_run:
        ctx.builder.narrow = True
    check_companions(cl)
    if is_thruster_fact(reading):
        return None  # a statement of fact, checked by check_stated_fact
    resolve_subject(ctx, reading, default_rovs=default_rovs, prev_subject=prev_subject,
                    dry_run=dry_run)
    if dry_run:
        return None
    apply_battery_cap(ctx, reading)
    apply_metres(ctx, reading)
    if apply_idle(ctx, reading):
        return [], reading.subject
    return apply_cages(ctx, reading, prev_subject=prev_subject, sentence_then=sentence_then)


def _is_negated(cl: Clause, role_set: set[str]) -> bool:
    """A skip verb, or a negation other than "without" before an ROV."""
    items = cl.items
    return "SKIP" in role_set or any(
        it.role == "NEG" and not (it.text == "without" and k + 1 < len(items)
                                  and isinstance(items[k + 1].payload, RovRef))
        for k, it in enumerate(items))


# ============================================================================ 1. "despite ..."
def read_despite_tail(
    ctx: ReadingContext,
    cl: Clause,
    *,
    default_rovs: tuple[str, ...],
    prev_subject: tuple[str, ...],
    dry_run: bool,
) -> ClauseOutcome | None:
    """"X even though its thrusters failed": read X; its ROVs' 4-DOF control is checked.

    Raises
    ------
    IntentError
        When the tail waives a rule ("despite the battery rule") or is not about thrusters.
    """
    items = cl.items
    roles = cl.roles()
    k = roles.index("DESPITE")
    tail = Clause(items[k + 1:], cl.norm)
    head = Clause(items[:k], cl.norm)
    trs = set(tail.roles())
    if trs & {"BATTERY", "RULE", "DOCK", "DISTANCE", "QTY"}:
        raise IntentError(f"'{cl.text}' asks to waive a rule; the battery, docking and "
                          "inspection rules are fixed (RULES.md §3)")
    if not trs & {"THRUSTER", "THRUSTERS", "FAILED"}:
        raise IntentError(f"could not understand '{tail.text}' after "
                          f"'{items[k].text}'")
    got = read_clause(ctx, head, default_rovs=default_rovs, prev_subject=prev_subject,
                      dry_run=dry_run)
    subj = got[1] if got is not None and got[1] else ctx.last_rovs
    for r in subj:
        ctx.builder.check_capable.append((r, cl.text))
    return got


# ============================================================================ 2. rule breaking
def refuse_rule_breaking(cl: Clause) -> list[str]:
    """The clause's roles; "ignore cage 3" / "forget ROV2" read as SKIP, other breaks refused.

    Raises
    ------
    IntentError
        A request to break a rule ("ignore the battery rule", "regardless of battery").
    """
    roles = cl.roles()
    rs = set(roles)
    if "BREAK" in rs:
        topics = rs & _RULE_TOPICS
        ignoring = all(it.text.split()[0] in IGNORE_VERBS
                       for it in cl.items if it.role == "BREAK")
        if topics or not rs & {"CAGES", "ROVS"} or not ignoring:
            raise IntentError(f"'{cl.text}' asks to break a rule; the rules are fixed "
                              "(RULES.md §3) and a plan that breaks them is invalid")
        roles = ["SKIP" if r == "BREAK" else r for r in roles]
    return roles


def refuse_fixed_settings(cl: Clause, rs: set[str]) -> None:
    """Refuse a helix direction, an inspection method, or an unnamed rule.

    Raises
    ------
    IntentError
        Saying which rule fixes it.
    """
    if "DIRECTION" in rs:
        raise IntentError(f"'{cl.text}': the helix direction of each inspection is set by "
                          "the alternation rule (RULES.md §3.4) and cannot be requested")
    if "METHOD" in rs:
        raise IntentError(f"'{cl.text}': inspections use the 'standard' method only "
                          "(RULES.md §3.3)")
    if "RULE" in rs and not rs & {"BATTERY", "QTY", "DEPTH"}:
        raise IntentError(f"could not understand '{cl.text}': which rule? the rules are "
                          "fixed (RULES.md §3)")


# ============================================================================ 3. docking
def check_docking(reading: ClauseReading) -> None:
    """Docking words add no constraint; skipping docking or choosing a station is refused.

    Raises
    ------
    IntentError
        "skip docking", "don't dock", "dock at docking station 2".
    """
    cl = reading.clause
    items = cl.items
    rs = reading.role_set
    neg_dock = False
    for k, it in enumerate(items):
        if it.role == "DOCK" or isinstance(it.payload, StationRef):
            j = k - 1
            while j >= 0 and items[j].role in ("FILLER", "BE", "MODAL", "TO"):
                j -= 1
            neg_dock = neg_dock or (j >= 0 and items[j].role in ("NEG", "SKIP"))
    if "DOCK" in rs or ("STATION" in rs and "BE" not in rs and "IDLE" not in rs):
        if neg_dock or (reading.negated and not rs & {"CAGES"}):
            raise IntentError(f"'{cl.text}': every plan ends at a docking station and "
                              "intermediate dockings follow the battery rule "
                              "(RULES.md §3.5, §3.7); docking cannot be skipped")
    for it in items:
        if isinstance(it.payload, StationRef) and it.payload.number is not None:
            raise IntentError(
                f"'{cl.text}': choosing a particular docking station cannot be expressed "
                "in the mission intent; final stations are assigned by the planner "
                "(RULES.md §3.7)")


def refuse_bare_rovs(reading: ClauseReading) -> None:
    """Refuse a clause that names ROVs and nothing else ("ROV1 and ROV2.")."""
    rs = reading.role_set
    if not rs - {"ROVS", "FILLER", "BE"} and "ROVS" in rs:
        raise IntentError(f"'{reading.clause.text}' names ROVs but not what they should do")


# ============================================================================ 4. collect roles
def collect_roles(ctx: ReadingContext, reading: ClauseReading) -> None:
    """One pass over the chunks: who, which cages, which quantities, which modifiers.

    An ROV after "with" / "for" / "to" or after the verb is an agent, before it the subject;
    "only" before an ROV (or after one, not followed by a verb) is about the ROV, else about the
    cages. Also reads "docked" / "at the station" with a copula as idle.

    Raises
    ------
    IntentError
        A choice between cages ("cage 1 or cage 2"), an ROV not named ("any ROV").
    """
    cl = reading.clause
    items = cl.items
    roles = reading.roles
    subject = agents = except_rovs = without = ()
    except_mode = verb_seen = False
    prev = ""
    for idx, it in enumerate(items):
        p = it.payload
        r = roles[idx]
        if isinstance(p, CageRef):
            if p.disjunctive and not reading.negated and not except_mode:
                raise IntentError(f"'{p.text}' in '{cl.text}': a choice between cages "
                                  "cannot be expressed; name the cages to inspect")
            (reading.except_cages if except_mode else reading.cages).append(p)
            except_mode = False
        elif isinstance(p, RovRef):
            if p.kind == "any":
                raise IntentError(f"'{it.text}' in '{cl.text}' does not say which ROV")
            ids = ctx.rovs_of(p)
            if p.kind in ("ids", "partner") or (p.kind == "all" and (p.both or p.count)):
                reading.explicit_rovs = True
            if idx > 0 and items[idx - 1].text == "without":
                without = without + ids
            elif except_mode:
                except_rovs = except_rovs + ids
                except_mode = False
            elif prev in ("WITH", "FOR", "TO") or verb_seen:
                agents = agents + ids  # "inspect cages 1-3 with / using ROV1"
            elif subject and prev != "USE":
                agents = agents + ids
            else:
                subject = subject + ids
            if prev == "ONLY":
                reading.only_rov = True
            if prev == "USE":
                reading.use = True
        elif isinstance(p, Quantity):
            reading.quantities.append(p)
        elif r == "EXCEPT":
            except_mode = True
        elif r in ("INSPECT", "SKIP"):
            verb_seen = True
        elif r == "ONLY":
            _read_only(reading, idx)
        elif r == "PERMIT" and _is_polite_question(items, idx):
            pass  # "Could ROV1 check cage 1?": a request, not a permission
        else:
            _read_modifier(reading, r)
        if r not in ("FILLER", "BE"):
            prev = r
    reading.subject, reading.agents = subject, agents
    reading.except_rovs, reading.without = except_rovs, without
    rs = reading.role_set
    if "DOCK" in rs and "BE" in rs and not rs & {"INSPECT", "CAGES"}:
        reading.idle = reading.idle or "docked" in (it.text for it in items)
    if "BE" in rs and "STATION" in rs and not rs & {"INSPECT", "CAGES", "DOCK"}:
        reading.idle = True


def _is_polite_question(items: Sequence[Chunk], idx: int) -> bool:
    """"Could / can / would ROVk ...?" opening a clause: a request to ROVk."""
    return (items[idx].text in ("could", "can", "would", "will")
            and all(it.role == "FILLER" for it in items[:idx])
            and idx + 1 < len(items) and isinstance(items[idx + 1].payload, RovRef))


def _read_only(reading: ClauseReading, idx: int) -> None:
    """"only" at chunk ``idx``: about the ROV ("only ROV1", "ROV1 only.") or the cages."""
    items = reading.clause.items
    nxt = items[idx + 1] if idx + 1 < len(items) else None
    after_rov = idx > 0 and isinstance(items[idx - 1].payload, RovRef)
    if "nothing else" in items[idx].text or "no other" in items[idx].text:
        reading.nothing_else = True
    if nxt is not None and isinstance(nxt.payload, RovRef):
        reading.only_rov = True
    elif (nxt is not None and nxt.role == "USE" and idx + 2 < len(items)
          and isinstance(items[idx + 2].payload, RovRef)):
        reading.only_rov = True  # "just use ROV2 to ..."
    elif after_rov and (nxt is None or nxt.role not in (
            "INSPECT", "SKIP", "MODAL", "PERMIT", "ASSIGN", "BE", "CAGES")):
        reading.only_rov = True
    else:
        reading.only_cages = True


def _read_modifier(reading: ClauseReading, role: str) -> None:
    """A word that sets one flag of the reading (alone, modal, permission, order, use, idle)."""
    if role == "ALONE":
        reading.only_rov = True
    elif role == "MODAL":
        reading.modal = True
    elif role == "PERMIT":
        reading.permit = True
    elif role == "ORDER":
        reading.order_word = True
    elif role == "USE":
        reading.use = True
    elif role == "IDLE":
        reading.idle = True
    elif role in _THRUSTER_ROLES:
        reading.thruster_words = True


def is_thruster_fact(reading: ClauseReading) -> bool:
    """Whether the clause only states a thruster fact ("ROV2 has a failed thruster").

    Raises
    ------
    IntentError
        Thruster words anywhere else outside a condition.
    """
    cl = reading.clause
    rs = reading.role_set
    if reading.thruster_words and not rs & {"IF", "UNLESS"}:
        # a fact about thrusters inside an action clause ("ROV1, whose thruster 1 failed,")
        if rs & {"INSPECT", "SKIP", "CAGES"}:
            raise IntentError(f"could not understand '{cl.text}': thruster facts belong "
                              "in a condition ('if ROV2 has a failed thruster, ...')")
        if not rs - (_THRUSTER_ROLES | {"ROVS", "BE", "FILLER", "NEG"}):
            if "ROVS" in rs and rs & {"THRUSTER", "THRUSTERS"} and "FAILED" in rs:
                return True
        raise IntentError(f"could not understand '{cl.text}': thruster states belong in "
                          "a condition ('if ROV2 has a failed vertical thruster, ...')")
    return False


def _continues_previous_subject(reading: ClauseReading) -> bool:
    """Whether a clause without its own ROV continues the previous clause's subject.

    It does when it starts with a modal, a negation, a permission, a skip verb or "only", a
    3rd-person verb ("..., and docks"), a bare verb under the previous clause's modal or "to",
    bare cages without an inspect verb, or "except".
    """
    first = next((it for it in reading.clause.items if it.role not in ("FILLER",)), None)
    return first is not None and (
        first.role in ("MODAL", "NEG", "PERMIT", "SKIP", "ONLY")
        or (first.role in ("INSPECT", "DOCK") and reading.inherited.verb_continues)
        or (first.role in ("INSPECT", "IDLE", "DOCK", "BE")
            and THIRD_PERSON_VERB.match(first.text.split()[0]) is not None)
        or (first.role == "CAGES" and "INSPECT" not in reading.role_set)
        or first.role == "EXCEPT"
    )


def resolve_subject(
    ctx: ReadingContext,
    reading: ClauseReading,
    *,
    default_rovs: tuple[str, ...],
    prev_subject: tuple[str, ...],
    dry_run: bool,
) -> None:
    """Settle whom the clause is about, and what it passes to the next clause.

    An elliptical continuation ("..., also cage 2") keeps the previous clause's polarity and
    modality; a clause without its own ROV may continue the previous subject; a restrictive
    clause without an ROV applies to the condition's ROVs (``default_rovs``); "except ROVk"
    leaves ROVk out (and idle, when no cages are named).
    """
    cl = reading.clause
    rs = reading.role_set
    inherited = reading.inherited
    explicit = reading.subject or reading.agents
    first = next((it for it in cl.items if it.role not in ("FILLER",)), None)
    if (first is not None and first.role in ("CAGES", "EXCEPT")
            and not rs & {"INSPECT", "SKIP", "ASSIGN", "USE", "MODAL", "PERMIT", "NEG"}):
        # elliptical continuation ("ROV2 must not inspect cage 1, also cage 2"): keep the
        # polarity and modality of the previous clause
        reading.negated = reading.negated or inherited.negated
        reading.modal = reading.modal or inherited.modal
        reading.permit = reading.permit or inherited.permit
        reading.imperative = inherited.imperative
    else:
        reading.imperative = (first is not None and first.role in ("INSPECT", "ONLY")
                              and not reading.subject)
    if not explicit and prev_subject and _continues_previous_subject(reading):
        reading.subject = prev_subject
        reading.imperative = False
        reading.modal = reading.modal or inherited.modal
        reading.permit = reading.permit or inherited.permit
        if cl.then_before:
            reading.order_word = True
    ctx.last_flags = ContinuationFlags(
        reading.negated, reading.modal, reading.permit, reading.imperative,
        bool(reading.subject) and (reading.modal or inherited.verb_continues or "TO" in rs))
    restrictive = reading.negated or reading.idle or any(
        c.kind in ("deep", "shallow") for c in reading.cages) or any(
        q.unit == "m" for q in reading.quantities)
    rovs = reading.subject or reading.agents
    if not rovs and default_rovs and restrictive:
        rovs = default_rovs
    if reading.except_rovs:
        base = rovs or ctx.scenario.rov_ids
        rovs = tuple(r for r in base if r not in reading.except_rovs)
        if not reading.cages and not reading.negated and not dry_run:
            for r in ctx.scenario.rov_ids:
                if r not in rovs:
                    ctx.builder.make_idle(r)
    reading.rovs = rovs


# ============================================================================ 5. battery cap
def apply_battery_cap(ctx: ReadingContext, reading: ClauseReading) -> None:
    """A percentage with a battery or cap word caps the clause's ROVs (all when none named).

    Raises
    ------
    IntentError
        A minimum battery level, several levels, a percentage that is no cap, a cap outside
        0..100 %, a battery word without a cap.
    """
    cl = reading.clause
    rs = reading.role_set
    pct = [q for q in reading.quantities if q.unit == "%"]
    if pct or "BATTERY" in rs:
        if rs & {"CMP_MIN", "CMP_GE"}:
            raise IntentError(f"'{cl.text}': a minimum battery level is a rule "
                              f"(min_battery = {ctx.scenario.rules.min_battery:g} %) and "
                              "cannot be changed by an instruction")
        if len(pct) > 1:
            raise IntentError(f"'{cl.text}' gives {len(pct)} battery levels; give one")
        if pct:
            if not rs & {"BATTERY", "CMP_MAX", "CMP_LE", "ASIF"}:
                raise IntentError(f"could not understand '{pct[0].text}' in "
                                  f"'{cl.text}': a percentage must be a battery cap")
            cap = pct[0].value
            if not 0.0 <= cap <= 100.0:
                raise IntentError(f"'{cl.text}': battery cap {cap:g} % must be within "
                                  "0..100 %")
            for r in reading.rovs or ctx.scenario.rov_ids:
                ctx.builder.set_cap(r, cap)
        elif not rs & {"INSPECT", "CAGES", "DOCK", "IDLE"}:
            raise IntentError(f"could not understand '{cl.text}': a battery statement "
                              "needs a cap such as 'under 50% battery'")


# ============================================================================ 6. metres
def apply_metres(ctx: ReadingContext, reading: ClauseReading) -> None:
    """A length in metres: a depth limit (per ROV, or deep cages left out), or the standoff.

    Raises
    ------
    IntentError
        A negative depth, or an inspection distance other than the fixed standoff.
    """
    cl = reading.clause
    rs = reading.role_set
    sc = ctx.scenario
    b = ctx.builder
    for q in (q for q in reading.quantities if q.unit == "m"):
        if "DEPTH" in rs or rs & {"CMP_MAX", "CMP_LE", "CMP_MIN", "CMP_GE"} and (
            "DISTANCE" not in rs
        ):
            if q.value < 0:
                raise IntentError(f"'{cl.text}': depth {q.value:g} m must be >= 0")
            if reading.rovs:
                for r in reading.rovs:
                    b.set_depth(r, q.value)
            else:
                b.global_excluded.extend(
                    c.id for c in sc.cages if c.depth > q.value + 1e-9)
        else:
            s = sc.rules.standoff
            if abs(q.value - s) > sc.rules.standoff_tolerance:
                raise IntentError(f"'{cl.text}': the inspection distance is fixed at "
                                  f"{s:g} m (RULES.md §3.3), not {q.value:g} m")


# ============================================================================ 7. idle
def apply_idle(ctx: ReadingContext, reading: ClauseReading) -> bool:
    """Idle ROVs ("stays idle", "without ROV2", "don't use ROV1", "must not inspect anything").

    Returns
    -------
    bool
        True when the clause is fully read (it only made ROVs idle).

    Raises
    ------
    IntentError
        "ROV1 is not idle", or idle with no ROV named.
    """
    cl = reading.clause
    rs = reading.role_set
    b = ctx.builder
    neg, rovs, cages = reading.negated, reading.rovs, reading.cages
    for r in reading.without:
        b.make_idle(r)
    if reading.without and not (rs - {"NEG", "ROVS", "FILLER", "BE", "USE", "WITH"}):
        return True
    if reading.idle or (neg and reading.use and not cages):
        if neg and reading.idle:
            # "ROV1 is not idle": asks for nothing checkable
            raise IntentError(f"could not understand '{cl.text}': an ROV cannot be "
                              "required to be busy")
        if not rovs:
            raise IntentError(f"'{cl.text}' does not say which ROV stays idle")
        for r in rovs:
            b.make_idle(r)
        return True
    if neg and rovs and not cages and "INSPECT" in rs and "DOCK" not in rs:
        for r in rovs:  # "ROV2 must not inspect anything", "ROV2 should not be used"
            b.make_idle(r)
        return True
    if neg and "USE" in rs and rovs and not cages:
        for r in rovs:
            b.make_idle(r)
        return True
    if neg and rovs and not cages and not rs - {"ROVS", "SKIP", "BE", "FILLER", "MODAL"}:
        for r in rovs:  # "ROV3 excluded", "skip ROV3"
            b.make_idle(r)
        return True
    return False


# ============================================================================ 8. cages
def select_cages(ctx: ReadingContext, reading: ClauseReading) -> CageSelection:
    """Resolve the clause's cage references.

    Raises
    ------
    IntentError
        "the rest" mixed with named cages.
    """
    cages = reading.cages
    depth_refs = [c for c in cages if c.kind in ("deep", "shallow")]
    plain = [c for c in cages if c.kind not in ("deep", "shallow")]
    ids: list[str] = []
    rest = any(c.kind == "rest" for c in plain)
    ordered = reading.order_word and "UNORDERED" not in reading.role_set
    for c in plain:
        for cid in ctx.cages_of(c):
            if cid not in ids:
                ids.append(cid)
        ordered = ordered or c.ordered
    exc: list[str] = []
    for c in reading.except_cages:
        exc.extend(ctx.cages_of(c))
    if rest and len(plain) > 1:
        raise IntentError(f"'{reading.clause.text}' mixes 'the rest' with named cages; "
                          "split it")
    return CageSelection(depth_refs, plain, ids, rest, bool(reading.quantities), ordered, exc)


def apply_cages(
    ctx: ReadingContext,
    reading: ClauseReading,
    *,
    prev_subject: tuple[str, ...],
    sentence_then: bool,
) -> ClauseOutcome:
    """Record the clause's cages: excluded, the mission's, or assigned to its ROV(s)."""
    ctx.clause_rovs = reading.rovs
    sel = select_cages(ctx, reading)
    if reading.negated:
        return apply_excluded_cages(ctx, reading, sel)
    _apply_depth_selections(ctx, reading, sel)
    if not sel.ids and not sel.rest:
        return _apply_no_named_cages(ctx, reading, sel)
    if not reading.rovs:
        return _apply_mission_cages(ctx, reading, sel)
    if reading.imperative and not reading.subject and not sel.rest:
        # "Inspect cages 1-3 with ROV1": the mission's cages
        ctx.builder.add_global([c for c in sel.ids if c not in sel.except_ids])
    elif reading.imperative and not reading.subject:
        ctx.builder.global_rest = True  # "..., and the other cages with ROV2": all the rest
    if len(reading.rovs) > 1:
        return _apply_several_rovs_cages(ctx, reading, sel)
    return apply_one_rov_cages(ctx, reading, sel, prev_subject=prev_subject,
                               sentence_then=sentence_then)


def apply_excluded_cages(ctx: ReadingContext, reading: ClauseReading,
                         sel: CageSelection) -> ClauseOutcome:
    """A negative clause: its cages are forbidden to its ROVs, or left out of the mission.

    Raises
    ------
    IntentError
        Skipping docking, a negation with nothing negated, excluding shallow cages, "not the
        rest".
    """
    cl = reading.clause
    rs = reading.role_set
    b = ctx.builder
    rovs = reading.rovs
    if "DOCK" in rs and not reading.cages:
        raise IntentError(f"'{cl.text}': docking cannot be skipped (RULES.md §3.7)")
    if not reading.cages:
        if sel.has_quantity:
            return [], reading.subject
        if rs & {"INSPECT"} and not rovs:
            raise IntentError(f"'{cl.text}' forbids inspecting without saying what")
        if rs - {"NEG", "FILLER", "BE"}:
            raise IntentError(f"could not understand '{cl.text}'")
        raise IntentError(f"could not understand '{cl.text}': what is negated?")
    for d in sel.depth_refs:
        if d.kind == "shallow":
            raise IntentError(f"'{cl.text}': excluding shallow cages is not supported")
        if rovs:
            for r in rovs:
                b.set_depth(r, DEEP_NET_DEPTH_M)
        else:
            deep = ctx.cages_of(d)
            b.global_excluded.extend(deep)
            b.notes.append("Deep cages (net bottom deeper than "
                           f"{DEEP_NET_DEPTH_M:g} m) left out: "
                           f"{', '.join(deep) or 'none in this world'}.")
    if sel.rest:
        raise IntentError(f"'{cl.text}': 'not the rest' is not understood")
    if rovs:
        for r in rovs:
            b.forbid(r, sel.ids)
    else:
        b.global_excluded.extend(sel.ids)
    return [], reading.subject


def _apply_depth_selections(ctx: ReadingContext, reading: ClauseReading,
                            sel: CageSelection) -> None:
    """"deep/shallow cages" in a positive clause: a depth limit, the ROV's cages, or the
    mission's cages."""
    b = ctx.builder
    rovs = reading.rovs
    for d in sel.depth_refs:
        # "ROV2 may only inspect shallow cages": a depth limit; "use ROV2 for the shallow
        # pens": ROV2's cages
        if d.kind == "shallow" and rovs and (reading.only_cages or reading.permit
                                             or len(rovs) > 1):
            for r in rovs:
                b.set_depth(r, DEEP_NET_DEPTH_M)
            continue
        depth_ids = ctx.cages_of(d)
        if rovs:
            sel.ids.extend(c for c in depth_ids if c not in sel.ids)
        else:
            if sel.ordered and len(ctx.scenario.rov_ids) > 1:
                raise IntentError(f"'{reading.clause.text}' asks for an order but names no "
                                  "ROV to keep it; say which ROV inspects them in that order")
            b.add_global(depth_ids)
            if d.kind == "shallow":
                b.global_excluded.extend(c.id for c in ctx.scenario.cages
                                         if c.id not in depth_ids)


def _apply_no_named_cages(ctx: ReadingContext, reading: ClauseReading,
                          sel: CageSelection) -> ClauseOutcome:
    """A positive clause naming no cages: "use ROV1" (a user), a cap, or no constraint."""
    b = ctx.builder
    rovs = reading.rovs
    subject = reading.subject
    if sel.depth_refs and rovs:
        return [], subject  # "ROV2 may only inspect shallow cages": a depth limit
    if sel.has_quantity and not reading.use:
        return [], subject
    if (reading.use or reading.only_rov) and rovs:
        for r in rovs:
            if r not in b.used:
                b.used.append(r)
        if len(rovs) == 1:
            b.check_capable.append((rovs[0], reading.clause.text))
        return [], subject
    if rovs and reading.role_set & {"INSPECT", "ASSIGN"}:
        b.notes.append(f"'{reading.clause.text}' names no cages; it adds no constraint.")
    return [], subject


def _apply_mission_cages(ctx: ReadingContext, reading: ClauseReading,
                         sel: CageSelection) -> ClauseOutcome:
    """An imperative with cages and no ROV: the mission's cages.

    Raises
    ------
    IntentError
        An order with no ROV to keep it (unless the world has a single ROV).
    """
    b = ctx.builder
    cl = reading.clause
    if sel.rest:
        b.global_rest = True
    else:
        b.add_global(sel.ids)
    b.global_excluded.extend(sel.except_ids)
    if sel.ordered:
        rov_ids = ctx.scenario.rov_ids
        if len(rov_ids) == 1:
            p = PendingAssignment(rov_ids[0], sel.ids, ordered=True, exclusive=False,
                                  clause=cl.text)
            b.assign(p)
            return [p], reading.subject
        raise IntentError(f"'{cl.text}' asks for an order but names no ROV to keep "
                          "it; say which ROV inspects them in that order")
    return [], reading.subject


def _apply_several_rovs_cages(ctx: ReadingContext, reading: ClauseReading,
                              sel: CageSelection) -> ClauseOutcome:
    """Cages for several ROVs: the mission's cages (all ROVs, or all cages for these users),
    else forbidden to the other ROVs.

    Raises
    ------
    IntentError
        An order or "the rest" for several ROVs, or no verb.
    """
    cl = reading.clause
    b = ctx.builder
    rovs = reading.rovs
    subject = reading.subject
    all_rovs = set(rovs) == set(ctx.scenario.rov_ids)
    if sel.ordered:
        raise IntentError(f"'{cl.text}' gives an order to several ROVs at once; "
                          "give each ROV its own list")
    if reading.explicit_rovs:
        for r in rovs:
            b.check_capable.append((r, cl.text))
    if sel.rest:
        if len(sel.plain_refs) > 1 or sel.ids:
            raise IntentError(f"'{cl.text}' mixes 'the rest' with named cages; split it")
        b.team_rest.append((rovs, cl.text))  # the rest, shared by these ROVs only
        return [], subject
    if not subject and not reading.role_set & {"INSPECT", "ASSIGN", "USE", "MODAL"}:
        raise IntentError(f"could not understand '{cl.text}'")
    is_all = all(c.kind == "all" for c in sel.plain_refs) and sel.plain_refs
    if all_rovs or is_all:
        if not all_rovs and not (sel.has_quantity and not reading.use):
            for r in rovs:
                if r not in b.used:
                    b.used.append(r)
        b.add_global(sel.ids)
        b.global_excluded.extend(sel.except_ids)
        return [], subject
    for r in ctx.scenario.rov_ids:
        if r not in rovs:
            b.forbid(r, sel.ids)
    return [], subject


def apply_one_rov_cages(
    ctx: ReadingContext,
    reading: ClauseReading,
    sel: CageSelection,
    *,
    prev_subject: tuple[str, ...],
    sentence_then: bool,
) -> ClauseOutcome:
    """Cages for one ROV: a user of all cages, a permission, or an assignment.

    The assignment is exclusive unless phrased with a modal and no "only" (or as "only ROVk");
    ordered with an order word or an ordered list of several cages.

    Raises
    ------
    IntentError
        An order among all cages.
    """
    cl = reading.clause
    b = ctx.builder
    rov = reading.rovs[0]
    subject = reading.subject
    only_cages, only_rov, modal = reading.only_cages, reading.only_rov, reading.modal
    ids, rest, exc = sel.ids, sel.rest, sel.except_ids
    is_all = bool(sel.plain_refs) and all(c.kind == "all" for c in sel.plain_refs)
    if is_all and not (subject or modal or only_cages) and not exc:
        b.add_global(ids)
        if sel.has_quantity and not reading.use:
            return [], subject  # "with ROV2 limited to 60 % battery": a cap, not a user
        if sel.ordered:
            raise IntentError(f"'{cl.text}': an order among all cages is not defined; "
                              "list the cages in the order wanted")
        # "Inspect all cages with ROV2": ROV2 is the one used
        if rov not in b.used:
            b.used.append(rov)
        b.check_capable.append((rov, cl.text))
        return [], subject
    # "only ROV1 may inspect cage 1" is no mere permission: cage 1 is ROV1's
    permit = reading.permit and not (only_rov and not only_cages)
    if permit and not only_cages:
        if exc:
            b.forbid(rov, exc)
            return [], subject
        b.notes.append(f"'{cl.text}' is a permission; it adds no constraint.")
        return [], subject
    if exc:
        ids = [c for c in ids if c not in exc]
    exclusive = only_cages or not modal
    if only_rov and not only_cages and not reading.permit and ids and not rest:
        # "only ROV1 should inspect cages 2 and 4", "use only ROV1 for cages 2 and 4": the
        # mission is these cages, and ROV1 the one vehicle (issue 9: never widen to all cages)
        b.add_global(ids)
        if rov not in b.used:
            b.used.append(rov)
        exclusive = True
    elif only_rov and not only_cages:
        exclusive = False
    order_word = reading.order_word or (cl.then_before and rov in b.assignments)
    p = PendingAssignment(rov, [] if rest else ids, rest=rest,
                          ordered=sel.ordered and (len(ids) > 1 or rest),
                          exclusive=exclusive, except_cages=exc,
                          order_word=order_word, clause=cl.text,
                          rest_count=next((c.count for c in sel.plain_refs if c.kind == "rest"),
                                          None))
    b.assign(p)
    b.check_capable.append((rov, cl.text))
    if reading.order_word and len(ids) == 1 and not rest:
        b.notes.append(f"'{cl.text}' orders a single cage; no order constraint added.")
    if sentence_then and prev_subject and prev_subject != (rov,):
        b.notes.append(f"'then' before '{cl.text}' orders work of different ROVs; ROVs "
                       "work in parallel, so no order between them is enforced.")
    return [p], subject or (rov,)
