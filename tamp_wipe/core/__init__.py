"""Scene types, physics constants, exceptions and the world seam shared by every layer (numpy only)."""

from tamp_wipe.core.camera_matrices import CameraMatrices
from tamp_wipe.core.errors import (
    ExecutionFailed,
    ForceWindowEmpty,
    IKFailed,
    InvalidArgument,
    InvalidProblem,
    InvalidScene,
    NoMotionPlan,
    OperatorNotFound,
    PerceptionUnavailable,
    RefinementFailed,
    TampWipeError,
    WipePathFailed,
)
from tamp_wipe.core.physics import CLEAN_THRESHOLD, GRAVITY_MPS2, ForceWindow, force_window
from tamp_wipe.core.scene import (
    TABLE,
    Basin,
    DirtBlob,
    DirtModel,
    DirtPatch,
    Friction,
    Plate,
    Scene,
    Sponge,
    Table,
)
from tamp_wipe.core.state import CameraImage, RinseEvent, RobotState, SpongeContact
from tamp_wipe.core.world import StepHook, WorldInterface

__all__ = [
    "CLEAN_THRESHOLD",
    "GRAVITY_MPS2",
    "TABLE",
    "Basin",
    "CameraImage",
    "CameraMatrices",
    "DirtBlob",
    "DirtModel",
    "DirtPatch",
    "ExecutionFailed",
    "ForceWindow",
    "ForceWindowEmpty",
    "Friction",
    "IKFailed",
    "InvalidArgument",
    "InvalidProblem",
    "InvalidScene",
    "NoMotionPlan",
    "OperatorNotFound",
    "PerceptionUnavailable",
    "Plate",
    "RefinementFailed",
    "RinseEvent",
    "RobotState",
    "Scene",
    "Sponge",
    "SpongeContact",
    "StepHook",
    "Table",
    "TampWipeError",
    "WipePathFailed",
    "WorldInterface",
    "force_window",
]
