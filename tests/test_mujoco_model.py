"""The MuJoCo bench (issue 5): model structure, lifting, and slip under consistent / inconsistent commands.

Every number asserted here is measured by docs/mujoco.md's commands; the bounds are explained where they are set.
"""
import math
import os

import numpy as np
import pytest

import snakecpp

try:  # snakecpp.mujoco sets MUJOCO_GL before it imports mujoco, so it must come first
    from snakecpp.mujoco import (
        ENCODER_RESOLUTION,
        MujocoRobot,
        ObjectParams,
        RobotParams,
        build_mjcf,
        pitch_targets,
    )
    from snakecpp.mujoco.cage import body_loop, inside
except ModuleNotFoundError as err:  # only a missing mujoco skips; a broken snakecpp.mujoco fails
    if err.name != "mujoco":
        raise
    pytest.skip("mujoco is not installed", allow_module_level=True)
import mujoco  # noqa: E402

PI = math.pi
L = 0.0685
#: Section VI-A's phi(0) (n = 9): a curved body, far from singular configuration I.
PHI_CAGING = np.array([0, PI / 9, PI / 9, PI / 6, PI / 9, PI / 6, PI / 6, PI / 6, 0])
HEAD0 = np.array([0.0, 0.0, PI])


def curved(n):
    """A generic curved shape for any n (a serpenoid snapshot)."""
    return 0.5 * np.sin(-np.arange(n) * 2 * PI / 5)


# ------------------------------------------------------------------------------------------------ structure
@pytest.mark.parametrize("n", [4, 9, 15])
def test_structure_joints_actuators(n):
    robot = MujocoRobot(RobotParams(n=n))
    m = robot.model
    types = [int(t) for t in m.jnt_type]
    hinge = int(mujoco.mjtJoint.mjJNT_HINGE)
    assert types.count(int(mujoco.mjtJoint.mjJNT_FREE)) == 1
    # n yaw + (n-1) pitch + 2n tyre axles, all hinges.
    assert types.count(hinge) == n + (n - 1) + 2 * n
    assert m.nbody == 1 + 2 * n + 2 * n  # world, 2n links, 2n tyres
    for i in range(n):
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"yaw_{i}")
        np.testing.assert_allclose(m.jnt_axis[j], [0, 0, 1])
        # Yaw joint i sits on link 2i+1, whose parent is link 2i.
        b = m.jnt_bodyid[j]
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) == f"link_{2 * i + 1}"
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.body_parentid[b]) == f"link_{2 * i}"
    for i in range(n - 1):
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"pitch_{i}")
        np.testing.assert_allclose(m.jnt_axis[j], [0, 1, 0])
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.jnt_bodyid[j]) == f"link_{2 * i + 2}"
    # The first joint behind the head link is yaw.
    first = [j for j in range(m.njnt) if m.jnt_bodyid[j] == 2]
    assert [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in first] == ["yaw_0"]
    # Actuators: intvelocity + feed-forward on every yaw joint, a position servo on every pitch joint.
    assert m.nu == 3 * n - 1
    assert m.na == n  # the intvelocity activations (integrated commands)
    yaw_dyn = m.actuator_dyntype[:n]
    assert all(int(t) == int(mujoco.mjtDyn.mjDYN_INTEGRATOR) for t in yaw_dyn)
    assert all(int(t) == int(mujoco.mjtDyn.mjDYN_NONE) for t in m.actuator_dyntype[n:])
    trn = m.actuator_trnid[:, 0]
    np.testing.assert_array_equal(trn[:n], robot.yaw_joints)
    np.testing.assert_array_equal(trn[n:2 * n], robot.yaw_joints)
    np.testing.assert_array_equal(trn[2 * n:], robot.pitch_joints)
    # Servo limits: no-load speed on the velocity command, stall torque on every servo joint.
    w0 = 31 * 2 * PI / 60
    np.testing.assert_allclose(m.actuator_ctrlrange[:2 * n], np.tile([-w0, w0], (2 * n, 1)))
    np.testing.assert_allclose(m.jnt_actfrcrange[robot.servo_joints], np.tile([-3.3, 3.3], (2 * n - 1, 1)))
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC


