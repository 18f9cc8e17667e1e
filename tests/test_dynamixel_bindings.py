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
    table = {it.name: it for it in dxl.control_table()}
    assert table["Goal Velocity"].address == 104 and table["Goal Velocity"].size == 4
    assert table["Present Position"].access == dxl.Access.READ
    assert table["Operating Mode"].area == dxl.Area.EEPROM
    assert table["Bus Watchdog"].address == 98 and table["Bus Watchdog"].unit == "20 msec"
    assert table["Velocity Limit"].initial == 135
    assert dxl.item("present_velocity").address == 128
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
    assert [s.id for s in bus.scan(0, 10)] == [1, 2, 3, 4, 5]
    assert bus.ping(3).model_number == dxl.MODEL_NUMBER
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
        assert emu.state(i).position_rad == pytest.approx(dxl.position_to_rad(pos[i]), abs=2e-3)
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
    assert all(s.velocity_rad_s == 0 for s in emu.states())


def test_servo_errors_raise_named_bus_errors(emu, bus):
    bus.write(2, "Torque Enable", 1)
    with pytest.raises(dxl.BusError, match="servo 2: Access Error"):
        bus.write(2, "Return Delay Time", 0)
    assert bus.last_status.error_name == "Access Error"
    with pytest.raises(dxl.BusError, match="servo 9: timeout"):
        bus.ping(9)
    with pytest.raises(ValueError, match="read-only"):
        bus.write(2, "Present Position", 1)


def test_faults_retry_or_name_the_servo(emu, bus):
    for kind in ("drop", "crc", "garbage", "rxcrc"):
        emu.inject(kind, 1)
        assert bus.ping(1).id == 1
    emu.inject("rxcrc", 3)
    with pytest.raises(dxl.BusError, match="servo 1: CRC Error"):
        bus.write(1, "LED", 1)
    assert emu.stats.rx_corrupted == 4
    emu.inject("drop", 3)
    with pytest.raises(dxl.BusError, match="servo 1: timeout.*3 attempts"):
        bus.read(1, "Present Position")
    emu.inject_hardware_error(4, 0x20)
    assert bus.read(4, "Hardware Error Status") == 0x20
    assert bus.last_status.alert
    bus.reboot(4)                     # acknowledged, then the servo boots and hears nothing for 0.4 s
    with pytest.raises(dxl.BusError, match="servo 4: timeout"):
        bus.ping(4)
    emu.advance(0.41)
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
    assert not emu.state(1).watchdog_error
    assert wall < 12.0 / 2  # at least twice as fast as real time, even on a loaded CI machine
    emu.advance(0.3)  # the loop dies
    assert emu.state(1).watchdog_error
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
    assert emu.state(2).present_position == 2500
    assert bus.sync_read_bytes([1, 2], 224, 4) == {1: (40).to_bytes(4, "little"), 2: (2500).to_bytes(4, "little")}


def test_emulated_servo_of_another_model():
    with dxl.Emulator(ids=[1, 2, 3], baud=1_000_000, virtual_time=True, return_delay=0, models={2: 1020}) as emu:
        bus = dxl.Bus(emu.port, baud=1_000_000)
        assert [bus.ping(i).model_number for i in (1, 2, 3)] == [1040, 1020, 1040]
        assert bus.read(2, "Model Number") == 1020
        assert emu.state(2).model_number == 1020 and emu.state(2).torque_enables == 0
        bus.write(2, "Torque Enable", 1)
        bus.write(2, "Torque Enable", 0)
        bus.write(2, "Torque Enable", 1)
        emu.advance(0.01)
        assert emu.state(2).torque_enables == 2 and emu.state(1).torque_enables == 0
        bus.close()
    with pytest.raises(ValueError, match="no emulated servo has this ID"):
        dxl.Emulator(ids=[1], models={5: 1020})


# ---- the records: bound C++ structs, checked field by field against the emulator ------------------------------

