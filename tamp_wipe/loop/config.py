"""How ``solve`` runs: the loop's settings, one frozen tree passed explicitly to every stage.

:class:`SolveConfig` is the whole tree: the loop's own settings at the top, and one nested
frozen dataclass per stage, each defined beside the code it tunes (the controller's gains
in :mod:`tamp_wipe.control.gains`, IK in :mod:`tamp_wipe.motion.ik`, ...). Its defaults are
``tamp-wipe solve``'s. ``--config settings.toml`` reads the same tree
(:mod:`tamp_wipe.loop.settings`): a TOML table per nested dataclass, e.g. ``[control]``
``force_integral_per_s = 30.0`` is ``SolveConfig().control.force_integral_per_s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from tamp_wipe.control.gains import ControllerGains
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.loop.skill_settings import SkillsConfig
from tamp_wipe.motion.collision import CollisionConfig
from tamp_wipe.motion.ik import IKConfig
from tamp_wipe.motion.planner import PlannerConfig
from tamp_wipe.motion.timing import TimingConfig
from tamp_wipe.perception.config import DetectorConfig
from tamp_wipe.robots import RobotConfig
from tamp_wipe.sim.camera import TopCamera
from tamp_wipe.sim.sensor import DEFAULT_PRESET, PRESETS, SensorModel, sensor_preset
from tamp_wipe.skills.guard import ForceGuard
from tamp_wipe.task.planner import TaskPlannerConfig
from tamp_wipe.wipepath import FORMULATIONS, WipePathConfig

OBSERVERS = ("camera", "oracle")
"""How the loop sees the dirt each round: the top camera and the detector, or the problem's own dirt."""

DEFAULT_ROUNDS = 5
"""Most observe-plan-wipe rounds by default (``tamp-wipe solve``'s; ``--oracle`` alone makes it 1)."""


@dataclass(frozen=True, slots=True)
class MotionConfig:
    """Free-space motion: planning, collision checking, time parameterisation.

    Attributes:
        planner: OMPL planner settings (its ``seed`` is the loop's :attr:`SolveConfig.seed`).
        collision: What the validity check demands (clearance, floor, self-collision).
        timing: Time parameterisation of the planned paths (also the park move before a
            camera observation).
    """

    planner: PlannerConfig = field(default_factory=PlannerConfig)
    collision: CollisionConfig = field(default_factory=CollisionConfig)
    timing: TimingConfig = field(default_factory=TimingConfig)


