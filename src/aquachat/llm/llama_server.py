"""``python -m aquachat.llm.llama_server ARGS``: llama-cpp-python's OpenAI-compatible server
(``python -m llama_cpp.server``, same arguments) with the ``gemma3`` chat format registered.

llama-cpp-python's built-in ``gemma`` format drops system messages, and the bundled Gemma 3 270M
file carries no chat template, so serve it with ``--chat_format gemma3``::

    python -m aquachat.llm.llama_server --model ~/.cache/aquachat/models/gemma-3-270m-q4_k_m.gguf \\
        --model_alias gemma-3-270m --chat_format gemma3 --host 127.0.0.1 --port 8080 --n_ctx 8192

then ``OPENAI_BASE_URL=http://127.0.0.1:8080/v1 aquachat plan ... --llm openai:gemma-3-270m``.

With ``AQUACHAT_SERVER_PARENT_PID=PID`` in the environment the server exits as soon as that process
is gone (the test fixture sets it, so a killed test run leaves no server generating behind).
"""

from __future__ import annotations

import os
import threading
import time

from aquachat.llm.local import register_gemma3_chat_format

__all__ = ["PARENT_PID_VARIABLE", "exit_with_parent", "main"]

PARENT_PID_VARIABLE = "AQUACHAT_SERVER_PARENT_PID"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return os.getppid() == pid


def exit_with_parent(pid: int, poll_s: float = 0.5) -> threading.Thread:
    """Start a daemon thread that ends this process (``os._exit``) once ``pid`` is gone or is
    no longer its parent; polls every ``poll_s`` seconds."""

    def watch() -> None:
        while _alive(pid):
            time.sleep(poll_s)
        os._exit(0)

    thread = threading.Thread(target=watch, name="exit-with-parent", daemon=True)
    thread.start()
    return thread


def main() -> None:
    """Register the ``gemma3`` format, then run ``llama_cpp.server``'s own entry point."""
    if os.environ.get(PARENT_PID_VARIABLE):
        exit_with_parent(int(os.environ[PARENT_PID_VARIABLE]))
    register_gemma3_chat_format()
    from llama_cpp.server.__main__ import main as serve

    serve()


if __name__ == "__main__":
    main()
