import numpy as np

from tamp_wipe.experiments.formulations import brute_force_optimum, run_trials
from tamp_wipe.experiments.formulations_report import report_markdown
from tamp_wipe.experiments.paper_scenes import PAPER_END_XY, PAPER_START_XY, sample_dirt


def test_brute_force_beats_every_single_order():
    """The brute-force optimum is no longer than the identity order's disk path."""
    from tamp_wipe.wipepath.socp import DiskPathSOCP

    d = sample_dirt(np.random.default_rng(1), 4)
    best, _ = brute_force_optimum(d, PAPER_START_XY, PAPER_END_XY, 1e-4)
    ident = DiskPathSOCP(4, 0.01).solve(d, np.array(PAPER_START_XY), np.array(PAPER_END_XY))
    assert best <= ident.length_m + 1e-12


def test_tiny_benchmark_reports_ordered_at_ratio_one():
    """A 1-trial run: ordered has length ratio 1 and the report has the paper's tables."""
    rows = run_trials(1, 2, 0, ("baseline", "ordered", "strict"))
    ordered = [r for r in rows if r.formulation == "ordered"]
    assert all(abs(r.length_ratio - 1.0) < 1e-6 and r.all_reached for r in ordered)
    text = report_markdown(rows, trials=1)
    assert "Table 2" in text and "| 9 |" not in text and "0.089" in text
