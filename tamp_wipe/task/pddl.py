"""PDDL domains: a reader of our own, fast and precise, for the classical tasks Fast Downward plans.

A domain is read into a :class:`Domain`: its requirements, type hierarchy, constants,
predicates, functions and action schemas. Every name, type, arity and term is checked as it
is read, and a defect is reported as one line, ``file:line:column: what is wrong``. The
numeric side is what Fast Downward takes with ``:action-costs``: functions whose values the
problem (or the operators) give, read only by ``(increase (total-cost) ...)`` effects.
Problems are read by :mod:`tamp_wipe.task.pddl_problem`.

The reader exists because unified-planning's takes about 6 s for a 1000-dirt problem and
the ``pddl`` package rejects negative numbers in ``:init``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from tamp_wipe.task.pddl_syntax import (
    OBJECT,
    expect_list,
    expect_name,
    header,
    requirement_list,
    section,
    typed_list,
)
from tamp_wipe.task.sexpr import Atom, Node, SList, Source, parse_sexpr

FD_DROPPED_REQUIREMENTS = frozenset({":numeric-fluents", ":fluents"})
"""Requirements left out of the task given to Fast Downward: its numbers are costs only."""

TOTAL_COST = "total-cost"
"""The function an action's cost increases."""

Fact = tuple[str, ...]
"""A ground atom: predicate (or function) name, then object names; ``("=", a, b)`` for equality."""

Literal = tuple[bool, Fact]
"""(positive, atom)."""


@dataclass(frozen=True)
class Signature:
    """A predicate's or function's name and parameter types.

    Attributes:
        name: The name.
        params: (variable, type) per parameter.
    """

    name: str
    params: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class ActionSchema:
    """One action of a domain, as written.

    Attributes:
        name: The action's name.
        params: (variable, type) per parameter.
        precondition: Its precondition (None for none).
        effect: Its effect (None for none).
    """

    name: str
    params: tuple[tuple[str, str], ...]
    precondition: SList | None
    effect: SList | None

    def effect_literals(self) -> list[tuple[bool, SList]] | None:
        """The effect as (positive, atom) pairs if it is a conjunction of literals (costs aside)."""
        if self.effect is None:
            return []
        out: list[tuple[bool, SList]] = []
        for e in conjuncts(self.effect):
            h = e.head()
            if h == "increase":
                continue
            if h == "not" and len(e.items) == 2 and isinstance(e.items[1], SList):
                inner = e.items[1]
                if inner.head() in ("and", "forall", "when", "not"):
                    return None
                out.append((False, inner))
            elif h in ("forall", "when", "or", "imply", "exists"):
                return None
            else:
                out.append((True, e))
        return out

    def precondition_is_conjunctive(self) -> bool:
        """Whether the precondition is a conjunction of literals (no or, imply, quantifier)."""
        if self.precondition is None:
            return True
        for e in conjuncts(self.precondition):
            h = e.head()
            if h == "not":
                inner = e.items[1]
                if not isinstance(inner, SList) or inner.head() in ("and", "or", "not", "imply",
                                                                    "exists", "forall"):
                    return False
            elif h in ("or", "imply", "exists", "forall"):
                return False
        return True


@dataclass(frozen=True, eq=False)
class Domain:
    """A PDDL domain as read.

    Attributes:
        name: The domain's name.
        source: Its file and text.
        requirements: Its requirement flags, in order.
        types: Type -> parent type (``object`` for a top-level type), in declaration order.
        constants: Constant -> type.
        predicates: Name -> signature.
        functions: Name -> signature (``total-cost`` included when declared).
        actions: The action schemas, in order.
    """

    name: str
    source: Source
    requirements: tuple[str, ...]
    types: dict[str, str]
    constants: dict[str, str]
    predicates: dict[str, Signature]
    functions: dict[str, Signature]
    actions: tuple[ActionSchema, ...]

    def is_subtype(self, t: str, of: str) -> bool:
        """Whether type ``t`` is ``of`` or below it."""
        seen = 0
        while True:
            if t == of:
                return True
            if t == OBJECT or seen > len(self.types):
                return False
            t = self.types.get(t, OBJECT)
            seen += 1

    def cost_functions(self) -> frozenset[str]:
        """Functions an ``(increase (total-cost) (f ...))`` effect reads."""
        out: set[str] = set()
        for a in self.actions:
            for node in _walk(a.effect):
                if node.head() == "increase" and len(node.items) == 3 and isinstance(node.items[2], SList):
                    h = node.items[2].head()
                    if h is not None:
                        out.add(h)
        return frozenset(out)

    def action(self, name: str) -> ActionSchema:
        """The action schema called ``name``.

        Raises:
            KeyError: No action has that name.
        """
        for a in self.actions:
            if a.name == name:
                return a
        raise KeyError(name)


