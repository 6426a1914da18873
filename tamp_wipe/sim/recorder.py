"""Record a World run to a GIF or MP4: one TinyRenderer frame per period of simulated time.

A :class:`Recorder` registers a step hook on the World; after every step it checks the
simulated clock and, once per ``period_s``, renders a frame (dirt textures brought up to
date first, so the dirt disappears as it is wiped) and hands it to the writer:

* ``.gif``: streamed frame by frame with Pillow's GIF encoder: one global 256-colour
  palette (192 colours adapted to the first frame plus a 4 x 4 x 4 colour cube for whatever
  appears later), no dithering, and each frame stored as the rectangle that changed since the
  previous one, so memory stays flat however long the run;
* ``.mp4``: H.264 (High profile, 4:2:0, ``+faststart``) through imageio-ffmpeg, the
  encoding every browser and player decodes (OpenCV's ``mp4v``, MPEG-4 Part 2, before
  was not).

Playback runs at ``playback_speed`` times simulated time (1: real time).

Cameras: ``"perspective"``, a 3/4 view from in front of the robot and to its right that
frames the arm, the table and the basins (:func:`~tamp_wipe.sim.camera.perspective_camera`;
the floor is replaced by a plain backdrop, which halves the render time), or ``"top"``, the
top-down camera perception uses.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import IO

import numpy as np
from PIL import GifImagePlugin, Image

from tamp_wipe.core.camera_matrices import CameraMatrices
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.world import WorldInterface
from tamp_wipe.sim.camera import PerspectiveView, perspective_camera

CAMERAS = ("perspective", "top")
"""Camera names :class:`Recorder` accepts."""

SUFFIXES = (".gif", ".mp4")
"""File types :class:`Recorder` writes."""

_BACKDROP_TOP_RGB = (0.84, 0.86, 0.89)
_BACKDROP_BOTTOM_RGB = (0.50, 0.51, 0.53)


def backdrop(width: int, height: int) -> np.ndarray:
    """A vertical grey gradient (H, W, 3) uint8 (light at the top) shown behind the scene."""
    g = np.linspace(0.0, 1.0, height)[:, None, None]
    top, bottom = np.asarray(_BACKDROP_TOP_RGB), np.asarray(_BACKDROP_BOTTOM_RGB)
    col = ((top * (1.0 - g) + bottom * g) * 255.0 + 0.5).astype(np.uint8)
    return np.ascontiguousarray(np.broadcast_to(col, (height, width, 3)))


class _GifWriter:
    """Streams frames into a GIF file with one global palette and delta rectangles."""

    def __init__(self, path: Path, frame_ms: float) -> None:
        self._fp: IO[bytes] = open(path, "wb")  # noqa: SIM115 - closed in close()
        self._ms = frame_ms
        self._palette: Image.Image | None = None
        self._prev: np.ndarray | None = None
        self._carry_ms = 0.0

    def _make_palette(self, first: Image.Image) -> Image.Image:
        adaptive = first.quantize(colors=192, method=Image.Quantize.MEDIANCUT)
        colours = list(adaptive.getpalette() or [])[: 192 * 3]
        colours += [0] * (192 * 3 - len(colours))
        levels = (0, 85, 170, 255)
        for r in levels:
            for g in levels:
                for b in levels:
                    colours += [r, g, b]
        pal = Image.new("P", (1, 1))
        pal.putpalette(colours)
        return pal

    def write(self, rgb: np.ndarray) -> None:
        im = Image.fromarray(rgb)
        if self._palette is None:
            self._palette = self._make_palette(im)
        q = im.quantize(palette=self._palette, dither=Image.Dither.NONE)
        idx = np.asarray(q)
        # GIF delays are centiseconds: carry the rounding so long runs keep their pace.
        want = self._ms + self._carry_ms
        delay_ms = 10.0 * max(1, round(want / 10.0))
        self._carry_ms = want - delay_ms
        params = {"duration": delay_ms, "disposal": 1}
        if self._prev is None:
            header, _ = GifImagePlugin.getheader(q, None, {"loop": 0, "duration": delay_ms})
            for chunk in header:
                self._fp.write(chunk)
            frame, offset = q, (0, 0)
        else:
            changed = idx != self._prev
            rows, cols = np.flatnonzero(changed.any(axis=1)), np.flatnonzero(changed.any(axis=0))
            if rows.size:
                y0, y1, x0, x1 = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
            else:
                y0, y1, x0, x1 = 0, 1, 0, 1  # nothing changed: a 1-pixel frame keeps the time
            frame, offset = q.crop((x0, y0, x1, y1)), (x0, y0)
        for chunk in GifImagePlugin.getdata(frame, offset, **params):
            self._fp.write(chunk)
        self._prev = idx

    def close(self) -> None:
        if self._prev is not None:
            self._fp.write(b";")
        self._fp.close()


class _Mp4Writer:
    """H.264 in MP4 through imageio-ffmpeg (its ffmpeg build, libx264): what browsers play.

    Frames go to one ffmpeg child process as raw RGB on its stdin; the stream is 4:2:0
    (``yuv420p``, the only chroma layout browsers decode), the High profile at CRF 23, with
    the index moved to the front (``+faststart``) so a browser plays it while loading. Odd
    frame sizes are padded by one pixel (4:2:0 needs even ones).
    """

    def __init__(self, path: Path, fps: float, width: int, height: int) -> None:
        import imageio_ffmpeg

        with open(path, "wb"):  # a path that cannot be written fails here, not in ffmpeg
            pass
        self._gen = imageio_ffmpeg.write_frames(
            str(path), (width, height), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
            quality=None, macro_block_size=1, ffmpeg_log_level="error",
            output_params=["-crf", "23", "-preset", "medium", "-profile:v", "high",
                           "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-movflags", "+faststart",
                           "-f", "mp4"],
        )
        self._gen.send(None)  # starts ffmpeg

    def write(self, rgb: np.ndarray) -> None:
        try:
            self._gen.send(np.ascontiguousarray(rgb, dtype=np.uint8))
        except OSError as exc:
            raise InvalidArgument(f"record: ffmpeg stopped while writing the video ({exc})") from None

    def close(self) -> None:
        self._gen.close()  # closes ffmpeg's stdin and waits for it to finish the file


class Recorder:
    """Records frames of a World as it steps and writes them to a ``.gif`` or ``.mp4``.

    The first frame is taken when the recorder is created, then one every ``period_s`` of
    simulated time (a run of T seconds gives ``1 + floor(T / period_s)`` frames, counting
    a step within half a time step of a frame time as on time). Use as a context manager or
    call :meth:`close`, which writes the end of the file and detaches from the World.

    Attributes:
        path: The output file.
        period_s: Simulated time between frames [s].
        width: Frame width [px].
        height: Frame height [px].
        camera: The camera's name.
        camera_matrices: Its view and projection (pybullet's order) for the frame size.
        frame_count: Frames written so far.
        render_s: Wall time spent rendering frames (texture uploads included) [s].
        encode_s: Wall time spent encoding and writing frames [s].
    """

    def __init__(
        self,
        world: WorldInterface,
        path: str | Path,
        *,
        period_s: float = 0.1,
        width: int = 480,
        height: int = 360,
        camera: str = "perspective",
        view: PerspectiveView | None = None,
        playback_speed: float = 1.0,
    ) -> None:
        """Start recording.

        Args:
            world: The world to record (any :class:`~tamp_wipe.core.world.WorldInterface`).
            path: Output file; its suffix (``.gif`` or ``.mp4``) picks the format.
            period_s: Simulated time between frames [s].
            width: Frame width [px].
            height: Frame height [px].
            camera: ``"perspective"`` (3/4 view of arm, table and basins) or ``"top"``.
            view: Placement of the perspective camera (default :class:`PerspectiveView()`).
            playback_speed: Playback rate relative to simulated time.

        Raises:
            InvalidArgument: Unsupported suffix or camera, bad period, size or speed, or a
                file that cannot be created.
        """
        self.path = Path(path)
        suffix = self.path.suffix.lower()
        if suffix not in SUFFIXES:
            raise InvalidArgument(
                f"record: unsupported file type {self.path.suffix or '(none)'!r} for {self.path} "
                f"(use {' or '.join(SUFFIXES)})"
            )
        if camera not in CAMERAS:
            raise InvalidArgument(f"record: unknown camera {camera!r} (cameras: {', '.join(CAMERAS)})")
        if not (math.isfinite(period_s) and period_s > 0.0):
            raise InvalidArgument(f"record: period_s must be positive, got {period_s!r}")
        if not (math.isfinite(playback_speed) and playback_speed > 0.0):
            raise InvalidArgument(f"record: playback_speed must be positive, got {playback_speed!r}")
        if int(width) != width or int(height) != height or width <= 0 or height <= 0:
            raise InvalidArgument(f"record: frame size must be positive integers, got {width}x{height}")
        self.period_s = float(period_s)
        self.width, self.height = int(width), int(height)
        self.camera = camera
        self._world = world
        self.camera_matrices: CameraMatrices
        self._backdrop: np.ndarray | None
        if camera == "perspective":
            self.camera_matrices = perspective_camera(world.scene, self.width, self.height, view)
            self._backdrop = backdrop(self.width, self.height)
        else:
            self.camera_matrices = world.top_camera_matrices(self.width, self.height)
            self._backdrop = None
        try:
            if suffix == ".gif":
                self._writer: _GifWriter | _Mp4Writer = _GifWriter(
                    self.path, 1000.0 * self.period_s / playback_speed
                )
            else:
                self._writer = _Mp4Writer(
                    self.path, playback_speed / self.period_s, self.width, self.height
                )
        except OSError as exc:
            raise InvalidArgument(f"record: cannot write {self.path}: {exc.strerror}") from None
        self.frame_count = 0
        self.render_s = 0.0
        self.encode_s = 0.0
        self._t0 = float(world.time_s)
        self._slack = 0.5 * world.timestep_s + 1e-9
        self._next_s = self._t0
        self._closed = False
        self.capture()
        world.add_step_hook(self._on_step)

    def _on_step(self, world: WorldInterface) -> None:
        if world.time_s >= self._next_s:
            self.capture()

    def capture(self) -> None:
        """Render and write one frame now (the recorder also does this on its schedule)."""
        if self._closed:
            raise InvalidArgument(f"record: {self.path} is already closed")
        t0 = time.perf_counter()
        rgb = self._world.render_rgb(
            self.camera_matrices, self.width, self.height, backdrop=self._backdrop
        )
        t1 = time.perf_counter()
        self._writer.write(rgb)
        self.encode_s += time.perf_counter() - t1
        self.render_s += t1 - t0
        self.frame_count += 1
        # Next frame time: the first multiple of the period after now (less the slack).
        k = math.floor((self._world.time_s - self._t0 + self._slack) / self.period_s) + 1
        self._next_s = self._t0 + k * self.period_s - self._slack

    @property
    def ms_per_frame(self) -> float:
        """Mean wall time per frame, render and encoding [ms] (nan before any frame)."""
        if not self.frame_count:
            return math.nan
        return 1e3 * (self.render_s + self.encode_s) / self.frame_count

    def close(self) -> Path:
        """Detach from the World and finish the file (idempotent).

        Returns:
            The output file.
        """
        if not self._closed:
            self._closed = True
            try:
                self._world.remove_step_hook(self._on_step)
            except InvalidArgument:
                pass
            self._writer.close()
        return self.path

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
