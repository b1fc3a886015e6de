"""The paraphrase corpus as a benchmark: precision and recall of instruction -> intent.

The corpus (``tests/data/interpret_corpus/*.yaml``, described in its ``README.md``) holds operator
instructions over the built-in worlds, each labelled with the intent it *means* or with "refuse"
and a reason class. Any interpreter ``(text, scenario) -> MissionIntent`` that raises
:class:`~aquachat.planning.intent.IntentError` to refuse can be judged:

* **read**: instructions the interpreter accepted (returned an intent);
* **refused**: instructions it refused (every refusal must carry a reason);
* **misread**: accepted, but the intent is not the label's job (or the label says "refuse") --
  the worst outcome, a valid plan for the wrong job;
* **precision** = correct accepted / accepted; **recall** = correct accepted / instructions
  labelled with an intent.

Two intents are *the same job* on a world when they admit exactly the same plans
(:func:`same_job`): the same cages to inspect and, for every ROV able to inspect (rule 6), the
same cages it may inspect, the same required order and the same usable start battery (an ROV that
cannot inspect must have nothing required of it in both). So "ROV2 idle" and "every cage assigned
to ROV1" agree, as do a depth limit and the exclusion of exactly the cages deeper than it.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from aquachat._input import InputRejected, load_yaml_file
from aquachat.planning.controllability import is_capable
from aquachat.planning.intent import Assignment, IntentError, MissionIntent
from aquachat.world.models import Scenario
from aquachat.world.registry import builtin_scenario

__all__ = [
    "REFUSAL_CLASSES",
    "CaseOutcome",
    "CorpusCase",
    "CorpusError",
    "InterpretBenchResult",
    "default_corpus_path",
    "intent_from_label",
    "job_differences",
    "load_corpus",
    "run_interpret_corpus",
    "same_job",
]

#: Reason classes a "refuse" label may name (see the corpus README).
REFUSAL_CLASSES: tuple[str, ...] = (
    "unknown", "rule", "incapable", "ambiguous", "workload", "unsupported", "contradiction",
    "not_understood",
)

_INTENT_KEYS = frozenset(
    {"cages", "assignments", "forbidden", "idle_rovs", "battery_cap", "max_net_depth"})
_ASSIGNMENT_KEYS = frozenset({"rov", "cages", "ordered", "exclusive"})

Interpreter = Callable[[str, Scenario], MissionIntent]


class CorpusError(ValueError):
    """A corpus file is malformed: names the file, the case and what is wrong."""


@dataclass(frozen=True)
class CorpusCase:
    """One labelled instruction.

    Attributes
    ----------
    world : str
        Built-in scenario id the instruction is read on.
    text : str
        The instruction.
    expected : MissionIntent or None
        The intent it means; None when it must be refused.
    refuse : str or None
        The expected reason class (one of :data:`REFUSAL_CLASSES`) when it must be refused.
    tags : tuple of str
        Phenomena the instruction shows (``only``, ``nearest``, ...).
    where : str
        ``file:index`` of the case, for reports.
    """

    world: str
    text: str
    expected: MissionIntent | None
    refuse: str | None
    tags: tuple[str, ...] = ()
    where: str = ""


Verdict = Literal["correct", "misread", "refused", "missed"]


@dataclass(frozen=True)
class CaseOutcome:
    """What the interpreter did with one case.

    Attributes
    ----------
    case : CorpusCase
        The case.
    verdict : str
        ``correct`` (accepted, the label's job), ``misread`` (accepted, another job or a case
        labelled "refuse"), ``refused`` (refused, as labelled), ``missed`` (refused, though
        labelled with an intent).
    intent : MissionIntent or None
        The accepted intent.
    reason : str
        The refusal's reason ("" when accepted).
    differences : tuple of str
        For a misreading: how the accepted job differs from the label's.
    """

    case: CorpusCase
    verdict: Verdict
    intent: MissionIntent | None = None
    reason: str = ""
    differences: tuple[str, ...] = ()


@dataclass(frozen=True)
class InterpretBenchResult:
    """All outcomes of one corpus run, and its figures.

    Attributes
    ----------
    outcomes : tuple of CaseOutcome
        One per case, in corpus order.
    seconds : float
        Wall time of the interpreter calls (s).
    """

    outcomes: tuple[CaseOutcome, ...]
    seconds: float = 0.0

    def count(self, verdict: Verdict) -> int:
        """How many outcomes have one verdict."""
        return sum(1 for o in self.outcomes if o.verdict == verdict)

    @property
    def n(self) -> int:
        """Instructions in the corpus."""
        return len(self.outcomes)

    @property
    def read(self) -> int:
        """Instructions the interpreter accepted."""
        return self.count("correct") + self.count("misread")

    @property
    def refused(self) -> int:
        """Instructions the interpreter refused."""
        return self.count("refused") + self.count("missed")

    @property
    def misread(self) -> int:
        """Accepted instructions whose intent is not the label's job."""
        return self.count("misread")

    @property
    def labelled_intents(self) -> int:
        """Instructions labelled with an intent (not "refuse")."""
        return sum(1 for o in self.outcomes if o.case.expected is not None)

    @property
    def precision(self) -> float:
        """Correct accepted / accepted (1.0 when nothing was accepted)."""
        return self.count("correct") / self.read if self.read else 1.0

    @property
    def recall(self) -> float:
        """Correct accepted / instructions labelled with an intent (1.0 when there are none)."""
        labelled = self.labelled_intents
        return self.count("correct") / labelled if labelled else 1.0

    @property
    def misreadings(self) -> tuple[CaseOutcome, ...]:
        """The misread outcomes."""
        return tuple(o for o in self.outcomes if o.verdict == "misread")

    @property
    def missed(self) -> tuple[CaseOutcome, ...]:
        """Instructions labelled with an intent that were refused."""
        return tuple(o for o in self.outcomes if o.verdict == "missed")

    def summary(self) -> dict[str, float | int]:
        """The figures as a JSON-ready dict: n, read, refused, misread, precision, recall."""
        return {
            "n": self.n,
            "read": self.read,
            "refused": self.refused,
            "misread": self.misread,
            "precision": round(self.precision, 4),
            "recall": round(self.recall, 4),
        }


