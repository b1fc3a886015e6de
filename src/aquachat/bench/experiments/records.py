"""Runs are records: one JSON Lines row per (case, approach, model, run, seed).

A sweep's folder holds ``rows.jsonl`` (one row appended, flushed and fsync'ed as each job
finishes) and ``transcripts/`` (the raw model calls of each row, one JSON Lines file per row, in
the transcript format of :mod:`aquachat.llm.transcript`). A rerun into the same folder reads the
keys already there and skips those jobs (resume). A row cut short by a crash (a last line that is
not JSON) is ignored, so its job runs again; every complete row is kept.

Row keys: ``experiment|case|approach|llm|run|seed`` (``llm`` is ``-`` for approaches without a
model).
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

__all__ = [
    "RECORD_VERSION",
    "ROWS_FILE",
    "RowWriter",
    "read_rows",
    "row_key",
    "transcript_name",
    "write_transcript",
]

RECORD_VERSION = 1
"""Version of the row layout (``"record"`` in every row)."""

ROWS_FILE = "rows.jsonl"
"""File name of the rows in a sweep folder."""

_SLUG = re.compile(r"[^A-Za-z0-9._-]+")


def row_key(experiment: str, case: str, approach: str, llm: str | None, run: int,
            seed: int) -> str:
    """The unique key of one row."""
    return f"{experiment}|{case}|{approach}|{llm or '-'}|{run}|{seed}"


def transcript_name(key: str) -> str:
    """File name (no folder) of a row's transcript: the key with unsafe characters replaced."""
    return _SLUG.sub("_", key.replace("|", "__")) + ".jsonl"


def read_rows(path: Path | str) -> list[dict[str, Any]]:
    """The complete rows of a ``rows.jsonl`` (missing file: none).

    Lines that are not a JSON object with a ``key`` (a row cut short by a crash) are skipped;
    of two rows with one key (never written by :class:`RowWriter`) the first is kept.
    """
    p = Path(path)
    if not p.is_file():
        return []
    rows: list[dict[str, Any]] = []
    seen: set[str] = set()
    with p.open(encoding="utf-8") as fh:
        for line in fh:
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(row, dict) and isinstance(row.get("key"), str) \
                    and row["key"] not in seen and line.endswith("\n"):
                seen.add(row["key"])
                rows.append(row)
    return rows


class RowWriter:
    """Appends rows to a sweep folder's ``rows.jsonl``, each one durable before the next.

    Parameters
    ----------
    folder : Path
        Created when missing.
    """

    def __init__(self, folder: Path | str) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.path = self.folder / ROWS_FILE
        self._repair_tail()
        self.keys: set[str] = {r["key"] for r in read_rows(self.path)}

    def _repair_tail(self) -> None:
        """End the file with a newline, so a row cut short by a crash stays on its own line
        (ignored by :func:`read_rows`) and the next row starts clean."""
        if self.path.is_file() and self.path.stat().st_size:
            with self.path.open("rb+") as fh:
                fh.seek(-1, os.SEEK_END)
                if fh.read(1) != b"\n":
                    fh.write(b"\n")

    def append(self, row: Mapping[str, Any]) -> bool:
        """Append one row (flush + fsync); False when its key is already recorded."""
        key = str(row["key"])
        if key in self.keys:
            return False
        line = json.dumps(row, sort_keys=True, allow_nan=False, default=_plain) + "\n"
        with self.path.open("a", encoding="utf-8") as fh:
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())
        self.keys.add(key)
        return True


def _plain(value: object) -> object:
    """JSON fallback for numpy scalars and tuples the rows may hold."""
    if hasattr(value, "item"):
        return value.item()  # type: ignore[no-any-return, attr-defined]
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def write_transcript(folder: Path | str, key: str,
                     exchanges: Iterable[Mapping[str, Any]]) -> str | None:
    """Write a row's model calls to ``folder/transcripts/<name>`` (replacing a partial one of
    an interrupted earlier try); returns the path relative to ``folder``, None without calls."""
    records = list(exchanges)
    if not records:
        return None
    target = Path(folder) / "transcripts" / transcript_name(key)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_suffix(".tmp")
    with tmp.open("w", encoding="utf-8") as fh:
        for rec in records:
            fh.write(json.dumps(rec, ensure_ascii=False) + "\n")
        fh.flush()
        os.fsync(fh.fileno())
    tmp.replace(target)
    return str(target.relative_to(folder))
