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


TABLE_AT = ("(= (x table) 0.3) (= (y table) 0.5) (= (length table) 0.5) (= (width table) 0.6) "
            "(= (height table) 0.4) ")


def test_table_fluents_move_and_size_the_table(tmp_path):
    """(x table), (y table), (length table), (width table), (height table) give the table top;
    dirt on it is checked against it and the wipe path's ends lie on it."""
    text = (GOOD.replace("(:init ", "(:init " + TABLE_AT)
            .replace("(= (x d1) 0.6) (= (y d1) 0.2)", "(= (x d1) 0.45) (= (y d1) 0.7)")
            .replace("(= (x d2) 0.52) (= (y d2) -0.18)", "(= (x d2) 0.2) (= (y d2) 0.42)")
            .replace("(= (x plate1) 0.5) (= (y plate1) -0.2)", "(= (x plate1) 0.2) (= (y plate1) 0.4)"))
    scene = load_problem(write(tmp_path, text)).scene
    t = scene.table
    assert t.center_m[:2] == (0.3, 0.5) and t.size_m[:2] == (0.5, 0.6)
    assert t.top_z_m == pytest.approx(0.4)
    assert t.contains_xy(*scene.wipe_start_xy) and t.contains_xy(*scene.wipe_end_xy)
    assert load_problem(write(tmp_path, problem_to_pddl(scene))).scene == scene
    # the same plate is off the default table
    with pytest.raises(InvalidScene, match="plate1 .* not fully on the table"):
        load_problem(write(tmp_path, text.replace(TABLE_AT, "")))


def test_a_plates_height_and_mass_round_trip(tmp_path):
    """(height p) and (mass p) are read, and written back when not the default."""
    given = "(= (height plate1) 0.03) (= (mass plate1) 0.9) (= (x plate1) 0.5)"
    scene = load_problem(write(tmp_path, GOOD.replace("(= (x plate1) 0.5)", given))).scene
    plate = scene.plates[0]
    assert (plate.height_m, plate.mass_kg) == (0.03, 0.9)
    assert load_problem(write(tmp_path, problem_to_pddl(scene))).scene == scene


def test_absent_table_fluents_keep_the_default_table(tmp_path):
    """Only (y table) given: the default length, width, height and x; none given: the default table."""
    default = load_problem(write(tmp_path, GOOD)).scene.table
    moved = load_problem(write(tmp_path, GOOD.replace("(:init ", "(:init (= (y table) 0.05) "))).scene.table
    assert moved.center_m[1] == 0.05 and moved.center_m[0] == default.center_m[0]
    assert moved.size_m == default.size_m and moved.top_z_m == pytest.approx(default.top_z_m)
    assert "(x table)" not in problem_to_pddl(load_problem(write(tmp_path, GOOD)).scene)


@pytest.mark.parametrize("fact, message", [("(= (length table) -0.5)", "size_m.* positive"),
                                           ("(= (height table) 0)", "height.* positive")])
def test_impossible_tables_are_refused(tmp_path, fact, message):
    """A table of no size or height is one InvalidScene line."""
    with pytest.raises(InvalidScene, match=message) as info:
        load_problem(write(tmp_path, GOOD.replace("(:init ", f"(:init {fact} ")))
    assert "\n" not in str(info.value)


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
