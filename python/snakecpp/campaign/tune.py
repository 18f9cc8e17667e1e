"""``snakecpp tune SPEC.toml --trials N --out DIR``: an Optuna study over [search] ranges.

The study lives on the driver (ask/tell) in DIR/study.db, so running the same command again continues it; each
trial's runs (K seeds of one parameter point) go through the same pool or Ray code path as a campaign and are
appended to DIR/runs.jsonl with their trial number, so ``campaign report DIR`` works on a tuning folder too.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from . import store
from .criteria import MissingMetric
from .execute import make_pool
from .plan import config_text, plan
from .runner import EXIT_ERROR, EXIT_INTERRUPTED, EXIT_OK, _prepare, clear_tmp, execute
from .spec import load_spec

STUDY = "study.db"
STUDY_NAME = "snakecpp-tune"


def _suggest(trial, search: dict[str, dict[str, Any]]) -> dict[str, Any]:
    params = {}
    for key, r in search.items():
        if "choices" in r:
            params[key] = trial.suggest_categorical(key, r["choices"])
        elif r.get("int"):
            params[key] = trial.suggest_int(key, int(r["low"]), int(r["high"]), step=int(r.get("step", 1)),
                                            log=bool(r.get("log", False)))
        else:
            params[key] = trial.suggest_float(key, float(r["low"]), float(r["high"]), step=r.get("step"),
                                              log=bool(r.get("log", False)))
    return params


def objective(tune: dict[str, Any], records: list[dict[str, Any]]) -> float | None:
    """A trial's value from its runs; None when it has none (every run failed, or no finite metric)."""
    if not records:
        return None
    if tune["objective"] == "success_rate":
        return sum(bool(r.get("success")) for r in records) / len(records)
    name = tune["objective"]
    ok = [r for r in records if r["status"] == "ok"]
    for r in ok:
        if name not in r["metrics"]:
            raise MissingMetric(f"[tune] objective = {name!r}: the run's summary.json has no such metric; metrics "
                                "there: " + ", ".join(sorted(r["metrics"])))
    vals = np.asarray([r["metrics"][name] for r in ok if isinstance(r["metrics"][name], (int, float))
                       and r["metrics"][name] is not None], dtype=float)
    vals = vals[np.isfinite(vals)]
    if vals.size == 0:
        return None
    stat = tune["statistic"]
    return float({"median": np.median, "mean": np.mean, "max": np.max,
                  "q95": lambda a: np.quantile(a, 0.95)}[stat](vals))


