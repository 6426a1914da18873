"""Make the tests' helper module ``sim_drive`` importable (pytest runs with importlib mode).

Also the ``world`` fixture: a World with one plate and a dirt patch on the table and the plate.
"""

import sys
from pathlib import Path

import pytest

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)

from tamp_wipe.core import DirtPatch, Plate, Scene  # noqa: E402
from tamp_wipe.sim import World  # noqa: E402


@pytest.fixture
def world():
    scene = Scene(
        plates=(Plate("plate1", 0.55, -0.15),),
        dirt=(DirtPatch("d1", "table", 0.65, 0.2, 0.02), DirtPatch("d2", "plate1", 0.57, -0.13, 0.02)),
    )
    with World(scene) as w:
        yield w
