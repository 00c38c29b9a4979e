"""Data parallelism over devices: the environments are sharded along a one-axis device mesh ("data"),
everything else (parameters, optimiser states, keys) is replicated.

The learners' losses are means over the whole batch, so once the batch is sharded XLA computes each
device's part and all-reduces the sums: the gradients are averaged across devices and every replica takes
the same step. The program is the single-device program with sharding annotations; results agree with a
single-device run of the same total batch up to the order of float sums.

Several hosts: start the same command on every host after `initialize_distributed` (JAX's own
`jax.distributed.initialize`); `jax.devices()` then lists every host's devices and the mesh spans them all.
Each host steps the environments of its own devices; only process 0 writes logs and the config, and orbax
writes each host's shards of a checkpoint.
"""

from __future__ import annotations

import jax
import numpy as np
from jax.sharding import Mesh, NamedSharding
from jax.sharding import PartitionSpec as P


def initialize_distributed(coordinator: str | None = None, num_processes: int | None = None,
                           process_id: int | None = None):
    """Join a multi-host run through jax.distributed.initialize. With no arguments JAX detects the cluster
    (Slurm, Open MPI, Kubernetes, TPU pods); otherwise name the coordinator ("host:port") and this process.
    CPU devices reach each other through gloo (GPUs use NCCL regardless)."""
    jax.config.update("jax_cpu_collectives_implementation", "gloo")
    jax.distributed.initialize(coordinator, num_processes, process_id)


def is_primary() -> bool:
    """Whether this process writes the run's logs and config (process 0 of a multi-host run)."""
    return jax.process_index() == 0


def barrier(name: str):
    """Wait for every process of a multi-host run (a no-op for one process)."""
    if jax.process_count() > 1:
        from jax.experimental import multihost_utils

        multihost_utils.sync_global_devices(name)


def replicated(mesh: Mesh) -> NamedSharding:
    return NamedSharding(mesh, P())


def make_mesh(devices: int) -> Mesh | None:
    """A mesh over the first `devices` visible devices of all hosts (0: all of them); None for a single
    device."""
    available = jax.devices()
    n = len(available) if devices == 0 else devices
    if n > len(available):
        raise ValueError(f"run.devices is {devices} but only {len(available)} devices are visible")
    return None if n == 1 else Mesh(np.array(available[:n]), ("data",))


def carry_shardings(mesh: Mesh, carry):
    """Shardings of a TrainCarry: the env batch [S·B, ...] and the per-env arrays [S, B, ...] of the rollout
    are split along the envs; the rest (the off-policy loop's replay buffers too) is replicated."""
    replicated = NamedSharding(mesh, P())
    env_axis0 = NamedSharding(mesh, P("data"))
    env_axis1 = NamedSharding(mesh, P(None, "data"))
    r = carry.rollout
    rollout = r.replace(
        env=jax.tree.map(lambda _: env_axis0, r.env),
        z=env_axis1,
        value_states=replicated,
        episode=jax.tree.map(lambda _: env_axis1, r.episode),
        counted=env_axis1,
        key=replicated,
    )
    return carry.replace(agents=jax.tree.map(lambda _: replicated, carry.agents), rollout=rollout,
                         epoch=replicated, stopped=replicated,
                         extra=jax.tree.map(lambda _: replicated, carry.extra))
