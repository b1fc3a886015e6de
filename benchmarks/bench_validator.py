"""Benchmark: validator time per plan on the CASES plans (target < 1 ms per plan).

Run ``python benchmarks/bench_validator.py [--repeat 300] [--no-exact]``.

Plans: for every CASES case (prompt cases 1-5 on W0/W4 with their intents, scenarios S1-S4, the
final-plan world) the exact planner's plan (:func:`aquachat.planning.exact.plan_exact`) when it
is available and finds one, else a hand-built valid plan; plus the paper's own example plan
(Fig. "full-plan", invalid). Each plan is validated as a ``Plan`` object and as JSON text (the
text path includes the tolerant reader :func:`aquachat.planning.grammar.read_plan`, which is
also timed alone in the same run as the baseline for the reading share). Times are wall clock
per call, best of 5 rounds of ``--repeat`` calls.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from aquachat.planning.grammar import format_thruster_status, read_plan
from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.planning.plan import InspectNet, MoveTo, Plan, RovPlan
from aquachat.planning.rollout import rollout
from aquachat.planning.validator import validate_plan
from aquachat.world.models import Scenario
from aquachat.world.registry import builtin_scenario

__all__ = ["TARGET_US", "BenchCase", "cases", "main", "time_per_call_us"]

#: Target validator time per plan, µs.
TARGET_US = 1000.0
T2B, B2T = "top-to-bottom", "bottom-to-top"


@dataclass(frozen=True)
class BenchCase:
    """One plan to validate."""

    name: str
    scenario: Scenario
    intent: MissionIntent
    plan: Plan
    source: str  # "exact", "hand" or "paper"


def _hand(sc: Scenario, routes: dict[str, Sequence[str]], it: MissionIntent) -> Plan:
    out: dict[str, RovPlan] = {}
    for rov, stops in routes.items():
        acts: list[MoveTo | InspectNet] = []
        d = T2B
        for s in stops:
            if s in sc.station_by_id:
                st = sc.station_by_id[s]
                acts.append(MoveTo(s, st.x, st.y, 0.0))
                d = T2B
            else:
                c = sc.cage_by_id[s]
                acts.append(MoveTo(s, c.x + 3.0, c.y, c.net_top if d == T2B else c.net_bottom))
                acts.append(InspectNet(s, d))
                d = B2T if d == T2B else T2B
        r = sc.rov_by_id[rov]
        lvl = rollout(sc, rov, acts, it.start_battery(sc, rov)).final_battery
        out[rov] = RovPlan(tuple(acts), f"{lvl:g}%", format_thruster_status(r.failed_thrusters))
    return Plan(out)


def _paper_doc() -> dict[str, object]:
    def m(t: str, x: float, y: float) -> str:
        return f"move_to('{t}', {{'x': {x}, 'y': {y}, 'z': 0.0}})"

    def i(t: str, d: str) -> str:
        return f"inspect_net('{t}', {{'direction':'{d}', 'method':'standard', 'distance':3}})"

    return {
        "ROV1": {"Plan": [m("cage_1", 3.0, 0.0), i("cage_1", T2B),
                          m("docking_station_1", 10.0, 0.0)],
                 "BatteryStatus": "15%", "ThrusterStatus": "Faulty Thrusters: 1"},
        "ROV2": {"Plan": [m("cage_2", 17.0, 20.0), i("cage_2", T2B), m("cage_3", 17.0, -20.0),
                          i("cage_3", B2T), m("cage_4", -17.0, 20.0), i("cage_4", T2B),
                          m("cage_5", -17.0, -20.0), i("cage_5", B2T),
                          m("docking_station_2", 25.0, 25.0)],
                 "BatteryStatus": "0%", "ThrusterStatus": "All Thrusters Functional"},
    }


def cases(use_exact: bool = True) -> list[BenchCase]:
    """The benchmark plans (see the module docstring)."""
    w0, w4 = builtin_scenario("paper-w0"), builtin_scenario("paper-w4")
    all0 = MissionIntent.inspect_all(w0)
    specs: list[tuple[str, Scenario, MissionIntent, dict[str, list[str]]]] = [
        ("prompt1", w0, all0,
         {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4", "docking_station_1"],
          "ROV2": ["cage_3", "cage_2", "docking_station_2"]}),
        ("prompt2", w0, MissionIntent(cages=w0.cage_ids, assignments=(
            Assignment(rov="ROV1", cages=("cage_1", "cage_3"), ordered=True),
            Assignment(rov="ROV2", cages=("cage_2", "cage_4", "cage_5"), ordered=True))),
         {"ROV1": ["cage_1", "docking_station_1", "cage_3", "docking_station_1"],
          "ROV2": ["cage_2", "cage_4", "cage_5", "docking_station_2"]}),
        ("prompt3", w0, MissionIntent(cages=w0.cage_ids, battery_cap={"ROV1": 50, "ROV2": 50}),
         {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4", "docking_station_1"],
          "ROV2": ["cage_3", "docking_station_2", "cage_2", "docking_station_2"]}),
        ("prompt4", w4, MissionIntent(cages=w4.cage_ids, max_net_depth={"ROV2": 5.0}),
         {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4", "docking_station_1"],
          "ROV2": ["cage_3", "cage_2", "docking_station_2"]}),
        ("prompt5", w0, MissionIntent(cages=w0.cage_ids, assignments=(
            Assignment(rov="ROV1", cages=("cage_1", "cage_2", "cage_3")),
            Assignment(rov="ROV2", cages=("cage_4", "cage_5")))),
         {"ROV1": ["cage_1", "docking_station_1", "cage_2", "cage_3", "docking_station_1"],
          "ROV2": ["cage_4", "cage_5", "docking_station_2"]}),
    ]
    for sid, routes in (
        ("paper-s1", {"ROV1": ["cage_1", "docking_station_1", "cage_5", "cage_4",
                               "docking_station_1"],
                      "ROV2": ["cage_3", "docking_station_2", "cage_2", "docking_station_2"]}),
        ("paper-s2", {"ROV1": ["cage_1", "cage_5", "cage_4", "docking_station_1"],
                      "ROV2": ["cage_3", "cage_2", "docking_station_2"]}),
        ("paper-s3", {"ROV1": ["cage_1", "cage_5", "cage_4", "docking_station_1"],
                      "ROV2": ["cage_3", "cage_2", "docking_station_2"]}),
        ("paper-s4", {"ROV1": ["docking_station_1"],
                      "ROV2": ["cage_4", "cage_5", "cage_1", "docking_station_1", "cage_3",
                               "cage_2", "docking_station_2"]}),
        ("paper-final", {"ROV1": ["cage_5", "cage_4", "cage_1", "docking_station_1"],
                         "ROV2": ["cage_2", "cage_3", "docking_station_2"]}),
    ):
        sc = builtin_scenario(sid)
        specs.append((sid, sc, MissionIntent.inspect_all(sc), routes))
    exact: Callable[..., object] | None = None
    if use_exact:
        try:
            from aquachat.planning.exact import plan_exact

            exact = plan_exact
        except ImportError:
            exact = None
    out: list[BenchCase] = []
    for name, sc, it, routes in specs:
        plan, source = None, "hand"
        if exact is not None:
            try:
                plan, source = exact(sc, it, time_limit_s=5.0).plan, "exact"  # type: ignore[attr-defined]
            except Exception as exc:  # report and fall back to the hand-built plan
                print(f"  ({name}: exact planner failed: {type(exc).__name__}: {exc})")
        if plan is None:
            plan = _hand(sc, routes, it)
        out.append(BenchCase(name, sc, it, plan, source))
    paper = read_plan(_paper_doc()).plan
    out.append(BenchCase("paper-example", w0, all0, paper, "paper"))
    return out


def time_per_call_us(fn: Callable[[], object], repeat: int, rounds: int = 5) -> float:
    """Best-of-``rounds`` wall time per call of ``fn`` over ``repeat`` calls, µs."""
    fn()  # warm-up (lazy imports, caches)
    best = float("inf")
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn()
        best = min(best, (time.perf_counter() - t0) / repeat)
    return best * 1e6


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print one row per case."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=300, help="calls per round (default 300)")
    ap.add_argument("--no-exact", action="store_true", help="use the hand-built plans only")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error(f"--repeat must be >= 1, got {args.repeat}")
    rows = cases(use_exact=not args.no_exact)
    print(f"validator benchmark: target {TARGET_US:.0f} µs per plan; best of 5 x {args.repeat}")
    head = (f"{'case':<14} {'source':<6} {'valid':<5} {'acts':>4} {'Plan µs':>9} "
            f"{'ratio':>6} {'JSON µs':>9} {'ratio':>6} {'read µs':>9}")
    print(head)
    print("-" * len(head))
    worst = 0.0
    for c in rows:
        text = json.dumps(c.plan.to_paper_json())
        rep = validate_plan(c.plan, c.scenario, c.intent)
        n_act = sum(len(rp.actions) for _, rp in c.plan.items())
        t_plan = time_per_call_us(lambda c=c: validate_plan(c.plan, c.scenario, c.intent),
                                  args.repeat)
        t_json = time_per_call_us(lambda c=c, t=text: validate_plan(t, c.scenario, c.intent),
                                  args.repeat)
        t_read = time_per_call_us(lambda t=text: read_plan(t), args.repeat)
        worst = max(worst, t_plan)
        print(f"{c.name:<14} {c.source:<6} {str(rep.valid):<5} {n_act:>4} {t_plan:>9.1f} "
              f"{t_plan / TARGET_US:>6.3f} {t_json:>9.1f} {t_json / TARGET_US:>6.3f} "
              f"{t_read:>9.1f}")
    verdict = "meets" if worst < TARGET_US else "MISSES"
    print(f"worst Plan-object time {worst:.1f} µs = {worst / TARGET_US:.3f} x target: {verdict} "
          "the < 1 ms target")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
