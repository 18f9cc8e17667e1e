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

#: XH430 encoder: 4096 counts per revolution (ROBOTIS e-Manual, XH430-V350-R, "Present Position" 0.088 deg/count).
ENCODER_RESOLUTION = 2.0 * math.pi / 4096.0


def _heading_of(xmat: np.ndarray) -> float:
    """Heading of a body frame's x axis projected on the floor."""
    return math.atan2(xmat[3], xmat[0])


class MujocoRobot:
    """A wheeled snake robot in MuJoCo with XH430-like servos, a simulated mocap and slip/height sensing."""

    def __init__(
        self,
        params: Optional[RobotParams] = None,
        obj: Optional[ObjectParams] = None,
        seed: int = 0,
        mocap_rate: float = 120.0,
        mocap_noise: float = 0.001,
        mocap_angle_noise: float = 0.002,
        quantize_encoders: bool = True,
    ) -> None:
        """Builds the model. ``mocap_noise`` [m] and ``mocap_angle_noise`` [rad] are standard deviations."""
        self.params = params if params is not None else RobotParams()
        self.obj = obj
        if not (math.isfinite(mocap_rate) and 1.0 <= mocap_rate <= 10000.0):
            raise ValueError(f"mocap_rate = {mocap_rate!r} is out of range: need 1 <= rate <= 10000 Hz")
        for name, value in (("mocap_noise", mocap_noise), ("mocap_angle_noise", mocap_angle_noise)):
            if not (math.isfinite(value) and 0.0 <= value <= 0.1):
                raise ValueError(f"{name} = {value!r} is out of range: need 0 <= value <= 0.1")
        self.mocap_period = 1.0 / mocap_rate
        self.mocap_noise = float(mocap_noise)
        self.mocap_angle_noise = float(mocap_angle_noise)
        self.quantize_encoders = bool(quantize_encoders)
        self.rng = np.random.default_rng(seed)

        self.xml = build_mjcf(self.params, obj)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m, n = self.model, self.params.n
        self.n = n

        def ids(kind, names):
            return np.array([mujoco.mj_name2id(m, kind, s) for s in names], dtype=int)

        J, B, S, G = mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_GEOM
        self.yaw_joints = ids(J, [f"yaw_{i}" for i in range(n)])
        self.pitch_joints = ids(J, [f"pitch_{i}" for i in range(n - 1)])
        self.yaw_qpos = m.jnt_qposadr[self.yaw_joints]
        self.yaw_dof = m.jnt_dofadr[self.yaw_joints]
        self.pitch_qpos = m.jnt_qposadr[self.pitch_joints]
        self.pitch_dof = m.jnt_dofadr[self.pitch_joints]
        self.servo_joints = np.concatenate([self.yaw_joints, self.pitch_joints])
        self.servo_dof = m.jnt_dofadr[self.servo_joints]
        self.head_body = mujoco.mj_name2id(m, B, "link_0")
        self.head_site = mujoco.mj_name2id(m, S, "head_tip")
        self.axle_sites = ids(S, [f"axle_{i}" for i in range(n)])
        self.axle_bodies = m.site_bodyid[self.axle_sites]
        self.tyre_geoms = ids(G, [f"tyre_{i}_{s}" for i in range(n) for s in ("l", "r")]).reshape(n, 2)
        self.floor_geom = mujoco.mj_name2id(m, G, "floor")
        self._tyre_wheel = -np.ones(m.ngeom, dtype=int)
        self._tyre_wheel[self.tyre_geoms.ravel()] = np.repeat(np.arange(n), 2)
        self._tyre_slot = -np.ones(m.ngeom, dtype=int)  # geom id -> 2 i + (0 left, 1 right)
        self._tyre_slot[self.tyre_geoms.ravel()] = np.arange(2 * n)
        self.yaw_act = np.arange(n)  # intvelocity actuators, activations = integrated commands
        self.yaw_ff_act = np.arange(n, 2 * n)
        self.pitch_act = np.arange(2 * n, 3 * n - 1)
        self.object_body = mujoco.mj_name2id(m, B, "object") if obj is not None else -1

        self.grounded = np.ones(n, dtype=bool)
        self.u = np.zeros(n)
        self._mocap = np.zeros(3)
        self._next_mocap = 0.0
        self._slip_sum = np.zeros(n)
        self._slip_count = np.zeros(n)
        self._slip_max = np.full(n, np.nan)
        self._cslip_sum = np.zeros(n)
        self._cslip_max = np.full(n, np.nan)
        self._jacp = np.zeros((3, m.nv))
        self._renderer = None
        #: "tyres" (default): least squares over both tyres of every pair, body tilt free
        #: (:func:`.lifting.pitch_targets_tyres`); "axles": axle centres exact with the head level (:func:`.lifting.pitch_targets`).
        self.lift_method = "tyres"
        self._pitch_target = np.zeros(n - 1)
        self._pitch_integral = np.zeros(n - 1)
        #: largest speed [rad/s] of the pitch set-point (like the servo's Profile Velocity); 0: a mode's shape is
        #: commanded at once (a step) and the position loop alone sets how fast the wheels rise and come down
        self.pitch_rate = 0.0
        self.reset([0.0, 0.0, math.pi], np.zeros(n), settle=0.0)

    # ------------------------------------------------------------------ state
    @property
    def time(self) -> float:
        """Simulated time [s] since the end of ``reset``."""
        return float(self.data.time)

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
        if not (math.isfinite(settle) and 0 <= settle <= 10):
            raise ValueError(f"settle = {settle!r} is out of range: need 0 <= settle <= 10 s")
        m, d, p = self.model, self.data, self.params
        mujoco.mj_resetData(m, d)
        self.grounded = self._check_mask(grounded) if grounded is not None else np.ones(self.n, dtype=bool)
        pitch = self._shape(phi)
        th = head[2]
        d.qpos[0:3] = [head[0] - p.link_length * math.cos(th), head[1] - p.link_length * math.sin(th),
                       p.wheel_radius]
        d.qpos[3:7] = [math.cos(th / 2), 0.0, 0.0, math.sin(th / 2)]
        d.qpos[self.yaw_qpos] = phi
        d.qpos[self.pitch_qpos] = pitch
        d.act[self.yaw_act] = phi
        d.ctrl[:] = 0.0
        d.ctrl[self.pitch_act] = pitch
        self._pitch_target = pitch
        self._pitch_integral = np.zeros(self.n - 1)
        if self.object_body >= 0:
            adr = m.jnt_qposadr[m.body_jntadr[self.object_body]]
            xy = object_xy if object_xy is not None else (self.obj.x, self.obj.y)
            d.qpos[adr:adr + 3] = [xy[0], xy[1], self.obj.height / 2]
            d.qpos[adr + 3:adr + 7] = [1, 0, 0, 0]
        self.u = np.zeros(self.n)
        mujoco.mj_kinematics(m, d)
        d.qpos[2] -= self.wheel_heights().min()  # the lowest tyre just touches the floor (head link level)
        mujoco.mj_forward(m, d)
        if settle > 0:
            self._advance(settle, track=False)
        d.time = 0.0
        mujoco.mj_forward(m, d)
        self._next_mocap = 0.0
        self._sample_mocap()
        self._slip_sum[:] = 0.0
        self._slip_count[:] = 0.0
        self._slip_max[:] = np.nan
        self._cslip_sum[:] = 0.0
        self._cslip_max[:] = np.nan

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
        self._update_pitch()

    def set_yaw_velocity(self, u: Sequence[float]) -> None:
        """Yaw joint velocity command [rad/s]; NaN/inf rejected, magnitudes clipped to the no-load speed."""
        u = np.asarray(u, dtype=float)
        if u.shape != (self.n,):
            raise ValueError(f"u has shape {u.shape}, expected ({self.n},)")
        if not np.all(np.isfinite(u)):
            raise ValueError("u must be finite (a NaN command never reaches a motor)")
        w0 = self.params.no_load_speed
        self.u = np.clip(u, -w0, w0)
        self.data.ctrl[self.yaw_act] = self.u
        self.data.ctrl[self.yaw_ff_act] = self.u

    def step(self, dt: float, keep_stats: bool = False) -> None:
        """Advances the physics by ``dt`` seconds (rounded to whole physics steps) and sums slip statistics.

        ``keep_stats``: continue the slip statistics of the previous call (one control step in two parts)."""
        if not (math.isfinite(dt) and 0 < dt <= 10):
            raise ValueError(f"dt = {dt!r} is out of range: need 0 < dt <= 10 s")
        if not keep_stats:
            self._slip_sum[:] = 0.0
            self._slip_count[:] = 0.0
            self._slip_max[:] = np.nan
            self._cslip_sum[:] = 0.0
            self._cslip_max[:] = np.nan
        self._advance(dt, track=True)

    def _advance(self, dt: float, track: bool) -> None:
        m, d = self.model, self.data
        ts = m.opt.timestep
        t_end = d.time + dt
        while d.time < t_end - 0.5 * ts:
            target = min(self._next_mocap, t_end) if track else t_end
            target = min(target, d.time + self.mocap_period)  # servo limits / pitch shape refresh at >= 120 Hz
            k = max(1, int(round((target - d.time) / ts)))
            self._update_torque_limits()
            self._update_pitch(k * ts)
            mujoco.mj_step(m, d, nstep=k)
            if track:
                if d.time >= self._next_mocap - 0.5 * ts:
                    self._sample_mocap()
                slip = self.side_slip()
                c = self.wheel_contacts()
                self._slip_sum += np.where(c, np.abs(slip), 0.0)
                self._slip_count += c
                self._slip_max = np.where(c, np.fmax(self._slip_max, np.abs(slip)), self._slip_max)
                cs = self.contact_slip()
                self._cslip_sum += np.where(c, np.nan_to_num(cs), 0.0)
                self._cslip_max = np.where(c, np.fmax(self._cslip_max, cs), self._cslip_max)

    def _update_torque_limits(self) -> None:
        """DC-motor line: voltage limits tau_s (+-1 - w/w0), then the current limit +-tau_s."""
        p = self.params
        w = self.data.qvel[self.servo_dof] / p.no_load_speed
        ts = p.stall_torque
        lo = np.clip(-ts * (1.0 + w), -ts, ts)
        hi = np.clip(ts * (1.0 - w), -ts, ts)
        # Driven past twice the no-load speed the two lines cross; keep the range non-empty there.
        lo = np.minimum(lo, hi)
        self.model.jnt_actfrcrange[self.servo_joints, 0] = lo
        self.model.jnt_actfrcrange[self.servo_joints, 1] = hi

    def _update_pitch(self, dt: float = 0.0) -> None:
        """Re-solves the lift shape from the yaw angles; the integral term (like the servo's Position I Gain)
        shifts the set-point until the joint sits at the target despite gravity, within +-pitch_i_limit."""
        p = self.params
        pitch = self._shape(self.data.qpos[self.yaw_qpos])
        if self.pitch_rate > 0:  # profile: the set-point moves towards the shape at pitch_rate
            if dt > 0:
                step = self.pitch_rate * dt
                pitch = self._pitch_target + np.clip(pitch - self._pitch_target, -step, step)
            else:
                pitch = self._pitch_target
        self._pitch_target = pitch
        if dt > 0:
            err = pitch - self.data.qpos[self.pitch_qpos]
            self._pitch_integral = np.clip(self._pitch_integral + p.pitch_ki * err * dt,
                                           -p.pitch_i_limit, p.pitch_i_limit)
        self.data.ctrl[self.pitch_act] = pitch + self._pitch_integral

    def _shape(self, phi: np.ndarray) -> np.ndarray:
        """Pitch targets of the current mode for yaw angles phi."""
        p = self.params
        if self.lift_method == "tyres":
            return pitch_targets_tyres(self.n, p.link_length, phi, self.grounded, p.lift_height, p.wheel_track,
                                       p.pitch_hinge_limit)[0]
        if self.lift_method == "axles":
            return pitch_targets(self.n, p.link_length, phi, self.grounded, p.lift_height, p.pitch_hinge_limit,
                                 p.wheel_track)[0]
        raise ValueError(f"lift_method = {self.lift_method!r} is not allowed: need 'tyres' or 'axles'")

    def _sample_mocap(self) -> None:
        d = self.data
        x, y = d.site_xpos[self.head_site][:2]
        th = _heading_of(d.xmat[self.head_body])
        noise = self.rng.normal(0.0, 1.0, 3) * [self.mocap_noise, self.mocap_noise, self.mocap_angle_noise]
        self._mocap = np.array([x, y, th]) + noise
        self._mocap[2] = math.remainder(self._mocap[2], 2 * math.pi)
        # The next sample is due one period after this one (not after "now"), like a free-running camera.
        self._next_mocap += self.mocap_period
        while self._next_mocap <= d.time:
            self._next_mocap += self.mocap_period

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
        q = self.data.qpos[self.yaw_qpos].copy()
        if self.quantize_encoders:
            q = np.round(q / ENCODER_RESOLUTION) * ENCODER_RESOLUTION
        return q

    def true_yaw_angles(self) -> np.ndarray:
        """Exact yaw joint angles [rad]."""
        return self.data.qpos[self.yaw_qpos].copy()

    def pitch_angles(self) -> np.ndarray:
        """Pitch joint angles [rad] (positive = rear part up)."""
        return self.data.qpos[self.pitch_qpos].copy()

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

    def side_slip(self) -> np.ndarray:
        """Side-slip velocity of every axle centre [m/s], eq. (1): xdot_i sin(theta_i) - ydot_i cos(theta_i)."""
        m, d = self.model, self.data
        out = np.empty(self.n)
        vel = np.zeros(6)
        for i, s in enumerate(self.axle_sites):
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, s, vel, 0)
            th = _heading_of(d.xmat[self.axle_bodies[i]])
            out[i] = vel[3] * math.sin(th) - vel[4] * math.cos(th)
        return out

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
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self._slip_count > 0, self._cslip_sum / np.maximum(self._slip_count, 1), np.nan)

    def step_contact_slip_max(self) -> np.ndarray:
        """Largest contact slip [m/s] of each pair over the last ``step`` (120 Hz samples; NaN if no contact)."""
        return self._cslip_max.copy()

    def step_slip(self) -> np.ndarray:
        """Mean |side-slip| [m/s] of each wheel over the last ``step`` while it touched the floor (NaN if never)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self._slip_count > 0, self._slip_sum / np.maximum(self._slip_count, 1), np.nan)

    def step_slip_max(self) -> np.ndarray:
        """Largest |side-slip| [m/s] of each wheel over the last ``step`` while it touched the floor (NaN if never).

        Sampled at every mocap tick (120 Hz), not every physics step."""
        return self._slip_max.copy()

    def wheel_heights(self) -> np.ndarray:
        """Clearance of every wheel pair above the floor [m]: lowest tyre bottom (centre z - radius)."""
        z = self.data.geom_xpos[self.tyre_geoms][:, :, 2] - self.params.wheel_radius
        return z.min(axis=1)

    def tyre_contacts(self) -> np.ndarray:
        """(n, 2) count of floor contacts of each tyre (left, right)."""
        counts = np.zeros(2 * self.n, dtype=int)
        d = self.data
        if d.ncon:
            geom = np.asarray(d.contact.geom)[: d.ncon]
            other = np.where(geom[:, 0] == self.floor_geom, geom[:, 1], geom[:, 0])
            on_floor = (geom == self.floor_geom).any(axis=1)
            slot = self._tyre_slot[other[on_floor]]
            np.add.at(counts, slot[slot >= 0], 1)
        return counts.reshape(self.n, 2)

    def wheel_contacts(self) -> np.ndarray:
        """True where at least one tyre of the pair touches the floor."""
        return self.tyre_contacts().sum(axis=1) > 0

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

    # -------------------------------------------------------------- rendering
    def render(self, path: Optional[str] = None, width: int = 640, height: int = 480,
               distance: Optional[float] = None, elevation: float = -60.0, azimuth: float = 90.0,
               lookat: Optional[Sequence[float]] = None) -> np.ndarray:
        """Renders the scene offscreen (camera looking at the robot's centre of mass, or at the floor point
        ``lookat``); optionally writes a PNG."""
        from .render import render_frame, save_png

        img = render_frame(self, width, height, distance, elevation, azimuth, lookat)
        if path is not None:
            save_png(path, img)
        return img


def run(cfg, log_path, progress=None, **options):
    """``snakecpp simulate CONFIG --engine mujoco``: see :func:`snakecpp.mujoco.runner.run`."""
    from .runner import run as _run

    return _run(cfg, log_path, progress=progress, **options)
