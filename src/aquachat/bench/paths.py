"""Fair path-planning comparison: our RRT* against OMPL's RRT* and BIT* (issue 14, item 5).

What "fair" means here
----------------------
- **Equal CPU time.** OMPL's planners are anytime; each runs to a CPU-time budget of the planner
  thread (a :class:`ompl.base.PlannerTerminationCondition` that reads the thread's CPU clock
  once per planner iteration; its calls are counted), never to a wall-clock deadline. Ours is not
  anytime: it runs its fixed schedule; its CPU time per query is measured with the thread CPU
  clock and a few schedules (:data:`OUR_SCHEDULES`) give its length-vs-time curve.
- **The same geometry, compiled.** :func:`point_free_compiled` and :func:`segment_free_compiled` are
  numba ports of :func:`aquachat.guidance.geometry.point_is_free` and
  :func:`~aquachat.guidance.geometry.segment_is_free` (same operations, same tolerance). OMPL gets
  them through three checkers (:data:`CHECKERS`): ``python`` (pure-Python point test, OMPL's
  discrete motion validator at 0.1 m: the old benchmark), ``compiled`` (numba point test, the
  same discrete validator) and ``compiled-exact`` (numba point test and a motion validator running
  the exact segment test ours uses: one callback per edge instead of one per 0.1 m). OMPL's
  Python bindings take only Python callables, so a thin Python trampoline stays in every call.
  Ours calls :func:`~aquachat.guidance.geometry.segment_is_free`, which is plain Python.
- **Simplified paths for both.** OMPL's raw solution and its ``PathSimplifier.simplifyMax``
  result (reduce vertices, collapse close vertices, shortcuts, B-spline smoothing until no
  improvement) come from the same run, the simplifier's CPU time counted
  separately; ours reports the tree path and the final path (the paper's shortcutting, then
  tightening), both inside its measured time.
- **An honest reference.** :func:`reference_length` gives a lower and an upper bound of the
  optimum; they coincide (``exact``) in the planar slice and wherever the 3-D lower bound reaches
  the constant-depth optimum.

All randomness of ours comes from a passed :class:`numpy.random.Generator`; OMPL's RNG is seeded
once per process with :func:`seed_ompl` (its results also depend on timing, so they are not
reproducible run to run).
"""

from __future__ import annotations

import itertools
import math
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from aquachat.guidance import rrt as _rrt
from aquachat.guidance.geometry import (
    DEFAULT_MARGIN,
    GEOM_TOL,
    Bounds,
    Cylinder,
    cylinder_arrays,
    inflate_all,
    point_is_free,
    segments_collide,
)
from aquachat.guidance.rrt import PlanningError, RRTStarParams, path_length, plan_path
from aquachat.guidance.shortest import shortest_path

__all__ = [
    "CAGE_CENTRES",
    "CHECKERS",
    "OUR_SCHEDULES",
    "STATIONS",
    "PlannerRun",
    "Query",
    "Reference",
    "compile_checkers",
    "count_our_checks",
    "make_queries",
    "RowSummary",
    "call_costs",
    "paired_ratio",
    "summarise",
    "paper_world",
    "point_free_compiled",
    "reference_length",
    "run_ompl",
    "run_ours",
    "seed_ompl",
    "segment_free_compiled",
]

FloatArray = NDArray[np.float64]

CAGE_CENTRES = ((0.0, 0.0), (20.0, 20.0), (20.0, -20.0), (-20.0, 20.0), (-20.0, -20.0))
"""Cage centres (m) of the paper's world W0 (diameter 5 m, net z 0 to -5)."""
STATIONS = ((10.0, 0.0), (25.0, 25.0))
"""Docking stations (m) of W0, at z = 0."""

CHECKERS = ("python", "compiled", "compiled-exact")
"""OMPL validity checkers: see the module docstring."""

OUR_SCHEDULES: dict[str, RRTStarParams] = {
    "ours": RRTStarParams(),
    "ours i0": RRTStarParams(iterations_after_solution=0),
    "ours i50": RRTStarParams(iterations_after_solution=50),
    "ours i800": RRTStarParams(iterations_after_solution=800),
    "ours paper": RRTStarParams(tighten_passes=0),
}
"""Our planner's schedules: the default, fewer/more iterations after the first solution (200 by
default), and the paper's algorithm alone (shortcutting, no tightening)."""


