"""What skills, operators, observers and the recorder need from a world: :class:`WorldInterface`.

The seam between the planning and control layers and whatever moves the arm: the pybullet
:class:`tamp_wipe.sim.world.World` implements it, and so would another simulator or a real
robot driver. It covers stepping (torques in, the sponge's contact out, a fixed time step,
hooks after each step), the arm's state, contacts, rendering, the dirt readout and the
sponge's load. Everything it returns is a core type (:mod:`tamp_wipe.core.state`,
:mod:`tamp_wipe.core.camera_matrices`, :mod:`tamp_wipe.core.scene`).

It is ``runtime_checkable``: ``isinstance(world, WorldInterface)`` checks that every member
exists (on Python 3.11 that reads the properties, e.g. ``sponge_load``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np

from tamp_wipe.core.camera_matrices import CameraMatrices
from tamp_wipe.core.scene import Scene
from tamp_wipe.core.state import CameraImage, RobotState, SpongeContact

StepHook = Callable[["WorldInterface"], None]
"""Called as ``fn(world)`` after every :meth:`WorldInterface.step`."""


@runtime_checkable
class WorldInterface(Protocol):
    """A world the arm acts in: stepped with joint torques at a fixed time step.

    Surface names are ``"table"`` and the scene's plate names; dirt patch names are the
    scene's.
    """

    # ------------------------------------------------------------------ stepping
    @property
    def scene(self) -> Scene:
        """The scene the world was built from (geometry, friction, dirt as given)."""
        ...

    @property
    def timestep_s(self) -> float:
        """Duration of one :meth:`step` [s]."""
        ...

    @property
    def time_s(self) -> float:
        """World time since the start [s] (advances by :attr:`timestep_s` per step)."""
        ...

    def step(self, tau: np.ndarray) -> SpongeContact:
        """Apply joint torques for one time step, then run the step hooks.

        Args:
            tau: Joint torques (n_dof,) [N m] (clipped to the arm's limits).

        Returns:
            The sponge's contact during this step.

        Raises:
            InvalidArgument: Wrong shape or non-finite torques.
        """
        ...

    def add_step_hook(self, fn: StepHook) -> None:
        """Call ``fn(world)`` after every step from now on (in the order added).

        Raises:
            InvalidArgument: ``fn`` is not callable or already registered.
        """
        ...

    def remove_step_hook(self, fn: StepHook) -> None:
        """Stop calling ``fn`` after steps.

        Raises:
            InvalidArgument: ``fn`` is not registered.
        """
        ...

    # ------------------------------------------------------------------ robot
    def robot_state(self) -> RobotState:
        """Joint state, dynamics and tool-frame kinematics of the arm now (read-only arrays)."""
        ...

    def reset_arm(self, q: np.ndarray) -> None:
        """Put the arm at joint positions ``q`` (n_dof,) [rad] with zero velocity.

        Raises:
            InvalidArgument: Wrong shape or non-finite values.
        """
        ...

    # ------------------------------------------------------------------ contacts
    def arm_collisions(self) -> list[tuple[str, str]]:
        """(arm link, body) pairs of arm links other than the sponge touching anything.

        Returns:
            Sorted unique pairs as of the last step or reset.
        """
        ...

    def plate_positions(self) -> dict[str, np.ndarray]:
        """Plate name -> current centre (3,) [m]."""
        ...

    def plate_yaw_rad(self) -> dict[str, float]:
        """Plate name -> current rotation about the world z axis [rad]."""
        ...

    # ------------------------------------------------------------------ rendering
    def top_camera_matrices(self, width: int, height: int) -> CameraMatrices:
        """View and projection of the top-down camera :meth:`render_top` renders.

        Args:
            width: Image width [px].
            height: Image height [px].

        Raises:
            InvalidArgument: Non-positive size.
        """
        ...

    def render_top(self, width: int = 640, height: int = 480) -> CameraImage:
        """Render the top-down camera (what perception sees), dirt up to date.

        Args:
            width: Image width [px].
            height: Image height [px].

        Raises:
            InvalidArgument: Non-positive size.
        """
        ...

    def render(self, camera: CameraMatrices, width: int, height: int) -> CameraImage:
        """Render any camera with colour, metric depth and segmentation.

        Args:
            camera: View and projection built for this size.
            width: Image width [px].
            height: Image height [px].

        Raises:
            InvalidArgument: Non-positive size.
        """
        ...

    def render_rgb(
        self,
        camera: CameraMatrices,
        width: int,
        height: int,
        *,
        backdrop: np.ndarray | None = None,
    ) -> np.ndarray:
        """Colour image only (H, W, 3) uint8 of any camera (for recording).

        Args:
            camera: View and projection built for this size.
            width: Image width [px].
            height: Image height [px].
            backdrop: Image (H, W, 3) uint8 shown wherever nothing is drawn (the floor
                hidden), or None.

        Raises:
            InvalidArgument: Non-positive size or a backdrop of the wrong shape.
        """
        ...

    # ------------------------------------------------------------------ dirt and sponge
    def dirt_removed_pct(self) -> dict[str, float]:
        """Dirt patch name -> 100 * (1 - remaining / initial) of that patch's dirt [%]."""
        ...

    def dirt_clean(self) -> dict[str, bool]:
        """Dirt patch name -> whether every part of the patch is below the clean threshold."""
        ...

    def total_dirt_removed_pct(self) -> float:
        """100 * (1 - remaining / initial) over all dirt [%] (100 without dirt)."""
        ...

    @property
    def sponge_load(self) -> float:
        """Dirt the sponge holds [thickness units x m^2] (0 right after rinsing)."""
        ...

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        """Release the world's resources (idempotent)."""
        ...
