"""
Dynamixel Protocol 2.0: packets, the XH430-V350-R control table, the bus driver, the emulated bus.
"""
from __future__ import annotations
import collections.abc
import typing
__all__: list[str] = ['BROADCAST_ID', 'Bus', 'BusError', 'Emulator', 'MODEL_NUMBER', 'POSITION_CENTER', 'SyncReadGroup', 'SyncWriteGroup', 'action_packet', 'bulk_read_packet', 'bulk_write_packet', 'control_table', 'crc16', 'factory_reset_packet', 'fast_sync_read_packet', 'item', 'parse', 'ping_packet', 'position_to_rad', 'rad_s_to_velocity', 'rad_to_position', 'read_packet', 'reboot_packet', 'reg_write_packet', 'status_packet', 'sync_read_packet', 'sync_write_packet', 'velocity_to_rad_s', 'write_packet']
class BusError(RuntimeError):
    pass
class Bus:
    """
    Master of a Dynamixel Protocol 2.0 bus on a serial port or pty.
    """
    def __init__(self, port: str, baud: typing.SupportsInt | typing.SupportsIndex = 57600, latency_allowance: typing.SupportsFloat | typing.SupportsIndex = 0.004, retries: typing.SupportsInt | typing.SupportsIndex = 2, return_delay: typing.SupportsFloat | typing.SupportsIndex = 0.0, status_return_level: typing.SupportsInt | typing.SupportsIndex = 2, low_latency: bool = True) -> None:
        ...
    def action(self, id: typing.SupportsInt | typing.SupportsIndex = 254) -> None:
        ...
    def broadcast_ping(self, timeout: typing.SupportsFloat | typing.SupportsIndex = 0.1) -> list:
        ...
    def close(self) -> None:
        ...
    def factory_reset(self, id: typing.SupportsInt | typing.SupportsIndex, option: typing.SupportsInt | typing.SupportsIndex = 2) -> None:
        ...
    def map_indirect(self, id: typing.SupportsInt | typing.SupportsIndex, first: typing.SupportsInt | typing.SupportsIndex, name: str) -> None:
        """
        Point Indirect Address first.. (1-based) at item `name`, so Indirect Data first.. stands for it.
        """
    def ping(self, id: typing.SupportsInt | typing.SupportsIndex) -> dict:
        """
        Ping; returns {id, model_number, firmware} or raises BusError.
        """
    def read(self, id: typing.SupportsInt | typing.SupportsIndex, name: str) -> int:
        """
        Read one control-table item by name; raises BusError.
        """
    def read_bytes(self, id: typing.SupportsInt | typing.SupportsIndex, address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex) -> bytes:
        ...
    def reboot(self, id: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def reg_write(self, id: typing.SupportsInt | typing.SupportsIndex, name: str, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def scan(self, first: typing.SupportsInt | typing.SupportsIndex = 0, last: typing.SupportsInt | typing.SupportsIndex = 252) -> list:
        """
        Pings every ID in [first, last]; list of the servos found.
        """
    def sync_read(self, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], name: str, fast: bool = False) -> dict:
        """
        Sync Read (fast=True: Fast Sync Read) of one item: {id: value}.
        """
    def sync_read_bytes(self, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex, fast: bool = False) -> dict:
        ...
    def sync_write(self, name: str, values: collections.abc.Mapping[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex]) -> None:
        """
        Sync Write of one item: values = {id: value}.
        """
    def write(self, id: typing.SupportsInt | typing.SupportsIndex, name: str, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Write one item by name (range-checked first); raises BusError.
        """
    def write_bytes(self, id: typing.SupportsInt | typing.SupportsIndex, address: typing.SupportsInt | typing.SupportsIndex, data: bytes) -> None:
        ...
    @property
    def baud(self) -> int:
        ...
    @baud.setter
    def baud(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def bytes_read(self) -> int:
        ...
    @property
    def bytes_written(self) -> int:
        ...
    @property
    def last_sent(self) -> bytes:
        ...
    @property
    def last_status(self) -> dict:
        ...
    @property
    def latency_timer_ms(self) -> int:
        ...
    @property
    def low_latency(self) -> bool:
        ...
    @property
    def port(self) -> str:
        ...
    @property
    def stats(self) -> dict:
        ...
class SyncReadGroup:
    """
    Per-cycle Fast Sync Read of a range, falling back to Sync Read.
    """
    def __init__(self, address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], prefer_fast: bool = True) -> None:
        ...
    def read(self, bus: Bus) -> None:
        ...
    def value(self, id: typing.SupportsInt | typing.SupportsIndex, name: str) -> int:
        ...
    @property
    def fallbacks(self) -> int:
        ...
    @property
    def last_was_fast(self) -> bool:
        ...
    @property
    def uses_fast(self) -> bool:
        ...
class SyncWriteGroup:
    """
    Per-cycle Sync Write of one item to many servos.
    """
    def __init__(self, name: str, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
    def set(self, id: typing.SupportsInt | typing.SupportsIndex, name: str, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def write(self, bus: Bus) -> None:
        ...
class Emulator:
    """
    Emulated XH430-V350-R chain on a pseudo-terminal, served by a thread (see docs/dynamixel.md).
    """
    def __enter__(self) -> Emulator:
        ...
    def __exit__(self, arg0: typing.Any, arg1: typing.Any, arg2: typing.Any) -> None:
        ...
    def __init__(self, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], baud: typing.SupportsInt | typing.SupportsIndex = 57600, virtual_time: bool = False, pace: bool = True, return_delay: typing.SupportsInt | typing.SupportsIndex = -1, max_acceleration: typing.SupportsFloat | typing.SupportsIndex = 0.0, faults: collections.abc.Sequence[str] = [], seed: typing.SupportsInt | typing.SupportsIndex = 1, models: collections.abc.Mapping[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex] = {}) -> None:
        """
        faults: specs like 'drop=0.1', 'late=0.05:0.03', 'vanish=5@2.0', 'overload=3@1.5'; models: {id: model number} for servos that report another model than 1040.
        """
    def advance(self, dt: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Virtual time only: apply pending requests, then move the servos by dt seconds.
        """
    def inject(self, kind: str, count: typing.SupportsInt | typing.SupportsIndex = 1) -> None:
        """
        Apply 'drop', 'crc', 'garbage' or 'late' to the next `count` replies, or 'rxcrc' to the next instructions.
        """
    def inject_hardware_error(self, id: typing.SupportsInt | typing.SupportsIndex, bits: typing.SupportsInt | typing.SupportsIndex = 32) -> None:
        ...
    def set_absent(self, id: typing.SupportsInt | typing.SupportsIndex, absent: bool = True) -> None:
        ...
    def set_faults(self, faults: collections.abc.Sequence[str], seed: typing.SupportsInt | typing.SupportsIndex = 1) -> None:
        ...
    def set_position(self, id: typing.SupportsInt | typing.SupportsIndex, rad: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def state(self, id: typing.SupportsInt | typing.SupportsIndex) -> dict:
        ...
    def states(self) -> list:
        ...
    def stop(self) -> None:
        ...
    @property
    def port(self) -> str:
        """
        Device path of the pty.
        """
    @property
    def stats(self) -> dict:
        ...
    @property
    def time(self) -> float:
        ...
    @property
    def virtual_time(self) -> bool:
        ...
def action_packet(id: typing.SupportsInt | typing.SupportsIndex = 254) -> bytes:
    ...
def bulk_read_packet(entries: collections.abc.Sequence[tuple[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex]], fast: bool = False) -> bytes:
    """
    entries: list of (id, address, length).
    """
def bulk_write_packet(entries: collections.abc.Sequence[tuple[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex, bytes]]) -> bytes:
    """
    entries: list of (id, address, bytes).
    """
def control_table() -> list:
    """
    The XH430-V350-R control table (ROBOTIS e-Manual): list of dicts.
    """
def crc16(data: bytes) -> int:
    """
    CRC-16 of Protocol 2.0 (polynomial 0x8005, initial 0).
    """
def factory_reset_packet(id: typing.SupportsInt | typing.SupportsIndex, option: typing.SupportsInt | typing.SupportsIndex) -> bytes:
    ...
def fast_sync_read_packet(address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> bytes:
    ...
def item(name: str) -> dict:
    """
    One item by name (any case; spaces or underscores).
    """
def parse(stream: bytes) -> list:
    """
    Every CRC-valid packet in a byte stream, as dicts (id, instruction, params unstuffed, wire_size).
    """
def ping_packet(id: typing.SupportsInt | typing.SupportsIndex) -> bytes:
    ...
def position_to_rad(pulses: typing.SupportsInt | typing.SupportsIndex) -> float:
    """
    Raw position -> rad (0 at 2048).
    """
def rad_s_to_velocity(rad_s: typing.SupportsFloat | typing.SupportsIndex) -> int:
    """
    rad/s -> raw velocity (0.229 rev/min).
    """
def rad_to_position(rad: typing.SupportsFloat | typing.SupportsIndex) -> int:
    """
    rad -> raw position (2048 at 0).
    """
def read_packet(id: typing.SupportsInt | typing.SupportsIndex, address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex) -> bytes:
    ...
def reboot_packet(id: typing.SupportsInt | typing.SupportsIndex) -> bytes:
    ...
def reg_write_packet(id: typing.SupportsInt | typing.SupportsIndex, address: typing.SupportsInt | typing.SupportsIndex, data: bytes) -> bytes:
    ...
def status_packet(id: typing.SupportsInt | typing.SupportsIndex, error: typing.SupportsInt | typing.SupportsIndex, data: bytes = b'') -> bytes:
    ...
def sync_read_packet(address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], fast: bool = False) -> bytes:
    ...
def sync_write_packet(address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex, data: collections.abc.Sequence[tuple[typing.SupportsInt | typing.SupportsIndex, bytes]]) -> bytes:
    """
    data: list of (id, bytes of `length`).
    """
def velocity_to_rad_s(raw: typing.SupportsInt | typing.SupportsIndex) -> float:
    """
    Raw velocity (0.229 rev/min) -> rad/s.
    """
def write_packet(id: typing.SupportsInt | typing.SupportsIndex, address: typing.SupportsInt | typing.SupportsIndex, data: bytes) -> bytes:
    ...
BROADCAST_ID: int = 254
MODEL_NUMBER: int = 1040
POSITION_CENTER: int = 2048
