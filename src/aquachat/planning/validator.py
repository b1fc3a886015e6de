"""The plan validator: RULES.md hard rules 1-8 and soft rules, as a list of named checks.

Every planner (the exact solver, a language model, a person) is judged by :func:`validate_plan`.
The validator is organised like Gymnasium's ``env_checker``: each rule is a function
``check(ctx: CheckContext) -> list[Finding]`` registered under its name with
:func:`register_check`; :func:`validate_plan` builds one :class:`CheckContext` (the parsed plan,
one :func:`~aquachat.planning.rollout.rollout` and one controllability verdict per ROV) and runs
the checks in registration order.

Hard rules (severity ``"error"``; any one makes the plan invalid): ``syntax`` (1), ``move_targets``
(2), ``inspections`` (3), ``direction`` (4), ``battery`` (5), ``thrusters`` (6), ``docking`` (7),
``task`` (8). Soft rules (severity ``"warning"``; a plan with only warnings is valid):
``docking_distance``, ``optimality`` (run only when a reference optimum distance is given),
``status_fields``, ``no_repeat``, ``helix_start_depth``.

Precise readings (numbers are the scenario's :class:`~aquachat.world.models.RuleSettings`)
----------------------------------------------------------------------------------------
- Float noise: every limit is compared with a slack of :data:`FLOAT_TOL` = 1e-9 (so a standoff
  of 3.1 m against 3.0 +/- 0.1 m passes although ``3.1 - 3.0 > 0.1`` in binary floating point).
- Rule 1: the plan must read without issues (:func:`aquachat.planning.grammar.read_plan`), have
  one key per ROV of the world and no other, and every target must be a cage or station of the
  world (``inspect_net`` a cage). Actions with syntax problems are left out of the other checks.
- Rule 2: a docking ``move_to`` is within ``station_tolerance`` of the station horizontally
  and ``|z| <= station_tolerance``; a cage ``move_to`` is at horizontal distance ``d`` from the
  centre with ``|d - standoff| <= standoff_tolerance`` and ``net_bottom <= z <= net_top``.
- Rule 3: ``inspect_net(c)`` directly after ``move_to(c)``; ``distance == standoff``;
  ``method == "standard"``; direction one of the two.
- Rule 4: consecutive inspections of one ROV alternate direction; the sequence restarts after
  every ``move_to`` a docking station.
- Rule 5: the battery runs from ``intent.start_battery`` as in :mod:`aquachat.planning.rollout`;
  an action that lowers the level below ``min_battery`` violates the rule (exactly the minimum is
  allowed). An action that costs nothing cannot violate it, so an ROV that starts below the
  minimum may still dock (with ``move_cost_per_m = 0``). Only the first violation per ROV is
  reported (the later ones follow from it).
- Rule 6: an ROV that is not capable (:func:`~aquachat.planning.controllability.is_capable`)
  inspects nothing, and its plan is exactly one ``move_to`` to the nearest docking station (3-D
  distance from its start; ties by station number). Incapable ROVs choose first, in world order,
  each the nearest station with room left after the earlier ones
  (:func:`aquachat.planning.docking.forced_stations`); capable ROVs must end elsewhere (rule 7).
  An empty plan is allowed when it starts at a station.
- Rule 7: a non-empty plan ends with ``move_to`` a docking station; an empty plan is allowed
  only when the ROV starts at a station (within ``station_tolerance`` horizontally and in z)
  and has no assigned cages. At most one ROV per final station while #ROVs <= #stations, else at
  most ``ceil(#ROVs / #stations)``.
- Rule 8: every cage of ``intent.cages`` inspected by some ROV; no other cage inspected; per ROV
  the idle list, forbidden cages, depth limits, other ROVs' assignments and its own assignment
  (exclusive: exactly those cages; ordered: in that order; non-exclusive: at least those).
  Problems of the intent itself (:meth:`MissionIntent.problems`) are reported here too.
- ``docking_distance``: the sum over ROVs of the distance from the position before the final
  docking (the start for an empty plan) to the final station is minimal among station
  assignments allowed by rule 7 (solved as an assignment problem). As RULES section 4 writes
  it, this names no objective, and the validator (which judges every planner the same and is
  given no objective) does not follow one: a plan that minimises mission time may keep final
  legs that are longer in total when the ROV that finishes last would fly farther to the
  docking-optimal station, and is then warned (still valid). The exact planner keeps the rule
  whenever it costs no more than its makespan tolerance (least travel among the plans within
  it: ``paper-w4`` under the default 5 s keeps the warning, the docking-optimal stations cost
  24.8 s; 20 s clears it).
- ``optimality``: total travel distance (sum of rollouts; helices excluded) against a reference
  optimum, warned when above it by more than 1e-6 relative.
- ``status_fields``: ``BatteryStatus`` within 0.5 points (a whole-percent rounding) of the
  computed final level; ``ThrusterStatus`` names exactly the failed thrusters.
- ``no_repeat``: no cage inspected twice; no intermediate docking whose arrival level would
  have lasted, without the recharge, until the next docking or the end.
- ``helix_start_depth``: the ``move_to`` before an inspection is at the helix's start depth
  (``net_top`` for top-to-bottom, ``net_bottom`` for bottom-to-top).

The validator never raises because of the plan: whatever ``plan`` is, it returns a report
(an unexpected exception inside a check becomes an error finding of that check saying so).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from aquachat.planning.controllability import CONTROLLED_DOF_NAMES, is_capable, lost_dofs
from aquachat.planning.docking import forced_stations, station_capacity
from aquachat.planning.grammar import (
    SyntaxIssue,
    parse_battery_status,
    parse_thruster_status,
    read_plan,
)
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import DIRECTIONS, Action, InspectNet, MoveTo, Plan, RovPlan
from aquachat.planning.rollout import Rollout, rollout
from aquachat.world.models import ROV, Scenario

__all__ = [
    "BATTERY_STATUS_TOL",
    "FLOAT_TOL",
    "HARD_RULES",
    "SOFT_RULES",
    "Check",
    "CheckContext",
    "Finding",
    "RovContext",
    "RovReport",
    "ValidationReport",
    "register_check",
    "registered_checks",
    "validate_plan",
]

#: Slack on every limit, for floating-point noise only.
FLOAT_TOL: float = 1e-9
#: Allowed difference between ``BatteryStatus`` and the computed final level, points.
BATTERY_STATUS_TOL: float = 0.5
#: Names of the hard rules 1-8, in RULES.md order.
HARD_RULES: tuple[str, ...] = (
    "syntax",
    "move_targets",
    "inspections",
    "direction",
    "battery",
    "thrusters",
    "docking",
    "task",
)
#: Names of the soft rules.
SOFT_RULES: tuple[str, ...] = (
    "docking_distance",
    "optimality",
    "status_fields",
    "no_repeat",
    "helix_start_depth",
)

Severity = Literal["error", "warning"]
Value = float | str | None


# --------------------------------------------------------------------------------------------
# results


def _plain(v: Value) -> float | str | None:
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, int | float):
        f = float(v)
        return f if math.isfinite(f) else repr(f)
    return v if v is None or isinstance(v, str) else str(v)


@dataclass(frozen=True)
class Finding:
    """One rule violation (error) or figure-of-merit remark (warning).

    Attributes
    ----------
    rule : str
        The check's name (one of :data:`HARD_RULES` / :data:`SOFT_RULES`).
    severity : {"error", "warning"}
        Errors make the plan invalid.
    rov : str or None
        The ROV concerned; None for mission-level findings.
    action_index : int or None
        0-based index of the action in that ROV's plan, when the finding is about one action.
    message : str
        One line for humans (without the ``Error:``/``Warning:`` prefix).
    measured, limit : float or str or None
        The offending value and the limit it breaks (units as in the message).
    """

    rule: str
    severity: Severity
    rov: str | None
    action_index: int | None
    message: str
    measured: Value = None
    limit: Value = None

    @property
    def is_error(self) -> bool:
        """True for hard-rule violations."""
        return self.severity == "error"

    def to_line(self, details: bool = False) -> str:
        """``"Error: <message>"`` / ``"Warning: <message>"``; with ``details`` the rule, action,
        measured value and limit are appended in brackets."""
        head = "Error" if self.is_error else "Warning"
        line = f"{head}: {self.message}"
        if details:
            bits = [f"rule {self.rule}"]
            if self.action_index is not None:
                bits.append(f"action {self.action_index}")
            if self.measured is not None:
                bits.append(f"measured {_plain(self.measured)}")
            if self.limit is not None:
                bits.append(f"limit {_plain(self.limit)}")
            line += " [" + ", ".join(bits) + "]"
        return line

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready data (non-finite numbers become their ``repr`` string)."""
        return {
            "rule": self.rule,
            "severity": self.severity,
            "rov": self.rov,
            "action_index": self.action_index,
            "message": self.message,
            "measured": _plain(self.measured),
            "limit": _plain(self.limit),
        }


