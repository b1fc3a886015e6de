"""Benchmark: thruster fault detection from ESC telemetry (:mod:`aquachat.mission.detection`).

Run ``python benchmarks/bench_detection.py [--runs 200] [--seed 0] [--long-runs 12]``.

1. A seeded batch of ``--runs`` 40 s single-ROV helix runs (random start, current up to 5 N,
   1 N gusts, random ESC biases; 75 % with one fault: failed, or degraded to 0.3-0.7, random
   thruster and onset; telemetry and motion measurements) for four conditions: current + rpm
   (default noise), current only, current + rpm with 3x the noise the detector assumes, and
   fouled props (degraded only, telemetry follows the command: only the motion path sees it).
2. ``--long-runs`` fault-free 300 s runs for the false-alarm rate, with the nominal plant and
   with a mismatched one (hydrodynamics x 1.3, +1 N buoyancy, z_g 0.03 m).
3. ``--robust-runs`` (default 100) seeded 40 s runs per case with the plant's thruster lag and
   thrust coefficient each drawn from +-30 % (:func:`aquachat.bench.detection.evaluate_robust`;
   onset U(20, 30) s, the time before it the detector's learning time): failed, degraded 0.6
   and 0.8 (a fouled or damaged prop: the telemetry follows the command), each with rpm +
   current telemetry and with none (the stock Basic ESC: motion alone), a weak motor 0.6
   (telemetry follows the thrust) with telemetry, fault-free runs, and -- motion alone -- the
   same with +-30 % on every vehicle parameter too (mass, inertia, added mass, damping,
   buoyancy) and the detector's ``plant_error_band = 0.3``. ``--robust-only`` runs just this
   part; ``--cases NAME,...`` picks rows by name.
   ``--margins`` prints, over the fault-free runs without telemetry, how near each came to a
   declaration (:func:`aquachat.bench.detection.motion_margin`, its largest over the run: 1
   for ``motion_confirm_s`` declares).
4. Cost per ``FaultDetector.update`` (µs; telemetry only, and with the motion estimator) and per
   ``TelemetryModel.measure``, with the ratio to one ``Physics.step`` of one vehicle measured in
   the same run (the baseline).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from aquachat.bench.control import mismatched_plant
from aquachat.bench.detection import (
    DetectionStats,
    evaluate_detection,
    evaluate_robust,
    motion_margin,
)
from aquachat.mission.detection import DetectorParams, FaultDetector
from aquachat.mission.telemetry import TelemetryModel
from aquachat.vehicle.physics import Physics

__all__ = [
    "ROBUST_CASES",
    "fault_free_margins",
    "main",
    "per_call_us",
    "print_stats",
    "robust_row",
    "robust_table",
]

ROBUST_CASES: tuple[tuple[str, float | None, str, tuple[str, ...], float], ...] = (
    ("failed", 0.0, "command", ("rpm+current", "none"), 0.0),
    ("degraded 0.6 (prop)", 0.6, "command", ("rpm+current", "none"), 0.0),
    ("degraded 0.8 (prop)", 0.8, "command", ("rpm+current", "none"), 0.0),
    ("weak motor 0.6", 0.6, "thrust", ("rpm+current",), 0.0),
    ("fault-free", None, "command", ("rpm+current", "none"), 0.0),
    ("whole plant: failed", 0.0, "command", ("none",), 0.3),
    ("whole plant: degraded 0.6 (prop)", 0.6, "command", ("none",), 0.3),
    ("whole plant: fault-free", None, "command", ("none",), 0.3),
)
"""(name, health, what the telemetry of a degraded thruster follows, ESC telemetry modes, the
relative error of every other vehicle parameter, which the detector is told as its
``plant_error_band``) of the robust table; false alarms are counted over every run's fault-free
time before its onset, a thruster other than the faulty one declared after it is counted apart.
"""


def robust_row(
    name: str, health: float | None, reads: str, esc: str, plant_error: float, runs: int,
    seed: int,
) -> str:
    """One Markdown row of the robust table (see :func:`robust_table`)."""
    params = DetectorParams(plant_error_band=plant_error)
    t0 = time.perf_counter()
    st = evaluate_robust(
        health, runs, np.random.default_rng(seed), esc=esc, degraded_reads=reads,  # type: ignore[arg-type]
        hydro_fraction=plant_error, params=params,
    )
    wall = time.perf_counter() - t0
    d = st.delays()
    delay = (
        "—"
        if health is None or d.size == 0
        else f"{np.median(d):.2f} / {np.percentile(d, 95):.2f} / {d.max():.2f}"
    )
    missed = "—" if health is None else f"{st.missed()} of {st.n_faulty}"
    fast = "—" if health is None else f"{int(np.sum(d < 3.0))} of {st.n_faulty}"
    before = sum(
        1 for o in st.outcomes for x in o.false_alarms if o.fault is None or x.t < o.fault.at_s
    )
    wrong = sum(
        1
        for o in st.outcomes
        if o.fault is not None and any(x.t >= o.fault.at_s for x in o.false_alarms)
    )
    wrong_txt = "—" if health is None else str(wrong)
    hours = st.fault_free_hours
    return (
        f"| {name} | {esc} | {st.n_runs} | {before / hours:.2f} ({before}, {hours:.2f} h) | "
        f"{wrong_txt} | {missed} | {fast} | {delay} | {wall:.0f} |"
    )


def robust_table(runs: int, seed: int, names: set[str] | None = None) -> list[str]:
    """Markdown rows of the robust detector table (see the module docstring): per case and ESC
    telemetry, false alarms per hour of healthy operation (before each run's onset, or the
    whole run; count and hours), runs in which a thruster other than the faulty one was declared
    after the onset, missed detections, faults found within 3 s, detection delay median / p95 /
    worst; only the cases in ``names`` when given."""
    rows = [
        "| case | ESC telemetry | runs | false alarms, healthy vehicle: per h (count, h) | "
        "wrong thruster declared after the onset (runs) | missed | found < 3 s | "
        "delay median / p95 / worst (s) | wall (s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, health, reads, escs, plant_error in ROBUST_CASES:
        if names is not None and name not in names:
            continue
        for esc in escs:
            rows.append(robust_row(name, health, reads, esc, plant_error, runs, seed))
            print(rows[-1], flush=True)
    return rows


def fault_free_margins(runs: int, seed: int) -> list[float]:
    """Per fault-free robust run without telemetry (``evaluate_robust(None, runs, seed)``): the
    largest :func:`motion_margin` over the run (< 1: never at all four limits at once)."""
    worst: list[float] = []
    last: list[object] = [None]

    def observe(t: float, det: object, phys: object) -> None:
        if det is not last[0]:  # a new run has a new detector
            last[0] = det
            worst.append(0.0)
        worst[-1] = max(worst[-1], motion_margin(det))  # type: ignore[arg-type]

    evaluate_robust(None, runs, np.random.default_rng(seed), esc="none", on_step=observe)
    return worst


def print_stats(title: str, stats: DetectionStats, seconds: float) -> None:
    """Print the rows of :meth:`DetectionStats.table` under a title."""
    print(f"\n## {title}  ({seconds:.1f} s wall)")
    for name, value in stats.table():
        print(f"  {name:<42} {value}")


def per_call_us(fn: object, n: int) -> float:
    """Best of 3 timings of ``n`` calls of ``fn()``, µs per call."""
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()  # type: ignore[operator]
        best = min(best, time.perf_counter() - t0)
    return best / n * 1e6


def main(argv: list[str] | None = None) -> None:
    """Entry point (see the module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--long-runs", type=int, default=12)
    ap.add_argument("--calls", type=int, default=20000)
    ap.add_argument("--robust-runs", type=int, default=100)
    ap.add_argument("--robust-only", action="store_true")
    ap.add_argument("--cases", default=None, help="robust rows to run, comma-separated names")
    ap.add_argument("--margins", action="store_true",
                    help="how near the fault-free runs came to a declaration, then stop")
    args = ap.parse_args(argv)

    if args.margins:
        m = np.array(fault_free_margins(args.robust_runs, args.seed))
        k = int(np.argmax(m))
        print(f"fault-free margins, {m.size} runs, seed {args.seed}: median {np.median(m):.2f}, "
              f"p95 {np.percentile(m, 95):.2f}, max {m.max():.2f} (run {k}); 1 declares")
        return

    if args.robust_runs > 0:
        print(f"\n## robust detector, +-30 % lag and thrust coefficient, {args.robust_runs} runs "
              "x 40 s per case, onset U(20, 30) s", flush=True)
        names = None if args.cases is None else set(args.cases.split(","))
        robust_table(args.robust_runs, args.seed, names)
    if args.robust_only:
        return

    conditions = [
        ("current + rpm telemetry", {}),
        ("current-only telemetry", {"report_rpm": False}),
        ("current + rpm, 3x the assumed noise", {"noise_scale": 3.0}),
        ("fouled props (telemetry-blind), degraded only", {"degraded_reads": "command",
                                                           "p_failed": 0.0}),
    ]
    for title, kw in conditions:
        t0 = time.perf_counter()
        stats = evaluate_detection(args.runs, np.random.default_rng(args.seed), **kw)
        print_stats(f"{title}, {args.runs} runs x 40 s", stats, time.perf_counter() - t0)

    if args.long_runs > 0:
        for title, plant in (("nominal plant", None), ("mismatched plant", mismatched_plant(1.3))):
            t0 = time.perf_counter()
            stats = evaluate_detection(
                args.long_runs,
                np.random.default_rng(args.seed + 1),
                duration_s=300.0,
                p_no_fault=1.0,
                plant=plant,
            )
            print_stats(
                f"fault-free, {title}, {args.long_runs} runs x 300 s",
                stats,
                time.perf_counter() - t0,
            )

    # cost per call
    rng = np.random.default_rng(args.seed)
    model = TelemetryModel()
    cmd = np.array([6.0, -4.0, 3.0, 1.5, 2.0, -2.5])
    tel = model.measure(cmd, cmd, np.ones(6), rng)
    tel_cur = TelemetryModel(report_rpm=False).measure(cmd, cmd, np.ones(6), rng)
    det = FaultDetector(DetectorParams(), 0.02)
    phys = Physics(1)
    phys_cmd = np.zeros((1, 6))
    health = np.ones(6)
    n = args.calls
    us_update = per_call_us(lambda: det.update(1.0, cmd, tel), n)
    us_update_cur = per_call_us(lambda: det.update(1.0, cmd, tel_cur), n)
    nu = np.array([0.2, 0.05, 0.01, 0.0, 0.01, 0.08])
    acc = np.zeros(6)
    eta = np.zeros(6)
    us_motion = per_call_us(lambda: det.update(1.0, cmd, tel, nu=nu, nu_dot_meas=acc, eta=eta), n)
    us_measure = per_call_us(lambda: model.measure(cmd, cmd, health, rng), n)
    us_step = per_call_us(lambda: phys.step(phys_cmd), n)
    print(f"\n## cost per call ({n} calls, best of 3)")
    print(f"  {'Physics.step, 1 vehicle (baseline)':<42} {us_step:7.2f} µs   1.00x")
    for name, us in (
        ("FaultDetector.update (current + rpm)", us_update),
        ("FaultDetector.update (current only)", us_update_cur),
        ("FaultDetector.update (+ motion estimator)", us_motion),
        ("TelemetryModel.measure", us_measure),
    ):
        print(f"  {name:<42} {us:7.2f} µs   {us / us_step:.2f}x")
    met = max(us_update, us_update_cur, us_motion) < 20.0
    print(f"  target: update < 20 µs -> {'met' if met else 'MISSED'}")


if __name__ == "__main__":
    main()
