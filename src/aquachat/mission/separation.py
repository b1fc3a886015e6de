"""ROV-ROV separation: measured every control step, and the station slots that keep it.

Measurement
-----------
Two ROVs are *too close* while the distance between their centres (body origins) is below
``limit`` (:attr:`MissionConfig.min_separation_m`, default :data:`DEFAULT_MIN_SEPARATION_M` =
2 m). The body is modelled, as for the nets (:mod:`aquachat.mission.metrics`), as a sphere of
:data:`~aquachat.mission.metrics.DEFAULT_BODY_RADIUS_M` = 0.23 m (half the BlueROV2's 457 mm
length), so two bodies touch at 0.46 m; the 2 m default is ``2 x 0.23 m`` plus 1.54 m for
tracking errors and the tether. A distance of exactly ``limit`` is allowed; ``limit - 0.001`` is
a violation.

- :func:`pair_distances` (vectorised numpy, any number of ROVs and time samples) and
  :func:`separation_from_positions` (a report from recorded positions) are the pure reference.
- :class:`SeparationMonitor` is what the executor calls each control step: one compiled kernel
  over the state array (NED or scenario frame alike: the frames differ by an axis swap and a
  sign, distances do not change), a few hundred nanoseconds for 2-4 ROVs. It keeps the smallest
  distance seen (time and pair) and the *episodes* (a pair from the first step below ``limit``
  to the first step at or above it again, or the end of the run) as a :class:`SeparationReport`.

Deconfliction
-------------
A :class:`Reservation` is where an ROV's reference will be over time (its current trajectory
sampled every ``dt``; after its end, its end point). :func:`first_conflict` finds the first time
a candidate trajectory comes closer to any reservation than a threshold (vectorised over time and
ROVs); the executor (:mod:`aquachat.mission.sequencing`) waits, re-routes or picks another slot.

Station slots
-------------
:func:`station_slots` places the parking points (*slots*) of a docking station: slot 0 is the
station's own point (the charger), then rings of radius ``k x spacing`` (``k`` = 1, 2, ...) with
as many points as keep neighbours ``spacing`` apart; a slot outside the workspace or closer to a
net than ``clearance`` is dropped. Past the slot rings, :func:`station_slots` also gives the
*holding points* where an ROV waits when every slot is taken (one more ring).
:class:`SlotBook` hands them out: the free slot nearest to the arriving ROV, held while the ROV
is docked, recharging or parked, released when it leaves; a full station answers with a free
holding point (queueing, first come first served).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from aquachat.mission.metrics import DEFAULT_BODY_RADIUS_M

__all__ = [
    "DEFAULT_MIN_SEPARATION_M",
    "Conflict",
    "Reservation",
    "SeparationEpisode",
    "SeparationMonitor",
    "SeparationReport",
    "SlotBook",
    "StationSlots",
    "first_conflict",
    "pair_distances",
    "pair_indices",
    "separation_from_positions",
    "station_slots",
]

DEFAULT_MIN_SEPARATION_M: float = 2.0
"""Default least centre-to-centre distance of two ROVs, m: at least twice the body radius
(:data:`~aquachat.mission.metrics.DEFAULT_BODY_RADIUS_M`, 0.23 m) plus a margin."""

assert DEFAULT_MIN_SEPARATION_M >= 2.0 * DEFAULT_BODY_RADIUS_M


# ------------------------------------------------------------------------- measurement
def pair_indices(n: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Index arrays ``(a, b)`` of the ``n (n - 1) / 2`` unordered pairs ``a < b``, in the order
    (0, 1), (0, 2), ..., (1, 2), ..."""
    a, b = np.triu_indices(int(n), 1)
    return a.astype(np.int64), b.astype(np.int64)


