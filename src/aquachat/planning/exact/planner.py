""":func:`plan_exact`: choose the mode, solve, and write the plan with its bound and gap.

Budgets. Before anything is allocated the memory the planner would need is estimated from the
sizes (cages, ROVs, stations, and for the exact mode the number of ordered sequences):

- worlds of at most :data:`DENSE_MAX_CAGES` cages whose dense leg tables and search structures
  fit the memory budget use the dense tables: the exact mode
  (:class:`~aquachat.planning.exact.search.ExactSearch`) when the number of (ROV, ordered cage
  sequence) pairs is at most :data:`EXACT_MAX_SEQUENCES`; otherwise, or when it runs out of
  time before finding a plan, the heuristic mode
  (:class:`~aquachat.planning.exact.heuristic.Heuristic`) with the lower bound of
  :func:`~aquachat.planning.exact.bounds.assignment_bound`;
- larger worlds, or when the dense estimate exceeds the budget, or when the dense modes'
  clock-free work (:func:`dense_seconds`) would take more than half the time limit, the scale
  mode
  (:class:`~aquachat.planning.exact.scale.ScaleHeuristic`, ``O(n log n)`` time and
  ``O(n (#ROVs + #stations))`` memory) with the bound of
  :func:`~aquachat.planning.exact.scale.scale_bound`;
- when even the scale mode's estimate exceeds the budget, :class:`PlanningBudgetExceeded` is
  raised before any allocation (the message names the limit and the estimate).

The deadline is read in every phase (table building, search, construction, local search,
refinement, bounds); when it passes, the best valid plan found so far is returned, marked
``stopped_by = "time limit"`` with the phase in ``stopped_in`` (never proven optimal unless the
bound closes the gap). The scale mode always completes its ``O(n log n)`` construction, so a
valid plan exists shortly after the sizes allow.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

from aquachat.planning.exact.balance import balance_makespan
from aquachat.planning.exact.bounds import (
    assignment_bound,
    makespan_average_bound,
    makespan_count_bound,
)
from aquachat.planning.exact.colgen import colgen_trip_bound
from aquachat.planning.exact.heuristic import Heuristic
from aquachat.planning.exact.objective import (
    DEFAULT_OBJECTIVE,
    OBJECTIVES,
    ObjectiveModel,
    TimingModel,
    makespan_tolerance,
    objective_model,
)
from aquachat.planning.exact.problem import (
    InfeasibleMission,
    Problem,
    RovSpec,
    dense_table_bytes,
    lazy_row_bytes,
    precheck,
)
from aquachat.planning.exact.routes import SolvedRoute, node_point, route_nodes
from aquachat.planning.exact.scale import ScaleHeuristic, scale_bound, scale_bytes
from aquachat.planning.exact.search import MAX_SPLITS, Clock, ExactSearch, TooLarge
from aquachat.planning.grammar import format_battery_status, format_thruster_status
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import DIRECTIONS, Action, InspectNet, MoveTo, Plan, RovPlan
from aquachat.planning.rollout import rollout
from aquachat.world.models import DEFAULT_STANDOFF_M, Scenario

__all__ = [
    "DEFAULT_MEMORY_LIMIT_MB",
    "DENSE_MAX_CAGES",
    "DENSE_SECONDS_PER_UNIT",
    "EXACT_MAX_SEQUENCES",
    "ExactResult",
    "MemoryPlan",
    "PlanningBudgetExceeded",
    "dense_seconds",
    "memory_plan",
    "nominal_optimality",
    "plan_exact",
]

#: Largest number of (ROV, ordered cage sequence) pairs the exact mode enumerates. Tests force
#: the heuristic mode by patching this attribute of this module (``planner``).
EXACT_MAX_SEQUENCES: int = 40_000
#: Share of the time limit the heuristic mode's route-based bound may use (it runs first).
BOUND_SHARE = 0.4
#: Makespan objective in the heuristic mode: share of the time left after the bound at which
#: the distance heuristic's search ends (its finish follows, without the polish) ...
MAKESPAN_SEARCH_SHARE = 0.35
#: ... and at which the makespan balancing (relocations, exchanges) stops.
MAKESPAN_BALANCE_SHARE = 0.9
#: ... the makespan annealing after the first balancing stopping at this share.
MAKESPAN_ANNEAL_SHARE = 0.8
_POLISH_ROUNDS = 4  # most polish-then-rebalance rounds after the makespan balancing
#: Most cages of a world planned with the dense ``n x n`` leg tables (exact and heuristic
#: modes); larger worlds use the scale mode.
DENSE_MAX_CAGES: int = 150
#: Default memory budget of :func:`plan_exact` (MiB): the planner's own structures, not the
#: Python process (about 150 MiB with numpy, scipy and pydantic loaded).
DEFAULT_MEMORY_LIMIT_MB: float = 2048.0
#: Estimated seconds per unit of the dense modes' unchecked work (``n^2 (n / 3 + 8 #stations)``
#: leg evaluations: tables, cheapest insertion, assignment bound), measured on the shared
#: development machine; the dense modes run only when this estimate is at most half the limit.
DENSE_SECONDS_PER_UNIT: float = 1e-6
_MIB = 1024 * 1024
_LAZY_ROWS_MAX = 8  # most lazy leg rows kept in the scale mode (it does not read them)
_OPT_RTOL = 1e-6  # relative gap at or below which a plan counts as proven optimal
_COORD_DECIMALS = 6  # decimals of the written x, y coordinates (m)


@dataclass(frozen=True)
class ExactResult:
    """What :func:`plan_exact` returns.

    Attributes
    ----------
    plan : Plan
        The plan (every ROV of the world, in world order).
    total_distance_m : float
        Sum of the per-ROV travel distances (m), as :func:`~aquachat.planning.rollout.rollout`
        computes them for this plan.
    per_rov_distance_m : dict
        ROV id -> travel distance (m).
    makespan_m : float
        Largest per-ROV distance (m): the mission-time proxy used to break ties.
    lower_bound_m : float
        A proven lower bound of the least total distance of any valid plan whose inspection
        points lie on the nominal standoff circle (m; :attr:`standoff_m`).
    gap : float
        ``(total - lower_bound) / total`` (0 when total is 0).
    optimal : bool
        True when the gap is at most 1e-6: proven optimal **at the nominal standoff**
        (:attr:`standoff_m`, :attr:`optimal_at`). The validator accepts a standoff within
        ``standoff_tolerance`` of it (3.0 +- 0.1 m by default), and plans with points nearer
        the band's inner edge can be shorter (0.34-0.42 % on the paper cases at 3.0999 m); the
        planner never plans at the band's edge, so no claim is made over the band.
    nodes_explored : int
        Discrete sequences scored plus routes refined (exact mode) or moves tried (heuristic).
    wall_time_s : float
        Time of the call (s), on the clock :func:`plan_exact` was given (wall clock by default).
    explanation : str
        One paragraph on why the plan looks as it does.
    method : str
        ``"exact"`` or ``"heuristic"``.
    final_battery : dict
        ROV id -> level on arrival at the final station (percent).
    stopped_by : str
        ``""`` when no budget cut the planning short; ``"time limit"`` when the deadline
        passed (the plan is the best valid one found so far); ``"memory budget"`` when the
        dense tables would not fit (the scale mode planned instead).
    stopped_in : str
        The phase the budget cut short (``"tables"``, ``"exact search"``, ``"local search"``,
        ``"large-neighbourhood search"``, ``"polish"``, ``"2-opt"``, ``"refine"``,
        ``"lower bound"``; ``"dense tables"`` when the dense modes would not fit the memory
        budget or half the time limit and the scale mode planned), or ``""``.
    memory_limit_mb : float
        The memory budget (MiB).
    memory_estimate_mb : float
        The planner's estimate of its peak memory in the mode it ran (MiB).
    phase_s : dict
        Phase -> wall time (s, :func:`time.perf_counter`, not the injected clock).
    objective : str
        What was minimised after the dockings: ``"makespan"`` (:func:`plan_exact`'s default),
        ``"distance"`` or ``"energy"`` (:mod:`~aquachat.planning.exact.objective`). With
        another objective than distance, ``lower_bound_m``/``gap`` stay the distance's (a
        weaker bound: the least sum of leg bounds in the exact mode) and ``optimal`` refers to
        the objective.
    objective_value : float
        The plan's value of the objective (``objective_unit``).
    objective_lower_bound : float
        A proven lower bound of the objective over the valid plans with the least dockings.
    objective_gap : float
        ``(value - bound) / value`` (0 when the value is 0).
    objective_unit : str
        ``"m"``, ``"s"`` or ``"Wh"``.
    makespan_s : float
        Mission completion time of the plan in the objective's timing model (s).
    energy_wh : float
        Fleet energy of the plan in the objective's energy model (Wh).
    makespan_tolerance_s : float
        The makespan tolerance the plan was chosen with (s): 0 unless the exact mode minimised
        the makespan with one. Then the plan is the least-travel one among the fewest-docking
        plans of makespan at most :attr:`least_makespan_s` + the tolerance, and
        :attr:`optimal` means both are proven: ``least_makespan_s`` is the least makespan
        (its bound, :attr:`objective_lower_bound`, meets it) and no plan within the tolerance
        travels less (:attr:`objective_gap` is the plan's makespan above that bound,
        tolerance included).
    least_makespan_s : float
        With a tolerance: the least makespan the exact search found (s, its own leg lengths);
        nan without one.
    """

    plan: Plan
    total_distance_m: float
    per_rov_distance_m: dict[str, float]
    makespan_m: float
    lower_bound_m: float
    gap: float
    optimal: bool
    nodes_explored: int
    wall_time_s: float
    explanation: str
    method: str = "exact"
    final_battery: dict[str, float] = field(default_factory=dict)
    stopped_by: str = ""
    stopped_in: str = ""
    memory_limit_mb: float = DEFAULT_MEMORY_LIMIT_MB
    memory_estimate_mb: float = 0.0
    phase_s: dict[str, float] = field(default_factory=dict)
    objective: str = "distance"
    objective_value: float = math.nan
    objective_lower_bound: float = math.nan
    objective_gap: float = math.nan
    objective_unit: str = "m"
    makespan_s: float = math.nan
    energy_wh: float = math.nan
    standoff_m: float = DEFAULT_STANDOFF_M
    makespan_tolerance_s: float = 0.0
    least_makespan_s: float = math.nan

    @property
    def optimal_at(self) -> dict[str, float]:
        """Where :attr:`optimal` and the lower bounds hold: ``{"standoff_m": nominal
        standoff}`` (m), the circle every planned inspection point is on."""
        return {"standoff_m": self.standoff_m}

    @property
    def optimality(self) -> str:
        """``"optimal at the nominal standoff 3.0 m"`` when proven optimal, else ``"not proven
        optimal"``."""
        return (nominal_optimality(self.standoff_m) if self.optimal
                else "not proven optimal")


