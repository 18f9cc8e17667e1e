"""Send head poses to `snake-controller` as SNKP datagrams over UDP ([mocap] source = "udp").

The format (little endian, one pose per datagram; docs/firmware.md, cpp/include/snakecpp/mocap/udp_pose.hpp):

    offset  size  field
    0       4     magic b"SNKP"
    4       1     version = 1
    5       1     kind: 0 = planar yaw, 1 = quaternion
    6       2     reserved, 0
    8       4     frame counter (uint32), strictly increasing
    12      4     reserved, 0
    16      8     capture time (float64, the sender's clock) [s], non-decreasing
    24      8     x_h (float64) [m]
    32      8     y_h (float64) [m]
    40      8     kind 0: theta_h (float64) [rad]                      -> 48 bytes
    40      32    kind 1: qx, qy, qz, qw (float64), floor frame, z up  -> 72 bytes

Use as a library::

    from snakecpp.mocap_udp import PoseSender
    with PoseSender("127.0.0.1", 9870) as tx:
        tx.send(x, y, theta)              # frame counter and capture time filled in

or as a forwarder (``python -m snakecpp.mocap_udp --help``) that reads poses ``t x y theta`` (or
``t x y qx qy qz qw``), one per line, from stdin or a file and sends each at once (``--paced``: at its time t),
or replays the head columns of a ``log.csv`` (x_h, y_h, theta_h). A bridge from a real motion-capture system
(Motive/NatNet, VRPN) maps its frame to the floor frame, applies the head body offset and writes such lines.
"""
from __future__ import annotations

import argparse
import csv
import math
import socket
import struct
import sys
import time
from typing import Iterable, Iterator, TextIO

MAGIC = b"SNKP"
VERSION = 1
YAW_SIZE = 48
QUAT_SIZE = 72
_HEAD = struct.Struct("<4sBBHII")       # magic, version, kind, reserved, frame, reserved
_YAW = struct.Struct("<4sBBHIIdddd")    # + capture, x, y, theta
_QUAT = struct.Struct("<4sBBHIIdddddd" + "d")  # + capture, x, y, qx, qy, qz, qw


def encode_yaw(frame: int, capture: float, x: float, y: float, theta: float) -> bytes:
    """A kind-0 datagram (48 bytes)."""
    return _YAW.pack(MAGIC, VERSION, 0, 0, frame & 0xFFFFFFFF, 0, capture, x, y, theta)


def encode_quaternion(frame: int, capture: float, x: float, y: float, q: tuple[float, float, float, float]) -> bytes:
    """A kind-1 datagram (72 bytes); q = (qx, qy, qz, qw) of the head in the floor frame, z up."""
    return _QUAT.pack(MAGIC, VERSION, 1, 0, frame & 0xFFFFFFFF, 0, capture, x, y, *q)


def decode(data: bytes) -> dict:
    """Decodes a datagram (no checks beyond the layout); for tests and debugging."""
    magic, version, kind, _, frame, _ = _HEAD.unpack_from(data)
    if kind == 0:
        _, _, _, _, _, _, t, x, y, theta = _YAW.unpack(data)
        return {"frame": frame, "t": t, "x": x, "y": y, "theta": theta, "kind": 0}
    _, _, _, _, _, _, t, x, y, qx, qy, qz, qw = _QUAT.unpack(data)
    return {"frame": frame, "t": t, "x": x, "y": y, "q": (qx, qy, qz, qw), "kind": 1}


