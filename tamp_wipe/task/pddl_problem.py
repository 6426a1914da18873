"""PDDL problems, read against their domain (:mod:`tamp_wipe.task.pddl`): objects, facts, numbers, goal.

Every defect is one line, ``file:line:column: what is wrong``: a requirement the domain
lacks, an object declared twice or named like a variable, an unknown type, predicate or
object, a wrong arity or type, a number out of range, a fluent assigned twice, a goal that
is not a conjunction of literals. A problem read with a domain of another name than its
``(:domain ...)`` is read, with a one-line warning on this module's logger naming both.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

from tamp_wipe.core.errors import InvalidProblem
from tamp_wipe.task.pddl import TOTAL_COST, Domain, Fact, Literal, check_atom, term_type
from tamp_wipe.task.pddl_syntax import (
    OBJECT,
    expect_list,
    expect_name,
    header,
    requirement_list,
    section,
    typed_list,
)
from tamp_wipe.task.sexpr import Atom, SList, Source, parse_sexpr

_log = logging.getLogger(__name__)

IMPLIED_REQUIREMENTS = {
    ":adl": frozenset({":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions",
                       ":equality", ":existential-preconditions", ":universal-preconditions",
                       ":quantified-preconditions", ":conditional-effects"}),
    ":quantified-preconditions": frozenset({":existential-preconditions", ":universal-preconditions"}),
    ":fluents": frozenset({":numeric-fluents"}),
}
"""Requirements a flag implies (PDDL 3.1)."""


@dataclass(frozen=True, eq=False)
class Problem:
    """A PDDL problem as read.

    Attributes:
        name: The problem's name.
        domain_name: The domain its ``(:domain ...)`` names.
        source: Its file and text.
        requirements: Its own requirement flags.
        objects: Object -> type, in declaration order (the domain's constants not included).
        facts: The true atoms of ``:init``, in order, each once.
        numbers: Ground function -> value, from ``:init``.
        goal: The goal's literals, in order.
        positions: Where each object, fact, number and goal literal was written (offset),
            for messages about what it means.
    """

    name: str
    domain_name: str
    source: Source
    requirements: tuple[str, ...]
    objects: dict[str, str]
    facts: tuple[Fact, ...]
    numbers: dict[Fact, float]
    goal: tuple[Literal, ...]
    positions: dict[object, int]

    def error_at(self, key: object, message: str) -> InvalidProblem:
        """An InvalidProblem ``file:line:column: message`` at where ``key`` was written."""
        return self.source.error(self.positions.get(key, 0), message)


def domain_name_of(source: Source, top: SList) -> tuple[str | None, int]:
    """The name a problem's ``(:domain NAME)`` gives (None if none) and where it is written."""
    for node in top.items[2:]:
        if isinstance(node, SList) and node.head() == ":domain" and len(node.items) == 2:
            item = node.items[1]
            if isinstance(item, Atom):
                return item.text, item.pos
    return None, top.pos


def read_problem(source: Source, domain: Domain, top: SList | None = None) -> Problem:
    """Parse and check a problem against its domain.

    Args:
        source: The problem's file and text.
        domain: Its domain.
        top: The text already parsed (:func:`~tamp_wipe.task.sexpr.parse_sexpr`), if it is.

    Raises:
        InvalidProblem: ``file:line:column: ...`` for the first defect.
    """
    src = source
    top = parse_sexpr(src) if top is None else top
    name, sections = header(src, top, "problem")
    domain_name: str | None = None
    requirements: list[str] = []
    objects: dict[str, str] = {}
    positions: dict[object, int] = {}
    facts: dict[Fact, None] = {}
    numbers: dict[Fact, float] = {}
    goal: list[Literal] = []
    seen: set[str] = set()
    bodies: dict[str, SList] = {}
    for node in sections:
        key, lst = section(src, node)
        if key in seen:
            raise src.error(lst.pos, f"second {key} section")
        seen.add(key)
        bodies[key] = lst
    for key, lst in bodies.items():
        if key == ":domain":
            if len(lst.items) != 2:
                raise src.error(lst.pos, "expected '(:domain NAME)'")
            domain_name = expect_name(src, lst.items[1], "domain name")
            if domain_name != domain.name:  # the user chose this domain: say so, then read
                line, col = src.position(lst.items[1].pos)
                _log.warning("%s:%d:%d: the problem is for domain %r, but %s defines %r; reading it "
                             "with %r", src.path, line, col, domain_name, domain.source.path,
                             domain.name, domain.name)
        elif key == ":requirements":
            have = set(domain.requirements)
            for r in domain.requirements:
                have |= IMPLIED_REQUIREMENTS.get(r, frozenset())
            for r, item in zip(requirement_list(src, lst.items[1:]), lst.items[1:], strict=True):
                if r not in have:
                    raise src.error(item.pos, f"requirement {r!r} is not declared by domain {domain.name!r}")
                requirements.append(r)
        elif key == ":objects":
            declared = typed_list(src, lst.items[1:], "object name", variables=False, types=domain.types)
            for o, t, pos in declared:
                if o in domain.constants:
                    raise src.error(pos, f"object {o!r} is a constant of domain {domain.name!r}")
                if o in objects:
                    line, col = src.position(positions[o])
                    raise src.error(pos, f"object {o!r} declared twice (first at line {line}, column {col})")
                objects[o] = t
                positions[o] = pos
        elif key not in (":init", ":goal", ":metric"):
            what = "is not supported" if key in (":constraints", ":length") else "is not a problem section"
            raise src.error(lst.pos, f"{key} {what}")
    if domain_name is None:
        raise src.error(top.pos, "the problem has no (:domain NAME)")
    if ":init" not in bodies:
        raise src.error(top.pos, "the problem has no :init section")
    if ":goal" not in bodies:
        raise src.error(top.pos, "the problem has no :goal section")
    for node in bodies[":init"].items[1:]:
        _init_element(src, node, domain, objects, facts, numbers, positions)
    goal_node = bodies[":goal"]
    if len(goal_node.items) != 2:
        raise src.error(goal_node.pos, "expected '(:goal CONDITION)' with one condition")
    goal_body = expect_list(src, goal_node.items[1], "a goal condition")
    for lit, pos in _goal_literals(src, goal_body, domain, objects):
        if lit not in positions:
            goal.append(lit)
            positions[lit] = pos
    if ":metric" in bodies:
        _check_metric(src, bodies[":metric"])
    return Problem(name, domain_name, src, tuple(requirements), objects, tuple(facts), numbers,
                   tuple(goal), positions)


def _init_element(
    src: Source,
    node: object,
    domain: Domain,
    objects: dict[str, str],
    facts: dict[Fact, None],
    numbers: dict[Fact, float],
    positions: dict[object, int],
) -> None:
    lst = expect_list(src, node, "a fact such as (on d1 table) or (= (x d1) 0.5)")  # type: ignore[arg-type]
    h = lst.head()
    if h == "=":
        if len(lst.items) != 3:
            raise src.error(lst.pos, "expected '(= (FUNCTION ARGS) NUMBER)'")
        fnode, vnode = lst.items[1], lst.items[2]
        fn = expect_list(src, fnode, "a function term such as (x d1)")
        check_atom(src, fn, domain, {}, objects, table=domain.functions)
        key: Fact = tuple(a.text for a in fn.items if isinstance(a, Atom))
        if not isinstance(vnode, Atom) or not vnode.is_number:
            found = "a list" if isinstance(vnode, SList) else repr(vnode.text)
            raise src.error(vnode.pos, f"({' '.join(key)}): expected a number, found {found}")
        value = float(vnode.text)
        if not math.isfinite(value):
            raise src.error(vnode.pos, f"({' '.join(key)}): the number {vnode.text[:40]} is out of range")
        if key in numbers:
            line, col = src.position(positions[key])
            raise src.error(lst.pos, f"({' '.join(key)}) is assigned twice "
                            f"(first at line {line}, column {col})")
        if key == (TOTAL_COST,) and value != 0.0:
            raise src.error(vnode.pos, "(total-cost) must start at 0")
        numbers[key] = value
        positions[key] = lst.pos
        return
    if h == "not":
        raise src.error(lst.pos, ":init lists the true facts only (what is not listed is false)")
    check_atom(src, lst, domain, {}, objects)
    fact: Fact = tuple(a.text for a in lst.items if isinstance(a, Atom))
    if fact not in facts:
        facts[fact] = None
        positions[fact] = lst.pos


def _goal_literals(
    src: Source, node: SList, domain: Domain, objects: dict[str, str]
) -> list[tuple[Literal, int]]:
    """The goal as (literal, offset) pairs; only a conjunction of literals is accepted."""
    h = node.head()
    if h == "and":
        out: list[tuple[Literal, int]] = []
        for item in node.items[1:]:
            out += _goal_literals(src, expect_list(src, item, "a goal condition"), domain, objects)
        return out
    positive = True
    atom = node
    if h == "not":
        if len(node.items) != 2:
            raise src.error(node.pos, "(not ...) takes one atom")
        atom = expect_list(src, node.items[1], "an atom")
        positive = False
    ah = atom.head()
    if ah in ("and", "or", "not", "imply", "exists", "forall", "preference") or (ah is None and atom.items):
        raise src.error(atom.pos, f"goal: ({ah} ...) is not supported; the goal must be a "
                        "conjunction of literals such as (not (dirty d1)) or (arm-at table)")
    if ah == "=":
        if len(atom.items) != 3:
            raise src.error(atom.pos, "(= ...) takes two objects")
        for t in atom.items[1:]:
            if isinstance(t, SList):
                raise src.error(t.pos, "goal: numeric conditions are not supported")
            term_type(src, t, domain, {}, objects)
    elif ah is None:
        return []  # (and) written as (): nothing to achieve
    else:
        check_atom(src, atom, domain, {}, objects)
    fact: Fact = tuple(a.text for a in atom.items if isinstance(a, Atom))
    return [((positive, fact), node.pos)]


def _check_metric(src: Source, lst: SList) -> None:
    items = lst.items[1:]
    ok = (
        len(items) == 2
        and isinstance(items[0], Atom)
        and items[0].text == "minimize"
        and isinstance(items[1], SList)
        and items[1].head() == TOTAL_COST
        and len(items[1].items) == 1
    )
    if not ok:
        raise src.error(lst.pos, "the only metric is (:metric minimize (total-cost)) (the sponge's travel)")


def object_type(problem: Problem, domain: Domain, name: str) -> str:
    """The type of an object or constant (``object`` if unknown)."""
    return problem.objects.get(name) or domain.constants.get(name, OBJECT)
