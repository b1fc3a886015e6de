"""The console's JSON API through FastAPI's TestClient: every malformed or misplaced request is a
4xx naming the reason, a genuine bug a clean 500, and the plan -> approve -> simulate story works
without a browser."""

from __future__ import annotations

import io
import json
import os
import time
import zipfile
from pathlib import Path
from typing import Any

import pytest

try:
    from fastapi.testclient import TestClient
except ImportError:  # CI installs the web extra: there, a missing FastAPI is a failure
    if os.environ.get("CI"):
        raise
    pytest.skip("fastapi is not installed (pip install 'aquachat[web]')",
                allow_module_level=True)

from aquachat import api
from aquachat.web.app import MAX_BODY_BYTES, create_app, plotly_js_path
from aquachat.web.requests import MAX_UPLOAD_CHARS
from aquachat.web.session import ConsoleSession, ConsoleSettings
from aquachat.web.views import report_view
from aquachat.world.io import dump_scenario
from aquachat.world.registry import builtin_scenario

HOST = "testserver"


@pytest.fixture
def client(tmp_path: Path) -> TestClient:
    app = create_app(ConsoleSettings(work_dir=tmp_path / "runs"), allowed_hosts=(HOST,))
    return TestClient(app, raise_server_exceptions=False)


def _wait(client: TestClient, done: Any, timeout_s: float = 60.0) -> dict[str, Any]:
    deadline = time.monotonic() + timeout_s
    while True:
        state = client.get("/api/session").json()
        if done(state):
            return state
        if time.monotonic() > deadline:
            pytest.fail(f"timed out; last state: plan_job={state['plan_job']} "
                        f"sim_job={state['sim_job']}")
        time.sleep(0.1)


def _plan(client: TestClient, **body: Any) -> dict[str, Any]:
    response = client.post("/api/plan", json=body)
    assert response.status_code == 202, response.text
    return _wait(client, lambda s: s["plan_job"]["state"] not in ("running",))


# -------------------------------------------------------------------------- the page itself
def test_page_scripts_come_from_the_console_and_plotly_from_the_plotly_package(
        client: TestClient) -> None:
    page = client.get("/")
    assert page.status_code == 200
    assert "http://" not in page.text and "https://" not in page.text
    assert '<script src="/vendor/plotly.min.js"' in page.text
    csp = page.headers["content-security-policy"]
    assert "script-src 'self'" in csp and "frame-ancestors 'none'" in csp
    assert page.headers["x-content-type-options"] == "nosniff"
    js = client.get("/vendor/plotly.min.js")
    assert js.status_code == 200 and js.content == plotly_js_path().read_bytes()
    assert client.get("/static/console.js").status_code == 200
    assert client.get("/static/console.css").status_code == 200


def test_the_page_script_never_writes_html() -> None:
    from aquachat.web.app import STATIC_DIR

    script = (STATIC_DIR / "console.js").read_text(encoding="utf-8")
    for sink in ("innerHTML", "outerHTML", "insertAdjacentHTML", "document.write", "eval(",
                 "new Function"):
        assert sink not in script, sink


def test_options_offer_the_approaches_and_the_bundled_transcripts(client: TestClient) -> None:
    options = client.get("/api/options").json()
    assert options["approaches"] == ["exact", "llm+exact", "clp", "hap", "mas"]
    assert any(m["spec"].endswith("prompt-1_hap.jsonl") for m in options["models"])
    assert "paper-w0" in [s["id"] for s in options["scenarios"]]


# ------------------------------------------------------------------------- malformed requests
@pytest.mark.parametrize(("body", "field"), [
    ({}, "instruction"),
    ({"instruction": 5}, "instruction"),
    ({"instruction": ""}, "instruction"),
    ({"instruction": "x" * 2001}, "instruction"),
    ({"instruction": "Inspect all fish nets", "approach": "magic"}, "approach"),
    ({"instruction": "Inspect all fish nets", "rounds": 0}, "rounds"),
    ({"instruction": "Inspect all fish nets", "surprise": 1}, "surprise"),
])
def test_a_malformed_plan_request_is_422_naming_the_field(client: TestClient, body: Any,
                                                          field: str) -> None:
    response = client.post("/api/plan", json=body)
    assert response.status_code == 422
    data = response.json()
    assert data["error"].startswith("malformed request:")
    assert field in [f["field"] for f in data["fields"]]
    assert "Traceback" not in response.text


