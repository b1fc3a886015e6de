"""Side by side with the field's routing solvers: our exact planner against OR-Tools routing and
PyVRP on the same instances (issue 14, item 3).

What is the same for every solver
---------------------------------
- **Instances.** :func:`benchmark_instances`: the exact planner's random worlds
  (:func:`~aquachat.planning.exact.instances.random_instance`) at 3 x 6 x 2, 2 x 7 x 2 and
  10 x 50 x 4 (ROVs x cages x stations) and the paper's worlds, "inspect all" intents.
- **Leg costs.** :func:`leg_matrix` reads the planner's lower-bound legs
  (:class:`~aquachat.planning.exact.problem.LowerBoundLegs`: the least distance between the
  sets a leg joins, m), direction-free: cage to cage the least over the two alternating
  direction pairs (rule 4), start or station to a cage and a cage to a station the least over
  the directions. The solvers get them as integer millimetres.
- **Constraints.** Multi-depot: each ROV starts at its own position and ends at any station
  (a zero-cost sink behind the stations: an end leg costs the least cage-to-station leg).
  Capacity: inspections per charge (rule 5: ``floor((b0 - min) / cost)`` on the start charge,
  ``inspections_per_charge`` after a docking); a docking recharges at any station (PyVRP:
  reload depots; OR-Tools: optional reload nodes, copies of each station, whose slack resets the
  charge dimension).
- **Objective.** Fewest dockings first (a docking costs
  :attr:`LegMatrix.dock_penalty_mm` more, above any plan's matrix length), then total travel;
  this is :func:`~aquachat.planning.exact.plan_exact`'s distance objective.
- **Scoring.** Every solver's tours (cage order, docking stations) are turned into a plan the
  same way (:func:`tours_result`): per charge segment the first helix direction (the others
  alternate) and the inspection points on the circles are optimised by the planner's own
  refinement (:func:`~aquachat.planning.exact.routes.refine_route`), final stations by a
  min-cost assignment that keeps the station capacity (pairwise distinct while #ROVs <=
  #stations; rule 6's forced station for a crippled ROV); the plan is judged by
  :func:`~aquachat.planning.validator.validate_plan` and its length is the rollout's.
  Ours is scored on its own plan.
- **Budget.** Each solver runs to the same wall-clock budget in this process, single-threaded;
  the CPU time each used (:func:`time.process_time`) is reported beside it. Ours stops early
  when it has proven its plan optimal.

What the solvers cannot express (stated, not hidden)
----------------------------------------------------
- The inspection point on each circle is continuous: the solvers see one node per cage with
  lower-bound legs (they optimise a relaxation); the continuous choice is made afterwards for
  them by our refinement, the same one ours uses.
- Helix directions and their alternation (rule 4) change the depth of each leg: direction-free
  legs for the solvers, directions chosen afterwards per segment.
- Station capacity at the end (distinct final stations) is not in their models: the sink is
  shared; the assignment afterwards restores it.
- PyVRP has no per-vehicle client restrictions without profiles; the benchmark intents let every
  capable ROV inspect every cage (crippled or idle ROVs take no part in the routing).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from aquachat.planning.exact.instances import benchmark_worlds
from aquachat.planning.exact.objective import ObjectiveModel, objective_model
from aquachat.planning.exact.planner import ExactResult, _assemble, memory_plan, plan_exact
from aquachat.planning.exact.problem import Problem, RovSpec
from aquachat.planning.exact.routes import (
    CageVisit,
    FixedPoint,
    RouteStop,
    SolvedRoute,
    empty_route,
    refine_route,
    refine_stops,
)
from aquachat.planning.exact.search import Clock
from aquachat.planning.intent import MissionIntent
from aquachat.planning.validator import validate_plan
from aquachat.world.models import Scenario
from aquachat.world.registry import builtin_scenario

__all__ = [
    "PAPER_WORLDS",
    "SOLVERS",
    "FleetInstance",
    "LegMatrix",
    "SolverRow",
    "Tours",
    "benchmark_instances",
    "compare",
    "leg_matrix",
    "solve_ortools",
    "solve_pyvrp",
    "tours_result",
]

#: The paper's worlds of the comparison.
PAPER_WORLDS: tuple[str, ...] = ("paper-w0", "paper-w4", "paper-s1", "paper-s2", "paper-s3",
                                 "paper-s4", "paper-final")
#: The solvers compared, in table order.
SOLVERS: tuple[str, ...] = ("ours", "ortools", "pyvrp")
_FORBIDDEN_MM = 10**12  # an arc no solver may use (e.g. into a start)

#: Per ROV: its stops in order (cage visits with direction 0 and dockings at a station).
Tours = list[list[RouteStop]]


@dataclass(frozen=True)
class FleetInstance:
    """One benchmark instance: id, world and intent."""

    id: str
    scenario: Scenario
    intent: MissionIntent


def benchmark_instances(seeds: Sequence[int] = (0, 1, 2), large_seed: int = 2026,
                        paper: bool = True, large: bool = True) -> list[FleetInstance]:
    """The comparison's instances: random 3 x 6 x 2 and 2 x 7 x 2 worlds for each seed, the
    10 x 50 x 4 world of ``bench_planner.py`` (``large_seed``) and the paper's worlds."""
    out = []
    for (nr, nc, ns), seed, sc in benchmark_worlds(seeds, large_seed if large else None):
        out.append(FleetInstance(f"{nr}x{nc}x{ns} seed {seed}", sc,
                                 MissionIntent.inspect_all(sc)))
    if paper:
        for sid in PAPER_WORLDS:
            sc = builtin_scenario(sid)
            out.append(FleetInstance(sid, sc, MissionIntent.inspect_all(sc)))
    return out


