"""Motion layer: URDF kinematic chain, CasADi IK, collision world, OMPL planner, timing.

Names are loaded on first use (PEP 562), so ``from tamp_wipe.motion.ik import ...`` does not
pay for importing fcl, trimesh and OMPL.
"""

from __future__ import annotations

import importlib
from typing import Any

_WHERE = {
    "JointSpec": "chain",
    "KinematicChain": "chain",
    "robot_chain": "chain",
    "load_chain": "chain",
    "IKConfig": "ik",
    "IKResult": "ik",
    "IKSolver": "ik",
    "solve_ik": "ik",
    "sponge_down_rotation": "ik",
    "Box": "collision",
    "CollisionConfig": "collision",
    "CollisionWorld": "collision",
    "MotionPlan": "planner",
    "MotionPlanner": "planner",
    "PlannerConfig": "planner",
    "TimedMotion": "planner",
    "densify": "planner",
    "plan_motion": "planner",
    "JointTrajectory": "timing",
    "TimingConfig": "timing",
    "time_parameterize": "timing",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    """Import the submodule that defines ``name`` on first access."""
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'tamp_wipe.motion' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"tamp_wipe.motion.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
