"""Transcripts: every model call as one JSON object, written as JSON Lines as it happens.

One record per call (the same dict :attr:`aquachat.approaches.PlanResult.exchanges` holds)::

    {"v": 1, "ts": "2026-11-01T12:00:00.123456+00:00", "spec": "openai:gpt-4o",
     "model": "gpt-4o-2024-08-06", "messages": [{"role": "system", "content": "..."}, ...],
     "schema_name": "reply", "schema": {...} | null, "json_mode": false, "temperature": 0.0,
     "seed": 7 | null, "max_tokens": 512 | null, "reply": "..." | null, "finish_reason": "stop",
     "output_mode": "schema", "prompt_tokens": 812, "completion_tokens": 95, "latency_s": 1.23,
     "attempts": 1, "error": null | {"type": "LLMTimeout", "message": "..."}}

A record never holds an API key or a base URL (the spec is ``openai:MODEL``, not the endpoint).
A failed call is recorded too, with ``reply`` null and ``error`` naming the
:class:`~aquachat.llm.client.LLMError` subclass, so a replay fails the same way.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from aquachat._input import InputRejected, load_json_strict, read_text_bounded
from aquachat.llm.client import Completion, LLMClient, LLMError, Message, Usage

__all__ = [
    "TRANSCRIPT_VERSION",
    "RecordingClient",
    "TranscriptError",
    "append_record",
    "completion_from_record",
    "error_dict",
    "exchange_dict",
    "read_transcript",
]

TRANSCRIPT_VERSION = 1

_REQUIRED_KEYS = ("messages", "schema_name", "reply")


class TranscriptError(LLMError):
    """A transcript file that cannot be read: missing, not JSON Lines, or a record without the
    keys a replay needs. The message names the file and the line."""


def _utc_now_iso() -> str:
    return datetime.now(UTC).isoformat()


def _messages_list(messages: Sequence[Message]) -> list[dict[str, str]]:
    return [m.to_dict() for m in messages]


def error_dict(error: BaseException) -> dict[str, str]:
    """``{"type": class name, "message": str(error)}`` for a failed call's record."""
    return {"type": type(error).__name__, "message": str(error)}


def exchange_dict(
    messages: Sequence[Message],
    completion: Completion | None,
    *,
    spec: str,
    schema: Mapping[str, Any] | None = None,
    schema_name: str = "reply",
    json_mode: bool = False,
    temperature: float = 0.0,
    seed: int | None = None,
    max_tokens: int | None = None,
    error: BaseException | None = None,
    latency_s: float | None = None,
    ts: str | None = None,
) -> dict[str, Any]:
    """One call as its transcript record (JSON-ready).

    Parameters
    ----------
    messages : sequence of Message
        What was sent.
    completion : Completion or None
        What came back; None for a failed call (then give ``error``).
    spec : str
        The client's spec (never a key or a URL).
    schema, schema_name, json_mode, temperature, seed, max_tokens
        The call's options, as passed to :meth:`LLMClient.complete`.
    error : exception, optional
        Why the call failed.
    latency_s : float, optional
        Wall-clock time of a failed call (s); a completion carries its own.
    ts : str, optional
        UTC ISO-8601 time stamp; now when omitted.

    Returns
    -------
    dict
        The record described in the module docstring.
    """
    record: dict[str, Any] = {
        "v": TRANSCRIPT_VERSION,
        "ts": ts or _utc_now_iso(),
        "spec": spec,
        "model": completion.model if completion is not None else None,
        "messages": _messages_list(messages),
        "schema_name": schema_name,
        "schema": dict(schema) if schema is not None else None,
        "json_mode": bool(json_mode),
        "temperature": float(temperature),
        "seed": seed,
        "max_tokens": max_tokens,
        "reply": completion.text if completion is not None else None,
        "finish_reason": completion.finish_reason if completion is not None else None,
        "output_mode": completion.output_mode if completion is not None else None,
        "prompt_tokens": completion.usage.prompt_tokens if completion is not None else 0,
        "completion_tokens": completion.usage.completion_tokens if completion is not None else 0,
        "latency_s": (completion.latency_s if completion is not None else float(latency_s or 0.0)),
        "attempts": completion.attempts if completion is not None else None,
        "error": error_dict(error) if error is not None else None,
    }
    return record


