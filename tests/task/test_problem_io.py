from pathlib import Path

import pytest

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.core import InvalidProblem, InvalidScene
from tamp_wipe.task import load_problem, problem_to_pddl, random_scene

PROBLEMS = DOMAINS_DIR / "wipe" / "problems"

GOOD = """(define (problem p) (:domain wipe)
  (:objects table plate1 - surface d1 d2 - dirt)
  (:init (on d1 table) (dirty d1) (= (x d1) 0.6) (= (y d1) 0.2) (= (radius d1) 0.015)
         (on d2 plate1) (dirty d2) (= (x d2) 0.52) (= (y d2) -0.18) (= (radius d2) 0.02)
         (= (stubbornness d2) 2) (= (x plate1) 0.5) (= (y plate1) -0.2))
  (:goal (and (not (dirty d1)) (not (dirty d2)))))
"""


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "p.pddl"
    p.write_text(text)
    return p


def test_reads_geometry_and_goal(tmp_path):
    """Dirt, plates, stubbornness and the goal's dirt come out of the PDDL."""
    lp = load_problem(write(tmp_path, GOOD))
    d1, d2 = lp.scene.dirt
    assert (d1.surface, d1.x_m, d1.y_m, d1.radius_m) == ("table", 0.6, 0.2, 0.015)
    assert (d2.surface, d2.stubbornness) == ("plate1", 2.0)
    assert lp.scene.plates[0].x_m == 0.5
    assert lp.goal_dirt == ("d1", "d2")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_write_then_read_round_trips(tmp_path, seed):
    """problem_to_pddl output reads back to the same Scene."""
    scene = random_scene(4, 2, seed=seed)
    assert load_problem(write(tmp_path, problem_to_pddl(scene))).scene == scene


def test_shipped_problems_load():
    """Every shipped problem reads; the Fig. 3 problem has the paper's five dirt."""
    for p in PROBLEMS.glob("*.pddl"):
        load_problem(p)
    fig3 = load_problem(PROBLEMS / "fig3_five_dirt.pddl").scene
    expected = [(0.6, 0.2), (0.4, -0.2), (0.7, 0.0), (0.6, -0.2), (0.4, 0.2)]
    assert [(d.x_m, d.y_m) for d in fig3.dirt] == expected


@pytest.mark.parametrize(
    "old, new, error, message",
    [
        ("d2 - dirt)", "d2 - dirt", InvalidProblem,
         r"p.pddl:3:3: \(:init ...\) is inside .* a '\)' is missing"),
        ("(dirty d1)", "(dirty d9)", InvalidProblem, r"p.pddl:3:\d+: unknown object or constant 'd9'"),
        ("(= (x d1) 0.6)", "(= (x d1) 1.6)", InvalidScene, "off the table"),
        ("(= (radius d1) 0.015)", "(= (radius d1) -0.015)", InvalidScene, "radius must be positive"),
        ("(= (x d2) 0.52)", "(= (x d2) 0.75)", InvalidScene, "not on plate1"),
        ("(= (x plate1) 0.5)", "", InvalidProblem, r"missing \(= \(x plate1\)"),
    ],
)
def test_bad_problems_raise_one_line_errors(tmp_path, old, new, error, message):
    """Malformed PDDL, unknown objects and impossible geometry raise typed errors."""
    with pytest.raises(error, match=message) as info:
        load_problem(write(tmp_path, GOOD.replace(old, new)))
    assert "\n" not in str(info.value)


def test_missing_file_is_invalid_problem(tmp_path):
    """A path that does not exist raises InvalidProblem naming it."""
    with pytest.raises(InvalidProblem, match="no such file"):
        load_problem(tmp_path / "nope.pddl")
