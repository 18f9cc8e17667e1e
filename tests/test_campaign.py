"""snakecpp campaign / tune with real kinematic runs (shortened): spec checks, ids and draws, runs.jsonl, failed
runs, SIGKILL and --resume, rerun, report, compare, tuning. The Ray half is in test_campaign_ray.py."""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import snakecpp
from snakecpp.campaign import SpecError, parse_spec
from snakecpp.campaign import stats, store
from snakecpp.campaign.plan import draw_perturbations, materialize, plan
from snakecpp.campaign.spec import PERTURBATIONS

from conftest import EXAMPLES

TRACKING = str(EXAMPLES / "tracking.toml")

# --- helpers (test_campaign_ray.py uses them too) ------------------------------------------------------------------

#: The folder that holds the snakecpp package in use (the worktree's python/ or site-packages): subprocesses and
#: Ray workers get it first on PYTHONPATH, so that they run the same package as the test.
PACKAGE_ROOT = str(Path(snakecpp.__file__).resolve().parents[1])


def env(**extra: str) -> dict[str, str]:
    e = dict(os.environ)
    e["PYTHONPATH"] = os.pathsep.join([PACKAGE_ROOT] + ([e["PYTHONPATH"]] if e.get("PYTHONPATH") else []))
    e.update(extra)
    return e


def write_spec(path: Path, configs: list[str] | None = None, seeds: int | list[int] = 3, duration: float = 8.0,
               body: str = "") -> Path:
    configs = configs or [str(EXAMPLES / "tracking.toml")]
    path.write_text(f"[campaign]\nconfigs = {json.dumps(configs)}\nseeds = {json.dumps(seeds)}\n"
                    f"duration = {duration}\n{body}")
    return path


def cli(*args: str, timeout: float = 300, **env_extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snakecpp", *args], capture_output=True, text=True,
                          timeout=timeout, env=env(**env_extra))


def records(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines() if line.strip()]


def stable(metrics: dict) -> dict:
    """A summary without what differs between two runs of the same task (timing, the temporary config path)."""
    return {k: v for k, v in metrics.items() if k not in ("wall_time", "config")}


def sigkill_after_records(proc: subprocess.Popen, runs: Path, n: int, timeout: float = 120) -> None:
    """SIGKILLs the campaign driver as soon as `runs` holds `n` records (or when it exits or times out)."""
    deadline = time.time() + timeout
    while time.time() < deadline and proc.poll() is None:
        if runs.is_file() and runs.read_bytes().count(b"\n") >= n:
            break
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()


def spec_text(body: str, configs: str = f'["{TRACKING}"]') -> str:
    return f"[campaign]\nconfigs = {configs}\n{body}"


# --- the spec ------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("body, named", [
    ("[perturb]\nmocap_nosie = 0.001\n", "mocap_nosie"),
    ("seed = 3\n", "[campaign] seed"),
    ("[critera]\nmax_abs_phi = {max = 1.0}\n", "[critera]"),
    ("[criteria]\nmax_abs_phi = {below = 1.0}\n", "max_abs_phi"),
])
def test_an_unknown_key_is_refused_by_name(body, named, tmp_path):
    with pytest.raises(SpecError) as e:
        parse_spec(spec_text(body), tmp_path)
    assert named in str(e.value)
    assert "allowed" in str(e.value) or "need" in str(e.value)


@pytest.mark.parametrize("body, named, allowed", [
    ("[perturb]\ninitial_phi_noise = [0.0, 2.0]\n", "initial_phi_noise", "[0, 1.5708] rad"),
    ("[perturb]\nmocap_latency = \"1 ms\"\n", "mocap_latency", "0 <= latency <= 1 s ([mocap] latency)"),
    ("[perturb]\nlink_length_error = [0.001, -0.001]\n", "link_length_error", "low <= high"),
    ("seeds = 0\n", "seeds", "1..100000"),
    ("seeds = [1, 1]\n", "seeds", "twice"),
    ("[grid]\n", "[grid] is empty", "at least one"),
    ("[grid]\n\"control.Kp\" = []\n", "control.Kp", "non-empty list"),
    ("[grid]\nKp = [1.0]\n", "Kp", "table.key"),
    ("[grid]\n\"mocap.seed\" = [1]\n", "mocap.seed", "the run's seed"),
    ("engine = \"bullet\"\n", "engine", "kinematic, mujoco"),
])
def test_a_bad_value_is_refused_with_its_allowed_range(body, named, allowed, tmp_path):
    with pytest.raises(SpecError) as e:
        parse_spec(spec_text(body), tmp_path)
    assert named in str(e.value) and allowed in str(e.value)


