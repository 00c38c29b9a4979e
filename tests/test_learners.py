"""The learners on hand-made data: PPO's loss and KL early stop, the posterior, the adversary."""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from mjx_assist.agents.adversary import adversarial_latents, worst_candidates
from mjx_assist.agents.ppo import Learner, posterior_loss, ppo_loss
from mjx_assist.config import LatentConfig, PPOConfig


def linear_policy(params, x):
    mean = x @ params["w"]
    return mean, jnp.broadcast_to(params["log_std"], mean.shape)


def normal_logp(a, mean, log_std):
    return np.sum(-0.5 * ((a - mean) / np.exp(log_std)) ** 2 - log_std - 0.5 * np.log(2 * np.pi), axis=-1)


def test_ppo_loss_matches_hand_computation():
    rng = np.random.default_rng(0)
    n, o, a = 64, 3, 2
    obs, action = rng.normal(size=(n, o)), rng.normal(size=(n, a))
    params = {"w": rng.normal(size=(o, a)) * 0.3, "log_std": np.array([-0.5, -0.2])}
    mean = obs @ params["w"]
    logp_new = normal_logp(action, mean, params["log_std"])
    logp_old = logp_new + rng.normal(scale=0.3, size=n)  # ratios spread on both sides of the clip range
    adv = rng.normal(size=n)
    batch = {"obs": obs, "z": np.zeros((n, 0)), "action": action, "logp": logp_old, "adv": adv}
    loss, m = ppo_loss(linear_policy, params, batch, clip_ratio=0.2)
    ratio = np.exp(logp_new - logp_old)
    expected = -np.mean(np.minimum(ratio * adv, np.clip(ratio, 0.8, 1.2) * adv))
    assert float(loss) == pytest.approx(expected, rel=1e-5)
    assert float(m["kl"]) == pytest.approx(np.mean(logp_old - logp_new), rel=1e-5)
    assert float(m["clipfrac"]) == pytest.approx(np.mean(np.abs(ratio - 1) > 0.2))
    assert 0 < float(m["clipfrac"]) < 1


def make_batch(learner, params, n=256, seed=1):
    rng = np.random.default_rng(seed)
    obs = jnp.asarray(rng.normal(size=(n, learner.obs_dim)), jnp.float32)
    z = jnp.asarray(rng.uniform(-1, 1, size=(n, learner.latent_dim)), jnp.float32)
    action, logp = learner.sample(params, obs, z, jax.random.PRNGKey(seed))
    adv = jnp.asarray(rng.normal(size=n), jnp.float32)
    return {"obs": obs, "z": z, "action": action, "logp": logp, "adv": adv, "ret": adv}


def test_kl_early_stop_follows_spinning_up_loop():
    # a large step size drives the KL past 1.5 × target_kl within a few of the 80 allowed steps
    ppo = PPOConfig(pi_lr=3e-2, target_kl=0.01)
    learner = Learner(4, 2, ppo, (16, 16))
    state = learner.init(jax.random.PRNGKey(0))
    batch = make_batch(learner, state.params)
    pi, info = jax.jit(lambda p, b: learner._policy_steps(p, learner.opt["pi"].init(p["pi"]), b,
                                                          jax.random.PRNGKey(3))[::2])(state.params, batch)

    # Spinning Up's loop, written out: check the KL before each step and break once it exceeds the limit
    p, opt = state.params["pi"], learner.opt["pi"].init(state.params["pi"])
    steps = 0
    for i in range(ppo.train_pi_iters):
        noise = jax.random.normal(jax.random.fold_in(jax.random.PRNGKey(3), i), batch["action"].shape)
        grads, m = jax.grad(learner.policy_loss, has_aux=True)(p, None, batch, noise)
        if m["kl"] > 1.5 * ppo.target_kl:
            break
        updates, opt = learner.opt["pi"].update(grads, opt)
        p = jax.tree.map(lambda x, u: x + u, p, updates)
        steps += 1
    assert 0 < steps < ppo.train_pi_iters
    assert int(info["pi_iters"]) == steps and float(info["early_stop"]) == 1.0
    for x, y in zip(jax.tree.leaves(pi), jax.tree.leaves(p)):
        np.testing.assert_allclose(np.asarray(x), np.asarray(y), rtol=1e-4, atol=1e-6)