@pytest.mark.parametrize("n", [4, 9, 15])
def test_geometry_matches_planar_model(n):
    """Head tip, axle centres and unit headings agree with snakecpp.PlanarModel (before and after settling)."""
    phi = curved(n)
    head = np.array([0.3, -0.2, 2.0])
    robot = MujocoRobot(RobotParams(n=n))
    planar = snakecpp.PlanarModel(n, L).wheel_poses(head, phi)
    for settle, tol in ((0.0, 1e-9), (0.3, 1e-3)):
        robot.reset(head, phi, settle=settle)
        np.testing.assert_allclose(robot.true_head()[:2], head[:2], atol=tol)
        assert abs(math.remainder(robot.true_head()[2] - head[2], 2 * PI)) < 10 * tol
        w = robot.wheel_poses()
        np.testing.assert_allclose(w[:, :2], planar[:, :2], atol=tol)
        dth = np.remainder(w[:, 2] - planar[:, 2] + PI, 2 * PI) - PI
        np.testing.assert_allclose(dth, 0, atol=10 * tol)
        np.testing.assert_allclose(robot.yaw_angles(), phi, atol=ENCODER_RESOLUTION / 2 + 1e-4)


@pytest.mark.parametrize("n", [4, 9, 15])
def test_one_contact_per_tyre_when_grounded(n):
    robot = MujocoRobot(RobotParams(n=n))
    robot.reset(HEAD0, np.zeros(n), settle=0.3)
    c = robot.tyre_contacts()
    # Straight body on a flat floor: every tyre of every pair touches, each exactly once (spheres, not rims).
    np.testing.assert_array_equal(c, np.ones((n, 2), dtype=int))
    assert np.all(np.abs(robot.wheel_heights()) < 0.5e-3)  # resting on the floor, < 0.5 mm soft-contact sink
    # Curved body: a pair may rest on one tyre (the chain is over-constrained), never on more than one point per tyre.
    robot.reset(HEAD0, curved(n), settle=0.3)
    c = robot.tyre_contacts()
    assert c.max() == 1 and np.all(c.sum(axis=1) >= 1)


def test_mjcf_is_generated_from_parameters():
    a = build_mjcf(RobotParams(n=5, link_length=0.05, friction=0.5, link_mass=0.2))
    m = mujoco.MjModel.from_xml_string(a)
    tyre = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "tyre_0_l")
    assert m.geom_friction[tyre][0] == pytest.approx(0.5)
    link = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "link_3")
    assert m.body_mass[link] == pytest.approx(0.2)
    # The tail wheel is the rear end of link 2n: 2n l behind the head tip when straight.
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    tip = d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "head_tip")]
    tail = d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "axle_4")]
    assert np.linalg.norm(tip - tail) == pytest.approx(10 * 0.05)


@pytest.mark.parametrize(
    "field,value", [("n", 3), ("n", 40), ("link_length", -0.1), ("friction", float("nan")), ("lift_angle", 0.3)]
)
def test_bad_parameters_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        RobotParams(**{field: value})


def test_bad_commands_are_rejected():
    robot = MujocoRobot(RobotParams(n=4))
    with pytest.raises(ValueError, match="finite"):
        robot.set_yaw_velocity([0, float("nan"), 0, 0])
    with pytest.raises(ValueError, match="shape"):
        robot.set_yaw_velocity([0, 0, 0])
    with pytest.raises(ValueError, match="at least one"):
        robot.set_grounded([False] * 4)
    robot.set_yaw_velocity([10, -10, 0, 0])  # clipped to the no-load speed, never passed on as is
    assert np.all(np.abs(robot.data.ctrl[:4]) <= robot.params.no_load_speed + 1e-12)


# ---------------------------------------------------------------------------------------------------- lifting
def test_lift_pattern_on_a_straight_body_is_plus_a_minus_2a_plus_a():
    n, a = 9, math.radians(2)
    g = np.ones(n, dtype=bool)
    g[4] = False
    pitch, z0 = pitch_targets(n, L, np.zeros(n), g, 2 * L * math.sin(a))
    expected = np.zeros(n - 1)
    expected[3:6] = [a, -2 * a, a]
    np.testing.assert_allclose(pitch, expected, atol=1e-3 * a)
    assert z0 == 0.0


