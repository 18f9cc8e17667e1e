"""The installed `snake-controller` binary: arguments, the emulated run against `snakecpp simulate`, the real-time
loop on the standalone emulator's pseudo-terminal, and SIGINT / SIGTERM.

Fault injection (every emulator fault, stale pose, joint limit) is in test_snake_controller_faults.py.
"""
from __future__ import annotations

import csv
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import EXAMPLES, installed_program

#: Exit codes of snake-controller (docs/firmware.md, "Exit codes").
EXIT = {"finished": 0, "usage": 2, "start_refused": 3, "bus_fault": 4, "servo_lost": 5, "hardware_error": 6,
        "missed_deadlines": 7, "stale_pose": 8, "joint_limit": 9, "bad_command": 10, "log_error": 11,
        "wrong_model": 12, "homing_failed": 13, "pose_source": 14, "watchdog_expired": 15, "sigint": 130,
        "sigterm": 143}


binary = installed_program  # the installed snake-controller (test_mocap_udp.py imports it from here)


def paper_config(tmp: Path, name: str = "cfg.toml", duration: float | None = None, extra: str = "") -> Path:
    """A copy of examples/tracking_paper.toml, optionally cut to `duration` seconds, plus `extra` TOML."""
    text = (EXAMPLES / "tracking_paper.toml").read_text()
    if duration is not None:
        text = text.replace("[control]\n", f"[control]\nduration = {duration}\n", 1)
    path = tmp / name
    path.write_text(text + "\n" + extra)
    return path


def run_controller(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([binary("snake-controller"), *args], capture_output=True, text=True, timeout=timeout)


def read_rows(path: Path) -> tuple[list[str], list[list[str]]]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def check_safe_stop(out: Path, steps_done: int | None = None) -> dict:
    """controller.json of an emulated run: every present servo has torque off and velocity 0, an absent one was
    stopped by its watchdog; log.csv holds one complete row per step done. Returns the json."""
    res = json.loads((out / "controller.json").read_text())
    servos = res["emulator"]["servos"]
    assert len(servos) == 17
    for s in servos:
        assert s["velocity_rad_s"] == 0.0, s
        if s["present"]:
            assert not s["torque"], s
            assert s["goal_velocity"] == 0 or s["mode"] == 3, s
        else:
            assert s["watchdog_error"], s
    header, rows = read_rows(out / "log.csv")
    assert len(rows) == (res["steps_done"] if steps_done is None else steps_done)
    for k, row in enumerate(rows):
        assert len(row) == len(header), f"row {k} is incomplete"
        assert float(row[0]) == pytest.approx(k * res["dt"], abs=1e-6)
    return res


class StandaloneEmulator:
    """`snake-dxl-emulator ARGS` in real time; `.path` is its pty."""

    def __init__(self, *args: str, prefix: list[str] | None = None):
        self.proc = subprocess.Popen([*(prefix or []), binary("snake-dxl-emulator"), *args], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        self.path = self.proc.stdout.readline().strip()
        if not self.path.startswith("/dev/"):
            self.close()
            raise RuntimeError(f"snake-dxl-emulator printed {self.path!r}, not a device path")

    def close(self) -> str:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.proc.stderr.read() if self.proc.stderr else ""


def initial_positions() -> list[str]:
    """--position arguments that put the standalone emulator's yaw servos in the paper's phi(0) (default map)."""
    a = math.pi / 6
    phi = [a, -a, -a, 0, 0, a, a, 0, 0]
    return [arg for i, p in enumerate(phi) for arg in ("--position", f"{2 * i + 1}={p}")]


# ---- arguments -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("args, words", [
    (["--emulate", "--out", "X"], ["--config is required"]),
    (["--config", "C", "--emulate"], ["--out is required"]),
    (["--config", "C", "--out", "X", "--baud", "123"], ["--baud 123", "4000000", "57600"]),
    (["--config", "C", "--out", "X", "--no-realtime"], ["--no-realtime needs --emulate"]),
    (["--config", "C", "--out", "X", "--emulate", "--port", "/dev/null"], ["--port and --emulate"]),
    (["--config", "C", "--out", "X", "--fault", "drop=0.1"], ["--fault needs --emulate"]),
    (["--config", "C", "--out", "X", "--emulate", "--fault", "drop=2"], ["--fault", "drop=P"]),
    (["--config", "C", "--out", "X", "--frobnicate"], ["unknown argument '--frobnicate'"]),
    (["--config", "C", "--out"], ["--out needs a value"]),
])
def test_bad_arguments_name_the_flag(args, words):
    r = run_controller(*args)
    assert r.returncode == EXIT["usage"], r.stderr
    for w in words:
        assert w in r.stderr, r.stderr
    assert "usage: snake-controller" in r.stderr


