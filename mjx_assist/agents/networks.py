"""Flax modules of the learners: tanh MLPs, a Gaussian policy with a state-independent log-std, a value
function and the diagonal-Gaussian posterior q(z | s, a).

Initialisation (`scheme`): "spinning_up" draws every weight and bias from U(−1/√fan_in, 1/√fan_in), the
default of PyTorch's `nn.Linear`, which Spinning Up's PPO uses; "flax" is flax's default (lecun-normal
kernels, zero biases), which this project used before. `out_scale` multiplies the initial weights and
biases of the policy mean's output layer: a small value starts the policy near a zero mean action
(docs/results.md).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import distrax
import flax.linen as nn
import jax
import jax.numpy as jnp

INITS = ("spinning_up", "flax")


def _symmetric_uniform(bound: float):
    def init(key, shape, dtype=jnp.float32):
        return jax.random.uniform(key, shape, dtype, -bound, bound)

    return init


def _scaled(init, scale: float):
    return lambda key, shape, dtype=jnp.float32: scale * init(key, shape, dtype)


def dense(features: int, fan_in: int, init: str, scale: float = 1.0, dtype=None,
          gemm_bias: bool = False) -> nn.Dense:
    """A Dense layer initialised as `init` names, its initial weights and biases times `scale`; `dtype`: the
    dtype it computes in (its parameters stay float32); `gemm_bias`: its bias gradient as a matrix product
    (`Dense`)."""
    if init == "spinning_up":
        bound = 1.0 / fan_in**0.5
        kernel, bias = _symmetric_uniform(bound), _symmetric_uniform(bound)
    elif init == "flax":
        kernel, bias = nn.initializers.lecun_normal(), nn.initializers.zeros_init()
    else:
        raise ValueError(f"unknown init {init!r}; valid: {', '.join(INITS)}")
    return (Dense if gemm_bias else nn.Dense)(features, kernel_init=_scaled(kernel, scale),
                                              bias_init=_scaled(bias, scale), dtype=dtype)


@jax.custom_vjp
def _add_bias(y, bias):
    return y + bias


def _add_bias_fwd(y, bias):
    return y + bias, None


def _add_bias_bwd(_, g):
    # the bias gradient, a sum over every leading axis, as the product of g with a block of ones rather than a
    # reduction: on a GPU, XLA's column reduction over a batch of 4 096 rows was a third of a TD3 update's
    # kernel time (docs/benchmarks.md); 8 columns keep the product a matrix product, full float32
    rows = g.reshape(-1, g.shape[-1])
    ones = jnp.ones((rows.shape[0], 8), g.dtype)
    total = jax.lax.dot_general(rows, ones, (((0,), (0,)), ((), ())), precision=jax.lax.Precision.HIGHEST,
                                preferred_element_type=jnp.float32)
    return g, total[:, 0].astype(g.dtype)


_add_bias.defvjp(_add_bias_fwd, _add_bias_bwd)


class Dense(nn.Dense):
    """nn.Dense (the same parameters, names and function) whose bias gradient is a matrix product
    (td3.gemm_bias_grads). Named Dense so that its parameters are named as nn.Dense's."""

    @nn.compact
    def __call__(self, inputs):
        kernel = self.param("kernel", self.kernel_init, (jnp.shape(inputs)[-1], self.features), self.param_dtype)
        bias = self.param("bias", self.bias_init, (self.features,), self.param_dtype)
        inputs, kernel, bias = self.promote_dtype(inputs, kernel, bias, dtype=self.dtype)
        y = jax.lax.dot_general(inputs, kernel, (((inputs.ndim - 1,), (0,)), ((), ())), precision=self.precision)
        return _add_bias(y, bias)


class MLP(nn.Module):
    hidden: Sequence[int]
    out: int
    scheme: str = "spinning_up"  # the initialisation, one of INITS
    out_scale: float = 1.0

    @nn.compact
    def __call__(self, x):
        for h in self.hidden:
            x = nn.tanh(dense(h, x.shape[-1], self.scheme)(x))
        return dense(self.out, x.shape[-1], self.scheme, self.out_scale)(x)


class GaussianPolicy(nn.Module):
    """Returns (mean, log_std) of π(a | x); x is the observation, with z appended for LPPO."""

    hidden: Sequence[int]
    action_dim: int
    log_std_init: float
    scheme: str = "spinning_up"  # the initialisation, one of INITS
    out_scale: float = 1.0

    @nn.compact
    def __call__(self, x):
        mean = MLP(self.hidden, self.action_dim, self.scheme, self.out_scale)(x)
        log_std = self.param("log_std", nn.initializers.constant(self.log_std_init), (self.action_dim,))
        return mean, jnp.broadcast_to(log_std, mean.shape)


class Value(nn.Module):
    hidden: Sequence[int]
    scheme: str = "spinning_up"  # the initialisation, one of INITS

    @nn.compact
    def __call__(self, x):
        return MLP(self.hidden, 1, self.scheme)(x)[..., 0]


