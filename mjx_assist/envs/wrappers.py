"""Agent-agnostic wrappers for batched training."""

from __future__ import annotations

import jax
import jax.numpy as jnp


class BatchedAutoReset:
    """Steps a batch of envs and replaces each finished one with a fresh reset.

    All envs of a training batch start together and episodes have a fixed length, so they finish on the
    same step: the fresh resets are computed only on steps where some env is done (a real branch, not a
    select over both), and every reset draws new randomness from the finished state's own key."""

    def __init__(self, env):
        self.env = env

    def reset(self, keys: jax.Array):
        return jax.vmap(self.env.reset)(keys)

    def step(self, state, action):
        return self.step_with_final(state, action)[0]

    def step_with_final(self, state, action):
        """(next state, stepped state): the second is the state the step reached, before any reset
        replaced it. Learners bootstrap their value targets from its observation where an episode was cut
        by the time limit, and read the finished episode's info (task success) from it."""
        state = jax.vmap(self.env.step)(state, action)
        stepped = state

        def reset_done(state):
            keys = jax.vmap(lambda k, t: jax.random.fold_in(k, t))(state.info["key"], state.info["step"])
            fresh = jax.vmap(self.env.reset)(keys)
            # Keep this step's reward, done and metrics (the learner needs them); restart the rest.
            mixed = jax.tree.map(lambda f, s: _where(state.done, f, s), fresh, state)
            return mixed.replace(reward=state.reward, done=state.done, metrics=state.metrics)

        return jax.lax.cond(jnp.any(state.done), reset_done, lambda s: s, state), stepped

    def __getattr__(self, name):
        return getattr(self.env, name)


def _where(done, a, b):
    return jnp.where(done.reshape(done.shape + (1,) * (a.ndim - 1)), a, b)
