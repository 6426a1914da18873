"""Plan over surfaces, not dirt: one representative dirt per group of interchangeable dirt.

With many dirt an optimal search drowns in the orders in which the dirt of one surface can
be wiped, although the order inside a surface is the wipe path's job. When the domain makes
the dirt *interchangeable*, the planner gets one representative per group and every action
on a representative is repeated for the rest of its group afterwards.

Validity is decided from the domain's action schemas, never from action names
(:func:`why_not_interchangeable`): no action takes two dirt (or a parameter that could be
one), every action is a conjunction of literals (no quantifier, condition or disjunction),
and every effect literal of an action that takes a dirt is about that dirt (its cost
aside). Then an action on one dirt changes nothing another dirt's actions or any other
action reads, so the actions on a group's members can follow each other wherever the plan
acts on the representative. Two dirt are in one group when the task says the same of
them: the same facts and goal literals with one name put for the other
(:func:`group_dirt`; in the wipe domain: dirt on the same surface). Costs may differ:
each member pays its own. The expanded plan is optimal when the representative's actions
are the cheapest for each member too (true in the wipe domain, where a dirt's one action
is its wipe); ``benchmarks/plan_scaling.py`` compares it with the full optimal search.
The wipe-rinse domain's wipe also moves the sponge's load level, so its dirt are not
interchangeable and large wipe-rinse tasks go to a satisficing search instead.
"""

from __future__ import annotations

from tamp_wipe.task.pddl import Domain, Fact
from tamp_wipe.task.pddl_syntax import OBJECT
from tamp_wipe.task.planning_task import PlanningTask
from tamp_wipe.task.sexpr import Atom

DIRT = "dirt"
"""The type whose objects are grouped."""


def why_not_interchangeable(domain: Domain) -> str | None:
    """Why the domain's dirt cannot be grouped (None: they can; see the module docstring)."""
    if DIRT not in domain.types:
        return f"domain {domain.name!r} has no type {DIRT!r}"
    if any(domain.is_subtype(t, DIRT) for t in domain.constants.values()):
        return f"domain {domain.name!r} has dirt constants"
    for a in domain.actions:
        literals = a.effect_literals()
        if literals is None or not a.precondition_is_conjunctive():
            return f"action {a.name} has quantified, conditional or disjunctive parts"
        dirt_vars = [v for v, t in a.params if domain.is_subtype(t, DIRT)]
        wider = [v for v, t in a.params if t != DIRT and domain.is_subtype(DIRT, t)]
        if wider:
            return f"action {a.name}'s parameter {wider[0]} can be a dirt"
        if len(dirt_vars) > 1:
            return f"action {a.name} takes two dirt"
        if not dirt_vars:
            continue
        for _, atom in literals:
            args = [x.text for x in atom.items[1:] if isinstance(x, Atom)]
            if dirt_vars[0] not in args:
                return f"action {a.name} changes {atom!r}, which is not about its dirt {dirt_vars[0]}"
    return None


def group_dirt(task: PlanningTask) -> dict[str, list[str]] | None:
    """Representative -> its group (representative first, in task order).

    Returns:
        The groups, or None when a fact or goal literal names two dirt.
    """
    types = task.object_type()
    dirt = [o for o, t in types.items() if task.domain.is_subtype(t, DIRT)]
    dirt_set = set(dirt)
    said: dict[str, list[tuple[object, ...]]] = {d: [] for d in dirt}

    def about(kind: str, fact: Fact) -> bool:
        named = [a for a in fact[1:] if a in dirt_set]
        if len(named) > 1:
            return False
        if named:
            said[named[0]].append((kind, *("?" if a == named[0] else a for a in fact)))
        return True

    for f in task.facts:
        if not about("fact", f):
            return None
    for positive, f in task.goal:
        if not about("goal" if positive else "not-goal", f):
            return None
    groups: dict[tuple[tuple[object, ...], ...], list[str]] = {}
    for d in dirt:
        groups.setdefault(tuple(sorted(said[d], key=repr)), []).append(d)
    return {members[0]: members for members in groups.values()}


def representatives_task(task: PlanningTask, groups: dict[str, list[str]]) -> PlanningTask:
    """The task with each group's representative only."""
    others = {m for members in groups.values() for m in members[1:]}

    def keep(fact: Fact) -> bool:
        return not any(a in others for a in fact[1:])

    objects = {t: [o for o in names if o not in others] for t, names in task.objects.items()}
    return PlanningTask(
        name=task.name,
        domain=task.domain,
        objects={t: names for t, names in objects.items() if names or t == OBJECT},
        facts=[f for f in task.facts if keep(f)],
        numbers={k: v for k, v in task.numbers.items() if keep(k)},
        goal=[g for g in task.goal if keep(g[1])],
    )


def expand(
    actions: tuple[tuple[str, ...], ...], groups: dict[str, list[str]]
) -> tuple[tuple[str, ...], ...]:
    """Repeat every action on a representative for each member of its group, in group order."""
    out: list[tuple[str, ...]] = []
    for a in actions:
        rep = next((x for x in a[1:] if x in groups), None)
        if rep is None:
            out.append(a)
            continue
        out += [a[:1] + tuple(m if x == rep else x for x in a[1:]) for m in groups[rep]]
    return tuple(out)
