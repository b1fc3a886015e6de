"""``replay:FILE``: answer from a recorded transcript, so a run repeats bit for bit.

The n-th call must send the same messages (roles and contents, character for character) and the
same schema name as the n-th recorded call; it then gets the recorded reply, model, usage,
finish reason and output mode. Anything else is an :class:`~aquachat.llm.client.LLMReplayMismatch`
saying which call and where it differs, and so is a call past the last record. A recorded failure
(a timeout, say) is raised again as the same error class.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from aquachat.llm import client as _client
from aquachat.llm.client import Completion, LLMError, LLMReplayMismatch, Message
from aquachat.llm.transcript import completion_from_record, read_transcript

__all__ = ["ReplayClient", "describe_mismatch"]

_SNIPPET = 60


def _snippet(text: str, at: int) -> str:
    """The text around character ``at``, quoted with repr so whitespace shows."""
    start = max(0, at - _SNIPPET // 3)
    piece = text[start:start + _SNIPPET]
    return ("…" if start else "") + repr(piece) + ("…" if start + _SNIPPET < len(text) else "")


def _first_difference(a: str, b: str) -> int:
    for index, (char_a, char_b) in enumerate(zip(a, b, strict=False)):
        if char_a != char_b:
            return index
    return min(len(a), len(b))


def describe_mismatch(
    recorded: Mapping[str, Any], messages: Sequence[Message], schema_name: str
) -> str | None:
    """How a call differs from its recorded counterpart, or None when it matches.

    Parameters
    ----------
    recorded : dict
        The transcript record.
    messages : sequence of Message
        What is sent now.
    schema_name : str
        The schema name sent now.

    Returns
    -------
    str or None
        One sentence: a different schema name, message count, role, or the first differing
        character of a message's content with both texts around it.
    """
    if recorded.get("schema_name") != schema_name:
        return (f"schema name {schema_name!r} was sent, the recording has "
                f"{recorded.get('schema_name')!r}")
    recorded_messages = recorded.get("messages") or []
    if len(recorded_messages) != len(messages):
        return (f"{len(messages)} messages were sent, the recording has "
                f"{len(recorded_messages)}")
    for index, (old, new) in enumerate(zip(recorded_messages, messages, strict=True)):
        if old.get("role") != new.role:
            return (f"message {index + 1} has role {new.role!r}, the recording has "
                    f"{old.get('role')!r}")
        old_content = str(old.get("content", ""))
        if old_content != new.content:
            at = _first_difference(old_content, new.content)
            return (f"message {index + 1} ({new.role}) differs at character {at}: sent "
                    f"{_snippet(new.content, at)}, recorded {_snippet(old_content, at)}")
    return None


def _recorded_error(record: Mapping[str, Any], path: Path, number: int) -> LLMError:
    error = record.get("error") or {}
    cls = getattr(_client, str(error.get("type", "")), None)
    if not (isinstance(cls, type) and issubclass(cls, LLMError)):
        cls = LLMError
    return cls(f"replayed from {path} call {number}: {error.get('message', 'the call failed')}")


class ReplayClient:
    """A client that answers from a transcript file.

    Parameters
    ----------
    path : Path or str
        The JSON Lines transcript (see :mod:`aquachat.llm.transcript`).

    Attributes
    ----------
    spec : str
        ``"replay:<path>"``.
    calls_made : int
        Calls answered so far.
    """

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self.spec = f"replay:{path}"
        self._records = read_transcript(self.path)
        self._next = 0
        self._lock = threading.Lock()

    @property
    def calls_made(self) -> int:
        """Calls answered (or refused) so far."""
        return self._next

    @property
    def remaining(self) -> int:
        """Recorded calls not yet replayed."""
        return len(self._records) - self._next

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
        """The recorded reply to the next call.

        Raises
        ------
        LLMReplayMismatch
            The messages or schema name differ from the recording's, or the recording has no
            further call.
        LLMError
            The recorded call failed (the same subclass is raised again).
        """
        with self._lock:
            number = self._next + 1
            if self._next >= len(self._records):
                raise LLMReplayMismatch(
                    f"replay {self.path} has {len(self._records)} recorded call(s); call "
                    f"{number} has no recorded reply (the run makes more calls than recorded)")
            record = self._records[self._next]
            difference = describe_mismatch(record, messages, schema_name)
            if difference is not None:
                raise LLMReplayMismatch(
                    f"replay {self.path} call {number} of {len(self._records)} does not match "
                    f"the recording: {difference}")
            self._next += 1
        if record.get("reply") is None:
            raise _recorded_error(record, self.path, number)
        return completion_from_record(record)