def test_ping_info_from_ping_scan_and_broadcast_ping(emu, bus):
    info = bus.ping(3)
    assert isinstance(info, dxl.PingInfo)
    assert (info.id, info.model_number, info.firmware) == (3, 1040, 46)  # XH430-V350-R, Firmware Version (6) = 46
    assert repr(info) == "PingInfo(id=3, model_number=1040, firmware=46)"
    emu.set_absent(2)
    found = bus.scan(0, 10)
    assert [(p.id, p.model_number, p.firmware) for p in found] == [(i, 1040, 46) for i in (1, 3, 4, 5)]
    answered = bus.broadcast_ping(0.2)
    assert sorted((p.id, p.model_number) for p in answered) == [(i, 1040) for i in (1, 3, 4, 5)]
    with pytest.raises(AttributeError):
        info.model_number = 1020  # a record is a snapshot, read-only


def test_bus_status_of_success_timeout_and_answers(emu, bus):
    assert bus.read(2, "Present Position") == 2048
    st = bus.last_status
    assert isinstance(st, dxl.BusStatus)
    assert st.ok and st.fault == dxl.Fault.NONE and not st.alert and not st.transient
    assert (st.id, st.error, st.error_code, st.error_name) == (2, 0, dxl.ErrorCode.NONE, "no error")
    assert (st.instruction, st.attempts) == (0x02, 1)  # one Read
    assert st.message == "servo 2: ok (instruction 0x02, 1 attempt)"
    with pytest.raises(dxl.BusError) as e:
        bus.ping(9)
    st = bus.last_status
    assert not st.ok and st.fault == dxl.Fault.TIMEOUT and st.transient
    assert (st.id, st.instruction, st.attempts, st.error) == (9, 0x01, 3, 0)  # Ping, 1 + 2 retries
    assert st.message == str(e.value) == "servo 9: timeout, no status packet (instruction 0x01, 3 attempts)"
    assert repr(st) == "BusStatus(fault=Fault.TIMEOUT, id=9, error=0x00, instruction=0x01, attempts=3)"
    bus.write(2, "Torque Enable", 1)
    with pytest.raises(dxl.BusError):
        bus.write(2, "Return Delay Time", 0)  # EEPROM while the torque is on
    st = bus.last_status
    assert st.fault == dxl.Fault.SERVO_ERROR and not st.transient  # an answer: not retried
    assert (st.id, st.error, st.error_code, st.error_name) == (2, 7, dxl.ErrorCode.ACCESS, "Access Error")
    assert (st.instruction, st.attempts) == (0x03, 1)
    with pytest.raises(AttributeError):
        st.fault = dxl.Fault.NONE


def test_bus_status_after_crc_errors_names_the_fault(emu, bus):
    emu.inject("rxcrc", 3)  # the servo receives three damaged instructions: CRC Error each time
    with pytest.raises(dxl.BusError, match="servo 1: CRC Error"):
        bus.write(1, "LED", 1)
    st = bus.last_status
    assert st.fault == dxl.Fault.SERVO_ERROR and st.error_code == dxl.ErrorCode.CRC and st.transient
    assert (st.id, st.error, st.error_name, st.instruction, st.attempts) == (1, 3, "CRC Error", 0x03, 3)
    assert bus.read(1, "LED") == 0  # a damaged instruction does nothing
    emu.inject("crc", 3)  # three replies with a bad CRC
    with pytest.raises(dxl.BusError, match="servo 4: corrupt reply"):
        bus.read(4, "Present Position")
    st = bus.last_status
    assert st.fault == dxl.Fault.CORRUPT and st.transient and (st.id, st.error, st.attempts) == (4, 0, 3)
    assert repr(st) == "BusStatus(fault=Fault.CORRUPT, id=4, error=0x00, instruction=0x02, attempts=3)"


