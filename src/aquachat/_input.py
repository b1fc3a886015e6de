r"""Bounded, strict reading of what a user hands the package, and safe printing of it.

Every file aquachat reads from a user -- scenarios, plan files, ``config.yaml``, run folders,
model transcripts -- goes through :func:`read_text_bounded` and then :func:`load_yaml_strict` or
:func:`load_json_strict`; text from a user or a model that the command line prints goes
through :func:`safe_text`. Each refusal is an :class:`InputRejected` naming the source, what was
wrong, the value and the limit; the world, plan and config layers wrap it into their own errors
(``ScenarioError``, ``ConfigError``, ``aquachat.api.InputError``), so the command line exits 2
with one message.

Limits
------
============================  =========================  ========================================
what                          limit                      why
============================  =========================  ========================================
file size                     4 MiB (``--max-input-mb``,  a 50 MB scenario would plan for minutes;
                              ``AQUACHAT_MAX_INPUT_MB``)  at most limit + 1 bytes are ever read
file kind                     regular files only         ``/dev/zero``, ``/dev/urandom``, FIFOs
                                                         and folders never end or block
text encoding                 UTF-8, strict              (a leading byte-order mark is dropped)
nesting (YAML and JSON)       64 collections deep        checked before any recursive step
YAML aliases                  64 per document            a "billion laughs" file dies at once
YAML alias expansion          10 000 nodes in all        nodes the aliases would add if copied
YAML tags                     none (not even ``!!str``)  ``!!python/...`` and custom types
YAML mapping keys             plain scalars, no          a duplicate is refused with its path
                              duplicates, no ``<<``      and both lines
JSON                          one document               trailing text refused (line, column);
                                                         duplicate keys refused with the path;
                                                         NaN, Infinity, 1e999 refused
============================  =========================  ========================================

"MB" in ``--max-input-mb`` and ``AQUACHAT_MAX_INPUT_MB`` means MiB (2**20 bytes). The limit in
force is, first found: the ``max_bytes`` argument, :func:`input_size_limit` (the command line's
``--max-input-mb``), the environment variable, 4 MiB.

YAML 1.1's boolean words (``yes``, ``on``) load as booleans, as the YAML 1.1 safe loader reads
them; the world's strict models refuse a boolean where a number belongs.

It imports nothing of aquachat: the lowest layer, beside ``_lazy``.
"""

from __future__ import annotations

import errno
import json
import math
import os
import re
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from itertools import accumulate
from typing import Any, Literal

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.events import (
    AliasEvent,
    CollectionStartEvent,
    ScalarEvent,
)
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode
from yaml.parser import Parser
from yaml.reader import Reader
from yaml.resolver import Resolver
from yaml.scanner import Scanner

__all__ = [
    "DEFAULT_MAX_INPUT_BYTES",
    "MAX_INPUT_ENV",
    "MAX_NESTING_DEPTH",
    "MAX_YAML_ALIASES",
    "MAX_YAML_ALIAS_NODES",
    "MIB",
    "InputRejected",
    "decode_utf8",
    "input_size_limit",
    "load_json_file",
    "load_json_strict",
    "load_yaml_file",
    "load_yaml_strict",
    "max_input_bytes",
    "megabytes",
    "read_bytes_bounded",
    "read_text_bounded",
    "safe_text",
]

MIB = 1 << 20
"""Bytes in one MiB (what ``--max-input-mb`` calls a MB)."""
DEFAULT_MAX_INPUT_BYTES = 4 * MIB
"""Largest file read by default, bytes."""
MAX_INPUT_ENV = "AQUACHAT_MAX_INPUT_MB"
"""Environment variable that sets the file size limit, in MiB."""
MAX_NESTING_DEPTH = 64
"""Deepest nesting of collections (lists, mappings) in a YAML or JSON document."""
MAX_YAML_ALIASES = 64
"""Most aliases (``*name``) one YAML document may use."""
MAX_YAML_ALIAS_NODES = 10_000
"""Most nodes the aliases of one YAML document may add, counted as if each were copied."""

_LIMIT: ContextVar[int | None] = ContextVar("aquachat_max_input_bytes", default=None)


Stage = Literal["read", "yaml", "json", "shape", "limit"]


