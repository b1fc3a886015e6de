"""Pass 4a of the interpreter: tagged chunks -> sentences of clauses.

Sentences split at ``. ; ! ?``, clauses at ``,`` / ``and`` / ``but`` / ``then`` (list commas
inside a reference are already gone, and "ROV1: cages 1-3" keeps its colon inside the clause).
A condition written without a comma is cut out of its clause ("skip deep cages if ROV2 has a
failed thruster" -> two clauses). The clause handlers (:mod:`aquachat.planning.interpret.clauses`)
then read each clause.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from aquachat.planning.intent import IntentError
from aquachat.planning.interpret.chunker import CageRef, Chunk, Quantity, RovRef
from aquachat.planning.interpret.lexicon import SEQUENCE_ORDER_WORDS

__all__ = [
    "COMPANION_NEEDED",
    "CONDITION_PREDICATE_ROLES",
    "CONDITION_STOP_ROLES",
    "Clause",
    "check_companions",
    "has_order_adverb",
    "split_condition",
    "split_sentences",
]


@dataclass
class Clause:
    """One clause: its tagged chunks.

    Attributes
    ----------
    items : list of Chunk
        The chunks, without the separators around them.
    norm : str
        The normalised instruction ("" for a synthetic clause: its text is the chunks joined).
    then_before : bool
        Joined to the previous clause by "then".
    """

    items: list[Chunk]
    norm: str = ""
    then_before: bool = False

    @property
    def text(self) -> str:
        """The clause as written (normalised), for messages."""
        if not self.items:
            return ""
        if not self.norm:
            return " ".join(it.text for it in self.items)
        start = min(it.start for it in self.items)
        end = max(it.end for it in self.items)
        if all(a.end <= b.start for a, b in zip(self.items, self.items[1:], strict=False)):
            return self.norm[start:end]
        # a fragment moved after its clause ("apart from cage 2, inspect ..."): in reading order
        return " ".join(self.norm[it.start:it.end] for it in self.items)

    def roles(self) -> list[str]:
        """The chunks' roles, in order."""
        return [it.role for it in self.items]

    def has(self, *roles: str) -> bool:
        """Whether any chunk has one of ``roles``."""
        return any(it.role in roles for it in self.items)


def split_sentences(items: Sequence[Chunk], norm: str) -> list[list[Clause]]:
    """Split into sentences (END) and clauses (SEP, CONJ, THEN)."""
    sentences: list[list[Clause]] = []
    cur: list[Clause] = []
    clause = Clause([], norm)
    for k, it in enumerate(items):
        if _is_except_but(items, k):
            clause.items.append(Chunk("EXCEPT", "but", None, it.start, it.end))
            continue
        if it.role == "END":
            if clause.items:
                cur.append(clause)
            if cur:
                sentences.append(cur)
            cur, clause = [], Clause([], norm)
        elif it.role in ("SEP", "CONJ", "THEN"):
            if it.text == ":" and clause.items and clause.items[-1].role == "ROVS":
                continue  # "ROV1: cages 1-3"
            if clause.items:
                cur.append(clause)
                clause = Clause([], norm)
            if it.role == "THEN":
                clause.then_before = True
        else:
            clause.items.append(it)
    if clause.items:
        cur.append(clause)
    if cur:
        sentences.append(cur)
    return [merge_fragments([part for cl in sent for part in split_condition(cl)])
            for sent in sentences]


def _is_except_but(items: Sequence[Chunk], k: int) -> bool:
    """"all cages but cage 5", "anything but cage 4": "but" between all cages and named ones
    is "except", not a clause break."""
    if items[k].text != "but" or k == 0 or k + 1 >= len(items):
        return False
    before, after = items[k - 1].payload, items[k + 1].payload
    return (isinstance(before, CageRef) and before.kind == "all"
            and isinstance(after, CageRef) and after.kind == "ids")


#: roles a fragment clause may have besides its core (they add nothing on their own)
_FRAGMENT_FILL = frozenset({"FILLER", "BE"})


def _core(cl: Clause) -> list[str]:
    return [r for r in cl.roles() if r not in _FRAGMENT_FILL]


def _is_exception(cl: Clause) -> bool:
    """"apart from cage 2", "except for the deep pens": an exception with nothing else."""
    core = _core(cl)
    return len(core) >= 2 and core[0] == "EXCEPT" and set(core[1:]) == {"CAGES"}


def _is_agent_phrase(cl: Clause) -> bool:
    """"with ROV1", "using ROV1 exclusively", "by ROV2 only": who does the previous clause."""
    core = _core(cl)
    return (len(core) >= 2 and core[0] in ("WITH", "USE") and core[1] == "ROVS"
            and set(core[2:]) <= {"ONLY", "ALONE"})


def _is_vocative(cl: Clause, nxt: Clause) -> bool:
    """"ROV2, inspect cage 4": the ROV addressed, then an imperative."""
    core, after = _core(cl), _core(nxt)
    return core == ["ROVS"] and bool(after) and after[0] in ("INSPECT", "ASSIGN", "USE",
                                                              "SKIP", "DOCK")


