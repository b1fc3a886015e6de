"""What the clause handlers share while one instruction is read.

A :class:`ReadingContext` holds the world, the :class:`IntentBuilder` being filled, the ROVs named
last (what a pronoun refers to) and the previous clause's :class:`ContinuationFlags`, and resolves
references against the world (refusing names the world lacks).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from aquachat.planning.intent import IntentError
from aquachat.planning.interpret.builder import IntentBuilder
from aquachat.planning.interpret.chunker import CageRef, Chunk, RovRef, StationRef, ThrusterRef
from aquachat.planning.interpret.ranking import first_cages, last_cages, nearest_cages
from aquachat.world.models import Scenario

__all__ = [
    "DEEP_NET_DEPTH_M",
    "ContinuationFlags",
    "ReadingContext",
    "compact_cage_list",
]

#: A net is *deep* when its bottom lies deeper than this (m below the surface): the default net
#: bottom is z = -5, so every default net is shallow and W4's -10 m nets are deep.
DEEP_NET_DEPTH_M: float = 5.0


class ContinuationFlags(NamedTuple):
    """What a clause passes to the next clause of its sentence (an elliptical continuation).

    Attributes
    ----------
    negated : bool
        The clause was negative ("ROV2 must not inspect cage 1, nor cage 2").
    modal : bool
        It had a requirement modal ("must", "should").
    permit : bool
        It had a permission ("may", "can").
    imperative : bool
        It was an imperative without an ROV subject ("Inspect cage 1, cage 2").
    verb_continues : bool
        It had a subject under a modal or "to", so a bare verb next continues that subject
        ("ROV1 should inspect cage 1, then dock, then inspect cage 3").
    """

    negated: bool = False
    modal: bool = False
    permit: bool = False
    imperative: bool = False
    verb_continues: bool = False


def compact_cage_list(ids: Sequence[str], world_order: Sequence[str]) -> str:
    """'cage_1..cage_5' for runs of >= 3 consecutive world cages, else a comma list.

    Parameters
    ----------
    ids : sequence of str
        Cage ids.
    world_order : sequence of str
        The world's cage ids, in order.

    Returns
    -------
    str
        E.g. ``"cage_1..cage_3, cage_5"``.
    """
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


class ReadingContext:
    """The state shared by the clause handlers of one instruction.

    Parameters
    ----------
    scenario : Scenario
        The world the references resolve against.
    norm : str
        The normalised instruction (clause texts are spans of it).

    Attributes
    ----------
    scenario : Scenario
        The world.
    norm : str
        The normalised instruction.
    builder : IntentBuilder
        The intent under construction.
    last_rovs : tuple of str
        The ROVs named last (what "it" / "they" refer to).
    last_flags : ContinuationFlags
        The previous clause's flags in this sentence (reset per sentence).
    """

    def __init__(self, scenario: Scenario, norm: str) -> None:
        self.scenario = scenario
        self.norm = norm
        self.builder = IntentBuilder(scenario)
        self.last_rovs: tuple[str, ...] = ()
        self.last_flags = ContinuationFlags()
        #: the ROVs of the clause being read ("the two nearest cages" are nearest to them)
        self.clause_rovs: tuple[str, ...] = ()

    def rovs_of(self, ref: RovRef) -> tuple[str, ...]:
        """ROV ids of a reference (a pronoun: the ROVs named last); they become the last named.

        Raises
        ------
        IntentError
            An ROV the world lacks, a pronoun with nothing before it, a count or "both" that
            does not match the world.
        """
        ids = self.scenario.rov_ids
        if ref.kind == "ids":
            out = []
            for n in ref.numbers:
                rid = f"ROV{n}"
                if rid not in self.scenario.rov_by_id:
                    raise IntentError(f"'{ref.text}' names {rid}, but the world has no {rid} "
                                      f"(ROVs: {', '.join(ids)})")
                if rid not in out:
                    out.append(rid)
            res = tuple(out)
        elif ref.kind == "pronoun":
            if not self.last_rovs:
                raise IntentError(f"'{ref.text}' refers to no ROV named before it")
            return self.last_rovs
        elif ref.kind == "partner":
            others = tuple(r for r in ids if r not in self.last_rovs)
            if len(self.last_rovs) != 1 or len(others) != 1:
                named = ", ".join(self.last_rovs) or "no ROV"
                raise IntentError(
                    f"'{ref.text}' is ambiguous: after {named} it could be "
                    f"{' or '.join(others) or 'no ROV'} (the world has {len(ids)} ROVs: "
                    f"{', '.join(ids)}); name the ROV")
            res = others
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

    def cages_of(self, ref: CageRef) -> tuple[str, ...]:
        """Cage ids of a reference ('rest' resolves later: empty here).

        Raises
        ------
        IntentError
            A cage the world lacks, or a count that does not match the world.
        """
        sc = self.scenario
        if ref.kind == "ids":
            out = []
            for n in ref.numbers:
                cid = f"cage_{n}"
                if cid not in sc.cage_by_id:
                    raise IntentError(f"'{ref.text}' names {cid}, but the world has no {cid} "
                                      f"(cages: {compact_cage_list(sc.cage_ids, sc.cage_ids)})")
                if cid not in out:
                    out.append(cid)
            return tuple(out)
        if ref.kind == "all":
            if ref.count is not None and ref.count != len(sc.cage_ids):
                raise IntentError(f"'{ref.text}' but the world has {len(sc.cage_ids)} cages "
                                  f"({compact_cage_list(sc.cage_ids, sc.cage_ids)})")
            return sc.cage_ids
        if ref.kind in ("first", "last", "nearest"):
            return self.ranked_cages(ref)
        if ref.kind in ("deep", "shallow"):
            deep = ref.kind == "deep"
            out = tuple(c.id for c in sc.cages if (c.depth > DEEP_NET_DEPTH_M + 1e-9) == deep)
            if ref.count is not None and ref.count != len(out):
                raise IntentError(f"'{ref.text}' but the world has {len(out)} {ref.kind} "
                                  f"cages ({', '.join(out) or 'none'})")
            return out
        return ()

    def ranked_cages(self, ref: CageRef) -> tuple[str, ...]:
        """Cages by rank: the first / last by number, or the nearest to an ROV or station.

        Raises
        ------
        IntentError
            No count ("the nearest cages"), no anchor to measure from, an anchor that is not
            one ROV or one station, a count the world cannot give, a tie at the cut.
        """
        sc = self.scenario
        if ref.count is None:
            raise IntentError(f"'{ref.text}' does not say how many cages; say e.g. 'the two "
                              "nearest cages'")
        if ref.kind == "first":
            return first_cages(ref.count, sc, ref.text)
        if ref.kind == "last":
            return last_cages(ref.count, sc, ref.text)
        name, xy = self._anchor(ref)
        return nearest_cages(ref.count, name, xy, sc, ref.text)

    def _anchor(self, ref: CageRef) -> tuple[str, tuple[float, float]]:
        """The id and horizontal position (m) "nearest" is measured from."""
        sc = self.scenario
        kind, number = ref.anchor if ref.anchor is not None else ("clause", None)
        if kind == "station":
            if number is None:
                if len(sc.docking_stations) != 1:
                    raise IntentError(
                        f"'{ref.text}' is ambiguous: which docking station? (the world has "
                        f"{', '.join(sc.station_ids)})")
                st = sc.docking_stations[0]
            else:
                sid = f"docking_station_{number}"
                if sid not in sc.station_by_id:
                    raise IntentError(f"'{ref.text}' names {sid}, but the world has no {sid} "
                                      f"(stations: {', '.join(sc.station_ids)})")
                st = sc.station_by_id[sid]
            return st.id, (st.x, st.y)
        if kind == "rov":
            rid = f"ROV{number}"
            if rid not in sc.rov_by_id:
                raise IntentError(f"'{ref.text}' names {rid}, but the world has no {rid} "
                                  f"(ROVs: {', '.join(sc.rov_ids)})")
            rovs: tuple[str, ...] = (rid,)
        else:
            rovs = self.last_rovs if kind == "pronoun" else self.clause_rovs
        if len(rovs) != 1:
            raise IntentError(f"'{ref.text}': nearest to what? name one ROV or docking station "
                              "(e.g. 'the two cages nearest to ROV1')")
        pos = sc.rov_by_id[rovs[0]].position
        return rovs[0], (pos[0], pos[1])

    def station_check(self, ref: StationRef) -> None:
        """Refuse a docking station the world lacks."""
        if ref.number is not None:
            sid = f"docking_station_{ref.number}"
            if sid not in self.scenario.station_by_id:
                raise IntentError(f"'{ref.text}' names {sid}, but the world has no {sid} "
                                  f"(stations: {', '.join(self.scenario.station_ids)})")

    def check_names(self, items: Sequence[Chunk]) -> None:
        """Refuse any cage, ROV, station or thruster the world lacks (``last_rovs`` unchanged)."""
        for it in items:
            p = it.payload
            if isinstance(p, CageRef):
                if p.kind == "nearest" and (p.anchor is None or p.anchor[0] == "pronoun"):
                    continue  # measured from the clause's ROV: resolved when it is read
                self.cages_of(p)
            elif isinstance(p, RovRef) and p.kind not in ("pronoun", "partner"):
                saved = self.last_rovs
                self.rovs_of(p)
                self.last_rovs = saved
            elif isinstance(p, StationRef):
                self.station_check(p)
            elif isinstance(p, ThrusterRef):
                bad = [n for n in p.numbers if not 1 <= n <= 6]
                if bad:
                    raise IntentError(f"'{p.text}': thrusters are numbered 1-6, not {bad[0]}")
