"""``snakecpp calibrate`` and ``snake-calibrate`` end to end on synthetic Motive takes: recovery within 3 sigma,
honest sigma over seeds, the including config, the C++ binary, and clear errors for bad files."""
from __future__ import annotations

import math
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from snakecpp import _core, calibrate
from snakecpp.testing.synthetic_take import Truth, make_recording, write_config, z_scores

from conftest import file_size_limit, installed_program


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


def _recording(tmp_path, case: str, seed: int = 41):
    """A 30 s synthetic take, spoiled as issue 16 describes: the head body's Position X and Z columns swapped, the
    joint log 0.5 s late, or inf / nan / short rows in both files."""
    truth = Truth()
    mocap, joints = make_recording(tmp_path, truth, seed=seed, duration=30)
    config = write_config(tmp_path / "robot.toml", truth)
    lines = mocap.read_text().splitlines()
    data = next(i for i, l in enumerate(lines) if l.startswith("Frame,")) + 1
    j = joints.read_text().splitlines()
    if case == "head_x_z_swapped":
        for k in range(data, len(lines)):
            cells = lines[k].split(",")
            cells[6], cells[8] = cells[8], cells[6]  # the head's Position X and Position Z
            lines[k] = ",".join(cells)
    elif case == "joint_log_0.5s_late":
        j = [j[0]] + [",".join([f"{float(r.split(',')[0]) + 0.5:.6f}"] + r.split(",")[1:]) for r in j[1:]]
    elif case == "bad_rows":
        for k, cell, value in ((data + 10, 6, "inf"), (data + 20, 3, "nan"), (data + 40, 16, "-inf")):
            cells = lines[k].split(",")
            cells[cell] = value   # head Position X, head Rotation Y, tail Rotation X
            lines[k] = ",".join(cells)
        lines[data + 30] = ",".join(lines[data + 30].split(",")[:4])   # cut inside the head's columns
        j[5] = ",".join(j[5].split(",")[:1] + ["nan"] + j[5].split(",")[2:])
        j[6] = j[6].split(",")[0]                                     # the time alone
    mocap.write_text("\n".join(lines) + "\n")
    joints.write_text("\n".join(j) + "\n")
    return config, mocap, joints


def _snake_calibrate(config, mocap, joints, out, *extra):
    return subprocess.run([installed_program("snake-calibrate"), "--config", str(config), "--mocap", str(mocap),
                           "--joints", str(joints), "--out", str(out), *extra], capture_output=True, text=True,
                          timeout=300)


@pytest.mark.parametrize("case, cause", [
    ("head_x_z_swapped", "No time offset within +-1 s explains it"),
    ("joint_log_0.5s_late", "Probably a time offset between the joint log and the take"),
])
def test_a_fit_the_residuals_reject_writes_no_parameters_without_force(tmp_path, capsys, case, cause):
    """Issue 16: these used to write calib.toml with exit 0 and a warning at most. Both entry points now refuse
    (exit 3, nothing written, the probable cause named), and both take --force."""
    config, mocap, joints = _recording(tmp_path, case)
    out = tmp_path / "c.toml"
    args = ["--config", str(config), "--mocap", str(mocap), "--joints", str(joints), "--out", str(out), "--no-plot"]
    rc = calibrate.main(args)
    err = capsys.readouterr().err
    assert rc == 3, err
    assert not out.exists()
    assert "the residuals reject the fit: reduced chi^2 = " in err and "max_reduced_chi2 = 10" in err, err
    assert cause in err and "not written (--force writes it all the same)" in err, err
    if case == "joint_log_0.5s_late":
        # The search alternates shift and refit and stops where the refit no longer improves (docs/calibration.md):
        # near the shift, not on it (-0.45 s here); the chi^2 it reports there is what makes it the likely cause.
        m = re.search(r"with \[calibration\] time_offset = (\S+) s \(now 0 s\) the fit gives reduced chi\^2 = (\S+)\.",
                      err)
        assert m and abs(float(m.group(1)) + 0.5) <= 0.1, err
        chi2 = float(re.search(r"reduced chi\^2 = (\S+) is above", err).group(1))
        assert float(m.group(2)) < 0.1 * chi2, err
    out_c = tmp_path / "c_cpp.toml"
    p = _snake_calibrate(config, mocap, joints, out_c)
    assert p.returncode == 3, p.stderr
    assert not out_c.exists()
    assert cause in p.stderr and "not written (--force writes it all the same)" in p.stderr, p.stderr
    # --force: written, marked, and still exit 3.
    assert calibrate.main(args + ["--force"]) == 3
    assert "# WARNING: written with --force although the residuals reject the fit" in out.read_text()
    capsys.readouterr()
    p = _snake_calibrate(config, mocap, joints, out_c, "--force")
    assert p.returncode == 3, p.stderr
    assert "# WARNING: written with --force" in out_c.read_text()
    assert tomllib.loads(out_c.read_text())["calibration"]["reduced_chi2"] > 10