@pytest.mark.parametrize("n", [4, 9, 15])
@pytest.mark.parametrize("shape", ["straight", "curved"])
def test_lifting_lifts_only_the_lifted_wheels(n, shape):
    """Lifted pairs clear the floor by a few mm (target 2 l sin 2 deg = 4.78 mm); grounded pairs stay on it."""
    phi = np.zeros(n) if shape == "straight" else curved(n)
    robot = MujocoRobot(RobotParams(n=n))
    cases = [[0], [n // 2], [n - 1], [1, 2], [n - 2, n - 1]]
    if n == 4:
        cases.pop()  # wheels 0, 1 alone cannot carry the rear half: the body tips over axle 1 (statics, not a bug)
    for lifted in cases:
        g = np.ones(n, dtype=bool)
        g[lifted] = False
        robot.reset(HEAD0, phi, settle=0.05)
        robot.set_grounded(g)
        robot.step(0.6)  # the mode switch itself, servos moving the pitch joints
        h = robot.wheel_heights()
        contacts = robot.wheel_contacts()
        # Measured 4.7-4.8 mm, except 3.2 mm for n = 4 curved with wheel 0 up: three pairs carry a short curved
        # body whose weight then tips it slightly about its support line.
        assert np.all(h[~g] > 3.0e-3), (lifted, h)
        assert not contacts[~g].any()
        # Measured: grounded pairs within 0.15 mm of the floor. On a curved body the stiff chain is over-constrained
        # (2 n_sigma tyres, n + 2 shape and placement unknowns) and a pair may hover by that much, so most but not
        # all touch; 0.3 mm is well below the 4.7 mm of a lifted pair.
        assert np.all(h[g] < 0.3e-3), (lifted, h)
        assert contacts[g].sum() >= g.sum() // 2, (lifted, contacts)


# --------------------------------------------------------------------------------------------------------- slip
def _run(robot, command, T=3.0, dt=0.05):
    """Runs `command(robot, head, phi) -> u` every dt; returns per-step slip, kinematic residual, head path."""
    n = robot.n
    planar = snakecpp.PlanarModel(n, L)
    slips, residual = [], []
    start = robot.true_head()
    for _ in range(int(round(T / dt))):
        head, phi = robot.mocap_head(), robot.yaw_angles()
        u = command(robot, head, phi)
        # How far u is from any rigid-body-consistent motion: min over p_h_dot of |A p_h_dot - B u| (per wheel).
        A, B = planar.head_constraints(robot.true_head(), robot.true_yaw_angles())
        b = B @ u
        x = np.linalg.lstsq(A, b, rcond=None)[0]
        residual.append(np.sqrt(np.mean((A @ x - b) ** 2)))
        robot.set_yaw_velocity(u)
        robot.step(dt)
        slips.append(robot.step_slip())
        robot.contact_slips.append(robot.step_contact_slip())
    return np.array(slips), np.array(residual), start, robot.true_head()


V_HEAD = 0.03  # m/s along the heading
W_HEAD = 0.05  # rad/s


def consistent(robot, head, phi):
    """u = B^-1 A p_h_dot (eq. 2 with every wheel grounded), from the measured head and joint angles."""
    A, B = snakecpp.PlanarModel(robot.n, L).head_constraints(head, phi)
    th = head[2]
    return np.linalg.solve(B, A @ np.array([V_HEAD * math.cos(th), V_HEAD * math.sin(th), W_HEAD]))


def serpenoid(robot, head, phi, alpha=0.3, omega=1.0, beta=2 * PI / 5):
    """Open-loop serpenoid joint speeds, blind to the body's actual shape."""
    return alpha * omega * np.cos(omega * robot.time - np.arange(robot.n) * beta)


@pytest.fixture(scope="module")
def slip_runs():
    out = {}
    for name, cmd in (("consistent", consistent), ("serpenoid", serpenoid)):
        robot = MujocoRobot(RobotParams(n=9), seed=3)
        robot.reset(HEAD0, PHI_CAGING)
        robot.contact_slips = []
        out[name] = _run(robot, cmd)
        out[name + "_contact"] = np.array(robot.contact_slips)
    return out


def test_consistent_command_moves_the_robot_without_slip(slip_runs):
    slips, residual, start, end = slip_runs["consistent"]
    # The command is consistent to the controller's knowledge (mocap noise, encoder counts, 50 ms hold).
    assert np.sqrt(np.mean(residual ** 2)) < 0.1e-3
    # Measured (docs/mujoco.md): mean |slip| 0.05 mm/s, i.e. 0.15 % of the head speed, from MuJoCo's soft
    # friction cone, servo lag and the 50 ms zero-order hold of u. Bound: 1 % of the head speed (0.3 mm/s),
    # 6x the measurement and 40x below the inconsistent command's slip.
    assert np.nanmean(slips) < 0.01 * V_HEAD
    assert np.nanpercentile(slips, 95) < 0.03 * V_HEAD
    # ...and the head goes where the kinematics says: 3 s at 30 mm/s turning at 0.05 rad/s. Measured 0.970 of
    # the chord: the yaw servos lag by about 0.09 s against the tyres' rolling resistance (0.988 without it).
    T = 3.0
    travelled = np.hypot(*(end - start)[:2])
    chord = 2 * V_HEAD / W_HEAD * math.sin(W_HEAD * T / 2)
    assert travelled == pytest.approx(chord, rel=0.05)
    assert math.remainder(end[2] - start[2], 2 * PI) == pytest.approx(W_HEAD * T, abs=0.01)


def test_inconsistent_serpenoid_slips_much_more(slip_runs):
    s_ok = np.nanmean(slip_runs["consistent"][0])
    slips, residual, _, _ = slip_runs["serpenoid"]
    # Measured: 11.7 mm/s mean; the kinematic residual of eq. (2) is 14.5 mm/s rms.
    assert np.nanmean(slips) > 20 * s_ok
    assert np.nanmean(slips) > 10 * 0.01 * V_HEAD
    # The physics slips as much as the kinematics says it must (rms slip / rms residual measured 1.05).
    ratio = np.sqrt(np.nanmean(slips ** 2)) / np.sqrt(np.mean(residual ** 2))
    assert 0.5 < ratio < 2.0
    # Sliding at the tyre contact: the serpenoid's is of the same size as its axle-centre slip (it really slides),
    # the consistent command's stays far below.
    c_ok, c_bad = np.nanmean(slip_runs["consistent_contact"]), np.nanmean(slip_runs["serpenoid_contact"])
    assert 0.5 < c_bad / np.nanmean(slips) < 1.5
    assert c_bad > 20 * c_ok


def test_mode_switch_rocks_the_body_more_than_it_slides():
    # A mode switch at rest (u = 0) in the caging shape: the pitch servos re-pose the body, which rocks on its
    # tyres. Eq. (1) at the axle centres (25 mm above the floor) reads that as side-slip; the tyre material at the
    # contact moves much less, and the grounded tyres end up where they were. Measured over 0.2 s: mean over the
    # grounded pairs 0.4-14 mm/s at the axles, 0-1.2 mm/s at the contacts (peaks 21 vs 5 mm/s), < 0.4 mm shift.
    robot = MujocoRobot(RobotParams(n=9), seed=1)
    g0 = np.array([1, 0, 1, 1, 0, 1, 0, 1, 1], bool)
    g1 = np.array([1, 1, 0, 1, 1, 0, 1, 0, 1], bool)
    robot.reset(HEAD0, PHI_CAGING, grounded=g0, settle=0.5)
    robot.set_yaw_velocity(np.zeros(9))
    xy0 = robot.data.geom_xpos[robot.tyre_geoms][:, :, :2].copy()
    robot.set_grounded(g1)
    axle, contact = [], []
    for _ in range(8):
        robot.step(0.025)
        axle.append(np.nanmean(np.where(g1, robot.step_slip(), np.nan)))
        contact.append(np.nanmean(np.where(g1, robot.step_contact_slip(), np.nan)))
    assert sum(axle) > 4 * sum(contact)
    assert max(axle) > 5e-3  # the rocking is real and visible in eq. (1)
    th = robot.wheel_poses()[:, 2]
    d = robot.data.geom_xpos[robot.tyre_geoms][:, :, :2] - xy0
    lateral = np.abs(d[:, :, 0] * np.sin(th)[:, None] - d[:, :, 1] * np.cos(th)[:, None])
    assert lateral[g1].max() < 1e-3
    h = robot.wheel_heights()
    assert h[~g1].min() > 3e-3 and h[g1].max() < 0.5e-3  # and the switch happened


# ------------------------------------------------------------------------------------------------------ sensors
def test_mocap_is_120hz_noisy_and_seedable():
    def samples(seed):
        robot = MujocoRobot(RobotParams(n=4), seed=seed)
        robot.reset(HEAD0, np.zeros(4), settle=0.0)
        out = []
        for _ in range(240):
            robot.step(0.001)
            out.append(robot.mocap_head())
        return np.array(out), robot.true_head()

    a, truth = samples(7)
    b, _ = samples(7)
    c, _ = samples(8)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    # 240 ms at 1 ms reads: a new sample every 1/120 s, held between (29 distinct values incl. t = 0).
    distinct = len({tuple(r) for r in a})
    assert distinct in (29, 30)
    err = np.unique(a, axis=0)[:, :2] - truth[:2]
    assert 0.5e-3 < err.std() < 1.6e-3


def test_object_and_rendering(tmp_path):
    obj = ObjectParams(radius=0.05, mass=0.3, x=-0.3, y=0.1)
    robot = MujocoRobot(RobotParams(n=9), obj=obj)
    robot.reset(HEAD0, PHI_CAGING, settle=0.2)
    pose = robot.object_pose()
    np.testing.assert_allclose(pose[:2], [-0.3, 0.1], atol=1e-3)
    assert os.environ.get("MUJOCO_GL") in ("egl", "osmesa", "glfw")
    path = tmp_path / "frame.png"
    img = robot.render(str(path), width=160, height=120)
    assert path.stat().st_size > 1000 and img.shape == (120, 160, 3)
    # Not a blank frame: the floor checker and the robot's colours give real contrast.
    assert img.std() > 10


# ------------------------------------------------------------------------------------------- the engine's config
EXAMPLES = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "examples")


@pytest.mark.parametrize(
    "extra,message",
    [
        ("[engine]\nbogus = 1\n", r"unknown key \[engine\] bogus; allowed keys: "),
        ("[engine]\ntimestep = \"fast\"\n", r"\[engine\] timestep must be a number"),
        ("[object]\nradius = -0.05\n", r"\[object\] radius = -0.05 is out of range"),
        ("[object]\nradius = 0.5\n", r"\[object\] radius = 0.5 does not fit inside the initial body: need <= "),
        ("[object]\nx = 0.1\n", r"\[object\] x and y go together"),
        ("[object]\nplace = \"body\"\ngap = 0.2\n", r"\[object\] gap = 0.2 is out of range: need 0 <= gap <= 0.05"),
        ("[object]\nplace = \"body\"\ngap = -0.001\n", r"\[object\] gap = -0.001 is out of range: need 0 <= gap"),
        ("[object]\nplace = \"wall\"\n", r'\[object\] place = "wall" is not allowed: need one of "world", "body"'),
        ("[object]\ngap = 0.01\n", r'\[object\] gap applies to place = "body" only \(place = "world"\)'),
        ("[engine]\nlift_hold = 2.0\n", r"\[engine\] lift_hold = 2 is out of range: need 0 <= lift_hold <= 1"),
        ("[engine]\nsupport_margin = 0.01\n", r"\[engine\] support_margin is no longer read here: use \[modes\] "
                                              r"min_support_margin"),
        ("[mocap]\nnoise = 0.001\n", r"use \[mocap\] noise_position"),
    ],
)
def test_mujoco_config_errors_name_the_key(tmp_path, extra, message):
    config = tmp_path / "bad.toml"
    # On tracking_paper.toml: caging.toml places its object (x, y), which the two [object] cases must not have.
    config.write_text(f'include = ["{os.path.join(EXAMPLES, "tracking_paper.toml")}"]\n{extra}')
    with pytest.raises(ValueError, match=message):
        snakecpp.simulate(config, tmp_path / "out", engine="mujoco", progress=False)
    assert not (tmp_path / "out" / "log.csv").exists()  # refused before anything ran


def test_the_object_starts_inside_the_body():
    from snakecpp.mujoco.cage import body_loop, default_object_position, inside

    planar = snakecpp.PlanarModel(9, L)
    p = default_object_position(planar, HEAD0, PHI_CAGING, 0.05, 0.02)
    assert inside(body_loop(planar, HEAD0, PHI_CAGING), p)
    np.testing.assert_allclose(p, [0.267, 0.304], atol=0.01)


def _scene_clearance(robot) -> float:
    """Smallest distance between the object's geom and any link or tyre geom, from MuJoCo's own collision geometry."""
    m, d = robot.model, robot.data
    obj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "object")
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(m.ngeom)]
    parts = [g for g, nm in enumerate(names) if nm and (nm.startswith("link_") or nm.startswith("tyre_vis_"))]
    assert len(parts) == 2 * robot.n + 2 * robot.n
    return min(mujoco.mj_geomDistance(m, d, obj, g, 0.5, None) for g in parts)


