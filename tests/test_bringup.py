"""`snake-bringup` (issue 15, item 1) against the emulated bus: scan finds every servo (one at another rate, one of
another accepted model, one of an unknown model), set-id refuses a duplicate ID and verifies a valid one, set-baud
refuses a duplicate at the new rate and verifies a valid one, watch prints the joint angles that the emulated servos'
positions give through the config, jog moves one joint the commanded way and stops it (velocity 0, torque off), and
refuses a speed over the limit. docs/cli.md pins the subcommands and exit codes."""
from __future__ import annotations

import json
import math
import re
import subprocess

import pytest

from snakecpp._core import dynamixel as dxl

from conftest import EXAMPLES, installed_program

#: One pulse of the encoder [rad]: what a servo angle is known to.
PULSE = 2 * math.pi / 4096
FIRMWARE = 46  # the emulated servos' Firmware Version (6)


def bringup(*args: str, stdin: str | None = None, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([installed_program("snake-bringup"), *args], input=stdin, capture_output=True, text=True,
                          timeout=timeout)


def answers(port: str, baud: int, servo: int) -> dxl.PingInfo | None:
    """Ping through the binding (closed again: the program under test needs the pty to itself)."""
    bus = dxl.Bus(port, baud=baud, latency_allowance=0.05)
    try:
        return bus.ping(servo)
    except RuntimeError:
        return None
    finally:
        bus.close()


# ---- scan, set-id, set-baud: six servos, one at 1 Mbit/s, one XM430-W350, one of an unknown model ----------------

@pytest.fixture
def bus6():
    emu = dxl.Emulator([1, 2, 3, 4, 5, 6], baud=57600, models={3: 1020, 4: 9999}, bauds={6: 1000000})
    yield emu
    emu.stop()


EXPECTED = {(57600, 1, 1040), (57600, 2, 1040), (57600, 3, 1020), (57600, 4, 9999), (57600, 5, 1040),
            (1000000, 6, 1040)}


def test_scan_finds_every_servo_at_every_rate(bus6):
    r = bringup("scan", "--port", bus6.port, "--latency-allowance", "0.05")
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stdout.splitlines() if ln.strip()]
    found = set()
    for ln in lines:
        m = re.fullmatch(r"baud (\d+)\s+id\s+(\d+)\s+model (\d+)\s+(.+?)\s+firmware (\d+)", ln)
        assert m, ln
        baud, sid, model, name, fw = int(m[1]), int(m[2]), int(m[3]), m[4], int(m[5])
        found.add((baud, sid, model))
        assert fw == FIRMWARE
        assert name == {1040: "XH430-V350", 1020: "XM430-W350"}.get(
            model, f"unknown model {model} (not accepted by snake-controller)"), ln
    assert found == EXPECTED and len(lines) == len(EXPECTED)
    # Every rate was tried, in the order of the e-Manual's Baud Rate table.
    assert re.findall(r"scanning (\d+) bit/s", r.stderr) == ["9600", "57600", "115200", "1000000", "2000000",
                                                             "3000000", "4000000", "4500000"]


def test_scan_json_and_per_id_range(bus6):
    r = bringup("scan", "--port", bus6.port, "--baud", "57600", "--baud", "1000000", "--json",
                "--latency-allowance", "0.05")
    assert r.returncode == 0, r.stderr
    servos = json.loads(r.stdout)["servos"]
    assert {(s["baud"], s["id"], s["model_number"]) for s in servos} == EXPECTED
    assert all(s["firmware"] == FIRMWARE for s in servos)
    assert {s["id"]: s["accepted"] for s in servos} == {1: True, 2: True, 3: True, 4: False, 5: True, 6: True}
    r = bringup("scan", "--port", bus6.port, "--baud", "57600", "--first", "2", "--last", "3",
                "--latency-allowance", "0.05")
    assert r.returncode == 0, r.stderr
    assert [int(re.search(r"id\s+(\d+)", ln)[1]) for ln in r.stdout.splitlines()] == [2, 3]
    r = bringup("scan", "--port", bus6.port, "--baud", "115200", "--latency-allowance", "0.05")
    assert r.returncode == 5 and r.stdout == "", r.stderr  # nobody at that rate