@dataclass(frozen=True)
class RovReport:
    """Verdict for one ROV of the world.

    Attributes
    ----------
    valid : bool
        No error finding names this ROV.
    final_battery : float or None
        Level on arrival at the end of the plan (percent); None when the ROV is missing.
    distance_m : float
        Travel distance of its plan (m, helices excluded; 0 when missing).
    findings : tuple of Finding
        Findings naming this ROV, in check order.
    capable : bool or None
        Rule-6 verdict (None when the ROV is missing from the plan).
    final_station : str or None
        Docking station the ROV ends at (its start station for an allowed empty plan).
    """

    valid: bool
    final_battery: float | None
    distance_m: float
    findings: tuple[Finding, ...] = ()
    capable: bool | None = None
    final_station: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready data."""
        return {
            "valid": self.valid,
            "final_battery": _plain(self.final_battery),
            "distance_m": _plain(self.distance_m),
            "capable": self.capable,
            "final_station": self.final_station,
            "findings": [f.to_dict() for f in self.findings],
        }


@dataclass(frozen=True)
class ValidationReport:
    """Everything :func:`validate_plan` found.

    Attributes
    ----------
    findings : tuple of Finding
        All findings, in check order.
    per_rov : dict
        ROV id (every ROV of the world, world order) -> :class:`RovReport`.
    checks_run, checks_skipped : tuple of str
        Names of the checks that ran / did not apply (``optimality`` without a reference).
    """

    findings: tuple[Finding, ...]
    per_rov: dict[str, RovReport]
    checks_run: tuple[str, ...] = ()
    checks_skipped: tuple[str, ...] = ()

    @property
    def valid(self) -> bool:
        """No error finding at all."""
        return not any(f.is_error for f in self.findings)

    @property
    def errors(self) -> tuple[Finding, ...]:
        """Error findings (hard-rule violations)."""
        return tuple(f for f in self.findings if f.is_error)

    @property
    def warnings(self) -> tuple[Finding, ...]:
        """Warning findings (soft rules)."""
        return tuple(f for f in self.findings if not f.is_error)

    @property
    def mission_findings(self) -> tuple[Finding, ...]:
        """Findings not about one ROV of the world (rov None or a key the world lacks)."""
        return tuple(f for f in self.findings if f.rov is None or f.rov not in self.per_rov)

    @property
    def total_distance_m(self) -> float:
        """Sum of the ROVs' travel distances, m."""
        return math.fsum(r.distance_m for r in self.per_rov.values())

    @property
    def broken_rules(self) -> tuple[str, ...]:
        """Names of the rules with at least one error, in check order, unique."""
        return tuple(dict.fromkeys(f.rule for f in self.findings if f.is_error))

    def by_rule(self, rule: str) -> tuple[Finding, ...]:
        """Findings of one rule."""
        return tuple(f for f in self.findings if f.rule == rule)

    def to_text(self, details: bool = False) -> str:
        """The paper's diagnostic format (Fig. "ValidationOutput", RULES.md section 6).

        Per ROV: ``Evaluating ROV1...``, one ``Error:``/``Warning:`` line per finding, then
        ``ROV1 plan is NOT valid!`` or ``ROV1 plan is VALID.`` and ``Final Battery: 75.00%``.
        Mission-level findings follow in an ``Evaluating mission...`` block (ending with
        ``Mission plan is NOT valid!`` when one is an error). ``details`` adds the
        rule, action index, measured value and limit to each line.
        """
        lines: list[str] = []
        for rov, rr in self.per_rov.items():
            lines.append(f"Evaluating {rov}...")
            lines.extend(f.to_line(details) for f in rr.findings)
            if rr.valid:
                lines.append(f"{rov} plan is VALID.")
                if rr.final_battery is not None:
                    lines.append(f"Final Battery: {rr.final_battery:.2f}%")
            else:
                lines.append(f"{rov} plan is NOT valid!")
        mission = self.mission_findings
        if mission:
            lines.append("Evaluating mission...")
            lines.extend(f.to_line(details) for f in mission)
            if any(f.is_error for f in mission):
                lines.append("Mission plan is NOT valid!")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """Structured form for the LLM feedback loop and the web console (JSON-ready)."""
        return {
            "valid": self.valid,
            "total_distance_m": _plain(self.total_distance_m),
            "broken_rules": list(self.broken_rules),
            "findings": [f.to_dict() for f in self.findings],
            "per_rov": {r: rr.to_dict() for r, rr in self.per_rov.items()},
            "checks_run": list(self.checks_run),
            "checks_skipped": list(self.checks_skipped),
        }

    def to_json(self, indent: int | None = None) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)


