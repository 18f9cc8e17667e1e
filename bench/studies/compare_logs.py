"""Compares two runs step by step: the mode at every selection and the input u (the redesign's behaviour check).

    python bench/studies/compare_logs.py RUN_A RUN_B [--t-max 5] [--tol 1e-9]

RUN_A and RUN_B are run directories (or log.csv files) of the same config, e.g. one from the build before a change
and one after. Prints the number of steps, the selections whose mode differs, and the largest |u_A - u_B| and
|e_A - e_B| over the compared steps; exits 1 if a mode differs or |u_A - u_B| exceeds --tol. The 3D logs of builds
before the redesign named the tail `_t` and the target `wd_*`; only mode, selected, u_* and e_* are compared, and
those names did not change.
"""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np


def _read(path: Path) -> dict[str, np.ndarray]:
    path = path / "log.csv" if path.is_dir() else path
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], [r for r in rows[1:] if len(r) == len(rows[0])]
    cols: dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        if name in ("mode",) or name.startswith(("u_", "e_", "t")) and name not in ("theta_h", "theta_k"):
            try:
                cols[name] = np.array([float(r[j]) for r in body])
            except ValueError:
                pass
    if "selected" in header:
        j = header.index("selected")
        cols["selected"] = np.array([r[j] == "1" for r in body])
    return cols


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_a", type=Path)
    p.add_argument("run_b", type=Path)
    p.add_argument("--t-max", type=float, default=float("inf"), help="compare the steps with t < this [s]")
    p.add_argument("--tol", type=float, default=1e-9, help="largest |u_A - u_B| allowed [rad/s]")
    args = p.parse_args(argv)
    a, b = _read(args.run_a), _read(args.run_b)
    steps = min(len(a["t"]), len(b["t"]))
    keep = np.arange(steps)[a["t"][:steps] < args.t_max]
    u_cols = sorted((c for c in a if c.startswith("u_") and c in b), key=lambda c: int(c[2:]))
    e_cols = sorted((c for c in a if c.startswith("e_") and c in b), key=lambda c: int(c[2:]))
    du = max(float(np.max(np.abs(a[c][keep] - b[c][keep]))) for c in u_cols)
    de = max(float(np.max(np.abs(a[c][keep] - b[c][keep]))) for c in e_cols)
    sel = a["selected"][keep] if "selected" in a else np.ones(len(keep), dtype=bool)
    modes_differ = int(np.sum(a["mode"][keep] != b["mode"][keep]))
    selections_differ = int(np.sum((a["mode"][keep] != b["mode"][keep]) & sel))
    print(f"{len(keep)} steps compared (of {len(a['t'])} and {len(b['t'])}); selections {int(sel.sum())}, "
          f"modes differing at {selections_differ} selections ({modes_differ} steps); "
          f"max |du| = {du:.3g} rad/s, max |de| = {de:.3g}")
    return 0 if modes_differ == 0 and du <= args.tol else 1


if __name__ == "__main__":
    sys.exit(main())