def completion_from_record(record: Mapping[str, Any]) -> Completion:
    """The :class:`Completion` a successful record describes (what a replay answers)."""
    return Completion(
        text=str(record["reply"]),
        model=str(record.get("model") or record.get("spec") or ""),
        usage=Usage(int(record.get("prompt_tokens") or 0),
                    int(record.get("completion_tokens") or 0)),
        latency_s=float(record.get("latency_s") or 0.0),
        finish_reason=record.get("finish_reason"),
        output_mode=record.get("output_mode") or "text",
        attempts=int(record.get("attempts") or 1),
    )


_append_lock = threading.Lock()


def append_record(path: Path, record: Mapping[str, Any]) -> None:
    """Append one record as one line to ``path`` (created with its folder), flushed at once."""
    line = json.dumps(record, ensure_ascii=False, sort_keys=False)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with _append_lock, path.open("a", encoding="utf-8") as out:
        out.write(line + "\n")
        out.flush()


def read_transcript(path: Path | str) -> list[dict[str, Any]]:
    """The records of a JSON Lines transcript, in call order (blank lines skipped).

    The file is read boundedly (a regular file within the input size limit, UTF-8,
    :mod:`aquachat._input`) and each line strictly (one JSON document, no duplicate keys, no
    ``NaN``, bounded nesting).

    Raises
    ------
    TranscriptError
        The file is missing, too large or not a regular file, a line is not a JSON object, or a
        record lacks ``messages``, ``schema_name`` or ``reply``; the message names the file and
        the line number.
    """
    path = Path(path)
    if not path.exists():
        raise TranscriptError(f"transcript {path} does not exist")
    try:
        text = read_text_bounded(path, what="transcript")
    except InputRejected as exc:
        raise TranscriptError(str(exc)) from None
    records: list[dict[str, Any]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = load_json_strict(line, source=f"{path} line {number}", what="transcript")
        except InputRejected as exc:
            raise TranscriptError(f"transcript {path} line {number} is not JSON: "
                                  f"{'; '.join(exc.problems)}") from None
        if not isinstance(record, dict):
            raise TranscriptError(f"transcript {path} line {number} is not a JSON object")
        missing = [key for key in _REQUIRED_KEYS if key not in record]
        if missing:
            raise TranscriptError(
                f"transcript {path} line {number} lacks {', '.join(missing)}")
        records.append(record)
    return records


class RecordingClient:
    """Wraps a client; keeps every call's record and, given a path, appends it there at once.

    Parameters
    ----------
    inner : LLMClient
        The client that answers.
    path : Path, optional
        JSON Lines file to append to (its folder is created).

    Attributes
    ----------
    spec : str
        The inner client's spec.
    exchanges : tuple of dict
        The records so far, in call order (what ``PlanResult.exchanges`` holds).
    """

    def __init__(self, inner: LLMClient, path: Path | str | None = None) -> None:
        self.inner = inner
        self.spec = inner.spec
        self.path = Path(path) if path is not None else None
        self._records: list[dict[str, Any]] = []
        self._lock = threading.Lock()

    @property
    def exchanges(self) -> tuple[dict[str, Any], ...]:
        """Every call's record so far."""
        with self._lock:
            return tuple(self._records)

    def _keep(self, record: dict[str, Any]) -> None:
        with self._lock:
            self._records.append(record)
        if self.path is not None:
            append_record(self.path, record)

    def complete(
        self,
        messages: Sequence[Message],
        *,
        schema: Mapping[str, Any] | None = None,
        schema_name: str = "reply",
        json_mode: bool = False,
        temperature: float = 0.0,
        seed: int | None = None,
        max_tokens: int | None = None,
    ) -> Completion:
        """Call the inner client and record the call (a failed one too, then re-raise)."""
        options: dict[str, Any] = {
            "schema": schema, "schema_name": schema_name, "json_mode": json_mode,
            "temperature": temperature, "seed": seed, "max_tokens": max_tokens,
        }
        started = time.perf_counter()
        try:
            completion = self.inner.complete(messages, **options)
        except LLMError as exc:
            self._keep(exchange_dict(messages, None, spec=self.spec, error=exc,
                                     latency_s=time.perf_counter() - started, **options))
            raise
        self._keep(exchange_dict(messages, completion, spec=self.spec, **options))
        return completion
