"""Control under faults: the paper's Table "average_errors", fixed as in CASES.md.

One BlueROV2 flies the helix around cage_1 of world W0 (centre (0, 0), radius 3.0 m, z 0 -> -5,
pitch 0.5 m per turn, 0.25 m/s along the path, heading at the net centre, starting at rest on the
first point, no current) under Normal, F2, F2,5 and F2,4,5 (thrusters failed from t = 0).
Mean absolute error in x, y, z (m) and wrapped yaw (rad) over the whole helix.

With thrusters 2, 4 and 5 lost, surge and yaw are driven by the same two thrusters (1 and 3;
``N ~= -0.24 X``), so yaw is not independently controllable: the allocator's row weights decide the
trade-off between position and heading. Two extra F2,4,5 rows show it (position priority, yaw
priority).

Why F2,4,5 settles at a constant heading offset of ~0.47 rad: keeping the heading at the centre
needs a yaw moment ``N ~= -N_r r`` with ``r = V / R``; the only source of N also produces ``X = N /
-0.24``, much more surge force than the centripetal force needs. In steady state that surge force
is balanced by surge damping, which needs a body surge velocity ``u``: the vehicle turns away from
the centre until part of its tangential velocity lies along its x axis. In the linear damping
regime ``sin(offset) = u / V`` does not depend on V, so slowing down does not remove it; exact
position tracking with this heading offset is the best the vehicle can do, and giving yaw more
weight only trades it for radial drift (see the yaw-priority row and its ``view`` error).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from aquachat.guidance.helix import HelixTrajectory
from aquachat.vehicle.conditions import RealisticConditions
from aquachat.vehicle.control import PIDGains
from aquachat.vehicle.current import WaterCurrent
from aquachat.vehicle.params import NET_BUOYANCY_SCALE, BlueROV2Params
from aquachat.vehicle.physics import SimulationDivergedError
from aquachat.vehicle.sensors import SensorSuite, realistic_suite
from aquachat.vehicle.sim import DEFAULT_WEIGHTS, CurrentModel, SimResult, VehicleSpec, simulate
from aquachat.vehicle.thrusters import ThrusterFault, ThrusterParams

__all__ = [
    "CONDITIONS",
    "PAPER_TABLE",
    "GOALS",
    "AXES",
    "TRADEOFF_ROWS",
    "ConditionResult",
    "ControlBenchResult",
    "control_helix",
    "run_control_bench",
    "run_condition",
    "mismatched_plant",
    "ROBUST_CURRENT",
    "REALISTIC_MODEL_ERROR",
    "REALISTIC_SEEDS",
    "REALISTIC_TILT_LIMIT",
    "REALISTIC_WATER",
    "REALISTIC_CONTROL",
    "TILT_GOAL",
    "RealisticBenchResult",
    "RealisticRow",
    "realistic_plant",
    "run_realistic_bench",
    "run_realistic_condition",
]

AXES: tuple[str, ...] = ("x", "y", "z", "yaw")

CONDITIONS: dict[str, tuple[int, ...]] = {
    "Normal": (),
    "F2": (2,),
    "F2,5": (2, 5),
    "F2,4,5": (2, 4, 5),
}
"""Fault conditions: failed (1-based) thrusters."""

PAPER_TABLE: dict[str, dict[str, float]] = {
    "Normal": {"x": 0.118, "y": 0.118, "z": 0.077, "yaw": 0.155},
    "F2": {"x": 0.118, "y": 0.118, "z": 0.078, "yaw": 0.156},
    "F2,5": {"x": 0.120, "y": 0.119, "z": 0.081, "yaw": 0.156},
    "F2,4,5": {"x": 0.110, "y": 0.110, "z": 0.081, "yaw": 1.011},
}
"""The paper's Table "average_errors" (mean absolute tracking error; m, rad)."""

GOALS: dict[str, float] = {"x": 0.06, "y": 0.06, "z": 0.04, "yaw": 0.08}
"""Issue goal for Normal, F2, F2,5: at most half the paper's errors (m, rad)."""

TRADEOFF_ROWS: dict[str, tuple[tuple[int, ...], tuple[float, ...]]] = {
    "F2,4,5 position-priority": ((2, 4, 5), (1.0, 1.0, 1.0, 0.01, 0.01, 0.1)),
    "F2,4,5 yaw-priority": ((2, 4, 5), (1.0, 1.0, 1.0, 0.01, 0.01, 100.0)),
}
"""Extra F2,4,5 rows: allocator row weights (X, Y, Z, K, M, N) trading position for yaw."""