@dataclass(frozen=True, slots=True)
class CameraConfig:
    """The top-down camera the camera observer renders each round.

    Attributes:
        width_px: Image width [px].
        height_px: Image height [px].
        placement: Where the camera hangs and its clipping planes.
        noise: Sensor model preset the rendered frames pass through (a key of
            :data:`tamp_wipe.sim.sensor.PRESETS`; ``ideal`` = the renderer's exact frames).
        noise_seed: Seed of the sensor noise; frame ``k`` of a run (round ``k`` of a solve)
            draws from :func:`tamp_wipe.sim.sensor.frame_rng` ``(noise_seed, k)``.
    """

    width_px: int = 640
    height_px: int = 480
    placement: TopCamera = field(default_factory=TopCamera)
    noise: str = DEFAULT_PRESET
    noise_seed: int = 0

    def __post_init__(self) -> None:
        """Check the image size, the noise preset and its seed."""
        for name in ("width_px", "height_px"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not 16 <= v <= 4096:
                raise InvalidArgument(f"camera.{name} must be an integer in [16, 4096], got {v!r}")
        if self.noise not in PRESETS:
            known = ", ".join(PRESETS)
            raise InvalidArgument(f"camera.noise: unknown preset {self.noise!r} (known: {known})")
        s = self.noise_seed
        if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < 2**32:
            raise InvalidArgument(f"camera.noise_seed must be an integer in [0, 2^32 - 1], got {s!r}")

    @property
    def sensor(self) -> SensorModel:
        """The sensor model of :attr:`noise`."""
        return sensor_preset(self.noise)


@dataclass(frozen=True, slots=True)
class SolveConfig:
    """How ``solve`` runs; the defaults are ``tamp-wipe solve``'s.

    Attributes:
        formulation: Wipe-path formulation (default ``ordered``; see
            :data:`tamp_wipe.wipepath.FORMULATIONS`).
        observer: How the dirt is seen each round: ``"camera"`` (render the top camera,
            detect the dirt in its pixels) or ``"oracle"`` (the problem's own dirt).
        rounds: Most observe-plan-wipe rounds.
        seed: Seed of every randomised part (motion planner, wipe-path restarts).
        gui: Open pybullet's GUI (needs a display).
        plan_motion: Plan free-space moves with OMPL (else straight Cartesian moves).
        max_backtracks: Refinement backtracking budget per plan.
        max_replans: Most symbolic re-plans after dropping unreachable dirt.
        wipe_speed_mps: Top sliding speed of the sponge in contact [m/s] (Preston removal
            per pass does not depend on it; force tracking does); the wipe skill slows down
            where the path bends or the sponge turns.
        plate_wipe_speed_mps: Top sliding speed on a loose plate, if lower [m/s]: its
            setpoint is a few newtons and twice that trips the force guard (e2e seed 91
            trial 47 at 0.25 m/s: 8.3 N against a 3.6 N setpoint near the reach's inner
            limit).
        guard_replans: Most extra rounds granted after a tripped force guard: the loop
            plans again from where the arm backed off, beyond ``rounds``.
        wipe_path: Wipe-path settings (eps, waypoints, exact-order and LKH budgets, the
            coverage formulation's strokes).
        force_guard: The force guard of every contact skill (limit, window, lift).
        control: Gains of the one torque controller (``control.force_proportional`` is the
            force loop's kp, ``control.force_integral_per_s`` its ki, ...).
        ik: IK tolerances and IPOPT budget.
        motion: OMPL planner, collision checking, time parameterisation.
        task_planner: The task planner: engine (Fast Downward by default), its choices, time limit.
        perception: The dirt and plate detector's thresholds and priors.
        camera: Image size and placement of the top camera.
        skills: The skills' motion and settling settings (descend, wipe, ascend, move_to,
            follow_joint_path).
        robot: The arm (``[robot] name``, ``--robot``; default ``iiwa14``).
    """

    formulation: str = "ordered"
    observer: str = "camera"
    rounds: int = DEFAULT_ROUNDS
    seed: int = 0
    gui: bool = False
    plan_motion: bool = True
    max_backtracks: int = 20
    max_replans: int = 10
    wipe_speed_mps: float = 0.25
    plate_wipe_speed_mps: float = 0.1
    guard_replans: int = 2
    wipe_path: WipePathConfig = field(default_factory=WipePathConfig)
    force_guard: ForceGuard = field(default_factory=ForceGuard)
    control: ControllerGains = field(default_factory=ControllerGains)
    ik: IKConfig = field(default_factory=IKConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)
    task_planner: TaskPlannerConfig = field(default_factory=TaskPlannerConfig)
    perception: DetectorConfig = field(default_factory=DetectorConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    skills: SkillsConfig = field(default_factory=SkillsConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)

    def __post_init__(self) -> None:
        """Check the loop's own settings (the nested ones check themselves)."""
        if self.formulation not in FORMULATIONS:
            raise InvalidArgument(
                f"formulation: unknown {self.formulation!r} (available: {', '.join(FORMULATIONS)})"
            )
        if self.observer not in OBSERVERS:
            raise InvalidArgument(f"observer: must be one of {', '.join(OBSERVERS)}, got {self.observer!r}")
        for name, low in (("rounds", 1), ("max_backtracks", 0), ("max_replans", 0), ("guard_replans", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise InvalidArgument(f"{name} must be an integer >= {low}, got {v!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not 0 <= self.seed < 2**32:
            raise InvalidArgument(f"seed must be an integer in [0, 2^32 - 1], got {self.seed!r}")
        for name in ("wipe_speed_mps", "plate_wipe_speed_mps"):
            v = getattr(self, name)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            if not (ok and 0.0 < v <= 0.5):
                raise InvalidArgument(f"{name} must be in (0, 0.5] m/s, got {v!r}")
