"""Checkers: CASES.md's "a correct plan" column, on top of the validator, as objects.

A checker judges what an approach produced for one case: the plan it accepted (or None when it
accepted none) against the case's world. Every checker first runs
:func:`~aquachat.planning.validator.validate_plan` under the intent the case implies (built by
hand, independent of any interpreter), then the column's structural demands. A refusal checker
inverts this: the right answer is *no* plan (an instruction that names what is not there, asks
to break a rule, or asks the impossible).

Checkers are frozen dataclasses, so an experiment's cases pickle to worker processes and Ray.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from aquachat.bench.cases import check_case, get_case
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import Plan
from aquachat.planning.validator import validate_plan
from aquachat.world.models import Scenario

__all__ = [
    "AllCagesChecker",
    "Checker",
    "ControlChecker",
    "PaperCaseChecker",
    "RefusalChecker",
    "Verdict",
]


@dataclass(frozen=True)
class Verdict:
    """What a checker says of one outcome.

    Attributes
    ----------
    valid : bool
        The validator passed the plan under the case's intent (False when there is no plan).
    meets : bool
        The outcome is what the case asks for: a valid plan meeting the column, or (refusal
        cases) no plan at all.
    problems : tuple of str
        Why not (the validator's errors, then the column's demands); empty when ``meets``.
    """

    valid: bool
    meets: bool
    problems: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        """The case is met (the numerator of the planning success rate)."""
        return self.meets


@runtime_checkable
class Checker(Protocol):
    """Judges an outcome of one case (see the module docstring)."""

    description: str
    expects_plan: bool

    def intent(self, scenario: Scenario) -> MissionIntent | None:
        """What a correct plan must do in ``scenario`` (None for a refusal case)."""
        ...

    def judge(self, plan: Plan | None, scenario: Scenario) -> Verdict:
        """The verdict on ``plan`` (None: the approach accepted no plan)."""
        ...


@dataclass(frozen=True)
class PaperCaseChecker:
    """A CASES.md planning case (``prompt-1`` ... ``prompt-5``, ``s1`` ... ``s4``): the intent
    and column checks of :data:`aquachat.bench.cases.PLANNING_CASES`.

    The world judged is the case's built-in world, whichever world ``scenario`` is: a paraphrase
    of a paper case is judged exactly as the paper case.
    """

    case_id: str
    expects_plan: bool = field(default=True, init=False)

    @property
    def description(self) -> str:
        """The case's "a correct plan" column."""
        return get_case(self.case_id).correct

    def intent(self, scenario: Scenario) -> MissionIntent:
        """The case's hand-built intent."""
        return get_case(self.case_id).intent(scenario)

    def judge(self, plan: Plan | None, scenario: Scenario) -> Verdict:
        """Validator under the case's intent, then the column (:func:`check_case`)."""
        if plan is None:
            return Verdict(False, False, ("no plan accepted",))
        v = check_case(get_case(self.case_id), plan)
        return Verdict(v.valid, v.ok, v.problems)


@dataclass(frozen=True)
class AllCagesChecker:
    """Inspect every cage of the world (``Inspect all fish nets.`` on any farm): valid under the
    inspect-all intent and every cage inspected exactly once over the fleet."""

    expects_plan: bool = field(default=True, init=False)
    description: str = field(default="every cage inspected once; valid plan", init=False)

    def intent(self, scenario: Scenario) -> MissionIntent:
        """Every cage, no constraints."""
        return MissionIntent.inspect_all(scenario)

    def judge(self, plan: Plan | None, scenario: Scenario) -> Verdict:
        """Validator under inspect-all, then each cage inspected once."""
        if plan is None:
            return Verdict(False, False, ("no plan accepted",))
        report = validate_plan(plan, scenario, self.intent(scenario))
        problems = [f.message for f in report.errors]
        if not report.valid:
            return Verdict(False, False, tuple(problems))
        done = [c for cs in plan.inspected.values() for c in cs]
        missing = [c for c in scenario.cage_ids if c not in done]
        twice = sorted({c for c in done if done.count(c) > 1})
        if missing:
            problems.append(f"cages not inspected: {', '.join(missing)}")
        if twice:
            problems.append(f"cages inspected more than once: {', '.join(twice)}")
        return Verdict(True, not problems, tuple(problems))


@dataclass(frozen=True)
class RefusalChecker:
    """The right answer is no plan: ``reason`` says why the instruction must be refused."""

    reason: str
    expects_plan: bool = field(default=False, init=False)

    @property
    def description(self) -> str:
        """What a correct outcome is."""
        return f"refused ({self.reason})"

    def intent(self, scenario: Scenario) -> None:
        """No intent: nothing may be planned."""
        return None

    def judge(self, plan: Plan | None, scenario: Scenario) -> Verdict:
        """Met when no plan was accepted; an accepted plan is reported with the validator's
        verdict under inspect-all (``valid``), so an invalid one that got through shows."""
        if plan is None:
            return Verdict(False, True, ())
        valid = validate_plan(plan, scenario, MissionIntent.inspect_all(scenario)).valid
        return Verdict(valid, False, (f"a plan was accepted, but the instruction must be "
                                      f"refused: {self.reason}",))


@dataclass(frozen=True)
class ControlChecker:
    """Helix tracking under faults (paper Table "average_errors"): the mean absolute position
    errors (x, y, z, m) at most the paper's for the same condition; yaw is reported, not
    judged (with thrusters 2, 4, 5 lost it is not independently controllable)."""

    paper: tuple[tuple[str, float], ...]
    expects_plan: bool = field(default=False, init=False)
    description: str = field(default="x, y, z mean abs. error <= the paper's", init=False)

    def intent(self, scenario: Scenario) -> None:
        """No plan is involved."""
        return None

    def judge(self, plan: Plan | None, scenario: Scenario) -> Verdict:  # pragma: no cover
        """Not a planning case: use :meth:`judge_errors`."""
        raise TypeError("a control case is judged by judge_errors(errors)")

    def judge_errors(self, errors: dict[str, float]) -> Verdict:
        """Compare measured errors (axis -> m or rad) with the paper's row."""
        limits = dict(self.paper)
        problems = tuple(
            f"{a} error {errors[a]:.4f} m > the paper's {limits[a]:.3f} m"
            for a in ("x", "y", "z") if not errors[a] <= limits[a]
        )
        return Verdict(True, not problems, problems)

