"""Wipe-path planning: the reference paper's formulations and ours.

``plan_wipe_path(formulation, dirt_xy, start_xy, end_xy, ...) -> WipePath`` is the entry
point; :data:`FORMULATIONS` lists the names. A formulation is a :class:`Formulation`
subclass in its own module, registered under the entry-point group
``tamp_wipe.formulations``.
"""

from tamp_wipe.wipepath.config import (
    PAPER_REACH_EPSILON,
    CoverageConfig,
    WipePathConfig,
)
from tamp_wipe.wipepath.errors import UnknownFormulation
from tamp_wipe.wipepath.formulation import Formulation, PathProblem, PathSolution
from tamp_wipe.wipepath.planner import plan_wipe_path
from tamp_wipe.wipepath.registry import (
    DEFAULT_EPSILON,
    FORMULATION_CLASSES,
    FORMULATIONS,
    get_formulation,
    load_formulations,
)
from tamp_wipe.wipepath.result import WipePath

__all__ = [
    "DEFAULT_EPSILON",
    "FORMULATIONS",
    "FORMULATION_CLASSES",
    "PAPER_REACH_EPSILON",
    "CoverageConfig",
    "Formulation",
    "PathProblem",
    "PathSolution",
    "UnknownFormulation",
    "WipePath",
    "WipePathConfig",
    "get_formulation",
    "load_formulations",
    "plan_wipe_path",
]