class PoseSender:
    """A UDP sender of SNKP datagrams with its own frame counter and capture clock (time.monotonic)."""

    def __init__(self, host: str = "127.0.0.1", port: int = 9870, first_frame: int = 1):
        if not 1 <= port <= 65535:
            raise ValueError(f"port = {port} is out of range: need 1..65535")
        self.address = (host, port)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.frame = first_frame

    def send_raw(self, data: bytes) -> None:
        """Sends bytes as they are (for tests of the receiver's checks)."""
        self.sock.sendto(data, self.address)

    def send(self, x: float, y: float, theta: float, capture: float | None = None) -> int:
        """Sends one planar pose; returns its frame number."""
        f = self.frame
        self.send_raw(encode_yaw(f, time.monotonic() if capture is None else capture, x, y, theta))
        self.frame += 1
        return f

    def send_quaternion(self, x: float, y: float, q: tuple[float, float, float, float],
                        capture: float | None = None) -> int:
        """Sends one pose with its orientation as a quaternion (qx, qy, qz, qw); returns its frame number."""
        f = self.frame
        self.send_raw(encode_quaternion(f, time.monotonic() if capture is None else capture, x, y, q))
        self.frame += 1
        return f

    def close(self) -> None:
        self.sock.close()

    def __enter__(self) -> "PoseSender":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def parse_lines(lines: Iterable[str]) -> Iterator[tuple[float, float, float, tuple | float]]:
    """Poses from text lines "t x y theta" or "t x y qx qy qz qw" (blank lines and # comments skipped).
    Raises ValueError naming the line for anything else."""
    for n, line in enumerate(lines, 1):
        s = line.split("#", 1)[0].strip()
        if not s:
            continue
        parts = s.replace(",", " ").split()
        try:
            v = [float(p) for p in parts]
        except ValueError:
            raise ValueError(f"line {n}: {line.strip()!r}: need numbers 't x y theta' or 't x y qx qy qz qw'") from None
        if len(v) == 4:
            yield v[0], v[1], v[2], v[3]
        elif len(v) == 7:
            yield v[0], v[1], v[2], (v[3], v[4], v[5], v[6])
        else:
            raise ValueError(f"line {n}: {len(v)} values: need 4 (t x y theta) or 7 (t x y qx qy qz qw)")


def log_poses(path: str) -> Iterator[tuple[float, float, float, float]]:
    """The head pose of every row of a snakecpp log.csv (t, x_h, y_h, theta_h)."""
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            yield float(row["t"]), float(row["x_h"]), float(row["y_h"]), float(row["theta_h"])


def forward(poses: Iterable[tuple], sender: PoseSender, paced: bool = False, speed: float = 1.0) -> int:
    """Sends every pose (t, x, y, theta or quaternion); paced: at t / speed after the first. Returns the count."""
    t0_wall = time.monotonic()
    t0 = None
    count = 0
    for t, x, y, o in poses:
        if not all(math.isfinite(v) for v in (t, x, y)):
            raise ValueError(f"pose {count + 1}: t, x, y must be finite, got {t}, {x}, {y}")
        if t0 is None:
            t0 = t
        if paced:
            wait = t0_wall + (t - t0) / speed - time.monotonic()
            if wait > 0:
                time.sleep(wait)
        if isinstance(o, tuple):
            sender.send_quaternion(x, y, o, capture=t)
        else:
            sender.send(x, y, o, capture=t)
        count += 1
    return count


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m snakecpp.mocap_udp",
                                description="Forward head poses to snake-controller ([mocap] source = \"udp\").")
    p.add_argument("--to", default="127.0.0.1:9870", help="HOST:PORT of snake-controller (default 127.0.0.1:9870)")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--input", help="text file of 't x y theta' or 't x y qx qy qz qw' lines (default: stdin)")
    src.add_argument("--log", help="replay the head pose columns of a snakecpp log.csv")
    p.add_argument("--paced", action="store_true", help="send each pose at its time t (default: as read)")
    p.add_argument("--speed", type=float, default=1.0, help="with --paced: replay speed factor (default 1)")
    a = p.parse_args(argv)
    host, _, port = a.to.rpartition(":")
    try:
        port_n = int(port)
    except ValueError:
        p.error(f"--to {a.to}: need HOST:PORT")
    if not a.speed > 0:
        p.error(f"--speed {a.speed}: must be > 0")
    try:
        with PoseSender(host or "127.0.0.1", port_n) as tx:
            if a.log:
                n = forward(log_poses(a.log), tx, a.paced, a.speed)
            else:
                stream: TextIO = open(a.input) if a.input else sys.stdin
                n = forward(parse_lines(stream), tx, a.paced, a.speed)
    except (ValueError, OSError, KeyError) as e:
        print(f"mocap_udp: error: {e}", file=sys.stderr)
        return 2
    print(f"mocap_udp: sent {n} poses to {host}:{port_n}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