def nominal_optimality(standoff_m: float) -> str:
    """The words of a proven optimum: ``"optimal at the nominal standoff 3.0 m"`` (standoff
    in m)."""
    return f"optimal at the nominal standoff {float(standoff_m)} m"


class PlanningBudgetExceeded(RuntimeError):
    """The planner cannot plan within its budget; nothing was allocated.

    Attributes
    ----------
    limit : str
        ``"memory"``.
    needed_mb, limit_mb : float
        Estimated need and the budget (MiB).
    reason : str
        The message (names the limit, the sizes and the estimate).
    """

    def __init__(self, limit: str, needed_mb: float, limit_mb: float, reason: str):
        self.limit, self.needed_mb, self.limit_mb, self.reason = (limit, needed_mb, limit_mb,
                                                                  reason)
        super().__init__(reason)


@dataclass(frozen=True)
class MemoryPlan:
    """How :func:`plan_exact` fits its memory budget (see :func:`memory_plan`).

    Attributes
    ----------
    dense : bool
        Dense leg tables (exact/heuristic modes) rather than the scale mode.
    dense_mb, scale_mb : float
        Estimated peak of each (MiB; ``dense_mb`` is inf beyond :data:`DENSE_MAX_CAGES`).
    lazy_rows : int
        Lazy leg rows kept in the scale mode.
    limit_mb : float
        The budget (MiB).
    """

    dense: bool
    dense_mb: float
    scale_mb: float
    lazy_rows: int
    limit_mb: float


