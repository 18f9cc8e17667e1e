"""The planar MuJoCo engine: :class:`.engine.MujocoRobot` behind the C++ loop (``snakecpp simulate --engine mujoco``).

Every control period the C++ ``ControlLoop`` gets what the robot measures (the latest motion-capture sample of the
head, ``[mocap] latency`` old, and the encoder reading of the yaw joints) and returns u and the mode; this engine
lifts the mode's wheels (at a switch with [modes] set_down, for set_down seconds only those both modes lift, as
snake-controller does), sends u to the velocity servos and runs the physics for dt. log.csv has the kinematic
engine's columns, with ``slip`` the largest side slip [m/s] of a grounded, touching wheel over the step, and these
extra columns:

    x_true, y_true, theta_true   the head tip pose from the physics (the mocap is x_h, y_h, theta_h + noise)
    slip_mean                    mean |side slip| over grounded, touching wheels and the step [m/s]
    lift_min                     lowest clearance of a lifted wheel (one the pitch servos lift) at the end of the
                                 step [m] (NaN: none lifted)
    ground_max                   highest clearance of a grounded wheel [m]
    support_margin               centre of mass to the edge of the grounded tyres' support polygon at the measured
                                 joint angles [m] (< 0: tips; planar/support_margin.hpp)
    x_com, y_com                 centre of mass of the links at the true state before the step
    contact_slip, contact_slip_mean   the same as slip for the lateral speed of the tyre material at its floor
                                 contact (the sliding; the axle-centre slip also counts the body rocking on its tyres)
    x_k_true, y_k_true, theta_k_true   the second control point (axle centre of wheel k and its heading) from the
                                 physics, at the same instant as x_true (the controller's x_k is the forward
                                 kinematics of the encoder readings)
    x_obj, y_obj, caged          with an [object]: its centre and whether it is inside the body's loop (1/0)
                                 ([object] place: at x, y, or set down against the body as it stands at t = 0)
    held                         with [engine] lift_hold: 1 where u was held at 0 for part of the step

Every key it reads is in the C++ schema (docs/configuration.md): [engine], [object], [mocap], [robot], [modes]
set_down.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import _core
from .cage import body_clearance, body_footprint, body_loop, default_object_position, inside, object_against_body
from .config import robot_params, sensing_options
from .engine import MujocoRobot
from .model import ObjectParams
from .render import frame_caption


def grounded_slip(step_max: np.ndarray, step_mean: np.ndarray, grounded: np.ndarray) -> tuple[float, float]:
    """(largest, mean) over the grounded wheels of one step's per-wheel slip statistics; 0 where none touched."""
    smax, smean = step_max[grounded], step_mean[grounded]
    return (float(np.nanmax(smax)) if np.isfinite(smax).any() else 0.0,
            float(np.nanmean(smean)) if np.isfinite(smean).any() else 0.0)


