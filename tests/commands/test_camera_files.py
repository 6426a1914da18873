"""`render --depth --camera --plates` writes what the camera saw; `detect --image` detects on those files."""

import json

import numpy as np
import pytest
from PIL import Image

pytest.importorskip("pybullet")

from tamp_wipe.cli import main  # noqa: E402

PROBLEM = "wipe:plate"


def render_files(folder, *extra):
    """Run `render` (it prints nothing without --json) writing all four files into ``folder``."""
    folder.mkdir(exist_ok=True)
    paths = {k: folder / n for k, n in (("rgb", "rgb.png"), ("depth", "depth.npy"),
                                         ("camera", "camera.json"), ("plates", "plates.json"))}
    args = ["render", PROBLEM, "-o", paths["rgb"], "--depth", paths["depth"], "--camera", paths["camera"],
            "--plates", paths["plates"], *extra]
    assert main([str(a) for a in args]) == 0
    return paths


def detect_json(capsys, *args):
    """`detect ... --json`'s object."""
    assert main([*map(str, args), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    """The files `render` writes for the plate problem, ideal and noisy (seed 3)."""
    root = tmp_path_factory.mktemp("camera_files")
    return {
        "ideal": render_files(root / "ideal", "--camera-noise", "ideal"),
        "webcam-like": render_files(root / "webcam", "--camera-noise", "webcam-like", "--camera-seed", "3"),
    }


@pytest.mark.parametrize("noise, seed", [("ideal", "0"), ("webcam-like", "3")])
def test_detect_on_the_files_equals_detect_on_the_problem(rendered, capsys, noise, seed):
    """detect --image on render's files finds the very blobs and surfaces detect PROBLEM finds."""
    files = rendered[noise]
    direct = detect_json(capsys, "detect", PROBLEM, "--camera-noise", noise, "--camera-seed", seed)
    from_files = detect_json(capsys, "detect", "--image", files["rgb"], "--depth", files["depth"],
                             "--camera", files["camera"], "--plates", files["plates"])
    assert from_files["detections"] == direct["detections"]
    assert from_files["surfaces"] == direct["surfaces"]
    assert {s["name"] for s in direct["surfaces"]} == {"table", "plate1"}
    if noise == "ideal":
        assert {d["surface"] for d in direct["detections"]} == {"table", "plate1"}


def test_noisy_files_are_not_the_ideal_ones(rendered):
    """The noisy preset changed the colour and the depth that were written."""
    a = np.asarray(Image.open(rendered["ideal"]["rgb"]))
    b = np.asarray(Image.open(rendered["webcam-like"]["rgb"]))
    assert a.shape == b.shape == (480, 640, 3) and not np.array_equal(a, b)
    da, db = np.load(rendered["ideal"]["depth"]), np.load(rendered["webcam-like"]["depth"])
    assert da.dtype == np.float64 and not np.array_equal(da, db) and (db == 0).any() and not (da == 0).any()


def test_ideal_render_is_the_renderer_frame_bit_for_bit(rendered):
    """--camera-noise ideal writes exactly what the simulator renders, colour and depth."""
    from tamp_wipe.api import load_problem
    from tamp_wipe.sim.world import World

    with World(load_problem(PROBLEM).scene) as world:
        frame = world.render_top()
    assert np.array_equal(np.asarray(Image.open(rendered["ideal"]["rgb"])), frame.rgb)
    assert np.array_equal(np.load(rendered["ideal"]["depth"]), frame.depth_m)


def test_camera_file_intrinsics_and_pose_project_like_the_renderer(rendered):
    """K and world_to_camera (OpenCV convention) put a world point where the renderer drew it."""
    from tamp_wipe.core.scene import Scene
    from tamp_wipe.core.state import CameraImage
    from tamp_wipe.sim import project_points
    from tamp_wipe.sim.camera import top_camera

    cam = json.loads(rendered["ideal"]["camera"].read_text())
    k = np.array([[cam["fx"], 0, cam["cx"]], [0, cam["fy"], cam["cy"]], [0, 0, 1]])
    pose = np.array(cam["world_to_camera"])
    m = top_camera(Scene().table, 640, 480)
    image = CameraImage(None, None, None, m.view_matrix, m.projection_matrix, 640, 480, m.near_m, m.far_m)
    for point in ((0.65, 0.2, 0.145), (0.3, -0.35, 0.145), (0.9, 0.3, 0.155)):
        x = pose @ np.array([*point, 1.0])
        uv = (k @ x[:3])[:2] / x[2]
        assert uv == pytest.approx(project_points(np.array([point]), image)[0], abs=1e-9)
    assert cam["table_z_m"] == pytest.approx(0.145) and cam["width"] == 640
    assert len(cam["opengl"]["view_matrix"]) == 16


def test_detect_without_depth_uses_the_table_plane_and_the_plates(rendered, capsys):
    """Without --depth, the table plane of camera.json and the plates file find the same two patches."""
    files = rendered["ideal"]
    with_depth = detect_json(capsys, "detect", "--image", files["rgb"], "--depth", files["depth"],
                             "--camera", files["camera"], "--plates", files["plates"])
    plane = detect_json(capsys, "detect", "--image", files["rgb"], "--camera", files["camera"],
                        "--plates", files["plates"])
    assert [d["surface"] for d in plane["detections"]] == [d["surface"] for d in with_depth["detections"]]
    for a, b in zip(plane["detections"], with_depth["detections"], strict=True):
        assert np.hypot(a["x"] - b["x"], a["y"] - b["y"]) < 1e-3


def _bad_files(tmp_path, files):
    """Broken variants of render's files: name -> (flag, path, words the message must hold)."""
    cam = json.loads(files["camera"].read_text())
    out = {}
    (tmp_path / "text.png").write_text("not an image")
    out["not an image"] = ("--image", tmp_path / "text.png", ("not a readable image",))
    out["missing image"] = ("--image", tmp_path / "none.png", ("no such image",))
    Image.fromarray(np.zeros((100, 120, 3), np.uint8)).save(tmp_path / "small.png")
    out["wrong size"] = ("--image", tmp_path / "small.png", ("120x100",))
    no_fx = {k: v for k, v in cam.items() if k != "fx"}
    (tmp_path / "no_fx.json").write_text(json.dumps(no_fx))
    out["missing key"] = ("--camera", tmp_path / "no_fx.json", ("'fx'",))
    (tmp_path / "nan.json").write_text(json.dumps({**cam, "fy": float("nan")}))
    out["NaN in JSON"] = ("--camera", tmp_path / "nan.json", ("NaN",))
    (tmp_path / "broken.json").write_text("{")
    out["invalid JSON"] = ("--camera", tmp_path / "broken.json", ("invalid JSON",))
    depth = np.load(files["depth"])
    depth[5, 5] = np.nan
    np.save(tmp_path / "nan.npy", depth)
    out["NaN depth"] = ("--depth", tmp_path / "nan.npy", ("NaN",))
    np.save(tmp_path / "short.npy", depth[:10])
    out["depth shape"] = ("--depth", tmp_path / "short.npy", ("(10, 640)",))
    out["depth not npy"] = ("--depth", tmp_path / "text.png", ("not a .npy",))
    (tmp_path / "plates.json").write_text(json.dumps({"plates": [{"name": "p", "x": 0.5, "y": 0, "r": 1}]}))
    out["plates key"] = ("--plates", tmp_path / "plates.json", ("'r'",))
    return out


def test_bad_files_exit_2_with_one_line_naming_the_file(rendered, tmp_path, capsys):
    """Each broken input file is refused: exit 2, one line naming the file and the defect."""
    files = rendered["ideal"]
    for name, (flag, path, words) in _bad_files(tmp_path, files).items():
        given = {"--image": files["rgb"], "--camera": files["camera"], "--depth": files["depth"],
                 "--plates": files["plates"], flag: path}
        args = ["detect", *[str(x) for kv in given.items() for x in kv]]
        assert main(args) == 2, name
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1, (name, err)
        assert str(path) in err[0] and all(w in err[0] for w in words), (name, err[0])


@pytest.mark.parametrize("args, words", [
    (["detect"], ("PROBLEM", "--image")),
    (["detect", PROBLEM, "--image", "x.png", "--camera", "c.json"], ("not both",)),
    (["detect", "--image", "x.png"], ("--camera",)),
    (["detect", PROBLEM, "--depth", "d.npy"], ("--depth", "--image")),
    (["detect", PROBLEM, "--camera-noise", "foggy"], ("foggy", "ideal", "realsense-like", "webcam-like")),
    (["render", PROBLEM, "-o", "t.png", "--camera-noise", "foggy"], ("known: ideal",)),
    (["solve", PROBLEM, "--camera-noise", "foggy"], ("known: ideal",)),
    (["render", PROBLEM, "-o", "t.png", "--camera", "c.json", "--plates", "c.json"], ("two outputs",)),
    (["render", PROBLEM, "-o", "t.png", "--camera", "c.txt"], (".json",)),
])
def test_bad_arguments_exit_2_in_one_line(tmp_path, monkeypatch, capsys, args, words):
    """Wrong combinations and unknown presets: exit 2 and one line naming what is wrong."""
    monkeypatch.chdir(tmp_path)
    try:
        code = main(args)
    except SystemExit as e:  # argparse's own errors
        code = e.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and all(w in err[0] for w in words), err


def test_detect_looks_for_the_problems_own_table(capsys):
    """The moved, raised table of wipe:moved_table (top 0.2 m, not the default 0.145 m): detect
    finds it, its plate and all three patches where the problem put them (the detector's table
    prior comes from the problem, as the table height of a camera file does)."""
    from tamp_wipe.examples import resolve
    from tamp_wipe.task import load_problem

    scene = load_problem(resolve("wipe:moved_table")).scene
    out = detect_json(capsys, "detect", "wipe:moved_table")
    assert {s["name"] for s in out["surfaces"]} == {"table", "plate1"}
    table = next(s for s in out["surfaces"] if s["name"] == "table")
    assert table["z"] == pytest.approx(scene.table.top_z_m, abs=2e-3)
    found = sorted((d["surface"], round(d["x"], 2), round(d["y"], 2)) for d in out["detections"])
    assert found == sorted((d.surface, round(d.x_m, 2), round(d.y_m, 2)) for d in scene.dirt)