@dataclass(frozen=True)
class LegMatrix:
    """Direction-free lower-bound legs (m) of a problem, for the routing solvers.

    Attributes
    ----------
    rovs : tuple of int
        Indices (into ``P.rovs``) of the ROVs that take part in the routing (they can inspect).
    cage_cage : numpy.ndarray
        ``[i, j]``: exit of cage ``i`` -> entry of cage ``j`` (alternating directions).
    start_cage, start_station : numpy.ndarray
        ``[r, j]`` / ``[r, s]``: start of routing ROV ``r`` -> cage ``j`` / station ``s``.
    cage_station, station_cage : numpy.ndarray
        ``[i, s]`` / ``[s, j]``.
    start_charge : tuple of int
        Per routing ROV: inspections on its start charge (at most a full charge).
    charge : int
        Inspections per full charge.
    dock_penalty_mm : int
        Extra cost of one docking in the solvers' models (mm): more than the matrix length of
        any plan (every cage entered by its longest leg, every ROV and cage followed by the
        longest leg to a station), so dockings are minimised first.
    """

    rovs: tuple[int, ...]
    cage_cage: np.ndarray
    start_cage: np.ndarray
    start_station: np.ndarray
    cage_station: np.ndarray
    station_cage: np.ndarray
    start_charge: tuple[int, ...]
    charge: int
    dock_penalty_mm: int


def leg_matrix(P: Problem) -> LegMatrix:
    """The direction-free lower-bound legs of ``P`` (module docstring), m."""
    n, ns = P.n_cages, P.n_stations
    legs = P.legs
    rovs = tuple(i for i, rv in enumerate(P.rovs) if rv.inspects)
    for i in rovs:
        if len(P.rovs[i].allowed) != n:
            raise ValueError(f"{P.rovs[i].id} may not inspect every cage: the solvers' models "
                             "here have no per-vehicle restrictions")
    cc = np.full((n, n), 0.0)
    for i in range(n):
        for j in range(n):
            if i != j:
                cc[i, j] = min(legs.cage_cage[i][0][j][1], legs.cage_cage[i][1][j][0])
    cs = np.array([[min(legs.cage_station[i][0][s], legs.cage_station[i][1][s])
                    for s in range(ns)] for i in range(n)]).reshape(n, ns)
    sc = np.array([[min(legs.station_cage[s][j]) for j in range(n)]
                   for s in range(ns)]).reshape(ns, n)
    start_cage = np.array([[min(P.rovs[r].leg_start_cage[j]) for j in range(n)]
                           for r in rovs]).reshape(len(rovs), n)
    start_station = np.array([P.rovs[r].leg_start_station for r in rovs]).reshape(len(rovs), ns)
    kc = min((P.rovs[r].charge_inspections for r in rovs), default=1)
    k0 = tuple(min(max(P.rovs[r].start_inspections, 0), kc) for r in rovs)
    into_cage = np.vstack([cc, start_cage, sc]).max(axis=0, initial=0.0).sum()
    to_station = max(cs.max(initial=0.0), start_station.max(initial=0.0))
    penalty = _mm(into_cage + (n + len(rovs) + 1) * to_station) + 1
    return LegMatrix(rovs, cc, start_cage, start_station, cs, sc, k0, min(kc, n), penalty)


