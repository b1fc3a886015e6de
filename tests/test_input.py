"""Bounded, strict input (issue 10, items 3 and 4): every failure of the issue, as written, now
refused fast with one message; one accepted and one refused case at each limit
(:mod:`aquachat._input`); safe printing of any text a plan, a scenario or a model holds."""

from __future__ import annotations

import json
import os
import threading
import time
import tracemalloc
from pathlib import Path

import pytest
from typer.testing import CliRunner

import aquachat
from aquachat import _input
from aquachat._input import (
    DEFAULT_MAX_INPUT_BYTES,
    MAX_INPUT_ENV,
    MAX_NESTING_DEPTH,
    MAX_YAML_ALIAS_NODES,
    MAX_YAML_ALIASES,
    MIB,
    InputRejected,
    input_size_limit,
    load_json_strict,
    load_yaml_strict,
    max_input_bytes,
    read_text_bounded,
    safe_text,
)
from aquachat.api import InputError
from aquachat.cli import app
from aquachat.llm.transcript import TranscriptError, read_transcript
from aquachat.mission.config import ConfigError, load_run_config
from aquachat.world import ScenarioError, builtin_scenario, dump_scenario, load_scenario_file

runner = CliRunner()

BILLION_LAUGHS = "\n".join(
    ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    + [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, 9)]
    + ["id: *a8", ""]
)
"""The YAML alias bomb: 9 levels of 9 aliases, 387 million strings once expanded."""

W0_YAML = dump_scenario(builtin_scenario("paper-w0"))


@pytest.fixture(autouse=True)
def _default_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(MAX_INPUT_ENV, raising=False)


def _w0_plan() -> dict:
    res = runner.invoke(app, ["plan", "Inspect all fish nets", "--json"])
    assert res.exit_code == 0, res.stderr
    return json.loads(res.stdout)


@pytest.fixture(scope="module")
def w0_plan() -> dict:
    return _w0_plan()


def _timed(fn, *args, **kwargs) -> tuple[object, float, int]:
    """(result or exception, wall seconds, tracemalloc peak bytes)."""
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        out: object = fn(*args, **kwargs)
    except Exception as exc:  # the caller checks which
        out = exc
    elapsed = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return out, elapsed, peak


# ------------------------------------------------------------------- the issue, as written
def test_yaml_alias_bomb_dies_in_milliseconds_and_kilobytes(tmp_path: Path) -> None:
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(BILLION_LAUGHS)
    err, elapsed, peak = _timed(load_scenario_file, bomb)
    assert isinstance(err, ScenarioError), err
    assert "aliases expand to more than" in str(err) and "line" in str(err)
    assert elapsed < 1.0 and peak < 5 * MIB, (elapsed, peak)  # was 62-89 s and 5.6 GB
    t0 = time.perf_counter()
    res = runner.invoke(app, ["plan", "Inspect all fish nets", "--scenario", str(bomb)])
    assert res.exit_code == 2 and "aliases" in res.stderr and res.stdout == ""
    assert time.perf_counter() - t0 < 5.0


