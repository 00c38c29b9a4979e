"""Data parallelism over the devices of one host: the environments are sharded along a one-axis device
mesh ("data"), everything else (parameters, optimiser states, keys) is replicated.

The learners' losses are means over the whole batch, so once the batch is sharded XLA computes each
device's part and all-reduces the sums: the gradients are averaged across devices and every replica takes
the same step. The program is the single-device program with sharding annotations; results agree with a
single-device run of the same total batch up to the order of float sums.
"""

from __future__ import annotations

import jax
import numpy as np
from jax.sharding import Mesh, NamedSharding
from jax.sharding import PartitionSpec as P


def make_mesh(devices: int) -> Mesh | None:
    """A mesh over the first `devices` visible devices (0: all of them); None for a single device."""
    available = jax.devices()
    n = len(available) if devices == 0 else devices
    if n > len(available):
        raise ValueError(f"run.devices is {devices} but only {len(available)} devices are visible")
    return None if n == 1 else Mesh(np.array(available[:n]), ("data",))


def carry_shardings(mesh: Mesh, carry):
    """Shardings of a TrainCarry: the env batch [S·B, ...] and the per-env arrays [S, B, ...] of the rollout
    are split along the envs; the rest is replicated."""
    replicated = NamedSharding(mesh, P())
    env_axis0 = NamedSharding(mesh, P("data"))
    env_axis1 = NamedSharding(mesh, P(None, "data"))
    r = carry.rollout
    rollout = r.replace(
        env=jax.tree.map(lambda _: env_axis0, r.env),
        z=env_axis1,
        value_states=replicated,
        episode=jax.tree.map(lambda _: env_axis1, r.episode),
        key=replicated,
    )
    return carry.replace(agents=jax.tree.map(lambda _: replicated, carry.agents), rollout=rollout,
                         epoch=replicated)