def pair_distances(positions: ArrayLike) -> NDArray[np.float64]:
    """Centre-to-centre distance of every pair of ROVs, m.

    Parameters
    ----------
    positions : array_like, shape (..., n, 3)
        Positions (m) of ``n`` ROVs, with any leading (time) axes.

    Returns
    -------
    ndarray, shape (..., n (n - 1) / 2)
        Distances in the order of :func:`pair_indices`.
    """
    p = np.asarray(positions, dtype=float)
    if p.ndim < 2 or p.shape[-1] != 3:
        raise ValueError(f"positions must have shape (..., n, 3), got {p.shape}")
    a, b = pair_indices(p.shape[-2])
    return np.sqrt(np.sum((p[..., a, :] - p[..., b, :]) ** 2, axis=-1))


@dataclass(frozen=True)
class SeparationEpisode:
    """A stretch of time during which two ROVs were closer than the limit.

    Attributes
    ----------
    pair : tuple of str
        The two ROV ids (world order).
    start_s, end_s : float
        First sample below the limit and first sample at or above it again (or the last
        sample of the run), s.
    min_distance_m : float
        Least distance during the episode, m.
    min_t_s : float
        When it occurred, s.
    """

    pair: tuple[str, str]
    start_s: float
    end_s: float
    min_distance_m: float
    min_t_s: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {"pair": list(self.pair), "start_s": self.start_s, "end_s": self.end_s,
                "min_distance_m": self.min_distance_m, "min_t_s": self.min_t_s}


@dataclass(frozen=True)
class SeparationReport:
    """ROV-ROV separation over a run.

    Attributes
    ----------
    limit_m : float
        The minimum separation checked against, m.
    min_distance_m : float
        Smallest distance seen between any two ROVs, m (``inf`` with fewer than two ROVs).
    min_t_s : float or None
        When it was seen, s.
    min_pair : tuple of str or None
        Between which two ROVs.
    episodes : tuple of SeparationEpisode
        The violations, by start time.
    """

    limit_m: float
    min_distance_m: float = math.inf
    min_t_s: float | None = None
    min_pair: tuple[str, str] | None = None
    episodes: tuple[SeparationEpisode, ...] = field(default_factory=tuple)

    @property
    def ok(self) -> bool:
        """No two ROVs ever came closer than the limit."""
        return not self.episodes

    def describe(self) -> str:
        """One line naming the closest violation (empty when :attr:`ok`)."""
        if self.ok:
            return ""
        worst = min(self.episodes, key=lambda e: e.min_distance_m)
        return (f"ROVs closer than {self.limit_m:g} m: {worst.pair[0]}-{worst.pair[1]} "
                f"{worst.min_distance_m:.3f} m at t = {worst.min_t_s:.1f} s "
                f"({len(self.episodes)} episode(s))")

    def to_dict(self) -> dict[str, Any]:
        """The ``summary.json`` fields (``min_separation_m`` is None with fewer than two ROVs)."""
        finite = math.isfinite(self.min_distance_m)
        return {
            "min_separation_m": self.min_distance_m if finite else None,
            "min_separation_t_s": self.min_t_s,
            "min_separation_pair": None if self.min_pair is None else list(self.min_pair),
            "separation_limit_m": self.limit_m,
            "separation_violations": [e.to_dict() for e in self.episodes],
        }


def _check_limit(limit: float) -> float:
    v = float(limit)
    if not (math.isfinite(v) and v >= 0.0):
        raise ValueError(f"separation limit = {limit!r} must be finite and >= 0 m")
    return v


