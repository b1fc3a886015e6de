"""Navigation filter accuracy per sensor setup: RMS of estimate - truth on the control helix.

For each named setup of :data:`aquachat.vehicle.sensors.SENSOR_SUITES` the vehicle flies the
control benchmark's helix (Normal, healthy thrusters) with its controller on the EKF's estimate
(:mod:`aquachat.vehicle.navigation`), in the realistic water (0.3 m/s, power-law profile, gusts)
and with a +-30 % plant (:func:`aquachat.bench.control.realistic_plant`), over seeds. Prints
per setup the median (worst) over seeds of the RMS horizontal position, depth, body velocity and
yaw errors of the estimate, the tracking error of the true state, and the filter's cost per
control step. The baseline in the same run is the raw sensor: the RMS error of the position fixes
themselves (what a controller reading the USBL directly would see).

    python benchmarks/bench_navigation.py [--seeds 3] [--seconds 300]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from aquachat.bench.control import REALISTIC_WATER, control_helix, realistic_plant
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.sensors import SENSOR_SUITES, SensorSuite
from aquachat.vehicle.sim import VehicleSpec, simulate

__all__ = ["main"]


def _run(suite: SensorSuite, seed: int, seconds: float) -> tuple[dict[str, float], float]:
    plant, thrusters = realistic_plant(seed)
    spec = VehicleSpec(control_helix(), model=BlueROV2Params(), sensors=suite, tilt_limit=0.45)
    t0 = time.perf_counter()
    r = simulate([spec], duration=seconds, params=plant, thrusters=thrusters,
                 water=REALISTIC_WATER, rng=np.random.default_rng([seed, 1]))[0]
    wall = time.perf_counter() - t0
    nav = r.navigation_errors()
    track = r.mean_abs_error()
    nav["track_xy"] = float(np.hypot(track["x"], track["y"]))
    return nav, wall / (seconds / 0.02)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=300.0)
    args = ap.parse_args(argv)
    seeds = range(args.seeds)
    suite0 = SENSOR_SUITES["usbl+dvl"]
    assert suite0.position is not None
    raw = suite0.position.noise_std * np.sqrt(2.0)
    print(f"{args.seconds:.0f} s of the helix per run, seeds {list(seeds)}; controller on the "
          f"estimate; baseline: raw USBL fix RMS horizontal error {raw:.3f} m")
    head = ("setup", "position m", "depth m", "velocity m/s", "yaw rad", "track xy m", "us/step")
    print(f"{head[0]:28s}" + "".join(f"{h:>20s}" for h in head[1:]))
    for name, suite in SENSOR_SUITES.items():
        rows = [_run(suite, s, args.seconds) for s in seeds]
        cells = []
        for key in ("position", "depth", "velocity", "yaw", "track_xy"):
            v = np.array([r[0][key] for r in rows])
            cells.append(f"{np.median(v):.4f} ({np.max(v):.4f})")
        cost = np.median([r[1] for r in rows]) * 1e6
        print(f"{name:28s}" + "".join(f"{c:>20s}" for c in cells) + f"{cost:>20.0f}")
    print("cells: median (worst) over seeds of the RMS error of the estimate against the truth; "
          "us/step: wall time of one control step of the whole simulation (plant, control, "
          "sensors, filter)")


if __name__ == "__main__":
    main()
