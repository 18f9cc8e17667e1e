"""The handcart of Section VI-B on MuJoCo: the n = 15 robot with raised head and tail pushes a cart by its handle.

Tutorial
--------
::

    from snakecpp.mujoco.handcart import run_handcart
    summary = run_handcart("examples/handcart.toml", "out/handcart-mj")     # log.csv, summary.json, mujoco.json

    # or step by step
    import snakecpp.spatial as sp
    from snakecpp.mujoco.handcart import HandcartBench, CartParams, HandcartTarget
    cfg = sp.load_config("examples/handcart.toml")
    bench = HandcartBench(cfg)                     # robot (model.py's generator) + forks + cart, via MjSpec
    bench.reset(*cfg.initial_state())              # the 3D pose of the config, settled on its wheels
    bench.command(u, grounded); bench.step(0.05)   # u: phi_bar rates; yaw -> velocity servos, pitch -> positions
    bench.mocap_head(), bench.mocap_tail()         # 6-DOF poses at 120 Hz with noise, z above the axle plane
    bench.cart_pose()                              # (x, y, yaw) of the cart

The model
---------
* The robot is :func:`snakecpp.mujoco.model.build_mjcf` of ``[robot]`` (the planar bench's generator, no copy), with
  the pitch hinge range widened to hold the raised parts (``[engine] pitch_hinge_limit``, default 1.2 rad; the
  config's raised pitch is 0.55 rad).
* How the robot holds the handle: each end link carries a rigid **fork** (an arm along the link, then a back wall,
  a floor and a low front lip around a horizontal pipe), and the pipe lies in the two forks by **contact only**.
  The paper says why this is the right model: "If the robot does not maintain the relative position and
  orientation between the two control points, the control point separates from the pipe of the handcart". A weld
  or connect equality would hold the handle whatever the controller does (and fight the servos through the closed
  loop), so it could not show that failure; contact can. The pipe can leave a fork upward (the fork drops or the
  other end lifts the handle), forward (the fork falls behind the pipe by more than the clearance + lip), or slide
  along the pipe sideways (friction only) until a post stops it.
* The arms make the two forks meet one straight pipe perpendicular to the travel: the tail's reaches past its
  tyres by ``[object] tail_reach``; the head's length follows from the config's grip pose. The pipe sits at the
  handle height; the forks start below it and take it as the target raises them during ``grip_time``.
* The cart: a platform ahead of the pipe, two posts, a fixed rear axle of two free (passive) wheels and two
  frictionless ball casters at the front (a shopping-cart layout: it rolls along its heading and turns about its
  rear axle). Its mass and sizes are ``[object]`` keys (:class:`CartParams`).

Controller settings of the MuJoCo run that differ from the kinematic one: ``[engine] km`` overrides eq. (17)'s
weights (the example: [0.3, 1.0] against singular configuration I of its U-shaped middle, which lets the whole body
yaw on MuJoCo); ``[engine] set_down_first`` (off) orders the wheels at a mode switch. docs/handcart_mujoco.md has
the measurements behind both.

Servos: yaw joints in velocity mode (the planar bench's PI velocity loop and DC-motor line); every pitch joint in
position mode with the integral term of the planar bench. The raised pitch joints follow the integral of their
commanded rate (a ramp within each control period); the middle pitch joints (and corrections on the two boundary
joints g0, g1) lift the mode's wheels (:func:`middle_lift`).

\\warning The control points are the model's: the head tip and the tail wheel's axle centre, not the forks. The
controller gets the mocap head pose and the encoders; with ``tail_feedback = "mocap"`` (default) its tail error is
the mocap tail's (the model's tail from the head and the joints differs by the lift of middle wheels and tyre
compression, a few mm), by shifting the tail target by (model tail - mocap tail) before eq. (9).
"""
from __future__ import annotations

import csv
import json
import math
import time
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Callable, Optional, Sequence

import mujoco
import numpy as np

from .lifting import tyre_height_matrix
from .model import _LINK, _OBJECT, RobotParams, build_mjcf
from .robot_base import ENCODER_RESOLUTION, PhysicsRobot  # noqa: F401 (hc.ENCODER_RESOLUTION)
from .runner import COMMON_ENGINE_KEYS, MOCAP_KEYS, _typed, check_engine_type, grounded_slip, robot_params
from .runner import sensing_options

#: [engine] keys of the handcart run (all optional): the planar run's common ones and these.
ENGINE_KEYS = {
    **COMMON_ENGINE_KEYS,
    "pitch_hinge_limit": float, "pitch_kp": float, "pitch_kv": float, "tail_feedback": str, "set_down_first": float,
    # "km": [k_m1, k_m2], eq. (17) on MuJoCo (read separately: a list), overriding [control] km
}
#: Pitch hinge range of the handcart robot [rad]: the raised parts bend 0.55 rad (the planar bench's 0.5 is too small).
PITCH_HINGE_LIMIT = 1.2
#: Pitch servo damping [N m s/rad] of the handcart robot (a Position D gain; the planar bench has 1). A raised part is a
#: 0.64 kg cantilever at about 0.2 m: with kp = 150 and kv = 1 its 10 Hz mode has a damping ratio of 0.2 and rings at
#: every command change (7.9 mrad rms pitch error of the head with a noise-free mocap); kv = 3 gives 1.7 mrad.
PITCH_KV = 3.0
#: [s] default of ``[engine] set_down_first``: at a mode switch the new grounded wheels go down before the new lifted
#: ones rise.
SET_DOWN_FIRST = 0.0
#: [object] keys: the cart (:class:`CartParams`).
CART_KEYS = {"mass": float, "handle_radius": float, "wheel_radius": float, "length": float, "friction": float,
             "wheel_frictionloss": float, "tail_reach": float, "clearance": float}


