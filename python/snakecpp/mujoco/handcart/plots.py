"""Fig. 8-like panels of a handcart run (kinematic or MuJoCo): paths, errors and the cart, joint angles."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ... import _core
from ...logs import read_log


def plot_handcart(run_dir, fig_dir=None, prefix: str = "handcart_", kinematic_dir=None, config=None) -> list[str]:
    """Fig. 8-like panels of a handcart run: paths (top view), errors and the cart, joint angles.

    Writes ``<prefix>paths.png``, ``<prefix>errors.png``, ``<prefix>joints.png`` into ``fig_dir`` (default: the run
    directory) and returns their paths. ``kinematic_dir`` (a kinematic run of the same config) is drawn in grey;
    ``config`` (the TOML) adds the body outline at the start and the end to the paths panel.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ... import spatial as sp
    from ...experiment import load_config

    d = read_log(run_dir)
    k = read_log(kinematic_dir) if kinematic_dir else None
    fig_dir = Path(fig_dir) if fig_dir else Path(run_dir)
    fig_dir.mkdir(parents=True, exist_ok=True)
    t = d["t"]
    files = []

    # Paths, top view.
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=90)
    if config is not None:
        cfg = load_config(config)
        m = sp.model_of(cfg)
        for idx, style in ((0, ":"), (len(t) - 1, "-")):
            head = d.poses("h")[idx]
            q = d.phi[idx]
            pts = np.asarray(m.body_points(head, q))
            ax.plot(pts[:, 0], pts[:, 1], style, color="0.45", lw=1.2,
                    label="body, t = 0" if idx == 0 else f"body, t = {t[idx]:.0f} s")
    if k is not None:
        ax.plot(k["x_h"], k["y_h"], color="0.7", lw=3, label="kinematic head / tail")
        ax.plot(k["x_k"], k["y_k"], color="0.7", lw=3)
    ax.plot(d["xd_h"], d["yd_h"], "k--", lw=1, label="targets")
    ax.plot(d["xd_k"], d["yd_k"], "k--", lw=1)
    ax.plot(d["x_h"], d["y_h"], color="C3", lw=1.2, label="head (mocap)")
    ax.plot(d["x_k"], d["y_k"], color="C0", lw=1.2, label="tail (mocap)")
    has_cart = "x_obj" in d  # a kinematic run has no cart: its panels are left out
    if has_cart:
        ax.plot(d["x_obj"], d["y_obj"], color="C2", lw=1.5, label="cart")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Handcart on MuJoCo: paths (top view)" if has_cart else "Handcart, kinematic: paths (top view)")
    ax.legend(fontsize=7, loc="center left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    files.append(str(fig_dir / f"{prefix}paths.png"))
    fig.savefig(files[-1])
    plt.close(fig)

    # Errors, relative pose, cart.
    grip = t >= t[0]  # the deviation is measured from the first row; the run's summary uses grip_time
    head, tail = d.poses("h"), d.poses("k")
    fig, axs = plt.subplots(4, 1, figsize=(6.4, 8.0), dpi=90, sharex=True)
    names = ["x", "y", "z", "R", "P", "Y"]
    for i in range(3):
        axs[0].plot(t, 1e3 * d[f"e_{i}"], lw=0.8, label=f"head {names[i]}")
        axs[0].plot(t, 1e3 * d[f"e_{i + 6}"], lw=0.8, ls="--", label=f"tail {names[i]}")
        axs[1].plot(t, 1e3 * d[f"e_{i + 3}"], lw=0.8, label=f"head {names[i + 3]}")
        axs[1].plot(t, 1e3 * d[f"e_{i + 9}"], lw=0.8, ls="--", label=f"tail {names[i + 3]}")
    axs[0].set_ylabel("position error [mm]")
    axs[1].set_ylabel("angle error [mrad]")
    for a in axs[:2]:
        a.legend(fontsize=6, ncol=6, loc="upper left")
    g = t >= 5.0 if t[-1] > 5.0 else grip
    rel = np.full(len(t), np.nan)
    rot = np.full(len(t), np.nan)
    rel[g] = sp.relative_pose_deviation(head[g], tail[g])
    rot[g] = sp.relative_orientation_deviation(head[g], tail[g])
    axs[2].plot(t, 1e3 * rel, color="C4", lw=0.6, alpha=0.5, label="tail in head frame, mocap: |change| [mm]")
    axs[2].plot(t, 1e3 * rot, color="C5", lw=0.6, alpha=0.5, label="relative orientation, mocap [mrad]")
    if "rel_pos_true" in d:
        axs[2].plot(t, 1e3 * d["rel_pos_true"], color="C4", lw=1.2, label="tail in head frame, physics [mm]")
        axs[2].plot(t, 1e3 * d["rel_rot_true"], color="C5", lw=1.2, label="relative orientation, physics [mrad]")
    if k is not None:
        kh, kt = k.poses("h"), k.poses("k")
        kg = k["t"] >= 5.0
        axs[2].plot(k["t"][kg], 1e3 * sp.relative_pose_deviation(kh[kg], kt[kg]), color="0.6", lw=1.5,
                    label="kinematic [mm]")
    axs[2].set_ylabel("relative pose")
    axs[2].legend(fontsize=6, loc="upper left")
    c0 = np.argmax(g)
    travel_target = d["xd_h"] - d["xd_h"][c0]
    if has_cart:
        axs[3].plot(t, 1e3 * (d["x_obj"] - d["x_obj"][c0] - travel_target), label="cart travel - target [mm]")
        axs[3].plot(t, 1e3 * (d["y_obj"] - d["y_obj"][c0]), label="cart lateral [mm]")
        axs[3].plot(t, 1e3 * _core.wrap_angles(d["yaw_obj"] - d["yaw_obj"][c0]), label="cart yaw [mrad]")
        axs[3].legend(fontsize=6, loc="upper left")
    else:
        axs[3].text(0.5, 0.5, "no cart in a kinematic run (--engine mujoco has one)", ha="center", va="center",
                    transform=axs[3].transAxes)
    axs[3].set_ylabel("cart")
    axs[3].set_xlabel("t [s]")
    for a in axs:
        a.grid(alpha=0.3)
        a.axvline(5.0, color="0.5", lw=0.6)
    fig.tight_layout()
    files.append(str(fig_dir / f"{prefix}errors.png"))
    fig.savefig(files[-1])
    plt.close(fig)

    # Joint angles.
    nj, n = d.n, d.wheels
    fig, axs = plt.subplots(2, 1, figsize=(6.4, 5.0), dpi=90, sharex=True)
    for i in range(n):
        axs[0].plot(t, d[f"phi_{i}"], lw=0.7)
    for i in range(n, nj):
        axs[1].plot(t, d[f"phi_{i}"], lw=0.8, label=f"phi_{i}")
    axs[0].set_ylabel("yaw joints [rad]")
    axs[1].set_ylabel("raised pitch joints [rad]")
    axs[1].legend(fontsize=6, ncol=6)
    axs[1].set_xlabel("t [s]")
    for a in axs:
        a.grid(alpha=0.3)
    fig.tight_layout()
    files.append(str(fig_dir / f"{prefix}joints.png"))
    fig.savefig(files[-1])
    plt.close(fig)
    return files
