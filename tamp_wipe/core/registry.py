"""Plugin registry: operators, formulations and experiments come from entry-point groups.

One loader serves every group (:class:`PluginGroup`): it rejects duplicate names, checks
that each entry point's key equals its class's ``name``, re-raises load errors naming the
entry point, and the lookups list what is available when a name is missing. Nothing is
swallowed, nothing is picked silently. The groups: ``tamp_wipe.operators`` (here, with
:func:`load_operators` and :func:`get_operator`), ``tamp_wipe.formulations``
(:mod:`tamp_wipe.wipepath.registry`) and ``tamp_wipe.experiments``
(:mod:`tamp_wipe.experiments.registry`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from importlib.metadata import EntryPoint, entry_points
from typing import Generic, TypeVar, cast

from tamp_wipe.core.errors import OperatorNotFound, TampWipeError
from tamp_wipe.core.operators import Operator

T = TypeVar("T")

GROUP = "tamp_wipe.operators"
"""Entry-point group of operator plugins."""


class PluginLoadError(TampWipeError):
    """A plugin entry point failed to load, is not of its group's base class, or is registered twice."""


class OperatorLoadError(PluginLoadError):
    """An operator entry point failed to load or is not an Operator."""


@dataclass(frozen=True)
class PluginGroup(Generic[T]):
    """One entry-point group of plugin classes.

    Attributes:
        group: Entry-point group name, e.g. ``tamp_wipe.operators``.
        base: Class every plugin must subclass; it declares a class attribute ``name``
            (typed ``type``, not ``type[T]``: a base is usually abstract).
        kind: What a plugin is called in messages (``operator``, ``formulation``, ...).
        error: Exception raised when an entry point cannot be used.
    """

    group: str
    base: type
    kind: str
    error: type[PluginLoadError] = PluginLoadError


OPERATORS: PluginGroup[Operator] = PluginGroup(GROUP, Operator, "operator", OperatorLoadError)
"""The operator plugins: one per PDDL action."""


def _a(noun: str) -> str:
    """``noun`` with its indefinite article (``an Operator``, ``a Formulation``)."""
    return f"{'an' if noun[:1].lower() in 'aeiou' else 'a'} {noun}"


def load_plugins(group: PluginGroup[T], eps: Iterable[EntryPoint] | None = None) -> dict[str, type[T]]:
    """Load every plugin class of ``group``, keyed by its name, in entry-point order.

    Args:
        group: The group to load.
        eps: Entry points to load (default: the installed entry points of ``group.group``).

    Returns:
        Name -> plugin class.

    Raises:
        PluginLoadError: (``group.error``) An entry point fails to import, is not a
            subclass of ``group.base``, or its key disagrees with the class's ``name``; or
            two entry points register one name.
    """
    found: dict[str, type[T]] = {}
    origin: dict[str, str] = {}
    for ep in entry_points(group=group.group) if eps is None else eps:
        try:
            cls = ep.load()
        except Exception as exc:
            raise group.error(
                f"{group.kind} entry point {ep.name!r} ({ep.value}) failed to load: "
                f"{type(exc).__name__}: {exc}"
            ) from exc
        if not (isinstance(cls, type) and issubclass(cls, group.base)):
            raise group.error(
                f"entry point {ep.name!r} ({ep.value}) is not {_a(group.base.__name__)} class"
            )
        named = getattr(cls, "name", None)
        if named != ep.name:
            raise group.error(f"entry point {ep.name!r} ({ep.value}) loads {group.kind} named {named!r}")
        if ep.name in found:
            raise group.error(
                f"{group.kind} {ep.name!r} is registered twice: {origin[ep.name]} and {ep.value}"
            )
        found[ep.name] = cast("type[T]", cls)
        origin[ep.name] = ep.value
    return found


def ranked(plugins: Mapping[str, type[T]]) -> dict[str, type[T]]:
    """``plugins`` ordered by their class attribute ``rank`` (lower first), then by name.

    Entry points come in no order a listing should rely on (setuptools sorts them by key);
    a rank keeps tables, plots and ``--help`` in the order their authors chose.
    """
    return dict(sorted(plugins.items(), key=lambda kv: (getattr(kv[1], "rank", 0), kv[0])))


def load_operators(eps: Iterable[EntryPoint] | None = None) -> dict[str, type[Operator]]:
    """Load every registered operator class, keyed by the PDDL action it grounds.

    Args:
        eps: Entry points to load (default: the installed ``tamp_wipe.operators`` group).

    Returns:
        Action name -> operator class.

    Raises:
        OperatorLoadError: An entry point fails to import, is not an Operator subclass, or
            its name disagrees with the operator's ``name``; or two entry points register
            one name.
    """
    return load_plugins(OPERATORS, eps)


def get_operator(name: str, operators: Mapping[str, type[Operator]]) -> type[Operator]:
    """The operator for action ``name``.

    Raises:
        OperatorNotFound: No operator grounds ``name``; the message lists the available ones.
    """
    try:
        return operators[name]
    except KeyError:
        available = ", ".join(sorted(operators)) or "none"
        raise OperatorNotFound(f"no operator for action {name!r} (available: {available})") from None
