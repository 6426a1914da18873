"""Recording a World run to GIF / MP4 frames from the perspective or top camera."""

from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image, ImageSequence
from sim_drive import press_and_slide

from tamp_wipe.core import TABLE, DirtPatch, Scene
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.sim import World, project_points
from tamp_wipe.sim.recorder import Recorder

WIPED = (0.6, 0.0)
LEFT = (0.8, -0.25)
CLEAN = (0.85, -0.1)
SCENE = Scene(dirt=(DirtPatch("wiped", TABLE, *WIPED, 0.025), DirtPatch("left", TABLE, *LEFT, 0.025)))


def _gif_frames(path):
    with Image.open(path) as im:
        return [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(im)]


def _patch_mean(frame, rec, xy, z):
    """Mean colour of a 5 x 5 pixel block around a projected world point."""
    cam = rec.camera_matrices
    img = SimpleNamespace(view_matrix=cam.view_matrix, projection_matrix=cam.projection_matrix,
                          width=rec.width, height=rec.height)
    u, v = project_points(np.array([[*xy, z]]), img)[0]
    r, c = int(round(v)), int(round(u))
    return float(frame[r - 2 : r + 3, c - 2 : c + 3].astype(float).mean())


def _wipe(w):
    press_and_slide(w, np.array([0.6, -0.05]), np.array([0.6, 0.05]), press_n=10.0,
                    speed_mps=0.1, settle_s=0.2)


@pytest.mark.parametrize("camera", ["perspective", "top"])
def test_gif_frames_follow_the_period_and_show_the_wipe(tmp_path, camera):
    """One frame per 0.1 s of simulated time; the wiped patch brightens, the other does not."""
    out = tmp_path / "run.gif"
    with World(SCENE) as w:
        q0 = w.robot_state().q
        with Recorder(w, out, camera=camera, width=320, height=240) as rec:
            _wipe(w)
            assert rec.frame_count == 1 + int(np.floor(w.time_s / 0.1 + 0.005))
            w.reset_arm(q0)  # parked again, out of the way of the dirt
            rec.capture()
    frames = _gif_frames(out)
    assert len(frames) == rec.frame_count
    assert frames[0].shape == (240, 320, 3)
    top = SCENE.table.top_z_m
    wiped = [_patch_mean(f, rec, WIPED, top) for f in (frames[0], frames[-1])]
    left = [_patch_mean(f, rec, LEFT, top) for f in (frames[0], frames[-1])]
    clean = _patch_mean(frames[0], rec, CLEAN, top)
    assert wiped[0] < clean - 60.0 and left[0] < clean - 60.0  # both patches start dark
    assert wiped[1] == pytest.approx(clean, abs=6.0)
    assert left[1] == pytest.approx(left[0], abs=3.0)


def _probe(path):
    """(codec, profile, pixel format, frames, fps, width) as ffmpeg reads the file back."""
    import re
    import subprocess

    import imageio_ffmpeg

    gen = imageio_ffmpeg.read_frames(str(path))
    meta = next(gen)
    frames = sum(1 for _ in gen)
    out = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(path)],
                         capture_output=True, text=True).stderr
    m = re.search(r"Video: (\w+) \((\w[\w ]*)\)[^,]*, (\w+)", out)
    assert m, out
    return m[1], m[2], m[3], frames, meta["fps"], meta["size"][0]


def test_mp4_is_h264_that_browsers_play_frame_by_frame(tmp_path):
    """An .mp4 recording is H.264 High, 4:2:0 (was MPEG-4 Part 2 'mp4v', which browsers do not
    play), one frame per period at 1 / period fps."""
    out = tmp_path / "run.mp4"
    with World(Scene()) as w:
        with Recorder(w, out, period_s=0.05, width=160, height=120) as rec:
            for _ in range(500):
                w.step(w.robot_state().bias)
    assert rec.frame_count == 11
    codec, profile, pix_fmt, frames, fps, width = _probe(out)
    assert (codec, profile, pix_fmt) == ("h264", "High", "yuv420p")
    assert frames == 11 and fps == pytest.approx(20.0) and width == 160
    assert b"moov" in out.read_bytes()[:4096]  # index first (faststart): plays while loading


def test_mp4_of_an_odd_frame_size_is_padded_to_an_even_one(tmp_path):
    """4:2:0 needs even sizes: 161 x 121 is padded to 162 x 122, not refused."""
    out = tmp_path / "odd.mp4"
    with World(Scene()) as w:
        with Recorder(w, out, period_s=0.1, width=161, height=121):
            for _ in range(100):
                w.step(w.robot_state().bias)
    codec, _, _, frames, _, width = _probe(out)
    assert codec == "h264" and frames == 2 and width == 162


def test_close_detaches_and_is_idempotent(tmp_path):
    """After close the World steps without recording; closing twice is harmless."""
    with World(Scene()) as w:
        rec = Recorder(w, tmp_path / "a.gif", width=64, height=48)
        for _ in range(100):
            w.step(w.robot_state().bias)
        assert rec.close() == tmp_path / "a.gif"
        rec.close()
        for _ in range(300):
            w.step(w.robot_state().bias)
        assert rec.frame_count == 2
    assert len(_gif_frames(tmp_path / "a.gif")) == 2


@pytest.mark.parametrize(
    ("name", "kwargs"),
    [("a.png", {}), ("a", {}), ("a.gif", {"camera": "side"}), ("a.gif", {"period_s": 0.0}),
     ("a.gif", {"width": 0}), ("a.gif", {"playback_speed": -1.0})],
)
def test_bad_arguments_raise_invalid_argument(tmp_path, name, kwargs):
    """Other suffixes, unknown cameras and non-positive period, size or speed are refused."""
    with World(Scene()) as w:
        with pytest.raises(InvalidArgument):
            Recorder(w, tmp_path / name, **kwargs)
    assert not (tmp_path / name).exists()


def test_unwritable_path_raises_invalid_argument(tmp_path):
    """A file in a missing folder is refused with InvalidArgument, for both formats."""
    with World(Scene()) as w:
        for suffix in (".gif", ".mp4"):
            with pytest.raises(InvalidArgument):
                Recorder(w, tmp_path / "missing" / f"a{suffix}")
