"""Contact skills: press down onto a surface, slide along it pressing, lift off it."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np

from tamp_wipe.control.hybrid import HybridController
from tamp_wipe.control.target import CartesianTarget
from tamp_wipe.core.errors import ForceLimit, InvalidArgument
from tamp_wipe.core.world import WorldInterface
from tamp_wipe.skills._checks import check_positive, check_posture, check_rotation
from tamp_wipe.skills._vec import norm3
from tamp_wipe.skills.corners import split_at_corners, vertex_curvature
from tamp_wipe.skills.guard import ForceGuard
from tamp_wipe.skills.metrics import SkillMetrics
from tamp_wipe.skills.profiles import PathProfile, min_jerk, min_jerk_duration_s, min_jerk_ramp, path_profile
from tamp_wipe.skills.rotations import Turn, flat_rotation
from tamp_wipe.skills.run import SkillRun, settle

DESCEND_ACCEL_MPS2 = 1.0
"""The descent's acceleration and braking into the slow zone [m/s^2]."""


def descend(
    world: WorldInterface,
    controller: HybridController,
    surface_z_m: float,
    force_n: float,
    *,
    speed_mps: float = 0.2,
    contact_speed_mps: float = 0.005,
    slow_zone_m: float = 0.003,
    touch_speed_mps: float = 0.0015,
    touch_reference_n: float = 5.0,
    contact_fraction: float = 0.2,
    ramp_s: float = 0.05,
    rotation: np.ndarray | None = None,
    max_overshoot_m: float = 0.02,
    settle_s: float = 0.1,
    force_tol: float = 0.05,
    settle_timeout_s: float = 1.0,
    posture_q: np.ndarray | None = None,
    trace_every: int = 10,
    surface: str | None = None,
    guard: ForceGuard | None = None,
) -> SkillMetrics:
    """Lower the sponge straight down until it presses with the setpoint force, then settle.

    A guarded move: the target goes down at ``speed_mps`` and, within ``slow_zone_m`` of the
    surface, slows from ``contact_speed_mps`` linearly in height to ``touch_speed_mps`` at
    the surface (and below it), at most ``max_overshoot_m`` below the surface. The rigid
    sponge meets the surface with the arm's momentum, so the touch speed sets the
    touch-down impulse: at 5 mm/s its 10 ms mean force reaches 1.6x a plate's 3.7 N
    setpoint, at 1.5 mm/s about 1.05x. That overshoot [N] grows with the touch speed and
    the guard's limit with the setpoint, so for a setpoint above ``touch_reference_n`` both
    slow-zone speeds are scaled up by ``force_n / touch_reference_n`` (the table's 10 N:
    twice, its slow zone in half the time). Once the measured contact force (5 ms low-pass)
    reaches ``contact_fraction * force_n``, the normal axis is force-controlled, the
    setpoint ramping to ``force_n`` over ``ramp_s`` while the tool holds its place in the
    plane. The skill ends when the force has stayed within ``force_tol * force_n`` for
    50 ms, at least ``settle_s`` after the ramp: it ends on the measured force, never on
    position.

    Args:
        world: The world the arm acts in.
        controller: The hybrid controller.
        surface_z_m: Height of the surface below the sponge [m].
        force_n: Normal force setpoint [N] (> 0).
        speed_mps: Descent speed above the slow zone [m/s].
        contact_speed_mps: Descent speed entering the slow zone [m/s].
        slow_zone_m: Height above the surface where the slow descent starts [m] (0: the
            target descends at ``contact_speed_mps`` down to the contact).
        touch_speed_mps: Descent speed at the surface [m/s] (at most ``contact_speed_mps``).
        touch_reference_n: The setpoint up to which the slow-zone speeds hold as given;
            above it they scale with the setpoint [N].
        contact_fraction: Fraction of ``force_n`` that counts as contact [-].
        ramp_s: Duration of the force ramp after contact [s].
        rotation: Tool orientation to hold; default the current heading, sponge flat.
        max_overshoot_m: How far below the surface the moving target may go [m].
        settle_s: Shortest time at the setpoint [s].
        force_tol: Relative force tolerance for settling [-].
        settle_timeout_s: Longest time at the setpoint [s].
        posture_q: Null-space posture (n_dof,) [rad]; default the joints at the start.
        trace_every: Keep every n-th step in the trace.
        surface: The surface meant to be touched (``"table"`` or a plate); touching another
            one first fails the skill. None: any.
        guard: The force guard, armed from the start (touch-down included); default
            :class:`ForceGuard`'s defaults.

    Returns:
        The skill's metrics; ``force_samples_n`` covers the time at the setpoint (after
        the ramp).

    Raises:
        InvalidArgument: Bad setpoint or speeds.
        ExecutionFailed: No contact down to ``max_overshoot_m`` below the surface, contact
            with another surface than ``surface``, or the force did not settle.
        ForceLimit: The guard tripped (the tool has backed off).
    """
    f_set = check_positive("force_n", force_n)
    v_fast = check_positive("speed_mps", speed_mps)
    scale = max(1.0, f_set / check_positive("touch_reference_n", touch_reference_n))
    v_slow = scale * check_positive("contact_speed_mps", contact_speed_mps)
    v_touch = min(v_slow, scale * check_positive("touch_speed_mps", touch_speed_mps))
    run = SkillRun(world, controller, "descend", setpoint_n=f_set, trace_every=trace_every,
                   guard=ForceGuard() if guard is None else guard)
    post = check_posture(posture_q, run.state.q, run.state.q.size)
    p = run.state.tip_position_m.copy()
    rot = _held_rotation(run, rotation)
    z_surf, slow = float(surface_z_m), max(0.0, float(slow_zone_m))
    z_slow = z_surf + slow
    z_floor = z_surf - float(max_overshoot_m)
    if slow <= 0.0:
        v_touch = v_slow
    z = float(p[2])
    dv = DESCEND_ACCEL_MPS2 * run.dt  # at most this acceleration (braking into the slow zone too)
    timeout = max(0.0, z - z_slow) / v_fast + (z_slow - z_floor) / v_touch + 1.0
    t, v = 0.0, 0.0
    down = np.zeros(3)
    while run.force_filt_n < contact_fraction * f_set:
        if t > timeout:
            raise run.fail(
                f"descend found no contact down to z = {z_floor:.3f} m "
                f"(force {run.force_n:.2f} N, tip z {run.state.tip_position_m[2]:.4f} m)"
            )
        t += run.dt
        if z - z_slow > 0.5 * (v * v - v_slow * v_slow) / DESCEND_ACCEL_MPS2:
            v_goal = v_fast
        elif slow > 0.0:  # linear in height from v_slow at z_slow down to v_touch at the surface
            v_goal = v_touch + (v_slow - v_touch) * min(1.0, max(0.0, (z - z_surf) / slow))
        else:
            v_goal = v_slow
        v = min(v + dv, v_goal) if v < v_goal else max(v - dv, v_goal)
        if z > z_floor:
            z = max(z_floor, z - v * run.dt)
            down[2] = -v
        else:
            down[2] = 0.0
        p[2] = z
        try:
            run.step(CartesianTarget.trusted(p.copy(), rot, velocity_mps=down.copy(), posture_q=post))
        except ForceLimit as exc:
            if surface is None or run.contact_surface in (None, surface):
                raise
            raise ForceLimit(f"descend onto {surface} touched {run.contact_surface} first: {exc}",
                             info=exc.info) from None
    if surface is not None and run.contact_surface != surface:
        raise run.fail(
            f"descend onto {surface} touched {run.contact_surface} first "
            f"(tip at {np.round(run.state.tip_position_m, 3).tolist()} m)"
        )
    controller.reset()
    hold_p = run.state.tip_position_m.copy()
    f0 = min(run.force_filt_n, f_set)
    for s in min_jerk_ramp(ramp_s, run.dt):
        run.step(
            CartesianTarget.trusted(hold_p, rot, force_n=f0 + s * (f_set - f0), posture_q=post)
        )
    hold = CartesianTarget(hold_p, rot, force_n=f_set, posture_q=post)
    need_ok = max(1, int(round(0.05 / run.dt)))
    ok, t_set = 0, 0.0
    while t_set < settle_timeout_s:
        run.step(hold, record_force=True)
        t_set += run.dt
        ok = ok + 1 if abs(run.force_filt_n - f_set) <= force_tol * f_set else 0
        if ok >= need_ok and t_set >= settle_s:
            return run.finish(hold_p, rot)
    raise run.fail(
        f"descend: force did not settle at {f_set:g} N within {settle_timeout_s:g} s "
        f"(filtered force {run.force_filt_n:.2f} N)"
    )