def conjuncts(node: SList) -> list[SList]:
    """The members of nested ``(and ...)`` lists (``node`` itself if it is no ``and``)."""
    if node.head() != "and":
        return [node]
    out: list[SList] = []
    for item in node.items[1:]:
        if isinstance(item, SList):
            out.extend(conjuncts(item))
    return out


def _walk(node: Node | None) -> Iterable[SList]:
    if isinstance(node, SList):
        yield node
        for item in node.items:
            yield from _walk(item)


def parse_domain(src: Source, top: SList) -> Domain:
    """Read a domain file's top-level list.

    Raises:
        InvalidProblem: ``file:line:column: ...`` for the first defect.
    """
    name, sections = header(src, top, "domain")
    requirements: list[str] = []
    types: dict[str, str] = {}
    constants: dict[str, str] = {}
    predicates: dict[str, Signature] = {}
    functions: dict[str, Signature] = {}
    raw_actions: list[SList] = []
    seen: dict[str, int] = {}
    for node in sections:
        key, lst = section(src, node)
        if key != ":action":
            if key in seen:
                raise src.error(lst.pos, f"second {key} section")
            seen[key] = lst.pos
        if key == ":requirements":
            requirements = requirement_list(src, lst.items[1:])
        elif key == ":types":
            for t, parent, pos in typed_list(src, lst.items[1:], "type name", variables=False, types=None):
                if t == OBJECT:
                    continue
                if t in types:
                    raise src.error(pos, f"type {t!r} declared twice")
                types[t] = parent
            for parent in list(types.values()):
                if parent != OBJECT and parent not in types:
                    types[parent] = OBJECT
        elif key == ":constants":
            for c, t, pos in typed_list(src, lst.items[1:], "constant name", variables=False, types=types):
                if c in constants:
                    raise src.error(pos, f"constant {c!r} declared twice")
                constants[c] = t
        elif key == ":predicates":
            for sig_node in lst.items[1:]:
                sig = _signature(src, sig_node, types, "predicate")
                if sig.name in predicates:
                    raise src.error(sig_node.pos, f"predicate {sig.name!r} declared twice")
                predicates[sig.name] = sig
        elif key == ":functions":
            for sig_node, pos in _function_nodes(src, lst.items[1:]):
                sig = _signature(src, sig_node, types, "function")
                if sig.name in functions:
                    raise src.error(pos, f"function {sig.name!r} declared twice")
                functions[sig.name] = sig
        elif key == ":action":
            raw_actions.append(lst)
        elif key in (":derived", ":durative-action", ":constraints"):
            raise src.error(lst.pos, f"{key} is not supported (the planner takes classical tasks)")
        else:
            raise src.error(lst.pos, f"unknown domain section {key!r}")
    _check_types_acyclic(src, types, top.pos)
    domain = Domain(name, src, tuple(requirements), types, constants, predicates, functions, ())
    actions = tuple(_action(src, a, domain) for a in raw_actions)
    names = [a.name for a in actions]
    for a, lst in zip(actions, raw_actions, strict=True):
        if names.count(a.name) > 1:
            raise src.error(lst.pos, f"action {a.name!r} defined twice")
    return Domain(name, src, tuple(requirements), types, constants, predicates, functions, actions)


def _check_types_acyclic(src: Source, types: dict[str, str], pos: int) -> None:
    for t in types:
        seen = {t}
        p = types[t]
        while p != OBJECT:
            if p in seen:
                raise src.error(pos, f"type {t!r} is its own ancestor")
            seen.add(p)
            p = types.get(p, OBJECT)


def _function_nodes(src: Source, items: list[Node]) -> list[tuple[Node, int]]:
    """The function signatures of ``(:functions ...)``, with their ``- number`` types dropped."""
    out: list[tuple[Node, int]] = []
    i = 0
    while i < len(items):
        node = items[i]
        if isinstance(node, Atom) and node.text == "-":
            t = items[i + 1] if i + 1 < len(items) else None
            if not isinstance(t, Atom):
                raise src.error(node.pos, "expected 'number' after '-'")
            if t.text != "number":
                raise src.error(t.pos, f"function type {t.text!r} is not supported (numbers only)")
            i += 2
            continue
        out.append((node, node.pos))
        i += 1
    return out


