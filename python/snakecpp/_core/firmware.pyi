"""
The robot's servos as snake-controller maps them ([bus]).
"""
from __future__ import annotations
import snakecpp._core
import typing
__all__: list[str] = ['JointMap']
class JointMap:
    """
    Joint angles <-> servo units of a config's [bus] (docs/firmware.md).
    """
    @staticmethod
    def pitch_index(i: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        Slot of the pitch joint of wheel i.
        """
    @staticmethod
    def yaw_index(i: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        Slot of yaw joint phi_i.
        """
    def __init__(self, config: snakecpp._core.Config) -> None:
        ...
    def angle(self, slot: typing.SupportsInt | typing.SupportsIndex, raw: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        Joint angle [rad] from a raw position.
        """
    def direction(self, slot: typing.SupportsInt | typing.SupportsIndex) -> float:
        ...
    def servo_angle(self, slot: typing.SupportsInt | typing.SupportsIndex, rad: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        The servo angle [rad] (0 at raw 2048) that puts the slot's joint at `rad`.
        """
    def zero_offset(self, slot: typing.SupportsInt | typing.SupportsIndex) -> float:
        ...
    @property
    def ids(self) -> list[int]:
        """
        Servo IDs in slot order (slot s = joint s + 1).
        """
    @property
    def joints(self) -> int:
        """
        2n - 1
        """
    @property
    def n(self) -> int:
        ...
