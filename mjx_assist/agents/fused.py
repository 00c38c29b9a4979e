"""Both agents' TD3 updates as one vmapped program (td3.fused_agents): half the kernels of an update step.

The caregiver's and the receiver's networks differ only in their input and output widths (observation and
action sizes), so each is padded with zeros to the wider of the two and the pair is stacked on a leading
agent axis. Zero weights on zero-padded inputs and outputs stay zero under TD3's update: a padded input
(observation or action) is zero in every sample, so its weights get no gradient; a padded actor output is
tanh(0) = 0 and reaches the critic only through its zero weights, so it gets none either; the target
smoothing noise of a padded action is zero (drawn beforehand at the agent's own width, as the unfused update
draws it); and Adam moves no parameter whose gradients have all been zero. So the fused update is the two
separate updates, to float rounding, from the same states and draws (tests/test_td3.py). Plain TD3 only: a
latent's embedding would need padding of its own.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from mjx_assist.agents import replay
from mjx_assist.agents.td3 import TD3Learner, TD3State


def widths(learners: dict) -> tuple[int, int]:
    """The padded (observation, action) widths: the larger of the agents'."""
    return (max(lrn.obs_dim for lrn in learners.values()), max(lrn.action_dim for lrn in learners.values()))


def _fit(x, n: int, axis: int):
    """x cut or zero-padded to n along axis."""
    if x.shape[axis] >= n:
        return jax.lax.slice_in_dim(x, 0, n, axis=axis)
    pad = [(0, 0)] * x.ndim
    pad[axis] = (0, n - x.shape[axis])
    return jnp.pad(x, pad)


def _resize(x, shape, critic: bool, obs: tuple[int, int], act: tuple[int, int]):
    """One parameter (or optimiser moment) of an agent's network at another agent's widths: obs and act are
    (from, to). An actor's differing axis is its input (observation) or output (action) and grows or shrinks at
    its end; a critic's is its input [observation, action], whose two blocks each do."""
    if x.shape == tuple(shape):
        return x
    axis = next(i for i, (a, b) in enumerate(zip(x.shape, shape)) if a != b)
    if not critic:
        return _fit(x, shape[axis], axis)
    (o_from, o_to), (a_from, a_to) = obs, act
    obs_block = jax.lax.slice_in_dim(x, 0, o_from, axis=axis)
    act_block = jax.lax.slice_in_dim(x, o_from, o_from + a_from, axis=axis)
    return jnp.concatenate([_fit(obs_block, o_to, axis), _fit(act_block, a_to, axis)], axis=axis)


def _resize_state(state: TD3State, source: TD3Learner, target: TD3Learner) -> TD3State:
    """One seed's state of `source`'s networks in `target`'s widths (padding or its inverse)."""
    shapes = jax.eval_shape(target.init, jax.random.PRNGKey(0))
    obs, act = (source.obs_dim, target.obs_dim), (source.action_dim, target.action_dim)

    def tree(t, s, critic):
        return jax.tree.map(lambda x, sh: _resize(x, sh.shape, critic, obs, act), t, s)

    def nets(d, s):  # {"pi": ..., "q": ...}: the actor's and the critics' parameters or optimiser states
        return {k: tree(v, s[k], k == "q") for k, v in d.items()}

    average = None if state.average is None else tree(state.average, shapes.average, False)
    return TD3State(params=nets(state.params, shapes.params), target=nets(state.target, shapes.target),
                    opt=nets(state.opt, shapes.opt), average=average)


class FusedUpdate:
    """Update i of both agents and every seed in one vmapped program over padded, stacked states."""

    def __init__(self, learners: dict, agents: tuple[str, ...]):
        if any(lrn.latent_dim for lrn in learners.values()):
            raise ValueError("td3.fused_agents fuses plain TD3 learners only (no latent)")
        self.learners, self.agents = learners, agents
        obs, act = widths(learners)
        self.padded = TD3Learner(obs, act, learners[agents[0]].cfg)

    def stack(self, states: dict) -> TD3State:
        """{agent: state [S, ...]} -> one padded state [A, S, ...] (agents in self.agents' order)."""
        padded = [jax.vmap(lambda s, a=a: _resize_state(s, self.learners[a], self.padded))(states[a])
                  for a in self.agents]
        return jax.tree.map(lambda *x: jnp.stack(x), *padded)

    def unstack(self, stacked: TD3State) -> dict:
        return {a: jax.vmap(lambda s, a=a: _resize_state(s, self.padded, self.learners[a]))(
                    jax.tree.map(lambda x, i=i: x[i], stacked))
                for i, a in enumerate(self.agents)}

    def batch(self, agent: str, buffer, key, n: int) -> dict:
        """One seed's batch of `agent`'s transitions, drawn as the unfused update draws it (the same key split),
        with its target smoothing draws, padded to the fused widths."""
        lrn = self.learners[agent]
        k_batch, _, k_update = jax.random.split(key, 3)
        b = replay.sample(buffer, k_batch, n)
        b["target_normal"] = jax.random.normal(k_update, (n, lrn.action_dim))
        obs, act = self.padded.obs_dim, self.padded.action_dim
        widths_of = {"obs": obs, "next_obs": obs, "action": act, "target_normal": act}
        return {k: _fit(v, widths_of[k], -1) if k in widths_of else v for k, v in b.items()}

    def __call__(self, stacked: TD3State, batches: dict, count, actor):
        """One update of the stacked state on {agent: batch [S, N, ...]}; returns the state and
        {agent: metrics [S]}."""
        batch = jax.tree.map(lambda *x: jnp.stack(x), *(batches[a] for a in self.agents))
        one = lambda s, b: self.padded.update(s, b, b, None, count, actor)  # noqa: E731 (no latent: no info batch)
        stacked, m = jax.vmap(jax.vmap(one))(stacked, batch)
        return stacked, {a: jax.tree.map(lambda x, i=i: x[i], m) for i, a in enumerate(self.agents)}
