"""Section V in ideal kinematics (README, 'Results'): both readings of the paper's angles, three configurations."""
import math

import numpy as np
import pytest

from snakecpp.experiment import simulate
from snakecpp.logs import read_log

from conftest import EXAMPLES

# Issue 2's criteria: after the first 5 s position error <= 5 mm and orientation error <= 0.02 rad, |phi| <= pi/2
# throughout, eq. (20) active in <= 1 % of the steps.
def assert_meets_the_three_criteria(s: dict) -> None:
    assert s["max_position_error_after_settle"] <= 0.005
    assert s["max_orientation_error_after_settle"] <= 0.02
    assert s["steps_over_joint_limit"] == 0 and s["max_abs_phi"] <= math.pi / 2
    assert s["fraction_stopped"] <= 0.01


def ring_variant(tmp_path, control: str = "") -> str:
    """examples/tracking_ring.toml (the heading reading of the paper's angles) with [control] keys overridden."""
    path = tmp_path / "ring.toml"
    path.write_text(f'include = ["{EXAMPLES / "tracking_ring.toml"}"]\n[control]\n{control}\n')
    return path


def test_paper_gains_meet_the_criteria_with_the_tailward_reading(tmp_path):
    """examples/tracking_paper.toml: the paper's gains, t_p = t_k, the paper's pose and w_e read tail-ward."""
    s = simulate(EXAMPLES / "tracking_paper.toml", tmp_path, progress=False).summary
    assert s["candidates"] == 80 and s["steps"] == 2400
    assert_meets_the_three_criteria(s)  # measured 0.087 mm, 0.00033 rad, 1.11 rad, no stop
    # What the paper reports for its run: every selected mode has n_sigma = 4 (and 14 distinct modes; we
    # measure 14 too, which is not asserted: one tie broken differently would change it).
    assert set(s["n_sigma_histogram"]) == {"4"}
    assert 10 <= s["distinct_modes"] <= 20


def test_default_meets_the_criteria_further_from_the_limit(tmp_path):
    """examples/tracking.toml (predictive selection): the three criteria, and the joints further from pi/2."""
    s = simulate(EXAMPLES / "tracking.toml", tmp_path / "default", progress=False).summary
    p = simulate(EXAMPLES / "tracking_paper.toml", tmp_path / "paper", progress=False).summary
    assert_meets_the_three_criteria(s)  # measured 0.053 mm, 0.00014 rad, 0.95 rad, no stop (K_p = 1.5)
    assert s["max_abs_phi"] < p["max_abs_phi"] - 0.1  # 0.95 against 1.11 rad
    assert s["steps_stopped"] == 0
    assert s["steps_self_crossing"] == p["steps_self_crossing"] == 0  # the body never passes through itself


def test_hard_joint_limits_config_meets_the_criteria(tmp_path):
    """examples/tracking_limits.toml: the clamped resolution holds |phi| <= pi/2 - 0.05 and still tracks."""
    s = simulate(EXAMPLES / "tracking_limits.toml", tmp_path, progress=False).summary
    assert_meets_the_three_criteria(s)
    assert s["max_abs_phi"] <= math.pi / 2 - 0.05 + 1e-6


def test_heading_reading_paper_gains_track_for_the_first_minute(tmp_path):
    """The other reading (the ring target) with the paper's gains: tracking for the first minute, and eq. (20)
    zeroes every input it stops (what the run does later is documented in docs/joint_limits.md, not asserted)."""
    simulate(ring_variant(tmp_path, "horizon = 0.0\npredict_joint_weight = 0.0\npredict_stop_weight = 0.0\n"
                                    "reselect_on_stop = false"), tmp_path, progress=False)
    log = read_log(tmp_path)
    t, e = log["t"], log.errors
    # A median error of tens of micrometres, below 1 mm in 90 % of the steps; near-singular modes around
    # t = 44-47 s give transients of up to about 13 mm.
    early = (t > 5) & (t < 60)
    worst = np.abs(e[early]).max(axis=1)
    assert np.median(worst) < 1e-4
    assert np.quantile(worst, 0.90) < 1e-3
    assert worst.max() < 0.02
    # The paper's rule: a stopped step sends u = 0, for the reason it names.
    stopped = log["stopped"] > 0
    u = log.matrix("u", log.n)
    assert np.all(u[stopped] == 0.0)
    assert set(log["status"][stopped]) <= {"input_limit", "singular"}


def test_heading_reading_default_tracks_without_stalling(tmp_path):
    """examples/tracking_ring.toml: no stop and sub-millimetre tracking (where its joints and body go, past pi/2 and
    through itself, is the Results section's point, measured by `snakecpp simulate`, not asserted)."""
    s = simulate(EXAMPLES / "tracking_ring.toml", tmp_path, progress=False).summary
    assert s["steps_stopped"] == 0
    assert s["max_position_error_after_settle"] < 0.005
    assert s["max_orientation_error_after_settle"] < 0.02


def test_heading_reading_hard_limits_hold(tmp_path):
    """The ring target with the clamped resolution: |phi| within the limit, no stop, RMS error within 5 mm."""
    s = simulate(ring_variant(tmp_path, 'redundancy = "clamped"\nlimit_margin = 0.05\nlimit_gain = 5.0\n'
                                        "predict_error_weight = 30.0"), tmp_path, progress=False).summary
    log = read_log(tmp_path)
    assert s["steps_over_joint_limit"] == 0 and s["max_abs_phi"] <= math.pi / 2 - 0.05 + 1e-6
    assert s["steps_stopped"] == 0
    e = log.errors[log["t"] >= 5][:, [0, 1, 3, 4]]
    assert np.sqrt(np.mean(e ** 2)) < 0.005          # RMS position error (measured 2.0 mm)
    assert s["max_position_error_after_settle"] < 0.05  # measured 24 mm: the target needs a joint past the limit
    assert (log["status"] == "limited").mean() < 0.3


def test_section_v_rotated_by_pi_is_the_same_experiment(tmp_path):
    """The model is invariant under planar rotations: Section V turned by pi about the origin (positions negated,
    angles + pi) gives the same errors and joint angles. This is why examples/caging.toml may keep p_h(0) = [0, 0, pi]
    as a heading: under the tail-ward reading the paper's caging run is that run rotated by pi (docs/conventions.md)."""
    rotated = tmp_path / "rotated.toml"
    rotated.write_text(f'include = ["{EXAMPLES / "tracking_paper.toml"}"]\n[initial]\nhead = [0.0, 0.0, {math.pi!r}]\n'
                       f"[target]\nw_e = [0.4, 0.4, {math.pi / 2!r}, 0.8, 0.4, {-math.pi / 2!r}]\n")
    a = simulate(EXAMPLES / "tracking_paper.toml", tmp_path / "a", progress=False).summary
    b = simulate(rotated, tmp_path / "b", progress=False).summary
    la, lb = read_log(tmp_path / "a"), read_log(tmp_path / "b")
    np.testing.assert_allclose(lb["x_h"], -la["x_h"], atol=1e-7)
    np.testing.assert_allclose(lb.phi, la.phi, atol=1e-7)
    flip = np.array([-1, -1, 1, -1, -1, 1])  # position errors turn with the frame, angle errors do not
    np.testing.assert_allclose(lb.errors * flip, la.errors, atol=1e-7)
    assert (lb["mode"] == la["mode"]).all()
    assert b["max_abs_phi"] == pytest.approx(a["max_abs_phi"], abs=1e-7)
