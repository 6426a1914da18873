"""The surfaces' textures: dirt maps drawn into images and uploaded to pybullet, lazily.

TinyRenderer in DIRECT mode only sees textures loaded from files, so every upload of a changed
map writes an image file to a private temporary folder and loads it; pybullet keeps each
loaded texture until the client disconnects. The table top is therefore drawn as tiles
(:data:`~tamp_wipe.sim.layout.TABLE_TILE_CELLS` cells square, see
:func:`~tamp_wipe.sim.bodies.build_table_top`): an update after a wipe reloads only the tiles
it touched (a few 50 x 50 images instead of the 400 x 400 map, 7 kB each), and tiles whose
image was loaded before reuse it. Plates are one texture each.
"""

from __future__ import annotations

import hashlib
import tempfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from PIL import Image

from tamp_wipe.core.scene import TABLE
from tamp_wipe.sim._bullet import pybullet as p
from tamp_wipe.sim.appearance import Appearance, clean_image, texture_image, wood_grain
from tamp_wipe.sim.bodies import Tile
from tamp_wipe.sim.dirt_map import DirtMap


def clean_images(maps: Mapping[str, DirtMap], appearance: Appearance) -> dict[str, np.ndarray]:
    """Surface name -> its clean look (rows, cols, 3) float in [0, 1], one pixel per cell.

    The table is wood grain with ``appearance.wood``, else its plain colour; plates are
    plain.
    """
    a = appearance
    out = {}
    for name, m in maps.items():
        if name == TABLE and a.wood:
            out[name] = wood_grain(m.shape, a, m.cell_m)
        else:
            out[name] = clean_image(m, a.table_rgb if name == TABLE else a.plate_rgb)
    return out


class Textures:
    """Uploads the textures of the tiles whose dirt changed; owns the temporary folder.

    Attributes:
        folder: The private temporary folder (texture images, meshes); removed on close.
        uploads: Updates that re-uploaded a changed map (one count per map).
        loads: Texture images loaded into pybullet (each stays until the client closes).
    """

    def __init__(self, cid: int, clean: Mapping[str, np.ndarray]) -> None:
        """Make the temporary folder; no tiles yet.

        Args:
            cid: pybullet physics client id.
            clean: Surface name -> clean image (see :func:`clean_images`).
        """
        self._cid = cid
        self._clean = clean
        self._tmp = tempfile.TemporaryDirectory(prefix="tamp_wipe_tex_", ignore_cleanup_errors=True)
        self.folder = Path(self._tmp.name)
        self._tiles: dict[str, list[Tile]] = {}
        self._uploaded: dict[str, int] = {}
        self._shown: dict[str, np.ndarray] = {}
        self._texture_ids: dict[bytes, int] = {}
        self._texture_seq = 0
        self.uploads = 0
        self.loads = 0

    def set_tiles(self, tiles: Mapping[str, list[Tile]]) -> None:
        """Draw each surface's map onto its tiles (each a part of its cells)."""
        self._tiles.update(tiles)

    def close(self) -> None:
        """Delete the temporary folder (idempotent)."""
        self._tmp.cleanup()

    def update(self, maps: Mapping[str, DirtMap], appearance: Appearance) -> None:
        """Upload the textures of the tiles whose dirt changed since their last upload.

        A plate is one tile; the table top is many, so a wipe re-uploads only the few tiles
        it touched (faster, and pybullet keeps every loaded texture until the client
        closes). Tiles whose image was uploaded before (a clean tile, a clean plain table)
        reuse that texture.

        Args:
            maps: Surface name -> its dirt map, every surface having tiles.
            appearance: Colours of dirt and plates.
        """
        cid = self._cid
        a = appearance
        for name, m in maps.items():
            version = m.version
            if self._uploaded.get(name) == version:
                continue
            h = m.thickness
            shown = self._shown.get(name)
            diff = None if shown is None else h != shown
            clean = self._clean[name]
            valid = None if m.valid.all() else m.valid
            changed = False
            for body, shape, r0, r1, c0, c1 in self._tiles[name]:
                if diff is not None and not diff[r0:r1, c0:c1].any():
                    continue
                img = texture_image(
                    h[r0:r1, c0:c1], clean[r0:r1, c0:c1], a,
                    None if valid is None else valid[r0:r1, c0:c1], a.plate_rgb,
                )
                tex = self._texture_id(img)
                p.changeVisualShape(
                    body, -1, shapeIndex=shape, textureUniqueId=tex, physicsClientId=cid
                )
                changed = True
            self._shown[name] = h.copy()
            self._uploaded[name] = version
            if changed:
                self.uploads += 1

    def _texture_id(self, img: np.ndarray) -> int:
        """The texture id of an image (uint8 (rows, cols, 3)), loaded once per content."""
        digest = hashlib.blake2b(img.tobytes(), digest_size=16, key=repr(img.shape).encode()).digest()
        tex = self._texture_ids.get(digest)
        if tex is None:
            self._texture_seq += 1
            # A fresh file name each time: pybullet caches textures by file name. BMP: no
            # compression, 0.6 ms to write and 5 ms to load at 400 x 400 (PNG: 15-30 + 10).
            path = self.folder / f"tex_{self._texture_seq}.bmp"
            Image.fromarray(img).save(path)
            tex = p.loadTexture(str(path), physicsClientId=self._cid)
            path.unlink(missing_ok=True)
            self._texture_ids[digest] = tex
            self.loads += 1
        return tex