def test_no_early_stop_under_a_loose_target():
    ppo = PPOConfig(pi_lr=1e-4, target_kl=10.0, train_pi_iters=30)
    learner = Learner(4, 2, ppo, (16, 16))
    state = learner.init(jax.random.PRNGKey(0))
    new, metrics = jax.jit(learner.update)(state, make_batch(learner, state.params), jax.random.PRNGKey(1))
    assert int(metrics["pi_iters"]) == 30 and float(metrics["early_stop"]) == 0.0
    moved = [float(jnp.abs(a - b).max()) for a, b in zip(jax.tree.leaves(new.params["pi"]),
                                                         jax.tree.leaves(state.params["pi"]))]
    assert min(moved) > 1e-4  # every layer of the policy moved


def test_posterior_recovers_latent_on_synthetic_problem():
    # actions carry z (plus state-dependent parts); the posterior must learn to read z back
    latent = LatentConfig(posterior_lr=1e-2, train_q_iters=400)
    learner = Learner(3, 2, PPOConfig(), (16,), latent_dim=2, latent=latent)
    params = learner.init(jax.random.PRNGKey(0)).params
    rng = np.random.default_rng(0)
    n = 1024
    z = rng.uniform(-1, 1, size=(n, 2))
    obs = rng.normal(size=(n, 3))
    action = np.stack([z[:, 0] + 0.5 * obs[:, 0], z[:, 1] - 0.3 * obs[:, 1]], -1) + 0.05 * rng.normal(size=(n, 2))
    batch = {k: jnp.asarray(v, jnp.float32) for k, v in (("obs", obs), ("z", z), ("action", action))}

    def rms(q):
        mean, _ = learner.q_net.apply(q, jnp.concatenate([batch["obs"], batch["action"]], -1))
        return float(jnp.sqrt(jnp.mean((mean - batch["z"]) ** 2)))

    before = rms(params["q"])
    q, _, m = jax.jit(lambda q, o: learner._fit("q", lambda p: posterior_loss(learner.q_net.apply, p, batch), q, o,
                                                latent.train_q_iters))(params["q"], learner.opt["q"].init(params["q"]))
    assert before > 0.4  # an untrained posterior does not know z
    assert rms(q) < 0.1  # noise 0.05 and the state parts are recoverable
    assert float(m["posterior_ll"]) > 1.0


def test_worst_candidate_is_argmin_of_mean_value_over_states():
    # V(s, z) = |z - s|^2: its mean over the batch is smallest at the candidate nearest the states' mean
    states = jnp.array([[0.8, 0.0], [0.0, 0.8], [0.4, 0.4], [0.4, 0.4]])
    cands = jnp.array([[[0.8, 0.0], [0.4, 0.4], [-0.5, -0.5]], [[0.0, 0.8], [-1.0, 1.0], [0.3, 0.3]]])
    value_fn = lambda s, z: jnp.sum((z - s) ** 2, -1)
    worst = worst_candidates(value_fn, states, cands)
    np.testing.assert_allclose(np.asarray(worst), [[0.4, 0.4], [0.3, 0.3]])


