"""The control loop with a support-margin filter on the mode candidates (``[engine] support_margin``).

The C++ ``ControlLoop`` selects among every candidate that meets the paper's conditions (i), (ii') and (iii).
On a body with mass some of them cannot stand: the centre of mass lies outside the support polygon of their
grounded tyres, and the body tips onto a lifted wheel whatever the pitch joints do (14 of the 80 candidates in the
caging shape of Section VI-A, docs/mujoco.md). :class:`MarginLoop` is the same loop (mode selection every
t_sigma by the C++ ``PredictiveModeSelector``, the input by the C++ ``TwoPointController``, both bound) with one
change: at every selection the candidates whose support margin at the measured yaw angles is below
``min_margin`` are left out. If none is left, the candidates within ``fallback_band`` of the best margin are
offered instead (the loop must pick something; the log's ``candidates_ok`` column shows 0 then).

Tutorial
--------
::

    loop = MarginLoop(cfg, min_margin=0.01, track=0.026)    # cfg: a parsed Config
    rec = loop.step(head_measured, phi_measured)             # a StepRecord-like object (fields of log.csv)
    writer = CsvLog(path, cfg.n, extra_columns); writer.write(rec, extra_values)

\\warning This loop re-creates ControlLoop in Python from the bindings (controller, predictive selector with every
``predict_*`` weight, target); a [control] key it does not know is refused. :meth:`MarginLoop.check_against`
compares the first step with the C++ loop, so a gain or default that drifts apart fails loudly instead of silently
running another controller.
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from .lifting import support_margin

#: [control] keys that map 1:1 onto keyword arguments of the bound controller / selector (same defaults).
_GAIN_KEYS = ("Kp", "kv", "ku", "km", "c_phi", "u_lim", "redundancy", "scale_redundant", "limit_margin",
              "limit_gain")
#: Every [control] key of config.hpp this loop knows (mirrors or refuses); a key added to the C++ loop later is
#: refused rather than silently ignored.
_KNOWN_KEYS = set(_GAIN_KEYS) | {"wheel", "dt", "t_sigma", "horizon", "predict_joint_weight", "predict_stop_weight",
                                  "predict_centre_weight", "predict_error_weight", "duration", "reselect_on_stop"}


@dataclass
class Record:
    """One control step, the fields of a log.csv row (like ``_core.StepRecord``)."""

    step: int = 0  #: step index k
    t: float = 0.0  #: time k dt [s]
    w: np.ndarray = field(default_factory=lambda: np.zeros(6))  #: regulated variables, angles wrapped
    w_d: np.ndarray = field(default_factory=lambda: np.zeros(6))  #: target, angles wrapped
    error: np.ndarray = field(default_factory=lambda: np.zeros(6))  #: w_d - w, angles wrapped
    phi: np.ndarray = field(default_factory=lambda: np.zeros(0))  #: measured yaw angles
    u: np.ndarray = field(default_factory=lambda: np.zeros(0))  #: joint input sent [rad/s]
    mode: int = 0  #: index in the full candidate list
    grounded: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))  #: the mode's grounded wheels
    V_m: float = 0.0  #: mode cost (17) now
    V_u: float = 0.0  #: subtask cost (12)
    stopped: bool = False  #: the input was zeroed
    status: str = "ok"  #: why
    J: float = 0.0  #: objective (19) when selected
    selected: bool = False  #: a selection ran at this step
    slip: float = 0.0  #: largest grounded-wheel side slip over the step [m/s], set by the engine
    candidates_ok: int = 0  #: candidates that passed the margin filter at the last selection


def _wrap(a: float) -> float:
    return float(np.remainder(a + np.pi, 2 * np.pi) - np.pi)


def _wrapped(w) -> np.ndarray:
    w = np.array(w, dtype=float)
    w[2], w[5] = _wrap(w[2]), _wrap(w[5])
    return w


class MarginLoop:
    """ControlLoop with a support-margin filter on the candidates (see the module docstring)."""

    def __init__(self, cfg, min_margin: Optional[float], track: float, link_mass: float = 0.1, wheel_mass: float = 0.01,
                 fallback_band: float = 0.005, predict: bool = False, predict_every: int = 10) -> None:
        from .. import _core

        control = tomllib.loads(cfg.section("control") or "")
        unknown = sorted(set(control) - _KNOWN_KEYS)
        if unknown:
            raise ValueError(f"[engine] support_margin, lift_hold: [control] {', '.join(unknown)} is not mirrored by "
                             "snakecpp/mujoco/loop.py; drop support_margin and lift_hold for this config")
        if min_margin is not None and not (np.isfinite(min_margin) and -0.1 <= min_margin <= 0.1):
            raise ValueError(f"[engine] support_margin = {min_margin!r} is out of range: need -0.1 <= value <= 0.1 m")
        self.cfg = cfg
        self.ref = _core.ControlLoop(cfg)  # candidates, model, target, initial state; and the reference loop
        self.model = self.ref.model
        self.modes = np.asarray(self.ref.modes, dtype=bool)
        self.target = self.ref.target
        self.n = cfg.n
        gains = {k: control[k] for k in _GAIN_KEYS if k in control}
        gains["joint_limit"] = cfg.joint_limit
        self.controller = _core.TwoPointController(self.model, cfg.wheel, **gains)
        self.selector = _core.PredictiveModeSelector(
            self.model, cfg.wheel, steps=int(round(cfg.horizon / cfg.dt)), dt=cfg.dt, substeps=1,
            joint_weight=float(control.get("predict_joint_weight", 0.0)),
            stop_weight=float(control.get("predict_stop_weight", 0.0)),
            centre_weight=float(control.get("predict_centre_weight", 0.0)),
            error_weight=float(control.get("predict_error_weight", 0.0)), **gains)
        self.steps_per_mode = max(1, int(round(cfg.t_sigma / cfg.dt)))
        #: on a stop by eq. (20), select again at once among the allowed modes it does not stop (ControlLoop)
        self.reselect_on_stop = bool(control.get("reselect_on_stop", False))
        self.min_margin = None if min_margin is None else float(min_margin)  #: None: no filter
        self.fallback_band = float(fallback_band)
        self.track, self.link_mass, self.wheel_mass = float(track), float(link_mass), float(wheel_mass)
        #: also require the margin along the kinematic prediction of the whole hold (t_sigma), every
        #: ``predict_every`` control steps: the body keeps bending while a mode is held, and a margin that is fine
        #: at the selection can be gone a second later (seen on examples/tracking.toml)
        self.predict = bool(predict)
        self.predict_every = max(1, int(predict_every))
        self._sim = _core.KinematicSimulator(self.model, 1)
        self.k = 0
        self.mode = 0
        self.J = 0.0
        self.candidates_ok = len(self.modes)
        self.filtered_out_total = 0
        self.fallbacks = 0

    def initial_state(self):
        """(head, phi) of [initial]."""
        return self.ref.initial_state()

    def margins(self, phi) -> np.ndarray:
        """Support margin [m] of every candidate at yaw angles ``phi``."""
        p = self.cfg
        return np.array([support_margin(self.n, p.link_length, phi, g, self.track, self.link_mass, self.wheel_mass)
                         for g in self.modes])

    def _margin(self, phi, g) -> float:
        return support_margin(self.n, self.cfg.link_length, phi, g, self.track, self.link_mass, self.wheel_mass)

    def predicted_margin(self, t: float, head, phi, g) -> float:
        """Smallest support margin of mode ``g`` along the kinematic prediction of one hold (t_sigma) from
        (head, phi) at time t, with this loop's controller and target."""
        head, phi = np.asarray(head, float), np.asarray(phi, float)
        worst = self._margin(phi, g)
        dt = self.cfg.dt
        for j in range(self.steps_per_mode):
            w_d, w_d_dot = self.target.at(t + j * dt)
            u, _ = self.controller.input(head, phi, g, w_d, w_d_dot)
            head, phi, _ = self._sim.step(head, phi, u, g, dt)
            if (j + 1) % self.predict_every == 0 or j + 1 == self.steps_per_mode:
                worst = min(worst, self._margin(np.asarray(phi), g))
        return worst

    def allowed(self, phi, t: float = 0.0, head=None) -> np.ndarray:
        """Indices of the candidates the filter lets through at ``phi`` (never empty); with ``predict``, also
        along the predicted hold from (``head``, ``phi``) at time ``t``."""
        if self.min_margin is None:
            self.candidates_ok = len(self.modes)
            return np.arange(len(self.modes))
        m = self.margins(phi)
        if self.predict and head is not None:
            for c in np.flatnonzero(m >= self.min_margin):
                m[c] = min(m[c], self.predicted_margin(t, head, phi, self.modes[c]))
        ok = np.flatnonzero(m >= self.min_margin)
        self.candidates_ok = len(ok)
        if len(ok) == 0:
            self.fallbacks += 1
            ok = np.flatnonzero(m >= m.max() - self.fallback_band)
        self.filtered_out_total += len(self.modes) - self.candidates_ok
        return ok

    def _select(self, t, head, phi, idx) -> tuple[int, float]:
        j, J = self.selector.select(t, head, phi, self.modes[idx], self.target, self.n)
        return int(idx[j]), float(J)

    def step(self, head, phi, grounded_override=None) -> Record:
        """One control step from the measured state (selection every t_sigma among the allowed candidates)."""
        head = np.asarray(head, dtype=float)
        phi = np.asarray(phi, dtype=float)
        t = self.k * self.cfg.dt
        rec = Record(step=self.k, t=t)
        if self.k % self.steps_per_mode == 0:
            self.mode, self.J = self._select(t, head, phi, self.allowed(phi, t, head))
            rec.selected = True
        w_d, w_d_dot = self.target.at(t)
        g = self.modes[self.mode]
        ev = self.controller.evaluate(head, phi, g, w_d, w_d_dot)
        if ev["stopped"] and self.reselect_on_stop:
            idx = self.allowed(phi, t, head)
            j, J = self.selector.select_unstopped(t, head, phi, self.modes[idx], self.target, self.n)
            if j >= 0:
                self.mode, self.J = int(idx[j]), float(J)
                rec.selected = True
                g = self.modes[self.mode]
                ev = self.controller.evaluate(head, phi, g, w_d, w_d_dot)
        rec.w = _wrapped(self.controller.regulated(head, phi))
        rec.w_d = _wrapped(w_d)
        rec.error = np.asarray(ev["error"], dtype=float)
        rec.phi = phi.copy()
        rec.u = np.asarray(ev["u"], dtype=float)
        rec.mode, rec.grounded = self.mode, g.copy()
        rec.V_m, rec.V_u = float(ev["V_m"]), float(ev["V_u"])
        rec.stopped, rec.status = bool(ev["stopped"]), str(ev["status"])
        rec.J = self.J
        rec.candidates_ok = self.candidates_ok
        self.k += 1
        return rec

    def check_against(self, head, phi, atol: float = 1e-9) -> None:
        """Raises RuntimeError unless, unfiltered, this loop's first step equals the C++ ControlLoop's."""
        from .. import _core

        ref = _core.ControlLoop(self.cfg)
        r = ref.step(head, phi)
        j, _ = self._select(0.0, np.asarray(head, float), np.asarray(phi, float), np.arange(len(self.modes)))
        w_d, w_d_dot = self.target.at(0.0)
        u = np.asarray(self.controller.input(head, phi, self.modes[j], w_d, w_d_dot)[0])
        if j != r.mode or not np.allclose(u, np.asarray(r.u), atol=atol, rtol=0):
            raise RuntimeError(f"MarginLoop drifted from ControlLoop at step 0 (mode {j} vs {r.mode}, "
                               f"max |du| = {np.abs(u - np.asarray(r.u)).max():.3g}); a [control] key or default "
                               "of the C++ loop is not mirrored in snakecpp/mujoco/loop.py")


