"""Every entry point that reads a config refuses a key unknown to the schema the same way: exit status 2, and on
stderr ``PROGRAM: error: `` followed by the core's one message, which names the key and lists the allowed ones
(docs/cli.md). The Python API raises ValueError with that message."""
from __future__ import annotations

import re
import subprocess
import sys

import pytest

import snakecpp
from snakecpp.testing.synthetic_take import Truth, make_recording

from conftest import EXAMPLES, installed_program

#: The core's message for the bad key below: the whole line, so that every entry point is held to the same text.
MESSAGE = re.compile(r"unknown key \[control\] kpp; allowed keys: Kp, c_phi, catch_up, constraint, dt, [a-z_, ]+")


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("entry")
    bad = d / "bad.toml"
    bad.write_text(f'include = ["{EXAMPLES / "tracking.toml"}"]\n[control]\nkpp = 1.0\n')
    take, joints = make_recording(d, Truth(), seed=1, duration=3.0)
    (d / "spec.toml").write_text(f'[campaign]\nconfigs = ["{bad}"]\nseeds = 1\n')
    (d / "tune.toml").write_text(f'[campaign]\nconfigs = ["{bad}"]\n[search]\n"control.kv" = {{low = 1.0, high = 2.0}}\n'
                                 '[tune]\nobjective = "max_abs_phi"\ntrials = 1\nseeds_per_trial = 1\n')
    return d, bad, take, joints


def snakecpp_cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "snakecpp", *args]


ENTRY_POINTS = {
    "snakecpp simulate": lambda d, bad, take, joints: snakecpp_cli("simulate", str(bad), "--out", str(d / "sim")),
    "snakecpp simulate --set": lambda d, bad, take, joints: snakecpp_cli(
        "simulate", str(EXAMPLES / "tracking.toml"), "--out", str(d / "set"), "--set", "control.kpp=1.0"),
    "snakecpp calibrate": lambda d, bad, take, joints: snakecpp_cli(
        "calibrate", "--config", str(bad), "--mocap", str(take), "--joints", str(joints), "--out", str(d / "c.toml"),
        "--no-plot"),
    "snakecpp campaign": lambda d, bad, take, joints: snakecpp_cli(
        "campaign", "run", str(d / "spec.toml"), "--out", str(d / "camp"), "--workers", "1"),
    "snakecpp tune": lambda d, bad, take, joints: snakecpp_cli("tune", str(d / "tune.toml"), "--out", str(d / "tune")),
    "snake-calibrate": lambda d, bad, take, joints: [
        installed_program("snake-calibrate"), "--config", str(bad), "--mocap", str(take), "--joints", str(joints),
        "--out", str(d / "c2.toml")],
    "snake-bringup": lambda d, bad, take, joints: [
        installed_program("snake-bringup"), "watch", "--config", str(bad), "--port", "/dev/null", "--count", "1"],
    "snake-controller": lambda d, bad, take, joints: [
        installed_program("snake-controller"), "--config", str(bad), "--out", str(d / "ctl"), "--emulate",
        "--no-realtime"],
}


@pytest.fixture(scope="module")
def core_message():
    """The core's own message, from the Python API: the text every entry point must carry."""
    with pytest.raises(ValueError) as e:
        snakecpp.parse_config(f'include = ["{EXAMPLES / "tracking.toml"}"]\n[control]\nkpp = 1.0\n', "bad.toml")
    found = MESSAGE.search(str(e.value))
    assert found, f"the core's message has changed: {e.value}; update MESSAGE"
    return found.group(0)


@pytest.mark.parametrize("entry", list(ENTRY_POINTS))
def test_an_unknown_key_is_refused_the_same_way(entry, files, core_message):
    d, bad, take, joints = files
    r = subprocess.run(ENTRY_POINTS[entry](d, bad, take, joints), capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, f"{entry}: exit {r.returncode}\n{r.stderr}"
    prefix = entry.split(" --")[0] + ": error: "
    line = next((ln for ln in r.stderr.splitlines() if MESSAGE.search(ln)), None)
    assert line is not None, f"{entry}: the core's message is missing from stderr:\n{r.stderr}"
    assert line.startswith(prefix), f"{entry}: {line!r} does not start with {prefix!r}"
    assert MESSAGE.search(line).group(0) == core_message, f"{entry}: the message differs from the core's"
