"""The handcart bench: the n = 15 robot with raised head and tail (the planar bench's MJCF generator, with the
forks) and the cart (cart.py), in MuJoCo, with servos, a 6-DOF motion capture of head and tail and slip sensing.

Tutorial
--------
::

    import snakecpp as sc
    from snakecpp.mujoco.handcart import HandcartBench
    cfg = sc.load_config("examples/handcart.toml")
    loop = sc.spatial.ControlLoop(cfg)
    bench = HandcartBench.from_config(cfg, loop)    # robot + forks + cart, via MjSpec
    bench.reset(*loop.initial_state())              # the 3D pose of the config, settled on its wheels
    bench.command(u, grounded); bench.step(0.05)    # u: phi_bar rates; yaw -> velocity servos, pitch -> positions
    bench.mocap_head(), bench.mocap_tail()          # 6-DOF poses at 120 Hz with noise, z above the axle plane
    bench.cart_pose()                               # (x, y, yaw) of the cart

Servos: yaw joints in velocity mode (the planar bench's PI velocity loop and DC-motor line); every pitch joint in
position mode with the integral term of the planar bench. The raised pitch joints follow the integral of their
commanded rate (a ramp within each control period); the middle pitch joints (and corrections on the two boundary
joints g0, g1) lift the mode's wheels (lift.middle_lift).

\\warning The control points are the model's: the head tip and the tail wheel's axle centre, not the forks.
"""
from __future__ import annotations

import math
from typing import Optional, Sequence

import mujoco
import numpy as np

from ... import _core
from ... import spatial as sp
from ..config import robot_params, sensing_options
from ..model import RobotParams, build_mjcf
from ..robot_base import PhysicsRobot
from .cart import CartParams, add_cart, add_fork, cart_params, design_grip, quat
from .lift import middle_lift

#: Which entries of w_bar are angles (roll, pitch, yaw of head and tail).
ANGLES = np.array([a % 6 >= 3 for a in range(12)])


