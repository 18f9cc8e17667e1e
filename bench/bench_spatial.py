"""Speed of the 3D mode selection at n = 15 (the handcart), against its budget t_sigma, measured in one run.

    python bench/bench_spatial.py [--config examples/handcart.toml] [--repeats 5] [--out FILE.json]

A selection runs at the first step of a loop (and every t_sigma after): eq. (17) over the candidates, or with
`[control] horizon > 0` the predictive J of eq. (19), each candidate simulated horizon / dt steps ahead under the
controller. This times the first `ControlLoop.step` of fresh loops (the selection step) and a later plain step, with
the calling thread's CPU time (time.thread_time()), so that other work on the machine does not enter. Reported per
horizon: the selection step's CPU time as a fraction of t_sigma (the budget it must fit in, off the cycle), and as
a multiple of eq. (17) alone. The fractions and multiples are the result; the absolute times are for the record of
this machine.
"""
from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

import snakecpp as sc
import snakecpp.spatial as sp

ROOT = Path(__file__).resolve().parents[1]


def selection_times(config: Path, horizon: float, repeats: int) -> tuple[float, float, object]:
    """(best selection step, best plain step) [thread CPU s] of `config` with `[control] horizon`, and the config."""
    cfg = sc.load_config(config, {"control.horizon": horizon})
    best_sel, best_step = float("inf"), float("inf")
    for _ in range(repeats):
        loop = sp.ControlLoop(cfg)
        head, q = (np.asarray(v) for v in loop.initial_state())
        t0 = time.thread_time()
        rec = loop.step(head, q)
        t1 = time.thread_time()
        if not rec.selected:
            raise RuntimeError("the first step of a loop did not select a mode")
        loop.step(head, q)
        t2 = time.thread_time()
        loop.step(head, q)
        t3 = time.thread_time()
        best_sel, best_step = min(best_sel, t1 - t0), min(best_step, t3 - t2)
    return best_sel, best_step, cfg


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", type=Path, default=ROOT / "examples" / "handcart.toml")
    ap.add_argument("--repeats", type=int, default=5, help="fresh loops per horizon (the best is kept)")
    ap.add_argument("--horizons", type=float, nargs="+", default=[0.0, 1.0, 2.0], help="[s]")
    ap.add_argument("--out", type=Path, default=None, help="also write the figures as JSON")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error(f"--repeats {args.repeats}: need >= 1")
    rows = []
    eq17 = None
    for h in args.horizons:
        sel, step, cfg = selection_times(args.config, h, args.repeats)
        if h == 0:
            eq17 = sel
        rows.append({"horizon_s": h, "horizon_steps": int(round(h / cfg.dt)), "selection_cpu_s": sel,
                     "plain_step_cpu_s": step, "fraction_of_t_sigma": sel / cfg.control.t_sigma,
                     "t_sigma": cfg.control.t_sigma, "n": cfg.n})
    print(f"{args.config.name}: n = {rows[0]['n']}, t_sigma = {rows[0]['t_sigma']} s, thread CPU time, best of "
          f"{args.repeats}")
    print("| horizon | selection step | of t_sigma | x eq. (17) alone | plain step |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        times = f"{r['selection_cpu_s'] / eq17:.0f}x" if eq17 else "-"
        print(f"| {r['horizon_s']:g} s ({r['horizon_steps']} steps) | {r['selection_cpu_s'] * 1e3:.1f} ms | "
              f"{100 * r['fraction_of_t_sigma']:.1f} % | {times} | {r['plain_step_cpu_s'] * 1e6:.0f} us |")
    if args.out:
        args.out.write_text(json.dumps({"config": str(args.config), "machine": platform.processor() or
                                        platform.machine(), "rows": rows}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
