"""The 3D head-and-tail model through the Python bindings: matrices vs finite differences, the planar special case."""
import math

import numpy as np
import pytest

import snakecpp as sc
import snakecpp.spatial as sp

L = 0.0685


def handcart_phi_bar():
    q = np.zeros(21)
    q[3:12] = [0.253354, 0.456038, 0.304025, 0.506708, 0.202683, 0.456038, 0.354696, 0.405367, 0.202683]
    q[15], q[17], q[18], q[20] = -0.55, 0.55, 0.55, -0.55
    return q


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def test_tail_jacobians_match_finite_differences():
    rng = np.random.default_rng(0)
    m = sp.SpatialModel(15, L, 3, 3)
    for _ in range(5):
        q = rng.uniform(-0.6, 0.6, m.n_j)
        head = m.place([0.1, 0.2, 0.5], q)
        hd, qd = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, m.n_j)
        J1, J2 = m.tail_jacobians(head, q)
        assert J1.shape == (6, 6) and J2.shape == (6, m.n_j)
        h = 1e-6
        tp, tm = m.tail_pose(head + h * hd, q + h * qd), m.tail_pose(head - h * hd, q - h * qd)
        fd = (tp - tm) / (2 * h)
        fd[3:] = wrap(tp[3:] - tm[3:]) / (2 * h)
        np.testing.assert_allclose(J1 @ hd + J2 @ qd, fd, atol=1e-7)


def test_head_constraints_are_the_wheel_and_floor_velocities():
    rng = np.random.default_rng(1)
    m = sp.SpatialModel(15, L, 3, 3)
    g = np.zeros(15, bool)
    g[[2, 4, 7, 11]] = True
    q = rng.uniform(-0.6, 0.6, m.n_j)
    head = m.place([0.0, 0.0, 1.0], q)
    A, B = m.head_constraints(head, q, g)
    assert A.shape == (4 + 3, 6) and B.shape == (7, m.n_j)
    hd, qd = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, m.n_j)
    h = 1e-6
    wp = m.wheel_positions(head + h * hd, q + h * qd)
    wm = m.wheel_positions(head - h * hd, q - h * qd)
    v = (wp - wm) / (2 * h)
    lhs = B @ qd - A @ hd
    # Wheel rows: the lateral velocity of the axle (the axle direction is horizontal on the floor, from the geometry:
    # the wheel's unit heading is the direction from its yaw joint to the wheel).
    pts = m.body_points(head, q)  # tip, yaw 0, pitch 0 (wheel 0), yaw 1, ...
    for r, i in enumerate(np.flatnonzero(g)):
        e = pts[2 * i + 1] - pts[2 * i + 2]  # yaw joint i minus wheel i: the unit's forward axis
        e /= np.linalg.norm(e)
        axle = np.array([-e[1], e[0], 0.0]) / math.hypot(e[0], e[1])
        assert lhs[r] == pytest.approx(axle @ v[i], abs=1e-7)
    assert lhs[4] == pytest.approx(v[2, 2], abs=1e-7)  # z of wheel g0 = 2


def test_planar_model_is_the_special_case():
    rng = np.random.default_rng(2)
    n = 9
    s, p = sp.SpatialModel(n, L, 0, 0), sc.PlanarModel(n, L)
    phi = rng.uniform(-0.9, 0.9, n)
    hp = np.array([0.1, -0.2, 2.0])
    head = np.array([hp[0], hp[1], 0, 0, 0, hp[2]])
    np.testing.assert_allclose(s.wheel_positions(head, phi)[:, :2], p.wheel_poses(hp, phi)[:, :2], atol=1e-12)
    g = np.ones(n, bool)
    A, B = s.head_constraints(head, phi, g)
    Ap, Bp = p.head_constraints(hp, phi)
    np.testing.assert_allclose(A[:n][:, [0, 1, 5]], Ap, atol=1e-12)
    np.testing.assert_allclose(B[:n], Bp, atol=1e-12)
    J1, J2 = s.tail_jacobians(head, phi)
    J1p, J2p = p.point_jacobians(hp, phi, n - 1)
    np.testing.assert_allclose(J1[np.ix_([0, 1, 5], [0, 1, 5])], J1p, atol=1e-12)
    np.testing.assert_allclose(J2[[0, 1, 5]], J2p, atol=1e-12)


def test_stacked_matrices_and_bad_arguments():
    m = sp.SpatialModel(15, L, 3, 3)
    q = handcart_phi_bar()
    head = m.place([0, 0, 0], q)
    assert m.floor_violation(head, q) < 1e-12
    g = np.zeros(15, bool)
    g[[2, 5, 8, 11]] = True
    Ab, Bb = m.two_point_matrices(head, q, g)
    assert Ab.shape == (13, 12) and Bb.shape == (13, 21)
    J1, J2 = m.tail_jacobians(head, q)
    np.testing.assert_array_equal(Ab[7:, :6], -J1)
    np.testing.assert_array_equal(Bb[7:], J2)
    with pytest.raises(ValueError, match="phi_bar"):
        m.tail_pose(head, q[:20])
    bad = g.copy()
    bad[0] = True
    with pytest.raises(ValueError, match="grounded middle"):
        m.head_constraints(head, q, bad)
    with pytest.raises(ValueError, match="n_h"):
        sp.SpatialModel(15, L, 8, 8)


def test_controller_eta_against_finite_differences_and_never_nan():
    m = sp.SpatialModel(15, L, 3, 3)
    gains = sp.SpatialGains()
    gains.ku = [0.6, 2.0, 3.0]
    gains.c_phi = 0.3
    c = sp.SpatialController(m, gains)
    q = handcart_phi_bar()
    head = m.place([0, 0, 0], q)
    g = np.zeros(15, bool)
    g[[2, 5, 8, 11]] = True
    V, eta = c.subtask_cost(head, q, g)
    h = 1e-5
    for j in (0, 5, 16, 19):
        qp, qm = q.copy(), q.copy()
        qp[j] += h
        qm[j] -= h
        fd = (c.subtask_cost(head, qp, g)[0] - c.subtask_cost(head, qm, g)[0]) / (2 * h)
        assert eta[j] == pytest.approx(fd, rel=1e-6, abs=1e-6)
    w = m.regulated(head, q)
    wd_dot = np.zeros(12)
    wd_dot[0] = 5.0  # 5 m/s: eq. (20) must zero the input
    r = c.input(head, q, g, w, wd_dot)
    assert r.stopped and r.status == "input_limit" and np.all(r.u == 0)
    assert np.linalg.norm(r.u_raw) > gains.u_lim
    wd_dot[0] = math.nan  # the binding rejects it before the controller (which would also zero u)
    with pytest.raises(ValueError, match="not finite"):
        c.input(head, q, g, w, wd_dot)
