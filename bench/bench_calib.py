"""Benchmark: the Ceres calibration (C++) against scipy.optimize.least_squares on the same problem, in one run.

Both fit the same aligned samples (read by the C++ readers) with the same residual (tail body pose in the head
body frame through the planar kinematics, whitened by the same per-sample noise covariance), the same gauge,
bounds and two passes (the whitening re-evaluated at the first pass's solution), then compute the covariance.
The robust loss is off in both ([calibration] loss = "none"): SciPy applies its loss per residual component,
Ceres per residual block, so only the plain least-squares objective is exactly the same problem.
The SciPy side is a plain NumPy implementation (vectorised over samples) with SciPy's default finite-difference
Jacobian.

    python bench/bench_calib.py [--seeds 3] [--duration 60] [--markdown runs/calib_table.md]
    python bench/bench_calib.py --coverage 16      # honesty of sigma for align = "joints" and "mocap"

Prints a table: per method the time, the error against the truth (in sigma), and the largest difference between
the two fits (in sigma); the ratio is SciPy time / Ceres time measured in the same process.
"""
from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from snakecpp import _core
from snakecpp.testing.synthetic_take import Truth, compose, make_recording, tail_wheel, write_config, z_scores

NAMES = None


def wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def inverse(a):
    c, s = np.cos(a[:, 2]), np.sin(a[:, 2])
    return np.column_stack([-c * a[:, 0] - s * a[:, 1], s * a[:, 0] - c * a[:, 1], -a[:, 2]])


class NumpyProblem:
    """The calibration residual in NumPy, over the free parameters."""

    def __init__(self, samples: _core.calib.CalibrationSamples):
        self.n = n = samples.n
        c = samples.config
        self.reading = samples.reading
        self.measured = samples.measured
        self.ms = samples.mocap_variance_scale
        self.js = samples.joint_variance_scale
        self.cfg = c
        self.full0 = np.concatenate([[c.link_length], c.yaw_offsets, c.head_body, c.tail_body])
        names = ["link_length"] + [f"yaw_offsets[{i}]" for i in range(n)] + \
                [f"head_body[{i}]" for i in range(3)] + [f"tail_body[{i}]" for i in range(3)]
        self.names = names
        self.free = np.array([nm not in samples.held for nm in names])
        lo = np.full(n + 7, -np.inf)
        hi = np.full(n + 7, np.inf)
        lo[0], hi[0] = c.link_length_bounds
        lo[1:n + 1], hi[1:n + 1] = -c.yaw_offset_bound, c.yaw_offset_bound
        for b in (n + 1, n + 4):
            lo[b:b + 2], hi[b:b + 2] = -c.body_position_bound, c.body_position_bound
        self.bounds = (lo[self.free], hi[self.free])
        self.W = None

    def full(self, x):
        p = self.full0.copy()
        p[self.free] = x
        return p

    def predict(self, p, reading=None):
        n = self.n
        reading = self.reading if reading is None else reading
        N = len(reading)
        tw = tail_wheel(p[0], reading + p[1:n + 1][None, :])
        tb = compose(tw, np.repeat(p[None, n + 4:n + 7], N, 0))
        return compose(inverse(np.repeat(p[None, n + 1:n + 4], N, 0)), tb)

    def raw(self, p):
        e = self.predict(p) - self.measured
        e[:, 2] = wrap(e[:, 2])
        return e

    def update_whitening(self, p):
        c = self.cfg
        sp2, sy2 = c.sigma_position ** 2, c.sigma_yaw ** 2
        m = self.measured[:, :2]
        jm = np.column_stack([-m[:, 1], m[:, 0]])
        N = len(m)
        S = np.zeros((N, 3, 3))
        S[:, :2, :2] = 2 * sp2 * np.eye(2)[None] + sy2 * jm[:, :, None] * jm[:, None, :]
        S[:, :2, 2] = sy2 * jm
        S[:, 2, :2] = sy2 * jm
        S[:, 2, 2] = 2 * sy2
        S *= self.ms[:, None, None]
        q2 = c.encoder_resolution ** 2 / 12 * self.js
        base = self.predict(p)
        h = 1e-6
        for i in range(self.n):
            r = self.reading.copy()
            r[:, i] += h
            d = self.predict(p, r) - base
            d[:, 2] = wrap(d[:, 2])
            d /= h
            S += q2[:, None, None] * d[:, :, None] * d[:, None, :]
        L = np.linalg.cholesky(S)
        self.W = np.linalg.inv(L)

    def fun(self, x):
        e = self.raw(self.full(x))
        return np.einsum("kij,kj->ki", self.W, e).ravel()


def scipy_fit(samples: _core.calib.CalibrationSamples):
    prob = NumpyProblem(samples)
    t0 = time.perf_counter()
    x = prob.full0[prob.free].copy()
    nfev = 0
    for _ in range(2):
        prob.update_whitening(prob.full(x))
        res = least_squares(prob.fun, x, bounds=prob.bounds, method="trf", ftol=1e-12, xtol=1e-12, gtol=1e-12)
        x = res.x
        nfev += res.nfev
    J = res.jac
    cov_free = np.linalg.inv(J.T @ J)
    dof = J.shape[0] - J.shape[1]
    chi2 = float(res.fun @ res.fun) / dof
    cov_free *= max(1.0, chi2)
    elapsed = time.perf_counter() - t0
    p = prob.full(x)
    sigma = np.zeros(prob.n + 7)
    sigma[prob.free] = np.sqrt(np.diag(cov_free))
    return p, sigma, elapsed, nfev, prob.names