# ------------------------------------------------------------------------------ world and queries
@dataclass(frozen=True)
class Query:
    """A start/goal pair (m) with the workspace to plan in.

    ``section``: ``"planar"`` (the slice at the query's depth), ``"3d"`` (the full box, both ends at
    one depth) or ``"3d-deep"`` (the full box, ends at different depths).
    """

    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    bounds: Bounds
    section: str

    @property
    def constant_depth(self) -> bool:
        """Whether both ends lie at the same depth."""
        return abs(self.start[2] - self.goal[2]) < 1e-9


def paper_world() -> tuple[tuple[Cylinder, ...], Bounds]:
    """The paper's W0 cages and the 3-D workspace (farm box + 10 m, z in [-30, 0])."""
    cages = tuple(Cylinder(x, y, 2.5, 0.0, -5.0) for x, y in CAGE_CENTRES)
    pts = np.array([[x, y, 0.0] for x, y in STATIONS])
    return cages, Bounds.around(cages, pts, margin=10.0, z_min=-30.0, z_max=0.0)


def _inspection_points() -> list[tuple[float, float]]:
    out = []
    for cx, cy in CAGE_CENTRES:
        for a in (0.0, 90.0, 180.0, 270.0):
            out.append((cx + 3.0 * math.cos(math.radians(a)), cy + 3.0 * math.sin(math.radians(a))))
    return out


_Pair = tuple[tuple[float, float, float], tuple[float, float, float]]


def _query_pairs() -> tuple[list[_Pair], list[_Pair]]:
    """Constant-depth pairs (z = 0 with the stations, z = -2.5) and depth-changing pairs."""
    insp = _inspection_points()
    flat: list[_Pair] = []
    for z in (0.0, -2.5):
        pts = insp + (list(STATIONS) if z == 0.0 else [])
        for p, q in itertools.combinations(pts, 2):
            flat.append(((p[0], p[1], z), (q[0], q[1], z)))
    deep: list[_Pair] = []
    for st in STATIONS:
        for p in insp:
            deep.append(((st[0], st[1], 0.0), (p[0], p[1], -5.0)))
    for p, q in itertools.combinations(insp, 2):
        deep.append(((p[0], p[1], 0.0), (q[0], q[1], -5.0)))
    return flat, deep


def make_queries(
    bounds: Bounds,
    n: int | None,
    rng: np.random.Generator,
    cages: Sequence[Cylinder] | None = None,
    margin: float = DEFAULT_MARGIN,
) -> list[Query]:
    """``n`` queries per section (all when ``None``), drawn without replacement by ``rng``.

    With ``cages`` only pairs whose straight segment is blocked by the inflated cages are drawn
    (the queries that need a planner; ours answers the others with the straight line).
    """
    flat, deep = _query_pairs()
    if cages is not None:
        infl = cylinder_arrays(inflate_all(cages, margin))

        def blocked(pairs: list[_Pair]) -> list[_Pair]:
            a = np.array([p[0] for p in pairs])
            b = np.array([p[1] for p in pairs])
            hit = segments_collide(a, b, infl)
            return [p for p, h in zip(pairs, hit, strict=True) if h]

        flat, deep = blocked(flat), blocked(deep)

    def pick(items: list[_Pair], k: int | None) -> list[_Pair]:
        if k is None or k >= len(items):
            return items
        idx = rng.choice(len(items), size=k, replace=False)
        return [items[i] for i in sorted(idx)]

    queries = [Query(s, g, bounds.with_depth(s[2]), "planar") for s, g in pick(flat, n)]
    queries += [Query(s, g, bounds, "3d") for s, g in pick(flat, n)]
    queries += [Query(s, g, bounds, "3d-deep") for s, g in pick(deep, n)]
    return queries


