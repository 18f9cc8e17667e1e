"""The MuJoCo robot: servos in, mocap / joint encoders / slip out.

Tutorial
--------
::

    from snakecpp.mujoco import MujocoRobot, RobotParams
    robot = MujocoRobot(RobotParams(n=9), seed=1)
    robot.reset(head=[0, 0, np.pi], phi=phi0)          # places the body, settles it on its wheels, t = 0
    robot.set_grounded(mask)                             # bool (n,), true = grounded; lifts the others
    robot.set_yaw_velocity(u)                            # rad/s, clipped to the servo's no-load speed
    robot.step(0.05)                                     # physics for one control period
    head = robot.mocap_head()                            # latest 120 Hz sample, 1 mm noise
    phi = robot.yaw_angles()                             # encoder reading (4096 counts / rev)
    slip = robot.step_slip()                             # mean |side-slip| [m/s] per wheel over the last step

What is modelled
----------------
* Yaw servos in velocity mode: a PI velocity loop (see :mod:`.model`) whose command is clipped to the no-load
  speed, and whose torque is limited by the DC-motor line: tau in [-ts (1 + w/w0), ts (1 - w/w0)] within +-ts
  (voltage limit, then current limit), refreshed every mocap tick from the joint speed w.
* Pitch servos in position mode, commanded from the mode by :func:`.lifting.pitch_targets` and re-solved from
  the measured yaw angles every mocap tick, so a lifted wheel stays lifted while the body bends.
* Mocap: the head tip and heading sampled at 120 Hz with Gaussian noise (seedable) and held until the next
  sample, as the paper's Motive stream; a controller reads the latest sample.

\\warning ``reset`` settles the robot for ``settle`` seconds before t = 0; the head moves by well under a
millimetre then, but read the start pose from ``true_head()`` if you compare against the commanded one.
"""
from __future__ import annotations

import math
from typing import Optional, Sequence

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from .lifting import pitch_targets, pitch_targets_tyres  # noqa: E402
from .model import ObjectParams, RobotParams, build_mjcf  # noqa: E402
from .robot_base import ENCODER_RESOLUTION, PhysicsRobot  # noqa: E402,F401


def _heading_of(xmat: np.ndarray) -> float:
    """Heading of a body frame's x axis projected on the floor."""
    return math.atan2(xmat[3], xmat[0])


