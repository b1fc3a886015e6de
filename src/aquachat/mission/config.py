"""Settings of a mission run (:class:`MissionConfig`) and the cage inflation of its paths.

:class:`MissionConfig` holds every knob of :func:`aquachat.mission.executor.run_mission` (SI
units); :data:`PATH_MARGIN_M` is the margin its default RRT* settings inflate the cages by.
"""

from __future__ import annotations

import math
import types
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, is_dataclass, replace
from pathlib import Path
from typing import Any, Literal, Union, get_args, get_origin, get_type_hints

from aquachat.guidance.rrt import RRTStarParams
from aquachat.mission.metrics import DEFAULT_BODY_RADIUS_M
from aquachat.planning.exact.objective import OBJECTIVES, makespan_tolerance
from aquachat.vehicle.conditions import RealisticConditions
from aquachat.vehicle.sim import CurrentModel

__all__ = [
    "PATH_MARGIN_M",
    "REPLANNERS",
    "RUN_CONFIG_KEYS",
    "ConfigError",
    "MissionConfig",
    "RunConfig",
    "dump_run_config",
    "load_run_config",
]

PATH_MARGIN_M: float = DEFAULT_BODY_RADIUS_M + 0.12
"""Inflation of the cages for the ``move_to`` paths, m (0.35): the body radius (0.23 m, half the
BlueROV2's length, :data:`aquachat.mission.metrics.DEFAULT_BODY_RADIUS_M`) plus 0.12 m for
tracking errors; at most :data:`aquachat.world.models.MIN_STANDOFF_CLEARANCE_M`, the clearance
every valid scenario leaves its inspection points (0.4 m in the paper's world: 2.9 m from the
centre of a 2.5 m net), so every ``move_to`` goal stays reachable (``tests/world/test_constants.py``
checks the order)."""


