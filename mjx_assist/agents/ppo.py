"""PPO with Spinning Up's semantics, and its latent-conditioned extension LPPO, as one learner.

Per epoch (`Learner.update`): for LPPO, first fit the posterior q(z | s, a) to the epoch's (s, a, z); then
up to `train_pi_iters` full-batch policy steps, stopped as soon as the approximate KL to the rollout policy
exceeds 1.5 × target_kl (checked before each step, as Spinning Up does); then `train_v_iters` value steps
on the rewards-to-go. Plain PPO is the case latent_dim = 0 (z is an empty array) and α = 0.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
import optax
from flax import struct

from mjx_assist.agents.networks import GaussianPolicy, Posterior, Value, gaussian_log_prob


@struct.dataclass
class AgentState:
    params: dict[str, Any]  # "pi", "v", and "q" for LPPO
    opt: dict[str, Any]  # optax state per part


def ppo_loss(policy_apply, pi_params, batch, clip_ratio: float):
    """Clipped surrogate loss of Spinning Up's PPO.

    batch: obs [N, o], z [N, d], action [N, a], logp [N] (rollout policy), adv [N] (normalised).
    Returns (loss, metrics) with the approximate KL E[logp_old − logp] and the clipped fraction.
    """
    mean, log_std = policy_apply(pi_params, _inputs(batch["obs"], batch["z"]))
    logp = gaussian_log_prob(batch["action"], mean, log_std)
    ratio = jnp.exp(logp - batch["logp"])
    clipped = jnp.clip(ratio, 1 - clip_ratio, 1 + clip_ratio) * batch["adv"]
    loss = -jnp.mean(jnp.minimum(ratio * batch["adv"], clipped))
    entropy = jnp.mean(jnp.sum(log_std + 0.5 * (1.0 + jnp.log(2 * jnp.pi)), axis=-1))
    metrics = {
        "kl": jnp.mean(batch["logp"] - logp),
        "clipfrac": jnp.mean(jnp.abs(ratio - 1) > clip_ratio),
        "entropy": entropy,
    }
    return loss, metrics


def mutual_information_term(policy_apply, posterior_apply, pi_params, q_params, batch, noise):
    """E[log q(z | s, ã)] with ã = μ(s, z) + σ ε, a reparameterised sample of the current policy.

    The stored rollout actions do not depend on the policy parameters, so log q of them would give the
    policy no gradient; sampling ã through the reparameterisation lets the gradient of the posterior's
    log-likelihood reach μ and σ. The posterior itself is held fixed here (it is fitted separately)."""
    mean, log_std = policy_apply(pi_params, _inputs(batch["obs"], batch["z"]))
    action = mean + jnp.exp(log_std) * noise
    q_mean, q_log_std = posterior_apply(jax.lax.stop_gradient(q_params), _inputs(batch["obs"], action))
    return jnp.mean(gaussian_log_prob(batch["z"], q_mean, q_log_std))


def posterior_loss(posterior_apply, q_params, batch):
    """Negative log-likelihood of the episode latents under q(z | s, a). batch: obs [N, o], action [N, a],
    z [N, d]. Returns (loss, metrics)."""
    mean, log_std = posterior_apply(q_params, _inputs(batch["obs"], batch["action"]))
    ll = jnp.mean(gaussian_log_prob(batch["z"], mean, log_std))
    return -ll, {"posterior_ll": ll}


def value_loss(value_apply, v_params, batch):
    """Mean squared error to the rewards-to-go. batch: obs [N, o], z [N, d], ret [N]."""
    v = value_apply(v_params, _inputs(batch["obs"], batch["z"]))
    return jnp.mean((v - batch["ret"]) ** 2), {}


def _inputs(obs, z):
    return jnp.concatenate([obs, z], axis=-1)


class Learner:
    """One agent's networks, optimisers and update. Static: build once, close over it in jitted code."""

    def __init__(self, obs_dim: int, action_dim: int, ppo, hidden, latent_dim: int = 0, latent=None):
        self.obs_dim, self.action_dim, self.latent_dim = obs_dim, action_dim, latent_dim
        self.ppo, self.latent = ppo, latent
        self.alpha = latent.alpha if latent_dim else 0.0
        self.pi_net = GaussianPolicy(tuple(hidden), action_dim, ppo.log_std_init, ppo.init, ppo.pi_out_scale)
        self.v_net = Value(tuple(hidden), ppo.init)
        self.opt = {"pi": optax.adam(ppo.pi_lr), "v": optax.adam(ppo.vf_lr)}
        if latent_dim:
            self.q_net = Posterior(tuple(latent.posterior_hidden), latent_dim, ppo.init)
            self.opt["q"] = optax.adam(latent.posterior_lr)

    # ---------------------------------------------------------------------------------------------- acting
    def init(self, key) -> AgentState:
        key_pi, key_v, key_q = jax.random.split(key, 3)
        x = jnp.zeros((1, self.obs_dim + self.latent_dim))
        params = {"pi": self.pi_net.init(key_pi, x), "v": self.v_net.init(key_v, x)}
        if self.latent_dim:
            params["q"] = self.q_net.init(key_q, jnp.zeros((1, self.obs_dim + self.action_dim)))
        return AgentState(params, {k: self.opt[k].init(p) for k, p in params.items()})

    @staticmethod
    def policy_params(state):
        """What a policies-only checkpoint keeps: every parameter (the value net and posterior are small)."""
        return state.params

    def distribution(self, params, obs, z):
        return self.pi_net.apply(params["pi"], _inputs(obs, z))

    def sample(self, params, obs, z, key):
        """(action, log-probability) drawn from π(· | obs, z)."""
        mean, log_std = self.distribution(params, obs, z)
        action = mean + jnp.exp(log_std) * jax.random.normal(key, mean.shape)
        return action, gaussian_log_prob(action, mean, log_std)

    def value(self, params, obs, z):
        return self.v_net.apply(params["v"], _inputs(obs, z))

    def posterior(self, params, obs, action):
        """(mean, log_std) of q(z | obs, action)."""
        return self.q_net.apply(params["q"], _inputs(obs, action))

    # ---------------------------------------------------------------------------------------------- update
    def update(self, state: AgentState, batch: dict, key) -> tuple[AgentState, dict]:
        """One epoch's update from a flat batch: obs [N, o], z [N, d], action [N, a], logp [N], adv [N]
        (normalised), ret [N]."""
        params, opt = dict(state.params), dict(state.opt)
        metrics = {}
        if self.latent_dim:
            params["q"], opt["q"], m = self._fit(
                "q", lambda q: posterior_loss(self.q_net.apply, q, batch), params["q"], opt["q"],
                self.latent.train_q_iters)
            metrics.update(m)
        params["pi"], opt["pi"], m = self._policy_steps(params, opt["pi"], batch, key)
        metrics.update(m)
        params["v"], opt["v"], m = self._fit(
            "v", lambda v: value_loss(self.v_net.apply, v, batch), params["v"], opt["v"], self.ppo.train_v_iters)
        metrics.update(m)
        return AgentState(params, opt), metrics

    def policy_loss(self, pi_params, q_params, batch, noise):
        """The PPO clipped loss minus α · E[log q(z | s, ã)] (LPPO). Returns (loss, metrics)."""
        loss, metrics = ppo_loss(self.pi_net.apply, pi_params, batch, self.ppo.clip_ratio)
        metrics["pi_loss"] = loss
        if self.alpha:
            mi = mutual_information_term(self.pi_net.apply, self.q_net.apply, pi_params, q_params, batch, noise)
            loss = loss - self.alpha * mi
            metrics["mi"] = mi
        return loss, metrics

    def _policy_steps(self, params, opt_state, batch, key):
        q_params = params.get("q")
        grad_fn = jax.grad(self.policy_loss, has_aux=True)
        kl_limit = 1.5 * self.ppo.target_kl

        def body(carry):
            i, _, pi, opt_s, _ = carry
            noise = jax.random.normal(jax.random.fold_in(key, i), batch["action"].shape)
            grads, m = grad_fn(pi, q_params, batch, noise)
            stop = m["kl"] > kl_limit
            updates, new_opt = self.opt["pi"].update(grads, opt_s)
            new_pi = optax.apply_updates(pi, updates)
            pi, opt_s = jax.tree.map(lambda old, new: jnp.where(stop, old, new), (pi, opt_s), (new_pi, new_opt))
            return i + jnp.where(stop, 0, 1), stop, pi, opt_s, m

        def cond(carry):
            i, stop = carry[:2]
            return (i < self.ppo.train_pi_iters) & ~stop

        noise0 = jax.random.normal(jax.random.fold_in(key, self.ppo.train_pi_iters), batch["action"].shape)
        _, first = self.policy_loss(params["pi"], q_params, batch, noise0)
        carry = (jnp.int32(0), jnp.bool_(False), params["pi"], opt_state, first)
        steps, stopped, pi, opt_state, last = jax.lax.while_loop(cond, body, carry)
        metrics = {
            "pi_loss": first["pi_loss"],
            "kl": last["kl"],
            "clipfrac": last["clipfrac"],
            "entropy": first["entropy"],
            "pi_iters": steps.astype(jnp.float32),
            "early_stop": stopped.astype(jnp.float32),
        }
        if self.alpha:
            metrics["mi"] = first["mi"]
        return pi, opt_state, metrics

    def _fit(self, part, loss_fn, p, opt_state, iters):
        grad_fn = jax.value_and_grad(loss_fn, has_aux=True)

        def body(carry, _):
            p, opt_state = carry
            (loss, aux), grads = grad_fn(p)
            updates, opt_state = self.opt[part].update(grads, opt_state)
            return (optax.apply_updates(p, updates), opt_state), (loss, aux)

        (p, opt_state), (losses, aux) = jax.lax.scan(body, (p, opt_state), None, length=iters)
        metrics = {f"{part}_loss": losses[0]}
        metrics.update({k: v[-1] for k, v in aux.items()})
        return p, opt_state, metrics
