"""`--robot NAME` on solve, plan, scene random and eval, and the settings' [robot] name."""

import json

import pytest

from tamp_wipe.cli import main
from tamp_wipe.robots import robot_names


def run(capsys, argv):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("argv", [
    ["plan", "wipe:one_dirt"], ["solve", "wipe:one_dirt", "--oracle"], ["scene", "random"],
    ["eval", "e2e", "--trials", "1"],
])
def test_an_unknown_robot_is_one_line_listing_the_installed_ones(capsys, tmp_path, argv):
    """`--robot ur5` exits 2 before any work with one line naming every installed robot."""
    code, out, err = run(capsys, [*argv, "--robot", "ur5", *(["--out", str(tmp_path / "o")]
                                                             if argv[0] == "eval" else [])])
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "'ur5'" in err and all(name in err for name in robot_names())
    assert not (tmp_path / "o").exists()


def test_the_settings_file_names_the_robot(tmp_path, capsys):
    """[robot] name is checked like --robot (the file named), read back, and shown by config --show."""
    cfg = tmp_path / "s.toml"
    cfg.write_text('[robot]\nname = "ur5"\n')
    code, _, err = run(capsys, ["plan", "wipe:one_dirt", "--config", str(cfg), "--robot", "iiwa14"])
    assert code == 2 and err.count("\n") == 1 and str(cfg) in err and "'ur5'" in err and "iiwa14" in err
    cfg.write_text('[robot]\nname = "iiwa14"\n')
    argv = ["plan", "wipe:one_dirt", "--config", str(cfg), "--no-motion-planning", "--json"]
    code, out, _ = run(capsys, argv)
    assert code == 0 and json.loads(out)["plan"]
    code, out, _ = run(capsys, ["config", "--show"])
    assert code == 0 and '[robot]\nname = "iiwa14"' in out


def test_scene_random_in_reach_keeps_only_what_the_robot_reaches(tmp_path, capsys):
    """`scene random --in-reach --robot iiwa14`: every patch passes that robot's footprint reach test."""
    from tamp_wipe.motion.footprint import scene_reach
    from tamp_wipe.robots import get_robot
    from tamp_wipe.task import load_problem

    out = tmp_path / "s.pddl"
    argv = ["scene", "random", "--dirt", "8", "--seed", "4", "--in-reach", "--robot", "iiwa14",
            "-o", str(out)]
    assert run(capsys, argv)[0] == 0
    scene = load_problem(out).scene
    assert len(scene.dirt) == 8
    assert all(r.full for r in scene_reach(scene, get_robot("iiwa14")).values())
