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
    kind : {"ids", "all", "rest", "deep", "shallow", "first", "last", "nearest"}
        Numbered cages, all cages, "the rest" (resolved after all clauses), the deep /
        shallow cages (net bottom deeper / not deeper than ``DEEP_NET_DEPTH_M``), or cages
        picked by rank: the ``count`` lowest / highest numbered, or nearest to ``anchor``.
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
    anchor : tuple or None
        What "nearest" is measured from: ``("rov", n)``, ``("station", n)`` (n None: "the
        station"), ``("pronoun", None)`` ("nearest to it"), or None (the clause's ROV).
    """

    kind: Literal["ids", "all", "rest", "deep", "shallow", "first", "last", "nearest"]
    numbers: tuple[int, ...] = ()
    ordered: bool = False
    count: int | None = None
    text: str = ""
    disjunctive: bool = False
    anchor: tuple[str, int | None] | None = None


@dataclass(frozen=True)
class RovRef:
    """A reference to ROVs, not yet resolved against the world.

    Attributes
    ----------
    kind : {"ids", "all", "any", "pronoun", "partner"}
        Numbered ROVs, all ROVs ("both ROVs", "each ROV"), any ROV, a pronoun (the ROVs
        named last), or "its partner" / "the other ROV" (the one ROV not named last).
    numbers : tuple of int
        The ROV numbers of an ``"ids"`` reference.
    text : str
        The normalised text of the reference.
    both : bool
        Whether it said "both" (the world must have two ROVs).
    count : int or None
        A count that must match the world ("all three ROVs").
    """

    kind: Literal["ids", "all", "any", "pronoun", "partner"]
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


#: the words a reference can start with (any other word is a plain word: the fast path)
_REFERENCE_STARTS: frozenset[str] = frozenset(
    CAGE_NOUNS_SINGULAR | CAGE_NOUNS_PLURAL | ROV_NOUNS_SINGULAR | ROV_NOUNS_PLURAL | PRONOUNS
    | frozenset(NUMBER_WORDS)
    | {"fish", "the", "all", "every", "each", "both", "any", "of", "first", "last", "nearest",
       "closest", "everything", "anything", "remaining", "rest", "remainder", "others",
       "other", "its", "their", "his", "her", "either", "an", "a", "free", "docking",
       "charging", "station", "stations", "base", "dock", "thruster", "thrusters", "motor",
       "motors", "deep", "shallow"})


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
        if w in ("then", "before"):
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
            tok = self.tokens[i]
            if tok.kind != "num" and tok.text not in _REFERENCE_STARTS:
                out.append(Chunk(tok.kind, tok.text, None, tok.pos, tok.end))  # a plain word
                i += 1
                continue
            got = (self.cage(i) or self.rov(i) or self.station(i) or self.thruster(i)
                   or self.quantity(i) or self.excepted_numbers(i, out))
            if got is not None:
                item, j = got
                out.append(replace(item, start=self.tokens[i].pos, end=self.tokens[j - 1].end))
                i = j
                continue
            tok = self.tokens[i]
            out.append(Chunk(tok.kind, tok.text, None, tok.pos, tok.end))
            i += 1
        return out

    def excepted_numbers(self, i: int, before: Sequence[Chunk]) -> tuple[Chunk, int] | None:
        """Bare numbers after "except" / "but not" once cages were named ("cages 1-7 but not
        4", "cages 1 to 9 except 5"): cage ids."""
        if self.tokens[i].kind != "num" or self.text(i - 1) not in ("except", "not") or i == 0:
            return None
        if not any(c.role == "CAGES" for c in before):
            return None
        got = self.id_list(i, CAGE_NOUNS_SINGULAR | CAGE_NOUNS_PLURAL)
        if got is None:
            return None
        nums, ordered, j = got
        ref = CageRef("ids", tuple(nums), ordered, text=self.span(i, j),
                      disjunctive=self.disjunction)
        return Chunk("CAGES", ref.text, ref), j

    def span(self, i: int, j: int) -> str:
        """The normalised text of tokens i..j-1."""
        if j <= i:
            return ""
        return self.norm[self.tokens[i].pos:self.tokens[min(j, self.n_tokens) - 1].end]

    # ------------------------------------------------------------------ cages
    def cage(self, i: int) -> tuple[Chunk, int] | None:
        """A cage reference starting at token i, and the index after it."""
        return (self.numbered_cages(i) or self.ranked_cages(i) or self.collective_cages(i)
                or self.everything(i) or self.remaining_cages(i))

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
        if self.text(i) == "of":
            return None  # "take care of cages 2, 3": the phrase's "of", not a determiner
        j = i
        det: list[str] = []
        while self.text(j) in ("all", "the", "every", "each", "of", "both", "any") and j - i < 4:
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
        singular_all = noun in CAGE_NOUNS_SINGULAR and any(d in ("every", "each", "any")
                                                             for d in det)
        singular_depth = (noun in CAGE_NOUNS_SINGULAR and adj in ("deep", "shallow")
                          and det == ["the"])  # "the deep cage": the world's one deep cage
        if singular_depth:
            count = 1
        if plural or singular_all or singular_depth:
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
        if self.text(i) in ("everything", "all", "anything"):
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
            count = self.number(j) if self.text(j - 1) == "remaining" else None
            if count is not None:
                j += 1
                if self.text(j) in CAGE_NOUNS_PLURAL or self.text(j) in CAGE_NOUNS_SINGULAR:
                    j += 1
            if self.text(j) == "ones":
                j += 1
            if self.text(j) == "of" and self.text(j + 1) in ("the", "them"):
                if self.text(j + 1) == "them":
                    j += 2
                elif self.text(j + 2) in CAGE_NOUNS_PLURAL:
                    j += 3
            ref = CageRef("rest", count=count, text=self.span(i, j))
            return Chunk("CAGES", ref.text, ref), j
        return None

    def ranked_cages(self, i: int) -> tuple[Chunk, int] | None:
        """Cages picked by rank: "the first three cages", "the last two pens", "the two
        nearest cages (to ROV1)", "the nearest cage", "the three cages closest to docking
        station 2", "the nearest two to it". ``count`` None: the number was not said."""
        nouns = CAGE_NOUNS_SINGULAR | (CAGE_NOUNS_PLURAL - {"ones"})
        the = self.text(i) == "the"
        j = i + 1 if the else i
        count = self.number(j)
        if count is not None and self.tokens[j].kind == "word" and not the:
            count = None if self.text(j) == "one" else count
        if count is not None:
            j += 1
        rank = self.text(j)
        if rank in ("first", "last", "nearest", "closest"):
            j += 1
            if count is None and self.number(j) is not None and self.text(j + 1) != "-":
                count = self.number(j)  # "the nearest two cages"
                j += 1
            noun = self.text(j)
            if noun in nouns:
                if self.number(j + 1) is not None:
                    return None  # "first cage 3": an order word before a numbered cage
                count = 1 if count is None and noun in CAGE_NOUNS_SINGULAR else count
                j += 1
            elif count is None:
                return None  # "first" alone is an order word; "the nearest station" a station
            if rank in ("first", "last"):
                if not (the or count is not None) or count is None:
                    return None
                ref = CageRef(rank, count=count, text=self.span(i, j))  # type: ignore[arg-type]
                return Chunk("CAGES", ref.text, ref), j
            return self._nearest_anchor(i, j, count)
        noun = self.text(j)
        if noun in nouns and self.text(j + 1) in ("nearest", "closest") and (
                the or count is not None):
            # "the two cages nearest to ROV1", "the cage closest to docking station 2"
            count = 1 if count is None and noun in CAGE_NOUNS_SINGULAR else count
            return self._nearest_anchor(i, j + 2, count)
        return None

    def _nearest_anchor(self, i: int, k: int, count: int | None) -> tuple[Chunk, int]:
        """The optional anchor after "nearest" at token k: "to ROV1", "to it", "docking
        station 2"."""
        j = k + 1 if self.text(k) in ("to", "from") else k
        anchor: tuple[str, int | None] | None = None
        end = k
        if self.text(j) in PRONOUNS:
            anchor, end = ("pronoun", None), j + 1
        elif self.text(j) in ROV_NOUNS_SINGULAR:
            got = self.id_after_noun(j + 1)
            if got is not None:
                anchor, end = ("rov", got[0]), got[1]
        else:
            st = self.station(j)
            if st is not None:
                chunk, end = st
                assert isinstance(chunk.payload, StationRef)
                anchor = ("station", chunk.payload.number)
        ref = CageRef("nearest", count=count, text=self.span(i, end), anchor=anchor)
        return Chunk("CAGES", ref.text, ref), end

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
        if w in ("its", "their", "the", "his", "her") and self.text(i + 1) == "partner":
            ref = RovRef("partner", text=self.span(i, i + 2))
            return Chunk("ROVS", ref.text, ref), i + 2
        if w == "the" and self.text(i + 1) == "other" and (
                self.text(i + 2) in ROV_NOUNS_SINGULAR or self.text(i + 2) == "one"):
            ref = RovRef("partner", text=self.span(i, i + 3))
            return Chunk("ROVS", ref.text, ref), i + 3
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