def mismatched_plant(scale: float = 1.3) -> BlueROV2Params:
    """Plant for the robustness rows: hydrodynamic coefficients x ``scale``, 1 N positive
    buoyancy, z_g 0.03 m; the controller keeps the nominal model."""
    p = BlueROV2Params()
    return BlueROV2Params(
        added_mass=tuple(scale * a for a in p.added_mass),
        linear_damping=tuple(scale * a for a in p.linear_damping),
        quadratic_damping=tuple(scale * a for a in p.quadratic_damping),
        r_g=(0.0, 0.0, 0.03),
        buoyancy=p.weight + 1.0,
    )


ROBUST_CURRENT = CurrentModel(force=(2.0, 1.0, 0.0), gust_std=2.0, gust_time_constant=5.0)
"""Disturbance of the robustness rows: constant 2.2 N plus 2 N (std) gusts, 5 s correlation."""


def control_helix(speed: float = 0.25, pitch: float = 0.5) -> HelixTrajectory:
    """The benchmark helix of CASES.md: around cage_1 of world W0 (``paper-w0``), radius 3.0 m,
    top-to-bottom, starting east of the centre, counter-clockwise."""
    from aquachat.world import builtin_scenario

    cage = next(c for c in builtin_scenario("paper-w0").cages if c.id == "cage_1")
    return HelixTrajectory.for_cage(
        cage, clearance=0.5, pitch=pitch, speed=speed, direction="top-to-bottom"
    )


@dataclass(frozen=True)
class ConditionResult:
    """One row of the benchmark.

    Attributes
    ----------
    name : str
    failed : tuple of int
        Failed thrusters (1-based).
    weights : tuple of 6 float
        Allocator row weights used.
    errors : dict axis -> mean absolute error (m, rad)
    standoff_error : float
        Mean |distance to the net centre - radius|, m.
    view_error : float
        Mean |angle between the heading and the direction to the net centre| seen from the
        actual position, rad (what the camera sees).
    energy_wh : float
        Thruster electrical energy over the run, Wh.
    result : SimResult
    """

    name: str
    failed: tuple[int, ...]
    weights: tuple[float, ...]
    errors: dict[str, float]
    standoff_error: float
    view_error: float
    energy_wh: float
    result: SimResult = field(repr=False)

    @property
    def paper(self) -> dict[str, float] | None:
        """The paper's row for this condition (by fault set), or None."""
        for name, f in CONDITIONS.items():
            if f == self.failed:
                return PAPER_TABLE[name]
        return None

    def meets_goal(self) -> bool:
        """Errors at most :data:`GOALS` on every axis."""
        return all(self.errors[a] <= GOALS[a] for a in AXES)

    def as_dict(self) -> dict[str, object]:
        """JSON-ready row (no time series)."""
        return {
            **{a: self.errors[a] for a in AXES},
            "failed_thrusters": list(self.failed),
            "weights": list(self.weights),
            "standoff_error_m": self.standoff_error,
            "view_error_rad": self.view_error,
            "energy_wh": self.energy_wh,
            "paper": self.paper,
        }


@dataclass(frozen=True)
class ControlBenchResult:
    """All rows plus the settings."""

    rows: dict[str, ConditionResult]
    settings: dict[str, object]

    def as_dict(self) -> dict[str, object]:
        """JSON-ready: ``{"conditions": {name: {axis: value, ...}}, "paper": ..., ...}``."""
        return {
            "conditions": {k: v.as_dict() for k, v in self.rows.items()},
            "paper": PAPER_TABLE,
            "goals": GOALS,
            "settings": self.settings,
        }

    @property
    def results(self) -> dict[str, SimResult]:
        """Time series per row."""
        return {k: v.result for k, v in self.rows.items()}


def _metrics(res: SimResult, helix: HelixTrajectory) -> tuple[float, float]:
    d = res.position[:, :2] - np.asarray(helix.center)
    standoff = float(np.mean(np.abs(np.hypot(d[:, 0], d[:, 1]) - helix.radius)))
    to_centre = np.arctan2(-d[:, 1], -d[:, 0])
    view = np.abs((to_centre - res.yaw + math.pi) % (2 * math.pi) - math.pi)
    return standoff, float(np.mean(view))


