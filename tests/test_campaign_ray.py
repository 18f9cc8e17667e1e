"""A real local Ray cluster (127.0.0.1, 2 CPUs, token authentication on) runs a small kinematic campaign through
`snakecpp campaign run --ray`: its runs.jsonl metrics equal the local pool's for the same seeds."""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import tempfile
import time

import pytest

from campaign_util import cli, env, records, stable, write_spec


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _session_pids(sid: int) -> list[int]:
    out = subprocess.run(["ps", "-eo", "pid=,sid="], capture_output=True, text=True).stdout.split()
    return [int(p) for p, s in zip(out[::2], out[1::2]) if int(s) == sid]


@pytest.fixture(scope="module")
def ray_cluster():
    tmp = tempfile.mkdtemp(prefix="snkray", dir="/tmp")  # short: Ray's unix socket paths live under it
    # A private HOME keeps the generated token away from the user's ~/.ray; authentication stays on.
    # RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 makes Ray a single-node cluster on the loopback address (otherwise it
    # replaces 127.0.0.1 by the machine's outward address).
    e = env(HOME=tmp, RAY_USAGE_STATS_ENABLED="0", RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER="0")
    e.pop("RAY_AUTH_TOKEN_PATH", None)
    e.pop("RAY_ADDRESS", None)
    subprocess.run(["ray", "get-auth-token", "--generate"], env=e, check=True, capture_output=True, timeout=60)
    e["RAY_AUTH_TOKEN_PATH"] = os.path.join(tmp, ".ray", "auth_token")
    port = _free_port()
    log = open(os.path.join(tmp, "ray.out"), "w")
    # --block keeps `ray start` in the foreground as the leader of its own session: the teardown stops exactly the
    # processes this test started (that session), not every Ray process on the machine as `ray stop` would.
    head = subprocess.Popen(["ray", "start", "--head", "--node-ip-address=127.0.0.1", "--num-cpus=2",
                             f"--port={port}", "--include-dashboard=false", "--disable-usage-stats",
                             f"--temp-dir={tmp}/ray", "--block"], env=e, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    address = f"127.0.0.1:{port}"
    try:
        deadline = time.time() + 120
        while True:
            probe = subprocess.run(["python3", "-c", f"import ray; ray.init(address={address!r}); "
                                    "print(int(ray.cluster_resources()['CPU']))"], env=e, capture_output=True,
                                   text=True, timeout=120)
            if probe.returncode == 0 and probe.stdout.strip().endswith("2"):
                break
            if head.poll() is not None or time.time() > deadline:
                raise RuntimeError(f"the Ray head did not come up: {probe.stderr[-2000:]}\n"
                                   + open(os.path.join(tmp, "ray.out")).read()[-2000:])
            time.sleep(1)
        yield address, e
    finally:
        os.killpg(head.pid, signal.SIGTERM)
        try:
            head.wait(45)
        except subprocess.TimeoutExpired:
            os.killpg(head.pid, signal.SIGKILL)
            head.wait()
        for pid in _session_pids(head.pid):  # anything of the session still alive
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        log.close()


def test_ray_campaign_records_equal_the_local_pool(ray_cluster, tmp_path):
    address, e = ray_cluster
    body = ('[perturb]\ninitial_phi_noise = 0.02\n[grid]\n"control.kv" = [1.5, 2.0]\n'
            "[criteria]\nmax_position_error_after_settle = {max = 0.02}\n")
    spec = write_spec(tmp_path / "s.toml", seeds=3, duration=8.0, body=body)
    local, remote = tmp_path / "local", tmp_path / "ray"
    r = cli("campaign", "run", str(spec), "--out", str(local), "--workers", "2")
    assert r.returncode == 0, r.stderr
    r = cli("campaign", "run", str(spec), "--out", str(remote), "--ray", address, timeout=600,
            **{k: e[k] for k in ("HOME", "RAY_AUTH_TOKEN_PATH", "RAY_USAGE_STATS_ENABLED",
                                 "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER")})
    assert r.returncode == 0, r.stderr
    assert "Ray at" in r.stderr
    a = {x["run_id"]: x for x in records(local)}
    b = {x["run_id"]: x for x in records(remote)}
    assert len(a) == 6 and set(a) == set(b)
    for run_id, x in a.items():
        y = b[run_id]
        assert (x["seed"], x["grid"], x["perturb"], x["status"]) == (y["seed"], y["grid"], y["perturb"], y["status"])
        assert stable(x["metrics"]) == stable(y["metrics"]), run_id
        assert x["success"] == y["success"]
    # The equality means something: the seeds' draws give different runs.
    errors = {x["metrics"]["max_position_error_after_settle"] for x in a.values()}
    assert len(errors) == 6
    assert all(y["versions"] == a[k]["versions"] for k, y in b.items())
