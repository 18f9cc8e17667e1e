"""
Dynamixel Protocol 2.0: packets, the XH430-V350-R control table, the bus driver, the emulated bus.
"""
from __future__ import annotations
import collections.abc
import typing
__all__: list[str] = ['Access', 'Area', 'BROADCAST_ID', 'Bus', 'BusError', 'BusStats', 'BusStatus', 'Emulator', 'EmulatorStats', 'ErrorCode', 'Fault', 'Item', 'Limit', 'MODEL_NUMBER', 'POSITION_CENTER', 'Packet', 'PingInfo', 'ServoState', 'SyncReadGroup', 'SyncWriteGroup', 'action_packet', 'bulk_read_packet', 'bulk_write_packet', 'control_table', 'crc16', 'factory_reset_packet', 'fast_sync_read_packet', 'item', 'parse', 'ping_packet', 'position_to_rad', 'rad_s_to_velocity', 'rad_to_position', 'read_packet', 'reboot_packet', 'reg_write_packet', 'status_packet', 'sync_read_packet', 'sync_write_packet', 'velocity_to_rad_s', 'write_packet']
class BusError(RuntimeError):
    """
    A failed bus transaction (a RuntimeError): the message names the servo and the fault (timeout, corrupt reply, servo error number, port I/O error); Bus.last_status holds the whole BusStatus. An alert bit alone does not raise.
    """
class Fault:
    """
    What went wrong in a bus transaction (BusStatus.fault).
    
    Members:
    
      NONE : a valid status packet (or none was due)
    
      TIMEOUT : no status packet before the deadline
    
      CORRUPT : bytes arrived but no valid packet (CRC mismatch, garbage, truncated)
    
      SERVO_ERROR : the servo answered with an error number (BusStatus.error_code)
    
      BAD_REPLY : a valid packet of the wrong shape (e.g. a fast reply with unexpected IDs)
    
      PORT : the serial port itself failed (an I/O error: the adapter unplugged, the device gone)
    """
    BAD_REPLY: typing.ClassVar[Fault]
    CORRUPT: typing.ClassVar[Fault]
    NONE: typing.ClassVar[Fault]
    PORT: typing.ClassVar[Fault]
    SERVO_ERROR: typing.ClassVar[Fault]
    TIMEOUT: typing.ClassVar[Fault]
    __members__: typing.ClassVar[dict[str, Fault]]
    @typing.overload
    def __eq__(self, other: Fault) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Fault(value): the member of integer value `value` (0 NONE .. 5 PORT, as Fault.X.value gives).
        """
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Fault) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        """
        the member's integer value
        """
class ErrorCode:
    """
    Error number of a status packet: bits 0..6 of its error byte (BusStatus.error_code).
    
    Members:
    
      NONE : processed
    
      RESULT_FAIL : 1: failed to process the instruction
    
      INSTRUCTION : 2: undefined instruction, or Action without Reg Write
    
      CRC : 3: CRC of the instruction packet did not match
    
      DATA_RANGE : 4: value outside the item's minimum/maximum
    
      DATA_LENGTH : 5: data shorter than the item
    
      DATA_LIMIT : 6: value outside a limit item (e.g. Goal Velocity beyond Velocity Limit)
    
      ACCESS : 7: read-only / undefined address, or EEPROM while torque is on
    """
    ACCESS: typing.ClassVar[ErrorCode]
    CRC: typing.ClassVar[ErrorCode]
    DATA_LENGTH: typing.ClassVar[ErrorCode]
    DATA_LIMIT: typing.ClassVar[ErrorCode]
    DATA_RANGE: typing.ClassVar[ErrorCode]
    INSTRUCTION: typing.ClassVar[ErrorCode]
    NONE: typing.ClassVar[ErrorCode]
    RESULT_FAIL: typing.ClassVar[ErrorCode]
    __members__: typing.ClassVar[dict[str, ErrorCode]]
    @typing.overload
    def __eq__(self, other: ErrorCode) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        ErrorCode(value): the member of error number `value` (0 NONE .. 7 ACCESS, the e-Manual's numbers).
        """
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ErrorCode) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        """
        the member's integer value
        """