def run_condition(
    name: str,
    failed: Sequence[int],
    weights: Sequence[float] | None = None,
    *,
    helix: HelixTrajectory | None = None,
    duration: float | None = None,
    gains: PIDGains | None = None,
    current: CurrentModel | None = None,
    rng: np.random.Generator | None = None,
    dt: float = 0.02,
    plant: BlueROV2Params | None = None,
) -> ConditionResult:
    """Fly the helix with the given thrusters failed from t = 0 (see :func:`run_control_bench`).

    ``plant`` (default nominal) is the simulated vehicle; the controller always uses the nominal
    model, so a different plant is a parameter-mismatch experiment.
    """
    helix = helix or control_helix()
    w = tuple(float(x) for x in (weights if weights is not None else DEFAULT_WEIGHTS))
    spec = VehicleSpec(
        helix,
        faults=tuple(ThrusterFault(int(i), 0.0, 0.0) for i in failed),
        weights=w,
        gains=gains,
        model=BlueROV2Params(),
    )
    res = simulate(
        [spec], duration=duration, dt=dt, current=current, rng=rng, params=plant or BlueROV2Params()
    )[0]
    standoff, view = _metrics(res, helix)
    return ConditionResult(
        name=name,
        failed=tuple(int(i) for i in failed),
        weights=w,
        errors=res.mean_abs_error(),
        standoff_error=standoff,
        view_error=view,
        energy_wh=res.energy_wh,
        result=res,
    )


def run_control_bench(
    weights: Sequence[float] | None = None,
    *,
    duration: float | None = None,
    tradeoff: bool = True,
    conditions: Mapping[str, tuple[int, ...]] | None = None,
    gains: PIDGains | None = None,
    dt: float = 0.02,
    robust: bool = False,
    seed: int = 0,
) -> ControlBenchResult:
    """Run the fault benchmark.

    Parameters
    ----------
    weights : 6 floats or None
        Allocator row weights (X, Y, Z, K, M, N) for the main rows (default
        :data:`~aquachat.vehicle.sim.DEFAULT_WEIGHTS`).
    duration : float or None
        Simulated time, s (default: the whole helix, about 754 s). Shorter is for tests only.
    tradeoff : bool
        Add the F2,4,5 position-/yaw-priority rows (:data:`TRADEOFF_ROWS`).
    conditions : mapping name -> failed thrusters, optional
        Main rows (default :data:`CONDITIONS`).
    gains : PIDGains or None
    dt : float
        Control period, s.
    robust : bool
        Add rows "<condition> +mismatch+current": plant :func:`mismatched_plant`, current
        :data:`ROBUST_CURRENT` (gusts from ``numpy.random.default_rng(seed)``).
    seed : int
        Seed of the robustness rows' gusts.

    Returns
    -------
    ControlBenchResult
    """
    helix = control_helix()
    rows: dict[str, ConditionResult] = {}
    for name, failed in (conditions or CONDITIONS).items():
        rows[name] = run_condition(
            name, failed, weights, helix=helix, duration=duration, gains=gains, dt=dt
        )
    if tradeoff:
        for name, (failed, w) in TRADEOFF_ROWS.items():
            rows[name] = run_condition(
                name, failed, w, helix=helix, duration=duration, gains=gains, dt=dt
            )
    if robust:
        for name, failed in (conditions or CONDITIONS).items():
            label = f"{name} +mismatch+current"
            rows[label] = run_condition(
                label,
                failed,
                weights,
                helix=helix,
                duration=duration,
                gains=gains,
                dt=dt,
                current=ROBUST_CURRENT,
                rng=np.random.default_rng(seed),
                plant=mismatched_plant(),
            )
    settings = {
        "helix": {
            "center": list(helix.center),
            "radius_m": helix.radius,
            "z_top": helix.z_top,
            "z_bottom": helix.z_bottom,
            "pitch_m": helix.pitch,
            "speed_mps": helix.speed,
            "direction": helix.direction,
            "duration_s": helix.duration,
        },
        "simulated_s": helix.duration if duration is None else float(duration),
        "control_rate_hz": 1.0 / dt,
        "weights": list(weights) if weights is not None else list(DEFAULT_WEIGHTS),
        "current": None,
        "robust_rows": (
            {
                "plant": "added mass and damping x1.3, buoyancy W + 1 N, z_g 0.03 m",
                "current_force_n": list(ROBUST_CURRENT.force),
                "gust_std_n": ROBUST_CURRENT.gust_std,
                "gust_time_constant_s": ROBUST_CURRENT.gust_time_constant,
                "seed": seed,
            }
            if robust
            else None
        ),
    }
    return ControlBenchResult(rows=rows, settings=settings)