def test_set_id_refuses_a_duplicate_and_verifies_a_new_id(bus6):
    r = bringup("set-id", "--port", bus6.port, "--baud", "57600", "--id", "1", "--new-id", "2")
    assert r.returncode == 3
    assert "--new-id 2" in r.stderr and "servo 2" in r.stderr and "already answers" in r.stderr
    assert answers(bus6.port, 57600, 1) is not None  # nothing was written
    r = bringup("set-id", "--port", bus6.port, "--baud", "57600", "--id", "9", "--new-id", "10")
    assert r.returncode == 3 and "--id 9: no servo answers" in r.stderr
    r = bringup("set-id", "--port", bus6.port, "--baud", "57600", "--id", "4", "--new-id", "10")
    assert r.returncode == 3 and "unknown model 9999" in r.stderr
    r = bringup("set-id", "--port", bus6.port, "--baud", "57600", "--id", "1", "--new-id", "253")
    assert r.returncode == 2 and "--new-id 253" in r.stderr and "0..252" in r.stderr

    r = bringup("set-id", "--port", bus6.port, "--baud", "57600", "--id", "1", "--new-id", "10")
    assert r.returncode == 0, r.stderr
    assert "servo 1 is now servo 10" in r.stdout
    info = answers(bus6.port, 57600, 10)
    assert info is not None and info.model_number == 1040
    assert answers(bus6.port, 57600, 1) is None


def test_set_baud_verifies_and_refuses_a_duplicate_at_the_new_rate(bus6):
    r = bringup("set-baud", "--port", bus6.port, "--baud", "57600", "--id", "2", "--new-baud", "1000000")
    assert r.returncode == 0, r.stderr
    assert "now answers at 1000000 bit/s" in r.stdout
    assert answers(bus6.port, 1000000, 2) is not None and answers(bus6.port, 57600, 2) is None
    # Servo 5 takes ID 6 at 57600 (6 does not answer there: allowed, docs/cli.md says scan first); moving it to
    # 1 Mbit/s, where the other servo 6 runs, would make two servos 6 on that bus.
    r = bringup("set-id", "--port", bus6.port, "--baud", "57600", "--id", "5", "--new-id", "6")
    assert r.returncode == 0, r.stderr
    r = bringup("set-baud", "--port", bus6.port, "--baud", "57600", "--id", "6", "--new-baud", "1000000")
    assert r.returncode == 3
    assert "--new-baud 1000000" in r.stderr and "ID 6" in r.stderr and "already answers" in r.stderr
    assert answers(bus6.port, 57600, 6) is not None  # it stayed where it was
    r = bringup("set-baud", "--port", bus6.port, "--baud", "57600", "--id", "3", "--new-baud", "12345")
    assert r.returncode == 2 and "--new-baud 12345" in r.stderr and "4500000" in r.stderr


# ---- watch and jog: the paper's 17-servo chain of examples/robot_bus.toml at 57600 bit/s ------------------------

DIRECTION = [1, -1] + [1] * 14 + [-1]
ZERO = [0.1] + [0.0] * 15 + [-0.2]


@pytest.fixture
def robot(tmp_path):
    cfg = tmp_path / "robot.toml"
    cfg.write_text(f'include = ["{EXAMPLES / "robot_bus.toml"}"]\n\n[bus]\nbaud = 57600\n'
                   f'direction = {DIRECTION}\nzero_offset = {ZERO}  # rad\nlatency_allowance = 0.05\n')
    emu = dxl.Emulator(list(range(1, 18)), baud=57600)
    for servo, rad in {1: 0.3, 2: 0.2, 5: -0.4, 17: -0.5}.items():
        emu.set_position(servo, rad)
    yield emu, cfg
    emu.stop()


def parse_watch(stdout: str) -> list[dict[str, float]]:
    rows = []
    for ln in stdout.splitlines():
        if ln.startswith("t="):
            rows.append({k: float(v) for k, v in (kv.split("=") for kv in ln.split())})
    return rows


