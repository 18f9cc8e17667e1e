"""The closed loop on MuJoCo: ``snakecpp simulate CONFIG --engine mujoco --out DIR``.

Every control period dt the C++ ``ControlLoop`` gets the *measured* state (the latest 120 Hz mocap sample of the
head, the encoder reading of the yaw joints), and returns u and the mode; the bench lifts the mode's wheels,
sends u to the velocity servos and runs the physics for dt. log.csv has the kinematic engine's columns, with
``slip`` the largest side-slip [m/s] of a grounded, touching wheel over the step, plus these extra columns:

    x_true, y_true, theta_true   the head tip pose from the physics (the mocap is x_h, y_h, theta_h + noise)
    slip_mean                    mean |side-slip| over grounded, touching wheels and the step [m/s]
    contact_slip, contact_slip_mean   the same for the lateral speed of the tyre material at its floor contact
                                 (the sliding; the axle-centre slip also counts the body rocking on its tyres)
    lift_min                     lowest clearance of a lifted wheel at the end of the step [m] (NaN: none lifted)
    ground_max                   highest clearance of a grounded wheel [m]
    support_margin               centre of mass to the edge of the grounded tyres' support polygon [m] (< 0: tips)
    x_com, y_com                 centre of mass of the links (the kinematic engine's columns)
    x_obj, y_obj, caged          with an [object]: its centre and whether it is inside the body's loop (1/0)
    candidates_ok, held          with support_margin / lift_hold: candidates that passed the margin filter at the
                                 last selection; 1 where the lift hold zeroed u for part of the step

Config sections read here (all keys optional; an unknown key is an error that lists the allowed ones):

    [engine]   type = "mujoco", timestep, seed, settle, lift_angle, friction, link_mass, wheel_mass, wheel_radius,
               stall_torque, frames_every (s, 0 = off), frame_width, frame_height, frame_camera ("follow": aimed
               at the centre of mass; "fixed": one view over the whole target path, so the motion shows),
               support_margin (m; leave out candidates whose centre of mass is closer than this to the edge of
               their grounded tyres' support polygon, see .loop.MarginLoop; absent = off),
               support_margin_predict (bool; also along the kinematic prediction of the hold t_sigma),
               lift_hold (s; after a mode switch send u = 0 for this long while the pitch servos lift and set
               down the wheels: "lift before move"; 0 = off),
               pitch_rate (rad/s; the pitch set-points move to a new mode's shape at this speed, like the servo's
               Profile Velocity; 0 = at once)
    [mocap]    rate (Hz), noise (m), angle_noise (rad)    -- other keys belong to the hardware side and are ignored
    [object]   radius, mass, height, friction, x, y       -- x, y default to a point inside the initial body loop
"""
from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from .engine import MujocoRobot
from .lifting import support_margin
from .loop import CsvLog, MarginLoop
from .model import ObjectParams, RobotParams

#: [engine] keys of every MuJoCo run (the planar one here and the handcart): physics (:func:`robot_params`), the
#: seed and settle time (:func:`sensing_options`, ``reset``) and PNG frames.
COMMON_ENGINE_KEYS = {
    "type": str, "timestep": float, "seed": int, "settle": float, "lift_angle": float, "friction": float,
    "link_mass": float, "wheel_mass": float, "wheel_radius": float, "stall_torque": float,
    "frames_every": float, "frame_width": int, "frame_height": int,
}
#: [engine] keys of the planar run.
ENGINE_KEYS = {
    **COMMON_ENGINE_KEYS, "support_margin": float, "lift_hold": float,
    "frame_camera": str, "support_margin_predict": bool, "pitch_rate": float,
}
#: [mocap] keys of the simulated mocap (:func:`sensing_options`).
MOCAP_KEYS = {"rate": float, "noise": float, "angle_noise": float}
#: [engine] keys that go into :class:`RobotParams` unchanged (:func:`robot_params`).
PARAM_KEYS = ("timestep", "lift_angle", "friction", "link_mass", "wheel_mass", "wheel_radius", "stall_torque")
OBJECT_KEYS = {"radius": float, "mass": float, "height": float, "friction": float, "x": float, "y": float}


