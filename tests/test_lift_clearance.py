"""The rest-clearance condition ([modes] min_lift_clearance): the lifted tyres of a mode, with the body at rest in the
lift shape it is commanded with, must stay a fraction of the lift height off the floor (planar/lift_clearance.hpp).

The shape is the one the MuJoCo bench measured at t = 9 s of seed 14 of bench/campaigns/robust_mujoco.toml, where
mode 101010100 stood (support margin 20 mm) on its lifted tail wheel (docs/robustness.md).
"""
import math

import numpy as np
import pytest

import snakecpp as sc
from snakecpp import _core

from conftest import EXAMPLES

PHI_SEED14 = np.array([0.65, -0.6105, -0.7586, 0.6988, -0.614, 0.7487, 0.3845, 0.4587, -0.2335])
L = 0.0685
LIFT = 2 * L * math.sin(2 * math.pi / 180)  # the bench's [engine] lift_angle = 2 deg: 4.78 mm


def clearances(phi, modes):
    m = sc.PlanarModel(9, L)
    return np.array([_core.rest_clearance(m, phi, g, LIFT) for g in modes])


def test_loop_selects_only_modes_whose_lift_clears_the_floor_at_rest():
    # The paper's selection (largest V_m now) on the seed-14 shape, with the clearance condition alone.
    over = {"initial.phi": PHI_SEED14.tolist()}
    loop = sc.ControlLoop(sc.load_config(EXAMPLES / "tracking_paper.toml", {**over, "modes.min_lift_clearance": 0.5}))
    head, phi = loop.initial_state()
    r = loop.step(head, phi)
    q = clearances(phi, loop.modes)
    assert r.selected and r.candidates_ok == (q >= 0.5 * LIFT).sum() < len(loop.modes)
    assert _core.rest_clearance(loop.model, phi, r.grounded, LIFT) >= 0.5 * LIFT
    # It is the paper's selection among the candidates that pass.
    c = sc.TwoPointController(loop.model, 8)
    vm = np.array([c.mode_cost(head, phi, g) if ok else -np.inf for g, ok in zip(loop.modes, q >= 0.5 * LIFT)])
    assert r.mode == int(np.argmax(vm))
    # Off (the paper's config): every candidate competes.
    loop_off = sc.ControlLoop(sc.load_config(EXAMPLES / "tracking_paper.toml", over))
    assert loop_off.step(head, phi).candidates_ok == len(loop.modes)


def test_lift_clearance_keys_are_checked():
    with pytest.raises(ValueError, match=r"\[modes\] min_lift_clearance = 2 is out of range"):
        sc.load_config(EXAMPLES / "tracking.toml", {"modes.min_lift_clearance": 2.0})
    with pytest.raises(ValueError, match="lift_clearance_predict needs min_lift_clearance"):
        sc.load_config(EXAMPLES / "tracking_paper.toml", {"modes.lift_clearance_predict": True})


def test_rest_clearance_predicts_the_bench():
    """On MuJoCo, the candidates the rest clearance finds on the floor are on it, and those just above the threshold
    are up. Measured over all 80 candidates at this shape (docs/robustness.md): the 4 with a rest clearance under
    half the lift rest on a lifted tyre (at most 0.0 mm), the others clear at least 2.7 mm; median difference 0.03 mm.
    Here the 4 lowest and the 4 lowest above the threshold, each settled 0.6 s in its shape."""
    pytest.importorskip("mujoco")
    from snakecpp.mujoco import MujocoRobot, RobotParams

    p = RobotParams(n=9)
    assert p.lift_height == pytest.approx(LIFT)
    modes = np.asarray(_core.candidate_modes(9, 8))
    q = clearances(PHI_SEED14, modes)
    order = np.argsort(q)
    low = order[q[order] < 0.5 * LIFT]
    high = order[q[order] >= 0.5 * LIFT][:4]
    assert len(low) >= 2
    robot = MujocoRobot(p)
    for i in list(low[:4]) + list(high):
        robot.reset([0, 0, 0], PHI_SEED14, settle=0.05)
        robot.set_grounded(modes[i])
        robot.step(0.6)
        lifted = robot.wheel_heights()[~modes[i]].min()
        if q[i] < 0.5 * LIFT:
            assert lifted < 0.5e-3, (i, q[i], lifted)
        else:
            assert lifted > 0.4 * LIFT, (i, q[i], lifted)
