"""MJCF generation for the wheeled snake robot (the physics bench of issue 5).

The model is generated from :class:`RobotParams`; there is no hand-written XML per robot.

Body tree (docs/conventions.md, 0-based)::

    link 0 (head, free joint) -- yaw 0 -- link 1 -- pitch 0 -- link 2 -- yaw 1 -- link 3 -- ... -- yaw n-1 -- link 2n-1

* Every link body has its origin at its *front* joint and extends ``link_length`` backwards (-x). The head link
  extends forwards from yaw joint 0 to the head tip (site ``head_tip``, the mocap point p_h).
* Link ``2i+1`` follows yaw joint ``i`` (hinge about the link's z axis) and carries wheel ``i`` at its rear end;
  link ``2i+2`` follows pitch joint ``i`` (hinge about the lateral y axis), so pitch joint ``i`` is coaxial with
  wheel ``i``. The tail wheel ``n-1`` sits at the rear end of link ``2n-1``. Site ``axle_i`` marks axle centre ``i``.
* A positive pitch angle raises the part of the robot behind the joint.
* Each wheel "i" is a *pair* of passive tyres (bodies ``wheel_i_l`` / ``wheel_i_r``) on hinges about the axle.
  Their floor contact is a sphere of the tyre radius (one clean contact point; a cylinder touches the floor with
  two scrubbing rim contacts); a thin cylinder is drawn for the eye and used against an object.

Contact filtering (contype / conaffinity bits): the floor touches tyres and the object; links touch only the
object (no self-collision: the controller keeps the joints apart through its joint limit).

Servos (XH430-like): every yaw joint is a velocity-mode servo, a PI velocity loop realised as an ``intvelocity``
actuator (integral term: stiffness ``yaw_ki`` towards the integrated command, damping ``yaw_kp``) plus a
feed-forward ``yaw_kp * u``; every pitch joint is a position servo. The stall torque is a joint-level actuator
force limit; the engine (:mod:`snakecpp.mujoco.engine`) narrows it with speed along the DC-motor line.

\\warning The numbers of the physical robot that the paper does not give (masses, tyre size, servo gains, rotor
inertia) are estimates; they are fields of :class:`RobotParams` and are documented in docs/mujoco.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Optional

from .. import _core

#: The config's defaults (the C++ schema holds them; the fields below that a config sets take theirs from it).
_PLANAR = _core.parse_config("")
#: Collision bits: floor <-> tyre spheres, floor <-> object, object <-> links and tyre cylinders.
_FLOOR = (1, 1)
_TYRE_SPHERE = (1, 0)
_LINK = (2, 0)
_OBJECT = (1, 2)
#: A link's box spans this fraction of l on either side of its middle (0.92 l long: the joints stay visible).
LINK_BOX_HALF_LENGTH = 0.46


@dataclass
class RobotParams:
    """Physical parameters of the robot; defaults follow the paper's robot (Section V) and the XH430-V350-R."""

    n: int = 9  #: number of wheel pairs (= yaw joints), 4 <= n <= 32
    link_length: float = 0.0685  #: l [m], paper Section V
    joint_limit: float = math.pi / 2  #: controller's yaw limit phi_lim [rad] (reported, not a hinge stop)
    yaw_hinge_limit: float = 2.6  #: mechanical yaw stop [rad] (frames collide at about 150 deg; estimate)
    pitch_hinge_limit: float = _PLANAR.engine.pitch_hinge_limit  #: mechanical pitch stop [rad]
    lift_angle: float = _PLANAR.engine.lift_angle  #: a of the +a, -2a, +a lift pattern [rad]; lift height 2 l sin a
    friction: float = _PLANAR.engine.friction  #: tyre friction (sideways; paper Section III, silicone tyres)
    link_mass: float = _PLANAR.robot.link_mass  #: mass of each of the 2n links [kg] (servo 82 g + frame; estimate)
    wheel_mass: float = _PLANAR.robot.wheel_mass  #: mass of each tyre [kg] (estimate)
    wheel_radius: float = _PLANAR.engine.wheel_radius  #: tyre radius [m] (estimate); axle height at rest
    wheel_track: float = _PLANAR.robot.wheel_track  #: lateral offset of each tyre from the axle centre [m]
    tyre_half_width: float = 0.006  #: half width of the drawn tyre [m]
    link_half_width: float = 0.0143  #: half width of a link (XH430 is 28.5 mm wide) [m]
    link_half_height: float = 0.017  #: half height of a link (XH430 is 34 mm tall) [m]
    wheel_damping: float = 1e-5  #: axle damping [N m s/rad]: rolling almost free
    #: axle dry friction [N m]: rolling resistance c_rr N r with c_rr = 0.01 (soft tyre), N = 1.1 N (2 kg on 18
    #: tyres), r = 25 mm. Without it a body whose axles meet in one point (a U) coasts freely about that point.
    wheel_frictionloss: float = 3e-4
    stall_torque: float = _PLANAR.engine.stall_torque  #: servo stall torque [N m]
    no_load_speed: float = 31.0 * 2.0 * math.pi / 60.0  #: servo no-load speed [rad/s] (31 rpm)
    armature: float = 0.01  #: reflected rotor inertia of a servo [kg m^2] (estimate)
    yaw_kp: float = 1.0  #: velocity-loop proportional gain [N m s/rad]
    yaw_ki: float = 20.0  #: velocity-loop integral gain [N m/rad]
    pitch_kp: float = _PLANAR.engine.pitch_kp  #: pitch position gain [N m/rad] (a raised Position P Gain; see docs/mujoco.md)
    pitch_kv: float = _PLANAR.engine.pitch_kv  #: pitch damping gain [N m s/rad]
    pitch_ki: float = 10.0  #: integral rate of the pitch servo [1/s] (Position I Gain on): no sag under load
    pitch_i_limit: float = 0.05  #: clamp of the integral correction [rad]
    floor_friction: float = 0.3  #: floor friction seen by the object (tyres override it) [-]
    timestep: float = _PLANAR.engine.timestep  #: physics step [s]
    contact_timeconst: float = 0.004  #: tyre-floor contact stiffness as MuJoCo solref time constant [s] (>= 2 steps)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raises ValueError naming the field and its allowed range."""
        if not isinstance(self.n, int) or not 4 <= self.n <= 32:
            raise ValueError(f"robot.n = {self.n!r} is out of range: need an integer 4 <= n <= 32")
        positive = [f.name for f in fields(self) if f.name not in ("n", "wheel_damping", "wheel_frictionloss")]
        for name in positive:
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"robot.{name} = {value!r} is out of range: need a finite value > 0")
        for name in ("wheel_damping", "wheel_frictionloss"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not 0 <= value < 1:
                raise ValueError(f"robot.{name} = {value!r} is out of range: need 0 <= value < 1")
        if self.lift_angle >= self.pitch_hinge_limit / 2:
            raise ValueError(f"robot.lift_angle = {self.lift_angle!r} is out of range: need < pitch_hinge_limit / 2")
        if self.friction > 5:
            raise ValueError(f"robot.friction = {self.friction!r} is out of range: need 0 < friction <= 5")
        if self.timestep > 0.01:
            raise ValueError(f"robot.timestep = {self.timestep!r} is out of range: need 0 < timestep <= 0.01")
        if self.contact_timeconst < 2 * self.timestep:
            raise ValueError(f"robot.contact_timeconst = {self.contact_timeconst!r} is out of range: need >= 2 timestep")
        if self.wheel_track <= self.link_half_width:
            raise ValueError(f"robot.wheel_track = {self.wheel_track!r} is out of range: need > link_half_width")

    @property
    def lift_height(self) -> float:
        """Target clearance of a lifted axle [m]: 2 l sin a, what +a, -2a, +a gives with straight links."""
        return 2.0 * self.link_length * math.sin(self.lift_angle)


@dataclass
class ObjectParams:
    """An upright cylinder on the floor (the caged object of Section VI-A)."""

    radius: float = _PLANAR.object.radius  #: [m]
    mass: float = _PLANAR.object.mass  #: [kg]
    height: float = _PLANAR.object.height  #: [m]
    x: float = 0.0  #: initial centre [m]
    y: float = 0.0  #: initial centre [m]
    friction: float = _PLANAR.object.friction  #: object-floor and object-robot friction [-]

    def __post_init__(self) -> None:
        for name in ("radius", "mass", "height", "friction"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"object.{name} = {value!r} is out of range: need a finite value > 0")
        for name in ("x", "y"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"object.{name} = {value!r} is out of range: need a finite value")


def _f(x: float) -> str:
    return f"{x:.9g}"


def _v(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _link_geoms(p: RobotParams, k: int, forward: bool) -> str:
    """Box of link k, spanning [0, l] ahead (head) or [-l, 0] behind its origin."""
    l = p.link_length
    cx = l / 2 if forward else -l / 2
    rgba = "0.15 0.15 0.17 1" if k % 2 else "0.35 0.35 0.4 1"
    if k == 0:
        rgba = "0.75 0.2 0.15 1"
    return (
        f'<geom name="link_{k}" type="box" pos="{_v(cx, 0, 0)}" size="{_v(LINK_BOX_HALF_LENGTH * l, p.link_half_width, p.link_half_height)}" '
        f'mass="{_f(p.link_mass)}" contype="{_LINK[0]}" conaffinity="{_LINK[1]}" friction="0.3" rgba="{rgba}"/>'
    )


def _wheel_pair(p: RobotParams, i: int) -> str:
    """Two tyres on axle i, at the rear end (-l, 0, 0) of link 2i+1."""
    l, r = p.link_length, p.wheel_radius
    out = [f'<site name="axle_{i}" pos="{_v(-l, 0, 0)}" size="0.004" rgba="0.9 0.8 0.1 1"/>']
    for side, sgn in (("l", 1.0), ("r", -1.0)):
        out.append(
            f'<body name="wheel_{i}_{side}" pos="{_v(-l, sgn * p.wheel_track, 0)}">'
            f'<joint name="axle_{i}_{side}" type="hinge" axis="0 1 0" damping="{_f(p.wheel_damping)}" '
            f'frictionloss="{_f(p.wheel_frictionloss)}"/>'
            f'<geom name="tyre_{i}_{side}" type="sphere" size="{_f(r)}" mass="{_f(p.wheel_mass)}" priority="1" '
            f'friction="{_f(p.friction)} 0.005 0.0001" condim="3" solref="{_f(p.contact_timeconst)} 1" contype="{_TYRE_SPHERE[0]}" '
            f'conaffinity="{_TYRE_SPHERE[1]}" group="3" rgba="0.2 0.6 0.9 0.3"/>'
            f'<geom name="tyre_vis_{i}_{side}" type="cylinder" size="{_v(r, p.tyre_half_width)}" quat="0.70710678 0.70710678 0 0" '
            f'mass="0" contype="{_LINK[0]}" conaffinity="{_LINK[1]}" friction="0.77" rgba="0.85 0.55 0.1 1"/>'
            f"</body>"
        )
    return "".join(out)


def build_mjcf(params: RobotParams, obj: Optional[ObjectParams] = None) -> str:
    """The MJCF text of a robot with ``params`` (and an optional object); joint names ``yaw_i``, ``pitch_i``."""
    p = params
    p.validate()
    n, l = p.n, p.link_length
    lim, w0, ts = p.yaw_hinge_limit, p.no_load_speed, p.stall_torque
    parts = []
    # Head link: origin at yaw joint 0, free joint, tip site at (l, 0, 0).
    parts.append(f'<body name="link_0" pos="{_v(-l, 0, p.wheel_radius)}"><freejoint name="root"/>')
    parts.append(_link_geoms(p, 0, forward=True))
    parts.append(f'<site name="head_tip" pos="{_v(l, 0, 0)}" size="0.005" rgba="1 0 0 1"/>')
    parts.append('<camera name="head_cam" pos="0.05 0 0.06" xyaxes="0 -1 0 0.5 0 1"/>')
    depth = 1
    for i in range(n):
        # Yaw joint i at the origin of link 2i+1 (the previous link's rear end, or the head link's origin).
        pos = (0, 0, 0) if i == 0 else (-l, 0, 0)
        k = 2 * i + 1
        parts.append(
            f'<body name="link_{k}" pos="{_v(*pos)}">'
            f'<joint name="yaw_{i}" type="hinge" axis="0 0 1" range="{_v(-lim, lim)}" armature="{_f(p.armature)}" '
            f'actuatorfrclimited="true" actuatorfrcrange="{_v(-ts, ts)}"/>'
        )
        parts.append(_link_geoms(p, k, forward=False))
        parts.append(_wheel_pair(p, i))
        depth += 1
        if i < n - 1:
            k = 2 * i + 2
            parts.append(
                f'<body name="link_{k}" pos="{_v(-l, 0, 0)}">'
                f'<joint name="pitch_{i}" type="hinge" axis="0 1 0" range="{_v(-p.pitch_hinge_limit, p.pitch_hinge_limit)}" '
                f'armature="{_f(p.armature)}" actuatorfrclimited="true" actuatorfrcrange="{_v(-ts, ts)}"/>'
            )
            parts.append(_link_geoms(p, k, forward=False))
            depth += 1
    parts.append("</body>" * depth)
    robot = "".join(parts)

    obj_xml = ""
    if obj is not None:
        obj_xml = (
            f'<body name="object" pos="{_v(obj.x, obj.y, obj.height / 2)}"><freejoint name="object_root"/>'
            f'<geom name="object" type="cylinder" size="{_v(obj.radius, obj.height / 2)}" mass="{_f(obj.mass)}" '
            f'friction="{_f(obj.friction)} 0.005 0.0001" condim="3" contype="{_OBJECT[0]}" conaffinity="{_OBJECT[1]}" '
            f'rgba="0.2 0.7 0.3 1"/></body>'
        )

    actuators = []
    for i in range(n):  # 0..n-1: integral part of the velocity loop; the activation is the integrated command.
        actuators.append(
            f'<intvelocity name="yaw_{i}" joint="yaw_{i}" kp="{_f(p.yaw_ki)}" kv="{_f(p.yaw_kp)}" '
            f'actrange="{_v(-lim, lim)}" ctrlrange="{_v(-w0, w0)}"/>'
        )
    for i in range(n):  # n..2n-1: proportional feed-forward yaw_kp * u (the -yaw_kp * qdot half sits in kv above).
        actuators.append(
            f'<general name="yaw_ff_{i}" joint="yaw_{i}" gainprm="{_f(p.yaw_kp)}" ctrlrange="{_v(-w0, w0)}"/>'
        )
    for i in range(n - 1):  # 2n..3n-2: pitch position servos.
        actuators.append(
            f'<position name="pitch_{i}" joint="pitch_{i}" kp="{_f(p.pitch_kp)}" kv="{_f(p.pitch_kv)}" '
            f'ctrlrange="{_v(-p.pitch_hinge_limit, p.pitch_hinge_limit)}"/>'
        )

    return f"""<mujoco model="snakecpp_n{n}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{_f(p.timestep)}" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <visual><global offwidth="1280" offheight="960"/><quality shadowsize="2048"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.72 0.72 0.7" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="100 100" reflectance="0" specular="0.05"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="10 10 0.1" material="grid" friction="{_f(p.floor_friction)} 0.005 0.0001"
          contype="{_FLOOR[0]}" conaffinity="{_FLOOR[1]}" priority="0"/>
    {robot}
    {obj_xml}
  </worldbody>
  <actuator>
    {"".join(actuators)}
  </actuator>
</mujoco>
"""
