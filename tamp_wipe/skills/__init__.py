"""Skills that execute refined actions on a world: move, descend, wipe, ascend.

Each skill is a closed loop at the world's timestep (:mod:`tamp_wipe.skills.run`) built from
the time profiles of :mod:`~tamp_wipe.skills.profiles` and the orientations of
:mod:`~tamp_wipe.skills.rotations`: free motion in :mod:`~tamp_wipe.skills.free`, contact
in :mod:`~tamp_wipe.skills.contact`, each watched by a force guard
(:mod:`~tamp_wipe.skills.guard`). Each returns a :class:`SkillMetrics`;
:func:`summarize` pools several. A world is anything that implements
:class:`~tamp_wipe.core.world.WorldInterface`.
"""

from tamp_wipe.skills.contact import ascend, descend, wipe
from tamp_wipe.skills.corners import split_at_corners
from tamp_wipe.skills.free import follow_joint_path, move_to
from tamp_wipe.skills.guard import ForceGuard
from tamp_wipe.skills.metrics import ExecutionSummary, SkillMetrics, Trace, summarize
from tamp_wipe.skills.profiles import PathProfile, hermite, min_jerk, min_jerk_duration_s, path_profile
from tamp_wipe.skills.rotations import Turn, flat_rotation

__all__ = [
    "ExecutionSummary",
    "ForceGuard",
    "SkillMetrics",
    "Trace",
    "PathProfile",
    "Turn",
    "ascend",
    "descend",
    "flat_rotation",
    "follow_joint_path",
    "hermite",
    "min_jerk",
    "min_jerk_duration_s",
    "move_to",
    "split_at_corners",
    "summarize",
    "path_profile",
    "wipe",
]
