"""XLA options for a run's compiled programs.

On a GPU, XLA's autotuner times candidate kernels for each matrix product and fusion when it compiles, and keeps
the fastest; timing noise can make two processes keep different kernels, which round differently, so a seed
does not repeat in another process (next17 on an H200: TD3-TD3, TD3-LTD3-adv and PPO-LPPO-adv all parted in
epoch 1). With `xla_gpu_deterministic_ops` all three repeated bit for bit, as they did with autotuning off.
Without it, a per-fusion autotuning cache that two processes share made both repeat too (next19), keeping the
autotuned kernels: `run.autotune_cache`, on one machine. With the autotuner off (`run.autotune` false) XLA
keeps its default kernels, the same in any process (TD3-TD3 repeated in next17, PPO-LPPO-adv and TD3-LTD3-adv
in short21), at a fraction of the deterministic ops' cost (next20, one H200: PPO-LPPO-adv's epoch 5.6 % longer
than autotuned, 62 % with the ops).
A CPU gets no option (nor a different compilation-cache key).
"""

from __future__ import annotations

import os

import jax

DETERMINISTIC = {"xla_gpu_deterministic_ops": True}
AUTOTUNE_CACHE = "xla_gpu_per_fusion_autotune_cache_dir"
UNTUNED = {"xla_gpu_autotune_level": 0}


def compiler_options(deterministic: bool, autotune_cache: str = "", autotune: bool = True) -> dict | None:
    """jax.jit's `compiler_options` for a run's programs on JAX's default backend: the deterministic ops, or the
    autotuner off (`autotune` false), or its choices kept in (and read from) the directory `autotune_cache`, or
    none."""
    if _default_platform() != "gpu":
        return None
    if deterministic:
        return dict(DETERMINISTIC)
    if not autotune:
        return dict(UNTUNED)
    if autotune_cache:
        path = os.path.abspath(os.path.expanduser(autotune_cache))
        os.makedirs(path, exist_ok=True)
        return {AUTOTUNE_CACHE: path}
    return None


def _default_platform() -> str:  # its own function: the tests report a GPU through it
    return jax.default_backend()
