"""The firmware loop's budget per cycle for the paper's robot (17 XH430-V350-R): bytes on the wire against the
protocol minimum, and the loop's compute against the bus time at 4 Mbps (target: compute < 5 % of bus time).

Measured in one run of the installed `snake-controller --emulate --no-realtime` on examples/tracking_paper.toml
(2400 cycles through a real pty; the byte counts are the driver's port counters, what crosses the RS-485 wire):

  bytes per cycle      = (bytes written + bytes read) / cycles           [controller.json]
  protocol minimum     = Fast Sync Read request + its combined reply of the loop's 6 bytes per servo (Bus
                         Watchdog, Hardware Error Status and Present Position through Indirect Data 5..10)
                         + one Sync Write of 4 bytes per servo (the yaw Goal Velocity / pitch Goal Position),
                         with the packet layouts of the e-Manual (packets built by snakecpp.dynamixel, so stuffing
                         would count)
  bus time             = bytes x 10 bit / 4 Mbps (8N1, Return Delay Time 0)
  compute              = pose source (RK4 kinematic simulator) + ControlLoop::step + lift pattern, per cycle,
                         mean and 99th percentile [controller.json compute_us]

Alternatives to the loop's choice are sized with the same packet builders: reading Present Position alone (4 bytes
per servo, no health), reading Present Velocity too (8 bytes per servo), plain Sync Read (a status packet per servo), writing yaw and pitch goals in two Sync Writes, and one
Bulk Write. The NumPy baseline (bench/numpy_baseline.py) times the same per-cycle compute (controller input +
RK4 step) in the same run, for the C++/NumPy ratio.

With --pty it measures the real-time loop instead: 200 Hz (dt = 5 ms, t_sigma = 0.5 s) for --seconds against the
standalone `snake-dxl-emulator` on a pseudo-terminal at 4 Mbps, and reports missed deadlines and wake-up lateness;
--fifo P asks for SCHED_FIFO priority P ([bus] realtime_priority for the controller, chrt for the emulator),
--old-timing turns off the firmware measures of this round ([bus] spin = 0, lock_memory = false,
log_thread = false) to compare in the same session.

Usage: python bench/bench_loop.py [--config examples/tracking_paper.toml] [--out results.json] [--fifo P]
       python bench/bench_loop.py --pty [--seconds 3] [--fifo P] [--old-timing] [--repeat N]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

BAUD = 4_000_000


def packet_sizes(n_servos: int) -> dict[str, int]:
    """Wire bytes of each candidate cycle, from the real packet encoders."""
    from snakecpp import dynamixel as dxl

    ids = list(range(1, n_servos + 1))
    yaw, pitch = ids[0::2], ids[1::2]
    goal = (2048).to_bytes(4, "little", signed=True)

    def fast_reply(length: int) -> int:
        return 8 + n_servos * (length + 4)           # header..instruction, then error, id, data, crc per servo

    def status(length: int) -> int:
        return len(dxl.status_packet(1, 0, bytes(length)))

    req6 = len(dxl.fast_sync_read_packet(228, 6, ids))  # Indirect Data 5..10
    req4 = len(dxl.fast_sync_read_packet(132, 4, ids))
    req8 = len(dxl.fast_sync_read_packet(128, 8, ids))
    sreq4 = len(dxl.sync_read_packet(132, 4, ids))
    one_write = len(dxl.sync_write_packet(224, 4, [(i, goal) for i in ids]))
    two_writes = len(dxl.sync_write_packet(104, 4, [(i, goal) for i in yaw])) + \
        len(dxl.sync_write_packet(116, 4, [(i, goal) for i in pitch]))
    bulk = len(dxl.bulk_write_packet([(i, 104 if i in yaw else 116, goal) for i in ids]))
    return {
        "minimum (fast read 6 B, health + position, + one sync write via indirect data)": req6 + fast_reply(6)
        + one_write,
        "fast read 4 B (position only, no health) + one sync write": req4 + fast_reply(4) + one_write,
        "fast read 8 B (velocity too) + one sync write": req8 + fast_reply(8) + one_write,
        "plain sync read 4 B + one sync write": sreq4 + n_servos * status(4) + one_write,
        "fast read 4 B + two sync writes (no indirect)": req4 + fast_reply(4) + two_writes,
        "fast read 4 B + one bulk write": req4 + fast_reply(4) + bulk,
    }


def numpy_cycle_seconds(config: Path, repeats: int = 200) -> float:
    """One cycle of the loop's compute in NumPy: controller input + RK4 step of the pose simulator."""
    import snakecpp as sc
    from numpy_baseline import NumpyController, NumpyModel, sim_step

    cfg = sc.load_config(str(config))
    loop = sc.ControlLoop(cfg)
    head, phi = loop.initial_state()
    nm = NumpyModel(cfg.n, cfg.link_length)
    nc = NumpyController(nm, cfg.wheel)
    g = loop.modes[0]
    w_d, w_d_dot = loop.target.at(1.0)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(repeats):
            u, _ = nc.input(head, phi, g, w_d, w_d_dot)
            sim_step(nm, head, phi, u, g, cfg.dt, cfg.substeps)
        best = min(best, (time.perf_counter() - t0) / repeats)
    return best


