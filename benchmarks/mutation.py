"""Mutation score of one critical module: mutmut 3 on its source files against its own tests.

Usage: python benchmarks/mutation.py MODULE [--tests DIR] [--max-children N] [--keep]
       python benchmarks/mutation.py --list

MODULE is one of the names in :data:`MODULES` (``--list`` prints them with their files and
tests). The run happens in ``.mutation/MODULE/`` (git-ignored): a ``pyproject.toml`` there
is the repository's with ``[tool.mutmut]`` narrowed to the module's files
(``only_mutate``) and the module's tests (``pytest_add_cli_args_test_selection``), the
package and the tests are copied in, and ``mutmut run`` mutates a copy under ``mutants/``;
nothing in the checkout changes. ``--tests DIR`` takes the tests from another folder (a
snapshot, to score an older suite). The folder is cleared first unless ``--keep`` (then
mutmut re-runs only what changed).

Prints killed / total and the surviving mutants (``mutmut show NAME`` in the run folder shows
one) and writes ``.mutation/MODULE/score.json``. The score counts "killed" and "timeout" as
killed; equivalent mutants (no behaviour differs) are listed by hand in
``benchmarks/mutation_equivalent.toml`` and left out of the non-equivalent total.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

import tomllib

ROOT = Path(__file__).resolve().parent.parent


class Module(NamedTuple):
    """A critical module: the files mutated and the tests run against each mutant."""

    files: tuple[str, ...]
    tests: tuple[str, ...]


MODULES: dict[str, Module] = {
    "control": Module(("tamp_wipe/control/hybrid.py", "tamp_wipe/control/gains.py",
                       "tamp_wipe/control/target.py", "tamp_wipe/control/so3.py"),
                      ("tests/control",)),
    "physics": Module(("tamp_wipe/core/physics.py", "tamp_wipe/sim/dirt_map.py"),
                      ("tests/core/test_physics.py", "tests/sim/test_dirt_map_edges.py",
                       "tests/sim/test_dirt_map.py",
                       "tests/sim/test_dirt_map_properties.py", "tests/operators/test_plate_strokes.py")),
    "wipepath": Module(("tamp_wipe/wipepath/exact_order.py", "tamp_wipe/wipepath/socp.py"),
                       ("tests/wipepath/test_exact_order.py", "tests/wipepath/test_socp.py",
                        "tests/wipepath/test_properties.py")),
    "ordered": Module(("tamp_wipe/wipepath/ordered.py",),
                      ("tests/wipepath/test_ordered.py", "tests/wipepath/test_planner.py",
                       "tests/wipepath/test_exact_order.py")),
    "windows": Module(("tamp_wipe/operators/contact_plan.py", "tamp_wipe/skills/guard.py"),
                      ("tests/operators/test_contact_plan.py", "tests/operators/test_contact_plan_forces.py",
                       "tests/skills/test_guard.py", "tests/operators/test_plate_strokes.py")),
    # Task planning: the task built for Fast Downward, the engine choice and the dirt groups
    # (the PDDL reader, problem I/O and random scenes are left out). Only the tests that run
    # no planner: with Fast Downward's tests (tests/task/test_planner.py) a mutant costs ~20 s.
    "task": Module(("tamp_wipe/task/planning_task.py", "tamp_wipe/task/surfaces.py",
                    "tamp_wipe/task/planner.py"),
                   ("tests/task/test_planning_task.py", "tests/task/test_planner_engines.py",
                    "tests/task/test_planner.py::test_validity_of_the_surface_decomposition_comes_from_the_domain")),
    "reach": Module(("tamp_wipe/motion/reach.py", "tamp_wipe/motion/footprint.py",
                     "tamp_wipe/motion/sweep.py"),
                    ("tests/motion/test_reach.py", "tests/motion/test_footprint.py",
                     "tests/motion/test_sweep.py", "tests/operators/test_reach.py")),
    "report": Module(("tamp_wipe/loop/report.py", "tamp_wipe/experiments/e2e.py"),
                     ("tests/loop/test_report.py", "tests/experiments/test_e2e.py", "tests/test_api.py")),
    "detect": Module(("tamp_wipe/perception/detect.py",), ("tests/perception",)),
}
"""The critical modules (issue 17). Tests are files, folders or pytest node ids; those that do not
exist are left out when run."""

_KILLED = {"killed", "timeout"}


def _toml_list(items: list[str]) -> str:
    return "[" + ", ".join(json.dumps(s) for s in items) + "]"


def _pyproject(module: Module, tests: list[str]) -> str:
    """The repository's pyproject.toml with [tool.mutmut] narrowed to ``module``."""
    text = (ROOT / "pyproject.toml").read_text()
    text = re.split(r"^\[tool\.mutmut\]\s*$", text, maxsplit=1, flags=re.M)[0]
    base = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["mutmut"]
    lines = ["[tool.mutmut]"]
    for key, value in base.items():
        if key not in ("only_mutate", "pytest_add_cli_args_test_selection"):
            lines.append(f"{key} = {json.dumps(value)}")
    lines.append(f"only_mutate = {_toml_list(list(module.files))}")
    lines.append(f"pytest_add_cli_args_test_selection = {_toml_list(tests)}")
    return text.rstrip() + "\n\n" + "\n".join(lines) + "\n"


