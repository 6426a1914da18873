"""The sponge's contact with table and plates, the Preston wear it causes, arm collisions.

After every physics step :meth:`SpongeWear.step` reads the real contact points between the
sponge and each surface, sums their normal forces, takes the sponge's rigid-body velocity
relative to the surface, and wears the surface's :class:`~tamp_wipe.sim.dirt_map.DirtMap`
under the sponge's footprint by Preston's law (the coefficient times the sponge's
efficiency, see :mod:`tamp_wipe.sim.sponge_load`). Sliding slower than
:attr:`SpongeWear.stiction_speed_mps` anywhere under the footprint wears nothing.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import cast

import numpy as np

from tamp_wipe.core.scene import TABLE, Scene
from tamp_wipe.core.state import SpongeContact
from tamp_wipe.sim._bullet import pybullet as p
from tamp_wipe.sim.arm import Arm
from tamp_wipe.sim.dirt_map import Corners, DirtMap
from tamp_wipe.sim.layout import STICTION_SPEED_MPS
from tamp_wipe.sim.sponge_load import SpongeLoad

NO_CONTACT = SpongeContact(0.0, None, 0.0, np.full(3, np.nan))
"""What a step without sponge contact returns (its point is read-only)."""
NO_CONTACT.point_m.setflags(write=False)

_ZERO3 = (0.0, 0.0, 0.0)

SurfacePose = tuple[
    tuple[float, ...], tuple[float, ...] | None, tuple[float, ...], tuple[float, ...],
    tuple[float, ...],
]
"""(origin, R row-major or None for identity, com, v_com, w) of a surface's frame."""


