"""The clone probe's least-squares fit, on a problem with a known answer (no env: the env side of the probe is
the feeder and rollout code that test_feeder and test_env cover)."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.clone_probe import fit, to_sincos


def test_fit_recovers_a_smooth_map_and_generalises():
    kx, kf = jax.random.split(jax.random.PRNGKey(0))
    x = jax.random.uniform(kx, (600, 3), minval=-1.0, maxval=1.0)
    y = jnp.stack([jnp.sin(2 * x[:, 0]) * x[:, 1], x[:, 2] ** 2 - x[:, 0]], axis=1)
    predict = fit(x[:400], y[:400], kf, steps=1500, lr=3e-3)
    held_out = float(jnp.mean((predict(x[400:]) - y[400:]) ** 2))
    assert held_out < 0.01 * float(jnp.var(y)), held_out  # a fit, not the mean
    untrained = fit(x[:400], y[:400], kf, steps=1)
    assert float(jnp.mean((untrained(x[400:]) - y[400:]) ** 2)) > 10 * held_out


def test_to_sincos_replaces_only_the_angles():
    obs = jnp.arange(12.0).reshape(1, 12) / 4
    out = np.asarray(to_sincos(obs, slice(3, 6)))
    assert out.shape == (1, 15)
    np.testing.assert_array_equal(out[0, :3], np.asarray(obs[0, :3]))
    np.testing.assert_allclose(out[0, 3:6], np.sin(np.asarray(obs[0, 3:6])), rtol=1e-6)
    np.testing.assert_allclose(out[0, 6:9], np.cos(np.asarray(obs[0, 3:6])), rtol=1e-6)
    np.testing.assert_array_equal(out[0, 9:], np.asarray(obs[0, 6:]))
