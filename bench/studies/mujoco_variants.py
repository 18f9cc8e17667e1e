"""One markdown table over several MuJoCo runs of bench/studies/mujoco_report.py (the fixes and seeds of docs/mujoco.md).

    python bench/studies/mujoco_variants.py runs/mj_report/caging runs/mj_report/caging-margin ...

Columns (MuJoCo run; errors after 5 s): max / rms position error, max orientation error, the position error at
the end, stopped steps, lifted pairs above 2 mm, the smallest support margin of the mode in force, max |phi| and
the steps with a joint past the controller's joint limit (issue 2's criteria; the body's yaw stop is at 2.6 rad),
axle and contact slip (mean; mean in the 3 steps from a switch), and with an object: caged fraction and how far it
moved along the target.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from snakecpp.logs import read_log


def row(d: Path) -> str:
    lm = read_log(d / "mujoco")
    t = lm["t"]
    late = t >= 5.0
    e = np.abs(lm.errors[late][:, [0, 1, 3, 4]])
    ang = np.abs(lm.errors[late][:, [2, 5]])
    end = np.abs(lm.errors[-1][[0, 1, 3, 4]]).max()
    limit = json.loads((d / "mujoco" / "summary.json").read_text()).get("joint_limit", np.pi / 2)
    over = int((np.abs(lm.phi) > limit).any(axis=1).sum())
    sw = np.flatnonzero(np.diff(lm["mode"]) != 0) + 1
    near = np.zeros(len(t), dtype=bool)
    for s in sw:
        near[s:s + 3] = True
    lift = lm["lift_min"]
    up = np.isfinite(lift)
    cs = lm["contact_slip_mean"] if "contact_slip_mean" in lm else np.full(len(t), np.nan)  # older logs: "nan"
    cells = [d.name, f"{1e3 * e.max():.1f}", f"{1e3 * np.sqrt(np.mean(e ** 2)):.2f}", f"{1e3 * ang.max():.1f}",
             f"{1e3 * end:.1f}", f"{100 * lm['stopped'].mean():.1f} %", f"{100 * (lift[up] > 2e-3).mean():.0f} %",
             f"{1e3 * np.nanmin(lm['support_margin']):.1f}", f"{np.abs(lm.phi).max():.2f}", f"{over}",
             f"{1e3 * np.nanmean(lm['slip_mean']):.2f} / {1e3 * np.nanmean(lm['slip_mean'][near]):.1f}",
             f"{1e3 * np.nanmean(cs):.2f} / {1e3 * np.nanmean(cs[near]):.1f}"]
    if "caged" in lm:
        start = json.loads((d / "mujoco" / "mujoco.json").read_text())["object"]["start"]
        tx = lm["xd_h"][-1] - lm["xd_h"][0]
        ty = lm["yd_h"][-1] - lm["yd_h"][0]
        dx, dy = lm["x_obj"][-1] - start[0], lm["y_obj"][-1] - start[1]
        cells += [f"{100 * lm['caged'].mean():.0f} %", f"{(dx * tx + dy * ty) / np.hypot(tx, ty):.3f}"]
    return "| " + " | ".join(cells) + " |"


if __name__ == "__main__":
    dirs = [Path(a) for a in sys.argv[1:]]
    head = ["run", "pos max [mm]", "pos rms [mm]", "ang max [mrad]", "pos at end [mm]", "stopped", "lifted > 2 mm",
            "margin min [mm]", "max abs phi", "steps over joint limit",
            "axle slip mean / at switches [mm/s]", "contact slip mean / at switches [mm/s]"]
    if any((d / "mujoco" / "mujoco.json").exists() and "object" in json.loads((d / "mujoco" / "mujoco.json").read_text())
           for d in dirs):
        head += ["caged", "object along target [m]"]
    print("| " + " | ".join(head) + " |")
    print("|" + " --- |" * len(head))
    for d in dirs:
        print(row(d))