def wipe(
    world: WorldInterface,
    controller: HybridController,
    waypoints_xy: np.ndarray,
    force_n: float,
    *,
    speed_mps: float = 0.05,
    accel_mps2: float = 0.8,
    jerk_mps3: float = 8.0,
    lateral_accel_mps2: float = 2.0,
    rotation: np.ndarray | None = None,
    rotations: Sequence[np.ndarray] | None = None,
    corner_radius_m: float = 0.01,
    stop_turn_deg: float = 120.0,
    friction_coefficient: float | None = None,
    max_angular_speed_radps: float = 0.5,
    settle_tol_m: float = 5e-3,
    settle_tol_deg: float = 2.0,
    settle_timeout_s: float = 0.3,
    posture_q: np.ndarray | None = None,
    trace_every: int = 10,
    guard: ForceGuard | None = None,
) -> SkillMetrics:
    """Slide the sponge along a polyline on the surface while pressing with a constant force.

    The in-plane position follows the polyline (from the current tool position, corners
    rounded) with the fastest speed profile within the limits (:func:`path_profile`): at
    most ``speed_mps``, at most ``lateral_accel_mps2`` sideways where the path bends (a
    corner taken too fast tips the rigid sponge onto its edge, and it lands with 8x the
    setpoint), at most ``max_angular_speed_radps`` where the sponge turns, braking into each
    of these ahead of time at ``accel_mps2`` and starting and stopping with jerk
    ``jerk_mps3`` (fast ramps make the rigid sponge rock on pybullet's contact), with the
    expected sliding friction fed forward;
    the normal axis is force-controlled at ``force_n`` on the measured contact force; the
    orientation is held (sponge flat, fixed heading). The skill ends at the last waypoint
    once within ``settle_tol_m`` in the plane and ``settle_tol_deg`` of the orientation (or
    ``settle_timeout_s`` after the profile).

    Args:
        world: The world the arm acts in.
        controller: The hybrid controller.
        waypoints_xy: Polyline (M, 2) in the world [m].
        force_n: Normal force setpoint [N] (> 0).
        speed_mps: Top sliding speed [m/s].
        accel_mps2: Tangential acceleration and braking limit [m/s^2].
        jerk_mps3: Jerk of every start from rest and stop [m/s^3].
        lateral_accel_mps2: Sideways (centripetal) acceleration limit where the path bends,
            corners rounded [m/s^2].
        rotation: Tool orientation to reach and hold; default the current heading, sponge
            flat.
        rotations: Instead of ``rotation``: the orientation at each waypoint (M of them);
            the sponge turns along each segment, by the fraction of it slid, from the
            orientation at its start (the first: the sponge's now) to the one at its end, so
            a path bending gently is wiped in one go at the planned heading of every vertex.
            The sliding speed is lowered on each segment so that it turns no faster than
            ``max_angular_speed_radps``.
        corner_radius_m: Corners are rounded with arcs of this radius (at most half the
            adjacent segments), so the sponge keeps sliding through them; sticking and
            restarting on pybullet's rigid contact makes the force chatter [m].
        stop_turn_deg: Turns sharper than this (reversals) stop the sponge at the
            waypoint, and the speed profile restarts there [deg].
        friction_coefficient: Expected sponge-surface friction coefficient; the expected
            sliding friction ``mu * force_n`` along the path direction is fed forward (faded
            in over the first 5 mm/s), so the sponge breaks away without first building up a
            lag it then releases in a lurch. Default the scene's nominal
            ``world.scene.friction.sponge_surface``; 0 disables it.
        max_angular_speed_radps: If ``rotation`` differs from the sponge's current
            (flattened) orientation, the sponge turns to it along the geodesic with the path:
            the fraction turned is the fraction of the polyline slid, so it has the planned
            heading at the end (where the planner checked its footprint; a turn still going
            on at the last waypoint swept a corner into a plate beside it), the sliding
            speed lowered where it turns so that the turn stays within this angular speed; along a path
            too short for that (slower than :data:`MIN_TURN_SPEED_MPS`) it turns in place
            first, at this peak speed [rad/s].
        settle_tol_m: In-plane position tolerance at the end [m].
        settle_tol_deg: Orientation tolerance at the end [deg].
        settle_timeout_s: Time allowed after the profile to reach both [s].
        posture_q: Null-space posture (n_dof,) [rad]; default the joints at the start.
        trace_every: Keep every n-th step in the trace.
        guard: The force guard; default :class:`ForceGuard`'s defaults.

    Returns:
        The skill's metrics; ``force_samples_n`` covers the whole skill.

    Raises:
        InvalidArgument: Bad waypoints, setpoint or speeds.
        ForceLimit: The guard tripped (the tool has backed off).
    """
    f_set = check_positive("force_n", force_n)
    speed = check_positive("speed_mps", speed_mps)
    accel = check_positive("accel_mps2", accel_mps2)
    limits = _SlideLimits(speed, accel, check_positive("jerk_mps3", jerk_mps3),
                          check_positive("lateral_accel_mps2", lateral_accel_mps2),
                          check_positive("max_angular_speed_radps", max_angular_speed_radps))
    pts = np.asarray(waypoints_xy, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 1 or not np.all(np.isfinite(pts)):
        raise InvalidArgument(f"waypoints_xy must be (M, 2) finite [m], got shape {pts.shape}")
    run = SkillRun(world, controller, "wipe", setpoint_n=f_set, trace_every=trace_every,
                   guard=ForceGuard() if guard is None else guard)
    post = check_posture(posture_q, run.state.q, run.state.q.size)
    tip = run.state.tip_position_m
    r_start = flat_rotation(run.state.tip_rotation)
    w_max = check_positive("max_angular_speed_radps", max_angular_speed_radps)
    prefixed = math.hypot(*(pts[0] - tip[:2])) > 1e-3
    if rotations is not None:
        if rotation is not None or len(rotations) != len(pts):
            raise InvalidArgument(f"rotations must replace rotation and give one per waypoint ({len(pts)}), "
                                  f"got {len(rotations)}")
        at_vertex = [r_start] + [check_rotation(r) for r in (rotations if prefixed else rotations[1:])]
    else:
        at_vertex = [r_start, r_start if rotation is None else check_rotation(rotation)]
    rot = at_vertex[-1]
    if prefixed:
        pts = np.vstack((tip[:2], pts))
    if rotations is None:  # one turn over the whole path
        turns = [Turn(r_start, rot, max_angular_speed_radps=w_max)]
        vertex_m = np.array([0.0, float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))])
    else:
        pairs = zip(at_vertex[:-1], at_vertex[1:], strict=True)
        turns = [Turn(a, b, max_angular_speed_radps=w_max) for a, b in pairs]
        vertex_m = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))))
    z = float(tip[2])
    if friction_coefficient is None:
        friction_coefficient = world.scene.friction.sponge_surface
    f_fric = float(friction_coefficient) * f_set
    # A repeated vertex (the path starting where the tip is, or given twice) adds no arc
    # length and has no direction: each piece keeps one of them; a piece of no length is none.
    pieces = [pc for pc in map(_without_repeats, split_at_corners(pts, corner_radius_m, stop_turn_deg))
              if len(pc) >= 2]
    lengths = [float(np.sum(np.hypot(*np.diff(pc, axis=0).T))) for pc in pieces]
    total = sum(lengths)
    spans = np.diff(vertex_m)
    turning = [k for k, t in enumerate(turns) if t.angle_rad > 1e-6]
    rate = max((turns[k].angle_rad / spans[k] if spans[k] > 1e-9 else math.inf for k in turning), default=0.0)
    # Turning with the path (heading fraction = path fraction, so the sponge reaches the
    # planned heading where the planner checked it) the profile slows each segment to w_max;
    # a segment that would need less than MIN_TURN_SPEED_MPS is too short to turn along.
    slow_turn = bool(turning) and w_max / rate < MIN_TURN_SPEED_MPS
    if slow_turn and rotations is None:  # turn where it stands, then slide
        _turn_in_place(run, tip.copy(), turns[0], f_set, post)
        total = 0.0
    elif slow_turn:
        raise InvalidArgument(f"a segment of the path turns the sponge at {rate:.3g} rad/m, faster than "
                              f"{w_max:g} rad/s allows at {MIN_TURN_SPEED_MPS} m/s: give it its own wipe")
    done = 0.0
    for piece, length in zip(pieces, lengths, strict=True):
        per_m = _turn_rate(turns, vertex_m, done, total)
        _wipe_piece(run, piece, z, _orientation(turns, vertex_m, rot, done, total), f_set,
                    _piece_profile(piece, limits, per_m), post, f_fric)
        done += length
    goal = np.array((pts[-1][0], pts[-1][1], z))
    hold = CartesianTarget.trusted(goal, rot, force_n=f_set, posture_q=post)
    for _ in range(int(math.ceil(settle_timeout_s / run.dt))):
        if (math.hypot(*(goal[:2] - run.state.tip_position_m[:2])) < settle_tol_m
                and run.pose_error(goal, rot)[1] < settle_tol_deg):
            break
        run.step(hold, record_force=True)
    return run.finish(goal, rot)


