"""
Calibration: Motive / joint log readers and the Ceres fit.
"""
from __future__ import annotations
import typing
__all__: list[str] = ['calibrate', 'calibration_samples', 'read_joint_log', 'read_motive_csv']
def calibrate(config: str, mocap: str, joints: str) -> dict:
    """
    Runs the Ceres calibration (config TOML path, Motive CSV, joint log) and returns the estimate, sigmas, covariance, residuals before/after and the [calibration] TOML text.
    """
def calibration_samples(config: str, mocap: str, joints: str) -> dict:
    """
    The aligned samples of a take (reading, measured relative pose, variance scales, whitening at the initial guess) and the [calibration] settings, e.g. for an independent fit.
    """
def read_joint_log(path: str, n: typing.SupportsInt | typing.SupportsIndex) -> dict:
    """
    Reads a joint log (t, joint_1..joint_{2n-1} or phi_0..phi_{n-1}): {'t', 'yaw'}.
    """
def read_motive_csv(path: str, up_axis: str = 'y', head_body: str = 'head', tail_body: str = 'tail') -> dict:
    """
    Reads a Motive CSV export: {'time', 'head': {'x','y','yaw','valid'}, 'tail': {...}, 'meta', ...} in metres and radians on the floor plane.
    """