def _section(cfg, name: str) -> dict:
    text = cfg.section(name) if hasattr(cfg, "section") else ""
    return tomllib.loads(text) if text else {}


def _typed(section: str, table: dict, allowed: dict, strict: bool = True) -> dict:
    out = {}
    for key, value in table.items():
        if key not in allowed:
            if strict:
                raise ValueError(f"[{section}] {key}: unknown key; allowed keys: {', '.join(sorted(allowed))}")
            continue
        kind = allowed[key]
        if kind is float and isinstance(value, (int, float)) and not isinstance(value, bool):
            value = float(value)
        elif kind is int and isinstance(value, int) and not isinstance(value, bool):
            pass
        elif kind is str and isinstance(value, str):
            pass
        elif kind is bool and isinstance(value, bool):
            pass
        else:
            raise ValueError(f"[{section}] {key} = {value!r}: expected a {kind.__name__}")
        out[key] = value
    return out


def check_engine_type(engine: dict) -> None:
    """Refuses an ``[engine] type`` other than "mujoco" (the table from :func:`_typed`)."""
    if engine.get("type", "mujoco") != "mujoco":
        raise ValueError(f"[engine] type = {engine['type']!r}: this runner is the mujoco engine")


def robot_params(cfg, engine: dict, extra: tuple = (), **fixed) -> RobotParams:
    """RobotParams of a run: n, link length and joint limit of the config, the :data:`PARAM_KEYS` (and ``extra``
    keys) given in ``[engine]``, and the ``fixed`` fields."""
    return RobotParams(n=cfg.n, link_length=cfg.link_length, joint_limit=cfg.joint_limit, **fixed,
                       **{k: engine[k] for k in PARAM_KEYS + tuple(extra) if k in engine})


def sensing_options(engine: dict, mocap: dict) -> dict:
    """Bench keyword arguments from ``[engine] seed`` and ``[mocap]``: seed, mocap_rate, mocap_noise,
    mocap_angle_noise (defaults: 0, 120 Hz, 1 mm, 2 mrad)."""
    return {"seed": engine.get("seed", 0), "mocap_rate": mocap.get("rate", 120.0),
            "mocap_noise": mocap.get("noise", 0.001), "mocap_angle_noise": mocap.get("angle_noise", 0.002)}


def grounded_slip(step_max: np.ndarray, step_mean: np.ndarray, grounded: np.ndarray) -> tuple[float, float]:
    """(largest, mean) over the grounded wheels of one step's per-wheel slip statistics; 0 where none touched."""
    smax, smean = step_max[grounded], step_mean[grounded]
    return (float(np.nanmax(smax)) if np.isfinite(smax).any() else 0.0,
            float(np.nanmean(smean)) if np.isfinite(smean).any() else 0.0)


def body_loop(robot_or_model, head, phi) -> np.ndarray:
    """Polygon of the body seen from above: head tip, yaw joints, tail wheel (closed by the tail -> tip edge)."""
    pm = robot_or_model
    joints = np.asarray(pm.joint_positions(head, phi))
    tail = np.asarray(pm.wheel_poses(head, phi))[-1, :2]
    return np.vstack([np.asarray(head[:2])[None, :], joints, tail[None, :]])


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
    \raises ValueError if the circle cannot hold ``radius + clearance``.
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
        raise ValueError(f"object.radius = {radius} does not fit inside the initial body: need <= {room:.4f} m "
                         "for this [initial] phi (or give object.x, object.y)")
    return best


