"""[control] constraint = "scale": eq. (20) scales u down to u_lim instead of zeroing it, and the reference time
t_ref slows by the same factor, then catches up (docs/robustness.md).

The target is conftest.RANDOM_TARGET_0, on which the paper's rule latches (tests/test_reselect_on_stop.py). The
C++ suite checks the loop itself (ctest -R "ScaleWithoutABindingLimit|ScaleReturnsToTheTarget"); these tests check
what a user sees: the config keys, the log's t_ref column and the summary's lag.
"""
import numpy as np
import pytest

import snakecpp as sc

from conftest import tracking_variant


def test_scale_never_stops_for_u_lim_and_logs_its_reference_time(tmp_path):
    """Scaling alone (no reselection): eq. (20) binds on this target, never zeroes u for it, never lets |u| past
    u_lim, and the log's t_ref runs behind t and never backwards. (Measured: it also never latches, but it creeps on
    in modes near singular configuration II and ends 26 s behind, 24 mm off: docs/robustness.md.)"""
    s, log = tracking_variant(tmp_path, "scale", 'constraint = "scale"\nreselect_on_stop = false')
    status = set(log["status"])
    assert "scaled" in status                       # the precondition: eq. (20) binds on this target
    assert "input_limit" not in status              # and never zeroes u for it
    assert s["steps_stopped"] == 0
    u = log.matrix("u", log.n)
    assert np.all(np.linalg.norm(u, axis=1) <= 4.0 * (1 + 1e-7))   # |u| <= u_lim in every row (log.csv has 9 digits)
    lag = log["t"] - log["t_ref"]
    assert np.all(lag >= 0) and np.all(np.diff(log["t_ref"]) >= 0)
    assert s["max_lag"] == pytest.approx(lag.max()) and s["max_lag"] > 0
    assert s["final_lag"] == pytest.approx(lag[-1])


def test_scale_with_reselection_keeps_tracking(tmp_path):
    """The combination of the robust defaults: a step that eq. (20) would scale runs, in the same step, a mode whose
    input is within u_lim. On this target there always is one (measured: 4.7 mm after 5 s, no step scaled)."""
    s, log = tracking_variant(tmp_path, "scale_reselect", 'constraint = "scale"\nreselect_on_stop = true')
    assert s["steps_stopped"] == 0
    assert s["max_position_error_after_settle"] < 0.01
    assert s["max_lag"] < 1.0


def test_the_papers_rule_has_no_reference_time(tmp_path):
    s, log = tracking_variant(tmp_path, "stop", 'constraint = "stop"')
    assert "t_ref" not in log
    assert s["max_lag"] == 0.0 and s["final_lag"] == 0.0


@pytest.mark.parametrize("text, names", [
    ('[control]\nconstraint = "slow"\n', ["constraint", "stop", "scale"]),
    ('[control]\ncatch_up = 30.0\n', ["catch_up", "catch_up * dt <= 1"]),
    ('[control]\nmax_rate = 0.5\n', ["max_rate", "1"]),
])
def test_bad_constraint_keys_are_refused_naming_the_key_and_range(text, names):
    with pytest.raises(ValueError) as err:
        sc.parse_config(text)
    for name in names:
        assert name in str(err.value)
