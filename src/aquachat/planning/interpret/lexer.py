"""Pass 1 of the interpreter: the lexer (text -> :class:`Token` list, linear time).

Lower-cased words, integers/decimals, ``%`` and punctuation. ``_``, quotes and whitespace
separate and are dropped (``cage_1`` reads as ``cage 1``), ``ROV1``/``Cage1`` split into noun and
number, a possessive ``'s`` is dropped. Typographic quotes and dashes are normalised first
(:func:`normalise`), and every token's ``pos`` is an offset into that normalised text.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

__all__ = ["Token", "normalise", "tokenize"]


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

#: typographic characters read as their ASCII counterparts
_TYPOGRAPHIC_TO_ASCII = str.maketrans({"\u2019": "'", "\u2018": "'", "\u2013": "-",
                                       "\u2014": "-", "\u201c": '"', "\u201d": '"',
                                       "\u00a0": " "})

#: words ending in "'s" that are contractions, not possessives
_S_CONTRACTIONS = ("let's", "what's", "that's")


def normalise(text: str) -> str:
    """Typographic quotes/dashes to ASCII, then lower case (same length as ``text``).

    Parameters
    ----------
    text : str
        The instruction.

    Returns
    -------
    str
        The text that token offsets and clause spans refer to.
    """
    return text.translate(_TYPOGRAPHIC_TO_ASCII).lower()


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
    norm = normalise(text)
    out: list[Token] = []
    for m in _TOKEN_RE.finditer(norm):
        kind = m.lastgroup
        if kind in ("space", "poss"):
            continue
        s = m.group()
        if kind == "word" and s.endswith("'s") and s not in _S_CONTRACTIONS:
            s = s[:-2]
        assert kind is not None
        out.append(Token(kind, s, m.start()))  # type: ignore[arg-type]
    return out
