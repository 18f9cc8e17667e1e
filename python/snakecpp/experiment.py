"""Running experiments: ``snakecpp simulate CONFIG --out DIR``.

The kinematic engine runs the whole loop in C++ (``_core.run_kinematic``), writing log.csv row by row; this module
adds the progress bar, the summary and the choice of engine.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

from . import _core
from .body import count_self_crossings
from .logs import read_log, summarize, write_summary

ENGINES = ("kinematic", "mujoco")


class Progress:
    """A progress bar on a terminal; silent (but for the end line) when stderr is not a terminal."""

    def __init__(self, label: str, stream=None):
        self.label = label
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        if not self.tty:
            return
        frac = done / max(total, 1)
        bar = "#" * int(30 * frac)
        elapsed = time.perf_counter() - self.start
        eta = elapsed / frac - elapsed if frac > 0 else 0.0
        self.stream.write(f"\r{self.label} [{bar:<30}] {done}/{total} steps, {elapsed:5.1f} s, eta {eta:5.1f} s")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
        self.stream.write(f"{self.label}: done in {time.perf_counter() - self.start:.2f} s\n")
        self.stream.flush()


def load_config(path: str | Path) -> _core.Config:
    """Reads and checks a config file (ValueError names the bad key and its range)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"config file not found: {path}")
    return _core.load_config(str(path))


def simulate(config: str | Path, out: str | Path, engine: str = "kinematic", progress: bool = True) -> dict:
    """Runs one experiment and writes ``out/log.csv`` and ``out/summary.json``; returns the summary."""
    if engine not in ENGINES:
        raise ValueError(f"engine = {engine!r} is not allowed: need one of {', '.join(ENGINES)}")
    cfg = load_config(config)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    log_path = out / "log.csv"
    bar = Progress(f"{engine} {Path(config).name}") if progress else None
    if cfg.section("spatial"):  # the 3D head-and-tail model of the appendix (snakecpp.spatial, the handcart)
        from .spatial import simulate_handcart

        summary = simulate_handcart(config, out, engine=engine, progress=bar if engine == "mujoco" else None)
        if bar:
            bar.close()
        return summary
    t0 = time.perf_counter()
    if engine == "kinematic":
        candidates = _core.run_kinematic(cfg, str(log_path), bar, 20)
    else:
        from .mujoco import engine as mj_engine  # imported only when asked for

        candidates = mj_engine.run(cfg, log_path, progress=bar)
    wall = time.perf_counter() - t0
    if bar:
        bar.close()
    log = read_log(log_path)
    summary = summarize(log, candidates=candidates, joint_limit=cfg.joint_limit, wall_time=wall)
    summary["engine"] = engine
    summary["config"] = str(config)
    summary["link_length"] = cfg.link_length  # lets `snakecpp plot` draw the body from the log alone
    crossings, first = count_self_crossings(log["x_h"], log["y_h"], log["theta_h"], log.phi, cfg.link_length)
    summary["steps_self_crossing"] = crossings  # the model ignores the body's extent (snakecpp.body)
    summary["first_time_self_crossing"] = float(log["t"][first]) if first is not None else None
    write_summary(summary, out / "summary.json")
    return summary
