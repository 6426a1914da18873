"""The public Python API: what ``tamp-wipe`` does, as functions (docs/API.md shows them at work).

- :func:`load_problem`: a problem file, a shipped example (``wipe:fig3_five_dirt``), a
  :class:`~tamp_wipe.core.scene.Scene` (e.g. from :func:`random_scene`), a
  ``unified_planning.model.Problem`` or an already loaded problem, as a
  :class:`~tamp_wipe.task.LoadedProblem`;
- :func:`solve`: the whole loop in simulation, :class:`SolveReport` back (``tamp-wipe solve``);
- :func:`plan`: the symbolic plan and its refinement, no simulation, :class:`PlanReport`
  back (``tamp-wipe plan``);
- :func:`wipe_path`: the wipe path over one surface's dirt (``tamp-wipe paths``);
- :func:`render` and :func:`detect`: the top camera's image and the dirt found in it
  (``tamp-wipe render``, ``tamp-wipe detect``);
- :func:`random_scene`: a random scene of the paper's distribution (``tamp-wipe scene random``).

Every setting is in one :class:`SolveConfig` (defaults: the CLI's), nested per stage
(``config.control``, ``config.ik``, ``config.motion.planner``, ``config.perception``, ...);
:func:`load_settings` reads it from a TOML file as ``--config`` does. Errors are
:class:`~tamp_wipe.core.errors.TampWipeError` subclasses with a one-line message.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeAlias, Union

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.scene import TABLE, Scene
from tamp_wipe.core.state import CameraImage
from tamp_wipe.loop.config import CameraConfig, SolveConfig
from tamp_wipe.loop.report import SCHEMA_VERSION, SolveReport
from tamp_wipe.loop.settings import Settings, load_settings, settings_toml
from tamp_wipe.perception.config import DetectorConfig
from tamp_wipe.perception.detect import CameraImageLike, DetectionResult
from tamp_wipe.task.problem_io import LoadedProblem, parse_problem, problem_to_pddl
from tamp_wipe.task.random_scene import RandomSceneConfig
from tamp_wipe.task.up_bridge import check_planner, is_up_problem, load_up_problem
from tamp_wipe.wipepath.config import WipePathConfig
from tamp_wipe.wipepath.result import WipePath

if TYPE_CHECKING:
    from unified_planning.model import Problem as UPProblem

__all__ = [
    "SCHEMA_VERSION",
    "CameraConfig",
    "PlanReport",
    "ProblemLike",
    "Settings",
    "SolveConfig",
    "SolveReport",
    "detect",
    "load_problem",
    "load_settings",
    "plan",
    "random_scene",
    "render",
    "settings_toml",
    "solve",
    "wipe_path",
]

ProblemLike: TypeAlias = Union[LoadedProblem, Scene, Path, str, "UPProblem"]
"""What the functions take as a problem: a loaded one, a scene, a PDDL file, ``DOMAIN:NAME``,
or a ``unified_planning.model.Problem``."""


def load_problem(problem: ProblemLike, domain: Path | str | None = None) -> LoadedProblem:
    """Read a problem.

    Args:
        problem: A PDDL problem file; a shipped example as ``DOMAIN:NAME``
            (``wipe:fig3_five_dirt``); a :class:`Scene` (written as a problem of the
            ``wipe`` domain that asks to clean all its dirt, named ``scene``); a
            ``unified_planning.model.Problem`` (its domain its own: fluents, actions; the
            geometry its real fluents' initial values, as in a file; see
            :func:`tamp_wipe.task.up_bridge.load_up_problem`); or a :class:`LoadedProblem`,
            returned as it is.
        domain: The PDDL domain file (default: the shipped domain the problem names; not
            with a unified-planning problem).

    Returns:
        The problem: its scene (the simulated truth), goal and symbols.

    Raises:
        InvalidArgument: A ``DOMAIN:NAME`` that names no shipped problem; ``domain`` with a
            unified-planning problem.
        InvalidProblem: Unreadable or malformed PDDL (``file:line:column: ...``).
        InvalidScene: Geometry that cannot be.
    """
    if isinstance(problem, LoadedProblem):
        return problem
    if isinstance(problem, Scene):
        return parse_problem(problem_to_pddl(problem, "scene"), Path("<scene>.pddl"), domain)
    if is_up_problem(problem):
        if domain is not None:
            raise InvalidArgument("a unified-planning problem brings its own domain; pass no domain file")
        return load_up_problem(problem)
    if not isinstance(problem, (str, Path)):
        raise InvalidArgument(f"a problem is a file, DOMAIN:NAME, a Scene, a LoadedProblem or a "
                              f"unified_planning Problem, got {type(problem).__name__}")
    from tamp_wipe.examples import resolve
    from tamp_wipe.task.problem_io import load_problem as read

    return read(resolve(problem), domain)  # the CLI's resolver of DOMAIN:NAME


def solve(
    problem: ProblemLike,
    config: SolveConfig | None = None,
    *,
    record: Path | str | None = None,
    progress: Callable[[str], None] | None = None,
) -> SolveReport:
    """Observe, plan, refine and execute in simulation until clean (``tamp-wipe solve``).

    Args:
        problem: See :func:`load_problem`.
        config: Every setting (default :class:`SolveConfig()`: the CLI's, the camera
            observer and 5 rounds).
        record: Write a video of the run here (``.gif`` or ``.mp4``).
        progress: Called with a short line as the loop advances.

    Returns:
        The report (``report.to_json()`` is ``tamp-wipe solve --json``'s object).

    Raises:
        TampWipeError: Bad input (problem, settings; a planner not installed), or no plan
            for the problem as given.
        RefinementFailed: No grounding of a plan, and no dirt to blame (``tamp-wipe``: exit 1).
    """
    from tamp_wipe.loop.run import run_solve

    cfg = config if config is not None else SolveConfig()
    check_planner(cfg.task_planner.planner)
    loaded = load_problem(problem)
    out = run_solve(loaded, cfg, progress=progress, record=None if record is None else Path(record))
    return SolveReport.from_json(out)


@dataclass(frozen=True)
class PlanReport:
    """The symbolic plan of a problem and its refinement (``tamp-wipe plan --json``'s keys).

    Attributes:
        problem: The problem's name.
        plan: The task planner's actions (``("wipe", "d1", "table")``).
        cost_mm: The plan's cost [mm of sponge travel].
        task_planner: The engine (``fast-downward-opt``, ...), None without a plan.
        refinements: Per refined action: ``action``, ``summary``, ``end_q`` [rad].
        unreachable: Dirt no grounding reaches: ``dirt``, ``reason``, ``message``.
        left: Dirt of the problem no plan wipes, and why: ``dirt``, ``reason``, ``message``.
        partially_covered: Dirt in reach only in part: ``dirt``, ``covered_pct``, ``uncovered_pct``.
        timing_s: Wall time of ``task_planning``, ``ik``, ``motion_planning``, ``wipe_path`` [s].
        contact_segments: Per pressed stretch: ``surface``, ``dirt``, ``force_setpoint_n``,
            ``strokes`` (``[start_xy, end_xy, contact]``), ``wipe_path_length_m``,
            ``covered_pct``; None when nothing was refined.
        refined: The refined plan itself (groundings, context); not in the JSON.
    """

    problem: str
    plan: tuple[tuple[str, ...], ...]
    cost_mm: int
    task_planner: str | None
    refinements: tuple[Mapping[str, Any], ...]
    unreachable: tuple[Mapping[str, Any], ...]
    left: tuple[Mapping[str, Any], ...]
    partially_covered: tuple[Mapping[str, Any], ...]
    timing_s: Mapping[str, float]
    contact_segments: tuple[Mapping[str, Any], ...] | None
    refined: Any = field(default=None, repr=False, compare=False)

    @property
    def complete(self) -> bool:
        """Every goal dirt is planned for whole (nothing unreachable or partly covered)."""
        return not self.unreachable and not self.partially_covered

    def to_json(self) -> dict[str, Any]:
        """``tamp-wipe plan --json``'s object."""
        out: dict[str, Any] = {
            "problem": self.problem,
            "plan": [list(a) for a in self.plan],
            "cost_mm": self.cost_mm,
            "task_planner": self.task_planner,
            "refinements": [dict(r) for r in self.refinements],
            "unreachable": [dict(u) for u in self.unreachable],
            "left": [dict(x) for x in self.left],
            "partially_covered": [dict(p) for p in self.partially_covered],
            "timing_s": dict(self.timing_s),
        }
        if self.contact_segments is not None:
            out["contact_segments"] = [dict(s) for s in self.contact_segments]
        return out


def plan(problem: ProblemLike, config: SolveConfig | None = None) -> PlanReport:
    """Plan symbolically and ground every action (IK, motion, wipe paths); no simulation.

    The arm starts parked (the robot's ``park_q``); the dirt is the goal's.

    Args:
        problem: See :func:`load_problem`.
        config: Settings (the planning, IK, motion and wipe-path ones are used).

    Raises:
        TaskPlanFailed: No symbolic plan.
        RefinementFailed: No grounding of the plan, and no dirt to blame (``tamp-wipe``: exit 1).
        TampWipeError: Bad input (a planner not installed, ...).
    """
    from tamp_wipe.loop.solve import refine
    from tamp_wipe.operators.contact_plan import plan_contact
    from tamp_wipe.operators.segments import plan_segments

    cfg = config if config is not None else SolveConfig()
    check_planner(cfg.task_planner.planner)
    loaded = load_problem(problem)
    rp = refine(loaded, loaded.goal_scene, np.array(cfg.robot.description.park_q), cfg)
    segments = None
    if rp.context is not None:
        segments = []
        for seg in plan_segments(rp.context):
            cp = plan_contact(rp.context, seg)  # cached by the refinement
            segments.append({
                "surface": seg.surface,
                "dirt": list(seg.dirt),
                "force_setpoint_n": cp.window.setpoint_n,
                "strokes": [[s.start_xy.tolist(), s.end_xy.tolist(), s.contact] for s in cp.strokes],
                "wipe_path_length_m": cp.wipe_path.length_m,
                "covered_pct": {d.name: 100.0 * v for d, v in zip(cp.dirt, cp.covered, strict=True)},
            })
    tp = rp.task_plan
    return PlanReport(
        problem=loaded.name,
        plan=tuple(tuple(a) for a in (tp.actions if tp else ())),
        cost_mm=tp.cost if tp else 0,
        task_planner=tp.planner if tp else None,
        refinements=tuple(
            {"action": list(r.action), "summary": r.summary,
             "end_q": None if r.end_q is None else np.round(r.end_q, 4).tolist()}
            for r in rp.refinements
        ),
        unreachable=tuple(
            {"dirt": k, "reason": f.reason, "message": f.message} for k, f in rp.unreachable.items()
        ),
        left=tuple(item._asdict() for item in loaded.left),
        partially_covered=tuple(
            {"dirt": k, "covered_pct": 100.0 * v, "uncovered_pct": 100.0 * (1.0 - v)}
            for k, v in rp.partially_covered.items()
        ),
        timing_s={"task_planning": rp.task_planning_s, **(rp.context.timing_s if rp.context else {})},
        contact_segments=None if segments is None else tuple(segments),
        refined=rp,
    )


def _scene_of(problem: ProblemLike | Scene) -> Scene:
    return problem if isinstance(problem, Scene) else load_problem(problem).scene


def wipe_path(
    scene: Scene | ProblemLike,
    surface: str = TABLE,
    formulation: str = "ordered",
    *,
    config: WipePathConfig | None = None,
    start_xy: tuple[float, float] | None = None,
    end_xy: tuple[float, float] | None = None,
    seed: int = 0,
) -> WipePath:
    """The wipe path over the dirt centres of one surface (``tamp-wipe paths``).

    Args:
        scene: The scene (or a problem, see :func:`load_problem`).
        surface: ``table`` or a plate's name.
        formulation: One of :data:`tamp_wipe.wipepath.FORMULATIONS`.
        config: Wipe-path settings; its surface bounds become the table top's.
        start_xy: Path start [m] (default: the scene's wipe start).
        end_xy: Path end [m] (default: the scene's wipe end).
        seed: Seed of the randomised formulations.

    Returns:
        The path (``to_json()`` is ``tamp-wipe paths --json``'s core).

    Raises:
        InvalidArgument: Unknown surface, or no dirt on it.
    """
    from tamp_wipe.wipepath import plan_wipe_path

    sc = _scene_of(scene)
    if surface not in sc.surfaces:
        raise InvalidArgument(f"unknown surface {surface!r} (surfaces: {', '.join(sc.surfaces)})")
    dirt = sc.dirt_on(surface)
    if not dirt:
        raise InvalidArgument(f"no dirt on surface {surface!r}: nothing to wipe")
    table = sc.table
    (x0, y0), (sx, sy) = table.center_m[:2], table.size_m[:2]
    bounds = ((x0 - 0.5 * sx, x0 + 0.5 * sx), (y0 - 0.5 * sy, y0 + 0.5 * sy))
    cfg = replace(config if config is not None else WipePathConfig(), surface_bounds_m=bounds)
    return plan_wipe_path(
        formulation,
        np.array([(d.x_m, d.y_m) for d in dirt]),
        start_xy if start_xy is not None else sc.wipe_start_xy,
        end_xy if end_xy is not None else sc.wipe_end_xy,
        config=cfg,
        dirt_radii_m=np.array([d.radius_m for d in dirt]),
        sponge_size_m=sc.sponge.size_m[:2],
        seed=seed,
    )


def render(problem: ProblemLike | Scene, camera: CameraConfig | None = None) -> CameraImage:
    """The top camera's RGB-D image of a problem's scene, the arm parked out of view.

    The frame is what the camera delivers: the renderer's, passed through the sensor model
    ``camera.noise`` (frame 0 of ``camera.noise_seed``; ``ideal`` leaves it exact).

    Args:
        problem: The problem or scene (see :func:`load_problem`).
        camera: Image size, placement and sensor noise (default ``SolveConfig().camera``).
    """
    from tamp_wipe.sim.sensor import apply_sensor, frame_rng
    from tamp_wipe.sim.world import World

    cam = camera if camera is not None else CameraConfig()
    with World(_scene_of(problem), camera=cam.placement) as world:  # the arm parked
        image = world.render_top(cam.width_px, cam.height_px)
    return apply_sensor(image, cam.sensor, frame_rng(cam.noise_seed, 0))


def detect(
    image: CameraImageLike,
    *,
    plate_hints: Mapping[str, tuple[float, float]] | None = None,
    config: DetectorConfig | None = None,
) -> DetectionResult:
    """Find the dirt and plates in a top-down RGB-D image (pixels in, blobs out).

    Args:
        image: The image, its depth and camera matrices (e.g. :func:`render`'s).
        plate_hints: Plate name -> nominal centre (x, y) [m], only to name the plates found.
        config: Detector settings (default ``SolveConfig().perception``).

    Returns:
        The blobs (``result.blobs``: surface, centre, area, outline, thickness), surfaces, timing.
    """
    from tamp_wipe.perception import detect_dirt

    return detect_dirt(image, plate_hints=plate_hints, config=config)


def random_scene(
    n_dirt: int,
    n_plates: int = 0,
    *,
    seed: int = 0,
    config: RandomSceneConfig | None = None,
) -> Scene:
    """A random scene of the reference paper's distribution (``tamp-wipe scene random``).

    Args:
        n_dirt: Dirt patches on the table.
        n_plates: Plates (each with ``config.dirt_per_plate`` dirt).
        seed: Seed; the same seed gives the same scene.
        config: The distribution (default: the paper's).

    Returns:
        The scene; :func:`solve` and :func:`plan` take it as a problem.
    """
    from tamp_wipe.task.random_scene import random_scene as sample

    return sample(n_dirt, n_plates, seed=seed, config=config)
