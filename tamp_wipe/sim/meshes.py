"""Unit meshes with texture coordinates for the table and the plates (Wavefront OBJ text).

pybullet's TinyRenderer shows a ``GEOM_BOX`` face textured as one colour, so the table and the
plates are drawn as meshes whose top face spans the whole texture: u along +x, v along +y.
Every other face maps to texture coordinate ``(SIDE_UV, SIDE_UV)``, i.e. the texel of the
map's first row and column (a plate map's corner, which lies outside the disk).

The shipped files ``assets/unit_box_uv.obj`` and ``assets/unit_cylinder_uv.obj`` are the
output of :func:`unit_box_obj` and :func:`unit_cylinder_obj`; scale them with ``meshScale``.
"""

from __future__ import annotations

import math

from tamp_wipe import ASSETS_DIR

SIDE_UV = 0.0005
"""Texture coordinate of all faces except the top (inside the first texel up to 2000 px)."""

UNIT_BOX_OBJ = ASSETS_DIR / "unit_box_uv.obj"
"""A 1 x 1 x 1 box centred at the origin; top face textured over [0, 1]^2."""

UNIT_CYLINDER_OBJ = ASSETS_DIR / "unit_cylinder_uv.obj"
"""A cylinder of radius 1 and height 1 centred at the origin; top disk textured."""


class _Obj:
    def __init__(self, header: str) -> None:
        self.lines = [f"# {header}"]
        self.nv = 0
        self.nt = 0
        self.nn = 0

    def vertex(self, xyz: tuple[float, float, float], uv: tuple[float, float]) -> tuple[int, int]:
        self.lines.append("v {:.6f} {:.6f} {:.6f}".format(*xyz))
        self.lines.append("vt {:.6f} {:.6f}".format(*uv))
        self.nv += 1
        self.nt += 1
        return self.nv, self.nt

    def normal(self, n: tuple[float, float, float]) -> int:
        self.lines.append("vn {:.6f} {:.6f} {:.6f}".format(*n))
        self.nn += 1
        return self.nn

    def face(self, *corners: tuple[int, int, int]) -> None:
        self.lines.append("f " + " ".join(f"{v}/{t}/{n}" for v, t, n in corners))

    def text(self) -> str:
        return "\n".join(self.lines) + "\n"


def unit_box_obj() -> str:
    """OBJ text of the unit box (top face z = +0.5 textured over the full texture)."""
    o = _Obj("tamp-wipe unit box, top face UV [0,1]^2 (u = +x, v = +y); other faces at one texel")
    h = 0.5
    s = (SIDE_UV, SIDE_UV)
    faces = [
        ((0, 0, 1), [(-h, -h, h), (h, -h, h), (h, h, h), (-h, h, h)], True),
        ((0, 0, -1), [(-h, -h, -h), (-h, h, -h), (h, h, -h), (h, -h, -h)], False),
        ((1, 0, 0), [(h, -h, -h), (h, h, -h), (h, h, h), (h, -h, h)], False),
        ((-1, 0, 0), [(-h, -h, -h), (-h, -h, h), (-h, h, h), (-h, h, -h)], False),
        ((0, 1, 0), [(-h, h, -h), (-h, h, h), (h, h, h), (h, h, -h)], False),
        ((0, -1, 0), [(-h, -h, -h), (h, -h, -h), (h, -h, h), (-h, -h, h)], False),
    ]
    for normal, quad, top in faces:
        n = o.normal(normal)
        ids = [o.vertex(v, (v[0] + h, v[1] + h) if top else s) for v in quad]
        a, b, c, d = ((v, t, n) for v, t in ids)
        o.face(a, b, c)
        o.face(a, c, d)
    return o.text()