def _engine(tmp_path, config, overrides):
    from snakecpp.experiment import load_config, make_loop
    from snakecpp.mujoco import MujocoPlanarEngine

    cfg = load_config(config, overrides)
    return MujocoPlanarEngine(cfg, make_loop(cfg), tmp_path)


def test_place_body_sets_the_object_down_at_its_gap_whatever_the_initial_angles(tmp_path):
    # [object] place = "body": over draws of the campaigns' initial-angle noise (0.02 rad a joint) the object of
    # caging.toml starts at the configured gap from the nearest tyre or link, measured in the MuJoCo scene at t = 0
    # (after the settle), while at its world coordinates the gap follows the noise.
    caging = os.path.join(EXAMPLES, "caging.toml")
    nominal = np.asarray(snakecpp.load_config(caging).initial_phi)
    configs = {}
    for place, extra in (("world", ""), ("body", 'place = "body"\ngap = 0.004\n')):
        configs[place] = tmp_path / f"{place}.toml"  # caging.toml with its [object] replaced by this one
        configs[place].write_text(f'include = ["{caging}"]\nreplace = ["object"]\n\n[object]\nradius = 0.05\n'
                                  f"mass = 0.2\nx = 0.41\ny = 0.333\n{extra}")
    world, body = [], []
    for seed in range(6):
        phi = {"initial.phi": (nominal + np.random.default_rng(seed).normal(0.0, 0.02, nominal.size)).tolist()}
        world.append(_scene_clearance(_engine(tmp_path, configs["world"], phi).robot))
        e = _engine(tmp_path, configs["body"], phi)
        body.append(_scene_clearance(e.robot))
        assert inside(body_loop(e.planar, e.robot.true_head(), e.robot.true_yaw_angles()), e.robot.object_pose()[:2])
    np.testing.assert_allclose(body, 0.004, atol=3e-4)
    # At x, y the gap follows the noise (these draws: -0.1 to 6.3 mm after the settle, which pushes an object that
    # overlaps a tyre out of it): the spread is ten times the tolerance above.
    assert np.ptp(world) > 0.003