def test_configs_are_required_and_must_exist(tmp_path):
    with pytest.raises(SpecError, match="configs is required"):
        parse_spec("[campaign]\nseeds = 2\n", tmp_path)
    with pytest.raises(SpecError, match="nope.toml not found"):
        parse_spec(spec_text("", '["nope.toml"]'), tmp_path)


@pytest.mark.parametrize("body, named, allowed", [
    # The config key's own range (the core's schema), at either end of a drawn range.
    ("[perturb]\nfriction_scale = [0.0, 1.2]\n", "[engine] friction_scale = 0", "0.1 <= friction_scale <= 10"),
    ("[perturb]\nmocap_noise = [0.0, 2.0]\n", "[mocap] noise_position = 2", "0 <= noise_position <= 1"),
    # What the engine that runs the config refuses: the kinematic engine has no friction, and a latency above dt.
    ("[perturb]\nfriction_scale = [0.9, 1.1]\n", "friction_scale", "MuJoCo only"),
    ("[perturb]\nmocap_latency = [0.0, 0.2]\n", "[mocap] latency", "dt"),
])
def test_a_perturbation_range_is_checked_by_the_core_at_both_ends(body, named, allowed, tmp_path):
    spec = parse_spec(spec_text(body), tmp_path)
    with pytest.raises(SpecError) as e:
        plan(spec)
    assert "[perturb] " + body.split("\n")[1].split(" = ")[0] in str(e.value)
    assert named in str(e.value) and allowed in str(e.value)


def test_a_bad_grid_value_is_refused_before_any_run(tmp_path):
    spec = write_spec(tmp_path / "s.toml", body='[grid]\n"control.Kp" = [4.0, -1.0]\n')
    r = cli("campaign", "run", str(spec), "--out", str(tmp_path / "out"), "--workers", "1")
    assert r.returncode == 2
    assert "Kp" in r.stderr and "control.Kp" in r.stderr and "-1" in r.stderr
    assert not (tmp_path / "out" / "runs.jsonl").exists()


# --- the plan ------------------------------------------------------------------------------------------------------

def test_run_ids_are_stable_and_draws_independent_per_perturbation(tmp_path):
    base = '[grid]\n"control.kv" = [1.5, 2.0]\n[perturb]\ninitial_phi_noise = 0.02\nmocap_latency = [0.0, 0.02]\n'
    spec = parse_spec(spec_text("seeds = 4\n" + base), tmp_path)
    a, b = plan(spec), plan(spec)
    assert [t.run_id for t in a] == [t.run_id for t in b]
    assert len({t.run_id for t in a}) == 8
    assert [t.perturb for t in a] == [t.perturb for t in b]
    # Adding a perturbation leaves the others' draws as they were.
    more = parse_spec(spec_text("seeds = 4\n" + base + "mocap_noise = [0.0, 0.002]\n"), tmp_path)
    for t, u in zip(a, plan(more)):
        assert t.run_id == u.run_id
        assert {k: v for k, v in u.perturb.items() if k != "mocap_noise"} == t.perturb
        assert 0.0 <= u.perturb["mocap_noise"] <= 0.002
    lat = [t.perturb["mocap_latency"] for t in a]
    assert all(0.0 <= v <= 0.02 for v in lat) and len(set(lat[:4])) == 4  # one draw per seed
    # The same seed draws the same model errors at every grid point (common random numbers).
    assert a[0].perturb == a[4].perturb and a[0].grid != a[4].grid


def test_the_run_config_applies_grid_seed_and_initial_phi_draw(tmp_path):
    spec = parse_spec(spec_text('seeds = [7]\nduration = 3.0\n[grid]\n"control.kv" = [1.5]\n'
                                "[perturb]\ninitial_phi_noise = 0.05\n"), tmp_path)
    (task,) = plan(spec)
    materialize(task.files, tmp_path)
    path = tmp_path / "run.toml"
    path.write_text(task.config_toml)
    cfg = snakecpp.load_config(str(path))
    base = snakecpp.load_config(TRACKING)
    np.testing.assert_allclose(np.array(cfg.initial_phi) - np.array(base.initial_phi),
                               task.perturb["initial_phi_delta"], atol=1e-15)
    assert cfg.duration == 3.0 and cfg.control.gains.kv == 1.5 and cfg.mocap.seed == 7


