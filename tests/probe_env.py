"""A tiny two-agent task with the feeding env's interface, for testing the learners without MJX.

Each episode lasts 10 steps. The shared reward asks the caregiver for the action (0.5, ..., 0.5) and charges
the receiver a small cost for moving, so the reward alone gives the receiver no reason to act differently
for different latents; only LPPO's mutual-information term does.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from mjx_assist.envs.feeding import FeedingState

LENGTH = 10


class ProbeEnv:
    episode_steps = LENGTH
    def __init__(self):
        self.obs_size = {"robot": 3, "human": 3}
        self.action_size = {"robot": 2, "human": 2}

    def reset(self, key):
        info = {"step": jnp.zeros((), jnp.int32), "key": key, "task_success": jnp.zeros(())}
        metrics = {"distance": jnp.zeros(()), "action": jnp.zeros(())}
        return FeedingState(jnp.zeros(()), self._obs(key, 0), jnp.zeros(()), jnp.zeros((), bool), metrics, info)

    def step(self, state, action):
        step = state.info["step"] + 1
        distance = -jnp.sum((action["robot"] - 0.5) ** 2)
        effort = -0.05 * jnp.sum(action["human"] ** 2)
        info = {**state.info, "step": step, "task_success": (distance > -0.1).astype(jnp.float32)}
        metrics = {"distance": distance, "action": effort}
        return FeedingState(state.data, self._obs(state.info["key"], step), distance + effort, step >= LENGTH,
                            metrics, info)

    def _obs(self, key, step):
        noise = 0.1 * jax.random.normal(jax.random.fold_in(key, step), (2,))
        o = jnp.concatenate([jnp.full((1,), step / LENGTH), noise])
        return {"robot": o, "human": o}
