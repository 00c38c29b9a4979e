"""Run by test_sharding.py in fresh processes on CPU host devices. Roles:

    sharded_probe.py single BASE          4 devices: the probe task on 1 device (BASE/one) and on 4 devices
                                          (BASE/four), the 4-device run resumed on 2; prints what to compare
    sharded_probe.py host BASE I PORT     process I of 2 (2 devices each) of a jax.distributed run over all
                                          4 devices (BASE/hosts), half the epochs
    sharded_probe.py resume BASE          1 device: the two-host run resumed to the end
"""

from __future__ import annotations

import csv
import json
import os
import sys

role, base = sys.argv[1], sys.argv[2]
count = {"single": 4, "host": 2, "resume": 1}[role]
os.environ["XLA_FLAGS"] = os.environ.get("XLA_FLAGS", "") + f" --xla_force_host_platform_device_count={count}"

import jax
from probe_env import ProbeEnv

from mjx_assist.config import PPOConfig, TrainConfig
from mjx_assist.training import Trainer, sharding, train

EPOCHS = 4


def cfg(run_dir, devices, epochs):
    # No KL early stop and no adversary: a float-rounding difference could otherwise change how many steps an
    # epoch takes or which candidate style is the argmin, and the runs would part ways.
    return TrainConfig.preset("fast", method="ppo-lppo", ppo=PPOConfig(target_kl=1e3), num_envs=8,
                              steps_per_env=10, total_steps=80 * epochs, log_every=2, checkpoint_every=2,
                              devices=devices, run_dir=run_dir)


def returns(run_dir):
    with open(f"{run_dir}/metrics.csv") as f:
        return [float(r["train/episode_return"]) for r in csv.DictReader(f)]


def layout(trainer):
    carry = trainer.init(0)
    env_leaf, params_leaf = jax.tree.leaves(carry.rollout.env)[0], jax.tree.leaves(carry.agents)[0]
    return {"devices": len(jax.devices()), "processes": jax.process_count(),
            "env_shards": len(env_leaf.addressable_shards), "env_shard_rows": env_leaf.addressable_shards[0].data.shape[0],
            "params_replicated": params_leaf.sharding.is_fully_replicated}


if role == "single":
    train(cfg(f"{base}/one", 1, EPOCHS), env=ProbeEnv())
    out = layout(Trainer(cfg(f"{base}/four", 4, EPOCHS // 2), ProbeEnv()))
    train(cfg(f"{base}/four", 4, EPOCHS // 2), env=ProbeEnv())
    train(cfg(f"{base}/four", 2, EPOCHS), env=ProbeEnv(), resume=True)  # the 4-device checkpoint, on 2 devices
    out.update(one=returns(f"{base}/one"), four_then_two=returns(f"{base}/four"))
elif role == "host":
    sharding.initialize_distributed(f"localhost:{sys.argv[4]}", num_processes=2, process_id=int(sys.argv[3]))
    out = layout(Trainer(cfg(f"{base}/hosts", 0, EPOCHS // 2), ProbeEnv()))
    train(cfg(f"{base}/hosts", 0, EPOCHS // 2), env=ProbeEnv())
    out["process"] = jax.process_index()
else:
    train(cfg(f"{base}/hosts", 1, EPOCHS), env=ProbeEnv(), resume=True)  # written by 2 hosts, read by one
    out = {"hosts_then_one": returns(f"{base}/hosts")}
print(json.dumps(out))
