"""Two snake-controller builds on the same emulated scenarios: the same exit codes and outputs, timings aside.

    # e.g. the parent of a refactoring and the refactoring, each built on its own (apps only):
    cmake -S OLD -B /tmp/old -DSNAKECPP_BUILD_PYTHON=OFF -DSNAKECPP_BUILD_TESTS=OFF && cmake --build /tmp/old
    python3 bench/studies/compare_controllers.py /tmp/old/cpp/apps/snake-controller build/.../snake-controller

Each scenario runs `snake-controller --config examples/robot_bus.toml --emulate --no-realtime` with its faults on
both binaries. The check compares the exit code, log.csv without its timing columns, faults.csv, and controller.json
without its timing keys. It was used for the split of FirmwareLoop::run (17 Dec): all 8 scenarios identical. Exits 1
if any scenario differs.
"""
from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = {
    "nominal": [],
    "noisy": ["--fault", "drop=0.01", "--fault", "crc=0.01", "--fault", "seed=3"],
    "vanish": ["--fault", "vanish=5@3"],
    "overload": ["--fault", "overload=7@2"],
    "wrong_model": ["--model", "3=1060"],
    "off_start": ["--position", "4=0.5", "--no-homing"],
    "homing": ["--position", "4=0.5"],
    "late": ["--fault", "late=0.02:0.01", "--fault", "seed=1"],
}
#: Parts of a column or key name that mark a timing (different on every run).
TIMING = ("_us", "_ns", "wall", "lateness", "cycle", "compute", "elapsed", "seconds", "time", "missed", "load")


def outputs(out: Path, rc: int) -> tuple:
    rows = list(csv.reader(open(out / "log.csv"))) if (out / "log.csv").exists() else []
    keep = [i for i, h in enumerate(rows[0]) if not any(t in h for t in TIMING)] if rows else []
    log = [[r[i] for i in keep if i < len(r)] for r in rows]
    faults = (out / "faults.csv").read_text() if (out / "faults.csv").exists() else ""

    def strip(o):
        if isinstance(o, dict):
            return {k: strip(v) for k, v in o.items() if not any(t in k for t in TIMING + ("out",))}
        return [strip(x) for x in o] if isinstance(o, list) else o

    summary = strip(json.loads((out / "controller.json").read_text())) if (out / "controller.json").exists() else {}
    return rc, log, faults, summary


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old", help="the first snake-controller binary")
    ap.add_argument("new", help="the second snake-controller binary")
    ap.add_argument("--out", help="keep the outputs here (default: a temporary directory)")
    args = ap.parse_args()
    base = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="compare_controllers_"))
    differ = []
    for name, extra in SCENARIOS.items():
        got = []
        for side, binary in (("old", args.old), ("new", args.new)):
            out = base / f"{side}-{name}"
            rc = subprocess.run([binary, "--config", str(ROOT / "examples" / "robot_bus.toml"), "--emulate",
                                 "--no-realtime", "--quiet", "--out", str(out), *extra],
                                capture_output=True).returncode
            got.append(outputs(out, rc))
        same = [a == b for a, b in zip(*got)]
        print(f"{name:12s} exit {got[0][0]}/{got[1][0]}  rows {len(got[0][1])}/{len(got[1][1])}  "
              + "  ".join(f"{part} {'=' if s else 'DIFFERS'}" for part, s in zip(("exit", "log", "faults", "json"), same)))
        if not all(same):
            differ.append(name)
    if differ:
        print("compare_controllers: differ in", differ)
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
