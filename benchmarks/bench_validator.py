"""Benchmark: validator time per plan on the CASES plans (target < 1 ms per plan).

Run ``python benchmarks/bench_validator.py [--repeat 300]``.

Plans: for every CASES case (:data:`aquachat.bench.cases.PLANNING_CASES`: prompt cases 1-5 with
their intents, scenarios S1-S4) the exact planner's plan, the paper's final plan
(:func:`aquachat.bench.cases.paper_final_plan`) and the paper's own example plan (Fig.
"full-plan", invalid). Each plan is validated as a ``Plan`` object and as JSON text (the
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

from aquachat.bench.cases import PLANNING_CASES, paper_example_plan_text, paper_final_plan
from aquachat.planning.exact import plan_exact
from aquachat.planning.grammar import read_plan
from aquachat.planning.intent import MissionIntent
from aquachat.planning.interpret import interpret
from aquachat.planning.plan import Plan
from aquachat.planning.validator import validate_plan
from aquachat.world.models import Scenario
from aquachat.world.registry import builtin_scenario

__all__ = ["TARGET_US", "BenchCase", "cases", "main", "time_per_call_us"]

#: Target validator time per plan, µs.
TARGET_US = 1000.0


@dataclass(frozen=True)
class BenchCase:
    """One plan to validate."""

    name: str
    scenario: Scenario
    intent: MissionIntent
    plan: Plan
    source: str  # "exact" or "paper"


def cases() -> list[BenchCase]:
    """The benchmark plans (see the module docstring)."""
    out: list[BenchCase] = []
    for case in PLANNING_CASES.values():
        sc = case.scenario()
        it = case.intent(sc)
        out.append(BenchCase(case.id, sc, it, plan_exact(sc, it, time_limit_s=5.0).plan, "exact"))
    world, plan = paper_final_plan()
    out.append(BenchCase("paper-final", world, interpret(world.instruction or "", world), plan,
                         "exact"))
    w0 = builtin_scenario("paper-w0")
    paper = read_plan(paper_example_plan_text()).plan
    out.append(BenchCase("paper-example", w0, MissionIntent.inspect_all(w0), paper, "paper"))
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
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error(f"--repeat must be >= 1, got {args.repeat}")
    rows = cases()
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
