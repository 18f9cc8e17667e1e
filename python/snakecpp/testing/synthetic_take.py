"""Synthetic calibration takes with a known truth, written independently of the C++ code (NumPy kinematics).

This module is a test oracle, and the one place in the package where NumPy redoes the core's geometry on purpose:
a take generated with the core's own kinematics could not catch an error in them. ``tests/test_synthetic_take.py``
checks the two against each other.

    from snakecpp.testing.synthetic_take import Truth, make_recording, write_config
    take, joints = make_recording(folder, Truth(), seed=1, duration=30.0)
    config = write_config(folder / "robot.toml", Truth())
    # snakecpp calibrate --config robot.toml --mocap take.csv --joints joints.csv --out cal/

``make_recording`` writes a Motive CSV export (format 1.25 with the Parent row, or 1.23; Y-up or Z-up; metres or
millimetres; extra rigid body and marker columns as Motive writes them) and a joint log (t, joint_1..joint_{2n-1})
for a slow serpenoid with a moving head, with the noise of the calibration issue: 1 mm and 0.1 deg on the mocap,
joint readings quantised to 2 pi / 4096, 2 % of frames with a body occluded, mocap at 120 Hz, joints at 50 Hz.
Used by the calibration tests and by bench/bench_calib.py.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # the oracle itself does not use the core
    from snakecpp._core import calib


@dataclass
class Truth:
    n: int = 9
    link_length: float = 0.0695
    yaw_offsets: list[float] = field(default_factory=lambda: [0.026, -0.031, 0.008, 0.022, -0.015,
                                                                0.011, -0.024, 0.019, -0.012])
    head_body: tuple[float, float, float] = (-0.028, 0.0035, 0.04)
    tail_body: tuple[float, float, float] = (0.015, -0.0045, -0.03)


def true_phi(n: int, t: np.ndarray) -> np.ndarray:
    """True yaw angles (len(t), n): two travelling waves, slow enough for a wheeled snake."""
    i = np.arange(n)[None, :]
    t = np.asarray(t)[:, None]
    return (0.5 * np.sin(2 * np.pi * 0.07 * t - 0.8 * i) + 0.3 * np.sin(2 * np.pi * 0.027 * t + 1.9 * i)
            + 0.08 * np.cos(2 * np.pi * 0.011 * t))


def true_head(t: np.ndarray) -> np.ndarray:
    """True head tip pose (len(t), 3) on the floor."""
    t = np.asarray(t)
    return np.stack([1.0 + 0.4 * np.sin(2 * np.pi * 0.009 * t), 0.3 * np.cos(2 * np.pi * 0.014 * t),
                     -0.5 + 0.8 * np.sin(2 * np.pi * 0.018 * t)], axis=1)


def tail_wheel(link_length: float, phi: np.ndarray) -> np.ndarray:
    """Tail wheel pose (N, 3) in the head link frame (tip at the origin, x forward): the geometry of docs/conventions.md."""
    l = link_length
    N, n = phi.shape
    theta = np.zeros(N)
    joint = np.stack([-l * np.ones(N), np.zeros(N)], axis=1)
    for i in range(n):
        theta = theta + phi[:, i]
        e = np.stack([np.cos(theta), np.sin(theta)], axis=1)
        wheel = joint - l * e
        joint = joint - 2 * l * e
    return np.column_stack([wheel, theta])


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Planar a ∘ b, row-wise."""
    a = np.atleast_2d(a)
    b = np.atleast_2d(b)
    c, s = np.cos(a[:, 2]), np.sin(a[:, 2])
    return np.column_stack([a[:, 0] + c * b[:, 0] - s * b[:, 1], a[:, 1] + s * b[:, 0] + c * b[:, 1],
                            a[:, 2] + b[:, 2]])


