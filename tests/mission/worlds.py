"""Small worlds of the mission tests (imported directly: tests/mission is on sys.path); the
definitions live in ``tests/_worlds.py``, shared with the other test folders."""

from __future__ import annotations

from _worlds import tiny_world

__all__ = ["tiny_world"]
