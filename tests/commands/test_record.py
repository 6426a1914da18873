"""`tamp-wipe solve --record run.mp4`: an H.264 file a browser plays."""

import json
import re
import subprocess

import imageio_ffmpeg
import pytest

from tamp_wipe.cli import main


@pytest.mark.slow
def test_solve_records_h264_mp4(tmp_path, capsys):
    """The recording is H.264 High 4:2:0 in MP4 with its index first (was MPEG-4 Part 2 'mp4v')."""
    out = tmp_path / "run.mp4"
    args = ["solve", "wipe:one_dirt", "--oracle", "--no-motion-planning", "--record", str(out), "--json"]
    assert main(args) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["recording"]["path"] == str(out)
    probe = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(out)],
                           capture_output=True, text=True).stderr
    assert re.search(r"Video: h264 \(High\) \(avc1 / 0x31637661\), yuv420p", probe), probe
    assert b"moov" in out.read_bytes()[:4096]
    assert not list(tmp_path.glob(".*partial*"))