# --------------------------------------------------------------------------------------------
# context


@dataclass(frozen=True)
class RovContext:
    """What the checks know about one ROV of the world that appears in the plan.

    Attributes
    ----------
    rov : ROV
        The world's vehicle.
    plan : RovPlan
        Its part of the plan, as given.
    actions : tuple of (int, Action)
        The well-formed actions (right type, string fields, finite numbers) with their index in
        ``plan.actions``; the others are syntax findings and are left out of the other checks.
    rollout : Rollout
        :func:`rollout` of ``actions`` (step ``k`` belongs to ``actions[k]``).
    start_battery : float
        Starting level after the intent's cap, percent.
    capable : bool
        Rule-6 verdict.
    lost : tuple of str
        Controlled DOFs lost (empty when capable).
    doc_index : tuple of int
        Index in the *document* of each action of ``plan.actions`` (the reader leaves out the
        actions that do not parse, so these differ after a syntax error). Findings report
        document indices; use :meth:`at`.
    """

    rov: ROV
    plan: RovPlan
    actions: tuple[tuple[int, Action], ...]
    rollout: Rollout
    start_battery: float
    capable: bool
    lost: tuple[str, ...]
    doc_index: tuple[int, ...] = ()

    def at(self, i: int) -> int:
        """Document index of ``plan.actions[i]``."""
        return self.doc_index[i] if 0 <= i < len(self.doc_index) else i

    @property
    def rov_id(self) -> str:
        """The ROV's id."""
        return self.rov.id


@dataclass(frozen=True)
class CheckContext:
    """Input of every check.

    Attributes
    ----------
    scenario : Scenario
        The world.
    intent : MissionIntent
        What the mission asks for.
    plan : Plan
        The plan as read (possibly with keys the world lacks).
    issues : tuple of SyntaxIssue
        Problems found while reading the document.
    read_error : str or None
        Why no plan at all could be read (then ``plan`` is empty).
    rovs : dict
        ROV id -> :class:`RovContext` for the ROVs of the world present in the plan, in world
        order.
    reference_distance_m : float or None
        Optimum total travel distance to compare against (``optimality``).
    """

    scenario: Scenario
    intent: MissionIntent
    plan: Plan
    issues: tuple[SyntaxIssue, ...]
    read_error: str | None
    rovs: dict[str, RovContext]
    reference_distance_m: float | None = None
    final_stations: dict[str, str] = field(default_factory=dict)

    @property
    def missing_rovs(self) -> tuple[str, ...]:
        """ROVs of the world that the plan lacks (and that no syntax issue already names)."""
        named = {i.rov for i in self.issues}
        return tuple(r for r in self.scenario.rov_ids if r not in self.plan.rovs and r not in named)


@dataclass(frozen=True)
class Check:
    """A registered check.

    Attributes
    ----------
    name : str
        Rule name (the ``rule`` of its findings).
    severity : {"error", "warning"}
        Severity of its findings (hard rule: error; soft: warning).
    func : callable
        ``func(ctx) -> list[Finding]``.
    applies : callable or None
        ``applies(ctx) -> bool``; a check that does not apply is listed as skipped.
    description : str
        One line for documentation.
    """

    name: str
    severity: Severity
    func: Callable[[CheckContext], list[Finding]]
    applies: Callable[[CheckContext], bool] | None = None
    description: str = ""


_CHECKS: dict[str, Check] = {}


def register_check(
    name: str,
    severity: Severity,
    *,
    applies: Callable[[CheckContext], bool] | None = None,
    description: str = "",
) -> Callable[[Callable[[CheckContext], list[Finding]]], Callable[[CheckContext], list[Finding]]]:
    """Decorator registering ``func(ctx) -> list[Finding]`` as the check ``name``.

    Raises
    ------
    ValueError
        ``name`` is already registered, or ``severity`` is not ``"error"``/``"warning"``.
    """
    if severity not in ("error", "warning"):
        raise ValueError(f"severity {severity!r} must be 'error' or 'warning'")
    if name in _CHECKS:
        raise ValueError(f"check {name!r} is already registered")

    def deco(
        func: Callable[[CheckContext], list[Finding]],
    ) -> Callable[[CheckContext], list[Finding]]:
        _CHECKS[name] = Check(name, severity, func, applies, description or (func.__doc__ or ""))
        return func

    return deco


def registered_checks() -> tuple[Check, ...]:
    """All checks, in the order they run."""
    return tuple(_CHECKS.values())


# --------------------------------------------------------------------------------------------
# helpers


def _num(v: object) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(float(v))


def _d3(a: tuple[float, float, float], b: tuple[float, float, float]) -> float:
    dx, dy, dz = a[0] - b[0], a[1] - b[1], a[2] - b[2]  # products: huge values give inf
    return math.sqrt(dx * dx + dy * dy + dz * dz)


def _join(items: Iterable[object]) -> str:
    return ", ".join(str(i) for i in items)


def _describe(a: object) -> str:
    if isinstance(a, MoveTo | InspectNet):
        return f"{a.kind}('{a.target}')"
    return "an unreadable action"


