"""Every injected fault ends in a successful retry or a safe stop (velocities zero, torque off on the emulated
servos), with an exit status naming the cause and the log complete up to the fault.

All runs are `snake-controller --emulate --no-realtime` on a 3 s cut of the paper's experiment (60 cycles).
"""
from __future__ import annotations

import csv
import json

import pytest

from test_snake_controller import EXIT, check_safe_stop, paper_config, run_controller


def run_faulty(tmp_path, *faults: str, extra: str = "", name: str = "run"):
    cfg = paper_config(tmp_path, name=f"{name}.toml", duration=3.0, extra=extra)
    out = tmp_path / name
    args = ["--config", str(cfg), "--emulate", "--no-realtime", "--quiet", "--out", str(out)]
    for f in faults:
        args += ["--fault", f]
    r = run_controller(*args)
    return r, out


def fault_rows(out) -> list[dict]:
    with open(out / "faults.csv", newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("fault", ["drop=0.03", "crc=0.03", "garbage=0.03", "late=0.03:0.2"])
def test_transient_faults_are_retried(tmp_path, fault):
    r, out = run_faulty(tmp_path, fault, "seed=3")
    assert r.returncode == EXIT["finished"], r.stderr
    res = check_safe_stop(out)
    assert res["steps_done"] == 60
    if fault.startswith("garbage"):
        # The parser skips the garbage in front of a reply and finds the packet: no retry needed.
        assert res["bus_stats"]["corrupt"] == res["bus_stats"]["retries"]
        return_early = True
    else:
        assert res["bus_stats"]["retries"] > 0
        return_early = False
    em = res["emulator"]["stats"]
    kind = {"drop": "dropped", "crc": "corrupted", "garbage": "garbage", "late": "late"}[fault.split("=")[0]]
    assert em[kind] > 0
    rows = fault_rows(out)
    assert all(row["outcome"] in ("retried", "fallback_to_sync_read") for row in rows), rows
    assert return_early or rows


def test_servo_that_disappears_stops_safely(tmp_path):
    r, out = run_faulty(tmp_path, "vanish=5@1.0")
    assert r.returncode == EXIT["servo_lost"], r.stderr
    assert "servo 5" in r.stderr
    res = check_safe_stop(out)
    # vanish times are on the emulator's clock, which starts before the homing move (its settling cycles)
    expected = 20 - res["homing"]["steps"]
    assert res["cause"] == "servo_lost" and expected - 1 <= res["steps_done"] <= expected + 1
    lost = [s for s in res["emulator"]["servos"] if not s["present"]]
    assert [s["id"] for s in lost] == [5]
    assert 5 in res["safe_stop"]["unconfirmed"]
    assert fault_rows(out)[-1]["outcome"] == "failed"


def test_overload_stops_safely(tmp_path):
    r, out = run_faulty(tmp_path, "overload=7@1.0")
    assert r.returncode == EXIT["hardware_error"], r.stderr
    # The per-cycle read carries Hardware Error Status: the message names the servo and the error itself.
    assert "servo 7" in r.stderr and "hardware error (Overload Error; Hardware Error Status = 32)" in r.stderr
    res = check_safe_stop(out)
    s7 = res["emulator"]["servos"][6]
    assert s7["hardware_error"] != 0 and not s7["torque"]


def test_reboot_on_error_reboots_an_overloaded_servo_and_finishes(tmp_path):
    """--reboot-on-error: the same overload as above is met with a reboot, the shape restored, and the run goes on
    to its last step with every row; faults.csv says what happened to which servo, controller.json counts it."""
    out = tmp_path / "reboot"
    r = run_controller("--config", str(paper_config(tmp_path, name="reboot.toml", duration=3.0)), "--emulate",
                       "--no-realtime", "--quiet", "--reboot-on-error", "--fault", "overload=7@1.0", "--out", str(out))
    assert r.returncode == EXIT["finished"], r.stderr
    res = check_safe_stop(out)
    assert res["steps_done"] == 60 and res["reboots"] == 1 and res["recovery_seconds"] > 0
    rows = fault_rows(out)
    outcomes = [row["outcome"] for row in rows]
    assert outcomes[-3:] == ["alert", "reboot", "recovered"], rows
    assert "servo 7" in rows[-2]["message"] and "Overload Error" in rows[-2]["message"]
    assert "rebooting it (1 of at most 3)" in rows[-2]["message"]
    s7 = res["emulator"]["servos"][6]
    assert s7["hardware_error"] == 0 and s7["torque_enables"] == 2  # switched on at start, and again after the reboot


def test_bus_watchdog_expiry_mid_run_stops_naming_the_servo(tmp_path):
    """A servo whose Bus Watchdog expired stops and ignores its goals with no alert bit: the per-cycle read of its
    Bus Watchdog byte notices it in that cycle (exit 15)."""
    r, out = run_faulty(tmp_path, "watchdog=9@1.5")
    assert r.returncode == EXIT["watchdog_expired"], r.stderr
    assert "joint 9 (yaw phi_4, servo 9): its Bus Watchdog expired" in r.stderr
    res = check_safe_stop(out)
    assert res["cause"] == "watchdog_expired"
    # Noticed in the cycle it happened: the same step as a servo that vanishes at that time (its read times out).
    r_lost, out_lost = run_faulty(tmp_path, "vanish=9@1.5", name="lost")
    assert r_lost.returncode == EXIT["servo_lost"], r_lost.stderr
    assert res["steps_done"] == json.loads((out_lost / "controller.json").read_text())["steps_done"]
    assert res["safe_stop"]["watchdog_expired"] == [9]
    assert fault_rows(out)[-1]["outcome"] == "watchdog_expired"


def test_every_reply_lost_stops_as_lost_servo(tmp_path):
    r, out = run_faulty(tmp_path, "drop=1.0")
    # Not even the start-up pings get an answer: nothing is started.
    assert r.returncode == EXIT["start_refused"], r.stderr
    assert "no answer to Ping" in r.stderr
    res = json.loads((out / "controller.json").read_text())
    assert all(not s["torque"] for s in res["emulator"]["servos"])


def test_stale_pose_stops_safely(tmp_path):
    r, out = run_faulty(tmp_path, extra="[mocap]\nfreeze_at = 1.0\nstale_timeout = 0.12\n")
    assert r.returncode == EXIT["stale_pose"], r.stderr
    assert "stale_timeout" in r.stderr
    res = check_safe_stop(out)
    assert 21 <= res["steps_done"] <= 23


def test_joint_limit_stops_safely(tmp_path):
    # phi(0) has |phi_i| = pi/6 = 0.524 rad; a limit just above it is passed within the first seconds.
    r, out = run_faulty(tmp_path, extra="[bus]\nyaw_limit = 0.55\n")
    assert r.returncode == EXIT["joint_limit"], r.stderr
    assert "yaw_limit" in r.stderr
    check_safe_stop(out)
