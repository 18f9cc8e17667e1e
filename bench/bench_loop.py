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

With --selection it measures the cycle against the mode selection ([control] selection, docs/firmware.md): 200 Hz
for --seconds on the pty with --load busy processes beside it, the config's predictive selection (examples/
tracking.toml: a 2 s horizon, 400 predicted steps per candidate at 200 Hz) run "thread" and/or "in_cycle"; it
reports the p99.9 and the max of the cycle's compute against the bus time, the selection's longest job in wall
and thread-CPU time, and the missed cycles.

Usage: python bench/bench_loop.py [--config examples/tracking_paper.toml] [--out results.json] [--fifo P]
       python bench/bench_loop.py --pty [--seconds 3] [--fifo P] [--old-timing] [--repeat N]
       python bench/bench_loop.py --selection [--seconds 600] [--load 2] [--timing thread|in_cycle|both] [--fifo P]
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


def busy_load(n: int) -> list[subprocess.Popen]:
    """`n` processes that each keep a core busy (the machine at load n)."""
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]


def start_emulator(exe: Path, fifo: list[str]) -> tuple[subprocess.Popen, str]:
    """snake-dxl-emulator with the paper's 17 servos at 4 Mbps, placed at Section V's initial shape; its pty path."""
    a = math.pi / 6
    phi = [a, -a, -a, 0, 0, a, a, 0, 0]
    pos = [x for i, p in enumerate(phi) for x in ("--position", f"{2 * i + 1}={p}")]
    emu = subprocess.Popen([*fifo, str(exe / "snake-dxl-emulator"), "--ids", "1-17", "--baud", "4000000",
                            "--return-delay", "0", *pos], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return emu, emu.stdout.readline().strip()


def controller_on_pty(exe: Path, fifo: list[str], cfg: str, tmp: str, timeout: float,
                      load: int = 0) -> tuple[dict | None, float]:
    """One snake-controller run on the standalone emulator's pty (with `load` busy processes beside it): its
    controller.json (None after printing its stderr, if it failed) and the 1-minute load average at its end."""
    emu, path = start_emulator(exe, fifo)
    busy = busy_load(load)
    try:
        r = subprocess.run([str(exe / "snake-controller"), "--config", cfg, "--port", path, "--baud", "4000000",
                            "--quiet", "--out", tmp + "/o"], capture_output=True, text=True, timeout=timeout)
        load_avg = os.getloadavg()[0]
    finally:
        for p in busy:
            p.kill()
        emu.send_signal(signal.SIGINT)
        emu.wait(timeout=10)
    if r.returncode != 0:
        print(r.stderr, file=sys.stderr)
        return None, load_avg
    return json.loads((Path(tmp) / "o" / "controller.json").read_text()), load_avg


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
            load = os.getloadavg()[0]
            res, _ = controller_on_pty(exe, fifo, cfg, tmp, timeout=120)
            if res is None:
                return 1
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


def selection_run(args) -> int:
    """The cycle against the selection: 200 Hz for --seconds on a pty with the machine at --load, per [control]
    selection timing. Reports the cycle's compute (ControlLoop::step + lift shape: p99.9 and max), the selection's
    longest job in wall and thread-CPU time, the missed cycles, and the compute's p99.9 against the bus time."""
    exe = Path(sys.executable).parent
    fifo = ["chrt", "-f", str(args.fifo)] if args.fifo else []
    keys = "max_missed = 1000000\nwatchdog = 0.1\nlatency_allowance = 0.02\n"
    if args.fifo:
        keys += f"realtime_priority = {args.fifo}\n"
    timings = ["thread", "in_cycle"] if args.timing == "both" else [args.timing]
    rows = []
    for timing in timings:
        with tempfile.TemporaryDirectory() as tmp:
            src = Path(tmp) / "src.toml"
            text = Path(args.config).read_text()
            text = text.replace('include = ["', f'include = ["{Path(args.config).resolve().parent}/')
            # 200 Hz with the config's own selection: its horizon in seconds is 400 predicted steps at dt = 5 ms.
            text = text.replace("dt = 0.05", "dt = 0.005")
            text = text.replace("[control]\n", f"[control]\nduration = {args.seconds}\nselection = \"{timing}\"\n", 1)
            src.write_text(text)
            # In the cycle, a selection silences the bus for longer than the 0.1 s Bus Watchdog (the servos would
            # stop, exit 15): that run gets 2.5 s (near the 2.54 s maximum), so that it goes on and its missed
            # cycles can be counted.
            wd = keys if timing == "thread" else keys.replace("watchdog = 0.1", "watchdog = 2.5")
            cfg = with_bus_keys(str(src), tmp, wd)
            res, load_avg = controller_on_pty(exe, fifo, cfg, tmp, timeout=args.seconds + 300, load=args.load)
            if res is None:
                return 1
        bus_us = (res["bytes_written_per_cycle"] + res["bytes_read_per_cycle"]) * 10 / BAUD * 1e6
        c, sel = res["compute_us"], res["selection"]
        row = {"selection": timing, "seconds": args.seconds, "load_processes": args.load, "load_1min": load_avg,
               "fifo": args.fifo, "steps": res["steps_done"], "missed": res["missed_deadlines"],
               "compute_us": c, "bus_time_us": bus_us, "compute_p999_over_bus": c["p999"] / bus_us,
               "selection_stats": sel, "lateness_us": res["lateness_us"]}
        rows.append(row)
        print(f"selection = {timing}: {row['steps']} cycles at load {load_avg:.1f}; compute p99.9 {c['p999']:.1f} us "
              f"= {100 * c['p999'] / bus_us:.1f} % of the bus time ({bus_us:.0f} us; goal < 5 %), max {c['max']:.0f} us; "
              f"missed {row['missed']}; selection jobs {sel['jobs']}, longest {1e3 * sel['max_wall']:.0f} ms wall, "
              f"{1e3 * sel['max_cpu']:.0f} ms thread CPU, skipped {sel['skipped']}, late {sel['late']}")
    if args.out:
        Path(args.out).write_text(json.dumps({"machine": platform.platform(), "config": args.config, "runs": rows},
                                             indent=2))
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
    ap.add_argument("--selection", action="store_true",
                    help="measure the cycle against the mode selection: 200 Hz on a pty at --load, per --timing")
    ap.add_argument("--timing", choices=["thread", "in_cycle", "both"], default="both",
                    help="--selection: [control] selection")
    ap.add_argument("--load", type=int, default=2, help="--selection: busy processes beside the loop")
    args = ap.parse_args(argv)
    if args.selection:
        if args.config == str(ROOT / "examples" / "tracking_paper.toml"):
            args.config = str(ROOT / "examples" / "tracking.toml")  # the default: the predictive selection
        return selection_run(args)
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
