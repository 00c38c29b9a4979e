"""A ring-buffer replay memory as a pytree, for the off-policy learners' jitted loop.

Our own rather than flashbax's: flashbax's buffers are shaped [add batch, time] and sample by row and
time index, made for trajectory batches of a fixed width; here an epoch inserts one flat block of T × B
transitions per seed and TD3 samples transitions uniformly, which is an index ring and a `randint`. As a
plain dataclass of arrays it lives in the training carry, is vmapped over seeds, checkpointed with the rest
of the carry (a resumed run continues with the same buffer) and placed by the carry's shardings.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from flax import struct


@struct.dataclass
class Replay:
    data: dict  # leaves [C, ...]
    pos: jax.Array  # where the next transition goes
    size: jax.Array  # how many are stored (at most C)

    @property
    def capacity(self) -> int:
        return jax.tree.leaves(self.data)[0].shape[0]


def empty(example: dict, capacity: int) -> Replay:
    """A buffer for `capacity` transitions shaped like `example` (leaves of one transition, any dtype)."""
    data = jax.tree.map(lambda x: jnp.zeros((capacity,) + jnp.shape(x), jnp.asarray(x).dtype), example)
    return Replay(data=data, pos=jnp.zeros((), jnp.int32), size=jnp.zeros((), jnp.int32))


def add(buf: Replay, batch: dict) -> Replay:
    """Insert a block of N ≤ C transitions (leaves [N, ...]), overwriting the oldest once full."""
    n, cap = jax.tree.leaves(batch)[0].shape[0], buf.capacity
    if n > cap:
        raise ValueError(f"cannot insert {n} transitions at once into a replay buffer of {cap}")
    idx = (buf.pos + jnp.arange(n)) % cap
    # n consecutive slots of a ring of cap >= n: distinct, which XLA cannot see (on a GPU its deterministic ops
    # would otherwise serialise the write: envs/mjx_patch.py)
    data = jax.tree.map(lambda d, x: d.at[idx].set(x.astype(d.dtype), unique_indices=True), buf.data, batch)
    return Replay(data=data, pos=(buf.pos + n) % cap, size=jnp.minimum(buf.size + n, cap))


def sample_slots(buf: Replay, key, n: int) -> jax.Array:
    """The slots of n transitions drawn uniformly, with replacement, from those stored (the buffer must hold
    some): drawn apart from `take`, so that a loop of updates can draw all its slots at once beforehand."""
    return jax.random.randint(key, (n,), 0, jnp.maximum(buf.size, 1))


def take(buf: Replay, slots) -> dict:
    return jax.tree.map(lambda d: d[slots], buf.data)


def sample(buf: Replay, key, n: int) -> dict:
    """n transitions drawn uniformly, with replacement, from those stored (the buffer must hold some)."""
    return take(buf, sample_slots(buf, key, n))
