"""A plain NumPy implementation of the planar model and the controller, written the way a researcher would
write it from the paper: the baseline of bench_core.py, and an independent check of the C++ core
(tests/test_numpy_baseline.py compares the two).

Conventions are docs/conventions.md's (0-based wheels, head tip, alternating yaw/pitch, B phi_dot on the right of eq. 2).
"""
from __future__ import annotations

import math

import numpy as np


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi if a != math.pi else a


class NumpyModel:
    def __init__(self, n: int, l: float):
        self.n, self.l = n, l

    def headings(self, head, phi):
        return head[2] + np.cumsum(phi)

    def wheel_poses(self, head, phi):
        n, l = self.n, self.l
        th = self.headings(head, phi)
        joint = head[:2] - l * np.array([math.cos(head[2]), math.sin(head[2])])
        out = np.zeros((n, 3))
        for i in range(n):
            e = np.array([math.cos(th[i]), math.sin(th[i])])
            out[i, :2] = joint - l * e
            out[i, 2] = th[i]
            joint = joint - 2 * l * e
        return out

    def head_constraints(self, head, phi):
        n, l = self.n, self.l
        th = self.headings(head, phi)
        A = np.zeros((n, 3))
        B = np.zeros((n, n))
        for i in range(n):
            A[i, 0] = math.sin(th[i])
            A[i, 1] = -math.cos(th[i])
            A[i, 2] = l + l * math.cos(th[i] - head[2]) + 2 * l * sum(math.cos(th[i] - th[j]) for j in range(i))
            for m in range(i + 1):
                B[i, m] = -(l + 2 * l * sum(math.cos(th[i] - th[j]) for j in range(m, i)))
        return A, B

    def point_jacobians(self, head, phi, k):
        n, l = self.n, self.l
        th = self.headings(head, phi)
        perp = lambda a: np.array([-math.sin(a), math.cos(a)])  # noqa: E731
        J1 = np.eye(3)
        J1[:2, 2] = -(l * perp(head[2]) + 2 * l * sum(perp(th[j]) for j in range(k)) + l * perp(th[k]))
        J2 = np.zeros((3, n))
        for m in range(k + 1):
            J2[:2, m] = -(2 * l * sum((perp(th[j]) for j in range(m, k)), np.zeros(2)) + l * perp(th[k]))
            J2[2, m] = 1.0
        return J1, J2

    def two_point_matrices(self, head, phi, grounded, k):
        A, B = self.head_constraints(head, phi)
        J1, J2 = self.point_jacobians(head, phi, k)
        g = np.asarray(grounded, bool)
        ns = int(g.sum())
        At = np.zeros((ns + 3, 6))
        At[:ns, :3] = A[g]
        At[ns:, :3] = -J1
        At[ns:, 3:] = np.eye(3)
        Bt = np.vstack([B[g], J2])
        return At, Bt


def d_At_dphi(model, head, phi, grounded, k):
    """dAt/dphi_m for m = 0..n-1, shape (n, n_sigma + 3, 6): the same analytic derivative as the C++ core."""
    n, l = model.n, model.l
    th = model.headings(head, phi)
    g = np.asarray(grounded, bool)
    rows = [i for i in range(n) if g[i]]
    ns = len(rows)
    d = np.zeros((n, ns + 3, 6))
    for r, i in enumerate(rows):
        for m in range(i + 1):
            d[m, r, 0] = math.cos(th[i])
            d[m, r, 1] = math.sin(th[i])
            d[m, r, 2] = -l * math.sin(th[i] - head[2]) - 2 * l * sum(math.sin(th[i] - th[j]) for j in range(m))
    for m in range(k + 1):
        v = l * np.array([math.cos(th[k]), math.sin(th[k])])
        v = v + 2 * l * sum((np.array([math.cos(th[j]), math.sin(th[j])]) for j in range(m, k)), np.zeros(2))
        d[m, ns:ns + 2, 2] = -v
    return d


