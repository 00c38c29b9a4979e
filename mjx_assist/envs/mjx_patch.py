"""A fusion barrier between the levels of MJX's body-tree scans.

XLA fuses each level of a kinematic chain into the next and recomputes the parent's quaternion products
inside every consumer, so the work grows steeply with the chain's depth: on 2 CPU cores one physics step
of the Jaco scene (batch of 2) took 0.24 s, nearly all of it kinematics. An optimisation barrier after each
level leaves the numbers unchanged and brings the step to 2 ms.
Set MJX_ASSIST_FUSION_BARRIER=0 to measure without it (`python -m mjx_assist.studies.bench` reports both).
"""

from __future__ import annotations

import os

import jax
from mujoco.mjx._src import scan

_original_nvmap = scan._nvmap


def _nvmap_with_barrier(f, *args):
    y = _original_nvmap(f, *args)
    return y if y is None else jax.lax.optimization_barrier(y)


def apply() -> bool:
    """Install the barrier unless MJX_ASSIST_FUSION_BARRIER=0; returns whether it is installed."""
    if os.environ.get("MJX_ASSIST_FUSION_BARRIER", "1") == "0":
        scan._nvmap = _original_nvmap
        return False
    scan._nvmap = _nvmap_with_barrier
    return True


APPLIED = apply()