class CsvLog:
    """log.csv written from Python with the C++ LogWriter's columns and number format (flushed per row)."""

    def __init__(self, path, n: int, extra: list[str]) -> None:
        from .. import _core

        self.n, self.extra = n, list(extra)
        self.f = open(path, "w")
        self.f.write(",".join(_core.log_columns(n, self.extra)) + "\n")
        self.f.flush()

    def write(self, r, extra) -> None:
        """Appends one row (``r`` a :class:`Record`) and flushes it."""
        if len(extra) != len(self.extra):
            raise ValueError(f"log: expected {len(self.extra)} extra values, got {len(extra)}")
        g = lambda x: f"{x:.9g}"  # noqa: E731  (printf %.9g)
        parts = [f"{r.t:.4f}"]
        parts += [g(x) for x in r.w] + [g(x) for x in r.w_d] + [g(x) for x in r.error]
        parts += [g(x) for x in r.phi] + [g(x) for x in r.u]
        parts += [str(int(r.mode)), "".join("1" if b else "0" for b in r.grounded)]
        parts += [g(r.V_m), g(r.V_u), "1" if r.stopped else "0", g(r.slip), r.status, g(r.J),
                  "1" if r.selected else "0"]
        parts += [g(float(x)) for x in extra]
        self.f.write(",".join(parts) + "\n")
        self.f.flush()

    def close(self) -> None:
        """Flushes and closes the file."""
        if not self.f.closed:
            self.f.close()
