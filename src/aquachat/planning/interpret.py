r"""Deterministic instruction interpreter: operator text -> :class:`MissionIntent` (RULES.md §5).

This is the offline default interpreter (a language-model interpreter fills the same model).
It is a small, deterministic grammar: nothing is evaluated, no model is asked, and the same text
on the same world always gives the same intent. It works in four passes, each linear in the
length of the text:

1. **Lexer** (:func:`tokenize`): lower-cased words, integers/decimals, ``%`` and punctuation.
   ``_`` separates (``cage_1`` reads as ``cage 1``), ``ROV1``/``Cage1`` split into noun and number.
2. **Chunker**: noun phrases become references --
   cages (``cage 1``, ``Cage1``, ``cage_1``, ``cage one``, ``cages 1-3``, ``cages 1 to 3``,
   ``cages 1, 2 and 3``, ``cage 1 then cage 3``, ``all cages``, ``all five cages``,
   ``all fish nets``, ``the nets``, ``deep cages``, ``the rest``, ``the remaining (cages)``,
   ``the others``), ROVs (``ROV1``, ``ROV 1``, ``rov-1``, ``ROV1 and ROV2``, ``both ROVs``,
   ``each ROV``, ``any ROV``, pronouns ``it``/``its``/``they``), docking stations
   (``docking station 2``, ``station 2``, ``the station``), thrusters (``thruster 5``) and
   quantities (``50%``, ``50 percent``, ``1 m``).
3. **Tagger**: every remaining word or fixed phrase gets a role from a closed lexicon
   (verb, negation, modal, "only", order word, battery word, ...). A word outside the lexicon is
   never dropped: the instruction is refused, naming the words that were not understood.
   Greetings and politeness ("please", "could you") are in the lexicon as fillers.
4. **Clauses**: sentences split at ``. ; ! ?``, clauses at ``,`` / ``and`` / ``but`` / ``then``
   (list commas inside a reference are already gone). Each clause is read for its subject ROV,
   cages, negation, modality, "only", order, battery cap, depth limit, condition.

Semantics (the decisions this interpreter makes)
------------------------------------------------
* **Cages to inspect**: the union of the cages named by imperative clauses without an ROV
  subject ("Inspect cage 2 and cage 4 only", "Inspect all fish nets", also "Inspect cages 1-3
  with ROV1" and its elliptical continuation ", cage 5 with ROV2"), minus the exceptions
  ("except cage 3", "skip cage 3", "ignore cage 3", "but not cage 3"); when no clause names
  the mission's cages, all cages of the world (RULES §5 default) -- except when *every* ROV
  got an exact list (or is idle) and no "the rest": then the union of those lists, with a note
  naming the cages left out. An intent with no cage left is refused.
* **Assignments**: "ROVk inspects / to inspect / is assigned / is responsible for X" and
  "Assign ROVk to X", "Use ROVk for X", "X with/by ROVk" give ROVk the cages X. They are
  *exclusive* (ROVk inspects exactly X) unless phrased as a requirement with a modal verb
  ("ROV1 must/should/has to/needs to inspect cage 3" -> ROV1 inspects at least cage 3) and no
  "only"/"exactly". "Only ROV1 inspects cage 1" makes cage 1 ROV1's (non-exclusive).
  A permission ("ROV1 may/can inspect cage 3") adds no constraint (a note says so) unless it has
  "only" or "except". "the rest" / "the remaining" / "the others" resolve, after all clauses,
  to the cages to inspect minus those named in the other assignments.
* **Order**: "then", "followed by" inside a cage list, "first", or an order adverb
  ("sequentially", "in order", "in this order", "in sequence", "one after another") make an
  assignment ordered. An order adverb at the end of a sentence whose clauses are several
  assignments, none with an order word of its own, applies to *all* of them: so in
  "Assign ROV1 to inspect Cage1, Cage3 and ROV2 to inspect Cage2, Cage4, Cage5 sequentially"
  both ROVs keep their listed order (CASES.md case 2 lists ROV1's cages as "cage_1 then cage_3"
  too). An order among cages with no ROV to keep it cannot be expressed and is refused, except
  in a world with a single ROV. "then" between clauses of different ROVs adds no constraint
  (ROVs work in parallel): a note says so.
* **Exclusions**: "ROVk must not / should not / never / doesn't inspect X", "ROVk skips X",
  "X must not be inspected by ROVk" -> forbidden; without an ROV -> X is not inspected.
* **Idle ROVs**: "ROVk stays/remains idle", "ROVk is not used", "don't use ROVk",
  "without ROVk", "keep ROVk docked"; "Use only ROVk" / "ROVk alone" / "using ROVk" (a set of
  users named for the whole mission) make every other ROV idle.
* **Battery cap**: a percentage with a battery word or a cap word ("under 50% battery",
  "with at most 50 % battery", "as if the batteries were at 50%", "50% battery constraint for
  each ROV") caps the usable start battery of the ROVs of that clause (all ROVs when none is
  named). A *minimum* ("keep above 30%") changes a rule and is refused.
* **Depth**: a net is *deep* when its bottom is deeper than :data:`DEEP_NET_DEPTH_M` (5 m,
  the default net bottom z = -5). "skip deep cages" / "must not inspect deep cages" /
  "only shallow cages" for an ROV -> ``max_net_depth[ROV] = 5.0``; "not deeper than 7 m"
  -> 7.0. Without any ROV in the sentence, deep cages are left out of the mission.
* **Conditions**: "If ROV2 has a failed vertical thruster, skip deep cages and assign
  accordingly". A condition (if / when / in case / unless) governs the clauses after it in its
  sentence, or, when it ends the sentence ("skip deep cages if ROV2 has ..."), the one clause
  before it; a restrictive consequence without its own ROV (skip, avoid, not inspect, stay idle,
  depth) applies to the ROV(s) the condition names. The condition is evaluated on the world:
  thruster conditions (failed / faulty / broken ... [vertical | horizontal] thruster(s),
  thruster N) use the ROV's failed thrusters, *vertical* meaning a thruster whose heave row of
  K dominates (:func:`vertical_thrusters`: 5 and 6 on the BlueROV2); battery conditions
  ("battery below 50%") its battery. When the condition is false the consequence is **not**
  applied and :func:`interpret_with_notes` says so in a note (e.g. in W0, where ROV2's
  thrusters 5 and 6 are healthy). "any ROV" / "an ROV" applies per ROV. A statement of fact
  without "if" ("ROV2 has a failed vertical thruster, so ...") that the world contradicts is
  refused.
* **Docking words** ("and dock", "then return to the station", "with intermediate docking if
  needed") add no constraint: every plan ends docked and intermediate dockings follow the
  battery rule. Forbidding docking ("skip docking", "don't dock", "without docking") and
  naming a particular station ("dock at docking station 2": the mission intent cannot express
  it) are refused.
* **Continuations**: a clause without its own ROV continues the previous clause's ROV when it
  starts with a modal, a negation, a 3rd-person verb ("..., and docks"), or a bare verb under
  the previous clause's modal or "to" ("ROV1 should inspect cage 1, then dock, then inspect
  cage 3" -> ROV1 at least cage_1 then cage_3); a clause of bare cages ("..., nor cage 2")
  keeps the previous clause's polarity and modality.
* **Capability**: an ROV given cages (or "used" for the mission) must keep 4-DOF control
  (:func:`aquachat.planning.controllability.is_capable`, RULES §3.6), else the instruction is
  refused ("use ROV1 even though its thrusters failed" is accepted when ROV1 is still capable).
* **Refusals** (:class:`IntentError`, one line): names the world lacks (cage 9, ROV7,
  docking station 5), requests to break a rule ("ignore the battery rule", "regardless of
  battery", "inspect at 1 m", "use the fast method", a helix direction, "keep the battery
  above 30%"), contradictions (via :meth:`MissionIntent.problems`: the same cage to two ROVs,
  "inspect only cage 2" + "ROV1 inspects cage 3", idle and assigned), a choice ("cage 1 or
  cage 2"), an order with no ROV to keep it, dangling modifiers ("except" with nothing after,
  "below" with no number), text it cannot understand (naming the words, with what it did
  understand), empty text, and text over :data:`MAX_INSTRUCTION_CHARS`.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

from aquachat.planning.controllability import is_capable, lost_dofs
from aquachat.planning.intent import Assignment, IntentError, MissionIntent
from aquachat.world.models import ROV, Scenario

__all__ = [
    "DEEP_NET_DEPTH_M",
    "MAX_INSTRUCTION_CHARS",
    "InterpretResult",
    "Token",
    "describe_intent",
    "interpret",
    "interpret_with_notes",
    "tokenize",
    "vertical_thrusters",
]

#: A net is *deep* when its bottom lies deeper than this (m below the surface): the default net
#: bottom is z = -5, so every default net is shallow and W4's -10 m nets are deep.
DEEP_NET_DEPTH_M: float = 5.0

#: Longest instruction accepted (characters); longer text is refused.
MAX_INSTRUCTION_CHARS: int = 4000

_MAX_NUMBER_DIGITS = 9


# =============================================================================== lexer
@dataclass(frozen=True)
class Token:
    """One lexical token.

    Attributes
    ----------
    kind : {"word", "num", "pct", "punct", "other"}
        Token class.
    text : str
        The (lower-cased) text.
    pos : int
        Character offset in the normalised text.
    """

    kind: Literal["word", "num", "pct", "punct", "other"]
    text: str
    pos: int

    @property
    def end(self) -> int:
        """Offset just after the token in the normalised text."""
        return self.pos + len(self.text)


_TOKEN_RE = re.compile(
    r"(?P<num>[0-9]+(?:\.[0-9]+)?)"
    r"|(?P<word>[a-z]+(?:'[a-z]+)?)"
    r"|(?P<pct>%)"
    r"|(?P<poss>'s\b)"
    r"|(?P<punct>[,;:.!?()\-])"
    r"|(?P<space>[\s_\"'`*]+)"
    r"|(?P<other>.)",
    re.ASCII | re.DOTALL,
)

_NORMALISE = str.maketrans({"\u2019": "'", "\u2018": "'", "\u2013": "-", "\u2014": "-",
                            "\u201c": '"', "\u201d": '"', "\u00a0": " "})


def _normalise(text: str) -> str:
    return text.translate(_NORMALISE).lower()


def tokenize(text: str) -> list[Token]:
    """Split an instruction into tokens (linear time).

    Parameters
    ----------
    text : str
        The instruction.

    Returns
    -------
    list of Token
        Words are lower-cased; ``_``, quotes and whitespace separate and are dropped;
        ``ROV1`` gives ``rov`` and ``1``; a possessive ``'s`` is dropped.
    """
    norm = _normalise(text)
    out: list[Token] = []
    for m in _TOKEN_RE.finditer(norm):
        kind = m.lastgroup
        if kind in ("space", "poss"):
            continue
        s = m.group()
        if kind == "word" and s.endswith("'s") and s not in ("let's", "what's", "that's"):
            s = s[:-2]
        assert kind is not None
        out.append(Token(kind, s, m.start()))  # type: ignore[arg-type]
    return out


# =============================================================================== chunks
@dataclass(frozen=True)
class _CageRef:
    kind: Literal["ids", "all", "rest", "deep", "shallow"]
    numbers: tuple[int, ...] = ()
    ordered: bool = False
    count: int | None = None
    text: str = ""
    disjunctive: bool = False  # "cage 1 or cage 2"


@dataclass(frozen=True)
class _RovRef:
    kind: Literal["ids", "all", "any", "pronoun"]
    numbers: tuple[int, ...] = ()
    text: str = ""
    both: bool = False
    count: int | None = None


@dataclass(frozen=True)
class _StationRef:
    number: int | None
    text: str = ""


@dataclass(frozen=True)
class _ThrusterRef:
    numbers: tuple[int, ...]
    text: str = ""


@dataclass(frozen=True)
class _Qty:
    value: float
    unit: Literal["%", "m"]
    text: str = ""


_Payload = _CageRef | _RovRef | _StationRef | _ThrusterRef | _Qty | None


@dataclass(frozen=True)
class _Item:
    role: str
    text: str
    payload: _Payload = None
    start: int = 0
    end: int = 0


_NUMBER_WORDS = {
    "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8,
    "nine": 9, "ten": 10, "eleven": 11, "twelve": 12,
}
_CAGE_SG = {"cage", "net", "pen"}
_CAGE_PL = {"cages", "nets", "pens", "ones"}
_ROV_SG = {"rov", "vehicle", "robot", "drone"}
_ROV_PL = {"rovs", "vehicles", "robots", "drones"}
_RANGE_WORDS = {"-", "to", "through", "thru", "till", "until"}
_ID_MARKS = {"-", "#", "no", "number", "nr"}
_UNITS = {"%", "percent", "per", "pct", "m", "meter", "meters", "metre", "metres"}
_PRONOUNS = {"it", "its", "they", "them", "their", "itself"}


class _Chunker:
    """Turns tokens into references and plain words (one left-to-right pass, bounded look-ahead)."""

    def __init__(self, tokens: Sequence[Token], norm: str):
        self.t = tokens
        self.n = len(tokens)
        self.norm = norm
        self.disjunction = False  # set when the last id list used "or"

    def text(self, i: int) -> str:
        return self.t[i].text if i < self.n else ""

    def number(self, i: int) -> int | None:
        """Integer id at token i (digits or a number word)."""
        if i >= self.n:
            return None
        tok = self.t[i]
        if tok.kind == "num":
            if "." in tok.text or len(tok.text) > _MAX_NUMBER_DIGITS:
                return None
            return int(tok.text)
        return _NUMBER_WORDS.get(tok.text)

    def id_after_noun(self, i: int) -> tuple[int, int] | None:
        """An id right after a singular noun at i-1 ("cage 1", "rov-1", "cage #1")."""
        j = i
        if self.text(j) in _ID_MARKS and self.number(j + 1) is not None:
            if self.text(j) == "no" and self.text(j + 1) in _NUMBER_WORDS:
                return None  # "no one"
            j += 1
            if self.text(j) == ".":
                j += 1
        v = self.number(j)
        if v is None or (self.t[j].kind == "word" and self.text(j) == "one" and j == i
                         and self.text(j - 1) in _ROV_SG):
            return None if v is None else (v, j + 1)
        return v, j + 1

    def id_list(self, i: int, nouns: set[str]) -> tuple[list[int], bool, int] | None:
        """Ids, ranges and joiners starting at i (after the first noun).

        Returns the numbers, whether a "then"/"followed by" joiner ordered them, and the end.
        """
        first = self.id_after_noun(i)
        if first is None:
            return None
        self.disjunction = False
        nums: list[int] = []
        ordered = False
        v, j = first
        while True:
            # range: "1-3", "1 to 3", "1 through 3"
            if self.text(j) in _RANGE_WORDS:
                w = self.number(j + 1)
                if w is not None and w >= v and w - v <= 1000:
                    nums.extend(range(v, w + 1))
                    j += 2
                else:
                    nums.append(v)
            else:
                nums.append(v)
            # joiner
            k, then = self.joiner(j)
            if k is None:
                return nums, ordered, j
            nxt = k
            if self.text(nxt) in nouns:
                nxt += 1
            cand = self.id_after_noun(nxt)
            if cand is not None and self.text(cand[1]) in _UNITS:
                cand = None  # "cage 1, 50% battery": a quantity, not an id
            if cand is None:
                if self.text(j) in ("or", "nor") or self.text(j + 1) in ("or", "nor"):
                    self.disjunction = False
                return nums, ordered, j
            ordered = ordered or then
            v, j = cand

    def joiner(self, j: int) -> tuple[int | None, bool]:
        """A list joiner at j: returns (index after it, is an order joiner)."""
        w = self.text(j)
        w2 = self.text(j + 1)
        if w == "," and w2 == "followed" and self.text(j + 2) == "by":
            return j + 3, True
        if w == "," and w2 in ("and", "then", "&"):
            if w2 == "and" and self.text(j + 2) == "then":
                return j + 3, True
            return j + 2, w2 == "then"
        if w == "and" and w2 == "then":
            return j + 2, True
        if w in (",", "and", "&", "+", "plus"):
            return j + 1, False
        if w == "then":
            return j + 1, True
        if w == "followed" and w2 == "by":
            return j + 2, True
        if w in ("or", "nor") or (w == "," and w2 in ("or", "nor")):
            self.disjunction = True
            return (j + 1 if w != "," else j + 2), False
        return None, False

    def run(self) -> list[_Item]:
        out: list[_Item] = []
        i = 0
        while i < self.n:
            got = (self.cage(i) or self.rov(i) or self.station(i) or self.thruster(i)
                   or self.qty(i))
            if got is not None:
                item, j = got
                out.append(replace(item, start=self.t[i].pos, end=self.t[j - 1].end))
                i = j
                continue
            tok = self.t[i]
            out.append(_Item(tok.kind, tok.text, None, tok.pos, tok.end))
            i += 1
        return out

    def span(self, i: int, j: int) -> str:
        if j <= i:
            return ""
        return self.norm[self.t[i].pos:self.t[min(j, self.n) - 1].end]

    # ------------------------------------------------------------------ cages
    def cage(self, i: int) -> tuple[_Item, int] | None:
        w = self.text(i)
        # "cage 1", "cages 1-3", "cage 1, cage 3 and cage 5"
        if w in _CAGE_SG or w in _CAGE_PL - {"ones"}:
            got = self.id_list(i + 1, _CAGE_SG | _CAGE_PL)
            if got is not None:
                nums, ordered, j = got
                ref = _CageRef("ids", tuple(nums), ordered, text=self.span(i, j),
                               disjunctive=self.disjunction)
                return _Item("CAGES", ref.text, ref), j
        if w == "fish" and self.text(i + 1) in ("net", "nets", "pens", "pen", "cage", "cages"):
            got = self.cage(i + 1)
            if got is not None:
                return got
        # collective: [all|the|every|each] [count] [remaining|other|deep|shallow] cages
        j = i
        det: list[str] = []
        while self.text(j) in ("all", "the", "every", "each", "of", "both") and j - i < 4:
            det.append(self.text(j))
            j += 1
        count = None
        c = self.number(j)
        if c is not None and (det or self.text(j + 1) in _CAGE_PL):
            count = c
            j += 1
        adj = None
        if self.text(j) in ("remaining", "other", "deep", "shallow", "rest"):
            adj = self.text(j)
            j += 1
        if self.text(j) == "fish":
            j += 1
        noun = self.text(j)
        if noun == "net" and self.text(j + 1) in ("pens", "pen"):
            j += 1
            noun = self.text(j)
        plural = noun in _CAGE_PL and (noun != "ones" or adj is not None)
        singular_all = noun in _CAGE_SG and any(d in ("every", "each") for d in det)
        if plural or singular_all:
            j += 1
            if self.text(j) == "of" and self.text(j + 1) == "them":
                j += 2
            kind: Literal["all", "rest", "deep", "shallow"] = "all"
            if adj in ("remaining", "other", "rest"):
                kind = "rest"
            elif adj in ("deep", "shallow"):
                kind = adj  # type: ignore[assignment]
            ref = _CageRef(kind, count=count, text=self.span(i, j))
            return _Item("CAGES", ref.text, ref), j
        if self.text(i) in ("everything", "all"):
            j = i + 1
            if self.text(i) == "all" and not (self.text(j) == "of" and self.text(j + 1) == "them"):
                j = i
            elif self.text(i) == "all":
                j += 2
            if j > i:
                kind2: Literal["all", "rest"] = "all"
                if self.text(j) == "else":
                    kind2 = "rest"
                    j += 1
                ref = _CageRef(kind2, text=self.span(i, j))
                return _Item("CAGES", ref.text, ref), j
        # "the rest (of the cages|of them)", "the remaining", "the others", "the remainder"
        j = i
        if self.text(j) in ("all", "the") and self.text(j + 1) in ("the",):
            j += 1
        if self.text(j) == "the":
            j += 1
        if self.text(j) in ("rest", "remaining", "remainder", "others", "other") and (
            self.text(j) != "other" or self.text(j + 1) == "ones"
        ):
            if j == i and self.text(j) != "remaining":
                return None  # bare "rest" is a verb ("let ROV1 rest"); "the rest" a noun
            j += 1
            if self.text(j) == "ones":
                j += 1
            if self.text(j) == "of" and self.text(j + 1) in ("the", "them"):
                if self.text(j + 1) == "them":
                    j += 2
                elif self.text(j + 2) in _CAGE_PL:
                    j += 3
            ref = _CageRef("rest", text=self.span(i, j))
            return _Item("CAGES", ref.text, ref), j
        return None

    # ------------------------------------------------------------------ ROVs
    def rov(self, i: int) -> tuple[_Item, int] | None:
        w = self.text(i)
        if w in _ROV_SG or w in _ROV_PL:
            got = self.id_list(i + 1, _ROV_SG | _ROV_PL)
            if got is not None:
                nums, _ordered, j = got
                ref = _RovRef("ids", tuple(nums), self.span(i, j))
                return _Item("ROVS", ref.text, ref), j
        if w in _PRONOUNS:
            ref = _RovRef("pronoun", text=w)
            return _Item("ROVS", w, ref), i + 1
        j = i
        det: list[str] = []
        while self.text(j) in ("all", "the", "each", "every", "both", "of", "either", "any",
                               "an", "a", "one") and j - i < 4:
            det.append(self.text(j))
            j += 1
        count = None
        c = self.number(j)
        if c is not None and det and self.text(j + 1) in _ROV_PL:
            count = c
            j += 1
        noun = self.text(j)
        if not det or (noun not in _ROV_SG and noun not in _ROV_PL):
            return None
        j += 1
        if any(d in ("either", "any") for d in det) or det in (["an"], ["a"], ["one", "of", "the"]):
            kind: Literal["all", "any"] = "any"
        elif noun in _ROV_SG and not any(d in ("each", "every") for d in det):
            return None  # "the ROV": which one?
        else:
            kind = "all"
        ref = _RovRef(kind, text=self.span(i, j), both="both" in det, count=count)
        return _Item("ROVS", ref.text, ref), j

    # ------------------------------------------------------------------ stations
    def station(self, i: int) -> tuple[_Item, int] | None:
        j = i
        if self.text(j) in ("the", "a", "its", "their", "nearest", "closest", "free"):
            while self.text(j) in ("the", "a", "its", "their", "nearest", "closest", "free"):
                j += 1
        if self.text(j) in ("docking", "charging") and self.text(j + 1) in ("station",
                                                                            "stations"):
            j += 2
        elif self.text(j) in ("station", "stations", "base"):
            j += 1
        elif self.text(j) == "dock" and (j > i or self.number(j + 1) is not None):
            j += 1
        else:
            return None
        got = self.id_after_noun(j)
        if got is not None:
            v, k = got
            ref = _StationRef(v, self.span(i, k))
            return _Item("STATION", ref.text, ref), k
        ref = _StationRef(None, self.span(i, j))
        return _Item("STATION", ref.text, ref), j

    # ------------------------------------------------------------------ thrusters
    def thruster(self, i: int) -> tuple[_Item, int] | None:
        if self.text(i) not in ("thruster", "thrusters", "motor", "motors"):
            return None
        got = self.id_list(i + 1, {"thruster", "thrusters", "motor", "motors"})
        if got is None:
            return None
        nums, _o, j = got
        ref = _ThrusterRef(tuple(nums), self.span(i, j))
        return _Item("THRUSTERS", ref.text, ref), j

    # ------------------------------------------------------------------ quantities
    def qty(self, i: int) -> tuple[_Item, int] | None:
        tok = self.t[i]
        if tok.kind == "num":
            if len(tok.text) > _MAX_NUMBER_DIGITS + 3:
                return None
            value = float(tok.text)
        elif tok.text in _NUMBER_WORDS:
            value = float(_NUMBER_WORDS[tok.text])
        else:
            return None
        u = self.text(i + 1)
        if u in ("%", "percent", "pct"):
            ref = _Qty(value, "%", self.span(i, i + 2))
            return _Item("QTY", ref.text, ref), i + 2
        if u == "per" and self.text(i + 2) == "cent":
            ref = _Qty(value, "%", self.span(i, i + 3))
            return _Item("QTY", ref.text, ref), i + 3
        if u in ("m", "meter", "meters", "metre", "metres"):
            ref = _Qty(value, "m", self.span(i, i + 2))
            return _Item("QTY", ref.text, ref), i + 2
        return None


# =============================================================================== lexicon
def _forms(*stems: str) -> list[str]:
    """Verb forms: stem, stem+s/es, +ed, +ing (simple English inflection, enough here)."""
    out: list[str] = []
    for s in stems:
        out.append(s)
        out.append(s + "es" if s.endswith(("s", "sh", "ch", "x")) else s + "s")
        base = s[:-1] if s.endswith("e") else s
        out.append(base + "ed")
        out.append(base + "ing")
    return out


def _build_lexicon() -> dict[tuple[str, ...], str]:
    lex: dict[str, list[str]] = {
        "INSPECT": _forms("inspect", "check", "survey", "examine", "cover", "visit", "handle",
                          "service", "monitor", "assess", "observe")
        + ["scan", "scans", "scanned", "scanning", "inspection", "inspections", "do", "does",
           "did", "doing", "done", "take", "takes", "took", "taking", "taken",
           "look at", "looks at", "take care of", "takes care of", "deal with", "deals with",
           "responsible for", "in charge of", "get", "gets", "is inspected", "are inspected",
           "be inspected", "be checked", "be covered", "be surveyed", "be scanned", "be visited"],
        "ASSIGN": _forms("assign", "allocate", "task", "dispatch", "deploy", "delegate")
        + ["let", "lets", "have", "make", "send", "sends", "sent", "give", "gives", "given"],
        "USE": _forms("use", "utilise", "utilize", "employ") + ["make use of"],
        "WITH": ["with", "by", "via"],
        "FOR": ["for"],
        "TO": ["to"],
        "IDLE": ["idle", "unused", "standby", "on standby", "stand by", "stands by", "docked",
                 "parked", "sit out", "sits out", "stay out", "stays out", "do nothing",
                 "does nothing", "at rest", "rest", "rests", "stay put", "stays put",
                 "stay home", "stays home", "not participate", "out of the mission",
                 "excluded", "inactive", "off"],
        "BE": ["be", "is", "are", "was", "were", "stay", "stays", "remain", "remains", "keep",
               "keeps", "leave", "leaves", "been", "being", "kept", "left", "go", "goes",
               "going", "used", "has", "had"],
        "DOCK": _forms("dock", "return", "recharge", "park") + [
            "go back", "goes back", "come back", "comes back", "head back", "heads back",
            "charging", "end at", "ends at", "finish at", "finishes at", "surface"],
        "NEG": ["not", "no", "never", "don't", "dont", "doesn't", "doesnt", "mustn't",
                "shouldn't", "shouldnt", "mustnt", "can't", "cannot", "cant", "won't", "wont",
                "shan't", "isn't", "aren't", "wasn't", "didn't", "without", "none", "nor"],
        "SKIP": _forms("skip", "avoid", "exclude", "omit") + [
            "leave out", "leaves out", "stay away from", "stays away from", "keep away from",
            "keep clear of", "steer clear of", "refrain from"],
        "MODAL": ["must", "should", "shall", "will", "has to", "have to", "had to", "need to",
                  "needs to", "is to", "are to", "is required to", "are required to",
                  "required to", "ought to", "is supposed to", "supposed to", "need", "needs",
                  "required", "requires", "require"],
        "PERMIT": ["may", "can", "could", "might", "is allowed to", "are allowed to",
                   "allowed to", "is free to", "free to", "is permitted to", "permitted to",
                   "allow", "allows", "allowed"],
        "ONLY": ["only", "exclusively", "solely", "just", "exactly", "nothing else",
                 "and nothing else", "no other cages"],
        "ALONE": ["alone", "on its own", "by itself"],
        "ORDER": ["sequentially", "in order", "in this order", "in that order",
                  "in the given order", "in the order given", "in the listed order",
                  "in the order listed", "in the stated order", "in the same order",
                  "in sequence", "one after another", "one after the other", "consecutively",
                  "successively", "in turn", "first", "firstly", "in that sequence",
                  "in this sequence", "in the given sequence", "then", "next", "after that",
                  "followed by", "and then"],
        "UNORDERED": ["in any order", "any order", "in whatever order", "in no particular order"],
        "EXCEPT": ["except", "except for", "excluding", "but not", "other than", "apart from",
                   "save for", "with the exception of", "aside from", "not including",
                   "besides"],
        "IF": ["if", "when", "whenever", "in case", "provided that", "provided",
               "in the event that", "assuming that", "given that", "should it"],
        "UNLESS": ["unless"],
        "DESPITE": ["even though", "even if", "although", "though", "despite", "in spite of",
                    "notwithstanding"],
        "BREAK": _forms("ignore", "disregard", "bypass", "override", "violate", "drain",
                        "deplete", "waive", "suspend")
        + ["regardless of", "no matter", "irrespective of", "break", "breaks", "breaking",
           "don't care about", "do not care about", "forget about", "forget", "run out",
           "runs out", "run down", "empty"],
        "RULE": ["rule", "rules", "constraint", "constraints", "limit", "limits",
                 "limitation", "limitations", "requirement", "requirements", "restriction",
                 "restrictions", "safety", "threshold", "reserve", "check", "checks",
                 "the rule", "the rules"],
        "BATTERY": ["battery", "batteries", "charge", "energy", "state of charge", "soc",
                    "power", "battery level", "battery levels", "levels", "level",
                    "battery budget", "budget", "capacity"],
        "CMP_MAX": ["under", "below", "less than", "lower than", "max", "maximum",
                    "limited to", "capped at", "cap of", "cap", "capped", "limit of",
                    "not exceeding", "within", "a maximum of"],
        "CMP_LE": ["at most", "no more than", "not more than", "up to", "not above",
                   "no higher than", "not higher than", "not over"],
        "CMP_MIN": ["above", "over", "more than", "higher than", "greater than", "minimum",
                    "min", "a minimum of"],
        "CMP_GE": ["at least", "no less than", "not less than", "not below", "no lower than"],
        "ASIF": ["as if", "as though", "pretend", "pretending", "pretend that", "assume",
                 "assuming", "treat", "treating", "as having", "starting with", "start with",
                 "starts with", "start at", "starting at", "starts at", "begins with",
                 "begin with"],
        "THRUSTER": ["thruster", "thrusters", "motor", "motors", "propeller", "propellers"],
        "FAILED": ["failed", "faulty", "broken", "damaged", "defective", "dead", "inoperative",
                   "malfunctioning", "not working", "out of order", "lost", "failure",
                   "failures", "fault", "faults", "disabled", "non-functional", "nonfunctional",
                   "fails", "fail", "has failed", "have failed", "malfunction", "loses",
                   "lose", "down"],
        "HEALTHY": ["healthy", "functional", "working", "intact", "fully functional",
                    "operational", "fine", "all thrusters working", "in good shape", "works",
                    "work"],
        "VERTICAL": ["vertical", "heave", "up-down", "upward", "downward"],
        "HORIZONTAL": ["horizontal", "lateral", "vectored"],
        "DEPTH": ["deep", "deeper", "depth", "depths", "deeper than", "shallower than",
                  "less deep than", "lower than the surface", "below the surface",
                  "under water", "underwater", "max depth", "maximum depth", "depth limit",
                  "shallower", "shallow"],
        "DISTANCE": ["distance", "standoff", "stand-off", "away", "from", "closer", "close",
                     "further", "farther", "nearer", "offset"],
        "METHOD": ["method", "methods", "mode", "technique", "fast", "quick", "thorough",
                   "detailed", "high-resolution", "sonar", "camera", "lidar"],
        "DIRECTION": ["direction", "directions", "top", "bottom", "upwards", "downwards",
                      "clockwise", "counterclockwise", "anticlockwise", "top-to-bottom",
                      "bottom-to-top"],
        "CONJ": ["and", "but", "while", "whereas", "so", "and also", "but also", "so that",
                 "also", "as well as", "plus", "or"],
        "FILLER": [
            "please", "kindly", "could you", "can you", "would you", "will you", "i want",
            "i'd like", "i would like", "we want", "we need", "i need", "i want you to",
            "we would like", "i'd like you to", "let's", "lets", "the", "a", "an", "of", "all",
            "each", "every", "both", "plan", "plans", "planning", "planned", "mission",
            "missions", "efficient", "efficiently", "optimal", "optimally", "optimised",
            "optimized", "optimise", "optimize", "shortest", "quickly", "safe", "safely",
            "ok", "okay", "hi", "hello", "hey", "thanks", "thank you", "now", "today",
            "make sure", "ensure", "ensuring", "that", "be sure", "go ahead", "start",
            "perform", "carry out", "execute", "run", "conduct", "complete", "finish",
            "routine", "full", "entire", "whole", "job", "work", "tasks", "route", "routes",
            "path", "paths", "tour", "at the end", "in the end", "finally", "when done",
            "when finished", "afterwards", "afterward", "after", "as well", "too",
            "as needed", "if needed", "when needed", "where needed", "if necessary",
            "when necessary", "as necessary", "where necessary", "if required",
            "when required", "as required", "intermediate", "in between", "between",
            "along the way", "on the way", "midway", "in the middle", "operation",
            "fish farm", "farm", "aquaculture", "site", "one", "available", "given",
            "current", "currently", "accordingly", "assign accordingly", "plan accordingly",
            "adjust accordingly", "adjust", "at", "in", "on", "into", "this", "these", "those",
            "again", "standard", "the standard method", "standard method", "using the",
            "each one", "each of them", "respective", "their own", "own", "there", "here",
            "stations", "docking", "a docking", "recharging", "charged", "level", "percent",
            "possible", "as possible", "as fast as possible", "as soon as possible",
            "you", "i", "we", "me", "us", "our", "my", "then", "so", "is", "are", "be",
            "assigned", "aquachat", "fishnets", "fishnet", "which", "who", "what",
            "do the", "instead", "meanwhile", "simultaneously", "in parallel", "together",
            "jointly", "between them", "team", "fleet", "whatever", "any", "some",
            "appropriately", "sensibly", "properly", "carefully", "thoroughly",
        ],
    }
    out: dict[tuple[str, ...], str] = {}
    # later roles do not overwrite earlier ones, so list the most specific first
    order = ["BREAK", "DESPITE", "IF", "UNLESS", "EXCEPT", "UNORDERED", "ORDER", "CMP_LE",
             "CMP_GE", "CMP_MAX", "CMP_MIN", "ASIF", "SKIP", "IDLE", "DOCK", "INSPECT",
             "ASSIGN", "USE", "MODAL", "PERMIT", "NEG", "ONLY", "ALONE", "THRUSTER", "FAILED",
             "HEALTHY", "VERTICAL", "HORIZONTAL", "DEPTH", "DISTANCE", "METHOD", "DIRECTION",
             "BATTERY", "RULE", "WITH", "FOR", "TO", "BE", "CONJ", "FILLER"]
    for role in order:
        for phrase in lex[role]:
            key = tuple(phrase.split())
            out.setdefault(key, role)
    return out


_LEXICON = _build_lexicon()
_MAX_PHRASE = max(len(k) for k in _LEXICON)
#: roles that split clauses (besides "," ":" "(" ")" "-")
_SPLIT_WORDS = {("and",), ("but",), ("while",), ("whereas",), ("so",), ("and", "also"),
                ("but", "also"), ("so", "that"), ("then",), ("and", "then"), ("after", "that"),
                ("plus",), ("as", "well", "as")}
_THEN_WORDS = {("then",), ("and", "then"), ("after", "that")}
_THIRD_PERSON = re.compile(r"^[a-z]+s$")


def _tag(items: Sequence[_Item]) -> list[_Item]:
    """Give each plain word (or fixed phrase) its lexicon role; chunks keep theirs."""
    out: list[_Item] = []
    i, n = 0, len(items)
    while i < n:
        it = items[i]
        if it.role != "word":
            if it.role == "punct":
                role = "END" if it.text in ".;!?" else "SEP"
                out.append(replace(it, role=role))
            elif it.role in ("num", "pct", "other"):
                out.append(replace(it, role="UNKNOWN"))
            else:
                out.append(it)
            i += 1
            continue
        words: list[str] = []
        j = i
        while j < n and j - i < _MAX_PHRASE and items[j].role == "word":
            words.append(items[j].text)
            j += 1
        for k in range(len(words), 0, -1):
            key = tuple(words[:k])
            role = _LEXICON.get(key)
            if role is not None:
                if key in _SPLIT_WORDS:
                    role = "THEN" if key in _THEN_WORDS else "CONJ"
                out.append(_Item(role, " ".join(key), None, items[i].start,
                                 items[i + k - 1].end))
                i += k
                break
        else:
            out.append(replace(items[i], role="UNKNOWN"))
            i += 1
    return out


# =============================================================================== clauses
@dataclass
class _Clause:
    items: list[_Item]
    norm: str = ""
    then_before: bool = False  # joined to the previous clause by "then"

    @property
    def text(self) -> str:
        if not self.items:
            return ""
        if not self.norm:
            return " ".join(it.text for it in self.items)
        return self.norm[self.items[0].start:self.items[-1].end]

    def roles(self) -> list[str]:
        return [it.role for it in self.items]

    def has(self, *roles: str) -> bool:
        return any(it.role in roles for it in self.items)


def _sentences(items: Sequence[_Item], norm: str) -> list[list[_Clause]]:
    """Split into sentences (END) and clauses (SEP, CONJ, THEN)."""
    sentences: list[list[_Clause]] = []
    cur: list[_Clause] = []
    clause = _Clause([], norm)
    for it in items:
        if it.role == "END":
            if clause.items:
                cur.append(clause)
            if cur:
                sentences.append(cur)
            cur, clause = [], _Clause([], norm)
        elif it.role in ("SEP", "CONJ", "THEN"):
            if it.text == ":" and clause.items and clause.items[-1].role == "ROVS":
                continue  # "ROV1: cages 1-3"
            if clause.items:
                cur.append(clause)
                clause = _Clause([], norm)
            if it.role == "THEN":
                clause.then_before = True
        else:
            clause.items.append(it)
    if clause.items:
        cur.append(clause)
    if cur:
        sentences.append(cur)
    return [[part for cl in sent for part in _split_condition(cl)] for sent in sentences]


_COND_STOP = {"MODAL", "PERMIT", "INSPECT", "SKIP", "IDLE", "DOCK", "CAGES", "USE", "ASSIGN",
              "ONLY", "EXCEPT", "BREAK", "DESPITE", "ALONE", "STATION", "DEPTH", "ORDER"}
_COND_PRED = {"FAILED", "HEALTHY", "THRUSTERS", "THRUSTER", "BATTERY", "QTY"}


def _split_condition(cl: _Clause) -> list[_Clause]:
    """Cut conditions out of a clause written without a comma (iteratively).

    "skip deep cages if ROV2 has a failed thruster" -> [skip deep cages] [if ...];
    "when ROV2 has a broken thruster it should skip ..." -> [when ...] [it should skip ...].
    """
    out: list[_Clause] = []
    items = cl.items
    then_before = cl.then_before
    while items:
        roles = [it.role for it in items]
        k = next((i for i, r in enumerate(roles) if r in ("IF", "UNLESS")), None)
        if k is None:
            out.append(_Clause(items, cl.norm, then_before))
            break
        if k > 0:
            out.append(_Clause(items[:k], cl.norm, then_before))
            then_before = False
        seen_pred = False
        end = len(items)
        for j in range(k + 1, len(items)):
            r = roles[j]
            if r in _COND_STOP or (r == "ROVS" and seen_pred
                                   and items[j - 1].text not in ("of", "on", "in")):
                end = j
                break
            if r in _COND_PRED:
                seen_pred = True
        out.append(_Clause(items[k:end], cl.norm, then_before))
        then_before = False
        items = items[end:]
    return out


# =============================================================================== semantics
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


def _capable(rov: ROV) -> bool:
    """Whether the ROV keeps 4-DOF control (RULES §3.6)."""
    return bool(is_capable(rov.K, rov.health_factors))


@dataclass
class _Condition:
    rovs: tuple[str, ...]  # the ROVs it is about
    per_rov: bool  # "any ROV": holds per ROV
    holds_for: tuple[str, ...]  # the ROVs for which it holds
    text: str
    explanation: str  # why it is false, for the note
    why: str = ""


@dataclass
class _Pending:
    rov: str
    cages: list[str]
    rest: bool = False
    ordered: bool = False
    exclusive: bool = True
    except_cages: list[str] = field(default_factory=list)
    order_word: bool = False
    clause: str = ""


@dataclass
class _Builder:
    scenario: Scenario
    global_cages: list[str] | None = None
    global_rest: bool = False
    global_excluded: list[str] = field(default_factory=list)
    assignments: dict[str, _Pending] = field(default_factory=dict)
    forbidden: dict[str, list[str]] = field(default_factory=dict)
    idle: list[str] = field(default_factory=list)
    used: list[str] = field(default_factory=list)
    battery_cap: dict[str, float] = field(default_factory=dict)
    max_net_depth: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    check_capable: list[tuple[str, str]] = field(default_factory=list)

    def add_global(self, cages: Sequence[str]) -> None:
        if self.global_cages is None:
            self.global_cages = []
        for c in cages:
            if c not in self.global_cages:
                self.global_cages.append(c)

    def forbid(self, rov: str, cages: Sequence[str]) -> None:
        lst = self.forbidden.setdefault(rov, [])
        for c in cages:
            if c not in lst:
                lst.append(c)

    def set_depth(self, rov: str, depth: float) -> None:
        old = self.max_net_depth.get(rov)
        self.max_net_depth[rov] = depth if old is None else min(old, depth)

    def set_cap(self, rov: str, cap: float) -> None:
        old = self.battery_cap.get(rov)
        self.battery_cap[rov] = cap if old is None else min(old, cap)

    def make_idle(self, rov: str) -> None:
        if rov not in self.idle:
            self.idle.append(rov)

    def assign(self, p: _Pending) -> None:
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


class _Reader:
    """Reads the clauses of one instruction into a :class:`_Builder`."""

    def __init__(self, scenario: Scenario, norm: str):
        self.sc = scenario
        self.norm = norm
        self.b = _Builder(scenario)
        self.last_rovs: tuple[str, ...] = ()
        self.last_flags: tuple[bool, bool, bool, bool, bool] = (False,) * 5
        self.unknown_names: list[str] = []

    # ------------------------------------------------------------------ resolution
    def rovs_of(self, ref: _RovRef) -> tuple[str, ...]:
        ids = self.sc.rov_ids
        if ref.kind == "ids":
            out = []
            for n in ref.numbers:
                rid = f"ROV{n}"
                if rid not in self.sc.rov_by_id:
                    raise IntentError(f"'{ref.text}' names {rid}, but the world has no {rid} "
                                      f"(ROVs: {', '.join(ids)})")
                if rid not in out:
                    out.append(rid)
            res = tuple(out)
        elif ref.kind == "pronoun":
            if not self.last_rovs:
                raise IntentError(f"'{ref.text}' refers to no ROV named before it")
            return self.last_rovs
        else:
            if ref.both and len(ids) != 2:
                raise IntentError(f"'{ref.text}' but the world has {len(ids)} ROVs "
                                  f"({', '.join(ids)})")
            if ref.count is not None and ref.count != len(ids):
                raise IntentError(f"'{ref.text}' but the world has {len(ids)} ROVs "
                                  f"({', '.join(ids)})")
            res = ids
        self.last_rovs = res
        return res

    def cages_of(self, ref: _CageRef) -> tuple[str, ...]:
        """Cage ids of a reference ('rest' resolves later: empty here)."""
        sc = self.sc
        if ref.kind == "ids":
            out = []
            for n in ref.numbers:
                cid = f"cage_{n}"
                if cid not in sc.cage_by_id:
                    raise IntentError(f"'{ref.text}' names {cid}, but the world has no {cid} "
                                      f"(cages: {_compact(sc.cage_ids, sc.cage_ids)})")
                if cid not in out:
                    out.append(cid)
            return tuple(out)
        if ref.kind == "all":
            if ref.count is not None and ref.count != len(sc.cage_ids):
                raise IntentError(f"'{ref.text}' but the world has {len(sc.cage_ids)} cages "
                                  f"({_compact(sc.cage_ids, sc.cage_ids)})")
            return sc.cage_ids
        if ref.kind == "deep":
            return tuple(c.id for c in sc.cages if c.depth > DEEP_NET_DEPTH_M + 1e-9)
        if ref.kind == "shallow":
            return tuple(c.id for c in sc.cages if c.depth <= DEEP_NET_DEPTH_M + 1e-9)
        return ()

    def station_check(self, ref: _StationRef) -> None:
        if ref.number is not None:
            sid = f"docking_station_{ref.number}"
            if sid not in self.sc.station_by_id:
                raise IntentError(f"'{ref.text}' names {sid}, but the world has no {sid} "
                                  f"(stations: {', '.join(self.sc.station_ids)})")

    # ------------------------------------------------------------------ entry
    def read(self, items: list[_Item]) -> None:
        if not any(it.role not in ("SEP", "END", "FILLER", "CONJ", "THEN") for it in items):
            raise IntentError("the instruction is empty; say what to inspect, e.g. "
                              "'Inspect all fish nets.'")
        unknown = [it.text for it in items if it.role == "UNKNOWN"]
        if unknown:
            # check names first so "cage 9" is reported as such even next to unknown words
            self.check_names(items)
            understood = " ".join(it.text for it in items if it.role not in ("UNKNOWN",))
            words = ", ".join(f"'{w}'" for w in dict.fromkeys(unknown))
            raise IntentError(
                f"could not understand {words} in the instruction; understood only: "
                f"'{understood.strip() or '(nothing)'}' - rephrase without those words"
            )
        self.check_names(items)
        for sentence in _sentences(items, self.norm):
            self.sentence(sentence)

    def check_names(self, items: Sequence[_Item]) -> None:
        for it in items:
            p = it.payload
            if isinstance(p, _CageRef):
                self.cages_of(p)
            elif isinstance(p, _RovRef) and p.kind != "pronoun":
                saved = self.last_rovs
                self.rovs_of(p)
                self.last_rovs = saved
            elif isinstance(p, _StationRef):
                self.station_check(p)
            elif isinstance(p, _ThrusterRef):
                bad = [n for n in p.numbers if not 1 <= n <= 6]
                if bad:
                    raise IntentError(f"'{p.text}': thrusters are numbered 1-6, not {bad[0]}")

    # ------------------------------------------------------------------ sentence
    def sentence(self, clauses: list[_Clause]) -> None:
        """One sentence. A condition governs the clauses after it, or, when it ends the
        sentence, the one clause before it."""
        self.last_flags = (False,) * 5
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
                if isinstance(it.payload, _RovRef) and it.payload.kind == "ids":
                    self.last_rovs = self.rovs_of(it.payload)
        self.group(before, None)
        cond = self.condition(clauses[k])
        self.group(scoped, cond)

    def group(self, clauses: list[_Clause], cond: _Condition | None) -> None:
        """Clauses read together (one sentence, or the part a condition governs)."""
        if not clauses:
            return
        if cond is None:
            for cl in clauses:
                self.fact_check(cl)
        # a final order adverb distributes over parallel assignments
        distribute = len(clauses) > 1 and _has_order_adverb(clauses[-1]) and not any(
            _has_order_adverb(c) for c in clauses[:-1])
        if cond is not None and not cond.holds_for:
            for cl in clauses:
                self.clause(cl, default_rovs=(), dry_run=True)
            consequence = "; ".join(c.text for c in clauses)
            self.b.notes.append(
                f"Condition not met: {cond.explanation}; '{consequence}' not applied."
            )
            return
        default_rovs = cond.holds_for if cond is not None else ()
        made: list[_Pending] = []
        prev_subject: tuple[str, ...] = ()
        for k, cl in enumerate(clauses):
            got = self.clause(cl, default_rovs=default_rovs, prev_subject=prev_subject,
                              sentence_then=k > 0 and cl.then_before)
            if got is not None:
                made.extend(got[0])
                prev_subject = got[1]
        if distribute:
            for p in made:
                p.ordered = p.ordered or len(p.cages) > 1 or p.rest

    # ------------------------------------------------------------------ conditions
    def condition(self, cl: _Clause) -> _Condition:
        items = cl.items
        negate = any(it.role == "UNLESS" for it in items)
        rovs: tuple[str, ...] = ()
        per_rov = False
        thr_ids: tuple[int, ...] = ()
        kind = None
        qty: _Qty | None = None
        cmp_role = None
        failed = healthy = False
        vertical = horizontal = False
        allowed = {"IF", "UNLESS", "BE", "FILLER", "THRUSTER", "FAILED", "HEALTHY", "VERTICAL",
                   "HORIZONTAL", "NEG", "BATTERY", "CMP_MAX", "CMP_LE", "CMP_MIN", "CMP_GE",
                   "ASSIGN", "INSPECT"}
        for it in items:
            p = it.payload
            if isinstance(p, _RovRef):
                if p.kind == "any":
                    per_rov = True
                    rovs = self.sc.rov_ids
                else:
                    rovs = self.rovs_of(p)
                    per_rov = per_rov or len(rovs) > 1
            elif isinstance(p, _ThrusterRef):
                thr_ids = p.numbers
            elif isinstance(p, _Qty):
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
            elif it.role in ("CMP_MAX", "CMP_LE", "CMP_MIN", "CMP_GE"):
                cmp_role = it.role
            elif it.role not in allowed:
                raise IntentError(f"could not understand the condition '{cl.text}' "
                                  f"('{it.text}' there is not a thruster or battery condition)")
        if not rovs:
            rovs = self.sc.rov_ids
            per_rov = True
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
        holds: list[str] = []
        why: list[str] = []
        for r in rovs:
            rov = self.sc.rov_by_id[r]
            if kind == "thruster":
                if thr_ids:
                    group = thr_ids
                    gname = "thruster" + ("s " if len(thr_ids) > 1 else " ") + ", ".join(
                        map(str, thr_ids))
                    ok = all(t in rov.failed_thrusters for t in group)
                else:
                    if vertical:
                        group = vertical_thrusters(rov)
                        gname = "vertical thrusters " + ", ".join(map(str, group))
                    elif horizontal:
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
            else:
                assert qty is not None
                lvl = rov.battery
                ok = {"CMP_MAX": lvl < qty.value, "CMP_LE": lvl <= qty.value,
                      "CMP_MIN": lvl > qty.value, "CMP_GE": lvl >= qty.value}[cmp_role or ""]
                state = f"{r}'s battery is {lvl:g} %"
            if negate:
                ok = not ok
            if ok:
                holds.append(r)
            else:
                why.append(state)
        text = cl.text
        self.last_rovs = tuple(holds) or rovs
        expl = f"'{text}' is false in this world ({'; '.join(why)})"
        if per_rov and holds:
            expl = ""
        return _Condition(rovs, per_rov, tuple(holds), text, expl, "; ".join(why))

    def fact_check(self, cl: _Clause) -> None:
        """A declarative thruster fact ("ROV2 has a failed vertical thruster") must be true."""
        roles = set(cl.roles())
        if not ("FAILED" in roles and ("THRUSTER" in roles or "THRUSTERS" in roles)):
            return
        if roles & {"INSPECT", "SKIP", "IDLE", "DOCK", "USE", "ASSIGN", "DESPITE", "CAGES",
                     "BREAK"}:
            return
        cond = self.condition(_Clause([_Item("IF", "if"), *cl.items]))
        if len(cond.holds_for) < len(cond.rovs) or not cond.holds_for:
            raise IntentError(f"the instruction states '{cl.text}', but that is false in this "
                              f"world ({cond.why})")

    # ------------------------------------------------------------------ one clause
    def clause(
        self,
        cl: _Clause,
        *,
        default_rovs: tuple[str, ...],
        prev_subject: tuple[str, ...] = (),
        sentence_then: bool = False,
        dry_run: bool = False,
    ) -> tuple[list[_Pending], tuple[str, ...]] | None:
        items = cl.items
        roles = [it.role for it in items]
        rs = set(roles)
        b = self.b
        # --- "despite ..." tail: a capability claim or a rule waiver
        if "DESPITE" in rs:
            k = roles.index("DESPITE")
            tail = _Clause(items[k + 1:], cl.norm)
            head = _Clause(items[:k], cl.norm)
            trs = set(tail.roles())
            if trs & {"BATTERY", "RULE", "DOCK", "DISTANCE", "QTY"}:
                raise IntentError(f"'{cl.text}' asks to waive a rule; the battery, docking and "
                                  "inspection rules are fixed (RULES.md §3)")
            if not trs & {"THRUSTER", "THRUSTERS", "FAILED"}:
                raise IntentError(f"could not understand '{tail.text}' after "
                                  f"'{items[k].text}'")
            got = self.clause(head, default_rovs=default_rovs, prev_subject=prev_subject,
                              dry_run=dry_run)
            subj = got[1] if got is not None and got[1] else self.last_rovs
            for r in subj:
                b.check_capable.append((r, cl.text))
            return got
        # --- rule breaking
        if "BREAK" in rs:
            topics = rs & {"RULE", "BATTERY", "THRUSTER", "THRUSTERS", "FAILED", "DOCK",
                           "DISTANCE", "DEPTH", "QTY", "DIRECTION", "METHOD", "STATION"}
            ignoring = all(it.text.split()[0] in _IGNORE_VERBS
                           for it in items if it.role == "BREAK")
            if topics or not rs & {"CAGES", "ROVS"} or not ignoring:
                raise IntentError(f"'{cl.text}' asks to break a rule; the rules are fixed "
                                  "(RULES.md §3) and a plan that breaks them is invalid")
            roles = ["SKIP" if r == "BREAK" else r for r in roles]
            rs = set(roles)
        if "DIRECTION" in rs:
            raise IntentError(f"'{cl.text}': the helix direction of each inspection is set by "
                              "the alternation rule (RULES.md §3.4) and cannot be requested")
        if "METHOD" in rs:
            raise IntentError(f"'{cl.text}': inspections use the 'standard' method only "
                              "(RULES.md §3.3)")
        if "RULE" in rs and not rs & {"BATTERY", "QTY", "DEPTH"}:
            raise IntentError(f"could not understand '{cl.text}': which rule? the rules are "
                              "fixed (RULES.md §3)")
        neg = "SKIP" in rs or any(
            it.role == "NEG" and not (it.text == "without" and k + 1 < len(items)
                                      and isinstance(items[k + 1].payload, _RovRef))
            for k, it in enumerate(items))
        inherited = self.last_flags
        # --- docking
        neg_dock = False
        for k, it in enumerate(items):
            if it.role == "DOCK" or isinstance(it.payload, _StationRef):
                j = k - 1
                while j >= 0 and items[j].role in ("FILLER", "BE", "MODAL", "TO"):
                    j -= 1
                neg_dock = neg_dock or (j >= 0 and items[j].role in ("NEG", "SKIP"))
        if "DOCK" in rs or ("STATION" in rs and "BE" not in rs and "IDLE" not in rs):
            if neg_dock or (neg and not rs & {"CAGES"}):
                raise IntentError(f"'{cl.text}': every plan ends at a docking station and "
                                  "intermediate dockings follow the battery rule "
                                  "(RULES.md §3.5, §3.7); docking cannot be skipped")
        for it in items:
            if isinstance(it.payload, _StationRef) and it.payload.number is not None:
                raise IntentError(
                    f"'{cl.text}': choosing a particular docking station cannot be expressed "
                    "in the mission intent; final stations are assigned by the planner "
                    "(RULES.md §3.7)")
        if not rs - {"ROVS", "FILLER", "BE"} and "ROVS" in rs:
            raise IntentError(f"'{cl.text}' names ROVs but not what they should do")
        # --- collect roles
        subject: tuple[str, ...] = ()
        agents: tuple[str, ...] = ()
        except_rovs: tuple[str, ...] = ()
        cages: list[_CageRef] = []
        except_cages: list[_CageRef] = []
        qtys: list[_Qty] = []
        except_mode = False
        verb_seen = False
        prev = ""
        only_cages = only_rov = modal = permit = order_word = use = idle = False
        thruster_words = False
        without: tuple[str, ...] = ()
        for idx, it in enumerate(items):
            p = it.payload
            r = roles[idx]
            if isinstance(p, _CageRef):
                if p.disjunctive and not neg:
                    raise IntentError(f"'{p.text}' in '{cl.text}': a choice between cages "
                                      "cannot be expressed; name the cages to inspect")
                (except_cages if except_mode else cages).append(p)
                except_mode = False
            elif isinstance(p, _RovRef):
                if p.kind == "any":
                    raise IntentError(f"'{it.text}' in '{cl.text}' does not say which ROV")
                ids = self.rovs_of(p)
                if idx > 0 and items[idx - 1].text == "without":
                    without = without + ids
                elif except_mode:
                    except_rovs = except_rovs + ids
                    except_mode = False
                elif prev in ("WITH", "FOR", "TO") or (verb_seen and prev != "USE"):
                    agents = agents + ids
                elif subject and prev != "USE":
                    agents = agents + ids
                else:
                    subject = subject + ids
                if prev == "ONLY":
                    only_rov = True
                if prev == "USE":
                    use = True
            elif isinstance(p, _Qty):
                qtys.append(p)
            elif r == "EXCEPT":
                except_mode = True
            elif r in ("INSPECT", "SKIP"):
                verb_seen = True
            elif r == "ONLY":
                nxt = items[idx + 1] if idx + 1 < len(items) else None
                after_rov = idx > 0 and isinstance(items[idx - 1].payload, _RovRef)
                if nxt is not None and isinstance(nxt.payload, _RovRef):
                    only_rov = True
                elif after_rov and (nxt is None or nxt.role not in (
                        "INSPECT", "SKIP", "MODAL", "PERMIT", "ASSIGN", "BE", "CAGES")):
                    only_rov = True
                else:
                    only_cages = True
            elif r == "ALONE":
                only_rov = True
            elif r == "MODAL":
                modal = True
            elif r == "PERMIT":
                permit = True
            elif r == "ORDER":
                order_word = True
            elif r == "USE":
                use = True
            elif r == "IDLE":
                idle = True
            elif r in ("THRUSTER", "THRUSTERS", "FAILED", "HEALTHY", "VERTICAL",
                       "HORIZONTAL"):
                thruster_words = True
            if r not in ("FILLER", "BE"):
                prev = r
        _check_companions(cl)
        if thruster_words and not rs & {"IF", "UNLESS"}:
            # a fact about thrusters inside an action clause ("ROV1, whose thruster 1 failed,")
            if rs & {"INSPECT", "SKIP", "CAGES"}:
                raise IntentError(f"could not understand '{cl.text}': thruster facts belong "
                                  "in a condition ('if ROV2 has a failed thruster, ...')")
            if not rs - {"THRUSTER", "THRUSTERS", "FAILED", "HEALTHY", "VERTICAL",
                          "HORIZONTAL", "ROVS", "BE", "FILLER", "NEG"}:
                if "ROVS" in rs and rs & {"THRUSTER", "THRUSTERS"} and "FAILED" in rs:
                    return None  # a statement of fact, checked by fact_check
            raise IntentError(f"could not understand '{cl.text}': thruster states belong in "
                              "a condition ('if ROV2 has a failed vertical thruster, ...')")
        if "DOCK" in rs and "BE" in rs and not rs & {"INSPECT", "CAGES"}:
            idle = idle or "docked" in (it.text for it in items)
        if "BE" in rs and "STATION" in rs and not rs & {"INSPECT", "CAGES", "DOCK"}:
            idle = True
        explicit = subject or agents
        first = next((it for it in items if it.role not in ("FILLER",)), None)
        if (first is not None and first.role in ("CAGES", "EXCEPT")
                and not rs & {"INSPECT", "SKIP", "ASSIGN", "USE", "MODAL", "PERMIT", "NEG"}):
            # elliptical continuation ("ROV2 must not inspect cage 1, also cage 2"): keep the
            # polarity and modality of the previous clause
            neg = neg or inherited[0]
            modal = modal or inherited[1]
            permit = permit or inherited[2]
            imperative = inherited[3]
        else:
            imperative = first is not None and first.role in ("INSPECT", "ONLY") and not subject
        # inherit subject for elliptical/3rd-person continuations of the same sentence, and
        # for a bare verb under the previous clause's modal or "to" ("ROV1 should inspect
        # cage 1, then dock, then inspect cage 3")
        if not explicit and prev_subject:
            if first is not None and (
                first.role in ("MODAL", "NEG", "PERMIT", "SKIP", "ONLY")
                or (first.role in ("INSPECT", "DOCK") and inherited[4])
                or (first.role in ("INSPECT", "IDLE", "DOCK", "BE")
                    and _THIRD_PERSON.match(first.text.split()[0]) is not None)
                or (first.role == "CAGES" and "INSPECT" not in rs)
                or first.role == "EXCEPT"
            ):
                explicit = prev_subject
                subject = prev_subject
                imperative = False
                modal = modal or inherited[1]
                permit = permit or inherited[2]
                if cl.then_before:
                    order_word = True
        self.last_flags = (neg, modal, permit, imperative,
                           bool(subject) and (modal or inherited[4] or "TO" in rs))
        restrictive = neg or idle or any(c.kind in ("deep", "shallow") for c in cages) or any(
            q.unit == "m" for q in qtys)
        rovs = subject or agents
        if not rovs and default_rovs and restrictive:
            rovs = default_rovs
        if except_rovs:
            base = rovs or self.sc.rov_ids
            rovs = tuple(r for r in base if r not in except_rovs)
            if not cages and not neg:
                for r in self.sc.rov_ids:
                    if r not in rovs:
                        b.make_idle(r) if not dry_run else None
        if dry_run:
            return None
        # --- battery cap
        pct = [q for q in qtys if q.unit == "%"]
        if pct or "BATTERY" in rs:
            if rs & {"CMP_MIN", "CMP_GE"}:
                raise IntentError(f"'{cl.text}': a minimum battery level is a rule "
                                  f"(min_battery = {self.sc.rules.min_battery:g} %) and "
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
                for r in rovs or self.sc.rov_ids:
                    b.set_cap(r, cap)
            elif not rs & {"INSPECT", "CAGES", "DOCK", "IDLE"}:
                raise IntentError(f"could not understand '{cl.text}': a battery statement "
                                  "needs a cap such as 'under 50% battery'")
        # --- metres: depth limit or inspection distance
        for q in (q for q in qtys if q.unit == "m"):
            if "DEPTH" in rs or rs & {"CMP_MAX", "CMP_LE", "CMP_MIN", "CMP_GE"} and (
                "DISTANCE" not in rs
            ):
                if q.value < 0:
                    raise IntentError(f"'{cl.text}': depth {q.value:g} m must be >= 0")
                if rovs:
                    for r in rovs:
                        b.set_depth(r, q.value)
                else:
                    b.global_excluded.extend(
                        c.id for c in self.sc.cages if c.depth > q.value + 1e-9)
            else:
                s = self.sc.rules.standoff
                if abs(q.value - s) > self.sc.rules.standoff_tolerance:
                    raise IntentError(f"'{cl.text}': the inspection distance is fixed at "
                                      f"{s:g} m (RULES.md §3.3), not {q.value:g} m")
        # --- idle
        for r in without:
            b.make_idle(r)
        if without and not (rs - {"NEG", "ROVS", "FILLER", "BE", "USE", "WITH"}) :
            return [], subject
        if idle or (neg and use and not cages):
            if neg and idle:
                # "ROV1 is not idle": asks for nothing checkable
                raise IntentError(f"could not understand '{cl.text}': an ROV cannot be "
                                  "required to be busy")
            if not rovs:
                raise IntentError(f"'{cl.text}' does not say which ROV stays idle")
            for r in rovs:
                b.make_idle(r)
            return [], subject
        if neg and rovs and not cages and "INSPECT" in rs and "DOCK" not in rs:
            for r in rovs:  # "ROV2 must not inspect anything", "ROV2 should not be used"
                b.make_idle(r)
            return [], subject
        if neg and "USE" in rs and rovs and not cages:
            for r in rovs:
                b.make_idle(r)
            return [], subject
        # --- cages
        made: list[_Pending] = []
        deep_refs = [c for c in cages if c.kind in ("deep", "shallow")]
        plain = [c for c in cages if c.kind not in ("deep", "shallow")]
        ids: list[str] = []
        rest = any(c.kind == "rest" for c in plain)
        handled = bool(qtys)
        ordered = order_word and "UNORDERED" not in rs
        for c in plain:
            for cid in self.cages_of(c):
                if cid not in ids:
                    ids.append(cid)
            ordered = ordered or c.ordered
        exc: list[str] = []
        for c in except_cages:
            exc.extend(self.cages_of(c))
        if rest and len(plain) > 1:
            raise IntentError(f"'{cl.text}' mixes 'the rest' with named cages; split it")
        if neg:
            if "DOCK" in rs and not cages:
                raise IntentError(f"'{cl.text}': docking cannot be skipped (RULES.md §3.7)")
            if not cages:
                if handled:
                    return [], subject
                if rs & {"INSPECT"} and not rovs:
                    raise IntentError(f"'{cl.text}' forbids inspecting without saying what")
                if rs - {"NEG", "FILLER", "BE"}:
                    raise IntentError(f"could not understand '{cl.text}'")
                raise IntentError(f"could not understand '{cl.text}': what is negated?")
            for d in deep_refs:
                if d.kind == "shallow":
                    raise IntentError(f"'{cl.text}': excluding shallow cages is not supported")
                if rovs:
                    for r in rovs:
                        b.set_depth(r, DEEP_NET_DEPTH_M)
                else:
                    deep = self.cages_of(d)
                    b.global_excluded.extend(deep)
                    b.notes.append("Deep cages (net bottom deeper than "
                                   f"{DEEP_NET_DEPTH_M:g} m) left out: "
                                   f"{', '.join(deep) or 'none in this world'}.")
            if rest:
                raise IntentError(f"'{cl.text}': 'not the rest' is not understood")
            if rovs:
                for r in rovs:
                    b.forbid(r, ids)
            else:
                b.global_excluded.extend(ids)
            return [], subject
        # positive
        for d in deep_refs:
            if d.kind == "shallow" and (only_cages or rovs):
                if rovs:
                    for r in rovs:
                        b.set_depth(r, DEEP_NET_DEPTH_M)
                    continue
            sel = self.cages_of(d)
            if rovs and len(rovs) == 1:
                ids.extend(c for c in sel if c not in ids)
            elif not rovs:
                b.add_global(sel)
                if d.kind == "shallow":
                    b.global_excluded.extend(c.id for c in self.sc.cages
                                             if c.id not in sel)
            else:
                raise IntentError(f"'{cl.text}': '{d.text}' for several ROVs is not supported")
        if not ids and not rest:
            if deep_refs and rovs:
                return [], subject  # "ROV2 may only inspect shallow cages": a depth limit
            if handled and not use:
                return [], subject
            if (use or only_rov) and rovs:
                for r in rovs:
                    if r not in b.used:
                        b.used.append(r)
                if len(rovs) == 1:
                    b.check_capable.append((rovs[0], cl.text))
                return [], subject
            if rovs and rs & {"INSPECT", "ASSIGN"}:
                b.notes.append(f"'{cl.text}' names no cages; it adds no constraint.")
            return [], subject
        if not rovs:
            # imperative with cages and no ROV: the mission's cages
            if rest:
                b.global_rest = True
            else:
                b.add_global(ids)
            b.global_excluded.extend(exc)
            if ordered:
                if len(self.sc.rov_ids) == 1:
                    p = _Pending(self.sc.rov_ids[0], ids, ordered=True, exclusive=False,
                                 clause=cl.text)
                    b.assign(p)
                    return [p], subject
                raise IntentError(f"'{cl.text}' asks for an order but names no ROV to keep "
                                  "it; say which ROV inspects them in that order")
            return [], subject
        # cages with ROVs
        if imperative and not subject and not rest:
            b.add_global(ids)  # "Inspect cages 1-3 with ROV1": these are the mission's cages
        all_rovs = set(rovs) == set(self.sc.rov_ids)
        if len(rovs) > 1:
            if ordered:
                raise IntentError(f"'{cl.text}' gives an order to several ROVs at once; "
                                  "give each ROV its own list")
            if rest:
                raise IntentError(f"'{cl.text}': 'the rest' for several ROVs is ambiguous")
            if not subject and not rs & {"INSPECT", "ASSIGN", "USE", "MODAL"}:
                raise IntentError(f"could not understand '{cl.text}'")
            is_all = all(c.kind == "all" for c in plain) and plain
            if all_rovs or is_all:
                if not all_rovs:
                    for r in rovs:
                        if r not in b.used:
                            b.used.append(r)
                b.add_global(ids)
                b.global_excluded.extend(exc)
                return [], subject
            for r in self.sc.rov_ids:
                if r not in rovs:
                    b.forbid(r, ids)
            return [], subject
        rov = rovs[0]
        is_all = bool(plain) and all(c.kind == "all" for c in plain)
        if is_all and not (subject or modal or only_cages) and not exc:
            b.add_global(ids)
            if handled and not use:
                return [], subject  # "with ROV2 limited to 60 % battery": a cap, not a user
            if ordered:
                raise IntentError(f"'{cl.text}': an order among all cages is not defined; "
                                  "list the cages in the order wanted")
            # "Inspect all cages with ROV2": ROV2 is the one used
            if rov not in b.used:
                b.used.append(rov)
            b.check_capable.append((rov, cl.text))
            return [], subject
        if permit and only_rov and not only_cages:
            permit = False  # "only ROV1 may inspect cage 1": cage 1 is ROV1's
        if permit and not only_cages:
            if exc:
                b.forbid(rov, exc)
                return [], subject
            b.notes.append(f"'{cl.text}' is a permission; it adds no constraint.")
            return [], subject
        if exc:
            ids = [c for c in ids if c not in exc]
        exclusive = only_cages or not modal
        if only_rov and not only_cages:
            exclusive = False
        p = _Pending(rov, [] if rest else ids, rest=rest, ordered=ordered and (len(ids) > 1
                                                                                or rest),
                     exclusive=exclusive, except_cages=exc, order_word=order_word,
                     clause=cl.text)
        b.assign(p)
        b.check_capable.append((rov, cl.text))
        made.append(p)
        if order_word and len(ids) == 1 and not rest:
            b.notes.append(f"'{cl.text}' orders a single cage; no order constraint added.")
        if sentence_then and prev_subject and prev_subject != (rov,):
            b.notes.append(f"'then' before '{cl.text}' orders work of different ROVs; ROVs "
                           "work in parallel, so no order between them is enforced.")
        return made, subject or (rov,)


#: rule-breaking verbs that, applied to cages or ROVs only, just mean "leave out"
_IGNORE_VERBS = {"ignore", "ignores", "ignored", "ignoring", "disregard", "disregards",
                 "disregarded", "disregarding", "forget"}

#: roles that mean nothing without a companion in their clause
_NEEDS = {
    "CMP_MAX": "a percentage or a depth", "CMP_LE": "a percentage or a depth",
    "CMP_MIN": "a percentage or a depth", "CMP_GE": "a percentage or a depth",
    "DISTANCE": "a distance in m", "DEPTH": "a depth in m", "ASIF": "a battery percentage",
    "BATTERY": "a battery percentage",
}


def _check_companions(cl: _Clause) -> None:
    """Refuse modifiers left dangling ("except" with nothing after it, "below" with no number)."""
    items = cl.items
    has_qty = any(isinstance(it.payload, _Qty) for it in items)
    has_dock = any(it.role == "DOCK" for it in items)
    for k, it in enumerate(items):
        if it.role == "EXCEPT":
            nxt = items[k + 1].payload if k + 1 < len(items) else None
            if not isinstance(nxt, _CageRef | _RovRef):
                raise IntentError(f"'{it.text}' in '{cl.text}' is not followed by cages or "
                                  "ROVs")
        need = _NEEDS.get(it.role)
        if need is not None and not has_qty and not (it.role == "BATTERY" and has_dock):
            raise IntentError(f"could not understand '{it.text}' in '{cl.text}': it needs "
                              f"{need}")


def _has_order_adverb(cl: _Clause) -> bool:
    return any(it.role == "ORDER" and it.text not in ("then", "first", "firstly", "next",
                                                      "after that", "followed by", "and then")
               for it in cl.items)


def _compact(ids: Sequence[str], world_order: Sequence[str]) -> str:
    """'cage_1..cage_5' for runs of >= 3 consecutive world cages, else a comma list."""
    pos = {c: k for k, c in enumerate(world_order)}
    if any(c not in pos for c in ids):
        return ", ".join(ids)
    out: list[str] = []
    run: list[str] = []
    for c in ids:
        if run and pos[c] == pos[run[-1]] + 1:
            run.append(c)
            continue
        if run:
            out.append(f"{run[0]}..{run[-1]}" if len(run) >= 3 else ", ".join(run))
        run = [c]
    if run:
        out.append(f"{run[0]}..{run[-1]}" if len(run) >= 3 else ", ".join(run))
    return ", ".join(out)


# =============================================================================== API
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
    norm = _normalise(instruction)
    tokens = tokenize(instruction)
    items = _tag(_Chunker(tokens, norm).run())
    reader = _Reader(scenario, norm)
    reader.read(items)
    b = reader.b
    sc = scenario
    # cages to inspect
    excluded = set(b.global_excluded)
    if b.global_cages is None or b.global_rest:
        base = list(sc.cage_ids)
    else:
        base = [c for c in sc.cage_ids if c in b.global_cages]
    cages = tuple(c for c in base if c not in excluded)
    pend = list(b.assignments.values())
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
    # resolve "the rest"
    rest = [p for p in b.assignments.values() if p.rest]
    if len(rest) > 1:
        raise IntentError(f"'the rest' is given to {len(rest)} ROVs "
                          f"({', '.join(p.rov for p in rest)}); give it to one")
    for p in rest:
        taken = {c for q in b.assignments.values() if q is not p for c in q.cages}
        p.cages = [c for c in cages if c not in taken and c not in p.except_cages]
        if not p.cages:
            raise IntentError(f"'{p.clause}': no cages are left for {p.rov}")
        p.ordered = p.ordered and len(p.cages) > 1
    # users named for the whole mission make the others idle
    idle = list(b.idle)
    if b.used:
        for r in sc.rov_ids:
            if r not in b.used and r not in idle and r not in b.assignments:
                idle.append(r)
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
        text=instruction,
    )
    if not intent.cages:
        raise IntentError("the instruction leaves no cage to inspect")
    problems = intent.problems(sc)
    if problems:
        raise IntentError(f"the instruction contradicts itself or the world: {problems[0]}"
                          + (f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""))
    notes = list(b.notes)
    seen: set[str] = set()
    for rov_id, where in b.check_capable:
        if rov_id in seen:
            continue
        seen.add(rov_id)
        rov = sc.rov_by_id[rov_id]
        if not _capable(rov):
            failed = ", ".join(map(str, rov.failed_thrusters))
            lost = ", ".join(lost_dofs(rov.K, rov.health_factors)) or "4-DOF control"
            raise IntentError(f"'{where}': {rov_id} cannot inspect - with thrusters {failed} "
                              f"failed it loses {lost}, so it must dock at once "
                              "(RULES.md §3.6)")
    for r, cap in intent.battery_cap.items():
        need = sc.rules.min_battery + sc.rules.inspection_cost
        if cap < need and any(intent.may_inspect(sc, r, c) for c in intent.cages):
            notes.append(f"{r}: with the {cap:g} % cap it must recharge before any inspection "
                         f"(one needs {need:g} %).")
    return InterpretResult(intent=intent, notes=tuple(dict.fromkeys(notes)))


def interpret(instruction: str, scenario: Scenario) -> MissionIntent:
    """Interpret an operator instruction on a world (see the module docstring for the grammar).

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
    parts = [f"Inspect {_compact(intent.cages, world) or 'no cages'}"]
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
