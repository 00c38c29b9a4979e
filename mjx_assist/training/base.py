"""What the on-policy and off-policy loops share: the env batch with its partial auto-reset, staggered
starts, per-seed keys, the receiver's styles, the rollout, the NaN guard and the jitted epoch loop.

A subclass gives `_actors()` (how each agent acts in the rollout), `_init_agents(keys)` and `_epoch(carry)`.
`run(carry, n)` is one jitted function running n epochs in a `fori_loop`; its carry holds everything a run
needs, so that a run resumed from a checkpoint continues exactly as if it had not stopped.
"""

from __future__ import annotations

import functools
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

from mjx_assist.agents.methods import METHODS, make_learners
from mjx_assist.config import TrainConfig
from mjx_assist.envs import env_for
from mjx_assist.envs.wrappers import BatchedAutoReset
from mjx_assist.training import sharding
from mjx_assist.training.compile_options import compiler_options
from mjx_assist.training.rollout import (
    AGENTS,
    EPISODE_TERMS,
    RolloutCarry,
    make_latent_sampler,
    make_rollout,
    split_seeds,
)


@struct.dataclass
class TrainCarry:
    agents: dict[str, Any]  # learner state per agent, leaves [S, ...]; `.params` are what acts
    rollout: RolloutCarry
    epoch: jax.Array  # epochs done
    stopped: jax.Array  # [S] seeds whose update went non-finite once: they no longer update
    extra: Any = None  # a loop's own state (the off-policy loop's replay buffers)