def tune(spec_path: str | Path, out: str | Path, trials: int | None = None, workers: int | None = None,
         ray: str | None = None, keep_logs: bool = False) -> int:
    try:
        import optuna
    except ImportError:
        raise ValueError("snakecpp tune needs optuna: pip install 'snakecpp[campaign]' (or pip install optuna)") \
            from None
    spec_path, out = Path(spec_path), Path(out)
    spec = load_spec(spec_path, "tune")
    t = spec["tune"]
    budget = trials if trials is not None else t["trials"]
    if budget < 1:
        raise ValueError(f"--trials {budget}: need >= 1")
    out.mkdir(parents=True, exist_ok=True)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    with store.Lock(out):
        _prepare(out, spec, spec_path, resume=True, kind="tune")
        clear_tmp(out)
        runs = out / store.RUNS
        store.repair(runs)
        storage = f"sqlite:///{out / STUDY}"
        # The sampler's seed moves on with the trials already in the study: a resumed study seeded as at its start
        # would ask its first (random start-up) points again.
        try:
            before = len(optuna.load_study(study_name=STUDY_NAME, storage=storage).trials)
        except KeyError:
            before = 0
        study = optuna.create_study(study_name=STUDY_NAME, storage=storage, load_if_exists=True,
                                    direction=t["direction"],
                                    sampler=optuna.samplers.TPESampler(seed=t["sampler_seed"] + before))
        # Trials left RUNNING by a killed driver: close them and ask their points again; their finished runs are in
        # runs.jsonl under the same run ids and are not run twice.
        for old in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
            study.tell(old.number, state=optuna.trial.TrialState.FAIL)
            study.set_user_attr(f"stale_{old.number}", True)
            if old.params:
                study.enqueue_trial(old.params, skip_if_exists=False)

        def finished() -> int:
            stale = {int(k.split("_")[1]) for k in study.user_attrs if k.startswith("stale_")}
            return sum(1 for tr in study.get_trials(deepcopy=False)
                       if tr.state.is_finished() and tr.number not in stale)

        pool_slots = None
        if ray:
            pool_slots = make_pool(None, ray).slots
        slots = pool_slots or workers or __import__("os").cpu_count() or 1
        per_batch = max(1, slots // len(spec["seeds"]))  # trials at once, so that K seeds fill the workers
        print(f"tune: {finished()} of {budget} trials done; {len(spec['seeds'])} seeds per trial, {per_batch} trial(s) "
              "at a time", file=sys.stderr)
        try:
            while finished() < budget:
                batch = []
                for _ in range(min(per_batch, budget - finished())):
                    trial = study.ask()
                    point = _suggest(trial, spec["search"])
                    tasks = plan(spec, keep_logs=keep_logs, points=[point])
                    for task in tasks:
                        task.extra = {"trial": trial.number}
                    batch.append((trial, point, tasks))
                done = store.done_ids(store.read_runs(runs))
                todo = [task for _, _, ts in batch for task in ts if task.run_id not in done]
                execute(todo, out, spec["criteria"], workers, ray, label=f"tune trial {batch[0][0].number}")
                by_id = {r["run_id"]: r for r in store.read_runs(runs)}
                for trial, point, tasks in batch:
                    recs = [by_id[task.run_id] for task in tasks]
                    value = objective(t, recs)
                    trial.set_user_attr("run_ids", [task.run_id for task in tasks])
                    trial.set_user_attr("failed_runs", sum(r["status"] != "ok" for r in recs))
                    if value is None:
                        study.tell(trial, state=optuna.trial.TrialState.FAIL)
                    else:
                        study.tell(trial, value)
                    print(f"tune: trial {trial.number}: {t['objective']} = {value} at "
                          + ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}"
                                      for k, v in point.items()), file=sys.stderr)
        except KeyboardInterrupt:
            print(f"\ntune: interrupted; run the same command again to continue ({finished()} trials done)",
                  file=sys.stderr)
            return EXIT_INTERRUPTED
        finally:
            clear_tmp(out)
        return _write_best(study, spec, out)


def _write_best(study, spec: dict[str, Any], out: Path) -> int:
    import optuna

    complete = [tr for tr in study.get_trials(deepcopy=False) if tr.state == optuna.trial.TrialState.COMPLETE]
    if not complete:
        print("tune: no trial gave a value (every run failed?); see runs.jsonl", file=sys.stderr)
        return EXIT_ERROR
    best = study.best_trial
    tables: dict = {}
    for key, value in best.params.items():
        parts = tuple(key.split("."))
        tables.setdefault(parts[:-1], {})[parts[-1]] = value
    t = spec["tune"]
    head = (f"# snakecpp tune: best of {len(complete)} trials: {t['objective']}"
            f"{'' if t['objective'] == 'success_rate' else ' (' + t['statistic'] + ')'} = {best.value:.6g} over "
            f"{len(spec['seeds'])} seeds (trial {best.number})\n")
    (out / "best.toml").write_text(head + config_text(spec["configs"][0], tables))
    lines = ["| trial | state | value | " + " | ".join(spec["search"]) + " |",
             "|---:|---|---:|" + "---:|" * len(spec["search"])]
    for tr in study.get_trials(deepcopy=False):
        vals = " | ".join(f"{tr.params.get(k, math.nan):.6g}" if isinstance(tr.params.get(k), float)
                          else str(tr.params.get(k, "")) for k in spec["search"])
        lines.append(f"| {tr.number} | {tr.state.name.lower()} | "
                     f"{'' if tr.value is None else f'{tr.value:.6g}'} | {vals} |")
    (out / "trials.md").write_text(head + "\n" + "\n".join(lines) + "\n")
    print(head.strip("# \n"), file=sys.stderr)
    print(f"tune: best parameters in {out / 'best.toml'}, every trial in {out / 'trials.md'}", file=sys.stderr)
    return EXIT_OK
