"""PDDL syntax shared by domains and problems: names, typed lists, requirements, sections.

Every check reports ``file:line:column: what is wrong`` through :meth:`Source.error`.
"""

from __future__ import annotations

import re

from tamp_wipe.task.sexpr import Atom, Node, SList, Source

OBJECT = "object"
"""The root type."""

NAME = re.compile(r"[a-z][a-z0-9_-]*")
"""A PDDL name: a letter, then letters, digits, ``-`` and ``_``."""

KNOWN_REQUIREMENTS = frozenset({
    ":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions", ":equality",
    ":existential-preconditions", ":universal-preconditions", ":quantified-preconditions",
    ":conditional-effects", ":fluents", ":numeric-fluents", ":object-fluents", ":adl",
    ":durative-actions", ":duration-inequalities", ":continuous-effects", ":derived-predicates",
    ":timed-initial-literals", ":preferences", ":constraints", ":action-costs",
})
"""Every requirement flag of PDDL 3.1."""

SUPPORTED_REQUIREMENTS = frozenset({
    ":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions", ":equality",
    ":existential-preconditions", ":universal-preconditions", ":quantified-preconditions",
    ":conditional-effects", ":adl", ":numeric-fluents", ":fluents", ":action-costs",
})
"""What the planner takes: classical planning with action costs (numbers are static
geometry and costs)."""

def expect_list(src: Source, node: Node, what: str) -> SList:
    """``node`` as a list, or an error saying a list was expected."""
    if not isinstance(node, SList):
        raise src.error(node.pos, f"expected {what}, found {node.text!r}")
    return node


def expect_name(src: Source, node: Node, what: str) -> str:
    """``node`` as a PDDL name (a letter first), or an error saying what it is instead."""
    if not isinstance(node, Atom):
        raise src.error(node.pos, f"expected {what}, found a list")
    t = node.text
    if NAME.fullmatch(t):
        return t
    if t.startswith("?"):
        raise src.error(node.pos, f"expected {what}, found the variable {t!r}")
    if t.startswith(":"):
        raise src.error(node.pos, f"expected {what}, found the keyword {t!r}")
    if t[0].isdigit() or t[0] in "-+.":
        raise src.error(node.pos, f"{what} {t!r} must start with a letter")
    raise src.error(node.pos, f"{what} {t!r} is not a PDDL name (letters, digits, '-', '_')")


def typed_list(
    src: Source, items: list[Node], what: str, *, variables: bool, types: dict[str, str] | None
) -> list[tuple[str, str, int]]:
    """A PDDL typed list ``a b - t c - u d`` as (name, type, offset); untyped names are ``object``.

    Args:
        src: Where the items come from.
        items: The list's items.
        what: What the names are, for messages ("object name", "parameter").
        variables: The names are variables (``?x``).
        types: Declared types to check against (None: the names are the types being declared).
    """
    out: list[tuple[str, str, int]] = []
    pending: list[tuple[str, int]] = []
    i = 0
    while i < len(items):
        node = items[i]
        if isinstance(node, Atom) and node.text == "-":
            if not pending:
                raise src.error(node.pos, f"'-' without a {what} before it")
            if i + 1 >= len(items):
                raise src.error(node.pos, "'-' without a type after it")
            tnode = items[i + 1]
            if isinstance(tnode, SList):
                h = tnode.head()
                raise src.error(tnode.pos, f"'({h} ...)' types are not supported; give one type"
                                if h == "either" else "expected a type name, found a list")
            t = expect_name(src, tnode, "type name")
            if types is not None and t != OBJECT and t not in types:
                known = ", ".join(sorted(types)) or "none"
                raise src.error(tnode.pos, f"unknown type {t!r} (declared types: {known})")
            out += [(n, t, p) for n, p in pending]
            pending = []
            i += 2
            continue
        if variables:
            if not isinstance(node, Atom) or not node.text.startswith("?"):
                raise src.error(node.pos, f"expected a variable ?name, found {node!r}"[:200])
            if not NAME.fullmatch(node.text[1:]):
                raise src.error(node.pos, f"variable {node.text!r}: a letter must follow '?'")
            pending.append((node.text, node.pos))
        else:
            pending.append((expect_name(src, node, what), node.pos))
        i += 1
    out += [(n, OBJECT, p) for n, p in pending]
    return out


def requirement_list(src: Source, items: list[Node]) -> list[str]:
    """The flags of a ``(:requirements ...)`` section, each checked against PDDL 3.1's and ours."""
    out: list[str] = []
    for node in items:
        if not isinstance(node, Atom):
            raise src.error(node.pos, "expected a requirement flag such as :strips, found a list")
        r = node.text
        if r not in KNOWN_REQUIREMENTS:
            raise src.error(node.pos, f"unknown requirement {r!r}")
        if r not in SUPPORTED_REQUIREMENTS:
            raise src.error(node.pos, f"requirement {r!r} is not supported (the planner takes "
                            "classical tasks with action costs)")
        out.append(r)
    return out


def header(src: Source, top: SList, kind: str) -> tuple[str, list[Node]]:
    """The name of ``(define (KIND name) ...)`` and the sections after it."""
    if top.head() != "define":
        raise src.error(top.pos, f"expected '(define ({kind} NAME) ...)'")
    if len(top.items) < 2:
        raise src.error(top.pos, f"expected '({kind} NAME)' after 'define'")
    head = expect_list(src, top.items[1], f"'({kind} NAME)'")
    if head.head() != kind:
        other = "problem" if kind == "domain" else "domain"
        if head.head() == other:
            raise src.error(head.pos, f"this is a {other} file; expected a {kind}")
        raise src.error(head.pos, f"expected '({kind} NAME)'")
    if len(head.items) != 2:
        raise src.error(head.pos, f"expected '({kind} NAME)' with one name")
    return expect_name(src, head.items[1], f"{kind} name"), top.items[2:]


def section(src: Source, node: Node) -> tuple[str, SList]:
    """A ``(:keyword ...)`` section's keyword and the section."""
    lst = expect_list(src, node, "a section such as (:objects ...)")
    h = lst.head()
    if h is None or not h.startswith(":"):
        found = repr(h) if h is not None else "a list"
        raise src.error(lst.pos, f"expected a section keyword such as :init, found {found}")
    return h, lst
