"""Conditions ("if ROV2 has a failed vertical thruster, ...") read and evaluated on the world.

A condition (if / when / in case / unless) is about thrusters -- failed / faulty / broken ...
[vertical | horizontal] thruster(s), thruster N: the ROV's failed thrusters, *vertical* meaning a
thruster whose heave row of K dominates (:func:`vertical_thrusters`: 5 and 6 on the BlueROV2) --
or about the battery ("battery below 50%"). "any ROV" / "an ROV" applies per ROV. A statement of
fact without "if" ("ROV2 has a failed vertical thruster, so ...") must hold in the world
(:func:`check_stated_fact`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from aquachat.planning.controllability import is_capable
from aquachat.planning.intent import IntentError
from aquachat.planning.interpret.chunker import Chunk, Quantity, RovRef, ThrusterRef
from aquachat.planning.interpret.context import ReadingContext
from aquachat.planning.interpret.sentences import Clause
from aquachat.world.models import ROV

__all__ = [
    "Condition",
    "check_stated_fact",
    "keeps_control",
    "read_condition",
    "vertical_thrusters",
]

#: roles a condition may contain besides references
_CONDITION_ROLES = {"IF", "UNLESS", "BE", "FILLER", "THRUSTER", "FAILED", "HEALTHY", "VERTICAL",
                    "HORIZONTAL", "NEG", "BATTERY", "CMP_MAX", "CMP_LE", "CMP_MIN", "CMP_GE",
                    "ASSIGN", "INSPECT"}
_COMPARISONS = ("CMP_MAX", "CMP_LE", "CMP_MIN", "CMP_GE")


def vertical_thrusters(rov: ROV) -> tuple[int, ...]:
    """Thruster numbers (1-6) whose heave force dominates their horizontal force in K.

    Parameters
    ----------
    rov : ROV
        The vehicle (its configuration matrix K, rows X, Y, Z, ...; N per N of thrust).

    Returns
    -------
    tuple of int
        Vertical thrusters: ``|K[Z, i]| > max(|K[X, i]|, |K[Y, i]|)``; 5 and 6 on the BlueROV2.
    """
    k = rov.K
    return tuple(i + 1 for i in range(k.shape[1])
                 if abs(k[2, i]) > max(abs(k[0, i]), abs(k[1, i])))


def keeps_control(rov: ROV) -> bool:
    """Whether the ROV keeps 4-DOF control (RULES §3.6)."""
    return bool(is_capable(rov.K, rov.health_factors))


@dataclass(frozen=True)
class Condition:
    """A condition evaluated on the world.

    Attributes
    ----------
    rovs : tuple of str
        The ROVs it is about.
    per_rov : bool
        It holds per ROV ("any ROV", or several ROVs).
    holds_for : tuple of str
        The ROVs for which it holds.
    text : str
        The condition's text.
    explanation : str
        Why it is false, for the note ("" when it holds for some ROV of a per-ROV condition).
    why : str
        The world's state behind the false cases, "; "-joined.
    """

    rovs: tuple[str, ...]
    per_rov: bool
    holds_for: tuple[str, ...]
    text: str
    explanation: str
    why: str = ""


@dataclass(frozen=True)
class _ConditionTerms:
    """What a condition tests, before it is evaluated on each ROV."""

    rovs: tuple[str, ...]
    per_rov: bool
    kind: Literal["thruster", "battery"]
    negate: bool
    thruster_ids: tuple[int, ...]
    vertical: bool
    horizontal: bool
    quantity: Quantity | None
    comparison: str | None


def _parse_condition(ctx: ReadingContext, cl: Clause) -> _ConditionTerms:
    """The ROVs, the kind (thruster / battery) and the polarity of a condition clause."""
    items = cl.items
    negate = any(it.role == "UNLESS" for it in items)
    rovs: tuple[str, ...] = ()
    per_rov = False
    thr_ids: tuple[int, ...] = ()
    qty: Quantity | None = None
    cmp_role = None
    failed = healthy = False
    vertical = horizontal = False
    for it in items:
        p = it.payload
        if isinstance(p, RovRef):
            if p.kind == "any":
                per_rov = True
                rovs = ctx.scenario.rov_ids
            else:
                rovs = ctx.rovs_of(p)
                per_rov = per_rov or len(rovs) > 1
        elif isinstance(p, ThrusterRef):
            thr_ids = p.numbers
        elif isinstance(p, Quantity):
            qty = p
        elif it.role == "NEG":
            negate = not negate
        elif it.role == "FAILED":
            failed = True
        elif it.role == "HEALTHY":
            healthy = True
        elif it.role == "VERTICAL":
            vertical = True
        elif it.role == "HORIZONTAL":
            horizontal = True
        elif it.role in _COMPARISONS:
            cmp_role = it.role
        elif it.role not in _CONDITION_ROLES:
            raise IntentError(f"could not understand the condition '{cl.text}' "
                              f"('{it.text}' there is not a thruster or battery condition)")
    if not rovs:
        rovs = ctx.scenario.rov_ids
        per_rov = True
    kind: Literal["thruster", "battery"]
    if qty is not None or cmp_role is not None:
        if qty is None or qty.unit != "%" or cmp_role is None:
            raise IntentError(f"could not understand the condition '{cl.text}': a battery "
                              "condition needs a comparison and a percentage")
        kind = "battery"
    elif failed or healthy or thr_ids:
        kind = "thruster"
        if healthy and not failed:
            negate = not negate
    else:
        raise IntentError(f"could not understand the condition '{cl.text}': only thruster "
                          "failures and battery levels can be tested")
    return _ConditionTerms(rovs, per_rov, kind, negate, thr_ids, vertical, horizontal, qty,
                           cmp_role)


def _thruster_test(r: str, rov: ROV, terms: _ConditionTerms) -> tuple[bool, str]:
    """Whether the named thrusters (all of them) or the group (any of it) failed, and the state."""
    thr_ids = terms.thruster_ids
    if thr_ids:
        group = thr_ids
        gname = "thruster" + ("s " if len(thr_ids) > 1 else " ") + ", ".join(map(str, thr_ids))
        ok = all(t in rov.failed_thrusters for t in group)
    else:
        if terms.vertical:
            group = vertical_thrusters(rov)
            gname = "vertical thrusters " + ", ".join(map(str, group))
        elif terms.horizontal:
            vt = vertical_thrusters(rov)
            group = tuple(t for t in range(1, 7) if t not in vt)
            gname = "horizontal thrusters " + ", ".join(map(str, group))
        else:
            group = tuple(range(1, 7))
            gname = "thrusters"
        ok = any(t in rov.failed_thrusters for t in group)
    failed_in = [t for t in group if t in rov.failed_thrusters]
    state = (f"{r} has failed thruster(s) {', '.join(map(str, failed_in))}"
             if failed_in else f"{r}'s {gname} are all healthy")
    return ok, state


def _battery_test(r: str, rov: ROV, terms: _ConditionTerms) -> tuple[bool, str]:
    """Whether the ROV's battery (%) compares as asked with the percentage, and the state."""
    qty = terms.quantity
    assert qty is not None
    lvl = rov.battery
    ok = {"CMP_MAX": lvl < qty.value, "CMP_LE": lvl <= qty.value,
          "CMP_MIN": lvl > qty.value, "CMP_GE": lvl >= qty.value}[terms.comparison or ""]
    return ok, f"{r}'s battery is {lvl:g} %"