class InputRejected(ValueError):
    """Input refused before or while it was read.

    The message is ``cannot read <what> <source>: <problem>`` (stage ``"read"``),
    ``<what> <source> is not valid YAML: <problem>`` (``"yaml"``, likewise ``"json"``),
    ``<what> <source>: <problem>`` (``"shape"``: valid, but not the kind of document expected)
    or ``<problem>`` (``"limit"``: a bad limit setting; the problem names it).

    Attributes
    ----------
    source : str
        The file (or ``builtin:ID``, an option, an environment variable) the input came from.
    problems : list of str
        What is wrong, where (field path, line, column), the value and the limit.
    stage : {"read", "yaml", "json", "shape", "limit"}
        Reading the file, decoding YAML or JSON, the document's shape, or the limit itself.
    what : str
        What the input is (``"scenario file"``, ``"plan file"``).
    """

    def __init__(self, source: str, problems: list[str], *, stage: Stage = "read",
                 what: str = "input") -> None:
        self.source = source
        self.problems = list(problems)
        self.stage = stage
        self.what = what
        lead = {"read": f"cannot read {what} {source}: ", "limit": "",
                "shape": f"{what} {source}: ",
                "yaml": f"{what} {source} is not valid YAML: ",
                "json": f"{what} {source} is not valid JSON: "}[stage]
        super().__init__(lead + "; ".join(self.problems))


# ----------------------------------------------------------------------------------- limits
def megabytes(value: float | str, *, what: str = "--max-input-mb") -> int:
    """A size limit given in MiB, as bytes.

    Parameters
    ----------
    value : float or str
        The limit, MiB (2**20 bytes); a finite number > 0.
    what : str
        Where the value came from, for the message.

    Raises
    ------
    InputRejected
        For a value that is not a finite number > 0.
    """
    try:
        mb = float(value)
    except (TypeError, ValueError):
        mb = math.nan
    if isinstance(value, bool) or not math.isfinite(mb) or mb <= 0:
        raise InputRejected(what, [f"{what}: value {value!r} must be a number of MiB > 0"],
                            stage="limit")
    return max(1, int(mb * MIB))


@contextmanager
def input_size_limit(max_bytes: int | None) -> Iterator[None]:
    """Within the block, :func:`read_text_bounded` reads files up to ``max_bytes`` bytes
    (None: keep the limit in force). The command line's ``--max-input-mb`` uses it."""
    token = _LIMIT.set(max_bytes if max_bytes is not None else _LIMIT.get())
    try:
        yield
    finally:
        _LIMIT.reset(token)


def max_input_bytes(max_bytes: int | None = None) -> int:
    """The file size limit in force, bytes: ``max_bytes``, else :func:`input_size_limit`'s,
    else ``$AQUACHAT_MAX_INPUT_MB`` MiB, else :data:`DEFAULT_MAX_INPUT_BYTES`.

    Raises
    ------
    InputRejected
        For a limit that is not a positive number (the environment variable named).
    """
    if max_bytes is None:
        max_bytes = _LIMIT.get()
    if max_bytes is None:
        env = os.environ.get(MAX_INPUT_ENV, "").strip()
        return megabytes(env, what=MAX_INPUT_ENV) if env else DEFAULT_MAX_INPUT_BYTES
    if isinstance(max_bytes, bool) or not isinstance(max_bytes, int) or max_bytes < 1:
        raise InputRejected("max_bytes", [f"max_bytes: value {max_bytes!r} must be an integer "
                                          ">= 1"], stage="limit")
    return max_bytes


def _size(n: int) -> str:
    """``52,428,800 bytes (50 MiB)``."""
    mib = n / MIB
    return f"{n:,} bytes" + (f" ({mib:.3g} MiB)" if n >= MIB // 10 else "")


# ------------------------------------------------------------------------------------- files
_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a pipe (FIFO)"),
          (stat.S_ISSOCK, "a socket"))


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def _open_error(err: OSError) -> str:
    if err.errno == errno.ENOENT:
        return "no such file"
    if err.errno == errno.EACCES:
        return "permission denied"
    if err.errno == errno.EISDIR:
        return "is a folder, not a file"
    return f"cannot open it: {err.strerror or err}"


def read_text_bounded(path: str | os.PathLike[str], *, what: str,
                      max_bytes: int | None = None) -> str:
    """The UTF-8 text of a regular file no larger than the size limit.

    :func:`read_bytes_bounded`, then strict UTF-8 decoding: a leading byte-order mark is
    dropped; any other byte that is not UTF-8 is refused with its offset and line.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    what : str
        What the file is, for messages (``"scenario file"``, ``"plan file"``).
    max_bytes : int, optional
        Size limit, bytes (default: :func:`max_input_bytes`).

    Returns
    -------
    str
        The text.

    Raises
    ------
    InputRejected
        ``cannot read <what> <path>: <why>`` (kind of file, size and limit, the first bad
        byte).
    """
    data = read_bytes_bounded(path, what=what, max_bytes=max_bytes)
    return decode_utf8(data, source=os.fspath(path), what=what)