def _cross(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float]:
    """Cross product of two 3-tuples (much cheaper than numpy for one pair)."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


class SpongeWear:
    """Sponge contact forces per surface and the wear of each touched dirt map.

    Attributes:
        stiction_speed_mps: Sliding below this speed wears no dirt (see
            :data:`~tamp_wipe.sim.layout.STICTION_SPEED_MPS`) [m/s].
    """

    def __init__(
        self,
        cid: int,
        scene: Scene,
        *,
        table_id: int,
        plate_ids: Mapping[str, int],
        basin_ids: Mapping[str, int],
        maps: Mapping[str, DirtMap],
        timestep_s: float,
        sponge_link: int,
    ) -> None:
        """Set up the contact model of one world.

        Args:
            cid: pybullet physics client id.
            scene: The scene (table height, plate heights, sponge size, dirt model).
            table_id: Body id of the table.
            plate_ids: Plate name -> body id.
            basin_ids: Basin name -> body id.
            maps: Surface name -> its dirt map (worn in place).
            timestep_s: Physics time step [s].
            sponge_link: The arm's pybullet link index of the sponge.
        """
        self._cid = cid
        self._sponge_link = sponge_link
        self._table_top_z_m = scene.table.top_z_m
        self._plate_ids = dict(plate_ids)
        self._plate_half_h = {pl.name: 0.5 * pl.height_m for pl in scene.plates}
        self._maps = maps
        self._timestep_s = timestep_s
        self._preston_k = scene.dirt_model.preston_k(scene.sponge)
        sx, sy = scene.sponge.size_m[0], scene.sponge.size_m[1]
        self._footprint_local = ((-sx / 2, -sy / 2), (sx / 2, -sy / 2), (sx / 2, sy / 2),
                                 (-sx / 2, sy / 2))
        self._half_diag = 0.5 * math.hypot(sx, sy)
        self.stiction_speed_mps = STICTION_SPEED_MPS
        self._surface_of_body = {table_id: TABLE}
        self._surface_of_body.update({b: n for n, b in plate_ids.items()})
        self._obstacle_of_body = dict(self._surface_of_body)
        self._obstacle_of_body.update({b: n for n, b in basin_ids.items()})

    def _surface_pose(self, surface: str) -> SurfacePose:
        """(origin, R row-major or None for identity, com, v_com, w) of a surface's frame.

        The frame sits at the centre of the surface's top with the body's axes.
        """
        if surface == TABLE:
            o = (0.0, 0.0, self._table_top_z_m)
            return o, None, o, _ZERO3, _ZERO3
        cid = self._cid
        body = self._plate_ids[surface]
        com, quat = p.getBasePositionAndOrientation(body, physicsClientId=cid)
        v, w = p.getBaseVelocity(body, physicsClientId=cid)
        r = p.getMatrixFromQuaternion(quat, physicsClientId=cid)
        hh = self._plate_half_h[surface]
        o = (com[0] + r[2] * hh, com[1] + r[5] * hh, com[2] + r[8] * hh)
        return o, r, com, v, w

    def step(self, arm: Arm, load: SpongeLoad) -> SpongeContact:
        """Sum the sponge's contact forces per surface now and wear each touched map.

        Args:
            arm: The arm (its contact points and tool frame now).
            load: The sponge's load (its efficiency scales Preston's coefficient).

        Returns:
            The sponge's contact during the step just taken.
        """
        cps = arm.contact_points()
        if not cps:
            return NO_CONTACT
        acc: dict[str, list[float]] = {}  # surface -> [force, force-weighted x, y, z]
        surface_of = self._surface_of_body
        for c in cps:
            fn = c[9]
            if fn <= 0.0 or c[3] != self._sponge_link:
                continue
            name = surface_of.get(c[2])
            if name is None:
                continue
            pb = c[6]
            a = acc.get(name)
            if a is None:
                acc[name] = [fn, fn * pb[0], fn * pb[1], fn * pb[2]]
            else:
                a[0] += fn
                a[1] += fn * pb[0]
                a[2] += fn * pb[1]
                a[3] += fn * pb[2]
        if not acc:
            return NO_CONTACT
        k = self._preston_k
        if load.finite_capacity:
            k *= load.efficiency_applied()
        ls, r_tip = arm.tip_state()
        tip, v_tip, w_tip = ls[4], ls[6], ls[7]
        corners_w = [
            (tip[0] + r_tip[0] * lx + r_tip[1] * ly, tip[1] + r_tip[3] * lx + r_tip[4] * ly,
             tip[2] + r_tip[6] * lx + r_tip[7] * ly)
            for lx, ly in self._footprint_local
        ]
        total = 0.0
        main, main_f, speed_main = "", -1.0, 0.0
        px = py = pz = 0.0
        for name, (fn, mx, my, mz) in acc.items():
            o, r, com, v_com, w_s = self._surface_pose(name)
            # Rigid-body velocity of the sponge relative to the surface, at the surface origin:
            # v_tip + w_tip x (o - tip) - v_com - w_s x (o - com); relative spin w_tip - w_s.
            a1 = _cross(w_tip, (o[0] - tip[0], o[1] - tip[1], o[2] - tip[2]))
            a2 = _cross(w_s, (o[0] - com[0], o[1] - com[1], o[2] - com[2]))
            vo = (v_tip[0] + a1[0] - v_com[0] - a2[0], v_tip[1] + a1[1] - v_com[1] - a2[1],
                  v_tip[2] + a1[2] - v_com[2] - a2[2])
            wr = (w_tip[0] - w_s[0], w_tip[1] - w_s[1], w_tip[2] - w_s[2])
            cx, cy, cz = mx / fn, my / fn, mz / fn
            if r is None:
                vx, vy, yaw = vo[0], vo[1], wr[2]
                corners = tuple((x - o[0], y - o[1]) for x, y, _ in corners_w)
                lx, ly = cx - o[0], cy - o[1]
            else:  # the surface frame's axes are the columns of r (row-major 9-tuple)
                vx = r[0] * vo[0] + r[3] * vo[1] + r[6] * vo[2]
                vy = r[1] * vo[0] + r[4] * vo[1] + r[7] * vo[2]
                yaw = r[2] * wr[0] + r[5] * wr[1] + r[8] * wr[2]
                corners = tuple(
                    (r[0] * (x - o[0]) + r[3] * (y - o[1]) + r[6] * (z - o[2]),
                     r[1] * (x - o[0]) + r[4] * (y - o[1]) + r[7] * (z - o[2]))
                    for x, y, z in corners_w
                )
                d = (cx - o[0], cy - o[1], cz - o[2])
                lx = r[0] * d[0] + r[3] * d[1] + r[6] * d[2]
                ly = r[1] * d[0] + r[4] * d[1] + r[7] * d[2]
            # Fastest point of the footprint relative to the surface; below the stiction
            # speed the sponge is stuck (Bullet lets pressed contacts creep slowly).
            (ax, ay), (bx, by) = corners[0], corners[2]
            xm, ym = 0.5 * (ax + bx), 0.5 * (ay + by)
            fastest = math.hypot(vx - yaw * ym, vy + yaw * xm) + abs(yaw) * self._half_diag
            if fastest >= self.stiction_speed_mps and k > 0.0:
                self._maps[name].wipe_step(
                    cast(Corners, corners), fn, vx, vy, yaw, self._timestep_s, k
                )
            total += fn
            px += mx
            py += my
            pz += mz
            if fn > main_f:
                main, main_f = name, fn
                speed_main = math.hypot(vx - yaw * ly, vy + yaw * lx)
        return SpongeContact(
            float(total), main, float(speed_main), np.array((px / total, py / total, pz / total))
        )

    def arm_collisions(self, arm: Arm) -> list[tuple[str, str]]:
        """(arm link, body) pairs of arm links other than the sponge touching table, plates or basins.

        Args:
            arm: The arm (its contact points now and link names).

        Returns:
            Sorted unique pairs.
        """
        out = set()
        link_names = arm.link_names
        for c in arm.contact_points():
            if c[3] == self._sponge_link or c[8] > 0.0:
                continue
            name = self._obstacle_of_body.get(c[2])
            if name is not None:
                out.add((link_names.get(c[3], str(c[3])), name))
        return sorted(out)