def test_place_body_for_another_shape_and_the_default_spot(tmp_path):
    # Without x, y the object starts from the default spot (the middle of the initial body) and is set down against
    # the nearest part of it: on Section V's body (tracking.toml) and with no gap, touching.
    config = os.path.join(EXAMPLES, "tracking.toml")
    for gap in (0.0, 0.02):
        e = _engine(tmp_path, config, {"object.radius": 0.03, "object.place": "body", "object.gap": gap})
        assert _scene_clearance(e.robot) == pytest.approx(gap, abs=3e-4)


def test_lift_hold_and_support_condition_columns(tmp_path):
    # 4.5 s of caging.toml on MuJoCo: three selections (0, 2, 4 s); after every mode switch the lift hold sends
    # u = 0 to the servos for 0.1 s = two control steps, and the log's `held` says so; the support condition (a C++
    # mode filter now) logs how many candidates passed it.
    from snakecpp.logs import read_log

    s = snakecpp.simulate(os.path.join(EXAMPLES, "caging.toml"), tmp_path, engine="mujoco", progress=False,
                          overrides={"control.duration": 4.5, "modes.min_support_margin": 0.01,
                                     "modes.support_margin_predict": False,
                                     "modes.n_g": 4, "modes.n_l": 4,  # the paper's 80 candidates
                                     "engine.lift_hold": 0.1}).summary
    log = read_log(tmp_path)
    assert len(log) == 90 == s["steps"] and {"candidates_ok", "held", "caged"} <= set(log.columns)
    modes = log["mode"].astype(int)
    switch = np.flatnonzero(np.diff(modes) != 0) + 1
    assert len(switch) >= 1
    expect = np.zeros(len(log), dtype=bool)
    for k in switch:
        expect[k:k + 2] = True
    np.testing.assert_array_equal(log["held"] > 0, expect)
    assert log["candidates_ok"][0] == 66  # 80 - the 14 with margin < 10 mm in the initial shape
    assert np.all(log["support_margin"][log["selected"] > 0] >= 0.01)  # the filter saw the same encoder angles


