"""Generalised advantage estimation and value targets, shared by every on-policy learner.

Arrays are time-major, [T, B]. `done[t]` marks that the episode ended after step t; because feeding
episodes only end by the 200-step time limit, the value after the last step is bootstrapped from
`final_values[t]` (the value of the final observation), not set to zero (Spinning Up's `finish_path`).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp


def gae(rewards, values, dones, final_values, bootstrap, gamma: float, lam: float):
    """Advantages and rewards-to-go targets.

    rewards, values, dones: [T, B]. final_values: [T, B], the value of the observation reached after step
    t (used where the episode ended at t, and for the last step of the batch). bootstrap: [B], the value
    of the observation after the batch's last step. Returns (advantages [T, B], value targets [T, B]).
    """
    next_values = jnp.concatenate([values[1:], bootstrap[None]], axis=0)
    next_values = jnp.where(dones, final_values, next_values)
    deltas = rewards + gamma * next_values - values

    def back(carry, x):
        delta, done = x
        carry = delta + gamma * lam * jnp.where(done, 0.0, carry)
        return carry, carry

    _, adv = jax.lax.scan(back, jnp.zeros_like(bootstrap), (deltas, dones), reverse=True)
    return adv, adv + values


def normalise(x, eps: float = 1e-8):
    return (x - x.mean()) / (x.std() + eps)
