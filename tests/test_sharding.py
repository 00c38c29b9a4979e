"""Data-parallel training on CPU host devices (XLA_FLAGS=--xla_force_host_platform_device_count, in fresh
processes): a run sharded over 4 devices of one host, and one over 2 hosts (jax.distributed, 2 processes
on this machine) of 2 devices each, follow the single-device run of the same total batch, and their
checkpoints resume on a different number of devices."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys

import numpy as np
import pytest

from mjx_assist.config import TrainConfig

HERE = os.path.dirname(os.path.abspath(__file__))
# PJRT_NPROC sizes XLA:CPU's intra-op thread pool (default: the core count). Each host device runs its
# collectives on that pool and blocks a worker until its peers arrive, so on 2 cores two devices can fill the
# pool with collectives whose peers are still queued behind them: a deadlock, which XLA ends with an abort
# after 40 s (seen once in CI; a probe with 2 or 4 host devices deadlocked 2 runs in 8 at pool sizes 2 and 4,
# none at 16).
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([os.path.dirname(HERE), HERE]), PJRT_NPROC="16")


def _start(*args):
    return subprocess.Popen([sys.executable, os.path.join(HERE, "sharded_probe.py"), *map(str, args)], env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _result(proc):
    out, err = proc.communicate(timeout=900)
    assert proc.returncode == 0, err[-3000:]
    return json.loads(out.strip().splitlines()[-1])


def _free_port():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("sharded")
    port = _free_port()
    single, host0, host1 = _start("single", base), _start("host", base, 0, port), _start("host", base, 1, port)
    out = {"single": _result(single), "hosts": [_result(host0), _result(host1)]}
    out["resume"] = _result(_start("resume", base))
    return out


# The same computation up to the order of float sums (all-reduces over devices). Adam turns rounding noise
# into parameter differences of up to about lr per step where a gradient is near zero, so the returns drift
# apart slowly: up to 1.5e-3 of the return after 4 epochs (measured with the tests' XLA flags, conftest.py;
# how much depends on how XLA's code rounds); a mis-sharded batch would be off by O(1).
RTOL = 4e-3


def test_sharded_run_matches_single_device(runs):
    out = runs["single"]
    assert out["devices"] == 4 and out["processes"] == 1
    # 8 envs over 4 devices: 2 per device; the parameters are replicated
    assert out["env_shards"] == 4 and out["env_shard_rows"] == 2 and out["params_replicated"]
    one, sharded = np.array(out["one"]), np.array(out["four_then_two"])
    assert len(one) == len(sharded) == 4
    np.testing.assert_allclose(sharded, one, rtol=RTOL)


def test_two_host_run_matches_single_device(runs):
    for i, host in enumerate(runs["hosts"]):
        assert host["process"] == i and host["processes"] == 2 and host["devices"] == 4
        # each host holds the envs of its own 2 devices: 2 of the 8 on each
        assert host["env_shards"] == 2 and host["env_shard_rows"] == 2 and host["params_replicated"]
    one, hosts = np.array(runs["single"]["one"]), np.array(runs["resume"]["hosts_then_one"])
    assert len(hosts) == 4  # 2 epochs on two hosts, 2 more on one device of one host
    np.testing.assert_allclose(hosts, one, rtol=RTOL)


def test_devices_must_divide_envs():
    with pytest.raises(ValueError, match=r"run.num_envs \(10\) must be a multiple of run.devices \(4\)"):
        TrainConfig.preset("fast", num_envs=10, devices=4)
