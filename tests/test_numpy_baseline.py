"""The C++ core against the independent NumPy implementation of bench/numpy_baseline.py, and the benchmark's
quick mode (its ratios are printed; the suite checks only that it runs and that both sides agree)."""
import json
import sys

import numpy as np
import pytest

import snakecpp as sc

from conftest import EXAMPLES, ROOT

sys.path.insert(0, str(ROOT / "bench"))
import numpy_baseline as nb  # noqa: E402


@pytest.mark.parametrize("n, wheel", [(9, 8), (9, 6), (12, 11)])
def test_model_controller_and_simulator_agree(n, wheel):
    rng = np.random.default_rng(n + wheel)
    m, nm = sc.PlanarModel(n, 0.0685), nb.NumpyModel(n, 0.0685)
    c, nc = sc.TwoPointController(m, wheel), nb.NumpyController(nm, wheel)
    sim = sc.KinematicSimulator(m, 4)
    modes = sc.candidate_modes(n, wheel, 4, 4, 2)
    for trial in range(5):
        head, phi = rng.uniform(-1, 1, 3), rng.uniform(-1.2, 1.2, n)
        g = modes[rng.integers(len(modes))]
        np.testing.assert_allclose(m.wheel_poses(head, phi), nm.wheel_poses(head, phi), atol=1e-12)
        for a, b in zip(m.two_point_matrices(head, phi, g, wheel), nm.two_point_matrices(head, phi, g, wheel)):
            np.testing.assert_allclose(a, b, atol=1e-12)
        _, eta = c.subtask_cost(head, phi, g)
        np.testing.assert_allclose(eta, nc.eta(head, phi, g), rtol=1e-8, atol=1e-12)
        np.testing.assert_allclose(eta, nc.eta_fd(head, phi, g), rtol=1e-5, atol=1e-7)  # FD with h = 1e-6
        w_d = c.regulated(head, phi) + rng.uniform(-0.01, 0.01, 6)
        w_d_dot = rng.uniform(-0.01, 0.01, 6)
        r = c.input(head, phi, g, w_d, w_d_dot)
        u, stopped = r.u, r.stopped
        u_np, stopped_np = nc.input(head, phi, g, w_d, w_d_dot)
        assert stopped == stopped_np
        np.testing.assert_allclose(u, u_np, atol=1e-9)
        assert c.mode_cost(head, phi, g) == pytest.approx(nc.mode_cost(head, phi, g), rel=1e-9, abs=1e-14)
        h1, p1, _ = sim.step(head, phi, u, g, 0.05)
        h2, p2 = nb.sim_step(nm, head, phi, u, g, 0.05)
        np.testing.assert_allclose(h1, h2, atol=1e-12)
        np.testing.assert_allclose(p1, p2, atol=1e-14)


def test_predictive_selection_agrees_with_numpy():
    cfg = sc.load_config(str(EXAMPLES / "tracking_paper.toml"))
    loop = sc.ControlLoop(cfg)
    head, phi = loop.initial_state()
    modes = loop.modes[::8]  # a subset keeps NumPy fast
    m, nm = sc.PlanarModel(9, 0.0685), nb.NumpyModel(9, 0.0685)
    sel = sc.PredictiveModeSelector(m, 8, steps=6, dt=0.05)
    i_cpp, J_cpp = sel.select(2.0, head, phi, modes, loop.target, 9)
    i_np, J_np = nb.predictive_select(nb.NumpyController(nm, 8), nm, 2.0, head, phi, modes, loop.target.at, 6, 0.05)
    assert i_cpp == i_np
    assert J_cpp == pytest.approx(J_np, rel=1e-7)


def test_benchmark_quick_mode_runs(tmp_path, capsys):
    import bench_core

    assert bench_core.main(["--quick", "--out", str(tmp_path / "r.json")]) == 0
    out = capsys.readouterr().out
    assert "controller step" in out and "ratio" in out
    result = json.loads((tmp_path / "r.json").read_text())
    # The step is also timed along the recorded run (2400 calls of Section V), and NumPy gives the same u there.
    along = result["rows"][1]
    assert along["what"] == "controller step along the run (2400 calls)"
    assert along["cpp_s"] > 0 and along["numpy_s"] > 0
    assert result["cpp_vs_numpy_max_abs_u_difference_along_run"] < 1e-8
    # The loop's selecting steps: Section V's 120 s select every t_sigma = 2 s, so 60 of them, each timed.
    selecting = result["selecting_steps"]
    assert selecting["count"] == 60 and 0 < selecting["median_s"] <= selecting["max_s"]
    assert "selecting steps of the run (60)" in out


def test_spatial_selection_benchmark_runs(tmp_path, capsys):
    import bench_spatial

    assert bench_spatial.main(["--horizons", "0", "0.2", "--repeats", "1", "--out", str(tmp_path / "s.json")]) == 0
    assert "of t_sigma" in capsys.readouterr().out
    eq17, predictive = json.loads((tmp_path / "s.json").read_text())["rows"]
    assert (eq17["n"], eq17["horizon_steps"], predictive["horizon_steps"]) == (15, 0, 4)
    # Four predicted steps per candidate cost more than eq. (17) alone, and the plain step is the cheapest of all.
    assert predictive["selection_cpu_s"] > eq17["selection_cpu_s"] > eq17["plain_step_cpu_s"] > 0
    assert predictive["fraction_of_t_sigma"] == pytest.approx(predictive["selection_cpu_s"] / predictive["t_sigma"])
