"""The report of one solve, typed: :class:`SolveReport` and its parts, and its JSON.

:func:`tamp_wipe.loop.run.run_solve` measures the run and returns the report's JSON object;
:meth:`SolveReport.from_json` types it and :meth:`SolveReport.to_json` gives back exactly
that object (the keys of ``tamp-wipe solve --json``, in its order, NaN and infinity as
null), plus ``schema_version``. Keys are only ever added; a removal or change of meaning
raises :data:`SCHEMA_VERSION`.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Union

from tamp_wipe.core.errors import InvalidArgument

SCHEMA_VERSION = 1
"""Version of the report's JSON layout (``schema_version`` in it)."""


@dataclass(frozen=True)
class DirtOutcome:
    """What became of one dirt patch of the problem (the simulator's dirt map).

    Attributes:
        name: The patch's name in the problem.
        surface: The surface it lies on.
        removed_pct: Share of its dirt removed [%].
        clean: Every cell of it below the clean threshold.
    """

    name: str
    surface: str
    removed_pct: float
    clean: bool


@dataclass(frozen=True)
class StageTiming:
    """Wall time per stage of the run [s].

    Attributes:
        task_planning: Fast Downward, every round.
        motion_planning: OMPL calls during refinement.
        ik: IK calls during refinement.
        wipe_path: Wipe-path planning during refinement.
        perception: Rendering and detection (the camera observer).
        simulation: Executing the plans in simulation.
        total: The whole run.
    """

    task_planning: float
    motion_planning: float
    ik: float
    wipe_path: float
    perception: float
    simulation: float
    total: float


@dataclass(frozen=True)
class PathLengths:
    """Distance the sponge travelled [m].

    Attributes:
        contact_length_m: Pressed on a surface [m].
        free_length_m: In free space [m].
    """

    contact_length_m: float
    free_length_m: float


@dataclass(frozen=True)
class SurfaceForce:
    """Force tracking while pressed on one surface.

    Attributes:
        setpoint_n: The force setpoint [N].
        rms_error_n: RMS of measured minus setpoint force [N].
        rms_error_pct: The same relative to the setpoint [%].
        rms_error_10ms_n: RMS error of the 10 ms moving mean [N].
        max_n: Largest single physics step's force [N].
        max_10ms_n: Largest 10 ms moving mean (what the force guard watches) [N].
    """

    setpoint_n: float
    rms_error_n: float
    rms_error_pct: float
    rms_error_10ms_n: float
    max_n: float
    max_10ms_n: float


@dataclass(frozen=True)
class ForceSummary:
    """Contact force over the whole run (NaN, null in JSON, where nothing was pressed).

    Attributes:
        setpoint_n: Per surface with dirt, the force setpoint [N].
        window_max_n: Per surface with dirt, the force window's upper end (infinite, null
            in JSON, on the table: nothing slides) [N].
        per_surface: Per pressed surface, its force tracking.
        rms_error_n: RMS force error over every contact skill [N].
        rms_error_pct: The same relative to the setpoints [%].
        max_n: Largest single physics step's force [N].
        max_10ms_n: Largest 10 ms moving mean over every step of the skills [N].
        contact_loss_s: Time the sponge lost contact while it should press [s].
    """

    setpoint_n: Mapping[str, float]
    window_max_n: Mapping[str, float]
    per_surface: Mapping[str, SurfaceForce]
    rms_error_n: float
    rms_error_pct: float
    max_n: float
    max_10ms_n: float
    contact_loss_s: float


@dataclass(frozen=True)
class GuardEvent:
    """One tripped force guard.

    Attributes:
        action_index: Index of the action in its round's plan.
        action: The action (``["wipe", "d1", "table"]``).
        skill: The skill that backed off.
        surface: The surface pressed on.
        time_s: Simulated time of the trip [s].
        position_m: Tool position at the trip (3,) [m].
        force_10ms_n: The 10 ms mean force that tripped it [N].
        limit_n: The limit [N].
        setpoint_n: The skill's setpoint [N].
    """

    action_index: int
    action: tuple[str, ...]
    skill: str | None
    surface: str | None
    time_s: float | None
    position_m: tuple[float, ...] | None
    force_10ms_n: float | None
    limit_n: float | None
    setpoint_n: float | None