def test_every_perturbation_lands_in_its_one_config_key(tmp_path):
    values = {"mocap_noise": 0.0021, "mocap_latency": 0.013, "friction_scale": 0.77, "mass_scale": 1.3,
              "link_length_error": -0.0017}
    assert set(values) == {n for n, p in PERTURBATIONS.items() if p.target}
    body = "engine = \"mujoco\"\n[perturb]\n" + "".join(f"{k} = {v}\n" for k, v in values.items())
    (task,) = plan(parse_spec(spec_text(body), tmp_path))
    materialize(task.files, tmp_path)
    (tmp_path / "run.toml").write_text(task.config_toml)
    cfg = snakecpp.load_config(str(tmp_path / "run.toml"))
    read = {("mocap", "noise_position"): cfg.mocap.position_noise("mujoco"), ("mocap", "latency"): cfg.mocap.latency,
            ("engine", "friction_scale"): cfg.engine.friction_scale, ("engine", "mass_scale"): cfg.engine.mass_scale,
            ("engine", "link_length_error"): cfg.engine.link_length_error}
    for name, value in values.items():
        assert read[PERTURBATIONS[name].target] == value, name
        assert task.perturb[name] == value


# --- store and statistics ------------------------------------------------------------------------------------------

def test_runs_jsonl_append_and_repair_of_a_cut_line(tmp_path):
    path = tmp_path / "runs.jsonl"
    store.append(path, {"run_id": "a", "x": float("inf")})
    store.append(path, {"run_id": "b"})
    with open(path, "ab") as f:
        f.write(b'{"run_id": "c", "met')  # a kill in the middle of a write
    assert [r["run_id"] for r in store.read_runs(path)] == ["a", "b"]
    assert store.repair(path)
    store.append(path, {"run_id": "c"})
    assert [r["run_id"] for r in store.read_runs(path)] == ["a", "b", "c"]
    assert math.isinf(store.read_runs(path)[0]["x"])