def test_bus_status_alert_does_not_fail_the_call(emu, bus):
    emu.inject_hardware_error(4, 0x20)  # Overload Error
    assert bus.read(4, "Hardware Error Status") == 0x20
    st = bus.last_status
    assert st.ok and st.alert and st.fault == dxl.Fault.NONE
    assert (st.id, st.error, st.error_code) == (4, 0x80, dxl.ErrorCode.NONE)
    assert "hardware alert" in st.message


def test_bus_stats_count_each_kind_of_attempt(emu, bus):
    s = bus.stats
    assert isinstance(s, dxl.BusStats)
    assert (s.transactions, s.retries, s.timeouts, s.corrupt, s.servo_errors, s.stale) == (0, 0, 0, 0, 0, 0)
    bus.ping(1)
    emu.inject("drop", 1)
    bus.ping(1)            # one timeout, one retry
    emu.inject("crc", 1)
    bus.ping(1)            # one corrupt reply, one retry
    emu.inject("rxcrc", 1)
    bus.ping(1)            # one CRC Error answer, one retry
    bus.write(2, "Torque Enable", 1)
    with pytest.raises(dxl.BusError):
        bus.write(2, "Operating Mode", 1)  # Access Error: counted, not retried
    s = bus.stats
    assert (s.transactions, s.retries, s.timeouts, s.corrupt, s.servo_errors, s.stale) == (6, 3, 1, 1, 2, 0)
    assert repr(s) == "BusStats(transactions=6, retries=3, timeouts=1, corrupt=1, servo_errors=2, stale=0, port_errors=0)"
    bus.ping(1)
    assert s.transactions == 6 and bus.stats.transactions == 7  # a snapshot: it does not follow the bus


def test_emulator_stats_count_both_ends_of_the_pty(emu, bus):
    e = emu.stats
    assert isinstance(e, dxl.EmulatorStats)
    assert (e.bytes_in, e.bytes_out, e.packets_in, e.replies) == (0, 0, 0, 0)
    bus.ping(1)
    emu.inject("drop", 1)
    bus.ping(2)
    emu.inject("crc", 1)
    bus.ping(3)
    emu.inject("garbage", 1)
    bus.ping(4)
    emu.inject("rxcrc", 1)
    bus.ping(5)
    e = emu.stats
    # 8 pings reached the emulator (1 + 2 + 2 + 1 + 2: a dropped, corrupt or CRC Error reply costs a retry);
    # 7 replies were sent (the dropped one is not), one with a bad CRC, one after garbage, one a CRC Error.
    assert (e.packets_in, e.replies, e.dropped, e.corrupted, e.garbage, e.late, e.rx_corrupted) == (8, 7, 1, 1, 1, 0, 1)
    assert e.bytes_in == bus.bytes_written == 8 * len(dxl.ping_packet(1))
    assert e.bytes_out == bus.bytes_read  # every byte sent, garbage included, reached the bus


def test_item_fields_from_the_emanual():
    gv = dxl.item("goal velocity")
    assert isinstance(gv, dxl.Item)
    assert (gv.name, gv.address, gv.size) == ("Goal Velocity", 104, 4)
    assert (gv.access, gv.area, gv.limit) == (dxl.Access.READ_WRITE, dxl.Area.RAM, dxl.Limit.VELOCITY)
    assert (gv.min, gv.max, gv.initial, gv.signed, gv.unit) == (-1023, 1023, 0, True, "0.229 rev/min")
    assert repr(gv) == ("Item(name='Goal Velocity', address=104, size=4, access=Access.READ_WRITE, area=Area.RAM, "
                        "min=-1023, max=1023, initial=0, signed=True, limit=Limit.VELOCITY, unit='0.229 rev/min')")
    mn = dxl.item("Model Number")
    assert (mn.address, mn.size, mn.access, mn.area, mn.initial, mn.signed, mn.limit, mn.unit) == \
        (0, 2, dxl.Access.READ, dxl.Area.EEPROM, 1040, False, dxl.Limit.NONE, "")
    table = dxl.control_table()
    assert [it.address for it in table] == sorted(it.address for it in table)
    assert sum(it.area == dxl.Area.EEPROM for it in table) == sum(it.address < 64 for it in table)
    with pytest.raises(AttributeError):
        gv.address = 116