def _quaternions(yaw: np.ndarray, up_axis: str, noise: np.ndarray) -> np.ndarray:
    """(N, 4) quaternions x y z w of a yaw about the up axis, perturbed by world rotation vectors `noise`."""
    N = len(yaw)
    b = np.zeros((N, 4))
    b[:, 3] = np.cos(yaw / 2)
    b[:, 1 if up_axis == "y" else 2] = np.sin(yaw / 2)
    d = np.column_stack([noise / 2, np.ones(N)])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    dx, dy, dz, dw = d.T
    bx, by, bz, bw = b.T
    return np.column_stack([dw * bx + dx * bw + dy * bz - dz * by, dw * by - dx * bz + dy * bw + dz * bx,
                            dw * bz + dx * by - dy * bx + dz * bw, dw * bw - dx * bx - dy * by - dz * bz])


def make_recording(directory: Path, truth: Truth = Truth(), seed: int = 0, duration: float = 60.0,
                   mocap_rate: float = 120.0, joint_rate: float = 50.0, joint_phase: float = 0.0047,
                   units: str = "Millimeters", version: str = "1.25", up_axis: str = "y",
                   occluded: float = 0.02, sigma_position: float = 1e-3, sigma_rotation: float = math.radians(0.1),
                   quantum: float = 2 * math.pi / 4096, head_name: str = "snake_head",
                   tail_name: str = "snake_tail") -> tuple[Path, Path]:
    """Writes take.csv and joints.csv into `directory`; returns their paths."""
    rng = np.random.default_rng(seed)
    directory = Path(directory)
    scale = {"Millimeters": 1000.0, "Centimeters": 100.0, "Meters": 1.0}[units]
    frames = int(round(duration * mocap_rate))
    t = np.arange(frames) / mocap_rate
    tip = true_head(t)
    phi = true_phi(truth.n, t)
    hb = compose(tip, np.array(truth.head_body)[None, :].repeat(frames, 0))
    tb = compose(compose(tip, tail_wheel(truth.link_length, phi)),
                 np.array(truth.tail_body)[None, :].repeat(frames, 0))
    blank = np.full(frames, -1)
    occ = rng.random(frames) < occluded
    blank[occ] = rng.integers(0, 2, occ.sum())
    cols: list[tuple[str, str, str, str, str]] = []
    for name, rid in ((head_name, "1"), (tail_name, "2")):
        cols += [("Rigid Body", name, rid, "Rotation", a) for a in "XYZW"]
        cols += [("Rigid Body", name, rid, "Position", a) for a in "XYZ"]
        cols += [("Rigid Body", name, rid, "Mean Marker Error", "")]
        cols += [("Rigid Body Marker", f"{name}:Marker{m}", rid, "Position", a) for m in (1, 2) for a in "XYZ"]
    cols += [("Marker", "Unlabeled 1000", "0", "Position", a) for a in "XYZ"]
    lines = [f"Format Version,{version},Take Name,synthetic,Take Notes,,Capture Frame Rate,{mocap_rate:.6f},"
             f"Export Frame Rate,{mocap_rate:.6f},Capture Start Time,2026-12-13 09.00.00.000 AM,"
             f"Total Frames in Take,{frames},Total Exported Frames,{frames},Rotation Type,Quaternion,"
             f"Length Units,{units},Coordinate Space,Global", ""]
    lines.append(",Type," + ",".join(c[0] for c in cols))
    lines.append(",Name," + ",".join(c[1] for c in cols))
    lines.append(",ID," + ",".join(c[2] for c in cols))
    if version == "1.25":
        lines.append(",Parent," + ",".join("" for _ in cols))
    lines.append(",," + ",".join(c[3] for c in cols))
    lines.append("Frame,Time (Seconds)," + ",".join(c[4] for c in cols))
    blocks = []
    for b, pose in enumerate((hb, tb)):
        q = _quaternions(pose[:, 2], up_axis, sigma_rotation * rng.standard_normal((frames, 3)))
        h = 0.08 * np.ones(frames)
        pos = (np.column_stack([pose[:, 0], h, -pose[:, 1]]) if up_axis == "y"
               else np.column_stack([pose[:, 0], pose[:, 1], h]))
        pos = (pos + sigma_position * rng.standard_normal((frames, 3))) * scale
        markers = np.column_stack([pos + 0.01 * scale, pos - 0.01 * scale])
        blocks.append((q, pos, markers))
    unlabeled = rng.random((frames, 3)) * scale
    for k in range(frames):
        cells = [str(k), f"{t[k]:.6f}"]
        for b, (q, pos, markers) in enumerate(blocks):
            if blank[k] == b:
                cells += [""] * 14
            else:
                cells += [f"{v:.6f}" for v in q[k]] + [f"{v:.6f}" for v in pos[k]] + [f"{0.0002 * scale:.6f}"]
                cells += [f"{v:.6f}" for v in markers[k]]
        cells += [f"{v:.6f}" for v in unlabeled[k]]
        lines.append(",".join(cells))
    take = directory / "take.csv"
    take.write_text("\n".join(lines) + "\n")

    samples = int((duration - joint_phase) * joint_rate)
    tj = joint_phase + np.arange(samples) / joint_rate
    reading = true_phi(truth.n, tj) - np.asarray(truth.yaw_offsets)[None, :]
    reading = np.round(reading / quantum) * quantum
    header = ["t"] + [f"joint_{i}" for i in range(1, 2 * truth.n)]
    rows = [",".join(header)]
    for k in range(samples):
        vals = [f"{tj[k]:.6f}"]
        for i in range(truth.n):
            vals.append(f"{reading[k, i]:.10f}")
            if i + 1 < truth.n:
                vals.append("0")
        rows.append(",".join(vals))
    joints = directory / "joints.csv"
    joints.write_text("\n".join(rows) + "\n")
    return take, joints