class MujocoRobot(PhysicsRobot):
    """A wheeled snake robot in MuJoCo with XH430-like servos, a simulated mocap and slip/height sensing.

    The servos, the mocap schedule, the slip statistics and the contacts are :class:`.robot_base.PhysicsRobot`'s;
    this class adds the planar pose (x, y, theta), the lift shape of a mode and the contact slip."""

    def __init__(
        self,
        params: Optional[RobotParams] = None,
        obj: Optional[ObjectParams] = None,
        seed: int = 0,
        mocap_rate: float = 120.0,
        mocap_noise: float = 0.001,
        mocap_angle_noise: float = 0.002,
        quantize_encoders: bool = True,
        mocap_latency: float = 0.0,
    ) -> None:
        """Builds the model. ``mocap_noise`` [m] and ``mocap_angle_noise`` [rad] are standard deviations;
        ``mocap_latency`` [s] the age of the sample the controller reads."""
        self.params = params if params is not None else RobotParams()
        self.obj = obj
        self.n = n = self.params.n
        self._init_sensing(seed, mocap_rate, mocap_noise, mocap_angle_noise, quantize_encoders, mocap_latency)
        self._load(build_mjcf(self.params, obj))
        m = self.model
        self.object_body = int(self._name_ids(mujoco.mjtObj.mjOBJ_BODY, ["object"])[0]) if obj is not None else -1

        self.grounded = np.ones(n, dtype=bool)
        self.u = np.zeros(n)
        self._mocap = np.zeros(3)
        self._cslip_sum = np.zeros(n)
        self._cslip_max = np.full(n, np.nan)
        self._jacp = np.zeros((3, m.nv))
        #: "tyres" (default): least squares over both tyres of every pair, body tilt free
        #: (:func:`.lifting.pitch_targets_tyres`); "axles": axle centres exact with the head level (:func:`.lifting.pitch_targets`).
        self.lift_method = "tyres"
        self._pitch_target = np.zeros(n - 1)
        self._pitch_goal: Optional[np.ndarray] = None  #: pitch goals commanded from outside (set_pitch_goal)
        #: largest speed [rad/s] of the pitch set-point (like the servo's Profile Velocity); 0: a mode's shape is
        #: commanded at once (a step) and the position loop alone sets how fast the wheels rise and come down
        self.pitch_rate = 0.0
        self.reset([0.0, 0.0, math.pi], np.zeros(n), settle=0.0)

    # ------------------------------------------------------------------ state
    def reset(
        self,
        head: Sequence[float],
        phi: Sequence[float],
        grounded: Optional[Sequence[bool]] = None,
        object_xy: Optional[Sequence[float]] = None,
        settle: float = 0.3,
    ) -> None:
        """Places the robot with head tip pose ``head`` = (x_h, y_h, theta_h) and yaw angles ``phi``.

        The pitch joints take the shape of mode ``grounded`` (default all grounded); the body is then left to
        settle on its wheels for ``settle`` seconds with the yaw servos holding, and the clock is set to 0.
        """
        head = np.asarray(head, dtype=float)
        phi = np.asarray(phi, dtype=float)
        if head.shape != (3,) or not np.all(np.isfinite(head)):
            raise ValueError(f"head must be 3 finite numbers (x_h, y_h, theta_h), got {head!r}")
        if phi.shape != (self.n,) or not np.all(np.isfinite(phi)):
            raise ValueError(f"phi must be {self.n} finite angles, got shape {phi.shape}")
        if np.any(np.abs(phi) >= self.params.yaw_hinge_limit):
            raise ValueError(f"phi must lie within +-yaw_hinge_limit = {self.params.yaw_hinge_limit} rad")
        self._check_settle(settle)
        m, d, p = self.model, self.data, self.params
        self.grounded = self._check_mask(grounded) if grounded is not None else np.ones(self.n, dtype=bool)
        pitch = self._shape(phi)
        th = head[2]
        self._place([head[0] - p.link_length * math.cos(th), head[1] - p.link_length * math.sin(th), p.wheel_radius],
                    [math.cos(th / 2), 0.0, 0.0, math.sin(th / 2)], phi, pitch)
        self._pitch_target = pitch
        if self.object_body >= 0:
            adr = m.jnt_qposadr[m.body_jntadr[self.object_body]]
            xy = object_xy if object_xy is not None else (self.obj.x, self.obj.y)
            d.qpos[adr:adr + 3] = [xy[0], xy[1], self.obj.height / 2]
            d.qpos[adr + 3:adr + 7] = [1, 0, 0, 0]
        self.u = np.zeros(self.n)
        mujoco.mj_kinematics(m, d)
        d.qpos[2] -= self.wheel_heights().min()  # the lowest tyre just touches the floor (head link level)
        self._settle(settle)

    @staticmethod
    def _as_mask(grounded) -> np.ndarray:
        g = np.asarray(grounded)
        if g.dtype != bool:
            if not np.all(np.isin(g, (0, 1))):
                raise ValueError("grounded must be booleans or 0/1 (true = grounded)")
            g = g.astype(bool)
        return g

    def _check_mask(self, grounded) -> np.ndarray:
        g = self._as_mask(grounded)
        if g.shape != (self.n,):
            raise ValueError(f"grounded has shape {g.shape}, expected ({self.n},)")
        if not g.any():
            raise ValueError("grounded: a mode must ground at least one wheel")
        return g.copy()

    # --------------------------------------------------------------- commands
    def set_grounded(self, grounded: Sequence[bool]) -> None:
        """Selects the mode: true = grounded; lifted wheels rise by ``params.lift_height`` via the pitch joints."""
        self.grounded = self._check_mask(grounded)
        self._pitch_goal = None
        self._update_pitch()

    def set_pitch_goal(self, pitch: Sequence[float]) -> None:
        """Commands the n-1 pitch servos directly [rad] (positive = rear part up), as snake-controller's lift pattern
        does over the bus (the hardware-in-the-loop plant, :mod:`snakecpp.hil`). Goals beyond
        ``params.pitch_hinge_limit`` are clipped, as the hinge would stop them. Until the next :meth:`set_grounded`
        the mode's shape is no longer solved here; ``pitch_rate`` still limits how fast the set-point moves."""
        g = np.asarray(pitch, dtype=float)
        if g.shape != (self.n - 1,) or not np.all(np.isfinite(g)):
            raise ValueError(f"pitch must be {self.n - 1} finite angles [rad], got {g!r}")
        lim = self.params.pitch_hinge_limit
        self._pitch_goal = np.clip(g, -lim, lim)
        self._update_pitch()

    def set_yaw_velocity(self, u: Sequence[float]) -> None:
        """Yaw joint velocity command [rad/s]; NaN/inf rejected, magnitudes clipped to the no-load speed."""
        self._set_u(self._checked_rates(u, self.n))

    def _clear_slip(self) -> None:
        super()._clear_slip()
        self._cslip_sum[:] = 0.0
        self._cslip_max[:] = np.nan

    def _sum_slip(self) -> np.ndarray:
        c = super()._sum_slip()
        cs = self.contact_slip()
        self._cslip_sum += np.where(c, np.nan_to_num(cs), 0.0)
        self._cslip_max = np.where(c, np.fmax(self._cslip_max, cs), self._cslip_max)
        return c

    def _update_pitch(self, dt: float = 0.0) -> None:
        """Re-solves the lift shape from the yaw angles, moved at ``pitch_rate``; the servo's integral term
        (:meth:`_integrate_pitch`) runs over ``dt`` > 0."""
        pitch = self._shape(self.data.qpos[self.yaw_qpos])
        if self.pitch_rate > 0:  # profile: the set-point moves towards the shape at pitch_rate
            if dt > 0:
                step = self.pitch_rate * dt
                pitch = self._pitch_target + np.clip(pitch - self._pitch_target, -step, step)
            else:
                pitch = self._pitch_target
        self._pitch_target = pitch
        self.data.ctrl[self.pitch_act] = self._integrate_pitch(pitch, dt) if dt > 0 else pitch + self._pitch_integral

    def _shape(self, phi: np.ndarray) -> np.ndarray:
        """Pitch targets of the current mode for yaw angles phi (or the goals of :meth:`set_pitch_goal`)."""
        p = self.params
        if self._pitch_goal is not None:
            return self._pitch_goal
        if self.lift_method == "tyres":
            return pitch_targets_tyres(self.n, p.link_length, phi, self.grounded, p.lift_height, p.wheel_track,
                                       p.pitch_hinge_limit)[0]
        if self.lift_method == "axles":
            return pitch_targets(self.n, p.link_length, phi, self.grounded, p.lift_height, p.pitch_hinge_limit,
                                 p.wheel_track)[0]
        raise ValueError(f"lift_method = {self.lift_method!r} is not allowed: need 'tyres' or 'axles'")

    def _measure_mocap(self) -> np.ndarray:
        d = self.data
        x, y = d.site_xpos[self.head_site][:2]
        th = _heading_of(d.xmat[self.head_body])
        noise = self.rng.normal(0.0, 1.0, 3) * [self.mocap_noise, self.mocap_noise, self.mocap_angle_noise]
        w = np.array([x, y, th]) + noise
        w[2] = math.remainder(w[2], 2 * math.pi)
        return w

    # ---------------------------------------------------------------- sensing
    def mocap_head(self) -> np.ndarray:
        """Latest mocap sample of the head tip pose (x_h, y_h, theta_h); theta_h wrapped to (-pi, pi]."""
        return self._mocap.copy()

    def true_head(self) -> np.ndarray:
        """Noise-free head tip pose (x_h, y_h, theta_h) now; theta_h wrapped to (-pi, pi]."""
        d = self.data
        x, y = d.site_xpos[self.head_site][:2]
        return np.array([x, y, _heading_of(d.xmat[self.head_body])])

    def yaw_angles(self) -> np.ndarray:
        """Encoder reading of the yaw joints [rad] (quantised to 4096 counts/rev unless disabled)."""
        return self._encoders(self.data.qpos[self.yaw_qpos].copy())

    def true_yaw_angles(self) -> np.ndarray:
        """Exact yaw joint angles [rad]."""
        return self.data.qpos[self.yaw_qpos].copy()

    def yaw_velocities(self) -> np.ndarray:
        """Yaw joint speeds [rad/s]."""
        return self.data.qvel[self.yaw_dof].copy()

    def wheel_poses(self) -> np.ndarray:
        """(n, 3) axle centre (x, y) and heading theta_i of every wheel, from the physics."""
        d = self.data
        out = np.empty((self.n, 3))
        out[:, :2] = d.site_xpos[self.axle_sites][:, :2]
        out[:, 2] = [_heading_of(d.xmat[b]) for b in self.axle_bodies]
        return out

    @staticmethod
    def _lateral(v: np.ndarray, xmat: np.ndarray) -> float:
        """Side-slip of :meth:`side_slip`, eq. (1): xdot_i sin(theta_i) - ydot_i cos(theta_i) (planar heading)."""
        th = _heading_of(xmat)
        return v[0] * math.sin(th) - v[1] * math.cos(th)

    def contact_slip(self) -> np.ndarray:
        """Largest lateral speed [m/s] of the tyre material at its floor contact, per pair (NaN: no contact).

        Unlike :meth:`side_slip` (eq. 1 at the axle centre, 25 mm above the floor), this is zero while the body
        merely rocks about its contact line (it does so at every mode switch): it is the sliding of the tyre."""
        m, d = self.model, self.data
        out = np.full(self.n, np.nan)
        for c in d.contact[: d.ncon]:
            geom = c.geom2 if c.geom1 == self.floor_geom else c.geom1
            w = self._tyre_wheel[geom]
            if w < 0 or (c.geom1 != self.floor_geom and c.geom2 != self.floor_geom):
                continue
            mujoco.mj_jac(m, d, self._jacp, None, c.pos, m.geom_bodyid[geom])
            v = self._jacp @ d.qvel
            th = _heading_of(d.xmat[self.axle_bodies[w]])
            s = abs(v[0] * math.sin(th) - v[1] * math.cos(th))
            out[w] = s if not np.isfinite(out[w]) else max(out[w], s)
        return out

    def step_contact_slip(self) -> np.ndarray:
        """Mean contact slip (:meth:`contact_slip`) [m/s] of each pair over the last ``step`` (NaN if no contact)."""
        return self._step_mean(self._cslip_sum)

    def step_contact_slip_max(self) -> np.ndarray:
        """Largest contact slip [m/s] of each pair over the last ``step`` (120 Hz samples; NaN if no contact)."""
        return self._cslip_max.copy()

    def object_pose(self) -> np.ndarray:
        """(x, y, theta) of the object, or raises if the model has none."""
        if self.object_body < 0:
            raise RuntimeError("this robot was built without an [object]")
        d = self.data
        x, y = d.xpos[self.object_body][:2]
        return np.array([x, y, _heading_of(d.xmat[self.object_body])])

    def head_tip_height(self) -> float:
        """Height of the head tip above the floor [m]."""
        return float(self.data.site_xpos[self.head_site][2])


