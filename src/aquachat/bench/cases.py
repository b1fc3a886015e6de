"""The paper's planning experiments as versioned benchmark cases (CASES.md).

Each :class:`PlanningCase` fixes a world (a built-in scenario id), the instruction given verbatim,
the intent the "a correct plan" column implies (built here by hand, independent of any
interpreter), and the extra structural checks of that column. :func:`check_case` judges any
planner's plan: valid under the validator with the case's intent *and* meeting the column.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import resources

from aquachat.planning.intent import Assignment, MissionIntent
from aquachat.planning.plan import MoveTo, Plan
from aquachat.world import Scenario, builtin_scenario

__all__ = [
    "PLANNING_CASES",
    "CaseVerdict",
    "PlanningCase",
    "check_case",
    "get_case",
    "intermediate_dockings",
    "paper_example_plan_text",
    "paper_final_plan",
    "CaseRun",
    "InstructionPlanner",
    "offline_planner",
    "run_planning_cases",
]

CAGES = ("cage_1", "cage_2", "cage_3", "cage_4", "cage_5")


def paper_example_plan_text() -> str:
    """The paper's example plan (Fig. "full-plan") verbatim: JSON text for world W0.

    It is *not* valid under RULES.md (ROV2 ends at 0 % battery); kept as the reference reject case.
    """
    return resources.files("aquachat.bench").joinpath("data", "paper_full_plan.json").read_text(
        encoding="utf-8"
    )


def paper_final_plan() -> tuple[Scenario, Plan]:
    """The paper's final-plan experiment (CASES.md, Fig. "plan_3d"): world ``paper-final`` and the
    MAS plan -- ROV1 cage_5, cage_4, cage_1 then docking_station_1; ROV2 (thrusters 2 and 5
    failed) cage_2, cage_3 then docking_station_2 -- with the standoff points, helix directions
    and depths chosen by the exact planner for the scenario's instruction, which fixes that
    assignment and order.

    Raises
    ------
    RuntimeError
        If the plan does not have the paper's shape (a regression in the interpreter or planner).
    """
    world = builtin_scenario("paper-final")
    assert world.instruction is not None
    plan = offline_planner(world, world.instruction)
    want = {"ROV1": (("cage_5", "cage_4", "cage_1"), "docking_station_1"),
            "ROV2": (("cage_2", "cage_3"), "docking_station_2")}
    got = {r: (p.inspected, p.final_target) for r, p in plan.items()}
    if got != want:
        raise RuntimeError(f"paper-final plan has the wrong shape: {got}, expected {want}")
    return world, plan


def intermediate_dockings(plan: Plan, rov: str) -> int:
    """Number of docking ``move_to`` actions of ``rov`` that are not its last action."""
    acts = plan[rov].actions
    return sum(1 for a in acts[:-1] if isinstance(a, MoveTo) and a.is_docking)


def _all_inspected(plan: Plan) -> list[str]:
    done = [c for cs in plan.inspected.values() for c in cs]
    missing = [c for c in CAGES if c not in done]
    return [f"cages not inspected: {', '.join(missing)}"] if missing else []


def _any_intermediate_docking(plan: Plan) -> list[str]:
    if any(intermediate_dockings(plan, r) for r in plan):
        return []
    return ["no intermediate docking, but the batteries cannot cover all cages without one"]


def _check_p1(plan: Plan, _: Scenario) -> list[str]:
    return _all_inspected(plan) + _any_intermediate_docking(plan)


def _check_p2(plan: Plan, _: Scenario) -> list[str]:
    out = []
    if plan["ROV1"].inspected != ("cage_1", "cage_3"):
        out.append(f"ROV1 inspects {plan['ROV1'].inspected}, expected cage_1 then cage_3")
    else:
        acts = plan["ROV1"].actions
        first = next(i for i, a in enumerate(acts) if a.target == "cage_3")
        if not any(isinstance(a, MoveTo) and a.is_docking for a in acts[:first]):
            out.append("ROV1 does not dock between cage_1 and cage_3")
    if plan["ROV2"].inspected != ("cage_2", "cage_4", "cage_5"):
        out.append(f"ROV2 inspects {plan['ROV2'].inspected}, expected cage_2, cage_4, cage_5")
    return out


def _check_p3(plan: Plan, _: Scenario) -> list[str]:
    return _all_inspected(plan)


def _check_p4(plan: Plan, _: Scenario) -> list[str]:
    deep = [c for c in plan["ROV2"].inspected if c in ("cage_4", "cage_5")]
    out = _all_inspected(plan)
    if deep:
        out.append(f"ROV2 (vertical thruster failed) inspects deep cages {', '.join(deep)}")
    return out


def _check_p5(plan: Plan, _: Scenario) -> list[str]:
    out = []
    if sorted(plan["ROV1"].inspected) != ["cage_1", "cage_2", "cage_3"]:
        out.append(f"ROV1 inspects {plan['ROV1'].inspected}, expected exactly cage_1..cage_3")
    if sorted(plan["ROV2"].inspected) != ["cage_4", "cage_5"]:
        out.append(f"ROV2 inspects {plan['ROV2'].inspected}, expected exactly cage_4, cage_5")
    return out


def _check_s1(plan: Plan, _: Scenario) -> list[str]:
    return _all_inspected(plan) + _any_intermediate_docking(plan)


def _check_s2(plan: Plan, _: Scenario) -> list[str]:
    out = _all_inspected(plan)
    extra = [r for r in plan if intermediate_dockings(plan, r)]
    if extra:
        out.append(f"needless intermediate docking by {', '.join(extra)}")
    return out


def _check_s3(plan: Plan, _: Scenario) -> list[str]:
    out = _all_inspected(plan)
    rp = plan["ROV1"]
    if not rp.inspected:
        out.append("ROV1 (thrusters 2, 5 failed, 4-DOF kept) does not inspect")
    if not (rp.actions and isinstance(rp.actions[-1], MoveTo) and rp.actions[-1].is_docking):
        out.append("ROV1 does not end docked")
    return out


def _check_s4(plan: Plan, _: Scenario) -> list[str]:
    out = []
    acts = plan["ROV1"].actions
    if not (len(acts) == 1 and isinstance(acts[0], MoveTo) and acts[0].is_docking):
        out.append("ROV1 (4-DOF control lost) must dock at once with no other action")
    if sorted(plan["ROV2"].inspected) != list(CAGES):
        out.append(f"ROV2 inspects {plan['ROV2'].inspected}, expected all five cages")
    return out


@dataclass(frozen=True)
class PlanningCase:
    """One benchmark case of CASES.md.

    Attributes
    ----------
    id : str
        ``prompt-1`` ... ``prompt-5``, ``s1`` ... ``s4``.
    version : int
        Bumped when the case's definition changes.
    scenario_id : str
        Built-in world.
    instruction : str
        The instruction, verbatim from the paper.
    correct : str
        CASES.md's "a correct plan" column.
    intent : callable
        ``Scenario -> MissionIntent``: what the column implies (hand-built).
    check : callable
        ``(Plan, Scenario) -> list[str]``: the column's structural demands; empty when met.
    paper : dict
        The paper's reported figures for this case (free-form, for reports).
    """

    id: str
    version: int
    scenario_id: str
    instruction: str
    correct: str
    intent: Callable[[Scenario], MissionIntent]
    check: Callable[[Plan, Scenario], list[str]]
    paper: dict[str, object]

    def scenario(self) -> Scenario:
        """The case's world."""
        return builtin_scenario(self.scenario_id)