def equivalent(name: str) -> dict[str, str]:
    """Mutants of ``name`` judged equivalent, with the reason (benchmarks/mutation_equivalent.toml)."""
    path = ROOT / "benchmarks" / "mutation_equivalent.toml"
    if not path.exists():
        return {}
    return dict(tomllib.loads(path.read_text()).get(name, {}))


def run(name: str, tests_dir: Path, max_children: int, keep: bool) -> dict[str, object]:
    """Run mutmut on module ``name`` in .mutation/NAME and return its score."""
    module = MODULES[name]
    work = ROOT / ".mutation" / name
    if work.exists() and not keep:
        shutil.rmtree(work)
    work.mkdir(parents=True, exist_ok=True)
    shutil.copytree(ROOT / "tamp_wipe", work / "tamp_wipe", dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(tests_dir, work / "tests", dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("__pycache__", ".hypothesis"))
    tests = [t for t in module.tests if (work / t.split("::")[0]).exists()]
    if not tests:
        raise SystemExit(f"mutation.py: no tests of module {name} exist ({', '.join(module.tests)})")
    (work / "pyproject.toml").write_text(_pyproject(module, tests))
    subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children", str(max_children)],
                   cwd=work, check=False)
    out = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"],
                         cwd=work, check=True, capture_output=True, text=True).stdout
    status: dict[str, str] = {}
    for line in out.splitlines():
        key, sep, value = line.strip().rpartition(": ")
        if sep:
            status[key] = value.strip()
    if status and all(v == "not checked" for v in status.values()):
        raise SystemExit(f"mutation.py: mutmut checked no mutant of {name} (its tests did not run)")
    eq = equivalent(name)
    killed = sorted(k for k, v in status.items() if v in _KILLED)
    survived = sorted(k for k, v in status.items() if v not in _KILLED and k not in eq)
    non_eq = len(status) - len([k for k in eq if k in status and status[k] not in _KILLED])
    score = {
        "module": name,
        "total": len(status),
        "killed": len(killed),
        "equivalent": sorted(k for k in eq if k in status and status[k] not in _KILLED),
        "non_equivalent": non_eq,
        "score_pct": round(100.0 * len(killed) / non_eq, 1) if non_eq else 100.0,
        "survived": {k: status[k] for k in survived},
    }
    (work / "score.json").write_text(json.dumps(score, indent=1) + "\n")
    return score


def main(argv: list[str] | None = None) -> int:
    """Command line: one module's mutation score."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("module", nargs="?", choices=sorted(MODULES))
    ap.add_argument("--list", action="store_true", help="print the modules, their files and tests")
    ap.add_argument("--tests", type=Path, default=ROOT / "tests", help="tests folder (default: tests/)")
    ap.add_argument("--max-children", type=int, default=1, help="parallel mutants (default 1)")
    ap.add_argument("--keep", action="store_true", help="keep the previous run's results")
    args = ap.parse_args(argv)
    if args.list or args.module is None:
        for k, m in MODULES.items():
            print(f"{k:9s} {' '.join(m.files)}\n          tests: {' '.join(m.tests)}")
        return 0
    if not args.tests.is_dir():
        ap.error(f"--tests {args.tests}: not a folder")
    s = run(args.module, args.tests.resolve(), args.max_children, args.keep)
    for k, v in s["survived"].items():  # type: ignore[attr-defined]
        print(f"  {v:12s} {k}")
    print(f"{s['module']}: killed {s['killed']} / {s['total']}, equivalent {len(s['equivalent'])}"  # type: ignore[arg-type]
          f" -> {s['score_pct']} % of the non-equivalent")
    return 0


if __name__ == "__main__":
    sys.exit(main())