def read_bytes_bounded(path: str | os.PathLike[str], *, what: str,
                       max_bytes: int | None = None) -> bytes:
    """The bytes of a regular file no larger than the size limit.

    The file is opened without blocking and checked with ``fstat`` before anything is read:
    folders, devices (``/dev/zero``, ``/dev/urandom``), pipes and sockets are refused, and so
    is a file whose size is over the limit. At most limit + 1 bytes are read (a file that grows
    while it is read is refused too, never read whole).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    what : str
        What the file is, for messages.
    max_bytes : int, optional
        Size limit, bytes (default: :func:`max_input_bytes`).

    Raises
    ------
    InputRejected
        ``cannot read <what> <path>: <why>`` (missing, kind of file, size and limit).
    """
    p = os.fspath(path)
    limit = max_input_bytes(max_bytes)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except OSError as err:
        raise InputRejected(p, [_open_error(err)], what=what) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise InputRejected(p, [f"it is {_kind(info.st_mode)}, not a regular file; only "
                                    "regular files are read"], what=what)
        if info.st_size > limit:
            raise InputRejected(p, [_too_big(_size(info.st_size), limit)], what=what)
        data = _read_at_most(fd, limit + 1)
    except OSError as err:
        raise InputRejected(p, [str(err.strerror or err)], what=what) from None
    finally:
        os.close(fd)
    if len(data) > limit:
        raise InputRejected(p, [_too_big(f"more than {_size(limit)} (it grew while being "
                                         "read)", limit)], what=what)
    return data


def _too_big(size: str, limit: int) -> str:
    return (f"size {size} is over the input size limit of {_size(limit)}; raise it with "
            f"--max-input-mb or ${MAX_INPUT_ENV}")


def _read_at_most(fd: int, n: int) -> bytes:
    chunks: list[bytes] = []
    left = n
    while left > 0:
        chunk = os.read(fd, min(left, MIB))
        if not chunk:
            break
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def decode_utf8(data: bytes, *, source: str, what: str = "input") -> str:
    """Bytes as UTF-8 text, strictly (a leading byte-order mark dropped).

    Raises
    ------
    InputRejected
        Naming the first byte that is not UTF-8, its offset and line.
    """
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        bad = data[err.start:err.start + 1].hex()
        raise InputRejected(source, [f"not UTF-8 text: byte 0x{bad} at offset {err.start} "
                                     f"(line {line}): {err.reason}"], what=what) from None


# -------------------------------------------------------------------------------------- YAML
_YAML_TAG_PREFIX = "tag:yaml.org,2002:"
_MERGE_TAG = _YAML_TAG_PREFIX + "merge"


def _shown_tag(tag: str) -> str:
    return "!!" + tag[len(_YAML_TAG_PREFIX):] if tag.startswith(_YAML_TAG_PREFIX) else tag


def _path_text(path: list[str | int]) -> str:
    """``cages[2].radius``; a path of more than 12 parts keeps its first and last 5."""
    if len(path) > 12:
        return f"{_path_text(path[:5])}...{_path_text(path[-5:])}"
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else ("." if out else "") + str(part)
    return out or "(top level)"


def _path_step(parent: Node | None, index: Any) -> str | int | None:
    """The path element of a child node: its index in a list, its key in a mapping (None for
    the root and for mapping keys themselves)."""
    if isinstance(parent, SequenceNode):
        return int(index)
    if isinstance(parent, MappingNode) and isinstance(index, ScalarNode):
        return str(index.value)
    return None


class _Refusal(Exception):
    """Raised inside the loader; :func:`load_yaml_strict` turns it into InputRejected."""


