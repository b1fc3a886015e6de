"""Transcripts, replay and client specs (no model, no network)."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pytest

from aquachat.llm import (
    ALLOWED_SPEC_FORMS,
    ClientSpec,
    Completion,
    LLMClient,
    LLMReplayMismatch,
    LLMSpecError,
    LLMTimeout,
    Message,
    RecordingClient,
    ReplayClient,
    TranscriptError,
    Usage,
    exchange_dict,
    make_client,
    parse_spec,
    read_transcript,
)

SCHEMA = {"type": "object", "properties": {"ok": {"type": "boolean"}}, "required": ["ok"]}


class ScriptedClient:
    """Answers with the given replies in order (a test double for a model)."""

    spec = "scripted:test"

    def __init__(self, replies: Sequence[str | Exception]) -> None:
        self.replies = list(replies)

    def complete(self, messages: Sequence[Message], *, schema: Mapping[str, Any] | None = None,
                 schema_name: str = "reply", json_mode: bool = False, temperature: float = 0.0,
                 seed: int | None = None, max_tokens: int | None = None) -> Completion:
        reply = self.replies.pop(0)
        if isinstance(reply, Exception):
            raise reply
        return Completion(text=reply, model="scripted-1", usage=Usage(10, len(reply)),
                          latency_s=0.25, finish_reason="stop",
                          output_mode="schema" if schema else "text", attempts=1)


def conversation(last: str) -> list[Message]:
    return [Message("system", "You plan ROV missions."), Message("user", last)]


def record_run(path: Path) -> list[Completion]:
    client = RecordingClient(ScriptedClient(['{"ok": true}', "plain text"]), path)
    first = client.complete(conversation("plan it"), schema=SCHEMA, schema_name="plan", seed=3,
                            max_tokens=64)
    second = client.complete(conversation("again"), temperature=0.7)
    assert len(client.exchanges) == 2
    return [first, second]


def test_recording_writes_one_record_per_call(tmp_path: Path) -> None:
    path = tmp_path / "run" / "transcript.jsonl"
    record_run(path)
    lines = path.read_text().splitlines()
    assert len(lines) == 2
    first = json.loads(lines[0])
    assert first["spec"] == "scripted:test"
    assert first["model"] == "scripted-1"
    assert first["messages"] == [{"role": "system", "content": "You plan ROV missions."},
                                 {"role": "user", "content": "plan it"}]
    assert first["schema_name"] == "plan" and first["schema"] == SCHEMA
    assert first["seed"] == 3 and first["max_tokens"] == 64 and first["temperature"] == 0.0
    assert first["reply"] == '{"ok": true}' and first["output_mode"] == "schema"
    assert first["prompt_tokens"] == 10 and first["completion_tokens"] == 12
    assert first["latency_s"] == 0.25 and first["attempts"] == 1 and first["error"] is None
    assert first["ts"].endswith("+00:00")
    assert read_transcript(path) == [json.loads(line) for line in lines]


def test_replay_repeats_bit_for_bit(tmp_path: Path) -> None:
    path = tmp_path / "t.jsonl"
    originals = record_run(path)
    replay = make_client(f"replay:{path}")
    assert isinstance(replay, LLMClient)
    again = [replay.complete(conversation("plan it"), schema=SCHEMA, schema_name="plan"),
             replay.complete(conversation("again"))]
    assert again == originals
    with pytest.raises(LLMReplayMismatch, match="2 recorded call.*call 3 has no recorded reply"):
        replay.complete(conversation("more"))


def test_replay_of_a_replay_records_the_same_exchanges(tmp_path: Path) -> None:
    path, second = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    record_run(path)
    client = make_client(f"replay:{path}", transcript=second)
    client.complete(conversation("plan it"), schema=SCHEMA, schema_name="plan", seed=3,
                    max_tokens=64)
    client.complete(conversation("again"), temperature=0.7)
    strip = ("ts", "spec")
    old = [{k: v for k, v in r.items() if k not in strip} for r in read_transcript(path)]
    new = [{k: v for k, v in r.items() if k not in strip} for r in read_transcript(second)]
    assert old == new


@pytest.mark.parametrize(
    ("messages", "schema_name", "expected"),
    [
        (conversation("plan that"), "plan",
         r"call 1 of 2 .*message 2 \(user\) differs at character 5: sent 'plan that', "
         r"recorded 'plan it'"),
        (conversation("plan it"), "intent", "schema name 'intent' was sent.*'plan'"),
        (conversation("plan it")[:1], "plan", "1 messages were sent, the recording has 2"),
        ([Message("user", "You plan ROV missions."), Message("user", "plan it")], "plan",
         "message 1 has role 'user', the recording has 'system'"),
    ],
)
def test_replay_mismatch_says_which_call_and_how(
    tmp_path: Path, messages: list[Message], schema_name: str, expected: str
) -> None:
    path = tmp_path / "t.jsonl"
    record_run(path)
    replay = ReplayClient(path)
    with pytest.raises(LLMReplayMismatch, match=expected):
        replay.complete(messages, schema_name=schema_name)
    assert replay.calls_made == 0


def test_a_recorded_failure_is_replayed_as_the_same_error(tmp_path: Path) -> None:
    path = tmp_path / "t.jsonl"
    client = RecordingClient(ScriptedClient([LLMTimeout("no reply within 5 s")]), path)
    with pytest.raises(LLMTimeout):
        client.complete(conversation("plan it"))
    (record,) = read_transcript(path)
    assert record["reply"] is None
    assert record["error"] == {"type": "LLMTimeout", "message": "no reply within 5 s"}
    with pytest.raises(LLMTimeout, match="replayed from .* call 1: no reply within 5 s"):
        ReplayClient(path).complete(conversation("plan it"))


def test_exchange_dict_is_json_ready() -> None:
    completion = Completion(text="{}", model="m", usage=Usage(1, 2))
    record = exchange_dict(conversation("x"), completion, spec="openai:m", json_mode=True)
    assert json.loads(json.dumps(record)) == record
    assert record["json_mode"] is True and record["reply"] == "{}"


def test_read_transcript_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.jsonl"
    path.write_text('{"messages": [], "schema_name": "reply", "reply": "x"}\n\nnot json\n')
    with pytest.raises(TranscriptError, match=r"bad.jsonl line 3 is not JSON"):
        read_transcript(path)
    path.write_text('{"messages": []}\n')
    with pytest.raises(TranscriptError, match="line 1 lacks schema_name, reply"):
        read_transcript(path)
    with pytest.raises(TranscriptError, match="does not exist"):
        make_client(f"replay:{tmp_path / 'missing.jsonl'}")


@pytest.mark.parametrize(
    ("spec", "expected"),
    [("openai:gpt-4o", ClientSpec("openai", "gpt-4o")),
     (" local ", ClientSpec("local", None)),
     ("local:/models/m.gguf", ClientSpec("local", "/models/m.gguf")),
     ("replay:runs/t.jsonl", ClientSpec("replay", "runs/t.jsonl")),
     ("openai:qwen2.5:7b", ClientSpec("openai", "qwen2.5:7b"))],
)
def test_parse_spec(spec: str, expected: ClientSpec) -> None:
    assert parse_spec(spec) == expected


@pytest.mark.parametrize("spec", ["gpt-4o", "openai", "openai:", "replay:", "", "ollama:llama3"])
def test_bad_spec_names_value_and_forms(spec: str) -> None:
    with pytest.raises(LLMSpecError) as caught:
        make_client(spec)
    message = str(caught.value)
    assert repr(spec) in message
    for form in ("openai:MODEL", "local:PATH", "replay:FILE"):
        assert form in message
    assert isinstance(caught.value, ValueError)
    assert len(ALLOWED_SPEC_FORMS) == 3