class MujocoPlanarEngine(_core.Engine):
    """The planar robot on MuJoCo as an engine of the C++ loop (see the module docstring)."""

    def __init__(self, cfg, loop, out_dir) -> None:
        super().__init__(cfg.n)
        self.cfg, self.loop = cfg, loop
        self.params = robot_params(cfg)
        self.planar = loop.model  # the controller's model (the cage, the frames)
        self.true_model = _core.PlanarModel(cfg.n, self.params.link_length)  # the robot's own geometry
        head0, phi0 = (np.asarray(v, dtype=float) for v in loop.initial_state())
        self.obj = None
        o = cfg.object
        if o.present:
            xy = (o.x, o.y)
            if not np.all(np.isfinite(xy)):
                xy = default_object_position(self.planar, head0, phi0, o.radius, self.params.link_half_width + 0.005)
            if o.place == "body":  # set down against the body as it stands (the robot's own geometry)
                xy = object_against_body(body_footprint(self.true_model, self.params, head0, phi0, o.height), xy,
                                         o.radius, o.gap)
            self.obj = ObjectParams(radius=o.radius, mass=o.mass, height=o.height, friction=o.friction,
                                    x=float(xy[0]), y=float(xy[1]))
        self.robot = MujocoRobot(self.params, obj=self.obj, **sensing_options(cfg))
        self.robot.reset(head0, phi0, settle=cfg.engine.settle)
        self.robot.pitch_rate = cfg.engine.pitch_rate
        # [modes] set_down: at a switch the pitch servos lift only what both modes lift for set_down seconds of the
        # steps' times k dt, as snake-controller does (control/set_down.hpp, the one computation)
        self.set_down = _core.SetDown(cfg.n, cfg.modes.set_down)
        self.set_down.reset(self.robot.grounded)
        e = cfg.engine
        self.lift_hold = e.lift_hold
        self.out_dir = Path(out_dir)
        self.frames_every = e.frames_every
        self.frame_dir = self.out_dir / "frames"
        if self.frames_every > 0:
            self.frame_dir.mkdir(parents=True, exist_ok=True)
        self.frame_size = (e.frame_width, e.frame_height)
        self.view = self._fixed_view(head0, phi0) if e.frame_camera == "fixed" else {}
        self.dt = cfg.dt
        self.k = 0
        self.next_frame = 0.0
        self.hold_left, self.held_steps, self.prev_grounded = 0.0, 0, None
        self.slip_all, self.lift_all, self.caged_steps = [], [], 0
        self.obj_start = self.robot.object_pose() if self.obj is not None else None
        #: clearance between the object and the nearest tyre or link at t = 0 (after the settle) [m]
        self.obj_start_clearance = (body_clearance(body_footprint(self.true_model, self.params, self.robot.true_head(),
                                                                  self.robot.true_yaw_angles(), o.height),
                                                   self.obj_start[:2], o.radius) if self.obj is not None else None)
        self._extras: list[float] = []

    def _fixed_view(self, head0, phi0) -> dict:
        """One camera over the box around both control points' targets at the start and the end, and the body."""
        t_end = self.cfg.duration
        pts = [np.asarray(self.loop.target.at(t)[0])[[0, 1, 3, 4]].reshape(2, 2) for t in (0.0, t_end)]
        pts.append(body_loop(self.planar, head0, phi0))
        pts = np.vstack(pts)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return {"lookat": 0.5 * (lo + hi), "distance": max(0.8, 1.05 * float(np.max(hi - lo)) + 0.2),
                "elevation": -75.0}

    # --------------------------------------------------------------------------------------- the engine interface
    def measure(self):
        self._phi_measured = self.robot.yaw_angles()
        return self.robot.mocap_head(), self._phi_measured

    def apply(self, u, grounded, dt) -> float:
        robot, n = self.robot, self.cfg.n
        grounded = np.asarray(grounded, dtype=bool)
        true_head = robot.true_head()
        true_point = robot.wheel_poses()[self.loop.wheel]
        com = self.planar.centre_of_mass(true_head, robot.true_yaw_angles())
        if self.frames_every > 0 and self.k * self.dt >= self.next_frame - 1e-9:
            robot.render(str(self.frame_dir / f"frame_{self.k:05d}.png"), *self.frame_size, **self.view,
                         caption=frame_caption(self.k * self.dt))
            self.next_frame += self.frames_every
        down = self.set_down.command(self.k * self.dt, grounded)  # the mode, or within a set-down both modes'
        robot.set_grounded(down)
        if self.lift_hold > 0 and self.prev_grounded is not None and (grounded != self.prev_grounded).any():
            self.hold_left = self.lift_hold  # lift before move: the pitch servos get lift_hold with the yaw joints still
        self.prev_grounded = grounded
        held = 0.0
        if self.hold_left > 1e-9:
            part = min(self.hold_left, dt)
            robot.set_yaw_velocity(np.zeros(n))
            robot.step(part)
            self.hold_left -= part
            held, self.held_steps = 1.0, self.held_steps + 1
            if dt - part > 1e-9:
                robot.set_yaw_velocity(np.asarray(u, dtype=float))
                robot.step(dt - part, keep_stats=True)
        else:
            robot.set_yaw_velocity(np.asarray(u, dtype=float))
            robot.step(dt)
        slip, slip_mean = grounded_slip(robot.step_slip_max(), robot.step_slip(), grounded)
        cslip, cslip_mean = grounded_slip(robot.step_contact_slip_max(), robot.step_contact_slip(), grounded)
        h = robot.wheel_heights()
        lift_min = float(h[~down].min()) if (~down).any() else float("nan")  # the wheels the pitch servos lift
        ground_max = float(h[grounded].max())
        p = self.params
        margin = _core.support_margin(self.true_model, self._phi_measured, grounded, p.link_mass, p.wheel_mass,
                                      p.wheel_track)
        row = [true_head[0], true_head[1], true_head[2], slip_mean, lift_min, ground_max, margin, com[0], com[1],
               cslip, cslip_mean, true_point[0], true_point[1], true_point[2]]
        if self.obj is not None:
            pose = robot.object_pose()
            caged = inside(body_loop(self.planar, robot.true_head(), robot.true_yaw_angles()), pose[:2])
            self.caged_steps += caged
            row += [pose[0], pose[1], 1.0 if caged else 0.0]
        if self.lift_hold > 0:
            row.append(held)
        self._extras = [float(v) for v in row]
        self.slip_all.append(slip_mean)
        self.lift_all.append(lift_min)
        self.k += 1
        return slip

    def extra_columns(self) -> list[str]:
        cols = ["x_true", "y_true", "theta_true", "slip_mean", "lift_min", "ground_max", "support_margin",
                "x_com", "y_com", "contact_slip", "contact_slip_mean", "x_k_true", "y_k_true", "theta_k_true"]
        if self.obj is not None:
            cols += ["x_obj", "y_obj", "caged"]
        if self.lift_hold > 0:
            cols.append("held")
        return cols

    def extras(self) -> list[float]:
        return self._extras

    # ------------------------------------------------------------------------------------------------ the end
    def finish(self, log) -> dict:
        """Writes mujoco.json (the bench's own numbers) next to the log; returns what the summary adds."""
        robot, steps = self.robot, max(self.k, 1)
        lift = np.asarray(self.lift_all, dtype=float)
        report = {
            "engine": "mujoco",
            "timestep": self.params.timestep,
            "lift_height_target": self.params.lift_height,
            "slip_mean": float(np.mean(self.slip_all)) if self.slip_all else None,
            "lift_min": float(np.nanmin(lift)) if np.isfinite(lift).any() else None,
            "mocap": robot.mocap_settings(),
            "max_abs_phi_true": float(np.abs(robot.true_yaw_angles()).max()),
            "pitch_rate": self.robot.pitch_rate,
            "lift_hold": {"seconds": self.lift_hold, "steps_held": self.held_steps},
            "support_margin_filter": {"fallbacks": self.loop.support_fallbacks,
                                      "candidates_filtered_out_total": self.loop.support_filtered_out},
        }
        added = {}
        if self.obj is not None:
            end = robot.object_pose()
            moved = float(np.hypot(*(end - self.obj_start)[:2]))
            report["object"] = {"start": self.obj_start.tolist(), "end": end.tolist(), "moved": moved,
                                "place": self.cfg.object.place, "start_clearance": self.obj_start_clearance,
                                "caged_fraction": self.caged_steps / steps,
                                "caged_at_end": bool(inside(body_loop(self.planar, robot.true_head(),
                                                                      robot.true_yaw_angles()), end[:2]))}
            added = {"object_travel": moved, "caged_fraction": self.caged_steps / steps}
        if self.frames_every > 0:
            robot.render(str(self.frame_dir / f"frame_{self.k:05d}.png"), *self.frame_size, **self.view,
                         caption=frame_caption(self.k * self.dt))
        (self.out_dir / "mujoco.json").write_text(json.dumps(report, indent=2) + "\n")
        return added
