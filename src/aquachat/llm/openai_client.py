"""``openai:MODEL``: any OpenAI-compatible chat-completions endpoint through the official SDK.

OpenAI itself, Ollama (``http://localhost:11434/v1``), vLLM, llama.cpp's server or
``python -m llama_cpp.server``. Where the endpoint and key come from (first found wins, each
separately):

1. ``OPENAI_BASE_URL`` and ``OPENAI_API_KEY`` in the environment;
2. the config file ``$AQUACHAT_CONFIG``, else ``${XDG_CONFIG_HOME:-~/.config}/aquachat/llm.toml``,
   with ``base_url``, and ``api_key`` or ``api_key_env`` (the name of a variable holding it);
3. ``https://api.openai.com/v1``; a loopback server (localhost, 127.0.0.0/8, ::1) needs no key
   and gets a placeholder.

The key is never logged, recorded, or put into an error message (messages from the server are
scrubbed of it). Structured output: a JSON schema (``response_format`` ``json_schema``, strict)
where the server takes it; if it refuses (400/422) the client tries the schema inside JSON mode
(``{"type": "json_object", "schema": ...}``, what ``llama_cpp.server`` takes), then plain JSON
mode (``json_object``), then plain text, and remembers what worked for its later calls;
:attr:`Completion.output_mode` says which was used (``schema`` for either schema form). Callers
re-validate replies either way: some servers accept a schema and ignore it.

Retries: the SDK's own are off (``max_retries=0``); this client retries 408/409/429/5xx, connection
errors and timeouts up to ``max_retries`` times with exponential backoff (capped, with jitter from
an explicit :class:`numpy.random.Generator`, honouring ``Retry-After``) and counts the attempts.
"""

from __future__ import annotations

import ipaddress
import os
import re
import time
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal
from urllib.parse import urlsplit, urlunsplit

import numpy as np

from aquachat._input import InputRejected, read_text_bounded
from aquachat.llm.client import (
    Completion,
    LLMError,
    LLMModelNotFound,
    LLMTimeout,
    LLMUnavailable,
    Message,
    Usage,
)

__all__ = [
    "DEFAULT_BASE_URL",
    "LOCAL_PLACEHOLDER_KEY",
    "Endpoint",
    "OpenAIClient",
    "config_path",
    "display_url",
    "is_loopback_url",
    "resolve_endpoint",
]

DEFAULT_BASE_URL = "https://api.openai.com/v1"
LOCAL_PLACEHOLDER_KEY = "sk-no-key-required"
_CONFIG_KEYS = frozenset({"base_url", "api_key", "api_key_env"})
_RETRY_STATUSES = frozenset({408, 409, 429})
OutputMode = Literal["schema", "json", "text"]
RequestFormat = Literal["json_schema", "json_object_schema", "json_object", "text"]
_FORMATS: tuple[RequestFormat, ...] = ("json_schema", "json_object_schema", "json_object", "text")
_OUTPUT_MODE: dict[RequestFormat, OutputMode] = {
    "json_schema": "schema", "json_object_schema": "schema", "json_object": "json",
    "text": "text"}


@dataclass(frozen=True)
class Endpoint:
    """Where requests go and with which key.

    Attributes
    ----------
    base_url : str
    api_key : str
        Never shown by ``repr``.
    key_source : str
        Where the key came from (``"OPENAI_API_KEY"``, ``"config /path (api_key)"``,
        ``"placeholder (loopback server)"``): safe to show.
    """

    base_url: str
    api_key: str = field(repr=False)
    key_source: str = ""


def display_url(url: str) -> str:
    """``url`` without user info, query or fragment: safe to print."""
    parts = urlsplit(url)
    host = parts.hostname or ""
    if ":" in host:
        host = f"[{host}]"
    netloc = host + (f":{parts.port}" if parts.port else "")
    return urlunsplit((parts.scheme, netloc, parts.path, "", ""))


def is_loopback_url(url: str) -> bool:
    """True when ``url``'s host is this machine (``localhost``, 127.0.0.0/8, ``::1``)."""
    host = (urlsplit(url).hostname or "").lower()
    if host == "localhost" or host.endswith(".localhost"):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def config_path(environ: Mapping[str, str] | None = None) -> Path:
    """The config file consulted: ``$AQUACHAT_CONFIG`` or ``<config home>/aquachat/llm.toml``."""
    env = os.environ if environ is None else environ
    if env.get("AQUACHAT_CONFIG"):
        return Path(env["AQUACHAT_CONFIG"]).expanduser()
    home = env.get("XDG_CONFIG_HOME") or str(Path("~/.config").expanduser())
    return Path(home) / "aquachat" / "llm.toml"


