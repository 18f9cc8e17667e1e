"""``snakecpp calibrate``: fit link length, yaw offsets and rigid body poses from a Motive take.

The fit itself is the C++ Ceres calibration (``snakecpp._core.calib.calibrate``, the same code as the
``snake-calibrate`` binary); this module adds the command line and the residual plots.

Usage::

    snakecpp calibrate --config robot.toml --mocap take.csv --joints joints.csv --out calib.toml

takes snake-calibrate's flags (the C++ table of ``calib/cli.hpp``, read through ``_core.calib.cli_flags``) and
runs its code (``_core.calib.run_cli``): it writes ``calib.toml`` (a ``[calibration]`` table that a config can
``include``) and, with ``--residuals CSV``, the residuals per sample. A fit whose reduced chi^2 is above
``[calibration] max_reduced_chi2`` (default 10) is rejected: ``calib.toml`` is not written, the message says what
probably went wrong, and the exit status is 3; ``--force`` writes it all the same (still exit 3). The one thing
this command adds is ``calib_residuals.png``, the residuals before and after the fit (``--plot PATH`` or
``--no-plot``), drawn for a rejected fit too.

From Python::

    from snakecpp import calibrate
    result = calibrate.run_calibration("robot.toml", "take.csv", "joints.csv")   # a CalibrationResult
    result.estimate.link_length, result.link_length_sigma
    calibrate.plot_residuals(result, "residuals.png")

The model, the residual and the gauge are described in docs/calibration.md.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any, Sequence

from . import _core

__all__ = ["add_parser", "main", "run", "run_calibration", "plot_residuals"]


def run_calibration(config: str | Path, mocap: str | Path, joints: str | Path) -> _core.calib.CalibrationResult:
    """Runs the Ceres calibration and returns its ``snakecpp._core.calib.CalibrationResult``.

    Its attributes: ``estimate`` and ``initial`` (``CalibrationParameters``: ``link_length``, ``yaw_offsets``,
    ``head_body``, ``tail_body``), ``link_length_sigma``, ``yaw_offsets_sigma``, ``head_body_sigma``,
    ``tail_body_sigma``, ``names``, ``covariance``, ``reduced_chi2``, ``sigma_scale``, ``rms_position[_initial]``,
    ``rms_yaw[_initial]``, ``frames_used``, ``frames_dropped``, ``mocap_frames``, ``mocap_occluded``, ``t``,
    ``residual_initial``, ``residual_final``, ``held``, ``head_gauge``, ``tail_gauge``, ``iterations``,
    ``solve_seconds``, ``solver_report``, ``warnings``, ``rejected``, ``max_reduced_chi2``, ``rejection``,
    ``input_drops``, ``toml`` (metres and radians; ``help()`` of the class has
    each one's unit). Raises ValueError naming the problem for a bad config, a bad file or a fit that cannot run.
    """
    return _core.calib.calibrate(str(config), str(mocap), str(joints))


def plot_residuals(result: _core.calib.CalibrationResult, path: str | Path) -> Path:
    """Draws the residuals (tail body in the head body frame) before and after the fit into ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    t = result.t
    r0 = result.residual_initial
    r1 = result.residual_final
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), constrained_layout=True)
    labels = ("x [mm]", "y [mm]", "yaw [deg]")
    scale = (1e3, 1e3, 180 / math.pi)
    for k, ax in enumerate(axes):
        ax.plot(t, r0[:, k] * scale[k], ".", ms=1.5, color="0.6",
                label=f"initial guess (RMS {np.sqrt(np.mean(r0[:, k] ** 2)) * scale[k]:.3g})")
        ax.plot(t, r1[:, k] * scale[k], ".", ms=1.5, color="C0",
                label=f"fit (RMS {np.sqrt(np.mean(r1[:, k] ** 2)) * scale[k]:.3g})")
        ax.set_ylabel(labels[k])
        ax.legend(loc="best", markerscale=6, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].set_title(
        f"Calibration residuals, predicted - measured tail body pose in the head body frame "
        f"({result.frames_used} frames, reduced chi^2 {result.reduced_chi2:.3g})", fontsize=9)
    axes[-1].set_xlabel("t [s]")
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# The flags the residual plot adds: the only ones snake-calibrate does not have (it draws nothing; its
# --residuals CSV holds the plot's data).
PLOT_FLAGS = ("--plot", "--no-plot")
EXAMPLE = ("examples:\n  snakecpp calibrate --config robot.toml --mocap take.csv --joints joints.csv --out calib.toml\n"
           "  snakecpp calibrate --config robot.toml --mocap take.csv --joints joints.csv --out calib.toml --no-plot "
           "--quiet")


def _add_arguments(p: argparse.ArgumentParser) -> None:
    # snake-calibrate's flags, from the C++ table both commands parse (calib/cli.hpp): the same names, meanings,
    # help and defaults by construction; tests/test_calib_cli.py compares the two --help outputs.
    for name, metavar, required, text in _core.calib.cli_flags():
        if metavar is None:
            p.add_argument(name, action="store_true", help=text)
        else:
            p.add_argument(name, metavar=metavar, required=required, default=None if required else "", help=text)
    p.add_argument("--plot", metavar="PNG", default=None,
                   help="residual plot PNG (default: CALIB.toml's stem + _residuals.png; snakecpp calibrate only)")
    p.add_argument("--no-plot", action="store_true", help="do not draw the residual plot")


def run(args: argparse.Namespace) -> int:
    """Runs ``snakecpp calibrate`` for parsed arguments; returns the exit status (0 ok, 2 bad input, 3 the
    residuals reject the fit, 1 failed). The fit, the files, the report and the status are snake-calibrate's
    (``_core.calib.run_cli``); this adds the residual plot, which is drawn also for a rejected fit."""
    status, out_text, err_text, result = _core.calib.run_cli(
        args.config, args.mocap, args.joints, args.out, residuals=args.residuals, quiet=args.quiet,
        force=args.force, program="snakecpp calibrate")
    sys.stdout.write(out_text)
    sys.stderr.write(err_text)
    if result is not None and not args.no_plot:
        out = Path(args.out)
        plot = Path(args.plot) if args.plot else out.with_name(out.stem + "_residuals.png")
        plot_residuals(result, plot)
        if not args.quiet:
            print(f"  drew {plot}")
    return int(status)


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Adds the ``calibrate`` subcommand to an ``argparse`` subparsers object; dispatch with ``args.func(args)``."""
    p = subparsers.add_parser(
        "calibrate",
        help="fit link length, yaw offsets and rigid body poses from a Motive take (Ceres)",
        description="Fit link length, yaw joint zero offsets and the head/tail rigid body poses from an OptiTrack "
                    "Motive CSV export and a joint log; writes a [calibration] TOML table.",
        epilog=EXAMPLE, formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_arguments(p)
    p.set_defaults(func=run)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``snakecpp calibrate`` (argv without the subcommand name)."""
    p = argparse.ArgumentParser(prog="snakecpp calibrate",
                                description="Fit the robot's parameters from a Motive take (Ceres).",
                                epilog=EXAMPLE, formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_arguments(p)
    return run(p.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
