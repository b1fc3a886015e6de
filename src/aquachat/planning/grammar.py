r"""Reading plans: a grammar for the paper's action call strings, and a tolerant document reader.

Nothing here evaluates its input: call strings are read by a small hand-written tokenizer and a
recursive-descent parser; JSON text is decoded with :func:`json.loads` (which builds only plain
data) and then checked field by field. ``eval``, ``exec``, ``compile``, ``ast.literal_eval`` and
pickle are never used.

Action grammar (EBNF)
---------------------
Whitespace (spaces, tabs, newlines) may appear between any two tokens. ::

    action      = call | object ;
    call        = ( "move_to" | "inspect_net" ) , "(" , [ arguments ] , ")" ;
    arguments   = positional , { "," , positional } , [ "," , keywords ] , [ "," ]
                | keywords , [ "," ] ;
    positional  = string | object ;         (* at most: target, then one parameter object *)
    keywords    = keyword , { "," , keyword } ;
    keyword     = name , "=" , value ;      (* target=..., x=..., direction=... *)
    object      = "{" , [ pair , { "," , pair } , [ "," ] ] , "}" ;
    pair        = ( string | name ) , ":" , value ;
    value       = string | number ;
    string      = "'" , { char - "'" | escape } , "'"
                | '"' , { char - '"' | escape } , '"' ;
    escape      = "\" , ( "\" | "'" | '"' | "/" | "n" | "t" | "r" | "u" , 4 * hexdigit ) ;
    number      = [ "+" | "-" ] , ( digits , [ "." , [ digits ] ] | "." , digits ) ,
                  [ ( "e" | "E" ) , [ "+" | "-" ] , digits ] ;
    name        = ( letter | "_" ) , { letter | digit | "_" } ;

So all of these are the same action::

    move_to('cage_1', {'x': 3.0, 'y': 0.0, 'z': 0.0})
    move_to( "cage_1" , { "z": 0, "x": +3e0, "y": -0.0, } , )
    move_to('cage_1', x=3, y=0, z=0)
    move_to(target='cage_1', x=3, y=0, z=0)
    {"action": "move_to", "target": "cage_1", "x": 3, "y": 0, "z": 0}

Besides the grammar, each action has a schema:

* ``move_to``: target (a non-empty string), ``x``, ``y``, ``z`` (finite numbers);
* ``inspect_net``: target, ``direction`` and ``method`` (strings), ``distance`` (finite number).

Every key is required, none other is allowed, each at most once, in any order. The object form
also needs ``"action"`` (``"move_to"`` or ``"inspect_net"``) and ``"target"``. A string
starting with ``{`` is read as the object form with the same tokenizer (so single quotes work
there too). Numbers are always read as ``float``; a number whose value overflows (``1e999``), and
the names ``nan``/``inf``/``infinity`` (any case, any sign), are rejected as non-finite; ``true``,
``false``, ``null``, ``None`` and any other bare name are not values. Whether the *values* make
sense (known target, direction spelled right, distance 3) is the validator's job, not this one's.

Anything else -- an unknown function, a missing or unknown key, a wrong type, a nested call, an
expression such as ``1+2`` or ``__import__('os')``, trailing text -- raises
:class:`ActionSyntaxError`, whose message gives the column (1-based; ``line L, column C`` for
multi-line text) and what was expected there.

Document level
--------------
Plan *files* (``aquachat validate``/``simulate``, ``aquachat.validate(path)``) and plan text
given to the API are read strictly by :func:`load_plan_document`: exactly one JSON document,
an object, within the input limits of :mod:`aquachat._input` (size, nesting, no duplicate keys,
no ``NaN``); anything else is refused with one message (the CLI exits 2). Nothing is looked for
inside prose there.

:func:`read_plan` is the tolerant reader of the *model-reply path* (``aquachat.llm.reply``,
which also names the wrapping as a form finding fed back to the model) and of documents already
decoded. It takes a decoded JSON object (``dict``), JSON text (``str``) or UTF-8 ``bytes``. For
text it tries, in order: the whole text as JSON; the first fenced block
(```` ```json ... ``` ```` or a bare ```` ``` ````) that decodes to a JSON object; the longest
JSON object embedded in surrounding prose. This extraction of JSON from prose is for a model's
replies only; a user's plan file never goes through it. ``PlanRead.wrapper`` says which
(``"none"``, ``"fence"``, ``"prose"``; ``"object"`` for an already-decoded object); the wrapping
itself is not an issue. JSON's ``NaN``/``Infinity`` are reported as issues where they occur;
duplicate keys are reported (the last value is kept, as in JSON).

The document is ``{rov_id: {"Plan": [...], "BatteryStatus": ..., "ThrusterStatus": ...}}``.
Every ROV key is kept (an ROV whose entry is broken keeps the actions that parse, in order); each
problem becomes a :class:`SyntaxIssue` (with the action index where it is about an action).
Unknown per-ROV keys and a missing ``Plan`` are issues. ``BatteryStatus`` and ``ThrusterStatus``
are kept verbatim when they are strings; a number as ``BatteryStatus`` is converted with
:func:`format_battery_status` (``15 -> "15%"``, no issue); any other value (a number as
``ThrusterStatus``, ``null``, a list, ...) is an issue and the status is ``None``. A missing
status is ``None`` without an issue (the validator's soft rule reports it). :func:`read_plan`
never raises, whatever it is given; :func:`parse_plan` is the strict variant.
"""

from __future__ import annotations

import json
import math
import numbers
import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, NamedTuple

from aquachat._input import InputRejected, decode_utf8, load_json_strict
from aquachat.planning.plan import (
    Action,
    InspectNet,
    MoveTo,
    Plan,
    RovPlan,
)

