"""-v/-q through `logging`, the library's NullHandler, `python -m tamp_wipe`, the domain warning."""

import logging
import subprocess
import sys

import pytest

import tamp_wipe
from tamp_wipe.cli import main

ONE = tamp_wipe.DOMAINS_DIR / "wipe" / "problems" / "one_dirt.pddl"
WIPE = tamp_wipe.DOMAINS_DIR / "wipe" / "domain.pddl"


def _other_domain_problem(tmp_path):
    p = tmp_path / "p.pddl"
    p.write_text(ONE.read_text().replace("(:domain wipe)", "(:domain wipe-rinse)"))
    return p


def test_the_library_logger_has_a_null_handler():
    """`import tamp_wipe` logs nothing anywhere until the application configures logging."""
    assert any(isinstance(h, logging.NullHandler) for h in logging.getLogger("tamp_wipe").handlers)


def test_domain_mismatch_is_one_warning_line_and_the_run_goes_on(tmp_path, capsys):
    """A problem for domain wipe-rinse read with --domain wipe: one 'warning:' line, exit 0."""
    assert main(["plan", str(_other_domain_problem(tmp_path)), "--domain", str(WIPE)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("tamp-wipe plan: warning: ")
    assert "'wipe-rinse'" in err[0] and "defines 'wipe'" in err[0]


def test_quiet_drops_the_warning(tmp_path, capsys):
    """-q shows errors only."""
    assert main(["plan", str(_other_domain_problem(tmp_path)), "--domain", str(WIPE), "-q"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("flags,shown", [([], False), (["-v"], True), (["-v", "-q"], False)])
def test_verbose_shows_info_lines(capsys, flags, shown):
    """-v shows the library's info lines (what was read); -v -q cancel out."""
    assert main(["plan", "wipe:one_dirt", *flags]) == 0
    err = capsys.readouterr().err
    assert ("tamp-wipe plan: info: " in err and "problem one-dirt of domain wipe" in err) == shown


def test_flags_before_and_after_the_command_add_up(capsys):
    """`tamp-wipe -v plan ... -v` is -vv: debug lines show."""
    logging.getLogger("tamp_wipe.test").debug("before")  # nothing configured: not shown
    assert main(["-v", "paths", "wipe:one_dirt", "-f", "baseline", "-v"]) == 0
    assert capsys.readouterr().err.count(": info: ") >= 1
    from tamp_wipe.cli import build_parser
    from tamp_wipe.commands._help import verbosity

    assert verbosity(build_parser().parse_args(["-v", "plan", "x.pddl", "-vv"])) == 3
    assert verbosity(build_parser().parse_args(["-q", "scene", "random", "-q"])) == -2


def test_main_leaves_logging_as_it_found_it(capsys):
    """After main() returns, the library logger has no stderr handler and its old level."""
    log = logging.getLogger("tamp_wipe")
    before = (list(log.handlers), log.level)
    main(["plan", "wipe:one_dirt", "-vv"])
    assert (list(log.handlers), log.level) == before


def test_python_dash_m_runs_the_cli():
    """`python -m tamp_wipe --version` and `examples` work like the tamp-wipe script."""
    out = subprocess.run([sys.executable, "-m", "tamp_wipe", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == f"tamp-wipe {tamp_wipe.__version__}"
    out = subprocess.run([sys.executable, "-m", "tamp_wipe", "examples"], capture_output=True, text=True)
    assert out.returncode == 0 and "wipe:fig3_five_dirt" in out.stdout
    bad = subprocess.run([sys.executable, "-m", "tamp_wipe", "plan", "wipe:nope"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