@dataclass
class CartParams:
    """The cart; the paper gives no numbers for it, these are ours (a light toy cart)."""

    mass: float = 0.4  #: platform mass [kg]
    handle_radius: float = 0.01  #: radius of the handle pipe [m]
    wheel_radius: float = 0.03  #: cart wheel / caster radius [m]
    length: float = 0.45  #: platform length along the travel [m]
    friction: float = 0.5  #: pipe-fork friction [-]
    wheel_frictionloss: float = 5e-4  #: axle dry friction of a cart wheel [N m] (rolling resistance)
    tail_reach: float = 0.05  #: fork arm of the tail beyond its axle [m] (> tyre radius + pipe radius)
    clearance: float = 0.001  #: gap between the pipe and the fork walls [m]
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


# ----------------------------------------------------------------------------------------------- geometry helpers
def rot_rpy(rpy: Sequence[float]) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) (the spatial model's Z-Y-X convention)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def rpy_of(R: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) of R, as cpp/include/snakecpp/spatial/rpy.hpp."""
    return np.array([math.atan2(R[2, 1], R[2, 2]), math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0])),
                     math.atan2(R[1, 0], R[0, 0])])


def _quat(R: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).ravel())
    return q


def _wrap(a):
    return np.remainder(np.asarray(a) + np.pi, 2 * np.pi) - np.pi


ANGLES = np.array([a % 6 >= 3 for a in range(12)])