# ------------------------------------------------------------------------------------ reference
@dataclass(frozen=True)
class Reference:
    """Bounds (m) of the optimal length of a query.

    ``lower`` is a proven lower bound; ``upper`` a feasible length (an upper bound), ``inf`` when
    none is known. ``kind`` is ``"exact"`` when they agree to 1e-9 relative, else ``"bounds"``.
    """

    lower: float
    upper: float

    @property
    def kind(self) -> str:
        """``"exact"`` or ``"bounds"``."""
        return "exact" if self.upper <= self.lower * (1.0 + 1e-9) else "bounds"


def reference_length(
    query: Query, cages: Sequence[Cylinder], margin: float = DEFAULT_MARGIN
) -> Reference:
    """Lower and upper bounds of the shortest collision-free path of ``query``.

    Planar slice: the tangent-visibility-graph length, exact. In 3-D, with every inflated cage
    spanning the same height band ``(z_b, z_t)`` with ``z_t`` above the surface, a path either stays
    in the band, where its horizontal projection avoids every disk, so its length is at least
    ``sqrt(L2 ** 2 + dz ** 2)`` (``L2``: the planar shortest length between the projected ends,
    ``dz``: the depth change), or it reaches below ``z_b``, so it is at least the reflected distance
    ``sqrt(dh ** 2 + (|z_s - z_b| + |z_g - z_b|) ** 2)``; the lower bound is the smaller of the
    two. The upper bound is the constant-depth optimum for constant-depth queries (``inf`` for the
    others: the caller may lower it with any valid path it found).

    Raises
    ------
    ValueError
        For a 3-D query among cages of different height bands.
    """
    s, g = np.asarray(query.start, float), np.asarray(query.goal, float)
    if query.bounds.is_planar:
        exact = shortest_path(s, g, cages, margin=margin).length
        return Reference(exact, exact)
    infl = inflate_all(cages, margin)
    bands = {(c.z_top, c.z_bottom) for c in infl}
    if len(bands) != 1:
        raise ValueError("the 3-D lower bound needs cages of one height band")
    z_t, z_b = bands.pop()
    z_mid = (z_t + z_b) / 2.0
    l2 = shortest_path((s[0], s[1], z_mid), (g[0], g[1], z_mid), cages, margin=margin).length
    dz = abs(s[2] - g[2])
    dh = math.hypot(g[0] - s[0], g[1] - s[1])
    under = math.hypot(dh, max(s[2] - z_b, 0.0) + max(g[2] - z_b, 0.0))
    lower = min(math.hypot(l2, dz), under)
    upper = shortest_path(s, g, cages, margin=margin).length if query.constant_depth else math.inf
    return Reference(lower, max(upper, lower))


# ------------------------------------------------------------------------- compiled geometry
@numba.njit(cache=False, nogil=True)
def point_free_compiled(x: float, y: float, z: float, cyl: FloatArray, tol: float) -> bool:
    """Compiled :func:`~aquachat.guidance.geometry.point_is_free` (``cyl``: ``(K, 5)`` inflated)."""
    for k in range(cyl.shape[0]):
        r = cyl[k, 2] - tol
        if cyl[k, 4] + tol < z < cyl[k, 3] - tol and r > 0.0:
            dx = x - cyl[k, 0]
            dy = y - cyl[k, 1]
            if dx * dx + dy * dy < r * r:
                return False
    return True


