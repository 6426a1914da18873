"""The formulations: entry points of the group ``tamp_wipe.formulations``, loaded once.

Each entry point names one :class:`~tamp_wipe.wipepath.formulation.Formulation` subclass,
its key equal to the class's ``name``; the loader of :mod:`tamp_wipe.core.registry` rejects
duplicates and names an entry point that fails to import. They are loaded when this module
is first imported (a formulation module is small: its solver comes with its first solve)
and listed by ``rank``: :data:`FORMULATIONS` is baseline, strict, threshold, objective,
ordered, coverage, then any others.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from importlib.metadata import EntryPoint
from types import MappingProxyType

from tamp_wipe.core.registry import PluginGroup, load_plugins, ranked
from tamp_wipe.wipepath.errors import UnknownFormulation
from tamp_wipe.wipepath.formulation import Formulation

GROUP = "tamp_wipe.formulations"
"""Entry-point group of wipe-path formulations."""

PLUGINS: PluginGroup[Formulation] = PluginGroup(GROUP, Formulation, "formulation")
"""The formulation plugin group."""


def load_formulations(eps: Iterable[EntryPoint] | None = None) -> dict[str, type[Formulation]]:
    """Load every registered formulation class, by name, in listing order (``rank``, name).

    Args:
        eps: Entry points to load (default: the installed ``tamp_wipe.formulations`` group).

    Returns:
        Name -> formulation class.

    Raises:
        PluginLoadError: An entry point fails to import, is not a Formulation subclass, or
            its key is not the class's ``name``; or two entry points register one name.
    """
    return ranked(load_plugins(PLUGINS, eps))


FORMULATION_CLASSES: Mapping[str, type[Formulation]] = MappingProxyType(load_formulations())
"""Every installed formulation by name, in listing order."""

FORMULATIONS: tuple[str, ...] = tuple(FORMULATION_CLASSES)
"""Formulation names in listing order (the paper's four first)."""

DEFAULT_EPSILON: Mapping[str, float] = MappingProxyType(
    {n: c.default_epsilon for n, c in FORMULATION_CLASSES.items() if c.default_epsilon is not None}
)
"""Default squared reach tolerance eps [m^2] of every formulation that uses one (the
paper's values: strict 1e-4, threshold 5e-4 (its text says 0.005, its code 5e-4), and
ordered 1e-4). Formulations not listed do not use eps."""


def get_formulation(
    name: str, formulations: Mapping[str, type[Formulation]] = FORMULATION_CLASSES
) -> type[Formulation]:
    """The formulation class called ``name``.

    Args:
        name: Formulation name.
        formulations: Where to look (default: the installed ones).

    Raises:
        UnknownFormulation: No such formulation (an InvalidArgument; the message lists the
            valid names).
    """
    try:
        return formulations[name]
    except KeyError:
        raise UnknownFormulation(name, formulations) from None
