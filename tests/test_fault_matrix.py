"""The fault matrix: every fault that `snake-controller` can meet, injected into a real run, ends as the row says,
and whatever the end, the same three things hold afterwards:

- the exit status and controller.json's cause are the row's;
- log.csv is readable and complete: one whole row per step done, at t = k dt;
- every emulated servo that is still on the bus has torque off and velocity 0 (Goal Velocity 0 in velocity mode);
  one that left the bus was stopped by its own Bus Watchdog.

The bus rows run `snake-controller --emulate --no-realtime` on a 3 s cut of the paper's experiment (60 cycles)
with the emulator's `--fault` specs; the pose rows run it in real time on a NatNet stream from `snakecpp
natnet-serve`. docs/firmware.md ("Fault matrix") lists the same rows; `test_the_docs_list_the_matrix` keeps the two
equal. The specific messages of each fault are asserted in test_snake_controller_faults.py and test_natnet.py.
"""
from __future__ import annotations

import csv
import json
import math
import re
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from test_mocap_udp import free_port as free_udp_port
from test_natnet import RATE, Server, natnet_config, write_log
from conftest import installed_program
from test_snake_controller import EXIT, check_safe_stop, paper_config, read_rows, run_controller

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Row:
    name: str                      # the row's name in docs/firmware.md
    cause: str                     # controller.json "cause" (and so the exit status)
    faults: tuple[str, ...] = ()   # --fault specs (the emulated bus)
    flags: tuple[str, ...] = ()    # more snake-controller flags
    pose: str = ""                 # "" (simulated pose), or a NatNet stream: "stale", "none", "invalid"
    last_outcome: str = ""         # faults.csv's last outcome, when the row has one to check
    reboots: int = 0               # controller.json "reboots"
    notes: tuple[str, ...] = field(default=())


MATRIX = [
    Row("dropped replies", "finished", ("drop=0.03", "seed=3"), last_outcome="retried"),
    Row("corrupt CRC", "finished", ("crc=0.03", "seed=3"), last_outcome="retried"),
    Row("garbage before replies", "finished", ("garbage=0.03", "seed=3")),
    Row("late replies", "finished", ("late=0.03:0.2", "seed=3"), last_outcome="retried"),
    Row("instructions corrupted on the way in", "finished", ("rxcrc=0.03", "seed=3"), last_outcome="retried"),
    Row("a servo leaves the bus", "servo_lost", ("vanish=5@1.0",), last_outcome="failed"),
    Row("Overload Error", "hardware_error", ("overload=7@1.0",), last_outcome="alert"),
    Row("Overheating Error", "hardware_error", ("overheat=7@1.0",), last_outcome="alert"),
    Row("Bus Watchdog expired mid-run", "watchdog_expired", ("watchdog=9@1.5",), last_outcome="watchdog_expired"),
    Row("Overload Error, --reboot-on-error", "finished", ("overload=7@1.0",), ("--reboot-on-error",),
        last_outcome="recovered", reboots=1),
    Row("Bus Watchdog expired, --reboot-on-error", "finished", ("watchdog=9@1.5",), ("--reboot-on-error",),
        last_outcome="recovered", reboots=1),
    Row("Overheating Error, --reboot-on-error", "hardware_error", ("overheat=7@1.0",), ("--reboot-on-error",),
        last_outcome="alert"),
    Row("the same Overload four times, --reboot-on-error", "hardware_error",
        ("overload=3@0.5", "overload=3@1.5", "overload=3@2.5", "overload=3@3.5"), ("--reboot-on-error",),
        last_outcome="alert", reboots=3),
    Row("NatNet stream stops (stale)", "stale_pose", pose="stale", last_outcome="stale"),
    Row("NatNet server absent", "pose_source", pose="none", last_outcome="pose_source"),
    Row("NatNet stream never tracked (invalid)", "pose_source", pose="invalid", last_outcome="pose_source"),
]


def fault_rows(out: Path) -> list[dict]:
    with open(out / "faults.csv", newline="") as f:
        return list(csv.DictReader(f))


