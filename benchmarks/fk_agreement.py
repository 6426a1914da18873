"""Largest difference between our FK / CasADi FK / Jacobian and pybullet's, and their cost.

Usage: python benchmarks/fk_agreement.py [--n 500] [--seed 0]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pybullet as pb

from tamp_wipe.motion.chain import robot_chain
from tamp_wipe.robots import default_robot


def main() -> None:
    """Compare over random configurations within the joint limits and print the maxima."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    chain = robot_chain()
    cid = pb.connect(pb.DIRECT)
    body = pb.loadURDF(str(default_robot().urdf_path), useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE)
    tip = len(chain.joints) - 1
    rng = np.random.default_rng(args.seed)
    qs = rng.uniform(chain.lower_rad, chain.upper_rad, size=(args.n, chain.n_dof))
    e_pos = e_rot = e_cas = e_jac = 0.0
    for q in qs:
        for i, v in enumerate(q):
            pb.resetJointState(body, i, float(v))
        poses = chain.link_poses(q)
        for i in range(len(chain.joints)):
            s = pb.getLinkState(body, i, computeForwardKinematics=1)
            R = np.array(pb.getMatrixFromQuaternion(s[5])).reshape(3, 3)
            e_pos = max(e_pos, float(np.abs(poses[i + 1][:3, 3] - s[4]).max()))
            e_rot = max(e_rot, float(np.abs(poses[i + 1][:3, :3] - R).max()))
        p, R = (np.asarray(v) for v in chain.casadi_fk(q))
        e_cas = max(e_cas, float(np.abs(p.reshape(-1) - poses[-1][:3, 3]).max()),
                    float(np.abs(R - poses[-1][:3, :3]).max()))
        z = [0.0] * 7
        jl, ja = pb.calculateJacobian(body, tip, [0.0, 0.0, 0.0], list(map(float, q)), z, z)
        e_jac = max(e_jac, float(np.abs(chain.jacobian(q) - np.vstack((jl, ja))).max()))
    pb.disconnect(cid)

    def per_call_us(fn) -> float:
        t = time.perf_counter()
        for q in qs:
            fn(q)
        return (time.perf_counter() - t) / len(qs) * 1e6

    print(f"{args.n} random configurations, seed {args.seed}")
    print(f"link frames vs pybullet: max |dp| {e_pos:.2e} m, max |dR| {e_rot:.2e}")
    print(f"CasADi FK vs numeric FK (tool): max {e_cas:.2e}")
    print(f"Jacobian vs pybullet calculateJacobian: max {e_jac:.2e}")
    print(f"cost per call: link_poses {per_call_us(chain.link_poses):.1f} us, "
          f"jacobian {per_call_us(chain.jacobian):.1f} us, "
          f"casadi_fk {per_call_us(chain.casadi_fk):.1f} us")


if __name__ == "__main__":
    main()
