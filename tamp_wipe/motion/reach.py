"""The reach map: where the arm can hold the sponge flat at one height.

For the sponge's bottom centre at azimuth ``phi`` about the base's z axis and the sponge's
x axis at ``heading = phi + rel``, the arm reaches the radii ``[inner, outer]`` from the
base axis (an annulus for the iiwa: the elbow's joint limit sets the inner radius, the
stretched arm the outer one). The map holds both radii on a grid over ``phi`` and ``rel``
(periodic, bilinear in between), each computed once by an NLP over the joints (CasADi +
IPOPT): minimise (inner) or maximise (outer) the radial coordinate of the tool, with the
tool on the ray, at the height, flat at the heading, every joint :data:`JOINT_MARGIN_RAD`
inside its limits (a pose at a limit cannot be tracked in contact). Between the two radii
the reach is taken to be whole (true for an arm whose reach along a ray is one interval;
the refinement checks the poses it uses with exact IK anyway).

Maps are cached per robot (a fingerprint of its joints and limits), joint margin and
height: in the process, and on disk under :func:`cache_dir` (about 15 s to build one for
the iiwa on one core, a few kB to keep). This module is the robot-specific half of the project's one reach
test; :mod:`tamp_wipe.motion.footprint` is the sponge's half.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from tamp_wipe.core.cache import cache_dir, write_cached
from tamp_wipe.motion.chain import KinematicChain, robot_chain
from tamp_wipe.motion.ik import sponge_down_rotation
from tamp_wipe.robots import RobotDescription, default_robot

REACH_MARGIN_M = 0.005
"""How far inside the map's radii the planner keeps the sponge centre [m]."""

AZIMUTH_STEP_DEG = 15.0
"""Grid step of the map in azimuth [deg] (24 nodes around the base)."""

HEADING_STEP_DEG = 45.0
"""Grid step of the map in heading relative to the azimuth [deg] (8 nodes)."""

JOINT_MARGIN_RAD = math.radians(2.0)
"""How far inside every joint limit the map's poses stay [rad]. A contact or transit pose at
a limit cannot be tracked: the elbow (J4) at its stop near the base pressed 2x the setpoint
and more, the wrist's roll (J7) at its stop lagged the heading. 2 deg costs about 12 mm of
inner radius at the table."""

ROT_TOL_DEG = 0.5
"""Orientation tolerance of the map's poses [deg]: half the IK's, so the map lies inside what
the IK solves (its positions are exact, the IK's within 1 mm)."""

_VERSION = 1
"""Bumped when the map's algorithm changes (invalidates the disk cache)."""


