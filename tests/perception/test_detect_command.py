"""`tamp-wipe detect` end to end on the shipped plate problem."""

import json

import pytest

pytest.importorskip("pybullet")

from tamp_wipe import DOMAINS_DIR  # noqa: E402
from tamp_wipe.cli import main  # noqa: E402

PROBLEM = DOMAINS_DIR / "wipe" / "problems" / "plate.pddl"


def test_detect_json_reports_each_patch(capsys, tmp_path):
    """--json prints ARCHITECTURE.md's keys; both patches are found near their problem positions."""
    out = tmp_path / "overlay.png"
    assert main(["detect", str(PROBLEM), "--json", "--out", str(out)]) == 0
    report = json.loads(capsys.readouterr().out)
    assert set(report["timing_s"]) >= {"render", "detect"}
    dets = {d["surface"]: d for d in report["detections"]}
    assert set(dets) == {"table", "plate1"}
    assert abs(dets["table"]["x"] - 0.65) < 2e-3 and abs(dets["table"]["y"] - 0.2) < 2e-3
    assert abs(dets["plate1"]["x"] - 0.57) < 2e-3 and abs(dets["plate1"]["y"] + 0.13) < 2e-3
    for d in report["detections"]:
        assert d["area_m2"] > 0 and len(d["polygon"]) >= 3 and len(d["polygon"][0]) == 2
    assert out.stat().st_size > 0


def test_detect_prints_a_table(capsys):
    """Without --json a short human-readable table is printed."""
    assert main(["detect", str(PROBLEM)]) == 0
    text = capsys.readouterr().out
    assert "2 dirt blob(s)" in text and "plate1" in text


def test_detect_refuses_to_overwrite_the_problem(capsys, tmp_path):
    """An --out that is the problem file itself is refused with exit 2, file untouched."""
    problem = tmp_path / "p.png"
    problem.write_bytes(PROBLEM.read_bytes())
    assert main(["detect", str(problem), "--out", str(problem)]) == 2
    assert problem.read_bytes() == PROBLEM.read_bytes()
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
