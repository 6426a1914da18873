"""PDDL's surface syntax: case-insensitive s-expressions with positions for one-line errors.

:func:`parse_sexpr` turns a file's text into :class:`SList` and :class:`Atom` nodes, each
knowing where it starts, so every later check can say ``file:line:column: what is wrong``
(:meth:`Source.error`). Comments run from ``;`` to the end of the line; any line ending
(LF, CRLF, CR) counts; symbols are lower-cased (PDDL is case-insensitive).
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass, field
from pathlib import Path

from tamp_wipe.core.errors import InvalidProblem

_TOKEN = re.compile(r"(;[^\n\r]*)|(\()|(\))|([^\s();]+)")
"""A comment, a parenthesis or a run of anything else (a symbol or a number); whitespace between."""

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
"""A decimal number, optionally with an exponent."""

SECTIONS = frozenset({
    ":requirements", ":types", ":constants", ":predicates", ":functions", ":action", ":derived",
    ":durative-action", ":domain", ":objects", ":init", ":goal", ":metric", ":constraints",
})
"""Keywords that open a section of ``(define ...)``: such a list elsewhere means a ``)`` is missing."""

MAX_DEPTH = 64
"""Deepest nesting of parentheses accepted (PDDL problems nest a handful of levels)."""


@dataclass(frozen=True)
class Source:
    """The text of one PDDL file and where it came from.

    Attributes:
        path: The file (for messages).
        text: Its text.
    """

    path: Path
    text: str
    _line_starts: list[int] = field(default_factory=list, repr=False, compare=False)

    def position(self, offset: int) -> tuple[int, int]:
        """(line, column), both from 1, of a character offset."""
        if not self._line_starts:
            starts = [0] + [m.end() for m in re.finditer(r"\r\n|\r|\n", self.text)]
            self._line_starts.extend(starts)
        line = bisect.bisect_right(self._line_starts, offset)
        return line, offset - self._line_starts[line - 1] + 1

    def error(self, offset: int, message: str) -> InvalidProblem:
        """An InvalidProblem ``path:line:column: message`` (one line) to raise."""
        line, col = self.position(offset)
        text = " ".join(message.split())
        if len(text) > 300:
            text = text[:297] + "..."
        return InvalidProblem(f"{self.path}:{line}:{col}: {text}", info={"line": line, "column": col})


class Atom:
    """A symbol or number, lower-cased, with its offset in the source.

    Attributes:
        text: The token (lower-cased).
        pos: Character offset of its first character.
    """

    __slots__ = ("pos", "text")

    def __init__(self, text: str, pos: int) -> None:
        self.text = text
        self.pos = pos

    def __repr__(self) -> str:
        return self.text

    @property
    def is_number(self) -> bool:
        """Whether the token is a decimal number."""
        return _NUMBER.fullmatch(self.text) is not None


class SList:
    """A parenthesised list of nodes, with the offset of its ``(``.

    Attributes:
        items: The nodes inside.
        pos: Character offset of the opening parenthesis.
    """

    __slots__ = ("items", "pos")

    def __init__(self, items: list[Node], pos: int) -> None:
        self.items = items
        self.pos = pos

    def __repr__(self) -> str:
        return "(" + " ".join(map(repr, self.items)) + ")"

    def head(self) -> str | None:
        """The first item's text when it is a symbol, else None."""
        if self.items and isinstance(self.items[0], Atom):
            return self.items[0].text
        return None


Node = Atom | SList
"""A node of the parsed text."""


def parse_sexpr(source: Source) -> SList:
    """The one top-level list of a PDDL file.

    Raises:
        InvalidProblem: Empty file, unbalanced parentheses, text outside the list, nesting
            deeper than :data:`MAX_DEPTH` (``path:line:column: ...``).
    """
    text = source.text
    low = text.lower() if text.isascii() else None  # ASCII keeps offsets when lower-cased
    stack: list[SList] = []
    top: SList | None = None
    for m in _TOKEN.finditer(text):
        kind = m.lastindex
        if kind == 1:
            continue
        pos = m.start()
        if kind == 2:
            if len(stack) >= MAX_DEPTH:
                raise source.error(pos, f"parentheses nested deeper than {MAX_DEPTH}")
            if top is not None and not stack:
                raise source.error(pos, "text after the end of the definition")
            node = SList([], pos)
            if stack:
                stack[-1].items.append(node)
            stack.append(node)
        elif kind == 3:
            if not stack:
                raise source.error(pos, "')' without a matching '('")
            node = stack.pop()
            if not stack:
                top = node
        else:
            if not stack:
                what = "text after the end of the definition" if top is not None else "expected '(define ...'"
                raise source.error(pos, f"{what}, found {m.group()[:40]!r}")
            tok = low[pos:m.end()] if low is not None else m.group().lower()
            here = stack[-1]
            if not here.items and len(stack) > 2 and tok in SECTIONS:
                line, col = source.position(stack[-2].pos)
                raise source.error(here.pos, f"({tok} ...) is inside the list that starts at line {line}, "
                                   f"column {col}: a ')' is missing before it")
            here.items.append(Atom(tok, pos))
    if stack:
        raise source.error(stack[-1].pos, "this '(' is never closed (unbalanced parentheses)")
    if top is None:
        raise source.error(0, "empty file: expected '(define ...)'")
    return top
