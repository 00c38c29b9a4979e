"""Agent-agnostic wrappers for batched training."""

from __future__ import annotations

import jax
import jax.numpy as jnp
from mujoco import mjx
from mujoco.mjx._src.types import tree_path_to_attr_str
from mujoco.mjx.warp.types import DATA_NON_VMAP, DataWarp


class BatchedAutoReset:
    """Steps a batch of envs and replaces each finished one with a fresh reset.

    The fresh resets are computed only on steps where some env is done (a real branch, not a select over
    both), and every reset draws new randomness from the finished state's own key. `max_resets`: with
    staggered starts and fixed-length episodes only a few envs finish on a step, and resets are computed
    for that many at a time (repeated while finished envs are left, should more finish); None resets the
    whole batch where any finished (envs that start together finish together)."""

    def __init__(self, env, max_resets: int | None = None):
        self.env = env
        self.max_resets = max_resets

    def reset(self, keys: jax.Array):
        _check_batch(self.env, keys.shape[0])
        return jax.vmap(self.env.reset)(keys)

    def step(self, state, action):
        return self.step_with_final(state, action)[0]

    def step_with_final(self, state, action):
        """(next state, stepped state): the second is the state the step reached, before any reset
        replaced it. Learners bootstrap their value targets from its observation where an episode was cut
        by the time limit, and read the finished episode's info (task success) from it."""
        _check_batch(self.env, state.done.shape[0])
        stepped = jax.vmap(self.env.step)(state, action)
        batch = stepped.done.shape[0]
        keys = jax.vmap(lambda k, t: jax.random.fold_in(k, t))(stepped.info["key"], stepped.info["step"])

        def reset_all(s):
            fresh = jax.vmap(self.env.reset)(keys)
            return _merge(lambda x, f: _where(s.done, f, x), s, fresh)

        def reset_some(s):
            # max_resets at a time, looping while any finished env is left: one traced copy of reset
            def body(carry):
                s, left = carry
                idx = first_set(left, self.max_resets)
                fresh = jax.vmap(self.env.reset)(keys[jnp.minimum(idx, batch - 1)])
                s = _merge(lambda x, f: x.at[idx].set(f, mode="drop", unique_indices=True), s, fresh)
                return s, left.at[idx].set(False, mode="drop", unique_indices=True)

            return jax.lax.while_loop(lambda c: jnp.any(c[1]), body, (s, s.done))[0]

        if self.max_resets is None or self.max_resets >= batch:
            state = jax.lax.cond(jnp.any(stepped.done), reset_all, lambda s: s, stepped)
        else:
            state = reset_some(stepped)
        # this step's reward, done and metrics stay (the learner needs them); the rest restarts
        state = state.replace(reward=stepped.reward, done=stepped.done, metrics=stepped.metrics)
        return state, stepped

    def __getattr__(self, name):
        return getattr(self.env, name)


def _check_batch(env, batch: int):
    """MuJoCo Warp's contact buffer holds `worlds` envs: a larger batch is refused before it runs (Warp flags
    the contacts it cannot store, but past its buffers a CPU run has also crashed)."""
    worlds = getattr(env, "worlds", None)
    if worlds is not None and batch > worlds:
        raise ValueError(f"a batch of {batch} envs exceeds the {worlds} this MuJoCo Warp env was sized for "
                         "(make_env(..., worlds=))")


def _merge(fn, stepped, fresh):
    """fn(stepped leaf, fresh leaf) over the per-env leaves of a batch of states. MuJoCo Warp's Data also
    holds arrays that all envs of one batched call share (its contact buffer and sizes, mjx's
    DATA_NON_VMAP): scratch that the next physics call rewrites, so the stepped batch's are kept, as
    mjx.Data.where does."""

    def merge(s, f):
        if isinstance(s, mjx.Data) and isinstance(s._impl, DataWarp):
            return jax.tree_util.tree_map_with_path(
                lambda path, a, b: a if tree_path_to_attr_str(path) in DATA_NON_VMAP else fn(a, b), s, f)
        return jax.tree.map(fn, s, f)

    return jax.tree.map(merge, stepped, fresh, is_leaf=lambda x: isinstance(x, mjx.Data))


def first_set(mask, size: int):
    """The indices of mask's first `size` True entries, the rest filled with len(mask), len(mask) + 1, ...:
    all distinct, and past the end, where a write with mode="drop" leaves them out. So the write can promise
    XLA unique indices (on a GPU its deterministic ops serialise a scatter without that promise:
    mjx_patch.py). jnp.nonzero's indices, found by a search of the running count instead of its scatter."""
    n = mask.shape[0]
    count = jnp.cumsum(mask.astype(jnp.int32))
    idx = jnp.searchsorted(count, jnp.arange(1, size + 1, dtype=jnp.int32), side="left").astype(jnp.int32)
    return jnp.where(idx >= n, n + jnp.arange(size, dtype=jnp.int32), idx)


def _where(done, a, b):
    return jnp.where(done.reshape(done.shape + (1,) * (a.ndim - 1)), a, b)