@pytest.mark.parametrize(("path", "body"), [
    ("/api/decision", {"action": "maybe"}),
    ("/api/decision", {"action": "revise", "feedback": 3}),
    ("/api/simulate", {"seed": -1}),
    ("/api/simulate", {"faults": "ROV1:T2@10s"}),
    ("/api/scenario", {"name": "paper-w0"}),
    ("/api/scenario/upload", {"filename": "w.yaml"}),
])
def test_other_malformed_bodies_are_422(client: TestClient, path: str, body: Any) -> None:
    response = client.post(path, json=body)
    assert response.status_code == 422, response.text
    assert response.json()["error"].startswith("malformed request:")


def test_broken_json_wrong_type_and_oversized_bodies_are_refused_with_a_reason(
        client: TestClient) -> None:
    broken = client.post("/api/plan", content=b'{"instruction": ',
                         headers={"content-type": "application/json"})
    assert broken.status_code == 422 and "not valid JSON" in broken.json()["error"]
    form = client.post("/api/plan", content=b"instruction=x",
                       headers={"content-type": "application/x-www-form-urlencoded"})
    assert form.status_code == 415 and "send JSON" in form.json()["error"]
    huge = client.post("/api/scenario/upload", content=b"x" * (MAX_BODY_BYTES + 1),
                       headers={"content-type": "application/json"})
    assert huge.status_code == 413 and "over the limit" in huge.json()["error"]
    too_long = client.post("/api/scenario/upload",
                           json={"filename": "w.yaml", "text": "#" * (MAX_UPLOAD_CHARS + 1)})
    assert too_long.status_code == 422 and "text" in too_long.json()["error"]


def test_cross_origin_and_foreign_host_requests_are_refused(client: TestClient) -> None:
    cross = client.post("/api/plan", json={"instruction": "Inspect all fish nets"},
                        headers={"origin": "http://evil.example"})
    assert cross.status_code == 403 and "cross-origin" in cross.json()["error"]
    site = client.post("/api/plan", json={"instruction": "Inspect all fish nets"},
                       headers={"sec-fetch-site": "cross-site"})
    assert site.status_code == 403
    rebound = client.get("/api/options", headers={"host": "attacker.example:8765"})
    assert rebound.status_code == 421 and "not served here" in rebound.json()["error"]


def test_unknown_paths_and_bad_figure_names_are_4xx(client: TestClient) -> None:
    assert client.get("/nope").status_code == 404
    assert client.get("/nope").json() == {"error": "Not Found"}
    assert client.get("/api/figures/..%2F..%2Fetc%2Fpasswd").status_code == 404
    assert client.get("/api/figures/summary.json").status_code == 409  # no run yet
    assert client.get("/api/download/run.zip").status_code == 409
    assert client.get("/api/download/plan.json").status_code == 409


def test_actions_out_of_turn_are_409_with_the_reason(client: TestClient) -> None:
    approve = client.post("/api/decision", json={"action": "approve"})
    assert approve.status_code == 409 and "no plan to approve" in approve.json()["error"]
    run = client.post("/api/simulate", json={})
    assert run.status_code == 409 and "approve a valid plan first" in run.json()["error"]
    stop = client.post("/api/stop", json={})
    assert stop.status_code == 409


def test_an_unoffered_model_spec_is_400(client: TestClient) -> None:
    response = client.post("/api/plan", json={"instruction": "Inspect all fish nets",
                                              "approach": "clp", "llm": "replay:/etc/passwd"})
    assert response.status_code == 400
    assert "not a model this console offers" in response.json()["error"]
    missing = client.post("/api/plan", json={"instruction": "Inspect all fish nets",
                                             "approach": "hap"})
    assert missing.status_code == 400 and "needs a model" in missing.json()["error"]


def test_a_genuine_bug_is_a_clean_500(client: TestClient, monkeypatch: pytest.MonkeyPatch,
                                      caplog: pytest.LogCaptureFixture) -> None:
    def broken(self: ConsoleSession) -> dict[str, Any]:
        raise ZeroDivisionError("secret detail")

    monkeypatch.setattr(ConsoleSession, "snapshot", broken)
    response = client.get("/api/session")
    assert response.status_code == 500
    assert response.json() == {"error": "internal error; the console's log has the details"}
    assert "secret detail" not in response.text and "Traceback" not in response.text
    assert any("internal error on GET /api/session" in r.message for r in caplog.records)


# --------------------------------------------------------------------------------- uploads
@pytest.mark.parametrize(("name", "text", "expected"), [
    ("w.yaml", "id: x\ncages: []\n", "cages"),
    ("w.yaml", "id: [unclosed\n", "not valid YAML"),
    ("w.yaml", "a: !!python/object:os.system {}\n", "not valid YAML"),
    ("w.json", '{"id": "x",', "not valid JSON"),
    ("w.json", '{"id": "x", "id": "y"}', "not valid JSON"),
    ("w.yaml", "   \n", "empty"),
    ("w.yaml", "- 1\n- 2\n", "expected a mapping"),
])
def test_a_bad_upload_gets_the_readers_message(client: TestClient, name: str, text: str,
                                               expected: str) -> None:
    response = client.post("/api/scenario/upload", json={"filename": name, "text": text})
    assert response.status_code == 400, response.text
    message = response.json()["error"]
    assert f"invalid scenario {name}" in message and expected in message


