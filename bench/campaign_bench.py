"""Campaign bench (issue 13; not a test): what a MuJoCo campaign costs and what Ray adds.

    PYTHONPATH=python python3 bench/campaign_bench.py [--duration 10] [--runs 4] [--config examples/tracking.toml]

Prints, and writes as JSON to --json (default: runs/campaign_bench.json):
1. a MuJoCo run's wall time (and CPU time) as a multiple of its simulated time, on one core (runs one after the
   other; the load average is printed, since other work on the machine stretches wall times);
2. the speed-up of 2 local workers against 1 on the same runs;
3. Ray's overhead per MuJoCo run on a private local cluster (127.0.0.1, 2 CPUs): (a) one run at a time, the
   driver's time from submit to record minus the run's own wall time, as a fraction of it; (b) the whole batch on 2
   Ray CPUs against 2 local workers.
Everything goes through the campaign's own code (plan, LocalPool, RayPool, run_task), as `campaign run` does.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(ROOT / "examples" / "tracking.toml"))
    ap.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    ap.add_argument("--runs", type=int, default=4, help="runs per batch (seeds)")
    ap.add_argument("--single", type=int, default=3, help="runs submitted one at a time to Ray")
    ap.add_argument("--json", default=str(ROOT / "runs" / "campaign_bench.json"))
    ap.add_argument("--same-session", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if not args.same_session:
        # Linux's autogroup scheduler shares the CPU between sessions, not processes: the Ray cluster runs in its own
        # session, so the local pool must too, or under load from other sessions its 2 workers get the CPU share
        # of one and the comparison is unfair. The bench runs itself again as the leader of a new session.
        child = subprocess.Popen([sys.executable, __file__, *sys.argv[1:], "--same-session"],
                                 start_new_session=True)
        try:
            return child.wait()
        except KeyboardInterrupt:
            os.killpg(child.pid, signal.SIGKILL)
            return 130

    import snakecpp
    from snakecpp.campaign.execute import LocalPool, RayPool, versions
    from snakecpp.campaign.plan import plan
    from snakecpp.campaign.ray_local import LocalCluster
    from snakecpp.campaign.spec import parse_spec

    spec = parse_spec(f'[campaign]\nconfigs = ["{Path(args.config).resolve()}"]\nengine = "mujoco"\n'
                      f"seeds = {args.runs}\nduration = {args.duration}\n[perturb]\ninitial_phi_noise = 0.01\n",
                      ROOT)
    tasks = [t.to_dict() for t in plan(spec)]

    def batch(pool) -> tuple[float, list[dict]]:
        t0 = time.perf_counter()
        recs = list(pool.run(tasks))
        wall = time.perf_counter() - t0
        bad = [r for r in recs if r["status"] != "ok"]
        if bad:
            raise SystemExit(f"bench: a run failed: {bad[0]['error']}\n{bad[0]['traceback']}")
        return wall, recs

    load0 = os.getloadavg()[0]  # other work on the machine shows in every number below
    print(f"bench: {args.runs} MuJoCo runs of {args.duration:g} s of {Path(args.config).name}; {os.cpu_count()} "
          f"cores, load {load0:.1f}; {versions()}", file=sys.stderr)
    from snakecpp.campaign.execute import _preload

    _preload({"mujoco"})  # the driver's one-time import of MuJoCo stays out of the timings, as in a long campaign
    t1, r1 = batch(LocalPool(1))
    per_run = [r["wall_s"] / args.duration for r in r1]
    per_cpu = [r["cpu_s"] / args.duration for r in r1]  # what the run itself used, whatever else the machine did
    print(f"1 worker: {t1:.1f} s; a run takes {statistics.median(per_run):.2f}x its simulated time in wall time, "
          f"{statistics.median(per_cpu):.2f}x in CPU time (runs: {', '.join(f'{x:.2f}' for x in per_run)})",
          file=sys.stderr)
    t2, r2 = batch(LocalPool(2))
    print(f"2 workers: {t2:.1f} s; speed-up {t1 / t2:.2f}", file=sys.stderr)

    pkg_root = str(Path(snakecpp.__file__).resolve().parents[1])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([pkg_root] + ([os.environ["PYTHONPATH"]]
                                                                     if os.environ.get("PYTHONPATH") else [])))
    with LocalCluster(cpus=2, env=env) as cluster:
        saved = dict(os.environ)
        os.environ.update(cluster.env)  # the driver (this process) authenticates with the cluster's token
        try:
            pool = RayPool(cluster.address)
            list(pool.run(tasks[:1]))  # warm-up: starts the Ray workers and imports snakecpp and mujoco there
            single = []
            for task in tasks[: args.single]:
                t0 = time.perf_counter()
                (rec,) = list(pool.run([task]))
                latency = time.perf_counter() - t0
                single.append((latency - rec["wall_s"]) / rec["wall_s"])
            print(f"Ray, one run at a time: overhead {100 * statistics.median(single):.2f} % of the run's time "
                  f"(runs: {', '.join(f'{100 * x:.2f}' for x in single)} %)", file=sys.stderr)
            tr, rr = batch(pool)
            print(f"Ray, {args.runs} runs on 2 CPUs: {tr:.1f} s against {t2:.1f} s on 2 local workers: "
                  f"{100 * (tr - t2) / t2:+.1f} %", file=sys.stderr)
            import ray

            ray.shutdown()
        finally:
            os.environ.clear()
            os.environ.update(saved)
    same = all({k: v for k, v in a["metrics"].items() if k not in ("wall_time", "config")}
               == {k: v for k, v in b["metrics"].items() if k not in ("wall_time", "config")}
               for a, b in zip(sorted(r1, key=lambda r: r["run_id"]), sorted(rr, key=lambda r: r["run_id"])))
    result = {"config": args.config, "duration": args.duration, "runs": args.runs, "cores": os.cpu_count(),
              "load_before": load0, "load_after": os.getloadavg()[0],
              "versions": versions(), "run_time_per_sim_time_1core": statistics.median(per_run),
              "cpu_time_per_sim_time": statistics.median(per_cpu),
              "batch_1_worker_s": t1, "batch_2_workers_s": t2, "speedup_2_vs_1": t1 / t2,
              "ray_overhead_single_run": statistics.median(single), "ray_overhead_single_runs": single,
              "ray_batch_2cpu_s": tr, "ray_batch_vs_pool": (tr - t2) / t2, "ray_metrics_equal_pool": same,
              # each run's own (wall, CPU) seconds in the three batches: where the time went
              "runs_1_worker": [(r["wall_s"], r["cpu_s"]) for r in r1],
              "runs_2_workers": [(r["wall_s"], r["cpu_s"]) for r in r2],
              "runs_ray": [(r["wall_s"], r["cpu_s"]) for r in rr]}
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
