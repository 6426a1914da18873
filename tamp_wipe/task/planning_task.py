"""The task Fast Downward plans, built from a read problem, the scene and the operators' facts.

Fast Downward reads no fractional numbers, so the planning task is written afresh: the
problem's objects and boolean facts, the objects, facts and integer costs the domain's
operators derive from geometry (:meth:`~tamp_wipe.core.operators.Operator.task_facts`,
:meth:`~tamp_wipe.core.operators.Operator.cost_facts`), the goal's literals other than
``dirty`` plus ``(not (dirty d))`` for every dirt of the scene and ``(free)`` (the sponge
ends lifted), and ``(:metric minimize (total-cost))``. The domain is written back without
its geometry functions and ``:numeric-fluents`` (what Fast Downward takes).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from tamp_wipe.core.operators import Operator
from tamp_wipe.core.scene import Scene
from tamp_wipe.task.fast_downward import TaskPlanFailed
from tamp_wipe.task.pddl import FD_DROPPED_REQUIREMENTS, TOTAL_COST, Domain, Fact, Literal
from tamp_wipe.task.pddl_syntax import OBJECT
from tamp_wipe.task.problem_io import GEOMETRY_FLUENTS, LoadedProblem
from tamp_wipe.task.sexpr import Atom, SList, Source, parse_sexpr

HOME = "home"
"""The parking location of the arm (a constant of the wipe domains): where a problem that
does not say where the arm is starts."""


@dataclass
class PlanningTask:
    """A ground task: objects, true facts, integer costs, goal.

    Attributes:
        name: The problem's name (``-task`` is added when written).
        domain: The domain.
        objects: Type -> object names (the domain's constants included), in the domain's
            type order.
        facts: The true atoms of the initial state, in order.
        numbers: Ground cost function -> value [the domain's cost unit].
        goal: The goal's literals.
    """

    name: str
    domain: Domain
    objects: dict[str, list[str]]
    facts: list[Fact]
    numbers: dict[Fact, int]
    goal: list[Literal] = field(default_factory=list)

    def object_type(self) -> dict[str, str]:
        """Object -> type."""
        return {o: t for t, names in self.objects.items() for o in names}

    def problem_pddl(self) -> str:
        """The task as a PDDL problem for :meth:`domain_pddl`."""
        objects = "\n   ".join(f"{' '.join(names)} - {t}" for t, names in self.objects.items() if names)
        init = [_atom(f) for f in self.facts]
        init += [f"(= {_atom(k)} {v})" for k, v in self.numbers.items()]
        init.append(f"(= ({TOTAL_COST}) 0)")
        goal = " ".join(_atom(a) if pos else f"(not {_atom(a)})" for pos, a in self.goal)
        body = "\n    ".join(init)
        return (
            f"(define (problem {self.name}-task)\n  (:domain {self.domain.name})\n"
            f"  (:objects\n   {objects})\n  (:init\n    {body})\n"
            f"  (:goal (and {goal}))\n  (:metric minimize ({TOTAL_COST})))\n"
        )

    def domain_pddl(self) -> str:
        """The domain as Fast Downward reads it.

        Its constants are the task's objects; its only functions are the cost functions and
        ``total-cost``.
        """
        return domain_for_fast_downward(self.domain)


def _atom(f: Fact) -> str:
    if f[0] == "=":
        return f"(= {f[1]} {f[2]})"
    return "(" + " ".join(f) + ")"


def domain_for_fast_downward(domain: Domain) -> str:
    """``domain`` without geometry functions, numeric-fluent requirements and constants."""
    reqs = " ".join(r for r in domain.requirements if r not in FD_DROPPED_REQUIREMENTS)
    children: dict[str, list[str]] = {}
    for t, parent in domain.types.items():
        children.setdefault(parent, []).append(t)
    types = "\n    ".join(f"{' '.join(ts)} - {p}" for p, ts in children.items())
    preds = "\n    ".join(_signature(s.name, s.params) for s in domain.predicates.values())
    costs = domain.cost_functions() | {TOTAL_COST}
    funcs = "\n    ".join(_signature(s.name, s.params) for s in domain.functions.values() if s.name in costs)
    actions = []
    for a in domain.actions:
        params = " ".join(f"{v} - {t}" for v, t in a.params)
        text = f" (:action {a.name}\n  :parameters ({params})"
        if a.precondition is not None:
            text += f"\n  :precondition {a.precondition!r}"
        if a.effect is not None:
            text += f"\n  :effect {a.effect!r}"
        actions.append(text + ")")
    return (
        f"(define (domain {domain.name})\n (:requirements {reqs})\n (:types\n    {types})\n"
        f" (:predicates\n    {preds})\n (:functions\n    {funcs})\n" + "\n".join(actions) + ")\n"
    )


def _signature(name: str, params: tuple[tuple[str, str], ...]) -> str:
    return "(" + " ".join([name] + [f"{v} - {t}" for v, t in params]) + ")"


def parse_facts(texts: list[str], domain: Domain, what: str) -> tuple[list[Fact], dict[Fact, float]]:
    """Facts written as PDDL strings (an operator's) as atoms and numbers, checked against the domain.

    Raises:
        InvalidProblem: A fact the domain cannot express (an operator's bug).
    """
    src = Source(Path(f"<{what}>"), "(" + " ".join(texts) + ")")
    facts: list[Fact] = []
    numbers: dict[Fact, float] = {}
    for node in parse_sexpr(src).items:
        if not isinstance(node, SList) or not node.items:
            raise src.error(node.pos, "expected a fact")
        if node.head() == "=":
            fn, value = node.items[1], node.items[2]
            if not (isinstance(fn, SList) and isinstance(value, Atom) and value.is_number):
                raise src.error(node.pos, "expected (= (FUNCTION ARGS) NUMBER)")
            key = tuple(a.text for a in fn.items if isinstance(a, Atom))
            if key[0] not in domain.functions:
                raise src.error(node.pos, f"function {key[0]!r} is not in domain {domain.name!r}")
            numbers[key] = float(value.text)
        else:
            fact = tuple(a.text for a in node.items if isinstance(a, Atom))
            if fact[0] not in domain.predicates:
                raise src.error(node.pos, f"predicate {fact[0]!r} is not in domain {domain.name!r}")
            facts.append(fact)
    return facts, numbers


def build_task(
    problem: LoadedProblem,
    scene: Scene,
    operators: Mapping[str, type[Operator]],
) -> PlanningTask:
    """The planning task of ``scene``'s dirt (see the module docstring).

    The dirt (objects, ``on`` and ``dirty`` facts, ``(not (dirty d))`` goals), the surfaces
    and the basins come from ``scene``, so the task can be planned over perceived dirt or
    without what turned out unreachable; every other object, fact and goal literal comes
    from the problem.

    Raises:
        InvalidProblem: The problem gives a cost the operators derive from geometry, or a
            cost that is no integer.
        TaskPlanFailed: A goal literal names an object the scene no longer holds.
    """
    domain, pb = problem.domain, problem.pddl
    scene_kinds = {"surface", "dirt"} | ({"basin"} if "basin" in domain.types else set())
    from_scene = {
        "surface": list(scene.surfaces),
        "dirt": [d.name for d in scene.dirt],
        "basin": [b.name for b in scene.basins],
    }
    dropped = {o for o, t in pb.objects.items() if _kind_of(domain, t, scene_kinds) is not None}
    kept_scene = {n for names in from_scene.values() for n in names}
    by_type: dict[str, list[str]] = {t: [] for t in [OBJECT, *domain.types]}
    for c, t in domain.constants.items():
        by_type[t].append(c)
    for kind in sorted(scene_kinds):
        for name in from_scene[kind]:
            by_type[pb.objects.get(name, kind)].append(name)
    for o, t in pb.objects.items():
        if _kind_of(domain, t, scene_kinds) is None:
            by_type[t].append(o)
    ops = [operators[a.name] for a in domain.actions if a.name in operators]
    extra: list[str] = []
    for op in ops:
        objs, facts_ = op.task_facts(scene)
        for t, names in objs.items():
            by_type.setdefault(t, []).extend(names)
        extra += facts_
    extra_facts, _ = parse_facts(extra, domain, "operator task facts")
    facts: list[Fact] = [("on", d.name, d.surface) for d in scene.dirt] + extra_facts
    facts += [("dirty", d.name) for d in scene.dirt]
    gone = dropped - kept_scene
    for f in pb.facts:
        if f[0] in ("on", "dirty") and len(f) > 1 and f[1] in dropped:
            continue  # the scene's dirt facts are written above
        if any(a in gone for a in f[1:]):
            continue
        facts.append(f)
    if not any(f[0] == "arm-at" for f in pb.facts):  # see initial_facts
        facts += [("arm-at", HOME), ("free",)]
    cost_texts = [t for op in ops for t in op.cost_facts(scene)]
    _, derived = parse_facts(cost_texts, domain, "operator cost facts")
    numbers: dict[Fact, int] = {}
    for key, value in pb.numbers.items():
        if key[0] in GEOMETRY_FLUENTS or key == (TOTAL_COST,) or any(a in gone for a in key[1:]):
            continue
        if key in derived or any(k[0] == key[0] for k in derived):
            raise pb.error_at(key, f"({' '.join(key)}) is derived from geometry by the operators; "
                              "remove it from :init")
        if value != int(value) or value < 0:
            raise pb.error_at(key, f"({' '.join(key)}) = {value:g}: Fast Downward takes integer costs >= 0")
        numbers[key] = int(value)
    for key, value in derived.items():
        numbers[key] = int(round(value))
    goal: list[Literal] = list(problem.goal_literals)
    for g in goal:
        for a in g[1][1:]:
            if a in gone:
                lit = _atom(g[1]) if g[0] else f"(not {_atom(g[1])})"
                raise TaskPlanFailed(f"the goal {lit} names {a}, which is not planned for "
                                     "(out of reach or not seen)", info={"status": "UNSOLVABLE"})
    goal += [(False, ("dirty", d.name)) for d in scene.dirt]
    if (True, ("free",)) not in goal:
        goal.append((True, ("free",)))
    objects = {t: names for t, names in by_type.items() if names}
    return PlanningTask(pb.name, domain, objects, facts, numbers, goal)


def initial_facts(problem: LoadedProblem) -> set[Fact]:
    """The problem's true facts at the start, the arm parked at ``home`` unless it says otherwise."""
    facts = set(problem.pddl.facts)
    if not any(f[0] == "arm-at" for f in facts):
        facts |= {("arm-at", HOME), ("free",)}
    return facts


def goal_literals_hold(problem: LoadedProblem) -> bool:
    """Whether the goal's literals other than dirt hold at the start (no plan needed for them)."""
    facts = initial_facts(problem)

    def holds(positive: bool, atom: Fact) -> bool:
        true = atom[1] == atom[2] if atom[0] == "=" else atom in facts
        return true == positive

    return all(holds(p, a) for p, a in problem.goal_literals)


def _kind_of(domain: Domain, t: str, kinds: set[str]) -> str | None:
    """Which of ``kinds`` type ``t`` is (the scene holds those objects), else None."""
    for k in sorted(kinds):
        if domain.is_subtype(t, k):
            return k
    return None