@dataclass(frozen=True)
class MissionConfig:
    """Settings of :func:`run_mission` (SI units).

    Attributes
    ----------
    dt : float
        Control period, s (50 Hz).
    substeps : int
        RK4 sub-steps per control period.
    cruise_speed : float
        Cruise speed of ``move_to`` paths, m/s.
    accel : float
        Acceleration/deceleration of ``move_to`` paths, m/s^2.
    helix_pitch : float
        Vertical distance per helix turn, m (the paper's helix: 0.5).
    helix_speed : float
        Speed along the helix, m/s (0.25).
    helix_ccw : bool
        Helix turns counter-clockwise seen from above.
    arrival_tolerance_m : float
        Distance to a ``move_to`` point that counts as arrived, m.
    arrival_timeout_s : float
        Holding time after which an unreached point is given up (event), s.
    recharge_time_s : float
        Time an ROV stays at an intermediate station, s (0 = instant recharge).
    record_every : int
        Store one sample every this many control steps.
    max_time_s : float
        Simulated time limit, s.
    rrt : RRTStarParams
        RRT* settings of the ``move_to`` paths; cages inflated by :data:`PATH_MARGIN_M`.
    incapable_speed : float
        Cruise speed of an ROV that has lost 4-DOF control (it tracks poorly), m/s.
    turn_rate : float
        Mean yaw rate of the turn in place before a ``move_to`` (towards the direction of
        travel, when that differs by more than 0.05 rad), rad/s.
    detection : {"detector", "known"}
        Fault detector on telemetry (default) or the "known" ablation (see the module doc).
    known_fault_delay_s : float
        Delay of the "known" ablation, s.
    detector_params : object or None
        :class:`~aquachat.mission.detection.DetectorParams` (None = its defaults).
    replan_on_battery : bool
        Replan when the physical SoC falls ``battery_margin_pct`` below the plan level.
    battery_margin_pct : float
        Margin of that trigger, percentage points.
    battery_capacity_wh : float or None
        Pack capacity, Wh (None = the BlueROV2 pack of :mod:`aquachat.mission.battery`).
    hotel_w : float or None
        Hotel load, W (None = :data:`~aquachat.mission.battery.HOTEL_LOAD_W`).
    current : CurrentModel or None
        Ocean current disturbance (gusts draw from a child of the mission rng).
    replan_time_limit_s : float
        Time limit handed to the default :class:`ExactReplanner`, s.
    replan_objective : {"makespan", "distance", "energy"}
        What the default :class:`ExactReplanner` minimises after the fewest dockings: the
        planner's default (makespan) unless set; ``aquachat mission`` sets it to the objective
        the mission was planned with, so a replan keeps the operator's choice.
    replan_makespan_tolerance_s : float or None
        The replanner's makespan tolerance, s (None: the planner's default; only with the
        makespan objective).
    park_when_done : bool
        An ROV docked at its final station is *parked*: on the charger, no thrust, its state
        frozen, its pack not drained, no fault detection (True, default); False keeps it
        holding the station under closed-loop control (and drawing power).
    max_blocked_replans : int
        Replans in a row an ROV may trigger by blocked paths before the mission fails.
    telemetry_every : int
        ESC telemetry (and the fault detector) runs every this many control steps (1: at the
        50 Hz control rate; 2: 25 Hz). The detector is built with that period.
    record_flush_s : float
        Stored samples are handed to the recorder every this many simulated seconds (and at
        the end), so a killed run keeps all but the last stretch.
    min_separation_m : float
        Least centre-to-centre distance of two ROVs, m, checked every control step
        (:mod:`aquachat.mission.separation`: 2 x the 0.23 m body radius plus a margin); a run
        that comes closer is not a success.
    separation_margin_m : float
        Allowance for tracking errors added to ``min_separation_m`` when the executor keeps
        ROVs apart, m: transits are deconflicted at ``min_separation_m + separation_margin_m``
        and station slots are ``min_separation_m + 2 x separation_margin_m`` apart.
    station_slots : int
        Parking slots per docking station (its own point and a ring around it); an ROV that
        finds every slot taken waits at a holding point outside the ring.
    conditions : {"ideal", "realistic"}
        ``ideal`` (default): the controller, the detector and the executor read the true state,
        still water (unless ``current``), the controller's model is the plant. ``realistic``:
        they read each ROV's navigation estimate (sensors + EKF of ``realistic.sensors``), the
        water moves (``realistic.water``), the plant is off by up to ``realistic.model_error``
        (drawn from a child of the run's generator), tilt-safe allocation at
        ``realistic.tilt_limit``; the true state is the plant's and the metrics' only.
    realistic : RealisticConditions
        The settings of ``conditions="realistic"`` (unused when ideal).
    """

    dt: float = 0.02
    substeps: int = 2
    cruise_speed: float = 0.5
    accel: float = 0.1
    helix_pitch: float = 0.5
    helix_speed: float = 0.25
    helix_ccw: bool = True
    arrival_tolerance_m: float = 0.5
    arrival_timeout_s: float = 60.0
    recharge_time_s: float = 0.0
    record_every: int = 5
    max_time_s: float = 30000.0
    rrt: RRTStarParams = field(default_factory=lambda: RRTStarParams(margin=PATH_MARGIN_M))
    detection: Literal["detector", "known"] = "detector"
    known_fault_delay_s: float = 1.0
    detector_params: Any = None
    replan_on_battery: bool = True
    battery_margin_pct: float = 10.0
    battery_capacity_wh: float | None = None
    hotel_w: float | None = None
    current: CurrentModel | None = None
    replan_time_limit_s: float = 5.0
    replan_objective: Literal["makespan", "distance", "energy"] = "makespan"
    replan_makespan_tolerance_s: float | None = None
    incapable_speed: float = 0.25
    turn_rate: float = 0.3
    park_when_done: bool = True
    max_blocked_replans: int = 2
    telemetry_every: int = 1
    record_flush_s: float = 60.0
    min_separation_m: float = 2.0
    separation_margin_m: float = 1.0
    station_slots: int = 7
    conditions: Literal["ideal", "realistic"] = "ideal"
    realistic: RealisticConditions = field(default_factory=RealisticConditions)

    def __post_init__(self) -> None:
        for name in ("dt", "cruise_speed", "accel", "helix_pitch", "helix_speed", "incapable_speed",
                     "turn_rate",
                     "arrival_tolerance_m", "arrival_timeout_s", "max_time_s",
                     "replan_time_limit_s", "record_flush_s"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"MissionConfig.{name} = {v!r} must be finite and > 0")
        for name in ("recharge_time_s", "known_fault_delay_s", "battery_margin_pct",
                     "min_separation_m", "separation_margin_m"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise ValueError(f"MissionConfig.{name} = {v!r} must be finite and >= 0")
        for name in ("substeps", "record_every", "telemetry_every", "station_slots"):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise ValueError(f"MissionConfig.{name} = {v!r} must be an integer >= 1")
        if self.detection not in ("detector", "known"):
            raise ValueError(
                f"MissionConfig.detection = {self.detection!r} must be 'detector' or 'known'"
            )
        if self.replan_objective not in OBJECTIVES:
            raise ValueError(f"MissionConfig.replan_objective = {self.replan_objective!r} must "
                             f"be one of {', '.join(OBJECTIVES)}")
        try:  # the planner's own check of the tolerance (finite, >= 0, makespan only)
            makespan_tolerance(self.replan_makespan_tolerance_s, self.replan_objective)
        except ValueError as err:
            raise ValueError(f"MissionConfig.replan_{err}") from None
        if self.conditions not in ("ideal", "realistic"):
            raise ValueError(
                f"MissionConfig.conditions = {self.conditions!r} must be 'ideal' or 'realistic'"
            )
        if self.battery_capacity_wh is not None and not (
            math.isfinite(self.battery_capacity_wh) and self.battery_capacity_wh > 0
        ):
            raise ValueError(
                f"MissionConfig.battery_capacity_wh = {self.battery_capacity_wh!r} must be > 0"
            )

    @classmethod
    def quick(cls, **changes: Any) -> MissionConfig:
        """A shortened mission for demos and tests: helix pitch 2.5 m (2 turns on a 5 m net
        instead of 10) flown at 0.5 m/s, 5x shorter in time; everything else as the default."""
        base = cls(helix_pitch=2.5, helix_speed=0.5)
        return replace(base, **changes)

    # ------------------------------------------------------------------ files
    def to_dict(self, *, resolve_defaults: bool = False) -> dict[str, Any]:
        """Every field as plain JSON/YAML data (nested settings as mappings, tuples as lists).

        Parameters
        ----------
        resolve_defaults : bool
            Write ``detector_params: None`` as the :class:`DetectorParams` it stands for (what a
            run folder's ``config.yaml`` holds, so every threshold is on record). With False
            (default) ``MissionConfig.from_dict(c.to_dict()) == c``.
        """
        doc = {f.name: _plain(getattr(self, f.name)) for f in fields(self)}
        if resolve_defaults and self.detector_params is None:
            from aquachat.mission.detection import DetectorParams

            doc["detector_params"] = _plain(DetectorParams())
        return doc

    @classmethod
    def from_dict(
        cls, data: Mapping[str, Any], *, base: MissionConfig | None = None
    ) -> MissionConfig:
        """A config from (a part of) :meth:`to_dict`'s output; unspecified fields keep ``base``'s
        values (default: the defaults), nested ones (``rrt``, ``current``,
        ``detector_params``) field by field.

        Raises
        ------
        ConfigError
            An unknown key, a value of the wrong type, or one outside its limit; the message
            names the field (``MissionConfig.rrt.step_size``), the value and the limit.
        """
        from aquachat.mission.detection import DetectorParams

        hints = dict(_hints(cls))
        hints["detector_params"] = DetectorParams | None
        return _from_mapping(cls, data, "MissionConfig", base or cls(), hints)


class ConfigError(ValueError):
    """A mission or run configuration cannot be read: names the field, the value and the limit."""


def _plain(value: Any) -> Any:
    """Dataclasses to dicts, tuples to lists, everything else as is (JSON/YAML scalars)."""
    if is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in fields(value)}
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value