class Posterior(nn.Module):
    """q(z | s, a) as a diagonal Gaussian; returns (mean, log_std)."""

    hidden: Sequence[int]
    latent_dim: int
    scheme: str = "spinning_up"  # the initialisation, one of INITS

    @nn.compact
    def __call__(self, x):
        out = MLP(self.hidden, 2 * self.latent_dim, self.scheme)(x)
        mean, log_std = jnp.split(out, 2, axis=-1)
        # bounded so that the likelihood cannot blow up on a latent it has nearly memorised
        return mean, jnp.clip(log_std, -5.0, 2.0)


def gaussian_log_prob(x, mean, log_std):
    """Log density of a diagonal Gaussian, summed over the last axis."""
    return distrax.MultivariateNormalDiag(mean, jnp.exp(log_std)).log_prob(x)


# ------------------------------------------------------------------------------------------ TD3 / LTD3
# ReLU MLPs with PyTorch's default init, as Spinning Up's TD3 and the reference LTD3 have. With a latent
# (LTD3), z first passes through its own linear layer to min(obs_dim, embed_max) units and a ReLU, then
# joins the input, in the actor and in each twin critic. `dtype` (td3.compute_dtype): the dtype the layers
# compute in; parameters, their initial values and every output stay float32.


class ReluMLP(nn.Module):
    hidden: Sequence[int]
    out: int
    dtype: Any = None
    gemm_bias: bool = False

    @nn.compact
    def __call__(self, x):
        for h in self.hidden:
            x = nn.relu(dense(h, x.shape[-1], "spinning_up", dtype=self.dtype, gemm_bias=self.gemm_bias)(x))
        return dense(self.out, x.shape[-1], "spinning_up", dtype=self.dtype,
                     gemm_bias=self.gemm_bias)(x).astype(jnp.float32)


class LatentEmbed(nn.Module):
    """[obs, relu(W z + b)], or obs alone without a latent."""

    units: int
    dtype: Any = None
    gemm_bias: bool = False

    @nn.compact
    def __call__(self, obs, z):
        if not z.shape[-1]:
            return obs
        embedded = nn.relu(dense(self.units, z.shape[-1], "spinning_up", dtype=self.dtype,
                                 gemm_bias=self.gemm_bias)(z))
        return jnp.concatenate([obs.astype(embedded.dtype), embedded], axis=-1)


class DeterministicActor(nn.Module):
    """μ(s, z) = limit · tanh(MLP([s, embed(z)]))."""

    hidden: Sequence[int]
    action_dim: int
    embed_units: int
    limit: float = 1.0
    dtype: Any = None
    gemm_bias: bool = False

    @nn.compact
    def __call__(self, obs, z):
        x = LatentEmbed(self.embed_units, self.dtype, self.gemm_bias)(obs, z)
        return self.limit * jnp.tanh(ReluMLP(self.hidden, self.action_dim, self.dtype, self.gemm_bias)(x))


class Critic(nn.Module):
    """Q(s, a, z) = MLP([s, embed(z), a])."""

    hidden: Sequence[int]
    embed_units: int
    dtype: Any = None
    gemm_bias: bool = False

    @nn.compact
    def __call__(self, obs, action, z):
        x = LatentEmbed(self.embed_units, self.dtype, self.gemm_bias)(obs, z)
        x = jnp.concatenate([x, action.astype(x.dtype)], axis=-1)
        return ReluMLP(self.hidden, 1, self.dtype, self.gemm_bias)(x)[..., 0]


class TwinCritic(nn.Module):
    """(Q1, Q2)(s, a, z): two independent critics, each with its own latent embedding. `stacked`: the two as one
    critic over parameters stacked on a leading axis of 2 (independently initialised), so that each layer of
    both is one batched matrix product: half the critics' kernels, the same function of their parameters."""

    hidden: Sequence[int]
    embed_units: int
    dtype: Any = None
    stacked: bool = False
    gemm_bias: bool = False

    @nn.compact
    def __call__(self, obs, action, z):
        if self.stacked:
            both = nn.vmap(Critic, variable_axes={"params": 0}, split_rngs={"params": True}, in_axes=None,
                           out_axes=0, axis_size=2)(self.hidden, self.embed_units, self.dtype, self.gemm_bias,
                                                    name="critics")
            q = both(obs, action, z)
            return q[0], q[1]
        # not two Critic modules: these parameter names (and so every earlier seed's initial values and full
        # checkpoint) stay as they were
        qs = []
        for _ in range(2):
            x = LatentEmbed(self.embed_units, self.dtype, self.gemm_bias)(obs, z)
            x = jnp.concatenate([x, action.astype(x.dtype)], axis=-1)
            qs.append(ReluMLP(self.hidden, 1, self.dtype, self.gemm_bias)(x)[..., 0])
        return qs[0], qs[1]
