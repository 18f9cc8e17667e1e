"""A real local Ray cluster (127.0.0.1, 2 CPUs, token authentication on) runs a small kinematic campaign through
`snakecpp campaign run --ray`: its runs.jsonl metrics equal the local pool's for the same seeds."""
from __future__ import annotations

import pytest

from snakecpp.campaign.ray_local import LocalCluster

from test_campaign import cli, env, records, stable, write_spec


@pytest.fixture(scope="module")
def ray_cluster():
    with LocalCluster(cpus=2, env=env()) as cluster:
        yield cluster.address, cluster.env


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