def run(cfg, log_path, progress: Optional[Callable[[int, int], None]] = None, every: int = 20,
        frames_dir: Optional[str] = None) -> int:
    """Runs the config's experiment on MuJoCo, writing ``log_path`` (flushed per row); returns the candidate count.

    Also writes ``mujoco.json`` next to the log (the bench's own numbers: slip, lift, object, wall time) and, with
    ``[engine] frames_every > 0``, PNG frames into ``frames/`` there (or ``frames_dir``).
    """
    from .. import _core

    engine = _typed("engine", _section(cfg, "engine"), ENGINE_KEYS)
    check_engine_type(engine)
    mocap = _typed("mocap", _section(cfg, "mocap"), MOCAP_KEYS, strict=False)
    obj_table = _typed("object", _section(cfg, "object"), OBJECT_KEYS)

    params = robot_params(cfg, engine)
    lift_hold = engine.get("lift_hold", 0.0)
    if not (math.isfinite(lift_hold) and 0.0 <= lift_hold <= 1.0):
        raise ValueError(f"[engine] lift_hold = {lift_hold!r} is out of range: need 0 <= lift_hold <= 1 s")
    python_loop = "support_margin" in engine or lift_hold > 0
    if python_loop:
        loop = MarginLoop(cfg, engine.get("support_margin"), params.wheel_track, params.link_mass,
                          params.wheel_mass, predict=engine.get("support_margin_predict", False))
    else:
        loop = _core.ControlLoop(cfg)
    head0, phi0 = loop.initial_state()
    head0, phi0 = np.asarray(head0, dtype=float), np.asarray(phi0, dtype=float)
    planar = loop.model
    obj = None
    if obj_table:
        if "x" in obj_table and "y" in obj_table:
            pass
        elif "x" in obj_table or "y" in obj_table:
            raise ValueError("[object] x and y go together: give both or neither")
        else:
            radius = obj_table.get("radius", ObjectParams.radius)
            obj_table["x"], obj_table["y"] = default_object_position(
                planar, head0, phi0, radius, params.link_half_width + 0.005)
        obj = ObjectParams(**obj_table)

    robot = MujocoRobot(params, obj=obj, **sensing_options(engine, mocap))
    robot.reset(head0, phi0, settle=engine.get("settle", 0.3))
    pitch_rate = engine.get("pitch_rate", 0.0)
    if not (math.isfinite(pitch_rate) and 0.0 <= pitch_rate <= 100.0):
        raise ValueError(f"[engine] pitch_rate = {pitch_rate!r} is out of range: need 0 <= pitch_rate <= 100 rad/s")
    robot.pitch_rate = pitch_rate

    extra = ["x_true", "y_true", "theta_true", "slip_mean", "lift_min", "ground_max", "support_margin",
             "x_com", "y_com", "contact_slip", "contact_slip_mean"]
    if obj is not None:
        extra += ["x_obj", "y_obj", "caged"]
    if python_loop:
        extra += ["candidates_ok", "held"]
        loop.check_against(robot.mocap_head(), robot.yaw_angles())
        log = CsvLog(log_path, cfg.n, extra)
    else:
        log = _core.LogWriter(str(log_path), cfg.n, extra)
    frames_every = engine.get("frames_every", 0.0)
    frame_dir = Path(frames_dir) if frames_dir else Path(log_path).parent / "frames"
    if frames_every > 0:
        frame_dir.mkdir(parents=True, exist_ok=True)
    size = (engine.get("frame_width", 640), engine.get("frame_height", 480))
    camera = engine.get("frame_camera", "follow")
    if camera not in ("follow", "fixed"):
        raise ValueError(f"[engine] frame_camera = {camera!r} is not allowed: need 'follow' or 'fixed'")
    view = {}
    if camera == "fixed":  # the box around both control points' targets at the start and the end, and the body
        pts = [np.asarray(loop.target.at(t)[0])[[0, 1, 3, 4]].reshape(2, 2) for t in (0.0, cfg.duration)]
        pts.append(body_loop(planar, head0, phi0))
        pts = np.vstack(pts)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        view = {"lookat": 0.5 * (lo + hi), "distance": max(0.8, 1.05 * float(np.max(hi - lo)) + 0.2),
                "elevation": -75.0}

    dt, steps = cfg.dt, cfg.steps
    slip_all, lift_all, caged_steps = [], [], 0
    obj_start = robot.object_pose() if obj is not None else None
    next_frame = 0.0
    hold_left, held_steps, prev_grounded = 0.0, 0, None
    try:
        for k in range(steps):
            head_m, phi_m = robot.mocap_head(), robot.yaw_angles()
            rec = loop.step(head_m, phi_m)
            true_head = robot.true_head()
            com = planar.centre_of_mass(true_head, robot.true_yaw_angles())
            if frames_every > 0 and k * dt >= next_frame - 1e-9:
                robot.render(str(frame_dir / f"frame_{k:05d}.png"), *size, **view)
                next_frame += frames_every
            grounded = np.asarray(rec.grounded, dtype=bool)
            robot.set_grounded(grounded)
            if lift_hold > 0 and prev_grounded is not None and (grounded != prev_grounded).any():
                hold_left = lift_hold  # lift before move: the pitch servos get lift_hold with the yaw joints still
            prev_grounded = grounded
            held = 0.0
            if hold_left > 1e-9:
                part = min(hold_left, dt)
                robot.set_yaw_velocity(np.zeros(cfg.n))
                robot.step(part)
                hold_left -= part
                held, held_steps = 1.0, held_steps + 1
                rec.u = np.zeros(cfg.n) if part >= dt - 1e-9 else rec.u  # the log's u is what was sent most
                if dt - part > 1e-9:
                    robot.set_yaw_velocity(np.asarray(rec.u, dtype=float))
                    robot.step(dt - part, keep_stats=True)
            else:
                robot.set_yaw_velocity(np.asarray(rec.u, dtype=float))
                robot.step(dt)
            slip, slip_mean = grounded_slip(robot.step_slip_max(), robot.step_slip(), grounded)
            cslip, cslip_mean = grounded_slip(robot.step_contact_slip_max(), robot.step_contact_slip(), grounded)
            h = robot.wheel_heights()
            lift_min = float(h[~grounded].min()) if (~grounded).any() else float("nan")
            ground_max = float(h[grounded].max())
            rec.slip = slip
            margin = support_margin(cfg.n, params.link_length, phi_m, grounded, params.wheel_track,
                                    params.link_mass, params.wheel_mass)
            row = [true_head[0], true_head[1], true_head[2], slip_mean, lift_min, ground_max, margin, com[0], com[1],
                   cslip, cslip_mean]
            if obj is not None:
                pose = robot.object_pose()
                caged = inside(body_loop(planar, robot.true_head(), robot.true_yaw_angles()), pose[:2])
                caged_steps += caged
                row += [pose[0], pose[1], 1.0 if caged else 0.0]
            if python_loop:
                row += [float(rec.candidates_ok), held]
            log.write(rec, row)
            slip_all.append(slip_mean)
            lift_all.append(lift_min)
            if progress and every > 0 and ((k + 1) % every == 0 or k + 1 == steps):
                progress(k + 1, steps)
    finally:
        log.close()

    report = {
        "engine": "mujoco",
        "timestep": params.timestep,
        "lift_height_target": params.lift_height,
        "slip_mean": float(np.mean(slip_all)) if slip_all else None,
        "lift_min": float(np.nanmin(lift_all)) if np.isfinite(lift_all).any() else None,
        "mocap": robot.mocap_settings(),
        "max_abs_phi_true": float(np.abs(robot.true_yaw_angles()).max()),
    }
    if python_loop:
        report["support_margin_filter"] = {
            "min_margin": engine.get("support_margin"), "predict": loop.predict, "selections": -(-steps // loop.steps_per_mode),
            "fallbacks": loop.fallbacks, "candidates_filtered_out_total": loop.filtered_out_total}
        report["lift_hold"] = {"seconds": lift_hold, "steps_held": held_steps}
    report["pitch_rate"] = pitch_rate
    if obj is not None:
        end = robot.object_pose()
        report["object"] = {"start": obj_start.tolist(), "end": end.tolist(),
                            "moved": float(np.hypot(*(end - obj_start)[:2])),
                            "caged_fraction": caged_steps / max(steps, 1),
                            "caged_at_end": bool(inside(body_loop(planar, robot.true_head(),
                                                                  robot.true_yaw_angles()), end[:2]))}
    (Path(log_path).parent / "mujoco.json").write_text(json.dumps(report, indent=2) + "\n")
    return len(loop.modes)