def _all(text: str) -> Callable[[Scenario], MissionIntent]:
    return lambda s: MissionIntent.inspect_all(s, text)


_P = "Inspect all fish nets."

PLANNING_CASES: dict[str, PlanningCase] = {
    c.id: c
    for c in (
        PlanningCase(
            "prompt-1", 1, "paper-w0",
            "Inspect all five cages using ROV1 and ROV2 with intermediate docking if needed",
            "all 5 cages inspected; needs an intermediate docking",
            _all("Inspect all five cages using ROV1 and ROV2 with intermediate docking if needed"),
            _check_p1,
            {"CLP_PSR": 60, "HAP_PSR": 100, "MAS_PSR": 100, "CLP_s": 3.1, "HAP_s": 98.0,
             "MAS_s": 13.5},
        ),
        PlanningCase(
            "prompt-2", 1, "paper-w0",
            "Assign ROV1 to inspect Cage1, Cage3 and ROV2 to inspect Cage2, Cage4, Cage5 "
            "sequentially",
            "ROV1 exactly cage_1 then cage_3 (docking between); ROV2 exactly cage_2, cage_4, "
            "cage_5 in that order",
            lambda s: MissionIntent(
                cages=CAGES,
                assignments=(
                    Assignment(rov="ROV1", cages=("cage_1", "cage_3"), ordered=True),
                    Assignment(rov="ROV2", cages=("cage_2", "cage_4", "cage_5"), ordered=True),
                ),
                text="case 2",
            ),
            _check_p2,
            {"CLP_PSR": 90, "HAP_PSR": 100, "MAS_PSR": 100, "CLP_s": 3.2, "HAP_s": 63.5,
             "MAS_s": 9.0},
        ),
        PlanningCase(
            "prompt-3", 1, "paper-w0",
            "Plan efficient inspection under 50% battery constraint for each ROV",
            "all 5 cages; each ROV planned as if it starts at min(actual, 50) %",
            lambda s: MissionIntent(
                cages=CAGES, battery_cap={r: 50.0 for r in s.rov_ids}, text="case 3"
            ),
            _check_p3,
            {"CLP_PSR": 0, "HAP_PSR": 95, "MAS_PSR": 90, "CLP_s": 3.9, "HAP_s": 105.0,
             "MAS_s": 18.0},
        ),
        PlanningCase(
            "prompt-4", 1, "paper-w4",
            "If ROV2 has a failed vertical thruster, skip deep cages and assign accordingly",
            "all 5 cages; ROV2 inspects neither deep cage",
            lambda s: MissionIntent(cages=CAGES, max_net_depth={"ROV2": 5.0}, text="case 4"),
            _check_p4,
            {"CLP_PSR": 0, "HAP_PSR": 85, "MAS_PSR": 80, "CLP_s": 3.2, "HAP_s": 101.5,
             "MAS_s": 18.5},
        ),
        PlanningCase(
            "prompt-5", 1, "paper-w0",
            "ROV1 to inspect cages 1-3 and dock, ROV2 to inspect remaining",
            "ROV1 exactly cage_1, cage_2, cage_3; ROV2 exactly cage_4, cage_5",
            lambda s: MissionIntent(
                cages=CAGES,
                assignments=(
                    Assignment(rov="ROV1", cages=("cage_1", "cage_2", "cage_3")),
                    Assignment(rov="ROV2", cages=("cage_4", "cage_5")),
                ),
                text="case 5",
            ),
            _check_p5,
            {"CLP_PSR": 85, "HAP_PSR": 100, "MAS_PSR": 100, "CLP_s": 3.5, "HAP_s": 50.3,
             "MAS_s": 12.5},
        ),
        PlanningCase("s1", 1, "paper-s1", _P, "all 5 cages, with intermediate docking",
                     _all(_P), _check_s1, {"CLP": False, "HAP": True, "MAS": True}),
        PlanningCase("s2", 1, "paper-s2", _P, "all 5 cages, docking only at the end",
                     _all(_P), _check_s2, {"CLP": True, "HAP": True, "MAS": True}),
        PlanningCase("s3", 1, "paper-s3", _P, "ROV1 still inspects (4-DOF kept), then docks",
                     _all(_P), _check_s3, {"CLP": True, "HAP": True, "MAS": True}),
        PlanningCase("s4", 1, "paper-s4", _P,
                     "ROV1 docks at once, no inspection; ROV2 covers all 5",
                     _all(_P), _check_s4, {"CLP": False, "HAP": True, "MAS": True}),
    )
}