def _dense_bytes(n: int, nr: int, ns: int, n_seq: int) -> int:
    """Estimated peak (bytes) of the dense modes: the leg tables, the heuristic's centre
    distances (``24 n^2``) and the bounds' successor matrices and LP (about 220 B per edge of
    a ``(2n + #ROVs)^2`` matrix); the exact mode adds its sequence tables and work splits."""
    size = 2 * n + nr
    total = dense_table_bytes(n, ns) + 24 * n * n + 220 * size * size
    if n_seq <= EXACT_MAX_SEQUENCES:
        total += n_seq * (300 + 32 * ns) + MAX_SPLITS * (164 + 80 * nr)
    return total


def memory_plan(n_cages: int, n_rovs: int, n_stations: int, limit_mb: float,
                n_sequences: int | None = None) -> MemoryPlan:
    """Choose dense tables or the scale mode for a budget of ``limit_mb`` MiB.

    Parameters
    ----------
    n_cages, n_rovs, n_stations : int
        Sizes.
    limit_mb : float
        Memory budget (MiB).
    n_sequences : int, optional
        Ordered sequences the exact mode would enumerate (None: not known yet; the dense
        estimate then assumes the heuristic mode).

    Returns
    -------
    MemoryPlan

    Raises
    ------
    PlanningBudgetExceeded
        Even the scale mode would need more than ``limit_mb``.
    """
    n, nr, ns = int(n_cages), int(n_rovs), int(n_stations)
    limit = float(limit_mb) * _MIB
    row = lazy_row_bytes(n)
    scale_min = scale_bytes(n, nr, ns) + row
    if scale_min > limit:
        raise PlanningBudgetExceeded(
            "memory", scale_min / _MIB, float(limit_mb),
            f"the planner needs about {scale_min / _MIB:.1f} MiB for {n} cages, {nr} ROVs and "
            f"{ns} stations even in its scale mode, over the memory budget of "
            f"{float(limit_mb):g} MiB; raise the budget or plan fewer cages")
    rows = int(max(1, min(_LAZY_ROWS_MAX, n, (limit - scale_min) // max(1, 4 * row) + 1)))
    scale_b = scale_bytes(n, nr, ns) + rows * row
    seq = EXACT_MAX_SEQUENCES + 1 if n_sequences is None else int(n_sequences)
    dense_b = _dense_bytes(n, nr, ns, seq) if n <= DENSE_MAX_CAGES else math.inf
    return MemoryPlan(dense_b <= limit, dense_b / _MIB, scale_b / _MIB, rows, float(limit_mb))


def dense_seconds(n_cages: int, n_stations: int) -> float:
    """Estimated time (s) of the dense modes' work that reads no clock (leg tables, cheapest
    insertion, assignment bound): :data:`DENSE_SECONDS_PER_UNIT` per unit of
    ``n^2 (n / 3 + 8 n_stations)``."""
    n = float(n_cages)
    return DENSE_SECONDS_PER_UNIT * n * n * (n / 3.0 + 8.0 * n_stations)


class _OutOfTime(Exception):
    """The deadline passed while the dense tables were built."""


def _round(v: float) -> float:
    out = round(float(v), _COORD_DECIMALS)
    return 0.0 if out == 0 else out


def _actions(P: Problem, rv: RovSpec, rt: SolvedRoute) -> tuple[Action, ...]:
    """The plan actions of a solved route (empty when the ROV stays at its station)."""
    if rt.final is None:
        return ()
    nodes = route_nodes(P, rv, rt.stops, rt.final)
    thetas = rt.thetas if len(rt.thetas) == len(nodes) else (math.nan,) * len(nodes)
    acts: list[Action] = []
    for k, st in enumerate(rt.stops, start=1):
        if st.cage is None:
            assert st.station is not None
            sx, sy = P.station_xy[st.station]
            acts.append(MoveTo(P.station_ids[st.station], _round(sx), _round(sy), 0.0))
        else:
            x, y, zi, _ = node_point(nodes[k], thetas[k])
            cid = P.cage_ids[st.cage]
            acts.append(MoveTo(cid, _round(x), _round(y), float(zi)))
            acts.append(InspectNet(cid, DIRECTIONS[st.direction], "standard",
                                   float(P.rules.standoff)))
    sx, sy = P.station_xy[rt.final]
    acts.append(MoveTo(P.station_ids[rt.final], _round(sx), _round(sy), 0.0))
    return tuple(acts)


def _describe_route(rv: RovSpec, actions: Sequence[Action], level: float) -> str:
    if not actions:
        return f"{rv.id} stays at its station"
    parts = []
    for i, a in enumerate(actions):
        if isinstance(a, InspectNet):
            parts.append(f"inspects {a.target} {a.direction}")
        elif isinstance(a, MoveTo) and a.is_docking:
            parts.append(("ends at " if i == len(actions) - 1 else "recharges at ") + a.target)
    return f"{rv.id} " + ", ".join(parts) + f" ({format_battery_status(level)} left)"


def _ordered_sequence_count(P: Problem) -> int:
    """Number of (ROV, ordered cage sequence) pairs the exact mode would enumerate (any number
    above :data:`EXACT_MAX_SEQUENCES` once the count passes it: the sum stops there)."""
    n_seq = 0
    cap = EXACT_MAX_SEQUENCES
    for rv in P.rovs:
        if rv.inspects:
            a = len(rv.allowed)
            if rv.exclusive:
                k = len(rv.required)
                n_seq += math.factorial(k) if k <= 12 else cap + 1
            else:
                term = 1  # a! / (a - k)! for k = 0, 1, ...
                for k in range(a + 1):
                    n_seq += term
                    if n_seq > cap:
                        break
                    term *= a - k
        if n_seq > cap:
            return n_seq
    return n_seq


@dataclass
class _Budget:
    """What the budgets did during one :func:`plan_exact` call (filled as it goes)."""

    memory: MemoryPlan
    stopped_by: str = ""
    stopped_in: str = ""
    phase_s: dict[str, float] = field(default_factory=dict)
    objective: ObjectiveModel | None = None
    objective_lower: float = math.nan
    model: ObjectiveModel | None = None
    makespan_tolerance_s: float = 0.0  # asked for (s); applied by the exact search only
    least_makespan_s: float = math.nan
    tolerance_proven: bool | None = None  # None: no tolerance applied

    def stop(self, by: str, phase: str) -> None:
        """Record the first budget stop."""
        if not self.stopped_by and phase:
            self.stopped_by, self.stopped_in = by, phase

    def timed(self, phase: str, t0: float) -> None:
        """Add the wall time since ``t0`` (:func:`time.perf_counter`) to ``phase``."""
        self.phase_s[phase] = self.phase_s.get(phase, 0.0) + time.perf_counter() - t0


def _dockings(routes: list[SolvedRoute]) -> int:
    """Intermediate dockings of a plan's routes (the stops at a station)."""
    return sum(1 for rt in routes for st in rt.stops if st.cage is None)


def _solve(P: Problem, clock: Clock,
           budget: _Budget | None = None) -> tuple[list[SolvedRoute], float, str, int]:
    """Routes (one per ROV), lower bound (m), method and nodes explored (dense tables)."""
    budget = budget if budget is not None else _Budget(memory_plan(0, 0, 0, math.inf))
    nodes = 0
    t0 = time.perf_counter()
    obj = budget.objective
    if _ordered_sequence_count(P) <= EXACT_MAX_SEQUENCES:
        search = ExactSearch(P, clock, obj, budget.makespan_tolerance_s)
        try:
            got = search.run()
        except TooLarge:
            got = None
            search.complete = False
        nodes = search.nodes
        budget.timed("exact search", t0)
        if search.timed_out:
            budget.stop("time limit", "exact search")
        if got is not None:
            if search.makespan_tolerance_s > 0:
                budget.least_makespan_s = search.least_value
                budget.tolerance_proven = search.tolerance_proven(_OPT_RTOL)
            if search.objective is not None:
                budget.objective_lower = got[1]
                return got[0], search.distance_lower, "exact", nodes
            return got[0], got[1], "exact", nodes
        if search.complete:
            raise InfeasibleMission(
                "no assignment of the cages keeps every ROV's battery at or above "
                f"{P.rules.min_battery:g} % (move_cost_per_m = {P.move_cost_per_m:g}): "
                + "; ".join(P.describe_rov(rv) for rv in P.rovs))
    t0 = time.perf_counter()  # the route-based bound (issue 14) first, within its own share
    cap = clock.at_share(BOUND_SHARE)
    trips = colgen_trip_bound(P, check=lambda: clock.now() > cap)
    trip_lower = trips.bound
    budget.timed("lower bound", t0)
    t0 = time.perf_counter()
    rest = clock.rest()  # the heuristic's shares are of the time the bound left
    by_max = obj is not None and obj.uses_max
    heur = (Heuristic(P, rest, search_share=MAKESPAN_SEARCH_SHARE, polish_share=None)
            if by_max else Heuristic(P, rest, search_share=0.7))
    routes = heur.run()
    nodes += heur.moves
    budget.stop("time limit", heur.stopped_in)
    if obj is not None and by_max:  # the distance plan, then the makespan balanced
        share = rest.at_share(MAKESPAN_BALANCE_SHARE)
        routes = balance_makespan(P, routes, obj, stop=lambda: clock.now() > share)
        routes = heur.anneal_makespan(routes, obj, rest.at_share(MAKESPAN_ANNEAL_SHARE))
        routes = balance_makespan(P, routes, obj, stop=lambda: clock.now() > share)
        for _ in range(_POLISH_ROUNDS):  # exact re-solution of the short routes, rebalanced
            polished = heur.polish(routes, share)
            if all(a.length >= b.length - 1e-9 for a, b in zip(polished, routes, strict=True)):
                break
            routes = balance_makespan(P, polished, obj, stop=lambda: clock.now() > share)
    budget.timed("heuristic", t0)
    t0 = time.perf_counter()
    lower = max(trip_lower, assignment_bound(  # capacity cuts only without the trip bound
        P, None if math.isfinite(trip_lower) else clock.deadline, now=clock.now))
    if obj is not None:
        budget.objective_lower = obj.fleet_bound(P, lower)
        if obj.name == "makespan":  # the fleet's time shared evenly: travel, legs, helices
            budget.objective_lower = max(budget.objective_lower,
                                         makespan_average_bound(P, obj, lower),
                                         makespan_count_bound(P, obj, _dockings(routes), trips))
    budget.timed("lower bound", t0)
    return routes, lower, "heuristic", nodes


def _solve_scale(P: Problem, clock: Clock,
                 budget: _Budget) -> tuple[list[SolvedRoute], float, str, int]:
    """Routes, lower bound (m), method and moves of the scale mode."""
    t0 = time.perf_counter()
    heur = ScaleHeuristic(P, clock)
    routes = heur.run()
    budget.stop("time limit", heur.stopped_in)
    budget.timed("scale heuristic", t0)
    t0 = time.perf_counter()
    lower = scale_bound(P, check=clock.over)
    obj = budget.objective
    if obj is not None:
        budget.objective_lower = obj.fleet_bound(P, lower)
        if obj.name == "makespan":
            budget.objective_lower = max(budget.objective_lower,
                                         makespan_count_bound(P, obj, _dockings(routes)))
    budget.timed("lower bound", t0)
    return routes, lower, "scale", heur.moves


def _budget_text(budget: _Budget, clock: Clock, n_cages: int, n_stations: int) -> str:
    """The explanation's sentence on a budget stop (empty when none)."""
    limit = clock.deadline - clock.t0
    if budget.stopped_by == "time limit" and budget.stopped_in == "dense tables":
        return (f" The dense tables and search would take about "
                f"{dense_seconds(n_cages, n_stations):.3g} s, over half the {limit:g} s time "
                "limit: planned in the scale mode instead, not proven optimal.")
    if budget.stopped_by == "time limit":
        return (f" Stopped by the {limit:g} s time limit in the {budget.stopped_in} phase: "
                "the best valid plan found so far, not proven optimal.")
    if budget.stopped_by == "memory budget":
        mem = budget.memory
        return (f" The dense leg tables would need about {mem.dense_mb:.1f} MiB, over the "
                f"{mem.limit_mb:g} MiB memory budget: planned in the scale mode instead "
                f"(about {mem.scale_mb:.1f} MiB), not proven optimal.")
    return ""


def _assemble(P: Problem, routes: list[SolvedRoute], lower: float, method: str, nodes: int,
              clock: Clock, budget: _Budget | None = None) -> ExactResult:
    """The plan of the routes, its rollout distances and battery, gap and explanation."""
    t_start = time.perf_counter()
    rov_plans: dict[str, RovPlan] = {}
    per_rov: dict[str, float] = {}
    final_bat: dict[str, float] = {}
    texts = []
    for rv, rt in zip(P.rovs, routes, strict=True):
        acts = _actions(P, rv, rt)
        ro = rollout(P.scenario, rv.id, acts, start_battery=rv.start_battery)
        level = ro.steps[-1].battery_on_arrival if ro.steps else rv.start_battery
        per_rov[rv.id] = ro.total_distance_m
        final_bat[rv.id] = level
        rov_plans[rv.id] = RovPlan(
            acts, format_battery_status(level), format_thruster_status(rv.failed_thrusters)
        )
        texts.append(_describe_route(rv, acts, level))
    total = math.fsum(per_rov.values())
    lower = min(lower, total)
    gap = 0.0 if total <= 0 else max(0.0, (total - lower) / total)
    optimal = method == "exact" and gap <= _OPT_RTOL
    makespan = max(per_rov.values(), default=0.0)
    wall = clock.now() - clock.t0
    if budget is None:
        budget = _Budget(memory_plan(0, 0, 0, math.inf))
    if wall > clock.deadline - clock.t0 and method != "exact":
        budget.stop("time limit", "lower bound")
    status = (f"proven {nominal_optimality(P.standoff_m)} (lower bound {lower:.3f} m)"
              if optimal else
              f"lower bound {lower:.3f} m, gap {100 * gap:.3g} %")
    explanation = (
        "Vehicles: " + "; ".join(P.describe_rov(rv) for rv in P.rovs) + ". Plan: "
        + "; ".join(texts) + f". Total travel {total:.3f} m, makespan {makespan:.3f} m, "
        + status + f", {method} search, {nodes} nodes."
        + _budget_text(budget, clock, P.n_cages, P.n_stations)
    )
    budget.timed("assemble", t_start)
    mem = budget.memory
    est = mem.dense_mb if mem.dense else mem.scale_mb
    model = budget.model if budget.model is not None else objective_model(P)
    values = {name: _plan_value(P, replace(model, name=name), rov_plans, per_rov)
              for name in OBJECTIVES}
    value = values[model.name]
    if model.name == "distance":
        obj_lower = lower
    else:
        obj_lower = min(budget.objective_lower, value)
        if not math.isfinite(obj_lower):
            obj_lower = model.fleet_bound(P, lower)
        optimal = (method == "exact" and P.count_mode
                   and value - obj_lower <= _OPT_RTOL * value)
        if budget.tolerance_proven is not None:  # least makespan, then least travel within tol
            optimal = method == "exact" and P.count_mode and budget.tolerance_proven
    obj_gap = 0.0 if value <= 0 else max(0.0, (value - obj_lower) / value)
    if model.name != "distance":
        state = (f"proven {nominal_optimality(P.standoff_m)}" if optimal else
                 f"lower bound {obj_lower:.3f} {model.unit}, gap {100 * obj_gap:.3g} %")
        explanation += (f" Objective {model.name} (after the fewest dockings): "
                        f"{value:.3f} {model.unit}, {state}.")
        if budget.tolerance_proven is not None:
            explanation += (f" Least travel among the plans within the makespan tolerance "
                            f"{budget.makespan_tolerance_s:g} s of the least makespan "
                            f"{budget.least_makespan_s:.3f} s.")
    return ExactResult(
        plan=Plan(rov_plans),
        total_distance_m=total,
        per_rov_distance_m=per_rov,
        makespan_m=makespan,
        lower_bound_m=lower,
        gap=gap,
        optimal=optimal,
        nodes_explored=nodes,
        wall_time_s=wall,
        explanation=explanation,
        method=method,
        final_battery=final_bat,
        stopped_by=budget.stopped_by,
        stopped_in=budget.stopped_in,
        memory_limit_mb=mem.limit_mb,
        memory_estimate_mb=est if math.isfinite(est) else 0.0,
        phase_s=dict(budget.phase_s),
        objective=model.name,
        objective_value=value,
        objective_lower_bound=obj_lower,
        objective_gap=obj_gap,
        objective_unit=model.unit,
        makespan_s=values["makespan"],
        energy_wh=values["energy"],
        standoff_m=P.standoff_m,
        makespan_tolerance_s=(budget.makespan_tolerance_s
                              if budget.tolerance_proven is not None else 0.0),
        least_makespan_s=budget.least_makespan_s,
    )


def _plan_value(P: Problem, model: ObjectiveModel, rov_plans: dict[str, RovPlan],
                per_rov: dict[str, float]) -> float:
    """The fleet's value of a plan under ``model`` (per-ROV travel from the rollout)."""
    index = {c: i for i, c in enumerate(P.cage_ids)}
    vals = []
    for rv in P.rovs:
        acts = rov_plans[rv.id].actions
        moves = [a for a in acts if isinstance(a, MoveTo)]
        if not moves:
            vals.append(0.0)
            continue
        cages = [index[a.target] for a in acts if isinstance(a, InspectNet)]
        docks = sum(1 for a in moves[:-1] if a.is_docking)
        vals.append(model.route_value(rv, per_rov[rv.id], cages, docks, len(moves)))
    return model.aggregate(vals)


def plan_exact(scenario: Scenario, intent: MissionIntent | None = None, *,
               time_limit_s: float = 10.0, minimize_dockings: bool = True,
               memory_limit_mb: float = DEFAULT_MEMORY_LIMIT_MB,
               clock: Callable[[], float] = time.perf_counter,
               objective: str = DEFAULT_OBJECTIVE,
               timing: TimingModel | None = None,
               makespan_tolerance_s: float | None = None) -> ExactResult:
    """The valid plan of least mission completion time (default; or another ``objective``)
    for a world and a mission intent, among the plans with the fewest dockings.

    Parameters
    ----------
    scenario : Scenario
        The world.
    intent : MissionIntent, optional
        What must be done; default :meth:`MissionIntent.inspect_all`.
    time_limit_s : float
        Time budget (s), > 0, read in every phase. The exact mode stops at the limit with its
        best plan and a valid lower bound; the heuristic and scale modes share it among their
        steps. A plan cut short says so (``stopped_by``, ``stopped_in``, the explanation).
    minimize_dockings : bool
        When True (default) and ``move_cost_per_m == 0``, the fleet's number of intermediate
        dockings is minimised first and the ``objective`` second (RULES soft rule "no docking
        that is not needed", read at mission level: CASES S2 docks only at the end); the bound
        and ``optimal`` then refer to plans with that least number of dockings. False: the
        ``objective`` only.
    memory_limit_mb : float
        Memory budget of the planner's own structures (MiB), > 0; default
        :data:`DEFAULT_MEMORY_LIMIT_MB`. Estimated from the sizes before allocating
        (:func:`memory_plan`): dense tables when they fit, else the scale mode, else
        :class:`PlanningBudgetExceeded`.
    clock : callable
        Time source (s) every time check reads; default the wall clock
        (:func:`time.perf_counter`). Tests pass a fake clock to check the time limit.
    objective : {"makespan", "distance", "energy"}
        What is minimised after the dockings (:mod:`~aquachat.planning.exact.objective`):
        mission completion time of the timing model (default,
        :data:`~aquachat.planning.exact.objective.DEFAULT_OBJECTIVE`), total travel (what the
        paper minimises: pass ``"distance"`` to reproduce its figures), or fleet energy.
        The exact mode is exact for each in count mode; the heuristic and scale modes plan by
        distance and report the objective's value with a lower bound.
    timing : TimingModel, optional
        Speeds, helix and recharge times, powers of the makespan and energy objectives
        (default: :class:`~aquachat.planning.exact.objective.TimingModel`, the executor's
        defaults).
    makespan_tolerance_s : float, optional
        Makespan objective: among the fewest-docking plans whose makespan is at most the
        least one + this tolerance (s, >= 0), the exact mode returns the one of least total
        travel (ties to the sooner); ``optimal`` then means the least makespan and the least
        travel within the tolerance are both proven (:attr:`ExactResult.makespan_tolerance_s`).
        None: :data:`~aquachat.planning.exact.objective.DEFAULT_MAKESPAN_TOLERANCE_S` (5 s);
        0: the least makespan alone (ties to the smaller travel). The heuristic and scale
        modes do not apply it. Refused when > 0 with another objective.

    Returns
    -------
    ExactResult

    Raises
    ------
    InfeasibleMission
        No plan passes the hard rules (the reason names the ROV/cage and the limit).
    PlanningBudgetExceeded
        Even the scale mode would need more memory than ``memory_limit_mb``.
    ValueError
        ``time_limit_s`` or ``memory_limit_mb`` is not a positive finite number,
        ``objective`` is unknown, or ``makespan_tolerance_s`` is not a finite number >= 0 (or
        is > 0 with another objective than the makespan).
    """
    if not (isinstance(time_limit_s, int | float) and math.isfinite(time_limit_s)
            and time_limit_s > 0):
        raise ValueError(f"time_limit_s = {time_limit_s!r}: must be a finite number > 0 s")
    if not (isinstance(memory_limit_mb, int | float) and not isinstance(memory_limit_mb, bool)
            and math.isfinite(memory_limit_mb) and memory_limit_mb > 0):
        raise ValueError(
            f"memory_limit_mb = {memory_limit_mb!r}: must be a finite number > 0 MiB")
    if objective not in OBJECTIVES:
        raise ValueError(f"objective = {objective!r}: must be one of {', '.join(OBJECTIVES)}")
    tolerance_s = makespan_tolerance(makespan_tolerance_s, objective)
    clk = Clock(float(time_limit_s), clock)
    if intent is None:
        intent = MissionIntent.inspect_all(scenario)
    t0 = time.perf_counter()
    sizes = (len(intent.cages), len(scenario.rovs), len(scenario.docking_stations))
    mem = memory_plan(*sizes, memory_limit_mb)  # raises before anything is allocated
    P = Problem(scenario, intent, bool(minimize_dockings), lazy_rows=mem.lazy_rows)
    precheck(P)
    budget = _Budget(mem)
    budget.model = objective_model(P, objective, timing)
    budget.objective = budget.model if objective != "distance" else None
    budget.makespan_tolerance_s = tolerance_s
    if sizes[0] <= DENSE_MAX_CAGES:
        mem = memory_plan(*sizes, memory_limit_mb, _ordered_sequence_count(P))
        budget.memory = mem
        if dense_seconds(sizes[0], sizes[2]) > 0.5 * float(time_limit_s):
            budget.stop("time limit", "dense tables")
            budget.memory = mem = MemoryPlan(False, mem.dense_mb, mem.scale_mb,
                                             mem.lazy_rows, mem.limit_mb)
        elif mem.dense:
            def check() -> None:
                if clk.over():
                    raise _OutOfTime

            try:
                P.densify(check)
            except _OutOfTime:
                budget.stop("time limit", "tables")
                budget.memory = mem = MemoryPlan(False, mem.dense_mb, mem.scale_mb,
                                                 mem.lazy_rows, mem.limit_mb)
        else:
            budget.stop("memory budget", "dense tables")
    budget.timed("tables", t0)
    if P.dense:
        routes, lower, method, nodes = _solve(P, clk, budget)
    else:
        routes, lower, method, nodes = _solve_scale(P, clk, budget)
    return _assemble(P, routes, lower, method, nodes, clk, budget)
