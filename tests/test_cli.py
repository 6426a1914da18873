import pytest

from tamp_wipe.cli import main
from tamp_wipe.task import load_problem


def test_scene_random_writes_a_readable_problem(tmp_path):
    """`scene random -o` writes a problem that loads with the requested counts."""
    out = tmp_path / "r.pddl"
    assert main(["scene", "random", "--dirt", "3", "--plates", "1", "--seed", "4", "-o", str(out)]) == 0
    s = load_problem(out).scene
    assert len(s.plates) == 1 and len(s.dirt_on("table")) == 3


def test_scene_random_refuses_to_overwrite(tmp_path, capsys):
    """An existing output file is kept and the command exits 2 with one line."""
    out = tmp_path / "keep.pddl"
    out.write_text("mine")
    assert main(["scene", "random", "-o", str(out)]) == 2
    assert out.read_text() == "mine"
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_unknown_command_exits_2():
    """argparse errors exit with status 2."""
    with pytest.raises(SystemExit) as e:
        main(["frobnicate"])
    assert e.value.code == 2


@pytest.mark.parametrize("name", ["a b)", "1st", "x;y", "?p"])
def test_scene_random_refuses_a_name_pddl_cannot_read_back(tmp_path, capsys, name):
    """`--name "a b)"` wrote a problem that could not be read back; now it exits 2, writing nothing."""
    out = tmp_path / "r.pddl"
    assert main(["scene", "random", "--name", name, "-o", str(out)]) == 2
    assert not out.exists()
    assert "--name" in capsys.readouterr().err


def test_scene_random_writes_a_dense_crumb_field(tmp_path):
    """`--min-gap 0` with small radii places 1000 crumbs, which the default gap refuses as too crowded."""
    out = tmp_path / "crumbs.pddl"
    args = ["scene", "random", "--dirt", "1000", "--radius-min", "0.003", "--radius-max", "0.003",
            "--min-gap", "0", "--name", "Crumbs_1", "-o", str(out)]
    assert main(args) == 0
    lp = load_problem(out)
    assert len(lp.scene.dirt) == 1000 and lp.name == "crumbs_1"


def test_the_recorded_eval_command_carries_run_options_only(tmp_path):
    """The report's command line reproduces the run: -v/-q are not run options (they were written
    as --verbose0 0 --quiet0 0 ..., which no parser takes)."""
    import shlex

    from tamp_wipe.cli import build_parser
    from tamp_wipe.commands.eval import command_line

    args = build_parser().parse_args(["-v", "eval", "e2e", "-q", "--trials", "3", "--seed", "5"])
    line = command_line(args, tmp_path / "out")
    assert "verbose" not in line and "quiet" not in line
    again = build_parser().parse_args(shlex.split(line)[1:])  # what it says parses back
    assert (again.trials, again.seed, again.experiment) == (3, 5, "e2e")
