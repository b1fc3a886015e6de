""":func:`plan_exact`: choose the mode, solve, and write the plan with its bound and gap.

The exact mode (:class:`~aquachat.planning.exact.search.ExactSearch`) runs when the number of
(ROV, ordered cage sequence) pairs is at most :data:`EXACT_MAX_SEQUENCES`; otherwise, or when
it runs out of time before finding a plan, the heuristic mode
(:class:`~aquachat.planning.exact.heuristic.Heuristic`) with the lower bound of
:func:`~aquachat.planning.exact.bounds.assignment_bound`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from aquachat.planning.exact.bounds import assignment_bound
from aquachat.planning.exact.heuristic import Heuristic
from aquachat.planning.exact.problem import InfeasibleMission, Problem, RovSpec, precheck
from aquachat.planning.exact.routes import SolvedRoute, node_point, route_nodes
from aquachat.planning.exact.search import Clock, ExactSearch, TooLarge
from aquachat.planning.grammar import format_battery_status, format_thruster_status
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import DIRECTIONS, Action, InspectNet, MoveTo, Plan, RovPlan
from aquachat.planning.rollout import rollout
from aquachat.world.models import Scenario

__all__ = ["EXACT_MAX_SEQUENCES", "ExactResult", "plan_exact"]

#: Largest number of (ROV, ordered cage sequence) pairs the exact mode enumerates. Tests force
#: the heuristic mode by patching this attribute of this module (``planner``).
EXACT_MAX_SEQUENCES: int = 40_000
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
        A proven lower bound of the least total distance of any valid plan (m).
    gap : float
        ``(total - lower_bound) / total`` (0 when total is 0).
    optimal : bool
        True when the gap is at most 1e-6 (proven optimal).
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
    """Number of (ROV, ordered cage sequence) pairs the exact mode would enumerate."""
    n_seq = 0
    for rv in P.rovs:
        if rv.inspects:
            a = len(rv.allowed)
            if rv.exclusive:
                n_seq += math.factorial(len(rv.required))
            else:
                n_seq += sum(math.comb(a, k) * math.factorial(k) for k in range(a + 1))
    return n_seq


def _solve(P: Problem, clock: Clock) -> tuple[list[SolvedRoute], float, str, int]:
    """Routes (one per ROV), lower bound (m), method and nodes explored."""
    nodes = 0
    if _ordered_sequence_count(P) <= EXACT_MAX_SEQUENCES:
        search = ExactSearch(P, clock)
        try:
            got = search.run()
        except TooLarge:
            got = None
            search.complete = False
        nodes = search.nodes
        if got is not None:
            return got[0], got[1], "exact", nodes
        if search.complete:
            raise InfeasibleMission(
                "no assignment of the cages keeps every ROV's battery at or above "
                f"{P.rules.min_battery:g} % (move_cost_per_m = {P.move_cost_per_m:g}): "
                + "; ".join(P.describe_rov(rv) for rv in P.rovs))
    heur = Heuristic(P, clock)
    routes = heur.run()
    nodes += heur.moves
    return routes, assignment_bound(P, clock.deadline, now=clock.now), "heuristic", nodes


def _assemble(P: Problem, routes: list[SolvedRoute], lower: float, method: str, nodes: int,
              clock: Clock) -> ExactResult:
    """The plan of the routes, its rollout distances and battery, gap and explanation."""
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
    status = (f"proven optimal (lower bound {lower:.3f} m)" if optimal else
              f"lower bound {lower:.3f} m, gap {100 * gap:.3g} %")
    explanation = (
        "Vehicles: " + "; ".join(P.describe_rov(rv) for rv in P.rovs) + ". Plan: "
        + "; ".join(texts) + f". Total travel {total:.3f} m, makespan {makespan:.3f} m, "
        + status + f", {method} search, {nodes} nodes."
    )
    return ExactResult(
        plan=Plan(rov_plans),
        total_distance_m=total,
        per_rov_distance_m=per_rov,
        makespan_m=makespan,
        lower_bound_m=lower,
        gap=gap,
        optimal=optimal,
        nodes_explored=nodes,
        wall_time_s=clock.now() - clock.t0,
        explanation=explanation,
        method=method,
        final_battery=final_bat,
    )


def plan_exact(scenario: Scenario, intent: MissionIntent | None = None, *,
               time_limit_s: float = 10.0, minimize_dockings: bool = True,
               clock: Callable[[], float] = time.perf_counter) -> ExactResult:
    """The valid plan of least total travel distance for a world and a mission intent.

    Parameters
    ----------
    scenario : Scenario
        The world.
    intent : MissionIntent, optional
        What must be done; default :meth:`MissionIntent.inspect_all`.
    time_limit_s : float
        Time budget (s), > 0. The exact mode stops at the limit with its best plan and a
        valid lower bound; the heuristic mode uses it for local search.
    minimize_dockings : bool
        When True (default) and ``move_cost_per_m == 0``, the fleet's number of intermediate
        dockings is minimised first and the distance second (RULES soft rule "no docking that
        is not needed", read at mission level: CASES S2 docks only at the end); the bound and
        ``optimal`` then refer to plans with that least number of dockings. False: distance
        only.
    clock : callable
        Time source (s) every time check reads; default the wall clock
        (:func:`time.perf_counter`). Tests pass a fake clock to check the time limit.

    Returns
    -------
    ExactResult

    Raises
    ------
    InfeasibleMission
        No plan passes the hard rules (the reason names the ROV/cage and the limit).
    ValueError
        ``time_limit_s`` is not a positive finite number.
    """
    if not (isinstance(time_limit_s, int | float) and math.isfinite(time_limit_s)
            and time_limit_s > 0):
        raise ValueError(f"time_limit_s = {time_limit_s!r}: must be a finite number > 0 s")
    budget = Clock(float(time_limit_s), clock)
    if intent is None:
        intent = MissionIntent.inspect_all(scenario)
    P = Problem(scenario, intent, bool(minimize_dockings))
    precheck(P)
    routes, lower, method, nodes = _solve(P, budget)
    return _assemble(P, routes, lower, method, nodes, budget)