def test_an_upload_in_yaml_or_json_becomes_the_world(client: TestClient) -> None:
    world = builtin_scenario("paper-s4")
    for name, fmt in (("s4.yaml", "yaml"), ("s4.json", "json")):
        response = client.post("/api/scenario/upload",
                               json={"filename": name, "text": dump_scenario(world, fmt)})
        assert response.status_code == 200, response.text
        state = response.json()
        assert state["scenario"]["id"] == "paper-s4"
        assert state["scenario"]["source"] == f"uploaded {name}"
        rov1 = state["scenario"]["rovs"][0]
        assert rov1["failed_thrusters"] == [2, 4, 5] and rov1["health"][1] == 0.0
    unknown = client.post("/api/scenario", json={"id": "paper-w99"})
    assert unknown.status_code == 400 and "unknown id" in unknown.json()["error"]


# ---------------------------------------------------------------------------------- stories
def test_exact_plan_is_shown_with_two_paths_findings_and_the_paper_json(
        client: TestClient) -> None:
    state = _plan(client, instruction="Inspect all fish nets")
    proposal = state["proposal"]
    assert state["plan_job"]["state"] == "done" and proposal["valid"]
    assert [t["name"] for t in proposal["traces"] if t["name"].endswith(" plan")] == \
        ["ROV1 plan", "ROV2 plan"]
    assert proposal["report"]["text"].splitlines()[0] == "Evaluating ROV1..."
    assert "ROV2 plan is VALID." in proposal["report"]["text"]
    assert set(proposal["plan_json"]) == {"ROV1", "ROV2"}
    assert proposal["rows"][0]["rov"] == "ROV1" and proposal["rows"][0]["index"] == 0
    assert proposal["exact"]["optimal"] is True
    assert proposal["exact"]["objective"] == "makespan"  # the planner's default
    assert proposal["exact"]["optimal_at"] == {"standoff_m": 3.0}
    doc = client.get("/api/download/plan.json")
    assert doc.status_code == 200 and json.loads(doc.content) == proposal["plan_json"]
    hap_feedback = client.post("/api/decision", json={"action": "revise", "feedback": "x"})
    assert hap_feedback.status_code == 409 and "HAP" in hap_feedback.json()["error"]


def test_a_refused_instruction_is_shown_as_the_planning_error(client: TestClient) -> None:
    state = _plan(client, instruction="Inspect cage 9")
    assert state["plan_job"]["state"] == "failed"
    assert state["plan_job"]["error"].startswith("instruction refused:")
    assert state["history"][-1]["kind"] == "error"


def test_findings_point_at_their_rov_and_action() -> None:
    world = builtin_scenario("paper-s1")
    doc = api.plan("Inspect all fish nets", world).plan.to_paper_json()
    doc["ROV1"]["Plan"] = doc["ROV1"]["Plan"][:-1]     # ROV1 no longer docks at the end
    report = report_view(api.validate(doc, world))
    flagged = [f for b in report["blocks"] for f in b["findings"] if f["severity"] == "error"]
    assert flagged and all(f["rov"] == "ROV1" for f in flagged)
    assert any(f["action_index"] is not None or f["rule"] for f in flagged)
    assert all(f["line"].startswith("Error: ") for f in flagged)
    assert report["blocks"][0]["verdict"] == "ROV1 plan is NOT valid!"


def test_hap_loop_takes_feedback_and_keeps_its_history(client: TestClient) -> None:
    hap = next(m["spec"] for m in client.get("/api/options").json()["models"]
               if m["spec"].endswith("prompt-1_hap.jsonl"))
    instruction = ("Inspect all five cages using ROV1 and ROV2 with intermediate docking if "
                   "needed")
    assert client.post("/api/plan", json={"instruction": instruction, "approach": "hap",
                                          "llm": hap, "rounds": 2}).status_code == 202
    state = _wait(client, lambda s: s["review"] is not None)
    assert state["review"]["round"] == 1 and not state["review"]["valid"]
    refused = client.post("/api/decision", json={"action": "approve"})
    assert refused.status_code == 409 and "validator rejects" in refused.json()["error"]
    empty = client.post("/api/decision", json={"action": "revise", "feedback": "  "})
    assert empty.status_code == 409 and "feedback is empty" in empty.json()["error"]
    busy = client.post("/api/plan", json={"instruction": "Inspect all fish nets"})
    assert busy.status_code == 409
    feedback = state["review"]["findings_feedback"]
    assert client.post("/api/decision", json={"action": "revise", "feedback": feedback}
                       ).status_code == 200
    state = _wait(client, lambda s: s["review"] is not None and s["review"]["round"] == 2)
    assert client.post("/api/decision", json={"action": "stop"}).status_code == 200
    state = _wait(client, lambda s: s["plan_job"]["state"] == "done")
    assert not state["proposal"]["valid"] and not state["approved"]
    assert any("the operator stopped in round 2" in n for n in state["proposal"]["notes"])
    rounds = [h for h in state["history"] if h["kind"] == "proposal" and h["hap_round"]]
    assert [(h["hap_round"], h["decision"]) for h in rounds] == \
        [(1, "feedback sent"), (2, "stopped")]
    assert rounds[0]["feedback"] == feedback.strip()


