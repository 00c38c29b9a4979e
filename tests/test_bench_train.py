"""studies/bench_train.py on the probe task: the TD3 overrides reach the timed config, and env steps/s count
every vmapped seed."""

from __future__ import annotations

import pytest
from probe_env import ProbeEnv

from mjx_assist.studies import bench_train


def test_td3_overrides_and_seeds_reach_the_timed_run():
    cfg, compiled, carry, _ = bench_train.prepare("jaco", "td3-td3", "fast", 8, 4, 1, num_seeds=2,
                                                  td3={"batch_size": 16, "update_ratio": 0.25}, env=ProbeEnv())
    assert (cfg.run.num_seeds, cfg.td3.batch_size, cfg.updates_per_epoch) == (2, 16, 8)
    assert cfg.td3.replay_size == bench_train.TrainConfig.preset("fast", method="td3-td3").td3.replay_size
    sps, per_epoch = bench_train.measure(cfg, compiled, carry, 1, 1)
    assert sps == pytest.approx(2 * 8 * 4 / per_epoch)  # both seeds' 32 env steps per epoch
    # the PPO methods take no TD3 settings: the override is ignored for them
    ppo = bench_train.prepare("jaco", "ppo-ppo", "fast", 8, 4, 1, td3={"batch_size": 16}, env=ProbeEnv())[0]
    assert ppo.td3 == bench_train.TrainConfig.preset("fast", method="ppo-ppo").td3