# ---------------------------------------------------------------------------------------------
# realistic conditions: sensors + navigation filter, moving water, model error, tilt safety
# ---------------------------------------------------------------------------------------------
REALISTIC_MODEL_ERROR: float = 0.3
"""+-30 % on every model parameter of the plant (:meth:`BlueROV2Params.perturbed`,
:meth:`ThrusterParams.perturbed`: mass, inertia, added mass, damping, CG offset, net buoyancy,
thruster lags and thrust coefficients)."""

REALISTIC_WATER = WaterCurrent(
    velocity=(0.3 * math.cos(math.radians(30.0)), 0.3 * math.sin(math.radians(30.0)), 0.0),
    profile="power",
    seabed_depth_m=30.0,
    gust_std=0.05,
    gust_time_constant=10.0,
)
"""0.3 m/s at the surface towards 30 deg north of east, 1/7 power law to a 30 m seabed (0.29 m/s
at 5 m), Gauss-Markov gusts of 0.05 m/s over 10 s."""

REALISTIC_TILT_LIMIT: float = 0.45
"""Tilt-safe allocation limit of the realistic rows, rad (:attr:`VehicleSpec.tilt_limit`)."""

TILT_GOAL: float = 0.5
"""Issue goal for F2,4,5: never above this roll or pitch, rad."""

REALISTIC_SEEDS: tuple[int, ...] = (0, 1, 2, 3, 4)
"""Seeds of the realistic rows (each: one plant, one sensor-noise and gust realisation)."""

REALISTIC_CONTROL: dict[str, object] = {
    k: v
    for k, v in RealisticConditions().vehicle_options().items()
    if k != "tilt_limit"
}
"""The realistic controller's :class:`VehicleSpec` keywords beyond the tilt limit, those of
``aquachat mission --conditions realistic`` (:meth:`RealisticConditions.vehicle_options`):
axis-priority tilt safety, active roll righting, reference governor."""


def realistic_plant(seed: int, fraction: float = REALISTIC_MODEL_ERROR) -> tuple[
    BlueROV2Params, ThrusterParams
]:
    """The plant of seed ``seed``: the nominal model and T200s, each parameter off by up to
    ``fraction`` (from ``numpy.random.default_rng(seed)``); the same vehicle under every fault
    condition of that seed."""
    rng = np.random.default_rng(seed)
    return BlueROV2Params().perturbed(rng, fraction), ThrusterParams().perturbed(rng, fraction)


_ROW_KEYS: tuple[str, ...] = (*AXES, "max_abs_pitch", "max_abs_roll", "governor_delay_s")
"""Per-seed figures a realistic row summarises (median, worst)."""