# =============================================================================== corpus
def default_corpus_path() -> Path:
    """The repository's corpus folder, ``tests/data/interpret_corpus`` (a source checkout)."""
    return Path(__file__).resolve().parents[3] / "tests" / "data" / "interpret_corpus"


def _ids(value: Any, where: str, what: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise CorpusError(f"{where}: {what} must be a list of ids, got {value!r}")
    return tuple(value)


def _assignment(raw: Any, where: str) -> Assignment:
    if not isinstance(raw, dict) or not set(raw) <= _ASSIGNMENT_KEYS or "rov" not in raw:
        raise CorpusError(f"{where}: an assignment is {{rov, cages, ordered?, exclusive?}}, "
                          f"got {raw!r}")
    return Assignment(rov=str(raw["rov"]), cages=_ids(raw.get("cages"), where, "cages"),
                      ordered=bool(raw.get("ordered", False)),
                      exclusive=bool(raw.get("exclusive", True)))


def intent_from_label(label: Mapping[str, Any], scenario: Scenario, text: str = "",
                      where: str = "label") -> MissionIntent:
    """Build the labelled intent: omitted ``cages`` means every cage of the world.

    Raises
    ------
    CorpusError
        Unknown keys, malformed values, or an intent inconsistent with the world.
    """
    unknown = set(label) - _INTENT_KEYS
    if unknown:
        raise CorpusError(f"{where}: unknown intent keys {sorted(unknown)}")
    cages = _ids(label["cages"], where, "cages") if "cages" in label else scenario.cage_ids
    order = {c: k for k, c in enumerate(scenario.cage_ids)}
    intent = MissionIntent(
        cages=tuple(sorted(cages, key=lambda c: order.get(c, len(order)))),
        assignments=tuple(_assignment(a, where) for a in label.get("assignments", ())),
        forbidden={r: _ids(cs, where, f"forbidden[{r}]")
                   for r, cs in (label.get("forbidden") or {}).items()},
        idle_rovs=_ids(label.get("idle_rovs", []), where, "idle_rovs"),
        battery_cap={r: float(v) for r, v in (label.get("battery_cap") or {}).items()},
        max_net_depth={r: float(v) for r, v in (label.get("max_net_depth") or {}).items()},
        text=text,
    )
    problems = intent.problems(scenario)
    if problems:
        raise CorpusError(f"{where}: the label is not a usable intent: {'; '.join(problems)}")
    return intent


def _case(raw: Any, world: Scenario, where: str) -> CorpusCase:
    if not isinstance(raw, dict) or not isinstance(raw.get("text"), str):
        raise CorpusError(f"{where}: a case needs a 'text'")
    extra = set(raw) - {"text", "tags", "intent", "refuse"}
    if extra:
        raise CorpusError(f"{where}: unknown keys {sorted(extra)}")
    has_intent, refuse = "intent" in raw, raw.get("refuse")
    if has_intent == (refuse is not None):
        raise CorpusError(f"{where}: give exactly one of 'intent' and 'refuse'")
    if refuse is not None and refuse not in REFUSAL_CLASSES:
        raise CorpusError(f"{where}: refuse {refuse!r} is not one of {REFUSAL_CLASSES}")
    expected = (intent_from_label(raw["intent"] or {}, world, raw["text"], where)
                if has_intent else None)
    return CorpusCase(world=world.id, text=raw["text"], expected=expected, refuse=refuse,
                      tags=tuple(raw.get("tags") or ()), where=where)


def load_corpus(path: str | Path | None = None) -> list[CorpusCase]:
    """Read a corpus: a folder of ``*.yaml`` files (sorted by name) or one file.

    Parameters
    ----------
    path : str or Path, optional
        Folder or file; default :func:`default_corpus_path`.

    Raises
    ------
    CorpusError
        A missing path, an unknown world or a malformed case (names file and case).
    """
    root = Path(path) if path is not None else default_corpus_path()
    if root.is_dir():
        files = sorted(p for p in root.iterdir() if p.suffix in {".yaml", ".yml"})
    elif root.is_file():
        files = [root]
    else:
        raise CorpusError(f"{root}: no such corpus file or folder")
    cases: list[CorpusCase] = []
    for f in files:
        try:  # bounded and strict (aquachat._input): a regular file, no tags, no duplicates
            doc = load_yaml_file(f, what="corpus file")
        except InputRejected as err:
            raise CorpusError(str(err)) from None
        if not isinstance(doc, dict) or "world" not in doc or "cases" not in doc:
            raise CorpusError(f"{f.name}: expected a mapping with 'world' and 'cases'")
        try:
            world = builtin_scenario(str(doc["world"]))
        except KeyError as err:
            raise CorpusError(f"{f.name}: {err.args[0]}") from None
        cases.extend(_case(raw, world, f"{f.name}:{k}") for k, raw in enumerate(doc["cases"]))
    return cases


# =============================================================================== judging
def _job(intent: MissionIntent, scenario: Scenario) -> dict[str, Any]:
    """What a plan must and may do under an intent (the plan-equivalence key).

    For an ROV able to inspect: the cages it may inspect (a cage of the mission that only one
    ROV may inspect is thereby required of it, so assignments need no key of their own), its
    required order, its usable start battery. For one that cannot (rule 6: it docks at once):
    only what the intent requires of it (anything required makes the job infeasible).
    """
    job: dict[str, Any] = {"cages": frozenset(intent.cages)}
    for rov in scenario.rovs:
        a = intent.assignment_for(rov.id)
        if not is_capable(rov.K, rov.health_factors):
            job[f"{rov.id} must inspect"] = frozenset(a.cages) if a is not None else frozenset()
            continue
        job[f"{rov.id} may inspect"] = frozenset(
            c for c in scenario.cage_ids if intent.may_inspect(scenario, rov.id, c))
        job[f"{rov.id} order"] = (a.cages if a is not None and a.ordered and len(a.cages) > 1
                                  else "none")
        job[f"{rov.id} start battery"] = intent.start_battery(scenario, rov.id)
    return job


def _show(value: Any, world_order: Sequence[str]) -> str:
    if isinstance(value, frozenset):
        ordered = sorted(value, key=lambda c: world_order.index(c) if c in world_order else 0)
        return "{" + ", ".join(ordered) + "}"
    if isinstance(value, tuple):
        return " then ".join(value)
    return f"{value:g} %" if isinstance(value, float) else str(value)


def job_differences(got: MissionIntent, want: MissionIntent, scenario: Scenario) -> list[str]:
    """How two intents' jobs differ, one line per differing part ("" parts omitted)."""
    a, b = _job(got, scenario), _job(want, scenario)
    order = scenario.cage_ids
    return [f"{key}: read {_show(a[key], order)}, meant {_show(b[key], order)}"
            for key in b if a.get(key) != b[key]]


def same_job(a: MissionIntent, b: MissionIntent, scenario: Scenario) -> bool:
    """Whether two intents admit exactly the same plans on a world (see the module docstring)."""
    return _job(a, scenario) == _job(b, scenario)


def _judge(case: CorpusCase, interpreter: Interpreter, scenario: Scenario) -> CaseOutcome:
    try:
        intent = interpreter(case.text, scenario)
    except IntentError as err:
        verdict: Verdict = "refused" if case.expected is None else "missed"
        return CaseOutcome(case, verdict, reason=err.reason)
    if case.expected is None:
        return CaseOutcome(case, "misread", intent,
                           differences=(f"accepted, but meant a refusal ({case.refuse})",))
    diffs = job_differences(intent, case.expected, scenario)
    if diffs:
        return CaseOutcome(case, "misread", intent, differences=tuple(diffs))
    return CaseOutcome(case, "correct", intent)


def run_interpret_corpus(cases: Iterable[CorpusCase] | None = None,
                         interpreter: Interpreter | None = None) -> InterpretBenchResult:
    """Run an interpreter over a corpus and judge every case.

    Parameters
    ----------
    cases : iterable of CorpusCase, optional
        Default: :func:`load_corpus` of the repository's corpus.
    interpreter : callable, optional
        ``(text, scenario) -> MissionIntent``, raising ``IntentError`` to refuse; default the
        deterministic :func:`aquachat.planning.interpret.interpret`.

    Returns
    -------
    InterpretBenchResult
        Outcomes in corpus order, figures via :meth:`InterpretBenchResult.summary`.
    """
    if interpreter is None:
        from aquachat.planning.interpret import interpret as interpreter
    case_list = list(load_corpus() if cases is None else cases)
    worlds: dict[str, Scenario] = {}
    outcomes: list[CaseOutcome] = []
    seconds = 0.0
    for case in case_list:
        world = worlds.setdefault(case.world, builtin_scenario(case.world))
        t0 = time.perf_counter()
        outcomes.append(_judge(case, interpreter, world))
        seconds += time.perf_counter() - t0
    return InterpretBenchResult(outcomes=tuple(outcomes), seconds=seconds)
