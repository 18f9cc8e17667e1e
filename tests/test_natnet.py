"""NatNet: `snakecpp natnet-serve` against the independent PyPI client `natnet` (0.3.0) in unicast for every
version and in multicast inside a network namespace; its faults and its refusals of bad input; and
`snake-controller` with `[mocap] source = "natnet"` closing its loop on the stream (a replayed run, a stale stream,
no stream, a missing rigid body)."""
from __future__ import annotations

import csv
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import installed_program
from test_mocap_udp import free_port as free_udp_port
from test_snake_controller import EXIT, paper_config, read_rows

natnet = pytest.importorskip("natnet")  # a test dependency, never used by the product

EXIT_POSE_SOURCE = 14  # snake-controller: the pose source never started or was invalid (docs/firmware.md)
RATE = 100.0
HEIGHT = 0.05


def serve_program() -> str:
    return installed_program("snake-natnet-serve")


def write_log(path: Path, seconds: float = 2.0, rate: float = RATE) -> list[tuple[float, ...]]:
    """A log.csv whose rows fall exactly on the stream's frame times: frame k is row k."""
    rows = []
    for k in range(int(seconds * rate) + 1):
        t = k / rate
        rows.append((t, 0.1 + 0.02 * t, -0.3 + 0.01 * t, 0.2 + 0.3 * t, -0.5 + 0.01 * t, -0.25, -0.1 * t))
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "x_h", "y_h", "theta_h", "x_k", "y_k", "theta_k", "u_0"])  # extra columns are ignored
        for r in rows:
            w.writerow([f"{v:.9f}" for v in r] + ["0"])
    return rows


class Server:
    """snake-natnet-serve as a child process; `port` from its ready line."""

    def __init__(self, *args: str, prefix: list[str] | None = None):
        cmd = [*(prefix or []), sys.executable, "-m", "snakecpp", "natnet-serve", *args]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.ready = self.proc.stdout.readline()
        assert self.ready.startswith("natnet-serve ready"), self.ready + self.proc.stderr.read()
        fields = dict(item.split("=", 1) for item in self.ready.split()[2:])
        self.port = int(fields["command_port"])
        self.fields = fields

    def finish(self, timeout: float = 30) -> str:
        try:
            _, err = self.proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.terminate()
            _, err = self.proc.communicate()
        return err

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.proc.poll() is None:
            self.proc.terminate()
            self.proc.communicate()


def receive(port: int, seconds: float, multicast: bool = False) -> tuple[list, list, object]:
    """Frames, model definitions and server info received by the `natnet` peer."""
    frames, descs = [], []
    client = natnet.NatNetClient(server_ip_address="127.0.0.1", local_ip_address="127.0.0.1",
                                 use_multicast=multicast, command_port=port)
    client.on_data_frame_received_event.handlers.append(frames.append)
    client.on_data_description_received_event.handlers.append(descs.append)
    with client:
        info = client.server_info
        client.request_modeldef()
        t_end = time.monotonic() + seconds
        while time.monotonic() < t_end:
            client.update_sync()
            time.sleep(0.002)
    return frames, descs, info


def expected_motive(row: tuple[float, ...], body: int) -> tuple[tuple[float, float, float], tuple[float, ...]]:
    """Motive's Y-up pose of a floor pose (x, y, yaw): X = x, Y = height, Z = -y, a rotation about +Y."""
    x, y, yaw = row[1:4] if body == 1 else row[4:7]
    return (x, HEIGHT, -y), (0.0, math.sin(yaw / 2), 0.0, math.cos(yaw / 2))


