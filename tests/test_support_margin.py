"""The support-margin condition ([modes] min_support_margin): a C++ mode filter of the one loop, for every engine.

The numbers are the caging shape of Section VI-A (docs/mujoco.md): 4 of the 80 candidates have their centre of mass
outside the support polygon of their grounded tyres and 10 more lie within 2.2 mm of its edge; the next candidates
have 15.7 mm.
"""
import math

import numpy as np
import pytest

import snakecpp as sc

from conftest import EXAMPLES

PI = math.pi
PHI_CAGING = np.array([0, PI / 9, PI / 9, PI / 6, PI / 9, PI / 6, PI / 6, PI / 6, 0])


def margins(phi, modes):
    m = sc.PlanarModel(9, 0.0685)
    return np.array([sc.support_margin(m, phi, g) for g in modes])


def test_support_margin_of_the_caging_candidates():
    modes = sc.candidate_modes(9, 8)
    m = margins(PHI_CAGING, modes)
    assert len(m) == 80
    assert (m < 0).sum() == 4 and (m < 0.0025).sum() == 14 and (m < 0.015).sum() == 14
    # On a straight body no margin exceeds the tyre track (26 mm): the centre line is the hull's widest span.
    assert margins(np.zeros(9), modes).max() <= 0.026 + 1e-12


def test_support_margin_is_the_distance_to_the_hull_of_the_grounded_tyres():
    # All wheels of a straight robot grounded: the hull is the rectangle of the tyres, the centre of mass lies on the
    # centre line, so the margin is the track.
    m = sc.PlanarModel(9, 0.0685)
    assert sc.support_margin(m, np.zeros(9), np.ones(9, bool)) == pytest.approx(0.026, abs=1e-12)
    assert sc.hull_margin(np.array([[0, 0], [1, 0], [1, 1], [0, 1]]), [0.5, 0.25]) == pytest.approx(0.25)
    assert sc.hull_margin(np.array([[0, 0], [1, 0], [1, 1], [0, 1]]), [1.5, 0.5]) == pytest.approx(-0.5)
    assert math.isnan(sc.hull_margin(np.array([[0, 0], [1, 0], [2, 0]]), [0, 0]))  # collinear: no hull


def test_loop_selects_only_modes_that_stand(tmp_path):
    # The paper's 80 candidates and its selection (largest V_m now) on the caging shape: caging.toml itself has six
    # grounded wheels and the predictive selection.
    cfg = sc.load_config(EXAMPLES / "caging.toml", {"modes.min_support_margin": 0.01, "modes.n_g": 4, "modes.n_l": 4,
                                                    "modes.support_margin_predict": False, "control.horizon": 0.0})
    loop = sc.ControlLoop(cfg)
    head, phi = loop.initial_state()
    np.testing.assert_allclose(phi, PHI_CAGING)
    r = loop.step(head, phi)
    assert r.selected and r.candidates_ok == 66
    assert sc.support_margin(loop.model, phi, r.grounded) >= 0.01
    # It is the paper's selection (largest V_m, eq. 17) among the candidates that stand.
    c = sc.TwoPointController(loop.model, 8)
    m = margins(np.asarray(phi), loop.modes)
    vm = np.array([c.mode_cost(head, phi, g) if ok else -np.inf for g, ok in zip(loop.modes, m >= 0.01)])
    assert r.mode == int(np.argmax(vm))


def test_no_candidate_passing_falls_back_to_the_best_margins():
    # Straight, nothing passes 5 cm (the margins are at most the 26 mm track): the loop must still run a mode, one
    # within 5 mm of the best margin, and count the fallback.
    cfg = sc.load_config(EXAMPLES / "tracking_paper.toml",
                         {"modes.min_support_margin": 0.05, "initial.phi": [0.01] * 4 + [-0.01] * 5})
    loop = sc.ControlLoop(cfg)
    head, phi = loop.initial_state()
    r = loop.step(head, phi)
    m = margins(np.asarray(phi), loop.modes)
    assert r.candidates_ok == 0 and loop.support_fallbacks == 1
    assert sc.support_margin(loop.model, phi, r.grounded) >= m.max() - 0.005


def test_support_condition_keys_are_checked():
    with pytest.raises(ValueError, match=r"\[modes\] min_support_margin = 0.5 is out of range"):
        sc.load_config(EXAMPLES / "caging.toml", {"modes.min_support_margin": 0.5})
    with pytest.raises(ValueError, match="support_margin_predict needs min_support_margin"):
        sc.load_config(EXAMPLES / "tracking_paper.toml", {"modes.support_margin_predict": True})
    with pytest.raises(ValueError, match=r"\[robot\] wheel_track = -1 is out of range"):
        sc.load_config(EXAMPLES / "caging.toml", {"robot.wheel_track": -1.0})