@numba.njit(cache=False, nogil=True)
def segment_free_compiled(
    ax: float, ay: float, az: float, bx: float, by: float, bz: float, cyl: FloatArray, tol: float
) -> bool:
    """Compiled :func:`~aquachat.guidance.geometry.segment_is_free`: the same exact test (a
    quadratic for the radius, a linear interval for the height, intersected on [0, 1])."""
    dx, dy, dz = bx - ax, by - ay, bz - az
    x_lo, x_hi = (ax, bx) if ax < bx else (bx, ax)
    y_lo, y_hi = (ay, by) if ay < by else (by, ay)
    qa = dx * dx + dy * dy
    for k in range(cyl.shape[0]):
        cx, cy = cyl[k, 0], cyl[k, 1]
        r = cyl[k, 2] - tol
        if x_hi <= cx - r or x_lo >= cx + r or y_hi <= cy - r or y_lo >= cy + r:
            continue
        zt = cyl[k, 3] - tol
        zb = cyl[k, 4] + tol
        if abs(dz) <= 1e-15:
            if not (zb < az < zt):
                continue
            lo, hi = 0.0, 1.0
        else:
            ta, tb = (zb - az) / dz, (zt - az) / dz
            lo, hi = (ta, tb) if ta < tb else (tb, ta)
            lo, hi = max(lo, 0.0), min(hi, 1.0)
            if not lo < hi:
                continue
        ox, oy = ax - cx, ay - cy
        qc = ox * ox + oy * oy - r * r
        if qa <= 1e-24:
            if qc < 0.0:
                return False
            continue
        qb = 2.0 * (ox * dx + oy * dy)
        disc = qb * qb - 4.0 * qa * qc
        if disc <= 0.0:
            continue
        sq = math.sqrt(disc)
        t0 = (-qb - sq) / (2.0 * qa)
        t1 = (-qb + sq) / (2.0 * qa)
        if max(lo, t0) < min(hi, t1):
            return False
    return True


def compile_checkers() -> float:
    """Compile both numba checkers (outside any timed loop); returns the compile time (s, CPU)."""
    c0 = time.process_time()
    cyl = np.zeros((1, 5))
    point_free_compiled(0.0, 0.0, 0.0, cyl, GEOM_TOL)
    segment_free_compiled(0.0, 0.0, 0.0, 1.0, 1.0, 1.0, cyl, GEOM_TOL)
    return time.process_time() - c0


# ------------------------------------------------------------------------------------- results
@dataclass(frozen=True)
class PlannerRun:
    """One planner configuration on one query.

    Lengths in m (``inf``: no valid path), CPU times in s (planner thread).

    Attributes
    ----------
    planner : str
        Row name, e.g. ``"ours"`` or ``"RRTstar compiled-exact"``.
    budget_s : float
        OMPL's CPU budget (``nan`` for ours).
    section : str
        The query's section.
    query : int
        Index of the query.
    raw_length : float
        Length of the planner's own solution before any simplification (``inf`` if none or not
        collision-free by our exact test).
    length : float
        Length after simplification (ours: shortcut + tightening; OMPL: ``simplifyMax``).
    cpu_s : float
        CPU time of planning (ours: everything; OMPL: ``solve``).
    simplify_cpu_s : float
        CPU time of OMPL's simplifier (0 for ours: inside ``cpu_s``).
    valid : bool
        The final path passes our exact segment test.
    checks : int
        Validity callbacks (OMPL: state + motion callbacks; ours: segment tests), -1 if not counted.
    exact : float
        The constant-depth optimum (m) for constant-depth queries, ``nan`` otherwise.
    ptc_calls : int
        Evaluations of OMPL's CPU-time termination condition (Python calls inside its budget).
    """

    planner: str
    budget_s: float
    section: str
    query: int
    raw_length: float
    length: float
    cpu_s: float
    simplify_cpu_s: float
    valid: bool
    checks: int
    exact: float
    ptc_calls: int = 0

    @property
    def total_cpu_s(self) -> float:
        """Planning plus simplification CPU time (s)."""
        return self.cpu_s + self.simplify_cpu_s


def _path_ok(w: FloatArray, infl: FloatArray) -> bool:
    return len(w) >= 2 and not bool(np.any(segments_collide(w[:-1], w[1:], infl)))


def _exact_of(q: Query, cages: Sequence[Cylinder], margin: float) -> float:
    if not q.constant_depth:
        return math.nan
    return shortest_path(q.start, q.goal, cages, margin=margin).length


