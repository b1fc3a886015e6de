"""Shared fixtures: a real OpenAI-compatible model server on 127.0.0.1.

``llama_server`` (session scope) starts ``python -m aquachat.llm.llama_server`` (llama-cpp-python's
``llama_cpp.server`` with the ``gemma3`` chat format registered) on the bundled Gemma 3 270M model
at a free loopback port, waits for ``/v1/models``, yields the base URL (``http://127.0.0.1:PORT/v1``)
and stops the server at the end of the session. ``llama_server_env`` points ``OPENAI_BASE_URL`` at
it for one test (no key, no config file), and ``llama_server_spec`` gives the client spec for it
(``make_client(llama_server_spec)``, ``"openai:gemma-3-270m"``). Without the ``local`` extra the
tests that use them are skipped, except on CI (``CI`` set), where that is a failure: CI installs
the extra.
"""

from __future__ import annotations

import ctypes
import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest

LLAMA_SERVER_MODEL = "gemma-3-270m"
LLAMA_SERVER_START_TIMEOUT_S = 120.0


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _server_threads() -> str:
    """``$AQUACHAT_LLAMA_THREADS``, else 2 on CI and 1 on a shared developer machine (llama.cpp's
    threads spin: on an overloaded host two threads ran a 40-token call 4x slower than one)."""
    return os.environ.get("AQUACHAT_LLAMA_THREADS") or ("2" if os.environ.get("CI") else "1")


def _require_local_extra() -> None:
    try:
        import llama_cpp  # noqa: F401
        import llama_cpp.server  # noqa: F401
    except ImportError as exc:
        message = f"the local extra is not installed ({exc}): pip install -e '.[local]'"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)


def _served_models(base_url: str) -> list[str] | None:
    try:
        with urllib.request.urlopen(f"{base_url}/models", timeout=2.0) as response:
            return [item["id"] for item in json.load(response)["data"]]
    except (urllib.error.URLError, OSError, ValueError, KeyError):
        return None


def _die_with_parent() -> None:
    """In the child: get SIGKILL when the test process dies (Linux), so a killed pytest leaves
    no server behind."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _log_tail(path: Path) -> str:
    return path.read_text(errors="replace")[-3000:] if path.exists() else ""


@pytest.fixture(scope="session")
def llama_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """Base URL of a running llama-cpp-python server on the bundled Gemma 3 270M."""
    _require_local_extra()
    from aquachat.llm.local import default_model_path

    model = default_model_path()
    port = _free_port()
    base_url = f"http://127.0.0.1:{port}/v1"
    log = tmp_path_factory.mktemp("llama_server") / "server.log"
    command = [sys.executable, "-m", "aquachat.llm.llama_server", "--model", str(model),
               "--model_alias", LLAMA_SERVER_MODEL, "--chat_format", "gemma3",
               "--host", "127.0.0.1", "--port", str(port), "--n_ctx", "8192",
               "--n_threads", _server_threads()]
    environment = {**os.environ, "AQUACHAT_SERVER_PARENT_PID": str(os.getpid())}
    with log.open("wb") as log_file:
        server = subprocess.Popen(command, stdout=log_file, stderr=subprocess.STDOUT,
                                  stdin=subprocess.DEVNULL, env=environment,
                                  preexec_fn=_die_with_parent if sys.platform == "linux" else None)
    try:
        deadline = time.monotonic() + LLAMA_SERVER_START_TIMEOUT_S
        while _served_models(base_url) is None:
            if server.poll() is not None:
                pytest.fail(f"llama server exited with {server.returncode}:\n{_log_tail(log)}")
            if time.monotonic() > deadline:
                pytest.fail(f"llama server not up within {LLAMA_SERVER_START_TIMEOUT_S:g} s:\n"
                            f"{_log_tail(log)}")
            time.sleep(0.25)
        yield base_url
    finally:
        server.terminate()
        try:
            server.wait(timeout=5)
        except subprocess.TimeoutExpired:  # it finishes a generation before honouring SIGTERM
            server.kill()
            server.wait(timeout=10)


@pytest.fixture
def llama_server_env(llama_server: str, monkeypatch: pytest.MonkeyPatch,
                     tmp_path: Path) -> str:
    """``OPENAI_BASE_URL`` set to the llama server for this test (no key, no config file);
    returns the base URL."""
    monkeypatch.setenv("OPENAI_BASE_URL", llama_server)
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("AQUACHAT_CONFIG", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    return llama_server


@pytest.fixture
def llama_server_spec(llama_server_env: str) -> str:
    """``"openai:gemma-3-270m"``: the client spec for the llama server (environment set)."""
    return f"openai:{LLAMA_SERVER_MODEL}"