def expected_angles(emu, direction, zero) -> dict[str, float]:
    out = {}
    for s in range(17):
        name = f"phi_{s // 2}" if s % 2 == 0 else f"pitch_{s // 2}"
        out[name] = direction[s] * (emu.state(s + 1).position_rad - zero[s])
    return out


def test_watch_turns_torque_off_and_prints_the_emulated_angles(robot):
    emu, cfg = robot
    bus = dxl.Bus(emu.port, baud=57600, latency_allowance=0.05)
    bus.write(9, "Torque Enable", 1)
    bus.close()
    assert emu.state(9).torque
    r = bringup("watch", "--config", str(cfg), "--port", emu.port, "--count", "3", "--rate", "20")
    assert r.returncode == 0, r.stderr
    rows = parse_watch(r.stdout)
    assert len(rows) == 3
    want = expected_angles(emu, DIRECTION, ZERO)
    assert want["phi_0"] == pytest.approx(0.2, abs=PULSE) and want["pitch_0"] == pytest.approx(-0.2, abs=PULSE)
    for row in rows:
        assert set(row) == {"t", *want}
        for name, value in want.items():
            assert row[name] == pytest.approx(value, abs=PULSE / 2 + 5e-5), name  # one pulse, 4 printed decimals
    assert not any(st.torque for st in emu.states())


def test_watch_writes_the_offsets_only_when_confirmed(robot):
    emu, cfg = robot
    before = cfg.read_text()
    r = bringup("watch", "--config", str(cfg), "--port", emu.port, "--count", "1", "--write-offsets", stdin="no\n")
    assert r.returncode == 0, r.stderr
    assert cfg.read_text() == before and "unchanged" in r.stderr
    r = bringup("watch", "--config", str(cfg), "--port", emu.port, "--count", "1", "--write-offsets", stdin="yes\n")
    assert r.returncode == 0, r.stderr
    text = cfg.read_text()
    assert text.startswith(before.split("zero_offset")[0]) and text.rstrip().endswith("latency_allowance = 0.05")
    assert "# rad" in text  # the line's comment survived
    z = [float(v) for v in re.search(r"zero_offset = \[([^\]]*)\]", text)[1].split(",")]
    for s in range(17):
        assert z[s] == pytest.approx(emu.state(s + 1).position_rad, abs=PULSE)
    r = bringup("watch", "--config", str(cfg), "--port", emu.port, "--count", "1")
    assert r.returncode == 0, r.stderr
    (row,) = parse_watch(r.stdout)
    assert all(abs(v) <= 1e-4 for k, v in row.items() if k != "t"), row


def test_jog_moves_the_joint_its_way_and_stops(robot):
    emu, cfg = robot
    start = emu.state(3).position_rad
    r = bringup("jog", "--config", str(cfg), "--port", emu.port, "--joint", "3", "--speed", "0.5", "--duration", "1")
    assert r.returncode == 0, r.stderr
    assert "stopped (duration)" in r.stdout
    st = emu.state(3)
    assert 0.3 < st.position_rad - start < 0.7  # phi_1 (direction +1) at 0.5 rad/s for 1 s
    assert not st.torque and st.goal_velocity == 0 and st.velocity_rad_s == 0
    # Joint 2 (pitch of wheel 0) has direction -1: a positive joint speed turns the servo backwards.
    start = emu.state(2).position_rad
    r = bringup("jog", "--config", str(cfg), "--port", emu.port, "--joint", "2", "--speed", "0.4", "--duration", "0.5")
    assert r.returncode == 0, r.stderr
    st = emu.state(2)
    assert -0.35 < st.position_rad - start < -0.1
    assert not st.torque and st.goal_velocity == 0
    assert all(not s.torque for s in emu.states())


