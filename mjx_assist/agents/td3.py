"""TD3 with Spinning Up's semantics, and its latent-conditioned extension LTD3, as one learner.

One gradient update (`TD3Learner.update`), on a batch drawn from the replay buffer:
1. the twin critics regress on y = r + γ (1 − terminal) min_i Q_targ,i(s', ã', z), where
   ã' = clip(μ_targ(s', z) + clip(ε, −c, c), −1, 1), ε ~ N(0, target_noise²) (target policy smoothing);
2. every `policy_delay`-th update the actor ascends Q1(s, μ(s, z), z) with the updated critics, and then
   every target moves by polyak averaging;
3. LTD3 only, every `info_every`-th update, on a second batch: one optimiser step over the actor and the
   posterior together lowers the information loss mean_b w_b ‖q(s_b, μ(s_b, z_b)) − z_b‖² / d, where the
   weights w = exp(Q − max Q) / mean(exp(Q − max Q)), clipped to [1 − clip, 1 + clip], favour samples the
   target critics value highly (Q: their min at (s, μ(s, z), z)). The information term is not in the reward.
Plain TD3 is the case latent_dim = 0. Which update counts as the delayed one is decided by the loop's
update counter, shared by every seed, so the skipped steps are real branches under the seeds' vmap.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
import optax
from flax import struct

from mjx_assist.agents.networks import DeterministicActor, ReluMLP, TwinCritic

ACTION_LIMIT = 1.0  # both agents' action spaces are Box[-1, 1]^n


@struct.dataclass
class TD3State:
    params: dict[str, Any]  # "pi", "q" (twin critics), and "info" (the posterior) for LTD3
    target: dict[str, Any]  # "pi", "q"
    opt: dict[str, Any]  # optax state: "pi", "q", and "info" (over the actor and the posterior together)
    average: Any = None  # td3.average_polyak > 0: the slow average of the actor's iterates (never acts)


def info_weights(min_q, clip: float):
    """Per-sample weights of LTD3's information loss: exp(Q − max Q) normalised to mean 1, clipped to
    [1 − clip, 1 + clip]."""
    e = jnp.exp(min_q - jnp.max(min_q))
    return jnp.clip(e / jnp.mean(e), 1.0 - clip, 1.0 + clip)


def smoothed_target_action(target_action, key, noise: float, noise_clip: float, normal=None):
    """Target policy smoothing: the target actor's action plus clipped Gaussian noise, clipped to the limits.
    `normal`: the standard normal draws to scale (default: drawn from `key`; fused updates draw them beforehand,
    at each agent's own width)."""
    normal = jax.random.normal(key, target_action.shape) if normal is None else normal
    eps = jnp.clip(noise * normal, -noise_clip, noise_clip)
    return jnp.clip(target_action + eps, -ACTION_LIMIT, ACTION_LIMIT)


class TD3Learner:
    """One agent's networks, optimisers and update. Static: build once, close over it in jitted code."""

    def __init__(self, obs_dim: int, action_dim: int, td3, latent_dim: int = 0):
        self.obs_dim, self.action_dim, self.latent_dim = obs_dim, action_dim, latent_dim
        self.cfg = td3
        embed = min(obs_dim, td3.embed_max)
        dtype = None if td3.compute_dtype == "float32" else jnp.dtype(td3.compute_dtype)
        gemm = td3.gemm_bias_grads
        self.pi_net = DeterministicActor(tuple(td3.hidden), action_dim, embed, ACTION_LIMIT, dtype, gemm)
        self.q_net = TwinCritic(tuple(td3.hidden), embed, dtype, td3.stacked_critics, gemm)
        self.opt = {"pi": optax.adam(td3.pi_lr), "q": optax.adam(td3.q_lr)}
        if latent_dim:
            self.info_net = ReluMLP(tuple(td3.posterior_hidden), latent_dim, dtype, gemm)
            self.opt["info"] = optax.adam(td3.info_lr, b1=td3.info_b1)

    # ---------------------------------------------------------------------------------------------- acting
    def init(self, key) -> TD3State:
        key_pi, key_q, key_info = jax.random.split(key, 3)
        obs, z = jnp.zeros((1, self.obs_dim)), jnp.zeros((1, self.latent_dim))
        action = jnp.zeros((1, self.action_dim))
        params = {"pi": self.pi_net.init(key_pi, obs, z), "q": self.q_net.init(key_q, obs, action, z)}
        opt = {"pi": self.opt["pi"].init(params["pi"]), "q": self.opt["q"].init(params["q"])}
        if self.latent_dim:
            params["info"] = self.info_net.init(key_info, jnp.zeros((1, self.obs_dim + self.action_dim)))
            opt["info"] = self.opt["info"].init(self._info_part(params))
        average = params["pi"] if self.cfg.average_polyak > 0 else None
        return TD3State(params=params, target={"pi": params["pi"], "q": params["q"]}, opt=opt, average=average)

    @staticmethod
    def policy_params(state):
        """What a policies-only checkpoint keeps: the actor, which acting and evaluation read, LTD3's
        posterior (which reads styles off behaviour) and, if kept, the average of the actor ("pi_average").
        The twin critics, half or more of the parameters, live in the full checkpoints only; without them a
        5-seed run's policies are small enough to keep in git."""
        out = {k: v for k, v in state.params.items() if k in ("pi", "info")}
        if state.average is not None:
            out["pi_average"] = state.average
        return out

    def mean_action(self, params, obs, z):
        return self.pi_net.apply(params["pi"], obs, z)

    def distribution(self, params, obs, z):
        """(μ(s, z), log of the exploration noise's std): the interface evaluation shares with PPO, whose
        deterministic episodes take the mean."""
        mean = self.mean_action(params, obs, z)
        return mean, jnp.full_like(mean, jnp.log(max(self.cfg.act_noise, 1e-6)))

    def explore(self, params, obs, z, key, random):
        """Uniform random actions while `random` (the start steps), else μ(s, z) plus Gaussian noise, clipped."""
        key_u, key_n = jax.random.split(key)
        uniform = jax.random.uniform(key_u, obs.shape[:-1] + (self.action_dim,), minval=-ACTION_LIMIT,
                                     maxval=ACTION_LIMIT)
        noisy = self.mean_action(params, obs, z) + self.cfg.act_noise * jax.random.normal(key_n, uniform.shape)
        return jnp.where(random, uniform, jnp.clip(noisy, -ACTION_LIMIT, ACTION_LIMIT))

    def value(self, params, obs, z):
        """V(s, z) = min_i Q_i(s, μ(s, z), z): the adversary's value of a style."""
        q1, q2 = self.q_net.apply(params["q"], obs, self.mean_action(params, obs, z), z)
        return jnp.minimum(q1, q2)

    def posterior(self, params, obs, action):
        """LTD3's estimate of z from (s, a)."""
        return self.info_net.apply(params["info"], jnp.concatenate([obs, action], axis=-1))

    # ---------------------------------------------------------------------------------------------- losses
    def critic_loss(self, q_params, target, batch, key):
        """batch: obs, action, reward, next_obs, terminal, z (leaves [N, ...]), and optionally target_normal, the
        smoothing noise's standard normal draws (then `key` is not used). Returns (loss, metrics)."""
        c = self.cfg
        next_action = smoothed_target_action(self.pi_net.apply(target["pi"], batch["next_obs"], batch["z"]), key,
                                             c.target_noise, c.noise_clip, batch.get("target_normal"))
        q1_t, q2_t = self.q_net.apply(target["q"], batch["next_obs"], next_action, batch["z"])
        y = batch["reward"] + c.gamma * (1.0 - batch["terminal"]) * jnp.minimum(q1_t, q2_t)
        y = jax.lax.stop_gradient(y)
        q1, q2 = self.q_net.apply(q_params, batch["obs"], batch["action"], batch["z"])
        loss = jnp.mean((q1 - y) ** 2) + jnp.mean((q2 - y) ** 2)
        return loss, {"q_mean": jnp.mean(q1)}

    def actor_loss(self, pi_params, q_params, batch):
        q1, _ = self.q_net.apply(q_params, batch["obs"], self.pi_net.apply(pi_params, batch["obs"], batch["z"]),
                                 batch["z"])
        return -jnp.mean(q1)

    def info_loss(self, part, target_q, batch):
        """LTD3's weighted regression of z on (s, μ(s, z)); part: {"pi", "info"}. Returns (loss, metrics)."""
        action = self.pi_net.apply(part["pi"], batch["obs"], batch["z"])
        z_hat = self.info_net.apply(part["info"], jnp.concatenate([batch["obs"], action], axis=-1))
        q1, q2 = self.q_net.apply(target_q, batch["obs"], action, batch["z"])
        w = jax.lax.stop_gradient(info_weights(jnp.minimum(q1, q2), self.cfg.info_weight_clip))
        err = jnp.mean((z_hat - batch["z"]) ** 2, axis=-1)
        return jnp.mean(w * err), {"info_mse": jnp.mean(err)}

    # ---------------------------------------------------------------------------------------------- update
    def update(self, state: TD3State, batch: dict, info_batch: dict, key, count,
               actor: bool | None = None, info: bool | None = None) -> tuple[TD3State, dict]:
        """Gradient update number `count` (0, 1, ...; the same for every seed) on a batch of transitions;
        `info_batch` feeds LTD3's information step. `actor`: whether this update makes the delayed actor step,
        when the caller knows it from the update's place (no branch in the program); None: decided from
        `count` by a branch; `info` the same for LTD3's information step. Returns the new state and this update's
        metrics (an actor or information step that did not run reports zero loss and a zero step flag)."""
        c = self.cfg
        params, opt = dict(state.params), dict(state.opt)
        (q_loss, m), grads = jax.value_and_grad(self.critic_loss, has_aux=True)(params["q"], state.target, batch, key)
        params["q"], opt["q"] = _step(self.opt["q"], grads, params["q"], opt["q"])
        metrics = {"q_loss": q_loss, **m}

        def actor_step(operand):
            params, opt, target, average = operand
            loss, grads = jax.value_and_grad(self.actor_loss)(params["pi"], params["q"], batch)
            pi, pi_opt = _step(self.opt["pi"], grads, params["pi"], opt["pi"])
            params, opt = {**params, "pi": pi}, {**opt, "pi": pi_opt}
            target = jax.tree.map(lambda t, p: c.polyak * t + (1.0 - c.polyak) * p, target,
                                  {"pi": params["pi"], "q": params["q"]})
            if average is not None:
                average = jax.tree.map(lambda a, p: c.average_polyak * a + (1.0 - c.average_polyak) * p, average,
                                       params["pi"])
            return (params, opt, target, average), loss

        operand = (params, opt, state.target, state.average)
        if actor is None:
            do_actor = count % c.policy_delay == 0
            (params, opt, target, average), pi_loss = jax.lax.cond(
                do_actor, actor_step, lambda o: (o, jnp.zeros(())), operand)
        else:
            do_actor = jnp.asarray(actor)
            (params, opt, target, average), pi_loss = actor_step(operand) if actor else (operand, jnp.zeros(()))
        metrics.update(pi_loss=pi_loss, pi_step=do_actor.astype(jnp.float32))

        if self.latent_dim:
            def info_step(operand):  # the actor's and posterior's parameters and their Adam state
                part, opt_info = operand
                (loss, m), grads = jax.value_and_grad(self.info_loss, has_aux=True)(part, target["q"], info_batch)
                return _step(self.opt["info"], grads, part, opt_info), (loss, m["info_mse"])

            skip = lambda o: (o, (jnp.zeros(()), jnp.zeros(())))  # noqa: E731
            operand = (self._info_part(params), opt["info"])
            if info is None:
                do_info = count % c.info_every == 0
                (part, opt["info"]), (info_loss, info_mse) = jax.lax.cond(do_info, info_step, skip, operand)
            else:
                do_info = jnp.asarray(info)
                (part, opt["info"]), (info_loss, info_mse) = (info_step if info else skip)(operand)
            params.update(part)
            metrics.update(info_loss=info_loss, info_mse=info_mse, info_step=do_info.astype(jnp.float32))
        return TD3State(params=params, target=target, opt=opt, average=average), metrics

    @staticmethod
    def _info_part(params):
        return {"pi": params["pi"], "info": params["info"]}


def _step(optimiser, grads, params, opt_state):
    updates, opt_state = optimiser.update(grads, opt_state, params)
    return optax.apply_updates(params, updates), opt_state
