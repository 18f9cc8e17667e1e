"""A private single-node Ray cluster on 127.0.0.1, for tests and benches (and for trying ``--ray`` on a laptop).

    with LocalCluster(cpus=2, env={"PYTHONPATH": ...}) as cluster:
        subprocess.run(["snakecpp", "campaign", "run", spec, "--out", d, "--ray", cluster.address], env=cluster.env)

Token authentication stays on: a token is generated in the cluster's own folder (a private HOME, so the user's
~/.ray is untouched) and RAY_AUTH_TOKEN_PATH points every client at it. ``ray start --block`` runs as the leader
of its own session, so stopping the cluster ends exactly the processes it started (``ray stop`` would end every
Ray process on the machine).
"""
from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from typing import Any


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _session_pids(sid: int) -> list[int]:
    out = subprocess.run(["ps", "-eo", "pid=,sid="], capture_output=True, text=True).stdout.split()
    return [int(p) for p, s in zip(out[::2], out[1::2]) if int(s) == sid]


class LocalCluster:
    """Starts on ``__enter__`` (waits until its CPUs are there), stops on ``__exit__``."""

    def __init__(self, cpus: int = 2, env: dict[str, str] | None = None, timeout: float = 120.0):
        self.cpus, self.timeout = cpus, timeout
        self.dir = tempfile.mkdtemp(prefix="snkray", dir="/tmp")  # short: Ray's socket paths live under it
        e = dict(os.environ if env is None else env)
        for k in ("RAY_AUTH_TOKEN_PATH", "RAY_ADDRESS", "RAY_AUTH_MODE"):
            e.pop(k, None)
        # Single-node Ray on the loopback address (without this, Ray swaps 127.0.0.1 for the outward address).
        e.update(HOME=self.dir, RAY_USAGE_STATS_ENABLED="0", RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER="0",
                 # Nothing is left to drain when the cluster is stopped: shut down at once, not after 30 s.
                 RAY_GRACEFUL_SHUTDOWN_DRAIN_TIMEOUT_S="0")
        self.env: dict[str, str] = e
        self.address = ""
        self.head: subprocess.Popen | None = None

    def __enter__(self) -> "LocalCluster":
        # The `ray` script of this Python (a venv's bin/ need not be on PATH), else the one on PATH.
        beside = os.path.join(os.path.dirname(sys.executable), "ray")
        ray = beside if os.access(beside, os.X_OK) else (shutil.which("ray") or "ray")
        subprocess.run([ray, "get-auth-token", "--generate"], env=self.env, check=True, capture_output=True,
                       timeout=60)
        self.env["RAY_AUTH_TOKEN_PATH"] = os.path.join(self.dir, ".ray", "auth_token")
        port = _free_port()
        self.address = f"127.0.0.1:{port}"
        self.log = open(os.path.join(self.dir, "ray.out"), "w")
        self.head = subprocess.Popen([ray, "start", "--head", "--node-ip-address=127.0.0.1", f"--num-cpus={self.cpus}",
                                      f"--port={port}", "--include-dashboard=false", "--disable-usage-stats",
                                      f"--temp-dir={self.dir}/ray", "--block"], env=self.env, stdout=self.log,
                                     stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.time() + self.timeout
        probe_code = (f"import ray; ray.init(address={self.address!r}, logging_level='ERROR'); "
                      "print(int(ray.cluster_resources().get('CPU', 0)))")
        try:
            while True:
                probe = subprocess.run([sys.executable, "-c", probe_code], env=self.env, capture_output=True,
                                       text=True, timeout=self.timeout)
                if probe.returncode == 0 and probe.stdout.strip().endswith(str(self.cpus)):
                    return self
                if self.head.poll() is not None or time.time() > deadline:
                    with open(os.path.join(self.dir, "ray.out")) as f:
                        head_log = f.read()[-2000:]
                    raise RuntimeError(f"the Ray head did not come up: {probe.stderr[-2000:]}\n{head_log}")
                time.sleep(1)
        except BaseException:
            self.stop()
            raise

    def stop(self) -> None:
        if self.head is None:
            return
        try:
            os.killpg(self.head.pid, signal.SIGTERM)
            self.head.wait(45)
        except subprocess.TimeoutExpired:
            os.killpg(self.head.pid, signal.SIGKILL)
            self.head.wait()
        except ProcessLookupError:
            pass
        for pid in _session_pids(self.head.pid):  # anything of the session still alive
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.head = None
        self.log.close()
        shutil.rmtree(self.dir, ignore_errors=True)

    def __exit__(self, *exc: Any) -> None:
        self.stop()
