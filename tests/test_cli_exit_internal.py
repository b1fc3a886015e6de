"""Exit code 3 (internal error): a planner's plan the validator rejects, and any exception the
commands do not expect, give exit 3 and a clear ``error: internal error: ...`` message, never
Python's exit 1 (which reads as "plan invalid" or "mission failed")."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import textwrap

import pytest
from typer.testing import CliRunner

import aquachat.api
import aquachat.approaches.exact
import aquachat.cli
from aquachat.cli import app
from aquachat.cli.common import EXIT_INTERNAL
from aquachat.planning.plan import Plan

runner = CliRunner()
INSTRUCTION = "Inspect all fish nets"


def _without_final_docking(plan: Plan) -> Plan:
    """The plan with the last action of its first ROV dropped (rule 7: no station at the end)."""
    first = next(iter(plan))
    return Plan({rov: (dataclasses.replace(rp, actions=rp.actions[:-1]) if rov == first else rp)
                 for rov, rp in plan.items()})


def test_a_planner_plan_the_validator_rejects_exits_3(monkeypatch: pytest.MonkeyPatch) -> None:
    real = aquachat.approaches.exact.plan_exact

    def broken_planner(*args: object, **kwargs: object) -> object:
        result = real(*args, **kwargs)
        return dataclasses.replace(result, plan=_without_final_docking(result.plan))

    monkeypatch.setattr(aquachat.approaches.exact, "plan_exact", broken_planner)
    res = runner.invoke(app, ["plan", INSTRUCTION])
    assert res.exit_code == EXIT_INTERNAL == 3, res.output
    assert ("error: internal error: the planner produced a plan the validator rejects"
            in res.stderr)
    assert "docking" in res.stderr  # the validator's finding is printed first
    assert "Traceback" not in res.output
    with pytest.raises(aquachat.api.InternalError) as info:
        aquachat.api.plan(INSTRUCTION)
    assert info.value.exit_code == 3 and info.value.report is not None
    assert not info.value.report.valid


def test_an_unexpected_exception_exits_3_with_a_clear_message(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
) -> None:
    def boom(*args: object, **kwargs: object) -> object:
        raise RuntimeError("boom: an internal invariant broke")

    monkeypatch.setattr(aquachat.api, "plan", boom)
    monkeypatch.setattr(sys, "argv", ["aquachat", "plan", INSTRUCTION])
    with pytest.raises(SystemExit) as info:
        aquachat.cli.main()
    assert info.value.code == EXIT_INTERNAL
    stderr = capsys.readouterr().err
    last = stderr.strip().splitlines()[-1]
    assert last.startswith("error: internal error: RuntimeError: boom: an internal invariant "
                           "broke"), stderr
    assert "a bug in aquachat" in last
    assert "Traceback (most recent call last)" in stderr and "in boom" in stderr


def test_the_console_script_exits_3_on_an_unexpected_exception() -> None:
    """The real entry point in a fresh interpreter (the exception is planted by the test's own
    script, not by a hook in the package)."""
    script = textwrap.dedent(f"""
        import sys
        import aquachat.api
        from aquachat.cli import main

        def boom(*args, **kwargs):
            raise KeyError("no such thing")

        aquachat.api.load_scenario = boom
        sys.argv = ["aquachat", "plan", {INSTRUCTION!r}]
        main()
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 3, proc.stderr
    assert "error: internal error: KeyError: 'no such thing'" in proc.stderr
    assert proc.stdout == ""


def test_refusals_keep_exit_2_and_no_traceback(monkeypatch: pytest.MonkeyPatch,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(sys, "argv", ["aquachat", "plan", "Inspect cage 9"])
    with pytest.raises(SystemExit) as info:
        aquachat.cli.main()
    assert info.value.code == 2
    stderr = capsys.readouterr().err
    assert "error: instruction refused" in stderr and "Traceback" not in stderr
