"""`snakecpp simulate / plot / compare / candidates`: files, columns, summaries and errors."""
import json
import subprocess
import sys

import numpy as np
import pytest

import snakecpp as sc
from snakecpp.cli import main
from snakecpp.logs import read_log

from conftest import EXAMPLES, file_size_limit

REQUIRED = (["t", "x_h", "y_h", "theta_h", "x_k", "y_k", "theta_k", "xd_h", "yd_h", "thetad_h", "xd_k", "yd_k",
             "thetad_k"] + [f"e_{i}" for i in range(6)] + [f"phi_{i}" for i in range(9)] + [f"u_{i}" for i in range(9)]
            + ["mode", "grounded", "V_m", "V_u", "stopped", "slip"])


def short_config(tmp_path, extra=""):
    text = (EXAMPLES / "tracking_paper.toml").read_text().replace("t_end = 120.0", "t_end = 120.0\n")
    text = text.replace("horizon = 0.0", "horizon = 0.0\nduration = 6.0")
    p = tmp_path / "short.toml"
    p.write_text(text + extra)
    return p


def test_simulate_writes_the_log_and_summary(tmp_path, capsys):
    cfg = short_config(tmp_path)
    assert main(["simulate", str(cfg), "--out", str(tmp_path / "run"), "--quiet"]) == 0
    header = (tmp_path / "run" / "log.csv").read_text().splitlines()[0].split(",")
    assert header[: len(REQUIRED)] == REQUIRED
    log = read_log(tmp_path / "run")
    assert len(log) == 120                                   # 6 s / 0.05 s, one row per control step
    np.testing.assert_allclose(np.diff(log["t"]), 0.05, atol=1e-9)
    assert log["grounded"].shape == (120, 9)
    assert set(np.unique(log["grounded"].sum(axis=1))) <= {4, 5}
    # The log's target columns are the linear target of eq. (21).
    np.testing.assert_allclose(log["xd_h"][40], -0.4 * 2.0 / 120.0, atol=1e-6)
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    for key in ["candidates", "distinct_modes", "n_sigma_histogram", "error", "max_abs_phi", "steps_stopped",
                "wall_time"]:
        assert key in s
    assert s["candidates"] == 80 and s["steps"] == 120
    assert s["error"]["e_0"]["max"] < 1e-3                   # ideal kinematics track the start exactly
    printed = json.loads(capsys.readouterr().out)
    assert printed["candidates"] == 80


def test_plot_and_compare_write_pngs(tmp_path):
    cfg = short_config(tmp_path)
    main(["simulate", str(cfg), "--out", str(tmp_path / "a"), "--quiet"])
    assert main(["plot", str(tmp_path / "a")]) == 0
    for name in ["paths.png", "errors.png", "mode.png", "joints.png", "figure.png"]:
        png = tmp_path / "a" / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    assert main(["compare", str(tmp_path / "a"), str(tmp_path / "a"), "--out", str(tmp_path / "c.png")]) == 0
    assert (tmp_path / "c.png").stat().st_size > 5000


@pytest.mark.parametrize("extra, message", [
    ("\n[sim]\nsubsteps = 0\n", "[sim] substeps = 0 is out of range: need 1 <= substeps <= 100"),
    ("\n[sim]\nrk = 4\n", "unknown key [sim] rk"),
    ("\n[extra]\n", "unknown section [extra]"),
])
def test_bad_config_exits_2_and_names_the_key(tmp_path, capsys, extra, message):
    cfg = short_config(tmp_path, extra)
    assert main(["simulate", str(cfg), "--out", str(tmp_path / "run"), "--quiet"]) == 2
    assert message in capsys.readouterr().err


def test_missing_config_and_bad_arguments(tmp_path, capsys):
    assert main(["simulate", str(tmp_path / "nope.toml"), "--out", str(tmp_path)]) == 2
    assert "not found" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["simulate", "x.toml", "--out", "d", "--engine", "bullet"])
    assert main(["candidates", "--n", "9", "--n-g", "4", "--n-l", "4", "--n-c", "2"]) == 0
    assert capsys.readouterr().out.strip() == "80"


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_FSIZE and SIGXFSZ as on Linux")
def test_simulate_on_a_full_disk_exits_2_naming_the_log_and_keeps_its_whole_rows(tmp_path):
    """Issue 16: the run's writes failing part-way is an error naming the file and the reason (exit 2, no
    traceback), not a finished run, and log.csv ends with its last whole row."""
    cfg = short_config(tmp_path)
    run = tmp_path / "run"
    p = subprocess.run([sys.executable, "-m", "snakecpp", "simulate", str(cfg), "--out", str(run), "--quiet"],
                       capture_output=True, text=True, preexec_fn=file_size_limit(20_000), timeout=120)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    assert f"{run / 'log.csv'}" in p.stderr and "File too large" in p.stderr, p.stderr
    assert not (run / "summary.json").exists()
    text = (run / "log.csv").read_text()
    assert 0 < len(text) <= 20_000 and text.endswith("\n")
    rows = text.splitlines()
    assert len(rows) > 2 and {r.count(",") for r in rows} == {rows[0].count(",")}
    assert len(read_log(run)) == len(rows) - 1