def test_bad_config_names_the_key(tmp_path):
    cfg = paper_config(tmp_path, extra="[bus]\nbaud = 1234567\n")
    r = run_controller("--config", str(cfg), "--emulate", "--no-realtime", "--out", str(tmp_path / "o"))
    assert r.returncode == EXIT["usage"]
    assert "[bus] baud = 1234567 is not an XH430 rate" in r.stderr
    cfg = paper_config(tmp_path, extra="[mocap]\nsource = \"motive\"\n")
    r = run_controller("--config", str(cfg), "--emulate", "--no-realtime", "--out", str(tmp_path / "o"))
    assert r.returncode == EXIT["usage"]
    assert "[mocap] source" in r.stderr and "simulated" in r.stderr
    r = run_controller("--config", str(tmp_path / "nope.toml"), "--emulate", "--out", str(tmp_path / "o"))
    assert r.returncode == EXIT["usage"] and "not found" in r.stderr


def test_missing_device_refuses_to_start(tmp_path):
    cfg = paper_config(tmp_path, duration=1.0)
    r = run_controller("--config", str(cfg), "--port", str(tmp_path / "ttyNONE"), "--out", str(tmp_path / "o"))
    assert r.returncode == EXIT["start_refused"], r.stderr
    assert "cannot open the bus" in r.stderr and "ttyNONE" in r.stderr


# ---- the emulated run against the kinematic simulator ----------------------------------------------------------