def _read_config(path: Path, required: bool) -> dict[str, Any]:
    if not path.exists():
        if required:
            raise LLMError(f"config file {path} (AQUACHAT_CONFIG) does not exist")
        return {}
    try:  # bounded (aquachat._input): a regular file within the input size limit, UTF-8
        data = tomllib.loads(read_text_bounded(path, what="config file"))
    except InputRejected as exc:
        raise LLMError(str(exc)) from None
    except tomllib.TOMLDecodeError as exc:
        raise LLMError(f"cannot read config file {path}: {exc}") from None
    unknown = sorted(set(data) - _CONFIG_KEYS)
    if unknown:
        raise LLMError(f"config file {path}: unknown key(s) {', '.join(unknown)}; allowed: "
                       + ", ".join(sorted(_CONFIG_KEYS)))
    for key, value in data.items():
        if not isinstance(value, str) or not value:
            raise LLMError(f"config file {path}: {key} must be a non-empty string")
    return data


def resolve_endpoint(environ: Mapping[str, str] | None = None) -> Endpoint:
    """The endpoint and key from the environment, the config file, or the defaults.

    Raises
    ------
    LLMError
        An unreadable config file, a config key the file does not allow, an ``api_key_env``
        naming an unset variable, or no key at all for a remote endpoint.
    """
    env = os.environ if environ is None else environ
    path = config_path(env)
    config = _read_config(path, required=bool(env.get("AQUACHAT_CONFIG")))
    base_url = (env.get("OPENAI_BASE_URL") or config.get("base_url") or DEFAULT_BASE_URL)
    base_url = base_url.rstrip("/")
    if env.get("OPENAI_API_KEY"):
        return Endpoint(base_url, env["OPENAI_API_KEY"], "OPENAI_API_KEY")
    if "api_key_env" in config:
        name = config["api_key_env"]
        if not env.get(name):
            raise LLMError(f"config file {path} names api_key_env {name!r}, which is not set")
        return Endpoint(base_url, env[name], f"${name} (config {path})")
    if "api_key" in config:
        return Endpoint(base_url, config["api_key"], f"config {path} (api_key)")
    if is_loopback_url(base_url):
        return Endpoint(base_url, LOCAL_PLACEHOLDER_KEY, "placeholder (loopback server)")
    raise LLMError(
        f"no API key for {display_url(base_url)}: export OPENAI_API_KEY=..., or put api_key or "
        f"api_key_env in {path}; for a local server set OPENAI_BASE_URL "
        "(e.g. http://localhost:11434/v1 for Ollama)")


def _response_format(form: RequestFormat, schema: Mapping[str, Any] | None,
                     schema_name: str) -> dict[str, Any] | None:
    if form == "json_schema":
        return {"type": "json_schema",
                "json_schema": {"name": schema_name, "schema": dict(schema or {}),
                                "strict": True}}
    if form == "json_object_schema":
        return {"type": "json_object", "schema": dict(schema or {})}
    if form == "json_object":
        return {"type": "json_object"}
    return None


def _retry_after_s(error: Exception) -> float | None:
    response = getattr(error, "response", None)
    headers = getattr(response, "headers", None)
    if headers is None:
        return None
    value = headers.get("retry-after")
    try:
        return max(0.0, float(value)) if value is not None else None
    except ValueError:
        return None


