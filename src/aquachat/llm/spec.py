"""Client spec strings (``--llm``) and :func:`make_client`.

Allowed forms:

``openai:MODEL``
    Any OpenAI-compatible HTTP endpoint (OpenAI, Ollama, vLLM, llama.cpp's server) through the
    official ``openai`` SDK; base URL and key from ``OPENAI_BASE_URL`` / ``OPENAI_API_KEY`` or
    the config file (:mod:`aquachat.llm.openai_client`).
``local`` / ``local:PATH``
    llama-cpp-python in process on a GGUF file; ``local`` alone is the bundled Gemma 3 270M
    (extra ``aquachat[local]``; :mod:`aquachat.llm.local`).
``replay:FILE``
    Answers from a recorded JSON Lines transcript (:mod:`aquachat.llm.replay`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from aquachat.llm.client import LLMClient, LLMSpecError

__all__ = ["ALLOWED_SPEC_FORMS", "ClientSpec", "make_client", "parse_spec"]

ALLOWED_SPEC_FORMS = (
    "openai:MODEL (any OpenAI-compatible server)",
    "local or local:PATH.gguf (llama-cpp-python in process)",
    "replay:FILE.jsonl (a recorded transcript)",
)

ClientKind = Literal["openai", "local", "replay"]


@dataclass(frozen=True)
class ClientSpec:
    """A parsed spec.

    Attributes
    ----------
    kind : {"openai", "local", "replay"}
    target : str or None
        The model id (openai), the GGUF path (local; None for the bundled model) or the
        transcript path (replay).
    """

    kind: ClientKind
    target: str | None

    def __str__(self) -> str:
        return self.kind if self.target is None else f"{self.kind}:{self.target}"


def _spec_error(spec: str, why: str) -> LLMSpecError:
    return LLMSpecError(f"model client {spec!r}: {why}; use " + ", ".join(ALLOWED_SPEC_FORMS[:-1])
                        + " or " + ALLOWED_SPEC_FORMS[-1])


def parse_spec(spec: str) -> ClientSpec:
    """Read a spec string.

    Raises
    ------
    LLMSpecError
        Not one of the allowed forms; the message gives the value and the forms.
    """
    text = str(spec).strip()
    kind, sep, target = text.partition(":")
    kind = kind.strip().lower()
    target = target.strip()
    if kind == "local":
        return ClientSpec("local", target or None)
    if kind not in ("openai", "replay"):
        raise _spec_error(spec, "unknown kind of client" if text else "empty")
    if not sep or not target:
        what = "a model id" if kind == "openai" else "a transcript file"
        raise _spec_error(spec, f"{kind}: needs {what}")
    return ClientSpec(kind, target)  # type: ignore[arg-type]


def make_client(
    spec: str,
    *,
    transcript: Path | str | None = None,
    timeout_s: float = 120.0,
    max_retries: int = 3,
) -> LLMClient:
    """The client a spec string names.

    Parameters
    ----------
    spec : str
        ``openai:MODEL``, ``local``, ``local:PATH`` or ``replay:FILE``.
    transcript : Path, optional
        JSON Lines file every call is appended to as it happens (a
        :class:`~aquachat.llm.transcript.RecordingClient` wraps the client).
    timeout_s : float
        Per-request timeout (s) for HTTP clients; a generation deadline for ``local``.
    max_retries : int
        Retries after the first attempt on 429/5xx/connection errors and timeouts (HTTP only).

    Returns
    -------
    LLMClient

    Raises
    ------
    LLMSpecError
        A spec of no allowed form.
    LLMError
        The client cannot be set up (no key for a remote endpoint, a missing extra, a missing
        model or transcript file).
    """
    parsed = parse_spec(spec)
    client: LLMClient
    if parsed.kind == "openai":
        from aquachat.llm.openai_client import OpenAIClient

        client = OpenAIClient(str(parsed.target), timeout_s=timeout_s, max_retries=max_retries)
    elif parsed.kind == "local":
        from aquachat.llm.local import LocalClient

        client = LocalClient(parsed.target, timeout_s=timeout_s)
    else:
        from aquachat.llm.replay import ReplayClient

        client = ReplayClient(str(parsed.target))
    if transcript is not None:
        from aquachat.llm.transcript import RecordingClient

        client = RecordingClient(client, transcript)
    return client
