"""Inverse kinematics as the reference paper states it, with CasADi + IPOPT.

    minimise    ||q - q_nom||^2
    subject to  |p(q)_i - p_target_i| <= pos_tol            (i = x, y, z)
                angle(R(q), R_target) <= rot_tol            (full orientation), or
                angle(z(q), z_target) <= rot_tol            (yaw-free: tool z axis only)
                q_lower <= q <= q_upper

The orientation constraints are SO(3)-correct: the full one bounds the geodesic angle via
trace(R_target^T R(q)) >= 1 + 2 cos(rot_tol); the yaw-free one bounds the angle between the
tool's z axis and the target's, z(q) . z_target >= cos(rot_tol), leaving the rotation about
that axis free. The NLP is built once per solver (target, tolerances and q_nom are
parameters or bounds), so each call only runs IPOPT, started from ``q_init``; on failure it
retries from ``q_nom`` and from a few seeded random configurations.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any, NamedTuple

import casadi as ca
import numpy as np

from tamp_wipe.core.errors import IKFailed, InvalidArgument
from tamp_wipe.motion.chain import robot_chain
from tamp_wipe.robots import RobotDescription, default_robot


def sponge_down_rotation(yaw_rad: float = 0.0) -> np.ndarray:
    """Tool orientation with the sponge's bottom face down (tool z = -world z).

    Args:
        yaw_rad: Heading of the tool x axis in the world xy plane, from +x [rad].

    Returns:
        Rotation matrix (3, 3) with columns x = (cos, sin, 0), y = (sin, -cos, 0), z = (0, 0, -1).
    """
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])


def rotation_angle_deg(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Geodesic angle between two rotations [deg]."""
    c = 0.5 * (float(np.trace(np.asarray(R_a).T @ np.asarray(R_b))) - 1.0)
    return math.degrees(math.acos(min(1.0, max(-1.0, c))))


def axis_angle_deg(u: np.ndarray, v: np.ndarray) -> float:
    """Angle between two unit vectors [deg]."""
    c = float(np.dot(u, v)) / (float(np.linalg.norm(u)) * float(np.linalg.norm(v)))
    return math.degrees(math.acos(min(1.0, max(-1.0, c))))


@dataclass(frozen=True, slots=True)
class IKConfig:
    """IK tolerances and solver settings.

    Attributes:
        pos_tol_m: Per-axis bound on |p(q) - p_target| [m].
        rot_tol_deg: Bound on the orientation error angle [deg].
        max_iter: IPOPT iteration limit per attempt.
        random_restarts: Extra attempts from seeded random configurations after the
            attempts from ``q_init`` and ``q_nom`` failed. (From random q_init = q_nom,
            0 / 2 / 4 restarts reached 65 / 95 / 97 of 100 reachable targets; each failing
            attempt costs up to ``max_iter`` IPOPT iterations, about 1 ms each.)
        seed: Seed of the random restarts (same call, same result).
    """

    pos_tol_m: float = 1e-3
    rot_tol_deg: float = 1.0
    max_iter: int = 150
    random_restarts: int = 3
    seed: int = 0

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not (self.pos_tol_m > 0.0 and math.isfinite(self.pos_tol_m)):
            raise InvalidArgument(f"IKConfig: pos_tol_m must be positive, got {self.pos_tol_m!r}")
        if not (0.0 < self.rot_tol_deg < 180.0):
            raise InvalidArgument(
                f"IKConfig: rot_tol_deg must be in (0, 180), got {self.rot_tol_deg!r}"
            )
        if self.max_iter < 1 or self.random_restarts < 0:
            raise InvalidArgument("IKConfig: max_iter must be >= 1 and random_restarts >= 0")


class IKResult(NamedTuple):
    """A configuration that reaches the target within the tolerances.

    Attributes:
        q: Joint positions (n_dof,) [rad].
        position_error_m: Largest per-axis |p(q) - p_target| [m] (what ``pos_tol_m``
            bounds; the Euclidean distance is at most sqrt(3) times this).
        orientation_error_deg: Orientation error angle [deg]: geodesic angle to the target
            rotation, or (yaw-free) angle between the tool and target z axes.
        solve_time_s: Wall time of the call, all attempts included [s].
        status: IPOPT's return status of the accepted attempt.
    """

    q: np.ndarray
    position_error_m: float
    orientation_error_deg: float
    solve_time_s: float
    status: str


