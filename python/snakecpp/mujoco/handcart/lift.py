"""Lifting the middle wheels of the 3D robot: the pitch offsets that raise a mode's lifted middle wheels with the
raised head and tail kept as they are."""
from __future__ import annotations

import math

import numpy as np

from ..lifting import planar_wheels, tyre_height_matrix


def middle_lift(n: int, l: float, phi: np.ndarray, grounded: np.ndarray, g0: int, g1: int, lift_height: float,
                track: float, limit: float, ground_weight: float = 30.0, iterations: int = 6) -> np.ndarray:
    """Pitch offsets (n-1,) that lift the mode's middle wheels by ``lift_height`` with the raised parts unchanged.

    The middle (wheels g0..g1, pitch joints g0..g1-1) is a planar snake whose unit at wheel g0 stays put: first
    order in the angles (:func:`snakecpp.mujoco.lifting.tyre_height_matrix` with the rigid placement fixed), weighted
    least squares over both tyres of wheels g0+1..g1 (grounded at 0, weight ``ground_weight``; lifted at
    ``lift_height``, weight raised where a lifted tyre falls below 0.8 of it). The offset on pitch joint g0 is the
    tilt of the first middle span, so the raised head keeps its pose; the one on pitch joint g1 cancels the tilt of
    the last middle link, so the raised tail keeps its pose.
    """
    g = np.asarray(grounded, dtype=bool)
    out = np.zeros(n - 1)
    m = g1 - g0 + 1
    if m < 2 or g[g0:g1 + 1].all():
        return out
    phi_sub = np.concatenate([[0.0], np.asarray(phi, dtype=float)[g0 + 1:g1 + 1]])
    M = tyre_height_matrix(m, l, phi_sub, track)[2:, 3:]  # rows: tyres of sub-wheels 1..m-1; cols: m-1 angles
    gs = g[g0 + 1:g1 + 1]
    target = np.repeat(np.where(gs, 0.0, lift_height), 2)
    weight = np.repeat(np.where(gs, ground_weight, 1.0), 2)
    lifted = np.repeat(~gs, 2)
    ridge = 1e-3 * np.eye(m - 1)
    for _ in range(iterations):
        a = np.linalg.lstsq(np.vstack([M * weight[:, None], ridge]),
                            np.concatenate([target * weight, np.zeros(m - 1)]), rcond=None)[0]
        z = M @ a
        low = lifted & (z < 0.8 * lift_height)
        if not low.any():
            break
        weight[low] *= 4.0
    out[g0:g1] = a
    # Height of yaw joint g1 (front end of the last middle link, l ahead of wheel g1) -> that link's rear-up tilt.
    wheels, theta = planar_wheels(m, l, phi_sub)
    e_last = np.array([math.cos(theta[-1]), math.sin(theta[-1])])
    joint = wheels[-1] + l * e_last
    back = -np.stack([np.cos(theta), np.sin(theta)], axis=1)
    z_joint = float(sum(a[k] * (joint - wheels[k]) @ back[k] for k in range(m - 1)))
    out[g1] = z_joint / l  # q_g1 = q_ctrl - tilt, tilt = (0 - z_joint) / l
    return np.clip(out, -limit, limit)