@pytest.mark.parametrize("version", ["3.0", "3.1", "4.0", "4.1"])
def test_natnet_peer_receives_the_model_definitions_and_the_poses(tmp_path, version):
    rows = write_log(tmp_path / "log.csv")
    with Server("--from", str(tmp_path / "log.csv"), "--rate", str(RATE), "--command-port", "0", "--version",
                version, "--wait-client", "10") as srv:
        frames, descs, info = receive(srv.port, seconds=len(rows) / RATE + 0.5)
        err = srv.finish()
    assert srv.proc.returncode == 0, err
    assert str(info.nat_net_protocol_version).startswith(version)
    assert len(descs) == 1
    assert [(b.name, b.id_num) for b in descs[0].rigid_bodies] == [("head", 1), ("tail", 2)]
    # Every frame the server made reached the peer (loopback, no fault), each in its place.
    sent = int(err.split(" sent,")[0].split()[-1])
    assert len(frames) == sent == len(rows), err
    numbers = [f.prefix.frame_number for f in frames]
    assert numbers == list(range(1, len(rows) + 1))
    for f in frames:
        row = rows[f.prefix.frame_number - 1]
        for rb in f.rigid_bodies:
            pos, quat = expected_motive(row, rb.id_num)
            assert rb.tracking_valid
            assert rb.pos == pytest.approx(pos, abs=2e-7)    # float32 of values under 1 m
            assert rb.rot == pytest.approx(quat, abs=2e-7)
        assert f.suffix.stamp_transmit >= f.suffix.stamp_camera_mid_exposure > 0


def test_stream_server_binding_sends_floor_poses_the_peer_reads_as_motive_poses():
    """snakecpp._core.natnet.StreamServer, as the HIL plant streams with it: each send is one frame, numbered in
    order, with both bodies at the Motive poses of the floor poses given."""
    import threading

    from snakecpp import _core

    server = _core.natnet.StreamServer(command_port=0, application="snakecpp test")
    poses = [((0.01 * k, -0.02 * k, 0.03 * k), (-0.5, 0.1 * k, -0.2)) for k in range(200)]
    stop = threading.Event()

    def stream():
        while server.subscribers == 0 and not stop.is_set():
            server.serve_commands(0.01)
        for head, tail in poses:
            if stop.is_set():
                return
            server.send_floor_poses(list(head), list(tail), age=0.004, height=HEIGHT)
            server.serve_commands(0.005)

    th = threading.Thread(target=stream)
    th.start()
    try:
        frames, descs, info = receive(server.command_port, seconds=2.5)
    finally:
        stop.set()
        th.join()
    assert [(b.name, b.id_num) for b in descs[0].rigid_bodies] == [("head", 1), ("tail", 2)]
    assert server.frames_sent == len(poses) and len(frames) == len(poses)
    assert [f.prefix.frame_number for f in frames] == list(range(1, len(poses) + 1))
    for f in frames:
        head, tail = poses[f.prefix.frame_number - 1]
        row = (0.0, *head, *tail)
        for rb in f.rigid_bodies:
            pos, quat = expected_motive(row, rb.id_num)
            assert rb.tracking_valid
            assert rb.pos == pytest.approx(pos, abs=1e-6)
            assert rb.rot == pytest.approx(quat, abs=1e-6)
        # The age given is the latency the stamps tell (10 MHz ticks: camera mid-exposure to transmit).
        age = (f.suffix.stamp_transmit - f.suffix.stamp_camera_mid_exposure) / 1e7
        assert 0.004 <= age < 0.004 + 0.005
    with pytest.raises(ValueError, match="age must be 0..10 s"):
        server.send_floor_poses([0, 0, 0], [0, 0, 0], age=-1.0)
    with pytest.raises(ValueError, match="head must be 3 finite numbers"):
        server.send_floor_poses([0, math.nan, 0], [0, 0, 0])


def test_natnet_peer_receives_a_motive_take_under_its_own_body_names(tmp_path):
    from snakecpp import _core
    from snakecpp.testing.synthetic_take import Truth, make_recording

    take, _ = make_recording(tmp_path, Truth(), seed=3, duration=2)
    d = _core.calib.read_motive_csv(str(take), "y", "snake_head", "snake_tail")
    with Server("--from", str(take), "--rate", "120", "--command-port", "0", "--wait-client", "10",
                "--head-body", "snake_head", "--tail-body", "snake_tail") as srv:
        assert srv.fields["source"] == "motive"
        frames, descs, _ = receive(srv.port, seconds=2.5)
        srv.finish()
    assert [b.name for b in descs[0].rigid_bodies] == ["head", "tail"]
    assert len(frames) >= 200
    # Frame k is at take time (k - 1) / 120 s; the take's frames are 120 Hz too, so frame k is the take's row k-1.
    for f in frames[::20]:
        k = f.prefix.frame_number - 1
        head = next(rb for rb in f.rigid_bodies if rb.id_num == 1)
        if not d.head.valid[k]:
            assert not head.tracking_valid
            continue
        assert head.pos[0] == pytest.approx(d.head.x[k], abs=1e-6)
        assert -head.pos[2] == pytest.approx(d.head.y[k], abs=1e-6)
        yaw = 2 * math.atan2(head.rot[1], head.rot[3])
        assert math.remainder(yaw - d.head.yaw[k], 2 * math.pi) == pytest.approx(0, abs=1e-6)


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return c - h, c + h