@dataclass(frozen=True)
class RealisticRow:
    """One condition over all seeds of the realistic benchmark.

    Attributes
    ----------
    name : str
    failed : tuple of int
    weights : tuple of 6 float
    per_seed : list of dict
        Per seed: ``seed``, mean absolute ``x``, ``y``, ``z`` (m) and ``yaw`` (rad) errors of the
        *true* state against the reference, ``max_abs_pitch``, ``max_abs_roll`` (rad),
        ``navigation`` (RMS of estimate - truth: position, depth, velocity, yaw).
    """

    name: str
    failed: tuple[int, ...]
    weights: tuple[float, ...]
    per_seed: list[dict[str, object]]

    def _values(self, key: str) -> NDArray[np.float64]:
        """Per-seed values of ``key``; a diverged seed counts as infinitely bad."""
        return np.array(
            [float(r[key]) if key in r else math.inf for r in self.per_seed]  # type: ignore[arg-type]
        )

    @property
    def diverged(self) -> list[dict[str, object]]:
        """Seeds whose run diverged (capsized), with the message."""
        return [r for r in self.per_seed if "diverged" in r]

    @property
    def median(self) -> dict[str, float]:
        """Median over seeds of each axis error and of the largest tilts."""
        return {k: float(np.median(self._values(k))) for k in _ROW_KEYS}

    @property
    def worst(self) -> dict[str, float]:
        """Worst seed of each axis error and of the largest tilts."""
        return {k: float(np.max(self._values(k))) for k in _ROW_KEYS}

    def meets_goal(self) -> bool:
        """Normal/F2/F2,5: every seed within :data:`GOALS`; F2,4,5: every seed's roll and pitch
        within :data:`TILT_GOAL`."""
        w = self.worst
        if self.diverged:
            return False
        if self.failed == (2, 4, 5):
            return w["max_abs_pitch"] <= TILT_GOAL and w["max_abs_roll"] <= TILT_GOAL
        return all(w[a] <= GOALS[a] for a in AXES)

    @property
    def paper(self) -> dict[str, float] | None:
        """The paper's row for this condition (by fault set), or None."""
        for name, f in CONDITIONS.items():
            if f == self.failed:
                return PAPER_TABLE[name]
        return None

    def as_dict(self) -> dict[str, object]:
        """JSON-ready: the medians at the top level, then worst, per seed, goal."""
        def finite(d: dict[str, float]) -> dict[str, float | None]:
            return {k: (v if math.isfinite(v) else None) for k, v in d.items()}

        return {
            **finite(self.median),
            "worst": finite(self.worst),
            "diverged_seeds": [r["seed"] for r in self.diverged],
            "per_seed": self.per_seed,
            "failed_thrusters": list(self.failed),
            "weights": list(self.weights),
            "meets_goal": self.meets_goal(),
            "paper": self.paper,
        }


@dataclass(frozen=True)
class RealisticBenchResult:
    """Rows of the realistic benchmark plus its settings."""

    rows: dict[str, RealisticRow]
    settings: dict[str, object]

    def as_dict(self) -> dict[str, object]:
        """``{"conditions": {name: {"x", "y", "z", "yaw", "max_abs_pitch", ...}}, ...}``."""
        return {
            "conditions": {k: v.as_dict() for k, v in self.rows.items()},
            "statistic": "median over seeds (worst and per seed alongside)",
            "goals": {**GOALS, "F2,4,5 max |pitch|, |roll| (rad)": TILT_GOAL},
            "paper": PAPER_TABLE,
            "settings": self.settings,
        }


def run_realistic_condition(
    name: str,
    failed: Sequence[int],
    seed: int,
    weights: Sequence[float] | None = None,
    *,
    helix: HelixTrajectory | None = None,
    duration: float | None = None,
    water: WaterCurrent = REALISTIC_WATER,
    sensors: SensorSuite | None = None,
    fraction: float = REALISTIC_MODEL_ERROR,
    tilt_limit: float | None = REALISTIC_TILT_LIMIT,
    dt: float = 0.02,
    control: Mapping[str, object] | None = None,
) -> tuple[dict[str, object], SimResult | None]:
    """One seed of one realistic condition: the controller (nominal model) gets the navigation
    filter's estimate from ``sensors`` (default :func:`realistic_suite`); the plant is
    :func:`realistic_plant` of ``seed`` in ``water``; gusts and sensor noise from
    ``numpy.random.default_rng([seed, 1])``. Errors are of the true state. A run whose state
    runs away (a capsize: |pitch| > 1.4 rad) gives ``{"seed", "diverged": message}`` and no
    result.

    ``control`` holds the :class:`VehicleSpec` keywords of the realistic controller (default
    :data:`REALISTIC_CONTROL`: axis-priority tilt safety, roll righting, reference governor;
    ``{}``: the plain tilt-safe controller of the first realistic table). With the governor
    the errors are against the reference the vehicle was given (the helix, held back while
    the vehicle could not keep up); ``governor_delay_s`` says by how much."""
    helix = helix or control_helix()
    w = tuple(float(x) for x in (weights if weights is not None else DEFAULT_WEIGHTS))
    plant, thrusters = realistic_plant(seed, fraction)
    spec = VehicleSpec(
        helix,
        faults=tuple(ThrusterFault(int(i), 0.0, 0.0) for i in failed),
        weights=w,
        model=BlueROV2Params(),
        sensors=sensors or realistic_suite(),
        tilt_limit=tilt_limit,
        **dict(REALISTIC_CONTROL if control is None else control),  # type: ignore[arg-type]
    )
    try:
        res = simulate(
            [spec],
            duration=duration,
            dt=dt,
            params=plant,
            thrusters=thrusters,
            water=water,
            rng=np.random.default_rng([seed, 1]),
        )[0]
    except SimulationDivergedError as err:  # a capsize is a result, not a crash of the bench
        return {"seed": int(seed), "diverged": str(err)}, None
    row: dict[str, object] = {
        "seed": int(seed),
        **res.mean_abs_error(),
        "max_abs_pitch": float(np.max(np.abs(res.pitch))),
        "max_abs_roll": float(np.max(np.abs(res.roll))),
        "navigation": res.navigation_errors(),
    }
    standoff, view = _metrics(res, helix)
    row["standoff_error_m"] = standoff
    row["view_error_rad"] = view
    row["governor_delay_s"] = _governor_delay(res, helix)
    return row, res


