"""End to end in headless Chromium: the console page over a real uvicorn server.

One walk through the issue's story: load the page (plotly.js served by the console, nothing from
the network), plan "Inspect all fish nets" on the paper's world with the exact planner and see
two ROV paths and VALID; plan case 1 with HAP on a replayed model and give the validator's
findings back as feedback, round after round; approve the exact fallback plan; simulate a short
mission; see the figures; save a screenshot.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.slow

CASE_1 = "Inspect all five cages using ROV1 and ROV2 with intermediate docking if needed"
TIMEOUT_MS = 30_000


def _plan_trace_names(page: Any, plot_id: str) -> list[str]:
    return page.evaluate(
        "(id) => (document.getElementById(id).data || []).map(t => t.name)"
        ".filter(n => n && n.endsWith(' plan'))", plot_id)


def _save_screenshot(page: Any, folder: Path, name: str) -> Path:
    path = folder / name
    page.screenshot(path=str(path), full_page=True)
    target = os.environ.get("AQUACHAT_ARTIFACTS")
    if target:
        Path(target).mkdir(parents=True, exist_ok=True)
        shutil.copy(path, Path(target) / name)
    return path


def test_plan_review_hap_feedback_approve_simulate(browser: Any, console_url: str,
                                                    artifacts_dir: Path) -> None:
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = context.new_page()
    page.set_default_timeout(TIMEOUT_MS)
    external: list[str] = []
    errors: list[str] = []
    page.on("request", lambda r: None if r.url.startswith(console_url)
            else external.append(r.url))
    page.on("pageerror", lambda e: errors.append(str(e)))
    try:
        page.goto(console_url + "/")
        page.wait_for_function("() => typeof Plotly !== 'undefined'")
        page.wait_for_function("() => document.getElementById('world-plot').data !== undefined")
        assert page.text_content("#world-title").startswith("paper-w0")
        assert page.locator("#rov-table tbody tr").count() == 2

        # exact planner: two ROV paths and VALID
        page.fill("#instruction", "Inspect all fish nets")
        page.select_option("#approach", "exact")
        page.click("#plan-button")
        page.wait_for_function("() => document.getElementById('verdict').textContent === 'VALID'")
        assert _plan_trace_names(page, "plan-plot") == ["ROV1 plan", "ROV2 plan"]
        assert "ROV1 plan is VALID." in page.text_content("#validation")
        assert "ROV2 plan is VALID." in page.text_content("#validation")
        assert page.locator("#plan-table tbody tr").count() > 4
        assert '"ROV1"' in page.text_content("#plan-json")

        # HAP on a replayed model: round 1, the findings as feedback, round 2, feedback again
        page.fill("#instruction", CASE_1)
        page.select_option("#approach", "hap")
        hap_model = page.evaluate(
            "() => [...document.querySelectorAll('#model option')].map(o => o.value)"
            ".find(v => v.endsWith('prompt-1_hap.jsonl'))")
        assert hap_model, "the bundled HAP transcript is not offered"
        page.select_option("#model", hap_model)
        page.fill("#rounds", "2")
        page.check("#fallback")
        page.click("#plan-button")
        page.wait_for_function("() => document.getElementById('review-round').textContent"
                               ".startsWith('HAP round 1 of 2')")
        assert page.text_content("#verdict") == "NOT valid"
        assert "truncated at the token limit" in page.text_content("#validation")
        assert page.is_disabled("#approve")
        page.click("#use-findings")
        assert "truncated" in page.input_value("#feedback")
        page.click("#send-feedback")
        page.wait_for_function("() => document.getElementById('review-round').textContent"
                               ".startsWith('HAP round 2 of 2')")
        assert "not valid JSON" in page.text_content("#validation")
        page.fill("#feedback", "")
        page.click("#use-findings")
        page.click("#send-feedback")

        # the loop ends at its round limit; the exact fallback is shown; the person approves it
        page.wait_for_function("() => document.getElementById('verdict').textContent"
                               ".startsWith('VALID (FALLBACK')")
        history = page.text_content("#history")
        assert "hap round 1" in history and "hap round 2" in history
        assert "feedback sent" in history and "feedback: - Error:" in history
        page.click("#approve")
        page.wait_for_function("() => !document.getElementById('simulate').disabled")

        # a short mission, then its figures and downloads
        page.click("#simulate")
        page.wait_for_function("() => document.getElementById('run-headline').textContent"
                               ".startsWith('mission')", timeout=120_000)
        assert page.text_content("#run-headline").startswith("mission succeeded")
        page.wait_for_function("() => [...document.querySelectorAll('#figures img')]"
                               ".every(i => i.complete && i.naturalWidth > 0)")
        images = page.eval_on_selector_all("#figures img", "els => els.map(e => e.alt)")
        assert {"trajectories_3d.png", "thrust_ROV1.png", "errors_ROV2.png"} <= set(images)
        flown = page.evaluate("(document.getElementById('run-plot').data || [])"
                              ".map(t => t.name).filter(n => n.endsWith(' flown'))")
        assert flown == ["ROV1 flown", "ROV2 flown"]
        assert page.locator("#rov-metrics tbody tr").count() == 2
        with page.expect_download() as download:
            page.click("#downloads a[href='/api/download/run.zip']")
        assert download.value.suggested_filename.endswith(".zip")
        shot = _save_screenshot(page, artifacts_dir, "console-e2e.png")
        assert shot.stat().st_size > 10_000
    finally:
        context.close()
    assert external == [], f"the page fetched from beyond the console: {external}"
    assert errors == [], f"script errors on the page: {errors}"


def test_bad_upload_is_explained_and_text_is_not_markup(browser: Any, console_url: str,
                                                        tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("id: x\ncages: []\n", encoding="utf-8")
    evil = tmp_path / "evil.yaml"
    from aquachat.world.registry import builtin_scenario

    doc = builtin_scenario("paper-w0").model_dump(mode="json", exclude_none=True)
    doc["id"] = "evil-world"
    doc["title"] = "<img src=x onerror=\"window.pwned=1\">"
    doc["description"] = "<script>window.pwned=2</script>"
    import yaml

    evil.write_text(yaml.safe_dump(doc), encoding="utf-8")
    context = browser.new_context()
    page = context.new_page()
    page.set_default_timeout(TIMEOUT_MS)
    try:
        page.goto(console_url + "/")
        page.wait_for_function("() => document.getElementById('world-plot').data !== undefined")
        page.set_input_files("#scenario-file", str(bad))
        page.wait_for_selector("#error:not([hidden])")
        message = page.text_content("#error")
        assert "invalid scenario bad.yaml" in message and "cages" in message
        page.set_input_files("#scenario-file", str(evil))
        page.wait_for_function("() => document.getElementById('world-title').textContent"
                               ".startsWith('evil-world')")
        assert "<img src=x" in page.text_content("#world-title")
        assert page.text_content("#world-description") == "<script>window.pwned=2</script>"
        assert page.evaluate("window.pwned === undefined")
        assert page.locator("#world-title img").count() == 0
    finally:
        context.close()