def run_row(row: Row, tmp_path: Path):
    out = tmp_path / "run"
    if not row.pose:
        cfg = paper_config(tmp_path, name="run.toml", duration=3.0)
        args = ["--config", str(cfg), "--emulate", "--no-realtime", "--quiet", "--out", str(out), *row.flags]
        for f in row.faults:
            args += ["--fault", f]
        return run_controller(*args), out
    write_log(tmp_path / "log.csv", seconds=1.5)
    if row.pose == "none":
        cfg = natnet_config(tmp_path, free_udp_port(), 2.0, "none.toml", startup_timeout=0.5)
        return run_controller("--config", str(cfg), "--emulate", "--quiet", "--out", str(out)), out
    serve = ["--from", str(tmp_path / "log.csv"), "--rate", str(RATE), "--command-port", "0"]
    if row.pose == "stale":  # the take plays from the loop's start and ends after 1.5 s
        serve += ["--play-on-request"]
        extra = "play_take = true\n"
    else:  # every frame says its bodies are not tracked
        serve += ["--loop", "--fault", "invalid=1.0"]
        extra = ""
    with Server(*serve) as srv:
        cfg = natnet_config(tmp_path, srv.port, 5.0, "pose.toml", extra, startup_timeout=1.0)
        r = run_controller("--config", str(cfg), "--emulate", "--quiet", "--out", str(out))
        srv.finish(timeout=5)
    return r, out


@pytest.mark.parametrize("row", MATRIX, ids=[r.name for r in MATRIX])
def test_fault_ends_as_its_row_says_with_a_complete_log_and_the_servos_stopped(tmp_path, row):
    r, out = run_row(row, tmp_path)
    assert r.returncode == EXIT[row.cause], f"{row.name}: exit {r.returncode}\n{r.stderr}"
    res = check_safe_stop(out)  # complete log rows at t = k dt; torque off and velocity 0 on every servo
    assert res["cause"] == row.cause and res["exit_code"] == EXIT[row.cause]
    assert res["reboots"] == row.reboots
    if row.cause == "finished":
        assert res["steps_done"] == res["steps_planned"]
    rows = fault_rows(out)
    if row.last_outcome:
        assert rows and rows[-1]["outcome"] == row.last_outcome, rows[-3:]


def test_the_docs_list_the_matrix():
    """docs/firmware.md's "Fault matrix" table has the rows of MATRIX, in order, with their causes."""
    text = (ROOT / "docs" / "firmware.md").read_text()
    section = text.split("### Fault matrix", 1)[1].split("\n## ", 1)[0].split("\n### ", 1)[0]
    documented = []
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[0] and not set(cells[0]) <= set("- ") and cells[0] != "fault":
            documented.append((cells[0], re.sub(r"[`]", "", cells[2]).split()[0]))
    assert documented == [(r.name, r.cause) for r in MATRIX]


def test_a_bus_device_that_disappears_mid_run_is_a_bus_fault_with_the_safe_stop_tried(tmp_path):
    """The servos' device goes away while the loop runs (here: the standalone emulator is killed, which closes its
    pseudo-terminal; on a robot, the USB adapter unplugged). It is a bus fault (exit 4), not an internal error:
    the reads and writes fail with the port's I/O error as a status, the safe stop is tried and reports every
    servo unreachable, and the log holds every step done. (Without a device nothing can reach the servos: their
    own Bus Watchdogs stop them.)"""
    a = math.pi / 6
    phi0 = [a, -a, -a, 0, 0, a, a, 0, 0]  # the paper's start shape, on the yaw servos 1, 3, ..., 17
    args = [installed_program("snake-dxl-emulator"), "--ids", "1-17", "--baud", "4000000"]
    for i, p in enumerate(phi0):
        args += ["--position", f"{2 * i + 1}={p}"]
    emu = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        pty = emu.stdout.readline().strip()
        assert pty.startswith("/dev/"), pty + emu.stderr.read()
        cfg = paper_config(tmp_path, name="gone.toml", duration=20.0)
        out = tmp_path / "gone"
        ctl = subprocess.Popen([installed_program("snake-controller"), "--config", str(cfg), "--port", pty,
                                "--baud", "4000000", "--no-homing", "--quiet", "--out", str(out)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(3.0)
        emu.send_signal(signal.SIGKILL)
        _, err = ctl.communicate(timeout=60)
    finally:
        if emu.poll() is None:
            emu.kill()
        emu.communicate()
    assert ctl.returncode == EXIT["bus_fault"], err
    assert "the serial port failed" in err, err
    res = json.loads((out / "controller.json").read_text())
    assert res["cause"] == "bus_fault"
    assert res["bus_stats"]["port_errors"] > 0
    header, rows = read_rows(out / "log.csv")
    assert res["steps_done"] > 0 and len(rows) == res["steps_done"]
    assert all(len(r) == len(header) for r in rows)
    stop = res["safe_stop"]
    assert stop["confirmed"] == [] and sorted(stop["unconfirmed"]) == list(range(1, 18)), stop
    faults = fault_rows(out)
    assert faults and faults[-1]["fault"] == "port error", faults[-2:]
