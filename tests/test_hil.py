"""run_hil: the unchanged snake-controller binary on the MuJoCo plant (python/snakecpp/hil.py, docs/hil.md).

The binary talks Protocol 2.0 to the plant's emulated servos on a real pseudo-terminal and reads the plant's head pose
over NatNet on 127.0.0.1; these tests check that the loop closes through both and what the plant reports.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("mujoco")

from conftest import ROOT, installed_program  # noqa: E402
from snakecpp import _core  # noqa: E402
from snakecpp.hil import plant_columns, run_hil  # noqa: E402
from snakecpp.logs import read_log  # noqa: E402

TRACKING = ROOT / "examples" / "tracking.toml"
COUNT = 2 * math.pi / 4096  # one encoder count [rad]


@pytest.fixture(scope="module")
def lockstep_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("hil")
    summary = run_hil(TRACKING, out, seed=3, duration=12.0, progress=False,
                      controller=installed_program("snake-controller"))
    return out, summary


def test_run_hil_lockstep_finishes_section_v_start(lockstep_run):
    out, s = lockstep_run
    assert s["controller_exit"] == 0, (s["controller_message"], (out / "controller" / "stderr.txt").read_text())
    assert s["controller_cause"] == "finished"
    assert s["completed"] == 1 and s["steps_done"] == s["steps_planned"]
    assert s["timing"] == "lock-step"
    for f in ("config.toml", "log.csv", "controller.json", "faults.csv"):
        assert (out / "controller" / f).is_file(), f
    assert json.loads((out / "summary.json").read_text())["engine"] == "hil"
    ctl = read_log(out / "controller" / "log.csv")
    assert len(ctl) == s["steps_planned"]
    # The binary's run is Section V's: it tracks, on the physics' poses, to within what the MuJoCo campaign allows.
    assert s["max_true_position_error_after_settle"] < 0.02  # the MuJoCo campaigns' criterion
    assert s["steps_stopped"] == 0


def test_run_hil_lockstep_servos_report_the_physics(lockstep_run):
    """Every joint angle the binary read is the plant's joint angle of the same cycle, to the servo's resolution:
    the physics advanced exactly one period per Sync Write and was done before the next read."""
    out, s = lockstep_run
    a = s["alignment"]
    assert a["max_joint_mismatch_rad"] <= COUNT, a
    # Homing is the binary's first Sync Writes; the experiment's cycle 0 follows them.
    assert a["first_plant_row"] == a["homing_steps"], a
    p = s["plant"]
    assert p["sync_writes"] >= s["steps_planned"] + a["homing_steps"]
    assert p["step_wall_s"]["p99"] < _core.load_config(str(TRACKING)).dt, p
    # A read waits for the physics only after a cycle that computed long (the selections, every t_sigma = 2 s).
    assert p["reads_waited"] <= s["steps_planned"] / 40 + 1, p


def test_run_hil_head_pose_arrives_over_natnet(lockstep_run):
    """The head pose the binary logged came from the plant's NatNet stream: the physics' head plus the mocap noise
    (1 mm, 2 mrad by default) and the latency of the stream."""
    out, s = lockstep_run
    ctl = read_log(out / "controller" / "log.csv")
    plant = np.genfromtxt(out / "plant" / "log.csv", delimiter=",", names=True)
    assert list(plant.dtype.names) == plant_columns(9)
    off = s["alignment"]["first_plant_row"]
    m = len(ctl)
    dx = ctl["x_h"] - plant["x_true"][off:off + m]
    dy = ctl["y_h"] - plant["y_true"][off:off + m]
    assert np.max(np.hypot(dx, dy)) < 0.01
    assert s["plant"]["natnet_connects"] >= 1
    report = json.loads((out / "controller" / "controller.json").read_text())
    assert "natnet" in report["pose_source"]["name"], report["pose_source"]


def test_run_hil_real_time_finishes(tmp_path):
    s = run_hil(TRACKING, tmp_path, seed=1, duration=4.0, real_time=True, progress=False,
                controller=installed_program("snake-controller"))
    assert s["controller_exit"] == 0, s["controller_message"]
    assert s["timing"] == "real-time"
    assert s["alignment"]["max_joint_mismatch_rad"] < 0.05  # commands act within a chunk: not the same cycle
    assert s["plant"]["behind_s"] < 0.5


@pytest.mark.parametrize("kwargs, message", [
    ({"seed": -1}, "--seed = -1 is out of range"),
    ({"duration": 0.0}, "--duration = 0.0 is out of range"),
    ({"duration": math.nan}, "--duration = nan is out of range"),
])
def test_run_hil_refuses_bad_arguments(tmp_path, kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        run_hil(TRACKING, tmp_path, progress=False, **kwargs)


def test_run_hil_refuses_configs_it_cannot_run(tmp_path):
    with pytest.raises(ValueError, match=r"\[spatial\] config"):
        run_hil(ROOT / "examples" / "handcart.toml", tmp_path, progress=False)
    with pytest.raises(ValueError, match=r"\[object\]"):
        run_hil(ROOT / "examples" / "caging.toml", tmp_path, progress=False)
    with pytest.raises(FileNotFoundError, match="config file not found"):
        run_hil(tmp_path / "none.toml", tmp_path, progress=False)


def test_hil_cli_refuses_a_negative_seed(tmp_path):
    r = subprocess.run([sys.executable, "-m", "snakecpp", "hil", str(TRACKING), "--out", str(tmp_path),
                        "--seed", "-2"], capture_output=True, text=True)
    assert r.returncode == 2
    assert "--seed" in r.stderr and "need >= 0" in r.stderr


def test_campaign_with_engine_hil_records_the_binary_run(tmp_path):
    """engine = "hil" in a campaign: each run is snakecpp hil, with the campaign's seed and perturbations."""
    from snakecpp.campaign.runner import run

    spec = tmp_path / "hil.toml"
    spec.write_text(f'[campaign]\nconfigs = ["{TRACKING}"]\nengine = "hil"\nseeds = 1\nduration = 3.0\n\n'
                    '[perturb]\nfriction_scale = [0.9, 1.1]\n\n[criteria]\ncompleted = {min = 1}\n')
    assert run(spec, tmp_path / "out", workers=1, report=False) == 0
    rec = json.loads((tmp_path / "out" / "runs.jsonl").read_text().splitlines()[0])
    assert rec["status"] == "ok" and rec["engine"] == "hil", rec.get("error")
    m = rec["metrics"]
    assert m["engine"] == "hil" and m["completed"] == 1 and m["steps_done"] == 60
    assert "friction_scale" in m["resolved_config"]  # the plant got the perturbation
    assert rec["success"] is True
