"""Package metadata: licence files, SPDX licence, no non-commercial or unused dependency, the wheel."""

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import tomllib

ROOT = Path(__file__).resolve().parents[2]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]

IMPORT_NAME = {"pillow": "PIL", "opencv-python-headless": "cv2", "python-fcl": "fcl",
               "up-fast-downward": "up_fast_downward"}
"""Distributions whose module is not their name with '-' as '_'."""

NON_COMMERCIAL = {"elkai", "lkh", "pyconcorde"}
"""Distributions whose licence forbids commercial use."""


def _dist(requirement: str) -> str:
    return re.match(r"[A-Za-z0-9_.-]+", requirement)[0].lower()


def test_license_file_is_mit_and_declared_as_spdx():
    """LICENSE says MIT; pyproject declares license = "MIT" (SPDX) and ships the licence files."""
    assert "MIT License" in (ROOT / "LICENSE").read_text()
    assert PROJECT["license"] == "MIT"
    assert "LICENSE" in PROJECT["license-files"]
    assert all((ROOT / f).is_file() for f in PROJECT["license-files"])
    assert not [c for c in PROJECT["classifiers"] if c.startswith("License ::")]  # SPDX replaces them


def test_a_plain_install_pulls_no_non_commercial_dependency():
    """elkai (LKH-3, non-commercial use only) is the optional extra [lkh], not a dependency."""
    assert not {_dist(r) for r in PROJECT["dependencies"]} & NON_COMMERCIAL
    assert [_dist(r) for r in PROJECT["optional-dependencies"]["lkh"]] == ["elkai"]


def test_every_dependency_is_imported_and_has_a_lower_bound():
    """Each declared dependency is imported (or located) by the package; none is dead weight."""
    source = "\n".join(p.read_text() for p in (ROOT / "tamp_wipe").rglob("*.py"))
    for req in PROJECT["dependencies"]:
        assert ">=" in req, req
        module = IMPORT_NAME.get(_dist(req), _dist(req).replace("-", "_"))
        used = re.search(rf"^\s*(import|from) {module}\b|find_spec\(\"{module}\"\)", source, re.M)
        assert used, f"{req}: declared, never imported"


@pytest.mark.slow
def test_the_wheel_holds_the_licences_and_the_shipped_problems(tmp_path):
    """`pip wheel .` gives a wheel with LICENSE, every shipped problem and domain, and no tests."""
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q", "-w", str(tmp_path)],
                   check=True, capture_output=True)
    (wheel,) = tmp_path.glob("tamp_wipe-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    info = next(n.split("/")[0] for n in names if n.endswith(".dist-info/METADATA"))
    assert f"{info}/licenses/LICENSE" in names
    meta = zipfile.ZipFile(wheel).read(f"{info}/METADATA").decode()
    requires = [line for line in meta.splitlines() if line.startswith("Requires-Dist:")]
    assert "License-Expression: MIT" in meta
    assert [r for r in requires if "elkai" in r] == ['Requires-Dist: elkai>=2.0; extra == "lkh"']
    shipped = {str(p.relative_to(ROOT)) for p in (ROOT / "tamp_wipe" / "domains").rglob("*.pddl")}
    assert shipped and shipped <= names
    assert not [n for n in names if n.startswith("tests/")]