def write_config(path: Path, truth: Truth = Truth(), extra: str = "", head_name: str = "snake_head",
                 tail_name: str = "snake_tail", up_axis: str = "y") -> Path:
    """A robot config whose gauge values (the rigid bodies' yaws) are the truth; the rest starts nominal."""
    path = Path(path)
    path.write_text(
        f"[robot]\nn = {truth.n}\nlink_length = 0.0685\n"
        f"[mocap]\nup_axis = \"{up_axis}\"\nhead_body = \"{head_name}\"\ntail_body = \"{tail_name}\"\n"
        f"[calibration]\nhead_body = [0.0, 0.0, {truth.head_body[2]!r}]\ntail_body = [0.0, 0.0, {truth.tail_body[2]!r}]\n"
        + extra)
    return path


def z_scores(cal: Mapping[str, Any] | calib.CalibrationResult, truth: Truth) -> dict[str, float]:
    """(estimate - truth) / sigma of every calibrated parameter with sigma > 0.

    ``cal`` is either the [calibration] table of a calib.toml as ``tomllib`` reads it, or the
    ``snakecpp._core.calib.CalibrationResult`` of ``snakecpp.calibrate.run_calibration``.
    """
    if not isinstance(cal, Mapping):
        r = cal
        cal = {name: getattr(r.estimate, name) for name in ("link_length", "yaw_offsets", "head_body", "tail_body")}
        cal.update({name + "_sigma": getattr(r, name + "_sigma")
                    for name in ("link_length", "yaw_offsets", "head_body", "tail_body")})
    z = {}
    pairs = [("link_length", cal["link_length"], truth.link_length, cal["link_length_sigma"])]
    for i in range(truth.n):
        pairs.append((f"yaw_offsets[{i}]", cal["yaw_offsets"][i], truth.yaw_offsets[i], cal["yaw_offsets_sigma"][i]))
    for name in ("head_body", "tail_body"):
        for i in range(3):
            pairs.append((f"{name}[{i}]", cal[name][i], getattr(truth, name)[i], cal[name + "_sigma"][i]))
    for name, est, tru, sd in pairs:
        if sd > 0:
            z[name] = (est - tru) / sd
    return z