__all__ = [
    "ACTION_NAMES",
    "MAX_DOCUMENT_CHARS",
    "ActionSyntaxError",
    "PlanRead",
    "PlanSyntaxError",
    "SyntaxIssue",
    "dumps_plan",
    "format_battery_status",
    "format_thruster_status",
    "load_plan_document",
    "loads_plan",
    "parse_action",
    "parse_battery_status",
    "parse_call",
    "parse_plan",
    "parse_thruster_status",
    "read_plan",
]

#: The two action names of the plan language.
ACTION_NAMES: tuple[str, str] = ("move_to", "inspect_net")

#: Parameter keys of each action (besides the target), in the paper's order.
_PARAMS: dict[str, tuple[str, ...]] = {
    "move_to": ("x", "y", "z"),
    "inspect_net": ("direction", "method", "distance"),
}
_NUMBER_KEYS = frozenset({"x", "y", "z", "distance"})

#: Per-ROV keys of the plan document.
_ROV_KEYS = ("Plan", "BatteryStatus", "ThrusterStatus")

#: Longest text :func:`read_plan` will look at (characters).
MAX_DOCUMENT_CHARS = 2_000_000
_MAX_PROSE_ATTEMPTS = 200
_TEXT_SNIPPET = 300


# --------------------------------------------------------------------------------------------
# errors and results


class ActionSyntaxError(ValueError):
    """An action does not follow the grammar or the action schema.

    Attributes
    ----------
    reason : str
        What is wrong / what was expected, without the location.
    column : int or None
        1-based column in the text (None for an already-decoded object).
    line : int or None
        1-based line (None for an already-decoded object).
    text : str
        The offending action text (or a short rendering of the object).
    """

    def __init__(self, reason: str, *, text: str = "", column: int | None = None,
                 line: int | None = None):
        self.reason = reason
        self.column = column
        self.line = line
        self.text = text
        if column is None:
            where = ""
        elif line is None or line == 1:
            where = f"column {column}: "
        else:
            where = f"line {line}, column {column}: "
        super().__init__(f"{where}{reason}")


@dataclass(frozen=True)
class SyntaxIssue:
    """One problem found while reading a plan document.

    Attributes
    ----------
    rov : str or None
        ROV key the problem belongs to (None for document-level problems).
    index : int or None
        0-based index of the action in that ROV's ``Plan`` list (None when not about an action).
    text : str
        The offending text (truncated), e.g. the action string.
    message : str
        What is wrong, with the column where known.
    """

    rov: str | None
    index: int | None
    text: str
    message: str

    def __str__(self) -> str:
        where = "document" if self.rov is None else self.rov
        if self.index is not None:
            where += f" action {self.index}"
        return f"{where}: {self.message}"

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (for JSON feedback)."""
        return {"rov": self.rov, "index": self.index, "text": self.text, "message": self.message}


class PlanSyntaxError(ValueError):
    """A plan document has syntax problems; ``issues`` lists them all."""

    def __init__(self, issues: Iterable[SyntaxIssue]):
        self.issues: list[SyntaxIssue] = list(issues)
        lines = [f"plan has {len(self.issues)} syntax issue(s):"]
        lines += [f"  - {i}" for i in self.issues]
        super().__init__("\n".join(lines))


@dataclass(frozen=True)
class PlanRead:
    """Result of :func:`read_plan`.

    Attributes
    ----------
    plan : Plan
        Every ROV key of the document, with the actions that parsed.
    issues : list of SyntaxIssue
        Every problem found (empty when the document is clean).
    wrapper : {"none", "fence", "prose", "object"}
        How the JSON object was found: the whole text, a fenced block, embedded in prose, or an
        already-decoded object was given.
    """

    plan: Plan
    issues: list[SyntaxIssue] = field(default_factory=list)
    wrapper: Literal["none", "fence", "prose", "object"] = "none"

    @property
    def ok(self) -> bool:
        """True when there are no issues."""
        return not self.issues

    def issues_for(self, rov: str) -> list[SyntaxIssue]:
        """Issues of one ROV."""
        return [i for i in self.issues if i.rov == rov]

    def to_text(self) -> str:
        """One line per issue (empty string when clean)."""
        return "\n".join(str(i) for i in self.issues)


# --------------------------------------------------------------------------------------------
# tokenizer

_WS = re.compile(r"\s+")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)
_NONFINITE = re.compile(r"[+-]?(?:infinity|inf|nan)(?![A-Za-z0-9_])", re.IGNORECASE)
_NUMBER_TAIL = re.compile(r"[A-Za-z0-9_.]")
_PUNCT = frozenset("(){}[],:=")
# One-pass lexer for the common case (no escapes, no unusual characters); anything it cannot
# take is handed to the exact, lazy _Lexer, which reports errors with their column.
_FAST_TOKEN = re.compile(
    r"""[ \t\r\n]*(?:(?P<p>[(){}\[\],:=])|'(?P<s1>[^'\\\n]*)'|"(?P<s2>[^"\\\n]*)"|"""
    r"""(?P<n>[A-Za-z_][A-Za-z0-9_]*)|"""
    r"""(?P<d>[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)(?![A-Za-z0-9_.]))""",
    re.ASCII,
)
_ESCAPES = {"\\": "\\", "'": "'", '"': '"', "/": "/", "n": "\n", "t": "\t", "r": "\r"}


class _Tok(NamedTuple):  # a tuple: tokens are made by the thousand, frozen dataclasses are slow
    kind: Literal["name", "string", "number", "punct", "end"]
    value: Any
    pos: int  # 0-based offset of the first character
    src: str  # the source characters of the token

    def describe(self) -> str:
        if self.kind == "end":
            return "end of input"
        if self.kind == "punct":
            return f"'{self.value}'"
        if self.kind == "string":
            return f"string {_short(self.src)}"
        return f"{self.kind} {_short(self.src)}"


