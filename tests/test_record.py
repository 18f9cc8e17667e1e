"""``snakecpp record`` (issue 15, item 4): a calibration take recorded from the robot's two wires, then calibrated.

The robot is a synthetic recording with a known truth (snakecpp.testing.synthetic_take), replayed from this process
on one clock: the emulated servos' positions follow its joint log (through the config's direction and zero_offset),
and a NatNet StreamServer sends its poses with a Motive-like latency, each frame stamped as captured at its time in
the take. ``snakecpp record`` runs against both; ``snakecpp calibrate`` on what it wrote must recover the truth within
3 sigma, as on the synthetic files themselves (tests/test_calib_cli.py). The bad arguments name the flag and range.
"""
from __future__ import annotations

import re
import signal
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

from snakecpp import _core
from snakecpp._core import dynamixel as dxl
from snakecpp.testing.synthetic_take import Truth, make_recording, write_config, z_scores

#: A servo's direction and zero offset in the config (slot order, 17 joints): the recorder must undo both.
DIRECTION = [1, -1] + [1] * 6 + [-1] + [1] * 7 + [-1]
ZERO = [0.1, 0.0, -0.05] + [0.0] * 13 + [-0.2]
#: Transmit minus mid-exposure of every streamed frame [s]: larger than Motive's few ms, so that a recorder that
#: timed poses at their arrival would put the two files 20 ms apart, which the calibration would show.
LATENCY = 0.020
BAUD = 1000000


def snakecpp(*args: str, timeout: float = 120, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snakecpp", *args], capture_output=True, text=True, timeout=timeout,
                          **kw)


class Replay:
    """The synthetic take on both wires, from one thread and one clock (time.monotonic is the recorder's
    CLOCK_MONOTONIC): at take time s, the servos read the joint log interpolated at s, and frame k, captured at
    t_k, is transmitted at t_k + LATENCY with stamps saying so."""

    def __init__(self, take: Path, joints: Path, truth: Truth, emu, server) -> None:
        self.emu, self.server = emu, server
        tk = _core.calib.read_motive_csv(str(take), "y", "snake_head", "snake_tail")
        self.t = np.asarray(tk.time)
        self.head = np.column_stack([tk.head.x, tk.head.y, tk.head.yaw])
        self.tail = np.column_stack([tk.tail.x, tk.tail.y, tk.tail.yaw])
        self.valid = np.asarray(tk.head.valid, bool) & np.asarray(tk.tail.valid, bool)
        log = np.loadtxt(joints, delimiter=",", skiprows=1)
        self.tj, self.q = log[:, 0], log[:, 1:]  # joint_1 .. joint_17, the robot's convention
        assert self.q.shape[1] == 2 * truth.n - 1
        self.stop = threading.Event()
        self.t0 = 0.0
        self.sent = 0

    def set_servos(self, s: float) -> None:
        for slot in range(self.q.shape[1]):
            joint = float(np.interp(s, self.tj, self.q[:, slot]))
            self.emu.set_position(slot + 1, ZERO[slot] + DIRECTION[slot] * joint)  # joint = dir * (servo - zero)

    def run(self) -> None:
        self.t0 = time.monotonic()
        k = 0
        while not self.stop.is_set() and k < len(self.t):
            self.server.serve_commands(0)
            s = time.monotonic() - self.t0
            self.set_servos(s)
            while k < len(self.t) and self.t[k] + LATENCY <= s:
                age = time.monotonic() - (self.t0 + self.t[k])  # the stamps: captured at t0 + t_k
                if self.valid[k]:
                    self.server.send_floor_poses(self.head[k].tolist(), self.tail[k].tolist(), age=age)
                else:  # Motive sends the frame with the bodies untracked
                    self.server.send_floor_poses([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], age=age, valid=False)
                self.sent += 1
                k += 1
            time.sleep(0.0005)


@pytest.fixture
def robot(tmp_path):
    """The synthetic take, its config (direction, zero_offset, the server's port), the emulated chain and the server."""
    truth = Truth()
    src = tmp_path / "synthetic"
    src.mkdir()
    take, joints = make_recording(src, truth, seed=5, duration=45.0)
    emu = dxl.Emulator(list(range(1, 2 * truth.n)), baud=BAUD, return_delay=0)
    server = _core.natnet.StreamServer(server="127.0.0.1", command_port=0, bodies=[("snake_head", 1), ("snake_tail", 2)],
                                       application="test_record")
    base = write_config(tmp_path / "base.toml", truth)
    cfg = tmp_path / "robot.toml"
    cfg.write_text(f'include = ["{base}"]\n\n[bus]\nport = "{emu.port}"\nbaud = {BAUD}\n'
                   f"ids = {list(range(1, 2 * truth.n))}\ndirection = {DIRECTION}\nzero_offset = {ZERO}\n"
                   f"latency_allowance = 0.05\n\n[mocap]\nserver = \"127.0.0.1\"\n"
                   f"command_port = {server.command_port}\nstartup_timeout = 5.0\n")
    yield truth, cfg, Replay(take, joints, truth, emu, server), emu
    emu.stop()


