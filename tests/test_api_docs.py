"""docs/API.md's examples run as written, and it documents every key of the report."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from tamp_wipe.loop.report import SolveReport
from tamp_wipe.loop.settings import settings_from_mapping

DOC = Path(__file__).resolve().parents[1] / "docs" / "API.md"


def _section(heading: str) -> str:
    text = DOC.read_text(encoding="utf-8")
    start = text.index(heading)
    end = text.find("\n## ", start + len(heading))
    return text[start : end if end >= 0 else len(text)]


def _blocks(section: str, lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", section, flags=re.S)


def _run(code: str, capsys: pytest.CaptureFixture[str]) -> str:
    exec(compile(code, str(DOC), "exec"), {"__name__": "__api_doc__"})
    return capsys.readouterr().out


def test_settings_examples_run(capsys):
    """The settings section's Python builds and reads back configs; its TOML is a valid settings file."""
    import tomllib

    out = [_run(code, capsys) for code in _blocks(_section("## Settings"), "python")]
    assert out[0].split() == ["5.0", "0.001", "RRTConnect"]
    assert out[1].startswith("3 5.0 ['control.force_integral_per_s', 'rounds']")
    (toml,) = _blocks(_section("## Settings"), "toml")
    config = settings_from_mapping(tomllib.loads(toml), where="API.md").config
    got = (config.rounds, config.control.force_integral_per_s, config.motion.planner.timeout_s)
    assert got == (3, 5.0, 2.0)


def test_plan_paths_images_example_runs(capsys):
    """The random-scene example plans a path, sees the dirt, and plans the task."""
    (code,) = _blocks(_section("## Plan, paths"), "python")
    out = _run(code, capsys).splitlines()
    assert out[0].startswith("ordered:") and "100 % reached" in out[0]
    assert out[1] == "6 dirt blob(s) seen"
    assert out[2].startswith("fast-downward-opt ['approach home table', 'descend table', 'wipe")


@pytest.mark.slow
def test_solve_example_runs(capsys):
    """The first example solves fig3_five_dirt with the camera and prints the removed share."""
    (code,) = _blocks(_section("## Solve a problem"), "python")
    out = _run(code, capsys)
    assert re.fullmatch(r"fig3-five-dirt: 100\.0 % removed in \d round\(s\)\n", out), out


def test_report_keys_are_documented():
    """Every field of SolveReport is a row of the API page's table and an attribute in its docstring."""
    table = _section("## The report")
    doc = SolveReport.__doc__ or ""
    for f in dataclasses.fields(SolveReport):
        assert f"`{f.name}`" in table, f.name
        assert f"{f.name}:" in doc, f.name