def _docks(a: object, sc: Scenario) -> bool:
    """``a`` is a ``move_to`` whose target is a docking station of the world."""
    return isinstance(a, MoveTo) and isinstance(a.target, str) and a.target in sc.station_by_id


def _station_at(scenario: Scenario, p: tuple[float, float, float]) -> str | None:
    tol = scenario.rules.station_tolerance + FLOAT_TOL
    best: tuple[float, str] | None = None
    for s in scenario.docking_stations:
        d = math.hypot(p[0] - s.x, p[1] - s.y)
        if d <= tol and abs(p[2]) <= tol and (best is None or d < best[0]):
            best = (d, s.id)
    return None if best is None else best[1]


def _has_task(intent: MissionIntent, rov: str) -> bool:
    a = intent.assignment_for(rov)
    return a is not None and len(a.cages) > 0


def _well_formed(a: object) -> bool:
    if isinstance(a, MoveTo):
        return isinstance(a.target, str) and all(_num(v) for v in (a.x, a.y, a.z))
    if isinstance(a, InspectNet):
        return (
            isinstance(a.target, str)
            and isinstance(a.direction, str)
            and isinstance(a.method, str)
            and _num(a.distance)
        )
    return False


# --------------------------------------------------------------------------------------------
# hard rules


@register_check("syntax", "error", description="rule 1: parses, every ROV once, known targets")
def check_syntax(ctx: CheckContext) -> list[Finding]:
    """Rule 1: the document reads, has one key per ROV of the world, and known targets."""
    out: list[Finding] = []
    sc = ctx.scenario
    if ctx.read_error is not None:
        out.append(Finding("syntax", "error", None, None, ctx.read_error))
    for iss in ctx.issues:
        rov = iss.rov if isinstance(iss.rov, str) else None
        idx = iss.index if isinstance(iss.index, int) else None
        where = f"Action {idx}: " if idx is not None else ""
        out.append(
            Finding("syntax", "error", rov, idx, f"{where}{iss.message}", iss.text or None, None)
        )
    for rov in ctx.missing_rovs:
        out.append(
            Finding("syntax", "error", rov, None, f"{rov} is missing from the plan; every ROV of "
                    f"the world ({_join(sc.rov_ids)}) must have an entry.", None, None)
        )
    for key in ctx.plan.rovs:
        if key not in sc.rov_by_id:
            out.append(
                Finding("syntax", "error", str(key), None, f"{key!r} is not an ROV of the world "
                        f"({_join(sc.rov_ids)}).", str(key), _join(sc.rov_ids))
            )
    for rov_id, rc in ctx.rovs.items():
        rp = rc.plan
        for i, a in enumerate(rp.actions):
            j = rc.at(i)
            if not isinstance(a, MoveTo | InspectNet):
                out.append(Finding("syntax", "error", rov_id, j, f"Action {j}: only move_to and "
                                   f"inspect_net are allowed, got {type(a).__name__}."))
                continue
            if not _well_formed(a):
                out.append(Finding("syntax", "error", rov_id, j, f"Action {j}: {a.kind} needs a "
                                   "string target and finite numbers."))
                continue
            if isinstance(a, MoveTo):
                if a.target not in sc.cage_by_id and a.target not in sc.station_by_id:
                    out.append(Finding(
                        "syntax", "error", rov_id, j, f"Action {j}: unknown target "
                        f"{a.target!r}; the world has {_join(sc.cage_ids)}, "
                        f"{_join(sc.station_ids)}.", a.target, None))
            elif a.target not in sc.cage_by_id:
                what = "a docking station, not a cage" if a.target in sc.station_by_id else \
                    "not a cage of the world"
                out.append(Finding(
                    "syntax", "error", rov_id, j, f"Action {j}: inspect_net target {a.target!r} "
                    f"is {what} ({_join(sc.cage_ids)}).", a.target, None))
        for name, v in (("BatteryStatus", rp.battery_status),
                        ("ThrusterStatus", rp.thruster_status)):
            if v is not None and not isinstance(v, str):
                out.append(Finding("syntax", "error", rov_id, None,
                                   f"{name} must be a string, got {type(v).__name__}."))
    return out


@register_check("move_targets", "error", description="rule 2: move_to points")
def check_move_targets(ctx: CheckContext) -> list[Finding]:
    """Rule 2: docking moves at the station, cage moves on the inspection circle."""
    out: list[Finding] = []
    sc = ctx.scenario
    r = sc.rules
    for rov_id, rc in ctx.rovs.items():
        for i, a in rc.actions:
            j = rc.at(i)
            if not isinstance(a, MoveTo):
                continue
            st = sc.station_by_id.get(a.target)
            if st is not None:
                d = math.hypot(a.x - st.x, a.y - st.y)
                if d > r.station_tolerance + FLOAT_TOL:
                    out.append(Finding(
                        "move_targets", "error", rov_id, j,
                        f"Action {j}: move_to('{a.target}') goes to ({a.x:g}, {a.y:g}), "
                        f"{d:.3f} m from the station at ({st.x:g}, {st.y:g}); limit "
                        f"{r.station_tolerance:g} m.", d, r.station_tolerance))
                if abs(a.z) > r.station_tolerance + FLOAT_TOL:
                    out.append(Finding(
                        "move_targets", "error", rov_id, j,
                        f"Action {j}: move_to('{a.target}') has z = {a.z:g} m; a docking station "
                        f"is at the surface, |z| <= {r.station_tolerance:g} m.",
                        abs(a.z), r.station_tolerance))
                continue
            cage = sc.cage_by_id.get(a.target)
            if cage is None:
                continue
            d = math.hypot(a.x - cage.x, a.y - cage.y)
            if abs(d - r.standoff) > r.standoff_tolerance + FLOAT_TOL:
                out.append(Finding(
                    "move_targets", "error", rov_id, j,
                    f"Action {j}: move_to('{a.target}') is {d:.3f} m from the cage centre "
                    f"({cage.x:g}, {cage.y:g}); an inspection point is {r.standoff:g} "
                    f"+/- {r.standoff_tolerance:g} m from it.", d, r.standoff))
            if not (cage.net_bottom - FLOAT_TOL <= a.z <= cage.net_top + FLOAT_TOL):
                out.append(Finding(
                    "move_targets", "error", rov_id, j,
                    f"Action {j}: move_to('{a.target}') has z = {a.z:g} m, outside the net's "
                    f"depth range [{cage.net_bottom:g}, {cage.net_top:g}] m.", a.z,
                    f"[{cage.net_bottom:g}, {cage.net_top:g}]"))
    return out