def _governor_delay(res: SimResult, helix: HelixTrajectory) -> float:
    """How far (s of helix time) the recorded reference is behind the helix at the end: the
    reference governor's total hold (0 without it)."""
    end = res.reference_position[-1]
    t_end = float(res.t[-1])
    if t_end <= 0.0:
        return 0.0
    ts = np.linspace(0.0, min(t_end, helix.duration), 2001)
    pts = np.array([helix.sample(float(x))[0] for x in ts])
    k = int(np.argmin(np.linalg.norm(pts - end, axis=1)))
    return float(max(min(t_end, helix.duration) - ts[k], 0.0))


def run_realistic_bench(
    seeds: Sequence[int] = REALISTIC_SEEDS,
    *,
    weights: Sequence[float] | None = None,
    duration: float | None = None,
    conditions: Mapping[str, tuple[int, ...]] | None = None,
    tradeoff: bool = False,
    water: WaterCurrent = REALISTIC_WATER,
    fraction: float = REALISTIC_MODEL_ERROR,
    tilt_limit: float | None = REALISTIC_TILT_LIMIT,
    untilted: Sequence[str] = (),
    control: Mapping[str, object] | None = None,
) -> RealisticBenchResult:
    """The realistic benchmark: every condition of :data:`CONDITIONS` (and with ``tradeoff``
    the :data:`TRADEOFF_ROWS`) over ``seeds``; see :func:`run_realistic_condition`.

    ``untilted`` names conditions to run once more without the tilt-safe allocation (rows
    ``"<name> no tilt limit"``): what position the vehicle could hold by leaning over.
    ``control``: the controller's keywords (default :data:`REALISTIC_CONTROL`, see
    :func:`run_realistic_condition`)."""
    helix = control_helix()
    base = conditions or CONDITIONS
    plan: dict[str, tuple[tuple[int, ...], Sequence[float] | None, float | None]] = {
        k: (f, weights, tilt_limit) for k, f in base.items()
    }
    if tradeoff:
        plan.update({k: (f, w, tilt_limit) for k, (f, w) in TRADEOFF_ROWS.items()})
    for name in untilted:
        plan[f"{name} no tilt limit"] = (base[name], weights, None)
    rows: dict[str, RealisticRow] = {}
    for name, (failed, w, tilt) in plan.items():
        per_seed = [
            run_realistic_condition(
                name, failed, s, w, helix=helix, duration=duration, water=water,
                fraction=fraction, tilt_limit=tilt, control=control,
            )[0]
            for s in seeds
        ]
        used = tuple(float(x) for x in (w if w is not None else DEFAULT_WEIGHTS))
        rows[name] = RealisticRow(name, tuple(failed), used, per_seed)
    suite = realistic_suite()
    settings: dict[str, object] = {
        "seeds": [int(s) for s in seeds],
        "simulated_s": helix.duration if duration is None else float(duration),
        "model_error_fraction": fraction,
        "net_buoyancy_error_fraction_of_weight": fraction * NET_BUOYANCY_SCALE,
        "water": water.to_dict(),
        "sensors": suite.to_dict(),
        "controller": "nominal model, navigation EKF estimate (never the true state)",
        "tilt_limit_rad": tilt_limit,
        "control": {k: (list(v) if isinstance(v, tuple) else v) for k, v in
                    (REALISTIC_CONTROL if control is None else control).items()},
        "weights": list(weights) if weights is not None else list(DEFAULT_WEIGHTS),
        "errors_of": "the true state against the reference",
    }
    return RealisticBenchResult(rows=rows, settings=settings)
