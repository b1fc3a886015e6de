"""The --fault grammar, fault specs and scenario-declared faults."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from aquachat.mission.faults import (
    DEGRADE_HEALTH,
    FaultSpec,
    FaultSpecError,
    check_faults,
    parse_fault,
    scenario_faults,
)
from aquachat.world import builtin_scenario


@pytest.mark.parametrize(
    ("text", "want"),
    [
        ("ROV2:T2@120s", FaultSpec("ROV2", 2, 120.0, 0.0)),
        ("ROV1:T4@300.5s:0.5", FaultSpec("ROV1", 4, 300.5, 0.5)),
        ("rov1:t6@0", FaultSpec("ROV1", 6, 0.0, 0.0)),
        ("ROV12:T1@7s:fail", FaultSpec("ROV12", 1, 7.0, 0.0)),
        ("ROV3:T5@7.25S:degrade", FaultSpec("ROV3", 5, 7.25, DEGRADE_HEALTH)),
        ("  ROV1:T3@1s:1  ", FaultSpec("ROV1", 3, 1.0, 1.0)),
    ],
)
def test_parse_fault_accepts_the_grammar(text: str, want: FaultSpec) -> None:
    assert parse_fault(text) == want


@pytest.mark.parametrize(
    ("text", "names"),
    [
        ("ROV2:T7@120s", "T7"),
        ("ROV2:T0@120s", "T0"),
        ("ROV2:T2@-1s", "does not match"),
        ("ROV0:T2@1s", "does not match"),
        ("ROV2:T2@1s:1.5", "1.5"),
        ("ROV2-T2@1s", "does not match"),
        ("ROV2:T2@1s:__import__('os')", "does not match"),
        ("", "does not match"),
    ],
)
def test_parse_fault_rejects_bad_strings_naming_the_part(text: str, names: str) -> None:
    with pytest.raises(FaultSpecError, match=names.replace("(", r"\(")):
        parse_fault(text)


def test_fault_spec_checks_its_fields() -> None:
    with pytest.raises(FaultSpecError, match="thruster"):
        FaultSpec("ROV1", 7)
    with pytest.raises(FaultSpecError, match="at_s"):
        FaultSpec("ROV1", 1, -2.0)
    with pytest.raises(FaultSpecError, match="health"):
        FaultSpec("ROV1", 1, 0.0, 1.2)
    with pytest.raises(FaultSpecError, match="rov"):
        FaultSpec("rover", 1)


@given(
    rov=st.integers(1, 99),
    thr=st.integers(1, 6),
    at=st.floats(0, 1e5, allow_nan=False),
    health=st.floats(0, 1, allow_nan=False),
)
def test_to_text_parses_back(rov: int, thr: int, at: float, health: float) -> None:
    at = round(at, 3)
    health = round(health, 3)
    f = FaultSpec(f"ROV{rov}", thr, at, health)
    g = parse_fault(f.to_text())
    assert (g.rov, g.thruster) == (f.rov, f.thruster)
    assert g.at_s == pytest.approx(f.at_s, rel=1e-5, abs=1e-9)
    assert g.health == pytest.approx(f.health, rel=1e-5, abs=1e-9)


def test_scenario_faults_are_known_and_at_zero() -> None:
    sc = builtin_scenario("paper-final")
    got = scenario_faults(sc)
    assert [(f.rov, f.thruster, f.at_s, f.health, f.known) for f in got] == [
        ("ROV2", 2, 0.0, 0.0, True),
        ("ROV2", 5, 0.0, 0.0, True),
    ]


def test_check_faults_names_unknown_rov_and_sorts() -> None:
    sc = builtin_scenario("paper-final")
    with pytest.raises(FaultSpecError, match="ROV9.*ROV1, ROV2"):
        check_faults([parse_fault("ROV9:T1@1s")], sc)
    got = check_faults([parse_fault("ROV1:T4@20s"), parse_fault("ROV1:T2@10s")], sc)
    assert [f.thruster for f in got] == [2, 4]
