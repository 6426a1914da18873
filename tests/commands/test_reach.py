"""`tamp-wipe reach`: the table region a robot wipes, drawn and counted from its model."""

import json

import numpy as np
import pytest
from PIL import Image

from tamp_wipe.cli import main


def reach_json(capsys, *args):
    """`reach ... --json`'s object (exit 0)."""
    assert main(["reach", *map(str, args), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_reach_map_names_each_patch_by_the_planners_reach_test(tmp_path, capsys):
    """wipe:unreachable: d2 at (0.3, 0) is inside the iiwa's inner limit (none), d1 and d3 in reach;
    the map is a real image and the shares lie strictly between nothing and the whole top."""
    out = tmp_path / "reach.png"
    r = reach_json(capsys, "wipe:unreachable", "-o", out)
    assert {d["dirt"]: d["reach"] for d in r["dirt"]} == {"d1": "full", "d2": "none", "d3": "full"}
    assert r["robot"] == "iiwa14" and 0.0 < r["flat_centre_pct"] < r["footprint_pct"] < 100.0
    with Image.open(out) as im:
        assert im.size[0] > 300 and len(np.unique(np.asarray(im.convert("L")))) > 10


def test_the_panda_reaches_the_near_edge_the_iiwa_cannot(tmp_path, capsys):
    """On the default table the Panda holds the sponge flat on more of the top than the iiwa, whose
    elbow limit keeps it off the table's near half-metre (the same table, the same grid)."""
    iiwa = reach_json(capsys, "-o", tmp_path / "iiwa.png")
    panda = reach_json(capsys, "--robot", "panda", "-o", tmp_path / "panda.png")
    assert panda["flat_centre_pct"] > iiwa["flat_centre_pct"] + 5.0
    assert panda["table"] == iiwa["table"]


@pytest.mark.parametrize("args, message", [(["-o", "map.txt"], "map.txt"),
                                           (["--robot", "ur5", "-o", "m.png"], "ur5")])
def test_bad_reach_arguments_exit_2_with_one_line(tmp_path, capsys, args, message):
    """A non-PNG output or an unknown robot: one line naming it, exit 2, nothing written."""
    args = [str(tmp_path / a) if a.endswith((".txt", ".png")) else a for a in args]
    assert main(["reach", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
    assert not list(tmp_path.iterdir())
