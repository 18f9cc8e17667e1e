"""The checked-in type stubs of snakecpp._core are what pybind11-stubgen makes of the installed build, so they
cannot drift from the bindings (scripts/generate_stubs.py writes them)."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _generator():
    spec = importlib.util.spec_from_file_location("generate_stubs", ROOT / "scripts" / "generate_stubs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_checked_in_stubs_are_the_generated_ones():
    gen = _generator()
    fresh = gen.generate(None)
    checked_in = {p.relative_to(gen.TARGET).as_posix(): p.read_text() for p in sorted(gen.TARGET.rglob("*.pyi"))}
    assert set(fresh) == set(checked_in), f"stub files differ: generated {sorted(fresh)}, checked in {sorted(checked_in)}"
    stale = [name for name in fresh if fresh[name] != checked_in[name]]
    assert not stale, f"{stale} are out of date: run `{sys.executable} scripts/generate_stubs.py` and commit them"
    assert {"__init__.pyi", "spatial.pyi", "dynamixel.pyi", "calib.pyi", "firmware.pyi", "natnet.pyi"} <= set(fresh)


def test_the_package_is_typed():
    assert (ROOT / "python" / "snakecpp" / "py.typed").is_file()