def separation_from_positions(
    t: ArrayLike, positions: ArrayLike, rov_ids: Sequence[str], limit: float
) -> SeparationReport:
    """The separation report of recorded positions (the reference of :class:`SeparationMonitor`).

    Parameters
    ----------
    t : array_like, shape (T,)
        Sample times, s (increasing).
    positions : array_like, shape (T, n, 3)
        Positions of the ``n`` ROVs at those times, m.
    rov_ids : sequence of str
        The ``n`` ids.
    limit : float
        Minimum separation, m.
    """
    lim = _check_limit(limit)
    ts = np.asarray(t, dtype=float)
    ids = tuple(rov_ids)
    if len(ids) < 2 or ts.size == 0:
        return SeparationReport(lim)
    d = pair_distances(positions)  # (T, P)
    a, b = pair_indices(len(ids))
    k, p = np.unravel_index(int(np.argmin(d)), d.shape)
    episodes: list[SeparationEpisode] = []
    for j in range(d.shape[1]):
        below = d[:, j] < lim
        if not below.any():
            continue
        edges = np.diff(below.astype(np.int8), prepend=0, append=0)
        for s, e in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True):
            m = s + int(np.argmin(d[s:e, j]))
            end = ts[e] if e < ts.size else ts[-1]
            episodes.append(SeparationEpisode((ids[a[j]], ids[b[j]]), float(ts[s]), float(end),
                                              float(d[m, j]), float(ts[m])))
    episodes.sort(key=lambda ep: (ep.start_s, ep.pair))
    return SeparationReport(lim, float(d[k, p]), float(ts[k]), (ids[a[p]], ids[b[p]]),
                            tuple(episodes))


# columns of SeparationMonitor.state (one row per pair)
_BEST, _BEST_T, _BELOW, _EP_START, _EP_MIN, _EP_MIN_T, _FLIPPED, _DIST = range(8)


@njit(cache=True)
def _separation_kernel(eta, pairs, limit, t, state):  # pragma: no cover - compiled
    """Distances of the pairs (rows of ``pairs``) of the rows of eta (first 3 columns, m) at t
    (s) into ``state`` (columns ``_BEST`` ... ``_DIST``): per-pair least distance and its time;
    a pair going below ``limit`` opens an episode (``_BELOW``, ``_EP_START``, then the episode
    minimum follows it); ``_FLIPPED`` marks the pairs that crossed the limit. Returns how many
    did."""
    flips = 0
    for p in range(pairs.shape[0]):
        i = pairs[p, 0]
        j = pairs[p, 1]
        dx = eta[i, 0] - eta[j, 0]
        dy = eta[i, 1] - eta[j, 1]
        dz = eta[i, 2] - eta[j, 2]
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        row = state[p]
        row[7] = d
        if d < row[0]:
            row[0] = d
            row[1] = t
        now = 1.0 if d < limit else 0.0
        if now != row[2]:
            flips += 1
            row[6] = 1.0
            row[2] = now
            if now:
                row[3] = t
                row[4] = d
                row[5] = t
        else:
            row[6] = 0.0
            if now and d < row[4]:
                row[4] = d
                row[5] = t
    return flips


