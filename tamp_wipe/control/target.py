"""What the hybrid controller is asked to do at one instant."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tamp_wipe.core.errors import InvalidArgument

_ZERO3 = np.zeros(3)
_ZERO3.setflags(write=False)
_Z_UP = np.array([0.0, 0.0, 1.0])
_Z_UP.setflags(write=False)


def _vec3(name: str, value: object) -> np.ndarray:
    if value is _ZERO3:
        return value
    a = np.asarray(value, dtype=float)
    if a.shape != (3,) or not math.isfinite(a[0] + a[1] + a[2]):
        raise InvalidArgument(f"CartesianTarget.{name} must be 3 finite numbers, got {value!r}")
    return a


@dataclass(frozen=True, slots=True)
class CartesianTarget:
    """Desired tool-frame motion and, optionally, a normal contact force.

    Free motion (``force_n is None``): a 6-D pose with feed-forward twist and acceleration.
    Contact (``force_n`` set): the same pose and twist in the plane orthogonal to ``normal``
    and for the orientation, while along ``normal`` the tool pushes into the surface with
    ``force_n`` closed on the measured contact force (the normal components of
    ``position_m`` are then ignored; the normal component of ``velocity_mps`` feeds the
    damping term).

    Attributes:
        position_m: Desired tool-frame origin (3,) [m].
        rotation: Desired tool-frame orientation (3, 3).
        velocity_mps: Feed-forward linear velocity (3,) [m/s].
        angular_velocity_radps: Feed-forward angular velocity, world frame (3,) [rad/s].
        acceleration_mps2: Feed-forward linear acceleration (3,) [m/s^2].
        force_n: Normal force to press on the surface [N] (>= 0), or None in free motion.
        normal: Outward unit normal of the surface (3,) (normalised on construction).
        posture_q: Null-space joint posture (n_dof,) [rad] overriding the controller's nominal
            one, or None.
        posture_dq: Feed-forward joint velocity of that posture (n_dof,) [rad/s], or None (0).
        force_ff_n: Feed-forward force at the tool frame (3,) [N], added to the wrench as is
            (e.g. the expected sliding friction while wiping), or None.
    """

    position_m: np.ndarray
    rotation: np.ndarray
    velocity_mps: np.ndarray = field(default_factory=lambda: _ZERO3)
    angular_velocity_radps: np.ndarray = field(default_factory=lambda: _ZERO3)
    acceleration_mps2: np.ndarray = field(default_factory=lambda: _ZERO3)
    force_n: float | None = None
    normal: np.ndarray = field(default_factory=lambda: _Z_UP)
    posture_q: np.ndarray | None = None
    posture_dq: np.ndarray | None = None
    force_ff_n: np.ndarray | None = None

    def __post_init__(self) -> None:
        """Convert to float arrays and check shapes, finiteness and the force sign."""
        s = object.__setattr__
        s(self, "position_m", _vec3("position_m", self.position_m))
        s(self, "velocity_mps", _vec3("velocity_mps", self.velocity_mps))
        s(self, "angular_velocity_radps", _vec3("angular_velocity_radps", self.angular_velocity_radps))
        s(self, "acceleration_mps2", _vec3("acceleration_mps2", self.acceleration_mps2))
        r = np.asarray(self.rotation, dtype=float)
        if r.shape != (3, 3) or not math.isfinite(float(r.sum())):
            raise InvalidArgument(f"CartesianTarget.rotation must be a finite 3x3 matrix, got {r!r}")
        s(self, "rotation", r)
        if self.normal is not _Z_UP:
            n = _vec3("normal", self.normal)
            norm = math.sqrt(float(n @ n))
            if norm < 1e-9:
                raise InvalidArgument("CartesianTarget.normal must be non-zero")
            s(self, "normal", n if abs(norm - 1.0) < 1e-12 else n / norm)
        if self.force_n is not None:
            f = float(self.force_n)
            if not (math.isfinite(f) and f >= 0.0):
                raise InvalidArgument(f"CartesianTarget.force_n must be finite and >= 0, got {f!r}")
            s(self, "force_n", f)
        if self.posture_q is not None:
            q = np.asarray(self.posture_q, dtype=float)
            if q.ndim != 1 or not np.all(np.isfinite(q)):
                raise InvalidArgument(f"CartesianTarget.posture_q must be finite angles (n_dof,), got {q!r}")
            s(self, "posture_q", q)
        if self.posture_dq is not None:
            dq = np.asarray(self.posture_dq, dtype=float)
            if dq.ndim != 1 or not np.all(np.isfinite(dq)):
                raise InvalidArgument(
                    f"CartesianTarget.posture_dq must be finite rates (n_dof,), got {dq!r}"
                )
            s(self, "posture_dq", dq)
        if self.force_ff_n is not None:
            s(self, "force_ff_n", _vec3("force_ff_n", self.force_ff_n))

    @classmethod
    def trusted(
        cls,
        position_m: np.ndarray,
        rotation: np.ndarray,
        velocity_mps: np.ndarray = _ZERO3,
        angular_velocity_radps: np.ndarray = _ZERO3,
        acceleration_mps2: np.ndarray = _ZERO3,
        force_n: float | None = None,
        normal: np.ndarray = _Z_UP,
        posture_q: np.ndarray | None = None,
        posture_dq: np.ndarray | None = None,
        force_ff_n: np.ndarray | None = None,
    ) -> CartesianTarget:
        """Build a target without validation, for control loops that made the arrays.

        The caller guarantees what ``__post_init__`` would check: float64 arrays of the
        documented shapes, finite values, a unit ``normal`` and ``force_n`` None or >= 0.
        """
        t = object.__new__(cls)
        s = object.__setattr__
        s(t, "position_m", position_m)
        s(t, "rotation", rotation)
        s(t, "velocity_mps", velocity_mps)
        s(t, "angular_velocity_radps", angular_velocity_radps)
        s(t, "acceleration_mps2", acceleration_mps2)
        s(t, "force_n", force_n)
        s(t, "normal", normal)
        s(t, "posture_q", posture_q)
        s(t, "posture_dq", posture_dq)
        s(t, "force_ff_n", force_ff_n)
        return t

    @property
    def in_contact(self) -> bool:
        """Whether the normal axis is force-controlled."""
        return self.force_n is not None


@dataclass(frozen=True, slots=True)
class JointTarget:
    """Desired joint motion: the whole arm tracks q(t), as a joint-space motion plan requires.

    A collision-checked joint path must be followed in joint space: a 6-D tool task leaves
    the iiwa one redundant degree of freedom, and near a singularity (joints 1 and 3 aligned)
    the arm can change branch while the tool follows its path. The controller then commands
    the computed torque ``M (ddq + Kp (q - q_now) + Kd (dq - dq_now)) + bias``.

    Attributes:
        q: Desired joint positions (n_dof,) [rad].
        dq: Desired joint velocities (n_dof,) [rad/s].
        ddq: Feed-forward joint accelerations (n_dof,) [rad/s^2].
        position_m: Tool-frame origin at ``q`` (3,) [m], for monitoring only.
        rotation: Tool-frame orientation at ``q`` (3, 3), for monitoring only.
    """

    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    position_m: np.ndarray
    rotation: np.ndarray

    def __post_init__(self) -> None:
        """Check shapes and finiteness."""
        n = np.asarray(self.q).reshape(-1).size
        for name, shape in (("q", (n,)), ("dq", (n,)), ("ddq", (n,)), ("position_m", (3,)),
                            ("rotation", (3, 3))):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.shape != shape or not np.all(np.isfinite(a)):
                raise InvalidArgument(f"JointTarget.{name} must be finite with shape {shape}")
            object.__setattr__(self, name, a)

    @classmethod
    def trusted(
        cls, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray, position_m: np.ndarray,
        rotation: np.ndarray,
    ) -> JointTarget:
        """Build a target without validation (the caller made float64 arrays of the shapes)."""
        t = object.__new__(cls)
        s = object.__setattr__
        s(t, "q", q)
        s(t, "dq", dq)
        s(t, "ddq", ddq)
        s(t, "position_m", position_m)
        s(t, "rotation", rotation)
        return t

    force_n = None
    """Never in contact: a joint target is a free-space motion."""

    in_contact = False