def unit_box_sides_obj() -> str:
    """OBJ text of the unit box without its top face (every vertex at texel SIDE_UV).

    The table is drawn as this box plus :func:`unit_quad_obj` tiles on top, so that a wipe
    re-uploads only the tiles it changed.
    """
    o = _Obj("tamp-wipe unit box without the top face; all faces at one texel")
    h = 0.5
    s = (SIDE_UV, SIDE_UV)
    faces = [
        ((0, 0, -1), [(-h, -h, -h), (-h, h, -h), (h, h, -h), (h, -h, -h)]),
        ((1, 0, 0), [(h, -h, -h), (h, h, -h), (h, h, h), (h, -h, h)]),
        ((-1, 0, 0), [(-h, -h, -h), (-h, -h, h), (-h, h, h), (-h, h, -h)]),
        ((0, 1, 0), [(-h, h, -h), (-h, h, h), (h, h, h), (h, h, -h)]),
        ((0, -1, 0), [(-h, -h, -h), (h, -h, -h), (h, -h, h), (-h, -h, h)]),
    ]
    for normal, quad in faces:
        n = o.normal(normal)
        ids = [o.vertex(v, s) for v in quad]
        a, b, c, d = ((v, t, n) for v, t in ids)
        o.face(a, b, c)
        o.face(a, c, d)
    return o.text()


def unit_quad_obj() -> str:
    """OBJ text of a unit square in the z = 0 plane facing +z, UV [0, 1]^2 (u = +x, v = +y)."""
    o = _Obj("tamp-wipe unit quad z=0 facing +z, UV [0,1]^2 (u = +x, v = +y)")
    n = o.normal((0.0, 0.0, 1.0))
    h = 0.5
    ids = [o.vertex((x, y, 0.0), (x + h, y + h)) for x, y in ((-h, -h), (h, -h), (h, h), (-h, h))]
    a, b, c, d = ((v, t, n) for v, t in ids)
    o.face(a, b, c)
    o.face(a, c, d)
    return o.text()


def unit_cylinder_obj(segments: int = 96) -> str:
    """OBJ text of the unit cylinder (radius 1, height 1; top disk z = +0.5 textured)."""
    o = _Obj(
        "tamp-wipe unit cylinder r=1 h=1, top disk UV ((x+1)/2, (y+1)/2); other faces at one texel"
    )
    h = 0.5
    s = (SIDE_UV, SIDE_UV)
    ring = [
        (math.cos(2 * math.pi * i / segments), math.sin(2 * math.pi * i / segments))
        for i in range(segments)
    ]
    up = o.normal((0.0, 0.0, 1.0))
    c_top = o.vertex((0.0, 0.0, h), (0.5, 0.5))
    top = [o.vertex((x, y, h), (0.5 * (x + 1), 0.5 * (y + 1))) for x, y in ring]
    for i in range(segments):
        a, b = top[i], top[(i + 1) % segments]
        o.face((*c_top, up), (*a, up), (*b, up))
    down = o.normal((0.0, 0.0, -1.0))
    c_bot = o.vertex((0.0, 0.0, -h), s)
    bot = [o.vertex((x, y, -h), s) for x, y in ring]
    for i in range(segments):
        a, b = bot[i], bot[(i + 1) % segments]
        o.face((*c_bot, down), (*b, down), (*a, down))
    side_top = [o.vertex((x, y, h), s) for x, y in ring]
    side_bot = [o.vertex((x, y, -h), s) for x, y in ring]
    normals = [o.normal((x, y, 0.0)) for x, y in ring]
    for i in range(segments):
        j = (i + 1) % segments
        v0 = (*side_bot[i], normals[i])
        v1 = (*side_bot[j], normals[j])
        v2 = (*side_top[j], normals[j])
        v3 = (*side_top[i], normals[i])
        o.face(v0, v1, v2)
        o.face(v0, v2, v3)
    return o.text()


def write_assets() -> None:
    """Regenerate the shipped OBJ files (run once when the generators change)."""
    UNIT_BOX_OBJ.write_text(unit_box_obj(), encoding="utf-8")
    UNIT_CYLINDER_OBJ.write_text(unit_cylinder_obj(), encoding="utf-8")


if __name__ == "__main__":
    write_assets()
