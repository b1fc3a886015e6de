"""Pass 3 of the interpreter: the tagger (chunks -> chunks with roles).

Every plain word or fixed phrase gets a role from the closed lexicon
(:data:`aquachat.planning.interpret.lexicon.LEXICON`: verb, negation, modal, "only", order word,
battery word, ...), longest phrase first. A word outside the lexicon is never dropped: it is
tagged ``UNKNOWN`` and the reader refuses the instruction, naming it. Greetings and politeness
("please", "could you") are in the lexicon as fillers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from aquachat.planning.interpret.chunker import Chunk
from aquachat.planning.interpret.lexicon import (
    CLAUSE_SPLIT_PHRASES,
    LEXICON,
    LONGEST_PHRASE_WORDS,
    THEN_PHRASES,
)

__all__ = ["tag"]


def tag(chunks: Sequence[Chunk]) -> list[Chunk]:
    """Give each plain word (or fixed phrase, longest match first) its lexicon role.

    Parameters
    ----------
    chunks : sequence of Chunk
        The chunker's output.

    Returns
    -------
    list of Chunk
        References keep their role; punctuation becomes ``END`` (``. ; ! ?``) or ``SEP``; clause
        splitters ``CONJ`` or ``THEN``; numbers, ``%`` and words outside the lexicon ``UNKNOWN``.
    """
    out: list[Chunk] = []
    i, n = 0, len(chunks)
    while i < n:
        it = chunks[i]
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
        while j < n and j - i < LONGEST_PHRASE_WORDS and chunks[j].role == "word":
            words.append(chunks[j].text)
            j += 1
        for k in range(len(words), 0, -1):
            key = tuple(words[:k])
            role = LEXICON.get(key)
            if role is not None:
                if key in CLAUSE_SPLIT_PHRASES:
                    role = "THEN" if key in THEN_PHRASES else "CONJ"
                out.append(Chunk(role, " ".join(key), None, chunks[i].start,
                                 chunks[i + k - 1].end))
                i += k
                break
        else:
            out.append(replace(chunks[i], role="UNKNOWN"))
            i += 1
    return out