def _without_repeats(pts: np.ndarray) -> np.ndarray:
    """The polyline (M, 2) without vertices equal to the one before them."""
    step = np.hypot(*np.diff(pts, axis=0).T)
    return pts[np.concatenate(([True], step > 1e-12))]


MIN_TURN_SPEED_MPS = 0.01
"""Slowest sliding speed a turn along the path may impose; a shorter path turns in place first [m/s]."""

Orientation = Callable[[float, float], tuple[np.ndarray, np.ndarray]]
"""``orientation(s, ds) -> (rotation, angular velocity [rad/s])`` at arc length ``s`` [m] of a
piece, sliding at ``ds`` [m/s]."""


class _SlideLimits(NamedTuple):
    """The wipe skill's limits on sliding.

    Speed [m/s], acceleration [m/s^2], jerk [m/s^3], sideways acceleration [m/s^2], angular
    speed [rad/s].
    """

    speed_mps: float
    accel_mps2: float
    jerk_mps3: float
    lateral_accel_mps2: float
    angular_speed_radps: float


PROFILE_STEP_M = 0.002
"""Longest arc-length step of a wipe piece's speed profile grid [m]."""


def _piece_profile(
    pts: np.ndarray, limits: _SlideLimits, turn_rate: Callable[[np.ndarray], np.ndarray]
) -> PathProfile:
    """The speed profile of one polyline piece (corners rounded) within the sliding limits.

    The grid holds every vertex and points at most :data:`PROFILE_STEP_M` apart; at a
    vertex turning by angle a between segments of lengths l0, l1 the path's curvature is
    a / ((l0 + l1) / 2) (1 / r on a rounded corner's arc), and the speed there at most
    sqrt(lateral_accel / curvature); ``turn_rate(s)`` [rad/m] bounds it to
    ``angular_speed / turn_rate`` where the sponge turns.
    """
    seg_len = np.hypot(*np.diff(pts, axis=0).T)
    cum = np.concatenate(([0.0], np.cumsum(seg_len)))
    n_sub = np.maximum(1, np.ceil(seg_len / PROFILE_STEP_M)).astype(int)
    first = np.concatenate(([0], np.cumsum(n_sub)))  # grid index of each vertex
    grid = np.concatenate([cum[i] + seg_len[i] * np.arange(n) / n for i, n in enumerate(n_sub)] + [cum[-1:]])
    v_lim = np.full(len(grid), limits.speed_mps)
    curvature = np.abs(vertex_curvature(pts))
    v_lim[first] = np.minimum(v_lim[first], np.sqrt(limits.lateral_accel_mps2 / np.maximum(curvature, 1e-12)))
    rate = turn_rate(grid)
    v_lim = np.minimum(v_lim, limits.angular_speed_radps / np.maximum(rate, 1e-12))
    return path_profile(grid, v_lim, limits.accel_mps2, limits.jerk_mps3)


