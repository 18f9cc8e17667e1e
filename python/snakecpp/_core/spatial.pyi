"""
The 3D head-and-tail model of the appendix (eqs. 22-25).
"""
from __future__ import annotations
import numpy
import numpy.typing
import snakecpp._core
import typing
__all__: list[str] = ['ControlInput', 'ControlLoop', 'Engine', 'KinematicEngine', 'SpatialController', 'SpatialGains', 'SpatialModel', 'SpatialSimulator', 'StepRecord', 'Target', 'candidate_modes', 'log_columns', 'rotation', 'rpy', 'run_experiment']
class SpatialGains:
    """
    Gains of eq. (9)-(20) for the 3D model.
    """
    def __init__(self) -> None:
        """
        The defaults of control/settings.hpp (K_p 4 [1/s] on all 12, k_v 2, k_u (0.6, 0, 0), k_m (0, 1), c_phi pi/4 [rad], u_lim 4 [rad/s], constraint 'stop'); the fields are writable, validate() checks them.
        """
    def validate(self) -> None:
        """
        Raises ValueError naming the first gain out of range.
        """
    @property
    def Kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        diagonal of K_p, 12 values [1/s] (one per entry of w_bar)
        """
    @Kp.setter
    def Kp(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def c_phi(self) -> float:
        """
        c_phi of eq. (13) [rad], for every joint of phi_bar
        """
    @c_phi.setter
    def c_phi(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def catch_up(self) -> float:
        """
        scale: catch-up gain of the reference time [1/s]
        """
    @catch_up.setter
    def catch_up(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def constraint(self) -> str:
        """
        eq. (20) past u_lim: 'stop' (the paper) or 'scale'
        """
    @constraint.setter
    def constraint(self, arg1: str) -> None:
        ...
    @property
    def fd_step(self) -> float:
        """
        step of the central differences of dA_bar, dB_bar [rad], in (0, 1e-3]
        """
    @fd_step.setter
    def fd_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def km(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        [control] km: k_{m,1..2} of eq. (17)
        """
    @km.setter
    def km(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def ku(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        [control] ku: k_{u,1..3} of eq. (12): joint limits, singular configuration I, II
        """
    @ku.setter
    def ku(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def kv(self) -> float:
        """
        [control] kv: k_v, the gain of the redundant input
        """
    @kv.setter
    def kv(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_rate(self) -> float:
        """
        scale: the fastest rate of the reference time
        """
    @max_rate.setter
    def max_rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def u_lim(self) -> float:
        """
        [control] u_lim: u_lim of eq. (20) [rad/s]; 0 = off
        """
    @u_lim.setter
    def u_lim(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SpatialModel:
    """
    3D model: n wheels, link length l, n_h pitch joints raising the head, n_t the tail.
    """
    def __init__(self, n: typing.SupportsInt | typing.SupportsIndex, link_length: typing.SupportsFloat | typing.SupportsIndex, n_h: typing.SupportsInt | typing.SupportsIndex, n_t: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        The 3D model of the appendix (eqs. 22-25): n wheels (4..MAX_WHEELS), link length l [m] (> 0), n_h pitch joints raising the head and n_t raising the tail (the paper's n - n_s); the grounded middle must keep at least 3 wheels. phi_bar has n_j = n + n_h + n_t entries: yaw 0..n-1, head pitch, tail pitch (docs/spatial_model.md). Raises ValueError naming the argument.
        """
    def body_points(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (2n + 1, 3) head tip, joints, tail end.
        """
    def floor_violation(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike) -> float:
        """
        |z| of wheel g0 + |roll| + |pitch| of the middle.
        """
    def head_constraints(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]]:
        """
        (A', B') of eq. (22).
        """
    def middle_pose(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (x, y, yaw) of wheel g0 and the middle.
        """
    def pitch_column(self, i: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        Column of pitch joint i (0-based) in phi_bar, -1 if held at 0.
        """
    def place(self, middle: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Head pose with the middle flat at (x, y, yaw).
        """
    def project(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The nearest head pose with the middle on the floor.
        """
    def regulated(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        w_bar = (head pose, tail pose), 12 values.
        """
    def tail_jacobians(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]]:
        """
        (J1', J2') of eq. (23).
        """
    def tail_pose(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Tail pose (x, y, z, roll, pitch, yaw).
        """
    def two_point_matrices(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]]:
        """
        (A_bar, B_bar) of eq. (25).
        """
    def wheel_positions(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (n, 3) axle centres.
        """
    @property
    def first_ground_wheel(self) -> int:
        """
        first wheel of the grounded middle g0 (0-based): max(n_h - 1, 0)
        """
    @property
    def last_ground_wheel(self) -> int:
        """
        last wheel of the grounded middle g1 (0-based): n - 1 - n_t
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
    @property
    def n_h(self) -> int:
        """
        pitch joints raising the head (the paper's n_h)
        """
    @property
    def n_j(self) -> int:
        """
        entries of phi_bar: n + n_h + n_t
        """
    @property
    def n_s(self) -> int:
        """
        the paper's n_s (1-based first tail pitch joint): n - n_t
        """
    @property
    def n_t(self) -> int:
        """
        pitch joints raising the tail (n - n_s)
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
class SpatialController:
    """
    The controller of eq. (9) on the 3D model.
    """
    def __init__(self, model: SpatialModel, gains: SpatialGains) -> None:
        """
        The controller of `model` with `gains` (a spatial.SpatialGains: K_p of 12 values [1/s], k_v, k_u of eq. (12), k_m of eq. (17), c_phi of eq. (13) [rad], u_lim of eq. (20) [rad/s]). Raises ValueError on a gain out of range.
        """
    def input(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike, w_d: numpy.typing.ArrayLike, w_d_dot: numpy.typing.ArrayLike) -> ControlInput:
        """
        Eq. (9) with (20) on the 3D model: head (x, y, z, roll, pitch, yaw) [m, rad], phi_bar (n_j,) [rad], grounded bool (n,), w_d and w_d_dot the 12 values of eq. (24). Returns a spatial.ControlInput.
        """
    def mode_cost(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike) -> float:
        """
        V_m of eq. (17).
        """
    def select_mode(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike, modes: numpy.typing.ArrayLike) -> tuple[int, float]:
        """
        (index, V_m) of the best mode.
        """
    def subtask_cost(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike) -> tuple[float, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (V_u, eta) of eq. (12).
        """
class SpatialSimulator:
    """
    RK4 kinematic simulator of the 3D model.
    """
    def __init__(self, model: SpatialModel, substeps: typing.SupportsInt | typing.SupportsIndex = 4, project: bool = True) -> None:
        """
        RK4 of eq. (22) with `substeps` (1..1000) steps per call of step(); the head rate is the least-squares solution of the constraints. project: after each substep put the middle back on the floor (the largest correction is max_drift).
        """
    def step(self, head: numpy.typing.ArrayLike, phi_bar: numpy.typing.ArrayLike, u: numpy.typing.ArrayLike, grounded: numpy.typing.ArrayLike, dt: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], float]:
        """
        (head, phi_bar, slip) after dt with u held.
        """
    @property
    def max_drift(self) -> float:
        """
        the largest projection correction so far (the integration's drift off the floor) [m or rad]
        """
class Target:
    """
    The 3D target of eq. (25): twelve entries, angles along the shorter way.
    """
    def at(self, t: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (w_bar_d, w_bar_d_dot) at time t [s].
        """
    @property
    def end_time(self) -> float:
        """
        the last knot's time [s]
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
    The control loop of the 3D model (control/loop.hpp): mode selection every t_sigma (eqs. 17-19) among the candidates the mode filter allows, eq. (9) with (20) every dt, the rule on a stop, one StepRecord per step.
    """
    def __init__(self, config: snakecpp._core.Config) -> None:
        """
        The loop of a 3D config (a Config from load_config): the model of [robot] and [spatial], the gains and timing of [control], the candidates of [modes], the target of [target] from [initial]. Raises naming the key when a value is out of range or the config is of the other model.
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
    def model(self) -> SpatialModel:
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
    def __init__(self, loop: ControlLoop, config: snakecpp._core.Config) -> None:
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
        (head, joints): what the controller sees now, head (6,) p_bar_h = (x, y, z, roll, pitch, yaw) [m, rad] with the [mocap] noise and latency, joints (2n - 1,) phi_bar [rad] (the encoders are exact).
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
def candidate_modes(model: SpatialModel, n_g: typing.SupportsInt | typing.SupportsIndex = 4, n_l: typing.SupportsInt | typing.SupportsIndex = 4, n_c: typing.SupportsInt | typing.SupportsIndex = 2, pin_ends: bool = True) -> numpy.typing.NDArray[numpy.bool]:
    """
    Candidate modes over the grounded middle: bool (count, n), true = grounded.
    """
def log_columns(loop: ControlLoop, engine: Engine) -> list[str]:
    """
    The columns of the log that run_experiment writes.
    """
def rotation(rpy: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    R = Rz(yaw) Ry(pitch) Rx(roll) of (roll, pitch, yaw) [rad] (math/rpy.hpp).
    """
def rpy(R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    (roll, pitch, yaw) of a rotation matrix (math/rpy.hpp).
    """
def run_experiment(loop: ControlLoop, engine: Engine, log_path: str, steps: typing.SupportsInt | typing.SupportsIndex, progress: typing.Any = None, every: typing.SupportsInt | typing.SupportsIndex = 20) -> int:
    """
    Runs `steps` control periods of `loop` on `engine`, writing log.csv (flushed per row) to log_path; progress(done, total) every `every` steps. Returns the steps done.
    """
