"""Data-parallel training on 4 host CPU devices (XLA_FLAGS=--xla_force_host_platform_device_count=4, in a
fresh process): the sharded run follows the single-device run of the same total batch, and its checkpoint
resumes on a different number of devices."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from mjx_assist.config import TrainConfig

HERE = os.path.dirname(os.path.abspath(__file__))


def test_sharded_run_matches_single_device(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([os.path.dirname(HERE), HERE]))
    r = subprocess.run([sys.executable, os.path.join(HERE, "sharded_probe.py"), str(tmp_path)], env=env,
                       capture_output=True, text=True, timeout=900, check=False)
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["devices"] == 4
    # 8 envs over 4 devices: 2 per device; the parameters are replicated
    assert out["env_shards"] == 4 and out["env_shard_rows"] == 2 and out["params_replicated"]
    one, sharded = np.array(out["one"]), np.array(out["four_then_two"])
    assert len(one) == len(sharded) == 4
    # The same computation up to the order of float sums (all-reduces over devices). Adam turns rounding
    # noise into parameter differences of up to about lr per step where a gradient is near zero, so the
    # returns drift apart slowly: 1e-3 of the return after 4 epochs; a mis-sharded batch would be off by O(1).
    np.testing.assert_allclose(sharded, one, rtol=1e-3)


def test_devices_must_divide_envs():
    with pytest.raises(ValueError, match=r"run.num_envs \(10\) must be a multiple of run.devices \(4\)"):
        TrainConfig.preset("fast", num_envs=10, devices=4)