def _switch_at_rest(pitch_rate, T=0.4, dt=0.025):
    """Integrated mean contact sliding [m] of the grounded pairs over one mode switch at rest, and the heights."""
    robot = MujocoRobot(RobotParams(n=9), seed=1)
    g0 = np.array([1, 0, 1, 1, 0, 1, 0, 1, 1], bool)
    g1 = np.array([1, 1, 0, 1, 1, 0, 1, 0, 1], bool)
    robot.reset(HEAD0, PHI_CAGING, grounded=g0, settle=0.5)
    robot.pitch_rate = pitch_rate
    robot.set_yaw_velocity(np.zeros(9))
    robot.set_grounded(g1)
    slid = 0.0
    for _ in range(int(round(T / dt))):
        robot.step(dt)
        slid += dt * np.nanmean(np.where(g1, robot.step_contact_slip(), np.nan))
    return slid, robot.wheel_heights(), g1


def test_pitch_profile_makes_a_mode_switch_gentler():
    # Measured (docs/mujoco.md): a step of the pitch set-points slides the grounded tyres 0.076 mm (mean over the
    # pairs) during a switch at rest; a 0.5 rad/s profile (the lift changes the pitch angles by up to ~0.1 rad, so
    # about 0.2 s) 0.010 mm, and the switch is still complete after 0.4 s.
    step, _, _ = _switch_at_rest(0.0)
    slow, h, g = _switch_at_rest(0.5)
    assert step > 3 * slow
    assert h[~g].min() > 3e-3 and h[g].max() < 0.5e-3


