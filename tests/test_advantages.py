"""GAE against a plain Python loop (Spinning Up's finish_path semantics with time-limit bootstrapping)."""

from __future__ import annotations

import numpy as np

from mjx_assist.agents.advantages import gae, normalise


def reference(rewards, values, dones, final_values, bootstrap, gamma, lam):
    T, B = rewards.shape
    adv = np.zeros((T, B))
    for b in range(B):
        run = 0.0
        for t in reversed(range(T)):
            if dones[t, b]:
                nxt, run = final_values[t, b], 0.0
            elif t == T - 1:
                nxt = bootstrap[b]
            else:
                nxt = values[t + 1, b]
            delta = rewards[t, b] + gamma * nxt - values[t, b]
            run = delta + gamma * lam * run
            adv[t, b] = run
    return adv, adv + values


def test_gae_matches_python_loop():
    rng = np.random.default_rng(0)
    T, B = 13, 4
    rewards, values, final_values = (rng.normal(size=(T, B)) for _ in range(3))
    dones = np.zeros((T, B), bool)
    dones[4, 0] = dones[9, 2] = dones[12, 3] = True
    bootstrap = rng.normal(size=B)
    adv, target = gae(rewards, values, dones, final_values, bootstrap, 0.99, 0.95)
    ref_adv, ref_target = reference(rewards, values, dones, final_values, bootstrap, 0.99, 0.95)
    np.testing.assert_allclose(np.asarray(adv), ref_adv, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(np.asarray(target), ref_target, rtol=1e-5, atol=1e-5)


def test_lambda_one_gives_discounted_return_to_go():
    # with lam = 1 and zero values the target is the discounted reward-to-go, bootstrapped at the end
    rewards = np.ones((5, 1))
    zeros = np.zeros((5, 1))
    _, target = gae(rewards, zeros, np.zeros((5, 1), bool), zeros, np.array([10.0]), 0.5, 1.0)
    expected = [sum(0.5**k for k in range(5 - t)) + 0.5 ** (5 - t) * 10.0 for t in range(5)]
    np.testing.assert_allclose(np.asarray(target)[:, 0], expected, rtol=1e-6)


def test_normalise():
    x = np.arange(10.0)
    y = np.asarray(normalise(x))
    assert abs(y.mean()) < 1e-6 and abs(y.std() - 1.0) < 1e-6