class SeparationMonitor:
    """Per-step separation check of the executor (see the module docstring).

    Parameters
    ----------
    rov_ids : sequence of str
        The ROVs, in the row order of the state arrays given to :meth:`step`.
    limit : float
        Minimum separation, m.
    """

    def __init__(self, rov_ids: Sequence[str], limit: float) -> None:
        self.rov_ids = tuple(rov_ids)
        self.limit = _check_limit(limit)
        ia, ib = pair_indices(len(self.rov_ids))
        self.pairs = np.ascontiguousarray(np.stack([ia, ib], axis=1))
        self.state = np.zeros((len(ia), 8))
        self.state[:, _BEST] = np.inf
        self.episodes: list[SeparationEpisode] = []
        self.last_t = 0.0

    def pair(self, p: int) -> tuple[str, str]:
        """The ids of pair ``p``."""
        return self.rov_ids[int(self.pairs[p, 0])], self.rov_ids[int(self.pairs[p, 1])]

    def step(self, eta: NDArray[np.float64], t: float) -> list[tuple[tuple[str, str], bool, float]]:
        """Check the positions (first three columns of ``eta`` (n, >= 3), m) at ``t`` (s).

        Returns
        -------
        list of (pair, entered, distance_m)
            The pairs that crossed the limit at this step (usually none): ``entered`` True
            when they came closer than it, False when they are apart again.
        """
        self.last_t = t
        if not _separation_kernel(eta, self.pairs, self.limit, t, self.state):
            return []
        return self._flip(t)

    def _flip(self, t: float) -> list[tuple[tuple[str, str], bool, float]]:
        """Close the episodes of the pairs apart again at ``t``; the crossings of this step."""
        changes = []
        for p in np.flatnonzero(self.state[:, _FLIPPED]):
            row = self.state[p]
            entered = bool(row[_BELOW])
            if not entered:
                self.episodes.append(SeparationEpisode(
                    self.pair(int(p)), float(row[_EP_START]), float(t), float(row[_EP_MIN]),
                    float(row[_EP_MIN_T])))
            changes.append((self.pair(int(p)), entered, float(row[_DIST])))
        return changes

    def report(self) -> SeparationReport:
        """The report so far (episodes still open end at the last checked time)."""
        episodes = list(self.episodes)
        st = self.state
        for p in np.flatnonzero(st[:, _BELOW]):
            episodes.append(SeparationEpisode(self.pair(int(p)), float(st[p, _EP_START]),
                                              float(self.last_t), float(st[p, _EP_MIN]),
                                              float(st[p, _EP_MIN_T])))
        episodes.sort(key=lambda ep: (ep.start_s, ep.pair))
        if not len(st) or not np.isfinite(st[:, _BEST]).any():
            return SeparationReport(self.limit, episodes=tuple(episodes))
        p = int(np.argmin(st[:, _BEST]))
        return SeparationReport(self.limit, float(st[p, _BEST]), float(st[p, _BEST_T]),
                                self.pair(p), tuple(episodes))


# ------------------------------------------------------------------------- station slots
@dataclass(frozen=True)
class StationSlots:
    """Parking points of one docking station (scenario frame, m).

    Attributes
    ----------
    station : str
    slots : ndarray (S, 3)
        Slot 0 is the station's point; the others lie on rings around it.
    holding : ndarray (H, 3)
        Holding points (an outer ring) where an ROV waits for a free slot.
    """

    station: str
    slots: NDArray[np.float64]
    holding: NDArray[np.float64]


def _ring(center: NDArray[np.float64], radius: float, spacing: float) -> NDArray[np.float64]:
    """Points on a horizontal circle, neighbours at least ``spacing`` apart, first one east."""
    count = max(1, int(math.floor(math.pi / math.asin(min(1.0, spacing / (2.0 * radius))) + 1e-9)))
    ang = 2.0 * math.pi * np.arange(count) / count
    return center + radius * np.stack([np.cos(ang), np.sin(ang), np.zeros(count)], axis=1)


def station_slots(
    station: str,
    position: ArrayLike,
    spacing: float,
    *,
    max_slots: int = 7,
    keep: Any = None,
) -> StationSlots:
    """The slots and holding points of a station.

    Parameters
    ----------
    station : str
    position : array_like, shape (3,)
        The station's point, m.
    spacing : float
        Least distance between two slots (and between slot and holding ring), m.
    max_slots : int
        At most this many slots (the station's point included); >= 1.
    keep : callable(points (N, 3)) -> bool array, optional
        Which candidate points are usable (inside the workspace, clear of every net); the
        station's point is always kept.
    """
    if not (math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"slot spacing = {spacing!r} must be finite and > 0 m")
    if max_slots < 1:
        raise ValueError(f"max_slots = {max_slots!r} must be >= 1")
    c = np.asarray(position, dtype=float).reshape(3)
    slots = [c[None, :]]
    n = 1
    ring = 1
    while n < max_slots and ring <= 3:
        pts = _ring(c, ring * spacing, spacing)
        if keep is not None:
            pts = pts[np.asarray(keep(pts), dtype=bool)]
        pts = pts[: max_slots - n]
        slots.append(pts)
        n += len(pts)
        ring += 1
    holding = _ring(c, ring * spacing, spacing)
    if keep is not None:
        holding = holding[np.asarray(keep(holding), dtype=bool)]
    return StationSlots(station, np.vstack(slots), holding)