def _mm(x: float) -> int:
    return int(round(1000.0 * x))


def _leg_mm(L: LegMatrix, ka: str, ia: int, kb: str, ib: int, dock: int) -> int:
    """Cost (mm) of the leg from node ``(ka, ia)`` to ``(kb, ib)``; kinds ``"cage"``,
    ``"start"``, ``"dock"`` (a station) and ``"sink"`` (the end behind every station); a leg
    into a docking costs ``dock`` more."""
    if ka == "cage":
        row, to_cage = L.cage_station[ia], L.cage_cage
    elif ka == "start":
        row, to_cage = L.start_station[ia], L.start_cage
    else:  # from a docking station
        row, to_cage = None, L.station_cage
    if kb == "cage":
        m = float(to_cage[ia, ib])
    elif kb == "sink":
        m = 0.0 if row is None else float(row.min())
    else:
        assert row is not None
        m = float(row[ib])
    return _mm(m) + (dock if kb == "dock" else 0)


# ------------------------------------------------------------------------------------------
# OR-Tools routing


def _ortools_arcs(L: LegMatrix, n: int, ns: int, copies: int,
                  dock: int | None = None) -> list[list[int]]:
    """Arc costs (mm) over OR-Tools nodes: cages, starts, the sink, reload copies; a leg into
    a docking costs ``dock`` more (default :attr:`LegMatrix.dock_penalty_mm`)."""
    dock = L.dock_penalty_mm if dock is None else dock
    nv = len(L.rovs)
    sink = n + nv
    reload_station = [s for s in range(ns) for _ in range(copies)]
    size = sink + 1 + len(reload_station)

    def kind(a: int) -> tuple[str, int]:
        if a < n:
            return "cage", a
        if a < sink:
            return "start", a - n
        if a == sink:
            return "sink", 0
        return "dock", reload_station[a - sink - 1]

    arcs = [[_FORBIDDEN_MM] * size for _ in range(size)]
    for a in range(size):
        ka, ia = kind(a)
        for b in range(size):
            kb, ib = kind(b)
            if a == b or kb == "start" or ka == "sink":
                continue
            if ka == "dock" and kb == "dock":
                continue
            arcs[a][b] = _leg_mm(L, ka, ia, kb, ib, dock)
    return arcs


def _ortools_times(P: Problem, L: LegMatrix, pure: list[list[int]], n: int, nv: int,
                   model: ObjectiveModel) -> tuple[list[list[int]], int]:
    """Arc durations (ms) of the makespan model (the helix of a cage and the recharge of a
    docking counted on the arcs leaving them) and an upper bound of any plan's makespan."""
    t = model.timing
    v = t.cruise_speed
    sink = n + nv
    size = len(pure)
    times = [[0] * size for _ in range(size)]
    longest = 0.0
    for a in range(size):
        service = model.helix_s[a] if a < n else (t.recharge_time_s if a > sink else 0.0)
        for b in range(size):
            mm = pure[a][b]
            if mm >= _FORBIDDEN_MM:
                times[a][b] = 10**12
                continue
            leg = mm / 1000.0 / v + v / t.accel if mm > 0 else 0.0
            longest = max(longest, leg)
            times[a][b] = int(round(1000.0 * (service + leg)))
    upper = 1000.0 * (math.fsum(model.helix_s) + (2 * n + nv) * (longest + t.recharge_time_s))
    return times, int(upper) + 1