@register_check("inspections", "error", description="rule 3: inspect_net parameters")
def check_inspections(ctx: CheckContext) -> list[Finding]:
    """Rule 3: inspect right after moving to that cage, standard method, 3 m, known direction."""
    out: list[Finding] = []
    r = ctx.scenario.rules
    for rov_id, rc in ctx.rovs.items():
        acts = rc.plan.actions
        for i, a in rc.actions:
            j = rc.at(i)
            if not isinstance(a, InspectNet):
                continue
            prev = acts[i - 1] if i > 0 else None
            if not (isinstance(prev, MoveTo) and prev.target == a.target):
                after = (
                    "it is the first action" if prev is None else f"it follows {_describe(prev)}"
                )
                out.append(Finding(
                    "inspections", "error", rov_id, j,
                    f"Action {j}: inspect_net('{a.target}') must come right after "
                    f"move_to('{a.target}'); {after}.",
                    _describe(prev) if prev is not None else None, f"move_to('{a.target}')"))
            if abs(a.distance - r.standoff) > FLOAT_TOL:
                out.append(Finding(
                    "inspections", "error", rov_id, j,
                    f"Action {j}: inspect_net('{a.target}') distance is {a.distance:g} m; it "
                    f"must be {r.standoff:g} m.", a.distance, r.standoff))
            if a.method != "standard":
                out.append(Finding(
                    "inspections", "error", rov_id, j,
                    f"Action {j}: inspect_net('{a.target}') method is {a.method!r}; it must be "
                    "'standard'.", a.method, "standard"))
            if a.direction not in DIRECTIONS:
                out.append(Finding(
                    "inspections", "error", rov_id, j,
                    f"Action {j}: inspect_net('{a.target}') direction is {a.direction!r}; it "
                    f"must be {' or '.join(repr(d) for d in DIRECTIONS)}.", a.direction,
                    " | ".join(DIRECTIONS)))
    return out


@register_check("direction", "error", description="rule 4: alternate helix directions")
def check_direction(ctx: CheckContext) -> list[Finding]:
    """Rule 4: between dockings, consecutive inspections alternate direction."""
    out: list[Finding] = []
    stations = ctx.scenario.station_by_id
    for rov_id, rc in ctx.rovs.items():
        last: tuple[int, str] | None = None
        for i, a in rc.actions:
            j = rc.at(i)
            if isinstance(a, MoveTo):
                if a.target in stations:
                    last = None
                continue
            if not isinstance(a, InspectNet) or a.direction not in DIRECTIONS:
                continue
            if last is not None and last[1] == a.direction:
                out.append(Finding(
                    "direction", "error", rov_id, j,
                    f"Action {j}: inspect_net('{a.target}') is {a.direction} again (action "
                    f"{last[0]} was too); consecutive inspections must alternate direction.",
                    a.direction, DIRECTIONS[1 - DIRECTIONS.index(last[1])]))
            last = (j, a.direction)
    return out


@register_check("battery", "error", description="rule 5: battery >= minimum after every action")
def check_battery(ctx: CheckContext) -> list[Finding]:
    """Rule 5: the level never drops below ``min_battery`` (first violation per ROV)."""
    out: list[Finding] = []
    lim = ctx.scenario.rules.min_battery
    for rov_id, rc in ctx.rovs.items():
        ro = rc.rollout
        for k, s in enumerate(ro.steps):
            before = ro.battery_before(k)
            if s.battery_on_arrival < lim - FLOAT_TOL and s.battery_on_arrival < before:
                out.append(Finding(
                    "battery", "error", rov_id, rc.at(rc.actions[k][0]),
                    f"Battery constraint violated! Battery is now {s.battery_on_arrival:.2f}%, "
                    "too low before reaching docking station.", s.battery_on_arrival, lim))
                break
    return out


@register_check("thrusters", "error", description="rule 6: incapable ROVs dock at once")
def check_thrusters(ctx: CheckContext) -> list[Finding]:
    """Rule 6: an ROV without 4-DOF control inspects nothing and docks at the nearest free
    station with a single move_to."""
    out: list[Finding] = []
    sc = ctx.scenario
    for rov_id, rc in ctx.rovs.items():
        if rc.capable:
            continue
        failed = rc.rov.failed_thrusters
        who = f"Thruster {_join(failed)} failures" if failed else "The thruster configuration"
        lost = _join(rc.lost) if rc.lost else "4-DOF control"
        acts = rc.plan.actions
        insp = [i for i, a in enumerate(acts) if isinstance(a, InspectNet)]
        if insp:
            verb = "prevent" if failed else "prevents"
            out.append(Finding("thrusters", "error", rov_id, rc.at(insp[0]),
                               f"{who} {verb} net inspection!", f"lost {lost}",
                               _join(CONTROLLED_DOF_NAMES)))
            continue
        if not acts and _station_at(sc, rc.rov.position) is not None:
            continue
        req = forced_stations(sc).get(rov_id)
        if req is None:
            continue
        req_id, req_d = req
        one = acts[0] if len(acts) == 1 else None
        if not (_docks(one, sc)):
            out.append(Finding(
                "thrusters", "error", rov_id, None,
                f"{rov_id} has lost control of {lost} and must dock at once: its plan must be "
                f"the single action move_to('{req_id}'), got {len(acts)} action(s).",
                float(len(acts)), 1.0))
        elif one.target != req_id:
            d = _d3(rc.rov.position, sc.station_by_id[one.target].position)
            out.append(Finding(
                "thrusters", "error", rov_id, rc.at(0),
                f"Action {rc.at(0)}: {rov_id} has lost control of {lost} and must dock at the "
                f"nearest free station {req_id} ({req_d:.2f} m away), not {one.target} "
                f"({d:.2f} m).",
                d, req_d))
    return out


