"""Flax modules of the learners: tanh MLPs, a Gaussian policy with a state-independent log-std, a value
function and the diagonal-Gaussian posterior q(z | s, a)."""

from __future__ import annotations

from collections.abc import Sequence

import distrax
import flax.linen as nn
import jax.numpy as jnp


class MLP(nn.Module):
    hidden: Sequence[int]
    out: int

    @nn.compact
    def __call__(self, x):
        for h in self.hidden:
            x = nn.tanh(nn.Dense(h)(x))
        return nn.Dense(self.out)(x)


class GaussianPolicy(nn.Module):
    """Returns (mean, log_std) of π(a | x); x is the observation, with z appended for LPPO."""

    hidden: Sequence[int]
    action_dim: int
    log_std_init: float

    @nn.compact
    def __call__(self, x):
        mean = MLP(self.hidden, self.action_dim)(x)
        log_std = self.param("log_std", nn.initializers.constant(self.log_std_init), (self.action_dim,))
        return mean, jnp.broadcast_to(log_std, mean.shape)


class Value(nn.Module):
    hidden: Sequence[int]

    @nn.compact
    def __call__(self, x):
        return MLP(self.hidden, 1)(x)[..., 0]


class Posterior(nn.Module):
    """q(z | s, a) as a diagonal Gaussian; returns (mean, log_std)."""

    hidden: Sequence[int]
    latent_dim: int

    @nn.compact
    def __call__(self, x):
        out = MLP(self.hidden, 2 * self.latent_dim)(x)
        mean, log_std = jnp.split(out, 2, axis=-1)
        # bounded so that the likelihood cannot blow up on a latent it has nearly memorised
        return mean, jnp.clip(log_std, -5.0, 2.0)


def gaussian_log_prob(x, mean, log_std):
    """Log density of a diagonal Gaussian, summed over the last axis."""
    return distrax.MultivariateNormalDiag(mean, jnp.exp(log_std)).log_prob(x)
