import json

import pytest

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.cli import main

FIG3 = str(DOMAINS_DIR / "wipe" / "problems" / "fig3_five_dirt.pddl")


def test_paths_json_prints_the_design_keys(capsys):
    """`paths --json` exits 0 for ordered and prints the documented keys."""
    assert main(["paths", FIG3, "--formulation", "ordered", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["formulation"] == "ordered" and out["pct_reached"] == 100.0
    assert len(out["contact"]) == len(out["waypoints"]) - 1 and out["optimal"] is True


def test_paths_exit_1_when_dirt_is_missed():
    """objective misses dirt on the Fig. 3 scene: exit 1."""
    assert main(["paths", FIG3, "-f", "objective"]) == 1


@pytest.mark.parametrize(
    "extra",
    [["-f", "nope"], ["-f", "ordered", "--epsilon", "0"], ["-f", "ordered", "--start", "2,0"],
     ["-f", "strict", "--waypoints", "5"], ["-f", "ordered", "--surface", "plate7"]],
)
def test_paths_bad_input_exits_2_with_one_line(extra, capsys):
    """Bad formulation, eps, start, waypoint count or surface: one line, exit 2."""
    assert main(["paths", FIG3, *extra]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_paths_refuses_a_waypoint_count_that_would_exhaust_memory(capsys):
    """--waypoints is bounded: 10^9 waypoints is a one-line error (exit 2), not a bad_alloc traceback."""
    from tamp_wipe.wipepath.config import MAX_WAYPOINTS

    assert main(["paths", FIG3, "-f", "strict", "--waypoints", "1000000000"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"[2, {MAX_WAYPOINTS}]" in err
