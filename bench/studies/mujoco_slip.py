"""Side-slip and lift measurements of the MuJoCo bench (the numbers in docs/mujoco.md).

    python bench/studies/mujoco_slip.py            # slip table: consistent vs serpenoid commands, three initial shapes
    python bench/studies/mujoco_slip.py --lift     # lift heights for single / adjacent lifted wheels, n = 4, 9, 15
    python bench/studies/mujoco_slip.py --solver   # slip of the consistent command under other solver settings

Slip is the mean |x_dot_i sin(theta_i) - y_dot_i cos(theta_i)| of the axle centres of wheels that touch the
floor, sampled at 120 Hz; "residual" is how far a command is from any no-slip motion: the rms over wheels of
min_{p_h_dot} |A p_h_dot - B u| (eq. 2), evaluated at the true state every control step.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

import snakecpp
from snakecpp.mujoco import MujocoRobot, RobotParams

PI = math.pi
L = 0.0685
SHAPES = {
    "caging (VI-A)": np.array([0, PI / 9, PI / 9, PI / 6, PI / 9, PI / 6, PI / 6, PI / 6, 0]),
    "serpenoid": 0.5 * np.sin(-np.arange(9) * 2 * PI / 5),
    "tracking (V)": np.array([PI / 6, -PI / 6, -PI / 6, 0, 0, PI / 6, PI / 6, 0, 0]),
}


def consistent(v=0.03, w=0.05):
    def f(robot, head, phi):
        A, B = snakecpp.PlanarModel(robot.n, L).head_constraints(head, phi)
        th = head[2]
        return np.linalg.solve(B, A @ np.array([v * math.cos(th), v * math.sin(th), w]))
    return f


def serpenoid(alpha=0.3, omega=1.0, beta=2 * PI / 5):
    def f(robot, head, phi):
        return alpha * omega * np.cos(omega * robot.time - np.arange(robot.n) * beta)
    return f


def run(phi0, command, T=3.0, dt=0.05, params=None, configure=None):
    robot = MujocoRobot(params or RobotParams(n=len(phi0)), seed=1)
    if configure:
        configure(robot.model)
    robot.reset([0, 0, PI], phi0)
    planar = snakecpp.PlanarModel(robot.n, L)
    start = robot.true_head()
    slips, res, wall = [], [], time.perf_counter()
    for _ in range(int(round(T / dt))):
        u = command(robot, robot.mocap_head(), robot.yaw_angles())
        A, B = planar.head_constraints(robot.true_head(), robot.true_yaw_angles())
        b = B @ u
        x = np.linalg.lstsq(A, b, rcond=None)[0]
        res.append(np.sqrt(np.mean((A @ x - b) ** 2)))
        robot.set_yaw_velocity(u)
        robot.step(dt)
        slips.append(robot.step_slip())
    s = np.array(slips)
    end = robot.true_head()
    return {
        "slip_mean_mm_s": 1e3 * np.nanmean(s),
        "slip_rms_mm_s": 1e3 * np.sqrt(np.nanmean(s ** 2)),
        "residual_rms_mm_s": 1e3 * np.sqrt(np.mean(np.square(res))),
        "head_speed_mm_s": 1e3 * np.hypot(*(end - start)[:2]) / T,
        "wall_s": time.perf_counter() - wall,
    }


def slip_table():
    print(f"{'shape':15s} {'command':24s} {'slip mean':>9s} {'slip rms':>9s} {'residual':>9s} {'speed':>7s}  [mm/s]")
    for name, phi0 in SHAPES.items():
        for label, cmd in (("consistent 30 mm/s", consistent()), ("consistent 100 mm/s", consistent(0.1)),
                           ("serpenoid a.3 w1", serpenoid()), ("serpenoid a.15 w.5", serpenoid(0.15, 0.5))):
            r = run(phi0, cmd)
            print(f"{name:15s} {label:24s} {r['slip_mean_mm_s']:9.3f} {r['slip_rms_mm_s']:9.3f} "
                  f"{r['residual_rms_mm_s']:9.3f} {r['head_speed_mm_s']:7.1f}")


def solver_table():
    phi0 = SHAPES["caging (VI-A)"]
    import mujoco

    def opt(**kw):
        def f(model):
            for k, v in kw.items():
                setattr(model.opt, k, v)
        return f

    cases = [
        ("default (1 ms, elliptic, impratio 10)", None, None),
        ("timestep 2 ms", RobotParams(n=9, timestep=0.002), None),
        ("pyramidal cone", None, opt(cone=mujoco.mjtCone.mjCONE_PYRAMIDAL)),
        ("impratio 1", None, opt(impratio=1.0)),
        ("Euler integrator", None, opt(integrator=mujoco.mjtIntegrator.mjINT_EULER)),
        ("soft contact (solref 0.02)", RobotParams(n=9, contact_timeconst=0.02), None),
    ]
    for label, params, configure in cases:
        r = run(phi0, consistent(), params=params, configure=configure)
        s = run(phi0, serpenoid(), params=params, configure=configure)
        print(f"{label:40s} consistent {r['slip_mean_mm_s']:.3f}  serpenoid {s['slip_mean_mm_s']:.2f} mm/s  "
              f"wall {r['wall_s']:.2f} s per 3 s")


def lift_table():
    for n in (4, 9, 15):
        for shape in ("straight", "curved"):
            phi = np.zeros(n) if shape == "straight" else 0.5 * np.sin(-np.arange(n) * 2 * PI / 5)
            robot = MujocoRobot(RobotParams(n=n))
            cells = []
            for lifted in ([0], [n // 2], [n - 1], [1, 2], [n - 2, n - 1]):
                g = np.ones(n, dtype=bool)
                g[lifted] = False
                robot.reset([0, 0, PI], phi, settle=0.05)
                robot.set_grounded(g)
                robot.step(0.6)
                h = 1e3 * robot.wheel_heights()
                cells.append(f"{lifted}: up {h[~g].min():.2f}, down max {h[g].max():.2f}")
            print(f"n={n:2d} {shape:8s} " + " | ".join(cells))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lift", action="store_true")
    ap.add_argument("--solver", action="store_true")
    a = ap.parse_args()
    if a.lift:
        lift_table()
    elif a.solver:
        solver_table()
    else:
        slip_table()
