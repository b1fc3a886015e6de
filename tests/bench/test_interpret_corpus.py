"""The interpreter's paraphrase corpus (tests/data/interpret_corpus) and its benchmark harness."""

from __future__ import annotations

from collections import Counter

import pytest

from aquachat.bench.interpret import (
    REFUSAL_CLASSES,
    CorpusCase,
    CorpusError,
    intent_from_label,
    job_differences,
    load_corpus,
    run_interpret_corpus,
    same_job,
)
from aquachat.planning.controllability import is_capable
from aquachat.planning.intent import IntentError, MissionIntent
from aquachat.world.models import Scenario
from aquachat.world.registry import FARM_SCENARIO_IDS, builtin_scenario

CORPUS = load_corpus()
S2 = builtin_scenario("paper-s2")

#: The phenomena of issue 9, item 2 (and the refusal kinds of item 5) the corpus must show.
PHENOMENA = (
    "synonym", "politeness", "hedge", "number_word", "range", "rest", "partner",
    "exception_after", "exception_before", "order", "nearest", "workload", "multi_sentence",
    "id_spelling", "only", "rule", "incapable", "ambiguous",
)


# ============================================================== the corpus itself
def test_corpus_size_and_worlds() -> None:
    assert len(CORPUS) >= 300
    per_world = Counter(c.world for c in CORPUS)
    assert set(FARM_SCENARIO_IDS) <= set(per_world)
    for sid in FARM_SCENARIO_IDS:
        world = builtin_scenario(sid)
        assert 3 <= len(world.rovs) <= 4 and len(world.cages) >= 7
        capable = [is_capable(r.K, r.health_factors) for r in world.rovs]
        assert not all(capable)  # one ROV without 4-DOF control
        assert min(r.battery for r in world.rovs) < 35  # one ROV low on battery
        assert per_world[sid] >= 60


def test_corpus_covers_every_phenomenon() -> None:
    tags = Counter(t for c in CORPUS for t in c.tags)
    missing = [p for p in PHENOMENA if tags[p] == 0]
    assert not missing
    refusals = Counter(c.refuse for c in CORPUS if c.refuse)
    for kind in ("rule", "incapable", "ambiguous", "unknown", "workload"):
        assert refusals[kind] >= 3, kind
    assert set(refusals) <= set(REFUSAL_CLASSES)
    assert any("dock" in c.text.lower() for c in CORPUS if c.refuse == "rule")


def test_issue_instructions_are_in_the_corpus() -> None:
    texts = {c.text for c in CORPUS if c.world == "paper-s2"}
    for text in ("Use only ROV1 for cages 2 and 4", "Apart from cage 2, inspect all nets",
                 "ROV1 takes the two nearest cages and its partner does the rest"):
        assert text in texts


def test_texts_are_unique_per_world_and_labels_usable() -> None:
    seen = Counter((c.world, c.text) for c in CORPUS)
    assert max(seen.values()) == 1
    for c in CORPUS:
        assert (c.expected is None) == (c.refuse is not None)
        if c.expected is not None:
            assert c.expected.problems(builtin_scenario(c.world)) == []


# ============================================================== judging
def test_same_job_is_about_plans_not_spelling() -> None:
    idle = intent_from_label({"cages": ["cage_2", "cage_4"], "idle_rovs": ["ROV2"]}, S2)
    assigned = intent_from_label(
        {"cages": ["cage_2", "cage_4"],
         "assignments": [{"rov": "ROV1", "cages": ["cage_4", "cage_2"]}]}, S2)
    assert same_job(idle, assigned, S2)
    wider = intent_from_label({"assignments": [{"rov": "ROV1", "cages": ["cage_2", "cage_4"]}]},
                              S2)
    assert not same_job(wider, assigned, S2)
    diffs = job_differences(wider, assigned, S2)
    assert any(d.startswith("cages: read {cage_1") for d in diffs)
    ordered = intent_from_label(
        {"assignments": [{"rov": "ROV1", "cages": ["cage_4", "cage_2"], "ordered": True}]}, S2)
    assert not same_job(ordered, wider, S2)
    assert any("ROV1 order" in d for d in job_differences(ordered, wider, S2))


def test_depth_limit_equals_excluding_the_deep_cages() -> None:
    w4 = builtin_scenario("paper-w4")
    depth = intent_from_label({"max_net_depth": {"ROV2": 5}}, w4)
    forbid = intent_from_label({"forbidden": {"ROV2": ["cage_4", "cage_5"]}}, w4)
    assert same_job(depth, forbid, w4)


