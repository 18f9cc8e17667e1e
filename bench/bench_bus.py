"""Bytes on the Dynamixel bus per control cycle for the paper's robot (17 XH430-V350-R servos), measured on
the emulated bus, against the protocol minimum.

One cycle of the firmware loop = one Fast Sync Read of Present Velocity + Present Position (addresses 128..135,
8 bytes per servo) and one Sync Write of the goals (4 bytes per servo). The bytes are counted by the emulator
at its end of the pseudo-terminal (what would cross the RS-485 wire), over many cycles with random goals, and
divided by the protocol minimum:

  minimum = Fast Sync Read request (10 + 4 + n) + its combined reply (8 + n (8 + 4))
          + Sync Write (10 + 4 + n (1 + 4))                       [e-Manual packet layouts, no stuffing]

Alternatives on the same bus are measured the same way: plain Sync Read (one status packet per servo), and
per-servo Read + Write. The payload alone (n (8 + 4) bytes) is reported as the information content. Bus time is
bytes x 10 bits / baud (8N1), at 4 Mbps and with Return Delay Time 0.

Usage: python bench/bench_bus.py [--cycles 200] [--servos 17]
Prints a table and one JSON line (for scripts). The ratios come from one run.
"""
from __future__ import annotations

import argparse
import json
import random

from snakecpp import dynamixel as dxl

BAUD = 4_000_000


def minimum_bytes(n: int) -> int:
    request = 10 + 4 + n
    reply = 8 + n * (8 + 4)
    write = 10 + 4 + n * (1 + 4)
    return request + reply + write


def measure(n: int, cycles: int, mode: str) -> dict:
    ids = list(range(1, n + 1))
    with dxl.Emulator(ids=ids, baud=BAUD, virtual_time=True, return_delay=0) as emu:
        bus = dxl.Bus(emu.port, baud=BAUD, latency_allowance=0.05)
        for i in ids:
            bus.write(i, "Operating Mode", 1)
            bus.write(i, "Torque Enable", 1)
        state = dxl.SyncReadGroup(128, 8, ids, prefer_fast=(mode == "fast"))
        goal = dxl.SyncWriteGroup("Goal Velocity", ids)
        rng = random.Random(1)
        before = emu.stats
        for _ in range(cycles):
            values = {i: rng.randint(-135, 135) for i in ids}
            if mode in ("fast", "sync"):
                state.read(bus)
                for i in ids:
                    goal.set(i, "Goal Velocity", values[i])
                goal.write(bus)
            else:  # per servo
                for i in ids:
                    bus.read_bytes(i, 128, 8)
                    bus.write(i, "Goal Velocity", values[i])
            emu.advance(0.005)
        after = emu.stats
        bus.close()
    sent = after.bytes_in - before.bytes_in
    received = after.bytes_out - before.bytes_out
    per_cycle = (sent + received) / cycles
    return {"mode": mode, "bytes_per_cycle": per_cycle, "to_servos": sent / cycles, "from_servos": received / cycles,
            "bus_time_ms_at_4Mbps": per_cycle * 10 / BAUD * 1e3}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=200)
    ap.add_argument("--servos", type=int, default=17)
    args = ap.parse_args()
    if not 1 <= args.servos <= 252:
        raise SystemExit("--servos must be in 1..252")
    if args.cycles < 1:
        raise SystemExit("--cycles must be >= 1")
    n = args.servos
    mn = minimum_bytes(n)
    payload = n * (8 + 4)
    rows = [measure(n, args.cycles, m) for m in ("fast", "sync", "per-servo")]
    print(f"{n} servos, {args.cycles} cycles, protocol minimum {mn} B/cycle, payload {payload} B/cycle")
    print(f"{'mode':<10} {'B/cycle':>9} {'to servos':>10} {'from servos':>12} {'x minimum':>10} {'bus ms @4M':>11}")
    for r in rows:
        r["ratio_to_minimum"] = r["bytes_per_cycle"] / mn
        print(f"{r['mode']:<10} {r['bytes_per_cycle']:9.1f} {r['to_servos']:10.1f} {r['from_servos']:12.1f} "
              f"{r['ratio_to_minimum']:10.3f} {r['bus_time_ms_at_4Mbps']:11.3f}")
    print(f"payload / minimum = {payload / mn:.3f} (the framing share of the minimum is {1 - payload / mn:.1%})")
    print(json.dumps({"servos": n, "cycles": args.cycles, "minimum": mn, "payload": payload, "rows": rows}))


if __name__ == "__main__":
    main()