OLD_TIMING = "spin = 0.0\nlock_memory = false\nlog_thread = false\n"


def with_bus_keys(config: str, tmp: str, keys: str, control: dict[str, str] | None = None) -> str:
    """A copy of `config` (its includes resolved by path) with extra [bus] keys and [control] replacements."""
    text = Path(config).read_text()
    base = Path(config).resolve().parent
    text = text.replace('include = ["', f'include = ["{base}/')
    for old, new in (control or {}).items():
        text = text.replace(old, new)
    if "[bus]" in text:
        text = text.replace("[bus]\n", "[bus]\n" + keys, 1)
    else:
        text += "\n[bus]\n" + keys
    path = Path(tmp) / "bench.toml"
    path.write_text(text)
    return str(path)


def pty_run(args) -> int:
    """200 Hz against snake-dxl-emulator on a pty: missed deadlines and lateness, per run."""
    exe = Path(sys.executable).parent
    fifo = ["chrt", "-f", str(args.fifo)] if args.fifo else []
    keys = "max_missed = 1000000\nwatchdog = 0.1\nlatency_allowance = 0.02\n"
    if args.fifo:
        keys += f"realtime_priority = {args.fifo}\n"
    if args.old_timing:
        keys += OLD_TIMING
    rows = []
    for rep in range(args.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            src = Path(tmp) / "src.toml"
            text = (ROOT / "examples" / "tracking_paper.toml").read_text()
            text = text.replace("[control]\n", f"[control]\nduration = {args.seconds}\n", 1)
            text = text.replace("dt = 0.05", "dt = 0.005").replace("t_sigma = 2.0", "t_sigma = 0.5")
            src.write_text(text)
            cfg = with_bus_keys(str(src), tmp, keys)
            a = math.pi / 6
            phi = [a, -a, -a, 0, 0, a, a, 0, 0]
            pos = [x for i, p in enumerate(phi) for x in ("--position", f"{2 * i + 1}={p}")]
            emu = subprocess.Popen([*fifo, str(exe / "snake-dxl-emulator"), "--ids", "1-17", "--baud", "4000000",
                                    "--return-delay", "0", *pos], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            path = emu.stdout.readline().strip()
            load = os.getloadavg()[0]
            try:
                r = subprocess.run([str(exe / "snake-controller"), "--config", cfg, "--port", path, "--baud", "4000000",
                                    "--quiet", "--out", tmp + "/o"], capture_output=True, text=True, timeout=120)
            finally:
                emu.send_signal(signal.SIGINT)
                emu.wait(timeout=10)
            if r.returncode != 0:
                print(r.stderr, file=sys.stderr)
                return 1
            res = json.loads((Path(tmp) / "o" / "controller.json").read_text())
        row = {"run": rep + 1, "load_1min": load, "steps": res["steps_done"], "missed": res["missed_deadlines"],
               "missed_percent": 100 * res["missed_deadlines"] / res["steps_done"],
               "lateness_us": res["lateness_us"], "cycle_us": res["cycle_us"], "compute_us": res["compute_us"],
               "log_us": res.get("log_us"), "realtime_setup": res.get("realtime_setup")}
        rows.append(row)
        print(f"run {rep + 1}: load {load:.1f}, missed {row['missed']}/{row['steps']} ({row['missed_percent']:.1f} %), "
              f"lateness p50 {row['lateness_us']['p50']:.0f} p99 {row['lateness_us']['p99']:.0f} max "
              f"{row['lateness_us']['max']:.0f} us, cycle mean {row['cycle_us']['mean']:.0f} us, "
              f"log step mean {row['log_us']['mean']:.1f} us, setup {row['realtime_setup']}")
    if args.out:
        Path(args.out).write_text(json.dumps({"machine": platform.platform(), "fifo": args.fifo,
                                              "old_timing": args.old_timing, "runs": rows}, indent=2))
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(ROOT / "examples" / "tracking_paper.toml"))
    ap.add_argument("--out", default=None, help="write the results as JSON here")
    ap.add_argument("--fifo", type=int, default=0, help="SCHED_FIFO priority for the loop (0: none)")
    ap.add_argument("--pty", action="store_true", help="measure the 200 Hz real-time loop on a pty instead")
    ap.add_argument("--seconds", type=float, default=3.0, help="--pty: run length")
    ap.add_argument("--repeat", type=int, default=1, help="--pty: runs")
    ap.add_argument("--old-timing", action="store_true", help="without spin, mlockall and the log thread")
    args = ap.parse_args(argv)
    if args.pty:
        return pty_run(args)
    exe = Path(sys.executable).parent / "snake-controller"
    with tempfile.TemporaryDirectory() as tmp:
        keys = (f"realtime_priority = {args.fifo}\n" if args.fifo else "") + (OLD_TIMING if args.old_timing else "")
        cfg = with_bus_keys(args.config, tmp, keys) if keys else args.config
        r = subprocess.run([str(exe), "--config", cfg, "--emulate", "--no-realtime", "--quiet", "--out", tmp],
                           capture_output=True, text=True)
        if r.returncode != 0:
            print(r.stderr, file=sys.stderr)
            return 1
        res = json.loads((Path(tmp) / "controller.json").read_text())
    sizes = packet_sizes(17)
    minimum = next(iter(sizes.values()))
    measured = res["bytes_written_per_cycle"] + res["bytes_read_per_cycle"]
    bus_s = measured * 10 / BAUD
    pose = res.get("pose_us", {"mean": 0.0, "p50": 0.0, "p99": 0.0})
    ctl = res["compute_us"]
    compute_mean = (ctl["mean"] + pose["mean"]) * 1e-6
    compute_p50 = (ctl["p50"] + pose["p50"]) * 1e-6
    compute_p99 = (ctl["p99"] + pose["p99"]) * 1e-6
    np_cycle = numpy_cycle_seconds(Path(args.config))
    print(f"cycles: {res['steps_done']}, faults logged: {res['faults']}, load average {os.getloadavg()[0]:.1f}, "
          f"real-time set-up {res.get('realtime_setup')}")
    print(f"bytes per cycle, measured: {measured:.1f}  (protocol minimum {minimum}, ratio {measured / minimum:.3f})")
    for name, b in sizes.items():
        print(f"  {name:58s} {b:4d} B  {b * 10 / BAUD * 1e6:7.1f} us at 4 Mbps  ({b / minimum:.2f} x minimum)")
    print(f"bus time at 4 Mbps: {bus_s * 1e6:.1f} us per cycle")
    print(f"compute per cycle (pose source + controller + lift pattern): median {compute_p50 * 1e6:.1f} us = "
          f"{100 * compute_p50 / bus_s:.1f} % of the bus time; mean {compute_mean * 1e6:.1f} us = "
          f"{100 * compute_mean / bus_s:.1f} %; p99 {compute_p99 * 1e6:.1f} us = {100 * compute_p99 / bus_s:.1f} % "
          f"(target: < 5 %)")
    print(f"  of which the simulated pose source: median {pose['p50']:.1f} us, controller + pattern: median "
          f"{ctl['p50']:.1f} us, mean {ctl['mean']:.1f} us (a mode selection every t_sigma), max {ctl['max']:.0f} us")
    print(f"NumPy per-cycle compute (controller input + RK4 step): {np_cycle * 1e6:.0f} us = "
          f"{np_cycle / compute_p50:.0f} x the C++ loop's median, {100 * np_cycle / bus_s:.0f} % of the bus time")
    result = {
        "machine": platform.platform(), "config": args.config, "cycles": res["steps_done"],
        "bytes_per_cycle": measured, "protocol_minimum": minimum, "bytes_ratio": measured / minimum,
        "alternatives": sizes, "bus_time_us": bus_s * 1e6,
        "compute_mean_us": compute_mean * 1e6, "compute_p50_us": compute_p50 * 1e6, "compute_p99_us": compute_p99 * 1e6,
        "pose_us": pose, "controller_us": ctl, "compute_over_bus_p50": compute_p50 / bus_s,
        "compute_over_bus_mean": compute_mean / bus_s, "compute_over_bus_p99": compute_p99 / bus_s,
        "numpy_cycle_us": np_cycle * 1e6, "numpy_over_cpp_median": np_cycle / compute_p50,
        "targets": {"median_compute_under_5_percent_of_bus_time": compute_p50 / bus_s < 0.05,
                    "mean_compute_under_5_percent_of_bus_time": compute_mean / bus_s < 0.05},
    }
    print(json.dumps(result["targets"]))
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