def _turn_rate(
    turns: list[Turn], vertex_m: np.ndarray, done_m: float, total_m: float
) -> Callable[[np.ndarray], np.ndarray]:
    """How fast the sponge turns per metre slid at arc lengths ``s`` of a piece [rad/m].

    The piece starts ``done_m`` into a path of ``total_m``; see :func:`_orientation`.
    """
    if total_m <= 0.0 or all(t.angle_rad <= 1e-6 for t in turns):
        return lambda s: np.zeros(len(s))
    scale = float(vertex_m[-1]) / total_m
    spans = np.diff(vertex_m)
    per_m = np.array([t.angle_rad for t in turns]) / np.maximum(spans, 1e-12) * scale

    def at(s: np.ndarray) -> np.ndarray:
        u = np.minimum((done_m + s) * scale, float(vertex_m[-1]))
        k = np.minimum(np.searchsorted(vertex_m, u, side="right") - 1, len(turns) - 1)
        return per_m[k]

    return at


def _orientation(
    turns: list[Turn], vertex_m: np.ndarray, rot: np.ndarray, done_m: float, total_m: float
) -> Orientation:
    """The sponge's orientation along a piece that starts ``done_m`` into a path of ``total_m``.

    ``turns[k]`` runs from vertex k to k + 1 of the path before its corners were rounded,
    at arc lengths ``vertex_m`` [m]; the rounded path's arc length is scaled onto that one
    (rounding shortens each corner by well under a millimetre). With ``total_m`` = 0 or no
    turn the sponge holds ``rot``.
    """
    if total_m <= 0.0 or all(t.angle_rad <= 1e-6 for t in turns):
        return lambda s, ds: (rot, np.zeros(3))
    scale = float(vertex_m[-1]) / total_m
    last = len(turns) - 1

    def at(s: float, ds: float) -> tuple[np.ndarray, np.ndarray]:
        u = min((done_m + s) * scale, float(vertex_m[-1]))
        k = min(int(np.searchsorted(vertex_m, u, side="right")) - 1, last)
        span = float(vertex_m[k + 1] - vertex_m[k])
        if span <= 1e-12:
            return turns[k].r1, np.zeros(3)
        turn = turns[k]
        return turn.rotation((u - float(vertex_m[k])) / span), turn.angular_velocity(ds * scale / span)

    return at