def test_dropped_input_rows_are_counted_and_printed(tmp_path, capsys):
    config, mocap, joints = _recording(tmp_path, "bad_rows")
    out = tmp_path / "c.toml"
    rc = calibrate.main(["--config", str(config), "--mocap", str(mocap), "--joints", str(joints), "--out", str(out),
                         "--no-plot"])
    printed = capsys.readouterr().out
    assert rc == 0
    line = "input rows dropped: take 3 with inf / nan cells, 1 short; joint log 2 skipped (blank or non-finite " \
           "yaw reading; 1 short)"
    assert line in printed, printed
    assert "# Input rows dropped: take 3 with inf / nan cells, 1 short; joint log 2 skipped" in out.read_text()
    r = calibrate.run_calibration(config, mocap, joints)
    assert r.input_drops == {"mocap_nonfinite_rows": 3, "mocap_short_rows": 1, "joint_skipped_rows": 2,
                             "joint_short_rows": 1, "total": 6}
    p = _snake_calibrate(config, mocap, joints, tmp_path / "c_cpp.toml")
    assert p.returncode == 0, p.stderr
    assert line in p.stdout, p.stdout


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


# --- one set of flags for the two entry points (issue 17) --------------------------------------------------------

def _help_entries(text: str) -> dict[str, tuple[str | None, str]]:
    """{flag: (metavar or None, help text with whitespace collapsed)} from a --help output, argparse's or
    snake-calibrate's: an entry starts with two spaces and a --flag (or `-h, --help`); indented lines after it are
    its help, wrapped."""
    entries: dict[str, tuple[str | None, str]] = {}
    current = None
    for line in text.splitlines():
        m = re.match(r"^  (?:-\w, )?(--[a-z-]+)(?: ([A-Z][\w.]*))?(?:\s{2,}(.*))?$", line)
        if m:
            current = m.group(1)
            entries[current] = (m.group(2), m.group(3) or "")
        elif current and re.match(r"^\s{4,}\S", line):
            metavar, words = entries[current]
            entries[current] = (metavar, (words + " " + line.strip()).strip())
        else:
            current = None
    return {k: (v[0], " ".join(v[1].split())) for k, v in entries.items()}


def _required(text: str) -> set[str]:
    """The flags the usage line does not bracket."""
    usage = text.split("\n\n")[0]
    return set(re.findall(r"--[a-z-]+", re.sub(r"\[[^\]]*\]", "", usage)))


def _doc_flags(page: str, heading_start: str) -> set[str]:
    heading = next(line for line in (ROOT / "docs" / page).read_text().splitlines()
                   if line.startswith(heading_start))
    return set(re.findall(r"--[a-z-]+", heading))


ROOT = Path(__file__).resolve().parents[1]


def test_the_two_calibrate_entry_points_take_the_same_flags():
    """snake-calibrate and snakecpp calibrate: the same flags, metavars, help (defaults included) and required ones;
    the Python command adds only the plot's two. docs/cli.md's headings list exactly these."""
    cpp = subprocess.run([installed_program("snake-calibrate"), "--help"], capture_output=True, text=True, timeout=60)
    py = subprocess.run([sys.executable, "-m", "snakecpp", "calibrate", "--help"], capture_output=True, text=True,
                        timeout=60)
    assert cpp.returncode == 0 and py.returncode == 0, cpp.stderr + py.stderr
    a, b = _help_entries(cpp.stdout), _help_entries(py.stdout)
    assert {"--config", "--mocap", "--joints", "--out", "--residuals", "--quiet", "--force"} <= set(a), cpp.stdout
    b.pop("--help")
    a.pop("--help", None)
    plot = {k: b.pop(k) for k in calibrate.PLOT_FLAGS}
    assert all(words for _, words in plot.values())
    assert a == b, f"snake-calibrate --help:\n{cpp.stdout}\nsnakecpp calibrate --help:\n{py.stdout}"
    assert _required(cpp.stdout) == _required(py.stdout) == {"--config", "--mocap", "--joints", "--out"}
    # The comparison sees a flag that one side has and the other has not.
    assert _help_entries(cpp.stdout + "  --extra X  an extra flag\n") != _help_entries(cpp.stdout)
    assert _doc_flags("cli.md", "## `snake-calibrate ") == set(a)
    assert _doc_flags("cli.md", "## `snakecpp calibrate ") == set(a) | set(calibrate.PLOT_FLAGS)