@register_check("docking", "error", description="rule 7: end at a station, stations distinct")
def check_docking(ctx: CheckContext) -> list[Finding]:
    """Rule 7: every plan ends at a docking station; final stations distinct (or capped)."""
    out: list[Finding] = []
    sc = ctx.scenario
    tol = sc.rules.station_tolerance
    for rov_id, rc in ctx.rovs.items():
        acts = rc.plan.actions
        if acts:
            last = acts[-1]
            if not (_docks(last, sc)):
                out.append(Finding(
                    "docking", "error", rov_id, rc.at(len(acts) - 1),
                    f"Action {rc.at(len(acts) - 1)}: {rov_id} plan must end with move_to a docking "
                    f"station; it ends with {_describe(last)}.", _describe(last),
                    "move_to a docking station"))
            continue
        p = rc.rov.position
        d_near = min(
            (math.hypot(p[0] - s.x, p[1] - s.y) for s in sc.docking_stations), default=math.inf
        )
        at = _station_at(sc, p)
        if at is None:
            out.append(Finding(
                "docking", "error", rov_id, None,
                f"{rov_id} plan is empty but {rov_id} is not at a docking station (it is "
                f"{d_near:.2f} m from the nearest, at z = {p[2]:g} m; limit {tol:g} m): it "
                "must end with move_to a docking station.", d_near, tol))
        elif _has_task(ctx.intent, rov_id):
            out.append(Finding(
                "docking", "error", rov_id, None,
                f"{rov_id} plan is empty but {rov_id} has assigned cages "
                f"({_join(ctx.intent.assignment_for(rov_id).cages)})."))  # type: ignore[union-attr]
    cap = station_capacity(sc)
    by_station: dict[str, list[str]] = {}
    for rov_id, st in ctx.final_stations.items():
        by_station.setdefault(st, []).append(rov_id)
    n, m = len(sc.rovs), len(sc.docking_stations)
    for st, rovs in by_station.items():
        if len(rovs) > cap:
            rule = ("final stations must be pairwise distinct" if cap == 1 else
                    f"at most {cap} ROVs may end at one station")
            for rov_id in rovs:
                rc = ctx.rovs[rov_id]
                idx = len(rc.plan.actions) - 1
                out.append(Finding(
                    "docking", "error", rov_id, rc.at(idx) if idx >= 0 else None,
                    f"{st} is the final station of {_join(rovs)}; {rule} ({n} ROVs, "
                    f"{m} stations).", float(len(rovs)), float(cap)))
    return out


@register_check("task", "error", description="rule 8: the mission intent is satisfied")
def check_task(ctx: CheckContext) -> list[Finding]:
    """Rule 8: every intent cage inspected, nothing else, assignments and exclusions kept."""
    out: list[Finding] = []
    sc, it = ctx.scenario, ctx.intent
    for p in it.problems(sc):
        out.append(Finding("task", "error", None, None, f"Mission intent: {p}."))
    wanted = set(it.cages)
    owner: dict[str, str] = {}
    for asg in it.assignments:
        for c in asg.cages:
            owner.setdefault(c, asg.rov)
    done: set[str] = set()
    for rov_id, rc in ctx.rovs.items():
        mine = it.assignment_for(rov_id)
        seq: list[str] = []
        limit = it.max_net_depth.get(rov_id)
        for i, a in rc.actions:
            j = rc.at(i)
            if not isinstance(a, InspectNet):
                continue
            c = a.target
            done.add(c)
            seq.append(c)
            cage = sc.cage_by_id.get(c)
            msg: str | None = None
            measured: Value = c
            lim: Value = None
            if c not in wanted:
                msg = (f"{rov_id} inspects {c}, which the mission does not ask for (mission: "
                       f"{_join(it.cages) or 'no cages'}).")
                lim = _join(it.cages)
            elif rov_id in it.idle_rovs:
                msg = f"{rov_id} must not be used by this mission but inspects {c}."
            elif c in it.forbidden.get(rov_id, ()):
                msg = f"{rov_id} must not inspect {c}."
            elif limit is not None and cage is not None and cage.depth > limit + FLOAT_TOL:
                msg = (f"the net of {c} reaches {cage.depth:g} m deep; {rov_id} may inspect "
                       f"nets down to {limit:g} m only.")
                measured, lim = cage.depth, limit
            elif c in owner and owner[c] != rov_id:
                msg = f"{c} is assigned to {owner[c]}, not to {rov_id}."
                lim = owner[c]
            elif mine is not None and mine.exclusive and c not in mine.cages:
                msg = (f"{rov_id} inspects {c}, outside its assignment "
                       f"({_join(mine.cages)}).")
                lim = _join(mine.cages)
            if msg is not None:
                out.append(Finding("task", "error", rov_id, j, f"Action {j}: {msg}", measured, lim))
        if mine is not None:
            for c in mine.cages:
                if c not in seq:
                    out.append(Finding(
                        "task", "error", rov_id, None,
                        f"{rov_id} does not inspect its assigned cage {c}.", None, c))
            if mine.ordered and all(c in seq for c in mine.cages):
                assigned = set(mine.cages)
                got = list(dict.fromkeys(c for c in seq if c in assigned))
                if got != list(mine.cages):
                    out.append(Finding(
                        "task", "error", rov_id, None,
                        f"{rov_id} inspects its assigned cages in the order {_join(got)}; the "
                        f"mission asks for {_join(mine.cages)}.", _join(got), _join(mine.cages)))
    for c in it.cages:
        if c not in done:
            out.append(Finding("task", "error", None, None,
                               f"Task incomplete: {c} is not inspected by any ROV.", None, c))
    return out


# --------------------------------------------------------------------------------------------
# soft rules


def _docking_optimum(
    sc: Scenario, starts: Mapping[str, tuple[float, float, float]]
) -> float:
    """Least total final-docking distance (m) over station assignments allowed by rule 7."""
    import numpy as np
    from scipy.optimize import linear_sum_assignment

    cap = min(station_capacity(sc), len(starts))
    slots = [s for s in sc.docking_stations for _ in range(cap)]
    cost = np.array([[_d3(p, s.position) for s in slots] for p in starts.values()])
    r, c = linear_sum_assignment(cost)
    return float(cost[r, c].sum())


@register_check("docking_distance", "warning",
                description="soft: final stations minimise the total docking distance")