def _short(s: str, n: int = 40) -> str:
    return s if len(s) <= n else s[: n - 3] + "..."


class _Lexer:
    """Turns an action text into tokens; raises ActionSyntaxError with the column."""

    def __init__(self, text: str):
        self.text = text

    def error(self, reason: str, pos: int) -> ActionSyntaxError:
        line = self.text.count("\n", 0, pos) + 1
        col = pos - (self.text.rfind("\n", 0, pos) + 1) + 1
        return ActionSyntaxError(reason, text=self.text, column=col, line=line)

    def tokens(self) -> Iterator[_Tok]:
        """Tokens, lazily (so an early grammar error is reported before a later bad character);
        ends with an ``end`` token."""
        t = self.text
        i, n = 0, len(t)
        while True:
            m = _WS.match(t, i)
            if m:
                i = m.end()
            if i >= n:
                yield _Tok("end", None, n, "")
                return
            c = t[i]
            if c in _PUNCT:
                yield _Tok("punct", c, i, c)
                i += 1
            elif c in "'\"":
                tok, i = self._string(i)
                yield tok
            elif c in "+-" and (m := _NONFINITE.match(t, i)):
                raise self.error(f"non-finite number {m.group()!r} is not allowed", i)
            elif c.isascii() and (c.isalpha() or c == "_"):
                m = _NAME.match(t, i)
                assert m is not None
                yield _Tok("name", m.group(), i, m.group())
                i = m.end()
            elif (m := _NUMBER.match(t, i)) is not None:
                j = m.end()
                if j < n and _NUMBER_TAIL.match(t, j):
                    raise self.error(
                        f"malformed number {t[i:j + 1]!r}: expected digits, an exponent, "
                        "or a delimiter after the number", i)
                s = m.group()
                v = float(s)
                if not math.isfinite(v):
                    raise self.error(f"number {_short(s)} is out of range (not finite)", i)
                yield _Tok("number", v, i, s)
                i = j
            else:
                raise self.error(
                    f"unexpected character {c!r}: expected a name, a string, a number or one "
                    "of ( ) { } , : =", i)

    def _string(self, i: int) -> tuple[_Tok, int]:
        t = self.text
        q = t[i]
        j = i + 1
        buf: list[str] = []
        n = len(t)
        while j < n:
            c = t[j]
            if c == q:
                return _Tok("string", "".join(buf), i, t[i:j + 1]), j + 1
            if c == "\n":
                break
            if c == "\\":
                if j + 1 >= n:
                    break
                e = t[j + 1]
                if e in _ESCAPES:
                    buf.append(_ESCAPES[e])
                    j += 2
                    continue
                if e == "u" and re.fullmatch(r"[0-9A-Fa-f]{4}", t[j + 2:j + 6] or ""):
                    buf.append(chr(int(t[j + 2:j + 6], 16)))
                    j += 6
                    continue
                raise self.error(
                    f"unknown escape {t[j:j + 2]!r} in string: expected one of "
                    "\\\\ \\' \\\" \\/ \\n \\t \\r \\uXXXX", j)
            buf.append(c)
            j += 1
        raise self.error(f"unterminated string: expected closing {q}", i)


# --------------------------------------------------------------------------------------------
# parser


def _fast_tokens(t: str) -> list[_Tok] | None:
    """All tokens of ``t`` via :data:`_FAST_TOKEN`, or None when the text needs the full lexer."""
    out: list[_Tok] = []
    pos, n = 0, len(t)
    match = _FAST_TOKEN.match
    while True:
        m = match(t, pos)
        if m is None:
            rest = t[pos:]
            if rest.strip(" \t\r\n"):
                return None
            out.append(_Tok("end", None, n, ""))
            return out
        kind = m.lastgroup
        start = m.start(kind) - (kind == "s1" or kind == "s2")  # strings: include the quote
        src = t[start:m.end()]
        if kind == "p":
            out.append(_Tok("punct", src, start, src))
        elif kind == "n":
            out.append(_Tok("name", src, start, src))
        elif kind == "d":
            v = float(src)
            if not math.isfinite(v):
                return None
            out.append(_Tok("number", v, start, src))
        else:
            out.append(_Tok("string", src[1:-1], start, src))
        pos = m.end()


