"""The camera's sensor noise in the settings and on the command line: `camera.noise`, `--camera-noise`."""

import numpy as np
import pytest

from tamp_wipe.cli import main
from tamp_wipe.loop.config import CameraConfig, SolveConfig
from tamp_wipe.sim.sensor import DEFAULT_PRESET, PRESETS


def test_config_show_lists_the_noise_preset_and_its_seed(capsys):
    """`config --show` has camera.noise (the default preset) and camera.noise_seed."""
    assert main(["config", "--show"]) == 0
    text = capsys.readouterr().out
    camera = text.split("[camera]", 1)[1].split("\n[", 1)[0]
    assert f'noise = "{DEFAULT_PRESET}"' in camera and "noise_seed = 0" in camera


def test_a_settings_file_sets_the_preset_and_refuses_an_unknown_one(tmp_path, capsys):
    """camera.noise from --config reaches the camera; an unknown preset is one line naming the key."""
    from tamp_wipe.loop.settings import load_settings

    good = tmp_path / "good.toml"
    good.write_text('[camera]\nnoise = "webcam-like"\nnoise_seed = 4\n')
    camera = load_settings(good).config.camera
    assert (camera.noise, camera.noise_seed, camera.sensor) == ("webcam-like", 4, PRESETS["webcam-like"])
    bad = tmp_path / "bad.toml"
    bad.write_text('[camera]\nnoise = "foggy"\n')
    assert main(["render", "wipe:plate", "-o", str(tmp_path / "t.png"), "--config", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "camera.noise" in err[0] and "realsense-like" in err[0], err


def test_solve_options_put_the_preset_and_seed_into_the_camera_settings():
    """`solve --camera-noise P --camera-seed S` set camera.noise and noise_seed; else the defaults."""
    from tamp_wipe.cli import build_parser
    from tamp_wipe.commands.solve import solve_config

    argv = ["solve", "wipe:plate", "--camera-noise", "webcam-like", "--camera-seed", "9"]
    args = build_parser().parse_args(argv)
    cam = solve_config(args).camera
    assert (cam.noise, cam.noise_seed) == ("webcam-like", 9)
    plain = solve_config(build_parser().parse_args(["solve", "wipe:plate"])).camera
    assert (plain.noise, plain.noise_seed) == (DEFAULT_PRESET, 0)


@pytest.mark.parametrize("field, value", [("noise", "foggy"), ("noise_seed", -1), ("noise_seed", 2**32)])
def test_camera_config_refuses_bad_noise_settings(field, value):
    """An unknown preset or a seed outside [0, 2^32) is an InvalidArgument naming the field."""
    from tamp_wipe.core.errors import InvalidArgument

    with pytest.raises(InvalidArgument, match=f"camera.{field}"):
        CameraConfig(**{field: value})


def test_the_camera_observer_sees_the_noisy_frame_fresh_each_round(monkeypatch):
    """The observer hands the detector the preset's frame: round k is frame k of the noise seed."""
    pytest.importorskip("pybullet")
    import tamp_wipe.perception as perception
    from tamp_wipe.control.hybrid import HybridController
    from tamp_wipe.core import DirtPatch, Scene
    from tamp_wipe.loop.observe import camera_observer
    from tamp_wipe.loop.runtime import Runtime
    from tamp_wipe.sim.sensor import frame_rng
    from tamp_wipe.sim.world import World

    seen = []
    real = perception.detect_dirt

    def spy(image, **kw):
        seen.append(image)
        return real(image, **kw)

    monkeypatch.setattr(perception, "detect_dirt", spy)
    scene = Scene(dirt=(DirtPatch("d1", "table", 0.6, 0.1, 0.02),))
    settings = SolveConfig(camera=CameraConfig(noise="realsense-like", noise_seed=5))
    with World(scene) as world:
        runtime = Runtime(world, HybridController(), settings=settings)
        camera_observer(runtime, scene, 0)
        camera_observer(runtime, scene, 1)
        clean = world.render_top()
    expected, _ = PRESETS["realsense-like"].apply(clean.rgb, clean.depth_m, frame_rng(5, 0))
    assert np.array_equal(seen[0].rgb, expected)
    assert not np.array_equal(seen[0].rgb, clean.rgb) and not np.array_equal(seen[0].rgb, seen[1].rgb)
