"""mjx_patch's scatter-free segment sums and hinge quaternions: the same values as MJX's own, and a Jaco step
and reset with no scatter left whose indices XLA cannot tell are unique but MJX's two (on a GPU the
deterministic ops serialise those)."""

from __future__ import annotations

import re

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.envs import mjx_patch
from mujoco.mjx._src import math as mjx_math
from mujoco.mjx._src import scan


def non_unique_scatters(text: str) -> int:
    ops = re.findall(r'"stablehlo\.scatter"\([^)]*\) <\{([^}]*)\}>', text)
    assert ops, "no scatter at all: the pattern no longer matches JAX's text"
    return sum("unique_indices = true" not in o for o in ops)


def test_static_segment_sums_are_the_scatters_sums():
    data = jax.random.normal(jax.random.PRNGKey(0), (4, 6, 3))  # a batch of 4, 6 rows
    ids = np.array([2, 0, 2, 3, 0, 2])  # segments 1 and 4 empty, segment 2 thrice
    ours = jax.jit(jax.vmap(lambda d: mjx_patch.static_segment_sum(d, ids, 5)))(data)
    theirs = jax.jit(jax.vmap(lambda d: jax.ops.segment_sum(d, ids, 5)))(data)
    np.testing.assert_allclose(ours, theirs, rtol=1e-6, atol=1e-7)
    assert ours.shape == (4, 5, 3) and not np.any(np.asarray(ours)[:, [1, 4]])
    assert "stablehlo.scatter" not in jax.jit(lambda d: mjx_patch.static_segment_sum(d, ids, 5)).lower(
        data[0]).as_text()
    traced = jax.jit(lambda d, i: mjx_patch.static_segment_sum(d, i, 5))(data[0], jnp.asarray(ids))
    np.testing.assert_allclose(traced, theirs[0], rtol=1e-6)  # traced ids: jax.ops.segment_sum's
    assert scan.jax.ops.segment_sum is mjx_patch.static_segment_sum and scan.jax.vmap is jax.vmap


def test_hinge_quaternions_are_mjx_s():
    axis = jax.random.normal(jax.random.PRNGKey(1), (16, 3))
    angle = jax.random.uniform(jax.random.PRNGKey(2), (16,), minval=-4.0, maxval=4.0)
    ours = jax.vmap(mjx_patch.axis_angle_to_quat)(axis, angle)
    np.testing.assert_allclose(ours, jax.vmap(mjx_patch._original_axis_angle_to_quat)(axis, angle), rtol=1e-6,
                               atol=1e-7)
    assert mjx_math.axis_angle_to_quat is mjx_patch.axis_angle_to_quat


def test_a_jaco_step_and_reset_hold_only_mjx_s_two_non_unique_scatters(jaco):
    """MJX's own step traced 234 (117 body-tree segment sums, 110 hinge quaternions, 8 of the env's own)."""
    state = jax.eval_shape(jaco.reset, jax.random.split(jax.random.PRNGKey(0), 2))
    assert non_unique_scatters(jaco.step.lower(state, jaco.zeros()).as_text()) <= 2
    assert non_unique_scatters(jaco.reset.lower(jax.random.split(jax.random.PRNGKey(0), 2)).as_text()) <= 2
