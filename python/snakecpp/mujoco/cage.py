"""Where a caged object is: the body's loop seen from above, a point-in-polygon test, the default place of the
object inside the initial body, and its place against the body as it stands (Section VI-A's caging transport).
"""
from __future__ import annotations

import numpy as np

from .model import LINK_BOX_HALF_LENGTH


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


def body_footprint(true_model, params, head, phi, object_height: float) -> np.ndarray:
    """The parts of the MuJoCo body that an upright cylinder of ``object_height`` can touch, seen from above.

    (m, 5) rows ``[x, y, heading, half_length, half_width]`` of rectangles: the 2n link boxes, then the 2n tyre
    cylinders (left, right of every axle), at the pose ``head``, ``phi`` of the model ``true_model`` (the robot's
    own link length; the positions are its forward kinematics). The sizes are those that :func:`.model.build_mjcf`
    gives the geoms of ``params``; a tyre's half length is its half chord at the object's top where the object is
    lower than the axle, and links above the object's top are left out.
    """
    pts = [np.asarray(head, float)[:2]]
    joints = np.asarray(true_model.joint_positions(head, phi))
    axles = np.asarray(true_model.wheel_poses(head, phi))
    for i in range(true_model.n):  # head tip, joint 0, axle 0, joint 1, ..., joint n-1, axle n-1
        pts += [joints[i], axles[i, :2]]
    pts = np.asarray(pts)
    p, rows = params, []
    if object_height > p.wheel_radius - p.link_half_height:  # the links' boxes reach down to the object's top
        for a, b in zip(pts[:-1], pts[1:]):  # link k between consecutive points (build_mjcf's body tree)
            mid, d = 0.5 * (a + b), b - a
            rows.append([mid[0], mid[1], np.arctan2(d[1], d[0]), LINK_BOX_HALF_LENGTH * true_model.link_length,
                         p.link_half_width])
    r = p.wheel_radius
    chord = r if object_height >= r else np.sqrt(max(r * r - (r - object_height) ** 2, 0.0))
    for x, y, th in axles:
        side = p.wheel_track * np.array([-np.sin(th), np.cos(th)])
        for sgn in (1.0, -1.0):
            rows.append([x + sgn * side[0], y + sgn * side[1], th, chord, p.tyre_half_width])
    return np.asarray(rows)


def _box_signed_distance(boxes: np.ndarray, c) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance from point ``c`` to every rectangle of ``boxes`` (> 0 outside), and the outward unit vector
    of each at ``c`` (from the rectangle's nearest boundary point towards ``c``)."""
    c = np.asarray(c, float)
    cos, sin = np.cos(boxes[:, 2]), np.sin(boxes[:, 2])
    dx, dy = c[0] - boxes[:, 0], c[1] - boxes[:, 1]
    q = np.stack([cos * dx + sin * dy, -sin * dx + cos * dy], axis=1)  # c in each rectangle's frame
    half = boxes[:, 3:5]
    e = np.abs(q) - half
    outside = np.linalg.norm(np.maximum(e, 0.0), axis=1)
    inside = np.minimum(e.max(axis=1), 0.0)
    local = np.where(e > 0, np.maximum(e, 0.0) * np.sign(q), 0.0)
    deep = outside == 0  # inside: out through the nearest side
    axis = np.argmax(e, axis=1)
    local[deep, axis[deep]] = np.where(q[deep, axis[deep]] >= 0, 1.0, -1.0)
    local /= np.maximum(np.linalg.norm(local, axis=1), 1e-15)[:, None]
    normal = np.stack([cos * local[:, 0] - sin * local[:, 1], sin * local[:, 0] + cos * local[:, 1]], axis=1)
    return outside + inside, normal


def body_clearance(footprint: np.ndarray, centre, radius: float) -> float:
    """Clearance [m] between a cylinder of ``radius`` at ``centre`` and the nearest part of ``footprint`` (< 0: they
    overlap)."""
    return float(_box_signed_distance(footprint, centre)[0].min() - radius)


def object_against_body(footprint: np.ndarray, start, radius: float, gap: float) -> np.ndarray:
    """The cylinder's centre ``gap`` [m] from the nearest part of ``footprint``, reached from ``start`` along one line.

    The line runs from ``start`` towards that part's nearest point (away from it where the cylinder is nearer than
    ``gap`` or overlaps it): where an operator sets the object down and slides it against the body as it stands.
    The first point of the line at that clearance is taken, so no other part comes nearer. Raises ValueError if no
    point of the line within 1 m has the clearance.
    """
    start = np.asarray(start, float)
    dist, normal = _box_signed_distance(footprint, start)
    nearest = int(np.argmin(dist))
    d0 = dist[nearest] - radius
    toward = d0 > gap
    direction = -normal[nearest] if toward else normal[nearest]
    t = 0.0
    for _ in range(2000):  # sphere tracing: the clearance changes at most as fast as the centre moves
        d = body_clearance(footprint, start + t * direction, radius)
        miss = d - gap if toward else gap - d
        if miss <= 1e-9:
            return start + t * direction
        t += miss
        if t > 1.0:
            break
    raise ValueError(f"[object] place = \"body\": no point within 1 m of ({start[0]:.4f}, {start[1]:.4f}) along the "
                     f"line {'towards' if toward else 'away from'} the nearest part of the body is gap = {gap} m from it")
