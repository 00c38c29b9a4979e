"""Two patches to MJX's programs: the same computation, traced in a form XLA compiles better.

A fusion barrier between the levels of MJX's body-tree scans: XLA fuses each level of a kinematic chain into
the next and recomputes the parent's quaternion products inside every consumer, so the work grows steeply
with the chain's depth: on 2 CPU cores one physics step of the Jaco scene (batch of 2) took 0.24 s, nearly
all of it kinematics. An optimisation barrier after each level leaves the numbers unchanged and brings the
step to 2 ms.
Set MJX_ASSIST_FUSION_BARRIER=0 to measure without it (`python -m mjx_assist.studies.bench` reports both).

No scatter where the indices are known when tracing: the Jaco step held 242 scatters whose indices XLA
cannot tell are unique, 117 of them the segment sums that carry a body-tree scan up the tree (its index maps
are numpy arrays) and 110 the `jnp.insert` that builds each hinge joint's quaternion. On a GPU, XLA's
deterministic ops (run.deterministic_ops, the default) turn every such scatter into a sorted, serial form;
PPO-LPPO-adv's epoch took 62 % longer with them (next20), and these scatters are the suspects. Here the
segment sums are sums of static slices, in the order a scatter on the CPU adds them, and the quaternion is a
concatenation; with the env's own scatters marked unique (envs/feeding.py), a Jaco step holds 2 such scatters
of 263. The same sums: XLA fuses and rounds the changed program differently, by 1e-7 in the positions after
one step on the CPU, which this contact-rich scene then amplifies as it does any rounding change (another
device, another XLA). Set MJX_ASSIST_SCATTER_FREE=0 to trace MJX's own.
"""

from __future__ import annotations

import os

import jax
import jax.numpy as jnp
import numpy as np
from mujoco.mjx._src import math as mjx_math
from mujoco.mjx._src import scan

_original_nvmap = scan._nvmap
_original_axis_angle_to_quat = mjx_math.axis_angle_to_quat


def _nvmap_with_barrier(f, *args):
    y = _original_nvmap(f, *args)
    return y if y is None else jax.lax.optimization_barrier(y)


def static_segment_sum(data, segment_ids, num_segments, **kw):
    """jax.ops.segment_sum for segment ids known when tracing (a numpy array): each segment's rows added in
    their order onto zeros, as a scatter-add on the CPU adds them; other ids go to jax.ops.segment_sum."""
    if kw or not isinstance(segment_ids, np.ndarray) or segment_ids.ndim != 1:
        return jax.ops.segment_sum(data, segment_ids, num_segments, **kw)
    rows = []
    for j in range(num_segments):
        acc = jnp.zeros(data.shape[1:], data.dtype)
        for i in np.flatnonzero(segment_ids == j):
            acc = acc + data[int(i)]
        rows.append(acc)
    return jnp.stack(rows) if rows else jnp.zeros((0,) + data.shape[1:], data.dtype)


def axis_angle_to_quat(axis, angle):
    """MJX's quaternion of a rotation by `angle` about `axis`, without jnp.insert's scatter."""
    s, c = jnp.sin(angle * 0.5), jnp.cos(angle * 0.5)
    return jnp.concatenate([jnp.reshape(c, (1,)), axis * s])


class _Ops:
    segment_sum = staticmethod(static_segment_sum)

    def __getattr__(self, name):
        return getattr(jax.ops, name)


class _ScanJax:
    """`jax` as scan.py sees it: the same module but for jax.ops.segment_sum."""

    ops = _Ops()

    def __getattr__(self, name):
        return getattr(jax, name)


def apply() -> bool:
    """Install the barrier unless MJX_ASSIST_FUSION_BARRIER=0; returns whether it is installed."""
    if os.environ.get("MJX_ASSIST_FUSION_BARRIER", "1") == "0":
        scan._nvmap = _original_nvmap
        return False
    scan._nvmap = _nvmap_with_barrier
    return True


def apply_scatter_free(on: bool | None = None) -> bool:
    """Trace MJX's segment sums and hinge quaternions without scatters (default: unless
    MJX_ASSIST_SCATTER_FREE=0); returns whether they are. Affects programs traced afterwards."""
    on = os.environ.get("MJX_ASSIST_SCATTER_FREE", "1") != "0" if on is None else on
    scan.jax = _ScanJax() if on else jax
    mjx_math.axis_angle_to_quat = axis_angle_to_quat if on else _original_axis_angle_to_quat
    return on


APPLIED = apply()
SCATTER_FREE = apply_scatter_free()
