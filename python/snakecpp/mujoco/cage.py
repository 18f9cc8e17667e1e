"""Where a caged object is: the body's loop seen from above, a point-in-polygon test, and the default place of the
object inside the initial body (Section VI-A's caging transport).
"""
from __future__ import annotations

import numpy as np


def body_loop(planar, head, phi) -> np.ndarray:
    """Polygon of the body seen from above: head tip, yaw joints, tail wheel (closed by the tail -> tip edge)."""
    return np.asarray(planar.body_lines(np.asarray(head, float)[None], np.asarray(phi, float)[None]))[0]


def inside(polygon: np.ndarray, point) -> bool:
    """Even-odd rule point-in-polygon test."""
    x, y = point[0], point[1]
    c = False
    m = len(polygon)
    for i in range(m):
        x1, y1 = polygon[i]
        x2, y2 = polygon[(i + 1) % m]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            c = not c
    return c


def _segment_distance(p, a, b) -> float:
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * ab)))


def default_object_position(planar, head, phi, radius: float, clearance: float) -> np.ndarray:
    """The centre of the largest circle inside the initial body loop (coarse grid search).

    The loop's closing edge (tail wheel -> head tip) counts as a wall too, so the object starts well inside.
    Raises ValueError if the circle cannot hold ``radius + clearance``.
    """
    poly = body_loop(planar, head, phi)
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    best, best_d = None, -1.0
    for x in np.linspace(lo[0], hi[0], 61):
        for y in np.linspace(lo[1], hi[1], 61):
            p = np.array([x, y])
            if not inside(poly, p):
                continue
            d = min(_segment_distance(p, poly[i], poly[(i + 1) % len(poly)]) for i in range(len(poly)))
            if d > best_d:
                best, best_d = p, d
    if best is None or best_d < radius + clearance:
        room = max(best_d - clearance, 0.0)
        raise ValueError(f"[object] radius = {radius} does not fit inside the initial body: need <= {room:.4f} m "
                         "for this [initial] phi (or give [object] x, y)")
    return best