def test_wilson_interval_reference_values():
    lo, hi = stats.wilson(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)
    lo, hi = stats.wilson(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    assert stats.wilson(10, 10)[1] == 1.0


def test_bootstrap_and_mann_whitney_see_a_shift_and_not_its_absence():
    rng = np.random.default_rng(1)
    a = rng.normal(0.0, 1.0, 30)
    d, lo, hi = stats.bootstrap_median_diff(a, a + 3.0)
    assert d == pytest.approx(3.0) and lo < 3.0 < hi and lo > 1.0
    assert stats.mann_whitney(a, a + 3.0) < 1e-6
    assert stats.mann_whitney(a, a) == pytest.approx(1.0)


# --- campaigns -----------------------------------------------------------------------------------------------------

def test_a_broken_run_is_recorded_as_failed_and_the_others_finish(tmp_path):
    broken = tmp_path / "broken.toml"
    # A config that passes the plan fails nowhere else, so the runs of this one raise by the documented fault
    # injection, after a real run.
    broken.write_text(f'include = ["{TRACKING}"]\n')
    spec = write_spec(tmp_path / "s.toml", configs=[TRACKING, str(broken)], seeds=3,
                      body="[perturb]\ninitial_phi_noise = 0.01\n[criteria]\nmax_abs_phi = {max = 1.5708}\n")
    out = tmp_path / "out"
    r = cli("campaign", "run", str(spec), "--out", str(out), "--workers", "2", SNAKECPP_CAMPAIGN_FAULT="broken-*")
    assert r.returncode == 1, r.stderr
    recs = records(out)
    assert len(recs) == 6 and len({x["run_id"] for x in recs}) == 6
    failed = [x for x in recs if x["status"] == "failed"]
    assert {x["config"] for x in failed} == {str(broken)} and len(failed) == 3
    assert all("SNAKECPP_CAMPAIGN_FAULT" in x["error"] and "Traceback" in x["traceback"] and x["success"] is False
               for x in failed)
    ok = [x for x in recs if x["status"] == "ok"]
    assert len(ok) == 3
    for x in ok:
        assert set(x) >= {"run_id", "config", "seed", "perturb", "grid", "status", "metrics", "success", "wall_s",
                          "cpu_s", "versions"}
        assert x["metrics"]["duration"] == 8.0 and isinstance(x["success"], bool)
        assert x["versions"]["snakecpp"] == snakecpp.__version__ and "mujoco" in x["versions"]
        assert x["versions"]["commit"] == snakecpp.__commit__
        assert x["cpu_s"] > 0 and x["wall_s"] > 0
    assert "eta" in r.stderr and "success" in r.stderr  # the progress line off a terminal
    report = (out / "report.md").read_text()
    assert "Failed runs (3)" in report and "Wilson" in report
    assert (out / "figures" / "ecdf_max_abs_phi.png").is_file()


def test_sigkill_then_resume_runs_every_missing_run_exactly_once(tmp_path):
    spec = write_spec(tmp_path / "s.toml", seeds=10, duration=30.0, body="[perturb]\ninitial_phi_noise = 0.02\n")
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "snakecpp", "campaign", "run", str(spec), "--out", str(out),
                             "--workers", "2"], env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    runs = out / "runs.jsonl"
    sigkill_after_records(proc, runs, 2)
    first = runs.read_bytes()
    n_first = first.count(b"\n")
    assert 2 <= n_first < 10, "the kill should land mid-campaign"
    r = cli("campaign", "run", str(spec), "--out", str(out), "--workers", "2", "--resume")
    assert r.returncode == 0, r.stderr
    assert runs.read_bytes().startswith(first[: first.rfind(b"\n") + 1])  # finished runs untouched
    ids = [x["run_id"] for x in records(out)]
    planned = [t.run_id for t in plan(parse_spec(spec.read_text(), tmp_path))]
    assert sorted(ids) == sorted(planned)  # each exactly once
    from snakecpp.campaign.runner import tmp_root

    assert not tmp_root(out).exists()  # the killed runs' folders are gone too
    # Resuming a finished campaign runs nothing.
    r = cli("campaign", "run", str(spec), "--out", str(out), "--resume")
    assert r.returncode == 0 and "0 to run" in r.stderr and len(records(out)) == 10


def test_resume_against_an_edited_spec_names_the_change(tmp_path):
    spec = write_spec(tmp_path / "s.toml", seeds=2, duration=6.0, body="[perturb]\ninitial_phi_noise = 0.02\n")
    out = tmp_path / "out"
    assert cli("campaign", "run", str(spec), "--out", str(out), "--workers", "2").returncode == 0
    r = cli("campaign", "run", str(spec), "--out", str(out))
    assert r.returncode == 2 and "--resume" in r.stderr
    write_spec(spec, seeds=2, duration=6.0, body="[perturb]\ninitial_phi_noise = 0.03\n")
    r = cli("campaign", "run", str(spec), "--out", str(out), "--resume")
    assert r.returncode == 2
    assert "perturb.initial_phi_noise: 0.02 -> 0.03" in r.stderr
    assert len(records(out)) == 2


def test_runs_use_the_config_as_it_was_when_the_campaign_started(tmp_path):
    base = tmp_path / "base.toml"
    base.write_text(Path(TRACKING).read_text())
    spec = write_spec(tmp_path / "s.toml", configs=["base.toml"], seeds=[3], duration=6.0,
                      body="[perturb]\ninitial_phi_noise = 0.02\n")
    out = tmp_path / "out"
    assert cli("campaign", "run", str(spec), "--out", str(out), "--workers", "1").returncode == 0
    (rec,) = records(out)
    base.write_text(base.read_text().replace("kv = 2.0", "kv = 1.0"))  # edited after the campaign
    r = cli("campaign", "run", str(spec), "--out", str(out), "--resume")
    assert r.returncode == 2 and f"{base}: the config file changed" in r.stderr
    r = cli("campaign", "rerun", str(out), rec["run_id"], "--out", str(tmp_path / "again"))
    assert r.returncode == 0 and "identical" in r.stderr  # from the snapshot, not the edited file