@dataclass(frozen=True)
class ForceTrace:
    """Measured sponge force against simulated time, decimated to at most 2000 samples.

    Attributes:
        t_s: Simulated times [s].
        force_n: Normal forces [N].
    """

    t_s: tuple[float, ...]
    force_n: tuple[float, ...]


@dataclass(frozen=True)
class UnreachableDirt:
    """Dirt the plan gave up on: out of the sponge footprint's reach, or no progress.

    Attributes:
        dirt: The dirt's name (the problem's, or the camera's ``r1b2``).
        action: The action that failed (``["plan"]`` when the task planner gave up).
        reason: The failure's type (``IKFailed``, ``NoProgress``, ...).
        message: One line saying why.
    """

    dirt: str
    action: tuple[str, ...]
    reason: str
    message: str


@dataclass(frozen=True)
class LeftDirt:
    """A dirt of the problem that no plan wipes, and why.

    Attributes:
        dirt: Its name.
        reason: ``NotInGoal``, ``CleanInInit`` or ``GoalKeepsDirty``.
        message: One line saying so.
    """

    dirt: str
    reason: str
    message: str


@dataclass(frozen=True)
class PartialCoverage:
    """Dirt the sponge's footprint reaches only in part (wiped where it can be).

    Attributes:
        dirt: The dirt's name.
        surface: Its surface.
        covered_pct: Share of it in reach [%].
        uncovered_pct: Share out of reach [%].
    """

    dirt: str
    surface: str | None
    covered_pct: float
    uncovered_pct: float


@dataclass(frozen=True)
class FailureRecord:
    """A refinement or execution failure met on the way.

    Attributes:
        action: The action (``["plan"]`` for the task planner).
        reason: The failure's type.
        message: One line saying why.
    """

    action: tuple[str, ...]
    reason: str
    message: str


@dataclass(frozen=True)
class Recording:
    """The video of the run (``--record``).

    Attributes:
        path: Where it was written.
        frames: Frames in it.
    """

    path: str
    frames: int


@dataclass(frozen=True)
class SolveReport:
    """The report of one solve: what was done, how well, and how long it took.

    ``to_json()`` is ``tamp-wipe solve --json``'s object (keys in this order; ``recording``
    only with a recording).

    Attributes:
        problem: The problem's name.
        success: The goal's dirt is clean, no dirt asked to stay dirty was cleaned, nothing
            was out of reach and the goal's other literals hold.
        dirt_removed_pct: Share of all the problem's dirt removed [%].
        dirt: Per patch of the problem, what became of it.
        timing_s: Wall time per stage [s].
        sim_time_s: Simulated time [s].
        sim_time_by_skill_s: Simulated time per skill (``move_to``, ``wipe``, ...) [s].
        sim_speed_ratio: Simulated over wall time of the simulation (None without one).
        path: Distance travelled by the sponge [m].
        force: Contact force statistics.
        orientation_max_err_deg: Largest tilt of the sponge in contact [deg].
        orientation_tracking_max_err_deg: Largest orientation tracking error [deg].
        force_guard_events: Every tripped force guard.
        force_trace: Force against time.
        plates_max_displacement_m: Largest displacement of any plate in the plane [m].
        plates_displacement_m: Per plate, its largest displacement [m].
        arm_collisions: Arm links other than the sponge touching table or plates (pairs).
        recording: The video, with ``--record``.
        rounds: Rounds that planned something.
        plan: Every executed-or-attempted action, all rounds (``["wipe", "d1", "table"]``).
        unreachable: Dirt out of the footprint's reach, or given up (``NoProgress``).
        left: Dirt of the problem no plan wipes (not in the goal, ...), and why.
        partially_covered: Dirt in reach only in part.
        failures: Every refinement and execution failure.
        observations: Per round: ``round``, ``dirt_seen``, ``given_up``, and the camera's
            ``blobs``, ``seen``, ``skipped``, ``render_s``, ``detect_s``, ``perception_s``,
            ``outside_goal``.
        formulation: The wipe-path formulation.
        ik_time_median_s: Median wall time of one IK call [s] (None: no call).
        motion_planning_time_median_s: Median wall time of one OMPL call [s] (None: no call).
        schema_version: :data:`SCHEMA_VERSION`.
    """

    problem: str
    success: bool
    dirt_removed_pct: float
    dirt: tuple[DirtOutcome, ...]
    timing_s: StageTiming
    sim_time_s: float
    sim_time_by_skill_s: Mapping[str, float]
    sim_speed_ratio: float | None
    path: PathLengths
    force: ForceSummary
    orientation_max_err_deg: float
    orientation_tracking_max_err_deg: float
    force_guard_events: tuple[GuardEvent, ...]
    force_trace: ForceTrace
    plates_max_displacement_m: float
    plates_displacement_m: Mapping[str, float]
    arm_collisions: tuple[tuple[str, ...], ...]
    recording: Recording | None
    rounds: int
    plan: tuple[tuple[str, ...], ...]
    unreachable: tuple[UnreachableDirt, ...]
    left: tuple[LeftDirt, ...]
    partially_covered: tuple[PartialCoverage, ...]
    failures: tuple[FailureRecord, ...]
    observations: tuple[Mapping[str, Any], ...]
    formulation: str
    ik_time_median_s: float | None
    motion_planning_time_median_s: float | None
    schema_version: int = field(default=SCHEMA_VERSION)

    @classmethod
    def from_json(cls, obj: Mapping[str, Any]) -> SolveReport:
        """Type a report's JSON object (``run_solve``'s, or one read back from a file).

        Raises:
            InvalidArgument: A key is missing or unknown, a value has the wrong type, or
                the schema version is not :data:`SCHEMA_VERSION`.
        """
        version = obj.get("schema_version", SCHEMA_VERSION)
        if version != SCHEMA_VERSION:
            raise InvalidArgument(f"report schema_version {version!r}: this version reads {SCHEMA_VERSION}")
        return typing.cast(SolveReport, _build(cls, {"recording": None, **obj}, "report"))

    def to_json(self) -> dict[str, Any]:
        """The report as a JSON object: ``tamp-wipe solve --json``'s keys (NaN, infinity: None)."""
        out = _json(self)
        if self.recording is None:
            del out["recording"]
        return typing.cast(dict[str, Any], out)


