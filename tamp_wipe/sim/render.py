"""Rendering the world with TinyRenderer: colour, metric depth and segmentation of any camera.

Every render first brings the dirt textures up to date (:class:`~tamp_wipe.sim.textures.Textures`).
The table top's tile bodies are reported as the table in segmentation images.
:meth:`Renderer.render_rgb` renders colour only, optionally over a backdrop instead of the
floor (for the recorder).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from tamp_wipe.core.camera_matrices import CameraMatrices
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.state import CameraImage
from tamp_wipe.sim._bullet import pybullet as p
from tamp_wipe.sim.appearance import Appearance
from tamp_wipe.sim.camera import depth_from_buffer
from tamp_wipe.sim.dirt_map import DirtMap
from tamp_wipe.sim.textures import Textures


class Renderer:
    """Renders one physics client's scene with its up-to-date dirt textures."""

    def __init__(
        self,
        cid: int,
        textures: Textures,
        maps: Mapping[str, DirtMap],
        *,
        table_id: int,
        top_ids: Sequence[int],
        floor_id: int | None,
    ) -> None:
        """Set up rendering of one world.

        Args:
            cid: pybullet physics client id.
            textures: The surfaces' textures (updated before every render).
            maps: Surface name -> its dirt map.
            table_id: Body id of the table (what its top tiles are reported as).
            top_ids: Body ids of the table top's tiles.
            floor_id: Body id of the floor, or None without one.
        """
        self._cid = cid
        self._textures = textures
        self._maps = maps
        self._table_id = table_id
        self._top_ids = list(top_ids)
        self._floor_id = floor_id

    def _camera_image(
        self, cam: CameraMatrices, width: int, height: int, flags: int, appearance: Appearance
    ) -> Any:
        """Pybullet's getCameraImage with the appearance's light, textures up to date."""
        if width <= 0 or height <= 0:
            raise InvalidArgument(f"render: image size must be positive, got {width}x{height}")
        self._textures.update(self._maps, appearance)
        a = appearance
        return p.getCameraImage(
            width, height, cam.view_matrix, cam.projection_matrix,
            lightDirection=list(a.light_direction), lightColor=list(a.light_color),
            lightDistance=a.light_distance_m, shadow=int(a.shadow),
            lightAmbientCoeff=a.ambient, lightDiffuseCoeff=a.diffuse,
            lightSpecularCoeff=a.specular, renderer=p.ER_TINY_RENDERER, flags=flags,
            physicsClientId=self._cid,
        )

    def render(
        self, camera: CameraMatrices, width: int, height: int, appearance: Appearance
    ) -> CameraImage:
        """Render any camera with colour, metric depth and segmentation.

        Args:
            camera: View and projection built for this size.
            width: Image width [px].
            height: Image height [px].
            appearance: Light and colours.

        Returns:
            The frame.

        Raises:
            InvalidArgument: Non-positive size.
        """
        w, h, rgba, depth, seg = self._camera_image(camera, width, height, 0, appearance)
        rgb = np.reshape(np.asarray(rgba, dtype=np.uint8), (h, w, 4))[:, :, :3].copy()
        depth_m = depth_from_buffer(
            np.reshape(np.asarray(depth), (h, w)), camera.near_m, camera.far_m
        )
        segm = np.reshape(np.asarray(seg, dtype=np.int64), (h, w))
        if self._top_ids:  # the table top's tile bodies are the table
            lut = np.arange(-1, max(self._top_ids) + 1, dtype=np.int64)
            lut[np.asarray(self._top_ids) + 1] = self._table_id
            inside = segm < len(lut) - 1
            segm[inside] = lut[segm[inside] + 1]
        return CameraImage(
            rgb=rgb, depth_m=depth_m, segmentation=segm, view_matrix=camera.view_matrix,
            projection_matrix=camera.projection_matrix, width=int(w), height=int(h),
            near_m=camera.near_m, far_m=camera.far_m,
        )

    def render_rgb(
        self,
        camera: CameraMatrices,
        width: int,
        height: int,
        appearance: Appearance,
        backdrop: np.ndarray | None,
    ) -> np.ndarray:
        """Colour image only (H, W, 3) uint8 of any camera; cheaper than :meth:`render`.

        Args:
            camera: View and projection built for this size.
            width: Image width [px].
            height: Image height [px].
            appearance: Light and colours.
            backdrop: Image (H, W, 3) uint8 shown wherever nothing is drawn, or None; one
                also hides the floor (TinyRenderer shades every floor pixel, the most
                expensive part of a wide view).

        Raises:
            InvalidArgument: Non-positive size or a backdrop of the wrong shape.
        """
        if backdrop is not None and backdrop.shape != (height, width, 3):
            raise InvalidArgument(
                f"render_rgb: backdrop has shape {backdrop.shape}, expected {(height, width, 3)}"
            )
        floor = self._floor_id if backdrop is not None else None
        if floor is not None:
            p.changeVisualShape(floor, -1, rgbaColor=[0, 0, 0, 0], physicsClientId=self._cid)
        try:
            flags = 0 if backdrop is not None else p.ER_NO_SEGMENTATION_MASK
            w, h, rgba, _, seg = self._camera_image(camera, width, height, flags, appearance)
        finally:
            if floor is not None:
                rgb_floor = [*appearance.floor_rgb, 1.0]  # type: ignore[misc]
                p.changeVisualShape(floor, -1, rgbaColor=rgb_floor, physicsClientId=self._cid)
        import cv2  # 100x faster than numpy for the channel drop and the masked copy

        rgba_a = np.ascontiguousarray(np.reshape(np.asarray(rgba, dtype=np.uint8), (h, w, 4)))
        rgb = cv2.cvtColor(rgba_a, cv2.COLOR_RGBA2RGB)
        if backdrop is not None:
            empty = (np.reshape(np.asarray(seg), (h, w)) < 0).view(np.uint8)
            cv2.copyTo(backdrop, empty, rgb)
        return rgb