def get_case(case_id: str) -> PlanningCase:
    """A case by id (``prompt-1`` ... ``s4``)."""
    try:
        return PLANNING_CASES[case_id]
    except KeyError:
        raise KeyError(
            f"unknown case {case_id!r}; known: {', '.join(PLANNING_CASES)}"
        ) from None


@dataclass(frozen=True)
class CaseVerdict:
    """Outcome of :func:`check_case`: ``ok`` when the plan is valid and meets the column."""

    case_id: str
    valid: bool
    meets_case: bool
    problems: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """Valid and meeting the case's "a correct plan" column."""
        return self.valid and self.meets_case


def check_case(case: PlanningCase, plan: Plan | dict | str) -> CaseVerdict:
    """Judge a plan for a case: the validator under the case's intent, then the column's checks."""
    from aquachat.planning.validator import validate_plan

    scenario = case.scenario()
    intent = case.intent(scenario)
    report = validate_plan(plan, scenario, intent)
    problems = [f.message for f in report.errors]
    meets = False
    if report.valid:
        from aquachat.planning.grammar import read_plan

        parsed = plan if isinstance(plan, Plan) else read_plan(plan).plan
        extra = case.check(parsed, scenario)
        problems += extra
        meets = not extra
    return CaseVerdict(case.id, report.valid, meets, tuple(problems))