# ------------------------------------------------------------------------------------ ours
def run_ours(
    queries: Sequence[Query],
    cages: Sequence[Cylinder],
    rng: np.random.Generator,
    schedules: dict[str, RRTStarParams] | None = None,
) -> list[PlannerRun]:
    """Our planner under each schedule on every query (one seed per query, shared by schedules).

    CPU time is the thread CPU time of :func:`~aquachat.guidance.rrt.plan_path` (tree, shortcuts
    and tightening)."""
    schedules = OUR_SCHEDULES if schedules is None else schedules
    seeds = rng.integers(0, 2**63 - 1, size=len(queries))
    out: list[PlannerRun] = []
    for name, params in schedules.items():
        infl = cylinder_arrays(inflate_all(cages, params.margin))
        for i, q in enumerate(queries):
            exact = _exact_of(q, cages, params.margin)
            c0 = time.thread_time()
            try:
                p = plan_path(q.start, q.goal, cages, q.bounds, np.random.default_rng(seeds[i]),
                              params)
            except PlanningError:
                out.append(PlannerRun(name, math.nan, q.section, i, math.inf, math.inf,
                                      time.thread_time() - c0, 0.0, False, -1, exact))
                continue
            dc = time.thread_time() - c0
            ok = _path_ok(p.waypoints, infl)
            out.append(PlannerRun(name, math.nan, q.section, i, p.raw_length,
                                  p.length if ok else math.inf, dc, 0.0, ok, -1, exact))
    return out


def count_our_checks(
    queries: Sequence[Query],
    cages: Sequence[Cylinder],
    rng: np.random.Generator,
    params: RRTStarParams = RRTStarParams(),  # noqa: B008 - frozen
) -> list[int]:
    """Segment tests per query of our planner (an untimed pass: the counter wraps
    :func:`~aquachat.guidance.geometry.segment_is_free` inside :mod:`aquachat.guidance.rrt`)."""
    seeds = rng.integers(0, 2**63 - 1, size=len(queries))
    original = _rrt.segment_is_free
    counts: list[int] = []
    counter = itertools.count()

    def counted(*args: object, **kwargs: object) -> bool:
        next(counter)
        return original(*args, **kwargs)  # type: ignore[arg-type]

    _rrt.segment_is_free = counted  # type: ignore[assignment]
    try:
        for i, q in enumerate(queries):
            before = next(counter)
            try:
                plan_path(q.start, q.goal, cages, q.bounds, np.random.default_rng(seeds[i]), params)
            except PlanningError:
                pass
            counts.append(next(counter) - before - 1)
    finally:
        _rrt.segment_is_free = original  # type: ignore[assignment]
    return counts


# ------------------------------------------------------------------------------------ OMPL
def seed_ompl(seed: int) -> None:
    """Seed OMPL's RNG and silence its log (effective before OMPL's first random number)."""
    from ompl import util as ou

    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(int(seed))


def _cpu_deadline(
    budget_s: float, counter: itertools.count, wall_first: bool = True
) -> tuple[object, Callable[[], float]]:
    """A termination condition at ``budget_s`` s of this thread's CPU time, and that clock.

    OMPL evaluates it in the planner thread once per iteration (a checker thread would need the
    GIL, which ``solve`` holds). It is OMPL's wall-clock condition at ``budget_s`` AND the CPU
    clock: a thread's CPU time never runs ahead of the wall clock, so the conjunction is the CPU
    condition, and OMPL's C++ ``&&`` calls the Python CPU check (counted by ``counter``) only
    once the wall budget is spent (``wall_first=False``: the CPU condition alone)."""
    from ompl import base as ob

    clk = time.pthread_getcpuclockid(threading.get_ident())

    def now() -> float:
        return time.clock_gettime(clk)

    deadline = now() + budget_s
    tick = counter.__next__

    def expired() -> bool:
        tick()
        return time.clock_gettime(clk) >= deadline

    cpu = ob.PlannerTerminationCondition(expired)
    if not wall_first:
        return cpu, now
    wall = ob.timedPlannerTerminationCondition(budget_s)
    return ob.plannerAndTerminationCondition(wall, cpu), now


