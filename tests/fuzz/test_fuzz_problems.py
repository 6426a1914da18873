import importlib.util
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).with_name("fuzz_problems.py")


def _fuzz():
    """The fuzz script as a module."""
    if "fuzz_problems" not in sys.modules:
        spec = importlib.util.spec_from_file_location("fuzz_problems", SCRIPT)
        module = importlib.util.module_from_spec(spec)
        sys.modules["fuzz_problems"] = module
        spec.loader.exec_module(module)
    return sys.modules["fuzz_problems"]


def _report(results):
    fz = _fuzz()
    return "\n".join(fz.describe(c, o) for c, o in results if o.violations)


def test_generator_writes_over_100_seeded_problem_files(tmp_path):
    """One seed gives the same cases and files; over 100 distinct problem files, every mutation class."""
    fz = _fuzz()
    a, b = fz.generate(tmp_path / "a", 3), fz.generate(tmp_path / "b", 3)
    assert [c.input for c in a] == [c.input.replace(str(tmp_path / "b"), str(tmp_path / "a")) for c in b]
    files = [(Path(x.argv[1]), Path(y.argv[1])) for x, y in zip(a, b, strict=True)
             if x.argv[0:1] == ("plan",) and len(x.argv) > 1 and Path(x.argv[1]).parent == tmp_path / "a"]
    files = [(x, y) for x, y in files if x.is_file() and not x.is_symlink()]
    assert all(x.read_bytes() == y.read_bytes() for x, y in files)
    assert len({x.read_bytes() for x, _ in files}) >= 100
    assert {"truncated", "drop-close", "number", "geometry", "objects", "domain", "encoding", "path",
            "args", "closed-stdout", "unreachable"} <= {c.kind for c in a}
    assert fz.generate(tmp_path / "c", 4)[0].input != a[0].input


def test_checker_catches_each_kind_of_violation():
    """Tracebacks, stray exit codes, two lines, unnamed files, hangs and silent acceptance are flagged."""
    fz = _fuzz()
    case = fz.Case("c", "objects", ("plan", "/x/bad.pddl"), "reject", "bad.pddl", ("d9",))
    good = fz.Outcome(2, stderr="tamp-wipe plan: error: /x/bad.pddl: unknown object 'd9' in :init\n")
    assert fz.check(case, good) == []
    bad = {
        "traceback": fz.Outcome(1, stderr="Traceback (most recent call last):\n  File x\nKeyError: 'd9'\n"),
        "exit status 3": fz.Outcome(3),
        "2 stderr lines": fz.Outcome(2, stderr="warning: x\n" + good.stderr),
        "does not name": fz.Outcome(2, stderr="tamp-wipe plan: error: unknown object 'd9'\n"),
        "does not say what": fz.Outcome(2, stderr="tamp-wipe plan: error: /x/bad.pddl: 'd9'\n"),
        "does not mention": fz.Outcome(2, stderr="tamp-wipe plan: error: /x/bad.pddl: unknown object here\n"),
        "hang": fz.Outcome(None, hung=True),
        "accepted": fz.Outcome(0),
    }
    for word, outcome in bad.items():
        assert any(word in v for v in fz.check(case, outcome)), word


def test_a_sample_of_the_fuzz_cases_holds_the_cli_contract(tmp_path):
    """20 cases (one per mutation class, then random) in in-process drivers: the contract holds for each."""
    fz = _fuzz()
    cases = fz.sample(fz.generate(tmp_path / "cases", 0), 20, seed=0)
    results = fz.run_cases(cases, tmp_path, mode="driver", jobs=2)
    assert len(results) == 20
    assert not any(o.violations for _, o in results), _report(results)


@pytest.mark.slow
def test_every_fuzz_case_holds_the_cli_contract_in_its_own_process(tmp_path):
    """All 200+ cases, each as its own `python -m tamp_wipe.cli` process with a timeout."""
    fz = _fuzz()
    results = fz.run_cases(fz.generate(tmp_path / "cases", 0), tmp_path, mode="subprocess", jobs=2)
    assert not any(o.violations for _, o in results), _report(results)