class _LazyTokens:
    """Indexable view of a token iterator, filled on demand."""

    def __init__(self, it: Iterator[_Tok]):
        self._it = it
        self._buf: list[_Tok] = []

    def __getitem__(self, k: int) -> _Tok:
        while len(self._buf) <= k:
            if self._buf and self._buf[-1].kind == "end":
                return self._buf[-1]
            self._buf.append(next(self._it))
        return self._buf[k]


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.lexer = _Lexer(text)
        # Fast path: lex the whole text at once into a list (padded with end tokens so a
        # look-ahead past the end reads "end"). Text the one-pass lexer cannot take goes to the
        # lazy lexer, so a grammar error before a bad character is still the one reported.
        self.toks: list[_Tok] | _LazyTokens
        toks = _fast_tokens(text)
        if toks is None:
            self.toks = _LazyTokens(self.lexer.tokens())
        else:
            self.toks = toks + [toks[-1], toks[-1]]
        self.k = 0

    # helpers
    @property
    def tok(self) -> _Tok:
        return self.toks[self.k]

    def error(self, reason: str, tok: _Tok | None = None) -> ActionSyntaxError:
        return self.lexer.error(reason, (tok or self.tok).pos)

    def expected(self, what: str, tok: _Tok | None = None) -> ActionSyntaxError:
        tok = tok or self.tok
        return self.error(f"expected {what}, found {tok.describe()}", tok)

    def is_punct(self, c: str) -> bool:
        return self.tok.kind == "punct" and self.tok.value == c

    def eat(self, c: str, what: str | None = None) -> _Tok:
        if not self.is_punct(c):
            raise self.expected(what or f"'{c}'")
        t = self.tok
        self.k += 1
        return t

    # grammar
    def action(self) -> Action:
        t = self.tok
        if t.kind == "punct" and t.value == "{":
            pairs, close_tok = self.object()
            self.end()
            return _build_from_object(pairs, self, close_tok)
        if t.kind != "name":
            raise self.expected("an action name ('move_to' or 'inspect_net') or '{'")
        if t.value not in ACTION_NAMES:
            raise self.error(
                f"unknown action {t.value!r}: expected 'move_to' or 'inspect_net'", t)
        self.k += 1
        name = t.value
        self.eat("(", f"'(' after {name}")
        target, params, close = self.arguments(name)
        self.end()
        return _build(name, target, params, self, close)

    def end(self) -> None:
        what = "end of action (nothing may follow it)"
        try:
            tok = self.tok
        except ActionSyntaxError as e:  # a character the tokenizer rejects
            raise ActionSyntaxError(f"expected {what}, found unexpected text", text=self.text,
                                    column=e.column, line=e.line) from None
        if tok.kind != "end":
            raise self.expected(what)

    def arguments(self, name: str) -> tuple[tuple[str, _Tok] | None,
                                             dict[str, tuple[Any, _Tok, _Tok]], _Tok]:
        """Parse up to ')'; returns (target, params, the token closing the parameters: the
        parameter object's '}' or the call's ')')."""
        target: tuple[str, _Tok] | None = None
        params: dict[str, tuple[Any, _Tok, _Tok]] = {}
        have_object = False
        close = self.tok
        keywords = False
        while not self.is_punct(")"):
            t = self.tok
            if t.kind == "name" and self.toks[self.k + 1].kind == "punct" and \
                    self.toks[self.k + 1].value == "=":
                keywords = True
                if have_object:
                    raise self.error(
                        "keyword arguments cannot be mixed with a parameter object", t)
                self.k += 2
                vtok = self.tok
                value = self.value(f"keyword {t.value!r}")
                if t.value == "target":
                    if target is not None:
                        raise self.error("duplicate argument 'target'", t)
                    target = (value, vtok)
                else:
                    _add_param(params, t.value, value, vtok, t, self)
            elif keywords:
                raise self.expected("a keyword argument (name=value) or ')'")
            elif t.kind == "string" and target is None:
                target = (t.value, t)
                self.k += 1
            elif self.is_punct("{") and target is not None and not have_object:
                pairs, close = self.object()
                for key, (value, ktok, vtok) in pairs.items():
                    if key == "target":
                        raise self.error(
                            "the target goes before the parameter object, not inside it", ktok)
                    _add_param(params, key, value, vtok, ktok, self)
                have_object = True
            elif target is None:
                raise self.expected(f"the target string of {name} (e.g. 'cage_1')")
            elif have_object:
                raise self.expected("')'")
            else:
                raise self.expected(
                    "a parameter object {...} or keyword arguments (name=value)")
            if self.is_punct(","):
                self.k += 1
            elif not self.is_punct(")"):
                raise self.expected("',' or ')'")
        if not have_object:
            close = self.tok
        self.k += 1
        return target, params, close

    def object(self) -> tuple[dict[str, tuple[Any, _Tok, _Tok]], _Tok]:
        """Parse ``{ key: value, ... }``; returns key -> (value, key token, value token), and
        the closing brace."""
        self.eat("{")
        pairs: dict[str, tuple[Any, _Tok, _Tok]] = {}
        while not self.is_punct("}"):
            ktok = self.tok
            if ktok.kind not in ("string", "name"):
                raise self.expected("a key (string) or '}'")
            self.k += 1
            self.eat(":", f"':' after key {ktok.src}")
            vtok = self.tok
            value = self.value(f"key {ktok.value!r}")
            if ktok.value in pairs:
                raise self.error(f"duplicate key {ktok.value!r}", ktok)
            pairs[ktok.value] = (value, ktok, vtok)
            if self.is_punct(","):
                self.k += 1
            elif not self.is_punct("}"):
                raise self.expected("',' or '}'")
        close = self.tok
        self.k += 1
        return pairs, close

    def value(self, what: str) -> Any:
        t = self.tok
        if t.kind in ("string", "number"):
            self.k += 1
            return t.value
        if t.kind == "name" and _NONFINITE.fullmatch(t.value):
            raise self.error(f"non-finite number {t.value!r} is not allowed for {what}", t)
        if t.kind == "name" and self.toks[self.k + 1].kind == "punct" and \
                self.toks[self.k + 1].value == "(":
            raise self.error(
                f"nested call {t.value!r}(...) is not allowed: expected a string or a number "
                f"for {what}", t)
        raise self.expected(f"a string or a number for {what}")


def _add_param(params: dict[str, tuple[Any, _Tok, _Tok]], key: str, value: Any, vtok: _Tok,
               ktok: _Tok, p: _Parser) -> None:
    if key in params:
        raise p.error(f"duplicate key {key!r}", ktok)
    params[key] = (value, vtok, ktok)


