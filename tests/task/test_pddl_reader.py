"""Input defects of reading problems: each is one line naming the file, the place and what is wrong."""

import logging
import re
from pathlib import Path

import pytest

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.core import InvalidProblem, InvalidScene
from tamp_wipe.task import load_problem

WIPE_DOMAIN = DOMAINS_DIR / "wipe" / "domain.pddl"

GOOD = """(define (problem p) (:domain wipe)
  (:objects table plate1 - surface d1 d2 - dirt)
  (:init (on d1 table) (dirty d1) (= (x d1) 0.6) (= (y d1) 0.2) (= (radius d1) 0.015)
         (on d2 plate1) (dirty d2) (= (x d2) 0.52) (= (y d2) -0.18) (= (radius d2) 0.02)
         (= (x plate1) 0.5) (= (y plate1) -0.2))
  (:goal (and (not (dirty d1)) (not (dirty d2)))))
"""


def write(tmp_path: Path, text: str, name: str = "p.pddl") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def one_line_error(tmp_path: Path, text: str, **kw: object) -> str:
    """The message of the InvalidProblem (or InvalidScene) that reading ``text`` raises."""
    with pytest.raises((InvalidProblem, InvalidScene)) as info:
        load_problem(write(tmp_path, text), **kw)  # type: ignore[arg-type]
    msg = str(info.value)
    assert "\n" not in msg
    return msg


@pytest.mark.parametrize(
    "old, new, message",
    [
        # a number too large for a float: OverflowError traceback before
        ("(= (x d1) 0.6)", "(= (x d1) 1e400)", r"p.pddl:3:\d+: \(x d1\): the number 1e400 is out of range"),
        # a fluent assigned twice: the last one won silently
        ("(= (x d1) 0.6)", "(= (x d1) 0.6) (= (x d1) 0.7)",
         r"p.pddl:3:\d+: \(x d1\) is assigned twice \(first at line 3"),
        # a table has no radius: (radius table) was ignored
        ("(= (x plate1) 0.5)", "(= (radius table) 5) (= (x plate1) 0.5)",
         r"p.pddl:5:\d+: \(radius table\): a table has no radius \(radius applies to: dirt, plate\)"),
        # names a variable or a number cannot be: "Expected ':init', found ':'" before
        ("d1 d2 - dirt", "1d d2 - dirt", r"p.pddl:2:\d+: object name '1d' must start with a letter"),
        ("d1 d2 - dirt", "?d d2 - dirt", r"p.pddl:2:\d+: expected object name, found the variable '\?d'"),
        ("(:domain wipe)", "(:domain wipe) (:requirements :fancy)",
         r"p.pddl:1:\d+: unknown requirement ':fancy'"),
        # a requirement the domain lacks: accepted before
        ("(:domain wipe)", "(:domain wipe) (:requirements :adl)",
         r"p.pddl:1:\d+: requirement ':adl' is not declared by domain 'wipe'"),
        # an undeclared type: only "'basin'" before
        ("d1 d2 - dirt)", "d1 d2 - dirt b1 - basin)",
         r"p.pddl:2:\d+: unknown type 'basin' \(declared types: dirt, location, surface\)"),
        # duplicate objects: unified-planning's internal flag name before
        ("d1 d2 - dirt", "d1 d2 d1 - dirt",
         r"p.pddl:2:\d+: object 'd1' declared twice \(first at line 2"),
        # a problem for another domain: planned with the wipe domain before
        ("(:domain wipe)", "(:domain foo)", r"p.pddl:1:\d+: domain 'foo' is not shipped"),
        ("(not (dirty d2))", "(or (dirty d2) (free))", r"p.pddl:6:\d+: goal: \(or ...\) is not supported"),
        ("(= (y plate1) -0.2)", "(= (y plate1) -0.2) (= (fuel d1) 1)",
         r"p.pddl:5:\d+: unknown function 'fuel'"),
        ("(on d1 table)", "(on d1 table d2)", r"p.pddl:3:\d+: \(on ...\) takes 2 argument\(s\), found 3"),
        ("(on d2 plate1)", "(on plate1 d2)", r"p.pddl:4:\d+: \(on ...\): 'plate1' is a surface, not a dirt"),
    ],
)
def test_defects_name_file_line_column_and_what(tmp_path, old, new, message):
    """Each defect is an InvalidProblem ``file:line:column: what``, one line."""
    assert old in GOOD
    msg = one_line_error(tmp_path, GOOD.replace(old, new, 1))
    assert re.search(message, msg), msg