def _signature(src: Source, node: Node, types: dict[str, str], kind: str) -> Signature:
    lst = expect_list(src, node, f"a {kind} such as (name ?x - type)")
    if not lst.items:
        raise src.error(lst.pos, f"empty {kind} declaration")
    name = expect_name(src, lst.items[0], f"{kind} name")
    params = typed_list(src, lst.items[1:], "parameter", variables=True, types=types)
    return Signature(name, tuple((v, t) for v, t, _ in params))


def _action(src: Source, lst: SList, domain: Domain) -> ActionSchema:
    if len(lst.items) < 2:
        raise src.error(lst.pos, "expected an action name after :action")
    name = expect_name(src, lst.items[1], "action name")
    params: tuple[tuple[str, str], ...] = ()
    pre: SList | None = None
    eff: SList | None = None
    items = lst.items[2:]
    if len(items) % 2:
        raise src.error(items[-1].pos, f"action {name}: a keyword without a value")
    for k, v in zip(items[::2], items[1::2], strict=True):
        key = k.text if isinstance(k, Atom) else None
        if key == ":parameters":
            plist = expect_list(src, v, "a parameter list")
            typed = typed_list(src, plist.items, "parameter", variables=True, types=domain.types)
            vs = [p[0] for p in typed]
            for var, _, pos in typed:
                if vs.count(var) > 1:
                    raise src.error(pos, f"action {name}: parameter {var} declared twice")
            params = tuple((var, t) for var, t, _ in typed)
        elif key == ":precondition":
            pre = expect_list(src, v, "a precondition")
        elif key == ":effect":
            eff = expect_list(src, v, "an effect")
        else:
            raise src.error(k.pos, f"action {name}: unknown keyword {k!r}"[:200])
    scope = dict(params)
    if pre is not None and pre.items:
        check_condition(src, pre, domain, scope, {})
    if eff is not None and eff.items:
        _check_effect(src, eff, domain, scope)
    return ActionSchema(name, params, pre if pre is not None and pre.items else None,
                        eff if eff is not None and eff.items else None)


def check_condition(
    src: Source, node: SList, domain: Domain, scope: dict[str, str], objects: dict[str, str]
) -> None:
    """Check a goal description: connectives, atoms of declared predicates, typed terms.

    Args:
        src: Where it comes from.
        node: The condition.
        domain: Its domain.
        scope: Variable -> type of the enclosing action and quantifiers.
        objects: Objects of the problem (empty in a domain) -> type.
    """
    h = node.head()
    if h is None:
        raise src.error(node.pos, "expected a condition such as (pred ...), found an empty list"
                        if not node.items else "expected a condition, found a nested list")
    if h in ("and", "or"):
        for item in node.items[1:]:
            check_condition(src, expect_list(src, item, "a condition"), domain, scope, objects)
    elif h == "not":
        if len(node.items) != 2:
            raise src.error(node.pos, "(not ...) takes one condition")
        check_condition(src, expect_list(src, node.items[1], "a condition"), domain, scope, objects)
    elif h == "imply":
        if len(node.items) != 3:
            raise src.error(node.pos, "(imply ...) takes two conditions")
        for item in node.items[1:]:
            check_condition(src, expect_list(src, item, "a condition"), domain, scope, objects)
    elif h in ("exists", "forall"):
        inner = _quantified_scope(src, node, domain, scope)
        check_condition(src, expect_list(src, node.items[2], "a condition"), domain, inner, objects)
    elif h == "=":
        if len(node.items) != 3:
            raise src.error(node.pos, "(= ...) takes two terms")
        for t in node.items[1:]:
            if isinstance(t, SList):
                raise src.error(t.pos, "numeric conditions are not supported (numbers are static "
                                "geometry and costs)")
            term_type(src, t, domain, scope, objects)
    elif h in ("<", ">", "<=", ">="):
        raise src.error(node.pos, "numeric conditions are not supported (numbers are static "
                        "geometry and costs)")
    else:
        check_atom(src, node, domain, scope, objects)