def solve_ortools(P: Problem, L: LegMatrix, budget_s: float,
                  makespan: ObjectiveModel | None = None) -> Tours | None:
    """Tours from OR-Tools routing (guided local search from path-cheapest-arc) within
    ``budget_s`` s; None when it finds no solution. With ``makespan`` (a makespan
    :class:`~aquachat.planning.exact.objective.ObjectiveModel`), a time dimension of its
    timing model whose global span (the makespan) costs more per ms than any plan's length,
    below the dockings."""
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    n, ns, nv = P.n_cages, P.n_stations, len(L.rovs)
    if nv == 0:
        return [[] for _ in P.rovs]
    kc = L.charge
    copies = max(1, math.ceil(n / max(kc, 1)))
    arcs = _ortools_arcs(L, n, ns, copies)
    times: list[list[int]] | None = None
    if makespan is not None:
        pure = _ortools_arcs(L, n, ns, copies, dock=0)
        times, upper_ms = _ortools_times(P, L, pure, n, nv, makespan)
        dock = L.dock_penalty_mm * (upper_ms + 1)
        arcs = _ortools_arcs(L, n, ns, copies, dock=dock)
    sink = n + nv
    size = len(arcs)
    manager = pywrapcp.RoutingIndexManager(size, nv, [n + v for v in range(nv)], [sink] * nv)
    routing = pywrapcp.RoutingModel(manager)

    def cost(i: int, j: int) -> int:
        return arcs[manager.IndexToNode(i)][manager.IndexToNode(j)]

    routing.SetArcCostEvaluatorOfAllVehicles(routing.RegisterTransitCallback(cost))

    def demand(i: int) -> int:
        node = manager.IndexToNode(i)
        return 1 if node < n else (-kc if node > sink else 0)

    routing.AddDimension(routing.RegisterUnaryTransitCallback(demand), kc, kc, False, "charge")
    if times is not None:
        durations = times

        def duration(i: int, j: int) -> int:
            return durations[manager.IndexToNode(i)][manager.IndexToNode(j)]

        routing.AddDimension(routing.RegisterTransitCallback(duration), 0, 10**15, True, "time")
        routing.GetDimensionOrDie("time").SetGlobalSpanCostCoefficient(L.dock_penalty_mm)
    charge = routing.GetDimensionOrDie("charge")
    for node in range(size):
        if node > sink:
            routing.AddDisjunction([manager.NodeToIndex(node)], 0)
        elif node < n:
            charge.SlackVar(manager.NodeToIndex(node)).SetValue(0)
    for v in range(nv):
        charge.SlackVar(routing.Start(v)).SetValue(0)
        charge.CumulVar(routing.Start(v)).SetValue(kc - L.start_charge[v])
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH)
    params.time_limit.FromMilliseconds(max(1, int(1000 * budget_s)))
    sol = routing.SolveWithParameters(params)
    if sol is None:
        return None
    tours: Tours = [[] for _ in P.rovs]
    for v in range(nv):
        idx = sol.Value(routing.NextVar(routing.Start(v)))
        while not routing.IsEnd(idx):
            node = manager.IndexToNode(idx)
            tours[L.rovs[v]].append(RouteStop(node, 0) if node < n
                                    else RouteStop(None, station=(node - sink - 1) // copies))
            idx = sol.Value(routing.NextVar(idx))
    return tours


# ------------------------------------------------------------------------------------------
# PyVRP


def solve_pyvrp(P: Problem, L: LegMatrix, budget_s: float, seed: int = 0) -> Tours | None:
    """Tours from PyVRP's hybrid genetic search within ``budget_s`` s (reload depots at the
    stations); None when its best solution is infeasible."""
    from pyvrp import Model, PenaltyParams, SolveParams
    from pyvrp.stop import MaxRuntime

    n, ns, nv = P.n_cages, P.n_stations, len(L.rovs)
    if nv == 0:
        return [[] for _ in P.rovs]
    m = Model()
    starts = [m.add_depot(m.add_location(*P.rovs[r].start[:2]), name=f"start{r}")
              for r in L.rovs]
    stations = [m.add_depot(m.add_location(*P.station_xy[s]), name=f"station{s}")
                for s in range(ns)]
    sink = m.add_depot(m.add_location(0.0, 0.0), name="sink")
    for j in range(n):
        m.add_client(m.add_location(*P.cage_xy[j]), delivery=1, name=P.cage_ids[j])
    kc = L.charge
    for v in range(nv):
        m.add_vehicle_type(1, capacity=kc, start_depot=starts[v], end_depot=sink,
                           reload_depots=stations, initial_load=kc - L.start_charge[v])
    locs = m.locations
    dock = L.dock_penalty_mm
    for a, la in enumerate(locs):
        for b, lb in enumerate(locs):
            if a != b:
                m.add_edge(la, lb, _pyvrp_arc(L, a, b, nv, ns, dock))
            else:
                m.add_edge(la, lb, 0)
    params = SolveParams(penalty=PenaltyParams(max_penalty=float(100 * dock)))
    res = m.solve(MaxRuntime(budget_s), seed=seed, display=False, params=params)
    if not res.best.is_feasible():
        return None
    tours: Tours = [[] for _ in P.rovs]
    for route in res.best.routes():
        v = route.vehicle_type()
        acts = list(route.schedule())
        for k, act in enumerate(acts):
            if act.is_depot():
                if 0 < k < len(acts) - 1:
                    tours[L.rovs[v]].append(RouteStop(None, station=act.idx - nv))
            else:
                tours[L.rovs[v]].append(RouteStop(act.idx, 0))
    return tours


def _pyvrp_arc(L: LegMatrix, a: int, b: int, nv: int, ns: int, dock: int) -> int:
    """Arc cost (mm) between PyVRP locations: starts, stations, the sink, then cages."""
    sink = nv + ns

    def kind(x: int) -> tuple[str, int]:
        if x < nv:
            return "start", x
        if x < sink:
            return "dock", x - nv
        if x == sink:
            return "sink", 0
        return "cage", x - sink - 1

    (ka, ia), (kb, ib) = kind(a), kind(b)
    if kb == "start" or ka == "sink" or (ka == "dock" and kb == "dock"):
        return _FORBIDDEN_MM
    return _leg_mm(L, ka, ia, kb, ib, dock)


# ------------------------------------------------------------------------------------------
# scoring tours the same way for every solver


def _segments(stops: Sequence[RouteStop]) -> list[tuple[int | None, list[int]]]:
    """Charge segments of a tour: (docking station before it or None for the start, cages)."""
    out: list[tuple[int | None, list[int]]] = [(None, [])]
    for st in stops:
        if st.cage is None:
            out.append((st.station, []))
        else:
            out[-1][1].append(st.cage)
    return out


def _fixed(P: Problem, rv: RovSpec, station: int | None) -> FixedPoint:
    return FixedPoint(*rv.start) if station is None else FixedPoint(*P.station_xy[station], 0.0)


def _directed_route(P: Problem, rv: RovSpec, stops: Sequence[RouteStop],
                    final: int) -> SolvedRoute | None:
    """The tour ending at ``final``, each segment's first direction chosen by refinement."""
    segs = _segments(stops)
    out: list[RouteStop] = []
    for k, (before, cages) in enumerate(segs):
        if before is not None:
            out.append(RouteStop(None, station=before))
        if not cages:
            continue
        after = segs[k + 1][0] if k + 1 < len(segs) else final
        best_d, best_len = 0, math.inf
        for d0 in (0, 1):
            nodes = [_fixed(P, rv, before)]
            for t, c in enumerate(cages):
                d = (d0 + t) % 2
                nodes.append(CageVisit(*P.cage_xy[c], P.standoff_m, P.cage_z_entry[c][d],
                                       P.cage_z_exit[c][d]))
            nodes.append(_fixed(P, rv, after))
            length = refine_route(nodes).length_m
            if length < best_len:
                best_d, best_len = d0, length
        out.extend(RouteStop(c, (best_d + t) % 2) for t, c in enumerate(cages))
    if not out:
        return empty_route(P, rv, final)
    return refine_stops(P, rv, out, final)


def tours_result(P: Problem, tours: Tours) -> ExactResult:
    """The plan of a solver's tours, scored as the module docstring says (final stations by a
    min-cost assignment within the station capacity)."""
    slots = [s for s in range(P.n_stations) for _ in range(P.rovs_per_station)]
    cands: list[list[SolvedRoute | None]] = []
    for rv, stops in zip(P.rovs, tours, strict=True):
        cands.append([_directed_route(P, rv, stops, f) if rv.forced_station in (None, f)
                      else None for f in range(P.n_stations)])
    big = 1e12
    cost = np.array([[big if c[s] is None else c[s].length for s in slots] for c in cands])
    rows, cols = linear_sum_assignment(cost)
    routes: list[SolvedRoute] = [None] * len(P.rovs)  # type: ignore[list-item]
    for r, c in zip(rows, cols, strict=True):
        rt = cands[r][slots[c]]
        if rt is None:
            raise ValueError(f"{P.rovs[r].id}: no final station keeps its tour valid")
        routes[r] = rt
    return _assemble(P, routes, 0.0, "tours", 0, Clock(1e9))


# ------------------------------------------------------------------------------------------
# the comparison


@dataclass(frozen=True)
class SolverRow:
    """One solver on one instance.

    Attributes
    ----------
    instance, solver : str
        Ids.
    total_m, makespan_m : float
        Total travel and the largest per-ROV travel of the scored plan (m; nan: no plan).
    makespan_s : float
        Mission completion time of the plan in the default timing model (s; nan: no plan).
    dockings : int
        Intermediate dockings of the fleet (-1: no plan).
    wall_s, cpu_s : float
        Wall-clock and process CPU time of the solve (s; scoring excluded).
    valid : bool
        The validator accepts the plan.
    optimal : bool
        Proven optimal (ours only).
    note : str
        Why there is no plan, or ours' method.
    """

    instance: str
    solver: str
    total_m: float
    makespan_m: float
    dockings: int
    wall_s: float
    cpu_s: float
    valid: bool
    optimal: bool = False
    note: str = ""
    makespan_s: float = math.nan


def _dockings(res: ExactResult) -> int:
    count = 0
    for rp in res.plan.rovs.values():
        moves = [a for a in rp.actions if getattr(a, "is_docking", False)]
        count += max(0, len(moves) - 1)
    return count


def _row(inst: FleetInstance, solver: str, res: ExactResult | None, wall: float, cpu: float,
         note: str, optimal: bool = False) -> SolverRow:
    if res is None:
        return SolverRow(inst.id, solver, math.nan, math.nan, -1, wall, cpu, False, False, note)
    valid = validate_plan(res.plan, inst.scenario, inst.intent).valid
    return SolverRow(inst.id, solver, res.total_distance_m, res.makespan_m, _dockings(res),
                     wall, cpu, valid, optimal, note, res.makespan_s)


def compare(inst: FleetInstance, budget_s: float, seed: int = 0,
            solvers: Sequence[str] = SOLVERS, objective: str = "distance") -> list[SolverRow]:
    """Every solver of ``solvers`` on one instance at a wall budget of ``budget_s`` s.

    ``objective="makespan"``: ours minimises the makespan of the default timing model
    (after the dockings), OR-Tools the global span of the same model's time dimension; PyVRP
    has no min-max objective and keeps the distance objective (its row is a reference). Ours
    plans with no makespan tolerance, so that its makespan is the objective compared."""
    if objective not in ("distance", "makespan"):
        raise ValueError(f"objective = {objective!r}: distance or makespan")
    rows = []
    for solver in solvers:
        t0, c0 = time.perf_counter(), time.process_time()
        if solver == "ours":
            res = plan_exact(inst.scenario, inst.intent, time_limit_s=budget_s,
                             objective=objective, makespan_tolerance_s=0.0)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            rows.append(_row(inst, solver, res, wall, cpu, res.method, res.optimal))
            continue
        sizes = (len(inst.intent.cages), len(inst.scenario.rovs),
                 len(inst.scenario.docking_stations))
        P = Problem(inst.scenario, inst.intent, True,
                    lazy_rows=None if memory_plan(*sizes, math.inf).dense else 8)
        L = leg_matrix(P)
        t0, c0 = time.perf_counter(), time.process_time()
        if solver == "ortools":
            model = objective_model(P, "makespan") if objective == "makespan" else None
            tours = solve_ortools(P, L, budget_s, model)
        elif solver == "pyvrp":
            tours = solve_pyvrp(P, L, budget_s, seed)
        else:
            raise ValueError(f"unknown solver {solver!r}; known: {', '.join(SOLVERS)}")
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        res = tours_result(P, tours) if tours is not None else None
        rows.append(_row(inst, solver, res, wall, cpu, "" if tours is not None
                         else "no feasible solution within the budget"))
    return rows
