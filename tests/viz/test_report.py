"""The one-page mission report: content, escaping, interrupted runs."""

from __future__ import annotations

import base64
import re
from pathlib import Path

import pytest
from synthetic_runs import PNG_MAGIC, make_run  # tests/viz is on sys.path

from aquachat.viz.report import gather_report, report_html, write_report, write_report_markdown

EVIL = "<script>alert(1)</script>"
BATTERY = {
    "ROV1": {
        "rov_id": "ROV1", "start_plan_pct": 100.0, "start_physical_pct": 100.0,
        "max_abs_difference_pct": 4.5,
        "checkpoints": [
            {"index": 1, "kind": "inspect_net", "target": "cage_5", "t_s": 80.0,
             "plan_pct": 75.0, "physical_pct": 70.5, "difference_pct": -4.5, "recharged": False},
        ],
    }
}


@pytest.fixture(scope="module")
def full_report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    d = make_run(tmp_path_factory.mktemp("rep") / "run",
                 summary_extra={"battery_comparison": BATTERY, "n_replans": 1})
    p = write_report(d)
    return d, p.read_text(encoding="utf-8")


def test_report_holds_every_section(full_report: tuple[Path, str]) -> None:
    d, text = full_report
    assert (d / "report.html").is_file() and (d / "figures" / "index.json").is_file()
    assert "paper-final v1" in text
    for heading in ("Instruction", "Plan", "Validation", "Results", "Events", "Figures",
                    "Battery: plan-level vs physical"):
        assert f"<h2>{heading}</h2>" in text
    assert "Inspect all fish nets." in text
    # the plan table per ROV, with the plan-level battery after the inspection (100 - 25)
    assert "<h3>ROV1</h3>" in text and "<h3>ROV2</h3>" in text
    assert "inspect_net(&#x27;cage_5&#x27;" in text and "75.0 %" in text
    # the plan covers only 2 of the 5 cages: re-validation against the instruction says so
    assert "NOT valid" in text and "re-validated" in text
    # metrics and events
    assert "docking_station_2" in text and "97 %" in text and "0.040" in text
    assert 'class="hl"' in text and "fault_injected" in text and "fault_detected" in text
    assert "[3 points]" in text  # path waypoints are summarised, not dumped
    assert "70.5" in text and "-4.5" in text


def test_figures_are_embedded_as_png(full_report: tuple[Path, str]) -> None:
    _, text = full_report
    imgs = re.findall(r'<img src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)
    assert len(imgs) == 6  # trajectories, thrust x2, errors x2, rrt
    assert all(base64.b64decode(b)[:8] == PNG_MAGIC for b in imgs)
    assert 'href="figures/trajectories_3d.html"' in text
    assert "<script" not in text  # the page runs no script at all


def test_malicious_instruction_is_escaped(tmp_path: Path) -> None:
    d = make_run(tmp_path / "evil", n=40, instruction=EVIL, path_events=False)
    text = report_html(gather_report(d), embed_images=False)
    assert EVIL not in text and "<script" not in text
    assert html_escaped(EVIL) in text
    md = write_report_markdown(d, make_figures=False).read_text(encoding="utf-8")
    assert EVIL not in md and "&lt;script&gt;" in md


def html_escaped(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def test_interrupted_run_says_what_is_missing(tmp_path: Path) -> None:
    d = make_run(tmp_path / "cut", n=60, complete=False, path_events=False,
                 rovs_with_data=("ROV1",))
    text = write_report(d).read_text(encoding="utf-8")
    assert "Missing or incomplete" in text
    assert "incomplete" in text and "KeyboardInterrupt" in text
    assert "no time series for ROV2" in text
    assert "path_planned" in text and "rrt.png not drawn" in text
    assert "– (no final summary)" in text
    assert (d / "figures" / "thrust_ROV1.png").is_file()
    # a run with no summary.json at all still gives a page
    (d / "summary.json").unlink()
    text2 = write_report(d).read_text(encoding="utf-8")
    assert "summary.json is missing" in text2 and "no summary.json: no results" in text2


def test_markdown_report(full_report: tuple[Path, str]) -> None:
    d, _ = full_report
    md = write_report_markdown(d).read_text(encoding="utf-8")
    assert md.startswith("# Mission report: paper-final v1")
    assert "(figures/thrust_ROV2.png)" in md and "| 1 | inspect_net(" in md


def test_not_a_run_folder(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="scenario.yaml"):
        write_report(tmp_path)
    assert not (tmp_path / "figures").exists()