def _quantified_scope(src: Source, node: SList, domain: Domain, scope: dict[str, str]) -> dict[str, str]:
    if len(node.items) != 3:
        raise src.error(node.pos, f"({node.head()} (?x - type) ...) takes a variable list and a body")
    vars_ = expect_list(src, node.items[1], "a variable list")
    inner = dict(scope)
    for v, t, _ in typed_list(src, vars_.items, "variable", variables=True, types=domain.types):
        inner[v] = t
    return inner


def term_type(src: Source, node: Node, domain: Domain, scope: dict[str, str], objects: dict[str, str]) -> str:
    """The type of a term (a variable in scope, a constant or an object), or an error naming it."""
    if isinstance(node, SList):
        raise src.error(node.pos, "expected an object or variable, found a list")
    t = node.text
    if t.startswith("?"):
        if t not in scope:
            raise src.error(node.pos, f"unknown variable {t!r}")
        return scope[t]
    if t in objects:
        return objects[t]
    if t in domain.constants:
        return domain.constants[t]
    expect_name(src, node, "object name")
    what = "object or constant" if objects else "constant"
    raise src.error(node.pos, f"unknown {what} {t!r}")


def check_atom(
    src: Source, node: SList, domain: Domain, scope: dict[str, str], objects: dict[str, str],
    table: dict[str, Signature] | None = None,
) -> None:
    """Check ``(pred t1 ... tn)``: a declared predicate (or function: ``table``), arity, term types."""
    table = domain.predicates if table is None else table
    kind = "predicate" if table is domain.predicates else "function"
    h = node.head()
    if h is None:
        raise src.error(node.pos, f"expected a {kind} name")
    sig = table.get(h)
    if sig is None:
        known = ", ".join(table) or "none"
        raise src.error(node.pos, f"unknown {kind} {h!r} (declared: {known})")
    args = node.items[1:]
    if len(args) != len(sig.params):
        raise src.error(node.pos, f"({h} ...) takes {len(sig.params)} argument(s), found {len(args)}")
    for a, (_, want) in zip(args, sig.params, strict=True):
        got = term_type(src, a, domain, scope, objects)
        if not domain.is_subtype(got, want):
            name = a.text if isinstance(a, Atom) else repr(a)
            raise src.error(a.pos, f"({h} ...): {name!r} is a {got}, not a {want}")


def _check_effect(src: Source, node: SList, domain: Domain, scope: dict[str, str]) -> None:
    h = node.head()
    if h == "and":
        for item in node.items[1:]:
            _check_effect(src, expect_list(src, item, "an effect"), domain, scope)
    elif h == "not":
        if len(node.items) != 2:
            raise src.error(node.pos, "(not ...) takes one atom")
        check_atom(src, expect_list(src, node.items[1], "an atom"), domain, scope, {})
    elif h == "forall":
        inner = _quantified_scope(src, node, domain, scope)
        _check_effect(src, expect_list(src, node.items[2], "an effect"), domain, inner)
    elif h == "when":
        if len(node.items) != 3:
            raise src.error(node.pos, "(when CONDITION EFFECT) takes two parts")
        check_condition(src, expect_list(src, node.items[1], "a condition"), domain, scope, {})
        _check_effect(src, expect_list(src, node.items[2], "an effect"), domain, scope)
    elif h == "increase":
        _check_cost(src, node, domain, scope)
    elif h in ("decrease", "assign", "scale-up", "scale-down"):
        raise src.error(node.pos, f"({h} ...) is not supported: only (increase (total-cost) ...)")
    else:
        check_atom(src, node, domain, scope, {})


def _check_cost(src: Source, node: SList, domain: Domain, scope: dict[str, str]) -> None:
    if len(node.items) != 3:
        raise src.error(node.pos, "(increase (total-cost) COST) takes two parts")
    target, value = node.items[1], node.items[2]
    if not (isinstance(target, SList) and target.head() == TOTAL_COST and len(target.items) == 1):
        raise src.error(node.pos, "only (increase (total-cost) ...) is supported")
    if TOTAL_COST not in domain.functions:
        raise src.error(target.pos, "(total-cost) is not declared in :functions")
    if isinstance(value, Atom):
        if not value.is_number or float(value.text) < 0:
            raise src.error(value.pos, "an action cost must be a number >= 0 or a function, "
                            f"found {value.text!r}")
        return
    check_atom(src, value, domain, scope, {}, table=domain.functions)


def read_domain(source: Source) -> Domain:
    """Parse and check a domain's text (see :func:`parse_domain`)."""
    return parse_domain(source, parse_sexpr(source))

