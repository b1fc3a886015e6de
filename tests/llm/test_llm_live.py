"""The real thing: Gemma 3 270M through llama-cpp-python, over HTTP and in process.

A 270M model proves the plumbing (requests, schema-constrained output, usage, transcripts), not
plan quality. Few calls with small ``max_tokens``: each is seconds on two cores.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from aquachat.llm import LLMClient, LLMTimeout, Message, make_client, read_transcript

SCHEMA = {
    "type": "object",
    "properties": {"cages": {"type": "array", "items": {"type": "string", "enum": ["C1", "C2"]},
                             "maxItems": 2},
                   "approve": {"type": "boolean"}},
    "required": ["cages", "approve"],
    "additionalProperties": False,
}
MESSAGES = [Message("system", "You plan ROV net inspections. Answer in JSON."),
            Message("user", "Which cages should ROV1 inspect? Cages: C1, C2.")]


def check_reply(text: str) -> None:
    reply = json.loads(text)
    assert set(reply) == {"cages", "approve"}
    assert set(reply["cages"]) <= {"C1", "C2"} and isinstance(reply["approve"], bool)


def test_openai_client_against_llama_server(llama_server_spec: str, tmp_path: Path) -> None:
    transcript = tmp_path / "live.jsonl"
    client = make_client(llama_server_spec, transcript=transcript, timeout_s=120.0)
    completion = client.complete(MESSAGES, schema=SCHEMA, schema_name="cages", max_tokens=40)
    check_reply(completion.text)
    assert completion.output_mode == "schema"  # the schema inside JSON mode, on this server
    assert completion.usage.prompt_tokens > 10 and completion.usage.completion_tokens > 0
    assert completion.finish_reason == "stop"
    (record,) = read_transcript(transcript)
    assert record["reply"] == completion.text and record["spec"] == llama_server_spec
    replayed = make_client(f"replay:{transcript}").complete(MESSAGES, schema=SCHEMA,
                                                            schema_name="cages")
    assert replayed.text == completion.text


@pytest.fixture(scope="module")
def local_client() -> LLMClient:
    pytest.importorskip("llama_cpp", reason="the local extra is not installed")
    return make_client("local", timeout_s=120.0)


def test_local_client_in_process(local_client: LLMClient) -> None:
    completion = local_client.complete(MESSAGES, schema=SCHEMA, max_tokens=40, seed=1)
    check_reply(completion.text)
    assert completion.output_mode == "schema"
    assert completion.model == "gemma-3-270m-q4_k_m.gguf"
    assert completion.usage.completion_tokens > 0


def test_local_generation_deadline(local_client: LLMClient,
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(local_client, "timeout_s", 0.0)
    with pytest.raises(LLMTimeout, match="deadline"):
        local_client.complete(MESSAGES, max_tokens=8)