@pytest.mark.parametrize("argv, message", [
    (["--config", "r.toml", "--mocap", "t.csv", "--joints", "j.csv"], "--out is required"),
    (["--config", "r.toml", "--mocap", "t.csv", "--joints", "j.csv", "--out", "c.toml", "--bogus"],
     "unknown argument --bogus"),
    (["--config", "r.toml", "--mocap", "t.csv", "--joints", "j.csv", "--out"], "--out needs a value"),
])
def test_snake_calibrate_refuses_a_bad_command_line(argv, message, tmp_path):
    """Exit 2 with the usage, before any file is read; snakecpp calibrate (argparse) exits 2 naming the flag too."""
    p = subprocess.run([installed_program("snake-calibrate"), *argv], capture_output=True, text=True, timeout=60,
                       cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert f"snake-calibrate: error: {message}" in p.stderr and "usage: snake-calibrate" in p.stderr, p.stderr
    py = subprocess.run([sys.executable, "-m", "snakecpp", "calibrate", *argv], capture_output=True, text=True,
                        timeout=60, cwd=tmp_path)
    # argparse's own words (a stray flag is reported by the top-level parser), but the same status and the flag named.
    flag = message.split()[-1] if message.startswith("unknown") else message.split()[0]
    assert py.returncode == 2 and "error:" in py.stderr and flag in py.stderr, py.stderr


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_FSIZE and SIGXFSZ as on Linux")
@pytest.mark.parametrize("entry", ["snake-calibrate", "snakecpp calibrate"])
def test_a_full_disk_exits_2_naming_the_file_and_leaves_no_short_file(tmp_path, entry):
    """A write that fails part-way is an error naming the file and the reason, not a calibration: CALIB.toml and
    the residuals are each whole or absent, and a previous CALIB.toml stays whole (a short one would load as a
    config include without complaint)."""
    truth = Truth()
    mocap, joints = make_recording(tmp_path, truth, seed=41, duration=30)
    config = write_config(tmp_path / "robot.toml", truth)
    out, residuals = tmp_path / "calib.toml", tmp_path / "residuals.csv"
    argv = ([installed_program("snake-calibrate")] if entry == "snake-calibrate"
            else [sys.executable, "-m", "snakecpp", "calibrate", "--no-plot"])
    argv += ["--config", str(config), "--mocap", str(mocap), "--joints", str(joints), "--out", str(out),
             "--residuals", str(residuals)]
    previous = "# a previous calibration\n[calibration]\nlink_length = 0.07\n"
    # 20 kB holds CALIB.toml (about 1 kB) but not the residuals (one row per frame: about 300 kB): CALIB.toml is
    # written, the residuals are not, and the run says so.
    p = subprocess.run(argv, capture_output=True, text=True, preexec_fn=file_size_limit(20_000), timeout=300)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    assert f"cannot write {residuals}: writing it failed: File too large" in p.stderr, p.stderr
    assert not residuals.exists()
    assert [f.name for f in tmp_path.iterdir() if f.name.startswith("residuals")] == []
    assert "link_length" in tomllib.loads(out.read_text())["calibration"]
    # 100 bytes hold neither: the previous CALIB.toml stays as it was.
    out.write_text(previous)
    p = subprocess.run(argv, capture_output=True, text=True, preexec_fn=file_size_limit(100), timeout=300)
    assert p.returncode == 2, p.stderr
    assert f"cannot write {out}: writing it failed: File too large" in p.stderr, p.stderr
    assert out.read_text() == previous
    assert sorted(f.name for f in tmp_path.iterdir() if f.name.startswith("calib")) == ["calib.toml"]
