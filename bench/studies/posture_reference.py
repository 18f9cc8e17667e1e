"""Posture reference phi*(t) for the Section V ring target (the heading reading;
docs/joint_limits.md, section 9).

At every second of the target, the joint angles that put the second control point on its target pose with the
head on its own, and the smallest sum of phi^4 (a smooth stand-in for the largest |phi|), found by SLSQP from the
previous second's solution (continuation, so the reference is one branch as far as that branch exists). It shows
that the target poses admit shapes within the joint limits, and it is the reference that
bench/studies/mode_sequence_search.cpp --ref tries to follow.

    python bench/studies/posture_reference.py examples/tracking_ring.toml phi_ref.txt

Writes rows "t phi_0 .. phi_{n-1}" and prints the largest |phi*| and the largest jump between seconds.
"""
import sys

import numpy as np
from scipy.optimize import minimize

import snakecpp as sc


def main(config_path: str, out_path: str) -> None:
    cfg = sc.load_config(config_path)
    loop = sc.ControlLoop(cfg)  # builds the target exactly as `snakecpp simulate` does
    model, wheel, target = loop.model, cfg.wheel, loop.target
    phi0 = np.asarray(cfg.initial_phi)
    phi, rows = phi0.copy(), []
    for t in np.arange(0.0, cfg.duration + 0.5, 1.0):
        w = np.asarray(target.at(t)[0])

        def tail_residual(q, w=w):
            r = model.point_pose(w[:3], q, wheel) - w[3:]
            r[2] = (r[2] + np.pi) % (2 * np.pi) - np.pi  # the target's angles are unwrapped, the model's too
            return r

        r = minimize(lambda q: np.sum(q**4), phi, constraints=[{"type": "eq", "fun": tail_residual}],
                     method="SLSQP", options={"maxiter": 500, "ftol": 1e-12})
        if not r.success or np.abs(tail_residual(r.x)).max() > 1e-7:
            raise SystemExit(f"t = {t:.0f} s: no solution from the previous one ({r.message})")
        phi = r.x
        rows.append(np.r_[t, phi])
    rows = np.array(rows)
    np.savetxt(out_path, rows)
    print(f"max |phi*| {np.abs(rows[:, 1:]).max():.3f} rad, largest jump between seconds "
          f"{np.abs(np.diff(rows[:, 1:], axis=0)).max():.3f} rad")


if __name__ == "__main__":
    main(*sys.argv[1:3])
