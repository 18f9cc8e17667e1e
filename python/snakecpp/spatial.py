"""The 3D head-and-tail model of the paper's appendix (eqs. 22-25) and the handcart experiment (Section VI-B).

The numerics are the C++ core's (``snakecpp._core.spatial``, headers in ``cpp/include/snakecpp/spatial/``); this
module re-exports them and adds the runner that writes a log and a summary.

    import snakecpp.spatial as sp
    m = sp.SpatialModel(n=15, link_length=0.0685, n_h=3, n_t=3)
    head = m.place([0, 0, 0], phi_bar)                  # a head pose with the middle flat on the floor
    Abar, Bbar = m.two_point_matrices(head, phi_bar, grounded)     # eq. (25)
    summary = sp.simulate_handcart("examples/handcart.toml", "out/handcart")

Conventions (docs/spatial_model.md): poses are (x, y, z, roll, pitch, yaw), Z-Y-X; phi_bar = the n yaw joints,
then the n_h head pitch joints, then the n_t tail pitch joints; world z = 0 is the plane of the grounded axles.
"""
from __future__ import annotations

import csv
import json
import math
import time
from pathlib import Path

import numpy as np

from . import _core

# The submodule is an attribute of the extension module (pybind11 def_submodule), not an importable package.
_sp = _core.spatial
SpatialConfig = _sp.SpatialConfig
SpatialController = _sp.SpatialController
SpatialGains = _sp.SpatialGains
SpatialLoop = _sp.SpatialLoop
SpatialModel = _sp.SpatialModel
SpatialSimulator = _sp.SpatialSimulator
candidate_modes = _sp.candidate_modes
load_config = _sp.load_config
parse_config = _sp.parse_config

#: Names of the six pose entries, in order.
POSE_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")


def log_columns(n: int, n_j: int) -> list[str]:
    """The columns of a spatial log.csv for n wheels and n_j joints.

    ``phi_0..phi_{n_j-1}`` are the entries of phi_bar (yaw joints first, then raised pitch joints), so that
    ``snakecpp.logs.read_log`` and ``summarize`` read the log unchanged; ``grounded`` has one 0/1 per wheel.
    """
    cols = ["t"]
    cols += [f"{p}_h" for p in POSE_NAMES] + [f"{p}_t" for p in POSE_NAMES]
    cols += [f"wd_{i}" for i in range(12)] + [f"e_{i}" for i in range(12)]
    cols += [f"phi_{i}" for i in range(n_j)] + [f"u_{i}" for i in range(n_j)]
    cols += ["mode", "grounded", "V_m", "V_u", "stopped", "slip", "status"]
    return cols


def _row(rec: dict) -> list[str]:
    f = lambda v: f"{float(v):.9g}"  # noqa: E731
    row = [f(rec["t"])]
    row += [f(v) for v in rec["head"]] + [f(v) for v in rec["tail"]]
    row += [f(v) for v in rec["w_d"]] + [f(v) for v in rec["error"]]
    row += [f(v) for v in rec["phi_bar"]] + [f(v) for v in rec["u"]]
    row += [str(int(rec["mode"])), "".join("1" if g else "0" for g in rec["grounded"]), f(rec["V_m"]), f(rec["V_u"]),
            "1" if rec["stopped"] else "0", f(rec["slip"]), rec["status"]]
    return row


def relative_pose_deviation(head: np.ndarray, tail: np.ndarray) -> np.ndarray:
    """Per step: |p_t - p_h expressed in the head frame, minus its first value| [m] (the handle must not slip)."""
    out = np.empty(len(head))
    first = None
    for k, (h, t) in enumerate(zip(head, tail)):
        r, p, y = h[3], h[4], h[5]
        cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
        R = np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                      [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                      [-sp, cp * sr, cp * cr]])
        rel = R.T @ (t[:3] - h[:3])
        if first is None:
            first = rel
        out[k] = float(np.linalg.norm(rel - first))
    return out


def relative_orientation_deviation(head: np.ndarray, tail: np.ndarray) -> np.ndarray:
    """Per step: the rotation angle [rad] of R_h^T R_t relative to its first value (the relative orientation's drift)."""
    out = np.empty(len(head))
    first = None
    for k, (h, t) in enumerate(zip(head, tail)):
        rel = _rot(h[3:6]).T @ _rot(t[3:6])
        if first is None:
            first = rel
        c = (np.trace(first.T @ rel) - 1.0) / 2.0
        out[k] = math.acos(max(-1.0, min(1.0, c)))
    return out