def test_record_then_calibrate_recovers_the_truth(robot, tmp_path):
    truth, cfg, replay, emu = robot
    duration = 30.0
    thread = threading.Thread(target=replay.run, daemon=True)
    thread.start()
    out = tmp_path / "take"
    try:
        t_start = time.monotonic()
        r = snakecpp("record", "--config", str(cfg), "--out", str(out), "--duration", str(duration))
        wall = time.monotonic() - t_start
    finally:
        replay.stop.set()
        thread.join(timeout=10)
    assert r.returncode == 0, r.stderr
    print(r.stderr.splitlines()[-1])
    assert "recorded 30.0 s (duration)" in r.stderr, r.stderr
    assert sum(1 for ln in r.stderr.splitlines() if ln.startswith("snake-bringup: t=")) >= duration - 2  # 1/s
    assert wall < duration + 10
    assert not any(st.torque for st in emu.states())  # torque off, and nothing turned it on

    take, joints = out / "take.csv", out / "joints.csv"
    rows_take = sum(1 for ln in take.read_text().splitlines()[8:] if ln.strip())  # 8 header rows
    rows_joints = sum(1 for ln in joints.read_text().splitlines()[1:] if ln.strip())
    print(f"recorded {rows_take} frames, {rows_joints} joint rows in {wall:.1f} s")
    summary = re.search(r"recorded .*take.csv (\d+) frames .*joints.csv (\d+) rows", r.stderr)
    assert summary and (int(summary[1]), int(summary[2])) == (rows_take, rows_joints), r.stderr  # what it says it wrote
    assert abs(rows_take - 120 * duration) <= 0.03 * 120 * duration, rows_take
    assert abs(rows_joints - 50 * duration) <= 0.05 * 50 * duration, rows_joints

    # The take reads as a Motive export; its times are the capture times: 1/120 s apart whatever the send jitter.
    rec = _core.calib.read_motive_csv(str(take), "y", "snake_head", "snake_tail")
    dt = np.diff(np.asarray(rec.time))
    frame_dt = dt[(dt > 0.5 / 120) & (dt < 1.5 / 120)]  # consecutive frames (a lost one doubles its step)
    assert len(frame_dt) > 0.95 * len(dt)
    jitter = np.abs(frame_dt - 1 / 120)  # what the arrival adds: a receive thread scheduled late on a loaded machine
    print(f"frame spacing: |dt - 1/120| median {1e6 * np.median(jitter):.0f} us, 99th percentile "
          f"{1e6 * np.quantile(jitter, 0.99):.0f} us, max {1e6 * np.max(jitter):.0f} us")
    assert np.median(jitter) < 3e-4 and np.quantile(jitter, 0.9) < 1e-3  # a loaded machine: 99th percentile 2.4 ms
    untracked = 1 - np.mean(np.asarray(rec.head.valid, bool))
    assert 0.01 < untracked < 0.04, untracked  # the synthetic take's 2 % of frames with a body occluded
    log = _core.calib.read_joint_log(str(joints), truth.n)
    assert log.layout == "joint" and log.skipped == 0
    assert np.min(np.asarray(rec.time)) >= 0 and np.min(np.asarray(log.t)) >= 0  # one clock, from the start

    cal_path = tmp_path / "calib.toml"
    c = snakecpp("calibrate", "--config", str(cfg), "--mocap", str(take), "--joints", str(joints), "--out",
                 str(cal_path), "--no-plot")
    assert c.returncode == 0, c.stderr
    cal = tomllib.loads(cal_path.read_text())["calibration"]
    z = z_scores(cal, truth)
    print("z-scores:", {k: round(v, 2) for k, v in z.items()})
    print("link_length error:", cal["link_length"] - truth.link_length, "reduced chi2:", cal["reduced_chi2"])
    assert len(z) == truth.n + 5
    # 4, not the 3 of the synthetic files' fixed seeds: here the window recorded and the timing vary from run to run
    # (14 honest z-scores exceed 3 somewhere in 4 % of runs, 4 in 0.1 %). Timing the poses at their arrival, 20 ms
    # late, gives |z| up to 20 on this take; 5 ms, up to 9.
    bad = {k: v for k, v in z.items() if abs(v) >= 4}
    assert not bad, bad
    assert abs(cal["link_length"] - truth.link_length) < 5e-4
    assert cal["reduced_chi2"] < 1.5


