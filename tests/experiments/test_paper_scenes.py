import numpy as np

from tamp_wipe.experiments.paper_scenes import sample_dirt


def test_sample_dirt_follows_the_papers_box():
    """Sampled dirt lies in x in [0.35, 0.75], y in [-0.35, 0.35]."""
    d = sample_dirt(np.random.default_rng(0), 200)
    assert d[:, 0].min() >= 0.35 and d[:, 0].max() <= 0.75 and np.abs(d[:, 1]).max() <= 0.35
