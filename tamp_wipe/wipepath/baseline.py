"""``baseline``: the reference paper's naive path, start, the dirt centres as given, end."""

from __future__ import annotations

import time

import numpy as np

from tamp_wipe.wipepath.formulation import Formulation, PathProblem, PathSolution


class Baseline(Formulation):
    """Start, every dirt centre in the given order, end; nothing optimised."""

    name = "baseline"
    summary = "the paper's naive path: start, the dirt centres in the given order, end"
    rank = 10

    def solve(self, problem: PathProblem) -> PathSolution:
        """The polyline through the dirt centres in their given order, pressing throughout."""
        t0 = time.perf_counter()
        wp = np.vstack([problem.start_xy, problem.dirt_xy, problem.end_xy])
        return PathSolution(
            waypoints=wp,
            contact=np.ones(len(wp) - 1, dtype=bool),
            order=tuple(range(len(problem.dirt_xy))),
            status="not optimised (dirt in the given order)",
            solved=True,
            solve_time_s=time.perf_counter() - t0,
        )
