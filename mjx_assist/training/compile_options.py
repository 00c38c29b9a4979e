"""XLA options for a run's compiled programs.

On a GPU, XLA's autotuner times candidate kernels for each matrix product and fusion when it compiles, and keeps
the fastest; timing noise can make two processes keep different kernels, which round differently, so a seed
does not repeat in another process (next17 on an H200: TD3-TD3, TD3-LTD3-adv and PPO-LPPO-adv all parted in
epoch 1). With `xla_gpu_deterministic_ops` all three repeated bit for bit, as they did with autotuning off.
A CPU repeats without it, and gets no option (nor a different compilation-cache key).
"""

from __future__ import annotations

import jax

DETERMINISTIC = {"xla_gpu_deterministic_ops": True}


def compiler_options(deterministic: bool) -> dict | None:
    """jax.jit's `compiler_options` for a run's programs on JAX's default backend."""
    return dict(DETERMINISTIC) if deterministic and _default_platform() == "gpu" else None


def _default_platform() -> str:  # its own function: the tests report a GPU through it
    return jax.default_backend()