def test_approve_then_simulate_a_short_mission_with_a_fault(client: TestClient) -> None:
    _plan(client, instruction="Inspect all fish nets")
    approved = client.post("/api/decision", json={"action": "approve"})
    assert approved.status_code == 200 and approved.json()["approved"]
    refused = client.post("/api/simulate", json={"faults": ["ROV7:T1@10s"]})
    assert refused.status_code == 400 and refused.json()["error"].startswith("faults:")
    started = client.post("/api/simulate", json={"faults": ["ROV2:T4@60s:0.5"], "seed": 2})
    assert started.status_code == 202
    state = _wait(client, lambda s: s["sim_job"]["state"] in ("done", "failed"), 240.0)
    assert state["sim_job"]["state"] == "done", state["sim_job"]["error"]
    run = state["run"]
    assert run["success"] and run["faults"]
    assert {"thrust_ROV1.png", "errors_ROV1.png", "trajectories_3d.png"} <= set(run["images"])
    figure = client.get("/api/figures/thrust_ROV2.png")
    assert figure.status_code == 200 and figure.content[:4] == b"\x89PNG"
    page = client.get("/api/figures/trajectories_3d.html?download=true")
    assert page.status_code == 200 and "attachment" in page.headers["content-disposition"]
    archive = client.get("/api/download/run.zip")
    assert archive.status_code == 200 and archive.content[:2] == b"PK"
    names = zipfile.ZipFile(io.BytesIO(archive.content)).namelist()
    assert any(n.endswith("summary.json") for n in names)
    assert any(n.endswith("config.yaml") for n in names)


def _scripted_hap_transcript(path: Path, instruction: str) -> Path:
    """A one-call transcript of a scripted model (not a recording of a real one) that answers
    the paper's prompt with the exact planner's plan, to walk HAP's approval path."""
    from aquachat.llm.client import Completion
    from aquachat.llm.prompt import build_planner_prompt
    from aquachat.llm.transcript import append_record, exchange_dict

    world = builtin_scenario("paper-w0")
    reply = json.dumps(api.plan(instruction, world).plan.to_paper_json())
    append_record(path, exchange_dict(
        build_planner_prompt(world, instruction),
        Completion(text=reply, model="scripted", finish_reason="stop", output_mode="schema"),
        spec="scripted", schema_name="inspection_plan"))
    return path


def test_hap_approval_of_a_valid_round_approves_the_plan(tmp_path: Path) -> None:
    from aquachat.web.session import ModelChoice

    instruction = "Inspect all fish nets"
    transcript = _scripted_hap_transcript(tmp_path / "scripted.jsonl", instruction)
    spec = f"replay:{transcript}"
    settings = ConsoleSettings(work_dir=tmp_path / "runs",
                               models=(ModelChoice(spec, "scripted"),))
    client = TestClient(create_app(settings, allowed_hosts=(HOST,)),
                        raise_server_exceptions=False)
    assert client.post("/api/plan", json={"instruction": instruction, "approach": "hap",
                                          "llm": spec, "rounds": 2}).status_code == 202
    state = _wait(client, lambda s: s["review"] is not None)
    assert state["review"]["valid"] and not state["approved"]
    assert [t["name"] for t in state["review"]["traces"] if t["name"].endswith(" plan")] == \
        ["ROV1 plan", "ROV2 plan"]
    assert client.post("/api/decision", json={"action": "approve"}).status_code == 200
    state = _wait(client, lambda s: s["plan_job"]["state"] == "done")
    assert state["approved"] and state["proposal"]["valid"] and not state["proposal"]["fallback"]
    assert "the operator approved the plan of round 1" in state["proposal"]["notes"]
    assert [h["decision"] for h in state["history"] if h["kind"] == "proposal"] == \
        ["approved", "approved in the HAP loop"]
