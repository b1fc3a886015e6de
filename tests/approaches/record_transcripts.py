"""Record the committed transcripts: each approach once on CASES.md case 1 (``prompt-1``, world
``paper-w0``) against a real OpenAI-compatible server, e.g. the bundled Gemma 3 270M::

    python -m aquachat.llm.llama_server --model ~/.cache/aquachat/models/gemma-3-270m-q4_k_m.gguf \\
        --model_alias gemma-3-270m --chat_format gemma3 --host 127.0.0.1 --port 8000 --n_ctx 8192 &
    OPENAI_BASE_URL=http://127.0.0.1:8000/v1 python tests/approaches/record_transcripts.py

Each file replays with the command in :data:`REPLAY_ARGS` (see test_transcripts.py).
"""

from __future__ import annotations

import sys
from pathlib import Path

from aquachat.approaches import SimulatedOperator, plan_instruction
from aquachat.bench.cases import get_case
from aquachat.llm import make_client

OUT = Path(__file__).resolve().parents[2] / "src/aquachat/bench/data/transcripts"
#: approach -> (file name, options of the recording = what the replay command must pass).
#: ``max_tokens`` keeps a recording short on two cores (a replay does not compare it).
RECORDINGS = {
    "clp": ("prompt-1_clp.jsonl", {"max_tokens": 640}),
    "hap": ("prompt-1_hap.jsonl", {"max_rounds": 2, "operator": SimulatedOperator(),
                                   "max_tokens": 640}),
    "mas": ("prompt-1_mas.jsonl", {"max_rounds": 1, "max_tokens": 640}),
    "llm+exact": ("prompt-1_llm-exact.jsonl", {}),
}


def main(spec: str = "openai:gemma-3-270m") -> None:
    case = get_case("prompt-1")
    world = case.scenario()
    OUT.mkdir(parents=True, exist_ok=True)
    for approach, (name, options) in RECORDINGS.items():
        path = OUT / name
        path.unlink(missing_ok=True)
        client = make_client(spec, transcript=path, timeout_s=600.0)
        r = plan_instruction(case.instruction, world, approach, client=client, **options)
        print(f"{approach}: valid={r.valid} calls={r.calls} tokens={r.prompt_tokens}+"
              f"{r.completion_tokens} rounds={r.rounds} {r.wall_time_s:.1f} s", flush=True)
        for note in r.notes:
            print(f"  note: {note}", flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
