"""The reference paper's three optimisation formulations (its sec. III.C), in CasADi + IPOPT.

With waypoints p_0..p_{n-1} (n = 20), dirt centres D and squared tolerance eps:

- ``strict`` (eq. 6, eps = 1e-4) and ``threshold`` (eq. 6, eps = 5e-4 as in the paper's
  code; its text says 0.005)::

      min sum_{i=1}^{n-1} |p_i - p_{i-1}|^2
      s.t. min_i |p_i - d|^2 <= eps for every d in D,  p_0 = start,  p_{n-1} = end

- ``objective`` (eq. 7, the soft variant)::

      min sum_{d in D} min_i |p_i - d|^2 + sum_{i=1}^{n-1} |p_i - p_{i-1}|^2
      s.t. p_0 = start,  p_{n-1} = end

all with x in [0, 2], y in [-0.7, 0.7]. The inner ``min_i`` is kept as the paper writes
it (CasADi ``mmin``, non-smooth); IPOPT then plays SNOPT's role. Initial guess as in the
paper: start and end guesses uniform on the table, the other waypoints copies of randomly
drawn dirt centres; a failed solve is retried from a new random guess, up to
``max_attempts`` in all.

The three formulations are :class:`Strict`, :class:`Threshold` and :class:`Objective`, one
NLP builder shared through :class:`PaperFormulation`; CasADi is imported on the first solve.
"""

from __future__ import annotations

import math
import time
from functools import lru_cache
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.wipepath.config import WipePathConfig
from tamp_wipe.wipepath.formulation import Formulation, PathProblem, PathSolution

if TYPE_CHECKING:
    import casadi as ca


class NlpOutcome(NamedTuple):
    """What the paper's formulations return.

    Attributes:
        waypoints: (n, 2) waypoints of the returned attempt [m].
        status: IPOPT return status of that attempt.
        solved: IPOPT reported success.
        attempts: Solves run (1 + retries).
        solve_time_s: Sum of the IPOPT calls' wall times [s].
        build_time_s: Time to build the CasADi problem (0 when cached) [s].
        max_violation: Largest constraint violation of the returned waypoints.
    """

    waypoints: np.ndarray
    status: str
    solved: bool
    attempts: int
    solve_time_s: float
    build_time_s: float
    max_violation: float


@lru_cache(maxsize=64)
def _build(kind: str, n_dirt: int, n_waypoints: int, max_iter: int) -> ca.Function:
    """IPOPT solver for one formulation and problem size (dirt, start, end are parameters)."""
    import casadi as ca

    x = ca.SX.sym("x", n_waypoints, 2)
    par = ca.SX.sym("p", 2 * n_dirt + 4)
    dirt = ca.reshape(par[: 2 * n_dirt], 2, n_dirt).T
    start = par[2 * n_dirt : 2 * n_dirt + 2].T
    end = par[2 * n_dirt + 2 :].T
    steps = x[1:, :] - x[:-1, :]
    cost = ca.sum1(ca.sum2(steps**2))
    nearest = ca.vertcat(
        *[ca.mmin(ca.sum2((x - ca.repmat(dirt[k, :], n_waypoints, 1)) ** 2)) for k in range(n_dirt)]
    )
    g = [(x[0, :] - start).T, (x[n_waypoints - 1, :] - end).T]
    if kind == "objective":
        cost = cost + ca.sum1(nearest)
    else:
        g.insert(0, nearest)
    nlp = {"x": ca.vec(x), "p": par, "f": cost, "g": ca.vertcat(*g)}
    opts: dict[str, Any] = {
        "print_time": False,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.max_iter": max_iter,
    }
    return ca.nlpsol(f"wipe_{kind}_{n_dirt}_{n_waypoints}", "ipopt", nlp, opts)


def _violation(kind: str, wp: np.ndarray, dirt: np.ndarray, start, end, eps: float, cfg) -> float:
    v = max(float(np.abs(wp[0] - start).max()), float(np.abs(wp[-1] - end).max()))
    if kind != "objective":
        near = np.linalg.norm(wp[:, None, :] - dirt[None, :, :], axis=2).min(axis=0) ** 2
        v = max(v, float(np.max(near - eps)))
    lo = np.array([cfg.x_bounds_m[0], cfg.y_bounds_m[0]])
    hi = np.array([cfg.x_bounds_m[1], cfg.y_bounds_m[1]])
    v = max(v, float(np.max(lo - wp)), float(np.max(wp - hi)))
    return max(v, 0.0)