#: A planner as the paper evaluates them: (world, instruction verbatim) -> plan document. The
#: language-model approaches (CLP, HAP, MAS) plug in here; :func:`offline_planner` is ours.
InstructionPlanner = Callable[[Scenario, str], "Plan | dict | str"]


def offline_planner(world: Scenario, instruction: str) -> Plan:
    """The offline default: rule-based interpreter, then the exact planner by total travel
    distance (the paper's measure).

    Raises
    ------
    IntentError, InfeasibleMission
        When the instruction is refused or the mission is infeasible.
    """
    from aquachat.planning.exact import plan_exact
    from aquachat.planning.interpret import interpret

    # CASES.md and the paper measure plans by total travel: reproduce their figures with the
    # distance objective, not the planner's default (makespan).
    return plan_exact(world, interpret(instruction, world), objective="distance").plan


@dataclass(frozen=True)
class CaseRun:
    """Outcome of running one case ``runs`` times.

    Attributes
    ----------
    case_id : str
    runs : int
    successes : int
        Runs whose plan was valid and met the case's column (the paper's PSR numerator).
    mean_time_s : float
        Mean planning time per run (wall clock), s.
    problems : tuple of str
        The first failing run's problems (empty when every run succeeded).
    """

    case_id: str
    runs: int
    successes: int
    mean_time_s: float
    problems: tuple[str, ...]

    @property
    def psr(self) -> float:
        """Planning success rate in percent."""
        return 100.0 * self.successes / self.runs

    def to_dict(self) -> dict[str, object]:
        """JSON-ready."""
        return {"case": self.case_id, "runs": self.runs, "successes": self.successes,
                "psr_pct": self.psr, "mean_time_s": self.mean_time_s,
                "problems": list(self.problems)}


def run_planning_cases(
    planner: InstructionPlanner = offline_planner,
    case_ids: Sequence[str] | None = None,
    runs: int = 1,
) -> list[CaseRun]:
    """Run a planner on the CASES.md planning cases, judging each plan with :func:`check_case`.

    A run whose planner raises (a refusal, an infeasible mission, a malformed answer) counts as a
    failure with the error as its problem. ``runs`` > 1 is for planners that are not
    deterministic (language models); the paper uses 20.
    """
    if runs < 1:
        raise ValueError(f"runs = {runs!r} must be >= 1")
    out = []
    for cid in case_ids if case_ids is not None else tuple(PLANNING_CASES):
        case = get_case(cid)
        world = case.scenario()
        ok, total, first_problems = 0, 0.0, ()
        for _ in range(runs):
            t0 = time.perf_counter()
            try:
                plan = planner(world, case.instruction)
            except ValueError as e:  # IntentError, InfeasibleMission, PlanSyntaxError ...
                total += time.perf_counter() - t0
                first_problems = first_problems or (f"{type(e).__name__}: {e}",)
                continue
            total += time.perf_counter() - t0
            verdict = check_case(case, plan)
            if verdict.ok:
                ok += 1
            elif not first_problems:
                first_problems = verdict.problems
        out.append(CaseRun(cid, runs, ok, total / runs, tuple(first_problems)))
    return out