def test_bad_arguments_name_the_flag_and_the_range(tmp_path):
    cfg = write_config(tmp_path / "robot.toml", Truth())
    out = str(tmp_path / "take")
    for args, want in [(["--duration", "0"], "--duration 0 is out of range: need 0 < S <= 3600"),
                       (["--duration", "3601"], "--duration 3601 is out of range: need 0 < S <= 3600"),
                       (["--duration", "ten"], "--duration ten: need a number, 0 < S <= 3600"),
                       (["--duration", "5", "--joint-rate", "0.5"], "--joint-rate 0.5 is out of range: need 1 <= HZ <= 200"),
                       (["--duration", "5", "--joint-rate", "500"], "--joint-rate 500 is out of range: need 1 <= HZ <= 200"),
                       ([], "--duration is required for record")]:
        r = snakecpp("record", "--config", str(cfg), "--out", out, *args, timeout=30)
        assert r.returncode == 2 and f"snake-bringup: error: {want}" in r.stderr, (args, r.stderr)
    r = snakecpp("record", "--config", str(cfg), "--duration", "5", timeout=30)
    assert r.returncode == 2 and "--out is required for record" in r.stderr
    assert not (tmp_path / "take").exists()  # nothing was made


def test_an_existing_recording_is_not_overwritten(tmp_path):
    cfg = write_config(tmp_path / "robot.toml", Truth())
    (tmp_path / "take").mkdir()
    (tmp_path / "take" / "joints.csv").write_text("keep me\n")
    r = snakecpp("record", "--config", str(cfg), "--out", str(tmp_path / "take"), "--duration", "5", timeout=30)
    assert r.returncode == 2 and "joints.csv exists; a recording is never overwritten" in r.stderr, r.stderr
    assert (tmp_path / "take" / "joints.csv").read_text() == "keep me\n"


@pytest.fixture
def servos(tmp_path):
    truth = Truth()
    emu = dxl.Emulator(list(range(1, 2 * truth.n)), baud=BAUD, return_delay=0)
    yield truth, emu
    emu.stop()


def free_udp_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_stream_that_never_starts_is_an_error(servos, tmp_path):
    truth, emu = servos
    cfg = write_config(tmp_path / "robot.toml", truth,
                       extra=f'[bus]\nport = "{emu.port}"\nbaud = {BAUD}\nlatency_allowance = 0.05\n')
    cfg.write_text(cfg.read_text().replace("[mocap]\n", f"[mocap]\ncommand_port = {free_udp_port()}\n"
                                                          "startup_timeout = 1.0\n"))
    t0 = time.monotonic()
    r = snakecpp("record", "--config", str(cfg), "--out", str(tmp_path / "take"), "--duration", "5", timeout=30)
    assert r.returncode == 6, r.stderr
    assert "snake-bringup: error: NatNet: no server info from 127.0.0.1:" in r.stderr and "within 1" in r.stderr
    assert time.monotonic() - t0 < 5
    assert not (tmp_path / "take" / "take.csv").exists()  # no files for a take that did not start
    # A server that answers but sends no frame: the same error, after the connection.
    server = _core.natnet.StreamServer(server="127.0.0.1", command_port=0,
                                       bodies=[("snake_head", 1), ("snake_tail", 2)])
    cfg.write_text(re_port(cfg.read_text(), server.command_port))
    done = threading.Event()

    def serve() -> None:
        while not done.is_set():
            server.serve_commands(0.01)

    th = threading.Thread(target=serve, daemon=True)
    th.start()
    try:
        r = snakecpp("record", "--config", str(cfg), "--out", str(tmp_path / "take"), "--duration", "5", timeout=30)
    finally:
        done.set()
        th.join(timeout=5)
    assert r.returncode == 6, r.stderr
    assert "but no frame arrived within [mocap] startup_timeout = 1" in r.stderr, r.stderr


def re_port(text: str, port: int) -> str:
    return re.sub(r"command_port = \d+", f"command_port = {port}", text)


def test_sigint_ends_the_recording_with_complete_files(robot, tmp_path):
    truth, cfg, replay, emu = robot
    thread = threading.Thread(target=replay.run, daemon=True)
    thread.start()
    out = tmp_path / "take"
    try:
        p = subprocess.Popen([sys.executable, "-m", "snakecpp", "record", "--config", str(cfg), "--out", str(out),
                              "--duration", "60"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 20  # until about 3 s of joint rows are on disk
        while time.monotonic() < deadline and not (
                (out / "joints.csv").exists() and len((out / "joints.csv").read_text().splitlines()) > 150):
            time.sleep(0.1)
        p.send_signal(signal.SIGINT)
        stdout, stderr = p.communicate(timeout=20)
    finally:
        replay.stop.set()
        thread.join(timeout=10)
    assert p.returncode == 130, stderr
    assert "(signal)" in stderr and "snakecpp calibrate --config" in stdout
    take = _core.calib.read_motive_csv(str(out / "take.csv"), "y", "snake_head", "snake_tail")
    log = _core.calib.read_joint_log(str(out / "joints.csv"), truth.n)
    assert len(take.time) > 200 and len(log.t) > 100
    assert take.time[-1] < 10 and log.t[-1] < 10  # it ended when told, not at --duration
    for f in ("take.csv", "joints.csv"):
        assert (out / f).read_text().endswith("\n")  # the last row complete