def test_50_mb_scenario_is_refused_by_size_before_reading(tmp_path: Path) -> None:
    big = tmp_path / "big.yaml"
    with big.open("w") as fh:
        fh.write(W0_YAML)
        pad = "# padding\n" * 100_000
        while fh.tell() < 50 * MIB:
            fh.write(pad)
    err, elapsed, peak = _timed(load_scenario_file, big)
    assert isinstance(err, ScenarioError)
    text = str(err)
    assert "size 5" in text and "over the input size limit of 4,194,304 bytes" in text
    assert "--max-input-mb" in text and MAX_INPUT_ENV in text
    assert elapsed < 0.5 and peak < MIB, (elapsed, peak)  # nothing of it was read
    res = runner.invoke(app, ["plan", "Inspect all fish nets", "--scenario", str(big)])
    assert res.exit_code == 2 and "over the input size limit" in res.stderr


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_devices_are_refused_as_files(device: str) -> None:
    if not os.path.exists(device):
        pytest.skip(f"no {device} here")
    err, elapsed, peak = _timed(load_scenario_file, device)
    assert isinstance(err, ScenarioError) and "character device" in str(err)
    assert elapsed < 0.5 and peak < MIB
    for args in (["plan", "Inspect all fish nets", "--scenario", device],
                 ["validate", device],
                 ["simulate", device, "--out", "/nonexistent/never-written"]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, (args, res.output)
        assert "not a regular file" in res.stderr and "Traceback" not in res.output
    with pytest.raises(ConfigError, match="not a regular file"):
        load_run_config(device)
    with pytest.raises(TranscriptError, match="not a regular file"):
        read_transcript(device)


def test_fifo_and_folder_are_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "plan.fifo"
    os.mkfifo(fifo)
    found: list[BaseException] = []

    def read() -> None:
        try:
            read_text_bounded(fifo, what="plan file")
        except InputRejected as exc:
            found.append(exc)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    reader.join(timeout=5.0)
    assert not reader.is_alive(), "reading a FIFO blocked"
    assert found and "pipe (FIFO)" in str(found[0])
    with pytest.raises(InputRejected, match="a folder, not a regular file"):
        read_text_bounded(tmp_path, what="scenario file")
    res = runner.invoke(app, ["validate", str(tmp_path)])
    assert res.exit_code == 2 and "folder" in res.stderr


def test_deeply_nested_json_is_refused_without_recursion_error(tmp_path: Path) -> None:
    deep = "[" * 100_000
    err, elapsed, _ = _timed(load_json_strict, deep, source="deep.json")
    assert isinstance(err, InputRejected) and "nesting deeper than 64" in str(err)
    assert elapsed < 0.5
    for name in ("plan.json", "world.json"):
        (tmp_path / name).write_text(deep)
    res = runner.invoke(app, ["validate", str(tmp_path / "plan.json")])
    assert res.exit_code == 2 and "nesting deeper than 64 levels" in res.stderr
    assert "RecursionError" not in res.output
    res = runner.invoke(app, ["plan", "Inspect all fish nets", "--scenario",
                              str(tmp_path / "world.json")])
    assert res.exit_code == 2 and "nesting deeper" in res.stderr
    (tmp_path / "deep.yaml").write_text("[" * 100_000)
    with pytest.raises(ScenarioError, match="nesting"):
        load_scenario_file(tmp_path / "deep.yaml")


def test_invalid_plan_followed_by_a_longer_valid_one_exits_2(tmp_path: Path,
                                                              w0_plan: dict) -> None:
    invalid = json.loads(json.dumps(w0_plan))
    invalid["ROV1"]["Plan"] = invalid["ROV1"]["Plan"][:-1]  # no docking at the end
    p = tmp_path / "two.json"
    p.write_text(json.dumps(invalid) + "\n\n" + json.dumps(w0_plan, indent=4) + "\n")
    res = runner.invoke(app, ["validate", str(p)])
    assert res.exit_code == 2, res.output
    assert res.stderr.count("error:") == 1 and res.stdout == ""
    assert "text after the JSON document (line 3, column 1)" in res.stderr
    with pytest.raises(InputError, match="exactly one JSON document"):
        aquachat.validate(p, "paper-w0")


def test_plan_with_trailing_text_exits_2(tmp_path: Path, w0_plan: dict) -> None:
    p = tmp_path / "plan.json"
    p.write_text(json.dumps(w0_plan, indent=2) + "\nThat is the plan. Fly it.\n")
    for args in (["validate", str(p)], ["simulate", str(p), "--out", str(tmp_path / "run")]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, res.output
        assert "text after the JSON document" in res.stderr and res.stderr.count("error:") == 1
    assert not (tmp_path / "run").exists()
    fenced = tmp_path / "fenced.json"
    fenced.write_text("```json\n" + json.dumps(w0_plan) + "\n```\n")
    res = runner.invoke(app, ["validate", str(fenced)])
    assert res.exit_code == 2 and "plan file" in res.stderr  # no extraction from a fence


@pytest.mark.parametrize("content", ["hello", "", "[1, 2]", '"ROV1"', "null",
                                     '{"ROV1": {"Plan": []}} {"ROV2": {}}', "{'ROV1': {}}"])
def test_unreadable_plan_file_exits_2_with_one_message(tmp_path: Path, content: str) -> None:
    p = tmp_path / "plan.json"
    p.write_text(content)
    res = runner.invoke(app, ["validate", str(p)])
    assert res.exit_code == 2, res.output
    assert res.stdout == "" and res.stderr.count("error:") == 1
    assert f"plan file {p}" in res.stderr
    assert "missing" not in res.stderr and "NOT valid" not in res.stderr  # no cascade


def test_readable_plan_with_broken_content_is_invalid_not_unreadable(tmp_path: Path) -> None:
    p = tmp_path / "plan.json"
    p.write_text('{"ROV1": {"Plan": ["fly_to(cage_1)"]}, "ROV2": {"Plan": []}}')
    res = runner.invoke(app, ["validate", str(p)])
    assert res.exit_code == 1 and "NOT valid" in res.stdout


def test_lone_surrogate_target_is_printed_safely(tmp_path: Path, w0_plan: dict) -> None:
    doc = json.loads(json.dumps(w0_plan))
    doc["ROV1"]["Plan"][0] = "move_to('\\ud800cage\\u202e\\u001b[2J', {'x': 0, 'y': 0, 'z': 0})"
    p = tmp_path / "plan.json"
    p.write_text(json.dumps(doc))  # JSON escapes: the file is ASCII
    res = runner.invoke(app, ["validate", str(p)])
    assert res.exit_code == 1, res.output
    assert "\\ud800cage" in res.stdout and "\x1b[2J" not in res.stdout
    assert "\u202e" not in res.stdout
    res = runner.invoke(app, ["validate", str(p), "--json"])
    assert res.exit_code == 1 and json.loads(res.stdout)["valid"] is False
    res = runner.invoke(app, ["simulate", str(p), "--out", str(tmp_path / "run")])
    assert res.exit_code == 2 and "\\ud800" in res.stderr
    res.stderr.encode("utf-8")


def test_duplicate_keys_are_refused_with_the_path_and_both_lines(tmp_path: Path) -> None:
    yml = tmp_path / "w.yaml"
    yml.write_text(W0_YAML.replace("  battery: 40.0\n", "  battery: 40.0\n  battery: 100.0\n"))
    assert "battery: 100.0\n  battery: 100.0" not in yml.read_text()
    with pytest.raises(ScenarioError) as info:
        load_scenario_file(yml)
    lines = yml.read_text().splitlines()
    first = next(k for k, line in enumerate(lines, 1) if line.strip() == "battery: 40.0")
    assert f"rovs[0].battery: duplicate key 'battery' (lines {first} and {first + 1})" in str(
        info.value)
    js = tmp_path / "w.json"
    js.write_text('{"id": "w", "rovs": [{"id": "ROV1", "battery": 40, "battery": 100}]}')
    with pytest.raises(ScenarioError, match=r"rovs\[0\]\.battery: duplicate key 'battery'"):
        load_scenario_file(js)
    res = runner.invoke(app, ["scenario", "show", str(js)])
    assert res.exit_code == 2 and "duplicate key 'battery'" in res.stderr
    plan = tmp_path / "plan.json"
    plan.write_text('{"ROV1": {"Plan": [], "BatteryStatus": "40%", "BatteryStatus": "9%"}}')
    res = runner.invoke(app, ["validate", str(plan)])
    assert res.exit_code == 2 and "ROV1.BatteryStatus: duplicate key" in res.stderr


def _padded_json_scenario(path: Path, size: int) -> Path:
    text = json.dumps(builtin_scenario("paper-w0").model_dump(mode="json", exclude_none=True))
    path.write_text(text[:-1] + " " * (size - len(text)) + "}")
    assert path.stat().st_size == size
    return path


def test_max_input_mb_raises_the_limit(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                       w0_plan: dict) -> None:
    world = _padded_json_scenario(tmp_path / "w.json", 5 * MIB)
    res = runner.invoke(app, ["scenario", "show", str(world)])
    assert res.exit_code == 2 and "5,242,880 bytes" in res.stderr and "4 MiB" in res.stderr
    res = runner.invoke(app, ["scenario", "show", str(world), "--max-input-mb", "6"])
    assert res.exit_code == 0 and "paper-w0" in res.stdout
    res = runner.invoke(app, ["plan", "Inspect all fish nets", "-s", str(world),
                              "--max-input-mb", "5", "--json"])
    assert res.exit_code == 0, res.stderr  # exactly at the limit
    res = runner.invoke(app, ["scenario", "show", str(world)])
    assert res.exit_code == 2  # the option held only for its command
    plan = tmp_path / "plan.json"
    text = json.dumps(w0_plan)
    plan.write_text(text[:-1] + " " * (5 * MIB - len(text)) + "}")
    assert runner.invoke(app, ["validate", str(plan)]).exit_code == 2
    assert runner.invoke(app, ["validate", str(plan), "--max-input-mb", "5.5"]).exit_code == 0
    res = runner.invoke(app, ["validate", str(plan), "--max-input-mb", "0"])
    assert res.exit_code == 2 and "--max-input-mb" in res.stderr
    monkeypatch.setenv(MAX_INPUT_ENV, "6")
    assert runner.invoke(app, ["scenario", "show", str(world)]).exit_code == 0
    assert runner.invoke(app, ["validate", str(plan)]).exit_code == 0
    res = runner.invoke(app, ["validate", str(plan), "--max-input-mb", "1"])
    assert res.exit_code == 2  # the option wins over the environment
    monkeypatch.setenv(MAX_INPUT_ENV, "lots")
    res = runner.invoke(app, ["scenario", "show", str(world)])
    assert res.exit_code == 2 and f"{MAX_INPUT_ENV}: value 'lots'" in res.stderr


def test_every_file_reading_command_has_the_option() -> None:
    for args in (["plan"], ["validate"], ["simulate"], ["mission"], ["rerun"], ["prompt"],
                 ["scenario", "show"], ["scenario", "capability"]):
        res = runner.invoke(app, [*args, "--help"])
        assert res.exit_code == 0 and "--max-input-mb" in res.stdout, args


def test_config_and_run_folder_and_transcript_are_read_strictly(tmp_path: Path) -> None:
    bomb = tmp_path / "config.yaml"
    bomb.write_text("mission:\n  rrt: {step_size: 5.0}\n" + BILLION_LAUGHS)
    err, elapsed, _ = _timed(load_run_config, bomb)
    assert isinstance(err, ConfigError) and "aliases" in str(err) and elapsed < 1.0
    res = runner.invoke(app, ["simulate", str(tmp_path / "none.json"), "--config", str(bomb)])
    assert res.exit_code == 2 and "aliases" in res.stderr
    dup = tmp_path / "dup.yaml"
    dup.write_text("seed: 1\nseed: 2\n")
    with pytest.raises(ConfigError, match="seed: duplicate key 'seed' .lines 1 and 2."):
        load_run_config(dup)
    run = tmp_path / "run"
    run.mkdir()
    (run / "scenario.yaml").write_text(W0_YAML)
    (run / "plan.json").write_text("[" * 100_000)
    (run / "config.yaml").write_text("seed: 0\n")
    res = runner.invoke(app, ["rerun", str(run), "--out", str(tmp_path / "again")])
    assert res.exit_code == 2 and "nesting deeper than 64" in res.stderr
    (run / "plan.json").write_text('{"ROV1": {"Plan": []}}')
    (run / "summary.json").write_text('{"complete": true} trailing')
    res = runner.invoke(app, ["rerun", str(run), "--out", str(tmp_path / "again")])
    assert res.exit_code == 2 and "text after the JSON document" in res.stderr
    transcript = tmp_path / "t.jsonl"
    transcript.write_text('{"messages": [], "schema_name": null, "reply": "", "reply": "x"}\n')
    with pytest.raises(TranscriptError, match="line 1 is not JSON: reply: duplicate key"):
        read_transcript(transcript)


# -------------------------------------------------------------------------- file limits
def test_size_limit_accepts_exactly_max_bytes_and_refuses_one_more(tmp_path: Path) -> None:
    p = tmp_path / "f.txt"
    p.write_bytes(b"x" * 1000)
    assert read_text_bounded(p, what="file", max_bytes=1000) == "x" * 1000
    with pytest.raises(InputRejected, match="size 1,000 bytes is over the input size limit of "
                       "999 bytes"):
        read_text_bounded(p, what="file", max_bytes=999)
    big = tmp_path / "big.txt"
    big.write_bytes(b"y" * DEFAULT_MAX_INPUT_BYTES)
    assert len(read_text_bounded(big, what="file")) == DEFAULT_MAX_INPUT_BYTES
    big.write_bytes(b"y" * (DEFAULT_MAX_INPUT_BYTES + 1))
    with pytest.raises(InputRejected, match="4,194,305 bytes"):
        read_text_bounded(big, what="file")


def test_limit_order_argument_context_environment_default(
        monkeypatch: pytest.MonkeyPatch) -> None:
    assert max_input_bytes() == DEFAULT_MAX_INPUT_BYTES == 4 * MIB
    monkeypatch.setenv(MAX_INPUT_ENV, "0.5")
    assert max_input_bytes() == MIB // 2
    with input_size_limit(10 * MIB):
        assert max_input_bytes() == 10 * MIB
        with input_size_limit(None):
            assert max_input_bytes() == 10 * MIB
        assert max_input_bytes(123) == 123
    assert max_input_bytes() == MIB // 2
    for bad in ("-1", "0", "nan", "inf", "four"):
        monkeypatch.setenv(MAX_INPUT_ENV, bad)
        with pytest.raises(InputRejected, match=f"{MAX_INPUT_ENV}: value"):
            max_input_bytes()
    with pytest.raises(InputRejected, match="max_bytes"):
        max_input_bytes(0)


def test_text_must_be_utf8_and_a_bom_is_dropped(tmp_path: Path) -> None:
    p = tmp_path / "f.yaml"
    p.write_bytes(b"\xef\xbb\xbfid: x\n")
    assert read_text_bounded(p, what="scenario file") == "id: x\n"
    p.write_bytes(b"id: x\nname: \xff\xfe\n")
    with pytest.raises(InputRejected, match=r"byte 0xff at offset 12 \(line 2\)"):
        read_text_bounded(p, what="scenario file")
    with pytest.raises(InputRejected, match="no such file"):
        read_text_bounded(tmp_path / "missing", what="scenario file")
    with pytest.raises(ScenarioError, match="cannot read file: no such file"):
        load_scenario_file(tmp_path / "missing.yaml")


# -------------------------------------------------------------------------- YAML limits
def _aliases(n: int) -> str:
    return "base: &b 1\nuses: [" + ", ".join(["*b"] * n) + "]\n"


def test_yaml_alias_count_limit() -> None:
    assert len(load_yaml_strict(_aliases(MAX_YAML_ALIASES), source="t")["uses"]) == 64
    with pytest.raises(InputRejected, match="more than 64 aliases"):
        load_yaml_strict(_aliases(MAX_YAML_ALIASES + 1), source="t")


def test_yaml_alias_expansion_limit() -> None:
    # an anchored list of 199 items is 200 nodes; 50 aliases to it add exactly 10 000
    anchor = "big: &big [" + ", ".join(["0"] * 199) + "]\n"
    uses = ", ".join(["*big"] * 50)
    doc = load_yaml_strict(anchor + f"uses: [{uses}]\n", source="t")
    assert len(doc["uses"]) == 50 and MAX_YAML_ALIAS_NODES == 50 * 200
    with pytest.raises(InputRejected, match="expand to more than 10,000 nodes"):
        load_yaml_strict(anchor + "one: &one 1\n" + f"uses: [{uses}, *one]\n", source="t")


def _nested_yaml(depth: int) -> str:
    return "[" * depth + "]" * depth


def test_yaml_nesting_limit() -> None:
    doc = load_yaml_strict(_nested_yaml(MAX_NESTING_DEPTH), source="t")
    for _ in range(MAX_NESTING_DEPTH - 1):
        doc = doc[0]
    assert doc == []
    with pytest.raises(InputRejected, match="nesting deeper than 64 levels"):
        load_yaml_strict(_nested_yaml(MAX_NESTING_DEPTH + 1), source="t")
    block = "".join("  " * k + f"k{k}:\n" for k in range(MAX_NESTING_DEPTH)) + (
        "  " * MAX_NESTING_DEPTH + "leaf: 1\n")
    with pytest.raises(InputRejected, match=r"k0\.k1\.k2\.k3\.k4\.\.\..*nesting deeper"):
        load_yaml_strict(block, source="t")  # 65 mappings; the path is shortened


@pytest.mark.parametrize("tag", ["!!python/object/apply:os.system ['true']",
                                 "!!python/name:os.system", "!foo bar", "!!str 1", "! 1",
                                 "!!binary aGVsbG8=", "!!set {a, b}", "!!map {a: 1}"])
def test_yaml_tags_are_refused(tag: str) -> None:
    with pytest.raises(InputRejected, match="explicit YAML tag"):
        load_yaml_strict(f"value: {tag}\n", source="t")


@pytest.mark.parametrize(("text", "problem"), [
    ("a: &x [1, *x]\n", "refers to a node that contains it"),
    ("base: &b {x: 1}\nc:\n  <<: *b\n", "merge keys"),
    ("? [a, b]\n: 1\n", "mapping key must be a plain scalar"),
    ("a: 1\n---\nb: 2\n", "single document"),
    ("a: *nowhere\n", "undefined alias"),
    ("a: 1\nA: 2\na: 3\n", "a: duplicate key 'a' (lines 1 and 3)"),
    ("m: {yes: 1, true: 2}\n", "m.true: duplicate key"),
    ("a: [1, 2\n", "line"),
    ("a: " + "9" * 5000 + "\n", "digits"),
])
def test_yaml_strictness(text: str, problem: str) -> None:
    with pytest.raises(InputRejected) as info:
        load_yaml_strict(text, source="t")
    assert problem in str(info.value)


def test_yaml_11_booleans_load_as_booleans() -> None:
    assert load_yaml_strict("a: yes\nb: off\nc: 40\nd: '40'\n", source="t") == {
        "a": True, "b": False, "c": 40, "d": "40"}
    assert load_yaml_strict("", source="t") is None


# -------------------------------------------------------------------------- JSON limits
def test_json_nesting_limit() -> None:
    depth = MAX_NESTING_DEPTH
    assert load_json_strict("[" * depth + "]" * depth, source="t") is not None
    assert load_json_strict('{"a":' * depth + "1" + "}" * depth, source="t")["a"]
    with pytest.raises(InputRejected, match=r"nesting deeper than 64 levels \(line 1, column 65"):
        load_json_strict("[" * (depth + 1) + "]" * (depth + 1), source="t")
    brackets = '["' + "[" * 1000 + '"]'  # brackets inside a string are text
    assert load_json_strict(brackets, source="t") == ["[" * 1000]


@pytest.mark.parametrize(("text", "problem"), [
    ('{"a": 1}\n{"a": 2}', "text after the JSON document (line 2, column 1)"),
    ('{"a": 1} // comment', "text after the JSON document (line 1, column 10)"),
    ('{"a": {"b": [0, {"c": 1, "c": 2}]}}', "a.b[1].c: duplicate key 'c'"),
    ('{"a": NaN}', "NaN is not allowed"),
    ('[Infinity]', "Infinity is not allowed"),
    ('[-Infinity]', "-Infinity is not allowed"),
    ('[1e999]', "1e999 is out of range"),
    ("   ", "it is empty"),
    ("{'a': 1}", "Expecting property name enclosed in double quotes (line 1, column 2)"),
    ("[" + "9" * 5000 + "]", "digits"),
])
def test_json_strictness(text: str, problem: str) -> None:
    with pytest.raises(InputRejected) as info:
        load_json_strict(text, source="t")
    assert problem in str(info.value)


# ------------------------------------------------------------------------------ output
@pytest.mark.parametrize(("raw", "shown"), [
    ("cage\ud800", "cage\\ud800"),
    ("\x1b[31mred", "\\x1b[31mred"),
    ("abc\u202edcba", "abc\\u202edcba"),
    ("a\u2066b\u2069", "a\\u2066b\\u2069"),
    ("zero\u200bwidth", "zero\\u200bwidth"),
    ("nul\x00del\x7f", "nul\\x00del\\x7f"),
    ("line\u2028sep", "line\\u2028sep"),
    ("c1\x85", "c1\\x85"),
    ("two\nlines", "two\\x0alines"),
    ("café 中文 🐟 [bold]", "café 中文 🐟 [bold]"),
])
def test_safe_text(raw: str, shown: str) -> None:
    assert safe_text(raw) == shown
    safe_text(raw).encode("utf-8")


def test_safe_text_multiline_and_any_object() -> None:
    assert safe_text("a\n\tb\x07\n", multiline=True) == "a\n\tb\\x07\n"
    assert safe_text(12) == "12" and safe_text(None) == "None"

    class Broken:
        def __str__(self) -> str:
            raise RuntimeError("no")

    assert safe_text(Broken()) == "<Broken>"


def test_plan_text_given_to_the_api_is_one_json_object(w0_plan: dict) -> None:
    text = json.dumps(w0_plan)
    assert aquachat.validate(text, "paper-w0").valid
    assert aquachat.validate(text.encode(), "paper-w0").valid
    with pytest.raises(InputError, match=r"plan \(text\) is not valid JSON: Expecting value"):
        aquachat.validate(f"Here is the plan: {text}", "paper-w0")  # no extraction from prose
    with pytest.raises(InputError, match=r"plan \(text\) is not valid JSON: text after"):
        aquachat.validate(text + " Done.", "paper-w0")
    with pytest.raises(InputError, match="not a JSON object"):
        aquachat.validate("[]", "paper-w0")


def test_the_model_reply_path_still_reads_json_inside_prose(w0_plan: dict) -> None:
    from aquachat.planning.grammar import read_plan

    read = read_plan(f"Sure! Here it is: {json.dumps(w0_plan)} Hope it helps.")
    assert read.wrapper == "prose" and set(read.plan.rovs) == {"ROV1", "ROV2"}
    assert "model-reply path" in (read_plan.__doc__ or "")
    assert set(_input.__all__) >= {"read_text_bounded", "load_yaml_strict", "load_json_strict",
                                   "safe_text", "InputRejected"}


def test_hap_terminal_operator_shows_model_text_printably(w0_plan: dict) -> None:
    import io

    from aquachat.approaches.hap import PlanReview, TerminalOperator

    doc = json.loads(json.dumps(w0_plan))
    doc["ROV1"]["Plan"][0] = "move_to('\ud800\x1b[2J', {'x': 0, 'y': 0, 'z': 0})"
    report = aquachat.validate(doc, "paper-w0")
    shown = io.StringIO()
    review = PlanReview(1, None, report, "ROV1  0  move_to  \ud800\x1b[2J\u202e")
    decision = TerminalOperator(stdin=io.StringIO("y\n"), stdout=shown).review(review)
    assert decision.action == "approve"
    text = shown.getvalue()
    text.encode("utf-8")
    assert "\\ud800\\x1b[2J\\u202e" in text and "\x1b" not in text
