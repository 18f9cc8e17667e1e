"""What the support-margin filter costs the controller itself: MarginLoop on the kinematic simulator.

    python bench/mujoco_margin_kinematic.py examples/caging.toml [--margin 0.01] [--predict]

Prints max / rms position error after 5 s, stopped steps and distinct modes, with and without the filter, so the
MuJoCo comparison (bench/mujoco_report.py --set support_margin=...) can tell the filter's price from the physics.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import snakecpp
from snakecpp.mujoco.loop import MarginLoop
from snakecpp.mujoco.model import RobotParams


def run(cfg, margin, predict):
    loop = MarginLoop(cfg, margin, RobotParams().wheel_track, predict=predict)
    sim = snakecpp._core.KinematicSimulator(loop.model, cfg.substeps)
    head, phi = (np.asarray(x, float) for x in loop.initial_state())
    err, stopped, modes, marg = [], 0, set(), []
    for k in range(cfg.steps):
        r = loop.step(head, phi)
        if r.t >= 5.0:
            err.append(np.abs(r.error[[0, 1, 3, 4]]).max())
        stopped += r.stopped
        modes.add(r.mode)
        marg.append(loop._margin(phi, r.grounded))
        head, phi, _ = sim.step(head, phi, r.u, r.grounded, cfg.dt)
        head, phi = np.asarray(head, float), np.asarray(phi, float)
    e = np.array(err)
    return {"pos_max_mm": 1e3 * e.max(), "pos_rms_mm": 1e3 * np.sqrt(np.mean(e ** 2)), "stopped": int(stopped),
            "modes": len(modes), "margin_min_mm": 1e3 * min(marg)}


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config")
    ap.add_argument("--margin", type=float, default=0.01)
    a = ap.parse_args()
    cfg = snakecpp._core.load_config(a.config)
    for label, margin, predict in (("no filter", None, False), (f"margin {a.margin}", a.margin, False),
                                   (f"margin {a.margin}, predicted hold", a.margin, True)):
        t0 = time.perf_counter()
        r = run(cfg, margin, predict)
        print(f"{a.config}  {label:32s} pos max {r['pos_max_mm']:6.1f} mm  rms {r['pos_rms_mm']:5.2f} mm  "
              f"stopped {r['stopped']:4d}  modes {r['modes']:2d}  margin in force min {r['margin_min_mm']:6.1f} mm  "
              f"({time.perf_counter() - t0:.0f} s)")