class IKSolver:
    """Reusable IK for one robot; the two NLPs (full / yaw-free) are built on first use.

    Args:
        robot: The arm (default :func:`~tamp_wipe.robots.default_robot`): its chain to the
            tool link, and its nominal posture, which the cost pulls toward by default.
        config: Tolerances and solver settings.
    """

    def __init__(self, robot: RobotDescription | None = None, config: IKConfig | None = None):
        self.robot = robot if robot is not None else default_robot()
        self.chain = robot_chain(self.robot)
        self.config = config if config is not None else IKConfig()

    def _build(self, yaw_free: bool) -> ca.Function:
        n = self.chain.n_dof
        q = ca.SX.sym("q", n)
        p_target = ca.SX.sym("p_target", 3)
        R_target = ca.SX.sym("R_target", 3, 3)
        q_nom = ca.SX.sym("q_nom", n)
        inv_ptol = ca.SX.sym("inv_ptol")
        inv_rscale = ca.SX.sym("inv_rscale")
        p, R = self.chain.casadi_fk_expr(q)
        # Both constraints are normalised so that the bound is 1: IPOPT's absolute
        # feasibility tolerance then means the same for 1 mm as for 1 um.
        if yaw_free:
            g_rot = (1.0 - ca.dot(R[:, 2], R_target[:, 2])) * inv_rscale
        else:
            g_rot = (3.0 - ca.trace(R_target.T @ R)) * inv_rscale
        nlp = {
            "x": q,
            "p": ca.vertcat(p_target, ca.vec(R_target), q_nom, inv_ptol, inv_rscale),
            "f": ca.sumsqr(q - q_nom),
            "g": ca.vertcat((p - p_target) * inv_ptol, g_rot),
        }
        opts: dict[str, Any] = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": self.config.max_iter,
            "ipopt.tol": 1e-9,
            "ipopt.constr_viol_tol": 1e-9,
        }
        return ca.nlpsol("ik_yaw_free" if yaw_free else "ik", "ipopt", nlp, opts)

    @cached_property
    def _solver_full(self) -> ca.Function:
        return self._build(yaw_free=False)

    @cached_property
    def _solver_yaw_free(self) -> ca.Function:
        return self._build(yaw_free=True)

    def errors(
        self, q: np.ndarray, position_m: np.ndarray, rotation: np.ndarray, yaw_free: bool = False
    ) -> tuple[float, float]:
        """Position (largest per-axis) [m] and orientation [deg] errors of ``q``."""
        T = self.chain.fk(q)
        pos_err = float(np.max(np.abs(T[:3, 3] - position_m)))
        if yaw_free:
            rot_err = axis_angle_deg(T[:3, 2], rotation[:, 2])
        else:
            rot_err = rotation_angle_deg(T[:3, :3], rotation)
        return pos_err, rot_err

    def solve(
        self,
        position_m: np.ndarray,
        rotation: np.ndarray,
        q_init: np.ndarray,
        *,
        q_nom: np.ndarray | None = None,
        yaw_free: bool = False,
        pos_tol_m: float | None = None,
        rot_tol_deg: float | None = None,
    ) -> IKResult:
        """Find q near ``q_nom`` that puts the tool at the target pose.

        Args:
            position_m: Target tool position in the world (3,) [m].
            rotation: Target tool rotation (3, 3); with ``yaw_free`` only its z column (the
                tool z axis direction) matters.
            q_init: Start of the first attempt, normally the current configuration [rad].
            q_nom: Configuration the cost pulls toward [rad]; default the robot's ``nominal_q``.
            yaw_free: Constrain only the tool z axis, leaving rotation about it free.
            pos_tol_m: Per-axis position tolerance [m]; default the config's.
            rot_tol_deg: Orientation tolerance [deg]; default the config's.

        Returns:
            The solution and its errors.

        Raises:
            IKFailed: No attempt reached the target within the tolerances (info: target,
                status, best errors found).
            InvalidArgument: Arrays of the wrong shape or non-finite values.
        """
        t0 = time.perf_counter()
        n = self.chain.n_dof
        p_t = _vector(position_m, 3, "position_m")
        R_t = np.asarray(rotation, dtype=float)
        if R_t.shape != (3, 3) or not np.all(np.isfinite(R_t)):
            raise InvalidArgument(f"rotation must be a finite 3x3 matrix, got shape {R_t.shape}")
        q0 = _vector(q_init, n, "q_init")
        qn = _vector(self.robot.nominal_q if q_nom is None else q_nom, n, "q_nom")
        ptol = self.config.pos_tol_m if pos_tol_m is None else float(pos_tol_m)
        rtol = self.config.rot_tol_deg if rot_tol_deg is None else float(rot_tol_deg)
        if not (ptol > 0.0) or not (0.0 < rtol < 180.0):
            raise InvalidArgument(f"tolerances must be positive, got {ptol!r} m, {rtol!r} deg")
        if yaw_free:
            R_t = R_t.copy()
            R_t[:, 2] /= np.linalg.norm(R_t[:, 2])
        # angle <= rtol  <=>  1 - cos(angle) <= 1 - cos(rtol)  (trace: 3 - tr = 2 (1 - cos)).
        rot_scale = (1.0 - math.cos(math.radians(rtol))) * (1.0 if yaw_free else 2.0)
        solver = self._solver_yaw_free if yaw_free else self._solver_full
        lbg = np.array([-1.0, -1.0, -1.0, -np.inf])
        ubg = np.ones(4)
        lo, hi = self.chain.lower_rad, self.chain.upper_rad
        param = np.concatenate(
            (p_t, R_t.reshape(-1, order="F"), qn, [1.0 / ptol, 1.0 / rot_scale])
        )

        rng = np.random.default_rng(self.config.seed)
        starts = [np.clip(q0, lo, hi)]
        if not np.allclose(qn, q0, atol=1e-6):
            starts.append(np.clip(qn, lo, hi))
        starts += [rng.uniform(lo, hi) for _ in range(self.config.random_restarts)]
        best: tuple[float, float, str] = (math.inf, math.inf, "not run")
        # Accept a hair beyond the bound: IPOPT meets the normalised constraints to ~1e-8.
        slack_p, slack_r = 1e-6 * ptol, 1e-6 * rtol
        for x0 in starts:
            sol = solver(x0=x0, p=param, lbx=lo, ubx=hi, lbg=lbg, ubg=ubg)
            status = str(solver.stats()["return_status"])
            q = np.clip(np.asarray(sol["x"]).reshape(-1), lo, hi)
            e_p, e_r = self.errors(q, p_t, R_t, yaw_free)
            if e_p <= ptol + slack_p and e_r <= rtol + slack_r:
                return IKResult(q, e_p, e_r, time.perf_counter() - t0, status)
            if (e_p / ptol + e_r / rtol) < (best[0] / ptol + best[1] / rtol):
                best = (e_p, e_r, status)
        raise IKFailed(
            f"no IK solution within {ptol * 1e3:g} mm / {rtol:g} deg for target "
            f"({p_t[0]:.3f}, {p_t[1]:.3f}, {p_t[2]:.3f}) m ({best[2]})",
            info={
                "target_position_m": p_t.tolist(),
                "target_rotation": R_t.tolist(),
                "yaw_free": yaw_free,
                "status": best[2],
                "best_position_error_m": best[0],
                "best_orientation_error_deg": best[1],
                "attempts": len(starts),
            },
        )


def _vector(x: np.ndarray, n: int, name: str) -> np.ndarray:
    v = np.asarray(x, dtype=float).reshape(-1)
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise InvalidArgument(f"{name} must be {n} finite numbers, got {np.asarray(x).shape}")
    return v


@lru_cache(maxsize=1)
def default_solver() -> IKSolver:
    """A shared :class:`IKSolver` for the default chain and config."""
    return IKSolver()


def solve_ik(
    position_m: np.ndarray,
    rotation: np.ndarray,
    q_init: np.ndarray,
    *,
    q_nom: np.ndarray | None = None,
    yaw_free: bool = False,
    pos_tol_m: float | None = None,
    rot_tol_deg: float | None = None,
) -> IKResult:
    """:meth:`IKSolver.solve` on the shared default solver (see there)."""
    return default_solver().solve(
        position_m,
        rotation,
        q_init,
        q_nom=q_nom,
        yaw_free=yaw_free,
        pos_tol_m=pos_tol_m,
        rot_tol_deg=rot_tol_deg,
    )
