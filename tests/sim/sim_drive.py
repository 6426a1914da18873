"""A minimal Cartesian push for driving the sponge in World tests (not the project's controller).

Joint torque tau = J^T F + bias with a stiff x-y position / orientation impedance, and along
z either a position impedance (hovering) or a constant downward force (pressing); plus joint
damping in the null space. Enough to press and slide the sponge; the real hybrid controller
lives in tamp_wipe/control/.
"""

from __future__ import annotations

import numpy as np
import pybullet as p

from tamp_wipe.sim.world import World

DOWN = np.diag([1.0, -1.0, -1.0])
"""Tool orientation with the sponge's bottom face down (tool z = world -z)."""

_DOWN_QUAT = (1.0, 0.0, 0.0, 0.0)  # rotation by pi about x, pybullet (x, y, z, w)


def place_tip(world: World, xyz: np.ndarray) -> np.ndarray:
    """Teleport the arm so the tool frame sits at ``xyz`` facing down; return q (7,)."""
    cid = world.client_id
    rest = [0.0, 0.7, 0.0, -1.6, 0.0, 0.85, 0.0]
    lower = [-2.96, -2.09, -2.96, -2.09, -2.96, -2.09, -3.05]
    upper = [-v for v in lower]
    ranges = [2 * v for v in upper]
    for j, v in enumerate(rest):
        p.resetJointState(world.robot_id, j, v, 0.0, physicsClientId=cid)
    q = np.zeros(7)
    for _ in range(10):
        q = np.array(
            p.calculateInverseKinematics(
                world.robot_id, world.robot_body.tip_link, list(xyz), _DOWN_QUAT, lowerLimits=lower,
                upperLimits=upper, jointRanges=ranges, restPoses=rest, maxNumIterations=200,
                residualThreshold=1e-7, physicsClientId=cid,
            )[:7]
        )
        for j, v in enumerate(q):
            p.resetJointState(world.robot_id, j, v, 0.0, physicsClientId=cid)
    world.reset_arm(q)
    return q


def _orientation_error(r_des: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Small-angle rotation vector taking r to r_des (world frame)."""
    e = r_des @ r.T
    return 0.5 * np.array([e[2, 1] - e[1, 2], e[0, 2] - e[2, 0], e[1, 0] - e[0, 1]])


def push_torque(
    world: World,
    xy_des: np.ndarray,
    *,
    z_des: float | None = None,
    press_n: float | None = None,
    v_ff: np.ndarray | None = None,
) -> np.ndarray:
    """Torques for one step: hold/track ``xy_des``, and hold ``z_des`` or press ``press_n``.

    Operational-space impedance: F = Lambda a (+ the pressing force along -z), with
    a = Kp e - Kd v on the controlled axes, then tau = J^T F + bias + null-space damping.
    """
    s = world.robot_state()
    kp, kd = 900.0, 60.0
    x, v = s.tip_position_m, s.tip_twist[:3]
    vd = np.zeros(3) if v_ff is None else np.asarray(v_ff, dtype=float)
    a = np.zeros(6)
    a[:2] = kp * (np.asarray(xy_des) - x[:2]) + kd * (vd[:2] - v[:2])
    if press_n is None:
        a[2] = kp * (float(z_des) - x[2]) - kd * v[2]
    else:
        a[2] = -kd * v[2]
    a[3:] = 2500.0 * _orientation_error(DOWN, s.tip_rotation) - 100.0 * s.tip_twist[3:]
    jac = s.jacobian
    minv_jt = np.linalg.solve(s.mass_matrix, jac.T)
    lam = np.linalg.inv(jac @ minv_jt + 1e-6 * np.eye(6))
    f = lam @ a
    if press_n is not None:
        f[2] -= press_n
    tau = jac.T @ f + s.bias
    # Dynamically consistent null-space damping.
    jbar = minv_jt @ lam
    tau += (np.eye(7) - jac.T @ jbar.T) @ (-1.0 * s.dq)
    return tau


def press_and_slide(
    world: World,
    start_xy: np.ndarray,
    end_xy: np.ndarray,
    *,
    press_n: float | None = None,
    hover_m: float | None = None,
    speed_mps: float = 0.05,
    settle_s: float = 0.4,
    on_step=None,
):
    """Place the sponge at ``start_xy``, press (or hover), then slide to ``end_xy``.

    Args:
        world: The world.
        start_xy: Start (x, y) of the tool frame [m].
        end_xy: End (x, y) [m].
        press_n: Press with this normal force [N] (exclusive with ``hover_m``).
        hover_m: Hold the sponge bottom this far above the surface under it [m].
        speed_mps: Sliding speed [m/s].
        settle_s: Time to press (or hover) in place before sliding [s].
        on_step: Called as ``on_step(phase, contact)`` after every step ("settle", "slide").

    Returns:
        The contacts of the sliding phase.
    """
    start_xy = np.asarray(start_xy, dtype=float)
    end_xy = np.asarray(end_xy, dtype=float)
    surface_z = _surface_z_under(world, start_xy)
    z0 = surface_z + (0.002 if hover_m is None else hover_m)
    place_tip(world, np.array([*start_xy, z0]))
    dt = world.timestep_s
    kw = {"press_n": press_n} if press_n is not None else {"z_des": surface_z + hover_m}
    for _ in range(int(round(settle_s / dt))):
        c = world.step(push_torque(world, start_xy, **kw))
        if on_step:
            on_step("settle", c)
    d = end_xy - start_xy
    length = float(np.linalg.norm(d))
    n = int(round(length / (speed_mps * dt)))
    vel = np.array([*(d / length * speed_mps), 0.0])
    contacts = []
    for i in range(1, n + 1):
        xy = start_xy + d * (i / n)
        c = world.step(push_torque(world, xy, v_ff=vel, **kw))
        contacts.append(c)
        if on_step:
            on_step("slide", c)
    return contacts


def _surface_z_under(world: World, xy: np.ndarray) -> float:
    for pl in world.scene.plates:
        if pl.contains_xy(float(xy[0]), float(xy[1])):
            return world.scene.surface_top_z_m(pl.name)
    return world.scene.table.top_z_m