class SlotBook:
    """Who holds which slot (or holding point) of which station.

    Parameters
    ----------
    stations : sequence of StationSlots
    """

    def __init__(self, stations: Sequence[StationSlots]) -> None:
        self.stations = {s.station: s for s in stations}
        self.slot_of: dict[str, tuple[str, int]] = {}  # rov -> (station, slot index)
        self.hold_of: dict[str, tuple[str, int]] = {}  # rov -> (station, holding index)

    def _taken(self, station: str, book: dict[str, tuple[str, int]], rov: str) -> set[int]:
        return {k for r, (s, k) in book.items() if s == station and r != rov}

    def _nearest_free(self, points: NDArray[np.float64], taken: set[int],
                      near: NDArray[np.float64]) -> int | None:
        free = [k for k in range(len(points)) if k not in taken]
        if not free:
            return None
        d = np.linalg.norm(points[free] - near, axis=1)
        return free[int(np.argmin(d))]

    def choose(
        self,
        rov: str,
        station: str,
        near: ArrayLike,
        avoid: ArrayLike = (),
        avoid_radius: float = 0.0,
    ) -> tuple[NDArray[np.float64], str, int]:
        """Where ``rov`` should go at ``station`` (nothing is booked; see :meth:`book`).

        Its slot there if it holds one; else the station's own point (slot 0, the charger) if
        free, else the free slot nearest to ``near``, each farther than ``avoid_radius`` from
        every ``avoid`` point (other ROVs holding still); else a free holding point nearest to
        ``near`` (it queues); else ``near``.

        Returns
        -------
        (point (3,), kind, index)
            ``kind`` is ``"slot"``, ``"hold"`` or ``"none"`` (every point taken).
        """
        st = self.stations[station]
        p = np.asarray(near, dtype=float).reshape(3)
        have = self.slot_of.get(rov)
        if have is not None and have[0] == station:
            return st.slots[have[1]].copy(), "slot", have[1]
        unusable = self._taken(station, self.slot_of, rov) | self._near(st.slots, avoid,
                                                                       avoid_radius)
        k = 0 if 0 not in unusable else self._nearest_free(st.slots, unusable, p)
        if k is not None:
            return st.slots[k].copy(), "slot", k
        hold = self.hold_of.get(rov)
        if hold is not None and hold[0] == station:
            return st.holding[hold[1]].copy(), "hold", hold[1]
        blocked = self._near(st.holding, avoid, avoid_radius)
        h = self._nearest_free(st.holding, self._taken(station, self.hold_of, rov) | blocked, p)
        if h is None:
            return p.copy(), "none", -1
        return st.holding[h].copy(), "hold", h

    @staticmethod
    def _near(points: NDArray[np.float64], avoid: ArrayLike, radius: float) -> set[int]:
        a = np.asarray(avoid, dtype=float).reshape(-1, 3)
        if not len(a) or not len(points) or radius <= 0:
            return set()
        d = np.linalg.norm(points[:, None, :2] - a[None, :, :2], axis=-1)
        return {int(k) for k in np.flatnonzero((d < radius).any(axis=1))}

    def book(self, rov: str, station: str, kind: str, index: int) -> None:
        """``rov`` takes slot or holding point ``index`` of ``station`` (what :meth:`choose`
        gave); whatever it held before is released."""
        self.release(rov)
        if kind == "slot":
            self.slot_of[rov] = (station, index)
        elif kind == "hold":
            self.hold_of[rov] = (station, index)

    def reserve(self, rov: str, station: str, near: ArrayLike) -> tuple[NDArray[np.float64], bool]:
        """:meth:`choose` and :meth:`book` at once; ``(point, is_slot)``."""
        point, kind, index = self.choose(rov, station, near)
        self.book(rov, station, kind, index)
        return point, kind == "slot"

    def release(self, rov: str) -> None:
        """``rov`` leaves: its slot and holding point are free again."""
        self.slot_of.pop(rov, None)
        self.hold_of.pop(rov, None)

    def slot_point(self, rov: str) -> NDArray[np.float64] | None:
        """The point of the slot ``rov`` holds (None: none)."""
        have = self.slot_of.get(rov)
        return None if have is None else self.stations[have[0]].slots[have[1]].copy()

    def holders(self, station: str) -> list[str]:
        """The ROVs holding a slot of ``station`` (by slot index)."""
        return [r for r, _ in sorted(((r, k) for r, (s, k) in self.slot_of.items()
                                      if s == station), key=lambda x: x[1])]

    def has_free_slot(self, station: str) -> bool:
        """Whether ``station`` has a slot nobody holds."""
        return len(self._taken(station, self.slot_of, "")) < len(self.stations[station].slots)


