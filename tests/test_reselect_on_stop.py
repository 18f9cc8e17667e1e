"""[control] reselect_on_stop: a step stopped by eq. (20) selects again at once among the modes it does not stop.
Every run here has the paper's rule, `constraint = "stop"` (examples/tracking.toml scales instead).

Without it, eq. (20) holds u = 0 while the target moves on; the growing error keeps |u| past u_lim in every mode,
so the robot never moves again (the latch). The target is conftest.RANDOM_TARGET_0, one of
bench/studies/robustness.py's random targets (seed 1, number 0): reachable as a pose, with a large turn on the way.
"""
import numpy as np

from conftest import tracking_variant as variant


def test_without_reselection_a_stop_zeroes_u(tmp_path):
    """The paper's rule on this target: eq. (20) trips (the precondition of the test below), and every stopped step
    sends u = 0 until a selection on the t_sigma grid. (Measured: first stop at 44.9 s, stopped for good from
    48.2 s, 0.54 m off at the end: the latch that reselect_on_stop removes; documented, not asserted.)"""
    s, log = variant(tmp_path, "latched", 'constraint = "stop"\nreselect_on_stop = false')
    stopped = log["stopped"] > 0
    assert stopped.any()
    assert np.all(log.matrix("u", log.n)[stopped] == 0.0)
    assert set(log["status"][stopped]) == {"input_limit"}
    # without reselection a mode changes only on the t_sigma grid
    assert np.all(np.round(log["t"][log["selected"].astype(bool)] / 2.0, 6) % 1 == 0)


def test_reselection_leaves_every_stop_and_keeps_tracking(tmp_path):
    s, log = variant(tmp_path, "reselect", 'constraint = "stop"\nreselect_on_stop = true')
    assert s["steps_stopped"] == 0                       # every step that eq. (20) would stop ran another mode
    assert s["max_position_error_after_settle"] < 0.01   # measured 6.9 mm
    assert s["max_orientation_error_after_settle"] < 0.02
    # the extra selections are marked in the log, off the t_sigma grid
    off_grid = log["selected"].astype(bool) & (np.round(log["t"] / 2.0, 6) % 1 != 0)
    assert off_grid.sum() > 0


def test_reselection_changes_nothing_when_nothing_stops(tmp_path):
    """Section V never trips eq. (20): the run with the option is the run without it, step for step."""
    a, la = variant(tmp_path, "off", 'constraint = "stop"\nreselect_on_stop = false', target="")
    b, lb = variant(tmp_path, "on", 'constraint = "stop"\nreselect_on_stop = true', target="")
    assert a["steps_stopped"] == b["steps_stopped"] == 0
    np.testing.assert_array_equal(la.phi, lb.phi)
    np.testing.assert_array_equal(la["mode"], lb["mode"])