class NumpyController:
    """eq. (9) with the paper's V_u (eqs. 12-16) and its analytic gradient (k_u3 = 0 as in the paper, so only the
    joint-limit and det(At^T At) terms), the input constraint (20), and V_m of eq. (17)."""

    def __init__(self, model: NumpyModel, k: int, Kp=4.0, kv=2.0, ku=(0.6, 0.8, 0.0), km=(0.0, 1.0),
                 c_phi=math.pi / 4, u_lim=4.0):
        self.m, self.k = model, k
        self.Kp = np.full(6, Kp) if np.isscalar(Kp) else np.asarray(Kp, float)
        self.kv, self.ku, self.km, self.c_phi, self.u_lim = kv, np.asarray(ku), np.asarray(km), c_phi, u_lim

    def regulated(self, head, phi):
        return np.concatenate([head, self.m.wheel_poses(head, phi)[self.k]])

    def subtask_cost(self, head, phi, g):
        At, Bt = self.m.two_point_matrices(head, phi, g, self.k)
        excess = np.maximum(np.abs(phi) - self.c_phi, 0.0)
        v1 = -np.sum(excess ** 2)
        v2 = np.linalg.det(At.T @ At)
        v3 = np.linalg.det(Bt @ Bt.T) if Bt.shape[0] <= Bt.shape[1] else 0.0
        return self.ku[0] * v1 + self.ku[1] * v2 + self.ku[2] * v3

    def eta(self, head, phi, g):
        """dV_u/dphi: the joint-limit term and d det(At^T At) = sum_i 2 s_i prod_{j!=i} s_j^2 u_i^T dAt v_i."""
        if self.ku[2] != 0:
            return self.eta_fd(head, phi, g)
        excess = np.maximum(np.abs(phi) - self.c_phi, 0.0)
        out = self.ku[0] * (-2.0 * excess * np.sign(phi))
        if self.ku[1]:
            At, _ = self.m.two_point_matrices(head, phi, g, self.k)
            U, s, Vt = np.linalg.svd(At, full_matrices=False)
            c = np.array([2 * s[i] * np.prod(np.delete(s, i) ** 2) for i in range(6)])
            dA = d_At_dphi(self.m, head, phi, g, self.k)
            for m in range(self.m.n):
                out[m] += self.ku[1] * sum(c[i] * U[:, i] @ dA[m] @ Vt[i] for i in range(6))
        return out

    def eta_fd(self, head, phi, g, h=1e-6):
        """dV_u/dphi by central differences (a check of eta())."""
        out = np.zeros(self.m.n)
        for j in range(self.m.n):
            e = np.zeros(self.m.n)
            e[j] = h
            out[j] = (self.subtask_cost(head, phi + e, g) - self.subtask_cost(head, phi - e, g)) / (2 * h)
        return out

    def input(self, head, phi, g, w_d, w_d_dot):
        At, Bt = self.m.two_point_matrices(head, phi, g, self.k)
        e = w_d - self.regulated(head, phi)
        e[2], e[5] = wrap(e[2]), wrap(e[5])
        Bp = np.linalg.pinv(Bt)
        u = Bp @ At @ (w_d_dot + self.Kp * e) + (np.eye(self.m.n) - Bp @ Bt) @ (self.kv * self.eta(head, phi, g))
        if self.u_lim > 0 and np.linalg.norm(u) > self.u_lim:
            return np.zeros_like(u), True
        return u, False

    def mode_cost(self, head, phi, g):
        At, Bt = self.m.two_point_matrices(head, phi, g, self.k)
        v = 0.0
        if self.km[0]:
            v += self.km[0] * np.linalg.svd(At, compute_uv=False).min()
        if self.km[1]:
            v += self.km[1] * (np.linalg.svd(Bt, compute_uv=False).min() if Bt.shape[0] <= Bt.shape[1] else 0.0)
        return v

    def select_mode(self, head, phi, modes):
        costs = [self.mode_cost(head, phi, g) for g in modes]
        i = int(np.argmax(costs))
        return i, costs[i]


def head_velocity(model, head, phi, g, u):
    A, B = model.head_constraints(head, phi)
    g = np.asarray(g, bool)
    v, *_ = np.linalg.lstsq(A[g], B[g] @ u, rcond=None)
    return v


def sim_step(model, head, phi, u, g, dt, substeps=4):
    h = dt / substeps
    for _ in range(substeps):
        k1 = head_velocity(model, head, phi, g, u)
        k2 = head_velocity(model, head + 0.5 * h * k1, phi + 0.5 * h * u, g, u)
        k3 = head_velocity(model, head + 0.5 * h * k2, phi + 0.5 * h * u, g, u)
        k4 = head_velocity(model, head + h * k3, phi + h * u, g, u)
        head = head + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        phi = phi + h * u
    return head, phi


def predictive_select(ctrl, model, t, head, phi, modes, target, steps, dt):
    """eq. (19) with phi = Gamma = V_m over `steps` periods, one RK4 step per period (as the C++ selector)."""
    best, best_J = 0, -math.inf
    for c, g in enumerate(modes):
        h, p = head.copy(), phi.copy()
        integral = 0.0
        for j in range(steps):
            w_d, w_d_dot = target(t + j * dt)
            u, _ = ctrl.input(h, p, g, w_d, w_d_dot)
            integral += ctrl.mode_cost(h, p, g) * dt
            h, p = sim_step(model, h, p, u, g, dt, substeps=1)
        J = ctrl.mode_cost(h, p, g) + integral
        if J > best_J:
            best, best_J = c, J
    return best, best_J