class HandcartTarget:
    """w_bar_d(t) of ``[spatial] target = "handcart"``, as ``SpatialConfig::target`` builds it in C++.

    From w_0 (the config's initial state) to the grip pose (handle height, roll = pitch = 0 at both ends) by
    grip_time, then ``distance`` straight ahead in x by t_end; at rest outside. (The bindings do not expose the
    C++ target; ``tests/test_mujoco_handcart.py`` checks this one against the kinematic loop's w_d.)
    """

    def __init__(self, cfg) -> None:
        if cfg.target_type != "handcart":
            raise ValueError(f"[spatial] target = {cfg.target_type!r}: the MuJoCo handcart needs \"handcart\"")
        model = cfg.model()
        head, q = cfg.initial_state()
        w0 = np.asarray(model.regulated(head, q), dtype=float)
        h = cfg.handle_height if cfg.handle_height > 0 else w0[2]
        grip = w0.copy()
        for o in (0, 6):
            grip[o + 2], grip[o + 3], grip[o + 4] = h, 0.0, 0.0
        end = grip.copy()
        end[0] += cfg.distance
        end[6] += cfg.distance
        self.times = np.array([0.0, cfg.grip_time, self._t_end(cfg)])
        knots = [w0]
        for w in (grip, end):
            w = w.copy()
            w[ANGLES] = knots[-1][ANGLES] + _wrap(w[ANGLES] - knots[-1][ANGLES])
            knots.append(w)
        self.knots = np.array(knots)
        self.travel = np.array([1.0, 0.0, 0.0])  #: direction of the push

    @staticmethod
    def _t_end(cfg) -> float:
        # t_end is not bound; the kinematic loop's end_time is (SpatialLoop.end_time).
        from .. import spatial as _sp

        return float(_sp.SpatialLoop(cfg).end_time)

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(w_d, w_d_dot) at time t."""
        if t <= 0:
            return self.knots[0].copy(), np.zeros(12)
        for i in range(1, len(self.times)):
            if t <= self.times[i]:
                rate = (self.knots[i] - self.knots[i - 1]) / (self.times[i] - self.times[i - 1])
                return self.knots[i - 1] + rate * (t - self.times[i - 1]), rate
        return self.knots[-1].copy(), np.zeros(12)

    @property
    def grip(self) -> np.ndarray:
        """w_bar at the end of the grip phase."""
        return self.knots[1].copy()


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
    from .lifting import planar_wheels

    wheels, theta = planar_wheels(m, l, phi_sub)
    e_last = np.array([math.cos(theta[-1]), math.sin(theta[-1])])
    joint = wheels[-1] + l * e_last
    back = -np.stack([np.cos(theta), np.sin(theta)], axis=1)
    z_joint = float(sum(a[k] * (joint - wheels[k]) @ back[k] for k in range(m - 1)))
    out[g1] = z_joint / l  # q_g1 = q_ctrl - tilt, tilt = (0 - z_joint) / l
    return np.clip(out, -limit, limit)


# ------------------------------------------------------------------------------------------------------- the bench
class HandcartBench(PhysicsRobot):
    """The raised n-wheel robot and the cart in MuJoCo, with servos, a 6-DOF mocap of head and tail, slip sensing.

    The servos, the mocap schedule, the slip statistics and the contacts are :class:`.robot_base.PhysicsRobot`'s;
    this class adds the forks and the cart, the 6-DOF poses, the raised joints' ramps and the middle lift."""

    def __init__(self, cfg, params: Optional[RobotParams] = None, cart: Optional[CartParams] = None, seed: int = 0,
                 mocap_rate: float = 120.0, mocap_noise: float = 0.001, mocap_angle_noise: float = 0.002,
                 quantize_encoders: bool = True) -> None:
        self.cfg = cfg
        self.sp_model = cfg.model()
        n, l = self.sp_model.n, self.sp_model.link_length
        self.params = params if params is not None else RobotParams(n=n, link_length=l,
                                                                    pitch_hinge_limit=PITCH_HINGE_LIMIT,
                                                                    pitch_kv=PITCH_KV)
        p = self.params
        if p.n != n or abs(p.link_length - l) > 1e-12:
            raise ValueError(f"RobotParams n = {p.n}, link_length = {p.link_length} must match [robot] "
                             f"n = {n}, link_length = {l}")
        raised = np.abs(np.asarray(cfg.pitch, dtype=float))
        if raised.size and raised.max() >= p.pitch_hinge_limit - 0.1:
            raise ValueError(f"engine.pitch_hinge_limit = {p.pitch_hinge_limit} is out of range: need > "
                             f"max |[spatial] pitch| + 0.1 = {raised.max() + 0.1:.3f} rad")
        self.cart_params = cart if cart is not None else CartParams()
        self._init_sensing(seed, mocap_rate, mocap_noise, mocap_angle_noise, quantize_encoders)
        self.n, self.n_j = n, self.sp_model.n_j
        self.g0, self.g1 = self.sp_model.first_ground_wheel, self.sp_model.last_ground_wheel
        self.raised_pitch = np.array([i for i in range(n - 1) if self.sp_model.pitch_column(i) >= 0], dtype=int)
        self.raised_column = np.array([self.sp_model.pitch_column(i) for i in self.raised_pitch], dtype=int)
        self.target = HandcartTarget(cfg)
        self._design_grip()
        self._load(self._build())
        self._cart_ids()
        self.grounded = np.ones(n, dtype=bool)
        self.u = np.zeros(self.n_j)
        self._pitch_base = np.zeros(n - 1)   # controlled part of the pitch targets (raised joints), at the tick
        self._pitch_rate = np.zeros(n - 1)
        self._pitch_lift = np.zeros(n - 1)
        self._mocap = np.zeros(12)
        #: [s] at a mode switch, the wheels grounded in the old or the new mode stay down this long before the new
        #: mode's lifted wheels rise (0: switch at once, as the planar bench)
        self.set_down_first = 0.0
        self._transition_mask = np.ones(n, dtype=bool)
        self._transition_until = -np.inf

    # ---------------------------------------------------------------------------------------------- model building
    def _design_grip(self) -> None:
        """Arm lengths so that both forks meet one pipe perpendicular to the travel at the grip pose."""
        c = self.cart_params
        w = self.target.grip
        tip, head_dir = w[0:3], rot_rpy(w[3:6])[:, 0]
        tail, tail_dir = w[6:9], -rot_rpy(w[9:12])[:, 0]  # the tail link's x axis points back into the body
        travel = self.target.travel
        if head_dir @ travel < 0.5 or tail_dir @ travel < 0.5:
            raise ValueError("the grip pose must point head and tail along the travel (+x) to hold the handle")
        d_t = c.tail_reach
        d_h = ((tail + d_t * tail_dir - tip) @ travel) / (head_dir @ travel)
        if d_h < c.min_head_reach:
            d_t += (c.min_head_reach - d_h) * (head_dir @ travel) / (tail_dir @ travel)
            d_h = c.min_head_reach
        self.reach_head, self.reach_tail = float(d_h), float(d_t)
        self.grip_head = tip + d_h * head_dir  #: pipe centre at the head fork, grip pose (axle-plane z)
        self.grip_tail = tail + d_t * tail_dir
        if abs(self.grip_head[2] - self.grip_tail[2]) > 1e-6:
            raise ValueError("the grip pose must put head and tail at one height (a horizontal handle)")

    def _fork(self, body, name: str, end: float, out: float, reach: float) -> None:
        """Arm + fork on an end link: ``end`` = x of the control point in the link frame, ``out`` = +-1 along x."""
        c = self.cart_params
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

    def _build(self) -> str:
        p, c, n, l = self.params, self.cart_params, self.n, self.params.link_length
        spec = mujoco.MjSpec.from_string(build_mjcf(p))
        self._fork(spec.body("link_0"), "fork_h", l, 1.0, self.reach_head)
        self._fork(spec.body(f"link_{2 * n - 1}"), "fork_t", -l, -1.0, self.reach_tail)
        # The cart frame: origin on the floor under the middle of the pipe, x along the travel, y along the pipe.
        gh, gt = self.grip_head, self.grip_tail
        mid = (gh + gt) / 2
        yaw = math.atan2(self.target.travel[1], self.target.travel[0])  # x along the travel, y along the pipe
        half = float(np.linalg.norm((gt - gh)[:2])) / 2 + c.margin
        hz = mid[2] + p.wheel_radius  # world height of the pipe axis (axle plane -> floor)
        self.cart_start = np.array([mid[0], mid[1], yaw])
        self.handle_half_length = half
        cart = spec.worldbody.add_body()
        cart.name, cart.pos, cart.quat = "cart", [mid[0], mid[1], 0.0], [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
        j = cart.add_freejoint()
        j.name = "cart_root"
        ctype, caff = _OBJECT
        zp = c.wheel_radius + 0.025  # platform centre height

        def geom(nm, kind, mass, rgba, **kw):
            g = cart.add_geom()
            g.name, g.type, g.mass, g.rgba = nm, kind, mass, rgba
            g.contype, g.conaffinity = ctype, caff
            g.friction = [c.friction, 0.005, 0.0001]
            for k, v in kw.items():
                setattr(g, k, v)
            return g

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
            g = wb.add_geom()
            g.name, g.type, g.size, g.mass = f"cart_tyre_{nm}", mujoco.mjtGeom.mjGEOM_SPHERE, [c.wheel_radius, 0, 0], 0.02
            g.contype, g.conaffinity, g.priority, g.condim = 1, 0, 1, 3
            g.friction, g.rgba = [0.8, 0.005, 0.0001], [0.1, 0.1, 0.1, 1]
            g = cart.add_geom()  # front ball caster: frictionless
            g.name, g.type, g.size, g.mass = f"cart_caster_{nm}", mujoco.mjtGeom.mjGEOM_SPHERE, [c.wheel_radius, 0, 0], 0.02
            g.pos = [0.03 + c.length - 0.05, side * (half - 0.04), c.wheel_radius]
            g.contype, g.conaffinity, g.priority, g.condim = 1, 0, 1, 1
            g.rgba = [0.3, 0.3, 0.3, 1]
        spec.compile()
        return spec.to_xml()

    def _cart_ids(self) -> None:
        """Ids of what the handcart adds to build_mjcf's robot (the robot's own are :meth:`PhysicsRobot._load`'s)."""
        m, n, ids = self.model, self.n, self._name_ids
        J, B, S, G = mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_GEOM
        self.tail_body = int(ids(B, [f"link_{2 * n - 1}"])[0])
        self.tail_site = int(self.axle_sites[-1])
        self.grip_sites = ids(S, ["fork_h_grip", "fork_t_grip"])
        self.fork_geoms = [set(ids(G, [f"fork_{e}_{k}" for k in ("back", "floor", "lip", "arm")]).tolist())
                           for e in ("h", "t")]
        self.handle_geom = int(ids(G, ["cart_handle"])[0])
        self.cart_body = int(ids(B, ["cart"])[0])
        self.cart_qpos = int(m.jnt_qposadr[ids(J, ["cart_root"])[0]])
        self.cart_tyre_bodies = ids(B, ["cart_wheel_l", "cart_wheel_r"])
        self.robot_bodies = np.array([b for b in range(m.nbody) if m.body_rootid[b] == self.head_body])

    # ------------------------------------------------------------------------------------------------------- state
    def reset(self, head: Sequence[float], phi_bar: Sequence[float], settle: float = 0.3) -> None:
        """Places the robot at the spatial model's state (head pose, phi_bar), the cart at its grip place, settles."""
        head, q = np.asarray(head, dtype=float), np.asarray(phi_bar, dtype=float)
        if head.shape != (6,) or not np.all(np.isfinite(head)):
            raise ValueError(f"head must be 6 finite numbers (x, y, z, roll, pitch, yaw), got {head!r}")
        if q.shape != (self.n_j,) or not np.all(np.isfinite(q)):
            raise ValueError(f"phi_bar must be {self.n_j} finite angles, got shape {q.shape}")
        self._check_settle(settle)
        p = self.params
        R = rot_rpy(head[3:])
        base = np.zeros(self.n - 1)
        base[self.raised_pitch] = q[self.raised_column]
        self._place(head[:3] - p.link_length * R[:, 0] + [0.0, 0.0, p.wheel_radius], _quat(R), q[:self.n], base)
        self.grounded = np.ones(self.n, dtype=bool)
        self._transition_until = -np.inf
        self._pitch_base, self._pitch_rate = base, np.zeros(self.n - 1)
        self._pitch_lift = np.zeros(self.n - 1)
        x, y, yaw = self.cart_start
        self.data.qpos[self.cart_qpos:self.cart_qpos + 7] = [x, y, 0.0, math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
        self.u = np.zeros(self.n_j)
        self._settle(settle)

    # ---------------------------------------------------------------------------------------------------- commands
    def command(self, u: Sequence[float], grounded: Sequence[bool]) -> None:
        """phi_bar rates u (n_j,) for the next step: yaw rates to the velocity servos (clipped to the no-load
        speed), raised pitch rates integrated into position targets; the mode ``grounded`` lifts middle wheels."""
        u = self._checked_rates(u, self.n_j)
        g = np.asarray(grounded, dtype=bool)
        if g.shape != (self.n,) or not g.any():
            raise ValueError(f"grounded must be {self.n} booleans with at least one true")
        self._set_u(u)
        self._pitch_rate = np.zeros(self.n - 1)
        self._pitch_rate[self.raised_pitch] = self.u[self.raised_column]
        if self.set_down_first > 0 and not np.array_equal(g, self.grounded):
            # A mode switch: first set the new mode's grounded wheels down while the old ones stay down, lift the
            # others only after set_down_first seconds (the body never stands on fewer wheels than either mode).
            self._transition_mask = self.grounded | g
            self._transition_until = self.data.time + self.set_down_first
        self.grounded = g.copy()
        self._update_lift()

    def _update_pitch(self, h: float) -> None:
        """Set-points for the next ``h`` seconds: the raised joints' ramp plus the middle lift, with the servo's
        integral term, within the hinge range."""
        p = self.params
        self._update_lift()
        self._pitch_base = self._pitch_base + self._pitch_rate * h  # ramp of the raised joints' targets
        goal = np.clip(self._pitch_base + self._pitch_lift, -p.pitch_hinge_limit, p.pitch_hinge_limit)
        self.data.ctrl[self.pitch_act] = np.clip(self._integrate_pitch(goal, h), -p.pitch_hinge_limit,
                                                 p.pitch_hinge_limit)

    def _update_lift(self) -> None:
        p = self.params
        mask = self._transition_mask if self.data.time < self._transition_until - 1e-9 else self.grounded
        self._pitch_lift = middle_lift(self.n, p.link_length, self.data.qpos[self.yaw_qpos], mask, self.g0,
                                       self.g1, p.lift_height, p.wheel_track, p.pitch_hinge_limit / 2)

    # ----------------------------------------------------------------------------------------------------- sensing
    def _pose(self, site: int, body: int) -> np.ndarray:
        d = self.data
        out = np.empty(6)
        out[:3] = d.site_xpos[site]
        out[2] -= self.params.wheel_radius  # the spatial model's z = 0 is the plane of the grounded axles
        out[3:] = rpy_of(d.xmat[body].reshape(3, 3))
        return out

    def true_head(self) -> np.ndarray:
        """Head pose (x, y, z, roll, pitch, yaw) from the physics: the tip of link 0 and its frame."""
        return self._pose(self.head_site, self.head_body)

    def true_tail(self) -> np.ndarray:
        """Tail pose from the physics: the tail wheel's axle centre and the frame of the last link."""
        return self._pose(self.tail_site, self.tail_body)

    def _measure_mocap(self) -> np.ndarray:
        sd = np.array([self.mocap_noise] * 3 + [self.mocap_angle_noise] * 3)
        w = np.concatenate([self.true_head(), self.true_tail()])
        w += self.rng.normal(0.0, 1.0, 12) * np.concatenate([sd, sd])
        w[ANGLES] = _wrap(w[ANGLES])
        return w

    def mocap_head(self) -> np.ndarray:
        """Latest mocap sample of the head pose (held between the 120 Hz samples), angles wrapped."""
        return self._mocap[:6].copy()

    def mocap_tail(self) -> np.ndarray:
        """Latest mocap sample of the tail pose."""
        return self._mocap[6:].copy()

    def joint_angles(self) -> np.ndarray:
        """Encoder reading of phi_bar (yaw joints, then the raised pitch joints), 4096 counts/rev."""
        return self._encoders(self.true_joint_angles())

    def true_joint_angles(self) -> np.ndarray:
        """Exact phi_bar."""
        return np.concatenate([self.data.qpos[self.yaw_qpos], self.data.qpos[self.pitch_qpos[self.raised_pitch]]])

    @staticmethod
    def _lateral(v: np.ndarray, xmat: np.ndarray) -> float:
        """Side-slip of :meth:`side_slip`: the axle centre's velocity along its axle (the link's y axis, in 3D)."""
        return float(v @ xmat.reshape(3, 3)[:, 1])

    def _contacts(self):
        d = self.data
        return [(int(d.contact.geom[i][0]), int(d.contact.geom[i][1]), i) for i in range(d.ncon)]

    def grip_forces(self) -> np.ndarray:
        """Normal contact force [N] between the pipe and the head fork, the tail fork."""
        out = np.zeros(2)
        f = np.zeros(6)
        for a, b, i in self._contacts():
            other = b if a == self.handle_geom else (a if b == self.handle_geom else -1)
            for e in range(2):
                if other in self.fork_geoms[e]:
                    mujoco.mj_contactForce(self.model, self.data, i, f)
                    out[e] += abs(f[0])
        return out

    def grip_offsets(self) -> np.ndarray:
        """(2, 3): the pipe axis relative to each fork's grip point in the fork's frame: (out, along-pipe, up) [m].

        "out" is along the arm (away from the robot), "along-pipe" the position of the fork along the pipe from the
        pipe's centre, "up" the link's z. A pipe held in the fork has |out| and |up| within the clearance."""
        d = self.data
        hm = d.geom_xmat[self.handle_geom].reshape(3, 3)
        hc = d.geom_xpos[self.handle_geom]
        ax = hm[:, 2]  # a capsule's axis is its local z
        out = np.empty((2, 3))
        for e, (site, body, sgn) in enumerate(((self.grip_sites[0], self.head_body, 1.0),
                                               (self.grip_sites[1], self.tail_body, -1.0))):
            g = d.site_xpos[site]
            s = float((g - hc) @ ax)
            rel = hc + s * ax - g  # pipe axis point nearest the grip point, minus the grip point
            R = d.xmat[body].reshape(3, 3)
            out[e] = [sgn * rel @ R[:, 0], s, rel @ R[:, 2]]
        return out

    def cart_pose(self) -> np.ndarray:
        """(x, y, yaw) of the cart frame (on the floor under the middle of the pipe; x along the travel)."""
        d = self.data
        R = d.xmat[self.cart_body].reshape(3, 3)
        return np.array([d.xpos[self.cart_body][0], d.xpos[self.cart_body][1], math.atan2(R[1, 0], R[0, 0])])

    def cart_slip(self) -> float:
        """Lateral velocity of the cart's fixed rear axle [m/s] (its no-side-slip constraint)."""
        vel = np.zeros(6)
        b = int(self.cart_tyre_bodies[0])
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, b, vel, 0)
        return float(vel[3:] @ self.data.xmat[self.cart_body].reshape(3, 3)[:, 1])

    def support_margin(self) -> float:
        """Centre of mass of the robot to the edge of the hull of its tyres' floor contacts [m] (< 0: tipping)."""
        d = self.data
        pts = []
        for a, b, i in self._contacts():
            if self.floor_geom in (a, b) and self._tyre_slot[b if a == self.floor_geom else a] >= 0:
                pts.append(d.contact.pos[i][:2].copy())
        from .lifting import _hull

        com = d.subtree_com[self.head_body][:2]
        if len(pts) < 3:
            return -1.0
        hull = _hull(np.array(pts))
        if len(hull) < 3:
            return -1.0
        best = np.inf
        for i in range(len(hull)):
            a, b = hull[i], hull[(i + 1) % len(hull)]
            e = b - a
            nrm = np.array([e[1], -e[0]]) / np.linalg.norm(e)
            best = min(best, -float((com - a) @ nrm))
        return best

    def render(self, path: Optional[str] = None, width: int = 640, height: int = 480,
               distance: Optional[float] = None, elevation: float = -18.0, azimuth: float = 60.0,
               lookat: Optional[Sequence[float]] = None) -> np.ndarray:
        """Offscreen frame aimed at the robot's centre of mass (or at ``lookat``, world [m]; default distance
        1.45 m); optionally a PNG. The GL context is the planar bench's (:mod:`.render`: MUJOCO_GL=egl, or osmesa)."""
        return super().render(path, width, height, 1.45 if distance is None else distance, elevation, azimuth, lookat)

    def grip_point(self, end: str = "h") -> np.ndarray:
        """World position of the head ("h") or tail ("t") fork's grip point [m]."""
        return self.data.site_xpos[self.grip_sites[0 if end == "h" else 1]].copy()


# ----------------------------------------------------------------------------------------------------- the runner
def _raw_sections(path: Path) -> dict:
    with open(path, "rb") as f:
        return tomllib.load(f)


def extra_columns() -> list[str]:
    """Columns the MuJoCo handcart log adds to :func:`snakecpp.spatial.log_columns`."""
    return ["x_obj", "y_obj", "yaw_obj", "cart_slip", "slip_mean", "lift_min", "ground_max", "support_margin",
            "tail_model_gap", "f_h", "f_t", "grip_out_h", "grip_y_h", "grip_up_h", "grip_out_t", "grip_y_t",
            "grip_up_t", "held", "rel_pos_true", "rel_rot_true"]


def run_handcart(config_path, out_dir, progress: Optional[Callable[[int, int], None]] = None,
                 duration: Optional[float] = None, frames_every: Optional[float] = None, every: int = 20) -> dict:
    """Runs a [spatial] handcart config on MuJoCo; writes ``log.csv``, ``summary.json`` (and ``mujoco.json``).

    The closed loop every dt: the mode is selected every t_sigma (and after a stopped step with
    ``reselect_on_stop``) from the *measured* state, eq. (9) is evaluated by the C++ ``SpatialController`` on the
    mocap head and the encoders (the tail error from the mocap tail, see the module warning), and the bench applies
    u for dt. ``duration`` shortens the run (tests); ``frames_every`` [s] writes PNG frames into ``frames/``.
    """
    from .. import spatial as sp

    config_path = Path(config_path)
    cfg = sp.load_config(str(config_path))
    raw = _raw_sections(config_path)
    engine_table = dict(raw.get("engine", {}))
    km = engine_table.pop("km", None)
    engine = _typed("engine", engine_table, ENGINE_KEYS)
    check_engine_type(engine)
    mocap = _typed("mocap", raw.get("mocap", {}), MOCAP_KEYS, strict=False)
    cart = CartParams(**_typed("object", raw.get("object", {}), CART_KEYS))
    tail_feedback = engine.get("tail_feedback", "mocap")
    if tail_feedback not in ("mocap", "model"):
        raise ValueError(f"[engine] tail_feedback = {tail_feedback!r} is not allowed: need \"mocap\" or \"model\"")
    params = robot_params(cfg, engine, ("pitch_kp",),
                          pitch_hinge_limit=engine.get("pitch_hinge_limit", PITCH_HINGE_LIMIT),
                          pitch_kv=engine.get("pitch_kv", PITCH_KV))
    model = cfg.model()
    gains = cfg.gains()
    if km is not None:
        if (not isinstance(km, list) or len(km) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                                 and math.isfinite(v) and v >= 0 for v in km)):
            raise ValueError(f"[engine] km = {km!r}: expected two finite numbers >= 0 (k_m1, k_m2 of eq. 17)")
        gains.km = [float(v) for v in km]
        gains.validate()
    ctrl = sp.SpatialController(model, gains)
    modes = np.asarray(cfg.modes(), dtype=bool)
    bench = HandcartBench(cfg, params, cart, **sensing_options(engine, mocap))
    sdf = engine.get("set_down_first", SET_DOWN_FIRST)
    if not (math.isfinite(sdf) and 0.0 <= sdf <= 0.5):
        raise ValueError(f"[engine] set_down_first = {sdf!r} is out of range: need 0 <= value <= 0.5 s")
    bench.set_down_first = sdf
    target = bench.target
    head0, q0 = cfg.initial_state()
    bench.reset(np.asarray(head0), np.asarray(q0), settle=engine.get("settle", 0.3))

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    dt = cfg.dt
    if duration is not None and not (math.isfinite(duration) and dt <= duration <= cfg.duration):
        raise ValueError(f"duration = {duration!r} is out of range: need dt <= duration <= {cfg.duration}")
    steps = int(round((duration if duration is not None else cfg.duration) / dt))
    period = max(1, int(round(cfg.t_sigma / dt)))
    fe = frames_every if frames_every is not None else engine.get("frames_every", 0.0)
    size = (engine.get("frame_width", 480), engine.get("frame_height", 360))
    frame_dir = out / "frames"
    if fe > 0:
        frame_dir.mkdir(exist_ok=True)
    n, n_j = model.n, model.n_j
    cols = sp.log_columns(n, n_j) + extra_columns()
    hist = {k: [] for k in ("t", "head", "tail", "err", "phi", "stopped", "mode", "cart", "held", "slip", "wd",
                            "margin", "gap", "force", "off", "rel_true", "rot_true")}
    rel_ref = None  # relative pose of the true (noise-free) control points at grip_time
    mode, stopped, next_frame = 0, False, 0.0
    wall = time.perf_counter()
    with open(out / "log.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        f.flush()
        for k in range(steps):
            t = k * dt
            head_m, tail_m, q_m = bench.mocap_head(), bench.mocap_tail(), bench.joint_angles()
            if k % period == 0 or (cfg.reselect_on_stop and stopped):
                mode = int(ctrl.select_mode(head_m, q_m, modes)[0])
            g = modes[mode]
            w_d, w_d_dot = target.at(t)
            w_fk = np.asarray(model.regulated(head_m, q_m))
            w_m = np.concatenate([head_m, tail_m])
            shift = np.zeros(12)
            if tail_feedback == "mocap":
                shift = w_fk - w_m
                shift[ANGLES] = _wrap(shift[ANGLES])
            rec = ctrl.input(head_m, q_m, g, w_d + shift, w_d_dot)
            u = np.asarray(rec["u"], dtype=float)
            if not np.all(np.isfinite(u)):
                raise RuntimeError(f"non-finite input at t = {t}")  # cannot happen: the controller zeroes it
            stopped = bool(rec["stopped"])
            if fe > 0 and t >= next_frame - 1e-9:
                bench.render(str(frame_dir / f"frame_{k:05d}.png"), *size)
                next_frame += fe
            bench.command(u, g)
            bench.step(dt)
            slip, slip_mean = grounded_slip(bench.step_slip_max(), bench.step_slip(), g)
            hts = bench.wheel_heights()
            lift_min = float(hts[~g].min()) if (~g).any() else float("nan")
            cp, force, off = bench.cart_pose(), bench.grip_forces(), bench.grip_offsets()
            r, cl = cart.handle_radius, cart.clearance
            held = bool(np.all(np.abs(off[:, 0]) <= cl + 0.002) and np.all(off[:, 2] >= -cl - 0.002)
                        and np.all(off[:, 2] <= r) and np.all(np.abs(off[:, 1]) < bench.handle_half_length))
            margin = bench.support_margin()
            gap = float(np.linalg.norm(w_fk[6:9] - tail_m[:3]))
            # The relative pose of the two control points from the physics (no mocap noise), after the step.
            th, tt = bench.true_head(), bench.true_tail()
            Rh, Rt = rot_rpy(th[3:]), rot_rpy(tt[3:])
            rel_now = (Rh.T @ (tt[:3] - th[:3]), Rh.T @ Rt)
            if rel_ref is None and t + dt >= cfg.grip_time - 1e-9:
                rel_ref = rel_now
            if rel_ref is not None:
                rel_true = float(np.linalg.norm(rel_now[0] - rel_ref[0]))
                rot_true = float(math.acos(max(-1.0, min(1.0, (np.trace(rel_ref[1].T @ rel_now[1]) - 1) / 2))))
            else:
                rel_true = rot_true = float("nan")
            row_rec = {"t": t, "head": head_m, "tail": tail_m, "w_d": w_d, "error": rec["error"], "phi_bar": q_m,
                       "u": u, "mode": mode, "grounded": g, "V_m": rec["V_m"], "V_u": rec["V_u"], "stopped": stopped,
                       "slip": slip, "status": rec["status"]}
            extra = [cp[0], cp[1], cp[2], bench.cart_slip(), slip_mean, lift_min, float(hts[g].max()), margin, gap,
                     force[0], force[1], *off[0], *off[1], 1.0 if held else 0.0, rel_true, rot_true]
            w.writerow(sp._row(row_rec) + [f"{float(v):.9g}" for v in extra])
            f.flush()
            for key, val in (("t", t), ("head", head_m), ("tail", tail_m), ("err", rec["error"]), ("phi", q_m),
                             ("stopped", stopped), ("mode", mode), ("cart", cp), ("held", held), ("slip", slip_mean),
                             ("wd", w_d), ("margin", margin), ("gap", gap), ("force", force), ("off", off),
                             ("rel_true", rel_true), ("rot_true", rot_true)):
                hist[key].append(val)
            if progress and every > 0 and ((k + 1) % every == 0 or k + 1 == steps):
                progress(k + 1, steps)
    wall = time.perf_counter() - wall
    if fe > 0:
        bench.render(str(frame_dir / f"frame_{steps:05d}.png"), *size)  # the end state
        for e, az in (("h", 300.0), ("t", 60.0)):  # close-ups of the forks on the pipe, from outside the U
            bench.render(str(frame_dir / f"fork_{e}_{steps:05d}.png"), *size, distance=0.3, elevation=-25.0,
                         azimuth=az, lookat=bench.grip_point(e))
    summary = summarize_handcart(hist, cfg, bench)
    summary.update({"config": str(config_path), "engine": "mujoco", "steps": steps, "wall_time": wall,
                    "candidates": int(len(modes)), "tail_feedback": tail_feedback,
                    "km": [float(v) for v in gains.km]})
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out / "mujoco.json").write_text(json.dumps({
        "timestep": params.timestep, "pitch_hinge_limit": params.pitch_hinge_limit,
        "lift_height_target": params.lift_height, "reach_head": bench.reach_head, "reach_tail": bench.reach_tail,
        "cart": {f.name: getattr(cart, f.name) for f in fields(cart)}, "cart_start": bench.cart_start.tolist(),
        "mocap": bench.mocap_settings()}, indent=2) + "\n")
    return summary