def test_natnet_serve_faults_drop_invalidate_and_delay_frames(tmp_path):
    rows = write_log(tmp_path / "log.csv", seconds=4.0)
    with Server("--from", str(tmp_path / "log.csv"), "--rate", str(RATE), "--command-port", "0", "--wait-client",
                "10", "--fault", "drop=0.2,invalid=0.3,latency=0.02", "--seed", "4") as srv:
        frames, _, _ = receive(srv.port, seconds=len(rows) / RATE + 0.5)
        srv.finish()
    n = len(rows)
    got = {f.prefix.frame_number for f in frames}
    lo, hi = wilson(len(got), n)
    assert lo <= 0.8 <= hi, (len(got), n)            # 20 % dropped: the received share's interval holds 0.8
    invalid = sum(1 for f in frames if not all(rb.tracking_valid for rb in f.rigid_bodies))
    lo, hi = wilson(invalid, len(frames))
    assert lo <= 0.3 <= hi, (invalid, len(frames))
    # latency = 20 ms: each frame leaves 20 ms after its mid-exposure stamp (10 MHz clock), within 5 ms.
    lat = [(f.suffix.stamp_transmit - f.suffix.stamp_camera_mid_exposure) / 1e7 for f in frames]
    assert min(lat) >= 0.02 and sorted(lat)[len(lat) // 2] < 0.025


@pytest.mark.parametrize("args,message", [
    (["--version", "2.9"], "--version 2.9 is not supported: need 3.0, 3.1, 4.0 or 4.1"),
    (["--rate", "0"], "--rate 0 is out of range"),
    (["--fault", "drop=2"], "--fault drop 2 is out of range"),
    (["--fault", "jitter=0.1"], "--fault jitter: unknown fault (drop, reorder, invalid, latency)"),
    (["--server", "localhost"], "--server \"localhost\" is not an IPv4 address"),
])
def test_natnet_serve_refuses_bad_arguments_naming_them(tmp_path, args, message):
    write_log(tmp_path / "log.csv")
    r = subprocess.run([serve_program(), "--from", str(tmp_path / "log.csv"), "--command-port", "0", *args],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2
    assert message in r.stderr, r.stderr


def test_natnet_serve_refuses_a_file_that_is_neither_a_take_nor_a_log(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x_h,y_h\n0,0,0\n")
    r = subprocess.run([serve_program(), "--from", str(bad)], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2
    assert 'no column "theta_h"' in r.stderr and "Format Version" in r.stderr, r.stderr
    r = subprocess.run([serve_program(), "--from", str(tmp_path / "missing.csv")], capture_output=True, text=True,
                       timeout=30)
    assert r.returncode == 2 and "cannot open" in r.stderr


# --- snake-controller on the stream -----------------------------------------------------------------------------

def natnet_config(tmp_path: Path, port: int, duration: float, name: str, extra: str = "",
                  startup_timeout: float = 5.0) -> Path:
    return paper_config(tmp_path, name, duration=duration, extra=(
        f"[mocap]\nsource = \"natnet\"\ncommand_port = {port}\nstartup_timeout = {startup_timeout}\n"
        f"stale_timeout = 0.2\n{extra}\n"))


def controller(cfg: Path, out: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([installed_program("snake-controller"), "--config", str(cfg), "--emulate", "--quiet",
                           "--out", str(out)], capture_output=True, text=True, timeout=timeout)


def max_error_after(log: Path, t0: float = 5.0) -> float:
    header, rows = read_rows(log)
    i = {c: header.index(c) for c in ("t", "e_0", "e_1", "e_3", "e_4")}
    return max(max(math.hypot(float(r[i["e_0"]]), float(r[i["e_1"]])),
                   math.hypot(float(r[i["e_3"]]), float(r[i["e_4"]]))) for r in rows if float(r[i["t"]]) > t0)


def test_snake_controller_measures_a_replayed_run_as_it_was_recorded(tmp_path):
    """A simulated-pose run's log.csv, replayed by natnet-serve in step with the loop ([mocap] play_take): every
    cycle's measured head pose is the recorded one of the same instant, within what one frame period (120 Hz) and
    the loopback's delivery allow, and the frame latency is logged.

    A replay is open loop: the head does not answer the commands, so the joints drift off the recorded run from the
    first encoder count on, and the errors and modes with them (docs/natnet.md, "Replaying a run"). The comparison
    of the closed loop is the hardware-in-the-loop run's."""
    sim = tmp_path / "sim"
    r = controller(paper_config(tmp_path, "sim.toml", duration=8.0), sim)
    assert r.returncode == 0, r.stderr
    with Server("--from", str(sim / "log.csv"), "--rate", "120", "--command-port", "0", "--play-on-request") as srv:
        cfg = natnet_config(tmp_path, srv.port, 7.5, "nat.toml", "play_take = true\n")
        r = controller(cfg, tmp_path / "nat")
        err = srv.finish(timeout=5)
    assert r.returncode == 0, r.stderr + err
    assert "1 plays" in err, err
    src = json.loads((tmp_path / "nat" / "controller.json").read_text())["pose_source"]
    assert src["name"] == "natnet" and src["natnet_version"] == "4.1"
    assert (src["head_id"], src["tail_id"]) == (1, 2)
    assert src["malformed"] == src["out_of_order"] == src["untracked"] == 0
    assert src["accepted"] >= 7.5 * 120 * 0.95
    hs, rs = read_rows(sim / "log.csv")
    hn, rn = read_rows(tmp_path / "nat" / "log.csv")
    cols = [hs.index(c) for c in ("x_h", "y_h", "theta_h")]
    rec = [[float(row[c]) for c in cols] for row in rs]
    got = [[float(row[hn.index(c)]) for c in ("x_h", "y_h", "theta_h")] for row in rn]
    dt = 0.05
    speed = max(math.hypot(rec[k + 1][0] - rec[k][0], rec[k + 1][1] - rec[k][1]) / dt for k in range(len(rec) - 1))
    turn = max(abs(rec[k + 1][2] - rec[k][2]) / dt for k in range(len(rec) - 1))
    lag = 1 / 120 + 0.012  # a frame period, plus the cycle's and the loopback's scheduling
    assert len(got) == 150
    for k in range(1, len(got)):
        assert math.hypot(got[k][0] - rec[k][0], got[k][1] - rec[k][1]) <= speed * lag + 1e-6, k
        assert abs(got[k][2] - rec[k][2]) <= turn * lag + 1e-6, k
    # The frame latency (mid-exposure to transmit) is logged every cycle. natnet-serve stamps a frame's exposure
    # at its due time, so its latency is its own lateness in sending: under 1 ms typically, and a few ms when a
    # loaded machine wakes it late (6.8 ms seen with the test suite running on 2 cores); never negative or NaN.
    lat = sorted(float(row[hn.index("pose_latency")]) for row in rn)
    assert all(0 <= v < 0.05 for v in lat), lat[-1]
    assert lat[len(lat) // 2] < 1e-3, lat[len(lat) // 2]


def test_snake_controller_stops_on_a_stale_stream_and_refuses_none(tmp_path):
    write_log(tmp_path / "log.csv", seconds=1.5)
    with Server("--from", str(tmp_path / "log.csv"), "--rate", str(RATE), "--command-port", "0",
                "--play-on-request") as srv:
        r = controller(natnet_config(tmp_path, srv.port, 5.0, "stale.toml", "play_take = true\n"), tmp_path / "s")
        srv.finish(timeout=5)
    assert r.returncode == EXIT["stale_pose"], r.stderr
    assert "natnet source" in r.stderr and "stale_timeout" in r.stderr
    # Nobody on the port: refused before anything moves, naming the address.
    port = free_udp_port()
    r = controller(natnet_config(tmp_path, port, 2.0, "none.toml", startup_timeout=0.5), tmp_path / "n")
    assert r.returncode == EXIT_POSE_SOURCE, r.stderr
    assert f"no server info from 127.0.0.1:{port}" in r.stderr, r.stderr


def test_snake_controller_names_a_rigid_body_the_server_does_not_have(tmp_path):
    write_log(tmp_path / "log.csv", seconds=5)
    with Server("--from", str(tmp_path / "log.csv"), "--command-port", "0") as srv:
        r = controller(natnet_config(tmp_path, srv.port, 2.0, "body.toml", "head_body = \"snake_head\"\n"),
                       tmp_path / "b")
    assert r.returncode == EXIT_POSE_SOURCE, r.stderr
    assert 'no rigid body "snake_head" in the server\'s model definitions (rigid bodies: "head" id 1 "tail" id 2)' \
        in r.stderr, r.stderr


# --- multicast, in a network namespace of the test's own (the host's loopback has no multicast) -----------------

def _netns_available() -> bool:
    if not (shutil.which("unshare") and shutil.which("ip")):
        return False
    r = subprocess.run(["unshare", "-n", "true"], capture_output=True)
    return r.returncode == 0


# A statement of its own: an "a && b && server &" list would background the whole list in a subshell, and a kill of
# that job would leave the server running after the test (it did, in every run, until 25 Dec).
NETNS_SETUP = "ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo || exit 97; "


@pytest.mark.skipif(not _netns_available(), reason="needs unshare -n (a network namespace) and ip")
def test_multicast_stream_reaches_the_peer_and_snake_controller_in_a_network_namespace(tmp_path):
    rows = write_log(tmp_path / "log.csv", seconds=12.0)
    peer = tmp_path / "peer.py"
    peer.write_text(
        "import json, sys, time\nimport natnet\n"
        "frames = []\n"
        "c = natnet.NatNetClient(server_ip_address='127.0.0.1', local_ip_address='127.0.0.1', use_multicast=True,"
        " command_port=int(sys.argv[1]))\n"
        "c.on_data_frame_received_event.handlers.append(frames.append)\n"
        "with c:\n"
        "    t = time.monotonic()\n"
        "    while time.monotonic() - t < 1.0:\n"
        "        c.update_sync(); time.sleep(0.002)\n"
        "print(json.dumps([f.prefix.frame_number for f in frames]))\n")
    cfg = natnet_config(tmp_path, 1510, 3.0, "mc.toml", "multicast = true\n")
    script = (
        NETNS_SETUP +
        f"{sys.executable} -m snakecpp natnet-serve --from {tmp_path / 'log.csv'} --multicast --rate 100 --loop "
        f"> {tmp_path / 'serve.out'} 2> {tmp_path / 'serve.err'} & "
        f"sleep 0.5 && {sys.executable} {peer} 1510 > {tmp_path / 'peer.json'} && "
        f"{installed_program('snake-controller')} --config {cfg} --emulate --quiet --out {tmp_path / 'mc'}; "
        "rc=$?; kill %1; wait %1; exit $rc")
    r = subprocess.run(["unshare", "-n", "bash", "-c", script], capture_output=True, text=True, timeout=120,
                       env={**os.environ, "PYTHONPATH": os.environ.get("PYTHONPATH", "")})
    assert "mode=multicast" in (tmp_path / "serve.out").read_text()
    numbers = json.loads((tmp_path / "peer.json").read_text())
    assert len(numbers) >= 80 and numbers == sorted(numbers)   # about 100 frames in 1 s, in order
    assert r.returncode == 0, r.stderr
    src = json.loads((tmp_path / "mc" / "controller.json").read_text())["pose_source"]
    assert src["accepted"] >= 250 and src["malformed"] == 0, src


@pytest.mark.parametrize("extra,message", [
    ('server = "motive.local"', '[mocap] server = "motive.local" is not an IPv4 address'),
    ('local_interface = "eth0"', '[mocap] local_interface = "eth0" is not an IPv4 address'),
    ('multicast_group = "10.0.0.1"', '[mocap] multicast_group = "10.0.0.1" is not a multicast address'),
    ("command_port = 70000", "command_port = 70000 is out of range"),
    ('source = "vicon"', '"simulated", "udp", "natnet"'),
])
def test_natnet_config_errors_name_the_key_and_the_allowed_values(tmp_path, extra, message):
    import snakecpp as sc

    cfg = paper_config(tmp_path, extra=f"[mocap]\n{extra}\n")
    with pytest.raises(ValueError) as e:
        sc.load_config(str(cfg))
    assert message in str(e.value), str(e.value)