def check_docking_distance(ctx: CheckContext) -> list[Finding]:
    """Soft: the total final-docking distance is the least among allowed assignments (rule 7;
    whatever the plan's objective, as RULES section 4 writes it: module docstring)."""
    sc = ctx.scenario
    if set(ctx.final_stations) != set(sc.rov_ids) or len(ctx.rovs) != len(sc.rovs):
        return []
    starts: dict[str, tuple[float, float, float]] = {}
    total = 0.0
    for rov_id, rc in ctx.rovs.items():
        n = len(rc.rollout.steps)
        p = rc.rollout.position_before(n - 1) if n else rc.rov.position
        starts[rov_id] = p
        total += _d3(p, sc.station_by_id[ctx.final_stations[rov_id]].position)
    best = _docking_optimum(sc, starts)
    if total > best + 1e-6 * max(1.0, best):
        return [Finding(
            "docking_distance", "warning", None, None,
            f"The final dockings total {total:.2f} m; another choice of final stations gives "
            f"{best:.2f} m.", total, best)]
    return []


def _has_reference(ctx: CheckContext) -> bool:
    return ctx.reference_distance_m is not None


@register_check("optimality", "warning", applies=_has_reference,
                description="soft: total travel distance against the exact optimum")
def check_optimality(ctx: CheckContext) -> list[Finding]:
    """Soft: total travel distance (helices excluded) against the reference optimum."""
    ref = ctx.reference_distance_m
    if not _num(ref) or ref < 0:  # type: ignore[operator]
        return [Finding("optimality", "warning", None, None,
                        f"The reference distance {ref!r} is not a finite number >= 0; "
                        "optimality not assessed.", None, None)]
    ref = float(ref)  # type: ignore[arg-type]
    total = math.fsum(rc.rollout.total_distance_m for rc in ctx.rovs.values())
    if total > ref + 1e-6 * max(1.0, ref):
        gap = total - ref
        pct = f" ({100.0 * gap / ref:.1f} %)" if ref > 0 else ""
        return [Finding("optimality", "warning", None, None,
                        f"Total travel distance {total:.2f} m is {gap:.2f} m{pct} above the "
                        f"optimum {ref:.2f} m.", total, ref)]
    return []


@register_check("status_fields", "warning",
                description="soft: BatteryStatus / ThrusterStatus match the computed values")
def check_status_fields(ctx: CheckContext) -> list[Finding]:
    """Soft: the plan's BatteryStatus and ThrusterStatus agree with the validator."""
    out: list[Finding] = []
    for rov_id, rc in ctx.rovs.items():
        final = rc.rollout.final_battery
        bs = rc.plan.battery_status
        if bs is None:
            out.append(Finding("status_fields", "warning", rov_id, None,
                               f"BatteryStatus is missing; the plan ends at {final:.2f}%.",
                               None, final))
        else:
            claimed = parse_battery_status(bs)
            if claimed is None:
                out.append(Finding("status_fields", "warning", rov_id, None,
                                   f"BatteryStatus {bs!r} is not a percentage; the plan ends at "
                                   f"{final:.2f}%.", str(bs), final))
            elif abs(claimed - final) > BATTERY_STATUS_TOL + FLOAT_TOL:
                out.append(Finding("status_fields", "warning", rov_id, None,
                                   f"BatteryStatus says {claimed:.2f}% but the plan ends at "
                                   f"{final:.2f}%.", claimed, final))
        failed = tuple(rc.rov.failed_thrusters)
        ts = rc.plan.thruster_status
        truth = f"faulty thrusters: {_join(failed)}" if failed else "all thrusters functional"
        if ts is None:
            out.append(Finding("status_fields", "warning", rov_id, None,
                               f"ThrusterStatus is missing ({truth}).", None, truth))
        else:
            said = parse_thruster_status(ts)
            if said is None or tuple(said) != failed:
                out.append(Finding("status_fields", "warning", rov_id, None,
                                   f"ThrusterStatus {ts!r} does not match the vehicle ({truth}).",
                                   str(ts), truth))
    return out


@register_check("no_repeat", "warning",
                description="soft: no cage inspected twice, no unneeded docking")
def check_no_repeat(ctx: CheckContext) -> list[Finding]:
    """Soft: no cage inspected twice; no intermediate docking that is not needed."""
    out: list[Finding] = []
    seen: dict[str, tuple[str, int]] = {}
    lim = ctx.scenario.rules.min_battery
    for rov_id, rc in ctx.rovs.items():
        steps = rc.rollout.steps
        for k, (i, a) in enumerate(rc.actions):
            j = rc.at(i)
            if isinstance(a, InspectNet):
                if a.target in seen:
                    r0, i0 = seen[a.target]
                    out.append(Finding("no_repeat", "warning", rov_id, j,
                                       f"Action {j}: {a.target} is inspected again (already by "
                                       f"{r0} at action {i0}).", a.target, None))
                else:
                    seen[a.target] = (rov_id, j)
            s = steps[k]
            if not s.recharged or s.battery_on_arrival < lim - FLOAT_TOL:
                continue
            level = s.battery_on_arrival
            enough = True
            for n in range(k + 1, len(steps)):
                level -= steps[n - 1].battery - steps[n].battery_on_arrival
                if level < lim - FLOAT_TOL:
                    enough = False
                    break
                if steps[n].recharged:
                    break
            if enough:
                out.append(Finding("no_repeat", "warning", rov_id, j,
                                   f"Action {j}: the docking at {a.target} is not needed (the "
                                   f"{s.battery_on_arrival:.2f}% on arrival lasts until the next "
                                   "docking).", s.battery_on_arrival, lim))
    return out


@register_check("helix_start_depth", "warning",
                description="soft: move_to z where the helix starts")
def check_helix_start_depth(ctx: CheckContext) -> list[Finding]:
    """Soft: each move_to before an inspection is at the helix's start depth."""
    out: list[Finding] = []
    cages = ctx.scenario.cage_by_id
    for rov_id, rc in ctx.rovs.items():
        acts = rc.plan.actions
        for i, a in rc.actions:
            if not isinstance(a, InspectNet) or a.direction not in DIRECTIONS or i == 0:
                continue
            prev, cage = acts[i - 1], cages.get(a.target)
            if cage is None or not (isinstance(prev, MoveTo) and prev.target == a.target):
                continue
            start = cage.net_top if a.direction == "top-to-bottom" else cage.net_bottom
            if _num(prev.z) and abs(prev.z - start) > 1e-6:
                out.append(Finding(
                    "helix_start_depth", "warning", rov_id, rc.at(i - 1),
                    f"Action {rc.at(i - 1)}: move_to('{a.target}') is at z = {prev.z:g} m but the "
                    f"{a.direction} helix starts at z = {start:g} m "
                    f"({abs(prev.z - start):.2f} m of extra vertical travel).", prev.z, start))
    return out


