"""The controller through Python: eq. (9) realises eq. (10), eta is dV_u/dphi, (20) stops, bad input."""
import math

import numpy as np
import pytest

import snakecpp as sc

L = 0.0685


@pytest.fixture
def setup(paper_head, paper_phi):
    m = sc.PlanarModel(9, L)
    return m, sc.TwoPointController(m, 8), sc.candidate_modes(9, 8), paper_head, paper_phi


def test_input_realises_the_closed_loop(setup):
    m, c, modes, head, phi = setup
    c = sc.TwoPointController(m, 8, u_lim=0.0)
    w = c.regulated(head, phi)
    w_d, w_d_dot = w + np.array([0.01, 0, 0, 0, 0, 0.03]), np.full(6, 0.002)
    index, vm = c.select_mode(head, phi, modes)
    g = modes[index]
    r = c.input(head, phi, g, w_d, w_d_dot)
    assert not r.stopped and r.status == "ok"
    u = r.u
    At, Bt = m.two_point_matrices(head, phi, g, 8)
    e = w_d - w
    np.testing.assert_allclose(Bt @ u, At @ (w_d_dot + 4.0 * e), atol=1e-10)
    # V_m of the chosen mode is the smallest singular value of Bt, and the largest over the candidates.
    assert vm == pytest.approx(np.linalg.svd(Bt, compute_uv=False).min(), rel=1e-10)
    assert all(c.mode_cost(head, phi, mode) <= vm + 1e-15 for mode in modes)


def test_eta_is_the_gradient_of_the_subtask_cost(setup):
    m, _, modes, head, _ = setup
    c = sc.TwoPointController(m, 8, ku=[0.6, 0.8, 0.4])
    phi = np.array([1.0, -0.9, 0.3, 0.2, -1.1, 0.5, 0.9, -0.2, 0.1])
    g = modes[17]
    _, eta = c.subtask_cost(head, phi, g)
    h = 1e-6
    fd = np.array([(c.subtask_cost(head, phi + h * e, g)[0] - c.subtask_cost(head, phi - h * e, g)[0]) / (2 * h)
                   for e in np.eye(9)])
    np.testing.assert_allclose(eta, fd, rtol=1e-6, atol=1e-9)


def test_input_constraint_and_never_nan(setup):
    m, _, modes, head, phi = setup
    c = sc.TwoPointController(m, 8, u_lim=1e-4)
    w = c.regulated(head, phi)
    r = c.input(head, phi, modes[0], w + 0.05, np.zeros(6))
    assert r.stopped and r.status == "input_limit" and np.all(r.u == 0) and np.linalg.norm(r.u_raw) > 1e-4
    with pytest.raises(ValueError, match=r"w_d\[1\] is not finite"):
        c.input(head, phi, modes[0], np.array([0, np.inf, 0, 0, 0, 0]), np.zeros(6))
    with pytest.raises(ValueError, match="grounded"):
        c.input(head, phi, np.ones(8, bool), w, np.zeros(6))
    for bad in (np.full(9, 2), np.full(9, 0.5), np.full(9, np.nan)):  # a mask holds booleans or 0/1 only
        with pytest.raises(ValueError, match="grounded must hold booleans or 0/1"):
            c.input(head, phi, bad, w, np.zeros(6))
    with pytest.raises(ValueError, match="empty"):
        c.select_mode(head, phi, np.zeros((0, 9), bool))
    with pytest.raises(ValueError, match="kv"):
        sc.TwoPointController(m, 8, kv=-1.0)
    with pytest.raises(ValueError, match="wheel = 12"):
        sc.TwoPointController(m, 12)


def test_tracking_converges_in_the_kinematic_simulator(setup):
    """From a 5 mm / 0.02 rad initial error, a slow target is tracked to < 0.1 mm in 3 s."""
    m, _, modes, head, phi = setup
    c = sc.TwoPointController(m, 8)
    sim = sc.KinematicSimulator(m, 4)
    w0 = c.regulated(head, phi)
    target = sc.Target(w0, [10.0], [w0 + np.array([-0.02, -0.01, 0.05, -0.02, -0.01, 0.05])])
    head = head + np.array([0.005, 0, 0.02])
    index, _ = c.select_mode(head, phi, modes)
    errors = []
    for k in range(60):
        w_d, w_d_dot = target.at(k * 0.05)
        out = c.input(head, phi, modes[index], w_d, w_d_dot)
        assert not out.stopped, out.status
        errors.append(np.abs(out.error).max())
        head, phi, slip = sim.step(head, phi, out.u, modes[index], 0.05)
        assert slip < 1e-3
    assert errors[0] > 4e-3 and errors[-1] < 1e-4


def test_predictive_selection_with_zero_horizon_is_the_paper_selection(setup):
    m, c, modes, head, phi = setup
    w0 = c.regulated(head, phi)
    target = sc.Target(w0, [120.0], [w0])
    sel = sc.PredictiveModeSelector(m, 8, steps=0)
    assert sel.select(0.0, head, phi, modes, target, 9) == c.select_mode(head, phi, modes)
