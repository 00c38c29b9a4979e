"""Generalised advantage estimation and value targets, shared by every on-policy learner.

Arrays are time-major, [T, B]. `done[t]` marks that the episode ended after step t; because feeding
episodes only end by the 200-step time limit, the value after the last step is bootstrapped from
`final_values[t]` (the value of the final observation), not set to zero (Spinning Up's `finish_path`).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp


def _next_values(values, dones, final_values, bootstrap):
    next_values = jnp.concatenate([values[1:], bootstrap[None]], axis=0)
    return jnp.where(dones, final_values, next_values)


def gae(rewards, values, dones, final_values, bootstrap, gamma: float, lam: float):
    """GAE(λ) advantages [T, B].

    rewards, values, dones: [T, B]. final_values: [T, B], the value of the observation reached after step
    t (used where the episode ended at t). bootstrap: [B], the value of the observation after the batch's
    last step (an episode cut by the end of the batch).
    """
    deltas = rewards + gamma * _next_values(values, dones, final_values, bootstrap) - values

    def back(carry, x):
        delta, done = x
        carry = delta + gamma * lam * jnp.where(done, 0.0, carry)
        return carry, carry

    _, adv = jax.lax.scan(back, jnp.zeros_like(bootstrap), (deltas, dones), reverse=True)
    return adv


def rewards_to_go(rewards, dones, final_values, bootstrap, gamma: float):
    """Spinning Up's value targets [T, B]: discounted rewards-to-go, bootstrapped with the critic's value
    where an episode was truncated (by the time limit: `final_values`; by the batch end: `bootstrap`)."""

    def back(carry, x):
        reward, done, final = x
        carry = reward + gamma * jnp.where(done, final, carry)
        return carry, carry

    _, ret = jax.lax.scan(back, bootstrap, (rewards, dones, final_values), reverse=True)
    return ret


def normalise(x, eps: float = 1e-8):
    return (x - x.mean()) / (x.std() + eps)
