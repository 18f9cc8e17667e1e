"""The planar body as a polyline: outlines for plots and a self-crossing check for summaries.

The kinematic model (Section III) knows nothing of the body's extent: a chain of units may pass through itself
and still satisfy every constraint. A real robot cannot, so a run's summary counts the steps at which the body's
centre line crosses itself (``steps_self_crossing``), and ``snakecpp plot`` draws the body at a few instants.

    line, wheels = body_outline(head, phi, link_length)   # (n + 2, 2) polyline, (n, 2) wheel axles
    self_crossing(line)                                   # True if two non-adjacent segments cross
    count_self_crossings(x_h, y_h, theta_h, phi, l)       # over a whole log, vectorised

Warning: the centre line only. Two units side by side closer than the body's width collide without crossing;
this is a lower bound on self-collision, not a collision check.
"""
from __future__ import annotations

import numpy as np


def body_outline(head, phi, link_length: float) -> tuple[np.ndarray, np.ndarray]:
    """The chain at one instant: the polyline head tip -> yaw joints -> tail wheel (one step of `outlines`), and the
    n wheel axles: wheel i < n - 1 halfway between yaw joints i and i + 1, the tail wheel at the rear end."""
    line = outlines(head[0], head[1], head[2], phi, link_length)[0]
    return line, np.vstack([0.5 * (line[1:-2] + line[2:-1]), line[-1:]])


def outlines(x_h, y_h, theta_h, phi: np.ndarray, link_length: float) -> np.ndarray:
    """body_outline for every step of a log at once, (steps, n + 2, 2): the forward kinematics of the C++ model
    (PlanarModel.body_lines). Each unit (two links, pitch joint at 0) is straight from its yaw joint through its
    wheel, so this polyline is the whole centre line."""
    from . import _core

    phi = np.atleast_2d(np.asarray(phi, float))
    heads = np.column_stack([np.asarray(v, float).reshape(-1) for v in (x_h, y_h, theta_h)])
    return np.asarray(_core.PlanarModel(phi.shape[1], link_length).body_lines(heads, phi))


def self_crossings(lines: np.ndarray) -> np.ndarray:
    """For polylines (steps, points, 2): whether two non-adjacent segments cross properly (touching ends do not)."""
    a, b = lines[:, :-1, None, :], lines[:, 1:, None, :]   # segment i along axis 1
    c, d = lines[:, None, :-1, :], lines[:, None, 1:, :]   # segment j along axis 2

    def side(p, q, r):  # sign of the turn p -> q -> r
        return np.sign((q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0]))

    cross = (side(a, b, c) * side(a, b, d) < 0) & (side(c, d, a) * side(c, d, b) < 0)
    i, j = np.triu_indices(lines.shape[1] - 1, k=2)       # non-adjacent pairs only
    return cross[:, i, j].any(axis=1)


def self_crossing(line: np.ndarray) -> bool:
    """Whether two non-adjacent segments of one polyline cross properly."""
    return bool(self_crossings(np.asarray(line, float)[None])[0])


def count_self_crossings(x_h, y_h, theta_h, phi: np.ndarray, link_length: float) -> tuple[int, int | None]:
    """Steps of a log at which the body crosses itself, and the index of the first (None if never)."""
    hits = self_crossings(outlines(x_h, y_h, theta_h, phi, link_length))
    return int(hits.sum()), (int(np.argmax(hits)) if hits.any() else None)