# --------------------------------------------------------------------------------------------
# entry point


def _read(plan: object) -> tuple[Plan, tuple[SyntaxIssue, ...], str | None]:
    if isinstance(plan, Plan):
        rovs: dict[str, RovPlan] = {}
        issues: list[SyntaxIssue] = []
        for k, v in plan.rovs.items():
            if not isinstance(k, str):
                issues.append(SyntaxIssue(None, None, "", f"ROV key {k!r} is not a string"))
            elif not isinstance(v, RovPlan) or not isinstance(v.actions, tuple | list):
                issues.append(SyntaxIssue(k, None, "", f"entry of {k} is not a RovPlan with a "
                                          "sequence of actions"))
                rovs[k] = RovPlan()
            else:
                rovs[k] = v if isinstance(v.actions, tuple) else RovPlan(
                    tuple(v.actions), v.battery_status, v.thruster_status)
        return (plan, (), None) if not issues and all(
            rovs[k] is v for k, v in plan.rovs.items()) else (Plan(rovs), tuple(issues), None)
    read = read_plan(plan)
    return read.plan, tuple(read.issues), None


def _build_context(
    plan: object,
    scenario: Scenario,
    intent: MissionIntent,
    reference_distance_m: float | None,
) -> CheckContext:
    read_error: str | None = None
    try:
        p, issues, read_error = _read(plan)
    except Exception as exc:  # read_plan never raises; this is a last line of defence
        p, issues = Plan({}), ()
        read_error = f"the plan could not be read: {type(exc).__name__}: {exc}"
    rovs: dict[str, RovContext] = {}
    finals: dict[str, str] = {}
    for rov in scenario.rovs:
        rp = p.rovs.get(rov.id)
        if rp is None:
            continue
        good = tuple((i, a) for i, a in enumerate(rp.actions) if _well_formed(a))
        try:
            start = float(intent.start_battery(scenario, rov.id))
        except Exception:
            start = float(rov.battery)
        ro = rollout(scenario, rov.id, [a for _, a in good], start)
        K, health = rov.K, rov.health_factors
        capable = is_capable(K, health)
        dropped = {iss.index for iss in issues if iss.rov == rov.id and isinstance(iss.index, int)}
        doc_index: list[int] = []
        pos = 0
        for _ in rp.actions:
            while pos in dropped:
                pos += 1
            doc_index.append(pos)
            pos += 1
        rovs[rov.id] = RovContext(rov, rp, good, ro, start, capable,
                                  () if capable else lost_dofs(K, health), tuple(doc_index))
        last = rp.actions[-1] if rp.actions else None
        if _docks(last, scenario):
            finals[rov.id] = last.target
        elif last is None:
            at = _station_at(scenario, rov.position)
            if at is not None:
                finals[rov.id] = at
    return CheckContext(scenario, intent, p, issues, read_error, rovs, reference_distance_m,
                        finals)


def validate_plan(
    plan: Plan | Mapping[str, Any] | str | bytes | object,
    scenario: Scenario,
    intent: MissionIntent | None = None,
    *,
    reference_distance_m: float | None = None,
    checks: Iterable[str] | None = None,
) -> ValidationReport:
    """Check a plan against the rules of RULES.md sections 3-4 for one world and intent.

    Parameters
    ----------
    plan : Plan, dict, str or bytes
        A plan object, a decoded plan document, or its JSON text (read tolerantly with
        :func:`aquachat.planning.grammar.read_plan`); anything else gives a syntax finding.
    scenario : Scenario
        The world.
    intent : MissionIntent, optional
        What the mission asks for; default :meth:`MissionIntent.inspect_all`.
    reference_distance_m : float, optional
        Optimum total travel distance (m) for the ``optimality`` soft rule; without it that
        check is skipped.
    checks : iterable of str, optional
        Run only these checks (names from :func:`registered_checks`); default all.

    Returns
    -------
    ValidationReport
        Never raises because of ``plan``.

    Raises
    ------
    TypeError
        ``scenario`` is not a Scenario or ``intent`` not a MissionIntent (caller errors).
    ValueError
        ``checks`` names an unknown check.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    if intent is None:
        intent = MissionIntent.inspect_all(scenario)
    elif not isinstance(intent, MissionIntent):
        raise TypeError(f"intent must be a MissionIntent or None, got {type(intent).__name__}")
    selected = registered_checks()
    if checks is not None:
        names = list(checks)
        unknown = [n for n in names if n not in _CHECKS]
        if unknown:
            raise ValueError(f"unknown check(s) {unknown}; known: {_join(_CHECKS)}")
        selected = tuple(c for c in selected if c.name in names)
    ctx = _build_context(plan, scenario, intent, reference_distance_m)
    findings: list[Finding] = []
    run: list[str] = []
    skipped: list[str] = []
    for chk in selected:
        try:
            if chk.applies is not None and not chk.applies(ctx):
                skipped.append(chk.name)
                continue
            found = list(chk.func(ctx))
        except Exception as exc:  # a bug in a check must not hide the other checks
            found = [Finding(chk.name, "error", None, None,
                             f"internal error in check {chk.name}: {type(exc).__name__}: {exc}")]
        run.append(chk.name)
        findings.extend(found)
    per_rov: dict[str, RovReport] = {}
    for rov_id in scenario.rov_ids:
        mine = tuple(f for f in findings if f.rov == rov_id)
        rc = ctx.rovs.get(rov_id)
        per_rov[rov_id] = RovReport(
            valid=rc is not None and not any(f.is_error for f in mine),
            final_battery=None if rc is None else rc.rollout.final_battery,
            distance_m=0.0 if rc is None else rc.rollout.total_distance_m,
            findings=mine,
            capable=None if rc is None else rc.capable,
            final_station=ctx.final_stations.get(rov_id),
        )
    return ValidationReport(tuple(findings), per_rov, tuple(run), tuple(skipped))
