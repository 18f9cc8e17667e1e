"""Dynamixel Protocol 2.0 for snakecpp: the bus driver, the XH430-V350-R control table, packet encoders and
the emulated servo bus. A thin re-export of the C++ submodule ``snakecpp._core.dynamixel``.

Talk to real servos (or to the emulator's pseudo-terminal) through :class:`Bus`::

    from snakecpp import dynamixel as dxl
    with dxl.Emulator(ids=range(1, 18), baud=1_000_000, virtual_time=True, return_delay=0) as emu:
        bus = dxl.Bus(emu.port, baud=1_000_000, latency_allowance=0.02)
        bus.ping(1)                                   # PingInfo(id=1, model_number=1040, firmware=46)
        bus.write(1, "Operating Mode", 1)             # velocity mode (EEPROM: torque must be off)
        bus.write(1, "Torque Enable", 1)
        bus.sync_write("Goal Velocity", {1: 50})
        emu.advance(0.5)                              # virtual time: the servos move only here
        bus.sync_read([1], "Present Position", fast=True)

Failures raise :class:`BusError` (a ``RuntimeError``) whose message names the servo and the fault
("servo 5: timeout, no status packet (instruction 0x02, 3 attempts)"). A hardware alert alone does not
raise; see ``bus.last_status.alert`` and read "Hardware Error Status".

Records come back as read-only objects of the C++ structs, with the same field names: :class:`PingInfo`
(ping, scan), :class:`BusStatus` (``bus.last_status``; ``fault`` is a :class:`Fault`, ``error_code`` an
:class:`ErrorCode`), :class:`BusStats` and :class:`EmulatorStats` (counters), :class:`Item` (the control
table; ``access`` / ``area`` / ``limit`` are :class:`Access` / :class:`Area` / :class:`Limit`),
:class:`ServoState` (``emu.state(id)``) and :class:`Packet` (``parse``). Mappings stay dicts keyed by servo
ID (``sync_read``).

The standalone emulator for other tools is the ``snake-dxl-emulator`` program (installed with the
package): ``snake-dxl-emulator --ids 1-17 --baud 1000000`` prints its pty path on the first line.
See docs/dynamixel.md for protocol notes, the USB latency-timer warning and byte stuffing.
"""
from ._core.dynamixel import (  # noqa: F401
    BROADCAST_ID,
    MODEL_NUMBER,
    POSITION_CENTER,
    Access,
    Area,
    Bus,
    BusError,
    BusStats,
    BusStatus,
    Emulator,
    EmulatorStats,
    ErrorCode,
    Fault,
    Item,
    Limit,
    Packet,
    PingInfo,
    ServoState,
    SyncReadGroup,
    SyncWriteGroup,
    action_packet,
    bulk_read_packet,
    bulk_write_packet,
    control_table,
    crc16,
    factory_reset_packet,
    fast_sync_read_packet,
    item,
    parse,
    ping_packet,
    position_to_rad,
    rad_s_to_velocity,
    rad_to_position,
    read_packet,
    reboot_packet,
    reg_write_packet,
    status_packet,
    sync_read_packet,
    sync_write_packet,
    velocity_to_rad_s,
    write_packet,
)

__all__ = [
    "BROADCAST_ID", "MODEL_NUMBER", "POSITION_CENTER", "Access", "Area", "Bus", "BusError", "BusStats", "BusStatus",
    "Emulator", "EmulatorStats", "ErrorCode", "Fault", "Item", "Limit", "Packet", "PingInfo", "ServoState",
    "SyncReadGroup", "SyncWriteGroup", "action_packet", "bulk_read_packet", "bulk_write_packet", "control_table",
    "crc16", "factory_reset_packet", "fast_sync_read_packet", "item", "parse", "ping_packet", "position_to_rad",
    "rad_s_to_velocity", "rad_to_position", "read_packet", "reboot_packet", "reg_write_packet", "status_packet",
    "sync_read_packet", "sync_write_packet", "velocity_to_rad_s", "write_packet",
]