def merge_fragments(clauses: list[Clause]) -> list[Clause]:
    """Re-attach fragments that the comma split from the clause they belong to.

    An exception first in the sentence goes to the clause after it ("Apart from cage 2,
    inspect all nets" reads as "inspect all nets apart from cage 2"), one later to the clause
    before it ("Inspect cages 2-5, except cage 3"); an agent phrase (", with ROV1", ", using
    ROV1 exclusively") to the clause before it; an addressed ROV ("ROV2, inspect ...") to the
    imperative after it. A clause of politeness alone (", please") is dropped.
    """
    clauses = [cl for cl in clauses if _core(cl)]  # ", please", ", if possible": nothing
    out: list[Clause] = []
    pending: list[Chunk] = []
    for k, cl in enumerate(clauses):
        nxt = clauses[k + 1] if k + 1 < len(clauses) else None
        if pending:
            cl = Clause(cl.items + pending, cl.norm, cl.then_before)
            pending = []
        if _is_exception(cl) and not out and nxt is not None:
            pending = cl.items
            continue
        if (_is_exception(cl) or _is_agent_phrase(cl)) and out:
            prev = out[-1]
            out[-1] = Clause(prev.items + cl.items, prev.norm, prev.then_before)
            continue
        if nxt is not None and _is_vocative(cl, nxt):
            clauses[k + 1] = Clause(cl.items + nxt.items, nxt.norm, nxt.then_before)
            continue
        out.append(cl)
    return out


#: roles that end a condition written without a comma (the consequence starts there)
CONDITION_STOP_ROLES: frozenset[str] = frozenset({
    "MODAL", "PERMIT", "INSPECT", "SKIP", "IDLE", "DOCK", "CAGES", "USE", "ASSIGN", "ONLY",
    "EXCEPT", "BREAK", "DESPITE", "ALONE", "STATION", "DEPTH", "ORDER",
})
#: roles of a condition's predicate (after one, a named ROV starts the consequence)
CONDITION_PREDICATE_ROLES: frozenset[str] = frozenset({"FAILED", "HEALTHY", "THRUSTERS",
                                                       "THRUSTER", "BATTERY", "QTY"})


def split_condition(cl: Clause) -> list[Clause]:
    """Cut conditions out of a clause written without a comma (iteratively).

    "skip deep cages if ROV2 has a failed thruster" -> [skip deep cages] [if ...];
    "when ROV2 has a broken thruster it should skip ..." -> [when ...] [it should skip ...].
    """
    out: list[Clause] = []
    items = cl.items
    then_before = cl.then_before
    while items:
        roles = [it.role for it in items]
        k = next((i for i, r in enumerate(roles) if r in ("IF", "UNLESS")), None)
        if k is None:
            out.append(Clause(items, cl.norm, then_before))
            break
        if k > 0:
            out.append(Clause(items[:k], cl.norm, then_before))
            then_before = False
        seen_pred = False
        end = len(items)
        for j in range(k + 1, len(items)):
            r = roles[j]
            if r in CONDITION_STOP_ROLES or (r == "ROVS" and seen_pred
                                             and items[j - 1].text not in ("of", "on", "in")):
                end = j
                break
            if r in CONDITION_PREDICATE_ROLES:
                seen_pred = True
        out.append(Clause(items[k:end], cl.norm, then_before))
        then_before = False
        items = items[end:]
    return out


#: roles that mean nothing without a companion in their clause
COMPANION_NEEDED: dict[str, str] = {
    "CMP_MAX": "a percentage or a depth", "CMP_LE": "a percentage or a depth",
    "CMP_MIN": "a percentage or a depth", "CMP_GE": "a percentage or a depth",
    "DISTANCE": "a distance in m", "DEPTH": "a depth in m", "ASIF": "a battery percentage",
    "BATTERY": "a battery percentage",
}


def check_companions(cl: Clause) -> None:
    """Refuse modifiers left dangling ("except" with nothing after it, "below" with no number).

    Raises
    ------
    IntentError
        Naming the dangling word and what it needs.
    """
    items = cl.items
    has_qty = any(isinstance(it.payload, Quantity) for it in items)
    has_dock = any(it.role == "DOCK" for it in items)
    for k, it in enumerate(items):
        if it.role == "EXCEPT":
            nxt = items[k + 1].payload if k + 1 < len(items) else None
            if not isinstance(nxt, CageRef | RovRef):
                raise IntentError(f"'{it.text}' in '{cl.text}' is not followed by cages or "
                                  "ROVs")
        need = COMPANION_NEEDED.get(it.role)
        if need is not None and not has_qty and not (it.role == "BATTERY" and has_dock):
            raise IntentError(f"could not understand '{it.text}' in '{cl.text}': it needs "
                              f"{need}")


def has_order_adverb(cl: Clause) -> bool:
    """Whether the clause has an order adverb ("sequentially", "in this order"), not a list
    order word ("then", "first")."""
    return any(it.role == "ORDER" and it.text not in SEQUENCE_ORDER_WORDS for it in cl.items)
