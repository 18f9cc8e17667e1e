"""Section V and VI-A on the MuJoCo bench, side by side with the kinematic engine (slow: minutes).

The bounds are the measured values of docs/mujoco.md with a margin; what is asserted is what the bench must show
while the controller is healthy (before the kinematic run itself breaks the joint limit, see DESIGN.md).
"""
import math
from pathlib import Path

import numpy as np
import pytest

try:  # snakecpp.mujoco sets MUJOCO_GL before it imports mujoco
    import snakecpp.mujoco  # noqa: F401
except ModuleNotFoundError as err:
    if err.name != "mujoco":
        raise
    pytest.skip("mujoco is not installed", allow_module_level=True)

from snakecpp import experiment  # noqa: E402
from snakecpp.logs import read_log  # noqa: E402

pytestmark = pytest.mark.slow

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _run_both(config, tmp_path):
    kin = experiment.simulate(config, tmp_path / "kinematic", engine="kinematic", progress=False)
    mj = experiment.simulate(config, tmp_path / "mujoco", engine="mujoco", progress=False)
    return kin, mj, read_log(tmp_path / "kinematic"), read_log(tmp_path / "mujoco")


def test_section_v_paper_config_on_mujoco(tmp_path):
    # The paper's settings (t_p = t_k): healthy until the kinematic run passes the joint limit at 16.75 s.
    kin, mj, lk, lm = _run_both(EXAMPLES / "tracking_paper.toml", tmp_path)
    assert mj["engine"] == "mujoco" and mj["steps"] == kin["steps"] == len(lm)
    assert set(lk.columns) - {"x_com", "y_com"} <= set(lm.columns)
    for c in ("slip", "slip_mean", "lift_min", "ground_max", "support_margin", "x_true", "y_true", "theta_true"):
        assert c in lm
    t = lm["t"]
    over = (np.abs(lk.phi) > kin["joint_limit"]).any(axis=1)
    t_ok = lk["t"][over][0] if over.any() else t[-1]
    assert t_ok > 10.0  # the kinematic run is healthy this long (16.75 s measured)
    window = (t >= 5.0) & (t < t_ok - 1.0)
    e = lm.errors[window][:, [0, 1, 3, 4]]
    # Measured (docs/mujoco.md): max 15 mm, rms 1.6 mm up to 17 s; the kinematic engine: < 1 mm.
    assert np.abs(e).max() < 0.025
    assert np.sqrt(np.mean(e ** 2)) < 0.005
    assert np.abs(lk.errors[window][:, [0, 1, 3, 4]]).max() < 0.002
    # Slip in steady steps is sub-mm/s; mode switches give short peaks (tens of mm/s).
    assert np.median(lm["slip_mean"][window]) < 1e-3
    # The mocap noise reaches the controller: logged head minus physics head ~ 1 mm rms.
    noise = np.concatenate([lm["x_h"] - lm["x_true"], lm["y_h"] - lm["y_true"]])
    assert 0.5e-3 < np.std(noise) < 1.5e-3
    # Lifted wheels are up in most steps of the window (mode switches take a step or two).
    lifted_ok = lm["lift_min"][window] > 2e-3
    assert lifted_ok.mean() > 0.8
    # Past the joint limit the yaw stop of the body holds: the joints never pass the hinge range.
    assert lm.phi.max() < 2.6 + 0.05 and lm.phi.min() > -2.6 - 0.05


def test_section_v_default_config_on_mujoco(tmp_path):
    # examples/tracking.toml (predictive mode selection): measured (docs/mujoco.md, bench/mujoco_report.py) on
    # MuJoCo 12.5 / 1.9 mm max / rms position error from 5 s until the kinematic run passes the joint limit
    # (35.65 s), 7.9 mm rms over the whole run after 5 s, 2 % of the steps stopped; kinematic 0.3 / 0.05 mm.
    kin, mj, lk, lm = _run_both(EXAMPLES / "tracking.toml", tmp_path)
    assert mj["steps"] == kin["steps"] == len(lm)
    t = lm["t"]
    over = (np.abs(lk.phi) > kin["joint_limit"]).any(axis=1)
    t_ok = lk["t"][over][0] if over.any() else t[-1]
    window = (t >= 5.0) & (t < t_ok)
    assert window.sum() > 100
    e = lm.errors[:, [0, 1, 3, 4]]
    assert np.abs(e[window]).max() < 0.025
    assert np.sqrt(np.mean(e[window] ** 2)) < 0.005
    assert np.sqrt(np.mean(e[t >= 5.0] ** 2)) < 0.015
    assert mj["fraction_stopped"] < 0.05
    assert np.median(lm["slip_mean"][window]) < 1e-3  # measured 0.30 mm/s


def test_section_vi_a_caging_transport_on_mujoco(tmp_path):
    config = EXAMPLES / "caging.toml"
    assert "[object]" in config.read_text()  # the example carries its cylinder (radius 5 cm, 0.2 kg)
    kin, mj, lk, lm = _run_both(config, tmp_path)
    assert {"x_obj", "y_obj", "caged"} <= set(lm.columns)
    report = __import__("json").loads((tmp_path / "mujoco" / "mujoco.json").read_text())
    # Measured: caged in every step; carried 0.27 m towards -x (the target moves the body 0.4 m); max position
    # error 22.5 mm (kinematic engine 13.9 mm), with the input constraint active in about 30 % of the steps in both.
    assert lm["caged"].mean() > 0.99
    start, end = report["object"]["start"], report["object"]["end"]
    assert start[0] - end[0] > 0.15
    assert abs(end[1] - start[1]) < 0.1
    assert mj["max_position_error_after_settle"] < 0.05
    assert kin["max_position_error_after_settle"] < 0.03
    assert mj["max_abs_phi"] < kin["joint_limit"]


def test_support_margin_filter_keeps_the_body_on_its_wheels(tmp_path):
    # Section VI-A with [engine] support_margin = 0.01 along the predicted hold: measured (docs/mujoco.md, seeds
    # 0-2) the mode in force kept 52-61 mm of margin and every lifted pair was above 2 mm in 99-100 % of the steps;
    # without the filter the margin fell to -46 mm and a lifted pair touched down in 15-19 % of the steps.
    config = tmp_path / "caging_margin.toml"
    config.write_text(f'include = ["{EXAMPLES / "caging.toml"}"]\n\n[engine]\nsupport_margin = 0.01\n'
                      "support_margin_predict = true\n")
    mj = experiment.simulate(config, tmp_path / "mujoco", engine="mujoco", progress=False)
    lm = read_log(tmp_path / "mujoco")
    assert mj["steps"] == len(lm) == 1200
    assert lm["support_margin"].min() > 0.0
    lift = lm["lift_min"]
    assert (lift[np.isfinite(lift)] > 2e-3).mean() > 0.95
    assert lm["caged"].mean() > 0.99
    assert np.all(lm["candidates_ok"] > 0)