def read_condition(ctx: ReadingContext, cl: Clause) -> Condition:
    """Read a condition clause and evaluate it on each ROV it is about.

    Parameters
    ----------
    ctx : ReadingContext
        The reading (its ``last_rovs`` become the ROVs the condition holds for, or all named).
    cl : Clause
        The clause starting with if / when / unless ...

    Returns
    -------
    Condition
        With the ROVs it holds for and, when false, why.

    Raises
    ------
    IntentError
        A condition that is not about thrusters or the battery, or a battery condition without a
        comparison and a percentage.
    """
    terms = _parse_condition(ctx, cl)
    holds: list[str] = []
    why: list[str] = []
    for r in terms.rovs:
        rov = ctx.scenario.rov_by_id[r]
        test = _thruster_test if terms.kind == "thruster" else _battery_test
        ok, state = test(r, rov, terms)
        if terms.negate:
            ok = not ok
        if ok:
            holds.append(r)
        else:
            why.append(state)
    text = cl.text
    ctx.last_rovs = tuple(holds) or terms.rovs
    expl = f"'{text}' is false in this world ({'; '.join(why)})"
    if terms.per_rov and holds:
        expl = ""
    return Condition(terms.rovs, terms.per_rov, tuple(holds), text, expl, "; ".join(why))


def check_stated_fact(ctx: ReadingContext, cl: Clause) -> None:
    """A declarative thruster fact ("ROV2 has a failed vertical thruster") must be true.

    Raises
    ------
    IntentError
        When the world contradicts the stated fact.
    """
    roles = set(cl.roles())
    if not ("FAILED" in roles and ("THRUSTER" in roles or "THRUSTERS" in roles)):
        return
    if roles & {"INSPECT", "SKIP", "IDLE", "DOCK", "USE", "ASSIGN", "DESPITE", "CAGES",
                 "BREAK"}:
        return
    cond = read_condition(ctx, Clause([Chunk("IF", "if"), *cl.items]))
    if len(cond.holds_for) < len(cond.rovs) or not cond.holds_for:
        raise IntentError(f"the instruction states '{cl.text}', but that is false in this "
                          f"world ({cond.why})")
