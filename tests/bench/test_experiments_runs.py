"""Experiment sweeps end to end: the CLI, replayed models, resume, interruption, and the Ray
executor giving the rows the pool gives."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import pytest
from typer.testing import CliRunner

from aquachat.bench.experiments import plan_jobs, run_sweep
from aquachat.bench.experiments.records import ROWS_FILE, read_rows
from aquachat.cli import app
from aquachat.llm import read_transcript

TRANSCRIPTS = Path(str(resources.files("aquachat.bench").joinpath("data", "transcripts")))

#: Fields of a row that do not depend on where or how fast it ran.
STABLE = ("key", "psr", "valid", "exesr", "plan", "problems", "calls", "refused",
          "gap_distance_pct", "gap_makespan_pct", "invalid_through", "accepted")


def _stable(rows):
    return sorted(({k: r.get(k) for k in STABLE} for r in rows), key=lambda r: r["key"])


def test_cli_paper_scenarios_exact_end_to_end(tmp_path):
    """`bench run paper-scenarios-v1 --approach exact --runs 1`: every scenario planned, valid,
    meeting its column, and flown to success (quick helices)."""
    out = tmp_path / "s"
    res = CliRunner().invoke(app, ["bench", "run", "paper-scenarios-v1", "--approach", "exact",
                                   "--runs", "1", "--quick", "--executor", "serial", "--out",
                                   str(out)])
    assert res.exit_code == 0, res.output
    rows = read_rows(out / ROWS_FILE)
    assert sorted(r["case"] for r in rows) == ["s1", "s2", "s3", "s4"]
    assert all(r["psr"] and r["valid"] and r["executed"] and r["exesr"] for r in rows), [
        (r["case"], r.get("mission_problems")) for r in rows]
    assert all(r["gap_distance_pct"] == 0.0 and r["llm"] is None for r in rows)
    assert "| s1 | exact | - | 1 | 100 | 100 |" in res.output
    assert "CLP invalid; HAP valid; MAS valid" in res.output  # the paper's S1 beside ours
    for name in ("results.md", "results.csv", "success.png"):
        assert (out / name).stat().st_size > 0
    listed = CliRunner().invoke(app, ["bench", "experiments"])
    assert listed.exit_code == 0 and "paper-prompts-v1" in listed.output
    assert "ours-robustness-v1" in listed.output


def test_cli_lists_experiments_as_json():
    res = CliRunner().invoke(app, ["bench", "experiments", "--json"])
    assert res.exit_code == 0
    listed = {e["id"]: e for e in json.loads(res.output)}
    assert listed["paper-prompts-v1"]["source"] == "llm-prompts"
    adv = {c["id"]: c for c in listed["ours-robustness-v1"]["cases"]}["adv-code"]
    assert adv["correct"].startswith("refused")


def test_cli_refuses_bad_options(tmp_path):
    runner = CliRunner()
    res = runner.invoke(app, ["bench", "run", "paper-prompts-v9", "--out", str(tmp_path)])
    assert res.exit_code == 2 and "known: paper-prompts-v1" in res.output
    res = runner.invoke(app, ["bench", "run", "paper-prompts-v1", "--approach", "clp",
                              "--out", str(tmp_path)])
    assert res.exit_code == 2 and "needs a model" in res.output
    res = runner.invoke(app, ["bench", "run", "paper-control-v1", "--approach", "exact",
                              "--out", str(tmp_path)])
    assert res.exit_code == 2 and "control experiment" in res.output


def test_paper_prompts_exact_is_100_percent(tmp_path):
    res = run_sweep(plan_jobs("paper-prompts-v1", ["exact"], execute=False), tmp_path,
                    executor="serial")
    assert res.ran == 5 and all(r["psr"] for r in res.rows), [r["problems"] for r in res.rows]
    assert all(r["calls"] == 0 and r["transcript"] is None for r in res.rows)


def test_replayed_model_approaches_on_paper_prompts(tmp_path):
    """llm+exact, CLP, HAP and MAS on the committed Gemma 3 270M transcripts of case 1 (as
    recorded: HAP 2 rounds, MAS 1): PSR 0, every recorded call made, the transcript kept beside
    the rows; a case without a recording is an error row, not a crash."""
    runner = CliRunner()
    llm = f"replay:{TRANSCRIPTS}"
    for approaches, extra in (("llm+exact,clp", []), ("hap", ["--rounds", "2"]),
                              ("mas", ["--rounds", "1"])):
        res = runner.invoke(app, ["bench", "run", "paper-prompts-v1", "--approach", approaches,
                                  "--llm", llm, "--runs", "1", "--cases", "prompt-1",
                                  "--executor", "serial", "--out", str(tmp_path), *extra])
        assert res.exit_code == 0, res.output
    rows = {r["approach"]: r for r in read_rows(tmp_path / ROWS_FILE)}
    assert sorted(rows) == ["clp", "hap", "llm+exact", "mas"]
    for approach, row in rows.items():
        recorded = read_transcript(TRANSCRIPTS / f"prompt-1_{approach.replace('+', '-')}.jsonl")
        assert row["error"] is None and not row["psr"] and not row["accepted"], row
        assert row["calls"] == len(recorded) and row["llm"] == llm
        kept = read_transcript(tmp_path / row["transcript"])
        assert [k["reply"] for k in kept] == [r["reply"] for r in recorded]
    table = (tmp_path / "results.md").read_text()
    assert "| prompt-1 | clp |" in table and "PSR 60, EXESR 60, 3.1 s" in table
    missing = run_sweep(plan_jobs("paper-prompts-v1", ["clp"], [llm], cases=["prompt-2"]),
                        tmp_path, executor="serial")
    (row,) = missing.rows
    assert not row["psr"] and row["error"], row


def test_resume_skips_recorded_rows_and_redoes_a_torn_one(tmp_path):
    jobs = plan_jobs("paper-prompts-v1", ["exact"], runs=2, execute=False)
    assert len(jobs) == 10

    class Stop(Exception):
        pass

    def stop_after_three(done, total, row):
        if done == 3:
            raise Stop

    with pytest.raises(Stop):
        run_sweep(jobs, tmp_path, executor="serial", progress=stop_after_three)
    path = tmp_path / ROWS_FILE
    assert len(read_rows(path)) == 3  # an interrupted sweep keeps every finished row
    with path.open("a") as fh:  # a row torn by a kill in mid-write
        fh.write(json.dumps({"key": jobs[3].key, "psr": True})[:25])
    again = run_sweep(jobs, tmp_path, executor="serial")
    assert (again.skipped, again.ran) == (3, 7)
    rows = read_rows(path)
    assert sorted(r["key"] for r in rows) == sorted(j.key for j in jobs)  # none lost, no dup
    assert [r["key"] for r in again.rows] == [j.key for j in jobs]
    third = run_sweep(jobs, tmp_path, executor="serial")
    assert (third.skipped, third.ran) == (10, 0)
    assert sum(1 for line in path.read_text().splitlines() if line.strip()) == 11  # + torn


def test_interrupted_pool_sweep_loses_no_finished_row(tmp_path):
    jobs = plan_jobs("ours-robustness-v1", ["exact"], execute=False)

    def stop(done, total, row):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(jobs, tmp_path, executor="pool", workers=2, progress=stop)
    first = read_rows(tmp_path / ROWS_FILE)
    assert len(first) >= 2
    rest = run_sweep(jobs, tmp_path, executor="pool", workers=2)
    assert rest.skipped == len(first) and rest.ran == len(jobs) - len(first)
    rows = rest.rows
    assert len(rows) == len(jobs) and len({r["key"] for r in rows}) == len(jobs)
    adversarial = [r for r in rows if r["case"].startswith("adv-")]
    assert adversarial and all(r["psr"] and r["refused"] for r in adversarial)
    assert not any(r["invalid_through"] for r in rows)


def test_control_faults_and_scale_rows(tmp_path):
    control = run_sweep(plan_jobs("paper-control-v1", control_duration_s=4.0), tmp_path / "c",
                        executor="serial")
    conditions = ["Normal", "F2", "F2,5", "F2,4,5"]
    assert [r["case"] for r in control.rows] == conditions + [f"{c} realistic"
                                                              for c in conditions]
    assert [r["control"]["sensing"] for r in control.rows] == ["ideal"] * 4 + ["realistic"] * 4
    assert all(r["control"]["x"] >= 0.0 for r in control.rows)
    assert "navigation" in control.rows[-1]["control"]
    faults = run_sweep(plan_jobs("ours-faults-v1", cases=["fault-paper-s2"], quick=True,
                                 seed=4), tmp_path / "f", executor="serial")
    assert not faults.crashed, faults.crashed
    (row,) = faults.rows
    assert row["psr"] and row["executed"] and row["fault"].count(":") == 1
    assert 0.0 <= row["coverage_lost"] <= 1.0
    scale = run_sweep(plan_jobs("ours-scale-v1", cases=["r2-c5"]), tmp_path / "g",
                      executor="serial")
    (row,) = scale.rows
    assert row["psr"] and not row["executed"] and row["gap_distance_pct"] == 0.0


@pytest.mark.slow
def test_ray_executor_gives_the_rows_of_the_pool(tmp_path):
    pytest.importorskip("ray")  # in the dev and cluster extras, so this runs in CI
    jobs = plan_jobs("paper-prompts-v1", ["exact"], execute=False)
    pool = run_sweep(jobs, tmp_path / "pool", executor="pool", workers=2)
    ray_rows = run_sweep(jobs, tmp_path / "ray", executor="ray", workers=1)
    assert ray_rows.ran == len(jobs) and not ray_rows.crashed
    assert _stable(ray_rows.rows) == _stable(pool.rows)


def test_live_local_model_sweep_over_http(tmp_path, llama_server_spec):
    """`bench run paper-prompts-v1` against the bundled Gemma 3 270M behind a real llama server
    on loopback (CLP and HAP, one round, 48-token replies to keep two cores quick): every call
    made over HTTP is recorded with its tokens, the short replies are judged (not crashed on),
    and a 270M model's cut plan is not counted as a success."""
    res = CliRunner().invoke(app, ["bench", "run", "paper-prompts-v1", "--approach", "clp,hap",
                                   "--llm", llama_server_spec, "--runs", "1", "--cases",
                                   "prompt-1", "--rounds", "1", "--repair", "0",
                                   "--max-tokens", "48", "--executor", "serial", "--out",
                                   str(tmp_path)])
    assert res.exit_code == 0, res.output
    rows = {r["approach"]: r for r in read_rows(tmp_path / ROWS_FILE)}
    assert sorted(rows) == ["clp", "hap"]
    for row in rows.values():
        assert row["error"] is None and row["llm"] == llama_server_spec, row
        assert row["calls"] >= 1 and not row["psr"] and not row["exesr"], row
        kept = read_transcript(tmp_path / row["transcript"])
        assert len(kept) == row["calls"] and all(k["reply"] is not None for k in kept)
