"""The simulated wiping world in pybullet: the arm with its sponge, table, loose plates, dirt maps.

:class:`World` is a facade over small parts, each its own module, that get what they need
(client id, body ids, scene, maps) as arguments and never hold the World:

* :mod:`~tamp_wipe.sim.layout`: the robot's links, park pose, constants, per-body friction;
* :mod:`~tamp_wipe.sim.bodies`: building the robot, table, table-top tiles, plates, basins,
  floor (inertias from the URDF, no artificial damping);
* :mod:`~tamp_wipe.sim.arm`: torque commands and the arm's cached state and contacts (the
  arm is torque-controlled; the World never drives it by itself);
* :mod:`~tamp_wipe.sim.contact`: the sponge's contact forces, Preston wear of the dirt maps
  after every step, arm collisions;
* :mod:`~tamp_wipe.sim.sponge_load`: the sponge's load and efficiency, rinsing in basins;
* :mod:`~tamp_wipe.sim.textures` and :mod:`~tamp_wipe.sim.render`: dirt maps drawn into the
  surfaces' textures lazily, when a camera renders.

It implements :class:`~tamp_wipe.core.world.WorldInterface`, what skills and operators use.

Step hooks. :meth:`World.add_step_hook` registers ``fn(world)`` to run after every step (for
recorders); with none registered a step costs one attribute check more.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from tamp_wipe.core.camera_matrices import CameraMatrices
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.physics import GRAVITY_MPS2
from tamp_wipe.core.scene import TABLE, Scene
from tamp_wipe.core.state import CameraImage, RinseEvent, RobotState, SpongeContact
from tamp_wipe.core.world import StepHook
from tamp_wipe.robots import RobotDescription, default_robot
from tamp_wipe.sim._bullet import pybullet as p
from tamp_wipe.sim.appearance import Appearance
from tamp_wipe.sim.arm import Arm
from tamp_wipe.sim.bodies import build_bodies, positions_m, yaws_rad
from tamp_wipe.sim.camera import TopCamera, top_camera
from tamp_wipe.sim.contact import SpongeWear
from tamp_wipe.sim.dirt_map import DirtMap, build_dirt_maps, total_removed_pct
from tamp_wipe.sim.display import require_display
from tamp_wipe.sim.layout import friction_coefficients
from tamp_wipe.sim.render import Renderer
from tamp_wipe.sim.sponge_load import SpongeLoad
from tamp_wipe.sim.textures import Textures, clean_images


class World:
    """pybullet world of one scene: the arm in torque mode, the table, plates and dirt.

    Attributes:
        scene: The scene it was built from.
        timestep_s: Physics time step [s].
        time_s: Simulated time since construction [s].
        appearance: Colours and light used by :meth:`render_top`.
        camera: Placement of the top-down camera.
        effort_limits_nm: Joint torque limits from the URDF (n_dof,) [N m]; ``step`` clips to them.
        joint_damping_nms: Viscous joint damping the URDF gives and pybullet applies (n_dof,)
            [N m s/rad]; not part of ``RobotState.bias``.
        friction: Per-body lateral friction coefficients used (see :mod:`tamp_wipe.sim.layout`).
        robot: The arm's description.
        robot_id: pybullet body id of the arm.
        robot_body: The loaded arm: its pybullet joint indices, sponge and tool link indices.
        table_id: pybullet body id of the table.
        plate_ids: Plate name -> pybullet body id.
        basin_ids: Basin name -> pybullet body id.
        floor_id: pybullet body id of the (visual-only) floor, or None.
    """

    def __init__(
        self,
        scene: Scene,
        *,
        gui: bool = False,
        timestep_s: float = 1e-3,
        q0: np.ndarray | None = None,
        appearance: Appearance | None = None,
        camera: TopCamera | None = None,
        robot: RobotDescription | None = None,
    ) -> None:
        """Build the world.

        Args:
            scene: Geometry, friction and dirt.
            gui: Open pybullet's GUI instead of DIRECT mode.
            timestep_s: Fixed physics time step [s].
            q0: Initial joint positions (n_dof,) [rad]; default the robot's ``park_q``.
            appearance: Colours and light (default :class:`Appearance()`).
            camera: Top camera placement (default :class:`TopCamera()`).
            robot: The arm (default :func:`~tamp_wipe.robots.default_robot`).

        Raises:
            InvalidArgument: Bad time step or q0.
            DisplayUnavailable: ``gui`` without a display to open.
        """
        if not (math.isfinite(timestep_s) and 0.0 < timestep_s <= 0.01):
            raise InvalidArgument(f"timestep_s must be in (0, 0.01] s, got {timestep_s!r}")
        self.robot = robot if robot is not None else default_robot()
        n = self.robot.n_dof
        q_start = self.robot.park_q if q0 is None else np.asarray(q0, dtype=np.float64).reshape(-1)
        if q_start.shape != (n,) or not np.all(np.isfinite(q_start)):
            raise InvalidArgument(f"q0 must be {n} finite joint angles, got {q0!r}")
        self.scene = scene
        self.timestep_s = float(timestep_s)
        self.time_s = 0.0
        self.appearance = appearance or Appearance()
        self.camera = camera or TopCamera()
        if gui:
            require_display()  # pybullet would end the process without a display
        self._cid = cid = p.connect(p.GUI if gui else p.DIRECT)
        self._closed = False
        self._finalizer = weakref.finalize(self, _disconnect, cid)
        p.resetSimulation(physicsClientId=cid)
        p.setGravity(0.0, 0.0, -GRAVITY_MPS2, physicsClientId=cid)
        p.setTimeStep(self.timestep_s, physicsClientId=cid)
        # Cone friction (pybullet's default, made explicit): the pyramid model lets diagonal
        # sliding reach sqrt(2) mu N.
        p.setPhysicsEngineParameter(
            deterministicOverlappingPairs=1, enableConeFriction=1, physicsClientId=cid
        )
        self.friction = friction_coefficients(
            scene.friction.sponge_surface, scene.friction.plate_table
        )
        self._maps = maps = build_dirt_maps(scene)
        clean = clean_images(maps, self.appearance)
        self._textures = Textures(cid, clean)
        try:
            self._build(maps, clean, q_start)
        except BaseException:  # an error or a stop half way: no pybullet client, no temp folder left
            self.close()
            raise

    def _build(self, maps: dict[str, DirtMap], clean: dict[str, np.ndarray], q_start: np.ndarray) -> None:
        """Load the bodies and set up the arm, the sponge's load and wear, the renderer."""
        cid, scene, fr, tex = self._cid, self.scene, self.friction, self._textures
        side_rgb = [float(v) for v in clean[TABLE][0, 0]]
        shapes = {name: m.shape for name, m in maps.items()}
        b = build_bodies(cid, scene, self.appearance, fr, shapes, side_rgb, tex.folder, self.robot)
        self.robot_id, self.table_id, self.plate_ids = b.robot.body_id, b.table_id, b.plate_ids
        self.robot_body = b.robot
        self.basin_ids, self.floor_id = b.basin_ids, b.floor_id
        self.effort_limits_nm = b.robot.effort_limits_nm
        self.joint_damping_nms = b.robot.joint_damping_nms
        tex.set_tiles(b.tiles)
        self._arm = Arm(cid, b.robot)
        self._load = SpongeLoad(maps, scene.sponge.capacity, scene.basins)
        self._wear = SpongeWear(
            cid, scene, table_id=self.table_id, plate_ids=self.plate_ids,
            basin_ids=self.basin_ids, maps=maps, timestep_s=self.timestep_s,
            sponge_link=b.robot.sponge_link,
        )
        self._renderer = Renderer(
            cid, tex, maps, table_id=self.table_id, top_ids=b.top_ids, floor_id=self.floor_id
        )
        self._step_hooks: tuple[StepHook, ...] = ()
        self.reset_arm(q_start)
        tex.update(maps, self.appearance)

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        """Disconnect from pybullet and delete the temporary texture folder (idempotent)."""
        if not self._closed:
            self._closed = True
            self._finalizer()
            self._textures.close()

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def client_id(self) -> int:
        """The pybullet physics client id (for tests and tools)."""
        return self._cid

    # ------------------------------------------------------------------ arm and stepping
    def reset_arm(self, q: np.ndarray) -> None:
        """Teleport the arm to joint positions ``q`` (n_dof,) [rad] with zero velocity.

        Raises:
            InvalidArgument: Wrong shape or non-finite values.
        """
        qa = np.asarray(q, dtype=np.float64).reshape(-1)
        n = self.robot.n_dof
        if qa.shape != (n,) or not np.all(np.isfinite(qa)):
            raise InvalidArgument(f"reset_arm: q must be {n} finite joint angles, got {q!r}")
        self._arm.reset(qa.tolist())

    def robot_state(self) -> RobotState:
        """Joint state, dynamics and tool-frame kinematics of the arm now.

        Computed once per step (and after :meth:`reset_arm`); repeated calls in between return
        the same object, whose arrays are read-only.
        """
        return self._arm.state()

    def step(self, tau: np.ndarray) -> SpongeContact:
        """Apply joint torques for one time step and wear the dirt under the sponge.

        Args:
            tau: Joint torques (n_dof,) [N m], clipped to :attr:`effort_limits_nm`.

        Returns:
            The sponge's contact during this step.

        Raises:
            InvalidArgument: Wrong shape or non-finite torques.
        """
        arm = self._arm
        arm.command_torques(tau)
        p.stepSimulation(physicsClientId=self._cid)
        arm.invalidate()
        self.time_s += self.timestep_s
        contact = self._wear.step(arm, self._load)
        if self._load.has_basins:
            self._load.check_rinse(arm.tip_state()[0][4], self.time_s)
        if self._step_hooks:
            for fn in self._step_hooks:
                fn(self)
        return contact

    def add_step_hook(self, fn: StepHook) -> None:
        """Call ``fn(world)`` after every step from now on (in the order added).

        Raises:
            InvalidArgument: ``fn`` is not callable or already registered.
        """
        if not callable(fn):
            raise InvalidArgument(f"add_step_hook: {fn!r} is not callable")
        if fn in self._step_hooks:
            raise InvalidArgument(f"add_step_hook: {fn!r} is already registered")
        self._step_hooks = (*self._step_hooks, fn)

    def remove_step_hook(self, fn: StepHook) -> None:
        """Stop calling ``fn`` after steps.

        Raises:
            InvalidArgument: ``fn`` is not registered.
        """
        if fn not in self._step_hooks:
            raise InvalidArgument(f"remove_step_hook: {fn!r} is not registered")
        self._step_hooks = tuple(h for h in self._step_hooks if h != fn)

    # ------------------------------------------------------------------ contacts
    @property
    def stiction_speed_mps(self) -> float:
        """Sliding below this speed wears no dirt [m/s] (see :mod:`tamp_wipe.sim.contact`)."""
        return self._wear.stiction_speed_mps

    @stiction_speed_mps.setter
    def stiction_speed_mps(self, speed_mps: float) -> None:
        self._wear.stiction_speed_mps = speed_mps

    def arm_collisions(self) -> list[tuple[str, str]]:
        """(arm link, body) pairs of arm links other than the sponge touching table, plates or basins.

        Returns:
            Sorted unique pairs from the current contact points (last step or reset).
        """
        return self._wear.arm_collisions(self._arm)

    def plate_positions(self) -> dict[str, np.ndarray]:
        """Plate name -> current centre (3,) [m]."""
        return positions_m(self._cid, self.plate_ids)

    def plate_yaw_rad(self) -> dict[str, float]:
        """Plate name -> current rotation about the world z axis [rad]."""
        return yaws_rad(self._cid, self.plate_ids)

    # ------------------------------------------------------------------ sponge load
    @property
    def sponge_load(self) -> float:
        """Dirt the sponge holds [thickness units x m^2] (what it removed since last rinsed).

        Assigning sets it (for tests and tools): the sponge then holds that much, and
        removal adds to it (see :mod:`tamp_wipe.sim.sponge_load`).

        Raises:
            InvalidArgument: On assignment of a negative or non-finite load.
        """
        return self._load.load

    @sponge_load.setter
    def sponge_load(self, load: float) -> None:
        self._load.set_load(load)

    @property
    def sponge_capacity(self) -> float:
        """The scene sponge's capacity [thickness units x m^2] (inf: never fills)."""
        return self._load.capacity

    @property
    def sponge_efficiency(self) -> float:
        """Fraction of Preston's removal the sponge achieves now (core.physics.sponge_efficiency)."""
        return self._load.efficiency

    @property
    def rinse_events(self) -> tuple[RinseEvent, ...]:
        """Every entry of the sponge into a basin, in order."""
        return self._load.events

    @property
    def rinse_count(self) -> int:
        """How many times the sponge entered a basin's water."""
        return len(self._load.events)

    @property
    def rinse_margin_m(self) -> float:
        """See :data:`~tamp_wipe.sim.layout.RINSE_MARGIN_M` [m]."""
        return self._load.rinse_margin_m

    @rinse_margin_m.setter
    def rinse_margin_m(self, margin_m: float) -> None:
        self._load.rinse_margin_m = margin_m

    def sponge_in_basin(self) -> str | None:
        """The basin whose water the tool frame is in now (below the rim, inside the walls)."""
        return self._load.basin_at(self._arm.tip_state()[0][4])

    # ------------------------------------------------------------------ dirt
    @property
    def dirt_maps(self) -> dict[str, DirtMap]:
        """Surface name -> its dirt map (live objects; do not modify)."""
        return dict(self._maps)

    def dirt_removed_pct(self) -> dict[str, float]:
        """Per dirt patch: 100 * (1 - remaining / initial) of that patch's cells."""
        out: dict[str, float] = {}
        for m in self._maps.values():
            out.update(m.removed_pct())
        return {d.name: out[d.name] for d in self.scene.dirt}

    def dirt_clean(self) -> dict[str, bool]:
        """Per dirt patch: whether every one of its cells is below the clean threshold."""
        return {d.name: self._maps[d.surface].patch_is_clean(d.name) for d in self.scene.dirt}

    def total_dirt_removed_pct(self) -> float:
        """100 * (1 - remaining / initial) with sums over all maps (100 without dirt)."""
        return total_removed_pct(self._maps)

    # ------------------------------------------------------------------ rendering
    @property
    def texture_uploads(self) -> int:
        """Renders that re-uploaded a changed map (one count per map)."""
        return self._textures.uploads

    @property
    def texture_loads(self) -> int:
        """Texture images loaded into pybullet (each stays until close)."""
        return self._textures.loads

    def render_top(self, width: int = 640, height: int = 480) -> CameraImage:
        """Render the top-down camera (TinyRenderer), dirt textures brought up to date.

        Args:
            width: Image width [px].
            height: Image height [px].

        Returns:
            The frame.

        Raises:
            InvalidArgument: Non-positive size.
        """
        return self.render(self.top_camera_matrices(width, height), width, height)

    def top_camera_matrices(self, width: int, height: int) -> CameraMatrices:
        """View and projection of the top-down camera (:attr:`camera`) for this image size.

        Raises:
            InvalidArgument: Non-positive size.
        """
        return top_camera(self.scene.table, width, height, self.camera)

    def render(self, camera: CameraMatrices, width: int, height: int) -> CameraImage:
        """Render any camera (TinyRenderer) with colour, metric depth and segmentation.

        Args:
            camera: View and projection, e.g. from :func:`~tamp_wipe.sim.camera.top_camera`
                or :func:`~tamp_wipe.sim.camera.perspective_camera`, built for this size.
            width: Image width [px].
            height: Image height [px].

        Returns:
            The frame (dirt textures are brought up to date first; the table top's tiles
            are reported as the table).

        Raises:
            InvalidArgument: Non-positive size.
        """
        return self._renderer.render(camera, width, height, self.appearance)

    def render_rgb(
        self,
        camera: CameraMatrices,
        width: int,
        height: int,
        *,
        backdrop: np.ndarray | None = None,
    ) -> np.ndarray:
        """Colour image only (H, W, 3) uint8 of any camera; cheaper than :meth:`render`.

        Args:
            camera: View and projection built for this size.
            width: Image width [px].
            height: Image height [px].
            backdrop: Image (H, W, 3) uint8 shown wherever nothing is drawn; passing one
                also hides the floor (TinyRenderer shades every floor pixel, the most
                expensive part of a wide view).

        Raises:
            InvalidArgument: Non-positive size or a backdrop of the wrong shape.
        """
        return self._renderer.render_rgb(camera, width, height, self.appearance, backdrop)


def _disconnect(cid: int) -> None:
    """Disconnect a pybullet client (finalizer; never raises)."""
    try:
        p.disconnect(physicsClientId=cid)
    except Exception:  # already disconnected (e.g. GUI window closed)
        pass