def test_adversarial_fraction_follows_epsilon():
    c = jnp.array([0.7, -0.7])
    value_fn = lambda s, z: jnp.sum((z - c) ** 2, -1) + 0.0 * s[:, 0]
    states = jnp.zeros((8, 3))
    near = lambda z: float(jnp.mean(jnp.linalg.norm(z - c, axis=-1) < 0.3))
    z = adversarial_latents(jax.random.PRNGKey(0), value_fn, states, 2000, 2, candidates=64, epsilon=0.5)
    # uniform z lands within 0.3 of c with probability π·0.09/4 ≈ 0.07; the argmin of 64 almost always does
    assert 0.45 < near(z) < 0.62
    z1 = adversarial_latents(jax.random.PRNGKey(1), value_fn, states, 500, 2, candidates=64, epsilon=1.0)
    assert near(z1) > 0.95
    z0 = adversarial_latents(jax.random.PRNGKey(2), value_fn, states, 2000, 2, candidates=64, epsilon=0.0)
    assert near(z0) < 0.12
    assert float(jnp.abs(z0).max()) <= 1.0 and float(jnp.abs(z0).mean()) == pytest.approx(0.5, abs=0.03)


def test_configs_are_frozen_and_validated():
    from mjx_assist.config import TrainConfig

    cfg = TrainConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.method = "ppo-ppo"
    for kwargs, message in [
        ({"method": "sac"}, "unknown method 'sac'; valid: ppo-ppo, ppo-lppo, ppo-lppo-adv"),
        ({"num_envs": 0}, "run.num_envs must be an integer of at least 1, got 0"),
        ({"log_every": 3, "checkpoint_every": 10}, "must be a multiple of run.log_every"),
        ({"total_steps": 2.5}, "run.total_steps must be an integer"),
    ]:
        with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
            TrainConfig.preset("fast", **kwargs)
    with pytest.raises(ValueError, match="unknown preset 'slow'; valid: fast, paper"):
        TrainConfig.preset("slow")
    with pytest.raises(ValueError, match=r"^td3.update_unroll must be an integer of at least 1, got 0$"):
        TrainConfig.preset("fast", method="td3-td3", td3={"update_unroll": 0})
    paper = TrainConfig.preset("paper")
    assert paper.steps_per_epoch == 4000 and paper.num_epochs == 1500
    assert TrainConfig.from_json(paper.to_json()) == paper


def test_spinning_up_init_is_pytorch_linear_default():
    """Every weight and bias from U(−1/√fan_in, 1/√fan_in), as PyTorch's nn.Linear; the policy's output
    layer times ppo.pi_out_scale; "flax" keeps lecun-normal kernels and zero biases."""
    learner = Learner(400, 7, PPOConfig(init="spinning_up", pi_out_scale=0.01), (256, 64))
    pi = learner.init(jax.random.PRNGKey(0)).params["pi"]["params"]["MLP_0"]
    for name, fan_in, scale in (("Dense_0", 400, 1.0), ("Dense_1", 256, 1.0), ("Dense_2", 64, 0.01)):
        bound = scale / np.sqrt(fan_in)
        for part in ("kernel", "bias"):
            w = np.asarray(pi[name][part])
            assert np.abs(w).max() <= bound and np.abs(w).max() > 0.9 * bound, (name, part)
        assert np.std(pi[name]["kernel"]) == pytest.approx(bound / np.sqrt(3), rel=0.1)  # uniform, not normal
    flax = Learner(400, 7, PPOConfig(init="flax", pi_out_scale=1.0), (256, 64)).init(jax.random.PRNGKey(0))
    dense0 = flax.params["pi"]["params"]["MLP_0"]["Dense_0"]
    assert not np.any(np.asarray(dense0["bias"]))
    assert np.std(dense0["kernel"]) == pytest.approx(1 / np.sqrt(400), rel=0.1)
    # the initial mean action: about 0.01 of a plain init's on the same inputs
    x = jax.random.normal(jax.random.PRNGKey(1), (256, 400))
    small = learner.distribution(learner.init(jax.random.PRNGKey(2)).params, x, jnp.zeros((256, 0)))[0]
    plain = Learner(400, 7, PPOConfig(pi_out_scale=1.0), (256, 64))
    big = plain.distribution(plain.init(jax.random.PRNGKey(2)).params, x, jnp.zeros((256, 0)))[0]
    assert float(jnp.sqrt(jnp.mean(small**2))) == pytest.approx(0.01 * float(jnp.sqrt(jnp.mean(big**2))), rel=1e-3)