def test_servo_state_follows_the_bus(emu, bus):
    st = emu.state(3)
    assert isinstance(st, dxl.ServoState)
    assert (st.id, st.present, st.torque, st.mode, st.hardware_error, st.watchdog_error) == \
        (3, True, False, 3, 0, False)
    assert (st.present_position, st.goal_position, st.position_rad, st.model_number, st.torque_enables) == \
        (2048, 2048, 0.0, 1040, 0)
    bus.write(3, "Operating Mode", 1)
    bus.write(3, "Profile Acceleration", 0)
    bus.write(3, "Torque Enable", 1)
    bus.write(3, "Goal Velocity", -60)
    emu.advance(0.5)
    st = emu.state(3)
    assert (st.torque, st.mode, st.goal_velocity, st.present_velocity, st.torque_enables) == (True, 1, -60, -60, 1)
    assert st.velocity_rad_s == pytest.approx(dxl.velocity_to_rad_s(-60))
    assert st.position_rad == pytest.approx(0.5 * dxl.velocity_to_rad_s(-60), abs=2e-3)
    assert st.present_position == bus.read(3, "Present Position")
    emu.inject_hardware_error(3, 0x20)  # Overload: Shutdown (63) turns the torque off
    emu.advance(0.01)
    st = emu.state(3)
    assert (st.hardware_error, st.torque) == (0x20, False)
    emu.set_absent(5)
    assert not emu.state(5).present
    assert [s.id for s in emu.states()] == [1, 2, 3, 4, 5]
    assert repr(emu.state(1)).startswith("ServoState(id=1, present=True, torque=False, mode=3, hardware_error=0x00, ")
    with pytest.raises(ValueError, match="no emulated servo with id 9"):
        emu.state(9)


def test_parse_returns_packets():
    status = dxl.status_packet(1, 0x84, b"\x10\x20")  # alert + Data Range Error, two data bytes
    ping = dxl.ping_packet(7)
    packets = dxl.parse(b"\x00\xff" + status + b"\xfd" + ping)
    assert [type(p) for p in packets] == [dxl.Packet, dxl.Packet]
    st, pg = packets
    assert (st.id, st.instruction, st.is_status, st.error) == (1, 0x55, True, 0x84)
    assert (st.params, st.data) == (b"\x84\x10\x20", b"\x10\x20")
    assert st.wire_size == len(status) == 11 + 2
    assert (pg.id, pg.instruction, pg.is_status, pg.error, pg.params, pg.data, pg.wire_size) == \
        (7, 0x01, False, 0, b"", b"", 10)
    assert repr(pg) == "Packet(id=7, instruction=0x01, params=b'', wire_size=10)"
    stuffed = dxl.parse(dxl.write_packet(1, 224, bytes([0xFF, 0xFF, 0xFD])))[0]
    assert stuffed.params == bytes([0xE0, 0x00, 0xFF, 0xFF, 0xFD]) and stuffed.wire_size == 10 + 5 + 1  # one FD
    assert dxl.parse(status[:-1] + bytes([status[-1] ^ 1])) == []  # a bad CRC is no packet


def test_enums_are_typed():
    assert dxl.Fault.SERVO_ERROR != dxl.Fault.CORRUPT
    assert int(dxl.ErrorCode.DATA_LIMIT) == 6 and dxl.ErrorCode(7) == dxl.ErrorCode.ACCESS
    assert [int(a) for a in (dxl.Area.EEPROM, dxl.Area.RAM)] == [0, 1]
    assert set(dxl.Fault.__members__) == {"NONE", "TIMEOUT", "CORRUPT", "SERVO_ERROR", "BAD_REPLY", "PORT"}