class TrainerBase:
    """The compiled pieces of one configuration: `init(seed) -> carry`, `run(carry, n) -> (carry, metrics)`
    with metrics of shape [cfg.run.log_every, S] (the first n rows are this call's epochs)."""

    def __init__(self, cfg: TrainConfig, env=None):
        self.cfg = cfg
        if env is None:
            env = env_for(cfg.env, cfg.env_worlds)
        self.env = env
        self.method = METHODS[cfg.method]
        self.num_seeds, self.num_envs = cfg.run.num_seeds, cfg.run.num_envs
        # Staggered starts: env i of a seed begins at step i mod L of its first episode, so at most
        # ceil(B / L) episodes of a seed end on any step, and only that many resets and styles are drawn.
        length = self.env.episode_steps
        ends_per_step = -(-self.num_envs // length) if cfg.run.stagger_starts else None
        self.wrapped = BatchedAutoReset(self.env, None if ends_per_step is None else ends_per_step * self.num_seeds)
        self.learners = make_learners(cfg, self.env.obs_size, self.env.action_size)
        keys = self._metric_keys()  # an abstract env reset: a few seconds to trace, so once
        self.terms = tuple(k for k in EPISODE_TERMS if k in keys)
        self.sample_latents = make_latent_sampler(self.learners["human"], cfg.latent, self.method.adversarial)
        self.rollout = make_rollout(self.wrapped, self._actors(), self.sample_latents, self.num_seeds,
                                    cfg.run.steps_per_env, self.terms, ends_per_step)
        self.mesh = sharding.make_mesh(cfg.run.devices)
        # every program of the run, so that a seed repeats on a GPU (run.deterministic_ops, run.autotune,
        # run.autotune_cache)
        self.compiler_options = compiler_options(cfg.run.deterministic_ops, cfg.run.autotune_cache,
                                                 cfg.run.autotune)
        jit = functools.partial(jax.jit, compiler_options=self.compiler_options)
        self._reset = jit(jax.vmap(self.env.reset))
        self._env_keys_jit = jit(self._env_keys)
        # one epoch as its own jitted function: `_run` reads its metrics' shapes and then loops over it, and
        # jit's trace cache serves the second use (two traces of the env's step cost 10-20 s on a CPU); nested
        # in `run`, it compiles with run's options
        self._epoch_jit = jax.jit(self._epoch)
        self._compiled = None
        if self.mesh is None:
            self.shardings = None
            self._init_jit = jit(self._init)
            self.run = jit(self._run, donate_argnums=0)
        else:
            n = self.mesh.devices.size
            if self.num_envs % n:
                raise ValueError(f"run.num_envs ({self.num_envs}) must be a multiple of the {n} devices used")
            self.shardings = sharding.carry_shardings(self.mesh, jax.eval_shape(self._init, 0))
            self._init_jit = jit(self._init, out_shardings=self.shardings)
            # metrics replicated: every process (of several hosts) can read them
            self.run = jit(self._run, donate_argnums=0,
                           out_shardings=(self.shardings, sharding.replicated(self.mesh)))

    # ------------------------------------------------------------------------------- for the subclasses
    def _actors(self) -> dict:
        raise NotImplementedError

    def _init_extra(self, agents):
        return None

    def _epoch(self, carry: TrainCarry):
        raise NotImplementedError

    def _metric_keys(self):
        state = jax.eval_shape(self.env.reset, jax.random.PRNGKey(0))
        return set(state.metrics)

    def compiled_run(self, carry: TrainCarry):
        """`run` compiled for carries like this one, once per trainer (the epoch count is an argument)."""
        if self._compiled is None:
            self._compiled = self.run.lower(carry, np.int32(1)).compile()
        return self._compiled

    def policies(self, agents: dict) -> dict:
        """Each agent's parameters that a policies-only checkpoint keeps (`policy_params` of its learner),
        from a carry's agents or from a template of them."""
        return {a: self.learners[a].policy_params(s) for a, s in agents.items()}

    # ------------------------------------------------------------------------------------------------ init
    def init(self, seed) -> TrainCarry:
        if self.mesh is not None:  # one sharded program: its inputs are the same on every host
            return self._init_jit(seed)
        # The env reset is its own jitted program, the one the tests and benchmarks compile too, so that
        # the persistent compilation cache can serve it; the rest of the carry is built around it.
        env = self._reset(self._env_keys_jit(seed))
        return self._init_jit(seed, env)

    def _keys(self, seed):
        # seed i of base seed s: fold_in(PRNGKey(s), i), disjoint from every other base seed's
        seed_keys = jax.vmap(lambda i: jax.random.fold_in(jax.random.PRNGKey(seed), i))(jnp.arange(self.num_seeds))
        keys = jax.vmap(lambda k: jax.random.split(k, 5))(seed_keys)
        return tuple(keys[:, i] for i in range(5))

    def _env_keys(self, seed):
        k_env = self._keys(seed)[2]
        return jax.vmap(lambda k: jax.random.split(k, self.num_envs))(k_env).reshape(self.num_seeds * self.num_envs, -1)

    def _init(self, seed, env=None):
        S, B = self.num_seeds, self.num_envs
        k_robot, k_human, _, k_states, k_run = self._keys(seed)
        agents = {
            "robot": jax.vmap(self.learners["robot"].init)(k_robot),
            "human": jax.vmap(self.learners["human"].init)(k_human),
        }
        if env is None:
            env = self.wrapped.reset(self._env_keys(seed))
        start = jnp.zeros(S * B, jnp.int32)
        if self.cfg.run.stagger_starts:
            start = jnp.tile(jnp.arange(B, dtype=jnp.int32) % self.env.episode_steps, S)
            env = env.replace(info={**env.info, "step": start})
        obs_h = split_seeds(env.obs["human"], S)
        states = self._pick_states(k_states, obs_h.reshape(S, B, 1, -1))
        k_z, k_run = jax.vmap(jax.random.split, out_axes=1)(k_run)
        z = self.sample_latents(k_z, agents["human"].params, states, B)
        episode = {k: jnp.zeros((S, B)) for k in ("return", *self.terms)}
        rollout = RolloutCarry(env=env, z=z, value_states=states, episode=episode,
                               counted=split_seeds(start == 0, S), key=k_run)
        return TrainCarry(agents=agents, rollout=rollout, epoch=jnp.zeros((), jnp.int32),
                          stopped=jnp.zeros(S, bool), extra=self._init_extra(agents))

    def _pick_states(self, keys, obs):
        """[S, N, o]: N receiver observations drawn from obs [S, T, B, o] of each seed (the adversary's batch)."""
        n = self.cfg.latent.value_states

        def one(key, o):
            o = o.reshape(-1, o.shape[-1])
            return o[jax.random.randint(key, (n,), 0, o.shape[0])]

        return jax.vmap(one)(keys, obs)

    # ----------------------------------------------------------------------------------------------- epoch
    def _guard(self, carry: TrainCarry, agents: dict, metrics: dict):
        """NaN guard: a seed whose losses or new parameters are not all finite keeps its last good state and
        stops updating for good; its loss metrics read NaN from then on, so no mean over seeds hides it.
        Returns (agents, metrics, stopped)."""
        finite = _all_finite_per_seed((metrics, {a: agents[a].params for a in AGENTS}))
        stopped = carry.stopped | ~finite
        agents = {a: jax.tree.map(lambda new, old: _where_seed(stopped, old, new), agents[a], carry.agents[a])
                  for a in AGENTS}
        metrics = {k: jnp.where(stopped, jnp.nan, v) for k, v in metrics.items()}
        metrics["train/stopped"] = stopped.astype(jnp.float32)
        return agents, metrics, stopped

    def _episode_metrics(self, stats) -> dict:
        episodes = stats["episodes"]
        metrics = {"train/episodes": episodes, "perf/physics_overflow": stats["overflow"]}
        for k in ("return", "task_success", *self.terms):
            metrics[f"train/episode_{k}"] = jnp.where(episodes > 0, stats[k] / jnp.maximum(episodes, 1.0), jnp.nan)
        return metrics

    def _run(self, carry: TrainCarry, n):
        shapes = jax.eval_shape(self._epoch_jit, carry)[1]
        buffer = jax.tree.map(lambda s: jnp.full((self.cfg.run.log_every,) + s.shape, jnp.nan, s.dtype), shapes)

        def body(i, state):
            carry, buffer = state
            carry, metrics = self._epoch_jit(carry)
            buffer = jax.tree.map(lambda b, m: b.at[i].set(m), buffer, metrics)
            return carry, buffer

        return jax.lax.fori_loop(0, n, body, (carry, buffer))


def _all_finite_per_seed(tree) -> jax.Array:
    """[S]: whether every leaf (leading seed axis) of the tree is finite for each seed."""
    leaves = [jnp.isfinite(x).reshape(x.shape[0], -1).all(1) for x in jax.tree.leaves(tree) if x.size]
    return jnp.stack(leaves).all(0)


def _where_seed(mask, a, b):
    return jnp.where(mask.reshape(mask.shape + (1,) * (a.ndim - 1)), a, b)