def test_an_incapable_rov_is_judged_by_what_is_required_of_it() -> None:
    s4 = builtin_scenario("paper-s4")
    plain = MissionIntent.inspect_all(s4)
    idle = intent_from_label({"idle_rovs": ["ROV1"]}, s4)
    assert same_job(plain, idle, s4)  # ROV1 docks at once either way
    asked = intent_from_label({"assignments": [{"rov": "ROV1", "cages": ["cage_1"]}]}, s4)
    assert not same_job(asked, plain, s4)


def _oracle(cases: list[CorpusCase]):
    by_text = {(c.world, c.text): c for c in cases}

    def interpreter(text: str, scenario: Scenario) -> MissionIntent:
        case = by_text[(scenario.id, text)]
        if case.expected is None:
            raise IntentError(f"refused: {case.refuse}")
        return case.expected

    return interpreter


def test_harness_figures_for_an_oracle_and_for_a_refuser() -> None:
    res = run_interpret_corpus(CORPUS, _oracle(CORPUS))
    labelled = sum(1 for c in CORPUS if c.expected is not None)
    assert res.summary() == {"n": len(CORPUS), "read": labelled,
                             "refused": len(CORPUS) - labelled, "misread": 0,
                             "precision": 1.0, "recall": 1.0}

    def refuse_all(text: str, scenario: Scenario) -> MissionIntent:
        raise IntentError("no")

    res = run_interpret_corpus(CORPUS[:20], refuse_all)
    assert res.read == 0 and res.refused == 20 and res.precision == 1.0
    assert res.recall == 0.0 or res.labelled_intents == 0


def test_accepting_a_refusal_label_is_a_misreading() -> None:
    refuse_cases = [c for c in CORPUS if c.refuse][:5]
    res = run_interpret_corpus(refuse_cases, lambda t, s: MissionIntent.inspect_all(s))
    assert res.misread == 5 and res.precision == 0.0
    assert all("meant a refusal" in o.differences[0] for o in res.misreadings)


def test_malformed_corpus_files_are_named(tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("world: paper-s2\ncases:\n- text: Inspect cage 1\n  intent: {cagez: []}\n")
    with pytest.raises(CorpusError, match="bad.yaml:0: unknown intent keys"):
        load_corpus(bad)
    bad.write_text("world: paper-s2\ncases:\n- text: Inspect cage 1\n  refuse: nope\n")
    with pytest.raises(CorpusError, match="not one of"):
        load_corpus(bad)
    bad.write_text("world: paper-s9\ncases: []\n")
    with pytest.raises(CorpusError, match="unknown scenario id"):
        load_corpus(bad)
    bad.write_text("world: paper-s2\ncases:\n- text: x\n  intent: {cages: [cage_9]}\n")
    with pytest.raises(CorpusError, match="not a usable intent"):
        load_corpus(bad)
    with pytest.raises(CorpusError, match="no such corpus"):
        load_corpus(tmp_path / "missing")


def test_cli_bench_interpret_json(tmp_path) -> None:
    import json

    from typer.testing import CliRunner

    from aquachat.cli import app

    small = tmp_path / "small.yaml"
    small.write_text("world: paper-s2\ncases:\n- text: Inspect all fish nets.\n  intent: {}\n"
                     "- text: Inspect cage 9.\n  refuse: unknown\n")
    res = CliRunner().invoke(app, ["bench", "interpret", "--json", "--corpus", str(small)])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout) == {"n": 2, "read": 1, "refused": 1, "misread": 0,
                                      "precision": 1.0, "recall": 1.0}
    res = CliRunner().invoke(app, ["bench", "interpret", "--corpus", str(tmp_path / "nope")])
    assert res.exit_code == 2


# ============================================================== the interpreter on the corpus
def test_the_rule_interpreter_misreads_nothing_and_reads_95_percent() -> None:
    res = run_interpret_corpus(CORPUS)
    misread = [f"{o.case.where} {o.case.text!r}: {'; '.join(o.differences)}"
               for o in res.misreadings]
    assert misread == []
    assert res.recall >= 0.95, [f"{o.case.where} {o.case.text!r}: {o.reason}" for o in res.missed]
    assert res.precision == 1.0
    refusals = [o for o in res.outcomes if o.verdict in ("refused", "missed")]
    assert all(o.reason.strip() for o in refusals)