def _hints(cls: type) -> dict[str, Any]:
    return get_type_hints(cls)


def _nested_class(hint: Any) -> type | None:
    """The dataclass a field holds (``X`` or ``X | None``), else None."""
    if get_origin(hint) in (Union, types.UnionType):
        inner = [a for a in get_args(hint) if a is not type(None)]
        hint = inner[0] if len(inner) == 1 else None
    return hint if isinstance(hint, type) and is_dataclass(hint) else None


def _scalar(value: Any, hint: Any, where: str) -> Any:
    """``value`` checked against a field's type hint (numbers, bools, strings, literals,
    optionals, fixed tuples); ints are accepted for floats."""
    origin = get_origin(hint)
    if origin in (Union, types.UnionType):
        args = get_args(hint)
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        if len(inner) == 1:
            return _scalar(value, inner[0], where)
        raise ConfigError(f"{where}: unsupported type {hint!r}")  # pragma: no cover
    if origin is Literal:
        allowed = get_args(hint)
        if value not in allowed:
            choices = ", ".join(map(repr, allowed))
            raise ConfigError(f"{where} = {value!r}: must be one of {choices}")
        return value
    if origin is tuple:
        args = get_args(hint)
        if not isinstance(value, list | tuple) or len(value) != len(args):
            raise ConfigError(f"{where} = {value!r}: must be a list of {len(args)} values")
        return tuple(_scalar(v, a, f"{where}[{k}]") for k, (v, a) in enumerate(zip(value, args,
                                                                                  strict=True)))
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where} = {value!r}: must be true or false")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where} = {value!r}: must be an integer")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{where} = {value!r}: must be a number")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where} = {value!r}: must be a string")
        return value
    if isinstance(hint, type) and is_dataclass(hint):
        raise ConfigError(f"{where} = {value!r}: must be a mapping of its fields")
    raise ConfigError(f"{where}: unsupported type {hint!r}")  # pragma: no cover


