"""Speed of the C++ core against the plain NumPy baseline (numpy_baseline.py), measured in one run.

    python bench/bench_core.py [--config examples/tracking_paper.toml] [--out bench/results_core.json]

Times: one controller step (eq. 9 + 20) at one state and along the whole run (every call of the experiment in C++,
every 10th of the same calls in NumPy), one mode selection over all candidates (eq. 17), one predictive selection
(t_p = t_k + t_sigma), the loop's selecting steps along the run (the mode filter and J, against the control
period: no NumPy loop has the filter), and the whole 120 s experiment. The C++ figures are measured inside C++
(snakecpp._bench, no Python in the timed loop); the NumPy ones in this process. Both sides use the CPU time of
the calling thread (CLOCK_THREAD_CPUTIME_ID in C++, time.thread_time() here), so that other work on a shared
machine does not enter the figures through the scheduler. Reported: thread CPU seconds per call for both and the
ratio NumPy / C++. The ratio is the result; the absolute times are for the record of this machine.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import snakecpp as sc
from snakecpp import _bench

sys.path.insert(0, str(Path(__file__).resolve().parent))
from numpy_baseline import NumpyController, NumpyModel, predictive_select, sim_step  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def best_of(f, repeats: int, inner: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.thread_time()
        for _ in range(inner):
            f()
        best = min(best, (time.thread_time() - t0) / inner)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(ROOT / "examples" / "tracking_paper.toml"))
    ap.add_argument("--out", default=None, help="write the results as JSON here")
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (for the test suite)")
    args = ap.parse_args(argv)

    cfg = sc.load_config(args.config)
    loop = sc.ControlLoop(cfg)
    head, phi = loop.initial_state()
    modes = loop.modes
    n, wheel = cfg.n, cfg.wheel
    horizon_steps = round(cfg.t_sigma / cfg.dt)

    nm = NumpyModel(n, cfg.link_length)
    nc = NumpyController(nm, wheel)
    cpp_ctrl = sc.TwoPointController(loop.model, wheel)
    target = loop.target
    mode_index, _ = cpp_ctrl.select_mode(head, phi, modes)
    g = modes[mode_index]
    w_d, w_d_dot = target.at(1.0)

    # The two implementations agree before they are timed.
    u_cpp = cpp_ctrl.input(head, phi, g, w_d, w_d_dot).u
    u_np, _ = nc.input(head, phi, g, w_d, w_d_dot)
    agreement = float(np.abs(u_cpp - u_np).max())
    assert agreement < 1e-8, agreement

    q = 0.2 if args.quick else 1.0
    rows = []

    def row(name, cpp_s, np_s):
        """One line; np_s None: no like-for-like NumPy figure, so no ratio."""
        rows.append({"what": name, "cpp_s": cpp_s, "numpy_s": np_s, "ratio": None if np_s is None else np_s / cpp_s})
        theirs = "NumPy              -        ratio         -" if np_s is None else \
            f"NumPy {np_s * 1e6:14.1f} us   ratio {np_s / cpp_s:9.0f}x"
        print(f"{name:44s} C++ {cpp_s * 1e6:12.2f} us   {theirs}", flush=True)

    row("controller step (eq. 9 + 20)", _bench.controller_step(cfg, int(20000 * q) or 1000),
        best_of(lambda: nc.input(head, phi, g, w_d, w_d_dot), 3, max(20, int(200 * q))))
    # The step along the whole run: every call of the experiment timed in C++, a sample of the same calls in NumPy.
    run = _bench.controller_steps_along_run(cfg, 2 if args.quick else 5)
    every = 40 if args.quick else 10
    calls = [(run["head"][k], run["phi"][k], modes[run["mode"][k]], run["w_d"][k], run["w_d_dot"][k])
             for k in range(0, len(run["mode"]), every)]
    along_agreement = max(float(np.abs(cpp_ctrl.input(*c).u - nc.input(*c)[0]).max()) for c in calls[::5])
    assert along_agreement < 1e-8, along_agreement
    def numpy_replay():
        for c in calls:
            nc.input(*c)
    row(f"controller step along the run ({len(run['mode'])} calls)", run["seconds_per_step"],
        best_of(numpy_replay, 3, 1) / len(calls))
    row(f"mode selection, {len(modes)} candidates (eq. 17)", _bench.mode_selection(cfg, max(20, int(500 * q))),
        best_of(lambda: nc.select_mode(head, phi, modes), 3, max(1, int(5 * q))))
    tfun = lambda t: target.at(t)  # noqa: E731
    pred_np = best_of(lambda: predictive_select(nc, nm, 0.0, head, phi, modes, tfun, horizon_steps, cfg.dt), 1, 1) \
        if not args.quick else None
    pred_cpp = _bench.predictive_selection(cfg, horizon_steps, 2 if args.quick else 5)
    if pred_np is None:
        # Quick mode: time a 4-step horizon in NumPy and scale linearly in the horizon (documented in the output).
        short = best_of(lambda: predictive_select(nc, nm, 0.0, head, phi, modes, tfun, 4, cfg.dt), 1, 1)
        pred_np = short * horizon_steps / 4
    row(f"predictive selection, horizon {horizon_steps} steps", pred_cpp, pred_np)
    pred_row = len(rows) - 1
    # What the period has to hold is the loop's whole selecting step: the mode filter (support margin and rest
    # clearance, along the predicted hold where the config asks) and then J. No NumPy loop has the filter, so this
    # line is against the period, not against NumPy.
    selecting = np.asarray(run["selecting_seconds"])  # timed while the run above was recorded
    name = f"selecting steps of the run ({selecting.size})"
    print(f"{name:44s} C++ median {np.median(selecting) * 1e3:.1f} ms, max {selecting.max() * 1e3:.1f} ms"
          f" = {selecting.max() / cfg.dt:.2f} of the {cfg.dt * 1e3:.0f} ms period", flush=True)

    exp_cpp = _bench.experiment(cfg, 1 if args.quick else 3)
    # The NumPy experiment: the same loop, the paper's selection every t_sigma; timed on the first 10 s and scaled.
    def numpy_experiment(seconds):
        h, p = head.copy(), phi.copy()
        steps = round(seconds / cfg.dt)
        gi = 0
        for k in range(steps):
            if k % horizon_steps == 0:
                gi, _ = nc.select_mode(h, p, modes)
            wd, wdd = target.at(k * cfg.dt)
            u, _ = nc.input(h, p, modes[gi], wd, wdd)
            h, p = sim_step(nm, h, p, u, modes[gi], cfg.dt, cfg.substeps)

    sample = 2.0 if args.quick else 10.0
    # The NumPy loop is the paper's (eq. 17 every t_sigma, eq. 20 stops, no reselection): a ratio against it is
    # like for like only when the config's loop is the paper's too. Otherwise the line shows the C++ time alone.
    # ([modes] min_support_margin is not visible from Python, so a margin with the paper's selection still counts
    # as the paper's loop here; none of the examples has that combination.)
    ctl = cfg.control
    papers_loop = ctl.horizon == 0 and not ctl.reselect_on_stop and str(ctl.gains.constraint) == "stop"
    exp_np = best_of(lambda: numpy_experiment(sample), 1, 1) * cfg.duration / sample if papers_loop else None
    row(f"whole {cfg.duration:.0f} s experiment (NumPy: {sample:.0f} s scaled)" if papers_loop else
        f"whole {cfg.duration:.0f} s experiment (no NumPy loop for this config's selection)", exp_cpp, exp_np)

    step_us = rows[0]["cpp_s"] * 1e6
    result = {
        "machine": platform.platform(), "python": platform.python_version(), "numpy": np.__version__,
        "clock": "thread CPU time", "load_average_1_5_15": list(os.getloadavg()),
        "config": args.config, "n": n, "candidates": len(modes), "cpp_vs_numpy_max_abs_u_difference": agreement,
        "cpp_vs_numpy_max_abs_u_difference_along_run": along_agreement,
        "rows": rows,
        "selecting_steps": {"count": int(selecting.size), "median_s": float(np.median(selecting)),
                            "max_s": float(selecting.max()), "max_over_period": float(selecting.max() / cfg.dt)},
        "targets": {
            "step_ratio_at_least_300": rows[0]["ratio"] >= 300,
            "step_along_run_ratio_at_least_300": rows[1]["ratio"] >= 300,
            "step_at_most_10us": step_us <= 10.0,
            "predictive_within_one_period": rows[pred_row]["cpp_s"] <= cfg.dt,
            "selecting_step_within_one_period": float(selecting.max()) <= cfg.dt,
        },
    }
    print(json.dumps(result["targets"]))
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
