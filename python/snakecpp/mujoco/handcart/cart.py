"""The cart of Section VI-B on MuJoCo: its parameters (the [object] keys of a 3D config) and its MJCF, with the
forks the robot holds its handle in.

How the robot holds the handle: each end link carries a rigid **fork** (an arm along the link, then a back wall, a
floor and a low front lip around a horizontal pipe), and the pipe lies in the two forks by **contact only**. The paper
says why this is the right model: "If the robot does not maintain the relative position and orientation between the
two control points, the control point separates from the pipe of the handcart". A weld or connect equality would hold
the handle whatever the controller does (and fight the servos through the closed loop), so it could not show that
failure; contact can. The pipe can leave a fork upward (the fork drops or the other end lifts the handle), forward
(the fork falls behind the pipe by more than the clearance + lip), or slide along the pipe sideways (friction only)
until a post stops it.

The arms make the two forks meet one straight pipe perpendicular to the travel: the tail's reaches past its tyres by
``[object] tail_reach``; the head's length follows from the config's grip pose. The pipe sits at the handle height;
the forks start below it and take it as the target raises them during ``grip_time``. The cart: a platform ahead of
the pipe, two posts, a fixed rear axle of two free (passive) wheels and two frictionless ball casters at the front
(a shopping-cart layout: it rolls along its heading and turns about its rear axle).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import mujoco
import numpy as np

from ... import _core
from ... import spatial as sp
from ..model import _LINK, _OBJECT


#: The 3D config's defaults of [object] (the C++ schema holds them).
_CART = _core.parse_config("[robot]\nn = 9\n[spatial]\nn_h = 0\nn_t = 0\n").object


@dataclass
class CartParams:
    """The cart; the paper gives no numbers for it. The config's [object] keys set the first eight (their defaults
    are the C++ schema's, docs/configuration.md); ``margin`` and ``min_head_reach`` are the geometry's own."""

    mass: float = _CART.mass  #: platform mass [kg]
    handle_radius: float = _CART.handle_radius  #: radius of the handle pipe [m]
    wheel_radius: float = _CART.wheel_radius  #: cart wheel / caster radius [m]
    length: float = _CART.length  #: platform length along the travel [m]
    friction: float = _CART.friction  #: pipe-fork friction [-]
    wheel_frictionloss: float = _CART.wheel_frictionloss  #: axle dry friction of a cart wheel [N m] (rolling resistance)
    tail_reach: float = _CART.tail_reach  #: fork arm of the tail beyond its axle [m] (> tyre radius + pipe radius)
    clearance: float = _CART.clearance  #: gap between the pipe and the fork walls [m]
    margin: float = 0.08  #: pipe length beyond each fork [m] (the posts stop a fork sliding further)
    min_head_reach: float = 0.02  #: shortest head arm [m]

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise ValueError(f"object.{f.name} = {v!r} is out of range: need a finite value > 0")
        if self.handle_radius > 0.03:
            raise ValueError(f"object.handle_radius = {self.handle_radius!r} is out of range: need <= 0.03 m")
        if self.clearance > 0.005:
            raise ValueError(f"object.clearance = {self.clearance!r} is out of range: need <= 0.005 m")



def cart_params(obj) -> CartParams:
    """CartParams of a 3D config's [object] section (checked by the C++ schema)."""
    return CartParams(mass=obj.mass, handle_radius=obj.handle_radius, wheel_radius=obj.wheel_radius,
                      length=obj.length, friction=obj.friction, wheel_frictionloss=obj.wheel_frictionloss,
                      tail_reach=obj.tail_reach, clearance=obj.clearance)