def test_emulated_paper_run_tracks_like_simulate(tmp_path):
    """The paper's whole 120 s experiment on the emulated bus in virtual time, against `snakecpp simulate` (the
    paper's method: the selection in the cycle, as examples/tracking_paper.toml sets it)."""
    from snakecpp.logs import read_log

    cfg = EXAMPLES / "tracking_paper.toml"
    fw_out, sim_out = tmp_path / "fw", tmp_path / "sim"
    t0 = time.perf_counter()
    r = run_controller("--config", str(cfg), "--emulate", "--no-realtime", "--quiet", "--out", str(fw_out))
    wall = time.perf_counter() - t0
    assert r.returncode == EXIT["finished"], r.stderr
    subprocess.run([sys.executable, "-m", "snakecpp", "simulate", str(cfg), "--out", str(sim_out), "--quiet"],
                   check=True, capture_output=True, timeout=300)
    res = check_safe_stop(fw_out)
    assert res["steps_done"] == res["steps_planned"] == 2400
    assert res["selection"]["timing"] == "in_cycle" and res["selection"]["jobs"] == 0
    fw_h, _ = read_rows(fw_out / "log.csv")
    sim_h, _ = read_rows(sim_out / "log.csv")
    assert fw_h == sim_h, "log.csv columns differ from snakecpp simulate"
    fw, sim = read_log(fw_out), read_log(sim_out)
    assert len(fw) == len(sim) == 2400
    np.testing.assert_allclose(fw["t"], sim["t"])
    e_fw, e_sim = fw.errors, sim.errors
    pos = [0, 1, 3, 4]
    # Both runs select the same modes for the first 13 selections (measured: they part at t = 26 s) and there the
    # firmware tracks like the simulator within the servo model (velocity steps of 0.024 rad/s, encoder steps of
    # 1.5 mrad; measured gaps 1.4 mm, 0.063 rad in phi). Later the modes part, as any two runs with different
    # rounding may where two candidates' J are close, but the firmware run still tracks (docs/firmware.md).
    window = fw["t"] < 20.0
    assert (fw["mode"][window] == sim["mode"][window]).all()
    gap_pos = np.abs(e_fw[window][:, pos] - e_sim[window][:, pos]).max()
    gap_ang = np.abs(e_fw[window][:, [2, 5]] - e_sim[window][:, [2, 5]]).max()
    gap_phi = np.abs(fw.phi[window] - sim.phi[window]).max()
    settled = fw["t"] >= 5.0
    print(f"\nfirmware vs simulate, t < 20 s: position error gap {gap_pos * 1e3:.2f} mm, angle gap {gap_ang:.4f} rad, "
          f"phi gap {gap_phi:.4f} rad; after 5 s: max |e_pos| fw {np.abs(e_fw[settled][:, pos]).max() * 1e3:.1f} mm, "
          f"sim {np.abs(e_sim[settled][:, pos]).max() * 1e3:.1f} mm; wall {wall:.2f} s")
    assert gap_pos < 0.005
    assert gap_ang < 0.02
    assert gap_phi < 0.15
    # The whole run on the emulated servos: no stop, joints within pi/2, errors a few millimetres (measured
    # 6.4 mm, 0.027 rad, max |phi| 1.10 rad; the simulator 0.09 mm, 0.0003 rad).
    assert not (fw["stopped"] > 0).any()
    assert np.abs(fw.phi).max() < np.pi / 2
    assert np.abs(e_fw[settled][:, pos]).max() < 0.010
    assert np.abs(e_fw[settled][:, [2, 5]]).max() < 0.05
    # Every command inside the servo's limits: |u| within the velocity limit written at start (3.2 rad/s default).
    assert np.abs(fw.matrix("u", 9)).max() <= 3.2 + 1e-9
    # Bytes per cycle: Fast Sync Read of 6 bytes per servo (31 out; 8 + 17 x 10 = 178 in: the watchdog and the
    # hardware error ride with the angle) + one Sync Write (99 out) for 17 servos.
    assert res["bytes_written_per_cycle"] == pytest.approx(130, abs=2)
    assert res["bytes_read_per_cycle"] == pytest.approx(178, abs=2)


def test_emulated_default_run_selects_in_its_thread_like_simulate(tmp_path):
    """examples/tracking.toml (the predictive selection) on the emulated bus in virtual time with the binary's
    default, the selection in a thread of its own: in virtual time the cycle waits for each result at its step, so
    the run is `snakecpp simulate` with the same timing, up to the servo model."""
    from snakecpp.logs import read_log

    cfg = EXAMPLES / "tracking.toml"
    fw_out, sim_out = tmp_path / "fw", tmp_path / "sim"
    r = run_controller("--config", str(cfg), "--emulate", "--no-realtime", "--quiet", "--out", str(fw_out))
    assert r.returncode == EXIT["finished"], r.stderr
    subprocess.run([sys.executable, "-m", "snakecpp", "simulate", str(cfg), "--out", str(sim_out), "--quiet",
                    "--set", 'control.selection="thread"'], check=True, capture_output=True, timeout=300)
    res = check_safe_stop(fw_out)
    assert res["steps_done"] == 2400
    # One job per t_sigma (2400 / 40), none skipped, none late, each well inside its 2 s.
    sel = res["selection"]
    assert (sel["timing"], sel["jobs"], sel["skipped"], sel["late"]) == ("thread", 60, 0, 0), sel
    assert 0 < sel["max_wall"] < 2.0 and 0 < sel["max_cpu"] <= sel["max_wall"] + 1e-3
    fw, sim = read_log(fw_out), read_log(sim_out)
    pos = [0, 1, 3, 4]
    # The same modes for the first four selections (measured: they part at t = 8 s, where two candidates' J are
    # within the servo model's rounding), and there the same tracking within the servo model (measured 1.9 mm,
    # 0.008 rad, 0.048 rad in phi).
    window = fw["t"] < 8.0
    assert (fw["mode"][window] == sim["mode"][window]).all()
    assert np.abs(fw.errors[window][:, pos] - sim.errors[window][:, pos]).max() < 0.005
    assert np.abs(fw.phi[window] - sim.phi[window]).max() < 0.15
    # The whole run: no stop, joints within pi/2, errors a few millimetres (measured 6.8 mm, max |phi| 0.94 rad).
    settled = fw["t"] >= 5.0
    assert not (fw["stopped"] > 0).any()
    assert np.abs(fw.phi).max() < np.pi / 2
    assert np.abs(fw.errors[settled][:, pos]).max() < 0.010


