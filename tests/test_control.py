"""envs/control.py: the servo's inverse of the arm's inertia, and that the env step calls no batched LAPACK LU
(which hung a 2-core CPU at 3 480 envs: two of them at once, each waiting for the thread pool the other held)."""

from __future__ import annotations

import jax
import numpy as np
import pytest

from mjx_assist.envs.control import spd_inverse


@pytest.mark.parametrize("n", [1, 4, 7, 10])
def test_spd_inverse_matches_numpy(n):
    rng = np.random.default_rng(n)
    a = rng.normal(size=(n, n))
    m = (a @ a.T + 0.05 * np.eye(n)).astype(np.float32)  # as ill-conditioned as a light wrist's inertia
    got = np.asarray(jax.jit(spd_inverse)(m), np.float64)
    want = np.linalg.inv(m.astype(np.float64))
    np.testing.assert_allclose(got, want, rtol=2e-3, atol=2e-3 * np.abs(want).max())
    np.testing.assert_allclose(got @ m, np.eye(n), atol=1e-3)


def test_env_step_calls_no_lapack_lu(jaco):
    text = jaco.step.lower(jaco.start(), jaco.zeros()).as_text()
    assert "getrf" not in text  # LAPACK's LU: jnp.linalg.inv / solve on CPU
    assert "lapack" in text  # MJX's own factorisations are still there: the check reads the right program
