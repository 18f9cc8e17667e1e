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
        """
        The map of a planar config's [bus]: ids, direction and zero_offset, 2n - 1 entries each (slot s = joint s + 1; yaw phi_i is slot 2i, the pitch joint of wheel i slot 2i + 1). Raises ValueError for a 3D config.
        """
    def angle(self, slot: typing.SupportsInt | typing.SupportsIndex, raw: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        Joint angle [rad] from a raw Present Position (4096 per turn, 2048 = servo angle 0).
        """
    def direction(self, slot: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        +1 or -1: the sense of the slot's servo (joint angle = direction * (servo angle - zero_offset)).
        """
    def servo_angle(self, slot: typing.SupportsInt | typing.SupportsIndex, rad: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        The servo angle [rad] (0 at raw 2048) that puts the slot's joint at `rad`.
        """
    def zero_offset(self, slot: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        The slot's zero offset [rad]: the servo angle (0 at raw 2048) at joint angle 0.
        """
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
        """
        number of wheels n
        """
