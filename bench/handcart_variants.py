"""The MuJoCo handcart with one setting changed at a time (docs/handcart_mujoco.md, "What each choice buys").

    MUJOCO_GL=egl python bench/handcart_variants.py [--duration 30] [--out /tmp/handcart_variants]

Every variant runs examples/handcart.toml for ``duration`` seconds on MuJoCo (same seed) and prints one line: the
worst and rms position error after the grip, the worst angle error, the rms yaw error of head and tail, the
relative pose change of the two control points from the physics (max and 95th percentile), the cart's yaw, stops.
One simulation at a time (about 1.5-2 x real time on one core of the shared box).
"""
from __future__ import annotations

import argparse
import re
import tempfile
from pathlib import Path

import numpy as np

from snakecpp.mujoco.handcart import read_columns, run_handcart

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "handcart.toml"

#: name -> list of (regex on a line of the example, replacement); appended sections are added at the end.
VARIANTS = {
    "example (km = [0.3, 1], pitch kv = 3)": [],
    "[engine] km = [0, 1] (the [control] km)": [(r"^km = \[0\.3, 1\.0\]", "km = [0.0, 1.0]")],
    "pitch kv = 1 (planar bench)": [(r"^pitch_kv = 3\.0", "pitch_kv = 1.0")],
    "mocap without noise": [],  # adds [mocap] noise = angle_noise = 0
    "tail feedback from the model": [(r"^pitch_kv = 3\.0", 'pitch_kv = 3.0\ntail_feedback = "model"')],
}


def make_config(changes, noise_free: bool) -> str:
    text = EXAMPLE.read_text()
    for pattern, repl in changes:
        text, k = re.subn(pattern, repl, text, flags=re.M)
        if k == 0:
            raise RuntimeError(f"pattern {pattern!r} not found in {EXAMPLE}")
    if noise_free:
        text += "\n[mocap]\nnoise = 0.0\nangle_noise = 0.0\n"
    return text


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--out", default=tempfile.mkdtemp(prefix="handcart_variants_"))
    ap.add_argument("--seeds", type=int, nargs="+", default=[0], help="[engine] seed of the mocap noise, one run each")
    ap.add_argument("--only", nargs="*", default=None, help="run only variants whose name contains one of these")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"duration {args.duration} s; runs in {out}")
    print("| variant | max / rms position error | max angle error | rms yaw error h / t | relative pose change "
          "(physics) max / p95 | max cart yaw | stops | wall | handle held after the grip |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for i, (name, changes) in enumerate(VARIANTS.items()):
        if args.only and not any(o in name for o in args.only):
            continue
        for seed in args.seeds:
            cfg = out / f"variant_{i}_{seed}.toml"
            text = make_config(changes, noise_free=name.startswith("mocap without"))
            text = text.replace("[engine]\n", f"[engine]\nseed = {seed}\n", 1)
            cfg.write_text(text)
            s = run_handcart(cfg, out / f"run_{i}_{seed}", duration=args.duration)
            d = read_columns(out / f"run_{i}_{seed}")
            name_seed = name if len(args.seeds) == 1 else f"{name}, seed {seed}"
            g = d["t"] >= 5.0
            yaw = [float(np.sqrt(np.mean(d[f"e_{k}"][g] ** 2))) for k in (5, 11)]
            print(f"| {name_seed} | {1e3 * s['max_position_error_after_grip']:.1f} / "
                  f"{1e3 * s['rms_position_error_after_grip']:.1f} mm | {1e3 * s['max_orientation_error_after_grip']:.0f} mrad "
                  f"| {1e3 * yaw[0]:.1f} / {1e3 * yaw[1]:.1f} mrad | "
                  f"{1e3 * s['max_relative_pose_deviation_true_after_grip']:.1f} / "
                  f"{1e3 * s['p95_relative_pose_deviation_true_after_grip']:.1f} mm | "
                  f"{1e3 * s['max_cart_yaw_deviation']:.0f} mrad | {s['steps_stopped']} | {s['wall_time']:.0f} s | "
                  f"{100 * s['held_fraction_after_grip']:.1f} % (first out: {s['first_step_not_held_after_grip']}) |",
                  flush=True)


if __name__ == "__main__":
    main()
