"""Helpers of the campaign tests: specs of short kinematic runs and the CLI in a subprocess."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import snakecpp

from conftest import EXAMPLES

#: The folder that holds the snakecpp package in use (the worktree's python/ or site-packages): subprocesses and
#: Ray workers get it first on PYTHONPATH, so that they run the same package as the test.
PACKAGE_ROOT = str(Path(snakecpp.__file__).resolve().parents[1])


def env(**extra: str) -> dict[str, str]:
    e = dict(os.environ)
    e["PYTHONPATH"] = os.pathsep.join([PACKAGE_ROOT] + ([e["PYTHONPATH"]] if e.get("PYTHONPATH") else []))
    e.update(extra)
    return e


def write_spec(path: Path, configs: list[str] | None = None, seeds: int | list[int] = 3, duration: float = 8.0,
               body: str = "") -> Path:
    configs = configs or [str(EXAMPLES / "tracking.toml")]
    path.write_text(f"[campaign]\nconfigs = {json.dumps(configs)}\nseeds = {json.dumps(seeds)}\n"
                    f"duration = {duration}\n{body}")
    return path


def cli(*args: str, timeout: float = 300, **env_extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snakecpp", *args], capture_output=True, text=True,
                          timeout=timeout, env=env(**env_extra))


def records(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines() if line.strip()]


def stable(metrics: dict) -> dict:
    """A summary without what differs between two runs of the same task (timing, the temporary config path)."""
    return {k: v for k, v in metrics.items() if k not in ("wall_time", "config")}
