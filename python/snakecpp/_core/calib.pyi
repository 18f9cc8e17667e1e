"""
Calibration: Motive / joint log readers and the Ceres fit.
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['CalibrationParameters', 'CalibrationResult', 'CalibrationSamples', 'CalibrationSection', 'JointLog', 'MotiveTake', 'PlanarTrack', 'calibrate', 'calibration_samples', 'cli_flags', 'read_joint_log', 'read_motive_csv', 'run_cli']
class PlanarTrack:
    """
    The floor track of one rigid body of a Motive take, one entry per exported frame, in metres and radians whatever the export's Length Units.
    """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def name(self) -> str:
        """
        rigid body name as in the take
        """
    @property
    def tracked(self) -> int:
        """
        number of frames in which the body was tracked
        """
    @property
    def valid(self) -> numpy.ndarray:
        """
        bool per frame: True where the body was tracked, False where occluded (blank cells); x, y, yaw are NaN there
        """
    @property
    def x(self) -> numpy.ndarray:
        """
        floor x of every frame [m]
        """
    @property
    def y(self) -> numpy.ndarray:
        """
        floor y of every frame [m]
        """
    @property
    def yaw(self) -> numpy.ndarray:
        """
        heading of the body's +x axis on the floor [rad], in (-pi, pi]
        """
class MotiveTake:
    """
    A Motive CSV export reduced to what the calibration needs: the frame times and the floor tracks of the head and tail rigid bodies (positions converted to metres).
    """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def format_version(self) -> str:
        """
        "Format Version", e.g. '1.25'
        """
    @property
    def frame_rate(self) -> float:
        """
        "Export Frame Rate" (or "Capture Frame Rate") [Hz]; 0 if absent
        """
    @property
    def head(self) -> PlanarTrack:
        """
        PlanarTrack of the [mocap] head_body
        """
    @property
    def length_units(self) -> str:
        """
        "Length Units" as written, e.g. 'Millimeters'
        """
    @property
    def meta(self) -> dict[str, str]:
        """
        the key/value pairs of the export's first row (dict of str)
        """
    @property
    def rigid_bodies(self) -> list[str]:
        """
        every rigid body name in the file (list of str)
        """
    @property
    def tail(self) -> PlanarTrack:
        """
        PlanarTrack of the [mocap] tail_body
        """
    @property
    def time(self) -> numpy.ndarray:
        """
        "Time (Seconds)" of every frame [s]
        """
    @property
    def to_metres(self) -> float:
        """
        the factor applied to the export's positions to give metres (0.001 for Millimeters)
        """
class JointLog:
    """
    The joint readings of a calibration take over time (rows with a blank or non-finite yaw reading skipped).
    """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def layout(self) -> str:
        """
        'joint' (t, joint_1 .. joint_{2n-1}) or 'phi' (our log.csv)
        """
    @property
    def max_abs_pitch(self) -> numpy.ndarray:
        """
        largest |pitch reading| of each sample [rad] (0 without pitch columns)
        """
    @property
    def skipped(self) -> int:
        """
        rows skipped for a blank or non-finite yaw reading
        """
    @property
    def t(self) -> numpy.ndarray:
        """
        sample times [s], strictly increasing, on the log's own clock (before time_offset)
        """
    @property
    def yaw(self) -> numpy.ndarray:
        """
        yaw readings (N, n) [rad], yaw joint i (0-based, head to tail) in column i; offsets not applied
        """
class CalibrationParameters:
    """
    The calibration's unknowns in the units of the config: l, the n yaw offsets and the two rigid bodies' planar poses on the robot.
    """
    def __repr__(self) -> str:
        ...
    @property
    def head_body(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (dx, dy, dyaw) of the head rigid body in the head link frame (origin at the tip) [m, m, rad]
        """
    @property
    def link_length(self) -> float:
        """
        l, the length of each of the 2n links [m]
        """
    @property
    def tail_body(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (dx, dy, dyaw) of the tail rigid body in the tail wheel frame (origin at the axle) [m, m, rad]
        """
    @property
    def yaw_offsets(self) -> numpy.ndarray:
        """
        n zero offsets [rad]: true angle = reading + offset
        """
class CalibrationSection:
    """
    [calibration] as parsed, defaults filled in (docs/calibration.md has every key).
    """
    def __repr__(self) -> str:
        ...
    @property
    def align(self) -> str:
        """
        residuals at joint samples ('joints') or mocap frames ('mocap')
        """
    @property
    def body_position_bound(self) -> float:
        """
        |dx|, |dy| of both rigid bodies <= this [m]
        """
    @property
    def encoder_resolution(self) -> float:
        """
        joint reading step [rad]
        """
    @property
    def head_body(self) -> numpy.ndarray:
        """
        initial (dx, dy, dyaw) of the head rigid body in the head link frame [m, m, rad]
        """
    @property
    def head_gauge(self) -> str:
        """
        'head_body_yaw' or 'first_offset'
        """
    @property
    def hold(self) -> list[str]:
        """
        further parameters held at their initial values (list of str)
        """
    @property
    def link_length(self) -> float:
        """
        initial guess of l [m]
        """
    @property
    def link_length_bounds(self) -> numpy.ndarray:
        """
        [lo, hi] of the fitted l [m]
        """
    @property
    def loss(self) -> str:
        """
        robust loss: 'huber', 'cauchy' or 'none'
        """
    @property
    def loss_scale(self) -> float:
        """
        loss threshold in units of the whitened residual norm
        """
    @property
    def max_iterations(self) -> int:
        """
        solver iterations per pass
        """
    @property
    def max_joint_gap(self) -> float:
        """
        align = 'mocap': largest joint-log gap to interpolate over [s]
        """
    @property
    def max_pitch(self) -> float:
        """
        samples with any |pitch joint| above this are dropped [rad]
        """
    @property
    def max_reduced_chi2(self) -> float:
        """
        a fit with a larger reduced chi^2 is rejected (nothing written without --force, exit 3)
        """
    @property
    def min_frames(self) -> int:
        """
        fewest usable samples
        """
    @property
    def sigma_position(self) -> float:
        """
        mocap position noise per axis, 1 sigma [m]
        """
    @property
    def sigma_scale(self) -> str:
        """
        'chi2': sigma *= sqrt(max(1, reduced chi^2)); 'none'
        """
    @property
    def sigma_yaw(self) -> float:
        """
        mocap yaw noise, 1 sigma [rad]
        """
    @property
    def tail_body(self) -> numpy.ndarray:
        """
        initial (dx, dy, dyaw) of the tail rigid body in the tail wheel frame [m, m, rad]
        """
    @property
    def tail_gauge(self) -> str:
        """
        'tail_body_yaw' or 'last_offset'
        """
    @property
    def time_offset(self) -> float:
        """
        added to the joint log's t to put it on the mocap clock [s]
        """
    @property
    def yaw_offset_bound(self) -> float:
        """
        |yaw offset| <= this [rad]
        """
    @property
    def yaw_offsets(self) -> numpy.ndarray:
        """
        initial yaw offsets, n values [rad]
        """
class CalibrationSamples:
    """
    The aligned samples of a take (joint readings and the measured pose of the tail body in the head body's frame at the same instants, their variance scales and whitening at the initial guess), what the alignment dropped, and the [calibration] settings: everything an independent fit needs.
    """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def candidates(self) -> int:
        """
        joint samples (align = 'joints') or mocap frames ('mocap') considered
        """
    @property
    def config(self) -> CalibrationSection:
        """
        CalibrationSection: [calibration] as parsed
        """
    @property
    def dropped_occluded(self) -> int:
        """
        candidates without tracked bracketing frames / joint samples
        """
    @property
    def dropped_pitch(self) -> int:
        """
        candidates with |pitch| > max_pitch
        """
    @property
    def held(self) -> list[str]:
        """
        the held parameters, gauge included (list of str)
        """
    @property
    def joint_variance_scale(self) -> numpy.ndarray:
        """
        factor on the encoder variances (N,): (1 - a)^2 + a^2 where the readings were interpolated
        """
    @property
    def measured(self) -> numpy.ndarray:
        """
        tail body pose in the head body's frame (N, 3): x, y [m], yaw [rad]
        """
    @property
    def mocap_frames(self) -> int:
        """
        frames in the take
        """
    @property
    def mocap_occluded(self) -> int:
        """
        frames in which the head or the tail body was occluded
        """
    @property
    def mocap_variance_scale(self) -> numpy.ndarray:
        """
        factor on the mocap variances (N,): (1 - a)^2 + a^2 where the mocap was interpolated with weight a
        """
    @property
    def n(self) -> int:
        """
        number of yaw joints
        """
    @property
    def outside(self) -> int:
        """
        candidates outside the time overlap of take and log
        """
    @property
    def overlap_begin(self) -> float:
        """
        start of the time overlap [s]
        """
    @property
    def overlap_end(self) -> float:
        """
        end of the time overlap [s]
        """
    @property
    def reading(self) -> numpy.ndarray:
        """
        yaw readings (N, n) [rad], offsets not applied
        """
    @property
    def sqrt_information(self) -> numpy.ndarray:
        """
        whitening W (N, 3, 3) at the initial guess, W^T W = Sigma^-1 (1/m for x, y, 1/rad for yaw)
        """
    @property
    def t(self) -> numpy.ndarray:
        """
        sample times on the mocap clock [s], shape (N,)
        """
class CalibrationResult:
    """
    What a calibration found: the estimate and the initial guess, 1-sigma and covariance, residuals before and after the fit (tail body in the head body's frame), frame counts, solver statistics, and the [calibration] TOML text that `snakecpp calibrate` writes.
    """
    def __repr__(self) -> str:
        ...
    @property
    def covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        covariance (n + 7, n + 7) in `names` order, after sigma scaling [SI units squared]; rows and columns of held parameters are 0
        """
    @property
    def estimate(self) -> CalibrationParameters:
        """
        CalibrationParameters: the fit
        """
    @property
    def frames_dropped(self) -> int:
        """
        candidates not used (outside the overlap, occluded, over max_pitch)
        """
    @property
    def frames_used(self) -> int:
        """
        samples in the fit
        """
    @property
    def head_body_sigma(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        1-sigma of head_body (3,) [m, m, rad] (0 where held)
        """
    @property
    def head_gauge(self) -> str:
        """
        [calibration] head_gauge used
        """
    @property
    def held(self) -> list[str]:
        """
        the held parameters, gauge included (list of str)
        """
    @property
    def initial(self) -> CalibrationParameters:
        """
        CalibrationParameters: the initial guess ([calibration])
        """
    @property
    def input_drops(self) -> dict:
        """
        input rows dropped before the alignment (dict of int): mocap_nonfinite_rows (inf / nan in a body's cells), mocap_short_rows, joint_skipped_rows (blank / non-finite / missing yaw), joint_short_rows, total
        """
    @property
    def iterations(self) -> int:
        """
        solver iterations (both passes)
        """
    @property
    def link_length_sigma(self) -> float:
        """
        1-sigma of l [m] (0 if held)
        """
    @property
    def max_reduced_chi2(self) -> float:
        """
        the threshold the fit was judged by
        """
    @property
    def mocap_frames(self) -> int:
        """
        frames in the take
        """
    @property
    def mocap_occluded(self) -> int:
        """
        frames in which the head or the tail body was occluded
        """
    @property
    def n(self) -> int:
        """
        number of yaw joints
        """
    @property
    def names(self) -> list[str]:
        """
        the n + 7 parameter names in the order of `covariance` (list of str)
        """
    @property
    def reduced_chi2(self) -> float:
        """
        2 cost / (residuals - free parameters), without the loss
        """
    @property
    def rejected(self) -> bool:
        """
        reduced_chi2 > max_reduced_chi2: the residuals reject the fit (the CLIs write nothing without --force and exit 3)
        """
    @property
    def rejection(self) -> str:
        """
        why the fit was rejected and what probably went wrong ('' if not)
        """
    @property
    def residual_final(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        predicted - measured relative pose (frames_used, 3) at the fit: x, y [m], yaw [rad]
        """
    @property
    def residual_initial(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        predicted - measured relative pose (frames_used, 3) at the initial guess: x, y [m], yaw [rad]
        """
    @property
    def rms_position(self) -> float:
        """
        RMS of the relative position error at the fit [m]
        """
    @property
    def rms_position_initial(self) -> float:
        """
        RMS of the relative position error at the initial guess [m]
        """
    @property
    def rms_yaw(self) -> float:
        """
        RMS of the relative yaw error at the fit [rad]
        """
    @property
    def rms_yaw_initial(self) -> float:
        """
        RMS of the relative yaw error at the initial guess [rad]
        """
    @property
    def sigma_scale(self) -> float:
        """
        factor applied to every sigma (sqrt of the covariance's)
        """
    @property
    def solve_seconds(self) -> float:
        """
        wall time of the solves and the covariance [s]
        """
    @property
    def solver_report(self) -> str:
        """
        Ceres' brief report of the last pass
        """
    @property
    def t(self) -> numpy.ndarray:
        """
        sample times (frames_used,) [s]
        """
    @property
    def tail_body_sigma(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        1-sigma of tail_body (3,) [m, m, rad] (0 where held)
        """
    @property
    def tail_gauge(self) -> str:
        """
        [calibration] tail_gauge used
        """
    @property
    def toml(self) -> str:
        """
        the result as a [calibration] TOML table, the text of `snakecpp calibrate --out`
        """
    @property
    def warnings(self) -> list[str]:
        """
        e.g. a parameter stopped at its bound (list of str)
        """
    @property
    def yaw_offsets_sigma(self) -> numpy.ndarray:
        """
        1-sigma of each yaw offset (n,) [rad] (0 where held)
        """
def calibrate(config: str, mocap: str, joints: str) -> CalibrationResult:
    """
    Runs the Ceres calibration (config TOML path, Motive CSV, joint log) and returns a CalibrationResult: the estimate, sigmas, covariance, residuals before/after and the [calibration] TOML text.
    """
def calibration_samples(config: str, mocap: str, joints: str) -> CalibrationSamples:
    """
    The CalibrationSamples of a take (config TOML path, Motive CSV, joint log): readings, measured relative pose, variance scales, whitening at the initial guess, the alignment's counts and the [calibration] settings, e.g. for an independent fit.
    """
def cli_flags() -> list[tuple[str, str | None, bool, str]]:
    """
    The flags of snake-calibrate and snakecpp calibrate (calib/cli.hpp): a list of (name, metavar or None for a switch, required, help), in the order of the usage line.
    """
def read_joint_log(path: str, n: typing.SupportsInt | typing.SupportsIndex) -> JointLog:
    """
    Reads a joint log (t, joint_1..joint_{2n-1} or phi_0..phi_{n-1}) into a JointLog: t [s], yaw (N, n) [rad].
    """
def read_motive_csv(path: str, up_axis: str = 'y', head_body: str = 'head', tail_body: str = 'tail') -> MotiveTake:
    """
    Reads a Motive CSV export into a MotiveTake: frame times and the head and tail rigid bodies' floor tracks (PlanarTrack: x, y [m], yaw [rad], valid) in metres whatever the export's Length Units.
    """
def run_cli(config: str, mocap: str, joints: str, out: str, residuals: str = '', quiet: bool = False, force: bool = False, program: str = 'snakecpp calibrate') -> tuple[int, str, str, CalibrationResult | None]:
    """
    snake-calibrate's run (calib/cli.hpp) with its flags as arguments (residuals '' = not written): the fit, --out (not written when the residuals reject the fit, unless force), --residuals, and the report. Returns (exit status, stdout text, stderr text, CalibrationResult or None when the fit did not run); the status is 0 ok, 2 bad input, 3 the residuals reject the fit, 1 anything else.
    """