def _rot(rpy) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


ENGINES = ("kinematic", "mujoco")


def simulate_handcart(config_path: str | Path, out_dir: str | Path, engine: str = "kinematic",
                      progress=None, duration: float | None = None) -> dict:
    """Runs a [spatial] experiment (e.g. ``examples/handcart.toml``) in the 3D kinematic simulator, or with
    ``engine="mujoco"`` on the MuJoCo handcart (:func:`snakecpp.mujoco.handcart.run_handcart`: the robot, the
    forks and the cart; ``progress(done, total)`` and ``duration`` [s] are passed on; docs/handcart_mujoco.md).

    Writes ``out_dir/log.csv`` (columns: :func:`log_columns`, one row per control step, flushed as written) and
    ``out_dir/summary.json``; returns the summary: the errors after the grip, the deviation of the relative pose of
    the two control points after the grip, stops, the joint range, and the projection drift of the simulator.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine = {engine!r} is not allowed: need one of {', '.join(ENGINES)}")
    if engine == "mujoco":
        from .mujoco.handcart import run_handcart  # imports mujoco only when asked for

        return run_handcart(config_path, out_dir, progress=progress, duration=duration)
    if duration is not None:
        raise ValueError("duration: only the mujoco engine shortens a run; set [control] duration instead")
    cfg = load_config(str(config_path))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    model = cfg.model()
    loop = SpatialLoop(cfg)
    steps = cfg.steps
    t, head, tail, err, phi, stopped, modes = [], [], [], [], [], [], []
    wall = time.perf_counter()
    with open(out / "log.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(log_columns(model.n, model.n_j))
        f.flush()
        for _ in range(steps):
            rec = loop.step()
            if not np.all(np.isfinite(rec["u"])):
                raise RuntimeError(f"non-finite input at t = {rec['t']}")  # cannot happen: the controller zeroes it
            w.writerow(_row(rec))
            f.flush()
            t.append(rec["t"])
            head.append(rec["head"])
            tail.append(rec["tail"])
            err.append(rec["error"])
            phi.append(rec["phi_bar"])
            stopped.append(rec["stopped"])
            modes.append(rec["mode"])
    wall = time.perf_counter() - wall
    t = np.array(t)
    head, tail, err, phi = map(np.array, (head, tail, err, phi))
    grip = t >= (cfg.grip_time if cfg.target_type == "handcart" else 0.0)
    pos = [i for i in range(12) if i % 6 < 3]
    ang = [i for i in range(12) if i % 6 >= 3]
    rel = relative_pose_deviation(head[grip], tail[grip]) if grip.any() else np.zeros(0)
    rot = relative_orientation_deviation(head[grip], tail[grip]) if grip.any() else np.zeros(0)
    summary = {
        "config": str(config_path),
        "engine": "spatial-kinematic",
        "steps": int(steps),
        "candidates": int(loop.candidates),
        "distinct_modes": int(len(set(modes))),
        "n": model.n, "n_h": model.n_h, "n_t": model.n_t, "n_j": model.n_j,
        "max_position_error": float(np.abs(err[:, pos]).max()),
        "max_orientation_error": float(np.abs(err[:, ang]).max()),
        "max_position_error_after_grip": float(np.abs(err[grip][:, pos]).max()) if grip.any() else None,
        "max_orientation_error_after_grip": float(np.abs(err[grip][:, ang]).max()) if grip.any() else None,
        "max_relative_pose_deviation_after_grip": float(rel.max()) if rel.size else None,
        "max_relative_orientation_deviation_after_grip": float(rot.max()) if rot.size else None,
        "steps_stopped": int(np.sum(stopped)),
        "max_abs_phi_bar": float(np.abs(phi).max()),
        "max_abs_yaw": float(np.abs(phi[:, :model.n]).max()),
        "final_head": [float(v) for v in head[-1]],
        "final_tail": [float(v) for v in tail[-1]],
        "simulator_max_drift": float(loop.max_drift),
        "wall_time": wall,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary
