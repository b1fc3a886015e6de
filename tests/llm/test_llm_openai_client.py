"""The openai:MODEL client against a scripted OpenAI-compatible server on 127.0.0.1."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from fake_openai_server import Reply, closed_port, fake_openai_server, ok  # tests/llm on path

from aquachat.llm import (
    LLMError,
    LLMModelNotFound,
    LLMTimeout,
    LLMUnavailable,
    Message,
    make_client,
)
from aquachat.llm.openai_client import (
    LOCAL_PLACEHOLDER_KEY,
    Endpoint,
    OpenAIClient,
    display_url,
    is_loopback_url,
    resolve_endpoint,
)

SECRET = "sk-test-SECRET-0123456789abcdef"
SCHEMA = {"type": "object", "properties": {"ok": {"type": "boolean"}}, "required": ["ok"],
          "additionalProperties": False}
MESSAGES = [Message("system", "Reply in JSON."), Message("user", "Is the net intact?")]


def client_for(base_url: str, *, max_retries: int = 3, timeout_s: float = 5.0,
               sleeps: list[float] | None = None, model: str = "fake-model") -> OpenAIClient:
    waits = sleeps if sleeps is not None else []
    return OpenAIClient(model, endpoint=Endpoint(base_url, SECRET, "test"), timeout_s=timeout_s,
                        max_retries=max_retries, backoff_base_s=0.01, backoff_cap_s=0.05,
                        rng=np.random.default_rng(1), sleep=waits.append)


def test_schema_request_and_reply() -> None:
    with fake_openai_server([ok('{"ok": true}')]) as server:
        completion = client_for(server.base_url).complete(
            MESSAGES, schema=SCHEMA, schema_name="verdict", temperature=0.2, seed=5,
            max_tokens=32)
        (request,) = server.chat_requests
        headers = server.headers[-1]
    assert completion.text == '{"ok": true}'
    assert completion.output_mode == "schema" and completion.attempts == 1
    assert completion.model == "fake-model" and completion.finish_reason == "stop"
    assert (completion.usage.prompt_tokens, completion.usage.completion_tokens) == (11, 5)
    assert request["response_format"] == {"type": "json_schema", "json_schema": {
        "name": "verdict", "schema": SCHEMA, "strict": True}}
    assert request["messages"] == [m.to_dict() for m in MESSAGES]
    assert (request["temperature"], request["seed"], request["max_tokens"]) == (0.2, 5, 32)
    assert {k.lower(): v for k, v in headers.items()}["authorization"] == f"Bearer {SECRET}"


def test_json_mode_and_text_requests() -> None:
    with fake_openai_server([ok("{}")]) as server:
        client = client_for(server.base_url)
        assert client.complete(MESSAGES, json_mode=True).output_mode == "json"
        assert client.complete(MESSAGES).output_mode == "text"
        json_request, text_request = server.chat_requests
    assert json_request["response_format"] == {"type": "json_object"}
    assert "response_format" not in text_request and "seed" not in text_request


@pytest.mark.parametrize("failure", [Reply(500, "boom"), Reply(429, "slow down"),
                                     Reply(503, "busy"), Reply(reset=True)])
def test_retries_transient_failures_and_counts_attempts(failure: Reply) -> None:
    sleeps: list[float] = []
    with fake_openai_server([failure, failure, ok('{"ok": false}')]) as server:
        completion = client_for(server.base_url, sleeps=sleeps).complete(MESSAGES, schema=SCHEMA)
        sent = len(server.chat_requests)
    assert completion.text == '{"ok": false}'
    assert completion.attempts == 3 == sent
    assert len(sleeps) == 2 and all(0.0 < s <= 0.05 for s in sleeps)


def test_gives_up_after_bounded_retries() -> None:
    sleeps: list[float] = []
    with fake_openai_server([Reply(500, "still broken")]) as server:
        with pytest.raises(LLMUnavailable) as caught:
            client_for(server.base_url, max_retries=2, sleeps=sleeps).complete(MESSAGES)
        assert len(server.chat_requests) == 3
    message = str(caught.value)
    assert "answered 500 to all 3 attempt(s)" in message and server.base_url in message
    assert len(sleeps) == 2


def test_backoff_grows_is_capped_and_honours_retry_after() -> None:
    client = OpenAIClient("m", endpoint=Endpoint("http://127.0.0.1:9/v1", SECRET), max_retries=5,
                          backoff_base_s=1.0, backoff_cap_s=4.0, rng=np.random.default_rng(0))
    delays = [client.backoff_s(n) for n in range(1, 6)]
    assert 0.5 <= delays[0] < 1.0 and 1.0 <= delays[1] < 2.0 and 2.0 <= delays[2] < 4.0
    assert all(d < 4.0 for d in delays)
    assert client.backoff_s(1, retry_after_s=3.0) == 3.0
    assert client.backoff_s(1, retry_after_s=60.0) == 4.0
    again = OpenAIClient("m", endpoint=Endpoint("http://127.0.0.1:9/v1", SECRET), max_retries=5,
                         backoff_base_s=1.0, backoff_cap_s=4.0, rng=np.random.default_rng(0))
    assert [again.backoff_s(n) for n in range(1, 6)] == delays


def test_retry_after_header_is_used() -> None:
    sleeps: list[float] = []
    with fake_openai_server([Reply(429, "wait", headers={"Retry-After": "0.04"}), ok()]) as s:
        client_for(s.base_url, sleeps=sleeps).complete(MESSAGES)
    assert sleeps == [pytest.approx(0.04)]


def test_timeout_after_retries() -> None:
    with fake_openai_server([Reply(delay_s=1.0)]) as server:
        with pytest.raises(LLMTimeout, match=r"within 0.2 s, 2 attempt\(s\)"):
            client_for(server.base_url, max_retries=1, timeout_s=0.2).complete(MESSAGES)
        assert len(server.chat_requests) == 2


def refuses_json_schema(body: dict) -> bool:
    return (body.get("response_format") or {}).get("type") == "json_schema"


def refuses_any_schema(body: dict) -> bool:
    response_format = body.get("response_format") or {}
    return response_format.get("type") == "json_schema" or "schema" in response_format


def test_json_schema_refused_falls_back_to_schema_in_json_mode_and_remembers() -> None:
    script = [Reply(422, "response_format.type: input should be 'text' or 'json_object'",
                    when=refuses_json_schema), ok('{"ok": true}')]
    with fake_openai_server(script) as server:
        client = client_for(server.base_url)
        first = client.complete(MESSAGES, schema=SCHEMA)
        second = client.complete(MESSAGES, schema=SCHEMA)
        formats = [r.get("response_format") for r in server.chat_requests]
    assert (first.output_mode, first.attempts) == ("schema", 2)
    assert (second.output_mode, second.attempts) == ("schema", 1)
    assert formats[0]["type"] == "json_schema"
    assert formats[1] == formats[2] == {"type": "json_object", "schema": SCHEMA}
    assert client.request_formats == ("json_object_schema", "json_object", "text")


def test_a_500_naming_response_format_is_a_refusal_not_retried() -> None:
    message = "validation error: ('body', 'response_format', 'type') should be 'json_object'"
    script = [Reply(500, message, when=refuses_json_schema), ok('{"ok": true}')]
    with fake_openai_server(script) as server:
        completion = client_for(server.base_url).complete(MESSAGES, schema=SCHEMA)
        assert len(server.chat_requests) == 2
    assert (completion.output_mode, completion.attempts) == ("schema", 2)


def test_schema_refused_falls_back_to_json_mode() -> None:
    script = [Reply(400, "unsupported response_format", when=refuses_any_schema), ok("{}")]
    with fake_openai_server(script) as server:
        client = client_for(server.base_url)
        first = client.complete(MESSAGES, schema=SCHEMA)
        second = client.complete(MESSAGES, schema=SCHEMA)
        assert len(server.chat_requests) == 4
    assert (first.output_mode, first.attempts) == ("json", 3)
    assert (second.output_mode, second.attempts) == ("json", 1)
    assert client.request_formats == ("json_object", "text")


def test_a_bad_request_in_every_mode_is_an_error_and_not_remembered() -> None:
    with fake_openai_server([Reply(400, "prompt too long")]) as server:
        client = client_for(server.base_url)
        with pytest.raises(LLMError, match=r"rejected the request .*\(400\).*prompt too long"):
            client.complete(MESSAGES, schema=SCHEMA)
        assert len(server.chat_requests) == 4
    assert client.request_formats == ("json_schema", "json_object_schema", "json_object", "text")


def test_unknown_model_lists_what_the_server_has() -> None:
    with fake_openai_server([Reply(404, "model 'gpt-9' not found")],
                            models=["gemma-3-270m", "qwen2.5:7b"]) as server:
        with pytest.raises(LLMModelNotFound) as caught:
            client_for(server.base_url, model="gpt-9").complete(MESSAGES)
        assert len(server.chat_requests) == 1
    message = str(caught.value)
    assert "'gpt-9'" in message and "gemma-3-270m, qwen2.5:7b" in message
    assert server.base_url in message


def test_server_down_names_the_base_url() -> None:
    base_url = f"http://127.0.0.1:{closed_port()}/v1"
    sleeps: list[float] = []
    with pytest.raises(LLMUnavailable) as caught:
        client_for(base_url, max_retries=1, sleeps=sleeps).complete(MESSAGES)
    assert f"cannot reach the model server at {base_url} (2 attempt(s))" in str(caught.value)
    assert len(sleeps) == 1


def test_key_never_in_errors_or_transcripts(tmp_path: Path) -> None:
    leaky = f"Incorrect API key provided: {SECRET}. Authorization: Bearer {SECRET}"
    transcript = tmp_path / "t.jsonl"
    with fake_openai_server([Reply(401, leaky)]) as server:
        with pytest.raises(LLMError) as refused:
            client_for(server.base_url).complete(MESSAGES)
    with fake_openai_server([Reply(500, leaky)]) as server:
        with pytest.raises(LLMUnavailable) as failed:
            client_for(server.base_url, max_retries=0).complete(MESSAGES)
    with fake_openai_server([ok("fine")]) as server:
        env = {"OPENAI_BASE_URL": server.base_url, "OPENAI_API_KEY": SECRET}
        with pytest.MonkeyPatch.context() as patch:
            for name, value in env.items():
                patch.setenv(name, value)
            client = make_client("openai:fake-model", transcript=transcript)
            client.complete(MESSAGES)
    assert "refused the API key from test (401)" in str(refused.value)
    for text in (str(refused.value), str(failed.value), repr(client),
                 transcript.read_text()):
        assert SECRET not in text and "0123456789abcdef" not in text
    assert "base_url" not in json.loads(transcript.read_text())


def test_endpoint_from_environment_config_and_defaults(tmp_path: Path) -> None:
    config = tmp_path / "llm.toml"
    config.write_text('base_url = "http://10.0.0.5:8000/v1"\napi_key_env = "MY_KEY"\n')
    from_config = resolve_endpoint({"AQUACHAT_CONFIG": str(config), "MY_KEY": SECRET})
    assert from_config.base_url == "http://10.0.0.5:8000/v1" and from_config.api_key == SECRET
    assert SECRET not in repr(from_config)
    env_wins = resolve_endpoint({"AQUACHAT_CONFIG": str(config), "OPENAI_API_KEY": "sk-env-1",
                                 "OPENAI_BASE_URL": "http://localhost:11434/v1/"})
    assert (env_wins.base_url, env_wins.api_key) == ("http://localhost:11434/v1", "sk-env-1")
    local = resolve_endpoint({"OPENAI_BASE_URL": "http://127.0.0.1:8080/v1",
                              "XDG_CONFIG_HOME": str(tmp_path / "none")})
    assert local.api_key == LOCAL_PLACEHOLDER_KEY
    with pytest.raises(LLMError, match="no API key for https://api.openai.com/v1.*OPENAI_API_KEY"):
        resolve_endpoint({"XDG_CONFIG_HOME": str(tmp_path / "none")})
    with pytest.raises(LLMError, match="names api_key_env 'MY_KEY', which is not set"):
        resolve_endpoint({"AQUACHAT_CONFIG": str(config)})
    config.write_text('base_url = "http://x/v1"\napikey = "oops"\n')
    with pytest.raises(LLMError, match=r"unknown key\(s\) apikey"):
        resolve_endpoint({"AQUACHAT_CONFIG": str(config)})
    with pytest.raises(LLMError, match="does not exist"):
        resolve_endpoint({"AQUACHAT_CONFIG": str(tmp_path / "missing.toml")})


def test_url_helpers() -> None:
    assert display_url("http://user:pw@host:8000/v1?key=abc") == "http://host:8000/v1"
    assert is_loopback_url("http://localhost:11434/v1") and is_loopback_url("http://[::1]:8/v1")
    assert is_loopback_url("http://127.0.0.2/v1") and not is_loopback_url("https://api.x.com")