class _StrictComposer(Composer):
    """PyYAML's composer with aquachat's limits: no tags, few aliases (and a bounded
    expansion), no recursive aliases, plain scalar keys without duplicates or merges, bounded
    nesting. The checks run while the document is composed, before anything is built."""

    def init_limits(self) -> None:
        self.path: list[str | int] = []
        self.depth = 0
        self.aliases = 0
        self.alias_nodes = 0
        self.open_anchors: set[str] = set()
        self.sizes: dict[int, int] = {}

    def refuse(self, problem: str, event: Any) -> _Refusal:
        mark = event.start_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}"
        return _Refusal(f"{_path_text(self.path)}: {problem} ({where})")

    def tree_size(self, node: Node) -> int:
        """Nodes in ``node`` with every alias counted as a copy (memoised per node)."""
        known = self.sizes.get(id(node))
        if known is not None:
            return known
        size = 1
        if isinstance(node, SequenceNode):
            size += sum(self.tree_size(child) for child in node.value)
        elif isinstance(node, MappingNode):
            size += sum(self.tree_size(k) + self.tree_size(v) for k, v in node.value)
        self.sizes[id(node)] = size
        return size

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        step = _path_step(parent, index)
        if step is not None:
            self.path.append(step)
        node = self.compose_checked(self.peek_event(), parent, index)
        if step is not None:
            self.path.pop()
        return node

    def compose_checked(self, event: Any, parent: Node | None, index: Any) -> Node:
        """:meth:`Composer.compose_node` after the checks of one node."""
        if isinstance(parent, MappingNode) and index is None and not isinstance(event,
                                                                                ScalarEvent):
            raise self.refuse("a mapping key must be a plain scalar (text or a number), "
                              "not a list, a mapping or an alias", event)
        if isinstance(event, AliasEvent):
            return self.compose_alias(event, parent, index)
        tag = getattr(event, "tag", None)
        if tag is not None:
            raise self.refuse(f"explicit YAML tag {_shown_tag(tag)!r} is not allowed (no "
                              "tags are read, not even standard ones)", event)
        nested = isinstance(event, CollectionStartEvent)
        if nested:
            self.depth += 1
            if self.depth > MAX_NESTING_DEPTH:
                raise self.refuse(f"nesting deeper than {MAX_NESTING_DEPTH} levels", event)
        if event.anchor is not None:
            self.open_anchors.add(event.anchor)
        node = super().compose_node(parent, index)
        self.open_anchors.discard(event.anchor)
        self.depth -= nested
        return node

    def compose_alias(self, event: AliasEvent, parent: Node | None, index: Any) -> Node:
        self.aliases += 1
        if self.aliases > MAX_YAML_ALIASES:
            raise self.refuse(f"more than {MAX_YAML_ALIASES} aliases (*{event.anchor}); "
                              "aliases are limited so a small file cannot expand into a huge "
                              "document", event)
        if event.anchor in self.open_anchors:
            raise self.refuse(f"alias *{event.anchor} refers to a node that contains it "
                              "(a recursive document)", event)
        target = self.anchors.get(event.anchor)
        if target is not None:
            self.alias_nodes += self.tree_size(target)
            if self.alias_nodes > MAX_YAML_ALIAS_NODES:
                raise self.refuse(f"the aliases expand to more than {MAX_YAML_ALIAS_NODES:,} "
                                  f"nodes (at *{event.anchor}, {self.alias_nodes:,} so far)",
                                  event)
        return super().compose_node(parent, index)

    def compose_mapping_node(self, anchor: str | None) -> MappingNode:
        node: MappingNode = super().compose_mapping_node(anchor)
        seen: dict[Any, ScalarNode] = {}
        for key_node, _ in node.value:
            if key_node.tag == _MERGE_TAG:
                raise self.refuse("merge keys (<<) are not allowed", key_node)
            first = seen.setdefault(self.construct_object(key_node), key_node)
            if first is not key_node:
                where = _path_text([*self.path, str(key_node.value)])
                lines = (first.start_mark.line + 1, key_node.start_mark.line + 1)
                at = (f"lines {lines[0]} and {lines[1]}" if lines[0] != lines[1]
                      else f"twice on line {lines[0]}")
                raise _Refusal(f"{where}: duplicate key {key_node.value!r} ({at}); each key may "
                               "appear once")
        return node


try:  # libyaml's parser (C) gives the events, the composer above checks them: ~6x faster
    from yaml._yaml import CParser as _LibyamlParser

    _PARSER: tuple[type, ...] = (_LibyamlParser,)
except ImportError:  # pragma: no cover - PyYAML without libyaml: its pure-Python parser
    _PARSER = (Reader, Scanner, Parser)


