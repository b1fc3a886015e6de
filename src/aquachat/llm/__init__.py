"""aquachat.llm: language-model clients behind one small interface.

``make_client("openai:MODEL" | "local" | "local:PATH" | "replay:FILE", transcript=...)`` builds
one; every client offers ``complete(messages, schema=..., json_mode=..., ...) -> Completion``.
The SDKs (``openai``, ``llama_cpp``) are imported only when a client that needs them is made.
"""

from __future__ import annotations

from aquachat.llm.client import (
    Completion,
    LLMClient,
    LLMError,
    LLMModelNotFound,
    LLMReplayMismatch,
    LLMSpecError,
    LLMTimeout,
    LLMUnavailable,
    Message,
    Usage,
)
from aquachat.llm.replay import ReplayClient
from aquachat.llm.spec import ALLOWED_SPEC_FORMS, ClientSpec, make_client, parse_spec
from aquachat.llm.transcript import (
    RecordingClient,
    TranscriptError,
    exchange_dict,
    read_transcript,
)

__all__ = [
    "ALLOWED_SPEC_FORMS",
    "ClientSpec",
    "Completion",
    "LLMClient",
    "LLMError",
    "LLMModelNotFound",
    "LLMReplayMismatch",
    "LLMSpecError",
    "LLMTimeout",
    "LLMUnavailable",
    "Message",
    "RecordingClient",
    "ReplayClient",
    "TranscriptError",
    "Usage",
    "exchange_dict",
    "make_client",
    "parse_spec",
    "read_transcript",
]
