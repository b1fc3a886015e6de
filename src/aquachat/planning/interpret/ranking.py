"""Cages picked by rank: "the first three cages", "the last two", "the two cages nearest to ROV1".

Ranks come from the world: *first* / *last* follow the cage numbers (cage_1, cage_2, ...);
*nearest* / *closest* the horizontal distance (m) from the anchor -- an ROV's start position or a
docking station -- to each cage centre. A tie at the cut ("the two nearest" when the second and
third are equally far) cannot be decided and is refused, naming the tied cages.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

from aquachat.planning.intent import IntentError
from aquachat.world.models import Scenario

__all__ = ["TIE_TOLERANCE_M", "cages_by_number", "first_cages", "last_cages", "nearest_cages"]

#: Two distances closer than this (m) are a tie.
TIE_TOLERANCE_M: float = 0.05

_NUMBER = re.compile(r"(\d+)$")


def cages_by_number(scenario: Scenario) -> tuple[str, ...]:
    """The world's cage ids ordered by their number (``cage_2`` before ``cage_10``)."""

    def key(cid: str) -> tuple[int, str]:
        m = _NUMBER.search(cid)
        return (int(m.group(1)) if m else 1 << 30, cid)

    return tuple(sorted(scenario.cage_ids, key=key))


def _check_count(count: int, scenario: Scenario, text: str) -> None:
    n = len(scenario.cage_ids)
    if count < 1 or count > n:
        raise IntentError(f"'{text}' asks for {count} cages, but the world has {n}")


def first_cages(count: int, scenario: Scenario, text: str) -> tuple[str, ...]:
    """The ``count`` lowest-numbered cages."""
    _check_count(count, scenario, text)
    return cages_by_number(scenario)[:count]


def last_cages(count: int, scenario: Scenario, text: str) -> tuple[str, ...]:
    """The ``count`` highest-numbered cages."""
    _check_count(count, scenario, text)
    return cages_by_number(scenario)[-count:]


def nearest_cages(count: int, anchor: str, xy: Sequence[float], scenario: Scenario,
                  text: str) -> tuple[str, ...]:
    """The ``count`` cages whose centres are nearest (horizontally) to a point, nearest first.

    Parameters
    ----------
    count : int
        How many.
    anchor : str
        What the point is (an ROV or station id), for messages.
    xy : sequence of 2 floats
        The point (m, scenario frame).
    scenario : Scenario
        The world.
    text : str
        The words, for messages.

    Raises
    ------
    IntentError
        A count the world cannot give, or a tie at the cut.
    """
    _check_count(count, scenario, text)
    ranked = sorted((math.hypot(c.x - xy[0], c.y - xy[1]), c.id) for c in scenario.cages)
    if count < len(ranked):
        (d_in, c_in), (d_out, c_out) = ranked[count - 1], ranked[count]
        if d_out - d_in < TIE_TOLERANCE_M:
            raise IntentError(
                f"'{text}' is ambiguous: {c_in} and {c_out} are equally far from {anchor} "
                f"({d_in:.1f} m); did you mean the {count} cages with {c_in}, or with "
                f"{c_out}? Name the cages")
    return tuple(cid for _, cid in ranked[:count])