# ---- real time on the standalone emulator's pty ----------------------------------------------------------------

def realtime_emulator() -> tuple[list[str], StandaloneEmulator]:
    """The standalone emulator's 17 servos at 4 Mbps in phi(0), and the prefix that gives it and the loop a real-time
    priority where this machine allows one. As on the robot (docs/firmware.md): on a shared, loaded machine the
    emulated servos otherwise wait up to ~10 ms for a core (measured without it: 16 % missed, p99 10.7 ms)."""
    fifo = ["chrt", "-f", "50"] if shutil.which("chrt") and subprocess.run(["chrt", "-f", "50", "true"]).returncode == 0 \
        else []
    return fifo, StandaloneEmulator("--ids", "1-17", "--baud", "4000000", "--return-delay", "0", *initial_positions(),
                                    prefix=fifo)


def run_on_pty(fifo: list[str], emu: StandaloneEmulator, cfg: Path, out: Path) -> dict:
    """snake-controller in real time on `emu`'s pty until it ends; asserts it finished, returns controller.json."""
    r = subprocess.run([*fifo, binary("snake-controller"), "--config", str(cfg), "--port", emu.path, "--baud",
                        "4000000", "--quiet", "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert r.returncode == EXIT["finished"], r.stderr
    return json.loads((out / "controller.json").read_text())


def test_realtime_loop_holds_200_hz_on_the_pty(tmp_path):
    """200 Hz for 3 s against snake-dxl-emulator (real time, 4 Mbps, replies paced at the wire rate)."""
    cfg = paper_config(tmp_path, duration=3.0, extra="")
    text = cfg.read_text().replace("dt = 0.05", "dt = 0.005").replace("t_sigma = 2.0", "t_sigma = 0.5")
    # The emulator is a process on this (shared, loaded) machine: allow its replies the scheduling delay a real bus
    # with a 1 ms latency timer would not have (docs/firmware.md, emulator_latency_allowance).
    text += "\n[bus]\nmax_missed = 40\nwatchdog = 0.1\nlatency_allowance = 0.02\n"
    cfg.write_text(text)
    fifo, emu = realtime_emulator()
    try:
        res = run_on_pty(fifo, emu, cfg, tmp_path / "rt")
        assert res["steps_done"] == 600 and res["realtime"]
        missed = res["missed_deadlines"] / res["steps_done"]
        print(f"\n200 Hz on the pty{' (SCHED_FIFO)' if fifo else ''}: missed {res['missed_deadlines']}/600, lateness p99 {res['lateness_us']['p99']:.0f} us, "
              f"max {res['lateness_us']['max']:.0f} us; cycle mean {res['cycle_us']['mean']:.0f} us, "
              f"p99 {res['cycle_us']['p99']:.0f} us; compute mean {res['compute_us']['mean']:.0f} us")
        # The rate is held: at most 5 % of the cycles end after the next deadline (measured 0.2-1.7 % with
        # SCHED_FIFO on this shared machine; the wake-up jitter is the OS's, printed above, see docs/firmware.md).
        assert missed < 0.05
        assert res["cycle_us"]["p50"] < 1000
        assert res["bus_stats"]["timeouts"] == 0
        # The servos, asked over the wire by an independent client after the controller exited: torque off, still.
        from snakecpp import dynamixel as dxl
        bus = dxl.Bus(emu.path, baud=4000000)
        for sid in range(1, 18):
            assert bus.read(sid, "Torque Enable") == 0
            assert bus.read(sid, "Present Velocity") == 0
        bus.close()
    finally:
        emu.close()


def test_realtime_cycle_does_not_wait_for_a_predictive_selection(tmp_path):
    """examples/tracking.toml's predictive selection at 200 Hz (a 2 s horizon: 400 predicted steps per candidate,
    many cycles' worth of computing) for 3 s against snake-dxl-emulator: with the selection in its thread (the
    binary's default) the cycles keep their rate, and the selection's results still arrive."""
    cfg = tmp_path / "cfg.toml"
    cfg.write_text(f'include = ["{EXAMPLES / "tracking.toml"}"]\n[control]\ndt = 0.005\nt_sigma = 1.0\nduration = 3.0\n'
                   "[bus]\nmax_missed = 40\nwatchdog = 0.1\nlatency_allowance = 0.02\n")
    fifo, emu = realtime_emulator()
    try:
        res = run_on_pty(fifo, emu, cfg, tmp_path / "rt")
    finally:
        emu.close()
    sel = res["selection"]
    print(f"\n200 Hz with the predictive selection in its thread: missed {res['missed_deadlines']}/600, compute p99 "
          f"{res['compute_us']['p99']:.0f} us, max {res['compute_us']['max']:.0f} us; selection {sel}")
    assert res["steps_done"] == 600 and sel["timing"] == "thread"
    # The jobs of t = 0, 1 and 2 s ran, each longer than 10 cycles (measured 0.2-0.6 s), none skipped.
    assert sel["jobs"] == 3 and sel["skipped"] == 0
    assert sel["max_wall"] > 10 * 0.005
    # The cycles kept their rate (the same bound as the paper run at 200 Hz above) and their compute stayed far
    # below a selection's time: no cycle waited for one.
    assert res["missed_deadlines"] / res["steps_done"] < 0.05
    assert res["compute_us"]["max"] * 1e-6 < 0.1 * sel["max_wall"]


@pytest.mark.parametrize("sig, cause", [(signal.SIGINT, "sigint"), (signal.SIGTERM, "sigterm")])
def test_signal_stops_safely(tmp_path, sig, cause):
    cfg = paper_config(tmp_path)
    out = tmp_path / cause
    proc = subprocess.Popen([binary("snake-controller"), "--config", str(cfg), "--emulate", "--quiet", "--out",
                             str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    log = out / "log.csv"
    deadline = time.time() + 20
    while time.time() < deadline and (not log.exists() or log.read_text().count("\n") < 21):
        time.sleep(0.05)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == EXIT[cause], err
    res = check_safe_stop(out)
    assert res["cause"] == cause
    assert 20 <= res["steps_done"] < res["steps_planned"]
    assert res["safe_stop"]["confirmed"] == list(range(1, 18))
    # Every yaw servo's Goal Velocity read back 0 (a stall past the watchdog makes goals read-only and the Sync
    # Write of zeros is then refused silently: the read-back finds it; watchdog_cleared names who needed it).
    assert res["safe_stop"]["velocity_confirmed"] == list(range(1, 18, 2))
    assert res["safe_stop"]["velocity_unconfirmed"] == []
    assert set(res["safe_stop"]["watchdog_cleared"]) <= set(range(1, 18, 2))
