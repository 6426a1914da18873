import numpy as np
import pytest

from tamp_wipe.skills.plates import PlateTracker


def test_plate_tracker_keeps_each_plates_largest_displacement():
    """A plate pushed 3 mm and back keeps 3 mm; an unknown plate is ignored."""
    tracker = PlateTracker({"p1": [0.5, 0.0, 0.3], "p2": [0.6, 0.1, 0.3]})
    assert tracker.tracking
    tracker.update({"p1": np.array([0.503, 0.0, 0.3]), "p3": np.array([0.0, 0.0, 0.0])})
    tracker.update({"p1": np.array([0.5, 0.0, 0.3]), "p2": np.array([0.6, 0.1, 0.3])})
    assert tracker.displacement_m == {"p1": pytest.approx(0.003), "p2": 0.0}
    assert not PlateTracker({}).tracking