def summarize_handcart(hist: dict, cfg, bench: HandcartBench) -> dict:
    """The run's numbers: errors, the relative pose of the two control points, the cart's tracking, the grip."""
    from ..spatial import relative_orientation_deviation, relative_pose_deviation

    t = np.asarray(hist["t"])
    head, tail, err = np.asarray(hist["head"]), np.asarray(hist["tail"]), np.asarray(hist["err"])
    phi, cart, wd = np.asarray(hist["phi"]), np.asarray(hist["cart"]), np.asarray(hist["wd"])
    held = np.asarray(hist["held"], dtype=bool)
    grip = t >= cfg.grip_time
    pos = [i for i in range(12) if i % 6 < 3]
    ang = [i for i in range(12) if i % 6 >= 3]
    s = {"n": bench.n, "n_j": bench.n_j, "distinct_modes": int(len(set(hist["mode"]))),
         "steps_stopped": int(np.sum(hist["stopped"])), "max_abs_phi_bar": float(np.abs(phi).max()),
         "max_position_error": float(np.abs(err[:, pos]).max()),
         "max_orientation_error": float(np.abs(err[:, ang]).max())}
    if grip.any():
        e = err[grip]
        rel = relative_pose_deviation(head[grip], tail[grip])
        rot = relative_orientation_deviation(head[grip], tail[grip])
        c0 = cart[grip][0]
        travel_target = wd[grip][:, 0] - wd[grip][0, 0]
        travel = cart[grip][:, 0] - c0[0]
        s.update({
            "max_position_error_after_grip": float(np.abs(e[:, pos]).max()),
            "rms_position_error_after_grip": float(np.sqrt(np.mean(e[:, pos] ** 2))),
            "max_orientation_error_after_grip": float(np.abs(e[:, ang]).max()),
            "max_relative_pose_deviation_after_grip": float(rel.max()),
            "max_relative_orientation_deviation_after_grip": float(rot.max()),
            "cart_travel": float(travel[-1]),
            "cart_travel_target": float(travel_target[-1]),
            "max_cart_travel_error": float(np.abs(travel - travel_target).max()),
            "max_cart_lateral_deviation": float(np.abs(cart[grip][:, 1] - c0[1]).max()),
            "max_cart_yaw_deviation": float(np.abs(_wrap(cart[grip][:, 2] - c0[2])).max()),
            "held_fraction_after_grip": float(held[grip].mean()),
            "first_step_not_held_after_grip": (float(t[grip][~held[grip]][0]) if (~held[grip]).any() else None),
            "max_relative_pose_deviation_true_after_grip": float(np.nanmax(np.asarray(hist["rel_true"])[grip])),
            "p95_relative_pose_deviation_true_after_grip": float(np.nanpercentile(np.asarray(hist["rel_true"])[grip], 95)),
            "max_relative_orientation_deviation_true_after_grip": float(np.nanmax(np.asarray(hist["rot_true"])[grip])),
            "p95_relative_pose_deviation_after_grip": float(np.percentile(rel, 95)),
            "contact_fraction_after_grip": [float(v) for v in (np.asarray(hist["force"])[grip] > 0).mean(axis=0)],
            "mean_grip_force_after_grip": [float(v) for v in np.asarray(hist["force"])[grip].mean(axis=0)],
            "max_grip_force": [float(v) for v in np.asarray(hist["force"]).max(axis=0)],
            "max_grip_offset_after_grip": [float(v) for v in np.abs(np.asarray(hist["off"])[grip]).max(axis=0).max(axis=0)],
        })
    margin = np.asarray(hist["margin"])
    s.update({"min_support_margin": float(np.min(margin)),
              "steps_support_margin_negative": int(np.sum(margin < 0)),
              "times_stopped": [float(v) for v in t[np.asarray(hist["stopped"], dtype=bool)]],
              "mean_slip": float(np.mean(hist["slip"])),
              "max_tail_model_gap": float(np.max(hist["gap"])),
              "final_head": [float(v) for v in head[-1]], "final_tail": [float(v) for v in tail[-1]],
              "final_cart": [float(v) for v in cart[-1]], "cart_start": [float(v) for v in cart[0]]})
    return s


