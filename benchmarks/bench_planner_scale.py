"""The planner's time limit and memory budget at scale (issue 10): the whole ``aquachat plan``
command on large well-spaced worlds.

Run: ``python benchmarks/bench_planner_scale.py [--sizes 1000 4000] [--time-limit 5]
[--rovs 10] [--stations 8] [--seed 7]``

For each size a world from :func:`aquachat.planning.exact.scale_instance` is written to a
temporary YAML file and ``aquachat plan "Inspect all fish nets" --scenario FILE --time-limit T``
runs in a child process; its wall time and peak resident memory (``os.wait4``) cover
everything: start-up, scenario loading, interpretation, planning, validation and output. Then
the same steps run in this process, timed one by one, with the planner's own phase times, mode,
budget stop, bound and gap.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from aquachat.planning.exact import plan_exact, scale_instance
from aquachat.planning.interpret import interpret
from aquachat.planning.validator import validate_plan
from aquachat.world.io import dump_scenario, load_scenario_file

__all__ = ["main", "run_command", "run_steps"]


def run_command(path: Path, time_limit: float) -> tuple[float, float, int]:
    """Wall time (s), peak RSS (MiB) and exit status of ``aquachat plan`` on a file."""
    cmd = [sys.executable, "-m", "aquachat", "plan", "Inspect all fish nets", "--scenario",
           str(path), "--time-limit", f"{time_limit:g}"]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    return wall, usage.ru_maxrss / 1024.0, proc.returncode


def run_steps(path: Path, time_limit: float) -> dict[str, object]:
    """The command's steps in this process: seconds per step and the planner's result."""
    t0 = time.perf_counter()
    world = load_scenario_file(path)
    t1 = time.perf_counter()
    intent = interpret("Inspect all fish nets", world)
    t2 = time.perf_counter()
    res = plan_exact(world, intent, time_limit_s=time_limit)
    t3 = time.perf_counter()
    valid = validate_plan(res.plan, world, intent).valid
    t4 = time.perf_counter()
    return {"load": t1 - t0, "interpret": t2 - t1, "plan": t3 - t2, "validate": t4 - t3,
            "valid": valid, "result": res}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 4000], help="cage counts")
    ap.add_argument("--time-limit", type=float, default=5.0, help="planner time limit (s)")
    ap.add_argument("--rovs", type=int, default=10)
    ap.add_argument("--stations", type=int, default=8)
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args(argv)
    print(f"aquachat plan --time-limit {args.time_limit:g}, {args.rovs} ROVs, "
          f"{args.stations} stations (whole command in a child process)")
    print(f"{'cages':>6} {'wall s':>7} {'peak MiB':>9} {'exit':>5} | {'load':>5} "
          f"{'interp':>6} {'plan':>5} {'valid.':>6} | {'mode':>6} {'stopped':>22} "
          f"{'est MiB':>8} {'gap %':>6} {'valid':>5}")
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.sizes:
            world = scale_instance(np.random.default_rng(args.seed), args.rovs, n,
                                   args.stations, instance_id=f"scale-{n}")
            path = Path(tmp) / f"scale-{n}.yaml"
            path.write_text(dump_scenario(world), encoding="utf-8")
            wall, rss, code = run_command(path, args.time_limit)
            steps = run_steps(path, args.time_limit)
            res = steps["result"]
            stopped = f"{res.stopped_by} ({res.stopped_in})" if res.stopped_by else "-"
            print(f"{n:>6} {wall:>7.2f} {rss:>9.1f} {code:>5} | {steps['load']:>5.2f} "
                  f"{steps['interpret']:>6.2f} {steps['plan']:>5.2f} {steps['validate']:>6.2f} "
                  f"| {res.method:>6} {stopped:>22} {res.memory_estimate_mb:>8.1f} "
                  f"{100 * res.gap:>6.2f} {'yes' if steps['valid'] else 'NO':>5}")
            phases = ", ".join(f"{k} {v:.2f} s" for k, v in res.phase_s.items())
            print(f"{'':>6} planner phases: {phases}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