def test_rerun_reproduces_a_run_with_its_log(tmp_path):
    spec = write_spec(tmp_path / "s.toml", seeds=2, duration=6.0,
                      body="[perturb]\ninitial_phi_noise = 0.02\n[criteria]\nmax_abs_phi = {max = 1.5708}\n")
    out = tmp_path / "out"
    assert cli("campaign", "run", str(spec), "--out", str(out), "--workers", "2", "--keep-logs").returncode == 0
    rec = records(out)[1]
    assert (out / "runs" / rec["run_id"] / "log.csv").is_file()
    dest = tmp_path / "again"
    r = cli("campaign", "rerun", str(out), rec["run_id"], "--out", str(dest))
    assert r.returncode == 0 and "identical" in r.stderr
    again = json.loads((dest / "summary.json").read_text())
    assert stable(again) == stable(rec["metrics"])
    assert (dest / "log.csv").read_bytes() == (out / "runs" / rec["run_id"] / "log.csv").read_bytes()
    report = (out / "report.md").read_text()
    assert f"snakecpp campaign rerun {out} " in report


def test_a_criterion_on_a_missing_metric_stops_and_lists_the_metrics(tmp_path):
    spec = write_spec(tmp_path / "s.toml", seeds=2, duration=6.0, body="[criteria]\nno_such_metric = {max = 1}\n")
    r = cli("campaign", "run", str(spec), "--out", str(tmp_path / "out"), "--workers", "1")
    assert r.returncode == 2
    assert "no_such_metric" in r.stderr and "max_abs_phi" in r.stderr


def _fake_campaign(d: Path, values: list[float]) -> None:
    d.mkdir()
    store.write_json(d / "campaign.json", {"kind": "campaign", "spec_file": "x", "created": "now",
                                           "spec": {"criteria": {"m": {"max": 1.0}}}})
    for i, v in enumerate(values):
        store.append(d / "runs.jsonl", {"run_id": f"r{i}", "config": "/x/a.toml", "grid": {}, "seed": i,
                                        "status": "ok", "metrics": {"m": v}, "success": v <= 1.0})


def test_compare_reports_a_moved_metric_and_exits_1(tmp_path, capsys):
    from snakecpp.cli import main

    rng = np.random.default_rng(2)
    base = list(rng.normal(0.5, 0.05, 20))
    _fake_campaign(tmp_path / "a", base)
    _fake_campaign(tmp_path / "b", [v + 0.6 for v in base])
    _fake_campaign(tmp_path / "c", base)
    assert main(["campaign", "compare", str(tmp_path / "a"), str(tmp_path / "b")]) == 1
    table = capsys.readouterr().out
    assert "| a.toml | m |" in table and "yes" in table and "success rate" in table
    assert main(["campaign", "compare", str(tmp_path / "a"), str(tmp_path / "c")]) == 0


def test_tune_runs_trials_and_resumes_its_study(tmp_path):
    spec = tmp_path / "t.toml"
    spec.write_text(f'[campaign]\nconfigs = ["{TRACKING}"]\nduration = 6.0\n'
                    '[search]\n"control.kv" = {low = 1.0, high = 3.0}\n'
                    '[tune]\nseeds_per_trial = 2\nobjective = "max_position_error_after_settle"\n'
                    "[perturb]\ninitial_phi_noise = 0.02\n")
    out = tmp_path / "tune"
    r = cli("tune", str(spec), "--trials", "2", "--out", str(out), "--workers", "2")
    assert r.returncode == 0, r.stderr
    assert (out / "study.db").is_file() and (out / "best.toml").is_file()
    r = cli("tune", str(spec), "--trials", "3", "--out", str(out), "--workers", "2")
    assert r.returncode == 0, r.stderr
    recs = records(out)
    assert len(recs) == 6 and len({x["run_id"] for x in recs}) == 6
    assert sorted({x["trial"] for x in recs}) == [0, 1, 2]
    kv = {x["trial"]: x["grid"]["control.kv"] for x in recs}
    assert all(1.0 <= v <= 3.0 for v in kv.values())
    import optuna

    study = optuna.load_study(study_name="snakecpp-tune", storage=f"sqlite:///{out / 'study.db'}")
    assert len(study.trials) == 3 and all(t.state.name == "COMPLETE" for t in study.trials)
    # The best trial's value is its runs' median, from runs.jsonl.
    best = study.best_trial
    vals = [x["metrics"]["max_position_error_after_settle"] for x in recs if x["trial"] == best.number]
    assert best.value == pytest.approx(float(np.median(vals)))
    assert f"kv = {best.params['control.kv']!r}" in (out / "best.toml").read_text()