def solve_paper_formulation(
    kind: str,
    dirt_xy: np.ndarray,
    start_xy: np.ndarray,
    end_xy: np.ndarray,
    *,
    epsilon: float,
    config: WipePathConfig,
    rng: np.random.Generator,
) -> NlpOutcome:
    """Solve ``strict``, ``threshold`` or ``objective`` as the paper does.

    Args:
        kind: ``strict``, ``threshold`` or ``objective``.
        dirt_xy: (K, 2) dirt centres [m].
        start_xy: Path start (2,) [m].
        end_xy: Path end (2,) [m].
        epsilon: Squared tolerance of the hard constraint [m^2] (unused by objective).
        config: Waypoint count, bounds, attempts.
        rng: Source of the random initial guesses.

    Returns:
        The first successful attempt, or if none succeeds the attempt with the smallest
        constraint violation.
    """
    import casadi  # noqa: F401  (loaded here, so that build_time_s times the build alone)

    k = len(dirt_xy)
    n = config.n_waypoints
    t0 = time.perf_counter()
    hits = _build.cache_info().hits
    solver = _build(kind, k, n, config.ipopt_max_iter)
    build_time = 0.0 if _build.cache_info().hits > hits else time.perf_counter() - t0

    par = np.concatenate([dirt_xy.ravel(), start_xy, end_xy])
    n_con = 4 if kind == "objective" else k + 4
    lbg = np.zeros(n_con)
    ubg = np.zeros(n_con)
    if kind != "objective":
        lbg[:k] = -np.inf
        ubg[:k] = epsilon
    lbx = np.concatenate([np.full(n, config.x_bounds_m[0]), np.full(n, config.y_bounds_m[0])])
    ubx = np.concatenate([np.full(n, config.x_bounds_m[1]), np.full(n, config.y_bounds_m[1])])
    box = config.surface_bounds_m or (config.x_bounds_m, config.y_bounds_m)

    best: tuple[float, np.ndarray, str] | None = None
    solve_time = 0.0
    attempts = 0
    for _ in range(config.max_attempts):
        attempts += 1
        guess = np.empty((n, 2))
        guess[1:-1] = dirt_xy[rng.integers(0, k, size=n - 2)]
        for row in (0, n - 1):
            guess[row] = [rng.uniform(*box[0]), rng.uniform(*box[1])]
        ts = time.perf_counter()
        sol = solver(x0=guess.T.ravel(), p=par, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        solve_time += time.perf_counter() - ts
        stats = solver.stats()
        wp = np.asarray(sol["x"], dtype=float).reshape(2, n).T
        status = str(stats.get("return_status", "unknown"))
        if bool(stats.get("success", False)):
            viol = _violation(kind, wp, dirt_xy, start_xy, end_xy, epsilon, config)
            return NlpOutcome(wp, status, True, attempts, solve_time, build_time, viol)
        viol = _violation(kind, wp, dirt_xy, start_xy, end_xy, epsilon, config)
        if not np.all(np.isfinite(wp)):
            viol = np.inf
        if best is None or viol < best[0]:
            best = (viol, wp, status)
    if best is None or not np.all(np.isfinite(best[1])):  # no finite iterate: a straight line
        line = np.linspace(start_xy, end_xy, n)
        return NlpOutcome(line, best[2] if best else "no attempt", False, attempts,
                          solve_time, build_time, np.inf)
    return NlpOutcome(best[1], best[2], False, attempts, solve_time, build_time, best[0])


def _first_visits(dirt: np.ndarray, waypoints: np.ndarray, radius: float) -> tuple[int, ...]:
    """Dirt indices in order of the first waypoint within ``radius`` (unreached last)."""
    d = np.linalg.norm(dirt[:, None, :] - waypoints[None, :, :], axis=2)
    first = np.where(d <= radius, np.arange(len(waypoints))[None, :], len(waypoints)).min(axis=1)
    return tuple(int(i) for i in np.argsort(first, kind="stable"))


class PaperFormulation(Formulation):
    """The paper's NLP on n waypoints (``config.n_waypoints``), solved by IPOPT with restarts.

    The variant is the formulation's ``name`` (``objective`` moves the reach term into the
    cost). It needs n >= K + 2 waypoints: start, one per dirt, end.
    """

    def check(self, n_dirt: int, config: WipePathConfig) -> None:
        """Refuse fewer than K + 2 waypoints.

        Raises:
            InvalidArgument: ``config.n_waypoints < n_dirt + 2``.
        """
        if config.n_waypoints < n_dirt + 2:
            raise InvalidArgument(
                f"{self.name}: {config.n_waypoints} waypoints cannot reach {n_dirt} dirt "
                f"(need n >= K + 2 = {n_dirt + 2}: start, one per dirt, end)"
            )

    def solve(self, problem: PathProblem) -> PathSolution:
        """Solve the NLP from random initial guesses seeded by ``problem.seed``."""
        cfg = problem.config
        out = solve_paper_formulation(
            self.name, problem.dirt_xy, problem.start_xy, problem.end_xy,
            epsilon=problem.epsilon or 0.0, config=cfg, rng=np.random.default_rng(problem.seed),
        )
        wp = out.waypoints
        return PathSolution(
            waypoints=wp,
            contact=np.ones(len(wp) - 1, dtype=bool),
            order=_first_visits(problem.dirt_xy, wp, math.sqrt(cfg.reach_epsilon)),
            status=out.status,
            solved=out.solved,
            solve_time_s=out.solve_time_s,
            info={"attempts": out.attempts, "build_time_s": out.build_time_s,
                  "max_violation": out.max_violation,
                  "solve_time_covers": "sum of the IPOPT calls over all attempts"},
        )


class Strict(PaperFormulation):
    """Paper eq. 6 with eps = 1e-4: some waypoint within sqrt(eps) of every dirt centre."""

    name = "strict"
    summary = "paper eq. 6, eps = 1e-4: min sum of squared steps, every dirt within sqrt(eps)"
    default_epsilon = 1e-4
    rank = 20


class Threshold(PaperFormulation):
    """Paper eq. 6 with eps = 5e-4 (the paper's code; its text says 0.005)."""

    name = "threshold"
    summary = "paper eq. 6 with eps = 5e-4 (the paper's code; its text says 0.005)"
    default_epsilon = 5e-4
    rank = 30


class Objective(PaperFormulation):
    """Paper eq. 7: the reach term moved into the cost (soft; uses no eps)."""

    name = "objective"
    summary = "paper eq. 7: the reach term moved into the cost (soft)"
    rank = 40
