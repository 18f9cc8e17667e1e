"""The paper's figure panels (Fig. 6, 7) from a log: ``snakecpp plot DIR``.

Writes PNGs into DIR: ``paths.png`` (control points, targets and CoM in the plane, with body outlines),
``errors.png`` (e_0..e_5), ``mode.png`` (V_m and the grounded / lifted raster), ``joints.png`` (phi with the limit),
and ``figure.png`` with all panels on one page.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .body import body_outline  # noqa: E402
from .logs import Log, read_log  # noqa: E402

ERROR_LABELS = ["$e_1$ x_h [m]", "$e_2$ y_h [m]", r"$e_3$ $\theta_h$ [rad]",
                "$e_4$ x_k [m]", "$e_5$ y_k [m]", r"$e_6$ $\theta_k$ [rad]"]


def _summary_value(run_dir: Path, key: str, default):
    s = run_dir / "summary.json"
    if s.exists():
        return json.loads(s.read_text()).get(key, default)
    return default


def _joint_limit(run_dir: Path) -> float:
    return float(_summary_value(run_dir, "joint_limit", math.pi / 2))


def draw_bodies(ax, log: Log, link_length: float, count: int = 5) -> None:
    """`count` snapshots of the body, evenly in time, darker later; a filled dot is a grounded wheel."""
    steps = np.unique(np.linspace(0, len(log["t"]) - 1, count).round().astype(int))
    phi, g = log.phi, log["grounded"]
    for j, k in enumerate(steps):
        shade = str(0.75 - 0.6 * j / max(1, len(steps) - 1))
        line, wheels = body_outline((log["x_h"][k], log["y_h"][k], log["theta_h"][k]), phi[k], link_length)
        ax.plot(line[:, 0], line[:, 1], "-", color=shade, lw=2.5, solid_capstyle="round", zorder=1,
                label="body, every %.0f s" % (log["t"][steps[1]] - log["t"][steps[0]]) if j == 1 else None)
        ax.scatter(wheels[:, 0], wheels[:, 1], s=9, zorder=2, edgecolors=shade,
                   facecolors=[shade if on else "white" for on in g[k]], linewidths=0.8)
        ax.text(line[0, 0], line[0, 1], f" {log['t'][k]:.0f} s", fontsize=6, color=shade)


def draw_paths(ax, log: Log, title: str = "Paths", link_length: float | None = None):
    if link_length and log.errors.shape[1] == 6 and len(log["t"]) > 1:
        draw_bodies(ax, log, link_length)
    ax.plot(log["xd_h"], log["yd_h"], "k--", lw=1, label="head target")
    ax.plot(log["xd_k"], log["yd_k"], "k:", lw=1, label="2nd point target")
    ax.plot(log["x_h"], log["y_h"], "C0", lw=1.5, label="head")
    ax.plot(log["x_k"], log["y_k"], "C3", lw=1.5, label="2nd point")
    if "x_com" in log:
        ax.plot(log["x_com"], log["y_com"], "C2", lw=1, label="CoM")
    if "x_obj" in log:
        ax.plot(log["x_obj"], log["y_obj"], "C4", lw=1, label="object")
    ax.plot(log["x_h"][0], log["y_h"][0], "C0o")
    ax.plot(log["x_k"][0], log["y_k"][0], "C3o")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)


def draw_errors(axes, log: Log):
    e = log.errors
    for i, ax in enumerate(axes):
        ax.plot(log["t"], e[:, i], lw=1)
        ax.set_ylabel(ERROR_LABELS[i] if e.shape[1] == 6 else f"$e_{{{i + 1}}}$", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")


def draw_modes(ax_vm, ax_raster, log: Log):
    t = log["t"]
    ax_vm.plot(t, log["V_m"], lw=1)
    stopped = log["stopped"] > 0
    if stopped.any():
        ax_vm.plot(t[stopped], log["V_m"][stopped], "r.", ms=2, label="input constraint active")
        ax_vm.legend(fontsize=7)
    ax_vm.set_ylabel("$V_m$")
    ax_vm.grid(alpha=0.3)
    g = log["grounded"]
    dt = t[1] - t[0] if len(t) > 1 else 1.0
    ax_raster.imshow(g.T, aspect="auto", interpolation="nearest", cmap="Reds", vmin=0, vmax=1.4,
                     extent=[t[0], t[-1] + dt, g.shape[1] + 0.5, 0.5])
    ax_raster.set_ylabel("wheel (red = grounded)", fontsize=8)
    ax_raster.set_xlabel("t [s]")


def draw_joints(ax, log: Log, limit: float):
    phi = log.phi
    for i in range(phi.shape[1]):
        ax.plot(log["t"], phi[:, i], lw=1, label=rf"$\phi_{{{i + 1}}}$")
    for s in (-1, 1):
        ax.axhline(s * limit, color="k", ls=":", lw=1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("yaw angle [rad]")
    ax.legend(fontsize=6, ncol=3, loc="best")
    ax.grid(alpha=0.3)


def plot_run(run_dir: str | Path) -> list[Path]:
    """Draws the panels of one run into its directory; returns the files written."""
    run_dir = Path(run_dir)
    log = read_log(run_dir / "log.csv")
    limit = _joint_limit(run_dir)
    link = _summary_value(run_dir, "link_length", None)
    written = []

    fig, ax = plt.subplots(figsize=(6, 5))
    draw_paths(ax, log, link_length=link)
    written.append(_save(fig, run_dir / "paths.png"))

    k = log.errors.shape[1]
    fig, axes = plt.subplots(k, 1, figsize=(7, 1.3 * k), sharex=True)
    draw_errors(axes, log)
    written.append(_save(fig, run_dir / "errors.png"))

    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 4), sharex=True)
    draw_modes(a, b, log)
    written.append(_save(fig, run_dir / "mode.png"))

    fig, ax = plt.subplots(figsize=(7, 3.5))
    draw_joints(ax, log, limit)
    written.append(_save(fig, run_dir / "joints.png"))

    fig = plt.figure(figsize=(13, 9))
    grid = fig.add_gridspec(k + 4, 2)
    draw_paths(fig.add_subplot(grid[: (k + 4) // 2, 0]), log, link_length=link)
    draw_joints(fig.add_subplot(grid[(k + 4) // 2:, 0]), log, limit)
    err_axes = [fig.add_subplot(grid[i, 1]) for i in range(k)]
    draw_errors(err_axes, log)
    draw_modes(fig.add_subplot(grid[k: k + 2, 1]), fig.add_subplot(grid[k + 2: k + 4, 1]), log)
    fig.suptitle(str(run_dir))
    written.append(_save(fig, run_dir / "figure.png"))
    return written


def plot_compare(run_dirs: list[str | Path], out: str | Path, labels: list[str] | None = None) -> Path:
    """Runs side by side: paths, max |phi| against the limit, position / orientation errors, stopped steps."""
    logs = [read_log(Path(d) / "log.csv") for d in run_dirs]
    labels = labels or [Path(d).name for d in run_dirs]
    limit = _joint_limit(Path(run_dirs[0]))
    fig, axes = plt.subplots(len(logs), 4, figsize=(18, 3.6 * len(logs)), squeeze=False)
    for row, (log, label) in enumerate(zip(logs, labels)):
        t = log["t"]
        e = log.errors
        draw_paths(axes[row, 0], log, title=label, link_length=_summary_value(Path(run_dirs[row]), "link_length", None))
        ax = axes[row, 1]
        ax.plot(t, np.abs(log.phi).max(axis=1), lw=1)
        ax.axhline(limit, color="k", ls=":")
        ax.set_title(r"max$_i |\phi_i|$ [rad] (dotted: limit)")
        ax = axes[row, 2]
        ax.semilogy(t, np.maximum(np.hypot(e[:, 0], e[:, 1]), 1e-9), lw=1, label="head")
        ax.semilogy(t, np.maximum(np.hypot(e[:, 3], e[:, 4]), 1e-9), lw=1, label="2nd point")
        ax.axhline(0.005, color="k", ls=":")
        ax.set_title("position error [m] (dotted: 5 mm)")
        ax.legend(fontsize=7)
        ax = axes[row, 3]
        ax.semilogy(t, np.maximum(np.abs(e[:, 2]), 1e-9), lw=1, label=r"$\theta_h$")
        ax.semilogy(t, np.maximum(np.abs(e[:, 5]), 1e-9), lw=1, label=r"$\theta_k$")
        ax.axhline(0.02, color="k", ls=":")
        stopped = log["stopped"] > 0
        ax.set_title(f"orientation error [rad]; stopped {stopped.mean() * 100:.1f} % of steps")
        ax.legend(fontsize=7)
        for a in axes[row, 1:]:
            a.set_xlabel("t [s]")
            a.grid(alpha=0.3)
    return _save(fig, Path(out))


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