def _turn_in_place(run: SkillRun, p: np.ndarray, turn: Turn, f_set: float, post: np.ndarray | None) -> None:
    """Turn along ``turn`` on its own clock while pressing at ``p``."""
    for k in range(1, int(math.ceil(turn.duration_s / run.dt)) + 1):
        r_t, w_t = turn.at(k * run.dt)
        run.step(
            CartesianTarget.trusted(p, r_t, angular_velocity_radps=w_t, force_n=f_set, posture_q=post),
            record_force=True,
        )


def _wipe_piece(
    run: SkillRun,
    pts: np.ndarray,
    z: float,
    orientation: Orientation,
    f_set: float,
    profile: PathProfile,
    post: np.ndarray | None,
    f_fric: float,
) -> None:
    """Slide along one polyline piece with the speed ``profile``, pressing ``f_set``.

    ``f_fric`` [N] is the expected sliding friction, fed forward along the path direction;
    the feed-forward acceleration is the profile's along the path plus the centripetal
    ``v^2 k`` across it (``k`` the curvature of the segment, the mean of its ends').
    """
    seg = np.diff(pts, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate(([0.0], np.cumsum(seg_len)))
    units = (seg / seg_len[:, None]).tolist()
    k_vertex = vertex_curvature(pts)
    k_seg = (0.5 * (k_vertex[:-1] + k_vertex[1:])).tolist()
    starts = pts[:-1].tolist()
    n_steps = int(math.ceil(profile.duration_s / run.dt))
    last = len(seg_len) - 1
    i = 0
    for k in range(1, n_steps + 1):
        s, ds, dds = profile(k * run.dt)
        while i < last and s > cum[i + 1]:
            i += 1
        ux, uy = units[i]
        a_lat = ds * ds * k_seg[i]
        r = s - float(cum[i])
        ff = f_fric * min(1.0, ds / 0.005)
        rot, w_rot = orientation(s, ds)
        run.step(
            CartesianTarget.trusted(
                np.array((starts[i][0] + r * ux, starts[i][1] + r * uy, z)),
                rot,
                velocity_mps=np.array((ds * ux, ds * uy, 0.0)),
                angular_velocity_radps=w_rot,
                acceleration_mps2=np.array((dds * ux - a_lat * uy, dds * uy + a_lat * ux, 0.0)),
                force_n=f_set,
                posture_q=post,
                force_ff_n=np.array((ff * ux, ff * uy, 0.0)),
            ),
            record_force=True,
        )


def ascend(
    world: WorldInterface,
    controller: HybridController,
    height_m: float,
    *,
    max_speed_mps: float = 0.4,
    release_s: float = 0.1,
    rotation: np.ndarray | None = None,
    position_tol_m: float = 2e-3,
    orientation_tol_deg: float = 1.0,
    speed_tol_mps: float = 5e-3,
    settle_timeout_s: float = 1.0,
    posture_q: np.ndarray | None = None,
    trace_every: int = 10,
    force_n: float | None = None,
    guard: ForceGuard | None = None,
) -> SkillMetrics:
    """Lift the sponge straight up by ``height_m``, leaving contact.

    If the sponge presses on a surface, the force setpoint first ramps from the measured
    force to zero over ``release_s`` (so leaving contact does not kick the arm); then the
    tool rises along a minimum-jerk path and settles like :func:`move_to`.

    Args:
        world: The world the arm acts in.
        controller: The hybrid controller.
        height_m: How far to rise above the current tool position [m] (> 0).
        max_speed_mps: Peak rising speed [m/s].
        release_s: Duration of the force ramp-down [s].
        rotation: Tool orientation to hold; default the current heading, sponge flat.
        position_tol_m: Settling tolerance on position [m].
        orientation_tol_deg: Settling tolerance on orientation [deg].
        speed_tol_mps: Settling tolerance on tool speed [m/s].
        settle_timeout_s: Time allowed after the path to settle [s].
        posture_q: Null-space posture (n_dof,) [rad]; default the joints at the start.
        trace_every: Keep every n-th step in the trace.
        force_n: The force setpoint the sponge was pressing with, for the guard's limit
            [N]; default the measured force at the start.
        guard: The force guard; default :class:`ForceGuard`'s defaults.

    Returns:
        The skill's metrics.

    Raises:
        InvalidArgument: Bad height or speed.
        ExecutionFailed: Still in contact at the top, or not settled in time.
        ForceLimit: The guard tripped (the tool has backed off).
    """
    h = check_positive("height_m", height_m)
    v_max = check_positive("max_speed_mps", max_speed_mps)
    ref = float(controller.measured_force_n) if force_n is None else check_positive("force_n", force_n)
    run = SkillRun(world, controller, "ascend", trace_every=trace_every,
                   guard=ForceGuard() if guard is None else guard, guard_setpoint_n=ref)
    post = check_posture(posture_q, run.state.q, run.state.q.size)
    rot = _held_rotation(run, rotation)
    start = run.state.tip_position_m.copy()
    f0 = run.force_n
    if f0 > 0.0 and release_s > 0.0:
        controller.reset()
        for s in min_jerk_ramp(release_s, run.dt):
            run.step(CartesianTarget.trusted(start, rot, force_n=f0 * (1.0 - s), posture_q=post))
    p0 = run.state.tip_position_m.copy()
    goal = start + np.array((0.0, 0.0, h))
    goal[:2] = start[:2]
    dp = goal - p0
    duration = max(min_jerk_duration_s(norm3(dp), v_max), 0.3)
    for k in range(1, int(math.ceil(duration / run.dt)) + 1):
        s, ds, dds = min_jerk(k * run.dt / duration)
        run.step(
            CartesianTarget.trusted(
                p0 + s * dp, rot, velocity_mps=(ds / duration) * dp,
                acceleration_mps2=(dds / duration**2) * dp, posture_q=post,
            )
        )
    hold = CartesianTarget(goal, rot, posture_q=post)
    return settle(
        run, hold, position_tol_m, orientation_tol_deg, speed_tol_mps, settle_timeout_s,
        out_of_contact=True,
    )


def _held_rotation(run: SkillRun, rotation: np.ndarray | None) -> np.ndarray:
    """The orientation to hold: ``rotation``, or the current heading with the sponge flat."""
    return flat_rotation(run.state.tip_rotation) if rotation is None else check_rotation(rotation)