def _from_mapping(
    cls: type, data: Any, where: str, base: Any, hints: Mapping[str, Any] | None = None
) -> Any:
    """A ``cls`` dataclass: ``base`` (or the defaults) with the fields ``data`` gives."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where} = {data!r}: must be a mapping of its fields")
    hints = hints if hints is not None else _hints(cls)
    known = [f.name for f in fields(cls) if f.init]
    changes: dict[str, Any] = {}
    for key, value in data.items():
        if key not in known:
            raise ConfigError(f"{where}: unknown key {key!r} (known: {', '.join(known)})")
        nested = _nested_class(hints[key])
        if nested is not None and isinstance(value, Mapping):
            inner_base = getattr(base, key, None) if base is not None else None
            changes[key] = _from_mapping(nested, value, f"{where}.{key}", inner_base)
        else:
            changes[key] = _scalar(value, hints[key], f"{where}.{key}")
    try:
        return replace(base, **changes) if base is not None else cls(**changes)
    except (TypeError, ValueError) as err:
        raise ConfigError(str(err) if where == cls.__name__ else f"{where}: {err}") from None


# ---------------------------------------------------------------------------- run configuration
RUN_CONFIG_KEYS: tuple[str, ...] = (
    "aquachat_version", "seed", "faults", "instruction", "approach", "replanner", "replanner_llm",
    "intent", "mission",
)
"""Top-level keys of a run's ``config.yaml`` (:meth:`RunConfig.to_dict`)."""

REPLANNERS: tuple[str, ...] = ("exact", "mas")
"""Values of :attr:`RunConfig.replanner`: the exact planner, or the MAS language-model
replanner."""


@dataclass(frozen=True)
class RunConfig:
    """Everything besides the world and the plan that a mission run depends on: what a run
    folder's ``config.yaml`` holds and ``aquachat rerun`` reads back.

    Attributes
    ----------
    mission : MissionConfig
        The executor's settings.
    seed : int
        Seed of the run's ``numpy.random.default_rng`` (>= 0).
    faults : tuple of FaultSpec
        Faults injected during the run (those the scenario declares are not repeated here).
    instruction : str or None
        The operator's instruction, when the plan was made from one.
    approach : str or None
        The planning approach that made the plan (``"exact"``, ...), None for a given plan.
    replanner : {"exact", "mas"}
        Who replans at a trigger: the exact planner (default) or the MAS language-model
        replanner (:class:`aquachat.approaches.mas.LLMReplanner`).
    replanner_llm : str or None
        The model spec of the ``"mas"`` replanner (``"openai:MODEL"``, ``"replay:FILE"``); None
        for ``"exact"``. A rerun needs the model's replies again: a ``replay:`` transcript.
    intent : MissionIntent or None
        What the mission had to do (None: inspect every cage).
    aquachat_version : str or None
        The version that wrote the file (None when built in memory; :meth:`to_dict` always
        writes the running version).
    """

    mission: MissionConfig = field(default_factory=MissionConfig)
    seed: int = 0
    faults: tuple[Any, ...] = ()
    instruction: str | None = None
    approach: str | None = None
    intent: Any = None
    aquachat_version: str | None = None
    replanner: str = "exact"
    replanner_llm: str | None = None

    def __post_init__(self) -> None:
        if self.replanner not in REPLANNERS:
            raise ConfigError(f"config.replanner = {self.replanner!r}: must be one of "
                              + ", ".join(map(repr, REPLANNERS)))

    def to_dict(self) -> dict[str, Any]:
        """Plain data for ``config.yaml``: the keys :data:`RUN_CONFIG_KEYS`, every
        :class:`MissionConfig` field under ``mission`` (detector defaults resolved)."""
        from aquachat import __version__

        return {
            "aquachat_version": __version__,
            "seed": self.seed,
            "faults": [_plain(f) for f in self.faults],
            "instruction": self.instruction,
            "approach": self.approach,
            "replanner": self.replanner,
            "replanner_llm": self.replanner_llm,
            "intent": None if self.intent is None else self.intent.model_dump(mode="json"),
            "mission": self.mission.to_dict(resolve_defaults=True),
        }

    @classmethod
    def from_dict(
        cls, data: Mapping[str, Any], *, base_mission: MissionConfig | None = None
    ) -> RunConfig:
        """A run configuration from (a part of) :meth:`to_dict`'s output; unspecified keys
        default (``mission`` fields onto ``base_mission``, default :class:`MissionConfig`).

        Raises
        ------
        ConfigError
            Unknown keys, bad values (the message names the key, the value and the limit).
        """
        if not isinstance(data, Mapping):
            raise ConfigError(f"config = {data!r:.80}: must be a mapping of {RUN_CONFIG_KEYS}")
        for key in data:
            if key not in RUN_CONFIG_KEYS:
                hint = (" (MissionConfig fields go under 'mission:')"
                        if key in {f.name for f in fields(MissionConfig)} else "")
                raise ConfigError(f"config: unknown key {key!r}{hint} "
                                  f"(known: {', '.join(RUN_CONFIG_KEYS)})")
        mission = MissionConfig.from_dict(data.get("mission") or {}, base=base_mission)
        seed = data.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ConfigError(f"config.seed = {seed!r}: must be an integer >= 0")
        for key in ("instruction", "approach", "aquachat_version", "replanner_llm"):
            v = data.get(key)
            if v is not None and not isinstance(v, str):
                raise ConfigError(f"config.{key} = {v!r}: must be a string or null")
        return cls(mission=mission, seed=seed, faults=_faults_from(data.get("faults") or ()),
                   instruction=data.get("instruction"), approach=data.get("approach"),
                   intent=_intent_from(data.get("intent")),
                   aquachat_version=data.get("aquachat_version"),
                   replanner=data.get("replanner", "exact"),
                   replanner_llm=data.get("replanner_llm"))


