"""``snakecpp campaign run`` and ``campaign rerun``: plan, skip what runs.jsonl has, run the rest, record."""
from __future__ import annotations

import hashlib
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Iterable

from . import criteria as crit
from . import store
from .execute import make_pool, versions
from .plan import Task, plan
from .spec import SpecError, load_spec, spec_changes

#: Exit codes of ``campaign run`` (docs/campaigns.md).
EXIT_OK, EXIT_FAILED_RUNS, EXIT_ERROR, EXIT_INTERRUPTED = 0, 1, 2, 130


class Progress:
    """tqdm's bar with ETA and the running success rate on a terminal; a plain line every ~5 % elsewhere (a log file
    gets no carriage returns)."""

    def __init__(self, total: int, done: int, label: str):
        self.total, self.n, self.ok, self.failed, self.success, self.judged = total, done, 0, 0, 0, 0
        self.tty = sys.stderr.isatty()
        self.bar = None
        self.t0 = time.perf_counter()
        self.start = done
        self.every = max(1, total // 20)
        if self.tty:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=done, unit="run", desc=label, dynamic_ncols=True, smoothing=0.1)

    def update(self, record: dict[str, Any]) -> None:
        self.n += 1
        self.ok += record["status"] == "ok"
        self.failed += record["status"] != "ok"
        if record.get("success") is not None:
            self.judged += 1
            self.success += bool(record["success"])
        post = {"failed": self.failed}
        if self.judged:
            post["success"] = f"{self.success}/{self.judged} ({100 * self.success / self.judged:.0f} %)"
        if self.bar is not None:
            self.bar.set_postfix(post, refresh=False)
            self.bar.update(1)
        elif (self.n - self.start) % self.every == 0 or self.n == self.total:
            elapsed = time.perf_counter() - self.t0
            rate = (self.n - self.start) / elapsed if elapsed > 0 else 0.0
            eta = (self.total - self.n) / rate if rate > 0 else float("nan")
            extra = ", ".join(f"{k} {v}" for k, v in post.items())
            print(f"campaign: {self.n}/{self.total} runs, {elapsed:.0f} s, eta {eta:.0f} s, {extra}",
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def tmp_root(out: Path) -> Path:
    """The parent of the campaign's run folders: one per campaign folder, in the system's temporary folder (fast
    local disk, whatever DIR is on), emptied whenever a command takes DIR's lock, since the folders of runs killed
    with their driver are left behind."""
    digest = hashlib.sha1(str(Path(out).resolve()).encode()).hexdigest()[:12]
    return Path(tempfile.gettempdir()) / f"snakecpp-campaign-{digest}"


def clear_tmp(out: Path) -> None:
    shutil.rmtree(tmp_root(out), ignore_errors=True)


def _write_files(out: Path, record: dict[str, Any]) -> None:
    files = record.pop("files", None)
    if files:
        d = out / "runs" / record["run_id"]
        d.mkdir(parents=True, exist_ok=True)
        for name, data in files.items():
            (d / name).parent.mkdir(parents=True, exist_ok=True)
            (d / name).write_bytes(data)


def execute(tasks: list[Task], out: Path, criteria: dict, workers: int | None, ray: str | None,
            label: str = "campaign", total: int | None = None, done: int = 0) -> dict[str, int]:
    """Runs the tasks and appends each record to out/runs.jsonl as it arrives; returns counts.

    A criterion that names a metric the summary lacks stops everything (MissingMetric) before that run is
    recorded: every later run would be judged on nothing.
    """
    counts = {"ok": 0, "failed": 0, "success": 0}
    if not tasks:
        return counts
    for t in tasks:
        t.tmp_root = str(tmp_root(out))
    pool = make_pool(workers, ray)
    bar = Progress(total if total is not None else len(tasks), done, label)
    runs = out / store.RUNS
    stream: Iterable[dict[str, Any]] = pool.run([t.to_dict() for t in tasks])
    try:
        for record in stream:
            crit.judge(criteria, record)
            _write_files(out, record)
            record["finished"] = store.now()
            store.append(runs, record)
            counts[record["status"]] += 1
            counts["success"] += bool(record.get("success"))
            bar.update(record)
    finally:
        close = getattr(stream, "close", None)
        if close:
            close()  # stops the runs still out (the generator's finally)
        bar.close()
    return counts


def _prepare(out: Path, spec: dict[str, Any], spec_path: Path, resume: bool, kind: str) -> None:
    """Creates DIR/campaign.json, or on --resume checks that the spec is the one DIR was started with."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / store.CAMPAIGN
    if path.is_file():
        if not resume:
            raise ValueError(f"{out} already holds a campaign ({store.CAMPAIGN}): add --resume to finish it, or give "
                             "another --out")
        stored = store.read_campaign(out)
        if stored.get("kind", "campaign") != kind:
            raise ValueError(f"{out} holds a `{stored.get('kind')}` folder, not a `{kind}` one")
        changes = spec_changes(stored["spec"], spec)
        if changes:
            raise SpecError(f"--resume: the spec differs from the one {out} was started with ({stored['spec_file']}):"
                            "\n  " + "\n  ".join(changes) + "\nrun the edited spec with another --out")
        return
    if resume and (out / store.RUNS).is_file():
        raise ValueError(f"--resume: {out} has {store.RUNS} but no {store.CAMPAIGN}; it is not a campaign folder")
    store.write_json(path, {"kind": kind, "spec": spec, "spec_file": str(spec_path.resolve()),
                            "created": store.now(), "versions": versions()})
    (out / "spec.toml").write_text(spec_path.read_text())  # the spec as written, for the reader


def run(spec_path: str | Path, out: str | Path, workers: int | None = None, ray: str | None = None,
        resume: bool = False, keep_logs: bool = False, report: bool = True, dry_run: bool = False) -> int:
    """``campaign run``: returns the exit code (0 all runs ok, 1 some failed, 2 error, 130 interrupted)."""
    spec_path, out = Path(spec_path), Path(out)
    spec = load_spec(spec_path, "campaign")
    tasks = plan(spec, keep_logs=keep_logs)
    if dry_run:  # the spec and every grid point checked, nothing run or written
        engines = sorted({t.engine for t in tasks})
        print(f"campaign: {len(tasks)} runs ({len(spec['configs'])} config(s) x {len(spec['seeds'])} seed(s) x "
              f"{len(tasks) // (len(spec['configs']) * len(spec['seeds']))} grid point(s)) on {', '.join(engines)}; "
              f"first: {tasks[0].run_id}")
        return EXIT_OK
    out.mkdir(parents=True, exist_ok=True)
    with store.Lock(out):
        _prepare(out, spec, spec_path, resume, "campaign")
        clear_tmp(out)
        runs = out / store.RUNS
        if store.repair(runs):
            print(f"campaign: cut a partial last line from {runs} (a run killed while being recorded runs again)",
                  file=sys.stderr)
        done = store.done_ids(store.read_runs(runs))
        todo = [t for t in tasks if t.run_id not in done]
        where = f"Ray at {ray}" if ray else f"{workers or 'all'} local worker(s)"
        print(f"campaign: {len(tasks)} runs, {len(tasks) - len(todo)} already in {runs}, {len(todo)} to run on "
              f"{where}", file=sys.stderr)
        try:
            execute(todo, out, spec["criteria"], workers, ray, total=len(tasks), done=len(tasks) - len(todo))
        except crit.MissingMetric as e:
            n = len(store.read_runs(runs))
            raise SpecError(f"{e}\ncampaign stopped with {n} of {len(tasks)} runs recorded; fix [criteria] and start "
                            f"again with another --out (a resume with an edited spec is refused)") from None
        except KeyboardInterrupt:
            print(f"\ncampaign: interrupted; {len(store.read_runs(runs))} of {len(tasks)} runs recorded; continue "
                  f"with: snakecpp campaign run {spec_path} --out {out} --resume", file=sys.stderr)
            return EXIT_INTERRUPTED
        finally:
            clear_tmp(out)
        records = store.read_runs(runs)
    failed = sum(r["status"] != "ok" for r in records)
    if report:
        from .report import write_report

        print(write_report(out), file=sys.stderr)
    ok = len(records) - failed
    print(f"campaign: {len(records)} runs recorded, {ok} ok, {failed} failed", file=sys.stderr)
    return EXIT_FAILED_RUNS if failed else EXIT_OK


def find_task(out: Path, run_id: str) -> tuple[Task, dict[str, Any]]:
    """The task of RUN_ID planned again from DIR's stored spec (and the stored record, if any)."""
    stored = store.read_campaign(out)
    spec = stored["spec"]
    records = {r["run_id"]: r for r in store.read_runs(out / store.RUNS)}
    if stored.get("kind") == "tune":
        rec = records.get(run_id)
        if rec is None:
            raise ValueError(f"{run_id}: not in {out / store.RUNS}")
        tasks = plan(spec, points=[rec["grid"]], seeds=[rec["seed"]])
    else:
        tasks = plan(spec)
    for t in tasks:
        if t.run_id == run_id:
            return t, records.get(run_id, {})
    near = [t.run_id for t in tasks][:5]
    raise ValueError(f"{run_id}: no such run in {out}; run ids look like {', '.join(near)}")


def rerun(out: str | Path, run_id: str, dest: str | Path) -> int:
    """``campaign rerun``: the run again from its seed, with its log and config in DEST; says whether the metrics
    match the recorded ones (timing aside)."""
    from .execute import run_task

    out, dest = Path(out), Path(dest)
    task, old = find_task(out, run_id)
    task.keep_logs = True
    record = run_task(task.to_dict())
    dest.mkdir(parents=True, exist_ok=True)
    for name, data in record.pop("files", {}).items():
        (dest / name).parent.mkdir(parents=True, exist_ok=True)
        (dest / name).write_bytes(data)
    if record["status"] != "ok":
        print(f"{run_id}: failed: {record['error']}\n{record['traceback']}", file=sys.stderr)
        return EXIT_FAILED_RUNS
    print(f"{run_id}: log and summary in {dest}", file=sys.stderr)
    if old.get("metrics"):
        a = {k: v for k, v in old["metrics"].items() if k not in store.VOLATILE_METRICS}
        b = {k: v for k, v in store._jsonable(record["metrics"]).items() if k not in store.VOLATILE_METRICS}
        import json

        a, b = json.loads(json.dumps(a)), json.loads(json.dumps(b))
        diff = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
        if diff:
            print(f"{run_id}: metrics differ from the recorded run in: {', '.join(diff)} (recorded with "
                  f"{old.get('versions')}, now {record['versions']})", file=sys.stderr)
        else:
            print(f"{run_id}: metrics identical to the recorded run (timing aside)", file=sys.stderr)
    elif old:
        print(f"{run_id}: the recorded run had failed: {old.get('error')}", file=sys.stderr)
    return EXIT_OK