def _validity_callbacks(
    checker: str, infl: FloatArray, planar: bool, z_fixed: float, counter: itertools.count
) -> tuple[Callable[[object], bool], Callable[[object, object], bool] | None]:
    """The state callback and (for ``compiled-exact``) the motion callback handed to OMPL."""
    tol = GEOM_TOL
    tuples = [tuple(map(float, row)) for row in infl]
    tick = counter.__next__
    if checker == "python":
        if planar:
            return (lambda s: tick() >= 0 and point_is_free((s[0], s[1], z_fixed), tuples)), None
        return (lambda s: tick() >= 0 and point_is_free((s[0], s[1], s[2]), tuples)), None
    if checker not in CHECKERS:
        raise ValueError(f"checker must be one of {CHECKERS}, got {checker!r}")
    pf, sf = point_free_compiled, segment_free_compiled
    if planar:
        state = lambda s: tick() >= 0 and pf(s[0], s[1], z_fixed, infl, tol)  # noqa: E731
        motion = lambda a, b: tick() >= 0 and sf(  # noqa: E731
            a[0], a[1], z_fixed, b[0], b[1], z_fixed, infl, tol)
    else:
        state = lambda s: tick() >= 0 and pf(s[0], s[1], s[2], infl, tol)  # noqa: E731
        motion = lambda a, b: tick() >= 0 and sf(  # noqa: E731
            a[0], a[1], a[2], b[0], b[1], b[2], infl, tol)
    return state, (motion if checker == "compiled-exact" else None)


def _motion_validator(si: object, motion: Callable[[object, object], bool]) -> object:
    from ompl import base as ob

    class ExactMotionValidator(ob.MotionValidator):  # type: ignore[misc, name-defined]
        """Exact segment test of the compiled geometry (one callback per edge)."""

        def checkMotion(self, a: object, b: object, *last_valid: object) -> bool:  # noqa: N802
            if last_valid:
                raise NotImplementedError("the last-valid-state variant is not provided")
            return motion(a, b)

    return ExactMotionValidator(si)


@dataclass(frozen=True)
class _Setup:
    ss: object
    si: object
    space: object
    keep: list[object]  # Python objects OMPL holds only by reference


def _ompl_setup(
    q: Query, planner: str, infl: FloatArray, checker: str, resolution: float,
    counter: itertools.count,
) -> _Setup:
    """SimpleSetup of ``q`` with the checker, path-length objective and ``planner``."""
    from ompl import base as ob
    from ompl import geometric as og

    planar = q.bounds.is_planar
    dim = 2 if planar else 3
    space = ob.RealVectorStateSpace(dim)
    rb = ob.RealVectorBounds(dim)
    for k in range(dim):
        rb.setLow(k, float(q.bounds.low[k]))
        rb.setHigh(k, float(q.bounds.high[k]))
    space.setBounds(rb)
    ss = og.SimpleSetup(space)
    state_cb, motion_cb = _validity_callbacks(checker, infl, planar, float(q.start[2]), counter)
    ss.setStateValidityChecker(state_cb)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(resolution / space.getMaximumExtent())
    keep: list[object] = [state_cb]
    if motion_cb is not None:
        mv = _motion_validator(si, motion_cb)
        si.setMotionValidator(mv)
        keep.append(mv)
    start, goal = space.allocState(), space.allocState()
    for k in range(dim):
        start[k] = float(q.start[k])
        goal[k] = float(q.goal[k])
    ss.setStartAndGoalStates(start, goal)
    ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    ss.setPlanner(og.RRTstar(si) if planner == "RRTstar" else og.BITstar(si))
    ss.setup()
    return _Setup(ss, si, space, keep)


def _waypoints(path: object, q: Query) -> FloatArray:
    planar = q.bounds.is_planar
    z = float(q.start[2])
    return np.array([[s[0], s[1], z if planar else s[2]] for s in path.getStates()], dtype=float)


