"""The official ROBOTIS Python SDK (PyPI dynamixel-sdk) as an independent peer.

* Pointed at the standalone `snake-dxl-emulator` through its pseudo-terminal, the SDK pings, reads, writes,
  sync-reads, fast-sync-reads, sync-writes and bulk-reads correctly.
* For the same requests our encoder's bytes equal the SDK's, except where the body contains FF FF FD: the SDK
  does not byte-stuff what it sends (its addStuffing() rebinds a local list, so the caller's packet stays
  unstuffed). The consequences for both sides are pinned down below and documented in docs/dynamixel.md.
"""
from __future__ import annotations

import select
import shutil
import subprocess
import sys
import time
from pathlib import Path

import dynamixel_sdk as sdk
import pytest

from snakecpp import dynamixel as dxl


BAUD = 1_000_000
IDS = (1, 2, 3)



def emulator_binary() -> str:
    """Path of the installed snake-dxl-emulator (next to the interpreter, or on PATH)."""
    here = Path(sys.executable).parent / "snake-dxl-emulator"
    if here.exists():
        return str(here)
    found = shutil.which("snake-dxl-emulator")
    if not found:
        raise RuntimeError("snake-dxl-emulator is not installed (pip install . puts it next to python)")
    return found


class StandaloneEmulator:
    """Runs `snake-dxl-emulator ARGS`, reads the pty path from its first line, stops it on close()."""

    def __init__(self, *args: str, timeout: float = 10.0):
        self.proc = subprocess.Popen([emulator_binary(), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     stdin=subprocess.DEVNULL)
        ready, _, _ = select.select([self.proc.stdout], [], [], timeout)
        if not ready:
            self.close()
            raise RuntimeError("snake-dxl-emulator printed no device path within %.0f s" % timeout)
        self.path = self.proc.stdout.readline().decode().strip()
        if not self.path.startswith("/dev/"):
            err = self.proc.stderr.read().decode() if self.proc.poll() is not None else ""
            self.close()
            raise RuntimeError(f"unexpected first line {self.path!r}: {err}")

    def close(self) -> str:
        """Stops the program; returns its stderr (the counters)."""
        if self.proc.poll() is None:
            self.proc.terminate()
        try:
            _, err = self.proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            _, err = self.proc.communicate()
        return err.decode()


class CapturePort(sdk.PortHandler):
    """A PortHandler that records what the SDK writes and never receives anything."""

    def __init__(self):
        super().__init__("capture")
        self.sent: list[bytes] = []
        self.is_open = True
        self.baudrate = 1_000_000
        self.tx_time_per_byte = 0.01

    @property
    def is_using(self):
        return False  # the SDK marks the port busy after a send-only call; a capture never is

    @is_using.setter
    def is_using(self, value):
        pass

    def clearPort(self):
        pass

    def writePort(self, packet):
        self.sent.append(bytes(packet))
        return len(packet)

    def readPort(self, length):
        return b""

    def isPacketTimeout(self):
        return True

    def last(self) -> bytes:
        return self.sent[-1]



@pytest.fixture(scope="module")
def emulator():
    emu = StandaloneEmulator("--ids", "1-3", "--baud", str(BAUD), "--return-delay", "0")
    yield emu
    counters = emu.close()
    assert "packets in" in counters


@pytest.fixture()
def sdk_port(emulator, monkeypatch):
    # The SDK's timeouts assume a 16 ms USB latency timer (34 ms + wire time) and it never retries; on a loaded
    # two-core CI machine the emulator's thread may need longer to be scheduled, so allow a 100 ms "timer".
    monkeypatch.setattr(sdk.port_handler, "LATENCY_TIMER", 100)
    port = sdk.PortHandler(emulator.path)
    assert port.openPort()
    assert port.setBaudRate(BAUD)
    yield port, sdk.PacketHandler(2.0)
    port.closePort()


def test_first_line_is_the_pty_path(emulator):
    assert emulator.path.startswith("/dev/pts/")


def test_sdk_ping_and_broadcast_ping(sdk_port):
    port, ph = sdk_port
    model, result, error = ph.ping(port, 2)
    assert (model, result, error) == (dxl.MODEL_NUMBER, sdk.COMM_SUCCESS, 0)
    _, result, _ = ph.ping(port, 9)
    assert result == sdk.COMM_RX_TIMEOUT
    found, result = ph.broadcastPing(port)
    assert result == sdk.COMM_SUCCESS
    assert sorted(found) == list(IDS)
    assert all(v[0] == 1040 for v in found.values())


def test_ping_info_agrees_with_the_sdk(sdk_port, emulator):
    """Our Bus's PingInfo and BusStatus, and the SDK's answers, read from the same servos: model number and
    firmware of each, and the same no-answer for an absent ID."""
    port, ph = sdk_port
    theirs, result = ph.broadcastPing(port)
    assert result == sdk.COMM_SUCCESS
    _, missing, _ = ph.ping(port, 9)
    assert missing == sdk.COMM_RX_TIMEOUT
    port.closePort()
    bus = dxl.Bus(emulator.path, baud=BAUD, latency_allowance=0.1)
    try:
        ours = {p.id: [p.model_number, p.firmware] for p in bus.broadcast_ping(0.2)}
        assert ours == theirs == {i: [1040, 46] for i in IDS}
        assert [(p.id, p.model_number, p.firmware) for p in bus.scan(0, 9)] == [(i, 1040, 46) for i in IDS]
        with pytest.raises(dxl.BusError):
            bus.ping(9)
        assert bus.last_status.fault == dxl.Fault.TIMEOUT and bus.last_status.id == 9
    finally:
        bus.close()
        port.openPort()


def test_sdk_read_write(sdk_port):
    port, ph = sdk_port
    assert ph.write1ByteTxRx(port, 1, 64, 0) == (sdk.COMM_SUCCESS, 0)  # torque off
    assert ph.write4ByteTxRx(port, 1, 116, 3000) == (sdk.COMM_SUCCESS, 0)
    assert ph.read4ByteTxRx(port, 1, 116) == (3000, sdk.COMM_SUCCESS, 0)
    assert ph.read2ByteTxRx(port, 1, 0) == (1040, sdk.COMM_SUCCESS, 0)
    # The servo's rules reach the SDK: Goal Velocity beyond Velocity Limit (135) is a Data Limit Error.
    result, error = ph.write4ByteTxRx(port, 1, 104, 500)
    assert result == sdk.COMM_SUCCESS and error == 6
    # EEPROM locked while the torque is on: Access Error.
    assert ph.write1ByteTxRx(port, 1, 64, 1) == (sdk.COMM_SUCCESS, 0)
    result, error = ph.write1ByteTxRx(port, 1, 11, 1)
    assert error == 7
    assert ph.write1ByteTxRx(port, 1, 64, 0) == (sdk.COMM_SUCCESS, 0)


def test_sdk_sync_write_then_sync_and_fast_sync_read(sdk_port):
    port, ph = sdk_port
    for i in IDS:
        assert ph.write1ByteTxRx(port, i, 64, 0)[0] == sdk.COMM_SUCCESS
        assert ph.write1ByteTxRx(port, i, 11, 3)[0] == sdk.COMM_SUCCESS  # position mode
        assert ph.write4ByteTxRx(port, i, 112, 0)[0] == sdk.COMM_SUCCESS
        assert ph.write1ByteTxRx(port, i, 64, 1)[0] == sdk.COMM_SUCCESS
    goals = {1: 1000, 2: 2500, 3: 4000}
    sw = sdk.GroupSyncWrite(port, ph, 116, 4)
    for i, g in goals.items():
        assert sw.addParam(i, list(g.to_bytes(4, "little")))
    assert sw.txPacket() == sdk.COMM_SUCCESS
    # Goal Position is stored at once; Present Position follows in real time.
    sr = sdk.GroupSyncRead(port, ph, 116, 4)
    for i in IDS:
        sr.addParam(i)
    assert sr.txRxPacket() == sdk.COMM_SUCCESS
    assert {i: sr.getData(i, 116, 4) for i in IDS} == goals
    fast = sdk.GroupSyncRead(port, ph, 116, 4)
    for i in IDS:
        fast.addParam(i)
    assert fast.fastSyncRead() == sdk.COMM_SUCCESS
    assert {i: fast.getData(i, 116, 4) for i in IDS} == goals
    # Present Velocity + Present Position in one fast read (8 bytes), as the controller reads them.
    state = sdk.GroupSyncRead(port, ph, 128, 8)
    for i in IDS:
        state.addParam(i)
    deadline = time.time() + 5
    while True:
        assert state.fastSyncRead() == sdk.COMM_SUCCESS
        pos = {i: state.getData(i, 132, 4) for i in IDS}
        if pos == goals or time.time() > deadline:
            break
        time.sleep(0.05)
    assert pos == goals
    for i in IDS:
        assert ph.write1ByteTxRx(port, i, 64, 0)[0] == sdk.COMM_SUCCESS


def test_sdk_bulk_read(sdk_port):
    port, ph = sdk_port
    br = sdk.GroupBulkRead(port, ph)
    assert br.addParam(1, 0, 2)     # Model Number
    assert br.addParam(3, 146, 1)   # Present Temperature
    assert br.txRxPacket() == sdk.COMM_SUCCESS
    assert br.getData(1, 0, 2) == 1040
    assert br.getData(3, 146, 1) == 30


def test_sdk_unstuffed_write_of_ff_ff_fd_is_accepted(sdk_port):
    """Homing Offset -131073 = bytes FF FF FD FF. The SDK sends them unstuffed; the emulator (like a servo)
    delimits by the length field, finds no FF FF FD FD, and stores the right value; the reply it sends back is
    stuffed and the SDK's reader removes the stuffing."""
    port, ph = sdk_port
    assert ph.write1ByteTxRx(port, 2, 64, 0)[0] == sdk.COMM_SUCCESS
    raw = (-131073) & 0xFFFFFFFF
    assert ph.write4ByteTxRx(port, 2, 20, raw) == (sdk.COMM_SUCCESS, 0)
    assert ph.read4ByteTxRx(port, 2, 20) == (raw, sdk.COMM_SUCCESS, 0)
    assert ph.write4ByteTxRx(port, 2, 20, 0) == (sdk.COMM_SUCCESS, 0)


def test_sdk_unstuffed_ff_ff_fd_fd_loses_a_byte(sdk_port, emulator):
    """Data FF FF FD FD written by the SDK arrive unstuffed; the receiver must read FF FF FD FD as stuffing and
    drops the last FD: Indirect Data 1..4 get FF FF FD and the fourth byte is never written. Our driver stuffs
    the same write (FF FF FD FD FD) and the data arrive whole."""
    port, ph = sdk_port
    data = [0xFF, 0xFF, 0xFD, 0xFD]
    assert ph.writeTxRx(port, 3, 224, 4, [0, 0, 0, 0]) == (sdk.COMM_SUCCESS, 0)
    assert ph.writeTxRx(port, 3, 224, 4, data) == (sdk.COMM_SUCCESS, 0)
    got, result, _ = ph.readTxRx(port, 3, 224, 4)
    assert result == sdk.COMM_SUCCESS
    assert list(got) == [0xFF, 0xFF, 0xFD, 0x00]  # the SDK's write lost its last byte
    port.closePort()
    bus = dxl.Bus(emulator.path, baud=BAUD, latency_allowance=0.1)
    bus.write_bytes(3, 224, bytes(data))
    assert bus.read_bytes(3, 224, 4) == bytes(data)
    bus.close()
    port.openPort()


# ---- byte equality of the encoders --------------------------------------------------------------------

@pytest.fixture()
def capture():
    return CapturePort(), sdk.PacketHandler(2.0)


def test_bytes_equal_single_instructions(capture):
    cap, ph = capture
    ph.ping(cap, 1)
    assert cap.last() == dxl.ping_packet(1)
    ph.read4ByteTxRx(cap, 7, 132)
    assert cap.last() == dxl.read_packet(7, 132, 4)
    ph.read2ByteTxRx(cap, 7, 0)
    assert cap.last() == dxl.read_packet(7, 0, 2)
    ph.write4ByteTxRx(cap, 1, 116, 512)
    assert cap.last() == dxl.write_packet(1, 116, (512).to_bytes(4, "little"))
    ph.write1ByteTxRx(cap, 3, 64, 1)
    assert cap.last() == dxl.write_packet(3, 64, b"\x01")
    ph.write2ByteTxOnly(cap, 3, 102, 0x1234)
    assert cap.last() == dxl.write_packet(3, 102, b"\x34\x12")
    ph.regWriteTxRx(cap, 1, 104, 4, [0xC8, 0, 0, 0])
    assert cap.last() == dxl.reg_write_packet(1, 104, bytes([0xC8, 0, 0, 0]))
    ph.action(cap, 1)
    assert cap.last() == dxl.action_packet(1)
    ph.reboot(cap, 4)
    assert cap.last() == dxl.reboot_packet(4)
    ph.factoryReset(cap, 1, 0x01)
    assert cap.last() == dxl.factory_reset_packet(1, 0x01)
    ph.broadcastPing(cap)
    assert cap.last() == dxl.ping_packet(dxl.BROADCAST_ID)
    # And the e-Manual's CRC test vector.
    assert dxl.ping_packet(1)[-2:] == bytes([0x19, 0x4E])


def test_bytes_equal_group_instructions(capture):
    cap, ph = capture
    ids = list(range(1, 18))
    sr = sdk.GroupSyncRead(cap, ph, 128, 8)
    for i in ids:
        sr.addParam(i)
    sr.txPacket()
    assert cap.last() == dxl.sync_read_packet(128, 8, ids)
    sr.fastSyncReadTxPacket()
    assert cap.last() == dxl.fast_sync_read_packet(128, 8, ids)
    assert cap.last() == dxl.sync_read_packet(128, 8, ids, fast=True)
    sw = sdk.GroupSyncWrite(cap, ph, 104, 4)
    values = {i: (-37 * i) & 0xFFFFFFFF for i in ids}
    for i in ids:
        sw.addParam(i, list(values[i].to_bytes(4, "little")))
    sw.txPacket()
    assert cap.last() == dxl.sync_write_packet(104, 4, [(i, values[i].to_bytes(4, "little")) for i in ids])
    br = sdk.GroupBulkRead(cap, ph)
    br.addParam(1, 144, 2)
    br.addParam(2, 146, 1)
    br.txPacket()
    assert cap.last() == dxl.bulk_read_packet([(1, 144, 2), (2, 146, 1)])
    br.fastBulkReadTxPacket()
    assert cap.last() == dxl.bulk_read_packet([(1, 144, 2), (2, 146, 1)], fast=True)
    bw = sdk.GroupBulkWrite(cap, ph)
    bw.addParam(1, 32, 2, [0xA0, 0x00])
    bw.addParam(2, 31, 1, [0x50])
    bw.txPacket()
    assert cap.last() == dxl.bulk_write_packet([(1, 32, b"\xa0\x00"), (2, 31, b"\x50")])


def test_bytes_differ_exactly_by_stuffing(capture):
    """Where the body contains FF FF FD, ours carries one more FD, a length one larger and another CRC; both
    decode to the same parameters, because no FD follows the pattern."""
    cap, ph = capture
    raw = (-131073) & 0xFFFFFFFF  # FF FF FD FF
    ph.write4ByteTxRx(cap, 1, 20, raw)
    theirs = cap.last()
    ours = dxl.write_packet(1, 20, raw.to_bytes(4, "little"))
    assert len(ours) == len(theirs) + 1
    assert theirs[5] + 1 == ours[5]
    assert ours[8:15] == bytes([0x14, 0x00, 0xFF, 0xFF, 0xFD, 0xFD, 0xFF])
    assert theirs[8:14] == bytes([0x14, 0x00, 0xFF, 0xFF, 0xFD, 0xFF])
    p_theirs, p_ours = dxl.parse(theirs), dxl.parse(ours)
    assert len(p_theirs) == len(p_ours) == 1
    assert p_theirs[0].params == p_ours[0].params == bytes([0x14, 0x00, 0xFF, 0xFF, 0xFD, 0xFF])
    # With FF FF FD FD in the data the SDK's packet decodes to one byte less.
    ph.writeTxRx(cap, 1, 224, 4, [0xFF, 0xFF, 0xFD, 0xFD])
    assert dxl.parse(cap.last())[0].params == bytes([0xE0, 0x00, 0xFF, 0xFF, 0xFD])
    assert dxl.parse(dxl.write_packet(1, 224, bytes([0xFF, 0xFF, 0xFD, 0xFD])))[0].params == \
        bytes([0xE0, 0x00, 0xFF, 0xFF, 0xFD, 0xFD])
