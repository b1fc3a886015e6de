"""A scripted OpenAI-compatible HTTP server on 127.0.0.1 for the client tests.

Each chat request is answered by the next :class:`Reply` of a script (the last one repeats), so a
test says "500, then 429, then a reply" and counts what arrived. Stdlib only; every handler is
bounded (sleeps at most a couple of seconds) and the server stops with its context manager.
"""

from __future__ import annotations

import json
import socket
import struct
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

__all__ = ["FakeServer", "Reply", "closed_port", "fake_openai_server", "ok"]


@dataclass(frozen=True)
class Reply:
    """What the server does with one chat request.

    Attributes
    ----------
    status : int
        HTTP status (200 answers with a completion of ``content``).
    content : str
        The assistant's text (200) or the error message (otherwise).
    delay_s : float
        Wait before answering (s).
    reset : bool
        Drop the connection with a TCP reset instead of answering.
    headers : dict
        Extra response headers (``Retry-After``).
    when : callable, optional
        Answer this way only for requests it accepts (the body dict); others fall through to
        the script's next rule.
    """

    status: int = 200
    content: str = '{"ok": true}'
    delay_s: float = 0.0
    reset: bool = False
    headers: dict[str, str] = field(default_factory=dict)
    when: Callable[[dict[str, Any]], bool] | None = None


def ok(content: str = '{"ok": true}') -> Reply:
    """A 200 reply with ``content``."""
    return Reply(200, content)


@dataclass
class FakeServer:
    """The running server: its URL and what it received."""

    base_url: str
    script: list[Reply]
    models: list[str]
    requests: list[dict[str, Any]] = field(default_factory=list)
    headers: list[dict[str, str]] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)

    @property
    def chat_requests(self) -> list[dict[str, Any]]:
        """Bodies of the chat-completion requests, in arrival order."""
        with self.lock:
            return [r for r in self.requests if r.get("_path", "").endswith("/chat/completions")]

    def next_reply(self, body: dict[str, Any]) -> Reply:
        with self.lock:
            for index, reply in enumerate(self.script):
                if reply.when is not None:
                    if reply.when(body):
                        return reply
                    continue
                if index < len(self.script) - 1:
                    self.script.pop(index)
                return reply
        return ok()


def _completion_body(content: str, model: str) -> dict[str, Any]:
    return {
        "id": "chatcmpl-fake", "object": "chat.completion", "created": int(time.time()),
        "model": model,
        "choices": [{"index": 0, "message": {"role": "assistant", "content": content},
                     "finish_reason": "stop"}],
        "usage": {"prompt_tokens": 11, "completion_tokens": 5, "total_tokens": 16},
    }


def _handler(server: FakeServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - stdlib name
            return

        def _send_json(self, status: int, body: dict[str, Any],
                       headers: dict[str, str] | None = None) -> None:
            data = json.dumps(body).encode()
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            for name, value in (headers or {}).items():
                self.send_header(name, value)
            self.end_headers()
            self.wfile.write(data)

        def _remember(self, body: dict[str, Any]) -> None:
            with server.lock:
                server.requests.append({"_path": self.path, **body})
                server.headers.append(dict(self.headers.items()))

        def do_GET(self) -> None:  # noqa: N802 - stdlib name
            self._remember({})
            if self.path.endswith("/models"):
                self._send_json(200, {"object": "list", "data": [
                    {"id": name, "object": "model", "created": 0, "owned_by": "fake"}
                    for name in server.models]})
            else:
                self._send_json(404, {"error": {"message": "no such route"}})

        def do_POST(self) -> None:  # noqa: N802 - stdlib name
            length = int(self.headers.get("Content-Length", "0"))
            body = json.loads(self.rfile.read(length) or b"{}")
            self._remember(body)
            reply = server.next_reply(body)
            if reply.delay_s:
                time.sleep(min(reply.delay_s, 3.0))
            if reply.reset:
                self.connection.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER,
                                           struct.pack("ii", 1, 0))
                self.connection.close()
                self.close_connection = True
                return
            if reply.status == 200:
                self._send_json(200, _completion_body(reply.content, body.get("model", "?")),
                                reply.headers)
            else:
                self._send_json(reply.status, {"error": {"message": reply.content,
                                                         "type": "fake_error"}}, reply.headers)

    return Handler


@contextmanager
def fake_openai_server(script: Sequence[Reply] = (), models: Sequence[str] = ("fake-model",)
                       ) -> Iterator[FakeServer]:
    """Run a scripted server on a free loopback port for the ``with`` block."""
    state = FakeServer(base_url="", script=list(script) or [ok()], models=list(models))
    httpd = ThreadingHTTPServer(("127.0.0.1", 0), _handler(state))
    httpd.daemon_threads = True
    state.base_url = f"http://127.0.0.1:{httpd.server_address[1]}/v1"
    thread = threading.Thread(target=httpd.serve_forever, kwargs={"poll_interval": 0.05},
                              daemon=True)
    thread.start()
    try:
        yield state
    finally:
        httpd.shutdown()
        httpd.server_close()
        thread.join(timeout=5)


def closed_port() -> int:
    """A loopback port nothing listens on (bound, then released)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])
