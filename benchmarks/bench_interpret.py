"""Interpreter scaling: time per instruction for short and maximum-length instructions.

Run: ``python benchmarks/bench_interpret.py``. Prints, per repeated phrase, the time for 8 copies
(baseline, measured in the same run) and for as many copies as ``MAX_INSTRUCTION_CHARS`` allows, and
the ratio of the time ratio to the length ratio (about 1 or below for linear scaling).
"""

from __future__ import annotations

import time

from aquachat.planning.intent import IntentError
from aquachat.planning.interpret import MAX_INSTRUCTION_CHARS, interpret
from aquachat.world import builtin_scenario

__all__ = ["main"]

UNITS = (
    "ROV1 must inspect cage 1 and cage 2, then dock. ",
    "if ROV2 has a failed thruster then ",
    "cage 1 and ",
    "( rov1 , ",
)


def _best(text: str, world, reps: int = 5) -> float:  # noqa: ANN001
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        try:
            interpret(text, world)
        except IntentError:
            pass
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    """Print the scaling table."""
    world = builtin_scenario("paper-w0")
    print(f"{'phrase':<52} {'8x (ms)':>9} {'max (ms)':>9} {'len ratio':>9} {'time/len':>9}")
    for unit in UNITS:
        small, large = unit * 8, unit * (MAX_INSTRUCTION_CHARS // len(unit))
        ts, tl = _best(small, world), _best(large, world)
        lr = len(large) / len(small)
        print(f"{unit!r:<52} {1e3 * ts:9.2f} {1e3 * tl:9.2f} {lr:9.1f} {tl / ts / lr:9.2f}")
    plain = "Inspect all fish nets."
    print(f"'Inspect all fish nets.': {1e6 * _best(plain, world, 50):.0f} µs")


if __name__ == "__main__":
    main()