def test_the_cli_lists_the_commands():
    r = cli("campaign", "--help")
    assert r.returncode == 0 and all(c in r.stdout for c in ("run", "rerun", "report", "compare"))
    assert cli("tune", "--help").returncode == 0


def test_tune_killed_mid_trial_resumes_without_running_a_run_twice(tmp_path):
    spec = tmp_path / "t.toml"
    spec.write_text(f'[campaign]\nconfigs = ["{TRACKING}"]\nduration = 30.0\n'
                    '[search]\n"control.kv" = {low = 1.0, high = 4.0}\n'
                    '[tune]\ntrials = 2\nseeds_per_trial = 4\nobjective = "max_position_error_after_settle"\n'
                    "[perturb]\ninitial_phi_noise = 0.02\n")
    out = tmp_path / "tune"
    proc = subprocess.Popen([sys.executable, "-m", "snakecpp", "tune", str(spec), "--out", str(out), "--workers",
                             "1"], env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    runs = out / "runs.jsonl"
    sigkill_after_records(proc, runs, 2)
    assert 2 <= len(records(out)) < 4, "the kill should land inside the first trial"
    r = cli("tune", str(spec), "--out", str(out), "--workers", "2")
    assert r.returncode == 0, r.stderr
    recs = records(out)
    assert len(recs) == 8 and len({x["run_id"] for x in recs}) == 8  # 2 trials x 4 seeds, each run once
    import optuna

    study = optuna.load_study(study_name="snakecpp-tune", storage=f"sqlite:///{out / 'study.db'}")
    states = [t.state.name for t in study.trials]
    assert states.count("COMPLETE") == 2 and states[0] == "FAIL"  # the killed trial, asked again as trial 1
    assert study.trials[1].params == study.trials[0].params


def test_a_run_whose_process_dies_is_recorded_and_the_others_finish(tmp_path, monkeypatch):
    from snakecpp.campaign import execute

    spec = parse_spec(spec_text("seeds = 3\nduration = 6.0\n"), tmp_path)
    tasks = [t.to_dict() for t in plan(spec)]
    real = execute.run_task
    doomed = tasks[1]["run_id"]

    def crashing(task):  # the run's process dies, as under the kernel's OOM killer or a crash in C++
        if task["run_id"] == doomed:
            os.kill(os.getpid(), signal.SIGKILL)
        return real(task)

    monkeypatch.setattr(execute, "run_task", crashing)  # the forked run processes call the module's run_task
    recs = {r["run_id"]: r for r in execute.LocalPool(2).run(tasks)}
    assert set(recs) == {t["run_id"] for t in tasks}
    assert recs[doomed]["status"] == "failed" and f"signal {int(signal.SIGKILL)}" in recs[doomed]["error"]
    assert all(r["status"] == "ok" for k, r in recs.items() if k != doomed)


def test_versions_name_a_commit_of_this_project_with_the_built_sources():
    """snakecpp.__commit__ is recorded by the build (cpp/bindings/record_commit.cmake). Runs recorded a pyenv checkout's
    commit before, because git was asked where site-packages lies."""
    root = Path(__file__).resolve().parents[1]
    if not (root / ".git").exists():
        pytest.skip("not a git checkout")
    commit = snakecpp.__commit__
    assert commit, "the installed build recorded no commit"
    sha = commit.removesuffix("-dirty")
    assert subprocess.run(["git", "-C", str(root), "cat-file", "-e", f"{sha}^{{commit}}"]).returncode == 0, \
        f"{commit} is not a commit of {root}"
    if not commit.endswith("-dirty"):
        # setup.sh skips the rebuild when the sources did not change, so the build may name an older commit: then its
        # sources must be those of HEAD.
        same = subprocess.run(["git", "-C", str(root), "diff", "--quiet", sha, "HEAD", "--", "cpp", "python",
                               "CMakeLists.txt", "pyproject.toml"])
        assert same.returncode == 0, f"the installed build ({sha}) has other sources than HEAD: reinstall"
