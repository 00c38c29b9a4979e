"""Both agents' TD3 updates as one vmapped program (td3.fused_agents): half the kernels of an update step.

The caregiver's and the receiver's networks differ only in their widths (observation, action, and for an LTD3
receiver its latent, the latent's embedding and the posterior), so each is padded with zeros to a common
learner's widths and the pair is stacked on a leading agent axis. Zero weights on zero-padded inputs and
outputs stay zero under the update: a padded input (observation, action, latent or embedding unit) is zero in
every sample, so its weights get no gradient; a padded output (an actor's action, an embedding unit, a
posterior's latent) is zero and reaches the next layer only through zero weights, so it gets none either
(ReLU's and tanh's value at 0 is 0); the target smoothing noise of a padded action is zero (drawn beforehand at
the agent's own width, as the unfused update draws it); and Adam moves no parameter whose gradients have all
been zero. An agent without a latent gets a zero latent, embedding and posterior: its posterior's estimate is
then 0 = z, so its information step has zero gradients and changes nothing. So the fused update is the two
separate updates, to float rounding, from the same states and draws (tests/test_td3.py).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from mjx_assist.agents.td3 import TD3Learner, TD3State

_INFO_METRICS = ("info_loss", "info_mse", "info_step")


def _fit(x, n: int, axis: int):
    """x cut or zero-padded to n along axis."""
    if x.shape[axis] >= n:
        return jax.lax.slice_in_dim(x, 0, n, axis=axis)
    pad = [(0, 0)] * x.ndim
    pad[axis] = (0, n - x.shape[axis])
    return jnp.pad(x, pad)


def _refit(x, axis: int, source: list[int], target: list[int]):
    """x's blocks along axis (sizes `source`, in order) each cut or zero-padded to its size in `target`."""
    starts = [sum(source[:i]) for i in range(len(source))]
    return jnp.concatenate([_fit(jax.lax.slice_in_dim(x, s, s + n, axis=axis), m, axis)
                            for s, n, m in zip(starts, source, target)], axis=axis)


def _blocks(path: tuple[str, ...], lrn: TD3Learner) -> dict[int, list[int]]:
    """{axis: block sizes} of one parameter (or optimiser moment) of `lrn`, on its axes that depend on the
    agent's widths; path: the dict keys from the network ("pi", "q" or "info") down to the leaf."""
    net, layer = path[0], path[-2]
    obs, act, latent = lrn.obs_dim, lrn.action_dim, lrn.latent_dim
    embed = lrn.pi_net.embed_units if latent else 0
    if any(k.startswith("LatentEmbed") for k in path):  # z -> embedding
        return {-2: [latent], -1: [embed]} if path[-1] == "kernel" else {-1: [embed]}
    last = f"Dense_{len(lrn.cfg.posterior_hidden if net == 'info' else lrn.cfg.hidden)}"
    inputs = {"pi": [obs, embed], "q": [obs, embed, act], "info": [obs, act]}[net]
    outputs = {"pi": [act], "q": [1], "info": [latent]}[net]
    out = {}
    if layer == "Dense_0" and path[-1] == "kernel":
        out[-2] = inputs
    if layer == last:
        out[-1] = outputs
    return out


def _resize_state(state: TD3State, source: TD3Learner, target: TD3Learner) -> TD3State:
    """One seed's state of `source`'s networks at `target`'s widths: each leaf's width-dependent blocks cut or
    zero-padded, and what `source` lacks (a latent's embedding, a posterior and its optimiser) zeros."""
    have = {jax.tree_util.keystr(p): x for p, x in jax.tree_util.tree_flatten_with_path(state)[0]}

    def leaf(path, shape):
        x = have.get(jax.tree_util.keystr(path))
        if x is None:
            return jnp.zeros(shape.shape, shape.dtype)
        keys = [k.key for k in path if isinstance(k, jax.tree_util.DictKey)]
        if x.shape == shape.shape or "params" not in keys:  # an optimiser's step count
            return x
        at = keys.index("params")
        net = ["pi", *keys[at:]] if at == 0 else keys[at - 1:]  # the average (no net key) is an actor
        src, tgt = _blocks(tuple(net), source), _blocks(tuple(net), target)
        for axis in src:
            x = _refit(x, axis, src[axis], tgt[axis])
        return x

    return jax.tree_util.tree_map_with_path(leaf, jax.eval_shape(target.init, jax.random.PRNGKey(0)))


class FusedUpdate:
    """Update i of both agents and every seed in one vmapped program over padded, stacked states."""

    def __init__(self, learners: dict, agents: tuple[str, ...]):
        self.learners, self.agents = learners, agents
        obs = max(lrn.obs_dim for lrn in learners.values())
        act = max(lrn.action_dim for lrn in learners.values())
        latent = max(lrn.latent_dim for lrn in learners.values())
        # its embedding's width, min(obs, embed_max), is at least every agent's
        self.padded = TD3Learner(obs, act, learners[agents[0]].cfg, latent_dim=latent)
        self._widths = {"obs": obs, "next_obs": obs, "action": act, "target_normal": act, "z": latent}

    def stack(self, states: dict) -> TD3State:
        """{agent: state [S, ...]} -> one padded state [A, S, ...] (agents in self.agents' order)."""
        padded = [jax.vmap(lambda s, a=a: _resize_state(s, self.learners[a], self.padded))(states[a])
                  for a in self.agents]
        return jax.tree.map(lambda *x: jnp.stack(x), *padded)

    def unstack(self, stacked: TD3State) -> dict:
        return {a: jax.vmap(lambda s, a=a: _resize_state(s, self.padded, self.learners[a]))(
                    jax.tree.map(lambda x, i=i: x[i], stacked))
                for i, a in enumerate(self.agents)}

    def pad(self, batch: dict, info_batch: dict) -> tuple[dict, dict]:
        """An update batch and information batch of one agent's transitions (leaves [..., N, width]) padded to
        the fused widths, the first with its target smoothing draws ("target_normal", at the agent's own width)."""
        return self.fit(batch), self.fit(info_batch)

    def fit(self, batch: dict) -> dict:
        """One agent's batch (leaves [..., width]) padded to the fused widths."""
        return {k: _fit(v, self._widths[k], -1) if k in self._widths else v for k, v in batch.items()}

    def __call__(self, stacked: TD3State, batches: dict, count, actor, info=None):
        """One update of the stacked state on {agent: (batch, info batch) [S, N, ...]} padded (`pad`). Returns the
        state and {agent: metrics [S]} (an agent without a latent reports no information step); `actor`, `info`:
        TD3Learner.update's."""
        both = jax.tree.map(lambda *x: jnp.stack(x), *(batches[a] for a in self.agents))
        one = lambda s, b: self.padded.update(s, b[0], b[1], None, count, actor, info)  # noqa: E731
        stacked, m = jax.vmap(jax.vmap(one))(stacked, both)
        out = {}
        for i, a in enumerate(self.agents):
            keep = [k for k in m if self.learners[a].latent_dim or k not in _INFO_METRICS]
            out[a] = {k: m[k][i] for k in keep}
        return stacked, out