def _check_params(name: str, params: Mapping[str, Any], *, where: Any) -> dict[str, Any]:
    """Schema check of parameter values: ``where(key|None, reason) -> ActionSyntaxError``."""
    allowed = _PARAMS[name]
    for key in params:
        if key not in allowed:
            raise where(key, f"unknown key {key!r} for {name}: expected one of "
                             f"{', '.join(allowed)}", "key")
    missing = [k for k in allowed if k not in params]
    if missing:
        raise where(None, f"missing key{'s' if len(missing) > 1 else ''} "
                          f"{', '.join(repr(m) for m in missing)} for {name}")
    out: dict[str, Any] = {}
    for key in allowed:
        v = params[key]
        if key in _NUMBER_KEYS:
            out[key] = _as_number(v, key, where)
        else:
            if not isinstance(v, str):
                raise where(key, f"key {key!r} of {name} expects a string, found "
                                 f"{_describe_value(v)}")
            out[key] = v
    return out


def _as_number(v: Any, key: str, where: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise where(key, f"key {key!r} expects a number, found {_describe_value(v)}")
    try:
        f = float(v)
    except (OverflowError, ValueError, TypeError):
        raise where(key, f"key {key!r}: number out of range (not finite)") from None
    if not math.isfinite(f):
        raise where(key, f"key {key!r}: non-finite number {f!r} is not allowed")
    return f


def _check_target(v: Any, name: str, where: Any) -> str:
    if not isinstance(v, str):
        raise where("target", f"the target of {name} must be a string, found "
                              f"{_describe_value(v)}")
    if not v:
        raise where("target", f"the target of {name} must be a non-empty id (e.g. 'cage_1')")
    return v


def _make(name: str, target: str, vals: Mapping[str, Any]) -> Action:
    if name == "move_to":
        return MoveTo(target, vals["x"], vals["y"], vals["z"])
    return InspectNet(target, vals["direction"], vals["method"], vals["distance"])


def _build(name: str, target: tuple[str, _Tok] | None, params: dict[str, tuple[Any, _Tok, _Tok]],
           p: _Parser, close: _Tok) -> Action:
    toks = {k: t for k, (_, t, _) in params.items()}
    ktoks = {k: t for k, (_, _, t) in params.items()}

    def where(key: str | None, reason: str, part: str = "value") -> ActionSyntaxError:
        if key == "target" and target is not None:
            return p.error(reason, target[1])
        tok = toks.get(key, close) if key else close
        if part == "key" and key in ktoks:
            tok = ktoks[key]
        return p.error(reason, tok)

    if target is None:
        raise p.error(f"missing target: expected {name}('<target id>', ...)", close)
    tgt = _check_target(target[0], name, where)
    vals = _check_params(name, {k: v for k, (v, _, _) in params.items()}, where=where)
    return _make(name, tgt, vals)


def _build_from_object(pairs: dict[str, tuple[Any, _Tok, _Tok]], p: _Parser,
                       close_tok: _Tok) -> Action:
    def where(key: str | None, reason: str, part: str = "value") -> ActionSyntaxError:
        if key is not None and key in pairs:
            return p.error(reason, pairs[key][1] if part == "key" else pairs[key][2])
        return p.error(reason, close_tok)

    return _object_action({k: v for k, (v, _, _) in pairs.items()}, where)


def _object_action(obj: Mapping[Any, Any], where: Any) -> Action:
    """The JSON-object form ``{"action": ..., "target": ..., <params>}``."""
    for key in obj:
        if not isinstance(key, str):
            raise where(None, f"action object keys must be strings, found {_describe_value(key)}")
    if "action" not in obj:
        raise where(None, "missing key 'action' ('move_to' or 'inspect_net') in action object")
    name = obj["action"]
    if not isinstance(name, str) or name not in ACTION_NAMES:
        raise where("action", f"key 'action' must be 'move_to' or 'inspect_net', found "
                              f"{_describe_value(name)}")
    if "target" not in obj:
        raise where(None, f"missing key 'target' for {name}")
    tgt = _check_target(obj["target"], name, where)
    params = {k: v for k, v in obj.items() if k not in ("action", "target")}
    vals = _check_params(name, params, where=where)
    return _make(name, tgt, vals)


def _describe_value(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return f"boolean {str(v).lower()}"
    if isinstance(v, str):
        return f"string {_short(repr(v))}"
    if isinstance(v, numbers.Real):
        return f"number {_short(_safe_repr(v))}"
    if isinstance(v, Mapping):
        return "an object"
    if isinstance(v, list | tuple):
        return "a list"
    if isinstance(v, _NonFinite):
        return f"non-finite number {v.name}"
    return f"a value of type {type(v).__name__}"


def _safe_repr(v: Any, n: int = _TEXT_SNIPPET) -> str:
    try:
        r = repr(v)
    except Exception:  # a user object whose repr fails
        r = f"<{type(v).__name__}>"
    return _short(r, n)


# --------------------------------------------------------------------------------------------
# public action API


def parse_call(text: str) -> Action:
    """Parse one action string (call or object form) with the grammar of this module.

    Parameters
    ----------
    text : str
        E.g. ``"move_to('cage_1', {'x': 3.0, 'y': 0.0, 'z': 0.0})"``. Coordinates in m.

    Returns
    -------
    Action
        :class:`~aquachat.planning.plan.MoveTo` or :class:`~aquachat.planning.plan.InspectNet`.

    Raises
    ------
    ActionSyntaxError
        With the column and what was expected.
    """
    if not isinstance(text, str):
        raise ActionSyntaxError(f"an action string is needed, found {_describe_value(text)}",
                                text=_safe_repr(text))
    return _Parser(text).action()


def parse_action(obj: str | Mapping[str, Any]) -> Action:
    """Parse one action given as a call string, an object-form string, or a decoded object.

    Parameters
    ----------
    obj : str or Mapping
        A call string (see :func:`parse_call`) or ``{"action": "move_to", "target": ...,
        "x": ..., "y": ..., "z": ...}`` / ``{"action": "inspect_net", "target": ...,
        "direction": ..., "method": ..., "distance": ...}``.

    Raises
    ------
    ActionSyntaxError
        When ``obj`` is not a valid action.
    """
    if isinstance(obj, str):
        return parse_call(obj)
    if isinstance(obj, Mapping):
        text = _snippet(obj)

        def where(key: str | None, reason: str, part: str = "value") -> ActionSyntaxError:
            return ActionSyntaxError(f"action object: {reason}", text=text)

        return _object_action(obj, where)
    raise ActionSyntaxError(
        f"an action must be a call string or an object, found {_describe_value(obj)}",
        text=_snippet(obj))


# --------------------------------------------------------------------------------------------
# battery and thruster status strings

_PCT = re.compile(r"([+-]?(?:\d+(?:\.\d*)?|\.\d+))\s*(?:%|percent\b)",
                  re.IGNORECASE | re.ASCII)
_BARE = re.compile(r"\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+))\s*", re.ASCII)
_INT = re.compile(r"(\d+)(?:\s*(?:-|–|to)\s*(\d+))?", re.ASCII)
_FAULT_WORDS = re.compile(
    r"fault|fail|broken|damag|inoperat|not\s+work|offline|dead|disabled|lost|except|down",
    re.IGNORECASE)
_OK_WORDS = re.compile(
    r"^\s*(?:all\b.*\b(?:functional|operational|working|ok|okay|nominal|healthy|good)"
    r"|no\s+(?:faulty|failed|thruster\s+fault|fault|failure)s?\b"
    r"|(?:faulty|failed)\s+thrusters?\s*:\s*(?:none|-|n/?a)\s*$"
    r"|none\s*$|nominal\s*$|ok\s*$|healthy\s*$)",
    re.IGNORECASE)


def parse_battery_status(s: Any) -> float | None:
    """Battery level claimed by a ``BatteryStatus`` string, in percent.

    Accepts ``"15%"``, ``"15 %"``, ``"15.0%"``, ``"0%"``, ``"15 percent"``, text around one
    such value (``"Final battery: 75.00%"``), or a bare number (``"15"``). Returns None when
    there is no value, more than one percentage, or ``s`` is not a string/number.
    """
    if isinstance(s, bool):
        return None
    if isinstance(s, numbers.Real):
        try:
            f = float(s)
        except (OverflowError, ValueError):
            return None
        return f if math.isfinite(f) else None
    if not isinstance(s, str):
        return None
    found = _PCT.findall(s)
    if len(found) == 1:
        v = float(found[0])
    elif not found and (m := _BARE.fullmatch(s)):
        v = float(m.group(1))
    else:
        return None
    return v if math.isfinite(v) else None


def format_battery_status(level: float) -> str:
    """``BatteryStatus`` text for a level in percent: ``75 -> "75%"``, ``12.5 -> "12.5%"``.

    The level is rounded to 2 decimals, trailing zeros dropped; so
    ``parse_battery_status(format_battery_status(x)) == round(x, 2)``.

    Raises
    ------
    ValueError
        If ``level`` is not a finite number.
    """
    if isinstance(level, bool) or not isinstance(level, numbers.Real) or \
            not math.isfinite(float(level)):
        raise ValueError(f"battery level must be a finite number of percent, got {level!r}")
    text = f"{round(float(level), 2):.2f}".rstrip("0").rstrip(".")
    if text in ("-0", ""):
        text = "0"
    return f"{text}%"


def parse_thruster_status(s: Any) -> tuple[int, ...] | None:
    """Faulty thruster numbers (1-based, sorted, unique) claimed by a ``ThrusterStatus`` string.

    ``"All Thrusters Functional"``, ``"No faulty thrusters"``, ``"Faulty Thrusters: None"`` ->
    ``()``; ``"Faulty Thrusters: 1, 2"``, ``"Faulty Thruster: 1"``, ``"Thrusters 2 and 5
    faulty"``, ``"Thruster 3 failed"``, ``"Faulty thrusters: 1-3"`` -> the numbers. Returns None
    when the text says neither clearly (numbers without a fault word, or no numbers and no
    "all functional"-like phrase) or ``s`` is not a string.
    """
    if not isinstance(s, str):
        return None
    if _OK_WORDS.search(s):
        if re.search(r"[0-9]", s) and _FAULT_WORDS.search(s):
            pass  # "all functional except 3": fall through to the numbers
        else:
            return ()
    if not _FAULT_WORDS.search(s):
        return None
    nums: set[int] = set()
    for m in _INT.finditer(s):
        a = int(m.group(1))
        b = int(m.group(2)) if m.group(2) else a
        if b < a or b - a > 64:
            return None
        nums.update(range(a, b + 1))
    if not nums:
        return None
    return tuple(sorted(nums))


def format_thruster_status(failed: Iterable[int]) -> str:
    """``ThrusterStatus`` text: ``() -> "All Thrusters Functional"``, ``(1, 2) ->
    "Faulty Thrusters: 1, 2"`` (sorted, unique; plural as in the paper).

    Raises
    ------
    ValueError
        If a thruster number is not an integer >= 1.
    """
    nums: set[int] = set()
    for t in failed:
        if isinstance(t, bool) or not isinstance(t, numbers.Integral) or int(t) < 1:
            raise ValueError(f"failed thruster number must be an integer >= 1, got {t!r}")
        nums.add(int(t))
    if not nums:
        return "All Thrusters Functional"
    return "Faulty Thrusters: " + ", ".join(str(n) for n in sorted(nums))


# --------------------------------------------------------------------------------------------
# document level


@dataclass(frozen=True)
class _NonFinite:
    """Stand-in for JSON's NaN/Infinity so the reader can report it where it occurs."""

    name: str


def _snippet(v: Any) -> str:
    if isinstance(v, str):
        return _short(v, _TEXT_SNIPPET)
    try:
        s = json.dumps(v, default=lambda o: _safe_repr(o), ensure_ascii=False)
    except Exception:  # unserialisable/cyclic values
        s = _safe_repr(v)
    return _short(s, _TEXT_SNIPPET)


class _Decoder:
    """json.loads that records duplicate keys and turns NaN/Infinity into markers."""

    def __init__(self) -> None:
        self.duplicates: list[str] = []
        self.decoder = json.JSONDecoder(object_pairs_hook=self._pairs,
                                        parse_constant=_NonFinite)

    def _pairs(self, pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in pairs:
            if k in out:
                self.duplicates.append(k)
            out[k] = v
        return out

    def loads(self, s: str) -> Any:
        return self.decoder.decode(s)

    def raw(self, s: str, i: int) -> tuple[Any, int]:
        return self.decoder.raw_decode(s, i)


_FENCE = re.compile(r"```[ \t]*[A-Za-z0-9_+.-]*[ \t]*\r?\n?(.*?)```", re.DOTALL)


def _find_json(text: str, dec: _Decoder) -> tuple[Any, str] | tuple[None, str]:
    """Locate the document in a model's reply (the whole text, a fence, or the longest object
    in prose); returns (value, wrapper) or (None, error message). Model replies only: plan
    files are read by :func:`load_plan_document`, which extracts nothing."""
    stripped = text.strip()
    try:
        return dec.loads(stripped), "none"
    except (ValueError, RecursionError) as e:
        first_error = str(e) if not isinstance(e, RecursionError) else "nesting too deep"
    for m in _FENCE.finditer(text):
        body = m.group(1).strip()
        dup0 = len(dec.duplicates)
        try:
            v = dec.loads(body)
        except (ValueError, RecursionError):
            del dec.duplicates[dup0:]
            continue
        if isinstance(v, dict):
            return v, "fence"
        del dec.duplicates[dup0:]
    best: tuple[int, Any, list[str]] | None = None
    pos = text.find("{")
    attempts = 0
    while pos != -1 and attempts < _MAX_PROSE_ATTEMPTS:
        attempts += 1
        dup0 = len(dec.duplicates)
        try:
            v, end = dec.raw(text, pos)
        except (ValueError, RecursionError):
            del dec.duplicates[dup0:]
            pos = text.find("{", pos + 1)
            continue
        dups = dec.duplicates[dup0:]
        del dec.duplicates[dup0:]
        if isinstance(v, dict) and (best is None or end - pos > best[0]):
            best = (end - pos, v, dups)
        pos = text.find("{", end)
    if best is not None:
        dec.duplicates.extend(best[2])
        return best[1], "prose"
    return None, f"no JSON object found ({first_error})"


def read_plan(doc: Any) -> PlanRead:
    """Read a plan document tolerantly; never raises.

    The reader of the model-reply path (:mod:`aquachat.llm.reply`) and of decoded documents:
    for text it extracts the JSON object from a Markdown fence or surrounding prose. A user's
    plan file is read by :func:`load_plan_document` instead (exactly one JSON document).

    Parameters
    ----------
    doc : dict, str or bytes
        A decoded JSON object, or JSON text (possibly in a ```` ```json ```` fence or
        surrounded by prose), or UTF-8 bytes of such text. Any other value gives an issue.

    Returns
    -------
    PlanRead
        The plan with every ROV key and every action that parsed, plus the issues.
    """
    try:
        return _read_plan(doc)
    except Exception as e:  # last line of defence: read_plan must never raise
        issue = SyntaxIssue(None, None, _snippet_safe(doc),
                            f"could not read the document: {type(e).__name__}: {e}")
        return PlanRead(Plan({}), [issue], "none")


def _snippet_safe(v: Any) -> str:
    try:
        return _snippet(v)
    except Exception:
        return f"<{type(v).__name__}>"


def _read_plan(doc: Any) -> PlanRead:
    issues: list[SyntaxIssue] = []
    wrapper: Literal["none", "fence", "prose", "object"] = "object"
    dec = _Decoder()
    if isinstance(doc, bytes | bytearray | memoryview):
        try:
            doc = bytes(doc).decode("utf-8-sig")
        except UnicodeDecodeError as e:
            return PlanRead(Plan({}), [SyntaxIssue(None, None, _snippet(repr(bytes(doc)[:100])),
                                                   f"document is not UTF-8 text: {e}")], "none")
    if isinstance(doc, str):
        if len(doc) > MAX_DOCUMENT_CHARS:
            return PlanRead(Plan({}), [SyntaxIssue(
                None, None, _snippet(doc),
                f"document is too long: {len(doc)} characters, the limit is "
                f"{MAX_DOCUMENT_CHARS}")], "none")
        value, how = _find_json(doc, dec)
        if value is None:
            return PlanRead(Plan({}), [SyntaxIssue(None, None, _snippet(doc), how)], "none")
        wrapper = how  # type: ignore[assignment]
        doc = value
    for k in dict.fromkeys(dec.duplicates):
        issues.append(SyntaxIssue(None, None, str(k),
                                  f"duplicate key {k!r} in a JSON object (the last one is kept)"))
    if not isinstance(doc, Mapping):
        issues.append(SyntaxIssue(None, None, _snippet(doc),
                                  "expected a JSON object mapping ROV ids to their plans, found "
                                  f"{_describe_value(doc)}"))
        return PlanRead(Plan({}), issues, wrapper)
    rovs: dict[str, RovPlan] = {}
    for key, entry in doc.items():
        if not isinstance(key, str):
            issues.append(SyntaxIssue(None, None, _safe_repr(key),
                                      f"ROV ids must be strings, found {_describe_value(key)}"))
            continue
        rovs[key] = _read_rov(key, entry, issues)
    return PlanRead(Plan(rovs), issues, wrapper)


def _read_rov(rov: str, entry: Any, issues: list[SyntaxIssue]) -> RovPlan:
    if not isinstance(entry, Mapping):
        issues.append(SyntaxIssue(rov, None, _snippet(entry),
                                  "expected an object with 'Plan', 'BatteryStatus', "
                                  f"'ThrusterStatus', found {_describe_value(entry)}"))
        return RovPlan()
    for k in entry:
        if k not in _ROV_KEYS:
            issues.append(SyntaxIssue(rov, None, _safe_repr(k),
                                      f"unknown key {_safe_repr(k, 60)}: expected one of "
                                      f"{', '.join(_ROV_KEYS)}"))
    actions: list[Action] = []
    if "Plan" not in entry:
        issues.append(SyntaxIssue(rov, None, "", "missing key 'Plan' (the list of actions)"))
    else:
        acts = entry["Plan"]
        if not isinstance(acts, list | tuple):
            issues.append(SyntaxIssue(rov, None, _snippet(acts),
                                      f"'Plan' must be a list of actions, found "
                                      f"{_describe_value(acts)}"))
        else:
            for i, a in enumerate(acts):
                try:
                    if isinstance(a, _NonFinite):
                        raise ActionSyntaxError("non-finite number is not an action")
                    if isinstance(a, Mapping):
                        bad = [k for k, v in a.items() if isinstance(v, _NonFinite)]
                        if bad:
                            raise ActionSyntaxError(
                                f"action object: key {bad[0]!r}: non-finite number "
                                f"{a[bad[0]].name} is not allowed")
                    actions.append(parse_action(a))
                except ActionSyntaxError as e:
                    issues.append(SyntaxIssue(rov, i, _snippet(a), str(e)))
    battery = _status(rov, entry, "BatteryStatus", issues)
    thruster = _status(rov, entry, "ThrusterStatus", issues)
    return RovPlan(tuple(actions), battery, thruster)


def _status(rov: str, entry: Mapping[str, Any], key: str,
            issues: list[SyntaxIssue]) -> str | None:
    if key not in entry:
        return None
    v = entry[key]
    if isinstance(v, str):
        return v
    if key == "BatteryStatus" and isinstance(v, numbers.Real) and not isinstance(v, bool):
        try:
            return format_battery_status(float(v))
        except (ValueError, OverflowError):
            pass
    example = "'15%'" if key == "BatteryStatus" else "'Faulty Thrusters: 1, 2'"
    issues.append(SyntaxIssue(rov, None, _snippet(v),
                              f"{key!r} must be a string like {example}, found "
                              f"{_describe_value(v)}"))
    return None


def load_plan_document(text: str | bytes, *, source: str = "(text)",
                       what: str = "plan document") -> dict[str, Any]:
    """The plan document of a plan file: exactly one JSON object, read strictly.

    Unlike :func:`read_plan` (the model-reply path), nothing is extracted from prose or a
    fence: the text must be one JSON document, an object, within the limits of
    :func:`aquachat._input.load_json_strict` (nesting, duplicate keys, ``NaN``, text after the
    document). Its content -- ROV entries, actions, statuses -- is then judged by
    :func:`read_plan` and the validator (findings, not errors).

    Parameters
    ----------
    text : str or bytes
        The file's text (bytes: UTF-8, a leading byte-order mark dropped).
    source : str
        The file, for messages.
    what : str
        What it is, for messages (``"plan file"``).

    Returns
    -------
    dict
        The decoded document.

    Raises
    ------
    aquachat._input.InputRejected
        ``<what> <source> is not valid JSON: <problem>`` (line and column, or key path), or
        ``<what> <source>: the document is a list, not a JSON object ...``.
    """
    if isinstance(text, bytes | bytearray | memoryview):
        text = decode_utf8(bytes(text), source=source, what=what)
    doc = load_json_strict(text, source=source, what=what)
    if not isinstance(doc, dict):
        raise InputRejected(source, [
            f"the document is {_describe_value(doc)}, not a JSON object mapping ROV ids to "
            "their plans"], stage="shape", what=what)
    return doc


def parse_plan(doc: Any) -> Plan:
    """Strict :func:`read_plan`: the plan, or :class:`PlanSyntaxError` listing every issue."""
    read = read_plan(doc)
    if read.issues:
        raise PlanSyntaxError(read.issues)
    return read.plan


def loads_plan(text: str) -> PlanRead:
    """:func:`read_plan` for JSON text (same tolerance, never raises)."""
    return read_plan(text)


def dumps_plan(plan: Plan, form: Literal["paper", "structured"] = "paper",
               indent: int | None = 2) -> str:
    """JSON text of a plan: ``form="paper"`` (call strings, Fig. "full-plan") or
    ``"structured"`` (action objects). Reads back with :func:`read_plan` to an equal plan.

    Raises
    ------
    ValueError
        For an unknown ``form``.
    """
    if form == "paper":
        data = plan.to_paper_json()
    elif form == "structured":
        data = plan.to_structured_json()
    else:
        raise ValueError(f"form must be 'paper' or 'structured', got {form!r}")
    return json.dumps(data, indent=indent, allow_nan=False)
