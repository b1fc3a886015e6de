"""``python -m aquachat.llm.llama_server ARGS``: llama-cpp-python's OpenAI-compatible server
(``python -m llama_cpp.server``, same arguments) with the ``gemma3`` chat format registered.

llama-cpp-python's built-in ``gemma`` format drops system messages, and the bundled Gemma 3 270M
file carries no chat template, so serve it with ``--chat_format gemma3``::

    python -m aquachat.llm.llama_server --model ~/.cache/aquachat/models/gemma-3-270m-q4_k_m.gguf \\
        --model_alias gemma-3-270m --chat_format gemma3 --host 127.0.0.1 --port 8080 --n_ctx 8192

then ``OPENAI_BASE_URL=http://127.0.0.1:8080/v1 aquachat plan ... --llm openai:gemma-3-270m``.
"""

from __future__ import annotations

from aquachat.llm.local import register_gemma3_chat_format

__all__ = ["main"]


def main() -> None:
    """Register the ``gemma3`` format, then run ``llama_cpp.server``'s own entry point."""
    register_gemma3_chat_format()
    from llama_cpp.server.__main__ import main as serve

    serve()


if __name__ == "__main__":
    main()