class OpenAIClient:
    """A chat-completions client for one model on one OpenAI-compatible endpoint.

    Parameters
    ----------
    model : str
        The model id as the server knows it (``gpt-4o``, ``llama3.1:8b``, ...).
    endpoint : Endpoint, optional
        Default: :func:`resolve_endpoint` (environment, config file, defaults).
    timeout_s : float
        Per-request timeout (s).
    max_retries : int
        Retries after the first attempt (so at most ``max_retries + 1`` requests per reply).
    backoff_base_s, backoff_cap_s : float
        Delay before retry *n* is ``min(cap, base * 2**(n-1))`` scaled by a jitter factor in
        [0.5, 1) (s); a server's ``Retry-After`` is honoured up to the cap.
    rng : numpy.random.Generator, optional
        Jitter source; default ``default_rng(0)`` (deterministic).
    sleep : callable
        How to wait (tests pass a recorder).

    Attributes
    ----------
    spec : str
        ``"openai:<model>"``.
    request_formats : tuple of str
        The ``response_format`` forms still tried, best first (``json_schema``,
        ``json_object_schema``, ``json_object``, ``text``); shrinks when the server refuses one.
    """

    def __init__(
        self,
        model: str,
        *,
        endpoint: Endpoint | None = None,
        timeout_s: float = 120.0,
        max_retries: int = 3,
        backoff_base_s: float = 0.5,
        backoff_cap_s: float = 8.0,
        rng: np.random.Generator | None = None,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        try:
            import openai
        except ImportError:  # pragma: no cover - openai is a core dependency
            raise LLMError("openai:MODEL needs the openai package: pip install openai") from None
        if max_retries < 0:
            raise ValueError(f"max_retries must be >= 0, got {max_retries}")
        self.model = model
        self.spec = f"openai:{model}"
        self.endpoint = endpoint if endpoint is not None else resolve_endpoint()
        self.timeout_s = float(timeout_s)
        self.max_retries = int(max_retries)
        self.backoff_base_s = float(backoff_base_s)
        self.backoff_cap_s = float(backoff_cap_s)
        self._rng = rng if rng is not None else np.random.default_rng(0)
        self._sleep = sleep
        self._openai = openai
        self._sdk = openai.OpenAI(api_key=self.endpoint.api_key, base_url=self.endpoint.base_url,
                                  timeout=self.timeout_s, max_retries=0)
        self.request_formats: tuple[RequestFormat, ...] = _FORMATS
        self._max_tokens_key = "max_tokens"

    @property
    def base_url(self) -> str:
        """The endpoint's URL without credentials."""
        return display_url(self.endpoint.base_url)

    def __repr__(self) -> str:
        return f"OpenAIClient(model={self.model!r}, base_url={self.base_url!r})"

    # -- errors ------------------------------------------------------------------------------

    def _scrub(self, text: str) -> str:
        """``text`` with the key, bearer tokens and key-like strings masked."""
        key = self.endpoint.api_key
        if key and len(key) >= 4:
            text = text.replace(key, "***")
        text = re.sub(r"(?i)bearer\s+\S+", "Bearer ***", text)
        return re.sub(r"\bsk-[A-Za-z0-9_\-*]{4,}", "sk-***", text)

    def _server_message(self, error: Exception) -> str:
        return self._scrub(str(error))[:500]

    def _model_not_found(self, error: Exception) -> LLMError:
        served = self._served_models()
        if served is None:
            return LLMUnavailable(
                f"{self.base_url} answered 404 to chat/completions and to models: is it an "
                "OpenAI-compatible API (the base URL usually ends in /v1)?")
        if self.model in served:
            return LLMError(f"{self.base_url} answered 404 for model {self.model!r}, which it "
                            f"lists: {self._server_message(error)}")
        listing = ", ".join(served[:30]) if served else "none"
        return LLMModelNotFound(
            f"model {self.model!r} is not served at {self.base_url}; it serves: {listing}")

    def _served_models(self) -> list[str] | None:
        """Model ids the server lists, or None when it cannot list them."""
        try:
            page = self._sdk.with_options(timeout=min(self.timeout_s, 10.0),
                                          max_retries=0).models.list()
            return sorted(str(item.id) for item in page.data)
        except self._openai.OpenAIError:
            return None

    def _final_error(self, error: Exception, attempts: int) -> LLMError:
        openai = self._openai
        if isinstance(error, openai.APITimeoutError):
            return LLMTimeout(f"no reply from {self.base_url} (model {self.model!r}) within "
                              f"{self.timeout_s:g} s, {attempts} attempt(s)")
        if isinstance(error, openai.APIConnectionError):
            return LLMUnavailable(
                f"cannot reach the model server at {self.base_url} ({attempts} attempt(s)): "
                f"{self._server_message(error)}; is it running? (OPENAI_BASE_URL or base_url in "
                f"{config_path()} says where it is)")
        status = getattr(error, "status_code", None)
        if status in (401, 403):
            return LLMError(f"{self.base_url} refused the API key from {self.endpoint.key_source}"
                            f" ({status})")
        if status == 404:
            return self._model_not_found(error)
        if status is not None and (status in _RETRY_STATUSES or status >= 500):
            return LLMUnavailable(f"{self.base_url} answered {status} to all {attempts} "
                                  f"attempt(s): {self._server_message(error)}")
        return LLMError(f"{self.base_url} rejected the request for model {self.model!r} "
                        f"({status}): {self._server_message(error)}")

    def _retryable(self, error: Exception) -> bool:
        if isinstance(error, self._openai.APIConnectionError):  # includes APITimeoutError
            return True
        status = getattr(error, "status_code", None)
        return status is not None and (status in _RETRY_STATUSES or status >= 500)

    def backoff_s(self, retry: int, retry_after_s: float | None = None) -> float:
        """Delay before retry number ``retry`` (1-based), in seconds."""
        delay = min(self.backoff_cap_s, self.backoff_base_s * 2.0 ** (retry - 1))
        delay *= 0.5 + 0.5 * float(self._rng.random())
        if retry_after_s is not None:
            delay = max(delay, min(self.backoff_cap_s, retry_after_s))
        return delay

    # -- requests ----------------------------------------------------------------------------

    def _send(self, request: dict[str, Any]) -> tuple[Any, int]:
        """One reply with bounded retries; (response, requests sent)."""
        attempts = 0
        while True:
            attempts += 1
            try:
                return self._sdk.chat.completions.create(**request), attempts
            except self._openai.OpenAIError as error:
                if (self._is_refusal(error, request) or not self._retryable(error)
                        or attempts > self.max_retries):
                    raise _SendFailed(error, attempts) from error
                self._sleep(self.backoff_s(attempts, _retry_after_s(error)))

    def _is_refusal(self, error: Exception, request: Mapping[str, Any]) -> bool:
        """Whether the server refused the request's ``response_format``: a 400/422, or any
        error status naming ``response_format`` (``llama_cpp.server`` answers 500 to a
        ``json_schema`` type)."""
        if "response_format" not in request:
            return False
        status = getattr(error, "status_code", None)
        return status in (400, 422) or (status is not None and "response_format" in str(error))

    def _request(self, messages: Sequence[Message], form: RequestFormat,
                 schema: Mapping[str, Any] | None, schema_name: str, temperature: float,
                 seed: int | None, max_tokens: int | None) -> dict[str, Any]:
        request: dict[str, Any] = {"model": self.model,
                                   "messages": [m.to_dict() for m in messages],
                                   "temperature": float(temperature)}
        if seed is not None:
            request["seed"] = int(seed)
        if max_tokens is not None:
            request[self._max_tokens_key] = int(max_tokens)
        response_format = _response_format(form, schema, schema_name)
        if response_format is not None:
            request["response_format"] = response_format
        return request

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
        """One chat completion (see :meth:`aquachat.llm.client.LLMClient.complete`).

        Raises
        ------
        LLMUnavailable, LLMModelNotFound, LLMTimeout, LLMError
        """
        wanted: RequestFormat = ("json_schema" if schema is not None
                                 else "json_object" if json_mode else "text")
        forms = [f for f in self.request_formats if _FORMATS.index(f) >= _FORMATS.index(wanted)]
        started = time.perf_counter()
        attempts = 0
        first_refusal: _SendFailed | None = None
        for form in forms:
            request = self._request(messages, form, schema, schema_name, temperature, seed,
                                    max_tokens)
            try:
                response, sent = self._send_adapting(request)
            except _SendFailed as failed:
                attempts += failed.attempts
                if self._is_refusal(failed.error, request):
                    first_refusal = first_refusal or failed
                    continue
                error = first_refusal.error if first_refusal is not None else failed.error
                raise self._final_error(error, attempts) from None
            attempts += sent
            if first_refusal is not None:
                self.request_formats = _FORMATS[_FORMATS.index(form):]
            return self._completion(response, _OUTPUT_MODE[form], attempts,
                                    time.perf_counter() - started)
        assert first_refusal is not None
        raise self._final_error(first_refusal.error, attempts) from None

    def _send_adapting(self, request: dict[str, Any]) -> tuple[Any, int]:
        """:meth:`_send`, switching to ``max_completion_tokens`` once if the server asks."""
        try:
            return self._send(request)
        except _SendFailed as failed:
            if (self._max_tokens_key == "max_tokens" and "max_tokens" in request
                    and "max_completion_tokens" in str(failed.error)):
                self._max_tokens_key = "max_completion_tokens"
                request = dict(request)
                request["max_completion_tokens"] = request.pop("max_tokens")
                response, sent = self._send(request)
                return response, sent + failed.attempts
            raise

    def _completion(self, response: Any, mode: OutputMode, attempts: int,
                    latency_s: float) -> Completion:
        choices = getattr(response, "choices", None) or []
        if not choices:
            raise LLMError(f"{self.base_url} answered with no choices for model {self.model!r}")
        choice = choices[0]
        text = getattr(choice.message, "content", None) or ""
        usage = getattr(response, "usage", None)
        return Completion(
            text=text,
            model=str(getattr(response, "model", None) or self.model),
            usage=Usage(int(getattr(usage, "prompt_tokens", 0) or 0),
                        int(getattr(usage, "completion_tokens", 0) or 0)),
            latency_s=latency_s,
            finish_reason=getattr(choice, "finish_reason", None),
            output_mode=mode,
            attempts=attempts,
        )


class _SendFailed(Exception):
    """Internal: a request failed for good after ``attempts`` tries."""

    def __init__(self, error: Exception, attempts: int) -> None:
        super().__init__(str(error))
        self.error = error
        self.attempts = attempts
