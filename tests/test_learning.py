"""Learning happens: on the probe task (tests/probe_env.py) the known optimum is a caregiver mean action of
0.5 in both dimensions (reward −|a − 0.5|²) and a still receiver; PPO and LPPO must get there. An advantage
off by one step, a wrong sign or a broken update would leave the policy where it started."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from probe_env import LENGTH, ProbeEnv

from mjx_assist.config import TrainConfig
from mjx_assist.training import Trainer

EPOCHS = 40


@pytest.mark.parametrize("method", ["ppo-ppo", "ppo-lppo"])
def test_learners_approach_the_probe_optimum(method):
    cfg = TrainConfig.preset("fast", method=method, num_envs=32, steps_per_env=LENGTH, num_seeds=2,
                             total_steps=32 * LENGTH * EPOCHS, log_every=EPOCHS, checkpoint_every=EPOCHS)
    trainer = Trainer(cfg, ProbeEnv())
    carry = trainer.init(0)
    obs = jnp.tile(jnp.array([[0.5, 0.0, 0.0]]), (2, 1, 1))  # [S, 1, o]
    mean = lambda c: jax.vmap(lambda p, o: trainer.learners["robot"].distribution(p, o, jnp.zeros((1, 0)))[0])(
        c.agents["robot"].params, obs)
    start = np.asarray(mean(carry))
    carry, metrics = trainer.run(carry, jnp.int32(EPOCHS))
    end = np.asarray(mean(carry))
    returns = np.asarray(metrics["train/episode_return"])  # [EPOCHS, S]
    assert np.abs(start).max() < 0.05  # the small policy output layer starts near a zero mean
    np.testing.assert_allclose(end, 0.5, atol=0.08)  # both seeds, both action dimensions
    # per step the reward is −|μ − 0.5|² − |σ|² − the receiver's effort: the mean's part is worth 5 per episode
    first, last = returns[0].mean(), returns[-1].mean()
    assert first < -10 and last > first + 4, (first, last)
    assert np.all(np.isfinite(returns)) and not np.any(np.asarray(metrics["train/stopped"]))
