"""snakecpp._core.firmware.JointMap from Python: the [bus] map of examples/robot_bus.toml, and a slot out of range
refused by name (the C++ accessors index without a check, for the firmware's own slots)."""
from __future__ import annotations

from pathlib import Path

import pytest

import snakecpp as sc

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def joint_map():
    return sc._core.firmware.JointMap(sc.load_config(str(ROOT / "examples" / "robot_bus.toml")))


def test_the_map_of_the_example(joint_map):
    cfg = sc.load_config(str(ROOT / "examples" / "robot_bus.toml"))
    assert joint_map.n == cfg.n and joint_map.joints == 2 * cfg.n - 1 == len(joint_map.ids)
    assert joint_map.yaw_index(3) == 6 and joint_map.pitch_index(3) == 7
    for slot in range(joint_map.joints):
        assert joint_map.direction(slot) in (-1.0, 1.0)
        # servo_angle and angle invert each other (raw 2048 is servo angle 0, 4096 a turn).
        raw = round(2048 + joint_map.servo_angle(slot, 0.3) * 4096 / (2 * 3.141592653589793))
        assert joint_map.angle(slot, raw) == pytest.approx(0.3, abs=2 * 3.141592653589793 / 4096)


@pytest.mark.parametrize("call", ["direction", "zero_offset", "servo_angle", "angle"])
@pytest.mark.parametrize("slot", [-1, 17, 10**6])
def test_a_slot_out_of_range_is_an_index_error(joint_map, call, slot):
    args = {"direction": (), "zero_offset": (), "servo_angle": (0.1,), "angle": (2048,)}[call]
    with pytest.raises(IndexError, match=rf"slot {slot} is out of range: need 0 <= slot < 17"):
        getattr(joint_map, call)(slot, *args)