def ceres_fit(config, mocap, joints):
    r = _core.calib.calibrate(str(config), str(mocap), str(joints))
    e = r.estimate
    p = np.concatenate([[e.link_length], e.yaw_offsets, e.head_body, e.tail_body])
    s = np.concatenate([[r.link_length_sigma], r.yaw_offsets_sigma, r.head_body_sigma, r.tail_body_sigma])
    return p, s, r.solve_seconds, r.iterations


def coverage(seeds: int, duration: float = 30.0) -> str:
    """z-scores of all free parameters over `seeds` independent takes, for both time alignments."""
    truth = Truth()
    lines = ["| align | takes | z-scores | RMS z | within 1 sigma | within 3 sigma | max abs z | reduced chi^2 "
             "| frames per take |", "|---|---|---|---|---|---|---|---|---|"]
    for align in ("joints", "mocap"):
        zs, chi, frames = [], [], []
        with tempfile.TemporaryDirectory() as d:
            d = Path(d)
            config = write_config(d / "robot.toml", truth, extra=f'align = "{align}"\n')
            for seed in range(seeds):
                mocap, joints = make_recording(d, truth, seed=2000 + seed, duration=duration)
                r = _core.calib.calibrate(str(config), str(mocap), str(joints))
                zs += list(z_scores(r, truth).values())
                chi.append(r.reduced_chi2)
                frames.append(r.frames_used)
        zs = np.asarray(zs)
        lines.append(f"| {align} | {seeds} | {len(zs)} | {np.sqrt(np.mean(zs ** 2)):.3f} | "
                     f"{100 * np.mean(np.abs(zs) < 1):.1f} % | {100 * np.mean(np.abs(zs) < 3):.1f} % | "
                     f"{np.abs(zs).max():.2f} | {np.mean(chi):.3f} | {np.mean(frames):.0f} |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--markdown", default=None, help="also write the table to this file")
    ap.add_argument("--coverage", type=int, default=0, help="instead: coverage of sigma over this many seeds")
    args = ap.parse_args(argv)
    if args.coverage:
        text = coverage(args.coverage)
        print(text)
        if args.markdown:
            Path(args.markdown).write_text(text + "\n")
        return 0
    truth = Truth()
    tp = np.concatenate([[truth.link_length], truth.yaw_offsets, truth.head_body, truth.tail_body])
    rows = []
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        config = write_config(d / "robot.toml", truth, extra='loss = "none"\n')
        for seed in range(args.seeds):
            mocap, joints = make_recording(d, truth, seed=500 + seed, duration=args.duration)
            c0 = time.process_time()
            pc, sc, tc, itc = ceres_fit(config, mocap, joints)
            c1 = time.process_time()
            samples = _core.calib.calibration_samples(str(config), str(mocap), str(joints))
            ps, ss, ts, nfev, _ = scipy_fit(samples)
            c2 = time.process_time()
            free = sc > 0
            zc = np.abs(pc - tp)[free] / sc[free]
            zs = np.abs(ps - tp)[free] / ss[free]
            diff = np.abs(pc - ps)[free] / sc[free]
            sig_ratio = ss[free] / sc[free]
            rows.append(dict(seed=seed, frames=len(samples), tc=tc, ts=ts, itc=itc, nfev=nfev,
                             zc=zc.max(), zs=zs.max(), diff=diff.max(), sig=(sig_ratio.min(), sig_ratio.max()),
                             dl=(abs(pc[0] - tp[0]) * 1e6, abs(ps[0] - tp[0]) * 1e6),
                             cpu=(c1 - c0, c2 - c1)))
    lines = [
        f"n = {truth.n}, {args.duration:g} s takes (mocap 120 Hz, joints 50 Hz, 1 mm / 0.1 deg / 0.088 deg noise, "
        f"2 % occluded), loss = \"none\", {truth.n + 5} free parameters. Wall times are the fits only (two passes + "
        "covariance); CPU times are end to end from the files (both read and align them with the same C++ readers), "
        "all in one process.",
        "",
        "| seed | frames | Ceres fit wall [s] (iter.) | SciPy fit wall [s] (evals) | SciPy / Ceres wall "
        "| SciPy / Ceres CPU end to end | max err Ceres [sigma] | max err SciPy [sigma] | max Ceres - SciPy [sigma] "
        "| sigma SciPy / Ceres | l err Ceres / SciPy [um] |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['seed']} | {r['frames']} | {r['tc']:.3f} ({r['itc']}) | {r['ts']:.3f} ({r['nfev']}) | "
                     f"{r['ts'] / r['tc']:.2f} | {r['cpu'][1] / r['cpu'][0]:.2f} | {r['zc']:.2f} | {r['zs']:.2f} | {r['diff']:.2e} | "
                     f"{r['sig'][0]:.4f} .. {r['sig'][1]:.4f} | {r['dl'][0]:.1f} / {r['dl'][1]:.1f} |")
    text = "\n".join(lines)
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
