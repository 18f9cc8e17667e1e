"""The handcart of Section VI-B on MuJoCo (snakecpp.mujoco.handcart): the model (robot with raised head and tail,
forks, cart with free wheels and a handle), the lift of middle wheels, and a short closed-loop run behind the C++
3D loop."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

import snakecpp as sc
import snakecpp.spatial as sp

try:  # snakecpp.mujoco first: it sets MUJOCO_GL (egl / osmesa) before mujoco is loaded
    from snakecpp.mujoco import handcart as hc
except ImportError as err:  # pragma: no cover - mujoco not installed
    pytest.skip(f"MuJoCo bench unavailable: {err}", allow_module_level=True)
import mujoco  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "handcart.toml"
MUJOCO_EXAMPLE = ROOT / "examples" / "handcart_mujoco.toml"
ENCODER_RESOLUTION = 2 * math.pi / 4096


@pytest.fixture(scope="module")
def cfg():
    return sc.load_config(EXAMPLE)


@pytest.fixture(scope="module")
def loop(cfg):
    return sp.ControlLoop(cfg)


@pytest.fixture(scope="module")
def bench(cfg, loop):
    return hc.HandcartBench.from_config(cfg, loop)


def _initial(loop):
    return tuple(np.asarray(v) for v in loop.initial_state())


def _name(m, kind, i):
    return mujoco.mj_id2name(m, kind, i)


def test_model_has_the_cart_its_wheels_the_handle_and_the_raised_joints(cfg, loop, bench):
    m = bench.model
    J, B, G = mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_GEOM
    # The cart: a free body with two hinged (passive, unactuated) wheels and two ball casters.
    cart = mujoco.mj_name2id(m, B, "cart")
    assert cart >= 0 and m.body_parentid[cart] == 0
    assert m.jnt_type[m.body_jntadr[cart]] == mujoco.mjtJoint.mjJNT_FREE
    for side in ("l", "r"):
        j = mujoco.mj_name2id(m, J, f"cart_axle_{side}")
        assert j >= 0 and m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
        assert m.body_parentid[m.jnt_bodyid[j]] == cart
        assert not np.any(m.actuator_trnid[:, 0] == j)  # free: no actuator drives it
        assert mujoco.mj_name2id(m, G, f"cart_caster_{side}") >= 0
    # The handle: a horizontal capsule perpendicular to the travel at the handle height (+ the wheel radius).
    h = mujoco.mj_name2id(m, G, "cart_handle")
    assert m.geom_type[h] == mujoco.mjtGeom.mjGEOM_CAPSULE and m.geom_bodyid[h] == cart
    bench.reset(*_initial(loop), settle=0.0)
    d = bench.data
    axis = d.geom_xmat[h].reshape(3, 3)[:, 2]
    assert abs(axis[2]) < 1e-9 and abs(axis[0]) < 1e-9
    assert d.geom_xpos[h][2] == pytest.approx(cfg.target.handle_height + bench.params.wheel_radius, abs=1e-9)
    # Both grip points of the grip pose lie on the pipe's axis.
    c = d.geom_xpos[h]
    for g in (bench.grip_head, bench.grip_tail):
        p = np.asarray(g) + [0, 0, bench.params.wheel_radius]
        r = p - c
        assert np.linalg.norm(r - (r @ axis) * axis) < 1e-9
        assert abs(r @ axis) < bench.handle_half_length - 0.05
    # The robot: every pitch joint is a position servo; the raised ones start at the config's angles.
    model = loop.model
    pitch = cfg.spatial.pitch
    assert list(bench.raised_pitch) == [0, 1, 2, 11, 12, 13]
    assert np.allclose(bench.pitch_angles()[bench.raised_pitch], pitch, atol=1e-12)
    for i in bench.raised_pitch:
        j = bench.pitch_joints[i]
        assert m.jnt_range[j][1] >= max(abs(v) for v in pitch) + 0.1
    assert model.n_j == len(bench.joint_angles()) == 21
    # Forks on the two end links, colliding with the handle; the handle never touches a tyre sphere.
    for e, link in (("h", "link_0"), ("t", f"link_{2 * model.n - 1}")):
        for part in ("back", "floor", "lip", "arm"):
            g = mujoco.mj_name2id(m, G, f"fork_{e}_{part}")
            assert _name(m, B, m.geom_bodyid[g]) == link
            assert (m.geom_contype[g] & m.geom_conaffinity[h]) or (m.geom_contype[h] & m.geom_conaffinity[g])
    tyre = bench.tyre_geoms[0, 0]
    assert not ((m.geom_contype[tyre] & m.geom_conaffinity[h]) or (m.geom_contype[h] & m.geom_conaffinity[tyre]))


def test_placement_matches_the_spatial_model(loop, bench):
    head, q = _initial(loop)
    bench.reset(head, q, settle=0.0)
    model = loop.model
    assert np.allclose(bench.true_head(), head, atol=1e-9)
    tail = np.asarray(model.tail_pose(head, q))
    got = bench.true_tail()
    assert np.allclose(got[:3], tail[:3], atol=1e-9)
    assert np.allclose(sc.wrap_angles(got[3:] - tail[3:]), 0, atol=1e-9)
    axles = bench.data.site_xpos[bench.axle_sites] - [0, 0, bench.params.wheel_radius]
    assert np.allclose(axles, model.wheel_positions(head, q), atol=1e-9)
    assert np.allclose(bench.joint_angles(), q, atol=ENCODER_RESOLUTION)


def test_settled_robot_stands_and_lifted_middle_wheels_rise(loop, bench):
    head, q = _initial(loop)
    bench.reset(head, q, settle=0.4)
    # Standing on its middle wheels: the raised parts stay within a few mm / mrad of the model's pose.
    assert np.abs(bench.true_head()[:3] - head[:3]).max() < 3e-3
    assert np.abs(sc.wrap_angles(bench.true_head()[3:] - head[3:])).max() < 0.01
    h = bench.wheel_heights()
    assert h[[0, 1, 12, 13, 14]].min() > 0.05  # under the raised parts
    assert np.abs(h[2:12]).max() < 1e-3
    assert bench.support_margin() > 0.03
    # A mode of the handcart: middle wheels lift by about lift_height, the raised ends barely move.
    modes = np.asarray(loop.modes, dtype=bool)
    g = modes[10]
    assert not g.all()
    before = np.concatenate([bench.true_head(), bench.true_tail()])
    bench.command(np.zeros(21), g)
    bench.step(0.5)
    h = bench.wheel_heights()
    lifted = [i for i in range(2, 12) if not g[i]]
    assert h[lifted].min() > 0.6 * bench.params.lift_height
    assert np.abs(h[[i for i in range(2, 12) if g[i]]]).max() < 1e-3
    after = np.concatenate([bench.true_head(), bench.true_tail()])
    assert np.abs((after - before)[[0, 1, 2, 6, 7, 8]]).max() < 3e-3


def test_middle_lift_on_a_straight_middle_is_the_papers_pattern():
    n, l, a = 15, 0.0685, math.radians(2.0)
    H = 2 * l * math.sin(a)
    g = np.ones(n, dtype=bool)
    g[6] = False
    off = hc.middle_lift(n, l, np.zeros(n), g, 2, 11, H, track=0.026, limit=0.6)
    # +a, -2a, +a on pitch joints 5, 6, 7 (first order: 2 l sin a ~ 2 l a), nothing elsewhere.
    assert off[5] == pytest.approx(a, rel=0.02) and off[7] == pytest.approx(a, rel=0.02)
    assert off[6] == pytest.approx(-2 * a, rel=0.02)
    assert np.abs(np.delete(off, [5, 6, 7])).max() < 1e-3 * a
    # Next to the raised head: lifting wheel 3 puts +a on pitch joint 2 (the head keeps its pose).
    g = np.ones(n, dtype=bool)
    g[3] = False
    off = hc.middle_lift(n, l, np.zeros(n), g, 2, 11, H, track=0.026, limit=0.6)
    assert off[2] == pytest.approx(a, rel=0.02) and off[3] == pytest.approx(-2 * a, rel=0.02)
    # Next to the raised tail: lifting wheel 10 tilts the last middle link; pitch joint 11 cancels it.
    g = np.ones(n, dtype=bool)
    g[10] = False
    off = hc.middle_lift(n, l, np.zeros(n), g, 2, 11, H, track=0.026, limit=0.6)
    assert off[9] == pytest.approx(a, rel=0.02) and off[10] == pytest.approx(-2 * a, rel=0.02)
    assert off[11] == pytest.approx(a, rel=0.05)
    assert np.all(hc.middle_lift(n, l, np.zeros(n), np.ones(n, dtype=bool), 2, 11, H, 0.026, 0.6) == 0)


def test_bad_input_names_the_field(tmp_path, cfg, loop, bench):
    with pytest.raises(ValueError, match="object.mass"):
        hc.CartParams(mass=-1.0)
    with pytest.raises(ValueError, match="u must be finite"):
        bench.command(np.full(21, np.nan), np.ones(15, dtype=bool))
    with pytest.raises(ValueError, match="u has shape"):
        bench.command(np.zeros(15), np.ones(15, dtype=bool))
    with pytest.raises(ValueError, match="pitch_hinge_limit"):
        hc.HandcartBench(loop.model, cfg.spatial.pitch, bench.grip, hc.bench.RobotParams(n=15, pitch_hinge_limit=0.5))
    # [engine] and [object] are checked by the C++ schema, includes and all, the same way for every engine.
    bad = tmp_path / "bad.toml"
    bad.write_text(f'include = ["{MUJOCO_EXAMPLE}"]\n[engine]\nwheel_colour = 1.0\n')
    with pytest.raises(ValueError, match=r"unknown key \[engine\] wheel_colour"):
        sc.simulate(bad, tmp_path / "out", progress=False)
    bad.write_text(f'include = ["{MUJOCO_EXAMPLE}"]\n[object]\ntail_reach = -0.05\n')
    with pytest.raises(ValueError, match=r"\[object\] tail_reach = -0.05 is out of range"):
        sc.simulate(bad, tmp_path / "out", progress=False)
    with pytest.raises(ValueError, match="engine"):
        sc.simulate(EXAMPLE, tmp_path / "out", engine="bullet", progress=False)


@pytest.mark.slow
def test_short_handcart_run_pushes_the_cart_and_keeps_the_relative_pose(tmp_path):
    out = tmp_path / "run"
    s = sc.simulate(MUJOCO_EXAMPLE, out, progress=False, overrides={"control.duration": 12.0}).summary
    assert s["engine"] == "mujoco" and s["steps"] == 240
    assert json.loads((out / "summary.json").read_text()) == s
    # The cart moved forward with the target (7 s of the 55 s push: 64 mm) and stayed in the forks.
    assert s["cart_travel_target"] == pytest.approx(0.5 * (12.0 - 0.05 - 5.0) / 55, rel=1e-6)  # last row: 11.95 s
    assert s["cart_travel"] > 0.8 * s["cart_travel_target"]
    # Measured (12 s run, with the example's set-down of 0.1 s and K_p = 3 since 25 Dec): travel error 1.4 mm,
    # lateral 0.6 mm, relative pose change 3.8 mm from the physics and 11.9 mm from the mocap (1 mm, 2 mrad noise on
    # each end), position error 5.4 mm. With K_p = 4 these were 3.4, 1.5, 5.4, 12.4 and 10.2 mm (the first switches,
    # while the old mode's wheels are still down), and without the set-down 1.2, 1.0, 4.6, 11.3 and 5.2 mm.
    assert s["max_cart_travel_error"] < 0.005
    assert s["max_cart_lateral_deviation"] < 0.005
    assert s["held_fraction_after_grip"] == 1.0
    assert s["cart_travel_error"] <= s["max_cart_travel_error"]
    assert s["max_cart_tilt_after_grip"] < 0.01  # it rolls on its four wheels (measured 0.6 mrad)
    # The two control points kept their relative pose and tracked the target.
    assert s["max_relative_pose_deviation_true_after_grip"] < 0.01
    assert s["max_relative_pose_deviation_after_grip"] < 0.02
    assert s["max_position_error_after_grip"] < 0.012
    # On the physics' poses, as the robustness campaigns judge a run: measured 4.2 mm (10.1 mm with K_p = 4).
    assert s["max_true_position_error_after_settle"] < 0.012
    header = (out / "log.csv").read_text().splitlines()[0].split(",")
    assert header[-len(hc.extra_columns()):] == hc.extra_columns()
    assert {"x_obj", "y_obj", "slip", "x_k", "theta_k"} <= set(header)


def test_cli_runs_the_handcart_on_mujoco(tmp_path, capsys):
    from snakecpp.cli import main

    assert main(["simulate", str(EXAMPLE), "--engine", "mujoco", "--set", "control.duration=0.5", "--out",
                 str(tmp_path / "out"), "--quiet"]) == 0
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["engine"] == "mujoco" and s["steps"] == 10 and s["candidates"] == 62
    assert "candidates" in capsys.readouterr().out
    header = (tmp_path / "out" / "log.csv").read_text().splitlines()[0].split(",")
    assert header[-len(hc.extra_columns()):] == hc.extra_columns()


def test_set_down_first_keeps_both_modes_wheels_down_at_a_switch(cfg, loop):
    bench = hc.HandcartBench.from_config(cfg, loop)
    bench.set_down = 0.15  # [modes] set_down (was [engine] set_down_first)
    bench.reset(*_initial(loop), settle=0.3)
    modes = np.asarray(loop.modes, dtype=bool)
    a, b = modes[10], modes[21]
    up_a, up_b = [i for i in range(15) if not a[i]], [i for i in range(15) if not b[i]]
    only_b = [i for i in up_b if a[i]]  # grounded in a, lifted in b
    assert only_b
    bench.command(np.zeros(21), a)  # the first command of a run is a switch too: wait it out
    bench.step(0.6)
    assert bench.wheel_heights()[up_a].min() > 0.6 * bench.params.lift_height
    bench.command(np.zeros(21), b)
    bench.step(0.1)  # within the set-down: the wheels that b lifts are still down
    h = bench.wheel_heights()
    assert np.abs(h[only_b]).max() < 2e-3  # measured 0.95 mm (6.3-7.6 mm with set_down = 0)
    bench.step(0.5)  # after it: b's lifted wheels are up
    assert bench.wheel_heights()[up_b].min() > 0.6 * bench.params.lift_height


def test_cart_tilt_is_the_angle_of_its_up_axis_from_the_vertical(loop, bench):
    bench.reset(*_initial(loop), settle=0.3)
    assert bench.cart_tilt() < 2e-3  # on its four wheels (the settled cart: measured 0.6 mrad)
    # Tip the cart by 0.3 rad about its own travel axis, then by 0.12 rad about a slanted horizontal axis of its own:
    # the tilt is the angle of the rotation between the up axes, whatever the axis.
    q = bench.data.qpos[bench.cart_qpos + 3:bench.cart_qpos + 7].copy()
    for axis, angle in (((1.0, 0.0, 0.0), 0.3), ((0.6, 0.8, 0.0), 0.12)):
        tip = np.array([math.cos(angle / 2), *(math.sin(angle / 2) * np.asarray(axis))])
        out = np.zeros(4)
        mujoco.mju_mulQuat(out, q, tip)
        bench.data.qpos[bench.cart_qpos + 3:bench.cart_qpos + 7] = out
        mujoco.mj_kinematics(bench.model, bench.data)
        assert bench.cart_tilt() == pytest.approx(angle, abs=3e-3)
    bench.reset(*_initial(loop), settle=0.0)


def test_offscreen_frame_shows_the_scene(loop, bench, tmp_path):
    bench.reset(*_initial(loop), settle=0.0)
    img = bench.render(str(tmp_path / "frame.png"), 160, 120)
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert img.std() > 10  # not a blank image
    close = bench.render(None, 160, 120, distance=0.3, lookat=bench.grip_point("h"))
    assert np.abs(close.astype(int) - img.astype(int)).mean() > 5  # another view
    assert (tmp_path / "frame.png").stat().st_size > 1000