class BusStatus:
    """
    The outcome of one bus transaction (Bus.last_status). A failed call raises BusError with `message`; an alert bit alone does not fail it (ok stays True, alert tells).
    """
    def __repr__(self) -> str:
        ...
    @property
    def alert(self) -> bool:
        """
        Whether the servo reported a hardware error (alert bit): read Hardware Error Status (70).
        """
    @property
    def attempts(self) -> int:
        """
        Transmissions made (1 + retries used; 0 if nothing was sent).
        """
    @property
    def error(self) -> int:
        """
        Error byte of its status packet: alert bit 0x80 | error number 1..7 (0 if none).
        """
    @property
    def error_code(self) -> ErrorCode:
        """
        ErrorCode: the error number of `error` (the alert bit removed).
        """
    @property
    def error_name(self) -> str:
        """
        The e-Manual's name of the error number, e.g. 'Access Error'; 'no error' if none.
        """
    @property
    def fault(self) -> Fault:
        """
        Fault: what went wrong, Fault.NONE if nothing.
        """
    @property
    def id(self) -> int:
        """
        The servo concerned (the first failing one for group calls; 254 = broadcast).
        """
    @property
    def instruction(self) -> int:
        """
        The instruction byte sent (e.g. 0x01 Ping, 0x02 Read).
        """
    @property
    def message(self) -> str:
        """
        A sentence naming the servo and the fault, as BusError says it.
        """
    @property
    def ok(self) -> bool:
        """
        True unless the call failed (an alert alone is not a failure).
        """
    @property
    def transient(self) -> bool:
        """
        Whether a retry may succeed (timeout, corrupt or unexpected reply, the servo's CRC Error).
        """
class PingInfo:
    """
    What a Ping returns (Bus.ping, Bus.scan, Bus.broadcast_ping).
    """
    def __repr__(self) -> str:
        ...
    @property
    def firmware(self) -> int:
        """
        Firmware version (Fast Sync Read needs 45 or later on X430).
        """
    @property
    def id(self) -> int:
        """
        Servo ID.
        """
    @property
    def model_number(self) -> int:
        """
        Model number: 1040 for the XH430-V350-R.
        """
class Access:
    """
    Who may write a control-table item (Item.access).
    
    Members:
    
      READ : read only (R)
    
      READ_WRITE : read and write (RW)
    """
    READ: typing.ClassVar[Access]
    READ_WRITE: typing.ClassVar[Access]
    __members__: typing.ClassVar[dict[str, Access]]
    @typing.overload
    def __eq__(self, other: Access) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Access(value): the member of integer value `value` (as Access.X.value gives).
        """
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Access) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        """
        the member's integer value
        """
class Area:
    """
    Where an item lives (Item.area): EEPROM items keep their value over reboot and are locked while the torque is on.
    
    Members:
    
      EEPROM : addresses 0..63
    
      RAM : addresses 64 and up
    """
    EEPROM: typing.ClassVar[Area]
    RAM: typing.ClassVar[Area]
    __members__: typing.ClassVar[dict[str, Area]]
    @typing.overload
    def __eq__(self, other: Area) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Area(value): the member of integer value `value` (as Area.X.value gives).
        """
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Area) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        """
        the member's integer value
        """