def test_jog_refuses_a_speed_over_the_limit_and_stops_at_the_joint_limit(robot, tmp_path):
    emu, cfg = robot
    r = bringup("jog", "--config", str(cfg), "--port", emu.port, "--joint", "3", "--speed", "-3.5")
    assert r.returncode == 3
    assert "--speed -3.5" in r.stderr and "3.2" in r.stderr and "[bus] velocity_limit" in r.stderr
    assert emu.state(3).torque_enables == 0  # refused before anything moved
    limited = tmp_path / "limited.toml"
    limited.write_text(f'include = ["{cfg}"]\n[bus]\nyaw_limit = 0.3\nvelocity_limit = 5.0\n')
    r = bringup("jog", "--config", str(limited), "--port", emu.port, "--joint", "3", "--speed", "3.3")
    assert r.returncode == 3 and "XH430-V350's no-load speed" in r.stderr  # 31 rev/min = 3.246 rad/s
    r = bringup("jog", "--config", str(limited), "--port", emu.port, "--joint", "3", "--speed", "1.0", "--duration", "3")
    assert r.returncode == 0, r.stderr
    assert "stopped (joint limit)" in r.stdout
    st = emu.state(3)
    assert 0.2 < st.position_rad <= 0.3 and not st.torque and st.goal_velocity == 0
    r = bringup("jog", "--config", str(limited), "--port", emu.port, "--joint", "3", "--speed", "1.0")
    assert r.returncode == 3 and "at its limit" in r.stderr
    r = bringup("jog", "--config", str(cfg), "--port", emu.port, "--joint", "18", "--speed", "0.1")
    assert r.returncode == 2 and "--joint 18" in r.stderr and "1..17" in r.stderr


def test_emulator_program_starts_a_servo_at_another_rate():
    p = subprocess.Popen([installed_program("snake-dxl-emulator"), "--ids", "1-2", "--servo-baud", "2=115200"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        port = p.stdout.readline().strip()
        r = bringup("scan", "--port", port, "--baud", "57600", "--baud", "115200", "--json",
                    "--latency-allowance", "0.05")
        assert r.returncode == 0, r.stderr
        assert {(s["baud"], s["id"]) for s in json.loads(r.stdout)["servos"]} == {(57600, 1), (115200, 2)}
    finally:
        p.terminate()
        p.wait(timeout=10)
    r = subprocess.run([installed_program("snake-dxl-emulator"), "--ids", "1-2", "--servo-baud", "2=12345"],
                       capture_output=True, text=True, timeout=10)
    assert r.returncode == 2 and "--servo-baud 2=12345" in r.stderr


def test_emulator_binding_refuses_a_bad_servo_rate():
    with pytest.raises(ValueError, match="baud of servo 2 = 12345 is not an XH430 rate"):
        dxl.Emulator([1, 2], bauds={2: 12345})
    with pytest.raises(ValueError, match="baud of servo 7: no emulated servo"):
        dxl.Emulator([1, 2], bauds={7: 57600})


def test_snakecpp_bringup_runs_the_program():
    import sys

    r = subprocess.run([sys.executable, "-m", "snakecpp", "bringup", "--help"], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("usage: snake-bringup scan --port DEV")
    r = subprocess.run([sys.executable, "-m", "snakecpp", "bringup", "frob"], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 2 and "snake-bringup: error: unknown subcommand 'frob'" in r.stderr


def test_jog_stops_on_the_e_stop_key_of_its_terminal(robot):
    """stdin a terminal (a pty here): a space stops the jog at once, long before its --duration."""
    import os
    import time

    emu, cfg = robot
    master, slave = os.openpty()
    try:
        p = subprocess.Popen([installed_program("snake-bringup"), "jog", "--config", str(cfg), "--port", emu.port,
                              "--joint", "5", "--speed", "-0.5", "--duration", "30"], stdin=slave,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        t0 = time.monotonic()
        while emu.state(5).velocity_rad_s == 0 and time.monotonic() - t0 < 20:
            time.sleep(0.05)  # until it moves
        time.sleep(0.3)
        os.write(master, b" ")
        out, err = p.communicate(timeout=20)
        elapsed = time.monotonic() - t0
    finally:
        os.close(master)
        os.close(slave)
    assert p.returncode == 0, err
    assert "space or q: stop" in err and "stopped (e-stop key)" in out
    assert elapsed < 15
    st = emu.state(5)
    assert st.position_rad < -0.4 - 0.05 and not st.torque and st.goal_velocity == 0  # it started at -0.4 rad