def run_ompl(
    queries: Sequence[Query],
    cages: Sequence[Cylinder],
    planner: str,
    budget_s: float,
    seed: int | None = None,
    checker: str = "compiled-exact",
    simplify: bool = True,
    margin: float = DEFAULT_MARGIN,
    resolution: float = 0.1,
) -> list[PlannerRun]:
    """OMPL ``planner`` (``"RRTstar"`` or ``"BITstar"``) at a CPU budget ``budget_s`` (s) per query.

    ``seed`` (if given) seeds OMPL first (:func:`seed_ompl`); ``checker`` is one of
    :data:`CHECKERS`; ``resolution`` (m) is the discrete motion validator's step. With
    ``simplify`` the solution is passed to ``PathSimplifier.simplifyMax``, timed separately.
    The row name is ``planner`` plus the checker unless it is ``compiled-exact``.

    Raises
    ------
    ImportError
        If the ``ompl`` package is not installed.
    """
    from ompl import geometric as og

    if seed is not None:
        seed_ompl(seed)
    infl = cylinder_arrays(inflate_all(cages, margin))
    name = planner if checker == "compiled-exact" else f"{planner} {checker}"
    out: list[PlannerRun] = []
    for i, q in enumerate(queries):
        counter = itertools.count()
        setup = _ompl_setup(q, planner, infl, checker, resolution, counter)
        ptc_counter = itertools.count()
        ptc, now = _cpu_deadline(budget_s, ptc_counter)
        c0 = now()
        setup.ss.solve(ptc)
        cpu = now() - c0
        exact = _exact_of(q, cages, margin)
        if not setup.ss.haveExactSolutionPath():
            out.append(PlannerRun(name, budget_s, q.section, i, math.inf, math.inf, cpu, 0.0,
                                  False, next(counter), exact, next(ptc_counter)))
            continue
        path = setup.ss.getSolutionPath()
        raw = _waypoints(path, q)
        raw_len = path_length(raw) if _path_ok(raw, infl) else math.inf
        simp_cpu = 0.0
        final = raw
        if simplify:
            c1 = now()
            og.PathSimplifier(setup.si).simplifyMax(path)
            simp_cpu = now() - c1
            final = _waypoints(path, q)
        ok = _path_ok(final, infl)
        out.append(PlannerRun(name, budget_s, q.section, i, raw_len,
                              path_length(final) if ok else math.inf, cpu, simp_cpu, ok,
                              next(counter), exact, next(ptc_counter)))
    return out


# ------------------------------------------------------------------------------ call costs
def _timed_calls(fn: Callable[[], object], n: int) -> float:
    c0 = time.thread_time()
    for _ in range(n):
        fn()
    return (time.thread_time() - c0) / n


def _ompl_call_costs(setup: _Setup, pts: FloatArray, n: int) -> tuple[float, float]:
    """CPU s per ``isValid`` and per ``checkMotion`` of ``setup`` on the points ``pts``."""
    states = []
    for k in range(n + 1):
        s = setup.space.allocState()
        for d in range(3):
            s[d] = float(pts[k, d])
        states.append(s)
    ks = itertools.cycle(range(n))
    si = setup.si
    state_s = _timed_calls(lambda: si.isValid(states[next(ks)]), n)
    motion_s = _timed_calls(lambda: si.checkMotion(states[(k := next(ks))], states[k + 1]), n)
    return state_s, motion_s


def call_costs(
    cages: Sequence[Cylinder],
    bounds: Bounds,
    rng: np.random.Generator,
    n: int = 2000,
    margin: float = DEFAULT_MARGIN,
) -> dict[str, float]:
    """CPU time per validity call (s) of every checker, on ``n`` random points/segments in 3-D.

    OMPL's entries time ``SpaceInformation.isValid`` / ``checkMotion`` called from Python, so a
    Python-to-C++ call sits on top of OMPL's C++-to-Python callback (an upper bound of what a
    call costs inside a planner); ``ompl noop state`` is that round trip with a checker that
    returns True; ``ompl cpu-time termination check`` is one evaluation of the budget condition
    once the wall budget is spent (see :func:`_cpu_deadline`). ``ours segment`` is
    :func:`~aquachat.guidance.geometry.segment_is_free` as our planner calls it (Python, no
    trampoline).
    """
    from aquachat.guidance.geometry import segment_is_free

    infl = cylinder_arrays(inflate_all(cages, margin))
    tuples = [tuple(map(float, row)) for row in infl]
    pts = bounds.sample(rng, n + 1)
    q = Query(tuple(pts[0]), tuple(pts[1]), bounds, "3d")  # type: ignore[arg-type]
    out: dict[str, float] = {}
    segs = [(tuple(map(float, pts[k])), tuple(map(float, pts[k + 1]))) for k in range(n)]
    it = itertools.cycle(segs)
    out["ours segment"] = _timed_calls(lambda: segment_is_free(*next(it), tuples), n)
    for checker in CHECKERS:
        setup = _ompl_setup(q, "RRTstar", infl, checker, 0.1, itertools.count())
        state_s, motion_s = _ompl_call_costs(setup, pts, n)
        out[f"ompl {checker} state"] = state_s
        out[f"ompl {checker} motion"] = motion_s
    ptc, _ = _cpu_deadline(1e9, itertools.count(), wall_first=False)
    out["ompl cpu-time termination check"] = _timed_calls(ptc.eval, n)  # type: ignore[attr-defined]
    noop = _ompl_setup(q, "RRTstar", np.zeros((0, 5)), "python", 0.1, itertools.count())
    noop.ss.setStateValidityChecker(lambda s: True)
    st0 = noop.space.allocState()
    out["ompl noop state"] = _timed_calls(lambda: noop.si.isValid(st0), n)
    return out