def _json(value: Any) -> Any:
    """JSON value of a report part: dataclasses in field order, tuples as lists, NaN as None."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _json(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return _json(value.tolist())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Mapping):
        return {str(k): _json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json(v) for v in value]
    return value


def _build(tp: Any, value: Any, where: str) -> Any:
    """``value`` (a JSON value) as the type ``tp``: dataclasses, tuples, mappings, optionals."""
    origin = typing.get_origin(tp)
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        value = value.tolist()
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, Mapping):
            raise InvalidArgument(f"{where}: expected an object, got {value!r}")
        hints = typing.get_type_hints(tp)
        fields = {f.name: f for f in dataclasses.fields(tp)}
        unknown = sorted(set(value) - set(fields))
        if unknown:
            raise InvalidArgument(f"{where}: unknown key {unknown[0]!r}")
        args = {}
        for name, f in fields.items():
            if name not in value:
                if f.default is dataclasses.MISSING:
                    raise InvalidArgument(f"{where}: missing key {name!r}")
                continue
            args[name] = _build(hints[name], value[name], f"{where}.{name}")
        return typing.cast(Callable[..., Any], tp)(**args)
    if origin in (Union, types.UnionType):
        options = typing.get_args(tp)
        if value is None and type(None) in options:
            return None
        inner = [o for o in options if o is not type(None)]
        return _build(inner[0], value, where)
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise InvalidArgument(f"{where}: expected a list, got {value!r}")
        item = typing.get_args(tp)[0]
        return tuple(_build(item, v, f"{where}[{i}]") for i, v in enumerate(value))
    if origin is Mapping:
        if not isinstance(value, Mapping):
            raise InvalidArgument(f"{where}: expected an object, got {value!r}")
        item = typing.get_args(tp)[1]
        return types.MappingProxyType({str(k): _build(item, v, f"{where}.{k}") for k, v in value.items()})
    if tp is float:
        if value is None:
            return math.nan
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InvalidArgument(f"{where}: expected a number, got {value!r}")
        return value
    if tp in (int, str, bool) and not (isinstance(value, tp) and (tp is bool or not isinstance(value, bool))):
        raise InvalidArgument(f"{where}: expected {tp.__name__}, got {value!r}")
    return value
