"""The arm in pybullet: torque commands, its state and the contact points it has now.

The arm is torque-controlled: pybullet's default velocity motors are switched off when it is
built (:func:`~tamp_wipe.sim.bodies.build_robot`) and nothing drives it but
:meth:`Arm.command_torques`. Everything read from pybullet (the :class:`RobotState`, the tool
frame's link state, the arm's contact points) is cached until :meth:`Arm.invalidate`, called
after every physics step and teleport.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.state import RobotState
from tamp_wipe.sim._bullet import pybullet as p
from tamp_wipe.sim.bodies import RobotBody

TipState = tuple[tuple[Any, ...], tuple[float, ...]]
"""The tool frame's pybullet link state (with velocities) and its rotation (row-major 9-tuple)."""


class Arm:
    """The arm's body in one physics client: commands, state and contact queries, cached.

    Attributes:
        body_id: pybullet body id of the arm.
        link_names: Link index -> URDF link name.
    """

    def __init__(self, cid: int, robot: RobotBody) -> None:
        """Wrap a loaded arm.

        Args:
            cid: pybullet physics client id.
            robot: The arm built by :func:`~tamp_wipe.sim.bodies.build_robot`.
        """
        self._cid = cid
        self.body_id = robot.body_id
        self.link_names = robot.link_names
        limits = robot.effort_limits_nm.tolist()
        self._effort_limits = ([-v for v in limits], [float(v) for v in limits])
        self._joints = list(robot.arm_joints)
        self.n_dof = n = len(self._joints)
        self._tip_link = robot.tip_link
        self._zeros = [0.0] * n
        self._state: RobotState | None = None
        self._tip: TipState | None = None
        self._contacts: tuple[Any, ...] | None = None

    def invalidate(self) -> None:
        """Forget cached arm state (after anything moved the simulation)."""
        self._state = None
        self._tip = None
        self._contacts = None

    def reset(self, q: Sequence[float]) -> None:
        """Teleport the joints to ``q`` (n_dof floats) [rad] with zero velocity."""
        for j, v in zip(self._joints, q, strict=True):
            p.resetJointState(self.body_id, j, v, 0.0, physicsClientId=self._cid)
        p.performCollisionDetection(physicsClientId=self._cid)
        self.invalidate()

    def command_torques(self, tau: np.ndarray | Sequence[float]) -> None:
        """Hold joint torques ``tau`` (n_dof,) [N m], clipped to the URDF's limits, from now on.

        Raises:
            InvalidArgument: Wrong shape or non-finite torques.
        """
        try:
            t = tau.tolist() if isinstance(tau, np.ndarray) else [float(v) for v in tau]
            ok = len(t) == self.n_dof and math.isfinite(sum(t))  # nan or inf anywhere: not finite
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise InvalidArgument(f"step: tau must be {self.n_dof} finite joint torques, got {tau!r}")
        lim = self._effort_limits
        forces = [lo if v < lo else hi if v > hi else v for v, lo, hi in zip(t, *lim, strict=True)]
        p.setJointMotorControlArray(
            self.body_id, self._joints, p.TORQUE_CONTROL, forces=forces, physicsClientId=self._cid
        )

    def tip_state(self) -> TipState:
        """The tool frame's pybullet link state (with velocity) and rotation, cached."""
        if self._tip is None:
            ls = p.getLinkState(
                self.body_id, self._tip_link, computeLinkVelocity=1, computeForwardKinematics=1,
                physicsClientId=self._cid,
            )
            self._tip = (ls, p.getMatrixFromQuaternion(ls[5], physicsClientId=self._cid))
        return self._tip

    def contact_points(self) -> tuple[Any, ...]:
        """The contact points pybullet reports for the whole arm now (one query per step, cached)."""
        cps = self._contacts
        if cps is None:
            cps = self._contacts = p.getContactPoints(bodyA=self.body_id, physicsClientId=self._cid)
        return cps

    def state(self) -> RobotState:
        """Joint state, dynamics and tool-frame kinematics now (cached; read-only arrays)."""
        if self._state is not None:
            return self._state
        cid = self._cid
        rid = self.body_id
        js = p.getJointStates(rid, self._joints, physicsClientId=cid)
        q = [s[0] for s in js]
        dq = [s[1] for s in js]
        m = p.calculateMassMatrix(rid, q, physicsClientId=cid)
        bias = p.calculateInverseDynamics(rid, q, dq, self._zeros, physicsClientId=cid)
        lin, ang = p.calculateJacobian(
            rid, self._tip_link, (0.0, 0.0, 0.0), q, self._zeros, self._zeros, physicsClientId=cid
        )
        ls, rot = self.tip_state()
        # One read-only buffer and views into it: a third of the cost of eight arrays.
        n = self.n_dof
        buf = np.array((
            *q, *dq, *bias, *itertools.chain.from_iterable(m),
            *lin[0], *lin[1], *lin[2], *ang[0], *ang[1], *ang[2], *ls[4], *rot, *ls[6], *ls[7],
        ))
        buf.setflags(write=False)
        m0, j0 = 3 * n, 3 * n + n * n
        t0 = j0 + 6 * n
        state = RobotState(
            q=buf[0:n],
            dq=buf[n:2 * n],
            mass_matrix=buf[m0:j0].reshape(n, n),
            bias=buf[2 * n:m0],
            jacobian=buf[j0:t0].reshape(6, n),
            tip_position_m=buf[t0:t0 + 3],
            tip_rotation=buf[t0 + 3:t0 + 12].reshape(3, 3),
            tip_twist=buf[t0 + 12:t0 + 18],
        )
        self._state = state
        return state