def test_simulate_out_an_existing_file_exits_2(tmp_path, capsys):
    f = tmp_path / "taken"
    f.write_text("not a run folder")
    assert main(["simulate", str(short_config(tmp_path)), "--out", str(f), "--quiet"]) == 2
    assert "exists and is not a directory" in capsys.readouterr().err
    assert f.read_text() == "not a run folder"


def test_console_script_entry_point(tmp_path):
    out = subprocess.run([sys.executable, "-m", "snakecpp", "candidates"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "80"


def test_a_truncated_last_line_is_dropped(tmp_path):
    cfg = short_config(tmp_path)
    main(["simulate", str(cfg), "--out", str(tmp_path / "run"), "--quiet"])
    text = (tmp_path / "run" / "log.csv").read_text()
    (tmp_path / "run" / "log.csv").write_text(text[: len(text) - 40])  # as if the process died mid-row
    assert len(read_log(tmp_path / "run")) == 119
    # Killed before its first row: the header alone reads as a log of zero steps.
    (tmp_path / "run" / "log.csv").write_text(text.splitlines()[0] + "\n")
    log = read_log(tmp_path / "run")
    assert len(log) == 0 and log["grounded"].shape == (0, 0) and log.phi.shape == (0, 9)


def test_log_is_flushed_row_by_row_while_the_run_goes_on(tmp_path):
    """A Python engine behind the C++ runner reads log.csv from disk at every step: every earlier row is already
    there (a crash loses at most the row being written)."""
    cfg = sc.load_config(str(short_config(tmp_path)))
    loop = sc.ControlLoop(cfg)
    ideal = sc.KinematicEngine(loop, cfg)
    path = tmp_path / "log.csv"
    seen = []

    class Watching(sc.Engine):
        def measure(self):
            return ideal.measure()

        def apply(self, u, grounded, dt):
            seen.append(len(path.read_text().splitlines()) - 1)  # rows on disk before this step's row
            return ideal.apply(u, grounded, dt)

        def extra_columns(self):
            return ["x_obj"]

        def extras(self):
            return [1.5]

    assert sc.run_experiment(loop, Watching(9), str(path), 20) == 20
    assert seen == list(range(20))
    lines = path.read_text().splitlines()
    assert len(lines) == 21 and lines[0].endswith(",x_obj") and lines[-1].endswith(",1.5")


def test_a_python_engine_must_give_what_it_promises(tmp_path):
    cfg = sc.load_config(str(short_config(tmp_path)))
    loop = sc.ControlLoop(cfg)
    ideal = sc.KinematicEngine(loop, cfg)

    class Short(sc.Engine):
        def measure(self):
            return ideal.measure()

        def apply(self, u, grounded, dt):
            return ideal.apply(u, grounded, dt)

        def extra_columns(self):
            return ["a", "b"]

        def extras(self):
            return [1.0]

    with pytest.raises(RuntimeError, match=r"extras\(\) gave 1 values for 2 extra_columns"):
        sc.run_experiment(loop, Short(9), str(tmp_path / "log.csv"), 5)

    class Unfinished(sc.Engine):
        pass

    with pytest.raises(RuntimeError, match=r"Engine.measure\(\) is not implemented"):
        sc.run_experiment(sc.ControlLoop(cfg), Unfinished(9), str(tmp_path / "log2.csv"), 5)


def test_plot_understands_a_handcart_run(tmp_path, capsys):
    # A short kinematic handcart run (the 3D log has e_0..e_11 and no cart): `plot` draws the handcart panels.
    run_dir = tmp_path / "hc"
    assert main(["simulate", str(EXAMPLES / "handcart.toml"), "--set", "control.duration=6.0", "--out",
                 str(run_dir), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["plot", str(run_dir)]) == 0
    printed = capsys.readouterr().out.split()
    assert sorted(p.rsplit("/", 1)[-1] for p in printed) == ["handcart_errors.png", "handcart_joints.png",
                                                             "handcart_paths.png"]
    for p in printed:
        assert (tmp_path / "hc" / p.rsplit("/", 1)[-1]).stat().st_size > 10_000


def _commands(parser, path=()):
    """Every (command path, parser) of the CLI, sub-commands of sub-commands included."""
    import argparse

    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _commands(sub, (*path, name))


def test_every_argument_has_help_and_every_help_exits_0():
    import argparse

    from snakecpp.cli import build_parser

    missing, checked = [], 0
    for path, parser in _commands(build_parser()):
        if not parser.add_help:  # `bringup` and `record` pass every option to snake-bringup (its own --help)
            continue
        for action in parser._actions:
            if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            checked += 1
            if not action.help or action.help == argparse.SUPPRESS:
                missing.append(f"snakecpp {' '.join(path)} {'/'.join(action.option_strings) or action.dest}")
        r = subprocess.run([sys.executable, "-m", "snakecpp", *path, "--help"], capture_output=True, text=True,
                           timeout=120)
        assert r.returncode == 0 and "usage: snakecpp" in r.stdout, (path, r.stderr[-500:])
    assert checked > 40 and missing == []   # > 40: the walk reached the sub-commands of sub-commands


def test_version():
    r = subprocess.run([sys.executable, "-m", "snakecpp", "--version"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == f"snakecpp {sc.__version__}"