def quat(R: np.ndarray) -> np.ndarray:
    """The unit quaternion (w, x, y, z) of a rotation matrix, as MuJoCo stores it."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).ravel())
    return q


@dataclass
class GripDesign:
    """Where the forks meet the pipe at the grip pose: the arm lengths and the pipe centre at each fork."""

    reach_head: float  #: arm of the head fork beyond the head tip [m]
    reach_tail: float  #: arm of the tail fork beyond the tail axle [m]
    grip_head: np.ndarray  #: pipe centre at the head fork, grip pose (axle-plane z)
    grip_tail: np.ndarray  #: pipe centre at the tail fork


def design_grip(c: CartParams, grip: np.ndarray, travel: np.ndarray) -> GripDesign:
    """Arm lengths so that both forks meet one pipe perpendicular to the travel at the grip pose `grip` (w_bar)."""
    tip, head_dir = grip[0:3], np.asarray(sp.rotation(grip[3:6]))[:, 0]
    tail, tail_dir = grip[6:9], -np.asarray(sp.rotation(grip[9:12]))[:, 0]  # the tail link's x axis points back
    if head_dir @ travel < 0.5 or tail_dir @ travel < 0.5:
        raise ValueError("the grip pose must point head and tail along the travel (+x) to hold the handle")
    d_t = c.tail_reach
    d_h = ((tail + d_t * tail_dir - tip) @ travel) / (head_dir @ travel)
    if d_h < c.min_head_reach:
        d_t += (c.min_head_reach - d_h) * (head_dir @ travel) / (tail_dir @ travel)
        d_h = c.min_head_reach
    g = GripDesign(float(d_h), float(d_t), tip + d_h * head_dir, tail + d_t * tail_dir)
    if abs(g.grip_head[2] - g.grip_tail[2]) > 1e-6:
        raise ValueError("the grip pose must put head and tail at one height (a horizontal handle)")
    return g


def add_fork(c: CartParams, body, name: str, end: float, out: float, reach: float) -> None:
    """Arm + fork on an end link: ``end`` = x of the control point in the link frame, ``out`` = +-1 along x."""
    r, cl, t, w = c.handle_radius, c.clearance, 0.004, 0.012
    ctype, caff = _LINK

    def box(nm, s, z, hx, hz, hy=w, mass=0.004):
        g = body.add_geom()
        g.name, g.type = f"{name}_{nm}", mujoco.mjtGeom.mjGEOM_BOX
        g.pos = [end + out * s, 0.0, z]
        g.size = [hx, hy, hz]
        g.mass, g.contype, g.conaffinity = mass, ctype, caff
        g.friction = [c.friction, 0.005, 0.0001]
        g.rgba = [0.85, 0.85, 0.2, 1.0]

    s_wall = reach - r - cl - t / 2
    box("arm", s_wall / 2, 0.0, s_wall / 2, 0.004, hy=0.006, mass=0.01)
    box("back", s_wall, (-cl - t) / 2, t / 2, (2 * r + cl + t) / 2)
    box("floor", reach, -(r + cl + t / 2), r + cl + t, t / 2)
    box("lip", reach + r + cl + t / 2, -(r + cl + t) / 2, t / 2, (r + cl + t) / 2)
    s = body.add_site()
    s.name, s.pos, s.size, s.rgba = f"{name}_grip", [end + out * reach, 0.0, 0.0], [0.003, 0, 0], [1, 0, 0, 1]


def add_cart(spec, c: CartParams, g: GripDesign, travel: np.ndarray, axle_height: float) -> tuple[np.ndarray, float]:
    """The cart body (free joint) under the pipe between the two grip points; returns its start (x, y, yaw) and the
    pipe's half length. The cart frame: origin on the floor under the middle of the pipe, x along the travel, y
    along the pipe; `axle_height` lifts the pipe from the axle plane to world z."""
    gh, gt = g.grip_head, g.grip_tail
    mid = (gh + gt) / 2
    yaw = math.atan2(travel[1], travel[0])
    half = float(np.linalg.norm((gt - gh)[:2])) / 2 + c.margin
    hz = mid[2] + axle_height  # world height of the pipe axis (axle plane -> floor)
    cart = spec.worldbody.add_body()
    cart.name, cart.pos, cart.quat = "cart", [mid[0], mid[1], 0.0], [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
    j = cart.add_freejoint()
    j.name = "cart_root"
    ctype, caff = _OBJECT
    zp = c.wheel_radius + 0.025  # platform centre height

    def geom(nm, kind, mass, rgba, **kw):
        gm = cart.add_geom()
        gm.name, gm.type, gm.mass, gm.rgba = nm, kind, mass, rgba
        gm.contype, gm.conaffinity = ctype, caff
        gm.friction = [c.friction, 0.005, 0.0001]
        for k, v in kw.items():
            setattr(gm, k, v)
        return gm

    geom("cart_handle", mujoco.mjtGeom.mjGEOM_CAPSULE, 0.05, [0.2, 0.7, 0.3, 1],
         fromto=[0, -half, hz, 0, half, hz], size=[c.handle_radius, 0, 0])
    for side in (-1, 1):
        geom(f"cart_post_{'l' if side > 0 else 'r'}", mujoco.mjtGeom.mjGEOM_CAPSULE, 0.02, [0.2, 0.7, 0.3, 1],
             fromto=[0, side * half, hz, 0.03, side * half, zp], size=[0.008, 0, 0])
    geom("cart_platform", mujoco.mjtGeom.mjGEOM_BOX, c.mass, [0.55, 0.4, 0.25, 1],
         pos=[0.03 + c.length / 2, 0, zp], size=[c.length / 2, half, 0.006])
    for side, nm in ((1, "l"), (-1, "r")):
        wb = cart.add_body()
        wb.name, wb.pos = f"cart_wheel_{nm}", [0.09, side * (half - 0.04), c.wheel_radius]
        jj = wb.add_joint()
        jj.name, jj.type, jj.axis = f"cart_axle_{nm}", mujoco.mjtJoint.mjJNT_HINGE, [0, 1, 0]
        jj.damping[0], jj.frictionloss = 1e-5, c.wheel_frictionloss
        gm = wb.add_geom()
        gm.name, gm.type, gm.size, gm.mass = f"cart_tyre_{nm}", mujoco.mjtGeom.mjGEOM_SPHERE, [c.wheel_radius, 0, 0], 0.02
        gm.contype, gm.conaffinity, gm.priority, gm.condim = 1, 0, 1, 3
        gm.friction, gm.rgba = [0.8, 0.005, 0.0001], [0.1, 0.1, 0.1, 1]
        gm = cart.add_geom()  # front ball caster: frictionless
        gm.name, gm.type, gm.size, gm.mass = f"cart_caster_{nm}", mujoco.mjtGeom.mjGEOM_SPHERE, [c.wheel_radius, 0, 0], 0.02
        gm.pos = [0.03 + c.length - 0.05, side * (half - 0.04), c.wheel_radius]
        gm.contype, gm.conaffinity, gm.priority, gm.condim = 1, 0, 1, 1
        gm.rgba = [0.3, 0.3, 0.3, 1]
    return np.array([mid[0], mid[1], yaw]), half
