"""Section V and VI-A on the MuJoCo bench, side by side with the kinematic engine (slow: minutes).

The bounds are the measured values of docs/mujoco.md with a margin. Section V is the tail-ward reading of the paper's
angles (examples/tracking*.toml since commit 5e94466; the heading reading is examples/tracking_ring.toml): its
kinematic runs meet issue 2's criteria, and on MuJoCo what is asserted is what the bench shows: tracking in the
first 50 s and the joints within the limit. What a run does after its slip bursts is one sample of a chaotic
outcome (docs/mujoco.md, "Sensitivity") and is not asserted: only what held in every measured run is.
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
    kin = experiment.simulate(config, tmp_path / "kinematic", engine="kinematic", progress=False).summary
    mj = experiment.simulate(config, tmp_path / "mujoco", engine="mujoco", progress=False).summary
    return kin, mj, read_log(tmp_path / "kinematic"), read_log(tmp_path / "mujoco")


def test_section_v_paper_config_on_mujoco(tmp_path):
    # The paper's settings (t_p = t_k) on Section V read tail-ward (examples/tracking_paper.toml since 5e94466).
    # Measured (docs/mujoco.md, bench/studies/mujoco_report.py, seed 0; seed 1 in brackets): kinematic 0.1 mm, max |phi|
    # 1.11 rad, no stop; MuJoCo 9.4 (8.7) mm max / 1.58 (1.60) mm rms from 5 to 50 s, max |phi| 1.30 (1.13) rad,
    # then a slip burst at 50-56 s, eq. (20) latches at 56.4 (61.45) s and the robot stands still to the end:
    # 53 (12) % of the steps stopped, 297 (212) mm error at the end.
    kin, mj, lk, lm = _run_both(EXAMPLES / "tracking_paper.toml", tmp_path)
    assert mj["engine"] == "mujoco" and mj["steps"] == kin["steps"] == len(lm) == 2400
    assert set(lk.columns) - {"x_com", "y_com"} <= set(lm.columns)
    for c in ("slip", "slip_mean", "lift_min", "ground_max", "support_margin", "x_true", "y_true", "theta_true"):
        assert c in lm
    t = lm["t"]
    limit = kin["joint_limit"]
    # Ideal kinematics meets issue 2's criteria on this reading (tests/test_paper_experiment.py has the details).
    assert kin["max_position_error_after_settle"] < 1e-3
    assert kin["max_abs_phi"] < limit and kin["fraction_stopped"] == 0.0
    window = (t >= 5.0) & (t < 50.0)
    e = lm.errors[window][:, [0, 1, 3, 4]]
    assert np.abs(e).max() < 0.025
    assert np.sqrt(np.mean(e ** 2)) < 0.005
    assert not lm["stopped"][window].any()
    # Slip in steady steps is sub-mm/s (0.34 mm/s median); mode switches give short peaks (tens of mm/s).
    assert np.median(lm["slip_mean"][window]) < 1e-3
    # The mocap noise reaches the controller: logged head minus physics head ~ 1 mm rms (0.99 mm).
    noise = np.concatenate([lm["x_h"] - lm["x_true"], lm["y_h"] - lm["y_true"]])
    assert 0.5e-3 < np.std(noise) < 1.5e-3
    # Lifted wheels are up in the steps of the window (99 %; mode switches take a step or two).
    assert (lm["lift_min"][window] > 2e-3).mean() > 0.9
    # On this reading the joints stay within the controller's limit on MuJoCo too, until the slip bursts (max 1.10-
    # 1.13 rad before 50 s in all four runs of docs/mujoco.md, "Sensitivity").
    assert np.abs(lm.phi[t < 50.0]).max() < limit
    # After the slip bursts (from about 50 s) one run is one sample: 1e-12 rad in one initial joint angle moves how
    # it ends (docs/mujoco.md, "Sensitivity"). Nothing after the bursts is asserted here; the campaigns give the
    # rates over seeds.


def test_section_v_default_config_on_mujoco(tmp_path):
    # examples/tracking.toml (predictive selection, reselect_on_stop) on Section V read tail-ward. Since 17 Dec the
    # example has K_p = 1.5 and eq. (20) scales (docs/robustness.md: 28 of 30 seeds within 20 mm after 5 s, no stop);
    # the numbers below are of its K_p = 4 version with the paper's stop, which the assertions were written for.
    # Measured (docs/mujoco.md, bench/studies/mujoco_report.py, seed 0; seeds 1-3 in brackets): kinematic 0.03 mm, max |phi| 0.92
    # rad, no stop; MuJoCo 19.4 (11.5, 11.0, 10.3) mm max / 3.28 (2.04, 1.70, 1.77) mm rms from 5 to 50 s with no
    # stop; slip bursts after 70 s; the first stop at 95.7 (110.75, 112.25, none) s, and from 100 s eq. (20) holds
    # for good: no candidate is within u_lim any more, so reselect_on_stop has nothing to select (155 mm at the end;
    # 115, 84, 2.2 mm). max |phi| 1.27 (1.17, 1.77, 0.98) rad: seed 2 passes pi/2 for 157 steps.
    kin, mj, lk, lm = _run_both(EXAMPLES / "tracking.toml", tmp_path)
    assert mj["steps"] == kin["steps"] == len(lm) == 2400
    t = lm["t"]
    limit = kin["joint_limit"]
    assert kin["max_position_error_after_settle"] < 1e-3
    assert kin["max_abs_phi"] < limit and kin["fraction_stopped"] == 0.0
    window = (t >= 5.0) & (t < 50.0)
    e = lm.errors[:, [0, 1, 3, 4]]
    assert np.abs(e[window]).max() < 0.025
    assert np.sqrt(np.mean(e[window] ** 2)) < 0.005
    assert np.median(lm["slip_mean"][window]) < 1e-3  # measured 0.45 mm/s
    assert not lm["stopped"][window].any()
    assert np.abs(lm.phi[t < 50.0]).max() < limit  # 0.87-0.95 rad in the four runs of docs/mujoco.md, "Sensitivity"
    # After the slip bursts (from about 70 s) one run is one sample (docs/mujoco.md, "Sensitivity"): nothing after
    # them is asserted here; the campaigns give the rates over seeds.


def test_section_vi_a_caging_transport_on_mujoco(tmp_path):
    config = EXAMPLES / "caging.toml"
    assert "[object]" in config.read_text()  # the example carries its cylinder (radius 5 cm, 0.2 kg)
    kin, mj, lk, lm = _run_both(config, tmp_path)
    assert {"x_obj", "y_obj", "caged"} <= set(lm.columns)
    report = __import__("json").loads((tmp_path / "mujoco" / "mujoco.json").read_text())
    # Since 25 Dec caging.toml is the robust default with the object at the pushing wall (docs/robustness.md,
    # "Caging on physics": over 30 perturbed seeds caged in all, within 30 mm in all, carried 0.343-0.411 m with the
    # object at its x, y; set down against the body as it stands, caged in all, within 30 mm in 29, carried
    # 0.382-0.418 m); the bounds below hold for both. With the paper's settings and the object in the middle of the U, it was
    # measured in 16 runs that differ by 1e-12 rad in one initial joint angle or by the controller's rounding
    # (docs/mujoco.md, "Sensitivity"): caged in every step of all 16; carried 0.22-0.31 m towards -x (the target
    # moves the body 0.4 m), sideways at most 27 mm where we looked. The input constraint is active in 18-46 % of the steps, and
    # its on/off decisions make the rest of a run depend on the last bit: max position error 19-210 mm (median 23
    # mm for the old build, 54 mm for this one), max |phi| 0.94-1.80 rad. Those are asserted nowhere; they are
    # the open point of docs/mujoco.md. The kinematic engine's run: 13.6 mm (old build), 12.3 mm (this one).
    assert lm["caged"].mean() > 0.99
    start, end = report["object"]["start"], report["object"]["end"]
    assert start[0] - end[0] > 0.15
    assert abs(end[1] - start[1]) < 0.1
    assert kin["max_position_error_after_settle"] < 0.03


def test_support_margin_filter_keeps_the_body_on_its_wheels(tmp_path):
    # Section VI-A with [modes] min_support_margin = 0.01 along the predicted hold: measured (docs/mujoco.md, seeds
    # 0-2) the mode in force kept 52-61 mm of margin and every lifted pair was above 2 mm in 99-100 % of the steps;
    # without the filter the margin fell to -46 mm and a lifted pair touched down in 15-19 % of the steps.
    config = tmp_path / "caging_margin.toml"
    config.write_text(f'include = ["{EXAMPLES / "caging.toml"}"]\n\n[modes]\nmin_support_margin = 0.01\n'
                      "support_margin_predict = true\n")
    mj = experiment.simulate(config, tmp_path / "mujoco", engine="mujoco", progress=False).summary
    lm = read_log(tmp_path / "mujoco")
    assert mj["steps"] == len(lm) == 1200
    assert lm["support_margin"].min() > 0.0
    lift = lm["lift_min"]
    assert (lift[np.isfinite(lift)] > 2e-3).mean() > 0.95
    assert lm["caged"].mean() > 0.99
    assert np.all(lm["candidates_ok"] > 0)


def test_frames_are_time_stamped_and_end_with_the_final_state(tmp_path):
    """[engine] frames_every: a frame every S seconds from t = 0 and one of the final state, each with its
    caption (time stamp and scale) drawn into the bottom-left corner and nowhere else."""
    from snakecpp.mujoco.render import caption, frame_caption

    out = tmp_path / "frames"
    experiment.simulate(EXAMPLES / "tracking.toml", out, engine="mujoco", progress=False,
                        overrides={"control.duration": 1.0, "engine.frames_every": 0.5,
                                   "engine.frame_width": 160, "engine.frame_height": 120})
    assert sorted(p.name for p in (out / "frames").iterdir()) == [
        "frame_00000.png", "frame_00010.png", "frame_00020.png"]   # 0 s, 0.5 s, and the end state after step 19
    assert frame_caption(12.5) == "t = 12.50 s   floor squares 10 cm"
    plain = np.full((120, 160, 3), 128, np.uint8)
    stamped = caption(plain, frame_caption(0.5))
    changed = np.argwhere((stamped != plain).any(axis=2))
    assert changed.size and changed[:, 0].min() > 120 // 2 and changed[:, 1].max() < 160 * 0.9
