"""The Python surface of the Dynamixel part: the control table, the encoders, Bus and the in-process Emulator
(virtual clock), including faults ending in a retry or a BusError that names the servo."""
from __future__ import annotations

import math
import time

import pytest

from snakecpp import dynamixel as dxl

BAUD = 1_000_000


@pytest.fixture()
def emu():
    with dxl.Emulator(ids=range(1, 6), baud=BAUD, virtual_time=True, return_delay=0) as e:
        yield e


@pytest.fixture()
def bus(emu):
    b = dxl.Bus(emu.port, baud=BAUD, latency_allowance=0.1)  # generous for loaded CI machines
    yield b
    b.close()


def test_control_table_from_the_emanual():
    table = {it["name"]: it for it in dxl.control_table()}
    assert table["Goal Velocity"]["address"] == 104 and table["Goal Velocity"]["size"] == 4
    assert table["Present Position"]["access"] == "R"
    assert table["Operating Mode"]["area"] == "EEPROM"
    assert table["Bus Watchdog"]["address"] == 98 and table["Bus Watchdog"]["unit"] == "20 msec"
    assert table["Velocity Limit"]["initial"] == 135
    assert dxl.item("present_velocity")["address"] == 128
    with pytest.raises(ValueError, match="unknown XH430-V350-R control-table item"):
        dxl.item("Goal Speed")
    assert dxl.position_to_rad(2048) == 0.0
    assert dxl.rad_to_position(math.pi / 2) == 3072
    assert dxl.velocity_to_rad_s(100) == pytest.approx(100 * 0.229 * 2 * math.pi / 60)
    assert dxl.rad_s_to_velocity(dxl.velocity_to_rad_s(-57)) == -57


def test_encoders_match_the_emanual():
    assert dxl.ping_packet(1).hex(" ") == "ff ff fd 00 01 03 00 01 19 4e"
    assert dxl.crc16(bytes.fromhex("ffff fd00 0103 0001")) == 0x4E19
    assert dxl.sync_write_packet(116, 4, [(1, (150).to_bytes(4, "little")), (2, (170).to_bytes(4, "little"))])[-2:] \
        == bytes([0x82, 0x87])
    with pytest.raises(ValueError, match="id = 253 is out of range"):
        dxl.ping_packet(253)


def test_bus_against_in_process_emulator(emu, bus):
    assert [s["id"] for s in bus.scan(0, 10)] == [1, 2, 3, 4, 5]
    assert bus.ping(3)["model_number"] == dxl.MODEL_NUMBER
    for i in range(1, 6):
        bus.write(i, "Operating Mode", 1)
        bus.write(i, "Profile Acceleration", 0)
        bus.write(i, "Torque Enable", 1)
    bus.sync_write("Goal Velocity", {i: 20 * i for i in range(1, 6)})
    emu.advance(1.0)
    vel = bus.sync_read(range(1, 6), "Present Velocity", fast=True)
    assert vel == {i: 20 * i for i in range(1, 6)}
    pos = bus.sync_read(range(1, 6), "Present Position")
    for i in range(1, 6):
        expected = 2048 + 20 * i * 0.229 * 4096 / 60
        assert abs(pos[i] - expected) <= 2
        assert emu.state(i)["position_rad"] == pytest.approx(dxl.position_to_rad(pos[i]), abs=2e-3)
    group = dxl.SyncReadGroup(128, 8, [1, 2, 3, 4, 5])
    group.read(bus)
    assert group.last_was_fast
    assert group.value(4, "Present Velocity") == 80
    w = dxl.SyncWriteGroup("Goal Velocity", [1, 2, 3, 4, 5])
    for i in range(1, 6):
        w.set(i, "Goal Velocity", 0)
    with pytest.raises(ValueError, match="Goal Velocity = 5000 is out of range"):
        w.set(1, "Goal Velocity", 5000)
    w.write(bus)
    emu.advance(0.01)
    assert all(s["velocity_rad_s"] == 0 for s in emu.states())


