"""``snakecpp calibrate`` and ``snake-calibrate`` end to end on synthetic Motive takes: recovery within 3 sigma,
honest sigma over seeds, the including config, the C++ binary, and clear errors for bad files."""
from __future__ import annotations

import math
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from snakecpp import _core, calibrate
from snakecpp.testing.synthetic_take import Truth, make_recording, write_config, z_scores


@pytest.fixture(scope="module")
def take(tmp_path_factory):
    d = tmp_path_factory.mktemp("take")
    truth = Truth()
    mocap, joints = make_recording(d, truth, seed=21)
    config = write_config(d / "robot.toml", truth)
    return d, truth, config, mocap, joints


def test_recovers_truth_within_three_sigma_and_plots(take, capsys):
    d, truth, config, mocap, joints = take
    out = d / "calib.toml"
    rc = calibrate.main(["--config", str(config), "--mocap", str(mocap), "--joints", str(joints), "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    cal = tomllib.loads(out.read_text())["calibration"]
    z = z_scores(cal, truth)
    assert len(z) == truth.n + 5  # everything but the two gauge yaws
    bad = {k: v for k, v in z.items() if abs(v) >= 3}
    assert not bad, bad
    assert cal["head_body_sigma"][2] == 0 and cal["tail_body_sigma"][2] == 0  # the gauge, held
    assert cal["head_body"][2] == truth.head_body[2]
    assert abs(cal["link_length"] - truth.link_length) < 3e-4
    assert cal["residual_rms_position"] < 0.3 * cal["residual_rms_position_initial"]
    assert 0.85 < cal["reduced_chi2"] < 1.15
    # 2 % of frames have a body occluded; a 50 Hz sample needs both bracketing 120 Hz frames tracked.
    assert 0.02 * 2999 < cal["frames_dropped"] < 0.07 * 2999
    assert cal["frames_used"] + cal["frames_dropped"] == 2999
    png = d / "calib_residuals.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20000
    printed = capsys.readouterr().out
    assert "link_length = " in printed and "held (gauge included): head_body[2], tail_body[2]" in printed


def test_cpp_binary_gives_the_same_result(take):
    d, truth, config, mocap, joints = take
    exe = Path(sys.executable).parent / "snake-calibrate"
    if not exe.exists():
        exe = Path(shutil.which("snake-calibrate") or "snake-calibrate")
    assert exe.exists(), "snake-calibrate is not installed next to the Python interpreter"
    out_c = d / "calib_cpp.toml"
    res = d / "residuals.csv"
    p = subprocess.run([str(exe), "--config", str(config), "--mocap", str(mocap), "--joints", str(joints), "--out",
                        str(out_c), "--residuals", str(res)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    out_py = d / "calib_py.toml"
    assert calibrate.main(["--config", str(config), "--mocap", str(mocap), "--joints", str(joints), "--out",
                           str(out_py), "--no-plot", "--quiet"]) == 0
    a = tomllib.loads(out_c.read_text())["calibration"]
    b = tomllib.loads(out_py.read_text())["calibration"]
    assert a.keys() == b.keys()
    for k in ("link_length", "yaw_offsets", "head_body", "tail_body", "link_length_sigma", "yaw_offsets_sigma"):
        np.testing.assert_allclose(a[k], b[k], rtol=1e-9, atol=1e-12, err_msg=k)
    r = np.genfromtxt(res, delimiter=",", names=True)
    assert len(r) == a["frames_used"]
    assert math.isclose(np.sqrt(np.mean(r["final_yaw"] ** 2)), a["residual_rms_yaw"], rel_tol=1e-6)


def test_a_config_can_include_the_result(take):
    d, truth, config, mocap, joints = take
    out = d / "calib_inc.toml"
    assert calibrate.main(["--config", str(config), "--mocap", str(mocap), "--joints", str(joints), "--out",
                           str(out), "--no-plot", "--quiet"]) == 0
    first = tomllib.loads(out.read_text())["calibration"]
    inc = d / "robot_inc.toml"
    inc.write_text(config.read_text().replace("[calibration]\n", "[calibration]\nmin_frames = 200\n")
                   .replace("head_body = [0.0, 0.0", "#").replace("tail_body = [0.0, 0.0", "#")
                   .replace("[robot]", 'include = ["calib_inc.toml"]\n[robot]'))
    s = _core.calib.calibration_samples(str(inc), str(mocap), str(joints))
    assert s.config.link_length == first["link_length"]  # the result is the next initial guess
    assert s.config.min_frames == 200  # the including file's own keys still apply
    np.testing.assert_array_equal(s.config.yaw_offsets, first["yaw_offsets"])
    again = calibrate.run_calibration(inc, mocap, joints)
    assert again.initial.link_length == first["link_length"]
    assert abs(again.estimate.link_length - first["link_length"]) < 0.01 * first["link_length_sigma"]
    assert again.rms_position_initial == pytest.approx(again.rms_position, rel=1e-3)


def test_example_config_runs_and_a_wrong_gauge_value_warns(tmp_path, capsys):
    """examples/robot_calib.toml parses and fits; a rigid body yaw off by more than the offset bound is flagged."""
    truth = Truth()
    mocap, joints = make_recording(tmp_path, truth, seed=8, duration=20, head_name="head", tail_name="tail")
    example = Path(__file__).resolve().parents[1] / "examples" / "robot_calib.toml"
    rc = calibrate.main(["--config", str(example), "--mocap", str(mocap), "--joints", str(joints), "--out",
                         str(tmp_path / "c.toml"), "--no-plot", "--quiet"])
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    assert "warning" not in captured.err
    cal = tomllib.loads((tmp_path / "c.toml").read_text())["calibration"]
    assert cal["residual_rms_position"] < 3e-3
    # The example holds both bodies' yaws at 0 while the truth is 0.04 / -0.03 rad: the gauge moves that into the
    # first and last offsets (docs/calibration.md, "Gauge"), exactly.
    assert abs(cal["yaw_offsets"][0] - (truth.yaw_offsets[0] - truth.head_body[2])) < 4 * cal["yaw_offsets_sigma"][0]
    bad = write_config(tmp_path / "bad.toml", truth, head_name="head", tail_name="tail").read_text()
    bad = bad.replace(f"head_body = [0.0, 0.0, {truth.head_body[2]!r}]", "head_body = [0.0, 0.0, 0.7]")
    (tmp_path / "bad.toml").write_text(bad)
    rc = calibrate.main(["--config", str(tmp_path / "bad.toml"), "--mocap", str(mocap), "--joints", str(joints),
                         "--out", str(tmp_path / "c2.toml"), "--no-plot", "--quiet"])
    err = capsys.readouterr().err
    assert rc == 0
    assert "warning: yaw_offsets[0] = " in err and "stopped at its bound" in err, err
    assert "# WARNING: yaw_offsets[0]" in (tmp_path / "c2.toml").read_text()


def test_our_log_csv_is_accepted_as_the_joint_log(take, tmp_path):
    """The controller's log.csv layout (t, ..., phi_0..phi_{n-1}, u_..., mode, grounded, ...) gives the same fit."""
    d, truth, config, mocap, joints = take
    rows = joints.read_text().splitlines()
    n = truth.n
    cols = ["t", "x_h", "y_h", "theta_h"] + [f"e_{i}" for i in range(6)] + [f"phi_{i}" for i in range(n)] + \
        [f"u_{i}" for i in range(n)] + ["mode", "grounded", "status"]
    out = [",".join(cols)]
    for r in rows[1:]:
        v = r.split(",")
        yaw = v[1::2]  # joint_1, joint_3, ...: the odd (yaw) joints
        out.append(",".join([v[0], "0.1", "0.2", "3.1"] + ["0"] * 6 + yaw + ["0"] * n + ["7", "110011001", "ok"]))
    log = tmp_path / "log.csv"
    log.write_text("\n".join(out) + "\n")
    a = calibrate.run_calibration(config, mocap, joints)
    b = calibrate.run_calibration(config, mocap, log)
    assert _core.calib.read_joint_log(str(log), n).layout == "phi"
    assert b.frames_used == a.frames_used
    np.testing.assert_allclose(b.estimate.yaw_offsets, a.estimate.yaw_offsets, atol=1e-12)
    assert b.estimate.link_length == pytest.approx(a.estimate.link_length, rel=1e-12)


def test_snakecpp_calibrate_console_script(take, tmp_path):
    """The installed `snakecpp calibrate` (the lead's CLI hooking calibrate.add_parser) runs the same fit."""
    d, truth, config, mocap, joints = take
    exe = Path(sys.executable).parent / "snakecpp"
    assert exe.exists(), "the snakecpp console script is not installed next to the Python interpreter"
    out = tmp_path / "c.toml"
    p = subprocess.run([str(exe), "calibrate", "--config", str(config), "--mocap", str(mocap), "--joints",
                        str(joints), "--out", str(out), "--no-plot"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    cal = tomllib.loads(out.read_text())["calibration"]
    assert all(abs(z) < 3 for z in z_scores(cal, truth).values())


def test_robust_loss_rejects_mislabelled_frames(tmp_path):
    """1 % of frames with the tail body 5 cm off (a marker swap): Huber keeps the fit within 3 sigma, no loss not."""
    truth = Truth()
    mocap, joints = make_recording(tmp_path, truth, seed=31, duration=40)
    lines = mocap.read_text().splitlines()
    axis = next(i for i, l in enumerate(lines) if l.startswith("Frame,"))
    rng = np.random.default_rng(0)
    for k in range(axis + 1, len(lines)):
        if rng.random() < 0.01:
            cells = lines[k].split(",")
            if cells[20]:  # the tail's Position X [mm]
                cells[20] = f"{float(cells[20]) + 50.0:.6f}"
                lines[k] = ",".join(cells)
    mocap.write_text("\n".join(lines) + "\n")
    worst = {}
    for loss in ("huber", "none"):
        config = write_config(tmp_path / f"robot_{loss}.toml", truth, extra=f'loss = "{loss}"\n')
        r = calibrate.run_calibration(config, mocap, joints)
        worst[loss] = max(abs(z) for z in z_scores(r, truth).values())
    assert worst["huber"] < 3, worst
    assert worst["none"] > 2 * worst["huber"], worst


def _bad(tmp_path, capsys, config, mocap, joints):
    rc = calibrate.main(["--config", str(config), "--mocap", str(mocap), "--joints", str(joints), "--out",
                         str(tmp_path / "c.toml"), "--no-plot"])
    return rc, capsys.readouterr().err


@pytest.mark.parametrize("case, expected", [
    ("missing_column", 'has no Rotation W column'),
    ("unknown_body", 'unknown rigid body "head"'),
    ("wrong_units", 'Length Units = "Feet" is not supported'),
    ("mm_as_metres", "wrong units?"),
    ("too_few_frames", "too few usable frames: "),
    ("all_occluded", 'rigid body "snake_tail" is occluded in every one of the'),
    ("no_overlap", "does not overlap the mocap take"),
    ("missing_joint", "missing column joint_17"),
    ("degrees", "must be radians"),
])
def test_bad_files_name_the_problem(tmp_path, capsys, case, expected):
    truth = Truth()
    mocap, joints = make_recording(tmp_path, truth, seed=3, duration=4)
    config = write_config(tmp_path / "robot.toml", truth)
    lines = mocap.read_text().splitlines()
    axis = next(i for i, l in enumerate(lines) if l.startswith("Frame,"))
    if case == "missing_column":
        cells = lines[axis].split(",")
        cells[5] = "Q"  # the head's Rotation W
        lines[axis] = ",".join(cells)
    elif case == "unknown_body":
        config = write_config(tmp_path / "robot.toml", truth, head_name="head")
    elif case == "wrong_units":
        lines[0] = lines[0].replace("Millimeters", "Feet")
    elif case == "mm_as_metres":
        lines[0] = lines[0].replace("Millimeters", "Meters")
    elif case == "too_few_frames":
        config = write_config(tmp_path / "robot.toml", truth, extra="min_frames = 500\n")
    elif case == "all_occluded":
        for k in range(axis + 1, len(lines)):
            cells = lines[k].split(",")
            cells[16:30] = [""] * 14  # the tail's 14 columns
            lines[k] = ",".join(cells)
    elif case == "no_overlap":
        j = joints.read_text().splitlines()
        j = [j[0]] + [",".join([f"{float(r.split(',')[0]) + 1000:.6f}"] + r.split(",")[1:]) for r in j[1:]]
        joints.write_text("\n".join(j) + "\n")
    elif case == "missing_joint":
        joints.write_text(joints.read_text().replace("joint_17", "joint_x"))
    elif case == "degrees":
        j = joints.read_text().splitlines()
        cells = j[5].split(",")
        cells[1] = "30.0"
        j[5] = ",".join(cells)
        joints.write_text("\n".join(j) + "\n")
    mocap.write_text("\n".join(lines) + "\n")
    rc, err = _bad(tmp_path, capsys, config, mocap, joints)
    assert rc == 2
    assert expected in err, err


@pytest.mark.slow
def test_sigma_is_honest_over_seeds(tmp_path):
    """Coverage: over independent noise draws the z-scores of all parameters have RMS close to 1."""
    truth = Truth()
    config = write_config(tmp_path / "robot.toml", truth)
    zs = []
    for seed in range(8):
        mocap, joints = make_recording(tmp_path, truth, seed=1000 + seed, duration=30)
        r = calibrate.run_calibration(config, mocap, joints)
        zs += list(z_scores(r, truth).values())
    zs = np.asarray(zs)
    rms = float(np.sqrt(np.mean(zs ** 2)))
    assert len(zs) == 8 * (truth.n + 5)
    assert 0.75 < rms < 1.3, rms
    assert np.mean(np.abs(zs) < 3) > 0.97
    assert np.max(np.abs(zs)) < 4.5
