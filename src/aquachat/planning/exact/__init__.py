"""The exact mission planner: the valid plan of least mission completion time (default) or
least total travel distance (the paper's measure) or energy (RULES.md).

:func:`plan_exact` turns a world and a :class:`~aquachat.planning.intent.MissionIntent` into a
:class:`~aquachat.planning.plan.Plan` that passes every hard rule of RULES.md section 3 and the
soft rules of section 4 (no cage twice, no docking beyond the needed number, ``move_to`` z at the
helix start, BatteryStatus/ThrusterStatus as the rollout computes them), together with a lower
bound on the optimum and the gap.

Model (scenario frame, m)
-------------------------
Travel distance is what :func:`aquachat.planning.rollout.rollout` counts: the straight 3-D legs
of the ``move_to`` actions (the helix is not travel). A cage visit is ``move_to`` a point on
the circle of radius ``rules.standoff`` around the cage centre at the helix start depth
(``net_top`` for top-to-bottom, ``net_bottom`` for bottom-to-top) and one helix to the other end
of the net at the same ``x, y``. The discrete choices are: which ROV inspects which cage, the
order, where (before which inspection, at which station) to dock, the direction of the first
helix after every docking (the others alternate, rule 4), and the final stations (pairwise
distinct while #ROVs <= #stations, else at most ``ceil(#ROVs / #stations)`` each). The
continuous choices are the angles of the inspection points (:mod:`~aquachat.planning.exact.routes`).

Battery (rule 5): with ``move_cost_per_m == 0`` an ROV can inspect ``k0 = floor((b0 - min) /
cost)`` cages on its start charge and ``kc = rules.inspections_per_charge`` after each docking;
a route with ``k`` inspections gets exactly the least number of intermediate dockings
``m(k) = ceil((k - k0) / kc)`` (0 when ``k <= k0``): docking more is never needed (soft rule
"no docking that is not needed"). With ``move_cost_per_m > 0`` dockings are free in number and
the battery is tracked leg by leg; the search uses lower-bound leg lengths (optimistic) and every
refined route is checked with its true legs (routes that fail are dropped).

Objective
---------
Lexicographic: (1) the fleet's number of intermediate dockings (when ``minimize_dockings`` and
``move_cost_per_m == 0``; a docking is "needed" only when the fleet's charges cannot cover the
cages otherwise, CASES S2), (2) the ``objective``: by default the makespan of the executor's
timing model (:mod:`~aquachat.planning.exact.objective`; ties to the smaller total distance),
or the total travel distance (``objective="distance"``, what the paper and CASES.md measure;
ties to the smaller largest per-ROV distance), or the fleet's energy (ties within 1e-9
relative). The search below is described for the distance; the other objectives reuse it with
their part bounds and aggregation.

Search and optimality
---------------------
*Exact mode* (small instances: the paper's worlds): for every ROV, every ordered sequence of
allowed cages is scored by a dynamic programme over (direction, inspections left on the charge,
dockings used) with *lower-bound legs*: the least distance between the two sets a leg joins
(point-circle ``sqrt((|p - c| - r)^2 + dz^2)``, circle-circle ``sqrt(gap^2 + dz^2)``). Work
splits (cage subsets and final stations per ROV) are then processed best-first by the sum of
these bounds; for each ROV part the discrete routes are refined (optimal angles by coordinate
descent) in increasing order of their bound until the bound of the next one reaches the best
refined length. Every route refined also gets a certified lower bound (Frank-Wolfe bound of the
convex disk relaxation, :mod:`~aquachat.planning.exact.routes`). The reported lower bound is the
minimum, over all discrete solutions, of either their certified bound (refined ones) or their
leg bound (pruned ones), so it is valid for the whole problem, and ``optimal`` is reported only
when ``(upper - lower) <= 1e-6 * upper``: then the plan is globally optimal over every discrete
choice and every point on the nominal standoff circles (up to that tolerance and the 1e-6 m
rounding of the written coordinates): **optimal at the nominal standoff**
(``ExactResult.optimal_at``). The validator accepts points within ``standoff_tolerance`` of
the circle (3.0 +- 0.1 m by default); the planner never plans at the band's edge, and plans
nearer its inner edge can be shorter, so no optimality is claimed over the band. Ties in
total distance (1e-9 relative) go to the smaller makespan (the largest per-ROV distance).

*Heuristic mode* (instances with more than
:data:`~aquachat.planning.exact.planner.EXACT_MAX_SEQUENCES` ordered sequences, e.g.
10 ROVs x 50 cages x 4 stations, or when the exact mode runs out of time before finding a plan):
cheapest insertion (centre distances), then local search (relocation of one cage to a position
next to one of its 8 nearest cages or to either end of any allowed route, best move per cage;
2-opt inside routes) and a deterministic large-neighbourhood search (remove each cage with its
3 nearest cages, reinsert them one by one at their cheapest places, keep improvements), all
scored by the docking dynamic programme on lower-bound legs plus a large penalty per docking
(so the fleet's dockings are minimised first); final stations by a min-cost assignment, angles
refined per route, then final stations re-assigned on the true last positions. With
``move_cost_per_m > 0`` each route is scored with a docking pattern that is battery-safe for
any angles (legs bounded above by centre distance plus standoffs; dock before a cage when the
cage and the nearest station afterwards could not be afforded). The lower bound is the largest
of an assignment relaxation (every cage has one incoming and one outgoing leg, every ROV path
ends at a station, a lower bound ``D`` on the fleet's number of dockings adds ``D`` docking
nodes with the nearest station on either side; subtours allowed; solved exactly by
:func:`scipy.optimize.linear_sum_assignment`) and, with the time left, its linear-programming
form with optional docking nodes tightened by subtour-elimination and rounded-capacity cuts
(:func:`~aquachat.planning.exact.bounds.capacity_bound`, HiGHS), and a radial bound from
the charge structure (every run of at most ``Q`` inspections on one charge flies to its
farthest cage and back to a station, :func:`~aquachat.planning.exact.bounds.radial_bound`).
They ignore the turning at the circles and most of where dockings must happen, so the gap on
large instances stays wide (about 31 % on the 10 x 50 x 4 benchmark) even where the plan is
close to optimal (the heuristic matches the proven optimum on the 3 x 6 x 2 benchmark worlds;
see ``benchmarks/bench_planner.py``).

*Scale mode* (more than :data:`~aquachat.planning.exact.planner.DENSE_MAX_CAGES` cages, or
dense tables over the memory budget): :mod:`~aquachat.planning.exact.scale`, ``O(n log n)``
time and ``O(n (#ROVs + #stations))`` memory, a wide but valid bound.

Budgets: ``time_limit_s`` is read in every phase and ``memory_limit_mb`` is checked against an
estimate from the sizes before anything is allocated; a plan cut short says so
(``ExactResult.stopped_by``/``stopped_in`` and the explanation), and a budget even the scale
mode cannot meet raises :class:`PlanningBudgetExceeded`.

Deterministic: no randomness at all (orders, ties and iteration are fixed by the input order);
the only source of variation is the time limit, when it stops a search before it converges
(every time check reads the clock passed to :func:`plan_exact`).

Modules
-------
:mod:`~aquachat.planning.exact.problem` (the problem: legs, battery, stations),
:mod:`~aquachat.planning.exact.routes` (stops, route geometry and refinement),
:mod:`~aquachat.planning.exact.patterns` (docking dynamic programme, patterns),
:mod:`~aquachat.planning.exact.search` (exact mode), :mod:`~aquachat.planning.exact.heuristic`
(heuristic mode), :mod:`~aquachat.planning.exact.scale` (scale mode),
:mod:`~aquachat.planning.exact.bounds` (lower bounds),
:mod:`~aquachat.planning.exact.planner` (:func:`plan_exact`),
:mod:`~aquachat.planning.exact.instances` (random and large well-spaced worlds). The re-exported
:data:`EXACT_MAX_SEQUENCES` is a copy: to force the heuristic mode, set it on
:mod:`~aquachat.planning.exact.planner`.
"""

from aquachat.planning.exact.instances import random_instance, scale_instance
from aquachat.planning.exact.planner import (
    DEFAULT_MEMORY_LIMIT_MB,
    DENSE_MAX_CAGES,
    EXACT_MAX_SEQUENCES,
    ExactResult,
    PlanningBudgetExceeded,
    plan_exact,
)
from aquachat.planning.exact.problem import InfeasibleMission
from aquachat.planning.exact.routes import (
    CageVisit,
    FixedPoint,
    RefinedRoute,
    RouteNode,
    RouteStop,
    circle_gap,
    refine_route,
    route_length,
)

__all__ = [
    "DEFAULT_MEMORY_LIMIT_MB",
    "DENSE_MAX_CAGES",
    "EXACT_MAX_SEQUENCES",
    "CageVisit",
    "ExactResult",
    "FixedPoint",
    "InfeasibleMission",
    "PlanningBudgetExceeded",
    "RefinedRoute",
    "RouteNode",
    "RouteStop",
    "circle_gap",
    "plan_exact",
    "random_instance",
    "refine_route",
    "route_length",
    "scale_instance",
]