# ---------------------------------------------------------------------------------------------------------- plots
def read_columns(run_dir) -> dict:
    """log.csv of a run as {column: float array} (``grounded`` as an (steps, n) bool array)."""
    with open(Path(run_dir) / "log.csv") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    out = {}
    for j, name in enumerate(head):
        if name == "grounded":
            out[name] = np.array([[c == "1" for c in r[j]] for r in body], dtype=bool)
        elif name == "status":
            out[name] = np.array([r[j] for r in body])
        else:
            out[name] = np.array([float(r[j]) for r in body])
    return out


def plot_handcart(run_dir, fig_dir=None, prefix: str = "handcart_", kinematic_dir=None, config=None) -> list[str]:
    """Fig. 8-like panels of a handcart run: paths (top view), errors and the cart, joint angles.

    Writes ``<prefix>paths.png``, ``<prefix>errors.png``, ``<prefix>joints.png`` into ``fig_dir`` (default: the run
    directory) and returns their paths. ``kinematic_dir`` (a kinematic run of the same config) is drawn in grey;
    ``config`` (the TOML) adds the body outline at the start and the end to the paths panel.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..spatial import relative_orientation_deviation, relative_pose_deviation

    d = read_columns(run_dir)
    k = read_columns(kinematic_dir) if kinematic_dir else None
    fig_dir = Path(fig_dir) if fig_dir else Path(run_dir)
    fig_dir.mkdir(parents=True, exist_ok=True)
    t = d["t"]
    files = []

    # Paths, top view.
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=90)
    if config is not None:
        from .. import spatial as sp

        cfg = sp.load_config(str(config))
        m = cfg.model()
        nj = m.n_j
        for idx, style in ((0, ":"), (len(t) - 1, "-")):
            head = [d[f"{p}_h"][idx] for p in ("x", "y", "z", "roll", "pitch", "yaw")]
            q = [d[f"phi_{i}"][idx] for i in range(nj)]
            pts = np.asarray(m.body_points(head, q))
            ax.plot(pts[:, 0], pts[:, 1], style, color="0.45", lw=1.2,
                    label="body, t = 0" if idx == 0 else f"body, t = {t[idx]:.0f} s")
    if k is not None:
        ax.plot(k["x_h"], k["y_h"], color="0.7", lw=3, label="kinematic head / tail")
        ax.plot(k["x_t"], k["y_t"], color="0.7", lw=3)
    ax.plot(d["wd_0"], d["wd_1"], "k--", lw=1, label="targets")
    ax.plot(d["wd_6"], d["wd_7"], "k--", lw=1)
    ax.plot(d["x_h"], d["y_h"], color="C3", lw=1.2, label="head (mocap)")
    ax.plot(d["x_t"], d["y_t"], color="C0", lw=1.2, label="tail (mocap)")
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
    head = np.stack([d[f"{p}_h"] for p in ("x", "y", "z", "roll", "pitch", "yaw")], axis=1)
    tail = np.stack([d[f"{p}_t"] for p in ("x", "y", "z", "roll", "pitch", "yaw")], axis=1)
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
    rel[g] = relative_pose_deviation(head[g], tail[g])
    rot[g] = relative_orientation_deviation(head[g], tail[g])
    axs[2].plot(t, 1e3 * rel, color="C4", lw=0.6, alpha=0.5, label="tail in head frame, mocap: |change| [mm]")
    axs[2].plot(t, 1e3 * rot, color="C5", lw=0.6, alpha=0.5, label="relative orientation, mocap [mrad]")
    if "rel_pos_true" in d:
        axs[2].plot(t, 1e3 * d["rel_pos_true"], color="C4", lw=1.2, label="tail in head frame, physics [mm]")
        axs[2].plot(t, 1e3 * d["rel_rot_true"], color="C5", lw=1.2, label="relative orientation, physics [mrad]")
    if k is not None:
        kh = np.stack([k[f"{p}_h"] for p in ("x", "y", "z", "roll", "pitch", "yaw")], axis=1)
        kt = np.stack([k[f"{p}_t"] for p in ("x", "y", "z", "roll", "pitch", "yaw")], axis=1)
        kg = k["t"] >= 5.0
        axs[2].plot(k["t"][kg], 1e3 * relative_pose_deviation(kh[kg], kt[kg]), color="0.6", lw=1.5,
                    label="kinematic [mm]")
    axs[2].set_ylabel("relative pose")
    axs[2].legend(fontsize=6, loc="upper left")
    c0 = np.argmax(g)
    travel_target = d["wd_0"] - d["wd_0"][c0]
    if has_cart:
        axs[3].plot(t, 1e3 * (d["x_obj"] - d["x_obj"][c0] - travel_target), label="cart travel - target [mm]")
        axs[3].plot(t, 1e3 * (d["y_obj"] - d["y_obj"][c0]), label="cart lateral [mm]")
        axs[3].plot(t, 1e3 * _wrap(d["yaw_obj"] - d["yaw_obj"][c0]), label="cart yaw [mrad]")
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
    nj = sum(1 for c in d if c.startswith("phi_"))
    n = d["grounded"].shape[1]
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
