"""The one small interface every language-model client implements.

Messages in; text out (JSON text when a schema or JSON mode is asked for), with the usage, the
latency and the model that answered. Concrete clients: :mod:`aquachat.llm.openai_client`
(``openai:MODEL``, any OpenAI-compatible HTTP endpoint), :mod:`aquachat.llm.local`
(``local[:PATH]``, llama-cpp-python in process) and :mod:`aquachat.llm.replay` (``replay:FILE``,
answers from a recorded transcript). :func:`aquachat.llm.make_client` builds one from a spec string.

A client never interprets what the model wrote: callers parse replies with the plan grammar or a
pydantic schema, and re-validate them whatever the server claims to have enforced.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol, runtime_checkable

__all__ = [
    "Completion",
    "LLMClient",
    "LLMError",
    "LLMModelNotFound",
    "LLMReplayMismatch",
    "LLMSpecError",
    "LLMTimeout",
    "LLMUnavailable",
    "Message",
    "Role",
    "Usage",
]

Role = Literal["system", "user", "assistant"]


@dataclass(frozen=True)
class Message:
    """One chat message.

    Attributes
    ----------
    role : {"system", "user", "assistant"}
    content : str
    """

    role: Role
    content: str

    def to_dict(self) -> dict[str, str]:
        """``{"role": ..., "content": ...}`` as the chat-completions API takes it."""
        return {"role": self.role, "content": self.content}


@dataclass(frozen=True)
class Usage:
    """Tokens one call spent (0 where the server does not say).

    Attributes
    ----------
    prompt_tokens, completion_tokens : int
    """

    prompt_tokens: int = 0
    completion_tokens: int = 0

    @property
    def total_tokens(self) -> int:
        """Prompt plus completion tokens."""
        return self.prompt_tokens + self.completion_tokens

    def __add__(self, other: Usage) -> Usage:
        return Usage(self.prompt_tokens + other.prompt_tokens,
                     self.completion_tokens + other.completion_tokens)


@dataclass(frozen=True)
class Completion:
    """One model reply.

    Attributes
    ----------
    text : str
        What the model wrote (JSON text when a schema or JSON mode was asked for, but never
        trusted to be valid JSON).
    model : str
        The model id the server says answered (or the one asked for, if it does not say).
    usage : Usage
    latency_s : float
        Wall-clock time of the call including retries (s).
    finish_reason : str or None
        ``"stop"``, ``"length"`` (truncated), ... as the server reports it.
    output_mode : {"schema", "json", "text"}
        How the output was constrained: a JSON schema, JSON mode, or not at all.
    attempts : int
        Requests sent for this reply (1 without retries).
    """

    text: str
    model: str
    usage: Usage = field(default_factory=Usage)
    latency_s: float = 0.0
    finish_reason: str | None = None
    output_mode: Literal["schema", "json", "text"] = "text"
    attempts: int = 1


@runtime_checkable
class LLMClient(Protocol):
    """What every client offers.

    Attributes
    ----------
    spec : str
        The spec string it was made from (``"openai:gpt-4o"``, ``"local:/path.gguf"``,
        ``"replay:run.jsonl"``); never contains a key.
    """

    spec: str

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
        """One chat completion.

        Parameters
        ----------
        messages : sequence of Message
        schema : dict, optional
            JSON Schema the reply should follow (structured output where the server supports
            it, JSON mode otherwise). Callers still validate the reply.
        schema_name : str
            A name for the schema (OpenAI's ``json_schema.name``).
        json_mode : bool
            Ask for a JSON object without a schema.
        temperature : float
        seed : int, optional
            Sampling seed, where the backend honours one.
        max_tokens : int, optional
            Cap on completion tokens.

        Raises
        ------
        LLMError
            Server down, model unknown, timeout after the bounded retries, or a replay that does
            not match (subclasses say which).
        """
        ...


class LLMError(RuntimeError):
    """A model call failed; the message says which server or file and why (never the key)."""


class LLMUnavailable(LLMError):
    """The server cannot be reached, or kept answering 429/5xx through every retry."""


class LLMModelNotFound(LLMError):
    """The server or file does not have the model asked for."""


class LLMTimeout(LLMError):
    """No reply within the timeout, through every retry."""


class LLMReplayMismatch(LLMError):
    """A replayed transcript has no recorded reply for the messages now sent."""


class LLMSpecError(LLMError, ValueError):
    """A client spec string (``--llm``) that names no known kind of client; the message gives the
    value and the allowed forms."""