# ------------------------------------------------------------------------- deconfliction
@dataclass(frozen=True, eq=False)
class Reservation:
    """Where an ROV's reference will be: ``points[k]`` at ``t0 + k dt`` (s), then ``points[-1]``
    from ``t_end`` on (it holds its end point).

    Attributes
    ----------
    t0 : float
        Time of the first point, s.
    dt : float
        Sample period, s.
    points : ndarray (K, 3)
        Reference positions, m (scenario frame).
    t_end : float
        End of its motion, s (``t0`` for a point held still).
    """

    t0: float
    dt: float
    points: NDArray[np.float64]
    t_end: float

    @classmethod
    def still(cls, point: ArrayLike, t: float = 0.0) -> Reservation:
        """A point held from ``t`` (s) on."""
        return cls(float(t), 1.0, np.asarray(point, dtype=float).reshape(1, 3), float(t))

    def at(self, times: ArrayLike) -> NDArray[np.float64]:
        """Positions (T, 3) at ``times`` (T,) s (linear between samples, clamped at the ends)."""
        x = (np.asarray(times, dtype=float) - self.t0) / self.dt
        k = np.arange(len(self.points))
        return np.stack([np.interp(x, k, self.points[:, c]) for c in range(3)], axis=-1)


@dataclass(frozen=True)
class Conflict:
    """The first time a candidate comes too close to a reservation.

    Attributes
    ----------
    index : int
        Which reservation (position in the list given to :func:`first_conflict`).
    t_s : float
        When, s.
    distance_m : float
        The distance then, m.
    point : ndarray (3,)
        Where the other ROV's reference is then, m.
    """

    index: int
    t_s: float
    distance_m: float
    point: NDArray[np.float64]


def first_conflict(
    times: ArrayLike,
    candidate: ArrayLike,
    reservations: Sequence[Reservation],
    threshold: float,
) -> Conflict | None:
    """The first sample at which ``candidate`` comes closer than ``threshold`` to a reservation.

    A pair already closer than ``threshold`` at the first sample (an ROV leaving a neighbour)
    conflicts only where it gets closer than it was (by more than 0.05 m).

    Parameters
    ----------
    times : array_like (T,)
        Sample times, s.
    candidate : array_like (T, 3)
        The candidate's positions at those times, m.
    reservations : sequence of Reservation
        The other ROVs.
    threshold : float
        Least allowed distance, m.
    """
    ts = np.asarray(times, dtype=float)
    own = np.asarray(candidate, dtype=float)
    if not reservations or ts.size == 0:
        return None
    others = np.stack([res.at(ts) for res in reservations], axis=1)  # (T, m, 3)
    d = np.sqrt(np.sum((others - own[:, None, :]) ** 2, axis=-1))  # (T, m)
    limit = np.where(d[0] >= threshold, threshold, d[0] - 0.05)
    bad = d < limit[None, :]
    if not bad.any():
        return None
    k = int(np.argmax(bad.any(axis=1)))
    j = int(np.argmax(np.where(bad[k], -d[k], -np.inf)))
    return Conflict(j, float(ts[k]), float(d[k, j]), others[k, j].copy())
