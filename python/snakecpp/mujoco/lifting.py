"""Pitch angles that lift the wheels of a mode (pure NumPy, no MuJoCo needed).

The paper lifts a wheel "by adjacent pitch joints" (Fig. 2). With the body straight, lifting wheel i by
H = 2 l sin a is the pattern +a, -2a, +a on pitch joints i-1, i, i+1: the two 2l spans next to wheel i tilt by
+-a and the body behind wheel i+1 is level again. On a curved body a fixed pattern lifts too little (the half of
a span behind a bent yaw joint rises only by cos(phi)) and tilts grounded neighbours off the floor, so this
module solves for the pitch angles from the desired axle heights instead:

    z_j = z_0 + sum_{k<j} a_k d_kj,    d_kj = (P_j - P_k) . (-e(theta_k))

(first order in the pitch angles a_k; a rotation a_k about the lateral axis of pitch joint k raises a point by
a_k times its distance behind the joint along unit k's heading). With the head link level, z_0 = h_0 and the
triangular system gives a_0, ..., a_{n-2} from h_1, ..., h_{n-1}. On a straight body it reproduces +a, -2a, +a
exactly; adjacent lifted wheels superpose (wheels i and i+1: +a, -a, -a, +a).

Because every grounded axle is placed at height 0 and the head is level, the commanded shape rests on exactly
the grounded wheels: the floor is the plane through them.

\\warning First order: the error is about l a^2 (0.1 mm for a = 2 deg). The roll of a tyre pair whose unit is
turned against the tilted span moves its two tyres by +-track * a * sin(angle) (about 1 mm): a grounded pair may
rest on one tyre, which still gives the lateral constraint of eq. (1).
"""
from __future__ import annotations

import numpy as np


def planar_wheels(n: int, link_length: float, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Wheel axle positions (n, 2) and headings (n,) with the head tip at the origin, theta_h = 0 (the C++ model's
    forward kinematics, PlanarModel.wheel_poses)."""
    from .. import _core

    phi = np.asarray(phi, dtype=float)
    if phi.shape != (n,):
        raise ValueError(f"phi has shape {phi.shape}, expected ({n},)")
    poses = np.asarray(_core.PlanarModel(n, link_length).wheel_poses(np.zeros(3), phi))
    return poses[:, :2].copy(), poses[:, 2].copy()


def pitch_targets(
    n: int,
    link_length: float,
    phi: np.ndarray,
    grounded: np.ndarray,
    lift_height: float,
    limit: float = 0.5,
    track: float = 0.0,
) -> tuple[np.ndarray, float]:
    """Pitch angles (n-1,) that put lifted wheels at ``lift_height`` and grounded ones at 0, and the head height z_0.

    ``grounded`` is a bool vector (true = grounded). With ``track`` > 0 (lateral offset of each tyre of a pair
    from the axle centre) the height of a wheel is that of its *lower* tyre, so that a pair whose unit is rolled
    by a tilted span still touches the floor. Angles are clipped to +-``limit``. Positive = rear part up, the
    MJCF's convention.
    """
    g = np.asarray(grounded, dtype=bool)
    if g.shape != (n,):
        raise ValueError(f"grounded has shape {g.shape}, expected ({n},)")
    if not g.any():
        raise ValueError("grounded: a mode must ground at least one wheel")
    h = np.where(g, 0.0, float(lift_height))
    wheels, theta = planar_wheels(n, link_length, phi)
    back = -np.stack([np.cos(theta), np.sin(theta)], axis=1)  # -e(theta_k)
    left = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    a = np.zeros(n - 1)
    z0 = h[0]
    for j in range(1, n):
        # Both tyres of pair j: z = z0 + sum_{k<j} a_k (T - P_k) . (-e_k); solve for a_{j-1} so that the lower one
        # sits at h_j. Each tyre's height rises with a_{j-1} (b > 0), so a* = max over tyres of (h - c) / b.
        best = -np.inf
        for side in ((1.0, -1.0) if track > 0 else (0.0,)):
            tyre = wheels[j] + side * track * left[j]
            c = z0 + float(a[: j - 1] @ np.einsum("kd,kd->k", tyre - wheels[: j - 1], back[: j - 1]))
            b = max(float((tyre - wheels[j - 1]) @ back[j - 1]), 0.3 * link_length)
            best = max(best, (h[j] - c) / b)
        a[j - 1] = np.clip(best, -limit, limit)
    return a, z0


def tyre_height_matrix(n: int, link_length: float, phi: np.ndarray, track: float) -> np.ndarray:
    """(2n, n+2) first-order map from x = (z_0, w_x, w_y, a_0..a_{n-2}) to the heights of the 2n tyre bottoms.

    z_0 is the height of the head tip, (w_x, w_y) a small tilt of the whole body about the head tip (rotation
    vector, world axes with theta_h = 0), a_k the pitch angles. Row 2j is the left tyre of pair j, 2j+1 the right.
    The C++ one (``snakecpp._core.tyre_height_matrix``, cpp/include/snakecpp/planar/lift_shape.hpp).
    """
    from .. import _core

    return np.asarray(_core.tyre_height_matrix(_core.PlanarModel(n, link_length), np.asarray(phi, dtype=float),
                                               float(track)))


def pitch_targets_tyres(
    n: int,
    link_length: float,
    phi: np.ndarray,
    grounded: np.ndarray,
    lift_height: float,
    track: float,
    limit: float = 0.5,
    ground_weight: float = 30.0,
    min_lift_fraction: float = 0.8,
    iterations: int = 6,
) -> tuple[np.ndarray, np.ndarray]:
    """Pitch angles for mode ``grounded`` by weighted least squares over *both tyres of every pair*.

    Unknowns: the pitch angles and the rigid placement of the body (height, two tilts). Rows: every tyre of a
    grounded pair at 0 (weight ``ground_weight``), every tyre of a lifted pair at ``lift_height`` (weight 1). The
    rigid tilts are free, so the body is designed to rest on all of its grounded tyres at once, not on the inner
    tyres of a curved body only (which, with the centre of mass outside them, tips the whole body onto a lifted
    wheel: seen in the caging shape of Section VI-A). Lifted tyres designed below ``min_lift_fraction`` of the
    lift get their weight raised and the fit is redone (at most ``iterations`` times).

    This is the shape that ``snake-controller`` commands to the pitch servos too: the one C++ solve,
    ``snakecpp._core.lift_shape`` (cpp/include/snakecpp/planar/lift_shape.hpp).

    Returns (pitch angles (n-1,), designed tyre heights (n, 2)).
    """
    from .. import _core

    g = np.asarray(grounded, dtype=bool)
    if g.shape != (n,):
        raise ValueError(f"grounded has shape {g.shape}, expected ({n},)")
    if not g.any():
        raise ValueError("grounded: a mode must ground at least one wheel")
    pitch, tyres = _core.lift_shape(_core.PlanarModel(n, link_length), np.asarray(phi, dtype=float), g,
                                    float(lift_height), float(track), limit=float(limit),
                                    ground_weight=float(ground_weight), min_lift_fraction=float(min_lift_fraction),
                                    iterations=int(iterations))
    return np.asarray(pitch), np.asarray(tyres)
