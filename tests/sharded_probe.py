"""Run by test_sharding.py in a fresh process with 4 host CPU devices: train the probe task on 1 and on 4
devices with the same total batch, resume the 4-device run on 2 devices, and print what to compare."""

from __future__ import annotations

import csv
import json
import os
import sys

os.environ["XLA_FLAGS"] = os.environ.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=4"

import jax
from probe_env import ProbeEnv

from mjx_assist.config import PPOConfig, TrainConfig
from mjx_assist.training import Trainer, train


def cfg(run_dir, devices, epochs):
    # No KL early stop and no adversary: a float-rounding difference could otherwise change how many steps an
    # epoch takes or which candidate style is the argmin, and the runs would part ways.
    return TrainConfig.preset("fast", method="ppo-lppo", ppo=PPOConfig(target_kl=1e3), num_envs=8,
                              steps_per_env=10, total_steps=80 * epochs, log_every=2, checkpoint_every=2,
                              devices=devices, run_dir=run_dir)


def returns(run_dir):
    with open(f"{run_dir}/metrics.csv") as f:
        return [float(r["train/episode_return"]) for r in csv.DictReader(f)]


base = sys.argv[1]
train(cfg(f"{base}/one", 1, 4), env=ProbeEnv())
trainer4 = Trainer(cfg(f"{base}/four", 4, 2), ProbeEnv())
env_leaf = jax.tree.leaves(trainer4.init(0).rollout.env)[0]
params_leaf = jax.tree.leaves(trainer4.init(0).agents)[0]
train(cfg(f"{base}/four", 4, 2), env=ProbeEnv())
train(cfg(f"{base}/four", 2, 4), env=ProbeEnv(), resume=True)  # the 4-device checkpoint, on 2 devices
print(json.dumps({
    "devices": len(jax.devices()),
    "env_shards": len(env_leaf.addressable_shards),
    "env_shard_rows": env_leaf.addressable_shards[0].data.shape[0],
    "params_replicated": params_leaf.sharding.is_fully_replicated,
    "one": returns(f"{base}/one"),
    "four_then_two": returns(f"{base}/four"),
}))