class _StrictLoader(_StrictComposer, SafeConstructor, Resolver, *_PARSER):  # type: ignore[misc]
    """A parser's events (libyaml's when installed), the strict composer, the safe
    constructor and YAML 1.1's implicit types."""

    def __init__(self, stream: str) -> None:
        if _PARSER[0] is Reader:  # pragma: no cover
            Reader.__init__(self, stream)
            Scanner.__init__(self)
            Parser.__init__(self)
        else:
            _PARSER[0].__init__(self, stream)
        _StrictComposer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        self.init_limits()


def load_yaml_strict(text: str, *, source: str, what: str = "document") -> Any:
    """Decode one YAML document with the limits of this module (no tags, at most
    :data:`MAX_YAML_ALIASES` aliases expanding to at most :data:`MAX_YAML_ALIAS_NODES`
    nodes, no duplicate or merge keys, nesting at most :data:`MAX_NESTING_DEPTH`).

    Parameters
    ----------
    text : str
        The document.
    source : str
        Where it came from, for messages.
    what : str
        What it is, for messages (``"scenario file"``).

    Returns
    -------
    Any
        Plain data (dict, list, str, int, float, bool, None, dates); None for an empty text.

    Raises
    ------
    InputRejected
        With the field path, line and column of the first problem.
    """
    if not isinstance(text, str):
        raise InputRejected(source, [f"expected text, got {type(text).__name__}"],
                            stage="yaml", what=what)
    loader = _StrictLoader(text)
    try:
        return loader.get_single_data()
    except _Refusal as err:
        problem = str(err)
    except yaml.YAMLError as err:
        problem = _yaml_message(err)
    except (ValueError, OverflowError, TypeError) as err:  # e.g. an int of 5000 digits
        problem = str(err)
    finally:
        loader.dispose()
    raise InputRejected(source, [problem], stage="yaml", what=what)


def _yaml_message(err: yaml.YAMLError) -> str:
    if isinstance(err, yaml.MarkedYAMLError) and err.problem_mark is not None:
        mark = err.problem_mark
        what = " ".join(x for x in (err.context, err.problem) if x)
        return f"{what} (line {mark.line + 1}, column {mark.column + 1})"
    return str(err).replace("\n", " ")


def load_yaml_file(path: str | os.PathLike[str], *, what: str,
                   max_bytes: int | None = None) -> Any:
    """:func:`read_text_bounded` then :func:`load_yaml_strict` (source: the path)."""
    text = read_text_bounded(path, what=what, max_bytes=max_bytes)
    return load_yaml_strict(text, source=os.fspath(path), what=what)


# -------------------------------------------------------------------------------------- JSON
_JSON_STRING = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"', re.DOTALL)
_NOT_BRACKET = re.compile(r"[^\[\]{}]+")
_JSON_TOKEN = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"|[\[\]{}]', re.DOTALL)
_STEP = {"[": 1, "{": 1, "]": -1, "}": -1}


def _line_col(text: str, pos: int) -> str:
    line = text.count("\n", 0, pos) + 1
    return f"line {line}, column {pos - (text.rfind(chr(10), 0, pos) + 1) + 1}"


def _check_json_depth(text: str) -> str | None:
    """The problem if the nesting is deeper than :data:`MAX_NESTING_DEPTH` (a bracket scan,
    strings skipped, before the recursive decoder sees the text), else None."""
    if text.count("[") + text.count("{") <= MAX_NESTING_DEPTH:
        return None
    brackets = _NOT_BRACKET.sub("", _JSON_STRING.sub("", text))
    if not brackets or max(accumulate(map(_STEP.__getitem__, brackets))) <= MAX_NESTING_DEPTH:
        return None
    depth = 0
    for m in _JSON_TOKEN.finditer(text):
        depth += _STEP.get(m.group(), 0)
        if depth > MAX_NESTING_DEPTH:
            return f"nesting deeper than {MAX_NESTING_DEPTH} levels ({_line_col(text, m.start())})"
    return f"nesting deeper than {MAX_NESTING_DEPTH} levels"


class _JsonRefusal(ValueError):
    """A NaN/Infinity constant or a non-finite number met by the decoder."""


def _refuse_constant(name: str) -> Any:
    raise _JsonRefusal(f"{name} is not allowed (JSON numbers are finite)")


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _JsonRefusal(f"number {text[:40]} is out of range (not a finite float)")
    return value


