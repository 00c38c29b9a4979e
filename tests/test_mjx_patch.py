"""Scatters whose indices XLA cannot tell are unique, which on a GPU the deterministic ops serialise: mjx_patch's
scatter-free segment sums and hinge quaternions give MJX's values, a Jaco step and reset keep only MJX's two
such scatters, and a training epoch's own code (auto-resets, style redraws, replay inserts) none."""

from __future__ import annotations

import re

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from probe_env import ProbeEnv

from mjx_assist.config import TrainConfig
from mjx_assist.envs import mjx_patch
from mjx_assist.envs.wrappers import first_set
from mjx_assist.training import make_trainer
from mujoco.mjx._src import math as mjx_math
from mujoco.mjx._src import scan


def non_unique_scatters(text: str, some: bool = True) -> int:
    ops = re.findall(r'"stablehlo\.scatter"\([^)]*\) <\{([^}]*)\}>', text)
    assert ops or not some, "no scatter at all: the pattern no longer matches JAX's text"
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


def test_first_set_is_nonzero_with_distinct_fills():
    rng = np.random.default_rng(0)
    find = jax.jit(first_set, static_argnums=1)
    for n, size, p in [(1, 1, 1.0), (5, 3, 0.0), (17, 8, 0.3), (17, 3, 1.0), (64, 8, 0.1)]:
        mask = rng.random(n) < p
        found = np.nonzero(mask)[0][:size]
        want = np.concatenate([found, n + np.arange(size)[len(found):]])
        np.testing.assert_array_equal(find(jnp.asarray(mask), size), want)
    assert "stablehlo.scatter" not in find.lower(jnp.zeros(8, bool), 3).as_text()


@pytest.mark.parametrize("method", ["ppo-lppo-adv", "td3-ltd3-adv"])
def test_a_training_epoch_writes_only_at_indices_it_promises_unique(method):
    """The probe env has no MJX in it: every scatter of these epochs is the trainer's (a few envs, so resets and
    style redraws take their bounded loops; TD3 inserts into its replay ring)."""
    td3 = {"td3": {"hidden": (8, 8), "batch_size": 4, "replay_size": 64}} if method.startswith("td3") else {}
    cfg = TrainConfig.preset("fast", method=method, num_envs=4, steps_per_env=2, total_steps=64, **td3)
    trainer = make_trainer(cfg, ProbeEnv())
    text = trainer._epoch_jit.lower(trainer.init(0)).as_text()
    assert text.count('"stablehlo.scatter"') >= (3 if td3 else 2)  # the resets' and redraws' writes (and replay's)
    assert non_unique_scatters(text) == 0
