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


@pytest.mark.parametrize("robot", ["jaco", "pr2"])
def test_mass_blocks_are_the_dense_inertias_entries(robot):
    """envs/physics.py _csr_block: the servo's k x k blocks of the joint-space inertia, gathered from the lower
    triangle in MuJoCo's CSR layout (MuJoCo Warp's M, MJX-JAX's sparse M), are the dense matrix's entries bit
    for bit, the upper ones read across the diagonal. From C MuJoCo at a posed state, arm and head blocks."""
    import mujoco

    from mjx_assist.envs.physics import _csr_block
    from mjx_assist.envs.robots import HUMAN_JOINTS, ROBOT_JOINTS
    from mjx_assist.envs.scene import load_model

    mj = load_model(robot, "male")
    d = mujoco.MjData(mj)
    joints = [[mj.joint(n).id for n in names] for names in (ROBOT_JOINTS, HUMAN_JOINTS)]
    for ids in joints:  # off the zero pose, where more of the arm's couplings are nonzero
        d.qpos[mj.jnt_qposadr[ids]] = np.random.default_rng(len(ids)).uniform(-0.5, 0.5, len(ids))
    mujoco.mj_forward(mj, d)
    dense = np.zeros((mj.nv, mj.nv))
    mujoco.mj_fullM(mj, d, dense)
    csr = d.M.astype(np.float32)  # C MuJoCo's own lower triangle, in the layout Warp and MJX's sparse M share
    for ids in joints:
        dof = np.asarray(mj.jnt_dofadr[ids])
        block = np.asarray(jax.jit(lambda c: _csr_block(mj, c, dof))(csr))
        np.testing.assert_array_equal(block, dense[np.ix_(dof, dof)].astype(np.float32))
        assert np.all(np.diag(block) > 0) and np.count_nonzero(block - np.diag(np.diag(block))) > 0
