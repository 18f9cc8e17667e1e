"""
snakecpp C++ core: planar and 3D models, modes, controller, loop, engines, config, Dynamixel, calibration
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
from . import spatial
from . import dynamixel
from . import calib
from . import firmware
from . import natnet
__all__: list[str] = ['Config', 'ConfigKey', 'ControlInput', 'ControlLoop', 'ControlSection', 'ControllerGains', 'Engine', 'EngineSection', 'KinematicEngine', 'KinematicSimulator', 'MAX_WHEELS', 'MocapSection', 'ModesSection', 'ObjectSection', 'PlanarModel', 'PredictiveModeSelector', 'RobotSection', 'SetDown', 'SpatialSection', 'StepRecord', 'Target', 'TargetSection', 'TwoPointController', 'calib', 'candidate_modes', 'config_schema', 'dynamixel', 'firmware', 'hull_margin', 'lift_shape', 'load_config', 'log_columns', 'natnet', 'parse_config', 'rest_clearance', 'run_experiment', 'spatial', 'support_margin', 'tyre_height_matrix', 'wrap_angles']
class PlanarModel:
    """
    Planar kinematic model (Section III): n wheels, 2n links of length l.
    """
    def __init__(self, n: typing.SupportsInt | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        The model of n wheels (4 <= n <= MAX_WHEELS) and 2n links of length link_length l [m] (> 0, finite); raises ValueError otherwise.
        """
    def body_lines(self, heads: numpy.typing.ArrayLike, phis: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        The body's centre line at every row: (K, n + 2, 2), head tip, yaw joints 0..n-1, tail wheel, from heads (K, 3) and phis (K, n) (a whole log at once).
        """
    def centre_of_mass(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        Centre of mass of the 2n links (uniform, equal mass).
        """
    def head_constraints(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]]:
        """
        (A, B) of eq. (2): A p_h_dot = B phi_dot, shapes (n, 3) and (n, n).
        """
    def joint_positions(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        (n, 2) positions of the yaw joints.
        """
    def point_jacobians(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike, wheel: typing.SupportsInt | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]]:
        """
        (J1, J2) of eq. (6), shapes (3, 3) and (3, n).
        """
    def point_pose(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike, wheel: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        [x, y, theta] of wheel `wheel` (the point p_k).
        """
    def two_point_matrices(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike, wheel: typing.SupportsInt | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]]:
        """
        (At, Bt) of eq. (8) for a mode (grounded: bool (n,), true = grounded).
        """
    def wheel_poses(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (n, 3) array of [x, y, theta] of every wheel axle, head to tail.
        """
    @property
    def link_length(self) -> float:
        """
        link length l [m]
        """
    @property
    def n(self) -> int:
        """
        number of wheels n
        """
class ConfigKey:
    """
    One key of the config schema.
    """
    def __repr__(self) -> str:
        ...
    @property
    def allowed(self) -> str:
        """
        the allowed values as text
        """
    @property
    def default(self) -> str:
        """
        the default as text ('' = none: required or absent)
        """
    @property
    def doc(self) -> str:
        """
        what it means, with its unit
        """
    @property
    def key(self) -> str:
        """
        the key, e.g. 'kv'
        """
    @property
    def models(self) -> str:
        """
        'planar', 'spatial', or '' for both
        """
    @property
    def section(self) -> str:
        """
        the table, e.g. 'control'
        """
    @property
    def type(self) -> str:
        """
        'number', 'integer', 'bool', 'string', 'numbers[6]', 'rows[6]', ...
        """
class ControllerGains:
    """
    The planar controller's constants (control/settings.hpp).
    """
    def __init__(self) -> None:
        """
        The defaults: the paper's gains (Section V), as a config without [control] gives.
        """
    @property
    def Kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [control] Kp: diagonal of K_p [1/s]: one number, or 6 values (3D: 12)
        """
    @property
    def c_phi(self) -> float:
        """
        [control] c_phi: c_phi of eq. (13) [rad]
        """
    @property
    def catch_up(self) -> float:
        """
        scale: catch-up gain of the reference time [1/s]
        """
    @property
    def constraint(self) -> str:
        """
        eq. (20) past u_lim: 'stop' (the paper) or 'scale'
        """
    @property
    def joint_limit(self) -> float:
        """
        [robot] joint_limit: phi_lim, the yaw joint limit reported against and used by redundancy = "clamped" [rad]
        """
    @property
    def km(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [control] km: k_{m,1..2} of eq. (17)
        """
    @property
    def ku(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [control] ku: k_{u,1..3} of eq. (12): joint limits, singular configuration I, II
        """
    @property
    def kv(self) -> float:
        """
        [control] kv: k_v, the gain of the redundant input
        """
    @property
    def limit_gain(self) -> float:
        """
        [control] limit_gain: clamped: approach rate to the limit [1/s], limit_gain dt <= 1
        """
    @property
    def limit_margin(self) -> float:
        """
        [control] limit_margin: clamped: the joints stay within joint_limit - limit_margin [rad]
        """
    @property
    def max_rate(self) -> float:
        """
        scale: the fastest rate of the reference time
        """
    @property
    def redundancy(self) -> str:
        """
        [control] redundancy: eq. (9) as written, or with hard joint limits (planar)
        """
    @property
    def scale_redundant(self) -> bool:
        """
        [control] scale_redundant: scale the redundant input into the headroom under u_lim (planar)
        """
    @property
    def u_lim(self) -> float:
        """
        [control] u_lim: u_lim of eq. (20) [rad/s]; 0 = off
        """
class RobotSection:
    """
    [robot] of a Config, read-only: the chain's size, joint limit and masses (docs/configuration.md).
    """
    @property
    def joint_limit(self) -> float:
        """
        [robot] joint_limit: phi_lim, the yaw joint limit reported against and used by redundancy = "clamped" [rad]
        """
    @property
    def link_length(self) -> float:
        """
        [robot] link_length: l, the link length [m]
        """
    @property
    def link_mass(self) -> float:
        """
        [robot] link_mass: mass of each link [kg] (support margin, MuJoCo)
        """
    @property
    def n(self) -> int:
        """
        [robot] n: wheels = yaw joints; 2n links, 2n - 1 joints
        """
    @property
    def wheel_mass(self) -> float:
        """
        [robot] wheel_mass: mass of each tyre [kg] (support margin, MuJoCo)
        """
    @property
    def wheel_track(self) -> float:
        """
        [robot] wheel_track: lateral offset of each tyre from its axle centre, beyond the link's half width [m] (support margin, MuJoCo)
        """
class ControlSection:
    """
    [control] of a Config, read-only: the second control point, the timing (dt, t_sigma), the mode selection and the gains (docs/configuration.md).
    """
    @property
    def dt(self) -> float:
        """
        [control] dt: control period [s]
        """
    @property
    def duration(self) -> float:
        """
        [control] duration: experiment length [s]
        """
    @property
    def gains(self) -> ControllerGains:
        """
        the planar controller's constants (a ControllerGains)
        """
    @property
    def horizon(self) -> float:
        """
        [control] horizon: t_p - t_k of eq. (19) [s]; 0 = the paper's t_p = t_k
        """
    @property
    def reselect_on_stop(self) -> bool:
        """
        [control] reselect_on_stop: a step stopped (or, with constraint = "scale", scaled) by eq. (20) selects again at once among the modes it does not bind for (ours; the paper waits for the next t_sigma)
        """
    @property
    def selection(self) -> str:
        """
        'in_cycle' or 'thread': where the mode selection runs (control/loop.hpp)
        """
    @property
    def spatial_gains(self) -> spatial.SpatialGains:
        """
        the 3D controller's constants (a [spatial] config)
        """
    @property
    def t_sigma(self) -> float:
        """
        [control] t_sigma: mode switching period [s], >= dt
        """
    @property
    def wheel(self) -> int:
        """
        [control] wheel: second control point, 0-based wheel index; -1 = the tail wheel
        """
class TargetSection:
    """
    [target] of a Config, read-only: the target w_d(t), a segment of eq. (21) or waypoints (docs/configuration.md).
    """
    @property
    def distance(self) -> float:
        """
        [target] distance: handcart: the push straight ahead in x [m]
        """
    @property
    def grip_time(self) -> float:
        """
        [target] grip_time: handcart: time to reach the handle pose [s]
        """
    @property
    def handle_height(self) -> float:
        """
        [target] handle_height: handcart: handle height above the axle plane [m]
        """
    @property
    def points(self) -> list[list[float]]:
        """
        [target] points: waypoints: one w per time (6 values; 3D: 12)
        """
    @property
    def relative(self) -> bool:
        """
        [target] relative: w_e / points are offsets from the initial w_0
        """
    @property
    def t_end(self) -> float:
        """
        [target] t_end: linear: the end time of eq. (21); handcart: end of the push [s]
        """
    @property
    def times(self) -> list[float]:
        """
        [target] times: waypoints: strictly increasing times [s]
        """
    @property
    def type(self) -> str:
        """
        [target] type: eq. (21) (planar), piecewise linear through waypoints, or the handcart push (3D)
        """
    @property
    def w_e(self) -> list[float]:
        """
        [target] w_e: linear: the terminal w of eq. (21)
        """
class SpatialSection:
    """
    [spatial] of a Config, read-only: the 3D model's raised joints and initial pitch (its presence makes a config 3D; docs/configuration.md).
    """
    @property
    def middle(self) -> list[float]:
        """
        [spatial] middle: initial (x, y, yaw) of the grounded middle's first wheel on the floor [m, m, rad]
        """
    @property
    def n_h(self) -> int:
        """
        [spatial] n_h: pitch joints raising the head
        """
    @property
    def n_t(self) -> int:
        """
        [spatial] n_t: pitch joints raising the tail
        """
    @property
    def pitch(self) -> list[float]:
        """
        [spatial] pitch: initial angles of the raised pitch joints, head then tail [rad] (required)
        """
class EngineSection:
    """
    [engine]: the engine and what the MuJoCo bench adds to the model.
    """
    def __init__(self) -> None:
        """
        The defaults, as a config without [engine] gives (the kinematic engine).
        """
    @property
    def frame_camera(self) -> str:
        """
        [engine] frame_camera: MuJoCo planar: aimed at the centre of mass, or one view of the whole target path
        """
    @property
    def frame_height(self) -> int:
        """
        [engine] frame_height: MuJoCo: frame height [px]
        """
    @property
    def frame_width(self) -> int:
        """
        [engine] frame_width: MuJoCo: frame width [px]
        """
    @property
    def frames_every(self) -> float:
        """
        [engine] frames_every: MuJoCo: a PNG frame every this many seconds into DIR/frames [s]; 0 = none
        """
    @property
    def friction(self) -> float:
        """
        [engine] friction: MuJoCo: tyre friction
        """
    @property
    def friction_scale(self) -> float:
        """
        [engine] friction_scale: MuJoCo: tyre friction times this (the kinematic engine refuses it)
        """
    @property
    def lift_angle(self) -> float:
        """
        [engine] lift_angle: MuJoCo: a of the +a, -2a, +a lift pattern [rad]
        """
    @property
    def lift_hold(self) -> float:
        """
        [engine] lift_hold: MuJoCo planar: after a mode switch, u = 0 for this long while the wheels lift [s]
        """
    @property
    def link_length_error(self) -> float:
        """
        [engine] link_length_error: the robot's true l minus the controller's [m]
        """
    @property
    def mass_scale(self) -> float:
        """
        [engine] mass_scale: MuJoCo: every link and tyre mass times this (the kinematic engine refuses it)
        """
    @property
    def pitch_hinge_limit(self) -> float:
        """
        [engine] pitch_hinge_limit: MuJoCo: mechanical pitch stop [rad]
        """
    @property
    def pitch_kp(self) -> float:
        """
        [engine] pitch_kp: MuJoCo: pitch position gain [N m/rad]
        """
    @property
    def pitch_kv(self) -> float:
        """
        [engine] pitch_kv: MuJoCo: pitch damping [N m s/rad]
        """
    @property
    def pitch_rate(self) -> float:
        """
        [engine] pitch_rate: MuJoCo planar: speed of the pitch set-points towards a new mode's shape [rad/s]; 0 = at once
        """
    @property
    def settle(self) -> float:
        """
        [engine] settle: MuJoCo: settling on the wheels before t = 0 [s]
        """
    @property
    def stall_torque(self) -> float:
        """
        [engine] stall_torque: MuJoCo: servo stall torque [N m]
        """
    @property
    def tail_feedback(self) -> str:
        """
        [engine] tail_feedback: MuJoCo 3D: the controller's tail error against the mocap tail or the model's
        """
    @property
    def timestep(self) -> float:
        """
        [engine] timestep: MuJoCo: physics step [s] (at most half the tyre contact's 4 ms time constant)
        """
    @property
    def type(self) -> str:
        """
        [engine] type: the engine that runs this config (--engine overrides it)
        """
    @property
    def wheel_radius(self) -> float:
        """
        [engine] wheel_radius: MuJoCo: tyre radius [m]
        """
class ModesSection:
    """
    [modes] of a Config, read-only: the support condition and the set-down at a switch (the candidates' rules go to the loop; docs/configuration.md).
    """
    @property
    def min_support_margin(self) -> float:
        """
        [modes] min_support_margin: leave out candidates whose centre of mass is closer than this to the edge of their grounded tyres (planar) [m]
        """
    @property
    def set_down(self) -> float:
        """
        [modes] set_down: at a mode switch the wheels grounded in the old or the new mode stay down this long before the new mode's lifted wheels rise (snake-controller, MuJoCo; the kinematic engine lifts at once) [s]
        """
    @property
    def support_margin_predict(self) -> bool:
        """
        [modes] support_margin_predict: the support margin must also hold along the predicted hold (t_sigma)
        """
class ObjectSection:
    """
    [object]: the caged cylinder (planar) or the cart (3D) of the MuJoCo bench.
    """
    def __init__(self) -> None:
        """
        The defaults, as a config without [object] gives (present = False).
        """
    @property
    def clearance(self) -> float:
        """
        [object] clearance: MuJoCo 3D: gap between the pipe and the fork walls [m]
        """
    @property
    def friction(self) -> float:
        """
        [object] friction: MuJoCo: cylinder-floor and cylinder-robot friction (3D: pipe-fork)
        """
    @property
    def gap(self) -> float:
        """
        [object] gap: MuJoCo, place = "body": clearance between the cylinder and the nearest tyre or link at t = 0 [m]
        """
    @property
    def handle_radius(self) -> float:
        """
        [object] handle_radius: MuJoCo 3D: radius of the handle pipe [m]
        """
    @property
    def height(self) -> float:
        """
        [object] height: MuJoCo: the cylinder's height [m]
        """
    @property
    def length(self) -> float:
        """
        [object] length: MuJoCo 3D: platform length along the travel [m]
        """
    @property
    def mass(self) -> float:
        """
        [object] mass: MuJoCo: the cylinder's mass [kg] (3D: the cart's)
        """
    @property
    def place(self) -> str:
        """
        [object] place: MuJoCo: where the cylinder starts: at x, y ("world"), or moved from there (from the default inside the body without x, y) straight to `gap` from the nearest tyre or link of the body as it stands at t = 0 ("body")
        """
    @property
    def present(self) -> bool:
        """
        the config has an [object] table
        """
    @property
    def radius(self) -> float:
        """
        [object] radius: MuJoCo: the caged cylinder's radius [m]
        """
    @property
    def tail_reach(self) -> float:
        """
        [object] tail_reach: MuJoCo 3D: the tail fork's arm beyond its axle [m]
        """
    @property
    def wheel_frictionloss(self) -> float:
        """
        [object] wheel_frictionloss: MuJoCo 3D: axle dry friction of a cart wheel [N m]
        """
    @property
    def wheel_radius(self) -> float:
        """
        [object] wheel_radius: MuJoCo 3D: cart wheel and caster radius [m]
        """
    @property
    def x(self) -> float:
        """
        [object] x: MuJoCo: the cylinder's centre [m]
        """
    @property
    def y(self) -> float:
        """
        [object] y: MuJoCo: the cylinder's centre [m]
        """
class MocapSection:
    """
    [mocap] of a Config, read-only: where the head pose comes from, and the simulated capture's noise, latency and rate (docs/configuration.md).
    """
    def angle_noise(self, engine: str) -> float:
        """
        noise_yaw, or the engine's default where it is absent [rad]
        """
    def position_noise(self, engine: str) -> float:
        """
        noise_position, or the engine's default where it is absent [m]
        """
    @property
    def latency(self) -> float:
        """
        [mocap] latency: engines: the pose the controller gets is this old [s] (kinematic engine: <= [control] dt)
        """
    @property
    def rate(self) -> float:
        """
        [mocap] rate: MuJoCo: samples per second of the motion capture [Hz]
        """
    @property
    def seed(self) -> int:
        """
        [mocap] seed: the simulated motion capture's noise seed
        """
    @property
    def source(self) -> str:
        """
        [mocap] source: snake-controller: the head pose source
        """
class Config:
    """
    A parsed, checked configuration (docs/configuration.md lists every key).
    """
    @staticmethod
    def from_dict(tables: dict) -> Config:
        """
        A Config from a dict shaped like the TOML file ({"control": {"kv": 0.5}, "target": {...}}): the same schema, defaults and errors as a file. `include` is not available here.
        """
    def to_toml(self) -> str:
        """
        The merged document (includes and overrides applied) as TOML: the run reproduces from it alone.
        """
    def with_overrides(self, overrides: typing.Any) -> Config:
        """
        A new Config: this one's document with dotted-key overrides applied ({"control.kv": 0.5} or ["control.kv=0.5"], as `snakecpp simulate --set`), checked again; ValueError names a bad key. This Config is left as it is.
        """
    @property
    def control(self) -> ControlSection:
        """
        [control] (a ControlSection)
        """
    @property
    def dt(self) -> float:
        """
        [control] dt [s]
        """
    @property
    def duration(self) -> float:
        """
        experiment length [s]
        """
    @property
    def engine(self) -> EngineSection:
        """
        [engine] (a EngineSection)
        """
    @property
    def initial_head(self) -> list[float]:
        """
        [initial] head
        """
    @property
    def initial_phi(self) -> list[float]:
        """
        [initial] phi [rad]
        """
    @property
    def is_spatial(self) -> bool:
        """
        a config of the 3D model (it has [spatial])
        """
    @property
    def joint_limit(self) -> float:
        """
        [robot] joint_limit [rad]
        """
    @property
    def link_length(self) -> float:
        """
        [robot] link_length [m]
        """
    @property
    def mocap(self) -> MocapSection:
        """
        [mocap] (a MocapSection)
        """
    @property
    def modes(self) -> ModesSection:
        """
        [modes] (a ModesSection)
        """
    @property
    def n(self) -> int:
        """
        [robot] n
        """
    @property
    def object(self) -> ObjectSection:
        """
        [object] (a ObjectSection)
        """
    @property
    def robot(self) -> RobotSection:
        """
        [robot] (a RobotSection)
        """
    @property
    def source(self) -> str:
        """
        the file it came from
        """
    @property
    def spatial(self) -> typing.Any:
        """
        [spatial], or None for a planar config
        """
    @property
    def steps(self) -> int:
        """
        control steps of the experiment
        """
    @property
    def substeps(self) -> int:
        """
        [sim] substeps
        """
    @property
    def t_sigma(self) -> float:
        """
        [control] t_sigma [s]
        """
    @property
    def target(self) -> TargetSection:
        """
        [target] (a TargetSection)
        """
    @property
    def wheel(self) -> int:
        """
        the second control point's wheel, resolved (-1 -> n - 1)
        """
class ControlInput:
    """
    One evaluation of the controller: eq. (9) with the input constraint (20).
    """
    def __repr__(self) -> str:
        ...
    @property
    def V_m(self) -> float:
        """
        mode cost of eq. (17) of the mode
        """
    @property
    def V_u(self) -> float:
        """
        subtask cost of eq. (12)
        """
    @property
    def active_limits(self) -> int:
        """
        redundancy = clamped: joint bounds active in the QP
        """
    @property
    def error(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        w_d - w, angles wrapped (6 planar, 12 in 3D)
        """
    @property
    def s_min_A(self) -> float:
        """
        smallest singular value of At (NaN unless k_m1 > 0, planar)
        """
    @property
    def s_min_B(self) -> float:
        """
        smallest singular value of Bt
        """
    @property
    def scale(self) -> float:
        """
        u = scale * u_raw: 1, < 1 when scaled to u_lim, 0 when stopped
        """
    @property
    def status(self) -> str:
        """
        ok, input_limit, singular, non_finite, limited or scaled
        """
    @property
    def stopped(self) -> bool:
        """
        u was zeroed (by eq. 20, singularity or a non-finite value)
        """
    @property
    def u(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        joint input to send [rad/s]: zero when stopped, never NaN
        """
    @property
    def u_raw(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        eq. (9) before the input constraint [rad/s]
        """
class TwoPointController:
    """
    The controller of eq. (9) with the redundant input (12)-(16) and the input constraint (20), for the second control point at wheel `wheel` (0-based). Gains (defaults: the paper's, Section V): Kp = diagonal of K_p [1/s], one number or 6; kv = k_v; ku = k_{u,1..3} of eq. (12); km = k_{m,1..2} of eq. (17); c_phi of eq. (13) [rad]; u_lim of eq. (20) [rad/s], 0 = off; redundancy = "gradient" (eq. 9) or "clamped" (hard joint limits, with joint_limit [rad], limit_margin [rad], limit_gain [1/s]); scale_redundant: scale the redundant input into the headroom under u_lim.
    """
    def __init__(self, model: PlanarModel, wheel: typing.SupportsInt | typing.SupportsIndex, Kp: numpy.typing.ArrayLike = 4.0, kv: typing.SupportsFloat | typing.SupportsIndex = 2.0, ku: numpy.typing.ArrayLike = ..., km: numpy.typing.ArrayLike = ..., c_phi: typing.SupportsFloat | typing.SupportsIndex = 0.7853981633974483, u_lim: typing.SupportsFloat | typing.SupportsIndex = 4.0, redundancy: str = 'gradient', scale_redundant: bool = False, joint_limit: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966, limit_margin: typing.SupportsFloat | typing.SupportsIndex = 0.05, limit_gain: typing.SupportsFloat | typing.SupportsIndex = 5.0) -> None:
        """
        The controller of `model` (a PlanarModel) with the second control point p_k at wheel `wheel`, 0 <= wheel <= n - 1. Gains (defaults: the paper's, Section V): Kp = diagonal of K_p [1/s], one number or 6; kv = k_v; ku = k_{u,1..3} of eq. (12); km = k_{m,1..2} of eq. (17); c_phi of eq. (13) [rad]; u_lim of eq. (20) [rad/s], 0 = off; redundancy = "gradient" (eq. 9) or "clamped" (hard joint limits, with joint_limit [rad], limit_margin [rad], limit_gain [1/s]); scale_redundant: scale the redundant input into the headroom under u_lim. Raises ValueError for a wheel or a gain out of range.
        """
    def input(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike, w_d: numpy.typing.ArrayLike, w_d_dot: numpy.typing.ArrayLike) -> ControlInput:
        """
        Eq. (9) with the input constraint (20) for mode `grounded`. head: p_h = (x_h, y_h, theta_h) [m, m, rad]; phi: (n,) yaw angles [rad]; grounded: bool (n,), true = grounded; w_d, w_d_dot: the target w = (p_h, p_k) of eq. (7) and its rate, 6 values each. Returns a ControlInput (u, stopped, status, error, V_m, V_u, ...).
        """
    def mode_cost(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike) -> float:
        """
        V_m of eq. (17) for mode `grounded`.
        """
    def regulated(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        w = (p_h, p_k) of eq. (7), angles not wrapped.
        """
    def select_mode(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike, modes: numpy.typing.ArrayLike) -> tuple[int, float]:
        """
        (index, V_m): the candidate of largest V_m, eq. (18) with t_p = t_k. modes: bool (count, n).
        """
    def subtask_cost(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike) -> tuple[float, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (V_u, eta = dV_u/dphi) of eqs. (12)-(16).
        """
    @property
    def wheel(self) -> int:
        """
        wheel of the second control point
        """
class Target:
    """
    A piecewise linear target from w0 through waypoints (eq. 21 is one segment); angles move along the shorter way.
    """
    def __init__(self, w0: numpy.typing.ArrayLike, times: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], points: numpy.typing.ArrayLike) -> None:
        """
        A target from w0 (6,) = (x_h, y_h, theta_h, x_k, y_k, theta_k) [m, m, rad, m, m, rad] at t = 0 through points[i] (k, 6) at times[i] [s] (k values, strictly increasing, > 0); constant after the last knot.
        """
    def at(self, t: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (w_d, w_d_dot) at time t [s].
        """
    @property
    def end_time(self) -> float:
        """
        the last knot's time [s]
        """
class PredictiveModeSelector:
    """
    Mode selection of eqs. (18)-(19) over a horizon of `steps` control periods of `dt` [s], with the optional penalties joint_weight, stop_weight, centre_weight, error_weight [1/m], speed_weight [s/rad] beyond speed_free [rad/s], vm_weight below vm_floor; the gains as TwoPointController's.
    """
    def __init__(self, model: PlanarModel, wheel: typing.SupportsInt | typing.SupportsIndex, steps: typing.SupportsInt | typing.SupportsIndex = 0, dt: typing.SupportsFloat | typing.SupportsIndex = 0.05, substeps: typing.SupportsInt | typing.SupportsIndex = 1, joint_weight: typing.SupportsFloat | typing.SupportsIndex = 0.0, stop_weight: typing.SupportsFloat | typing.SupportsIndex = 0.0, centre_weight: typing.SupportsFloat | typing.SupportsIndex = 0.0, error_weight: typing.SupportsFloat | typing.SupportsIndex = 0.0, speed_weight: typing.SupportsFloat | typing.SupportsIndex = 0.0, speed_free: typing.SupportsFloat | typing.SupportsIndex = 0.5, vm_floor: typing.SupportsFloat | typing.SupportsIndex = 0.0, vm_weight: typing.SupportsFloat | typing.SupportsIndex = 0.0, Kp: numpy.typing.ArrayLike = 4.0, kv: typing.SupportsFloat | typing.SupportsIndex = 2.0, ku: numpy.typing.ArrayLike = ..., km: numpy.typing.ArrayLike = ..., c_phi: typing.SupportsFloat | typing.SupportsIndex = 0.7853981633974483, u_lim: typing.SupportsFloat | typing.SupportsIndex = 4.0, redundancy: str = 'gradient', scale_redundant: bool = False, joint_limit: typing.SupportsFloat | typing.SupportsIndex = 1.5707963267948966, limit_margin: typing.SupportsFloat | typing.SupportsIndex = 0.05, limit_gain: typing.SupportsFloat | typing.SupportsIndex = 5.0) -> None:
        """
        A selector for `model` and the second control point at `wheel` that predicts each candidate with its own controller and simulator: steps = the horizon t_p - t_k of eq. (19) in control periods (0 = the paper's t_p = t_k, at most 10^4), dt the control period [s] (> 0), substeps RK4 steps per period; joint_weight: the worst predicted excursion beyond c_phi; stop_weight: the fraction of stopped steps; centre_weight: sum phi_k^2 at the horizon's end; error_weight [1/m]: the largest predicted position error; speed_weight [s/rad]: the mean joint speed beyond speed_free [rad/s]; vm_weight: the fraction of steps with V_m (eq. 17) below vm_floor. All weights 0 (the defaults) is the paper's selection. Gains (defaults: the paper's, Section V): Kp = diagonal of K_p [1/s], one number or 6; kv = k_v; ku = k_{u,1..3} of eq. (12); km = k_{m,1..2} of eq. (17); c_phi of eq. (13) [rad]; u_lim of eq. (20) [rad/s], 0 = off; redundancy = "gradient" (eq. 9) or "clamped" (hard joint limits, with joint_limit [rad], limit_margin [rad], limit_gain [1/s]); scale_redundant: scale the redundant input into the headroom under u_lim.
        """
    def select(self, t: typing.SupportsFloat | typing.SupportsIndex, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike, modes: numpy.typing.ArrayLike, target: Target, n: typing.SupportsInt | typing.SupportsIndex) -> tuple[int, float]:
        """
        (index, J): the candidate of largest predicted J.
        """
    def select_unstopped(self, t: typing.SupportsFloat | typing.SupportsIndex, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike, modes: numpy.typing.ArrayLike, target: Target, n: typing.SupportsInt | typing.SupportsIndex) -> tuple[int, float]:
        """
        (index, J): the candidate of largest J among those eq. (20) does not stop now; (-1, -inf) if none.
        """
class KinematicSimulator:
    """
    RK4 integration of the switched model of eq. (4).
    """
    def __init__(self, model: PlanarModel, substeps: typing.SupportsInt | typing.SupportsIndex = 4) -> None:
        """
        RK4 of eq. (4) for `model` with `substeps` (1..1000) steps per call of step(); the head rate is the least-squares solution of the grounded wheels' constraints, eq. (2).
        """
    def head_velocity(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike, u: numpy.typing.ArrayLike) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], float]:
        """
        (p_h_dot, slip): the least-squares head velocity of the grounded constraints and their residual.
        """
    def step(self, head: numpy.typing.ArrayLike, phi: numpy.typing.ArrayLike, u: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike, dt: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], float]:
        """
        (head, phi, slip) after dt [s] with u [rad/s] held; slip = largest grounded-wheel side velocity [m/s].
        """
class SetDown:
    """
    The set-down at a mode switch ([modes] set_down, control/set_down.hpp): for set_down seconds after a switch the wheels grounded in the old or the new mode are commanded down, then the new mode's; a switch during a set-down keeps every wheel down at that moment. For models of n wheels (the 3D model's too).
    """
    def __init__(self, n: typing.SupportsInt | typing.SupportsIndex, set_down: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        A set-down of set_down [s] (0: the switch at once) for n wheels.
        """
    def command(self, t: typing.SupportsFloat | typing.SupportsIndex, grounded: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.bool]:
        """
        The controller runs mode `grounded` from time t [s] on (a new mode starts a set-down at t); returns the wheels commanded down at t (bool, n).
        """
    def down(self, t: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.bool]:
        """
        The wheels commanded down at time t [s] (not before the last command), bool (n,).
        """
    def reset(self, grounded: numpy.typing.ArrayLike) -> None:
        """
        The wheels stand as `grounded` (bool, n); no set-down under way.
        """
    def setting_down(self, t: typing.SupportsFloat | typing.SupportsIndex) -> bool:
        """
        True while a set-down is under way at time t [s].
        """
    @property
    def mode(self) -> numpy.typing.NDArray[numpy.bool]:
        """
        The mode of the last command (bool, n).
        """
    @property
    def set_down(self) -> float:
        """
        The set-down [s].
        """
class StepRecord:
    """
    One control step: one row of log.csv (docs/logs.md).
    """
    @property
    def J(self) -> float:
        """
        eq. (19) of the mode when it was selected
        """
    @property
    def V_m(self) -> float:
        """
        eq. (17) of the mode now
        """
    @property
    def V_u(self) -> float:
        """
        eq. (12)
        """
    @property
    def candidates_ok(self) -> int:
        """
        candidates that passed the mode filter at the last selection
        """
    @property
    def error(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        w_d - w, angles wrapped
        """
    @property
    def grounded(self) -> numpy.typing.NDArray[numpy.bool]:
        """
        the mode's grounded wheels: bool (n,), true = grounded, head to tail
        """
    @property
    def mode(self) -> int:
        """
        index of the mode in the candidate list
        """
    @property
    def phi(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        measured joint angles [rad] (3D: phi_bar)
        """
    @property
    def selected(self) -> bool:
        """
        a mode selection ran at this step
        """
    @property
    def slip(self) -> float:
        """
        largest grounded-wheel side slip over the step [m/s] (set by the engine)
        """
    @property
    def status(self) -> str:
        """
        why
        """
    @property
    def step(self) -> int:
        """
        step index k
        """
    @property
    def stopped(self) -> bool:
        """
        u was zeroed
        """
    @property
    def t(self) -> float:
        """
        time k dt [s]
        """
    @property
    def t_ref(self) -> float:
        """
        the time the target was read at: t, or behind it under constraint = 'scale' [s]
        """
    @property
    def u(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        joint input sent [rad/s]
        """
    @property
    def w(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        measured regulated variables (head, second point), angles wrapped
        """
    @property
    def w_d(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        target, angles wrapped
        """
class ControlLoop:
    """
    The control loop of the planar model (control/loop.hpp): mode selection every t_sigma (eqs. 17-19) among the candidates the mode filter allows, eq. (9) with (20) every dt, the rule on a stop, one StepRecord per step.
    """
    def __init__(self, config: Config) -> None:
        """
        The loop of a planar config (a Config from load_config): the model of [robot], the gains and timing of [control], the candidates of [modes], the target of [target] from [initial]. Raises naming the key when a value is out of range or the config is of the other model.
        """
    def initial_state(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (head, joints): the state the target starts from
        """
    def reset(self) -> None:
        """
        restart at step 0 (the next step selects a mode)
        """
    def step(self, head: numpy.typing.ArrayLike, joints: numpy.typing.ArrayLike, point: typing.Any = None) -> StepRecord:
        """
        One control step from the measured head pose and joint angles (and, optionally, the measured pose of the second control point); returns the StepRecord.
        """
    @property
    def model(self) -> PlanarModel:
        """
        the controller's model (a view into the loop)
        """
    @property
    def modes(self) -> numpy.typing.NDArray[numpy.bool]:
        """
        the candidates: bool (count, n), true = grounded
        """
    @property
    def steps_per_mode(self) -> int:
        """
        round(t_sigma / dt)
        """
    @property
    def support_fallbacks(self) -> int:
        """
        selections at which no candidate passed the support condition
        """
    @property
    def support_filtered_out(self) -> int:
        """
        candidates left out by the support condition, summed over the selections
        """
    @property
    def target(self) -> Target:
        """
        the target w_d(t) the loop tracks (a view into the loop)
        """
    @property
    def wheel(self) -> int:
        """
        wheel of the second control point (0-based)
        """
class Engine:
    """
    Base of an engine written in Python: override measure() -> (head, joints), apply(u, grounded, dt) -> slip [m/s], and optionally extra_columns() -> [names], extras() -> [values], measures_point(), measure_point().
    """
    def __init__(self, wheels: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        wheels: the robot's wheel count (grounded masks have this size)
        """
    def extra_columns(self) -> list[str]:
        """
        Names of the engine's extra log columns, after the standard ones (docs/logs.md); the base has none. Override it together with extras(), which returns one value per name each step.
        """
class KinematicEngine(Engine):
    """
    The embedded default: the kinematic simulator with the [mocap] and [engine] imperfections of the config ([mocap] noise_position, noise_yaw, latency, seed; [engine] link_length_error).
    """
    def __init__(self, loop: ControlLoop, config: Config) -> None:
        """
        The simulated robot of `loop`'s model at the loop's initial state, with the imperfections of `config` ([mocap] noise_position [m], noise_yaw [rad], latency [s] <= [control] dt, seed; [engine] link_length_error [m]); [engine] friction_scale or mass_scale other than 1 is refused (MuJoCo only).
        """
    def apply(self, u: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike, dt: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Moves the simulated robot for dt [s] with u [rad/s] held in mode `grounded`; returns the slip [m/s].
        """
    def extras(self) -> list[float]:
        """
        The extra columns' values of the last measured state (planar: x_com, y_com).
        """
    def measure(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (head, joints): what the controller sees now, head (3,) p_h = (x_h, y_h, theta_h) [m, m, rad] with the [mocap] noise and latency, joints (n,) yaw angles phi [rad] (the encoders are exact).
        """
    def state(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (head, joints) of the simulated robot (the truth, without the mocap's noise)
        """
    @property
    def max_drift(self) -> float:
        """
        3D: the largest projection correction of the simulator (its drift) [m or rad]; planar: 0
        """
def candidate_modes(n: typing.SupportsInt | typing.SupportsIndex, wheel: typing.SupportsInt | typing.SupportsIndex, n_g: typing.SupportsInt | typing.SupportsIndex = 4, n_l: typing.SupportsInt | typing.SupportsIndex = 4, n_c: typing.SupportsInt | typing.SupportsIndex = 2, head_link_in_run: bool = False) -> numpy.typing.NDArray[numpy.bool]:
    """
    Mode candidates under (i), (ii') and (iii): bool (count, n), true = grounded. With head_link_in_run, (iii) counts the wheel-less head link in a lifted run at the head end (the reading that gives the paper's 66).
    """
def config_schema() -> list[ConfigKey]:
    """
    Every key of every config section: type, default, allowed values and meaning (docs/configuration.md).
    """
def hull_margin(points: numpy.typing.ArrayLike, com: numpy.typing.ArrayLike) -> float:
    """
    Signed distance [m] from com to the edge of the convex hull of points (k, 2), positive inside; NaN when fewer than three points span a hull.
    """
def lift_shape(model: PlanarModel, phi: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike, lift_height: typing.SupportsFloat | typing.SupportsIndex, track: typing.SupportsFloat | typing.SupportsIndex, limit: typing.SupportsFloat | typing.SupportsIndex = 0.5, ground_weight: typing.SupportsFloat | typing.SupportsIndex = 30.0, min_lift_fraction: typing.SupportsFloat | typing.SupportsIndex = 0.8, iterations: typing.SupportsInt | typing.SupportsIndex = 6) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]]:
    """
    Pitch angles (n-1,) that lift mode `grounded`'s wheels by lift_height [m] on a bent body, and the designed tyre heights (n, 2): weighted least squares over both tyres of every pair (planar/lift_shape.hpp).
    """
def load_config(path: str, overrides: typing.Any = None) -> Config:
    """
    Reads and checks a config file; ValueError names a bad key and its range. overrides: {"section.key": value} or ["section.key=value"], applied before the check.
    """
def log_columns(loop: ControlLoop, engine: Engine) -> list[str]:
    """
    The columns of the log that run_experiment writes.
    """
def parse_config(text: str, source: str = '', overrides: typing.Any = None) -> Config:
    """
    Parses config TOML text.
    """
def rest_clearance(model: PlanarModel, phi: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike, lift_height: typing.SupportsFloat | typing.SupportsIndex, limit: typing.SupportsFloat | typing.SupportsIndex = 0.5, link_mass: typing.SupportsFloat | typing.SupportsIndex = 0.1, wheel_mass: typing.SupportsFloat | typing.SupportsIndex = 0.01, wheel_track: typing.SupportsFloat | typing.SupportsIndex = 0.026) -> float:
    """
    Rest clearance [m] of mode `grounded` at yaw angles phi: the lowest lifted tyre above the floor when the body, in the solved lift shape of lift_height [m] within +-limit [rad], rests under its weight; < 0: it rests on a lifted tyre; -inf: the centre of mass is outside the grounded tyres (planar/lift_clearance.hpp).
    """
def run_experiment(loop: ControlLoop, engine: Engine, log_path: str, steps: typing.SupportsInt | typing.SupportsIndex, progress: typing.Any = None, every: typing.SupportsInt | typing.SupportsIndex = 20) -> int:
    """
    Runs `steps` control periods of `loop` on `engine`, writing log.csv (flushed per row) to log_path; progress(done, total) every `every` steps. Returns the steps done.
    """
def support_margin(model: PlanarModel, phi: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike, link_mass: typing.SupportsFloat | typing.SupportsIndex = 0.1, wheel_mass: typing.SupportsFloat | typing.SupportsIndex = 0.01, wheel_track: typing.SupportsFloat | typing.SupportsIndex = 0.026) -> float:
    """
    Signed distance [m] from the centre of mass to the edge of the grounded tyres' support polygon at yaw angles phi (planar/support_margin.hpp): < 0, the mode tips onto a lifted wheel. Masses [kg], track [m].
    """
def tyre_height_matrix(model: PlanarModel, phi: numpy.typing.ArrayLike, track: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    (2n, n+2) first-order map from (z_0, w_x, w_y, a_0..a_{n-2}) to the heights of the 2n tyre bottoms, head tip at the origin heading +x; row 2j the left tyre of pair j, 2j+1 the right (planar/lift_shape.hpp).
    """
def wrap_angles(angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Angles wrapped to (-pi, pi] (math/angles.hpp), element-wise.
    """
MAX_WHEELS: int = 32
__version__: str = '0.1.0'