def test_servo_errors_raise_named_bus_errors(emu, bus):
    bus.write(2, "Torque Enable", 1)
    with pytest.raises(dxl.BusError, match="servo 2: Access Error"):
        bus.write(2, "Return Delay Time", 0)
    assert bus.last_status["error_name"] == "Access Error"
    with pytest.raises(dxl.BusError, match="servo 9: timeout"):
        bus.ping(9)
    with pytest.raises(ValueError, match="read-only"):
        bus.write(2, "Present Position", 1)


def test_faults_retry_or_name_the_servo(emu, bus):
    for kind in ("drop", "crc", "garbage", "rxcrc"):
        emu.inject(kind, 1)
        assert bus.ping(1)["id"] == 1
    emu.inject("rxcrc", 3)
    with pytest.raises(dxl.BusError, match="servo 1: CRC Error"):
        bus.write(1, "LED", 1)
    assert emu.stats["rx_corrupted"] == 4
    emu.inject("drop", 3)
    with pytest.raises(dxl.BusError, match="servo 1: timeout.*3 attempts"):
        bus.read(1, "Present Position")
    emu.inject_hardware_error(4, 0x20)
    assert bus.read(4, "Hardware Error Status") == 0x20
    assert bus.last_status["alert"]
    bus.reboot(4)
    assert bus.read(4, "Hardware Error Status") == 0
    emu.set_absent(5)
    with pytest.raises(dxl.BusError, match="servo 5"):
        bus.sync_read([1, 2, 3, 4, 5], "Present Position", fast=True)
    with pytest.raises(ValueError, match=r"fault spec .drop=1.5.*0 <= P <= 1"):
        emu.set_faults(["drop=1.5"])


def test_virtual_clock_runs_faster_than_real_time(emu, bus):
    bus.write(1, "Operating Mode", 1)
    bus.write(1, "Torque Enable", 1)
    bus.write(1, "Bus Watchdog", 10)  # 200 ms
    t0 = time.perf_counter()
    for _ in range(1200):  # 12 s of virtual time at 100 Hz, with a live bus write every cycle
        bus.sync_write("Goal Velocity", {1: 50})
        emu.advance(0.01)
    wall = time.perf_counter() - t0
    assert emu.time == pytest.approx(12.0)
    assert not emu.state(1)["watchdog_error"]
    assert wall < 12.0 / 2  # at least twice as fast as real time, even on a loaded CI machine
    emu.advance(0.3)  # the loop dies
    assert emu.state(1)["watchdog_error"]
    assert bus.read(1, "Bus Watchdog") == -1


def test_indirect_mapping_lets_one_sync_write_reach_two_items(emu, bus):
    for i in (1, 2):
        bus.write(i, "Operating Mode", 1 if i == 1 else 3)
        bus.map_indirect(i, 1, "Goal Velocity" if i == 1 else "Goal Position")
        bus.write(i, "Torque Enable", 1)
    bus.write_bytes(1, 224, (40).to_bytes(4, "little"))
    assert bus.read(1, "Goal Velocity") == 40
    bus.write_bytes(2, 224, (2500).to_bytes(4, "little"))
    emu.advance(1.0)
    assert emu.state(2)["present_position"] == 2500
    assert bus.sync_read_bytes([1, 2], 224, 4) == {1: (40).to_bytes(4, "little"), 2: (2500).to_bytes(4, "little")}


def test_emulated_servo_of_another_model():
    with dxl.Emulator(ids=[1, 2, 3], baud=1_000_000, virtual_time=True, return_delay=0, models={2: 1020}) as emu:
        bus = dxl.Bus(emu.port, baud=1_000_000)
        assert [bus.ping(i)["model_number"] for i in (1, 2, 3)] == [1040, 1020, 1040]
        assert bus.read(2, "Model Number") == 1020
        assert emu.state(2)["model_number"] == 1020 and emu.state(2)["torque_enables"] == 0
        bus.write(2, "Torque Enable", 1)
        bus.write(2, "Torque Enable", 0)
        bus.write(2, "Torque Enable", 1)
        emu.advance(0.01)
        assert emu.state(2)["torque_enables"] == 2 and emu.state(1)["torque_enables"] == 0
        bus.close()
    with pytest.raises(ValueError, match="no emulated servo has this ID"):
        dxl.Emulator(ids=[1], models={5: 1020})
