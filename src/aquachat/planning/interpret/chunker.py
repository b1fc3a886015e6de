"""Pass 2 of the interpreter: the chunker (tokens -> references and plain words).

Noun phrases become references -- cages (``cage 1``, ``Cage1``, ``cage_1``, ``cage one``,
``cages 1-3``, ``cages 1 to 3``, ``cages 1, 2 and 3``, ``cage 1 then cage 3``, ``all cages``,
``all five cages``, ``all fish nets``, ``the nets``, ``deep cages``, ``the rest``, ``the remaining
(cages)``, ``the others``), ROVs (``ROV1``, ``ROV 1``, ``rov-1``, ``ROV1 and ROV2``, ``both ROVs``,
``each ROV``, ``any ROV``, pronouns ``it``/``its``/``they``), docking stations (``docking station
2``, ``station 2``, ``the station``), thrusters (``thruster 5``) and quantities (``50%``, ``50
percent``, ``1 m``). One left-to-right pass with bounded look-ahead; ids are not resolved against
the world here (the reader does that). The nouns and number words are in
:mod:`aquachat.planning.interpret.lexicon`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Literal

from aquachat.planning.interpret.lexer import Token
from aquachat.planning.interpret.lexicon import (
    CAGE_NOUNS_PLURAL,
    CAGE_NOUNS_SINGULAR,
    ID_MARKS,
    NUMBER_WORDS,
    PRONOUNS,
    QUANTITY_UNITS,
    RANGE_WORDS,
    ROV_NOUNS_PLURAL,
    ROV_NOUNS_SINGULAR,
)

__all__ = [
    "MAX_ID_DIGITS",
    "CageRef",
    "Chunk",
    "Chunker",
    "Quantity",
    "Reference",
    "RovRef",
    "StationRef",
    "ThrusterRef",
]

#: an integer with more digits is not read as an id (and one 3 digits longer not as a quantity)
MAX_ID_DIGITS: int = 9


@dataclass(frozen=True)
class CageRef:
    """A reference to cages, not yet resolved against the world.

    Attributes
    ----------
    kind : {"ids", "all", "rest", "deep", "shallow"}
        Numbered cages, all cages, "the rest" (resolved after all clauses), or the deep /
        shallow cages (net bottom deeper / not deeper than ``DEEP_NET_DEPTH_M``).
    numbers : tuple of int
        The cage numbers of an ``"ids"`` reference, in the order written.
    ordered : bool
        Whether "then" / "followed by" joined the numbers.
    count : int or None
        A count that must match the world ("all five cages").
    text : str
        The normalised text of the reference.
    disjunctive : bool
        Whether "or" joined the numbers ("cage 1 or cage 2": a choice, refused).
    """

    kind: Literal["ids", "all", "rest", "deep", "shallow"]
    numbers: tuple[int, ...] = ()
    ordered: bool = False
    count: int | None = None
    text: str = ""
    disjunctive: bool = False


@dataclass(frozen=True)
class RovRef:
    """A reference to ROVs, not yet resolved against the world.

    Attributes
    ----------
    kind : {"ids", "all", "any", "pronoun"}
        Numbered ROVs, all ROVs ("both ROVs", "each ROV"), any ROV, or a pronoun (the ROVs
        named last).
    numbers : tuple of int
        The ROV numbers of an ``"ids"`` reference.
    text : str
        The normalised text of the reference.
    both : bool
        Whether it said "both" (the world must have two ROVs).
    count : int or None
        A count that must match the world ("all three ROVs").
    """

    kind: Literal["ids", "all", "any", "pronoun"]
    numbers: tuple[int, ...] = ()
    text: str = ""
    both: bool = False
    count: int | None = None


@dataclass(frozen=True)
class StationRef:
    """A docking station ("docking station 2": ``number`` 2; "the station": None)."""

    number: int | None
    text: str = ""


@dataclass(frozen=True)
class ThrusterRef:
    """Thrusters by number ("thrusters 5 and 6")."""

    numbers: tuple[int, ...]
    text: str = ""


@dataclass(frozen=True)
class Quantity:
    """A number with its unit: a percentage (``"%"``) or a length in metres (``"m"``)."""

    value: float
    unit: Literal["%", "m"]
    text: str = ""


#: what a chunk refers to (None for a plain word)
Reference = CageRef | RovRef | StationRef | ThrusterRef | Quantity | None


@dataclass(frozen=True)
class Chunk:
    """One chunk of an instruction: a reference, or a word / fixed phrase with its role.

    Attributes
    ----------
    role : str
        ``"CAGES"``, ``"ROVS"``, ``"STATION"``, ``"THRUSTERS"`` or ``"QTY"`` for references; the
        token kind (``"word"``, ``"num"``, ...) out of the chunker; a lexicon role (``"INSPECT"``,
        ...), ``"SEP"``, ``"END"`` or ``"UNKNOWN"`` out of the tagger.
    text : str
        The normalised text (words joined by one space for tagged phrases).
    payload : Reference
        The reference, or None.
    start, end : int
        Character span in the normalised text.
    """

    role: str
    text: str
    payload: Reference = None
    start: int = 0
    end: int = 0


class Chunker:
    """Turns tokens into references and plain words (one left-to-right pass, bounded look-ahead)."""

    def __init__(self, tokens: Sequence[Token], norm: str) -> None:
        self.tokens = tokens
        self.n_tokens = len(tokens)
        self.norm = norm
        self.disjunction = False  # set when the last id list used "or"

    def text(self, i: int) -> str:
        """Text of token i ("" past the end)."""
        return self.tokens[i].text if i < self.n_tokens else ""

    def number(self, i: int) -> int | None:
        """Integer id at token i (digits or a number word)."""
        if i >= self.n_tokens:
            return None
        tok = self.tokens[i]
        if tok.kind == "num":
            if "." in tok.text or len(tok.text) > MAX_ID_DIGITS:
                return None
            return int(tok.text)
        return NUMBER_WORDS.get(tok.text)

    def id_after_noun(self, i: int) -> tuple[int, int] | None:
        """An id right after a singular noun at i-1 ("cage 1", "rov-1", "cage #1")."""
        j = i
        if self.text(j) in ID_MARKS and self.number(j + 1) is not None:
            if self.text(j) == "no" and self.text(j + 1) in NUMBER_WORDS:
                return None  # "no one"
            j += 1
            if self.text(j) == ".":
                j += 1
        v = self.number(j)
        if v is None or (self.tokens[j].kind == "word" and self.text(j) == "one" and j == i
                         and self.text(j - 1) in ROV_NOUNS_SINGULAR):
            return None if v is None else (v, j + 1)
        return v, j + 1

    def id_list(self, i: int, nouns: frozenset[str]) -> tuple[list[int], bool, int] | None:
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
            if self.text(j) in RANGE_WORDS:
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
            if cand is not None and self.text(cand[1]) in QUANTITY_UNITS:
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

    def run(self) -> list[Chunk]:
        """Chunks left to right: references (role CAGES, ROVS, ...) and plain tokens (their kind).
        """
        out: list[Chunk] = []
        i = 0
        while i < self.n_tokens:
            got = (self.cage(i) or self.rov(i) or self.station(i) or self.thruster(i)
                   or self.quantity(i))
            if got is not None:
                item, j = got
                out.append(replace(item, start=self.tokens[i].pos, end=self.tokens[j - 1].end))
                i = j
                continue
            tok = self.tokens[i]
            out.append(Chunk(tok.kind, tok.text, None, tok.pos, tok.end))
            i += 1
        return out

    def span(self, i: int, j: int) -> str:
        """The normalised text of tokens i..j-1."""
        if j <= i:
            return ""
        return self.norm[self.tokens[i].pos:self.tokens[min(j, self.n_tokens) - 1].end]

    # ------------------------------------------------------------------ cages
    def cage(self, i: int) -> tuple[Chunk, int] | None:
        """A cage reference starting at token i, and the index after it."""
        return (self.numbered_cages(i) or self.collective_cages(i) or self.everything(i)
                or self.remaining_cages(i))

    def numbered_cages(self, i: int) -> tuple[Chunk, int] | None:
        """"cage 1", "cages 1-3", "cage 1, cage 3 and cage 5", "fish net 2"."""
        w = self.text(i)
        if w in CAGE_NOUNS_SINGULAR or w in CAGE_NOUNS_PLURAL - {"ones"}:
            got = self.id_list(i + 1, CAGE_NOUNS_SINGULAR | CAGE_NOUNS_PLURAL)
            if got is not None:
                nums, ordered, j = got
                ref = CageRef("ids", tuple(nums), ordered, text=self.span(i, j),
                              disjunctive=self.disjunction)
                return Chunk("CAGES", ref.text, ref), j
        if w == "fish" and self.text(i + 1) in ("net", "nets", "pens", "pen", "cage", "cages"):
            got = self.cage(i + 1)
            if got is not None:
                return got
        return None

    def collective_cages(self, i: int) -> tuple[Chunk, int] | None:
        """[all|the|every|each] [count] [remaining|other|deep|shallow] [fish] cages."""
        j = i
        det: list[str] = []
        while self.text(j) in ("all", "the", "every", "each", "of", "both") and j - i < 4:
            det.append(self.text(j))
            j += 1
        count = None
        c = self.number(j)
        if c is not None and (det or self.text(j + 1) in CAGE_NOUNS_PLURAL):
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
        plural = noun in CAGE_NOUNS_PLURAL and (noun != "ones" or adj is not None)
        singular_all = noun in CAGE_NOUNS_SINGULAR and any(d in ("every", "each") for d in det)
        if plural or singular_all:
            j += 1
            if self.text(j) == "of" and self.text(j + 1) == "them":
                j += 2
            kind: Literal["all", "rest", "deep", "shallow"] = "all"
            if adj in ("remaining", "other", "rest"):
                kind = "rest"
            elif adj in ("deep", "shallow"):
                kind = adj  # type: ignore[assignment]
            ref = CageRef(kind, count=count, text=self.span(i, j))
            return Chunk("CAGES", ref.text, ref), j
        return None

    def everything(self, i: int) -> tuple[Chunk, int] | None:
        """"everything", "all of them", "everything else"."""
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
                ref = CageRef(kind2, text=self.span(i, j))
                return Chunk("CAGES", ref.text, ref), j
        return None

    def remaining_cages(self, i: int) -> tuple[Chunk, int] | None:
        """"the rest (of the cages|of them)", "the remaining", "the others", "the remainder"."""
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
                elif self.text(j + 2) in CAGE_NOUNS_PLURAL:
                    j += 3
            ref = CageRef("rest", text=self.span(i, j))
            return Chunk("CAGES", ref.text, ref), j
        return None

    # ------------------------------------------------------------------ ROVs
    def rov(self, i: int) -> tuple[Chunk, int] | None:
        """"ROV1", "ROV1 and ROV2", "both ROVs", "each ROV", "any ROV", a pronoun."""
        w = self.text(i)
        if w in ROV_NOUNS_SINGULAR or w in ROV_NOUNS_PLURAL:
            got = self.id_list(i + 1, ROV_NOUNS_SINGULAR | ROV_NOUNS_PLURAL)
            if got is not None:
                nums, _ordered, j = got
                ref = RovRef("ids", tuple(nums), self.span(i, j))
                return Chunk("ROVS", ref.text, ref), j
        if w in PRONOUNS:
            ref = RovRef("pronoun", text=w)
            return Chunk("ROVS", w, ref), i + 1
        j = i
        det: list[str] = []
        while self.text(j) in ("all", "the", "each", "every", "both", "of", "either", "any",
                               "an", "a", "one") and j - i < 4:
            det.append(self.text(j))
            j += 1
        count = None
        c = self.number(j)
        if c is not None and det and self.text(j + 1) in ROV_NOUNS_PLURAL:
            count = c
            j += 1
        noun = self.text(j)
        if not det or (noun not in ROV_NOUNS_SINGULAR and noun not in ROV_NOUNS_PLURAL):
            return None
        j += 1
        if any(d in ("either", "any") for d in det) or det in (["an"], ["a"], ["one", "of", "the"]):
            kind: Literal["all", "any"] = "any"
        elif noun in ROV_NOUNS_SINGULAR and not any(d in ("each", "every") for d in det):
            return None  # "the ROV": which one?
        else:
            kind = "all"
        ref = RovRef(kind, text=self.span(i, j), both="both" in det, count=count)
        return Chunk("ROVS", ref.text, ref), j

    # ------------------------------------------------------------------ stations
    def station(self, i: int) -> tuple[Chunk, int] | None:
        """"docking station 2", "station 2", "the station", "dock 2"."""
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
            ref = StationRef(v, self.span(i, k))
            return Chunk("STATION", ref.text, ref), k
        ref = StationRef(None, self.span(i, j))
        return Chunk("STATION", ref.text, ref), j

    # ------------------------------------------------------------------ thrusters
    def thruster(self, i: int) -> tuple[Chunk, int] | None:
        """"thruster 5", "thrusters 5 and 6", "motor 1"."""
        if self.text(i) not in ("thruster", "thrusters", "motor", "motors"):
            return None
        got = self.id_list(i + 1, {"thruster", "thrusters", "motor", "motors"})
        if got is None:
            return None
        nums, _o, j = got
        ref = ThrusterRef(tuple(nums), self.span(i, j))
        return Chunk("THRUSTERS", ref.text, ref), j

    # ------------------------------------------------------------------ quantities
    def quantity(self, i: int) -> tuple[Chunk, int] | None:
        """"50%", "50 percent", "50 per cent", "1 m"."""
        tok = self.tokens[i]
        if tok.kind == "num":
            if len(tok.text) > MAX_ID_DIGITS + 3:
                return None
            value = float(tok.text)
        elif tok.text in NUMBER_WORDS:
            value = float(NUMBER_WORDS[tok.text])
        else:
            return None
        u = self.text(i + 1)
        if u in ("%", "percent", "pct"):
            ref = Quantity(value, "%", self.span(i, i + 2))
            return Chunk("QTY", ref.text, ref), i + 2
        if u == "per" and self.text(i + 2) == "cent":
            ref = Quantity(value, "%", self.span(i, i + 3))
            return Chunk("QTY", ref.text, ref), i + 3
        if u in ("m", "meter", "meters", "metre", "metres"):
            ref = Quantity(value, "m", self.span(i, i + 2))
            return Chunk("QTY", ref.text, ref), i + 2
        return None

