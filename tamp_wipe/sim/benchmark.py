"""Timing of the simulated world: steps per second and render time.

Run ``python -m tamp_wipe.sim.benchmark`` (add ``--json`` for a machine-readable line). It
measures, on the Fig. 3 five-dirt scene:

* ``free``: ``robot_state()`` + ``step(bias)`` with the arm parked (gravity compensation only);
* ``wipe``: the hybrid force-position controller pressing 10 N and sliding at 5 cm/s across
  two dirt patches, i.e. ``robot_state()`` + controller + ``step()`` with contact and wear;
* ``render``: ``render_top()`` at 640 x 480, with and without a texture upload;
* ``record``: a :class:`~tamp_wipe.sim.recorder.Recorder` frame (perspective camera,
  480 x 360, GIF) while wiping, i.e. with the touched texture tiles re-uploaded, and the
  wipe's slowdown with one frame per 0.1 s.

Both wall-clock and CPU (``time.process_time``) times are reported: on a shared machine the
CPU time is the better estimate of what the code costs.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from tamp_wipe.core.scene import TABLE, DirtPatch, Scene
from tamp_wipe.sim._bullet import pybullet as p
from tamp_wipe.sim.world import World

FIG3 = ((0.6, 0.2), (0.4, -0.2), (0.7, 0.0), (0.6, -0.2), (0.4, 0.2))
_DOWN = np.diag([1.0, -1.0, -1.0])


def _place(world: World, xyz: np.ndarray) -> None:
    """Teleport the tool above ``xyz`` facing down (pybullet's IK, elbow up)."""
    cid = world.client_id
    robot = world.robot
    rest = robot.nominal_q.tolist()
    world.reset_arm(robot.nominal_q)
    for _ in range(10):
        q = p.calculateInverseKinematics(
            world.robot_id, world.robot_body.tip_link, list(xyz), (1.0, 0.0, 0.0, 0.0), restPoses=rest,
            lowerLimits=robot.lower_rad.tolist(), upperLimits=robot.upper_rad.tolist(),
            jointRanges=(robot.upper_rad - robot.lower_rad).tolist(),
            maxNumIterations=200, residualThreshold=1e-7, physicsClientId=cid,
        )[:robot.n_dof]
        world.reset_arm(np.array(q))


def run(steps: int = 3000) -> dict[str, float]:
    """Measure and return the timings (seconds and rates)."""
    scene = Scene(dirt=tuple(DirtPatch(f"d{i}", TABLE, x, y, 0.02) for i, (x, y) in enumerate(FIG3)))
    out: dict[str, float] = {}
    with World(scene) as w:
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(steps):
            w.step(w.robot_state().bias)
        dt = (time.perf_counter() - t0) / steps
        dc = (time.process_time() - c0) / steps
        out["free_step_s"] = dt
        out["free_real_time_factor"] = w.timestep_s / dt
        out["free_step_cpu_s"] = dc
        out["free_real_time_factor_cpu"] = w.timestep_s / dc

        from tamp_wipe.control.hybrid import HybridController
        from tamp_wipe.control.target import CartesianTarget

        top = scene.table.top_z_m
        start, end = np.array([0.6, 0.1, top]), np.array([0.6, -0.3, top])
        _place(w, start + [0.0, 0.0, 0.002])
        ctrl = HybridController(q_nominal=w.robot_state().q)
        force = 0.0
        for _ in range(300):  # press in place
            tgt = CartesianTarget(position_m=start, rotation=_DOWN, force_n=10.0)
            force = w.step(ctrl.torque(w.robot_state(), tgt, force)).normal_force_n
        n = int(np.linalg.norm(end - start) / (0.05 * w.timestep_s))
        vel = (end - start) / (n * w.timestep_s)
        forces = []
        t0, c0 = time.perf_counter(), time.process_time()
        for i in range(1, n + 1):
            tgt = CartesianTarget(
                position_m=start + (end - start) * (i / n), rotation=_DOWN,
                velocity_mps=vel, force_n=10.0,
            )
            c = w.step(ctrl.torque(w.robot_state(), tgt, force))
            force = c.normal_force_n
            forces.append(force)
        dt = (time.perf_counter() - t0) / n
        dc = (time.process_time() - c0) / n
        out["wipe_step_s"] = dt
        out["wipe_real_time_factor"] = w.timestep_s / dt
        out["wipe_step_cpu_s"] = dc
        out["wipe_real_time_factor_cpu"] = w.timestep_s / dc
        out["wipe_mean_force_n"] = float(np.mean(forces[n // 4 :]))
        out["wipe_removed_pct_d1_d4"] = (w.dirt_removed_pct()["d0"] + w.dirt_removed_pct()["d3"]) / 2
        out.update(_record(scene))

        w.reset_arm(w.robot.park_q)
        t0, c0 = time.perf_counter(), time.process_time()
        w.render_top()  # uploads the changed texture
        out["render_with_upload_s"] = time.perf_counter() - t0
        out["render_with_upload_cpu_s"] = time.process_time() - c0
        t0, c0 = time.perf_counter(), time.process_time()
        reps = 5
        for _ in range(reps):
            w.render_top()
        out["render_s"] = (time.perf_counter() - t0) / reps
        out["render_cpu_s"] = (time.process_time() - c0) / reps
    return out


def _record(scene: Scene) -> dict[str, float]:
    """Time a recorded stroke against the same stroke unrecorded (CPU time)."""
    import tempfile
    from pathlib import Path

    from tamp_wipe.control.hybrid import HybridController
    from tamp_wipe.control.target import CartesianTarget
    from tamp_wipe.sim.recorder import Recorder

    top = scene.table.top_z_m
    start, end = np.array([0.4, 0.25, top]), np.array([0.4, -0.3, top])
    cpu: dict[bool, float] = {}
    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for record in (False, True):
            with World(scene) as w:
                _place(w, start + [0.0, 0.0, 0.002])
                ctrl = HybridController(q_nominal=w.robot_state().q)
                rec = Recorder(w, Path(tmp) / "b.gif") if record else None
                force = 0.0
                n = int(np.linalg.norm(end - start) / (0.05 * w.timestep_s))
                vel = (end - start) / (n * w.timestep_s)
                c0 = time.process_time()
                for i in range(1, n + 1):
                    tgt = CartesianTarget(
                        position_m=start + (end - start) * (i / n), rotation=_DOWN,
                        velocity_mps=vel, force_n=10.0,
                    )
                    force = w.step(ctrl.torque(w.robot_state(), tgt, force)).normal_force_n
                cpu[record] = time.process_time() - c0
                if rec is not None:
                    rec.close()
                    out["record_frames"] = float(rec.frame_count)
                    out["record_ms_per_frame"] = rec.ms_per_frame
                    out["record_render_ms_per_frame"] = 1e3 * rec.render_s / rec.frame_count
                    out["record_encode_ms_per_frame"] = 1e3 * rec.encode_s / rec.frame_count
    out["record_slowdown_cpu"] = cpu[True] / cpu[False]
    return out


def main(argv: list[str] | None = None) -> int:
    """Print the timings."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000, help="steps of the free-arm loop")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args(argv)
    res = run(args.steps)
    if args.json:
        print(json.dumps(res))
    else:
        for k, v in res.items():
            print(f"{k:28s} {v:.6g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