def _faults_from(items: Any) -> tuple[Any, ...]:
    """Faults from a list of grammar strings (``ROV2:T2@120s``) or :class:`FaultSpec` mappings."""
    from aquachat.mission.faults import FaultSpec, FaultSpecError, parse_fault

    if not isinstance(items, list | tuple):
        raise ConfigError(f"config.faults = {items!r}: must be a list")
    out = []
    for k, item in enumerate(items):
        where = f"config.faults[{k}]"
        try:
            if isinstance(item, str):
                out.append(parse_fault(item))
            else:
                hints = {"rov": str, "thruster": int, "at_s": float, "health": float,
                         "known": bool}
                out.append(_from_mapping(FaultSpec, item, where, None, hints))
        except FaultSpecError as err:
            raise ConfigError(f"{where}: {err}") from None
    return tuple(out)


def _intent_from(data: Any) -> Any:
    if data is None:
        return None
    from pydantic import ValidationError

    from aquachat.planning.intent import MissionIntent

    try:
        return MissionIntent.model_validate(data)
    except ValidationError as err:
        problems = "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in err.errors())
        raise ConfigError(f"config.intent: {problems}") from None


def dump_run_config(config: RunConfig) -> str:
    """``config.yaml`` text of a run configuration (YAML, keys in :data:`RUN_CONFIG_KEYS` order;
    floats written exactly)."""
    import yaml

    return yaml.safe_dump(config.to_dict(), sort_keys=False, allow_unicode=True)


def load_run_config(path: str | Path, *, base_mission: MissionConfig | None = None) -> RunConfig:
    """Read a ``config.yaml`` (complete, or partial: unspecified keys default).

    The file is read boundedly and strictly (:mod:`aquachat._input`: a regular file within
    the input size limit, UTF-8; YAML without tags, few aliases, no duplicate keys).

    Raises
    ------
    ConfigError
        The file cannot be read (missing, too large, not a regular file), is not (strict) YAML,
        or holds an unknown key or a bad value.
    """
    from aquachat._input import InputRejected, load_yaml_strict, read_text_bounded

    p = Path(path)
    try:
        text = read_text_bounded(p, what="config file")
    except InputRejected as err:
        raise ConfigError(f"cannot read config file {p}: {'; '.join(err.problems)}") from None
    try:
        data = load_yaml_strict(text, source=str(p), what="config file")
    except InputRejected as err:
        raise ConfigError(f"config file {p} is not YAML: {'; '.join(err.problems)}") from None
    return RunConfig.from_dict(data if data is not None else {}, base_mission=base_mission)