@pytest.mark.parametrize("set_down", [0.1, 0.0])
def test_set_down_keeps_both_modes_wheels_down_at_a_switch_on_the_planar_engine(tmp_path, set_down):
    # [modes] set_down on the planar engine, as snake-controller and the handcart bench (control/set_down.hpp): at a
    # switch from a to b the wheels that b lifts and a grounded stay down for set_down (two steps of 0.05 s), then
    # b's lifted wheels rise. With set_down = 0 they rise at once (the old behaviour, and the check that this
    # test can see the difference).
    from snakecpp.mujoco import MujocoPlanarEngine

    cfg = snakecpp.load_config(os.path.join(EXAMPLES, "caging.toml"), {"modes.set_down": set_down})
    loop = snakecpp._core.ControlLoop(cfg)
    eng = MujocoPlanarEngine(cfg, loop, tmp_path)
    modes = np.asarray(loop.modes, dtype=bool)
    a = modes[0]
    b = next(m for m in modes if np.any(a & ~m) and np.any(~a & ~m))  # lifts a wheel a grounds, and one a lifts
    only_b = a & ~b
    u, lift = np.zeros(cfg.n), eng.params.lift_height

    def step(mode):
        eng.measure()
        eng.apply(u, mode, cfg.dt)

    for _ in range(12):  # 0.6 s of a: its wheels are up
        step(a)
    assert eng.robot.wheel_heights()[~a].min() > 0.6 * lift
    step(b)  # the switch, at step 12
    h = eng.robot.wheel_heights()
    if set_down > 0:
        assert np.abs(h[only_b]).max() < 2e-3  # still down: measured 1.3 mm as the body settles (6.5 mm without)
        step(b)
        assert np.abs(eng.robot.wheel_heights()[only_b]).max() < 1e-3  # measured 0.2 mm (4.8 mm without)
        np.testing.assert_array_equal(eng.robot.grounded, a | b)
    else:
        assert h[only_b].min() > 0.6 * lift  # up within the step
    for _ in range(10):
        step(b)
    np.testing.assert_array_equal(eng.robot.grounded, b)
    assert eng.robot.wheel_heights()[~b].min() > 0.6 * lift
