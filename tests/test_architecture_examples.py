"""The architecture document's examples of a new formulation and a new experiment work as written."""

from __future__ import annotations

import re
import sys
from collections.abc import Iterator
from importlib.metadata import EntryPoint
from pathlib import Path

import numpy as np
import pytest

from tamp_wipe.experiments.base import RunInfo, TrialResult
from tamp_wipe.experiments.registry import load_experiments
from tamp_wipe.wipepath import WipePathConfig
from tamp_wipe.wipepath.formulation import PathProblem
from tamp_wipe.wipepath.registry import load_formulations

DOC = Path(__file__).resolve().parents[1] / "ARCHITECTURE.md"


def _section(heading: str) -> str:
    text = DOC.read_text(encoding="utf-8")
    start = text.index(heading)
    end = text.find("\n### ", start + len(heading))
    return text[start : end if end >= 0 else len(text)]


def _blocks(section: str, lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", section, flags=re.S)


@pytest.fixture
def example(tmp_path: Path) -> Iterator[Path]:
    """A directory on ``sys.path`` for the examples' modules."""
    sys.path.insert(0, str(tmp_path))
    yield tmp_path
    sys.path.remove(str(tmp_path))


def _install(tmp_path: Path, section: str, module: str, group: str) -> EntryPoint:
    (code,) = _blocks(section, "python")
    (tmp_path / f"{module}.py").write_text(code, encoding="utf-8")
    (toml,) = _blocks(section, "toml")
    assert f'[project.entry-points."{group}"]' in toml
    ((key, value),) = re.findall(r'^(\w+) = "([\w.:]+)"$', toml, flags=re.M)
    sys.modules.pop(module, None)
    return EntryPoint(key, f"{module}:{value.rpartition(':')[2]}", group)


def test_formulation_example_registers_and_solves(example: Path) -> None:
    """The ``nearest`` example loads through the registry and visits every dirt, start to end."""
    tmp_path = example
    ep = _install(tmp_path, _section("### A formulation"), "doc_nearest", "tamp_wipe.formulations")
    (cls,) = load_formulations([ep]).values()
    assert cls.name == ep.name
    dirt = np.array([[0.6, 0.2], [0.4, -0.2], [0.7, 0.0]])
    problem = PathProblem(dirt, np.array([0.8, 0.1]), np.array([0.55, 0.0]), None, WipePathConfig())
    sol = cls().solve(problem)
    assert sorted(sol.order) == [0, 1, 2]
    assert np.allclose(sol.waypoints[[0, -1]], [[0.8, 0.1], [0.55, 0.0]])
    assert sol.order[0] == 2  # (0.7, 0.0) is nearest to the start


def test_experiment_example_registers_runs_and_reports(example: Path) -> None:
    """The ``epsilon`` example loads, runs its trials and writes its CSV and report."""
    tmp_path = example
    ep = _install(tmp_path, _section("### An experiment"), "doc_epsilon", "tamp_wipe.experiments")
    (cls,) = load_experiments([ep]).values()
    exp = cls()
    opts = exp.options({"dirt": 4, "epsilons": "1e-4,1e-3"})
    specs = exp.specs(opts, 2, seed=5)
    assert len(specs) == 4 and specs[0].seed == specs[2].seed
    results = []
    for spec in specs:
        rows, extra = exp.trial(spec)
        results.append(TrialResult(spec.index, tuple(rows), dict(extra), 0.0))
    out = tmp_path / "out"
    out.mkdir()
    run = RunInfo(exp.name, 2, 5, 1, "local", options=opts)
    summary = exp.report(out, results, run)
    lengths = {e: s["median"] for e, s in summary.items()}
    assert lengths["0.0001"] >= lengths["0.001"] > 0.0  # a larger disk never lengthens the path
    assert (out / "report.md").read_text(encoding="utf-8").startswith("# eps against path length")
    assert len((out / "trials.csv").read_text(encoding="utf-8").splitlines()) == 1 + 4