@dataclass(frozen=True, eq=False)
class ReachMap:
    """Radial reach of the flat sponge's centre at one height.

    Attributes:
        z_m: Height of the sponge's bottom face [m].
        inner_m: Smallest radius from the base axis per (azimuth, relative heading)
            node, (A, H) [m]; NaN where the arm cannot hold the sponge flat on that ray.
        outer_m: Largest radius per node, (A, H) [m]; NaN likewise.

    The azimuth nodes are ``-pi + 2 pi i / A``, the relative-heading nodes ``2 pi j / H``.
    """

    z_m: float
    inner_m: np.ndarray
    outer_m: np.ndarray

    def __post_init__(self) -> None:
        """Freeze the arrays."""
        for a in (self.inner_m, self.outer_m):
            a.setflags(write=False)

    def limits(self, xy_m: np.ndarray, heading_rad: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Inner and outer reach radii on the rays through ``xy_m`` at the sponge headings.

        Args:
            xy_m: Sponge centres (N, 2) or (2,) [m].
            heading_rad: Headings of the sponge's x axis (N,) or one for all [rad].

        Returns:
            (inner (N,), outer (N,)) [m], NaN where the map has no reach.
        """
        xy = np.atleast_2d(np.asarray(xy_m, dtype=float))
        az = np.arctan2(xy[:, 1], xy[:, 0])
        rel = np.asarray(heading_rad, dtype=float) - az
        return _bilinear(self.inner_m, az, rel), _bilinear(self.outer_m, az, rel)

    def clearance_m(self, xy_m: np.ndarray, heading_rad: np.ndarray | float) -> np.ndarray:
        """How far inside the reach each centre lies, radially (negative outside, -inf without reach) [m]."""
        xy = np.atleast_2d(np.asarray(xy_m, dtype=float))
        if xy.shape[0] == 1 and np.ndim(heading_rad) == 0:  # one point: plain floats are faster
            x, y = float(xy[0, 0]), float(xy[0, 1])
            az = math.atan2(y, x)
            rel = float(heading_rad) - az
            rho = math.hypot(x, y)
            c = min(rho - _bilinear_one(self.inner_m, az, rel), _bilinear_one(self.outer_m, az, rel) - rho)
            return np.array([-np.inf if math.isnan(c) else c])
        inner, outer = self.limits(xy, heading_rad)
        rho = np.hypot(xy[:, 0], xy[:, 1])
        out = np.minimum(rho - inner, outer - rho)
        return np.where(np.isnan(out), -np.inf, out)

    def contains(
        self, xy_m: np.ndarray, heading_rad: np.ndarray | float, margin_m: float = REACH_MARGIN_M
    ) -> np.ndarray:
        """Whether the sponge centre can be held flat at each point, ``margin_m`` inside the reach.

        Returns:
            (N,) bool.
        """
        return self.clearance_m(xy_m, heading_rad) >= margin_m

    def project(
        self, xy_m: np.ndarray, heading_rad: np.ndarray | float, margin_m: float = REACH_MARGIN_M
    ) -> np.ndarray:
        """The points moved along their ray to ``margin_m`` inside the reach (kept where none).

        Returns:
            (N, 2) [m].
        """
        xy = np.atleast_2d(np.asarray(xy_m, dtype=float))
        inner, outer = self.limits(xy, heading_rad)
        rho = np.hypot(xy[:, 0], xy[:, 1])
        lo, hi = inner + margin_m, outer - margin_m
        ok = ~np.isnan(lo) & (lo <= hi) & (rho > 1e-9)
        target = np.where(ok, np.clip(rho, np.where(ok, lo, 0.0), np.where(ok, hi, 0.0)), rho)
        scale = np.where(ok, target / np.maximum(rho, 1e-9), 1.0)
        return xy * scale[:, None]


def _bilinear_one(grid: np.ndarray, az: float, rel: float) -> float:
    """:func:`_bilinear` at one point."""
    n_a, n_h = grid.shape
    fa = ((az + math.pi) % (2 * math.pi)) / (2 * math.pi) * n_a
    fh = (rel % (2 * math.pi)) / (2 * math.pi) * n_h
    ia, ih = int(fa) % n_a, int(fh) % n_h
    wa, wh = fa - int(fa), fh - int(fh)
    ja, jh = (ia + 1) % n_a, (ih + 1) % n_h
    return float(
        grid[ia, ih] * (1 - wa) * (1 - wh) + grid[ja, ih] * wa * (1 - wh)
        + grid[ia, jh] * (1 - wa) * wh + grid[ja, jh] * wa * wh
    )


def _bilinear(grid: np.ndarray, az: np.ndarray, rel: np.ndarray) -> np.ndarray:
    """Periodic bilinear interpolation of ``grid`` (A, H) at azimuths and relative headings."""
    n_a, n_h = grid.shape
    fa = np.mod(az + math.pi, 2 * math.pi) / (2 * math.pi) * n_a
    fh = np.mod(rel, 2 * math.pi) / (2 * math.pi) * n_h
    ia, ih = np.floor(fa).astype(int) % n_a, np.floor(fh).astype(int) % n_h
    wa, wh = fa - np.floor(fa), fh - np.floor(fh)
    ja, jh = (ia + 1) % n_a, (ih + 1) % n_h
    return (
        grid[ia, ih] * (1 - wa) * (1 - wh)
        + grid[ja, ih] * wa * (1 - wh)
        + grid[ia, jh] * (1 - wa) * wh
        + grid[ja, jh] * wa * wh
    )


class _RadialExtreme:
    """The NLP behind the map: the extreme radius of the flat tool on a ray at a height."""

    def __init__(self, chain: KinematicChain, margin_rad: float) -> None:
        self.chain = chain
        self.margin_rad = float(margin_rad)
        n = chain.n_dof
        q = ca.SX.sym("q", n)
        par = ca.SX.sym("par", 4 + 9)  # z, cos phi, sin phi, sign, R_target (column-major)
        p, R = chain.casadi_fk_expr(q)
        c, s, sign = par[1], par[2], par[3]
        R_t = ca.reshape(par[4:13], 3, 3)
        nlp = {
            "x": q,
            "p": par,
            "f": -sign * (c * p[0] + s * p[1]),
            "g": ca.vertcat(-s * p[0] + c * p[1], p[2] - par[0], 3.0 - ca.trace(R_t.T @ R)),
        }
        opts: dict[str, Any] = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": 300,
            "ipopt.tol": 1e-9,
        }
        self.solver = ca.nlpsol("reach_extreme", "ipopt", nlp, opts)
        self.rot_bound = 2.0 * (1.0 - math.cos(math.radians(ROT_TOL_DEG)))

    def solve(
        self, z_m: float, phi: float, heading: float, outward: bool, x0: np.ndarray
    ) -> tuple[float, np.ndarray] | None:
        """(radius [m], q [rad]) of the extreme pose, or None when IPOPT finds no feasible one."""
        R_t = sponge_down_rotation(heading)
        par = np.concatenate(([z_m, math.cos(phi), math.sin(phi), 1.0 if outward else -1.0],
                              R_t.reshape(-1, order="F")))
        lo, hi = self.chain.lower_rad + self.margin_rad, self.chain.upper_rad - self.margin_rad
        sol = self.solver(x0=np.clip(x0, lo, hi), p=par, lbx=lo, ubx=hi,
                          lbg=[-1e-6, -1e-6, -np.inf], ubg=[1e-6, 1e-6, self.rot_bound])
        q = np.clip(np.asarray(sol["x"]).reshape(-1), lo, hi)
        T = self.chain.fk(q)
        radial = math.cos(phi) * T[0, 3] + math.sin(phi) * T[1, 3]
        perp = -math.sin(phi) * T[0, 3] + math.cos(phi) * T[1, 3]
        cos_angle = 0.5 * (float(np.trace(R_t.T @ T[:3, :3])) - 1.0)
        feasible = (
            abs(perp) < 1e-4 and abs(T[2, 3] - z_m) < 1e-4 and radial > 0.0
            and cos_angle >= math.cos(math.radians(ROT_TOL_DEG)) - 1e-6
        )
        return (radial, q) if feasible else None


def build_reach_map(
    z_m: float,
    robot: RobotDescription | None = None,
    *,
    azimuth_step_deg: float = AZIMUTH_STEP_DEG,
    heading_step_deg: float = HEADING_STEP_DEG,
    joint_margin_rad: float | None = None,
) -> ReachMap:
    """Compute the reach map at height ``z_m`` (no cache; see :func:`reach_map`).

    Each node's NLP starts from the neighbouring node's solution (azimuths from 0 outward),
    the first from the robot's ``nominal_q`` turned to the azimuth; a node whose
    NLP ends infeasible from both starts has no reach (NaN).

    Args:
        z_m: Height of the sponge's bottom face [m].
        robot: The arm (default :func:`~tamp_wipe.robots.default_robot`).
        azimuth_step_deg: Grid step in azimuth; must divide 360 [deg].
        heading_step_deg: Grid step in relative heading; must divide 360 [deg].
        joint_margin_rad: How far inside every joint limit the poses stay; default
            :data:`JOINT_MARGIN_RAD` [rad].
    """
    robot = robot if robot is not None else default_robot()
    chain = robot_chain(robot)
    nlp = _RadialExtreme(chain, JOINT_MARGIN_RAD if joint_margin_rad is None else joint_margin_rad)
    n_a, n_h = round(360.0 / azimuth_step_deg), round(360.0 / heading_step_deg)
    grids = {False: np.full((n_a, n_h), np.nan), True: np.full((n_a, n_h), np.nan)}
    qs: dict[tuple[bool, int, int], np.ndarray] = {}
    seed0 = np.array(robot.nominal_q, dtype=float)
    zero = n_a // 2  # the node at azimuth 0
    order = list(dict.fromkeys((zero + s * k) % n_a for k in range(n_a) for s in (1, -1)))

    def better(outward: bool, a: float, b: float) -> bool:
        return math.isnan(b) or (a > b if outward else a < b)

    def attempt(outward: bool, i: int, j: int, x0: np.ndarray) -> bool:
        phi = -math.pi + 2 * math.pi * i / n_a
        found = nlp.solve(z_m, phi, phi + 2 * math.pi * j / n_h, outward, x0)
        if found is None:
            return False
        if not better(outward, found[0] + (1e-6 if outward else -1e-6), grids[outward][i, j]):
            return False
        grids[outward][i, j], qs[(outward, i, j)] = found
        return True

    for outward in (False, True):
        for k, i in enumerate(order):
            for j in range(n_h):
                turned = seed0.copy()
                turned[0] += -math.pi + 2 * math.pi * i / n_a
                prev = qs.get((outward, order[k - 2], j)) if k >= 2 else None  # same side, one step in
                for x0 in ([prev] if prev is not None else []) + [turned]:
                    if attempt(outward, i, j, x0):
                        break
        # IPOPT can stop in a local extreme: start again from every neighbour that did better.
        for _ in range(4):
            changed = False
            for i in range(n_a):
                for j in range(n_h):
                    for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                        ni, nj = (i + di) % n_a, (j + dj) % n_h
                        q_n = qs.get((outward, ni, nj))
                        if q_n is None:
                            continue
                        ahead = grids[outward][ni, nj] - (1e-4 if outward else -1e-4)
                        if better(outward, ahead, grids[outward][i, j]):
                            changed |= attempt(outward, i, j, q_n)
            if not changed:
                break
    inner, outer = grids[False], grids[True]
    bad = np.isnan(inner) | np.isnan(outer) | (inner > outer)
    inner[bad] = np.nan
    outer[bad] = np.nan
    return ReachMap(float(z_m), inner, outer)


def chain_fingerprint(chain: KinematicChain) -> str:
    """A hash of what the reach depends on: every joint's kind, origin, axis and limits."""
    h = hashlib.sha256()
    for j in chain.joints:
        h.update(f"{j.kind}|{j.lower_rad!r}|{j.upper_rad!r}|".encode())
        h.update(np.round(np.asarray(j.origin, dtype=float), 9).tobytes())
        h.update(np.round(np.asarray(j.axis, dtype=float), 9).tobytes())
    return h.hexdigest()


def reach_map(z_m: float, robot: RobotDescription | None = None) -> ReachMap:
    """The reach map at height ``z_m`` (rounded to 0.1 mm), from the caches or built once.

    Args:
        z_m: Height of the sponge's bottom face [m].
        robot: The arm (default :func:`~tamp_wipe.robots.default_robot`).
    """
    robot = robot if robot is not None else default_robot()
    return _cached_map(round(float(z_m), 4), robot, JOINT_MARGIN_RAD)


@lru_cache(maxsize=32)
def _cached_map(z_m: float, robot: RobotDescription, margin_rad: float) -> ReachMap:
    chain = robot_chain(robot)
    key = hashlib.sha256(
        f"{_VERSION}|{z_m:.4f}|{AZIMUTH_STEP_DEG}|{HEADING_STEP_DEG}|{ROT_TOL_DEG}|{margin_rad!r}|"
        f"{chain_fingerprint(chain)}|{np.round(robot.nominal_q, 9).tobytes().hex()}".encode()
    ).hexdigest()[:20]
    folder = cache_dir()
    path = folder / f"reach-{key}.npz" if folder is not None else None
    if path is not None and path.is_file():
        try:
            with np.load(path) as data:
                return ReachMap(float(data["z_m"]), np.array(data["inner_m"]), np.array(data["outer_m"]))
        except (OSError, ValueError, KeyError):
            pass  # a damaged file: build the map again and replace it
    m = build_reach_map(z_m, robot, joint_margin_rad=margin_rad)
    if path is not None:
        _save(path, m)
    return m


def _save(path: Path, m: ReachMap) -> None:
    """Write the map to the disk cache (atomically; an unwritable cache is skipped)."""
    write_cached(path, lambda fh: np.savez(fh, z_m=m.z_m, inner_m=m.inner_m, outer_m=m.outer_m))
