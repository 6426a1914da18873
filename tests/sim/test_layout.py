"""Layout constants and per-body friction (pybullet-free)."""

import pytest

from tamp_wipe.sim import friction_coefficients


def test_friction_products_give_the_scene_pairs():
    """Per-body coefficients multiply to sponge-surface 0.5 and plate-table 0.3."""
    mu = friction_coefficients(0.5, 0.3)
    assert mu["sponge"] * mu["table"] == pytest.approx(0.5)
    assert mu["sponge"] * mu["plate"] == pytest.approx(0.5)
    assert mu["plate"] * mu["table"] == pytest.approx(0.3)