class Limit:
    """
    A value check of an item that depends on other items (Data Limit Error).
    
    Members:
    
      NONE : only the static range
    
      VELOCITY : |value| <= Velocity Limit (44)
    
      POSITION : Min Position Limit (52) <= value <= Max Position Limit (48) in position mode
    
      CURRENT : |value| <= Current Limit (38)
    
      PWM : |value| <= PWM Limit (36)
    """
    CURRENT: typing.ClassVar[Limit]
    NONE: typing.ClassVar[Limit]
    POSITION: typing.ClassVar[Limit]
    PWM: typing.ClassVar[Limit]
    VELOCITY: typing.ClassVar[Limit]
    __members__: typing.ClassVar[dict[str, Limit]]
    @typing.overload
    def __eq__(self, other: Limit) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Limit(value): the member of integer value `value` (as Limit.X.value gives).
        """
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Limit) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        """
        the member's integer value
        """
class Item:
    """
    One item of the XH430-V350-R control table (ROBOTIS e-Manual). Values are raw, in the item's `unit`.
    """
    def __repr__(self) -> str:
        ...
    @property
    def access(self) -> Access:
        """
        Access: READ (R) or READ_WRITE (RW).
        """
    @property
    def address(self) -> int:
        """
        Address of the first byte.
        """
    @property
    def area(self) -> Area:
        """
        Area: EEPROM (address < 64) or RAM.
        """
    @property
    def initial(self) -> int:
        """
        Factory default raw value (after Factory Reset; at power-on for RAM).
        """
    @property
    def limit(self) -> Limit:
        """
        Limit: the check against other items (Data Limit Error), if any.
        """
    @property
    def max(self) -> int:
        """
        Largest valid raw value (Data Range Error above).
        """
    @property
    def min(self) -> int:
        """
        Smallest valid raw value (Data Range Error below).
        """
    @property
    def name(self) -> str:
        """
        e-Manual data name, e.g. 'Goal Position'.
        """
    @property
    def signed(self) -> bool:
        """
        Whether the raw bytes are two's complement.
        """
    @property
    def size(self) -> int:
        """
        Size in bytes: 1, 2 or 4.
        """
    @property
    def unit(self) -> str:
        """
        e-Manual unit of one raw step, e.g. '0.229 rev/min'; '' if none.
        """
class Packet:
    """
    One CRC-valid packet found by parse(): instruction or status packet.
    """
    def __repr__(self) -> str:
        ...
    @property
    def data(self) -> bytes:
        """
        Data bytes of a status packet (after the error byte); the parameters of any other packet.
        """
    @property
    def error(self) -> int:
        """
        Error byte of a status packet (0 if there is none).
        """
    @property
    def id(self) -> int:
        """
        Packet ID (254 for broadcast instructions and fast-read replies).
        """
    @property
    def instruction(self) -> int:
        """
        Instruction byte (0x55 for status packets).
        """
    @property
    def is_status(self) -> bool:
        """
        Whether this is a status packet (instruction 0x55).
        """
    @property
    def params(self) -> bytes:
        """
        Parameters, unstuffed; for a status packet the error byte comes first.
        """
    @property
    def wire_size(self) -> int:
        """
        Bytes the packet took on the wire (with stuffing).
        """
class BusStats:
    """
    Counters of a Bus since it was opened (Bus.stats is a snapshot: diff two of them per interval).
    """
    def __repr__(self) -> str:
        ...
    @property
    def corrupt(self) -> int:
        """
        Attempts that ended in a corrupt reply.
        """
    @property
    def port_errors(self) -> int:
        """
        Calls that ended in an I/O error of the port (Fault.PORT).
        """
    @property
    def retries(self) -> int:
        """
        Extra transmissions.
        """
    @property
    def servo_errors(self) -> int:
        """
        Status packets with an error number.
        """
    @property
    def stale(self) -> int:
        """
        Valid status packets ignored (other ID, wrong size).
        """
    @property
    def timeouts(self) -> int:
        """
        Attempts that ended in a timeout.
        """
    @property
    def transactions(self) -> int:
        """
        Calls that sent something.
        """
class ServoState:
    """
    Snapshot of one emulated servo (Emulator.state, Emulator.states).
    """
    def __repr__(self) -> str:
        ...
    @property
    def goal_position(self) -> int:
        """
        Goal Position (116), pulses.
        """
    @property
    def goal_velocity(self) -> int:
        """
        Goal Velocity (104), 0.229 rev/min.
        """
    @property
    def hardware_error(self) -> int:
        """
        Hardware Error Status (70): bits, e.g. 0x20 Overload Error.
        """
    @property
    def id(self) -> int:
        """
        Servo ID.
        """
    @property
    def mode(self) -> int:
        """
        Operating Mode (11): 1 velocity, 3 position, ...
        """
    @property
    def model_number(self) -> int:
        """
        The model number it reports (1040 unless Emulator(models=...)).
        """
    @property
    def position_rad(self) -> float:
        """
        Output angle in rad, 0 at position 2048.
        """
    @property
    def present(self) -> bool:
        """
        False once it has left the bus (set_absent, 'vanish').
        """
    @property
    def present_position(self) -> int:
        """
        Present Position (132), pulses (4096 per revolution).
        """
    @property
    def present_velocity(self) -> int:
        """
        Present Velocity (128), 0.229 rev/min.
        """
    @property
    def profile_velocity(self) -> int:
        """
        Profile Velocity (112), 0.229 rev/min (0: the Velocity Limit).
        """
    @property
    def torque(self) -> bool:
        """
        Torque Enable (64).
        """
    @property
    def torque_enables(self) -> int:
        """
        How often its torque went from 0 to 1 since the start.
        """
    @property
    def velocity_limit(self) -> int:
        """
        Velocity Limit (44), 0.229 rev/min.
        """
    @property
    def velocity_rad_s(self) -> float:
        """
        Output velocity in rad/s.
        """
    @property
    def watchdog_error(self) -> bool:
        """
        Whether the Bus Watchdog (98) expired.
        """
class EmulatorStats:
    """
    Counters of an Emulator since it started (Emulator.stats is a snapshot). Bytes are counted at the emulator's end of the pty.
    """
    def __repr__(self) -> str:
        ...
    @property
    def bytes_in(self) -> int:
        """
        Bytes received from the client.
        """
    @property
    def bytes_out(self) -> int:
        """
        Bytes sent to the client.
        """
    @property
    def corrupted(self) -> int:
        """
        Replies sent with a corrupted CRC.
        """
    @property
    def dropped(self) -> int:
        """
        Replies dropped by fault injection.
        """
    @property
    def garbage(self) -> int:
        """
        Garbage bursts sent.
        """
    @property
    def gate_waits(self) -> int:
        """
        Gates of gate_on_sync_write that an instruction had to wait behind.
        """
    @property
    def late(self) -> int:
        """
        Replies sent late.
        """
    @property
    def packets_in(self) -> int:
        """
        Valid instruction packets.
        """
    @property
    def replies(self) -> int:
        """
        Status packets sent (a fast reply counts once).
        """
    @property
    def rx_corrupted(self) -> int:
        """
        Instructions treated as received with a bad CRC (answered CRC Error).
        """
    @property
    def rx_timeouts(self) -> int:
        """
        Partial packets dropped after the packet timeout of silence (a servo resynchronising).
        """
    @property
    def sync_writes(self) -> int:
        """
        Sync Write instructions received (a control loop sends one per cycle).
        """
class Bus:
    """
    Master of a Dynamixel Protocol 2.0 bus on a serial port or pty.
    """
    def __init__(self, port: str, baud: typing.SupportsInt | typing.SupportsIndex = 57600, latency_allowance: typing.SupportsFloat | typing.SupportsIndex = 0.004, retries: typing.SupportsInt | typing.SupportsIndex = 2, return_delay: typing.SupportsFloat | typing.SupportsIndex = 0.0, status_return_level: typing.SupportsInt | typing.SupportsIndex = 2, low_latency: bool = True) -> None:
        """
        Opens `port` (a serial device or the emulator's pty) at `baud` [bit/s], which must be the servos' Baud Rate. latency_allowance [s] (0..1) is added to every reply timeout for the OS and a USB adapter's latency timer; retries: extra attempts after a transient fault (0 = none); return_delay [s]: the servos' Return Delay Time (9), added per reply; status_return_level: the servos' Status Return Level (68): 2 all answer, 1 reads only, 0 ping only; low_latency: ask the driver for ASYNC_LOW_LATENCY (FTDI: a 1 ms latency timer).
        """
    def action(self, id: typing.SupportsInt | typing.SupportsIndex = 254) -> None:
        """
        Action: the servos execute their registered writes (reg_write); default broadcast, which gets no reply.
        """
    def broadcast_ping(self, timeout: typing.SupportsFloat | typing.SupportsIndex = 0.1) -> list[PingInfo]:
        """
        Broadcast Ping; list of PingInfo of the servos that answered within timeout s.
        """
    def close(self) -> None:
        """
        Closes the port.
        """
    def factory_reset(self, id: typing.SupportsInt | typing.SupportsIndex, option: typing.SupportsInt | typing.SupportsIndex = 2) -> None:
        """
        Factory Reset of servo `id`: option 0xFF everything (ID becomes 1), 0x01 all but the ID, 0x02 (default) all but the ID and the baud rate; raises BusError.
        """
    def map_indirect(self, id: typing.SupportsInt | typing.SupportsIndex, first: typing.SupportsInt | typing.SupportsIndex, name: str) -> None:
        """
        Point Indirect Address first.. (1-based) at item `name`, so Indirect Data first.. stands for it.
        """
    def ping(self, id: typing.SupportsInt | typing.SupportsIndex) -> PingInfo:
        """
        Ping; returns a PingInfo (id, model_number, firmware) or raises BusError.
        """
    def read(self, id: typing.SupportsInt | typing.SupportsIndex, name: str) -> int:
        """
        Read one control-table item by name; raises BusError.
        """
    def read_bytes(self, id: typing.SupportsInt | typing.SupportsIndex, address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex) -> bytes:
        """
        Read `length` raw bytes at control-table `address` of servo `id` (little-endian, unchecked against the table); returns bytes or raises BusError.
        """
    def reboot(self, id: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Reboot servo `id`: clears its hardware errors; RAM items return to their defaults, torque off. The servo hears nothing while it boots (about 0.4 s).
        """
    def reg_write(self, id: typing.SupportsInt | typing.SupportsIndex, name: str, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Reg Write of one item by name (range-checked first): the servo holds it until action(); raises BusError.
        """
    def scan(self, first: typing.SupportsInt | typing.SupportsIndex = 0, last: typing.SupportsInt | typing.SupportsIndex = 252) -> list[PingInfo]:
        """
        Pings every ID in [first, last]; list of PingInfo of the servos found.
        """
    def sync_read(self, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], name: str, fast: bool = False) -> dict:
        """
        Sync Read (fast=True: Fast Sync Read) of one item: {id: value}.
        """
    def sync_read_bytes(self, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex, fast: bool = False) -> dict:
        """
        Sync Read (fast=True: Fast Sync Read) of `length` raw bytes at `address` from every servo of `ids`: {id: bytes}; raises BusError naming a servo that did not answer.
        """
    def sync_write(self, name: str, values: collections.abc.Mapping[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex]) -> None:
        """
        Sync Write of one item: values = {id: value}.
        """
    def write(self, id: typing.SupportsInt | typing.SupportsIndex, name: str, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Write one item by name (range-checked first); raises BusError.
        """
    def write_bytes(self, id: typing.SupportsInt | typing.SupportsIndex, address: typing.SupportsInt | typing.SupportsIndex, data: bytes) -> None:
        """
        Write the raw bytes `data` at `address` of servo `id` (no range check: write() checks by item); raises BusError.
        """
    @property
    def baud(self) -> int:
        """
        the port's baud rate [bit/s]; setting it changes the port's rate (not the servos')
        """
    @baud.setter
    def baud(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def bytes_read(self) -> int:
        """
        bytes read since open
        """
    @property
    def bytes_written(self) -> int:
        """
        bytes written since open
        """
    @property
    def last_sent(self) -> bytes:
        """
        the last instruction packet sent, as bytes on the wire (stuffed)
        """
    @property
    def last_status(self) -> BusStatus:
        """
        BusStatus of the last call (also of one that raised BusError).
        """
    @property
    def latency_timer_ms(self) -> int:
        """
        a USB-serial adapter's latency timer [ms] (sysfs), -1 if it has none (pty, UART)
        """
    @property
    def low_latency(self) -> bool:
        """
        whether the driver accepted the low-latency flag (False on a pty)
        """
    @property
    def port(self) -> str:
        """
        the device path it opened
        """
    @property
    def stats(self) -> BusStats:
        """
        BusStats: a snapshot of the counters.
        """
class SyncReadGroup:
    """
    Per-cycle Fast Sync Read of a range, falling back to Sync Read.
    """
    def __init__(self, address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], prefer_fast: bool = True) -> None:
        """
        A group reading `length` bytes at `address` (e.g. 128, 8: Present Velocity and Present Position) from `ids`; prefer_fast: try Fast Sync Read first. Buffers are allocated here, once.
        """
    def read(self, bus: Bus) -> None:
        """
        One read on `bus`: Fast Sync Read, falling back to Sync Read when it fails (after 3 consecutive fast failures the plain read survived, fast reads are given up). Raises BusError naming the missing servo; the servos that did answer are still updated.
        """
    def value(self, id: typing.SupportsInt | typing.SupportsIndex, name: str) -> int:
        """
        The raw value of item `name` of servo `id` from the last read (signed where the item is); ValueError for a servo not in the group or an item outside the group's range.
        """
    @property
    def fallbacks(self) -> int:
        """
        how often a fast read failed and the plain Sync Read was used
        """
    @property
    def last_was_fast(self) -> bool:
        """
        whether the last successful read was a Fast Sync Read
        """
    @property
    def uses_fast(self) -> bool:
        """
        whether fast reads are still tried
        """
class SyncWriteGroup:
    """
    Per-cycle Sync Write of one item to many servos.
    """
    def __init__(self, name: str, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        """
        A group writing item `name` (e.g. 'Goal Velocity') to `ids` with one Sync Write per write(); the buffer is allocated here, once.
        """
    def set(self, id: typing.SupportsInt | typing.SupportsIndex, name: str, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Set servo `id`'s raw value of the group's item `name`, checked against the item's range first (a Sync Write gets no reply, so a refused value is caught only here); ValueError if out of range.
        """
    def write(self, bus: Bus) -> None:
        """
        Send the Sync Write of every servo's value on `bus` (one packet, no reply).
        """
class Emulator:
    """
    Emulated XH430-V350-R chain on a pseudo-terminal, served by a thread (see docs/dynamixel.md).
    """
    def __enter__(self) -> Emulator:
        ...
    def __exit__(self, arg0: typing.Any, arg1: typing.Any, arg2: typing.Any) -> None:
        ...
    def __init__(self, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], baud: typing.SupportsInt | typing.SupportsIndex = 57600, virtual_time: bool = False, pace: bool = True, return_delay: typing.SupportsInt | typing.SupportsIndex = -1, max_acceleration: typing.SupportsFloat | typing.SupportsIndex = 0.0, faults: collections.abc.Sequence[str] = [], seed: typing.SupportsInt | typing.SupportsIndex = 1, models: collections.abc.Mapping[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex] = {}, bauds: collections.abc.Mapping[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex] = {}, reboot_time: typing.SupportsFloat | typing.SupportsIndex = 0.4) -> None:
        """
        faults: specs like 'drop=0.1', 'late=0.05:0.03', 'vanish=5@2.0', 'overload=3@1.5', 'overheat=3@1.5', 'watchdog=3@1.5'; models: {id: model number} for servos that report another model than 1040; bauds: {id: bit/s} for servos that start at another rate than baud (they answer only at theirs); reboot_time: seconds a rebooted servo hears nothing while it boots (a real one: about 0.4 s).
        """
    def advance(self, dt: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Virtual time only: apply pending requests, then move the servos by dt seconds.
        """
    def gate_on_sync_write(self, on: bool = True) -> None:
        """
        Lock-step: every Sync Write closes a gate; the instructions after it wait until open_gate().
        """
    def inject(self, kind: str, count: typing.SupportsInt | typing.SupportsIndex = 1) -> None:
        """
        Apply 'drop', 'crc', 'garbage' or 'late' to the next `count` replies, or 'rxcrc' to the next instructions.
        """
    def inject_hardware_error(self, id: typing.SupportsInt | typing.SupportsIndex, bits: typing.SupportsInt | typing.SupportsIndex = 32) -> None:
        """
        Raise Hardware Error Status (70) bits on servo `id` now (default 0x20, Overload Error): its status packets carry the alert bit, and the bits Shutdown (63) selects turn the torque off, until a reboot.
        """
    def open_gate(self) -> None:
        """
        Opens the gate of gate_on_sync_write and answers what waited behind it.
        """
    def set_absent(self, id: typing.SupportsInt | typing.SupportsIndex, absent: bool = True) -> None:
        """
        Take servo `id` off the bus (absent=True: it answers nothing) or put it back (False).
        """
    def set_faults(self, faults: collections.abc.Sequence[str], seed: typing.SupportsInt | typing.SupportsIndex = 1) -> None:
        """
        Replace the fault injection with `faults` (specs as the constructor's) and the random seed; ValueError for a probability outside [0, 1].
        """
    def set_output(self, id: typing.SupportsInt | typing.SupportsIndex, rad: typing.SupportsFloat | typing.SupportsIndex, rad_s: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Servo `id`'s output at servo angle `rad` moving at `rad_s`, as a plant outside the emulator measured it (hardware in the loop): Present Position / Velocity report it, quantised as a servo does.
        """
    def set_position(self, id: typing.SupportsInt | typing.SupportsIndex, rad: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Place servo `id`'s output at `rad` [rad] (0 = position 2048), at rest: for setting up an initial shape.
        """
    def state(self, id: typing.SupportsInt | typing.SupportsIndex) -> ServoState:
        """
        ServoState of servo `id`; ValueError if there is none.
        """
    def states(self) -> list[ServoState]:
        """
        ServoState of every servo, in chain order.
        """
    def stop(self) -> None:
        """
        Stop serving and close the pty (idempotent; leaving a `with` block does it too).
        """
    def wait_sync_writes(self, seen: typing.SupportsInt | typing.SupportsIndex, timeout: typing.SupportsFloat | typing.SupportsIndex) -> int:
        """
        Waits up to `timeout` s for more than `seen` Sync Writes; returns the count (== seen on a timeout).
        """
    @property
    def port(self) -> str:
        """
        Device path of the pty.
        """
    @property
    def stats(self) -> EmulatorStats:
        """
        EmulatorStats: a snapshot of the counters.
        """
    @property
    def time(self) -> float:
        """
        emulator time [s]: the sum of advance() steps (virtual) or the time since start (real)
        """
    @property
    def virtual_time(self) -> bool:
        """
        whether time is virtual (moves only with advance())
        """
def action_packet(id: typing.SupportsInt | typing.SupportsIndex = 254) -> bytes:
    """
    Action (0x05) instruction packet: execute the registered writes (default: broadcast, no reply).
    """
def bulk_read_packet(entries: collections.abc.Sequence[tuple[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex]], fast: bool = False) -> bytes:
    """
    entries: list of (id, address, length).
    """
def bulk_write_packet(entries: collections.abc.Sequence[tuple[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex, bytes]]) -> bytes:
    """
    entries: list of (id, address, bytes).
    """
def control_table() -> list[Item]:
    """
    The XH430-V350-R control table (ROBOTIS e-Manual): list of Item, by address.
    """
def crc16(data: bytes) -> int:
    """
    CRC-16 of Protocol 2.0 (polynomial 0x8005, initial 0).
    """
def factory_reset_packet(id: typing.SupportsInt | typing.SupportsIndex, option: typing.SupportsInt | typing.SupportsIndex) -> bytes:
    """
    Factory Reset (0x06) instruction packet; option 0xFF resets everything (ID becomes 1; ignored for the broadcast ID), 0x01 all but the ID, 0x02 all but the ID and the baud rate.
    """
def fast_sync_read_packet(address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> bytes:
    """
    Fast Sync Read (0x8A) instruction packet: sync_read_packet(address, length, ids, fast=True). All servos answer in one status packet with ID 254.
    """
def item(name: str) -> Item:
    """
    One Item by name (any case; spaces or underscores); ValueError for an unknown name.
    """
def parse(stream: bytes) -> list[Packet]:
    """
    Every CRC-valid packet in a byte stream, in order: list of Packet (params unstuffed).
    """
def ping_packet(id: typing.SupportsInt | typing.SupportsIndex) -> bytes:
    """
    Ping (0x01) instruction packet for servo `id` (0..252, or 254 = broadcast: every servo answers in ID order), as bytes on the wire.
    """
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
    """
    Read (0x02) instruction packet: `length` bytes from control-table `address` (0..65535 each) of servo `id`.
    """
def reboot_packet(id: typing.SupportsInt | typing.SupportsIndex) -> bytes:
    """
    Reboot (0x08) instruction packet for servo `id`.
    """
def reg_write_packet(id: typing.SupportsInt | typing.SupportsIndex, address: typing.SupportsInt | typing.SupportsIndex, data: bytes) -> bytes:
    """
    Reg Write (0x04) instruction packet: like write_packet, but the servo holds the write until an Action.
    """
def status_packet(id: typing.SupportsInt | typing.SupportsIndex, error: typing.SupportsInt | typing.SupportsIndex, data: bytes = b'') -> bytes:
    """
    Status packet (0x55) as servo `id` sends it: error byte `error` (alert bit 0x80 | error number 0..7), then `data`. What the emulator and tests answer with.
    """
def sync_read_packet(address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex, ids: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], fast: bool = False) -> bytes:
    """
    Sync Read (0x82; fast=True: Fast Sync Read, 0x8A) instruction packet, broadcast: `length` bytes at `address` from each servo of `ids` (0..252).
    """
def sync_write_packet(address: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsInt | typing.SupportsIndex, data: collections.abc.Sequence[tuple[typing.SupportsInt | typing.SupportsIndex, bytes]]) -> bytes:
    """
    data: list of (id, bytes of `length`).
    """
def velocity_to_rad_s(raw: typing.SupportsInt | typing.SupportsIndex) -> float:
    """
    Raw velocity (0.229 rev/min) -> rad/s.
    """
def write_packet(id: typing.SupportsInt | typing.SupportsIndex, address: typing.SupportsInt | typing.SupportsIndex, data: bytes) -> bytes:
    """
    Write (0x03) instruction packet: the bytes `data` (little-endian, as the table stores them) at `address` of servo `id`.
    """
BROADCAST_ID: int = 254
MODEL_NUMBER: int = 1040
POSITION_CENTER: int = 2048