def _path_to(doc: Any, target: int, path: list[str | int]) -> list[str | int] | None:
    """The path of the object whose ``id`` is ``target`` inside ``doc``."""
    if id(doc) == target:
        return path
    items = doc.items() if isinstance(doc, dict) else enumerate(doc) if isinstance(
        doc, list) else ()
    for k, v in items:
        if isinstance(v, dict | list):
            found = _path_to(v, target, [*path, k])
            if found is not None:
                return found
    return None


def load_json_strict(text: str, *, source: str, what: str = "document") -> Any:
    """Decode exactly one JSON document, strictly.

    Nesting deeper than :data:`MAX_NESTING_DEPTH` is refused by a bracket scan before decoding
    (so ``[`` x 100 000 never reaches Python's recursion limit); text after the document,
    duplicate keys (with their path), ``NaN``/``Infinity`` and numbers out of float range are
    refused.

    Parameters
    ----------
    text : str
        The document.
    source : str
        Where it came from, for messages.
    what : str
        What it is, for messages (``"plan file"``).

    Returns
    -------
    Any
        Plain data (dict, list, str, int, float, bool, None).

    Raises
    ------
    InputRejected
        With the line and column (or the key path) of the first problem.
    """
    problem = (f"expected text, got {type(text).__name__}" if not isinstance(text, str)
               else _check_json_depth(text))
    if problem is not None:
        raise InputRejected(source, [problem], stage="json", what=what)
    duplicates: list[tuple[int, str]] = []

    def pairs(items: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in items:
            if k in out:
                duplicates.append((id(out), k))
            out[k] = v
        return out

    try:
        doc = _json_decoder(pairs).decode(text)
    except json.JSONDecodeError as err:
        problem = _json_message(err)
    except (ValueError, RecursionError) as err:  # NaN, 1e999, an int of more than 4300 digits
        problem = str(err)
    else:
        if not duplicates:
            return doc
        where, key = duplicates[0]
        path = _path_to(doc, where, []) or []
        problem = (f"{_path_text([*path, key])}: duplicate key {key!r}; each key may appear "
                   "once in a JSON object")
    raise InputRejected(source, [problem], stage="json", what=what)


def _json_decoder(pairs: Any) -> json.JSONDecoder:
    return json.JSONDecoder(object_pairs_hook=pairs, parse_constant=_refuse_constant,
                             parse_float=_finite_float)


def _json_message(err: json.JSONDecodeError) -> str:
    where = f"line {err.lineno}, column {err.colno}"
    if err.msg == "Extra data":
        return (f"text after the JSON document ({where}); exactly one JSON document is read, "
                "nothing before or after it")
    if not err.doc.strip():
        return "it is empty; expected one JSON document"
    return f"{err.msg} ({where})"


def load_json_file(path: str | os.PathLike[str], *, what: str,
                   max_bytes: int | None = None) -> Any:
    """:func:`read_text_bounded` then :func:`load_json_strict` (source: the path)."""
    text = read_text_bounded(path, what=what, max_bytes=max_bytes)
    return load_json_strict(text, source=os.fspath(path), what=what)


# ------------------------------------------------------------------------------------ output
def _escape(ch: str) -> str:
    code = ord(ch)
    if code < 0x100:
        return f"\\x{code:02x}"
    if code < 0x10000:
        return f"\\u{code:04x}"
    return f"\\U{code:08x}"


def _safe_line(s: str) -> str:
    if s.isprintable():
        return s
    return "".join(ch if ch.isprintable() else _escape(ch) for ch in s)


def safe_text(s: object, *, multiline: bool = False) -> str:
    r"""A printable form of any text from a user or a model, for a terminal.

    Every character Python does not call printable is written as an escape (``\x1b``,
    ``\u202e``, ``\ud800``): control characters (terminal escape sequences), lone surrogates
    (which no encoder can write), bidirectional overrides and isolates, zero-width and other
    format characters, line and paragraph separators, unassigned code points.

    Parameters
    ----------
    s : object
        The text (anything else is shown with ``str``).
    multiline : bool
        Keep ``\n`` line breaks (tabs too); otherwise they are escaped as well.

    Returns
    -------
    str
        Text that encodes to UTF-8 and prints as what it says.
    """
    text = s if isinstance(s, str) else _str_of(s)
    if not multiline:
        return _safe_line(text)
    return "\n".join("\t".join(_safe_line(part) for part in line.split("\t"))
                     for line in text.split("\n"))


def _str_of(obj: object) -> str:
    try:
        return str(obj)
    except Exception:  # a broken __str__ must not break the printing
        return f"<{type(obj).__name__}>"