def test_wrong_domain_given_explicitly_is_read_with_a_one_line_warning(tmp_path, caplog):
    """A --domain whose name differs from the problem's (:domain ...) is used, with one warning
    naming both (it was refused before; the issue asks for a warning, not silence or refusal)."""
    rinse = DOMAINS_DIR / "wipe_rinse" / "domain.pddl"
    with caplog.at_level(logging.WARNING, logger="tamp_wipe"):
        lp = load_problem(write(tmp_path, GOOD), rinse)
    assert lp.domain_name == "wipe-rinse" and len(lp.scene.dirt) == 2
    (rec,) = [r for r in caplog.records if r.levelno == logging.WARNING]
    msg = rec.getMessage()
    assert "\n" not in msg and msg.startswith(f"{tmp_path / 'p.pddl'}:1:")
    assert "the problem is for domain 'wipe', but" in msg and "defines 'wipe-rinse'" in msg


def test_matching_domain_warns_nothing(tmp_path, caplog):
    """The shipped domain a problem names gives no warning."""
    with caplog.at_level(logging.DEBUG, logger="tamp_wipe"):
        load_problem(write(tmp_path, GOOD))
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING]


def test_a_bad_domain_file_is_blamed_on_the_domain(tmp_path):
    """A defect in the --domain file names that file, not the problem."""
    bad = WIPE_DOMAIN.read_text().replace("(dirty ?d - dirt))", "(dirty ?d - dirt)", 1)
    dom = write(tmp_path, bad, "domain.pddl")
    msg = one_line_error(tmp_path, GOOD, domain_path=dom)
    assert msg.startswith(f"{dom}:"), msg
    typo = WIPE_DOMAIN.read_text().replace("(on ?d ?s)", "(onn ?d ?s)", 1)
    dom2 = write(tmp_path, typo, "domain2.pddl")
    msg = one_line_error(tmp_path, GOOD, domain_path=dom2)
    assert msg.startswith(f"{dom2}:") and "unknown predicate 'onn'" in msg, msg


def test_a_dirt_below_the_dirt_maps_resolution_is_refused(tmp_path):
    """A 0.3 mm patch planned, then failed with "lies off the surface"; now it is refused when read."""
    msg = one_line_error(tmp_path, GOOD.replace("(= (radius d1) 0.015)", "(= (radius d1) 0.0003)"))
    assert "d1: radius 0.0003 m is below 0.001 m" in msg
    load_problem(write(tmp_path, GOOD.replace("(= (radius d1) 0.015)", "(= (radius d1) 0.001)")))


def test_numbers_read_as_written(tmp_path):
    """Negative numbers, exponents, upper case and CRLF line endings read as PDDL means them."""
    text = GOOD.replace("(= (y d1) 0.2)", "(= (Y D1) 2E-1)").replace("\n", "\r\n")
    d1 = load_problem(write(tmp_path, text)).scene.dirt[0]
    assert (d1.y_m, d1.x_m) == (0.2, 0.6)


@pytest.mark.parametrize("stubbornness", ["1000000", "21"])
def test_stubbornness_is_bounded(tmp_path, stubbornness):
    """Stubbornness 10^6 ran plan out of memory; past the bound it is refused when read."""
    more = f"(= (radius d1) 0.015) (= (stubbornness d1) {stubbornness})"
    text = GOOD.replace("(= (radius d1) 0.015)", more)
    assert "stubbornness" in one_line_error(tmp_path, text)


def test_not_a_regular_file_is_refused_without_reading(tmp_path):
    """A directory, a device or a FIFO as problem: a one-line InvalidProblem, no read that blocks."""
    import os

    fifo = tmp_path / "fifo.pddl"
    os.mkfifo(fifo)
    for path, what in ((fifo, "not a regular file"), (Path("/dev/zero"), "not a regular file"),
                       (tmp_path, "is a directory")):
        with pytest.raises(InvalidProblem, match=what):
            load_problem(path)