class HandcartBench(PhysicsRobot):
    """The raised n-wheel robot and the cart in MuJoCo, with servos, a 6-DOF mocap of head and tail, slip sensing.

    The servos, the mocap schedule, the slip statistics and the contacts are :class:`.robot_base.PhysicsRobot`'s;
    this class adds the forks and the cart, the 6-DOF poses, the raised joints' ramps and the middle lift."""

    def __init__(self, model, pitch: Sequence[float], grip: np.ndarray, params: RobotParams,
                 cart: Optional[CartParams] = None, seed: int = 0, mocap_rate: float = 120.0,
                 mocap_noise: float = 0.001, mocap_angle_noise: float = 0.002, quantize_encoders: bool = True,
                 mocap_latency: float = 0.0, travel: Sequence[float] = (1.0, 0.0, 0.0), set_down: float = 0.0) -> None:
        """A bench of the 3D `model` (spatial.SpatialModel) whose raised joints start at `pitch` and whose forks meet
        the handle at the grip pose `grip` (w_bar, 12 values) pushed along `travel`, with a set-down of `set_down`
        seconds at a mode switch ([modes] set_down)."""
        self.sp_model = model
        n, l = model.n, model.link_length
        self.params = p = params
        if p.n != n:
            raise ValueError(f"RobotParams n = {p.n} must match the model's n = {n}")
        raised = np.abs(np.asarray(pitch, dtype=float))
        if raised.size and raised.max() >= p.pitch_hinge_limit - 0.1:
            raise ValueError(f"[engine] pitch_hinge_limit = {p.pitch_hinge_limit} is out of range: need > "
                             f"max |[spatial] pitch| + 0.1 = {raised.max() + 0.1:.3f} rad")
        self.cart_params = cart if cart is not None else CartParams()
        self._init_sensing(seed, mocap_rate, mocap_noise, mocap_angle_noise, quantize_encoders, mocap_latency)
        self.n, self.n_j = n, model.n_j
        self.g0, self.g1 = model.first_ground_wheel, model.last_ground_wheel
        self.raised_pitch = np.array([i for i in range(n - 1) if model.pitch_column(i) >= 0], dtype=int)
        self.raised_column = np.array([model.pitch_column(i) for i in self.raised_pitch], dtype=int)
        self.grip = np.asarray(grip, dtype=float)
        self.travel = np.asarray(travel, dtype=float)  #: direction of the push
        g = design_grip(self.cart_params, self.grip, self.travel)
        self.reach_head, self.reach_tail, self.grip_head, self.grip_tail = g.reach_head, g.reach_tail, g.grip_head, g.grip_tail
        self._design = g
        self._load(self._build())
        self._cart_ids()
        self.grounded = np.ones(n, dtype=bool)
        self.u = np.zeros(self.n_j)
        self._pitch_base = np.zeros(n - 1)   # controlled part of the pitch targets (raised joints), at the tick
        self._pitch_rate = np.zeros(n - 1)
        self._pitch_lift = np.zeros(n - 1)
        self._mocap = np.zeros(12)
        # [modes] set_down: which wheels are down at a switch is the C++ SetDown's (control/set_down.hpp), the
        # one snake-controller lifts by
        self.set_down = set_down

    @classmethod
    def from_config(cls, cfg, loop) -> "HandcartBench":
        """The bench of a 3D config ([robot], [engine], [object], [mocap]) whose loop's target gives the grip pose."""
        if cfg.target.type != "handcart":
            raise ValueError(f"[target] type = {cfg.target.type!r}: the MuJoCo handcart needs \"handcart\"")
        grip = np.asarray(loop.target.at(cfg.target.grip_time)[0], dtype=float)
        return cls(loop.model, cfg.spatial.pitch, grip, robot_params(cfg), cart_params(cfg.object),
                   set_down=cfg.modes.set_down, **sensing_options(cfg))

    @property
    def set_down(self) -> float:
        """[modes] set_down [s]: at a mode switch the wheels grounded in the old or the new mode stay down this long
        before the new mode's lifted wheels rise (control/set_down.hpp; 0: at once). Set it before :meth:`reset`."""
        return self._set_down.set_down

    @set_down.setter
    def set_down(self, seconds: float) -> None:
        self._set_down = _core.SetDown(self.n, float(seconds))
        self._set_down.reset(self.grounded)

    # ---------------------------------------------------------------------------------------------- model building
    def _build(self) -> str:
        p, n, l = self.params, self.n, self.params.link_length
        spec = mujoco.MjSpec.from_string(build_mjcf(p))
        add_fork(self.cart_params, spec.body("link_0"), "fork_h", l, 1.0, self.reach_head)
        add_fork(self.cart_params, spec.body(f"link_{2 * n - 1}"), "fork_t", -l, -1.0, self.reach_tail)
        self.cart_start, self.handle_half_length = add_cart(spec, self.cart_params, self._design, self.travel,
                                                            p.wheel_radius)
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
        R = np.asarray(sp.rotation(head[3:]))
        base = np.zeros(self.n - 1)
        base[self.raised_pitch] = q[self.raised_column]
        self._place(head[:3] - p.link_length * R[:, 0] + [0.0, 0.0, p.wheel_radius], quat(R), q[:self.n], base)
        self.grounded = np.ones(self.n, dtype=bool)
        self._set_down.reset(self.grounded)  # settled on every wheel: the first command is a switch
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
        self._set_down.command(self.data.time, g)  # a new mode: a set-down from now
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
        mask = self._set_down.down(self.data.time)  # the mode's wheels, or within a set-down both modes'
        self._pitch_lift = middle_lift(self.n, p.link_length, self.data.qpos[self.yaw_qpos], mask, self.g0,
                                       self.g1, p.lift_height, p.wheel_track, p.pitch_hinge_limit / 2)

    # ----------------------------------------------------------------------------------------------------- sensing
    def _pose(self, site: int, body: int) -> np.ndarray:
        d = self.data
        out = np.empty(6)
        out[:3] = d.site_xpos[site]
        out[2] -= self.params.wheel_radius  # the spatial model's z = 0 is the plane of the grounded axles
        out[3:] = np.asarray(sp.rpy(d.xmat[body].reshape(3, 3)))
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
        w[ANGLES] = _core.wrap_angles(w[ANGLES])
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

    def cart_tilt(self) -> float:
        """Angle between the cart's up axis and the world's vertical [rad]: 0 while all four wheels stand on the
        floor, and it grows as soon as the cart tips onto two of them."""
        return float(math.acos(max(-1.0, min(1.0, self.data.xmat[self.cart_body].reshape(3, 3)[2, 2]))))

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
        com = d.subtree_com[self.head_body][:2]
        margin = _core.hull_margin(np.array(pts).reshape(-1, 2), com) if len(pts) <= 2 * _core.MAX_WHEELS else float("nan")
        return -1.0 if not np.isfinite(margin) else float(margin)

    def render(self, path: Optional[str] = None, width: int = 640, height: int = 480,
               distance: Optional[float] = None, elevation: float = -18.0, azimuth: float = 60.0,
               lookat: Optional[Sequence[float]] = None, caption: Optional[str] = None) -> np.ndarray:
        """Offscreen frame aimed at the robot's centre of mass (or at ``lookat``, world [m]; default distance
        1.45 m), with ``caption`` drawn in; optionally a PNG. The GL context is the planar bench's (:mod:`.render`:
        MUJOCO_GL=egl, or osmesa)."""
        return super().render(path, width, height, 1.45 if distance is None else distance, elevation, azimuth, lookat,
                              caption)

    def grip_point(self, end: str = "h") -> np.ndarray:
        """World position of the head ("h") or tail ("t") fork's grip point [m]."""
        return self.data.site_xpos[self.grip_sites[0 if end == "h" else 1]].copy()
