"""The console's request bodies: frozen pydantic models that refuse unknown keys, wrong types
and oversized text, so a malformed request is a 422 naming the field, never a server error."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

__all__ = [
    "APPROACH_CHOICES",
    "MAX_FEEDBACK_CHARS",
    "MAX_INSTRUCTION_CHARS",
    "MAX_UPLOAD_CHARS",
    "DecisionRequest",
    "PlanRequest",
    "ScenarioPick",
    "ScenarioUpload",
    "SimulateRequest",
]

APPROACH_CHOICES: tuple[str, ...] = ("exact", "llm+exact", "clp", "hap", "mas")
"""Approaches the console offers (``auto`` is the CLI's convenience, not offered here)."""

MAX_UPLOAD_CHARS: int = 256 * 1024
"""Largest scenario file the console reads, characters (the biggest built-in world is ~3 kB)."""

MAX_INSTRUCTION_CHARS: int = 2000
"""Longest instruction, characters."""

MAX_FEEDBACK_CHARS: int = 8000
"""Longest feedback to the planner, characters."""

Approach = Literal["exact", "llm+exact", "clp", "hap", "mas"]


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, str_strip_whitespace=False)


class ScenarioPick(_Body):
    """Pick a built-in world by id (``paper-w0``, optionally ``@version``)."""

    id: str = Field(min_length=1, max_length=100)


class ScenarioUpload(_Body):
    """A scenario file's text, as the page read it (YAML or JSON, by the file name's suffix,
    else YAML, of which JSON is a subset)."""

    filename: str = Field(default="upload.yaml", min_length=1, max_length=200)
    text: str = Field(max_length=MAX_UPLOAD_CHARS)


class PlanRequest(_Body):
    """Plan an instruction on the session's world.

    ``llm`` is a model spec the console offers (``GET /api/options``) for the model
    approaches; ``rounds`` bounds HAP/MAS rounds; ``fallback_exact`` plans with the exact
    planner when the model gives no valid plan (marked FALLBACK)."""

    instruction: str = Field(min_length=1, max_length=MAX_INSTRUCTION_CHARS)
    approach: Approach = "exact"
    llm: str | None = Field(default=None, max_length=300)
    rounds: int = Field(default=3, ge=1, le=10)
    fallback_exact: bool = False


class DecisionRequest(_Body):
    """The person's answer to the proposal on show: approve it, send feedback to the planner
    (HAP), or stop the HAP loop."""

    action: Literal["approve", "revise", "stop"]
    feedback: str = Field(default="", max_length=MAX_FEEDBACK_CHARS)


class SimulateRequest(_Body):
    """Fly the approved plan: faults as ``ROV2:T2@120s[:health|:fail|:degrade]``, the seed, and
    ``quick`` for shortened helices (a demo-length mission)."""

    faults: list[Annotated[str, Field(min_length=1, max_length=60)]] = Field(
        default_factory=list, max_length=12)
    seed: int = Field(default=0, ge=0, le=2**31 - 1)
    quick: bool = True