# -------------------------------------------------------------------------------- summaries
@dataclass(frozen=True)
class RowSummary:
    """One planner configuration on one section: lengths over the lower bound of each query.

    ``solved``: fraction with a valid final path; ``ratio_*`` over the solved queries (``nan``
    when none) to the lower bound, ``upper_*`` to the upper bound (the best known length: below 1
    only where a planner beat the constant-depth optimum); ``cpu_ms``: median total CPU (ms);
    ``checks``/``ptc``: median callbacks per query.
    """

    planner: str
    budget_ms: float
    section: str
    n: int
    solved: float
    ratio_med: float
    ratio_max: float
    upper_med: float
    upper_max: float
    raw_ratio_med: float
    cpu_ms: float
    simplify_ms: float
    checks: float
    ptc: float


def _stat(values: Sequence[float], fn: Callable[[NDArray[np.float64]], float]) -> float:
    a = np.asarray([v for v in values if math.isfinite(v)], dtype=float)
    return float(fn(a)) if a.size else math.nan


def summarise(
    runs: Sequence[PlannerRun], lower: Sequence[float], upper: Sequence[float] | None = None
) -> RowSummary:
    """Summary of the runs of one configuration on one section (``lower``, ``upper``: bounds per
    query index; ``upper`` defaults to ``lower``)."""
    r0 = runs[0]
    upper = lower if upper is None else upper
    ratio = [x.length / lower[x.query] for x in runs]
    to_upper = [x.length / upper[x.query] for x in runs]
    raw = [x.raw_length / lower[x.query] for x in runs]
    checks = [float(x.checks) for x in runs if x.checks >= 0]
    return RowSummary(
        planner=r0.planner,
        budget_ms=r0.budget_s * 1e3,
        section=r0.section,
        n=len(runs),
        solved=float(np.mean([x.valid and math.isfinite(x.length) for x in runs])),
        ratio_med=_stat(ratio, np.median),
        ratio_max=_stat(ratio, np.max),
        upper_med=_stat(to_upper, np.median),
        upper_max=_stat(to_upper, np.max),
        raw_ratio_med=_stat(raw, np.median),
        cpu_ms=float(np.median([x.total_cpu_s for x in runs])) * 1e3,
        simplify_ms=float(np.median([x.simplify_cpu_s for x in runs])) * 1e3,
        checks=float(np.median(checks)) if checks else math.nan,
        ptc=float(np.median([x.ptc_calls for x in runs])),
    )


def paired_ratio(
    theirs: Sequence[PlannerRun], ours: Sequence[PlannerRun]
) -> tuple[float, float]:
    """Median over queries both solved of theirs/ours in length, and median theirs/ours in total
    CPU over all queries of the section (the runs matched by query index)."""
    by_q = {x.query: x for x in ours}
    lr = [x.length / by_q[x.query].length for x in theirs
          if math.isfinite(x.length) and math.isfinite(by_q[x.query].length)]
    cr = [x.total_cpu_s / by_q[x.query].total_cpu_s for x in theirs]
    return _stat(lr, np.median), _stat(cr, np.median)
