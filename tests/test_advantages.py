"""GAE and value targets against plain Python loops (Spinning Up's finish_path semantics with time-limit
bootstrapping)."""

from __future__ import annotations

import numpy as np

from mjx_assist.agents.advantages import gae, normalise, rewards_to_go


def reference(rewards, values, dones, final_values, bootstrap, gamma, lam):
    T, B = rewards.shape
    adv, ret = np.zeros((T, B)), np.zeros((T, B))
    for b in range(B):
        run, togo = 0.0, bootstrap[b]
        for t in reversed(range(T)):
            if dones[t, b]:
                nxt, run, togo = final_values[t, b], 0.0, final_values[t, b]
            elif t == T - 1:
                nxt = bootstrap[b]
            else:
                nxt = values[t + 1, b]
            delta = rewards[t, b] + gamma * nxt - values[t, b]
            run = delta + gamma * lam * run
            togo = rewards[t, b] + gamma * togo
            adv[t, b], ret[t, b] = run, togo
    return adv, ret


def test_gae_and_targets_match_python_loop():
    rng = np.random.default_rng(0)
    T, B = 13, 4
    rewards, values, final_values = (rng.normal(size=(T, B)) for _ in range(3))
    dones = np.zeros((T, B), bool)
    dones[4, 0] = dones[9, 2] = dones[12, 3] = True
    bootstrap = rng.normal(size=B)
    adv = gae(rewards, values, dones, final_values, bootstrap, 0.99, 0.95)
    ret = rewards_to_go(rewards, dones, final_values, bootstrap, 0.99)
    ref_adv, ref_ret = reference(rewards, values, dones, final_values, bootstrap, 0.99, 0.95)
    np.testing.assert_allclose(np.asarray(adv), ref_adv, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(np.asarray(ret), ref_ret, rtol=1e-5, atol=1e-5)


def test_rewards_to_go_closed_form():
    # a constant reward of 1 with a bootstrap of 10 after 5 steps
    rewards = np.ones((5, 1))
    ret = rewards_to_go(rewards, np.zeros((5, 1), bool), np.zeros((5, 1)), np.array([10.0]), 0.5)
    expected = [sum(0.5**k for k in range(5 - t)) + 0.5 ** (5 - t) * 10.0 for t in range(5)]
    np.testing.assert_allclose(np.asarray(ret)[:, 0], expected, rtol=1e-6)


def test_lambda_one_advantage_is_return_minus_value():
    rng = np.random.default_rng(1)
    rewards, values, final_values = (rng.normal(size=(6, 2)) for _ in range(3))
    dones = np.zeros((6, 2), bool)
    dones[2, 1] = True
    bootstrap = rng.normal(size=2)
    adv = gae(rewards, values, dones, final_values, bootstrap, 0.9, 1.0)
    ret = rewards_to_go(rewards, dones, final_values, bootstrap, 0.9)
    np.testing.assert_allclose(np.asarray(adv), np.asarray(ret) - values, rtol=1e-5, atol=1e-5)


def test_normalise():
    x = np.arange(10.0)
    y = np.asarray(normalise(x))
    assert abs(y.mean()) < 1e-6 and abs(y.std() - 1.0) < 1e-6
