"""The probes of docs/results.md: the clone probe's least-squares fit on a problem with a known answer, and
the warm start's placing of the clone in a training carry. No MJX: the env side of the probes is the feeder
and rollout code that test_feeder and test_env cover."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from mjx_assist.studies.clone_probe import fit, to_sincos


def test_fit_recovers_a_smooth_map_and_generalises():
    kx, kf = jax.random.split(jax.random.PRNGKey(0))
    x = jax.random.uniform(kx, (600, 3), minval=-1.0, maxval=1.0)
    y = jnp.stack([jnp.sin(2 * x[:, 0]) * x[:, 1], x[:, 2] ** 2 - x[:, 0]], axis=1)
    predict, params = fit(x[:400], y[:400], kf, steps=1500, lr=3e-3)
    held_out = float(jnp.mean((predict(x[400:]) - y[400:]) ** 2))
    assert held_out < 0.01 * float(jnp.var(y)), held_out  # a fit, not the mean
    assert params["params"]["Dense_0"]["kernel"].shape == (3, 64)  # the tree a policy's MLP_0 takes
    untrained, _ = fit(x[:400], y[:400], kf, steps=1)
    assert float(jnp.mean((untrained(x[400:]) - y[400:]) ** 2)) > 10 * held_out


def test_to_sincos_replaces_only_the_angles():
    obs = jnp.arange(12.0).reshape(1, 12) / 4
    out = np.asarray(to_sincos(obs, slice(3, 6)))
    assert out.shape == (1, 15)
    np.testing.assert_array_equal(out[0, :3], np.asarray(obs[0, :3]))
    np.testing.assert_allclose(out[0, 3:6], np.sin(np.asarray(obs[0, 3:6])), rtol=1e-6)
    np.testing.assert_allclose(out[0, 6:9], np.cos(np.asarray(obs[0, 3:6])), rtol=1e-6)
    np.testing.assert_array_equal(out[0, 9:], np.asarray(obs[0, 6:]))


def test_warm_start_puts_the_clone_in_the_caregivers_policy_mean():
    """warm_start_probe.with_clone: every seed's caregiver mean becomes the clone; its log-std, its value
    function and the receiver stay as initialised; a clone of another input size is refused."""
    from probe_env import ProbeEnv

    from mjx_assist.config import TrainConfig
    from mjx_assist.studies.warm_start_probe import with_clone
    from mjx_assist.training import Trainer

    cfg = TrainConfig.preset("fast", method="ppo-ppo", num_envs=4, steps_per_env=10, total_steps=40, num_seeds=2)
    trainer = Trainer(cfg, ProbeEnv())
    carry = trainer.init(0)
    kx, kf = jax.random.split(jax.random.PRNGKey(1))
    x = jax.random.normal(kx, (50, 3))
    predict, params = fit(x, jnp.tanh(x[:, :2] * 2.0), kf, steps=50)
    warm = with_clone(jax.tree.map(jnp.copy, carry), params)
    before, after = carry.agents["robot"].params, warm.agents["robot"].params
    for seed in range(2):
        p = jax.tree.map(lambda a, s=seed: a[s], after)
        mean, _ = trainer.learners["robot"].distribution(p, x[:5], jnp.zeros((5, 0)))
        np.testing.assert_allclose(np.asarray(mean), np.asarray(predict(x[:5])), atol=1e-5)
    old = jax.tree.map(lambda a: a[0], before)
    mean_old, _ = trainer.learners["robot"].distribution(old, x[:5], jnp.zeros((5, 0)))
    assert np.abs(np.asarray(mean_old) - np.asarray(predict(x[:5]))).max() > 0.1  # it did change
    same = lambda a, b: all(np.array_equal(u, v) for u, v in zip(jax.tree.leaves(a), jax.tree.leaves(b)))
    assert same(after["v"], before["v"]) and same(after["pi"]["params"]["log_std"], before["pi"]["params"]["log_std"])
    assert same(warm.agents["human"].params, carry.agents["human"].params)
    _, wrong = fit(jnp.zeros((4, 5)), jnp.zeros((4, 2)), kf, steps=1)
    with pytest.raises(ValueError, match="does not match the caregiver's policy network"):
        with_clone(carry, wrong)


@pytest.mark.parametrize("module, args, message", [
    ("clone_probe", ["--robot", "kuka"], "unknown robot 'kuka'; valid: pr2, jaco, baxter, sawyer"),
    ("clone_probe", ["--demos", "1"], "--demos must be at least 2"),
    ("warm_start_probe", ["--method", "sac"], "unknown method 'sac'; valid: ppo-ppo, ppo-lppo, ppo-lppo-adv"),
    ("warm_start_probe", ["--epochs", "0"], "--epochs, --demos and --fit-steps must be at least 1"),
])
def test_probe_clis_refuse_bad_input_in_one_line(module, args, message, capsys):
    import importlib

    with pytest.raises(SystemExit) as stop:
        importlib.import_module(f"mjx_assist.studies.{module}").main(args)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
