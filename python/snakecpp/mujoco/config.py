"""The MuJoCo bench's parameters from a parsed config: what [robot], [engine], [object] and [mocap] say.

The C++ schema reads and checks every key (docs/configuration.md); this module only maps the checked values onto
the bench's dataclasses, with the perturbations of a campaign applied: ``[engine] friction_scale`` and
``mass_scale`` scale the tyre friction and every mass, ``link_length_error`` makes the robot's true link length
differ from the controller's.
"""
from __future__ import annotations

from .model import RobotParams


def robot_params(cfg, **fixed) -> RobotParams:
    """The physical robot of `cfg`: [robot] n, l (+ [engine] link_length_error), masses (x mass_scale), the tyre
    track, and the [engine] physics keys (friction x friction_scale); ``fixed`` fields on top."""
    e, r = cfg.engine, cfg.robot
    return RobotParams(
        n=cfg.n, link_length=cfg.link_length + e.link_length_error, joint_limit=cfg.joint_limit,
        link_mass=r.link_mass * e.mass_scale, wheel_mass=r.wheel_mass * e.mass_scale, wheel_track=r.wheel_track,
        friction=e.friction * e.friction_scale, timestep=e.timestep, lift_angle=e.lift_angle,
        wheel_radius=e.wheel_radius, stall_torque=e.stall_torque, pitch_hinge_limit=e.pitch_hinge_limit,
        pitch_kp=e.pitch_kp, pitch_kv=e.pitch_kv, **fixed)


def sensing_options(cfg) -> dict:
    """The simulated motion capture of [mocap]: seed, rate, noise (the MuJoCo defaults where absent), latency."""
    m = cfg.mocap
    return {"seed": m.seed, "mocap_rate": m.rate, "mocap_noise": m.position_noise("mujoco"),
            "mocap_angle_noise": m.angle_noise("mujoco"), "mocap_latency": m.latency}
