"""The synthetic take generator (snakecpp.testing.synthetic_take) against the core's kinematics and readers."""
from __future__ import annotations

import math

import numpy as np

from snakecpp.testing.synthetic_take import Truth, compose, make_recording, tail_wheel, true_head, true_phi


def test_numpy_kinematics_matches_the_core():
    import snakecpp as sc

    truth = Truth()
    phi = true_phi(truth.n, np.array([0.0, 3.3, 17.0]))
    ours = tail_wheel(truth.link_length, phi)
    m = sc.PlanarModel(truth.n, truth.link_length)
    for k in range(len(phi)):
        np.testing.assert_allclose(m.point_pose([0, 0, 0], phi[k], truth.n - 1), ours[k], atol=1e-12)


def test_reader_recovers_the_generated_poses(tmp_path):
    from snakecpp import _core

    truth = Truth()
    take, joints = make_recording(tmp_path, truth, seed=5, duration=5)
    d = _core.calib.read_motive_csv(str(take), "y", "snake_head", "snake_tail")
    assert d.format_version == "1.25"
    assert d.rigid_bodies == ["snake_head", "snake_tail"]
    t = d.time
    assert len(t) == 600
    hb = compose(true_head(t), np.array(truth.head_body)[None, :].repeat(len(t), 0))
    v = d.head.valid
    assert 0.97 * len(t) < v.sum() < len(t)
    err = d.head.x[v] - hb[v, 0]
    assert 0.7e-3 < err.std() < 1.3e-3  # the 1 mm noise, in metres after the millimetre conversion
    yaw_err = (d.head.yaw[v] - hb[v, 2] + np.pi) % (2 * np.pi) - np.pi
    assert math.radians(0.07) < yaw_err.std() < math.radians(0.13)
    log = _core.calib.read_joint_log(str(joints), truth.n)
    assert log.layout == "joint"
    assert log.yaw.shape == (249, truth.n)
