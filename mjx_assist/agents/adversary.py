"""Style sampling for the latent-conditioned receiver: uniform, or adversarial (Osa & Harada).

With probability ε an episode's z is the candidate, among M drawn from U(−1, 1)^d, with the lowest mean
receiver value (1/N) Σ_{s ∈ B} V_r(s, z) over a batch B of recent receiver states; otherwise z ~ U(−1, 1)^d.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp


def uniform_latents(key, shape):
    return jax.random.uniform(key, shape, minval=-1.0, maxval=1.0)


def adversarial_latents(key, value_fn, states, num: int, latent_dim: int, candidates: int, epsilon: float):
    """[num, latent_dim] latents, each drawn independently.

    value_fn(states [N, o], z [N, d]) -> [N]; states: the batch B [N, o]. Each latent is, with probability
    epsilon, the argmin of the mean value over its own M = `candidates` uniform candidates."""
    key_u, key_c, key_pick = jax.random.split(key, 3)
    uniform = uniform_latents(key_u, (num, latent_dim))
    worst = worst_candidates(value_fn, states, uniform_latents(key_c, (num, candidates, latent_dim)))
    pick = jax.random.uniform(key_pick, (num, 1)) < epsilon
    return jnp.where(pick, worst, uniform)


def worst_candidates(value_fn, states, cands):
    """cands [num, M, d] -> [num, d]: per row, the candidate with the lowest mean value over states."""
    num, m, d = cands.shape
    mean_value = candidate_values(value_fn, states, cands.reshape(num * m, d)).reshape(num, m)
    return jnp.take_along_axis(cands, jnp.argmin(mean_value, axis=1)[:, None, None], axis=1)[:, 0]


def candidate_values(value_fn, states, cands):
    """Mean of value_fn over the state batch for each candidate: states [N, o], cands [K, d] -> [K]."""

    def mean_value(z):
        return value_fn(states, jnp.broadcast_to(z, (states.shape[0], z.shape[0]))).mean()

    return jax.lax.map(mean_value, cands, batch_size=min(4096, cands.shape[0]))
